"""``golemm-verify compare WORLD THEIRS``: judge another implementation's answer ``THEIRS`` for ``WORLD`` (a
world file, ``named:NAME`` or a builder ``ring`` / ``grid`` / ``random`` with its options) against the exact
solution (Section 2; Definitions 1-3 for a world value function, whose zero-shot inference of the other tasks
is judged by Theorem 5, Section 3.2).  Exit status 0 within the tolerance, 1 beyond it, 2 for bad input, 70
for an internal error (a bug).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from ..core.errors import GolemmError
from ..files.answers import KINDS, WVF_KINDS, load_answer, load_index_map
from ._args import add_world_options, progress_bar, rational_arg, specified_world, world_spec_help


def add_parser(subparsers) -> None:
    c = subparsers.add_parser(
        "compare",
        help="judge another implementation's values or policy for a world against the exact solution",
        description="Judge THEIRS (a task's Q (S, A), a WVF (S, G, A), V tables or a deterministic policy, as "
        ".npy, .npz, CSV or JSON; docs/file-format.md) against the exact solution of WORLD: errors with the "
        "worst entry, states where the greedy policy is not optimal with the return lost from each start, and "
        "for a WVF the other tasks whose zero-shot inference (Theorem 5) is not optimal. Exit status 0 "
        "within the tolerance, 1 beyond it, 2 for bad input (one 'error:' line), 70 for an internal error.",
    )
    c.add_argument("world", metavar="WORLD", help=world_spec_help())
    c.add_argument("theirs", metavar="THEIRS", type=Path, help="their answer file (never modified)")
    c.add_argument("--task", default=None, metavar="NAME", help="the task THEIRS answers (default: the first)")
    c.add_argument("--kind", choices=tuple(KINDS), default=None,
                   help="what THEIRS holds, where the file does not say it (.npy, headerless CSV)")
    c.add_argument("--map", type=Path, default=None, metavar="FILE",
                   help="index map: their state / joint-goal / joint-action order as our labels")
    c.add_argument("--penalty", type=rational_arg, default=None, metavar="R",
                   help="R~_min their WVF was computed with (default: the penalty stored in their golemm-verify "
                   "solution file, else Definition 1's bound over every task of WORLD, D = number of live joint "
                   "states, as solve --world-file and export use it); a penalty above the bound is judged with a "
                   "warning, a positive one is refused")
    c.add_argument("--visits", type=Path, default=None, metavar="FILE",
                   help="a learner's update counts per entry (same layout and index map as THEIRS): the value "
                   "errors are also broken down into never-updated and updated entries")
    c.add_argument("--initial", type=rational_arg, default=None, metavar="VALUE",
                   help="the learner's initial value (default 0), to test whether entries beyond the tolerance "
                   "lie between it and their exact values (not converged)")
    c.add_argument("--exact", action="store_true", help="require rational equality (floats by decimal meaning)")
    c.add_argument("--atol", type=float, default=None, help="absolute tolerance (default 1e-9)")
    c.add_argument("--rtol", type=float, default=None, help="relative tolerance (default 1e-9)")
    c.add_argument("--format", choices=("text", "json"), default="text", help="report format (default text)")
    c.add_argument("--out", type=Path, default=None, metavar="PATH", help="also write the report to PATH")
    c.add_argument("--overwrite", action="store_true", help="allow --out to replace an existing file")
    c.add_argument("--no-progress", action="store_true",
                   help="no progress bar (shown on stderr only when it is a terminal)")
    add_world_options(c)
    c.set_defaults(func=run)


def run(args) -> int:
    from ..files.world_file import write_atomic
    from ..interfaces.compare import Tolerance, dumps_judgement, judge, render_text

    if args.exact and (args.atol is not None or args.rtol is not None):
        raise GolemmError("--exact does not take --atol / --rtol")
    _refuse_existing(args.out, args.overwrite)
    specified = specified_world(args)
    world = specified.world
    task = specified.task(args.task)
    index_map = load_index_map(args.map, world) if args.map is not None else None
    answer = load_answer(args.theirs, world, kind=args.kind, index_map=index_map)
    tolerance = Tolerance(exact=True, atol=0, rtol=0) if args.exact else Tolerance(
        **{k: v for k, v in (("atol", args.atol), ("rtol", args.rtol)) if v is not None})
    penalty, source, bound = None, None, None
    if answer.kind in WVF_KINDS:
        penalty, source, bound = _penalty_of(args, answer, specified)
    others = [t for t in specified.tasks if t is not task]
    visits = None if args.visits is None else _visit_counts(args.visits, world, answer, index_map)
    steps = 1 + (len(others) if answer.kind == "wvf" else 0)
    with progress_bar(steps, desc="compare", unit="step", disable=args.no_progress, leave=False) as bar:
        def advance(step: str) -> None:
            bar.set_postfix_str(step)
            bar.update(1)

        judgement = judge(world, task, answer, penalty=penalty, other_tasks=others, tolerance=tolerance,
                          penalty_bound=bound, penalty_source=source, visits=visits, progress=advance,
                          initial=args.initial)
    for warning in judgement.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    text = dumps_judgement(judgement) if args.format == "json" else render_text(judgement)
    sys.stdout.write(text)
    if args.out is not None:
        _refuse_existing(args.out, args.overwrite)
        write_atomic(args.out, text.encode("utf-8"))
    return 0 if judgement.ok else 1


def _visit_counts(path: Path, world, answer, index_map):
    """Update counts read like an answer of the same kind; non-negative integers."""
    from fractions import Fraction

    from ..files.answers import AnswerFileError

    if answer.kind not in ("q", "v", "wvf", "wvf_v"):
        raise GolemmError(f"--visits goes with a value answer (q, v, wvf, wvf_v), not {answer.kind!r}")
    counts = load_answer(path, world, kind=answer.kind, index_map=index_map).values
    flat = counts.ravel().tolist()
    bad = next((x for x in flat if not (isinstance(x, Fraction) and x.denominator == 1 and x >= 0)), None)
    if bad is not None:
        raise AnswerFileError(f"{path}: visit counts are integers >= 0, got {bad}", witness=str(path))
    return np.array([int(x) for x in flat], dtype=np.int64).reshape(counts.shape)


def _penalty_of(args, answer, specified):
    """``(R~_min, where it came from, Definition 1's bound)`` for a WVF answer.

    ``--penalty``, else the penalty stored in their solution file, else the bound
    over the world and every task (the rule of ``solve --world-file`` and ``export``).
    """
    bound = specified.penalty()
    if args.penalty is not None:
        if answer.penalty is not None and answer.penalty != args.penalty:
            raise GolemmError(f"--penalty {args.penalty} differs from the penalty {answer.penalty} stored in "
                              f"{answer.path}")
        return args.penalty, "--penalty", bound
    if answer.penalty is not None:
        return answer.penalty, "stored in their solution file", bound
    return bound, "Definition 1's bound over the world and every task (default)", bound


def _refuse_existing(path: Path | None, overwrite: bool) -> None:
    """Refuse ``--out`` before any work: an existing file without ``--overwrite``, a missing directory, or
    something other than a regular file (a directory, FIFO, device or dangling link; a link is written
    through to its target)."""
    from ..files.world_file import write_target

    if path is None:
        return
    if not path.parent.is_dir():
        raise GolemmError(f"{path}: directory {path.parent} does not exist")
    write_target(path, "report")
    if path.exists() and not overwrite:
        raise GolemmError(f"{path} already exists; refusing to overwrite the report (pass --overwrite)")

