"""Where a learned world value function stores ``Q-bar(s, g, a)``: the symmetries of Section 3.3 as storage.

A :class:`StoragePlan` ties entries that the theory says are equal, so that one
stored value serves them all:

* **Theorem 6** (agent-level termination): once agent ``i`` has terminated in
  ``s``, ``Q-bar*(s, g, a)`` does not depend on ``g^i``; every joint goal that
  differs only in terminated agents' goals shares one row (the "dummy goal"
  ``g^{i,T}``).
* **Theorem 7** (homogeneous agents), in the corrected form the claim checks
  established (``sec-3.3.2-retrieval-corrected``): for ``g = Perm(g_b)`` with
  ``g_b`` the base joint goal (sorted goal indices),
  ``Q-bar(s, g, a) = Q-bar(Perm^-1(s), g_b, Perm^-1(a))``; only base joint
  goals are stored.

For every ``(s, g)``, ``row[s, g]`` is the stored row and ``perm[s, g]`` the
permutation whose action map ``action_map[perm[s, g]]`` takes the joint action
``a`` at ``(s, g)`` to its column: ``Q-bar(s, g, a) = table[row[s, g],
action_map[perm[s, g], a]]``.  All-terminated states have no row (``-1``): their
value is 0.  ``update_goals`` lists, per state, one joint goal for every
distinct ``(row, perm)`` pair: updating those updates every stored entry the
transition informs (Algorithm 1's "augment according to Theorem 6 and
Theorem 7").

The number of stored values is :attr:`StoragePlan.n_values`;
:func:`predicted_value_count` gives the count the theory predicts from sizes
alone, without building a plan.

>>> from golemm_verify.core.worlds import grid_world
>>> w = grid_world(width=2, height=2, goals=[(0, 0), (1, 1)])
>>> [storage_plan(w, termination=t, homogeneity=h).n_values
...  for t, h in [(False, False), (True, False), (False, True), (True, True)]]
[2400, 1800, 1800, 1500]
>>> [predicted_value_count(w, termination=t, homogeneity=h)
...  for t, h in [(False, False), (True, False), (False, True), (True, True)]]
[2400, 1800, 1800, 1500]
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..core.errors import NotHomogeneousError
from ..core.symmetry import action_map as symmetry_action_map
from ..core.symmetry import all_permutations, inverse_permutation, permutation_taking
from ..core.symmetry import state_map as symmetry_state_map
from ..core.world import World


@dataclass(frozen=True, eq=False)
class StoragePlan:
    """Row and action-permutation of every ``(s, g)`` (module docstring)."""

    termination: bool
    homogeneity: bool
    row: np.ndarray  # (S, G) int64, -1 for all-terminated states
    perm: np.ndarray  # (S, G) int64 index into action_map
    action_map: np.ndarray  # (P, A) int64
    update_ptr: np.ndarray  # (S + 1,) CSR offsets into update_goals
    update_goals: np.ndarray  # joint goals to update per state
    n_rows: int
    n_actions: int

    @cached_property
    def update_rows(self) -> np.ndarray:
        """``row[s, update_goals[j]]`` for every update slot ``j`` of state ``s`` (read in slot order)."""
        return self.row[self._slot_states(), self.update_goals]

    @cached_property
    def update_perms(self) -> np.ndarray:
        """``perm[s, update_goals[j]]`` for every update slot ``j`` of state ``s``."""
        return self.perm[self._slot_states(), self.update_goals]

    def _slot_states(self) -> np.ndarray:
        return np.repeat(np.arange(self.row.shape[0]), np.diff(self.update_ptr))

    @property
    def n_values(self) -> int:
        """Stored ``Q-bar`` values: rows times joint actions."""
        return self.n_rows * self.n_actions

    @cached_property
    def identity_perm(self) -> int:
        """The index ``p`` whose ``action_map[p]`` is the identity, or -1: an ``(s, g)`` with ``perm[s, g] == p``
        reads its row's columns in joint-action order (every ``(s, g)`` without Theorem 7)."""
        same = (self.action_map == np.arange(self.n_actions)).all(axis=1)
        return int(np.argmax(same)) if same.any() else -1

    @property
    def label(self) -> str:
        return symmetry_label(self.termination, self.homogeneity)


def symmetry_label(termination: bool, homogeneity: bool) -> str:
    """``none``, ``termination``, ``homogeneity`` or ``both`` (Figure 4's four variants)."""
    return {(False, False): "none", (True, False): "termination", (False, True): "homogeneity",
            (True, True): "both"}[(termination, homogeneity)]


def predicted_value_count(world: World, *, termination: bool, homogeneity: bool) -> int:
    """Stored values the theory predicts, from counts only (Section 3.3).

    With ``k_i = |G^i|``, ``m(s)`` live agents in ``s`` and ``L`` the
    states with a live agent: no symmetry ``|L| |G| |A|``; Theorem 6
    ``sum_s prod_{i live} k_i |A|``; Theorem 7 ``|L| C(k + n - 1, n) |A|``
    (base joint goals are multisets of goals, ``k = |G^j|``); both
    ``sum_s C(k + m(s) - 1, m(s)) |A|`` (a sorted joint goal restricted to the
    live agents is any sorted ``m``-tuple).
    """
    live = ~world.all_terminated
    n_a = world.n_actions
    if homogeneity:
        _require_homogeneous_goals(world)
        k = len(world.goals[0])
    if not termination:
        per_state = world.n_joint_goals if not homogeneity else math.comb(k + world.n_agents - 1, world.n_agents)
        return int(live.sum()) * per_state * n_a
    total = 0
    sizes = np.array([len(g) for g in world.goals])
    for s in np.flatnonzero(live):
        alive = ~world.terminated[s]
        m = int(alive.sum())
        total += math.comb(k + m - 1, m) if homogeneity else int(np.prod(sizes[alive]))
    return total * n_a


def storage_plan(world: World, *, termination: bool = True, homogeneity: bool = True) -> StoragePlan:
    """The storage of a learned WVF with the chosen symmetries (module docstring).

    ``homogeneity=True`` needs a world whose agent permutations map joint
    states to joint states with identical goal sets; otherwise
    :class:`~golemm_verify.core.errors.NotHomogeneousError` says why (the rewards'
    equivariance is checked by :func:`check_equivariant`).
    """
    n_s, n_g, n_a = world.n_states, world.n_joint_goals, world.n_actions
    goals = world.joint_goals  # (G, n)
    live = ~world.terminated  # (S, n)
    if homogeneity:
        maps = agent_permutation_maps(world)
        perms = list(maps)
        action_map = np.stack([maps[p][1] for p in perms])
        state_maps = [maps[p][0] for p in perms]
        perm_index = {p: j for j, p in enumerate(perms)}
    else:
        action_map = np.arange(n_a, dtype=np.int64)[None, :]
    row = np.full((n_s, n_g), -1, dtype=np.int64)
    perm = np.zeros((n_s, n_g), dtype=np.int64)
    keys: dict[tuple, int] = {}
    for g in range(n_g):
        goal = tuple(int(k) for k in goals[g])
        if homogeneity:
            base = tuple(sorted(goal))
            sigma = permutation_taking(base, goal)
            # tau g = g_b, so Q(s, g, a) = Q(tau s, g_b, tau a) (Theorem 7)
            src_states = state_maps[perm_index[sigma]]
            src_goal = base
            perm[:, g] = perm_index[sigma]
        else:
            src_states = np.arange(n_s)
            src_goal = goal
        for s in range(n_s):
            s0 = int(src_states[s])
            if world.all_terminated[s0]:
                continue
            if termination:
                key_goal = tuple(k if live[s0, i] else -1 for i, k in enumerate(src_goal))
            else:
                key_goal = src_goal
            key = (s0, key_goal)
            r = keys.get(key)
            if r is None:
                r = keys[key] = len(keys)
            row[s, g] = r
    row = state_major_rows(row)
    ptr = np.zeros(n_s + 1, dtype=np.int64)
    chosen: list[int] = []
    for s in range(n_s):
        seen = set()
        if not world.all_terminated[s]:
            for g in range(n_g):
                key = (int(row[s, g]), int(perm[s, g]))
                if key not in seen:
                    seen.add(key)
                    chosen.append(g)
        ptr[s + 1] = len(chosen)
    return StoragePlan(
        termination=termination,
        homogeneity=homogeneity,
        row=row,
        perm=perm,
        action_map=np.ascontiguousarray(action_map, dtype=np.int64),
        update_ptr=ptr,
        update_goals=np.asarray(chosen, dtype=np.int64),
        n_rows=len(keys),
        n_actions=n_a,
    )


def state_major_rows(row: np.ndarray) -> np.ndarray:
    """``row`` renumbered in order of first use by ``(s, g)`` in row-major order (``-1`` kept).

    The rows one transition from ``s`` updates are then adjacent in the table (the learner's memory
    locality); which entries share a row is unchanged.
    """
    used = row[row >= 0]
    if used.size == 0:
        return row
    _, first = np.unique(used, return_index=True)
    new_id = np.empty(len(first), dtype=np.int64)
    new_id[np.argsort(first)] = np.arange(len(first))
    return np.where(row >= 0, new_id[np.maximum(row, 0)], -1)


#: The joint goal sets a goal-oriented learner can range over: the paper's product ``G`` (default) or, as the
#: authors' grid does (``gridworld.py:84-88``), only joint goals whose agents' goal cells all differ.
JOINT_GOAL_SETS = ("product", "distinct-cells")


def joint_goal_set(world: World, kind: str = "product") -> np.ndarray:
    """(G,) bool: the joint goals of ``kind`` (:data:`JOINT_GOAL_SETS`).

    ``"distinct-cells"``: no two agents' goals are the same local state (by label: the same grid cell).
    """
    if kind not in JOINT_GOAL_SETS:
        raise ValueError(f"joint goal set must be one of {', '.join(JOINT_GOAL_SETS)}, got {kind!r}")
    out = np.ones(world.n_joint_goals, dtype=bool)
    if kind == "product":
        return out
    labels = [[world.local_states[i][k] for k in world.goals[i]] for i in range(world.n_agents)]
    for g, ks in enumerate(world.joint_goals):
        cells = [labels[i][int(k)] for i, k in enumerate(ks)]
        out[g] = len(set(cells)) == len(cells)
    return out


def update_slots(plan: StoragePlan) -> np.ndarray:
    """(S, G) int64: the index into ``plan.update_goals`` of the slot that updates ``(s, g)``'s stored entry.

    Two joint goals share a slot at ``s`` when they share ``(row, perm)``; -1 at all-terminated states.
    """
    n_s, n_g = plan.row.shape
    out = np.full((n_s, n_g), -1, dtype=np.int64)
    n_perm = plan.action_map.shape[0]
    for s in range(n_s):
        lo, hi = int(plan.update_ptr[s]), int(plan.update_ptr[s + 1])
        if lo == hi:
            continue
        reps = plan.update_goals[lo:hi]
        rep_keys = plan.row[s, reps] * n_perm + plan.perm[s, reps]
        order = np.argsort(rep_keys)
        keys = plan.row[s] * n_perm + plan.perm[s]
        out[s] = lo + order[np.searchsorted(rep_keys[order], keys)]
    return out


def active_slots(plan: StoragePlan, slots: np.ndarray, library: np.ndarray) -> np.ndarray:
    """(len(update_goals),) bool: the slots some joint goal of ``library`` ((G,) bool) uses."""
    out = np.zeros(len(plan.update_goals), dtype=bool)
    used = slots[:, library]
    out[used[used >= 0]] = True
    return out


def task_plan(world: World) -> StoragePlan:
    """The storage of a task's ``Q(s, a)`` (CQL): one goal, row ``s`` for every live state, no symmetry."""
    live = ~world.all_terminated
    return StoragePlan(
        termination=False,
        homogeneity=False,
        row=np.where(live, np.arange(world.n_states), -1)[:, None].astype(np.int64),
        perm=np.zeros((world.n_states, 1), dtype=np.int64),
        action_map=np.arange(world.n_actions, dtype=np.int64)[None, :],
        update_ptr=np.concatenate([[0], np.cumsum(live)]).astype(np.int64),
        update_goals=np.zeros(int(live.sum()), dtype=np.int64),
        n_rows=world.n_states,
        n_actions=world.n_actions,
    )


def _require_homogeneous_goals(world: World) -> None:
    if len(set(world.local_states)) != 1 or len(set(world.actions)) != 1 or len(set(world.goals)) != 1:
        raise NotHomogeneousError(
            f"{world.name}: Theorem 7's reduction needs agents with identical local states, actions and "
            "goals; these agents differ, so the homogeneity symmetry cannot be used"
        )


def agent_permutation_maps(world: World) -> dict[tuple[int, ...], tuple[np.ndarray, np.ndarray]]:
    """For every agent permutation ``sigma``: ``(state_map, action_map)`` of the relabelling ``tau``.

    ``state_map[s]`` is ``tau s``, the joint state in which agent ``i`` has
    agent ``sigma[i]``'s local state in ``s``; ``action_map[a]`` is ``tau a``.  Raises
    :class:`~golemm_verify.core.errors.NotHomogeneousError` when a permuted joint
    state is not a joint state or the dynamics are not equivariant,
    ``P(sigma s, sigma a) = sigma P(s, a)``.
    """
    _require_homogeneous_goals(world)
    out = {}
    for sigma in all_permutations(world.n_agents):
        # tau = sigma^-1 in Theorem 7's convention: agent i takes the local state at position sigma[i]
        tau = inverse_permutation(sigma)
        state_map = symmetry_state_map(world, tau).astype(np.int64)
        if (state_map < 0).any():
            bad = int(np.argmax(state_map < 0))
            raise NotHomogeneousError(
                f"{world.name}: permuting the agents of joint state {world.state_label(bad)} by {sigma} "
                "gives no joint state, so Theorem 7's reduction does not apply"
            )
        action_map = symmetry_action_map(world, tau).astype(np.int64)
        permuted_next = state_map[world.next_state]  # sigma^-1 P(s, a)
        if not np.array_equal(world.next_state[state_map][:, action_map], permuted_next):
            s, a = np.argwhere(world.next_state[state_map][:, action_map] != permuted_next)[0]
            raise NotHomogeneousError(
                f"{world.name}: the dynamics are not equivariant under the agent permutation {sigma} "
                f"(at joint state {world.state_label(int(s))}, joint action {world.action_label(int(a))}), "
                "so Theorem 7's reduction does not apply"
            )
        out[sigma] = (state_map, action_map)
    return out


def check_equivariant(world: World, agent_reward: np.ndarray) -> None:
    """Refuse Theorem 7 when the extended rewards are not equivariant under agent permutations.

    ``agent_reward`` is the simulator's (n, S, A, K) table.  With ``tau`` the
    relabelling in which agent ``i`` takes agent ``sigma[i]``'s local state and
    action, Theorem 7's proof needs ``R-bar^i(tau s, k, tau a) = R-bar^{sigma i}(s, k, a)``
    for every agent and goal (the team reward is then invariant).
    """
    for sigma, (state_map, action_map) in agent_permutation_maps(world).items():
        for i in range(world.n_agents):
            relabelled = agent_reward[i][state_map][:, action_map]
            original = agent_reward[sigma[i]]
            if not np.array_equal(relabelled, original):
                s, a, k = (int(x) for x in np.argwhere(relabelled != original)[0])
                raise NotHomogeneousError(
                    f"{world.name}: agent rewards are not symmetric under the agent permutation {sigma}: "
                    f"agent {sigma[i]} earns {original[s, a, k]} at joint state {world.state_label(s)}, "
                    f"joint action {world.action_label(a)}, goal {k}, but agent {i} earns {relabelled[s, a, k]} "
                    "in the relabelled state; Theorem 7's reduction does not apply"
                )
