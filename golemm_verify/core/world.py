"""The world: a background CM-MDP with agent-level goals (paper, Section 2).

A :class:`World` holds the background CM-MDP ``M_B`` and the goal sets; a
:class:`Task` holds the per-agent terminal rewards that pick one task ``M`` out
of the world.  Everything is stored as small integer tables:

``joint_states[s]``      the local-state index of each agent in joint state ``s``; shape (S, n)
``joint_actions[a]``     the local action index of each agent in joint action ``a``; shape (A, n)
``next_state[s, a]``     deterministic transition ``P(s, a)``; shape (S, A), int32 (int64 from 2**31 states)
``background_reward``    ``R_B^i(s, a, P(s, a))`` as exact rationals; shape (S, A, n), stored as integer
                         ``reward_numerator`` over one ``reward_denominator``, in the smallest signed dtype
                         that holds the largest magnitude (int8 for the usual small step costs; Python
                         integers in an object array beyond 2**62)
``goals[i]``             ``G^i`` as local-state indices of agent ``i``

The compact dtypes are chosen from the values themselves, never by wrapping; code that does arithmetic on
``reward_numerator`` widens it first (``astype(np.int64)``, ``np.int64(x)`` in the compiled kernels).

Agent ``i`` is *terminated* in joint state ``s`` when ``s^i`` is in ``G^i``.
A terminated agent never changes state and earns 0 (agent-level termination).
On the step where a non-terminated agent enters a goal it earns that goal's
terminal reward of the task instead of the background reward.

The constructor validates the paper's assumptions and raises an
:class:`~golemm_verify.core.errors.InvalidWorldError` subclass naming the broken
assumption with a witness.  Background rewards on the step where an agent
terminates are ignored (overridden by the task's terminal reward).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass
from fractions import Fraction
from functools import cached_property

import numpy as np

from ._jit import HAVE_NUMBA, njit
from .arithmetic import as_fraction, common_denominator, compact_integers, smallest_int_dtype, to_fraction_array
from .errors import (
    GoalNotAbsorbingError,
    InvalidTaskError,
    MalformedWorldError,
    NonNegativeCycleError,
    NoTerminationError,
    RewardBoundsError,
    TransitionOutOfRangeError,
    WorldTooLargeError,
)

#: Default cap on joint states a builder will enumerate.
MAX_JOINT_STATES = 2_000_000


@dataclass(frozen=True, eq=False)
class World:
    """Background CM-MDP with goal sets (Section 2).  Use :meth:`from_tables` or a builder.

    Parameters are the tables described in the module docstring; rewards are
    held as integer numerators ``reward_numerator`` over one positive
    ``reward_denominator``.

    >>> from golemm_verify.core.worlds import ring_world
    >>> w = ring_world(n_agents=2, ring_size=3, goals=((0,), (1,)))
    >>> w.n_agents, w.n_states, w.n_actions, w.n_joint_goals
    (2, 16, 9, 1)
    """

    name: str
    local_states: tuple[tuple[Hashable, ...], ...]
    actions: tuple[tuple[str, ...], ...]
    goals: tuple[tuple[int, ...], ...]
    joint_states: np.ndarray
    next_state: np.ndarray
    reward_numerator: np.ndarray
    reward_denominator: int
    homogeneous: bool = False
    description: str = ""

    def __post_init__(self) -> None:
        # compact storage, never wrapped: int32 successors where they fit, rewards in the smallest dtype of
        # their largest magnitude (int8 for the usual small step costs), before the checks read them
        if isinstance(self.next_state, np.ndarray) and self.next_state.dtype.kind in "iu":
            object.__setattr__(self, "next_state", _successor_table(self.next_state))
        if isinstance(self.reward_numerator, np.ndarray):
            object.__setattr__(self, "reward_numerator", compact_integers(self.reward_numerator, symmetric=True))
        validate_world(self)

    # ----------------------------------------------------------------- factories
    @classmethod
    def from_tables(
        cls,
        *,
        name: str,
        local_states: Sequence[Sequence[Hashable]],
        actions: Sequence[Sequence[str]],
        goals: Sequence[Sequence[int]],
        joint_states: Sequence[Sequence[int]] | np.ndarray,
        next_state: Sequence[Sequence[int]] | np.ndarray,
        background_reward,
        homogeneous: bool = False,
        description: str = "",
        reward_denominator: int = 1,
    ) -> World:
        """Build a world from explicit tables; rewards may be ints, Fractions, decimal floats or strings.

        ``background_reward`` has shape (S, A, n).  The joint actions are the
        full product of the per-agent action sets in C order (agent 0 slowest).
        An integer array may be given as numerators over ``reward_denominator``
        (the stored tables are the same as for the equivalent Fractions, reduced).
        """
        if not isinstance(name, str):
            raise MalformedWorldError(f"world name must be a string, got {name!r}")
        local_states_t = tuple(tuple(ls) for ls in local_states)
        actions_t = tuple(tuple(str(x) for x in acts) for acts in actions)
        try:
            goals_t = tuple(tuple(int(g) for g in gs) for gs in goals)
        except (TypeError, ValueError) as exc:
            raise MalformedWorldError(f"goals must be lists of local-state indices: {exc}") from exc
        js = _int_array(joint_states, "joint_states", ndim=2)
        ns = _int_array(next_state, "next_state", ndim=2, keep_dtype=True)
        if isinstance(background_reward, np.ndarray) and background_reward.dtype != object:
            rewards = background_reward
        else:
            try:
                rewards = np.asarray(background_reward, dtype=object)
            except ValueError as exc:
                raise MalformedWorldError(f"background_reward is not a rectangular (S, A, n) table: {exc}") from exc
        if rewards.ndim != 3:
            raise MalformedWorldError(
                f"background_reward must have shape (S, A, n), got an array of shape {rewards.shape}"
            )
        num_arr, den = _scale_rewards(rewards)
        if reward_denominator != 1:
            num_arr, den = _over_denominator(num_arr, den * reward_denominator)
        return cls(
            name=name,
            local_states=local_states_t,
            actions=actions_t,
            goals=goals_t,
            joint_states=js,
            next_state=ns,
            reward_numerator=num_arr,
            reward_denominator=den,
            homogeneous=homogeneous,
            description=description,
        )

    # --------------------------------------------------------------- sizes
    @property
    def n_agents(self) -> int:
        return len(self.local_states)

    @property
    def n_states(self) -> int:
        return int(self.joint_states.shape[0])

    @property
    def n_actions(self) -> int:
        return int(self.next_state.shape[1])

    @cached_property
    def joint_actions(self) -> np.ndarray:
        """(A, n) local action indices; the product of ``actions`` in C order."""
        sizes = [len(a) for a in self.actions]
        grid = np.indices(sizes).reshape(len(sizes), -1).T
        return np.ascontiguousarray(grid, dtype=np.int64)

    @cached_property
    def joint_goals(self) -> np.ndarray:
        """(G, n) goal indices ``k`` (into ``goals[i]``) of every joint goal of the product ``G = G^1 x ... x G^n``."""
        sizes = [len(g) for g in self.goals]
        grid = np.indices(sizes).reshape(len(sizes), -1).T
        return np.ascontiguousarray(grid, dtype=np.int64)

    @property
    def n_joint_goals(self) -> int:
        return math.prod(len(g) for g in self.goals)

    # --------------------------------------------------------------- termination
    @cached_property
    def goal_index(self) -> np.ndarray:
        """(S, n): index ``k`` of agent ``i``'s goal in ``goals[i]`` when terminated in ``s``, else -1."""
        out = np.full(self.joint_states.shape, -1, dtype=np.int64)
        for i, gs in enumerate(self.goals):
            lookup = np.full(len(self.local_states[i]), -1, dtype=np.int64)
            lookup[list(gs)] = np.arange(len(gs))
            out[:, i] = lookup[self.joint_states[:, i]]
        return out

    @cached_property
    def terminated(self) -> np.ndarray:
        """(S, n) bool: agent ``i`` has terminated in ``s`` (``s^i in G^i``)."""
        return self.goal_index >= 0

    @cached_property
    def all_terminated(self) -> np.ndarray:
        """(S,) bool: every agent has terminated in ``s``."""
        return self.terminated.all(axis=1)

    @cached_property
    def terminates_at(self) -> np.ndarray:
        """(S, A, n): goal index entered by agent ``i`` on ``(s, a)`` if it terminates on that step, else -1.

        The smallest signed integer dtype that holds every goal index (int8 up to 127 goals per agent).
        """
        dtype = smallest_int_dtype(-1, max(len(g) for g in self.goals))
        out = np.empty((*self.next_state.shape, self.n_agents), dtype=dtype)
        if HAVE_NUMBA:
            _terminates_at_rows(self.next_state, self.terminated, self.goal_index, out)
            return out
        for rows in state_chunks(self):
            out[rows] = np.where(self.terminated[rows, None, :], -1, self.goal_index[self.next_state[rows]])
        return out

    # --------------------------------------------------------------- rewards
    @cached_property
    def team_background_numerator(self) -> np.ndarray:
        """(S, A) ``sum_i R_B^i(s, a)`` numerators (over ``reward_denominator``) of the agents live in ``s`` that do
        not terminate on ``(s, a)``: the part of every task's team reward no terminal reward replaces (Section 2).

        Python integers (object) when an int64 sum could overflow.
        """
        numerator = np.asarray(self.reward_numerator)
        paid = ~self.terminated[:, None, :] & (self.terminates_at < 0)  # (S, A, n)
        largest = max(int(numerator.max(initial=0)), -int(numerator.min(initial=0)))
        wide = numerator.dtype == object or largest * self.n_agents >= 2**62
        out = np.where(paid, numerator.astype(object if wide else np.int64), 0).sum(axis=2)
        return out.astype(object) if wide else out

    @cached_property
    def goal_entries(self) -> tuple[tuple[np.ndarray, np.ndarray], ...]:
        """Per agent ``i``: the flat indices ``s * A + a`` of the pairs on which it terminates and the goal index it
        enters there (:attr:`terminates_at`), in increasing index order."""
        out = []
        for i in range(self.n_agents):
            entered = self.terminates_at[:, :, i].ravel()
            where = np.flatnonzero(entered >= 0)
            out.append((where, entered[where].astype(np.int64)))
        return tuple(out)

    @property
    def background_reward(self) -> np.ndarray:
        """(S, A, n) background rewards ``R_B^i`` as an object array of Fractions."""
        return to_fraction_array(self.reward_numerator, self.reward_denominator)

    @property
    def background_reward_float(self) -> np.ndarray:
        return np.asarray(self.reward_numerator, dtype=np.float64) / self.reward_denominator

    # --------------------------------------------------------------- labels
    @cached_property
    def _state_lookup(self) -> dict[tuple[int, ...], int]:
        return {tuple(int(x) for x in row): s for s, row in enumerate(self.joint_states)}

    def state_index(self, joint_state: Sequence[Hashable]) -> int:
        """Index of the joint state whose local states are the labels ``joint_state``."""
        if len(joint_state) != self.n_agents:
            raise MalformedWorldError(
                f"a joint state of {self.name} has {self.n_agents} agents, got {joint_state!r}"
            )
        try:
            idx = tuple(self.local_states[i].index(x) for i, x in enumerate(joint_state))
        except ValueError as exc:
            raise MalformedWorldError(f"{joint_state!r} is not a joint state of {self.name}") from exc
        if idx not in self._state_lookup:
            raise MalformedWorldError(f"{joint_state!r} is not a valid joint state of {self.name}")
        return self._state_lookup[idx]

    def state_label(self, s: int) -> tuple:
        """Local-state labels of joint state ``s``."""
        return tuple(self.local_states[i][int(x)] for i, x in enumerate(self.joint_states[s]))

    def action_label(self, a: int) -> tuple[str, ...]:
        return tuple(self.actions[i][int(x)] for i, x in enumerate(self.joint_actions[a]))

    def joint_goal_label(self, g: int) -> tuple:
        return tuple(
            self.local_states[i][self.goals[i][int(k)]] for i, k in enumerate(self.joint_goals[g])
        )

    def joint_goal_index(self, goal_indices: Sequence[int]) -> int:
        """Flat index of the joint goal with per-agent goal indices ``goal_indices``."""
        sizes = [len(g) for g in self.goals]
        return int(np.ravel_multi_index(tuple(int(k) for k in goal_indices), sizes))

    def action_index(self, joint_action: Sequence[str]) -> int:
        try:
            idx = tuple(self.actions[i].index(x) for i, x in enumerate(joint_action))
        except ValueError as exc:
            raise MalformedWorldError(f"{joint_action!r} is not a joint action of {self.name}") from exc
        return int(np.ravel_multi_index(idx, [len(a) for a in self.actions]))

    def summary(self) -> str:
        goals = ", ".join(str(len(g)) for g in self.goals)
        return (
            f"{self.name}: n={self.n_agents} agents, |S|={self.n_states} joint states, "
            f"|A|={self.n_actions} joint actions, |G^i|=({goals}), |G|={self.n_joint_goals} joint goals"
        )


def _over_denominator(numerators: np.ndarray, denominator) -> tuple[np.ndarray, int]:
    """Integer ``numerators / denominator`` reduced to the smallest common denominator (as :func:`_scale_rewards`)."""
    if isinstance(denominator, bool) or not isinstance(denominator, int) or denominator < 1:
        raise MalformedWorldError(f"reward_denominator must be a positive int, got {denominator!r}")
    if numerators.dtype == object:
        common = math.gcd(denominator, *(int(x) for x in numerators.ravel()))
    else:
        common = math.gcd(denominator, int(np.gcd.reduce(numerators.ravel(), initial=0)))
    if common == 1:
        return numerators, denominator
    return numerators // common, denominator // common


def _scale_rewards(rewards: np.ndarray) -> tuple[np.ndarray, int]:
    """Integer numerators over one common denominator; each distinct value is read once."""
    if rewards.dtype.kind == "b":
        raise MalformedWorldError("background rewards must be numbers, got a boolean table")
    if rewards.dtype.kind in "iu":  # the extremes, not one Python int per entry
        if rewards.size and max(int(rewards.max()), -int(rewards.min())) >= 2**62:
            return rewards.astype(object), 1
        return compact_integers(rewards, symmetric=True), 1
    flat = rewards.ravel()
    if rewards.dtype.kind == "f":
        distinct, inverse = np.unique(flat, return_inverse=True)
        fractions = [as_fraction(float(x)) for x in distinct]
    else:
        cache: dict = {}
        inverse = np.empty(len(flat), dtype=np.int64)
        fractions = []
        for k, x in enumerate(flat):
            key = (type(x), x)
            if key not in cache:
                cache[key] = len(fractions)
                fractions.append(as_fraction(x))
            inverse[k] = cache[key]
    den = common_denominator(fractions)
    nums = [int(f * den) for f in fractions]
    if max((abs(x) for x in nums), default=0) >= 2**62:
        table = np.array(nums, dtype=object)
    else:
        table = compact_integers(np.array(nums, dtype=np.int64), symmetric=True)
    return table[inverse].reshape(rewards.shape), den


# ====================================================================== tasks
@dataclass(frozen=True)
class Task:
    """Per-agent terminal rewards ``R_hat^i(g)`` (Section 2); ``goal_reward[i][k]`` for goal ``goals[i][k]``."""

    goal_reward: tuple[tuple[Fraction, ...], ...]
    name: str = ""

    @classmethod
    def background(cls, world: World) -> Task:
        """The background task ``M_B``: every terminal reward is 0."""
        return cls(tuple(tuple(Fraction(0) for _ in g) for g in world.goals), name="background")

    @classmethod
    def from_rewards(cls, world: World, goal_reward, name: str = "") -> Task:
        """Task from nested per-agent sequences of terminal rewards (any rational-like numbers).

        A flat sequence is accepted for homogeneous worlds with identical goal
        sets and then applies to every agent.
        """
        rows = list(goal_reward)
        if rows and not isinstance(rows[0], (list, tuple, np.ndarray)):
            labels = {
                tuple(world.local_states[i][k] for k in gs) for i, gs in enumerate(world.goals)
            }
            if len(labels) != 1:
                raise InvalidTaskError(
                    "a flat list of goal rewards needs every agent to have the same goals"
                )
            rows = [rows] * world.n_agents
        task = cls(tuple(tuple(as_fraction(x) for x in row) for row in rows), name=name)
        task.check_matches(world)
        return task

    def check_matches(self, world: World) -> None:
        if len(self.goal_reward) != world.n_agents:
            raise InvalidTaskError(
                f"task {self.name!r} gives rewards for {len(self.goal_reward)} agents, "
                f"world {world.name} has {world.n_agents}"
            )
        for i, (row, gs) in enumerate(zip(self.goal_reward, world.goals, strict=True)):
            if len(row) != len(gs):
                raise InvalidTaskError(
                    f"task {self.name!r} gives agent {i} {len(row)} goal rewards, it has {len(gs)} goals"
                )

    def all_rewards(self) -> list[Fraction]:
        return [r for row in self.goal_reward for r in row]


@dataclass(frozen=True)
class RewardBounds:
    """``[r_min, r_max]`` with ``r_min < 0 <= r_max`` bounding every reward (Section 2)."""

    r_min: Fraction
    r_max: Fraction

    def __post_init__(self) -> None:
        object.__setattr__(self, "r_min", as_fraction(self.r_min))
        object.__setattr__(self, "r_max", as_fraction(self.r_max))
        if not self.r_min < 0:
            raise RewardBoundsError(f"the paper needs r_min < 0, got r_min = {self.r_min}")
        if not self.r_max >= 0:
            raise RewardBoundsError(f"the paper needs r_max >= 0, got r_max = {self.r_max}")

    @classmethod
    def of(cls, world: World, *tasks: Task) -> RewardBounds:
        """Tightest bounds over the world's background rewards and every terminal reward of ``tasks``.

        Only rewards that can actually be paid count: background rewards of
        non-terminated agents on steps where they do not terminate.  When no
        reward is negative, ``r_min = -1`` (any negative bound is valid then).
        """
        rewards = _payable_background_extremes(world) + [r for t in tasks for r in t.all_rewards()]
        r_min = min(rewards, default=Fraction(0))
        r_max = max([*rewards, Fraction(0)])
        if r_min >= 0:
            # Section 2 needs r_min < 0; with no negative reward every negative bound is valid.
            r_min = Fraction(-1)
        return cls(r_min, r_max)

    def check(self, world: World, *tasks: Task) -> None:
        """Raise :class:`RewardBoundsError` naming the first reward outside ``[r_min, r_max]``."""
        for task in tasks:
            task.check_matches(world)
            for i, row in enumerate(task.goal_reward):
                for k, r in enumerate(row):
                    if not self.r_min <= r <= self.r_max:
                        goal = world.local_states[i][world.goals[i][k]]
                        raise RewardBoundsError(
                            f"terminal reward {r} of agent {i} at goal {goal!r} in task "
                            f"{task.name!r} is outside [r_min, r_max] = [{self.r_min}, {self.r_max}]",
                            witness=(task.name, i, goal, r),
                        )
        payable = _payable_mask(world)
        nums = np.asarray(world.reward_numerator)
        low = nums < self.r_min * world.reward_denominator
        high = nums > self.r_max * world.reward_denominator
        bad = np.argwhere(payable & (low | high))
        if len(bad):
            s, a, i = (int(x) for x in bad[0])
            r = Fraction(int(nums[s, a, i]), world.reward_denominator)
            raise RewardBoundsError(
                f"background reward {r} of agent {i} at state {world.state_label(s)} action "
                f"{world.action_label(a)} is outside [r_min, r_max] = [{self.r_min}, {self.r_max}]",
                witness=(s, a, i, r),
            )


def _payable_mask(world: World) -> np.ndarray:
    """(S, A, n) True where the background reward is actually paid."""
    return (~world.terminated[:, None, :]) & (world.terminates_at < 0)


def _payable_background_extremes(world: World) -> list[Fraction]:
    """The smallest and largest background reward actually paid (as :func:`_payable_mask`; none if nothing
    is paid), chunk by chunk."""
    nums = np.asarray(world.reward_numerator)
    if HAVE_NUMBA and nums.dtype != object:
        found, low, high = _payable_extremes(world.terminated, world.terminates_at, nums)
        return [Fraction(int(x), world.reward_denominator) for x in (low, high)] if found else []
    low = high = None
    for rows in state_chunks(world):
        paid = nums[rows][~world.terminated[rows, None, :] & (world.terminates_at[rows] < 0)]
        if len(paid):
            low = paid.min() if low is None else min(low, paid.min())
            high = paid.max() if high is None else max(high, paid.max())
    return [] if low is None else [Fraction(int(x), world.reward_denominator) for x in (low, high)]


# ====================================================================== builder
def build_world(
    *,
    name: str,
    local_states: Sequence[Sequence[Hashable]],
    actions: Sequence[Sequence[str]],
    goals: Sequence[Sequence[Hashable]],
    step: Callable[[tuple, tuple], tuple[tuple, Sequence]],
    is_valid: Callable[[tuple], bool] | None = None,
    homogeneous: bool = False,
    description: str = "",
    max_joint_states: int = MAX_JOINT_STATES,
) -> World:
    """Enumerate a world from a step function over labels.

    ``step(joint_state, joint_action)`` returns ``(next_joint_state, rewards)``
    where both joint tuples hold labels and ``rewards[i]`` is agent ``i``'s
    background reward.  ``is_valid(joint_state)`` selects the valid joint states
    (default: all of the product).  ``goals[i]`` holds labels of ``local_states[i]``.
    The size of the product is checked against ``max_joint_states`` before
    anything is enumerated.
    """
    local_states = [tuple(ls) for ls in local_states]
    actions = [tuple(a) for a in actions]
    n_product = math.prod(len(ls) for ls in local_states)
    n_actions = math.prod(len(a) for a in actions)
    check_size(n_product, n_actions, len(local_states), max_joint_states=max_joint_states, what=name)
    index_of = [{x: k for k, x in enumerate(ls)} for ls in local_states]
    try:
        goal_idx = [[index_of[i][g] for g in gs] for i, gs in enumerate(goals)]
    except KeyError as exc:
        raise MalformedWorldError(f"goal {exc.args[0]!r} is not a local state of its agent") from exc
    labels = [
        js for js in itertools.product(*local_states) if is_valid is None or is_valid(js)
    ]
    if not labels:
        raise MalformedWorldError(f"world {name} has no valid joint state")
    state_of = {js: s for s, js in enumerate(labels)}
    joint_actions = list(itertools.product(*actions))
    next_state = np.empty((len(labels), len(joint_actions)), dtype=np.int64)
    rewards = np.empty((len(labels), len(joint_actions), len(local_states)), dtype=object)
    for s, js in enumerate(labels):
        for a, ja in enumerate(joint_actions):
            nxt, rew = step(js, ja)
            nxt = tuple(nxt)
            rew = list(rew)
            if len(rew) != len(local_states):
                raise MalformedWorldError(
                    f"world {name}: step({js!r}, {ja!r}) returns {len(rew)} rewards for "
                    f"{len(local_states)} agents: {rew!r}",
                    witness=(js, ja),
                )
            if nxt not in state_of:
                raise TransitionOutOfRangeError(
                    f"world {name}: step({js!r}, {ja!r}) returns {nxt!r}, not a valid joint state",
                    witness=(js, ja, nxt),
                )
            next_state[s, a] = state_of[nxt]
            rewards[s, a, :] = rew
    joint_states = np.array(
        [[index_of[i][x] for i, x in enumerate(js)] for js in labels], dtype=np.int64
    )
    return World.from_tables(
        name=name,
        local_states=local_states,
        actions=actions,
        goals=goal_idx,
        joint_states=joint_states,
        next_state=next_state,
        background_reward=rewards,
        homogeneous=homogeneous,
        description=description,
    )


#: Memory budget for one solve, in bytes (override per call).
DEFAULT_MEMORY_BUDGET = 8 * 2**30


def check_size(
    n_states: int,
    n_actions: int,
    n_agents: int,
    *,
    max_joint_states: int = MAX_JOINT_STATES,
    memory_budget: int | None = None,
    what: str = "world",
    reward_bytes: int = 8,
) -> None:
    """Refuse, before allocation, a world whose tables would not fit in memory.

    The tables as :class:`World` stores them: ``next_state`` (4 bytes per (s, a) as int32, 8 from 2**31
    joint states), and per agent a background numerator of ``reward_bytes`` (8 unless the caller knows its
    rewards' compact dtype, as the cell builders do) and a ``terminates_at`` byte.
    """
    memory_budget = DEFAULT_MEMORY_BUDGET if memory_budget is None else memory_budget
    table_bytes = n_states * n_actions * ((4 if n_states < 2**31 else 8) + (reward_bytes + 1) * max(n_agents, 1))
    if n_states > max_joint_states:
        raise WorldTooLargeError(
            f"{what}: {n_states:,} joint states exceed the limit of {max_joint_states:,}; "
            f"its transition and reward tables alone would need about {_gib(table_bytes)}",
            witness=n_states,
        )
    if table_bytes > memory_budget:
        raise WorldTooLargeError(
            f"{what}: {n_states:,} joint states x {n_actions:,} joint actions need about "
            f"{_gib(table_bytes)} for the transition and reward tables, over the budget of "
            f"{_gib(memory_budget)}",
            witness=table_bytes,
        )


def _gib(n_bytes: float) -> str:
    return f"{n_bytes / 2**30:,.2f} GiB"


# ====================================================================== validation
def validate_world(world: World) -> None:
    """Check every assumption of Section 2; raise the matching error with a witness.

    Order: table shapes and ranges; goals absorbing (a terminated agent keeps its
    state and earns 0); from every state some action sequence terminates every
    agent; every cycle of not-all-terminated joint states has team reward < 0.
    """
    _check_tables(world)
    _check_goals_absorbing(world)
    _check_termination_possible(world)
    _check_cycles_negative(world)


def _successor_table(next_state: np.ndarray) -> np.ndarray:
    """``next_state`` as int32 when its values fit (fewer than 2**31 joint states), else unchanged in int64."""
    if next_state.size and (int(next_state.min()) < -(2**31) or int(next_state.max()) >= 2**31):
        return np.ascontiguousarray(next_state, dtype=np.int64) if next_state.dtype.kind == "i" else next_state
    return np.ascontiguousarray(next_state, dtype=np.int32)


def _int_array(x, what: str, ndim: int, keep_dtype: bool = False) -> np.ndarray:
    try:
        arr = np.asarray(x)
    except Exception as exc:  # ragged input
        raise MalformedWorldError(f"{what} is not a rectangular table: {exc}") from exc
    if arr.dtype == object or not (np.issubdtype(arr.dtype, np.integer) or arr.size == 0):
        if arr.size and np.issubdtype(arr.dtype, np.floating) and np.all(arr == np.round(arr)):
            arr = arr.astype(np.int64)
        else:
            raise MalformedWorldError(f"{what} must hold integers, got dtype {arr.dtype}")
    if arr.ndim != ndim:
        raise MalformedWorldError(f"{what} must be a {ndim}-d table, got shape {arr.shape}")
    if keep_dtype and arr.dtype.kind in "iu":  # no int64 copy of a table World compacts anyway
        return np.ascontiguousarray(arr)
    return np.ascontiguousarray(arr, dtype=np.int64)


def _check_tables(world: World) -> None:
    n = world.n_agents
    if n < 1:
        raise MalformedWorldError("a world needs at least one agent")
    if len(world.actions) != n or len(world.goals) != n:
        raise MalformedWorldError(
            f"world {world.name}: {n} agents but {len(world.actions)} action sets and "
            f"{len(world.goals)} goal sets"
        )
    for i in range(n):
        if not world.local_states[i]:
            raise MalformedWorldError(f"agent {i} has no local state")
        if not world.actions[i]:
            raise MalformedWorldError(f"agent {i} has no action")
        if not world.goals[i]:
            raise MalformedWorldError(f"agent {i} has no goal: the paper needs G^i non-empty")
        if len(set(world.goals[i])) != len(world.goals[i]):
            raise MalformedWorldError(f"agent {i} lists a goal twice: {world.goals[i]}")
        bad = [g for g in world.goals[i] if not 0 <= g < len(world.local_states[i])]
        if bad:
            raise MalformedWorldError(f"agent {i}'s goal index {bad[0]} names no local state")
    js = world.joint_states
    if js.ndim != 2 or js.shape[1] != n or js.shape[0] == 0:
        raise MalformedWorldError(f"joint_states must have shape (S, {n}) with S >= 1, got {js.shape}")
    for i in range(n):
        col = js[:, i]
        if col.min() < 0 or col.max() >= len(world.local_states[i]):
            s = int(np.argmax((col < 0) | (col >= len(world.local_states[i]))))
            raise MalformedWorldError(
                f"joint state {s} gives agent {i} local state index {int(col[s])}, "
                f"outside 0..{len(world.local_states[i]) - 1}",
                witness=s,
            )
    if len({tuple(r) for r in js.tolist()}) != js.shape[0]:
        raise MalformedWorldError("joint_states lists the same joint state twice")
    n_actions = math.prod(len(a) for a in world.actions)
    ns = world.next_state
    if ns.shape != (js.shape[0], n_actions):
        raise MalformedWorldError(
            f"next_state must have shape (S, A) = ({js.shape[0]}, {n_actions}), got {ns.shape}"
        )
    if ns.size and (int(ns.min()) < 0 or int(ns.max()) >= js.shape[0]):  # the extremes first: no (S, A) mask
        s, a = (int(x) for x in np.argwhere((ns < 0) | (ns >= js.shape[0]))[0])
        raise TransitionOutOfRangeError(
            f"next_state[{s}, {a}] = {int(ns[s, a])} is not a joint state index (0..{js.shape[0] - 1})",
            witness=(s, a, int(ns[s, a])),
        )
    rn = np.asarray(world.reward_numerator)
    if rn.shape != (js.shape[0], n_actions, n):
        raise MalformedWorldError(
            f"background_reward must have shape (S, A, n) = ({js.shape[0]}, {n_actions}, {n}), "
            f"got {rn.shape}"
        )
    if not isinstance(world.reward_denominator, int) or world.reward_denominator < 1:
        raise MalformedWorldError("reward_denominator must be a positive int")


#: (joint state, joint action, agent) entries of one chunk of the validity checks' temporaries.
CHECK_CHUNK = 2**22


def state_chunks(world: World):
    """Slices of joint states whose (S, A, n) temporaries stay near :data:`CHECK_CHUNK` entries, in order."""
    rows = max(1, CHECK_CHUNK // max(world.n_actions * world.n_agents, 1))
    for start in range(0, world.n_states, rows):
        yield slice(start, min(start + rows, world.n_states))


def _first_where(world: World, mask_of) -> tuple[int, ...] | None:
    """First index (row-major) where ``mask_of(rows)`` (an (s, A, n) bool array) holds, chunk by chunk."""
    for rows in state_chunks(world):
        hit = np.argwhere(mask_of(rows))
        if len(hit):
            return (rows.start + int(hit[0][0]), *(int(x) for x in hit[0][1:]))
    return None


def _check_goals_absorbing(world: World) -> None:
    term = world.terminated  # (S, n)
    js, ns = world.joint_states, world.next_state
    rn = np.asarray(world.reward_numerator)
    if HAVE_NUMBA and rn.dtype != object:
        found = _first_not_absorbing(ns, js, term, rn)
        moved, earned = found[:3], found[3:]
        first, first_earned = (None if moved[0] < 0 else moved), (None if earned[0] < 0 else earned)
    else:
        first = _first_where(world, lambda r: term[r, None, :] & (js[ns[r]] != js[r, None, :]))
        first_earned = None if first is not None else _first_where(world, lambda r: term[r, None, :] & (rn[r] != 0))
    if first is not None:
        s, a, i = (int(x) for x in first)
        raise GoalNotAbsorbingError(
            f"goals are not absorbing: agent {i} has terminated at {world.state_label(s)[i]!r} "
            f"in joint state {world.state_label(s)} but action {world.action_label(a)} moves it to "
            f"{world.state_label(int(world.next_state[s, a]))[i]!r}",
            witness=(s, a, i),
        )
    if first_earned is not None:
        s, a, i = (int(x) for x in first_earned)
        r = Fraction(int(world.reward_numerator[s, a, i]), world.reward_denominator)
        raise GoalNotAbsorbingError(
            f"goals are not absorbing: agent {i} has terminated in joint state "
            f"{world.state_label(s)} but earns {r} under action {world.action_label(a)}",
            witness=(s, a, i),
        )


def can_terminate(world: World) -> np.ndarray:
    """(S,) bool: some action sequence from ``s`` terminates every agent."""
    ok = world.all_terminated.copy()
    if HAVE_NUMBA:
        _can_terminate_rows(world.next_state, ok)
        return ok
    while True:
        new = ok | ok[world.next_state].any(axis=1)
        if (new == ok).all():
            return ok
        ok = new


def _check_termination_possible(world: World) -> None:
    ok = can_terminate(world)
    if not ok.all():
        s = int(np.argmin(ok))
        raise NoTerminationError(
            f"no action sequence from joint state {world.state_label(s)} terminates every agent, "
            "so no proper joint policy exists there (Section 2)",
            witness=s,
        )


def _check_cycles_negative(world: World) -> None:
    """Every cycle among not-all-terminated states must have team reward < 0 (exactly)."""
    if _every_cycle_edge_negative(world):
        return
    live = ~world.all_terminated
    no_termination = (world.terminates_at < 0).all(axis=2)  # cycle edges never terminate anyone
    edge_mask = live[:, None] & live[world.next_state] & no_termination
    src, act = np.nonzero(edge_mask)
    if len(src) == 0:
        return
    dst = world.next_state[src, act]
    edge_rewards = np.asarray(world.reward_numerator)[src, act, :]
    if edge_rewards.dtype != object and int(np.abs(edge_rewards).max(initial=0)) * world.n_agents >= 2**62:
        edge_rewards = edge_rewards.astype(object)
    weight = edge_rewards.sum(axis=1)  # terminated agents earn 0
    if (weight < 0).all():
        return
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    n_states = world.n_states
    graph = coo_matrix((np.ones(len(src)), (src, dst)), shape=(n_states, n_states)).tocsr()
    _, comp = connected_components(graph, directed=True, connection="strong")
    inside = comp[src] == comp[dst]
    suspicious = inside & (weight >= 0)
    if not suspicious.any():
        return
    cycle = _find_nonnegative_cycle(src[inside], dst[inside], weight[inside], comp[src[inside]])
    if cycle is None:
        return
    labels = [world.state_label(s) for s in cycle]
    raise NonNegativeCycleError(
        "a cycle of joint states that are not all terminated has team reward >= 0, so improper "
        f"policies are not unbounded from below (Section 2): {' -> '.join(map(str, labels))}",
        witness=cycle,
    )


def _every_cycle_edge_negative(world: World) -> bool:
    """True when every edge a cycle of live joint states could use (live to live, nobody terminating) has
    team reward < 0: then every such cycle is negative.  Chunk by chunk, no edge list (the common case)."""
    rn = np.asarray(world.reward_numerator)
    if rn.dtype == object or world.n_agents * max(int(rn.max(initial=0)), -int(rn.min(initial=0))) >= 2**62:
        return False  # sums could overflow int64: the exact path below
    if HAVE_NUMBA:
        return not _some_live_edge_nonnegative(world.next_state, world.all_terminated, world.terminates_at, rn)
    live = ~world.all_terminated
    for rows in state_chunks(world):
        edge = live[rows, None] & live[world.next_state[rows]] & (world.terminates_at[rows] < 0).all(axis=2)
        if edge.any() and rn[rows][edge].sum(axis=1).max() >= 0:
            return False
    return True


def _find_nonnegative_cycle(src, dst, weight, comp) -> list[int] | None:
    """A cycle with total integer weight >= 0, or None.

    Weights w are turned into w' = (N + 1) w + 1 so that a cycle has w-weight >= 0
    iff it has w'-weight > 0, then Bellman-Ford finds a negative cycle of -w'.
    """
    import networkx as nx

    nodes = np.unique(np.concatenate([src, dst]))
    big = len(nodes) + 1
    graph = nx.DiGraph()
    for u, v, w in zip(src.tolist(), dst.tolist(), np.asarray(weight).tolist(), strict=True):
        cost = -(big * int(w) + 1)
        if u == v:
            if w >= 0:
                return [u, u]
            continue
        if graph.has_edge(u, v) and graph[u][v]["cost"] <= cost:
            continue
        graph.add_edge(u, v, cost=cost)
    source = "source"
    for u in list(graph.nodes):
        graph.add_edge(source, u, cost=0)
    try:
        cycle = nx.find_negative_cycle(graph, source, weight="cost")
    except nx.NetworkXError:
        return None
    return [int(x) for x in cycle if x != source]


# ====================================================================== compiled checks
# One pass over the compact tables each, no temporaries; without numba the numpy chunks above run instead
# (the reference: tests/test_fast_build.py compares both, witnesses included).
@njit
def _terminates_at_rows(next_state, terminated, goal_index, out):  # pragma: no cover - compiled
    """:attr:`World.terminates_at` into ``out`` (S, A, n)."""
    for s in range(next_state.shape[0]):
        for a in range(next_state.shape[1]):
            s2 = next_state[s, a]
            for i in range(terminated.shape[1]):
                out[s, a, i] = -1 if terminated[s, i] else goal_index[s2, i]


@njit
def _first_not_absorbing(next_state, joint_states, terminated, reward_numerator):  # pragma: no cover - compiled
    """First ``(s, a, i)`` (row-major) where a terminated agent moves, then the first where one earns
    a nonzero background reward; ``-1`` triples where there is none."""
    move = (-1, -1, -1)
    earn = (-1, -1, -1)
    for s in range(next_state.shape[0]):
        for a in range(next_state.shape[1]):
            s2 = next_state[s, a]
            for i in range(terminated.shape[1]):
                if not terminated[s, i]:
                    continue
                if move[0] < 0 and joint_states[s2, i] != joint_states[s, i]:
                    move = (s, a, i)
                if earn[0] < 0 and reward_numerator[s, a, i] != 0:
                    earn = (s, a, i)
            if move[0] >= 0:
                return move[0], move[1], move[2], earn[0], earn[1], earn[2]
    return move[0], move[1], move[2], earn[0], earn[1], earn[2]


@njit
def _can_terminate_rows(next_state, ok):  # pragma: no cover - compiled
    """:func:`can_terminate` in place (``ok`` starts as "all terminated"), Gauss-Seidel sweeps to the fixpoint."""
    changed = True
    while changed:
        changed = False
        for s in range(next_state.shape[0]):
            if ok[s]:
                continue
            for a in range(next_state.shape[1]):
                if ok[next_state[s, a]]:
                    ok[s] = True
                    changed = True
                    break


@njit
def _some_live_edge_nonnegative(next_state, all_terminated, terminates_at, reward_numerator):  # pragma: no cover
    """Some edge between live joint states on which nobody terminates has team reward >= 0 (int64 sums;
    the caller checked they cannot overflow)."""
    for s in range(next_state.shape[0]):
        if all_terminated[s]:
            continue
        for a in range(next_state.shape[1]):
            if all_terminated[next_state[s, a]]:
                continue
            team = 0
            nobody = True
            for i in range(terminates_at.shape[2]):
                if terminates_at[s, a, i] >= 0:
                    nobody = False
                    break
                team += np.int64(reward_numerator[s, a, i])
            if nobody and team >= 0:
                return True
    return False


@njit
def _payable_extremes(terminated, terminates_at, reward_numerator):  # pragma: no cover - compiled
    """``(found, low, high)``: the extremes of the background rewards actually paid (:func:`_payable_mask`)."""
    found = False
    low = np.int64(0)
    high = np.int64(0)
    for s in range(terminates_at.shape[0]):
        for a in range(terminates_at.shape[1]):
            for i in range(terminates_at.shape[2]):
                if terminated[s, i] or terminates_at[s, a, i] >= 0:
                    continue
                x = np.int64(reward_numerator[s, a, i])
                if not found or x < low:
                    low = x
                if not found or x > high:
                    high = x
                found = True
    return found, low, high
