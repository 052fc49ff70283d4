"""Per-world CPU time of the finite-alphabet checks, before and after a change (a script, not a test).

Issue 23, point 7: ``scopes.exhaustive.check_items(SCOPE, i, i + 1, every claim)`` on named worlds, run by
two source trees side by side: ``--before REV`` (the commit's files, unpacked with ``git archive`` into a
temporary directory) and this checkout.  Each (tree, world) runs in a fresh Python subprocess that

1. warms up on the smallest scope's first world (imports, numba's cache, the lazily imported modules) and
   enumerates the world's scope: costs a run pays once, not per world;
2. times ``check_items`` on the world with :func:`time.process_time` (CPU seconds of the process);
3. prints the tallies it returned, which the parent compares between the trees (the records a store would
   hold: they must be identical).

A worker of the tree before may be stopped by ``--limit`` (CPU seconds, ``RLIMIT_CPU``; its row then says
so and gives a lower bound) or run out of ``--memory`` (GiB of address space, ``RLIMIT_AS``): a claim whose
check crashed is recorded as an error, as a scope run records it, and the row names it.

Usage::

    python benchmarks/bench_exhaustive.py --before 326531e
    python benchmarks/bench_exhaustive.py --before 326531e --worlds 2a-grid-2x2:0 3a-grid-3x1:0 --limit 600
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tarfile
import tempfile
from io import BytesIO
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
#: The worlds of the issue's table: the first canonical world of each scope.
WORLDS = ("2a-grid-2x2:0", "2a-grid-2x2:57", "3a-grid-3x1:0", "3a-grid-3x1:39", "3a-grid-2x2:0")
WARM_UP = "1a-L1-K1-A1"

WORKER = """
import json, sys, time
from golemm_verify.claims.registry import REGISTRY
from golemm_verify.claims.exhaustive import check_items  # the old paths: both trees answer them
from golemm_verify.scopes.catalogue import enumerate_scope
scope, index = sys.argv[1], int(sys.argv[2])
ids = [c.id for c in REGISTRY]
check_items({warm!r}, 0, 1, ids)
enumerate_scope(scope)
start = time.process_time()
tallies = check_items(scope, index, index + 1, ids)
print(json.dumps({{"cpu": time.process_time() - start, "tallies": tallies}}, sort_keys=True))
"""


def unpack(rev: str, into: Path) -> Path:
    """The package files of commit ``rev`` (``git archive``) under ``into``."""
    data = subprocess.run(["git", "-C", str(REPO), "archive", rev, "golemm_verify"], check=True,
                          capture_output=True).stdout
    with tarfile.open(fileobj=BytesIO(data)) as archive:
        archive.extractall(into, filter="data")
    return into


def _limits(cpu_seconds: int | None, memory_gib: float | None):
    def apply() -> None:
        os.nice(10)
        if cpu_seconds:
            resource.setrlimit(resource.RLIMIT_CPU, (cpu_seconds, cpu_seconds))
        if memory_gib:
            size = int(memory_gib * 2**30)
            resource.setrlimit(resource.RLIMIT_AS, (size, size))
    return apply


def measure(tree: Path, world: str, *, cpu_seconds: int | None = None, memory_gib: float | None = None) -> dict:
    """``{"cpu": seconds, "tallies": ...}`` of one world checked by the package under ``tree``, or
    ``{"cpu": seconds used, "stopped": why}`` when a limit stopped it."""
    scope, index = world.split(":")
    env = {**os.environ, "PYTHONPATH": str(tree)}
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime
    done = subprocess.run([sys.executable, "-c", WORKER.format(warm=WARM_UP), scope, index], env=env, cwd=tree,
                          capture_output=True, text=True, preexec_fn=_limits(cpu_seconds, memory_gib))
    used = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime - before
    if done.returncode != 0:
        last = (done.stderr.strip().splitlines() or [f"exit status {done.returncode}"])[-1]
        return {"cpu": used, "stopped": last if done.returncode > 0 else f"signal {-done.returncode}"}
    return json.loads(done.stdout.strip().splitlines()[-1])


def differences(before: dict, after: dict) -> str:
    """``yes`` when both trees recorded the same tallies, else the claims that differ (with a crash's message)."""
    if before["tallies"] == after["tallies"]:
        return "yes"
    out = []
    for claim_id in sorted(set(before["tallies"]) | set(after["tallies"])):
        old, new = before["tallies"].get(claim_id), after["tallies"].get(claim_id)
        if old != new:
            crash = [t["error"]["message"] for t in (old or {}).values() if t["error"]] or [""]
            out.append(f"`{claim_id}`" + (f" (before: {crash[0][:80]})" if crash[0] else ""))
    return "**no**: " + ", ".join(out)


def row(world: str, before: dict, after: dict) -> str:
    """One markdown row: CPU seconds before and after, their ratio, whether the tallies agree."""
    stopped = "stopped" in before
    old = f"> {before['cpu']:.1f} ({before['stopped']})" if stopped else f"{before['cpu']:.2f}"
    ratio = f"> {before['cpu'] / after['cpu']:.1f}" if stopped else f"{before['cpu'] / after['cpu']:.1f}"
    same = "-" if stopped else differences(before, after)
    return f"| `{world}` | {old} | {after['cpu']:.2f} | {ratio} | {same} |"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--before", required=True, help="commit whose package is the 'before' column")
    parser.add_argument("--worlds", nargs="+", default=list(WORLDS), metavar="SCOPE:INDEX")
    parser.add_argument("--limit", type=int, default=1800, help="CPU seconds allowed to a 'before' worker")
    parser.add_argument("--memory", type=float, default=4.0, help="GiB of address space of a 'before' worker")
    args = parser.parse_args(argv)
    print("| world | CPU s before | CPU s after | ratio | same tallies |\n|---|---|---|---|---|", flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        old_tree = unpack(args.before, Path(tmp))
        for world in args.worlds:
            after = measure(REPO, world)
            if "stopped" in after:
                raise SystemExit(f"{world}: this checkout's worker failed: {after['stopped']}")
            before = measure(old_tree, world, cpu_seconds=args.limit, memory_gib=args.memory)
            print(row(world, before, after), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
