"""Bounded-exhaustive scopes and ``check --exhaustive`` (issue 16).

The canonical forms are tested against an independent count: orbits of the
relabeling group found by closing each instance under generators (a different
algorithm and a separate, loop-written relabeling), and the worlds refused by
assumption against worlds built directly with ``World.from_tables``.
Larger scopes carry ``@pytest.mark.exhaustive`` (deselected by default; run
``python -m pytest -m exhaustive``).
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import random

import numpy as np
import pytest

from golemm_verify.claims.registry import REGISTRY, get_claim
from golemm_verify.core.errors import InvalidWorldError
from golemm_verify.core.world import World
from golemm_verify.scopes.catalogue import (
    SCOPES,
    ScopeError,
    _decode,
    canonical_codes,
    enumerate_scope,
    get_scope,
)
from golemm_verify.scopes.exhaustive import check_items, run_scope

SMALLEST = "1a-L1-K1-A1"


def _relabel_tuple(scope, digits, sigma, tau, pi):
    """The relabeled encoding, written out from the definition (independent of LocalScope.relabel)."""
    L, A, K = scope.n_live, scope.n_actions, scope.n_goals
    t = L * A
    nxt = {(x, a): digits[x * A + a] for x in range(L) for a in range(A)}
    step = {(x, a): digits[t + x * A + a] for x in range(L) for a in range(A)}
    new_next, new_step = [None] * t, [None] * t
    for (x, a), y in nxt.items():
        image = sigma[y] if y < L else L + pi[y - L]
        new_next[sigma[x] * A + tau[a]] = image
        new_step[sigma[x] * A + tau[a]] = step[x, a]
    m1, m2 = [None] * K, [None] * K
    for k in range(K):
        m1[pi[k]] = digits[2 * t + k]
        m2[pi[k]] = digits[2 * t + K + k]
    return tuple(new_next + new_step + m1 + m2)


def _generators(n):
    """Adjacent transpositions (they generate the symmetric group), as permutation tuples."""
    ident = tuple(range(n))
    out = [ident]
    for i in range(n - 1):
        p = list(ident)
        p[i], p[i + 1] = p[i + 1], p[i]
        out.append(tuple(p))
    return out


def _orbits_by_closure(scope, raw):
    """Number of orbits of ``raw`` (a set of tuples) under the relabelings, by closing under generators."""
    gens = [(s, t, p) for s in _generators(scope.n_live) for t in [tuple(range(scope.n_actions))]
            for p in [tuple(range(scope.n_goals))]]
    gens += [(tuple(range(scope.n_live)), t, tuple(range(scope.n_goals))) for t in _generators(scope.n_actions)]
    gens += [(tuple(range(scope.n_live)), tuple(range(scope.n_actions)), p) for p in _generators(scope.n_goals)]
    seen, orbits = set(), []
    for x in sorted(raw):
        if x in seen:
            continue
        orbit, frontier = {x}, [x]
        while frontier:
            y = frontier.pop()
            for g in gens:
                z = _relabel_tuple(scope, y, *g)
                if z not in orbit:
                    orbit.add(z)
                    frontier.append(z)
        seen |= orbit
        orbits.append(orbit)
    return orbits


def _raw_tuples(scope):
    """Every encoding with the never-paid rewards fixed, written out directly."""
    t = scope.n_transitions
    out = set()
    for nxt in itertools.product(range(scope.n_cells), repeat=t):
        steps = [range(len(scope.steps)) if y < scope.n_live else [0] for y in nxt]
        for st in itertools.product(*steps):
            for tasks in itertools.product(range(len(scope.terminals)), repeat=2 * scope.n_goals):
                out.add(nxt + st + tasks)
    return out


def _valid_directly(scope, digits) -> bool:
    """Build the one-agent world straight from tables (not through strategies._build) and validate it."""
    L, A, K, t = scope.n_live, scope.n_actions, scope.n_goals, scope.n_transitions
    cells = L + K
    next_state = [[digits[x * A + a] for a in range(A)] for x in range(L)] + [[g] * A for g in range(L, cells)]
    reward = [[[scope.steps[digits[t + x * A + a]]] for a in range(A)] for x in range(L)]
    reward += [[[0]] * A for _ in range(K)]
    try:
        World.from_tables(name="direct", local_states=[list(range(cells))], actions=[[str(a) for a in range(A)]],
                          goals=[list(range(L, cells))], joint_states=[[x] for x in range(cells)],
                          next_state=next_state, background_reward=reward)
    except InvalidWorldError:
        return False
    return True


@pytest.mark.parametrize("name", ["1a-L1-K1-A2", "1a-L1-K2-A1", "1a-L2-K1-A1", "1a-L1-K2-A2"])
def test_canonical_count_equals_an_independent_orbit_count(name):
    scope = get_scope(name)
    raw = _raw_tuples(scope)
    e = enumerate_scope(name)
    assert e.after_unpaid == len(raw)
    orbits = _orbits_by_closure(scope, raw)
    assert e.canonical == len(orbits)
    valid = sum(_valid_directly(scope, min(o)) for o in orbits)
    assert e.accepted == valid
    assert e.accepted + sum(e.refused.values()) == e.canonical


def test_raw_count_is_the_product_of_the_choices():
    # 1 agent, L=2, K=2, A=2: 4^4 dynamics x 2^4 step rewards x 3^2 x 3^2 terminal rewards (the 330 k)
    assert get_scope("1a-L2-K2-A2").raw_count == 4**4 * 2**4 * 3**2 * 3**2 == 331_776


@pytest.mark.parametrize("name", ["1a-L1-K2-A2", "1a-L2-K1-A2", "1a-L2-K2-A1"])
def test_canonical_form_is_invariant_under_random_relabelings(name):
    scope = get_scope(name)
    rng = random.Random(7)
    radices = scope.radices()
    codes = np.array([rng.randrange(scope.raw_count) for _ in range(200)], dtype=np.int64)
    digits = _decode(codes, radices)
    digits = digits[scope.unpaid_fixed(digits)]
    base = canonical_codes(scope, digits)
    for _ in range(5):
        sigma = tuple(rng.sample(range(scope.n_live), scope.n_live))
        tau = tuple(rng.sample(range(scope.n_actions), scope.n_actions))
        pi = tuple(rng.sample(range(scope.n_goals), scope.n_goals))
        moved = np.array([_relabel_tuple(scope, tuple(row), sigma, tau, pi) for row in digits.tolist()])
        assert (canonical_codes(scope, moved) == base).all()


@pytest.mark.parametrize("name", ["2a-ring-2", "2a-grid-3x1"])
def test_cell_scope_canonical_form_is_invariant(name):
    scope = get_scope(name)
    rng = random.Random(3)
    items = list(scope.raw())
    for item in rng.sample(items, 40):
        base = scope.canonical(item)
        board, goals, t1, t2 = item
        for cell_map, perm in scope.relabelings(board):
            moved = (board, tuple(tuple(sorted(cell_map[c] for c in goals[perm[i]])) for i in range(len(goals))),
                     tuple(sorted((cell_map[c], v) for c, v in t1)), tuple(sorted((cell_map[c], v) for c, v in t2)))
            assert scope.canonical(moved) == base


def test_cell_scope_relabelings_are_isomorphisms():
    """A board symmetry applied to a world gives a world with the same sorted optimal values."""
    from golemm_verify.core.solve import solve_task

    scope = get_scope("2a-ring-3")
    item = ("ring-3", ((0,), (1, 2)), ((0, 1), (1, 0), (2, 1)), ((0, 0), (1, 1), (2, 0)))
    values = []
    for cell_map, perm in scope.relabelings("ring-3"):
        board, goals, t1, t2 = item
        moved = (board, tuple(tuple(sorted(cell_map[c] for c in goals[perm[i]])) for i in range(2)),
                 tuple(sorted((cell_map[c], v) for c, v in t1)), tuple(sorted((cell_map[c], v) for c, v in t2)))
        world, m1, _ = scope.build(moved)
        values.append(sorted(solve_task(world, m1).v.tolist()))
    assert all(v == values[0] for v in values)


def test_unknown_scopes_are_refused():
    for bad in ("1a-L1-K1", "4a-ring-2", "1a-L1-K1-A1-same-cell", "2a-L1-K2-A2-teleport", "1a-L9-K1-A1", 3):
        with pytest.raises(ScopeError):
            get_scope(bad)
    for name in SCOPES:
        assert get_scope(name).name == name


# ---------------------------------------------------------------------- the verdicts
def _smallest_run():
    return check_items(SMALLEST, 0, enumerate_scope(SMALLEST).accepted, [c.id for c in REGISTRY])


def test_smallest_scope_decides_claims_as_recorded():
    """Every claim recorded as holding holds on every world of the smallest scope; the 1-agent, 2-state
    counterexamples of the random search are found there too."""
    tallies = _smallest_run()
    for claim in REGISTRY:
        t = tallies[claim.id]["bound"]
        assert t["error"] is None, (claim.id, t["error"])
        if claim.expected == "holds":
            assert t["violations"] == 0, claim.id
    from pathlib import Path

    from golemm_verify.files.world_file import load_world

    reports = Path(__file__).resolve().parent.parent / "reports"
    for claim in REGISTRY:
        path = reports / f"{claim.id}.world.json"
        if claim.expected != "violated" or not path.is_file():
            continue
        world, tasks = load_world(path)
        values = {r for t in tasks for row in t.goal_reward for r in row}
        steps = set(np.unique(world.background_reward_float[~world.terminated[:, None, :].repeat(
            world.n_actions, 1)]).tolist())
        if world.n_agents == 1 and world.n_states == 2 and world.n_actions == 1 and values <= {-1, 0, 1} \
                and steps <= {-1.0, -2.0}:
            assert tallies[claim.id]["bound"]["violations"] > 0, claim.id


@pytest.mark.exhaustive
def test_planted_twins_fail_in_the_smallest_scopes():
    """Every claim's planted-bug twin is rejected on some world of the smallest scopes that can express it
    (scopes tried smallest first; each claim only until its twin is rejected)."""
    general = [c.id for c in REGISTRY if not c.instance_kind.startswith("homogeneous")]
    homogeneous = [c.id for c in REGISTRY if c.instance_kind.startswith("homogeneous")]
    left = set(general) | set(homogeneous)
    for scope, ids in (("1a-L1-K1-A1", general), ("1a-L1-K2-A1", general), ("1a-L1-K1-A2", general),
                       ("1a-L2-K1-A1", general), ("1a-L1-K2-A2", general), ("2a-L1-K2-A2-same-cell", homogeneous)):
        ids = [c for c in ids if c in left]
        tallies = check_items(scope, 0, enumerate_scope(scope).accepted, ids, plant=True)
        left -= {c for c in ids if tallies[c]["bound"]["violations"]}
    assert not left, f"planted twins accepted on every world of the smallest scopes: {sorted(left)}"


def test_a_planted_bug_in_a_holding_claim_is_reported_as_a_counterexample(tmp_path, monkeypatch):
    """The runner turns a failing check into 'violated' with its first index (the check can fail)."""
    from golemm_verify.claims import registry

    claim = get_claim("thm-1-i")
    broken = dataclasses.replace(claim, check=lambda ctx: claim.check(claim.plant_bug(ctx)))
    monkeypatch.setitem(registry._BY_ID, "thm-1-i", broken)
    run = run_scope(SMALLEST, tmp_path / "store.jsonl", claim_ids=["thm-1-i"])
    (outcome,) = run.outcomes
    assert outcome.verdict == "violated" and outcome.disagrees
    assert outcome.tallies["bound"]["first"]["item"] == 0


# ---------------------------------------------------------------------- the command line
def test_check_exhaustive_writes_reports_and_resumes(tmp_path, capsys, monkeypatch):
    from golemm_verify.cli import main
    from golemm_verify.scopes import exhaustive

    args = ["check", "--exhaustive", SMALLEST, "--reports", str(tmp_path), "--jobs", "1", "--no-progress"]
    assert main(args) == 0
    report = (tmp_path / "exhaustive" / f"{SMALLEST}.md").read_text()
    assert "holds on all 9 worlds" in report
    record = json.loads((tmp_path / "exhaustive" / f"{SMALLEST}.json").read_text())
    assert record["worlds"] == 9 and record["claims"]["thm-5-main"]["verdict"] == "violated"
    case = tmp_path / "exhaustive" / SMALLEST / "thm-5-main.case.json"
    capsys.readouterr()
    assert main(["reproduce", str(case)]) == 0
    assert "thm-5-main: violated" in capsys.readouterr().out
    before = {p: p.read_bytes() for p in (tmp_path / "exhaustive").rglob("*") if p.is_file()}
    def no_rerun(job):
        raise AssertionError(f"{job.id} was run again")

    monkeypatch.setattr(exhaustive, "run_job", no_rerun)
    assert main(args) == 0  # resumed: every chunk is read back from the store, nothing is re-run or rewritten
    after = {p: p.read_bytes() for p in (tmp_path / "exhaustive").rglob("*") if p.is_file()}
    assert before == after


@pytest.mark.parametrize("args, message", [
    (("check", "--exhaustive", "1a-L0-K1-A1"), "unknown scope"),
    (("check", "--exhaustive", SMALLEST, "thm-5-main"), "give no claim ids"),
    (("check", "--store", "x.jsonl"), "belong to an --exhaustive run"),
    (("scopes", "nope"), "unknown scope"),
])
def test_bad_exhaustive_arguments_fail_with_one_error_line(tmp_path, capsys, args, message):
    from golemm_verify.cli import main

    extra = ["--reports", str(tmp_path)] if args[0] == "check" else []
    assert main([*args, *extra]) == 2
    err = capsys.readouterr().err
    assert err.strip().startswith("error:") and message in err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "exhaustive").exists()


@pytest.mark.exhaustive
@pytest.mark.parametrize("name", ["1a-L1-K2-A1", "1a-L1-K1-A2", "2a-L1-K2-A2-same-cell", "2a-ring-2"])
def test_claims_recorded_as_holding_hold_on_small_scopes(name):
    tallies = check_items(name, 0, enumerate_scope(name).accepted, [c.id for c in REGISTRY])
    for claim in REGISTRY:
        t = tallies[claim.id]["bound"]
        assert t["error"] is None
        if claim.expected == "holds":
            assert t["violations"] == 0, claim.id


def _one_agent_code(world, tasks, scope):
    """The encoding of a one-agent world in ``scope`` (live states, then goals, in index order), or None."""
    from fractions import Fraction

    goals = list(world.goals[0])
    live = [x for x in range(len(world.local_states[0])) if x not in goals]
    if (len(live), len(goals), world.n_actions) != (scope.n_live, scope.n_goals, scope.n_actions):
        return None
    cell = {x: k for k, x in enumerate(live + goals)}
    state = {int(world.joint_states[s, 0]): s for s in range(world.n_states)}
    nxt, step = [], []
    for x in live:
        for a in range(world.n_actions):
            y = int(world.joint_states[world.next_state[state[x], a], 0])
            nxt.append(cell[y])
            r = Fraction(world.background_reward[state[x], a, 0])
            step.append(0 if y in goals else (scope.steps.index(r) if r in scope.steps else None))
    terminal = [scope.terminals.index(r) if r in scope.terminals else None
                for t in tasks for r in t.goal_reward[0]]
    digits = nxt + step + terminal
    return None if None in digits else digits


def test_every_one_agent_counterexample_of_the_random_search_is_a_world_of_its_scope():
    """Completeness of the enumeration: the Hypothesis counterexample (reports/<claim>.world.json) is, up to
    relabeling, one of the canonical worlds of the scope of its size, and the claim fails on that world."""
    from pathlib import Path

    from golemm_verify.claims.base import Context
    from golemm_verify.files.world_file import load_world
    from golemm_verify.scopes.catalogue import _encode, build_item

    reports = Path(__file__).resolve().parent.parent / "reports"
    tried = 0
    for claim in REGISTRY:
        path = reports / f"{claim.id}.world.json"
        case = reports / f"{claim.id}.case.json"
        if claim.expected != "violated" or not path.is_file():
            continue
        doc = json.loads(case.read_text())
        world, tasks = load_world(path)
        if world.n_agents != 1 or "policy" in doc or doc["bounds_from"] != "both" or doc["penalty_override"]:
            continue
        L = world.n_states - len(world.goals[0])
        name = f"1a-L{L}-K{len(world.goals[0])}-A{world.n_actions}"
        scope = get_scope(name)
        digits = _one_agent_code(world, tasks, scope)
        assert digits is not None, claim.id
        code = int(canonical_codes(scope, np.array([digits]))[0])
        items = enumerate_scope(name).items
        assert code in items, (claim.id, name)
        assert int(_encode(np.array([digits]), scope.radices())[0]) >= code
        w, m1, m2 = build_item(name, code)
        assert not claim.check(Context(w, m1, m2)).holds, claim.id
        tried += 1
    assert tried >= 5  # thm-3/4-at-next, sec-3.2-combined, thm-5-main/-appendix, thm-5-proof-separation...


def test_exhaustive_section_of_summary_is_what_a_full_check_writes(tmp_path):
    """check --exhaustive rewrites SUMMARY.md's exhaustive section exactly as render_summary would."""
    from golemm_verify.claims.reports import load_exhaustive_records, render_summary, with_exhaustive_section
    from golemm_verify.claims.runner import ClaimResult, RunSettings

    results = [ClaimResult(c, RunSettings()) for c in REGISTRY]
    run = check_items(SMALLEST, 0, 2, ["thm-5-main"])
    record = {"scope": SMALLEST, "worlds": 9, "claims": {"thm-5-main": {"verdict": "violated", "worlds": 9,
              "counterexample_size": [1, 2, 1]}, "thm-1-i": {"verdict": "holds", "worlds": 9}}}
    assert run["thm-5-main"]["bound"]["violations"] == 1
    records = {SMALLEST: record}
    full = render_summary(results, None, records)
    plain = render_summary(results, None, None)
    assert with_exhaustive_section(plain, records) == full
    assert with_exhaustive_section(full, records) == full
    assert with_exhaustive_section(full, {}) == plain
    assert "| `thm-1-i` | holds on all 9 worlds of scope `1a-L1-K1-A1`" in full
    assert load_exhaustive_records(tmp_path / "absent") == {}


def test_three_agent_scopes_record_progress_every_few_worlds():
    from golemm_verify.scopes.exhaustive import CHUNK, CHUNK_MANY_AGENTS, default_chunk, jobs

    assert default_chunk("3a-ring-3") == CHUNK_MANY_AGENTS < CHUNK == default_chunk("2a-ring-2")
    chunks = jobs("3a-ring-3", ["thm-1-i"], default_chunk("3a-ring-3"))
    sizes = [j.params["stop"] - j.params["start"] for j in chunks]
    assert max(sizes) == CHUNK_MANY_AGENTS and sum(sizes) == 20  # the 20 canonical worlds of `golemm-verify scopes`


def test_weakest_penalty_pass_with_one_goal_per_agent_needs_no_penalty():
    # With K = 1 an agent's only goal is always its assigned one: the penalty of a wrong goal is never paid, so
    # every claim that holds at the bound holds at penalty 0 on every world of 1a-L1-K1-A1.
    from golemm_verify.claims.registry import get_claim
    from golemm_verify.scopes.exhaustive import study_items

    ids = ["thm-1-i", "lem-1", "thm-5-proof", "lem-6"]
    study = study_items(SMALLEST, 0, 9, ids, iterations=2)
    for claim_id in ids:
        t = study[claim_id]
        assert t["error"] is None and t["worlds"] == 9, (claim_id, t)
        if get_claim(claim_id).expected == "holds":
            assert t["bound_fails"] == 0 and t["holds_at_zero"] == 9 and t["strongest"]["ratio"] == "0", t


def test_weakest_penalty_records_merge_to_the_world_needing_the_strongest_penalty():
    from golemm_verify.scopes.exhaustive import merge_studies

    def chunk(item, ratio, worlds=2):
        return {"c": {"worlds": worlds, "bound_fails": 1, "holds_at_zero": 0, "error": None,
                      "strongest": {"item": item, "ratio": ratio, "bound": "-4", "holds_at": "-1", "fails_at": "0"}}}

    merged = merge_studies([chunk(7, "1/4"), chunk(3, "1/2"), chunk(1, "1/4"), chunk(9, "1/2")])["c"]
    assert (merged["worlds"], merged["bound_fails"]) == (8, 4)
    assert merged["strongest"]["ratio"] == "1/2" and merged["strongest"]["item"] == 3  # ties: least index


def test_weakest_penalty_summary_keeps_the_strongest_world_over_every_scope():
    from golemm_verify.scopes.exhaustive import studies_by_claim

    def tally(item, ratio, worlds, bound_fails=0, zero=0):
        strongest = None if ratio is None else {"item": item, "ratio": ratio, "bound": "-4",
                                                "holds_at": "-1", "fails_at": "0"}
        return {"worlds": worlds, "bound_fails": bound_fails, "holds_at_zero": zero, "error": None,
                "strongest": strongest}

    studies = {"big": {"covered": 50, "study": {"c": tally(4, "1/2", 50, 3, 10)}},
               "small": {"covered": 9, "study": {"c": tally(2, "1/2", 9, 0, 4)}},
               "mid": {"covered": 20, "study": {"c": tally(7, "3/4", 20, 1, 0), "d": tally(0, None, 0)}}}
    by_claim = studies_by_claim(studies)
    c = by_claim["c"]
    assert (c["scopes"], c["worlds"], c["bound_fails"], c["holds_at_zero"]) == (3, 79, 4, 14)
    assert (c["strongest"]["ratio"], c["strongest"]["scope"], c["strongest"]["item"]) == ("3/4", "mid", 7)
    studies["mid"]["study"]["c"] = tally(7, "1/4", 20)
    tie = studies_by_claim(studies)["c"]["strongest"]  # 1/2 in two scopes: the smaller scope's world
    assert (tie["ratio"], tie["scope"], tie["item"]) == ("1/2", "small", 2)
    assert by_claim["d"]["scopes"] == 0 and by_claim["d"]["strongest"] is None


def test_weakest_penalty_summary_reads_the_stores_and_marks_an_unfinished_pass(tmp_path):
    from golemm_verify.scopes.exhaustive import (
        STUDY_STORE_SUFFIX,
        load_studies,
        render_study_summary,
        run_penalty_study,
    )

    run_penalty_study(SMALLEST, tmp_path / (SMALLEST + STUDY_STORE_SUFFIX), claim_ids=["thm-1-i"], chunk=4,
                      iterations=2)
    studies = load_studies(tmp_path)
    assert list(studies) == [SMALLEST] and studies[SMALLEST]["covered"] == 9  # chunks 0-4, 4-8, 8-9
    assert studies[SMALLEST]["study"]["thm-1-i"]["worlds"] == 9
    done = render_study_summary(studies, {SMALLEST: 9})
    assert f"| `{SMALLEST}` | 9 | 9 | yes |" in done
    assert "| `thm-1-i` | 1 | 9 | 0 | 9 | 0 (`" in done  # K = 1: penalty 0 suffices on all 9 worlds
    assert f"| `{SMALLEST}` | 9 | 10 | **no** |" in render_study_summary(studies, {SMALLEST: 10})
    assert load_studies(tmp_path / "absent") == {}


def test_definition_1s_bound_is_tight_for_theorem_5s_proof_on_a_one_agent_world():
    # World 1 of 1a-L1-K2-A1: one live state whose only action reaches goal 1 at reward -1; goal 2 is
    # unreachable. M1 pays (-1, -1) at goals (1, 2), M2 pays (-1, 0). Definition 1's bound: R_min = -1,
    # R_max = 0, D = 1, so n((R_min - R_max) D + R_min) = -2. Theorem 5's proof compares Q*_M2(s, a) = -2 with
    # the max over G of Q-bar*_M1 + (R_hat_M2 - R_hat_M1) 1[s not in G]: goal 1 gives -2, goal 2 (reached
    # goal 1 instead: the penalty p) gives -1 + p + 1 = p. So the step holds iff p <= -2: exactly the bound,
    # and the 8-step bisection from the bound towards 0 fails first at -2 + 2/256 = -255/128.
    from golemm_verify.scopes.exhaustive import study_items

    study = study_items("1a-L1-K2-A1", 1, 2, ["thm-5-proof"], iterations=8)["thm-5-proof"]
    assert study["worlds"] == 1 and study["bound_fails"] == 0 and study["holds_at_zero"] == 0
    s = study["strongest"]
    assert (s["bound"], s["holds_at"], s["fails_at"], s["ratio"]) == ("-2", "-2", "-255/128", "1")


def test_the_committed_weakest_penalty_summary_regenerates_from_its_stores():
    from pathlib import Path

    from golemm_verify.claims.reports import load_exhaustive_records
    from golemm_verify.scopes.exhaustive import load_studies, render_study_summary

    directory = Path(__file__).resolve().parent.parent / "reports" / "exhaustive"
    committed = directory / "WEAKEST-PENALTY.md"
    checked = {scope: record["worlds"] for scope, record in load_exhaustive_records(directory).items()}
    assert render_study_summary(load_studies(directory), checked) == committed.read_text(encoding="utf-8")


def test_weakest_penalty_reports_name_a_crashed_claim_and_where():
    from golemm_verify.scopes.exhaustive import render_study, render_study_summary

    crashed = {"worlds": 3, "bound_fails": 0, "holds_at_zero": 3, "strongest": None,
               "error": {"item": 7, "message": "ValueError: boom"}}
    assert "| `c` | 3 | 0 | 3 | - | - **error** at world 7: ValueError: boom |" in render_study("s", {"c": crashed})
    summary = render_study_summary({"s": {"covered": 9, "study": {"c": crashed}}}, {"s": 9})
    assert "| `c` | 1 | 3 | 0 | 3 | - | - **error** in `s` at world 7: ValueError: boom |" in summary
