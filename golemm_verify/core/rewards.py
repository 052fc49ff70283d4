"""Task rewards, extended rewards and the penalty bound (Section 2; Definitions 1-2).

All functions return rewards *scaled* to integers: ``(numerators, denominator)``
with every numerator an ``int64`` (or Python ``int`` in an object array when an
``int64`` could overflow), so that the exact solver never rounds.  Use
:func:`golemm_verify.core.arithmetic.to_fraction_array` to read them as Fractions.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from .arithmetic import as_fraction, common_denominator, scaled_integer
from .world import RewardBounds, Task, World


def penalty_bound(n_agents: int, r_min, r_max, diameter) -> Fraction:
    """The penalty bound of Definition 1: ``n ((R_min - R_max) D + R_min)``.

    Any penalty ``R~_min`` at or below this value satisfies the definition.

    >>> penalty_bound(2, -1, 10, 3)
    Fraction(-68, 1)
    """
    r_min, r_max, diameter = as_fraction(r_min), as_fraction(r_max), as_fraction(diameter)
    return n_agents * ((r_min - r_max) * diameter + r_min)


def scale_for(world: World, *values: Fraction) -> int:
    """Common denominator of the world's rewards and ``values``."""
    return math.lcm(world.reward_denominator, common_denominator(values))


def agent_reward_contributions(
    world: World, task: Task, penalty: Fraction | None, denominator: int
) -> list[np.ndarray]:
    """Per-agent scaled reward ``R-bar^i(s, g^i, a, P(s, a))`` of Definition 1.

    Returns one array per agent ``i`` of shape (S, A, |G^i|) (goal axis last):

    * 0 when agent ``i`` has terminated in ``s``;
    * the task's terminal reward ``R_hat^i(g)`` when it enters goal ``g`` and ``g = g^i``;
    * the penalty when it enters a goal other than ``g^i``;
    * the background reward otherwise.

    With ``penalty=None`` the goal axis has length 1 and the task reward
    ``R^i_M(s, a, P(s, a))`` of Section 2 is returned (no extended penalty).
    """
    scale = denominator // world.reward_denominator
    pen = None if penalty is None else scaled_integer(penalty, denominator)
    numerator = np.asarray(world.reward_numerator)
    largest = max(
        [max(int(numerator.max(initial=0)), -int(numerator.min(initial=0))) * scale]  # no |x| copy of the table
        + [abs(scaled_integer(r, denominator)) for r in task.all_rewards()]
        + [abs(pen) if pen is not None else 0]
    )
    dtype = np.int64 if largest * world.n_agents < 2**61 else object
    background = np.asarray(world.reward_numerator).astype(dtype) * scale
    out = []
    for i in range(world.n_agents):
        goal_reward = np.array([scaled_integer(r, denominator) for r in task.goal_reward[i]], dtype=dtype)
        base = np.where(world.terminated[:, i][:, None], 0, background[:, :, i]).astype(dtype)
        entered = world.terminates_at[:, :, i]  # (S, A) goal index or -1
        terminal = goal_reward[np.maximum(entered, 0)]
        if pen is None:
            contribution = np.where(entered >= 0, terminal, base)[:, :, None]
        else:
            n_goals = len(world.goals[i])
            assigned = np.arange(n_goals)[None, None, :]
            on_goal = entered[:, :, None] == assigned
            contribution = np.where(
                entered[:, :, None] >= 0,
                np.where(on_goal, terminal[:, :, None], dtype(pen) if dtype is np.int64 else pen),
                base[:, :, None],
            )
        out.append(np.asarray(contribution).astype(dtype))
    return out


def task_reward(world: World, task: Task) -> tuple[np.ndarray, int]:
    """Team reward ``R_M(s, a, P(s, a)) = sum_i R^i_M`` (Section 2), scaled; shape (S, A).

    The sum over agents of :func:`agent_reward_contributions` (same values and dtype), built from the
    world's task-independent part (:attr:`World.team_background_numerator`, scaled) plus each agent's
    terminal reward where it terminates (:attr:`World.goal_entries`), so a task costs one (S, A) table.
    """
    task.check_matches(world)
    den = scale_for(world, *task.all_rewards())
    scale = den // world.reward_denominator
    goal_num = [[scaled_integer(r, den) for r in row] for row in task.goal_reward]
    numerator = np.asarray(world.reward_numerator)
    largest = max([max(int(numerator.max(initial=0)), -int(numerator.min(initial=0))) * scale]
                  + [abs(r) for row in goal_num for r in row])
    dtype = np.int64 if largest * world.n_agents < 2**61 else object  # agent_reward_contributions' rule
    total = np.asarray(world.team_background_numerator).astype(dtype) * scale
    flat = total.reshape(-1)
    for (where, goal), row in zip(world.goal_entries, goal_num, strict=True):
        flat[where] += np.array(row, dtype=dtype)[goal]
    return total, den


def extended_team_reward(world: World, task: Task, penalty) -> tuple[np.ndarray, int]:
    """Extended team reward ``R-bar(s, g, a, P(s, a))`` of Definition 2, scaled; shape (S, G, A).

    Joint goals follow :attr:`World.joint_goals` (the product ``G^1 x ... x G^n``).
    """
    task.check_matches(world)
    penalty = as_fraction(penalty)
    den = scale_for(world, penalty, *task.all_rewards())
    parts = agent_reward_contributions(world, task, penalty, den)
    total = None
    for i, part in enumerate(parts):
        shape = [world.n_states, world.n_actions] + [1] * world.n_agents
        shape[2 + i] = part.shape[2]
        term = part.reshape(shape)
        total = term if total is None else total + term
    total = np.asarray(total).reshape(world.n_states, world.n_actions, world.n_joint_goals)
    return np.ascontiguousarray(np.moveaxis(total, 2, 1)), den


def goal_reward_matrix(world: World, task: Task) -> np.ndarray:
    """(G, n) Fractions ``R_hat^i(g^i)`` of every joint goal (joint goals as :attr:`World.joint_goals`)."""
    task.check_matches(world)
    out = np.empty((world.n_joint_goals, world.n_agents), dtype=object)
    for i in range(world.n_agents):
        out[:, i] = [task.goal_reward[i][int(k)] for k in world.joint_goals[:, i]]
    return out


def default_bounds(world: World, *tasks: Task, bounds: RewardBounds | None = None) -> RewardBounds:
    """``bounds`` checked against the world and tasks, or the tightest bounds derived from them."""
    if bounds is None:
        return RewardBounds.of(world, *tasks)
    bounds.check(world, *tasks)
    return bounds
