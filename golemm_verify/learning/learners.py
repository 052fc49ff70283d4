"""Tabular learners: GOL (Algorithm 1, Appendix A.2) and the baselines CQL and IQL (Section 4).

Every learner is a pair of pure pieces: ``init_*`` builds the tables and the
explicit random state from a seed, ``train(state, n_steps)`` advances them
through the compiled kernel of :mod:`golemm_verify.learning.kernels`.  Training
``a`` steps then ``b`` steps equals training ``a + b`` steps at once.

Decisions where Algorithm 1 and Section 4 are silent or garbled, each a
parameter of :class:`LearningConfig` or of the learner:

* **Penalty condition** (Algorithm 1, ``if s^i != s^i' in G \\ {g'}``): read as
  Definition 1's ``s^i != s^i' in G^i \\ {g'^i}``: agent ``i`` earns ``R~_min``
  when it terminates at a goal of its own other than its assigned ``g'^i``.
  The extended reward table is :func:`golemm_verify.core.rewards.agent_reward_contributions`,
  the one the exact solver uses.
* **The goal library** (Algorithm 1's input ``D_G``) is pre-filled with every
  joint goal ``G = G^1 x ... x G^n`` (the goal sets are part of the world,
  Section 2) by default; ``library="growing"`` starts it empty and adds, when
  agent ``i`` first terminates at goal ``k``, every joint goal whose agents'
  goals have all been found (the rule the authors' ``add_goal`` is written
  for, ``golearner.py:381-391``; docs/reproduction.md), and only library goals
  are sampled and updated.  ``joint_goals="distinct-cells"`` restricts the set
  to joint goals whose agents' goal cells differ (the authors' grid,
  ``gridworld.py:84-88``) for the library, episode goals, updates and the
  zero-shot max.  With the symmetries on,
  "augment according to Theorem 6 and Theorem 7" updates every stored entry
  the transition informs: every joint goal's row at ``s``
  (:mod:`golemm_verify.learning.storage`), so Theorem 7 learns each base joint
  goal from all permuted copies of the experience.
* **Episode goal**: sampled uniformly from the library per episode
  (Algorithm 1, "Sample a joint goal"; uniformly random joint actions for an
  episode that starts with an empty library); acting reads retrieved values when
  Theorem 7 stores only base goals.
* **Learning rate** ``alpha``: constant, default 1 (the dynamics are deterministic, so a
  one-step backup with ``alpha = 1`` is exact; with 0.5 the learned values of
  paths that differ by one step cost stay confused for long).  **Exploration**:
  epsilon-greedy with constant ``epsilon`` (default 0.1), greedy ties broken
  uniformly at random.  **Initialisation**: every value ``q_init``; the
  default ``"pessimistic"`` is :func:`optimal_value_floor`, a value below every
  optimal value of the learner's task (CQL, IQL) or world value function
  (GOL, with the simulator's penalty), so that learning approaches the optimum
  from below, as asynchronous value iteration does.  From 0 (``q_init=0``,
  the usual choice elsewhere and the authors' ``q_init_mode="zero"``) the
  values of unreachable joint goals (whose optimum pays the penalty) fall only
  by the step cost per backup while the greedy policy wanders, and zero-shot
  inference, which maximises over every joint goal, picks them for millions of
  steps (``reports/experiments/q-init-0/``).  Values past an all-terminated
  state are 0 and never learned.
* **Truncation**: an episode ends when every agent has terminated or after
  ``max_episode_steps`` (default 100) steps; truncation is not termination: the
  last update bootstraps from ``s'`` like any other.
* **Start states**: uniform over the simulator's starts (default every
  placement with no agent done, Section 4's randomised placements).
* **CQL** is Q-learning on joint states and joint actions with the team reward
  of one task (the same kernel with one goal).
* **IQL**: each agent ``i`` runs Q-learning on ``Q_i(o_i, a^i)`` over its own
  actions.  The paper does not say what an IQL agent observes or which reward
  it learns from: ``observation="joint"`` (default; the joint state, as the
  grid of Section 4 is fully observable; ``n |S| |A^i|`` values, fewer than
  CQL's ``|S| |A|``, as Section 4 says IQL "requires less values to learn") or
  ``"local"`` (its own local state ``s^i`` only: blind to the other agent, it
  almost never reaches an optimal joint policy on small grids);
  ``reward="own"`` (default; its own ``R^i_M``) or ``"team"`` (the team reward
  ``R_M``).  An
  agent that has terminated stops learning.  IQL's estimate of ``Q*(s, a)`` is
  ``sum_{i live} Q_i(o_i, a^i)`` with own rewards (the team return is the sum of
  the agents' returns) and the mean over live agents with the team reward.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..core._jit import HAVE_NUMBA
from ..core.errors import GolemmError, WorldTooLargeError
from . import kernels
from .simulator import DEFAULT_LEARNER_BUDGET, Simulator, check_table_budget, extended_reward_table
from .storage import StoragePlan, check_equivariant, storage_plan, task_plan

ALGORITHMS = ("gol", "cql", "iql")
#: ``q_init`` value resolved by :func:`optimal_value_floor` (the default).
PESSIMISTIC = "pessimistic"
#: Largest step count the compiled kernels accept (they count in int64): 2^62, far beyond any run.
MAX_COUNT = 2**62
IQL_OBSERVATIONS = ("local", "joint")
IQL_REWARDS = ("own", "team")


class LearningConfigError(GolemmError):
    """A learner's hyper-parameter is out of range."""


@dataclass(frozen=True)
class LearningConfig:
    """Hyper-parameters shared by the learners (module docstring gives each decision)."""

    alpha: float = 1.0
    epsilon: float = 0.1
    q_init: float | str = PESSIMISTIC
    max_episode_steps: int = 100

    def __post_init__(self) -> None:
        for name in ("alpha", "epsilon", "q_init"):
            value = getattr(self, name)
            if name == "q_init" and value == PESSIMISTIC:
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                extra = f" or {PESSIMISTIC!r}" if name == "q_init" else ""
                raise LearningConfigError(f"{name} must be a finite number{extra}, got {value!r}")
        if not 0 < self.alpha <= 1:
            raise LearningConfigError(f"the learning rate alpha must lie in (0, 1], got {self.alpha!r}")
        if not 0 <= self.epsilon <= 1:
            raise LearningConfigError(f"the exploration rate epsilon must lie in [0, 1], got {self.epsilon!r}")
        check_count(self.max_episode_steps, "max_episode_steps", minimum=1, maximum=MAX_COUNT)

    def initial_value(self, sim: Simulator, *, extended: bool) -> float:
        """``q_init`` as a number: :func:`optimal_value_floor` of ``sim`` when it is ``"pessimistic"``."""
        if self.q_init == PESSIMISTIC:
            return optimal_value_floor(sim, extended=extended)
        return float(self.q_init)


def optimal_value_floor(sim: Simulator, *, extended: bool) -> float:
    """A value strictly below every optimal ``Q*_M(s, a)`` (or, ``extended``, every ``Q-bar*_M(s, g, a)``).

    The world is deterministic and an optimal joint policy is proper (Section 2's assumption), so the
    optimal trajectory after ``(s, a)`` visits distinct live joint states: at most ``L`` transitions, ``L``
    the number of joint states in which some agent is live.  On it agent ``i`` terminates at most once
    and earns 0 afterwards, so its return is at least ``L min(0, step_i) + min(0, term_i)``, with
    ``step_i`` the least reward agent ``i`` earns on a transition that does not terminate it and
    ``term_i`` the least on one that does (``R~_min`` included for the extended rewards of Definition 1).
    The floor is the sum over agents, less 1 (strictly below, whatever float rounding).
    """
    world = sim.world
    live = ~world.all_terminated
    reward = sim.agent_reward if extended else sim.agent_task_reward[..., None]  # (n, S, A, K)
    n_live = int(live.sum())
    total = 0.0
    for i in range(world.n_agents):
        r = reward[i].min(axis=2)  # (S, A): worst goal slot (unused slots hold 0)
        ends = world.terminated[world.next_state, i] & ~world.terminated[:, i][:, None]  # (S, A)
        ordinary = live[:, None] & ~ends
        step = float(r[ordinary].min()) if ordinary.any() else 0.0
        term = float(r[ends].min()) if ends.any() else 0.0
        total += n_live * min(0.0, step) + min(0.0, term)
    return total - 1.0


def check_count(value, name: str, *, minimum: int = 0, maximum: int | None = None) -> int:
    """``value`` as an int ``>= minimum`` (and ``<= maximum``), else :class:`LearningConfigError` naming it."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise LearningConfigError(f"{name} must be an integer >= {minimum}, got {value!r}")
    if maximum is not None and value > maximum:
        raise LearningConfigError(f"{name} must be at most {maximum:,} (the compiled learners count in int64), "
                                  f"got {value:,}")
    return int(value)


def check_learner_size(n_states: int, n_goals: int, n_actions: int, *, what: str,
                       budget: int = DEFAULT_LEARNER_BUDGET) -> None:
    """Refuse, from sizes alone and before any table is built, a learner of ``n_states x n_goals x n_actions``.

    The learner's table (a value and an update count, 16 bytes), GOL's precomputed extended-reward table
    (8 bytes, :func:`~golemm_verify.learning.simulator.extended_reward_table`) and the exact oracle
    (``Q-bar*`` or ``Q*`` as exact rationals, about 100 bytes a value) hold that many values each; with more
    than ``budget`` bytes the run cannot finish.
    """
    values = n_states * n_goals * n_actions
    needed = values * (16 + 8 + 100)
    if needed > budget:
        raise WorldTooLargeError(
            f"{what} would hold {values:,} values ({n_states:,} joint states x {n_goals:,} joint goals x "
            f"{n_actions:,} joint actions) and need about {needed / 2**30:.1f} GiB, over the budget of "
            f"{budget / 2**30:.1f} GiB; use a smaller grid or fewer goals", witness=needed)


def seed_state(seed) -> np.ndarray:
    """The kernels' random state (one uint64) derived from ``seed`` by :class:`numpy.random.SeedSequence`."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise LearningConfigError(f"seed must be a non-negative integer, got {seed!r}")
    return np.random.SeedSequence(int(seed)).generate_state(1, dtype=np.uint64)


def _run_kernel(function, *args):
    if HAVE_NUMBA:
        return function(*args)
    with np.errstate(over="ignore"):  # SplitMix64 wraps around in uint64 on purpose
        return function(*args)


# ====================================================================== GOL
LIBRARIES = ("prefilled", "growing")


@dataclass(eq=False)
class GoalLibrary:
    """Algorithm 1's joint goal library ``D_G`` as the kernel's arrays (module docstring, "goal library").

    ``members[:size[0]]`` are the library's joint goals (episode goals are drawn from them);
    ``slot_active[j]`` says whether update slot ``j`` of the storage plan serves a library goal;
    ``growing``: ``found[i, k]`` marks the goals agent ``i`` has terminated at, and the library is every
    joint goal of ``goal_ok`` whose agents' goals are all found (``slot_of`` maps ``(s, g)`` to its slot).
    """

    kind: str
    goal_ok: np.ndarray  # (G,) bool: the joint goal set
    members: np.ndarray  # (G,) int64
    size: np.ndarray  # (1,) int64
    slot_active: np.ndarray  # (len(update_goals),) bool
    found: np.ndarray  # (n, K) bool
    slot_of: np.ndarray  # (S, G) int64 when growing, else (0, G)

    @property
    def growing(self) -> bool:
        return self.kind == "growing"

    def goals(self) -> np.ndarray:
        """The library's joint goals now (indices)."""
        return self.members[: int(self.size[0])].copy()


def goal_library(world, plan: StoragePlan, *, joint_goals: str = "product", library: str = "prefilled") -> GoalLibrary:
    """The library of a fresh learner: pre-filled with the joint goal set, or empty and growing."""
    from .storage import active_slots, joint_goal_set, update_slots

    if library not in LIBRARIES:
        raise LearningConfigError(f"goal library must be one of {', '.join(LIBRARIES)}, got {library!r}")
    try:
        goal_ok = joint_goal_set(world, joint_goals)
    except ValueError as exc:
        raise LearningConfigError(str(exc)) from exc
    n_goals = max(len(g) for g in world.goals)
    found = np.zeros((world.n_agents, n_goals), dtype=bool)
    members = np.zeros(world.n_joint_goals, dtype=np.int64)
    if library == "prefilled":
        chosen = np.flatnonzero(goal_ok)
        members[: len(chosen)] = chosen
        size = len(chosen)
        slot_of = np.zeros((0, world.n_joint_goals), dtype=np.int64)
        if goal_ok.all():
            slot_active = np.ones(len(plan.update_goals), dtype=bool)
        else:
            slot_active = active_slots(plan, update_slots(plan), goal_ok)
    else:
        size = 0
        slot_of = update_slots(plan)
        slot_active = np.zeros(len(plan.update_goals), dtype=bool)
    return GoalLibrary(library, goal_ok, members, np.array([size], dtype=np.int64), slot_active, found, slot_of)


@dataclass(eq=False)
class GOLState:
    """A goal-oriented learner: the learned ``Q-bar`` in the storage of ``plan`` (Theorems 6, 7)."""

    sim: Simulator
    plan: StoragePlan
    config: LearningConfig
    q: np.ndarray
    vmax: np.ndarray
    visits: np.ndarray
    rng: np.ndarray
    walker: np.ndarray
    library: GoalLibrary
    pending: tuple[np.ndarray, np.ndarray, np.ndarray]  # step counts not yet in visits (visit_buffers)
    team_reward: np.ndarray  # (S, A, G) simulator.extended_reward_table
    steps: int = 0
    episodes: int = 0
    algorithm: str = field(default="gol", init=False)

    @property
    def goal_set(self) -> np.ndarray:
        """(G,) bool: the joint goals this learner ranges over (:func:`~.storage.joint_goal_set`)."""
        return self.library.goal_ok

    def dense(self) -> np.ndarray:
        """``Q-bar(s, g, a)`` as a float64 (S, G, A) array; 0 at all-terminated states."""
        return dense_wvf(self.plan, self.q)

    def dense_visits(self) -> np.ndarray:
        """How often each ``(s, g, a)``'s stored entry was updated; (S, G, A)."""
        return dense_wvf(self.plan, self.visits)


def dense_wvf(plan: StoragePlan, table: np.ndarray) -> np.ndarray:
    """Read a stored table through the plan: ``out[s, g, a] = table[row[s, g], action_map[perm[s, g], a]]``."""
    rows = np.maximum(plan.row, 0)
    cols = plan.action_map[plan.perm]  # (S, G, A)
    out = table[rows[:, :, None], cols]
    out[plan.row < 0] = 0
    return out


def init_gol(sim: Simulator, config: LearningConfig = LearningConfig(), *, seed: int, termination: bool = True,
             homogeneity: bool = True, joint_goals: str = "product", library: str = "prefilled") -> GOLState:
    """A fresh GOL learner on ``sim`` (built with a penalty) with the chosen symmetries.

    ``joint_goals``: the paper's product ``G`` or ``"distinct-cells"`` (the authors' grid);
    ``library``: ``"prefilled"`` with that set or ``"growing"`` as goals are found (:class:`GoalLibrary`).
    """
    if sim.penalty is None:
        raise LearningConfigError("goal-oriented learning needs a simulator built with a penalty (R~_min)")
    world = sim.world
    check_table_budget(world, world.n_states * world.n_joint_goals, "goal-oriented learner's storage map")
    if homogeneity:
        check_equivariant(world, sim.agent_reward)
    plan = storage_plan(world, termination=termination, homogeneity=homogeneity)
    check_table_budget(world, plan.n_values + world.n_states * world.n_actions, "goal-oriented learner",
                       extra_bytes=8 * world.n_states * world.n_actions * world.n_joint_goals)
    q_init = config.initial_value(sim, extended=True)
    return GOLState(
        sim=sim, plan=plan, config=config,
        q=np.full((plan.n_rows, plan.n_actions), q_init),
        vmax=np.full(plan.n_rows, q_init),
        visits=np.zeros((plan.n_rows, plan.n_actions), dtype=np.int64),
        rng=seed_state(seed), walker=np.array([-1, 0, 0], dtype=np.int64),
        library=goal_library(world, plan, joint_goals=joint_goals, library=library),
        pending=visit_buffers(world), team_reward=extended_reward_table(sim),
    )


def visit_buffers(world) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The kernel's per-``(s, a)`` step counts, the list of counted pairs and its length, all zero.

    Counting steps instead of updates keeps the hot loop's memory small; :func:`kernels.flush_visits`
    turns them into the per-entry update counts at the end of every call (16 bytes per ``(s, a)``).
    """
    n = world.n_states * world.n_actions
    return (np.zeros((world.n_states, world.n_actions), dtype=np.int64), np.zeros(n, dtype=np.int64),
            np.zeros(1, dtype=np.int64))


def train_gol(state: GOLState, n_steps: int) -> GOLState:
    """Advance Algorithm 1 by ``n_steps`` environment steps (in place; returns ``state``)."""
    n_steps = check_count(n_steps, "steps", maximum=MAX_COUNT)
    sim, plan, cfg, lib = state.sim, state.plan, state.config, state.library
    world = sim.world
    state.episodes += _run_kernel(
        kernels.gol_train, sim.next_state, sim.done, state.team_reward, world.joint_goals, plan.row, plan.perm,
        plan.action_map, plan.update_ptr, plan.update_goals, plan.update_rows, plan.update_perms, state.q,
        state.vmax, state.visits, *state.pending, sim.starts,
        float(cfg.alpha), float(cfg.epsilon), int(cfg.max_episode_steps), n_steps, state.rng, state.walker,
        lib.members, lib.size, lib.slot_active, lib.growing, world.terminated, world.goal_index, lib.found,
        lib.goal_ok, lib.slot_of, plan.identity_perm, lib.growing or not lib.slot_active.all(),
    )
    state.steps += n_steps
    return state


# ====================================================================== CQL
@dataclass(eq=False)
class CQLState:
    """Centralised Q-learning: ``Q(s, a)`` over joint states and joint actions for one task.

    ``plan`` is :func:`~golemm_verify.learning.storage.task_plan`: the GOL kernel with one goal.
    """

    sim: Simulator
    plan: StoragePlan
    config: LearningConfig
    q: np.ndarray
    vmax: np.ndarray
    visits: np.ndarray
    rng: np.ndarray
    walker: np.ndarray
    pending: tuple[np.ndarray, np.ndarray, np.ndarray]  # step counts not yet in visits (visit_buffers)
    steps: int = 0
    episodes: int = 0
    algorithm: str = field(default="cql", init=False)

    def dense(self) -> np.ndarray:
        """``Q(s, a)``; 0 at all-terminated states."""
        out = self.q.copy()
        out[self.sim.done] = 0
        return out


def init_cql(sim: Simulator, config: LearningConfig = LearningConfig(), *, seed: int) -> CQLState:
    """A fresh centralised Q-learner on ``sim``'s task."""
    world = sim.world
    check_table_budget(world, 2 * world.n_states * world.n_actions, "centralised Q-learner")
    n_s, n_a = world.n_states, world.n_actions
    q_init = config.initial_value(sim, extended=False)
    return CQLState(
        sim=sim, plan=task_plan(world), config=config, q=np.full((n_s, n_a), q_init),
        vmax=np.full(n_s, q_init), visits=np.zeros((n_s, n_a), dtype=np.int64),
        rng=seed_state(seed), walker=np.array([-1, 0, 0], dtype=np.int64), pending=visit_buffers(world),
    )


def train_cql(state: CQLState, n_steps: int) -> CQLState:
    """Advance centralised Q-learning by ``n_steps`` steps (in place)."""
    n_steps = check_count(n_steps, "steps", maximum=MAX_COUNT)
    sim, plan, cfg = state.sim, state.plan, state.config
    world = sim.world
    state.episodes += _run_kernel(
        kernels.gol_train, sim.next_state, sim.done, sim.task_reward[:, :, None], np.zeros((1, 1), np.int64),
        plan.row, plan.perm, plan.action_map, plan.update_ptr, plan.update_goals, plan.update_rows,
        plan.update_perms, state.q, state.vmax, state.visits, *state.pending, sim.starts, float(cfg.alpha),
        float(cfg.epsilon), int(cfg.max_episode_steps), n_steps, state.rng, state.walker, np.zeros(1, np.int64),
        np.ones(1, np.int64), np.ones(len(plan.update_goals), dtype=bool), False, world.terminated, world.goal_index,
        np.zeros((world.n_agents, 1), dtype=bool), np.ones(1, dtype=bool), np.zeros((0, 1), np.int64),
        plan.identity_perm, False,
    )
    state.steps += n_steps
    return state


# ====================================================================== IQL
@dataclass(eq=False)
class IQLState:
    """Independent Q-learners ``Q_i(o_i, a^i)``, one per agent (module docstring for the readings)."""

    sim: Simulator
    config: LearningConfig
    observation_kind: str
    reward_kind: str
    observation: np.ndarray  # (n, S) observation index of each agent
    strides: np.ndarray
    n_local_actions: np.ndarray
    agent_reward: np.ndarray  # (n, S, A) reward each agent learns from
    q: np.ndarray  # (n, O, A_max)
    visits: np.ndarray
    rng: np.ndarray
    walker: np.ndarray
    steps: int = 0
    episodes: int = 0
    algorithm: str = field(default="iql", init=False)

    def dense(self) -> np.ndarray:
        """IQL's estimate of ``Q*(s, a)`` (module docstring); 0 at all-terminated states."""
        world = self.sim.world
        n = world.n_agents
        live = ~world.terminated  # (S, n)
        parts = np.stack([
            self.q[i, self.observation[i]][:, world.joint_actions[:, i]] for i in range(n)
        ])  # (n, S, A)
        parts = np.where(live.T[:, :, None], parts, 0.0)
        total = parts.sum(axis=0)
        if self.reward_kind == "team":
            total = total / np.maximum(live.sum(axis=1), 1)[:, None]
        total[world.all_terminated] = 0
        return total


def init_iql(sim: Simulator, config: LearningConfig = LearningConfig(), *, seed: int, observation: str = "joint",
             reward: str = "own") -> IQLState:
    """Fresh independent Q-learners on ``sim``'s task."""
    if observation not in IQL_OBSERVATIONS:
        raise LearningConfigError(f"IQL observation must be one of {IQL_OBSERVATIONS}, got {observation!r}")
    if reward not in IQL_REWARDS:
        raise LearningConfigError(f"IQL reward must be one of {IQL_REWARDS}, got {reward!r}")
    world = sim.world
    n = world.n_agents
    sizes = [len(a) for a in world.actions]
    if observation == "local":
        obs = np.ascontiguousarray(world.joint_states.T, dtype=np.int64)
        n_obs = max(len(ls) for ls in world.local_states)
    else:
        obs = np.tile(np.arange(world.n_states, dtype=np.int64), (n, 1))
        n_obs = world.n_states
    check_table_budget(world, n * n_obs * max(sizes), "set of independent Q-learners")
    strides = np.array([math.prod(sizes[i + 1:]) for i in range(n)], dtype=np.int64)
    if reward == "own":
        learn_from = sim.agent_task_reward
    else:
        learn_from = np.broadcast_to(sim.task_reward, sim.agent_task_reward.shape)
    return IQLState(
        sim=sim, config=config, observation_kind=observation, reward_kind=reward, observation=obs,
        strides=strides, n_local_actions=np.array(sizes, dtype=np.int64),
        agent_reward=np.ascontiguousarray(learn_from),
        q=np.full((n, n_obs, max(sizes)), config.initial_value(sim, extended=False)),
        visits=np.zeros((n, n_obs, max(sizes)), dtype=np.int64),
        rng=seed_state(seed), walker=np.array([-1, 0, 0], dtype=np.int64),
    )


def train_iql(state: IQLState, n_steps: int) -> IQLState:
    """Advance independent Q-learning by ``n_steps`` steps (in place)."""
    n_steps = check_count(n_steps, "steps", maximum=MAX_COUNT)
    sim, cfg = state.sim, state.config
    state.episodes += _run_kernel(
        kernels.iql_train, sim.next_state, sim.done, sim.world.terminated, state.observation, state.strides,
        state.n_local_actions, state.agent_reward, state.q, state.visits, sim.starts, float(cfg.alpha),
        float(cfg.epsilon), int(cfg.max_episode_steps), n_steps, state.rng, state.walker,
    )
    state.steps += n_steps
    return state


TRAIN = {"gol": train_gol, "cql": train_cql, "iql": train_iql}


def train(state, n_steps: int):
    """Advance any learner state by ``n_steps`` environment steps."""
    return TRAIN[state.algorithm](state, n_steps)


def check_algorithm(name: str) -> str:
    if name not in ALGORITHMS:
        raise LearningConfigError(f"unknown algorithm {name!r}; choose one of {', '.join(ALGORITHMS)}")
    return name
