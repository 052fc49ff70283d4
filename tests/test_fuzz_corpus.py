"""The fuzzers' committed seed corpus and every saved crash input, replayed through their properties (issue 25).

Each harness ``tests/fuzz/fuzz_<target>.py`` defines ``TestOneInput(data)``: a result or the documented
refusal, anything else a crash.  Here the same function runs on every file of ``tests/fuzz/corpus/<target>/``
and ``tests/fuzz/crashes/<target>/``, with plain pytest: atheris (the ``fuzz`` extra) is needed to fuzz,
not to replay.  docs/testing.md says how to fuzz a target and what each run found.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

FUZZ = Path(__file__).resolve().parent / "fuzz"
TARGETS = ("answers", "index_map", "world_file", "solution_file", "sweep_store", "cli_options")


def _harness(target: str):
    name = f"fuzz_{target}"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, FUZZ / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def _inputs():
    sys.path.insert(0, str(FUZZ))
    import _fuzzkit

    return [pytest.param(target, path, id=f"{target}/{path.parent.parent.name}/{path.name}")
            for target in TARGETS for path in _fuzzkit.corpus_files(target)]


INPUTS = _inputs()


def test_every_target_has_seeds_and_a_harness_that_does_not_need_atheris():
    assert {target for target, _ in (p.values for p in INPUTS)} == set(TARGETS)
    for target in TARGETS:
        harness = _harness(target)
        assert harness.TARGET == target and callable(harness.TestOneInput)
        assert "atheris" not in vars(harness)


def test_the_committed_corpus_stays_small():
    total = sum(p.stat().st_size for p in FUZZ.rglob("*") if p.is_file() and "corpus" in p.parts)
    assert total < 2 * 2**20, f"{total:,} bytes of seeds"


@pytest.mark.filterwarnings("ignore::UserWarning")
@pytest.mark.parametrize(("target", "path"), INPUTS)
def test_input_gives_a_result_or_the_documented_refusal(target, path):
    _harness(target).TestOneInput(path.read_bytes())
