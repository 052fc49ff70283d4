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
return, with ``V*`` and the policy's return there; :func:`assert_zero_shot_optimal`
judges the policies Theorem 5 infers from a WVF for other tasks.  Each returns the
:class:`~golemm_verify.interfaces.compare.Judgement` when it passes; a failure is an
:class:`OracleMismatch` (an :class:`AssertionError`) carrying it as ``.judgement``,
and with ``raise_on_failure=False`` the failing judgement is returned instead (as
:func:`golemm_verify.interfaces.compare.judge` does, the non-raising API).  Every
message uses the report's words: per task ``values``, ``policy`` and ``zero-shot
policy``, each ``ok`` or ``FAIL`` with its own count.

The Hypothesis strategies of :mod:`golemm_verify.instances.strategies` are re-exported:
:func:`worlds`, :func:`tasks`, :func:`task_pairs`, :func:`instances`,
:func:`ring_worlds`, :func:`grid_worlds`.  With golemm-verify installed, pytest
also loads the fixtures of :mod:`golemm_verify.interfaces.pytest_plugin` (the paper's worlds).
"""

from __future__ import annotations

import numpy as np

from ..core.diameter import default_penalty
from ..core.errors import GolemmError
from ..core.world import Task, World
from ..files.answers import WVF_KINDS, Axes, IndexMap, answer_from_array
from ..instances.strategies import grid_worlds, instances, ring_worlds, task_pairs, tasks, worlds
from .compare import Judgement, Tolerance, _show, describe_origin, judge, loss_value, part_tally

__all__ = [
    "OracleMismatch",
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


class OracleMismatch(AssertionError):
    """The AssertionError every kit assertion raises; ``.judgement`` is the full
    :class:`~golemm_verify.interfaces.compare.Judgement` (the same object ``raise_on_failure=False`` returns)."""

    def __init__(self, message: str, judgement: Judgement):
        super().__init__(message)
        self.judgement = judgement


def _settle(j: Judgement, failed: bool, message, raise_on_failure: bool) -> Judgement:
    """Return the judgement, or raise :class:`OracleMismatch` carrying it when ``failed`` and asked to."""
    if failed and raise_on_failure:
        raise OracleMismatch(message(), j)
    return j


def _tolerance(atol, rtol) -> Tolerance:
    return Tolerance(atol=atol, rtol=rtol)


def _penalty(world: World, task: Task, kind: str, penalty):
    if kind not in WVF_KINDS:
        return None
    return default_penalty(world, task) if penalty is None else penalty


def assert_matches_oracle(world: World, values, *, task: Task, penalty=None, atol=0, rtol=0,
                          kind: str | None = None, index_map: IndexMap | None = None,
                          raise_on_failure: bool = True) -> Judgement:
    """Assert ``|values - exact| <= atol + rtol |exact|`` everywhere (exactly, for Fractions with zero tolerance).

    ``values`` is ``Q_M`` (S, A) or ``Q-bar_M`` (S, G, A) (or a ``V`` table with
    ``kind``); a WVF is judged against ``solve_wvf`` with ``penalty`` (default: the
    bound of Definition 1 over ``world`` and ``task``, ``D`` = live joint states).
    Returns the :class:`~golemm_verify.interfaces.compare.Judgement`; on a failure
    raises :class:`OracleMismatch` (an AssertionError, the judgement as
    ``.judgement``), or with ``raise_on_failure=False`` returns the failing judgement.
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

    def message() -> str:
        w = v.worst
        where = Axes(world).describe(answer.kind, tuple(w["indices"]))
        text = (f"{_NAMES[answer.kind]} of task {task.name!r} differs from the oracle at {where}: yours "
                f"{w['theirs']}, exact {w['exact']} (|error| {v.max_error:.6g}); "
                f"{j.verdicts()[0].text()} at atol={atol}, rtol={rtol}")
        return text + (f"; note: {v.note}" if v.note else "")

    return _settle(j, not v.ok, message, raise_on_failure)


def assert_zero_shot_optimal(world: World, wvf, *, task: Task, other_tasks, penalty=None, atol=0, rtol=0,
                             index_map: IndexMap | None = None, raise_on_failure: bool = True) -> Judgement:
    """Assert that the policy inferred by Theorem 5 from the WVF ``wvf`` of ``task`` is optimal for every other task.

    ``wvf`` is ``Q-bar_M1(s, g, a)`` (S, G, A) (or fewer goals with an
    ``index_map`` declaring a goal subset); for each task ``M2`` of
    ``other_tasks`` the greedy policy of ``Q~_M2(s, a) = max_g {Q-bar_M1(s, g, a) +
    sum_i (R_hat_M2^i - R_hat_M1^i)(g^i) 1[s^i not in G^i]}`` must lose no
    return from any live start (the ``zero-shot policy`` verdict; the inferred
    values are judged too, and reported, but do not fail this assertion).
    ``penalty`` defaults to Definition 1's bound over ``world``, ``task`` and
    ``other_tasks``.  The failure names the task, its worst start and the
    entries of ``wvf`` it came from; it is an :class:`OracleMismatch` carrying
    the judgement, returned instead with ``raise_on_failure=False``.
    """
    other_tasks = list(other_tasks)
    if not other_tasks:
        raise GolemmError("assert_zero_shot_optimal needs at least one other task")
    answer = answer_from_array(world, np.asarray(wvf), kind="wvf", index_map=index_map, path="wvf", field="wvf")
    penalty = default_penalty(world, task, *other_tasks) if penalty is None else penalty
    j = judge(world, task, answer, penalty=penalty, other_tasks=other_tasks, tolerance=_tolerance(atol, rtol))
    failed = [z for z in j.zero_shot if not z.policy.ok]

    def message() -> str:
        z = failed[0]
        worst = z.worst_start
        origin = next(o for o in z.origins if o["start"] == worst["s"])
        verdict = next(v for v in j.verdicts() if v.task == z.task and v.part == "zero-shot policy")
        return (f"{part_tally(j.verdicts(), 'zero-shot policy')}, inferred by Theorem 5 from the WVF of task "
                f"{task.name!r}; task {z.task!r}: {verdict.text()}, worst from s={_show(worst['s'])}: return "
                f"{worst['v_pi']} instead of V* = {worst['v_star']} (lost {worst['lost']}); {describe_origin(origin)}")

    return _settle(j, bool(failed), message, raise_on_failure)


def assert_policy_optimal(world: World, policy, *, task: Task, penalty=None, atol=0, rtol=0,
                          index_map: IndexMap | None = None, raise_on_failure: bool = True) -> Judgement:
    """Assert that the deterministic ``policy`` loses no return (beyond the tolerance) from any live start.

    ``policy[s]`` (S,) is a joint policy for ``task``; ``policy[s, g]`` (S, G) a
    joint world policy judged against ``V-bar*`` (Definition 3) with ``penalty``.
    A failure raises :class:`OracleMismatch` (the judgement as ``.judgement``),
    or with ``raise_on_failure=False`` the failing judgement is returned.
    """
    policy = np.asarray(policy)
    kind = "wvf_policy" if policy.ndim == 2 else "policy"
    answer = answer_from_array(world, policy, kind=kind, index_map=index_map, path="policy", field="policy")
    j = judge(world, task, answer, penalty=_penalty(world, task, kind, penalty), tolerance=_tolerance(atol, rtol))
    p = j.policies[0]

    def message() -> str:
        worst = max(p.return_lost, key=lambda e: loss_value(e["lost"]))
        where = f"s={_show(worst['s'])}" + (f", g={_show(worst['g'])}" if "g" in worst else "")
        bad = next((e for e in p.not_optimal if e["index"] == worst["index"]), None)
        action = "" if bad is None else (f"; its action there {_show(bad['action'])} is not optimal (optimal: "
                                         f"{', '.join(_show(a) for a in bad['optimal_actions'])})")
        return (f"the policy of task {task.name!r}: {j.verdicts()[0].text()}; worst from {where}: return "
                f"{worst['v_pi']} instead of V* = {worst['v_star']} (lost {worst['lost']}){action}")

    return _settle(j, not p.ok, message, raise_on_failure)
