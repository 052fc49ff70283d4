"""Identities between the experiments that docs/reproduction.md relies on (so one sweep can stand for another).

* Figure 3(b)'s GOL run is Figure 3(a)'s GOL run up to convergence: same seeds (``experiments._seeds`` leaves out
  the experiment and the algorithm), same learner, same criterion, so its ``steps_to_optimal`` is fig3a's
  ``steps_used``;
* its ``--criterion task`` run stops at fig3a's ``task`` checkpoint;
* CQL and IQL never read the goal library, the joint-goal set or GOL's criterion, so their records are the same
  under the authors' ``--library growing --joint-goals distinct-cells`` and under ``--criterion task`` as under
  the paper's setting, in Figure 3(a) as in Figure 3(b).
"""

from __future__ import annotations

import pytest

from golemm_verify.learning import experiments as E

TINY = {"width": 3, "height": 3, "goal_counts": (2,), "runs": 1, "quota": 400_000, "max_steps": 400_000}
AUTHORS = {"library": "growing", "joint_goals": "distinct-cells"}


def _record(name: str, algorithm: str, **changes) -> dict:
    s = E.settings(name, **{**TINY, **changes}, algorithms=(algorithm,))
    (job,) = E.jobs(s)
    return E.run_job(job)


@pytest.mark.parametrize("setting", [{}, AUTHORS], ids=["paper", "authors"])
def test_fig3b_gol_steps_are_fig3a_gol_steps_used(setting):
    a = _record("fig3a", "gol", **setting)
    b = _record("fig3b", "gol", **setting)
    assert b["converged"] and b["steps_to_optimal"] == a["steps_used"]


@pytest.mark.parametrize("name", ["fig3a", "fig3b"])
@pytest.mark.parametrize("algorithm", ["cql", "iql"])
def test_baselines_do_not_depend_on_the_library_or_the_joint_goal_set(name, algorithm):
    assert _record(name, algorithm, **AUTHORS) == _record(name, algorithm)


def test_fig3a_task_checkpoint_is_fig3b_gol_under_the_task_criterion():
    """Figure 3(b) with ``--criterion task`` (GOL judged on its task alone) is read off fig3a's checkpoints."""
    a = _record("fig3a", "gol")
    b = _record("fig3b", "gol", criterion="task")
    assert b["converged"] and b["steps_to_optimal"] == a["checkpoints"]["task"]["step"]


@pytest.mark.parametrize("algorithm", ["cql", "iql"])
def test_baselines_do_not_depend_on_gols_criterion(algorithm):
    assert _record("fig3b", algorithm, criterion="task") == _record("fig3b", algorithm)
