"""theorems/ is generated from the claim registry; this keeps the two in step."""

from pathlib import Path

from golemm_verify.claims import REGISTRY
from golemm_verify.claims.reports import load_exhaustive_records
from golemm_verify.claims.theorem_docs import expected_docs, load_parametric_records, render_theorem_doc

THEOREMS = Path(__file__).resolve().parent.parent / "theorems"
EXHAUSTIVE = Path(__file__).resolve().parent.parent / "reports" / "exhaustive"
PARAMETRIC = Path(__file__).resolve().parent.parent / "reports" / "parametric"


def test_theorems_directory_matches_the_registry():
    expected = expected_docs(load_exhaustive_records(EXHAUSTIVE), load_parametric_records(PARAMETRIC))
    present = {p.name for p in THEOREMS.glob("*.md")}
    assert present == set(expected), "run `golemm-verify theorems` to regenerate theorems/"
    stale = [name for name, text in expected.items() if (THEOREMS / name).read_text() != text]
    assert not stale, f"stale pages (run `golemm-verify theorems`): {stale}"


def test_each_page_quotes_the_paper_and_states_the_verdict():
    for claim in REGISTRY:
        page = render_theorem_doc(claim)
        assert claim.location in page
        assert claim.wording.split("\n")[0] in page
        assert f"Recorded: **{claim.expected}**" in page
        assert claim.formal in page


def test_parametric_sentence_names_complete_and_partial_scopes():
    from golemm_verify.claims.theorem_docs import parametric_sentence

    records = {"a": {"dynamics": 3, "decided": 3, "claims": {"x": {"verdict": "holds"}}},
               "b": {"dynamics": 4, "decided": 2, "claims": {"x": {"verdict": "holds"}}},
               "c": {"dynamics": 1, "decided": 1, "claims": {"x": {"verdict": "violated"}}}}
    text = parametric_sentence(records, "x")
    assert "every dynamics of `a` (3 dynamics)" in text
    assert "`b` (2 of 4 dynamics so far)" in text and "every dynamics of `b`" not in text
    assert "violated for some reward in `c`" in text
    assert parametric_sentence(records, "y") == "not decided by any parametric scope run"
