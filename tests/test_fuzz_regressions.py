"""Every crash the fuzzers found (issue 25), as a named test of its exact reproduction.

Each input here crashed a reader (a traceback, ``internal error``, exit status 70) before its fix; now it is
refused with a named error (:class:`~golemm_verify.core.errors.GolemmError`; on the command line one
``error:`` line and exit status 2).  The inputs the fuzzers saved are replayed too, by
``tests/test_fuzz_corpus.py`` (``tests/fuzz/crashes/<target>/``).
"""

from __future__ import annotations

import re
import struct

import pytest

from golemm_verify.cli import main
from golemm_verify.core.errors import WorldFileError
from golemm_verify.core.worlds import ring_world
from golemm_verify.files.answers import AnswerFileError, load_answer
from golemm_verify.files.world_file import load_solution, load_world

RING = ["ring", "--agents", "2", "--ring-size", "3", "--goals", "0;1", "--task-rewards", "1;2"]


def _one_error_line(err: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert "Traceback" not in err and "internal error" not in err
    return lines[0]


# ---------------------------------------------------------------------- answers: a JSON kind that is not a string
@pytest.mark.parametrize("kind", ["[[0.0, 0.0]]", "{}", '{"q": 1}', "[]"])
def test_answer_json_whose_kind_is_a_list_or_object_is_refused_not_a_type_error(tmp_path, capsys, kind):
    """Issue 25's first crash: ``{"kind":  [[0.0, 0.0]]}`` reached ``doc_kind not in KINDS`` (a dict) and
    raised ``TypeError: unhashable type: 'list'`` (exit 70)."""
    path = tmp_path / "k.json"
    path.write_text(f'{{"kind":  {kind}}}')
    world = ring_world(n_agents=2, ring_size=3, goals=((0,), (1,)))
    with pytest.raises(AnswerFileError, match="kind: .* is not one of q, v, policy"):
        load_answer(path, world)
    capsys.readouterr()
    assert main(["compare", *RING, str(path)]) == 2
    assert "is not one of q, v, policy" in _one_error_line(capsys.readouterr().err)


# ---------------------------------------------------------------------- archives a zip reader cannot read
def _patch_zip(data: bytes, *, flags: int = 0, method: int | None = None, version: int | None = None) -> bytes:
    """``data`` (a zip archive) with ``flags`` set, and the compression method or the version needed to
    extract replaced, in every local header and every central-directory entry."""
    out = bytearray(data)
    for signature, at_version in ((b"PK\x03\x04", 4), (b"PK\x01\x02", 6)):
        i = out.find(signature)
        while i >= 0:
            at = i + at_version  # version needed, flags, compression method: three little-endian shorts
            needed, bits, compression = struct.unpack_from("<HHH", out, at)
            struct.pack_into("<HHH", out, at, needed if version is None else version, bits | flags,
                             compression if method is None else method)
            i = out.find(signature, i + 4)
    return bytes(out)


#: Issue 25's four classes plus the zip version: (id, patch, what the refusal names).
UNREADABLE = [
    ("strong-encryption", {"flags": 0x40}, "strong encryption (flag bit 6)"),
    ("compressed-patched-data", {"flags": 0x20}, "compressed patched data (flag bit 5)"),
    ("encrypted", {"flags": 0x01}, "is encrypted (flag bit 0)"),
    ("compression-method-99", {"method": 99}, "compression method 99"),
    ("zip-version-13.5", {"version": 135}, "zip file version 13.5"),
]


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    """A world file and its solution archive, written by ``golemm-verify export`` and ``solve --out``."""
    folder = tmp_path_factory.mktemp("solved")
    assert main(["export", *RING, "--out", str(folder / "w.json")]) == 0
    assert main(["solve", "--world-file", str(folder / "w.json"), "--out", str(folder / "sol.npz")]) == 0
    return folder


def test_issue_25_reproduction_strong_encryption_flag_in_a_solution_archive(solved, tmp_path, capsys):
    """The issue's command by hand: bit 0x40 set in the first local header and in every central-directory
    entry of a real solution archive; ``compare`` raised ``NotImplementedError`` from zipfile (exit 70)."""
    d = bytearray((solved / "sol.npz").read_bytes())
    d[6] |= 0x40
    i = d.find(b"PK\x01\x02")
    while i >= 0:
        d[i + 8] |= 0x40
        i = d.find(b"PK\x01\x02", i + 4)
    bad = tmp_path / "bad.npz"
    bad.write_bytes(bytes(d))
    capsys.readouterr()
    assert main(["compare", str(solved / "w.json"), str(bad)]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert "bad.npz: is not a readable .npz archive: member 'format.npy' uses strong encryption (flag bit 6)" \
        in line
    with pytest.raises(WorldFileError, match=r"uses strong encryption \(flag bit 6\)"):
        load_solution(bad)


@pytest.mark.parametrize(("name", "patch", "message"), UNREADABLE, ids=[u[0] for u in UNREADABLE])
def test_unreadable_solution_archive_is_refused_by_both_readers_and_compare(solved, tmp_path, capsys, name, patch,
                                                                            message):
    """Each class crashed the solution reader (``load_solution``), the answer reader (an .npz answer that is a
    solution archive) and ``compare`` with ``NotImplementedError`` or ``RuntimeError``; all now go through
    ``files.atomic.open_zip``, which refuses the archive naming the member and the problem."""
    bad = tmp_path / f"{name}.npz"
    bad.write_bytes(_patch_zip((solved / "sol.npz").read_bytes(), **patch))
    with pytest.raises(WorldFileError, match=f"is not a .npz solution file: .*{re.escape(message)}"):
        load_solution(bad)
    world, _tasks = load_world(solved / "w.json")
    with pytest.raises(AnswerFileError, match=f"is not a readable .npz archive: .*{re.escape(message)}"):
        load_answer(bad, world)
    capsys.readouterr()
    assert main(["compare", str(solved / "w.json"), str(bad)]) == 2
    assert message in _one_error_line(capsys.readouterr().err)


@pytest.mark.parametrize(("name", "patch", "message"), UNREADABLE, ids=[u[0] for u in UNREADABLE])
def test_unreadable_single_array_answer_archive_is_refused(tmp_path, name, patch, message):
    """The same flags on a plain .npz of one array (refused before the fix too, now by the same function)."""
    import numpy as np

    world = ring_world(n_agents=2, ring_size=3, goals=((0,), (1,)))
    good = tmp_path / "good.npz"
    np.savez_compressed(good, v=np.zeros(world.n_states))
    assert load_answer(good, world).kind == "v"
    bad = tmp_path / f"{name}.npz"
    bad.write_bytes(_patch_zip(good.read_bytes(), **patch))
    with pytest.raises(AnswerFileError, match=re.escape(message)):
        load_answer(bad, world)


# ---------------------------------------------------------------------- found by fuzz_answers
def test_policy_csv_with_an_action_index_beyond_int64_is_refused_not_an_overflow_error(tmp_path, capsys):
    """fuzz_answers, 200 s in: a dense policy CSV whose cell is 99999999999999999999 reached
    ``np.array(..., dtype=np.int64)`` in ``_policy_cells`` and raised ``OverflowError`` (the JSON reader
    already refused it); saved as ``tests/fuzz/crashes/answers/policy-csv-index-beyond-int64.csv``."""
    world = ring_world(n_agents=2, ring_size=3, goals=((0, 2), (1,)))
    path = tmp_path / "pi.csv"
    path.write_text("\n".join(["0"] * (world.n_states - 1) + ["99999999999999999999"]) + "\n")
    with pytest.raises(AnswerFileError, match="table: joint action '99999999999999999999' is outside the world's "
                                              "joint actions"):
        load_answer(path, world, kind="policy")
    assert main(["export", "ring", "--agents", "2", "--ring-size", "3", "--goals", "0,2;1", "--task-rewards",
                 "1,2;3", "--out", str(tmp_path / "w.json")]) == 0
    capsys.readouterr()
    assert main(["compare", str(tmp_path / "w.json"), str(path), "--kind", "policy"]) == 2
    assert "outside the world's joint actions" in _one_error_line(capsys.readouterr().err)
