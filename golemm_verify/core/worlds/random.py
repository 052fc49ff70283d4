"""Random worlds that satisfy every assumption of Section 2 by construction.

They exercise the theorems on dynamics far less regular than the grid or the
ring: with ``coupled=True`` each agent's next local state depends on the whole
joint state and joint action, as a CM-MDP allows (Section 2).  Validity:

* goals are absorbing: a terminated agent keeps its state and earns 0;
* termination is always possible: local action 0 of every agent moves it one
  step towards its goals along a random forest rooted at its goals, whatever
  the other agents do, so the joint action ``(0, ..., 0)`` terminates everyone
  from every joint state (within ``n_local_states - goals_per_agent`` steps);
* every cycle is negative: every non-terminated agent earns a reward drawn from
  ``reward_choices``, all of which must be < 0.

The joint state space is the full product of the local state spaces.  The
same arguments (including ``seed``) always give the same world.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..errors import MalformedWorldError
from ..world import MAX_JOINT_STATES, World, check_size
from ._tables import (
    assemble_world,
    check_int,
    check_seed,
    joint_action_table,
    negative_reward,
    product_joint_states,
)


def random_goal_forest(
    rng: np.random.Generator, n_local_states: int, goals_per_agent: int
) -> tuple[tuple[int, ...], np.ndarray]:
    """Random goals and a parent for every local state, leading to a goal.

    Returns ``(goals, parent)``: ``goals`` sorted, ``parent[g] = g`` for goals,
    and the non-goals in a random order each pick a parent among the goals and
    the non-goals placed before them, so following ``parent`` reaches a goal.
    """
    goals = tuple(
        sorted(int(g) for g in rng.choice(n_local_states, size=goals_per_agent, replace=False))
    )
    parent = np.arange(n_local_states, dtype=np.int64)
    reached = list(goals)
    others = [s for s in range(n_local_states) if s not in goals]
    for s in rng.permutation(np.array(others, dtype=np.int64)).tolist():
        parent[s] = reached[int(rng.integers(len(reached)))]
        reached.append(s)
    return goals, parent


def _reward_choices(reward_choices) -> tuple:
    if isinstance(reward_choices, (str, bytes)) or not isinstance(reward_choices, Sequence):
        raise MalformedWorldError(
            f"reward_choices must be a sequence of negative rewards, got {reward_choices!r}"
        )
    if not reward_choices:
        raise MalformedWorldError("reward_choices must hold at least one (negative) reward")
    return tuple(negative_reward(r, "every reward choice") for r in reward_choices)


def random_world(
    *,
    n_agents: int = 2,
    n_local_states: int = 3,
    n_actions: int = 2,
    goals_per_agent: int = 1,
    coupled: bool = True,
    seed: int = 0,
    reward_choices=("-1", "-2"),
    max_joint_states: int = MAX_JOINT_STATES,
) -> World:
    """A random deterministic world valid by construction (see the module docstring).

    Parameters
    ----------
    n_agents : int
        Number of agents, ``>= 1``.
    n_local_states : int
        ``|S^i|`` for every agent; local states are labelled ``0 .. n_local_states - 1``.
    n_actions : int
        ``|A^i|`` for every agent; actions are labelled ``"a0", "a1", ...``;
        ``"a0"`` is the action that always progresses towards the goals.
    goals_per_agent : int
        ``|G^i|``, between 1 and ``n_local_states``; each agent's goals are drawn
        independently (``world.goals[i]`` ascending).
    coupled : bool
        True: the next local state and reward of agent ``i`` under an action
        other than ``a0`` are drawn independently for every (joint state, joint
        action), so they depend on all agents.  False: they depend only on
        ``(s^i, a^i)`` and the agents do not interact.
    seed : int
        Seed of :func:`numpy.random.default_rng`; the world is a function of
        all arguments.
    reward_choices : sequence of rational-like
        Background rewards of non-terminated agents are drawn from these; all < 0.
    max_joint_states : int
        Refuse worlds with more joint states, before enumerating them.

    Examples
    --------
    >>> w = random_world(seed=3)
    >>> w.n_states, w.n_actions, w.n_joint_goals
    (9, 4, 1)
    """
    n_agents = check_int(n_agents, "n_agents", minimum=1)
    n_local = check_int(n_local_states, "n_local_states", minimum=1)
    n_act = check_int(n_actions, "n_actions", minimum=1)
    n_goals = check_int(goals_per_agent, "goals_per_agent", minimum=1)
    max_joint_states = check_int(max_joint_states, "max_joint_states", minimum=1)
    if n_goals > n_local:
        raise MalformedWorldError(
            f"goals_per_agent={goals_per_agent!r} exceeds n_local_states={n_local_states!r}",
            witness=goals_per_agent,
        )
    if not isinstance(coupled, (bool, np.bool_)):
        raise MalformedWorldError(f"coupled must be a bool, got {coupled!r}", witness=coupled)
    seed = check_seed(seed)
    choices = _reward_choices(reward_choices)
    name = (
        f"random(n={n_agents}, |S^i|={n_local}, |A^i|={n_act}, |G^i|={n_goals}, "
        f"{'coupled' if coupled else 'uncoupled'}, seed={seed})"
    )
    sizes = [n_local] * n_agents
    check_size(
        math.prod(sizes), n_act**n_agents, n_agents, max_joint_states=max_joint_states, what=name
    )

    rng = np.random.default_rng(seed)
    forests = [random_goal_forest(rng, n_local, n_goals) for _ in range(n_agents)]
    joint_states = product_joint_states(sizes)
    joint_actions = joint_action_table([n_act] * n_agents)
    shape = (len(joint_states), len(joint_actions), n_agents)
    if coupled:
        drawn_next = rng.integers(n_local, size=shape)
        drawn_reward = rng.integers(len(choices), size=shape)
    else:
        local_next = rng.integers(n_local, size=(n_agents, n_local, n_act))
        local_reward = rng.integers(len(choices), size=(n_agents, n_local, n_act))
        agent = np.arange(n_agents)[None, None, :]
        own_state = joint_states[:, None, :]
        own_action = joint_actions[None, :, :]
        drawn_next = local_next[agent, own_state, own_action]
        drawn_reward = local_reward[agent, own_state, own_action]

    parent = np.stack([p for _, p in forests])  # (n, L)
    agent_idx = np.arange(n_agents)[None, :]
    towards_goal = parent[agent_idx, joint_states][:, None, :]  # (S, 1, n)
    terminated = np.stack(
        [np.isin(joint_states[:, i], gs) for i, (gs, _) in enumerate(forests)], axis=1
    )[:, None, :]
    progress = (joint_actions == 0)[None, :, :]
    next_local = np.where(progress, towards_goal, drawn_next)
    next_local = np.where(terminated, joint_states[:, None, :], next_local)
    reward_table = np.empty(len(choices), dtype=object)
    reward_table[:] = choices
    return assemble_world(
        name=name,
        local_states=[tuple(range(n_local))] * n_agents,
        actions=[tuple(f"a{b}" for b in range(n_act))] * n_agents,
        goals=[gs for gs, _ in forests],
        joint_states=joint_states,
        next_local=next_local.astype(np.int64),
        live_reward=reward_table[drawn_reward],
        homogeneous=False,
        description=(
            f"random world valid by construction (Section 2): action a0 always progresses "
            f"towards the goals; rewards of live agents from {[str(c) for c in choices]}"
        ),
    )
