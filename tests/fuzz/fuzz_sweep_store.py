"""Fuzz target ``sweep_store``: experiment sweep stores (JSON lines, ``files/sweep.py``; issue 25).

The input is the store.  It is read alone (``read_store``), then as the store of the demo sweep (its id
and parameters, which a foreign or changed header must fail), and, when it reads, resumed by
``run_sweep`` over one more demo job in this process (appending, which must keep every record read).
Property: a result or a ``GolemmError``.

    nice -n 10 python tests/fuzz/fuzz_sweep_store.py -max_total_time=600 tests/fuzz/corpus/sweep_store
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _fuzzkit as kit  # noqa: E402

TARGET = "sweep_store"
TARGETS = kit.DEFAULT_TARGETS
SWEEP_ID = "demo"
SWEEP_PARAMS = {"size": 4}


def TestOneInput(data: bytes) -> None:  # noqa: N802
    from golemm_verify.files._sweep_demo import demo_jobs, seeded_record
    from golemm_verify.files.sweep import read_store, run_sweep

    path = kit.input_file("store.jsonl", data)
    kit.result_or_refusal(read_store, path)
    records = kit.result_or_refusal(read_store, path, sweep_id=SWEEP_ID, sweep_params=SWEEP_PARAMS)
    if isinstance(records, kit.Refused):
        return
    jobs = demo_jobs(2, size=4)
    done = kit.result_or_refusal(run_sweep, jobs, seeded_record, path, sweep_id=SWEEP_ID,
                                 sweep_params=SWEEP_PARAMS, progress=False)
    if not isinstance(done, kit.Refused):
        after = read_store(path, sweep_id=SWEEP_ID, sweep_params=SWEEP_PARAMS)
        assert set(records) <= set(after), "resuming lost a record"


if __name__ == "__main__":
    kit.fuzz(TestOneInput, TARGETS)
