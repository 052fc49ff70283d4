"""Tests of golemm_verify.claims.proof_algebra: step-by-step algebra of the appendix proofs.

Verdicts are pinned per step id, each with the one-line reason by which it was checked by
hand.  Counterexamples are re-evaluated exactly with sympy; certificates are re-verified
by an independent implementation below (it does not reuse the module's checker).
"""

from __future__ import annotations

import time
from fractions import Fraction

import pytest
import sympy as sp
from sympy.logic.boolalg import BooleanFalse, BooleanTrue

from golemm_verify.claims import proof_algebra as pa

F, DNF, UND = "follows", "does not follow", "undecided"

# step id -> (verdict, hand reason)
EXPECTED = {
    # ---- Theorem 2, part (i)
    "thm2-i-Gstar-upper": (
        DNF,
        "T terms <= Rmax each give Rmax*T <= Rmax*D, not Rmax(D-1): T=D=1, Rmax>0",
    ),
    "thm2-i-Gstar-upper-intended": (F, "T <= D-1 and Rmax >= 0 give Rmax*T <= Rmax(D-1)"),
    "thm2-i-Gg-lower": (DNF, "G >= Rmin*T >= Rmin*D only; T=D=1, G=Rmin=-1 gives 1 <= 0 false"),
    "thm2-i-Gg-lower-intended": (F, "T <= D-1 and Rmin < 0 give Rmin*T >= Rmin(D-1)"),
    "thm2-i-Gdiff": (F, "adding G* <= Rmax(D-1) and -Gg <= -Rmin(D-1)"),
    "thm2-i-Gsum": (F, "sum of m terms <= m * max term <= m(Rmax-Rmin)(D-1) = sum of the constant"),
    "thm2-i-Gsum-m": (F, "the second <= is the identity sum over m agents of a constant = m*const"),
    "thm2-i-Rhat-plus": (F, "(Rmax - Rhat)*dP >= 0 as both factors >= 0"),
    "thm2-i-Rhat-plus-sum": (F, "summing non-positive terms; Rmax pulled out of the sum"),
    "thm2-i-Rhat-minus": (F, "(Rhat - Rmin)*dP <= 0 as Rhat >= Rmin and dP < 0"),
    "thm2-i-Rhat-minus-sum": (F, "summing non-positive terms; Rmin pulled out of the sum"),
    "thm2-i-Rhat-split": (F, "I~ = I~+ disjoint-union I~-, add the two sum bounds"),
    "thm2-i-Pplus-count": (F, "k <= m terms each <= 1 sum to <= k <= m"),
    "thm2-i-Pplus-Rmax": (F, "multiply by Rmax >= 0"),
    "thm2-i-Pminus-count": (F, "k <= m terms each >= -1 sum to >= -k >= -m"),
    "thm2-i-Pminus-Rmin": (
        DNF,
        "sign error: Rmin*sum <= -m*Rmin; sum=-1, m=1, Rmin=-1 gives 1 <= -1",
    ),
    "thm2-i-Pminus-Rmin-intended": (F, "sum >= -m times Rmin < 0 flips to Rmin*sum <= -m*Rmin"),
    "thm2-i-Rhat-bound": (F, "from the wrong line: m(Rmax+Rmin) <= m(Rmax-Rmin) since Rmin < 0"),
    "thm2-i-Rhat-bound-intended": (F, "mRmax - mRmin = m(Rmax - Rmin) exactly"),
    "thm2-i-total": (F, "m(Rmax-Rmin)(D-1) + m(Rmax-Rmin) = m(Rmax-Rmin)D"),
    # ---- Theorem 2, part (ii)
    "thm2-ii-Pdiff": (F, "integers P* < Pg give P* <= Pg - 1"),
    "thm2-ii-Rt-times-Pdiff": (F, "(Rt - K)*Pd = (<=0)*(<0) >= 0"),
    "thm2-ii-RminRmax-neg": (F, "Rmin < 0 <= Rmax"),
    "thm2-ii-nRD-neg": (F, "negative times nD > 0"),
    "thm2-ii-K-neg": (F, "K = n(Rmin-Rmax)D + nRmin with nRmin < 0"),
    "thm2-ii-negK": (F, "K*Pd + K = K(Pd + 1) = (<0)*(<=0) >= 0"),
    "thm2-ii-negK-rewrite": (F, "-K = n((Rmax-Rmin)D - Rmin) identically"),
    "thm2-ii-lower": (F, "transitivity of two <= lines"),
    "thm2-ii-target": (F, "n((Rmax-Rmin)D - Rmin) - m(Rmax-Rmin)D = (n-m)(Rmax-Rmin)D - nRmin > 0"),
    "thm2-ii-mn": (F, "(n - m)(Rmax - Rmin)D >= 0"),
    "thm2-ii-mn-strict": (F, "previous line plus nRmin < 0"),
    "thm2-ii-mn-rewrite": (F, "moving nRmin across: identity"),
    # ---- Theorem 2, concluding chain
    "thm2-combine": (F, "<=, <, <= chain gives <"),
    "thm2-combine-if-T-le-D": (
        DNF,
        "with (D) per agent: n=m=D=1, Rmin=-1, Rmax=0, Rt=K=-2, Pd=-1: 2 < 2",
    ),
    "thm2-rearrange": (F, "U* - Ug = LHS, move P*Rt and PgRt: linear rearrangement"),
    "thm2-add-mRt": (F, "add m*Rt to both sides"),
    "thm2-regroup": (F, "V = U + mRt - P Rt by definition: identity"),
    "thm2-V-lt": (F, "equalities substituted into a strict inequality"),
    "thm2-contradiction": (F, "V* < Vg and V* >= Vg are inconsistent"),
    # ---- Lemma 7 (= Lemma 1), g_r
    "lem1-gr-mastery": (F, "P_j = m - P_rest >= m - (m-1) = 1 and P_j <= 1"),
    "lem1-gr-case1": (F, "Q = Rhat >= Rmin"),
    "lem1-gr-case2-G": (DNF, "same off-by-one: T=D=1, G=Rmin=-1 violates G >= Rmin(D-1) = 0"),
    "lem1-gr-case2-G-intended": (F, "T <= D-1, Rmin < 0: Rmin*T >= Rmin(D-1)"),
    "lem1-gr-case2-Q": (F, "Rmin(D-1) + Rmin = D*Rmin"),
    "lem1-gr-combine": (F, "Rmin >= D*Rmin since D >= 1 and Rmin < 0"),
    "lem1-gr-sum": (F, "m terms each >= D*Rmin"),
    "lem1-gr-total": (F, "Lemma 4 equality substituted"),
    # ---- Lemma 7 (= Lemma 1), g_u
    "lem1-gu-notJ": (DNF, "off-by-one: G + Rhat can reach Rmax*D + Rmax > D*Rmax when Rmax > 0"),
    "lem1-gu-notJ-intended": (F, "Rmax*T + Rmax <= Rmax(D-1) + Rmax = D*Rmax"),
    "lem1-gu-J-case1": (F, "Q = Rt <= K by Definition 1"),
    "lem1-gu-J-case2": (DNF, "off-by-one: T=D=1 gives Q = Rmax + Rt > 0*Rmax + Rt when Rmax > 0"),
    "lem1-gu-J-case2-intended": (F, "Rmax*T <= Rmax(D-1)"),
    "lem1-gu-J-combine": (F, "Rt <= (D-1)Rmax + Rt as (D-1)Rmax >= 0"),
    "lem1-gu-split": (F, "(m-l) terms <= D*Rmax and l terms <= (D-1)Rmax + Rt"),
    "lem1-gu-collect": (F, "(m-l)D + l(D-1) = mD - l: identity"),
    "lem1-gu-sub-Rt": (F, "misplaced parenthesis gives a weaker bound: l*Rmin >= l*n*Rmin"),
    "lem1-gu-sub-Rt-intended": (F, "l*Rt <= l*K with l > 0"),
    "lem1-gu-expand": (DNF, "printed line expands to l(nD+1)Rmin, not ln(D+1)Rmin: n=2,m=l=D=1"),
    "lem1-gu-expand-intended": (F, "(mD-l)Rmax + l n((Rmin-Rmax)D + Rmin) expands exactly"),
    # ---- Lemma 7 (= Lemma 1), 'Next we show'
    "lem1-target": (F, "gap = -Rmin(ln(D+1) - mD) + Rmax(l + lnD - mD) > 0"),
    "lem1-A1": (F, "ln - m = (l-1)n + (n-m) >= 0"),
    "lem1-A2": (F, "times D > 0"),
    "lem1-A3": (F, "minus l >= 1"),
    "lem1-A4": (F, "negative times Rmax >= 0 is <= 0"),
    "lem1-B1": (F, "restatement"),
    "lem1-B2": (F, "plus ln >= 1"),
    "lem1-B3": (F, "times Rmin < 0 flips strictly"),
    "lem1-B4": (DNF, "Rmax = 0: mDRmin > 0 is false although both premises hold"),
    "lem1-B4-intended": (F, "sum of B3 (strict) and A4"),
    "lem1-gr-gt-gu": (
        F,
        "the (false) printed B4 is stronger than the target since ln(D+1)Rmin < 0",
    ),
    "lem1-gr-gt-gu-intended": (F, "Qr >= mDRmin > bound >= Qu"),
    "lem1-final": (F, "max(Mr, Mu) = Mr when Mu < Mr"),
    # ---- Theorem 5
    "thm5-gr": (F, "Theorem 4 equality plus Lemma 5 lower bound"),
    "thm5-jprime-caseA": (F, "Lemma 6 bound plus Rhat2 <= Rmax"),
    "thm5-jprime-caseB": (F, "Rhat2 <= Rmax"),
    "thm5-jprime-caseB-within": (F, "Rmax <= Rmax*D"),
    "thm5-jprime-sum": (F, "m - l terms each <= Rmax*D"),
    "thm5-j-caseA": (F, "Lemma 6 bound, Rhat2 - Rhat1 <= Rmax - Rmin"),
    "thm5-j-caseB": (F, "Rhat2 - Rhat1 <= Rmax - Rmin"),
    "thm5-j-caseB-within": (F, "add Rmax(D-1) >= 0"),
    "thm5-j-sum": (F, "l terms each <= Rmax*D - Rmin + Rt"),
    "thm5-gu-split": (DNF, "typo 'RmaxDRmin': Rmax=0 needs l(-Rmin + Rt) <= l*Rt, false"),
    "thm5-gu-split-intended": (F, "sum of the two bounds"),
    "thm5-gu-substitute": (
        F,
        "from the (stronger, mistyped) line: slack l(RmaxD - Rmin - RmaxDRmin) >= 0",
    ),
    "thm5-gu-substitute-intended": (
        F,
        "Rt <= K; expands to (m - ln)DRmax + (ln(D+1) - l)Rmin exactly",
    ),
    "thm5-target": (F, "gap = -Rmin(D(ln-m) + l(n-1)) + Rmax*D(ln - m) >= 0"),
    "thm5-target-implies": (DNF, "strict from non-strict: n=m=l=1 makes bound = mDRmin, Qu = Qr"),
    "thm5-m-ln": (F, "m <= n <= ln"),
    "thm5-m-ln-Rmax": (F, "times D*Rmax >= 0"),
    "thm5-lnD": (F, "times D > 0"),
    "thm5-lnD-plus": (F, "ln - l = l(n-1) >= 0"),
    "thm5-strict": (DNF, "n=m=l=1: lnD + ln - l - mD = 0, so Rmin*0 < 0 is false"),
    "thm5-strict-intended": (F, "Rmin < 0 times a non-negative number is <= 0"),
    "thm5-strict-2": (F, "rearrangement of the (false) strict premise"),
    "thm5-strict-2-from-valid": (DNF, "n=m=l=1: both sides equal D*Rmin"),
    "thm5-strict-2-intended": (F, "rearrangement of the non-strict premise"),
    "thm5-strict-3": (F, "strict plus non-positive"),
    "thm5-strict-3-intended": (F, "non-strict plus non-positive"),
    "thm5-gu-lt-gr": (F, "Qu <= B < mDRmin <= Qr"),
    "thm5-gu-lt-gr-intended": (F, "Qu <= B <= mDRmin <= Qr"),
    "thm5-final": (F, "max(Mr, Mu) = Mr when Mu <= Mr (non-strict suffices)"),
}


@pytest.fixture(scope="module")
def run():
    t0 = time.perf_counter()
    verdicts = pa.check_all()
    elapsed = time.perf_counter() - t0
    return {v.step_id: v for v in verdicts}, elapsed


def _step(step_id):
    return pa.step_by_id(step_id)


# --------------------------------------------------------------------------------------
# coverage, pinned verdicts, speed
# --------------------------------------------------------------------------------------


def test_every_step_has_a_verdict(run):
    verdicts, _ = run
    ids = [s.id for s in pa.PROOF_STEPS]
    assert len(ids) == len(set(ids))
    assert set(verdicts) == set(ids)
    assert all(v.verdict in (F, DNF, UND) for v in verdicts.values())
    assert {s.claim_id for s in pa.PROOF_STEPS} == set(pa.CLAIM_IDS)


def test_every_step_is_pinned():
    assert set(EXPECTED) == {s.id for s in pa.PROOF_STEPS}


@pytest.mark.parametrize("step_id", sorted(EXPECTED))
def test_pinned_verdict(run, step_id):
    verdicts, _ = run
    expected, _reason = EXPECTED[step_id]
    assert verdicts[step_id].verdict == expected


def test_no_step_undecided(run):
    verdicts, _ = run
    assert not [k for k, v in verdicts.items() if v.follows is None]


def test_intended_steps_follow(run):
    verdicts, _ = run
    for step_id, v in verdicts.items():
        if step_id.endswith("-intended"):
            assert v.follows is True, step_id


def test_step_ids_name_their_proof():
    # reports.proof_counts files a verdict under its proof by the id's prefix ("thm2-..." for "thm-2")
    for s in pa.PROOF_STEPS:
        assert s.id.split("-")[0] == s.claim_id.replace("-", ""), s.id


def test_check_all_filters_by_claim():
    only = pa.check_all("thm-5")
    assert only and all(_step(v.step_id).claim_id == "thm-5" for v in only)
    with pytest.raises(ValueError):
        pa.check_all("thm-9")


def test_render_markdown(run):
    verdicts, _ = run
    md = pa.render_markdown(list(verdicts.values()))
    assert md.startswith("| step | printed step | verdict |")
    for step_id in verdicts:
        assert f"`{step_id}`" in md
    assert "**does not follow**" in md and "**follows**" in md
    # one header, one separator and one row per step
    assert len(md.strip().splitlines()) == len(verdicts) + 2


# --------------------------------------------------------------------------------------
# counterexamples, re-evaluated exactly
# --------------------------------------------------------------------------------------


def _truth(rel, values):
    out = rel.xreplace(values)
    out = out.doit() if hasattr(out, "doit") else out
    if isinstance(out, (BooleanTrue, BooleanFalse)):
        return bool(out)
    return bool(sp.simplify(out))


@pytest.mark.parametrize(
    "step_id", sorted(k for k, (v, _) in EXPECTED.items() if v == DNF)
)
def test_counterexample_reevaluates(run, step_id):
    verdicts, _ = run
    v = verdicts[step_id]
    step = _step(step_id)
    assert v.certificate is None
    assert v.counterexample is not None
    values = {s: sp.Rational(val) for s, val in v.counterexample}
    assert step.symbols <= set(values), "every variable of the step is assigned"
    for s, val in values.items():
        assert isinstance(val, sp.Rational)
        if s.is_integer:
            assert val.is_integer, s
    for rel in (*step.domain, *step.premises):
        assert _truth(rel, values), (step_id, rel)
    assert not _truth(step.conclusion, values), step_id


def test_counterexamples_are_minimal_in_n():
    # suspected bugs of the brief: minimal counterexamples as computed by hand
    expect = {
        "thm2-i-Gstar-upper": {"n": 1, "D": 1, "Rmax": Fraction(1, 100), "T": 1},
        "thm2-i-Pminus-Rmin": {"n": 1, "m": 1, "Rmin": -1},
        "lem1-gu-expand": {"n": 2, "m": 1, "l": 1, "D": 1},
        "lem1-B4": {"n": 1, "m": 1, "l": 1, "Rmax": 0},
        "thm5-strict": {"n": 1, "m": 1, "l": 1},
        "thm5-target-implies": {"n": 1, "m": 1, "l": 1},
    }
    for step_id, want in expect.items():
        got = {s.name: Fraction(int(v.p), int(v.q)) for s, v in
               pa.check_step(_step(step_id)).counterexample}
        for name, value in want.items():
            assert got[name] == value, (step_id, name, got)


# --------------------------------------------------------------------------------------
# certificates, re-verified independently
# --------------------------------------------------------------------------------------


def _gaps(rel):
    """Independent gap normalisation: list of (gap, kind) with gap >= 0 / > 0 / == 0."""
    if isinstance(rel, sp.And):
        return [g for a in rel.args for g in _gaps(a)]
    if isinstance(rel, BooleanFalse):
        return [(sp.Integer(0), "gt")]
    if isinstance(rel, BooleanTrue):  # e.g. max(Mr, Mu) = Mr in the case Mr >= Mu
        return []
    lhs, rhs = rel.lhs, rel.rhs
    table = {
        sp.Equality: (lhs - rhs, "eq"),
        sp.StrictGreaterThan: (lhs - rhs, "gt"),
        sp.GreaterThan: (lhs - rhs, "ge"),
        sp.StrictLessThan: (rhs - lhs, "gt"),
        sp.LessThan: (rhs - lhs, "ge"),
    }
    return [table[type(rel)]]


def _flat(rel):
    if isinstance(rel, sp.And):
        return [r for a in rel.args for r in _flat(a)]
    return [rel]


def _coeffs(expr):
    expr = sp.expand(expr)
    if expr == 0:
        return {}
    gens = sorted(expr.free_symbols, key=str) or [sp.Symbol("_u")]
    return sp.Poly(expr, *gens).as_dict(), gens


def _nonneg(expr, slacks):
    expr = sp.expand(expr)
    if expr == 0:
        return True
    if not expr.free_symbols <= slacks:
        return False
    d, _ = _coeffs(expr)
    return all(c.is_Rational and c >= 0 for c in d.values())


def _positive(expr, positives):
    expr = sp.expand(expr)
    if expr == 0:
        return False
    d, gens = _coeffs(expr)
    return any(
        c > 0 and all(e == 0 or g in positives for g, e in zip(gens, exps, strict=False))
        for exps, c in d.items()
    )


def _reverify(step, cert):
    atoms = sorted(step.conclusion.atoms(sp.Max), key=sp.default_sort_key)
    if atoms:
        (atom,) = atoms
        a, b = atom.args
        assert len(cert.cases) == 2
        assert cert.cases[0].case_premises == (sp.Ge(a, b),)
        assert cert.cases[1].case_premises == (sp.Gt(b, a),)
        assert cert.cases[0].conclusion == step.conclusion.xreplace({atom: a})
        assert cert.cases[1].conclusion == step.conclusion.xreplace({atom: b})
    else:
        assert len(cert.cases) == 1
        assert cert.cases[0].case_premises == ()
        assert cert.cases[0].conclusion == step.conclusion
    for case in cert.cases:
        sub = dict(case.substitution)
        nonneg, positive = set(case.nonneg_slacks), set(case.positive_slacks)
        slacks = nonneg | positive
        for s in nonneg:
            assert s.is_nonnegative and not s.is_positive
        for s in positive:
            assert s.is_positive
        for value in sub.values():  # fully resolved
            assert not (value.free_symbols & set(sub))
        relations = [r for rel in (*step.domain, *step.premises, *case.case_premises)
                     for r in _flat(rel)]
        accounted = [a.relation for a in case.absorbed] + list(case.residual)
        assert sorted(map(sp.srepr, accounted)) == sorted(map(sp.srepr, relations))
        for ab in case.absorbed:  # the slack is exactly the gap: the map is onto
            ((gap, kind),) = _gaps(ab.relation)
            gsub = sp.expand(gap.xreplace(sub))
            if kind == "eq":
                assert gsub == 0 and ab.slack is None
                continue
            assert sp.expand(gsub - ab.slack - ab.offset) == 0
            assert ab.offset in (0, 1)
            if ab.offset == 1:
                assert kind == "gt" and gap.is_integer and ab.slack in nonneg
            elif kind == "gt":
                assert ab.slack in positive
            else:
                assert ab.slack in nonneg
        allowed = {}
        ineq = []
        for r in case.residual:
            for gap, kind in _gaps(r):
                if kind == "gt" and gap.is_integer:
                    gap, kind = gap - 1, "ge"
                g = sp.expand(gap.xreplace(sub))
                allowed[sp.srepr(g)] = kind
                if kind == "eq":
                    allowed[sp.srepr(sp.expand(-g))] = "eq"
                else:
                    ineq.append((g, kind))
        for (g1, k1) in ineq:
            for (g2, k2) in ineq:
                allowed.setdefault(
                    sp.srepr(sp.expand(g1 * g2)), "gt" if k1 == k2 == "gt" else "ge"
                )
        wanted = []
        for gap, kind in _gaps(case.conclusion):
            if kind == "eq":
                wanted += [(gap, "ge"), (-gap, "ge")]
            else:
                wanted.append((gap, kind))
        assert len(wanted) == len(case.gaps)
        for (gap, kind), gc in zip(wanted, case.gaps, strict=True):
            gsub = sp.expand(gap.xreplace(sub))
            assert sp.expand(gc.gap - gsub) == 0
            assert gc.strict == (kind == "gt")
            total = sp.Integer(0)
            for t in gc.terms:
                assert allowed.get(sp.srepr(sp.expand(t.factor))) == t.factor_kind
                assert _nonneg(t.multiplier, slacks)
                total += t.multiplier * t.factor
            assert sp.expand(gsub - total - gc.remainder) == 0
            assert _nonneg(gc.remainder, slacks)
            if gc.strict:
                assert _positive(gc.remainder, positive) or any(
                    t.factor_kind == "gt" and _positive(t.multiplier, positive)
                    for t in gc.terms
                )


@pytest.mark.parametrize(
    "step_id", sorted(k for k, (v, _) in EXPECTED.items() if v == F)
)
def test_certificate_reverifies(run, step_id):
    verdicts, _ = run
    v = verdicts[step_id]
    assert v.counterexample is None
    assert v.certificate is not None
    _reverify(_step(step_id), v.certificate)


SMALL_GRID = (
    (pa.n, (1, 2, 3)),
    (pa.D, (1, 2)),
    (pa.m, (1, 2, 3)),
    (pa.l, (1, 2)),
    (pa.Rmin, (Fraction(-1), Fraction(-3))),
    (pa.Rmax, (Fraction(0), Fraction(1))),
)


def test_certified_steps_have_no_grid_counterexample(run):
    """Cross-check of the two engines: no certified step is refuted (small grid)."""
    verdicts, _ = run
    for step_id, v in verdicts.items():
        if v.follows:
            assert pa.search_counterexample(_step(step_id), SMALL_GRID) is None, step_id


# --------------------------------------------------------------------------------------
# planted bugs
# --------------------------------------------------------------------------------------

W = sp.Symbol("w", real=True)


def _planted(step_id, premises, conclusion, domain=pa.DOM_T2):
    return pa.ProofStep(step_id, "thm-2", "planted", "planted", tuple(premises), conclusion,
                        "planted", tuple(domain))


def test_planted_sign_error_is_refuted():
    step = _planted("planted-sign", [sp.Ge(W, -pa.m)], sp.Ge(pa.Rmin * W, pa.m * pa.Rmin))
    v = pa.check_step(step)
    assert v.follows is False and v.certificate is None
    values = dict(v.counterexample)
    assert values[W] > values[pa.m]  # Rmin*w >= m*Rmin means w <= m


def test_planted_brief_example_is_refuted():
    # "x >= -m => Rmin x <= m Rmin": the sign error of the brief
    step = _planted("planted-brief", [sp.Ge(W, -pa.m)], sp.Le(pa.Rmin * W, pa.m * pa.Rmin))
    assert pa.check_step(step).follows is False


def test_planted_true_step_is_certified():
    step = _planted("planted-true", [sp.Ge(W, -pa.m)], sp.Le(pa.Rmin * W, -pa.m * pa.Rmin))
    v = pa.check_step(step)
    assert v.follows is True
    _reverify(step, v.certificate)


def test_planted_flipped_true_step_is_refuted():
    true = _step("thm2-ii-mn")
    flipped = _planted(
        "planted-flip", true.premises, sp.Gt(true.conclusion.lhs, true.conclusion.rhs)
    )
    assert pa.check_step(true).follows is True
    v = pa.check_step(flipped)
    assert v.follows is False


def test_planted_strict_from_nonstrict_is_refuted():
    step = _planted("planted-strict", [sp.Le(W, 0)], sp.Lt(W, 0))
    v = pa.check_step(step)
    assert v.follows is False and dict(v.counterexample)[W] == 0


def test_planted_product_needs_both_signs():
    # (Rhat - Rmin) * w >= 0 needs w >= 0; with w free it must not be certified
    step = _planted("planted-product", [sp.Ge(pa.Rhat, pa.Rmin)],
                    sp.Ge(pa.Rhat * W, pa.Rmin * W))
    assert pa.check_step(step).follows is False
    ok = _planted("planted-product-ok", [sp.Ge(pa.Rhat, pa.Rmin), sp.Ge(W, 0)],
                  sp.Ge(pa.Rhat * W, pa.Rmin * W))
    assert pa.check_step(ok).follows is True


def test_integer_rounding_only_for_integers():
    x, y = sp.symbols("x_r y_r", real=True)
    i, j = sp.symbols("i_z j_z", integer=True)
    real_step = _planted("planted-real-round", [sp.Lt(x, y)], sp.Le(x - y, -1))
    int_step = _planted("planted-int-round", [sp.Lt(i, j)], sp.Le(i - j, -1))
    assert pa.check_step(int_step).follows is True
    assert pa.check_step(real_step).follows is not True


def test_unknown_claim_rejected():
    with pytest.raises(ValueError):
        pa.ProofStep("x", "thm-9", "", "", (), sp.Le(W, 0), "", ())


def test_premises_and_domain_must_be_tuples():
    # a table row written with a list (or "(x)" for "(x,)") is refused with the row's id
    with pytest.raises(ValueError, match="row-1: premises must be a tuple"):
        pa.ProofStep("row-1", "thm-2", "", "", [sp.Le(W, 0)], sp.Le(W, 0), "", ())
    with pytest.raises(ValueError, match="row-2: domain must be a tuple"):
        pa.ProofStep("row-2", "thm-2", "", "", (), sp.Le(W, 0), "", sp.Ge(W, 0))
