"""A Gymnasium environment on exactly our world: a centralised controller (optional extra ``adapters``).

Observation: the joint state index ``s`` (``Discrete(S)``; ``World.state_label(s)``
gives its labels).  Action: the joint action index ``a`` (``Discrete(A)``,
``World.action_label(a)``).  The transition is ``next_state[s, a]``; the reward
is the team reward ``sum_i R^i_M(s, a, P(s, a))`` of the task (Section 2), or
the extended team reward of Definition 2 for a joint goal (``joint_goal`` and
``penalty``), with the per-agent rewards in ``info["agent_rewards"]``.
``terminated`` is True when every agent has terminated; ``truncated`` after
``max_episode_steps`` steps when given.  ``reset(options={"state": s})``
starts at ``s`` (an index or a label); by default the start is drawn uniformly
from the joint states where no agent has terminated.

>>> from golemm_verify import Task
>>> from golemm_verify.core.worlds import ring_world
>>> world = ring_world(n_agents=1, ring_size=3, goals=((0,),))
>>> env = GolemmEnv(world, Task.from_rewards(world, [[5]]))
>>> s, info = env.reset(options={"state": [(1, False)]})
>>> s, reward, terminated, truncated, info = env.step(world.action_index(["LEFT"]))
>>> world.state_label(s), reward, terminated
(((0, False),), -1.0, False)
>>> s, reward, terminated, truncated, info = env.step(world.action_index(["WAIT"]))
>>> world.state_label(s), reward, terminated, info["agent_rewards"]
(((0, True),), 5.0, True, (5.0,))
"""

from __future__ import annotations

import gymnasium as gym
from gymnasium import spaces

from ..core.world import Task, World
from ._dynamics import Dynamics

ENV_ID = "golemm-verify/World-v0"


class GolemmEnv(gym.Env):
    """A world and a task as a ``gymnasium.Env`` (joint state in, joint action out)."""

    metadata = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(self, world: World, task: Task, *, penalty=None, joint_goal: int | None = None,
                 max_episode_steps: int | None = None, render_mode: str | None = None) -> None:
        self.dynamics = Dynamics(world, task, penalty, joint_goal)
        self.world = world
        self.observation_space = spaces.Discrete(world.n_states)
        self.action_space = spaces.Discrete(world.n_actions)
        self.max_episode_steps = max_episode_steps
        self.render_mode = render_mode
        self.state = int(self.dynamics.start_states[0])
        self.steps = 0

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self.state = self.dynamics.start(options, self.np_random)
        self.steps = 0
        return self.state, self._info(())

    def step(self, action):
        a = int(action)
        if not 0 <= a < self.world.n_actions:
            raise ValueError(f"joint action {action!r} is outside 0..{self.world.n_actions - 1}")
        s = self.state
        rewards = tuple(float(r) for r in self.dynamics.agent_reward_float[s, a])
        self.state = int(self.world.next_state[s, a])
        self.steps += 1
        terminated = bool(self.world.all_terminated[self.state])
        truncated = self.max_episode_steps is not None and self.steps >= self.max_episode_steps and not terminated
        return self.state, float(sum(rewards)), terminated, bool(truncated), self._info(rewards)

    def _info(self, rewards: tuple) -> dict:
        return {"agent_rewards": rewards, "terminated_agents": tuple(bool(x) for x in
                                                                    self.world.terminated[self.state])}

    def render(self):
        if self.render_mode == "ansi":
            return f"{self.world.state_label(self.state)}\n"
        return None


def _register() -> None:
    if ENV_ID not in gym.registry:
        gym.register(id=ENV_ID, entry_point=f"{__name__}:GolemmEnv")


_register()

__all__ = ["ENV_ID", "GolemmEnv"]
