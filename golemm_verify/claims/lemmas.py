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

from ..core.arithmetic import to_fraction_array
from ..core.diameter import d_optimal_episode
from ..core.policies import greedy_wvf_policy
from ..core.rewards import agent_reward_contributions, scale_for
from .base import Context, Verdict, compare_arrays


def _agent_rewards(ctx: Context) -> tuple[list[np.ndarray], int]:
    """Per-agent scaled ``R-bar^i`` as (S, G, A) arrays and their denominator."""
    if "agent_rewards" in ctx.overrides:
        return ctx.overrides["agent_rewards"]
    world, task, penalty = ctx.world, ctx.task, ctx.penalty

    def compute():
        den = scale_for(world, penalty, *task.all_rewards())
        parts = agent_reward_contributions(world, task, penalty, den)
        return [part[:, :, world.joint_goals[:, i]].transpose(0, 2, 1) for i, part in enumerate(parts)], den

    return ctx.memo(("agent rewards", task, penalty), compute)


# ---------------------------------------------------------------------- Lemmas 2-4 for joint world policies
@dataclasses.dataclass(frozen=True)
class AgentPolicyValues:
    """Per-agent quantities of a deterministic joint world policy ``pi[s, g]`` (Lemmas 2-4), exact.

    All arrays are (S, G); values are Fractions.  ``proper[s, g]``: following
    ``pi`` from ``s`` terminates every agent (elsewhere the other arrays are
    meaningless: the team return is ``-inf``).  For agent ``i``:
    ``value[i]`` is ``V-bar^{i,pi}(s, g) = E[sum_t R-bar^i]``; ``pre[i]`` the part
    of it before agent ``i``'s terminating step, ``sum_{t=0}^{T^i - 1} R-bar^i``;
    ``end[i]`` the index (in ``G^i``) of the goal agent ``i`` ends at.
    """

    proper: np.ndarray
    value: tuple[np.ndarray, ...]
    pre: tuple[np.ndarray, ...]
    end: tuple[np.ndarray, ...]
    #: ``value`` and ``pre`` as integer numerators over the rewards' denominator (the checks sum these).
    value_raw: tuple[np.ndarray, ...] = ()
    pre_raw: tuple[np.ndarray, ...] = ()


def agent_policy_values(world, parts: list[np.ndarray], den: int, policy: np.ndarray) -> AgentPolicyValues:
    """Evaluate ``policy`` agent by agent with the per-agent rewards ``parts`` ((S, G, A), scaled by ``den``).

    A proper path has fewer than ``|S|`` steps, so ``|S|`` backups along the
    policy's successor map give every proper entry exactly.
    """
    n_states, n_goals = world.n_states, world.n_joint_goals
    states, goals = np.arange(n_states)[:, None], np.arange(n_goals)[None, :]
    step_next = world.next_state[states, policy]  # (S, G)
    proper = np.repeat(world.all_terminated[:, None], n_goals, axis=1)
    for _ in range(n_states):
        proper = proper | proper[step_next, goals]
    values, pres, ends, values_raw, pres_raw = [], [], [], [], []
    for i, part in enumerate(parts):
        reward = np.asarray(part, dtype=object)[states, goals, policy]  # (S, G)
        # every sum has at most |S| terms: int64 when that cannot overflow (the same integers), else Python ints
        largest = max((abs(int(x)) for x in (reward.min(initial=0), reward.max(initial=0))), default=0)
        exact_type = np.int64 if largest * (n_states + 1) < 2**62 else object
        reward = reward.astype(exact_type)
        entered = world.terminates_at[states, policy, i]  # goal index entered on the step, or -1
        live = ~world.terminated[:, i][:, None]
        value = np.zeros((n_states, n_goals), dtype=exact_type)
        pre = np.zeros_like(value)
        end = np.broadcast_to(world.goal_index[:, i][:, None], (n_states, n_goals)).copy()
        for _ in range(n_states):
            value = np.where(live, reward + value[step_next, goals], 0)
            pre = np.where(live & (entered < 0), reward + pre[step_next, goals], 0)
            end = np.where(live, np.where(entered >= 0, entered, end[step_next, goals]), end)
        values.append(to_fraction_array(value, den))
        pres.append(to_fraction_array(pre, den))
        ends.append(end)
        values_raw.append(value)
        pres_raw.append(pre)
    return AgentPolicyValues(proper, tuple(values), tuple(pres), tuple(ends), tuple(values_raw), tuple(pres_raw))


def lemma_policies(ctx: Context) -> list[tuple[str, np.ndarray, bool]]:
    """The joint world policies Lemmas 2-4 are checked for: ``(name, (S, G) table, is pi-bar*)``.

    ``pi-bar*`` (greedy on the optimal WVF), a proper non-optimal policy (the
    greedy policy with agent 0's costs (negative rewards) tripled, see
    :func:`~golemm_verify.claims.symmetry.asymmetric_policy`) and, when the
    instance carries one, the drawn policy ``ctx.overrides["policy"]``.
    """
    from .symmetry import asymmetric_policy

    out = [("pi-bar* (greedy, lowest-index tie-break)", greedy_wvf_policy(ctx.wvf), True),
           ("skewed policy (optimal with agent 0's costs x3)", asymmetric_policy(ctx), False)]
    if ctx.overrides.get("policy") is not None:
        out.append((DRAWN, np.asarray(ctx.overrides["policy"], dtype=np.int64), False))
    return out


#: The name :func:`lemma_policies` gives the instance's own policy (one of many: its evaluations are not kept).
DRAWN = "drawn policy"


def _evaluated(ctx: Context, name: str, policy: np.ndarray, optimal: bool, parts, den: int):
    """``(agent_policy_values, team V-bar^pi, team Q-bar^pi)`` of one policy of :func:`lemma_policies`; those
    of the context's own policies are computed once per world (:meth:`Context.memo`), the drawn one's each time."""
    def compute():
        return (agent_policy_values(ctx.world, parts, den, policy), *_team_values(ctx, policy, optimal))

    if name == DRAWN or "agent_rewards" in ctx.overrides or "wvf" in ctx.overrides:
        return compute()
    return ctx.memo(("lemma policy", name, ctx.task, ctx.penalty, policy.dtype.str, policy.tobytes()), compute)


def _team_values(ctx: Context, policy: np.ndarray, optimal: bool) -> tuple[np.ndarray, np.ndarray]:
    """(V-bar^pi (S, G), Q-bar^pi (S, G, A)): the solver's optimal values for pi-bar*, else exact evaluation."""
    from ..core.solve import evaluate_wvf_policy

    if optimal:
        return ctx.wvf.v, ctx.wvf.q
    q = evaluate_wvf_policy(ctx.world, ctx.task, ctx.penalty, policy)
    v = np.take_along_axis(q, policy[:, :, None], axis=2)[:, :, 0]
    return v, q


def make_lemmas_2_to_4(claim_id: str, lemma: str, part: str, *, indicator_at: str = "next"):
    """Lemma 2, 3 or 4, part (i) (``V-bar^pi``) or (ii) (``Q-bar^pi``), for the policies of :func:`lemma_policies`.

    Lemma 2: ``V-bar^pi(s, g) = sum_{i in I} V-bar^{i,pi}(s, g)``, and the same
    for ``Q`` with ``Q-bar^{i,pi}(s, g, a) = R-bar^i(s, g^i, a, s') + V-bar^{i,pi}(s', g)``.
    Lemma 3: the sum runs over the live agents ``I~`` only, because terminated
    agents contribute 0 (both are checked).  Lemma 4 (i): the sum of, per live
    agent, ``sum_{t<T^i} R-bar^i + P(ends at g^i) R_hat(g^i) + P(not) R~_min``;
    (ii): the same after the first action ``a``, with the first reward counted
    as ``R-bar^i(s, g^i, a, s') 1[s'^i not in G^i]`` (``indicator_at="next"``, the
    statement) or ``1[s^i not in G^i]`` (``"s"``, the proof's combination line).
    Only entries whose continuation under ``pi`` is proper are compared (the
    paper's values are ``-inf`` elsewhere).
    """

    def check(ctx: Context) -> Verdict:
        # Sums run on integer numerators over ``den`` (Python ints), read as Fractions only to compare.
        world = ctx.world
        parts, den = _agent_rewards(ctx)
        exact_type = _sum_type(ctx, parts, den)
        rewards = [np.asarray(part).astype(exact_type) for part in parts]  # R-bar^i(s, g^i, a, s') scaled by den
        live = ~world.terminated  # (S, n)
        checked = 0
        for name, policy, optimal in lemma_policies(ctx):
            pv, team_v, team_q = _evaluated(ctx, name, policy, optimal, parts, den)
            if part == "i":
                agent_terms = [value.astype(exact_type) for value in pv.value_raw]
                mask = pv.proper
                axes, team, team_name = ("s", "g"), team_v, "V-bar^pi(s, g)"
            else:
                s_next = world.next_state  # (S, A)
                agent_terms = [
                    rewards[i] + pv.value_raw[i].astype(exact_type)[s_next].transpose(0, 2, 1)
                    for i in range(world.n_agents)
                ]
                mask = pv.proper[s_next].transpose(0, 2, 1)  # (S, G, A) proper continuation
                axes, team, team_name = ("s", "g", "a"), team_q, "Q-bar^pi(s, g, a)"
            shape = team.shape
            live_b = [live[:, i].reshape((-1,) + (1,) * (len(shape) - 1)) for i in range(world.n_agents)]
            if lemma == "2":
                left, left_name = sum(agent_terms), "sum_(i in I) " + ("V" if part == "i" else "Q") + "-bar^(i,pi)"
            elif lemma == "3":
                for i, term in enumerate(agent_terms):
                    zero = compare_arrays(
                        claim_id, ctx, to_fraction_array(term, den), np.zeros(shape, dtype=object),
                        left_name=f"contribution of agent {i} (terminated in s) under {name}",
                        right_name="0", axes=axes, mask=mask & ~live_b[i])
                    checked += zero.checked
                    if not zero.holds:
                        return dataclasses.replace(zero, checked=checked)
                left = sum(np.where(live_b[i], term, 0) for i, term in enumerate(agent_terms))
                left_name = "sum_(i in I~) " + ("V" if part == "i" else "Q") + "-bar^(i,pi)"
            else:
                left = sum(np.where(live_b[i], _lemma4_term(ctx, pv, rewards[i], den, i, part, indicator_at,
                                                            exact_type), 0)
                           for i in range(world.n_agents))
                at = "s" if indicator_at == "s" else "s'"
                first = "" if part == "i" else f"R-bar^i 1[{at}^i not in G^i] + "
                left_name = f"sum_(i in I~) {{{first}pre-termination sum + P R_hat(g^i) + (1 - P) R~_min}}"
            verdict = compare_arrays(claim_id, ctx, to_fraction_array(left, den), team, left_name=left_name,
                                     right_name=team_name,
                                     axes=axes, mask=mask, detail=f"policy: {name}")
            checked += verdict.checked
            if not verdict.holds:
                return dataclasses.replace(verdict, checked=checked)
        return Verdict(claim_id, True, checked, arithmetic=ctx.arithmetic)

    return check


def _sum_type(ctx: Context, parts, den: int):
    """``np.int64`` when no sum Lemmas 2-4 form over these scaled rewards can overflow it, else ``object``
    (Python ints): a sum has at most ``|S| + 2`` rewards, terminal rewards or penalties per agent, over the
    agents (the same integers either way)."""
    terminal = [_scaled(r, den) for row in ctx.task.goal_reward for r in row] + [_scaled(ctx.penalty, den)]
    largest = max(abs(int(x)) for x in [*terminal, *(f(part) for part in parts for f in (np.min, np.max))])
    bound = largest * (ctx.world.n_states + 3) * (ctx.world.n_agents + 1)
    return np.int64 if bound < 2**62 else object


def _scaled(value, den: int) -> int:
    """``value * den`` as an int; ``den`` is a common denominator of ``value`` (exactness is checked)."""
    scaled = Fraction(value) * den
    if scaled.denominator != 1:
        raise ValueError(f"{value} is not a multiple of 1/{den}")
    return int(scaled)


def _lemma4_term(ctx: Context, pv: AgentPolicyValues, reward: np.ndarray, den: int, i: int, part: str,
                 indicator_at: str, exact_type=object):
    """Agent ``i``'s summand of Lemma 4 (i) (S, G) or (ii) (S, G, A), built from its three pieces, as
    integer numerators over ``den``.

    ``reward`` is agent ``i``'s ``R-bar^i(s, g^i, a, s')`` as an (S, G, A) array of integers over ``den``.
    """
    world = ctx.world
    assigned = world.joint_goals[:, i]  # (G,): index of g^i in G^i
    assigned_reward = np.array([_scaled(ctx.task.goal_reward[i][k], den) for k in assigned], dtype=exact_type)
    penalty = _scaled(ctx.penalty, den)

    def terminal(end: np.ndarray, goal_axis: int) -> np.ndarray:
        """``P(ends at g^i) R_hat(g^i) + P(not) R~_min``; deterministic, so P is 0 or 1."""
        shape = [1] * end.ndim
        shape[goal_axis] = -1
        return np.where(end == assigned.reshape(shape), assigned_reward.reshape(shape), penalty)

    if part == "i":
        return pv.pre_raw[i].astype(exact_type) + terminal(pv.end[i], 1)
    s_next = world.next_state  # (S, A)
    entered = world.terminates_at[:, :, i][:, None, :]  # (S, 1, A): goal entered on (s, a), or -1
    end_after = np.where(entered >= 0, entered, pv.end[i][s_next].transpose(0, 2, 1))  # (S, G, A)
    first = reward
    if indicator_at == "next":
        first = np.where(entered >= 0, 0, reward)  # times 1[s'^i not in G^i]; i is live in s
    pre_next = pv.pre_raw[i].astype(exact_type)[s_next].transpose(0, 2, 1)
    return first + pre_next + terminal(end_after, 1)


# ---------------------------------------------------------------------- per-agent DP over optimal policies
def _pre_termination_range(ctx: Context, i: int) -> tuple[np.ndarray, np.ndarray]:
    """:func:`pre_termination_range`, once per world, task, penalty and agent (unless a planted bug replaces the
    optimal values or the per-agent rewards)."""
    if "wvf" in ctx.overrides or "agent_rewards" in ctx.overrides:
        return pre_termination_range(ctx, i)
    return ctx.memo(("pre-termination range", ctx.task, ctx.penalty, ctx.arithmetic, i),
                    lambda: pre_termination_range(ctx, i))


def pre_termination_range(ctx: Context, i: int) -> tuple[np.ndarray, np.ndarray]:
    """(S, G, A) min and max over optimal continuations of ``sum_{t=0}^{T^i - 1} R-bar^i`` after (s, a).

    The first action is ``a``; the optimal joint world policy follows.  Zero when
    agent ``i`` has terminated in ``s`` (``T^i < 0``) or terminates on ``(s, a)`` (``T^i = 0``).
    """
    world, wvf = ctx.world, ctx.wvf
    parts, den = _agent_rewards(ctx)
    r = parts[i]  # (S, G, A) scaled
    optimal = wvf.optimal_action_mask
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
    return to_fraction_array(q_lo, den), to_fraction_array(q_hi, den)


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
            lo, hi = _pre_termination_range(ctx, i)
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
    return ctx.wvf.optimal_action_mask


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


def pay_goal_entry_twice(ctx: Context) -> Context:
    """Planted bug: a WVF solved with every terminal reward one lower, as if entering a goal also cost a step.

    A slip in an environment or learner (the step reward added to ``R_hat`` on
    the terminating step); Lemma 4's split into pre-termination sum and
    terminal reward no longer matches the values.
    """
    from ..core.solve import solve_wvf
    from ..core.world import Task
    from .base import CLAIM_METHOD

    world = ctx.world
    shifted = Task.from_rewards(world, [[r - 1 for r in row] for row in ctx.task.goal_reward], name="M - 1")
    return ctx.with_override(wvf=solve_wvf(world, shifted, ctx.penalty, arithmetic=ctx.arithmetic,
                                           method=CLAIM_METHOD))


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
