"""The one conflict rule shared by every builder whose agents block each other.

Section 4 of the paper states the grid dynamics only informally: "agents cannot
occupy the same position or pass through each other".  This module fixes one
precise, permutation-symmetric reading of that sentence and is used by both the
grid world (:mod:`golemm_verify.core.worlds.grid`) and the shared ring
(:func:`golemm_verify.core.worlds.ring.ring_world` with ``shared_ring=True``), so
both worlds resolve collisions identically.

The rule (simultaneous moves, reverted to a fixpoint)
-----------------------------------------------------
1. Every agent proposes a *target* cell at the same time.  A terminated agent,
   an agent taking its stay action (``STAY``/``WAIT``), and an agent whose move
   is blocked by a wall or the grid's edge target their *own* cell.
2. Repeat until nothing changes: every agent that still moves and whose target
   is also the target of another agent, or who would swap cells with another
   agent (``target_i == cell_j`` and ``target_j == cell_i``), is reverted: its
   target becomes its own cell.  Reverting can create new conflicts (an agent
   that followed a reverted agent now targets an occupied cell), hence the
   fixpoint.  Each round reverts at least one agent, so there are at most ``n``
   rounds.

Consequences, all deliberate:

* two agents targeting one empty cell both stay;
* an agent moving into a cell whose occupant stays (terminated, waiting, or
  itself blocked) stays; in a chain whose head is blocked, everyone behind it
  stays;
* an agent may *follow* another one into the cell it vacates in the same step;
* a rotation of three or more agents around a cycle of cells (each moving into
  the next one's cell, no shared target, no pairwise swap) is allowed.  On a
  grid such cycles have length >= 4; on a ring of ``k`` cells all ``k`` agents
  may rotate when ``k >= 3``.
"""

from __future__ import annotations

import numpy as np

from .._jit import HAVE_NUMBA, njit

#: below this many (row, agent) entries the numpy version is used: loading the compiled kernel costs
#: about 0.3 s per process, more than the whole rule on a two-agent grid
SMALL = 2**20


def resolve_moves(cells, targets) -> np.ndarray:
    """Cells the agents end up in under the conflict rule of this module.

    Parameters
    ----------
    cells : array_like of int, shape (..., n)
        Current cell of every agent; cells of one joint state must be distinct
        (valid joint states never put two agents on one cell).
    targets : array_like of int, shape (..., n)
        Proposed cell of every agent (its own cell when it does not move).
        ``cells`` and ``targets`` are broadcast against each other.

    Returns
    -------
    numpy.ndarray of int64, shape (..., n)
        Final cells: ``targets`` where the move survives, ``cells`` where it was
        reverted.  Leading axes are independent joint states/actions.

    Examples
    --------
    >>> resolve_moves([0, 2], [1, 1]).tolist()      # both target cell 1: both stay
    [0, 2]
    >>> resolve_moves([0, 1], [1, 0]).tolist()      # swap: forbidden
    [0, 1]
    >>> resolve_moves([0, 1, 2], [1, 2, 2]).tolist()  # head stays: the chain stays
    [0, 1, 2]
    >>> resolve_moves([0, 1], [1, 2]).tolist()      # following is allowed
    [1, 2]
    """
    cells, targets = np.broadcast_arrays(
        np.asarray(cells, dtype=np.int64), np.asarray(targets, dtype=np.int64)
    )
    if not HAVE_NUMBA or cells.ndim == 0 or cells.size < SMALL:
        return resolve_moves_numpy(cells, targets)
    n = cells.shape[-1]
    flat_cells = np.ascontiguousarray(cells).reshape(-1, n)
    final = np.ascontiguousarray(targets).reshape(-1, n).copy()
    _resolve_rows(flat_cells, final)
    return final.reshape(cells.shape)


@njit
def _resolve_rows(cells, final):  # pragma: no cover - compiled (the numpy version is the reference)
    """:func:`resolve_moves_numpy`'s rounds, one row (joint state and action) at a time, in place."""
    revert = np.zeros(cells.shape[1], dtype=np.bool_)
    for r in range(cells.shape[0]):
        resolve_row(cells[r], final[r], revert)


@njit
def resolve_row(cells, final, revert):  # pragma: no cover - compiled
    """The rule's rounds on one joint state and action: ``final`` (the targets) reverted in place to the fixpoint.

    ``revert`` is scratch space of length n."""
    n = len(cells)
    while True:
        changed = False
        for i in range(n):
            revert[i] = False
            if final[i] == cells[i]:
                continue
            for j in range(n):
                if j != i and (final[i] == final[j] or (final[i] == cells[j] and final[j] == cells[i])):
                    revert[i] = True
                    changed = True
                    break
        if not changed:
            return
        for i in range(n):
            if revert[i]:
                final[i] = cells[i]


def resolve_moves_numpy(cells, targets) -> np.ndarray:
    """The rule of :func:`resolve_moves` with numpy temporaries over all rows at once (the reference)."""
    cells, final = np.broadcast_arrays(
        np.asarray(cells, dtype=np.int64), np.asarray(targets, dtype=np.int64)
    )
    final = final.copy()
    n = cells.shape[-1]
    other = ~np.eye(n, dtype=bool)
    while True:
        shared = ((final[..., :, None] == final[..., None, :]) & other).any(axis=-1)
        swap = (
            (final[..., :, None] == cells[..., None, :])
            & (final[..., None, :] == cells[..., :, None])
            & other
        ).any(axis=-1)
        revert = (shared | swap) & (final != cells)
        if not revert.any():
            return final
        final = np.where(revert, cells, final)
