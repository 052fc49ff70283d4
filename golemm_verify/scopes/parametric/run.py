"""``check --parametric SCOPE``: every claim decided for every real reward on every canonical dynamics of a
scope, as a resumable sweep (one job per dynamics, :mod:`golemm_verify.files.sweep`'s store), and its reports.

A job's record holds, per claim, the verdict, the violated location and rational witness, and the failure
regions (z3 formulas over the parameters, printed) with whether they cover the whole failure set.  For the
claims that read the penalty and hold at Definition 1's bound, a second decision takes the penalty as a free
symbol ``p``: its failure regions over ``(rewards, p)`` give the weakest penalty as an exact function of the
rewards, beside the bound.  Reports are written from the store alone, so they regenerate byte for byte.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from fractions import Fraction
from pathlib import Path

from ...claims import get_claim
from ...claims.registry import REGISTRY
from .decide import HOLDS, bounds_from, context_at, decide, formula_tree, render_formula
from .model import ParametricError, dynamics, dynamics_label, enumerate_dynamics
from .plot import draw
from .report import render_scope, render_summary, scope_verdicts

METHOD = "parametric-z3-v1"
#: Failure regions computed per violated claim and dynamics (the first ones found; "complete" says if more).
REGIONS = 6
#: Claims whose penalty is also taken as a symbol (they need Definition 1's bound).
PENALTY_SYMBOL_CLAIMS = ("thm-5-proof", "thm-5-proof-separation-weak", "lem-7-proof-separation", "thm-1-ii",
                         "thm-1-v", "lem-1", "thm-3", "thm-4")
DIRECTORY = "parametric"


def _serves(claim, world) -> bool:
    if claim.instance_kind in ("homogeneous", "homogeneous-policy"):
        return world.n_agents >= 2 and world.homogeneous
    return True


def decide_dynamics(scope_name: str, key, claim_ids: Sequence[str], *, regions: int = REGIONS) -> dict:
    """The record of one dynamics: per claim its decision (JSON-ready)."""
    from .encoding import z3_module

    z3 = z3_module()
    dyn = dynamics(scope_name, key)
    out: dict = {"dynamics": dyn.label, "parameters": list(dyn.names), "assumptions": _assumption_tree(z3, dyn),
                 "claims": {}}
    for claim_id in claim_ids:
        claim = get_claim(claim_id)
        if not _serves(claim, dyn.tag_world):
            out["claims"][claim_id] = {"verdict": "not decided", "note": "needs two or more homogeneous agents"}
            continue
        try:
            entry = _entry(z3, decide(dyn, claim_id, regions=regions))
            if (claim_id in PENALTY_SYMBOL_CLAIMS and entry["verdict"] == HOLDS):
                entry["penalty_symbol"] = _entry(z3, decide(dyn, claim_id, penalty_mode="symbol", regions=regions))
        except Exception as exc:  # reported with its place, never hidden
            entry = {"verdict": "error", "note": f"{type(exc).__name__}: {exc}"}
        out["claims"][claim_id] = entry
    return out


def _entry(z3, d) -> dict:
    entry = {"verdict": d.verdict, "locations": d.locations, "note": d.note}
    if d.witness is not None:
        entry["witness"] = {k: str(v) for k, v in d.witness.items()}
        entry["where"] = d.where
        entry["regions"] = [render_formula(z3, r) for r in d.regions]
        entry["region_trees"] = [formula_tree(z3, r) for r in d.regions]
        entry["complete"] = d.complete
    return entry


def _assumption_tree(z3, dyn) -> dict:
    """Section 2's assumptions of the dynamics over its parameters (the potentials eliminated), as a tree."""
    from .decide import eliminate
    from .encoding import Encoding

    enc = Encoding(dyn)
    body = z3.And(*enc.assumptions) if enc.assumptions else z3.BoolVal(True)
    return formula_tree(z3, eliminate(z3, body, list(enc.theta.values())))


def jobs(scope_name: str, claim_ids: Sequence[str]):
    from ...files.sweep import Job

    keys = enumerate_dynamics(scope_name).keys
    return [Job(f"parametric/{scope_name}/dynamics={k:04d}", {"scope": scope_name, "key": _jsonable(key),
                                                              "claims": list(claim_ids)})
            for k, key in enumerate(keys)]


def _jsonable(key):
    return json.loads(json.dumps(key))


def _key(value):
    """A job's key back as the model's tuple."""
    if value and isinstance(value[0], str):
        board, goals = value
        return (board, tuple(tuple(g) for g in goals))
    return tuple(value)


def run_job(job) -> dict:
    p = job.params
    return decide_dynamics(p["scope"], _key(p["key"]), p["claims"])


def default_claims() -> list[str]:
    return [c.id for c in REGISTRY]


def run_parametric(scope_name: str, store, *, processes: int = 1, scheduler: str | None = None,
                   progress: bool = False) -> dict[str, dict]:
    """Decide every claim on every canonical dynamics of the scope, resumably; the records by job id."""
    from ...files.sweep import run_sweep

    ids = default_claims()
    enumeration = enumerate_dynamics(scope_name)
    params = {"method": METHOD, "scope": scope_name, "dynamics": len(enumeration.keys), "claims": ids,
              "regions": REGIONS, "penalty_symbol": list(PENALTY_SYMBOL_CLAIMS)}
    return run_sweep(jobs(scope_name, ids), run_job, store, sweep_id=f"parametric-{scope_name}",
                     sweep_params=params, processes=processes, scheduler=scheduler, progress=progress)


def witness_context(scope_name: str, record: dict, claim_id: str):
    """The ordinary context at a record's witness (for the case and world files)."""
    entry = record["claims"][claim_id]
    dyn = dynamics(scope_name, _record_key(scope_name, record))
    point = {k: Fraction(v) for k, v in entry["witness"].items()}
    return context_at(dyn, point, "bound", bounds_from(claim_id))


def _record_key(scope_name: str, record: dict):
    for key in enumerate_dynamics(scope_name).keys:
        if dynamics_label(key) == record["dynamics"]:
            return key
    raise ParametricError(f"no dynamics {record['dynamics']} in scope {scope_name}")


def ordered_records(scope_name: str, records: dict[str, dict]) -> list[dict]:
    """The records in canonical order of their dynamics (job ids sort so)."""
    return [records[k] for k in sorted(records)]


def write_reports(scope_name: str, records: dict[str, dict], reports_dir) -> list:
    """``reports/parametric/SCOPE.md``, case and world files of each violated claim's first witness, and
    ``reports/parametric/SUMMARY.md`` over every scope with a store."""
    from ...claims.reports import ClaimResult, case_document, check_reports_directory, write_file
    from ...claims.runner import RunSettings
    from ...files.world_file import dumps_world, world_to_dict

    directory = check_reports_directory(Path(reports_dir) / DIRECTORY)
    directory.mkdir(parents=True, exist_ok=True)
    ordered = ordered_records(scope_name, records)
    verdicts = scope_verdicts(ordered)
    actions, cases, pictures = [], {}, {}
    for claim_id, acc in verdicts.items():
        if acc["first"] is None:
            continue
        record = ordered[acc["first"]]
        ctx = witness_context(scope_name, record, claim_id)
        claim = get_claim(claim_id)
        verdict = claim.check(ctx)
        if verdict.holds:
            raise ParametricError(f"{claim_id}: the stored witness of {scope_name} does not replay")
        sub = directory / scope_name
        sub.mkdir(exist_ok=True)
        world_name, case_name = f"{claim_id}.world.json", f"{claim_id}.case.json"
        world_doc = world_to_dict(ctx.world, (ctx.task, ctx.other_task))
        actions.append(write_file(sub / world_name, dumps_world(world_doc).encode(), directory))
        result = ClaimResult(claim, RunSettings(), counterexample=ctx, counterexample_verdict=verdict)
        case = json.dumps(case_document(result, world_name), indent=1, sort_keys=True) + "\n"
        actions.append(write_file(sub / case_name, case.encode(), directory))
        cases[claim_id] = str(Path(Path(reports_dir).name) / DIRECTORY / scope_name / case_name)  # from its parent
        picture = draw(claim_id, record, record["claims"][claim_id], sub / f"{claim_id}.png")
        if picture is not None:
            pictures[claim_id] = f"{scope_name}/{claim_id}.png"
    exhaustive = _exhaustive_verdicts(Path(reports_dir), scope_name)
    text = render_scope(scope_name, enumerate_dynamics(scope_name), ordered, verdicts, cases, exhaustive, pictures)
    actions.append(write_file(directory / f"{scope_name}.md", text.encode(), directory))
    record = json.dumps(scope_record(scope_name, ordered, verdicts), indent=1, sort_keys=True) + "\n"
    actions.append(write_file(directory / f"{scope_name}.json", record.encode(), directory))
    summary = render_summary(load_all(directory), Path(reports_dir))
    actions.append(write_file(directory / "SUMMARY.md", summary.encode(), directory))
    return actions


PARAMETRIC_FORMAT = "golemm-verify/parametric"


def scope_record(scope_name: str, ordered: list[dict], verdicts: dict) -> dict:
    """``reports/parametric/<scope>.json``: per claim its verdict over the dynamics decided (read by the theorem
    pages, :func:`golemm_verify.claims.reports.load_parametric_records`)."""
    total = len(enumerate_dynamics(scope_name).keys)
    return {"format": PARAMETRIC_FORMAT, "version": 1, "scope": scope_name, "dynamics": total,
            "decided": len(ordered),
            "claims": {c: {"verdict": acc["verdict"], "holds": acc["holds"], "violated": acc["violated"]}
                       for c, acc in verdicts.items()}}


def _exhaustive_verdicts(reports_dir: Path, scope_name: str) -> dict[str, str] | None:
    path = reports_dir / "exhaustive" / f"{scope_name}.json"
    if not path.is_file():
        return None
    doc = json.loads(path.read_text(encoding="utf-8"))
    return {c: e["verdict"] for c, e in doc["claims"].items()}


def load_all(directory: Path) -> dict[str, list[dict]]:
    """Every scope's records from its store in ``directory``."""
    from ...files.sweep import read_store

    out = {}
    for store in sorted(directory.glob("*.store.jsonl")):
        scope = store.name.removesuffix(".store.jsonl")
        records = read_store(store)
        out[scope] = ordered_records(scope, records)
    return out
