"""A PettingZoo ``ParallelEnv`` on exactly our world: one agent per agent of the world (extra ``adapters``).

Agents are ``"agent_0" .. "agent_{n-1}"``.  Every agent observes the joint
state index ``s`` (``Discrete(S)``, a ``numpy.int64``: the CM-MDP of Section 2 is fully observed)
and picks its local action (``Discrete(|A^i|)``, names in ``World.actions[i]``).
Agent ``i`` earns ``R^i_M(s, a, P(s, a))`` (or the extended ``R-bar^i`` of
Definition 1 for ``joint_goal`` and ``penalty``).  Agent-level termination: an
agent is ``terminated`` on the step that puts it on a goal and then leaves
``env.agents``, but it stays in the joint state and keeps blocking its cell (as
in the paper's grid).  Its local action is then index 0: goals are absorbing,
so it never moves, though in a coupled world (``random_world``) a terminated
agent's action may still change the others' transitions, and this view fixes
it.  ``state()`` is the joint state index.

>>> from golemm_verify import Task
>>> from golemm_verify.core.worlds import ring_world
>>> world = ring_world(n_agents=2, ring_size=3, goals=((0,), (1,)))
>>> env = GolemmParallelEnv(world, Task.from_rewards(world, [[5], [2]]))
>>> obs, infos = env.reset(options={"state": [(0, False), (2, False)]})
>>> obs, rewards, terms, truncs, infos = env.step({"agent_0": 2, "agent_1": 1})   # WAIT, RIGHT
>>> rewards, terms, env.agents
({'agent_0': 5.0, 'agent_1': -1.0}, {'agent_0': True, 'agent_1': False}, ['agent_1'])
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from ..core.world import Task, World
from ._dynamics import Dynamics


class GolemmParallelEnv(ParallelEnv):
    """A world and a task as a ``pettingzoo.ParallelEnv`` (per-agent view, agent-level termination)."""

    metadata = {"name": "golemm_verify_world_v0", "render_modes": ["ansi"], "is_parallelizable": True}

    def __init__(self, world: World, task: Task, *, penalty=None, joint_goal: int | None = None,
                 max_cycles: int | None = None, render_mode: str | None = None) -> None:
        self.dynamics = Dynamics(world, task, penalty, joint_goal)
        self.world = world
        self.possible_agents = [f"agent_{i}" for i in range(world.n_agents)]
        self.agents: list[str] = []
        self.max_cycles = max_cycles
        self.render_mode = render_mode
        self.state_space = spaces.Discrete(world.n_states)
        self._sizes = [len(acts) for acts in world.actions]
        self._observation_spaces = {agent: spaces.Discrete(world.n_states) for agent in self.possible_agents}
        self._action_spaces = {agent: spaces.Discrete(k) for agent, k in zip(self.possible_agents, self._sizes,
                                                                                strict=True)}
        self._rng = np.random.default_rng()
        self.joint_state = int(self.dynamics.start_states[0])
        self.steps = 0

    def observation_space(self, agent: str) -> spaces.Space:
        """The same space object on every call, as ``parallel_api_test`` requires."""
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space:
        return self._action_spaces[agent]

    def state(self) -> int:
        return self.joint_state

    def reset(self, seed: int | None = None, options: dict | None = None):
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        self.joint_state = self.dynamics.start(options, self._rng)
        self.steps = 0
        done = self.world.terminated[self.joint_state]
        self.agents = [agent for i, agent in enumerate(self.possible_agents) if not done[i]]
        return ({agent: self._observation() for agent in self.agents}, {agent: {} for agent in self.agents})

    def step(self, actions: dict):
        missing = [agent for agent in self.agents if agent not in actions]
        if missing:
            raise ValueError(f"no action for the live agent(s) {missing}")
        local = []
        for i, agent in enumerate(self.possible_agents):
            b = int(actions[agent]) if agent in self.agents else 0
            if not 0 <= b < self._sizes[i]:
                raise ValueError(f"action {actions[agent]!r} of {agent} is outside 0..{self._sizes[i] - 1}")
            local.append(b)
        a = int(np.ravel_multi_index(tuple(local), self._sizes))
        s = self.joint_state
        live = list(self.agents)
        self.joint_state = int(self.world.next_state[s, a])
        self.steps += 1
        index = {agent: i for i, agent in enumerate(self.possible_agents)}
        done = self.world.terminated[self.joint_state]
        out_of_time = self.max_cycles is not None and self.steps >= self.max_cycles
        rewards = {agent: float(self.dynamics.agent_reward_float[s, a, index[agent]]) for agent in live}
        terminations = {agent: bool(done[index[agent]]) for agent in live}
        truncations = {agent: bool(out_of_time and not terminations[agent]) for agent in live}
        self.agents = [agent for agent in live if not (terminations[agent] or truncations[agent])]
        observations = {agent: self._observation() for agent in live}
        infos = {agent: {"joint_action": a} for agent in live}
        return observations, rewards, terminations, truncations, infos

    def _observation(self) -> np.int64:
        """The joint state index as a numpy value of the observation space's dtype (``api_test`` checks it)."""
        return np.int64(self.joint_state)

    def render(self):
        if self.render_mode == "ansi":
            return f"{self.world.state_label(self.joint_state)}\n"
        return None
