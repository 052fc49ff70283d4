"""Reports: a fixed result renders to fixed markdown, writing never loses an earlier report, the CLI's exit status."""

from __future__ import annotations

import dataclasses
import json

import pytest

from golemm_verify.claims import VIOLATED, get_claim
from golemm_verify.claims.base import Verdict, Witness
from golemm_verify.claims.named import named_context
from golemm_verify.claims.reports import render_claim, render_summary, same_result, verdict_sentence, write_reports
from golemm_verify.claims.runner import ClaimResult, NamedResult, RunSettings
from golemm_verify.cli import main
from golemm_verify.instances.named import named_for


def _result(**changes) -> ClaimResult:
    claim = get_claim("thm-5-main")
    inst = next(i for i in named_for("general") if i.name == "line-two-goals")
    ctx = named_context(inst)
    verdict = Verdict("thm-5-main", False, 8, Witness({"s": "(1,) (index 1)", "a": "('LEFT',) (index 0)"},
                                                        "Q*_M2(s, a)", "3", "max_G {...}", "-1"), margin=-4)
    base = ClaimResult(
        claim, RunSettings(seed=7, max_examples=5),
        named=(NamedResult(inst.name, inst.description, verdict, ctx.run_parameters()),),
        generated=5, counterexample=ctx, counterexample_verdict=verdict,
        counterexample_source="named instance line-two-goals",
    )
    return dataclasses.replace(base, **changes)


def test_a_fixed_result_renders_to_fixed_markdown():
    text = render_claim(_result(), case_file="reports/thm-5-main.case.json", world_file="thm-5-main.world.json")
    assert text == render_claim(_result(), case_file="reports/thm-5-main.case.json",
                                world_file="thm-5-main.world.json")
    assert text.startswith("# `thm-5-main`: Theorem 5 as printed in the main text\n")
    assert "Verdict: **violated**: a counterexample is given below." in text
    assert "| seed | 7 |" in text
    assert "| examples run by Hypothesis (generation, plus shrinking after a failure) | 5 |" in text
    assert "- Q*_M2(s, a) = **3**" in text and "- max_G {...} = **-1**" in text
    assert "golemm-verify reproduce reports/thm-5-main.case.json" in text
    assert "> **Theorem 5.**" in text  # the claim as printed
    for word in ("proved", "2026", "UTC"):
        assert word not in text


def test_holding_verdict_is_worded_honestly():
    result = _result(counterexample=None, counterexample_verdict=None)
    sentence = verdict_sentence(result)
    assert "no counterexample in 6 examples" in sentence and "not a proof" in sentence


def test_summary_marks_a_verdict_that_differs_from_the_record():
    holds = _result(counterexample=None, counterexample_verdict=None)
    assert holds.claim.expected == VIOLATED and not holds.matches_expected
    assert "holds (**differs**)" in render_summary([holds])


def test_writing_keeps_a_different_earlier_report(tmp_path):
    first = write_reports([_result()], tmp_path)
    assert {a.action for a in first} == {"written"}
    again = write_reports([_result()], tmp_path)
    assert {a.action for a in again} == {"unchanged"}
    changed = _result(settings=RunSettings(seed=8, max_examples=5))
    actions = write_reports([changed], tmp_path)
    replaced = [a for a in actions if a.action == "replaced"]
    assert [a.path.name for a in replaced] == ["thm-5-main.md"]
    kept = replaced[0].superseded
    assert kept.parent.name == "superseded" and "| seed | 7 |" in kept.read_text()
    assert "| seed | 8 |" in (tmp_path / "thm-5-main.md").read_text()
    assert not list(tmp_path.glob(".*.tmp"))


def test_case_file_reproduces_the_counterexample(tmp_path, capsys):
    write_reports([_result()], tmp_path)
    case = json.loads((tmp_path / "thm-5-main.case.json").read_text())
    assert case["claim"] == "thm-5-main" and case["expected_verdict"] == "violated"
    assert main(["reproduce", str(tmp_path / "thm-5-main.case.json")]) == 0
    out = capsys.readouterr().out
    assert out.startswith("thm-5-main: violated on line(4, goals at both ends)")


def test_reproduce_refuses_a_malformed_case_file(tmp_path, capsys):
    bad = tmp_path / "x.case.json"
    bad.write_text("{not json")
    assert main(["reproduce", str(bad)]) == 2
    assert "is not a JSON case file" in capsys.readouterr().err
    bad.write_text(json.dumps({"format": "something-else"}))
    assert main(["reproduce", str(bad)]) == 2
    assert "not a golemm-verify/case version 1 file" in capsys.readouterr().err


def test_check_cli_writes_reports_and_exits_by_the_recorded_verdict(tmp_path, capsys, monkeypatch):
    args = ["check", "sec-3.3.2-goal-count", "thm-6", "--examples", "3", "--jobs", "1", "--no-progress",
            "--no-penalty-study", "--reports", str(tmp_path)]
    assert main(args) == 0
    assert (tmp_path / "thm-6.md").exists() and (tmp_path / "SUMMARY.md").exists()
    assert (tmp_path / "sec-3.3.2-goal-count.world.json").exists()
    out = capsys.readouterr().out
    assert "0 differ from their recorded verdict" in out

    import golemm_verify.claims.registry as registry

    flipped = dataclasses.replace(registry.get_claim("thm-6"), expected=VIOLATED)
    monkeypatch.setitem(registry._BY_ID, "thm-6", flipped)
    assert main(args) == 1
    assert "<-- recorded: violated" in capsys.readouterr().out


@pytest.mark.parametrize("argv, message", [
    (["check", "thm-99"], "unknown claim 'thm-99'"),
    (["check", "thm-6", "--examples", "0"], "--examples must be at least 1"),
])
def test_check_cli_refuses_bad_arguments(argv, message, capsys, tmp_path):
    assert main([*argv, "--reports", str(tmp_path)]) == 2
    assert message in capsys.readouterr().err


@pytest.mark.parametrize("violated", [True, False])
def test_what_another_hypothesis_changes_is_provenance(tmp_path, violated):
    """Issue 15, point 9: other example counts (another Hypothesis release) leave every report as it is."""
    base = _result(first_failure_at=3) if violated else _result(counterexample=None, counterexample_verdict=None)
    other = dataclasses.replace(base, generated=base.generated + 49, first_failure_at=base.first_failure_at and 11)
    kw = {"case_file": "reports/thm-5-main.case.json", "world_file": "thm-5-main.world.json"} if violated else {}
    old, new = render_claim(base, **kw).encode(), render_claim(other, **kw).encode()
    assert old != new and same_result(old, new)
    old_summary, new_summary = render_summary([base]).encode(), render_summary([other]).encode()
    assert old_summary != new_summary and same_result(old_summary, new_summary)
    write_reports([base], tmp_path)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    assert {a.action for a in write_reports([other], tmp_path)} == {"unchanged"}
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before  # byte-identical, no superseded/


def test_a_changed_result_is_not_provenance():
    base = _result(first_failure_at=3)
    for changed in (_result(counterexample=None, counterexample_verdict=None),  # the verdict
                    dataclasses.replace(base, settings=RunSettings(seed=7, max_examples=6)),  # examples requested
                    dataclasses.replace(base, named=())):  # the named instances
        assert not same_result(render_claim(base).encode(), render_claim(changed).encode())
        assert not same_result(render_summary([base]).encode() + render_claim(base).encode(),
                               render_summary([changed]).encode() + render_claim(changed).encode())
    holds = _result(counterexample=None, counterexample_verdict=None)
    fewer_named = dataclasses.replace(holds, named=())
    assert not same_result(render_claim(holds).encode(), render_claim(fewer_named).encode())
