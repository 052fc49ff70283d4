"""The named instances (:mod:`golemm_verify.instances.named`) as the claims' evidence."""

from __future__ import annotations

from functools import cache

from ..instances.named import (  # noqa: F401  (re-exported: the catalogue's names as they were documented here)
    NAMED,
    NAMED_THREE_AGENT,
    NamedInstance,
    _built,
    _policy,
    named_checked,
    named_for,
    self_loop_world,
)
from .base import Context


def named_context(inst: NamedInstance, kind: str = "general", arithmetic: str = "exact") -> Context:
    """The instance's evidence for claims of instance kind ``kind``; one shared (lazily filled) Context per
    name, kind and arithmetic.  ``different-ranges`` claims take their reward bounds from the task alone."""
    return _context(inst.name, kind, arithmetic)


@cache
def _context(name: str, kind: str, arithmetic: str) -> Context:
    world, task, other = _built(name)
    bounds_from = "task" if kind == "different-ranges" else "both"
    ctx = Context(world, task, other, bounds_from=bounds_from, arithmetic=arithmetic)
    policy = _policy(name)
    return ctx if policy is None else ctx.with_override(policy=policy)
