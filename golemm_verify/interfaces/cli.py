"""``golemm-verify compare`` and ``golemm-verify export`` (registered by :func:`add_parser`).

``compare WORLD THEIRS`` judges another implementation's answer ``THEIRS``
for ``WORLD`` (a world file, ``named:NAME`` or a builder ``ring`` / ``grid`` /
``random`` with its options) against the exact solution and exits 0 when it is
within the tolerance, 1 beyond it, 2 for bad input.  ``export WORLD --out PATH``
writes a built-in or named world with its tasks as a world file.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from ..cli import bitmask_arg, cells_arg, goals_arg, progress_bar, rational_arg, rewards_arg
from ..errors import GolemmError
from ..worlds.grid import GOAL_CONVENTIONS
from .answers import KINDS, WVF_KINDS, load_answer, load_index_map
from .export import BUILDERS, NAMED_PREFIX, named_instances, world_from_spec

#: Builder options: option dest -> (keyword of the builder, builders it applies to).
BUILDER_OPTIONS = {
    "agents": ("n_agents", ("ring", "grid", "random")),
    "ring_size": ("ring_size", ("ring",)),
    "shared_ring": ("shared_ring", ("ring",)),
    "width": ("width", ("grid",)),
    "height": ("height", ("grid",)),
    "goals": ("goals", ("ring", "grid")),
    "walls": ("walls", ("grid",)),
    "seed": ("seed", ("grid", "random")),
    "step_reward": ("step_reward", ("ring", "grid")),
    "local_states": ("n_local_states", ("random",)),
    "actions": ("n_actions", ("random",)),
    "goals_per_agent": ("goals_per_agent", ("random",)),
    "uncoupled": ("coupled", ("random",)),
    "goal_convention": ("goal_convention", ("grid",)),
}


def _world_spec_help() -> str:
    return (f"a world file, '{NAMED_PREFIX}NAME' (a named claim instance: {', '.join(named_instances())}) "
            f"or a builder ({', '.join(BUILDERS)}) with the builder options below")


def _add_world_options(p: argparse.ArgumentParser) -> None:
    b = p.add_argument_group("builder options (WORLD = ring, grid or random; golemm_verify.worlds)")
    b.add_argument("--agents", type=int, default=None, metavar="N", help="number of agents n")
    b.add_argument("--ring-size", type=int, default=None, metavar="K", help="ring: cells per ring")
    b.add_argument("--shared-ring", action="store_true", default=None, help="ring: one ring shared by all agents")
    b.add_argument("--width", type=int, default=None, help="grid: width")
    b.add_argument("--height", type=int, default=None, help="grid: height")
    b.add_argument("--goals", type=goals_arg, default=None, metavar="SPEC",
                   help="grid: k random cells or 'x,y;x,y'; ring: per-agent goal cells 'c,c;c'")
    b.add_argument("--walls", type=cells_arg, default=None, metavar="CELLS", help="grid: blocked cells 'x,y;x,y'")
    b.add_argument("--seed", type=int, default=None, help="grid: seed of random goal cells; random: world seed")
    b.add_argument("--step-reward", type=rational_arg, default=None, metavar="R",
                   help="ring, grid: background reward per step, exact (< 0)")
    b.add_argument("--goal-convention", choices=GOAL_CONVENTIONS, default=None,
                   help="grid: 'stay' (Section 4, default): STAY on a goal cell terminates and pays the goal; "
                   "'stay-then-step' (the single-agent WVF paper's code, Nangue Tasse et al. 2020): STAY enters a "
                   "last state (x, y, 'last'), the next step terminates and pays the goal (one step later)")
    b.add_argument("--local-states", type=int, default=None, metavar="K", help="random: |S^i|")
    b.add_argument("--actions", type=int, default=None, metavar="K", help="random: |A^i|")
    b.add_argument("--goals-per-agent", type=int, default=None, metavar="K", help="random: |G^i|")
    b.add_argument("--uncoupled", action="store_false", default=None,
                   help="random: agents do not interact (coupled=False)")
    b.add_argument("--task-rewards", type=rewards_arg, action="append", default=None, metavar="R,R,...",
                   help="a task's terminal rewards, '1,3;2' (one row per agent) or '10,-10' (all agents), in the "
                   "order of the goals; a leading minus sign works with or without '=' (--task-rewards -50,50); "
                   "repeat for several tasks M1, M2, ...")
    b.add_argument("--desirable", type=bitmask_arg, action="append", default=None, metavar="BITMASK",
                   help="grid: a Section 4 task, bit k set = goal k desirable (+10, else -10; other magnitudes: "
                   "--task-rewards); repeatable")


def _specified(args):
    params = {}
    for dest, (keyword, kinds) in BUILDER_OPTIONS.items():
        value = getattr(args, dest)
        if value is None:
            continue
        if args.world not in kinds:
            option = "--" + dest.replace("_", "-")
            raise GolemmError(f"{option} does not apply to the world {args.world!r} (only to {', '.join(kinds)})")
        params[keyword] = value
    if args.world == "ring" and isinstance(params.get("goals"), int):
        params["goals"] = [(params["goals"],)]
    return world_from_spec(args.world, params, args.task_rewards or (), args.desirable or ())


def add_parser(subparsers) -> None:
    c = subparsers.add_parser(
        "compare",
        help="judge another implementation's values or policy for a world against the exact solution",
        description="Judge THEIRS (a task's Q (S, A), a WVF (S, G, A), V tables or a deterministic policy, as "
        ".npy, .npz, CSV or JSON; docs/file-format.md) against the exact solution of WORLD: errors with the "
        "worst entry, states where the greedy policy is not optimal with the return lost from each start, and "
        "for a WVF the other tasks whose zero-shot inference (Theorem 5) is not optimal. Exit status 0 "
        "within the tolerance, 1 beyond it, 2 for bad input.",
    )
    c.add_argument("world", metavar="WORLD", help=_world_spec_help())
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
    c.add_argument("--exact", action="store_true", help="require rational equality (floats by decimal meaning)")
    c.add_argument("--atol", type=float, default=None, help="absolute tolerance (default 1e-9)")
    c.add_argument("--rtol", type=float, default=None, help="relative tolerance (default 1e-9)")
    c.add_argument("--format", choices=("text", "json"), default="text", help="report format (default text)")
    c.add_argument("--out", type=Path, default=None, metavar="PATH", help="also write the report to PATH")
    c.add_argument("--overwrite", action="store_true", help="allow --out to replace an existing file")
    c.add_argument("--no-progress", action="store_true",
                   help="no progress bar (shown on stderr only when it is a terminal)")
    _add_world_options(c)
    c.set_defaults(func=run_compare)

    e = subparsers.add_parser(
        "export",
        help="write a built-in world or a named claim instance, with its tasks, as a world file",
        description="Write WORLD (a builder with its options, or a named claim instance) and its tasks as a "
        "golemm-verify/world file with the reward bounds over all its tasks, so that other implementations "
        "load the very worlds the claims use.",
    )
    e.add_argument("world", metavar="WORLD", nargs="?", help=_world_spec_help())
    e.add_argument("--out", type=Path, default=None, metavar="PATH", help="the world file to write")
    e.add_argument("--overwrite", action="store_true", help="allow replacing a different existing file")
    e.add_argument("--list", action="store_true", help="list the builders and the named instances")
    _add_world_options(e)
    e.set_defaults(func=run_export)


def run_compare(args) -> int:
    from ..world_file import write_atomic
    from .compare import Tolerance, dumps_judgement, judge, render_text

    if args.exact and (args.atol is not None or args.rtol is not None):
        raise GolemmError("--exact does not take --atol / --rtol")
    _refuse_existing(args.out, args.overwrite)
    specified = _specified(args)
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
                          penalty_bound=bound, penalty_source=source, visits=visits, progress=advance)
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

    from .answers import AnswerFileError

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
    if path is None:
        return
    if path.exists() and not overwrite:
        raise GolemmError(f"{path} already exists; refusing to overwrite the report (pass --overwrite)")
    if not path.parent.is_dir():
        raise GolemmError(f"{path}: directory {path.parent} does not exist")


def run_export(args) -> int:
    if args.list:
        print("builders:        " + ", ".join(BUILDERS))
        print("named instances: " + ", ".join(NAMED_PREFIX + n for n in named_instances()))
        return 0
    if args.world is None or args.out is None:
        raise GolemmError("export needs WORLD and --out PATH (or --list)")
    if args.world not in BUILDERS and not args.world.startswith(NAMED_PREFIX):
        raise GolemmError(f"export takes a builder ({', '.join(BUILDERS)}) or '{NAMED_PREFIX}NAME', "
                          f"got {args.world!r}")
    from .export import export_world

    specified = _specified(args)
    path = export_world(args.out, specified, overwrite=args.overwrite)
    tasks = ", ".join(f"{t.name!r}" for t in specified.tasks)
    print(f"wrote {path}: {specified.world.summary()}; tasks {tasks}; penalty at the bound "
          f"R~_min = {specified.penalty()}")
    return 0
