"""Hostile input (issue 7): every malformed, ambiguous or oversized input is refused with a named error.

Each test names the defect of the issue it pins.  Inputs that used to hang or
exhaust memory run in a child process with a wall-clock timeout and an address
space limit, so that a regression fails the test instead of the machine.
"""

from __future__ import annotations

import io
import json
import signal
import subprocess
import sys
import time
import tracemalloc
import zipfile
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from proc_util import alive, children

from golemm_verify.cli import main
from golemm_verify.core.arithmetic import float_error_bound, parse_rational_text
from golemm_verify.core.errors import GolemmError, InvalidWorldError, WorldFileError
from golemm_verify.core.solve import solve_task
from golemm_verify.core.world import Task
from golemm_verify.core.worlds import ring_world
from golemm_verify.files.world_file import (
    load_solution,
    loads_world,
    read_world_file,
    save_solution,
    save_world,
    world_to_dict,
)
from golemm_verify.instances import strategies as gs

ROOT = Path(__file__).resolve().parents[1]
#: Address-space limit of a child process (bytes): far below what the old code allocated.
CHILD_MEMORY = 1536 * 2**20


def ring_doc() -> dict:
    world = ring_world(n_agents=1, ring_size=2, goals=((0,),))
    return world_to_dict(world, [Task.from_rewards(world, [[1]], name="t")])


def write_doc(path: Path, doc) -> Path:
    path.write_text(json.dumps(doc) if not isinstance(doc, str) else doc)
    return path


def run(capsys, argv):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


# ====================================================================== defect 3: hangs and memory bombs
@pytest.mark.parametrize("text", ["-1e100000000", "1e-100000000", "7" * 500, "1/" + "3" * 300])
def test_rationals_are_bounded(text):
    start = time.perf_counter()
    with pytest.raises(GolemmError, match="limit"):
        parse_rational_text(text)
    assert time.perf_counter() - start < 2  # a hang guard: the unbounded parse takes minutes


def test_bounded_rationals_still_read_every_ordinary_form():
    # by hand: -2.5e-3 = -25/10000 = -1/400; "1e300" has 301 digits
    assert parse_rational_text(" -2.5e-3 ") == Fraction(-1, 400)
    assert parse_rational_text("-3/4") == Fraction(-3, 4)
    assert parse_rational_text("1e300") == 10**300
    for junk in ("", "1/0", "nan", "inf", "1_0", "0x10", "1.5/2"):
        with pytest.raises(GolemmError):
            parse_rational_text(junk)


#: Command lines that used to hang or exhaust memory: (name, argv, exit status, phrases of the message).
CHILD_CASES = [
    ("penalty exponent", ["solve", "--world", "ring", "--penalty=-1e100000000"], 2, ["exponent 100000000"]),
    ("task-rewards exponent", ["solve", "--world", "ring", "--task-rewards=-1e100000000"], 2, ["exponent"]),
    ("step-reward exponent", ["solve", "--world", "ring", "--step-reward=-1e100000000"], 2, ["exponent"]),
    ("world-file exponent", ["solve", "--world-file", "{tmp}/exponent.json"], 2,
     ["background_reward", "exponent 100000000"]),
    ("grid 1000x1000", ["solve", "--world", "grid", "--width", "1000", "--height", "1000"], 2,
     ["exceed the limit of 2,000,000"]),
    ("grid 100000x100000", ["solve", "--world", "grid", "--width", "100000", "--height", "100000"], 2,
     ["exceed the limit of 2,000,000"]),
    ("ring 10^9", ["solve", "--world", "ring", "--ring-size", "1000000000"], 2, ["exceed the limit"]),
    ("shared ring 10^9", ["solve", "--world", "ring", "--ring-size", "1000000000", "--shared-ring"], 2,
     ["exceed the limit"]),
    ("26 agents, task", ["solve", "--world-file", "{tmp}/many26.json", "--kind", "task"], 0, []),
    ("40 agents, task", ["solve", "--world-file", "{tmp}/many40.json", "--kind", "task"], 0, []),
    ("40 agents, wvf", ["solve", "--world-file", "{tmp}/many40.json"], 2, ["joint goals", "--memory-budget"]),
    ("/dev/zero", ["solve", "--world-file", "/dev/zero"], 2, ["/dev/zero", "is a character device, not a regular"]),
]

_DRIVER = """
import contextlib, io, json, resource, sys, time
resource.setrlimit(resource.RLIMIT_AS, ({memory}, {memory}))
from golemm_verify.cli import main
out = {{}}
for name, argv in json.loads(sys.argv[1]):
    err, std = io.StringIO(), io.StringIO()
    start = time.perf_counter()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(std):
        try:
            code = main(argv)
        except BaseException as exc:
            code = 'crashed: ' + type(exc).__name__
    out[name] = [code, err.getvalue(), std.getvalue(), time.perf_counter() - start]
print(json.dumps(out))
"""


def test_no_hang_no_memory_bomb(tmp_path):
    """Every :data:`CHILD_CASES` command, in one child process (1.5 GiB address space, 120 s in all)."""
    tmp = tmp_path
    doc = ring_doc()
    doc["background_reward"][0][0][0] = "-1e100000000"
    write_doc(tmp / "exponent.json", doc)
    write_doc(tmp / "many26.json", many_agents_doc(26))
    write_doc(tmp / "many40.json", many_agents_doc(40))
    cases = [(name, [a.format(tmp=tmp) for a in argv]) for name, argv, _, _ in CHILD_CASES]
    proc = subprocess.run([sys.executable, "-c", _DRIVER.format(memory=CHILD_MEMORY), json.dumps(cases)],
                          capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    results = json.loads(proc.stdout.strip().splitlines()[-1])
    failures = []
    for name, _, status, phrases in CHILD_CASES:
        code, err, out, seconds = results[name]
        lines = err.strip().splitlines()
        ok = code == status and seconds < 15 and all(phrase in err for phrase in phrases)
        ok = ok and (status == 0 or len(lines) == 1 or lines[0].startswith("usage:"))
        if name.endswith("task"):  # by hand: every agent goes to its first goal in one step, reward 1 each
            ok = ok and f"V*(s) = {name.split()[0]}" in out
        if not ok:
            failures.append((name, code, round(seconds, 1), err[-500:]))
    assert failures == []


def test_exact_grid_count_without_listing_cells():
    from golemm_verify.core.worlds import grid_joint_state_count, grid_world

    # by hand, 2 agents on 1000 x 1000 cells, 4 of them goals (two local states each):
    # (sum m)^2 - sum m^2 = (10^6 + 4)^2 - (10^6 - 4 + 4 * 4)
    assert grid_joint_state_count(1000, 1000, 4) == (10**6 + 4) ** 2 - (10**6 - 4 + 16)
    w = grid_world(width=4, height=3, goals=3, walls=[(1, 1)], n_agents=3)
    assert grid_joint_state_count(4, 3, 3, 3, [(1, 1)]) == w.n_states


def many_agents_doc(n: int) -> dict:
    """n agents with two goals each, two joint states: a joint-goal product of 2^n that a task solve never needs."""
    return {"format": "golemm-verify/world", "version": 1, "name": f"{n} agents", "homogeneous": False,
            "local_states": [[0, 1, 2]] * n, "actions": [["go"]] * n, "goals": [[1, 2]] * n,
            "joint_states": [[0] * n, [1] * n], "next_state": [[1], [1]],
            "background_reward": [[["-1"] * n], [["0"] * n]],
            "tasks": [{"name": "t", "goal_reward": [["1", "2"]] * n}]}


def test_a_world_file_that_never_ends_is_not_read_at_all():
    with pytest.raises(WorldFileError, match="is a character device, not a regular file"):
        read_world_file("/dev/zero", max_bytes=1000)


def test_world_files_obey_max_joint_states(tmp_path, capsys):
    path = write_doc(tmp_path / "w.json", ring_doc())
    code, _, err = run(capsys, ["solve", "--world-file", str(path), "--max-joint-states", "2"])
    assert code == 2 and "3 joint states exceed the limit of 2" in err and str(path) in err
    with pytest.raises(WorldFileError, match="exceed the limit"):
        read_world_file(path, max_joint_states=2)


def _solution(tmp_path) -> Path:
    world = ring_world(n_agents=1, ring_size=3, goals=((0,),))
    return save_solution(tmp_path / "sol.npz", solve_task(world, Task.from_rewards(world, [[2]])))


def _replace_member(path: Path, name: str, data: bytes) -> None:
    with zipfile.ZipFile(path) as zf:
        members = {i.filename: zf.read(i) for i in zf.infolist()}
    members[name] = data
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zf:
        for k, v in members.items():
            zf.writestr(k, v)


def test_solution_arrays_are_checked_before_decompression(tmp_path):
    path = _solution(tmp_path)
    bomb = io.BytesIO()
    np.save(bomb, np.zeros(10**7))  # 80 MB of zeros, about 80 kB compressed
    _replace_member(path, "q_raw.npy", bomb.getvalue())
    tracemalloc.start()
    try:
        with pytest.raises(WorldFileError, match=r"key 'q_raw' must be an array of shape \(4, 3\)"):
            load_solution(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 20 * 2**20


def test_a_lying_npy_header_is_refused(tmp_path):
    path = _solution(tmp_path)
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(header, {"descr": "<f8", "fortran_order": False, "shape": (10**9,)})
    _replace_member(path, "v_raw.npy", header.getvalue() + b"\0" * 64)
    tracemalloc.start()
    try:
        with pytest.raises(WorldFileError, match="v_raw"):
            load_solution(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 20 * 2**20


# ====================================================================== defect 4: tracebacks
def test_a_5000_digit_integer(tmp_path, capsys):
    text = json.dumps(ring_doc()).replace('"joint_states": [[0]', '"joint_states": [[' + "9" * 5000 + "]", 1)
    code, _, err = run(capsys, ["solve", "--world-file", str(write_doc(tmp_path / "w.json", text))])
    assert code == 2 and "5000 digits" in err


@pytest.mark.parametrize("depth", [20, 900, 5000, 100_000])
def test_deeply_nested_labels(tmp_path, capsys, depth):
    doc = ring_doc()
    text = json.dumps(doc).replace("[[[0, false]", "[[" + "[" * depth + "0" + "]" * depth, 1)
    code, _, err = run(capsys, ["solve", "--world-file", str(write_doc(tmp_path / "w.json", text))])
    assert code == 2 and ("nested" in err or "deeper" in err), err


@pytest.mark.parametrize("damage", ["flip", "truncate"])
def test_damaged_npz(tmp_path, damage):
    path = _solution(tmp_path)
    data = bytearray(path.read_bytes())
    if damage == "flip":
        for k in range(60, len(data) - 200, 97):
            data[k] ^= 0x5A
    else:
        data = data[: len(data) // 2]
    path.write_bytes(bytes(data))
    with pytest.raises(WorldFileError, match=str(path)):
        load_solution(path)


def test_reports_and_theorems_outputs_that_are_files_fail_before_any_work(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    start = time.perf_counter()
    code, _, err = run(capsys, ["check", "--reports", str(blocker), "--no-progress"])
    assert code == 2 and "is not a directory" in err
    code, _, err = run(capsys, ["check", "thm-1-i", "--reports", str(blocker / "sub"), "--no-progress"])
    assert code == 2 and "is not a directory" in err
    code, _, err = run(capsys, ["theorems", "--out", str(blocker)])
    assert code == 2 and "is not a directory" in err
    assert time.perf_counter() - start < 5  # refused up front, not after the whole check


def _case(tmp_path, **changes) -> Path:
    """A valid case file for ``thm-1-i`` on a tiny ring world, with ``changes`` applied."""
    world = ring_world(n_agents=1, ring_size=2, goals=((0,),))
    tasks = [Task.from_rewards(world, [[1]], name="M1"), Task.from_rewards(world, [[2]], name="M2")]
    save_world(tmp_path / "c.world.json", world, tasks, overwrite=True)
    doc = {"format": "golemm-verify/case", "version": 1, "claim": "thm-1-i", "world_file": "c.world.json",
           "d_reading": "state-count", "bounds_from": "both", "penalty_override": None, "arithmetic": "exact",
           "expected_verdict": "holds"}
    doc.update(changes)
    path = tmp_path / "c.case.json"
    path.write_text(json.dumps(doc))
    return path


def test_a_valid_case_file_reproduces(tmp_path, capsys):
    code, out, _ = run(capsys, ["reproduce", str(_case(tmp_path))])
    assert code == 0 and "thm-1-i: holds" in out


@pytest.mark.parametrize("changes, phrase", [
    ({"world_file": 3}, "'world_file'"),
    ({"world_file": "../c.world.json"}, "'world_file'"),
    ({"policy": [[0], [0, 0], [0]]}, "'policy'"),
    ({"policy": [[0.0], [0], [0]]}, "'policy'"),
    ({"policy": [[True], [0], [0]]}, "'policy'"),
    ({"d_override": "junk"}, "'d_override'"),
    ({"d_override": [1.5, "state-count"]}, "'d_override'"),
    ({"bounds_from": "bogus"}, "'bounds_from'"),
    ({"arithmetic": "decimal"}, "'arithmetic'"),
    ({"d_reading": "longest"}, "'d_reading'"),
    ({"colour": "red"}, "unknown key(s) 'colour'"),
    ({"penalty_override": "-1e100000000"}, "exponent"),
])
def test_malformed_case_files(tmp_path, capsys, changes, phrase):
    code, _, err = run(capsys, ["reproduce", str(_case(tmp_path, **changes))])
    assert code == 2 and phrase in err and len(err.strip().splitlines()) == 1, err


def test_non_utf8_case_file(tmp_path, capsys):
    path = tmp_path / "bad.case.json"
    path.write_bytes(b'{"format": "\xff\xfe"}')
    code, _, err = run(capsys, ["reproduce", str(path)])
    assert code == 2 and "not UTF-8" in err


def test_a_closed_pipe_ends_quietly():
    proc = subprocess.Popen([sys.executable, "-m", "golemm_verify", "claims"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, cwd=ROOT)
    proc.stdout.close()  # like `| head -0`: the reader is gone before the first line
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=30) == 141 and err == ""


def _wait_for_children(pid: int, timeout: float = 30) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end and not children(pid):
        time.sleep(0.05)
    time.sleep(0.3)


@pytest.mark.parametrize("signum, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_interrupting_a_check_prints_one_line(tmp_path, signum, status):
    proc = subprocess.Popen([sys.executable, "-m", "golemm_verify", "check", "--reports", str(tmp_path / "r"),
                             "--no-progress", "--jobs", "2"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            cwd=ROOT, text=True)
    _wait_for_children(proc.pid)  # main() runs (its handlers are installed) once the workers exist
    workers = children(proc.pid)
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == status, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    leftovers = [p for p in tmp_path.rglob("*") if p.name.endswith(".tmp")]
    assert leftovers == []
    end = time.monotonic() + 10
    while time.monotonic() < end and any(alive(w) for w in workers):
        time.sleep(0.1)
    assert workers and not any(alive(w) for w in workers)  # stopped with the parent


# ====================================================================== defect 5: silent guesses
def test_duplicate_keys_are_refused(tmp_path):
    text = json.dumps(ring_doc())
    text = text.replace('"name": ', '"name": "first", "name": ', 1)
    with pytest.raises(WorldFileError, match="'name' appears twice"):
        loads_world(text, "w.json")


@pytest.mark.parametrize("key, where", [("joint_states", (1, 0)), ("next_state", (0, 0))])
def test_true_is_not_an_index(key, where):
    doc = ring_doc()
    doc[key][where[0]][where[1]] = True  # JSON `true`: numpy would read it as 1
    with pytest.raises(WorldFileError, match=f"key '{key}'.*True \\(a boolean\\)"):
        loads_world(json.dumps(doc), "w.json")


@pytest.mark.parametrize("first, second", [([0, False], [0, 0]), (1, 1.0), (True, 1)])
def test_labels_python_would_equate(first, second):
    doc = ring_doc()
    doc["local_states"][0][0] = first
    doc["local_states"][0][2] = second
    doc["goals"][0] = [second]
    with pytest.raises(WorldFileError, match="equal in Python"):
        loads_world(json.dumps(doc), "w.json")


def test_state_option_cannot_hit_the_wrong_state(tmp_path, capsys):
    # [0, false] (live) and [0, 0] (a goal) used to be one Python key: --state "0,0" reported the live state
    doc = ring_doc()
    doc["local_states"][0][2] = [0, 0]
    doc["goals"][0] = [[0, 0]]
    path = write_doc(tmp_path / "w.json", doc)
    code, _, err = run(capsys, ["solve", "--world-file", str(path), "--state", "0,0", "--kind", "task"])
    assert code == 2 and "equal in Python" in err


def test_a_solution_whose_task_was_edited_is_refused(tmp_path):
    path = _solution(tmp_path)
    _replace_member(path, "task.npy", _npy(np.array('{"name":"","goal_reward":[["5"]]}')))
    with pytest.raises(WorldFileError, match="differs from the task stored with the embedded world"):
        load_solution(path)


def test_a_solution_whose_values_were_edited_is_refused(tmp_path):
    path = _solution(tmp_path)
    sol = load_solution(path)
    v = np.array(sol.v_raw)
    v[0] += 1
    _replace_member(path, "v_raw.npy", _npy(v))
    with pytest.raises(WorldFileError, match="V must equal max_a Q"):
        load_solution(path)


def _npy(arr) -> bytes:
    buf = io.BytesIO()
    np.save(buf, arr)
    return buf.getvalue()


def test_goal_twice_is_named_by_label():
    doc = ring_doc()
    doc["goals"][0] = [[0, True], [0, True]]
    with pytest.raises(WorldFileError, match=r"lists the goal \[0, True\] twice"):
        loads_world(json.dumps(doc), "w.json")


def test_validation_errors_name_the_file():
    doc = ring_doc()
    doc["next_state"][2] = [0, 0, 0]  # the goal state moves: not absorbing
    with pytest.raises(InvalidWorldError, match="^w.json: "):
        loads_world(json.dumps(doc), "w.json")
    doc = ring_doc()
    doc["reward_bounds"] = {"r_min": "-1/2", "r_max": "5"}  # the step reward -1 lies below r_min
    with pytest.raises(GolemmError, match="^w.json: key 'reward_bounds': background reward -1"):
        loads_world(json.dumps(doc), "w.json")


# ====================================================================== defect 6: smaller
def test_out_in_a_missing_directory_fails_before_the_solve(tmp_path, capsys):
    start = time.perf_counter()
    code, _, err = run(capsys, ["solve", "--world", "grid", "--out", str(tmp_path / "no" / "sol.npz")])
    assert code == 2 and "does not exist" in err
    assert time.perf_counter() - start < 2 and "wvf" not in err


def test_a_dangling_symlink_is_not_replaced(tmp_path, capsys):
    link = tmp_path / "sol.npz"
    link.symlink_to(tmp_path / "missing-target")
    code, _, err = run(capsys, ["solve", "--world", "ring", "--out", str(link), "--kind", "task"])
    assert code == 2 and "dangling symbolic link" in err
    assert link.is_symlink()


def test_save_world_and_out_on_one_path(tmp_path, capsys):
    same = tmp_path / "x"
    code, _, err = run(capsys, ["solve", "--world", "ring", "--kind", "task", "--out", str(same),
                                "--save-world", str(same)])
    assert code == 2 and "two different files" in err and not same.exists()
    world = ring_world(n_agents=1, ring_size=2, goals=((0,),))
    save_world(same, world)
    with pytest.raises(WorldFileError, match="--overwrite"):
        save_world(same, ring_world(n_agents=1, ring_size=3, goals=((0,),)))


# ====================================================================== defect 7: an honest float claim
def span_world_doc() -> dict:
    """One agent: s0 -(-10^12)-> s1 -(-1/998244353)-> s2 -(terminal 10^12)-> goal; every 'y' costs -1 and stays.

    By hand: V*(s0) = -10^12 - 1/998244353 + 10^12 = -1/998244353, while in float64
    V(s1) = fl(10^12 - 1/998244353) = 10^12 and V(s0) = 0.0.
    """
    return {"format": "golemm-verify/world", "version": 1, "name": "span", "homogeneous": True,
            "local_states": [["s0", "s1", "s2", "g"]], "actions": [["x", "y"]], "goals": [["g"]],
            "joint_states": [[0], [1], [2], [3]], "next_state": [[1, 0], [2, 1], [3, 2], [3, 3]],
            "background_reward": [[["-1000000000000"], ["-1"]], [["-1/998244353"], ["-1"]],
                                  [["-1"], ["-1"]], [["0"], ["0"]]],
            "tasks": [{"name": "t", "goal_reward": [["1000000000000"]]}]}


def test_float_error_can_be_relative_one_and_stays_within_the_bound(tmp_path, capsys):
    wf = loads_world(json.dumps(span_world_doc()))
    exact = solve_task(wf.world, wf.tasks[0])
    floats = solve_task(wf.world, wf.tasks[0], arithmetic="float")
    assert exact.v[0] == Fraction(-1, 998244353)
    assert floats.v[0] == 0.0  # relative error 1
    bound = float_error_bound(10**12, max(exact.sweeps, floats.sweeps))
    assert abs(floats.v[0] - float(exact.v[0])) <= bound
    path = write_doc(tmp_path / "span.json", span_world_doc())
    code, out, _ = run(capsys, ["solve", "--world-file", str(path), "--kind", "task", "--arithmetic", "float",
                                "--state", "s0"])
    assert code == 0 and "warning: float64 may be off" in out
    code, out, _ = run(capsys, ["solve", "--world", "grid", "--arithmetic", "float", "--kind", "task"])
    assert code == 0 and "warning" not in out  # rewards of one magnitude: no false alarm


def test_the_float_bound_can_fail():
    # planted bug: a float solve off by 1e-9 on the Figure 1 ring (R = 3, a few sweeps) breaks the bound
    world = ring_world(n_agents=2, ring_size=4, goals=((0, 2), (1,)))
    task = Task.from_rewards(world, [[1, 3], [2]])
    exact, floats = solve_task(world, task), solve_task(world, task, arithmetic="float")
    bound = float_error_bound(3, max(exact.sweeps, floats.sweeps))
    wrong = floats.v_raw + 1e-9
    assert max(abs(x - float(y)) for x, y in zip(floats.v_raw, exact.v, strict=True)) <= bound
    assert max(abs(x - float(y)) for x, y in zip(wrong, exact.v, strict=True)) > bound


@settings(max_examples=40)
@given(gs.worlds(), st.data())
def test_float_values_lie_within_the_rounding_bound(world, data):
    from golemm_verify.core.rewards import task_reward

    task = data.draw(gs.tasks(world))
    exact = solve_task(world, task)
    floats = solve_task(world, task, arithmetic="float")
    reward, den = task_reward(world, task)
    largest = Fraction(int(np.abs(np.asarray(reward, dtype=object)).max(initial=0)), den)
    bound = float_error_bound(largest, max(exact.sweeps, floats.sweeps))
    error = max(abs(float(x) - float(y)) for x, y in zip(floats.v, exact.v, strict=True))
    assert error <= bound


# ====================================================================== issue 15, point 3: a crash is not a verdict
def _ring_and_answer(tmp_path: Path) -> tuple[Path, Path]:
    world = tmp_path / "w.json"
    assert main(["export", "ring", "--agents", "1", "--ring-size", "3", "--goals", "0", "--task-rewards", "5",
                 "--out", str(world)]) == 0
    answer = tmp_path / "q.json"
    answer.write_text(json.dumps({"kind": "q", "values": [[0, 0, 0]] * 4}))
    return world, answer


def test_an_unwritable_output_directory_is_one_error_line_not_a_verdict(tmp_path, capsys, monkeypatch):
    import golemm_verify.files.atomic as atomic

    world, answer = _ring_and_answer(tmp_path)

    def refused(*args, **kwargs):
        raise PermissionError(13, "Permission denied", str(tmp_path / ".out.txt.tmp"))

    monkeypatch.setattr(atomic.tempfile, "mkstemp", refused)  # as a directory without write permission does
    capsys.readouterr()
    code, _, err = run(capsys, ["compare", str(world), str(answer), "--out", str(tmp_path / "out.txt")])
    assert code == 2 and err.strip().splitlines() == [f"error: {tmp_path / '.out.txt.tmp'}: Permission denied"]


def test_an_internal_error_has_its_own_exit_status(tmp_path, capsys, monkeypatch):
    import golemm_verify.interfaces.compare as compare

    world, answer = _ring_and_answer(tmp_path)

    def bug(*args, **kwargs):
        raise TypeError("a planted bug")

    monkeypatch.setattr(compare, "judge", bug)
    capsys.readouterr()
    code, _, err = run(capsys, ["compare", str(world), str(answer)])
    assert code == 70 and code not in (0, 1, 2)
    assert "Traceback" in err and err.strip().splitlines()[-1].startswith("internal error: TypeError: a planted bug")
