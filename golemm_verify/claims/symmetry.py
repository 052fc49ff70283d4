"""Checks of Section 3.3: Theorem 6 (terminated agents' goals), Theorem 7 (homogeneity), the counts of 3.3.2.

A permutation ``sigma`` of the agents acts on a joint state by moving agent
``i``'s local state to position ``sigma(i)``: ``(sigma s)^{sigma(i)} = s^i``, and
likewise on joint actions and joint goals.  It needs identical local state,
action and goal sets for all agents.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..core.arithmetic import order_keys
from ..core.policies import greedy_wvf_policy
from ..core.solve import evaluate_wvf_policy
from ..core.symmetry import permutation_taking
from .base import Context, Verdict, Witness, compare_arrays, fmt, location, not_applicable


# ---------------------------------------------------------------------- Theorem 6
def check_thm6(ctx: Context) -> Verdict:
    """Theorem 6: a terminated agent's assigned goal does not change ``Q-bar*``.

    For every agent ``i``, every ``s`` with ``s^i in G^i``, every ``g`` and every
    ``g^{i,T} in G^i``: ``Q-bar*(s, <g^{-i}, g^{i,T}>, a) = Q-bar*(s, <g^{-i}, g^i>, a)``.
    Compared against the representative ``g^{i,T}`` = agent ``i``'s first goal.
    """
    world = ctx.world
    q = ctx.wvf.q
    sizes = [len(g) for g in world.goals]
    shaped = q.reshape((world.n_states, *sizes, world.n_actions))
    checked = 0
    for i in range(world.n_agents):
        rep = np.take(shaped, [0], axis=1 + i)  # representative g^{i,T}
        rep = np.broadcast_to(rep, shaped.shape).reshape(q.shape)
        mask = np.broadcast_to(world.terminated[:, i][:, None, None], q.shape)
        verdict = compare_arrays(
            "thm-6", ctx, q, rep,
            left_name="Q-bar*(s, <g^-i, g^i>, a)",
            right_name=f"Q-bar*(s, <g^-i, g^(i,T)>, a) with g^(i,T) = agent {i}'s first goal",
            axes=("s", "g", "a"), mask=mask,
        )
        checked += verdict.checked
        if not verdict.holds:
            return dataclasses.replace(verdict, checked=checked)
    return Verdict("thm-6", True, checked, arithmetic=ctx.arithmetic)


def change_terminated_goal_value(ctx: Context) -> Context:
    """Planted bug: a WVF in which a terminated agent's assigned goal changes the value."""
    world, wvf = ctx.world, ctx.wvf
    q_raw = wvf.q_raw.copy()
    for i in range(world.n_agents):
        if len(world.goals[i]) < 2:
            continue
        states = np.flatnonzero(world.terminated[:, i])
        if len(states) == 0:
            continue
        goals = np.flatnonzero(world.joint_goals[:, i] == 1)
        q_raw[states[0], goals[0], :] -= wvf.denominator
        return ctx.with_override(wvf=dataclasses.replace(wvf, q_raw=q_raw))
    return ctx


def symmetric_task(task) -> bool:
    return len(set(task.goal_reward)) == 1


def _homogeneity_problem(ctx: Context) -> str | None:
    if not ctx.world.homogeneous:
        return "the world is not marked homogeneous (Section 3.3.2 assumption)"
    if ctx.permutations is None:
        return "agents do not share state, action and goal sets, or S is not closed under permutation"
    if not symmetric_task(ctx.task):
        return "the task gives different agents different terminal rewards"
    return None


def _check_invariance(claim_id: str, ctx: Context, q: np.ndarray, what: str) -> Verdict:
    """``q(s, g, a) = q(Perm(s), Perm(g), Perm(a))`` for every agent permutation; a permutation under which
    the exact keys of ``q`` (:func:`~golemm_verify.core.arithmetic.order_keys`, computed once) are invariant
    holds on every entry, any other is compared entry by entry for its witness."""
    order = order_keys(q)
    checked = 0
    for sigma, (ps, pa, pg) in ctx.permutations.items():
        if order is not None and (order[0] == order[0][ps][:, pg][:, :, pa]).all():
            checked += q.size
            continue
        permuted = q[ps][:, pg][:, :, pa]
        verdict = compare_arrays(
            claim_id, ctx, q, permuted,
            left_name=f"{what}(s, g, a)", right_name=f"{what}(Perm(s), Perm(g), Perm(a)), Perm = {sigma}",
            axes=("s", "g", "a"),
        )
        checked += verdict.checked
        if not verdict.holds:
            return dataclasses.replace(verdict, checked=checked)
    return Verdict(claim_id, True, checked, arithmetic=ctx.arithmetic)


def check_thm7_optimal(ctx: Context) -> Verdict:
    """Theorem 7 (appendix): the *optimal* WVF is invariant under agent permutations."""
    problem = _homogeneity_problem(ctx)
    if problem:
        return not_applicable("thm-7", ctx, problem)
    return _check_invariance("thm-7", ctx, ctx.wvf.q, "Q-bar*")


def check_thm7_any_policy(ctx: Context) -> Verdict:
    """Theorem 7 (main text): ``Q-bar^pi`` of *any* joint world policy ``pi`` is permutation invariant.

    The policy is ``ctx.overrides["policy"]`` (an (S, G) table of joint
    actions, drawn by the strategy) or, when none is given, the greedy policy
    of the same world with agent 0's costs tripled (:func:`asymmetric_policy`).
    """
    problem = _homogeneity_problem(ctx)
    if problem:
        return not_applicable("thm-7-any-policy", ctx, problem)
    policy = ctx.overrides.get("policy")
    if policy is None:
        policy = asymmetric_policy(ctx)
    q = evaluate_wvf_policy(ctx.world, ctx.task, ctx.penalty, policy)
    verdict = _check_invariance("thm-7-any-policy", ctx, q, "Q-bar^pi")
    if verdict.witness is not None:
        shown = policy.tolist() if policy.size <= 64 else "(too large to show; see the saved world)"
        detail = f"pi = {shown} (rows: joint states, columns: joint goals; entries: joint actions)"
        verdict = dataclasses.replace(verdict, witness=dataclasses.replace(verdict.witness, detail=detail))
    return verdict


def asymmetric_policy(ctx: Context) -> np.ndarray:
    """A proper joint world policy that treats agent 0 differently from the others.

    It is the greedy optimal policy (lowest-index tie-break) of the same world
    with agent 0's negative background rewards tripled: a policy a learner
    could end up with.  Only costs grow, so every live cycle stays negative,
    the skewed world stays valid and its optimal policy is proper in the
    original world too.
    """
    task, penalty = ctx.task, ctx.penalty
    return ctx.memo(("asymmetric policy", task, penalty), lambda: _skewed_greedy(ctx.world, task, penalty))


def _skewed_greedy(world, task, penalty) -> np.ndarray:
    """:func:`asymmetric_policy` of one world, task and penalty."""
    from ..core.solve import solve_wvf
    from ..core.world import World
    from .base import CLAIM_METHOD

    rewards = np.asarray(world.reward_numerator)
    rewards = rewards.astype(object if rewards.dtype == object else np.int64)  # x3 must not wrap a compact dtype
    rewards[:, :, 0] = np.where(rewards[:, :, 0] < 0, rewards[:, :, 0] * 3, rewards[:, :, 0])
    skewed = World(
        name=f"{world.name} (agent 0 costs x3)", local_states=world.local_states, actions=world.actions,
        goals=world.goals, joint_states=world.joint_states, next_state=world.next_state,
        reward_numerator=rewards, reward_denominator=world.reward_denominator,
    )
    return greedy_wvf_policy(solve_wvf(skewed, task, penalty, arithmetic="exact", method=CLAIM_METHOD))


def check_homogeneity_assumption(ctx: Context) -> Verdict:
    """Section 3.3.2's assumption as printed, on a world the paper calls homogeneous.

    ``R^i(Perm(s), Perm(a), Perm(s')) = R^i(s, a, s')`` for all ``i`` and all
    permutations, and ``R^i(s, a, s') = R^j(s, a, s')`` for all ``i, j``, with the
    task rewards ``R^i_M`` of Section 2.
    """
    if ctx.permutations is None or not ctx.world.homogeneous:
        return not_applicable("sec-3.3.2-homogeneity", ctx, "the world is not homogeneous")
    from ..core.rewards import agent_reward_contributions, scale_for

    world = ctx.world
    den = scale_for(world, *ctx.task.all_rewards())
    per_agent = np.stack([p[:, :, 0] for p in agent_reward_contributions(world, ctx.task, None, den)], axis=2)
    checked = 0
    for i in range(world.n_agents):
        for j in range(world.n_agents):
            same = per_agent[:, :, i] == per_agent[:, :, j]
            checked += same.size
            if not same.all():
                s, a = (int(x) for x in np.argwhere(~same)[0])
                return Verdict(
                    "sec-3.3.2-homogeneity", False, checked, arithmetic=ctx.arithmetic,
                    witness=Witness(
                        location=location(world, s=s, a=a),
                        left_name=f"R^{i}(s, a, s')", left=fmt(_frac(per_agent[s, a, i], den)),
                        right_name=f"R^{j}(s, a, s')", right=fmt(_frac(per_agent[s, a, j], den)),
                        detail="the printed assumption R^i = R^j fails whenever one agent terminates "
                        "(or has terminated) and another does not",
                    ),
                )
    for sigma, (ps, pa, _pg) in ctx.permutations.items():
        permuted = per_agent[ps][:, pa]
        same = permuted == per_agent
        checked += same.size
        if not same.all():
            s, a, i = (int(x) for x in np.argwhere(~same)[0])
            return Verdict(
                "sec-3.3.2-homogeneity", False, checked, arithmetic=ctx.arithmetic,
                witness=Witness(
                    location=location(world, s=s, a=a, agent=i, perm=sigma),
                    left_name="R^i(s, a, s')", left=fmt(_frac(per_agent[s, a, i], den)),
                    right_name="R^i(Perm(s), Perm(a), Perm(s'))", right=fmt(_frac(permuted[s, a, i], den)),
                ),
            )
    return Verdict("sec-3.3.2-homogeneity", True, checked, arithmetic=ctx.arithmetic)


def _frac(x, den):
    from fractions import Fraction

    return Fraction(int(x), den)


def scramble_wvf_asymmetrically(ctx: Context) -> Context:
    """Planted bug: a WVF with one entry changed, breaking permutation invariance."""
    wvf = ctx.wvf
    q_raw = wvf.q_raw.copy()
    live = np.flatnonzero(~ctx.world.all_terminated)
    unsorted = [g for g, row in enumerate(ctx.world.joint_goals) if list(row) != sorted(row)]
    q_raw[int(live[0]), unsorted[0] if unsorted else 0, 0] -= wvf.denominator
    return ctx.with_override(wvf=dataclasses.replace(wvf, q_raw=q_raw))


def use_printed_count(ctx: Context) -> Context:
    """Planted bug: the corrected count checks fed the printed formulas (|G^j| for |G|, |G^j| P n for |G_b|)."""
    return ctx.with_override(count_formula={"joint": lambda k, n: k, "base": falling_factorial})


# ---------------------------------------------------------------------- Section 3.3.2 counts
def base_joint_goals(world) -> list[tuple[int, ...]]:
    """One representative (sorted goal indices) of every permutation class of joint goals."""
    return sorted({tuple(sorted(int(k) for k in row)) for row in world.joint_goals})


def falling_factorial(k: int, n: int) -> int:
    """``kPn = k! / (k - n)!`` (0 when n > k)."""
    return math.perm(k, n)


def _count_verdict(claim_id: str, ctx: Context, left: int, right: int, left_name: str, right_name: str,
                   relation: str = "==") -> Verdict:
    ok = {"==": left == right, "<=": left <= right}[relation]
    k = len(ctx.world.goals[0])
    witness = None if ok else Witness(
        location={"n": str(ctx.world.n_agents), "|G^j|": str(k)},
        left_name=left_name, left=str(left), right_name=right_name, right=str(right),
        detail=f"expected {left_name} {relation} {right_name}",
    )
    return Verdict(claim_id, ok, 1, witness=witness, margin=right - left, arithmetic="exact (integers)")


def _same_goal_sets(ctx: Context) -> str | None:
    if len(set(ctx.world.goals)) != 1:
        return "agents have different goal sets (Section 3.3.2 assumes homogeneous agents)"
    return None


def check_joint_goal_count(ctx: Context) -> Verdict:
    """Section 3.3.2 as printed: ``|G| = prod_i |G^i| = |G^j|``."""
    problem = _same_goal_sets(ctx)
    if problem:
        return not_applicable("sec-3.3.2-goal-count", ctx, problem)
    actual = len(ctx.world.joint_goals)
    product = math.prod(len(g) for g in ctx.world.goals)
    if actual != product:
        return _count_verdict("sec-3.3.2-goal-count", ctx, actual, product, "|G|", "prod_i |G^i|")
    return _count_verdict("sec-3.3.2-goal-count", ctx, actual, len(ctx.world.goals[0]), "|G|", "|G^j|")


def check_joint_goal_count_corrected(ctx: Context) -> Verdict:
    """Corrected count: ``|G| = |G^j|^n``."""
    problem = _same_goal_sets(ctx)
    if problem:
        return not_applicable("sec-3.3.2-goal-count-corrected", ctx, problem)
    k, n = len(ctx.world.goals[0]), ctx.world.n_agents
    formula = ctx.overrides.get("count_formula", {}).get("joint", lambda k, n: k**n)
    return _count_verdict("sec-3.3.2-goal-count-corrected", ctx, len(ctx.world.joint_goals), formula(k, n),
                          "|G|", "|G^j|^n")


def make_base_count(claim_id: str, *, formula: str, relation: str):
    """``|G_b|`` against ``|G^j| P n`` (as printed) or the multiset count ``C(|G^j| + n - 1, n)``."""

    def check(ctx: Context) -> Verdict:
        problem = _same_goal_sets(ctx)
        if problem:
            return not_applicable(claim_id, ctx, problem)
        k, n = len(ctx.world.goals[0]), ctx.world.n_agents
        actual = len(base_joint_goals(ctx.world))
        if formula == "printed":
            return _count_verdict(claim_id, ctx, actual, falling_factorial(k, n), "|G_b|", "|G^j| P n",
                                  relation)
        count = ctx.overrides.get("count_formula", {}).get("base", lambda k, n: math.comb(k + n - 1, n))
        return _count_verdict(claim_id, ctx, actual, count(k, n), "|G_b|", "C(|G^j| + n - 1, n)", relation)

    return check


def make_retrieval(claim_id: str, *, printed: bool):
    """Section 3.3.2's retrieval of ``Q-bar`` at ``g`` from the base joint goal ``g_b``.

    Printed: ``Q-bar(Perm(s), Perm(g), Perm(a)) = Q-bar(s, g_b, a)`` with ``Perm`` the
    permutation taking ``g_b`` to ``g``.  Corrected: ``Q-bar(Perm(s), g, Perm(a)) = Q-bar(s, g_b, a)``.
    """

    def check(ctx: Context) -> Verdict:
        problem = _homogeneity_problem(ctx)
        if problem:
            return not_applicable(claim_id, ctx, problem)
        world = ctx.world
        q = ctx.wvf.q
        tables = ctx.permutations
        checked = 0
        for g in range(world.n_joint_goals):
            goal = tuple(int(k) for k in world.joint_goals[g])
            base = tuple(sorted(goal))
            g_b = world.joint_goal_index(base)
            sigma = permutation_taking(base, goal)
            ps, pa, pg = tables[sigma]
            target_goal = int(pg[g]) if printed else g
            left = q[ps][:, target_goal][:, pa]  # Q(Perm s, ., Perm a) as (S, A)
            right = q[:, g_b, :]
            verdict = compare_arrays(
                claim_id, ctx, left, right,
                left_name="Q-bar(Perm(s), Perm(g), Perm(a))" if printed else "Q-bar(Perm(s), g, Perm(a))",
                right_name="Q-bar(s, g_b, a)", axes=("s", "a"),
                detail=f"g = {world.joint_goal_label(g)}, g_b = {world.joint_goal_label(g_b)}, Perm = {sigma}",
            )
            checked += verdict.checked
            if not verdict.holds:
                return dataclasses.replace(verdict, checked=checked)
        return Verdict(claim_id, True, checked, arithmetic=ctx.arithmetic)

    return check
