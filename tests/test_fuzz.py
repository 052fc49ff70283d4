"""Fuzzing the file readers (issues 7 and 15): every input loads and validates, or is refused with a named error.

Inputs: documents generated from the shipped JSON Schema of the world format
(a small generator for the schema's keywords), valid world, case and solution files mutated field by
field, and byte-level corruptions of their text.  Each input must either load
(and then the world is valid: :class:`~golemm_verify.core.world.World` validates on
construction) or raise a :class:`~golemm_verify.core.errors.GolemmError`, within a
time and a memory bound, writing nothing.  The quick run is part of the default
test command; ``-m slow`` runs the long sweep.

Issue 15 adds the newer surfaces: other implementations' answers (``.npy``,
``.npz``, CSV, JSON) and index maps, generated, mutated and byte-corrupted;
experiment sweep stores, mutated and corrupted; and a catalogue of hostile
inputs (huge or lying headers, decompression bombs, sparse multi-GiB files,
exponents that never end, deep nesting, duplicate keys, special files as inputs
and outputs, a file-size limit while writing).  The catalogue runs batched in
one child process under an address-space limit (so that a regression cannot
exhaust the machine) and a timeout (so that a FIFO cannot hang the suite).
"""

from __future__ import annotations

import contextlib
import functools
import io
import json
import os
import resource
import subprocess
import sys
import time
import tracemalloc
import zipfile
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from golemm_verify.cli.reproduce import load_case
from golemm_verify.core.errors import GolemmError
from golemm_verify.core.solve import solve_task
from golemm_verify.files._sweep_demo import demo_jobs, seeded_record
from golemm_verify.files.answers import KINDS, POLICY_KINDS, Axes, load_answer, load_index_map
from golemm_verify.files.sweep import read_store, run_sweep
from golemm_verify.files.world_file import (
    dumps_world,
    load_solution,
    loads_world,
    save_solution,
    save_world,
    world_schema,
    world_to_dict,
)
from golemm_verify.instances import strategies as gs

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


# ---------------------------------------------------------------------- issue 15: answers, index maps, stores
ANSWER_FORMATS = ("npy", "npz", "csv-dense", "csv-long", "json-values", "json-entries")


def _label_json(label) -> str:
    return json.dumps(_jsonable(label))


def _jsonable(label):
    return [_jsonable(x) for x in label] if isinstance(label, tuple) else label


def answer_bytes(world, kind: str, layout: str, values: np.ndarray, *, labels: bool = False) -> bytes:
    """A valid answer file of ``kind`` for ``world`` holding ``values`` (our order), in one of ANSWER_FORMATS."""
    axes = Axes(world)
    names = KINDS[kind]
    entry = "action" if kind in POLICY_KINDS else "value"

    def cell(x):
        return int(x) if kind in POLICY_KINDS else (str(x) if isinstance(x, Fraction) else x)

    def index(ax, i):
        return _jsonable(axes.label(ax, i)) if labels else int(i)

    if layout in ("npy", "npz"):
        arr = values.astype(np.int64 if kind in POLICY_KINDS else np.float64)
        buffer = io.BytesIO()
        if layout == "npy":
            np.save(buffer, arr)
        else:
            np.savez(buffer, **{kind: arr})
        return buffer.getvalue()
    if layout == "csv-dense":
        table = values.reshape(values.shape[0], -1) if values.ndim > 1 else values.reshape(-1, 1)
        return "".join(",".join(str(cell(x)) for x in row) + "\n" for row in table).encode()
    if layout == "csv-long":
        rows = [",".join((*names, entry))]
        for ix in np.ndindex(*values.shape):
            parts = [_csv_quote(json.dumps(index(ax, i))) if labels else str(i)
                     for ax, i in zip(names, ix, strict=True)]
            rows.append(",".join((*parts, str(cell(values[ix])))))
        return ("\n".join(rows) + "\n").encode()
    if layout == "json-values":
        return json.dumps({"format": "golemm-verify/answer", "version": 1, "kind": kind,
                           "values": np.vectorize(cell, otypes=[object])(values).tolist()}).encode()
    entries = [{**{ax: index(ax, i) for ax, i in zip(names, ix, strict=True)}, entry: cell(values[ix])}
               for ix in np.ndindex(*values.shape)]
    return json.dumps({"kind": kind, "entries": entries}).encode()


def _csv_quote(text: str) -> str:
    return '"' + text.replace('"', '""') + '"'


@st.composite
def answers(draw):
    """``(world, kind, layout, file bytes)`` of a valid answer (exact integers, rationals or floats)."""
    world = draw(gs.worlds(max_agents=2))
    axes = Axes(world)
    layout = draw(st.sampled_from(ANSWER_FORMATS))
    kinds = [k for k in KINDS if layout not in ("npy", "csv-dense") or k in ("q", "wvf")]
    kind = draw(st.sampled_from(kinds))
    shape = axes.shape(kind)
    n = int(np.prod(shape))
    if kind in POLICY_KINDS:
        flat = draw(st.lists(st.integers(0, world.n_actions - 1), min_size=n, max_size=n))
    else:
        number = st.integers(-50, 50) if layout in ("npy", "npz") else st.one_of(
            st.integers(-50, 50), st.fractions(max_denominator=9).filter(lambda f: abs(f) < 99))
        flat = draw(st.lists(number, min_size=n, max_size=n))
    values = np.empty(n, dtype=object)
    values[:] = flat
    labels = layout in ("csv-long", "json-entries") and draw(st.booleans())
    data = answer_bytes(world, kind, layout, values.reshape(shape), labels=labels)
    return world, kind, layout, data


_SUFFIX = {"npy": ".npy", "npz": ".npz", "csv-dense": ".csv", "csv-long": ".csv", "json-values": ".json",
           "json-entries": ".json"}


def _loaded_or_refused(load, world, path: Path, **kw):
    before = path.read_bytes()
    result = bounded(functools.partial(load, **kw), path, world)
    assert path.read_bytes() == before  # their file is never modified
    return result


def _answer_fuzz(data, tmp: Path) -> None:
    world, kind, layout, good = data.draw(answers())
    how = data.draw(st.sampled_from(["mutated", "corrupted", "both"] if layout.startswith("json")
                                    else ["corrupted"]))
    raw = good
    if how in ("mutated", "both"):
        raw = json.dumps(data.draw(mutated(json.loads(good)))).encode()
    if how in ("corrupted", "both"):
        raw = data.draw(corrupted(raw))
    path = tmp / f"fuzz{_SUFFIX[layout]}"
    path.write_bytes(raw)
    given_kind = kind if layout in ("npy", "csv-dense") else None
    answer = _loaded_or_refused(load_answer, world, path, kind=given_kind)
    if answer is not None:
        assert answer.values.shape == Axes(world).shape(answer.kind)


@st.composite
def index_maps(draw):
    world = draw(gs.worlds(max_agents=2))
    axes = Axes(world)
    doc = {"format": "golemm-verify/index-map", "version": 1}
    for key, ax in (("states", "s"), ("goals", "g"), ("actions", "a")):
        if draw(st.booleans()):
            order = draw(st.permutations(range(axes.size(ax))))
            doc[key] = [_jsonable(axes.label(ax, i)) if draw(st.booleans()) else i for i in order]
    return world, doc


def _index_map_fuzz(data, tmp: Path) -> None:
    world, doc = data.draw(index_maps())
    raw = json.dumps(data.draw(mutated(doc))).encode()
    if data.draw(st.booleans()):
        raw = data.draw(corrupted(raw))
    path = tmp / "map.json"
    path.write_bytes(raw)
    _loaded_or_refused(load_index_map, world, path)


@functools.cache
def _store_bytes() -> bytes:
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        store = Path(d) / "s.jsonl"
        run_sweep(demo_jobs(3, size=4), seeded_record, store, sweep_id="demo", sweep_params={"size": 4},
                  progress=False)
        return store.read_bytes()


def _store_fuzz(data, tmp: Path) -> None:
    lines = _store_bytes().split(b"\n")
    k = data.draw(st.integers(0, len(lines) - 2))
    if data.draw(st.booleans()):
        lines[k] = json.dumps(data.draw(mutated(json.loads(lines[k]))), separators=(",", ":")).encode()
    raw = b"\n".join(lines)
    if data.draw(st.booleans()):
        raw = data.draw(corrupted(raw))
    path = tmp / "fuzz.jsonl"
    path.write_bytes(raw)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a cut-short last line is reported by a warning
        result = bounded(read_store, path)
    assert path.read_bytes() == raw  # reading never modifies a store
    if result is not None:
        assert all(isinstance(r, dict) for r in result.values())


@QUICK
@given(st.data())
def test_generated_mutated_and_corrupted_answers(tmp_path_factory, data):
    tmp = tmp_path_factory.mktemp("answer")
    _answer_fuzz(data, tmp)
    assert len(list(tmp.iterdir())) == 1  # nothing written beside the input


@settings(QUICK, max_examples=25)
@given(st.data())
def test_mutated_and_corrupted_index_maps(tmp_path_factory, data):
    tmp = tmp_path_factory.mktemp("map")
    _index_map_fuzz(data, tmp)
    assert len(list(tmp.iterdir())) == 1


@settings(QUICK, max_examples=25)
@given(st.data())
def test_mutated_and_corrupted_sweep_stores(tmp_path_factory, data):
    tmp = tmp_path_factory.mktemp("store")
    _store_fuzz(data, tmp)
    assert len(list(tmp.iterdir())) == 1


@settings(QUICK, max_examples=12)
@given(answers())
def test_the_valid_answers_do_load(tmp_path_factory, generated):
    """Control for the answer fuzz: every unmutated generated answer loads, with the values written."""
    world, kind, layout, data = generated
    path = tmp_path_factory.mktemp("valid") / f"a{_SUFFIX[layout]}"
    path.write_bytes(data)
    answer = bounded(functools.partial(load_answer, kind=kind if layout in ("npy", "csv-dense") else None),
                     path, world)
    assert answer is not None and answer.kind == kind


def test_the_valid_maps_and_stores_do_load(tmp_path):
    from golemm_verify.core.worlds import ring_world

    world = ring_world(n_agents=1, ring_size=3, goals=((0,),))
    (tmp_path / "map.json").write_text(json.dumps({"format": "golemm-verify/index-map", "version": 1,
                                                   "actions": [2, 1, 0]}))
    assert bounded(load_index_map, tmp_path / "map.json", world) is not None
    (tmp_path / "s.jsonl").write_bytes(_store_bytes())
    assert len(bounded(read_store, tmp_path / "s.jsonl")) == 3


# ---------------------------------------------------------------------- issue 15: the hostile catalogue
def _npy(header: str, data: bytes = b"", version: int = 1) -> bytes:
    text = header.encode()
    width = 2 if version == 1 else 4
    text += b" " * (64 - (8 + width + len(text) + 1) % 64) + b"\n"
    return b"\x93NUMPY" + bytes([version, 0]) + len(text).to_bytes(width, "little") + text + data


def _npz(members: dict, method=zipfile.ZIP_DEFLATED) -> bytes:
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", method) as archive:
        for name, data in members.items():
            archive.writestr(name, data)
    return buffer.getvalue()


def _npy_of(arr) -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, arr)
    return buffer.getvalue()


def _bad_crc() -> bytes:
    data = bytearray(_npz({"q.npy": _npy_of(np.zeros((4, 3)))}, zipfile.ZIP_STORED))
    data[data.index(b"\x00" * 40) + 5] ^= 1  # a byte of the array's data: the stored CRC no longer matches
    return bytes(data)


HEADER = "{'descr': '<f8', 'fortran_order': False, 'shape': %s, }"
#: (file name, bytes or a callable(path) making it, words the error must contain).  The world: a ring of
#: 3 cells, 1 agent, goal 0 (S=4, G=1, A=3).
HOSTILE_ANSWERS = [
    ("huge-shape.npy", _npy(HEADER % "(268435456,)"), "does not say what it is"),
    ("huge-shape-q.npy", _npy(HEADER % "(268435456, 3)"), "a table of shape (268435456, 3) does not say"),
    ("negative-shape.npy", _npy(HEADER % "(-4, 3)"), "invalid shape (-4, 3)"),
    ("truncated.npy", _npy(HEADER % "(4, 3)", b"\x00" * 10), "is truncated or padded: 10 bytes of data for 96"),
    ("header-only.npy", _npy(HEADER % "(4, 3)"), "truncated or padded: 0 bytes"),
    ("100k-header.npy", b"\x93NUMPY\x02\x00" + (100_000).to_bytes(4, "little") + b" " * 100_000,
     "a header of 100,000 bytes, over the limit"),
    ("4GB-header.npy", b"\x93NUMPY\x02\x00" + (2**32 - 1).to_bytes(4, "little") + b"{",
     "a header of 4,294,967,295 bytes"),
    ("object.npy", _npy("{'descr': '|O', 'fortran_order': False, 'shape': (4, 3), }"), "needs pickle"),
    ("text.npy", _npy("{'descr': '<U100000', 'fortran_order': False, 'shape': (4, 3), }"), "has dtype <U100000"),
    ("sparse-8GiB.npy", lambda p: os.truncate(p, 8 * 2**30), "larger than the limit of 268,435,456 bytes"),
    ("sparse-5GiB.csv", lambda p: os.truncate(p, 5 * 2**30), "larger than the limit"),
    ("sparse-4GiB.json", lambda p: os.truncate(p, 4 * 2**30), "larger than the limit"),
    ("bomb.npz", _npz({"q.npy": _npy_of(np.zeros(2**25))}), "declares 268,435,584 bytes uncompressed"),
    ("padded.npz", _npz({"q.npy": _npy(HEADER % "(2, 3)") + b"\x00" * 2**20}), "declares 1,048,704 bytes"),
    ("wrong-shape.npz", _npz({"q.npy": _npy(HEADER % "(2, 3)") + b"\x00" * 48}), "has shape (2, 3), a 'q' answer"),
    ("huge-header-shape.npz", _npz({"q.npy": _npy(HEADER % "(4, 3000000)")}), "has shape (4, 3000000)"),
    ("bad-crc.npz", _bad_crc(), "Bad CRC-32"),
    ("not-npy.npz", _npz({"q.txt": b"hello"}), "not .npy arrays"),
    ("not-zip.npz", b"PK\x03\x04" + b"\x00" * 30, "is not a readable .npz archive"),
    ("exponent.csv", b"s,a,value\n0,0,1e999999999\n", "exponent 999999999, beyond the limit of 400"),
    ("tiny-exponent.csv", b"1e-99999999,0,0\n0,0,0\n0,0,0\n0,0,0\n", "exponent -99999999"),
    ("exponent.json", b'{"kind": "q", "values": [["1e999999999", 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0]]}',
     "exponent 999999999"),
    ("4301-digits.json", b'{"kind": "q", "values": [[' + b"7" * 4301 + b', 0, 0]]}', "an integer of 4301 digits"),
    ("5000-digits.csv", b"s,a,value\n" + b"7" * 5000 + b",0,1\n", "an integer of 5000 digits"),
    ("1e400-mixed.json", b'{"kind": "q", "values": [["1e400", 0.5, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0]]}',
     "too large for float64"),
    ("deep.json", b'{"kind": "q", "values": ' + b"[" * 200_000 + b"]" * 200_000 + b"}", "nested too deeply"),
    ("deep-label.csv", b's,a,value\n"' + b"[" * 40_000 + b"]" * 40_000 + b'",0,1\n', "nested too deeply"),
    ("label-17.csv", b's,a,value\n"' + b"[" * 18 + b"0" + b"]" * 18 + b'",0,1\n', "nested deeper than 16"),
    ("bom.csv", b"\xef\xbb\xbfs,a,value\n0,0,1\n", "has 1 of the 9 entries"),  # the BOM is read past
    ("duplicate-key.json", b'{"kind": "wvf", "kind": "q", "values": [[0, 0, 0]]}', "'kind' appears twice"),
    ("directory.npy", lambda p: p.mkdir(), "is a directory, not a regular file"),
    ("fifo.csv", lambda p: os.mkfifo(p), "is a FIFO (named pipe), not a regular file"),
    ("dev-zero.json", lambda p: p.symlink_to("/dev/zero"), "is a character device, not a regular file"),
    ("dangling.json", lambda p: p.symlink_to(p.with_name("nowhere")), "a dangling symbolic link"),
]
HOSTILE_MAPS = [
    ("map-dev-zero.json", lambda p: p.symlink_to("/dev/zero"), "is a character device"),
    ("map-fifo.json", lambda p: os.mkfifo(p), "is a FIFO"),
    ("map-duplicate.json", b'{"format": "golemm-verify/index-map", "version": 1, "actions": [0, 1, 2], '
                           b'"actions": [2, 1, 0]}', "'actions' appears twice"),
    ("map-deep.json", b'{"format": "golemm-verify/index-map", "version": 1, "actions": [' + b"[" * 30
     + b"]" * 30 + b", 1, 2]}", "nested deeper than 16"),
]
_STORE_HEADER = ('{"format":"golemm-verify/sweep","version":%s,"sweep_id":"demo","sweep_params":{"size":4},'
                 '"package":"golemm-verify","package_version":"0.1.0"}\n')
HOSTILE_STORES = [
    ("version-true.jsonl", (_STORE_HEADER % "true").encode(), "sweep store version true"),
    ("version-float.jsonl", (_STORE_HEADER % "1.0").encode(), "sweep store version 1.0"),
    ("duplicate-key.jsonl", (_STORE_HEADER % "1").encode() + b'{"id":"a","id":"b","params":{},"record":{}}\n',
     "repeats the key 'id'"),
    ("store-dev-zero.jsonl", lambda p: p.symlink_to("/dev/zero"), "is a character device"),
    ("store-fifo.jsonl", lambda p: os.mkfifo(p), "is a FIFO"),
    ("store-sparse.jsonl", lambda p: os.truncate(p, 2 * 2**30), "larger than the limit of 1,073,741,824"),
]


def _make(path: Path, make) -> None:
    if callable(make):
        if "sparse" in path.name:
            path.touch()
        make(path)
    else:
        path.write_bytes(make)


def _refused(load, path: Path, words: str, *args) -> str:
    """``load(path, *args)`` must raise a GolemmError containing ``words``, within the time and memory bounds."""
    tracemalloc.start()
    start = time.perf_counter()
    try:
        load(path, *args)
    except GolemmError as exc:
        message = str(exc)
    else:
        message = "(loaded)"
    finally:
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    elapsed = time.perf_counter() - start
    problems = []
    if words not in message:
        problems.append(f"message {message[:300]!r} lacks {words!r}")
    if elapsed > SECONDS:
        problems.append(f"took {elapsed:.1f} s")
    if peak > PEAK_BYTES:
        problems.append(f"traced {peak:,} bytes")
    return "; ".join(problems)


def _cli(argv) -> tuple[int, str]:
    from golemm_verify.cli import main

    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        status = main([str(a) for a in argv])
    return status, err.getvalue()


def _one_error_line(status: int, err: str, words: str) -> str:
    lines = err.strip().splitlines()
    if status == 2 and len(lines) == 1 and lines[0].startswith("error: ") and words in lines[0]:
        return ""
    return f"exit {status}, stderr {err[-400:]!r} (expected exit 2 and one 'error:' line with {words!r})"


def _hostile_outputs(tmp: Path) -> dict[str, str]:
    """Special files as outputs, a symlink written through, and a file-size limit while writing."""
    world = tmp / "w.json"
    out = {}
    status, err = _cli(["export", "ring", "--agents", 1, "--ring-size", 3, "--goals", 0, "--task-rewards", 5,
                        "--out", world])
    assert status == 0, err
    answer = tmp / "answer.json"
    answer.write_text(json.dumps({"kind": "q", "values": [[0, 0, 0]] * 4}))
    os.mkfifo(tmp / "out-fifo")
    (tmp / "out-dir").mkdir()
    (tmp / "out-dangling").symlink_to(tmp / "out-nowhere")
    for name, target, words in [("fifo", tmp / "out-fifo", "is a FIFO (named pipe)"),
                                ("directory", tmp / "out-dir", "is a directory"),
                                ("device", "/dev/full", "is a character device"),
                                ("dangling link", tmp / "out-dangling", "dangling symbolic link")]:
        out[f"compare --out {name}"] = _one_error_line(*_cli(["compare", world, answer, "--out", target,
                                                              "--overwrite"]), words)
        out[f"export --out {name}"] = _one_error_line(*_cli(["export", "ring", "--agents", 1, "--ring-size", 3,
                                                             "--goals", 0, "--out", target, "--overwrite"]), words)
        store_dir = tmp / f"store-{name.replace(' ', '-')}"
        store_dir.mkdir()
        (store_dir / "demo.jsonl").symlink_to(target)
        try:
            run_sweep(demo_jobs(2, size=4), seeded_record, store_dir / "demo.jsonl", sweep_id="demo",
                      sweep_params={"size": 4}, progress=False)
            out[f"store {name}"] = "a sweep ran into it"
        except GolemmError as exc:
            out[f"store {name}"] = "" if words in str(exc) else f"message {exc}"
    # a symlink is written through: the link stays, its target gets the report
    (tmp / "target.txt").write_text("old")
    (tmp / "link.txt").symlink_to(tmp / "target.txt")
    status, err = _cli(["compare", world, answer, "--out", tmp / "link.txt", "--overwrite"])
    ok = status == 1 and (tmp / "link.txt").is_symlink() and "verdict" in (tmp / "target.txt").read_text()
    out["compare --out symlink"] = "" if ok else f"exit {status}, {err!r}"
    # a file-size limit (as a full disk): one error line, and what was there before is intact
    store = tmp / "limited.jsonl"
    run_sweep(demo_jobs(2, size=4), seeded_record, store, sweep_id="demo", sweep_params={"size": 4},
              progress=False)
    before, world_before = store.read_bytes(), world.read_bytes()
    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    resource.setrlimit(resource.RLIMIT_FSIZE, (len(before) + 20, hard))
    try:
        try:
            run_sweep(demo_jobs(6, size=4), seeded_record, store, sweep_id="demo", sweep_params={"size": 4},
                      progress=False)
            out["store append over the file-size limit"] = "no error"
        except GolemmError as exc:
            out["store append over the file-size limit"] = "" if "cannot append a record" in str(exc) else str(exc)
        status, err = _cli(["compare", world, answer, "--out", tmp / "big-report.txt"])
        out["compare --out over the file-size limit"] = _one_error_line(status, err, "File too large")
        status, err = _cli(["export", "ring", "--agents", 1, "--ring-size", 4, "--goals", 0, "--task-rewards", 5,
                            "--out", world, "--overwrite"])
        out["export over the file-size limit"] = _one_error_line(status, err, "File too large")
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        kept = read_store(store)
    out["store intact after the limit"] = "" if store.read_bytes().startswith(before) and len(kept) >= 2 else "lost"
    out["world intact after the limit"] = "" if world.read_bytes() == world_before else "changed"
    out["no temporary file left"] = "" if not list(tmp.glob(".*.tmp")) else str(list(tmp.glob(".*.tmp")))
    return out


def hostile_catalogue(tmp: Path) -> dict[str, str]:
    """Every hostile input of issue 15 -> "" when it is refused as it should be, else what went wrong."""
    from golemm_verify.core.worlds import ring_world

    world = ring_world(n_agents=1, ring_size=3, goals=((0,),))
    results = {}
    for group, load, cases in (("answer", load_answer, HOSTILE_ANSWERS), ("map", load_index_map, HOSTILE_MAPS),
                               ("store", None, HOSTILE_STORES)):
        for name, make, words in cases:
            directory = tmp / group / name
            directory.mkdir(parents=True)
            path = directory / name
            _make(path, make)
            listing = sorted(p.name for p in directory.iterdir())
            if load is None:
                results[f"{group} {name}"] = _refused(read_store, path, words)
            else:
                results[f"{group} {name}"] = _refused(load, path, words, world)
            if sorted(p.name for p in directory.iterdir()) != listing:
                results[f"{group} {name}"] += " wrote a file"
    results.update(_hostile_outputs(tmp / "outputs"))
    return results


def _catalogue_in_child(tmp: Path) -> dict[str, str]:
    """Run :func:`hostile_catalogue` in a child process under a 1.5 GiB address-space limit and a timeout."""
    limit = int(1.5 * 2**30)
    code = (f"import importlib.util, json, sys; spec = importlib.util.spec_from_file_location('fuzz', {__file__!r}); "
            "m = importlib.util.module_from_spec(spec); spec.loader.exec_module(m); "
            f"print(json.dumps(m.hostile_catalogue(__import__('pathlib').Path({str(tmp)!r}))))")
    (tmp / "outputs").mkdir(parents=True)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=240,
                          preexec_fn=lambda: resource.setrlimit(resource.RLIMIT_AS, (limit, limit)))
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_every_hostile_input_of_issue_15_is_refused_by_name(tmp_path):
    results = _catalogue_in_child(tmp_path)
    failing = {name: problem for name, problem in results.items() if problem}
    assert failing == {}
    assert len(results) == len(HOSTILE_ANSWERS) + len(HOSTILE_MAPS) + len(HOSTILE_STORES) + 19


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
    from golemm_verify.core.world import Task
    from golemm_verify.core.worlds import ring_world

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
    pinned = Path(__file__).resolve().parents[1] / "golemm_verify" / "instances" / "pinned"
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
@pytest.mark.parametrize("fuzz", [_corrupted_solution, _mutated_case, _answer_fuzz, _index_map_fuzz, _store_fuzz])
def test_long_sweep_solution_and_case_files(fuzz, tmp_path):
    def run(data):
        fuzz(data, tmp_path)

    SLOW(given(st.data())(run))()
