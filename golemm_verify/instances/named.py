"""Named instances: the worlds every claim is checked on before any generated one.

Each named instance is a world of the paper's families (ring, grid, random) or
a hand-built world pinning a counterexample, with two tasks ``M1`` and ``M2``.
``kinds`` says which claim instance kinds it serves (see
:attr:`golemm_verify.claims.base.Claim.instance_kind`); the claims turn an
instance into their evidence with :func:`golemm_verify.claims.named.named_context`,
and ``golemm-verify export named:NAME`` writes one as a world file.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cache

from ..core.world import Task, World, build_world
from ..core.worlds import grid_task, grid_world, random_world, ring_world


@dataclass(frozen=True)
class NamedInstance:
    name: str
    description: str
    build: Callable[[], tuple[World, Task, Task]]
    kinds: tuple[str, ...] = ("general",)
    quick: bool = True

    @property
    def policy(self):
        """The joint world policy pinned with the instance (for Theorem 7's any-policy claim), or None."""
        return _policy(self.name)


def _ring_two() -> tuple[World, Task, Task]:
    world = ring_world(n_agents=2, ring_size=3, goals=((0, 2), (1,)))
    return (world, Task.from_rewards(world, [[1, 3], [2]], name="M1"),
            Task.from_rewards(world, [[3, -1], [-2]], name="M2"))


def _ring_shared() -> tuple[World, Task, Task]:
    world = ring_world(n_agents=2, ring_size=4, goals=((0, 2), (0, 2)), shared_ring=True)
    return (world, Task.from_rewards(world, [[5, -5], [5, -5]], name="M1"),
            Task.from_rewards(world, [[-5, 5], [-5, 5]], name="M2"))


def _grid_small() -> tuple[World, Task, Task]:
    world = grid_world(width=3, height=2, goals=[(0, 0), (2, 1)], n_agents=2)
    return world, grid_task(world, [True, False], name="M1"), grid_task(world, [False, True], name="M2")


def _grid_wide_range() -> tuple[World, Task, Task]:
    world = grid_world(width=3, height=2, goals=[(0, 0), (2, 1)], n_agents=2)
    return world, grid_task(world, [True, False], name="M1"), grid_task(world, [False, True], reward=100_000, name="M2")


def _random(seed: int) -> Callable[[], tuple[World, Task, Task]]:
    def build():
        world = random_world(n_agents=2, n_local_states=3, n_actions=2, goals_per_agent=2, seed=seed)
        return (world, Task.from_rewards(world, [[1, -1], [2, 0]], name="M1"),
                Task.from_rewards(world, [[-3, 2], [1, 1]], name="M2"))
    return build


def _line_two_goals() -> tuple[World, Task, Task]:
    """One agent on cells 0..3, goals at both ends entered by moving onto them (a mastery demo)."""
    cells = (0, 1, 2, 3)

    def step(state, action):
        (cell,), (move,) = state, action
        if cell in (0, 3):
            return (cell,), (0,)
        nxt = cell - 1 if move == "LEFT" else cell + 1
        return (nxt,), (-1,)

    world = build_world(name="line(4, goals at both ends)", local_states=[cells], actions=[("LEFT", "RIGHT")],
                        goals=[(0, 3)], step=step)
    return world, Task.from_rewards(world, [[0, 0]], name="M1"), Task.from_rewards(world, [[4, -4]], name="M2")


def self_loop_world() -> World:
    """The 9-state world the search shrinks Lemmas 5/6 and the penalty-from-M1 variant of Theorem 5 to.

    Two agents with local states {0, 1, 2} and goals {1, 2}; actions 'home' and 'alt1'.  From (0, 0),
    (alt1, alt1) is a self-loop and the other three joint actions terminate both agents at once; every
    live agent earns -1 a step.  A stationary proper policy reaches any other state in one step (D = 1).
    """
    rows = {
        (0, 0): [(2, 2), (2, 1), (1, 2), (0, 0)],
        (0, 1): [(2, 1), (2, 1), (0, 1), (0, 1)],
        (0, 2): [(2, 2), (2, 2), (1, 2), (1, 2)],
        (1, 0): [(1, 2), (1, 0), (1, 2), (1, 0)],
        (2, 0): [(2, 2), (2, 1), (2, 2), (2, 1)],
    }
    states = [(x, y) for x in range(3) for y in range(3)]
    index = {s: k for k, s in enumerate(states)}
    next_state = [[index[t] for t in rows.get(s, [s] * 4)] for s in states]
    reward = [[[0 if s[i] in (1, 2) else -1 for i in range(2)] for _ in range(4)] for s in states]
    return World.from_tables(
        name="self-loop(2 agents x 3 states)", local_states=[[0, 1, 2]] * 2, actions=[["home", "alt1"]] * 2,
        goals=[[1, 2]] * 2, joint_states=states, next_state=next_state, background_reward=reward,
    )


def _tie() -> tuple[World, Task, Task]:
    """One agent, 0 --home--> goal 1 (goal 2 is never entered): the tie of Theorem 5's strict separation."""
    world = World.from_tables(
        name="tie(1 agent, goals 1 and 2)", local_states=[[0, 1, 2]], actions=[["home"]], goals=[[1, 2]],
        joint_states=[[0], [1], [2]], next_state=[[1], [1], [2]], background_reward=[[[-1]], [[0]], [[0]]],
    )
    return (world, Task.from_rewards(world, [[0, -1]], name="M1"),
            Task.from_rewards(world, [[-1, 0]], name="M2"))


def _self_loop() -> tuple[World, Task, Task]:
    world = self_loop_world()
    return (world, Task.from_rewards(world, [[0, 0], [0, -1]], name="M1"),
            Task.from_rewards(world, [[0, 0], [0, 1000]], name="M2"))


def _pinned(file_name: str) -> Callable[[], tuple[World, Task, Task]]:
    """A counterexample found by the search (seed 0), saved as a world file under ``instances/pinned/``."""

    def build():
        from importlib import resources

        from ..files.world_file import load_world

        with resources.as_file(resources.files(__package__) / "pinned" / file_name) as path:
            world, tasks = load_world(path)
        return world, tasks[0], tasks[1]

    return build


@cache
def _policy(name: str):
    """A policy pinned beside a world as ``pinned/<name>.case.json`` (key "policy"), or None."""
    import json
    from importlib import resources

    import numpy as np

    resource = resources.files(__package__) / "pinned" / f"{name}.case.json"
    if not resource.is_file():
        return None
    return np.array(json.loads(resource.read_text())["policy"], dtype=np.int64)


NAMED: tuple[NamedInstance, ...] = (
    NamedInstance("ring-2x3", "Figure 1's ring world: 2 agents on separate 3-cell rings", _ring_two),
    NamedInstance("ring-shared-2x4", "2 agents sharing one 4-cell ring, both with goals {0, 2}", _ring_shared,
                  kinds=("general", "homogeneous", "homogeneous-policy")),
    NamedInstance("grid-3x2", "Section 4's grid world, 3x2, 2 agents, goals (0,0), (2,1)", _grid_small,
                  kinds=("general", "homogeneous", "homogeneous-policy")),
    NamedInstance("grid-3x2-wide-range", "grid-3x2 with M2's goal rewards 10,000 times larger", _grid_wide_range,
                  kinds=("different-ranges",)),
    NamedInstance("random-2x3-seed0", "random coupled world, 2 agents x 3 local states, seed 0", _random(0)),
    NamedInstance("random-2x3-seed1", "random coupled world, 2 agents x 3 local states, seed 1", _random(1)),
    NamedInstance("line-two-goals", "1 agent on a 4-cell line with goals at both ends", _line_two_goals),
    NamedInstance("self-loop-2x3", "pinned counterexample: 2 agents x 3 states with a self-loop (D = 1)",
                  _self_loop, kinds=("general", "different-ranges")),
    NamedInstance("one-step", "pinned counterexample (search, seed 0): 1 agent, state 0 enters goal 1",
                  _pinned("thm-5-main.world.json")),
    NamedInstance("shared-goal-2x3", "pinned counterexample (search, seed 0): 2 homogeneous agents x 3 states, "
                  "goal 1 holds one agent", _pinned("thm-3-individual.world.json")),
    NamedInstance("one-action-2x3", "pinned counterexample (search, seed 0): 2 homogeneous agents, one action",
                  _pinned("sec-3.3.2-retrieval.world.json"), kinds=("homogeneous",)),
    NamedInstance("two-states-2x2", "pinned counterexample (search, seed 0): 2 homogeneous agents x 2 states",
                  _pinned("sec-3.3.2-homogeneity.world.json"), kinds=("homogeneous",)),
    NamedInstance("thm-7-any-policy", "pinned counterexample (search, seed 0): 2 homogeneous agents x 3 states "
                  "with an asymmetric joint world policy", _pinned("thm-7-any-policy.world.json"),
                  kinds=("homogeneous-policy",)),
    NamedInstance("tie-1x3", "pinned counterexample (thorough search): 1 agent, 3 states, a never-entered goal",
                  _tie),
    NamedInstance("separation-individual-3x3", "pinned counterexample (search, seed 1): 3 homogeneous agents x 3 "
                  "states sharing a soft-exclusive goal", _pinned("separation-individual-3x3.world.json"),
                  kinds=("general",)),
)


def _ring_three() -> tuple[World, Task, Task]:
    world = ring_world(n_agents=3, ring_size=3, goals=((0, 2),) * 3)
    return (world, Task.from_rewards(world, [[5, -5]] * 3, name="M1"),
            Task.from_rewards(world, [[-5, 5]] * 3, name="M2"))


def _grid_three(goals) -> Callable[[], tuple[World, Task, Task]]:
    def build():
        world = grid_world(width=3, height=2, goals=goals, n_agents=3)
        k = len(goals)
        return (world, grid_task(world, [True] + [False] * (k - 1), name="M1"),
                grid_task(world, [False] + [True] * (k - 1), name="M2"))
    return build


#: Three-agent instances, where Section 3.3.2's counts and Theorem 7's permutations say the most
#: (permutations that are not involutions, ``|G^j| P n`` differing from the multiset count).  They are
#: not in :data:`NAMED` (the tests' loops over named instances stay fast); ``golemm-verify check --thorough``
#: runs them for every claim after the others (:func:`named_checked`), the quick check for the claims where
#: three agents matter those marked ``quick`` (the grids' exact checks take minutes; their counts are quick),
#: and the reports list them; ``tests/test_named_three_agents.py`` checks them too.
NAMED_THREE_AGENT: tuple[NamedInstance, ...] = (
    NamedInstance("ring-3x3", "3 agents on separate 3-cell rings, all with goals {0, 2} (125 joint states)",
                  _ring_three, kinds=("general", "homogeneous", "homogeneous-policy")),
    NamedInstance("grid-3x2-3-agents", "Section 4's grid world, 3x2, 3 agents, goals (0,0), (1,0), (2,0)",
                  _grid_three([(0, 0), (1, 0), (2, 0)]), kinds=("general", "homogeneous"), quick=False),
    NamedInstance("grid-3x2-3-agents-4-goals", "Section 4's grid world, 3x2, 3 agents, goals at the four corners",
                  _grid_three([(0, 0), (2, 0), (0, 1), (2, 1)]), kinds=("general", "homogeneous"), quick=False),
)


@cache
def _built(name: str) -> tuple[World, Task, Task]:
    for inst in NAMED + NAMED_THREE_AGENT:
        if inst.name == name:
            return inst.build()
    raise KeyError(name)


def named_for(kind: str) -> tuple[NamedInstance, ...]:
    """Named instances serving a claim instance kind; ``"policy"`` claims run on the general ones."""
    served = "general" if kind == "policy" else kind
    return tuple(inst for inst in NAMED if served in inst.kinds)


def named_checked(kind: str, *, thorough: bool, three_agents: bool = False) -> tuple[NamedInstance, ...]:
    """Named instances ``golemm-verify check`` runs a claim of instance kind ``kind`` on: those of
    :func:`named_for`, then (``thorough``, or ``three_agents``: a claim where three agents matter) the
    three-agent instances of :data:`NAMED_THREE_AGENT` serving it."""
    served = "general" if kind == "policy" else kind
    with_three = thorough or three_agents
    three = tuple(inst for inst in NAMED_THREE_AGENT if served in inst.kinds) if with_three else ()
    return named_for(kind) + three
