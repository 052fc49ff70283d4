"""World files: the background CM-MDP ``M_B`` of Section 2, its tasks and reward bounds as versioned JSON
(format id ``"golemm-verify/world"``, version 1; docs/file-format.md).

The format and its guarantees are described in :mod:`golemm_verify.files.world_file`, the documented path,
which re-exports every name of this module.
"""

from __future__ import annotations

import json
import math
from collections.abc import Hashable, Sequence
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np

from ..core.arithmetic import parse_rational_text
from ..core.errors import GolemmError, WorldFileError
from ..core.world import MAX_JOINT_STATES, RewardBounds, Task, World, check_size
from ._errors import _bad, _fail, _short
from ._json import strict_json
from .atomic import _prepare_target, _read_bytes, _write_atomic, read_bounded

WORLD_FORMAT = "golemm-verify/world"
WORLD_VERSION = 1
#: Largest world file read (bytes); JSON parsing needs several times as much memory.
MAX_WORLD_FILE_BYTES = 256 * 2**20
#: Deepest nesting of a local-state label (a tuple of tuples of ...).
MAX_LABEL_DEPTH = 16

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


def world_schema() -> dict:
    """The JSON Schema (draft 2020-12) of a version-1 world file, shipped as ``golemm_verify/files/world.schema.json``.

    It states keys and types; shapes and the paper's assumptions are checked by :func:`world_from_dict`.

    >>> world_schema()["properties"]["format"]
    {'const': 'golemm-verify/world'}
    """
    from importlib import resources

    return json.loads(resources.files(__package__).joinpath("world.schema.json").read_text(encoding="utf-8"))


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



def loads_world(text, path=None, *, max_joint_states: int = MAX_JOINT_STATES) -> WorldFile:
    """Parse world-file JSON text (``path`` only labels errors)."""
    return world_from_dict(strict_json(text, path), path, max_joint_states=max_joint_states)


def read_world_file(path, *, max_joint_states: int = MAX_JOINT_STATES,
                    max_bytes: int = MAX_WORLD_FILE_BYTES) -> WorldFile:
    """Everything in a world file: world, tasks and reward bounds (see :class:`WorldFile`)."""
    path = Path(path)
    return loads_world(read_bounded(path, max_bytes, "world file"), path, max_joint_states=max_joint_states)


def load_world(path, *, max_joint_states: int = MAX_JOINT_STATES) -> tuple[World, list[Task]]:
    """``(world, tasks)`` from a version-1 world file."""
    wf = read_world_file(path, max_joint_states=max_joint_states)
    return wf.world, wf.tasks
