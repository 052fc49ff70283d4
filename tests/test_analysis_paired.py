"""The paired comparison of the steps experiments (Figure 3(b), Figure 4): runs paired by run index."""

from __future__ import annotations

import pytest

from golemm_verify.learning import analysis, experiments


def _rec(steps):
    return {"steps_to_optimal": steps}


def test_pairs_by_run_index_not_by_position():
    variant = {0: _rec(5), 2: _rec(1)}
    baseline = {0: _rec(7), 1: _rec(3), 2: _rec(4)}
    assert analysis.paired_steps(variant, baseline) == ([-2, -3], 2)


def test_a_run_that_did_not_converge_pairs_but_gives_no_difference():
    assert analysis.paired_steps({0: _rec(None), 1: _rec(9)}, {0: _rec(1), 1: _rec(None)}) == ([], 2)
    assert analysis.paired_steps({0: _rec(4)}, {0: _rec(4)}) == ([0], 1)


def test_the_table_counts_fewer_equal_more_and_takes_the_mean_difference():
    s = experiments.settings("fig4", goal_counts=(2,), runs=3)
    runs = {(2, "termination"): {0: _rec(8), 1: _rec(10), 2: _rec(14)},
            (2, "none"): {0: _rec(10), 1: _rec(10), 2: _rec(10)},
            (2, "both"): {0: _rec(1)}, (2, "homogeneity"): {1: _rec(1)}}
    lines = analysis.paired_table(s, runs)
    rows = {line.split(" | ")[1]: line for line in lines[2:]}
    term = rows["termination - none"].split(" | ")
    mean, half = term[2].split(" ± ")
    assert float(mean) == pytest.approx((-2 + 0 + 4) / 3, rel=1e-3)  # printed to 4 significant digits
    # Student t with 2 degrees of freedom: 4.303 * sd / sqrt(3), sd of (-2, 0, 4) = sqrt(28 / 3)
    assert float(half) == pytest.approx(4.3027 * (28 / 3) ** 0.5 / 3 ** 0.5, rel=1e-3)
    assert term[3] == "1 / 1 / 1" and term[4].startswith("3 of 3")
    # both and none share run 0 only; both and homogeneity share no run: a row that says so
    assert rows["both - none"].split(" | ")[3:5] == ["1 / 0 / 0", "1 of 1 |"]
    assert rows["both - homogeneity"].split(" | ")[2:5] == ["-", "0 / 0 / 0", "0 of 0 |"]
    assert "homogeneity - none" in rows


def test_only_the_steps_experiments_have_pairs():
    assert analysis.paired_table(experiments.settings("fig3a", goal_counts=(2,), runs=1), {}) == []
    s = experiments.settings("fig3b", goal_counts=(2,), runs=1)
    lines = analysis.paired_table(s, {(2, "gol"): {0: _rec(3)}, (2, "cql"): {0: _rec(5)}, (2, "iql"): {0: _rec(1)}})
    assert [line.split(" | ")[1:4] for line in lines[2:]] == [["gol - cql", "-2", "1 / 0 / 0"],
                                                             ["iql - gol", "-2", "1 / 0 / 0"]]


def test_by_run_keys_records_by_goal_count_algorithm_and_run():
    s = experiments.settings("fig4", goal_counts=(2,), runs=2)
    jobs = experiments.jobs(s)
    params = {j.id: j.params for j in jobs}
    record = {"steps_to_optimal": 6, "converged": True, "steps_run": 6, "stored_values": 1, "symmetry": "none",
              "task": "t", "all_goals_optimal_at_end": True, "world": "w", "penalty": "-1", "n_states": 3}
    some = {j.id: dict(record) for j in jobs if j.params["run"] == 1 and j.params["algorithm"] == "none"}
    try:
        out = analysis.by_run(some, params)
    except analysis.RecordError as exc:  # the record check names a field this hand-made record lacks
        pytest.fail(f"hand-made record refused: {exc}")
    assert list(out) == [(2, "none")] and list(out[(2, "none")]) == [1]
