"""What `learn` spends on zero-shot validation of a barely trained GOL table: judging against explaining.

Side by side in one process, for one learned table (GOL after a few steps, so that nearly every task fails):
the exact solve of every task, the judgement of every task's inferred policy, the explanation of every failure
the way `learn` did it before (every failing task, three starts each, the dense tables rebuilt per failure),
and the bounded explanation of :func:`golemm_verify.learning.validation.zero_shot_report` (the first
``EXPLAINED_TASKS`` failing tasks, dense tables built once); and the inference rollouts of every task by
the kernel as it was (every start walked ``n_states + 1`` steps, goals inside actions) against the kernel
now (each state's inferred action and return-to-go computed once per task), checked equal.  Run
``python benchmarks/bench_learn_explain.py [--grid 3x3] [--goals 6]``; CPU seconds depend on the machine,
the ratios less so.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from golemm_verify.core._jit import njit
from golemm_verify.core.diameter import default_penalty
from golemm_verify.core.rewards import task_reward
from golemm_verify.core.solve import solve_task
from golemm_verify.core.worlds import grid_task, grid_world
from golemm_verify.learning import Oracle, Simulator, evaluation_starts, init_gol, kernels, train
from golemm_verify.learning.evaluation import row_maxima
from golemm_verify.learning.learners import _run_kernel
from golemm_verify.learning.validation import (
    _goal_rollout_states,
    explain_failure,
    inferred_optimal,
    zero_shot_report,
    zero_shot_shift,
)


@njit
def _old_inferred_returns(next_state, done, live, team_reward_num, shift, row, perm, action_map, q, starts,
                          max_len, goals):
    """The inference rollout kernel before the per-state memo (as of commit d55066a)."""
    n_actions = next_state.shape[1]
    n_agents = live.shape[1]
    out = np.zeros(starts.shape[0], dtype=np.int64)
    proper = np.zeros(starts.shape[0], dtype=np.bool_)
    for j in range(starts.shape[0]):
        s = starts[j]
        total = 0
        for _ in range(max_len):
            if done[s]:
                break
            best = -np.inf
            choice = 0
            for a in range(n_actions):
                for g in goals:
                    v = q[row[s, g], action_map[perm[s, g], a]]
                    for i in range(n_agents):
                        if live[s, i]:
                            v += shift[g, i]
                    if v > best:
                        best = v
                        choice = a
            total += team_reward_num[s, choice]
            s = next_state[s, choice]
        out[j] = total
        proper[j] = done[s]
    return out, proper


def _rollouts(kernel, state, world, learned_task, tasks, starts):
    out = []
    for t in tasks:
        reward, _ = task_reward(world, t)
        shift = zero_shot_shift(world, learned_task, t).astype(np.float64)
        plan = state.plan
        row_max = (row_maxima(plan, state.q),) if kernel is kernels.inferred_greedy_returns else ()  # since 2184e2b
        returns, proper = _run_kernel(kernel, world.next_state, world.all_terminated, ~world.terminated,
                                      np.ascontiguousarray(reward, dtype=np.int64), shift, plan.row, plan.perm,
                                      plan.action_map, state.q, *row_max, starts, world.n_states + 1,
                                      np.arange(world.n_joint_goals, dtype=np.int64))
        out.append(np.where(proper, returns, 0) * 2 + proper)  # returns only count where the rollout ends
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--grid", default="3x3")
    p.add_argument("--goals", type=int, default=6)
    p.add_argument("--tasks", type=int, default=None, help="judge only the first TASKS tasks")
    args = p.parse_args()
    width, height = (int(x) for x in args.grid.split("x"))
    world = grid_world(width=width, height=height, goals=args.goals, seed=0)
    tasks = [grid_task(world, m) for m in range(2**args.goals)]
    task = tasks[-1]
    tasks = tasks[: args.tasks]
    penalty = default_penalty(world, task, *tasks, reading="diameter")
    state = train(init_gol(Simulator.build(world, task, penalty), seed=0), 10)
    oracle = Oracle.build(world, task, penalty)
    starts = evaluation_starts(world)

    inferred_optimal(state, world, task, tasks[0], starts)  # compile the kernels outside the timings
    t0 = time.process_time()
    solutions = [solve_task(world, t) for t in tasks]
    t1 = time.process_time()
    judged = [inferred_optimal(state, world, task, t, starts, sol)[0] for t, sol in zip(tasks, solutions, strict=True)]
    t2 = time.process_time()
    evaluated = _goal_rollout_states(state, starts)
    n_failing = 0
    for t, sol, ok in zip(tasks, solutions, judged, strict=True):
        if not ok.all():
            n_failing += 1
            for s0 in starts[~ok][:3]:
                explain_failure(state, oracle, t, sol, int(s0), evaluated)  # dense tables rebuilt every time
    t3 = time.process_time()
    zero_shot_report(state, oracle, tasks, starts, solutions=solutions)
    t4 = time.process_time()
    _rollouts(_old_inferred_returns, state, world, task, tasks[:1], starts)  # compile
    _rollouts(kernels.inferred_greedy_returns, state, world, task, tasks[:1], starts)
    t5 = time.process_time()
    old = _rollouts(_old_inferred_returns, state, world, task, tasks, starts)
    t6 = time.process_time()
    new = _rollouts(kernels.inferred_greedy_returns, state, world, task, tasks, starts)
    t7 = time.process_time()
    if not all(np.array_equal(a, b) for a, b in zip(old, new, strict=True)):
        raise SystemExit("the inference kernels disagree")
    judge = t2 - t1
    print(f"{world.name}: {len(tasks)} tasks, {n_failing} failing, {len(starts)} starts (CPU seconds)")
    print(f"  exact solve of every task            {t1 - t0:8.2f}")
    print(f"  judging every task                   {judge:8.2f}")
    print(f"  explaining every failure (before)    {t3 - t2:8.2f}   {(t3 - t2) / judge:6.1f} x judging")
    print(f"  judging + bounded explanation (now)  {t4 - t3:8.2f}   {(t4 - t3) / judge:6.1f} x judging")
    print(f"  inference rollouts, kernel before    {t6 - t5:8.2f}")
    speedup = (t6 - t5) / max(t7 - t6, 1e-9)
    print(f"  inference rollouts, kernel now       {t7 - t6:8.2f}   {speedup:6.1f} x faster, equal")


if __name__ == "__main__":
    main()
