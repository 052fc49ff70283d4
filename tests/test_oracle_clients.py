"""Issue 14: the oracle as a third-party learner meets it (test kit, goal subsets, error breakdowns,
penalties, ecosystem conformance, conventions, single-agent users)."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from fractions import Fraction

import numpy as np
import pytest

from golemm_verify import Task
from golemm_verify.solve import solve_task
from golemm_verify.testing import assert_policy_optimal
from golemm_verify.worlds import grid_task, grid_world


def small_grid():
    world = grid_world(width=3, height=2, goals=[(0, 0), (2, 1)], n_agents=1)
    return world, grid_task(world, 0b11, name="both")


# ---------------------------------------------------------------------- point 1
def test_a_policy_losing_a_fractional_return_fails_with_an_assertion_error():
    world, task = small_grid()
    exact = solve_task(world, task)
    policy = exact.q.argmax(axis=1).astype(np.int64)
    start = world.state_index([(1, 0, False)])
    policy[start] = world.action_index(["E"])  # (1,0) -> (2,0) -> (2,1): two steps of -1/100 more than W
    with pytest.raises(AssertionError, match=re.escape("lost 1/100")):
        assert_policy_optimal(world, policy, task=task)
