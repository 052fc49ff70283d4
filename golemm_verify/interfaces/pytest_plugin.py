"""pytest plugin (entry point ``pytest11``): fixtures with the paper's worlds for other projects' tests.

* ``golemm_instance``: a factory, ``golemm_instance("grid-3x2")`` gives the named
  claim instance as a :class:`~golemm_verify.interfaces.export.SpecifiedWorld`
  (``.world``, ``.tasks`` = [M1, M2], ``.penalty()``);
* ``golemm_ring``: Figure 1's ring world (named instance ``ring-2x3``);
* ``golemm_grid``: Section 4's grid world, 3x2 with two agents (``grid-3x2``).

Use them with :mod:`golemm_verify.interfaces.testing`::

    def test_my_learner(golemm_grid):
        q = my_learner(golemm_grid.world, golemm_grid.tasks[0])
        assert_matches_oracle(golemm_grid.world, q, task=golemm_grid.tasks[0], atol=1e-6)

A failing assertion raises :class:`~golemm_verify.interfaces.testing.OracleMismatch`, an
``AssertionError`` whose ``.judgement`` is the full judgement; ``raise_on_failure=False`` returns
it instead (as :func:`golemm_verify.interfaces.compare.judge` always does).
"""

from __future__ import annotations

from functools import cache

import pytest


@cache
def _named(name: str):
    from .export import named_world

    return named_world(name)


@pytest.fixture
def golemm_instance():
    """Factory fixture: ``golemm_instance(name)`` -> the named claim instance (world, tasks M1 and M2)."""
    return _named


@pytest.fixture
def golemm_ring():
    """Figure 1's ring world, 2 agents on separate 3-cell rings, with tasks M1 and M2."""
    return _named("ring-2x3")


@pytest.fixture
def golemm_grid():
    """Section 4's grid world, 3x2, 2 agents, goals (0, 0) and (2, 1), with tasks M1 and M2."""
    return _named("grid-3x2")
