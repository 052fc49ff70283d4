"""core/symmetry.py: one implementation of a permutation's index maps (Theorem 7), used by the claims,
the learner's storage and the strategies (issue 17).  Expected values are read off the joint tuples."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings

from golemm_verify.core.symmetry import (
    action_map,
    all_permutations,
    goal_map,
    inverse_permutation,
    permutation_tables,
    state_map,
)
from golemm_verify.instances import strategies as gs
from golemm_verify.learning.storage import agent_permutation_maps

FEW = settings(max_examples=15, deadline=None, database=None, derandomize=True,
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@FEW
@given(gs.worlds(min_agents=3, max_agents=3, max_local_states=2, homogeneous=True))
def test_index_maps_move_agent_i_to_position_sigma_i(world):
    """``(sigma s)^{sigma(i)} = s^i`` for states, actions and goals; the claims' tables are these maps."""
    tables = permutation_tables(world)
    assert tables is not None and list(tables) == all_permutations(3)
    for sigma, (ps, pa, pg) in tables.items():
        assert np.array_equal(ps, state_map(world, sigma)) and np.array_equal(pa, action_map(world, sigma))
        assert np.array_equal(pg, goal_map(world, sigma))
        for i in range(3):
            assert (world.joint_states[ps][:, sigma[i]] == world.joint_states[:, i]).all()
            assert (world.joint_actions[pa][:, sigma[i]] == world.joint_actions[:, i]).all()
            assert (world.joint_goals[pg][:, sigma[i]] == world.joint_goals[:, i]).all()


@FEW
@given(gs.worlds(min_agents=3, max_agents=3, max_local_states=2, homogeneous=True))
def test_storage_relabelling_takes_agent_sigma_i_to_position_i(world):
    """The learner's ``tau``: agent ``i`` takes agent ``sigma[i]``'s local state and action (``sigma^-1``)."""
    for sigma, (ps, pa) in agent_permutation_maps(world).items():
        assert np.array_equal(ps, state_map(world, inverse_permutation(sigma)))
        for i in range(3):
            assert (world.joint_states[ps][:, i] == world.joint_states[:, sigma[i]]).all()
            assert (world.joint_actions[pa][:, i] == world.joint_actions[:, sigma[i]]).all()


def test_inverse_permutation_undoes_a_cycle():
    for sigma in all_permutations(3):
        tau = inverse_permutation(sigma)
        assert tuple(sigma[t] for t in tau) == (0, 1, 2)
