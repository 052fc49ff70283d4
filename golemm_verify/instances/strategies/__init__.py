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
"""

from .builders import grid_worlds, ring_worlds
from .profiles import register_profiles
from .properties import (
    has_blocked_goal,
    has_jointly_unreachable_goal,
    has_partially_terminated_state,
    has_simultaneous_termination,
    is_coupled,
    is_permutation_equivariant,
    is_restricted,
)
from .random_tasks import Instance, instances, task_pairs, tasks
from .random_worlds import STEP_REWARDS, worlds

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

