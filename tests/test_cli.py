"""The golemm-verify command line, run in-process (golemm_verify.cli.main)."""

from __future__ import annotations

import json
import re
import tracemalloc
from fractions import Fraction

import numpy as np
import pytest

from golemm_verify.cli import build_parser, format_joint_state, main, parse_joint_state
from golemm_verify.core.diameter import default_penalty
from golemm_verify.core.solve import solve_task, solve_wvf
from golemm_verify.core.world import Task
from golemm_verify.core.worlds import grid_task, grid_world, ring_world
from golemm_verify.files.world_file import load_solution, save_world, world_to_dict

GRID = ["solve", "--width", "3", "--height", "3", "--goals", "0,0;2,2"]
GRID_STATE = "1,1,0;0,1,0"


def run(capsys, argv):
    code = main(argv)
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    return code, out, err


def values(out: str, key: str) -> list:
    """Every value printed after ``key = `` as a Fraction (or float) -- the first token."""
    found = re.findall(re.escape(key) + r"\s+=\s+(\S+)", out)
    return [Fraction(x) for x in found]


def grid_api(desirable=0b11):
    world = grid_world(width=3, height=3, goals=[(0, 0), (2, 2)])
    return world, grid_task(world, desirable)


# ====================================================================== summary
def test_summary_fields_and_values_match_the_api(capsys):
    code, out, err = run(capsys, [*GRID, "--desirable", "1", "--state", GRID_STATE])
    assert code == 0, err
    world, task = grid_api(0b01)
    for field in (
        "|S| = 106",
        "|A| = 25",
        "|G^i| = (2, 2)",
        "|G| = 4",
        "r_min = -10",
        "r_max = 10",
        "(reading: state-count; Definition 1)",
        "R~min",
        "method fast, steps <=",
        "greedy action = ",
        "max_g V-bar*(s, g) = ",
        "greedy rollout: ",
        "final goals: agent 0 at ",
    ):
        assert field in out, field
    s = world.state_index(parse_joint_state(GRID_STATE))
    assert f"[index {s}]" in out
    v_star = solve_task(world, task).v[s]
    assert values(out, "V*(s)") == [v_star]
    assert values(out, "max_g V-bar*(s, g)") == [v_star]  # Theorem 1 (ii)
    penalty = default_penalty(world, task)
    assert values(out, "R~min") == [penalty]
    d = re.search(r"^D +=\s+(\d+)", out, re.M).group(1)
    assert int(d) == int((~world.all_terminated).sum())
    assert "equals V*(s)" in out and "(= V*(s))" in out
    assert "time" in out


def test_default_three_sample_states(capsys):
    code, out, _ = run(capsys, GRID)
    assert code == 0
    assert len(re.findall(r"^state ", out, re.M)) == 3
    assert out.count("equals V*(s)") == 3


def test_ring_float_value(capsys):
    argv = ["solve", "--world", "ring", "--ring-size", "4", "--goals", "0;1,3"]
    argv += ["--task-rewards", "1;2,-3", "--arithmetic", "float", "--state", "2,false;0,false"]
    code, out, err = run(capsys, argv)
    assert code == 0, err
    world = ring_world(n_agents=2, ring_size=4, goals=[(0,), (1, 3)])
    task = Task.from_rewards(world, [[1], [2, -3]])
    s = world.state_index(((2, False), (0, False)))
    v = solve_task(world, task, arithmetic="float").v[s]
    printed = float(re.search(r"V\*\(s\) = (\S+)", out).group(1))
    assert printed == pytest.approx(v, rel=1e-12)
    assert "arithmetic float" in out


def test_penalty_override_is_reported(capsys):
    argv = [*GRID, "--desirable", "1", "--penalty", "-5", "--state", GRID_STATE]
    code, out, _ = run(capsys, argv)
    assert code == 0
    assert "R~min    = -5   (--penalty; VIOLATES" in out
    assert "DIFFERS from V*(s)" in out  # a too-weak penalty breaks Theorem 1 here


def test_kind_task_skips_the_wvf(capsys):
    code, out, _ = run(capsys, [*GRID, "--kind", "task"])
    assert code == 0
    assert "Q-bar*" not in out and "max_g V-bar" not in out


# ====================================================================== files
def test_out_writes_a_loadable_solution(capsys, tmp_path):
    path = tmp_path / "sol.npz"
    code, out, err = run(capsys, [*GRID, "--out", str(path)])
    assert code == 0, err
    assert f"wrote wvf solution {path}" in out
    loaded = load_solution(path)
    world, task = grid_api()
    expected = solve_wvf(world, task, default_penalty(world, task))
    assert loaded.kind == "wvf" and loaded.arithmetic == "exact"
    assert loaded.penalty == expected.penalty
    np.testing.assert_array_equal(loaded.q_raw, expected.q_raw)
    assert loaded.task == task


def test_refuses_to_overwrite(capsys, tmp_path):
    path = tmp_path / "sol.npz"
    assert run(capsys, [*GRID, "--kind", "task", "--out", str(path)])[0] == 0
    before = path.read_bytes()
    code, out, err = run(capsys, [*GRID, "--out", str(path)])
    assert code == 2
    assert err.startswith("error: ") and "already exists" in err and "--overwrite" in err
    assert out == ""
    assert path.read_bytes() == before
    code, _, _ = run(capsys, [*GRID, "--out", str(path), "--overwrite"])
    assert code == 0
    assert load_solution(path).kind == "wvf"


def test_world_file_round_trip_through_the_cli(capsys, tmp_path):
    wpath = tmp_path / "w.json"
    code, out1, _ = run(
        capsys, [*GRID, "--desirable", "2", "--save-world", str(wpath), "--state", GRID_STATE]
    )
    assert code == 0
    code, out2, err = run(capsys, ["solve", "--world-file", str(wpath), "--state", GRID_STATE])
    assert code == 0, err
    assert values(out2, "V*(s)") == values(out1, "V*(s)")
    assert "desirable=01" in out2  # the stored task is the default


def test_file_task_by_name(capsys, tmp_path):
    world, _ = grid_api()
    tasks = [grid_task(world, 1, name="one"), grid_task(world, 2, name="two")]
    path = save_world(tmp_path / "w.json", world, tasks)
    code, out, _ = run(capsys, ["solve", "--world-file", str(path), "--task-name", "two"])
    assert code == 0 and "task     two" in out
    code, _, err = run(capsys, ["solve", "--world-file", str(path), "--task-name", "three"])
    assert code == 2 and "no task named 'three' (tasks: 'one', 'two')" in err


def test_malformed_world_file(capsys, tmp_path):
    world, task = grid_api()
    doc = world_to_dict(world, [task])
    del doc["next_state"]
    path = tmp_path / "broken.json"
    path.write_text(json.dumps(doc))
    code, out, err = run(capsys, ["solve", "--world", "file", "--world-file", str(path)])
    assert code == 2 and out == ""
    assert err.startswith("error: ") and "broken.json: missing key 'next_state'" in err

    path.write_text("{oops")
    code, _, err = run(capsys, ["solve", "--world-file", str(path)])
    assert code == 2 and "broken.json: is not a JSON world file" in err


def test_invalid_world_in_file(capsys, tmp_path):
    world, task = grid_api()
    doc = world_to_dict(world, [task])
    doc["next_state"][0][0] = 10**6
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))
    code, _, err = run(capsys, ["solve", "--world-file", str(path)])
    assert code == 2 and f"error: {path}: next_state[0, 0] = 1000000 is not a joint state index" in err


# ====================================================================== refusals
def test_too_large_grid_is_refused_before_allocation(capsys):
    tracemalloc.start()
    try:
        code, out, err = run(capsys, ["solve", "--width", "60", "--height", "60", "--agents", "4"])
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert code == 2 and out == ""
    assert err.startswith("error: ")
    assert "joint states exceed the limit" in err and re.search(r"\d GiB", err)
    assert peak < 20 * 2**20  # nothing big was allocated


def test_wvf_over_the_memory_budget_is_refused_before_building(capsys):
    tracemalloc.start()
    try:
        argv = ["solve", "--width", "30", "--height", "30", "--goals", "8", "--memory-budget", "1"]
        code, _, err = run(capsys, argv)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert code == 2
    assert re.search(r"needs about [\d.]+ GiB, over the budget of 1\.00 GiB", err)
    assert peak < 20 * 2**20


def test_grid_precheck_counts_the_compact_tables(capsys):
    """4 agents on a 5x5 grid with 4 goals: its tables (int32 successors, int8 step costs and terminations,
    3.75 GiB) pass the 8 GiB check, so the refusal (still before building) is the world value function's
    (640 GiB of Q-bar), not the 12.49 GiB that int64 tables would need."""
    tracemalloc.start()
    try:
        code, _, err = run(capsys, ["solve", "--width", "5", "--height", "5", "--agents", "4"])
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert code == 2 and "transition and reward tables" not in err
    assert re.search(r"world value function .* needs about 640\.\d\d GiB", err), err
    assert peak < 20 * 2**20


def test_memory_budget_checked_for_built_worlds(capsys):
    code, _, err = run(capsys, [*GRID, "--memory-budget", "0.0001"])
    assert code == 2 and "over the budget" in err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["solve", "--world", "ring", "--width", "3"], "--width does not apply to --world ring"),
        (["solve", "--world", "file"], "--world file needs --world-file PATH"),
        (["solve", "--world", "ring", "--desirable", "1"], "--desirable applies to --world grid"),
        ([*GRID, "--desirable", "9"], "desirable bitmask 9 must lie in 0..3"),
        ([*GRID, "--task-rewards", "1,2,3"], "gives agent 0 3 goal rewards, it has 2 goals"),
        ([*GRID, "--state", "9,9,0;1,1,0"], "looks like '0,0,false;1,0,false'"),
        (["solve", "--world", "ring", "--step-reward", "1"], "step_reward must be < 0"),
        (["solve", "--goals", "1,2;3"], "grid goals must be 'x,y' cells"),
    ],
)
def test_errors_exit_2_with_a_message(capsys, argv, message):
    code, out, err = run(capsys, argv)
    assert code == 2
    assert err.startswith("error: ") and message in err


@pytest.mark.parametrize(
    "argv",
    [["solve", "--goals", "a,b"], ["solve", "--arithmetic", "decimal"], ["nonsense"], []],
)
def test_usage_errors_exit_2(capsys, argv):
    code, _, err = run(capsys, argv)
    assert code == 2
    assert "usage:" in err


def test_help_exits_0(capsys):
    code, out, _ = run(capsys, ["solve", "--help"])
    assert code == 0 and "Definition 1" in out and "--d-reading" in out


# ====================================================================== syntax helpers
def test_joint_state_syntax_round_trip():
    labels = ((1, 1, False), (2, 2, True))
    assert parse_joint_state(format_joint_state(labels)) == labels
    assert parse_joint_state("3;4") == (3, 4)
    assert parse_joint_state("a,none;b,-2") == (("a", None), ("b", -2))


def test_parser_has_solve_and_hook():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    assert "solve" in sub.choices
