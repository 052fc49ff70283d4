"""Bounded-exhaustive scopes: every world up to a small size, one per isomorphism class (issue 16).

A *scope* is a named, finite set of instances ``(world, M1, M2)``.  Its
instances are enumerated in a fixed *canonical order*, one per isomorphism
class, so that "a claim holds on scope S" means it holds on every world of S
(SmallCheck/Korat-style bounded-exhaustive testing), and the first
counterexample in canonical order is minimal in that order and does not depend
on any generator's version.

Two families of scopes:

*Local-dynamics scopes* (``1a-L2-K2-A2``, ``2a-L1-K2-A2-same-cell``, ...).
    Every agent has the local states ``0 .. L-1`` (live) and ``L .. L+K-1``
    (its goals ``G^i``, absorbing), ``A`` actions and a deterministic local
    dynamics ``next[x, a]`` (every table of ``(L+K)^(L A)``), the background
    reward ``step[x, a]`` of a live agent drawn from a named set, and two tasks
    whose terminal rewards ``R_hat(g)`` come from a named set.  With two agents
    both share the local dynamics (homogeneous agents) and the tasks give both
    the same terminal rewards; the local states are cells and a *conflict rule*
    couples the agents: ``none`` (the product), ``same-cell`` / ``same-cell-soft``
    (the Hypothesis strategies' exclusive cells, :mod:`golemm_verify.instances.strategies`:
    a move into a cell another agent ends in is reverted, joint states with two
    agents on one cell removed / kept), ``same-cell-or-swap`` (the grid and
    shared-ring rule of :mod:`golemm_verify.core.worlds._moves`).  Under every
    rule a terminated agent keeps its cell and blocks it.  Worlds are built by
    the same code as the strategies' (``strategies.random_worlds._build``) and the ring/grid
    builders (``worlds._tables.cell_world``), and validated by
    :class:`~golemm_verify.core.world.World`.

*Cell-world scopes* (``2a-rings-grids``, ``3a-rings-grids``).
    Every goal placement on the shared rings of 2 and 3 cells and on the 2x2
    and 3x1 grids (:func:`~golemm_verify.core.worlds.ring_world`,
    :func:`~golemm_verify.core.worlds.grid_world`), with every pair of terminal
    rewards per goal cell from a named set.

Reductions, each counted: background rewards of steps that terminate the agent
are never paid (Section 2; :class:`~golemm_verify.core.world.World`), so they are
fixed to the first value of the set; one instance per isomorphism class
(relabel live states, actions, goals; for cell worlds the symmetries of the
ring or grid and the agents); classes whose world breaks an assumption of
Section 2 are refused before any claim is checked, counted by the name of the
error :class:`~golemm_verify.core.world.World` raises.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass
from fractions import Fraction
from functools import cache

import numpy as np

from ..core.errors import GolemmError, InvalidWorldError
from ..core.world import Task, World

#: Named reward sets of the scopes.
STEP_REWARD_SETS = {"step(-1,-2)": (Fraction(-1), Fraction(-2)), "step(-1)": (Fraction(-1),)}
TERMINAL_REWARD_SETS = {"terminal(-1,0,1)": (Fraction(-1), Fraction(0), Fraction(1)),
                        "terminal(0,1)": (Fraction(0), Fraction(1))}
#: Conflict rules of two-agent local-dynamics scopes (see the module docstring).
CONFLICT_RULES = ("none", "same-cell", "same-cell-soft", "same-cell-or-swap")
#: Largest number of raw encodings decoded at once while enumerating.
_CHUNK = 1 << 18


class ScopeError(GolemmError):
    """An unknown or malformed scope name."""


# ====================================================================== local-dynamics scopes
@dataclass(frozen=True)
class LocalScope:
    """``n`` agents with one shared local dynamics of ``L`` live states, ``K`` goals, ``A`` actions."""

    n_agents: int
    n_live: int
    n_goals: int
    n_actions: int
    step_set: str
    terminal_set: str
    rule: str = "none"

    @property
    def name(self) -> str:
        base = f"{self.n_agents}a-L{self.n_live}-K{self.n_goals}-A{self.n_actions}"
        if self.n_agents > 1:
            base += f"-{self.rule}"
        defaults = _default_sets(self.n_agents)
        if (self.step_set, self.terminal_set) != defaults:
            base += f"-{self.step_set}-{self.terminal_set}"
        return base

    @property
    def steps(self) -> tuple[Fraction, ...]:
        return STEP_REWARD_SETS[self.step_set]

    @property
    def terminals(self) -> tuple[Fraction, ...]:
        return TERMINAL_REWARD_SETS[self.terminal_set]

    @property
    def n_cells(self) -> int:
        return self.n_live + self.n_goals

    @property
    def n_transitions(self) -> int:
        return self.n_live * self.n_actions

    def radices(self) -> tuple[int, ...]:
        """Digits of an encoding: next[x, a], step[x, a] (row-major), then R_hat_M1(g), R_hat_M2(g)."""
        t = self.n_transitions
        return (self.n_cells,) * t + (len(self.steps),) * t + (len(self.terminals),) * (2 * self.n_goals)

    @property
    def raw_count(self) -> int:
        """Every table, before any reduction."""
        return math.prod(self.radices())

    def definition(self) -> str:
        agents = "1 agent" if self.n_agents == 1 else (
            f"{self.n_agents} agents sharing one local dynamics (homogeneous), conflict rule {self.rule}")
        return (f"{agents}; local states: {self.n_live} live, {self.n_goals} goal(s) (absorbing); "
                f"{self.n_actions} action(s); every deterministic local dynamics; live step rewards from "
                f"{_fmt_set(self.steps)}; terminal rewards of M1 and M2 from {_fmt_set(self.terminals)}"
                + (" (the same for every agent)" if self.n_agents > 1 else ""))

    def group(self) -> list[tuple[tuple[int, ...], tuple[int, ...], tuple[int, ...]]]:
        """Relabelings (sigma on live states, tau on actions, pi on goals)."""
        return list(itertools.product(itertools.permutations(range(self.n_live)),
                                      itertools.permutations(range(self.n_actions)),
                                      itertools.permutations(range(self.n_goals))))

    def relabel(self, digits: np.ndarray, perm) -> np.ndarray:
        """Encodings (rows of ``digits``) of the instances relabeled by ``perm = (sigma, tau, pi)``."""
        sigma, tau, pi = perm
        L, A, K, t = self.n_live, self.n_actions, self.n_goals, self.n_transitions
        cell_map = np.array(list(sigma) + [L + p for p in pi], dtype=np.int64)
        out = np.empty_like(digits)
        for x in range(L):
            for a in range(A):
                old, new = x * A + a, sigma[x] * A + tau[a]
                out[:, new] = cell_map[digits[:, old]]
                out[:, t + new] = digits[:, t + old]
        for k in range(K):
            out[:, 2 * t + pi[k]] = digits[:, 2 * t + k]
            out[:, 2 * t + K + pi[k]] = digits[:, 2 * t + K + k]
        return out

    def unpaid_fixed(self, digits: np.ndarray) -> np.ndarray:
        """Rows whose step rewards on goal-entering transitions are the first value (they are never paid)."""
        t = self.n_transitions
        enters = digits[:, :t] >= self.n_live
        return ~(enters & (digits[:, t:2 * t] != 0)).any(axis=1)

    def build(self, digits) -> tuple[World, Task, Task]:
        """The instance of one encoding (raises InvalidWorldError when it breaks Section 2)."""
        return _build_local(self, tuple(int(d) for d in digits))


def _default_sets(n_agents: int) -> tuple[str, str]:
    return ("step(-1,-2)", "terminal(-1,0,1)") if n_agents == 1 else ("step(-1)", "terminal(0,1)")


def _fmt_set(values) -> str:
    return "{" + ", ".join(str(v) for v in values) + "}"


def _encode(digits: np.ndarray, radices: tuple[int, ...]) -> np.ndarray:
    """Mixed-radix integers, most significant digit first: integer order = lexicographic order."""
    code = np.zeros(len(digits), dtype=np.int64)
    for j, r in enumerate(radices):
        code = code * r + digits[:, j]
    return code


def _decode(codes: np.ndarray, radices: tuple[int, ...]) -> np.ndarray:
    out = np.empty((len(codes), len(radices)), dtype=np.int64)
    rest = codes.copy()
    for j in range(len(radices) - 1, -1, -1):
        out[:, j] = rest % radices[j]
        rest //= radices[j]
    return out


def canonical_codes(scope: LocalScope, digits: np.ndarray) -> np.ndarray:
    """The canonical code of each row: the least encoding over every relabeling."""
    radices = scope.radices()
    best = None
    for perm in scope.group():
        code = _encode(scope.relabel(digits, perm), radices)
        best = code if best is None else np.minimum(best, code)
    return best


def _local_canonical(scope: LocalScope) -> tuple[np.ndarray, int]:
    """(canonical codes in increasing order, raw encodings left after fixing unpaid rewards)."""
    radices = scope.radices()
    if math.prod(radices) >= 2**62:
        raise ScopeError(f"scope {scope.name} is too large to enumerate")
    keep, reduced = [], 0
    for start in range(0, scope.raw_count, _CHUNK):
        codes = np.arange(start, min(start + _CHUNK, scope.raw_count), dtype=np.int64)
        digits = _decode(codes, radices)
        fixed = scope.unpaid_fixed(digits)
        digits, codes = digits[fixed], codes[fixed]
        reduced += len(codes)
        keep.append(codes[canonical_codes(scope, digits) == codes])
    return np.concatenate(keep), reduced


def _build_local(scope: LocalScope, digits: tuple[int, ...]) -> tuple[World, Task, Task]:
    L, K, A, t = scope.n_live, scope.n_goals, scope.n_actions, scope.n_transitions
    nxt = [[digits[x * A + a] for a in range(A)] for x in range(L)]
    step = [[scope.steps[digits[t + x * A + a]] for a in range(A)] for x in range(L)]
    t1 = [scope.terminals[d] for d in digits[2 * t:2 * t + K]]
    t2 = [scope.terminals[d] for d in digits[2 * t + K:2 * t + 2 * K]]
    return build_local_tables(scope, nxt, step, t1, t2, name=f"{scope.name}#" + "".join(map(str, digits)))


def build_local_tables(scope: LocalScope, nxt, step, t1, t2, *, name: str) -> tuple[World, Task, Task]:
    """The instance of a local-dynamics scope from explicit tables: ``nxt[x][a]`` (a cell), ``step[x][a]`` (any
    rational; the rewards of goal-entering steps are never paid), terminal rewards ``t1[k]``, ``t2[k]`` of M1, M2.

    Raises InvalidWorldError when the instance breaks Section 2.  The parametric scopes build every reward
    vector of one dynamics through this function, so both modes check the same worlds.
    """
    from ..instances.strategies.random_worlds import _build, _Spec

    L, K, A, n = scope.n_live, scope.n_goals, scope.n_actions, scope.n_agents
    cells = L + K
    goals = tuple(range(L, cells))
    if scope.rule == "same-cell-or-swap":
        from ..core.worlds._tables import cell_world

        if len(set(step[x][a] for x in range(L) for a in range(A))) != 1:
            raise ScopeError("the same-cell-or-swap rule takes one step reward")  # pragma: no cover
        proposals = np.array([nxt[x] for x in range(L)] + [[g] * A for g in goals], dtype=np.int64)
        world = cell_world(
            name=name, local_states=[tuple(range(cells))] * n,
            local_cells=[np.arange(cells, dtype=np.int64)] * n, proposals=[proposals] * n,
            actions=[tuple(_action_labels(A))] * n, goals=[goals] * n, step_reward=step[0][0],
            exclusive=True, homogeneous=n > 1, description=scope.definition(), max_joint_states=10_000)
    else:
        exclusive = frozenset() if scope.rule == "none" else frozenset(range(cells))
        parent = tuple([nxt[x][0] for x in range(L)] + list(goals))
        alt = tuple(tuple(tuple([nxt[x][a] for x in range(L)] + list(goals)) for a in range(1, A)))
        overrides = []
        for joint in itertools.product(range(cells), repeat=n):
            for acts in itertools.product(range(A), repeat=n):
                for i in range(n):
                    if joint[i] < L and step[joint[i]][acts[i]] != scope.steps[0]:
                        overrides.append(((joint, acts, i), step[joint[i]][acts[i]]))
        spec = _Spec(
            n=n, k=(cells,) * n, goals=(goals,) * n, n_actions=(A,) * n, parent=(parent,) * n,
            alt=(alt,) * n, cost=(scope.steps[0],) * n, exclusive=exclusive, hard=scope.rule == "same-cell",
            gadget_agents=frozenset(), blocked=(None,) * n, homogeneous=n > 1,
            reward_overrides=tuple(overrides), keep_rewards=True)
        built = _build(spec)
        world = dataclasses.replace(built, name=name, description=scope.definition())
    return world, Task((tuple(t1),) * n, name="M1"), Task((tuple(t2),) * n, name="M2")


def _action_labels(n_actions: int) -> list[str]:
    return ["home"] + [f"alt{j}" for j in range(1, n_actions)]


# ====================================================================== cell-world scopes
@dataclass(frozen=True)
class CellScope:
    """Every goal placement on small shared rings and grids, ``n`` agents, every task pair from a set."""

    n_agents: int
    board: str
    terminal_set: str = "terminal(0,1)"

    @property
    def boards(self) -> tuple[str, ...]:
        return (self.board,)

    @property
    def name(self) -> str:
        return f"{self.n_agents}a-{self.board}"

    @property
    def terminals(self) -> tuple[Fraction, ...]:
        return TERMINAL_REWARD_SETS[self.terminal_set]

    def definition(self) -> str:
        if self.board.startswith("ring"):
            where = (f"one shared ring of {self.board.split('-')[1]} cells (Figure 1's actions LEFT, RIGHT, WAIT; "
                     "no two agents on one cell, no swapping, terminated agents block their cell; step reward -1); "
                     "every goal placement: a non-empty goal set per agent")
        else:
            where = (f"the {self.board.split('-')[1]} grid (Section 4's world and conflict rule, step reward -1); "
                     f"every goal placement: one goal set, shared by the agents, of at least {self.n_agents} cells")
        return (f"{self.n_agents} agents on {where}; terminal rewards of M1 and M2 per goal cell from "
                f"{_fmt_set(self.terminals)} (the same for every agent)")

    def placements(self, board: str) -> Iterator[tuple]:
        """Every goal placement on ``board`` (goals per agent) in a fixed order: a non-empty goal set per agent
        on a ring, one shared set of at least ``n`` cells on a grid."""
        cells = _board_cells(board)
        if board.startswith("ring"):
            subsets = [s for r in range(1, len(cells) + 1) for s in itertools.combinations(cells, r)]
            yield from itertools.product(subsets, repeat=self.n_agents)
        else:
            yield from ((s,) * self.n_agents for r in range(self.n_agents, len(cells) + 1)
                        for s in itertools.combinations(cells, r))

    def raw(self) -> Iterator[tuple]:
        """Every raw instance ``(board, goals per agent, M1 per cell, M2 per cell)`` in a fixed order."""
        T = range(len(self.terminals))
        for board in self.boards:
            for goals in self.placements(board):
                union = sorted(set().union(*goals))
                for t1 in itertools.product(T, repeat=len(union)):
                    for t2 in itertools.product(T, repeat=len(union)):
                        yield (board, goals, tuple(zip(union, t1, strict=True)), tuple(zip(union, t2, strict=True)))

    def relabelings(self, board: str):
        """Maps of cells (symmetries of the board) crossed with permutations of the agents."""
        return [(c, p) for c in _board_symmetries(board) for p in itertools.permutations(range(self.n_agents))]

    def canonical(self, item: tuple) -> tuple:
        board, goals, t1, t2 = item
        best = None
        for cell_map, perm in self.relabelings(board):
            new_goals = tuple(tuple(sorted(cell_map[c] for c in goals[perm[i]])) for i in range(self.n_agents))
            form = (board, new_goals, tuple(sorted((cell_map[c], v) for c, v in t1)),
                    tuple(sorted((cell_map[c], v) for c, v in t2)))
            key = _cell_key(form)
            if best is None or key < best[0]:
                best = (key, form)
        return best[1]

    def build(self, item: tuple) -> tuple[World, Task, Task]:
        board, goals, t1, t2 = item
        r1 = {c: self.terminals[v] for c, v in t1}
        r2 = {c: self.terminals[v] for c, v in t2}
        return self.build_rewards(board, goals, r1, r2, step_reward=Fraction(-1))

    def build_rewards(self, board: str, goals, r1, r2, *, step_reward) -> tuple[World, Task, Task]:
        """The instance of one goal placement with explicit rewards: terminal rewards ``r1[cell]``, ``r2[cell]``
        of M1, M2 (the same for every agent) and one step reward (the scopes' -1; the parametric scopes' symbol)."""
        from ..core.worlds import grid_world, ring_world

        if board.startswith("ring"):
            world = ring_world(n_agents=self.n_agents, ring_size=len(_board_cells(board)), goals=goals,
                               shared_ring=True, step_reward=step_reward)
            per_agent = [sorted(g) for g in goals]
        else:
            width, height = _grid_size(board)
            world = grid_world(width=width, height=height, goals=[_grid_cell(board, c) for c in goals[0]],
                               n_agents=self.n_agents, step_reward=step_reward)
            per_agent = [list(goals[0])] * self.n_agents
        m1 = Task(tuple(tuple(r1[c] for c in g) for g in per_agent), name="M1")
        m2 = Task(tuple(tuple(r2[c] for c in g) for g in per_agent), name="M2")
        return world, m1, m2


def _cell_key(form: tuple) -> tuple:
    board, goals, t1, t2 = form
    return (board, tuple((len(g), g) for g in goals), t1, t2)


def _board_cells(board: str) -> tuple[int, ...]:
    if board.startswith("ring"):
        return tuple(range(int(board.split("-")[1])))
    width, height = _grid_size(board)
    return tuple(range(width * height))


def _grid_size(board: str) -> tuple[int, int]:
    width, height = board.split("-")[1].split("x")
    return int(width), int(height)


def _grid_cell(board: str, c: int) -> tuple[int, int]:
    width, _ = _grid_size(board)
    return (c % width, c // width)


def _board_symmetries(board: str) -> list[dict[int, int]]:
    """Cell maps preserving the dynamics: the dihedral group of a ring; the grid's reflections and rotations."""
    cells = _board_cells(board)
    if board.startswith("ring"):
        k = len(cells)
        maps = [{c: (s * c + r) % k for c in cells} for r in range(k) for s in (1, -1)]
    else:
        width, height = _grid_size(board)
        maps = []
        for flip_x, flip_y, transpose in itertools.product((False, True), repeat=3):
            if transpose and width != height:
                continue
            m = {}
            for c in cells:
                x, y = c % width, c // width
                x, y = (width - 1 - x if flip_x else x), (height - 1 - y if flip_y else y)
                if transpose:
                    x, y = y, x
                m[c] = y * width + x
            maps.append(m)
    unique = {tuple(sorted(m.items())): m for m in maps}
    return list(unique.values())


# ====================================================================== the named scopes
def local_scope(name: str) -> LocalScope:
    """Parse ``1a-L2-K2-A2`` or ``2a-L1-K2-A2-same-cell`` (default reward sets of the agent count)."""
    parts = name.split("-")
    try:
        n = int(parts[0].removesuffix("a"))
        L, K, A = (int(p[1:]) for p in parts[1:4])
        if [p[0] for p in parts[1:4]] != ["L", "K", "A"]:
            raise ValueError
    except (ValueError, IndexError):
        raise ScopeError(f"unknown scope {name!r}; known scopes: {', '.join(SCOPES)}") from None
    rule = "-".join(parts[4:]) or "none"
    if n not in (1, 2) or min(L, K, A) < 1 or (n == 1 and rule != "none") or rule not in CONFLICT_RULES \
            or L * A > 6 or K > 3:
        raise ScopeError(f"unknown scope {name!r}; known scopes: {', '.join(SCOPES)}")
    step_set, terminal_set = _default_sets(n)
    return LocalScope(n, L, K, A, step_set, terminal_set, rule)


#: The scopes of the README table, smallest first.
SCOPES: tuple[str, ...] = (
    "1a-L1-K1-A1", "1a-L1-K1-A2", "1a-L1-K2-A1", "1a-L1-K2-A2", "1a-L2-K1-A1", "1a-L2-K1-A2",
    "1a-L2-K2-A1", "1a-L2-K2-A2",
    "2a-L1-K2-A2-none", "2a-L1-K2-A2-same-cell", "2a-L1-K2-A2-same-cell-soft", "2a-L1-K2-A2-same-cell-or-swap",
    "2a-ring-2", "2a-grid-3x1", "2a-ring-3", "2a-grid-2x2", "3a-ring-3", "3a-grid-3x1", "3a-grid-2x2",
)
#: Boards of the cell-world scopes.  Three agents: on the 3-cell ring and the 3x1 grid every cell is taken, so
#: only the placement with every cell a goal of every agent is valid; on the 2x2 grid |G^j| P 3 (6 or 24) and
#: the multiset count C(|G^j| + 2, 3) (10 or 20) of Section 3.3.2 differ.
BOARDS = ("ring-2", "ring-3", "grid-3x1", "grid-2x2")


def get_scope(name: str):
    """The scope named ``name`` (a LocalScope or a CellScope); unknown names raise ScopeError."""
    if not isinstance(name, str):
        raise ScopeError(f"a scope name must be a string, got {name!r}")
    head, _, board = name.partition("-")
    if head in ("2a", "3a") and board in BOARDS and not (head == "3a" and board == "ring-2"):
        return CellScope(int(head[0]), board)
    return local_scope(name)


@dataclass(frozen=True)
class Enumeration:
    """A scope's canonical instances and its counts."""

    scope_name: str
    definition: str
    raw: int
    after_unpaid: int
    canonical: int
    refused: dict[str, int]
    items: tuple  # canonical encodings (codes or tuples) of the accepted instances, in canonical order
    reductions: tuple[str, ...]

    @property
    def accepted(self) -> int:
        return len(self.items)


@cache
def enumerate_scope(name: str) -> Enumeration:
    """Canonical instances of scope ``name`` in canonical order, with the worlds refused by assumption dropped."""
    scope = get_scope(name)
    refused: Counter = Counter()
    items = []
    if isinstance(scope, LocalScope):
        codes, after = _local_canonical(scope)
        radices = scope.radices()
        for code in codes.tolist():
            try:
                scope.build(_decode(np.array([code]), radices)[0])
            except InvalidWorldError as exc:
                refused[type(exc).__name__] += 1
                continue
            items.append(code)
        reductions = (f"step rewards of goal-entering transitions (never paid) fixed to {scope.steps[0]}",
                      "one instance per class of relabelings of live states, actions and goals "
                      f"({len(scope.group())} relabelings)")
        return Enumeration(name, scope.definition(), scope.raw_count, after, len(codes), dict(sorted(refused.items())),
                           tuple(items), reductions)
    raw = 0
    forms = set()
    for item in scope.raw():
        raw += 1
        forms.add(scope.canonical(item))
    ordered = sorted(forms, key=_cell_key)
    for form in ordered:
        try:
            scope.build(form)
        except InvalidWorldError as exc:
            refused[type(exc).__name__] += 1
            continue
        items.append(form)
    reductions = ("one instance per class of board symmetries (ring rotations and reflections, grid reflections "
                  "and rotations) and agent permutations",)
    return Enumeration(name, scope.definition(), raw, raw, len(ordered), dict(sorted(refused.items())),
                       tuple(items), reductions)


def build_item(name: str, item) -> tuple[World, Task, Task]:
    """The instance of one canonical encoding of scope ``name``."""
    scope = get_scope(name)
    if isinstance(scope, LocalScope):
        return scope.build(_decode(np.array([item]), scope.radices())[0])
    return scope.build(item)


def item_label(name: str, item) -> str:
    """A short readable encoding of a canonical instance (for reports)."""
    scope = get_scope(name)
    if isinstance(scope, LocalScope):
        digits = _decode(np.array([item]), scope.radices())[0].tolist()
        t, K = scope.n_transitions, scope.n_goals
        return (f"next={digits[:t]} step={[str(scope.steps[d]) for d in digits[t:2 * t]]} "
                f"M1={[str(scope.terminals[d]) for d in digits[2 * t:2 * t + K]]} "
                f"M2={[str(scope.terminals[d]) for d in digits[2 * t + K:]]}")
    board, goals, t1, t2 = item
    return (f"{board} goals={[list(g) for g in goals]} M1={[str(scope.terminals[v]) for _, v in t1]} "
            f"M2={[str(scope.terminals[v]) for _, v in t2]}")
