"""Built-in worlds and the named claim instances as world files (``golemm-verify export``).

A *world spec* names a world the way ``golemm-verify export`` and
``golemm-verify compare`` take it:

* ``named:NAME``: a named instance of the claim checks
  (:data:`golemm_verify.instances.named.NAMED`), with its two tasks ``M1`` and ``M2``;
* ``ring``, ``grid`` or ``random``: a builder of :mod:`golemm_verify.core.worlds`
  with its parameters (``ring_world(n_agents=..., ...)``) and tasks given by
  terminal rewards (default: the task ``golemm-verify solve`` uses);
* anything else: the path of a world file.

An exported file carries the reward bounds ``[R_min, R_max]`` over the world
and *all* its tasks, so that every reader (``golemm-verify solve
--world-file``, ``compare``, another implementation) derives the same penalty
``R~_min = n((R_min - R_max) D + R_min)`` of Definition 1 (``D`` = number of
live joint states by default).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

from ..core.diameter import STATE_COUNT, default_penalty
from ..core.errors import GolemmError
from ..core.world import RewardBounds, Task, World
from ..files.world_file import read_world_file, save_world

BUILDERS = ("ring", "grid", "random")
NAMED_PREFIX = "named:"


class WorldSpecError(GolemmError):
    """A world spec names no world, or gives parameters that do not fit its builder."""


@dataclass(frozen=True, eq=False)
class SpecifiedWorld:
    """A world, its tasks (the first is the learnt one, ``M1``) and the reward bounds every task respects."""

    world: World
    tasks: list[Task]
    bounds: RewardBounds | None
    source: str

    def penalty(self, reading: str = STATE_COUNT) -> Fraction:
        """Definition 1's penalty at the bound over the world and every task (reading ``reading`` of ``D``)."""
        return default_penalty(self.world, *self.tasks, reading=reading, bounds=self.bounds)

    def task(self, name: str | None) -> Task:
        """The task called ``name`` (default: the first)."""
        if not self.tasks:
            raise WorldSpecError(f"{self.source} has no task; give terminal rewards (--task-rewards)")
        if name is None:
            return self.tasks[0]
        for t in self.tasks:
            if t.name == name:
                return t
        names = ", ".join(repr(t.name) for t in self.tasks)
        raise WorldSpecError(f"{self.source} has no task named {name!r} (tasks: {names})")


def named_instances() -> tuple[str, ...]:
    from ..instances.named import NAMED

    return tuple(inst.name for inst in NAMED)


def named_world(name: str) -> SpecifiedWorld:
    """The named claim instance ``name``: its world with the tasks ``M1`` and ``M2``."""
    from ..instances.named import NAMED

    found = [inst for inst in NAMED if inst.name == name]
    if not found:
        raise WorldSpecError(f"no named instance {name!r}; the named instances are {', '.join(named_instances())}")
    world, task, other = found[0].build()
    tasks = [task, other]
    return SpecifiedWorld(world, tasks, RewardBounds.of(world, *tasks), f"{NAMED_PREFIX}{name}")


def builtin_world(kind: str, params: dict, task_rewards: Sequence = (),
                  desirable: Sequence[int] = ()) -> SpecifiedWorld:
    """``ring_world`` / ``grid_world`` / ``random_world`` with ``params`` and the given tasks.

    ``task_rewards`` holds one per-agent (or, for agents sharing their goals,
    flat) list of terminal rewards per task; ``desirable`` (grid only) one
    bitmask per Section 4 task.  With neither, the task of ``golemm-verify solve``:
    every goal desirable (grid), every terminal reward 1 (ring), or rewards
    ``1, -1, ...`` per agent (random).
    """
    from ..core.worlds import grid_task, grid_world, random_world, ring_world

    builders = {"ring": ring_world, "grid": grid_world, "random": random_world}
    if kind not in builders:
        raise WorldSpecError(f"unknown builder {kind!r}; one of {', '.join(BUILDERS)}")
    try:
        world = builders[kind](**params)
    except TypeError as exc:
        raise WorldSpecError(f"{kind}: {exc}") from None
    if desirable and kind != "grid":
        raise WorldSpecError("--desirable applies to the grid world (Section 4's tasks)")
    tasks = [Task.from_rewards(world, rows, name=f"M{k + 1}") for k, rows in enumerate(task_rewards)]
    tasks += [grid_task(world, mask, name=f"M{len(tasks) + k + 1}") for k, mask in enumerate(desirable)]
    if not tasks:
        if kind == "grid":
            tasks = [grid_task(world, (1 << len(world.goals[0])) - 1, name="M1")]
        elif kind == "ring":
            tasks = [Task.from_rewards(world, [[1] * len(g) for g in world.goals], name="M1")]
        else:
            rows = [[(-1) ** k for k in range(len(g))] for g in world.goals]
            tasks = [Task.from_rewards(world, rows, name="M1")]
    return SpecifiedWorld(world, tasks, RewardBounds.of(world, *tasks), f"{kind} world {world.name}")


def world_from_spec(spec: str, params: dict | None = None, task_rewards: Sequence = (),
                    desirable: Sequence[int] = ()) -> SpecifiedWorld:
    """The world a spec names (see the module docstring)."""
    params = params or {}
    if spec.startswith(NAMED_PREFIX) or spec not in BUILDERS:
        given = sorted(params) + (["task rewards"] if task_rewards else []) + (["desirable"] if desirable else [])
        if given:
            raise WorldSpecError(f"{', '.join(given)} only apply to the builders {', '.join(BUILDERS)}, "
                                 f"not to {spec!r}")
    if spec.startswith(NAMED_PREFIX):
        return named_world(spec[len(NAMED_PREFIX):])
    if spec in BUILDERS:
        return builtin_world(spec, params, task_rewards, desirable)
    wf = read_world_file(spec)
    return SpecifiedWorld(wf.world, list(wf.tasks), wf.bounds, str(spec))


def export_world(path, specified: SpecifiedWorld, *, overwrite: bool = False) -> Path:
    """Write the world, its tasks and their reward bounds as a world file (atomic, never silently overwritten)."""
    return save_world(path, specified.world, specified.tasks, bounds=specified.bounds, overwrite=overwrite)
