"""Fuzz target ``index_map``: index-map files (their order of states, goals, actions; issue 25).

The input is the map (JSON).  A map that loads must be a permutation of what it names, and reorders a
fixed valid answer (a ``wvf`` table written in their order) without error.  Property: a result or a
``GolemmError``.

    nice -n 10 python tests/fuzz/fuzz_index_map.py -max_total_time=600 tests/fuzz/corpus/index_map
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _fuzzkit as kit  # noqa: E402

TARGET = "index_map"
TARGETS = kit.DEFAULT_TARGETS


def TestOneInput(data: bytes) -> None:  # noqa: N802
    import numpy as np

    from golemm_verify.files.answers import goal_subset, load_answer, load_index_map

    world, _ = kit.ring()
    index_map = kit.result_or_refusal(load_index_map, kit.input_file("map.json", data), world)
    if isinstance(index_map, kit.Refused):
        return
    for axis, size in (("states", world.n_states), ("goals", world.n_joint_goals), ("actions", world.n_actions)):
        ours = getattr(index_map, axis)
        if ours is not None:
            assert len(set(ours.tolist())) == len(ours) and all(0 <= k < size for k in ours.tolist()), (axis, ours)
    goal_subset(index_map, world.n_joint_goals)
    shape = (index_map.their_size("s", world.n_states), index_map.their_size("g", world.n_joint_goals),
             index_map.their_size("a", world.n_actions))
    table = kit.input_file("theirs.npy", b"")
    np.save(table, np.zeros(shape))
    kit.result_or_refusal(load_answer, table, world, kind="wvf", index_map=index_map)


if __name__ == "__main__":
    kit.fuzz(TestOneInput, TARGETS)
