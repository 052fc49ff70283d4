"""Public Hypothesis strategies: tiny worlds, tasks and claim-check instances (Section 2).

Every strategy here builds objects that are **valid by construction**:
:class:`~golemm_verify.core.world.World` construction never raises for a generated
world, and nothing is filtered or ``assume``-d away.  Where a drawn choice
cannot be honoured, a deterministic, simpler fallback is taken instead (each
one is documented where it happens).  Everything shrinks towards the smallest
readable world: one agent, two local states (``0`` live, ``1`` its goal), one
action, background reward ``-1`` per step, uncoupled dynamics, zero terminal
rewards.  Boolean options are named for the *unusual* case, so ``False`` is the
simple one and ``None`` means "draw it".

Strategies
----------
:func:`worlds`
    Random deterministic CM-MDPs over tiny state spaces (at most 27 joint states
    with the default bounds), with optional coupled dynamics, restricted joint
    state spaces, homogeneous (permutation-equivariant) agents, and the special
    cases the claim checks need.
:func:`tasks`, :func:`task_pairs`
    Terminal-reward tasks (Section 2) for a given world.
:func:`instances`
    A world with two tasks, as the frozen :class:`Instance` the claim checks consume.
:func:`ring_worlds`, :func:`grid_worlds`
    Small parameters for :func:`golemm_verify.core.worlds.ring_world` and
    :func:`golemm_verify.core.worlds.grid_world`.

Checkers (plain functions of a world, used to confirm the special cases):
:func:`is_coupled`, :func:`is_restricted`, :func:`is_permutation_equivariant`,
:func:`has_partially_terminated_state`, :func:`has_simultaneous_termination`,
:func:`has_jointly_unreachable_goal`, :func:`has_blocked_goal`.

Settings profiles: :func:`register_profiles` registers ``"golemm-dev"``,
``"golemm-ci"`` and ``"golemm-thorough"``; importing this module has no side
effect.

How :func:`worlds` builds a world
---------------------------------
Agent ``i`` has local states ``0 .. k_i - 1`` (``k_i >= 2``).  Local state ``0``
is never a goal, so every agent has something to do; the goals ``G^i`` are a
non-empty subset of ``1 .. k_i - 1`` and are absorbing (a terminated agent keeps
its state and earns 0).  Agent ``i``'s actions are ``"home"`` (index 0) and
``"alt1"``, ``"alt2"``, ...:

* ``home`` moves a live agent one step along a drawn *home tree* whose roots are
  goals: every non-goal state has a parent that is a goal or a non-goal state
  of smaller index, so following parents always ends on a goal.  ``home`` does
  not depend on the other agents, and it never targets an *exclusive* cell (see
  below), so it is never blocked: the joint action ``(home, ..., home)``
  terminates everyone from every joint state.  This is what makes every drawn
  world satisfy the termination assumption of Section 2.
* ``altJ`` moves a live agent from ``x`` to ``(x + d) mod k_i`` for a drawn
  offset ``d`` (``d = 0``, "stay", is the simplest).  With coupled dynamics,
  drawn *overrides* replace that target for particular (joint state, joint
  action) pairs, so agent ``i``'s next state depends on the whole joint state
  and joint action.  Overrides are drawn at valid joint states (an agent
  sharing an exclusive cell is moved to a goal); if they still happen not to
  couple the agents (they may cancel out), a canonical override is put first,
  or, if that is cancelled too, replaces them (deterministic fallback).

*Exclusive cells* ``X`` are local-state indices that at most one agent may
occupy ("no two agents on one cell").  All agents propose targets at once; then,
until nothing changes, every agent that moves into an exclusive cell that
another agent also ends in is reverted to its own state ("on conflict agents
stay").  With restricted joint states the joint states with two agents on one
exclusive cell are removed from the state space (hard exclusion); with
``jointly_unreachable`` and no restricted joint states the same rule is a pure
coupling of the dynamics (soft exclusion: such joint states stay in the state
space but are never entered from a joint state without them).

Background rewards: every live agent earns a drawn per-agent step reward from
:data:`STEP_REWARDS` (``-1`` first; ``0`` and positive values are possible), with
a few drawn per-(joint state, joint action) overrides.  On a step that
terminates nobody and starts with some live agent, if the live agents' rewards
sum to ``>= 0``, every non-negative one of them is replaced by ``-1``; so every
live, non-terminating step has strictly negative team reward and every cycle of
live joint states is negative.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument

from ..core.arithmetic import as_fraction
from ..core.errors import GolemmError
from ..core.reachability import INDIVIDUAL, JOINT, reachable_joint_goals, reachable_outcomes
from ..core.symmetry import action_map, all_permutations, state_map
from ..core.world import RewardBounds, Task, World, build_world

__all__ = [
    "STEP_REWARDS",
    "Instance",
    "grid_worlds",
    "has_blocked_goal",
    "has_jointly_unreachable_goal",
    "has_partially_terminated_state",
    "has_simultaneous_termination",
    "instances",
    "is_coupled",
    "is_permutation_equivariant",
    "is_restricted",
    "register_profiles",
    "ring_worlds",
    "task_pairs",
    "tasks",
    "worlds",
]

#: Per-step background rewards a live agent may earn, simplest first.
STEP_REWARDS: tuple[Fraction, ...] = (
    Fraction(-1),
    Fraction(-2),
    Fraction(-1, 2),
    Fraction(-1, 100),
    Fraction(0),
    Fraction(1, 2),
    Fraction(1),
)

#: Refuse bounds whose largest world would be far from tiny (joint states x joint actions).
_MAX_TABLE_ENTRIES = 100_000
#: Largest number of coupling overrides and of reward overrides drawn per world.
_MAX_OVERRIDES = 3


# ====================================================================== argument checks
def _check_int(value, name: str, *, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InvalidArgument(f"{name}={value!r} must be an integer")
    if value < minimum:
        raise InvalidArgument(f"{name}={value!r} must be at least {minimum}")
    return int(value)


def _check_flag(value, name: str) -> bool | None:
    if value is not None and not isinstance(value, bool):
        raise InvalidArgument(f"{name}={value!r} must be True, False or None")
    return value


def _check_bool(value, name: str) -> bool:
    if not isinstance(value, bool):
        raise InvalidArgument(f"{name}={value!r} must be True or False")
    return value


# ====================================================================== world configuration
@dataclass(frozen=True)
class _Config:
    min_agents: int
    max_agents: int
    max_local_states: int
    max_actions: int
    max_goals: int
    coupled: bool | None
    homogeneous: bool | None
    restricted: bool | None
    start_terminated: bool | None
    several: bool
    gadget: bool
    blocked: bool


@dataclass(frozen=True)
class _Needs:
    """What one agent's draw must provide."""

    gadget: bool  # goal 1 is a shared exclusive goal and alt1 at state 0 targets it
    blocked: bool  # its largest free goal is never entered
    live2: bool  # it needs a live local state other than 0
    lo: int  # free goals are drawn from lo .. k - 1
    n_free: int  # at least this many free goals
    min_k: int
    min_actions: int


#: Roles of agents with their own requirements: agent 0, agent 1, every other agent.
_FIRST, _SECOND, _OTHER = 0, 1, 2


def _needs(cfg: _Config, role: int, *, homogeneous: bool, restricted: bool, coupled: bool) -> _Needs:
    if homogeneous:
        role = _FIRST  # identical agents all carry agent 0's requirements
    gadget = cfg.gadget and role in (_FIRST, _SECOND)
    blocked = cfg.blocked and role == _FIRST
    live2 = cfg.several and restricted and not cfg.gadget and role == _FIRST
    lo = 2 if cfg.gadget else 1
    n_free = 1 + int(blocked)
    return _Needs(
        gadget=gadget,
        blocked=blocked,
        live2=live2,
        lo=lo,
        n_free=n_free,
        min_k=lo + n_free + int(live2),
        min_actions=2 if (coupled or gadget) else 1,
    )


def _infeasible(cfg: _Config, needs: _Needs) -> str | None:
    """Why these needs do not fit the bounds, or None."""
    if needs.min_k > cfg.max_local_states:
        return f"max_local_states >= {needs.min_k}"
    if needs.n_free + int(needs.gadget) > cfg.max_goals:
        return f"max_goals >= {needs.n_free + int(needs.gadget)}"
    if needs.min_actions > cfg.max_actions:
        return f"max_actions >= {needs.min_actions}"
    return None


def _validate_config(cfg: _Config) -> None:
    if cfg.min_agents > cfg.max_agents:
        raise InvalidArgument(f"min_agents={cfg.min_agents!r} must not exceed max_agents={cfg.max_agents!r}")
    wants_two = {
        "coupled": cfg.coupled is True,
        "restricted_joint_states": cfg.restricted is True,
        "start_terminated": cfg.start_terminated is True,
        "several_terminate_at_once": cfg.several,
        "jointly_unreachable": cfg.gadget,
    }
    for name, on in wants_two.items():
        if on and cfg.max_agents < 2:
            raise InvalidArgument(f"{name}=True needs two agents, but max_agents={cfg.max_agents!r}")
    if cfg.coupled is True and cfg.max_actions < 2:
        raise InvalidArgument(
            f"coupled=True needs a non-reserved action (action 0 is the home move), but max_actions={cfg.max_actions!r}"
        )
    if cfg.gadget and cfg.coupled is False and cfg.restricted is False:
        raise InvalidArgument(
            "jointly_unreachable=True needs interacting agents, but coupled=False and "
            "restricted_joint_states=False make the dynamics a product of independent agents"
        )
    coupled = cfg.coupled is True
    restricted = cfg.restricted is True or (cfg.gadget and cfg.coupled is False)
    # Agent 0 carries every requirement (homogeneous or not), so checking it suffices.
    needs = _needs(cfg, _FIRST, homogeneous=False, restricted=restricted, coupled=coupled)
    why = _infeasible(cfg, needs)
    if why is not None:
        asked = [
            f"{k}=True"
            for k, v in (
                ("jointly_unreachable", cfg.gadget),
                ("blocked_goal", cfg.blocked),
                ("several_terminate_at_once", cfg.several and restricted),
                ("restricted_joint_states", cfg.several and restricted),
                ("coupled", coupled),
            )
            if v
        ]
        raise InvalidArgument(
            f"{' with '.join(asked) or 'these options'} need {why}, but got "
            f"max_local_states={cfg.max_local_states!r}, max_goals={cfg.max_goals!r}, "
            f"max_actions={cfg.max_actions!r}"
        )
    entries = (cfg.max_local_states * cfg.max_actions) ** cfg.max_agents
    if entries > _MAX_TABLE_ENTRIES:
        raise InvalidArgument(
            f"worlds() draws tiny worlds: max_agents={cfg.max_agents!r}, "
            f"max_local_states={cfg.max_local_states!r}, max_actions={cfg.max_actions!r} allow "
            f"{entries:,} (joint state, joint action) pairs, more than {_MAX_TABLE_ENTRIES:,}"
        )


# ====================================================================== the drawn description
@dataclass(frozen=True)
class _Spec:
    n: int
    k: tuple[int, ...]
    goals: tuple[tuple[int, ...], ...]
    n_actions: tuple[int, ...]
    parent: tuple[tuple[int, ...], ...]  # parent[i][x]; goals map to themselves
    alt: tuple[tuple[tuple[int, ...], ...], ...]  # alt[i][j - 1][x]: target of altJ at x
    cost: tuple[Fraction, ...]
    exclusive: frozenset[int]
    hard: bool  # exclusive cells removed from the joint state space (restricted)
    gadget_agents: frozenset[int]
    blocked: tuple[int | None, ...]  # per agent: the goal that is never entered
    homogeneous: bool
    coupling: tuple = ()  # ((state, action, agent), target) in drawing order
    reward_overrides: tuple = ()  # ((state, action, agent), reward) in drawing order
    coupled: bool = False
    notes: tuple[str, ...] = field(default=())

    def tree_goals(self, i: int) -> list[int]:
        return [g for g in self.goals[i] if g not in self.exclusive and g != self.blocked[i]]


def _perms(n: int, homogeneous: bool):
    if homogeneous:
        return all_permutations(n)
    return [tuple(range(n))]


def _orbits(items, n: int, homogeneous: bool) -> dict:
    """Expand ``((state, action, agent), value)`` items over agent permutations; first wins."""
    out: dict = {}
    for (s, a, i), value in items:
        if (s, a, i) in out:
            continue  # orbits partition the keys: the whole orbit is already set
        for p in _perms(n, homogeneous):
            ps, pa = [0] * n, [0] * n
            for j in range(n):
                ps[p[j]] = s[j]
                pa[p[j]] = a[j]
            out.setdefault((tuple(ps), tuple(pa), p[i]), value)
    return out


def _build(spec: _Spec) -> World:
    n = spec.n
    goal_sets = [frozenset(g) for g in spec.goals]
    coupling = _orbits(spec.coupling, n, spec.homogeneous)
    reward_overrides = _orbits(spec.reward_overrides, n, spec.homogeneous)
    exclusive = spec.exclusive

    def proposal(i: int, s: tuple, a: tuple) -> int:
        x = s[i]
        if x in goal_sets[i]:
            return x
        if a[i] == 0:
            return spec.parent[i][x]
        if i in spec.gadget_agents and x == 0 and a[i] == 1:
            target = 1
        else:
            target = coupling.get((s, a, i), spec.alt[i][a[i] - 1][x])
        if target == spec.blocked[i]:
            target = x
        return target

    labels = [("home",) + tuple(f"alt{j}" for j in range(1, m)) for m in spec.n_actions]
    action_index = [{label: j for j, label in enumerate(row)} for row in labels]

    def step(s: tuple, labelled: tuple):
        a = tuple(action_index[i][x] for i, x in enumerate(labelled))
        final = [proposal(i, s, a) for i in range(n)]
        while True:
            counts: dict[int, int] = {}
            for x in final:
                if x in exclusive:
                    counts[x] = counts.get(x, 0) + 1
            clash = [i for i in range(n) if final[i] != s[i] and counts.get(final[i], 0) >= 2]
            if not clash:
                break
            for i in clash:
                final[i] = s[i]
        live = [i for i in range(n) if s[i] not in goal_sets[i]]
        rewards = [Fraction(0)] * n
        for i in live:
            rewards[i] = reward_overrides.get((s, a, i), spec.cost[i])
        terminates = any(final[i] in goal_sets[i] for i in live)
        if live and not terminates and sum(rewards[i] for i in live) >= 0:
            for i in live:
                if rewards[i] >= 0:
                    rewards[i] = Fraction(-1)
        return tuple(final), rewards

    def is_valid(s: tuple) -> bool:
        cells = [x for x in s if x in exclusive]
        return len(cells) == len(set(cells))

    return build_world(
        name=_name(spec),
        local_states=[tuple(range(k)) for k in spec.k],
        actions=labels,
        goals=[list(g) for g in spec.goals],
        step=step,
        is_valid=is_valid if spec.hard else None,
        homogeneous=spec.homogeneous,
        description=_describe(spec),
    )


def _name(spec: _Spec) -> str:
    parts = [f"n={spec.n}", f"k={list(spec.k)}", f"goals={[list(g) for g in spec.goals]}"]
    parts.append(f"actions={list(spec.n_actions)}")
    if spec.exclusive:
        kind = "hard" if spec.hard else "soft"
        parts.append(f"exclusive={sorted(spec.exclusive)}({kind})")
    if spec.coupled:
        parts.append("coupled")
    if spec.homogeneous:
        parts.append("homogeneous")
    return "drawn(" + ", ".join(parts) + ")"


def _describe(spec: _Spec) -> str:
    lines = [f"{spec.n} agent(s){', homogeneous' if spec.homogeneous else ''}"]
    for i in range(spec.n):
        tree = ", ".join(f"{x}->{spec.parent[i][x]}" for x in range(spec.k[i]) if x not in spec.goals[i])
        line = (
            f"agent {i}: states 0..{spec.k[i] - 1}, goals {list(spec.goals[i])}, "
            f"step reward {spec.cost[i]}, home {tree}"
        )
        for j, row in enumerate(spec.alt[i], start=1):
            moves = ", ".join(f"{x}->{row[x]}" for x in range(spec.k[i]) if x not in spec.goals[i])
            line += f"; alt{j} {moves}"
        if spec.blocked[i] is not None:
            line += f"; goal {spec.blocked[i]} is never entered"
        if i in spec.gadget_agents:
            line += "; alt1 at 0 targets the exclusive goal 1"
        lines.append(line)
    if spec.exclusive:
        how = (
            "joint states with two agents on one are excluded"
            if spec.hard
            else "no move into one that another agent ends in"
        )
        lines.append(f"exclusive cells {sorted(spec.exclusive)}: {how}")
    for (s, a, i), target in spec.coupling:
        lines.append(f"coupled: agent {i} at {s} under {a} targets {target}")
    for (s, a, i), r in spec.reward_overrides:
        lines.append(f"reward: agent {i} at {s} under {a} earns {r}")
    lines.extend(spec.notes)
    return "; ".join(lines)


# ====================================================================== drawing
@dataclass(frozen=True)
class _Agent:
    """One agent's own draws; its home tree is resolved once the exclusive cells are known."""

    k: int
    goals: tuple[int, ...]
    blocked: int | None
    n_actions: int
    tree_choice: tuple[int, ...]  # one raw choice per non-goal state, ascending
    alt: tuple[tuple[int, ...], ...]
    cost: Fraction
    gadget: bool


@st.composite
def _agents(draw, cfg: _Config, needs: _Needs):
    k = draw(st.integers(needs.min_k, cfg.max_local_states))
    max_free = min(cfg.max_goals - int(needs.gadget), k - needs.lo - int(needs.live2))
    free = draw(st.lists(st.integers(needs.lo, k - 1), min_size=needs.n_free, max_size=max_free, unique=True))
    goals = tuple(sorted(set(free) | ({1} if needs.gadget else set())))
    m = draw(st.integers(needs.min_actions, cfg.max_actions))
    n_live = k - len(goals)
    return _Agent(
        k=k,
        goals=goals,
        blocked=max(free) if needs.blocked else None,
        n_actions=m,
        tree_choice=tuple(draw(st.integers(0, k - 1)) for _ in range(n_live)),
        alt=draw(_alt_moves(k, goals, m)),
        cost=draw(st.sampled_from(STEP_REWARDS)),
        gadget=needs.gadget,
    )


def _home_tree(agent: _Agent, tree_goals: list[int], exclusive) -> tuple[int, ...]:
    """Parents: each non-goal state, in ascending order, picks a home-tree goal or an earlier one."""
    parent = list(range(agent.k))
    placed: list[int] = []
    live = [x for x in range(agent.k) if x not in agent.goals]
    for x, choice in zip(live, agent.tree_choice, strict=True):
        options = tree_goals + [y for y in placed if y not in exclusive]
        parent[x] = options[choice % len(options)]
        placed.append(x)
    return tuple(parent)


@st.composite
def _alt_moves(draw, k: int, goals: Sequence[int], m: int):
    rows = []
    for _ in range(1, m):
        row = list(range(k))
        for x in range(k):
            if x not in goals:
                row[x] = (x + draw(st.integers(0, k - 1))) % k
        rows.append(tuple(row))
    return tuple(rows)


@st.composite
def _override_key(draw, spec: _Spec, *, needs_alt: bool):
    """(state, action, agent), the agent live in the state (and not taking home if needs_alt)."""
    candidates = [i for i in range(spec.n) if spec.n_actions[i] >= 2 or not needs_alt]
    i = draw(st.sampled_from(candidates))
    s, a = [], []
    for j in range(spec.n):
        if j == i:
            live = [x for x in range(spec.k[j]) if x not in spec.goals[j]]
            s.append(draw(st.sampled_from(live)))
            a.append(draw(st.integers(1 if needs_alt else 0, spec.n_actions[j] - 1)))
        else:
            s.append(draw(st.integers(0, spec.k[j] - 1)))
            a.append(draw(st.integers(0, spec.n_actions[j] - 1)))
    if spec.hard:
        # An override at an excluded joint state would never fire: an agent that
        # shares an exclusive cell with agent i or an earlier agent moves to its
        # first home-tree goal instead (never exclusive), which makes it valid.
        taken = {s[i]} & spec.exclusive
        for j in range(spec.n):
            if j != i and s[j] in spec.exclusive:
                if s[j] in taken:
                    s[j] = spec.tree_goals(j)[0]
                else:
                    taken.add(s[j])
    return tuple(s), tuple(a), i


@st.composite
def _coupling_entry(draw, spec: _Spec):
    s, a, i = draw(_override_key(spec, needs_alt=True))
    base = spec.alt[i][a[i] - 1][s[i]]
    target = (base + draw(st.integers(1, spec.k[i] - 1))) % spec.k[i]
    return (s, a, i), target


@st.composite
def _reward_entry(draw, spec: _Spec):
    key = draw(_override_key(spec, needs_alt=False))
    return key, draw(st.sampled_from(STEP_REWARDS))


def _exclusive_cells(spec_k, goals, blocked, drawn: list[int], start: set[int]) -> set[int]:
    """Accept drawn cells greedily while every agent keeps a non-exclusive goal for its tree."""
    chosen = set(start)
    for x in drawn:
        trial = chosen | {x}
        if all(any(g not in trial and g != blocked[i] for g in goals[i]) for i in range(len(spec_k))):
            chosen = trial
    return chosen


def _canonical_coupling(spec: _Spec):
    """One override that couples the agents whatever else is drawn.

    Agent 0 at state 0 taking ``alt1`` while agent 1 (terminated on a home-tree
    goal; the others likewise) takes ``alt1`` targets a state other than the one
    it targets when agent 1 takes ``home``.  Nobody else moves and nobody else
    is on an exclusive cell, so neither move is reverted.
    """
    n = spec.n
    s = tuple([0] + [spec.tree_goals(j)[0] for j in range(1, n)])
    a = tuple([1, 1] + [0] * (n - 2))
    base = spec.alt[0][0][0]
    if base == spec.blocked[0]:
        base = 0
    target = min(x for x in range(spec.k[0]) if x not in (base, spec.blocked[0]))
    return (s, a, 0), target


def _repair_coupling(spec: _Spec, *, keep_drawn: bool) -> _Spec:
    """The deterministic fallback when the drawn overrides left the dynamics uncoupled.

    First the canonical override is put before the drawn ones (which it then
    overrides); if a drawn override cancels its effect elsewhere, it replaces them.
    """
    canonical = _canonical_coupling(spec)
    if keep_drawn:
        return _replace(
            spec,
            coupling=(canonical, *spec.coupling),
            notes=spec.notes + ("the canonical coupling override was added first",),
        )
    return _replace(
        spec,
        coupling=(canonical,),
        notes=spec.notes + ("coupling overrides replaced by the canonical one",),
    )


def _replace(spec: _Spec, **changes) -> _Spec:
    from dataclasses import replace

    return replace(spec, **changes)


@st.composite
def _worlds(draw, cfg: _Config):
    two_possible = cfg.max_agents >= 2
    homogeneous = cfg.homogeneous
    if homogeneous is None:
        homogeneous = draw(st.booleans()) if two_possible else False
    coupled = cfg.coupled
    if coupled is None:
        coupled = draw(st.booleans()) if two_possible and cfg.max_actions >= 2 else False
    restricted = cfg.restricted
    if restricted is None:
        if not two_possible:
            restricted = False
        elif cfg.gadget and cfg.coupled is False:
            restricted = True  # the only way left for the agents to interact
        else:
            feasible = all(
                _infeasible(
                    cfg,
                    _needs(cfg, role, homogeneous=homogeneous, restricted=True, coupled=coupled),
                )
                is None
                for role in (_FIRST, _SECOND, _OTHER)
            )
            restricted = draw(st.booleans()) if feasible else False
    two = coupled or restricted or cfg.start_terminated is True or cfg.several or cfg.gadget
    lo_n = max(cfg.min_agents, 2 if two else 1)

    def needs(role: int) -> _Needs:
        return _needs(cfg, role, homogeneous=homogeneous, restricted=restricted, coupled=coupled)

    # Agents 0 (and 1, when it has its own role) are drawn one by one, the others as a
    # list, so that the shrinker can delete a whole agent.  Homogeneous worlds copy
    # agent 0 but still draw (and ignore) the others: every branch makes the same
    # choices, so the shrinker, which prefers fewer choices, does not prefer them.
    agents = [draw(_agents(cfg, needs(_FIRST)))]
    if cfg.gadget:
        agents.append(draw(_agents(cfg, needs(_SECOND))))
    agents += draw(
        st.lists(
            _agents(cfg, needs(_OTHER)),
            min_size=max(0, lo_n - len(agents)),
            max_size=cfg.max_agents - len(agents),
        )
    )
    n = len(agents)
    if cfg.homogeneous is None:
        homogeneous = homogeneous and n >= 2
    if homogeneous:
        agents = [agents[0]] * n
    k = tuple(ag.k for ag in agents)
    goals = tuple(ag.goals for ag in agents)
    blocked = tuple(ag.blocked for ag in agents)

    # exclusive cells
    start = {1} if cfg.gadget else set()
    if restricted:
        shared = [x for x in range(1, max(k)) if sum(x < kk for kk in k) >= 2]
        drawn = draw(st.lists(st.sampled_from(shared), unique=True)) if shared else []
        exclusive = _exclusive_cells(k, goals, blocked, drawn, start)
        if not exclusive:
            exclusive = {0}  # fallback: local state 0 holds one agent at a time
    else:
        exclusive = start  # soft exclusion of the shared goal 1, or none

    spec = _Spec(
        n=n,
        k=k,
        goals=goals,
        n_actions=tuple(ag.n_actions for ag in agents),
        parent=(),
        alt=tuple(ag.alt for ag in agents),
        cost=tuple(ag.cost for ag in agents),
        exclusive=frozenset(exclusive),
        hard=restricted,
        gadget_agents=frozenset(i for i, ag in enumerate(agents) if ag.gadget),
        blocked=blocked,
        homogeneous=homogeneous,
        coupled=coupled,
    )
    parents = tuple(_home_tree(ag, spec.tree_goals(i), exclusive) for i, ag in enumerate(agents))
    spec = _replace(spec, parent=parents)
    coupling = ()
    if coupled:
        entries = st.lists(_coupling_entry(spec), min_size=1, max_size=_MAX_OVERRIDES)
        coupling = tuple(draw(entries))
    reward_overrides = tuple(draw(st.lists(_reward_entry(spec), max_size=_MAX_OVERRIDES)))
    spec = _replace(spec, coupling=coupling, reward_overrides=reward_overrides)

    world = _build(spec)
    if coupled and not is_coupled(world):
        repaired = _repair_coupling(spec, keep_drawn=True)
        world = _build(repaired)
        if not is_coupled(world):
            repaired = _repair_coupling(spec, keep_drawn=False)
            world = _build(repaired)
        spec = repaired
    _confirm(world, cfg, spec, restricted=restricted)
    return world


def _confirm(world: World, cfg: _Config, spec: _Spec, *, restricted: bool) -> None:
    """Raise if a guaranteed property is missing: that is a bug of this module."""
    checks = [
        (spec.coupled, is_coupled, "coupled dynamics"),
        (restricted, is_restricted, "a restricted joint state space"),
        (cfg.start_terminated is True, has_partially_terminated_state, "a partly terminated state"),
        (cfg.several, has_simultaneous_termination, "a step terminating several agents"),
        (cfg.gadget, has_jointly_unreachable_goal, "a jointly unreachable joint goal"),
        (cfg.blocked, has_blocked_goal, "a blocked goal"),
        (spec.homogeneous and world.n_agents > 1, is_permutation_equivariant, "equivariance"),
    ]
    for wanted, check, what in checks:
        if wanted and not check(world):  # pragma: no cover - would be a bug
            raise GolemmError(f"{__name__} bug: the drawn world lacks {what}: {world.description}")


def worlds(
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
) -> st.SearchStrategy[World]:
    """Random valid worlds (background CM-MDPs with goals, Section 2) over tiny state spaces.

    The construction is described in the module docstring; every drawn world
    passes :func:`~golemm_verify.core.world.validate_world`.  With the default bounds
    a world has at most 27 joint states, 8 joint actions and 8 joint goals.

    Parameters
    ----------
    min_agents, max_agents : int
        Number of agents, ``1 <= min_agents <= max_agents``.  Options that need
        two agents raise the lower bound to 2.
    max_local_states : int
        Largest ``k_i``, at least 2 (local state 0 is never a goal, and an agent
        needs a goal).
    max_actions : int
        Largest number of actions of an agent (action 0 is the reserved home move).
    max_goals : int
        Largest number of goals of an agent.
    coupled : bool or None
        True: some drawn overrides make an agent's next local state depend on
        the other agents' states and actions (guaranteed: :func:`is_coupled`);
        needs two agents, and every agent then has at least two actions.
        False: no overrides; without exclusive cells the dynamics are then a
        product of independent agents.  None: drawn.
    homogeneous : bool or None
        True: all agents share local states, actions, goals, home tree, moves and
        step reward, overrides are applied to whole permutation orbits, and
        ``P(perm s, perm a) = perm P(s, a)`` and ``R^{perm(i)}(perm s, perm a) = R^i(s, a)``
        hold (:func:`is_permutation_equivariant`); ``World.homogeneous`` is set
        exactly then.  None: drawn when there are two or more agents.
    restricted_joint_states : bool or None
        True: the valid joint states are a strict subset of the product
        (:func:`is_restricted`): no two agents on one exclusive cell.  The
        exclusive cells are drawn among local states that two agents have,
        keeping for every agent a goal outside them; if none can be drawn, the
        fallback is local state 0.  None: drawn when feasible.
    start_terminated : bool or None
        True: guarantee a joint state with a terminated and a live agent
        (:func:`has_partially_terminated_state`).  Any world with two or more
        agents has one; the flag only forces two agents.  Mostly documentation.
    several_terminate_at_once : bool
        Guarantee a joint action that terminates two or more agents in one step
        (:func:`has_simultaneous_termination`).  With restricted joint states,
        agent 0 (every agent if homogeneous) gets a second live local state.
    jointly_unreachable : bool
        Guarantee a joint goal that is reachable under the ``"individual"``
        reading but not the ``"joint"`` one (:func:`has_jointly_unreachable_goal`):
        agents 0 and 1 (all agents if homogeneous) share goal 1, an exclusive
        cell (hard with restricted joint states, else soft), and ``alt1`` at
        state 0 targets it; they have other goals too.  Then from both agents at
        0 each can end at 1 alone, never both.  Every agent then has at least 3
        local states, and its other goals are drawn from ``2 .. k - 1``.
    blocked_goal : bool
        Guarantee a goal that some live joint state can never reach
        (:func:`has_blocked_goal`): agent 0's (every agent's, if homogeneous)
        largest drawn goal is never the target of any move.

    Raises
    ------
    hypothesis.errors.InvalidArgument
        At once, for bounds that are not integers, that contradict each other,
        or that cannot fit the options asked for; the message echoes the value.

    Examples
    --------
    The smallest world: one agent, local states 0 and 1, goal 1, one action.

    >>> from hypothesis import find, settings
    >>> once = settings(database=None, derandomize=True)
    >>> w = find(worlds(), lambda w: True, settings=once)
    >>> w.n_agents, w.local_states, w.goals, w.actions
    (1, ((0, 1),), ((1,),), (('home',),))
    >>> worlds(max_agents=0)
    Traceback (most recent call last):
      ...
    hypothesis.errors.InvalidArgument: max_agents=0 must be at least 1
    """
    cfg = _Config(
        min_agents=_check_int(min_agents, "min_agents", minimum=1),
        max_agents=_check_int(max_agents, "max_agents", minimum=1),
        max_local_states=_check_int(max_local_states, "max_local_states", minimum=2),
        max_actions=_check_int(max_actions, "max_actions", minimum=1),
        max_goals=_check_int(max_goals, "max_goals", minimum=1),
        coupled=_check_flag(coupled, "coupled"),
        homogeneous=_check_flag(homogeneous, "homogeneous"),
        restricted=_check_flag(restricted_joint_states, "restricted_joint_states"),
        start_terminated=_check_flag(start_terminated, "start_terminated"),
        several=_check_bool(several_terminate_at_once, "several_terminate_at_once"),
        gadget=_check_bool(jointly_unreachable, "jointly_unreachable"),
        blocked=_check_bool(blocked_goal, "blocked_goal"),
    )
    _validate_config(cfg)
    return _worlds(cfg)


# ====================================================================== checkers
def is_coupled(world: World) -> bool:
    """Some live agent's next local state depends on more than its own local state and action."""
    nxt = world.joint_states[world.next_state]  # (S, A, n)
    for i in range(world.n_agents):
        m = len(world.actions[i])
        key = world.joint_states[:, i][:, None] * m + world.joint_actions[:, i][None, :]
        live = ~world.terminated[:, i][:, None] & np.ones(key.shape, dtype=bool)
        seen: dict[int, int] = {}
        for kk, x in zip(key[live].tolist(), nxt[:, :, i][live].tolist(), strict=True):
            if seen.setdefault(kk, x) != x:
                return True
    return False


def is_restricted(world: World) -> bool:
    """The valid joint states are a strict subset of the product of the local state spaces."""
    return world.n_states < math.prod(len(ls) for ls in world.local_states)


def has_partially_terminated_state(world: World) -> bool:
    """Some joint state has a terminated agent and a live one."""
    term = world.terminated
    return bool((term.any(axis=1) & ~term.all(axis=1)).any())


def has_simultaneous_termination(world: World) -> bool:
    """Some joint action terminates two or more agents on one step."""
    return bool(((world.terminates_at >= 0).sum(axis=2) >= 2).any())


def has_jointly_unreachable_goal(world: World) -> bool:
    """Some ``(s, a, g)`` has ``g`` in ``G_R(s, a)`` under the "individual" reading only.

    See :mod:`golemm_verify.core.reachability` for the readings.
    """
    individual = reachable_joint_goals(world, INDIVIDUAL)
    joint = reachable_joint_goals(world, JOINT)
    return bool((individual & ~joint).any())


def has_blocked_goal(world: World) -> bool:
    """Some agent, live in some joint state, can never end at one of its goals from there."""
    outcomes, reach = reachable_outcomes(world)
    outcome_goals = world.goal_index[outcomes]  # (F, n)
    for i, gs in enumerate(world.goals):
        live = ~world.terminated[:, i]
        for k in range(len(gs)):
            can = reach[:, outcome_goals[:, i] == k].any(axis=1)
            if (live & ~can).any():
                return True
    return False


def is_permutation_equivariant(world: World) -> bool:
    """Homogeneity (Section 3.3.2): identical agents, ``P`` and ``R`` permutation-equivariant.

    Checks ``P(perm s, perm a) = perm P(s, a)`` and ``R^{perm(i)}(perm s, perm a) = R^i(s, a)``
    for every permutation, comparing only rewards that are paid (background
    rewards on a step where the agent terminates are overridden by the task).
    """
    n = world.n_agents
    if len(set(world.local_states)) > 1 or len(set(world.actions)) > 1 or len(set(world.goals)) > 1:
        return False
    payable = (~world.terminated[:, None, :]) & (world.terminates_at < 0)
    rewards = np.where(payable, np.asarray(world.reward_numerator), 0)
    for perm in all_permutations(n):
        cols = list(perm)
        ps_arr = state_map(world, perm)
        if (ps_arr < 0).any():
            return False
        pa = action_map(world, perm)
        if not (world.next_state[np.ix_(ps_arr, pa)] == ps_arr[world.next_state]).all():
            return False
        if not (rewards[np.ix_(ps_arr, pa)][:, :, cols] == rewards).all():
            return False
    return True


# ====================================================================== tasks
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


# ====================================================================== ring and grid worlds
_BUILDER_STEP_REWARDS = (-1, "-1/2", "-0.01")


@st.composite
def _ring_worlds(draw, min_agents: int, max_agents: int, max_ring_size: int, shared_ring):
    from ..core.worlds import ring_world

    lo_n = min_agents
    hi_n = max_agents if (shared_ring is not True or max_ring_size >= 3) else 1
    n = draw(st.integers(lo_n, hi_n))
    shared = shared_ring
    if shared is None:
        shared = draw(st.booleans()) if (n == 1 or max_ring_size >= 3) else False
    size = draw(st.integers(3 if (shared and n == 2) else 1, max_ring_size))
    goal_sets = st.lists(st.integers(0, size - 1), min_size=1, max_size=min(2, size), unique=True).map(
        lambda gs: tuple(sorted(gs))
    )
    goals = draw(st.one_of(st.none(), st.tuples(*[goal_sets] * n)))
    if shared and n == 2:
        if goals is None:
            goals = ((0,), (size // 2,))  # the builder's default, spelled out
        g0, g1 = goals
        # On a shared ring a terminated agent blocks its cell: an agent whose only goal
        # is a goal of the other could be cut off.  Deterministic fallback:
        if len(g0) == 1 and g0[0] in g1:
            g1 = tuple(g for g in g1 if g != g0[0]) or (((g0[0] + 1) % size),)
        if len(g1) == 1 and g1[0] in g0:
            g0 = tuple(g for g in g0 if g != g1[0]) or (((g1[0] + 1) % size),)
        goals = (g0, g1)
    step_reward = draw(st.sampled_from(_BUILDER_STEP_REWARDS))
    return ring_world(n_agents=n, ring_size=size, goals=goals, step_reward=step_reward, shared_ring=shared)


def ring_worlds(
    *,
    min_agents: int = 1,
    max_agents: int = 2,
    max_ring_size: int = 4,
    shared_ring: bool | None = None,
) -> st.SearchStrategy[World]:
    """Valid :func:`golemm_verify.core.worlds.ring_world` worlds (Figure 1) with small parameters.

    At most two agents and ``max_ring_size`` cells (at most 36 joint states
    with the defaults).  Goals are the builder's default or one or two cells
    per agent.  A shared ring with two agents has at least 3 cells, and when an
    agent's only goal is a goal of the other agent, the other agent's goal set
    is changed deterministically (that goal removed, or moved one cell on), as
    otherwise a terminated agent could cut the other off.

    >>> from hypothesis import find, settings
    >>> once = settings(database=None, derandomize=True)
    >>> find(ring_worlds(), lambda w: True, settings=once).name
    'ring(n=1, size=1, goals=[(0,)], separate rings)'
    """
    min_agents = _check_int(min_agents, "min_agents", minimum=1)
    max_agents = _check_int(max_agents, "max_agents", minimum=1)
    max_ring_size = _check_int(max_ring_size, "max_ring_size", minimum=1)
    shared_ring = _check_flag(shared_ring, "shared_ring")
    if max_agents > 2:
        raise InvalidArgument(f"ring_worlds() draws at most two agents, got max_agents={max_agents!r}")
    if min_agents > max_agents:
        raise InvalidArgument(f"min_agents={min_agents!r} must not exceed max_agents={max_agents!r}")
    if shared_ring and min_agents == 2 and max_ring_size < 3:
        raise InvalidArgument(f"two agents on a shared ring need at least 3 cells, got max_ring_size={max_ring_size!r}")
    if max_ring_size > 6:
        raise InvalidArgument(f"ring_worlds() draws tiny rings, got max_ring_size={max_ring_size!r}")
    return _ring_worlds(min_agents, max_agents, max_ring_size, shared_ring)


_TWO_AGENT_GRIDS = ((2, 2), (2, 3), (3, 2))


def _connected(cells: set[tuple[int, int]]) -> bool:
    if not cells:
        return False
    start = next(iter(cells))
    seen, stack = {start}, [start]
    while stack:
        x, y = stack.pop()
        for nb in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            if nb in cells and nb not in seen:
                seen.add(nb)
                stack.append(nb)
    return len(seen) == len(cells)


@st.composite
def _grid_worlds(draw, min_agents: int, max_agents: int, max_cells: int, walls):
    from ..core.worlds import grid_world

    two_ok = any(w * h <= max_cells for w, h in _TWO_AGENT_GRIDS)
    n = draw(st.integers(min_agents, max_agents if two_ok else 1))
    # One draw per decision on every branch, so that the shrinker (which prefers
    # fewer choices) prefers one agent over two.
    if n == 2:
        shapes = [g for g in _TWO_AGENT_GRIDS if g[0] * g[1] <= max_cells]
    else:
        shapes = sorted(
            ((w, h) for w in range(1, max_cells + 1) for h in range(1, max_cells // w + 1)),
            key=lambda wh: (wh[0] * wh[1], wh[1], wh[0]),
        )
    width, height = draw(st.sampled_from(shapes))
    cells = [(x, y) for y in range(height) for x in range(width)]
    max_goals = min(3, len(cells))
    count = draw(st.integers(n, max_goals))
    use_seed = draw(st.booleans())
    if use_seed:
        goals = count
        seed = draw(st.integers(0, 3))
        goal_cells: list = []
    else:
        idx = draw(st.lists(st.integers(0, len(cells) - 1), min_size=count, max_size=count, unique=True))
        goals = goal_cells = [cells[k] for k in idx]
        seed = 0
    wall_list: list = []
    want_walls = walls if walls is not None else draw(st.booleans())
    if want_walls and n == 1 and not use_seed:
        options = [c for c in cells if c not in goal_cells]
        if options:
            wall = draw(st.sampled_from(options))
            if _connected(set(cells) - {wall}):
                wall_list = [wall]  # else fallback: no wall (it would cut the grid)
    step_reward = draw(st.sampled_from(_BUILDER_STEP_REWARDS))
    return grid_world(
        width=width,
        height=height,
        goals=goals,
        n_agents=n,
        walls=wall_list,
        step_reward=step_reward,
        seed=seed,
    )


def grid_worlds(
    *,
    min_agents: int = 1,
    max_agents: int = 2,
    max_cells: int = 6,
    walls: bool | None = None,
) -> st.SearchStrategy[World]:
    """Valid :func:`golemm_verify.core.worlds.grid_world` worlds (Section 4) on tiny grids.

    ``width * height <= max_cells`` (at most 6), at most two agents and three
    goals (explicit cells, or a count with a small ``seed``).  Two agents get a
    2x2, 2x3 or 3x2 grid without walls (every goal choice is valid there).
    ``walls=True`` asks for one wall on one-agent grids with explicit goals; a
    wall that would disconnect the grid is dropped (deterministic fallback), so
    the flag is a request, not a guarantee.  None: drawn.

    >>> from hypothesis import find, settings
    >>> once = settings(database=None, derandomize=True)
    >>> find(grid_worlds(), lambda w: True, settings=once).name
    'grid(1x1, n=1, goals=[(0, 0)])'
    """
    min_agents = _check_int(min_agents, "min_agents", minimum=1)
    max_agents = _check_int(max_agents, "max_agents", minimum=1)
    max_cells = _check_int(max_cells, "max_cells", minimum=1)
    walls = _check_flag(walls, "walls")
    if max_agents > 2:
        raise InvalidArgument(f"grid_worlds() draws at most two agents, got max_agents={max_agents!r}")
    if min_agents > max_agents:
        raise InvalidArgument(f"min_agents={min_agents!r} must not exceed max_agents={max_agents!r}")
    if max_cells > 6:
        raise InvalidArgument(f"grid_worlds() draws grids of at most 6 cells, got max_cells={max_cells!r}")
    if min_agents == 2 and max_cells < 4:
        raise InvalidArgument(f"two agents need a grid of at least 2x2 cells, got max_cells={max_cells!r}")
    return _grid_worlds(min_agents, max_agents, max_cells, walls)


# ====================================================================== settings profiles
def register_profiles() -> None:
    """Register the Hypothesis settings profiles ``"golemm-dev"``, ``"golemm-ci"`` and ``"golemm-thorough"``.

    Nothing is loaded, and the active settings do not change: ``tests/conftest.py``
    loads ``"golemm-ci"`` unless the environment variable ``HYPOTHESIS_PROFILE``
    names another profile.  The names carry a ``golemm-`` prefix because
    Hypothesis has built-in ``"default"`` and ``"ci"`` profiles and loads its
    ``"ci"`` profile itself when it detects a CI service (the ``CI`` environment
    variable); re-registering the active profile would change the settings of
    whoever calls this.

    ``"golemm-dev"``
        ``max_examples=30``: quick local runs; the default deadline stays on so
        that a slow strategy or check is noticed.
    ``"golemm-ci"``
        ``max_examples=60``, ``deadline=None``, ``derandomize=True``,
        ``database=None``, ``print_blob=True``.  CI must not flake: a run of
        ``.ci/run`` is all-or-nothing, so every CI run explores the same
        examples (derandomized), a failure reproduces locally under the same
        profile, and exact solves whose time varies with the machine never
        trip a deadline.  CI starts from a fresh clone, so an example database
        would be useless; ``print_blob`` prints the reproduction blob.  Fresh
        exploration is the job of ``"golemm-thorough"``.
    ``"golemm-thorough"``
        ``max_examples=1000``, ``deadline=None``: random, for hunting
        counterexamples by hand or in a scheduled sweep.

    >>> from hypothesis import settings
    >>> before = repr(settings())
    >>> register_profiles()
    >>> settings.get_profile("golemm-ci").max_examples, repr(settings()) == before
    (60, True)
    """
    settings.register_profile("golemm-dev", max_examples=30)
    settings.register_profile(
        "golemm-ci",
        max_examples=60,
        deadline=None,
        derandomize=True,
        database=None,
        print_blob=True,
        suppress_health_check=[HealthCheck.too_slow],
    )
    settings.register_profile("golemm-thorough", max_examples=1000, deadline=None)
