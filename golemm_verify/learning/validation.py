"""Validation of learned tables against the exact oracle; zero-shot inference (Theorem 5).

* :func:`zero_shot_q` infers ``Q_M2(s, a)`` of any task ``M2`` of the world from
  a world value function of ``M1`` and the two tasks' goal rewards, by Theorem 5
  in the form its proof uses and the claim checks found correct
  (``thm-5-proof``): ``max_g {Q-bar_M1(s, g, a) + sum_i (R_hat_M2^i(g^i) -
  R_hat_M1^i(g^i)) 1[s^i not in G^i]}`` (the printed sign and indicator are
  violated, ``thm-5-main``).  The penalty must bound every task's rewards
  (``thm-5-proof-penalty-from-m1`` is violated).
* :func:`entry_errors` splits the entry-wise error of a learned table by kind
  of entry (reachable or unreachable joint goals, states with a terminated
  agent, optimal or non-optimal actions, entries never updated).
* :func:`zero_shot_report` judges the policy inferred from a *learned* WVF for
  every task, from every evaluation start, by exact returns, and for each
  failure names the learned entry it came from: the first state on the
  inferred rollout where the chosen action is not optimal for ``M2``, the
  joint goal whose value won the max, both values and whether the
  goal-conditioned evaluation (the convergence check) ever passed through that
  state with that goal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..core.arithmetic import to_numerators
from ..core.inference import (
    goal_reward_shift,
    goal_reward_shift_float,
    goal_subset_suffices,
    live_correction,
    zero_shot_values,
)
from ..core.reachability import entry_kinds
from ..core.rewards import task_reward
from ..core.solve import shared_task_structure, solve_task
from ..core.world import Task, World
from . import kernels
from .evaluation import Oracle, goal_indices, greedy_optimal, row_maxima
from .learners import GOLState, _run_kernel


def goal_subset_covers_reachable(world: World, goal_set: np.ndarray) -> bool:
    """Is zero-shot inference over the joint goals of ``goal_set`` ((G,) bool) as good as over all of ``G``?

    :func:`golemm_verify.core.inference.goal_subset_suffices` (Lemma 1 with Theorem 6), under the learner's name.
    """
    return goal_subset_suffices(world, goal_set)


def zero_shot_shift(world: World, learned_task: Task, new_task: Task) -> np.ndarray:
    """(G, n) Fractions ``R_hat_M2^i(g^i) - R_hat_M1^i(g^i)``: Theorem 5's per-agent correction
    (:func:`golemm_verify.core.inference.goal_reward_shift`)."""
    return goal_reward_shift(world, learned_task, new_task)


def zero_shot_q(world: World, wvf_q: np.ndarray, learned_task: Task, new_task: Task) -> np.ndarray:
    """``Q_M2(s, a)`` inferred from ``wvf_q[s, g, a]`` of ``M1`` (Theorem 5, proof form); same dtype family.

    :func:`golemm_verify.core.inference.zero_shot_values` with the learner's argument order: float arrays
    (learned tables) and object arrays of Fractions (the exact WVF, then the result is exact).
    """
    return zero_shot_values(world, learned_task, new_task, wvf_q)


@dataclass
class EntryError:
    """Entry-wise error of a learned table against the exact one over one kind of entry."""

    kind: str
    count: int
    max_abs: float
    mean_abs: float
    worst: dict | None = None

    def as_record(self) -> dict:
        return {"kind": self.kind, "count": self.count, "max_abs": self.max_abs, "mean_abs": self.mean_abs,
                "worst": self.worst}


def _error_of(kind: str, err: np.ndarray, mask: np.ndarray, learned, exact, locate) -> EntryError:
    n = int(mask.sum())
    if n == 0:
        return EntryError(kind, 0, 0.0, 0.0)
    masked = np.where(mask, err, -1.0)
    idx = np.unravel_index(int(np.argmax(masked)), err.shape)
    worst = locate(idx)
    worst.update(learned=float(learned[idx]), exact=str(exact[idx]))
    return EntryError(kind, n, float(err[mask].max()), float(err[mask].mean()), worst)


def entry_errors(world: World, learned: np.ndarray, exact_raw: np.ndarray, denominator: int, *,
                 visits: np.ndarray | None = None) -> list[EntryError]:
    """Error of ``learned`` against the exact table (numerators ``exact_raw`` over ``denominator``) by kind.

    ``learned`` is (S, A) (a task's ``Q``) or (S, G, A) (a WVF); all-terminated
    states are left out (their value is 0 by definition).  Kinds: ``all``;
    for a WVF ``reachable joint goal`` / ``unreachable joint goal``
    (``G_R(s, a)``, joint reading); ``no agent terminated`` / ``some agent
    terminated``; ``optimal action`` / ``non-optimal action``; ``never
    updated`` / ``updated`` when ``visits`` is given.
    """
    exact_raw = np.asarray(exact_raw)
    exact_float = exact_raw.astype(np.float64) / denominator
    err = np.abs(np.asarray(learned, dtype=np.float64) - exact_float)
    wvf = learned.ndim == 3
    optimal = exact_raw == exact_raw.max(axis=-1, keepdims=True)

    def locate(idx):
        out = {"s": world.state_label(int(idx[0])), "a": world.action_label(int(idx[-1]))}
        if wvf:
            out["g"] = world.joint_goal_label(int(idx[1]))
        return {k: str(v) for k, v in out.items()}

    kinds = entry_kinds(world, ("s", "g", "a") if wvf else ("s", "a"), optimal=optimal, visits=visits)
    return [_error_of(kind, err, np.asarray(mask), learned, exact_float, locate) for kind, mask in kinds]


@dataclass
class ZeroShotResult:
    """Zero-shot inference of one task from a learned WVF, judged from every evaluation start."""

    task: str
    optimal: np.ndarray  # (starts,) bool
    failures: list[dict] = field(default_factory=list)

    @property
    def all_optimal(self) -> bool:
        return bool(self.optimal.all())

    def as_record(self) -> dict:
        return {"task": self.task, "optimal_starts": int(self.optimal.sum()), "starts": int(len(self.optimal)),
                "failures": self.failures}


@dataclass(frozen=True)
class InferenceTable:
    """A WVF table as the inference kernel reads it: stored rows per a plan, the joint goals of the max
    (``goal_set``, None for all of ``G``) and each row's maximum (:func:`~.evaluation.row_maxima`).

    Built once per table by :func:`inference_table` and shared by the tasks judged from it; it reads ``q``
    without copying, so it is valid while the table does not change.
    """

    plan: object
    q: np.ndarray
    goal_set: np.ndarray | None
    row_max: np.ndarray


def inference_table(state) -> InferenceTable:
    """``state``'s table (a :class:`GOLState` or an :class:`InferenceTable`) as the inference kernel reads it."""
    if isinstance(state, InferenceTable):
        return state
    return InferenceTable(state.plan, state.q, getattr(state, "goal_set", None), row_maxima(state.plan, state.q))


def _inferred_returns(state, world: World, learned_task: Task, new_task: Task, starts: np.ndarray,
                      shift: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, int]:
    """Exact returns under ``new_task`` (numerators over the third value) of the policy inferred from ``state``'s
    table (Theorem 5, proof form), per start, and whether each rollout terminated every agent."""
    reward, den = task_reward(world, new_task)
    shift = goal_reward_shift_float(world, learned_task, new_task) if shift is None else shift.astype(np.float64)
    table = inference_table(state)
    plan = table.plan
    returns, proper = _run_kernel(
        kernels.inferred_greedy_returns, world.next_state, world.all_terminated, ~world.terminated,
        np.ascontiguousarray(reward, dtype=np.int64), shift, plan.row, plan.perm,
        plan.action_map, table.q, table.row_max, starts, world.n_states + 1, goal_indices(table),
    )
    return returns, proper, den


def inferred_optimal(state: GOLState, world: World, learned_task: Task, new_task: Task, starts: np.ndarray,
                     new_solution=None) -> tuple[np.ndarray, object]:
    """Per start: does the policy inferred from ``state``'s table attain ``V*_M2`` exactly?  Also the solution.

    ``state``: a learner or an :class:`InferenceTable` (build one per table when judging many tasks).
    ``V*_M2`` from an exact solve of ``new_task`` (``new_solution`` when given; the layered solver makes
    the solve cheaper than the rollouts, so tasks are solved one at a time rather than held).
    """
    sol = new_solution if new_solution is not None else solve_task(world, new_task, arithmetic="exact")
    return inferred_attains(state, world, learned_task, new_task, starts, np.asarray(sol.v_raw)[starts]), sol


def optimal_start_returns(world: World, tasks: list[Task], starts: np.ndarray) -> list[np.ndarray]:
    """``V*_M`` numerators (over :func:`~golemm_verify.core.rewards.task_reward`'s denominator) at ``starts``
    for each task, solving one task at a time: (tasks x starts) integers held, not ``2^k`` solutions."""
    shared = shared_task_structure(world)
    return [np.asarray(solve_task(world, t, arithmetic="exact", shared=shared).v_raw)[starts] for t in tasks]


def inferred_attains(state, world: World, learned_task: Task, new_task: Task, starts: np.ndarray,
                     optimal_returns: np.ndarray) -> np.ndarray:
    """Per start: the inferred policy's exact return under ``new_task`` is ``optimal_returns`` (``V*_M2``)."""
    returns, proper, _ = _inferred_returns(state, world, learned_task, new_task, starts)
    return proper & (returns == optimal_returns)


def exact_table(world, wvf, goal_set: np.ndarray | None = None) -> InferenceTable:
    """The exact ``Q-bar*`` (float64 of exact rationals) in the no-symmetry storage plan (over ``goal_set``)."""
    from .storage import storage_plan

    plan = storage_plan(world, termination=False, homogeneity=False)
    q = np.zeros((plan.n_rows, plan.n_actions))
    s_idx, g_idx = np.nonzero(plan.row >= 0)
    q[plan.row[s_idx, g_idx]] = wvf.q_float[s_idx, g_idx]
    return InferenceTable(plan, q, goal_set, row_maxima(plan, q))


def _goal_rollout_states(state: GOLState, starts: np.ndarray) -> set[tuple[int, int]]:
    """``(s, g)`` pairs the goal-conditioned greedy evaluation passes through (first action on ties)."""
    world = state.sim.world
    dense = state.dense()
    seen = set()
    for g in range(world.n_joint_goals):
        for s0 in starts:
            s = int(s0)
            for _ in range(world.n_states + 1):
                if world.all_terminated[s] or (s, g) in seen:
                    break
                seen.add((s, g))
                s = int(world.next_state[s, int(np.argmax(dense[s, g]))])
    return seen


def explain_failure(state: GOLState, oracle: Oracle, new_task: Task, new_solution, start: int,
                    evaluated: set[tuple[int, int]], *, dense: np.ndarray | None = None,
                    visits: np.ndarray | None = None) -> dict:
    """The learned entries an inference failure came from, at the first non-optimal inferred action on the rollout.

    ``chosen``: the action taken and the joint goal whose learned entry won the max, with the learned and
    exact entry and inferred values; ``optimal``: the optimal action (the one the learned table rates highest)
    and the joint goal of its *exact* max, with its learned entry, how often it was updated and whether the
    goal-conditioned convergence check passed through that ``(s, g)``; :func:`failure_cause` says which side
    is wrong.  ``dense`` and ``visits`` (:meth:`GOLState.dense`, :meth:`GOLState.dense_visits`) may be
    passed when several failures of one table are explained; only the rollout's states are read exactly.
    Joint goals outside the learner's set (:func:`~.evaluation.goal_indices`) take no part in the max.
    """
    world = oracle.world
    dense = state.dense() if dense is None else dense
    visits = state.dense_visits() if visits is None else visits
    shift = zero_shot_shift(world, oracle.task, new_task)
    mask = new_solution.optimal_action_mask
    q_raw, den = oracle.wvf.q_raw, oracle.wvf.denominator  # exact numerators, read on the rollout's states
    inside = goal_indices(state)
    outside = np.ones(world.n_joint_goals, dtype=bool)
    outside[inside] = False
    s = int(start)
    for t in range(world.n_states + 1):
        if world.all_terminated[s]:
            break
        corr = live_correction(world, shift, s)  # (G,) Fractions
        learned = dense[s] + corr.astype(np.float64)[:, None]  # (G, A)
        if outside.any():
            learned[outside] = -np.inf
        a = int(np.argmax(learned.max(axis=0)))
        if not mask[s, a]:
            g = int(np.argmax(learned[:, a]))
            optimal = np.flatnonzero(mask[s])
            a_opt = int(optimal[np.argmax(learned.max(axis=0)[optimal])])
            corr_num, corr_den = to_numerators(corr)
            common = math.lcm(den, corr_den)
            # numerators over common of Q-bar*(s, g, b) + corr[g], g over the learner's goals, for b = a, a_opt
            chosen, column = ([int(q_raw[s, k, b]) * (common // den) + int(corr_num[k]) * (common // corr_den)
                               for k in inside] for b in (a, a_opt))
            best_opt = max(column)
            g_opt = int(inside[column.index(best_opt)])
            return {
                "start": str(world.state_label(int(start))), "step": t, "s": str(world.state_label(s)),
                "chosen_action": str(world.action_label(a)), "optimal_action": str(world.action_label(a_opt)),
                "entry": {"g": str(world.joint_goal_label(g)), "a": str(world.action_label(a)),
                          "learned": float(dense[s, g, a]), "exact": int(q_raw[s, g, a]) / den,
                          "inferred_learned": float(learned[g, a]), "inferred_exact": max(chosen) / common,
                          "visits": int(visits[s, g, a]), "in_convergence_check": bool((s, g) in evaluated)},
                "optimal_entry": {"g": str(world.joint_goal_label(g_opt)), "a": str(world.action_label(a_opt)),
                                  "learned": float(dense[s, g_opt, a_opt]), "exact": int(q_raw[s, g_opt, a_opt]) / den,
                                  "inferred_learned": float(learned[:, a_opt].max()),
                                  "inferred_exact": best_opt / common,
                                  "visits": int(visits[s, g_opt, a_opt]),
                                  "in_convergence_check": bool((s, g_opt) in evaluated)},
            }
        s = int(world.next_state[s, a])
    return {"start": str(world.state_label(int(start))), "s": None, "note": "no non-optimal action found"}


#: Differences below this (float64 rounding of learned sums) do not count as over- or underestimates.
ROUNDING = 1e-9


def failure_cause(f: dict) -> str:
    """Which side of a failure of :func:`explain_failure` is wrong, beyond float rounding."""
    e, o = f["entry"], f["optimal_entry"]
    if e["inferred_learned"] > e["inferred_exact"] + ROUNDING:
        return "the chosen action is overestimated"
    if o["inferred_learned"] < o["inferred_exact"] - ROUNDING:
        return "the optimal action is underestimated"
    return "an exact tie broken by float rounding"


def describe_failure(f: dict) -> str:
    """One line for a failure of :func:`explain_failure`."""
    e, o = f["entry"], f["optimal_entry"]
    return (f"from {f['start']}: at step {f['step']} in s={f['s']} the inferred policy takes {f['chosen_action']} "
            f"(inferred {e['inferred_learned']:.6g}, exactly {e['inferred_exact']:.6g}; from Q-bar(s, g={e['g']}) "
            f"learned {e['learned']:.6g}, exact {e['exact']:.6g}) instead of {f['optimal_action']} (inferred "
            f"{o['inferred_learned']:.6g}, exactly {o['inferred_exact']:.6g}; Q-bar(s, g={o['g']}) learned "
            f"{o['learned']:.6g}, exact {o['exact']:.6g}, {o['visits']} updates, "
            f"{'on' if o['in_convergence_check'] else 'off'} the convergence check's paths): {failure_cause(f)}")


#: Failing tasks whose failures :func:`zero_shot_report` explains (each explanation reads exact values along
#: one rollout; judging a task costs one exact solve, so explaining every failure would cost more than the
#: validation itself on worlds with thousands of tasks).
EXPLAINED_TASKS = 8


def zero_shot_report(state: GOLState, oracle: Oracle, tasks: list[Task], starts: np.ndarray, *,
                     explain: bool = True, solutions: list | None = None,
                     max_explained: int = EXPLAINED_TASKS) -> list[ZeroShotResult]:
    """Zero-shot inference of every task in ``tasks`` from the learned WVF, judged exactly from ``starts``.

    Each task is solved (unless ``solutions`` holds its solution), judged and dropped before the next.
    The failures of the first ``max_explained`` failing tasks are explained (three starts each).
    """
    out = []
    evaluated = dense = visits = None
    explained = 0
    table = inference_table(state)
    shared = shared_task_structure(oracle.world) if solutions is None else None
    for j, task in enumerate(tasks):
        sol = solve_task(oracle.world, task, arithmetic="exact", shared=shared) if solutions is None else solutions[j]
        ok, _ = inferred_optimal(table, oracle.world, oracle.task, task, starts, sol)
        result = ZeroShotResult(task.name, ok)
        if explain and not ok.all() and explained < max_explained:
            if evaluated is None:
                evaluated = _goal_rollout_states(state, starts)
                dense, visits = state.dense(), state.dense_visits()
            result.failures = [explain_failure(state, oracle, task, sol, int(s0), evaluated, dense=dense,
                                               visits=visits) for s0 in starts[~ok][:3]]
            explained += 1
        out.append(result)
    return out


#: Failing tasks :meth:`Validation.render` lists.
LISTED_TASKS = 20


@dataclass
class Validation:
    """Everything :func:`validate` finds about one learned table."""

    algorithm: str
    steps: int
    errors: list[EntryError]
    greedy_optimal: np.ndarray
    zero_shot: list[ZeroShotResult] = field(default_factory=list)

    def as_record(self) -> dict:
        return {
            "algorithm": self.algorithm, "steps": self.steps,
            "errors": [e.as_record() for e in self.errors],
            "greedy_optimal_fraction": float(self.greedy_optimal.mean()),
            "greedy_optimal_all": bool(self.greedy_optimal.all()),
            "zero_shot": [z.as_record() for z in self.zero_shot],
            "zero_shot_tasks_optimal": sum(z.all_optimal for z in self.zero_shot),
        }

    def render(self, world: World) -> str:
        """Readable text report."""
        lines = [f"{self.algorithm} after {self.steps:,} steps on {world.name}", "",
                 "entry-wise error against the exact table (|learned - exact|, float64 of exact rationals):"]
        for e in self.errors:
            worst = "" if not e.worst else (
                f"  worst at s={e.worst['s']}" + (f" g={e.worst['g']}" if "g" in e.worst else "")
                + f" a={e.worst['a']}: learned {e.worst['learned']:.6g}, exact {e.worst['exact']}")
            lines.append(f"  {e.kind:24s} n={e.count:<9,d} max {e.max_abs:<12.6g} mean {e.mean_abs:<12.6g}{worst}")
        g = self.greedy_optimal
        what = "(start, joint goal) pairs" if g.ndim == 2 else "starts"
        lines += ["", f"greedy policy optimal (exact returns) for {int(g.sum())} of {g.size} {what}"]
        if self.zero_shot:
            n_ok = sum(z.all_optimal for z in self.zero_shot)
            lines += ["", f"zero-shot inference (Theorem 5, proof form): {n_ok} of {len(self.zero_shot)} tasks "
                          "optimal from every start"]
            failing = [z for z in self.zero_shot if not z.all_optimal]
            for z in failing[:LISTED_TASKS]:
                lines.append(f"  task {z.task}: optimal from {int(z.optimal.sum())} of {len(z.optimal)} starts")
                for f in z.failures:
                    if f.get("s") is None:
                        continue
                    lines.append("    " + describe_failure(f))
            if len(failing) > LISTED_TASKS:
                lines.append(f"  ... and {len(failing) - LISTED_TASKS:,} more failing tasks (the first "
                             f"{EXPLAINED_TASKS} failing tasks are explained; --format json lists them all)")
        return "\n".join(lines)


def validate(state, oracle: Oracle, starts: np.ndarray, *, tasks: list[Task] | None = None) -> Validation:
    """Validate a learned table: entry-wise errors, greedy optimality, and (GOL) zero-shot inference of ``tasks``."""
    world = oracle.world
    if state.algorithm == "gol":
        exact = oracle.wvf
        errors = entry_errors(world, state.dense(), exact.q_raw, exact.denominator, visits=state.dense_visits())
    else:
        exact = oracle.task_solution
        visits = state.visits if state.algorithm == "cql" else None
        errors = entry_errors(world, state.dense(), exact.q_raw, exact.denominator, visits=visits)
    greedy = greedy_optimal(state, oracle, starts)
    if state.algorithm == "gol" and not state.goal_set.all():
        greedy = greedy[:, state.goal_set]  # joint goals outside the learner's set are never learned
    result = Validation(state.algorithm, state.steps, errors, greedy)
    if state.algorithm == "gol" and tasks:
        result.zero_shot = zero_shot_report(state, oracle, tasks, starts)
    return result

