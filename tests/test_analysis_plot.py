"""What the experiment plots draw (``learning/analysis.py``'s :func:`plot`), read off the figure's artists.

A hand-built series exercises every kind of point: a mean with an interval, a mean over one run (no
interval), an interval cut at the range a mean can take, and a curve with no converged run.
"""

from __future__ import annotations

import math

import pytest

from golemm_verify.learning import analysis as A
from golemm_verify.learning import experiments as E
from golemm_verify.learning.analysis import Point

matplotlib = pytest.importorskip("matplotlib")
from matplotlib import colors  # noqa: E402


@pytest.fixture
def drawn(monkeypatch, tmp_path):
    """The figure :func:`A.plot` drew (kept open) for a fig3b sweep of GOL, CQL and IQL at 2 and 3 goals."""
    import matplotlib.pyplot as plt

    monkeypatch.setattr(plt, "close", lambda fig=None: None)
    s = E.settings("fig3b", goal_counts=(2, 3), runs=2, eval_every=2_000, max_steps=5_000_000)
    series = {
        "gol": [Point(2, 5_000.0, 1_000.0, 2, 2, (4_000, 6_000)), Point(3, 4_000.0, math.nan, 1, 2, (4_000, None))],
        "cql": [Point(2, 3_000.0, 2_500.0, 2, 2, (2_000, 4_000)), Point(3, 3_000.0, 2_500.0, 2, 2, (2_000, 4_000))],
        "iql": [Point(2, math.nan, math.nan, 0, 2, (None, None)), Point(3, math.nan, math.nan, 0, 2, (None, None))],
    }
    assert A.plot(s, series, tmp_path / "f.png")
    fig = plt.gcf()
    yield s, fig.axes[0]
    plt.close("all")


def _hex(c) -> str:
    return colors.to_hex(c)


def test_a_mean_over_one_run_is_drawn(drawn):
    s, ax = drawn
    (gol,) = [line for line in ax.lines if line.get_marker() == "o" and len(line.get_xdata()) == 2]
    dx = -0.09  # the first of three curves is drawn one step left of the goal count
    assert list(gol.get_xdata()) == pytest.approx([2 + dx, 3 + dx])
    assert list(gol.get_ydata()) == [5_000.0, 4_000.0] and _hex(gol.get_color()) == _hex("C0")


def test_a_cut_interval_end_is_marked_in_the_curves_colour(drawn):
    s, ax = drawn
    cuts = [line for line in ax.lines if line.get_marker() == "x"]
    assert len(cuts) == 1 and _hex(cuts[0].get_color()) == _hex("C1")
    # CQL's 3,000 - 2,500 is below the first evaluation (2,000 steps): both goal counts cut there
    assert list(cuts[0].get_ydata()) == [2_000.0, 2_000.0] and cuts[0].get_linestyle() == "None"


def test_a_curve_with_no_converged_run_is_marked_on_the_step_cap(drawn):
    s, ax = drawn
    hollow = [line for line in ax.lines if line.get_marker() == "^" and len(line.get_xdata()) == 2]
    assert len(hollow) == 1
    line = hollow[0]
    assert list(line.get_ydata()) == [s.max_steps] * 2 and line.get_linestyle() == "None"
    assert line.get_markerfacecolor() == "none" and _hex(line.get_color()) == _hex("C2")
    assert line.get_markersize() == 8
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "IQL, 2 runs per point: none converged" in labels
    assert [a.get_text() for a in ax.texts if a.get_text().startswith("0/")] == ["0/2", "0/2"]


def test_failure_examples_skip_an_unexplained_failure_and_list_the_next():
    s = E.settings("fig3a", goal_counts=(2,), runs=1, algorithms=("gol",))
    (job,) = E.jobs(s)
    failure = {"task": "m2", "start": "S0", "step": 0, "s": "S0", "chosen_action": "R", "optimal_action": "L",
               "entry": {"g": "G1", "a": "R", "learned": 1.5, "exact": 1.0, "inferred_learned": 2.5,
                         "inferred_exact": 2.0, "visits": 7, "in_convergence_check": True},
               "optimal_entry": {"g": "G0", "a": "L", "learned": 2.0, "exact": 2.25, "inferred_learned": 2.0,
                                 "inferred_exact": 2.25, "visits": 0, "in_convergence_check": False}}
    record = {"tasks_total": 4, "tasks_optimal": 3, "steps_used": 10, "exact_inference_ok": True,
              "checkpoints": {"task": {"step": 10, "tasks_inferred": 3, "failures": [{"s": None}, failure]}}}
    lines = A.failure_examples(s, A.group({job.id: record}, {job.id: job.params}))
    assert len(lines) == 1 and lines[0].startswith("- at the `task` check, 2 goals, task m2: from S0")


def test_a_failure_entry_that_is_not_an_object_is_refused_naming_the_field():
    p = {"experiment": "fig3a", "algorithm": "gol"}
    failure = {"task": "m2", "start": "S0", "step": 0, "s": "S0", "chosen_action": "R", "optimal_action": "L",
               "entry": 3, "optimal_entry": {}}
    record = {"tasks_total": 4, "tasks_optimal": 3, "steps_used": 10, "exact_inference_ok": True,
              "checkpoints": {"task": {"step": 10, "tasks_inferred": 3, "failures": [failure]}}}
    with pytest.raises(A.RecordError, match=r"^job 'j': the record's field checkpoints\.'task'\.failures\[0\]\."
                                            r"'entry' must be an object, got 3$"):
        A.check_record("j", p, record)
