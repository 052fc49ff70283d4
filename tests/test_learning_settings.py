"""The learning layer's safe defaults and the authors' settings (docs/reproduction.md)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from golemm_verify.core.diameter import default_penalty
from golemm_verify.core.solve import solve_task, solve_wvf
from golemm_verify.instances.strategies import grid_worlds, instances, ring_worlds, tasks
from golemm_verify.learning import LearningConfig, Simulator, init_cql, init_gol, init_iql
from golemm_verify.learning.learners import optimal_value_floor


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
    from golemm_verify.core.worlds import grid_task, grid_world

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


# ---------------------------------------------------------------------- the authors' settings
import pytest  # noqa: E402

from golemm_verify.core.worlds import grid_task, grid_world  # noqa: E402
from golemm_verify.learning import Oracle, evaluation_starts, greedy_optimal, train  # noqa: E402
from golemm_verify.learning.evaluation import (  # noqa: E402
    authors_greedy_optimal,
    criterion_optimal,
    goals_reachable_from,
)
from golemm_verify.learning.learners import seed_state  # noqa: E402
from golemm_verify.learning.storage import joint_goal_set, storage_plan, update_slots  # noqa: E402
from golemm_verify.learning.validation import goal_subset_covers_reachable, inferred_optimal  # noqa: E402

FAST = LearningConfig(alpha=1.0, epsilon=1.0, q_init=-1e4)


@pytest.fixture(scope="module")
def grid3():
    world = grid_world(width=3, height=2, goals=[(0, 0), (2, 1), (1, 0)])
    task = grid_task(world, 0b111)
    tasks = [grid_task(world, m) for m in range(8)]
    penalty = default_penalty(world, *tasks, reading="diameter")
    return world, task, tasks, penalty


def test_distinct_cells_keeps_the_ordered_pairs_of_different_goals(grid3):
    world = grid3[0]
    keep = joint_goal_set(world, "distinct-cells")
    k = len(world.goals[0])
    assert keep.sum() == k * (k - 1)  # ordered pairs of two different cells
    assert all((a != b) == bool(keep[g]) for g, (a, b) in enumerate(world.joint_goals))
    assert joint_goal_set(world, "product").all()


@pytest.mark.parametrize("termination,homogeneity", [(False, False), (True, False), (True, True)])
def test_update_slots_point_at_the_same_stored_entry(grid3, termination, homogeneity):
    world = grid3[0]
    plan = storage_plan(world, termination=termination, homogeneity=homogeneity)
    slots = update_slots(plan)
    s, g = np.nonzero(slots >= 0)
    rep = plan.update_goals[slots[s, g]]
    assert np.array_equal(plan.row[s, rep], plan.row[s, g]) and np.array_equal(plan.perm[s, rep], plan.perm[s, g])
    assert (slots[world.all_terminated] == -1).all() and (slots[~world.all_terminated] >= 0).all()


def _never_updated_outside(state, keep):
    """With no symmetry every (s, g) has its own row: goals outside ``keep`` must never have been updated."""
    visits = state.dense_visits()
    return int(visits[:, ~keep].sum()) == 0 and int(visits[:, keep].sum()) > 0


def test_distinct_cells_learns_only_its_joint_goals(grid3):
    world, task, _, penalty = grid3
    sim = Simulator.build(world, task, penalty)
    state = train(init_gol(sim, FAST, seed=0, termination=False, homogeneity=False, joint_goals="distinct-cells"),
                  20_000)
    assert _never_updated_outside(state, joint_goal_set(world, "distinct-cells"))


def test_growing_library_starts_empty_and_only_learns_found_goals(grid3):
    world, task, _, penalty = grid3
    sim = Simulator.build(world, task, penalty)
    state = init_gol(sim, FAST, seed=0, termination=False, homogeneity=False, library="growing")
    assert state.library.goals().size == 0
    train(state, 1)
    for steps in (50, 500, 20_000):
        train(state, steps)
        found = state.library.found
        expected = found[0][world.joint_goals[:, 0]] & found[1][world.joint_goals[:, 1]]
        assert set(state.library.goals().tolist()) == set(np.flatnonzero(expected).tolist())
        if expected.any() and not expected.all():
            assert _never_updated_outside(state, expected)
    assert found.all() and state.library.goals().size == world.n_joint_goals


def test_growing_library_converges_to_the_exact_wvf(grid3):
    world, task, _, penalty = grid3
    sim = Simulator.build(world, task, penalty)
    oracle = Oracle.build(world, task, penalty)
    starts = evaluation_starts(world)
    for joint_goals in ("product", "distinct-cells"):
        state = train(init_gol(sim, FAST, seed=2, library="growing", joint_goals=joint_goals), 300_000)
        assert criterion_optimal(state, oracle, starts, "all-goals").all()


def test_inference_over_distinct_cells_is_exact_and_covers_reachable(grid3):
    """From the exact WVF, inference over the distinct-cell subset is optimal for every task, as the check says."""
    from golemm_verify.learning.experiments import exact_table

    world, task, tasks, penalty = grid3
    oracle = Oracle.build(world, task, penalty)
    keep = joint_goal_set(world, "distinct-cells")
    assert goal_subset_covers_reachable(world, keep)
    starts = evaluation_starts(world)
    table = exact_table(world, oracle.wvf, keep)
    assert all(inferred_optimal(table, world, task, t, starts)[0].all() for t in tasks)
    one = np.zeros_like(keep)
    one[np.flatnonzero(keep)[0]] = True  # a single joint goal: others are reachable and nothing covers them
    assert not goal_subset_covers_reachable(world, one)
    assert not all(inferred_optimal(exact_table(world, oracle.wvf, one), world, task, t, starts)[0].all()
                   for t in tasks)


def test_authors_evaluation_passes_a_converged_table_and_fails_a_fresh_one(grid3):
    world, task, _, penalty = grid3
    sim = Simulator.build(world, task, penalty)
    oracle = Oracle.build(world, task, penalty)
    starts = evaluation_starts(world)
    fresh = init_gol(sim, FAST, seed=1)
    converged = train(init_gol(sim, FAST, seed=1), 300_000)
    assert greedy_optimal(converged, oracle, starts).all()
    rng = seed_state(5)
    # the authors sum task rewards (no penalty), so only reachable joint goals can pass, as they judge
    reachable = goals_reachable_from(world, starts)
    assert authors_greedy_optimal(converged, oracle, starts, rng)[reachable].all()
    assert not authors_greedy_optimal(converged, oracle, starts, rng)[~reachable].any()
    assert not authors_greedy_optimal(fresh, oracle, starts, rng)[reachable].all()
    cql_oracle = Oracle.build(world, task)
    cql = train(init_cql(Simulator.build(world, task), FAST, seed=1), 100_000)
    assert authors_greedy_optimal(cql, cql_oracle, starts, rng).all()
    assert not authors_greedy_optimal(init_cql(Simulator.build(world, task), FAST, seed=1), cql_oracle, starts,
                                      rng).all()


@pytest.mark.parametrize("changes", [
    {"joint_goals": "distinct-cells"}, {"library": "growing"}, {"evaluation": "authors"}, {"penalty": -100.0},
])
def test_experiment_settings_run_and_say_so_in_the_record(changes):
    from golemm_verify.learning import experiments as E

    s = E.settings("fig4", width=3, height=2, goal_counts=(2,), runs=1, algorithms=("both",), max_steps=200_000,
                   eval_every=2_000, **changes)
    job = E.jobs(s)[0]
    record = E.run_job(job)
    assert record["converged"]
    if "joint_goals" in changes:
        assert record["goal_subset_covers_reachable"] is True
    if "library" in changes:
        assert record["library_goals_at_end"] == 4
    if "evaluation" in changes:
        assert len(record["per_start_success"]) == s.eval_starts and record["exact_optimal_at_stop"] in (True, False)
    if "penalty" in changes:
        assert record["penalty"] == "-100" and "exact_inference_ok" in record
