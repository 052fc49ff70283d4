"""Checks of Section 3.2: Lemma 1 / Lemma 7, Theorems 3, 4 and 5 in every printed version.

Notation: ``I~ = {i : s^i not in G^i}``; the indicator ``1[s^i not in G^i]`` is
evaluated at ``s`` as printed, or at ``s' = P(s, a)`` in the ``-at-next``
readings.  ``G_R(s, a)`` is computed by :func:`golemm_verify.core.reachability.reachable_joint_goals`
under the reading named in the claim id.  The building blocks (indicator, shift
table, corrected table) are :mod:`golemm_verify.core.inference`'s; the proof form of
Theorem 5 is its :func:`~golemm_verify.core.inference.zero_shot_table` itself.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..core.arithmetic import add_exact, exact_max, exact_numerators, masked_extreme, to_fraction_array
from ..core.inference import goal_reward_shift, indicator, reward_shift, shifted_table, zero_shot_table
from ..core.reachability import JOINT
from ..core.rewards import goal_reward_matrix
from ..core.world import Task
from .base import Context, Verdict, compare_arrays

NEG_INF = float("-inf")


def masked_max(values: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """``max_g values[s, g, a]`` over ``mask[s, a, g]``; minus infinity where the mask is empty.

    Fractions are compared as integer numerators over one denominator (the same maxima).
    """
    scaled = exact_numerators(values)
    if scaled is None:
        return masked_extreme(values, mask.transpose(0, 2, 1), axis=1, largest=True)
    return masked_max_scaled(*scaled, mask)


def masked_max_scaled(numerators: np.ndarray, den: int, mask: np.ndarray) -> np.ndarray:
    """:func:`masked_max` of the Fractions ``numerators / den`` (integers), as Fractions."""
    mask = mask.transpose(0, 2, 1)
    if numerators.dtype.kind in "iu":
        numerators = numerators.astype(np.int64)  # a compact dtype would wrap below its least entry
    numerators = np.broadcast_to(numerators, mask.shape)
    low = min(numerators.min(), 0) - 1  # below every entry: stands for an empty mask
    best = to_fraction_array(np.where(mask, numerators, low).max(axis=1), den)
    best[~mask.any(axis=1)] = NEG_INF
    return best


# ---------------------------------------------------------------------- Lemma 1 / Lemma 7
def make_lemma1(claim_id: str, reading: str):
    def check(ctx: Context) -> Verdict:
        """``Q*_M(s, a) = max_{g in G_R(s, a)} Q-bar*_M(s, g, a)``."""
        right = _once(ctx, ("best reachable", reading), ("wvf", f"reachable:{reading}"),
                      lambda: _best_reachable(ctx.wvf, ctx.reachable(reading)))
        return compare_arrays(
            claim_id, ctx, ctx.task_solution.q, right,
            left_name="Q*_M(s, a)", right_name=f"max over G_R({reading}) of Q-bar*_M(s, g, a)",
            axes=("s", "a"),
        )

    check.__doc__ = f"Lemma 1/7 with reachability read as {reading!r}."
    return check


def _best_reachable(wvf, reach: np.ndarray) -> np.ndarray:
    """``max_{g in G_R(s, a)} Q-bar*(s, g, a)``: on the solution's numerators in exact arithmetic."""
    if wvf.arithmetic == "exact":
        return masked_max_scaled(wvf.q_raw, wvf.denominator, reach)
    return masked_max(wvf.q, reach)


def make_separation(claim_id: str, reading: str, *, shifted: bool, strict: bool = True):
    """Proof of Lemma 7 (``shifted=False``) / Theorem 5 (``shifted=True``): reachable goals beat unreachable ones.

    For every live ``s``, ``a``, every ``g_r in G_R(s, a)`` and ``g_u not in G_R(s, a)``:
    ``Q(s, g_u, a) < Q(s, g_r, a)`` where ``Q`` is ``Q-bar*_M1`` (Lemma 7) or the
    inferred ``Q~_M2 = Q-bar*_M1 + sum_i (R_hat_M2 - R_hat_M1)(g^i) 1[s^i not in G^i]`` (Theorem 5).
    ``strict=False`` checks ``<=``, all that the maximum over ``G`` needs.
    """

    def check(ctx: Context) -> Verdict:
        q = inferred_wvf(ctx, sign=+1, at="s", live=True) if shifted else ctx.wvf.q
        reach = ctx.reachable(reading).transpose(0, 2, 1)  # (S, G, A)
        live = ~ctx.world.all_terminated
        worst_reachable = masked_extreme(q, reach, axis=1, largest=False)  # (S, A)
        best_unreachable = masked_extreme(q, ~reach, axis=1, largest=True)
        both = reach.any(axis=1) & (~reach).any(axis=1) & live[:, None]
        verdict = compare_arrays(
            claim_id, ctx, best_unreachable, worst_reachable,
            left_name="max_{g_u not in G_R} Q(s, g_u, a)",
            right_name="min_{g_r in G_R} Q(s, g_r, a)",
            axes=("s", "a"), mask=both, relation="<" if strict else "<=",
        )
        if verdict.witness is None:
            return verdict
        s, a = verdict.witness.indices["s"], verdict.witness.indices["a"]
        g_r = int(np.argmin(np.where(reach[s, :, a], q[s, :, a], float("inf"))))
        g_u = int(np.argmax(np.where(~reach[s, :, a], q[s, :, a], NEG_INF)))
        detail = (
            f"g_r = {ctx.world.joint_goal_label(g_r)} (reachable), "
            f"g_u = {ctx.world.joint_goal_label(g_u)} (unreachable)"
        )
        return dataclasses.replace(verdict, witness=dataclasses.replace(verdict.witness, detail=detail))

    return check


# ---------------------------------------------------------------------- Theorems 3 and 4
def make_decomposition(claim_id: str, reading: str | None, *, at: str, relative_to: str):
    """Theorem 3 (``relative_to="background"``) or Theorem 4 (``"task"``) on ``G_R`` (``reading``) or all of ``G``.

    Theorem 3: ``Q-bar*_M = Q-bar*_MB + sum_i R_hat_M^i(g^i) 1[s^i not in G^i]``.
    Theorem 4: ``Q-bar*_M2 = Q-bar*_M1 + sum_i (R_hat_M2^i - R_hat_M1^i)(g^i) 1[s^i not in G^i]``.
    """

    def check(ctx: Context) -> Verdict:
        if relative_to == "background":
            target = ctx.wvf.q
            left_name, right_name = "Q-bar*_M(s, g, a)", "Q-bar*_MB(s, g, a) + sum_i R_hat_M^i(g^i) 1[...]"
        else:
            target = ctx.other_wvf.q
            left_name = "Q-bar*_M2(s, g, a)"
            right_name = "Q-bar*_M1(s, g, a) + sum_i (R_hat_M2^i - R_hat_M1^i)(g^i) 1[...]"
        right = _once(ctx, ("decomposition", at, relative_to), ("wvf", "background_wvf"),
                      lambda: decomposed(ctx, at=at, relative_to=relative_to))
        mask = None if reading is None else ctx.reachable(reading).transpose(0, 2, 1)
        return compare_arrays(
            claim_id, ctx, target, right, left_name=left_name, right_name=right_name,
            axes=("s", "g", "a"), mask=mask,
        )

    return check


def decomposed(ctx: Context, *, at: str, relative_to: str) -> np.ndarray:
    """The right-hand side of Theorem 3 (``relative_to="background"``) or 4 (``"task"``), (S, G, A)."""
    ind = indicator(ctx.world, at=at, live=True)
    if relative_to == "background":
        base, coeff = ctx.background_wvf, goal_reward_matrix(ctx.world, ctx.task)
    else:
        base, coeff = ctx.wvf, goal_reward_shift(ctx.world, ctx.task, ctx.other_task)
    return _plus_shift(base, coeff, ind)


def _plus_shift(solution, coeff: np.ndarray, ind: np.ndarray) -> np.ndarray:
    """``solution.q + reward_shift(coeff, ind)``: on the solution's numerators in exact arithmetic."""
    if solution.arithmetic == "exact":
        return shifted_table(solution.q_raw, solution.denominator, coeff, ind)
    return add_exact(solution.q, reward_shift(coeff, ind))


# ---------------------------------------------------------------------- Theorem 5
def inferred_wvf(ctx: Context, *, sign: int, at: str, live: bool) -> np.ndarray:
    """``Q-bar*_M1(s, g, a) + sum_i sign (R_hat_M2^i - R_hat_M1^i)(g^i) 1[...]`` (S, G, A), Theorem 5's variants.

    The proof form (``sign=+1, at="s", live=True``) is :func:`golemm_verify.core.inference.zero_shot_table`
    itself; the printed variants are built from the same pieces (shift table, indicator, correction).
    """
    def compute():
        if (sign, at, live) == (+1, "s", True):
            return zero_shot_table(ctx.world, ctx.task, ctx.other_task, ctx.wvf.q)
        coeff = goal_reward_shift(ctx.world, ctx.task, ctx.other_task)
        if sign < 0:
            coeff = -coeff
        return _plus_shift(ctx.wvf, coeff, indicator(ctx.world, at=at, live=live))

    return _once(ctx, ("inferred wvf", sign, at, live), ("wvf",), compute)


def _once(ctx: Context, key: tuple, reads: tuple[str, ...], compute):
    """``compute()`` once per world for the context's tasks and penalty (:meth:`Context.memo`), unless one of
    the pieces it ``reads`` is replaced in the context (a planted bug): then every time."""
    if any(name in ctx.overrides for name in reads):
        return compute()
    return ctx.memo((*key, ctx.task, ctx.other_task, ctx.penalty, ctx.arithmetic), compute)


def make_zero_shot(claim_id: str, *, sign: int, live: bool, reading: str | None, printed: str):
    """``Q*_M2(s, a) = max_{g in G or G_R} {Q-bar*_M1(s, g, a) + sum_i c_i(g^i) 1[...]}``.

    ``sign=+1``: ``c = R_hat_M2 - R_hat_M1``; ``sign=-1``: ``c = R_hat_M1 - R_hat_M2``.
    ``live=True``: indicator ``1[s^i not in G^i]``; ``live=False``: ``1[s^i in G^i]``.
    """

    def check(ctx: Context) -> Verdict:
        inferred = inferred_wvf(ctx, sign=sign, at="s", live=live)
        if reading is None:
            right = exact_max(inferred, axis=1)
        else:
            right = masked_max(inferred, ctx.reachable(reading))
        return compare_arrays(
            claim_id, ctx, ctx.other_task_solution.q, right,
            left_name="Q*_M2(s, a)", right_name=printed, axes=("s", "a"),
        )

    return check


# ---------------------------------------------------------------------- planted bugs
def flip_goal_rewards(ctx: Context) -> Context:
    """Planted bug: the *task's* WVF replaced by the WVF of the other task (wrong goal rewards)."""
    flipped = Task(tuple(tuple(-r for r in row) for row in ctx.task.goal_reward), name="flipped")
    from ..core.solve import solve_wvf
    from .base import CLAIM_METHOD

    wrong = solve_wvf(ctx.world, flipped, ctx.penalty, arithmetic=ctx.arithmetic, method=CLAIM_METHOD)
    return ctx.with_override(wvf=dataclasses.replace(wrong, task=ctx.task))


def perturb_reachable_entry(ctx: Context) -> Context:
    """Planted bug: lower ``Q-bar*_M1`` by 1 on every reachable goal of the first live state."""
    wvf = ctx.wvf
    q_raw = wvf.q_raw.copy()
    live = np.flatnonzero(~ctx.world.all_terminated)
    s = int(live[0])
    reach = ctx.reachable(JOINT)[s].T  # (G, A)
    q_raw[s][reach] -= wvf.denominator
    return ctx.with_override(wvf=dataclasses.replace(wvf, q_raw=q_raw))
