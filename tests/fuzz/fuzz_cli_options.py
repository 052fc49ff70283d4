"""Fuzz target ``cli_options``: the option values of the verbs (issue 25).

The input is a command line, one argument a line (UTF-8; other bytes kept as surrogates, as the OS hands
them over), run by :func:`golemm_verify.cli.main` in a fresh folder that holds ``w.json`` (issue 25's ring
world and its task), ``q.npy``, ``wvf.npy``, ``sol.npz`` (a solution archive of ``w.json``),
``visits.npy`` (update counts for ``q.npy``), ``map.json``, ``k.json`` (issue 25's crashing answer) and an
empty folder ``out``.  Verbs: ``compare``, ``learn``, ``experiment``, ``check``,
``solve``, ``export``, ``reproduce``, ``scopes``, ``claims``, ``theorems`` (so scope, claim and task
names are option values too).  Property: exit status 0 or 1 (a result; ``--help`` too), or 2 with exactly
one line holding ``error:`` and no traceback, and then nothing written in the folder.  Exit status 70
(``internal error``) is a crash.

Guards, so that the fuzzer cannot reach outside its folder or start workers: a command line with an
argument that starts with ``/`` or ``~`` or holds ``..`` is skipped, as is one naming ``--scheduler`` (or a
prefix of it, which argparse accepts); ``--jobs 1`` (``check``) and ``--processes 1`` (``experiment``)
are appended, so that everything runs in this process.  A command line still running after
:data:`TIME_LIMIT` CPU seconds (a real computation: ``--steps 10000000``, a large ring) is stopped by
SIGVTALRM and counted as slow, not as a crash; the count is printed.  (Not SIGALRM: ``alarm()`` shares
the real-time timer libFuzzer's ``-timeout`` and ``-max_total_time`` watchdog runs on, and cancelling it
left a 30-minute run going after 37.)

    nice -n 10 python tests/fuzz/fuzz_cli_options.py -max_total_time=600 tests/fuzz/corpus/cli_options
"""

from __future__ import annotations

import contextlib
import functools
import os
import shutil
import signal
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _fuzzkit as kit  # noqa: E402

TARGET = "cli_options"
TARGETS = (*kit.DEFAULT_TARGETS, "golemm_verify.cli", "golemm_verify.interfaces.compare",
           "golemm_verify.interfaces.export")
VERBS = ("compare", "learn", "experiment", "check", "solve", "export", "reproduce", "scopes", "claims",
         "theorems")
#: CPU seconds (user time, ``ITIMER_VIRTUAL``) a command line may run before it is stopped and counted as slow.
TIME_LIMIT = 5
SLOW: list[list[str]] = []


class _Slow(BaseException):
    """Raised by SIGVTALRM: the command line did real work for longer than :data:`TIME_LIMIT`."""


@functools.cache
def fixtures() -> Path:
    """The input files every command line may name, written once with the project's writers."""
    import numpy as np

    from golemm_verify.cli import main

    folder = kit.workdir() / "fixtures"
    folder.mkdir()
    ring = ["ring", "--agents", "2", "--ring-size", "3", "--goals", "0;1", "--task-rewards", "1;2"]
    with kit.captured():
        assert main(["export", *ring, "--out", str(folder / "w.json")]) == 0
        assert main(["solve", "--world-file", str(folder / "w.json"), "--out", str(folder / "sol.npz")]) == 0
    from golemm_verify.files.world_file import load_solution

    sol = load_solution(folder / "sol.npz")
    np.save(folder / "wvf.npy", sol.q.astype(float))
    np.save(folder / "q.npy", sol.q.astype(float).max(axis=1))  # a wrong answer of the right shape (S, A)
    np.save(folder / "visits.npy", np.ones(sol.q.shape[::2], dtype=np.int64))  # update counts of a q answer
    (folder / "k.json").write_text('{"kind":  [[0.0, 0.0]]}')  # issue 25's crash
    (folder / "out").mkdir()
    (folder / "map.json").write_text('{"format": "golemm-verify/index-map", "version": 1, "goals": [0]}')
    return folder


def arguments(data: bytes) -> list[str]:
    """The command line of ``data``: one argument a line."""
    text = data.decode("utf-8", errors="surrogateescape")
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    return [line.removesuffix("\r") for line in lines]


def _skipped(argv: list[str]) -> bool:
    if not argv or argv[0] not in VERBS:
        return True
    for arg in argv:
        if arg.startswith(("/", "~")) or ".." in arg or "\x00" in arg:
            return True
        name = arg.split("=", 1)[0]
        if len(name) >= 3 and "--scheduler".startswith(name):
            return True
    return False


def _on_alarm(signum, frame):
    raise _Slow()


def TestOneInput(data: bytes) -> None:  # noqa: N802
    from golemm_verify.cli import EXIT_INTERNAL_ERROR, main

    argv = arguments(data)
    if _skipped(argv):
        return
    argv += {"check": ["--jobs", "1"], "experiment": ["--processes", "1"]}.get(argv[0], [])
    run = kit.workdir() / "run"
    shutil.rmtree(run, ignore_errors=True)
    shutil.copytree(fixtures(), run)
    before = kit.snapshot(run)
    cwd = os.getcwd()
    previous = signal.signal(signal.SIGVTALRM, _on_alarm)
    try:
        os.chdir(run)
        signal.setitimer(signal.ITIMER_VIRTUAL, TIME_LIMIT)
        with kit.captured() as (out, err):
            status = main(argv)
    except _Slow:
        SLOW.append(argv)
        print(f"#slow ({len(SLOW)}): {argv!r}", file=sys.__stderr__, flush=True)
        return
    finally:
        signal.setitimer(signal.ITIMER_VIRTUAL, 0)
        signal.signal(signal.SIGVTALRM, previous)
        os.chdir(cwd)
    errors = err.getvalue()
    assert status != EXIT_INTERNAL_ERROR and "Traceback" not in errors, f"{argv!r}: crash\n{errors}"
    assert status in (0, 1, 2), f"{argv!r}: exit status {status}\n{errors}"
    if status == 2:
        lines = [line for line in errors.splitlines() if "error:" in line]
        assert len(lines) == 1, f"{argv!r}: {len(lines)} error lines\n{errors}"
        after = kit.snapshot(run)
        assert after == before, f"{argv!r}: exit 2 but wrote {sorted(set(after.items()) ^ set(before.items()))}"
    with contextlib.suppress(OSError):
        shutil.rmtree(run)


if __name__ == "__main__":
    kit.fuzz(TestOneInput, TARGETS, slow_seconds=None)
