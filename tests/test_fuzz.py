"""Fuzzing the file readers (issue 7): every input loads and validates, or is refused with a named error.

Inputs: documents generated from the shipped JSON Schema of the world format
(a small generator for the schema's keywords), valid world, case and solution files mutated field by
field, and byte-level corruptions of their text.  Each input must either load
(and then the world is valid: :class:`~golemm_verify.world.World` validates on
construction) or raise a :class:`~golemm_verify.errors.GolemmError`, within a
time and a memory bound, writing nothing.  The quick run is part of the default
test command; ``-m slow`` runs the long sweep.
"""

from __future__ import annotations

import functools
import json
import time
import tracemalloc
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from golemm_verify import strategies as gs
from golemm_verify.claims.cli import load_case
from golemm_verify.errors import GolemmError
from golemm_verify.solve import solve_task
from golemm_verify.world_file import (
    dumps_world,
    load_solution,
    loads_world,
    save_solution,
    save_world,
    world_schema,
    world_to_dict,
)

QUICK = settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck))
SLOW = settings(max_examples=1500, deadline=None, suppress_health_check=list(HealthCheck))
#: Per input: seconds and traced bytes a refusal (or a load) may take.
SECONDS = 5.0
PEAK_BYTES = 64 * 2**20

#: Hostile JSON values: huge and boolean numbers, rationals that expand, deep and odd containers.
SCALARS = st.one_of(
    st.none(), st.booleans(), st.integers(), st.integers(-(2**70), 2**70), st.sampled_from([2**63, -(2**63) - 1]),
    st.floats(allow_nan=False, allow_infinity=False), st.text(max_size=12),
    st.sampled_from(["-1e100000000", "1e400", "1/0", "-1/3", "0", "NaN", "true", " 7 ", "1_0", "-0.01"]),
)
JSON_VALUES = st.recursive(SCALARS, lambda inner: st.lists(inner, max_size=4)
                           | st.dictionaries(st.text(max_size=6), inner, max_size=3), max_leaves=12)


def bounded(load, *args):
    """``load(*args)``: a result or a GolemmError, within :data:`SECONDS` and :data:`PEAK_BYTES`."""
    tracemalloc.start()
    start = time.perf_counter()
    try:
        return load(*args)
    except GolemmError:
        return None
    finally:
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        assert time.perf_counter() - start < SECONDS
        assert peak < PEAK_BYTES, peak


@st.composite
def mutated(draw, doc):
    """``doc`` with one value somewhere replaced, one key deleted or added, or one list entry added."""
    doc = json.loads(json.dumps(doc))
    parent, key = None, None
    node = doc
    for _ in range(draw(st.integers(0, 5))):
        if isinstance(node, dict) and node:
            k = draw(st.sampled_from(sorted(node)))
        elif isinstance(node, list) and node:
            k = draw(st.integers(0, len(node) - 1))
        else:
            break
        parent, key, node = node, k, node[k]
    action = draw(st.sampled_from(["replace", "delete", "add"]))
    if parent is None:
        return draw(JSON_VALUES) if action == "replace" else doc
    if action == "replace":
        parent[key] = draw(JSON_VALUES)
    elif action == "delete":
        del parent[key]
    elif isinstance(parent, dict):
        parent[draw(st.text(max_size=8))] = draw(JSON_VALUES)
    else:
        parent.append(draw(JSON_VALUES))
    return doc


@st.composite
def corrupted(draw, data: bytes):
    """``data`` with bytes flipped, deleted or inserted, or truncated."""
    data = bytearray(data)
    for _ in range(draw(st.integers(1, 4))):
        if not data:
            break
        k = draw(st.integers(0, len(data) - 1))
        how = draw(st.sampled_from(["flip", "delete", "insert", "truncate"]))
        if how == "flip":
            data[k] ^= draw(st.integers(1, 255))
        elif how == "delete":
            del data[k]
        elif how == "insert":
            data[k:k] = draw(st.binary(min_size=1, max_size=4))
        else:
            del data[k:]
    return bytes(data)


@st.composite
def world_documents(draw):
    world = draw(gs.worlds(max_agents=2))
    tasks = [draw(gs.tasks(world))]
    return world_to_dict(world, tasks)


def _refused_or_valid(text) -> None:
    result = bounded(loads_world, text, "fuzz.json")
    if result is not None:
        assert result.world.n_states >= 1  # a loaded world passed World's validation on construction


def from_schema(node: dict, root: dict, depth: int = 0):
    """Documents of the JSON Schema subset the world schema uses ($ref, anyOf, const, type, properties,
    required, additionalProperties false, items, min/maxItems, min/maximum, pattern, maxLength).

    Written here because hypothesis-jsonschema 0.23.1 calls a Hypothesis internal (``cu.many``) that
    current Hypothesis releases no longer have; :func:`test_schema_strategy_is_schema_valid` checks
    this generator against the ``jsonschema`` validator.
    """
    if "$ref" in node:
        name = node["$ref"].rsplit("/", 1)[1]
        return from_schema(root["$defs"][name], root, depth)
    if "anyOf" in node:
        return st.one_of([from_schema(n, root, depth) for n in node["anyOf"]])
    if "const" in node:
        return st.just(node["const"])
    kind = node.get("type")
    if isinstance(kind, list):
        return st.one_of([from_schema({**node, "type": k}, root, depth) for k in kind])
    if kind == "object":
        props = node.get("properties", {})
        required = set(node.get("required", ()))
        return st.fixed_dictionaries(
            {k: from_schema(v, root, depth + 1) for k, v in props.items() if k in required},
            optional={k: from_schema(v, root, depth + 1) for k, v in props.items() if k not in required},
        )
    if kind == "array":
        low = node.get("minItems", 0)
        high = min(node.get("maxItems", low + 3), low + 3)
        return st.lists(from_schema(node.get("items", {}), root, depth + 1), min_size=low, max_size=high)
    if kind == "string":
        if "pattern" in node:
            return st.from_regex(node["pattern"], fullmatch=True).filter(
                lambda s: len(s) <= node.get("maxLength", 10**9))
        return st.text(max_size=min(node.get("maxLength", 12), 12))
    if kind == "integer":
        return st.integers(node.get("minimum"), node.get("maximum"))
    if kind == "number":
        return st.floats(allow_nan=False, allow_infinity=False)
    if kind == "boolean":
        return st.booleans()
    if kind == "null":
        return st.none()
    raise AssertionError(f"schema keyword set not handled by the test generator: {node}")


@functools.cache
def schema_documents():
    """Documents of the shipped world schema, built once."""
    schema = world_schema()
    return from_schema(schema, schema)


def _world_from_schema(data) -> None:
    _refused_or_valid(json.dumps(data.draw(schema_documents())))


def _mutated_world(data) -> None:
    doc = data.draw(mutated(data.draw(world_documents())))
    _refused_or_valid(json.dumps(doc))


def _corrupted_world(data) -> None:
    text = dumps_world(data.draw(world_documents())).encode()
    _refused_or_valid(data.draw(corrupted(text)))


def _solution_bytes(tmp: Path, world, task) -> bytes:
    path = save_solution(tmp / "s.npz", solve_task(world, task), overwrite=True)
    return path.read_bytes()


def _corrupted_solution(data, tmp: Path) -> None:
    world = data.draw(gs.worlds(max_agents=2))
    good = _solution_bytes(tmp, world, data.draw(gs.tasks(world)))
    path = tmp / "fuzz.npz"
    path.write_bytes(data.draw(corrupted(good)))
    bounded(load_solution, path)


def _mutated_case(data, tmp: Path) -> None:
    world = data.draw(gs.worlds(max_agents=2))
    tasks = [data.draw(gs.tasks(world)), data.draw(gs.tasks(world))]
    save_world(tmp / "c.world.json", world, tasks, overwrite=True)
    doc = {"format": "golemm-verify/case", "version": 1, "claim": "thm-1-i", "world_file": "c.world.json",
           "d_reading": "state-count", "bounds_from": "both", "penalty_override": None, "arithmetic": "exact",
           "expected_verdict": "holds",
           "policy": [[0] * world.n_joint_goals for _ in range(world.n_states)]}
    text = json.dumps(data.draw(mutated(doc))).encode()
    if data.draw(st.booleans()):
        text = data.draw(corrupted(text))
    (tmp / "c.case.json").write_bytes(text)
    bounded(load_case, tmp / "c.case.json")


def _nothing_written(directory: Path, before: set) -> None:
    assert {p.name for p in directory.iterdir()} <= before | {"s.npz", "fuzz.npz", "c.world.json", "c.case.json"}


# ---------------------------------------------------------------------- quick (default test command)
@settings(QUICK, max_examples=25)
@given(st.data())
def test_schema_generated_world_documents(data):
    _world_from_schema(data)


@QUICK
@given(st.data())
def test_mutated_world_documents(data):
    _mutated_world(data)


@QUICK
@given(st.data())
def test_corrupted_world_bytes(data):
    _corrupted_world(data)


@QUICK
@given(st.data())
def test_corrupted_solution_archives(tmp_path_factory, data):
    tmp = tmp_path_factory.mktemp("sol")
    _corrupted_solution(data, tmp)
    _nothing_written(tmp, set())


@QUICK
@given(st.data())
def test_mutated_case_files(tmp_path_factory, data):
    tmp = tmp_path_factory.mktemp("case")
    _mutated_case(data, tmp)
    _nothing_written(tmp, set())


def test_the_valid_inputs_do_load(tmp_path):
    # the fuzz assertions can fail: an unmutated valid file must load, not be "refused"
    from golemm_verify.world import Task
    from golemm_verify.worlds import ring_world

    world = ring_world(n_agents=2, ring_size=3, goals=((0,), (1,)))
    task = Task.from_rewards(world, [[1], [2]])
    assert bounded(loads_world, dumps_world(world_to_dict(world, [task]))) is not None
    path = tmp_path / "s.npz"
    path.write_bytes(_solution_bytes(tmp_path, world, task))
    assert bounded(load_solution, path) is not None
    with pytest.raises(AssertionError):  # and the memory bound can fail
        bounded(lambda: bytearray(PEAK_BYTES + 1))


def test_schema_accepts_every_valid_world_file():
    import jsonschema

    validator = jsonschema.Draft202012Validator(world_schema())
    pinned = Path(__file__).resolve().parents[1] / "golemm_verify" / "claims" / "pinned"
    for path in sorted(pinned.glob("*.world.json")):
        assert list(validator.iter_errors(json.loads(path.read_text()))) == [], path
    doc = json.loads(next(iter(sorted(pinned.glob("*.world.json")))).read_text())
    doc["discount"] = 0.9
    assert list(validator.iter_errors(doc))  # and it refuses an unknown key, as the reader does



@settings(QUICK, max_examples=25)
@given(st.data())
def test_schema_strategy_is_schema_valid(data):
    """The test's own schema generator yields documents the jsonschema validator accepts."""
    import jsonschema

    doc = data.draw(schema_documents())
    assert list(jsonschema.Draft202012Validator(world_schema()).iter_errors(doc)) == []

# ---------------------------------------------------------------------- the long sweep
@pytest.mark.slow
@pytest.mark.parametrize("fuzz, examples", [(_world_from_schema, 200), (_mutated_world, 1500),
                                            (_corrupted_world, 1500)])
def test_long_sweep_world_files(fuzz, examples):
    settings(SLOW, max_examples=examples)(given(st.data())(fuzz))()


@pytest.mark.slow
@pytest.mark.parametrize("fuzz", [_corrupted_solution, _mutated_case])
def test_long_sweep_solution_and_case_files(fuzz, tmp_path):
    def run(data):
        fuzz(data, tmp_path)

    SLOW(given(st.data())(run))()
