"""Judging learned greedy policies by the oracle's exact returns; learning curves to optimal convergence.

A greedy policy (ties to the smallest joint action) is rolled out from each
evaluation start; its return is summed in exact integer numerators over the
oracle's own denominator and compared with ``V*_M(s)`` (CQL, IQL) or
``V-bar*_M(s, g)`` for every joint goal (GOL), so "optimal" means equal as
rationals: no planner and no float tolerance.  A rollout that has not
terminated every agent after ``|S|`` steps is in a cycle (improper) and not
optimal.

"Steps until optimal convergence" (Figure 3(b), Figure 4): the first
evaluation point at which the greedy policy attains the exact optimal return
from every evaluation start, for the task (CQL, IQL) or, for GOL, under one of
three criteria (:data:`GOL_CRITERIA`):

* ``"all-goals"``: for every joint goal, the strict reading;
* ``"reachable-goals"``: for every joint goal reachable from the start
  (``G_R`` under the joint reading), what "optimal returns as computed by
  optimal multi-agent path finding" (Section 4) can judge, since path finding
  has no answer for an unreachable assignment;
* ``"task"``: only the learned task's policy retrieved from the WVF
  (Theorem 1's ``argmax_a max_g Q-bar(s, g, a)``), the weakest check.

Unreachable joint goals (in the grid, two agents assigned one goal cell) are
learned slowly: their greedy policy wanders (an improper policy whose learned
value only falls by the step cost per backup) until the wandering values fall
below the penalty ``R~_min``;
:class:`LearningCurve` also records the first point after which it stays
optimal up to the end of training (``converged_step``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core.reachability import JOINT, reachable_joint_goals
from ..core.rewards import agent_reward_contributions, task_reward
from ..core.solve import TaskSolution, WVFSolution, solve_task, solve_wvf
from ..core.world import Task, World
from . import kernels
from .learners import LearningConfigError, _run_kernel, check_count, train
from .simulator import start_states
from .storage import StoragePlan, task_plan

GOL_CRITERIA = ("all-goals", "reachable-goals", "task")
#: How optimality is judged: exact returns with ties to the smallest action (default), or as the authors' code
#: does (random ties, float returns, ``abs(optimal - return) <= AUTHORS_TOLERANCE``; docs/reproduction.md).
EVALUATIONS = ("exact", "authors")
#: The authors' ``eval_conv_tol`` (``golem/learning/learner.py:56``).
AUTHORS_TOLERANCE = 1e-4


@dataclass(frozen=True, eq=False)
class Oracle:
    """The exact answers a learner of one world and task is judged by (exact arithmetic throughout)."""

    world: World
    task: Task
    task_solution: TaskSolution
    task_reward_num: np.ndarray  # (S, A) int64 over task_solution.denominator
    wvf: WVFSolution | None = None
    wvf_reward_num: np.ndarray | None = None  # (n, S, A, K) int64 over wvf.denominator

    @classmethod
    def build(cls, world: World, task: Task, penalty=None) -> Oracle:
        """Exact ``Q*_M`` and, given ``penalty``, the exact world value function ``Q-bar*_M``."""
        sol = solve_task(world, task, arithmetic="exact")
        reward, den = task_reward(world, task)
        if den != sol.denominator or reward.dtype != np.int64:
            raise AssertionError("task reward and solution disagree on the denominator")  # pragma: no cover
        wvf = wvf_num = None
        if penalty is not None:
            wvf = solve_wvf(world, task, penalty, arithmetic="exact")
            parts = agent_reward_contributions(world, task, wvf.penalty, wvf.denominator)
            k = max(len(g) for g in world.goals)
            wvf_num = np.zeros((world.n_agents, world.n_states, world.n_actions, k), dtype=np.int64)
            for i, p in enumerate(parts):
                wvf_num[i, :, :, : p.shape[2]] = p
        return cls(world, task, sol, np.ascontiguousarray(reward), wvf, wvf_num)

    def optimal_task_return(self, starts: np.ndarray) -> np.ndarray:
        """``V*_M`` numerators at ``starts``."""
        return np.asarray(self.task_solution.v_raw)[starts]


def evaluation_starts(world: World, starts=None, *, count: int | None = None, seed: int = 0) -> np.ndarray:
    """Evaluation starts: ``starts`` as given, else every placement with no agent done.

    With ``count``, that many of them drawn without replacement with ``seed``.
    """
    all_starts = start_states(world, starts)
    if count is None or count >= len(all_starts):
        return all_starts
    count = check_count(count, "evaluation start count", minimum=1)
    rng = np.random.default_rng(seed)
    return np.sort(rng.choice(all_starts, size=count, replace=False)).astype(np.int64)


def goals_reachable_from(world: World, starts: np.ndarray) -> np.ndarray:
    """(starts, G) bool: joint goal ``g`` is reachable from the start (``G_R`` of some first action, joint reading)."""
    return reachable_joint_goals(world, JOINT)[starts].any(axis=1)


def check_criterion(criterion: str) -> str:
    if criterion not in GOL_CRITERIA:
        raise LearningConfigError(f"unknown GOL convergence criterion {criterion!r}; choose one of {GOL_CRITERIA}")
    return criterion


def retrieved_task_optimal(state, oracle: Oracle, starts: np.ndarray) -> np.ndarray:
    """(starts,) bool: the task policy retrieved from a learned WVF (Theorem 1) attains ``V*_M`` exactly."""
    world = oracle.world
    plan = state.plan
    returns, proper = _run_kernel(
        kernels.inferred_greedy_returns, world.next_state, world.all_terminated, ~world.terminated,
        oracle.task_reward_num, np.zeros((world.n_joint_goals, world.n_agents)), plan.row, plan.perm,
        plan.action_map, state.q, row_maxima(plan, state.q), starts, world.n_states + 1, goal_indices(state),
    )
    return proper & (returns == oracle.optimal_task_return(starts))


def row_maxima(plan: StoragePlan, q: np.ndarray) -> np.ndarray:
    """(rows,) ``max_a q[r, a]``: each stored row's largest entry, which the inference kernel
    (:func:`~.kernels.inferred_greedy_returns`) reads as ``max_a Q-bar(s, g, a)`` of every ``(s, g)`` stored in
    row ``r``; that needs every action map of ``plan`` to permute the joint actions (Theorem 7's relabelling)."""
    n_actions = plan.action_map.shape[1]
    if not (np.sort(plan.action_map, axis=1) == np.arange(n_actions)).all():
        raise ValueError("a storage plan's action map is not a permutation of the joint actions")
    return np.asarray(q, dtype=np.float64).max(axis=1, initial=-np.inf)


def goal_indices(state) -> np.ndarray:
    """The joint goals a GOL table ranges over (the zero-shot max, the judged goals): every one of ``G`` unless
    the learner was built with ``joint_goals="distinct-cells"``."""
    goal_set = getattr(state, "goal_set", None)
    if goal_set is None:
        return np.arange(state.plan.row.shape[1], dtype=np.int64)
    return np.flatnonzero(goal_set).astype(np.int64)


def authors_greedy_optimal(state, oracle: Oracle, starts: np.ndarray, rng: np.ndarray) -> np.ndarray:
    """The authors' check of a greedy policy: (starts, G) for GOL (False off the learner's goal set), else (starts,).

    Rollouts break ties at random (``rng``, a kernel random state, advanced), sum the task reward in
    float64 and pass when within :data:`AUTHORS_TOLERANCE` of the exact optimum (``V-bar*(s, g)``
    for GOL, ``V*(s)`` otherwise), as ``comp_eval_starts_conv`` does (``golearner.py:881-1027``).
    """
    world = oracle.world
    max_len = world.n_states + 1
    team = oracle.task_reward_num / oracle.task_solution.denominator
    if state.algorithm == "iql":
        returns, proper = _run_kernel(
            kernels.iql_returns_random_ties, world.next_state, world.all_terminated, state.observation,
            state.strides, state.n_local_actions, team, state.q, starts, max_len, rng)
        target = oracle.optimal_task_return(starts) / oracle.task_solution.denominator
        return proper & (np.abs(returns - target.astype(np.float64)) <= AUTHORS_TOLERANCE)
    plan = state.plan
    goals = goal_indices(state) if state.algorithm == "gol" else np.zeros(1, dtype=np.int64)
    returns, proper = _run_kernel(
        kernels.greedy_returns_random_ties, world.next_state, world.all_terminated, team, plan.row, plan.perm,
        plan.action_map, state.q, starts, goals, max_len, rng)
    if state.algorithm != "gol":
        target = (oracle.optimal_task_return(starts) / oracle.task_solution.denominator).astype(np.float64)
        return proper[:, 0] & (np.abs(returns[:, 0] - target) <= AUTHORS_TOLERANCE)
    v = np.asarray(oracle.wvf.v_raw)[starts][:, goals] / oracle.wvf.denominator
    out = np.zeros((len(starts), world.n_joint_goals), dtype=bool)
    out[:, goals] = proper & (np.abs(returns - v.astype(np.float64)) <= AUTHORS_TOLERANCE)
    return out


def judged_pairs(state, oracle: Oracle, starts: np.ndarray, criterion: str,
                 reachable: np.ndarray | None = None) -> np.ndarray:
    """(starts, G) bool: the (start, joint goal) pairs a GOL ``criterion`` judges (within the learner's set)."""
    mask = np.broadcast_to(state.goal_set[None, :], (len(starts), len(state.goal_set)))
    if criterion == "reachable-goals":
        if reachable is None:
            reachable = goals_reachable_from(oracle.world, starts)
        mask = mask & reachable
    return np.array(mask)


def per_start_rates(ok: np.ndarray, judged: np.ndarray | None = None) -> list[float]:
    """Per start, the fraction of judged pairs that passed (1.0 for a start with nothing judged)."""
    if ok.ndim == 1:
        return [float(x) for x in ok]
    hits = (ok & judged).sum(axis=1)
    n = judged.sum(axis=1)
    return [float(h / m) if m else 1.0 for h, m in zip(hits, n, strict=True)]


def criterion_optimal(state, oracle: Oracle, starts: np.ndarray, criterion: str = "all-goals",
                      reachable: np.ndarray | None = None, *, evaluation: str = "exact",
                      rng: np.ndarray | None = None) -> np.ndarray:
    """The flat bool array of judged pairs under ``criterion`` (GOL) or per start (CQL, IQL).

    For GOL only the joint goals of the learner's set (:func:`goal_indices`) are judged.
    ``evaluation="authors"`` judges by :func:`authors_greedy_optimal` (with the kernel random state ``rng``).
    """
    if evaluation == "authors":
        if state.algorithm != "gol":
            return authors_greedy_optimal(state, oracle, starts, rng)
        if criterion == "task":
            raise LearningConfigError("the authors' evaluation judges goal-conditioned policies, not criterion 'task'")
        ok = authors_greedy_optimal(state, oracle, starts, rng)
        return ok[judged_pairs(state, oracle, starts, criterion, reachable)]
    if state.algorithm != "gol":
        return greedy_optimal(state, oracle, starts)
    check_criterion(criterion)
    if criterion == "task":
        return retrieved_task_optimal(state, oracle, starts)
    ok = greedy_optimal(state, oracle, starts)
    return ok[judged_pairs(state, oracle, starts, criterion, reachable)]


def task_q_optimal(oracle: Oracle, q: np.ndarray, starts: np.ndarray, plan: StoragePlan | None = None) -> np.ndarray:
    """(starts,) bool: the greedy policy of any (S, A) table ``q`` attains ``V*_M`` exactly (first action on ties).

    ``plan`` is :func:`~golemm_verify.learning.storage.task_plan` of the world, built when not given.
    """
    world = oracle.world
    plan = task_plan(world) if plan is None else plan
    returns, proper = _run_kernel(
        kernels.gol_greedy_returns, world.next_state, world.all_terminated, oracle.task_reward_num[None, :, :, None],
        np.zeros((1, 1), dtype=np.int64), plan.row, plan.perm, plan.action_map,
        np.ascontiguousarray(q, dtype=np.float64), starts, world.n_states + 1,
    )
    return proper[:, 0] & (returns[:, 0] == oracle.optimal_task_return(starts))


def greedy_optimal(state, oracle: Oracle, starts: np.ndarray) -> np.ndarray:
    """Is the learner's greedy policy optimal from each start: (starts,) for CQL/IQL, (starts, G) for GOL."""
    world = oracle.world
    max_len = world.n_states + 1
    if state.algorithm == "gol":
        if oracle.wvf is None:
            raise ValueError("judging a goal-oriented learner needs an oracle built with the penalty")
        plan = state.plan
        returns, proper = _run_kernel(
            kernels.gol_greedy_returns, world.next_state, world.all_terminated, oracle.wvf_reward_num,
            world.joint_goals, plan.row, plan.perm, plan.action_map, state.q, starts, max_len,
        )
        target = np.asarray(oracle.wvf.v_raw)[starts]
        return proper & (returns == target)
    if state.algorithm == "cql":
        return task_q_optimal(oracle, state.q, starts, state.plan)
    returns, proper = _run_kernel(
        kernels.iql_greedy_returns, world.next_state, world.all_terminated, world.terminated, state.observation,
        state.strides, state.n_local_actions, oracle.task_reward_num, state.q, starts, max_len,
    )
    return proper & (returns == oracle.optimal_task_return(starts))


@dataclass
class LearningCurve:
    """Evaluation points of one training run: steps and the fraction of (start[, goal]) pairs optimal.

    ``per_start`` (the authors' evaluation only): at the last point, per start, the fraction of judged
    pairs that passed.
    """

    steps: list[int] = field(default_factory=list)
    fraction_optimal: list[float] = field(default_factory=list)
    first_optimal_step: int | None = None
    per_start: list[float] | None = None

    @property
    def converged_step(self) -> int | None:
        """First evaluation point after which every later point is optimal too (None if the last is not)."""
        out = None
        for step, frac in zip(reversed(self.steps), reversed(self.fraction_optimal), strict=True):
            if frac < 1.0:
                break
            out = step
        return out

    def as_record(self) -> dict:
        return {"steps": list(self.steps), "fraction_optimal": list(self.fraction_optimal),
                "first_optimal_step": self.first_optimal_step, "converged_step": self.converged_step}


def learn_until_optimal(state, oracle: Oracle, *, max_steps: int, eval_every: int, starts: np.ndarray,
                        criterion: str = "all-goals", stop_at_optimal: bool = True, progress=None,
                        evaluation: str = "exact", eval_seed: int = 0) -> LearningCurve:
    """Train ``state`` in chunks of ``eval_every`` steps up to ``max_steps``, judging after each chunk.

    Stops at the first evaluation point where the greedy policy is optimal from
    every start (for GOL: under ``criterion``) when ``stop_at_optimal``.
    ``progress(steps_done)`` is called after each chunk if given.  ``evaluation="authors"`` judges as the
    authors' code does (:func:`authors_greedy_optimal`, random ties drawn from ``eval_seed``, apart from
    the learner's random state) and records the per-start success rates of the last point.
    """
    if evaluation not in EVALUATIONS:
        raise LearningConfigError(f"evaluation must be one of {', '.join(EVALUATIONS)}, got {evaluation!r}")
    max_steps = check_count(max_steps, "steps")
    eval_every = check_count(eval_every, "eval_every", minimum=1)
    judge = (_authors_judge(state, oracle, starts, criterion, eval_seed) if evaluation == "authors"
             else _exact_judge(state, oracle, starts, criterion))
    curve = LearningCurve()
    while state.steps < max_steps:
        train(state, min(eval_every, max_steps - state.steps))
        frac, per_start = judge()
        curve.steps.append(state.steps)
        curve.fraction_optimal.append(frac)
        if per_start is not None:
            curve.per_start = per_start
        if progress is not None:
            progress(state.steps)
        if frac == 1.0 and curve.first_optimal_step is None:
            curve.first_optimal_step = state.steps
            if stop_at_optimal:
                break
    return curve


def _exact_judge(state, oracle: Oracle, starts: np.ndarray, criterion: str):
    """``() -> (fraction optimal, None)``: exact returns under ``criterion`` (:func:`criterion_optimal`)."""
    reachable = None
    if state.algorithm == "gol" and check_criterion(criterion) == "reachable-goals":
        reachable = goals_reachable_from(oracle.world, starts)

    def judge():
        return float(criterion_optimal(state, oracle, starts, criterion, reachable).mean()), None

    return judge


def _authors_judge(state, oracle: Oracle, starts: np.ndarray, criterion: str, eval_seed: int):
    """``() -> (fraction optimal, per-start rates)``: the authors' evaluation (:func:`authors_greedy_optimal`),
    random ties drawn from ``eval_seed``, one generator across the evaluation points."""
    from .learners import seed_state

    rng = seed_state(eval_seed)
    judged = None
    if state.algorithm == "gol":
        check_criterion(criterion)
        if criterion == "task":
            raise LearningConfigError("the authors' evaluation judges goal-conditioned policies, not criterion 'task'")
        judged = judged_pairs(state, oracle, starts, criterion)

    def judge():
        ok = authors_greedy_optimal(state, oracle, starts, rng)
        flat = ok[judged] if judged is not None else ok
        return float(flat.mean()), per_start_rates(ok, judged)

    return judge

