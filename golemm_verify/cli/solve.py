"""``golemm-verify solve``: build (or load) a world and a task, solve ``Q*`` of the task (Section 2) and the
world value function ``Q-bar*`` of Definitions 1-3 exactly, and print a summary: sizes, reward bounds, ``D``
and the penalty ``R~_min``, sweeps and times, and at a few joint states ``V*(s)``, the greedy action,
``max_g V-bar*(s, g)`` (equal to ``V*(s)`` by Theorem 1 (ii)) and the greedy rollout."""

from __future__ import annotations

import inspect
import math
import sys
import time
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np

from ..core.arithmetic import ARITHMETICS, FLOAT_ATOL, FLOAT_RTOL, numerator_bytes
from ..core.diameter import D_READINGS, STATE_COUNT, diameter, penalty_warning
from ..core.errors import GolemmError, WorldTooLargeError
from ..core.rewards import default_bounds, penalty_bound
from ..core.solve import METHODS, solve_task, solve_wvf, wvf_memory_estimate
from ..core.world import DEFAULT_MEMORY_BUDGET, MAX_JOINT_STATES, Task, World, check_size
from ._args import (
    DEFAULT_SAMPLES,
    WORLD_KINDS,
    CommandLineError,
    bitmask_arg,
    cells_arg,
    format_joint_state,
    goals_arg,
    parse_joint_state,
    positive_float,
    rational_arg,
    rewards_arg,
)


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "solve",
        help="solve Q* of a task and its world value function exactly (Section 2, Defs. 1-3)",
        description=(
            "Build a world (the Figure 1 ring, the Section 4 grid, or a world file), pick a task "
            "(terminal rewards R_hat^i, Section 2), solve Q*_M and the world value function "
            "Q-bar*_M of Definition 3 with the extended rewards of Definitions 1-2, and print "
            "a summary."
        ),
        epilog=(
            "Joint states for --state: agents separated by ';', label components by ','; "
            "e.g. '1,1,0;2,2,0' for grid agents (x, y, done) or '0,false;2,false' for ring "
            "agents (cell, done)."
        ),
    )
    w = p.add_argument_group("world (Section 2: the background CM-MDP M_B and goals G^i)")
    w.add_argument(
        "--world",
        choices=WORLD_KINDS,
        default=None,
        help="ring: Figure 1's ring world (Section 3.1); grid: Section 4's grid world; "
        "file: a world file (--world-file).  Default: file if --world-file is given, else grid",
    )
    w.add_argument(
        "--agents",
        type=int,
        default=None,
        metavar="N",
        help="number of agents n (paper: n > 1; Section 4 uses 2)",
    )
    w.add_argument("--ring-size", type=int, default=None, metavar="K", help="ring: number of cells")
    w.add_argument(
        "--shared-ring",
        action="store_true",
        default=None,
        help="ring: all agents share one ring and block each other",
    )
    w.add_argument("--width", type=int, default=None, help="grid: width (Section 4)")
    w.add_argument("--height", type=int, default=None, help="grid: height (Section 4)")
    w.add_argument(
        "--goals",
        type=goals_arg,
        default=None,
        metavar="SPEC",
        help="grid: an int k (k random free cells drawn with --seed, Section 4's 'randomised "
        "locations') or cells 'x,y;x,y'; ring: per-agent goal cells 'c;c' (agent 0; agent 1), "
        "several cells of one agent as 'c,c'",
    )
    w.add_argument(
        "--walls",
        type=cells_arg,
        default=None,
        metavar="CELLS",
        help="grid: blocked cells 'x,y;x,y'",
    )
    w.add_argument("--seed", type=int, default=None, help="grid: seed of the random goal cells")
    w.add_argument(
        "--step-reward",
        type=rational_arg,
        default=None,
        metavar="R",
        help="background reward R_B^i per step of a non-terminated agent, exact "
        "(grid default -0.01 as in Section 4, ring default -1); must be < 0",
    )
    w.add_argument(
        "--world-file",
        type=Path,
        default=None,
        metavar="PATH",
        help="a golemm-verify/world JSON file (docs/file-format.md)",
    )
    w.add_argument(
        "--max-joint-states",
        type=int,
        default=MAX_JOINT_STATES,
        metavar="N",
        help="refuse, before enumerating, worlds with more joint states "
        f"(default {MAX_JOINT_STATES:,})",
    )

    t = p.add_argument_group("task (Section 2: terminal rewards R_hat^i_M)")
    t.add_argument(
        "--task-rewards",
        type=rewards_arg,
        default=None,
        metavar="R,R,...",
        help="terminal reward of each goal, e.g. '10,-10,10,-10' for all agents of a "
        "homogeneous world (Section 4's +-10), or one row per agent '1;1,2'; a leading minus sign works with "
        "or without '=' (--task-rewards -50,50)",
    )
    t.add_argument(
        "--desirable",
        type=bitmask_arg,
        default=None,
        metavar="BITMASK",
        help="grid: bit k set = goal k is desirable (+10), else -10 (Section 4; other magnitudes: "
        "--task-rewards)",
    )
    t.add_argument(
        "--task-name",
        default=None,
        metavar="NAME",
        help="file: a task stored in the world file (default: its first task)",
    )

    s = p.add_argument_group("solver (Definitions 1-3)")
    s.add_argument(
        "--arithmetic",
        choices=ARITHMETICS,
        default="exact",
        help="exact: rational arithmetic on scaled integers; float: float64 (default exact)",
    )
    s.add_argument(
        "--method",
        choices=METHODS,
        default="fast",
        help="fast: the layered solver (golemm_verify.core.fastsolve, Theorems 6-7 as speed-ups, compiled); "
        "plain: the reference value iteration over the whole table; both give the same values "
        "(default fast)",
    )
    s.add_argument(
        "--d-reading",
        choices=D_READINGS,
        default=STATE_COUNT,
        help="which reading of D in Definition 1 sets the penalty "
        f"(golemm_verify.core.diameter; default {STATE_COUNT})",
    )
    s.add_argument(
        "--penalty",
        type=rational_arg,
        default=None,
        metavar="R",
        help="R~_min of Definition 1 (default: the bound n((R_min - R_max) D + R_min))",
    )
    s.add_argument(
        "--kind",
        choices=("wvf", "task"),
        default="wvf",
        help="wvf: solve Q* and the WVF Q-bar* (Definition 3); task: Q* only",
    )
    s.add_argument(
        "--memory-budget",
        type=positive_float,
        default=DEFAULT_MEMORY_BUDGET / 2**30,
        metavar="GIB",
        help="refuse, before allocating, a WVF solve needing more memory (GiB; "
        f"default {DEFAULT_MEMORY_BUDGET / 2**30:g})",
    )

    o = p.add_argument_group("output")
    o.add_argument(
        "--state",
        action="append",
        type=parse_joint_state,
        default=None,
        metavar="LABELS",
        help="joint state to report (repeatable), e.g. '1,1,0;2,2,0'; "
        f"default: {DEFAULT_SAMPLES} sample states",
    )
    o.add_argument(
        "--out",
        type=Path,
        default=None,
        metavar="PATH",
        help="write the solution (.npz, docs/file-format.md); the WVF for --kind wvf",
    )
    o.add_argument(
        "--save-world",
        type=Path,
        default=None,
        metavar="PATH",
        help="also write the world and task as a world file",
    )
    o.add_argument(
        "--overwrite",
        action="store_true",
        help="allow --out / --save-world to replace existing files",
    )
    p.set_defaults(func=run)


# ====================================================================== solve: world and task
_WORLD_OPTIONS = {
    "ring": ("agents", "ring_size", "goals", "step_reward", "shared_ring"),
    "grid": ("agents", "width", "height", "goals", "walls", "seed", "step_reward"),
    "file": ("world_file", "task_name"),
}
_ALL_WORLD_OPTIONS = (
    "agents",
    "ring_size",
    "shared_ring",
    "width",
    "height",
    "goals",
    "walls",
    "seed",
    "step_reward",
    "world_file",
    "task_name",
)


def world_kind(args) -> str:
    return args.world or ("file" if args.world_file is not None else "grid")


def check_options(args) -> None:
    """Refuse options that do not apply to the chosen world instead of ignoring them."""
    kind = world_kind(args)
    for opt in _ALL_WORLD_OPTIONS:
        if getattr(args, opt) is not None and opt not in _WORLD_OPTIONS[kind]:
            raise CommandLineError(f"--{opt.replace('_', '-')} does not apply to --world {kind}")
    if kind == "file" and args.world_file is None:
        raise CommandLineError("--world file needs --world-file PATH")
    if args.desirable is not None and kind != "grid":
        raise CommandLineError("--desirable applies to --world grid (Section 4's tasks)")
    if args.desirable is not None and args.task_rewards is not None:
        raise CommandLineError("give either --task-rewards or --desirable, not both")


def builder_kwargs(args) -> dict:
    """Keyword arguments for the builder; options not given keep the builder's defaults."""
    kind = world_kind(args)
    names = {"agents": "n_agents"}
    kwargs = {}
    for opt in _WORLD_OPTIONS[kind]:
        value = getattr(args, opt)
        if value is not None and opt not in ("world_file", "task_name"):
            kwargs[names.get(opt, opt)] = value
    if kind == "ring" and isinstance(kwargs.get("goals"), int):
        kwargs["goals"] = [(kwargs["goals"],)]
    if kind == "grid" and "goals" in kwargs and not isinstance(kwargs["goals"], int):
        if any(len(c) != 2 for c in kwargs["goals"]):
            raise CommandLineError(f"grid goals must be 'x,y' cells, got {kwargs['goals']!r}")
    if kind != "file":
        kwargs["max_joint_states"] = args.max_joint_states
    return kwargs


@dataclass(frozen=True)
class _Sizes:
    """Just the sizes :func:`wvf_memory_estimate` reads, known before a world is built."""

    name: str
    n_states: int
    n_actions: int
    n_joint_goals: int


def precheck_grid(kwargs: dict, args) -> None:
    """Refuse a too-large grid from its exact joint-state count, before any table is built."""
    from ..core.worlds import GRID_ACTIONS, grid_joint_state_count, grid_world

    defaults = {
        k: v.default
        for k, v in inspect.signature(grid_world).parameters.items()
        if v.default is not inspect.Parameter.empty
    }
    full = {**defaults, **kwargs}  # the builder's own defaults for options not given
    n_states = grid_joint_state_count(
        full["width"], full["height"], full["goals"], full["n_agents"], full["walls"], full["seed"]
    )
    n_agents = full["n_agents"]
    n_actions = len(GRID_ACTIONS) ** n_agents
    name = f"grid {full['width']}x{full['height']} with {n_agents} agents"
    try:  # the step cost's compact numerator, as the builder counts it (a bad step cost: the builder says so)
        reward_bytes = numerator_bytes(full["step_reward"])
    except GolemmError:
        reward_bytes = 8
    check_size(n_states, n_actions, n_agents, max_joint_states=args.max_joint_states, what=name,
               reward_bytes=reward_bytes)
    goals = full["goals"]
    n_goals = goals if isinstance(goals, int) else len(goals)
    if args.kind == "wvf":
        sizes = _Sizes(name, n_states, n_actions, n_goals**n_agents)
        if args.method == "plain":
            needed = wvf_memory_estimate(sizes, "plain")
        else:  # the materialised Q-bar and V-bar, a part of the layered need (checked in full once built)
            needed = n_states * n_goals**n_agents * (n_actions + 1) * 8
        _refuse_wvf(sizes, needed, _budget(args))


def _budget(args) -> int:
    return int(args.memory_budget * 2**30)


def _refuse_wvf(sizes, needed: int, budget: int) -> None:
    if needed > budget:
        raise WorldTooLargeError(
            f"{sizes.name}: a world value function over |S|={sizes.n_states:,} joint states, "
            f"|G|={sizes.n_joint_goals:,} joint goals and |A|={sizes.n_actions:,} joint actions "
            f"needs about {needed / 2**30:.2f} GiB, over the budget of {budget / 2**30:.2f} GiB "
            "(--memory-budget)",
            witness=needed,
        )


def load_world_and_task(args, *, with_file_tasks: bool = False):
    """The world, the task and stored reward bounds (file worlds only) that ``args`` describe.

    With ``with_file_tasks`` also every task stored in the world file (empty for builders).
    """
    from ..core.worlds import grid_world, ring_world

    check_options(args)
    kind = world_kind(args)
    bounds = None
    file_tasks: list[Task] = []
    if kind == "file":
        from ..files.world_file import read_world_file

        wf = read_world_file(args.world_file, max_joint_states=args.max_joint_states)
        world, file_tasks, bounds = wf.world, wf.tasks, wf.bounds
    else:
        kwargs = builder_kwargs(args)
        if kind == "grid":
            precheck_grid(kwargs, args)
        world = (grid_world if kind == "grid" else ring_world)(**kwargs)
    task = pick_task(args, world, kind, file_tasks)
    return (world, task, bounds, file_tasks) if with_file_tasks else (world, task, bounds)


def pick_task(args, world: World, kind: str, file_tasks: list[Task]) -> Task:
    """The task of ``--task-rewards`` / ``--desirable`` / ``--task-name``, else the default one."""
    from ..core.worlds import grid_task

    if args.task_rewards is not None:
        return Task.from_rewards(world, args.task_rewards, name="--task-rewards")
    if kind == "grid":
        n_goals = len(world.goals[0])
        mask = (1 << n_goals) - 1 if args.desirable is None else args.desirable
        return grid_task(world, mask)
    if kind == "ring":
        return Task.from_rewards(world, [[1] * len(g) for g in world.goals], name="all rewards 1")
    if args.task_name is not None:
        for task in file_tasks:
            if task.name == args.task_name:
                return task
        names = ", ".join(repr(t.name) for t in file_tasks) or "none"
        raise CommandLineError(
            f"{args.world_file} has no task named {args.task_name!r} (tasks: {names})"
        )
    if not file_tasks:
        raise CommandLineError(f"{args.world_file} stores no task; pass --task-rewards")
    return file_tasks[0]


# ====================================================================== solve: run
def _fmt(value) -> str:
    """``3907/100 = 39.07`` for a Fraction, ``39.07`` for a float."""
    if isinstance(value, Fraction):
        if value.denominator == 1:
            return str(value.numerator)
        return f"{value} = {float(value):.10g}"
    return f"{float(value):.12g}"


def _value(raw, denominator: int, arithmetic: str):
    if arithmetic == "float":
        return float(raw)
    return Fraction(int(raw), denominator)


def _same(left, right) -> bool:
    if isinstance(left, Fraction) and isinstance(right, Fraction):
        return left == right
    return math.isclose(float(left), float(right), rel_tol=FLOAT_RTOL, abs_tol=FLOAT_ATOL)


def sample_states(world: World, k: int = DEFAULT_SAMPLES) -> list[int]:
    """``k`` evenly spaced joint states where no agent has terminated (else not all)."""
    pool = np.flatnonzero(~world.terminated.any(axis=1))
    if len(pool) == 0:
        pool = np.flatnonzero(~world.all_terminated)
    if len(pool) == 0:
        return [0]
    picks = np.unique(np.linspace(0, len(pool) - 1, num=min(k, len(pool))).round().astype(int))
    return [int(pool[i]) for i in picks]


def chosen_states(args, world: World) -> list[int]:
    if not args.state:
        return sample_states(world)
    out = []
    for labels in args.state:
        try:
            out.append(world.state_index(labels))
        except GolemmError as exc:
            example = format_joint_state(world.state_label(sample_states(world, 1)[0]))
            raise CommandLineError(
                f"--state {format_joint_state(labels)!r}: {exc} (a joint state of this world "
                f"looks like {example!r})"
            ) from None
    return out


def _refuse_existing(path: Path | None, overwrite: bool, what: str) -> None:
    """Refuse, before any work, an output that exists, is a dangling link or lies in a missing directory."""
    if path is None:
        return
    if path.is_symlink() and not path.exists():
        raise CommandLineError(f"{path} is a dangling symbolic link; refusing to replace it with the {what}")
    if path.is_dir():
        raise CommandLineError(f"{path} is a directory, not a path for the {what}")
    if not path.parent.is_dir():
        raise CommandLineError(f"cannot write the {what} {path}: directory {path.parent} does not exist")
    if path.exists() and not overwrite:
        raise CommandLineError(
            f"{path} already exists; refusing to overwrite the {what} (pass --overwrite)"
        )


def run(args) -> int:
    out = sys.stdout
    _refuse_existing(args.out, args.overwrite, "solution file")
    _refuse_existing(args.save_world, args.overwrite, "world file")
    if args.out is not None and args.save_world is not None and args.out.resolve() == args.save_world.resolve():
        raise CommandLineError(f"--out and --save-world both name {args.out}; give two different files")
    world, task, stored_bounds, file_tasks = load_world_and_task(args, with_file_tasks=True)
    states = chosen_states(args, world)
    # one rule with compare and export: the bounds over the world and every task of it (Definition 1)
    bounds = default_bounds(world, task, *(t for t in file_tasks if t is not task), bounds=stored_bounds)
    d = diameter(world, args.d_reading)
    bound = penalty_bound(world.n_agents, bounds.r_min, bounds.r_max, d)
    penalty = bound if args.penalty is None else args.penalty
    warning = None if args.kind != "wvf" else penalty_warning(penalty, bound)
    if args.kind == "wvf":
        _refuse_wvf(world, wvf_memory_estimate(world, args.method), _budget(args))

    t0 = time.perf_counter()
    task_sol = solve_task(world, task, arithmetic=args.arithmetic, method=args.method)
    task_time = time.perf_counter() - t0
    wvf_sol, wvf_time = None, 0.0
    if args.kind == "wvf":
        t0 = time.perf_counter()
        wvf_sol = solve_wvf(
            world, task, penalty, arithmetic=args.arithmetic, memory_budget=_budget(args), method=args.method
        )
        wvf_time = time.perf_counter() - t0

    print_header(out, world, task, bounds, stored_bounds is not None, d, args, penalty, bound)
    if warning is not None:
        print(f"warning: {warning}", file=sys.stderr)
    print(f"solve    arithmetic {args.arithmetic}", file=out)
    error = None
    if args.arithmetic == "float":
        error = _float_error(world, task, penalty if wvf_sol is not None else None,
                             max(task_sol.sweeps, wvf_sol.sweeps if wvf_sol is not None else 0))
        print(f"  float64 values lie within {error:.3g} of the exact ones (rounding bound u R L (L+5)/2 with L "
              "the steps a value sums, golemm_verify.core.arithmetic.float_error_bound)", file=out)
    # the plain solver counts its sweeps; the layered one bounds the steps a value sums (fastsolve.steps_bound)
    steps = "sweeps" if args.method == "plain" else "method fast, steps <="
    print(f"  Q*       {steps} {task_sol.sweeps}   time {task_time:.3f} s", file=out)
    if wvf_sol is not None:
        n_values = world.n_states * world.n_joint_goals * world.n_actions
        print(
            f"  Q-bar*   {steps} {wvf_sol.sweeps}   time {wvf_time:.3f} s   "
            f"({n_values:,} values Q-bar*(s, g, a))",
            file=out,
        )
    for s in states:
        print_state(out, world, task_sol, wvf_sol, s)
        if error is not None and not world.all_terminated[s]:
            v = float(task_sol.v_raw[s])
            if error > FLOAT_RTOL * abs(v):
                print(f"  warning: float64 may be off by up to {error:.3g} here, so even a relative {FLOAT_RTOL:g} "
                      "is not guaranteed (rewards of very different magnitudes); use --arithmetic exact",
                      file=out)

    if args.save_world is not None:
        from ..files.world_file import save_world

        save_world(args.save_world, world, [task], bounds=stored_bounds, overwrite=args.overwrite)
        print(f"wrote world file {args.save_world}", file=out)
    if args.out is not None:
        from ..files.world_file import save_solution

        save_solution(args.out, wvf_sol or task_sol, overwrite=args.overwrite)
        print(f"wrote {'wvf' if wvf_sol else 'task'} solution {args.out}", file=out)
    return 0


def _float_error(world: World, task: Task, penalty, sweeps: int) -> float:
    """:func:`float_error_bound` of this solve: ``R`` from the team rewards (and the penalty for a WVF)."""
    from ..core.arithmetic import float_error_bound
    from ..core.rewards import task_reward

    reward, den = task_reward(world, task)
    largest = Fraction(int(np.abs(np.asarray(reward, dtype=object)).max(initial=0)), den)
    if penalty is not None:  # an extended reward swaps a goal reward for the penalty (Definition 2)
        goal = max((abs(r) for row in task.goal_reward for r in row), default=Fraction(0))
        largest += world.n_agents * (abs(Fraction(penalty)) + goal)
    return float_error_bound(largest, sweeps)


def print_header(out, world, task, bounds, stored, d, args, penalty, bound) -> None:
    goals = ", ".join(str(len(g)) for g in world.goals)
    print(f"world    {world.name}", file=out)
    print(
        f"  n = {world.n_agents} agents   |S| = {world.n_states}   |A| = {world.n_actions}   "
        f"|G^i| = ({goals})   |G| = {world.n_joint_goals}",
        file=out,
    )
    rewards = "; ".join(
        f"agent {i} [{', '.join(str(r) for r in row)}]" for i, row in enumerate(task.goal_reward)
    )
    print(f"task     {task.name or '(unnamed)'}   terminal rewards R_hat^i: {rewards}", file=out)
    source = "stored in the world file" if stored else "derived from the world and its tasks"
    print(
        f"rewards  r_min = {bounds.r_min}   r_max = {bounds.r_max}   ({source}; Section 2)",
        file=out,
    )
    print(f"D        = {d}   (reading: {args.d_reading}; Definition 1)", file=out)
    if args.penalty is None:
        print(
            f"R~min    = {_fmt(penalty)}   (penalty at the bound n((r_min - r_max) D + r_min) "
            "of Definition 1)",
            file=out,
        )
    else:
        ok = "satisfies" if penalty <= bound else "VIOLATES"
        print(
            f"R~min    = {_fmt(penalty)}   (--penalty; {ok} R~min <= {_fmt(bound)} of "
            "Definition 1)",
            file=out,
        )


def print_state(out, world: World, task_sol, wvf_sol, s: int) -> None:
    arith = task_sol.arithmetic
    v_star = _value(task_sol.v_raw[s], task_sol.denominator, arith)
    optimal = task_sol.optimal_actions(s)
    print(f"state    {format_joint_state(world.state_label(s))}   [index {s}]", file=out)
    print(f"  V*(s) = {_fmt(v_star)}", file=out)
    if world.all_terminated[s]:
        print("  every agent has terminated: V*(s) = 0, no action matters", file=out)
        return
    print(
        f"  greedy action = {_action(world, int(optimal[0]))}   "
        f"({len(optimal)} of {world.n_actions} joint actions optimal)",
        file=out,
    )
    if wvf_sol is not None:
        g = int(np.argmax(wvf_sol.v_raw[s]))
        best = _value(wvf_sol.v_raw[s, g], wvf_sol.denominator, arith)
        verdict = "equals V*(s)" if _same(best, v_star) else "DIFFERS from V*(s)"
        print(
            f"  max_g V-bar*(s, g) = {_fmt(best)}   at g = {world.joint_goal_label(g)}   "
            f"({verdict}; Theorem 1 (ii))",
            file=out,
        )
        q_task = wvf_sol.q_raw[s].max(axis=0)  # max_g Q-bar*(s, g, a), shape (A,)
        a_wvf = int(np.flatnonzero(q_task == q_task.max())[0])
        ok = "optimal" if a_wvf in set(optimal.tolist()) else "NOT optimal"
        print(
            f"  WVF greedy action = {_action(world, a_wvf)}   ({ok} for the task; "
            "argmax_a max_g Q-bar*(s, g, a))",
            file=out,
        )
    from ..core.policies import rollout_task

    traj = rollout_task(task_sol, s)
    ret = traj.team_return
    check = "= V*(s)" if _same(ret if arith == "exact" else float(ret), v_star) else "!= V*(s)"
    finals = ", ".join(f"agent {i} at {g}" for i, g in enumerate(traj.final_goal))
    steps = f"{len(traj)} step" + ("" if len(traj) == 1 else "s")
    print(
        f"  greedy rollout: {steps}, return {_fmt(ret)} ({check}), final goals: {finals}", file=out
    )


def _action(world: World, a: int) -> str:
    return "(" + ", ".join(world.action_label(a)) + ")"

