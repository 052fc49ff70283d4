"""Solution files: a NumPy ``.npz`` archive (format id ``"golemm-verify/solution"``, version 1) holding the
raw arrays of a :class:`~golemm_verify.core.solve.TaskSolution` (``Q*``, ``V*``) or a
:class:`~golemm_verify.core.solve.WVFSolution` (``Q-bar*``, ``V-bar*`` of Definition 3), read back without pickle
and bounded (:func:`read_npy`; docs/file-format.md)."""

from __future__ import annotations

import io
import math
import zipfile
import zlib
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np

from ..core.errors import WorldFileError
from ..core.solve import TaskSolution, WVFSolution
from ..core.world import Task, World
from ._errors import _bad, _fail
from ._json import strict_json
from .atomic import _prepare_target, _write_atomic, open_zip
from .world_format import (
    MAX_WORLD_FILE_BYTES,
    _compact,
    _parse_rational,
    dumps_world,
    loads_world,
    rational_string,
    task_from_dict,
    task_to_dict,
    world_to_dict,
)

SOLUTION_FORMAT = "golemm-verify/solution"
SOLUTION_VERSION = 1
#: Largest solution archive member read (bytes, uncompressed).
MAX_SOLUTION_MEMBER_BYTES = 4 * 2**30

#: Arrays every version-1 solution archive holds.
SOLUTION_KEYS = (
    "format",
    "version",
    "kind",
    "arithmetic",
    "raw_encoding",
    "q_raw",
    "v_raw",
    "denominator",
    "penalty",
    "sweeps",
    "joint_goals",
    "task",
    "world",
)


@dataclass(frozen=True, eq=False)
class SolutionFile:
    """A loaded solution archive.

    ``q_raw`` / ``v_raw`` are float64 (``arithmetic == "float"``) or integer
    numerators over ``denominator`` (int64, or an object array of Python ints
    when they were stored as decimal strings).  ``kind`` is ``"task"``
    (``Q*[s, a]``, ``V*[s]``) or ``"wvf"`` (``Q-bar*[s, g, a]``, ``V-bar*[s, g]``);
    ``penalty`` is ``R~_min`` (None for a task solution).
    """

    kind: str
    arithmetic: str
    q_raw: np.ndarray
    v_raw: np.ndarray
    denominator: int
    penalty: Fraction | None
    sweeps: int
    joint_goals: np.ndarray
    world: World
    task: Task
    version: int = SOLUTION_VERSION

    def to_solution(self) -> TaskSolution | WVFSolution:
        """The :class:`TaskSolution` or :class:`WVFSolution` these arrays came from."""
        if self.kind == "task":
            return TaskSolution(
                self.world,
                self.task,
                self.arithmetic,
                self.q_raw,
                self.v_raw,
                self.denominator,
                self.sweeps,
            )
        return WVFSolution(
            self.world,
            self.task,
            self.penalty,
            self.arithmetic,
            self.q_raw,
            self.v_raw,
            self.denominator,
            self.sweeps,
        )

    @property
    def q(self) -> np.ndarray:
        return self.to_solution().q

    @property
    def v(self) -> np.ndarray:
        return self.to_solution().v


def _encode_raw(raw: np.ndarray, arithmetic: str) -> tuple[str, np.ndarray]:
    raw = np.asarray(raw)
    if arithmetic == "float":
        return "float64", np.asarray(raw, dtype=np.float64)
    if raw.dtype != object:
        return "int64", np.asarray(raw, dtype=np.int64)
    flat = [int(x) for x in raw.ravel()]
    if all(-(2**63) <= x < 2**63 for x in flat):
        return "int64", np.array(flat, dtype=np.int64).reshape(raw.shape)
    return "decimal", np.array([str(x) for x in flat], dtype=np.str_).reshape(raw.shape)


def _encode_pair(q_raw, v_raw, arithmetic: str) -> tuple[str, np.ndarray, np.ndarray]:
    """One encoding for both arrays: decimal strings if either needs them."""
    q_enc, q = _encode_raw(q_raw, arithmetic)
    v_enc, v = _encode_raw(v_raw, arithmetic)
    if "decimal" in (q_enc, v_enc):
        return "decimal", q.astype(np.str_), v.astype(np.str_)
    return q_enc, q, v


def _decode_raw(arr: np.ndarray, encoding: str, path, key: str) -> np.ndarray:
    if encoding == "float64" and arr.dtype == np.float64:
        return arr
    if encoding == "int64" and arr.dtype == np.int64:
        return arr
    if encoding == "decimal" and arr.dtype.kind == "U":
        try:
            flat = [int(x) for x in arr.ravel().tolist()]
        except ValueError:
            raise _bad(path, key, "decimal integer strings", arr.ravel()[:3].tolist()) from None
        out = np.empty(len(flat), dtype=object)
        out[:] = flat
        return out.reshape(arr.shape)
    raise _bad(
        path,
        key,
        f"an array matching raw_encoding {encoding!r}",
        f"dtype {arr.dtype}",
        described=True,
    )


def save_solution(path, solution: TaskSolution | WVFSolution, *, overwrite: bool = False) -> Path:
    """Write ``solution`` as a version-1 ``.npz`` solution archive (atomically); return the path.

    An existing file is refused unless ``overwrite`` is True.  The archive
    embeds the world (with the solved task) as world-file JSON.
    """
    if isinstance(solution, WVFSolution):
        kind, penalty = "wvf", rational_string(solution.penalty)
    elif isinstance(solution, TaskSolution):
        kind, penalty = "task", ""
    else:
        raise WorldFileError(f"cannot save a {type(solution).__name__} as a solution file")
    path = _prepare_target(path, "solution")
    if path.exists() and not overwrite:
        raise _fail(path, "already exists; refusing to overwrite it (pass overwrite=True; on the command line, "
                          "--overwrite)")
    encoding, q_raw, v_raw = _encode_pair(solution.q_raw, solution.v_raw, solution.arithmetic)
    world_text = dumps_world(world_to_dict(solution.world, (solution.task,)))
    arrays = {
        "format": np.array(SOLUTION_FORMAT),
        "version": np.array(SOLUTION_VERSION, dtype=np.int64),
        "kind": np.array(kind),
        "arithmetic": np.array(solution.arithmetic),
        "raw_encoding": np.array(encoding),
        "q_raw": q_raw,
        "v_raw": v_raw,
        "denominator": np.array(str(int(solution.denominator))),
        "penalty": np.array(penalty),
        "sweeps": np.array(int(solution.sweeps), dtype=np.int64),
        "joint_goals": np.asarray(solution.world.joint_goals, dtype=np.int64),
        "task": np.array(_compact(task_to_dict(solution.task))),
        "world": np.array(world_text),
    }
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **arrays)
    try:
        _write_atomic(path, buffer.getvalue())
    except OSError as exc:
        raise _fail(path, f"cannot write the solution file: {exc.strerror or exc}") from exc
    return path


def _scalar_str(arrays, key: str, path) -> str:
    arr = arrays[key]
    if arr.shape != () or arr.dtype.kind != "U":
        raise _bad(path, key, "a string", f"dtype {arr.dtype}, shape {arr.shape}", described=True)
    return str(arr[()])


def _scalar_int(arrays, key: str, path) -> int:
    arr = arrays[key]
    if arr.shape != () or arr.dtype.kind not in "iu":
        raise _bad(path, key, "an integer", f"dtype {arr.dtype}, shape {arr.shape}", described=True)
    return int(arr[()])


#: Bytes allowed for an archive member that is not one of the value tables.
_SMALL_MEMBER_BYTES = 2**20
#: Widest decimal string of a stored exact numerator (characters).
_MAX_DECIMAL_WIDTH = 4096


class _Archive:
    """A ``.npz`` read member by member: each ``.npy`` header is checked before its data is decompressed.

    Opened by :func:`~golemm_verify.files.atomic.open_zip`, which refuses an archive whose members cannot be
    read (encrypted, patched, an unknown compression method or zip version) before anything is decompressed.
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        self.archive = open_zip(path, path, "a .npz solution file")
        self.members = {info.filename[:-4]: info for info in self.archive.infos if info.filename.endswith(".npy")}

    def close(self) -> None:
        self.archive.close()

    def read(self, key: str, *, shape=None, max_bytes: int = _SMALL_MEMBER_BYTES) -> np.ndarray:
        """Member ``key``; refused before decompression if its header does not fit ``shape``/``max_bytes``."""
        if key not in self.members:
            raise _fail(self.path, f"missing key {key!r}")
        with self.archive.member(self.members[key], f"key {key!r}") as fh:
            return read_npy(fh, self.path, f"key {key!r}", shape=shape, max_bytes=max_bytes)


#: Longest ``.npy`` header read (bytes); numpy's own reader stops at 10,000 too.
MAX_NPY_HEADER_BYTES = 10_000


def read_npy(fh, path, where: str, *, shape=None, max_bytes: int, header_check=None) -> np.ndarray:
    """The array in the ``.npy`` stream ``fh``, its header checked before any data is read.

    Refused (:class:`WorldFileError` naming ``path`` and ``where``, the array's
    name or ``""`` for a whole file): a bad magic string or header (longer than
    :data:`MAX_NPY_HEADER_BYTES`, negative or non-integer dimensions), Python
    objects (they would need pickle), a shape other than ``shape``, whatever
    ``header_check(shape, dtype)`` refuses by raising, more than ``max_bytes``
    of data, and data cut short or followed by more bytes.  The stream is read
    to its end, so that a zip member's CRC is checked.
    """
    subject = f"{where} " if where else ""
    try:
        version = np.lib.format.read_magic(fh)
        readers = {(1, 0): np.lib.format.read_array_header_1_0, (2, 0): np.lib.format.read_array_header_2_0}
        if version not in readers:
            raise ValueError(f"unsupported .npy version {version}")
        width = 2 if version == (1, 0) else 4
        length_bytes = fh.read(width)
        if len(length_bytes) != width:
            raise ValueError("the header is cut short")
        length = int.from_bytes(length_bytes, "little")
        if length > MAX_NPY_HEADER_BYTES:  # checked before the header is read
            raise ValueError(f"a header of {length:,} bytes, over the limit of {MAX_NPY_HEADER_BYTES:,}")
        text = fh.read(length)
        if len(text) != length:
            raise ValueError(f"the header is cut short ({len(text):,} of {length:,} bytes)")
        header = readers[version](io.BytesIO(length_bytes + text), max_header_size=MAX_NPY_HEADER_BYTES)
    except (zipfile.BadZipFile, zlib.error, OSError):  # the stream itself: the caller names it
        raise
    except Exception as exc:  # noqa: BLE001 - numpy parses the (bounded) header text with ast and tokenize,
        # whose errors differ between versions (ValueError, SyntaxError, tokenize.TokenError, ...)
        reason = str(exc).strip().split("\n")[0]
        raise _fail(path, f"{subject}is not a readable .npy array: {reason}") from None
    array_shape, fortran, dtype = header
    if any(type(n) is not int or n < 0 for n in array_shape):
        raise _fail(path, f"{subject}has an invalid shape {array_shape!r} in its .npy header")
    if dtype.hasobject:
        raise _fail(path, f"{subject}holds an object array, which needs pickle; golemm-verify never unpickles")
    if shape is not None and tuple(array_shape) != tuple(shape):
        raise _fail(path, f"{subject}must be an array of shape {tuple(shape)}, got shape {tuple(array_shape)}")
    if header_check is not None:
        header_check(tuple(array_shape), dtype)
    n_bytes = math.prod(array_shape) * dtype.itemsize
    if n_bytes > max_bytes:
        raise _fail(path, f"{subject}would need {n_bytes:,} bytes, over the limit of {max_bytes:,} for it")
    data = fh.read(n_bytes + 1)  # to the end, so that the CRC is checked
    if len(data) != n_bytes:
        raise _fail(path, f"{subject}is truncated or padded: {len(data):,} bytes of data for "
                          f"{n_bytes:,} expected")
    order = "F" if fortran else "C"
    return np.frombuffer(data, dtype=dtype).reshape(array_shape, order=order).copy()


def load_solution(path) -> SolutionFile:
    """Read a version-1 solution archive written by :func:`save_solution`.

    Reading is bounded: every member's ``.npy`` header is checked (shape against
    the embedded world, size against a limit, no pickled objects) before its data
    is decompressed, and a corrupt archive is a :class:`WorldFileError`.  The
    stored values must be consistent with the stored world and task: the task
    equals the one embedded with the world, ``V = max_a Q`` and every
    all-terminated joint state has value 0.
    """
    path = Path(path)
    if not path.is_file():
        raise _fail(path, "cannot read: no such file")
    archive = _Archive(path)
    try:
        return _load_solution(archive, path)
    finally:
        archive.close()


def _load_solution(archive: _Archive, path: Path) -> SolutionFile:
    for key in SOLUTION_KEYS:
        if key not in archive.members:
            raise _fail(path, f"missing key {key!r}")
    small = ("format", "version", "kind", "arithmetic", "raw_encoding", "denominator", "penalty", "sweeps", "task")
    arrays = {key: archive.read(key) for key in small}
    fmt = _scalar_str(arrays, "format", path)
    if fmt != SOLUTION_FORMAT:
        raise _fail(path, f"format id is {fmt!r}, expected {SOLUTION_FORMAT!r}")
    version = _scalar_int(arrays, "version", path)
    if version != SOLUTION_VERSION:
        raise _fail(path, f"unknown version {version} of {SOLUTION_FORMAT} (this reader knows 1)")
    kind = _scalar_str(arrays, "kind", path)
    if kind not in ("task", "wvf"):
        raise _bad(path, "kind", '"task" or "wvf"', kind)
    arithmetic = _scalar_str(arrays, "arithmetic", path)
    if arithmetic not in ("float", "exact"):
        raise _bad(path, "arithmetic", '"float" or "exact"', arithmetic)
    encoding = _scalar_str(arrays, "raw_encoding", path)
    allowed = ("float64",) if arithmetic == "float" else ("int64", "decimal")
    if encoding not in allowed:
        raise _bad(path, "raw_encoding", " or ".join(map(repr, allowed)), encoding)
    den_text = _scalar_str(arrays, "denominator", path)
    if not den_text.lstrip("+-").isdigit() or len(den_text) > _MAX_DECIMAL_WIDTH:
        raise _bad(path, "denominator", "a decimal integer string", den_text)
    denominator = int(den_text)
    if denominator < 1:
        raise _bad(path, "denominator", "a positive integer", den_text)
    penalty_text = _scalar_str(arrays, "penalty", path)
    penalty = None if kind == "task" else _parse_rational(penalty_text, path, "penalty")
    sweeps = _scalar_int(arrays, "sweeps", path)

    world_text = _scalar_str({"world": archive.read("world", max_bytes=4 * MAX_WORLD_FILE_BYTES)}, "world", path)
    world_file = loads_world(world_text, f"{path} (embedded world)")
    world = world_file.world
    task_doc = strict_json(_scalar_str(arrays, "task", path), f"{path} (key 'task')", "JSON task")
    task = task_from_dict(task_doc, world, path, key="task")
    if world_file.tasks and (world_file.tasks[0].goal_reward != task.goal_reward
                             or world_file.tasks[0].name != task.name):
        raise _fail(path, "key 'task' differs from the task stored with the embedded world: the values "
                          "would belong to another task")
    joint_goals = archive.read("joint_goals", shape=world.joint_goals.shape,
                               max_bytes=max(_SMALL_MEMBER_BYTES, 8 * world.joint_goals.size))
    if joint_goals.dtype.kind not in "iu" or not (joint_goals == world.joint_goals).all():
        raise _bad(path, "joint_goals", "the joint-goal table of the embedded world", joint_goals)
    shapes = {
        "task": ((world.n_states, world.n_actions), (world.n_states,)),
        "wvf": (
            (world.n_states, world.n_joint_goals, world.n_actions),
            (world.n_states, world.n_joint_goals),
        ),
    }[kind]
    width = 8 if encoding != "decimal" else 4 * _MAX_DECIMAL_WIDTH
    raws = []
    for key, shape in zip(("q_raw", "v_raw"), shapes, strict=True):
        limit = min(MAX_SOLUTION_MEMBER_BYTES, max(8, math.prod(shape) * width))
        raws.append(_decode_raw(archive.read(key, shape=shape, max_bytes=limit), encoding, path, key))
    _check_consistent(raws[0], raws[1], world, kind, path)
    return SolutionFile(
        kind=kind,
        arithmetic=arithmetic,
        q_raw=raws[0],
        v_raw=raws[1],
        denominator=denominator,
        penalty=penalty,
        sweeps=sweeps,
        joint_goals=joint_goals,
        world=world,
        task=task,
        version=version,
    )


def _check_consistent(q_raw: np.ndarray, v_raw: np.ndarray, world: World, kind: str, path) -> None:
    """``V = max_a Q`` everywhere and ``V = 0`` where every agent has terminated (Section 2)."""
    if q_raw.dtype == np.float64 and not np.isfinite(q_raw).all():
        raise _bad(path, "q_raw", "finite values", "a NaN or infinite entry", described=True)
    if q_raw.shape[-1] and not (q_raw.max(axis=-1) == v_raw).all():
        raise _fail(path, "keys 'q_raw' and 'v_raw' disagree: V must equal max_a Q at every state")
    if not (v_raw[world.all_terminated] == 0).all():
        raise _fail(path, "key 'v_raw' gives a non-zero value to a state where every agent has terminated")
