"""Fuzz target ``answers``: other implementations' answers (.npy, .npz, CSV, JSON; issue 25).

The input is the answer file itself; its format is sniffed from the content (``\\x93NUMPY`` .npy, ``PK``
.npz, ``{``/``[`` JSON, else CSV), so the seeds in ``corpus/answers/`` are plain files of their format.
Each input is read for :func:`_fuzzkit.ring`'s world without and with an index map
(:func:`_fuzzkit.ring_map`; a bare table whose shape two kinds share is read as each of them), and an
answer that loads is judged against the exact solution (:func:`golemm_verify.interfaces.compare.judge`).
An .npz is read again with its stored members' CRC-32 repaired (:func:`_fuzzkit.with_zip_crcs_repaired`).
Property: a result or a ``GolemmError``.

Instrumented: ``golemm_verify.files``, ``core.world``, ``core.arithmetic`` and ``interfaces.compare``
(function by function, :func:`_fuzzkit.instrument`; the numba kernels are never instrumented).

    nice -n 10 python tests/fuzz/fuzz_answers.py -max_total_time=600 tests/fuzz/corpus/answers
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _fuzzkit as kit  # noqa: E402

TARGET = "answers"
TARGETS = (*kit.DEFAULT_TARGETS, "golemm_verify.interfaces.compare")
#: The kinds whose tables share a shape (S,) or (S, G) with another kind: tried in turn when a bare table
#: is refused for not saying what it is.
AMBIGUOUS = ("v", "policy", "wvf_v", "wvf_policy")


def _read(data: bytes) -> None:
    from golemm_verify.files.answers import KINDS, Axes, load_answer
    from golemm_verify.interfaces.compare import Tolerance, judge

    world, task = kit.ring()
    path = kit.input_file("answer" + kit.sniff_suffix(data), data)
    for index_map in (None, kit.ring_map()):
        answer = kit.result_or_refusal(load_answer, path, world, index_map=index_map)
        answers = [answer]
        if isinstance(answer, kit.Refused) and "does not say what it is" in str(answer.error):
            answers = [kit.result_or_refusal(load_answer, path, world, kind=kind, index_map=index_map)
                       for kind in AMBIGUOUS]  # a bare table of such a shape needs --kind: each is tried
        for answer in answers:
            if isinstance(answer, kit.Refused):
                continue
            assert answer.kind in KINDS, answer.kind
            assert answer.values.shape == Axes(world).shape(answer.kind), (answer.kind, answer.values.shape)
            kit.result_or_refusal(judge, world, task, answer, tolerance=Tolerance())


def TestOneInput(data: bytes) -> None:  # noqa: N802 - the name atheris and libFuzzer use
    _read(data)
    repaired = kit.with_zip_crcs_repaired(data)  # an .npz whose stored members' CRCs no longer match
    if repaired is not None:
        _read(repaired)


if __name__ == "__main__":
    kit.fuzz(TestOneInput, TARGETS)
