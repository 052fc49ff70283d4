"""The learning layer's safe defaults and the authors' settings (docs/reproduction.md)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from golemm_verify.diameter import default_penalty
from golemm_verify.learning import LearningConfig, Simulator, init_cql, init_gol, init_iql
from golemm_verify.learning.learners import optimal_value_floor
from golemm_verify.solve import solve_task, solve_wvf
from golemm_verify.strategies import grid_worlds, instances, ring_worlds, tasks


def _live_min(q, world):
    """Least optimal value over states where some agent is live (all-terminated states have no value)."""
    live = ~world.all_terminated
    return min(q[s].min() for s in np.flatnonzero(live))


@settings(max_examples=60, deadline=None)
@given(inst=instances(max_agents=2))
def test_pessimistic_floor_is_below_every_optimal_value(inst):
    """``optimal_value_floor`` < every exact ``Q*_M`` and ``Q-bar*_M`` (state-count penalty, the sound one)."""
    world, task = inst.world, inst.task
    penalty = default_penalty(world, task, inst.other_task, bounds=inst.bounds)
    sim = Simulator.build(world, task, penalty)
    q_task = solve_task(world, task, arithmetic="exact").q
    q_wvf = solve_wvf(world, task, penalty, arithmetic="exact").q
    assert optimal_value_floor(sim, extended=False) < _live_min(q_task, world)
    assert optimal_value_floor(sim, extended=True) < _live_min(q_wvf, world)


def test_default_config_starts_every_learner_at_the_floor():
    from golemm_verify.worlds import grid_task, grid_world

    world = grid_world(width=3, height=2, goals=[(0, 0), (2, 1)])
    task = grid_task(world, 3)
    penalty = default_penalty(world, task, reading="diameter")
    sim = Simulator.build(world, task, penalty)
    assert LearningConfig().q_init == "pessimistic"
    gol = init_gol(sim, seed=0)
    assert np.all(gol.q == optimal_value_floor(sim, extended=True))
    cql = init_cql(Simulator.build(world, task), seed=0)
    iql = init_iql(Simulator.build(world, task), seed=0)
    floor = optimal_value_floor(Simulator.build(world, task), extended=False)
    assert np.all(cql.q == floor) and np.all(iql.q == floor)
    assert np.all(init_gol(sim, LearningConfig(q_init=0), seed=0).q == 0)


@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_pessimistic_floor_is_below_every_optimal_value_on_rings_and_grids(data):
    """Long optimal paths (rings, grids with step costs): the floor must count every step, not just one."""
    world = data.draw(st.one_of(ring_worlds(max_ring_size=4), grid_worlds()))
    task = data.draw(tasks(world, reward_range=(-2, 2)))
    penalty = default_penalty(world, task)
    sim = Simulator.build(world, task, penalty)
    assert optimal_value_floor(sim, extended=False) < _live_min(solve_task(world, task).q, world)
    assert optimal_value_floor(sim, extended=True) < _live_min(solve_wvf(world, task, penalty).q, world)
