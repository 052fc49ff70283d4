"""Step-by-step check of the algebra in the paper's appendix proofs.

This module checks, one line at a time, the inequality chains of three appendix
proofs of the GOLeMM paper (``/work/shared/paper/golemm-paper.md``):

* ``"thm-2"``: Appendix A.1.1, proof of Theorem 2 (the optimal WVF has mastery),
  parts (i) and (ii) and the concluding contradiction;
* ``"lem-1"``: Appendix A.1.2, proof of Lemma 7, which is the appendix version of
  Lemma 1 (``Q*(s, a) = max over reachable joint goals of the WVF``);
* ``"thm-5"``: Appendix A.1.2, proof of Theorem 5 (zero-shot inference over all
  joint goals).

Lemma 5 (``m Rmin D <= Q(s, g_r, a) <= m Rmax D``) and Lemma 6
(``Rmin (D - 1) <= E[sum_{t=0}^{T^i - 1} R] <= Rmax (D - 1)``) are used only as
stated: their proofs are elided in the paper.

Every printed inequality/implication line is a :class:`ProofStep`: its premises are
the line(s) it is derived from plus the facts its justification cites, its
conclusion is the printed line (faithfully, typos included; a step with the
suffix ``-intended`` carries the evident intended reading next to it).  Sums over
agent sets are written with scalar symbols (``SumdG`` for
``sum_{i in I~}(G^{*,i} - G^{g,i})`` and so on) and the summation fact the line
uses is an explicit premise (for example ``SumdG <= m * dG_max``: a sum of ``m``
terms is at most ``m`` times its largest term).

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

>>> v = check_step(step_by_id("thm2-i-Pminus-Rmin"))
>>> v.verdict
'does not follow'
>>> v2 = check_step(step_by_id("thm2-i-Pminus-Rmin-intended"))
>>> v2.verdict, v2.certificate is not None
('follows', True)
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import sympy as sp
from scipy.optimize import linprog
from sympy.logic.boolalg import BooleanFalse, BooleanTrue
from sympy.printing.pycode import PythonCodePrinter

__all__ = [
    "CLAIM_IDS",
    "PROOF_STEPS",
    "Absorbed",
    "CaseCertificate",
    "Certificate",
    "GapCertificate",
    "ProofStep",
    "StepVerdict",
    "Term",
    "check_all",
    "check_step",
    "relation_gaps",
    "render_markdown",
    "search_counterexample",
    "step_by_id",
]

CLAIM_IDS = ("thm-2", "lem-1", "thm-5")

# --------------------------------------------------------------------------------------
# Symbols
# --------------------------------------------------------------------------------------

Rmin, Rmax = sp.symbols("Rmin Rmax", real=True)
#: The penalty \tilde R_min of Definition 1.
Rt = sp.Symbol("Rt", real=True)
D, n, m, l = sp.symbols("D n m l", integer=True)  # noqa: E741 - the paper's l = |J|
#: T^i, a count of non-terminal reward steps.
T = sp.Symbol("T", integer=True)
#: |I~^+| or |I~^-|: a number of agents.
k = sp.Symbol("k", integer=True)
#: P^* and P^g (numbers of agents reaching their goal) and their difference P^* - P^g.
Pstar, Pg, Pd = sp.symbols("Pstar Pg Pd", integer=True)

(
    Gstar, Gg, G, dG_max, SumdG, SumConst,
    dP, dP_max, dP_min, Rhat, Rhat1, Rhat2,
    Wplus, Wminus, SumRdP, SumRdP_plus, SumRdP_minus, SumdP_plus, SumdP_minus,
    Ustar, Ug, Vstar, Vg, Vbar_star, Vbar_g,
    P_j, P_rest, Q_i, Q_j, Q_jp, Q_r, Q_u, Q_lo, SumQ, S1, S2, q1, q2,
    Qt_r, Q2_r, Qt_u, M_r, M_u,
) = sp.symbols(
    "Gstar Gg G dG_max SumdG SumConst "
    "dP dP_max dP_min Rhat Rhat1 Rhat2 "
    "Wplus Wminus SumRdP SumRdP_plus SumRdP_minus SumdP_plus SumdP_minus "
    "Ustar Ug Vstar Vg Vbar_star Vbar_g "
    "P_j P_rest Q_i Q_j Q_jp Q_r Q_u Q_lo SumQ S1 S2 q1 q2 "
    "Qt_r Q2_r Qt_u M_r M_u",
    real=True,
)

#: n((Rmin - Rmax)D + Rmin): the bound on the penalty in Definition 1.
K_PEN = n * ((Rmin - Rmax) * D + Rmin)

#: Slack names of the standard reparametrisation (the rest are called ``s_<symbol>``).
_STANDARD_SLACK = {
    "Rmin": "a", "Rmax": "b", "D": "d", "l": "x", "m": "y", "n": "z", "Rt": "t", "Pd": "p",
}

# --------------------------------------------------------------------------------------
# Domains (Section 2 and Definition 1 of the paper)
# --------------------------------------------------------------------------------------

#: R_min < 0 <= R_max (Section 2 (v)) and D >= 1.
_REWARD_DOMAIN = (sp.Lt(Rmin, 0), sp.Ge(Rmax, 0), sp.Ge(D, 1))
#: Theorem 2: 1 <= m = |I~| <= n (m >= 1 because P^* < P^g needs an agent).
DOM_T2 = _REWARD_DOMAIN + (sp.Ge(m, 1), sp.Ge(n, m))
#: Lemma 7 and Theorem 5: 1 <= l = |J| <= m = |I~| <= n.
DOM_L = _REWARD_DOMAIN + (sp.Ge(l, 1), sp.Ge(m, l), sp.Ge(n, m))
#: Definition 1: \tilde R_min <= n((R_min - R_max)D + R_min).
RT_BOUND = sp.Le(Rt, K_PEN)
#: Theorem 2 (ii): P^* - P^g <= -1.
PD_BOUND = sp.Le(Pd, -1)

# --------------------------------------------------------------------------------------
# Data model
# --------------------------------------------------------------------------------------


def _is_boolean(obj: object) -> bool:
    return isinstance(obj, (sp.core.relational.Relational, sp.And, BooleanFalse))


@dataclass(frozen=True)
class ProofStep:
    """One printed inequality/implication line of an appendix proof.

    ``printed`` is the line as printed in the paper (LaTeX copied verbatim);
    ``premises`` are the line(s) it is derived from plus the facts its justification
    cites; ``conclusion`` is the printed line as a sympy relation (``sympy.false``
    for "which is a contradiction"); ``domain`` are the standing assumptions.
    """

    id: str
    claim_id: str
    location: str
    printed: str
    premises: tuple
    conclusion: sp.Basic
    justification: str
    domain: tuple

    def __post_init__(self) -> None:
        if self.claim_id not in CLAIM_IDS:
            raise ValueError(f"{self.id}: unknown claim_id {self.claim_id!r}")
        for rel in (*self.premises, *self.domain):
            if not _is_boolean(rel) or isinstance(rel, BooleanFalse):
                raise ValueError(f"{self.id}: premise/domain fact {rel!r} is not a relation")
        if not _is_boolean(self.conclusion):
            raise ValueError(f"{self.id}: conclusion {self.conclusion!r} is not a relation")

    @property
    def symbols(self) -> frozenset:
        out: set = set()
        for rel in (*self.domain, *self.premises, self.conclusion):
            out |= rel.free_symbols
        return frozenset(out)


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


def _expr_from_dict(d: dict, gens: Sequence) -> sp.Expr:
    total = sp.Integer(0)
    for exps, c in d.items():
        mon = sp.Integer(1)
        for g, e in zip(gens, exps, strict=True):
            if e:
                mon *= g**e
        total += sp.Rational(c.numerator, c.denominator) * mon
    return sp.expand(total)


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


def timed_check_all(claim_id: str | None = None) -> tuple:
    """``(verdicts, seconds)``: :func:`check_all` with its wall-clock time."""
    t0 = time.perf_counter()
    out = check_all(claim_id)
    return out, time.perf_counter() - t0


# --------------------------------------------------------------------------------------
# The steps
# --------------------------------------------------------------------------------------

_T2_I = "Appendix A.1.1, proof of Theorem 2, part (i)"
_T2_II = "Appendix A.1.1, proof of Theorem 2, part (ii)"
_T2_END = "Appendix A.1.1, proof of Theorem 2, concluding chain"
_L7_GR = "Appendix A.1.2, proof of Lemma 7 (= Lemma 1), joint goal g_r"
_L7_GU = "Appendix A.1.2, proof of Lemma 7 (= Lemma 1), joint goal g_u"
_L7_SHOW = "Appendix A.1.2, proof of Lemma 7 (= Lemma 1), 'Next we show' chain"
_L7_END = "Appendix A.1.2, proof of Lemma 7 (= Lemma 1), final maximisation"
_T5_GR = "Appendix A.1.2, proof of Theorem 5, joint goal g_r"
_T5_GU = "Appendix A.1.2, proof of Theorem 5, joint goal g_u"
_T5_SHOW = "Appendix A.1.2, proof of Theorem 5, 'Now we show' chain"
_T5_END = "Appendix A.1.2, proof of Theorem 5, final maximisation"

_TRAJ_SUM = (
    "a sum over t = 0..T^i - 1 has T^i terms, each in [Rmin, Rmax] (Section 2 (v))"
)
_INTENDED_T = (
    "intended reading: the terminal transition happens at t = T^i, so a trajectory of at "
    "most D steps has T^i + 1 <= D (this is the convention of Lemma 6)"
)

def _build_steps() -> tuple:
    """All encoded steps, in proof order (built once, at import, into a tuple)."""
    steps: list = []

    def _add(step_id, claim, loc, printed, premises, conclusion, justification, domain):
        steps.append(
            ProofStep(step_id, claim, loc, printed, tuple(premises), conclusion,
                      justification, tuple(domain))
        )


    # ---- Theorem 2, part (i) ------------------------------------------------------------

    _add(
        "thm2-i-Gstar-upper", "thm-2", _T2_I,
        r"D corresponds to the maximum length of a trajectory under an optimal joint policy, "
        r"thus $T^i \leq D$. Since $R_{min} \leq \bar{R}^i(\mathbf{s},\mathbf{g},\mathbf{a},"
        r"\mathbf{s}') \leq R_{max}$, we have $G^{\star,i}_{T^i-1} \leq R_{max}(D-1)$",
        [sp.Le(T, D), sp.Ge(T, 0), sp.Le(Gstar, Rmax * T)],
        sp.Le(Gstar, Rmax * (D - 1)),
        "T^i <= D; " + _TRAJ_SUM + ", so G^{*,i} <= Rmax*T^i",
        DOM_T2,
    )
    _add(
        "thm2-i-Gstar-upper-intended", "thm-2", _T2_I,
        r"(intended) $T^i + 1 \leq D \Rightarrow G^{\star,i}_{T^i-1} \leq R_{max}(D-1)$",
        [sp.Le(T + 1, D), sp.Ge(T, 0), sp.Le(Gstar, Rmax * T)],
        sp.Le(Gstar, Rmax * (D - 1)),
        _INTENDED_T,
        DOM_T2,
    )
    _add(
        "thm2-i-Gg-lower", "thm-2", _T2_I,
        r"thus $T^i \leq D$ ... and $-G^{g,i}_{T^i-1} \leq -R_{min}(D-1)$",
        [sp.Le(T, D), sp.Ge(T, 0), sp.Ge(Gg, Rmin * T)],
        sp.Le(-Gg, -Rmin * (D - 1)),
        "T^i <= D; " + _TRAJ_SUM + ", so G^{g,i} >= Rmin*T^i",
        DOM_T2,
    )
    _add(
        "thm2-i-Gg-lower-intended", "thm-2", _T2_I,
        r"(intended) $T^i + 1 \leq D \Rightarrow -G^{g,i}_{T^i-1} \leq -R_{min}(D-1)$",
        [sp.Le(T + 1, D), sp.Ge(T, 0), sp.Ge(Gg, Rmin * T)],
        sp.Le(-Gg, -Rmin * (D - 1)),
        _INTENDED_T,
        DOM_T2,
    )
    _add(
        "thm2-i-Gdiff", "thm-2", _T2_I,
        r"$$G_{T^{i}-1}^{\star,i} - G_{T^{i}-1}^{g,i} \le (R_{max} - R_{min})(D-1)$$",
        [sp.Le(Gstar, Rmax * (D - 1)), sp.Le(-Gg, -Rmin * (D - 1))],
        sp.Le(Gstar - Gg, (Rmax - Rmin) * (D - 1)),
        "'Therefore': sum of the two previous bounds",
        DOM_T2,
    )
    _add(
        "thm2-i-Gsum", "thm-2", _T2_I,
        r"$$\Longrightarrow \sum_{i \in \tilde{I}} (G_{T^{i}-1}^{\star,i} - G_{T^{i}-1}^{g,i}) "
        r"\le \sum_{i \in \tilde{I}} (R_{max} - R_{min})(D-1)$$",
        [
            sp.Le(dG_max, (Rmax - Rmin) * (D - 1)),
            sp.Le(SumdG, m * dG_max),
            sp.Eq(SumConst, m * (Rmax - Rmin) * (D - 1)),
        ],
        sp.Le(SumdG, SumConst),
        "previous line for the agent with the largest difference dG_max; a sum of m = |I~| "
        "terms is at most m*dG_max; SumConst = sum over I~ of the constant (Rmax-Rmin)(D-1)",
        DOM_T2,
    )
    _add(
        "thm2-i-Gsum-m", "thm-2", _T2_I,
        r"$$\Longrightarrow \sum_{i \in \tilde{I}} (G_{T^{i}-1}^{\star,i} - G_{T^{i}-1}^{g,i}) "
        r"\le \sum_{i \in \tilde{I}} (R_{max} - R_{min})(D-1) \le m(R_{max} - R_{min})(D-1)$$",
        [sp.Le(SumdG, SumConst), sp.Eq(SumConst, m * (Rmax - Rmin) * (D - 1))],
        sp.And(sp.Le(SumdG, SumConst), sp.Le(SumConst, m * (Rmax - Rmin) * (D - 1))),
        "previous line; the sum of a constant over m = |I~| agents is m times it",
        DOM_T2,
    )
    _add(
        "thm2-i-Rhat-plus", "thm-2", _T2_I,
        r"$$\hat{R}_{M}^{i}(g^{i})(P^{i,*} - P^{i,\mathbf{g}}) \leq R_{max}(P^{i,*} - "
        r"P^{i,\mathbf{g}}) \forall i \in \tilde{I}^{+}$$",
        [sp.Ge(dP, 0), sp.Le(Rhat, Rmax), sp.Ge(Rhat, Rmin)],
        sp.Le(Rhat * dP, Rmax * dP),
        "i in I~^+ means P^{i,*} - P^{i,g} >= 0; the terminal reward lies in [Rmin, Rmax]",
        DOM_T2,
    )
    _add(
        "thm2-i-Rhat-plus-sum", "thm-2", _T2_I,
        r"$$\Longrightarrow \sum_{i \in \tilde{I}^{+}} \hat{R}_{M}^{i}(g^{i})(P^{i,*} - "
        r"P^{i,\mathbf{g}}) \leq R_{max} \sum_{i \in \tilde{I}^{+}} (P^{i,*} - P^{i,\mathbf{g}})$$",
        [sp.Le(Wplus, 0), sp.Eq(SumRdP_plus, Wplus + Rmax * SumdP_plus)],
        sp.Le(SumRdP_plus, Rmax * SumdP_plus),
        "Wplus = sum over I~^+ of (Rhat*dP - Rmax*dP) <= 0, a sum of terms that are <= 0 by the "
        "previous line; linearity of the sum",
        DOM_T2,
    )
    _add(
        "thm2-i-Rhat-minus", "thm-2", _T2_I,
        r"$$\hat{R}_{M}^{i}(g^{i})(P^{i,*} - P^{i,\mathbf{g}}) \leq R_{min}(P^{i,*} - "
        r"P^{i,\mathbf{g}}) \,\forall i \in \tilde{I}^{-}$$",
        [sp.Lt(dP, 0), sp.Ge(Rhat, Rmin), sp.Le(Rhat, Rmax)],
        sp.Le(Rhat * dP, Rmin * dP),
        "i in I~^- means P^{i,*} - P^{i,g} < 0; the terminal reward lies in [Rmin, Rmax]",
        DOM_T2,
    )
    _add(
        "thm2-i-Rhat-minus-sum", "thm-2", _T2_I,
        r"$$\Longrightarrow \sum_{i \in \tilde{I}^{-}} \hat{R}_{M}^{i}(g^{i})(P^{i,*} - "
        r"P^{i,\mathbf{g}}) \leq R_{min} \sum_{i \in \tilde{I}^{-}} (P^{i,*} - P^{i,\mathbf{g}})$$",
        [sp.Le(Wminus, 0), sp.Eq(SumRdP_minus, Wminus + Rmin * SumdP_minus)],
        sp.Le(SumRdP_minus, Rmin * SumdP_minus),
        "Wminus = sum over I~^- of (Rhat*dP - Rmin*dP) <= 0 by the previous line; linearity",
        DOM_T2,
    )
    _add(
        "thm2-i-Rhat-split", "thm-2", _T2_I,
        r"Therefore, $\sum_{i \in \tilde{I}} \hat{R}_M^i(g^i)(P^{i,*} - P^{i,\mathbf{g}}) \leq "
        r"R_{max} \sum_{i \in \tilde{I}^+} (P^{i,*} - P^{i,\mathbf{g}}) + R_{min} \sum_{i \in "
        r"\tilde{I}^-} (P^{i,*} - P^{i,\mathbf{g}}).$",
        [
            sp.Eq(SumRdP, SumRdP_plus + SumRdP_minus),
            sp.Le(SumRdP_plus, Rmax * SumdP_plus),
            sp.Le(SumRdP_minus, Rmin * SumdP_minus),
        ],
        sp.Le(SumRdP, Rmax * SumdP_plus + Rmin * SumdP_minus),
        "I~ is the disjoint union of I~^+ and I~^-; the two previous sums",
        DOM_T2,
    )
    _add(
        "thm2-i-Pplus-count", "thm-2", _T2_I,
        r"$$P^{i,*} - P^{i,\mathbf{g}} \leq 1 \, \forall i \in \tilde{I}^+ \Longrightarrow "
        r"\sum_{i \in \tilde{I}^+} (P^{i,*} - P^{i,\mathbf{g}}) \leq m$$",
        [sp.Ge(k, 0), sp.Le(k, m), sp.Le(dP_max, 1), sp.Le(SumdP_plus, k * dP_max)],
        sp.Le(SumdP_plus, m),
        "k = |I~^+| <= |I~| = m; every term is at most its maximum dP_max <= 1",
        DOM_T2,
    )
    _add(
        "thm2-i-Pplus-Rmax", "thm-2", _T2_I,
        r"$$\Longrightarrow R_{max} \sum_{i \in \tilde{I}^+} (P^{i,*} - P^{i,\mathbf{g}}) "
        r"\leq m R_{max}$$",
        [sp.Le(SumdP_plus, m)],
        sp.Le(Rmax * SumdP_plus, m * Rmax),
        "previous line times Rmax >= 0",
        DOM_T2,
    )
    _add(
        "thm2-i-Pminus-count", "thm-2", _T2_I,
        r"$$P^{i,*} - P^{i,\mathbf{g}} \ge -1 \,\forall i \in \tilde{I}^{-} \Longrightarrow "
        r"\sum_{i \in \tilde{I}^{-}} (P^{i,*} - P^{i,\mathbf{g}}) \ge -m$$",
        [sp.Ge(k, 0), sp.Le(k, m), sp.Ge(dP_min, -1), sp.Ge(SumdP_minus, k * dP_min)],
        sp.Ge(SumdP_minus, -m),
        "k = |I~^-| <= m; every term is at least its minimum dP_min >= -1",
        DOM_T2,
    )
    _add(
        "thm2-i-Pminus-Rmin", "thm-2", _T2_I,
        r"$$\Longrightarrow R_{min} \sum_{i \in \tilde{I}^{-}} (P^{i,*} - P^{i,\mathbf{g}}) "
        r"\le mR_{min}$$",
        [sp.Ge(SumdP_minus, -m), sp.Le(SumdP_minus, 0)],
        sp.Le(Rmin * SumdP_minus, m * Rmin),
        "previous line times Rmin (the terms over I~^- are negative, so the sum is <= 0)",
        DOM_T2,
    )
    _add(
        "thm2-i-Pminus-Rmin-intended", "thm-2", _T2_I,
        r"(intended) $\Longrightarrow R_{min} \sum_{i \in \tilde{I}^{-}} (P^{i,*} - "
        r"P^{i,\mathbf{g}}) \le -mR_{min}$",
        [sp.Ge(SumdP_minus, -m), sp.Le(SumdP_minus, 0)],
        sp.Le(Rmin * SumdP_minus, -m * Rmin),
        "multiplying 'sum >= -m' by Rmin < 0 flips it: Rmin*sum <= -m*Rmin",
        DOM_T2,
    )
    _add(
        "thm2-i-Rhat-bound", "thm-2", _T2_I,
        r"Thus, $\sum_{i\in \tilde{I}}\hat{R}_M^i(P^{i,*}-P^{i,\mathbf{g}})\leq "
        r"m(R_{max}-R_{min})$",
        [
            sp.Le(SumRdP, Rmax * SumdP_plus + Rmin * SumdP_minus),
            sp.Le(Rmax * SumdP_plus, m * Rmax),
            sp.Le(Rmin * SumdP_minus, m * Rmin),
        ],
        sp.Le(SumRdP, m * (Rmax - Rmin)),
        "the split bound and the two bounds as printed (including the sign-wrong one)",
        DOM_T2,
    )
    _add(
        "thm2-i-Rhat-bound-intended", "thm-2", _T2_I,
        r"(intended) Thus, $\sum_{i\in \tilde{I}}\hat{R}_M^i(g^i)(P^{i,*}-P^{i,\mathbf{g}})\leq "
        r"m(R_{max}-R_{min})$ from $R_{min}\sum_{\tilde I^-} \le -mR_{min}$",
        [
            sp.Le(SumRdP, Rmax * SumdP_plus + Rmin * SumdP_minus),
            sp.Le(Rmax * SumdP_plus, m * Rmax),
            sp.Le(Rmin * SumdP_minus, -m * Rmin),
        ],
        sp.Le(SumRdP, m * (Rmax - Rmin)),
        "the split bound with the corrected sign of the I~^- bound",
        DOM_T2,
    )
    _add(
        "thm2-i-total", "thm-2", _T2_I,
        r"From this and before, we get $$\sum_{i \in \tilde{I}} (G_{T^{i}-1}^{\star,i} - "
        r"G_{T^{i}-1}^{g,i}) + \sum_{i \in \tilde{I}} \hat{R}_{M}^{i}(g^{i})(P^{i,*} - "
        r"P^{i,\mathbf{g}}) \le m(R_{max} - R_{min})D$$",
        [sp.Le(SumdG, m * (Rmax - Rmin) * (D - 1)), sp.Le(SumRdP, m * (Rmax - Rmin))],
        sp.Le(SumdG + SumRdP, m * (Rmax - Rmin) * D),
        "sum of the G-difference bound and the terminal-reward bound",
        DOM_T2,
    )

    # ---- Theorem 2, part (ii) -----------------------------------------------------------

    _add(
        "thm2-ii-Pdiff", "thm-2", _T2_II,
        r"Thus, $P^* \in \mathbb{N}$ and $P^{\mathbf{g}} \in \mathbb{N}$. Since by assumption "
        r"$P^* < P^{\mathbf{g}}$ we have $P^* - P^{\mathbf{g}} \leq -1$.",
        [sp.Ge(Pstar, 0), sp.Ge(Pg, 0), sp.Lt(Pstar, Pg)],
        sp.Le(Pstar - Pg, -1),
        "P^*, P^g are natural numbers (integer symbols) and P^* < P^g",
        DOM_T2,
    )
    _add(
        "thm2-ii-Rt-times-Pdiff", "thm-2", _T2_II,
        r"$$\tilde{R}_{min} \le n((R_{min} - R_{max})D + R_{min}) \implies n((R_{min} - "
        r"R_{max})D + R_{min})(P^* - P^{\mathbf{g}}) \le \tilde{R}_{min}(P^* - P^{\mathbf{g}})$$",
        [RT_BOUND, PD_BOUND],
        sp.Le(K_PEN * Pd, Rt * Pd),
        "Definition 1, multiplied by P^* - P^g <= -1 < 0 (flips)",
        DOM_T2,
    )
    _add(
        "thm2-ii-RminRmax-neg", "thm-2", _T2_II,
        r"$$R_{min} - R_{max} < 0$$",
        [],
        sp.Lt(Rmin - Rmax, 0),
        "Rmin < 0 <= Rmax",
        DOM_T2,
    )
    _add(
        "thm2-ii-nRD-neg", "thm-2", _T2_II,
        r"$$\implies n(R_{min} - R_{max})D < 0$$",
        [sp.Lt(Rmin - Rmax, 0)],
        sp.Lt(n * (Rmin - Rmax) * D, 0),
        "previous line times nD > 0",
        DOM_T2,
    )
    _add(
        "thm2-ii-K-neg", "thm-2", _T2_II,
        r"$$\implies n((R_{min} - R_{max})D + R_{min}) < n(R_{min} - R_{max})D < 0$$",
        [sp.Lt(n * (Rmin - Rmax) * D, 0)],
        sp.And(sp.Lt(K_PEN, n * (Rmin - Rmax) * D), sp.Lt(n * (Rmin - Rmax) * D, 0)),
        "previous line; n*Rmin < 0",
        DOM_T2,
    )
    _add(
        "thm2-ii-negK", "thm-2", _T2_II,
        r"Since $$n((R_{min} - R_{max})D + R_{min}) < 0$$ and $P^* - P^{\mathbf{g}} \le -1$, "
        r"$$-n((R_{min} - R_{max})D + R_{min}) \le n((R_{min} - R_{max})D + R_{min})(P^* - "
        r"P^{\mathbf{g}})$$",
        [sp.Lt(K_PEN, 0), PD_BOUND],
        sp.Le(-K_PEN, K_PEN * Pd),
        "a negative number times something <= -1 is at least its absolute value",
        DOM_T2,
    )
    _add(
        "thm2-ii-negK-rewrite", "thm-2", _T2_II,
        r"$$\implies n((R_{max} - R_{min})D - R_{min}) \le n((R_{min} - R_{max})D + "
        r"R_{min})(P^* - P^{\mathbf{g}})$$",
        [sp.Le(-K_PEN, K_PEN * Pd)],
        sp.Le(n * ((Rmax - Rmin) * D - Rmin), K_PEN * Pd),
        "rewriting -n((Rmin-Rmax)D+Rmin)",
        DOM_T2,
    )
    _add(
        "thm2-ii-lower", "thm-2", _T2_II,
        r"Thus, $n((R_{max} - R_{min})D - R_{min}) \le \tilde{R}_{min}(P^* - P^{\mathbf{g}})$.",
        [sp.Le(n * ((Rmax - Rmin) * D - Rmin), K_PEN * Pd), sp.Le(K_PEN * Pd, Rt * Pd)],
        sp.Le(n * ((Rmax - Rmin) * D - Rmin), Rt * Pd),
        "transitivity with the first line of part (ii)",
        DOM_T2 + (RT_BOUND, PD_BOUND),
    )
    _add(
        "thm2-ii-target", "thm-2", _T2_II,
        r"Next we show that $m(R_{max} - R_{min})D < n((R_{max} - R_{min})D - R_{min})$.",
        [],
        sp.Lt(m * (Rmax - Rmin) * D, n * ((Rmax - Rmin) * D - Rmin)),
        "the target itself, checked on the domain",
        DOM_T2,
    )
    _add(
        "thm2-ii-mn", "thm-2", _T2_II,
        r"$$m(R_{max} - R_{min})D \le n(R_{max} - R_{min})D \qquad \text{since } m \le n "
        r"\text{ and } (R_{max} - R_{min})D \ge 0$$",
        [sp.Le(m, n), sp.Ge((Rmax - Rmin) * D, 0)],
        sp.Le(m * (Rmax - Rmin) * D, n * (Rmax - Rmin) * D),
        "m <= n and (Rmax - Rmin)D >= 0",
        DOM_T2,
    )
    _add(
        "thm2-ii-mn-strict", "thm-2", _T2_II,
        r"$$\implies m(R_{max} - R_{min})D + nR_{min} < n(R_{max} - R_{min})D \qquad "
        r"\text{since } nR_{min} < 0$$",
        [sp.Le(m * (Rmax - Rmin) * D, n * (Rmax - Rmin) * D), sp.Lt(n * Rmin, 0)],
        sp.Lt(m * (Rmax - Rmin) * D + n * Rmin, n * (Rmax - Rmin) * D),
        "previous line; n*Rmin < 0",
        DOM_T2,
    )
    _add(
        "thm2-ii-mn-rewrite", "thm-2", _T2_II,
        r"$$\implies m(R_{max} - R_{min})D < n((R_{max} - R_{min})D - R_{min})$$",
        [sp.Lt(m * (Rmax - Rmin) * D + n * Rmin, n * (Rmax - Rmin) * D)],
        sp.Lt(m * (Rmax - Rmin) * D, n * ((Rmax - Rmin) * D - Rmin)),
        "moving n*Rmin to the right",
        DOM_T2,
    )

    # ---- Theorem 2, concluding chain ----------------------------------------------------

    _add(
        "thm2-combine", "thm-2", _T2_END,
        r"Thus, $$\sum\limits_{i \in \tilde{I}} (G^{\star,i}_{T^i-1} - G^{g,i}_{T^i-1}) + "
        r"\sum\limits_{i \in \tilde{I}} \hat{R}^i_M(g^i) (P^{i,*} - P^{i,\mathbf{g}}) < (P^* - "
        r"P^{\mathbf{g}}) \tilde{R}_{min}.$$",
        [
            sp.Le(SumdG + SumRdP, m * (Rmax - Rmin) * D),
            sp.Lt(m * (Rmax - Rmin) * D, n * ((Rmax - Rmin) * D - Rmin)),
            sp.Le(n * ((Rmax - Rmin) * D - Rmin), Rt * Pd),
        ],
        sp.Lt(SumdG + SumRdP, Pd * Rt),
        "(i) upper bound, the 'Next we show' inequality, (ii) lower bound; this is the "
        "inequality 'We first show'",
        DOM_T2 + (RT_BOUND, PD_BOUND),
    )
    _add(
        "thm2-combine-if-T-le-D", "thm-2", _T2_END,
        r"(what-if, not printed) the combination with the per-agent bound "
        r"$G^{\star,i} - G^{g,i} \le (R_{max} - R_{min})D$ that $T^i \leq D$ actually gives",
        [
            sp.Le(SumdG, m * (Rmax - Rmin) * D),
            sp.Le(SumRdP, m * (Rmax - Rmin)),
            sp.Le(n * ((Rmax - Rmin) * D - Rmin), Rt * Pd),
        ],
        sp.Lt(SumdG + SumRdP, Pd * Rt),
        "tests whether the off-by-one of part (i) is harmless: with only T^i <= D the upper "
        "bound is m(Rmax-Rmin)(D+1), and Definition 1's penalty may be too weak",
        DOM_T2 + (RT_BOUND, PD_BOUND),
    )
    _add(
        "thm2-rearrange", "thm-2", _T2_END,
        r"$$\Longrightarrow \sum_{i \in \tilde{I}} (G_{T^{i}-1}^{\star,i} + P^{i,*}\hat{R}_{M}^{i}"
        r"(g^{i})) - P^{*}\tilde{R}_{min} < \sum_{i \in \tilde{I}} (G_{T^{i}-1}^{g,i} + "
        r"P^{i,\mathbf{g}}\hat{R}_{M}^{i}(g^{i})) - P^{\mathbf{g}}\tilde{R}_{min}$$",
        [sp.Lt(SumdG + SumRdP, (Pstar - Pg) * Rt), sp.Eq(Ustar, Ug + SumdG + SumRdP)],
        sp.Lt(Ustar - Pstar * Rt, Ug - Pg * Rt),
        "U^* - U^g = sum(G^* - G^g) + sum Rhat (P^{i,*} - P^{i,g}) (linearity)",
        DOM_T2 + (RT_BOUND,),
    )
    _add(
        "thm2-add-mRt", "thm-2", _T2_END,
        r"$$\sum_{i \in \tilde{I}} (G_{T^{i}-1}^{\star,i} + P^{i,*} \hat{R}_{M}^{i}(g^{i})) - "
        r"P^{*} \tilde{R}_{min} + m \tilde{R}_{min} < \sum_{i \in \tilde{I}} (G_{T^{i}-1}^{g,i} "
        r"+ P^{i,\mathbf{g}} \hat{R}_{M}^{i}(g^{i})) - P^{\mathbf{g}} \tilde{R}_{min} + m "
        r"\tilde{R}_{min}$$",
        [sp.Lt(Ustar - Pstar * Rt, Ug - Pg * Rt)],
        sp.Lt(Ustar - Pstar * Rt + m * Rt, Ug - Pg * Rt + m * Rt),
        "adding m*Rt to both sides",
        DOM_T2 + (RT_BOUND,),
    )
    _add(
        "thm2-regroup", "thm-2", _T2_END,
        r"$$\Longrightarrow  \sum_{i \in \tilde{I}} (G_{T^{i}-1}^{\star,i} + P^{i,*} "
        r"\hat{R}_{M}^{i}(g^{i}) + (1 - P^{i,*}) \tilde{R}_{min}) < \sum_{i \in \tilde{I}} "
        r"(G_{T^{i}-1}^{g,i} + P^{i,\mathbf{g}} \hat{R}_{M}^{i}(g^{i}) + (1 - P^{i,\mathbf{g}}) "
        r"\tilde{R}_{min})$$",
        [
            sp.Lt(Ustar - Pstar * Rt + m * Rt, Ug - Pg * Rt + m * Rt),
            sp.Eq(Vstar, Ustar + m * Rt - Pstar * Rt),
            sp.Eq(Vg, Ug + m * Rt - Pg * Rt),
        ],
        sp.Lt(Vstar, Vg),
        "m*Rt - P^* Rt = sum over I~ of (1 - P^{i,*}) Rt, and the same for g",
        DOM_T2 + (RT_BOUND,),
    )
    _add(
        "thm2-V-lt", "thm-2", _T2_END,
        r"Substituting, we have $$\sum_{i \in \tilde{I}} (\mathbb{E}^{\bar{\pi}^*} [...] + "
        r"P(...)\hat{R}^i_M(g^i) + P(s^i_{T^i + 1} \neq g^i | ...) \tilde{R}_{min})$$ [< missing "
        r"in print] $$\sum_{i \in \tilde{I}} (\mathbb{E}^{\bar{\pi}^{\mathbf{g}}} [...] ...)$$ "
        r"$$\Longrightarrow \bar{V}_{M}^{*}(\mathbf{s}, \mathbf{g}) < "
        r"\bar{V}_{M}^{\bar{\pi}^{\mathbf{g}}}(\mathbf{s}, \mathbf{g})$$",
        [sp.Lt(Vstar, Vg), sp.Eq(Vbar_star, Vstar), sp.Eq(Vbar_g, Vg)],
        sp.Lt(Vbar_star, Vbar_g),
        "the two sums are the state world values of pi^* and pi^g (decomposition used in the "
        "proof)",
        DOM_T2,
    )
    _add(
        "thm2-contradiction", "thm-2", _T2_END,
        r"$$\Longrightarrow \bar{V}_{M}^{*}(\mathbf{s}, \mathbf{g}) < \bar{V}_{M}^{\bar{\pi}^"
        r"{\mathbf{g}}}(\mathbf{s}, \mathbf{g})$$ Which is a contradiction.",
        [sp.Lt(Vbar_star, Vbar_g), sp.Ge(Vbar_star, Vbar_g)],
        sp.false,
        "optimality of pi^*: Vbar^*(s, g) >= Vbar^{pi^g}(s, g)",
        DOM_T2,
    )

    # ---- Lemma 7 (= Lemma 1), joint goal g_r --------------------------------------------

    _add(
        "lem1-gr-mastery", "lem-1", _L7_GR,
        r"Since $\mathbf{g}_r^{\tilde{I}}$ is reachable, by mastery $\sum_{i \in \tilde{I}} "
        r"P^{i,r} = m$ where $m = |\tilde{I}|$. Thus, $P^{i,r} = 1$ for all $i \in \tilde{I}$.",
        [sp.Le(P_j, 1), sp.Le(P_rest, m - 1), sp.Eq(P_j + P_rest, m)],
        sp.Eq(P_j, 1),
        "probabilities are <= 1: P_rest, the sum of the other m - 1 agents, is <= m - 1",
        DOM_L,
    )
    _add(
        "lem1-gr-case1", "lem-1", _L7_GR,
        r"Therefore, $\bar{Q}_M^{i,*}(\mathbf{s}, \mathbf{g}_r, \mathbf{a}) = \hat{R}_M^i(g_r^i)$ "
        r"which means $\bar{Q}_M^{i,*}(\mathbf{s}, \mathbf{g}_r, \mathbf{a}) \geq R_{min}$.",
        [sp.Eq(Q_i, Rhat), sp.Ge(Rhat, Rmin), sp.Le(Rhat, Rmax)],
        sp.Ge(Q_i, Rmin),
        "terminal rewards lie in [Rmin, Rmax]",
        DOM_L,
    )
    _add(
        "lem1-gr-case2-G", "lem-1", _L7_GR,
        r"$T^i-1 \leq D-1$ since D is the maximum length of any trajectory. Thus, "
        r"$\mathbb{E}^{\bar{\pi}^*}[\sum_{t=0}^{T^i-1} \bar{R}_M^i(\mathbf{s}_t,g_r^i,\mathbf{a},"
        r"\mathbf{s}_{t+1})] \geq R_{min}(D-1)$",
        [sp.Le(T - 1, D - 1), sp.Ge(T, 0), sp.Ge(G, Rmin * T)],
        sp.Ge(G, Rmin * (D - 1)),
        "T^i - 1 <= D - 1; " + _TRAJ_SUM,
        DOM_L,
    )
    _add(
        "lem1-gr-case2-G-intended", "lem-1", _L7_GR,
        r"(intended) $T^i + 1 \leq D \Rightarrow \mathbb{E}[\sum_{t=0}^{T^i-1} \bar{R}_M^i] "
        r"\geq R_{min}(D-1)$",
        [sp.Le(T + 1, D), sp.Ge(T, 0), sp.Ge(G, Rmin * T)],
        sp.Ge(G, Rmin * (D - 1)),
        _INTENDED_T,
        DOM_L,
    )
    _add(
        "lem1-gr-case2-Q", "lem-1", _L7_GR,
        r"Since $\hat{R}_M^i(g_r^i) \geq R_{min}$ we get $\bar{Q}_M^{i,*}(\mathbf{s},\mathbf{g}_r,"
        r"\mathbf{a}) \geq DR_{min}$.",
        [sp.Eq(Q_i, G + Rhat), sp.Ge(G, Rmin * (D - 1)), sp.Ge(Rhat, Rmin)],
        sp.Ge(Q_i, D * Rmin),
        "case 2: Q = E[sum] + Rhat; previous line; Rhat >= Rmin",
        DOM_L,
    )
    _add(
        "lem1-gr-combine", "lem-1", _L7_GR,
        r"Combining case 1 and case 2 we get $$\bar{Q}_{M}^{i,*}(\mathbf{s}, \mathbf{g}_{r}, "
        r"\mathbf{a}) \geq DR_{min}$$",
        [sp.Ge(Q_i, Rmin)],
        sp.Ge(Q_i, D * Rmin),
        "case 1 gives Q >= Rmin (case 2 already gives D*Rmin); Rmin >= D*Rmin as D >= 1",
        DOM_L,
    )
    _add(
        "lem1-gr-sum", "lem-1", _L7_GR,
        r"$$\Longrightarrow \sum_{i \in \tilde{I}} \bar{Q}_{M}^{i,*}(\mathbf{s}, \mathbf{g}_{r}, "
        r"\mathbf{a}) \geq mDR_{min}$$",
        [sp.Ge(Q_lo, D * Rmin), sp.Ge(SumQ, m * Q_lo)],
        sp.Ge(SumQ, m * D * Rmin),
        "Q_lo = smallest term >= D*Rmin; a sum of m terms is at least m*Q_lo",
        DOM_L,
    )
    _add(
        "lem1-gr-total", "lem-1", _L7_GR,
        r"$$\Longrightarrow \bar{Q}_{M}^{*}(\mathbf{s}, \mathbf{g}_{r}, \mathbf{a}) \geq "
        r"mDR_{min}$$",
        [sp.Eq(Q_r, SumQ), sp.Ge(SumQ, m * D * Rmin)],
        sp.Ge(Q_r, m * D * Rmin),
        "Lemma 4: Q^*(s, g, a) is the sum over I~ of Q^{i,*}",
        DOM_L,
    )

    # ---- Lemma 7 (= Lemma 1), joint goal g_u --------------------------------------------

    _add(
        "lem1-gu-notJ", "lem-1", _L7_GU,
        r"For all $i \in \tilde{I} \setminus J$, we have $\bar{Q}_M^{i,*}(\mathbf{s}, "
        r"\mathbf{g}_u, \mathbf{a}) = \bar{R}_M^i(\mathbf{s}, g_u^i, \mathbf{a}, \mathbf{s}') "
        r"\mathbb{1}_{s^{i,'} \notin \mathcal{G}^i} + G_{T^i-1}^{i,u} + \hat{R}_M^i(g_u^i)$ which "
        r"implies $\bar{Q}_M^{i,*}(\mathbf{s}, \mathbf{g}_u, \mathbf{a}) \leq DR_{max}$ similarly "
        r"to before.",
        [sp.Le(T - 1, D - 1), sp.Ge(T, 0), sp.Le(G, Rmax * T), sp.Le(Rhat, Rmax),
         sp.Eq(Q_i, G + Rhat)],
        sp.Le(Q_i, D * Rmax),
        "'similarly to before' = the g_r case 2 argument: T^i - 1 <= D - 1; " + _TRAJ_SUM
        + "; Rhat <= Rmax",
        DOM_L,
    )
    _add(
        "lem1-gu-notJ-intended", "lem-1", _L7_GU,
        r"(intended) $T^i + 1 \leq D \Rightarrow \bar{Q}_M^{i,*}(\mathbf{s}, \mathbf{g}_u, "
        r"\mathbf{a}) \leq DR_{max}$",
        [sp.Le(T + 1, D), sp.Ge(T, 0), sp.Le(G, Rmax * T), sp.Le(Rhat, Rmax),
         sp.Eq(Q_i, G + Rhat)],
        sp.Le(Q_i, D * Rmax),
        _INTENDED_T,
        DOM_L,
    )
    _add(
        "lem1-gu-J-case1", "lem-1", _L7_GU,
        r"$$\bar{Q}_{M}^{j,*}(\mathbf{s}, \mathbf{g}_{u}, \mathbf{a}) = \tilde{R}_{min}$$ "
        r"$$\Longrightarrow \bar{Q}_{M}^{j,*}(\mathbf{s}, \mathbf{g}_{u}, \mathbf{a}) \le "
        r"n((R_{min} - R_{max})D + R_{min})$$",
        [sp.Eq(Q_j, Rt)],
        sp.Le(Q_j, K_PEN),
        "Definition 1",
        DOM_L + (RT_BOUND,),
    )
    _add(
        "lem1-gu-J-case2", "lem-1", _L7_GU,
        r"$$= \mathbb{E}^{\bar{\pi}^{*}} \left[ \sum_{t=0}^{T^{j}-1} "
        r"\bar{R}_{M}^{j}(\mathbf{s}_{t},g_{u}^{j},\mathbf{a}_{t},\mathbf{s}_{t+1}) \right] + "
        r"\tilde{R}_{min} \Longrightarrow "
        r"\bar{Q}_{M}^{j,*}(\mathbf{s},\mathbf{g}_{u},\mathbf{a}) \leq (D-1)R_{max} + "
        r"\tilde{R}_{min}$$",
        [sp.Eq(Q_j, G + Rt), sp.Le(T - 1, D - 1), sp.Ge(T, 0), sp.Le(G, Rmax * T)],
        sp.Le(Q_j, (D - 1) * Rmax + Rt),
        "no justification printed; the bound of the g_r case (T^i - 1 <= D - 1); " + _TRAJ_SUM,
        DOM_L + (RT_BOUND,),
    )
    _add(
        "lem1-gu-J-case2-intended", "lem-1", _L7_GU,
        r"(intended) $T^j + 1 \leq D \Rightarrow \bar{Q}_{M}^{j,*} \leq (D-1)R_{max} + "
        r"\tilde{R}_{min}$",
        [sp.Eq(Q_j, G + Rt), sp.Le(T + 1, D), sp.Ge(T, 0), sp.Le(G, Rmax * T)],
        sp.Le(Q_j, (D - 1) * Rmax + Rt),
        _INTENDED_T,
        DOM_L + (RT_BOUND,),
    )
    _add(
        "lem1-gu-J-combine", "lem-1", _L7_GU,
        r"Combining case 1 and case 2, we have $\bar{Q}_{M}^{j,*}(\mathbf{s},\mathbf{g}_{u},"
        r"\mathbf{a}) \leq (D-1)R_{max} + \tilde{R}_{min}$.",
        [sp.Eq(Q_j, Rt)],
        sp.Le(Q_j, (D - 1) * Rmax + Rt),
        "case 1 (Q = Rt) is within the case-2 bound as (D - 1)Rmax >= 0",
        DOM_L + (RT_BOUND,),
    )
    _add(
        "lem1-gu-split", "lem-1", _L7_GU,
        r"$$\bar{Q}_{M}^{*}(\mathbf{s},\mathbf{g}_{u},\mathbf{a}) = "
        r"\sum_{i \in \bar{I} \setminus J} \bar{Q}_{M}^{i,*}(\mathbf{s},\mathbf{g}_{u},\mathbf{a}) "
        r"+ \sum_{i \in J} "
        r"\bar{Q}_{M}^{i,*}(\mathbf{s},\mathbf{g}_{u},\mathbf{a}) \Longrightarrow "
        r"\bar{Q}_{M}^{*}(\mathbf{s},\mathbf{g}_{u},\mathbf{a}) \leq (m-l)DR_{max} + "
        r"l((D-1)R_{max} + \tilde{R}_{min}) \qquad \text{where } l = |J|$$",
        [
            sp.Eq(Q_u, S1 + S2),
            sp.Le(S1, (m - l) * q1),
            sp.Le(q1, D * Rmax),
            sp.Le(S2, l * q2),
            sp.Le(q2, (D - 1) * Rmax + Rt),
        ],
        sp.Le(Q_u, (m - l) * D * Rmax + l * ((D - 1) * Rmax + Rt)),
        "q1, q2 = largest terms over I~ \\ J (m - l agents) and J (l agents), bounded above",
        DOM_L + (RT_BOUND,),
    )
    _add(
        "lem1-gu-collect", "lem-1", _L7_GU,
        r"$$\Longrightarrow \bar{Q}_{M}^{*}(\mathbf{s},\mathbf{g}_{u},\mathbf{a}) \leq "
        r"(mD-l)R_{max} + l\tilde{R}_{min}$$",
        [sp.Le(Q_u, (m - l) * D * Rmax + l * ((D - 1) * Rmax + Rt))],
        sp.Le(Q_u, (m * D - l) * Rmax + l * Rt),
        "collecting Rmax terms",
        DOM_L + (RT_BOUND,),
    )
    _add(
        "lem1-gu-sub-Rt", "lem-1", _L7_GU,
        r"$$\Longrightarrow \bar{Q}_{M}^{*}(\mathbf{s},\mathbf{g}_{u},\mathbf{a}) \leq "
        r"(mD-l)R_{max} + l(n(R_{min} - R_{max})D + R_{min})$$",
        [sp.Le(Q_u, (m * D - l) * Rmax + l * Rt)],
        sp.Le(Q_u, (m * D - l) * Rmax + l * (n * (Rmin - Rmax) * D + Rmin)),
        "Definition 1 (Rt <= n((Rmin - Rmax)D + Rmin)), parenthesis as printed",
        DOM_L + (RT_BOUND,),
    )
    _add(
        "lem1-gu-sub-Rt-intended", "lem-1", _L7_GU,
        r"(intended) $\Longrightarrow \bar{Q}_{M}^{*}(\mathbf{s},\mathbf{g}_{u},\mathbf{a}) \leq "
        r"(mD-l)R_{max} + l\,n((R_{min} - R_{max})D + R_{min})$",
        [sp.Le(Q_u, (m * D - l) * Rmax + l * Rt)],
        sp.Le(Q_u, (m * D - l) * Rmax + l * K_PEN),
        "Definition 1 with the parenthesis of Definition 1",
        DOM_L + (RT_BOUND,),
    )
    _add(
        "lem1-gu-expand", "lem-1", _L7_GU,
        r"$$\Longrightarrow \bar{Q}_{M}^{*}(\mathbf{s},\mathbf{g}_{u},\mathbf{a}) \leq "
        r"(mD-l-lnD)R_{max} + ln(D+1)R_{min}$$",
        [sp.Le(Q_u, (m * D - l) * Rmax + l * (n * (Rmin - Rmax) * D + Rmin))],
        sp.Le(Q_u, (m * D - l - l * n * D) * Rmax + l * n * (D + 1) * Rmin),
        "expanding the printed previous line",
        DOM_L,
    )
    _add(
        "lem1-gu-expand-intended", "lem-1", _L7_GU,
        r"(intended) expanding $(mD-l)R_{max} + l\,n((R_{min} - R_{max})D + R_{min})$ to "
        r"$(mD-l-lnD)R_{max} + ln(D+1)R_{min}$",
        [sp.Le(Q_u, (m * D - l) * Rmax + l * K_PEN)],
        sp.Le(Q_u, (m * D - l - l * n * D) * Rmax + l * n * (D + 1) * Rmin),
        "expanding the intended previous line",
        DOM_L,
    )

    # ---- Lemma 7 (= Lemma 1), 'Next we show' chain --------------------------------------

    _L7_TARGET = sp.Gt(m * D * Rmin, (m * D - l - l * n * D) * Rmax + l * n * (D + 1) * Rmin)
    _add(
        "lem1-target", "lem-1", _L7_SHOW,
        r"Next we show $mDR_{min} > (mD - l - lnD)R_{max} + ln(D+1)R_{min}$.",
        [],
        _L7_TARGET,
        "the target itself, checked on the domain",
        DOM_L,
    )
    _add(
        "lem1-A1", "lem-1", _L7_SHOW,
        r"$m \leq ln$ \text{since } $m \leq n$ \text{ and } $l \geq 1$",
        [sp.Le(m, n), sp.Ge(l, 1)],
        sp.Le(m, l * n),
        "m <= n and l >= 1",
        DOM_L,
    )
    _add(
        "lem1-A2", "lem-1", _L7_SHOW,
        r"$\Longrightarrow mD - lnD \leq 0$ \text{since } $D > 0$",
        [sp.Le(m, l * n), sp.Gt(D, 0)],
        sp.Le(m * D - l * n * D, 0),
        "previous line times D > 0",
        DOM_L,
    )
    _add(
        "lem1-A3", "lem-1", _L7_SHOW,
        r"$\Longrightarrow mD - lnD - l < 0$ \text{since } $-l < 0$",
        [sp.Le(m * D - l * n * D, 0), sp.Lt(-l, 0)],
        sp.Lt(m * D - l * n * D - l, 0),
        "previous line plus -l < 0",
        DOM_L,
    )
    _add(
        "lem1-A4", "lem-1", _L7_SHOW,
        r"$\Longrightarrow (mD - lnD - l)R_{max} \leq 0$ \text{since } $R_{max} \geq 0$",
        [sp.Lt(m * D - l * n * D - l, 0), sp.Ge(Rmax, 0)],
        sp.Le((m * D - l * n * D - l) * Rmax, 0),
        "previous line times Rmax >= 0",
        DOM_L,
    )
    _add(
        "lem1-B1", "lem-1", _L7_SHOW,
        r"$mD \leq lnD$",
        [sp.Le(m * D - l * n * D, 0)],
        sp.Le(m * D, l * n * D),
        "restates the second line of the first chain",
        DOM_L,
    )
    _add(
        "lem1-B2", "lem-1", _L7_SHOW,
        r"$\Longrightarrow mD < lnD + ln$ \text{since } $ln > 0$",
        [sp.Le(m * D, l * n * D), sp.Gt(l * n, 0)],
        sp.Lt(m * D, l * n * D + l * n),
        "previous line plus ln > 0",
        DOM_L,
    )
    _add(
        "lem1-B3", "lem-1", _L7_SHOW,
        r"$\Longrightarrow mDR_{min} > ln(D+1)R_{min}$ \text{since } $R_{min} < 0$",
        [sp.Lt(m * D, l * n * D + l * n), sp.Lt(Rmin, 0)],
        sp.Gt(m * D * Rmin, l * n * (D + 1) * Rmin),
        "previous line times Rmin < 0 (flips)",
        DOM_L,
    )
    _add(
        "lem1-B4", "lem-1", _L7_SHOW,
        r"$\Longrightarrow mDR_{min} > (mD - lnD - l)R_{max}$",
        [sp.Gt(m * D * Rmin, l * n * (D + 1) * Rmin), sp.Le((m * D - l * n * D - l) * Rmax, 0)],
        sp.Gt(m * D * Rmin, (m * D - l * n * D - l) * Rmax),
        "previous line and the end of the first chain, (mD - lnD - l)Rmax <= 0",
        DOM_L,
    )
    _add(
        "lem1-B4-intended", "lem-1", _L7_SHOW,
        r"(intended) $\Longrightarrow mDR_{min} > (mD - lnD - l)R_{max} + ln(D+1)R_{min}$",
        [sp.Gt(m * D * Rmin, l * n * (D + 1) * Rmin), sp.Le((m * D - l * n * D - l) * Rmax, 0)],
        _L7_TARGET,
        "adding the two chains: the 'Next we show' target",
        DOM_L,
    )
    _add(
        "lem1-gr-gt-gu", "lem-1", _L7_SHOW,
        r"$\Longrightarrow \bar{Q}_M^*(\mathbf{s}, \mathbf{g}_r, \mathbf{a}) > \bar{Q}_M^*"
        r"(\mathbf{s}, \mathbf{g}_u, \mathbf{a})$",
        [
            sp.Gt(m * D * Rmin, (m * D - l * n * D - l) * Rmax),
            sp.Ge(Q_r, m * D * Rmin),
            sp.Le(Q_u, (m * D - l - l * n * D) * Rmax + l * n * (D + 1) * Rmin),
        ],
        sp.Gt(Q_r, Q_u),
        "the printed previous line and the g_r and g_u bounds",
        DOM_L,
    )
    _add(
        "lem1-gr-gt-gu-intended", "lem-1", _L7_SHOW,
        r"(intended) target $\Longrightarrow \bar{Q}_M^*(\mathbf{s}, \mathbf{g}_r, \mathbf{a}) > "
        r"\bar{Q}_M^*(\mathbf{s}, \mathbf{g}_u, \mathbf{a})$",
        [
            _L7_TARGET,
            sp.Ge(Q_r, m * D * Rmin),
            sp.Le(Q_u, (m * D - l - l * n * D) * Rmax + l * n * (D + 1) * Rmin),
        ],
        sp.Gt(Q_r, Q_u),
        "the 'Next we show' target and the g_r and g_u bounds",
        DOM_L,
    )
    _add(
        "lem1-final", "lem-1", _L7_END,
        r"$$Q_M^*(\mathbf{s}, \mathbf{a}) = \max_{\mathbf{g} \in \mathcal{G}} "
        r"\bar{Q}_M^*(\mathbf{s}, \mathbf{g}, \mathbf{a}) = \max \{ "
        r"\max_{\mathbf{g} \in \mathcal{G}_r} \bar{Q}_M^*, "
        r"\max_{\mathbf{g} \in \mathcal{G} \backslash \mathcal{G}_r} \bar{Q}_M^* \} = "
        r"\max_{\mathbf{g} \in \mathcal{G}_r} \bar{Q}_M^*(\mathbf{s}, \mathbf{g}, \mathbf{a})$$",
        [sp.Gt(M_r, M_u)],
        sp.Eq(sp.Max(M_r, M_u), M_r),
        "M_r, M_u = maxima over G_r and G \\ G_r; every g_u is below every g_r (previous line)",
        DOM_L,
    )

    # ---- Theorem 5 -----------------------------------------------------------------------

    _T5_B = (m - l * n) * D * Rmax + (l * n * (D + 1) - l) * Rmin
    _add(
        "thm5-gr", "thm-5", _T5_GR,
        r"$$\bar{Q}_{M_1}^*(\mathbf{s},\mathbf{g}_r,\mathbf{a}) + \sum_{i \in \tilde{I}} "
        r"(\hat{R}_{M_2}^i(\mathbf{g}_r^i) - \hat{R}_{M_1}^i(\mathbf{g}_r^i)) "
        r"\mathbbm{1}_{s^i \notin \mathcal{G}^i} = \bar{Q}_{M_2}^*(\mathbf{s},\mathbf{g}_r,"
        r"\mathbf{a}) \quad \text{ by Theorem 4} \Longrightarrow ... \geq mR_{min}D \quad "
        r"\text{ by Lemma 5}$$",
        [sp.Eq(Qt_r, Q2_r), sp.Ge(Q2_r, m * Rmin * D)],
        sp.Ge(Qt_r, m * Rmin * D),
        "Theorem 4 (equality); Lemma 5 (lower bound m Rmin D), used as stated",
        DOM_L,
    )
    _add(
        "thm5-jprime-caseA", "thm-5", _T5_GU,
        r"$$\Rightarrow \tilde{Q}_{M_{2}}^{j',*}(\mathbf{s},\mathbf{g}_{u},\mathbf{a}) \leq "
        r"R_{max}(D-1) + R_{max} \text{ if } s^{j'} \notin \mathcal{G}^{j'} \text{ by Lemma 6}$$",
        [sp.Eq(Q_jp, G + Rhat2), sp.Le(G, Rmax * (D - 1)), sp.Le(Rhat2, Rmax)],
        sp.Le(Q_jp, Rmax * (D - 1) + Rmax),
        "Lemma 6 (upper bound Rmax(D - 1)), used as stated; Rhat_{M2} <= Rmax",
        DOM_L,
    )
    _add(
        "thm5-jprime-caseB", "thm-5", _T5_GU,
        r"$$\tilde{Q}_{M_{2}}^{j',*}(\mathbf{s},\mathbf{g}_{u},\mathbf{a}) \leq R_{max} "
        r"\text{ otherwise}$$",
        [sp.Eq(Q_jp, Rhat2), sp.Le(Rhat2, Rmax)],
        sp.Le(Q_jp, Rmax),
        "Rhat_{M2} <= Rmax",
        DOM_L,
    )
    _add(
        "thm5-jprime-caseB-within", "thm-5", _T5_GU,
        r"(implicit in the sum over the two cases) $R_{max} \leq R_{max}(D-1) + R_{max}$",
        [sp.Le(Q_jp, Rmax)],
        sp.Le(Q_jp, Rmax * (D - 1) + Rmax),
        "the 'otherwise' case is within the first case's bound: Rmax(D - 1) >= 0",
        DOM_L,
    )
    _add(
        "thm5-jprime-sum", "thm-5", _T5_GU,
        r"$$\Rightarrow \sum_{i \in \bar{I} \setminus J} \tilde{Q}_{M_{2}}^{j',*}(\mathbf{s},"
        r"\mathbf{g}_{u},\mathbf{a}) \leq (m-l)R_{max}D$$",
        [sp.Le(q1, Rmax * (D - 1) + Rmax), sp.Le(S1, (m - l) * q1)],
        sp.Le(S1, (m - l) * Rmax * D),
        "q1 = largest of the m - l terms",
        DOM_L,
    )
    _add(
        "thm5-j-caseA", "thm-5", _T5_GU,
        r"$$\Longrightarrow \tilde{Q}_{M_2}^{j,*}(\mathbf{s},\mathbf{g}_u,\mathbf{a}) \leq "
        r"(R_{max})(D-1) + \tilde{R}_{min} + R_{max} - R_{min} \text{ if } s^j \not\in "
        r"\mathcal{G}^j$$",
        [sp.Eq(Q_j, G + Rt + Rhat2 - Rhat1), sp.Le(G, Rmax * (D - 1)), sp.Le(Rhat2, Rmax),
         sp.Ge(Rhat1, Rmin)],
        sp.Le(Q_j, Rmax * (D - 1) + Rt + Rmax - Rmin),
        "Lemma 6 (used as stated); Rhat_{M2} <= Rmax; Rhat_{M1} >= Rmin",
        DOM_L + (RT_BOUND,),
    )
    _add(
        "thm5-j-caseB", "thm-5", _T5_GU,
        r"$$\tilde{Q}_{M_2}^{j,*}(\mathbf{s},\mathbf{g}_u,\mathbf{a}) \leq \tilde{R}_{min} + "
        r"R_{max} - R_{min} \text{ otherwise}$$",
        [sp.Eq(Q_j, Rt + Rhat2 - Rhat1), sp.Le(Rhat2, Rmax), sp.Ge(Rhat1, Rmin)],
        sp.Le(Q_j, Rt + Rmax - Rmin),
        "Rhat_{M2} <= Rmax; Rhat_{M1} >= Rmin",
        DOM_L + (RT_BOUND,),
    )
    _add(
        "thm5-j-caseB-within", "thm-5", _T5_GU,
        r"(implicit in the sum over the two cases) $\tilde{R}_{min} + R_{max} - R_{min} \leq "
        r"R_{max}(D-1) + \tilde{R}_{min} + R_{max} - R_{min}$",
        [sp.Le(Q_j, Rt + Rmax - Rmin)],
        sp.Le(Q_j, Rmax * (D - 1) + Rt + Rmax - Rmin),
        "the 'otherwise' case is within the first case's bound",
        DOM_L + (RT_BOUND,),
    )
    _add(
        "thm5-j-sum", "thm-5", _T5_GU,
        r"$$\Longrightarrow \sum_{i \in J} \tilde{Q}_{M_2}^{i,*}(\mathbf{s},\mathbf{g}_u,"
        r"\mathbf{a}) \leq l(R_{max}D - R_{min} + \tilde{R}_{min})$$",
        [sp.Le(q2, Rmax * (D - 1) + Rt + Rmax - Rmin), sp.Le(S2, l * q2)],
        sp.Le(S2, l * (Rmax * D - Rmin + Rt)),
        "q2 = largest of the l terms",
        DOM_L + (RT_BOUND,),
    )
    _add(
        "thm5-gu-split", "thm-5", _T5_GU,
        r"$$\tilde{Q}_{M_2}^*(\mathbf{s}, \mathbf{g}_u, \mathbf{a}) = \sum_{i \in \tilde{I} "
        r"\backslash J} ... + \sum_{i \in J} ... \Longrightarrow \tilde{Q}_{M_2}^*(\mathbf{s}, "
        r"\mathbf{g}_u, \mathbf{a}) \leq (m - l) R_{max} D + l (R_{max} D R_{min} + "
        r"\tilde{R}_{min})$$",
        [
            sp.Eq(Qt_u, S1 + S2),
            sp.Le(S1, (m - l) * Rmax * D),
            sp.Le(S2, l * (Rmax * D - Rmin + Rt)),
        ],
        sp.Le(Qt_u, (m - l) * Rmax * D + l * (Rmax * D * Rmin + Rt)),
        "the two sums above (printed 'R_{max} D R_{min}')",
        DOM_L + (RT_BOUND,),
    )
    _add(
        "thm5-gu-split-intended", "thm-5", _T5_GU,
        r"(intended) $\tilde{Q}_{M_2}^*(\mathbf{s}, \mathbf{g}_u, \mathbf{a}) \leq (m - l) "
        r"R_{max} D + l (R_{max} D - R_{min} + \tilde{R}_{min})$",
        [
            sp.Eq(Qt_u, S1 + S2),
            sp.Le(S1, (m - l) * Rmax * D),
            sp.Le(S2, l * (Rmax * D - Rmin + Rt)),
        ],
        sp.Le(Qt_u, (m - l) * Rmax * D + l * (Rmax * D - Rmin + Rt)),
        "the two sums above, with the minus sign of the J-sum bound",
        DOM_L + (RT_BOUND,),
    )
    _add(
        "thm5-gu-substitute", "thm-5", _T5_GU,
        r"$$\Longrightarrow \tilde{Q}_{M_2}^*(\mathbf{s}, \mathbf{g}_u, \mathbf{a}) \leq (m - ln)"
        r" D R_{max} + (ln(D + 1) - l) R_{min}$$",
        [sp.Le(Qt_u, (m - l) * Rmax * D + l * (Rmax * D * Rmin + Rt))],
        sp.Le(Qt_u, _T5_B),
        "Definition 1 substituted into the printed previous line",
        DOM_L + (RT_BOUND,),
    )
    _add(
        "thm5-gu-substitute-intended", "thm-5", _T5_GU,
        r"(intended) $(m-l)R_{max}D + l(R_{max}D - R_{min} + \tilde{R}_{min}) \leq (m - ln)DR_{max}"
        r" + (ln(D+1) - l)R_{min}$",
        [sp.Le(Qt_u, (m - l) * Rmax * D + l * (Rmax * D - Rmin + Rt))],
        sp.Le(Qt_u, _T5_B),
        "Definition 1 substituted into the intended previous line",
        DOM_L + (RT_BOUND,),
    )
    _add(
        "thm5-target", "thm-5", _T5_SHOW,
        r"Now we show that $(m-ln)DR_{max}+(ln(D+1)-l)R_{min}\leq mDR_{min}$",
        [],
        sp.Le(_T5_B, m * D * Rmin),
        "the target itself, checked on the domain",
        DOM_L,
    )
    _add(
        "thm5-target-implies", "thm-5", _T5_SHOW,
        r"... $\leq mDR_{min}$ which implies $\tilde{\bar{Q}}_{M_2}^*(\mathbf{s},\mathbf{g}_u,"
        r"\mathbf{a})<\tilde{\bar{Q}}_{M_2}^*(\mathbf{s},\mathbf{g}_r,\mathbf{a}).$",
        [sp.Le(_T5_B, m * D * Rmin), sp.Le(Qt_u, _T5_B), sp.Ge(Qt_r, m * Rmin * D)],
        sp.Lt(Qt_u, Qt_r),
        "the (non-strict) target with the g_u bound and the g_r bound (Lemma 5)",
        DOM_L,
    )
    _add(
        "thm5-m-ln", "thm-5", _T5_SHOW,
        r"$$m-ln \leq 0 \qquad \text{since } m \leq n \text{ and } l \geq 1$$",
        [sp.Le(m, n), sp.Ge(l, 1)],
        sp.Le(m - l * n, 0),
        "m <= n <= ln",
        DOM_L,
    )
    _add(
        "thm5-m-ln-Rmax", "thm-5", _T5_SHOW,
        r"$$\Longrightarrow (m-ln)DR_{max} \leq 0$$",
        [sp.Le(m - l * n, 0)],
        sp.Le((m - l * n) * D * Rmax, 0),
        "previous line times D*Rmax >= 0",
        DOM_L,
    )
    _add(
        "thm5-lnD", "thm-5", _T5_SHOW,
        r"$ln \geq m \Rightarrow lnD \geq mD$",
        [sp.Ge(l * n, m)],
        sp.Ge(l * n * D, m * D),
        "times D > 0",
        DOM_L,
    )
    _add(
        "thm5-lnD-plus", "thm-5", _T5_SHOW,
        r"$\Rightarrow lnD + ln - l \geq mD$",
        [sp.Ge(l * n * D, m * D)],
        sp.Ge(l * n * D + l * n - l, m * D),
        "no justification printed (ln - l >= 0)",
        DOM_L,
    )
    _add(
        "thm5-strict", "thm-5", _T5_SHOW,
        r"$\Rightarrow R_{min}(lnD + ln - l - mD) < 0$ \text{since } $ln \geq l$",
        [sp.Ge(l * n * D + l * n - l, m * D), sp.Ge(l * n, l), sp.Lt(Rmin, 0)],
        sp.Lt(Rmin * (l * n * D + l * n - l - m * D), 0),
        "previous line; ln >= l; Rmin < 0",
        DOM_L,
    )
    _add(
        "thm5-strict-intended", "thm-5", _T5_SHOW,
        r"(intended) $\Rightarrow R_{min}(lnD + ln - l - mD) \leq 0$",
        [sp.Ge(l * n * D + l * n - l, m * D), sp.Ge(l * n, l), sp.Lt(Rmin, 0)],
        sp.Le(Rmin * (l * n * D + l * n - l - m * D), 0),
        "previous line times Rmin < 0, non-strict",
        DOM_L,
    )
    _add(
        "thm5-strict-2", "thm-5", _T5_SHOW,
        r"$\Rightarrow (ln(D+1) - l)R_{min} < mDR_{min}$",
        [sp.Lt(Rmin * (l * n * D + l * n - l - m * D), 0)],
        sp.Lt((l * n * (D + 1) - l) * Rmin, m * D * Rmin),
        "rearranging the printed previous line",
        DOM_L,
    )
    _add(
        "thm5-strict-2-from-valid", "thm-5", _T5_SHOW,
        r"$lnD + ln - l \geq mD \Rightarrow (ln(D+1) - l)R_{min} < mDR_{min}$ (the strict line "
        r"checked from the last valid line)",
        [sp.Ge(l * n * D + l * n - l, m * D)],
        sp.Lt((l * n * (D + 1) - l) * Rmin, m * D * Rmin),
        "whether the strict conclusion holds at all on the domain",
        DOM_L,
    )
    _add(
        "thm5-strict-2-intended", "thm-5", _T5_SHOW,
        r"(intended) $\Rightarrow (ln(D+1) - l)R_{min} \leq mDR_{min}$",
        [sp.Le(Rmin * (l * n * D + l * n - l - m * D), 0)],
        sp.Le((l * n * (D + 1) - l) * Rmin, m * D * Rmin),
        "rearranging the intended previous line",
        DOM_L,
    )
    _add(
        "thm5-strict-3", "thm-5", _T5_SHOW,
        r"$\Rightarrow (m-ln)DR_{max} + (ln(D+1) - l)R_{min} < mDR_{min}$ \text{since } "
        r"$(m-ln)DR_{max} \leq 0$",
        [sp.Lt((l * n * (D + 1) - l) * Rmin, m * D * Rmin), sp.Le((m - l * n) * D * Rmax, 0)],
        sp.Lt(_T5_B, m * D * Rmin),
        "printed previous line plus (m - ln)DRmax <= 0",
        DOM_L,
    )
    _add(
        "thm5-strict-3-intended", "thm-5", _T5_SHOW,
        r"(intended) $\Rightarrow (m-ln)DR_{max} + (ln(D+1) - l)R_{min} \leq mDR_{min}$",
        [sp.Le((l * n * (D + 1) - l) * Rmin, m * D * Rmin), sp.Le((m - l * n) * D * Rmax, 0)],
        sp.Le(_T5_B, m * D * Rmin),
        "intended previous line plus (m - ln)DRmax <= 0",
        DOM_L,
    )
    _add(
        "thm5-gu-lt-gr", "thm-5", _T5_SHOW,
        r"$\Rightarrow \tilde{Q}_{M_2}^*(\mathbf{s}, \mathbf{g}_u, \mathbf{a}) < "
        r"\tilde{Q}_{M_2}^*(\mathbf{s}, \mathbf{g}_r, \mathbf{a})$",
        [sp.Lt(_T5_B, m * D * Rmin), sp.Le(Qt_u, _T5_B), sp.Ge(Qt_r, m * Rmin * D)],
        sp.Lt(Qt_u, Qt_r),
        "printed previous line with the g_u bound and the g_r bound",
        DOM_L,
    )
    _add(
        "thm5-gu-lt-gr-intended", "thm-5", _T5_SHOW,
        r"(intended) $\Rightarrow \tilde{Q}_{M_2}^*(\mathbf{s}, \mathbf{g}_u, \mathbf{a}) \leq "
        r"\tilde{Q}_{M_2}^*(\mathbf{s}, \mathbf{g}_r, \mathbf{a})$",
        [sp.Le(_T5_B, m * D * Rmin), sp.Le(Qt_u, _T5_B), sp.Ge(Qt_r, m * Rmin * D)],
        sp.Le(Qt_u, Qt_r),
        "the non-strict chain gives only <=, which the maximisation needs",
        DOM_L,
    )
    _add(
        "thm5-final", "thm-5", _T5_END,
        r"$$\max_{\mathbf{g}\in\mathcal{G}} \{ \tilde{\bar{Q}}_{M_2}^*(\mathbf{s},\mathbf{g},"
        r"\mathbf{a}) \} = \max_{\mathbf{g}\in\mathcal{G}_r} \{ \tilde{\bar{Q}}_{M_2}^*(\mathbf{s},"
        r"\mathbf{g},\mathbf{a}) \} = ...$$",
        [sp.Le(M_u, M_r)],
        sp.Eq(sp.Max(M_r, M_u), M_r),
        "M_r, M_u = maxima over G_r and G \\ G_r; only the non-strict Q~(g_u) <= Q~(g_r) is used",
        DOM_L,
    )

    return tuple(steps)


#: Every encoded step, in proof order.
PROOF_STEPS = _build_steps()
