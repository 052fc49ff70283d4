"""Checks of the appendix's supporting lemmas (A.1.2): Lemmas 2-6, and the role of D and the penalty.

Per-agent quantities are taken along optimal joint world policies.  Where
several optimal policies exist, the bounds of Lemmas 5-6 are checked for every
one of them (minimum and maximum over tie-breaks, by dynamic programming over
the acyclic graph of optimal actions).
"""

from __future__ import annotations

import dataclasses
from fractions import Fraction

import numpy as np

from ..diameter import d_optimal_episode
from ..policies import rollout_wvf
from ..rewards import agent_reward_contributions, scale_for
from .base import Context, Verdict, Witness, compare_arrays, fmt, location


def _agent_rewards(ctx: Context) -> tuple[list[np.ndarray], int]:
    """Per-agent scaled ``R-bar^i`` as (S, G, A) arrays and their denominator."""
    if "agent_rewards" in ctx.overrides:
        return ctx.overrides["agent_rewards"]
    world = ctx.world
    den = scale_for(world, ctx.penalty, *ctx.task.all_rewards())
    parts = agent_reward_contributions(world, ctx.task, ctx.penalty, den)
    out = []
    for i, part in enumerate(parts):
        out.append(part[:, :, world.joint_goals[:, i]].transpose(0, 2, 1))  # (S, G, A)
    return out, den


# ---------------------------------------------------------------------- Lemmas 2-4 along rollouts
def check_lemmas_2_to_4(ctx: Context, claim_id: str, part: str) -> Verdict:
    """Lemma 2 (i), Lemma 3 (i) or Lemma 4 (i) along the greedy optimal rollout from every (s, g).

    Lemma 2 (i): ``V-bar(s, g) = sum_i V-bar^i(s, g)``.  Lemma 3 (i): agents
    terminated in ``s`` contribute 0.  Lemma 4 (i): a live agent's return is its
    pre-termination sum plus ``R_hat(g^i)`` if it ends at ``g^i`` and ``R~_min`` otherwise.
    """
    world, wvf = ctx.world, ctx.wvf
    parts, den = _agent_rewards(ctx)
    v = wvf.v
    checked = 0
    for s in range(world.n_states):
        for g in range(world.n_joint_goals):
            traj = rollout_wvf(wvf, s, g)
            returns = [
                sum((Fraction(int(parts[i][st, g, a]), den) for st, a in zip(traj.states, traj.actions,
                                                                               strict=False)), Fraction(0))
                for i in range(world.n_agents)
            ]
            checked += 1
            if part == "2":
                left, right = sum(returns, Fraction(0)), v[s, g]
                if left != right:
                    return _fail(claim_id, ctx, s, g, "sum_i V-bar^i(s, g)", left, "V-bar*(s, g)", right)
            elif part == "3":
                for i in np.flatnonzero(world.terminated[s]):
                    if returns[i] != 0:
                        return _fail(claim_id, ctx, s, g, f"V-bar^{i}(s, g) of terminated agent {i}",
                                     returns[i], "0", 0)
            else:
                for i in np.flatnonzero(~world.terminated[s]):
                    t_i = traj.termination_step[i]
                    pre = sum((Fraction(int(parts[i][traj.states[t], g, traj.actions[t]]), den)
                               for t in range(t_i)), Fraction(0))
                    k = int(world.joint_goals[g, i])
                    assigned = world.local_states[i][world.goals[i][k]]
                    terminal = ctx.task.goal_reward[i][k] if traj.final_goal[i] == assigned else ctx.penalty
                    if returns[i] != pre + terminal:
                        return _fail(claim_id, ctx, s, g, f"V-bar^{i}(s, g)", returns[i],
                                     "pre-termination sum + P R_hat(g^i) + (1 - P) R~_min", pre + terminal)
    return Verdict(claim_id, True, checked, arithmetic="exact")


def _fail(claim_id, ctx, s, g, left_name, left, right_name, right) -> Verdict:
    return Verdict(
        claim_id, False, 1, arithmetic="exact",
        witness=Witness(location(ctx.world, s=s, g=g), left_name, fmt(left), right_name, fmt(right)),
    )


# ---------------------------------------------------------------------- per-agent DP over optimal policies
def pre_termination_range(ctx: Context, i: int) -> tuple[np.ndarray, np.ndarray]:
    """(S, G, A) min and max over optimal continuations of ``sum_{t=0}^{T^i - 1} R-bar^i`` after (s, a).

    The first action is ``a``; the optimal joint world policy follows.  Zero when
    agent ``i`` has terminated in ``s`` (``T^i < 0``) or terminates on ``(s, a)`` (``T^i = 0``).
    """
    world, wvf = ctx.world, ctx.wvf
    parts, den = _agent_rewards(ctx)
    r = parts[i]  # (S, G, A) scaled
    optimal = wvf.q_raw == wvf.v_raw[:, :, None]
    live_i = ~world.terminated[:, i]
    stops = (~live_i)[:, None] | (world.terminates_at[:, :, i] >= 0)  # (S, A): T^i <= 0 after a
    r = np.asarray(r, dtype=np.int64)
    big = np.int64(2**62)
    lo = np.zeros((world.n_states, world.n_joint_goals), dtype=np.int64)
    hi = np.zeros_like(lo)
    stop = np.broadcast_to(stops[:, None, :], r.shape)

    def after(first_lo, first_hi):
        succ_lo = first_lo[world.next_state].transpose(0, 2, 1)  # (S, G, A)
        succ_hi = first_hi[world.next_state].transpose(0, 2, 1)
        return np.where(stop, 0, r + succ_lo), np.where(stop, 0, r + succ_hi)

    for _ in range(world.n_states + 1):
        q_lo, q_hi = after(lo, hi)
        new_lo = np.where(optimal, q_lo, big).min(axis=2)
        new_hi = np.where(optimal, q_hi, -big).max(axis=2)
        new_lo[world.all_terminated] = 0
        new_hi[world.all_terminated] = 0
        if (new_lo == lo).all() and (new_hi == hi).all():
            break
        lo, hi = new_lo, new_hi
    q_lo, q_hi = after(lo, hi)
    as_frac = np.vectorize(lambda x: Fraction(int(x), den), otypes=[object])
    return as_frac(q_lo), as_frac(q_hi)


def make_lemma6(claim_id: str, *, steps: int, first_action: str):
    """Lemma 6 with ``D + steps`` in place of ``D - 1`` (printed: ``steps=-1``).

    ``R_min (D + steps) <= E[sum_{t=0}^{T^i-1} R-bar^i] <= R_max (D + steps)`` with
    ``s_0 = s``, ``a_0 = a`` for every ``a`` (``first_action="any"``, as printed) or
    only optimal ``a`` (``"optimal"``).
    """

    def check(ctx: Context) -> Verdict:
        d = ctx.d
        lower = ctx.bounds.r_min * (d + steps)
        upper = ctx.bounds.r_max * (d + steps)
        mask = _first_action_mask(ctx, first_action)
        checked = 0
        for i in range(ctx.world.n_agents):
            lo, hi = pre_termination_range(ctx, i)
            for side, values, bound, rel in (("min", lo, lower, ">="), ("max", hi, upper, "<=")):
                verdict = compare_arrays(
                    claim_id, ctx, values, np.full(values.shape, bound, dtype=object),
                    left_name=f"sum_(t<T^{i}) R-bar^{i} ({side} over optimal continuations)",
                    right_name=f"R_{side} (D {steps:+d}) with D = {d}",
                    axes=("s", "g", "a"), relation=rel, mask=mask,
                )
                checked += verdict.checked
                if not verdict.holds:
                    return dataclasses.replace(verdict, checked=checked)
        return Verdict(claim_id, True, checked, arithmetic="exact")

    return check


def _first_action_mask(ctx: Context, first_action: str) -> np.ndarray | None:
    if first_action == "any":
        return None
    return ctx.wvf.q_raw == ctx.wvf.v_raw[:, :, None]


def make_lemma5(claim_id: str, *, steps: int, first_action: str):
    """Lemma 5 with ``D + steps`` in place of ``D`` (printed: ``steps=0``), for every or only optimal ``a``.

    ``m R_min (D + steps) <= Q-bar*(s, g, a) <= m R_max (D + steps)`` for ``g in G_R(s, a)``, ``m = |I~(s)|``.
    """

    def check(ctx: Context) -> Verdict:
        world = ctx.world
        m = (~world.terminated).sum(axis=1)  # (S,)
        horizon = ctx.d + steps
        q = ctx.wvf.q
        mask = ctx.reachable().transpose(0, 2, 1)
        optimal = _first_action_mask(ctx, first_action)
        if optimal is not None:
            mask = mask & optimal
        lower = np.array([int(x) * ctx.bounds.r_min * horizon for x in m], dtype=object)[:, None, None]
        upper = np.array([int(x) * ctx.bounds.r_max * horizon for x in m], dtype=object)[:, None, None]
        label = f"D {steps:+d}" if steps else "D"
        low = compare_arrays(claim_id, ctx, q, lower, left_name="Q-bar*(s, g, a)",
                             right_name=f"m R_min ({label}) with D = {ctx.d}", axes=("s", "g", "a"), mask=mask,
                             relation=">=")
        if not low.holds:
            return low
        high = compare_arrays(claim_id, ctx, q, upper, left_name="Q-bar*(s, g, a)",
                              right_name=f"m R_max ({label}) with D = {ctx.d}", axes=("s", "g", "a"), mask=mask,
                              relation="<=")
        return dataclasses.replace(high, checked=low.checked + high.checked)

    return check


# ---------------------------------------------------------------------- D readings and the penalty bound
def make_bound_suffices(claim_id: str, d_reading: str, checks):
    """With the penalty at the bound computed with ``D`` read as ``d_reading``, the claims that need it hold.

    ``checks`` are the check functions of the penalty-dependent claims (mastery,
    Lemma 1/7's separation, Theorem 5).  ``"optimal-episode"`` first solves at
    the state-count bound, reads the longest optimal episode, then re-solves.
    """

    def check(ctx: Context) -> Verdict:
        if d_reading == "optimal-episode":
            first = ctx.replace(d_reading="state-count", penalty_override=None)
            trial = first.with_override(d_and_reading=(d_optimal_episode(first.wvf), "optimal-episode"))
        else:
            trial = ctx.replace(d_reading=d_reading)
        checked = 0
        for sub in checks:
            verdict = sub(trial)
            checked += verdict.checked
            if not verdict.holds:
                note = f"fails through {verdict.claim_id} at D = {trial.d} ({trial.d_and_reading[1]}), " \
                       f"penalty {trial.penalty}"
                return dataclasses.replace(verdict, claim_id=claim_id, checked=checked, note=note)
        return Verdict(claim_id, True, checked, arithmetic=ctx.arithmetic,
                       note=f"D = {trial.d} ({trial.d_and_reading[1]}), penalty {trial.penalty}")

    return check


def weakest_penalty(check, ctx: Context, *, iterations: int = 16) -> dict[str, Fraction | None]:
    """Bracket the weakest penalty at which ``check`` still holds on ``ctx``.

    Bisects between the bound (which must hold) and 0 (no penalty) in exact
    rationals, assuming the set of penalties where the claim holds is an
    interval ending at minus infinity; both endpoints of the bracket are checked.
    Returns ``{"bound", "holds_at", "fails_at", "failure"}`` (``fails_at`` None
    when even penalty 0 works; ``holds_at`` None when the bound itself fails;
    ``failure`` the verdict, with its witness, at ``fails_at``).
    """
    bound = ctx.penalty_at_bound
    if not check(ctx.replace(penalty_override=bound)).holds:
        return {"bound": bound, "holds_at": None, "fails_at": bound,
                "failure": check(ctx.replace(penalty_override=bound))}
    at_zero = check(ctx.replace(penalty_override=Fraction(0)))
    if at_zero.holds:
        return {"bound": bound, "holds_at": Fraction(0), "fails_at": None, "failure": None}
    good, bad, failure = bound, Fraction(0), at_zero
    for _ in range(iterations):
        mid = (good + bad) / 2
        verdict = check(ctx.replace(penalty_override=mid))
        if verdict.holds:
            good = mid
        else:
            bad, failure = mid, verdict
    return {"bound": bound, "holds_at": good, "fails_at": bad, "failure": failure}


def break_agent_rewards(ctx: Context) -> Context:
    """Planted bug: per-agent rewards that no longer sum to the team reward (one agent's step doubled)."""
    parts, den = _agent_rewards(ctx)
    broken = [p.copy() for p in parts]
    broken[0] = broken[0] * 2 - den
    return ctx.with_override(agent_rewards=(broken, den))


def sink_reachable_values(ctx: Context) -> Context:
    """Planted bug: a WVF whose values at the first live state are 1000 (D + 1) |R_min| n too low."""
    wvf = ctx.wvf
    q_raw = wvf.q_raw.copy()
    s = int(np.flatnonzero(~ctx.world.all_terminated)[0])
    drop = int(1000 * (ctx.d + 1) * abs(ctx.bounds.r_min) * ctx.world.n_agents * wvf.denominator) + 1
    q_raw[s] -= drop  # every goal and action alike, so the optimal actions stay the same
    v_raw = wvf.v_raw.copy()
    v_raw[s] -= drop
    return ctx.with_override(wvf=dataclasses.replace(wvf, q_raw=q_raw, v_raw=v_raw))


def inflate_agent_rewards(ctx: Context) -> Context:
    """Planted bug: per-agent rewards 1000 times too large (the optimal policy itself is left unchanged)."""
    parts, den = _agent_rewards(ctx)
    return ctx.with_override(agent_rewards=([p * 1000 for p in parts], den))


def naive_penalty_rule(ctx: Context) -> Context:
    """Planted bug: a penalty formula without D and n (penalty = R_min, the smallest ordinary reward)."""
    return ctx.with_override(penalty_rule=lambda n, r_min, r_max, d: r_min)
