"""Deciding one claim on one dynamics for every real reward vector, and the exact region where it fails.

:func:`decide` asks z3 whether *assumptions, the tables' definitions and some violated location* is
satisfiable.  Unsatisfiable: the claim holds for every reward vector of the dynamics that meets Section 2
(a proof).  Satisfiable: z3's model is an exact rational witness, which is replayed with the ordinary
checker (:func:`replay`: the instance built at that point by the scope's own builder, the claim's own check)
and must be violated there; a witness that does not replay is an encoding error and raises.

:func:`failure_regions` then describes *when* the claim fails: around a witness, the reward vectors on which
every optimal-action set, every maximum's arg-set, ``R_min``'s and ``R_max``'s arg-sets and the violated
comparison's sign stay as at the witness form a relatively open polyhedron on which every table entry is one
linear form and the claim fails throughout.  Its constraints, with the auxiliary variables eliminated by z3's
quantifier elimination for linear real arithmetic, are the region.  Blocking each region and asking again
until no violation is left gives the exact failure set as a finite union of regions.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

from ...claims import Context, get_claim
from .encoding import Encoding, encoding_for_dynamics
from .formulas import BOUNDS_FROM_TASK, FORMULAS, NOT_ENCODED, REWARD_FREE
from .model import ParametricDynamics, ParametricError

HOLDS = "holds"
VIOLATED = "violated"
UNDECIDED = "undecided"
NOT_DECIDED = "not encoded"

#: Per query (milliseconds); a query that runs out says "undecided", never a verdict.
TIMEOUT_MS = 120_000


@dataclass
class Decision:
    """The parametric verdict of one claim on one dynamics."""

    claim_id: str
    verdict: str
    locations: int = 0
    witness: dict | None = None  # parameter name -> Fraction
    where: dict | None = None  # the violated location's indices (s, g, a)
    regions: list = field(default_factory=list)  # formulas (strings) whose union is the failure set
    complete: bool = False  # regions cover the whole failure set
    note: str = ""


def _rational(z3, value) -> Fraction:
    value = z3.simplify(value)
    if z3.is_rational_value(value):
        return Fraction(value.numerator_as_long(), value.denominator_as_long())
    raise ParametricError(f"z3 gave the non-rational value {value}")  # pragma: no cover - LRA models are rational


def witness_point(enc: Encoding, model) -> dict[str, Fraction]:
    """The model's rational reward vector (parameters the formula never read take 0)."""
    z3 = enc.z3
    out = {}
    for name, var in enc.theta.items():
        out[name] = _rational(z3, model.eval(var, model_completion=True))
    if enc.penalty_mode == "symbol":
        out["p"] = _rational(z3, model.eval(z3.Real("p"), model_completion=True))
    return out


def context_at(dyn: ParametricDynamics, point: dict, penalty_mode: str = "bound",
               bounds_from: str = "both") -> Context:
    """The ordinary claims' context of the instance at ``point`` (the finite-alphabet mode's context)."""
    world, m1, m2 = dyn.instance(point)
    ctx = Context(world, m1, m2, bounds_from=bounds_from)
    if penalty_mode == "r_min":
        ctx = ctx.replace(penalty_override=ctx.bounds.r_min)
    elif penalty_mode == "symbol":
        ctx = ctx.replace(penalty_override=point["p"])
    return ctx


def replay(dyn: ParametricDynamics, claim_id: str, point: dict, penalty_mode: str = "bound") -> bool:
    """The ordinary check of ``claim_id`` at ``point``: True when it holds."""
    return _replay(dyn, claim_id, point, penalty_mode, None)


def _replay(dyn, claim_id, point, penalty_mode, check) -> bool:
    check = check or get_claim(claim_id).check
    return check(context_at(dyn, point, penalty_mode, bounds_from(claim_id))).holds


def bounds_from(claim_id: str) -> str:
    """Whose rewards ``R_min`` and ``R_max`` bound for the claim: both tasks', or M1's alone."""
    return "task" if claim_id in BOUNDS_FROM_TASK else "both"


def encoding_for(dyn: ParametricDynamics, claim_id: str, penalty_mode: str) -> Encoding:
    return encoding_for_dynamics(dyn, penalty_mode=penalty_mode, bounds_from=bounds_from(claim_id))


def _solver(enc: Encoding):
    s = enc.z3.Solver()
    s.set("timeout", TIMEOUT_MS)
    return s


def decide(dyn: ParametricDynamics, claim_id: str, *, penalty_mode: str = "bound", regions: int = 0,
           check_replay: bool = True, formula=None, check=None) -> Decision:
    """Decide ``claim_id`` on ``dyn`` for every reward vector; ``regions``: up to that many failure regions.

    ``formula`` / ``check``: a claim not in the registry (its negation's builder and its ordinary check), for
    the planted twins of the tests.  Raises :class:`ParametricError` when the assumptions and the tables'
    definitions have no model at all (a verdict would then be vacuous) or a witness does not replay.
    """
    if formula is None and claim_id in REWARD_FREE:
        point = {n: Fraction(-1) if n in dyn.step_names else Fraction(0) for n in dyn.names}
        holds = replay(dyn, claim_id, point, "bound")
        return Decision(claim_id, HOLDS if holds else VIOLATED, witness=None if holds else point,
                        where=None if holds else {},
                        note="reward-free: decided once for the dynamics by the ordinary check", complete=True)
    if formula is None and claim_id not in FORMULAS:
        return Decision(claim_id, NOT_DECIDED, note=NOT_ENCODED.get(claim_id, "not encoded"))
    enc = encoding_for(dyn, claim_id, penalty_mode)
    z3 = enc.z3
    disjuncts = (formula or FORMULAS[claim_id])(enc)
    if not disjuncts:
        return Decision(claim_id, HOLDS, 0, note="no location to check on this dynamics", complete=True)
    first, why = _has_model(enc)
    if first == z3.unknown:
        return Decision(claim_id, UNDECIDED, len(disjuncts), note=f"z3: {why}")
    if first != z3.sat:
        raise ParametricError(f"{claim_id} on {dyn.scope_name} {dyn.label}: Section 2's assumptions and the "
                              "tables' definitions have no model, so no verdict would mean anything")
    s = _solver(enc)
    if len(disjuncts) <= GROUPED_ABOVE:
        s.add(*enc.assumptions, *enc.defs)
    if len(disjuncts) > GROUPED_ABOVE:
        result, model, s = _decide_grouped(enc, disjuncts)
    else:
        s.add(z3.Or(*[bad for _, bad in disjuncts]))
        result = s.check()
        model = s.model() if result == z3.sat else None
    if result == z3.unsat:
        return Decision(claim_id, HOLDS, len(disjuncts), complete=True)
    if result != z3.sat:
        return Decision(claim_id, UNDECIDED, len(disjuncts), note=f"z3: {s.reason_unknown()}")
    point = witness_point(enc, model)
    where = next(loc for loc, bad in disjuncts if z3.is_true(model.eval(bad, model_completion=True)))
    if check_replay and _replay(dyn, claim_id, point, penalty_mode, check):
        raise ParametricError(
            f"{claim_id} on {dyn.scope_name} {dyn.label}: z3's witness {fmt_point(point)} does not replay "
            "(the ordinary check holds there): the encoding disagrees with the check")
    decision = Decision(claim_id, VIOLATED, len(disjuncts), witness=point, where=where)
    if regions:
        decision.regions, decision.complete = failure_regions(dyn, claim_id, penalty_mode=penalty_mode,
                                                              limit=regions)
    return decision


def _has_model(enc: Encoding):
    """Whether the assumptions and the definitions have a model (else every verdict would be vacuous): a
    reward vector meeting the assumptions, then the definitions with the rewards fixed there (the optimal
    values exist and are unique at every such point, so this is the same question, and far cheaper)."""
    z3 = enc.z3
    s = _solver(enc)
    s.add(*enc.assumptions)
    result = s.check()
    if result != z3.sat:
        return result, s.reason_unknown() if result == z3.unknown else ""
    model = s.model()
    fixed = [v == model.eval(v, model_completion=True) for v in enc.theta.values()]
    if enc.penalty_mode == "symbol":
        fixed.append(z3.Real("p") == 0)
    t = _solver(enc)
    t.add(*fixed, *enc.assumptions, *enc.defs)
    result = t.check()
    return result, t.reason_unknown() if result == z3.unknown else ""


#: Above this many locations a claim is decided one joint state at a time (below: one query).
GROUPED_ABOVE = 2000


class _Closure:
    """The definitions each auxiliary variable depends on, transitively (computed once per encoding)."""

    def __init__(self, enc: Encoding):
        self.enc, self.z3 = enc, enc.z3
        params = {v.get_id() for v in enc.theta.values()}
        self.vars_of = [[v.get_id() for v in _variables(self.z3, d) if v.get_id() not in params]
                        for d in enc.defs]
        self.index: dict[int, list[int]] = {}
        for k, ids in enumerate(self.vars_of):
            for v in ids:
                self.index.setdefault(v, []).append(k)

    def defs_for(self, formula) -> list:
        todo = [v.get_id() for v in _variables(self.z3, formula)]
        seen, picked = set(), set()
        while todo:
            v = todo.pop()
            if v in seen:
                continue
            seen.add(v)
            for k in self.index.get(v, ()):
                if k not in picked:
                    picked.add(k)
                    todo.extend(self.vars_of[k])
        return [self.enc.defs[k] for k in sorted(picked)]


def _decide_grouped(enc: Encoding, disjuncts: list, extra=(), closure=None):
    """One query per joint state ``s`` of the locations: the assumptions, the definitions the state's
    locations depend on (their closure over the auxiliary variables), ``extra`` and the state's violations.
    Every query unsatisfiable: the claim holds (the union of the queries is the single query); the first
    satisfiable one gives the witness."""
    z3 = enc.z3
    closure = closure or _Closure(enc)
    groups: dict = {}
    for loc, bad in disjuncts:
        groups.setdefault(loc.get("s", -1), []).append(bad)
    s = None
    for _, bads in sorted(groups.items()):
        body = z3.Or(*bads)
        s = _solver(enc)
        s.add(*enc.assumptions, *closure.defs_for(z3.And(body, *extra)), *extra, body)
        result = s.check()
        if result != z3.unsat:
            return result, (s.model() if result == z3.sat else None), s
    return z3.unsat, None, s


def fmt_point(point: dict) -> str:
    return ", ".join(f"{k} = {v}" for k, v in point.items())


# ====================================================================== failure regions
def _pattern(enc: Encoding, model, defs=None) -> list:
    """At ``model``: every definition's disjunction replaced by the equalities and strict inequalities that hold
    there (optimal-action sets, arg-sets of every maximum and minimum), and the branch of ``R_min``'s ``If``."""
    z3 = enc.z3
    out = []
    for d in enc.defs if defs is None else defs:
        if z3.is_or(d) and all(z3.is_and(c) for c in d.children()):  # cases: the one that holds
            out.append(next(c for c in d.children() if z3.is_true(model.eval(c, model_completion=True))))
        elif z3.is_or(d):
            for eq in d.children():
                lhs, rhs = eq.children()
                if z3.is_true(model.eval(eq, model_completion=True)):
                    out.append(lhs == rhs)
                else:
                    out.append(_strict(z3, lhs, rhs, model))
        else:
            out.append(d)
    return out


def _strict(z3, lhs, rhs, model):
    return lhs > rhs if z3.is_true(model.eval(lhs > rhs, model_completion=True)) else lhs < rhs


def _atoms_at(z3, formula, model) -> list:
    """The violated disjunct's comparisons with their signs at ``model`` (a conjunction implying it)."""
    out = []
    stack = [formula]
    while stack:
        f = stack.pop()
        if z3.is_and(f) or z3.is_or(f) or z3.is_not(f) or z3.is_app_of(f, z3.Z3_OP_XOR):
            stack.extend(f.children())
            continue
        if z3.is_bool(f) and f.num_args() == 2 and not z3.is_true(f) and not z3.is_false(f):
            lhs, rhs = f.children()
            if z3.is_arith(lhs):
                if z3.is_true(model.eval(lhs == rhs, model_completion=True)):
                    out.append(lhs == rhs)
                else:
                    out.append(_strict(z3, lhs, rhs, model))
    return out


def failure_regions(dyn: ParametricDynamics, claim_id: str, *, penalty_mode: str = "bound", limit: int = 20):
    """Up to ``limit`` regions whose union is the failure set, each a conjunction of linear constraints over the
    parameters (within Section 2's assumptions); ``complete`` when no violation is left outside them.

    A region starts as the witness's pattern (:func:`_pattern`, on the definitions the violated location
    depends on) projected onto the parameters; then each of its constraints is dropped in turn when z3 proves
    that the location still fails on every assumption-meeting point of what is left (*region and assumptions
    and the location holding* unsatisfiable).  So every region lies in the failure set, and the loop ends
    only when the failure set has no point outside them.  A projection that z3 cannot finish in
    :data:`TIMEOUT_MS` ends the list, marked incomplete.
    """
    enc = encoding_for(dyn, claim_id, penalty_mode)
    z3 = enc.z3
    disjuncts = FORMULAS[claim_id](enc)
    bads = [b for _, b in disjuncts]
    closure = _Closure(enc)
    grouped = len(disjuncts) > GROUPED_ABOVE
    if not grouped:
        s = _solver(enc)
        s.add(*enc.assumptions, *enc.defs)
        s.add(z3.Or(*bads))
    params = list(enc.theta.values()) + ([z3.Real("p")] if penalty_mode == "symbol" else [])
    out: list = []
    while len(out) < limit:
        if grouped:
            result, model, _ = _decide_grouped(enc, disjuncts, [z3.Not(r) for r in out], closure)
        else:
            result = s.check()
            model = s.model() if result == z3.sat else None
        if result != z3.sat:
            return out, result == z3.unsat
        bad = next(b for b in bads if z3.is_true(model.eval(b, model_completion=True)))
        defs = closure.defs_for(bad)
        body = z3.And(*_pattern(enc, model, defs), *_atoms_at(z3, bad, model), *enc.assumptions)
        try:
            atoms = _conjuncts(z3, eliminate(z3, body, params))
        except z3.Z3Exception:
            return out, False
        holds = _solver(enc)
        holds.add(*enc.assumptions, *defs, z3.Not(bad))
        region = _generalise(z3, holds, atoms)
        out.append(region)
        if not grouped:
            s.add(z3.Not(region))
    if grouped:
        result, _, _ = _decide_grouped(enc, disjuncts, [z3.Not(r) for r in out], closure)
        return out, result == z3.unsat
    return out, s.check() == z3.unsat


def _conjuncts(z3, formula) -> list:
    if z3.is_and(formula):
        return [c for f in formula.children() for c in _conjuncts(z3, f)]
    return [formula]


def _generalise(z3, holds, atoms: list):
    """Drop every constraint whose removal keeps the region inside the failure set (proved by ``holds``)."""
    keep = list(atoms)
    for atom in list(atoms):
        trial = [a for a in keep if not a.eq(atom)]
        holds.push()
        holds.add(*trial)
        inside = holds.check() == z3.unsat
        holds.pop()
        if inside:
            keep = trial
    return z3.And(*keep) if len(keep) != 1 else keep[0]


def eliminate(z3, body, params):
    """``exists (auxiliaries). body`` as a quantifier-free formula over ``params``, simplified."""
    aux = [v for v in _variables(z3, body) if not any(v.eq(p) for p in params)]
    formula = z3.Exists(aux, body) if aux else body
    goal = z3.Goal()
    goal.add(formula)
    tactic = z3.Then(z3.Tactic("qe"), z3.Tactic("simplify"), z3.Tactic("ctx-solver-simplify"))
    result = z3.TryFor(tactic, TIMEOUT_MS)(goal)
    parts = [f for g in result for f in g]
    return z3.And(*parts) if parts else z3.BoolVal(True)


def _variables(z3, formula):
    seen, out, stack = set(), [], [formula]
    while stack:
        f = stack.pop()
        if z3.is_const(f) and f.decl().kind() == z3.Z3_OP_UNINTERPRETED:
            if f.get_id() not in seen:
                seen.add(f.get_id())
                out.append(f)
            continue
        stack.extend(f.children())
    return out


# ====================================================================== readable formulas
_FLIP = {"<=": ">", "<": ">=", ">=": "<", ">": "<=", "==": "!=", "!=": "=="}
_MIRROR = {"<=": ">=", "<": ">", ">=": "<=", ">": "<", "==": "==", "!=": "!="}


def render_formula(z3, formula) -> str:
    """A formula of linear constraints as text: every atom ``sum c_i x_i (op) c`` with exact coefficients,
    terms in name order, ``and`` / ``or`` / parentheses for the structure."""
    if z3.is_true(formula):
        return "true"
    if z3.is_false(formula):
        return "false"
    if z3.is_and(formula) or z3.is_or(formula):
        word = " and " if z3.is_and(formula) else " or "
        parts = [render_formula(z3, c) for c in formula.children()]
        if z3.is_and(formula):
            parts = _equalities(parts)
        parts = [p if " or " not in p or z3.is_or(formula) else f"({p})" for p in parts]
        return word.join(parts)
    if z3.is_not(formula):
        inner = formula.children()[0]
        op = _operator(z3, inner)
        if op is not None:
            return _atom(z3, inner, _FLIP[op])
        return f"not ({render_formula(z3, inner)})"
    op = _operator(z3, formula)
    if op is None:
        return str(formula)
    return _atom(z3, formula, op)


def _equalities(parts: list[str]) -> list[str]:
    """``x <= c`` and ``x >= c`` of one conjunction written once, as ``x == c`` (in the place of the first)."""
    out, dropped = [], set()
    for k, p in enumerate(parts):
        if k in dropped:
            continue
        for op, other in ((" <= ", " >= "), (" >= ", " <= ")):
            if op in p:
                twin = p.replace(op, other)
                if twin in parts[k + 1:]:
                    dropped.add(parts.index(twin, k + 1))
                    p = p.replace(op, " == ")
                break
        out.append(p)
    return out


def _operator(z3, f):
    for kind, op in ((z3.Z3_OP_LE, "<="), (z3.Z3_OP_LT, "<"), (z3.Z3_OP_GE, ">="), (z3.Z3_OP_GT, ">"),
                     (z3.Z3_OP_EQ, "=="), (z3.Z3_OP_DISTINCT, "!=")):
        if z3.is_app_of(f, kind) and f.num_args() == 2 and z3.is_arith(f.children()[0]):
            return op
    return None


def _linear(z3, e, scale: Fraction, out: dict) -> Fraction:
    """Add ``scale * e`` to ``out`` (name -> coefficient); returns the constant part."""
    if z3.is_rational_value(e) or z3.is_int_value(e):
        return scale * _rational(z3, e)
    if z3.is_add(e):
        return sum((_linear(z3, c, scale, out) for c in e.children()), Fraction(0))
    if z3.is_sub(e):
        first, *rest = e.children()
        const = _linear(z3, first, scale, out)
        return const + sum((_linear(z3, c, -scale, out) for c in rest), Fraction(0))
    if z3.is_app_of(e, z3.Z3_OP_UMINUS):
        return _linear(z3, e.children()[0], -scale, out)
    if z3.is_mul(e):
        consts = [c for c in e.children() if z3.is_rational_value(c) or z3.is_int_value(c)]
        others = [c for c in e.children() if not (z3.is_rational_value(c) or z3.is_int_value(c))]
        factor = scale
        for c in consts:
            factor *= _rational(z3, c)
        if len(others) == 1:
            return _linear(z3, others[0], factor, out)
        if not others:
            return factor
    if z3.is_const(e):
        out[str(e)] = out.get(str(e), Fraction(0)) + scale
        return Fraction(0)
    raise ParametricError(f"not a linear term: {e}")


def _atom(z3, f, op: str) -> str:
    lhs, rhs = f.children()
    coeffs: dict = {}
    const = _linear(z3, lhs, Fraction(1), coeffs) + _linear(z3, rhs, Fraction(-1), coeffs)
    coeffs = {k: v for k, v in sorted(coeffs.items()) if v != 0}
    if not coeffs:
        return str(f)
    first = next(iter(coeffs.values()))
    if first < 0:  # lead with a positive coefficient
        coeffs = {k: -v for k, v in coeffs.items()}
        const, op = -const, _MIRROR[op]
    terms = []
    for k, (name, c) in enumerate(coeffs.items()):
        sign = "-" if c < 0 else ("" if k == 0 else "+")
        mag = abs(c)
        body = name if mag == 1 else f"{mag}*{name}"
        terms.append(f"{sign} {body}".strip() if k else f"{'-' if c < 0 else ''}{body}")
    return f"{' '.join(terms)} {op} {-const}"


def formula_tree(z3, formula):
    """A formula of linear constraints as JSON: ``{"and": [...]}``, ``{"or": [...]}``, ``{"not": f}``,
    ``{"atom": [coefficients by name, operator, constant]}`` meaning ``sum c_i x_i (op) constant`` (exact
    rationals as strings); :func:`holds_at` evaluates it."""
    if z3.is_true(formula) or z3.is_false(formula):
        return {"const": bool(z3.is_true(formula))}
    if z3.is_and(formula) or z3.is_or(formula):
        return {"and" if z3.is_and(formula) else "or": [formula_tree(z3, c) for c in formula.children()]}
    if z3.is_not(formula):
        return {"not": formula_tree(z3, formula.children()[0])}
    op = _operator(z3, formula)
    if op is None:
        raise ParametricError(f"not a linear constraint: {formula}")
    lhs, rhs = formula.children()
    coeffs: dict = {}
    const = _linear(z3, lhs, Fraction(1), coeffs) + _linear(z3, rhs, Fraction(-1), coeffs)
    return {"atom": [{k: str(v) for k, v in sorted(coeffs.items()) if v != 0}, op, str(-const)]}


_OPS = {"<=": lambda d, t: d <= t, "<": lambda d, t: d < -t, ">=": lambda d, t: d >= -t, ">": lambda d, t: d > t,
        "==": lambda d, t: abs(d) <= t, "!=": lambda d, t: abs(d) > t}


def holds_at(tree, point, tolerance=0):
    """Whether the formula ``tree`` holds at ``point`` (name -> number; numpy arrays broadcast).  With
    Fractions and ``tolerance=0`` this is exact; pictures pass floats and a tolerance so that equalities show
    as thin bands (a picture, never a verdict)."""
    if "const" in tree:
        return np.full(np.shape(next(iter(point.values()))), tree["const"]) if point else tree["const"]
    if "and" in tree or "or" in tree:
        parts = [holds_at(t, point, tolerance) for t in tree.get("and", tree.get("or"))]
        if not parts:  # the empty conjunction is true, the empty disjunction false
            return holds_at({"const": "and" in tree}, point, tolerance)
        out = parts[0]
        for p in parts[1:]:
            out = (out & p) if "and" in tree else (out | p)
        return out
    if "not" in tree:
        return ~holds_at(tree["not"], point, tolerance) if tolerance else not holds_at(tree["not"], point)
    coeffs, op, const = tree["atom"]
    total = sum(_num(c, tolerance) * point[name] for name, c in coeffs.items()) - _num(const, tolerance)
    return _OPS[op](total, tolerance)


def _num(text, tolerance):
    value = Fraction(text)
    return float(value) if tolerance else value
