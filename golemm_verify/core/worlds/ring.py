"""The ring world of Figure 1 (paper, Section 3.1).

Each agent walks on a ring of cells ``0 .. ring_size - 1`` with the actions
``LEFT`` (cell - 1), ``RIGHT`` (cell + 1) and ``WAIT`` (modulo ``ring_size``).
"An agent terminates upon taking a 'WAIT' action at the coordinate of a goal"
(Figure 1's caption): its local state is ``(cell, done)``, every cell has the
state ``(cell, False)``, and each of agent ``i``'s goal cells ``g`` also has the
terminal state ``(g, True)``, so ``G^i = {(g, True)}`` (Section 2's
agent-level goals).  Moving onto a goal cell does not terminate.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from fractions import Fraction

import numpy as np

from ..arithmetic import numerator_bytes
from ..errors import MalformedWorldError
from ..world import MAX_JOINT_STATES, World, check_size
from ._tables import cell_world, check_int, negative_reward

#: Local actions of every ring agent, in index order.
RING_ACTIONS = ("LEFT", "RIGHT", "WAIT")


def default_ring_goals(n_agents: int, ring_size: int) -> tuple[tuple[int, ...], ...]:
    """Agent ``i``'s single goal is cell ``(i * ring_size) // n_agents``: spread evenly.

    The goals are pairwise distinct whenever ``n_agents <= ring_size``.

    >>> default_ring_goals(2, 5)
    ((0,), (2,))
    """
    return tuple(((i * ring_size) // n_agents,) for i in range(n_agents))


def _ring_goals(goals, n_agents: int, ring_size: int) -> tuple[tuple[int, ...], ...]:
    """Per-agent goal cells, each sorted ascending; a bare int is one goal cell."""
    if goals is None:
        return default_ring_goals(n_agents, ring_size)
    if isinstance(goals, (str, bytes)) or not isinstance(goals, Sequence):
        raise MalformedWorldError(
            f"goals must be a sequence of per-agent goal cells, got {goals!r}", witness=goals
        )
    if len(goals) != n_agents:
        raise MalformedWorldError(
            f"goals must list goal cells for each of the {n_agents} agents, got {len(goals)}: "
            f"{goals!r}",
            witness=goals,
        )
    out = []
    for i, gs in enumerate(goals):
        cells = (gs,) if isinstance(gs, numbers.Integral) else gs
        if isinstance(cells, (str, bytes)) or not isinstance(cells, Sequence) or not cells:
            raise MalformedWorldError(
                f"agent {i}'s goals must be a non-empty sequence of cells, got {gs!r}", witness=gs
            )
        for c in cells:
            if isinstance(c, bool) or not isinstance(c, numbers.Integral) or not 0 <= c < ring_size:
                raise MalformedWorldError(
                    f"agent {i}'s goal {c!r} is not a cell of the ring 0..{ring_size - 1}",
                    witness=(i, c),
                )
        if len(set(cells)) != len(cells):
            raise MalformedWorldError(f"agent {i} lists a goal cell twice: {gs!r}", witness=(i, gs))
        out.append(tuple(sorted(int(c) for c in cells)))
    return tuple(out)


def _check_ring_size(n_agents: int, ring_size: int, goal_cells, shared_ring: bool, max_joint_states: int,
                     step_reward: Fraction) -> None:
    """Refuse a too-large ring from a count or a lower bound, before any local state is listed.

    Separate rings: the product of ``ring_size + |G^i|``.  One shared ring: at
    least ``ring_size! / (ring_size - n)!`` (one local state per cell and agent).
    The tables are counted as the world stores them (the step reward's compact numerator dtype), as
    :func:`~golemm_verify.core.worlds._tables.cell_world` counts them once the exact count is known.
    """
    reward_bytes = numerator_bytes(step_reward)
    name = f"ring(n={n_agents}, size={ring_size})"
    if shared_ring:
        at_least = math.perm(ring_size, n_agents) if n_agents <= 64 else ring_size ** 64
        if at_least > max_joint_states:
            check_size(at_least, len(RING_ACTIONS) ** n_agents, n_agents, max_joint_states=max_joint_states,
                       what=f"{name} (at least this many joint states)", reward_bytes=reward_bytes)
        return
    count = math.prod(ring_size + len(gs) for gs in goal_cells)
    check_size(count, len(RING_ACTIONS) ** n_agents, n_agents, max_joint_states=max_joint_states, what=name,
               reward_bytes=reward_bytes)


def ring_local_states(ring_size: int, goal_cells: Sequence[int]) -> tuple[tuple[int, bool], ...]:
    """``(c, False)`` for every cell, then ``(g, True)`` for every goal cell in ascending order.

    >>> ring_local_states(3, (1,))
    ((0, False), (1, False), (2, False), (1, True))
    """
    return tuple((c, False) for c in range(ring_size)) + tuple((g, True) for g in goal_cells)


def ring_proposals(ring_size: int, goal_cells: Sequence[int]) -> np.ndarray:
    """(L, 3) local state reached with LEFT, RIGHT, WAIT when nobody is in the way.

    WAIT at a goal cell enters its terminal state; terminal states never move.
    """
    states = ring_local_states(ring_size, goal_cells)
    index = {s: k for k, s in enumerate(states)}
    table = np.empty((len(states), len(RING_ACTIONS)), dtype=np.int64)
    for k, (cell, done) in enumerate(states):
        if done:
            table[k] = k
            continue
        table[k, 0] = index[((cell - 1) % ring_size, False)]
        table[k, 1] = index[((cell + 1) % ring_size, False)]
        table[k, 2] = index.get((cell, True), k)
    return table


def ring_world(
    *,
    n_agents: int = 2,
    ring_size: int = 5,
    goals=None,
    step_reward=-1,
    shared_ring: bool = False,
    max_joint_states: int = MAX_JOINT_STATES,
) -> World:
    """The ring world of Figure 1 (Section 3.1) as a background CM-MDP.

    Parameters
    ----------
    n_agents : int
        Number of agents ``n >= 1``.
    ring_size : int
        Number of cells of a ring, ``>= 1``.
    goals : sequence, optional
        ``goals[i]`` is agent ``i``'s non-empty sequence of goal cells (a bare int
        means one cell).  Agent ``i``'s ``k``-th goal ``world.goals[i][k]`` is its
        ``k``-th *smallest* goal cell.  Default: :func:`default_ring_goals`, one
        goal per agent at cell ``(i * ring_size) // n_agents`` (distinct when
        ``n_agents <= ring_size``).
    step_reward : rational-like
        Background reward ``R_B^i`` of every non-terminated agent on every step,
        read exactly (int, Fraction, string, decimal float); must be < 0.
    shared_ring : bool
        False: every agent has its own ring and the agents do not interact (the
        joint state space is the full product).  True: all agents share one ring,
        no two agents on one cell (terminated agents keep blocking theirs), no
        swapping, conflicts resolved by the rule of
        :mod:`golemm_verify.core.worlds._moves` (the same as the grid world's).
        Agents on a shared ring cannot pass each other, so their cyclic order
        around the ring never changes; with three or more agents this typically
        leaves valid joint states from which not every agent can reach a goal
        (e.g. with the default goals), and validation then raises
        :class:`~golemm_verify.core.errors.NoTerminationError`.
    max_joint_states : int
        Refuse, before enumerating, worlds with more joint states.

    Returns
    -------
    World
        Local states ``(cell, done)`` per :func:`ring_local_states`; every valid
        joint state is a state (any start).  ``homogeneous`` is True exactly when
        all agents have the same goal set (the dynamics are symmetric in both
        variants).

    Raises
    ------
    MalformedWorldError
        For a bad argument, echoing it.
    NonNegativeCycleError
        If ``step_reward >= 0``.
    WorldTooLargeError
        If the world has more than ``max_joint_states`` joint states.

    Examples
    --------
    >>> w = ring_world(n_agents=2, ring_size=3, goals=((0,), (1,)))
    >>> w.n_states, w.local_states[1]
    (16, ((0, False), (1, False), (2, False), (1, True)))
    """
    n_agents = check_int(n_agents, "n_agents", minimum=1)
    ring_size = check_int(ring_size, "ring_size", minimum=1)
    max_joint_states = check_int(max_joint_states, "max_joint_states", minimum=1)
    reward = negative_reward(step_reward, "step_reward")
    goal_cells = _ring_goals(goals, n_agents, ring_size)
    if shared_ring and n_agents > ring_size:
        raise MalformedWorldError(
            f"{n_agents} agents do not fit on one shared ring of {ring_size} cells",
            witness=(n_agents, ring_size),
        )
    _check_ring_size(n_agents, ring_size, goal_cells, shared_ring, max_joint_states, reward)
    local_states = [ring_local_states(ring_size, gs) for gs in goal_cells]
    goal_index = [
        tuple(range(ring_size, ring_size + len(gs))) for gs in goal_cells
    ]  # the (g, True) states come after the ring_size cells
    variant = "shared ring" if shared_ring else "separate rings"
    name = f"ring(n={n_agents}, size={ring_size}, goals={list(goal_cells)}, {variant})"
    return cell_world(
        name=name,
        local_states=local_states,
        local_cells=[np.array([c for c, _ in ls], dtype=np.int64) for ls in local_states],
        proposals=[ring_proposals(ring_size, gs) for gs in goal_cells],
        actions=[RING_ACTIONS] * n_agents,
        goals=goal_index,
        step_reward=reward,
        exclusive=shared_ring,
        homogeneous=len(set(goal_cells)) == 1,
        description=(
            f"Figure 1 ring world (Section 3.1) on {variant}: actions {RING_ACTIONS}, an agent "
            f"terminates by WAIT at a goal cell, step reward {reward} per non-terminated agent"
        ),
        max_joint_states=max_joint_states,
    )
