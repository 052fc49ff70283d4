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
  :class:`~golemm_verify.core.errors.WorldFileError` naming the path, the key and
  the bad value; a well-formed file describing a world that breaks the paper's
  assumptions raises the :class:`~golemm_verify.core.errors.InvalidWorldError`
  subclass that :class:`~golemm_verify.core.world.World` raises, its message
  prefixed with the path.
* Reading is bounded and strict: a file of more than :data:`MAX_WORLD_FILE_BYTES`
  bytes, more joint states than ``max_joint_states``, an integer of more than
  :data:`MAX_JSON_INT_DIGITS` digits, labels nested deeper than
  :data:`MAX_LABEL_DEPTH`, a duplicate key, ``NaN``, ``true`` where an index is
  expected, and labels that JSON keeps apart but Python equates (``0`` and
  ``false``, ``1`` and ``1.0``) are all refused, never guessed.

Solution files
--------------
A solution file is a NumPy ``.npz`` archive (format id
``"golemm-verify/solution"``, version 1) holding the raw arrays of a
:class:`~golemm_verify.core.solve.TaskSolution` (``Q*``, ``V*``) or a
:class:`~golemm_verify.core.solve.WVFSolution` (``Q-bar*``, ``V-bar*`` of
Definition 3), their denominator, the arithmetic, the penalty ``R~_min``, the
joint-goal table and an embedded copy of the world file's JSON.  Exact
numerators that do not fit ``int64`` are stored as decimal strings, so the
archive never needs pickle.  See :func:`save_solution` and :func:`load_solution`.

>>> import tempfile, pathlib
>>> from golemm_verify.core.worlds import ring_world
>>> w = ring_world(n_agents=2, ring_size=3, goals=((0,), (1,)))
>>> t = Task.from_rewards(w, [[1], [1]], name="both")
>>> with tempfile.TemporaryDirectory() as d:
...     path = save_world(pathlib.Path(d) / "ring.json", w, [t])
...     w2, tasks = load_world(path)
>>> (w2.n_states, w2.local_states[1][3], tasks[0].goal_reward)
(16, (1, True), ((Fraction(1, 1),), (Fraction(1, 1),)))
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import reprlib
import signal
import stat
import tempfile
import threading
import zipfile
import zlib
from collections.abc import Hashable, Sequence
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np

from ..core.arithmetic import parse_rational_text
from ..core.errors import GolemmError, WorldFileError
from ..core.solve import TaskSolution, WVFSolution
from ..core.world import MAX_JOINT_STATES, RewardBounds, Task, World, check_size

WORLD_FORMAT = "golemm-verify/world"
WORLD_VERSION = 1
SOLUTION_FORMAT = "golemm-verify/solution"
SOLUTION_VERSION = 1

#: Largest world file read (bytes); JSON parsing needs several times as much memory.
MAX_WORLD_FILE_BYTES = 256 * 2**20
#: Longest JSON integer accepted (digits); indices fit int64, exact rewards are strings.
MAX_JSON_INT_DIGITS = 40
#: Deepest nesting of a local-state label (a tuple of tuples of ...).
MAX_LABEL_DEPTH = 16
#: Largest solution archive member read (bytes, uncompressed).
MAX_SOLUTION_MEMBER_BYTES = 4 * 2**30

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


def world_schema() -> dict:
    """The JSON Schema (draft 2020-12) of a version-1 world file, shipped as ``golemm_verify/files/world.schema.json``.

    It states keys and types; shapes and the paper's assumptions are checked by :func:`world_from_dict`.

    >>> world_schema()["properties"]["format"]
    {'const': 'golemm-verify/world'}
    """
    from importlib import resources

    return json.loads(resources.files(__package__).joinpath("world.schema.json").read_text(encoding="utf-8"))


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
        if _depth(value) > MAX_LABEL_DEPTH:
            raise TypeError(f"a label nested deeper than {MAX_LABEL_DEPTH} levels")
        return tuple(decode_label(x) for x in value)
    if isinstance(value, dict):
        raise TypeError("an object is not a label")
    return value


def _depth(value) -> int:
    """Nesting depth of lists (iterative, so a hostile depth cannot exhaust the stack)."""
    deepest, stack = 0, [(value, 1)]
    while stack:
        x, d = stack.pop()
        if isinstance(x, list):
            deepest = max(deepest, d)
            if deepest > MAX_LABEL_DEPTH:
                return deepest
            stack.extend((y, d + 1) for y in x)
    return deepest


# ====================================================================== rationals
def rational_string(value: Fraction) -> str:
    """``"-1/100"``, ``"3"``: the exact text of a rational (``str`` of a Fraction)."""
    return str(Fraction(value))


def _parse_rational(value, path, key: str) -> Fraction:
    if isinstance(value, bool) or not isinstance(value, (str, int)):
        raise _bad(path, key, 'an exact rational string such as "-1/100" (or an integer)', value)
    if isinstance(value, int):
        return Fraction(value)
    try:
        return parse_rational_text(value)
    except GolemmError as exc:
        raise _bad(path, key, f'an exact rational string such as "-1/100" ({exc})', value) from None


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
    """Labels must differ both as JSON and as Python values (``0``/``false`` and ``1``/``1.0`` are equal)."""
    seen = set()
    equal: dict = {}
    for x in labels:
        if _depth(x) > MAX_LABEL_DEPTH:
            raise _fail(path, f"key {key!r} holds a label nested deeper than {MAX_LABEL_DEPTH} levels")
        k = _compact(x)
        if k in seen:
            raise _fail(path, f"key {key!r} lists the label {_short.repr(x)} twice")
        seen.add(k)
        try:
            value = decode_label(x)
            hash(value)
        except TypeError:
            continue  # reported by the caller, naming the object
        if value in equal:
            raise _fail(
                path,
                f"key {key!r} lists the labels {_short.repr(equal[value])} and {_short.repr(x)}, which "
                "differ in JSON but are equal in Python (0 == false, 1 == 1.0): they would name one state",
            )
        equal[value] = x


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
        arr = np.array(value, dtype=object)
    except ValueError:  # ragged
        raise _bad(path, key, expected + " (rows of equal length)", value) from None
    if arr.ndim < len(shape) and any(isinstance(x, list) for x in arr.ravel().tolist()):
        raise _bad(path, key, expected + " (rows of equal length)", value)
    if arr.ndim != len(shape) or any(
        d is not None and d != s for d, s in zip(shape, arr.shape, strict=True)
    ):
        raise _bad(path, key, expected, f"shape {arr.shape}: {_short.repr(value)}", described=True)
    flat = arr.ravel().tolist()
    bad = next((x for x in flat if type(x) is not int or not -(2**63) <= x < 2**63), None)
    if bad is not None or any(type(x) is not int for x in flat):  # `true` is not 1
        shown = "a boolean" if isinstance(bad, bool) else (
            "outside int64" if type(bad) is int else "not an integer")
        raise _bad(path, key, expected, f"a table containing {bad!r} ({shown})", described=True)
    return np.ascontiguousarray(np.array(flat, dtype=np.int64).reshape(arr.shape))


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


def world_from_dict(doc, path=None, *, max_joint_states: int = MAX_JOINT_STATES) -> WorldFile:
    """Read a version-1 world document (see :func:`world_to_dict`); ``path`` only labels errors.

    A world of more than ``max_joint_states`` joint states, or whose tables would
    not fit in memory (:func:`~golemm_verify.core.world.check_size`), is refused
    before its tables are converted.
    """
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
            if index_of[_compact(x)] in idx:
                raise _fail(path, f"key 'goals[{i}]' lists the goal {_short.repr(x)} twice")
            idx.append(index_of[_compact(x)])
        order = sorted(range(len(idx)), key=idx.__getitem__)  # World keeps goals in index order
        goals.append(tuple(idx[k] for k in order))
        goal_order.append(order)

    n_actions = math.prod(len(a) for a in actions)
    if isinstance(doc["joint_states"], list):  # refuse a huge world before converting its tables
        try:
            check_size(len(doc["joint_states"]), n_actions, n, max_joint_states=max_joint_states,
                       what=f"{path if path is not None else 'world file'} (world {name!r})")
        except GolemmError as exc:
            raise WorldFileError(str(exc), witness=exc.witness) from None
    joint_states = _int_table(doc["joint_states"], path, "joint_states", (None, n))
    n_states = joint_states.shape[0]
    next_state = _int_table(doc["next_state"], path, "next_state", (n_states, n_actions))
    numerators, denominator = _reward_table(
        doc["background_reward"], path, (n_states, n_actions, n)
    )
    try:
        world = World(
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
    except GolemmError as exc:  # the same error class, with the file named
        if path is None:
            raise
        raise type(exc)(f"{path}: {exc}", witness=exc.witness) from None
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
    try:
        bounds = RewardBounds(
            _parse_rational(value["r_min"], path, "reward_bounds.r_min"),
            _parse_rational(value["r_max"], path, "reward_bounds.r_max"),
        )
        bounds.check(world, *tasks)
    except WorldFileError:
        raise
    except GolemmError as exc:  # the same error class, with the file and the key named
        where = f"{path}: " if path is not None else ""
        raise type(exc)(f"{where}key 'reward_bounds': {exc}", witness=exc.witness) from None
    return bounds


# ====================================================================== files
#: Signals held back while a file is written: delivered right after the write, never in the middle.
_HELD_SIGNALS = tuple(getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP", "SIGQUIT")
                      if hasattr(signal, name))


def _file_mode() -> int:
    """0666 less the process umask, the mode ``open()`` would give a new file."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


@contextlib.contextmanager
def signals_held():
    """Hold SIGINT, SIGTERM, SIGHUP and SIGQUIT back for the duration of the block, then deliver them.

    In the main thread a deferring handler records any such signal (a handler,
    unlike a thread's signal mask, also catches a signal the kernel hands to
    another thread, such as a BLAS worker); when the block ends the previous
    handlers come back and every recorded signal is raised again, so that the
    process then reacts as it would have (default action, ``KeyboardInterrupt``
    or the CLI's own handler).  Elsewhere the calling thread's mask is used.
    """
    if threading.current_thread() is not threading.main_thread():
        previous_mask = signal.pthread_sigmask(signal.SIG_BLOCK, _HELD_SIGNALS) if hasattr(
            signal, "pthread_sigmask") else None
        try:
            yield
        finally:
            if previous_mask is not None:
                signal.pthread_sigmask(signal.SIG_SETMASK, previous_mask)
        return
    caught: list[int] = []

    def defer(signum, frame):
        caught.append(signum)

    previous = {}
    for signum in _HELD_SIGNALS:
        previous[signum] = signal.signal(signum, defer)
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, signal.SIG_DFL if handler is None else handler)
        for signum in dict.fromkeys(caught):
            signal.raise_signal(signum)


def file_kind(mode: int) -> str:
    """What a ``stat`` mode describes, for messages: ``"a regular file"``, ``"a FIFO (named pipe)"``, ...

    >>> file_kind(stat.S_IFIFO | 0o644)
    'a FIFO (named pipe)'
    """
    for test, kind in ((stat.S_ISREG, "a regular file"), (stat.S_ISDIR, "a directory"),
                       (stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return kind
    return "not a regular file"


def write_target(path, what: str = "file") -> Path:
    """The regular file that writing ``path`` replaces: ``path`` itself, or the target of a symbolic link.

    Writing through a link keeps the link and updates what it points to.  A
    dangling link, a directory, a FIFO, a device or a socket is refused with a
    :class:`WorldFileError` saying which (replacing it would destroy a device
    node or a link, or block forever on a pipe).
    """
    path = Path(path)
    target = Path(os.path.realpath(path)) if path.is_symlink() else path
    try:
        mode = os.stat(target).st_mode
    except FileNotFoundError:
        if target != path:
            raise _fail(path, f"is a dangling symbolic link (to {os.readlink(path)}); refusing to replace it "
                              f"with the {what}") from None
        return path
    except OSError as exc:
        raise _fail(path, f"cannot write the {what}: {exc.strerror or exc}") from None
    if not stat.S_ISREG(mode):
        raise _fail(path, f"is {file_kind(mode)}, not a regular file; refusing to write the {what} there")
    return target


def write_atomic(path, data: bytes) -> None:
    """Write ``data`` to a temporary file next to ``path``, then ``os.replace`` it into place.

    Whatever happens, ``path`` holds either its old contents or ``data``, and the
    temporary file is removed: SIGINT, SIGTERM, SIGHUP and SIGQUIT are held back
    (:func:`signals_held`) until the replace is done, and any exception removes
    the temporary file.  (SIGKILL cannot be held back; it can leave a hidden
    ``.<name>.*.tmp`` file, never a missing or partial ``path``.)  The new file
    gets the mode a plain ``open()`` would give it (0666 less the umask).  A
    symbolic link is written through (its target is replaced, the link kept);
    anything but a regular file or a new name is refused (:func:`write_target`).
    """
    path = write_target(path)
    with signals_held():
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
                fh.flush()
                os.fsync(fh.fileno())
            os.chmod(tmp, _file_mode())
            os.replace(tmp, path)
        except BaseException:
            try:
                os.unlink(tmp)
            except FileNotFoundError:
                pass
            raise


_write_atomic = write_atomic


def _prepare_target(path, what: str) -> Path:
    path = Path(path)
    if path.is_symlink() and not path.exists():
        raise _fail(path, f"is a dangling symbolic link; refusing to replace it with the {what} file")
    if path.is_dir():
        raise _fail(path, f"is a directory, not a {what} file")
    if not path.parent.is_dir():
        raise _fail(path, f"cannot write the {what} file: directory {path.parent} does not exist")
    write_target(path, f"{what} file")  # a FIFO or a device: refused before anything reads or writes it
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
                "(pass overwrite=True; on the command line, --overwrite)",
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


def _unique_keys(pairs):
    doc = {}
    for key, value in pairs:
        if key in doc:
            raise _DuplicateKey(key)
        doc[key] = value
    return doc


class _DuplicateKey(ValueError):
    pass


def _bounded_int(text: str) -> int:
    if len(text.lstrip("-")) > MAX_JSON_INT_DIGITS:
        raise _BadNumber(f"an integer of {len(text.lstrip('-'))} digits (the limit is {MAX_JSON_INT_DIGITS}; "
                         'write exact rewards as strings such as "-1/100")')
    return int(text)


def _no_constant(text: str):
    raise _BadNumber(f"{text} (JSON has no such number)")


class _BadNumber(ValueError):
    pass


def strict_json(text, path=None, what: str = "JSON world file"):
    """Parse JSON refusing duplicate keys, ``NaN``/``Infinity``, huge integers and deep nesting.

    The named error is :class:`WorldFileError` with ``path`` in the message.
    """
    try:
        if isinstance(text, bytes):
            text = text.decode("utf-8")
        return json.loads(text, object_pairs_hook=_unique_keys, parse_int=_bounded_int,
                          parse_constant=_no_constant)
    except _DuplicateKey as exc:
        raise _fail(path, f"the key {exc.args[0]!r} appears twice in one object (refused: JSON keeps the "
                          "last silently)") from None
    except _BadNumber as exc:
        raise _fail(path, f"is not a {what}: {exc}") from None
    except RecursionError:
        raise _fail(path, f"is not a {what}: nested too deeply") from None
    except UnicodeDecodeError as exc:
        raise _fail(path, f"is not a {what}: not UTF-8 text ({exc})") from None
    except ValueError as exc:  # JSONDecodeError, int conversion limits
        raise _fail(path, f"is not a {what}: {exc}") from None


def loads_world(text, path=None, *, max_joint_states: int = MAX_JOINT_STATES) -> WorldFile:
    """Parse world-file JSON text (``path`` only labels errors)."""
    return world_from_dict(strict_json(text, path), path, max_joint_states=max_joint_states)


def open_regular(path, limit: int, what: str):
    """``path`` opened for binary reading, refused unless it is a regular file of at most ``limit`` bytes.

    The kind of a file that is not regular (a directory, a FIFO, a device such as
    ``/dev/zero``, a socket) is named, and nothing is read from it: a stream has
    no size to check and may never end.  Symbolic links are followed.
    """
    path = Path(path)
    try:
        st = os.stat(path)
    except FileNotFoundError as exc:
        if path.is_symlink():
            raise _fail(path, f"cannot read: a dangling symbolic link (to {os.readlink(path)})") from None
        raise _fail(path, f"cannot read: {exc.strerror}") from None
    except OSError as exc:
        raise _fail(path, f"cannot read: {exc.strerror or exc}") from None
    if not stat.S_ISREG(st.st_mode):
        raise _fail(path, f"is {file_kind(st.st_mode)}, not a regular file; the {what} must be a regular file")
    if st.st_size > limit:
        raise _fail(path, f"is {st.st_size:,} bytes, larger than the limit of {limit:,} bytes for the {what}")
    try:  # O_NONBLOCK: a FIFO swapped in after the stat must not block the open
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise _fail(path, f"cannot read: {exc.strerror or exc}") from None
    mode = os.fstat(fd).st_mode
    if not stat.S_ISREG(mode):
        os.close(fd)
        raise _fail(path, f"is {file_kind(mode)}, not a regular file; the {what} must be a regular file")
    if hasattr(os, "set_blocking"):
        os.set_blocking(fd, True)
    return os.fdopen(fd, "rb")


def read_bounded(path, limit: int, what: str) -> bytes:
    """At most ``limit`` bytes of ``path`` (a regular file, :func:`open_regular`); a longer file is refused."""
    path = Path(path)
    chunks, size = [], 0
    with open_regular(path, limit, what) as fh:
        try:
            while size <= limit:  # in chunks, and bounded: the file may grow while it is read
                chunk = fh.read(min(2**20, limit + 1 - size))
                if not chunk:
                    break
                chunks.append(chunk)
                size += len(chunk)
        except OSError as exc:
            raise _fail(path, f"cannot read: {exc.strerror or exc}") from None
    if size > limit:
        raise _fail(path, f"is larger than the limit of {limit:,} bytes for a {what}")
    return b"".join(chunks)


def read_world_file(path, *, max_joint_states: int = MAX_JOINT_STATES,
                    max_bytes: int = MAX_WORLD_FILE_BYTES) -> WorldFile:
    """Everything in a world file: world, tasks and reward bounds (see :class:`WorldFile`)."""
    path = Path(path)
    return loads_world(read_bounded(path, max_bytes, "world file"), path, max_joint_states=max_joint_states)


def load_world(path, *, max_joint_states: int = MAX_JOINT_STATES) -> tuple[World, list[Task]]:
    """``(world, tasks)`` from a version-1 world file."""
    wf = read_world_file(path, max_joint_states=max_joint_states)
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
    """A ``.npz`` read member by member: each ``.npy`` header is checked before its data is decompressed."""

    def __init__(self, path: Path) -> None:
        self.path = path
        try:
            self.zip = zipfile.ZipFile(path)
            self.members = {info.filename[:-4]: info for info in self.zip.infolist()
                            if info.filename.endswith(".npy")}
        except (zipfile.BadZipFile, OSError, ValueError, EOFError) as exc:
            raise _fail(path, f"is not a .npz solution file: {exc}") from None

    def close(self) -> None:
        self.zip.close()

    def read(self, key: str, *, shape=None, max_bytes: int = _SMALL_MEMBER_BYTES) -> np.ndarray:
        """Member ``key``; refused before decompression if its header does not fit ``shape``/``max_bytes``."""
        if key not in self.members:
            raise _fail(self.path, f"missing key {key!r}")
        info = self.members[key]
        try:
            with self.zip.open(info) as fh:
                return read_npy(fh, self.path, f"key {key!r}", shape=shape, max_bytes=max_bytes)
        except GolemmError:
            raise
        except (zipfile.BadZipFile, zlib.error, EOFError, OSError, ValueError) as exc:
            raise _fail(self.path, f"key {key!r} is corrupt: {type(exc).__name__}: {exc}") from None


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
