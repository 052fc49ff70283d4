"""Another implementation's answer for a world, read from ``.npy``, ``.npz``, CSV or JSON.

An *answer* is one of six tables (the paper's argument order; format in
``docs/file-format.md``, section "Answers of other implementations"):

=============  ============  ==================================================
kind           shape         meaning
=============  ============  ==================================================
``q``          (S, A)        a task's ``Q_M(s, a)`` (Section 2)
``v``          (S,)          a task's ``V_M(s)``
``policy``     (S,)          a deterministic task policy: a joint action per state
``wvf``        (S, G, A)     a world value function ``Q-bar_M(s, g, a)`` (Definition 3)
``wvf_v``      (S, G)        ``V-bar_M(s, g)``
``wvf_policy`` (S, G)        a deterministic joint world policy ``pi-bar(s, g)``
=============  ============  ==================================================

Their state, joint-goal and joint-action order need not be ours: an
:class:`IndexMap` (``--map`` file) gives, for each of their indices, our label
(or our index); long CSV and JSON entries may name states, goals and actions by
their labels instead of indices.  Values are read exactly where the file is
exact (integers, rational strings such as ``"-3/2"``) and as float64 otherwise.

Every problem raises :class:`AnswerFileError` naming the file, the field and
the problem.  No file is ever unpickled and no file of theirs is modified.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import re
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np

from ..core.arithmetic import parse_rational_text
from ..core.errors import GolemmError, WorldFileError
from ..core.world import World
from .atomic import open_zip
from .world_file import (
    MAX_JSON_INT_DIGITS,
    MAX_NPY_HEADER_BYTES,
    MAX_WORLD_FILE_BYTES,
    decode_label,
    open_regular,
    read_npy,
    strict_json,
    world_to_dict,
)

#: Largest answer or index-map file read (bytes), as for a world file; a .npy answer is further bounded
#: by the world's shape, read from its header before any data.
MAX_ANSWER_FILE_BYTES = MAX_WORLD_FILE_BYTES
ANSWER_FORMAT = "golemm-verify/answer"
ANSWER_VERSION = 1
INDEX_MAP_FORMAT = "golemm-verify/index-map"
INDEX_MAP_VERSION = 1

#: Axes of every kind of answer; policies hold a joint action per entry instead of a value.
KINDS: dict[str, tuple[str, ...]] = {
    "q": ("s", "a"),
    "v": ("s",),
    "policy": ("s",),
    "wvf": ("s", "g", "a"),
    "wvf_v": ("s", "g"),
    "wvf_policy": ("s", "g"),
}
POLICY_KINDS = ("policy", "wvf_policy")
WVF_KINDS = ("wvf", "wvf_v", "wvf_policy")
#: Name of the per-entry column / key holding the answer (CSV header, JSON entries).
_ENTRY = {k: ("action" if k in POLICY_KINDS else "value") for k in KINDS}
_AXIS_NAMES = {"s": "joint states", "g": "joint goals", "a": "joint actions"}
_INT = re.compile(r"\s*[+-]?\d+\s*")
_PICKLE_PREFIX = b"\x80"
_NPY_MAGIC = b"\x93NUMPY"
_ZIP_MAGIC = b"PK\x03\x04"


class AnswerFileError(WorldFileError):
    """Another implementation's answer or index-map file is malformed or does not fit the world."""


def _fail(path, field: str | None, problem: str) -> AnswerFileError:
    where = f"{path}: " + (f"{field}: " if field else "")
    return AnswerFileError(where + problem, witness=str(path))


# ====================================================================== the world's axes
@dataclass(frozen=True, eq=False)
class Axes:
    """Sizes and label lookups of the world's joint states, joint goals and joint actions."""

    world: World

    def size(self, axis: str) -> int:
        w = self.world
        return {"s": w.n_states, "g": w.n_joint_goals, "a": w.n_actions}[axis]

    def shape(self, kind: str) -> tuple[int, ...]:
        return tuple(self.size(ax) for ax in KINDS[kind])

    def label(self, axis: str, index: int):
        w = self.world
        return {"s": w.state_label, "g": w.joint_goal_label, "a": w.action_label}[axis](int(index))

    def lookup(self, axis: str) -> dict:
        if not hasattr(self, "_lookups"):
            object.__setattr__(self, "_lookups", {})
        if axis not in self._lookups:
            self._lookups[axis] = {self.label(axis, k): k for k in range(self.size(axis))}
        return self._lookups[axis]

    def show(self, axis: str, index: int) -> str:
        """The label of ``index`` in the documented JSON form: ``[[0, false], [1, false]]``, ``["LEFT", "WAIT"]``."""
        return show_label(self.label(axis, index))

    def describe(self, kind: str, index: tuple[int, ...]) -> str:
        """``s=[[0, false], [1, false]], a=["LEFT", "WAIT"]`` for an entry of ``kind`` in our order (JSON labels)."""
        return ", ".join(f"{ax}={self.show(ax, i)}" for ax, i in zip(KINDS[kind], index, strict=True))


def show_label(label) -> str:
    """A label in the one notation of every message and file: JSON (lists for tuples, ``true``/``false``)."""
    return json.dumps(_jsonable(label), ensure_ascii=False)


# ====================================================================== index maps
@dataclass(frozen=True)
class IndexMap:
    """Their index -> our index, per axis (``None``: same order as ours).

    ``states[k]`` is our joint-state index of their state ``k``; likewise
    ``goals`` (joint goals) and ``actions`` (joint actions).  ``actions`` is a
    permutation of ``0 .. A - 1``; ``states`` may leave out all-terminated
    joint states (their values are 0 by definition); ``goals`` may list only
    some of our joint goals, declaring the subset their answer represents
    (values are judged on it, retrieval and inference take the maximum over it).
    """

    states: np.ndarray | None = None
    goals: np.ndarray | None = None
    actions: np.ndarray | None = None
    path: str | None = None

    def axis(self, axis: str) -> np.ndarray | None:
        return {"s": self.states, "g": self.goals, "a": self.actions}[axis]

    def their_size(self, axis: str, ours: int) -> int:
        """Length of their axis: the map's length, or ``ours`` where the map does not reorder it."""
        perm = self.axis(axis)
        return ours if perm is None else len(perm)


def goal_subset(index_map: IndexMap | None, n_joint_goals: int) -> np.ndarray | None:
    """Our joint-goal indices (ascending) an index map declares represented, or None for all of them."""
    if index_map is None or index_map.goals is None or len(index_map.goals) == n_joint_goals:
        return None
    return np.sort(index_map.goals)


_MAP_KEYS = {"states": "s", "goals": "g", "actions": "a"}


def load_index_map(path, world: World) -> IndexMap:
    """Read an index-map file: JSON ``{"format", "version", "states"?, "goals"?, "actions"?}``.

    Each list holds, for their index ``k``, our label (or our integer index) of
    that state, joint goal or joint action, each at most once; ``actions`` must
    name every joint action, ``states`` every joint state where some agent is
    live, ``goals`` at least one joint goal (a subset: see :class:`IndexMap`).
    """
    path = Path(path)
    doc = _read_json(path)
    if not isinstance(doc, dict):
        raise _fail(path, None, "an index map must be a JSON object")
    _check_header(doc, path, INDEX_MAP_FORMAT, INDEX_MAP_VERSION, required=True)
    unknown = sorted(set(doc) - {"format", "version", *_MAP_KEYS})
    if unknown:
        raise _fail(path, None, f"unknown key(s) {unknown}; an index map has 'states', 'goals', 'actions'")
    axes = Axes(world)
    maps = {}
    for key, axis in _MAP_KEYS.items():
        if key in doc:
            maps[key] = _permutation(doc[key], axes, axis, path, key)
    if not maps:
        raise _fail(path, None, "an index map needs at least one of 'states', 'goals', 'actions'")
    return IndexMap(**maps, path=str(path))


def _permutation(entries, axes: Axes, axis: str, path, key: str) -> np.ndarray:
    if not isinstance(entries, list):
        raise _fail(path, key, f"must be a list of our labels or indices, one per {_AXIS_NAMES[axis][:-1]}")
    ours = [_resolve(x, axes, axis, path, f"{key}[{k}]", None) for k, x in enumerate(entries)]
    seen: dict[int, int] = {}
    for k, o in enumerate(ours):
        if o in seen:
            raise _fail(path, key, f"entries {seen[o]} and {k} both name {axes.show(axis, o)} (index {o}); "
                                   "a map must name each one once")
        seen[o] = k
    _check_coverage(seen, axes, axis, path, key)
    return np.array(ours, dtype=np.int64)


def _check_coverage(seen, axes: Axes, axis: str, path, key: str) -> None:
    """Which of ours a map may leave out: all-terminated states (value 0), joint goals (a declared subset)."""
    n = axes.size(axis)
    if axis == "g":
        if not seen:
            raise _fail(path, key, "names no joint goal; a goal subset needs at least one")
        return
    may_omit = axes.world.all_terminated if axis == "s" else np.zeros(n, dtype=bool)
    missing = next((o for o in range(n) if o not in seen and not may_omit[o]), None)
    if missing is not None:
        what = "live joint states (only all-terminated ones may be left out)" if axis == "s" else _AXIS_NAMES[axis]
        raise _fail(path, key, f"names {len(seen)} of the world's {n} {_AXIS_NAMES[axis]}; missing for example "
                               f"{axes.show(axis, missing)} (index {missing}); a map must name all {what}")


def _resolve(value, axes: Axes, axis: str, path, field: str, index_map: IndexMap | None) -> int:
    """Our index of ``value``: an integer (their index, mapped by ``index_map``) or a label (a JSON list)."""
    perm = None if index_map is None else index_map.axis(axis)
    n = axes.size(axis) if perm is None else len(perm)
    if isinstance(value, bool):
        raise _fail(path, field, f"{value!r} is neither an index nor a label")
    if isinstance(value, int):
        if not 0 <= value < n:
            raise _fail(path, field, f"index {value} is outside 0..{n - 1} ({n} {_AXIS_NAMES[axis]})")
        return int(value) if perm is None else int(perm[value])
    if isinstance(value, list):
        try:
            label = tuple(decode_label(x) for x in value)
            found = axes.lookup(axis).get(label)
        except TypeError as exc:  # nested deeper than MAX_LABEL_DEPTH, an object, an unhashable part
            raise _fail(path, field, f"is not a label: {exc}") from None
        if found is None:
            example = axes.label(axis, 0)
            raise _fail(path, field, f"{show_label(value)} is not a label of the world's {_AXIS_NAMES[axis]} "
                                     f"(a label looks like {show_label(example)})")
        return int(found)
    raise _fail(path, field, f"{value!r} is neither an integer index nor a label (a JSON list)")


def _jsonable(label):
    if isinstance(label, (tuple, list)):
        return [_jsonable(x) for x in label]
    if isinstance(label, np.bool_):
        return bool(label)
    if isinstance(label, np.integer):
        return int(label)
    return label


# ====================================================================== answers
@dataclass(frozen=True, eq=False)
class Answer:
    """An answer in our index order: ``values`` float64, or an object array of Fractions when read exactly.

    For the policy kinds ``values`` holds int64 joint-action indices.
    """

    kind: str
    values: np.ndarray
    path: str = "<array>"
    #: ``R~_min`` a golemm-verify solution file says its WVF was computed with (None: not stated).
    penalty: Fraction | None = None
    #: Our joint goals the answer represents (ascending; None: all).  Entries of the other goals hold 0 and
    #: are never judged.
    goals: np.ndarray | None = None
    #: Our joint states the answer gives (ascending; None: all).  Only all-terminated states may be left out
    #: (their values are 0 by definition); their entries hold 0 and are not judged.
    states: np.ndarray | None = None

    @property
    def exact(self) -> bool:
        return self.values.dtype == object


def answer_from_array(world: World, values, *, kind: str | None = None, index_map: IndexMap | None = None,
                      path: str = "<array>", field: str = "array") -> Answer:
    """An :class:`Answer` from an in-memory table (floats, ints or Fractions) in their index order."""
    axes = Axes(world)
    arr = np.asarray(values)
    kind = _infer_kind(arr.shape, axes, kind, path, field, index_map)
    return _answer(kind, _checked_dense(arr, kind, axes, index_map, path, field), path, axes, index_map)


def _answer(kind: str, values, path, axes: Axes, index_map) -> Answer:
    """An Answer in our order, with the goal subset the index map declares (for the kinds with a goal axis) and
    the states it gives (those of the map, or of a long answer's entries; ``values`` is then ``(table, states)``)."""
    goals = goal_subset(index_map, axes.size("g")) if "g" in KINDS[kind] else None
    if isinstance(values, tuple):
        values, given = values
    else:
        given = None if index_map is None or index_map.states is None else np.sort(index_map.states)
    states = None if given is None or len(given) == axes.size("s") else np.asarray(given, dtype=np.int64)
    return Answer(kind, values, str(path), goals=goals, states=states)


def load_answer(path, world: World, *, kind: str | None = None, index_map: IndexMap | None = None) -> Answer:
    """Read another implementation's answer for ``world`` (format chosen by the extension).

    ``kind`` is needed only where the file does not say it (``.npy``, headerless
    CSV) and the shape is ambiguous.
    """
    path = Path(path)
    if kind is not None and kind not in KINDS:
        raise _fail(path, "kind", f"{kind!r} is not one of {', '.join(KINDS)}")
    suffix = path.suffix.lower()
    readers = {".npy": _read_npy, ".npz": _read_npz, ".csv": _read_csv, ".json": _read_answer_json}
    with _opened(path, "answer file") as fh:
        if suffix not in readers:
            raise _fail(path, None, f"unknown extension {path.suffix!r}; an answer is a .npy, .npz, .csv or "
                                    ".json file")
        head = _read(fh, path, 8)
        fh.seek(0)
        if head.startswith(_PICKLE_PREFIX):
            raise _fail(path, None, "is a Python pickle; golemm-verify never unpickles a file (save a .npy, "
                                    ".npz, CSV or JSON answer instead)")
        return readers[suffix](path, fh, head, Axes(world), kind, index_map)


@contextlib.contextmanager
def _opened(path: Path, what: str):
    """``path`` open for reading: a regular file of at most :data:`MAX_ANSWER_FILE_BYTES` bytes, else refused.

    A directory, a FIFO, a device (``/dev/zero``) or a socket is named as such and never read from.
    """
    try:
        fh = open_regular(path, MAX_ANSWER_FILE_BYTES, what)
    except AnswerFileError:
        raise
    except WorldFileError as exc:
        raise AnswerFileError(str(exc), witness=str(path)) from None
    with fh:
        yield fh


def _read(fh, path: Path, n: int = -1) -> bytes:
    try:
        return fh.read(n)
    except OSError as exc:
        raise _fail(path, None, f"cannot read: {exc.strerror or exc}") from None


def _answer_error(exc: WorldFileError, path) -> AnswerFileError:
    return exc if isinstance(exc, AnswerFileError) else AnswerFileError(str(exc), witness=str(path))


# ---------------------------------------------------------------------- .npy and .npz
def _read_npy(path: Path, fh, head: bytes, axes: Axes, kind, index_map) -> Answer:
    if not head.startswith(_NPY_MAGIC):
        what = "a .npz (zip) archive" if head.startswith(_ZIP_MAGIC) else "not a NumPy .npy file"
        raise _fail(path, None, f"has the extension .npy but is {what}")
    found = []

    def check(shape, dtype):  # from the header, before any data is read
        found.append(_infer_kind(shape, axes, kind, path, "array", index_map))
        _check_header_fits(shape, dtype, found[0], axes, path, "array", index_map)

    try:
        arr = read_npy(fh, path, "", max_bytes=MAX_ANSWER_FILE_BYTES, header_check=check)
    except WorldFileError as exc:
        raise _answer_error(exc, path) from None
    except OSError as exc:
        raise _fail(path, None, f"cannot read: {exc.strerror or exc}") from None
    return _answer(found[0], _checked_dense(arr, found[0], axes, index_map, path, "array"), path, axes, index_map)


def _check_header_fits(shape, dtype, kind: str, axes: Axes, path, field: str, index_map=None) -> None:
    """A stored array's shape and dtype checked against ``kind`` before its data is read."""
    _check_shape(tuple(shape), kind, axes, path, field, index_map)
    _check_dtype(dtype, kind, path, field)


def _read_npz(path: Path, fh, head: bytes, axes: Axes, kind, index_map) -> Answer:
    if not head.startswith(_ZIP_MAGIC):
        what = "a single .npy array" if head.startswith(_NPY_MAGIC) else "not a NumPy .npz archive"
        raise _fail(path, None, f"has the extension .npz but is {what}")
    try:
        archive = open_zip(fh, path, "a readable .npz archive")
    except WorldFileError as exc:
        raise _answer_error(exc, path) from None
    infos = archive.infos
    with archive:
        others = [i.filename for i in infos if not i.filename.endswith(".npy")]
        if others:
            raise _fail(path, None, f"holds member(s) {others[:5]} that are not .npy arrays; an answer archive "
                                    "holds one .npy array")
        names = [i.filename[:-4] for i in infos]
        if "format" in names:
            return _read_solution_archive(path, axes, kind)
        known = [n for n in names if n in KINDS]
        unknown = [n for n in names if n not in KINDS]
        if unknown:
            raise _fail(path, None, f"unknown array name(s) {unknown[:5]}; an answer archive holds one array "
                                    f"named {', '.join(KINDS)}")
        if len(known) != 1:
            raise _fail(path, None, f"holds {len(known)} answer arrays {known[:5]}; give one per file")
        name = known[0]
        if kind is not None and kind != name:
            raise _fail(path, name, f"the archive names its answer {name!r} but --kind {kind!r} was given")
        info = infos[names.index(name)]
        field = f"array {name!r}"
        # a member's declared size, from the zip directory, before anything is decompressed
        largest = math.prod(axes.shape(name)) * 16 + MAX_NPY_HEADER_BYTES + 16
        if info.file_size > largest:
            raise _fail(path, field, f"declares {info.file_size:,} bytes uncompressed, more than a {name!r} "
                                     f"answer of shape {axes.shape(name)} can need ({largest:,})")

        def check(shape, dtype):
            _check_header_fits(shape, dtype, name, axes, path, field, index_map)

        try:
            with archive.member(info, field) as member:
                arr = read_npy(member, path, field, max_bytes=largest, header_check=check)
        except WorldFileError as exc:
            raise _answer_error(exc, path) from None
    return _answer(name, _checked_dense(arr, name, axes, index_map, path, field), path, axes, index_map)


def _read_solution_archive(path: Path, axes: Axes, kind) -> Answer:
    """A golemm-verify solution file (``golemm-verify solve --out``) read as a ``q`` or ``wvf`` answer."""
    from .world_file import load_solution

    try:
        sol = load_solution(path)
    except WorldFileError as exc:
        raise _answer_error(exc, path) from None
    if _world_doc(sol.world) != _world_doc(axes.world):
        raise _fail(path, "world", f"the solution file is for the world {sol.world.name!r}, "
                                   f"not for {axes.world.name!r} (their tables differ)")
    name = "q" if sol.kind == "task" else "wvf"
    if kind is not None and kind != name:
        raise _fail(path, "kind", f"the solution file holds a {sol.kind} solution ({name!r}), not {kind!r}")
    return Answer(name, sol.q, str(path), penalty=sol.penalty)


def _world_doc(world: World) -> dict:
    doc = world_to_dict(world)
    doc.pop("description", None)
    return doc


# ---------------------------------------------------------------------- CSV
def _read_csv(path: Path, fh, head: bytes, axes: Axes, kind, index_map) -> Answer:
    if head.startswith((_NPY_MAGIC, _ZIP_MAGIC)):
        raise _fail(path, None, "has the extension .csv but is a NumPy binary file")
    text = _text(_read(fh, path), path, "CSV")
    try:
        rows = [r for r in csv.reader(io.StringIO(text)) if r and any(c.strip() for c in r)]
    except csv.Error as exc:
        raise _fail(path, None, f"is not a CSV file: {exc}") from None
    if not rows:
        raise _fail(path, None, "is empty")
    header = [c.strip() for c in rows[0]]
    layouts = {(*KINDS[k], _ENTRY[k]): k for k in KINDS}
    if tuple(header) in layouts:
        long_kind = _layout_kind(layouts[tuple(header)], kind, path)
        records = []
        for line, row in enumerate(rows[1:], start=2):
            if len(row) != len(header):
                raise _fail(path, f"line {line}", f"has {len(row)} cells, the header has {len(header)}")
            records.append((f"line {line}", [_csv_cell(c, path, f"line {line}, column {h!r}")
                                             for c, h in zip(row, header, strict=True)]))
        return _answer(long_kind, _from_entries(records, long_kind, axes, index_map, path), path, axes, index_map)
    if any(not _looks_numeric(c) for c in rows[0]):
        layouts_text = "; ".join(",".join(h) for h in layouts)
        raise _fail(path, "header", f"{','.join(header)!r} is not a known layout ({layouts_text}) and the "
                                    "first row is not numbers (a dense table)")
    widths = {len(r) for r in rows}
    if len(widths) != 1:
        raise _fail(path, None, f"a dense table needs rows of equal length, got lengths {sorted(widths)}")
    table = np.empty((len(rows), widths.pop()), dtype=object)
    for i, row in enumerate(rows):
        for j, cell in enumerate(row):
            table[i, j] = _number(cell.strip(), path, f"row {i + 1}, column {j + 1}", policy=False)
    if table.shape[1] == 1:
        table = table[:, 0]
    kind = _infer_kind(table.shape, axes, kind, path, "table", index_map)
    if kind in POLICY_KINDS:
        table = _policy_cells(table, path)
    return _answer(kind, _checked_dense(table, kind, axes, index_map, path, "table"), path, axes, index_map)


def _layout_kind(found: str, kind, path) -> str:
    if kind is not None and kind != found:
        raise _fail(path, "header", f"the header says {found!r} but --kind {kind!r} was given")
    return found


def _csv_cell(cell: str, path, field: str):
    """An integer cell as int, a JSON cell (a label list, a number, a rational string) as parsed."""
    text = cell.strip()
    if _INT.fullmatch(text):
        return _bounded_int(text, path, field)
    if not text.startswith(("[", '"', "{")):
        return text  # a number, a rational such as -3/2, or a bad cell: read (and reported) by _number
    try:
        return strict_json(text, path, "JSON cell")
    except WorldFileError as exc:
        message = str(exc).removeprefix(f"{path}: ")
        raise _fail(path, field, message) from None


def _bounded_int(text: str, path, field: str) -> int:
    digits = len(text.strip().lstrip("+-"))
    if digits > MAX_JSON_INT_DIGITS:
        raise _fail(path, field, f"an integer of {digits} digits (the limit is {MAX_JSON_INT_DIGITS}; write a "
                                 'large exact value as a rational string such as "-3/2")')
    return int(text)


_NON_FINITE = ("nan", "+nan", "-nan", "inf", "-inf", "+inf", "infinity", "-infinity", "+infinity")


def _looks_numeric(cell: str) -> bool:
    try:
        parse_rational_text(cell)
        return True
    except GolemmError as exc:  # a number beyond the limits is still a number: _number names the limit
        return "cannot read" not in str(exc) or cell.strip().lower() in _NON_FINITE


def _policy_cells(table: np.ndarray, path) -> np.ndarray:
    flat = table.ravel().tolist()
    bad = next((x for x in flat if not (isinstance(x, Fraction) and x.denominator == 1)), None)
    if bad is not None:
        raise _fail(path, "table", f"a policy holds integer joint-action indices, got {bad}")
    return _int64_array([int(x) for x in flat], path, "table").reshape(table.shape)  # an index beyond int64:
    # refused as outside the joint actions, as in JSON (it raised OverflowError, issue 25)


# ---------------------------------------------------------------------- JSON
def _read_answer_json(path: Path, fh, head: bytes, axes: Axes, kind, index_map) -> Answer:
    if head.startswith((_NPY_MAGIC, _ZIP_MAGIC)):
        raise _fail(path, None, "has the extension .json but is a NumPy binary file")
    doc = _json(_read(fh, path), path)
    if not isinstance(doc, dict):
        raise _fail(path, None, 'an answer must be a JSON object {"kind": ..., "values": ...}')
    _check_header(doc, path, ANSWER_FORMAT, ANSWER_VERSION, required=False)
    unknown = sorted(set(doc) - {"format", "version", "kind", "values", "entries"})
    if unknown:
        raise _fail(path, None, f"unknown key(s) {unknown}; an answer has 'kind' and 'values' or 'entries' "
                                "(optional: 'format', 'version')")
    doc_kind = doc.get("kind")
    if not isinstance(doc_kind, str) or doc_kind not in KINDS:  # a list or an object is not hashable
        raise _fail(path, "kind", f"{doc_kind!r} is not one of {', '.join(KINDS)}")
    doc_kind = _layout_kind(doc_kind, kind, path)
    if ("values" in doc) == ("entries" in doc):
        raise _fail(path, None, "give exactly one of 'values' (a dense table) and 'entries' (a list of entries)")
    if "values" in doc:
        shape, flat = _nested_table(doc["values"], len(KINDS[doc_kind]), path)
        _check_shape(shape, doc_kind, axes, path, "values", index_map)
        policy = doc_kind in POLICY_KINDS
        parsed = [_number(x, path, f"values entry {k}", policy=policy) for k, x in enumerate(flat)]
        table = _table_of(parsed, shape, policy, path, "values")
        return _answer(doc_kind, _checked_dense(table, doc_kind, axes, index_map, path, "values"), path, axes,
                       index_map)
    entries = doc["entries"]
    if not isinstance(entries, list):
        raise _fail(path, "entries", "must be a list of objects")
    columns = (*KINDS[doc_kind], _ENTRY[doc_kind])
    records = []
    for k, entry in enumerate(entries):
        field = f"entries[{k}]"
        if not isinstance(entry, dict) or set(entry) != set(columns):
            raise _fail(path, field, f"must be an object with exactly the keys {list(columns)}, got "
                                     f"{sorted(entry) if isinstance(entry, dict) else entry!r}")
        records.append((field, [entry[c] for c in columns]))
    return _answer(doc_kind, _from_entries(records, doc_kind, axes, index_map, path), path, axes, index_map)


def _nested_table(raw, ndim: int, path) -> tuple[tuple[int, ...], list]:
    """Shape and flat entries of nested JSON lists ``ndim`` deep, checked rectangular level by level."""
    level, shape = [raw], []
    for depth in range(ndim):
        if not all(isinstance(x, list) for x in level):
            raise _fail(path, "values", f"is not a table of {ndim} dimension(s) (a number where a list of "
                                        f"depth {depth + 1} belongs)")
        widths = {len(x) for x in level}
        if len(widths) > 1:
            raise _fail(path, "values", f"is not a rectangular table (rows of unequal length {sorted(widths)[:4]} "
                                        f"at depth {depth + 1})")
        shape.append(widths.pop() if widths else 0)
        level = [y for x in level for y in x]
    if any(isinstance(x, (list, dict)) for x in level):
        raise _fail(path, "values", f"is not a rectangular table of numbers ({ndim} dimension(s) for this kind; "
                                    "a list or object where a number belongs)")
    return tuple(shape), level


def _text(data: bytes, path: Path, what: str) -> str:
    """UTF-8 text, a leading byte-order mark (as spreadsheets write) dropped."""
    try:
        return data.decode("utf-8").removeprefix("\ufeff")
    except UnicodeDecodeError:
        raise _fail(path, None, f"is not a UTF-8 {what} file") from None


def _json(data: bytes, path: Path):
    """Strict JSON (:func:`~golemm_verify.files.world_file.strict_json`): duplicate keys, NaN, huge integers,
    deep nesting refused."""
    if data.startswith(_PICKLE_PREFIX):
        raise _fail(path, None, "is a Python pickle; golemm-verify never unpickles a file")
    try:
        return strict_json(_text(data, path, "JSON"), path, "JSON file")
    except WorldFileError as exc:
        raise _answer_error(exc, path) from None


def _read_json(path: Path):
    with _opened(path, "JSON file") as fh:
        return _json(_read(fh, path), path)


def _check_header(doc: dict, path, fmt: str, version: int, *, required: bool) -> None:
    if required or "format" in doc:
        if doc.get("format") != fmt:
            raise _fail(path, "format", f"is {doc.get('format')!r}, expected {fmt!r}")
    if required or "version" in doc:
        if type(doc.get("version")) is not int or doc.get("version") != version:
            raise _fail(path, "version", f"unknown version {doc.get('version')!r} of {fmt} (this reader knows "
                                         f"{version})")


# ---------------------------------------------------------------------- entries -> table
def _from_entries(records, kind: str, axes: Axes, index_map, path) -> np.ndarray:
    """A table in our order from ``(field, [index or label per axis..., value])`` records."""
    names = KINDS[kind]
    shape = axes.shape(kind)
    policy = kind in POLICY_KINDS
    cells: dict[tuple[int, ...], object] = {}
    first_field: dict[tuple[int, ...], str] = {}
    for field, row in records:
        key = tuple(_resolve(v, axes, ax, path, f"{field} {ax}", index_map)
                    for v, ax in zip(row[:-1], names, strict=True))
        if key in cells:
            raise _fail(path, field, f"repeats the entry {axes.describe(kind, key)} of {first_field[key]}")
        first_field[key] = field
        if policy:
            cells[key] = _resolve(row[-1], axes, "a", path, f"{field} action", index_map)
        else:
            value = _number(row[-1], path, f"{field} value", policy=False)
            _refuse_non_finite(value, path, field, axes.describe(kind, key))
            cells[key] = value
    _check_entry_goals(cells, first_field, names, axes, index_map, path)
    required = _required_entries(names, axes, index_map)
    missing = next((ix for ix in required if ix not in cells), None)
    if missing is not None:
        present = sum(1 for ix in required if ix in cells)
        raise _fail(path, None, f"has {present} of the {len(required)} entries of a {kind!r} answer; missing for "
                                f"example {axes.describe(kind, missing)}{_goal_hint(cells, names, axes, index_map)}")
    filler = 0 if policy else Fraction(0)  # all-terminated states (value 0) and goals outside a declared subset
    ordered = [cells.get(ix, filler) for ix in np.ndindex(*shape)]
    given = np.array(sorted({key[0] for key in cells}), dtype=np.int64)
    if policy:
        return np.array(ordered, dtype=np.int64).reshape(shape), given
    return _table_of(ordered, shape, False, path, "entries"), given


def _required_entries(names, axes: Axes, index_map) -> list[tuple[int, ...]]:
    """Entries a long answer must give: every live joint state (all-terminated ones may be left out, their
    values are 0), every joint goal of the declared subset, every joint action."""
    per_axis = []
    for ax in names:
        if ax == "s":
            per_axis.append(np.flatnonzero(~axes.world.all_terminated))
        elif ax == "g":
            subset = goal_subset(index_map, axes.size("g"))
            per_axis.append(np.arange(axes.size("g")) if subset is None else subset)
        else:
            per_axis.append(np.arange(axes.size(ax)))
    return [tuple(int(i) for i in ix) for ix in np.array(np.meshgrid(*per_axis, indexing="ij")).reshape(
        len(names), -1).T]


def _goal_hint(cells: dict, names, axes: Axes, index_map) -> str:
    """When whole joint goals are missing and no map declares a subset: say that a ``goals`` map would."""
    if "g" not in names or goal_subset(index_map, axes.size("g")) is not None:
        return ""
    k = names.index("g")
    given = {key[k] for key in cells}
    absent = [g for g in range(axes.size("g")) if g not in given]
    if not absent or not given:
        return ""
    return (f"; no entry names {len(absent)} of the world's {axes.size('g')} joint goals (e.g. "
            f"{axes.show('g', absent[0])}): if the answer represents a subset of the joint goals, declare it "
            "with an index map whose 'goals' lists them (--map, IndexMap(goals=...); docs/file-format.md, "
            "\"Index map\")")


def _check_entry_goals(cells: dict, first_field: dict, names, axes: Axes, index_map, path) -> None:
    """A long answer may not give entries of a joint goal its index map leaves out."""
    subset = goal_subset(index_map, axes.size("g")) if "g" in names else None
    if subset is None:
        return
    k = names.index("g")
    inside = set(int(g) for g in subset)
    bad = next((key for key in cells if key[k] not in inside), None)
    if bad is not None:
        which = f"the index map {index_map.path}" if index_map.path else "the index map"
        raise _fail(path, first_field[bad], f"names the joint goal {axes.show('g', bad[k])}, which {which} "
                                            "leaves out of its goal subset")


def _number(x, path, field: str, *, policy: bool):
    """A value as Fraction (ints, rational strings) or float; a policy entry as int."""
    if isinstance(x, bool):
        raise _fail(path, field, f"{x!r} is a boolean, not a number")
    if policy:
        if isinstance(x, int):
            return x
        raise _fail(path, field, f"a policy holds integer joint-action indices, got {x!r}")
    if isinstance(x, int):
        return Fraction(x)
    if isinstance(x, float):
        return x
    if isinstance(x, str):
        text = x.strip()
        if text.lower() in _NON_FINITE:
            return float(text)
        try:
            return parse_rational_text(text)  # bounded: length and exponent capped before any big integer
        except GolemmError as exc:
            if "cannot read" in str(exc):
                raise _fail(path, field, f"{_short(x)} is not a number (an integer, a decimal or a rational "
                                         "such as '-3/2')") from None
            raise _fail(path, field, str(exc)) from None
    raise _fail(path, field, f"{x!r} is not a number")


def _refuse_non_finite(value, path, field: str, where: str) -> None:
    if isinstance(value, float) and not math.isfinite(value):
        what = "NaN" if math.isnan(value) else "infinite"
        raise _fail(path, field, f"the entry {where} is {what}; every exact value of the world is finite")


def _short(x) -> str:
    text = repr(x)
    return text if len(text) <= 60 else text[:50] + "...'"


def _table_of(values: list, shape, policy: bool, path=None, field: str = "values") -> np.ndarray:
    """float64 if any value is a float, else an object array of Fractions (exact)."""
    if policy:
        return _int64_array(values, path, field).reshape(shape)
    if any(isinstance(v, float) for v in values):
        floats = []
        for k, v in enumerate(values):
            try:
                floats.append(float(v))
            except OverflowError:
                raise _fail(path, field, f"entry {k} ({_short(str(v))}) is too large for float64, and the "
                                         "answer mixes it with float entries (write every value exactly)") from None
        return np.array(floats, dtype=np.float64).reshape(shape)
    out = np.empty(len(values), dtype=object)
    out[:] = values
    return out.reshape(shape)


# ---------------------------------------------------------------------- dense tables
def _their_shape(kind: str, axes: Axes, index_map) -> tuple[int, ...]:
    """The shape of a dense answer in their indices (an index map may leave states or goals out)."""
    if index_map is None:
        return axes.shape(kind)
    return tuple(index_map.their_size(ax, axes.size(ax)) for ax in KINDS[kind])


def _infer_kind(shape: tuple, axes: Axes, kind, path, field: str, index_map=None) -> str:
    if kind is not None:
        if kind not in KINDS:
            raise _fail(path, "kind", f"{kind!r} is not one of {', '.join(KINDS)}")
        return kind
    candidates = [k for k in ("q", "wvf", "wvf_v") if _their_shape(k, axes, index_map) == tuple(shape)]
    if len(candidates) == 1 and candidates[0] != "wvf_v":
        return candidates[0]
    shapes = ", ".join(f"{k!r} {_their_shape(k, axes, index_map)}" for k in ("q", "wvf", "wvf_v", "v"))
    fits = [k for k in KINDS if _their_shape(k, axes, index_map) == tuple(shape)]
    if fits:
        what = f"it fits {' and '.join(repr(k) for k in fits)} ({_sizes(axes, index_map)})"
    else:
        what = f"it fits no kind: {_sizes(axes, index_map)}, so {shapes}"
    own = [k for k in ("q", "wvf", "wvf_v") if axes.shape(k) == tuple(shape)]
    if index_map is not None and own and not fits:
        what += (f"; {tuple(shape)} is the world's own {own[0]!r} shape without the map: the table does not "
                 "follow the map's order (or the map is not the table's)")
    raise _fail(path, field, f"a table of shape {tuple(shape)} does not say what it is: {what}; "
                             f"give --kind ({', '.join(KINDS)}) or name the array in a .npz / JSON file")


def _sizes(axes: Axes, index_map) -> str:
    """``S=360 (the index map's states: 12 all-terminated of the world's 372 left out), G=12 (...), A=25``."""
    return ", ".join(_size_terms(axes, index_map).values())


def _size_terms(axes: Axes, index_map) -> dict[str, str]:
    """Per axis, the size of their axis in the index map's terms."""
    out = {}
    for ax in ("s", "g", "a"):
        ours = axes.size(ax)
        theirs = ours if index_map is None else index_map.their_size(ax, ours)
        text = f"{ax.upper()}={theirs}"
        if index_map is not None and index_map.axis(ax) is not None:
            source = f"the index map {index_map.path}" if index_map.path else "the index map"
            if ax == "s" and theirs < ours:
                text += f" ({source}'s states: {ours - theirs} all-terminated of the world's {ours} left out)"
            elif ax == "g" and theirs < ours:
                text += f" ({source}'s goal subset: {theirs} of the world's {ours} joint goals)"
            else:
                text += f" ({source}'s order)"
        out[ax] = text
    return out


def _check_shape(shape: tuple, kind: str, axes: Axes, path, field: str, index_map=None) -> None:
    """``shape`` against a ``kind`` answer's shape in their indices (:func:`_their_shape`)."""
    expected = _their_shape(kind, axes, index_map)
    if tuple(shape) != expected:
        terms = _size_terms(axes, index_map)
        dims = ", ".join(terms[ax] for ax in KINDS[kind])
        own = "" if index_map is None or tuple(shape) != axes.shape(kind) else \
            " (the world's own shape without the map: the table does not follow the map)"
        raise _fail(path, field, f"has shape {tuple(shape)}, a {kind!r} answer has shape {expected} "
                                 f"({dims}){own}")


def _check_dtype(dtype: np.dtype, kind: str, path, field: str) -> None:
    """Refuse a stored dtype that cannot hold this kind (bool, text, complex, ...; floats for a policy)."""
    if dtype.hasobject:
        return
    policy = kind in POLICY_KINDS
    if dtype.kind == "b":
        raise _fail(path, field, "has dtype bool; " + ("a policy holds integer joint-action indices"
                                                       if policy else "values must be numbers"))
    if policy and dtype.kind not in "iu":
        raise _fail(path, field, f"has dtype {dtype}; a policy holds integer joint-action indices")
    if dtype.kind not in "iuf":
        raise _fail(path, field, f"has dtype {dtype}; values must be numbers")


def _checked_dense(arr: np.ndarray, kind: str, axes: Axes, index_map, path, field: str) -> np.ndarray:
    """Shape, dtype and finiteness checked; reordered from their indices to ours."""
    names = KINDS[kind]
    _check_shape(arr.shape, kind, axes, path, field, index_map)
    _check_dtype(arr.dtype, kind, path, field)
    policy = kind in POLICY_KINDS
    if arr.dtype == object:
        values = _object_values(arr, policy, path, field)
    elif policy:
        values = arr.astype(np.int64)
    elif arr.dtype.kind in "iu":
        values = _object_values(arr.astype(object), False, path, field)
    else:
        with np.errstate(over="ignore"):  # float128 beyond float64 becomes inf, refused below
            values = arr.astype(np.float64)
        bad = np.argwhere(~np.isfinite(values))
        if len(bad):
            theirs = tuple(int(x) for x in bad[0])
            what = "NaN" if np.isnan(values[theirs]) else "infinite"
            ours = _ours(theirs, names, index_map)
            raise _fail(path, field, f"the entry {axes.describe(kind, ours)} (their index {theirs}) is {what}; "
                                     "every exact value of the world is finite")
    if policy:
        n_a = axes.size("a")
        bad = np.argwhere((values < 0) | (values >= n_a))
        if len(bad):
            theirs = tuple(int(x) for x in bad[0])
            raise _fail(path, field, f"joint action {int(values[theirs])} at their index {theirs} is outside "
                                     f"0..{n_a - 1}")
        if index_map is not None and index_map.actions is not None:
            values = index_map.actions[values]
    return _reorder(values, names, index_map, axes)


def _object_values(arr: np.ndarray, policy: bool, path, field: str) -> np.ndarray:
    flat = arr.ravel().tolist()
    if policy:
        if not all(isinstance(x, (int, np.integer)) and not isinstance(x, bool) for x in flat):
            bad = next(x for x in flat if not isinstance(x, (int, np.integer)) or isinstance(x, bool))
            raise _fail(path, field, f"a policy holds integer joint-action indices, got {bad!r}")
        return _int64_array(flat, path, field).reshape(arr.shape)
    parsed = []
    for k, x in enumerate(flat):
        if isinstance(x, Fraction):
            parsed.append(x)
        elif isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_)):
            parsed.append(Fraction(int(x)))
        elif isinstance(x, (float, np.floating)):
            if not math.isfinite(float(x)):
                raise _fail(path, field, f"entry {np.unravel_index(k, arr.shape)} is not finite ({x}); every "
                                         "exact value of the world is finite")
            parsed.append(float(x))
        else:
            raise _fail(path, field, f"entry {np.unravel_index(k, arr.shape)} is {x!r} "
                                     f"({type(x).__name__}), not a number")
    return _table_of(parsed, arr.shape, False, path, field)


def _int64_array(values: list, path, field: str) -> np.ndarray:
    """Joint-action indices as int64; one beyond int64 is outside every world's range."""
    try:
        return np.array(values, dtype=np.int64)
    except OverflowError:
        bad = next(v for v in values if not -(2**63) <= v < 2**63)
        raise _fail(path, field, f"joint action {_short(str(bad))} is outside the world's joint actions") from None


def _ours(theirs: tuple[int, ...], names, index_map) -> tuple[int, ...]:
    if index_map is None:
        return theirs
    out = []
    for ax, i in zip(names, theirs, strict=True):
        perm = index_map.axis(ax)
        out.append(i if perm is None else int(perm[i]))
    return tuple(out)


def _reorder(values: np.ndarray, names, index_map, axes: Axes) -> np.ndarray:
    """``ours[map_s[i], map_g[j], ...] = theirs[i, j, ...]``; entries they leave out hold 0.

    Left out can be all-terminated states (value 0 by definition) and joint
    goals outside a declared subset (never judged).
    """
    if index_map is None or all(index_map.axis(ax) is None for ax in names):
        return values
    perms = [index_map.axis(ax) if index_map.axis(ax) is not None else np.arange(n)
             for ax, n in zip(names, values.shape, strict=True)]
    out = np.zeros(tuple(axes.size(ax) for ax in names), dtype=values.dtype)
    if values.dtype == object:
        out[...] = Fraction(0)
    out[np.ix_(*perms)] = values
    return out
