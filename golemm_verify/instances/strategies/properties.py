"""Checkers: plain functions of a world that say whether it has one of the special cases the strategies are
asked for (coupled dynamics, a restricted joint state space, the permutation equivariance of Theorem 7's
homogeneous agents, partially or simultaneously terminated joint states, unreachable or blocked goals)."""

from __future__ import annotations

import math

import numpy as np

from ...core.reachability import INDIVIDUAL, JOINT, reachable_joint_goals, reachable_outcomes
from ...core.symmetry import action_map, all_permutations, state_map
from ...core.world import World


def is_coupled(world: World) -> bool:
    """Some live agent's next local state depends on more than its own local state and action."""
    nxt = world.joint_states[world.next_state]  # (S, A, n)
    for i in range(world.n_agents):
        m = len(world.actions[i])
        key = world.joint_states[:, i][:, None] * m + world.joint_actions[:, i][None, :]
        live = ~world.terminated[:, i][:, None] & np.ones(key.shape, dtype=bool)
        seen: dict[int, int] = {}
        for kk, x in zip(key[live].tolist(), nxt[:, :, i][live].tolist(), strict=True):
            if seen.setdefault(kk, x) != x:
                return True
    return False


def is_restricted(world: World) -> bool:
    """The valid joint states are a strict subset of the product of the local state spaces."""
    return world.n_states < math.prod(len(ls) for ls in world.local_states)


def has_partially_terminated_state(world: World) -> bool:
    """Some joint state has a terminated agent and a live one."""
    term = world.terminated
    return bool((term.any(axis=1) & ~term.all(axis=1)).any())


def has_simultaneous_termination(world: World) -> bool:
    """Some joint action terminates two or more agents on one step."""
    return bool(((world.terminates_at >= 0).sum(axis=2) >= 2).any())


def has_jointly_unreachable_goal(world: World) -> bool:
    """Some ``(s, a, g)`` has ``g`` in ``G_R(s, a)`` under the "individual" reading only.

    See :mod:`golemm_verify.core.reachability` for the readings.
    """
    individual = reachable_joint_goals(world, INDIVIDUAL)
    joint = reachable_joint_goals(world, JOINT)
    return bool((individual & ~joint).any())


def has_blocked_goal(world: World) -> bool:
    """Some agent, live in some joint state, can never end at one of its goals from there."""
    outcomes, reach = reachable_outcomes(world)
    outcome_goals = world.goal_index[outcomes]  # (F, n)
    for i, gs in enumerate(world.goals):
        live = ~world.terminated[:, i]
        for k in range(len(gs)):
            can = reach[:, outcome_goals[:, i] == k].any(axis=1)
            if (live & ~can).any():
                return True
    return False


def is_permutation_equivariant(world: World) -> bool:
    """Homogeneity (Section 3.3.2): identical agents, ``P`` and ``R`` permutation-equivariant.

    Checks ``P(perm s, perm a) = perm P(s, a)`` and ``R^{perm(i)}(perm s, perm a) = R^i(s, a)``
    for every permutation, comparing only rewards that are paid (background
    rewards on a step where the agent terminates are overridden by the task).
    """
    n = world.n_agents
    if len(set(world.local_states)) > 1 or len(set(world.actions)) > 1 or len(set(world.goals)) > 1:
        return False
    payable = (~world.terminated[:, None, :]) & (world.terminates_at < 0)
    rewards = np.where(payable, np.asarray(world.reward_numerator), 0)
    for perm in all_permutations(n):
        cols = list(perm)
        ps_arr = state_map(world, perm)
        if (ps_arr < 0).any():
            return False
        pa = action_map(world, perm)
        if not (world.next_state[np.ix_(ps_arr, pa)] == ps_arr[world.next_state]).all():
            return False
        if not (rewards[np.ix_(ps_arr, pa)][:, :, cols] == rewards).all():
            return False
    return True
