"""Greedy policies and their rollouts (Section 2; retrievals after Theorem 1).

A rollout follows a greedy joint action from a start state until every agent
has terminated and records the trajectory, each agent's rewards, the team
return, and which goal each agent ended at.  Ties between optimal actions are
broken by the smallest joint-action index unless ``tie_break`` says otherwise.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from .errors import GolemmError
from .rewards import agent_reward_contributions, scale_for
from .solve import TaskSolution, WVFSolution
from .world import World


@dataclass(frozen=True)
class Trajectory:
    """One episode: ``states[t]``, ``actions[t]``, ``agent_rewards[t][i]`` for t = 0..T-1.

    ``termination_step[i]`` is ``T^i`` of Section 2 (the step whose next state
    puts agent ``i`` on a goal; -1 when it had terminated at the start) and
    ``final_goal[i]`` is the label of the goal agent ``i`` ended at.
    """

    states: tuple[int, ...]
    actions: tuple[int, ...]
    agent_rewards: tuple[tuple[Fraction, ...], ...]
    termination_step: tuple[int, ...]
    final_goal: tuple

    @property
    def team_return(self) -> Fraction:
        return sum((sum(r) for r in self.agent_rewards), Fraction(0))

    @property
    def agent_returns(self) -> tuple[Fraction, ...]:
        n = len(self.termination_step)
        return tuple(sum((r[i] for r in self.agent_rewards), Fraction(0)) for i in range(n))

    def __len__(self) -> int:
        return len(self.actions)


def _rollout(
    world: World,
    start: int,
    choose: Callable[[int], int],
    agent_reward: Callable[[int, int], tuple[Fraction, ...]],
) -> Trajectory:
    s = int(start)
    states, actions, rewards = [s], [], []
    step_of = [-1 if world.terminated[s, i] else None for i in range(world.n_agents)]
    for t in range(world.n_states + 1):
        if world.all_terminated[s]:
            break
        a = int(choose(s))
        nxt = int(world.next_state[s, a])
        for i in range(world.n_agents):
            if step_of[i] is None and world.terminated[nxt, i]:
                step_of[i] = t
        actions.append(a)
        rewards.append(agent_reward(s, a))
        states.append(nxt)
        s = nxt
    else:
        raise GolemmError(f"rollout from {world.state_label(start)} did not terminate (improper policy)")
    final = tuple(world.state_label(s)[i] for i in range(world.n_agents))
    return Trajectory(tuple(states), tuple(actions), tuple(rewards), tuple(step_of), final)


def _choose(optimal: Callable[[int], np.ndarray], tie_break: str, seed: int | None):
    rng = np.random.default_rng(seed)

    def choose(s: int) -> int:
        acts = optimal(s)
        if tie_break == "first":
            return int(acts[0])
        if tie_break == "last":
            return int(acts[-1])
        if tie_break == "random":
            return int(rng.choice(acts))
        raise GolemmError(f"tie_break must be 'first', 'last' or 'random', got {tie_break!r}")

    return choose


def rollout_task(
    solution: TaskSolution, start: int, *, tie_break: str = "first", seed: int | None = None
) -> Trajectory:
    """Follow ``pi*(s) in argmax_a Q*(s, a)`` from ``start``; rewards are the task's."""
    world, task = solution.world, solution.task
    den = scale_for(world, *task.all_rewards())
    parts = agent_reward_contributions(world, task, None, den)

    def reward(s: int, a: int) -> tuple[Fraction, ...]:
        return tuple(Fraction(int(p[s, a, 0]), den) for p in parts)

    return _rollout(world, start, _choose(solution.optimal_actions, tie_break, seed), reward)


def rollout_wvf(
    solution: WVFSolution,
    start: int,
    goal: int,
    *,
    tie_break: str = "first",
    seed: int | None = None,
) -> Trajectory:
    """Follow the joint world policy ``pi-bar*(s, g) in argmax_a Q-bar*(s, g, a)`` for joint goal ``goal``.

    Rewards are the extended rewards ``R-bar^i`` of Definition 1.
    """
    world, task = solution.world, solution.task
    den = scale_for(world, solution.penalty, *task.all_rewards())
    parts = agent_reward_contributions(world, task, solution.penalty, den)
    goal_of = world.joint_goals[goal]

    def reward(s: int, a: int) -> tuple[Fraction, ...]:
        return tuple(Fraction(int(p[s, a, goal_of[i]]), den) for i, p in enumerate(parts))

    return _rollout(
        world, start, _choose(lambda s: solution.optimal_actions(s, goal), tie_break, seed), reward
    )


def greedy_wvf_policy(solution: WVFSolution) -> np.ndarray:
    """(S, G) the joint world policy ``pi-bar*(s, g)``: the smallest optimal joint action (``tie_break="first"``)."""
    return np.argmax(solution.optimal_action_mask, axis=2)


def task_policy_from_wvf(solution: WVFSolution) -> np.ndarray:
    """(S, A) bool: actions in ``argmax_a max_g Q-bar*(s, g, a)`` (retrieval after Theorem 1)."""
    best = solution.q_raw.max(axis=1)  # (S, A)
    return best == best.max(axis=1, keepdims=True)
