"""Versioned files for worlds, tasks and solutions (format described in ``docs/file-format.md``).

World files
-----------
A world file is UTF-8 JSON with the format id ``"golemm-verify/world"`` and
``"version": 1``.  It stores the background CM-MDP ``M_B`` of Section 2
exactly: every agent's local-state labels (tuples become JSON lists and are
restored as tuples), action names, goal sets ``G^i`` (as labels), the joint
states (rows of local-state indices), the transition table ``P(s, a)`` and the
background rewards ``R_B^i(s, a, P(s, a))`` as exact rational strings such as
``"-1/100"``.  Optionally it carries tasks (per-agent terminal rewards
``R_hat^i``, Section 2) and reward bounds ``[r_min, r_max]``.

* :func:`save_world` writes a file atomically (temporary file in the same
  directory, then :func:`os.replace`) and never silently overwrites a file
  with different contents.
* :func:`load_world` returns ``(World, [Task, ...])``; :func:`read_world_file`
  also returns the stored reward bounds.  A malformed file raises
  :class:`~golemm_verify.errors.WorldFileError` naming the path, the key and
  the bad value; a well-formed file describing a world that breaks the paper's
  assumptions raises the :class:`~golemm_verify.errors.InvalidWorldError`
  subclass that :class:`~golemm_verify.world.World` raises, unchanged.

Solution files
--------------
A solution file is a NumPy ``.npz`` archive (format id
``"golemm-verify/solution"``, version 1) holding the raw arrays of a
:class:`~golemm_verify.solve.TaskSolution` (``Q*``, ``V*``) or a
:class:`~golemm_verify.solve.WVFSolution` (``Q-bar*``, ``V-bar*`` of
Definition 3), their denominator, the arithmetic, the penalty ``R~_min``, the
joint-goal table and an embedded copy of the world file's JSON.  Exact
numerators that do not fit ``int64`` are stored as decimal strings, so the
archive never needs pickle.  See :func:`save_solution` and :func:`load_solution`.

>>> import tempfile, pathlib
>>> from golemm_verify.worlds import ring_world
>>> w = ring_world(n_agents=2, ring_size=3, goals=((0,), (1,)))
>>> t = Task.from_rewards(w, [[1], [1]], name="both")
>>> with tempfile.TemporaryDirectory() as d:
...     path = save_world(pathlib.Path(d) / "ring.json", w, [t])
...     w2, tasks = load_world(path)
>>> (w2.n_states, w2.local_states[1][3], tasks[0].goal_reward)
(16, (1, True), ((Fraction(1, 1),), (Fraction(1, 1),)))
"""

from __future__ import annotations

import io
import json
import math
import os
import reprlib
import tempfile
import zipfile
from collections.abc import Hashable, Sequence
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np

from .errors import WorldFileError
from .solve import TaskSolution, WVFSolution
from .world import RewardBounds, Task, World

WORLD_FORMAT = "golemm-verify/world"
WORLD_VERSION = 1
SOLUTION_FORMAT = "golemm-verify/solution"
SOLUTION_VERSION = 1

#: Keys a version-1 world file must have, and the optional ones.
WORLD_KEYS = (
    "format",
    "version",
    "name",
    "homogeneous",
    "local_states",
    "actions",
    "goals",
    "joint_states",
    "next_state",
    "background_reward",
)
WORLD_OPTIONAL_KEYS = ("description", "tasks", "reward_bounds")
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

_short = reprlib.Repr()
_short.maxstring = 60
_short.maxother = 60
_short.maxlist = 6
_short.maxlevel = 3


# ====================================================================== errors
def _fail(path, message: str) -> WorldFileError:
    where = f"{path}: " if path is not None else ""
    return WorldFileError(f"{where}{message}", witness=str(path) if path is not None else None)


def _bad(path, key: str, expected: str, value, *, described: bool = False) -> WorldFileError:
    """``key 'K' must be EXPECTED, got VALUE`` (``described``: VALUE is already a description)."""
    shown = value if described else _short.repr(value)
    return _fail(path, f"key {key!r} must be {expected}, got {shown}")


# ====================================================================== labels
def encode_label(label: Hashable, *, what: str = "label") -> object:
    """A JSON-able form of a local-state label: tuples become lists, numpy scalars Python ones.

    >>> encode_label((1, 2, False))
    [1, 2, False]
    """
    if isinstance(label, tuple):
        return [encode_label(x, what=what) for x in label]
    if isinstance(label, (np.bool_, bool)):
        return bool(label)
    if isinstance(label, np.integer):
        return int(label)
    if isinstance(label, np.floating):
        label = float(label)
    if isinstance(label, float) and not math.isfinite(label):
        raise WorldFileError(f"{what} {label!r} is not a finite number and cannot be stored")
    if label is None or isinstance(label, (str, int, float)):
        return label
    raise WorldFileError(
        f"{what} {label!r} has type {type(label).__name__}; a world file stores labels built "
        "from str, int, float, bool, None and tuples of them"
    )


def decode_label(value: object) -> Hashable:
    """Inverse of :func:`encode_label`: JSON lists become tuples (recursively).

    >>> decode_label([1, [2, 3], True])
    (1, (2, 3), True)
    """
    if isinstance(value, list):
        return tuple(decode_label(x) for x in value)
    if isinstance(value, dict):
        raise TypeError("an object is not a label")
    return value


# ====================================================================== rationals
def rational_string(value: Fraction) -> str:
    """``"-1/100"``, ``"3"``: the exact text of a rational (``str`` of a Fraction)."""
    return str(Fraction(value))


def _parse_rational(value, path, key: str) -> Fraction:
    if isinstance(value, bool) or not isinstance(value, (str, int)):
        raise _bad(path, key, 'an exact rational string such as "-1/100" (or an integer)', value)
    try:
        return Fraction(value.strip() if isinstance(value, str) else value)
    except (ValueError, ZeroDivisionError):
        raise _bad(path, key, 'an exact rational string such as "-1/100"', value) from None


# ====================================================================== world -> JSON
def world_to_dict(
    world: World, tasks: Sequence[Task] = (), *, bounds: RewardBounds | None = None
) -> dict:
    """The version-1 JSON document of ``world`` (and ``tasks``, ``bounds``) as a plain dict."""
    for task in tasks:
        task.check_matches(world)
    if bounds is not None:
        bounds.check(world, *tasks)
    local_states = []
    for i, labels in enumerate(world.local_states):
        encoded = [encode_label(x, what=f"agent {i}'s local state") for x in labels]
        _check_distinct(encoded, None, f"local_states[{i}]")
        for x, e in zip(labels, encoded, strict=True):
            if decode_label(e) != x:  # e.g. a list where a tuple was, or 1 vs 1.0 drift
                raise WorldFileError(f"agent {i}'s local state {x!r} does not survive JSON")
        local_states.append(encoded)
    doc = {
        "format": WORLD_FORMAT,
        "version": WORLD_VERSION,
        "name": world.name,
        "description": world.description,
        "homogeneous": bool(world.homogeneous),
        "local_states": local_states,
        "actions": [list(acts) for acts in world.actions],
        "goals": [[local_states[i][g] for g in gs] for i, gs in enumerate(world.goals)],
        "joint_states": world.joint_states.tolist(),
        "next_state": world.next_state.tolist(),
        "background_reward": _reward_strings(world).tolist(),
    }
    if tasks:
        doc["tasks"] = [task_to_dict(t) for t in tasks]
    if bounds is not None:
        doc["reward_bounds"] = {
            "r_min": rational_string(bounds.r_min),
            "r_max": rational_string(bounds.r_max),
        }
    return doc


def task_to_dict(task: Task) -> dict:
    """``{"name": ..., "goal_reward": [[rational strings of agent i], ...]}``."""
    return {
        "name": task.name,
        "goal_reward": [[rational_string(r) for r in row] for row in task.goal_reward],
    }


def _reward_strings(world: World) -> np.ndarray:
    """(S, A, n) object array of rational strings, parsing each distinct numerator once."""
    nums = np.asarray(world.reward_numerator)
    values, inverse = np.unique(nums.ravel(), return_inverse=True)
    text = np.array(
        [rational_string(Fraction(int(v), world.reward_denominator)) for v in values], dtype=object
    )
    return text[inverse.reshape(nums.shape)]


def dumps_world(doc: dict) -> str:
    """Deterministic JSON text of a world document: one table row per line, fixed key order."""
    keys = [k for k in (*WORLD_KEYS[:4], "description", *WORLD_KEYS[4:], "tasks", "reward_bounds")]
    keys += sorted(k for k in doc if k not in keys)
    tables = ("joint_states", "next_state", "background_reward")
    parts = []
    for key in keys:
        if key not in doc:
            continue
        value = doc[key]
        if key in tables or key in ("local_states", "tasks"):
            rows = ",\n    ".join(_compact(row) for row in value)
            text = f"[\n    {rows}\n  ]" if value else "[]"
        else:
            text = _compact(value)
        parts.append(f"  {json.dumps(key)}: {text}")
    return "{\n" + ",\n".join(parts) + "\n}\n"


def _compact(value) -> str:
    return json.dumps(value, separators=(",", ":"), ensure_ascii=False, allow_nan=False)


# ====================================================================== JSON -> world
def _get(doc: dict, key: str, path):
    if key not in doc:
        raise _fail(path, f"missing key {key!r}")
    return doc[key]


def _refuse_unknown_keys(doc: dict, known, path, what: str) -> None:
    """A misspelt or unsupported key (``"discount"``, ``"goal"``) is an error, never silently ignored."""
    unknown = sorted(str(k) for k in doc if k not in known)
    if unknown:
        raise _fail(path, f"unknown key(s) {', '.join(map(repr, unknown))}: {what} has only "
                          f"{', '.join(map(repr, known))}")


def _check_distinct(labels: list, path, key: str) -> None:
    seen = set()
    for x in labels:
        k = _compact(x)
        if k in seen:
            raise _fail(path, f"key {key!r} lists the label {_short.repr(x)} twice")
        seen.add(k)


def _list_of_lists(value, path, key: str, n: int | None) -> list[list]:
    if not isinstance(value, list) or not all(isinstance(x, list) for x in value):
        raise _bad(path, key, "a list with one list per agent", value)
    if n is not None and len(value) != n:
        raise _bad(path, key, f"a list with one list per agent ({n} agents)", value)
    return value


def _int_table(value, path, key: str, shape: tuple) -> np.ndarray:
    """A rectangular table of ints with the given shape (None = any length)."""
    expected = "a " + " x ".join("?" if d is None else str(d) for d in shape) + " table of integers"
    if not isinstance(value, list):
        raise _bad(path, key, expected, value)
    try:
        arr = np.array(value)
    except ValueError:  # ragged
        raise _bad(path, key, expected + " (rows of equal length)", value) from None
    if arr.ndim != len(shape) or any(
        d is not None and d != s for d, s in zip(shape, arr.shape, strict=True)
    ):
        raise _bad(path, key, expected, f"shape {arr.shape}: {_short.repr(value)}", described=True)
    if arr.size and (not np.issubdtype(arr.dtype, np.integer) or arr.dtype == np.uint64):
        flat = np.ravel(np.asarray(value, dtype=object)).tolist()
        bad = next((x for x in flat if type(x) is not int), None)
        if bad is None:
            bad = next(x for x in flat if not -(2**63) <= x < 2**63)
        raise _bad(path, key, expected, f"a table containing {bad!r}", described=True)
    return np.ascontiguousarray(arr, dtype=np.int64)


def _reward_table(value, path, shape: tuple[int, int, int]) -> tuple[np.ndarray, int]:
    """(numerators, denominator) of the (S, A, n) table of rational strings."""
    key = "background_reward"
    expected = f"a {shape[0]} x {shape[1]} x {shape[2]} (S x A x n) table of rational strings"
    if not isinstance(value, list):
        raise _bad(path, key, expected, value)
    try:
        arr = np.array(value, dtype=object)
    except ValueError:  # ragged
        raise _bad(path, key, expected + " (rows of equal length)", value) from None
    if arr.shape != shape:
        raise _bad(path, key, expected, f"shape {arr.shape}: {_short.repr(value)}", described=True)
    flat = arr.ravel().tolist()
    cache: dict = {}
    for x in flat:
        if type(x) not in (str, int):
            _parse_rational(x, path, key)  # raises, naming the value
        k = (type(x), x)
        if k not in cache:
            cache[k] = _parse_rational(x, path, key)
    den = 1
    for f in cache.values():
        den = math.lcm(den, f.denominator)
    nums = {k: int(f * den) for k, f in cache.items()}
    big = max((abs(x) for x in nums.values()), default=0) >= 2**62
    out = np.array([nums[(type(x), x)] for x in flat], dtype=object if big else np.int64)
    return out.reshape(shape), den


@dataclass(frozen=True, eq=False)
class WorldFile:
    """Everything a world file holds: the world, its tasks and the optional reward bounds."""

    world: World
    tasks: list[Task]
    bounds: RewardBounds | None = None
    version: int = WORLD_VERSION


def world_from_dict(doc, path=None) -> WorldFile:
    """Read a version-1 world document (see :func:`world_to_dict`); ``path`` only labels errors."""
    if not isinstance(doc, dict):
        raise _fail(path, f"a world file must hold a JSON object, got {_short.repr(doc)}")
    fmt = _get(doc, "format", path)
    if fmt != WORLD_FORMAT:
        raise _fail(path, f"format id is {_short.repr(fmt)}, expected {WORLD_FORMAT!r}")
    version = _get(doc, "version", path)
    if type(version) is not int or version != WORLD_VERSION:
        raise _fail(
            path, f"unknown version {_short.repr(version)} of {WORLD_FORMAT} (this reader knows 1)"
        )
    for key in WORLD_KEYS:
        _get(doc, key, path)
    _refuse_unknown_keys(doc, (*WORLD_KEYS, *WORLD_OPTIONAL_KEYS), path, "a version-1 world file")
    name = doc["name"]
    if not isinstance(name, str):
        raise _bad(path, "name", "a string", name)
    description = doc.get("description", "")
    if not isinstance(description, str):
        raise _bad(path, "description", "a string", description)
    homogeneous = doc["homogeneous"]
    if not isinstance(homogeneous, bool):
        raise _bad(path, "homogeneous", "true or false", homogeneous)

    raw_states = _list_of_lists(doc["local_states"], path, "local_states", None)
    n = len(raw_states)
    if n == 0:
        raise _bad(path, "local_states", "a non-empty list with one list per agent", raw_states)
    local_states = []
    for i, labels in enumerate(raw_states):
        _check_distinct(labels, path, f"local_states[{i}]")
        try:
            local_states.append(tuple(decode_label(x) for x in labels))
        except TypeError:
            bad = next((x for x in labels if _has_dict(x)), labels)
            raise _bad(
                path, f"local_states[{i}]", "a list of labels (no JSON objects)", bad
            ) from None
    actions = _list_of_lists(doc["actions"], path, "actions", n)
    for i, acts in enumerate(actions):
        if not acts or not all(isinstance(a, str) for a in acts):
            raise _bad(path, f"actions[{i}]", "a non-empty list of action names (strings)", acts)
    goal_labels = _list_of_lists(doc["goals"], path, "goals", n)
    goals, goal_order = [], []
    for i, labels in enumerate(goal_labels):
        index_of = {_compact(x): k for k, x in enumerate(raw_states[i])}
        idx = []
        for x in labels:
            if _compact(x) not in index_of:
                raise _fail(
                    path,
                    f"key 'goals[{i}]' names {_short.repr(x)}, which is not a label of "
                    f"local_states[{i}]",
                )
            idx.append(index_of[_compact(x)])
        order = sorted(range(len(idx)), key=idx.__getitem__)  # World keeps goals in index order
        goals.append(tuple(idx[k] for k in order))
        goal_order.append(order)

    joint_states = _int_table(doc["joint_states"], path, "joint_states", (None, n))
    n_states = joint_states.shape[0]
    n_actions = math.prod(len(a) for a in actions)
    next_state = _int_table(doc["next_state"], path, "next_state", (n_states, n_actions))
    numerators, denominator = _reward_table(
        doc["background_reward"], path, (n_states, n_actions, n)
    )
    world = World(  # validation errors (InvalidWorldError subclasses) propagate unchanged
        name=name,
        local_states=tuple(local_states),
        actions=tuple(tuple(a) for a in actions),
        goals=tuple(goals),
        joint_states=joint_states,
        next_state=next_state,
        reward_numerator=numerators,
        reward_denominator=denominator,
        homogeneous=homogeneous,
        description=description,
    )
    tasks = _tasks_from(doc.get("tasks", []), world, goal_order, path)
    bounds = _bounds_from(doc.get("reward_bounds"), world, tasks, path)
    return WorldFile(world=world, tasks=tasks, bounds=bounds, version=version)


def _has_dict(x) -> bool:
    return isinstance(x, dict) or (isinstance(x, list) and any(_has_dict(y) for y in x))


def task_from_dict(entry, world: World, path=None, *, key: str = "task", goal_order=None) -> Task:
    """A :class:`Task` from ``{"name", "goal_reward"}``.

    ``goal_order[i]`` lists, in the world's goal order, the position of each
    of agent ``i``'s goals in the file's ``goals[i]``.
    """
    if not isinstance(entry, dict):
        raise _bad(path, key, 'an object {"name": ..., "goal_reward": [...]}', entry)
    for sub in ("name", "goal_reward"):
        if sub not in entry:
            raise _fail(path, f"missing key {key + '.' + sub!r}")
    _refuse_unknown_keys(entry, ("name", "goal_reward"), path, f"{key}")
    if not isinstance(entry["name"], str):
        raise _bad(path, f"{key}.name", "a string", entry["name"])
    rows = entry["goal_reward"]
    sizes = [len(g) for g in world.goals]
    if (
        not isinstance(rows, list)
        or len(rows) != world.n_agents
        or not all(isinstance(r, list) and len(r) == m for r, m in zip(rows, sizes, strict=False))
    ):
        raise _bad(
            path,
            f"{key}.goal_reward",
            f"one list of terminal rewards per agent with {sizes} entries",
            rows,
        )
    parsed = []
    for i, row in enumerate(rows):
        values = [_parse_rational(x, path, f"{key}.goal_reward[{i}]") for x in row]
        order = goal_order[i] if goal_order is not None else range(len(values))
        parsed.append(tuple(values[k] for k in order))
    return Task(tuple(parsed), name=entry["name"])


def _tasks_from(value, world: World, goal_order, path) -> list[Task]:
    if not isinstance(value, list):
        raise _bad(path, "tasks", "a list of tasks", value)
    return [
        task_from_dict(t, world, path, key=f"tasks[{k}]", goal_order=goal_order)
        for k, t in enumerate(value)
    ]


def _bounds_from(value, world: World, tasks: list[Task], path) -> RewardBounds | None:
    if value is None:
        return None
    if not isinstance(value, dict) or set(value) != {"r_min", "r_max"}:
        raise _bad(path, "reward_bounds", 'an object {"r_min": ..., "r_max": ...}', value)
    bounds = RewardBounds(
        _parse_rational(value["r_min"], path, "reward_bounds.r_min"),
        _parse_rational(value["r_max"], path, "reward_bounds.r_max"),
    )
    bounds.check(world, *tasks)
    return bounds


# ====================================================================== files
def _write_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to a temporary file next to ``path``, then ``os.replace`` it into place."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def _prepare_target(path, what: str) -> Path:
    path = Path(path)
    if path.is_dir():
        raise _fail(path, f"is a directory, not a {what} file")
    if not path.parent.is_dir():
        raise _fail(path, f"cannot write the {what} file: directory {path.parent} does not exist")
    return path


def save_world(
    path,
    world: World,
    tasks: Sequence[Task] = (),
    *,
    bounds: RewardBounds | None = None,
    overwrite: bool = False,
) -> Path:
    """Write ``world`` (and ``tasks``, ``bounds``) as a version-1 world file; return the path.

    An existing file with exactly these contents is left alone.  An existing
    file with other contents raises :class:`WorldFileError` unless
    ``overwrite`` is True.  The write is atomic.
    """
    path = _prepare_target(path, "world")
    data = dumps_world(world_to_dict(world, tuple(tasks), bounds=bounds)).encode("utf-8")
    if path.exists():
        if _read_bytes(path) == data:
            return path
        if not overwrite:
            raise _fail(
                path,
                "already exists with different contents; refusing to overwrite it "
                "(pass overwrite=True)",
            )
    try:
        _write_atomic(path, data)
    except OSError as exc:
        raise _fail(path, f"cannot write the world file: {exc.strerror or exc}") from exc
    return path


def _read_bytes(path: Path) -> bytes:
    try:
        return path.read_bytes()
    except OSError as exc:
        raise _fail(path, f"cannot read: {exc.strerror or exc}") from exc


def loads_world(text, path=None) -> WorldFile:
    """Parse world-file JSON text (``path`` only labels errors)."""
    try:
        doc = json.loads(text)
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise _fail(path, f"is not a JSON world file: {exc}") from None
    return world_from_dict(doc, path)


def read_world_file(path) -> WorldFile:
    """Everything in a world file: world, tasks and reward bounds (see :class:`WorldFile`)."""
    path = Path(path)
    return loads_world(_read_bytes(path), path)


def load_world(path) -> tuple[World, list[Task]]:
    """``(world, tasks)`` from a version-1 world file."""
    wf = read_world_file(path)
    return wf.world, wf.tasks


# ====================================================================== solutions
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
        raise _fail(path, "already exists; refusing to overwrite it (pass overwrite=True)")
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


def load_solution(path) -> SolutionFile:
    """Read a version-1 solution archive written by :func:`save_solution`."""
    path = Path(path)
    if not path.is_file():
        raise _fail(path, "cannot read: no such file")
    try:
        archive = np.load(path, allow_pickle=False)
    except (ValueError, OSError, zipfile.BadZipFile, EOFError) as exc:
        raise _fail(path, f"is not a .npz solution file: {exc}") from None
    if not isinstance(archive, np.lib.npyio.NpzFile):
        raise _fail(path, "is a single .npy array, not a .npz solution file")
    with archive:
        try:
            arrays = {key: archive[key] for key in archive.files}
        except ValueError as exc:  # an entry would need pickle
            raise _fail(path, f"holds an entry that cannot be read without pickle: {exc}") from None
    for key in SOLUTION_KEYS:
        if key not in arrays:
            raise _fail(path, f"missing key {key!r}")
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
    try:
        denominator = int(den_text)
    except ValueError:
        raise _bad(path, "denominator", "a decimal integer string", den_text) from None
    if denominator < 1:
        raise _bad(path, "denominator", "a positive integer", den_text)
    penalty_text = _scalar_str(arrays, "penalty", path)
    penalty = None if kind == "task" else _parse_rational(penalty_text, path, "penalty")

    world_file = loads_world(_scalar_str(arrays, "world", path), f"{path} (embedded world)")
    world = world_file.world
    try:
        task_doc = json.loads(_scalar_str(arrays, "task", path))
    except json.JSONDecodeError as exc:
        raise _fail(path, f"key 'task' is not JSON: {exc}") from None
    task = task_from_dict(task_doc, world, path, key="task")
    joint_goals = arrays["joint_goals"]
    if joint_goals.shape != world.joint_goals.shape or not (joint_goals == world.joint_goals).all():
        raise _bad(path, "joint_goals", "the joint-goal table of the embedded world", joint_goals)
    shapes = {
        "task": ((world.n_states, world.n_actions), (world.n_states,)),
        "wvf": (
            (world.n_states, world.n_joint_goals, world.n_actions),
            (world.n_states, world.n_joint_goals),
        ),
    }[kind]
    raws = []
    for key, shape in zip(("q_raw", "v_raw"), shapes, strict=True):
        arr = arrays[key]
        if arr.shape != shape:
            raise _bad(
                path,
                key,
                f"an array of shape {shape} for a {kind} solution",
                f"shape {arr.shape}",
                described=True,
            )
        raws.append(_decode_raw(arr, encoding, path, key))
    return SolutionFile(
        kind=kind,
        arithmetic=arithmetic,
        q_raw=raws[0],
        v_raw=raws[1],
        denominator=denominator,
        penalty=penalty,
        sweeps=_scalar_int(arrays, "sweeps", path),
        joint_goals=joint_goals,
        world=world,
        task=task,
        version=version,
    )
