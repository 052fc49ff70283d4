"""Small parameters for the built-in worlds: :func:`ring_worlds` (Figure 1's ring, Section 3.1) and
:func:`grid_worlds` (Section 4's grid), built by :func:`golemm_verify.core.worlds.ring_world` and
:func:`golemm_verify.core.worlds.grid_world`."""

from __future__ import annotations

from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument

from ...core.world import World
from ._checks import _check_flag, _check_int

_BUILDER_STEP_REWARDS = (-1, "-1/2", "-0.01")


@st.composite
def _ring_worlds(draw, min_agents: int, max_agents: int, max_ring_size: int, shared_ring):
    from ...core.worlds import ring_world

    lo_n = min_agents
    hi_n = max_agents if (shared_ring is not True or max_ring_size >= 3) else 1
    n = draw(st.integers(lo_n, hi_n))
    shared = shared_ring
    if shared is None:
        shared = draw(st.booleans()) if (n == 1 or max_ring_size >= 3) else False
    size = draw(st.integers(3 if (shared and n == 2) else 1, max_ring_size))
    goal_sets = st.lists(st.integers(0, size - 1), min_size=1, max_size=min(2, size), unique=True).map(
        lambda gs: tuple(sorted(gs))
    )
    goals = draw(st.one_of(st.none(), st.tuples(*[goal_sets] * n)))
    if shared and n == 2:
        if goals is None:
            goals = ((0,), (size // 2,))  # the builder's default, spelled out
        g0, g1 = goals
        # On a shared ring a terminated agent blocks its cell: an agent whose only goal
        # is a goal of the other could be cut off.  Deterministic fallback:
        if len(g0) == 1 and g0[0] in g1:
            g1 = tuple(g for g in g1 if g != g0[0]) or (((g0[0] + 1) % size),)
        if len(g1) == 1 and g1[0] in g0:
            g0 = tuple(g for g in g0 if g != g1[0]) or (((g1[0] + 1) % size),)
        goals = (g0, g1)
    step_reward = draw(st.sampled_from(_BUILDER_STEP_REWARDS))
    return ring_world(n_agents=n, ring_size=size, goals=goals, step_reward=step_reward, shared_ring=shared)


def ring_worlds(
    *,
    min_agents: int = 1,
    max_agents: int = 2,
    max_ring_size: int = 4,
    shared_ring: bool | None = None,
) -> st.SearchStrategy[World]:
    """Valid :func:`golemm_verify.core.worlds.ring_world` worlds (Figure 1) with small parameters.

    At most two agents and ``max_ring_size`` cells (at most 36 joint states
    with the defaults).  Goals are the builder's default or one or two cells
    per agent.  A shared ring with two agents has at least 3 cells, and when an
    agent's only goal is a goal of the other agent, the other agent's goal set
    is changed deterministically (that goal removed, or moved one cell on), as
    otherwise a terminated agent could cut the other off.

    >>> from hypothesis import find, settings
    >>> once = settings(database=None, derandomize=True)
    >>> find(ring_worlds(), lambda w: True, settings=once).name
    'ring(n=1, size=1, goals=[(0,)], separate rings)'
    """
    min_agents = _check_int(min_agents, "min_agents", minimum=1)
    max_agents = _check_int(max_agents, "max_agents", minimum=1)
    max_ring_size = _check_int(max_ring_size, "max_ring_size", minimum=1)
    shared_ring = _check_flag(shared_ring, "shared_ring")
    if max_agents > 2:
        raise InvalidArgument(f"ring_worlds() draws at most two agents, got max_agents={max_agents!r}")
    if min_agents > max_agents:
        raise InvalidArgument(f"min_agents={min_agents!r} must not exceed max_agents={max_agents!r}")
    if shared_ring and min_agents == 2 and max_ring_size < 3:
        raise InvalidArgument(f"two agents on a shared ring need at least 3 cells, got max_ring_size={max_ring_size!r}")
    if max_ring_size > 6:
        raise InvalidArgument(f"ring_worlds() draws tiny rings, got max_ring_size={max_ring_size!r}")
    return _ring_worlds(min_agents, max_agents, max_ring_size, shared_ring)


_TWO_AGENT_GRIDS = ((2, 2), (2, 3), (3, 2))


def _connected(cells: set[tuple[int, int]]) -> bool:
    if not cells:
        return False
    start = next(iter(cells))
    seen, stack = {start}, [start]
    while stack:
        x, y = stack.pop()
        for nb in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            if nb in cells and nb not in seen:
                seen.add(nb)
                stack.append(nb)
    return len(seen) == len(cells)


@st.composite
def _grid_worlds(draw, min_agents: int, max_agents: int, max_cells: int, walls):
    from ...core.worlds import grid_world

    two_ok = any(w * h <= max_cells for w, h in _TWO_AGENT_GRIDS)
    n = draw(st.integers(min_agents, max_agents if two_ok else 1))
    # One draw per decision on every branch, so that the shrinker (which prefers
    # fewer choices) prefers one agent over two.
    if n == 2:
        shapes = [g for g in _TWO_AGENT_GRIDS if g[0] * g[1] <= max_cells]
    else:
        shapes = sorted(
            ((w, h) for w in range(1, max_cells + 1) for h in range(1, max_cells // w + 1)),
            key=lambda wh: (wh[0] * wh[1], wh[1], wh[0]),
        )
    width, height = draw(st.sampled_from(shapes))
    cells = [(x, y) for y in range(height) for x in range(width)]
    max_goals = min(3, len(cells))
    count = draw(st.integers(n, max_goals))
    use_seed = draw(st.booleans())
    if use_seed:
        goals = count
        seed = draw(st.integers(0, 3))
        goal_cells: list = []
    else:
        idx = draw(st.lists(st.integers(0, len(cells) - 1), min_size=count, max_size=count, unique=True))
        goals = goal_cells = [cells[k] for k in idx]
        seed = 0
    wall_list: list = []
    want_walls = walls if walls is not None else draw(st.booleans())
    if want_walls and n == 1 and not use_seed:
        options = [c for c in cells if c not in goal_cells]
        if options:
            wall = draw(st.sampled_from(options))
            if _connected(set(cells) - {wall}):
                wall_list = [wall]  # else fallback: no wall (it would cut the grid)
    step_reward = draw(st.sampled_from(_BUILDER_STEP_REWARDS))
    return grid_world(
        width=width,
        height=height,
        goals=goals,
        n_agents=n,
        walls=wall_list,
        step_reward=step_reward,
        seed=seed,
    )


def grid_worlds(
    *,
    min_agents: int = 1,
    max_agents: int = 2,
    max_cells: int = 6,
    walls: bool | None = None,
) -> st.SearchStrategy[World]:
    """Valid :func:`golemm_verify.core.worlds.grid_world` worlds (Section 4) on tiny grids.

    ``width * height <= max_cells`` (at most 6), at most two agents and three
    goals (explicit cells, or a count with a small ``seed``).  Two agents get a
    2x2, 2x3 or 3x2 grid without walls (every goal choice is valid there).
    ``walls=True`` asks for one wall on one-agent grids with explicit goals; a
    wall that would disconnect the grid is dropped (deterministic fallback), so
    the flag is a request, not a guarantee.  None: drawn.

    >>> from hypothesis import find, settings
    >>> once = settings(database=None, derandomize=True)
    >>> find(grid_worlds(), lambda w: True, settings=once).name
    'grid(1x1, n=1, goals=[(0, 0)])'
    """
    min_agents = _check_int(min_agents, "min_agents", minimum=1)
    max_agents = _check_int(max_agents, "max_agents", minimum=1)
    max_cells = _check_int(max_cells, "max_cells", minimum=1)
    walls = _check_flag(walls, "walls")
    if max_agents > 2:
        raise InvalidArgument(f"grid_worlds() draws at most two agents, got max_agents={max_agents!r}")
    if min_agents > max_agents:
        raise InvalidArgument(f"min_agents={min_agents!r} must not exceed max_agents={max_agents!r}")
    if max_cells > 6:
        raise InvalidArgument(f"grid_worlds() draws grids of at most 6 cells, got max_cells={max_cells!r}")
    if min_agents == 2 and max_cells < 4:
        raise InvalidArgument(f"two agents need a grid of at least 2x2 cells, got max_cells={max_cells!r}")
    return _grid_worlds(min_agents, max_agents, max_cells, walls)
