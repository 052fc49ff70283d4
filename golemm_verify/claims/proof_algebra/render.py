"""The proof report's table: one markdown row per checked step (``reports/proof-algebra.md``)."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from .checker import PROOF_STEPS, StepVerdict


def _md_cell(text: str) -> str:
    return " ".join(text.split()).replace("|", "\\|")


def render_markdown(verdicts: Iterable[StepVerdict], steps: Sequence | None = None, smt: Iterable | None = None) -> str:
    """A markdown table: step id, printed step, verdict, certificate/counterexample.

    With ``smt`` (:class:`.smt.SmtVerdict` per step, from :func:`.smt.decide_all`) a column "SMT (z3)" after
    the verdict: z3's verdict on the same step and the arithmetic it was decided in (no timings, no model).
    """
    by_id = {s.id: s for s in (steps if steps is not None else PROOF_STEPS)}
    smt_by_id = None if smt is None else {v.step_id: v for v in smt}
    if smt_by_id is None:
        lines = ["| step | printed step | verdict | certificate / counterexample |", "|---|---|---|---|"]
    else:
        lines = ["| step | printed step | verdict | SMT (z3) | certificate / counterexample |", "|---|---|---|---|---|"]
    for v in verdicts:
        step = by_id.get(v.step_id)
        printed = step.printed if step is not None else ""
        smt_cell = ""
        if smt_by_id is not None:
            other = smt_by_id.get(v.step_id)
            smt_cell = f" {_md_cell(other.cell()) if other is not None else 'not decided'} |"
        lines.append(
            f"| `{v.step_id}` | {_md_cell(printed)} | **{v.verdict}** |{smt_cell} {_md_cell(v.evidence())} |"
        )
    return "\n".join(lines) + "\n"
