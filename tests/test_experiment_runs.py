"""The experiment runs of ``learning/experiments.py`` one by one, on the smallest grid (seconds each).

Figure 3(a)'s baselines learn tasks one after another within a step quota; GOL learns one WVF and infers
the rest; the authors' evaluation is the one the settings name.  Expected values follow from the quota
arithmetic (every learner stops at a multiple of ``eval_every``), not from earlier outputs.
"""

from __future__ import annotations

import numpy as np
import pytest

from golemm_verify.learning import evaluation as evaluation_module
from golemm_verify.learning import experiments as E

EVERY = 50


def _fig3a(algorithm: str, **changes):
    s = E.settings("fig3a", width=2, height=2, goal_counts=(2,), runs=1, algorithms=(algorithm,),
                   eval_every=EVERY, eval_starts=4, **changes)
    return E.run_job(E.jobs(s)[0])


@pytest.mark.parametrize("algorithm", ["cql", "iql"])
def test_baseline_counts_the_tasks_learnt_and_the_steps_of_all_of_them(algorithm):
    full = _fig3a(algorithm, quota=10**6)
    assert full["tasks_total"] == 4 and full["tasks_optimal"] == 4  # an ample quota: every task learnt
    total = full["steps_used"]
    assert total % EVERY == 0 and total >= 4 * EVERY  # each task stops at a multiple of eval_every, after one
    # One interval less: the last task stops at the evaluation before its first optimal one, so it is not
    # learnt, and the quota is used to the step.
    short = _fig3a(algorithm, quota=total - EVERY)
    assert (short["tasks_optimal"], short["steps_used"]) == (3, total - EVERY)
    tiny = _fig3a(algorithm, quota=1)  # one step: the first task is not learnt and nothing more runs
    assert (tiny["tasks_optimal"], tiny["steps_used"]) == (0, 1)


def test_gol_that_misses_the_quota_says_so_and_explains_failures():
    record = _fig3a("gol", quota=EVERY, criterion="all-goals")
    assert record["converged"] is False and record["steps_used"] == EVERY
    assert record["tasks_optimal"] < 4 and "failures_at_quota" in record
    assert all({"task", "start"} <= set(f) for f in record["failures_at_quota"])
    assert record["exact_inference_ok"] is True  # the exact WVF infers every task (Theorem 5, the penalty)


def test_fig3a_gol_with_the_authors_evaluation_uses_their_check(monkeypatch):
    calls = []
    real = evaluation_module.authors_greedy_optimal

    def spy(state, oracle, starts, rng):
        calls.append((oracle, np.array(rng, copy=True)))
        return real(state, oracle, starts, rng)

    monkeypatch.setattr(E, "authors_greedy_optimal", spy)
    _fig3a("gol", quota=4 * EVERY, evaluation="authors")
    assert calls, "the authors' check was not used"
    assert all(isinstance(o, evaluation_module.Oracle) and r.dtype == np.uint64 for o, r in calls)
    calls.clear()
    _fig3a("gol", quota=4 * EVERY)
    assert not calls  # the default is the exact check


def _run_params(**changes):
    s = E.settings("fig3b", width=2, height=2, goal_counts=(2,), runs=1, algorithms=("gol",), **changes)
    params = E.jobs(s)[0].params
    return params, E.setup(params)


def test_a_run_config_reads_q_init_as_a_number_or_the_pessimistic_floor():
    params, run = _run_params(q_init=-3.5)
    assert E._config(params, run).q_init == -3.5
    params, run = _run_params()
    assert E._config(params, run).q_init == E.pessimistic_value(run.world, run.penalty) == 4 * float(run.penalty)


def test_a_run_learner_takes_the_joint_goal_set_and_library_of_the_settings():
    from golemm_verify.learning.storage import joint_goal_set

    params, run = _run_params(joint_goals="distinct-cells", library="growing")
    state = E._learner("gol", run, run.tasks[0], params, seed=0)
    assert np.array_equal(state.goal_set, joint_goal_set(run.world, "distinct-cells")) and not state.goal_set.all()
    assert state.library.kind == "growing"
    params, run = _run_params()
    assert E._learner("gol", run, run.tasks[0], params, seed=0).goal_set.all()
