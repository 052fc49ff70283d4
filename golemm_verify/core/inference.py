"""Zero-shot inference of a new task's values from a world value function (Theorem 5), once.

Theorem 5 in the form its proof uses (claim ``thm-5-proof``; the printed sign and
indicator are violated, ``thm-5-main``)::

    Q~_M2(s, a) = max_g { Q-bar_M1(s, g, a) + sum_i (R_hat_M2^i - R_hat_M1^i)(g^i) 1[s^i not in G^i] }

built from three pieces, each a small function here:

* :func:`goal_reward_shift`: the (G, n) table ``R_hat_M2^i(g^i) - R_hat_M1^i(g^i)``;
* :func:`indicator`: ``1[s^i not in G^i]`` (or a printed variant: at ``s' = P(s, a)``, or ``1[s^i in G^i]``);
* :func:`reward_shift`: ``sum_i coeff[g, i] ind[s, a, i]`` (S, G, A).

:func:`zero_shot_table` is the corrected table before the max, :func:`zero_shot_values` the max (over
every joint goal or a declared subset).  Both run on float arrays (learned tables: the exact shift is
rounded once, then added, as ``float + Fraction`` does) and on object arrays of Fractions, exactly, on
integer numerators over one common denominator.  The penalty must bound every task's rewards
(``thm-5-proof-penalty-from-m1`` is violated otherwise).

:func:`left_out_reachable` and :func:`goal_subset_suffices` say when the max over a goal subset equals
the max over every joint goal (Lemma 1 with Theorem 6).
"""

from __future__ import annotations

import math

import numpy as np

from .arithmetic import exact_max, to_fraction_array, to_numerators
from .reachability import JOINT, reachable_joint_goals
from .world import Task, World


def goal_reward_shift(world: World, learned_task: Task, new_task: Task) -> np.ndarray:
    """(G, n) Fractions ``R_hat_M2^i(g^i) - R_hat_M1^i(g^i)``: Theorem 5's per-agent correction.

    :func:`~golemm_verify.core.rewards.goal_reward_matrix` of ``new_task`` minus that of ``learned_task``,
    one subtraction per goal of each agent.

    >>> from golemm_verify.core.worlds import ring_world
    >>> w = ring_world(n_agents=1, ring_size=3, goals=((0, 2),))
    >>> goal_reward_shift(w, Task.from_rewards(w, [[1, 3]]), Task.from_rewards(w, [[2, -1]])).tolist()
    [[Fraction(1, 1)], [Fraction(-4, 1)]]
    """
    out = np.empty((world.n_joint_goals, world.n_agents), dtype=object)
    for i, diff in enumerate(_goal_reward_differences(world, learned_task, new_task)):
        out[:, i] = diff[world.joint_goals[:, i]]  # one difference per goal of agent i, read by every joint goal
    return out


def goal_reward_shift_float(world: World, learned_task: Task, new_task: Task) -> np.ndarray:
    """:func:`goal_reward_shift` rounded to float64 (each Fraction rounded once, as ``astype(float)`` does)."""
    out = np.empty((world.n_joint_goals, world.n_agents), dtype=np.float64)
    for i, diff in enumerate(_goal_reward_differences(world, learned_task, new_task)):
        out[:, i] = np.array([float(d) for d in diff], dtype=np.float64)[world.joint_goals[:, i]]
    return out


def _goal_reward_differences(world: World, learned_task: Task, new_task: Task) -> list[np.ndarray]:
    """Per agent ``i``: (|G^i|,) Fractions ``R_hat_M2^i(k) - R_hat_M1^i(k)`` of its goals ``k``."""
    new_task.check_matches(world)
    learned_task.check_matches(world)
    out = []
    for new_row, old_row in zip(new_task.goal_reward, learned_task.goal_reward, strict=True):
        diff = np.empty(len(new_row), dtype=object)
        diff[:] = [new - old for new, old in zip(new_row, old_row, strict=True)]
        out.append(diff)
    return out


def indicator(world: World, *, at: str = "s", live: bool = True) -> np.ndarray:
    """(S, A, n) bool ``1[s^i not in G^i]`` (``live=True``) or ``1[s^i in G^i]``, at ``s`` or at ``s' = P(s, a)``.

    ``at="s", live=True`` is the indicator of Theorems 3-5's proofs; the others are printed readings the
    claims check (``-at-next``, ``thm-5-main``).
    """
    if at == "s":
        mask = ~world.terminated if live else world.terminated
        return np.broadcast_to(mask[:, None, :], (world.n_states, world.n_actions, world.n_agents))
    if at != "next":
        raise ValueError(f"indicator: at must be 's' or 'next', not {at!r}")
    term_next = world.terminated[world.next_state]  # (S, A, n)
    return ~term_next if live else term_next


def reward_shift(coeff: np.ndarray, ind: np.ndarray) -> np.ndarray:
    """(S, G, A) ``sum_i coeff[g, i] ind[s, a, i]`` as Fractions (Theorems 3-5's correction term)."""
    return to_fraction_array(*reward_shift_scaled(coeff, ind))


def reward_shift_scaled(coeff: np.ndarray, ind: np.ndarray) -> tuple[np.ndarray, int]:
    """:func:`reward_shift` as ``(integer numerators, denominator)``: int64 when they fit, Python ints else."""
    ind = np.asarray(ind).astype(np.int64)  # (S, A, n)
    numerators, den = to_numerators(np.asarray(coeff, dtype=object))  # (G, n) integers over den
    largest = max((abs(int(x)) for x in numerators.ravel()), default=0) * max(ind.shape[-1], 1)
    if largest < 2**62:
        numerators = numerators.astype(np.int64)
    else:
        ind = ind.astype(object)
    return np.einsum("san,gn->sga", ind, numerators), den


def shifted_table(q_raw: np.ndarray, q_den: int, coeff: np.ndarray, ind: np.ndarray) -> np.ndarray:
    """(S, G, A) Fractions ``q_raw / q_den + reward_shift(coeff, ind)``, summed on integer numerators over one
    denominator (the exact sums, without reading the table as Fractions first)."""
    shift, shift_den = reward_shift_scaled(coeff, ind)
    den = math.lcm(int(q_den), shift_den)
    q_scale, shift_scale = den // int(q_den), den // shift_den
    largest = max(abs(int(x)) for x in (q_raw.min(initial=0), q_raw.max(initial=0), shift.min(initial=0),
                                        shift.max(initial=0)))
    exact_type = np.int64 if largest * max(q_scale, shift_scale) * 2 < 2**62 else object
    return to_fraction_array(q_raw.astype(exact_type) * q_scale + shift.astype(exact_type) * shift_scale, den)


def live_correction(world: World, coeff: np.ndarray, states=None) -> np.ndarray:
    """(S, G) Fractions ``sum_i coeff[g, i] 1[s^i not in G^i]``: :func:`reward_shift` at ``s``, which no action changes.

    ``states``: only these rows (an index or index array), for callers that read a few states.
    """
    live = ~world.terminated if states is None else ~world.terminated[states]
    numerators, den = to_numerators(np.asarray(coeff, dtype=object))  # (G, n) integers over den
    largest = max((abs(int(x)) for x in numerators.ravel()), default=0) * max(live.shape[-1], 1)
    numerators = numerators.astype(np.int64) if largest < 2**62 else numerators
    return to_fraction_array(live.astype(np.int64).dot(numerators.T), den)  # the sums on integers


def _floats(values) -> np.ndarray:
    values = np.asarray(values)
    if values.dtype != object:
        return values.astype(np.float64)
    return np.array([float(x) for x in values.ravel()], dtype=np.float64).reshape(values.shape)


def zero_shot_scaled(world: World, learned_task: Task, new_task: Task, wvf_q: np.ndarray):
    """Theorem 5's corrected table before the max: ``(floats, None)``, or exact ``(integer numerators, den)``.

    ``wvf_q[s, g, a]`` is ``Q-bar_M1``: float (learned) or Fractions (exact).  Exact values run on integers over
    one common denominator, so the max needs no Fraction per entry.
    """
    correction = live_correction(world, goal_reward_shift(world, learned_task, new_task))  # (S, G)
    wvf_q = np.asarray(wvf_q)
    if wvf_q.dtype != object:  # as float + Fraction does: the shift rounded once, then added
        return wvf_q.astype(np.float64) + _floats(correction)[:, :, None], None
    q_num, q_den = to_numerators(wvf_q)
    s_num, s_den = to_numerators(correction)
    den = math.lcm(q_den, s_den)
    return q_num * (den // q_den) + (s_num * (den // s_den))[:, :, None], den


def zero_shot_table(world: World, learned_task: Task, new_task: Task, wvf_q: np.ndarray) -> np.ndarray:
    """(S, G, A) ``Q-bar_M1(s, g, a) + sum_i (R_hat_M2^i - R_hat_M1^i)(g^i) 1[s^i not in G^i]`` (Theorem 5, proof form).

    Before the max over ``g``; float in, float out; Fractions in, Fractions out.
    """
    scaled, den = zero_shot_scaled(world, learned_task, new_task, wvf_q)
    return scaled if den is None else to_fraction_array(scaled, den)


def zero_shot_values(world: World, learned_task: Task, new_task: Task, wvf_q: np.ndarray,
                     goals: np.ndarray | None = None, *, table: np.ndarray | None = None) -> np.ndarray:
    """(S, A) ``Q~_M2(s, a)`` inferred from ``wvf_q[s, g, a]`` of ``M1`` by Theorem 5 (proof form).

    The max runs over every joint goal, or over the joint goal indices ``goals`` when a subset is declared
    (exact when :func:`goal_subset_suffices`).  Floats stay floats, Fractions stay exact.  ``table``:
    :func:`zero_shot_table` of the same arguments, when already computed.

    >>> from golemm_verify.core.worlds import ring_world
    >>> from golemm_verify.core.solve import solve_task, solve_wvf
    >>> from golemm_verify.core.diameter import default_penalty
    >>> w = ring_world(n_agents=2, ring_size=4, goals=((0, 2), (1,)))
    >>> m1, m2 = Task.from_rewards(w, [[1, 3], [2]]), Task.from_rewards(w, [[5, -5], [2]])
    >>> wvf = solve_wvf(w, m1, default_penalty(w, m1, m2))
    >>> bool((zero_shot_values(w, m1, m2, wvf.q) == solve_task(w, m2).q).all())
    True
    """
    if table is not None:
        inferred = exact_max(table if goals is None else table[:, goals, :], axis=1)
        return inferred if np.asarray(wvf_q).dtype == object else _floats(inferred)
    scaled, den = zero_shot_scaled(world, learned_task, new_task, wvf_q)
    scaled = scaled if goals is None else scaled[:, goals, :]
    return scaled.max(axis=1) if den is None else to_fraction_array(scaled.max(axis=1), den)


# ---------------------------------------------------------------------- goal subsets
def covered_joint_goals(world: World, goals: np.ndarray) -> np.ndarray:
    """(S, G) bool: joint goal ``g`` gives the agents live in ``s`` the same goals as some member of ``goals``.

    ``Q-bar(s, g, a)`` depends on ``g`` only through the live agents' goals (terminated agents earn 0 under
    every goal, Definition 1), and so does Theorem 5's shift; so a covered ``g`` has its value in the max over
    ``goals`` (Theorem 6).  ``goals``: joint goal indices or a (G,) bool mask.
    """
    goals = _goal_indices(world, goals)
    agents_live = ~world.terminated  # (S, n)
    covered = np.zeros((world.n_states, world.n_joint_goals), dtype=bool)
    if len(goals) == 0:
        return covered
    masks, which = np.unique(agents_live, axis=0, return_inverse=True)
    for k, mask in enumerate(masks):
        projected = world.joint_goals[:, mask]  # (G, live agents)
        _, code = np.unique(projected, axis=0, return_inverse=True)
        code = np.asarray(code).reshape(-1)
        covered[np.asarray(which).reshape(-1) == k] = np.isin(code, code[goals])
    return covered


def _goal_indices(world: World, goals) -> np.ndarray:
    goals = np.asarray(goals)
    if goals.dtype == bool:
        if goals.shape != (world.n_joint_goals,):
            raise ValueError(f"goal mask of shape {goals.shape}, the world has {world.n_joint_goals} joint goals")
        return np.flatnonzero(goals)
    return goals.astype(np.int64).reshape(-1)


def left_out_reachable(world: World, goals: np.ndarray, reading: str = JOINT) -> np.ndarray:
    """(G,) bool: ``g in G_R(s, a)`` (Lemma 1, reachability read as ``reading``) for some live ``s`` and ``a``,
    and ``g`` not covered by ``goals`` there (:func:`covered_joint_goals`).

    Theorem 1's retrieval and Theorem 5's inference take a max over every joint goal; over ``goals`` they are
    guaranteed equal to it when no joint goal is left out reachable in this sense under the joint reading.
    """
    live = ~world.all_terminated
    needed = reachable_joint_goals(world, reading).any(axis=1)  # (S, G): in G_R(s, a) for some a
    return (needed & ~covered_joint_goals(world, goals))[live].any(axis=0)


def goal_subset_suffices(world: World, goals: np.ndarray) -> bool:
    """Is zero-shot inference over ``goals`` (indices or (G,) bool mask) as good as over all of ``G``?

    Yes when every joint goal of ``G_R(s, a)`` at every live ``s`` is covered by a member of ``goals``
    (:func:`left_out_reachable` under the joint reading is empty): the max over the subset then lies between
    ``max_{G_R}`` and ``max_G``, which are equal (Lemma 1).  A sufficient condition over every live state, hence
    over every start.  An empty subset never suffices.
    """
    indices = _goal_indices(world, goals)
    if len(indices) == 0:
        return False
    if len(np.unique(indices)) == world.n_joint_goals:
        return True
    return not left_out_reachable(world, indices, JOINT).any()
