"""Learners (golemm_verify.learning): convergence to the exact tables, symmetry counts, planted bugs, bad input.

Expected values come from the exact oracle or from hand counts, never from a learner's own output.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from golemm_verify import Task
from golemm_verify.core.diameter import default_penalty
from golemm_verify.core.errors import NotHomogeneousError, WorldTooLargeError
from golemm_verify.core.solve import solve_task, solve_wvf
from golemm_verify.core.worlds import grid_task, grid_world, ring_world
from golemm_verify.interfaces.testing import assert_matches_oracle
from golemm_verify.learning import (
    LearningConfig,
    LearningConfigError,
    Oracle,
    Simulator,
    evaluation_starts,
    greedy_optimal,
    init_cql,
    init_gol,
    init_iql,
    learn_until_optimal,
    predicted_value_count,
    storage_plan,
    train,
    validate,
    zero_shot_q,
)
from golemm_verify.learning.evaluation import task_q_optimal
from golemm_verify.learning.experiments import exact_table
from golemm_verify.learning.simulator import check_table_budget
from golemm_verify.learning.validation import inferred_optimal

#: Uniform exploration from values below every optimum: asynchronous value iteration from below, which
#: reaches the exact fixed point (zero initial values approach the unreachable joint goals' penalties from
#: above, one step cost per backup, far more slowly).
PESSIMISTIC = LearningConfig(alpha=1.0, epsilon=1.0, q_init=-1e4)


@pytest.fixture(scope="module")
def small_grid():
    """2 agents on a 3x2 grid with 2 goals: every task, the diameter-reading penalty, exact oracle."""
    world = grid_world(width=3, height=2, goals=[(0, 0), (2, 1)])
    tasks = [grid_task(world, m) for m in range(4)]
    penalty = default_penalty(world, *tasks, reading="diameter")
    return world, tasks, penalty


def _converged_gol(world, task, penalty, *, termination=True, homogeneity=True, steps=400_000, seed=3):
    sim = Simulator.build(world, task, penalty)
    state = init_gol(sim, PESSIMISTIC, seed=seed, termination=termination,
                     homogeneity=homogeneity)
    return train(state, steps)


# ---------------------------------------------------------------------- convergence to the exact WVF
@pytest.mark.parametrize("termination,homogeneity", [(False, False), (True, False), (False, True), (True, True)])
def test_gol_converges_to_the_exact_wvf(small_grid, termination, homogeneity):
    world, tasks, penalty = small_grid
    task = tasks[1]
    state = _converged_gol(world, task, penalty, termination=termination, homogeneity=homogeneity)
    exact = solve_wvf(world, task, penalty)
    np.testing.assert_allclose(state.dense(), exact.q_float, rtol=0, atol=1e-9)
    # the project's own test kit judges it too (float tolerance: learned tables are float64)
    assert_matches_oracle(world, state.dense(), task=task, penalty=penalty, atol=1e-9)
    oracle = Oracle.build(world, task, penalty)
    starts = evaluation_starts(world)
    assert greedy_optimal(state, oracle, starts).all()  # exact returns, every start and joint goal


def test_gol_on_a_heterogeneous_ring_converges_without_homogeneity():
    world = ring_world(n_agents=2, ring_size=3, goals=((0, 2), (1,)))
    task = Task.from_rewards(world, [[1, 3], [2]])
    penalty = default_penalty(world, task, reading="diameter")
    with pytest.raises(NotHomogeneousError, match="Theorem 7"):
        init_gol(Simulator.build(world, task, penalty), seed=0, homogeneity=True)
    state = _converged_gol(world, task, penalty, homogeneity=False, steps=200_000)
    np.testing.assert_allclose(state.dense(), solve_wvf(world, task, penalty).q_float, atol=1e-9)


def test_cql_converges_to_q_star(small_grid):
    world, tasks, _ = small_grid
    task = tasks[2]
    state = train(init_cql(Simulator.build(world, task), PESSIMISTIC, seed=1), 300_000)
    np.testing.assert_allclose(state.dense(), solve_task(world, task).q_float, atol=1e-9)


def test_iql_greedy_policy_is_judged_by_exact_returns(small_grid):
    world, tasks, _ = small_grid
    task = tasks[3]
    oracle = Oracle.build(world, task)
    starts = evaluation_starts(world)
    state = init_iql(Simulator.build(world, task), seed=0)
    curve = learn_until_optimal(state, oracle, max_steps=200_000, eval_every=10_000, starts=starts,
                                stop_at_optimal=False)
    ok = greedy_optimal(state, oracle, starts)
    assert curve.fraction_optimal[-1] == ok.mean()
    v = validate(state, oracle, starts)
    assert v.errors[0].kind == "all" and v.errors[0].count == int((~world.all_terminated).sum()) * world.n_actions


# ---------------------------------------------------------------------- zero-shot inference (Theorem 5)
def test_zero_shot_from_the_exact_wvf_is_optimal_for_every_task(small_grid):
    world, tasks, penalty = small_grid
    learned_task = tasks[1]
    wvf = solve_wvf(world, learned_task, penalty)
    table = exact_table(world, wvf)
    starts = evaluation_starts(world)
    for task in tasks:
        exact_q = solve_task(world, task).q
        assert (zero_shot_q(world, wvf.q, learned_task, task) == exact_q).all()  # exact Fractions
        ok, _ = inferred_optimal(table, world, learned_task, task, starts)
        assert ok.all()


def test_printed_sign_of_theorem_5_is_caught():
    """Planted bug: the shift with the printed (inverted) sign; the judge finds the inferred policy not optimal.

    On the README's ring instance (Figure 1) the proof form infers ``M2`` optimally and the inverted sign does not.
    """
    world = ring_world(n_agents=2, ring_size=4, goals=((0, 2), (1,)))
    m1, m2 = Task.from_rewards(world, [[1, 3], [2]]), Task.from_rewards(world, [[5, -5], [2]])
    wvf = solve_wvf(world, m1, default_penalty(world, m1, m2))
    starts = evaluation_starts(world)
    oracle = Oracle.build(world, m2)
    assert task_q_optimal(oracle, zero_shot_q(world, wvf.q_float, m1, m2), starts).all()
    inverted = zero_shot_q(world, wvf.q_float, m2, m1)  # M1 and M2 swapped: the shift negated
    assert not task_q_optimal(oracle, inverted, starts).all()


def test_zero_shot_report_names_the_learned_entry(small_grid):
    """An under-trained WVF: every failure is traced to an entry whose learned value beats the optimal action's."""
    world, tasks, penalty = small_grid
    sim = Simulator.build(world, tasks[3], penalty)
    state = train(init_gol(sim, seed=0), 3_000)
    oracle = Oracle.build(world, tasks[3], penalty)
    v = validate(state, oracle, evaluation_starts(world), tasks=tasks)
    failures = [f for z in v.zero_shot for f in z.failures if f.get("s") is not None]
    assert failures
    for f in failures:
        assert f["chosen_action"] != f["optimal_action"]
        assert "learned" in f["entry"] and "exact" in f["entry"]


# ---------------------------------------------------------------------- planted bugs caught by the validation
def test_wrong_penalty_is_caught(small_grid):
    world, tasks, penalty = small_grid
    task = tasks[0]
    weak = Simulator.build(world, task, penalty / 100)  # a penalty the learner was not meant to use
    state = train(init_gol(weak, PESSIMISTIC, seed=2), 400_000)
    v = validate(state, Oracle.build(world, task, penalty), evaluation_starts(world))
    assert v.errors[0].kind == "all" and v.errors[0].max_abs > 1
    assert not v.greedy_optimal.all()


def test_no_update_of_the_other_goals_is_caught(small_grid):
    world, tasks, penalty = small_grid
    task = tasks[2]
    sim = Simulator.build(world, task, penalty)
    state = init_gol(sim, PESSIMISTIC, seed=4, termination=False, homogeneity=False)
    live = ~world.all_terminated
    only_first = np.concatenate([[0], np.cumsum(live)]).astype(np.int64)
    state.plan = dataclasses.replace(state.plan, update_ptr=only_first,
                                     update_goals=np.zeros(int(live.sum()), dtype=np.int64))
    train(state, 300_000)
    oracle = Oracle.build(world, task, penalty)
    ok = greedy_optimal(state, oracle, evaluation_starts(world))
    assert not ok.all()
    errors = {e.kind: e for e in validate(state, oracle, evaluation_starts(world)).errors}
    assert errors["never updated"].count > 0 and errors["never updated"].max_abs > 1


def test_cql_learning_the_wrong_task_is_caught():
    # three goals: with goal 0 desirable or goals 1, 2 desirable the optimal policies differ (with two goals on
    # this grid every task's agents take one goal each, so all four tasks share their optimal policies)
    world = grid_world(width=3, height=2, goals=[(0, 0), (2, 1), (1, 0)])
    state = train(init_cql(Simulator.build(world, grid_task(world, 0b001)), LearningConfig(epsilon=1.0), seed=1),
                  200_000)
    oracle = Oracle.build(world, grid_task(world, 0b110))
    assert not greedy_optimal(state, oracle, evaluation_starts(world)).all()


# ---------------------------------------------------------------------- symmetry counts (Theorems 6, 7)
def _hand_count_2x2():
    """2x2 grid, goals at two corners, 2 agents: 12 live states with both live, 12 with one done; 25 actions."""
    both_live, one_live, k, a = 12, 12, 2, 25
    return {
        (False, False): (both_live + one_live) * k**2 * a,
        (True, False): (both_live * k**2 + one_live * k) * a,
        (False, True): (both_live + one_live) * math.comb(k + 1, 2) * a,
        (True, True): (both_live * math.comb(k + 1, 2) + one_live * k) * a,
    }


@pytest.mark.parametrize("flags", [(False, False), (True, False), (False, True), (True, True)])
def test_stored_values_match_the_hand_count(flags):
    world = grid_world(width=2, height=2, goals=[(0, 0), (1, 1)])
    termination, homogeneity = flags
    expected = _hand_count_2x2()[flags]
    assert storage_plan(world, termination=termination, homogeneity=homogeneity).n_values == expected
    assert predicted_value_count(world, termination=termination, homogeneity=homogeneity) == expected


@pytest.mark.parametrize("width,height,goals,agents", [(3, 2, 3, 2), (3, 3, 4, 2), (3, 3, 3, 3)])
def test_stored_values_match_the_predicted_count(width, height, goals, agents):
    world = grid_world(width=width, height=height, goals=goals, n_agents=agents, seed=1)
    for termination in (False, True):
        for homogeneity in (False, True):
            plan = storage_plan(world, termination=termination, homogeneity=homogeneity)
            assert plan.n_values == predicted_value_count(world, termination=termination, homogeneity=homogeneity)


def test_printed_base_goal_count_would_be_caught():
    """Planted bug: Section 3.3.2's printed |G_b| = |G^j| P n instead of the multiset count."""
    world = grid_world(width=3, height=3, goals=4, seed=0)
    k, n = 4, 2
    printed = int((~world.all_terminated).sum()) * math.perm(k, n) * world.n_actions
    assert storage_plan(world, termination=False, homogeneity=True).n_values != printed


# ---------------------------------------------------------------------- determinism and seeds
def test_training_in_chunks_equals_training_at_once(small_grid):
    world, tasks, penalty = small_grid
    sim = Simulator.build(world, tasks[1], penalty)
    once = train(init_gol(sim, seed=9), 30_000)
    chunked = init_gol(sim, seed=9)
    for n in (7, 10_000, 19_993):
        train(chunked, n)
    assert np.array_equal(once.q, chunked.q) and np.array_equal(once.visits, chunked.visits)
    other = train(init_gol(sim, seed=10), 30_000)
    assert not np.array_equal(once.q, other.q)


@pytest.mark.parametrize("termination, homogeneity", [(False, False), (True, True)])
def test_visit_counts_of_a_growing_library_match_step_by_step_counting(small_grid, termination, homogeneity):
    """The kernel counts steps per (s, a) and turns them into per-entry visits through the slots active
    when the steps were taken: one run at once (library changes inside the call) must count as one step per
    call does (every call ends with the step's counts added through the slots it used)."""
    world, tasks, penalty = small_grid
    sim = Simulator.build(world, tasks[1], penalty)
    make = lambda: init_gol(sim, seed=3, termination=termination, homogeneity=homogeneity, library="growing")  # noqa: E731
    once = train(make(), 3_000)
    stepwise = make()
    sizes = []
    for _ in range(3_000):
        train(stepwise, 1)
        sizes.append(int(stepwise.library.size[0]))
    assert len(set(sizes)) > 2  # the library grew during the run (else the test shows nothing)
    assert np.array_equal(once.q, stepwise.q) and np.array_equal(once.visits, stepwise.visits)
    assert once.visits.sum() > 0


def test_the_simulator_steps_through_the_worlds_own_successor_table(small_grid):
    """No int64 copy of ``next_state``: the simulator holds the world's compact (int32) table itself."""
    world, tasks, penalty = small_grid
    sim = Simulator.build(world, tasks[1], penalty)
    assert world.next_state.dtype == np.int32
    assert sim.next_state.dtype == np.int32 and np.shares_memory(sim.next_state, world.next_state)


def test_no_global_random_state_is_used(small_grid):
    world, tasks, _ = small_grid
    sim = Simulator.build(world, tasks[1])
    np.random.seed(1)
    a = train(init_iql(sim, seed=5), 20_000).q
    np.random.seed(2)
    b = train(init_iql(sim, seed=5), 20_000).q
    assert np.array_equal(a, b)


# ---------------------------------------------------------------------- bad input
@pytest.mark.parametrize("kwargs,message", [
    ({"alpha": 0}, "alpha must lie in \\(0, 1\\]"),
    ({"alpha": 1.5}, "alpha must lie in \\(0, 1\\]"),
    ({"epsilon": -0.1}, "epsilon must lie in \\[0, 1\\]"),
    ({"epsilon": float("nan")}, "epsilon must be a finite number"),
    ({"max_episode_steps": 0}, "max_episode_steps must be an integer >= 1"),
])
def test_hyper_parameters_out_of_range(kwargs, message):
    with pytest.raises(LearningConfigError, match=message):
        LearningConfig(**kwargs)


def test_negative_steps_and_bad_seed(small_grid):
    world, tasks, penalty = small_grid
    sim = Simulator.build(world, tasks[0], penalty)
    with pytest.raises(LearningConfigError, match="steps must be an integer >= 0"):
        train(init_gol(sim, seed=0), -1)
    with pytest.raises(LearningConfigError, match="seed must be a non-negative integer"):
        init_gol(sim, seed=-3)
    with pytest.raises(LearningConfigError, match="needs a simulator built with a penalty"):
        init_gol(Simulator.build(world, tasks[0]), seed=0)


def test_task_that_does_not_match_the_world(small_grid):
    world, _, _ = small_grid
    other = ring_world(n_agents=1, ring_size=3, goals=((0,),))
    with pytest.raises(Exception, match="gives rewards for 1 agents"):
        Simulator.build(world, Task.from_rewards(other, [[1]]))


def test_world_too_large_is_refused_before_allocation(small_grid):
    world, _, _ = small_grid
    with pytest.raises(WorldTooLargeError, match="over the budget"):
        check_table_budget(world, 10**12, "goal-oriented learner")


# ---------------------------------------------------------------------- experiments through the sweep
def _tiny_fig4():
    from golemm_verify.learning import experiments as E

    s = E.settings("fig4", width=3, height=2, goal_counts=(2,), runs=2, max_steps=60_000, eval_every=2_000,
                   eval_starts=2, algorithms=("none", "both"))
    return E, s


def test_experiment_sweep_resumes_and_matches_a_dask_cluster(tmp_path):
    from golemm_verify.files.sweep import read_store, run_sweep

    E, s = _tiny_fig4()
    jobs = E.jobs(s)
    whole = run_sweep(jobs, E.run_job, tmp_path / "a.jsonl", sweep_id="t", sweep_params=s.run_params(),
                      progress=False)
    # an interrupted sweep: only the first two runs stored, then resumed in two processes
    part = run_sweep(jobs[:2], E.run_job, tmp_path / "b.jsonl", sweep_id="t", sweep_params=s.run_params(),
                     progress=False)
    assert list(part) == [j.id for j in jobs[:2]]
    resumed = run_sweep(jobs, E.run_job, tmp_path / "b.jsonl", sweep_id="t", sweep_params=s.run_params(),
                        processes=2, progress=False)
    assert resumed == whole == read_store(tmp_path / "b.jsonl", sweep_id="t")
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        on_dask = run_sweep(jobs, E.run_job, tmp_path / "c.jsonl", sweep_id="t", sweep_params=s.run_params(),
                            scheduler=c.scheduler_address, progress=False)
    assert on_dask == whole


def test_experiment_records_are_measured_against_the_oracle():
    E, s = _tiny_fig4()
    records = {j.id: E.run_job(j) for j in E.jobs(s)}
    for job_id, rec in records.items():
        variant = job_id.split("algorithm=")[1].split("/")[0]
        termination, homogeneity = E.VARIANTS[variant]
        run = E.setup(E.jobs(s)[0].params | {"run": int(job_id.rsplit("=", 1)[1])})
        assert rec["stored_values"] == predicted_value_count(run.world, termination=termination,
                                                             homogeneity=homogeneity)


@pytest.mark.parametrize("changes,message", [
    ({"goal_counts": (1,)}, "goal count must be an integer >= 2"),
    ({"algorithms": ("dqn",)}, "got 'dqn'"),
    ({"runs": 0}, "runs must be an integer >= 1"),
    ({"alpha": 2.0}, "alpha must lie in"),
    ({"criterion": "bogus"}, "unknown GOL convergence criterion"),
    ({"q_init": "optimistic"}, "q_init must be a number or 'pessimistic'"),
])
def test_experiment_settings_out_of_range(changes, message):
    from golemm_verify.learning import experiments as E

    with pytest.raises(Exception, match=message):
        E.settings("fig3b", **changes)


def test_learn_cli(capsys):
    from golemm_verify.cli import main

    status = main(["learn", "--grid", "3x2", "--goals", "2", "--algorithm", "cql", "--steps", "20000",
                   "--eval-starts", "2", "--format", "json"])
    import json

    out = json.loads(capsys.readouterr().out)
    assert status == (0 if out["validated"] else 1)
    assert out["algorithm"] == "cql" and out["steps"] == 20000
    assert out["errors"][0]["kind"] == "all"
    status = main(["learn", "--grid", "3x2", "--goals", "2", "--algorithm", "gol", "--steps", "20000",
                   "--q-init", "pessimistic", "--eval-starts", "2", "--format", "json"])
    out = json.loads(capsys.readouterr().out)
    assert out["stored_values"] > 0 and status == (0 if out["validated"] else 1)
    assert main(["learn", "--algorithm", "gol", "--steps", "-5"]) == 2
    assert "steps must be an integer >= 0" in capsys.readouterr().err
    assert main(["learn", "--algorithm", "gol", "--steps", "10", "--alpha", "0"]) == 2
    assert "alpha must lie in (0, 1]" in capsys.readouterr().err
    assert main(["learn", "--algorithm", "sarsa", "--steps", "10"]) == 2
    assert main(["learn", "--algorithm", "gol", "--steps", "10", "--grid", "300x300"]) == 2
    assert "joint states" in capsys.readouterr().err
    assert main(["experiment", "fig4", "--out-dir", "/nonexistent/dir", "--runs", "1"]) == 2
    assert "does not exist" in capsys.readouterr().err
