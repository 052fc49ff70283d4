"""The grid world of the experiments (paper, Section 4).

Coordinates are ``(x, y)`` with ``0 <= x < width`` and ``0 <= y < height``;
``y = 0`` is the top row, so ``N`` decreases ``y`` and ``S`` increases it.
Each agent has the actions ``N, E, S, W, STAY``.  Following Section 4, the
local state of an agent is ``(x, y, done)``: every free (non-wall) cell has
``(x, y, False)`` and every goal cell also has ``(gx, gy, True)``, the goal
state ``G^i`` of Section 2.  Taking ``STAY`` at ``(gx, gy, False)`` enters
``(gx, gy, True)``: the agent terminates and earns the task's terminal reward
for that goal (see :func:`grid_task`); the world itself only pays the step
reward.  All agents have the same goals: the agents are homogeneous
(Section 3.3.2).

Dynamics: a move into a wall or off the grid leaves the agent in place.
Agents cannot share a cell or pass through each other ("the dynamics are such
that agents cannot occupy the same position or pass through each other",
Section 4), made precise by :mod:`golemm_verify.core.worlds._moves`: all agents
propose targets simultaneously (terminated, ``STAY`` and wall-blocked agents
target their own cell); then, until stable, every moving agent whose target is
shared with another agent's target, or who would swap cells with another
agent, is reverted to its own cell.  Hence two agents targeting one cell both
stay, an agent cannot enter the cell of a terminated agent (terminated agents
keep blocking their cell), a blocked chain stays as a whole, an agent may follow
another into the cell it vacates, and a rotation of >= 4 agents around a cycle
of cells (no shared target, no swap) is allowed.  Valid joint states are
exactly those with no two agents on one cell, done or not.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence

import numpy as np

from ..arithmetic import as_fraction, numerator_bytes
from ..errors import GolemmError, InvalidTaskError, MalformedWorldError, NoTerminationError
from ..world import MAX_JOINT_STATES, Task, World, check_size
from ._tables import (
    cell_world,
    check_int,
    check_seed,
    negative_reward,
)

#: Local actions of every grid agent, in index order.
GRID_ACTIONS = ("N", "E", "S", "W", "STAY")
#: Goal conventions of :func:`grid_world`: Section 4's (``STAY`` on a goal cell terminates and pays the goal)
#: and that of the single-agent WVF paper's code (Nangue Tasse et al. 2020: ``STAY`` on a goal cell enters a
#: last state ``(gx, gy, "last")`` at the step reward; the next step, any action, terminates and pays the goal).
STAY_TERMINATES = "stay"
STAY_THEN_STEP = "stay-then-step"
GOAL_CONVENTIONS = (STAY_TERMINATES, STAY_THEN_STEP)
#: The third label entry of the last state of the ``"stay-then-step"`` convention.
LAST = "last"
#: Displacement ``(dx, dy)`` of each action (``y`` grows southwards).
GRID_MOVES = {"N": (0, -1), "E": (1, 0), "S": (0, 1), "W": (-1, 0), "STAY": (0, 0)}

Cell = tuple[int, int]


# ====================================================================== arguments
def _cell(value, what: str, width: int, height: int) -> Cell:
    """``value`` as an in-grid ``(x, y)`` pair of ints, else an error echoing it."""
    ok = (
        isinstance(value, Sequence)
        and not isinstance(value, (str, bytes))
        and len(value) == 2
        and all(isinstance(v, numbers.Integral) and not isinstance(v, bool) for v in value)
    )
    if not ok:
        raise MalformedWorldError(f"{what} must be an (x, y) pair of integers, got {value!r}")
    x, y = int(value[0]), int(value[1])
    if not (0 <= x < width and 0 <= y < height):
        raise MalformedWorldError(
            f"{what} {value!r} lies outside the {width}x{height} grid "
            f"(0 <= x < {width}, 0 <= y < {height})",
            witness=value,
        )
    return x, y


def _walls(walls, width: int, height: int) -> frozenset[Cell]:
    if isinstance(walls, (str, bytes)) or not isinstance(walls, (Sequence, set, frozenset)):
        raise MalformedWorldError(f"walls must be a collection of (x, y) cells, got {walls!r}")
    return frozenset(_cell(w, "wall", width, height) for w in walls)


def free_cells(width: int, height: int, walls=()) -> tuple[Cell, ...]:
    """Non-wall cells in row-major order (``y`` outer, ``x`` inner).

    >>> free_cells(2, 2, walls=[(1, 0)])
    ((0, 0), (0, 1), (1, 1))
    """
    width = check_int(width, "width", minimum=1)
    height = check_int(height, "height", minimum=1)
    blocked = _walls(walls, width, height)
    return tuple((x, y) for y in range(height) for x in range(width) if (x, y) not in blocked)


def random_goal_cells(width: int, height: int, k: int, walls=(), seed: int = 0) -> tuple[Cell, ...]:
    """``k`` distinct random free cells, drawn with ``numpy.random.default_rng(seed)``.

    Section 4 uses "a varying number of goals with randomised locations".  The
    cells are drawn without replacement from :func:`free_cells` (row-major
    order) and returned in the order drawn, which is the goal order of
    :func:`grid_world`.

    >>> random_goal_cells(3, 3, 2, seed=0) == random_goal_cells(3, 3, 2, seed=0)
    True
    """
    cells = free_cells(width, height, walls)
    k = check_int(k, "the number of goals", minimum=1)
    seed = check_seed(seed)
    if k > len(cells):
        raise MalformedWorldError(
            f"cannot place {k} goals on the {len(cells)} free cells of a {width}x{height} grid",
            witness=k,
        )
    picks = np.random.default_rng(seed).choice(len(cells), size=k, replace=False)
    return tuple(cells[int(p)] for p in picks)


def _goal_cells(goals, width, height, walls, seed) -> tuple[Cell, ...]:
    if isinstance(goals, numbers.Integral) and not isinstance(goals, bool):
        return random_goal_cells(width, height, goals, walls, seed)
    if isinstance(goals, (str, bytes, bool)) or not isinstance(goals, Sequence):
        raise MalformedWorldError(
            f"goals must be a number of random goals or a sequence of (x, y) cells, got {goals!r}"
        )
    cells = tuple(_cell(g, "goal", width, height) for g in goals)
    if not cells:
        raise MalformedWorldError(
            "goals must list at least one cell: the paper needs G^i non-empty"
        )
    for g in cells:
        if g in walls:
            raise MalformedWorldError(f"goal {g!r} is a wall", witness=g)
    if len(set(cells)) != len(cells):
        dup = next(g for g in cells if cells.count(g) > 1)
        raise MalformedWorldError(f"goal {dup!r} is listed twice in {list(cells)}", witness=dup)
    return cells


# ====================================================================== local model
def _check_convention(goal_convention) -> str:
    if goal_convention not in GOAL_CONVENTIONS:
        raise MalformedWorldError(f"goal_convention must be one of {GOAL_CONVENTIONS}, got {goal_convention!r}")
    return goal_convention


def grid_local_states(cells: Sequence[Cell], goals: Sequence[Cell],
                      goal_convention: str = STAY_TERMINATES) -> tuple[tuple, ...]:
    """``(x, y, False)`` for every free cell (row-major), then ``(gx, gy, True)`` per goal in order.

    Because the terminal states follow the order of ``goals``, agent ``i``'s
    ``k``-th goal ``world.goals[i][k]`` is ``goals[k]``.  With the
    ``"stay-then-step"`` convention the last states ``(gx, gy, "last")`` per
    goal come between the two.

    >>> grid_local_states([(0, 0), (1, 0)], [(1, 0)])
    ((0, 0, False), (1, 0, False), (1, 0, True))
    >>> grid_local_states([(0, 0), (1, 0)], [(1, 0)], "stay-then-step")
    ((0, 0, False), (1, 0, False), (1, 0, 'last'), (1, 0, True))
    """
    last = () if _check_convention(goal_convention) == STAY_TERMINATES else tuple((x, y, LAST) for x, y in goals)
    return tuple((x, y, False) for x, y in cells) + last + tuple((x, y, True) for x, y in goals)


def grid_proposals(cells: Sequence[Cell], goals: Sequence[Cell],
                   goal_convention: str = STAY_TERMINATES) -> np.ndarray:
    """(L, 5) local state reached with each of :data:`GRID_ACTIONS` if no agent is in the way.

    Walls and edges block (stay in place); ``STAY`` at a goal cell enters its
    terminal state (``"stay-then-step"``: its last state, from which every
    action enters the terminal state); terminal states never move.
    """
    states = grid_local_states(cells, goals, goal_convention)
    index = {s: k for k, s in enumerate(states)}
    table = np.empty((len(states), len(GRID_ACTIONS)), dtype=np.int64)
    for k, (x, y, done) in enumerate(states):
        for b, action in enumerate(GRID_ACTIONS):
            if done is True:
                table[k, b] = k
            elif done == LAST:
                table[k, b] = index[(x, y, True)]
            elif action == "STAY":
                table[k, b] = index.get((x, y, LAST), index.get((x, y, True), k))
            else:
                dx, dy = GRID_MOVES[action]
                table[k, b] = index.get((x + dx, y + dy, False), k)
    return table


def grid_joint_state_count(width: int, height: int, goals, n_agents: int = 2, walls=(), seed=0,
                           goal_convention: str = STAY_TERMINATES):
    """Exact number of joint states of :func:`grid_world` with these arguments, without building it.

    With ``m(c) = 2`` local states on a goal cell (3 with ``"stay-then-step"``)
    and 1 on other free cells it is ``n! e_n(m)``; for two agents ``(sum m)^2 - sum m^2``.

    >>> grid_joint_state_count(3, 3, [(0, 0), (2, 2)])   # (9 + 2)^2 - (7 + 2 * 4)
    106
    """
    width = check_int(width, "width", minimum=1)
    height = check_int(height, "height", minimum=1)
    n_agents = check_int(n_agents, "n_agents", minimum=1)
    blocked = _walls(walls, width, height)
    seed = check_seed(seed)
    n_free = width * height - len(blocked)
    if isinstance(goals, numbers.Integral) and not isinstance(goals, bool):
        n_goals = check_int(goals, "the number of goals", minimum=1)
        if n_goals > n_free:
            raise MalformedWorldError(
                f"cannot place {n_goals} goals on the {n_free} free cells of a {width}x{height} grid",
                witness=n_goals,
            )
    else:
        n_goals = len(_goal_cells(goals, width, height, blocked, seed))
    per_goal = 2 if _check_convention(goal_convention) == STAY_TERMINATES else 3
    return _exclusive_count(n_free, n_goals, n_agents, per_goal)


def _exclusive_count(n_free: int, n_goals: int, n_agents: int, per_goal: int = 2) -> int:
    """``n! e_n(m)`` with ``m(c) = per_goal`` on ``n_goals`` cells and 1 on the other free cells, in O(n).

    ``e_n`` of (``n_free - n_goals`` ones, ``n_goals`` times ``m``) is
    ``sum_j C(n_goals, j) m^j C(n_free - n_goals, n - j)``; no cell is listed.

    >>> _exclusive_count(9, 2, 2)   # (9 + 2)^2 - (7 + 2 * 4), as in grid_joint_state_count's example
    106
    """
    if n_agents > n_free:
        return 0
    plain = n_free - n_goals
    e_n = sum(math.comb(n_goals, j) * per_goal**j * math.comb(plain, n_agents - j)
              for j in range(min(n_agents, n_goals) + 1))
    return math.factorial(n_agents) * e_n


def _local_cells(cells: Sequence[Cell], goals: Sequence[Cell], goal_convention: str = STAY_TERMINATES) -> np.ndarray:
    cell_id = {c: k for k, c in enumerate(cells)}
    states = grid_local_states(cells, goals, goal_convention)
    return np.array([cell_id[(x, y)] for x, y, _ in states], dtype=np.int64)


# ====================================================================== world and tasks
def grid_world(
    *,
    width: int = 5,
    height: int = 5,
    goals=4,
    n_agents: int = 2,
    walls=(),
    step_reward="-0.01",
    seed: int = 0,
    max_joint_states: int = MAX_JOINT_STATES,
    goal_convention: str = STAY_TERMINATES,
) -> World:
    """Section 4's grid world (dynamics and conflict rule in the module docstring).

    Parameters
    ----------
    width, height : int
        Grid size, each ``>= 1``.
    goals : int or sequence of (x, y)
        The goal cells, shared by all agents, in this order: goal ``k``
        (``world.goals[i][k]``, bit ``k`` of :func:`grid_task`'s mask) is
        ``goals[k]``.  An int ``k`` means ``k`` distinct random free cells from
        :func:`random_goal_cells` with ``seed``, in the order drawn.
    n_agents : int
        Number of homogeneous agents, ``>= 1`` (the paper uses 2).  At least
        ``n_agents`` goals are needed since terminated agents keep blocking
        their goal cells.
    walls : collection of (x, y)
        Blocked cells; goals may not be walls.
    step_reward : rational-like
        Background reward of every non-terminated agent on every step
        (including ``STAY`` off a goal), read exactly; Section 4 uses -0.01.
        Must be < 0.
    seed : int
        Seed of the random goal cells (ignored when ``goals`` lists cells).
    max_joint_states : int
        Refuse worlds with more joint states, before enumerating them.
    goal_convention : ``"stay"`` or ``"stay-then-step"``
        ``"stay"`` (Section 4, default): ``STAY`` on a goal cell enters
        ``(gx, gy, True)``, terminating the agent and paying the goal's terminal
        reward on that step.  ``"stay-then-step"`` (the code of the
        single-agent WVF paper, Nangue Tasse et al. 2020): ``STAY`` on a goal
        cell enters a last state ``(gx, gy, "last")`` at the step reward, and
        the next step (any action) enters ``(gx, gy, True)`` and pays the goal:
        every return is one step reward lower than under ``"stay"``.

    Returns
    -------
    World
        Local states per :func:`grid_local_states`, joint states all placements
        of the agents on pairwise different cells (any of them may be a start),
        ``homogeneous=True``.

    Raises
    ------
    MalformedWorldError
        For a bad argument, echoing it.
    NoTerminationError
        With fewer goals than agents, or (from validation) when walls or
        terminated agents cut some agent off from every free goal.
    NonNegativeCycleError
        If ``step_reward >= 0``.
    WorldTooLargeError
        With more than ``max_joint_states`` joint states (the exact count is given).

    Examples
    --------
    >>> w = grid_world(width=3, height=3, goals=[(0, 0), (2, 2)])
    >>> w.n_states, w.n_actions, w.n_joint_goals
    (106, 25, 4)
    """
    width = check_int(width, "width", minimum=1)
    height = check_int(height, "height", minimum=1)
    n_agents = check_int(n_agents, "n_agents", minimum=1)
    max_joint_states = check_int(max_joint_states, "max_joint_states", minimum=1)
    seed = check_seed(seed)
    reward = negative_reward(step_reward, "step_reward")
    convention = _check_convention(goal_convention)
    walls_set = _walls(walls, width, height)
    if n_agents <= width * height - len(walls_set):  # refuse a too-large grid before listing its cells
        check_size(grid_joint_state_count(width, height, goals, n_agents, walls_set, seed, convention),
                   len(GRID_ACTIONS) ** n_agents, n_agents, max_joint_states=max_joint_states,
                   what=f"grid {width}x{height} with {n_agents} agents", reward_bytes=numerator_bytes(reward))
    cells = free_cells(width, height, walls_set)
    if len(cells) < n_agents:
        raise MalformedWorldError(
            f"{n_agents} agents do not fit on the {len(cells)} free cells of the "
            f"{width}x{height} grid",
            witness=(n_agents, len(cells)),
        )
    goal_cells = _goal_cells(goals, width, height, walls_set, seed)
    if len(goal_cells) < n_agents:
        raise NoTerminationError(
            f"{len(goal_cells)} goal(s) cannot terminate {n_agents} agents: a terminated agent "
            "keeps blocking its goal cell, so every agent needs a goal cell of its own",
            witness=(len(goal_cells), n_agents),
        )
    local_states = grid_local_states(cells, goal_cells, convention)
    first_goal = len(local_states) - len(goal_cells)
    name = f"grid({width}x{height}, n={n_agents}, goals={list(goal_cells)}"
    name += f", walls={sorted(walls_set)}" if walls_set else ""
    name += ")" if convention == STAY_TERMINATES else f", goal_convention={convention!r})"
    how = "terminate by STAY" if convention == STAY_TERMINATES else \
        "STAY enters a last state, the next step terminates"
    return cell_world(
        name=name,
        local_states=[local_states] * n_agents,
        local_cells=[_local_cells(cells, goal_cells, convention)] * n_agents,
        proposals=[grid_proposals(cells, goal_cells, convention)] * n_agents,
        actions=[GRID_ACTIONS] * n_agents,
        goals=[tuple(range(first_goal, first_goal + len(goal_cells)))] * n_agents,
        step_reward=reward,
        exclusive=True,
        homogeneous=True,
        description=(
            f"Section 4 grid world: {width}x{height}, {n_agents} homogeneous agents, goals "
            f"{list(goal_cells)} ({how}), step reward {reward}"
        ),
        max_joint_states=max_joint_states,
    )


def _desirable_bits(desirable, n_goals: int) -> tuple[bool, ...]:
    if isinstance(desirable, numbers.Integral) and not isinstance(desirable, bool):
        if not 0 <= desirable < 2**n_goals:
            raise InvalidTaskError(
                f"desirable bitmask {desirable!r} must lie in 0..{2**n_goals - 1} for "
                f"{n_goals} goals",
                witness=desirable,
            )
        return tuple(bool(desirable >> k & 1) for k in range(n_goals))
    if isinstance(desirable, (str, bytes)) or not isinstance(desirable, Sequence):
        raise InvalidTaskError(
            f"desirable must be a bitmask or a sequence of bools, got {desirable!r}",
            witness=desirable,
        )
    if len(desirable) != n_goals:
        raise InvalidTaskError(
            f"desirable must give one flag per goal ({n_goals}), got {len(desirable)}: "
            f"{list(desirable)!r}",
            witness=desirable,
        )
    for d in desirable:
        if not (
            isinstance(d, (bool, np.bool_)) or (isinstance(d, numbers.Integral) and d in (0, 1))
        ):
            raise InvalidTaskError(f"desirable flags must be bools, got {d!r}", witness=d)
    return tuple(bool(d) for d in desirable)


def grid_task(world: World, desirable, *, reward=10, name: str = "") -> Task:
    """A task of Section 4: goal ``k`` pays ``+reward`` if desirable, else ``-reward``.

    Parameters
    ----------
    world : World
        A world whose agents share one goal list, e.g. from :func:`grid_world`.
    desirable : int or sequence of bool
        Per goal (in the world's goal order, i.e. :func:`grid_world`'s ``goals``
        order), whether it is desirable.  An int is a bitmask: bit ``k``
        (value ``2**k``) is goal ``k``.
    reward : rational-like
        Magnitude of the terminal rewards, ``>= 0`` (Section 4 uses 10).
    name : str
        Task name; default ``"desirable=<flags>"`` with one 0/1 per goal.

    Examples
    --------
    >>> w = grid_world(width=3, height=3, goals=[(0, 0), (2, 2)])
    >>> [str(r) for r in grid_task(w, 0b01).goal_reward[0]]
    ['10', '-10']
    """
    goal_labels = {tuple(world.local_states[i][g] for g in gs) for i, gs in enumerate(world.goals)}
    if len(goal_labels) != 1:
        raise InvalidTaskError(
            f"grid_task needs agents that share one goal list; the agents of {world.name} do not"
        )
    try:
        magnitude = as_fraction(reward)
    except GolemmError as exc:
        raise InvalidTaskError(f"reward must be a rational number, got {reward!r}") from exc
    if magnitude < 0:
        raise InvalidTaskError(
            f"reward is the magnitude of +-reward and must be >= 0, got {reward!r}"
        )
    flags = _desirable_bits(desirable, len(world.goals[0]))
    row = [magnitude if d else -magnitude for d in flags]
    label = name or "desirable=" + "".join("1" if d else "0" for d in flags)
    return Task.from_rewards(world, [row] * world.n_agents, name=label)
