"""The learning layer's parts one by one: errors, reports, failure causes, curves, criteria, IQL, counters, ties.

Expected values are derived by hand (a 5-cell ring whose optimal values are read off the picture) or from
the exact solver, never from a learner's own output.  The last test trains every compiled kernel with
numba's bounds checks on and shows that they catch a planted out-of-bounds read.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from golemm_verify import Task
from golemm_verify.core.diameter import default_penalty
from golemm_verify.core.solve import solve_task
from golemm_verify.core.worlds import grid_task, grid_world, ring_world
from golemm_verify.learning import (
    LearningConfig,
    LearningConfigError,
    LearningCurve,
    Oracle,
    Simulator,
    init_cql,
    init_gol,
    init_iql,
    kernels,
    learn_until_optimal,
    storage_plan,
    train,
)
from golemm_verify.learning import analysis as A
from golemm_verify.learning import experiments as E
from golemm_verify.learning.evaluation import (
    check_criterion,
    criterion_optimal,
    goals_reachable_from,
    retrieved_task_optimal,
)
from golemm_verify.learning.learners import seed_state
from golemm_verify.learning.storage import symmetry_label, task_plan
from golemm_verify.learning.validation import (
    EntryError,
    Validation,
    ZeroShotResult,
    _goal_rollout_states,
    describe_failure,
    entry_errors,
    explain_failure,
    failure_cause,
    inferred_optimal,
)

#: One agent on a 5-cell ring, goal cell 0 paying 5 on WAIT, every move -1.  By hand: V*(0) = 5 (WAIT),
#: V*(1) = 4 and V*(2) = 3 (LEFT), V*(4) = 4 and V*(3) = 3 (RIGHT); Q*(s, a) = -1 + V*(s') for a move.
RING = ring_world(n_agents=1, ring_size=5, goals=((0,),), step_reward=-1)
RING_TASK = Task.from_rewards(RING, [[5]])
LEFT, RIGHT, WAIT = 0, 1, 2
HAND_Q = np.array([[3, 3, 5], [4, 2, 3], [3, 2, 2], [2, 3, 2], [2, 4, 3]])  # live cells 0..4


def test_the_ring_solves_to_the_hand_values():
    sol = solve_task(RING, RING_TASK, arithmetic="exact")
    assert sol.denominator == 1 and np.array_equal(np.asarray(sol.q_raw)[:5], HAND_Q)


# ---------------------------------------------------------------------- entry-wise errors
def test_entry_errors_are_absolute_differences_by_kind():
    exact = np.vstack([HAND_Q, [0, 0, 0]])  # the all-terminated state last
    learned = exact.astype(float)
    learned[1, LEFT] += 0.5  # an optimal entry too high
    learned[3, LEFT] -= 0.25  # a non-optimal entry too low
    learned[5] = 99.0  # the all-terminated state is left out
    visits = np.zeros_like(exact)
    visits[1, LEFT] = 3
    errors = {e.kind: e for e in entry_errors(RING, learned, exact, 1, visits=visits)}
    assert (errors["all"].count, errors["all"].max_abs, errors["all"].mean_abs) == (15, 0.5, 0.75 / 15)
    assert errors["all"].worst == {"s": str(RING.state_label(1)), "a": "('LEFT',)", "learned": 4.5, "exact": "4.0"}
    # one optimal action per cell (hand: WAIT, LEFT, LEFT, RIGHT, RIGHT)
    assert (errors["optimal action"].count, errors["optimal action"].max_abs) == (5, 0.5)
    assert (errors["non-optimal action"].count, errors["non-optimal action"].max_abs) == (10, 0.25)
    assert errors["no agent terminated"].count == 15 and errors["some agent terminated"].count == 0
    assert errors["some agent terminated"].max_abs == 0.0 and errors["some agent terminated"].worst is None
    assert (errors["updated"].count, errors["updated"].max_abs) == (1, 0.5)
    assert (errors["never updated"].count, errors["never updated"].max_abs) == (14, 0.25)


def test_entry_errors_of_a_wvf_split_reachable_and_unreachable_goals():
    world = grid_world(width=3, height=1, goals=[(0, 0), (2, 0)])
    task = grid_task(world, 3)
    oracle = Oracle.build(world, task, default_penalty(world, task))
    exact = oracle.wvf.q_raw
    learned = np.asarray(exact, dtype=float) / oracle.wvf.denominator
    errors = {e.kind: e for e in entry_errors(world, learned, exact, oracle.wvf.denominator)}
    live = int((~world.all_terminated).sum())
    assert errors["all"].count == live * world.n_joint_goals * world.n_actions and errors["all"].max_abs == 0
    assert errors["reachable joint goal"].count + errors["unreachable joint goal"].count == errors["all"].count
    assert errors["unreachable joint goal"].count > 0  # both agents assigned one cell



def test_entry_errors_of_a_wvf_mark_optimal_actions_per_goal_and_name_the_worst_goal_and_action():
    """A WVF's optimal-action mask is taken over the actions of each (s, g), not across goals, and the worst
    entry names its goal and its action apart (issue 25: ``max(axis=1)`` and ``idx[1]`` for the action
    label passed every Q-table test, where the two readings coincide)."""
    world = grid_world(width=3, height=1, goals=[(0, 0), (2, 0)])
    task = grid_task(world, 3)
    oracle = Oracle.build(world, task, default_penalty(world, task))
    exact = oracle.wvf.q_raw
    assert world.n_joint_goals > 1 and world.n_actions > world.n_joint_goals
    live = ~world.all_terminated
    mask = np.asarray(oracle.wvf.optimal_action_mask)  # the solver's own argmax over a, per (s, g)
    learned = np.asarray(exact, dtype=float) / oracle.wvf.denominator
    s = int(np.flatnonzero(live)[0])
    g, a = world.n_joint_goals - 1, world.n_actions - 1  # g != a, so idx[1] is not the action
    learned[s, g, a] += 7.0
    errors = {e.kind: e for e in entry_errors(world, learned, exact, oracle.wvf.denominator)}
    assert errors["optimal action"].count == int(mask[live].sum())
    assert errors["non-optimal action"].count == int((~mask[live]).sum())
    kind = "optimal action" if mask[s, g, a] else "non-optimal action"
    assert errors[kind].max_abs == 7.0
    assert errors["all"].worst == {"s": str(world.state_label(s)), "a": str(world.action_label(a)),
                                   "g": str(world.joint_goal_label(g)), "learned": learned[s, g, a],
                                   "exact": str(np.asarray(exact, dtype=float)[s, g, a] / oracle.wvf.denominator)}


def test_active_slots_of_a_wvf_storage_include_slot_zero_and_every_slot_a_library_goal_updates():
    """Slot 0 is a slot like any other (issue 25: the used-slot mask ``used >= 0`` turned into ``> 0``
    passed every test); with every joint goal in the library every slot is active, with one goal exactly
    the slots that goal's entries are updated through."""
    from golemm_verify.learning.storage import active_slots, update_slots

    world = grid_world(width=3, height=2, goals=[(0, 0), (2, 1)])
    for termination, homogeneity in ((False, False), (True, False), (True, True)):
        plan = storage_plan(world, termination=termination, homogeneity=homogeneity)
        slots = update_slots(plan)
        assert slots.min() == -1 and (slots == 0).any()
        everything = np.ones(world.n_joint_goals, dtype=bool)
        assert active_slots(plan, slots, everything).all()
        for g in range(world.n_joint_goals):
            one = np.zeros(world.n_joint_goals, dtype=bool)
            one[g] = True
            expected = np.zeros(len(plan.update_goals), dtype=bool)
            for k in slots[:, g]:
                if k != -1:
                    expected[k] = True
            assert np.array_equal(active_slots(plan, slots, one), expected), (termination, homogeneity, g)
        assert not active_slots(plan, slots, np.zeros(world.n_joint_goals, dtype=bool)).any()

# ---------------------------------------------------------------------- Validation.render
def test_validation_renders_every_part():
    worst = {"s": "S1", "a": "A1", "learned": 4.5, "exact": "4"}
    failure = {"start": "S0", "step": 2, "s": "S2", "chosen_action": "R", "optimal_action": "L",
               "entry": {"g": "G1", "a": "R", "learned": 1.5, "exact": 1.0, "inferred_learned": 2.5,
                         "inferred_exact": 2.0, "visits": 7, "in_convergence_check": True},
               "optimal_entry": {"g": "G0", "a": "L", "learned": 2.0, "exact": 2.25, "inferred_learned": 2.0,
                                 "inferred_exact": 2.25, "visits": 0, "in_convergence_check": False}}
    v = Validation("gol", 1234, [EntryError("all", 15, 0.5, 0.05, worst), EntryError("never updated", 0, 0.0, 0.0)],
                   np.array([[True, False], [True, True]]),
                   [ZeroShotResult("m1", np.array([True, True])),
                    ZeroShotResult("m2", np.array([False, True]), [{"start": "S0", "s": None}, failure])])
    lines = v.render(RING).split("\n")
    assert lines[0] == f"gol after 1,234 steps on {RING.name}"
    assert lines[3] == ("  all                      n=15        max 0.5          mean 0.05        "
                        "  worst at s=S1 a=A1: learned 4.5, exact 4")
    assert lines[4] == "  never updated            n=0         max 0            mean 0           "
    assert lines[6] == "greedy policy optimal (exact returns) for 3 of 4 (start, joint goal) pairs"
    assert lines[8] == "zero-shot inference (Theorem 5, proof form): 1 of 2 tasks optimal from every start"
    assert lines[9] == "  task m2: optimal from 1 of 2 starts"
    assert lines[10] == "    " + describe_failure(failure) and len(lines) == 11
    assert describe_failure(failure).endswith("0 updates, off the convergence check's paths): "
                                              "the chosen action is overestimated")
    one_d = Validation("cql", 5, [], np.array([True, False, False])).render(RING)
    assert one_d.endswith("greedy policy optimal (exact returns) for 1 of 3 starts")
    record = v.as_record()
    assert (record["greedy_optimal_fraction"], record["greedy_optimal_all"], record["zero_shot_tasks_optimal"]) == (
        0.75, False, 1)
    assert record["zero_shot"][1] == {"task": "m2", "optimal_starts": 1, "starts": 2,
                                      "failures": [{"start": "S0", "s": None}, failure]}


# ---------------------------------------------------------------------- failure causes
def _entries(chosen: tuple[float, float], optimal: tuple[float, float]) -> dict:
    return {"entry": {"inferred_learned": chosen[0], "inferred_exact": chosen[1]},
            "optimal_entry": {"inferred_learned": optimal[0], "inferred_exact": optimal[1]}}


@pytest.mark.parametrize("chosen,optimal,cause", [
    ((2.0, 1.0), (2.0, 2.0), "the chosen action is overestimated"),
    ((1.0, 1.0), (0.5, 2.0), "the optimal action is underestimated"),
    ((2.0, 2.0), (2.0, 2.0), "an exact tie broken by float rounding"),
    ((2.0 + 1e-12, 2.0), (2.0 - 1e-12, 2.0), "an exact tie broken by float rounding"),
    ((2.0 + 1e-6, 2.0), (2.0, 2.0), "the chosen action is overestimated"),
    ((2.0, 2.0), (2.0 - 1e-6, 2.0), "the optimal action is underestimated"),
])
def test_failure_cause(chosen, optimal, cause):
    assert failure_cause(_entries(chosen, optimal)) == cause


@pytest.fixture(scope="module")
def two_goal_ring():
    """One agent on a 5-cell ring with goal cells 0 and 2; M1 pays +10 at both, M2 +10 at 0 and -10 at 2."""
    world = ring_world(n_agents=1, ring_size=5, goals=((0, 2),), step_reward=-1)
    m1, m2 = Task.from_rewards(world, [[10, 10]]), Task.from_rewards(world, [[10, -10]])
    penalty = default_penalty(world, m1, m2)
    oracle = Oracle.build(world, m1, penalty)
    state = init_gol(Simulator.build(world, m1, penalty), LearningConfig(), seed=0, termination=False,
                     homogeneity=False)
    view = E.exact_table(world, oracle.wvf)
    state.q[:] = view.q  # the exact WVF as the learned table
    return world, m1, m2, oracle, state


def _cell(world, c: int) -> int:
    return world.state_index([(c, False)])


def test_explain_failure_names_an_overestimated_entry(two_goal_ring):
    world, m1, m2, oracle, state = two_goal_ring
    sol = solve_task(world, m2, arithmetic="exact")
    s1, g2 = _cell(world, 1), 1  # joint goal 1 is goal cell 2
    assert inferred_optimal(state, world, m1, m2, np.array([s1]), sol)[0].all()  # the exact WVF infers M2
    saved = state.q.copy()
    try:
        state.q[state.plan.row[s1, g2], RIGHT] = 50.0  # RIGHT towards the now-undesirable cell 2
        assert not inferred_optimal(state, world, m1, m2, np.array([s1]), sol)[0].any()
        f = explain_failure(state, oracle, m2, sol, s1, {(s1, 0)})
    finally:
        state.q[:] = saved
    exact_right = oracle.wvf.q[s1, g2, RIGHT]  # -1 + 10: one step to cell 2, then its +10
    assert exact_right == 9
    assert (f["step"], f["s"], f["chosen_action"], f["optimal_action"]) == (0, str(world.state_label(s1)),
                                                                          "('RIGHT',)", "('LEFT',)")
    e, o = f["entry"], f["optimal_entry"]
    assert (e["g"], e["learned"], e["exact"]) == (str(world.joint_goal_label(g2)), 50.0, 9.0)
    # Theorem 5's shift for goal cell 2: R_M2(2) - R_M1(2) = -20
    assert (e["inferred_learned"], e["visits"], e["in_convergence_check"]) == (30.0, 0, False)
    # by hand: M2's optimum from cell 1 is LEFT to cell 0: -1 + 10
    assert (o["g"], o["inferred_exact"], o["in_convergence_check"]) == (str(world.joint_goal_label(0)), 9.0, True)
    assert failure_cause(f) == "the chosen action is overestimated"


def test_explain_failure_names_an_underestimated_optimal_action(two_goal_ring):
    world, m1, m2, oracle, state = two_goal_ring
    sol = solve_task(world, m2, arithmetic="exact")
    s1 = _cell(world, 1)
    saved = state.q.copy()
    try:
        state.q[state.plan.row[s1, 0], LEFT] = -500.0
        f = explain_failure(state, oracle, m2, sol, s1, set())
    finally:
        state.q[:] = saved
    assert f["step"] == 0 and f["optimal_action"] == "('LEFT',)" and f["chosen_action"] != "('LEFT',)"
    assert f["optimal_entry"]["learned"] == -500.0 and f["optimal_entry"]["exact"] == 9.0
    assert failure_cause(f) == "the optimal action is underestimated"
    ok = explain_failure(state, oracle, m2, sol, s1, set())  # the exact table: nothing to explain
    assert ok == {"start": str(world.state_label(s1)), "s": None, "note": "no non-optimal action found"}


def test_explain_failure_picks_the_optimal_action_the_learned_table_rates_highest():
    """Ring of 4, goal cells 0 and 2 (+10 each): from cell 1 LEFT and RIGHT are both optimal (-1 + 10)."""
    world = ring_world(n_agents=1, ring_size=4, goals=((0, 2),), step_reward=-1)
    task = Task.from_rewards(world, [[10, 10]])
    oracle = Oracle.build(world, task, default_penalty(world, task))
    state = init_gol(Simulator.build(world, task, oracle.wvf.penalty), LearningConfig(), seed=0,
                     termination=False, homogeneity=False)
    state.q[:] = E.exact_table(world, oracle.wvf).q
    sol = solve_task(world, task, arithmetic="exact")
    s1 = _cell(world, 1)
    assert list(np.flatnonzero(sol.optimal_action_mask[s1])) == [LEFT, RIGHT]
    state.q[state.plan.row[s1, 0], WAIT] = 50.0  # WAIT chosen
    state.q[state.plan.row[s1, 0], LEFT] = 5.0  # LEFT now rated max(5, Q(s, g=2, LEFT) = -3 + 10) = 7 < 9
    f = explain_failure(state, oracle, task, sol, s1, set())
    assert (f["chosen_action"], f["optimal_action"]) == ("('WAIT',)", "('RIGHT',)")
    # the exact max for RIGHT is goal cell 2 (joint goal 1): -1 + 10 against -3 + 10 for goal cell 0
    assert (f["optimal_entry"]["g"], f["optimal_entry"]["exact"]) == (str(world.joint_goal_label(1)), 9.0)


def test_the_convergence_checks_paths_are_the_greedy_rollouts(two_goal_ring):
    world, _, _, _, state = two_goal_ring
    # by hand from cell 4: goal cell 0 (joint goal 0) RIGHT to 0, then WAIT; goal cell 2 LEFT, LEFT, WAIT
    expected = {(_cell(world, 4), 0), (_cell(world, 0), 0), (_cell(world, 4), 1), (_cell(world, 3), 1),
                (_cell(world, 2), 1)}
    assert _goal_rollout_states(state, np.array([_cell(world, 4)])) == expected


def test_the_retrieved_task_policy_must_be_optimal_not_just_proper(two_goal_ring):
    world, _, _, oracle, state = two_goal_ring
    s4 = np.array([_cell(world, 4)])
    assert retrieved_task_optimal(state, oracle, s4).all()
    saved = state.q.copy()
    try:
        state.q[state.plan.row[s4[0]], LEFT] = 100.0  # LEFT, LEFT, WAIT at cell 2: proper, -2 + 10 < -1 + 10
        assert not retrieved_task_optimal(state, oracle, s4).any()
    finally:
        state.q[:] = saved


# ---------------------------------------------------------------------- learning curves
@pytest.mark.parametrize("fractions,converged", [
    ([1.0, 0.5, 1.0, 1.0], 30), ([1.0, 1.0, 1.0, 1.0], 10), ([1.0, 1.0, 1.0, 0.5], None), ([], None),
    ([0.5, 0.5, 0.5, 1.0], 40),
])
def test_converged_step_is_the_start_of_the_last_optimal_run(fractions, converged):
    curve = LearningCurve(steps=[10, 20, 30, 40][: len(fractions)], fraction_optimal=fractions)
    assert curve.converged_step == converged
    assert curve.as_record()["converged_step"] == converged


def test_first_optimal_step_is_the_first_point_with_every_start_optimal():
    sim = Simulator.build(RING, RING_TASK)
    oracle = Oracle.build(RING, RING_TASK)
    starts = np.arange(5)
    cfg = LearningConfig(epsilon=1.0, q_init=-100.0)
    full = learn_until_optimal(init_cql(sim, cfg, seed=1), oracle, max_steps=400, eval_every=10, starts=starts,
                               stop_at_optimal=False)
    assert full.steps == list(range(10, 410, 10)) and full.fraction_optimal[-1] == 1.0
    first = next(s for s, f in zip(full.steps, full.fraction_optimal, strict=True) if f == 1.0)
    assert full.first_optimal_step == first > 10
    stopped = learn_until_optimal(init_cql(sim, cfg, seed=1), oracle, max_steps=400, eval_every=10, starts=starts)
    assert stopped.steps[-1] == stopped.first_optimal_step == first  # stops there, same seed, same path


# ---------------------------------------------------------------------- GOL's criteria
@pytest.fixture(scope="module")
def grid_exact():
    """A 3x1 grid, two agents, goal cells at both ends: the exact WVF as a learned table (no symmetries)."""
    world = grid_world(width=3, height=1, goals=[(0, 0), (2, 0)])
    task = grid_task(world, 3)
    penalty = default_penalty(world, task)
    oracle = Oracle.build(world, task, penalty)
    state = init_gol(Simulator.build(world, task, penalty), LearningConfig(), seed=0, termination=False,
                     homogeneity=False)
    state.q[:] = E.exact_table(world, oracle.wvf).q
    return world, oracle, state


def test_the_three_criteria_judge_different_pairs(grid_exact):
    world, oracle, state = grid_exact
    starts = np.flatnonzero(~world.terminated.any(axis=1))
    reachable = goals_reachable_from(world, starts)
    for name in ("all-goals", "reachable-goals", "task"):
        assert criterion_optimal(state, oracle, starts, name).all(), name
    assert criterion_optimal(state, oracle, starts, "all-goals").shape == (len(starts) * world.n_joint_goals,)
    assert criterion_optimal(state, oracle, starts, "reachable-goals").shape == (int(reachable.sum()),)
    assert criterion_optimal(state, oracle, starts, "task").shape == (len(starts),)
    unreachable = np.flatnonzero(~reachable.any(axis=0))
    assert len(unreachable) == 2  # both agents assigned cell 0, or both cell 2
    saved = state.q.copy()
    try:
        g = int(unreachable[0])
        live = ~world.all_terminated
        state.q[state.plan.row[live, g]] = -1.0  # every action ties: the first joint action (both agents W)
        assert not criterion_optimal(state, oracle, starts, "all-goals").all()
        assert criterion_optimal(state, oracle, starts, "reachable-goals").all()
        assert criterion_optimal(state, oracle, starts, "task").all()
        given = criterion_optimal(state, oracle, starts, "reachable-goals", reachable)
        assert np.array_equal(given, criterion_optimal(state, oracle, starts, "reachable-goals"))
    finally:
        state.q[:] = saved
    with pytest.raises(LearningConfigError, match="unknown GOL convergence criterion 'best'"):
        check_criterion("best")


# ---------------------------------------------------------------------- IQL's readings
@pytest.fixture(scope="module")
def two_agent_ring():
    world = ring_world(n_agents=2, ring_size=3, goals=((0,), (0,)), step_reward=-1)
    task = Task.from_rewards(world, [[5], [3]])
    return world, task, Simulator.build(world, task)


def test_iql_observation_is_the_joint_or_the_local_state(two_agent_ring):
    world, _, sim = two_agent_ring
    joint = init_iql(sim, seed=0, observation="joint")
    local = init_iql(sim, seed=0, observation="local")
    assert joint.q.shape == (2, world.n_states, 3) and local.q.shape == (2, 4, 3)
    for s in range(world.n_states):
        for i in range(2):
            assert joint.observation[i, s] == s
            assert local.observation[i, s] == world.joint_states[s, i]
    with pytest.raises(LearningConfigError, match="IQL observation must be one of"):
        init_iql(sim, seed=0, observation="global")


def test_iql_learns_from_its_own_or_the_team_reward(two_agent_ring):
    world, _, sim = two_agent_ring
    own = init_iql(sim, seed=0, reward="own")
    team = init_iql(sim, seed=0, reward="team")
    for i in range(2):
        assert np.array_equal(own.agent_reward[i], sim.agent_task_reward[i])
        assert np.array_equal(team.agent_reward[i], sim.task_reward)
    assert not np.array_equal(own.agent_reward[0], own.agent_reward[1])  # 5 and 3 at the goal
    with pytest.raises(LearningConfigError, match="IQL reward must be one of"):
        init_iql(sim, seed=0, reward="shared")


@pytest.mark.parametrize("reward", ["own", "team"])
def test_iql_estimate_of_q_star_sums_or_averages_the_live_agents(two_agent_ring, reward):
    world, _, sim = two_agent_ring
    state = init_iql(sim, seed=0, reward=reward)
    state.q[0] = np.array([0.0, 1.0, 2.0])  # agent 0: its action index
    state.q[1] = np.array([0.0, 10.0, 20.0])  # agent 1: ten times its action index
    dense = state.dense()
    for s in range(world.n_states):
        for a in range(world.n_actions):
            a0, a1 = (int(x) for x in world.joint_actions[a])
            live = ~world.terminated[s]
            parts = [v for v, alive in ((a0, live[0]), (10 * a1, live[1])) if alive]
            expected = 0.0 if not parts else sum(parts) / (len(parts) if reward == "team" else 1)
            assert dense[s, a] == expected, (s, a)


# ---------------------------------------------------------------------- counters
COUNTING = ring_world(n_agents=1, ring_size=5, goals=((0, 4),), step_reward=-1)
#: From cell 2 an episode needs 3 steps to terminate (two moves, WAIT): with max_episode_steps=2 every
#: episode is truncated after exactly 2 steps.
TWO_STEP = LearningConfig(epsilon=0.5, q_init=-50.0, max_episode_steps=2)


@pytest.mark.parametrize("algorithm", ["gol", "cql", "iql"])
def test_steps_episodes_and_visits_are_counted(algorithm):
    task = Task.from_rewards(COUNTING, [[5, 5]])
    start = [COUNTING.state_index([(2, False)])]
    if algorithm == "gol":
        sim = Simulator.build(COUNTING, task, default_penalty(COUNTING, task), starts=start)
        state = init_gol(sim, TWO_STEP, seed=4, termination=False, homogeneity=False)
        per_step = COUNTING.n_joint_goals  # every joint goal's row updated at every step
    else:
        sim = Simulator.build(COUNTING, task, starts=start)
        state = (init_cql if algorithm == "cql" else init_iql)(sim, TWO_STEP, seed=4)
        per_step = 1
    train(state, 3)
    assert (state.steps, state.episodes, int(state.visits.sum())) == (3, 1, 3 * per_step)
    train(state, 4)
    assert (state.steps, state.episodes, int(state.visits.sum())) == (7, 3, 7 * per_step)
    train(state, 0)
    assert (state.steps, state.episodes) == (7, 3)


def test_an_episode_ends_when_every_agent_is_done():
    """From goal cell 0 WAIT terminates: with epsilon 0 and WAIT valued highest, every episode is one step."""
    task = Task.from_rewards(COUNTING, [[5, 5]])
    sim = Simulator.build(COUNTING, task, starts=[COUNTING.state_index([(0, False)])])
    state = init_cql(sim, LearningConfig(epsilon=0.0, q_init=-50.0, max_episode_steps=100), seed=0)
    state.q[:, WAIT] = 0.0
    state.vmax[:] = 0.0
    train(state, 5)
    assert state.episodes == 5 and state.visits[sim.starts[0], WAIT] == 5


# ---------------------------------------------------------------------- the greedy tie-break
def _draws(values, n=3000, seed=11):
    q = np.array([values], dtype=np.float64)
    amap = np.arange(len(values), dtype=np.int64)
    rng = seed_state(seed)
    counts = np.zeros(len(values), dtype=np.int64)
    for _ in range(n):
        counts[kernels._greedy_random(q, 0, amap, len(values), rng)] += 1
    return counts


def test_greedy_ties_are_broken_uniformly_at_random():
    # each of T tied actions is kept with probability 1/j at the j-th tie and then survives the later ones:
    # (1/j) prod_{m>j} (1 - 1/m) = 1/T; 3000 draws: every count within 5 standard deviations of 3000/T
    for values, tied in (([1, 3, 3, 0, 3], [1, 2, 4]), ([2, 2, 2, 2], [0, 1, 2, 3]), ([0, 7, 1], [1])):
        counts = _draws(values)
        expect = 3000 / len(tied)
        sd = math.sqrt(3000 * (1 / len(tied)) * (1 - 1 / len(tied)))
        assert counts.sum() == 3000 and set(np.flatnonzero(counts)) == set(tied), counts
        assert all(abs(counts[a] - expect) <= 5 * sd + 1e-9 for a in tied), counts


def test_evaluation_greedy_takes_the_first_of_tied_actions():
    q = np.array([[1.0, 3.0, 3.0, 0.0, 3.0]])
    assert kernels._greedy_first(q, 0, np.arange(5, dtype=np.int64), 5) == 1
    assert kernels._greedy_first(q, 0, np.array([4, 3, 2, 1, 0], dtype=np.int64), 5) == 0  # column 4 first


def test_seeded_draws_are_uniform_on_their_range():
    rng = seed_state(3)
    u = np.array([kernels.next_uniform(rng) for _ in range(4000)])
    assert u.min() >= 0.0 and u.max() < 1.0 and abs(u.mean() - 0.5) < 5 * math.sqrt(1 / 12 / 4000)
    idx = np.array([kernels.next_index(rng, 3) for _ in range(3000)])
    assert set(idx) == {0, 1, 2} and all(abs((idx == k).sum() - 1000) < 5 * math.sqrt(3000 * 2 / 9) for k in range(3))


# ---------------------------------------------------------------------- storage labels
def test_storage_labels_name_figure_4s_variants():
    world = grid_world(width=2, height=2, goals=[(0, 0), (1, 1)])
    for (termination, homogeneity), name in {(False, False): "none", (True, False): "termination",
                                             (False, True): "homogeneity", (True, True): "both"}.items():
        assert symmetry_label(termination, homogeneity) == name
        assert storage_plan(world, termination=termination, homogeneity=homogeneity).label == name
    assert task_plan(world).label == "none"


def test_identity_perm_is_the_permutation_of_the_base_joint_goals():
    """Theorem 7 stores each sorted (base) joint goal as itself: its ``perm`` is ``identity_perm``, which acting
    reads without the action map; an unsorted joint goal is read through a non-identity map."""
    world = grid_world(width=2, height=2, goals=[(0, 0), (1, 1)])
    base = np.array([list(g) == sorted(g) for g in world.joint_goals.tolist()])
    assert base.any() and not base.all()
    for termination in (False, True):
        assert storage_plan(world, termination=termination, homogeneity=False).identity_perm == 0
        plan = storage_plan(world, termination=termination, homogeneity=True)
        assert (plan.perm[:, base] == plan.identity_perm).all()
        assert (plan.perm[:, ~base] != plan.identity_perm).all()
    assert task_plan(world).identity_perm == 0
    swaps_only = dataclasses.replace(plan, action_map=np.delete(plan.action_map, plan.identity_perm, axis=0))
    assert swaps_only.identity_perm == -1


# ---------------------------------------------------------------------- analysis pieces
def test_mean_ci_is_students_t_interval():
    m, h, n = A.mean_ci([1, 2, 3, None])
    assert (m, n) == (2.0, 3)
    t2 = 0.95 / math.sqrt(2 * 0.975 * 0.025)  # t_{p, 2} = (2p - 1) / sqrt(2p(1 - p)) in closed form
    assert h == pytest.approx(t2 / math.sqrt(3), rel=1e-12)  # t * s / sqrt(n), s = 1
    assert A.mean_ci([5])[:1] == (5.0,) and math.isnan(A.mean_ci([5])[1])
    assert all(math.isnan(x) for x in A.mean_ci([None, None])[:2]) and A.mean_ci([])[2] == 0


def _fig3b(values: dict[tuple[int, str], list[int | None]]):
    s = E.settings("fig3b", goal_counts=(2, 3), runs=2)
    params = {j.id: j.params for j in E.jobs(s)}
    records = {}
    for job_id, p in params.items():
        v = values[(p["goals"], p["algorithm"])][p["run"]]
        records[job_id] = {"steps_to_optimal": v, "converged": v is not None}
        if p["algorithm"] == "gol":
            records[job_id]["stored_values"] = 42
    return s, records, params


def test_tables_plot_notes_and_report_of_fixed_records(tmp_path):
    s, records, params = _fig3b({(2, "gol"): [4000, 6000], (3, "gol"): [4000, None], (2, "cql"): [4000, 6000],
                                 (3, "cql"): [4000, None], (2, "iql"): [None, None], (3, "iql"): [None, None]})
    lines, series = A.tables(s, A.group(records, params))
    t = math.tan(math.pi * 0.475)  # t_{p, 1} = tan(pi (p - 1/2)) in closed form; s = sqrt(2e6) for 4000, 6000
    assert lines[2] == f"| 2 | gol | 5,000 ± {t * 1000:,.3g} | 2 of 2 (100.0 %) | 2 | 42 |"
    assert lines[3] == f"| 2 | cql | 5,000 ± {t * 1000:,.3g} | 2 of 2 (100.0 %) | 2 | - |"
    assert lines[4] == "| 2 | iql | - | 0 of 2 (0.0 %) | 2 | - |"
    assert lines[5] == "| 3 | gol | 4,000 | 1 of 2 (50.0 %) | 2 | 42 |"
    assert [(p.goals, p.used, p.runs) for p in series["iql"]] == [(2, 0, 2), (3, 0, 2)]
    assert A.coinciding(series) == [("gol", "cql")]
    notes = A.plot_notes(s, series)
    assert "GOL and CQL coincide: identical values in every run at every goal count (drawn side by side)." in notes
    assert "IQL: no run converged at any goal count; it has no mean to plot." in notes
    assert "A point over one run has no interval." in notes
    assert A.possible_range(s, 3) == (2000.0, 5_000_000.0)
    assert A.possible_range(E.settings("fig3a"), 3) == (0.0, 8.0)
    text = A.report(s, records, params, "x.png", "x.provenance.jsonl")
    assert "12 runs of 12;" in text and "![fig3b](x.png)" in text and "| 2 | 100.0 % of 2 | - |" in text
    assert text.endswith("[x.provenance.jsonl](x.provenance.jsonl) (provenance, not part of the result).\n")
    assert A.plot(s, series, tmp_path / "a.png") and A.plot(s, series, tmp_path / "b.png")
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()


def test_a_record_of_another_sweep_is_refused():
    s, records, params = _fig3b({k: [4000, 4000] for k in [(2, "gol"), (3, "gol"), (2, "cql"), (3, "cql"),
                                                             (2, "iql"), (3, "iql")]})
    records["fig3b/goals=9/algorithm=gol/run=0"] = {}
    with pytest.raises(A.RecordError, match="job 'fig3b/goals=9/algorithm=gol/run=0': a record of no job"):
        A.group(records, params)


FAILURE = {"task": "m2", "start": "S0", "step": 0, "s": "S0", "chosen_action": "R", "optimal_action": "L",
           "entry": {"g": "G1", "a": "R", "learned": 1.5, "exact": 1.0, "inferred_learned": 2.5, "inferred_exact": 2.0,
                     "visits": 7, "in_convergence_check": True},
           "optimal_entry": {"g": "G0", "a": "L", "learned": 2.0, "exact": 2.25, "inferred_learned": 2.0,
                             "inferred_exact": 2.25, "visits": 0, "in_convergence_check": False}}


def test_gol_checkpoints_and_failure_examples_of_fixed_records():
    s = E.settings("fig3a", goal_counts=(2,), runs=2, algorithms=("gol",))
    params = {j.id: j.params for j in E.jobs(s)}
    run0, run1 = params
    point = lambda step, n, failures=(): {"step": step, "tasks_inferred": n, "failures": list(failures)}  # noqa: E731
    records = {
        run0: {"tasks_total": 4, "tasks_optimal": 4, "steps_used": 300, "exact_inference_ok": True,
               "checkpoints": {"task": point(100, 3, [FAILURE] * 5), "reachable-goals": point(300, 4)}},
        run1: {"tasks_total": 4, "tasks_optimal": 4, "steps_used": 500, "exact_inference_ok": False,
               "checkpoints": {"task": point(200, 4), "reachable-goals": point(500, 4), "all-goals": point(500, 4)}},
    }
    grouped = A.group(records, params)
    assert A.gol_checkpoints(s, grouped)[2:] == [
        "| 2 | task | 2 of 2 | 1 (50.0 %) | 3.50 of 4 | 150 |",
        "| 2 | reachable-goals | 2 of 2 | 2 (100.0 %) | 4.00 of 4 | 400 |",
        "| 2 | all-goals | 1 of 2 | 1 (100.0 %) | 4.00 of 4 | 500 |"]
    line = f"- at the `task` check, 2 goals, task m2: {describe_failure(FAILURE)}."
    assert A.failure_examples(s, grouped) == [line] * 4  # at most 4 per check
    text = A.report(s, records, params, None)
    assert "in 1 of 2 runs." in text and "Inference failures, with the learned entries they came from:" in text
    assert "![" not in text and "provenance" not in text



def test_the_fig4_report_names_its_variants():
    """Figure 4's report ends its parameters with the variants' meaning (issue 25: the line could be dropped
    without a test failing)."""
    s = E.settings("fig4", goal_counts=(2,), runs=1)
    params = {j.id: j.params for j in E.jobs(s)}
    records = {job_id: {"steps_to_optimal": 1000, "converged": True, "stored_values": 10} for job_id in params}
    text = A.report(s, records, params, None)
    line = ("Variants: none = (termination False, homogeneity False), termination = (termination True, "
            "homogeneity False), homogeneity = (termination False, homogeneity True), both = (termination True, "
            "homogeneity True)")
    assert text.splitlines()[-1] == line
    fig3b = _fig3b({(k, a): [1000, 1000] for k in (2, 3) for a in ("gol", "cql", "iql")})
    assert "Variants:" not in A.report(*fig3b, None)

@pytest.mark.parametrize("change,message", [
    (lambda r: r["checkpoints"]["task"]["failures"].append(FAILURE | {"entry": FAILURE["entry"] | {"learned": "x"}}),
     "'learned' must be a number, got 'x'"),
    (lambda r: r.pop("checkpoints"), "lacks the field 'checkpoints'"),
    (lambda r: r.update(tasks_optimal=5), "tasks_optimal 5 exceeds tasks_total 4"),
    (lambda r: r.update(tasks_optimal=True), "'tasks_optimal' must be an integer >= 0, got True"),
    (lambda r: r["checkpoints"]["task"].pop("step"), "lacks the field checkpoints.'task'.'step'"),
    (lambda r: r["checkpoints"]["task"]["failures"].append({"s": "x"}),
     "lacks the field checkpoints.'task'.failures[1].'task'"),
    (lambda r: r["checkpoints"]["task"]["failures"].append(3), "checkpoints.'task'.failures[1] must be an object"),
])
def test_a_fig3a_record_the_analysis_cannot_read_is_refused(change, message):
    p = {"experiment": "fig3a", "algorithm": "gol"}
    record = {"tasks_total": 4, "tasks_optimal": 4, "steps_used": 10, "exact_inference_ok": True,
              "checkpoints": {"task": {"step": 10, "tasks_inferred": 4, "failures": [{"s": None}]}}}
    A.check_record("j", p, json.loads(json.dumps(record)))
    change(record)
    with pytest.raises(A.RecordError, match="^job 'j': .*" + message.replace("(", r"\(").replace(")", r"\)")
                       .replace("[", r"\[").replace("]", r"\]").replace(".", r"\.")):
        A.check_record("j", p, record)


# ---------------------------------------------------------------------- numba's bounds checks
BOUNDS_SCRIPT = textwrap.dedent("""
    import numpy as np
    from golemm_verify.core.diameter import default_penalty
    from golemm_verify.learning import (LearningConfig, Oracle, Simulator, init_cql, init_gol, init_iql, train,
                                        greedy_optimal)
    from golemm_verify.learning.evaluation import retrieved_task_optimal, task_q_optimal
    from golemm_verify.learning.validation import inferred_optimal
    from golemm_verify.core.worlds import grid_task, grid_world

    world = grid_world(width=3, height=2, goals=[(0, 0), (2, 1)])
    task, other = grid_task(world, 3), grid_task(world, 1)
    penalty = default_penalty(world, task, other)
    cfg = LearningConfig(epsilon=0.3, q_init=-500.0, max_episode_steps=20)
    oracle = Oracle.build(world, task, penalty)
    starts = np.arange(4)
    for t, h in ((False, False), (True, True)):
        gol = train(init_gol(Simulator.build(world, task, penalty), cfg, seed=1, termination=t, homogeneity=h), 3000)
        greedy_optimal(gol, oracle, starts)
        retrieved_task_optimal(gol, oracle, starts)
        inferred_optimal(gol, world, task, other, starts)
    sim = Simulator.build(world, task)
    cql = train(init_cql(sim, cfg, seed=1), 3000)
    task_q_optimal(Oracle.build(world, task), cql.q, starts)
    for obs in ("joint", "local"):
        iql = train(init_iql(sim, cfg, seed=1, observation=obs), 3000)
        greedy_optimal(iql, Oracle.build(world, task), starts)
    print("every kernel ran within bounds")
    iql.observation[0, :] = iql.q.shape[1]  # planted: agent 0 observes one past its table
    try:
        train(iql, 10)
    except IndexError as exc:
        print("planted read caught:", exc)
""")


@pytest.mark.slow  # compiles every kernel afresh with bounds checks: about 15 s of CPU
def test_every_kernel_runs_within_bounds_and_a_planted_read_is_caught(tmp_path):
    pytest.importorskip("numba")
    env = {**os.environ, "NUMBA_BOUNDSCHECK": "1", "NUMBA_CACHE_DIR": str(tmp_path)}  # fresh, checked compiles
    done = subprocess.run([sys.executable, "-c", BOUNDS_SCRIPT], capture_output=True, text=True, env=env,
                          timeout=600)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == ["every kernel ran within bounds", "planted read caught: index is out of bounds"]


# ---------------------------------------------------------------------- defaults and refusals
def test_evaluation_starts_take_the_given_starts_and_seed_zero_by_default():
    from golemm_verify.learning import evaluation_starts

    world = grid_world(width=3, height=2, goals=[(0, 0), (2, 1)])
    given = [int(s) for s in np.flatnonzero(~world.terminated.any(axis=1))[[3, 1]]]
    assert list(evaluation_starts(world, given)) == given
    assert np.array_equal(evaluation_starts(world, count=3), evaluation_starts(world, count=3, seed=0))


def test_eval_every_zero_is_refused_before_training():
    sim = Simulator.build(RING, RING_TASK)
    with pytest.raises(LearningConfigError, match="eval_every must be an integer >= 1, got 0"):
        learn_until_optimal(init_cql(sim, seed=0), Oracle.build(RING, RING_TASK), max_steps=10, eval_every=0,
                            starts=np.arange(5))


def test_init_gol_uses_both_symmetries_by_default():
    world = grid_world(width=2, height=2, goals=[(0, 0), (1, 1)])
    task = grid_task(world, 3)
    assert init_gol(Simulator.build(world, task, default_penalty(world, task)), seed=0).plan.label == "both"


def _splitmix64(state: int) -> tuple[int, float]:
    """SplitMix64 (Steele, Lea and Flood 2014) in Python integers: the new state and a float in [0, 1)."""
    mask = 2**64 - 1
    state = (state + 0x9E3779B97F4A7C15) & mask
    z = state
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & mask
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & mask
    z ^= z >> 31
    return state, (z >> 11) / 2.0**53


def test_the_kernels_random_stream_is_splitmix64_of_the_seed_sequence():
    rng = seed_state(5)
    assert rng.dtype == np.uint64
    state = int(np.random.SeedSequence(5).generate_state(1, dtype=np.uint64)[0])
    for _ in range(5):
        state, expected = _splitmix64(state)
        assert kernels.next_uniform(rng) == expected


def test_iql_steps_must_be_a_count(two_agent_ring):
    _, _, sim = two_agent_ring
    with pytest.raises(LearningConfigError, match="steps must be an integer >= 0, got -1"):
        train(init_iql(sim, seed=0), -1)


def test_agent_specific_rewards_refuse_theorem_7_naming_the_witness():
    from golemm_verify.core.errors import NotHomogeneousError

    world = grid_world(width=3, height=1, goals=[(0, 0), (2, 0)])
    task = Task.from_rewards(world, [[10, 10], [10, -10]])  # agent 1 dislikes cell 2: not interchangeable
    sim = Simulator.build(world, task, default_penalty(world, task))
    with pytest.raises(NotHomogeneousError, match=r"agent rewards are not symmetric under the agent permutation "
                       r"\(1, 0\): agent \d earns -?[\d.]+ at joint state \(\(.*joint action \(.*goal \d") as info:
        init_gol(sim, seed=0, homogeneity=True)
    assert "Theorem 7's reduction does not apply" in str(info.value)
