"""Write the seed corpus ``corpus/<target>/`` with the project's own writers (issue 25).

Small valid files of every format and a few near-valid ones (one field wrong), for the world of
:func:`_fuzzkit.ring`.  Run from the repository root; it rewrites only ``tests/fuzz/corpus/``::

    PYTHONPATH=. python tests/fuzz/make_corpus.py

The files are committed; what the fuzzers add while running goes to a scratch folder (docs/testing.md), so
that the committed corpus stays the small, readable one this script writes.
"""

from __future__ import annotations

import csv
import io
import json
import shutil
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _fuzzkit as kit  # noqa: E402


def _csv(header, rows) -> bytes:
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    if header:
        w.writerow(header)
    w.writerows(rows)
    return out.getvalue().encode()


def _npy(array) -> bytes:
    buf = io.BytesIO()
    np.save(buf, array)
    return buf.getvalue()


def _npz(compressed=False, **arrays) -> bytes:
    buf = io.BytesIO()
    (np.savez_compressed if compressed else np.savez)(buf, **arrays)
    return buf.getvalue()


def _stored(archive: bytes) -> bytes:
    """``archive`` (a zip) rewritten with every member stored uncompressed: mutations then reach the ``.npy``
    headers and data, which a deflate stream hides from a byte-level fuzzer."""
    import zipfile

    out = io.BytesIO()
    with zipfile.ZipFile(io.BytesIO(archive)) as src, zipfile.ZipFile(out, "w", zipfile.ZIP_STORED) as dst:
        for info in src.infolist():
            dst.writestr(zipfile.ZipInfo(info.filename, date_time=info.date_time), src.read(info))  # reproducible
    return out.getvalue()


def _label(x) -> str:
    from golemm_verify.files.world_format import encode_label

    return json.dumps(encode_label(x), separators=(",", ":"))


def _solution_bytes(solution) -> bytes:
    from golemm_verify.files.world_file import save_solution

    path = kit.workdir() / "seed-solution.npz"
    path.unlink(missing_ok=True)
    save_solution(path, solution)
    return path.read_bytes()


def answers(world, task) -> dict[str, bytes]:
    from golemm_verify.core.solve import solve_task, solve_wvf

    sol = solve_task(world, task)
    wvf = solve_wvf(world, task, -20)
    q, v = sol.q.astype(float), sol.v.astype(float)
    wq, wv = wvf.q.astype(float), wvf.v.astype(float)
    pi = np.argmax(q, axis=1)
    wpi = np.argmax(wq, axis=2)
    S, A, G = world.n_states, world.n_actions, world.n_joint_goals
    s_lab = [_label(world.state_label(s)) for s in range(S)]
    a_lab = [_label(world.action_label(a)) for a in range(A)]
    g_lab = [_label(world.joint_goal_label(g)) for g in range(G)]
    files = {
        "q.npy": _npy(q), "v.npy": _npy(v), "policy.npy": _npy(pi.astype(np.int64)), "wvf.npy": _npy(wq),
        "wvf_v.npy": _npy(wv), "wvf_policy.npy": _npy(wpi.astype(np.int64)),
        "q-int.npz": _npz(q=sol.q_raw.astype(np.int64) if sol.denominator == 1 else q),
        "wvf-compressed.npz": _npz(True, wvf=wq),
        "wvf_v-stored.npz": _npz(wvf_v=wv),
        "solution-wvf-exact.npz": _solution_bytes(wvf),
        "q-dense.csv": _csv(None, [[repr(float(x)) for x in row] for row in q]),
        "q-labels.csv": _csv(["s", "a", "value"], [[s_lab[s], a_lab[a], str(sol.q[s, a])]
                                                  for s in range(S) for a in range(A)]),
        "v-index.csv": _csv(["s", "value"], [[s, repr(float(v[s]))] for s in range(S)]),
        "policy-labels.csv": _csv(["s", "action"], [[s_lab[s], a_lab[pi[s]]] for s in range(S)]),
        "wvf-index.csv": _csv(["s", "g", "a", "value"], [[s, g, a, repr(float(wq[s, g, a]))] for s in range(S)
                                                         for g in range(G) for a in range(A)]),
        "wvf_policy-labels.csv": _csv(["s", "g", "action"], [[s_lab[s], g_lab[g], a_lab[wpi[s, g]]]
                                                        for s in range(S) for g in range(G)]),
        "q-dense.json": json.dumps({"format": "golemm-verify/answer", "version": 1, "kind": "q",
                                    "values": [[str(x) for x in row] for row in sol.q]}).encode(),
        "wvf_v-dense.json": json.dumps({"kind": "wvf_v", "values": wv.tolist()}).encode(),
        "v-entries.json": json.dumps({"kind": "v", "entries": [
            {"s": json.loads(s_lab[s]), "value": float(v[s])} for s in range(S)]}).encode(),
        "wvf_policy-entries.json": json.dumps({"kind": "wvf_policy", "entries": [
            {"s": s, "g": g, "action": int(wpi[s, g])} for s in range(S) for g in range(G)]}).encode(),
        # near-valid: issue 25's crash, a bad kind, a ragged table, a NaN, a pickle prefix
        "near-kind-list.json": b'{"kind":  [[0.0, 0.0]]}',
        "near-kind-unknown.json": b'{"kind": "qq", "values": []}',
        "near-ragged.json": json.dumps({"kind": "v", "values": [0] * (S - 1) + [[0]]}).encode(),
        "near-short.csv": _csv(None, [[repr(float(x)) for x in row] for row in q[:-1]]),
        "near-q-truncated.npy": _npy(q)[:-8],
    }
    return files


def index_maps(world) -> dict[str, bytes]:
    from golemm_verify.files.world_format import encode_label

    live = [s for s in range(world.n_states) if not world.all_terminated[s]]
    doc = kit.ring_map_doc()
    return {
        "actions-goals.json": json.dumps(doc).encode(),
        "states-labels.json": json.dumps({"format": "golemm-verify/index-map", "version": 1,
                                          "states": [encode_label(world.state_label(s)) for s in live[::-1]]}
                                         ).encode(),
        "states-indices.json": json.dumps({"format": "golemm-verify/index-map", "version": 1,
                                           "states": list(range(world.n_states)), "goals": [1]}).encode(),
        "near-duplicate.json": json.dumps({"format": "golemm-verify/index-map", "version": 1,
                                           "actions": [0] * world.n_actions}).encode(),
        "near-version.json": json.dumps({**doc, "version": 2}).encode(),
    }


def world_files(world, task) -> dict[str, bytes]:
    from golemm_verify.files.world_file import dumps_world, world_to_dict

    pinned = Path(__file__).resolve().parents[2] / "golemm_verify" / "instances" / "pinned"
    out = {"ring.world.json": dumps_world(world_to_dict(world, (task,))).encode()}
    for name in ("thm-5-main.world.json", "sec-3.3.2-homogeneity.world.json", "thm-3-individual.world.json"):
        out[name] = (pinned / name).read_bytes()
    case = json.loads((pinned / "thm-7-any-policy.case.json").read_text())
    case["world_file"] = "fixed.world.json"
    case["claim"] = "thm-5-main"
    case["policy"] = None
    out["fixed.case.json"] = json.dumps(case).encode()
    doc = json.loads(out["ring.world.json"])
    doc["version"] = 2
    out["near-version.world.json"] = json.dumps(doc).encode()
    return out


def solution_files(world, task) -> dict[str, bytes]:
    from golemm_verify.core.solve import solve_task, solve_wvf
    from golemm_verify.core.worlds import ring_world

    small = ring_world(n_agents=1, ring_size=3, goals=((0,),))
    from golemm_verify.core.world import Task

    small_task = Task.from_rewards(small, ((5,),), name="t")
    files = {
        "task-exact.npz": _solution_bytes(solve_task(world, task)),
        "wvf-float.npz": _solution_bytes(solve_wvf(small, small_task, -20, arithmetic="float")),
        "task-float-1agent.npz": _solution_bytes(solve_task(small, small_task, arithmetic="float")),
    }
    files["task-float-1agent-stored.npz"] = _stored(files["task-float-1agent.npz"])
    files["wvf-float-stored.npz"] = _stored(files["wvf-float.npz"])
    return files


def sweep_stores() -> dict[str, bytes]:
    from golemm_verify.files._sweep_demo import demo_jobs, seeded_record
    from golemm_verify.files.sweep import run_sweep

    path = kit.workdir() / "seed-store.jsonl"
    path.unlink(missing_ok=True)
    run_sweep(demo_jobs(2, size=4), seeded_record, path, sweep_id="demo", sweep_params={"size": 4},
              progress=False)
    store = path.read_bytes()
    header = store.split(b"\n", 1)[0] + b"\n"
    return {"demo-2-runs.jsonl": store, "demo-header-only.jsonl": header,
            "near-torn-last-line.jsonl": store[:-10], "near-other-sweep.jsonl": store.replace(b'"demo"', b'"demx"')}


#: Command lines of ``fuzz_cli_options`` (one argument a line), run in a folder holding ``w.json`` (the ring
#: world of issue 25 with its task) and the other fixtures of ``fuzz_cli_options.fixtures``.
CLI_LINES = {
    "compare-ring-issue-25.args": ["compare", "ring", "--agents", "2", "--ring-size", "3", "--goals", "0;1",
                                   "--task-rewards", "1;2", "k.json"],
    "compare-q.args": ["compare", "w.json", "q.npy", "--atol", "1e-6", "--format", "json"],
    "compare-wvf-map.args": ["compare", "w.json", "wvf.npy", "--kind", "wvf", "--map", "map.json",
                             "--penalty", "-7"],
    "compare-solution-out.args": ["compare", "w.json", "sol.npz", "--out", "report.txt", "--exact"],
    "compare-visits.args": ["compare", "w.json", "q.npy", "--visits", "visits.npy", "--rtol", "0"],
    "solve-ring.args": ["solve", "--world", "ring", "--agents", "2", "--ring-size", "3", "--goals", "0;1",
                        "--task-rewards", "1;2", "--state", "0,false;1,false"],
    "solve-file-out.args": ["solve", "--world-file", "w.json", "--out", "out.npz", "--arithmetic", "float"],
    "export-ring.args": ["export", "ring", "--agents", "1", "--ring-size", "4", "--goals", "0,2",
                         "--task-rewards", "1,-1", "--out", "e.json"],
    "export-named.args": ["export", "named:one-step", "--out", "n.json"],
    "learn-gol.args": ["learn", "--grid", "3x3", "--goals", "2", "--agents", "1", "--algorithm", "gol",
                       "--steps", "200", "--seed", "1", "--format", "json"],
    "learn-iql-file.args": ["learn", "w.json", "--algorithm", "iql", "--steps", "100", "--epsilon", "0.3"],
    "experiment-report-only.args": ["experiment", "fig3a", "--report-only", "--allow-missing", "--out-dir", "out"],
    "experiment-tiny.args": ["experiment", "fig3b", "--runs", "1", "--goal-counts", "2", "--grid", "3x3",
                             "--max-steps", "200", "--out-dir", "out", "--no-progress"],
    "check-one-claim.args": ["check", "thm-1-i", "--examples", "1", "--no-penalty-study", "--no-progress",
                             "--reports", "rep"],
    "check-unknown-claim.args": ["check", "no-such-claim"],
    "check-scope.args": ["check", "--exhaustive", "nope", "--no-progress"],
    "reproduce-unknown.args": ["reproduce", "missing.case.json"],
}


def cli_dictionary() -> bytes:
    """A libFuzzer dictionary for ``fuzz_cli_options``: every verb, option string and choice of the parser, and
    the claim ids, scope names and named instances, each as a whole argument line (``-dict=``)."""
    import argparse

    from golemm_verify.claims import scopes
    from golemm_verify.claims.registry import claim_ids
    from golemm_verify.cli import build_parser
    from golemm_verify.interfaces.export import named_instances

    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    tokens = set()
    for name, parser in sub.choices.items():
        tokens.add(name)
        for action in parser._actions:
            tokens.update(action.option_strings)
            tokens.update(str(c) for c in action.choices or ())
    tokens.update(claim_ids())
    tokens.update(scopes.SCOPES)
    tokens.update(f"named:{n}" for n in named_instances())
    tokens.update(("w.json", "q.npy", "wvf.npy", "sol.npz", "visits.npy", "map.json", "k.json", "out", "-1/2"))
    return "".join(f'"\\x0A{t}\\x0A"\n' for t in sorted(tokens) if '"' not in t and "\\" not in t).encode()


def main() -> None:
    world, task = kit.ring()
    targets = {
        "answers": answers(world, task),
        "index_map": index_maps(world),
        "world_file": world_files(world, task),
        "solution_file": solution_files(world, task),
        "sweep_store": sweep_stores(),
        "cli_options": {name: "\n".join(args).encode() + b"\n" for name, args in CLI_LINES.items()},
    }
    for target, files in targets.items():
        folder = kit.CORPUS / target
        shutil.rmtree(folder, ignore_errors=True)
        folder.mkdir(parents=True)
        for name, data in files.items():
            (folder / name).write_bytes(data)
        print(f"{target}: {len(files)} files, {sum(map(len, files.values())):,} bytes")
    (kit.HERE / "cli_options.dict").write_bytes(cli_dictionary())
    shutil.rmtree(kit.workdir(), ignore_errors=True)


if __name__ == "__main__":
    main()
