"""Reports of a finite-alphabet scope run (issue 16): ``reports/exhaustive/<scope>.md``, its ``.json`` record and
the files of each first counterexample.

The readers of the stored records that the claims' own reports need (``SUMMARY.md``'s bounded-exhaustive
section, the theorem pages, ``reports/exhaustive/SUMMARY.md``) stay in :mod:`golemm_verify.claims.reports`,
which never imports this layer.
"""

from __future__ import annotations

import json
from pathlib import Path

from ..claims.base import HOLDS, VIOLATED
from ..claims.reports import (
    EXHAUSTIVE_FORMAT,
    WriteAction,
    _hypothesis_counterexample,
    _instance_lines,
    _instance_size,
    case_document,
    check_reports_directory,
    load_exhaustive_records,
    render_exhaustive_overview,
    with_exhaustive_section,
    write_file,
)
from ..claims.runner import ClaimResult, RunSettings
from ..files.world_file import dumps_world, world_to_dict
from .catalogue import item_label
from .exhaustive import counterexample, served_worlds


def _size_key(world) -> list[int]:
    """How small a counterexample is: agents, then joint states, then joint actions."""
    return [world.n_agents, world.n_states, world.n_actions]


def exhaustive_record(run, sizes: dict | None = None) -> dict:
    """The machine-readable summary of one scope run (``reports/exhaustive/<scope>.json``).

    ``sizes``: claim id -> (one line on its first counterexample, [agents, joint states, joint actions]).
    """
    e = run.enumeration
    claims = {}
    for o in run.outcomes:
        t = o.tallies["bound"]
        claims[o.claim.id] = {"verdict": o.verdict, "worlds": served_worlds(run.scope_name, o.claim),
                              "instances": t["instances"], "applicable": t["applicable"],
                              "violations": t["violations"],
                              "first": None if t["first"] is None else t["first"]["item"],
                              "counterexample": (sizes or {}).get(o.claim.id, (None, None))[0],
                              "counterexample_size": (sizes or {}).get(o.claim.id, (None, None))[1]}
    return {"format": EXHAUSTIVE_FORMAT, "version": 1, "scope": run.scope_name, "definition": e.definition,
            "raw": e.raw, "after_unpaid": e.after_unpaid, "canonical": e.canonical, "refused": e.refused,
            "worlds": e.accepted, "claims": claims}


def render_exhaustive(run, counterexamples: dict, reports_dir) -> str:
    """``reports/exhaustive/<scope>.md``: per claim, "holds on all N worlds" or the first counterexample.

    ``counterexamples``: claim id -> (context, verdict, case file name, world file name) of the first violation.
    """
    e = run.enumeration
    refused = ", ".join(f"{n} {reason}" for reason, n in e.refused.items()) or "none"
    out = [f"# Bounded-exhaustive check: scope `{run.scope_name}`", "",
           f"Scope: {e.definition}.", "",
           "| count | value |", "|---|---|",
           f"| raw instances (every table) | {e.raw:,} |",
           f"| after fixing rewards that are never paid | {e.after_unpaid:,} |",
           f"| canonical instances (one per isomorphism class) | {e.canonical:,} |",
           f"| refused before solving (break Section 2's assumptions) | {sum(e.refused.values()):,} ({refused}) |",
           f"| worlds checked (canonical and valid) | {e.accepted:,} |", "",
           "Reductions: " + "; ".join(e.reductions) + ".", "",
           "Every claim of the registry is checked on every world of the scope at the penalty of Definition 1's "
           "bound (the claims' assumption); claims on policies also with every deterministic joint world policy "
           "when there are at most 16, homogeneous claims only on homogeneous worlds of at least two agents, the "
           "different-ranges claim with M2's terminal rewards x1000 and R_min, R_max from M1 only. A second "
           "pass at penalty R_min (below the bound) shows where the bound is needed; it never changes a verdict. "
           "'holds on all N' is a proof for this scope (exact rational arithmetic), not beyond it.", "",
           f"Command: `golemm-verify check --exhaustive {run.scope_name}`", "",
           "| claim | recorded (random search) | exhaustive verdict | instances | first counterexample "
           "(canonical index) | at penalty R_min |", "|---|---|---|---|---|---|"]
    for o in run.outcomes:
        t = o.tallies["bound"]
        served = served_worlds(run.scope_name, o.claim)
        if o.verdict == HOLDS and served == e.accepted:
            verdict = f"holds on all {e.accepted} worlds ({t['instances']} instances)"
        elif o.verdict == HOLDS:
            verdict = (f"holds on all {served} worlds of its kind, of the {e.accepted} "
                       f"({t['instances']} instances)")
        elif o.verdict == VIOLATED:
            verdict = f"**violated** ({t['violations']} of {t['instances']} instances)"
        elif o.verdict == "error":
            verdict = f"**error** at index {t['error']['item']}: {t['error']['message']}"
        else:
            verdict = "not decided (no instance of its kind in this scope)"
        if o.disagrees:
            verdict += " (**recorded: holds**)"
        first = "-" if t["first"] is None else f"[{t['first']['item']}](#{o.claim.id})"
        low = o.tallies.get("r-min")
        low_text = "-" if low is None or not low["instances"] else (
            f"holds on all {low['instances']}" if not low["violations"]
            else f"fails on {low['violations']} of {low['instances']}")
        out.append(f"| `{o.claim.id}` | {o.claim.expected} | {verdict} | {t['instances']} | {first} | {low_text} |")
    for o in run.outcomes:
        if o.claim.id not in counterexamples:
            continue
        ctx, verdict, case_name, world_name = counterexamples[o.claim.id]
        first = o.tallies["bound"]["first"]
        out += ["", f"## {o.claim.id}", "",
                f"<a id=\"{o.claim.id}\"></a>First counterexample in canonical order: index {first['item']} "
                f"(`{item_label(run.scope_name, e.items[first['item']])}`"
                + (f", policy number {first['policy']} of the enumeration" if first["policy"] is not None else "")
                + ").", "",
                "- exhaustive (smallest in this scope's order): "
                f"{_instance_size(ctx.world, (ctx.task, ctx.other_task))}",
                f"- random search (Hypothesis, `reports/{o.claim.id}.md`): "
                f"{_hypothesis_counterexample(o.claim.id, reports_dir)}", ""]
        out += _instance_lines(ctx, verdict, o.claim.needs_penalty, detail_as_cell=True)
        out += ["", "Reproduce:", "", "```", f"golemm-verify reproduce {case_name}", "```", "",
                f"World and tasks: [`{Path(world_name).name}`]({run.scope_name}/{Path(world_name).name})."]
    return "\n".join(out) + "\n"


def write_exhaustive_reports(run, directory, reports_dir) -> list[WriteAction]:
    """``<directory>/<scope>.md``, ``<scope>.json`` and, per violated claim, ``<scope>/<claim>.{world,case}.json``."""
    directory = check_reports_directory(directory)
    directory.mkdir(parents=True, exist_ok=True)
    actions, found = [], {}
    for o in run.outcomes:
        first = o.tallies["bound"]["first"]
        if first is None:
            continue
        ctx, verdict = counterexample(run.scope_name, o.claim, first)
        sub = directory / run.scope_name
        sub.mkdir(exist_ok=True)
        world_name, case_name = f"{o.claim.id}.world.json", f"{o.claim.id}.case.json"
        world_doc = world_to_dict(ctx.world, (ctx.task, ctx.other_task))
        actions.append(write_file(sub / world_name, dumps_world(world_doc).encode(), directory))
        result = ClaimResult(o.claim, RunSettings(), counterexample=ctx, counterexample_verdict=verdict)
        case = json.dumps(case_document(result, world_name), indent=1, sort_keys=True) + "\n"
        actions.append(write_file(sub / case_name, case.encode(), directory))
        found[o.claim.id] = (ctx, verdict, str(sub / case_name), world_name)
    text = render_exhaustive(run, found, reports_dir)
    actions.append(write_file(directory / f"{run.scope_name}.md", text.encode(), directory))
    sizes = {c: (_instance_size(ctx.world, (ctx.task, ctx.other_task)), _size_key(ctx.world))
             for c, (ctx, *_) in found.items()}
    record = json.dumps(exhaustive_record(run, sizes), indent=1, sort_keys=True) + "\n"
    actions.append(write_file(directory / f"{run.scope_name}.json", record.encode(), directory))
    records = load_exhaustive_records(directory)
    overview = render_exhaustive_overview(records, reports_dir)
    actions.append(write_file(directory / "SUMMARY.md", overview.encode(), directory))
    summary = Path(reports_dir) / "SUMMARY.md"
    if summary.is_file():
        text = with_exhaustive_section(summary.read_text(encoding="utf-8"), records)
        actions.append(write_file(summary, text.encode(), Path(reports_dir)))
    return actions
