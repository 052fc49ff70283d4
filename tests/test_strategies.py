"""Tests of the public Hypothesis strategies in :mod:`golemm_verify.instances.strategies`."""

from __future__ import annotations

import dataclasses
import doctest
import os
import subprocess
import sys
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, find, given, settings
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument

from golemm_verify.core.reachability import INDIVIDUAL, JOINT, reachable_joint_goals
from golemm_verify.core.world import RewardBounds, World, validate_world
from golemm_verify.core.worlds import ring_world
from golemm_verify.instances.strategies import (
    STEP_REWARDS,
    Instance,
    grid_worlds,
    has_blocked_goal,
    has_jointly_unreachable_goal,
    has_partially_terminated_state,
    has_simultaneous_termination,
    instances,
    is_coupled,
    is_permutation_equivariant,
    is_restricted,
    register_profiles,
    ring_worlds,
    task_pairs,
    tasks,
    worlds,
)


# ====================================================================== helpers
def minimal(strategy, condition=lambda x: True, *, max_examples: int = 2000):
    """The shrunk example of ``strategy`` satisfying ``condition`` (as in Hypothesis's own tests)."""
    return find(
        strategy,
        condition,
        settings=settings(
            max_examples=max_examples,
            database=None,
            deadline=None,
            derandomize=True,
            suppress_health_check=list(HealthCheck),
        ),
    )


def live_rewards(world: World) -> set[Fraction]:
    """Background rewards actually paid (live agent, not terminating on the step)."""
    payable = (~world.terminated[:, None, :]) & (world.terminates_at < 0)
    nums = np.asarray(world.reward_numerator)[payable]
    return {Fraction(int(x), world.reward_denominator) for x in np.unique(nums)}


def check_generic(world: World) -> None:
    """Properties every drawn world has."""
    assert isinstance(world, World)
    validate_world(world)  # construction validated already; again, explicitly
    for i, goals in enumerate(world.goals):
        assert world.local_states[i] == tuple(range(len(world.local_states[i])))
        assert 0 not in goals, "local state 0 is never a goal"
        assert world.actions[i][0] == "home"
    # every live, non-terminating step has strictly negative team reward
    live = ~world.all_terminated
    quiet = (world.terminates_at < 0).all(axis=2)
    team = np.asarray(world.reward_numerator).sum(axis=2)
    assert (team[live[:, None] & quiet] < 0).all()


FLAG_CASES = [
    ({}, []),
    ({"coupled": True}, [is_coupled]),
    ({"homogeneous": True, "min_agents": 2}, [is_permutation_equivariant]),
    ({"restricted_joint_states": True}, [is_restricted]),
    ({"start_terminated": True}, [has_partially_terminated_state]),
    ({"several_terminate_at_once": True}, [has_simultaneous_termination]),
    ({"jointly_unreachable": True}, [has_jointly_unreachable_goal]),
    ({"blocked_goal": True}, [has_blocked_goal]),
    (
        {"several_terminate_at_once": True, "restricted_joint_states": True},
        [has_simultaneous_termination, is_restricted],
    ),
    (
        {"jointly_unreachable": True, "restricted_joint_states": False},
        [has_jointly_unreachable_goal, lambda w: not is_restricted(w), is_coupled],
    ),
    (
        {"jointly_unreachable": True, "coupled": False},
        [has_jointly_unreachable_goal, is_restricted],
    ),
    (
        {"jointly_unreachable": True, "homogeneous": True},
        [has_jointly_unreachable_goal, is_permutation_equivariant],
    ),
    (
        {"coupled": True, "homogeneous": True, "restricted_joint_states": True},
        [is_coupled, is_permutation_equivariant, is_restricted],
    ),
    (
        {"coupled": True, "blocked_goal": True, "restricted_joint_states": True},
        [is_coupled, has_blocked_goal, is_restricted],
    ),
    (
        {
            "jointly_unreachable": True,
            "blocked_goal": True,
            "several_terminate_at_once": True,
            "max_local_states": 4,
            "max_goals": 3,
        },
        [has_jointly_unreachable_goal, has_blocked_goal, has_simultaneous_termination],
    ),
    (
        {
            "several_terminate_at_once": True,
            "restricted_joint_states": True,
            "blocked_goal": True,
            "homogeneous": True,
            "max_local_states": 4,
        },
        [has_simultaneous_termination, is_restricted, has_blocked_goal],
    ),
]


# ====================================================================== validity
@given(worlds())
def test_default_worlds_are_valid_and_tiny(world):
    check_generic(world)
    assert world.n_states <= 27 and world.n_actions <= 8 and world.n_joint_goals <= 8
    assert live_rewards(world) <= set(STEP_REWARDS)


@pytest.mark.parametrize(("options", "checkers"), FLAG_CASES, ids=[str(o) or "defaults" for o, _ in FLAG_CASES])
@given(data=st.data())
def test_flags_produce_their_property(options, checkers, data):
    world = data.draw(worlds(**options), label="world")
    check_generic(world)
    for check in checkers:
        assert check(world), world.description
    if options.get("homogeneous") is not None:
        assert world.homogeneous == options["homogeneous"]


TRI = st.sampled_from([None, True, False])


@given(data=st.data())
def test_every_flag_combination_is_valid(data):
    options = data.draw(
        st.fixed_dictionaries(
            {
                "coupled": TRI,
                "homogeneous": TRI,
                "restricted_joint_states": TRI,
                "start_terminated": TRI,
                "several_terminate_at_once": st.booleans(),
                "jointly_unreachable": st.booleans(),
                "blocked_goal": st.booleans(),
            }
        ),
        label="options",
    )
    if options["jointly_unreachable"] and options["coupled"] is False and options["restricted_joint_states"] is False:
        options["restricted_joint_states"] = None  # the one contradiction (tested below)
    world = data.draw(worlds(max_agents=3, max_local_states=4, max_goals=3, **options), label="world")
    check_generic(world)
    wanted = {
        "coupled": is_coupled,
        "restricted_joint_states": is_restricted,
        "start_terminated": has_partially_terminated_state,
        "several_terminate_at_once": has_simultaneous_termination,
        "jointly_unreachable": has_jointly_unreachable_goal,
        "blocked_goal": has_blocked_goal,
    }
    for name, check in wanted.items():
        if options[name] is True:
            assert check(world), (name, world.description)
    if options["homogeneous"] is True and world.n_agents > 1:
        assert world.homogeneous and is_permutation_equivariant(world)
    if options["homogeneous"] is False:
        assert not world.homogeneous
    if options["restricted_joint_states"] is False:
        assert not is_restricted(world)


@given(worlds(coupled=False, restricted_joint_states=False, min_agents=2))
def test_uncoupled_product_worlds_have_no_interaction(world):
    check_generic(world)
    assert not is_coupled(world) and not is_restricted(world)
    # independent agents can always combine their individual plans
    assert not has_jointly_unreachable_goal(world)
    individual = reachable_joint_goals(world, INDIVIDUAL)
    assert (individual == reachable_joint_goals(world, JOINT)).all()


@given(worlds(homogeneous=False, coupled=True))
def test_homogeneous_flag_is_set_only_when_asked(world):
    assert not world.homogeneous


# ====================================================================== checkers
def test_checkers_on_builder_worlds():
    separate = ring_world(n_agents=2, ring_size=3, goals=((0,), (0,)))
    assert not is_coupled(separate) and not is_restricted(separate)
    assert is_permutation_equivariant(separate)
    assert has_partially_terminated_state(separate)
    assert has_simultaneous_termination(separate)  # both WAIT on their goal cell
    assert not has_jointly_unreachable_goal(separate)
    assert not has_blocked_goal(separate)
    shared = ring_world(n_agents=2, ring_size=3, goals=((0,), (1,)), shared_ring=True)
    assert is_coupled(shared) and is_restricted(shared)
    different = ring_world(n_agents=2, ring_size=3, goals=((0,), (1,)))
    assert not is_permutation_equivariant(different)
    single = ring_world(n_agents=1, ring_size=3, goals=((0,),))
    assert not has_partially_terminated_state(single)
    assert not has_simultaneous_termination(single)


# ====================================================================== tasks
@given(data=st.data())
def test_tasks_match_their_world_and_range(data):
    world = data.draw(worlds(), label="world")
    task = data.draw(tasks(world, reward_range=(-3, "5/2"), denominators=(1, 4)), label="task")
    task.check_matches(world)
    for r in task.all_rewards():
        assert Fraction(-3) <= r <= Fraction(5, 2) and 4 % r.denominator == 0


@given(data=st.data())
def test_tied_and_symmetric_tasks(data):
    world = data.draw(worlds(homogeneous=True, min_agents=2), label="world")
    tied = data.draw(tasks(world, ties=True), label="tied")
    assert all(len(set(row)) == 1 for row in tied.goal_reward)
    symmetric = data.draw(tasks(world, symmetric=True), label="symmetric")
    assert len(set(symmetric.goal_reward)) == 1


@given(data=st.data())
def test_task_pairs_with_different_ranges(data):
    world = data.draw(worlds(), label="world")
    task, other = data.draw(task_pairs(world, different_ranges=True), label="pair")
    first_max = Instance(world, task, task).bounds.r_max
    assert max(other.all_rewards()) > first_max
    assert Instance(world, task, other).bounds.r_max > first_max


@given(instances(homogeneous=True, symmetric=True, ties=True, different_ranges=True))
def test_symmetric_tied_pairs_stay_symmetric_and_tied(inst):
    for task in (inst.task, inst.other_task):
        assert len(set(task.goal_reward)) == 1
        assert all(len(set(row)) == 1 for row in task.goal_reward)


# ====================================================================== instances
@given(instances())
def test_instances_are_consistent(inst):
    assert isinstance(inst, Instance)
    check_generic(inst.world)
    inst.task.check_matches(inst.world)
    inst.other_task.check_matches(inst.world)
    bounds = inst.bounds
    assert bounds.r_min < 0 <= bounds.r_max
    bounds.check(inst.world, inst.task, inst.other_task)
    with pytest.raises(dataclasses.FrozenInstanceError):
        inst.task = inst.other_task  # type: ignore[misc]
    assert inst.world.summary() in repr(inst)


@pytest.mark.parametrize(
    ("flag", "check"),
    [
        ("several_terminate_at_once", has_simultaneous_termination),
        ("jointly_unreachable", has_jointly_unreachable_goal),
        ("blocked_goal", has_blocked_goal),
    ],
)
@given(data=st.data())
def test_instance_flags_are_guaranteed(flag, check, data):
    inst = data.draw(instances(**{flag: True}), label="instance")
    assert check(inst.world), inst


def test_bounds_fall_back_when_no_reward_is_negative():
    inst = minimal(instances())  # one step from 0 to the goal: no background reward is paid
    assert live_rewards(inst.world) == set()
    assert inst.bounds == RewardBounds(-1, 0)


# ====================================================================== minimal examples
def test_minimal_world_is_one_agent_one_step():
    w = minimal(worlds())
    assert (w.n_agents, w.local_states, w.goals, w.actions) == (1, ((0, 1),), ((1,),), (("home",),))
    assert w.background_reward[w.state_index([0]), 0, 0] == -1
    assert not w.homogeneous and not is_coupled(w)


def test_minimal_two_agent_world():
    w = minimal(worlds(min_agents=2))
    assert w.n_agents == 2 and w.local_states == ((0, 1), (0, 1)) and w.n_actions == 1
    assert not w.homogeneous and not is_coupled(w) and not is_restricted(w)


def test_minimal_naturally_jointly_unreachable_world_is_small():
    w = minimal(worlds(min_agents=2), has_jointly_unreachable_goal)
    assert w.n_agents <= 2 and all(len(ls) <= 3 for ls in w.local_states)


def test_minimal_jointly_unreachable_gadget():
    w = minimal(worlds(jointly_unreachable=True))
    assert w.n_agents == 2 and w.goals == ((1, 2), (1, 2))
    assert w.local_states == ((0, 1, 2), (0, 1, 2))
    assert not is_restricted(w)  # the simplest form blocks through the dynamics


@pytest.mark.parametrize(
    ("options", "n_states", "n_actions"),
    [
        ({"coupled": True}, 4, 4),
        ({"restricted_joint_states": True}, 3, 1),  # (0, 0) excluded
        ({"several_terminate_at_once": True}, 4, 1),
        ({"homogeneous": True, "min_agents": 2}, 4, 1),
    ],
)
def test_minimal_two_agent_special_cases(options, n_states, n_actions):
    w = minimal(worlds(**options))
    assert w.n_agents == 2 and w.goals == ((1,), (1,))
    assert (w.n_states, w.n_actions) == (n_states, n_actions)


def test_minimal_blocked_goal_world():
    w = minimal(worlds(blocked_goal=True))
    assert w.n_agents == 1 and w.local_states == ((0, 1, 2),) and w.goals == ((1, 2),)


def test_minimal_instance_has_zero_rewards():
    inst = minimal(instances())
    assert inst.world.n_agents == 1
    assert inst.task.goal_reward == inst.other_task.goal_reward == ((Fraction(0),),)


def test_minimal_builder_worlds():
    assert minimal(ring_worlds()).name == "ring(n=1, size=1, goals=[(0,)], separate rings)"
    assert minimal(grid_worlds()).name == "grid(1x1, n=1, goals=[(0, 0)])"
    shared = minimal(ring_worlds(shared_ring=True, min_agents=2))
    assert shared.name == "ring(n=2, size=3, goals=[(0,), (1,)], shared ring)"


# ====================================================================== ring and grid worlds
@given(ring_worlds())
def test_ring_worlds_are_valid_and_small(world):
    validate_world(world)
    assert world.n_agents <= 2 and world.n_states <= 36


@given(ring_worlds(shared_ring=True, min_agents=2))
def test_shared_rings_are_restricted(world):
    assert is_restricted(world)


@given(grid_worlds())
def test_grid_worlds_are_valid_and_small(world):
    validate_world(world)
    assert world.n_agents <= 2 and world.n_states <= 66 and world.homogeneous


@given(grid_worlds(max_agents=1, walls=True))
def test_one_agent_grids_with_walls_are_valid(world):
    validate_world(world)


# ====================================================================== argument validation
def _a_world() -> World:
    return ring_world(n_agents=2, ring_size=3, goals=((0,), (1,)))


BAD_ARGUMENTS = [
    (worlds, {"max_agents": 0}, "max_agents=0"),
    (worlds, {"min_agents": 0}, "min_agents=0"),
    (worlds, {"min_agents": 3, "max_agents": 2}, "min_agents=3"),
    (worlds, {"max_local_states": 1}, "max_local_states=1"),
    (worlds, {"max_actions": 1.5}, "max_actions=1.5"),
    (worlds, {"max_goals": True}, "max_goals=True"),
    (worlds, {"coupled": "yes"}, "coupled='yes'"),
    (worlds, {"blocked_goal": None}, "blocked_goal=None"),
    (worlds, {"coupled": True, "max_agents": 1}, "max_agents=1"),
    (worlds, {"coupled": True, "max_actions": 1}, "max_actions=1"),
    (worlds, {"restricted_joint_states": True, "max_agents": 1}, "max_agents=1"),
    (
        worlds,
        {"jointly_unreachable": True, "coupled": False, "restricted_joint_states": False},
        "coupled=False",
    ),
    (worlds, {"blocked_goal": True, "max_local_states": 2}, "max_local_states=2"),
    (worlds, {"jointly_unreachable": True, "max_actions": 1}, "max_actions=1"),
    (worlds, {"jointly_unreachable": True, "blocked_goal": True}, "max_local_states=3"),
    (worlds, {"blocked_goal": True, "max_goals": 1}, "max_goals=1"),
    (worlds, {"max_agents": 10}, "max_agents=10"),
    (
        worlds,
        {"several_terminate_at_once": True, "restricted_joint_states": True, "max_local_states": 2},
        "max_local_states=2",
    ),
    (ring_worlds, {"max_agents": 3}, "max_agents=3"),
    (ring_worlds, {"max_ring_size": 0}, "max_ring_size=0"),
    (ring_worlds, {"shared_ring": True, "min_agents": 2, "max_ring_size": 2}, "max_ring_size=2"),
    (grid_worlds, {"max_cells": 7}, "max_cells=7"),
    (grid_worlds, {"min_agents": 2, "max_cells": 3}, "max_cells=3"),
    (grid_worlds, {"walls": 1}, "walls=1"),
    (instances, {"symmetric": True}, "homogeneous=None"),
    (instances, {"reward_range": (1, 0)}, "reward_range=(1, 0)"),
]


@pytest.mark.parametrize(("function", "kwargs", "echo"), BAD_ARGUMENTS, ids=[str(k) for _, k, _ in BAD_ARGUMENTS])
def test_bad_arguments_fail_at_once_and_echo_the_value(function, kwargs, echo):
    with pytest.raises(InvalidArgument) as info:
        function(**kwargs)  # no draw: the check is eager
    assert echo in str(info.value)


@pytest.mark.parametrize(
    ("kwargs", "echo"),
    [
        ({"reward_range": (3, 1)}, "(3, 1)"),
        ({"reward_range": 5}, "reward_range=5"),
        ({"reward_range": ("x", 1)}, "'x'"),
        ({"denominators": (0,)}, "got 0"),
        ({"denominators": ()}, "denominators=()"),
        ({"denominators": (3,), "reward_range": ("1/2", "1/2")}, "denominators=(3,)"),
        ({"ties": 1}, "ties=1"),
        ({"symmetric": True}, "homogeneous=False"),
    ],
)
def test_bad_task_arguments_fail_at_once(kwargs, echo):
    with pytest.raises(InvalidArgument) as info:
        tasks(_a_world(), **kwargs)
    assert echo in str(info.value)
    if "ties" not in kwargs:
        with pytest.raises(InvalidArgument):
            task_pairs(_a_world(), **kwargs)


def test_tasks_need_a_world():
    with pytest.raises(InvalidArgument, match="world='nope'"):
        tasks("nope")


# ====================================================================== profiles and docs
def test_profiles():
    register_profiles()
    assert settings.get_profile("golemm-dev").max_examples == 30
    ci = settings.get_profile("golemm-ci")
    assert (ci.max_examples, ci.deadline, ci.derandomize, ci.database) == (60, None, True, None)
    thorough = settings.get_profile("golemm-thorough")
    assert (thorough.max_examples, thorough.deadline) == (1000, None)


# Hypothesis loads its own "ci" profile when it sees a CI variable; the last CI run
# failed because registering a profile of that name changed the active settings.
@pytest.mark.parametrize("ci_variable", [None, "true"], ids=["local", "under-CI"])
def test_importing_and_registering_change_no_settings(ci_variable):
    code = (
        "import hypothesis\n"
        "before = repr(hypothesis.settings())\n"
        "import golemm_verify.instances.strategies as s\n"
        "assert repr(hypothesis.settings()) == before, 'import changed the settings'\n"
        "s.register_profiles()\n"
        "assert repr(hypothesis.settings()) == before, 'register_profiles changed the settings'\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("CI", "HYPOTHESIS_PROFILE")}
    if ci_variable is not None:
        env["CI"] = ci_variable
    subprocess.run([sys.executable, "-c", code], check=True, cwd=str(_repo_root()), env=env)


def _repo_root():
    import pathlib

    return pathlib.Path(__file__).resolve().parent.parent


def test_docstring_examples():
    from golemm_verify.instances.strategies import profiles, random_tasks, random_worlds

    for module in (random_worlds, random_tasks, profiles):
        result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
        assert result.failed == 0 and result.attempted > 0, module.__name__
