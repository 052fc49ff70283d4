"""The world's one-step dynamics as the environment adapters use them (pure numpy, no optional library).

Transitions are the world's ``next_state[s, a]``; agent ``i``'s reward on
``(s, a)`` is ``R^i_M(s, a, P(s, a))`` of the task (Section 2) or, for a
joint goal ``g`` and a penalty, the extended ``R-bar^i(s, g^i, a, P(s, a))`` of
Definition 1, both from :func:`golemm_verify.core.rewards.agent_reward_contributions`.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from functools import cached_property

import numpy as np

from ..core.arithmetic import as_fraction, to_fraction_array
from ..core.errors import GolemmError
from ..core.rewards import agent_reward_contributions, scale_for
from ..core.world import Task, World


@dataclass(frozen=True, eq=False)
class Dynamics:
    """``next_state`` and per-agent rewards ``agent_reward[s, a, i]`` (exact and float64) of one task."""

    world: World
    task: Task
    penalty: Fraction | None = None
    joint_goal: int | None = None

    def __post_init__(self) -> None:
        self.task.check_matches(self.world)
        if (self.penalty is None) != (self.joint_goal is None):
            raise GolemmError("extended rewards (Definition 1) need both a penalty and a joint goal")
        if self.penalty is not None:
            object.__setattr__(self, "penalty", as_fraction(self.penalty))
            if not 0 <= int(self.joint_goal) < self.world.n_joint_goals:
                raise GolemmError(f"joint goal {self.joint_goal!r} is outside 0..{self.world.n_joint_goals - 1}")

    @cached_property
    def _scaled(self) -> tuple[np.ndarray, int]:
        world = self.world
        extra = () if self.penalty is None else (self.penalty,)
        den = scale_for(world, *extra, *self.task.all_rewards())
        parts = agent_reward_contributions(world, self.task, self.penalty, den)
        column = [0] * world.n_agents if self.joint_goal is None else world.joint_goals[int(self.joint_goal)]
        table = np.stack([p[:, :, int(k)] for p, k in zip(parts, column, strict=True)], axis=2)
        return table, den

    @cached_property
    def agent_reward(self) -> np.ndarray:
        """(S, A, n) exact per-agent rewards (Fractions)."""
        table, den = self._scaled
        return to_fraction_array(table, den)

    @cached_property
    def agent_reward_float(self) -> np.ndarray:
        table, den = self._scaled
        return np.asarray(table, dtype=np.float64) / den

    @cached_property
    def start_states(self) -> np.ndarray:
        """Default starts: joint states where no agent has terminated (else every not-all-terminated state)."""
        fresh = np.flatnonzero(~self.world.terminated.any(axis=1))
        return fresh if len(fresh) else np.flatnonzero(~self.world.all_terminated)

    def start(self, options: dict | None, rng: np.random.Generator) -> int:
        """An episode's start: ``options["state"]`` (an index or a label), else uniform over :attr:`start_states`."""
        state = (options or {}).get("state")
        return int(rng.choice(self.start_states)) if state is None else self.state_of(state)

    def state_of(self, state) -> int:
        """A joint-state index from an index or a label."""
        if isinstance(state, (int, np.integer)) and not isinstance(state, bool):
            if not 0 <= int(state) < self.world.n_states:
                raise GolemmError(f"start state {state} is outside 0..{self.world.n_states - 1}")
            return int(state)
        return self.world.state_index(tuple(state))
