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


# ---------------------------------------------------------------------- point 5
def run_cli(capsys, *argv):
    from golemm_verify.cli import main

    status = main([str(x) for x in argv])
    out = capsys.readouterr()
    return status, out.out, out.err


def two_task_world_file(tmp_path):
    """A world file with two tasks and no reward_bounds (the bounds of M2 are wider than M1's)."""
    from golemm_verify.world_file import save_world

    world = grid_world(width=3, height=2, goals=[(0, 0), (2, 1)], n_agents=2)
    tasks = [grid_task(world, 0b11, name="M1"), Task.from_rewards(world, [[50, -50]] * 2, name="M2")]
    path = tmp_path / "world.json"
    save_world(path, world, tasks)
    assert "reward_bounds" not in json.loads(path.read_text())
    return path, world, tasks


def test_solve_and_compare_use_one_default_penalty(tmp_path, capsys):
    from golemm_verify.diameter import d_state_count
    from golemm_verify.rewards import penalty_bound

    path, world, tasks = two_task_world_file(tmp_path)
    # Definition 1 over the world and *every* task: R_min = -50, R_max = 50, D = live joint states.
    expected = penalty_bound(2, -50, 50, d_state_count(world))
    status, out, _ = run_cli(capsys, "solve", "--world-file", path, "--kind", "wvf", "--out", tmp_path / "ours.npz")
    assert status == 0 and f"R~min    = {expected}" in out
    status, out, err = run_cli(capsys, "compare", path, tmp_path / "ours.npz")
    assert status == 0, out
    assert "verdict: PASS" in out and err == ""


def test_compare_uses_the_penalty_stored_in_a_solution_file(tmp_path, capsys):
    path, world, tasks = two_task_world_file(tmp_path)
    status, _, _ = run_cli(capsys, "solve", "--world-file", path, "--kind", "wvf", "--penalty", "-100000",
                           "--out", tmp_path / "ours.npz")
    assert status == 0
    status, out, _ = run_cli(capsys, "compare", path, tmp_path / "ours.npz", "--format", "json")
    report = json.loads(out)
    assert report["penalty"] == -100000 and report["values"]["beyond_tolerance"] == 0
    assert report["penalty_source"] == "stored in their solution file"
    status, _, err = run_cli(capsys, "compare", path, tmp_path / "ours.npz", "--penalty", "-5000")
    assert status == 2 and "differs from the penalty -100000 stored in" in err


def test_a_penalty_above_the_bound_is_warned_and_a_positive_one_refused(tmp_path, capsys):
    from golemm_verify.solve import solve_wvf

    path, world, tasks = two_task_world_file(tmp_path)
    np.save(tmp_path / "weak.npy", solve_wvf(world, tasks[0], -1, arithmetic="float").q)
    status, out, err = run_cli(capsys, "compare", path, tmp_path / "weak.npy", "--penalty", "-1", "--format", "json")
    report = json.loads(out)
    assert report["values"]["beyond_tolerance"] == 0  # their table is right for the penalty they used ...
    assert "above Definition 1's bound" in err and err.startswith("warning:")
    assert report["warnings"] and "Theorem 5" in report["warnings"][0]  # ... which is too weak for zero-shot
    status, out, err = run_cli(capsys, "compare", path, tmp_path / "weak.npy", "--penalty", "-1")
    assert "warning: " in out and "above Definition 1's bound" in out
    for command in (["compare", path, tmp_path / "weak.npy"], ["solve", "--world-file", path, "--kind", "wvf"]):
        status, out, err = run_cli(capsys, *command, "--penalty", "3")
        assert status == 2 and err.startswith("error: ") and "positive" in err and out == ""
