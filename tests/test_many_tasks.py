"""Judging many tasks from one table (issue 12, point 8): the shortcuts give the definitions' values exactly.

Each shortcut is compared with the definition it replaces, computed the plain way here:

* :func:`~golemm_verify.core.rewards.task_reward` (a world-level background plus each agent's terminal
  rewards) against the sum over agents of Definition 1's per-agent rewards
  (:func:`~golemm_verify.core.rewards.agent_reward_contributions` without a penalty);
* :func:`~golemm_verify.core.inference.goal_reward_shift` (one subtraction per goal of an agent) against the
  difference of the two tasks' goal reward matrices, and its float form against ``astype(float)``;
* the inference kernel's max (largest shifted row maximum first) against the max over every ``(g, a)``;
* a solve sharing the world's layers (:func:`~golemm_verify.core.fastsolve.task_layers`) against one without;
* :func:`~golemm_verify.learning.validation.explain_failure` (integer numerators) against the same
  explanation read with Fractions.
"""

from __future__ import annotations

import dataclasses
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from golemm_verify.core.arithmetic import scaled_integer
from golemm_verify.core.diameter import default_penalty
from golemm_verify.core.errors import GolemmError
from golemm_verify.core.fastsolve import task_layers
from golemm_verify.core.inference import goal_reward_shift, goal_reward_shift_float, live_correction
from golemm_verify.core.rewards import agent_reward_contributions, goal_reward_matrix, scale_for, task_reward
from golemm_verify.core.solve import shared_task_structure, solve_task
from golemm_verify.core.world import Task, World
from golemm_verify.core.worlds import grid_task, grid_world, ring_world
from golemm_verify.instances.strategies import instances, ring_worlds, tasks
from golemm_verify.learning import Oracle, Simulator, init_gol, kernels, train
from golemm_verify.learning.evaluation import goal_indices, row_maxima
from golemm_verify.learning.learners import _run_kernel
from golemm_verify.learning.validation import (
    _goal_rollout_states,
    explain_failure,
    inference_table,
    inferred_attains,
    inferred_optimal,
)


# ====================================================================== team reward
def _team_reward_by_definition(world: World, task: Task):
    den = scale_for(world, *task.all_rewards())
    return sum(p[:, :, 0] for p in agent_reward_contributions(world, task, None, den)), den


def _assert_same_reward(world, task):
    got, den = task_reward(world, task)
    want, want_den = _team_reward_by_definition(world, task)
    assert den == want_den and got.dtype == np.asarray(want).dtype and got.shape == (world.n_states, world.n_actions)
    assert np.array_equal(got, want)


@settings(max_examples=60, deadline=None)
@given(inst=instances(max_agents=3, denominators=(1, 2, 3)))
def test_task_reward_is_the_sum_of_the_agents_rewards(inst):
    _assert_same_reward(inst.world, inst.task)
    _assert_same_reward(inst.world, inst.other_task)


@settings(max_examples=20, deadline=None)
@given(data=st.data())
def test_task_reward_on_rings_with_step_costs(data):
    world = data.draw(ring_worlds(max_ring_size=4))
    _assert_same_reward(world, data.draw(tasks(world, reward_range=(-3, 3), denominators=(1, 4, 7))))


def test_task_reward_by_hand_and_with_python_integers():
    # One agent on a 3-ring, goal cell 0, step cost 1, terminal reward 5/2 (denominator 2).  The agent
    # terminates by WAITing on cell 0 (+5/2); every other move pays the step (-1); terminated, nothing.
    w = ring_world(n_agents=1, ring_size=3, goals=((0,),), step_reward=-1)
    reward, den = task_reward(w, Task.from_rewards(w, [[Fraction(5, 2)]]))
    assert [w.action_label(a) for a in range(w.n_actions)] == [("LEFT",), ("RIGHT",), ("WAIT",)]
    assert den == 2
    assert reward[w.state_index([(0, False)])].tolist() == [-2, -2, 5]
    assert reward[w.state_index([(1, False)])].tolist() == [-2, -2, -2]
    assert reward[w.state_index([(0, True)])].tolist() == [0, 0, 0]
    big = Task.from_rewards(w, [[3 * 10**30]])  # numerators past int64: Python integers, like the definition
    assert task_reward(w, big)[0].dtype == object
    _assert_same_reward(w, big)


# ====================================================================== Theorem 5's shift
@settings(max_examples=40, deadline=None)
@given(inst=instances(max_agents=3, denominators=(1, 3)))
def test_goal_reward_shift_is_the_difference_of_the_goal_reward_matrices(inst):
    world, m1, m2 = inst.world, inst.task, inst.other_task
    want = goal_reward_matrix(world, m2) - goal_reward_matrix(world, m1)
    got = goal_reward_shift(world, m1, m2)
    assert got.shape == want.shape and (got == want).all()
    floats = goal_reward_shift_float(world, m1, m2)
    assert floats.dtype == np.float64 and np.array_equal(floats, want.astype(np.float64))


def test_scaled_integer_refuses_a_denominator_that_is_not_a_multiple():
    assert scaled_integer(Fraction(-3, 4), 12) == -9
    with pytest.raises(ValueError, match="not an integer"):
        scaled_integer(Fraction(1, 3), 4)


# ====================================================================== the inference kernel's max
def _kernel_action_by_definition(q, plan, live, shift, s, goals):
    """argmax_a max_g {q[row, map[a]] + shift added agent by agent}, first on ties: every (g, a) read."""
    n_actions = plan.action_map.shape[1]
    best = np.full(n_actions, -np.inf)
    for g in goals:
        for a in range(n_actions):
            v = q[plan.row[s, g], plan.action_map[plan.perm[s, g], a]]
            for i in range(live.shape[1]):
                if live[s, i]:
                    v += shift[g, i]
            best[a] = max(best[a], v)
    return int(np.argmax(best))


def _returns_by_definition(world, reward, shift, plan, q, starts, goals):
    live = ~world.terminated
    out, proper = np.zeros(len(starts), dtype=np.int64), np.zeros(len(starts), dtype=bool)
    for j, s in enumerate(starts):
        s, total = int(s), 0
        for _ in range(world.n_states + 1):
            if world.all_terminated[s]:
                break
            a = _kernel_action_by_definition(q, plan, live, shift, s, goals)
            total += int(reward[s, a])
            s = int(world.next_state[s, a])
        proper[j] = world.all_terminated[s]
        out[j] = total if proper[j] else 0
    return out, proper


@pytest.mark.parametrize("seed", range(8))
def test_inference_kernel_takes_the_max_over_every_goal_and_action(seed):
    # Float tables whose sums round (tenths, large magnitudes), fractional shifts, ties (values drawn from a
    # few), goal subsets, tables stored with and without Theorem 7's action maps; seeds 6 and 7 tie across
    # goals with different best actions (no shift, as the retrieval of Theorem 1 reads the table).
    rng = np.random.default_rng(seed)
    world = grid_world(width=2, height=2, goals=2, seed=seed % 2)
    task = grid_task(world, 3)
    state = init_gol(Simulator.build(world, task, -20), seed=seed, homogeneity=seed % 2 == 0)
    values = rng.choice([-1e16, -3.3, -0.1, 0.0, 0.1, 0.2, 0.3, 1e16], size=state.q.shape)
    state.q[:] = values if seed < 4 else np.round(values)  # rounding-sensitive, then integers (more ties)
    shift = rng.choice([-0.1, 0.2, 0.7, 1e16, -1e16], size=(world.n_joint_goals, world.n_agents))
    if seed >= 6:
        state.q[:] = rng.random(state.q.shape) < 0.1  # each row's few maxima at different actions
        shift[:] = 0
    goals = np.arange(world.n_joint_goals) if seed % 3 == 0 else np.sort(
        rng.choice(world.n_joint_goals, size=max(1, world.n_joint_goals // 2), replace=False))
    reward = rng.integers(-5, 5, size=(world.n_states, world.n_actions))
    starts = np.flatnonzero(~world.all_terminated)
    plan = state.plan
    got = _run_kernel(kernels.inferred_greedy_returns, world.next_state, world.all_terminated, ~world.terminated,
                      reward, shift, plan.row, plan.perm, plan.action_map, state.q, row_maxima(plan, state.q), starts,
                      world.n_states + 1, goals.astype(np.int64))
    want = _returns_by_definition(world, reward, shift, plan, state.q, starts, goals)
    assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])
    live, row_max = ~world.terminated, row_maxima(plan, state.q)  # the action of every state, not only the visited
    for s in starts:
        assert _run_kernel(kernels._inferred_action, state.q, row_max, plan.row, plan.perm, plan.action_map, live,
                           shift, s, world.n_actions, goals.astype(np.int64)) == \
            _kernel_action_by_definition(state.q, plan, live, shift, s, goals)


def test_row_maxima_refuses_an_action_map_that_is_not_a_permutation():
    world = grid_world(width=2, height=2, goals=2, seed=0)
    state = init_gol(Simulator.build(world, grid_task(world, 3), -20), seed=0)
    broken = state.plan.action_map.copy()
    broken[0, 1] = broken[0, 0]
    with pytest.raises(ValueError, match="not a permutation"):
        row_maxima(dataclasses.replace(state.plan, action_map=broken), state.q)


# ====================================================================== shared layers
def test_a_solve_sharing_the_worlds_layers_equals_one_without():
    world = grid_world(width=3, height=2, goals=3, seed=1)
    shared = shared_task_structure(world)
    for m in [5, 0, 7, 5, 2]:  # a repeated task reads its layers' edges from the shared cache
        task = grid_task(world, m)
        alone, together = solve_task(world, task), solve_task(world, task, shared=shared)
        assert np.array_equal(alone.q_raw, together.q_raw) and np.array_equal(alone.v_raw, together.v_raw)
        assert alone.denominator == together.denominator and alone.sweeps == together.sweeps
    assert shared.edges  # the cache was used
    ring = ring_world(n_agents=1, ring_size=3, goals=((0,),))
    with pytest.raises(GolemmError, match="task layers of"):
        solve_task(ring, Task.from_rewards(ring, [[1]]), shared=task_layers(world))


def test_a_shared_solve_after_a_task_with_another_denominator():
    # The edges carry scaled background rewards: a task with another denominator must not read them.
    world = ring_world(n_agents=2, ring_size=4, goals=((0, 2), (1,)), step_reward=-1)
    shared = shared_task_structure(world)
    for rewards in ([[1, 3], [2]], [[Fraction(1, 3), 3], [2]], [[1, Fraction(-5, 2)], [Fraction(1, 7)]]):
        task = Task.from_rewards(world, rewards)
        plain = solve_task(world, task, method="plain")
        assert np.array_equal(solve_task(world, task, shared=shared).q_raw, plain.q_raw)


# ====================================================================== judging and explaining
def test_one_inference_table_judges_like_the_learner():
    world = grid_world(width=3, height=2, goals=3, seed=1)
    all_tasks = [grid_task(world, m) for m in range(8)]
    penalty = default_penalty(world, all_tasks[-1], *all_tasks, reading="diameter")
    state = train(init_gol(Simulator.build(world, all_tasks[-1], penalty), seed=0), 300)
    table = inference_table(state)
    starts = np.flatnonzero(~world.all_terminated)
    for t in all_tasks:
        v = np.asarray(solve_task(world, t).v_raw)[starts]
        assert np.array_equal(inferred_attains(table, world, all_tasks[-1], t, starts, v),
                              inferred_optimal(state, world, all_tasks[-1], t, starts)[0])


def _explanation_by_fractions(state, oracle, new_task, new_solution, start, evaluated, dense, visits):
    """The explanation read off exact Fractions on every (g, a) of the rollout's states."""
    world = oracle.world
    shift = goal_reward_shift(world, oracle.task, new_task)
    mask = new_solution.optimal_action_mask
    exact_q = oracle.wvf.q  # Fractions
    inside = goal_indices(state)
    s = int(start)
    for t in range(world.n_states + 1):
        if world.all_terminated[s]:
            return None
        corr = live_correction(world, shift, s)
        learned = np.full((world.n_joint_goals, world.n_actions), -np.inf)
        learned[inside] = dense[s][inside] + corr[inside].astype(np.float64)[:, None]
        a = int(np.argmax(learned.max(axis=0)))
        if not mask[s, a]:
            g = int(np.argmax(learned[:, a]))
            optimal = np.flatnonzero(mask[s])
            a_opt = int(optimal[np.argmax(learned.max(axis=0)[optimal])])
            inferred = {int(k): exact_q[s, k] + corr[k] for k in inside}
            g_opt = max(inside, key=lambda k: (inferred[int(k)][a_opt], -k))
            return {"step": t, "a": a, "g": g, "a_opt": a_opt, "g_opt": int(g_opt),
                    "exact": float(exact_q[s, g, a]),
                    "inferred_exact": float(max(inferred[int(k)][a] for k in inside)),
                    "opt_exact": float(exact_q[s, g_opt, a_opt]),
                    "opt_inferred_exact": float(inferred[int(g_opt)][a_opt])}
        s = int(world.next_state[s, a])
    return None


@pytest.mark.parametrize("joint_goals", ["product", "distinct-cells"])
def test_explain_failure_reads_the_exact_values_it_names(joint_goals):
    world = grid_world(width=3, height=2, goals=3, seed=1)
    all_tasks = [grid_task(world, m) for m in range(8)]
    task = all_tasks[-1]
    penalty = default_penalty(world, task, *all_tasks, reading="diameter")
    oracle = Oracle.build(world, task, penalty)
    state = train(init_gol(Simulator.build(world, task, penalty), seed=0, joint_goals=joint_goals), 200)
    starts = np.flatnonzero(~world.all_terminated)
    evaluated = _goal_rollout_states(state, starts)
    dense, visits = state.dense(), state.dense_visits()
    checked = 0
    for t in all_tasks:
        sol = solve_task(world, t)
        for s0 in starts[~inferred_optimal(state, world, task, t, starts, sol)[0]]:
            got = explain_failure(state, oracle, t, sol, int(s0), evaluated, dense=dense, visits=visits)
            want = _explanation_by_fractions(state, oracle, t, sol, int(s0), evaluated, dense, visits)
            if want is None:
                assert got["s"] is None
                continue
            e, o = got["entry"], got["optimal_entry"]
            assert got["step"] == want["step"] and got["chosen_action"] == str(world.action_label(want["a"]))
            assert e["g"] == str(world.joint_goal_label(want["g"]))
            assert o["g"] == str(world.joint_goal_label(want["g_opt"]))
            assert got["optimal_action"] == str(world.action_label(want["a_opt"]))
            assert (e["exact"], e["inferred_exact"]) == (want["exact"], want["inferred_exact"])
            assert (o["exact"], o["inferred_exact"]) == (want["opt_exact"], want["opt_inferred_exact"])
            checked += 1
    assert checked >= 10
