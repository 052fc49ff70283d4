"""Tasks (Section 2: the terminal rewards ``R_hat^i`` of every agent's goals) for a given world: the
:func:`tasks` and :func:`task_pairs` strategies, and :func:`instances`, a world with two tasks as the frozen
:class:`Instance` the claim checks consume."""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument

from ...core.arithmetic import as_fraction
from ...core.errors import GolemmError
from ...core.world import RewardBounds, Task, World
from ._checks import _check_flag
from .random_worlds import worlds


def _check_world(world) -> World:
    if not isinstance(world, World):
        raise InvalidArgument(f"world={world!r} must be a golemm_verify.core.world.World")
    return world


def _rational_bounds(reward_range, denominators) -> tuple[Fraction, Fraction, tuple[int, ...]]:
    if isinstance(reward_range, (str, bytes)) or not isinstance(reward_range, Sequence) or len(reward_range) != 2:
        raise InvalidArgument(f"reward_range={reward_range!r} must be a pair (low, high)")
    try:
        lo, hi = (as_fraction(x) for x in reward_range)
    except GolemmError as exc:
        raise InvalidArgument(f"reward_range={reward_range!r}: {exc}") from exc
    if lo > hi:
        raise InvalidArgument(f"reward_range={reward_range!r} has low > high")
    if isinstance(denominators, (str, bytes)) or not isinstance(denominators, Sequence):
        raise InvalidArgument(f"denominators={denominators!r} must be a sequence of positive ints")
    dens = []
    for q in denominators:
        if isinstance(q, bool) or not isinstance(q, numbers.Integral) or q < 1:
            raise InvalidArgument(f"denominators={denominators!r} must hold positive integers, got {q!r}")
        if math.ceil(lo * q) <= math.floor(hi * q) and int(q) not in dens:
            dens.append(int(q))
    if not dens:
        raise InvalidArgument(
            f"no rational with a denominator in denominators={denominators!r} lies in reward_range={reward_range!r}"
        )
    return lo, hi, tuple(dens)


@st.composite
def _rationals(draw, lo: Fraction, hi: Fraction, dens: tuple[int, ...]):
    q = draw(st.sampled_from(dens))
    p = draw(st.integers(math.ceil(lo * q), math.floor(hi * q)))
    return Fraction(p, q)


def _symmetric_ok(world: World) -> bool:
    return world.homogeneous and len(set(world.goals)) == 1


@st.composite
def _tasks(draw, world: World, lo, hi, dens, ties, symmetric, name: str):
    values = _rationals(lo, hi, dens)
    ties = draw(st.booleans()) if ties is None else ties
    if symmetric is None:
        symmetric = draw(st.booleans()) if _symmetric_ok(world) and world.n_agents > 1 else False
    # Every reward is drawn whatever ``ties`` and ``symmetric`` say, and the unused
    # ones are ignored: all branches make the same choices, so the shrinker prefers
    # the flags False rather than whichever branch draws fewer values.
    drawn = [tuple(draw(values) for _ in gs) for gs in world.goals]
    rows = [row[:1] * len(row) if ties else row for row in drawn]
    if symmetric:
        rows = [rows[0]] * world.n_agents
    rows = tuple(rows)
    return Task(rows, name=name)


def tasks(
    world: World,
    *,
    reward_range=(-10, 10),
    denominators: Sequence[int] = (1, 2),
    ties: bool | None = None,
    symmetric: bool | None = None,
    name: str = "task",
) -> st.SearchStrategy[Task]:
    """Terminal-reward tasks ``R_hat^i`` (Section 2) for ``world``; shrinks to all-zero rewards.

    Parameters
    ----------
    reward_range : (low, high)
        Every terminal reward lies in ``[low, high]`` (rational-like numbers).
    denominators : sequence of int
        Rewards are ``p / q`` with ``q`` drawn from these (the first is the simplest).
    ties : bool or None
        True: all goals of an agent get the same reward, so goal choices tie.
        None: drawn.
    symmetric : bool or None
        True: every agent gets the same rewards (needs a homogeneous world with
        identical goal sets), so the task is permutation-symmetric
        (Section 3.3.2).  None: drawn for homogeneous worlds, else False.

    Examples
    --------
    >>> from hypothesis import find, settings
    >>> once = settings(database=None, derandomize=True)
    >>> from golemm_verify.core.worlds import ring_world
    >>> w = ring_world(n_agents=1, ring_size=3, goals=((0, 2),))
    >>> find(tasks(w), lambda t: True, settings=once).goal_reward
    ((Fraction(0, 1), Fraction(0, 1)),)
    >>> tasks(w, reward_range=(3, 1))
    Traceback (most recent call last):
      ...
    hypothesis.errors.InvalidArgument: reward_range=(3, 1) has low > high
    """
    world = _check_world(world)
    lo, hi, dens = _rational_bounds(reward_range, denominators)
    ties = _check_flag(ties, "ties")
    symmetric = _check_flag(symmetric, "symmetric")
    if symmetric and not _symmetric_ok(world):
        raise InvalidArgument(
            f"symmetric=True needs a homogeneous world with identical goal sets, but world "
            f"{world.name} has homogeneous={world.homogeneous!r}, goals={world.goals!r}"
        )
    if not isinstance(name, str):
        raise InvalidArgument(f"name={name!r} must be a string")
    return _tasks(world, lo, hi, dens, ties, symmetric, name)


def _largest_reward(world: World, task: Task) -> Fraction:
    """The ``r_max`` that :meth:`RewardBounds.of` derives from ``world`` and ``task`` alone."""
    payable = (~world.terminated[:, None, :]) & (world.terminates_at < 0)
    nums = np.asarray(world.reward_numerator)[payable]
    background = Fraction(int(nums.max()), world.reward_denominator) if nums.size else Fraction(0)
    return max([background, Fraction(0), *task.all_rewards()])


@st.composite
def _task_pairs(draw, world, lo, hi, dens, ties, symmetric, different_ranges):
    if symmetric is None:
        symmetric = draw(st.booleans()) if _symmetric_ok(world) and world.n_agents > 1 else False
    if ties is None:
        ties = draw(st.booleans())
    first = draw(_tasks(world, lo, hi, dens, ties, symmetric, "task"))
    second = draw(_tasks(world, lo, hi, dens, ties, symmetric, "other task"))
    if different_ranges is None:
        different_ranges = draw(st.booleans())
    if different_ranges:
        top = _largest_reward(world, first) + draw(st.integers(1, 20))
        agent = draw(st.integers(0, world.n_agents - 1))
        goal = draw(st.integers(0, len(world.goals[agent]) - 1))
        rows = [list(r) for r in second.goal_reward]
        for i in range(world.n_agents) if symmetric else [agent]:
            for k in range(len(rows[i])) if ties else [goal]:
                rows[i][k] = top
        second = Task(tuple(tuple(r) for r in rows), name=second.name)
    return first, second


def task_pairs(
    world: World,
    *,
    reward_range=(-10, 10),
    denominators: Sequence[int] = (1, 2),
    ties: bool | None = None,
    symmetric: bool | None = None,
    different_ranges: bool | None = None,
) -> st.SearchStrategy[tuple[Task, Task]]:
    """Two tasks ``(task, other_task)`` for ``world`` (Theorems 4-5 transfer from one to the other).

    Both are drawn as by :func:`tasks` with the same options (and the same
    drawn ``ties`` / ``symmetric``).  ``different_ranges=True`` then raises one
    reward of ``other_task`` (a whole row with ``ties``, for every agent with
    ``symmetric``) to ``r + d``, ``d`` in ``1 .. 20``, where ``r`` is the
    ``r_max`` of ``RewardBounds.of(world, task)``: the second task's rewards
    exceed the first task's range (and may exceed ``reward_range``), so a
    penalty computed from the first task's range alone is above the bound of
    Definition 1 for the second.  ``False``: no such guarantee.  None: drawn.

    >>> from hypothesis import find, settings
    >>> once = settings(database=None, derandomize=True)
    >>> from golemm_verify.core.worlds import ring_world
    >>> w = ring_world(n_agents=1, ring_size=3, goals=((0,),))
    >>> t1, t2 = find(task_pairs(w, different_ranges=True), lambda p: True,
    ...               settings=once)
    >>> t1.goal_reward, t2.goal_reward
    (((Fraction(0, 1),),), ((Fraction(1, 1),),))
    """
    world = _check_world(world)
    lo, hi, dens = _rational_bounds(reward_range, denominators)
    ties = _check_flag(ties, "ties")
    symmetric = _check_flag(symmetric, "symmetric")
    different_ranges = _check_flag(different_ranges, "different_ranges")
    if symmetric and not _symmetric_ok(world):
        raise InvalidArgument(
            f"symmetric=True needs a homogeneous world with identical goal sets, but world "
            f"{world.name} has homogeneous={world.homogeneous!r}, goals={world.goals!r}"
        )
    return _task_pairs(world, lo, hi, dens, ties, symmetric, different_ranges)


# ====================================================================== instances
@dataclass(frozen=True, eq=False)
class Instance:
    """A world and two of its tasks: what a claim check consumes.

    ``task`` plays ``M`` (or ``M_1``) and ``other_task`` plays ``M_2`` of
    Theorems 4-5.
    """

    world: World
    task: Task
    other_task: Task

    @property
    def bounds(self) -> RewardBounds:
        """``[R_min, R_max]`` over the world and both tasks (Section 2).

        The tightest bounds of :meth:`RewardBounds.of`; when no payable reward is
        negative (e.g. one agent whose only step enters its goal, with zero
        terminal rewards), the paper's ``R_min < 0`` is met with ``R_min = -1``
        (whether or not :meth:`RewardBounds.of` itself falls back so).
        """
        try:
            return RewardBounds.of(self.world, self.task, self.other_task)
        except GolemmError:
            r_max = max(_largest_reward(self.world, self.task), _largest_reward(self.world, self.other_task))
            return RewardBounds(Fraction(-1), r_max)

    def __repr__(self) -> str:
        def rows(t: Task) -> list[list[str]]:
            return [[str(r) for r in row] for row in t.goal_reward]

        return (
            f"Instance({self.world.summary()}; {self.world.description}; "
            f"task={rows(self.task)}, other_task={rows(self.other_task)})"
        )


@st.composite
def _instances(draw, world_strategy, task_options):
    world = draw(world_strategy)
    lo, hi, dens, ties, symmetric, different_ranges = task_options
    if symmetric and not _symmetric_ok(world):
        symmetric = False  # only reachable with homogeneous=None drawing False: no symmetry
    first, second = draw(_task_pairs(world, lo, hi, dens, ties, symmetric, different_ranges))
    return Instance(world, first, second)


def instances(
    *,
    min_agents: int = 1,
    max_agents: int = 3,
    max_local_states: int = 3,
    max_actions: int = 2,
    max_goals: int = 2,
    coupled: bool | None = None,
    homogeneous: bool | None = None,
    restricted_joint_states: bool | None = None,
    start_terminated: bool | None = None,
    several_terminate_at_once: bool = False,
    jointly_unreachable: bool = False,
    blocked_goal: bool = False,
    reward_range=(-10, 10),
    denominators: Sequence[int] = (1, 2),
    ties: bool | None = None,
    symmetric: bool | None = None,
    different_ranges: bool | None = None,
) -> st.SearchStrategy[Instance]:
    """A world (:func:`worlds`, same options) with two tasks (:func:`task_pairs`, same options).

    ``symmetric=True`` needs ``homogeneous=True``.  The special cases are
    guaranteed by construction and confirmed by their checkers:
    ``several_terminate_at_once`` (:func:`has_simultaneous_termination`),
    ``jointly_unreachable`` (:func:`has_jointly_unreachable_goal`),
    ``blocked_goal`` (:func:`has_blocked_goal`).

    >>> from hypothesis import find, settings
    >>> from golemm_verify.instances.strategies import has_jointly_unreachable_goal
    >>> once = settings(database=None, derandomize=True)
    >>> inst = find(instances(jointly_unreachable=True), lambda i: True,
    ...             settings=once)
    >>> inst.world.n_agents, inst.world.goals, has_jointly_unreachable_goal(inst.world)
    (2, ((1, 2), (1, 2)), True)
    """
    symmetric = _check_flag(symmetric, "symmetric")
    if symmetric and homogeneous is not True:
        raise InvalidArgument(f"symmetric=True needs homogeneous=True, got homogeneous={homogeneous!r}")
    world_strategy = worlds(
        min_agents=min_agents,
        max_agents=max_agents,
        max_local_states=max_local_states,
        max_actions=max_actions,
        max_goals=max_goals,
        coupled=coupled,
        homogeneous=homogeneous,
        restricted_joint_states=restricted_joint_states,
        start_terminated=start_terminated,
        several_terminate_at_once=several_terminate_at_once,
        jointly_unreachable=jointly_unreachable,
        blocked_goal=blocked_goal,
    )
    lo, hi, dens = _rational_bounds(reward_range, denominators)
    options = (
        lo,
        hi,
        dens,
        _check_flag(ties, "ties"),
        symmetric,
        _check_flag(different_ranges, "different_ranges"),
    )
    return _instances(world_strategy, options)
