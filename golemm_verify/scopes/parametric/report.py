"""Markdown reports of the parametric mode: one per scope and a summary over every scope with a store."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from ...claims import get_claim
from ...claims.registry import REGISTRY
from .decide import HOLDS, VIOLATED
from .formulas import FORMULAS, NOT_ENCODED, REWARD_FREE


def _cell(text) -> str:
    return str(text).replace("|", "\\|")


def _scope_sentence(acc: dict, n: int) -> str:
    if acc["verdict"] == HOLDS:
        return f"holds for every reward on all {n} dynamics"
    if acc["verdict"] == VIOLATED:
        return f"violated on {acc['violated']} of {n} dynamics"
    return acc["verdict"]


def agreement(alphabet: str | None, parametric: str) -> str:
    """Point 4 of issue 23: violated on the alphabet implies violated; holds parametrically implies holds."""
    if alphabet is None or parametric not in (HOLDS, VIOLATED) or alphabet not in (HOLDS, VIOLATED):
        return "-"
    if alphabet == VIOLATED and parametric != VIOLATED:
        return "DISAGREES"
    if parametric == HOLDS and alphabet != HOLDS:
        return "DISAGREES"
    if alphabet == HOLDS and parametric == VIOLATED:
        return "new: fails only off the alphabet"
    return "agrees"


def render_scope(scope_name, enumeration, records, verdicts, cases, exhaustive, pictures=None) -> str:
    n = len(records)
    out = [f"# Parametric scope `{scope_name}`", "",
           "Every claim decided for **every real reward vector** that meets Section 2's assumptions, on every "
           "canonical dynamics of the scope (transitions, goals and termination fixed; rewards symbolic), by "
           "z3 in exact linear real arithmetic (`golemm_verify.scopes.parametric`). *Holds* is a proof: the "
           "negation is unsatisfiable. *Violated* comes with an exact rational witness that the ordinary check "
           "replays, and the failure regions around it.", "",
           f"- dynamics: {enumeration.raw} raw, {enumeration.canonical} canonical, "
           f"{sum(enumeration.refused.values())} refused for every reward ({_refused(enumeration.refused)}), "
           f"{len(enumeration.keys)} decided; this store holds {n}",
           "- penalty: Definition 1's bound `n((R_min - R_max) D + R_min)` of the symbolic rewards, D the "
           "claims' reading (longest proper path)", ""]
    if n < len(enumeration.keys):
        out += [f"**Incomplete**: {n} of {len(enumeration.keys)} dynamics decided; the run resumes with "
                f"`golemm-verify check --parametric {scope_name}`.", ""]
    out += ["| claim | parametric verdict | finite alphabet | agreement |", "|---|---|---|---|"]
    for claim in REGISTRY:
        acc = verdicts.get(claim.id)
        if acc is None:
            continue
        alpha = None if exhaustive is None else exhaustive.get(claim.id)
        verdict = acc["verdict"]
        out.append(f"| `{claim.id}` | {_cell(_scope_sentence(acc, n))} | {alpha or '-'} | "
                   f"{agreement(alpha, verdict)} |")
    out += ["", "## When each violated claim fails", ""]
    for claim in REGISTRY:
        acc = verdicts.get(claim.id)
        if acc is None or acc["first"] is None:
            continue
        record = records[acc["first"]]
        entry = record["claims"][claim.id]
        out += [f"### `{claim.id}`", "", f"On dynamics `{record['dynamics']}` (parameters "
                f"{', '.join(f'`{p}`' for p in record['parameters'])}), first violated at "
                f"{_where(entry['where'])}; witness: {_point(entry['witness'])}.", ""]
        regions = entry.get("regions", [])
        word = "exactly the union of" if entry.get("complete") else "at least (more regions exist) the union of"
        out += [f"Fails on this dynamics on {word} these regions (z3, auxiliary variables eliminated):", ""]
        out += [f"{k + 1}. `{r or 'true'}`" + ("" if r else " (no condition: every reward vector)")
                for k, r in enumerate(regions)]
        if pictures and claim.id in pictures:
            out += ["", f"![{claim.id}: failure regions]({pictures[claim.id]})"]
        out += ["", "Reproduce the witness:", "", "```", f"golemm-verify reproduce {cases[claim.id]}", "```", ""]
    symbol = [(c, rec) for c in REGISTRY for rec in records
              if "penalty_symbol" in rec["claims"].get(c.id, {})]
    if symbol:
        out += ["## The weakest penalty, exactly", "",
                "For claims that need the penalty and hold at the bound: the penalty taken as a free symbol `p`; "
                "the claim fails exactly on the regions listed (over the rewards and `p`), so every penalty "
                "outside them is enough. The first dynamics where some penalty fails:", ""]
        shown = set()
        for claim, rec in symbol:
            if claim.id in shown:
                continue
            entry = rec["claims"][claim.id]["penalty_symbol"]
            if entry["verdict"] != VIOLATED:
                continue
            shown.add(claim.id)
            word = "exactly" if entry.get("complete") else "at least"
            out += [f"- `{claim.id}` on `{rec['dynamics']}`: fails {word} where "
                    + " or ".join(f"`{r}`" for r in entry["regions"])]
        held = sorted({c.id for c, _ in symbol} - shown)
        if held:
            out += [f"- holds for every penalty on every dynamics: {', '.join(f'`{c}`' for c in held)}"]
        out.append("")
    out += ["## Not decided here", ""]
    out += [f"- `{c}`: {why}" for c, why in NOT_ENCODED.items()]
    free = ", ".join(f"`{c}`" for c in REWARD_FREE)
    out += [f"- reward-free (decided once per dynamics by the ordinary check): {free}", ""]
    return "\n".join(out)


def _refused(refused: dict) -> str:
    return ", ".join(f"{k}: {v}" for k, v in refused.items()) or "none"


def _where(where: dict) -> str:
    return ", ".join(f"{k} = {v}" for k, v in where.items()) or "-"


def _point(point: dict) -> str:
    return ", ".join(f"`{k} = {v}`" for k, v in point.items())


def render_summary(scopes: dict[str, list[dict]], reports_dir: Path) -> str:
    out = ["# Parametric scopes: summary", "",
           "Per claim and scope: decided for every real reward on every canonical dynamics "
           "(`golemm-verify check --parametric SCOPE`). `H` holds for every reward, `V` violated for some, "
           "`-` not decided (not encoded, or no homogeneous agents).", ""]
    names = list(scopes)
    verdicts = {s: scope_verdicts(r) for s, r in scopes.items()}
    out += ["| claim | " + " | ".join(f"`{s}` ({len(scopes[s])})" for s in names) + " |",
            "|---|" + "---|" * len(names)]
    for claim in REGISTRY:
        row = []
        for s in names:
            acc = verdicts[s].get(claim.id)
            row.append("H" if acc and acc["verdict"] == HOLDS else "V" if acc and acc["verdict"] == VIOLATED
                       else "-")
        out.append(f"| `{claim.id}` | " + " | ".join(row) + " |")
    encoded = len(FORMULAS) + len(REWARD_FREE)
    out += ["", f"{encoded} of {len(REGISTRY)} claims are decided parametrically "
            f"({len(FORMULAS)} by z3, {len(REWARD_FREE)} reward-free); the others: "
            + ", ".join(f"`{c}`" for c in NOT_ENCODED) + ".", ""]
    for claim_id in FORMULAS:
        get_claim(claim_id)  # every formula names a registered claim
    return "\n".join(out)


def scope_verdicts(records: Sequence[dict]) -> dict[str, dict]:
    """Per claim: over the dynamics, the verdict (holds on all / violated on some / ...) and the first
    violating dynamics (least in canonical order)."""
    out: dict = {}
    for index, record in enumerate(records):
        for claim_id, entry in record["claims"].items():
            acc = out.setdefault(claim_id, {"holds": 0, "violated": 0, "other": 0, "first": None, "notes": set()})
            v = entry["verdict"]
            if v == HOLDS:
                acc["holds"] += 1
            elif v == VIOLATED:
                acc["violated"] += 1
                if acc["first"] is None:
                    acc["first"] = index
            else:
                acc["other"] += 1
                acc["notes"].add(f"{v}: {entry.get('note', '')}")
    for acc in out.values():
        if acc["violated"]:
            acc["verdict"] = VIOLATED
        elif acc["other"]:
            acc["verdict"] = sorted(acc["notes"])[0].split(":")[0] if not acc["holds"] else "partly decided"
        else:
            acc["verdict"] = HOLDS
    return out
