"""World builders: the paper's example worlds and random valid worlds.

* :func:`ring_world` -- the two-agent ring world of Figure 1 (Section 3.1);
* :func:`grid_world`, :func:`grid_task` -- the grid world and its tasks (Section 4);
* :func:`random_world` -- random coupled worlds valid by construction (Section 2).

Grid and shared-ring agents block each other by one rule, :func:`resolve_moves`.
"""

from ._moves import resolve_moves
from .grid import (
    GRID_ACTIONS,
    free_cells,
    grid_joint_state_count,
    grid_task,
    grid_world,
    random_goal_cells,
)
from .random import random_world
from .ring import RING_ACTIONS, default_ring_goals, ring_world

__all__ = [
    "GRID_ACTIONS",
    "RING_ACTIONS",
    "default_ring_goals",
    "free_cells",
    "grid_joint_state_count",
    "grid_task",
    "grid_world",
    "random_goal_cells",
    "random_world",
    "resolve_moves",
    "ring_world",
]
