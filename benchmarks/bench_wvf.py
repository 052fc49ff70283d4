"""Benchmark ``solve_wvf`` on Section 4's two-agent grid world (a script, not a test).

Each (case, arithmetic) runs in a fresh Python subprocess so that its peak
resident set size (``resource.getrusage(RUSAGE_SELF).ru_maxrss``) is its own.
A worker builds the world (``grid_world`` with random goals from seed 0) and
the all-desirable task (``grid_task``), takes the default penalty
(``diameter.default_penalty``, state-count reading of D), then

1. times ``solve_wvf`` ``--repeat`` times without tracing (reports the fastest);
2. reads the peak RSS so far (also as a delta over the RSS right after imports,
   so it covers building the world and solving);
3. solves once more under :mod:`tracemalloc` for the peak of traced
   allocations of one solve (numpy registers its data buffers with
   tracemalloc; the worker checks this at the end with a 64 MiB probe array
   and the header reports it).

The parent then compares float64 and exact ``Q-bar*`` of every case where
both ran: the largest relative difference and whether it is within
``golemm_verify.core.arithmetic.FLOAT_RTOL``.

Usage::

    python benchmarks/bench_wvf.py                        # every case, float and exact
    python benchmarks/bench_wvf.py --cases 5x5/4 7x7/8 --repeat 3
    python benchmarks/bench_wvf.py --cases 10x10/8 --arithmetic exact --profile
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
#: case name -> (width, height, number of random goals)
CASES = {"5x5/4": (5, 5, 4), "7x7/8": (7, 7, 8), "10x10/8": (10, 10, 8)}
ARITHMETICS = ("float", "exact")
SEED = 0


def _import_package():
    try:
        import golemm_verify  # noqa: F401
    except ImportError:
        sys.path.insert(0, str(REPO))


# ====================================================================== worker
def _rss_mib() -> float:
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # KiB on Linux


def _numpy_is_traced() -> bool:
    import tracemalloc

    import numpy as np

    tracemalloc.start()
    try:
        before = tracemalloc.get_traced_memory()[0]
        probe = np.ones(8 * 2**20)  # 64 MiB
        traced = tracemalloc.get_traced_memory()[0] - before
        del probe
    finally:
        tracemalloc.stop()
    return traced >= 60 * 2**20


def build(case: str):
    from golemm_verify.core.diameter import default_penalty
    from golemm_verify.core.worlds import grid_task, grid_world

    width, height, n_goals = CASES[case]
    world = grid_world(width=width, height=height, goals=n_goals, n_agents=2, seed=SEED)
    task = grid_task(world, (1 << n_goals) - 1)
    return world, task, default_penalty(world, task)


def worker(case: str, arithmetic: str, repeat: int, dump: str | None, profile: bool) -> dict:
    import tracemalloc

    import numpy as np

    from golemm_verify.core.solve import solve_wvf, wvf_memory_estimate

    rss_start = _rss_mib()
    t0 = time.perf_counter()
    world, task, penalty = build(case)
    build_s = time.perf_counter() - t0

    solve_times = []
    sol = None
    for _ in range(repeat):
        sol = None  # free the previous solution first
        t0 = time.perf_counter()
        sol = solve_wvf(world, task, penalty, arithmetic=arithmetic)
        solve_times.append(time.perf_counter() - t0)
    rss_peak = _rss_mib()
    if dump:
        q = sol.q_raw if arithmetic == "float" else np.asarray(sol.q_raw, dtype=np.float64)
        np.save(dump, q / sol.denominator if arithmetic == "exact" else q)
    sweeps = sol.sweeps
    dtype = str(sol.q_raw.dtype)
    del sol

    tracemalloc.start()
    solve_wvf(world, task, penalty, arithmetic=arithmetic)
    traced_peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    traced_ok = _numpy_is_traced()  # after the RSS reading: the probe would raise the peak

    if profile:
        import cProfile
        import pstats

        prof = cProfile.Profile()
        prof.enable()
        solve_wvf(world, task, penalty, arithmetic=arithmetic)
        prof.disable()
        stats = pstats.Stats(prof, stream=sys.stderr).sort_stats("cumulative")
        print(f"--- cProfile of solve_wvf, {case} {arithmetic} ---", file=sys.stderr)
        stats.print_stats(18)
    return {
        "case": case,
        "arithmetic": arithmetic,
        "S": world.n_states,
        "G": world.n_joint_goals,
        "A": world.n_actions,
        "penalty": str(penalty),
        "build_s": build_s,
        "solve_s": min(solve_times),
        "solve_all_s": solve_times,
        "sweeps": sweeps,
        "dtype": dtype,
        "rss_start_mib": rss_start,
        "rss_peak_mib": rss_peak,
        "traced_peak_mib": traced_peak / 2**20,
        "estimate_mib": wvf_memory_estimate(world) / 2**20,
        "numpy_traced": traced_ok,
    }


# ====================================================================== parent
def run_worker(case, arithmetic, repeat, dump, profile) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO), env.get("PYTHONPATH")]))
    cmd = [sys.executable, __file__, "--worker", case, arithmetic, "--repeat", str(repeat)]
    if dump:
        cmd += ["--dump", dump]
    if profile:
        cmd.append("--profile")
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
    if proc.stderr:
        sys.stderr.write(proc.stderr)
    if proc.returncode != 0:
        raise SystemExit(f"worker {case} {arithmetic} failed with status {proc.returncode}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def max_relative_difference(float_path: str, exact_path: str) -> tuple[float, bool]:
    """Largest ``|f - e| / max(|e|, FLOAT_ATOL)`` and whether ``allclose`` holds at FLOAT_RTOL."""
    import numpy as np

    from golemm_verify.core.arithmetic import FLOAT_ATOL, FLOAT_RTOL

    f = np.load(float_path, mmap_mode="r")
    e = np.load(exact_path, mmap_mode="r")
    if f.shape != e.shape:
        return float("inf"), False
    worst, ok = 0.0, True
    step = 1 << 22
    flat_f, flat_e = f.reshape(-1), e.reshape(-1)
    for start in range(0, flat_f.size, step):
        a = np.asarray(flat_f[start : start + step])
        b = np.asarray(flat_e[start : start + step])
        diff = np.abs(a - b)
        worst = max(worst, float((diff / np.maximum(np.abs(b), FLOAT_ATOL)).max(initial=0.0)))
        ok &= bool(np.allclose(a, b, rtol=FLOAT_RTOL, atol=FLOAT_ATOL))
    return worst, ok


def print_table(rows: list[dict]) -> None:
    header = (
        f"{'case':<8} {'|S|':>6} {'|G|':>4} {'|A|':>4} {'arith':<6} {'build s':>8} "
        f"{'solve s':>8} {'sweeps':>6} {'q dtype':>8} {'traced MiB':>10} {'RSS MiB':>8} "
        f"{'dRSS MiB':>8} {'est MiB':>8}"
    )
    print(header)
    print("-" * len(header))
    for r in rows:
        print(
            f"{r['case']:<8} {r['S']:>6} {r['G']:>4} {r['A']:>4} {r['arithmetic']:<6} "
            f"{r['build_s']:>8.2f} {r['solve_s']:>8.2f} {r['sweeps']:>6} {r['dtype']:>8} "
            f"{r['traced_peak_mib']:>10.1f} {r['rss_peak_mib']:>8.1f} "
            f"{r['rss_peak_mib'] - r['rss_start_mib']:>8.1f} {r['estimate_mib']:>8.1f}"
        )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--cases",
        nargs="+",
        choices=sorted(CASES),
        default=list(CASES),
        help="grid cases WIDTHxHEIGHT/GOALS (Section 4; default: all)",
    )
    parser.add_argument("--arithmetic", nargs="+", choices=ARITHMETICS, default=list(ARITHMETICS))
    parser.add_argument(
        "--repeat", type=int, default=1, help="timed solves per case (the fastest is shown)"
    )
    parser.add_argument("--profile", action="store_true", help="cProfile one solve per case")
    parser.add_argument("--worker", nargs=2, metavar=("CASE", "ARITH"), help=argparse.SUPPRESS)
    parser.add_argument("--dump", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.repeat < 1:
        parser.error("--repeat must be >= 1")
    _import_package()
    if args.worker:
        result = worker(*args.worker, args.repeat, args.dump, args.profile)
        print(json.dumps(result))
        return 0

    import numpy as np

    from golemm_verify.core.arithmetic import FLOAT_RTOL

    rows = []
    with tempfile.TemporaryDirectory(prefix="bench_wvf.") as tmp:
        dumps = {}
        for case in args.cases:
            for arith in args.arithmetic:
                dump = str(Path(tmp) / f"{case.replace('/', '_')}_{arith}.npy")
                rows.append(run_worker(case, arith, args.repeat, dump, args.profile))
                dumps[case, arith] = dump
        print(
            f"solve_wvf on the 2-agent grid world (Section 4), all goals desirable (+10), "
            f"step -1/100, goals random with seed {SEED}; penalty = default_penalty "
            f"(state-count D); python {sys.version.split()[0]}, numpy {np.__version__}; "
            f"solve time = fastest of {args.repeat}"
        )
        print(f"numpy buffers traced by tracemalloc: {all(r['numpy_traced'] for r in rows)}")
        print()
        print_table(rows)
        print()
        print(
            "traced = tracemalloc peak of one solve; RSS = peak RSS of the worker process; "
            "dRSS = RSS minus the RSS after imports; est = wvf_memory_estimate"
        )
        if set(args.arithmetic) == set(ARITHMETICS):
            print()
            print(f"float64 vs exact Q-bar* (FLOAT_RTOL = {FLOAT_RTOL:g}):")
            for case in args.cases:
                worst, ok = max_relative_difference(dumps[case, "float"], dumps[case, "exact"])
                verdict = "agree" if ok else "DISAGREE"
                print(f"  {case:<8} max relative difference {worst:.3e}   {verdict}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
