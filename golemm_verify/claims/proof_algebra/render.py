"""The proof report's table: one markdown row per checked step (``reports/proof-algebra.md``)."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from .checker import PROOF_STEPS, StepVerdict


def _md_cell(text: str) -> str:
    return " ".join(text.split()).replace("|", "\\|")


def render_markdown(verdicts: Iterable[StepVerdict], steps: Sequence | None = None) -> str:
    """A markdown table: step id, printed step, verdict, certificate/counterexample."""
    by_id = {s.id: s for s in (steps if steps is not None else PROOF_STEPS)}
    lines = [
        "| step | printed step | verdict | certificate / counterexample |",
        "|---|---|---|---|",
    ]
    for v in verdicts:
        step = by_id.get(v.step_id)
        printed = step.printed if step is not None else ""
        lines.append(
            f"| `{v.step_id}` | {_md_cell(printed)} | **{v.verdict}** | {_md_cell(v.evidence())} |"
        )
    return "\n".join(lines) + "\n"
