"""Zero-shot judgement without a solve per task (:class:`TaskOptima`, :func:`judge_inference`) against the
reference (:func:`inferred_optimal`, an exact solve of every task).

Both answer "does the inferred policy attain ``V*_M2`` from this start" with exact returns; they must agree
start by start on every task, for tables at every stage of learning, for penalties at and far above
Definition 1's bound (where the exact WVF's inference is suboptimal and the fast path must fall back to a
solve), and for task pairs whose reward ranges differ.
"""

from __future__ import annotations

import numpy as np
import pytest

from golemm_verify import Task
from golemm_verify.core.diameter import default_penalty
from golemm_verify.core.worlds import grid_task, grid_world, ring_world
from golemm_verify.learning import Oracle, Simulator, evaluation_starts, init_gol, train
from golemm_verify.learning.experiments import exact_table
from golemm_verify.learning.validation import (
    TaskOptima,
    inferred_optimal,
    judge_inference,
    zero_shot_report,
)


def _agree(state, oracle, tasks, starts) -> int:
    """Assert start-by-start agreement on every task; the number of tasks the fast path had to solve."""
    optima = TaskOptima.build(oracle, starts)
    solved = 0
    for t in tasks:
        fast, was_solved = judge_inference(state, optima, t)
        reference, _ = inferred_optimal(state, oracle.world, oracle.task, t, starts)
        assert np.array_equal(fast, reference), t.name
        solved += was_solved
    return solved


@pytest.mark.parametrize("steps", [0, 50, 5_000, 60_000])
def test_fast_judgement_agrees_with_exact_solves_while_learning(steps):
    world = grid_world(width=3, height=2, goals=3, seed=1)
    tasks = [grid_task(world, m) for m in range(8)]
    task = tasks[-1]
    penalty = default_penalty(world, task, *tasks, reading="diameter")
    oracle = Oracle.build(world, task, penalty)
    state = train(init_gol(Simulator.build(world, task, penalty), seed=3), steps)
    _agree(state, oracle, tasks, evaluation_starts(world))


def test_fast_judgement_falls_back_to_a_solve_where_the_bounds_do_not_meet():
    # A penalty far above Definition 1's bound: the exact WVF's inferred policy can then miss V*_M2, so the
    # upper bound is not met by any policy at hand and the task must be solved.
    world = grid_world(width=3, height=2, goals=3, seed=1)
    tasks = [grid_task(world, m) for m in range(8)]
    task = tasks[-1]
    oracle = Oracle.build(world, task, -1)
    table = exact_table(world, oracle.wvf)
    solved = _agree(table, oracle, tasks, evaluation_starts(world))
    assert solved > 0
    state = train(init_gol(Simulator.build(world, task, -1), seed=0), 2_000)
    _agree(state, oracle, tasks, evaluation_starts(world))


def test_fast_judgement_agrees_on_tasks_with_other_reward_ranges():
    world = ring_world(n_agents=2, ring_size=4, goals=((0, 2), (1,)))
    m1 = Task.from_rewards(world, [[1, 3], [2]])
    others = [Task.from_rewards(world, r) for r in ([[5, -5], [2]], [[-7, 1], [9]], [[1, 3], [2]],
                                                     [[0.5, 0.25], [-1]])]
    penalty = default_penalty(world, m1, *others)
    oracle = Oracle.build(world, m1, penalty)
    starts = np.flatnonzero(~world.all_terminated)  # also states where one agent is done (its shift is 0)
    for steps in (0, 300, 20_000):
        state = train(init_gol(Simulator.build(world, m1, penalty), seed=5, homogeneity=False), steps)
        _agree(state, oracle, others, starts)
    assert _agree(exact_table(world, oracle.wvf), oracle, others, starts) == 0  # Theorem 5: no solve needed


def test_report_is_the_same_with_and_without_solves():
    world = grid_world(width=3, height=2, goals=3, seed=1)
    tasks = [grid_task(world, m) for m in range(8)]
    task = tasks[-1]
    penalty = default_penalty(world, task, *tasks, reading="diameter")
    oracle = Oracle.build(world, task, penalty)
    starts = evaluation_starts(world)
    state = train(init_gol(Simulator.build(world, task, penalty), seed=0), 200)
    fast = zero_shot_report(state, oracle, tasks, starts)
    reference = zero_shot_report(state, oracle, tasks, starts, reference=True)
    assert [z.as_record() for z in fast] == [z.as_record() for z in reference]
    assert any(z.failures for z in fast)


def test_task_optima_needs_the_world_value_function():
    world = grid_world(width=3, height=2, goals=2, seed=1)
    with pytest.raises(ValueError, match="penalty"):
        TaskOptima.build(Oracle.build(world, grid_task(world, 3)), evaluation_starts(world))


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


@pytest.mark.parametrize("seed", range(6))
def test_inference_kernel_follows_the_rollout_on_random_tables(seed):
    # Random tables give policies that loop, end, and share states between starts; the kernel computes each
    # state once, the naive rollout walks every start to the end.
    from golemm_verify.core.rewards import task_reward
    from golemm_verify.learning import kernels
    from golemm_verify.learning.learners import _run_kernel
    from golemm_verify.learning.validation import zero_shot_shift

    world = grid_world(width=3, height=2, goals=3, seed=1)
    tasks = [grid_task(world, m) for m in range(8)]
    state = init_gol(Simulator.build(world, tasks[-1], -20), seed=seed, homogeneity=seed % 2 == 0)
    rng = np.random.default_rng(seed)
    state.q[:] = rng.integers(-4, 2, size=state.q.shape)  # integers: ties too
    new = tasks[seed]
    reward, _ = task_reward(world, new)
    shift = zero_shot_shift(world, tasks[-1], new).astype(np.float64)
    starts = np.flatnonzero(~world.all_terminated)
    goals = np.arange(world.n_joint_goals, dtype=np.int64)
    got = _run_kernel(kernels.inferred_greedy_returns, world.next_state, world.all_terminated, ~world.terminated,
                      np.ascontiguousarray(reward, dtype=np.int64), shift, state.plan.row, state.plan.perm,
                      state.plan.action_map, state.q, starts, world.n_states + 1, goals)
    want = _naive_inferred_returns(world, reward, shift, state.plan, state.q, starts, goals)
    assert np.array_equal(got[1], want[1]) and np.array_equal(got[0], want[0])
    assert 0 < want[1].sum() < len(starts) or seed  # the first table has both kinds of rollout
