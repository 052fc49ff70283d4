"""The layered solver (golemm_verify.core.fastsolve) against the plain reference solver, entry by entry.

The plain solver (``solve_wvf(method="plain")``) is itself tested against hand
derivations and a naive dict-based solver in ``test_solver.py``; here every
comparison is exact equality of the raw tables (int64 numerators, or float64
bit for bit), never a tolerance.  The tests that show the comparison can fail
plant a wrong reduction and check that the values then differ.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import golemm_verify.core.fastsolve.solver as solver_module
from golemm_verify.core.diameter import default_penalty
from golemm_verify.core.errors import GolemmError, NotHomogeneousError, WorldTooLargeError
from golemm_verify.core.fastsolve import (
    UnsupportedBySolverError,
    layers_of,
    solve_task_layered,
    solve_wvf_layered,
    steps_bound,
    symmetry_problem,
)
from golemm_verify.core.solve import solve_task, solve_wvf, wvf_memory_estimate
from golemm_verify.core.world import Task, World
from golemm_verify.core.worlds import grid_task, grid_world, random_world, ring_world
from golemm_verify.instances.named import NAMED, _built
from golemm_verify.instances.strategies import grid_worlds, instances, is_permutation_equivariant, ring_worlds, tasks


def assert_same(world, task, penalty, arithmetic, **options):
    """Fast (layered) and plain solutions are identical, Q-bar and V-bar, dtype and denominator."""
    plain = solve_wvf(world, task, penalty, arithmetic=arithmetic, method="plain")
    layered = solve_wvf_layered(world, task, penalty, arithmetic=arithmetic, **options)
    fast = layered.to_solution()
    assert fast.q_raw.dtype == plain.q_raw.dtype and fast.denominator == plain.denominator
    assert np.array_equal(fast.v_raw, plain.v_raw), "V-bar differs"
    assert np.array_equal(fast.q_raw, plain.q_raw), "Q-bar differs"
    assert_same_task(world, task, arithmetic, label_setting=options.get("label_setting", "auto"))
    return layered


def assert_same_task(world, task, arithmetic, **options):
    """The default task solve (layered), the layered one with ``options`` and the plain one are identical,
    Q* and V*, dtype and denominator; the layered ``sweeps`` bounds the plain solver's."""
    plain = solve_task(world, task, arithmetic=arithmetic, method="plain")
    for fast in (solve_task(world, task, arithmetic=arithmetic),
                 solve_task_layered(world, task, arithmetic=arithmetic, **options)):
        assert fast.q_raw.dtype == plain.q_raw.dtype and fast.denominator == plain.denominator
        assert np.array_equal(fast.v_raw, plain.v_raw), "V* differs"
        assert np.array_equal(fast.q_raw, plain.q_raw), "Q* differs"
        assert fast.sweeps >= plain.sweeps - 1  # plain's last sweep only confirms the fixed point


# ====================================================================== generated worlds
@settings(max_examples=40)
@given(inst=instances(max_agents=3), arithmetic=st.sampled_from(["exact", "float"]),
       label_setting=st.sampled_from(["auto", False]))
def test_fast_equals_plain_on_generated_worlds(inst, arithmetic, label_setting):
    penalty = default_penalty(inst.world, inst.task, inst.other_task)
    assert_same(inst.world, inst.task, penalty, arithmetic, label_setting=label_setting)


@settings(max_examples=25)
@given(data=st.data(), coupled=st.booleans(), arithmetic=st.sampled_from(["exact", "float"]))
def test_fast_equals_plain_on_homogeneous_worlds(data, coupled, arithmetic):
    """Homogeneous 2-3 agent worlds with symmetric tasks: Theorem 7's reduction is used and exact."""
    inst = data.draw(instances(min_agents=2, max_agents=3, homogeneous=True, coupled=coupled, symmetric=True))
    assert is_permutation_equivariant(inst.world)
    penalty = default_penalty(inst.world, inst.task)
    layered = assert_same(inst.world, inst.task, penalty, arithmetic, symmetry=True)
    assert layered.symmetry


@settings(max_examples=25)
@given(data=st.data(), homogeneous=st.booleans())
def test_symmetry_switches_itself_off(data, homogeneous):
    """``symmetry='auto'`` uses Theorem 7 exactly when its check passes; values equal the plain ones."""
    inst = data.draw(instances(min_agents=2, max_agents=3, homogeneous=homogeneous))
    layered = assert_same(inst.world, inst.task, default_penalty(inst.world, inst.task), "exact")
    assert layered.symmetry == (symmetry_problem(inst.world, inst.task) is None)
    if not homogeneous and inst.world.local_states[0] != inst.world.local_states[1]:
        assert not layered.symmetry


@settings(max_examples=15)
@given(world=st.one_of(ring_worlds(), grid_worlds()), data=st.data())
def test_fast_equals_plain_on_builder_worlds(world, data):
    task = data.draw(tasks(world))
    assert_same(world, task, default_penalty(world, task), data.draw(st.sampled_from(["exact", "float"])))


# ====================================================================== named instances
@pytest.mark.parametrize("name", [inst.name for inst in NAMED])
def test_fast_equals_plain_on_named_instances(name):
    world, task, other = _built(name)
    for t in (task, other):
        for arithmetic in ("exact", "float"):
            assert_same(world, t, default_penalty(world, task, other), arithmetic)


@pytest.mark.parametrize("n_agents, size, goals", [(2, 4, 3), (3, 3, 3)])
def test_fast_equals_plain_on_grids(n_agents, size, goals):
    """Section 4's grid (equivariant: Theorem 7 is used) with a symmetric and an asymmetric-goal task."""
    world = grid_world(width=size, height=size, goals=goals, n_agents=n_agents, seed=1)
    for mask in (1, (1 << goals) - 1):
        task = grid_task(world, mask)
        layered = assert_same(world, task, default_penalty(world, task), "exact")
        assert layered.symmetry
        assert layered.solved_columns < sum(layers_of(world).n_goals[m] for m in layered.layers.states)


def test_fast_method_of_solve_wvf():
    world, task, other = _built("random-2x3-seed0")
    penalty = default_penalty(world, task, other)
    fast = solve_wvf(world, task, penalty, method="fast")
    plain = solve_wvf(world, task, penalty, method="plain")
    assert np.array_equal(fast.q_raw, plain.q_raw) and fast.sweeps >= 1
    with pytest.raises(GolemmError, match="method must be"):
        solve_wvf(world, task, penalty, method="quick")
    with pytest.raises(GolemmError, match="method must be"):
        solve_task(world, task, method="quick")


def test_the_layered_solver_is_the_default(monkeypatch):
    """``solve_task`` and ``solve_wvf`` without ``method`` run the layered solver (planted: it fails)."""
    world, task, other = _built("ring-2x3")

    def planted(*args, **kwargs):
        raise RuntimeError("layered solver called")

    monkeypatch.setattr(solver_module, "solve_task_layered", planted)
    monkeypatch.setattr(solver_module, "solve_wvf_layered", planted)
    import golemm_verify.core.fastsolve as fastsolve

    monkeypatch.setattr(fastsolve, "solve_task_layered", planted)
    monkeypatch.setattr(fastsolve, "solve_wvf_layered", planted)
    with pytest.raises(RuntimeError, match="layered solver called"):
        solve_task(world, task)
    with pytest.raises(RuntimeError, match="layered solver called"):
        solve_wvf(world, task, default_penalty(world, task, other))
    solve_task(world, task, method="plain")  # the reference does not use it


def test_layered_sweeps_bound_the_steps_of_every_value():
    """``sweeps`` of a layered solve is the float error bound's L: at least the steps of the longest
    optimal path, counted by following greedy actions (a planted bound one short is caught)."""
    world = grid_world(width=3, height=2, goals=[(0, 0), (2, 1)], n_agents=2, seed=0)
    task = grid_task(world, 3)
    sol = solve_task(world, task)
    longest = 0
    for s in range(world.n_states):
        steps, state = 0, s
        while not world.all_terminated[state]:
            state = int(world.next_state[state, int(sol.optimal_actions(state)[0])])
            steps += 1
        longest = max(longest, steps)
    assert longest <= sol.sweeps == steps_bound(layers_of(world, goal_axis=False))


# ====================================================================== hand-derived values
def _positive_edge_world() -> World:
    """One agent, live states 0 and 1, goal 2: 'x' enters the goal from either; 'y' goes 0 -> 1 paying +3
    and 1 -> 0 paying -10 (the cycle pays -7 < 0, a valid world).

    By hand, with R_hat(2) = 5: V(1) = max(5, -10 + V(0)) = 5 and V(0) = max(5, 3 + V(1)) = 8.  A
    label-setting pass (valid only for internal rewards <= 0) settles 0 at its exit value 5 and never
    revisits it, so this layer must be swept.
    """
    return World.from_tables(
        name="positive edge", local_states=[[0, 1, 2]], actions=[["x", "y"]], goals=[[2]],
        joint_states=[[0], [1], [2]], next_state=[[2, 1], [2, 0], [2, 2]],
        background_reward=[[[0], [3]], [[0], [-10]], [[0], [0]]],
    )


def test_positive_internal_reward_uses_sweeps_and_matches_hand_values():
    world = _positive_edge_world()
    task = Task.from_rewards(world, [[5]])
    layered = assert_same(world, task, -100, "exact")
    assert layered.bellman_ford_layers == 1 and layered.label_setting_layers == 0
    assert [layered.value(s, 0) for s in range(3)] == [Fraction(8), Fraction(5), Fraction(0)]


def test_three_agent_values_by_hand():
    """Three independent agents, each at 0 with 'to1' / 'to2' entering goal 1 / goal 2 in one step.

    Entering a goal pays R_hat (assigned goal) or the penalty instead of the background reward, so with
    R_hat = (3, 7) for every agent and penalty -50, V-bar(s, g) = sum over live agents of R_hat(g^i)
    (each takes the action to its assigned goal); a terminated agent contributes 0 whatever g^i (Theorem 6).
    """
    world = World.from_tables(
        name="three lines", local_states=[[0, 1, 2]] * 3, actions=[["to1", "to2"]] * 3, goals=[[1, 2]] * 3,
        joint_states=[[a, b, c] for a in range(3) for b in range(3) for c in range(3)],
        next_state=[[_index([1 if x == 0 and act == 0 else 2 if x == 0 else x
                             for x, act in zip(s, acts, strict=True)])
                     for acts in [(p, q, r) for p in range(2) for q in range(2) for r in range(2)]]
                    for s in [(a, b, c) for a in range(3) for b in range(3) for c in range(3)]],
        background_reward=np.zeros((27, 8, 3), dtype=np.int64),
    )
    task = Task.from_rewards(world, [[3, 7]] * 3)
    layered = solve_wvf_layered(world, task, -50)
    goal = world.joint_goal_index
    assert layered.value(0, goal([0, 1, 1])) == 3 + 7 + 7
    assert layered.value(_index([0, 2, 0]), goal([1, 0, 0])) == 7 + 3  # agent 1 done: its goal is irrelevant
    assert layered.value(_index([0, 2, 0]), goal([1, 1, 0])) == 7 + 3
    assert layered.symmetry
    assert_same(world, task, -50, "exact")


def _index(s) -> int:
    return s[0] * 9 + s[1] * 3 + s[2]


# ====================================================================== the checks can fail
def test_comparison_fails_when_a_reduction_is_forced_where_it_does_not_hold(monkeypatch):
    """Planted bug: Theorem 7 used on identical agents with an asymmetric task; the values then differ."""
    world = grid_world(width=3, height=2, goals=[(0, 0), (2, 1)], n_agents=2)
    task = Task.from_rewards(world, [[1, 0], [0, 1]])
    assert "different terminal rewards" in symmetry_problem(world, task)
    monkeypatch.setattr(solver_module, "symmetry_problem", lambda w, t: None)
    with pytest.raises(AssertionError, match="differs"):
        assert_same(world, task, default_penalty(world, task), "exact")


def test_comparison_fails_when_label_setting_runs_on_a_positive_reward(monkeypatch):
    """Planted bug: the label-setting pass where an internal reward is > 0 gives wrong values."""
    world = _positive_edge_world()
    monkeypatch.setattr(solver_module.K, "bellman_ford",
                        lambda *args: solver_module.K.label_setting(*args) or 1)
    with pytest.raises(AssertionError, match="differs"):
        assert_same(world, Task.from_rewards(world, [[5]]), -100, "exact")


# ====================================================================== bad input
def test_theorem_7_refused_on_heterogeneous_agents():
    world = ring_world(n_agents=2, ring_size=3, goals=((0, 2), (1,)))
    task = Task.from_rewards(world, [[1, 3], [2]])
    with pytest.raises(NotHomogeneousError, match="do not share local states, actions and goals"):
        solve_wvf_layered(world, task, -100, symmetry=True)
    coupled = random_world(n_agents=2, n_local_states=3, n_actions=2, goals_per_agent=2, seed=0)
    with pytest.raises(NotHomogeneousError, match="Theorem 7"):
        solve_wvf_layered(coupled, Task.from_rewards(coupled, [[1, 1], [1, 1]]), -100, symmetry=True)
    assert not solve_wvf_layered(world, task, -100).symmetry


def test_memory_budget_refused_before_allocation():
    world = grid_world(width=3, height=3, goals=3, n_agents=2)
    task = grid_task(world, 7)
    with pytest.raises(WorldTooLargeError, match=r"needs about .* GiB \([\d,]+ bytes\), over the budget"):
        solve_wvf_layered(world, task, -1000, memory_budget=10_000)
    with pytest.raises(WorldTooLargeError, match="materialising Q-bar"):
        solve_wvf_layered(world, task, -1000).to_solution(memory_budget=10_000)


def test_default_solve_wvf_refused_before_allocation(monkeypatch):
    """The default (layered) ``solve_wvf`` checks its whole need, materialised Q-bar included, first."""
    world = grid_world(width=3, height=3, goals=3, n_agents=2)
    task = grid_task(world, 7)
    needed = wvf_memory_estimate(world)
    assert needed >= world.n_states * world.n_joint_goals * (world.n_actions + 1) * 8
    monkeypatch.setattr(solver_module, "_solve_layers", lambda *a, **k: pytest.fail("allocated before the check"))
    with pytest.raises(WorldTooLargeError, match=r"needs about .* GiB, over the budget"):
        solve_wvf(world, task, -1000, memory_budget=needed - 1)


def test_memory_refusal_names_the_budget_needed_and_the_largest_grid_that_fits():
    """The largest fitting setting is checked against worlds actually built, not against the closed form."""
    from golemm_verify.core.fastsolve.solver import exclusive_layer_sizes, layered_memory_estimate

    fits = grid_world(width=3, height=3, goals=3, n_agents=2)  # 9 cells
    too_big = grid_world(width=5, height=2, goals=3, n_agents=2)  # 10 cells
    budget = layered_memory_estimate(fits, symmetry=True)
    assert layered_memory_estimate(too_big, symmetry=True) > budget
    world = grid_world(width=4, height=4, goals=3, n_agents=2)
    needed = layered_memory_estimate(world, symmetry=True)
    with pytest.raises(WorldTooLargeError) as info:
        solve_wvf_layered(world, grid_task(world, 7), -1000, memory_budget=budget)
    message = str(info.value)
    assert f"({needed:,} bytes)" in message and f"memory_budget >= {needed:,}" in message
    assert "with 2 agents and 3 goals at most 9 cells (e.g. a 3x3 grid)" in message
    solve_wvf_layered(fits, grid_task(fits, 7), -1000, memory_budget=budget)  # and that one does fit
    # fewer goals on the same 16 cells: 2 goals fit a budget between the 2- and 3-goal estimates
    two = grid_world(width=4, height=4, goals=2, n_agents=2)
    budget = layered_memory_estimate(two, symmetry=True)
    with pytest.raises(WorldTooLargeError, match="on these 16 cells at most 2 goals"):
        solve_wvf_layered(world, grid_task(world, 7), -1000, memory_budget=budget)
    # the layer sizes behind the closed form, against the grid's own state count
    from golemm_verify.core.worlds.grid import grid_joint_state_count

    for n, f, k in ((2, 9, 3), (3, 6, 4), (4, 9, 4)):
        total = sum(math.comb(n, t) * c for t, c in enumerate(exclusive_layer_sizes(f, k, n)))
        assert total == grid_joint_state_count(f, 1, k, n)


def test_memory_refusal_of_a_world_without_cells_names_the_budget_only():
    world = random_world(n_agents=2, n_local_states=3, n_actions=2, goals_per_agent=2, seed=0)
    task = Task.from_rewards(world, [[1, -1], [2, 0]])
    with pytest.raises(WorldTooLargeError, match=r"needs memory_budget >= [\d,]+$"):
        solve_wvf_layered(world, task, -100, memory_budget=100)


def test_bad_options_refused():
    world, task, _ = _built("ring-2x3")
    with pytest.raises(GolemmError, match="symmetry must be"):
        solve_wvf_layered(world, task, -100, symmetry="yes")
    with pytest.raises(GolemmError, match="label_setting must be"):
        solve_wvf_layered(world, task, -100, label_setting=True)


def test_int64_overflow_falls_back_to_plain():
    world = ring_world(n_agents=1, ring_size=3, goals=((0,),), step_reward=-1)
    task = Task.from_rewards(world, [[2**60]])
    with pytest.raises(UnsupportedBySolverError, match="overflow int64"):
        solve_wvf_layered(world, task, -(2**61))
    fast = solve_wvf(world, task, -(2**61), method="fast")
    plain = solve_wvf(world, task, -(2**61))
    assert (fast.v == plain.v).all()


# ====================================================================== world tables unchanged
@pytest.mark.parametrize("build", [
    lambda: grid_world(width=3, height=3, goals=3, n_agents=2, step_reward="-0.01"),
    lambda: grid_world(width=3, height=3, goals=3, n_agents=3, seed=1, step_reward="-1/2"),
    lambda: ring_world(n_agents=2, ring_size=4, goals=((0, 2), (0, 2)), shared_ring=True),
    *[(lambda inst=inst: _built(inst.name)[0]) for inst in NAMED],
])
def test_world_tables_as_from_fractions(build):
    """Integer reward tables (the fast build path) equal those read from the rewards as Fractions."""
    world = build()
    again = World.from_tables(
        name=world.name, local_states=world.local_states, actions=world.actions, goals=world.goals,
        joint_states=world.joint_states, next_state=world.next_state,
        background_reward=world.background_reward, homogeneous=world.homogeneous,
    )
    assert np.array_equal(again.reward_numerator, world.reward_numerator)
    assert again.reward_numerator.dtype == world.reward_numerator.dtype
    assert again.reward_denominator == world.reward_denominator


def test_integer_numerators_over_a_denominator_are_reduced():
    kwargs = dict(name="w", local_states=[[0, 1]], actions=[["go"]], goals=[[1]], joint_states=[[0], [1]],
                  next_state=[[1], [1]])
    world = World.from_tables(**kwargs, background_reward=np.array([[[-4]], [[0]]]), reward_denominator=6)
    assert (world.reward_denominator, int(world.reward_numerator[0, 0, 0])) == (3, -2)  # -4/6 = -2/3
    with pytest.raises(GolemmError, match="reward_denominator must be a positive int"):
        World.from_tables(**kwargs, background_reward=np.array([[[-4]], [[0]]]), reward_denominator=0)


# ====================================================================== without numba
_FALLBACK_CODE = """
import sys, warnings
{block}
warnings.simplefilter("always")
import numpy as np
from golemm_verify.core._jit import HAVE_NUMBA
from golemm_verify.core.worlds import grid_world, grid_task
from golemm_verify.core.solve import solve_task, solve_wvf
w = grid_world(width=3, height=2, goals=2, n_agents=2)
t = grid_task(w, 3)
for ar in ('exact', 'float'):
    a, b = solve_wvf(w, t, -100, arithmetic=ar), solve_wvf(w, t, -100, arithmetic=ar, method='plain')
    assert np.array_equal(a.q_raw, b.q_raw), ar
    a, b = solve_task(w, t, arithmetic=ar), solve_task(w, t, arithmetic=ar, method='plain')
    assert np.array_equal(a.q_raw, b.q_raw), ar
np.save(sys.stdout.buffer, solve_wvf(w, t, -100).q_raw)
print(HAVE_NUMBA, file=sys.stderr)
"""


@pytest.mark.parametrize("block, env", [
    ("sys.modules['numba'] = None  # numba made unimportable", {}),
    ("", {"GOLEMM_NO_NUMBA": "1"}),
])
def test_kernels_run_as_plain_python_and_say_so(block, env):
    """Without numba the same kernels run as Python, give the plain solver's values (and this process's
    compiled ones), and one SlowFallbackWarning names the cost and the fix."""
    import io

    code = _FALLBACK_CODE.format(block=block)
    out = subprocess.run([sys.executable, "-c", code], env=dict(os.environ, **env), capture_output=True,
                         timeout=300)
    stderr = out.stderr.decode()
    assert out.returncode == 0, stderr
    assert stderr.strip().endswith("False")
    assert stderr.count("SlowFallbackWarning") == 1, stderr
    assert "plain Python" in stderr and "slower" in stderr and "pip install 'numba" in stderr
    world = grid_world(width=3, height=2, goals=2, n_agents=2)
    compiled = solve_wvf(world, grid_task(world, 3), -100)
    assert np.array_equal(np.load(io.BytesIO(out.stdout)), compiled.q_raw)


def test_no_fallback_warning_with_numba():
    """The warning is the fallback's alone: an ordinary import (numba installed) is silent."""
    code = ("import warnings; warnings.simplefilter('error'); import golemm_verify.core.fastsolve, "
            "golemm_verify.learning")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300,
                         env={k: v for k, v in os.environ.items() if k != "GOLEMM_NO_NUMBA"})
    assert out.returncode == 0, out.stderr
