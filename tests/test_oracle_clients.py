"""Issue 14: the oracle as a third-party learner meets it (test kit, goal subsets, error breakdowns,
penalties, ecosystem conformance, conventions, single-agent users)."""

from __future__ import annotations

import json
import re
import sys
from fractions import Fraction

import numpy as np
import pytest

from golemm_verify import Task
from golemm_verify.core.solve import solve_task
from golemm_verify.core.worlds import grid_task, grid_world
from golemm_verify.interfaces.testing import assert_policy_optimal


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
    from golemm_verify.files.world_file import save_world

    world = grid_world(width=3, height=2, goals=[(0, 0), (2, 1)], n_agents=2)
    tasks = [grid_task(world, 0b11, name="M1"), Task.from_rewards(world, [[50, -50]] * 2, name="M2")]
    path = tmp_path / "world.json"
    save_world(path, world, tasks)
    assert "reward_bounds" not in json.loads(path.read_text())
    return path, world, tasks


def test_solve_and_compare_use_one_default_penalty(tmp_path, capsys):
    from golemm_verify.core.diameter import d_state_count
    from golemm_verify.core.rewards import penalty_bound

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
    from golemm_verify.core.solve import solve_wvf

    path, world, tasks = two_task_world_file(tmp_path)
    np.save(tmp_path / "weak.npy", solve_wvf(world, tasks[0], -1, arithmetic="float").q)
    status, out, err = run_cli(capsys, "compare", path, tmp_path / "weak.npy", "--penalty", "-1", "--format", "json")
    report = json.loads(out)
    assert report["values"]["beyond_tolerance"] == 0  # their table is right for the penalty they used ...
    assert "above Definition 1's bound" in err and err.startswith("warning:")
    assert report["warnings"] and "Theorem 5" in report["warnings"][0]  # ... which is too weak for zero-shot
    status, out, err = run_cli(capsys, "compare", path, tmp_path / "weak.npy", "--penalty", "-1")
    assert "warning: " in out and "above Definition 1's bound" in out
    status, out, err = run_cli(capsys, "solve", "--world-file", path, "--kind", "wvf", "--penalty", "-1")
    assert status == 0 and "VIOLATES" in out and err.startswith("warning: ") and "above Definition 1's bound" in err
    for command in (["compare", path, tmp_path / "weak.npy"], ["solve", "--world-file", path, "--kind", "wvf"]):
        status, out, err = run_cli(capsys, *command, "--penalty", "3")
        assert status == 2 and err.startswith("error: ") and "positive" in err and out == ""


# ---------------------------------------------------------------------- point 2 (and 11: all-terminated states)
def authors_grid():
    """Two agents, two shared goal cells: 4 joint goals, 2 of which put both agents on one cell."""
    world = grid_world(width=3, height=2, goals=[(0, 0), (2, 1)], n_agents=2)
    m1 = grid_task(world, 0b01, name="M1")
    m2 = grid_task(world, 0b10, name="M2")
    return world, [m1, m2]


def index_map_file(tmp_path, world, goals, states=None, name="map.json"):
    doc = {"format": "golemm-verify/index-map", "version": 1,
           "goals": [[list(label) for label in world.joint_goal_label(g)] for g in goals]}
    if states is not None:
        doc["states"] = [int(s) for s in states]
    path = tmp_path / name
    path.write_text(json.dumps(doc))
    return path


def distinct_cell_goals(world):
    """The authors' joint goals: the two agents' goal cells differ."""
    return [g for g in range(world.n_joint_goals) if len(set(world.joint_goals[g])) == world.n_agents]


def test_a_goal_subset_is_judged_on_itself_and_unreachable_left_out_goals_are_stated(tmp_path):
    from golemm_verify.core.diameter import default_penalty
    from golemm_verify.core.solve import solve_wvf
    from golemm_verify.files.answers import answer_from_array, load_answer, load_index_map
    from golemm_verify.interfaces.compare import judge, judgement_to_dict, render_text

    world, (m1, m2) = authors_grid()
    kept = distinct_cell_goals(world)
    assert len(kept) == 2 and world.n_joint_goals == 4
    exact = solve_wvf(world, m1, default_penalty(world, m1, m2), arithmetic="float").q
    theirs = exact[:, kept, :][:, ::-1, :]  # their goal order: reversed
    np.save(tmp_path / "theirs.npy", theirs)
    index_map = load_index_map(index_map_file(tmp_path, world, kept[::-1]), world)
    answer = load_answer(tmp_path / "theirs.npy", world, index_map=index_map)
    assert answer.kind == "wvf" and list(answer.goals) == kept
    j = judge(world, m1, answer, penalty=default_penalty(world, m1, m2), other_tasks=[m2])
    assert j.ok and j.values.compared == world.n_states * 2 * world.n_actions
    report = judgement_to_dict(j)
    # Two agents cannot end on one cell: jointly unreachable, individually reachable; "joint-at-next" does not
    # constrain an agent terminating on the step (agent 1 STAYs on (2, 1) while agent 0 can still reach (0, 0)).
    left = report["goal_subset"]["left_out"]
    assert report["goal_subset"]["reachable_left_out"] == {"joint": [], "individual": left, "joint-at-next": left}
    assert len(report["goal_subset"]["left_out"]) == 2 and report["warnings"] == []
    assert "a subset: 2 of 4 joint goals" in render_text(j)
    # A wrong entry of a kept goal is the worst entry; the same table with a filler for the left-out goals
    # given as a full answer makes the filler the worst entry instead.
    theirs[5, 0, 3] -= 0.5
    j = judge(world, m1, answer_from_array(world, theirs, index_map=index_map), penalty=j.penalty, other_tasks=[m2])
    assert j.values.beyond == 1 and j.values.worst["indices"] == [5, kept[1], 3]


def test_a_goal_subset_leaving_out_a_reachable_goal_is_warned(tmp_path, capsys):
    """Theorem 7's base-goal storage (homogeneous agents: one joint goal per multiset) drops permutations."""
    from golemm_verify.core.diameter import default_penalty
    from golemm_verify.core.solve import solve_wvf
    from golemm_verify.files.world_file import save_world

    world, (m1, m2) = authors_grid()
    base = [g for g in range(world.n_joint_goals) if list(world.joint_goals[g]) == sorted(world.joint_goals[g])]
    assert len(base) == 3
    save_world(tmp_path / "world.json", world, [m1, m2])
    exact = solve_wvf(world, m1, default_penalty(world, m1, m2), arithmetic="float").q
    np.save(tmp_path / "theirs.npy", exact[:, base, :])
    status, out, err = run_cli(capsys, "compare", tmp_path / "world.json", tmp_path / "theirs.npy",
                               "--map", index_map_file(tmp_path, world, base), "--format", "json")
    report = json.loads(out)
    left = report["goal_subset"]["left_out"]
    assert len(left) == 1 and report["goal_subset"]["reachable_left_out"]["joint"] == left
    assert "Theorem 5's maximum" in report["warnings"][0] and "Theorem 5's maximum" in err
    assert report["values"]["beyond_tolerance"] == 0


def test_an_index_map_may_leave_out_all_terminated_states_but_not_live_ones(tmp_path):
    from golemm_verify.files.answers import AnswerFileError, load_answer, load_index_map
    from golemm_verify.interfaces.compare import judge

    world, task = small_grid()
    live = np.flatnonzero(~world.all_terminated)
    assert len(live) < world.n_states
    q = solve_task(world, task, arithmetic="float").q
    np.save(tmp_path / "q.npy", q[live])
    path = tmp_path / "map.json"
    path.write_text(json.dumps({"format": "golemm-verify/index-map", "version": 1, "states": live.tolist()}))
    answer = load_answer(tmp_path / "q.npy", world, kind="q", index_map=load_index_map(path, world))
    assert judge(world, task, answer).ok
    path.write_text(json.dumps({"format": "golemm-verify/index-map", "version": 1, "states": live[1:].tolist()}))
    with pytest.raises(AnswerFileError, match="a map must name all live joint states"):
        load_index_map(path, world)


# ---------------------------------------------------------------------- point 3 (and 11: the penalty as a cause)
def test_value_errors_are_broken_down_by_kind_of_entry_and_listed(tmp_path, capsys, monkeypatch):
    from golemm_verify.core.diameter import default_penalty
    from golemm_verify.core.solve import solve_wvf
    from golemm_verify.files.world_file import save_world
    from golemm_verify.interfaces import compare

    world, (m1, m2) = authors_grid()
    save_world(tmp_path / "world.json", world, [m1, m2])
    penalty = default_penalty(world, m1, m2)
    theirs = solve_wvf(world, m1, penalty, arithmetic="float").q
    some_done = world.terminated.any(axis=1) & ~world.all_terminated
    theirs[some_done] += 0.25  # wrong only where a finished agent sits on its goal
    np.save(tmp_path / "theirs.npy", theirs)
    visits = np.where(some_done[:, None, None], 0, 7) * np.ones(theirs.shape, dtype=np.int64)
    np.save(tmp_path / "visits.npy", visits)
    monkeypatch.setattr(compare, "BEYOND_LIMIT", 5)
    status, out, _ = run_cli(capsys, "compare", tmp_path / "world.json", tmp_path / "theirs.npy",
                             "--visits", tmp_path / "visits.npy", "--format", "json")
    values = json.loads(out)["values"]
    rows = {row["kind"]: row for row in values["by_kind_of_entry"]}
    wrong = int(some_done.sum()) * world.n_joint_goals * world.n_actions
    assert status == 1 and values["beyond_tolerance"] == wrong
    assert rows["some agent terminated"]["beyond_tolerance"] == rows["some agent terminated"]["count"] == wrong
    assert rows["no agent terminated"]["beyond_tolerance"] == 0 and rows["no agent terminated"]["max_abs_error"] < 1e-9
    assert rows["never updated"]["count"] == wrong and rows["updated"]["beyond_tolerance"] == 0
    assert rows["some agent terminated"]["mean_abs_error"] == pytest.approx(0.25)
    live = int((~world.all_terminated).sum()) * world.n_joint_goals * world.n_actions
    assert rows["live joint state"]["count"] == live and rows["all-terminated state (value 0)"]["beyond_tolerance"] == 0
    # The row "all" counts what the header counts: the live entries and the all-terminated ones.
    assert rows["all"]["count"] == values["compared"] == live + rows["all-terminated state (value 0)"]["count"]
    for reading in ("joint", "individual", "joint-at-next"):
        pair = rows[f"reachable joint goal ({reading} reading)"], rows[f"unreachable joint goal ({reading} reading)"]
        assert pair[0]["count"] + pair[1]["count"] == live
    assert values["beyond_listed_cap"] == 5 and len(values["beyond_listed"]) == 5
    first = values["beyond_listed"][0]
    assert first["abs_error"] == pytest.approx(0.25) and world.terminated[first["indices"][0]].any()
    status, out, _ = run_cli(capsys, "compare", tmp_path / "world.json", tmp_path / "theirs.npy")
    assert re.search(r"some agent terminated\s+\d+\s+" + str(wrong), out)


def test_the_penalty_paying_entries_are_those_a_penalty_moves_and_are_named_as_the_cause(tmp_path, capsys):
    from golemm_verify.core.diameter import default_penalty
    from golemm_verify.core.reachability import REACHABILITY_READINGS, entry_kinds
    from golemm_verify.core.solve import solve_wvf
    from golemm_verify.files.world_file import save_world
    from golemm_verify.interfaces.compare import PENALTY_KIND

    world, (m1, m2) = authors_grid()
    penalty = default_penalty(world, m1, m2)
    ours, stronger = (solve_wvf(world, m1, p).q for p in (penalty, penalty - 1000))
    moved = ours != stronger  # below the bound, a value moves with the penalty exactly where it pays it
    kinds = dict(entry_kinds(world, ("s", "g", "a"), readings=REACHABILITY_READINGS))
    assert (moved == kinds[PENALTY_KIND]).all() and moved.any()
    save_world(tmp_path / "world.json", world, [m1, m2])
    np.save(tmp_path / "theirs.npy", solve_wvf(world, m1, penalty - 1000, arithmetic="float").q)
    status, out, _ = run_cli(capsys, "compare", tmp_path / "world.json", tmp_path / "theirs.npy")
    assert status == 1 and "the likely cause is that their WVF was computed with another penalty" in out
    off_by_one = solve_wvf(world, m1, penalty, arithmetic="float").q - 0.01
    np.save(tmp_path / "theirs.npy", np.where(world.all_terminated[:, None, None], 0, off_by_one))
    status, out, _ = run_cli(capsys, "compare", tmp_path / "world.json", tmp_path / "theirs.npy")
    # One step reward (-0.01) lower everywhere: the goal convention is named, the penalty is not blamed.
    assert status == 1 and "another penalty" not in out and "goal_convention" in out


# ---------------------------------------------------------------------- point 4
def test_the_kit_checks_zero_shot_inference_and_names_task_start_and_entries():
    from golemm_verify.core.diameter import default_penalty
    from golemm_verify.core.solve import solve_wvf
    from golemm_verify.core.worlds import ring_world
    from golemm_verify.interfaces.testing import assert_zero_shot_optimal

    world = ring_world(n_agents=2, ring_size=4, goals=((0, 2), (1,)))  # the README's ring
    m1, m2 = Task.from_rewards(world, [[0, 0], [0]], name="M1"), Task.from_rewards(world, [[4, -4], [0]], name="M2")
    exact = solve_wvf(world, m1, default_penalty(world, m1, m2), arithmetic="float").q
    assert assert_zero_shot_optimal(world, exact, task=m1, other_tasks=[m2], atol=1e-9).ok
    weak = solve_wvf(world, m1, 0, arithmetic="float").q  # penalty 0: ending at the -4 goal looks free in M1
    with pytest.raises(AssertionError) as failure:
        assert_zero_shot_optimal(world, weak, task=m1, other_tasks=[m2], atol=1e-9)
    message = str(failure.value)
    assert "zero-shot policy FAIL for 1 of 1 task ('M2')" in message
    assert "task 'M2': zero-shot policy FAIL (10 of 28 live starts lose return)" in message
    # From (3, F), (0, F), M2: V* = (-1 + 4) + (-1 + 0) = 2 (agent 0 RIGHT to cell 0 and WAIT, agent 1 RIGHT
    # to cell 1 and WAIT); the inferred policy sends agent 0 LEFT to cell 2 and into -4: -5 - 1 = -6, lost 8.
    assert "worst from s=[[3, false], [0, false]]: return -6 instead of V* = 2 (lost 8)" in message
    # It came from Q-bar_M1(s, g = ((0, T), (1, T)), LEFT): with penalty 0 ending at cell 2 costs nothing, so
    # theirs is -1 - 1 = -2; exactly, agent 0 must walk back from cell 2 to cell 0: (-1 - 2) + (-1) = -4.
    assert ('at s=[[3, false], [0, false]] the inferred policy takes a=["LEFT", "RIGHT"] (Q~ = 2.0, won by '
            'g=[[0, true], [1, true]]: their Q-bar_M1 -2.0, exact -4)') in message


# ---------------------------------------------------------------------- point 8
@pytest.mark.parametrize("form", ["separate", "attached"])
def test_negative_values_work_with_and_without_an_equals_sign(tmp_path, capsys, form):
    def option(name, value):
        return [name, value] if form == "separate" else [f"{name}={value}"]

    status, out, err = run_cli(capsys, "export", "grid", "--width", 3, "--height", 2, "--goals", "0,0;2,1",
                               "--agents", 1, *option("--task-rewards", "-50,50"), *option("--step-reward", "-1/50"),
                               "--out", tmp_path / "w.json")
    assert status == 0, err
    doc = json.loads((tmp_path / "w.json").read_text())
    assert doc["tasks"][0]["goal_reward"] == [["-50", "50"]]
    assert doc["reward_bounds"] == {"r_min": "-50", "r_max": "50"}
    status, out, err = run_cli(capsys, "solve", "--world-file", tmp_path / "w.json", "--kind", "wvf",
                               *option("--penalty", "-100001/2"))
    assert status == 0, err
    assert "R~min    = -100001/2" in out


# ---------------------------------------------------------------------- point 11: the WVF paper's goal convention
def test_the_stay_then_step_convention_pays_every_goal_one_step_later(tmp_path, capsys):
    """Every episode of the 2020 convention is ours with one more step (STAY into the last state) before the
    goal pays: V_2020(s) = V_ours(s) + step reward on every free-cell state, and V_2020 = R_hat(g) on (g, last)."""
    from golemm_verify.core.worlds.grid import grid_joint_state_count

    kwargs = dict(width=4, height=3, goals=[(0, 0), (3, 2)], n_agents=1, walls=[(1, 1)])
    ours, theirs = grid_world(**kwargs), grid_world(**kwargs, goal_convention="stay-then-step")
    assert theirs.n_states == ours.n_states + 2 == grid_joint_state_count(4, 3, [(0, 0), (3, 2)], 1, [(1, 1)],
                                                                           goal_convention="stay-then-step")
    v_ours = solve_task(ours, grid_task(ours, 0b01)).v
    v_theirs = solve_task(theirs, grid_task(theirs, 0b01)).v
    for s in range(ours.n_states):
        label = ours.state_label(s)
        if not ours.all_terminated[s]:
            assert v_theirs[theirs.state_index(label)] == v_ours[s] + Fraction(-1, 100)
    assert v_theirs[theirs.state_index([(0, 0, "last")])] == 10
    assert v_theirs[theirs.state_index([(3, 2, "last")])] == -10
    two = grid_world(width=3, height=3, goals=[(0, 0), (2, 2)], n_agents=2, goal_convention="stay-then-step")
    assert two.n_states == grid_joint_state_count(3, 3, [(0, 0), (2, 2)], 2, goal_convention="stay-then-step")
    status, out, err = run_cli(capsys, "export", "grid", "--width", 3, "--height", 2, "--goals", "0,0;2,1",
                               "--agents", 1, "--goal-convention", "stay-then-step", "--out", tmp_path / "w.json")
    assert status == 0 and "goal_convention='stay-then-step'" in out
    with pytest.raises(Exception, match="goal_convention must be one of"):
        grid_world(goal_convention="later")


def test_export_numbers_several_desirable_tasks(tmp_path, capsys):
    status, out, _ = run_cli(capsys, "export", "grid", "--width", 3, "--height", 2, "--goals", "0,0;2,1",
                             "--task-rewards", "1,1", "--desirable", 1, "--desirable", 2, "--out", tmp_path / "w.json")
    assert status == 0 and [t["name"] for t in json.loads((tmp_path / "w.json").read_text())["tasks"]] == \
        ["M1", "M2", "M3"]


def test_the_file_format_examples_run():
    """docs/file-format.md's one-agent examples (labels, conventions, a step function) run as written."""
    import doctest
    from pathlib import Path

    doc = Path(__file__).resolve().parents[1] / "docs" / "file-format.md"
    result = doctest.testfile(str(doc), module_relative=False, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted >= 10 and result.failed == 0


# ---------------------------------------------------------------------- progress of long runs
class _Terminal:
    """A stderr that says it is a terminal, so that the progress bar is shown."""

    def __init__(self):
        self.text = []

    def isatty(self):
        return True

    def write(self, text):
        self.text.append(text)

    def flush(self):
        pass


def test_compare_shows_progress_on_a_terminal_only(tmp_path, capsys, monkeypatch):
    from golemm_verify.cli import main
    from golemm_verify.core.diameter import default_penalty
    from golemm_verify.core.solve import solve_wvf
    from golemm_verify.files.world_file import save_world

    world, (m1, m2) = authors_grid()
    save_world(tmp_path / "world.json", world, [m1, m2])
    np.save(tmp_path / "theirs.npy", solve_wvf(world, m1, default_penalty(world, m1, m2), arithmetic="float").q)
    argv = ["compare", str(tmp_path / "world.json"), str(tmp_path / "theirs.npy")]
    terminal = _Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    assert main(argv) == 0
    shown = "".join(terminal.text)
    assert "compare" in shown and "/2 [" in shown  # tqdm may skip the last refresh (mininterval) on a fast run
    terminal.text.clear()
    assert main([*argv, "--no-progress"]) == 0 and "".join(terminal.text) == ""
    monkeypatch.undo()
    capsys.readouterr()
    assert main(argv) == 0 and capsys.readouterr().err == ""


def test_goal_subsets_of_v_tables_and_world_policies():
    from golemm_verify.core.diameter import default_penalty
    from golemm_verify.core.solve import solve_wvf
    from golemm_verify.files.answers import IndexMap, answer_from_array
    from golemm_verify.interfaces.compare import judge

    world, (m1, m2) = authors_grid()
    kept = np.array(distinct_cell_goals(world))
    penalty = default_penalty(world, m1, m2)
    exact = solve_wvf(world, m1, penalty)
    subset = IndexMap(goals=kept)
    v = answer_from_array(world, exact.v[:, kept], kind="wvf_v", index_map=subset)
    j = judge(world, m1, v, penalty=penalty)
    assert j.ok and j.values.compared == world.n_states * len(kept)
    policy = np.argmax(exact.q_raw, axis=2)[:, kept]
    answer = answer_from_array(world, policy, kind="wvf_policy", index_map=subset)
    j = judge(world, m1, answer, penalty=penalty)
    live = int((~world.all_terminated).sum())
    assert j.ok and j.policies[0].starts == live * len(kept)
    policy[:, 0] = world.action_index(["N", "N"])  # never terminates from most starts
    j = judge(world, m1, answer_from_array(world, policy, kind="wvf_policy", index_map=subset), penalty=penalty)
    assert not j.ok and {e["index"][1] for e in j.policies[0].return_lost} == {int(kept[0])}


def test_a_long_answer_with_a_goal_outside_the_subset_is_refused(tmp_path):
    from golemm_verify.files.answers import AnswerFileError, load_answer, load_index_map

    world, _ = authors_grid()
    kept = distinct_cell_goals(world)
    index_map = load_index_map(index_map_file(tmp_path, world, kept), world)
    left_out = next(g for g in range(world.n_joint_goals) if g not in kept)
    entries = [{"s": 0, "g": [list(x) for x in world.joint_goal_label(left_out)], "a": 0, "value": 0}]
    (tmp_path / "a.json").write_text(json.dumps({"kind": "wvf", "entries": entries}))
    with pytest.raises(AnswerFileError, match=r"entries\[0\]: names the joint goal .* which the index map .*map\.json "
                                              r"leaves out of its goal subset"):
        load_answer(tmp_path / "a.json", world, index_map=index_map)


# ---------------------------------------------------------------------- the subset statement, as a property
def harmless_subset(world):
    """Drop joint goals one by one while the report finds none left out reachable under the joint reading."""
    from golemm_verify.interfaces.compare import goal_subset_report

    kept = list(range(world.n_joint_goals))
    for g in range(world.n_joint_goals):
        trial = [k for k in kept if k != g]
        if trial and not goal_subset_report(world, np.array(trial))["reachable_left_out"]["joint"]:
            kept = trial
    return np.array(kept)


def test_a_subset_stated_harmless_keeps_theorems_1_and_5_on_the_exact_wvf():
    """Over a subset the report calls harmless, the exact WVF's retrieval and zero-shot inference stay optimal
    (exactly); dropping one more kept goal breaks them in generated worlds (the statement is not vacuous)."""
    from hypothesis import given, settings

    from golemm_verify.core.diameter import default_penalty
    from golemm_verify.core.solve import solve_wvf
    from golemm_verify.files.answers import IndexMap, answer_from_array
    from golemm_verify.instances.strategies import instances
    from golemm_verify.interfaces.compare import judge

    seen = {"left_out": 0, "broken": 0}

    def verdict(inst, exact, kept, penalty):
        answer = answer_from_array(inst.world, exact[:, kept, :], kind="wvf", index_map=IndexMap(goals=kept))
        return judge(inst.world, inst.task, answer, penalty=penalty, other_tasks=[inst.other_task])

    @settings(max_examples=60, database=None, deadline=None, derandomize=True)
    @given(instances(max_agents=2))
    def check(inst):
        kept = harmless_subset(inst.world)
        penalty = default_penalty(inst.world, inst.task, inst.other_task)
        exact = solve_wvf(inst.world, inst.task, penalty).q
        j = verdict(inst, exact, kept, penalty)
        assert j.ok, (kept, [p.return_lost for p in j.policies], [z.policy.return_lost for z in j.zero_shot])
        seen["left_out"] += len(kept) < inst.world.n_joint_goals
        if len(kept) > 1:
            seen["broken"] += not verdict(inst, exact, kept[1:], penalty).ok

    check()
    assert seen["left_out"] >= 5 and seen["broken"] >= 1, seen
