"""The paper's experiments as data: Figure 3(a), Figure 3(b) and Figure 4 (Section 4, Appendix A.3).

An experiment is its sweep (settings, goal counts, algorithms, runs per
point) and one function, :func:`run_job`, that runs one setting and returns a
record; :mod:`golemm_verify.files.sweep` runs the jobs (resumable, parallel,
distributed) and :mod:`golemm_verify.learning.analysis` reads the records.
Job ids read ``fig3a/goals=4/algorithm=gol/run=17``.

Choices the paper leaves open (each a setting, quoted in the report):

* **Grid**: 4x4 in the quick mode, 6x6 in ``--full`` (Section 4 gives no size;
  6x6 holds the 16 goals of the largest count with room to move).
* **Goal counts**: quick 2, 3, 4; full 2, 4, ..., 16 (the text names 4, 6, 8
  and "the rest"; eight counts).  Goal cells are drawn per run
  (``grid_world(goals=k, seed=...)``); each run's world is shared by all
  algorithms of that run (paired comparison).
* **Tasks**: all ``2^k`` desirable/undesirable assignments (+-10, step -0.01),
  taken in a random order per run (Figure 3(a)); Figure 3(b) learns one task
  drawn per run; Figure 4 the all-desirable task.
* **Penalty**: Definition 1's bound ``n((R_min - R_max) D + R_min)`` over
  every task of the distribution, ``D`` under the ``diameter`` reading
  (``def-1-bound-diameter`` finds no counterexample; the sound ``state-count``
  reading makes the penalty about 100 times larger, e.g. -31,700 against -340
  on a 5x5 grid with 4 goals, and from zero initial values GOL's learning of
  unreachable joint goals correspondingly slower).  Every run also checks that zero-shot
  inference from the *exact* WVF under this penalty is optimal for every task
  (``exact_inference_ok`` in the record).
* **Starts**: training episodes start at any placement with no agent done;
  evaluation from ``eval_starts`` placements drawn per run.
* **Quota** (Figure 3(a)): one shared step budget per run (quick 5 M, full
  20 M); CQL and IQL learn tasks one after the other from fresh tables until
  the budget runs out; GOL learns the first task's WVF until its convergence
  criterion holds, then infers every task (Theorem 5).  The quick quota is
  about 15 times GOL's mean steps to converge on the 4x4 grid (~0.3 M), so that
  GOL's upfront cost fits and each baseline can learn several tasks.
* **Initial values**: ``q_init="pessimistic"``, ``(n + 2) R~_min``, below every
  optimal value, for every algorithm (Algorithm 1 is silent).  Learning then
  approaches the optimum from below, as the exact solver does; from 0, the
  unreachable joint goals' values (which pay the penalty) fall by one step cost
  per backup and stay far too high for millions of steps, and zero-shot
  inference, which maximises over every joint goal, picks them
  (``reports/experiments/q-init-0/`` shows that sweep).
* **IQL** reads the joint state and learns from its own reward
  (:mod:`golemm_verify.learning.learners`); ``iql_observation="local"`` is the
  other reading.
* **Convergence**: evaluated every ``eval_every`` steps by exact returns
  (:mod:`golemm_verify.learning.evaluation`); GOL under ``criterion``
  (default ``reachable-goals``, what path finding can judge).

The paper's reading (default) or the authors' public code's (``SimonRosen173/golemm``
at ``5802e47``; file and line of each in ``docs/reproduction.md``; the code of
Figures 3 and 4 themselves is not in that repository).  With the defaults a
record carries none of the fields below, so default stores do not change:

* ``joint_goals``: ``"product"``, the paper's ``G = G^1 x ... x G^n``
  (Algorithm 1: "Sample a joint goal ``g in G``"), or ``"distinct-cells"``, the
  authors' grid (``gridworld.py:84-88`` drops every joint goal in which two
  agents share a goal cell) for the library, episode goals, updates, judged
  goals and the zero-shot max.  The record's ``goal_subset_covers_reachable``
  says whether inference over the subset is exact (every joint goal reachable
  from a live state agrees on the live agents' goals with a kept one).
* ``library``: ``"prefilled"`` (Algorithm 1's input ``D_G`` holds every joint
  goal of the set from the start; the authors' ``exp1.py:84``) or
  ``"growing"`` (empty at first; agent ``i``'s goal ``k`` joins when it first
  terminates there, and the joint library is every joint goal whose agents'
  goals have all been found: the rule of the authors' ``add_goal``,
  ``golearner.py:381-391``, used with ``pre_init_goal_library: false`` in
  their template; an empty library means random actions).  Record field
  ``library_goals_at_end``.
* ``evaluation``: ``"exact"`` (exact returns, ties to the smallest action) or
  ``"authors"`` (``comp_eval_starts_conv``, ``golearner.py:881-1027``: greedy
  rollouts with random ties, float returns of the task reward,
  ``abs(optimal - return) <= 1e-4``, from the run's ``eval_starts`` starts).
  Record fields ``per_start_success`` (at the last evaluation) and
  ``exact_optimal_at_stop`` (whether the exact check agrees there).
* ``penalty``: ``None`` (Definition 1's bound, ``n((R_min - R_max) D + R_min)``)
  or a fixed negative ``R~_min`` (the authors' ``r_min = -100`` with goal rewards
  +-50, ``configs/4x4.json``); Figures 3(b) and 4 then also record
  ``exact_inference_ok``.
* ``epsilon`` (authors: 0.25 in ``exp1.py``, 0.5 in ``template.json``) and
  ``max_episode_steps`` (authors: 5,000) are the learners' settings above.
"""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass

import numpy as np

from ..core.arithmetic import as_fraction
from ..core.diameter import default_penalty
from ..core.errors import GolemmError
from ..core.worlds import grid_joint_state_count, grid_task, grid_world
from ..files.sweep import Job
from .evaluation import (
    GOL_CRITERIA,
    Oracle,
    authors_greedy_optimal,
    check_criterion,
    criterion_optimal,
    evaluation_starts,
    goals_reachable_from,
    greedy_optimal,
    learn_until_optimal,
    retrieved_task_optimal,
)
from .learners import (
    MAX_COUNT,
    LearningConfig,
    check_count,
    check_learner_size,
    init_cql,
    init_gol,
    init_iql,
    seed_state,
    train,
)
from .simulator import Simulator
from .storage import symmetry_label
from .validation import (  # noqa: F401  (exact_table: part of this module's interface)
    _goal_rollout_states,
    exact_table,
    explain_failure,
    goal_subset_covers_reachable,
    inferred_attains,
    optimal_start_returns,
)

EXPERIMENTS = ("fig3a", "fig3b", "fig4")
#: Figure 4's variants: (termination, homogeneity).
VARIANTS = {"none": (False, False), "termination": (True, False), "homogeneity": (False, True), "both": (True, True)}


#: Largest goal count: a run builds (and Figure 3(a) solves) every one of the ``2^k`` tasks.
MAX_GOALS = 16
#: Settings that choose which runs a sweep has, not what a run does (not part of a job's params).
SHAPE_FIELDS = ("goal_counts", "runs", "algorithms")
#: The paper's reading first (the default), then the authors' public code's (``SimonRosen173/golemm``).
SETTING_CHOICES = {
    "joint_goals": ("product", "distinct-cells"),
    "library": ("prefilled", "growing"),
    "evaluation": ("exact", "authors"),
}


class ExperimentError(GolemmError):
    """An experiment's setting is unknown or out of range."""


@dataclass(frozen=True)
class Settings:
    """Every parameter of one experiment sweep (recorded in the results store and the report)."""

    experiment: str
    width: int = 4
    height: int = 4
    goal_counts: tuple[int, ...] = (2, 3, 4)
    runs: int = 8
    algorithms: tuple[str, ...] = ("gol", "cql", "iql")
    quota: int = 5_000_000
    max_steps: int = 5_000_000
    eval_every: int = 2_000
    eval_starts: int = 8
    alpha: float = 1.0
    epsilon: float = 0.1
    q_init: float | str = "pessimistic"
    max_episode_steps: int = 100
    penalty_reading: str = "diameter"
    criterion: str = "reachable-goals"
    iql_observation: str = "joint"
    iql_reward: str = "own"
    joint_goals: str = "product"
    library: str = "prefilled"
    evaluation: str = "exact"
    penalty: float | None = None
    seed: int = 0

    def __post_init__(self) -> None:
        if self.experiment not in EXPERIMENTS:
            raise ExperimentError(f"unknown experiment {self.experiment!r}; choose one of {', '.join(EXPERIMENTS)}")
        for name in ("width", "height", "runs", "quota", "max_steps", "eval_every", "eval_starts",
                     "max_episode_steps"):
            check_count(getattr(self, name), name, minimum=1, maximum=MAX_COUNT)
        check_count(self.seed, "seed")
        if not self.goal_counts:
            raise ExperimentError("goal_counts is empty")
        for k in self.goal_counts:
            check_count(k, "goal count", minimum=2)
            if k > self.width * self.height - 2:
                raise ExperimentError(f"{k} goals do not fit a {self.width}x{self.height} grid with two agents")
            if k > MAX_GOALS:
                raise ExperimentError(f"goal count {k}: a run builds and solves all 2^{k} = {2**k:,} tasks; "
                                      f"the experiments allow at most {MAX_GOALS} goals (the paper's largest count)")
            check_learner_size(grid_joint_state_count(self.width, self.height, k), k**2, 25,
                               what=f"--grid {self.width}x{self.height} with {k} goals: a GOL learner and its oracle")
        allowed = tuple(VARIANTS) if self.experiment == "fig4" else ("gol", "cql", "iql")
        for a in self.algorithms:
            if a not in allowed:
                raise ExperimentError(f"{self.experiment} runs {', '.join(allowed)}; got {a!r}")
        if not self.algorithms or len(set(self.algorithms)) != len(self.algorithms):
            raise ExperimentError(f"algorithms must be distinct and at least one, got {', '.join(self.algorithms)}")
        check_criterion(self.criterion)
        if self.evaluation == "authors" and self.criterion == "task":
            raise ExperimentError("evaluation 'authors' judges goal-conditioned policies; use criterion "
                                  "'reachable-goals' or 'all-goals', not 'task'")
        for name, allowed in SETTING_CHOICES.items():
            if getattr(self, name) not in allowed:
                raise ExperimentError(f"{name} must be one of {', '.join(allowed)}; got {getattr(self, name)!r}")
        if self.penalty is not None and (isinstance(self.penalty, bool) or not isinstance(self.penalty, (int, float))
                                         or not self.penalty < 0):
            raise ExperimentError(f"penalty must be a negative number (R~_min) or None, got {self.penalty!r}")
        self.learning_config()

    def learning_config(self) -> LearningConfig:
        """The learners' configuration (a pessimistic ``q_init`` is checked here with a stand-in value)."""
        if self.q_init != "pessimistic" and (isinstance(self.q_init, str) or self.q_init is None):
            raise ExperimentError(f"q_init must be a number or 'pessimistic', got {self.q_init!r}")
        q_init = -1.0 if self.q_init == "pessimistic" else self.q_init
        return LearningConfig(alpha=self.alpha, epsilon=self.epsilon, q_init=q_init,
                              max_episode_steps=self.max_episode_steps)

    def as_params(self) -> dict:
        out = dataclasses.asdict(self)
        out["goal_counts"] = list(self.goal_counts)
        out["algorithms"] = list(self.algorithms)
        return out

    def run_params(self) -> dict:
        """The settings a run's record depends on: every field but the sweep's shape (:data:`SHAPE_FIELDS`).

        These are the results store's ``sweep_params`` and the common part of every job's params, so
        that a sweep grows (more runs, goal counts or algorithms) into the same store and keeps every
        finished run.
        """
        return {k: v for k, v in self.as_params().items() if k not in SHAPE_FIELDS}


def settings(experiment: str, *, full: bool = False, **changes) -> Settings:
    """The quick (default) or ``full`` settings of ``experiment``, with ``changes`` applied."""
    base: dict = {"experiment": experiment}
    if experiment == "fig4":
        base["algorithms"] = tuple(VARIANTS)
    if full:
        base.update(width=6, height=6, goal_counts=(2, 4, 6, 8, 10, 12, 14, 16), runs=512, quota=20_000_000,
                    max_steps=20_000_000, eval_starts=16)
    base.update({k: v for k, v in changes.items() if v is not None})
    for key in ("goal_counts", "algorithms"):
        if key in base:
            base[key] = tuple(base[key])
    return Settings(**base)


def jobs(s: Settings) -> list[Job]:
    """One job per (goal count, algorithm, run)."""
    params = s.run_params()
    out = []
    for k in s.goal_counts:
        for a in s.algorithms:
            for r in range(s.runs):
                out.append(Job(f"{s.experiment}/goals={k}/algorithm={a}/run={r}",
                               {**params, "goals": k, "algorithm": a, "run": r}))
    return out


def _seeds(params: dict) -> np.random.SeedSequence:
    """The run's seed sequence: from the sweep seed, the goal count and the run (not the algorithm: paired runs)."""
    return np.random.SeedSequence([int(params["seed"]), int(params["goals"]), int(params["run"])])


@dataclass
class RunSetup:
    world: object
    tasks: list
    order: np.ndarray
    penalty: object
    starts: np.ndarray
    learner_seed: int


def setup(params: dict) -> RunSetup:
    """The run's world, tasks (all ``2^k`` masks), task order, penalty and evaluation starts."""
    world_seed, order_seed, start_seed, learner_seed = (int(x) for x in _seeds(params).generate_state(4))
    k = int(params["goals"])
    world = grid_world(width=int(params["width"]), height=int(params["height"]), goals=k, seed=world_seed % 2**31)
    tasks = [grid_task(world, m) for m in range(2**k)]
    order = np.random.default_rng(order_seed).permutation(2**k)
    if params.get("penalty") is None:
        penalty = default_penalty(world, *tasks, reading=params["penalty_reading"])
    else:
        penalty = as_fraction(params["penalty"])
    starts = evaluation_starts(world, count=int(params["eval_starts"]), seed=start_seed)
    return RunSetup(world, tasks, order, penalty, starts, learner_seed)


def pessimistic_value(world, penalty) -> float:
    """``(n + 2) R~_min``: below every optimal value of the grid's tasks and world value functions."""
    return float((world.n_agents + 2) * penalty)


def _config(params: dict, run: RunSetup) -> LearningConfig:
    q_init = params["q_init"]
    q_init = pessimistic_value(run.world, run.penalty) if q_init == "pessimistic" else float(q_init)
    return LearningConfig(alpha=float(params["alpha"]), epsilon=float(params["epsilon"]),
                          q_init=q_init, max_episode_steps=int(params["max_episode_steps"]))


def _learner(algorithm: str, run: RunSetup, task, params: dict, seed: int):
    cfg = _config(params, run)
    if algorithm in VARIANTS or algorithm == "gol":
        termination, homogeneity = VARIANTS.get(algorithm, (True, True))
        sim = Simulator.build(run.world, task, run.penalty)
        return init_gol(sim, cfg, seed=seed, termination=termination, homogeneity=homogeneity,
                        joint_goals=params.get("joint_goals", "product"), library=params.get("library", "prefilled"))
    sim = Simulator.build(run.world, task)
    if algorithm == "cql":
        return init_cql(sim, cfg, seed=seed)
    return init_iql(sim, cfg, seed=seed, observation=params["iql_observation"], reward=params["iql_reward"])


def _exact_inference_ok(run: RunSetup, oracle: Oracle, optima: list, goal_set: np.ndarray | None = None) -> bool:
    """Zero-shot inference from the exact WVF is optimal for every task from every start (sanity of the penalty)."""
    table = exact_table(run.world, oracle.wvf, goal_set)
    return all(bool(inferred_attains(table, run.world, oracle.task, t, run.starts, v).all())
               for t, v in zip(run.tasks, optima, strict=True))


def _count_inferred(state, run: RunSetup, oracle: Oracle, optima: list, explain: int = 0) -> tuple[int, list]:
    """Tasks inferred optimally from every start (``optima``: :func:`optimal_start_returns`); the first
    ``explain`` failures explained (their tasks solved again)."""
    from ..core.solve import solve_task

    ok_tasks = 0
    failures: list = []
    evaluated = dense = visits = None
    for t, v in zip(run.tasks, optima, strict=True):
        ok = inferred_attains(state, run.world, oracle.task, t, run.starts, v)
        if ok.all():
            ok_tasks += 1
        elif len(failures) < explain:
            if evaluated is None:
                evaluated = _goal_rollout_states(state, run.starts)
                dense, visits = state.dense(), state.dense_visits()
            s0 = int(run.starts[~ok][0])
            failures.append({"task": t.name, **explain_failure(state, oracle, t, solve_task(run.world, t), s0,
                                                               evaluated, dense=dense, visits=visits)})
    return ok_tasks, failures


def _eval_seed(run: RunSetup) -> int:
    """The seed of the authors' evaluation's random ties (apart from the learner's random state)."""
    return int(np.random.SeedSequence([run.learner_seed, 1]).generate_state(1)[0])


def _setting_fields(params: dict, run: RunSetup, state) -> dict:
    """Record fields of the non-default settings (none with the defaults, so default records do not change)."""
    out: dict = {}
    if params.get("joint_goals", "product") != "product":
        out["goal_subset_covers_reachable"] = goal_subset_covers_reachable(run.world, state.goal_set)
    if params.get("library", "prefilled") != "prefilled":
        out["library_goals_at_end"] = int(state.library.size[0])
    return out


def run_fig3a_gol(params: dict, run: RunSetup) -> dict:
    """GOL under one step quota: learn the first task's WVF, then infer every task (Theorem 5)."""
    first = run.tasks[int(run.order[0])]
    oracle = Oracle.build(run.world, first, run.penalty)
    optima = optimal_start_returns(run.world, run.tasks, run.starts)
    state = _learner("gol", run, first, params, run.learner_seed)
    quota, every, criterion = int(params["quota"]), int(params["eval_every"]), params["criterion"]
    reachable = goals_reachable_from(run.world, run.starts) & state.goal_set[None, :]
    goal_set = state.goal_set
    record: dict = {"tasks_total": len(run.tasks),
                    "exact_inference_ok": _exact_inference_ok(run, oracle, optima,
                                                              None if goal_set.all() else goal_set)}
    authors = params.get("evaluation", "exact") == "authors"
    eval_rng = seed_state(_eval_seed(run)) if authors else None
    points = {}
    while state.steps < quota and criterion not in points:
        train(state, min(every, quota - state.steps))
        ok = authors_greedy_optimal(state, oracle, run.starts, eval_rng) if authors else \
            greedy_optimal(state, oracle, run.starts)
        checks = {"task": bool(retrieved_task_optimal(state, oracle, run.starts).all()),
                  "reachable-goals": bool(ok[reachable].all()), "all-goals": bool(ok[:, goal_set].all())}
        for name in GOL_CRITERIA:
            if checks[name] and name not in points:
                count, failures = _count_inferred(state, run, oracle, optima, explain=2)
                points[name] = {"step": state.steps, "tasks_inferred": count, "failures": failures}
    record["checkpoints"] = points
    if criterion in points:
        record["tasks_optimal"] = points[criterion]["tasks_inferred"]
        record["steps_used"] = points[criterion]["step"]
        record["converged"] = True
    else:
        count, failures = _count_inferred(state, run, oracle, optima, explain=2)
        record.update(tasks_optimal=count, steps_used=state.steps, converged=False, failures_at_quota=failures)
    record.update(_setting_fields(params, run, state))
    return record


def run_fig3a_baseline(params: dict, run: RunSetup) -> dict:
    """CQL or IQL under one step quota: learn tasks one after another, each from a fresh table."""
    quota, every = int(params["quota"]), int(params["eval_every"])
    used, learnt = 0, 0
    seeds = np.random.SeedSequence(run.learner_seed).generate_state(len(run.tasks))
    for j, t_index in enumerate(run.order):
        if used >= quota:
            break
        task = run.tasks[int(t_index)]
        oracle = Oracle.build(run.world, task)
        state = _learner(params["algorithm"], run, task, params, int(seeds[j]))
        curve = learn_until_optimal(state, oracle, max_steps=quota - used, eval_every=every, starts=run.starts,
                                    evaluation=params.get("evaluation", "exact"), eval_seed=_eval_seed(run) + j)
        used += state.steps
        if curve.first_optimal_step is None:
            break
        learnt += 1
    return {"tasks_total": len(run.tasks), "tasks_optimal": learnt, "steps_used": used}


def run_convergence(params: dict, run: RunSetup, task_index: int) -> dict:
    """Steps until optimal convergence on one task (Figure 3(b), Figure 4)."""
    task = run.tasks[task_index]
    algorithm = params["algorithm"]
    gol = algorithm == "gol" or algorithm in VARIANTS
    oracle = Oracle.build(run.world, task, run.penalty if gol else None)
    state = _learner(algorithm, run, task, params, run.learner_seed)
    evaluation = params.get("evaluation", "exact")
    curve = learn_until_optimal(state, oracle, max_steps=int(params["max_steps"]), eval_every=int(params["eval_every"]),
                                starts=run.starts, criterion=params["criterion"], evaluation=evaluation,
                                eval_seed=_eval_seed(run))
    record = {"steps_to_optimal": curve.first_optimal_step, "converged": curve.first_optimal_step is not None,
              "task": task.name, "steps_run": state.steps}
    if gol:
        record["stored_values"] = state.plan.n_values
        record["symmetry"] = symmetry_label(state.plan.termination, state.plan.homogeneity)
        record["all_goals_optimal_at_end"] = bool(criterion_optimal(state, oracle, run.starts, "all-goals").all())
        record.update(_setting_fields(params, run, state))
        if params.get("penalty") is not None:
            goal_set = state.goal_set
            record["exact_inference_ok"] = _exact_inference_ok(
                run, oracle, optimal_start_returns(run.world, run.tasks, run.starts),
                None if goal_set.all() else goal_set)
    if evaluation == "authors":
        record["per_start_success"] = curve.per_start
        record["exact_optimal_at_stop"] = bool(criterion_optimal(state, oracle, run.starts, params["criterion"]).all())
    return record


def run_job(job: Job) -> dict:
    """One run of an experiment: the record its analysis reads (module docstring for each experiment)."""
    params = copy.deepcopy(job.params)
    run = setup(params)
    record = {"world": run.world.name, "penalty": str(run.penalty), "n_states": run.world.n_states}
    if params["experiment"] == "fig3a":
        body = run_fig3a_gol(params, run) if params["algorithm"] == "gol" else run_fig3a_baseline(params, run)
    elif params["experiment"] == "fig3b":
        body = run_convergence(params, run, int(run.order[0]))
    else:
        body = run_convergence(params, run, len(run.tasks) - 1)  # all goals desirable
    record.update(body)
    return record
