"""When Theorem 7 may be used as a speed-up, and the permutation index maps it needs.

Theorem 7 (appendix form, checked by ``thm-7``): for homogeneous agents the
optimal world value function is invariant under agent permutations,
``V-bar*(Perm(s), Perm(g)) = V-bar*(s, g)``; Section 3.3.2's retrieval in its
corrected form, ``Q-bar*(Perm(s), g, Perm(a)) = Q-bar*(s, g_b, a)`` with ``Perm``
taking ``g_b`` to ``g``, is the same statement.  The claims found that the printed
homogeneity assumption (``R^i = R^j``) fails in the paper's own grid world and
that *equivariance* is what the theorem needs; so the solver uses the symmetry
only after checking, exactly, everything its proof uses:

* all agents have the same local states, actions and goals, and the joint
  states are closed under every permutation;
* ``P(Perm(s), Perm(a)) = Perm(P(s, a))`` and
  ``R^{Perm(i)}(Perm(s), Perm(a)) = R^i(s, a)`` for the rewards that are paid
  (background rewards of live agents on steps where they do not terminate),
  checked for the adjacent transpositions, which generate every permutation;
* the task gives every agent the same terminal rewards (the penalty is shared).

Then ``R-bar(Perm(s), Perm(g), Perm(a)) = R-bar(s, g, a)`` and, the fixed point
being unique, ``V-bar*`` is invariant.  A permutation ``sigma`` moves agent ``i``
to position ``sigma[i]``: ``(sigma s)^{sigma(i)} = s^i``, as in
the claims of Section 3.3 (:mod:`golemm_verify.claims.symmetry`).
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from .errors import NotHomogeneousError
from .world import Task, World


def state_lookup(world: World, rows: np.ndarray) -> np.ndarray:
    """Index of the joint state with local-state indices ``rows[k]`` (-1 where there is none)."""
    sizes = [len(ls) for ls in world.local_states]
    if math.prod(sizes) >= 2**62:
        raise NotHomogeneousError(f"{world.name}: too many local-state combinations to index")
    codes = np.ravel_multi_index(tuple(world.joint_states.T), sizes)
    order = np.argsort(codes, kind="stable")
    wanted = np.ravel_multi_index(tuple(rows.T), sizes)
    at = np.minimum(np.searchsorted(codes[order], wanted), len(codes) - 1)
    found = codes[order][at] == wanted
    return np.where(found, order[at], -1)


def _permuted(table: np.ndarray, sigma: tuple[int, ...]) -> np.ndarray:
    """Rows of per-agent indices with agent ``i``'s entry moved to position ``sigma[i]``."""
    out = np.empty_like(table)
    out[:, list(sigma)] = table
    return out


def state_map(world: World, sigma: tuple[int, ...]) -> np.ndarray:
    """``ps[s]`` = index of ``sigma s`` (-1 where ``sigma s`` is no joint state)."""
    return state_lookup(world, _permuted(world.joint_states, sigma))


def action_map(world: World, sigma: tuple[int, ...]) -> np.ndarray:
    """``pa[a]`` = index of the joint action ``sigma a`` (agent ``i``'s action moved to position ``sigma[i]``)."""
    sizes = [len(a) for a in world.actions]
    return np.ravel_multi_index(tuple(_permuted(world.joint_actions, sigma).T), sizes)


def goal_map(world: World, sigma: tuple[int, ...]) -> np.ndarray:
    """``pg[g]`` = index of the joint goal ``sigma g`` (agent ``i``'s goal moved to position ``sigma[i]``)."""
    sizes = [len(g) for g in world.goals]
    return np.ravel_multi_index(tuple(_permuted(world.joint_goals, sigma).T), sizes)


def inverse_permutation(sigma: tuple[int, ...]) -> tuple[int, ...]:
    """``sigma^-1``: position ``p`` holds agent ``sigma^-1[p]``.

    >>> inverse_permutation((1, 2, 0))
    (2, 0, 1)
    """
    return tuple(int(x) for x in np.argsort(sigma))


def symmetry_problem(world: World, task: Task) -> str | None:
    """Why Theorem 7's reduction may not be used on ``(world, task)``, or None when it may."""
    n = world.n_agents
    if n < 2:
        return "a single agent has no permutation symmetry"
    if len(set(world.local_states)) > 1 or len(set(world.actions)) > 1 or len(set(world.goals)) > 1:
        return "the agents do not share local states, actions and goals"
    if len(set(task.goal_reward)) > 1:
        return "the task gives different agents different terminal rewards"
    from .fastsolve._kernels import equivariance_violation

    background = np.ascontiguousarray(world.reward_numerator)  # compact, no int64 copy
    if background.dtype == object:
        background = background.astype(np.int64)  # as before: the solvers refuse such worlds anyway
    for i in range(n - 1):
        sigma = tuple(range(i)) + (i + 1, i) + tuple(range(i + 2, n))
        ps = state_map(world, sigma)
        if (ps < 0).any():
            s = int(np.argmax(ps < 0))
            return f"the joint states are not closed under swapping agents {i} and {i + 1} ({world.state_label(s)})"
        s, a, kind = equivariance_violation(world.next_state, ps, action_map(world, sigma),
                                            np.array(sigma, dtype=np.int64), world.terminated,
                                            world.terminates_at, background)
        if s >= 0:
            what = ("the transitions are", "the background rewards are")[kind]
            return (f"{what} not equivariant under swapping agents {i} and {i + 1}, e.g. at "
                    f"{world.state_label(int(s))} under {world.action_label(int(a))}")
    return None


def require_symmetry(world: World, task: Task) -> None:
    """Raise :class:`NotHomogeneousError` saying why Theorem 7 does not hold for ``(world, task)``."""
    problem = symmetry_problem(world, task)
    if problem:
        raise NotHomogeneousError(
            f"{world.name}: Theorem 7's base-goal reduction was asked for, but {problem}; "
            "the reduction would give wrong values (use symmetry='auto' or False)",
            witness=problem,
        )


def all_permutations(n: int) -> list[tuple[int, ...]]:
    """Every permutation of ``n`` agents, identity first."""
    return list(itertools.permutations(range(n)))


# ---------------------------------------------------------------------- permutation index maps
def permutation_tables(world) -> dict[tuple[int, ...], tuple[np.ndarray, np.ndarray, np.ndarray]] | None:
    """For every agent permutation: index maps of joint states, actions and goals; None if not closed.

    ``sigma`` maps agent ``i`` to position ``sigma[i]`` (Theorem 7): the maps are :func:`state_map`,
    :func:`action_map` and :func:`goal_map`.  None when the agents do not share local states, actions and
    goals, or some ``sigma s`` is no joint state.
    """
    if len(set(world.local_states)) != 1 or len(set(world.actions)) != 1 or len(set(world.goals)) != 1:
        return None
    out = {}
    for sigma in all_permutations(world.n_agents):
        ps = state_map(world, sigma)
        if (ps < 0).any():
            return None
        out[sigma] = (ps.astype(np.int64), action_map(world, sigma), goal_map(world, sigma))
    return out


def permutation_taking(base: tuple[int, ...], goal: tuple[int, ...]) -> tuple[int, ...]:
    """``sigma`` with ``(sigma g_b)^{sigma(i)} = g_b^i`` equal to ``goal``; lowest such."""
    n = len(base)
    for sigma in itertools.permutations(range(n)):
        image = [None] * n
        for i in range(n):
            image[sigma[i]] = base[i]
        if tuple(image) == goal:
            return tuple(sigma)
    raise AssertionError("goal is not a permutation of its base")  # pragma: no cover
