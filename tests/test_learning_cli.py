"""`learn` and `experiment` on the command line: exit statuses, warnings and refused input (issues 12, 15)."""

from __future__ import annotations

import json

import pytest

from golemm_verify.cli import main

HUGE = str(10**30)


def _error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: "), err
    return err[0]


@pytest.mark.parametrize("argv,message", [
    (["learn", "--algorithm", "gol", "--steps", HUGE], "--steps must be at most"),
    (["learn", "--algorithm", "gol", "--steps", "10", "--max-episode-steps", HUGE],
     "--max-episode-steps must be at most"),
    (["learn", "--algorithm", "gol", "--steps", "10", "--eval-every", "0"], "--eval-every must be an integer >= 1"),
    (["learn", "--algorithm", "cql", "--steps", "10", "--iql-reward", "team"],
     "--iql-reward applies to --algorithm iql"),
    (["learn", "--algorithm", "gol", "--steps", "10", "--iql-observation", "local"],
     "--iql-observation applies to --algorithm iql"),
    (["learn", "--algorithm", "iql", "--steps", "10", "--library", "growing"], "--library applies to --algorithm gol"),
    (["learn", "--algorithm", "gol", "--steps", "10", "--penalty", "5"], "--penalty must be negative"),
    (["learn", "--algorithm", "gol", "--steps", "10", "--grid", "7x7", "--goals", "40"], "over the budget"),
    (["experiment", "fig4", "--goal-counts", "30", "--grid", "6x6", "--out-dir", "."], "2^30 = 1,073,741,824 tasks"),
    (["experiment", "fig4", "--eval-every", "0", "--out-dir", "."], "eval_every must be an integer >= 1"),
    (["experiment", "fig4", "--max-steps", HUGE, "--out-dir", "."], "max_steps must be at most"),
    (["experiment", "fig4", "--evaluation", "authors", "--criterion", "task", "--out-dir", "."], "not 'task'"),
    (["experiment", "fig4", "--algorithms", "none,gol", "--out-dir", "."], "fig4 runs none, termination"),
    (["experiment", "fig3a", "--algorithms", "gol,cql,gol", "--out-dir", "."], "must be distinct"),
])
def test_bad_input_exits_2_with_one_error_line(argv, message, capsys, tmp_path):
    argv = [str(tmp_path) if a == "." else a for a in argv]
    assert main(argv) == 2
    assert message in _error_line(capsys)
    assert not list(tmp_path.iterdir())  # nothing written


def test_learn_exit_status_follows_validation_and_zero_init_warns(capsys):
    """3x3 grid, 3 goals, 100k steps: validated from the default (pessimistic) start, not from 0."""
    base = ["learn", "--grid", "3x3", "--goals", "3", "--algorithm", "gol", "--steps", "100000", "--format", "json"]
    assert main(base) == 0
    out = capsys.readouterr()
    record = json.loads(out.out)
    assert record["validated"] and record["q_init"] == "pessimistic" and "warning" not in out.err
    assert main(base + ["--q-init", "0"]) == 1
    out = capsys.readouterr()
    record = json.loads(out.out)
    assert not record["validated"] and record["q_init"] == 0.0
    assert record["zero_shot_tasks_optimal"] < len(record["zero_shot"])
    assert "warning: the table was learned from --q-init 0" in out.err


def test_learn_reports_the_joint_goal_settings(capsys):
    argv = ["learn", "--grid", "3x2", "--goals", "3", "--algorithm", "gol", "--steps", "20000", "--format", "json",
            "--joint-goals", "distinct-cells", "--library", "growing", "--penalty", "-100"]
    status = main(argv)
    record = json.loads(capsys.readouterr().out)
    assert status == (0 if record["validated"] else 1)
    assert record["joint_goals"] == "distinct-cells" and record["library"] == "growing"
    assert record["goal_subset_covers_reachable"] is True and record["library_goals_at_end"] <= 6


def test_experiment_algorithms_reports_a_subset_of_a_shared_store(tmp_path, capsys):
    """``--algorithms`` picks runs of the store that holds them all (here the committed quick fig4 store)."""
    from pathlib import Path

    store = Path(__file__).resolve().parents[1] / "reports" / "experiments" / "fig4.jsonl"
    (tmp_path / "fig4.jsonl").write_bytes(store.read_bytes())
    assert main(["experiment", "fig4", "--algorithms", "homogeneity,none", "--report-only",
                 "--out-dir", str(tmp_path)]) == 0
    text = (tmp_path / "fig4.md").read_text()
    rows = [line.split(" | ")[1] for line in text.splitlines() if line.startswith("| 2 | ") and "%" in line]
    assert rows == ["homogeneity", "none"]
    assert "| 2 | homogeneity - none |" in text and "termination - none" not in text
    assert "48 runs of 48" in text
