"""A test kit for other projects' test suites: check a solver or learner against the exact oracle.

>>> from hypothesis import given
>>> from golemm_verify.interfaces.testing import assert_matches_oracle, instances
>>> @given(instances(max_agents=2))
... def test_my_solver(inst):
...     q = my_solver(inst.world, inst.task)          # your (S, A) table, floats
...     assert_matches_oracle(inst.world, q, task=inst.task, atol=1e-9)

:func:`assert_matches_oracle` takes a task's ``Q_M[s, a]`` (S, A), a world value
function ``Q-bar_M[s, g, a]`` (S, G, A) or, with ``kind="v"`` / ``"wvf_v"``,
value tables, as floats or exact Fractions, in our index order (or give
``index_map``); it fails with an :class:`AssertionError` naming the worst
entry by its labels and both values.  :func:`assert_policy_optimal` takes a
deterministic policy ``pi[s]`` (S,) or joint world policy ``pi-bar[s, g]``
(S, G), evaluates it exactly and fails naming the start that loses the most
return, with ``V*`` and the policy's return there.  Both return the
:class:`~golemm_verify.interfaces.compare.Judgement` when they pass.

The Hypothesis strategies of :mod:`golemm_verify.instances.strategies` are re-exported:
:func:`worlds`, :func:`tasks`, :func:`task_pairs`, :func:`instances`,
:func:`ring_worlds`, :func:`grid_worlds`.  With golemm-verify installed, pytest
also loads the fixtures of :mod:`golemm_verify.interfaces.pytest_plugin` (the paper's worlds).
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from ..core.diameter import default_penalty
from ..core.errors import GolemmError
from ..core.world import Task, World
from ..files.answers import WVF_KINDS, Axes, IndexMap, answer_from_array
from ..instances.strategies import grid_worlds, instances, ring_worlds, task_pairs, tasks, worlds
from .compare import Judgement, Tolerance, describe_origin, judge

__all__ = [
    "assert_matches_oracle",
    "assert_policy_optimal",
    "assert_zero_shot_optimal",
    "grid_worlds",
    "instances",
    "ring_worlds",
    "task_pairs",
    "tasks",
    "worlds",
]

_NAMES = {"q": "Q_M(s, a)", "v": "V_M(s)", "wvf": "Q-bar_M(s, g, a)", "wvf_v": "V-bar_M(s, g)"}


def _tolerance(atol, rtol) -> Tolerance:
    return Tolerance(atol=atol, rtol=rtol)


def _penalty(world: World, task: Task, kind: str, penalty):
    if kind not in WVF_KINDS:
        return None
    return default_penalty(world, task) if penalty is None else penalty


def _loss(value) -> Fraction | float:
    """A reported loss (an int, a rational string, a float or ``"inf"``) as a number, exactly where it is exact."""
    if value == "inf":
        return math.inf
    return Fraction(value) if isinstance(value, (int, str)) else float(value)


def assert_matches_oracle(world: World, values, *, task: Task, penalty=None, atol=0, rtol=0,
                          kind: str | None = None, index_map: IndexMap | None = None) -> Judgement:
    """Assert ``|values - exact| <= atol + rtol |exact|`` everywhere (exactly, for Fractions with zero tolerance).

    ``values`` is ``Q_M`` (S, A) or ``Q-bar_M`` (S, G, A) (or a ``V`` table with
    ``kind``); a WVF is judged against ``solve_wvf`` with ``penalty`` (default: the
    bound of Definition 1 over ``world`` and ``task``, ``D`` = live joint states).
    """
    values = np.asarray(values)
    if kind is None and values.ndim == 3:
        kind = "wvf"
    elif kind is None and values.shape == (world.n_states, world.n_actions):
        kind = "q"
    answer = answer_from_array(world, values, kind=kind, index_map=index_map, path="values", field="values")
    if answer.kind not in _NAMES:
        raise GolemmError("assert_matches_oracle compares values; for a policy use assert_policy_optimal")
    j = judge(world, task, answer, penalty=_penalty(world, task, answer.kind, penalty),
              tolerance=_tolerance(atol, rtol))
    v = j.values
    if not v.ok:
        w = v.worst
        where = Axes(world).describe(answer.kind, tuple(w["indices"]))
        raise AssertionError(
            f"{_NAMES[answer.kind]} of task {task.name!r} differs from the oracle at {where}: yours {w['theirs']}, "
            f"exact {w['exact']} (|error| {v.max_error:.6g}); {v.beyond} of {v.compared} entries beyond "
            f"atol={atol}, rtol={rtol}"
        )
    return j


def assert_zero_shot_optimal(world: World, wvf, *, task: Task, other_tasks, penalty=None, atol=0, rtol=0,
                             index_map: IndexMap | None = None) -> Judgement:
    """Assert that the policy inferred by Theorem 5 from the WVF ``wvf`` of ``task`` is optimal for every other task.

    ``wvf`` is ``Q-bar_M1(s, g, a)`` (S, G, A) (or fewer goals with an
    ``index_map`` declaring a goal subset); for each task ``M2`` of
    ``other_tasks`` the greedy policy of ``Q~_M2(s, a) = max_g {Q-bar_M1(s, g, a) +
    sum_i (R_hat_M2^i - R_hat_M1^i)(g^i) 1[s^i not in G^i]}`` must lose no
    return from any live start.  ``penalty`` defaults to Definition 1's bound
    over ``world``, ``task`` and ``other_tasks``.  The failure names the task,
    the start and the entries of ``wvf`` it came from.
    """
    other_tasks = list(other_tasks)
    if not other_tasks:
        raise GolemmError("assert_zero_shot_optimal needs at least one other task")
    answer = answer_from_array(world, np.asarray(wvf), kind="wvf", index_map=index_map, path="wvf", field="wvf")
    penalty = default_penalty(world, task, *other_tasks) if penalty is None else penalty
    j = judge(world, task, answer, penalty=penalty, other_tasks=other_tasks, tolerance=_tolerance(atol, rtol))
    failed = [z for z in j.zero_shot if not z.policy.ok]
    if failed:
        z = failed[0]
        worst = max(z.policy.return_lost, key=lambda e: _loss(e["lost"]))
        origin = next((o for o in z.origins if o["start"] == worst["s"]), z.origins[0])
        names = ", ".join(repr(f.task) for f in failed)
        raise AssertionError(
            f"zero-shot inference (Theorem 5) from the WVF of task {task.name!r} is not optimal for {names}; "
            f"task {z.task!r} loses return from {len(z.policy.return_lost)} of {z.policy.starts} live starts, "
            f"worst from s={worst['s']}: return {worst['v_pi']} instead of V* = {worst['v_star']} "
            f"(lost {worst['lost']}); {describe_origin(origin)}"
        )
    return j


def assert_policy_optimal(world: World, policy, *, task: Task, penalty=None, atol=0, rtol=0,
                          index_map: IndexMap | None = None) -> Judgement:
    """Assert that the deterministic ``policy`` loses no return (beyond the tolerance) from any live start.

    ``policy[s]`` (S,) is a joint policy for ``task``; ``policy[s, g]`` (S, G) a
    joint world policy judged against ``V-bar*`` (Definition 3) with ``penalty``.
    """
    policy = np.asarray(policy)
    kind = "wvf_policy" if policy.ndim == 2 else "policy"
    answer = answer_from_array(world, policy, kind=kind, index_map=index_map, path="policy", field="policy")
    j = judge(world, task, answer, penalty=_penalty(world, task, kind, penalty), tolerance=_tolerance(atol, rtol))
    p = j.policies[0]
    if not p.ok:
        worst = max(p.return_lost, key=lambda e: _loss(e["lost"]))
        where = f"s={worst['s']}" + (f", g={worst['g']}" if "g" in worst else "")
        bad = next((e for e in p.not_optimal if e["index"] == worst["index"]), None)
        action = "" if bad is None else f"; its action there {bad['action']} is not optimal ({bad['optimal_actions']})"
        raise AssertionError(
            f"the policy loses return for task {task.name!r} from {len(p.return_lost)} of {p.starts} live starts; "
            f"worst from {where}: return {worst['v_pi']} instead of V* = {worst['v_star']} "
            f"(lost {worst['lost']}){action}"
        )
    return j
