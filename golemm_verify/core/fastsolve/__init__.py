"""Fast exact world value functions: the layered solver (Theorems 6 and 7 as speed-ups).

``solve_wvf_layered`` returns a :class:`LayeredWVF` (``V-bar*`` by layer,
``Q-bar*`` on demand); :func:`golemm_verify.core.solve.solve_wvf` with
``method="fast"`` returns the same values as a full ``WVFSolution``.
"""

from ..symmetry import require_symmetry, symmetry_problem
from .solver import (
    LayeredWVF,
    TaskLayers,
    UnsupportedBySolverError,
    exclusive_memory_estimate,
    largest_fitting,
    layered_memory_estimate,
    layers_of,
    solve_task_layered,
    solve_wvf_layered,
    steps_bound,
    task_layers,
)

__all__ = [
    "LayeredWVF",
    "TaskLayers",
    "UnsupportedBySolverError",
    "exclusive_memory_estimate",
    "largest_fitting",
    "layered_memory_estimate",
    "layers_of",
    "require_symmetry",
    "solve_task_layered",
    "solve_wvf_layered",
    "steps_bound",
    "symmetry_problem",
    "task_layers",
]
