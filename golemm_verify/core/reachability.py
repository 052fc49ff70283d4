"""Which joint goals the non-terminated agents can reach (Lemma 1, Theorems 3-5).

The paper defines ``G_R(s, a) = {g in G : g^I~ is reachable from s' = P(s, a)}``
with ``I~ = {i : s^i not in G^i}`` (the agents *not terminated in s*), and says
``g^I~`` is reachable from ``s'`` when "every non-terminated agent ``i`` can reach
their assigned goal in ``g`` when all agents start at ``s'``" (Section 3.2).
That sentence admits several readings; each is implemented and named:

``"joint"`` (:data:`JOINT`)
    One action sequence from ``s'`` ends with *every* agent of ``I~(s)`` at its
    assigned goal at the same time.  (Agents of ``I~(s)`` that terminate on the
    step ``(s, a)`` itself must have entered their assigned goal.)
``"individual"`` (:data:`INDIVIDUAL`)
    Each agent of ``I~(s)`` on its own can end at its assigned goal from ``s'``,
    possibly by different action sequences.
``"joint-at-next"`` (:data:`JOINT_AT_NEXT`)
    As ``"joint"`` but with ``I~`` evaluated at ``s'`` instead of ``s``: the agents
    that terminate on the step ``(s, a)`` are not constrained.

Every reading is computed from the set of all-terminated joint states
("outcomes") reachable from each joint state.
"""

from __future__ import annotations

import numpy as np

from .errors import GolemmError
from .world import World

JOINT = "joint"
INDIVIDUAL = "individual"
JOINT_AT_NEXT = "joint-at-next"
REACHABILITY_READINGS = (JOINT, INDIVIDUAL, JOINT_AT_NEXT)


def reachable_outcomes(world: World) -> tuple[np.ndarray, np.ndarray]:
    """All-terminated joint states reachable from each joint state.

    Returns ``(outcomes, reach)``: ``outcomes`` (F,) are the indices of the
    all-terminated joint states and ``reach[s, f]`` is True when some action
    sequence leads from ``s`` to ``outcomes[f]``.
    """
    outcomes = np.flatnonzero(world.all_terminated)
    reach = np.zeros((world.n_states, len(outcomes)), dtype=bool)
    reach[outcomes, np.arange(len(outcomes))] = True
    while True:
        new = reach | reach[world.next_state].any(axis=1)
        if (new == reach).all():
            return outcomes, reach
        reach = new


def non_terminated_agents(world: World, s: int) -> tuple[int, ...]:
    """``I~ = {i : s^i not in G^i}`` for joint state ``s``."""
    return tuple(int(i) for i in np.flatnonzero(~world.terminated[s]))


def _goal_matches(world: World, outcome_goals: np.ndarray, agents: np.ndarray) -> np.ndarray:
    """(F, G) True where outcome f puts every agent of the mask ``agents`` at its goal in g."""
    eq = outcome_goals[:, None, :] == world.joint_goals[None, :, :]  # (F, G, n)
    return (eq | ~agents[None, None, :]).all(axis=2)


def reachable_joint_goals(world: World, reading: str = JOINT) -> np.ndarray:
    """(S, A, G) bool mask of ``G_R(s, a)`` under ``reading`` (see module docstring)."""
    if reading not in REACHABILITY_READINGS:
        raise GolemmError(f"reachability reading must be one of {REACHABILITY_READINGS}, got {reading!r}")
    outcomes, reach = reachable_outcomes(world)
    outcome_goals = world.goal_index[outcomes]  # (F, n)
    nxt = world.next_state  # (S, A)
    live_at = ~world.terminated  # (S, n)
    if reading == JOINT_AT_NEXT:
        constrained = live_at[nxt]  # (S, A, n), I~ at s'
    else:
        constrained = np.broadcast_to(live_at[:, None, :], nxt.shape + (world.n_agents,))
    out = np.zeros((world.n_states, world.n_actions, world.n_joint_goals), dtype=bool)
    succ_reach = reach[nxt]  # (S, A, F)
    if reading == INDIVIDUAL:
        for i in range(world.n_agents):
            n_goals = len(world.goals[i])
            hits = outcome_goals[:, i][:, None] == np.arange(n_goals)[None, :]  # (F, |G^i|)
            agent_reach = (succ_reach.astype(np.float32) @ hits.astype(np.float32)) > 0
            ok_i = agent_reach[:, :, world.joint_goals[:, i]]  # (S, A, G)
            free = ~constrained[:, :, i]
            ok_i |= free[:, :, None]
            out = ok_i if i == 0 else out & ok_i
        return out
    for mask in np.unique(constrained.reshape(-1, world.n_agents), axis=0):
        where = (constrained == mask).all(axis=2)  # (S, A)
        match = _goal_matches(world, outcome_goals, mask).astype(np.float32)  # (F, G)
        out[where] = (succ_reach[where].astype(np.float32) @ match) > 0
    return out


def best_goal_matches(world: World) -> np.ndarray:
    """(S, G) the largest number of agents that can end at their assigned goal of ``g`` from ``s``.

    This is ``max over policies of sum_i P(s^i_{T^i+1} = g^i | s, g)`` for
    deterministic policies (Definition 4): the maximum over reachable outcomes
    of the number of agents whose goal in the outcome equals their goal in
    ``g``.  Agents already terminated count 1 when they sit on their assigned goal.
    """
    outcomes, reach = reachable_outcomes(world)
    outcome_goals = world.goal_index[outcomes]
    matches = (outcome_goals[:, None, :] == world.joint_goals[None, :, :]).sum(axis=2)  # (F, G)
    best = np.full((world.n_states, world.n_joint_goals), -1, dtype=np.int64)
    for f in range(len(outcomes)):
        rows = reach[:, f]
        best[rows] = np.maximum(best[rows], matches[f][None, :])
    return best


def goal_matches_of_outcome(world: World, outcome_state: int, g: int) -> int:
    """Number of agents whose goal in the all-terminated state ``outcome_state`` is their goal in ``g``."""
    return int((world.goal_index[outcome_state] == world.joint_goals[g]).sum())


def entry_kinds(world: World, axes: tuple[str, ...], *, optimal: np.ndarray | None = None,
                visits: np.ndarray | None = None, readings: tuple[str, ...] = (JOINT,)) -> list[tuple[str, np.ndarray]]:
    """Kinds of entry of a table over ``axes`` (``("s", "a")``, ``("s", "g", "a")``, ``("s",)``, ``("s", "g")``).

    Returns ``(kind, mask)`` pairs over the live joint states (all-terminated
    ones are left out: their values are 0 by definition): ``all``; with a goal
    axis ``reachable joint goal`` / ``unreachable joint goal`` (``g in G_R(s, a)``,
    Lemma 1, per reading; with an action axis per ``(s, a)``, else for some
    ``a``), named with the reading when several are asked for; ``no agent
    terminated`` / ``some agent terminated``; with ``optimal`` (bool, the
    table's shape) ``optimal action`` / ``non-optimal action``; with
    ``visits`` (the table's shape) ``never updated`` / ``updated``.
    """
    shape = tuple({"s": world.n_states, "g": world.n_joint_goals, "a": world.n_actions}[ax] for ax in axes)
    expand = (slice(None),) + (None,) * (len(axes) - 1)
    live = ~world.all_terminated
    some_done = world.terminated.any(axis=1) & live
    base = np.broadcast_to(live[expand], shape)
    kinds = [("all", base)]
    if "g" in axes:
        for reading in readings:
            reach = reachable_joint_goals(world, reading)  # (S, A, G)
            reach = reach.transpose(0, 2, 1) if "a" in axes else reach.any(axis=1)
            suffix = "" if len(readings) == 1 else f" ({reading} reading)"
            kinds += [(f"reachable joint goal{suffix}", base & reach),
                      (f"unreachable joint goal{suffix}", base & ~reach)]
    kinds += [("no agent terminated", base & ~some_done[expand]), ("some agent terminated", base & some_done[expand])]
    if optimal is not None:
        kinds += [("optimal action", base & optimal), ("non-optimal action", base & ~optimal)]
    if visits is not None:
        kinds += [("never updated", base & (visits == 0)), ("updated", base & (visits > 0))]
    return kinds

