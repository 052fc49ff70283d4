"""Bounded-exhaustive checking: every claim of the registry on every canonical world of a scope (issue 16).

The canonical instances of a scope (:mod:`golemm_verify.scopes.catalogue`) are cut
into chunks; each chunk is one :class:`~golemm_verify.files.sweep.Job` of a
resumable sweep (:func:`~golemm_verify.files.sweep.run_sweep`), so a run is
resumable, runs in worker processes or on a dask cluster, and its store keeps
every finished chunk.  A chunk's record holds, per claim and penalty setting,
how many instances were checked, on how many the claim's assumptions applied,
how many violated it and the first violation in canonical order; the report
rebuilds that first counterexample from its index and re-checks it.

Penalty settings (Definition 1): ``bound`` is the penalty the claims assume
(Definition 1's bound, the Context default) and decides the verdict;
``r-min`` (penalty ``R_min``, below the bound) shows where the bound is
needed and never changes a verdict.

Policies (instance kinds ``policy`` and ``homogeneous-policy``): every claim is
checked with the policies its check uses by itself (greedy ``pi-bar*`` and a
skewed proper policy), and additionally with every deterministic joint world
policy (joint action per live joint state and joint goal; entries at
all-terminated states, where every action is the same, fixed to 0) when there
are at most :data:`MAX_POLICIES` of them (at the ``bound`` penalty only); with more, Theorem 7's
any-policy claim is checked with every policy that differs from the greedy ``pi-bar*`` in one entry
(:func:`deviations`) and the Lemma 2-4 claims with their own policies only.  A world's policies are
checked until the first one that violates the claim (the world is then a counterexample).
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from functools import cache
from pathlib import Path

import numpy as np

from ..claims.base import HOLDS, VIOLATED, Claim, Context, Verdict
from ..claims.registry import REGISTRY, get_claim
from .catalogue import build_item, enumerate_scope

PENALTIES = ("bound", "r-min")
#: Every deterministic policy is enumerated when there are at most this many.
MAX_POLICIES = 16
#: Canonical instances per sweep job.
CHUNK = 40
#: Canonical instances per sweep job in scopes of three or more agents (about a CPU-minute per world on the
#: development machine), so that a run records its progress every few minutes.
CHUNK_MANY_AGENTS = 2
#: Factor applied to M2's terminal rewards for the ``different-ranges`` instance kind (as the strategy's largest).
WIDE_FACTOR = 1000
#: Version of what a chunk record means (policies, penalties, kinds); part of the store's sweep params, so
#: that a store written under other rules is refused rather than resumed.
METHOD = 2
#: Pieces of a Context that do not depend on the policy: shared by the policy variants of one instance.
_SHARED = ("bounds", "d_and_reading", "task_solution", "other_task_solution", "wvf", "other_wvf", "background_wvf")


# ====================================================================== instances of one canonical world
def policies(world) -> Iterator[np.ndarray]:
    """Every deterministic joint world policy ``pi[s, g]`` (entries at all-terminated states 0), or none.

    Yields nothing when there are more than :data:`MAX_POLICIES` of them.
    """
    live = np.flatnonzero(~world.all_terminated)
    entries = len(live) * world.n_joint_goals
    if world.n_actions ** entries > MAX_POLICIES:
        return
    for choice in itertools.product(range(world.n_actions), repeat=entries):
        table = np.zeros((world.n_states, world.n_joint_goals), dtype=np.int64)
        table[live] = np.array(choice, dtype=np.int64).reshape(len(live), world.n_joint_goals)
        yield table


def deviations(ctx: Context) -> Iterator[np.ndarray]:
    """The greedy optimal policy ``pi-bar*`` changed at one live (joint state, joint goal) entry, every way."""
    from ..claims.lemmas import greedy_wvf_policy

    world = ctx.world
    greedy = greedy_wvf_policy(ctx.wvf)
    for s in np.flatnonzero(~world.all_terminated).tolist():
        for g in range(world.n_joint_goals):
            for a in range(world.n_actions):
                if a != greedy[s, g]:
                    table = greedy.copy()
                    table[s, g] = a
                    yield table


def policy_tables(claim: Claim, ctx: Context) -> Iterator[np.ndarray]:
    """The policies ``claim`` is checked with on ``ctx`` beyond its own (see the module docstring), in
    enumeration order, made one at a time (a three-agent world has over a million deviations, and a world's
    policies are checked only until the first that violates the claim)."""
    if claim.instance_kind not in ("policy", "homogeneous-policy"):
        return iter(())
    if claim.instance_kind == "policy" or next(policies(ctx.world), None) is not None:
        return policies(ctx.world)
    return deviations(ctx)


def policy_table(claim: Claim, ctx: Context, k: int) -> np.ndarray:
    """Policy number ``k`` of :func:`policy_tables`."""
    return next(itertools.islice(policy_tables(claim, ctx), k, None))


def _serves(claim: Claim, world) -> bool:
    if claim.instance_kind in ("homogeneous", "homogeneous-policy"):
        return world.n_agents >= 2 and world.homogeneous
    return True


def _served_worlds(scope_name: str, start: int, stop: int, claims: Sequence[Claim]):
    """Per canonical world ``start .. stop - 1`` of the scope: its index, the world, M1, M2 and the claims of
    ``claims`` it serves, each with its instance kind ("wide" for different-ranges claims, else "plain")."""
    for offset, item in enumerate(enumerate_scope(scope_name).items[start:stop]):
        world, m1, m2 = build_item(scope_name, item)
        served = [(c, "wide" if c.instance_kind == "different-ranges" else "plain") for c in claims
                  if _serves(c, world)]
        yield start + offset, world, m1, m2, served


_HOMOGENEOUS_PROBE = next(c for c in REGISTRY if c.instance_kind == "homogeneous")


@cache
def _served_counts(scope_name: str) -> dict[str, int]:
    """Worlds of the scope each instance kind is checked on (homogeneous kinds: homogeneous worlds only)."""
    items = enumerate_scope(scope_name).items
    homogeneous = sum(1 for item in items if _serves(_HOMOGENEOUS_PROBE, build_item(scope_name, item)[0]))
    return {"all": len(items), "homogeneous": homogeneous}


def served_worlds(scope_name: str, claim: Claim) -> int:
    """How many worlds of the scope ``claim`` is checked on."""
    kind = "homogeneous" if claim.instance_kind.startswith("homogeneous") else "all"
    return _served_counts(scope_name)[kind]


def _base_context(claim: Claim, world, m1, m2, shared: dict | None = None) -> Context:
    """The context ``claim`` is checked in on one world; ``shared``: the world's memo
    (:meth:`~golemm_verify.claims.base.Context.memo`), one dict for every claim checked on it."""
    shared = {} if shared is None else shared
    if claim.instance_kind == "different-ranges":
        from ..core.world import Task

        wide = Task(tuple(tuple(r * WIDE_FACTOR for r in row) for row in m2.goal_reward), name="M2")
        return Context(world, m1, wide, bounds_from="task", shared=shared)
    return Context(world, m1, m2, shared=shared)


def _with_penalty(ctx: Context, penalty: str) -> Context:
    return ctx if penalty == "bound" else ctx.replace(penalty_override=ctx.bounds.r_min)


def instance_contexts(claim: Claim, world, m1, m2, penalty: str, ctx: Context | None = None):
    """``(policy index or None, context)`` of every instance ``claim`` is checked on for one world.

    ``ctx``: the world's context at this penalty (shared by the claims, so that solves are done once).
    """
    ctx = ctx if ctx is not None else _with_penalty(_base_context(claim, world, m1, m2), penalty)
    yield None, ctx
    if penalty == "bound":
        shared = None
        for k, table in enumerate(policy_tables(claim, ctx)):
            shared = {name: getattr(ctx, name) for name in _SHARED} if shared is None else shared
            yield k, ctx.with_override(policy=table, **shared)


# ====================================================================== checking a chunk
def _empty_tally() -> dict:
    return {"instances": 0, "applicable": 0, "violations": 0, "first": None, "error": None}


def check_items(scope_name: str, start: int, stop: int, claim_ids: Sequence[str], *, plant: bool = False) -> dict:
    """Per claim and penalty: tallies over canonical instances ``start .. stop - 1`` of the scope.

    ``plant=True`` checks every claim's planted-bug twin instead (``claim.plant_bug`` applied to each
    context): a check that can fail must reject its twin somewhere.
    """
    claims = [get_claim(c) for c in claim_ids]
    out = {c.id: {p: _empty_tally() for p in (PENALTIES if c.needs_penalty else PENALTIES[:1])} for c in claims}
    for index, world, m1, m2, served in _served_worlds(scope_name, start, stop, claims):
        contexts: dict = {}
        shared: dict = {}
        for claim, kind in served:
            for penalty, tally in out[claim.id].items():
                if (kind, penalty) not in contexts:
                    contexts[kind, penalty] = _with_penalty(_base_context(claim, world, m1, m2, shared), penalty)
                _check_one(claim, world, m1, m2, penalty, contexts[kind, penalty], index, tally, plant)
    return out


def _check_one(claim, world, m1, m2, penalty, shared_ctx, index, tally, plant) -> None:
    try:
        for k, ctx in instance_contexts(claim, world, m1, m2, penalty, shared_ctx):
            if plant:
                ctx = claim.plant_bug(ctx)
            verdict = claim.check(ctx)
            tally["instances"] += 1
            tally["applicable"] += int(verdict.applicable)
            if not verdict.holds:
                tally["violations"] += 1
                if tally["first"] is None:
                    tally["first"] = {"item": index, "policy": k}
                return  # this world is a counterexample: its remaining policies add nothing
    except Exception as exc:  # a crash is reported with its place, never hidden
        if tally["error"] is None:
            tally["error"] = {"item": index, "message": f"{type(exc).__name__}: {exc}"}


def merge_tallies(records: Sequence[dict]) -> dict:
    """One tally per claim and penalty from the chunks' records (first = least canonical index)."""
    out: dict = {}
    for record in records:
        for claim_id, per_penalty in record.items():
            for penalty, tally in per_penalty.items():
                acc = out.setdefault(claim_id, {}).setdefault(penalty, _empty_tally())
                for key in ("instances", "applicable", "violations"):
                    acc[key] += tally[key]
                for key, order in (("first", ("item", "policy")), ("error", ("item",))):
                    mine = tally[key]
                    if mine is not None and (acc[key] is None or _order(mine, order) < _order(acc[key], order)):
                        acc[key] = mine
    return out


def _order(where: dict, keys) -> tuple:
    return tuple(-1 if where[k] is None else where[k] for k in keys)


# ====================================================================== sweeps
def default_chunk(scope_name: str) -> int:
    """Canonical instances per sweep job of ``scope_name``: :data:`CHUNK`, or :data:`CHUNK_MANY_AGENTS` with
    three or more agents."""
    from .catalogue import get_scope

    return CHUNK if get_scope(scope_name).n_agents < 3 else CHUNK_MANY_AGENTS


def jobs(scope_name: str, claim_ids: Sequence[str], chunk: int = CHUNK):
    """One sweep job per chunk of canonical instances."""
    from ..files.sweep import Job

    n = enumerate_scope(scope_name).accepted
    return [Job(f"exhaustive/{scope_name}/items={start:06d}-{min(start + chunk, n):06d}",
                {"scope": scope_name, "start": start, "stop": min(start + chunk, n), "claims": list(claim_ids)})
            for start in range(0, n, chunk)]


def run_job(job) -> dict:
    """Sweep worker: the tallies of one chunk (module-level, picklable)."""
    p = job.params
    return check_items(p["scope"], p["start"], p["stop"], p["claims"])


@dataclass(frozen=True)
class ClaimOutcome:
    """What the exhaustive run says about one claim in one scope."""

    claim: Claim
    tallies: dict  # penalty -> tally

    @property
    def decided(self) -> bool:
        return self.tallies["bound"]["instances"] > 0

    @property
    def verdict(self) -> str:
        t = self.tallies["bound"]
        if t["error"] is not None:
            return "error"
        if not self.decided:
            return "not decided"
        return VIOLATED if t["violations"] else HOLDS

    @property
    def disagrees(self) -> bool:
        """A claim recorded as holding fails here, or a check crashed."""
        return self.verdict == "error" or (self.verdict == VIOLATED and self.claim.expected == HOLDS)


@dataclass(frozen=True)
class ScopeRun:
    scope_name: str
    enumeration: object
    outcomes: tuple[ClaimOutcome, ...]
    settings: dict = field(default_factory=dict)


def run_scope(scope_name: str, store, *, claim_ids: Sequence[str] | None = None, processes: int = 1,
              scheduler: str | None = None, progress: bool = False, chunk: int | None = None) -> ScopeRun:
    """Check every claim on every canonical instance of ``scope_name``, resumably (sweep store ``store``).

    ``chunk``: canonical instances per sweep job (default :func:`default_chunk`).
    """
    from ..files.sweep import run_sweep

    chunk = default_chunk(scope_name) if chunk is None else chunk
    ids = list(claim_ids) if claim_ids is not None else [c.id for c in REGISTRY]
    enumeration = enumerate_scope(scope_name)
    params = {"method": METHOD, "scope": scope_name, "canonical": enumeration.accepted, "chunk": chunk, "claims": ids,
              "max_policies": MAX_POLICIES, "penalties": list(PENALTIES), "wide_factor": WIDE_FACTOR}
    records = run_sweep(jobs(scope_name, ids, chunk), run_job, store, sweep_id=f"exhaustive-{scope_name}",
                        sweep_params=params, processes=processes, scheduler=scheduler, progress=progress)
    return scope_run(scope_name, list(records.values()), ids)


def scope_run(scope_name: str, records: Sequence[dict], claim_ids: Sequence[str]) -> ScopeRun:
    merged = merge_tallies(records) if records else {}
    outcomes = []
    for claim_id in claim_ids:
        claim = get_claim(claim_id)
        empty = {p: _empty_tally() for p in (PENALTIES if claim.needs_penalty else PENALTIES[:1])}
        outcomes.append(ClaimOutcome(claim, merged.get(claim_id, empty)))
    return ScopeRun(scope_name, enumerate_scope(scope_name), tuple(outcomes))


def counterexample(scope_name: str, claim: Claim, first: dict) -> tuple[Context, Verdict]:
    """The context of a recorded first violation (bound penalty), re-checked."""
    world, m1, m2 = build_item(scope_name, enumerate_scope(scope_name).items[first["item"]])
    base = _base_context(claim, world, m1, m2)
    ctx = base if first["policy"] is None else base.with_override(policy=policy_table(claim, base, first["policy"]))
    return ctx, claim.check(ctx)


def scope_size(enumeration) -> tuple[int, int]:
    """Ordering key of scopes: ``(accepted canonical instances, raw count)``."""
    return enumeration.accepted, enumeration.raw


# ====================================================================== weakest-penalty pass (issue 16, point 1)
#: Bisection steps of the weakest-penalty pass per world and claim (as the quick penalty study's).
STUDY_ITERATIONS = 8


def _empty_study() -> dict:
    return {"worlds": 0, "bound_fails": 0, "holds_at_zero": 0, "strongest": None, "error": None}


def study_items(scope_name: str, start: int, stop: int, claim_ids: Sequence[str],
                iterations: int = STUDY_ITERATIONS) -> dict:
    """Per claim: the penalty study (:func:`~golemm_verify.claims.lemmas.weakest_penalty`) on every world
    ``start .. stop - 1`` of the scope.

    For each world the bisection brackets the weakest penalty at which the claim still holds, between
    Definition 1's bound and 0; the tally keeps the worlds where even the bound fails, the worlds where
    penalty 0 suffices, and the world that needs the strongest penalty: ``ratio = holds_at / bound`` (1: only
    the bound works, to the bisection's resolution; 0: no penalty is needed) with its bracket.  The largest
    ratio over a scope is the weakest multiple of the bound that works on every world of it.
    """
    from ..claims.lemmas import weakest_penalty

    claims = [c for c in (get_claim(i) for i in claim_ids) if c.needs_penalty]
    out = {c.id: _empty_study() for c in claims}
    for index, world, m1, m2, served in _served_worlds(scope_name, start, stop, claims):
        contexts: dict = {}
        shared: dict = {}
        for claim, kind in served:
            if kind not in contexts:
                contexts[kind] = _base_context(claim, world, m1, m2, shared)
            tally = out[claim.id]
            try:
                study = weakest_penalty(claim.check, contexts[kind], iterations=iterations)
            except Exception as exc:  # reported with its place, never hidden
                if tally["error"] is None:
                    tally["error"] = {"item": index, "message": f"{type(exc).__name__}: {exc}"}
                continue
            tally["worlds"] += 1
            if study["holds_at"] is None:
                tally["bound_fails"] += 1
                continue
            tally["holds_at_zero"] += int(study["fails_at"] is None)
            ratio = study["holds_at"] / study["bound"] if study["bound"] else Fraction(0)
            best = tally["strongest"]
            if best is None or ratio > Fraction(best["ratio"]):
                tally["strongest"] = {"item": index, "ratio": str(ratio), "bound": str(study["bound"]),
                                      "holds_at": str(study["holds_at"]),
                                      "fails_at": None if study["fails_at"] is None else str(study["fails_at"])}
    return out


def merge_studies(records: Sequence[dict]) -> dict:
    """One study tally per claim from the chunks' records (strongest: largest ratio, then least index)."""
    out: dict = {}
    for record in records:
        for claim_id, tally in record.items():
            acc = out.setdefault(claim_id, _empty_study())
            for key in ("worlds", "bound_fails", "holds_at_zero"):
                acc[key] += tally[key]
            for key, better in (("strongest", _stronger), ("error", _earlier)):
                mine = tally[key]
                if mine is not None and (acc[key] is None or better(mine, acc[key])):
                    acc[key] = mine
    return out


def _stronger(a: dict, b: dict) -> bool:
    return (Fraction(a["ratio"]), -a["item"]) > (Fraction(b["ratio"]), -b["item"])


def _earlier(a: dict, b: dict) -> bool:
    return a["item"] < b["item"]


def run_study_job(job) -> dict:
    """Sweep worker of the weakest-penalty pass (module-level, picklable)."""
    p = job.params
    return study_items(p["scope"], p["start"], p["stop"], p["claims"], p["iterations"])


def run_penalty_study(scope_name: str, store, *, claim_ids: Sequence[str] | None = None, processes: int = 1,
                      scheduler: str | None = None, progress: bool = False, chunk: int | None = None,
                      iterations: int = STUDY_ITERATIONS) -> dict:
    """The weakest-penalty pass over every canonical world of ``scope_name`` (resumable sweep ``store``, kept
    apart from the verdicts' store): per claim, :func:`study_items`' tally merged over the scope."""
    from ..files.sweep import Job, run_sweep

    ids = list(claim_ids) if claim_ids is not None else [c.id for c in REGISTRY]
    chunk = default_chunk(scope_name) if chunk is None else chunk
    n = enumerate_scope(scope_name).accepted
    job_list = [Job(f"exhaustive-study/{scope_name}/items={start:06d}-{min(start + chunk, n):06d}",
                    {"scope": scope_name, "start": start, "stop": min(start + chunk, n), "claims": ids,
                     "iterations": iterations})
                for start in range(0, n, chunk)]
    params = {"method": METHOD, "pass": "weakest-penalty", "scope": scope_name, "canonical": n, "chunk": chunk,
              "claims": ids, "iterations": iterations, "wide_factor": WIDE_FACTOR}
    records = run_sweep(job_list, run_study_job, store, sweep_id=f"exhaustive-study-{scope_name}",
                        sweep_params=params, processes=processes, scheduler=scheduler, progress=progress)
    return merge_studies(list(records.values()))


#: suffix of a weakest-penalty pass's store in the reports' exhaustive directory (``SCOPE`` before it)
STUDY_STORE_SUFFIX = ".weakest-penalty.store.jsonl"
_STUDY_ITEMS = re.compile(r"/items=(\d+)-(\d+)$")


def load_studies(directory) -> dict[str, dict]:
    """Scope name -> ``{"study": merged tally, "covered": worlds}`` of every weakest-penalty store in ``directory``.

    ``covered`` counts the canonical worlds of the chunks finished in the store (a pass that is still
    running or was interrupted covers fewer than its scope has).
    """
    from ..files.sweep import read_store

    out: dict[str, dict] = {}
    directory = Path(directory)
    if not directory.is_dir():
        return out
    for path in sorted(directory.glob("*" + STUDY_STORE_SUFFIX)):
        scope = path.name[: -len(STUDY_STORE_SUFFIX)]
        records = read_store(path, sweep_id=f"exhaustive-study-{scope}")
        covered = 0
        for job_id in records:
            match = _STUDY_ITEMS.search(job_id)
            if match is None:
                raise ValueError(f"{path}: job {job_id!r} is not a chunk of a weakest-penalty pass")
            covered += int(match.group(2)) - int(match.group(1))
        out[scope] = {"study": merge_studies(list(records.values())), "covered": covered}
    return out


def studies_by_claim(studies: dict[str, dict]) -> dict[str, dict]:
    """Per claim, over every scope's study: worlds, worlds where the bound fails, worlds where penalty 0 suffices,
    and the world needing the strongest penalty (largest ratio; ties: the scope with fewer worlds, then its name,
    then the least world index) with its scope."""
    out: dict[str, dict] = {}
    order = sorted(studies, key=lambda scope: (studies[scope]["covered"], scope))
    for scope in order:
        for claim_id, t in studies[scope]["study"].items():
            acc = out.setdefault(claim_id, {"worlds": 0, "bound_fails": 0, "holds_at_zero": 0, "scopes": 0,
                                            "strongest": None, "error": None})
            acc["scopes"] += int(t["worlds"] > 0)
            for key in ("worlds", "bound_fails", "holds_at_zero"):
                acc[key] += t[key]
            mine = t["strongest"]
            best = acc["strongest"]
            if mine is not None and (best is None or Fraction(mine["ratio"]) > Fraction(best["ratio"])):
                acc["strongest"] = {**mine, "scope": scope}
            if t["error"] is not None and acc["error"] is None:
                acc["error"] = {**t["error"], "scope": scope}
    return out


def _study_cells(t: dict) -> tuple[str, str, str]:
    """The largest-ratio, bracket and error cells of one study tally (a ``scope`` key in its strongest world
    or error names the scope)."""
    s, e = t["strongest"], t["error"]
    at = "" if s is None or "scope" not in s else f"`{s['scope']}`, "
    where = "-" if s is None else f"{s['ratio']} ({at}world {s['item']})"
    bracket = "-" if s is None else f"{s['holds_at']} / {s['fails_at'] or '-'} (bound {s['bound']})"
    within = "" if e is None or "scope" not in e else f" in `{e['scope']}`"
    error = "" if e is None else f" **error**{within} at world {e['item']}: {e['message']}"
    return where, bracket, error


def render_study_summary(studies: dict[str, dict], checked: dict[str, int]) -> str:
    """``WEAKEST-PENALTY.md``: the weakest-penalty passes of every scope run, per scope and per claim.

    ``checked`` maps a scope to the worlds its verdict pass checked (``SCOPE.json``), so that a pass
    that covers fewer worlds is marked incomplete.
    """
    lines = ["# Weakest-penalty pass: every scope run", "",
             "Per claim, over the canonical worlds of every scope whose weakest-penalty pass ran (`golemm-verify "
             "check --exhaustive SCOPE --weakest-penalty`; per scope: `SCOPE.weakest-penalty.md`): the penalty "
             "study's bisection between Definition 1's bound and 0 on each world, exact rationals. *ratio* = weakest "
             "penalty found to hold / the bound (0: no penalty is needed; 1: only the bound works, to the "
             "bisection's resolution). The largest ratio is the weakest multiple of the bound that works on every "
             "world studied where the bound itself works; the worlds where even the bound fails are counted apart.",
             "", "| scope | worlds studied | worlds of its verdict pass | complete |", "|---|---|---|---|"]
    for scope in sorted(studies, key=lambda sc: (studies[sc]["covered"], sc)):
        covered, total = studies[scope]["covered"], checked.get(scope)
        complete = "yes" if total == covered else "**no**"
        lines.append(f"| `{scope}` | {covered} | {'-' if total is None else total} | {complete} |")
    lines += ["", "| claim | scopes | worlds | bound fails | penalty 0 suffices | largest ratio (scope, world) | "
              "holds at / fails at (bound) |", "|---|---|---|---|---|---|---|"]
    for claim_id, t in studies_by_claim(studies).items():
        where, bracket, error = _study_cells(t)
        lines.append(f"| `{claim_id}` | {t['scopes']} | {t['worlds']} | {t['bound_fails']} | {t['holds_at_zero']} | "
                     f"{where} | {bracket}{error} |")
    return "\n".join(lines) + "\n"


def render_study(scope_name: str, study: dict, iterations: int = STUDY_ITERATIONS) -> str:
    """Markdown of the weakest-penalty pass of one scope."""
    lines = [f"# Weakest-penalty pass: scope `{scope_name}`", "",
             f"Per claim and canonical world, the penalty study's bisection ({iterations} steps, exact rationals) "
             "between Definition 1's bound and 0 (`claims.lemmas.weakest_penalty`). *ratio* = weakest penalty "
             "found to hold / the bound: 0 means no penalty is needed, 1 only the bound works (to the bisection's "
             "resolution). The largest ratio over the scope is the weakest multiple of the bound that works on "
             "every world of it.", "",
             "| claim | worlds | bound fails | penalty 0 suffices | largest ratio (world) | holds at / fails at |",
             "|---|---|---|---|---|---|"]
    for claim_id, t in study.items():
        where, bracket, error = _study_cells(t)
        lines.append(f"| `{claim_id}` | {t['worlds']} | {t['bound_fails']} | {t['holds_at_zero']} | {where} | "
                     f"{bracket}{error} |")
    return "\n".join(lines) + "\n"
