"""Vectorised table construction shared by the builders (paper, Section 2).

:func:`golemm_verify.core.world.build_world` calls a Python ``step`` once per
(joint state, joint action) pair, which is too slow for Section 4's grids
(~290k pairs for two agents on a 10x10 grid).  The builders here instead describe
each agent by small *local* tables and let numpy assemble the joint tables,
then hand them to :meth:`golemm_verify.core.world.World.from_tables`, which
validates every assumption of Section 2.

Conventions (the same as :func:`~golemm_verify.core.world.build_world`): joint
states are listed in lexicographic order of their local-state indices (agent 0
slowest) and joint actions are the product of the local action sets in C order.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from fractions import Fraction

import numpy as np

from .._jit import HAVE_NUMBA, njit
from ..arithmetic import as_fraction, numerator_bytes, smallest_int_dtype
from ..errors import (
    GolemmError,
    MalformedWorldError,
    NonNegativeCycleError,
    TransitionOutOfRangeError,
    WorldTooLargeError,
)
from ..world import World, check_size
from ._moves import resolve_moves, resolve_row

#: Largest number of agents for which the exact count of exclusive joint states
#: is computed by the subset recursion; beyond it a lower bound is used.
_EXACT_COUNT_MAX_AGENTS = 12


# ====================================================================== arguments
def check_int(value, what: str, *, minimum: int) -> int:
    """``value`` as an int ``>= minimum``; booleans and non-integers are refused."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise MalformedWorldError(f"{what} must be an integer, got {value!r}", witness=value)
    if value < minimum:
        raise MalformedWorldError(f"{what} must be >= {minimum}, got {value!r}", witness=value)
    return int(value)


def check_seed(seed) -> int:
    """An explicit integer seed ``>= 0`` (``None`` would draw fresh OS entropy: refused)."""
    return check_int(seed, "seed (an explicit integer, for reproducibility)", minimum=0)


def negative_reward(value, what: str) -> Fraction:
    """``value`` read exactly; it must be < 0 so that every non-terminal cycle is negative.

    Section 2 assumes the values of improper joint policies are unbounded from
    below; with a per-step reward >= 0 an agent that never terminates (e.g.
    waiting forever off its goals) would lose nothing.
    """
    try:
        reward = as_fraction(value)
    except GolemmError as exc:
        raise MalformedWorldError(
            f"{what} must be a rational number, got {value!r}: {exc}"
        ) from exc
    if reward >= 0:
        raise NonNegativeCycleError(
            f"{what} must be < 0 so that improper policies are unbounded from below "
            f"(Section 2), got {value!r} = {reward}",
            witness=reward,
        )
    return reward


# ====================================================================== joint states
def product_joint_states(sizes: Sequence[int]) -> np.ndarray:
    """(S, n) every tuple of local-state indices, lexicographic (agent 0 slowest)."""
    grid = np.indices(tuple(sizes)).reshape(len(sizes), -1).T
    return np.ascontiguousarray(grid, dtype=np.int64)


def exclusive_joint_state_count(local_cells: Sequence[np.ndarray]) -> int:
    """Number of tuples of local states that put every agent on a different cell.

    ``local_cells[i][l]`` is the cell of agent ``i``'s local state ``l``.  With
    ``m_i(c)`` local states of agent ``i`` on cell ``c`` the count is the sum,
    over injective assignments of cells to agents, of ``prod_i m_i(c_i)``; for
    identical agents it equals ``n! e_n(m(c))`` (elementary symmetric
    polynomial).  For more than 12 non-identical agents a lower bound (every
    ``m_i(c)`` taken as 1 on cells all agents can occupy) is returned.
    """
    cells = sorted(set().union(*(set(np.asarray(c).tolist()) for c in local_cells)))
    mult = [[int(np.count_nonzero(np.asarray(lc) == c)) for c in cells] for lc in local_cells]
    n = len(local_cells)
    if all(m == mult[0] for m in mult):
        elementary = [1] + [0] * n  # e_k of the multiplicities seen so far
        for m in mult[0]:
            for k in range(n, 0, -1):
                elementary[k] += elementary[k - 1] * m
        return math.factorial(n) * elementary[n]
    if n > _EXACT_COUNT_MAX_AGENTS:
        common = sum(1 for j in range(len(cells)) if all(m[j] for m in mult))
        return math.perm(common, n) if common >= n else 0
    ways = [0] * (1 << n)  # ways[mask]: agents in mask placed on distinct cells so far
    ways[0] = 1
    for j in range(len(cells)):
        new = ways.copy()
        for mask, w in enumerate(ways):
            if w:
                for i in range(n):
                    if not mask >> i & 1 and mult[i][j]:
                        new[mask | 1 << i] += w * mult[i][j]
        ways = new
    return ways[-1]


def exclusive_joint_states(local_cells: Sequence[np.ndarray]) -> np.ndarray:
    """(S, n) tuples of local-state indices with pairwise different cells, lexicographic."""
    local_cells = [np.asarray(c, dtype=np.int64) for c in local_cells]
    rows = np.arange(len(local_cells[0]), dtype=np.int64)[:, None]
    for i in range(1, len(local_cells)):
        used = np.stack([local_cells[j][rows[:, j]] for j in range(i)], axis=1)  # (m, i)
        free = ~(used[:, :, None] == local_cells[i][None, None, :]).any(axis=1)  # (m, L_i)
        r, c = np.nonzero(free)
        rows = np.column_stack([rows[r], c.astype(np.int64)])
    return np.ascontiguousarray(rows, dtype=np.int64)


def joint_action_table(n_local_actions: Sequence[int]) -> np.ndarray:
    """(A, n) local action indices of every joint action in C order, as ``World.joint_actions``."""
    return product_joint_states(n_local_actions)


def check_product_encodable(sizes: Sequence[int], what: str) -> None:
    """Refuse products of local-state counts whose codes would overflow int64."""
    product = math.prod(sizes)
    if product >= 2**62:
        raise WorldTooLargeError(
            f"{what}: the product of local-state counts {product:,} is too large to index",
            witness=product,
        )


def state_indices(joint_states: np.ndarray, sizes: Sequence[int], local: np.ndarray, codes=None) -> np.ndarray:
    """Index into ``joint_states`` (lexicographic) of every row of local indices in ``local``.

    ``codes`` (optional) is ``joint_states @ strides``, computed once by a caller that asks in chunks.
    Raises :class:`TransitionOutOfRangeError` naming a row that is no joint state.
    """
    strides = np.array([math.prod(sizes[i + 1 :]) for i in range(len(sizes))], dtype=np.int64)
    if codes is None:
        codes = joint_states @ strides  # ascending: joint_states is lexicographic
    wanted = local @ strides
    idx = np.searchsorted(codes, wanted)
    idx = np.minimum(idx, len(codes) - 1)
    missing = codes[idx] != wanted
    if missing.any():
        where = tuple(int(x) for x in np.argwhere(missing)[0])
        raise TransitionOutOfRangeError(
            f"a transition leads to local states {local[where].tolist()}, not a valid joint state",
            witness=where,
        )
    return idx


# ====================================================================== assembly
def assemble_world(
    *,
    name: str,
    local_states: Sequence[Sequence],
    actions: Sequence[Sequence[str]],
    goals: Sequence[Sequence[int]],
    joint_states: np.ndarray,
    next_local: np.ndarray,
    live_reward,
    homogeneous: bool,
    description: str,
) -> World:
    """Hand the joint tables to :meth:`World.from_tables` (which validates Section 2).

    Parameters
    ----------
    next_local : numpy.ndarray of int, shape (S, A, n)
        Local-state index of every agent after joint action ``a`` in joint state ``s``.
    live_reward : Fraction or object array broadcastable to (S, A, n)
        Background reward ``R_B^i`` of a non-terminated agent; terminated
        agents get 0 (agent-level termination, Section 2).
    """
    sizes = [len(ls) for ls in local_states]
    return world_from_next_state(
        name=name, local_states=local_states, actions=actions, goals=goals, joint_states=joint_states,
        next_state=state_indices(joint_states, sizes, next_local), live_reward=live_reward,
        homogeneous=homogeneous, description=description,
    )


def world_from_next_state(
    *,
    name: str,
    local_states: Sequence[Sequence],
    actions: Sequence[Sequence[str]],
    goals: Sequence[Sequence[int]],
    joint_states: np.ndarray,
    next_state: np.ndarray,
    live_reward,
    homogeneous: bool,
    description: str,
) -> World:
    """:func:`assemble_world` from the transition table ``next_state`` (S, A) instead of local states."""
    terminated = np.zeros(joint_states.shape, dtype=bool)
    for i, gs in enumerate(goals):
        terminated[:, i] = np.isin(joint_states[:, i], np.asarray(gs, dtype=np.int64))
    shape = (*next_state.shape, len(local_states))
    unpaid = np.broadcast_to(terminated[:, None, :], shape)  # a view: no (S, A, n) mask is materialised
    step = as_fraction(live_reward) if np.ndim(live_reward) == 0 else None
    if step is not None and abs(step.numerator) < 2**62:  # one rational for all: integer tables, no objects
        dtype = smallest_int_dtype(-abs(step.numerator), abs(step.numerator))  # World's compact dtype, built so
        reward, denominator = np.full(shape, step.numerator, dtype=dtype), step.denominator
        np.copyto(reward, dtype(0), where=unpaid)
    else:
        reward, denominator = np.empty(shape, dtype=object), 1
        reward[...] = live_reward
        reward[unpaid] = Fraction(0)
    return World.from_tables(
        name=name,
        local_states=local_states,
        actions=actions,
        goals=goals,
        joint_states=joint_states,
        next_state=next_state,
        background_reward=reward,
        homogeneous=homogeneous,
        description=description,
        reward_denominator=denominator,
    )


def cell_world(
    *,
    name: str,
    local_states: Sequence[Sequence],
    local_cells: Sequence[np.ndarray],
    proposals: Sequence[np.ndarray],
    actions: Sequence[Sequence[str]],
    goals: Sequence[Sequence[int]],
    step_reward: Fraction,
    exclusive: bool,
    homogeneous: bool,
    description: str,
    max_joint_states: int,
) -> World:
    """A world of agents that each occupy one cell (grid, ring), built from local tables.

    Parameters
    ----------
    local_cells : per agent, int array (L_i,)
        Cell of each local state.
    proposals : per agent, int array (L_i, B_i)
        Local state agent ``i`` reaches with local action ``b`` if nobody is in
        the way.  Terminated states must propose themselves.
    exclusive : bool
        Agents block each other: valid joint states have pairwise different
        cells and moves are resolved by :func:`~golemm_verify.core.worlds._moves.resolve_moves`.
        Otherwise the agents do not interact and the joint state space is the product.
    step_reward : Fraction
        Reward of every non-terminated agent on every step.

    The number of joint states is computed exactly and checked with
    :func:`~golemm_verify.core.world.check_size` before anything is enumerated.
    """
    sizes = [len(ls) for ls in local_states]
    n_actions = math.prod(len(a) for a in actions)
    n_states = exclusive_joint_state_count(local_cells) if exclusive else math.prod(sizes)
    check_size(n_states, n_actions, len(sizes), max_joint_states=max_joint_states, what=name,
               reward_bytes=numerator_bytes(step_reward))
    check_product_encodable(sizes, name)
    if n_states == 0:
        raise MalformedWorldError(f"world {name} has no valid joint state")
    joint_states = exclusive_joint_states(local_cells) if exclusive else product_joint_states(sizes)
    joint_actions = joint_action_table([len(a) for a in actions])
    strides = np.array([math.prod(sizes[i + 1 :]) for i in range(len(sizes))], dtype=np.int64)
    codes = joint_states @ strides
    next_state = np.empty((len(joint_states), n_actions), dtype=np.int32 if n_states < 2**31 else np.int64)
    if not HAVE_NUMBA or _cell_successors(joint_states, joint_actions, *_padded(local_cells, proposals), codes,
                                          _code_lookup(codes, math.prod(sizes)), strides, exclusive,
                                          next_state)[0] >= 0:
        # the reference (numpy, in chunks), which also names a successor that is no joint state
        rows = max(1, BUILD_CHUNK // max(n_actions * len(sizes), 1))
        for start in range(0, len(joint_states), rows):  # bounded temporaries: one chunk of joint states at a time
            chunk = joint_states[start:start + rows]
            next_local = _next_local(chunk, joint_actions, local_cells, proposals, exclusive)
            next_state[start:start + rows] = state_indices(joint_states, sizes, next_local, codes)
    return world_from_next_state(
        name=name,
        local_states=local_states,
        actions=actions,
        goals=goals,
        joint_states=joint_states,
        next_state=next_state,
        live_reward=step_reward,
        homogeneous=homogeneous,
        description=description,
    )


#: (joint state, joint action, agent) entries of one chunk of :func:`cell_world`'s temporaries.
BUILD_CHUNK = 2**22


def _code_lookup(codes: np.ndarray, n_codes: int) -> np.ndarray:
    """``lookup[code] = s`` (-1 for codes of no joint state) when the product of local-state counts is at most
    four times the joint states (or 2**22); else empty, and :func:`_cell_successors` searches ``codes``."""
    if n_codes > max(4 * len(codes), 2**22):
        return np.zeros(0, dtype=np.int32)
    dtype = np.int32 if len(codes) < 2**31 else np.int64
    lookup = np.full(n_codes, -1, dtype=dtype)
    lookup[codes] = np.arange(len(codes), dtype=dtype)
    return lookup


def _padded(local_cells, proposals) -> tuple[np.ndarray, np.ndarray]:
    """Per-agent local tables as two padded int64 arrays, (n, L) cells and (n, L, B) proposals."""
    n = len(local_cells)
    cells = np.zeros((n, max(len(c) for c in local_cells)), dtype=np.int64)
    shapes = [np.shape(p) for p in proposals]
    moves = np.zeros((n, max(s[0] for s in shapes), max(s[1] for s in shapes)), dtype=np.int64)
    for i in range(n):
        cells[i, :len(local_cells[i])] = local_cells[i]
        moves[i, :shapes[i][0], :shapes[i][1]] = proposals[i]
    return cells, moves


@njit
def _cell_successors(joint_states, joint_actions, cells_of, proposal, codes, lookup, strides, exclusive, out):
    """:func:`_next_local` and :func:`state_indices` fused, one (s, a) at a time with no temporaries:
    ``out[s, a] = P(s, a)``.  Returns ``(-1, -1)``, or the first ``(s, a)`` whose successor is no joint state
    (the caller then runs the reference, which names it)."""  # pragma: no cover - compiled
    n = joint_states.shape[1]
    cell = np.empty(n, dtype=np.int64)
    proposed = np.empty(n, dtype=np.int64)
    target = np.empty(n, dtype=np.int64)
    final = np.empty(n, dtype=np.int64)
    revert = np.zeros(n, dtype=np.bool_)
    for s in range(joint_states.shape[0]):
        for i in range(n):
            cell[i] = cells_of[i, joint_states[s, i]]
        for a in range(joint_actions.shape[0]):
            for i in range(n):
                proposed[i] = proposal[i, joint_states[s, i], joint_actions[a, i]]
                target[i] = cells_of[i, proposed[i]]
                final[i] = target[i]
            if exclusive:
                resolve_row(cell, final, revert)
            code = 0
            for i in range(n):
                code += (proposed[i] if final[i] == target[i] else joint_states[s, i]) * strides[i]
            if len(lookup):
                k = lookup[code]
                if k < 0:
                    return s, a
            else:
                k = np.searchsorted(codes, code)
                if k >= len(codes) or codes[k] != code:
                    return s, a
            out[s, a] = k
    return -1, -1


def _next_local(joint_states, joint_actions, local_cells, proposals, exclusive: bool) -> np.ndarray:
    """(s, A, n) local states after every joint action from the rows of ``joint_states`` (conflict rule applied)."""
    n = joint_states.shape[1]
    proposed = np.stack(
        [np.asarray(proposals[i])[joint_states[:, i][:, None], joint_actions[:, i][None, :]] for i in range(n)],
        axis=-1,
    )  # (s, A, n)
    if not exclusive:
        return proposed
    cells = np.stack([np.asarray(local_cells[i])[joint_states[:, i]] for i in range(n)], axis=-1)[:, None, :]
    targets = np.stack([np.asarray(local_cells[i])[proposed[..., i]] for i in range(n)], axis=-1)
    final = resolve_moves(cells, targets)
    return np.where(final == targets, proposed, joint_states[:, None, :])
