"""Cost per run of the Section 4 experiments on a larger grid, and the cluster time of the paper's full sweep.

Runs the jobs of ``golemm-verify experiment NAME --full`` (the paper's sweep as this package reads it: 6x6 grid,
20 M-step quota and cap, 16 evaluation starts; ``learning.experiments.settings``) with fewer runs and goal
counts (same ``experiments.run_job``, same results store ``<name>-full.jsonl``, so ``golemm-verify experiment
NAME --full --runs R --goal-counts K,... --out-dir DIR --report-only`` writes the report from it) one at a
time in this process and records, per run, the CPU seconds (``time.process_time``) and wall seconds it took.
Those timings are provenance: they go to ``<out-dir>/<name>-full.costs.jsonl`` (one JSON line per run run here),
never into the store.  Numba's compilation is paid before the first timed run (a warm-up job on the 3x3 grid,
not stored).  Then it prints, per experiment, goal count and algorithm, the mean CPU seconds of a run, and the
CPU hours of the paper's full sweep (512 runs per point at goal counts 2, 4, ..., 16) on this grid, with goal
counts that were not measured interpolated linearly between measured ones (never extrapolated beyond them:
the table says which), and the wall time of that sweep on a cluster of ``--cores`` cores, assuming runs are
independent and spread evenly (``--scheduler`` of ``experiment``).

Example (the measurement of ``reports/experiments/full-6x6/``)::

    python benchmarks/bench_experiment_cost.py --goal-counts 2,4,8,16 --runs 2 \\
        --experiments fig3b,fig4 --out-dir reports/experiments/full-6x6

An interrupted run keeps every finished record (the store is the sweep runner's) and its cost lines; rerunning
the same command resumes and times only the runs that are missing.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from collections import defaultdict
from pathlib import Path

from golemm_verify.files.sweep import read_store, run_sweep
from golemm_verify.learning import experiments

FULL_GOAL_COUNTS = (2, 4, 6, 8, 10, 12, 14, 16)
FULL_RUNS = 512


def _warm_up(name: str) -> None:
    """Compile the kernels ``name`` uses on a 3x3 grid, outside the timings and the store."""
    s = experiments.settings(name, width=3, height=3, goal_counts=(2,), runs=1, quota=20_000, max_steps=20_000)
    for job in experiments.jobs(s):
        experiments.run_job(job)


def _timed(costs_path: Path):
    """``run_job`` that appends each run's CPU and wall seconds to ``costs_path`` (in-process runs only)."""

    def run(job):
        cpu, wall = time.process_time(), time.perf_counter()
        record = experiments.run_job(job)
        line = {"id": job.id, "goals": job.params["goals"], "algorithm": job.params["algorithm"],
                "cpu_seconds": round(time.process_time() - cpu, 3),
                "wall_seconds": round(time.perf_counter() - wall, 3)}
        with open(costs_path, "a", encoding="utf-8") as fh:
            fh.write(json.dumps(line) + "\n")
            fh.flush()
            os.fsync(fh.fileno())
        return record

    return run


def read_costs(path: Path) -> dict[tuple[int, str], list[float]]:
    """{(goals, algorithm): [CPU seconds of each run]} from a costs file (the last timing of each run id)."""
    last: dict[str, dict] = {}
    if path.exists():
        for raw in path.read_text(encoding="utf-8").splitlines():
            if raw.strip():
                line = json.loads(raw)
                last[line["id"]] = line
    out: dict[tuple[int, str], list[float]] = defaultdict(list)
    for line in last.values():
        out[(line["goals"], line["algorithm"])].append(line["cpu_seconds"])
    return dict(out)


def interpolate(measured: dict[int, float], k: int) -> tuple[float | None, str]:
    """The cost at goal count ``k``: measured, linearly interpolated between the nearest measured counts, or None.

    >>> interpolate({2: 1.0, 6: 3.0}, 4)
    (2.0, 'interpolated')
    >>> interpolate({2: 1.0}, 4)
    (None, 'not measured')
    """
    if k in measured:
        return measured[k], "measured"
    below = [c for c in measured if c < k]
    above = [c for c in measured if c > k]
    if not below or not above:
        return None, "not measured"
    lo, hi = max(below), min(above)
    return measured[lo] + (measured[hi] - measured[lo]) * (k - lo) / (hi - lo), "interpolated"


def full_sweep_table(name: str, costs: dict[tuple[int, str], list[float]], cores: int) -> list[str]:
    """Markdown rows: per algorithm and goal count the mean CPU of a run and the full sweep's CPU hours."""
    rows = [f"| {name} | goals | algorithm | runs timed | CPU s per run (mean) | full sweep CPU h (512 runs) | basis |",
            "|---|---|---|---|---|---|---|"]
    total, complete = 0.0, True
    for algorithm in sorted({a for _, a in costs}):
        measured = {g: sum(v) / len(v) for (g, a), v in costs.items() if a == algorithm}
        for k in FULL_GOAL_COUNTS:
            mean, basis = interpolate(measured, k)
            n = len(costs.get((k, algorithm), []))
            if mean is None:
                complete = False
                rows.append(f"| | {k} | {algorithm} | 0 | - | - | {basis} |")
                continue
            hours = mean * FULL_RUNS / 3600
            total += hours
            rows.append(f"| | {k} | {algorithm} | {n} | {mean:.1f} | {hours:.1f} | {basis} |")
    rows.append(f"| | all | | | | **{total:.1f}**{'' if complete else ' (measured counts only)'} | "
                f"{total / cores:.2f} h on {cores} cores |")
    return rows


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--goal-counts", default="2,4,8,16")
    p.add_argument("--runs", type=int, default=2)
    p.add_argument("--experiments", default="fig3b,fig4")
    p.add_argument("--out-dir", type=Path, required=True)
    p.add_argument("--cores", type=int, default=100, help="cluster size for the wall-time estimate")
    p.add_argument("--table-only", action="store_true", help="time nothing: print the table from the costs files")
    args = p.parse_args(argv)
    goal_counts = tuple(int(x) for x in args.goal_counts.split(","))
    if not args.out_dir.is_dir():
        p.error(f"output directory {args.out_dir} does not exist")
    for name in args.experiments.split(","):
        s = experiments.settings(name, full=True, goal_counts=goal_counts, runs=args.runs)
        store = args.out_dir / f"{name}-full.jsonl"
        costs_path = args.out_dir / f"{name}-full.costs.jsonl"
        if not args.table_only:
            jobs = experiments.jobs(s)
            done = set(read_store(store)) if store.exists() and store.stat().st_size else set()
            if any(j.id not in done for j in jobs):
                _warm_up(name)
            run_sweep(jobs, _timed(costs_path), store, sweep_id=f"golemm-verify/{name}",
                      sweep_params=s.run_params(), processes=1, progress=True)
        print("\n".join(full_sweep_table(name, read_costs(costs_path), args.cores)))
        print()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
