"""Fuzz target ``solution_file``: solution archives (``golemm-verify solve --out``, .npz; issue 25).

The input is the archive.  It is read by the solution reader (``load_solution``); one that loads must give
a solution whose tables have the embedded world's shapes.  It is also read as an answer to
:func:`_fuzzkit.ring`'s world (the answer reader hands a solution archive to the same reader).  Property: a
result or a ``GolemmError``.  The input is read again with the CRC-32 of its stored members repaired
(:func:`_fuzzkit.with_zip_crcs_repaired`), so that a mutated byte inside a member reaches the readers behind
the CRC check.  Seeds: ``corpus/solution_file/`` (task and WVF solutions, exact and float).

    nice -n 10 python tests/fuzz/fuzz_solution_file.py -max_total_time=600 tests/fuzz/corpus/solution_file
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _fuzzkit as kit  # noqa: E402

TARGET = "solution_file"
TARGETS = kit.DEFAULT_TARGETS


def _read(data: bytes) -> None:
    from golemm_verify.files.answers import load_answer
    from golemm_verify.files.world_file import load_solution

    path = kit.input_file("sol.npz", data)
    sol = kit.result_or_refusal(load_solution, path)
    if not isinstance(sol, kit.Refused):
        world = sol.world
        expected = (world.n_states, world.n_actions) if sol.kind == "task" else \
            (world.n_states, world.n_joint_goals, world.n_actions)
        assert sol.q.shape == expected and sol.v.shape == expected[:-1]
    kit.result_or_refusal(load_answer, path, kit.ring()[0])


def TestOneInput(data: bytes) -> None:  # noqa: N802
    _read(data)
    repaired = kit.with_zip_crcs_repaired(data)
    if repaired is not None:
        _read(repaired)

if __name__ == "__main__":
    kit.fuzz(TestOneInput, TARGETS)
