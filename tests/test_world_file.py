"""World and solution files (golemm_verify.files.world_file, docs/file-format.md)."""

from __future__ import annotations

import json
import os
from fractions import Fraction

import numpy as np
import pytest

from golemm_verify.core.errors import (
    GoalNotAbsorbingError,
    InvalidWorldError,
    NonNegativeCycleError,
    TransitionOutOfRangeError,
    WorldFileError,
)
from golemm_verify.core.solve import solve_task, solve_wvf
from golemm_verify.core.world import RewardBounds, Task, World
from golemm_verify.core.worlds import grid_task, grid_world, random_world, ring_world
from golemm_verify.files.world_file import (
    SOLUTION_FORMAT,
    WORLD_FORMAT,
    WORLD_KEYS,
    dumps_world,
    load_solution,
    load_world,
    read_world_file,
    save_solution,
    save_world,
    world_to_dict,
)


# ====================================================================== helpers
def tiny_world(**overrides) -> World:
    """One agent, local states 'start' -> 'goal' (a goal), one action."""
    tables = dict(
        name="tiny",
        local_states=[("start", "goal")],
        actions=[("go",)],
        goals=[(1,)],
        joint_states=[[0], [1]],
        next_state=[[1], [1]],
        background_reward=[[["-1/3"]], [[0]]],
    )
    tables.update(overrides)
    return World.from_tables(**tables)


def assert_same_world(a: World, b: World) -> None:
    assert a.name == b.name
    assert a.description == b.description
    assert a.homogeneous == b.homogeneous
    assert a.local_states == b.local_states
    for la, lb in zip(a.local_states, b.local_states, strict=True):
        assert [type(x) for x in la] == [type(x) for x in lb]  # tuples stay tuples, bools bools
    assert a.actions == b.actions
    assert a.goals == b.goals
    np.testing.assert_array_equal(a.joint_states, b.joint_states)
    np.testing.assert_array_equal(a.next_state, b.next_state)
    assert (a.background_reward == b.background_reward).all()


def write_doc(path, doc) -> None:
    path.write_text(json.dumps(doc))


@pytest.fixture
def ring_doc(tmp_path):
    """A valid world document (dict) of a small ring world with one task."""
    world = ring_world(n_agents=2, ring_size=3, goals=((0,), (1, 2)))
    task = Task.from_rewards(world, [[1], [2, -3]], name="t")
    return world_to_dict(world, [task])


def load_doc(tmp_path, doc):
    path = tmp_path / "w.json"
    write_doc(path, doc)
    return load_world(path)


# ====================================================================== round trips
WORLDS = {
    "ring": lambda: ring_world(n_agents=2, ring_size=4, goals=((0,), (1, 3))),
    "shared-ring": lambda: ring_world(
        n_agents=2, ring_size=4, shared_ring=True, step_reward="-1/7"
    ),
    "grid": lambda: grid_world(width=4, height=3, goals=[(3, 2), (0, 0), (1, 2)], walls=[(1, 1)]),
    "grid-random-goals": lambda: grid_world(width=4, height=4, goals=3, seed=5),
    "random-coupled": lambda: random_world(n_agents=2, n_local_states=4, goals_per_agent=2, seed=1),
    "random-uncoupled": lambda: random_world(
        n_agents=3, n_local_states=3, coupled=False, seed=2, reward_choices=("-1/2", "-3")
    ),
}


@pytest.mark.parametrize("kind", sorted(WORLDS))
def test_round_trip_world_and_tasks(tmp_path, kind):
    world = WORLDS[kind]()
    tasks = [
        Task.background(world),
        Task.from_rewards(
            world,
            [[Fraction(k + 1, 3) * (-1) ** k for k in range(len(g))] for g in world.goals],
            name="mixed",
        ),
    ]
    path = save_world(tmp_path / "world.json", world, tasks)
    loaded, loaded_tasks = load_world(path)
    assert_same_world(world, loaded)
    assert loaded_tasks == tasks


def test_round_trip_grid_task_and_bounds(tmp_path):
    world = grid_world(width=3, height=3, goals=[(0, 0), (2, 2)])
    task = grid_task(world, 0b01)
    bounds = RewardBounds("-20", "15")
    path = save_world(tmp_path / "g.json", world, [task], bounds=bounds)
    wf = read_world_file(path)
    assert_same_world(world, wf.world)
    assert wf.tasks == [task]
    assert (wf.bounds.r_min, wf.bounds.r_max) == (Fraction(-20), Fraction(15))
    assert wf.version == 1


def test_file_is_documented_json(tmp_path):
    world = grid_world(width=3, height=3, goals=[(0, 0), (2, 2)])
    path = save_world(tmp_path / "g.json", world, [grid_task(world, 1)])
    doc = json.loads(path.read_text())
    assert doc["format"] == WORLD_FORMAT and doc["version"] == 1
    assert set(WORLD_KEYS) <= set(doc)
    assert doc["local_states"][0][0] == [0, 0, False]  # tuple label stored as a list
    assert doc["goals"][0] == [[0, 0, True], [2, 2, True]]  # goals as labels
    assert doc["background_reward"][0][0] == ["-1/100", "-1/100"]  # exact rational strings
    assert doc["tasks"][0] == {"name": "desirable=10", "goal_reward": [["10", "-10"]] * 2}
    assert len(doc["joint_states"]) == world.n_states
    assert np.shape(doc["next_state"]) == (world.n_states, world.n_actions)


def test_round_trip_huge_rationals(tmp_path):
    """Numerators beyond int64 survive (object arrays in the World)."""
    world = tiny_world(background_reward=[[[Fraction(-(10**30), 7)]], [[0]]])
    assert world.reward_numerator.dtype == object
    task = Task.from_rewards(world, [[Fraction(10**25, 3)]], name="huge")
    loaded, tasks = load_world(save_world(tmp_path / "h.json", world, [task]))
    assert loaded.background_reward[0, 0, 0] == Fraction(-(10**30), 7)
    assert tasks == [task]


def test_goals_out_of_order_reorder_task_rewards(tmp_path, ring_doc):
    """goals[i] may list labels in any order; task rewards follow that order."""
    doc = json.loads(json.dumps(ring_doc))
    doc["goals"][1] = doc["goals"][1][::-1]  # [(2, True), (1, True)]
    doc["tasks"][0]["goal_reward"][1] = doc["tasks"][0]["goal_reward"][1][::-1]
    world, tasks = load_doc(tmp_path, doc)
    assert [world.local_states[1][g] for g in world.goals[1]] == [(1, True), (2, True)]
    assert tasks[0].goal_reward[1] == (Fraction(2), Fraction(-3))


def test_integer_rewards_are_accepted(tmp_path, ring_doc):
    doc = json.loads(json.dumps(ring_doc))
    doc["tasks"][0]["goal_reward"] = [[5], [1, 0]]
    _, tasks = load_doc(tmp_path, doc)
    assert tasks[0].goal_reward == ((Fraction(5),), (Fraction(1), Fraction(0)))


# ====================================================================== overwriting and atomicity
def test_identical_save_is_a_no_op(tmp_path):
    world = ring_world(n_agents=2, ring_size=3)
    path = save_world(tmp_path / "w.json", world)
    before = os.stat(path)
    save_world(path, world)  # same content: nothing happens
    after = os.stat(path)
    assert (before.st_ino, before.st_mtime_ns) == (after.st_ino, after.st_mtime_ns)


def test_no_silent_overwrite(tmp_path):
    path = tmp_path / "w.json"
    save_world(path, ring_world(n_agents=2, ring_size=3))
    original = path.read_bytes()
    other = ring_world(n_agents=2, ring_size=4)
    with pytest.raises(WorldFileError, match=r"w\.json: already exists with different contents"):
        save_world(path, other)
    assert path.read_bytes() == original
    save_world(path, other, overwrite=True)
    assert load_world(path)[0].n_states == other.n_states


def test_unrelated_file_is_not_overwritten(tmp_path):
    path = tmp_path / "notes.json"
    path.write_text("my notes")
    with pytest.raises(WorldFileError, match="refusing to overwrite"):
        save_world(path, ring_world(n_agents=2, ring_size=3))
    assert path.read_text() == "my notes"


def test_atomic_write_leaves_no_temp_files(tmp_path):
    world = grid_world(width=3, height=3, goals=[(0, 0), (2, 2)])
    save_world(tmp_path / "a.json", world)
    save_world(tmp_path / "a.json", world, [grid_task(world, 3)], overwrite=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json"]


def test_failed_write_keeps_old_file_and_removes_temp(tmp_path, monkeypatch):
    path = tmp_path / "a.json"
    save_world(path, ring_world(n_agents=2, ring_size=3))
    original = path.read_bytes()

    def broken_replace(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(WorldFileError, match="cannot write the world file: No space left"):
        save_world(path, ring_world(n_agents=2, ring_size=4), overwrite=True)
    assert path.read_bytes() == original
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json"]


def test_missing_directory(tmp_path):
    with pytest.raises(WorldFileError, match="directory .* does not exist"):
        save_world(tmp_path / "no" / "w.json", ring_world(n_agents=2, ring_size=3))


def test_unstorable_label():
    world = tiny_world(local_states=[(frozenset({1}), "goal")])
    with pytest.raises(WorldFileError, match="has type frozenset"):
        world_to_dict(world)


def test_dumps_is_deterministic(ring_doc):
    assert dumps_world(ring_doc) == dumps_world(json.loads(dumps_world(ring_doc)))


# ====================================================================== load errors
def test_not_json(tmp_path):
    path = tmp_path / "w.json"
    path.write_text("{not json")
    with pytest.raises(WorldFileError, match=r"w\.json: is not a JSON world file"):
        load_world(path)


def test_missing_file(tmp_path):
    with pytest.raises(WorldFileError, match="cannot read: No such file"):
        load_world(tmp_path / "absent.json")


def test_not_an_object(tmp_path):
    with pytest.raises(WorldFileError, match="must hold a JSON object, got"):
        load_doc(tmp_path, [1, 2])


def test_wrong_format_id(tmp_path, ring_doc):
    ring_doc["format"] = "something-else"
    with pytest.raises(
        WorldFileError, match="format id is 'something-else', expected 'golemm-verify/world'"
    ):
        load_doc(tmp_path, ring_doc)


@pytest.mark.parametrize("version", [2, "1", True, 0])
def test_unknown_version(tmp_path, ring_doc, version):
    ring_doc["version"] = version
    with pytest.raises(WorldFileError, match=r"unknown version .* \(this reader knows 1\)"):
        load_doc(tmp_path, ring_doc)


@pytest.mark.parametrize("key", WORLD_KEYS)
def test_missing_key(tmp_path, ring_doc, key):
    del ring_doc[key]
    with pytest.raises(WorldFileError, match=f"missing key '{key}'"):
        load_doc(tmp_path, ring_doc)


@pytest.mark.parametrize("key", ["discount", "goal", "reward_denominator"])
def test_unknown_key_is_refused_not_ignored(tmp_path, ring_doc, key):
    ring_doc[key] = 0.9
    with pytest.raises(WorldFileError, match=f"unknown key\\(s\\) '{key}': a version-1 world file has only"):
        load_doc(tmp_path, ring_doc)


def test_unknown_task_key_is_refused(tmp_path, ring_doc):
    ring_doc["tasks"][0]["discount"] = 0.9
    with pytest.raises(WorldFileError, match=r"unknown key\(s\) 'discount': tasks\[0\] has only 'name', 'goal_reward'"):
        load_doc(tmp_path, ring_doc)


BAD_VALUES = [
    # (key, path into the document or None for the key itself, bad value, message regex)
    ("name", None, 3, r"key 'name' must be a string, got 3"),
    ("description", None, ["x"], r"key 'description' must be a string, got \['x'\]"),
    ("homogeneous", None, "yes", r"key 'homogeneous' must be true or false, got 'yes'"),
    ("local_states", None, "abc", r"key 'local_states' must be a list with one list per agent"),
    ("local_states", None, [], r"key 'local_states' must be a non-empty list"),
    (
        "actions",
        None,
        [["LEFT"]],
        r"key 'actions' must be a list with one list per agent \(2 agents\)",
    ),
    (
        "actions",
        0,
        ["LEFT", 7, "WAIT"],
        r"key 'actions\[0\]' must be a non-empty list of action names",
    ),
    (
        "goals",
        None,
        [[[0, True]]],
        r"key 'goals' must be a list with one list per agent \(2 agents\)",
    ),
    (
        "goals",
        0,
        [[7, True]],
        r"key 'goals\[0\]' names \[7, True\], which is not a label of local_states\[0\]",
    ),
    (
        "joint_states",
        None,
        "rows",
        r"key 'joint_states' must be a \? x 2 table of integers, got 'rows'",
    ),
    (
        "joint_states",
        None,
        [[0, 1], [0]],
        r"key 'joint_states' must be a \? x 2 table of integers \(rows of equal length\)",
    ),
    (
        "joint_states",
        None,
        [[0, 1, 2]],
        r"key 'joint_states' must be a \? x 2 table of integers, "
        r"got shape \(1, 3\): \[\[0, 1, 2\]\]",
    ),
    (
        "joint_states",
        None,
        [[0, 1.5]] * 2,
        r"key 'joint_states' must be .*got a table containing 1\.5",
    ),
    (
        "joint_states",
        None,
        [[0, 2**64], [0, 1]],
        r"key 'joint_states' must be .*got a table containing 18446744073709551616",
    ),
    (
        "joint_states",
        None,
        [[0, 2**63], [0, 1]],
        r"key 'joint_states' must be .*got a table containing 9223372036854775808",
    ),
    (
        "next_state",
        None,
        [[0]],
        r"key 'next_state' must be a 20 x 9 table of integers, got shape \(1, 1\)",
    ),
    (
        "background_reward",
        None,
        [[["-1"]]],
        r"key 'background_reward' must be a 20 x 9 x 2 \(S x A x n\) table of rational "
        r"strings, got shape \(1, 1, 1\)",
    ),
    (
        "background_reward",
        (0, 0, 0),
        "minus one",
        r"key 'background_reward' must be an exact rational string such as "
        r"\"-1/100\".*got 'minus one'",
    ),
    (
        "background_reward",
        (0, 0, 0),
        -0.5,
        r"key 'background_reward' must be an exact rational string .*got -0\.5",
    ),
    (
        "background_reward",
        (0, 0, 0),
        "1/0",
        r"key 'background_reward' must be an exact rational string .*got '1/0'",
    ),
    ("tasks", None, {"name": "t"}, r"key 'tasks' must be a list of tasks"),
    ("tasks", 0, "t", r"key 'tasks\[0\]' must be an object"),
    ("tasks", 0, {"name": "t"}, r"missing key 'tasks\[0\]\.goal_reward'"),
    (
        "tasks",
        0,
        {"name": 1, "goal_reward": [["1"], ["1", "1"]]},
        r"key 'tasks\[0\]\.name' must be a string, got 1",
    ),
    (
        "tasks",
        0,
        {"name": "t", "goal_reward": [["1"], ["1"]]},
        r"key 'tasks\[0\]\.goal_reward' must be one list of terminal rewards per agent "
        r"with \[1, 2\] entries",
    ),
    (
        "tasks",
        0,
        {"name": "t", "goal_reward": [["1"], ["1", True]]},
        r"key 'tasks\[0\]\.goal_reward\[1\]' must be an exact rational string .*got True",
    ),
    (
        "reward_bounds",
        None,
        {"r_min": "-1"},
        r"key 'reward_bounds' must be an object \{\"r_min\": \.\.\., \"r_max\": \.\.\.\}",
    ),
    (
        "reward_bounds",
        None,
        {"r_min": "-1", "r_max": "x"},
        r"key 'reward_bounds\.r_max' must be an exact rational string",
    ),
]


@pytest.mark.parametrize(("key", "where", "value", "message"), BAD_VALUES)
def test_bad_values_name_key_and_value(tmp_path, ring_doc, key, where, value, message):
    if where is None:
        ring_doc[key] = value
    elif isinstance(where, tuple):
        target = ring_doc[key]
        for k in where[:-1]:
            target = target[k]
        target[where[-1]] = value
    else:
        ring_doc[key][where] = value
    with pytest.raises(WorldFileError, match=message) as info:
        load_doc(tmp_path, ring_doc)
    assert "w.json: " in str(info.value)  # every message names the file


def test_duplicate_label(tmp_path, ring_doc):
    ring_doc["local_states"][0][1] = ring_doc["local_states"][0][0]
    with pytest.raises(
        WorldFileError, match=r"key 'local_states\[0\]' lists the label \[0, False\] twice"
    ):
        load_doc(tmp_path, ring_doc)


def test_object_label_refused(tmp_path, ring_doc):
    ring_doc["local_states"][0][0] = {"cell": 0}
    with pytest.raises(
        WorldFileError,
        match=r"key 'local_states\[0\]' must be a list of labels \(no JSON objects\)",
    ):
        load_doc(tmp_path, ring_doc)


def test_bounds_that_exclude_a_reward(tmp_path, ring_doc):
    from golemm_verify.core.errors import RewardBoundsError

    ring_doc["reward_bounds"] = {"r_min": "-1", "r_max": "1"}  # task pays 2 and -3
    with pytest.raises(RewardBoundsError, match="outside"):
        load_doc(tmp_path, ring_doc)


# ====================================================================== validation errors propagate
def test_transition_out_of_range_propagates(tmp_path, ring_doc):
    ring_doc["next_state"][0][0] = 99
    with pytest.raises(TransitionOutOfRangeError, match=r"next_state\[0, 0\] = 99"):
        load_doc(tmp_path, ring_doc)


def test_goal_not_absorbing_propagates(tmp_path, ring_doc):
    world = ring_world(n_agents=2, ring_size=3, goals=((0,), (1, 2)))
    s = int(np.flatnonzero(world.terminated[:, 0] & ~world.terminated[:, 1])[0])
    leaving = int(np.flatnonzero(world.joint_states[:, 0] != world.joint_states[s, 0])[0])
    ring_doc["next_state"][s][0] = leaving
    with pytest.raises(GoalNotAbsorbingError, match="goals are not absorbing"):
        load_doc(tmp_path, ring_doc)


def test_nonnegative_cycle_propagates(tmp_path, ring_doc):
    ring_doc["background_reward"] = [
        [["1/2" if r != "0" else "0" for r in row] for row in s]
        for s in ring_doc["background_reward"]
    ]
    with pytest.raises(NonNegativeCycleError) as info:
        load_doc(tmp_path, ring_doc)
    assert not isinstance(info.value, WorldFileError)
    assert isinstance(info.value, InvalidWorldError)


# ====================================================================== solutions
def _grid():
    world = grid_world(width=3, height=3, goals=[(0, 0), (2, 2)])
    return world, grid_task(world, 0b10)


@pytest.mark.parametrize("arithmetic", ["exact", "float"])
@pytest.mark.parametrize("kind", ["task", "wvf"])
def test_solution_round_trip(tmp_path, arithmetic, kind):
    world, task = _grid()
    if kind == "task":
        sol = solve_task(world, task, arithmetic=arithmetic)
    else:
        sol = solve_wvf(world, task, Fraction(-4181, 100), arithmetic=arithmetic)
    path = save_solution(tmp_path / "s.npz", sol)
    loaded = load_solution(path)
    assert (loaded.kind, loaded.arithmetic, loaded.sweeps) == (kind, arithmetic, sol.sweeps)
    assert loaded.denominator == sol.denominator
    assert loaded.penalty == (None if kind == "task" else Fraction(-4181, 100))
    assert loaded.q_raw.dtype == sol.q_raw.dtype
    np.testing.assert_array_equal(loaded.q_raw, sol.q_raw)
    np.testing.assert_array_equal(loaded.v_raw, sol.v_raw)
    np.testing.assert_array_equal(loaded.joint_goals, world.joint_goals)
    assert loaded.task == task
    assert_same_world(world, loaded.world)
    again = loaded.to_solution()
    assert type(again) is type(sol)
    assert (again.v == sol.v).all()
    archive = np.load(path)
    assert str(archive["format"]) == SOLUTION_FORMAT and int(archive["version"]) == 1
    assert json.loads(str(archive["world"]))["tasks"][0]["name"] == task.name


def test_solution_big_integers_stored_as_decimal_strings(tmp_path):
    world = tiny_world(background_reward=[[[-(10**19)]], [[0]]])
    task = Task.from_rewards(world, [[10**19]])
    sol = solve_task(world, task, arithmetic="exact")
    assert sol.q_raw.dtype == object
    path = save_solution(tmp_path / "big.npz", sol)
    archive = np.load(path)
    assert str(archive["raw_encoding"]) == "decimal" and archive["q_raw"].dtype.kind == "U"
    loaded = load_solution(path)
    assert loaded.q_raw.dtype == object
    assert [int(x) for x in loaded.q_raw.ravel()] == [int(x) for x in sol.q_raw.ravel()]


def test_solution_not_overwritten(tmp_path):
    world, task = _grid()
    path = save_solution(tmp_path / "s.npz", solve_task(world, task))
    before = path.read_bytes()
    with pytest.raises(WorldFileError, match=r"s\.npz: already exists; refusing to overwrite"):
        save_solution(path, solve_task(world, task, arithmetic="float"))
    assert path.read_bytes() == before
    save_solution(path, solve_task(world, task, arithmetic="float"), overwrite=True)
    assert load_solution(path).arithmetic == "float"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.npz"]


def _rewrite(path, **changes):
    arrays = dict(np.load(path))
    for k, v in changes.items():
        if v is None:
            del arrays[k]
        else:
            arrays[k] = v
    np.savez(path, **arrays)


def test_solution_load_errors(tmp_path):
    world, task = _grid()
    good = save_solution(tmp_path / "good.npz", solve_wvf(world, task, -5000))

    junk = tmp_path / "junk.npz"
    junk.write_text("hello")
    with pytest.raises(WorldFileError, match=r"junk\.npz: is not a \.npz solution file"):
        load_solution(junk)

    with pytest.raises(WorldFileError, match="cannot read: no such file"):
        load_solution(tmp_path / "absent.npz")

    cases = [
        ({"kind": None}, r"missing key 'kind'"),
        ({"format": np.array("other")}, r"format id is 'other', expected 'golemm-verify/solution'"),
        ({"version": np.array(7)}, r"unknown version 7"),
        ({"kind": np.array("policy")}, r"key 'kind' must be \"task\" or \"wvf\", got 'policy'"),
        (
            {"q_raw": np.zeros((2, 2), dtype=np.int64)},
            r"key 'q_raw' must be an array of shape \(106, 4, 25\)",
        ),
        (
            {"v_raw": np.zeros((106, 4))},
            r"key 'v_raw' must be an array matching raw_encoding 'int64'",
        ),
        ({"denominator": np.array("-3")}, r"key 'denominator' must be a positive integer"),
        ({"world": np.array("{}")}, r"\(embedded world\): missing key 'format'"),
    ]
    for k, (change, message) in enumerate(cases):
        path = tmp_path / f"bad{k}.npz"
        path.write_bytes(good.read_bytes())
        _rewrite(path, **change)
        with pytest.raises(WorldFileError, match=message):
            load_solution(path)


def test_docs_example_loads(tmp_path):
    """The example in docs/file-format.md is a valid world file."""
    import pathlib
    import re

    doc = pathlib.Path(__file__).resolve().parents[1] / "docs" / "file-format.md"
    example = re.search(r"```json\n(.*?)```", doc.read_text(), re.S).group(1)
    path = tmp_path / "ring.json"
    path.write_text(example)
    wf = read_world_file(path)
    assert wf.world.n_states == 3 and wf.world.local_states[0][2] == (0, True)
    assert wf.tasks[0].goal_reward == ((Fraction(5, 2),),)
    assert (wf.bounds.r_min, wf.bounds.r_max) == (-1, Fraction(5, 2))
