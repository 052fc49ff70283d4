"""``golemm-verify crosscheck WORLD [--storm] [--prism-out PATH]``: a second opinion from Storm."""

from __future__ import annotations

from pathlib import Path

from ..core.errors import GolemmError
from ._args import (
    add_world_options,
    progress_bar,
    rational_arg,
    specified_world,
    world_spec_help,
)


def add_parser(subparsers) -> None:

    p = subparsers.add_parser(
        "crosscheck",
        help="re-solve a world's task (and its WVF) with Storm's exact engine and compare every value",
        description="State WORLD's task (Section 2) and its world value function (Definitions 1-3) as Storm's "
        "minimal expected total cost until every agent has terminated, with the costs shifted to be non-negative "
        "(golemm_verify.interfaces.crosscheck explains the shift), write it in the PRISM language (--prism-out) and/or "
        "solve it with Storm's exact engine (--storm, needs the 'storm' extra) and compare every value with the "
        "oracle's. Exit status 0 when all agree, 1 on a disagreement, 2 for bad input.",
    )
    p.add_argument("world", metavar="WORLD", help=world_spec_help())
    p.add_argument("--storm", action="store_true", help="solve with stormpy (exact rationals) and compare")
    p.add_argument("--prism-out", type=Path, default=None, metavar="PATH",
                   help="write the (shifted) problem as a PRISM program; with --kind both, the WVF's")
    p.add_argument("--overwrite", action="store_true", help="allow --prism-out to replace a different file")
    p.add_argument("--task", default=None, metavar="NAME", help="the task (default: the world's first)")
    p.add_argument("--no-progress", action="store_true",
                   help="no progress bar (shown on stderr only when it is a terminal)")
    p.add_argument("--kind", choices=("task", "wvf", "both"), default="both",
                   help="task: V*(s); wvf: V-bar*(s, g) for every joint goal; both (default)")
    p.add_argument("--penalty", type=rational_arg, default=None, metavar="R",
                   help="R~_min of the WVF (default: Definition 1's bound over the world's tasks)")
    add_world_options(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from ..core.solve import solve_task, solve_wvf
    from ..interfaces.crosscheck.prism import storm_problem, write_prism
    from ..interfaces.crosscheck.storm import crosscheck

    if not args.storm and args.prism_out is None:
        raise GolemmError("crosscheck needs --storm (solve with Storm and compare) and/or --prism-out PATH")
    if args.prism_out is not None:
        from ..files.world_file import write_target

        write_target(args.prism_out, "PRISM file")  # a directory, FIFO or device: refused before any work
    if args.prism_out is not None and args.prism_out.exists() and not args.overwrite:
        raise GolemmError(f"{args.prism_out} already exists; refusing to overwrite it (pass --overwrite)")
    if args.storm:
        from ..interfaces.crosscheck.storm import _stormpy

        _stormpy()  # a missing extra fails before any work
    specified = specified_world(args)
    world, task = specified.world, specified.task(args.task)
    kinds = ("task", "wvf") if args.kind == "both" else (args.kind,)
    penalty = None
    if "wvf" in kinds:
        penalty = args.penalty if args.penalty is not None else specified.penalty()
    print(f"world    {world.summary()}")
    print(f"task     {task.name or '(unnamed)'}" + (f"   penalty R~_min = {penalty}" if penalty is not None else ""))
    status = 0
    bar = progress_bar(len(kinds), desc="crosscheck", unit="solve", disable=args.no_progress,
                       leave=False)
    for kind in kinds:
        bar.set_postfix_str(f"{kind}: oracle and Storm")
        if args.prism_out is not None and kind == kinds[-1]:
            ours = (solve_task(world, task).v if kind == "task" else solve_wvf(world, task, penalty).v)
            problem = storm_problem(world, task, kind=kind, penalty=penalty, oracle_values=ours)
            write_prism(args.prism_out, problem, overwrite=args.overwrite)
            print(f"wrote {args.prism_out} ({kind}, costs shifted by the {problem.potential} potential)")
        if args.storm:
            result = crosscheck(world, task, kind=kind, penalty=penalty)
            what = "V*(s)" if kind == "task" else "V-bar*(s, g)"
            if result.agrees:
                print(f"{kind:<8} Storm (exact) agrees on all {result.compared} values {what} "
                      f"(costs shifted by the {result.potential} potential)")
            else:
                status = 1
                print(f"{kind:<8} Storm DISAGREES on {len(result.mismatches)}+ of {result.compared} values {what}:")
                for s, k, ours_v, storm_v in result.mismatches:
                    print(f"  s = {world.state_label(s)}, k = {k}: oracle {ours_v}, Storm {storm_v}")
        bar.update(1)
    bar.close()
    return status
