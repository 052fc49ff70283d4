"""Argument helpers shared by the verbs: value syntax (goals, cells, rationals, rewards, joint states), the
builder options of a world given by spec, the progress bar, and the command line's exit statuses."""

from __future__ import annotations

import argparse
import math
import re
import sys
from fractions import Fraction

from ..core.arithmetic import as_fraction
from ..core.errors import GolemmError
from ..core.worlds.grid import GOAL_CONVENTIONS
from ..interfaces.export import BUILDERS, NAMED_PREFIX, named_instances, world_from_spec

WORLD_KINDS = ("ring", "grid", "file")
#: Exit status of an internal error (a bug): EX_SOFTWARE of sysexits.h, apart from 1 (a result) and 2 (bad input).
EXIT_INTERNAL_ERROR = 70
#: Number of joint states summarised when no ``--state`` is given.
DEFAULT_SAMPLES = 3


class CommandLineError(GolemmError):
    """Command-line options that do not fit together or do not fit the world."""


# ====================================================================== argument syntax
_INT = re.compile(r"[+-]?\d+")


def parse_int_rows(text: str) -> list[tuple[int, ...]]:
    """``"1,2;3,4"`` -> ``[(1, 2), (3, 4)]`` (rows by ``;``, entries by ``,``).

    >>> parse_int_rows("1,1; 2,2")
    [(1, 1), (2, 2)]
    """
    rows = []
    for part in text.split(";"):
        items = [x.strip() for x in part.split(",")]
        if not all(_INT.fullmatch(x) for x in items):
            raise argparse.ArgumentTypeError(
                f"{text!r} is not a ';'-separated list of ','-separated integers"
            )
        rows.append(tuple(int(x) for x in items))
    return rows


def goals_arg(text: str) -> int | list[tuple[int, ...]]:
    """``--goals``: an int (that many random grid cells) or ``"x,y;x,y"`` / per-agent ring cells."""
    text = text.strip()
    if _INT.fullmatch(text):
        return int(text)
    return parse_int_rows(text)


def cells_arg(text: str) -> list[tuple[int, int]]:
    """``--walls``: ``"x,y;x,y"``; an empty string means no cell."""
    if not text.strip():
        return []
    rows = parse_int_rows(text)
    if any(len(r) != 2 for r in rows):
        raise argparse.ArgumentTypeError(f"{text!r}: every cell must be an 'x,y' pair")
    return rows


def rational_arg(text: str) -> Fraction:
    """A rational number read exactly: ``-1/100``, ``-0.01``, ``10``."""
    try:
        return as_fraction(text)
    except GolemmError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def rewards_arg(text: str) -> list:
    """``--task-rewards``: ``"10,-10"`` (every agent) or ``"10,-10;5,5"`` (one row per agent)."""
    rows = [[rational_arg(x) for x in part.split(",")] for part in text.split(";")]
    return rows[0] if ";" not in text else rows


def bitmask_arg(text: str) -> int:
    """``--desirable``: an int, also ``0b1010`` or ``0xa``."""
    try:
        value = int(text, 0)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer bitmask") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"bitmask {text!r} must be >= 0")
    return value


def positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not value > 0 or not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} must be a positive number")
    return value


def _component(token: str):
    token = token.strip()
    if _INT.fullmatch(token):
        return int(token)
    low = token.lower()
    if low in ("true", "false"):
        return low == "true"
    if low == "none":
        return None
    return token


def parse_joint_state(text: str) -> tuple:
    """Labels of a joint state in the ``--state`` syntax (module docstring).

    >>> parse_joint_state("1,1,false;2,2,0")
    ((1, 1, False), (2, 2, 0))
    """
    labels = []
    for part in text.split(";"):
        items = [_component(x) for x in part.split(",")]
        labels.append(items[0] if len(items) == 1 else tuple(items))
    return tuple(labels)


def format_joint_state(labels) -> str:
    """Inverse of :func:`parse_joint_state` for labels made of ints, bools, None and strings.

    >>> format_joint_state(((1, 1, False), (2, 2, True)))
    '1,1,false;2,2,true'
    """

    def one(x) -> str:
        if isinstance(x, tuple):
            return ",".join(one(y) for y in x)
        if isinstance(x, bool):
            return "true" if x else "false"
        if x is None:
            return "none"
        return str(x)

    return ";".join(one(x) for x in labels)


def progress_bar(total: int, *, desc: str, unit: str, disable: bool = False, leave: bool = True):
    """A tqdm bar on stderr, shown only when stderr is a terminal (reports on stdout stay clean)."""
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit=unit, disable=disable or not sys.stderr.isatty(), file=sys.stderr,
                leave=leave)


#: Options whose value may start with a minus sign (``--task-rewards -50,50``, ``--step-reward -1/100``).
NEGATIVE_VALUE_OPTIONS = ("--task-rewards", "--step-reward", "--penalty")
_NEGATIVE_VALUE = re.compile(r"-[\d.]")


def attach_negative_values(argv: list[str]) -> list[str]:
    """``--task-rewards -50,50`` as ``--task-rewards=-50,50`` (argparse reads a token that starts with a minus
    sign and is not a single number as an option); only for :data:`NEGATIVE_VALUE_OPTIONS`, before ``--``.

    >>> attach_negative_values(["solve", "--task-rewards", "-50,50", "--penalty", "-1/2", "--state", "1,1,0"])
    ['solve', '--task-rewards=-50,50', '--penalty=-1/2', '--state', '1,1,0']
    """
    out, k = [], 0
    while k < len(argv):
        token = argv[k]
        if token == "--":
            return out + argv[k:]
        if token in NEGATIVE_VALUE_OPTIONS and k + 1 < len(argv) and _NEGATIVE_VALUE.match(argv[k + 1]):
            out.append(f"{token}={argv[k + 1]}")
            k += 2
            continue
        out.append(token)
        k += 1
    return out


# ====================================================================== worlds by spec (compare, export, crosscheck)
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


def world_spec_help() -> str:
    return (f"a world file, '{NAMED_PREFIX}NAME' (a named claim instance: {', '.join(named_instances())}) "
            f"or a builder ({', '.join(BUILDERS)}) with the builder options below")


def add_world_options(p: argparse.ArgumentParser) -> None:
    b = p.add_argument_group("builder options (WORLD = ring, grid or random; golemm_verify.core.worlds)")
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


def specified_world(args):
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
