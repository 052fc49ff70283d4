"""The :func:`worlds` strategy: random deterministic CM-MDPs (Section 2) over tiny state spaces, valid by
construction, with the special cases the claim checks need (coupled dynamics, restricted joint states,
homogeneous agents, partial and simultaneous termination, jointly unreachable and blocked goals).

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

from collections.abc import Sequence
from dataclasses import dataclass, field
from fractions import Fraction

from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument

from ...core.errors import GolemmError
from ...core.symmetry import all_permutations
from ...core.world import World, build_world
from ._checks import _check_bool, _check_flag, _check_int
from .properties import (
    has_blocked_goal,
    has_jointly_unreachable_goal,
    has_partially_terminated_state,
    has_simultaneous_termination,
    is_coupled,
    is_permutation_equivariant,
    is_restricted,
)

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
    #: Keep every reward as given: no live step is made negative (the scopes' builder, which leaves a world
    #: that breaks Section 2 to World's validation; the strategies keep their drawn worlds valid instead).
    keep_rewards: bool = False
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
        if not spec.keep_rewards and live and not terminates and sum(rewards[i] for i in live) >= 0:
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
