"""A second opinion on the proof tables: every :class:`.ProofStep` re-decided by the SMT solver z3.

The certificate search of :mod:`.checker` is the project's own decider.  This module decides the same steps
with an independent, standard procedure and compares the two verdicts step for step (issue 23, point 6).

**Encoding.**  A step (:mod:`.thm2`, :mod:`.lem1`, :mod:`.thm5`) is the implication
``domain AND premises AND symbol facts  =>  conclusion``.  Every sympy symbol becomes one z3 constant of its
sympy domain: ``z3.Int`` for the integer symbols of :mod:`.symbols` (``n``, ``m``, ``l``, ``D``, ``T``,
``k``, ``Pstar``, ``Pg``, ``Pd``), ``z3.Real`` for the real ones; a sympy sign assumption on a symbol
(``positive``, ``nonnegative``, ...) becomes a fact (:func:`symbol_facts`; the proof symbols carry none).
Rationals become exact z3 rationals, ``+``, ``*`` and positive integer powers become z3 terms, ``Max``/``Min``
become ``If`` terms, ``sympy.false`` ("which is a contradiction") becomes ``False``.  Nothing else is
translated: anything else raises :class:`~golemm_verify.core.errors.SmtEncodingError`.

**Decision.**  The step holds iff ``hypotheses AND NOT conclusion`` is unsatisfiable.  ``unsat`` is a
proof (z3's, not ours); ``sat`` gives a model, read as exact integers and rationals and re-evaluated with
sympy against the step's own relations (:func:`verify_model`; a model that fails raises
:class:`~golemm_verify.core.errors.SmtModelError`); ``unknown`` is *undecided*, never agreement.  Every step
mixes integer symbols (the domain's ``n``, ``m``, ``D``) with real ones, so the exact problem is in the
theory of mixed integer/real arithmetic, linear (``QF_LIRA``) or nonlinear (``QF_NIRA``, products such as
``m*D*Rmin``).  Nonlinear integer arithmetic is undecidable in general; z3 answers it by incomplete
procedures.  If it answers ``unknown``, the step is decided again in the *real relaxation* (every integer
symbol a ``z3.Real``), which z3's ``nlsat`` procedure decides completely (``QF_NRA``): ``unsat`` there is
unsat over the integers too (the integers are a subset of the reals), so it is a proof; a ``sat`` model of
the relaxation is a counterexample only if its integer symbols take integer values; otherwise the step
stays undecided.  No float is ever used.

>>> from golemm_verify.claims.proof_algebra import step_by_id
>>> decide_step(step_by_id("thm2-ii-Pdiff")).verdict
'follows'
>>> decide_step(step_by_id("thm2-ii-Pdiff"), relax_integers=True).verdict  # P* < P^g needs integers
'does not follow'
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import sympy as sp
from sympy.logic.boolalg import BooleanFalse, BooleanTrue

from ...core.errors import SmtEncodingError, SmtModelError, SolverUnavailableError
from .checker import PROOF_STEPS, StepVerdict, check_step
from .step import ProofStep

#: The per-step time limit of the solver, in seconds (the issue's 20 s).
TIMEOUT_S = 20.0

#: The value of :attr:`SmtVerdict.note` when z3-solver is not installed.
MISSING = "z3 not installed"

#: Symbols printed first in a counterexample (the order of :data:`.checker.GRID`); the rest by name.
_ORDER = ("n", "D", "m", "l", "Rmin", "Rmax")


@dataclass(frozen=True)
class SmtVerdict:
    """z3's verdict on one step.

    ``follows`` is ``True`` (``hypotheses AND NOT conclusion`` unsat), ``False`` (sat: ``counterexample`` is
    the model, ``((name, value), ...)`` with sympy integers/rationals, re-checked exactly) or ``None``
    (unknown, or z3 not installed).  ``logic`` names the arithmetic that decided it (``QF_LIRA``,
    ``QF_NIRA``, or ``QF_NRA`` for the real relaxation), ``note`` the solver's answer, ``seconds`` the
    wall-clock time (kept out of the report).
    """

    step_id: str
    follows: bool | None
    logic: str
    note: str
    counterexample: tuple | None = None
    seconds: float = 0.0

    @property
    def verdict(self) -> str:
        return {True: "follows", False: "does not follow", None: "undecided"}[self.follows]

    def cell(self) -> str:
        """The report's "SMT (z3)" cell: verdict and how it was decided, no timings and no model (a model
        depends on z3's version; the certificate column carries the project's own counterexample)."""
        if self.note == MISSING:
            return MISSING
        if self.follows is True:
            return f"follows (unsat, {self.logic})"
        if self.follows is False:
            return f"does not follow (sat, {self.logic}; model re-checked exactly)"
        return f"undecided ({self.note}, {self.logic})"


@dataclass(frozen=True)
class StepComparison:
    """One step decided twice: by the certificate search (:func:`.checker.check_step`) and by z3."""

    claim_id: str
    step_id: str
    certificate: str  # "follows" / "does not follow" / "undecided"
    smt: str  # the same, from :class:`SmtVerdict`
    counterexample: tuple | None  # z3's model, if any
    certificate_verdict: StepVerdict
    smt_verdict: SmtVerdict

    @property
    def agree(self) -> bool:
        """Both decided and equal; an undecided side is never agreement."""
        return self.certificate == self.smt and self.certificate != "undecided"


# --------------------------------------------------------------------------------------
# z3, lazily
# --------------------------------------------------------------------------------------


def z3_available() -> bool:
    """Whether z3-solver can be imported (the ``parametric`` extra)."""
    try:
        _z3()
    except SolverUnavailableError:
        return False
    return True


def _z3():
    """The z3 module, or :class:`SolverUnavailableError` (z3 is optional: the core install lacks it)."""
    try:
        import z3
    except ImportError as exc:
        raise SolverUnavailableError(
            "the SMT second opinion needs z3-solver: pip install 'golemm-verify[parametric]'"
        ) from exc
    return z3


# --------------------------------------------------------------------------------------
# Translation
# --------------------------------------------------------------------------------------


def symbol_sort(sym: sp.Symbol, *, relax_integers: bool = False) -> str:
    """``"Int"`` for a sympy integer symbol (``n``, ``m``, ``l``, ``D``, ``T``, ``k``, ``Pstar``, ``Pg``,
    ``Pd`` of :mod:`.symbols`), ``"Real"`` for a real one (or for every symbol with ``relax_integers``).

    A symbol whose sympy domain is not known to be real has no faithful z3 sort: :class:`SmtEncodingError`.
    """
    if sym.is_integer:
        return "Real" if relax_integers else "Int"
    if sym.is_real:
        return "Real"
    raise SmtEncodingError(f"symbol {sym} is not declared real or integer: no z3 sort", witness=sym)


def symbol_facts(symbols) -> tuple:
    """The sign assumptions sympy attaches to ``symbols`` (``positive``, ``nonnegative``, ``negative``,
    ``nonpositive``), as relations; a z3 constant carries only its sort, so these must be stated.
    The symbols of :mod:`.symbols` carry none (their bounds are the domains ``DOM_T2`` and ``DOM_L``)."""
    out = []
    zero = sp.Integer(0)
    for s in sorted(symbols, key=str):  # unevaluated: sympy would reduce ``p > 0`` to True for a positive p
        if s.is_positive:
            out.append(sp.Gt(s, zero, evaluate=False))
        elif s.is_nonnegative:
            out.append(sp.Ge(s, zero, evaluate=False))
        elif s.is_negative:
            out.append(sp.Lt(s, zero, evaluate=False))
        elif s.is_nonpositive:
            out.append(sp.Le(s, zero, evaluate=False))
    return tuple(out)


def z3_constants(symbols, *, relax_integers: bool = False) -> dict:
    """One z3 constant per sympy symbol, of the symbol's sort (:func:`symbol_sort`)."""
    z3 = _z3()
    make = {"Int": z3.Int, "Real": z3.Real}
    return {s: make[symbol_sort(s, relax_integers=relax_integers)](s.name) for s in symbols}


def to_z3(expr: sp.Basic, env: dict):
    """``expr`` (a sympy polynomial expression with ``Max``/``Min``, or a relation/conjunction of them) as an
    exactly equivalent z3 term over the constants ``env`` (:func:`z3_constants`)."""
    z3 = _z3()
    return _translate(expr, env, z3)


_RELATIONS = {
    sp.Equality: lambda a, b: a == b,
    sp.Unequality: lambda a, b: a != b,
    sp.StrictLessThan: lambda a, b: a < b,
    sp.LessThan: lambda a, b: a <= b,
    sp.StrictGreaterThan: lambda a, b: a > b,
    sp.GreaterThan: lambda a, b: a >= b,
}


def _translate(e: sp.Basic, env: dict, z3):
    if isinstance(e, sp.Symbol):
        if e not in env:
            raise SmtEncodingError(f"symbol {e} has no z3 constant", witness=e)
        return env[e]
    if isinstance(e, sp.Integer):
        return z3.IntVal(int(e))
    if isinstance(e, sp.Rational):
        return z3.Q(int(e.p), int(e.q))
    if isinstance(e, sp.Add):
        return z3.Sum(*[_translate(a, env, z3) for a in e.args])
    if isinstance(e, sp.Mul):
        return z3.Product(*[_translate(a, env, z3) for a in e.args])
    if isinstance(e, sp.Pow) and e.exp.is_Integer and e.exp > 0:
        base = _translate(e.base, env, z3)
        return z3.Product(*([base] * int(e.exp)))
    if isinstance(e, (sp.Max, sp.Min)):
        args = [_translate(a, env, z3) for a in e.args]
        out = args[0]
        for a in args[1:]:
            out = z3.If(out >= a, out, a) if isinstance(e, sp.Max) else z3.If(out <= a, out, a)
        return out
    if isinstance(e, BooleanTrue):
        return z3.BoolVal(True)
    if isinstance(e, BooleanFalse):
        return z3.BoolVal(False)
    if isinstance(e, sp.And):
        return z3.And(*[_translate(a, env, z3) for a in e.args])
    if isinstance(e, sp.Or):
        return z3.Or(*[_translate(a, env, z3) for a in e.args])
    if isinstance(e, sp.Not):
        return z3.Not(_translate(e.args[0], env, z3))
    for kind, make in _RELATIONS.items():
        if type(e) is kind:
            return make(_translate(e.lhs, env, z3), _translate(e.rhs, env, z3))
    raise SmtEncodingError(f"no exact z3 translation of {e!r} ({type(e).__name__})", witness=e)


def hypotheses(step: ProofStep) -> tuple:
    """What a step may assume: its domain, its premises and the sign facts of its symbols."""
    return (*step.domain, *step.premises, *symbol_facts(step.symbols))


def _degree(e: sp.Basic) -> int:
    """Total polynomial degree of a term or relation (of the expanded polynomial; through ``Max``/``Min``,
    an upper bound read off the expression's structure)."""
    if isinstance(e, (sp.Max, sp.Min, sp.And, sp.Or, sp.Not)):
        return max((_degree(a) for a in e.args), default=0)
    if isinstance(e, sp.core.relational.Relational):
        return _degree(e.lhs - e.rhs) if not e.has(sp.Max, sp.Min) else max(_degree(e.lhs), _degree(e.rhs))
    if isinstance(e, (BooleanTrue, BooleanFalse)) or not e.free_symbols:
        return 0
    if not e.has(sp.Max, sp.Min):
        return sp.Poly(e, *sorted(e.free_symbols, key=str)).total_degree()
    if isinstance(e, sp.Add):
        return max(_degree(a) for a in e.args)
    if isinstance(e, sp.Mul):
        return sum(_degree(a) for a in e.args)
    if isinstance(e, sp.Pow) and e.exp.is_Integer and e.exp > 0:
        return int(e.exp) * _degree(e.base)
    raise SmtEncodingError(f"no polynomial degree for {e!r}", witness=e)


def step_logic(step: ProofStep, *, relax_integers: bool = False) -> str:
    """The SMT-LIB logic of a step's decision problem: ``QF_{L,N}{IRA,RA,IA}`` by degree and sorts."""
    rels = (*hypotheses(step), step.conclusion)
    linear = max(_degree(r) for r in rels) <= 1
    sorts = {symbol_sort(s, relax_integers=relax_integers) for s in step.symbols}
    theory = {frozenset({"Int", "Real"}): "IRA", frozenset({"Real"}): "RA", frozenset({"Int"}): "IA"}
    return ("QF_L" if linear else "QF_N") + theory.get(frozenset(sorts), "RA")


# --------------------------------------------------------------------------------------
# Models
# --------------------------------------------------------------------------------------


def _model_value(value, z3):
    """An exact sympy number for a z3 model value, or z3's exact text for an irrational algebraic one."""
    if z3.is_int_value(value):
        return sp.Integer(value.as_long())
    if z3.is_rational_value(value):
        return sp.Rational(value.numerator_as_long(), value.denominator_as_long())
    return value.sexpr()  # an algebraic number (root-obj ...), exact in z3's own notation


def _ordered(symbols) -> list:
    first = [s for name in _ORDER for s in symbols if s.name == name]
    return first + sorted((s for s in symbols if s not in first), key=str)


def verify_model(step: ProofStep, values: dict, *, relax_integers: bool = False) -> None:
    """Re-evaluate a counterexample exactly with sympy: every hypothesis true, the conclusion false, and
    every integer symbol an integer (unless ``relax_integers``); :class:`SmtModelError` otherwise (the
    encoding would be wrong)."""
    bad = [s for s, v in values.items() if s.is_integer and not (isinstance(v, sp.Basic) and v.is_Integer)]
    if bad and not relax_integers:
        raise SmtModelError(f"{step.id}: integer symbols {bad} get non-integer values", witness=values)
    for rel in hypotheses(step):
        if rel.xreplace(values) is not sp.true:
            raise SmtModelError(f"{step.id}: model violates hypothesis {rel}", witness=values)
    if step.conclusion.xreplace(values) is not sp.false:
        raise SmtModelError(f"{step.id}: model satisfies the conclusion {step.conclusion}", witness=values)


# --------------------------------------------------------------------------------------
# Decision
# --------------------------------------------------------------------------------------


def _solve(step: ProofStep, relax_integers: bool, timeout_s: float):
    """``(answer, values or None, logic, reason)`` for ``hypotheses AND NOT conclusion``."""
    z3 = _z3()
    env = z3_constants(step.symbols, relax_integers=relax_integers)
    logic = step_logic(step, relax_integers=relax_integers)
    # nlsat (complete for polynomial real arithmetic) for the pure-real problems; z3's default strategy for
    # the mixed integer/real ones (its integer procedures are incomplete for nonlinear problems)
    solver = z3.SolverFor(logic) if logic in ("QF_NRA", "QF_LRA") else z3.Solver()
    solver.set("timeout", int(timeout_s * 1000))
    for rel in hypotheses(step):
        solver.add(_translate(rel, env, z3))
    solver.add(z3.Not(_translate(step.conclusion, env, z3)))
    answer = solver.check()
    if answer == z3.unsat:
        return "unsat", None, logic, ""
    if answer == z3.sat:
        model = solver.model()
        values = {s: _model_value(model.eval(c, model_completion=True), z3) for s, c in env.items()}
        return "sat", values, logic, ""
    return "unknown", None, logic, solver.reason_unknown()


def decide_step(step: ProofStep, *, timeout_s: float = TIMEOUT_S, relax_integers: bool = False) -> SmtVerdict:
    """z3's verdict on one step of :mod:`.thm2`, :mod:`.lem1` or :mod:`.thm5` (see the module docstring).

    With the sorts of :mod:`.symbols` first; on ``unknown`` again in the real relaxation (unsat there is a
    proof; a model there counts only if its integer symbols are integers).  ``relax_integers`` decides the
    relaxation only (every integer symbol a real): the planted tests use it to show that a step which needs
    integrality (``thm2-ii-Pdiff``) changes its verdict.
    """
    t0 = time.perf_counter()
    answer, values, logic, reason = _solve(step, relax_integers, timeout_s)
    if answer == "unknown" and not relax_integers:
        answer2, values2, logic2, reason2 = _solve(step, True, timeout_s)
        integral = values2 is not None and all(
            isinstance(v, sp.Basic) and v.is_Integer for s, v in values2.items() if s.is_integer
        )
        if answer2 == "unsat" or (answer2 == "sat" and integral):
            answer, values, logic = answer2, values2, f"{logic2}, the real relaxation of {logic}"
        else:
            reason = f"{logic}: {reason}; real relaxation: {answer2}" + (f" ({reason2})" if reason2 else "")
    seconds = time.perf_counter() - t0
    if answer == "unsat":
        return SmtVerdict(step.id, True, logic, "unsat", seconds=seconds)
    if answer == "sat":
        rational = all(isinstance(v, sp.Basic) for v in values.values())
        if rational:
            verify_model(step, values, relax_integers=relax_integers)
        cex = tuple((s.name, values[s]) for s in _ordered(values))
        return SmtVerdict(step.id, False, logic, "sat", counterexample=cex, seconds=seconds)
    return SmtVerdict(step.id, None, logic, f"unknown: {reason}", seconds=seconds)


def missing_verdict(step: ProofStep) -> SmtVerdict:
    """The placeholder verdict when z3-solver is not installed (the report's cell says so)."""
    return SmtVerdict(step.id, None, "", MISSING)


def decide_all(steps: Sequence = PROOF_STEPS, *, timeout_s: float = TIMEOUT_S) -> tuple:
    """:func:`decide_step` for every step (all three proofs by default); without z3 the placeholders of
    :func:`missing_verdict`, so that ``golemm-verify check`` runs on the core install."""
    if not z3_available():
        return tuple(missing_verdict(s) for s in steps)
    return tuple(decide_step(s, timeout_s=timeout_s) for s in steps)


def compare(step: ProofStep, certificate: StepVerdict, smt: SmtVerdict) -> StepComparison:
    """One row of the comparison: the step's proof and id, both verdicts, z3's counterexample."""
    return StepComparison(
        claim_id=step.claim_id, step_id=step.id, certificate=certificate.verdict, smt=smt.verdict,
        counterexample=smt.counterexample, certificate_verdict=certificate, smt_verdict=smt,
    )


def compare_all(steps: Sequence = PROOF_STEPS, *, timeout_s: float = TIMEOUT_S) -> tuple:
    """Every step decided by both deciders (:func:`.checker.check_step` and :func:`decide_step`)."""
    _z3()
    return tuple(compare(s, check_step(s), decide_step(s, timeout_s=timeout_s)) for s in steps)


def disagreements(rows: Sequence) -> list:
    """One message per row that does not agree, naming the proof and the step."""
    out = []
    for r in rows:
        if r.agree:
            continue
        what = "undecided by one side" if "undecided" in (r.certificate, r.smt) else "DISAGREE"
        cex = f"; z3 model {r.counterexample}" if r.counterexample else ""
        out.append(
            f"{r.claim_id} step {r.step_id}: {what}: certificate search says {r.certificate!r} "
            f"({r.certificate_verdict.method}), z3 says {r.smt!r} ({r.smt_verdict.note}, "
            f"{r.smt_verdict.logic}){cex}"
        )
    return out
