"""The ``golemm-verify`` command line (console script ``golemm_verify.cli:main``).

Subcommands
-----------
``solve``
    Build (or load) a world and a task, solve ``Q*`` of the task (Section 2)
    and the world value function ``Q-bar*`` of Definitions 1-3 exactly, and
    print a summary: sizes, reward bounds, ``D`` and the penalty ``R~_min``,
    sweeps and times, and at a few joint states ``V*(s)``, the greedy action,
    ``max_g V-bar*(s, g)`` (equal to ``V*(s)`` by Theorem 1 (ii)) and the
    greedy rollout.
``check``, ``scopes``, ``reproduce``, ``claims``, ``theorems``
    Claim checking (Section 3, Appendix A.1) and its reports.
``compare``, ``export``
    Judging another implementation's answer; writing world files.
``learn``, ``experiment``
    The learners of Section 3.4 judged by the oracle; the experiments of Section 4.
``crosscheck``
    A second opinion from Storm's exact engine.

Each verb is the module of its name in this package (``add_parser(subparsers)`` and ``run(args)``); what
verbs share is in :mod:`._args` (argument syntax, world options, progress bar, exit statuses) and
:mod:`._learning` (the learning options of ``learn`` and ``experiment``).

Joint-state syntax of ``--state``
---------------------------------
Agents are separated by ``;`` and the components of one agent's local-state
label by ``,``: ``"1,1,0;2,2,0"`` is the grid joint state with agent 0 at
``(1, 1, done=False)`` and agent 1 at ``(2, 2, done=False)``.  A component is
read as an integer when it looks like one, ``true``/``false`` as booleans
(``0``/``1`` also match booleans, as in Python), ``none`` as None, anything
else as a string.  One component gives a scalar label, several a tuple.

Exit statuses
-------------
Every :class:`~golemm_verify.core.errors.GolemmError` (bad input), an operating-system
error (a file that cannot be written, a full disk) and running out of memory end
the command with one line ``error: <message>`` on stderr and exit status 2; bad
usage also exits 2.  Status 1 is reserved for a result (``check``: a verdict
differs from the record; ``compare``: beyond the tolerance; ``reproduce``: the
case does not reproduce).  Any other exception is a bug in golemm-verify: it is
reported as ``internal error: ...`` with its traceback and exit status
:data:`EXIT_INTERNAL_ERROR` (70, ``EX_SOFTWARE`` of sysexits.h), so that a crash
never looks like a verdict.  Ctrl-C and SIGTERM exit 128 + the signal number.
"""

from __future__ import annotations

import argparse
import sys

from ..core.errors import GolemmError
from . import check, claims, compare, crosscheck, experiment, export, learn, reproduce, scopes, solve, theorems
from ._args import (  # noqa: F401  (re-exported: documented and tested here)
    EXIT_INTERNAL_ERROR,
    CommandLineError,
    attach_negative_values,
    format_joint_state,
    parse_joint_state,
    progress_bar,
)

#: The verbs' modules, in the order ``golemm-verify --help`` lists them; each has ``add_parser(subparsers)``,
#: which sets ``run`` as the parsed arguments' ``func``.
_VERBS = (solve, check, scopes, reproduce, claims, theorems, compare, export, learn, experiment, crosscheck)


# ====================================================================== parser
def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="golemm-verify",
        description=(
            "Exact oracle and theorem checks for 'Optimal Task Generalisation in Cooperative "
            "Multi-Agent RL' (GOLeMM)."
        ),
    )
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for verb in _VERBS:
        verb.add_parser(subparsers)
    return parser


# ====================================================================== main
def main(argv=None) -> int:
    """Entry point; returns the exit status (0 ok, 2 for errors and bad usage)."""
    parser = build_parser()
    argv = attach_negative_values([str(x) for x in (sys.argv[1:] if argv is None else argv)])
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, or a usage error already printed by argparse
        return exc.code if isinstance(exc.code, int) else 2
    if getattr(args, "func", None) is None:
        parser.print_help(sys.stderr)
        return 2
    previous = _install_stop_handlers()
    try:
        status = int(args.func(args) or 0)
        sys.stdout.flush()  # a closed pipe shows here, inside the handler below, not at interpreter exit
        return status
    except GolemmError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        import signal

        signum = getattr(exc, "signum", signal.SIGINT)  # a stopped sweep says which signal and what it kept
        detail = f"{exc}; " if str(exc) else ""
        print(f"{_STOP_MESSAGES.get(signal.Signals(signum).name, 'interrupted')}; {detail}every file written is "
              "complete (old or new), no temporary file is left", file=sys.stderr)
        return 128 + int(signum)
    except MemoryError:
        print("error: out of memory; give a smaller world or input, or lower --memory-budget", file=sys.stderr)
        return 2
    except BrokenPipeError:  # e.g. `golemm-verify claims | head -1`: the reader left; stop quietly
        _silence_stdout()
        return 141
    except OSError as exc:  # the environment refused: a full disk, a directory without write permission
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2
    except Exception as exc:  # a bug: never exit 1, which means a result
        import traceback

        traceback.print_exc(file=sys.stderr)
        print(f"internal error: {type(exc).__name__}: {exc} (a bug in golemm-verify; please report it with the "
              f"traceback above); exit status {EXIT_INTERNAL_ERROR}", file=sys.stderr)
        return EXIT_INTERNAL_ERROR
    finally:
        _restore_handlers(previous)


_STOP_MESSAGES = {"SIGINT": "interrupted", "SIGTERM": "terminated (SIGTERM)"}


def _stop(signum, frame) -> None:
    """Ctrl-C or SIGTERM: one line on stderr, our worker processes stopped, exit 128 + signal number.

    Files are safe to leave at any moment: every write holds these signals back
    until it is complete (:func:`golemm_verify.files.world_file.write_atomic`).  Exiting
    here, instead of raising, cannot be swallowed by code that ignores exceptions
    (garbage-collector callbacks, ``__del__``).
    """
    import multiprocessing
    import os
    import signal

    try:
        sys.stdout.flush()
    except (OSError, ValueError):
        pass
    name = signal.Signals(signum).name
    sys.stderr.write(f"{_STOP_MESSAGES.get(name, name)}; every file written is complete (old or new), "
                     "no temporary file is left\n")
    sys.stderr.flush()
    for process in multiprocessing.active_children():  # our own workers only
        process.terminate()
    os._exit(128 + signum)


def _install_stop_handlers():
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        return None
    return {s: signal.signal(s, _stop) for s in (signal.SIGINT, signal.SIGTERM)}


def _restore_handlers(previous) -> None:
    import signal

    for signum, handler in (previous or {}).items():
        signal.signal(signum, handler)


def _silence_stdout() -> None:
    """Point stdout at /dev/null so that the interpreter's final flush does not raise again."""
    import os

    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass
