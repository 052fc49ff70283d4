"""What `learn` spends on zero-shot validation of a barely trained GOL table: judging against explaining.

Side by side in one process, for one learned table (GOL after a few steps, so that nearly every task fails):
the exact solve of every task, the judgement of every task's inferred policy, the explanation of every failure
the way `learn` did it before (every failing task, three starts each, the dense tables rebuilt per failure),
and the bounded explanation of :func:`golemm_verify.learning.validation.zero_shot_report` (the first
``EXPLAINED_TASKS`` failing tasks, dense tables built once).  Run
``python benchmarks/bench_learn_explain.py [--grid 3x3] [--goals 6]``; CPU seconds depend on the machine,
the ratios less so.
"""

from __future__ import annotations

import argparse
import time

from golemm_verify.core.diameter import default_penalty
from golemm_verify.core.solve import solve_task
from golemm_verify.core.worlds import grid_task, grid_world
from golemm_verify.learning import Oracle, Simulator, evaluation_starts, init_gol, train
from golemm_verify.learning.validation import (
    _goal_rollout_states,
    explain_failure,
    inferred_optimal,
    zero_shot_report,
)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--grid", default="3x3")
    p.add_argument("--goals", type=int, default=6)
    args = p.parse_args()
    width, height = (int(x) for x in args.grid.split("x"))
    world = grid_world(width=width, height=height, goals=args.goals, seed=0)
    tasks = [grid_task(world, m) for m in range(2**args.goals)]
    task = tasks[-1]
    penalty = default_penalty(world, task, *tasks, reading="diameter")
    state = train(init_gol(Simulator.build(world, task, penalty), seed=0), 10)
    oracle = Oracle.build(world, task, penalty)
    starts = evaluation_starts(world)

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
    judge = t2 - t1
    print(f"{world.name}: {len(tasks)} tasks, {n_failing} failing, {len(starts)} starts (CPU seconds)")
    print(f"  exact solve of every task            {t1 - t0:8.2f}")
    print(f"  judging every task                   {judge:8.2f}")
    print(f"  explaining every failure (before)    {t3 - t2:8.2f}   {(t3 - t2) / judge:6.1f} x judging")
    print(f"  judging + bounded explanation (now)  {t4 - t3:8.2f}   {(t4 - t3) / judge:6.1f} x judging")


if __name__ == "__main__":
    main()
