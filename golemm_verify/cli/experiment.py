"""``golemm-verify experiment``: reproduce Figure 3(a), 3(b) or 4 (Section 4 and Appendix A.3) run by run into
a resumable results store, then write the experiment's markdown report and plot from the stored runs."""

from __future__ import annotations

import argparse
import json
import sys
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

from ._learning import LearnCommandError, add_learning_options, finite_arg, grid_arg

DEFAULT_OUT_DIR = Path("reports") / "experiments"


def _int_list(text: str) -> tuple[int, ...]:
    try:
        return tuple(int(x) for x in text.split(","))
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"expected integers separated by ',', got {text!r}") from exc


def _name_list(text: str) -> tuple[str, ...]:
    names = tuple(x.strip() for x in text.split(","))
    if not all(names):
        raise argparse.ArgumentTypeError(f"expected names separated by ',', got {text!r}")
    return names


def add_parser(subparsers) -> None:
    """Register ``experiment``."""
    e = subparsers.add_parser(
        "experiment", help="reproduce Figure 3(a), 3(b) or 4 (quick by default, --full for 512 runs per point)",
        description="Run an experiment of Section 4 / Appendix A.3 run by run into a results store "
        "(resumable), then write its markdown report and plot.")
    e.add_argument("name", choices=("fig3a", "fig3b", "fig4"))
    e.add_argument("--full", action="store_true", help="the paper's sweep: 512 runs per point, 8 goal counts")
    e.add_argument("--runs", type=int, default=None, help="runs per point")
    e.add_argument("--goal-counts", type=_int_list, default=None, metavar="K,K,...")
    e.add_argument("--algorithms", type=_name_list, default=None, metavar="A,A,...",
                   help="only these algorithms of the experiment (fig3a/fig3b: gol, cql, iql; fig4: none, "
                   "termination, homogeneity, both); the store is shared with the other algorithms' runs")
    e.add_argument("--grid", type=grid_arg, default=None, metavar="WxH")
    e.add_argument("--quota", type=int, default=None, help="fig3a: shared step quota per run")
    e.add_argument("--max-steps", type=int, default=None, help="fig3b/fig4: step cap per run")
    e.add_argument("--seed", type=int, default=None, help="sweep seed (default 0)")
    e.add_argument("--processes", type=int, default=1, help="local worker processes (default 1)")
    e.add_argument("--scheduler", default=None, metavar="ADDRESS", help="a dask.distributed scheduler address")
    e.add_argument("--out-dir", type=Path, default=DEFAULT_OUT_DIR, help=f"default {DEFAULT_OUT_DIR}")
    e.add_argument("--no-progress", action="store_true")
    e.add_argument("--report-only", action="store_true",
                   help="run nothing: rewrite the report and plot from the store, which must hold every run of "
                   "these settings (see --allow-missing)")
    e.add_argument("--allow-missing", action="store_true",
                   help="with --report-only: report the runs of these settings that the store holds (at least "
                   "one), when some are missing (an unfinished sweep, or fewer runs at some goal counts); the "
                   "report says how many runs it read and each table row its run count")
    a = e.add_argument_group(
        "the paper's reading (default) or the authors' code's (docs/reproduction.md, learning/experiments.py)")
    a.add_argument("--joint-goals", choices=("product", "distinct-cells"), default=None,
                   help="joint goals of the library, episode goals and inference: the paper's full product G "
                   "(default) or, as the authors' grid, only those whose agents' goal cells differ")
    a.add_argument("--library", choices=("prefilled", "growing"), default=None,
                   help="GOL's goal library: every joint goal from the start (default) or grown as goals are found")
    a.add_argument("--evaluation", choices=("exact", "authors"), default=None,
                   help="optimality check: exact returns with exact ties (default) or the authors' rollouts")
    a.add_argument("--penalty", type=finite_arg, default=None,
                   help="a fixed R~_min (the authors' r_min, e.g. -100) instead of Definition 1's bound")
    add_learning_options(e)
    e.set_defaults(func=run)


def _versions() -> dict[str, str]:
    """Versions the results may depend on (provenance: never part of a report's content)."""
    import platform

    import numpy

    out = {"python": sys.version.split()[0], "numpy": numpy.__version__, "machine": platform.machine()}
    for pkg in ("golemm-verify", "numba", "scipy", "matplotlib"):
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            out[pkg] = "not installed"
    try:
        from matplotlib import ft2font

        out["freetype"] = ft2font.__freetype_version__
    except ImportError:
        pass
    return out


def append_provenance(path: Path, entry: dict) -> None:
    """Append one JSON line (an invocation's versions, counts and wall time) to the provenance file."""
    import os

    with open(path, "a", encoding="utf-8") as fh:
        fh.write(json.dumps(entry, separators=(",", ":")) + "\n")
        fh.flush()
        os.fsync(fh.fileno())


def _stored_ids(store: Path) -> set[str]:
    """Ids of the runs already in ``store`` (empty when it does not exist yet)."""
    import warnings

    from ..files.sweep import read_store

    if not store.exists() or store.stat().st_size == 0:
        return set()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the sweep itself warns about a cut-short line and repairs it
        return set(read_store(store))


def write_report(s, store: Path, out_dir: Path, stem: str, sweep_id: str, *, require_all: bool) -> int:
    """Write ``<stem>.md`` and ``<stem>.png`` from the runs of ``s`` in ``store``; the number of runs read.

    With ``require_all``, refuse (naming how many and the first) when the store lacks a run of ``s``;
    without it, refuse only when the store holds none.
    """
    from ..files.sweep import read_store
    from ..files.world_file import write_atomic
    from ..learning import analysis, experiments

    jobs = experiments.jobs(s)
    stored = read_store(store, sweep_id=sweep_id, sweep_params=s.run_params())
    params = {j.id: j.params for j in jobs}
    missing = [j.id for j in jobs if j.id not in stored]
    if require_all and missing:
        raise LearnCommandError(
            f"{store} holds {len(jobs) - len(missing)} of the {len(jobs)} runs of these settings; {len(missing)} "
            f"are missing (the first: {missing[0]}); run the experiment without --report-only to finish them, "
            "or report the runs it holds with --allow-missing")
    if len(missing) == len(jobs):
        raise LearnCommandError(f"{store} holds none of the {len(jobs)} runs of these settings; nothing to report")
    records = {k: v for k, v in stored.items() if k in params}
    runs = analysis.by_run(records, params)
    _, series = analysis.tables(s, analysis.in_job_order(runs))
    plot_name = f"{stem}.png" if analysis.plot(s, series, out_dir / f"{stem}.png") else None
    text = analysis.report(s, records, params, plot_name, f"{stem}.provenance.jsonl", runs=runs)
    write_atomic(out_dir / f"{stem}.md", text.encode())
    return len(records)


def run(args) -> int:
    import time
    from datetime import UTC, datetime

    from ..files.sweep import run_sweep
    from ..learning import experiments

    started, clock = datetime.now(UTC), time.perf_counter()
    changes = {"runs": args.runs, "goal_counts": args.goal_counts, "algorithms": args.algorithms, "quota": args.quota,
               "max_steps": args.max_steps, "seed": args.seed, "alpha": args.alpha, "epsilon": args.epsilon,
               "q_init": args.q_init, "max_episode_steps": args.max_episode_steps, "eval_every": args.eval_every,
               "eval_starts": args.eval_starts, "criterion": args.criterion,
               "iql_observation": args.iql_observation, "iql_reward": args.iql_reward,
               "joint_goals": args.joint_goals, "library": args.library, "evaluation": args.evaluation,
               "penalty": args.penalty}
    if args.grid:
        changes["width"], changes["height"] = args.grid
    s = experiments.settings(args.name, full=args.full, **changes)
    out_dir = args.out_dir
    if not out_dir.is_dir():
        raise LearnCommandError(f"output directory {out_dir} does not exist")
    stem = args.name + ("-full" if args.full else "")
    store = out_dir / f"{stem}.jsonl"
    sweep_id = f"golemm-verify/{args.name}"
    if args.allow_missing and not args.report_only:
        raise LearnCommandError("--allow-missing belongs to --report-only (a run reports whatever it finished)")
    if args.report_only:
        if args.scheduler is not None or args.processes != 1:
            raise LearnCommandError("--report-only runs nothing: --processes and --scheduler do not apply")
        before = ran = None
    else:
        before = _stored_ids(store)
        jobs = experiments.jobs(s)
        run_sweep(jobs, experiments.run_job, store, sweep_id=sweep_id, sweep_params=s.run_params(),
                  processes=args.processes, scheduler=args.scheduler, progress=not args.no_progress)
        ran = sum(j.id not in before for j in jobs)
    n = write_report(s, store, out_dir, stem, sweep_id, require_all=args.report_only and not args.allow_missing)
    append_provenance(out_dir / f"{stem}.provenance.jsonl", {
        "experiment": args.name, "full": args.full, "report_only": args.report_only, "runs_reported": n,
        "runs_run": ran, "processes": None if args.report_only else args.processes,
        "dask": args.scheduler is not None, "started_utc": started.isoformat(timespec="seconds"),
        "wall_seconds": round(time.perf_counter() - clock, 1), "versions": _versions()})
    print(f"{n} runs in {store}; report {out_dir / f'{stem}.md'}")
    return 0
