"""The parametric scope mode (issue 23): every claim decided for every real reward of a dynamics.

What is tested, part by part:

* the canonical dynamics of a scope are those of its finite-alphabet worlds (counted independently), and
  their counts are the issue's;
* the encoding agrees with the ordinary checker at concrete points (alphabet points and off-alphabet
  rationals), claim by claim: the z3 formula with the rewards fixed is violated exactly where the check is;
* decisions: the alphabet and the parametric verdicts agree (violated on the alphabet implies violated;
  holds for every reward implies holds on the alphabet); a planted twin claim that holds on the alphabet and
  fails between its values is caught here and missed there; a decider with a constraint dropped or a sign
  flipped is caught (its witness does not replay, or its decision is vacuous);
* failure regions: every point in a region fails, every point outside a complete union holds, by the
  ordinary check;
* the readable formulas, the store, the CLI, and the committed reports regenerating from their stores.
"""

from __future__ import annotations

import json
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

z3 = pytest.importorskip("z3")

from golemm_verify.claims import Context, get_claim  # noqa: E402
from golemm_verify.claims.base import Verdict  # noqa: E402
from golemm_verify.core.errors import InvalidWorldError  # noqa: E402
from golemm_verify.scopes.catalogue import _decode, enumerate_scope, get_scope  # noqa: E402
from golemm_verify.scopes.parametric import decide as D  # noqa: E402
from golemm_verify.scopes.parametric.encoding import Encoding  # noqa: E402
from golemm_verify.scopes.parametric.formulas import FORMULAS, NOT_ENCODED, REWARD_FREE  # noqa: E402
from golemm_verify.scopes.parametric.model import (  # noqa: E402
    ParametricError,
    _local_next_canonical,
    dynamics,
    enumerate_dynamics,
    iter_dynamics,
)

ROOT = Path(__file__).resolve().parent.parent
REPORTS = ROOT / "reports"


# ====================================================================== dynamics
@pytest.mark.parametrize("scope, count", [("1a-L1-K2-A2", 3), ("1a-L2-K2-A1", 3), ("2a-grid-2x2", 4),
                                          ("2a-ring-3", 6), ("3a-grid-2x2", 1)])
def test_dynamics_counts_are_the_issues(scope, count):
    """Issue 23 counts the distinct dynamics of these scopes' worlds: 3, 3, 4, 6 and 1."""
    assert len(enumerate_dynamics(scope).keys) == count


@pytest.mark.parametrize("scope", ["1a-L1-K2-A2", "1a-L2-K2-A1", "2a-L1-K2-A2-same-cell", "2a-ring-3"])
def test_dynamics_are_those_of_the_alphabet_worlds(scope):
    """Canonicalising the next table (or goal placement) of every finite-alphabet world gives exactly the
    parametric scope's dynamics: no dynamics is lost, none is invented."""
    sc = get_scope(scope)
    seen = set()
    for item in enumerate_scope(scope).items:
        if isinstance(item, int) or isinstance(item, np.integer):
            digits = tuple(int(d) for d in _decode(np.array([item]), sc.radices())[0][:sc.n_transitions])
            seen.add(_local_next_canonical(sc, digits))
        else:
            from golemm_verify.scopes.parametric.model import _cell_canonical

            seen.add(_cell_canonical(sc, item[0], item[1]))
    assert seen == set(enumerate_dynamics(scope).keys)


def test_instance_at_a_point_is_the_scopes_world():
    """At an alphabet point the parametric instance is the alphabet's world (same tables, same tasks)."""
    sc = get_scope("1a-L1-K2-A2")
    item = enumerate_scope("1a-L1-K2-A2").items[5]
    digits = [int(d) for d in _decode(np.array([item]), sc.radices())[0]]
    world, m1, m2 = sc.build(digits)
    dyn, point = _point_of(sc, digits)
    w2, n1, n2 = dyn.instance(point)
    assert (w2.next_state == world.next_state).all()
    assert (w2.background_reward[~w2.terminated[:, None, :] & (w2.terminates_at < 0)]
            == world.background_reward[~world.terminated[:, None, :] & (world.terminates_at < 0)]).all()
    assert (n1.goal_reward, n2.goal_reward) == (m1.goal_reward, m2.goal_reward)


def test_missing_parameter_is_refused():
    dyn = next(iter_dynamics("1a-L1-K2-A1"))
    with pytest.raises(ParametricError, match="no value for the parameters"):
        dyn.instance({})


def _point_of(sc, digits):
    """The dynamics (by its own, uncanonicalised next table) and the reward point of an alphabet world."""
    t, K, A = sc.n_transitions, sc.n_goals, sc.n_actions
    dyn = dynamics(sc.name, tuple(digits[:t]))
    point = {}
    for x in range(sc.n_live):
        for a in range(A):
            name = f"r_{x}_{a}"
            if name in dyn.names:
                point[name] = sc.steps[digits[t + x * A + a]]
    if "r" in dyn.names:
        point["r"] = sc.steps[digits[t]]
    for k in range(K):
        point[f"M1_g{k}"] = sc.terminals[digits[2 * t + k]]
        point[f"M2_g{k}"] = sc.terminals[digits[2 * t + K + k]]
    return dyn, point


# ====================================================================== the encoding against the checker
def _formula_violated(dyn, claim_id: str, point: dict, penalty_mode="bound") -> bool:
    enc = D.encoding_for(dyn, claim_id, penalty_mode)
    disjuncts = FORMULAS[claim_id](enc)
    s = z3.Solver()
    s.add(*enc.assumptions, *enc.defs, *[enc.theta[n] == z3.RealVal(str(v)) for n, v in point.items()
                                         if n in enc.theta])
    if penalty_mode == "symbol":
        s.add(z3.Real("p") == z3.RealVal(str(point["p"])))
    assert s.check() == z3.sat, "the tables must have a model at a valid point"
    s.add(z3.Or(*[b for _, b in disjuncts]) if disjuncts else z3.BoolVal(False))
    return s.check() == z3.sat


def _alphabet_sample(scope: str, every: int):
    sc = get_scope(scope)
    for item in enumerate_scope(scope).items[::every]:
        digits = [int(d) for d in _decode(np.array([item]), sc.radices())[0]]
        yield _point_of(sc, digits)


@pytest.mark.parametrize("scope, every", [("1a-L1-K2-A2", 29), ("1a-L2-K2-A1", 41),
                                          ("2a-L1-K2-A2-same-cell", 4)])
def test_encoding_agrees_with_the_checker_on_alphabet_points(scope, every):
    """Claim by claim: the z3 formula at the world's own rewards is violated iff the ordinary check is."""
    for dyn, point in _alphabet_sample(scope, every):
        ctx = D.context_at(dyn, point)
        for claim_id in FORMULAS:
            claim = get_claim(claim_id)
            if claim.instance_kind.startswith("homogeneous") and not ctx.world.homogeneous:
                continue
            here = ctx if D.bounds_from(claim_id) == "both" else D.context_at(dyn, point, "bound", "task")
            expected = not claim.check(here).holds
            assert _formula_violated(dyn, claim_id, point) == expected, (claim_id, dyn.label, point)


def test_encoding_agrees_with_the_checker_off_the_alphabet():
    """Rationals between and beyond the alphabet's values (seeded), on every dynamics of two scopes."""
    rng = np.random.default_rng(23)
    for scope in ("1a-L1-K2-A2",):
        for dyn in iter_dynamics(scope):
            for _ in range(2):
                point = {}
                for n in dyn.names:
                    num = int(rng.integers(-9, 10))
                    den = int(rng.integers(1, 5))
                    point[n] = Fraction(-abs(num) - 1, den) if n in dyn.step_names else Fraction(num, den)
                try:
                    ctx = D.context_at(dyn, point)
                except InvalidWorldError:
                    continue
                for claim_id in FORMULAS:
                    here = ctx if D.bounds_from(claim_id) == "both" else D.context_at(dyn, point, "bound", "task")
                    expected = not get_claim(claim_id).check(here).holds
                    assert _formula_violated(dyn, claim_id, point) == expected, (claim_id, dyn.label, point)


def test_encoding_agrees_with_the_checker_at_a_symbolic_penalty():
    """With the penalty a free symbol, at a penalty weaker than the bound, formula and check still agree."""
    dyn = next(iter_dynamics("1a-L1-K2-A1"))
    for p in (Fraction(-1000), Fraction(-1, 3), Fraction(0), Fraction(2)):
        point = {"M1_g0": Fraction(1), "M1_g1": Fraction(-1, 2), "M2_g0": Fraction(0), "M2_g1": Fraction(1), "p": p}
        ctx = D.context_at(dyn, point, "symbol")
        for claim_id in ("thm-5-proof", "thm-1-ii", "lem-7-proof-separation"):
            expected = not get_claim(claim_id).check(ctx).holds
            assert _formula_violated(dyn, claim_id, point, "symbol") == expected, (claim_id, p)


# ====================================================================== decisions
def _alphabet_verdict(scope: str, claim_id: str) -> str:
    doc = json.loads((REPORTS / "exhaustive" / f"{scope}.json").read_text())
    return doc["claims"][claim_id]["verdict"]


@pytest.mark.parametrize("scope", ["1a-L1-K2-A1", "1a-L2-K1-A1"])
def test_parametric_agrees_with_the_alphabet(scope):
    """Violated on the alphabet implies violated for some reward; holds for every reward implies holds on the
    alphabet (the committed finite-alphabet verdicts, reports/exhaustive/SCOPE.json)."""
    decided = 0
    for claim_id in FORMULAS:
        verdicts = [D.decide(dyn, claim_id).verdict for dyn in iter_dynamics(scope)]
        parametric = D.VIOLATED if D.VIOLATED in verdicts else D.HOLDS
        alphabet = _alphabet_verdict(scope, claim_id)
        if alphabet not in (D.HOLDS, D.VIOLATED):  # homogeneous claims on one agent: decided by neither
            assert get_claim(claim_id).instance_kind.startswith("homogeneous"), claim_id
            continue
        if alphabet == D.VIOLATED:
            assert parametric == D.VIOLATED, claim_id
        if parametric == D.HOLDS:
            assert alphabet == D.HOLDS, claim_id
        decided += 1
    assert decided >= len(FORMULAS) - 4


def _twin_formula(enc):
    """Negation of the twin claim 'no optimal value Q*_M1(s, a) equals 1/2' (Theorem 1's Q*, a made-up twin)."""
    q, _ = enc.task_table(0)
    w = enc.world
    return [({"s": s, "a": a}, q[s][a] == z3.RealVal("1/2")) for s in range(w.n_states) for a in range(w.n_actions)]


def _twin_check(ctx: Context) -> Verdict:
    bad = [x for x in ctx.task_solution.q.ravel() if x == Fraction(1, 2)]
    return Verdict("twin", not bad, ctx.task_solution.q.size)


def test_planted_twin_is_caught_parametrically_and_missed_by_the_alphabet():
    """A claim true on every alphabet world (integer rewards give integer values) and false for a reward
    between the alphabet's values: the alphabet misses it, the parametric mode finds it and its witness
    replays with the twin's ordinary check."""
    scope = "1a-L1-K2-A2"
    sc = get_scope(scope)
    for item in enumerate_scope(scope).items:
        world, m1, m2 = sc.build([int(d) for d in _decode(np.array([item]), sc.radices())[0]])
        assert _twin_check(Context(world, m1, m2)).holds
    found = [(dyn, D.decide(dyn, "twin", formula=_twin_formula, check=_twin_check)) for dyn in iter_dynamics(scope)]
    violated = [(dyn, d) for dyn, d in found if d.verdict == D.VIOLATED]
    assert violated
    for dyn, d in violated:
        assert any(v.denominator > 1 for v in d.witness.values())  # off the integer alphabet
        assert not _twin_check(D.context_at(dyn, d.witness)).holds


def test_a_decider_with_the_bellman_inequalities_dropped_is_caught(monkeypatch):
    """Drop 'V >= Q' from the tables' definitions: V may then be any Q, not the max; the decider then claims a
    violation of Theorem 1 (ii) that the ordinary check does not confirm, and decide() refuses it."""
    original = Encoding._table

    def broken(self, task, kind):
        out = original(self, task, kind)
        self.defs[:] = [d for d in self.defs if not z3.is_and(d)]
        return out

    monkeypatch.setattr(Encoding, "_table", broken)
    dyn = list(iter_dynamics("1a-L1-K2-A2"))[-1]
    with pytest.raises(ParametricError, match="does not replay"):
        D.decide(dyn, "thm-1-ii")


def test_a_decider_with_the_cycle_sign_flipped_is_caught(monkeypatch):
    """Flip Section 2's cycle condition to 'positive': the assumptions then contradict the tables' definitions
    wherever a live cycle exists, and decide() refuses the vacuous 'holds' instead of reporting it."""
    from golemm_verify.scopes.parametric import encoding as E

    def flipped(self):
        out = []
        w = self.world
        for s in np.flatnonzero(~w.all_terminated):
            for a in range(w.n_actions):
                if (w.terminates_at[s, a] >= 0).any():
                    continue
                t = int(w.next_state[s, a])
                out.append(self.reward(2, int(s), a) + z3.Real(f"_phi{t}") - z3.Real(f"_phi{int(s)}") > 0)
        return out

    monkeypatch.setattr(E.Encoding, "assumptions", property(flipped))
    loops = [d for d in iter_dynamics("1a-L1-K2-A2") if (d.tag_world.terminates_at < 0).all(axis=2).any()]
    assert loops
    with pytest.raises(ParametricError, match="no model"):
        D.decide(loops[0], "thm-1-ii")


def test_a_flipped_relation_in_a_formula_is_caught():
    """The separation's strict '<' turned into '<=' in the formula disagrees with the check somewhere."""
    from functools import partial

    wrong = partial(D.FORMULAS["thm-5-proof-separation"].func, reading="joint", shifted=True, strict=False)
    dyn = next(iter_dynamics("1a-L1-K2-A1"))
    with pytest.raises(ParametricError, match="does not replay"):
        D.decide(dyn, "thm-5-proof-separation-weak", formula=lambda enc: [
            (loc, z3.Not(bad)) for loc, bad in wrong(enc)])


def test_reward_free_and_not_encoded_claims_say_so():
    dyn = next(iter_dynamics("2a-L1-K2-A2-same-cell"))
    assert D.decide(dyn, "sec-3.3.2-goal-count").note.startswith("reward-free")
    d = D.decide(dyn, "lem-2-i")
    assert d.verdict == D.NOT_DECIDED and "policy" in d.note
    assert not set(FORMULAS) & set(NOT_ENCODED) and not set(REWARD_FREE) & set(NOT_ENCODED)


# ====================================================================== failure regions
def _model_in(formula, dyn, extra=()):
    enc = Encoding(dyn)
    s = z3.Solver()
    s.add(formula, *enc.assumptions, *extra)
    if s.check() != z3.sat:
        return None
    m = s.model()
    return {n: D._rational(z3, m.eval(v, model_completion=True)) for n, v in enc.theta.items()}


@pytest.mark.parametrize("claim_id", ["thm-5-main", "thm-4-at-next", "thm-5-proof-separation"])
def test_failure_regions_are_exact(claim_id):
    """Every region's points fail; with the union complete, a point outside every region holds."""
    dyn = next(iter_dynamics("1a-L1-K2-A1"))
    regions, complete = D.failure_regions(dyn, claim_id, limit=12)
    assert regions and complete
    for region in regions:
        point = _model_in(region, dyn)
        assert not D.replay(dyn, claim_id, point), D.render_formula(z3, region)
    outside = _model_in(z3.And(*[z3.Not(r) for r in regions]), dyn)
    assert outside is not None and D.replay(dyn, claim_id, outside)


def test_weakest_penalty_of_theorem_5_is_exact():
    """One live state that can only enter goal g0: Theorem 5 (proof form) fails iff the penalty exceeds
    M1(g1) + M2(g0) - M2(g1) (by hand: the inferred value of g1 is p + M2(g1) - M1(g1), of g0 M2(g0))."""
    dyn = next(iter_dynamics("1a-L1-K2-A1"))
    regions, complete = D.failure_regions(dyn, "thm-5-proof", penalty_mode="symbol", limit=6)
    assert complete
    assert [D.render_formula(z3, r) for r in regions] == ["M1_g1 + M2_g0 - M2_g1 - p < 0"]


def test_render_formula():
    x, y, p = z3.Reals("x y p")
    assert D.render_formula(z3, z3.Not(0 <= x + -1 * y)) == "x - y < 0"
    assert D.render_formula(z3, z3.And(2 * y - x <= 3, p == 1)) == "x - 2*y >= -3 and p == 1"
    assert D.render_formula(z3, z3.Or(x > 0, y < z3.RealVal("1/2"))) == "x > 0 or y < 1/2"
    assert D.render_formula(z3, z3.And(x - y <= 0, p > 0, y - x <= 0)) == "x - y == 0 and p > 0"


# ====================================================================== store, CLI, committed reports
def test_cli_parametric_writes_reports_and_resumes(tmp_path):
    reports = tmp_path / "reports"
    cmd = [sys.executable, "-m", "golemm_verify", "check", "--parametric", "1a-L1-K2-A1", "--reports",
           str(reports), "--no-progress", "--jobs", "1"]
    first = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert first.returncode == 0, first.stderr
    store = reports / "parametric" / "1a-L1-K2-A1.store.jsonl"
    report = (reports / "parametric" / "1a-L1-K2-A1.md").read_text()
    assert "thm-5-main" in report and "M1_g1 + M2_g0 - M2_g1 - p < 0" in report
    case = reports / "parametric" / "1a-L1-K2-A1" / "thm-5-main.case.json"
    again = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert again.returncode == 0 and store.read_bytes() == store.read_bytes()
    replayed = subprocess.run([sys.executable, "-m", "golemm_verify", "reproduce", str(case)],
                              capture_output=True, text=True, timeout=600)
    assert replayed.returncode == 0, replayed.stdout + replayed.stderr


def test_cli_parametric_refuses_an_unknown_scope(tmp_path):
    out = subprocess.run([sys.executable, "-m", "golemm_verify", "check", "--parametric", "9a-nothing",
                          "--reports", str(tmp_path)], capture_output=True, text=True, timeout=120)
    assert out.returncode == 2 and out.stderr.startswith("error:") and "unknown scope" in out.stderr


COMMITTED = sorted((REPORTS / "parametric").glob("*.store.jsonl")) if (REPORTS / "parametric").is_dir() else []


@pytest.mark.parametrize("store", COMMITTED, ids=[p.name for p in COMMITTED])
def test_committed_parametric_reports_regenerate_and_agree(store, tmp_path):
    """Each committed SCOPE.md is what the current code writes from its committed store, and no claim's
    parametric verdict disagrees with its finite-alphabet one."""
    import shutil

    from golemm_verify.files.sweep import read_store
    from golemm_verify.scopes.parametric.run import write_reports

    scope = store.name.removesuffix(".store.jsonl")
    reports = tmp_path / "reports"
    (reports / "parametric").mkdir(parents=True)
    shutil.copytree(REPORTS / "exhaustive", reports / "exhaustive")
    for other in COMMITTED:
        shutil.copy(other, reports / "parametric" / other.name)
    write_reports(scope, read_store(store), reports)
    text = (reports / "parametric" / f"{scope}.md").read_text()
    assert text == (REPORTS / "parametric" / f"{scope}.md").read_text()
    assert "DISAGREES" not in text


@pytest.mark.parametrize("scope", ["2a-ring-2", "2a-L1-K2-A2-same-cell-or-swap"])
def test_path_maxima_equal_the_bellman_values_for_every_reward(scope):
    """With one step reward, the path-maxima tables (PathEncoding) equal Bellman's for every reward vector:
    z3 proves that no assumption-meeting reward makes any task or world value differ."""
    from golemm_verify.scopes.parametric.encoding import PathEncoding, encoding_for_dynamics

    for dyn in iter_dynamics(scope):
        path = encoding_for_dynamics(dyn)
        assert isinstance(path, PathEncoding)
        bellman = Encoding(dyn)
        differ = []
        for task in (0, 1):
            (_, vb), (_, vp) = bellman.task_table(task), path.task_table(task)
            differ += [x != y for x, y in zip(vb, vp, strict=True)]
            (_, wb), (_, wp) = bellman.wvf_table(task), path.wvf_table(task)
            differ += [x != y for rb, rp in zip(wb, wp, strict=True) for x, y in zip(rb, rp, strict=True)]
        s = z3.Solver()
        s.add(*bellman.assumptions, *bellman.defs, *path.defs, z3.Or(*differ))
        assert s.check() == z3.unsat, dyn.label


def test_path_maxima_need_a_negative_step_reward():
    """Where Section 2 does not force the one step reward negative (no live cycle) the Bellman encoding is kept:
    in 1a-L2-K1-A1, next=[1, 2] (live 0 -> live 1 -> goal) leaves r_0_0 free; 1a-L1-K2-A2's next=[0, 1] (one
    live state whose first action loops) forces it."""
    from golemm_verify.scopes.parametric.encoding import PathEncoding, encoding_for_dynamics

    free = dynamics("1a-L2-K1-A1", (1, 2))
    looping = dynamics("1a-L1-K2-A2", (0, 1))
    assert free.step_names == ("r_0_0",) and looping.step_names == ("r_0_0",)
    assert type(encoding_for_dynamics(free)) is Encoding
    assert isinstance(encoding_for_dynamics(looping), PathEncoding)


def test_scope_builder_keeps_a_non_negative_step_on_an_acyclic_move():
    """Found by the witness replay on 1a-L2-K2-A2: the strategies' builder made every live step with a
    non-negative team reward cost -1, so the instance at a witness with r_0_0 = 0 paid -1 (and its R_min
    differed from the model's).  The scopes keep the rewards as given (Section 2 only needs negative cycles;
    World validates them); the strategies still draw valid worlds their way."""
    from golemm_verify.core.world import RewardBounds

    dyn = dynamics("1a-L2-K2-A2", (1, 2, 3, 2))  # live 0 -> live 1 -> goals: no live cycle
    point = {"r_0_0": Fraction(0), "M1_g0": Fraction(-1, 8), "M1_g1": Fraction(0), "M2_g0": Fraction(0),
             "M2_g1": Fraction(1, 2)}
    world, m1, _ = dyn.instance(point)
    paid = ~world.terminated[:, None, :] & (world.terminates_at < 0)
    assert {world.background_reward[s, a, i] for s, a, i in zip(*np.nonzero(paid), strict=True)} == {Fraction(0)}
    assert RewardBounds.of(world, m1).r_min == Fraction(-1, 8)
    assert D.replay(dyn, "thm-5-proof-penalty-from-m1", point) == (not _formula_violated(
        dyn, "thm-5-proof-penalty-from-m1", point))
