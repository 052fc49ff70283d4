"""Solutions: a task's ``Q*_M``, ``V*_M`` (Section 2) and a world value function's ``Q-bar*_M``,
``V-bar*_M`` (Definition 3), as float64 values or exact integer numerators over a denominator.

Both solvers return these (:mod:`golemm_verify.core.solve`, the plain reference, and
:mod:`golemm_verify.core.fastsolve`, the layered one); the file formats store them
(:mod:`golemm_verify.files.world_file`).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from functools import cached_property

import numpy as np

from .arithmetic import to_fraction_array
from .world import Task, World


class _ValueTables:
    """Readers shared by both solutions: ``q_raw`` / ``v_raw`` hold float64 values or integer
    numerators over ``denominator``; :attr:`q` and :attr:`v` give floats or Fractions."""

    q_raw: np.ndarray
    v_raw: np.ndarray
    denominator: int
    arithmetic: str

    @cached_property
    def q(self) -> np.ndarray:
        """``Q*[s, a]`` or ``Q-bar*[s, g, a]``: float64, or a read-only object array of Fractions in exact
        mode (built once per solution)."""
        return _read(self.q_raw, self.denominator, self.arithmetic)

    @cached_property
    def v(self) -> np.ndarray:
        """``V*[s]`` or ``V-bar*[s, g]``."""
        return _read(self.v_raw, self.denominator, self.arithmetic)

    @property
    def optimal_action_mask(self) -> np.ndarray:
        """Bool, shaped like ``q_raw``: ``a`` is optimal, ``Q(..., a) = V(...)`` (exact ties in exact mode)."""
        return self.q_raw == self.v_raw[..., None]

    @property
    def q_float(self) -> np.ndarray:
        return _read_float(self.q_raw, self.denominator)

    @property
    def v_float(self) -> np.ndarray:
        return _read_float(self.v_raw, self.denominator)


@dataclass(frozen=True, eq=False)
class TaskSolution(_ValueTables):
    """Optimal ``Q*_M(s, a)`` and ``V*_M(s)`` of one task (Section 2).

    ``q_raw`` / ``v_raw`` hold float64 values, or integer numerators over
    ``denominator`` in exact mode; read them through :attr:`q` and :attr:`v`.
    """

    world: World
    task: Task
    arithmetic: str
    q_raw: np.ndarray
    v_raw: np.ndarray
    denominator: int
    sweeps: int

    def optimal_actions(self, s: int) -> np.ndarray:
        """Joint actions ``a`` with ``Q*(s, a) = V*(s)`` (exact ties)."""
        return np.flatnonzero(self.q_raw[s] == self.v_raw[s])


@dataclass(frozen=True, eq=False)
class WVFSolution(_ValueTables):
    """Optimal world value function ``Q-bar*_M(s, g, a)`` and ``V-bar*_M(s, g)`` (Definition 3).

    Solved with the extended reward of Definitions 1-2 for the given ``penalty``
    (``R~_min``).
    """

    world: World
    task: Task
    penalty: Fraction
    arithmetic: str
    q_raw: np.ndarray
    v_raw: np.ndarray
    denominator: int
    sweeps: int

    def optimal_actions(self, s: int, g: int) -> np.ndarray:
        """Joint actions ``a`` with ``Q-bar*(s, g, a) = V-bar*(s, g)`` (exact ties)."""
        return np.flatnonzero(self.q_raw[s, g] == self.v_raw[s, g])


def _read(raw: np.ndarray, denominator: int, arithmetic: str) -> np.ndarray:
    if arithmetic == "float":
        return raw
    out = to_fraction_array(raw, denominator)
    out.flags.writeable = False
    return out


def _read_float(raw: np.ndarray, denominator: int) -> np.ndarray:
    if raw.dtype == np.float64:
        return raw
    return np.asarray(raw, dtype=np.float64) / denominator
