"""Resumable, parallel and distributable sweeps of experiment runs, stored run by run.

An experiment of Section 4 (Figures 3a, 3b and 4: "for each algorithm and each
number of goals, 512 runs were executed") is a list of :class:`Job` s, one per
run, and a module-level ``run_job(job) -> record`` that is deterministic in
``job.params`` (which carry the run's seed).  :func:`run_sweep` runs every job
whose record is not yet in the results store and appends each record the moment
it arrives, so an interrupted sweep loses nothing and resumes where it stopped;
:func:`read_store` gives the analysis ``{job id: record}``.  The order in which
runs finish never matters: everything is keyed by the job's readable id.

Runs execute in this process (``processes=1``), in a pool of spawned processes
(``processes > 1``), or on a dask.distributed cluster (``scheduler="tcp://..."``,
the ``experiments`` extra); all three give identical records.

The store (``docs/file-format.md``) is a JSON-lines file: a header line
``{"format": "golemm-verify/sweep", "version": 1, "sweep_id", "sweep_params",
"package", "package_version"}`` written atomically, then one line
``{"id", "params", "record"}`` per finished job, appended, flushed and fsync'ed
by the parent process only.  Resuming refuses (with
:class:`~golemm_verify.core.errors.SweepStoreError` naming the file, the line and the
field, the file untouched) a foreign, binary or corrupt file, another sweep's
store, and a stored job whose params differ from the job of the same id.  A
last line cut short by an interruption is dropped with a warning and the file is
repaired atomically; every complete record is kept.  While a sweep runs, its
store is locked (``flock``) against a second sweep writing into it.

>>> import tempfile, pathlib
>>> from golemm_verify.files._sweep_demo import demo_jobs, seeded_record
>>> jobs = demo_jobs(3)
>>> with tempfile.TemporaryDirectory() as d:
...     store = pathlib.Path(d) / "demo.jsonl"
...     records = run_sweep(jobs, seeded_record, store, sweep_id="demo", sweep_params={"size": 8},
...                         progress=False)
...     again = run_sweep(jobs, seeded_record, store, sweep_id="demo", sweep_params={"size": 8},
...                       progress=False)  # nothing left to run: read back from the store
...     stored = read_store(store, sweep_id="demo")
>>> sorted(records) == [job.id for job in jobs] and records == again == stored
True
"""

from __future__ import annotations

import contextlib
import json
import multiprocessing
import os
import signal
import sys
import threading
import uuid
import warnings
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import closing
from dataclasses import dataclass
from itertools import islice
from pathlib import Path

from tqdm import tqdm

from .. import __version__
from ..core.errors import SweepStoreError, WorldFileError
from .world_file import _DuplicateKey, _unique_keys, read_bounded, write_atomic, write_target

try:  # pragma: no cover - which branch runs depends on the platform
    import fcntl
except ImportError:  # pragma: no cover
    fcntl = None

STORE_FORMAT = "golemm-verify/sweep"
STORE_VERSION = 1
HEADER_KEYS = ("format", "version", "sweep_id", "sweep_params", "package", "package_version")
ENTRY_KEYS = ("id", "params", "record")
#: Largest store read (bytes): some thousand times a full sweep of the paper (about 1 kB a record).
MAX_STORE_BYTES = 2**30
DASK_HINT = "pip install golemm-verify[experiments]"
#: Jobs in flight per worker process: enough to keep workers busy, few enough to stop quickly.
_IN_FLIGHT_PER_PROCESS = 2


@dataclass(frozen=True)
class Job:
    """One run of a sweep: a readable id unique within the sweep and its JSON-serialisable settings.

    ``id`` follows bsuite's readable ids, e.g. ``"fig3a/goals=6/algorithm=cql/run=17"``; ``params``
    hold everything the run depends on, including its seed.
    """

    id: str
    params: dict


# ====================================================================== JSON
def _dumps(value) -> str:
    """Strict, compact JSON (no NaN or infinity), keys in insertion order."""
    return json.dumps(value, separators=(",", ":"), ensure_ascii=False, allow_nan=False)


def _canonical(value) -> str:
    """A JSON text equal for equal JSON values (keys sorted); ``1`` and ``1.0`` stay different."""
    return json.dumps(value, separators=(",", ":"), sort_keys=True, allow_nan=False)


def _json_value(value, what: str):
    """``value`` as it reads back from JSON (tuples become lists), or a SweepStoreError naming ``what``."""
    try:
        return json.loads(_dumps(value))
    except (TypeError, ValueError) as exc:
        raise SweepStoreError(f"{what} cannot be stored as strict JSON: {exc}") from None


def _difference(stored, given, where: str) -> str:
    """The first place where two JSON values differ, as ``"WHERE: the store has X, this sweep has Y"``."""
    if isinstance(stored, dict) and isinstance(given, dict):
        for key in sorted(set(stored) | set(given)):
            if key not in given:
                return f"{where}[{key!r}]: the store has {_dumps(stored[key])}, this sweep has no such key"
            if key not in stored:
                return f"{where}[{key!r}]: the store has no such key, this sweep has {_dumps(given[key])}"
            if _canonical(stored[key]) != _canonical(given[key]):
                return _difference(stored[key], given[key], f"{where}[{key!r}]")
    return f"{where}: the store has {_dumps(stored)}, this sweep has {_dumps(given)}"


# ====================================================================== reading a store
@dataclass(frozen=True)
class _Contents:
    """A parsed store: header (None for an empty file), entries by id, and the bytes to keep."""

    header: dict | None
    entries: dict[str, tuple[int, dict, dict]]  # id -> (line number, params, record)
    kept: bytes  # the file's bytes with a cut-short last line dropped (and a final newline)
    cut_short: int | None  # the number of a last line cut short by an interruption (not in entries)
    repair: str | None  # why ``kept`` differs from the file, or None


def _line_object(path: Path, number: int, raw: bytes) -> dict:
    try:
        if b"\x00" in raw:
            raise UnicodeDecodeError("utf-8", raw, raw.index(b"\x00"), raw.index(b"\x00") + 1, "NUL byte")
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise SweepStoreError(f"{path}: line {number} is not UTF-8 text (a binary file?)") from None
    try:
        value = json.loads(text, object_pairs_hook=_unique_keys, parse_constant=_no_constant)
    except _DuplicateKey as exc:
        raise SweepStoreError(f"{path}: line {number} repeats the key {exc.args[0]!r} in one object "
                              "(this module never writes that)") from None
    except RecursionError:
        raise SweepStoreError(f"{path}: line {number} is not valid JSON (nested too deeply)") from None
    except ValueError as exc:
        raise SweepStoreError(f"{path}: line {number} is not valid JSON ({exc})") from None
    if not isinstance(value, dict):
        raise SweepStoreError(f"{path}: line {number} must be a JSON object, got {type(value).__name__}")
    return value


def _no_constant(text: str):
    raise ValueError(f"{text} is not strict JSON (the writer never writes it)")


def _check_header(path: Path, header: dict) -> dict:
    if header.get("format") != STORE_FORMAT:
        raise SweepStoreError(
            f"{path}: not a golemm-verify sweep store (line 1 has format {_dumps(header.get('format'))}, "
            f"expected {_dumps(STORE_FORMAT)})"
        )
    if type(header.get("version")) is not int or header.get("version") != STORE_VERSION:  # not true, not 1.0
        raise SweepStoreError(
            f"{path}: sweep store version {_dumps(header.get('version'))}; this golemm-verify reads version "
            f"{STORE_VERSION}"
        )
    missing = [key for key in HEADER_KEYS if key not in header]
    if missing:
        raise SweepStoreError(f"{path}: line 1 (the header) lacks {', '.join(map(repr, missing))}")
    if not isinstance(header["sweep_id"], str) or not isinstance(header["sweep_params"], dict):
        raise SweepStoreError(f"{path}: line 1 (the header) needs a string sweep_id and an object sweep_params")
    return header


def _check_entry(path: Path, number: int, entry: dict) -> tuple[str, dict, dict]:
    if sorted(entry) != sorted(ENTRY_KEYS):
        raise SweepStoreError(
            f"{path}: line {number} must have exactly the keys {', '.join(ENTRY_KEYS)}, got {', '.join(entry)}"
        )
    job_id, params, record = entry["id"], entry["params"], entry["record"]
    if not isinstance(job_id, str) or not isinstance(params, dict) or not isinstance(record, dict):
        raise SweepStoreError(f"{path}: line {number} needs a string id and object params and record")
    return job_id, params, record


def _parse_store(path: Path, data: bytes) -> _Contents:
    """Parse a store's bytes (module docstring); raise SweepStoreError naming the file and line."""
    if not data:
        return _Contents(None, {}, b"", None, None)
    lines = data.split(b"\n")
    tail = lines.pop()  # b"" when the file ends with a newline
    if not lines:  # the header is written atomically with its newline: a file without one is not ours
        _line_object(path, 1, tail)
        raise SweepStoreError(f"{path}: not a golemm-verify sweep store (line 1 has no end of line)")
    header = _check_header(path, _line_object(path, 1, lines[0]))
    entries: dict[str, tuple[int, dict, dict]] = {}

    def add(number: int, raw: bytes) -> None:
        job_id, params, record = _check_entry(path, number, _line_object(path, number, raw))
        if job_id in entries:
            raise SweepStoreError(f"{path}: line {number} repeats job {job_id!r} of line {entries[job_id][0]}")
        entries[job_id] = (number, params, record)

    for number, raw in enumerate(lines[1:], start=2):
        add(number, raw)
    kept, cut_short, repair = data, None, None
    if tail:
        number = len(lines) + 1
        try:
            add(number, tail)
        except SweepStoreError:
            if not tail.startswith(b'{"id":'):  # not the start of a record this module writes
                raise
            kept, cut_short = data[: len(data) - len(tail)], number
            repair = f"line {number} was cut short (an interrupted write) and is dropped"
        else:
            kept = data + b"\n"
            repair = f"line {number} lacked its end of line, which is added"
    return _Contents(header, entries, kept, cut_short, repair)


def _read_bytes(path: Path) -> bytes:
    """The store's bytes: a regular file of at most :data:`MAX_STORE_BYTES` (a FIFO or device is never read)."""
    if path.is_dir():
        raise SweepStoreError(f"{path}: is a directory, not a sweep store")
    if not path.exists() and not path.is_symlink():
        raise SweepStoreError(f"{path}: no such sweep store")
    try:
        return read_bounded(path, MAX_STORE_BYTES, "sweep store")
    except WorldFileError as exc:
        raise SweepStoreError(str(exc)) from None


def _check_sweep(path: Path, header: dict, sweep_id: str | None, sweep_params: dict | None) -> None:
    if sweep_id is not None and header["sweep_id"] != sweep_id:
        raise SweepStoreError(
            f"{path}: belongs to another sweep: sweep_id: the store has {header['sweep_id']!r}, "
            f"this sweep has {sweep_id!r}"
        )
    if sweep_params is not None and _canonical(header["sweep_params"]) != _canonical(sweep_params):
        raise SweepStoreError(
            f"{path}: belongs to another sweep: {_difference(header['sweep_params'], sweep_params, 'sweep_params')}"
        )
    if header["package_version"] != __version__:
        warnings.warn(
            f"{path}: written by golemm-verify {header['package_version']}, read by {__version__}",
            stacklevel=3,
        )


def read_store(store, *, sweep_id: str | None = None, sweep_params: dict | None = None) -> dict[str, dict]:
    """``{job id: record}`` of every finished job in the sweep store ``store`` (file order).

    With ``sweep_id`` / ``sweep_params``, the store must belong to that sweep.  The file is never
    modified: a last line cut short (by an interrupted or still-running sweep) is skipped with a
    warning.  Problems raise :class:`~golemm_verify.core.errors.SweepStoreError` naming the file.
    """
    path = Path(store)
    contents = _parse_store(path, _read_bytes(path))
    if contents.header is None:
        raise SweepStoreError(f"{path}: is empty, not a sweep store")
    if contents.cut_short is not None:
        warnings.warn(f"{path}: line {contents.cut_short} is cut short (an interrupted or running sweep); "
                      "skipped it", stacklevel=2)
    _check_sweep(path, contents.header, sweep_id, sweep_params)
    return {job_id: record for job_id, (_, _, record) in contents.entries.items()}


# ====================================================================== writing a store
class _StoreWriter:
    """The open, locked store of a running sweep; appends one fsync'ed line per record."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.file = self._open_locked()

    def _open_locked(self):
        while True:
            try:
                fh = open(self.path, "ab", buffering=0)
            except OSError as exc:
                raise SweepStoreError(f"{self.path}: cannot open the sweep store: {exc.strerror or exc}") from None
            if fcntl is None:  # pragma: no cover - no advisory locks on this platform
                return fh
            try:
                fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                fh.close()
                raise SweepStoreError(f"{self.path}: is in use by another running sweep (locked)") from None
            try:
                if os.fstat(fh.fileno()).st_ino == os.stat(self.path).st_ino:
                    return fh
            except FileNotFoundError:
                pass
            fh.close()  # the file was replaced between open and lock: lock the new one

    def replace(self, data: bytes) -> None:
        """Atomically make ``data`` the store's contents (write-then-rename) and keep the lock."""
        try:
            write_atomic(self.path, data)
        except OSError as exc:
            raise SweepStoreError(f"{self.path}: cannot write the sweep store: {exc.strerror or exc}") from None
        old, self.file = self.file, self._open_locked()
        old.close()

    def append(self, line: str) -> None:
        data = memoryview((line + "\n").encode("utf-8"))
        try:
            while data:  # an unbuffered write may be short (a file-size limit): write the rest or fail
                data = data[self.file.write(data):]
            os.fsync(self.file.fileno())
        except OSError as exc:  # a full disk: what is cut short is dropped on resume, every complete line kept
            raise SweepStoreError(f"{self.path}: cannot append a record: {exc.strerror or exc}; the records "
                                  "before it are kept and rerunning resumes") from None

    def close(self) -> None:
        self.file.close()


def _header(sweep_id: str, sweep_params: dict) -> dict:
    return {
        "format": STORE_FORMAT,
        "version": STORE_VERSION,
        "sweep_id": sweep_id,
        "sweep_params": sweep_params,
        "package": "golemm-verify",
        "package_version": __version__,
    }


def _checked_jobs(jobs: Sequence[Job], sweep_id: str) -> list[Job]:
    """The jobs with params as they read back from JSON; ids must be unique non-empty strings."""
    checked, seen = [], set()
    for job in jobs:
        if not isinstance(job, Job) or not isinstance(job.id, str) or not job.id:
            raise SweepStoreError(f"sweep {sweep_id!r}: {job!r} is not a Job with a non-empty string id")
        if job.id in seen:
            raise SweepStoreError(f"sweep {sweep_id!r}: job id {job.id!r} occurs twice")
        if not isinstance(job.params, dict):
            raise SweepStoreError(f"sweep {sweep_id!r}: job {job.id!r}: params must be a dict")
        seen.add(job.id)
        checked.append(Job(job.id, _json_value(job.params, f"sweep {sweep_id!r}: job {job.id!r}: params")))
    return checked


def _record_line(job: Job, record) -> str:
    if not isinstance(record, dict):
        raise SweepStoreError(f"job {job.id!r}: run_job returned a {type(record).__name__}; a record is a dict")
    try:
        return _dumps({"id": job.id, "params": job.params, "record": record})
    except (TypeError, ValueError) as exc:
        raise SweepStoreError(f"job {job.id!r}: the record cannot be stored as strict JSON: {exc}") from None


# ====================================================================== executing jobs
def _in_process(jobs: list[Job], run_job) -> Iterator[tuple[Job, dict]]:
    for job in jobs:
        yield job, run_job(job)


def _stop_workers(executor: ProcessPoolExecutor) -> None:
    """Cancel queued work and end the worker processes now (their runs in progress are lost)."""
    terminate = getattr(executor, "terminate_workers", None)  # Python >= 3.14
    if terminate is not None:  # pragma: no cover
        terminate()
        return
    for process in list((getattr(executor, "_processes", None) or {}).values()):
        process.terminate()
    executor.shutdown(wait=True, cancel_futures=True)


def _worker_died(in_flight: list[Job], exc: BrokenProcessPool) -> SweepStoreError:
    names = ", ".join(repr(job.id) for job in in_flight)
    return SweepStoreError(
        f"a worker process died running one of {names} ({exc}); it was killed, ran out of memory, or could "
        "not import the caller's main module (spawned workers re-import it: guard the sweep with "
        "`if __name__ == '__main__':` and run it from a file)"
    )


#: Seconds between a worker's checks that its parent is alive (where the kernel cannot tell it).
_PARENT_POLL_SECONDS = 1.0


def _worker_start(parent: int) -> None:
    """Worker initializer: Ctrl-C is the parent's to handle, and the worker ends when its parent dies.

    A parent killed outright (SIGKILL, which no handler sees) must not leave its workers, and the
    resource tracker they keep alive, running.  On Linux the kernel sends the worker SIGKILL when its
    parent dies (``prctl(PR_SET_PDEATHSIG)``); everywhere a daemon thread also checks the parent's pid.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL), 0, 0, 0)  # PR_SET_PDEATHSIG = 1
        except (OSError, AttributeError):  # pragma: no cover - no prctl: the thread below still watches
            pass
    if os.getppid() != parent:  # the parent died before the watch was set up
        os._exit(1)

    def watch() -> None:
        while True:
            threading.Event().wait(_PARENT_POLL_SECONDS)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="golemm-parent-watch", daemon=True).start()


def _in_processes(jobs: list[Job], run_job, processes: int) -> Iterator[tuple[Job, dict]]:
    """Run ``jobs`` in spawned worker processes, submitting a few at a time; yield as they finish."""
    executor = ProcessPoolExecutor(
        max_workers=min(processes, len(jobs)), mp_context=multiprocessing.get_context("spawn"),
        initializer=_worker_start, initargs=(os.getpid(),),
    )
    queue = iter(jobs)
    running = {executor.submit(run_job, job): job for job in islice(queue, processes * _IN_FLIGHT_PER_PROCESS)}
    try:
        while running:
            finished, _ = wait(running, return_when=FIRST_COMPLETED)
            # successful runs first, so that a failure among them loses no finished record
            for future in sorted(finished, key=lambda f: f.exception() is not None):
                job = running.pop(future)
                try:
                    record = future.result()
                except BrokenProcessPool as exc:
                    raise _worker_died([job, *running.values()], exc) from None
                yield job, record
                for following in islice(queue, 1):
                    try:
                        running[executor.submit(run_job, following)] = following
                    except BrokenProcessPool as exc:
                        raise _worker_died(list(running.values()), exc) from None
    except BaseException:  # an interrupt, a failed run, or the caller closing us: stop everything
        for future in running:
            future.cancel()
        _stop_workers(executor)
        raise
    executor.shutdown(wait=True)


def _on_dask(jobs: list[Job], run_job, scheduler: str) -> Iterator[tuple[Job, dict]]:
    """Run ``jobs`` on the dask.distributed scheduler at ``scheduler``; yield them as they finish."""
    try:
        from dask.distributed import Client, as_completed
        from distributed.comm import parse_address
        from distributed.comm.addressing import parse_host_port
    except ImportError:
        raise SweepStoreError(
            f"running a sweep on the scheduler {scheduler} needs dask.distributed: {DASK_HINT}"
        ) from None
    try:  # before a Client exists: a half-built one stalls the interpreter's exit for a minute
        scheme, location = parse_address(scheduler)
        if scheme in ("tcp", "tls", "ws", "wss"):
            parse_host_port(location)
    except (ValueError, TypeError) as exc:
        raise SweepStoreError(f"cannot reach the dask scheduler {scheduler}: {exc}") from None
    try:
        client = Client(scheduler, timeout="30s", set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        raise SweepStoreError(f"cannot reach the dask scheduler {scheduler}: {exc}") from None
    try:
        prefix = f"golemm-sweep-{uuid.uuid4().hex[:12]}"
        keys = [f"{prefix}-{i}" for i in range(len(jobs))]
        futures = client.map(run_job, jobs, key=keys, pure=False)
        job_of = dict(zip(keys, jobs, strict=True))
        pending = dict(zip(keys, futures, strict=True))
        try:
            for future in as_completed(futures, loop=client.loop):
                pending.pop(future.key)
                yield job_of[future.key], future.result()
        except BaseException:
            client.cancel(list(pending.values()))
            raise
    finally:
        client.close()


# ====================================================================== the sweep
class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C or SIGTERM stopped a sweep; the message says how many runs are kept and that rerunning resumes."""

    def __init__(self, message: str, signum: int) -> None:
        super().__init__(message)
        self.signum = signum


@contextlib.contextmanager
def _interruptible():
    """SIGINT and SIGTERM raise KeyboardInterrupt in the main thread for the block (and yield which came).

    So a sweep stops its workers and releases their queues and semaphores in order (no
    "leaked semaphore" warning) instead of the process ending wherever it stands.
    """
    caught: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield caught
        return

    def interrupt(signum, frame):
        caught.append(signum)
        raise KeyboardInterrupt

    previous = {signum: signal.signal(signum, interrupt) for signum in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield caught
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, signal.SIG_DFL if handler is None else handler)


def run_sweep(
    jobs: Sequence[Job],
    run_job: Callable[[Job], dict],
    store: Path | str,
    *,
    sweep_id: str,
    sweep_params: dict,
    processes: int = 1,
    scheduler: str | None = None,
    progress: bool = True,
    resume: bool = True,
) -> dict[str, dict]:
    """Run every job not yet in ``store``, append each finished record at once; return {job.id: record}.

    ``run_job`` is a module-level (picklable) function, deterministic in ``job.params``; a record is
    a JSON-serialisable dict and is returned as it reads back from the store, so a resumed sweep
    returns exactly what an uninterrupted one does.  The result holds every job of ``jobs`` in
    their order (records of other ids in the store are kept but not returned).

    ``processes=1`` runs in this process, ``processes > 1`` in that many spawned worker processes;
    ``scheduler="tcp://host:port"`` runs on that dask.distributed cluster (``processes`` is then
    unused).  A tqdm bar on stderr (``progress=False``: none) counts done/total runs, including
    those already stored.  ``resume=False`` refuses an existing non-empty store.  On
    KeyboardInterrupt (or a failing run) no further job starts, queued work is cancelled, every
    finished record stays on disk, and the exception is re-raised; SIGINT and SIGTERM are turned
    into :class:`SweepInterrupted` (a KeyboardInterrupt) saying how many runs are kept.  Worker
    processes end with their parent, even one killed by SIGKILL.
    """
    path = Path(store)
    if not isinstance(sweep_id, str) or not sweep_id:
        raise SweepStoreError(f"{path}: sweep_id must be a non-empty string, got {sweep_id!r}")
    if not isinstance(sweep_params, dict):
        raise SweepStoreError(f"{path}: sweep_params must be a dict, got {type(sweep_params).__name__}")
    if isinstance(processes, bool) or not isinstance(processes, int) or processes < 1:
        raise SweepStoreError(f"sweep {sweep_id!r}: processes must be an integer >= 1, got {processes!r}")
    jobs = _checked_jobs(jobs, sweep_id)
    header = _header(sweep_id, _json_value(sweep_params, f"sweep {sweep_id!r}: sweep_params"))
    if not path.parent.is_dir():
        raise SweepStoreError(f"{path}: cannot write the sweep store: directory {path.parent} does not exist")
    if path.is_dir():
        raise SweepStoreError(f"{path}: is a directory, not a sweep store")
    try:
        write_target(path, "sweep store")  # a FIFO, a device or a dangling link: refused, never opened
    except WorldFileError as exc:
        raise SweepStoreError(str(exc)) from None
    if not resume and path.exists() and path.stat().st_size > 0:
        raise SweepStoreError(f"{path}: already exists; refusing to overwrite it (resume it, or choose another file)")

    writer = _StoreWriter(path)
    try:
        contents = _parse_store(path, _read_bytes(path))
        if contents.header is None:
            writer.replace((_dumps(header) + "\n").encode("utf-8"))
        else:
            _check_sweep(path, contents.header, sweep_id, header["sweep_params"])
        for job in jobs:
            if job.id in contents.entries:
                number, params, _ = contents.entries[job.id]
                if _canonical(params) != _canonical(job.params):
                    raise SweepStoreError(
                        f"{path}: line {number}: job {job.id!r} was run with other params: "
                        f"{_difference(params, job.params, 'params')}"
                    )
        if contents.repair is not None:
            warnings.warn(f"{path}: {contents.repair}; repaired ({len(contents.entries)} records kept)", stacklevel=2)
            writer.replace(contents.kept)

        results = {job.id: contents.entries[job.id][2] for job in jobs if job.id in contents.entries}
        pending = [job for job in jobs if job.id not in contents.entries]
        if pending and scheduler is not None:
            execution = _on_dask(pending, run_job, scheduler)
        elif processes > 1 and len(pending) > 1:
            execution = _in_processes(pending, run_job, processes)
        else:
            execution = _in_process(pending, run_job)
        bar = tqdm(
            total=len(jobs), initial=len(results), desc=sweep_id, unit="run", file=sys.stderr,
            disable=not progress,
        )
        try:
            with _interruptible() as caught, bar, closing(execution):
                for job, record in execution:
                    line = _record_line(job, record)
                    writer.append(line)
                    results[job.id] = json.loads(line)["record"]
                    bar.update()
        except KeyboardInterrupt as exc:
            if isinstance(exc, SweepInterrupted):
                raise
            signum = caught[0] if caught else int(signal.SIGINT)
            raise SweepInterrupted(
                f"{len(results)} of {len(jobs)} runs are kept in {path} (every finished run); rerun the same "
                "command to resume with the others", signum) from None
    finally:
        writer.close()
    return {job.id: results[job.id] for job in jobs}
