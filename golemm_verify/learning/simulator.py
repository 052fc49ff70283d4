"""The learners' simulator: the oracle's own tables of one world and one task (Section 2; Definitions 1-2).

A :class:`Simulator` is built from a :class:`~golemm_verify.World` and a
:class:`~golemm_verify.Task` (and, for goal-oriented learning, the penalty
``R~_min``) and holds nothing but arrays derived from them by the functions the
exact solver uses (:func:`golemm_verify.core.rewards.agent_reward_contributions`), so
"learned" and "exact" are about the identical MDP by construction:

``next_state[s, a]``          ``P(s, a)``; shape (S, A), the world's table itself (int32 where it fits)
``done[s]``                   every agent has terminated in ``s``; shape (S,)
``agent_reward[i, s, a, k]``  ``R-bar^i(s, g^i = goals[i][k], a, P(s, a))`` as float64; shape (n, S, A, K)
``agent_reward_num``          the same as exact integer numerators over ``denominator``
``task_reward[s, a]``         the team reward ``R_M(s, a, P(s, a))`` of the task (float64; ``task_reward_num``)
``agent_task_reward[i, s, a]`` agent ``i``'s own task reward ``R^i_M`` (float64)

``K`` is the largest goal count; unused goal slots of agents with fewer goals
hold 0 and are never read.  Starts are joint-state indices; the default is
every joint state in which no agent has terminated (the grid of Section 4
allows any placement of the agents).

The step itself (:meth:`Simulator.step`) is what the compiled learners do
inline; it is here for tests, adapters and readers.

>>> from golemm_verify.core.worlds import ring_world
>>> from golemm_verify import Task
>>> w = ring_world(n_agents=1, ring_size=3, goals=((0,),), step_reward=-1)
>>> sim = Simulator.build(w, Task.from_rewards(w, [[5]]), penalty=-20)
>>> s = w.state_index([(1, False)])
>>> s2, rewards, done = sim.step(s, w.action_index(["LEFT"]))
>>> w.state_label(s2), rewards, done
(((0, False),), (-1.0,), False)
>>> sim.step(s2, w.action_index(["WAIT"]))[1:]
((5.0,), True)
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ..core.arithmetic import as_fraction
from ..core.errors import GolemmError, InvalidTaskError, WorldTooLargeError
from ..core.rewards import agent_reward_contributions, scale_for
from ..core.world import Task, World

#: Default cap, in bytes, on the tables a tabular learner allocates.
DEFAULT_LEARNER_BUDGET = 4 * 2**30


@dataclass(frozen=True, eq=False)
class Simulator:
    """Arrays of one world and task that the learners step through (module docstring)."""

    world: World
    task: Task
    penalty: Fraction | None
    next_state: np.ndarray
    done: np.ndarray
    agent_reward: np.ndarray
    agent_reward_num: np.ndarray
    task_reward: np.ndarray
    task_reward_num: np.ndarray
    agent_task_reward: np.ndarray
    denominator: int
    starts: np.ndarray

    @classmethod
    def build(cls, world: World, task: Task, penalty=None, *, starts=None) -> Simulator:
        """Tables of ``world`` and ``task``; ``penalty`` (``R~_min``) is needed for goal-oriented learning.

        ``starts``: joint-state indices (or labels) episodes may start from;
        default every joint state with no terminated agent.
        """
        if not isinstance(task, Task):
            raise InvalidTaskError(f"task must be a Task, got {type(task).__name__}")
        task.check_matches(world)
        pen = None if penalty is None else as_fraction(penalty)
        extra = [] if pen is None else [pen]
        den = scale_for(world, *extra, *task.all_rewards())
        own = agent_reward_contributions(world, task, None, den)  # n x (S, A, 1)
        if any(p.dtype == object for p in own):
            raise GolemmError(f"{world.name}: rewards too large for the learners' int64 tables")
        own_num = np.stack([p[:, :, 0] for p in own]).astype(np.int64)  # (n, S, A)
        n_goals = max(len(g) for g in world.goals)
        if pen is None:
            ext_num = own_num[:, :, :, None].copy()
        else:
            ext = agent_reward_contributions(world, task, pen, den)
            if any(p.dtype == object for p in ext):
                raise GolemmError(f"{world.name}: penalty {pen} too large for the learners' int64 tables")
            ext_num = np.zeros((world.n_agents, world.n_states, world.n_actions, n_goals), dtype=np.int64)
            for i, part in enumerate(ext):
                ext_num[i, :, :, : part.shape[2]] = part
        team_num = own_num.sum(axis=0)
        return cls(
            world=world,
            task=task,
            penalty=pen,
            next_state=np.ascontiguousarray(world.next_state),  # the world's own table (int32): no copy
            done=np.ascontiguousarray(world.all_terminated),
            agent_reward=ext_num / den,
            agent_reward_num=ext_num,
            task_reward=team_num / den,
            task_reward_num=team_num,
            agent_task_reward=own_num / den,
            denominator=den,
            starts=start_states(world, starts),
        )

    # ------------------------------------------------------------------ the step
    def step(self, s: int, a: int) -> tuple[int, tuple[float, ...], bool]:
        """``(P(s, a), (R^i_M(s, a, P(s, a)))_i, every agent done)``: one transition of the task."""
        s2 = int(self.next_state[s, a])
        rewards = tuple(float(r) for r in self.agent_task_reward[:, s, a])
        return s2, rewards, bool(self.done[s2])

    def extended_reward(self, s: int, joint_goal: int, a: int) -> float:
        """``R-bar(s, g, a, P(s, a))`` of Definition 2 for joint goal index ``joint_goal``."""
        parts = self.world.joint_goals[joint_goal]
        return float(sum(self.agent_reward[i, s, a, k] for i, k in enumerate(parts)))

    def reset(self, rng: np.random.Generator) -> int:
        """A start state drawn uniformly from :attr:`starts` with the caller's generator."""
        return int(self.starts[rng.integers(len(self.starts))])


def extended_reward_table(sim: Simulator) -> np.ndarray:
    """``R-bar(s, g, a, P(s, a))`` of Definition 2 for every joint goal, as float64 of shape (S, A, G).

    The sum of the agents' ``R-bar^i`` (:attr:`Simulator.agent_reward`) over agents left to right from 0.0,
    the order :meth:`Simulator.extended_reward` and the learners have always summed in, so that every
    learned value is unchanged.  ``8 S A G`` bytes: a caller charges them to its budget before calling.
    """
    world = sim.world
    out = np.empty((world.n_states, world.n_actions, world.n_joint_goals))
    column = np.empty((world.n_states, world.n_actions))
    for g, parts in enumerate(world.joint_goals):
        column[:] = 0.0
        for i, k in enumerate(parts):
            column += sim.agent_reward[i, :, :, k]
        out[:, :, g] = column
    return out


def start_states(world: World, starts=None) -> np.ndarray:
    """Joint-state indices of the episode starts: ``starts`` (indices or labels) or every state with no agent done."""
    if starts is None:
        out = np.flatnonzero(~world.terminated.any(axis=1))
        if len(out) == 0:
            out = np.flatnonzero(~world.all_terminated)
        return out.astype(np.int64)
    out = []
    for x in starts:
        if isinstance(x, (int, np.integer)) and not isinstance(x, bool):
            if not 0 <= int(x) < world.n_states:
                raise GolemmError(f"start state index {x} is out of range 0..{world.n_states - 1}")
            out.append(int(x))
        else:
            out.append(world.state_index(x))
    if not out:
        raise GolemmError("the list of start states is empty")
    arr = np.asarray(out, dtype=np.int64)
    if world.all_terminated[arr].any():
        bad = int(arr[world.all_terminated[arr]][0])
        raise GolemmError(f"start state {world.state_label(bad)} has every agent terminated: no episode to run")
    return arr


def check_table_budget(world: World, n_entries: int, what: str, budget: int = DEFAULT_LEARNER_BUDGET, *,
                       bytes_per_entry: int = 16, extra_bytes: int = 0) -> None:
    """Refuse, before allocating, a learner whose ``n_entries`` entries exceed ``budget``.

    An entry costs ``bytes_per_entry`` (a float64 value and an int64 update count by default); the
    simulator's own tables (four (n, S, A) float64 and int64 tables) and the learner's ``extra_bytes``
    (e.g. its :func:`extended_reward_table`) are added.
    """
    needed = n_entries * bytes_per_entry + world.n_states * world.n_actions * world.n_agents * 8 * 4 + extra_bytes
    if needed > budget:
        raise WorldTooLargeError(
            f"{world.name}: a tabular {what} would store {n_entries:,} values and need about "
            f"{needed / 2**30:.2f} GiB, over the budget of {budget / 2**30:.2f} GiB",
            witness=needed,
        )
