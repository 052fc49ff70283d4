"""``golemm-verify learn``: train GOL (Algorithm 1, Section 3.4 and Appendix A.2), CQL or IQL on the oracle's
own tables of a world and task, and validate the learned table against the exact ``Q-bar*`` or ``Q*``, with the
zero-shot inference of Theorem 5 (Section 3.2) of every task from a learned world value function."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from ..learning.learners import ALGORITHMS
from ._args import goals_arg
from ._learning import LearnCommandError, add_learning_options, finite_arg, grid_arg


def add_parser(subparsers) -> None:
    """Register ``learn``."""
    p = subparsers.add_parser(
        "learn", help="train GOL (Algorithm 1), CQL or IQL and validate the table against the exact oracle",
        description="Train a tabular learner on the oracle's own tables of a world and task, then report the "
        "entry-wise error against the exact Q-bar* (GOL) or Q* (CQL, IQL) by kind of entry, whether the "
        "greedy policy is optimal from each evaluation start (exact returns), and for GOL the zero-shot "
        "inference (Theorem 5) of every task of the grid's distribution from the learned table.",
        epilog="exit status: 0 the learned table is validated (its greedy policy is optimal from every "
        "evaluation start, for GOL under --criterion, and for GOL every task is inferred optimally from every "
        "start); 1 it is not (the report says where); 2 bad input (one 'error:' line).")
    p.add_argument("world_file", nargs="?", type=Path, default=None, metavar="WORLD",
                   help="a golemm-verify/world JSON file; default: Section 4's grid (--grid, --goals)")
    p.add_argument("--grid", type=grid_arg, default=None, metavar="WxH", help="grid size (default 4x4)")
    p.add_argument("--goals", type=goals_arg, default=None, metavar="SPEC",
                   help="grid: K random goal cells (default 4) or the cells 'x,y;x,y'")
    p.add_argument("--agents", type=int, default=None, metavar="N", help="grid: number of agents (2)")
    p.add_argument("--world-seed", type=int, default=None, help="grid: seed of the goal cells (0)")
    p.add_argument("--desirable", type=int, default=None, metavar="BITMASK",
                   help="grid: the task, bit k set = goal k pays +10 (default all desirable)")
    p.add_argument("--task-name", default=None, help="world file: the stored task to learn (default first)")
    p.add_argument("--algorithm", choices=ALGORITHMS, required=True)
    p.add_argument("--steps", type=int, required=True, help="environment steps to train")
    p.add_argument("--seed", type=int, default=0, help="learner seed (default 0)")
    p.add_argument("--no-termination", action="store_true", help="GOL: do not use Theorem 6's symmetry")
    p.add_argument("--no-homogeneity", action="store_true", help="GOL: do not use Theorem 7's symmetry")
    p.add_argument("--penalty-reading", default="diameter",
                   help="reading of D in Definition 1's penalty bound (default diameter)")
    p.add_argument("--penalty", type=finite_arg, default=None,
                   help="GOL: a fixed negative R~_min (the authors' r_min, -100) instead of Definition 1's bound")
    p.add_argument("--joint-goals", choices=("product", "distinct-cells"), default=None,
                   help="GOL: the joint goals learned, sampled and maximised over: the paper's product G (default) "
                   "or only those whose agents' goal cells differ (the authors' grid; docs/reproduction.md)")
    p.add_argument("--library", choices=("prefilled", "growing"), default=None,
                   help="GOL: the goal library pre-filled (default) or grown as agents find goals (the authors')")
    p.add_argument("--format", choices=("text", "json"), default="text")
    add_learning_options(p)
    p.set_defaults(func=run)


def _learn_world(args):
    from ..core.worlds import grid_task, grid_world

    if args.world_file is not None:
        for opt in ("grid", "goals", "agents", "world_seed", "desirable"):
            if getattr(args, opt) is not None:
                raise LearnCommandError(f"--{opt.replace('_', '-')} applies to the built-in grid, not to a world file")
        from ..files.world_file import read_world_file

        wf = read_world_file(args.world_file)
        if not wf.tasks:
            raise LearnCommandError(f"{args.world_file} stores no task to learn")
        tasks = wf.tasks
        task = tasks[0]
        if args.task_name is not None:
            named = [t for t in tasks if t.name == args.task_name]
            if not named:
                raise LearnCommandError(f"{args.world_file} has no task named {args.task_name!r}")
            task = named[0]
        return wf.world, task, tasks
    if args.task_name is not None:
        raise LearnCommandError("--task-name applies to a world file")
    width, height = args.grid or (4, 4)
    goals = 4 if args.goals is None else args.goals
    k = goals if isinstance(goals, int) else len(goals)
    n = 2 if args.agents is None else args.agents
    from ..core.world import check_size
    from ..core.worlds import grid_joint_state_count
    from ..learning.learners import check_learner_size

    n_states = grid_joint_state_count(width, height, goals, n, (), args.world_seed or 0)
    check_size(n_states, 5**n, n, what=f"grid {width}x{height} with {n} agents")
    check_learner_size(n_states, k**n if args.algorithm == "gol" else 1, 5**n,
                       what=f"--grid {width}x{height} --goals {k} --agents {n}: a tabular {args.algorithm.upper()} "
                       "learner and its exact oracle")
    world = grid_world(width=width, height=height, goals=goals, n_agents=n, seed=args.world_seed or 0)
    tasks = [grid_task(world, m) for m in range(2**k)] if k <= 12 else []
    mask = (1 << k) - 1 if args.desirable is None else args.desirable
    return world, grid_task(world, mask), tasks


def _check_learn_options(args) -> None:
    """Refuse, before building anything, options out of range or that do not apply to the algorithm."""
    from ..learning.learners import MAX_COUNT, check_count

    check_count(args.steps, "--steps", maximum=MAX_COUNT)
    for opt in ("max_episode_steps", "eval_every", "eval_starts"):
        value = getattr(args, opt)
        if value is not None:
            check_count(value, f"--{opt.replace('_', '-')}", minimum=1, maximum=MAX_COUNT)
    if args.algorithm != "iql":
        for opt in ("iql_observation", "iql_reward"):
            if getattr(args, opt) is not None:
                raise LearnCommandError(f"--{opt.replace('_', '-')} applies to --algorithm iql, not {args.algorithm}")
    if args.algorithm != "gol":
        for opt, flag in (("no_termination", "--no-termination"), ("no_homogeneity", "--no-homogeneity"),
                          ("criterion", "--criterion"), ("penalty", "--penalty"), ("joint_goals", "--joint-goals"),
                          ("library", "--library")):
            if getattr(args, opt):
                raise LearnCommandError(f"{flag} applies to --algorithm gol, not {args.algorithm}")


def _warn(message: str) -> None:
    print(f"warning: {message}", file=sys.stderr)


def run(args) -> int:
    from ..core.arithmetic import as_fraction
    from ..core.diameter import default_penalty
    from ..learning.evaluation import Oracle, criterion_optimal, evaluation_starts, learn_until_optimal
    from ..learning.learners import PESSIMISTIC, LearningConfig, check_learner_size, init_cql, init_gol, init_iql
    from ..learning.simulator import Simulator
    from ..learning.validation import goal_subset_covers_reachable, validate

    _check_learn_options(args)
    steps = args.steps
    world, task, tasks = _learn_world(args)
    if args.world_file is not None:
        check_learner_size(world.n_states, world.n_joint_goals if args.algorithm == "gol" else 1, world.n_actions,
                           what=f"{world.name}: a tabular {args.algorithm.upper()} learner and its exact oracle")
    if args.penalty is not None and not args.penalty < 0:
        raise LearnCommandError(f"--penalty must be negative (an R~_min), got {args.penalty:g}")
    penalty = (default_penalty(world, task, *tasks, reading=args.penalty_reading) if args.penalty is None
               else as_fraction(args.penalty))
    q_init = PESSIMISTIC if args.q_init is None else args.q_init
    cfg = LearningConfig(**{k: v for k, v in {
        "alpha": args.alpha, "epsilon": args.epsilon, "q_init": q_init,
        "max_episode_steps": args.max_episode_steps}.items() if v is not None})
    starts = evaluation_starts(world, count=args.eval_starts, seed=args.seed)
    criterion = args.criterion or "reachable-goals"
    if args.algorithm == "gol":
        sim = Simulator.build(world, task, penalty)
        state = init_gol(sim, cfg, seed=args.seed, termination=not args.no_termination,
                         homogeneity=not args.no_homogeneity and world.homogeneous,
                         joint_goals=args.joint_goals or "product", library=args.library or "prefilled")
        oracle = Oracle.build(world, task, penalty)
        if not goal_subset_covers_reachable(world, state.goal_set):
            _warn(f"--joint-goals {args.joint_goals} leaves out joint goals reachable from some state (and no "
                  "kept joint goal agrees with them on the live agents' goals): zero-shot inference over the "
                  "subset can be suboptimal even from the exact world value function")
    else:
        sim = Simulator.build(world, task)
        oracle = Oracle.build(world, task)
        state = (init_cql(sim, cfg, seed=args.seed) if args.algorithm == "cql" else
                 init_iql(sim, cfg, seed=args.seed, observation=args.iql_observation or "joint",
                          reward=args.iql_reward or "own"))
    curve = learn_until_optimal(state, oracle, max_steps=steps, eval_every=args.eval_every or max(1, steps // 50),
                                starts=starts, criterion=criterion, stop_at_optimal=False)
    result = validate(state, oracle, starts, tasks=tasks if args.algorithm == "gol" else None)
    record = result.as_record()
    record["curve"] = curve.as_record()
    record["criterion"] = criterion if args.algorithm == "gol" else "task"
    record["q_init"] = q_init if q_init == PESSIMISTIC else float(q_init)
    judged = criterion_optimal(state, oracle, starts, criterion)
    validated = bool(judged.all()) and all(z.all_optimal for z in result.zero_shot)
    record["validated"] = validated
    if args.algorithm == "gol":
        record["joint_goals"] = args.joint_goals or "product"
        record["library"] = args.library or "prefilled"
        record["library_goals_at_end"] = int(state.library.size[0])
        record["goal_subset_covers_reachable"] = goal_subset_covers_reachable(world, state.goal_set)
        record["stored_values"] = state.plan.n_values
        record["all_goals_optimal"] = bool(criterion_optimal(state, oracle, starts, "all-goals").all())
    if args.format == "json":
        json.dump(record, sys.stdout, indent=1)
        print()
    else:
        print(result.render(world))
        print()
        first = curve.first_optimal_step
        print(f"steps until optimal convergence ({record['criterion']}): "
              f"{'not reached' if first is None else f'{first:,}'}; stays optimal from step "
              f"{curve.converged_step if curve.converged_step is not None else '-'}")
        if args.algorithm == "gol":
            print(f"stored values: {state.plan.n_values:,} ({state.plan.label} symmetries)")
        print(f"validated: {'yes' if validated else 'no'} (greedy policy optimal under {record['criterion']!r}"
              + (" and every task inferred optimally" if args.algorithm == "gol" else "") + ")")
    if not validated and q_init != PESSIMISTIC:
        _warn(f"the table was learned from --q-init {float(q_init):g}, not from below every optimal value "
              "('pessimistic', the default); values that should fall to the penalty approach it from above, "
              "one step cost per backup, and the inferred policies pick them")
    return 0 if validated else 1


