"""One dynamics of a scope with its reward values left symbolic (issue 23).

A *dynamics* is everything of a scope's instance but the reward values: for a local-dynamics scope the table
``next[x, a]`` (goals, termination and the conflict rule follow from it); for a cell-world scope the board and
the goal placement.  Its *parameters* are the reward values the scope draws from an alphabet:

* local-dynamics scopes: one step reward ``r(x,a)`` per live local state ``x`` and action ``a`` whose move stays
  live (the rewards of goal-entering steps are never paid, Section 2), shared by the agents of a two-agent scope
  as the scope shares them; under the ``same-cell-or-swap`` rule one step reward ``r``;
* cell-world scopes: one step reward ``r`` (the scopes' -1);
* both: one terminal reward per goal and task, ``M1(g)`` and ``M2(g)`` (the same for every agent).

The instance is built once, by the scope's own builder, at a *tag point* where every step parameter has its
own value; every reward the world pays is then read back as the parameter whose tag it carries.  So the
parametric model and the finite-alphabet worlds come from the same code, and :meth:`ParametricDynamics.instance`
builds the ordinary instance at any rational point (the witnesses' replay).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from fractions import Fraction
from functools import cache, cached_property

import numpy as np

from ...core.errors import GolemmError, InvalidWorldError
from ...core.world import Task, World
from ..catalogue import (
    CellScope,
    LocalScope,
    _board_symmetries,
    build_local_tables,
    get_scope,
)


class ParametricError(GolemmError):
    """A parametric scope or dynamics that cannot be built or decided."""


@dataclass(frozen=True)
class ParametricDynamics:
    """One canonical dynamics of a scope: the world's tables with its rewards as parameters.

    ``key`` identifies the dynamics inside its scope (``next`` digits, or ``(board, goals)``);
    ``names`` are the parameters, steps first, then M1's and M2's terminal rewards.
    """

    scope_name: str
    key: tuple
    names: tuple[str, ...]
    step_names: tuple[str, ...]
    goal_names: tuple[tuple[str, ...], tuple[str, ...]]  # (M1, M2): per goal of the scope, the parameter
    tag_world: World
    _builder: object  # (step values by name, t1 values, t2 values) -> (World, Task, Task)
    #: The fixed background reward of goal-entering moves (the scope fixes them: never paid when the move
    #: terminates, but paid when a conflict rule reverts the move and the agent stays live), or None.
    fixed_step: Fraction | None = None

    # ------------------------------------------------------------------ instances at a point
    def instance(self, point: Mapping[str, Fraction]) -> tuple[World, Task, Task]:
        """The ordinary instance at a rational ``point`` (every parameter named); raises InvalidWorldError
        when the point breaks Section 2 (a live cycle whose team reward is not negative)."""
        missing = [n for n in self.names if n not in point]
        if missing:
            raise ParametricError(f"the point names no value for the parameters {', '.join(missing)}")
        values = {n: Fraction(point[n]) for n in self.names}
        return self._builder(values)

    @property
    def label(self) -> str:
        return dynamics_label(self.key)

    # ------------------------------------------------------------------ the symbolic reward tables
    @cached_property
    def step_param(self) -> np.ndarray:
        """(S, A, n) int: index into :attr:`step_names` of the background reward agent ``i`` is paid on
        ``(s, a)``, or -1 where none is paid (terminated, or terminating on the step)."""
        w = self.tag_world
        paid = ~w.terminated[:, None, :] & (w.terminates_at < 0)
        values = w.background_reward
        lookup = {_step_tag(k): k for k in range(len(self.step_names))}
        if self.fixed_step is not None:
            lookup[self.fixed_step] = FIXED
        out = np.full(paid.shape, -1, dtype=np.int64)
        for s, a, i in zip(*np.nonzero(paid), strict=True):
            v = values[s, a, i]
            if v not in lookup:
                raise ParametricError(f"dynamics {self.label}: the reward {v} paid at {(s, a, i)} carries no tag")
            out[s, a, i] = lookup[v]
        return out

    @cached_property
    def paid_steps(self) -> tuple[int, ...]:
        """Step parameters the world actually pays somewhere (the others bound no reward)."""
        return tuple(sorted({int(k) for k in self.step_param.ravel() if k >= 0}))

    @property
    def pays_fixed_step(self) -> bool:
        """Some reverted goal-entering move pays :attr:`fixed_step`."""
        return bool((self.step_param == FIXED).any())

    def goal_param(self, task: int) -> list[list[int]]:
        """Per agent and goal index of the world: the parameter index (into :attr:`names`) of task ``task``'s
        terminal reward (0 = M1, 1 = M2)."""
        w = self.tag_world
        names = self.goal_names[task]
        offset = len(self.step_names) + task * len(names)
        cells = _goal_cells(self, w)
        return [[offset + cells[i][k] for k in range(len(w.goals[i]))] for i in range(w.n_agents)]


def dynamics_label(key) -> str:
    """The readable name of a dynamics's key (reports and records name dynamics by it)."""
    if isinstance(key[0], str):
        board, goals = key
        return f"{board} goals={[list(g) for g in goals]}"
    return f"next={list(key)}"


#: :attr:`ParametricDynamics.step_param` of an entry that pays :attr:`ParametricDynamics.fixed_step`.
FIXED = -2


def _step_tag(k: int) -> Fraction:
    """The value of step parameter ``k`` at the tag point: distinct, negative (so the tag world is valid), and
    never a scope's fixed value (those are -1 and -2; tags start at -3)."""
    return Fraction(-(k + 3))


def _goal_cells(dyn: ParametricDynamics, world: World) -> list[list[int]]:
    """Per agent and goal index: the position of that goal in the scope's goal list (``goal_names`` order).

    The builders list every agent's terminal rewards in the order of its goals: a local scope's goals ``0 ..
    K-1``; a ring's goal cells sorted, a grid's goal cells as placed (:meth:`CellScope.build_rewards`).
    """
    if isinstance(dyn.key[0], str):
        board, goals = dyn.key
        union = sorted(set().union(*goals))
        per_agent = [sorted(g) for g in goals] if board.startswith("ring") else [list(goals[0])] * world.n_agents
        return [[union.index(c) for c in cells] for cells in per_agent]
    return [list(range(len(world.goals[i]))) for i in range(world.n_agents)]


# ====================================================================== the dynamics of a scope
def _local_dynamics(scope: LocalScope, nxt_digits: tuple[int, ...]) -> ParametricDynamics:
    L, K, A = scope.n_live, scope.n_goals, scope.n_actions
    nxt = [[nxt_digits[x * A + a] for a in range(A)] for x in range(L)]
    if scope.rule == "same-cell-or-swap":
        step_names: tuple[str, ...] = ("r",)
        where = {(x, a): 0 for x in range(L) for a in range(A)}
    else:
        stays = [(x, a) for x in range(L) for a in range(A) if nxt[x][a] < L]
        step_names = tuple(f"r_{x}_{a}" for x, a in stays)
        where = {xa: k for k, xa in enumerate(stays)}
    goal_names = (tuple(f"M1_g{k}" for k in range(K)), tuple(f"M2_g{k}" for k in range(K)))
    unpaid = scope.steps[0]

    def builder(values, *, tag=False):
        step = [[(_step_tag(where[x, a]) if tag else values[step_names[where[x, a]]]) if (x, a) in where
                 else unpaid for a in range(A)] for x in range(L)]
        t1 = [Fraction(0) if tag else values[n] for n in goal_names[0]]
        t2 = [Fraction(0) if tag else values[n] for n in goal_names[1]]
        return build_local_tables(scope, nxt, step, t1, t2, name=f"{scope.name}#next={''.join(map(str, nxt_digits))}")

    world, _, _ = builder({}, tag=True)
    return ParametricDynamics(scope.name, tuple(nxt_digits), step_names + goal_names[0] + goal_names[1],
                              step_names, goal_names, world, builder, fixed_step=unpaid)


def _cell_dynamics(scope: CellScope, board: str, goals) -> ParametricDynamics:
    union = sorted(set().union(*goals))
    goal_names = (tuple(f"M1_c{c}" for c in union), tuple(f"M2_c{c}" for c in union))

    def builder(values, *, tag=False):
        r1 = {c: Fraction(0) if tag else values[n] for c, n in zip(union, goal_names[0], strict=True)}
        r2 = {c: Fraction(0) if tag else values[n] for c, n in zip(union, goal_names[1], strict=True)}
        return scope.build_rewards(board, goals, r1, r2, step_reward=_step_tag(0) if tag else values["r"])

    world, _, _ = builder({}, tag=True)
    return ParametricDynamics(scope.name, (board, goals), ("r",) + goal_names[0] + goal_names[1], ("r",),
                              goal_names, world, builder)


def _local_next_canonical(scope: LocalScope, digits: tuple[int, ...]) -> tuple[int, ...]:
    """The least next table over every relabeling of live states, actions and goals."""
    L, A = scope.n_live, scope.n_actions
    best = None
    for sigma, tau, pi in scope.group():
        cell_map = list(sigma) + [L + p for p in pi]
        out = [0] * (L * A)
        for x in range(L):
            for a in range(A):
                out[sigma[x] * A + tau[a]] = cell_map[digits[x * A + a]]
        t = tuple(out)
        best = t if best is None or t < best else best
    return best


@dataclass(frozen=True)
class DynamicsEnumeration:
    """A scope's canonical dynamics and what was refused."""

    scope_name: str
    raw: int
    canonical: int
    refused: dict[str, int]
    keys: tuple


@cache
def enumerate_dynamics(scope_name: str) -> DynamicsEnumeration:
    """Every canonical dynamics of ``scope_name``, in increasing order of its key; the dynamics whose world
    breaks Section 2 for every reward (a state from which no action sequence terminates everyone) are refused
    and counted by the error's name."""
    scope = get_scope(scope_name)
    refused: dict[str, int] = {}
    keys = []
    if isinstance(scope, LocalScope):
        radix, t = scope.n_cells, scope.n_transitions
        forms = sorted({_local_next_canonical(scope, d) for d in itertools.product(range(radix), repeat=t)})
        raw = radix ** t
    else:
        forms_set = set()
        raw = 0
        for board in scope.boards:
            for goals in scope.placements(board):
                raw += 1
                forms_set.add(_cell_canonical(scope, board, goals))
        forms = sorted(forms_set)
    for form in forms:
        try:
            _make(scope, form)
        except InvalidWorldError as exc:
            refused[type(exc).__name__] = refused.get(type(exc).__name__, 0) + 1
            continue
        keys.append(form)
    return DynamicsEnumeration(scope_name, raw, len(forms), dict(sorted(refused.items())), tuple(keys))


def _cell_canonical(scope: CellScope, board: str, goals) -> tuple:
    best = None
    for cell_map, perm in scope.relabelings(board):
        new = tuple(tuple(sorted(cell_map[c] for c in goals[perm[i]])) for i in range(scope.n_agents))
        key = (board, tuple((len(g), g) for g in new))
        if best is None or key < best[0]:
            best = (key, (board, new))
    return best[1]


def _make(scope, key) -> ParametricDynamics:
    if isinstance(scope, LocalScope):
        return _local_dynamics(scope, tuple(key))
    board, goals = key
    return _cell_dynamics(scope, board, tuple(tuple(g) for g in goals))


def dynamics(scope_name: str, key) -> ParametricDynamics:
    """The parametric dynamics ``key`` of ``scope_name`` (any next table or placement, canonical or not)."""
    return _make(get_scope(scope_name), key)


def iter_dynamics(scope_name: str) -> Iterator[ParametricDynamics]:
    for key in enumerate_dynamics(scope_name).keys:
        yield dynamics(scope_name, key)


__all__ = ["ParametricDynamics", "ParametricError", "DynamicsEnumeration", "enumerate_dynamics", "dynamics",
           "iter_dynamics", "_board_symmetries"]
