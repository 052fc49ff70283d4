"""A toy experiment for testing :mod:`golemm_verify.files.sweep` (importable by spawned and dask workers).

:func:`seeded_record` is a module-level ``run_job``: a seeded numpy computation, deterministic in
``job.params``.  If ``job.params["marker_dir"]`` names a directory, every call leaves one marker
file there (so tests count how often each run was computed); a file ``interrupt-at-<run>`` in it
makes the call for that run raise KeyboardInterrupt instead (a planted interruption that does not
change the job's params), a file ``die-at-<run>`` makes the process running it exit at once, and
while a file ``hold-<run>`` exists the call for that run waits (a long run in progress).
:func:`unseeded_record` is its planted-bug twin: it ignores the seed, so two sweeps of it disagree.

>>> job = demo_jobs(1, size=4)[0]
>>> job.id, job.params
('demo/run=0', {'run': 0, 'seed': 1000, 'size': 4})
>>> seeded_record(job) == seeded_record(job)
True
"""

from __future__ import annotations

import os
import time
import uuid
from pathlib import Path

import numpy as np

from .sweep import Job


def demo_jobs(n_runs: int, *, size: int = 16, marker_dir=None) -> list[Job]:
    """``n_runs`` jobs ``demo/run=<k>`` with seed ``1000 + k``."""
    jobs = []
    for run in range(n_runs):
        params = {"run": run, "seed": 1000 + run, "size": size}
        if marker_dir is not None:
            params["marker_dir"] = str(marker_dir)
        jobs.append(Job(f"demo/run={run}", params))
    return jobs


def _sample_statistics(sample: np.ndarray, run: int) -> dict:
    return {"run": run, "mean": float(sample.mean()), "max": float(sample.max()), "argmax": int(sample.argmax())}


def seeded_record(job: Job) -> dict:
    """Statistics of ``size`` standard normal draws from ``default_rng(seed)``."""
    params = job.params
    marker_dir = params.get("marker_dir")
    if marker_dir is not None:
        if (Path(marker_dir) / f"interrupt-at-{params['run']}").exists():
            raise KeyboardInterrupt(f"planted interruption at run {params['run']}")
        if (Path(marker_dir) / f"die-at-{params['run']}").exists():
            os._exit(3)  # a worker process that dies (killed, out of memory); never use in-process
        (Path(marker_dir) / f"run={params['run']}.{os.getpid()}.{uuid.uuid4().hex[:8]}").touch()
        hold, deadline = Path(marker_dir) / f"hold-{params['run']}", time.monotonic() + 60
        while hold.exists() and time.monotonic() < deadline:
            time.sleep(0.01)
    sample = np.random.default_rng(params["seed"]).standard_normal(params["size"])
    return _sample_statistics(sample, params["run"])


def unseeded_record(job: Job) -> dict:
    """Planted bug: like :func:`seeded_record` but drawn from fresh OS entropy, ignoring the seed."""
    sample = np.random.default_rng().standard_normal(job.params["size"])
    return _sample_statistics(sample, job.params["run"])


def calls_per_run(marker_dir) -> dict[int, int]:
    """How many times :func:`seeded_record` computed each run (from its marker files)."""
    counts: dict[int, int] = {}
    for marker in Path(marker_dir).glob("run=*"):
        run = int(marker.name.split(".")[0].removeprefix("run="))
        counts[run] = counts.get(run, 0) + 1
    return counts
