"""Each claim's negation as a formula over an :class:`~.encoding.Encoding`: one disjunct per location.

A formula builder takes the encoding and returns ``[(location, violated), ...]``: ``violated`` is a z3
Boolean that is true exactly where the claim's check (:mod:`golemm_verify.claims`) finds a violation at
that location, so the claim holds for every reward iff no disjunct is satisfiable.  The table
:data:`FORMULAS` pairs every decided claim id with its builder; the claims it leaves out are listed in
:data:`NOT_ENCODED` with the reason, and the reward-free claims in :data:`REWARD_FREE` (decided once per
dynamics by the ordinary check, since no reward enters them).

Reachability ``G_R`` and the indicators ``1[s^i (not) in G^i]`` depend on the dynamics alone; they are
taken from the claims' own functions on the tag world.
"""

from __future__ import annotations

from functools import partial

import numpy as np

from ...core.diameter import DIAMETER, LONGEST_PROPER_PATH, LONGEST_SIMPLE_PATH, STATE_COUNT
from ...core.inference import indicator
from ...core.reachability import INDIVIDUAL, JOINT, JOINT_AT_NEXT, best_goal_matches, reachable_joint_goals
from .encoding import Encoding


def _reach(enc: Encoding, reading: str) -> np.ndarray:
    cache = enc._tables.setdefault("reach", {})
    if reading not in cache:
        cache[reading] = reachable_joint_goals(enc.world, reading)  # (S, A, G)
    return cache[reading]


def _shift(enc: Encoding, s: int, a: int, g: int, *, sign: int, at: str, live: bool, base: str = "task"):
    """``sum_i c_i(g^i) 1[...]``: ``c = sign (R_hat_M2 - R_hat_M1)`` (``base="task"``) or ``R_hat_M1``
    (``base="background"``, Theorem 3)."""
    w = enc.world
    ind = indicator(w, at=at, live=live)[s, a]
    parts = []
    for i in range(w.n_agents):
        if not ind[i]:
            continue
        k = int(w.joint_goals[g, i])
        if base == "background":
            parts.append(enc.terminal(0, i, k))
        else:
            parts.append(sign * (enc.terminal(1, i, k) - enc.terminal(0, i, k)))
    return sum(parts) if parts else 0


def _loc(**kw):
    return {k: int(v) for k, v in kw.items()}


# ---------------------------------------------------------------------- Theorem 1
def thm1_reward(enc: Encoding):
    w = enc.world
    out = []
    for s in range(w.n_states):
        for a in range(w.n_actions):
            best = enc.max_of([enc.reward(0, s, a, g) for g in range(w.n_joint_goals)])
            out.append((_loc(s=s, a=a), enc.reward(0, s, a) != best))
    return out


def thm1_q(enc: Encoding):
    w = enc.world
    q, _ = enc.task_table(0)
    qb, _ = enc.wvf_table(0)
    return [(_loc(s=s, a=a), q[s][a] != enc.max_of([qb[s][g][a] for g in range(w.n_joint_goals)]))
            for s in range(w.n_states) for a in range(w.n_actions)]


def thm1_v(enc: Encoding):
    w = enc.world
    _, v = enc.task_table(0)
    _, vb = enc.wvf_table(0)
    return [(_loc(s=s), v[s] != enc.max_of([vb[s][g] for g in range(w.n_joint_goals)])) for s in range(w.n_states)]


def thm1_policy(enc: Encoding):
    w, z3 = enc.world, enc.z3
    q, v = enc.task_table(0)
    qb, _ = enc.wvf_table(0)
    out = []
    for s in range(w.n_states):
        per_action = [enc.max_of([qb[s][g][a] for g in range(w.n_joint_goals)]) for a in range(w.n_actions)]
        best = enc.max_of(per_action)
        for a in range(w.n_actions):
            out.append((_loc(s=s, a=a), z3.Xor(q[s][a] == v[s], per_action[a] == best)))
    return out


# ---------------------------------------------------------------------- Lemma 1 / 7 and the separations
def lemma1(enc: Encoding, reading: str):
    w, z3 = enc.world, enc.z3
    q, _ = enc.task_table(0)
    qb, _ = enc.wvf_table(0)
    reach = _reach(enc, reading)
    out = []
    for s in range(w.n_states):
        for a in range(w.n_actions):
            goals = np.flatnonzero(reach[s, a])
            if len(goals) == 0:  # the maximum over no goal is minus infinity: never equal to a finite Q*
                out.append((_loc(s=s, a=a), z3.BoolVal(True)))
                continue
            out.append((_loc(s=s, a=a), q[s][a] != enc.max_of([qb[s][int(g)][a] for g in goals])))
    return out


def separation(enc: Encoding, reading: str, *, shifted: bool, strict: bool):
    """Proof of Lemma 7 (``Q-bar*_M1``) / Theorem 5 (``Q~_M2``): every reachable goal beats every unreachable."""
    w = enc.world
    qb, _ = enc.wvf_table(0)
    reach = _reach(enc, reading)
    out = []
    for s in np.flatnonzero(~w.all_terminated):
        s = int(s)
        for a in range(w.n_actions):
            r = [int(g) for g in np.flatnonzero(reach[s, a])]
            u = [int(g) for g in np.flatnonzero(~reach[s, a])]
            if not r or not u:
                continue

            def val(g, s=s, a=a):
                x = qb[s][g][a]
                return x + _shift(enc, s, a, g, sign=+1, at="s", live=True) if shifted else x

            for gu in u:
                for gr in r:
                    bad = val(gu) >= val(gr) if strict else val(gu) > val(gr)
                    out.append((_loc(s=s, a=a, g=gu), bad))
    return out


# ---------------------------------------------------------------------- Theorems 3 and 4
def decomposition(enc: Encoding, reading: str | None, *, at: str, relative_to: str):
    w = enc.world
    if relative_to == "background":
        target, _ = enc.wvf_table(0)
        base, _ = enc.wvf_table(2)
    else:
        target, _ = enc.wvf_table(1)
        base, _ = enc.wvf_table(0)
    reach = None if reading is None else _reach(enc, reading)
    out = []
    for s in range(w.n_states):
        for a in range(w.n_actions):
            for g in range(w.n_joint_goals):
                if reach is not None and not reach[s, a, g]:
                    continue
                shift = _shift(enc, s, a, g, sign=+1, at=at, live=True, base=relative_to)
                out.append((_loc(s=s, g=g, a=a), target[s][g][a] != base[s][g][a] + shift))
    return out


# ---------------------------------------------------------------------- Theorem 5 and Section 3.2
def zero_shot(enc: Encoding, *, sign: int, live: bool, reading: str | None):
    w, z3 = enc.world, enc.z3
    q2, _ = enc.task_table(1)
    qb, _ = enc.wvf_table(0)
    reach = None if reading is None else _reach(enc, reading)
    out = []
    for s in range(w.n_states):
        for a in range(w.n_actions):
            goals = range(w.n_joint_goals) if reach is None else [int(g) for g in np.flatnonzero(reach[s, a])]
            if not goals:
                out.append((_loc(s=s, a=a), z3.BoolVal(True)))
                continue
            inferred = [qb[s][g][a] + _shift(enc, s, a, g, sign=sign, at="s", live=live) for g in goals]
            out.append((_loc(s=s, a=a), q2[s][a] != enc.max_of(inferred)))
    return out


# ---------------------------------------------------------------------- Lemma 5
def lemma5(enc: Encoding, *, steps: int, first_action: str):
    w, z3 = enc.world, enc.z3
    qb, vb = enc.wvf_table(0)
    reach = _reach(enc, JOINT)
    horizon = enc.d + steps
    out = []
    for s in range(w.n_states):
        m = int((~w.terminated[s]).sum())
        for a in range(w.n_actions):
            for g in range(w.n_joint_goals):
                if not reach[s, a, g]:
                    continue
                x = qb[s][g][a]
                bad = z3.Or(x < m * enc.r_min * horizon, x > m * enc.r_max * horizon)
                if first_action != "any":
                    bad = z3.And(bad, x == vb[s][g])
                out.append((_loc(s=s, g=g, a=a), bad))
    return out


# ---------------------------------------------------------------------- Lemma 6
def lemma6(enc: Encoding, *, steps: int, first_action: str):
    """``R_min (D + steps) <= sum_{t < T^i} R-bar^i <= R_max (D + steps)`` after ``(s, a)``, then every optimal
    continuation: the min and the max over optimal tie-breaks, by the recursion of the check
    (:func:`golemm_verify.claims.lemmas.pre_termination_range`), well founded on the acyclic optimal actions."""
    z3, w = enc.z3, enc.world
    qb, vb = enc.wvf_table(0)
    lower, upper = enc.r_min * (enc.d + steps), enc.r_max * (enc.d + steps)
    out = []
    for i in range(w.n_agents):
        stop = w.terminated[:, i][:, None] | (w.terminates_at[:, :, i] >= 0)  # (S, A)
        lo = [[z3.RealVal(0) if w.all_terminated[s] else enc.fresh(f"lo{i}_") for _ in range(w.n_joint_goals)]
              for s in range(w.n_states)]
        hi = [[z3.RealVal(0) if w.all_terminated[s] else enc.fresh(f"hi{i}_") for _ in range(w.n_joint_goals)]
              for s in range(w.n_states)]

        def after(table, s, g, a, i=i, stop=stop):
            if stop[s, a]:
                return z3.RealVal(0)
            return enc.agent_reward(0, s, a, i, g) + table[int(w.next_state[s, a])][g]

        for s in range(w.n_states):
            if w.all_terminated[s]:
                continue
            for g in range(w.n_joint_goals):
                opts_lo, opts_hi = [], []
                for a in range(w.n_actions):
                    opt = qb[s][g][a] == vb[s][g]
                    enc.defs.append(z3.Implies(opt, z3.And(lo[s][g] <= after(lo, s, g, a),
                                                           hi[s][g] >= after(hi, s, g, a))))
                    opts_lo.append(z3.And(opt, lo[s][g] == after(lo, s, g, a)))
                    opts_hi.append(z3.And(opt, hi[s][g] == after(hi, s, g, a)))
                enc.defs.append(z3.Or(*opts_lo))
                enc.defs.append(z3.Or(*opts_hi))
        for s in range(w.n_states):
            for g in range(w.n_joint_goals):
                for a in range(w.n_actions):
                    bad = z3.Or(after(lo, s, g, a) < lower, after(hi, s, g, a) > upper)
                    if first_action != "any":
                        bad = z3.And(bad, qb[s][g][a] == vb[s][g])
                    out.append((_loc(s=s, g=g, a=a), bad))
    return out


# ---------------------------------------------------------------------- Theorem 6
def thm6(enc: Encoding):
    w = enc.world
    qb, _ = enc.wvf_table(0)
    sizes = [len(g) for g in w.goals]
    out = []
    for i in range(w.n_agents):
        for g in range(w.n_joint_goals):
            digits = list(np.unravel_index(g, sizes))
            digits[i] = 0
            rep = int(np.ravel_multi_index(digits, sizes))
            if rep == g:
                continue
            for s in np.flatnonzero(w.terminated[:, i]):
                for a in range(w.n_actions):
                    out.append((_loc(s=int(s), g=g, a=a), qb[int(s)][g][a] != qb[int(s)][rep][a]))
    return out


# ---------------------------------------------------------------------- Theorem 2 (mastery) and Definition 1's bound
def mastery(enc: Encoding, *, every: bool):
    """Theorem 2: under some (``every=False``) / every (``every=True``) greedy optimal joint world policy the
    number of agents ending at their assigned goal is the largest any policy achieves.

    ``C(s, g)``, the agents at their assigned goal under the best / worst tie-break, is defined like the
    values: ``C = final(s, g)`` where every agent has terminated, else ``C`` is the max / min of
    ``C(P(s, a), g)`` over the optimal actions (``Q-bar*(s, g, a) = V-bar*(s, g)``).  The optimal actions form
    an acyclic graph (a cycle of them would have team reward 0, and every live cycle's is negative), so the
    recursion has one solution, :func:`golemm_verify.claims.world_value.goal_matches_under_optimal_policies`'s.
    """
    z3, w = enc.z3, enc.world
    qb, vb = enc.wvf_table(0)
    best = best_goal_matches(w)
    final = (w.goal_index[:, None, :] == w.joint_goals[None, :, :]).sum(axis=2)
    c = [[z3.RealVal(int(final[s, g])) if w.all_terminated[s] else enc.fresh(f"C{int(every)}_")
          for g in range(w.n_joint_goals)] for s in range(w.n_states)]
    out = []
    for s in range(w.n_states):
        if w.all_terminated[s]:
            continue
        for g in range(w.n_joint_goals):
            options = []
            for a in range(w.n_actions):
                opt = qb[s][g][a] == vb[s][g]
                succ = c[int(w.next_state[s, a])][g]
                enc.defs.append(z3.Implies(opt, c[s][g] <= succ if every else c[s][g] >= succ))
                options.append(z3.And(opt, c[s][g] == succ))
            enc.defs.append(z3.Or(*options))
            out.append((_loc(s=s, g=g), c[s][g] < int(best[s, g])))
    return out


def bound_suffices(enc: Encoding, *, reading: str):
    """Definition 1's bound with ``D`` read as ``reading`` suffices: mastery under every optimal policy, Lemma
    7's separation and Theorem 5 (proof form) all hold (the claims' ``make_bound_suffices``)."""
    enc.d_reading = reading
    return (mastery(enc, every=True) + separation(enc, JOINT, shifted=False, strict=True)
            + zero_shot(enc, sign=+1, live=True, reading=None))


# ---------------------------------------------------------------------- Theorem 7 and Section 3.3.2
def _homogeneous(enc: Encoding) -> bool:
    """Theorem 7's applicability on a scope's world: marked homogeneous with permutation tables (the dynamics
    alone); the scopes' tasks give every agent the same terminal rewards, so the task is always symmetric."""
    return enc.world.homogeneous and enc.permutations is not None


def thm7(enc: Encoding):
    """``Q-bar*(s, g, a) = Q-bar*(Perm s, Perm g, Perm a)`` for every agent permutation."""
    if not _homogeneous(enc):
        return []
    w = enc.world
    qb, _ = enc.wvf_table(0)
    out = []
    for ps, pa, pg in enc.permutations.values():
        for s in range(w.n_states):
            for g in range(w.n_joint_goals):
                for a in range(w.n_actions):
                    other = qb[int(ps[s])][int(pg[g])][int(pa[a])]
                    out.append((_loc(s=s, g=g, a=a), qb[s][g][a] != other))
    return out


def retrieval(enc: Encoding, *, printed: bool):
    """Section 3.3.2: ``Q-bar(Perm s, Perm g (printed) or g, Perm a) = Q-bar(s, g_b, a)``, ``Perm(g_b) = g``."""
    from ...core.symmetry import permutation_taking

    if not _homogeneous(enc):
        return []
    w = enc.world
    qb, _ = enc.wvf_table(0)
    out = []
    for g in range(w.n_joint_goals):
        goal = tuple(int(k) for k in w.joint_goals[g])
        base = tuple(sorted(goal))
        g_b = w.joint_goal_index(base)
        ps, pa, pg = enc.permutations[permutation_taking(base, goal)]
        target = int(pg[g]) if printed else g
        for s in range(w.n_states):
            for a in range(w.n_actions):
                out.append((_loc(s=s, g=g, a=a), qb[int(ps[s])][target][int(pa[a])] != qb[s][g_b][a]))
    return out


def homogeneity(enc: Encoding):
    """Section 3.3.2's assumption: ``R^i = R^j`` and ``R^i(Perm s, Perm a, Perm s') = R^i(s, a, s')`` (task M1)."""
    w = enc.world
    if enc.permutations is None or not w.homogeneous:
        return []
    r = [[[enc.agent_reward(0, s, a, i) for i in range(w.n_agents)] for a in range(w.n_actions)]
         for s in range(w.n_states)]
    out = []
    for s in range(w.n_states):
        for a in range(w.n_actions):
            for i in range(w.n_agents):
                for j in range(w.n_agents):
                    out.append((_loc(s=s, a=a), _ne(enc, r[s][a][i], r[s][a][j])))
    for ps, pa, _pg in enc.permutations.values():
        for s in range(w.n_states):
            for a in range(w.n_actions):
                for i in range(w.n_agents):
                    out.append((_loc(s=s, a=a), _ne(enc, r[int(ps[s])][int(pa[a])][i], r[s][a][i])))
    return out


def _ne(enc: Encoding, x, y):
    z3 = enc.z3
    return z3.simplify(z3.RealVal(0) + x != z3.RealVal(0) + y)


#: Claim id -> builder of its negation.  Each mirrors the claim's check in :mod:`golemm_verify.claims`.
FORMULAS = {
    "thm-1-i": thm1_reward,
    "thm-1-ii": thm1_q,
    "thm-1-v": thm1_v,
    "thm-1-policy": thm1_policy,
    **{f"{lemma}{suffix}": partial(lemma1, reading=reading)
       for reading, suffix in ((JOINT, ""), (INDIVIDUAL, "-individual"), (JOINT_AT_NEXT, "-at-next"))
       for lemma in ("lem-1", "lem-7")},
    "lem-7-proof-separation": partial(separation, reading=JOINT, shifted=False, strict=True),
    "lem-7-proof-separation-individual": partial(separation, reading=INDIVIDUAL, shifted=False, strict=True),
    **{f"thm-{n}{suffix}": partial(decomposition, reading=reading, at=at,
                                   relative_to="background" if n == 3 else "task")
       for n in (3, 4)
       for reading, at, suffix in ((JOINT, "s", ""), (JOINT, "next", "-at-next"), (INDIVIDUAL, "s", "-individual"),
                                   (INDIVIDUAL, "next", "-individual-at-next"))},
    "thm-4-all-goals": partial(decomposition, reading=None, at="s", relative_to="task"),
    "sec-3.2-combined": partial(zero_shot, sign=-1, live=False, reading=JOINT),
    "sec-3.2-combined-corrected": partial(zero_shot, sign=+1, live=True, reading=JOINT),
    "thm-5-main": partial(zero_shot, sign=-1, live=False, reading=None),
    "thm-5-appendix": partial(zero_shot, sign=+1, live=False, reading=None),
    "thm-5-proof": partial(zero_shot, sign=+1, live=True, reading=None),
    "thm-5-proof-separation-weak": partial(separation, reading=JOINT, shifted=True, strict=False),
    "thm-5-proof-separation": partial(separation, reading=JOINT, shifted=True, strict=True),
    "thm-5-proof-separation-individual": partial(separation, reading=INDIVIDUAL, shifted=True, strict=True),
    "lem-5": partial(lemma5, steps=0, first_action="any"),
    "lem-5-optimal-action": partial(lemma5, steps=0, first_action="optimal"),
    "lem-5-corrected": partial(lemma5, steps=1, first_action="any"),
    "lem-6": partial(lemma6, steps=-1, first_action="any"),
    "lem-6-optimal-action": partial(lemma6, steps=-1, first_action="optimal"),
    "lem-6-corrected": partial(lemma6, steps=0, first_action="any"),
    "thm-6": thm6,
    "thm-7": thm7,
    "sec-3.3.2-retrieval": partial(retrieval, printed=True),
    "sec-3.3.2-retrieval-corrected": partial(retrieval, printed=False),
    "sec-3.3.2-homogeneity": homogeneity,
    "thm-5-proof-penalty-from-m1": partial(zero_shot, sign=+1, live=True, reading=None),
    "thm-2": partial(mastery, every=False),
    "thm-2-every": partial(mastery, every=True),
    **{f"def-1-bound-{r}": partial(bound_suffices, reading=r)
       for r in (STATE_COUNT, LONGEST_PROPER_PATH, LONGEST_SIMPLE_PATH, DIAMETER)},
}

#: Claims whose R_min and R_max bound the learnt task's rewards only (the claims' ``bounds_from="task"``): the
#: parametric M2 is free, so it may leave M1's range, as the finite alphabet's rescaled M2 does.
BOUNDS_FROM_TASK = ("thm-5-proof-penalty-from-m1",)

#: Claims whose verdict depends on no reward: decided once per dynamics by their ordinary check.
REWARD_FREE = ("sec-3.3.2-goal-count", "sec-3.3.2-goal-count-corrected", "sec-3.3.2-base-count",
               "sec-3.3.2-base-count-upper-bound", "sec-3.3.2-base-count-corrected")

#: Claims the parametric mode does not decide yet, with the reason (they stay with the finite alphabet).
NOT_ENCODED = {
    **{c: "quantifies over every joint world policy (policy evaluation, not optimal values); not encoded yet"
       for c in ("lem-2-i", "lem-2-ii", "lem-3-i", "lem-3-ii", "lem-4-i", "lem-4-ii", "lem-4-ii-proof-combination",
                 "thm-7-any-policy")},
    "def-1-bound-optimal-episode": "its D is the longest optimal episode, itself a function of the rewards; "
                                   "not encoded yet",
}
