"""Records shared by every claim: the evidence a check reads, its verdict, the claim itself.

A *claim* is one formal statement of the paper in one printed version and one
reading.  Its check is a pure function ``Context -> Verdict`` that returns a
violation rather than raising it.  A :class:`Context` holds one instance (a
world and two tasks) and computes, lazily, everything a check may read: reward
bounds, ``D``, the penalty, optimal values, world value functions and
reachable joint goals.  A planted bug is a context with one of those pieces
replaced (``overrides``), so that every check can be shown to reject it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from functools import cached_property
from typing import Any

import numpy as np

from ..core.arithmetic import as_fraction
from ..core.diameter import (
    LONGEST_PROPER_PATH,
    STATE_COUNT,
    diameter,
)
from ..core.errors import WorldTooLargeError
from ..core.reachability import JOINT, reachable_joint_goals
from ..core.rewards import penalty_bound
from ..core.solve import TaskSolution, WVFSolution, solve_task, solve_wvf
from ..core.world import RewardBounds, Task, World

#: The claims' solver: the plain reference.  Their worlds are tiny (tens of joint states) and solved thousands
#: of times, where the layered solver's per-call overhead makes it 2-6x slower (measured on the named
#: instances); both give identical tables (tests/test_fastsolve.py).
CLAIM_METHOD = "plain"

HOLDS = "holds"
VIOLATED = "violated"


@dataclass(frozen=True)
class Witness:
    """Where a claim fails: the location (labels), and both sides of the statement."""

    location: Mapping[str, Any]
    left_name: str
    left: str
    right_name: str
    right: str
    detail: str = ""
    indices: Mapping[str, int] = field(default_factory=dict)


@dataclass(frozen=True)
class Verdict:
    """Outcome of one check on one instance.

    ``checked`` counts the elementary comparisons made, ``margin`` is the
    smallest slack over them (negative or zero-with-inequality when violated),
    ``applicable`` is False when the instance does not meet the claim's
    assumptions (then ``holds`` is True vacuously and ``note`` says why).
    """

    claim_id: str
    holds: bool
    checked: int
    witness: Witness | None = None
    margin: Fraction | float | None = None
    arithmetic: str = "exact"
    applicable: bool = True
    note: str = ""


@dataclass(frozen=True)
class Claim:
    """One checkable statement of the paper (one printed version, one reading)."""

    id: str
    title: str
    location: str
    wording: str
    formal: str
    assumptions: tuple[str, ...]
    reading: str
    check: Callable[[Context], Verdict]
    plant_bug: Callable[[Context], Context]
    expected: str = HOLDS
    family: str = ""
    instance_kind: str = "general"
    finding: str = ""
    needs_penalty: bool = True


@dataclass(frozen=True, eq=False)
class Context:
    """Evidence about one instance ``(world, task M1, other task M2)``; computed on first use.

    ``d_reading`` picks the reading of ``D`` used for the penalty at the bound
    (Definition 1); ``penalty`` overrides the penalty; ``bounds_from`` says whose
    rewards ``R_min`` / ``R_max`` must bound: ``"both"`` tasks (the paper's
    requirement for tasks used together) or only the learnt ``"task"``.
    """

    world: World
    task: Task
    other_task: Task
    d_reading: str = LONGEST_PROPER_PATH
    penalty_override: Fraction | None = None
    bounds_from: str = "both"
    arithmetic: str = "exact"
    overrides: Mapping[str, Any] = field(default_factory=dict)
    shared: dict = field(default_factory=dict, repr=False)

    def replace(self, **changes) -> Context:
        return dataclasses.replace(self, **changes)

    def with_override(self, **pieces) -> Context:
        return dataclasses.replace(self, overrides={**self.overrides, **pieces})

    def _get(self, name: str, compute: Callable[[], Any]) -> Any:
        return self.overrides[name] if name in self.overrides else compute()

    def memo(self, key: tuple, compute: Callable[[], Any]) -> Any:
        """``compute()``, done once for every context sharing this one's ``shared`` dict: the contexts made
        from it (:meth:`replace`, :meth:`with_override`) and those given the same dict (the claims checked on
        one world).  ``key`` must name everything the result depends on besides the world (the world is
        added to it); pieces replaced through ``overrides`` never go through here.
        """
        key = (self.world, *key)
        if key not in self.shared:
            self.shared[key] = compute()
        return self.shared[key]

    # ---------------------------------------------------------------- bounds and penalty
    @cached_property
    def bounds(self) -> RewardBounds:
        tasks = (self.task, self.other_task) if self.bounds_from == "both" else (self.task,)
        return self._get("bounds", lambda: self.memo(("bounds", tasks), lambda: RewardBounds.of(self.world, *tasks)))

    @cached_property
    def d_and_reading(self) -> tuple[int, str]:
        """``(D, reading actually used)``: exponential readings fall back to state-count."""
        def compute():
            try:
                return diameter(self.world, self.d_reading), self.d_reading
            except WorldTooLargeError:
                return diameter(self.world, STATE_COUNT), STATE_COUNT
        return self._get("d_and_reading", lambda: self.memo(("D", self.d_reading), compute))

    @property
    def d(self) -> int:
        return self.d_and_reading[0]

    @cached_property
    def penalty_at_bound(self) -> Fraction:
        """Definition 1's bound; a planted bug may replace the formula (override ``penalty_rule``)."""
        b = self.bounds
        rule = self.overrides.get("penalty_rule", penalty_bound)
        return rule(self.world.n_agents, b.r_min, b.r_max, self.d)

    @cached_property
    def penalty(self) -> Fraction:
        if self.penalty_override is not None:
            return as_fraction(self.penalty_override)
        return self.penalty_at_bound

    # ---------------------------------------------------------------- solutions
    @cached_property
    def background(self) -> Task:
        return Task.background(self.world)

    @cached_property
    def task_solution(self) -> TaskSolution:
        return self._get("task_solution", lambda: self._task_solution(self.task))

    @cached_property
    def other_task_solution(self) -> TaskSolution:
        return self._get("other_task_solution", lambda: self._task_solution(self.other_task))

    @cached_property
    def wvf(self) -> WVFSolution:
        return self._get("wvf", lambda: self._wvf(self.task))

    @cached_property
    def other_wvf(self) -> WVFSolution:
        return self._get("other_wvf", lambda: self._wvf(self.other_task))

    @cached_property
    def background_wvf(self) -> WVFSolution:
        return self._get("background_wvf", lambda: self._wvf(self.background))

    def _task_solution(self, task: Task) -> TaskSolution:
        return self.memo(("task solution", task, self.arithmetic),
                         lambda: solve_task(self.world, task, arithmetic=self.arithmetic, method=CLAIM_METHOD))

    def _wvf(self, task: Task) -> WVFSolution:
        penalty = self.penalty
        return self.memo(("wvf", task, penalty, self.arithmetic),
                         lambda: solve_wvf(self.world, task, penalty, arithmetic=self.arithmetic, method=CLAIM_METHOD))

    @cached_property
    def permutations(self):
        """Index maps of every agent permutation (:func:`golemm_verify.core.symmetry.permutation_tables`), or None."""
        from ..core.symmetry import permutation_tables

        return self.memo(("permutations",), lambda: permutation_tables(self.world))

    def reachable(self, reading: str = JOINT) -> np.ndarray:
        """(S, A, G) ``G_R(s, a)`` under ``reading``."""
        key = f"reachable:{reading}"
        if key in self.overrides:
            return self.overrides[key]
        return self.memo(("reachable", reading), lambda: reachable_joint_goals(self.world, reading))

    def run_parameters(self) -> dict[str, str]:
        d, used = self.d_and_reading
        return {
            "arithmetic": self.arithmetic,
            "D reading": used if used == self.d_reading else f"{used} (fallback from {self.d_reading})",
            "D": str(d),
            "r_min": str(self.bounds.r_min),
            "r_max": str(self.bounds.r_max),
            "bounds from": self.bounds_from,
            "penalty": str(self.penalty),
            "penalty at bound": str(self.penalty_at_bound),
        }


# ---------------------------------------------------------------------- helpers for checks
def fmt(x) -> str:
    """Exact, readable rendering of a value."""
    if isinstance(x, Fraction):
        return str(x.numerator) if x.denominator == 1 else f"{x.numerator}/{x.denominator}"
    if isinstance(x, (float, np.floating)):
        return repr(float(x))
    return str(x)


def location(world: World, s: int | None = None, g: int | None = None, a: int | None = None, **extra):
    loc: dict[str, Any] = {}
    if s is not None:
        loc["s"] = f"{world.state_label(s)} (index {s})"
    if g is not None:
        loc["g"] = f"{world.joint_goal_label(g)} (index {g})"
    if a is not None:
        loc["a"] = f"{world.action_label(a)} (index {a})"
    loc.update({k: str(v) for k, v in extra.items()})
    return loc


def compare_arrays(
    claim_id: str,
    ctx: Context,
    left: np.ndarray,
    right: np.ndarray,
    *,
    left_name: str,
    right_name: str,
    axes: tuple[str, ...],
    mask: np.ndarray | None = None,
    relation: str = "==",
    detail: str = "",
) -> Verdict:
    """Verdict of ``left (relation) right`` element-wise over ``mask``; witness = first violation.

    ``axes`` names the array axes among "s", "g", "a" so that the witness can be
    labelled.  Relations: "==", "<=", "<", ">=" (exact for Fractions; floats use
    the tolerance of :mod:`golemm_verify.core.arithmetic`).
    """
    from ..core.arithmetic import FLOAT_ATOL, FLOAT_RTOL, is_exact, order_keys

    left = np.asarray(left)
    right = np.asarray(right)
    left, right = np.broadcast_arrays(left, right)
    if mask is None:
        mask = np.ones(left.shape, dtype=bool)
    mask = np.broadcast_to(mask, left.shape)
    n_compared = int(np.count_nonzero(mask))
    if n_compared == 0:
        return Verdict(claim_id, True, 0, arithmetic=ctx.arithmetic, note="nothing to compare")
    lv = left[mask]
    rv = right[mask]
    exact = is_exact(lv) and is_exact(rv) if lv.dtype == object or rv.dtype == object else False
    order = order_keys(np.concatenate([lv, rv])) if exact else None
    if order is not None:  # only exact numbers and infinities: the same relations on integer keys
        keys, finite, den = order
        n = len(lv)
        ln, rn = keys[:n], keys[n:]
        ok = np.asarray(_RELATIONS[relation](ln, rn), dtype=bool)
        diff = None
        numbers = finite[:n] & finite[n:]  # slack only where both sides are numbers (never subtract infinities)
        d = ln[numbers] - rn[numbers]
        slack = -abs(d) if relation == "==" else (-d if relation in ("<=", "<") else d)
        margin = Fraction(int(slack.min()), den) if len(slack) else None  # rendered alike for ints (_fmt)
    elif exact:
        # Entries may be floats other than infinities: compare them directly, never subtract infinities.
        ok = np.array([_RELATIONS[relation](x, y) for x, y in zip(lv, rv, strict=True)], dtype=bool)
        diff = np.array([x - y for x, y in zip(lv, rv, strict=True) if _finite(x) and _finite(y)], dtype=object)
    else:
        lf, rf = lv.astype(np.float64), rv.astype(np.float64)
        both_infinite = np.isinf(lf) & np.isinf(rf) & (np.sign(lf) == np.sign(rf))
        with np.errstate(invalid="ignore"):
            full_diff = lf - rf
        tol = FLOAT_ATOL + FLOAT_RTOL * np.maximum(np.abs(lf), np.abs(rf))
        ok = _relation_float(np.where(both_infinite, 0.0, full_diff), np.where(both_infinite, 0.0, tol), relation)
        diff = full_diff[np.isfinite(full_diff)]
    if diff is not None:
        slack = _slack(diff, relation)
        margin = min(slack) if len(slack) else None
    if ok.all():
        return Verdict(claim_id, True, n_compared, margin=margin, arithmetic=ctx.arithmetic)
    first = int(np.argmax(~ok))
    position = np.unravel_index(int(np.flatnonzero(mask)[first]), mask.shape)  # the first violation's index
    where = dict(zip(axes, (int(x) for x in position), strict=True))
    witness = Witness(
        location=location(ctx.world, where.get("s"), where.get("g"), where.get("a")),
        left_name=left_name,
        left=fmt(lv[first]),
        right_name=right_name,
        right=fmt(rv[first]),
        detail=detail or f"expected {left_name} {relation} {right_name}",
        indices=where,
    )
    return Verdict(
        claim_id, False, n_compared, witness=witness, margin=margin, arithmetic=ctx.arithmetic
    )


_RELATIONS = {
    "==": lambda x, y: x == y,
    "<=": lambda x, y: x <= y,
    "<": lambda x, y: x < y,
    ">=": lambda x, y: x >= y,
    ">": lambda x, y: x > y,
}


def _finite(x) -> bool:
    return not (isinstance(x, float) and not np.isfinite(x))


def _relation_float(diff: np.ndarray, tol: np.ndarray, relation: str) -> np.ndarray:
    if relation == "==":
        return np.abs(diff) <= tol
    if relation == "<=":
        return diff <= tol
    if relation == "<":
        return diff < 0
    if relation == ">=":
        return diff >= -tol
    if relation == ">":
        return diff > 0
    raise ValueError(relation)


def _slack(diff: np.ndarray, relation: str) -> list:
    if relation == "==":
        return [-abs(d) for d in diff]
    if relation in ("<=", "<"):
        return [-d for d in diff]
    return list(diff)


def not_applicable(claim_id: str, ctx: Context, why: str) -> Verdict:
    return Verdict(claim_id, True, 0, arithmetic=ctx.arithmetic, applicable=False, note=why)
