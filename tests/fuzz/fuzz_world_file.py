"""Fuzz target ``world_file``: world files (golemm-verify/world JSON) and reproduction cases (issue 25).

The input is the file.  It is read as a world file; a world that loads must write back (``dumps_world``) to
a file that loads to the same document.  It is also read as a ``.case.json`` (``golemm-verify
reproduce``), its ``world_file`` pointing at a valid world file beside it.  Property: a result or a
``GolemmError``.

    nice -n 10 python tests/fuzz/fuzz_world_file.py -max_total_time=600 tests/fuzz/corpus/world_file
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _fuzzkit as kit  # noqa: E402

TARGET = "world_file"
TARGETS = (*kit.DEFAULT_TARGETS, "golemm_verify.cli.reproduce")


def _valid_world_file() -> Path:
    from golemm_verify.files.world_file import dumps_world, world_to_dict

    world, task = kit.ring()
    path = kit.workdir() / "fixed.world.json"
    if not path.exists():
        path.write_text(dumps_world(world_to_dict(world, (task,))))
    return path


def TestOneInput(data: bytes) -> None:  # noqa: N802
    from golemm_verify.cli.reproduce import load_case
    from golemm_verify.files.world_file import dumps_world, load_world, loads_world, world_to_dict

    path = kit.input_file("w.world.json", data)
    loaded = kit.result_or_refusal(load_world, path)
    if not isinstance(loaded, kit.Refused):
        world, tasks = loaded
        doc = world_to_dict(world, tuple(tasks))
        again = loads_world(dumps_world(doc))
        assert world_to_dict(again.world, tuple(again.tasks)) == doc
    _valid_world_file()
    kit.result_or_refusal(load_case, kit.input_file("c.case.json", data))


if __name__ == "__main__":
    kit.fuzz(TestOneInput, TARGETS)
