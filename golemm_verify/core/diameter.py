"""The quantity D of Definition 1, read every defensible way, and the penalty bound.

Definition 1 prints ``D = max_{s != s'} max_{pi in Pi_p} E[T(s' | pi, s)]``: the
largest expected number of steps a *proper* joint policy takes to reach ``s'``
from ``s``.  Read literally it is infinite (a proper policy need not visit
``s'`` at all, and then ``T`` is infinite).  The proofs use it as "the maximum
length of a trajectory" (proof of Theorem 2 (i), proofs of Lemmas 6-7): a bound
on the number of steps ``T^i + 1`` until agent ``i`` terminates.  Readings, each
with its function:

``"state-count"`` -- :func:`d_state_count`
    Number of joint states that are not all-terminated.  A deterministic
    stationary proper policy never revisits a joint state, so every finite
    hitting time and every termination time is at most this.  A sound upper
    bound on all readings below; cheap.  Default.
``"longest-proper-path"`` -- :func:`d_longest_proper_path`
    Definition 1 restricted to pairs that the policy actually connects: the
    longest simple path ``s -> s'`` that some deterministic stationary proper
    policy follows.  Exact but exponential: tiny worlds only.
``"longest-simple-path"`` -- :func:`d_longest_simple_path`
    Longest simple path between distinct joint states, ignoring properness.
``"diameter"`` -- :func:`d_diameter`
    The usual MDP diameter: the largest *shortest* distance between distinct
    joint states where one is reachable from the other (a min over policies,
    not the printed max).
``"optimal-episode"`` -- :func:`d_optimal_episode`
    The longest episode (steps until every agent has terminated) under an
    optimal world joint policy, over all starts, goals and tie-breaks: the
    proof of Theorem 2 (i) says "D corresponds to the maximum length of a
    trajectory under an optimal joint policy".  It depends on the penalty it was
    solved with, so it can only be computed after a solve.

Deterministic worlds make every expectation a single trajectory.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from ._jit import njit
from .errors import GolemmError, WorldTooLargeError
from .rewards import default_bounds, penalty_bound
from .world import RewardBounds, Task, World

STATE_COUNT = "state-count"
LONGEST_PROPER_PATH = "longest-proper-path"
LONGEST_SIMPLE_PATH = "longest-simple-path"
DIAMETER = "diameter"
OPTIMAL_EPISODE = "optimal-episode"
#: Readings computable from the world alone.
D_READINGS = (STATE_COUNT, LONGEST_PROPER_PATH, LONGEST_SIMPLE_PATH, DIAMETER)

#: Path expansions allowed to the exponential readings before they give up.
PATH_BUDGET = 200_000


def d_state_count(world: World) -> int:
    """Number of joint states not all-terminated (a sound bound on every finite hitting time)."""
    return max(1, int((~world.all_terminated).sum()))


def _successors(world: World) -> list[list[int]]:
    live = ~world.all_terminated
    out = []
    for s in range(world.n_states):
        if not live[s]:
            out.append([])
            continue
        out.append(sorted({int(x) for x in world.next_state[s] if int(x) != s}))
    return out


def _longest_paths(world: World, *, proper: bool, budget: int) -> int:
    """Longest simple path between distinct joint states, proper ones only when ``proper``: a depth-first search
    from every live state over :func:`_successors` (a compiled kernel, :func:`_longest_path_kernel`), that gives
    up after ``budget`` path expansions."""
    succ = _successors(world)
    indptr = np.zeros(world.n_states + 1, dtype=np.int64)
    indptr[1:] = np.cumsum([len(vs) for vs in succ])
    indices = np.array([v for vs in succ for v in vs], dtype=np.int64)
    best = _longest_path_kernel(indptr, indices, np.ascontiguousarray(world.all_terminated, dtype=np.bool_),
                                proper, budget)
    if best < 0:
        raise WorldTooLargeError(
            f"{world.name}: the longest-path reading of D needs more than {budget:,} path "
            f"expansions on {world.n_states:,} joint states; use the 'state-count' reading",
            witness=world.n_states,
        )
    return max(best, 1)


@njit
def _longest_path_kernel(indptr, indices, terminal, proper, budget):  # pragma: no cover - compiled
    """The search of :func:`_longest_paths` on successor lists in CSR form (``indptr``, ``indices``); -1 when
    the ``budget`` of path expansions is exceeded.

    A path is extended by each successor of its last state not on it, in successor order (every extension
    counts against the budget); its length counts when it is the longest so far and, with ``proper``, the
    new state can still reach an all-terminated state without re-entering the path.
    """
    n = len(indptr) - 1
    best = 0
    expansions = 0
    path = np.empty(n + 1, dtype=np.int64)
    cursor = np.empty(n + 1, dtype=np.int64)
    on_path = np.zeros(n, dtype=np.bool_)
    seen = np.zeros(n, dtype=np.int64)  # the number of the reachability search that last saw a state
    search = 0
    pending = np.empty(n, dtype=np.int64)
    for source in range(n):
        if terminal[source]:
            continue
        depth = 0
        path[0] = source
        cursor[0] = indptr[source]
        on_path[source] = True
        while depth >= 0:
            u = path[depth]
            if cursor[depth] == indptr[u + 1]:
                on_path[u] = False
                depth -= 1
                continue
            nxt = indices[cursor[depth]]
            cursor[depth] += 1
            if on_path[nxt]:
                continue
            expansions += 1
            if expansions > budget:
                return -1
            length = depth + 1
            if length > best:
                ok = True
                if proper and not terminal[nxt]:  # some path from nxt ends all-terminated, avoiding the path
                    search += 1
                    seen[nxt] = search
                    top = 0
                    pending[0] = nxt
                    ok = False
                    while top >= 0 and not ok:
                        w = pending[top]
                        top -= 1
                        for k in range(indptr[w], indptr[w + 1]):
                            v = indices[k]
                            if on_path[v] or seen[v] == search:
                                continue
                            if terminal[v]:
                                ok = True
                                break
                            seen[v] = search
                            top += 1
                            pending[top] = v
                if ok:
                    best = length
            depth += 1
            path[depth] = nxt
            cursor[depth] = indptr[nxt]
            on_path[nxt] = True
    return best


def d_longest_proper_path(world: World, *, budget: int = PATH_BUDGET) -> int:
    """Longest simple path ``s -> s'`` (``s != s'``) that a deterministic stationary proper policy follows.

    A simple path is followed by such a policy exactly when ``s'`` can still
    reach an all-terminated state without re-entering the path.  Exponential.
    """
    return _longest_paths(world, proper=True, budget=budget)


def d_longest_simple_path(world: World, *, budget: int = PATH_BUDGET) -> int:
    """Longest simple path between distinct joint states (properness ignored).  Exponential."""
    return _longest_paths(world, proper=False, budget=budget)


def d_diameter(world: World, *, max_states: int = 20_000) -> int:
    """Largest shortest-path distance from a live joint state to a distinct reachable one."""
    if world.n_states > max_states:
        raise WorldTooLargeError(
            f"{world.name}: the diameter reading needs all-pairs BFS over {world.n_states:,} joint "
            f"states (limit {max_states:,})",
            witness=world.n_states,
        )
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import shortest_path

    succ = _successors(world)
    rows = [u for u, vs in enumerate(succ) for _ in vs]
    cols = [v for vs in succ for v in vs]
    graph = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(world.n_states,) * 2).tocsr()
    dist = shortest_path(graph, directed=True, unweighted=True)
    finite = np.isfinite(dist) & (dist > 0)
    return max(1, int(dist[finite].max(initial=1)))


def d_optimal_episode(solution) -> int:
    """Longest episode under any optimal joint world policy of ``solution`` (a WVFSolution).

    ``L(s, g) = 0`` at all-terminated states, else ``1 + max`` over optimal
    actions of ``L(P(s, a), g)``; the greedy graph is acyclic because every
    live cycle has negative reward.
    """
    world = solution.world
    optimal = solution.optimal_action_mask  # (S, G, A)
    length = np.zeros((world.n_states, world.n_joint_goals), dtype=np.int64)
    for _ in range(world.n_states + 1):
        succ = length[world.next_state].transpose(0, 2, 1)  # (S, G, A)
        new = np.where(optimal, succ + 1, -1).max(axis=2)
        new[world.all_terminated] = 0
        if (new == length).all():
            return max(1, int(length.max()))
        length = new
    raise GolemmError("optimal joint world policy has a cycle; the world is invalid")  # pragma: no cover


def diameter(world: World, reading: str = STATE_COUNT) -> int:
    """``D`` of Definition 1 under ``reading`` (one of :data:`D_READINGS`)."""
    functions = {
        STATE_COUNT: d_state_count,
        LONGEST_PROPER_PATH: d_longest_proper_path,
        LONGEST_SIMPLE_PATH: d_longest_simple_path,
        DIAMETER: d_diameter,
    }
    if reading not in functions:
        raise GolemmError(f"reading of D must be one of {D_READINGS}, got {reading!r}")
    return functions[reading](world)


def default_penalty(
    world: World,
    *tasks: Task,
    reading: str = STATE_COUNT,
    bounds: RewardBounds | None = None,
) -> Fraction:
    """The penalty at the bound of Definition 1: ``n ((R_min - R_max) D + R_min)``.

    ``R_min`` and ``R_max`` bound every reward of the world and of all ``tasks``
    used together (derived when ``bounds`` is None); ``D`` is read by ``reading``.
    """
    b = default_bounds(world, *tasks, bounds=bounds)
    return penalty_bound(world.n_agents, b.r_min, b.r_max, diameter(world, reading))


def penalty_warning(penalty, bound) -> str | None:
    """Check a given penalty against Definition 1's bound ``R~_min <= n((R_min - R_max) D + R_min)``.

    Returns None when the bound holds and a warning otherwise (a weaker penalty
    gives a well-defined WVF, but Theorem 1's retrieval and Theorem 5's
    zero-shot inference are then not guaranteed); refuses a positive penalty,
    which is no penalty at all.
    """
    penalty, bound = Fraction(penalty), Fraction(bound)
    if penalty > 0:
        raise GolemmError(f"the penalty R~_min = {penalty} is positive; Definition 1's penalty is a reward "
                          f"below every other one (at most the bound {bound})")
    if penalty <= bound:
        return None
    return (f"the penalty R~_min = {penalty} is above Definition 1's bound {bound} (n((R_min - R_max) D + R_min)); "
            "an optimal world policy may then prefer a wrong goal to a long way round, so neither Theorem 1's "
            "retrieval nor Theorem 5's zero-shot inference is guaranteed")

