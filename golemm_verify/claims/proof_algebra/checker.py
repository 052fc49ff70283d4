"""The interpreter of the proof tables: certify, refute, or leave undecided each :class:`ProofStep`.

:func:`check_step` decides a step in three ways, in this order:

1. **Proof.**  Every domain fact or premise of the form ``v REL expr`` (``v`` a
   symbol) is absorbed into a reparametrisation with a fresh non-negative slack,
   for example ``Rmin = -a`` (``a > 0``), ``Rmax = b``, ``D = 1 + d``, ``l = 1 + x``,
   ``m = l + y``, ``n = m + z``, ``Rt = n((Rmin - Rmax)D + Rmin) - t`` and
   ``P* - P^g = -1 - p``.  The slack equals the gap of the fact it replaces, so
   the substitution maps the slack orthant *onto* the set the facts describe.
   The remaining premises stay as gaps ``g_i >= 0`` (``> 0``, ``= 0``).  A
   certificate is an exact identity ``conclusion_gap = sum_i mu_i g_i + R`` in
   which every multiplier ``mu_i`` and the remainder ``R`` are polynomials with
   non-negative rational coefficients in the slacks (multipliers are searched by
   a small linear programme over monomials of degree <= 2, then rounded to
   rationals and re-verified exactly with sympy).  A strict conclusion needs a
   strictly positive part: a positive coefficient of ``R`` on a monomial made of
   strictly positive slacks only (or a constant), or such a multiplier on a
   strict premise.  Integer facts are used through one rule only: a strict
   inequality between integer-valued expressions ``e1 < e2`` is strengthened to
   ``e1 <= e2 - 1``.  ``max`` in a conclusion is eliminated by an exhaustive case
   split (``A >= B`` / ``B > A``).
2. **Refutation.**  A grid of exact values (``n <= 4``, ``1 <= l <= m <= n``,
   ``D in 1..5``, ``Rmin in {-1, -1/2, -3, -10}``, ``Rmax in {0, 1/100, 1, 10}``;
   every other variable takes values on the boundaries the premises put on it,
   and +-1, +-1/2 around them) is searched, in the order smallest ``n``, then
   ``D``, ``m``, ``l``, ``Rmin``, ``Rmax``, for an assignment satisfying domain and
   premises but violating the conclusion.  The first one found is returned.
3. Otherwise the step is **undecided** (``follows is None``).

A step is never reported as following without a certificate.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import sympy as sp
from scipy.optimize import linprog
from sympy.logic.boolalg import BooleanFalse, BooleanTrue
from sympy.printing.pycode import PythonCodePrinter

from . import lem1, thm2, thm5
from .step import CLAIM_IDS, ProofStep
from .symbols import D, Rmax, Rmin, l, m, n

#: Every encoded step, in proof order: Theorem 2, Lemma 7 (= Lemma 1), Theorem 5.
PROOF_STEPS = thm2.STEPS + lem1.STEPS + thm5.STEPS

#: Slack names of the standard reparametrisation (the rest are called ``s_<symbol>``).
_STANDARD_SLACK = {
    "Rmin": "a", "Rmax": "b", "D": "d", "l": "x", "m": "y", "n": "z", "Rt": "t", "Pd": "p",
}

# --------------------------------------------------------------------------------------
# Certificates and verdicts
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Absorbed:
    """A fact ``v REL expr`` replaced by ``v = expr +- (offset + slack)``.

    Under the final substitution the fact's gap (see :func:`relation_gaps`) equals
    ``slack + offset`` (``0`` for an equation), so the slack orthant is mapped onto
    the set the fact describes; ``offset == 1`` marks the integer-rounding rule.
    """

    relation: sp.Basic
    symbol: sp.Symbol
    slack: sp.Symbol | None
    offset: int


@dataclass(frozen=True)
class Term:
    """``multiplier * factor`` in a certificate; ``factor`` is a substituted premise gap
    (or a product of two), ``multiplier`` a non-negative-coefficient polynomial."""

    label: str
    factor: sp.Expr
    factor_kind: str  # "ge", "gt" or "eq"
    multiplier: sp.Expr


@dataclass(frozen=True)
class GapCertificate:
    """``gap == sum(t.multiplier * t.factor for t in terms) + remainder`` exactly."""

    relation: sp.Basic  # the single inequality certified, e.g. ``Ge(gap_original, 0)``
    gap: sp.Expr  # the conclusion gap after substitution
    strict: bool
    terms: tuple
    remainder: sp.Expr

    def summary(self) -> str:
        parts = [f"({sp.sstr(t.multiplier)})*[{t.label}]" for t in self.terms]
        if not parts:
            return f"{sp.sstr(self.gap)} (non-negative coefficients)"
        return f"{sp.sstr(self.gap)} = " + " + ".join(parts + [sp.sstr(self.remainder)])


@dataclass(frozen=True)
class CaseCertificate:
    """A certificate for one case of the max-elimination (one case if no max)."""

    case_premises: tuple
    conclusion: sp.Basic
    substitution: tuple  # ((symbol, expression in slacks), ...)
    nonneg_slacks: tuple
    positive_slacks: tuple
    absorbed: tuple
    residual: tuple  # relations kept as premise gaps
    gaps: tuple  # GapCertificate per conclusion gap

    @property
    def substitution_dict(self) -> dict:
        return dict(self.substitution)


@dataclass(frozen=True)
class Certificate:
    cases: tuple

    def summary(self) -> str:
        out = []
        for case in self.cases:
            sub = ", ".join(
                f"{ab.slack} = {sp.sstr(relation_gaps(ab.relation)[0][0] - ab.offset)}"
                for ab in case.absorbed
                if ab.slack is not None and ab.symbol.name in _STANDARD_SLACK
            )
            pre = ""
            if case.case_premises:
                pre = "case " + ", ".join(sp.sstr(r) for r in case.case_premises) + ": "
            body = "; ".join(g.summary() for g in case.gaps) or "trivial"
            out.append(f"{pre}{body}" + (f" [slacks: {sub}]" if sub else ""))
        return " || ".join(out)


@dataclass(frozen=True)
class StepVerdict:
    step_id: str
    follows: bool | None
    method: str
    certificate: Certificate | None = None
    counterexample: tuple | None = None  # ((symbol, sympy Rational), ...)

    @property
    def verdict(self) -> str:
        return {True: "follows", False: "does not follow", None: "undecided"}[self.follows]

    @property
    def assignment(self) -> dict:
        return dict(self.counterexample or ())

    def evidence(self) -> str:
        if self.certificate is not None:
            return self.certificate.summary()
        if self.counterexample is not None:
            return ", ".join(f"{s}={v}" for s, v in self.counterexample)
        return self.method


# --------------------------------------------------------------------------------------
# Relations as gaps
# --------------------------------------------------------------------------------------


def _flatten(rel: sp.Basic) -> list:
    if isinstance(rel, sp.And):
        return [r for a in rel.args for r in _flatten(a)]
    if isinstance(rel, BooleanTrue):
        return []
    return [rel]


def relation_gaps(rel: sp.Basic) -> list:
    """``[(gap, kind)]`` with ``rel`` equivalent to ``gap >= 0`` / ``> 0`` / ``== 0``.

    >>> relation_gaps(sp.Le(Rmin, Rmax))
    [(Rmax - Rmin, 'ge')]
    """
    out = []
    for r in _flatten(rel):
        if isinstance(r, BooleanFalse):
            out.append((sp.Integer(0), "gt"))
        elif isinstance(r, sp.Equality):
            out.append((sp.expand(r.lhs - r.rhs), "eq"))
        elif isinstance(r, sp.StrictGreaterThan):
            out.append((sp.expand(r.lhs - r.rhs), "gt"))
        elif isinstance(r, sp.GreaterThan):
            out.append((sp.expand(r.lhs - r.rhs), "ge"))
        elif isinstance(r, sp.StrictLessThan):
            out.append((sp.expand(r.rhs - r.lhs), "gt"))
        elif isinstance(r, sp.LessThan):
            out.append((sp.expand(r.rhs - r.lhs), "ge"))
        else:  # pragma: no cover - guarded by ProofStep.__post_init__
            raise TypeError(f"not a relation: {r!r}")
    return out


def _integer_rounded(gap: sp.Expr, kind: str) -> tuple:
    """The integer-rounding rule: an integer-valued ``gap > 0`` is ``gap - 1 >= 0``."""
    if kind == "gt" and gap.is_integer:
        return gap - 1, "ge", 1
    return gap, kind, 0


def _absorb_form(rel: sp.Basic):
    """``(v, expr, kind)`` if ``rel`` reads ``v REL expr`` with a bare symbol ``v``.

    ``kind`` says ``v >= expr`` ("ge"), ``v > expr`` ("gt"), ``v <= expr`` ("le"),
    ``v < expr`` ("lt") or ``v == expr`` ("eq").
    """
    flip = {"ge": "le", "gt": "lt", "le": "ge", "lt": "gt", "eq": "eq"}
    if isinstance(rel, sp.Equality):
        kind = "eq"
    elif isinstance(rel, sp.StrictGreaterThan):
        kind = "gt"
    elif isinstance(rel, sp.GreaterThan):
        kind = "ge"
    elif isinstance(rel, sp.StrictLessThan):
        kind = "lt"
    elif isinstance(rel, sp.LessThan):
        kind = "le"
    else:
        return None
    forms = []
    if isinstance(rel.lhs, sp.Symbol):
        forms.append((rel.lhs, rel.rhs, kind))
    if isinstance(rel.rhs, sp.Symbol):
        forms.append((rel.rhs, rel.lhs, flip[kind]))
    return forms


# --------------------------------------------------------------------------------------
# Proof: reparametrisation + non-negative combination
# --------------------------------------------------------------------------------------


def _slack_symbol(var: sp.Symbol, used: set, positive: bool) -> sp.Symbol:
    base = _STANDARD_SLACK.get(var.name, f"s_{var.name}")
    name = base
    i = 2
    while name in used:
        name = f"{base}{i}"
        i += 1
    used.add(name)
    return sp.Symbol(name, positive=True) if positive else sp.Symbol(name, nonnegative=True)


def _reparametrise(relations: Sequence) -> tuple:
    """Absorb ``v REL expr`` facts into a substitution; return it with the rest."""
    sub: dict = {}
    absorbed: list = []
    residual: list = []
    used: set = set()
    nonneg: list = []
    positive: list = []
    for rel in relations:
        for r in _flatten(rel):
            done = False
            for v, expr, kind in _absorb_form(r) or []:
                if v in sub:
                    continue
                e_res = sp.expand(expr.xreplace(sub))
                if v in e_res.free_symbols:
                    continue
                if kind == "eq":
                    value, slack, offset = e_res, None, 0
                else:
                    gap = (v - expr) if kind in ("ge", "gt") else (expr - v)
                    strict = kind in ("gt", "lt")
                    offset = 0
                    if strict and gap.is_integer:
                        strict, offset = False, 1
                    slack = _slack_symbol(v, used, positive=strict)
                    (positive if strict else nonneg).append(slack)
                    sign = 1 if kind in ("ge", "gt") else -1
                    value = e_res + sign * (slack + offset)
                sub = {u: sp.expand(val.xreplace({v: value})) for u, val in sub.items()}
                sub[v] = sp.expand(value)
                absorbed.append(Absorbed(r, v, slack, offset))
                done = True
                break
            if not done:
                residual.append(r)
    return sub, absorbed, residual, tuple(nonneg), tuple(positive)


def _poly_dict(expr: sp.Expr, gens: Sequence) -> dict | None:
    gens = list(gens) or [sp.Dummy("u")]
    try:
        poly = sp.Poly(sp.expand(expr), *gens)
    except sp.PolynomialError:
        return None
    out = {}
    for exps, coeff in poly.as_dict().items():
        if not coeff.is_Rational:
            return None
        out[exps] = Fraction(int(coeff.p), int(coeff.q))
    return out


def _monomials(nvars: int, max_deg: int) -> list:
    out = [tuple([0] * nvars)]
    for deg in range(1, max_deg + 1):
        for combo in itertools.combinations_with_replacement(range(nvars), deg):
            e = [0] * nvars
            for i in combo:
                e[i] += 1
            out.append(tuple(e))
    return out


def _is_nonneg_poly(expr: sp.Expr, slacks: set) -> bool:
    expr = sp.expand(expr)
    if expr == 0:
        return True
    if not expr.free_symbols <= slacks:
        return False
    if not expr.free_symbols:
        return bool(expr.is_Rational and expr >= 0)
    d = _poly_dict(expr, sorted(expr.free_symbols, key=str))
    return d is not None and all(c >= 0 for c in d.values())


def _has_positive_part(expr: sp.Expr, positives: set) -> bool:
    """``expr`` (a non-negative-coefficient polynomial) is > 0 on the slack orthant."""
    expr = sp.expand(expr)
    if expr == 0:
        return False
    if not expr.free_symbols:
        return bool(expr.is_Rational and expr > 0)
    gens = sorted(expr.free_symbols, key=str)
    d = _poly_dict(expr, gens)
    if d is None:
        return False
    for exps, c in d.items():
        if c > 0 and all(e == 0 or g in positives for g, e in zip(gens, exps, strict=True)):
            return True
    return False


def _search_gap_certificate(
    relation: sp.Basic,
    gap: sp.Expr,
    strict: bool,
    residual_gaps: Sequence,
    nonneg: Sequence,
    positive: Sequence,
) -> GapCertificate | None:
    """Find ``gap = sum mu_i g_i + R`` (see the module docstring) or return ``None``."""
    slack_set = set(nonneg) | set(positive)
    pos_set = set(positive)
    gap = sp.expand(gap)
    # 0. direct: the substituted gap is already a non-negative polynomial
    if _is_nonneg_poly(gap, slack_set) and (not strict or _has_positive_part(gap, pos_set)):
        return GapCertificate(relation, gap, strict, (), gap)
    syms = set(gap.free_symbols)
    for _, g, _ in residual_gaps:
        syms |= g.free_symbols
    slacks = sorted(syms & slack_set, key=str)
    free = sorted(syms - slack_set, key=str)
    gens = slacks + free
    ns = len(slacks)
    cdict = _poly_dict(gap, gens)
    if cdict is None:
        return None
    factors = []  # (label, expr, kind, dict)
    for label, g, kind in residual_gaps:
        gd = _poly_dict(g, gens)
        if gd is None:
            continue
        factors.append((label, g, kind, gd))
        if kind == "eq":
            factors.append((label, -g, kind, {e: -c for e, c in gd.items()}))
    ineq = [f for f in factors if f[2] != "eq"]
    if not factors:
        return None
    for max_deg in (0, 1, 2):
        cols = []  # (factor index or pair, exps of multiplier monomial (slacks only), dict)
        for mono in _monomials(ns, max_deg):
            full = mono + (0,) * len(free)
            for fi, (_, _, _, gd) in enumerate(factors):
                shifted = {
                    tuple(a + b for a, b in zip(e, full, strict=True)): c for e, c in gd.items()
                }
                cols.append(((fi,), mono, shifted))
        if max_deg >= 1:
            for i, j in itertools.combinations_with_replacement(range(len(ineq)), 2):
                di, dj = ineq[i][3], ineq[j][3]
                prod: dict = {}
                for e1, c1 in di.items():
                    for e2, c2 in dj.items():
                        e = tuple(a + b for a, b in zip(e1, e2, strict=True))
                        prod[e] = prod.get(e, 0) + c1 * c2
                prod = {e: c for e, c in prod.items() if c != 0}
                cols.append((("p", i, j), (0,) * ns, prod))
        cert = _solve_lp(
            relation, gap, strict, cdict, cols, factors, ineq, gens, ns, slack_set, pos_set
        )
        if cert is not None:
            return cert
    return None


def _col_is_strict(col, factors, ineq, gens, ns, pos_set) -> bool:
    key, mono, _ = col
    mono_strict = all(e == 0 or gens[i] in pos_set for i, e in enumerate(mono[:ns]))
    if key[0] == "p":
        return ineq[key[1]][2] == "gt" and ineq[key[2]][2] == "gt"
    return factors[key[0]][2] == "gt" and mono_strict


def _solve_lp(relation, gap, strict, cdict, cols, factors, ineq, gens, ns, slack_set, pos_set):
    monos = set(cdict)
    for _, _, d in cols:
        monos |= set(d)
    monos = sorted(monos)
    nfree_start = ns

    def is_free(e):
        return any(x > 0 for x in e[nfree_start:])

    def is_strict_mono(e):
        return all(x == 0 or (i < ns and gens[i] in pos_set) for i, x in enumerate(e))

    ncol = len(cols)
    nvar = ncol + (1 if strict else 0)
    a_ub, b_ub, a_eq, b_eq = [], [], [], []
    for e in monos:
        row = np.zeros(nvar)
        for j, (_, _, d) in enumerate(cols):
            if e in d:
                row[j] = float(d[e])
        rhs = float(cdict.get(e, 0))
        if is_free(e):
            a_eq.append(row)
            b_eq.append(rhs)
        else:
            a_ub.append(row)
            b_ub.append(rhs)
    weights = np.zeros(nvar)
    for j, (_, mono, _) in enumerate(cols):
        weights[j] = 1.0 + sum(mono)
    strict_cols = [_col_is_strict(c, factors, ineq, gens, ns, pos_set) for c in cols]
    bounds = [(0, None)] * ncol
    if strict:
        # eps <= sum_{strict monomials} R_M + sum_{strict columns} lambda_j
        row = np.zeros(nvar)
        row[-1] = 1.0
        rhs = 0.0
        for e in monos:
            if is_strict_mono(e):
                rhs += float(cdict.get(e, 0))
                for j, (_, _, d) in enumerate(cols):
                    if e in d:
                        row[j] += float(d[e])
        for j, s in enumerate(strict_cols):
            if s:
                row[j] -= 1.0
        a_ub.append(row)
        b_ub.append(rhs)
        bounds = bounds + [(0, 1)]
    kw = {
        "A_ub": np.array(a_ub) if a_ub else None,
        "b_ub": np.array(b_ub) if b_ub else None,
        "A_eq": np.array(a_eq) if a_eq else None,
        "b_eq": np.array(b_eq) if b_eq else None,
        "bounds": bounds,
        "method": "highs",
    }
    if strict:
        obj = np.zeros(nvar)
        obj[-1] = -1.0
        res = linprog(obj, **kw)
        if res.status != 0 or -res.fun < 1e-9:
            return None
        eps = -res.fun
        kw["bounds"] = bounds[:-1] + [(eps / 2, 1)]
        res2 = linprog(np.concatenate([weights[:-1], [0.0]]), **kw)
        if res2.status == 0:
            res = res2
    else:
        res = linprog(weights, **kw)
        if res.status != 0:
            return None
    for max_den in (1, 12, 1000, 10**6):
        lam = [
            Fraction(float(v)).limit_denominator(max_den) if v > 1e-10 else Fraction(0)
            for v in res.x[:ncol]
        ]
        cert = _exact_gap_certificate(
            relation, gap, strict, lam, cols, factors, ineq, gens, ns, slack_set, pos_set
        )
        if cert is not None:
            return cert
    return None


def _exact_gap_certificate(
    relation, gap, strict, lam, cols, factors, ineq, gens, ns, slack_set, pos_set
):
    mult_by_factor: dict = {}
    for lj, (key, mono, _) in zip(lam, cols, strict=True):
        if lj == 0:
            continue
        mon_expr = sp.Integer(1)
        for g, e in zip(gens[:ns], mono, strict=True):
            if e:
                mon_expr *= g**e
        mult_by_factor[key] = mult_by_factor.get(key, 0) + sp.Rational(
            lj.numerator, lj.denominator
        ) * mon_expr
    terms = []
    total = sp.Integer(0)
    for key, mult in mult_by_factor.items():
        if key[0] == "p":
            fa, fb = ineq[key[1]], ineq[key[2]]
            label = f"{fa[0]} * {fb[0]}"
            factor = sp.expand(fa[1] * fb[1])
            kind = "gt" if fa[2] == "gt" and fb[2] == "gt" else "ge"
        else:
            label, factor, kind, _ = factors[key[0]]
        mult = sp.expand(mult)
        terms.append(Term(label, factor, kind, mult))
        total += mult * factor
    remainder = sp.expand(gap - total)
    if not _is_nonneg_poly(remainder, slack_set):
        return None
    for t in terms:
        if not _is_nonneg_poly(t.multiplier, slack_set):
            return None
    if strict:
        ok = _has_positive_part(remainder, pos_set) or any(
            t.factor_kind == "gt" and _has_positive_part(t.multiplier, pos_set) for t in terms
        )
        if not ok:
            return None
    return GapCertificate(relation, gap, strict, tuple(terms), remainder)


def _minmax_cases(conclusion: sp.Basic) -> list:
    """Exhaustive case split eliminating ``Max``/``Min`` atoms of ``conclusion``."""
    atoms = sorted(conclusion.atoms(sp.Max, sp.Min), key=sp.default_sort_key)
    if not atoms:
        return [((), conclusion)]
    atom = atoms[0]
    if len(atom.args) != 2:
        raise ValueError("only binary max/min are supported")
    a, b = atom.args
    if isinstance(atom, sp.Max):
        splits = [(sp.Ge(a, b), a), (sp.Gt(b, a), b)]
    else:
        splits = [(sp.Le(a, b), a), (sp.Lt(b, a), b)]
    out = []
    for extra, value in splits:
        for more, concl in _minmax_cases(conclusion.xreplace({atom: value})):
            out.append(((extra, *more), concl))
    return out


def _prove(step: ProofStep) -> Certificate | None:
    cases = []
    for case_premises, conclusion in _minmax_cases(step.conclusion):
        relations = (*step.domain, *step.premises, *case_premises)
        sub, absorbed, residual, nonneg, positive = _reparametrise(relations)
        residual_gaps = []
        for r in residual:
            for g, kind in relation_gaps(r):
                g2, kind2, _ = _integer_rounded(g, kind)
                residual_gaps.append((sp.sstr(r), sp.expand(g2.xreplace(sub)), kind2))
        gap_certs = []
        for g, kind in relation_gaps(conclusion):
            pieces = [(g, "ge"), (-g, "ge")] if kind == "eq" else [(g, kind)]
            for gg, kk in pieces:
                rel = sp.Gt(gg, 0) if kk == "gt" else sp.Ge(gg, 0)
                cert = _search_gap_certificate(
                    rel, gg.xreplace(sub), kk == "gt", residual_gaps, nonneg, positive
                )
                if cert is None:
                    return None
                gap_certs.append(cert)
        cases.append(
            CaseCertificate(
                case_premises=tuple(case_premises),
                conclusion=conclusion,
                substitution=tuple(sorted(sub.items(), key=lambda kv: kv[0].name)),
                nonneg_slacks=nonneg,
                positive_slacks=positive,
                absorbed=tuple(absorbed),
                residual=tuple(residual),
                gaps=tuple(gap_certs),
            )
        )
    return Certificate(tuple(cases))


# --------------------------------------------------------------------------------------
# Refutation: exact grid search
# --------------------------------------------------------------------------------------


class _FractionPrinter(PythonCodePrinter):
    """Print rationals as ``Fraction(p, q)`` so that lambdified code stays exact."""

    def _print_Rational(self, expr):  # noqa: N802 - sympy printer protocol
        return f"Fraction({expr.p}, {expr.q})"

    _print_Half = _print_Rational


def _compile(expr: sp.Expr) -> tuple:
    syms = tuple(sorted(expr.free_symbols, key=str))
    fn = sp.lambdify(
        syms,
        expr,
        modules=[{"Fraction": Fraction, "max": max, "min": min}],
        printer=_FractionPrinter,
        dummify=True,
    )
    return syms, fn


def _holds(value: Fraction, kind: str) -> bool:
    if kind == "ge":
        return value >= 0
    if kind == "gt":
        return value > 0
    return value == 0


#: Grid of the refutation search, in the order that defines "minimal".
GRID = (
    (n, (1, 2, 3, 4)),
    (D, (1, 2, 3, 4, 5)),
    (m, (1, 2, 3, 4)),
    (l, (1, 2, 3, 4)),
    (Rmin, (Fraction(-1), Fraction(-1, 2), Fraction(-3), Fraction(-10))),
    (Rmax, (Fraction(0), Fraction(1, 100), Fraction(1), Fraction(10))),
)
_OFFSETS = (Fraction(0), Fraction(-1), Fraction(1), Fraction(-1, 2), Fraction(1, 2))
_REFUTE_BUDGET = 400_000


def _linear_parts(gap: sp.Expr, v: sp.Symbol):
    if gap.has(sp.Max, sp.Min):
        return None
    try:
        poly = sp.Poly(gap, v)
    except sp.PolynomialError:
        return None
    if poly.degree() != 1:
        return None
    c1 = poly.coeff_monomial(v)
    c0 = sp.expand(gap - c1 * v)
    return c1, c0


def search_counterexample(step: ProofStep, grid: Sequence | None = None) -> tuple | None:
    """The first grid assignment (``grid`` defaults to :data:`GRID`) satisfying the domain
    and premises of ``step`` but violating its conclusion, as ``((symbol, Rational), ...)``,
    or ``None``."""
    return _refute(step, GRID if grid is None else grid)[0]


def _refute(step: ProofStep, grid_spec: Sequence = GRID) -> tuple:
    """``(counterexample or None, number of points tried, truncated?)``."""
    rel_gaps = []  # (syms, fn, kind)
    linear: dict = {}
    for rel in (*step.domain, *step.premises):
        for g, kind in relation_gaps(rel):
            syms, fn = _compile(g)
            rel_gaps.append((frozenset(syms), syms, fn, kind))
    concl_gaps = [(*_compile(g), kind) for g, kind in relation_gaps(step.conclusion)]
    all_syms = set(step.symbols)
    grid = [(s, vals) for s, vals in grid_spec if s in all_syms]
    grid_syms = [s for s, _ in grid]
    aux = sorted(all_syms - set(grid_syms), key=str)
    # static order of the auxiliary variables: each one as soon as a relation linear
    # in it involves only variables already assigned
    n_hyp: dict = {}
    for pos, rel in enumerate((*step.domain, *step.premises, step.conclusion)):
        for g, _ in relation_gaps(rel):
            for v in sorted(g.free_symbols & set(aux), key=str):
                parts = _linear_parts(g, v)
                if parts is None:
                    continue
                c1, c0 = parts
                need = (c1.free_symbols | c0.free_symbols) - {v}
                linear.setdefault(v, []).append((frozenset(need), _compile(c1), _compile(c0)))
                if pos < len(step.domain) + len(step.premises):
                    n_hyp[v] = len(linear[v])
    order: list = []
    assigned = set(grid_syms)
    remaining = list(aux)
    while remaining:
        # prefer a variable bounded by a domain fact or premise over one bounded only by
        # the conclusion, so that its candidates are the premises' extreme values
        pick = next(
            (v for v in remaining
             if any(need <= assigned for need, _, _ in linear.get(v, [])[: n_hyp.get(v, 0)])),
            None,
        ) or next(
            (v for v in remaining if any(need <= assigned for need, _, _ in linear.get(v, []))),
            remaining[0],
        )
        order.append(pick)
        assigned.add(pick)
        remaining.remove(pick)
    seq = grid_syms + order
    position = {s: i for i, s in enumerate(seq)}
    checks_at: dict = {i: [] for i in range(len(seq))}
    for symset, syms, fn, kind in rel_gaps:
        last = max((position[s] for s in symset), default=0)
        checks_at[last].append((syms, fn, kind))
    counter = [0]

    def ok_at(i: int, assign: dict) -> bool:
        for syms, fn, kind in checks_at[i]:
            if not _holds(Fraction(fn(*[assign[s] for s in syms])), kind):
                return False
        return True

    def violated(assign: dict) -> bool:
        for syms, fn, kind in concl_gaps:
            if not _holds(Fraction(fn(*[assign[s] for s in syms])), kind):
                return True
        return False

    def candidates(v: sp.Symbol, assign: dict) -> list:
        raw: list = []
        for need, (s1, f1), (s0, f0) in linear.get(v, []):
            if not need <= assign.keys():
                continue
            c1 = Fraction(f1(*[assign[s] for s in s1]))
            if c1 == 0:
                continue
            raw.append(-Fraction(f0(*[assign[s] for s in s0])) / c1)
        vals: list = []
        for s in raw:
            if v.is_integer:
                base = {math.floor(s), math.ceil(s)}
                vals.extend(Fraction(b + o) for b in sorted(base) for o in (0, -1, 1))
            else:
                vals.extend(s + o for o in _OFFSETS)
        vals.append(Fraction(0))
        seen: set = set()
        return [x for x in vals if not (x in seen or seen.add(x))]

    def dfs(i: int, assign: dict):
        if counter[0] > _REFUTE_BUDGET:
            return None
        if i == len(seq):
            return dict(assign) if violated(assign) else None
        v = seq[i]
        values = grid[i][1] if i < len(grid) else candidates(v, assign)
        for val in values:
            counter[0] += 1
            assign[v] = Fraction(val)
            if ok_at(i, assign):
                found = dfs(i + 1, assign)
                if found is not None:
                    return found
            del assign[v]
        return None

    found = dfs(0, {})
    if found is None:
        return None, counter[0], counter[0] > _REFUTE_BUDGET
    cex = tuple(
        (s, sp.Rational(found[s].numerator, found[s].denominator)) for s in seq
    )
    return cex, counter[0], False


# --------------------------------------------------------------------------------------
# Public API
# --------------------------------------------------------------------------------------


def check_step(step: ProofStep) -> StepVerdict:
    """Certify, refute, or leave undecided one :class:`ProofStep` (see module docstring)."""
    cert = _prove(step)
    if cert is not None:
        nterms = sum(len(g.terms) for c in cert.cases for g in c.gaps)
        how = "direct" if nterms == 0 else f"{nterms} premise multiplier(s)"
        return StepVerdict(
            step.id, True, f"certificate (reparametrisation, {how})", certificate=cert
        )
    cex, tried, truncated = _refute(step)
    if cex is not None:
        return StepVerdict(
            step.id, False, f"counterexample (exact grid search, {tried} nodes)",
            counterexample=cex,
        )
    note = " (search truncated)" if truncated else ""
    return StepVerdict(
        step.id, None,
        f"undecided: no certificate with multipliers of degree <= 2 and no counterexample "
        f"on the grid ({tried} nodes){note}",
    )


def step_by_id(step_id: str) -> ProofStep:
    for s in PROOF_STEPS:
        if s.id == step_id:
            return s
    raise KeyError(step_id)


def check_all(claim_id: str | None = None) -> list:
    """Verdicts for every step of ``claim_id`` (all three proofs if ``None``)."""
    if claim_id is not None and claim_id not in CLAIM_IDS:
        raise ValueError(f"unknown claim_id {claim_id!r}; expected one of {CLAIM_IDS}")
    return [check_step(s) for s in PROOF_STEPS if claim_id in (None, s.claim_id)]


def timed_check_all(claim_id: str | None = None) -> tuple:
    """``(verdicts, seconds)``: :func:`check_all` with its wall-clock time."""
    t0 = time.perf_counter()
    out = check_all(claim_id)
    return out, time.perf_counter() - t0
