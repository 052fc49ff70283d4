"""What the fuzz harnesses of this folder share (issue 25): the property, the fixed worlds, the atheris driver.

Each harness ``fuzz_<target>.py`` defines ``TestOneInput(data: bytes)``: the property that an input gives a
result or the documented refusal (a :class:`~golemm_verify.core.errors.GolemmError`; on the command line one
``error:`` line, exit status 2 and nothing written); any other exception escapes and is a crash.  The
harnesses import golemm_verify only inside their functions and atheris only in :func:`fuzz`, so that
``tests/test_fuzz_corpus.py`` replays the committed corpus and crash files through the same
``TestOneInput`` with plain pytest, atheris not installed.

Instrumentation.  :func:`fuzz` imports the package first, uninstrumented, then instruments function by
function (``atheris.instrument_func``) the plain Python functions and methods of the harness's target
modules.  The compiled kernels are never touched: the modules that hold only numba loops
(:data:`NEVER_INSTRUMENTED`: ``golemm_verify.core.fastsolve._kernels``, ``golemm_verify.learning.kernels``,
``golemm_verify.core._jit``) are excluded by name, and elsewhere an ``@njit`` function is a numba dispatcher
(it has ``py_func``), which the walk skips rather than unwrap: rewriting the bytecode numba types from
breaks its typing (tried: ``core.world``'s kernels then fail in ``nopython_type_inference``).
"""

from __future__ import annotations

import contextlib
import functools
import importlib
import inspect
import io
import os
import pkgutil
import shutil
import sys
import tempfile
import time
import types
import warnings
from pathlib import Path

HERE = Path(__file__).resolve().parent
CORPUS = HERE / "corpus"
CRASHES = HERE / "crashes"

#: Slowest input allowed while fuzzing (seconds); checked by :func:`fuzz`, not by the corpus replay, whose
#: first input also pays for numba's compilation.
SLOW_SECONDS = 1.0

#: Modules never instrumented: numba kernels only.
NEVER_INSTRUMENTED = ("golemm_verify.core.fastsolve._kernels", "golemm_verify.learning.kernels",
                      "golemm_verify.core._jit")

#: What every harness instruments unless it names its own: the file formats and the checks of a world.
DEFAULT_TARGETS = ("golemm_verify.files", "golemm_verify.core.world", "golemm_verify.core.arithmetic")


class Refused:
    """The documented refusal of an input (a :class:`GolemmError`), as a value."""

    def __init__(self, error: Exception) -> None:
        self.error = error

    def __repr__(self) -> str:
        return f"Refused({self.error})"


def result_or_refusal(call, *args, **kwargs):
    """``call(*args, **kwargs)``, or :class:`Refused` for a :class:`GolemmError`; anything else escapes."""
    from golemm_verify.core.errors import GolemmError

    try:
        return call(*args, **kwargs)
    except GolemmError as exc:
        message = str(exc)
        assert message and "\n" not in message.strip() or len(message) < 10_000, "an unreadable error message"
        return Refused(exc)


@functools.cache
def workdir() -> Path:
    """A private scratch folder of this process (removed at exit by :func:`fuzz`; tmp otherwise)."""
    return Path(tempfile.mkdtemp(prefix="golemm-fuzz-"))


def input_file(name: str, data: bytes) -> Path:
    """``data`` written as ``name`` in :func:`workdir` (anything of that name before removed first)."""
    path = workdir() / name
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    elif path.exists() or path.is_symlink():
        path.unlink()
    path.write_bytes(data)
    return path


@functools.cache
def ring():
    """The readers' world: a ring of 3 cells, 2 agents, goal cells {0, 2} and {1} (two joint goals, so that a
    WVF's goal axis is not trivial), and its task (terminal rewards 1, 2 and 3)."""
    from golemm_verify.core.world import Task
    from golemm_verify.core.worlds import ring_world

    world = ring_world(n_agents=2, ring_size=3, goals=((0, 2), (1,)))
    return world, Task.from_rewards(world, ((1, 2), (3,)), name="task")


@functools.cache
def ring_map_doc() -> dict:
    """A valid index map of :func:`ring`: their joint actions and joint goals in reverse order."""
    from golemm_verify.files.world_format import encode_label

    world, _ = ring()
    return {"format": "golemm-verify/index-map", "version": 1,
            "actions": [encode_label(world.action_label(a)) for a in reversed(range(world.n_actions))],
            "goals": [[encode_label(g) for g in world.joint_goal_label(k)]
                      for k in reversed(range(world.n_joint_goals))]}


@functools.cache
def ring_map():
    """:func:`ring_map_doc` loaded."""
    import json

    from golemm_verify.files.answers import load_index_map

    return load_index_map(input_file("fixed-map.json", json.dumps(ring_map_doc()).encode()), ring()[0])


def sniff_suffix(data: bytes) -> str:
    """The extension a reader picks its format by, guessed from the content (the corpus files are plain
    files of their format): ``.npy``, ``.npz``, ``.json`` or ``.csv``."""
    if data.startswith(b"\x93NUMPY"):
        return ".npy"
    if data.startswith(b"PK"):
        return ".npz"
    if data.lstrip(b" \t\r\n\xef\xbb\xbf")[:1] in (b"{", b"["):
        return ".json"
    return ".csv"


def with_zip_crcs_repaired(data: bytes) -> bytes | None:
    """``data`` (a zip archive) with the CRC-32 of every stored (uncompressed) member recomputed, in its local
    header and its central-directory entry; None if ``data`` is no such archive or nothing changed.

    A byte mutation inside a stored member otherwise always ends at the CRC check (a refusal), so the readers
    behind it (the ``.npy`` header, the embedded world) would never see a mutated value.
    """
    import struct
    import zipfile
    import zlib

    try:
        with zipfile.ZipFile(io.BytesIO(data)) as archive:
            infos = archive.infolist()
    except Exception:  # noqa: BLE001 - not an archive zipfile reads: nothing to repair
        return None
    out = bytearray(data)
    central = {}
    i = out.find(b"PK\x01\x02")
    while i >= 0 and i + 46 <= len(out):
        n = struct.unpack_from("<H", out, i + 28)[0]
        central.setdefault(bytes(out[i + 46:i + 46 + n]), i)
        i = out.find(b"PK\x01\x02", i + 4)
    for info in infos:
        at = info.header_offset
        if info.compress_type != zipfile.ZIP_STORED or out[at:at + 4] != b"PK\x03\x04" or at + 30 > len(out):
            continue
        n, x = struct.unpack_from("<HH", out, at + 26)
        start = at + 30 + n + x
        crc = zlib.crc32(out[start:start + info.compress_size]) & 0xFFFFFFFF
        struct.pack_into("<I", out, at + 14, crc)
        where = central.get(info.orig_filename.encode("utf-8", "replace"))
        if where is not None:
            struct.pack_into("<I", out, where + 16, crc)
    out = bytes(out)
    return None if out == data else out


# ====================================================================== files of the corpus
def corpus_files(target: str) -> list[Path]:
    """The committed seeds of ``target`` and its saved crash inputs (``crashes/<target>/``), sorted."""
    out = []
    for root in (CORPUS / target, CRASHES / target):
        if root.is_dir():
            out += sorted(p for p in root.rglob("*") if p.is_file() and not p.name.startswith("."))
    return out


# ====================================================================== the atheris driver
def _functions_of(module: types.ModuleType):
    """Every plain Python function and method defined in ``module`` (decorators unwrapped)."""
    seen = set()

    def visit(obj, depth=0):
        if depth > 3:
            return
        if isinstance(obj, (staticmethod, classmethod)):
            obj = obj.__func__
        if isinstance(obj, property):
            for f in (obj.fget, obj.fset, obj.fdel):
                if f is not None:
                    visit(f, depth)
            return
        if hasattr(obj, "py_func"):  # a numba dispatcher: its Python function is what numba compiles
            return
        if callable(obj) and not isinstance(obj, type):
            with contextlib.suppress(Exception):
                obj = inspect.unwrap(obj)
        if isinstance(obj, types.FunctionType):
            if obj.__module__ == module.__name__ and id(obj) not in seen:
                seen.add(id(obj))
                yield_list.append(obj)
        elif isinstance(obj, type) and obj.__module__ == module.__name__ and id(obj) not in seen:
            seen.add(id(obj))
            for value in vars(obj).values():
                visit(value, depth + 1)

    yield_list: list = []
    for value in list(vars(module).values()):
        visit(value)
    return yield_list


def _modules(prefixes) -> list[types.ModuleType]:
    out = []
    for prefix in prefixes:
        module = importlib.import_module(prefix)
        out.append(module)
        if hasattr(module, "__path__"):
            for info in pkgutil.walk_packages(module.__path__, prefix + "."):
                if info.name.startswith(NEVER_INSTRUMENTED):
                    continue
                with contextlib.suppress(ImportError):  # an optional dependency missing: not a target then
                    out.append(importlib.import_module(info.name))
    return [m for m in out if not m.__name__.startswith(NEVER_INSTRUMENTED)]


def instrument(targets=DEFAULT_TARGETS) -> int:
    """Instrument the functions of ``targets`` (module or package names) in place; return how many."""
    import atheris

    importlib.import_module("golemm_verify")
    for name in NEVER_INSTRUMENTED:  # imported (and compiled lazily) as they are
        importlib.import_module(name)
    count = 0
    for module in _modules(targets):
        for function in _functions_of(module):
            atheris.instrument_func(function)
            count += 1
    return count


def fuzz(test_one_input, targets=DEFAULT_TARGETS, *, slow_seconds: float | None = SLOW_SECONDS) -> None:
    """Run libFuzzer (atheris) on ``test_one_input`` with the command line's options (``-max_total_time``,
    ``-atheris_runs``, corpus folders), each input after the first also held to ``slow_seconds``."""
    import atheris

    count = instrument(targets)
    print(f"#fuzzkit: {count} functions instrumented in {', '.join(targets)}", file=sys.stderr, flush=True)

    def timed(data: bytes) -> None:
        start = time.perf_counter()
        try:
            test_one_input(data)
        except BaseException:  # saved here too: libFuzzer's own artifact is lost when the crash ends by a signal
            import hashlib

            Path(f"crash-{hashlib.sha1(data).hexdigest()}").write_bytes(data)
            raise
        elapsed = time.perf_counter() - start
        if slow_seconds is not None and elapsed > slow_seconds and _warm[0]:
            # once more: the first input of a new dtype or code path pays for numba's compilation and for
            # lazy imports (a world file whose rewards need int16 took 1.2 s once, then 7 ms)
            start = time.perf_counter()
            test_one_input(data)
            again = time.perf_counter() - start
            if again > slow_seconds:
                import hashlib

                Path(f"slow-{hashlib.sha1(data).hexdigest()}").write_bytes(data)
                raise AssertionError(f"slow input: {elapsed:.2f} s, then {again:.2f} s, over {slow_seconds} s")
        _warm[0] = True

    _warm = [False]
    warnings.simplefilter("ignore")  # a repaired store or a weak penalty warns: a result, not a crash
    try:
        atheris.Setup(sys.argv, timed)
        atheris.Fuzz()
    finally:
        shutil.rmtree(workdir(), ignore_errors=True)


@contextlib.contextmanager
def captured():
    """stdout and stderr of the block, as two StringIO objects."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        yield out, err


def snapshot(folder: Path) -> dict:
    """Every file below ``folder`` with its size and modification time (what 'nothing written' compares)."""
    out = {}
    for root, dirs, files in os.walk(folder):
        for name in dirs + files:
            p = Path(root) / name
            with contextlib.suppress(OSError):
                st = p.lstat()
                out[str(p.relative_to(folder))] = (st.st_size, st.st_mtime_ns)
    return out
