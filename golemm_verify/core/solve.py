"""Exact optimal values and world value functions (Section 2; Definitions 1-3).

Both solvers compute the optimal *undiscounted* team return, improper policies
counting as minus infinity, by Bellman-Ford-style value iteration: values start
at minus infinity everywhere except the all-terminated joint states (value 0)
and the Bellman optimality operator is applied until **nothing changes**.  In a
world that passes :func:`~golemm_verify.core.world.validate_world` every cycle of
live joint states has strictly negative team reward, so the iterates are the
best returns over action sequences of at most ``k`` steps that terminate every
agent, and they become stationary after at most ``|S|`` sweeps at the exact
optimum.  No tolerance is involved.

That is the reference (``method="plain"``).  By default (``method="fast"``) both
compute the same fixed point, entry for entry, by layers of terminated agents
(:mod:`golemm_verify.core.fastsolve`: Theorems 6 and 7 as speed-ups, compiled with
numba); the tests compare the two on generated and named worlds.

Two arithmetics share one interface (``arithmetic="float"`` or ``"exact"``):

* ``"float"``: float64 values (rewards rounded once to float64);
* ``"exact"``: rewards are scaled to integers by their common denominator and the
  iteration runs on integers (``int64`` when the largest possible magnitude fits,
  Python ``int`` otherwise), so the result is the exact rational optimum.

Arrays follow the paper's argument order: ``q[s, a]``, ``v[s]`` for a task and
``wvf[s, g, a]``, ``swvf[s, g]`` for a world value function, with joint goals
indexed as :attr:`World.joint_goals`.
"""

from __future__ import annotations

import numpy as np

from .arithmetic import as_fraction, check_arithmetic, to_fraction_array
from .errors import GolemmError, WorldTooLargeError
from .rewards import extended_team_reward, task_reward
from .solution import TaskSolution, WVFSolution
from .world import DEFAULT_MEMORY_BUDGET, Task, World

#: Bytes per working chunk of the (S, A, goals) sweep.
CHUNK_BYTES = 128 * 2**20


def wvf_memory_estimate(world: World, method: str = "fast") -> int:
    """Bytes :func:`solve_wvf` of ``world`` with ``method`` needs at peak.

    ``"fast"``: the layered ``V-bar`` store and its working tables
    (:func:`golemm_verify.core.fastsolve.layered_memory_estimate`, Theorem 7's maps
    counted), and the materialised ``Q-bar`` and ``V-bar``.  ``"plain"``: the
    extended reward (and its converted copy) and ``Q-bar`` tables (8 bytes an
    entry), ``V-bar``, and the temporaries of one sweep over a chunk of joint
    goals.  Exact solves that must fall back to Python integers need several
    times more.
    """
    _check_method(method)
    if method == "fast":
        from .fastsolve import UnsupportedBySolverError, layered_memory_estimate

        try:
            return layered_memory_estimate(world, symmetry=True, full_q=True)
        except UnsupportedBySolverError:  # solve_wvf falls back to the plain solver
            return wvf_memory_estimate(world, "plain")
    n_s, n_g, n_a = world.n_states, world.n_joint_goals, world.n_actions
    tables = 3 * n_s * n_g * n_a * 8 + n_s * n_g * 8  # reward, its converted copy, Q-bar
    sweep = 5 * n_s * n_a * 8 * _goal_chunk(n_s, n_g, n_a)
    return tables + sweep


def _check_memory(world: World, needed: int, budget: int) -> None:
    if needed > budget:
        raise WorldTooLargeError(
            f"{world.name}: a world value function over |S|={world.n_states:,} joint states, "
            f"|G|={world.n_joint_goals:,} joint goals and |A|={world.n_actions:,} joint actions "
            f"needs about {needed / 2**30:.2f} GiB, over the budget of {budget / 2**30:.2f} GiB",
            witness=needed,
        )


#: The solvers of :func:`solve_task` and :func:`solve_wvf`: ``"fast"`` (the default, layered,
#: :mod:`golemm_verify.core.fastsolve`) and ``"plain"`` (the reference: sweeps over the whole table).
METHODS = ("fast", "plain")


def _check_method(method: str) -> None:
    if method not in METHODS:
        raise GolemmError(f"method must be 'fast' or 'plain', got {method!r}")


def solve_task(world: World, task: Task, *, arithmetic: str = "exact", method: str = "fast",
               shared=None) -> TaskSolution:
    """Optimal ``Q*_M`` and ``V*_M`` of task ``task`` (Section 2).

    ``method="fast"`` (the default) solves by layers of terminated agents
    (:func:`golemm_verify.core.fastsolve.solve_task_layered`) with the same values,
    falling back to ``"plain"`` (the reference sweeps) where int64 could
    overflow.  ``sweeps`` is then a bound on the steps a value sums
    (:func:`golemm_verify.core.fastsolve.steps_bound`), the ``L`` of
    :func:`golemm_verify.core.arithmetic.float_error_bound`.  ``shared``: the world's
    :func:`golemm_verify.core.fastsolve.task_layers`, built once when many of its tasks are solved.

    >>> from golemm_verify.core.worlds import ring_world
    >>> w = ring_world(n_agents=1, ring_size=3, goals=((0,),), step_reward=-1)
    >>> t = Task.from_rewards(w, [[5]])
    >>> sol = solve_task(w, t)
    >>> sol.v[w.state_index([(1, False)])]   # one step LEFT, then WAIT: -1 + 5
    Fraction(4, 1)
    """
    check_arithmetic(arithmetic)
    _check_method(method)
    if method == "fast":
        from .fastsolve import UnsupportedBySolverError, solve_task_layered

        try:
            return solve_task_layered(world, task, arithmetic=arithmetic, shared=shared)
        except UnsupportedBySolverError:
            pass
    reward, den = task_reward(world, task)  # (S, A)
    q, v, sweeps = _solve(world, reward[:, None, :], den, arithmetic)
    return TaskSolution(world, task, arithmetic, q[:, 0, :], v[:, 0], _out_den(den, arithmetic), sweeps)


def shared_task_structure(world: World):
    """What :func:`solve_task` (``method="fast"``) can share between the tasks of ``world``
    (:func:`golemm_verify.core.fastsolve.task_layers`), or None where the layered solver cannot take it."""
    from .fastsolve import UnsupportedBySolverError, task_layers

    try:
        return task_layers(world)
    except UnsupportedBySolverError:
        return None


def solve_wvf(
    world: World,
    task: Task,
    penalty,
    *,
    arithmetic: str = "exact",
    memory_budget: int = DEFAULT_MEMORY_BUDGET,
    method: str = "fast",
) -> WVFSolution:
    """Optimal world value function ``Q-bar*_M(s, g, a)`` for every joint goal (Definitions 1-3).

    ``penalty`` is ``R~_min``, earned by an agent that terminates at a goal
    other than its assigned one; see :func:`golemm_verify.core.diameter.default_penalty`
    for the paper's bound.  ``method="fast"`` (the default) solves by layers
    (:mod:`golemm_verify.core.fastsolve`) with the same values, falling back to
    ``"plain"`` where int64 could overflow; ``"plain"`` (the reference) sweeps the
    whole table.  Both materialise ``Q-bar``; for ``V-bar`` alone, or ``Q-bar`` on
    demand, use :func:`golemm_verify.core.fastsolve.solve_wvf_layered`.
    """
    check_arithmetic(arithmetic)
    penalty = as_fraction(penalty)
    _check_method(method)
    _check_memory(world, wvf_memory_estimate(world, method), memory_budget)
    if method == "fast":
        from .fastsolve import UnsupportedBySolverError, solve_wvf_layered

        try:
            layered = solve_wvf_layered(world, task, penalty, arithmetic=arithmetic, memory_budget=memory_budget)
        except UnsupportedBySolverError:
            return solve_wvf(world, task, penalty, arithmetic=arithmetic, memory_budget=memory_budget,
                             method="plain")
        return layered.to_solution(memory_budget)
    reward, den = extended_team_reward(world, task, penalty)  # (S, G, A)
    q, v, sweeps = _solve(world, reward, den, arithmetic)
    return WVFSolution(world, task, penalty, arithmetic, q, v, _out_den(den, arithmetic), sweeps)


def _out_den(den: int, arithmetic: str) -> int:
    return 1 if arithmetic == "float" else den


def _solve(world: World, reward: np.ndarray, den: int, arithmetic: str):
    """Value iteration on ``reward[s, k, a]`` (k = goal axis); returns q (S, K, A), v (S, K), sweeps."""
    n_states, n_goals, n_actions = reward.shape
    if arithmetic == "float":
        reward = np.asarray(reward, dtype=np.float64) / den
        dtype = np.float64
    elif reward.dtype == np.int64:
        largest = int(np.abs(reward).max(initial=0))
        dtype = np.int64 if (n_states + 1) * largest < 2**61 else object
        reward = reward.astype(dtype)
    else:
        dtype = object
    chunk = _goal_chunk(n_states, n_goals, n_actions)
    q = np.empty((n_states, n_goals, n_actions), dtype=dtype)
    v = np.empty((n_states, n_goals), dtype=dtype)
    sweeps = 0
    for start in range(0, n_goals, chunk):
        stop = min(n_goals, start + chunk)
        q_c, v_c, k = _fixed_point(world, reward[:, start:stop, :], dtype)
        q[:, start:stop, :] = q_c
        v[:, start:stop] = v_c
        sweeps = max(sweeps, k)
    return q, v, sweeps


def _goal_chunk(n_states: int, n_goals: int, n_actions: int) -> int:
    """Joint goals solved together so that one sweep's temporaries stay near :data:`CHUNK_BYTES`."""
    per_goal = n_states * n_actions * 8 * 3
    return max(1, min(n_goals, CHUNK_BYTES // max(per_goal, 1)))


#: Stand-in for minus infinity in int64 sweeps; every finite value is above -2**61.
_INT_UNKNOWN = np.int64(-(2**62))


def _fixed_point(world: World, reward: np.ndarray, dtype):
    """Bellman-Ford iteration from minus infinity to the exact fixed point.

    float64 uses ``-inf`` and int64 uses :data:`_INT_UNKNOWN` (clamped each
    sweep) for "no terminating continuation found yet"; Python ints keep an
    explicit mask.
    """
    done = world.all_terminated
    next_state = world.next_state
    n_states, n_goals = world.n_states, reward.shape[1]
    if dtype is object:
        return _fixed_point_object(world, reward)
    unknown = -np.inf if dtype is np.float64 else _INT_UNKNOWN
    v = np.full((n_states, n_goals), unknown, dtype=dtype)
    v[done] = 0
    for sweep in range(1, n_states + 2):
        q = reward + v[next_state].transpose(0, 2, 1)  # (S, K, A)
        if dtype is np.int64:
            np.maximum(q, _INT_UNKNOWN, out=q)
        new_v = q.max(axis=2)
        new_v[done] = 0
        if np.array_equal(new_v, v):
            if (v == unknown).any():
                s = int(np.argmax((v == unknown).any(axis=1)))
                raise GolemmError(
                    f"joint state {world.state_label(s)} has no proper continuation; "
                    "the world should have been rejected by validate_world"
                )
            q[done] = 0
            return q, v, sweep
        v = new_v
    raise GolemmError(  # pragma: no cover - excluded by validate_world
        f"value iteration did not reach a fixed point in {n_states + 1} sweeps; "
        "the world has a non-negative cycle"
    )


def _fixed_point_object(world: World, reward: np.ndarray):
    """As :func:`_fixed_point` on Python ints (no overflow), with an explicit known-mask."""
    done = world.all_terminated
    next_state = world.next_state
    v = np.zeros((world.n_states, reward.shape[1]), dtype=object)
    known = np.repeat(done[:, None], reward.shape[1], axis=1)
    floor = -(int(np.abs(reward).max(initial=0)) + 1) * (world.n_states + 2)
    for sweep in range(1, world.n_states + 2):
        succ_known = known[next_state].transpose(0, 2, 1)
        q = reward + v[next_state].transpose(0, 2, 1)
        new_known = succ_known.any(axis=2)
        new_v = np.where(succ_known, q, floor).max(axis=2)
        new_known[done] = True
        new_v = np.where(done[:, None] | ~new_known, 0, new_v)
        if (new_known == known).all() and (new_v == v).all():
            if not known.all():
                raise GolemmError("a joint state has no proper continuation")
            q = np.where(done[:, None, None], 0, q)
            return q, v, sweep
        v, known = new_v, new_known
    raise GolemmError("value iteration did not reach a fixed point")  # pragma: no cover


def evaluate_wvf_policy(world: World, task: Task, penalty, policy: np.ndarray) -> np.ndarray:
    """``Q-bar^pi(s, g, a)`` of a deterministic joint world policy ``policy[s, g]`` (Definition 3), exactly.

    Returns an (S, G, A) object array of Fractions, with ``float('-inf')``
    where following ``pi`` after ``(s, a)`` never terminates every agent
    (improper policies are unbounded from below, Section 2).
    """
    policy = np.asarray(policy, dtype=np.int64)
    if policy.shape != (world.n_states, world.n_joint_goals):
        raise GolemmError(
            f"a joint world policy must have shape (S, G) = ({world.n_states}, {world.n_joint_goals}), "
            f"got {policy.shape}"
        )
    if policy.min(initial=0) < 0 or policy.max(initial=0) >= world.n_actions:
        raise GolemmError(f"policy actions must lie in 0..{world.n_actions - 1}")
    reward, den = extended_team_reward(world, task, as_fraction(penalty))  # (S, G, A)
    reward = np.asarray(reward, dtype=object)
    goals = np.arange(world.n_joint_goals)[None, :]
    states = np.arange(world.n_states)[:, None]
    step_reward = reward[states, goals, policy]  # (S, G)
    step_next = world.next_state[states, policy]  # (S, G)
    value = np.zeros((world.n_states, world.n_joint_goals), dtype=object)
    known = np.repeat(world.all_terminated[:, None], world.n_joint_goals, axis=1)
    for _ in range(world.n_states + 1):
        new_known = known | known[step_next, goals]
        new_value = np.where(world.all_terminated[:, None], 0, step_reward + value[step_next, goals])
        new_value = np.where(new_known, new_value, 0)
        if (new_known == known).all() and (new_value == value).all():
            break
        value, known = new_value, new_known
    succ_value = value[world.next_state].transpose(0, 2, 1)  # (S, G, A)
    succ_known = known[world.next_state].transpose(0, 2, 1)
    q = reward + succ_value
    q = np.where(world.all_terminated[:, None, None], 0, q)
    known_q = succ_known | world.all_terminated[:, None, None]
    out = to_fraction_array(np.where(known_q, q, 0), den)
    out[~known_q] = float("-inf")
    return out
