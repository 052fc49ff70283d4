"""``golemm-verify export WORLD --out PATH``: write a built-in world (the ring of Section 3.1, the grid of
Section 4) or a named claim instance, with its tasks and the reward bounds over all of them, as a
golemm-verify/world file (docs/file-format.md), so that other implementations load the very worlds the claims
use."""

from __future__ import annotations

from pathlib import Path

from ..core.errors import GolemmError
from ..interfaces.export import BUILDERS, NAMED_PREFIX, named_instances
from ._args import add_world_options, specified_world, world_spec_help


def add_parser(subparsers) -> None:
    e = subparsers.add_parser(
        "export",
        help="write a built-in world or a named claim instance, with its tasks, as a world file",
        description="Write WORLD (a builder with its options, or a named claim instance) and its tasks as a "
        "golemm-verify/world file with the reward bounds over all its tasks, so that other implementations "
        "load the very worlds the claims use.",
    )
    e.add_argument("world", metavar="WORLD", nargs="?", help=world_spec_help())
    e.add_argument("--out", type=Path, default=None, metavar="PATH", help="the world file to write")
    e.add_argument("--overwrite", action="store_true", help="allow replacing a different existing file")
    e.add_argument("--list", action="store_true", help="list the builders and the named instances")
    add_world_options(e)
    e.set_defaults(func=run)


def run(args) -> int:
    if args.list:
        print("builders:        " + ", ".join(BUILDERS))
        print("named instances: " + ", ".join(NAMED_PREFIX + n for n in named_instances()))
        return 0
    if args.world is None or args.out is None:
        raise GolemmError("export needs WORLD and --out PATH (or --list)")
    if args.world not in BUILDERS and not args.world.startswith(NAMED_PREFIX):
        raise GolemmError(f"export takes a builder ({', '.join(BUILDERS)}) or '{NAMED_PREFIX}NAME', "
                          f"got {args.world!r}")
    from ..interfaces.export import export_world

    specified = specified_world(args)
    path = export_world(args.out, specified, overwrite=args.overwrite)
    tasks = ", ".join(f"{t.name!r}" for t in specified.tasks)
    print(f"wrote {path}: {specified.world.summary()}; tasks {tasks}; penalty at the bound "
          f"R~_min = {specified.penalty()}")
    return 0
