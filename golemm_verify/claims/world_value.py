"""Checks of Section 3.1: Theorem 1, its retrievals, Definition 4 and Theorem 2 (mastery)."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..core.arithmetic import exact_max, to_fraction_array
from ..core.reachability import best_goal_matches
from ..core.rewards import extended_team_reward, task_reward
from .base import Context, Verdict, Witness, compare_arrays, fmt, location


# ---------------------------------------------------------------------- evidence
def team_reward(ctx: Context) -> np.ndarray:
    """(S, A) ``R_M(s, a, P(s, a))`` as Fractions (Section 2)."""
    if "team_reward" in ctx.overrides:
        return ctx.overrides["team_reward"]
    raw, den = task_reward(ctx.world, ctx.task)
    return to_fraction_array(raw, den)


def extended_reward(ctx: Context) -> np.ndarray:
    """(S, G, A) ``R-bar_M(s, g, a, P(s, a))`` as Fractions (Definition 2)."""
    if "extended_reward" in ctx.overrides:
        return ctx.overrides["extended_reward"]
    raw, den = extended_team_reward(ctx.world, ctx.task, ctx.penalty)
    return to_fraction_array(raw, den)


# ---------------------------------------------------------------------- Theorem 1
def check_thm1_reward(ctx: Context) -> Verdict:
    """Theorem 1 (i): ``R_M(s, a, s') = max_g R-bar_M(s, g, a, s')`` with ``s' = P(s, a)``."""
    right = exact_max(extended_reward(ctx), axis=1)
    return compare_arrays(
        "thm-1-i", ctx, team_reward(ctx), right,
        left_name="R_M(s, a, s')", right_name="max_g R-bar_M(s, g, a, s')", axes=("s", "a"),
    )


def check_thm1_q(ctx: Context) -> Verdict:
    """Theorem 1 (ii): ``Q*_M(s, a) = max_g Q-bar*_M(s, g, a)``."""
    return compare_arrays(
        "thm-1-ii", ctx, ctx.task_solution.q, exact_max(ctx.wvf.q, axis=1),
        left_name="Q*_M(s, a)", right_name="max_g Q-bar*_M(s, g, a)", axes=("s", "a"),
    )


def check_thm1_v(ctx: Context) -> Verdict:
    """Retrieval after Theorem 1: ``V*_M(s) = max_g V-bar*_M(s, g)``."""
    return compare_arrays(
        "thm-1-v", ctx, ctx.task_solution.v, exact_max(ctx.wvf.v, axis=1),
        left_name="V*_M(s)", right_name="max_g V-bar*_M(s, g)", axes=("s",),
    )


def check_thm1_policy(ctx: Context) -> Verdict:
    """Retrieval after Theorem 1: ``argmax_a max_g Q-bar*(s, g, a)`` is exactly the set of optimal actions.

    Every retrieved action must be optimal for the task, and (so that any
    optimal policy can be retrieved) every optimal action must be retrieved.
    """
    from ..core.policies import task_policy_from_wvf

    q = ctx.task_solution.q
    retrieved_values = exact_max(ctx.wvf.q, axis=1)
    optimal = _argmax_mask(q)
    retrieved = task_policy_from_wvf(ctx.wvf)
    bad = np.argwhere(optimal != retrieved)
    checked = int(optimal.size)
    if len(bad) == 0:
        return Verdict("thm-1-policy", True, checked, arithmetic=ctx.arithmetic)
    s, a = (int(x) for x in bad[0])
    witness = Witness(
        location=location(ctx.world, s=s, a=a),
        left_name="a in argmax_a Q*_M(s, a)",
        left=str(bool(optimal[s, a])),
        right_name="a in argmax_a max_g Q-bar*_M(s, g, a)",
        right=str(bool(retrieved[s, a])),
        detail=f"Q*_M(s, a) = {fmt(q[s, a])}, V*_M(s) = {fmt(q[s].max())}, "
        f"max_g Q-bar*(s, g, a) = {fmt(retrieved_values[s, a])}",
    )
    return Verdict("thm-1-policy", False, checked, witness=witness, arithmetic=ctx.arithmetic)


def _argmax_mask(values: np.ndarray) -> np.ndarray:
    best = exact_max(values, axis=-1, keepdims=True)
    return np.vectorize(lambda x, y: x == y, otypes=[bool])(values, best)


# ---------------------------------------------------------------------- mastery
def goal_matches_under_optimal_policies(ctx: Context, *, every: bool) -> np.ndarray:
    """(S, G) number of agents ending at their assigned goal under an optimal joint world policy.

    ``every=False``: the best optimal policy (max over tie-breaks), the
    existential of Definition 4.  ``every=True``: the worst optimal policy
    (min over tie-breaks), which is what the proofs of Lemma 7 and Theorem 3
    use when they apply mastery to *the* optimal policy.
    """
    world, wvf = ctx.world, ctx.wvf
    optimal = wvf.optimal_action_mask  # (S, G, A)
    done = world.all_terminated
    final = (world.goal_index[:, None, :] == world.joint_goals[None, :, :]).sum(axis=2)  # (S, G)
    unknown = -1
    value = np.where(done[:, None], final, unknown)
    for _ in range(world.n_states + 1):
        succ = value[world.next_state].transpose(0, 2, 1)  # (S, G, A)
        if every:
            pending = (optimal & (succ == unknown)).any(axis=2)
            best = np.where(optimal, succ, world.n_agents + 1).min(axis=2)
            best = np.where(pending, unknown, best)
        else:
            best = np.where(optimal, succ, unknown).max(axis=2)
        new = np.where(done[:, None], final, best)
        if (new == value).all():
            break
        value = new
    return value


def _check_mastery(ctx: Context, claim_id: str, *, every: bool) -> Verdict:
    best = best_goal_matches(ctx.world)  # max over all policies
    achieved = goal_matches_under_optimal_policies(ctx, every=every)
    who = "every" if every else "some"
    return compare_arrays(
        claim_id, ctx, achieved, best,
        left_name=f"agents at assigned goal under {who} optimal JWP",
        right_name="max over all JWPs of sum_i P(s^i_{T^i+1} = g^i)",
        axes=("s", "g"), relation=">=",
        detail="an optimal joint world policy leaves more agents short of their assigned goals "
        "than some other joint world policy does",
    )


def check_mastery_exists(ctx: Context) -> Verdict:
    """Definition 4 / Theorem 2 as printed: *some* optimal JWP maximises the agents reaching their goals."""
    return _check_mastery(ctx, "thm-2", every=False)


def check_mastery_every(ctx: Context) -> Verdict:
    """Theorem 2 as its uses need it: *every* optimal JWP maximises the agents reaching their goals."""
    return _check_mastery(ctx, "thm-2-every", every=True)


# ---------------------------------------------------------------------- planted bugs
def perturb_wvf(ctx: Context, amount: int = 1) -> Context:
    """Planted bug: raise ``Q-bar*`` by ``amount`` at the maximising goal of the first live (s, a)."""
    wvf = ctx.wvf
    live = np.flatnonzero(~ctx.world.all_terminated)
    s = int(live[0]) if len(live) else 0
    g = int(np.argmax(wvf.q_raw[s, :, 0]))
    q_raw = wvf.q_raw.copy()
    q_raw[s, g, 0] += amount * wvf.denominator
    return ctx.with_override(wvf=dataclasses.replace(wvf, q_raw=q_raw))


def perturb_swvf(ctx: Context, amount: int = 1) -> Context:
    """Planted bug: raise ``V-bar*`` by ``amount`` at the maximising goal of the first live state."""
    wvf = ctx.wvf
    live = np.flatnonzero(~ctx.world.all_terminated)
    s = int(live[0]) if len(live) else 0
    v_raw = wvf.v_raw.copy()
    v_raw[s, int(np.argmax(v_raw[s]))] += amount * wvf.denominator
    return ctx.with_override(wvf=dataclasses.replace(wvf, v_raw=v_raw))


def weaken_penalty(ctx: Context) -> Context:
    """Planted bug: solve the WVF with penalty 0 instead of the bound (no penalty for a wrong goal)."""
    return ctx.replace(penalty_override=0)


def penalise_assigned_goal(ctx: Context) -> Context:
    """Planted bug: a broken R-bar that also gives the penalty at the *assigned* goal."""
    raw, den = extended_team_reward(ctx.world, ctx.task, ctx.penalty)
    broken = to_fraction_array(raw, den)
    world = ctx.world
    enters = (world.terminates_at >= 0).any(axis=2)  # (S, A)
    broken = np.where(enters[:, None, :], broken + ctx.penalty - ctx.bounds.r_max - 1, broken)
    return ctx.with_override(extended_reward=broken)


def drop_optimal_action(ctx: Context) -> Context:
    """Planted bug: a WVF whose greedy set loses one optimal action at a live state."""
    wvf = ctx.wvf
    q_raw = wvf.q_raw.copy()
    live = np.flatnonzero(~ctx.world.all_terminated)
    s = int(live[0])
    best_per_action = q_raw[s].max(axis=0)  # (A,)
    a = int(np.argmax(best_per_action))
    q_raw[s, :, a] -= wvf.denominator
    return ctx.with_override(wvf=dataclasses.replace(wvf, q_raw=q_raw))
