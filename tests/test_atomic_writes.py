"""Interrupted writes, what counts as a report change, and determinism (issue 7, defects 1 and 2).

A writer is interrupted by a real signal in a child process, at each step
between creating the temporary file and replacing the target: the target
always holds the old or the new bytes and no temporary file remains.
"""

from __future__ import annotations

import json
import os
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

from golemm_verify.claims import reports
from golemm_verify.claims.reports import merge_summary, same_result, write_file, write_reports
from golemm_verify.files.world_file import write_atomic

ROOT = Path(__file__).resolve().parents[1]

#: A child that sends itself ``SIGNUM`` at step ``STEP`` of a write (by wrapping the function the writer calls).
_CHILD = r"""
import os, signal, sys, tempfile
from pathlib import Path
# an interactive process's dispositions: a pytest-xdist worker ignores SIGINT, and a child inherits that
signal.signal(signal.SIGINT, signal.default_int_handler)
signal.signal(signal.SIGTERM, signal.SIG_DFL)
step, signum, writer, target = sys.argv[1], int(sys.argv[2]), sys.argv[3], Path(sys.argv[4])
occurrence = int(sys.argv[5])  # which call of the step (a report write first copies the old file)
calls = {}
import golemm_verify.files.world_file as wf
from golemm_verify.claims import reports

def hook(name, real):
    def wrapped(*args, **kwargs):
        calls[name] = calls.get(name, 0) + 1
        now = calls[name] == occurrence
        if name == step and now:
            signal.raise_signal(signum)  # this thread: handled before it returns
        out = real(*args, **kwargs)
        if name + "-after" == step and now:
            signal.raise_signal(signum)  # this thread: handled before it returns
        return out
    return wrapped

tempfile.mkstemp = hook("mkstemp", tempfile.mkstemp)
os.fsync = hook("fsync", os.fsync)
os.chmod = hook("chmod", os.chmod)
os.replace = hook("replace", os.replace)
new = b"new contents\n" * 1000
if writer == "atomic":
    wf.write_atomic(target, new)
else:
    reports.write_file(target, new, target.parent)
print("write returned")  # reached only if the signal did not end the process
"""

NEW = b"new contents\n" * 1000


def _interrupt(tmp_path: Path, writer: str, signum: int, step: str, occurrence: int) -> Path:
    target = tmp_path / f"{writer}-{int(signum)}-{step}-{occurrence}" / "r.md"
    target.parent.mkdir()
    target.write_bytes(b"old contents\n")
    proc = subprocess.run([sys.executable, "-c", _CHILD, step, str(int(signum)), writer, str(target),
                           str(occurrence)], capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert proc.returncode != 0 and "write returned" not in proc.stdout, (step, proc.stdout, proc.stderr)
    leftovers = [p.name for p in target.parent.rglob("*") if p.name.endswith(".tmp")]
    assert leftovers == [], (step, leftovers)
    return target


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
@pytest.mark.parametrize("step", ["mkstemp-after", "fsync", "replace"])
def test_a_signal_during_a_write_leaves_the_new_file_and_no_temporary(tmp_path, signum, step):
    # held back until the write is complete: the process then ends, with the new file in place
    assert _interrupt(tmp_path, "atomic", signum, step, 1).read_bytes() == NEW


@pytest.mark.parametrize("occurrence, expected", [(1, b"old contents\n"), (2, NEW)])
def test_a_signal_during_a_report_rewrite_leaves_old_or_new(tmp_path, occurrence, expected):
    # occurrence 1: while the old report is copied to superseded/ (the new one is not yet written);
    # occurrence 2: while the new report is written
    target = _interrupt(tmp_path, "report", signal.SIGTERM, "replace", occurrence)
    assert target.read_bytes() == expected
    kept = list((target.parent / "superseded").glob("r.*.md"))
    assert [p.read_bytes() for p in kept] == [b"old contents\n"]


def test_without_holding_signals_the_check_fails(tmp_path, monkeypatch):
    # planted bug: no signal held, the replace interrupted -> a leftover temporary file (the check can fail)
    import golemm_verify.files.atomic as atomic

    monkeypatch.setattr(atomic, "_HELD_SIGNALS", ())
    monkeypatch.setattr(atomic.tempfile, "mkstemp", atomic.tempfile.mkstemp)
    target = tmp_path / "r.md"
    target.write_bytes(b"old")

    def interrupted(src, dst):
        raise KeyboardInterrupt

    monkeypatch.setattr(atomic.os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_atomic(target, b"new")
    assert target.read_bytes() == b"old"
    assert [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")] == []  # cleaned by the except clause


def test_new_files_get_the_umask_mode_not_0600(tmp_path):
    old = os.umask(0o022)
    try:
        write_atomic(tmp_path / "a", b"x")
        write_file(tmp_path / "b.md", b"y", tmp_path)
    finally:
        os.umask(old)
    for name in ("a", "b.md"):
        assert stat.S_IMODE((tmp_path / name).stat().st_mode) == 0o644


REPORT = b"# `x`\n\n| parameter | value |\n|---|---|\n| seed | 0 |\n| version: hypothesis | 6.173.2 |\n"


def test_only_versions_differ_means_unchanged(tmp_path):
    path = tmp_path / "x.md"
    path.write_bytes(REPORT)
    newer = REPORT.replace(b"6.173.2", b"6.173.3")
    assert same_result(REPORT, newer)
    action = write_file(path, newer, tmp_path)
    assert action.action == "unchanged" and path.read_bytes() == REPORT
    assert not (tmp_path / "superseded").exists()


def test_a_real_change_is_written_and_the_old_report_kept(tmp_path):
    path = tmp_path / "x.md"
    path.write_bytes(REPORT)
    changed = REPORT.replace(b"| seed | 0 |", b"| seed | 1 |")
    assert not same_result(REPORT, changed)
    action = write_file(path, changed, tmp_path)
    assert action.action == "replaced" and path.read_bytes() == changed
    assert action.superseded.read_bytes() == REPORT


SUMMARY = """# Summary of claim checks

| claim | location | verdict | recorded | examples | counterexample |
|---|---|---|---|---|---|
| [`a`](a.md) | here | holds | holds | 41 | - |
| [`b`](b.md) | there | holds | holds | 41 | - |

## The proofs' algebra ([proof-algebra.md](proof-algebra.md))

| proof | steps that follow | do not follow | undecided |
"""


def test_checking_one_claim_keeps_the_other_summary_rows():
    one = "# Summary of claim checks\n\n| claim |\n|---|\n| [`b`](b.md) | there | violated | holds | 3 | - |\n"
    merged = merge_summary(SUMMARY, one)
    assert "| [`a`](a.md) | here | holds | holds | 41 | - |" in merged
    assert "| [`b`](b.md) | there | violated | holds | 3 | - |" in merged
    assert "| [`b`](b.md) | there | holds" not in merged and "proof-algebra.md" in merged
    added = merge_summary(SUMMARY, "| [`c`](c.md) | new | holds | holds | 1 | - |\n")
    lines = added.splitlines()
    assert lines.index("| [`c`](c.md) | new | holds | holds | 1 | - |") == lines.index(
        "| [`b`](b.md) | there | holds | holds | 41 | - |") + 1


@pytest.fixture(scope="module")
def one_result():
    from golemm_verify.claims import get_claim
    from golemm_verify.claims.runner import RunSettings, run_claim

    return run_claim(get_claim("lem-5"), RunSettings(max_examples=3, penalty_study=False))


def test_a_newer_hypothesis_leaves_written_reports_alone(tmp_path, monkeypatch, one_result):
    write_reports([one_result], tmp_path)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    real = reports.versions
    monkeypatch.setattr(reports, "versions", lambda: {**real(), "hypothesis": "99.0.0"})
    actions = write_reports([one_result], tmp_path)
    assert {a.action for a in actions} == {"unchanged"}
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before


def test_a_partial_run_does_not_shrink_the_summary(tmp_path, one_result):
    (tmp_path / "SUMMARY.md").write_text(SUMMARY)
    write_reports([one_result], tmp_path, partial=True)
    text = (tmp_path / "SUMMARY.md").read_text()
    assert "| [`a`](a.md)" in text and "| [`b`](b.md)" in text and "| [`lem-5`](lem-5.md)" in text


# ====================================================================== determinism
CHECK = ["check", "thm-1-i", "lem-5", "--examples", "2", "--no-penalty-study", "--no-progress"]


def _start_check(directory: Path, *extra) -> subprocess.Popen:
    """``check`` started in ``directory`` (reports in its ``reports/``, so that reproduce commands read the same)."""
    directory.mkdir(exist_ok=True)
    return subprocess.Popen([sys.executable, "-m", "golemm_verify", *CHECK, "--reports", "reports", *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=directory)


def _check(directory: Path, *extra) -> int:
    proc = _start_check(directory, *extra)
    proc.communicate(timeout=300)
    return proc.returncode


def _tree(directory: Path) -> dict[str, bytes]:
    reports_dir = directory / "reports"
    return {str(p.relative_to(reports_dir)): p.read_bytes() for p in sorted(reports_dir.rglob("*")) if p.is_file()}


def test_same_seed_same_bytes_across_processes_and_jobs(tmp_path):
    one, two = tmp_path / "one", tmp_path / "two"
    runs = [_start_check(one, "--jobs", "1"), _start_check(two, "--jobs", "2")]  # two processes at once
    assert [proc.communicate(timeout=300) and proc.returncode for proc in runs] == [0, 0]
    assert _tree(one) == _tree(two)
    assert json.loads((one / "reports" / "lem-5.case.json").read_text())["claim"] == "lem-5"


@pytest.mark.slow
def test_same_bytes_after_an_interrupted_and_restarted_run(tmp_path):
    one, restarted = tmp_path / "one", tmp_path / "restarted"
    assert _check(one, "--jobs", "2") == 0
    restarted.mkdir()
    proc = subprocess.Popen([sys.executable, "-m", "golemm_verify", *CHECK, "--reports", "reports",
                             "--jobs", "2"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=restarted)
    time.sleep(2.5)
    proc.send_signal(signal.SIGINT)
    proc.communicate(timeout=60)
    assert proc.returncode in (0, 130)
    # whatever the interrupted run wrote is complete: no temporary file
    assert all(p.name.endswith((".md", ".json")) for p in (restarted / "reports").rglob("*") if p.is_file())
    assert _check(restarted, "--jobs", "2") == 0
    assert _tree(one) == _tree(restarted)


def test_solution_files_are_byte_identical_across_processes(tmp_path):
    paths = [tmp_path / f"{k}.npz" for k in range(2)]
    runs = [subprocess.Popen([sys.executable, "-m", "golemm_verify", "solve", "--world", "grid", "--width", "3",
                              "--height", "3", "--goals", "2", "--seed", "5", "--out", str(path)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=ROOT) for path in paths]
    assert [proc.communicate(timeout=120) and proc.returncode for proc in runs] == [0, 0]
    assert paths[0].read_bytes() == paths[1].read_bytes()
