"""The sweep runner: identical records in-process, in processes and on dask; resume; every store error.

The expected records are computed by calling the toy ``run_job`` directly (no sweep machinery);
the planted-bug twin ``unseeded_record`` shows the equality checks can fail.
"""

from __future__ import annotations

import fcntl
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from proc_util import alive, children

from golemm_verify.core.errors import GolemmError, SweepStoreError
from golemm_verify.files import _sweep_demo as demo
from golemm_verify.files.sweep import STORE_FORMAT, Job, read_store, run_sweep

SWEEP = {"sweep_id": "demo", "sweep_params": {"size": 16}}


def sweep(jobs, store, run_job=demo.seeded_record, **options):
    return run_sweep(jobs, run_job, store, **{**SWEEP, "progress": False, **options})


def direct(n_runs: int) -> dict[str, dict]:
    """The records, by calling run_job on each job in turn (independent of the sweep runner)."""
    return {job.id: demo.seeded_record(job) for job in demo.demo_jobs(n_runs)}


def store_lines(store: Path) -> list[dict]:
    return [json.loads(line) for line in store.read_text().splitlines()]


# ====================================================================== identical records
def test_in_process_sweep_stores_the_directly_computed_records(tmp_path):
    store = tmp_path / "s.jsonl"
    records = sweep(demo.demo_jobs(5), store)
    assert records == direct(5)
    assert list(records) == [f"demo/run={k}" for k in range(5)]
    assert read_store(store, **SWEEP) == records
    header, *entries = store_lines(store)
    assert header == {"format": STORE_FORMAT, "version": 1, "sweep_id": "demo", "sweep_params": {"size": 16},
                      "package": "golemm-verify", "package_version": "0.1.0"}
    assert [e["id"] for e in entries] == list(records)
    assert entries[2]["params"] == {"run": 2, "seed": 1002, "size": 16}


def test_processes_give_the_records_of_one_process(tmp_path):
    jobs = demo.demo_jobs(6)
    one = sweep(jobs, tmp_path / "one.jsonl")
    two = sweep(jobs, tmp_path / "two.jsonl", processes=2)
    assert two == one == direct(6)
    assert list(two) == [job.id for job in jobs]  # job order, whatever the order of completion
    assert read_store(tmp_path / "two.jsonl") == two


def test_the_equality_check_fails_for_an_unseeded_run_job(tmp_path):
    jobs = demo.demo_jobs(3)
    first = sweep(jobs, tmp_path / "a.jsonl", run_job=demo.unseeded_record)
    second = sweep(jobs, tmp_path / "b.jsonl", run_job=demo.unseeded_record)
    assert first != second


def test_dask_local_cluster_gives_the_local_records_and_resumes_a_local_store(tmp_path):
    distributed = pytest.importorskip("distributed")
    jobs = demo.demo_jobs(8, marker_dir=tmp_path)
    store = tmp_path / "s.jsonl"
    sweep(jobs[:3], store)  # three runs locally, the rest on the cluster
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, dashboard_address=":0") as cluster:
        records = sweep(jobs, store, scheduler=cluster.scheduler_address)
        everything = sweep(demo.demo_jobs(8), tmp_path / "other.jsonl", scheduler=cluster.scheduler_address)
    assert records == everything == direct(8)
    assert read_store(store) == records
    assert demo.calls_per_run(tmp_path) == {run: 1 for run in range(8)}  # the stored three not rerun


def test_scheduler_without_dask_is_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "dask.distributed", None)  # import fails as if not installed
    with pytest.raises(SweepStoreError, match=r"needs dask.distributed: pip install golemm-verify\[experiments\]"):
        sweep(demo.demo_jobs(2), tmp_path / "s.jsonl", scheduler="tcp://127.0.0.1:8786")


# ====================================================================== interruptions
@pytest.mark.parametrize("processes", [1, 2])
def test_interrupted_sweep_resumes_without_recomputing(tmp_path, processes):
    jobs = demo.demo_jobs(8, marker_dir=tmp_path)
    store = tmp_path / "s.jsonl"
    (tmp_path / "interrupt-at-4").touch()
    with pytest.raises(KeyboardInterrupt):
        sweep(jobs, store, processes=processes)
    stored = read_store(store)
    assert "demo/run=4" not in stored
    if processes == 1:
        assert list(stored) == [f"demo/run={k}" for k in range(4)]
    (tmp_path / "interrupt-at-4").unlink()
    assert sweep(jobs, store, processes=processes) == direct(8)
    calls = demo.calls_per_run(tmp_path)
    assert sorted(calls) == list(range(8))
    assert all(calls[int(job_id.rsplit("=", 1)[1])] == 1 for job_id in stored)


def test_a_dead_worker_process_is_a_named_error_keeping_finished_records(tmp_path):
    jobs, store = demo.demo_jobs(6, marker_dir=tmp_path), tmp_path / "s.jsonl"
    (tmp_path / "die-at-3").touch()
    died = r"a worker process died running one of .*'demo/run=3'.*guard the sweep with `if __name__ == '__main__':`"
    with pytest.raises(SweepStoreError, match=died):
        sweep(jobs, store, processes=2)
    assert "demo/run=3" not in read_store(store)
    (tmp_path / "die-at-3").unlink()
    assert sweep(jobs, store) == direct(6)


SCRIPT = textwrap.dedent(
    """
    import signal, sys
    from golemm_verify.files._sweep_demo import demo_jobs, seeded_record
    from golemm_verify.files.sweep import run_sweep

    if __name__ == "__main__":
        signal.signal(signal.SIGINT, signal.default_int_handler)
        store, processes, markers = sys.argv[1], int(sys.argv[2]), sys.argv[3]
        try:
            run_sweep(demo_jobs(12, marker_dir=markers), seeded_record, store, sweep_id="demo",
                      sweep_params={"size": 16}, processes=processes, progress=False)
        except KeyboardInterrupt:
            sys.exit(130)
    """
)


@pytest.mark.parametrize(("sig", "processes", "returncode"), [(signal.SIGINT, 2, 130), (signal.SIGKILL, 1, -9)])
def test_killed_sweep_process_resumes(tmp_path, sig, processes, returncode):
    """Runs 4 and 5 hang (a long run in progress) until the signal: the store then holds runs 0-3."""
    script, markers, store = tmp_path / "sweep_script.py", tmp_path / "markers", tmp_path / "s.jsonl"
    script.write_text(SCRIPT)
    markers.mkdir()
    held_runs = [4, 5][:processes]  # one per worker
    held = [markers / f"hold-{run}" for run in held_runs]
    for hold in held:
        hold.touch()
    child = subprocess.Popen([sys.executable, str(script), str(store), str(processes), str(markers)])
    try:
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and not (
            set(demo.calls_per_run(markers)) >= set(held_runs) and store.read_text().count("\n") == 5
        ):
            time.sleep(0.02)
        child.send_signal(sig)
        # the held runs never finish: the sweep must end its workers rather than wait for them
        assert child.wait(timeout=10) == returncode
    finally:
        child.kill()
    stored = read_store(store)
    assert sorted(stored) == [f"demo/run={k}" for k in range(4)]  # in order of completion
    for hold in held:
        hold.unlink()
    assert sweep(demo.demo_jobs(12, marker_dir=markers), store) == direct(12)
    calls = demo.calls_per_run(markers)
    assert all(calls[k] == 1 for k in range(4)) and all(calls[k] == 2 for k in held_runs)
    assert sorted(calls) == list(range(12))


# ====================================================================== a cut-short last line
def completed_store(tmp_path, n_runs=5):
    jobs = demo.demo_jobs(n_runs, marker_dir=tmp_path)
    store = tmp_path / "s.jsonl"
    sweep(jobs, store)
    return jobs, store


def test_cut_short_last_line_is_dropped_and_repaired(tmp_path):
    jobs, store = completed_store(tmp_path)
    data = store.read_bytes()
    last_start = data.rindex(b"\n", 0, len(data) - 1) + 1
    store.write_bytes(data[:-20])  # an interrupted append of the last record
    with pytest.warns(UserWarning, match=r"line 6 is cut short .*skipped it"):
        assert list(read_store(store)) == [f"demo/run={k}" for k in range(4)]
    assert store.read_bytes() == data[:-20]  # reading never modifies
    with pytest.warns(UserWarning, match=r"s\.jsonl: line 6 was cut short \(an interrupted write\) and is dropped; "
                                         r"repaired \(4 records kept\)"):
        assert sweep(jobs, store) == direct(5)
    repaired = store.read_bytes()
    assert repaired.startswith(data[:last_start])  # every complete record kept byte for byte
    assert repaired.count(b"\n") == 6 and read_store(store) == direct(5)
    assert demo.calls_per_run(tmp_path) == {0: 1, 1: 1, 2: 1, 3: 1, 4: 2}


def test_a_missing_final_newline_keeps_the_record(tmp_path):
    jobs, store = completed_store(tmp_path)
    data = store.read_bytes()
    store.write_bytes(data[:-1])
    with pytest.warns(UserWarning, match=r"line 6 lacked its end of line, which is added; repaired \(5 records kept\)"):
        assert sweep(jobs, store) == direct(5)
    assert store.read_bytes() == data
    assert demo.calls_per_run(tmp_path) == {run: 1 for run in range(5)}


def test_the_repair_breaks_no_lock_and_the_sweep_appends_after_it(tmp_path):
    jobs, store = completed_store(tmp_path, n_runs=3)
    store.write_bytes(store.read_bytes()[:-5])
    more = demo.demo_jobs(6, marker_dir=tmp_path)
    with pytest.warns(UserWarning, match="line 4 was cut short"):
        assert sweep(more, store) == direct(6)
    assert [e["id"] for e in store_lines(store)[1:]] == [f"demo/run={k}" for k in (0, 1, 2, 3, 4, 5)]


# ====================================================================== store errors
def rewrite_line(number: int, text: bytes):
    def change(data: bytes) -> bytes:
        lines = data.split(b"\n")
        lines[number - 1] = text
        return b"\n".join(lines)

    return change


STORE_PROBLEMS = {
    "corrupt middle line": (rewrite_line(3, b'{"id": "demo/run=1", "par'), r"line 3 is not valid JSON"),
    "not JSON": (lambda data: b"hello\nworld\n", r"line 1 is not valid JSON"),
    "binary": (lambda data: bytes(range(256)) * 4, r"line 1 is not UTF-8 text \(a binary file\?\)"),
    "binary without newline": (lambda data: b"\x89PNG\x00\x00\xff", r"line 1 is not UTF-8 text"),
    "foreign JSON lines": (lambda data: b'{"a": 1}\n{"b": 2}\n', r"not a golemm-verify sweep store \(line 1 has"),
    "JSON list": (lambda data: b"[1, 2]\n", r"line 1 must be a JSON object, got list"),
    "no end of line": (lambda data: b'{"format": "golemm-verify/sweep"}', r"line 1 has no end of line"),
    "newer version": (rewrite_line(1, json.dumps({"format": STORE_FORMAT, "version": 2}).encode()),
                      r"sweep store version 2; this golemm-verify reads version 1"),
    "header lacks keys": (rewrite_line(1, json.dumps({"format": STORE_FORMAT, "version": 1}).encode()),
                          r"line 1 \(the header\) lacks 'sweep_id', 'sweep_params'"),
    "repeated job": (lambda data: data + data.split(b"\n")[1] + b"\n", r"line 5 repeats job 'demo/run=0' of line 2"),
    "entry keys": (rewrite_line(2, b'{"id": "demo/run=0", "record": {}}'), r"line 2 must have exactly the keys"),
    "garbage last line": (lambda data: data + b"garbage", r"line 5 is not valid JSON"),
}


@pytest.mark.parametrize("reader", ["run_sweep", "read_store"])
@pytest.mark.parametrize("problem", list(STORE_PROBLEMS))
def test_bad_store_is_a_named_error_and_left_untouched(tmp_path, problem, reader):
    change, message = STORE_PROBLEMS[problem]
    jobs, store = completed_store(tmp_path, n_runs=3)
    store.write_bytes(change(store.read_bytes()))
    before = store.read_bytes()
    with pytest.raises(SweepStoreError, match=message) as error:
        sweep(jobs, store) if reader == "run_sweep" else read_store(store)
    assert str(error.value).startswith(f"{store}: ")
    assert store.read_bytes() == before
    assert demo.calls_per_run(tmp_path) == {0: 1, 1: 1, 2: 1}


def other_seed(jobs):
    return [Job(j.id, {**j.params, "seed": 7}) if j.id == "demo/run=1" else j for j in jobs]


SWEEP_PROBLEMS = {
    "other sweep_id": ({"sweep_id": "other"}, None,
                       r"belongs to another sweep: sweep_id: the store has 'demo', this sweep has 'other'"),
    "other sweep_params": ({"sweep_params": {"size": 32}}, None,
                           r"belongs to another sweep: sweep_params\['size'\]: the store has 16, this sweep has 32"),
    "extra sweep param": ({"sweep_params": {"size": 16, "episodes": 3}}, None,
                          r"sweep_params\['episodes'\]: the store has no such key, this sweep has 3"),
    "int vs float param": ({"sweep_params": {"size": 16.0}}, None,
                           r"sweep_params\['size'\]: the store has 16, this sweep has 16.0"),
    "other job params": ({}, other_seed,
                         r"line 3: job 'demo/run=1' was run with other params: params\['seed'\]: the store has 1001, "
                         r"this sweep has 7"),
    "no resume": ({"resume": False}, None, r"already exists; refusing to overwrite it"),
}


@pytest.mark.parametrize("problem", list(SWEEP_PROBLEMS))
def test_another_sweep_is_refused_and_the_store_left_untouched(tmp_path, problem):
    options, change_jobs, message = SWEEP_PROBLEMS[problem]
    jobs, store = completed_store(tmp_path, n_runs=3)
    before = store.read_bytes()
    with pytest.raises(SweepStoreError, match=message) as error:
        sweep(change_jobs(jobs) if change_jobs else jobs, store, **options)
    assert str(error.value).startswith(f"{store}: ")
    assert store.read_bytes() == before
    assert demo.calls_per_run(tmp_path) == {0: 1, 1: 1, 2: 1}
    if "sweep_id" in options or "sweep_params" in options:
        with pytest.raises(SweepStoreError, match=message):
            read_store(store, **{**SWEEP, **options})


def test_a_store_of_another_package_version_resumes_with_a_warning(tmp_path):
    jobs, store = completed_store(tmp_path, n_runs=2)
    store.write_bytes(store.read_bytes().replace(b'"package_version":"0.1.0"', b'"package_version":"0.0.9"'))
    with pytest.warns(UserWarning, match=r"s\.jsonl: written by golemm-verify 0\.0\.9, read by 0\.1\.0"):
        assert sweep(demo.demo_jobs(3, marker_dir=tmp_path), store) == direct(3)
    assert demo.calls_per_run(tmp_path) == {0: 1, 1: 1, 2: 1}


def test_resume_false_accepts_a_new_or_empty_store(tmp_path):
    (tmp_path / "empty.jsonl").touch()
    assert sweep(demo.demo_jobs(2), tmp_path / "empty.jsonl", resume=False) == direct(2)
    assert sweep(demo.demo_jobs(2), tmp_path / "new.jsonl", resume=False) == direct(2)


def test_missing_directory_is_an_error_before_any_run(tmp_path):
    store = tmp_path / "no" / "s.jsonl"
    with pytest.raises(SweepStoreError, match=r"s\.jsonl: cannot write the sweep store: directory .*no does not exist"):
        sweep(demo.demo_jobs(2, marker_dir=tmp_path), store)
    assert demo.calls_per_run(tmp_path) == {} and not store.parent.exists()


def test_a_store_in_use_is_refused(tmp_path):
    jobs, store = completed_store(tmp_path, n_runs=2)
    before = store.read_bytes()
    with open(store, "ab") as held:
        fcntl.flock(held.fileno(), fcntl.LOCK_EX)
        with pytest.raises(SweepStoreError, match=r"is in use by another running sweep"):
            sweep(demo.demo_jobs(4, marker_dir=tmp_path), store)
    assert store.read_bytes() == before
    assert demo.calls_per_run(tmp_path) == {0: 1, 1: 1}


def test_missing_store_and_directory_store_are_named_errors(tmp_path):
    with pytest.raises(SweepStoreError, match=r"no such sweep store"):
        read_store(tmp_path / "missing.jsonl")
    with pytest.raises(SweepStoreError, match=r"is a directory, not a sweep store"):
        sweep(demo.demo_jobs(1), tmp_path)


# ====================================================================== bad jobs and records
def test_bad_jobs_are_refused_before_any_run(tmp_path):
    jobs = demo.demo_jobs(2, marker_dir=tmp_path)
    with pytest.raises(SweepStoreError, match=r"sweep 'demo': job id 'demo/run=0' occurs twice"):
        sweep([jobs[0], jobs[1], jobs[0]], tmp_path / "s.jsonl")
    with pytest.raises(SweepStoreError, match=r"job 'x': params cannot be stored as strict JSON"):
        sweep([Job("x", {"seed": {1, 2}})], tmp_path / "s.jsonl")
    with pytest.raises(SweepStoreError, match=r"processes must be an integer >= 1, got 0"):
        sweep(jobs, tmp_path / "s.jsonl", processes=0)
    assert demo.calls_per_run(tmp_path) == {} and not (tmp_path / "s.jsonl").exists()


def nan_record(job):
    return {"value": float("nan")} if job.params["run"] == 1 else {"value": 1.0}


def test_a_record_that_is_not_strict_json_stops_the_sweep_keeping_earlier_records(tmp_path):
    store = tmp_path / "s.jsonl"
    with pytest.raises(SweepStoreError, match=r"job 'demo/run=1': the record cannot be stored as strict JSON"):
        sweep(demo.demo_jobs(3), store, run_job=nan_record)
    assert read_store(store) == {"demo/run=0": {"value": 1.0}}
    assert issubclass(SweepStoreError, GolemmError)


# ====================================================================== progress
def test_progress_counts_the_runs_already_stored(tmp_path, capsys):
    store = tmp_path / "s.jsonl"
    sweep(demo.demo_jobs(3), store)
    sweep(demo.demo_jobs(5), store, progress=True)
    err = capsys.readouterr().err
    assert "3/5" in err and "5/5" in err and "demo:" in err
    sweep(demo.demo_jobs(5), store)
    assert capsys.readouterr().err == ""


STOPPED_SCRIPT = textwrap.dedent(
    """
    import sys
    from golemm_verify.files._sweep_demo import demo_jobs, seeded_record
    from golemm_verify.files.sweep import run_sweep

    if __name__ == "__main__":
        store, markers = sys.argv[1], sys.argv[2]
        try:
            run_sweep(demo_jobs(12, marker_dir=markers), seeded_record, store, sweep_id="demo",
                      sweep_params={"size": 16}, processes=2, progress=False)
        except KeyboardInterrupt as exc:
            print(f"stopped: {exc}", file=sys.stderr)
            sys.exit(128 + exc.signum)
    """
)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize(("sig", "returncode"), [(signal.SIGKILL, -9), (signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_stopped_parent_leaves_no_process_and_says_what_it_kept(tmp_path, sig, returncode):
    """Issue 15, point 6: workers and the resource tracker end with their parent, even after SIGKILL;
    after SIGINT or SIGTERM the sweep says how many runs it kept, and no semaphore leaks."""
    script, markers, store = tmp_path / "stopped_script.py", tmp_path / "markers", tmp_path / "s.jsonl"
    script.write_text(STOPPED_SCRIPT)
    markers.mkdir()
    for run in (4, 5):
        (markers / f"hold-{run}").touch()
    log = tmp_path / "stderr.txt"  # a file, not a pipe: workers left running would hold a pipe open
    with log.open("w") as err_file:
        child = subprocess.Popen([sys.executable, str(script), str(store), str(markers)], stderr=err_file)
    try:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and not (
            set(demo.calls_per_run(markers)) >= {4, 5} and store.exists() and store.read_text().count("\n") == 5
        ):
            time.sleep(0.02)
        helpers = children(child.pid)  # the two workers and the resource tracker
        assert len(helpers) == 3, helpers
        child.send_signal(sig)
        assert child.wait(timeout=15) == returncode
        err = log.read_text()
    finally:
        child.kill()
        for pid in children(child.pid) if child.poll() is None else ():
            os.kill(pid, signal.SIGKILL)
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and any(alive(p) for p in helpers):
        time.sleep(0.05)
    left = [p for p in helpers if alive(p)]
    for pid in left:  # the test's own processes: never leave them behind, even when it fails
        os.kill(pid, signal.SIGKILL)
    assert not left, "processes left running after their parent stopped"
    assert sorted(read_store(store)) == [f"demo/run={k}" for k in range(4)]
    if sig != signal.SIGKILL:
        assert "stopped: 4 of 12 runs are kept in" in err and "rerun the same command to resume" in err
        assert "leaked semaphore" not in err
