"""Judge another implementation's answer against the exact solution (``golemm-verify compare``).

For an answer (see :mod:`.answers`) of a task ``M`` of a world:

* **values** (kinds ``q``, ``v``, ``wvf``, ``wvf_v``): the maximum and mean
  absolute error against the exact ``Q*_M``, ``V*_M`` (Section 2) or
  ``Q-bar*_M``, ``V-bar*_M`` (Definition 3), with the worst entry named by its
  labels, and how many entries lie beyond the tolerance;
* **policies**: the greedy policy of their ``Q`` (first maximal joint action),
  the task policy retrieved from their WVF (``argmax_a max_g Q-bar(s, g, a)``,
  after Theorem 1), or the policy they gave, judged by *exact* policy
  evaluation: the live states whose action is not optimal (with the one-step
  loss ``V*(s) - Q*(s, a)``) and the return lost ``V*(s) - V^pi(s)`` from every
  start;
* **zero-shot inference** (WVF answers): for every other task ``M2`` of the
  world, ``Q~_M2(s, a) = max_g {Q-bar_M1(s, g, a) + sum_i (R_hat_M2^i(g^i) -
  R_hat_M1^i(g^i)) 1[s^i not in G^i]}`` (Theorem 5 in the form its proof
  uses, checked as ``thm-5-proof``) computed from *their* table, its errors
  against ``Q*_M2`` and its greedy policy judged as above.

The answer passes when every compared quantity is within the tolerance:
``|theirs - exact| <= atol + rtol |exact|`` in float64, or equality of
rationals with ``exact=True`` (floats read by their decimal meaning).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace
from fractions import Fraction
from types import SimpleNamespace

import numpy as np

from ..core.arithmetic import FLOAT_ATOL, FLOAT_RTOL, as_fraction
from ..core.diameter import default_penalty, penalty_warning
from ..core.errors import GolemmError
from ..core.inference import left_out_reachable, zero_shot_table, zero_shot_values
from ..core.policies import task_policy_from_wvf
from ..core.reachability import JOINT, REACHABILITY_READINGS, entry_kinds
from ..core.rewards import task_reward
from ..core.solve import TaskSolution, WVFSolution, evaluate_wvf_policy, solve_task, solve_wvf
from ..core.world import Task, World
from ..files.answers import KINDS, POLICY_KINDS, WVF_KINDS, Answer, Axes, show_label

NEG_INF = float("-inf")
#: Entries listed per section in the text report (the JSON report lists all).
TEXT_LIMIT = 10
#: Value entries beyond the tolerance listed in the JSON report (largest errors first; the count is always given).
BEYOND_LIMIT = 1000
#: The kind of entry whose exact value pays the penalty R~_min: ``g not in G_R(s, a)`` under the joint reading.
PENALTY_KIND = f"unreachable joint goal ({JOINT} reading)"


# ====================================================================== tolerance
@dataclass(frozen=True)
class Tolerance:
    """``|theirs - exact| <= atol + rtol |exact|`` (float64), or rational equality when ``exact``."""

    atol: float = FLOAT_ATOL
    rtol: float = FLOAT_RTOL
    exact: bool = False

    def __post_init__(self) -> None:
        for name in ("atol", "rtol"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float, Fraction)) or not value >= 0 \
                    or not math.isfinite(float(value)):
                raise GolemmError(f"tolerance {name} must be a finite number >= 0, got {value!r}")

    def allowed(self, exact_values: np.ndarray) -> np.ndarray:
        """Largest admissible absolute error per entry (0 in exact mode)."""
        if self.exact:
            return np.zeros(np.shape(exact_values))
        return float(self.atol) + float(self.rtol) * np.abs(_floats(exact_values))

    def describe(self) -> str:
        if self.exact:
            return "exact (rational equality; floats read by their decimal meaning)"
        return f"|theirs - exact| <= {self.atol:g} + {self.rtol:g} |exact|"


def _floats(values) -> np.ndarray:
    values = np.asarray(values)
    return values.astype(np.float64) if values.dtype != object else np.array(
        [float(x) for x in values.ravel()], dtype=np.float64).reshape(values.shape)


def _fractions(values: np.ndarray) -> np.ndarray:
    """Object array of Fractions; floats by their decimal meaning, each distinct value read once."""
    values = np.asarray(values)
    if values.dtype == object:
        flat = [x if isinstance(x, Fraction) else as_fraction(x) for x in values.ravel()]
    else:
        distinct, inverse = np.unique(values.ravel(), return_inverse=True)
        read = [as_fraction(float(x)) for x in distinct]
        flat = [read[k] for k in inverse.ravel()]
    out = np.empty(len(flat), dtype=object)
    out[:] = flat
    return out.reshape(values.shape)


# ====================================================================== results
@dataclass(frozen=True)
class ValueComparison:
    """Errors of a value table against the exact one; ``worst`` names the largest error by its labels."""

    kind: str
    compared: int
    beyond: int
    max_error: float
    mean_error: float
    worst: dict
    #: Per kind of entry (:func:`golemm_verify.core.reachability.entry_kinds`): count, beyond, max and mean |error|.
    breakdown: tuple = ()
    #: The entries beyond the tolerance, largest error first, at most :data:`BEYOND_LIMIT` of them.
    beyond_entries: tuple = ()
    #: What the answer leaves out and is therefore not judged: ``{"what": ..., "entries": n}`` per part.
    left_out: tuple = ()
    #: A likely cause, stated only after it was tested (:func:`diagnose`); ``cause`` names it (:data:`CAUSES`).
    note: str | None = None
    cause: str | None = None

    @property
    def ok(self) -> bool:
        return self.beyond == 0


@dataclass(frozen=True)
class PolicyJudgement:
    """A deterministic policy judged by exact policy evaluation.

    ``not_optimal``: live starts whose action is not optimal (one-step loss
    ``V*(s) - Q*(s, a)``); ``return_lost``: starts where ``V*(s) - V^pi(s)`` is
    beyond the tolerance (``"inf"`` where the policy never terminates every agent).
    """

    task: str
    source: str
    starts: int
    not_optimal: list = field(default_factory=list)
    return_lost: list = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.return_lost


@dataclass(frozen=True)
class ZeroShot:
    """Theorem 5's inference of task ``task`` from their WVF: its value errors and its greedy policy.

    ``origins``: for the first :data:`TEXT_LIMIT` starts that lose return and the
    worst one (:attr:`worst_start`), the entries of their WVF the failure came
    from (:func:`zero_shot_origin`).
    """

    task: str
    values: ValueComparison
    policy: PolicyJudgement
    origins: tuple = ()

    @property
    def ok(self) -> bool:
        return self.values.ok and self.policy.ok

    @property
    def worst_start(self) -> dict | None:
        """The start losing the most return (the first such one), always among those :attr:`origins` explain."""
        return max(self.policy.return_lost, key=lambda e: loss_value(e["lost"]), default=None)


def loss_value(value) -> Fraction | float:
    """A reported loss (an int, a rational string, a float or ``"inf"``) as a number, exactly where it is exact."""
    if value == "inf":
        return math.inf
    return Fraction(value) if isinstance(value, (int, str)) else float(value)


#: The three verdicts a task can get (:meth:`Judgement.verdicts`): its values, its own policy (the greedy or
#: retrieved policy of their table, or the policy they gave) and the policy Theorem 5 infers for it.
PARTS = ("values", "policy", "zero-shot policy")
_UNITS = {"values": "entries beyond the tolerance", "policy": "live starts lose return",
          "zero-shot policy": "live starts lose return"}


@dataclass(frozen=True)
class PartVerdict:
    """One verdict of one task: ``failed`` of ``of`` (entries beyond the tolerance, or live starts losing return).

    ``part`` is one of :data:`PARTS`; a value verdict says nothing about a policy and the other way round.
    """

    task: str
    part: str
    ok: bool
    failed: int
    of: int

    @property
    def unit(self) -> str:
        return _UNITS[self.part]

    def text(self) -> str:
        """``values FAIL (45 of 270 entries beyond the tolerance)``, the words of every report and kit message."""
        return f"{self.part} {'ok' if self.ok else 'FAIL'} ({self.failed} of {self.of} {self.unit})"

    def to_dict(self) -> dict:
        return {"task": self.task, "part": self.part, "ok": self.ok, "failed": self.failed, "of": self.of,
                "unit": self.unit}


def part_tally(verdicts, part: str) -> str | None:
    """``zero-shot policy FAIL for 1 of 6 tasks ('M7')`` (or ``... ok for 6 of 6 tasks``); None when none judged."""
    judged = [v for v in verdicts if v.part == part]
    if not judged:
        return None
    failed = [v.task for v in judged if not v.ok]
    tasks = "task" if len(judged) == 1 else "tasks"
    if not failed:
        return f"{part} ok for {len(judged)} of {len(judged)} {tasks}"
    names = ", ".join(repr(t) for t in failed[:TEXT_LIMIT]) + (", ..." if len(failed) > TEXT_LIMIT else "")
    return f"{part} FAIL for {len(failed)} of {len(judged)} {tasks} ({names})"


@dataclass(frozen=True)
class Judgement:
    world: str
    task: str
    kind: str
    answer: str
    tolerance: Tolerance
    penalty: Fraction | None
    values: ValueComparison | None
    policies: list
    zero_shot: list
    #: Definition 1's bound the penalty is checked against, where the penalty came from, and warnings.
    penalty_bound: Fraction | None = None
    penalty_source: str | None = None
    warnings: tuple = ()
    #: The declared goal subset (:func:`goal_subset_report`), None when the answer holds every joint goal.
    goal_subset: dict | None = None

    @property
    def ok(self) -> bool:
        return all(v.ok for v in self.verdicts())

    def verdicts(self) -> list[PartVerdict]:
        """Every verdict, per task: ``values``, ``policy`` (the answered task), ``zero-shot policy`` (the others)."""
        out = []
        if self.values is not None:
            out.append(_value_verdict(self.task, self.values))
        out += [PartVerdict(p.task, "policy", p.ok, len(p.return_lost), p.starts) for p in self.policies]
        for z in self.zero_shot:
            out += [_value_verdict(z.task, z.values),
                    PartVerdict(z.task, "zero-shot policy", z.policy.ok, len(z.policy.return_lost), z.policy.starts)]
        return out

    def tally(self) -> dict:
        """Per part of :data:`PARTS` judged: the tasks that fail it and how many tasks were judged on it."""
        verdicts = self.verdicts()
        out = {}
        for part in PARTS:
            judged = [v for v in verdicts if v.part == part]
            if judged:
                out[part] = {"failed": [v.task for v in judged if not v.ok], "tasks": len(judged),
                             "text": part_tally(verdicts, part)}
        return out


def _value_verdict(task: str, v: ValueComparison) -> PartVerdict:
    return PartVerdict(task, "values", v.ok, v.beyond, v.compared)


# ====================================================================== exact policy evaluation
def evaluate_task_policy(world: World, task: Task, policy) -> np.ndarray:
    """``V^pi_M(s)`` of a deterministic joint policy ``policy[s]`` (Section 2), exactly.

    The twin of :func:`golemm_verify.core.solve.evaluate_wvf_policy` for a task.  Returns an
    (S,) object array of Fractions, with ``float('-inf')`` where following ``pi``
    never terminates every agent (improper policies are unbounded from below).
    The chain ``s -> P(s, pi(s))`` is summed by pointer doubling: after ``k``
    rounds each state holds the return of its first ``2^k`` steps and the state
    reached then; all-terminated states absorb with reward 0.
    """
    policy = np.asarray(policy, dtype=np.int64)
    if policy.shape != (world.n_states,):
        raise GolemmError(f"a joint policy must have shape (S,) = ({world.n_states},), got {policy.shape}")
    if policy.min(initial=0) < 0 or policy.max(initial=0) >= world.n_actions:
        raise GolemmError(f"policy actions must lie in 0..{world.n_actions - 1}")
    reward, den = task_reward(world, task)
    states = np.arange(world.n_states)
    done = world.all_terminated
    gain = np.where(done, 0, np.asarray(reward, dtype=object)[states, policy]).astype(object)
    reach = np.where(done, states, world.next_state[states, policy])
    for _ in range(max(1, int(world.n_states).bit_length())):
        gain = gain + gain[reach]
        reach = reach[reach]
    out = np.empty(world.n_states, dtype=object)
    for s in range(world.n_states):
        out[s] = Fraction(int(gain[s]), den) if done[reach[s]] else NEG_INF
    return out


# ====================================================================== judgements
def exact_table(world: World, task: Task, kind: str, *, penalty=None):
    """The exact solution an answer of ``kind`` is judged against: a TaskSolution or a WVFSolution."""
    if kind in WVF_KINDS:
        if penalty is None:
            raise GolemmError(f"a {kind!r} answer needs the penalty R~_min it was computed with")
        return solve_wvf(world, task, penalty, arithmetic="exact")
    return solve_task(world, task, arithmetic="exact")


def given_entries(world: World, kind: str, goals: np.ndarray | None,
                  states: np.ndarray | None) -> np.ndarray | None:
    """Bool mask of the entries an answer gives: its goal subset and its states (None: every entry)."""
    mask = goal_entries(world, kind, goals)
    if states is None:
        return mask
    shape = Axes(world).shape(kind)
    inside = np.zeros(world.n_states, dtype=bool)
    inside[states] = True
    rows = np.broadcast_to(inside[(slice(None),) + (None,) * (len(shape) - 1)], shape)
    return rows if mask is None else rows & mask


def left_out_entries(world: World, kind: str, goals: np.ndarray | None, states: np.ndarray | None) -> tuple:
    """What an answer of ``kind`` leaves out, in its index map's terms: all-terminated states, goals."""
    shape = Axes(world).shape(kind)
    out = []
    per_state = math.prod(shape[1:])
    if goals is not None and "g" in KINDS[kind]:
        per_state = per_state // world.n_joint_goals * len(goals)
    if states is not None:
        n = world.n_states - len(states)
        out.append({"what": f"{n} all-terminated joint state(s) the answer leaves out (value 0 by definition)",
                    "entries": n * per_state})
    if goals is not None and "g" in KINDS[kind]:
        n = world.n_joint_goals - len(goals)
        kept_states = world.n_states if states is None else len(states)
        out.append({"what": f"{n} of the {world.n_joint_goals} joint goals outside the declared goal subset",
                    "entries": kept_states * math.prod(shape[1:]) // world.n_joint_goals * n})
    return tuple(out)


def goal_entries(world: World, kind: str, goals: np.ndarray | None) -> np.ndarray | None:
    """Bool mask of the entries of a ``kind`` table whose joint goal lies in ``goals`` (None: every entry)."""
    if goals is None or "g" not in KINDS[kind]:
        return None
    shape = Axes(world).shape(kind)
    inside = np.zeros(world.n_joint_goals, dtype=bool)
    inside[goals] = True
    return np.broadcast_to(inside[None, :, None] if len(shape) == 3 else inside[None, :], shape)


def compare_values(world: World, kind: str, theirs: np.ndarray, exact: np.ndarray,
                   tolerance: Tolerance, *, judged: np.ndarray | None = None, optimal: np.ndarray | None = None,
                   visits: np.ndarray | None = None) -> ValueComparison:
    """Maximum and mean absolute error of ``theirs`` against the exact Fractions ``exact`` (same shape).

    ``judged`` (bool, same shape) restricts the comparison to some entries (a
    declared goal subset).  The errors are also broken down by kind of entry
    (reachable joint goal under each reading, some agent terminated, optimal
    action where ``optimal`` is given, updated where their ``visits`` are given).
    """
    axes = Axes(world)
    if theirs.shape != exact.shape:
        raise GolemmError(f"a {kind!r} answer has shape {exact.shape}, got {theirs.shape}")
    if theirs.dtype == object or tolerance.exact:
        diff = np.abs(_fractions(theirs) - exact)
        error = _floats(diff)
        beyond = (diff != 0) if tolerance.exact else error > tolerance.allowed(exact)
    else:
        error = np.abs(theirs.astype(np.float64) - _floats(exact))
        beyond = error > tolerance.allowed(exact)
    if judged is not None:
        error, beyond = np.where(judged, error, 0.0), beyond & judged
    n_judged = int(error.size if judged is None else np.count_nonzero(judged))
    if n_judged == 0:
        return ValueComparison(kind, 0, 0, 0.0, 0.0, {})
    mean = float(error.sum() / n_judged)
    worst = np.unravel_index(int(np.argmax(error)), error.shape)
    worst_entry = _entry(axes, kind, worst, theirs, exact)
    kinds = entry_kinds(world, KINDS[kind], optimal=optimal, visits=visits, readings=REACHABILITY_READINGS)
    # "all" counts every judged entry, as the header does: the live ones and the all-terminated ones below.
    kinds = [("all", np.ones(error.shape, dtype=bool)), ("live joint state", kinds[0][1]), *kinds[1:]]
    kinds.append(("all-terminated state (value 0)", np.broadcast_to(
        world.all_terminated[(slice(None),) + (None,) * (len(KINDS[kind]) - 1)], error.shape)))
    breakdown = []
    for name, mask in kinds:
        mask = mask if judged is None else mask & judged
        n = int(np.count_nonzero(mask))
        breakdown.append({"kind": name, "count": n, "beyond_tolerance": int(np.count_nonzero(beyond & mask)),
                          "max_abs_error": float(error[mask].max()) if n else 0.0,
                          "mean_abs_error": float(error[mask].mean()) if n else 0.0})
    where = np.argwhere(beyond)
    order = np.argsort(-error[beyond], kind="stable")[:BEYOND_LIMIT]
    listed = tuple(_entry(axes, kind, tuple(where[k]), theirs, exact, error) for k in order)
    return ValueComparison(kind, n_judged, int(np.count_nonzero(beyond)), float(error.max()), mean, worst_entry,
                           tuple(breakdown), listed)


# ====================================================================== diagnoses
#: The causes :func:`diagnose` can state, each only after testing it, in the order they are tried.
CAUSES = ("another-penalty", "one-step", "constant-shift", "not-converged", "penalty-entries")


def diagnose(world: World, task: Task, kind: str, theirs: np.ndarray, exact: np.ndarray, tolerance: Tolerance, *,
             judged: np.ndarray | None = None, penalty=None, initial=None) -> tuple[str | None, str | None]:
    """``(cause, note)`` for the entries of ``theirs`` beyond the tolerance, or ``(None, None)``.

    Each cause is tested before it is stated, in this order:

    * ``another-penalty`` (WVF kinds): their *whole* table (every judged entry)
      matches the exact WVF of another penalty ``R~_min`` within the tolerance;
      the candidates are read off the entries beyond the tolerance (``theirs -
      exact = k (R~' - R~)`` for ``k`` = 1..n agents paying it) and each is solved;
    The patterns (all but ``another-penalty``) need at least three entries beyond the tolerance.

    * ``one-step``: every judged live entry is beyond the tolerance, off by
      exactly ``k`` step rewards of one sign (``k`` live agents, one step
      each): the other goal convention
      (``goal_convention``: ``"stay"`` pays a goal on the STAY, ``"stay-then-step"``
      one step later);
    * ``constant-shift``: every entry beyond the tolerance is off by one and
      the same amount ``c`` (or ``+c`` on some and ``-c`` on others), as a
      composition of WVFs shifts the entries it cannot represent;
    * ``not-converged``: every entry beyond the tolerance lies between the
      learner's initial value (``initial``; 0, a zero initialisation, when not
      given) and its exact value: approached from the initial values, not reached;
    * ``penalty-entries`` (WVF kinds): every entry beyond the tolerance pays the
      penalty (:data:`PENALTY_KIND`) but no other penalty fits (a fact, no cause).
    """
    if kind not in ("q", "v", "wvf", "wvf_v"):
        return None, None
    t, e = _floats(theirs), _floats(exact)
    allowed = tolerance.allowed(exact) if not tolerance.exact else np.zeros(e.shape)
    diff = t - e
    beyond = np.abs(diff) > allowed if not tolerance.exact else _fractions(theirs) != exact
    if judged is not None:
        beyond = beyond & judged
    if not beyond.any():
        return None, None
    n_beyond = int(np.count_nonzero(beyond))
    expand = (slice(None),) + (None,) * (len(KINDS[kind]) - 1)
    live = np.broadcast_to((~world.all_terminated)[expand], e.shape)
    if judged is not None:
        live = live & judged
    d = diff[beyond]
    slack = allowed[beyond] + 1e-12 * np.maximum(1.0, np.abs(e[beyond]))
    tried = []
    if kind in ("wvf", "wvf_v") and penalty is not None:
        fit, tried = _other_penalty(world, task, kind, theirs, tolerance, judged, penalty, diff, beyond)
        if fit is not None:
            return "another-penalty", (
                f"every judged entry of their table is within the tolerance of the exact WVF computed with the "
                f"penalty R~_min = {fit} (judged here with {penalty}): the likely cause is that their WVF was "
                f"computed with another penalty, R~_min = {fit} (or, for a composition of WVFs, that its penalty "
                f"entries are shifted by {fit - as_fraction(penalty)} per agent paying it)")
    step = _one_step(world, kind, d, beyond, slack)
    if step is not None and live.any() and not (live & ~beyond).any():
        r, sign, ks = step
        lower = "lower" if sign * r < 0 else "higher"
        agents = "" if ks == {1} else f" per live agent ({', '.join(str(k) for k in sorted(ks))} agents)"
        return "one-step", (
            f"every judged live entry ({int(np.count_nonzero(live))} of them) is one step reward {lower} than "
            f"exact (theirs - exact = {sign * r:g}{agents}): the likely cause is the other goal convention: "
            f"{_convention_hint(world, lower)}")
    c = float(np.abs(d).max())
    if n_beyond >= 3 and np.all(np.abs(np.abs(d) - c) <= slack):
        signs = np.sign(d)
        kinds = _beyond_kind_words(world, kind, beyond)
        if (signs > 0).all() or (signs < 0).all():
            shift = f"theirs - exact = {float(d[0]):+.6g} on all {n_beyond}"
        else:
            shift = (f"theirs - exact = +{c:.6g} on {int((signs > 0).sum())} and -{c:.6g} on "
                     f"{int((signs < 0).sum())}")
        return "constant-shift", (
            f"every entry beyond the tolerance is off by the same amount ({shift}{kinds}): a constant shift, not "
            "noise or non-convergence; a composition of WVFs (NOT's Q_SUP + Q_INF - Q, for one) shifts the entries "
            "it cannot represent by a constant")
    start = 0.0 if initial is None else float(initial)
    low, high = np.minimum(start, e[beyond]) - slack, np.maximum(start, e[beyond]) + slack
    if n_beyond >= 3 and np.all((t[beyond] >= low) & (t[beyond] <= high)):
        where = "0 (a zero initialisation; give the learner's initial value with initial= / --initial)" \
            if initial is None else f"the initial value {initial}"
        k = int(np.argmax(np.abs(d)))
        return "not-converged", (
            f"every entry beyond the tolerance lies between {where} and its exact value (the farthest: theirs "
            f"{float(t[beyond][k]):.6g}, exact {float(e[beyond][k]):.6g}): the likely cause is that the learner has "
            "not converged there, its values approaching the exact ones from the initial values")
    if kind in ("wvf", "wvf_v"):
        paying = dict(entry_kinds(world, KINDS[kind], readings=REACHABILITY_READINGS))[PENALTY_KIND]
        if not (beyond & ~paying).any():
            fits = f"; no other penalty fits their table (tried {', '.join(str(x) for x in tried)})" if tried else ""
            return "penalty-entries", (
                "every entry beyond the tolerance is one whose exact value pays the penalty R~_min (g not in "
                "G_R(s, a) under the joint reading: some live agent must end at another goal than its g^i, "
                f"Definition 2){fits}")
    return None, None


def _other_penalty(world, task, kind, theirs, tolerance, judged, penalty, diff, beyond):
    """The penalty whose exact WVF their whole table matches, read off the entries beyond the tolerance."""
    penalty = as_fraction(penalty)
    order = np.argsort(-np.abs(diff[beyond]), kind="stable")
    picks = {int(order[0]), int(order[-1])}
    candidates = []
    for k in picks:
        for agents in range(1, world.n_agents + 1):
            shift = Fraction(float(diff[beyond][k]) / agents).limit_denominator(10**6)
            candidate = penalty + shift
            if candidate <= 0 and candidate != penalty and candidate not in candidates:
                candidates.append(candidate)
    for candidate in candidates[:2 * world.n_agents]:
        other = solve_wvf(world, task, candidate, arithmetic="exact")
        table = other.q if kind == "wvf" else other.v
        if _within(theirs, table, tolerance, judged):
            return candidate, candidates
    return None, candidates


def _within(theirs, exact, tolerance: Tolerance, judged) -> bool:
    if theirs.dtype == object or tolerance.exact:
        ok = np.abs(_fractions(theirs) - exact) == 0 if tolerance.exact else \
            _floats(np.abs(_fractions(theirs) - exact)) <= tolerance.allowed(exact)
    else:
        ok = np.abs(theirs.astype(np.float64) - _floats(exact)) <= tolerance.allowed(exact)
    return bool(ok.all() if judged is None else ok[judged].all())


def _one_step(world: World, kind: str, d: np.ndarray, beyond: np.ndarray, slack: np.ndarray):
    """``(r, sign, ks)`` when every difference is ``sign * k * r`` for one per-agent step reward ``r``."""
    live_agents = ~world.terminated  # (S, n)
    rewards = np.asarray(world.reward_numerator)[live_agents[:, None, :].repeat(world.n_actions, axis=1)]
    steps = sorted({int(x) for x in np.unique(rewards) if x != 0})
    if not steps or len(steps) > 4:
        return None
    n_live = live_agents.sum(axis=1)[np.nonzero(beyond)[0]]
    for num in steps:
        r = num / world.reward_denominator
        for sign in (1, -1):
            k = np.rint(d / (sign * r))
            if np.all((k >= 1) & (k <= np.maximum(n_live, 1)) & (np.abs(d - sign * k * r) <= slack)):
                return r, sign, {int(x) for x in np.unique(k)}
    return None


def _convention_hint(world: World, lower: str) -> str:
    """Which goal convention the world has and what the other one would give."""
    if "goal_convention='stay-then-step'" in world.name:
        this, other = "stay-then-step", "stay"
    elif world.name.startswith("grid("):
        this, other = "stay", "stay-then-step"
    else:
        return ("a goal paid one step earlier or later than in this world (grid_world's goal_convention, "
                "'stay' or 'stay-then-step', is one such choice); build the world in the answer's convention")
    return (f"this world has goal_convention={this!r}; under {other!r} every return is one step reward "
            f"{'lower' if other == 'stay-then-step' else 'higher'} (build it with "
            f"grid_world(goal_convention={other!r}) or --goal-convention {other} to judge the answer in its own)")


def _beyond_kind_words(world: World, kind: str, beyond: np.ndarray) -> str:
    if kind not in ("wvf", "wvf_v"):
        return ""
    paying = dict(entry_kinds(world, KINDS[kind], readings=REACHABILITY_READINGS))[PENALTY_KIND]
    return "; all of them entries that pay the penalty" if not (beyond & ~paying).any() else ""


def _entry(axes: Axes, kind: str, index, theirs, exact, error=None) -> dict:
    """An entry of a value table named by its labels and indices, with both values (and its |error|)."""
    index = tuple(int(i) for i in index)
    out = {ax: _label_json(axes.label(ax, i)) for ax, i in zip(KINDS[kind], index, strict=True)}
    out.update(indices=list(index), theirs=_num(theirs[index]), exact=_num(exact[index]))
    if error is not None:
        out["abs_error"] = float(error[index])
    return out


def greedy(q: np.ndarray) -> np.ndarray:
    """``argmax_a q[..., a]``, the smallest joint action among ties (as ``tie_break="first"``)."""
    return np.argmax(q, axis=-1).astype(np.int64)


def judge_task_policy(solution: TaskSolution, policy: np.ndarray, tolerance: Tolerance, *,
                      source: str) -> PolicyJudgement:
    """Live starts where ``policy`` is not optimal and the exact return it loses (Section 2)."""
    world = solution.world
    axes = Axes(world)
    live = np.flatnonzero(~world.all_terminated)
    v_star, q_star = solution.v, solution.q
    v_pi = evaluate_task_policy(world, solution.task, policy)
    mask = solution.optimal_action_mask
    not_optimal = []
    for s in live:
        a = int(policy[s])
        if not mask[s, a]:
            not_optimal.append({
                "s": _label_json(axes.label("s", s)), "index": int(s), "action": _label_json(axes.label("a", a)),
                "one_step_loss": _num(v_star[s] - q_star[s, a]),
                "optimal_actions": [_label_json(axes.label("a", b)) for b in np.flatnonzero(mask[s])],
            })
    lost = _losses(v_star[live], v_pi[live], tolerance)
    return_lost = [{"s": _label_json(axes.label("s", s)), "index": int(s), "v_star": _num(v_star[s]),
                    "v_pi": _num(v_pi[s]), "lost": _num(loss)} for s, loss in zip(live, lost, strict=True)
                   if loss is not None]
    return PolicyJudgement(solution.task.name, source, int(len(live)), not_optimal, return_lost)


def judge_wvf_policy(solution: WVFSolution, policy: np.ndarray, tolerance: Tolerance, *,
                     goals: np.ndarray | None = None) -> PolicyJudgement:
    """A joint world policy ``policy[s, g]`` judged per live start ``(s, g)`` against ``V-bar*`` (Definition 3).

    ``goals`` restricts the starts to a declared goal subset.
    """
    world = solution.world
    axes = Axes(world)
    q_pi = evaluate_wvf_policy(world, solution.task, solution.penalty, policy)
    starts = np.broadcast_to(~world.all_terminated[:, None], policy.shape)
    judged = goal_entries(world, "wvf_policy", goals)
    s_idx, g_idx = np.nonzero(starts if judged is None else starts & judged)
    v_pi = q_pi[s_idx, g_idx, policy[s_idx, g_idx]]
    v_star, q_star, mask = solution.v, solution.q, solution.optimal_action_mask
    not_optimal = []
    for s, g in zip(s_idx, g_idx, strict=True):
        a = int(policy[s, g])
        if not mask[s, g, a]:
            not_optimal.append({
                "s": _label_json(axes.label("s", s)), "g": _label_json(axes.label("g", g)), "index": [int(s), int(g)],
                "action": _label_json(axes.label("a", a)), "one_step_loss": _num(v_star[s, g] - q_star[s, g, a]),
                "optimal_actions": [_label_json(axes.label("a", b)) for b in np.flatnonzero(mask[s, g])],
            })
    lost = _losses(v_star[s_idx, g_idx], v_pi, tolerance)
    return_lost = [{"s": _label_json(axes.label("s", s)), "g": _label_json(axes.label("g", g)),
                    "index": [int(s), int(g)], "v_star": _num(v_star[s, g]), "v_pi": _num(vp), "lost": _num(loss)}
                   for s, g, vp, loss in zip(s_idx, g_idx, v_pi, lost, strict=True) if loss is not None]
    return PolicyJudgement(solution.task.name, "their joint world policy pi-bar(s, g)", int(len(s_idx)),
                           not_optimal, return_lost)


def _losses(v_star: np.ndarray, v_pi: np.ndarray, tolerance: Tolerance) -> list:
    """``V* - V^pi`` per start when beyond the tolerance (``inf`` for an improper policy), else None."""
    allowed = tolerance.allowed(v_star)
    out = []
    for best, got, limit in zip(v_star, v_pi, np.ravel(allowed), strict=True):
        if isinstance(got, float):  # -inf: never terminates every agent
            out.append(math.inf)
            continue
        loss = best - got
        out.append(loss if (loss != 0 if tolerance.exact else float(loss) > limit) else None)
    return out


def _won_by(axes: Axes, table_s, held, theirs_s, exact_s, s: int, action: int) -> dict:
    """The joint goal whose corrected value wins ``max_g`` for ``action`` at ``s``, with both ``Q-bar_M1`` there."""
    k = int(np.argmax(table_s[:, action]))
    g = int(held[k])
    return {"a": _label_json(axes.label("a", action)), "g": _label_json(axes.label("g", g)),
            "index": [s, g, action], "theirs": _num(theirs_s[g, action]), "exact": _num(exact_s[g, action]),
            "inferred": _num(table_s[k, action])}


def zero_shot_origin(exact_wvf: WVFSolution, other_solution: TaskSolution, wvf_values: np.ndarray,
                     goals: np.ndarray | None, start: int, *, table: np.ndarray | None = None) -> dict:
    """The entries a failing zero-shot start came from (Theorem 5).

    Follows the greedy policy of the inferred ``Q~_M2`` from ``start`` to the
    first state where its action is not optimal for ``M2`` (one exists: optimal
    actions terminate), and names there the joint goal whose corrected value
    won the max for their action and for the best optimal action, with their
    ``Q-bar_M1`` and the exact ``Q-bar*_M1`` at both entries.  ``table`` is
    :func:`zero_shot_table` of ``wvf_values`` when already computed.
    """
    world = exact_wvf.world
    axes = Axes(world)
    if table is None:
        table = zero_shot_table(world, exact_wvf.task, other_solution.task, wvf_values)
    held = np.arange(world.n_joint_goals) if goals is None else np.asarray(goals)
    table = table[:, held, :]
    mask = other_solution.optimal_action_mask
    s = int(start)
    for _ in range(world.n_states):
        q = table[s].max(axis=0)
        a = int(np.argmax(q))
        if not mask[s, a]:
            b = int(max(np.flatnonzero(mask[s]), key=lambda x: q[x]))
            won = [_won_by(axes, table[s], held, wvf_values[s], exact_wvf.q[s], s, action) for action in (a, b)]
            return {"start": _label_json(axes.label("s", start)), "s": _label_json(axes.label("s", s)),
                    "state_index": s, "their_action": won[0], "optimal_action": won[1]}
        s = int(world.next_state[s, a])
        if world.all_terminated[s]:
            break
    return {"start": _label_json(axes.label("s", start)), "s": None}


def goal_subset_report(world: World, goals: np.ndarray) -> dict:
    """What leaving out the joint goals outside ``goals`` means, under every reading of reachability.

    A left-out joint goal ``g`` counts as reachable when ``g in G_R(s, a)``
    (Lemma 1) under the named reading (:mod:`golemm_verify.core.reachability`) for
    some live joint state ``s``, action ``a``, where no kept joint goal assigns
    the agents live in ``s`` the same goals (``Q-bar(s, g, a)`` depends on ``g``
    only through them: terminated agents earn 0 under every goal, Definition 1).
    Theorem 1's retrieval and Theorem 5's inference take a maximum over *all*
    joint goals; over a subset they are guaranteed only when no left-out goal
    is reachable in this sense (:func:`golemm_verify.core.inference.left_out_reachable`).
    """
    axes = Axes(world)
    left_out = np.setdiff1d(np.arange(world.n_joint_goals), goals)
    reachable = {}
    for reading in REACHABILITY_READINGS:
        hit = left_out_reachable(world, goals, reading)[left_out]
        reachable[reading] = [_label_json(axes.label("g", g)) for g in left_out[hit]]
    joint = reachable[JOINT]
    warning = None
    if joint:
        warning = (f"the goal subset leaves out {len(joint)} joint goal(s) reachable from a live state under the "
                   f"joint reading (e.g. g={_show(joint[0])}); Theorem 1's retrieval and Theorem 5's maximum over "
                   "the subset are then not guaranteed to equal the maximum over every joint goal")
    return {"given": int(len(goals)), "of": int(world.n_joint_goals),
            "left_out": [_label_json(axes.label("g", g)) for g in left_out],
            "reachable_left_out": reachable, "warning": warning}


def judge(world: World, task: Task, answer: Answer, *, penalty=None, other_tasks=(),
          tolerance: Tolerance = Tolerance(), penalty_bound=None, penalty_source: str | None = None,
          visits: np.ndarray | None = None, progress=None, initial=None) -> Judgement:
    """Judge ``answer`` (for ``task``) against the exact solution; ``other_tasks`` get zero-shot checks.

    ``visits`` (a learner's update counts per entry, the answer's shape in our
    order) adds the kinds "never updated" / "updated" to the value breakdown.
    ``initial`` is the learner's initial value, used to test non-convergence
    (:func:`diagnose`; 0 when not given).

    ``judge`` never raises for a wrong answer: it returns the
    :class:`Judgement` (``.ok``, :meth:`Judgement.verdicts`), the non-raising API
    behind ``golemm-verify compare`` and the kit's assertions.
    ``progress(step)`` is called after the exact solution and after each
    zero-shot task (``1 + len(other_tasks)`` calls for a WVF, 1 otherwise).

    A WVF answer's ``penalty`` is checked against ``penalty_bound`` (default:
    Definition 1's bound over the world, ``task`` and ``other_tasks``): a
    positive penalty is refused, a weaker one than the bound gives a warning.
    """
    kind = answer.kind
    expected = Axes(world).shape(kind)
    if answer.values.shape != expected:
        raise GolemmError(f"{answer.path}: a {kind!r} answer for {world.name} has shape {expected}, "
                          f"got {answer.values.shape}")
    if visits is not None:
        visits = np.asarray(visits)
        if kind in POLICY_KINDS or visits.shape != expected:
            raise GolemmError(f"visit counts go with a value answer of shape {expected}, got {visits.shape} for "
                              f"a {kind!r} answer")
    penalty = None if kind not in WVF_KINDS else as_fraction(penalty) if penalty is not None else None
    warnings = []
    if penalty is not None:
        penalty_bound = default_penalty(world, task, *other_tasks) if penalty_bound is None \
            else as_fraction(penalty_bound)
        warning = penalty_warning(penalty, penalty_bound)
        warnings += [] if warning is None else [warning]
    else:
        penalty_bound = None
    tick = progress or (lambda step: None)
    solution = exact_table(world, task, kind, penalty=penalty)
    goals = answer.goals
    subset = None if goals is None else goal_subset_report(world, goals)
    if subset is not None and subset["warning"]:
        warnings.append(subset["warning"])
    judged = given_entries(world, kind, goals, answer.states)
    values, policies, zero_shot = None, [], []
    if kind in ("q", "wvf"):
        values = compare_values(world, kind, answer.values, solution.q, tolerance, judged=judged,
                                optimal=solution.optimal_action_mask, visits=visits)
    elif kind in ("v", "wvf_v"):
        values = compare_values(world, kind, answer.values, solution.v, tolerance, judged=judged, visits=visits)
    if values is not None:
        values = replace(values, left_out=left_out_entries(world, kind, goals, answer.states))
    if values is not None and not values.ok:
        cause, note = diagnose(world, task, kind, answer.values, solution.q if kind in ("q", "wvf") else solution.v,
                               tolerance, judged=judged, penalty=penalty, initial=initial)
        values = replace(values, cause=cause, note=note)
    if kind == "q":
        policies.append(judge_task_policy(solution, greedy(answer.values), tolerance,
                                          source="greedy policy of their Q (argmax_a Q(s, a))"))
    elif kind == "policy":
        policies.append(judge_task_policy(solution, answer.values, tolerance, source="their policy pi(s)"))
    elif kind == "wvf_policy":
        policies.append(judge_wvf_policy(solution, answer.values, tolerance, goals=goals))
    elif kind == "wvf":
        held = answer.values if goals is None else answer.values[:, goals, :]
        retrieved = np.argmax(task_policy_from_wvf(SimpleNamespace(q_raw=held)), axis=1)
        task_solution = solve_task(world, task, arithmetic="exact")
        policies.append(judge_task_policy(task_solution, retrieved, tolerance,
                                          source="task policy retrieved from their WVF (argmax_a max_g Q-bar)"))
        tick(f"solved and judged {task.name!r}")
        for other in other_tasks:
            inferred = zero_shot_values(world, task, other, answer.values, goals)
            other_solution = solve_task(world, other, arithmetic="exact")
            policy = judge_task_policy(other_solution, greedy(inferred), tolerance,
                                       source="greedy policy of the zero-shot Q~ (Theorem 5, proof's form)")
            table = zero_shot_table(world, task, other, answer.values) if policy.return_lost else None
            explained = policy.return_lost[:TEXT_LIMIT]
            worst = max(policy.return_lost, key=lambda e: loss_value(e["lost"]), default=None)
            explained += [] if worst is None or worst in explained else [worst]
            origins = tuple(zero_shot_origin(solution, other_solution, answer.values, goals, e["index"], table=table)
                            for e in explained)
            zero_shot.append(ZeroShot(
                other.name,
                compare_values(world, "q", inferred, other_solution.q, tolerance,
                               optimal=other_solution.optimal_action_mask),
                policy, origins,
            ))
            tick(f"zero-shot {other.name!r}")
    else:
        tick(f"solved and judged {task.name!r}")
    return Judgement(world.name, task.name, kind, answer.path, tolerance, penalty, values, policies, zero_shot,
                     penalty_bound, penalty_source if penalty is not None else None, tuple(warnings), subset)


# ====================================================================== reports
def _num(x):
    """JSON-able exact number: an int, a rational string, a float, or "inf" / "-inf"."""
    if isinstance(x, Fraction):
        return x.numerator if x.denominator == 1 else str(x)
    if isinstance(x, (np.integer, int)):
        return int(x)
    x = float(x)
    return x if math.isfinite(x) else ("inf" if x > 0 else "-inf")


def _label_json(label):
    if isinstance(label, tuple):
        return [_label_json(x) for x in label]
    if isinstance(label, (np.bool_, bool)):
        return bool(label)
    if isinstance(label, np.integer):
        return int(label)
    return label


def judgement_to_dict(j: Judgement) -> dict:
    """The JSON report (``--format json``)."""
    def value_dict(v: ValueComparison | None):
        if v is None:
            return None
        return {"kind": v.kind, "compared": v.compared, "beyond_tolerance": v.beyond, "max_abs_error": v.max_error,
                "mean_abs_error": v.mean_error, "worst": v.worst, "by_kind_of_entry": list(v.breakdown),
                "beyond_listed": list(v.beyond_entries), "beyond_listed_cap": BEYOND_LIMIT,
                "left_out": list(v.left_out), "note": v.note,
                "cause": v.cause,
                "ok": v.ok}

    def policy_dict(p: PolicyJudgement):
        return {"task": p.task, "source": p.source, "live_starts": p.starts, "not_optimal": p.not_optimal,
                "return_lost": p.return_lost, "ok": p.ok}

    return {
        "format": "golemm-verify/compare-report",
        "version": 1,
        "world": j.world,
        "task": j.task,
        "kind": j.kind,
        "answer": j.answer,
        "penalty": None if j.penalty is None else _num(j.penalty),
        "penalty_bound": None if j.penalty_bound is None else _num(j.penalty_bound),
        "penalty_source": j.penalty_source,
        "warnings": list(j.warnings),
        "goal_subset": None if j.goal_subset is None else {k: v for k, v in j.goal_subset.items() if k != "warning"},
        "tolerance": {"atol": float(j.tolerance.atol), "rtol": float(j.tolerance.rtol), "exact": j.tolerance.exact},
        "values": value_dict(j.values),
        "policies": [policy_dict(p) for p in j.policies],
        "zero_shot": [{"task": z.task, "values": value_dict(z.values), "policy": policy_dict(z.policy),
                       "origins": list(z.origins), "ok": z.ok} for z in j.zero_shot],
        "verdicts": [v.to_dict() for v in j.verdicts()],
        "tally": j.tally(),
        "verdict": "pass" if j.ok else "fail",
    }


def dumps_judgement(j: Judgement) -> str:
    return json.dumps(judgement_to_dict(j), indent=2, ensure_ascii=False) + "\n"


def _entry_text(entry: dict, axes: tuple[str, ...]) -> str:
    return ", ".join(f"{ax}={_show(entry[ax])}" for ax in axes if ax in entry)


def _show(label) -> str:
    """A label (a JSON-ready list, or a tuple) in the documented JSON form, as every message writes it."""
    return show_label(label)


def _values_text(v: ValueComparison, task: str, indent: str = "  ", *, head: bool = True) -> list[str]:
    lines = [f"{indent}{_value_verdict(task, v).text()}"] if head else []
    if v.left_out:
        parts = "; ".join(f"{e['entries']} entries of {e['what']}" for e in v.left_out)
        lines.append(f"{indent}  judged: the {v.compared} entries the answer gives; not judged: {parts}")
    if v.compared and v.max_error == 0:
        lines.append(f"{indent}  max |error| 0")
    elif v.compared:
        w = v.worst
        lines.append(f"{indent}  max |error| {v.max_error:.6g} at {_entry_text(w, KINDS[v.kind])} "
                     f"(theirs {w['theirs']}, exact {w['exact']})")
        lines.append(f"{indent}  mean |error| {v.mean_error:.6g}")
    if not v.ok:
        lines += _breakdown_text(v.breakdown, indent + "  ")
    if v.note:
        lines.append(f"{indent}  note: {v.note}")
    return lines


def _breakdown_text(rows, indent: str) -> list[str]:
    """The breakdown table, its columns aligned to the longest kind of entry."""
    rows = [r for r in rows if r["count"]]
    if not rows:
        return []
    width = max(len(r["kind"]) for r in rows)
    header = ("kind of entry", "count", "beyond", "max |error|", "mean |error|")
    cells = [(r["kind"], str(r["count"]), str(r["beyond_tolerance"]), f"{r['max_abs_error']:.4g}",
              f"{r['mean_abs_error']:.4g}") for r in rows]
    widths = [max(width, len(header[0]))] + [max(len(header[k]), *(len(c[k]) for c in cells)) for k in range(1, 5)]
    out = []
    for row in [header, *cells]:
        out.append(indent + "  ".join([row[0].ljust(widths[0])] + [row[k].rjust(widths[k]) for k in range(1, 5)]))
    return out


def _policy_text(p: PolicyJudgement, part: str, indent: str = "  ", *, head: bool = True) -> list[str]:
    verdict = PartVerdict(p.task, part, p.ok, len(p.return_lost), p.starts)
    lines = [f"{indent}{verdict.text()}: {p.source}, task {p.task!r}; {len(p.not_optimal)} of {p.starts} live "
             "starts take a non-optimal action"] if head else \
        [f"{indent}  {p.source}; {len(p.not_optimal)} of {p.starts} live starts take a non-optimal action"]
    for e in p.not_optimal[:TEXT_LIMIT]:
        lines.append(f"{indent}  {_entry_text(e, ('s', 'g'))}: their action {_show(e['action'])} loses "
                     f"{e['one_step_loss']} at once; optimal {', '.join(_show(a) for a in e['optimal_actions'])}")
    if len(p.not_optimal) > TEXT_LIMIT:
        lines.append(f"{indent}  ... {len(p.not_optimal) - TEXT_LIMIT} more (--format json lists all)")
    for e in p.return_lost[:TEXT_LIMIT]:
        lines.append(f"{indent}  from {_entry_text(e, ('s', 'g'))}: return {e['v_pi']} instead of {e['v_star']} "
                     f"(lost {e['lost']})")
    if len(p.return_lost) > TEXT_LIMIT:
        lines.append(f"{indent}  ... {len(p.return_lost) - TEXT_LIMIT} more starts lose return")
    return lines


def _subset_text(subset: dict) -> list[str]:
    left = len(subset["left_out"])
    lines = [f"goals      a subset: {subset['given']} of {subset['of']} joint goals (index map); values are judged "
             f"on it, retrieval and zero-shot inference take the maximum over it"]
    counts = ", ".join(f"{len(found)} under the {reading!r} reading" for reading, found in
                       subset["reachable_left_out"].items())
    lines.append(f"           of the {left} left out, reachable where no kept goal stands in for it: {counts}")
    return lines


def describe_origin(origin: dict) -> str:
    """One line naming the entries of their WVF a failing zero-shot start came from."""
    if origin["s"] is None:
        return f"start s={_show(origin['start'])}: no non-optimal action on the inferred rollout"
    mine, best = origin["their_action"], origin["optimal_action"]
    return (f"start s={_show(origin['start'])}: at s={_show(origin['s'])} the inferred policy takes "
            f"a={_show(mine['a'])} (Q~ = {mine['inferred']}, won by g={_show(mine['g'])}: their Q-bar_M1 "
            f"{mine['theirs']}, exact {mine['exact']}) over the optimal a={_show(best['a'])} (Q~ = {best['inferred']}, "
            f"from g={_show(best['g'])}: their Q-bar_M1 {best['theirs']}, exact {best['exact']})")


#: Longest world name the text report prints whole; longer ones are abbreviated (the JSON report has it whole).
WORLD_NAME_LIMIT = 100


def abbreviate(name: str, limit: int = WORLD_NAME_LIMIT) -> str:
    """``name`` itself, or with every long bracketed list shortened to its item count, then cut to ``limit``.

    ``grid(11x11, n=1, goals=[(1, 1), (9, 9)], walls=[(0, 5), ...])`` keeps its goals and becomes
    ``grid(11x11, n=1, goals=[(1, 1), (9, 9)], walls=[65 items])``.
    """
    if len(name) <= limit:
        return name
    out, k = [], 0
    while k < len(name):
        if name[k] == "[":
            depth, end, items = 0, k, 1
            for end in range(k, len(name)):
                depth += {"[": 1, "(": 1, "]": -1, ")": -1}.get(name[end], 0)
                items += name[end] == "," and depth == 1
                if depth == 0:
                    break
            group = name[k:end + 1]
            out.append(group if len(group) <= 40 else f"[{items} items]")
            k = end + 1
        else:
            out.append(name[k])
            k += 1
    short = "".join(out)
    return short if len(short) <= limit else short[:limit - 3] + "..."


def render_text(j: Judgement) -> str:
    """The readable report (default of ``golemm-verify compare``)."""
    world = abbreviate(j.world)
    world += "" if world == j.world else " (abbreviated; --format json has the world's full name)"
    lines = [f"golemm-verify compare: {j.answer}", f"world      {world}",
             f"task       {j.task!r} (answer kind {j.kind!r}"
             + (f", penalty R~_min = {j.penalty})" if j.penalty is not None else ")"),
             f"tolerance  {j.tolerance.describe()}"]
    if j.penalty is not None:
        bound = "" if j.penalty == j.penalty_bound else f"; Definition 1's bound {j.penalty_bound}"
        lines.append(f"penalty    R~_min = {j.penalty} ({j.penalty_source or 'given'}){bound}")
    if j.goal_subset is not None:
        lines += _subset_text(j.goal_subset)
    lines += [f"warning: {w}" for w in j.warnings] + [""]
    if j.values is not None:
        lines += _values_text(j.values, j.task)
    for p in j.policies:
        lines += _policy_text(p, "policy")
    if j.zero_shot:
        lines.append("  zero-shot inference (Theorem 5 as its proof uses it: "
                     "+ (R_hat_M2 - R_hat_M1) 1[s^i not in G^i])")
        for z in j.zero_shot:
            policy = PartVerdict(z.task, "zero-shot policy", z.policy.ok, len(z.policy.return_lost), z.policy.starts)
            lines.append(f"    task {z.task!r}: {_value_verdict(z.task, z.values).text()}; {policy.text()}")
            lines += _values_text(z.values, z.task, indent="      ", head=False)
            lines += _policy_text(z.policy, "zero-shot policy", indent="      ", head=False)
            lines += [f"        came from: {describe_origin(o)}" for o in z.origins]
    tally = [t["text"] for t in j.tally().values()]
    lines += ["", f"verdicts   {'; '.join(tally)}", f"verdict: {'PASS' if j.ok else 'FAIL'}"]
    return "\n".join(lines) + "\n"


__all__ = [
    "POLICY_KINDS",
    "PARTS",
    "Judgement",
    "PartVerdict",
    "PolicyJudgement",
    "Tolerance",
    "ValueComparison",
    "ZeroShot",
    "CAUSES",
    "abbreviate",
    "compare_values",
    "diagnose",
    "dumps_judgement",
    "evaluate_task_policy",
    "exact_table",
    "given_entries",
    "greedy",
    "judge",
    "judge_task_policy",
    "judge_wvf_policy",
    "judgement_to_dict",
    "part_tally",
    "render_text",
    "zero_shot_values",
]
