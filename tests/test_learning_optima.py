"""The zero-shot inference rollouts (Theorem 5, proof form) and their judgement, against the definition.

:func:`~golemm_verify.learning.kernels.inferred_greedy_returns` computes each state's inferred action and
return-to-go once per task; a naive rollout of every start (up to ``n_states + 1`` steps) must give the same
returns and the same verdict on ending.  The streamed judgement of the experiments (:func:`optimal_start_returns`,
:func:`inferred_attains`) must agree with the judgement from held solutions.
"""

from __future__ import annotations

import numpy as np
import pytest

from golemm_verify.core.diameter import default_penalty
from golemm_verify.core.solve import solve_task
from golemm_verify.core.worlds import grid_task, grid_world
from golemm_verify.learning import Oracle, Simulator, evaluation_starts, init_gol, train
from golemm_verify.learning.validation import (
    inferred_attains,
    inferred_optimal,
    optimal_start_returns,
    zero_shot_report,
)


def test_streamed_judgement_agrees_with_held_solutions():
    world = grid_world(width=3, height=2, goals=3, seed=1)
    tasks = [grid_task(world, m) for m in range(8)]
    task = tasks[-1]
    penalty = default_penalty(world, task, *tasks, reading="diameter")
    oracle = Oracle.build(world, task, penalty)
    starts = evaluation_starts(world)
    solutions = [solve_task(world, t) for t in tasks]
    optima = optimal_start_returns(world, tasks, starts)
    for steps in (0, 200, 20_000):
        state = train(init_gol(Simulator.build(world, task, penalty), seed=0), steps)
        held = zero_shot_report(state, oracle, tasks, starts, solutions=solutions)
        assert [z.as_record() for z in zero_shot_report(state, oracle, tasks, starts)] == \
            [z.as_record() for z in held]
        for t, v, z in zip(tasks, optima, held, strict=True):
            assert np.array_equal(inferred_attains(state, world, task, t, starts, v), z.optimal)
            assert np.array_equal(inferred_optimal(state, world, task, t, starts)[0], z.optimal)
        if steps == 200:
            assert any(z.failures for z in held) and not all(z.all_optimal for z in held)


def _naive_inferred_returns(world, reward, shift, plan, q, starts, goals):
    """The rollout read off the definition: follow the inferred action up to ``n_states + 1`` steps."""
    out, proper = np.zeros(len(starts), dtype=np.int64), np.zeros(len(starts), dtype=bool)
    live = ~world.terminated
    for j, s in enumerate(starts):
        s, total = int(s), 0
        for _ in range(world.n_states + 1):
            if world.all_terminated[s]:
                break
            values = [max(q[plan.row[s, g], plan.action_map[plan.perm[s, g], a]] + sum(
                shift[g, i] for i in range(world.n_agents) if live[s, i]) for g in goals)
                for a in range(world.n_actions)]
            a = int(np.argmax(values))
            total += int(reward[s, a])
            s = int(world.next_state[s, a])
        proper[j] = world.all_terminated[s]
        out[j] = total if proper[j] else 0
    return out, proper


@pytest.mark.parametrize("seed,steps", [(0, None), (1, None), (2, 300), (3, 3_000)])
def test_inference_kernel_follows_the_rollout(seed, steps):
    # Random and partly learned tables give policies that loop, end, and share states between starts; the
    # kernel computes each state once, the naive rollout walks every start to the end.
    from golemm_verify.core.rewards import task_reward
    from golemm_verify.learning import kernels
    from golemm_verify.learning.evaluation import row_maxima
    from golemm_verify.learning.learners import _run_kernel
    from golemm_verify.learning.validation import zero_shot_shift

    world = grid_world(width=2, height=2, goals=2, seed=1)
    tasks = [grid_task(world, m) for m in range(4)]
    state = init_gol(Simulator.build(world, tasks[-1], -20), seed=seed, homogeneity=seed % 2 == 0)
    if steps is None:
        state.q[:] = np.random.default_rng(seed).integers(-4, 2, size=state.q.shape)  # integers: ties too
    else:
        train(state, steps)
    new = tasks[seed]
    reward, _ = task_reward(world, new)
    shift = zero_shot_shift(world, tasks[-1], new).astype(np.float64)
    starts = np.flatnonzero(~world.all_terminated)
    goals = np.arange(world.n_joint_goals, dtype=np.int64)
    got = _run_kernel(kernels.inferred_greedy_returns, world.next_state, world.all_terminated, ~world.terminated,
                      np.ascontiguousarray(reward, dtype=np.int64), shift, state.plan.row, state.plan.perm,
                      state.plan.action_map, state.q, row_maxima(state.plan, state.q), starts,
                      world.n_states + 1, goals)
    want = _naive_inferred_returns(world, reward, shift, state.plan, state.q, starts, goals)
    assert np.array_equal(got[1], want[1]) and np.array_equal(got[0], want[0])
    if steps == 300:
        assert 0 < want[1].sum() < len(starts)  # rollouts that end and rollouts that loop


@pytest.mark.parametrize("seed,steps", [(0, None), (2, 300)])
def test_goal_greedy_kernel_follows_the_rollout(seed, steps):
    # The convergence check's kernel: the greedy policy of each joint goal, memoised per goal, against a
    # naive rollout of every (start, goal) up to n_states + 1 steps.
    from golemm_verify.learning import kernels
    from golemm_verify.learning.learners import _run_kernel

    world = grid_world(width=2, height=2, goals=2, seed=1)
    task = grid_task(world, 3)
    oracle = Oracle.build(world, task, -20)
    state = init_gol(Simulator.build(world, task, -20), seed=seed, homogeneity=seed % 2 == 0)
    if steps is None:
        state.q[:] = np.random.default_rng(seed).integers(-4, 2, size=state.q.shape)
    else:
        train(state, steps)
    plan, reward = state.plan, oracle.wvf_reward_num
    starts = np.flatnonzero(~world.all_terminated)
    got = _run_kernel(kernels.gol_greedy_returns, world.next_state, world.all_terminated, reward,
                      world.joint_goals, plan.row, plan.perm, plan.action_map, state.q, starts, world.n_states + 1)
    want = np.zeros(got[0].shape, dtype=np.int64), np.zeros(got[1].shape, dtype=bool)
    for j, s0 in enumerate(starts):
        for g in range(world.n_joint_goals):
            s, total = int(s0), 0
            for _ in range(world.n_states + 1):
                if world.all_terminated[s]:
                    break
                a = int(np.argmax([state.q[plan.row[s, g], plan.action_map[plan.perm[s, g], b]]
                                   for b in range(world.n_actions)]))
                total += sum(int(reward[i, s, a, world.joint_goals[g, i]]) for i in range(world.n_agents))
                s = int(world.next_state[s, a])
            want[1][j, g] = world.all_terminated[s]
            want[0][j, g] = total if want[1][j, g] else 0
    assert np.array_equal(got[1], want[1]) and np.array_equal(got[0], want[0])
    if steps == 300:
        assert 0 < want[1].sum() < want[1].size
