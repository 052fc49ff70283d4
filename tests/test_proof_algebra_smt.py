"""The second opinion on the proof algebra (issue 23, point 6): every step of claims/proof_algebra decided by
z3 (golemm_verify.claims.proof_algebra.smt) and by the certificate search (checker.check_step), step for step.

A disagreement, or a step one side leaves undecided, fails ``test_deciders_agree[<step id>]`` with a message
naming the proof and the step.  The planted tests show the SMT decider's verdict changing when a step is
broken (a flipped inequality, a dropped assumption, integers read as reals) and the comparison naming a
step on which the two deciders are made to disagree.
"""

from __future__ import annotations

import ast
import dataclasses
import sys
from pathlib import Path

import pytest
import sympy as sp

from golemm_verify.claims import proof_algebra as pa
from golemm_verify.claims.proof_algebra import smt
from golemm_verify.core.errors import SmtEncodingError, SolverUnavailableError

pytest.importorskip("z3", reason="the SMT second opinion needs z3-solver (the 'parametric' or 'test' extra)")

ROOT = Path(__file__).resolve().parent.parent
STEP_IDS = [s.id for s in pa.PROOF_STEPS]
F, DNF, UND = "follows", "does not follow", "undecided"

#: Steps per proof on which both deciders agree (all of them: 39 + 33 + 29 = 101).
AGREEING = {"thm-2": 39, "lem-1": 33, "thm-5": 29}


@pytest.fixture(scope="module")
def rows():
    return {r.step_id: r for r in pa.compare_all()}


# --------------------------------------------------------------------------------------
# agreement, step for step
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("step_id", STEP_IDS)
def test_deciders_agree(rows, step_id):
    row = rows[step_id]
    assert row.agree, "\n".join(pa.disagreements([row]))


def test_agreement_counts_per_proof(rows):
    assert not pa.disagreements(list(rows.values()))
    counts = {c: sum(r.agree for r in rows.values() if r.claim_id == c) for c in pa.CLAIM_IDS}
    assert counts == AGREEING
    assert set(rows) == set(STEP_IDS)


def test_rows_carry_proof_step_verdicts_and_model(rows):
    row = rows["thm2-i-Pminus-Rmin"]
    assert (row.claim_id, row.certificate, row.smt) == ("thm-2", DNF, DNF)
    assert row.counterexample and dict(row.counterexample)["m"] >= 1
    assert rows["thm2-ii-Pdiff"].counterexample is None


def test_smt_models_reevaluate_exactly(rows):
    """Every z3 counterexample, re-evaluated here with sympy (not with smt.verify_model): the domain and the
    premises hold, the conclusion fails, integer symbols get integers."""
    for step_id, row in rows.items():
        if row.smt != DNF:
            continue
        step = pa.step_by_id(step_id)
        by_name = {s.name: s for s in step.symbols}
        values = {by_name[name]: v for name, v in row.counterexample}
        assert set(values) == set(step.symbols), step_id
        for s, v in values.items():
            assert isinstance(v, sp.Rational), (step_id, s, v)
            assert not s.is_integer or v.is_Integer, (step_id, s, v)
        for rel in (*step.domain, *step.premises):
            assert bool(rel.subs(values)) is True, (step_id, rel)
        assert bool(step.conclusion.subs(values)) is False, step_id


def test_integer_symbols_are_z3_integers():
    import z3

    step = pa.step_by_id("thm2-ii-Pdiff")
    sorts = {s.name: c.sort() for s, c in smt.z3_constants(step.symbols).items()}
    assert sorts["Pstar"] == sorts["Pg"] == sorts["n"] == sorts["m"] == sorts["D"] == z3.IntSort()
    assert sorts["Rmin"] == sorts["Rmax"] == z3.RealSort()
    every = {s.name: smt.symbol_sort(s) for st in pa.PROOF_STEPS for s in st.symbols}
    assert {n for n, sort in every.items() if sort == "Int"} == {"D", "n", "m", "l", "T", "k", "Pstar", "Pg", "Pd"}


def test_logics(rows):
    logics = {r.smt_verdict.logic for r in rows.values()}
    assert logics == {"QF_LIRA", "QF_NIRA"}  # every step mixes integer and real symbols
    assert rows["thm2-ii-Pdiff"].smt_verdict.logic == "QF_LIRA"
    assert rows["lem1-target"].smt_verdict.logic == "QF_NIRA"


# --------------------------------------------------------------------------------------
# planted: the SMT verdict must change
# --------------------------------------------------------------------------------------


def _negated(rel):
    """The complement of one relation, kept to the relations the certificate search reads (``=`` -> ``>``)."""
    return sp.Gt(rel.lhs, rel.rhs) if isinstance(rel, sp.Equality) else sp.Not(rel)


def _flipped(step):
    """One mutant per relation of the conclusion: that relation's inequality sign flipped."""
    c = step.conclusion
    if c is sp.false:
        return
    parts = c.args if isinstance(c, sp.And) else (c,)
    for i in range(len(parts)):
        new = [(_negated(a) if j == i else a) for j, a in enumerate(parts)]
        yield dataclasses.replace(step, id=f"{step.id}-flipped{i}", conclusion=sp.And(*new, evaluate=False)
                                  if len(new) > 1 else new[0])


FOLLOWING = [s.id for s in pa.PROOF_STEPS if s.id not in {
    "thm2-i-Gstar-upper", "thm2-i-Gg-lower", "thm2-i-Pminus-Rmin", "thm2-combine-if-T-le-D",
    "lem1-gr-case2-G", "lem1-gu-notJ", "lem1-gu-J-case2", "lem1-gu-expand", "lem1-B4",
    "thm5-gu-split", "thm5-target-implies", "thm5-strict", "thm5-strict-2-from-valid",
}]


def test_following_list_is_the_certified_steps(rows):
    assert FOLLOWING == [i for i in STEP_IDS if rows[i].certificate == F]


def _flipped_following():
    return [m for step_id in FOLLOWING for m in _flipped(pa.step_by_id(step_id))]


def test_planted_flipped_sign_changes_the_verdict():
    """Every step that follows, with one inequality of its conclusion flipped (<= to >, < to >=, = to >): z3
    says it does not follow, with a model.  (The contradiction step, conclusion ``False`` from inconsistent
    premises, has no sign to flip.)"""
    mutants = _flipped_following()
    assert len(mutants) == 89
    for mutant in mutants:
        z = pa.decide_step(mutant)
        assert z.verdict == DNF and z.counterexample, (mutant.id, z)


@pytest.mark.slow
def test_planted_flipped_sign_both_deciders_agree():
    """The certificate search on the same 89 mutants: it refutes every one, as z3 does (17 s measured, loaded)."""
    for mutant in _flipped_following():
        assert pa.check_step(mutant).verdict == DNF, mutant.id


def _without(relations, dropped):
    """``relations`` less every relation with the same gaps as ``dropped`` (``n >= m`` is ``m <= n``)."""
    return tuple(r for r in relations if pa.relation_gaps(r) != pa.relation_gaps(dropped))


#: (step, the assumption dropped, the certificate search's verdict on the mutant).
DROPPED = [
    ("thm2-ii-Rt-times-Pdiff", pa.RT_BOUND, DNF),  # Definition 1's penalty bound
    ("thm2-ii-negK", pa.PD_BOUND, DNF),  # P* - P^g <= -1
    ("thm2-ii-target", sp.Lt(pa.Rmin, 0), UND),  # Section 2 (v): Rmin < 0; fails at Rmin = 0, off the grid
    ("lem1-gr-combine", sp.Ge(pa.D, 1), UND),  # D >= 1: fails only at D <= 0, off the grid (D in 1..5)
    ("lem1-A1", sp.Ge(pa.l, 1), UND),  # l >= 1 (a premise and a domain fact): fails at l = 0, off the grid
    ("thm5-m-ln", sp.Le(pa.m, pa.n), DNF),  # m <= n
    ("thm2-ii-Pdiff", sp.Lt(pa.Pstar, pa.Pg), DNF),  # the assumption of the contradiction
]


@pytest.mark.parametrize("step_id, dropped, certificate", DROPPED)
def test_planted_dropped_assumption_changes_the_verdict(step_id, dropped, certificate):
    """A step that follows, with one assumption dropped (from its domain and its premises): z3 says it does not
    follow and gives a model.  The certificate search refutes it too, or (where the only counterexamples lie
    outside its grid) leaves it undecided; it never says 'follows'."""
    step = pa.step_by_id(step_id)
    assert pa.decide_step(step).verdict == F
    mutant = dataclasses.replace(step, id=f"{step_id}-without", domain=_without(step.domain, dropped),
                                 premises=_without(step.premises, dropped))
    assert len(mutant.domain) + len(mutant.premises) < len(step.domain) + len(step.premises)
    z = pa.decide_step(mutant)
    assert z.verdict == DNF and z.counterexample, (step_id, z)
    assert pa.check_step(mutant).verdict == certificate


def _dropped_one(step):
    """One mutant per domain fact and per premise of ``step``: that relation left out."""
    for field in ("domain", "premises"):
        rels = getattr(step, field)
        for i in range(len(rels)):
            yield dataclasses.replace(step, id=f"{step.id}-drop-{field}{i}", **{field: rels[:i] + rels[i + 1:]})


@pytest.mark.slow
def test_dropped_assumptions_never_contradict():
    """Every step with each of its assumptions dropped in turn (809 mutants; 287 s measured on a shared, loaded
    2-core machine): z3 decides every one, and wherever the certificate search decides one too the two verdicts
    are equal.  (The certificate search leaves 74 mutants undecided: counterexamples off its grid, or proofs that
    need a certificate beyond its degree-2 template; z3 decides those as well.)"""
    contradictions, undecided_by_z3, undecided_by_certificate = [], [], 0
    for step in pa.PROOF_STEPS:
        for mutant in _dropped_one(step):
            z, c = pa.decide_step(mutant), pa.check_step(mutant)
            if z.follows is None:
                undecided_by_z3.append(mutant.id)
            elif c.follows is None:
                undecided_by_certificate += 1
            elif z.verdict != c.verdict:
                contradictions.append(f"{mutant.id}: certificate {c.verdict!r}, z3 {z.verdict!r}")
    assert not contradictions and not undecided_by_z3, (contradictions, undecided_by_z3)


def test_planted_integers_read_as_reals(rows):
    """The decider with one constraint dropped: integer symbols as reals.  Exactly one step needs integrality,
    thm2-ii-Pdiff (P* < P^g gives P* - P^g <= -1 only for integers); its relaxed model is fractional."""
    changed = {s.id for s in pa.PROOF_STEPS if pa.decide_step(s, relax_integers=True).verdict != rows[s.id].smt}
    assert changed == {"thm2-ii-Pdiff"}
    model = dict(pa.decide_step(pa.step_by_id("thm2-ii-Pdiff"), relax_integers=True).counterexample)
    assert -1 < model["Pstar"] - model["Pg"] < 0


def test_planted_disagreement_names_the_step():
    """A comparison in which z3 is handed a broken copy of a step: the row does not agree and the message
    names the proof and the step (this is what test_deciders_agree prints)."""
    step = pa.step_by_id("lem1-B3")
    broken = next(_flipped(step))
    row = smt.compare(step, pa.check_step(step), pa.decide_step(dataclasses.replace(broken, id=step.id)))
    assert not row.agree
    (message,) = pa.disagreements([row])
    assert message.startswith("lem-1 step lem1-B3: DISAGREE") and "'follows'" in message and "z3 model" in message


def test_unknown_is_undecided_never_agreement():
    """Nonlinear integer arithmetic is undecidable: x^3 + y^3 = z^3 over positive integers (Fermat, n = 3)
    is beyond z3's integer procedures, and the real relaxation has only irrational models.  The verdict is
    undecided, and a row with an undecided side never counts as agreement."""
    x, y, z = sp.symbols("x y z", integer=True)
    step = pa.ProofStep(
        id="thm2-planted-fermat", claim_id="thm-2", location="planted", printed="",
        premises=(sp.Eq(x**3 + y**3, z**3),), conclusion=sp.false, justification="",
        domain=(sp.Ge(x, 1), sp.Ge(y, 1), sp.Ge(z, 1)),
    )
    v = pa.decide_step(step, timeout_s=1.0)
    assert v.verdict == UND and v.note.startswith("unknown"), v
    cert = pa.StepVerdict(step.id, True, "planted")
    row = smt.compare(step, cert, v)
    assert not row.agree and "undecided by one side" in pa.disagreements([row])[0]


def test_untranslatable_expressions_are_named_errors():
    import z3

    with pytest.raises(SmtEncodingError):
        smt.to_z3(sp.sin(pa.Rmin) <= 0, smt.z3_constants({pa.Rmin}))
    with pytest.raises(SmtEncodingError):
        smt.symbol_sort(sp.Symbol("w"))  # no real/integer domain declared
    env = smt.z3_constants({pa.Rmin, pa.Rmax})
    solver = z3.Solver()
    solver.add(z3.Not(smt.to_z3(sp.Max(pa.Rmin, pa.Rmax) >= pa.Rmin, env)))  # Max as If, exactly
    assert solver.check() == z3.unsat


def test_symbol_sign_assumptions_become_facts():
    p, x = sp.Symbol("p", positive=True), sp.Symbol("x", real=True)
    (fact,) = smt.symbol_facts({p, x})
    assert isinstance(fact, sp.StrictGreaterThan) and fact.args == (p, 0)  # a relation, not sympy's True
    step = pa.ProofStep(id="thm2-planted-positive", claim_id="thm-2", location="planted", printed="",
                        premises=(sp.Gt(x, 0),), conclusion=sp.Gt(p * x, 0), justification="", domain=())
    assert pa.decide_step(step).verdict == F  # follows only with p > 0, which z3 is told
    q = sp.Symbol("p", real=True)
    assert pa.decide_step(dataclasses.replace(step, conclusion=sp.Gt(q * x, 0))).verdict == DNF


# --------------------------------------------------------------------------------------
# the report and the core install without z3
# --------------------------------------------------------------------------------------


def test_committed_report_regenerates(rows):
    """reports/proof-algebra.md is what `golemm-verify check` writes, byte for byte (the SMT column has no
    timings and no z3 model, so it does not depend on the machine or on z3's version)."""
    from golemm_verify.claims.reports import render_proof_algebra

    verdicts = [rows[i].certificate_verdict for i in STEP_IDS]
    smt_verdicts = [rows[i].smt_verdict for i in STEP_IDS]
    text = render_proof_algebra(verdicts, smt_verdicts)
    assert (ROOT / "reports" / "proof-algebra.md").read_text(encoding="utf-8") == text
    assert "| step | printed step | verdict | SMT (z3) |" in text
    assert "z3 agrees with the certificate search on 101 of 101 steps." in text


def test_without_z3(monkeypatch):
    monkeypatch.setitem(sys.modules, "z3", None)  # `import z3` now raises ImportError
    assert not smt.z3_available()
    with pytest.raises(SolverUnavailableError):
        pa.decide_step(pa.step_by_id("thm2-ii-Pdiff"))
    placeholders = pa.decide_all()
    assert {v.cell() for v in placeholders} == {smt.MISSING} and len(placeholders) == len(STEP_IDS)
    from golemm_verify.claims.reports import render_proof_algebra

    text = render_proof_algebra(pa.check_all("thm-5"), placeholders)
    assert "| **follows** | z3 not installed |" in text and "z3 not installed (the `parametric` extra)" in text


def test_core_import_needs_no_z3():
    """No module of the package imports z3 at import time (only inside functions, as smt._z3 does), so the
    core install, without the 'parametric' extra, imports everything."""
    offenders = []
    for path in (ROOT / "golemm_verify").rglob("*.py"):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in tree.body:  # module level only; also inside top-level if/try blocks
            for sub in ast.walk(node) if not isinstance(node, (ast.FunctionDef, ast.ClassDef)) else ():
                names = ([a.name for a in sub.names] if isinstance(sub, ast.Import)
                         else [sub.module or ""] if isinstance(sub, ast.ImportFrom) else [])
                if any(n.split(".")[0] == "z3" for n in names):
                    offenders.append(f"{path.relative_to(ROOT)}:{sub.lineno}")
    assert not offenders
    assert "import z3" in (ROOT / "golemm_verify/claims/proof_algebra/smt.py").read_text(encoding="utf-8")
