"""Running a claim: named instances first, then a Hypothesis search that shrinks a counterexample.

The search uses :func:`hypothesis.find` with a seeded ``random.Random`` and no
example database, so a fixed seed and fixed versions give the same examples,
the same minimal counterexample and the same report.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field

from ..instances.named import named_checked, named_for
from .base import HOLDS, VIOLATED, Claim, Context, Verdict
from .lemmas import weakest_penalty
from .named import named_context

QUICK_EXAMPLES = 30
THOROUGH_EXAMPLES = 400
#: A claim where three agents matter (:func:`three_agents_matter`) gets, after its search, a second search
#: over worlds of exactly three agents with this fraction of the run's examples (at least one).
THREE_AGENT_SHARE = 3
#: Named instances larger than this are skipped by the penalty study in quick mode.
QUICK_STUDY_STATES = 30


@dataclass(frozen=True)
class RunSettings:
    """Parameters of one run; recorded in every report."""

    seed: int = 0
    max_examples: int = QUICK_EXAMPLES
    thorough: bool = False
    arithmetic: str = "exact"
    penalty_study: bool = True


@dataclass(frozen=True)
class NamedResult:
    name: str
    description: str
    verdict: Verdict
    parameters: dict[str, str]


@dataclass(frozen=True)
class ClaimResult:
    """Everything a report says about one claim."""

    claim: Claim
    settings: RunSettings
    named: tuple[NamedResult, ...] = ()
    generated: int = 0
    first_failure_at: int | None = None
    counterexample: Context | None = None
    counterexample_verdict: Verdict | None = None
    counterexample_source: str = ""
    error: str | None = None
    penalty_study: tuple[tuple[str, dict], ...] = field(default_factory=tuple)

    @property
    def verdict(self) -> str:
        if self.error:
            return "error"
        return VIOLATED if self.counterexample_verdict is not None else HOLDS

    @property
    def matches_expected(self) -> bool:
        return self.verdict == self.claim.expected

    @property
    def examples(self) -> int:
        return len(self.named) + self.generated


def three_agents_matter(claim: Claim) -> bool:
    """Claims where three agents say more than two (issue 16): Section 3.3.2's counts (``|G^j| P n`` and the
    multiset count differ), Theorems 6/7's symmetry (permutations that are not involutions) and the separation
    lemma (its random-search counterexample has three agents)."""
    return claim.family in ("Symmetry", "Counts") or claim.id.startswith("lem-7-proof-separation")


def three_agent_examples(settings: RunSettings) -> int:
    """Examples of the three-agent search of a claim where three agents matter."""
    return max(1, settings.max_examples // THREE_AGENT_SHARE)


def context_strategy(kind: str, arithmetic: str = "exact", *, min_agents: int = 1):
    """Hypothesis strategy of :class:`Context` for a claim's instance kind; ``min_agents=3``: exactly three
    agents (the strategies draw at most three)."""
    from hypothesis import strategies as st

    from ..instances import strategies as gs

    def to_context(instance, **kw) -> Context:
        return Context(instance.world, instance.task, instance.other_task, arithmetic=arithmetic, **kw)

    if kind == "general":
        return st.one_of(
            gs.instances(min_agents=min_agents),
            gs.instances(min_agents=min_agents, jointly_unreachable=True),
            gs.instances(min_agents=min_agents, several_terminate_at_once=True),
            gs.instances(min_agents=min_agents, blocked_goal=True),
        ).map(to_context)
    if kind == "homogeneous":
        return gs.instances(min_agents=max(2, min_agents), homogeneous=True, symmetric=True).map(to_context)
    if kind == "different-ranges":
        @st.composite
        def wider(draw):
            # M2's goal rewards leave M1's range by a drawn factor (shrinking towards the largest).
            inst = draw(st.one_of(gs.instances(min_agents=min_agents, jointly_unreachable=True),
                                  gs.instances(min_agents=min_agents, different_ranges=True)))
            factor = draw(st.sampled_from((1000, 100, 10)))
            from ..core.world import Task

            scaled = Task(tuple(tuple(r * factor for r in row) for row in inst.other_task.goal_reward), name="M2")
            return Context(inst.world, inst.task, scaled, arithmetic=arithmetic, bounds_from="task")

        return wider()
    if kind in ("policy", "homogeneous-policy"):
        base = context_strategy("general" if kind == "policy" else "homogeneous", arithmetic, min_agents=min_agents)

        @st.composite
        def with_policy(draw):
            # A deterministic joint world policy pi[s, g], drawn entry by entry (shrinks towards action 0).
            ctx = draw(base)
            world = ctx.world
            n = world.n_states * world.n_joint_goals
            table = draw(st.lists(st.integers(0, world.n_actions - 1), min_size=n, max_size=n))
            import numpy as np

            policy = np.array(table, dtype=np.int64).reshape(world.n_states, world.n_joint_goals)
            return ctx.with_override(policy=policy)

        return with_policy()
    raise ValueError(f"unknown instance kind {kind!r}")


def named_instances(claim: Claim, settings: RunSettings) -> tuple:
    """The named instances ``claim`` is checked on: :func:`named_checked`'s, in quick mode without the
    three-agent instances not marked ``quick`` (except for the counts of Section 3.3.2, which need no solve)."""
    chosen = named_checked(claim.instance_kind, thorough=settings.thorough, three_agents=three_agents_matter(claim))
    return tuple(inst for inst in chosen if settings.thorough or inst.quick or claim.family == "Counts")


def run_claim(claim: Claim, settings: RunSettings) -> ClaimResult:
    """Check ``claim`` on its named instances, then search for a minimal counterexample (where three agents
    matter, then among worlds of three agents if the first search found none)."""
    named = []
    three = three_agents_matter(claim)
    try:
        for inst in named_instances(claim, settings):
            ctx = named_context(inst, claim.instance_kind, settings.arithmetic)
            verdict = claim.check(ctx)
            params = ctx.run_parameters() if claim.needs_penalty else {"arithmetic": "exact (integers)"}
            named.append(NamedResult(inst.name, inst.description, verdict, params))
    except Exception as exc:  # a crash is reported, never hidden
        return ClaimResult(claim, settings, tuple(named), error=f"{type(exc).__name__}: {exc}")
    generated, first, found, found_verdict, error = _search(claim, settings)
    source = "Hypothesis search, shrunk to a minimal example" if found is not None else ""
    if three and found is None and error is None:
        more, first3, found, found_verdict, error = _search(claim, settings, min_agents=3)
        first = None if first3 is None else generated + first3
        generated += more
        source = ("Hypothesis search among worlds of three agents, shrunk to a minimal example"
                  if found is not None else "")
    if found is None and error is None:
        failing = [r for r in named if not r.verdict.holds]
        if failing:
            inst = next(i for i in named_instances(claim, settings) if i.name == failing[0].name)
            found = named_context(inst, claim.instance_kind, settings.arithmetic)
            found_verdict = failing[0].verdict
            source = f"named instance {failing[0].name} (the Hypothesis search found none)"
    study = _penalty_study(claim, settings, named) if settings.penalty_study else ()
    return ClaimResult(
        claim, settings, tuple(named), generated, first, found, found_verdict, source, error, study
    )


def _search(claim: Claim, settings: RunSettings, *, min_agents: int = 1):
    from hypothesis import HealthCheck, find
    from hypothesis import settings as hyp_settings
    from hypothesis.errors import NoSuchExample

    calls = [0]
    first: list[int] = []

    def fails(ctx: Context) -> bool:
        calls[0] += 1
        bad = not claim.check(ctx).holds
        if bad and not first:
            first.append(calls[0])
        return bad

    # Parent "default" so that the search does not inherit whatever profile is
    # active (Hypothesis loads its "ci" profile under CI): reports depend only on
    # the run settings.
    config = hyp_settings(
        parent=hyp_settings.get_profile("default"),
        max_examples=settings.max_examples if min_agents == 1 else three_agent_examples(settings),
        database=None,
        deadline=None,
        suppress_health_check=list(HealthCheck),
    )
    try:
        found = find(
            context_strategy(claim.instance_kind, settings.arithmetic, min_agents=min_agents),
            fails,
            settings=config,
            random=random.Random(settings.seed),
        )
    except NoSuchExample:
        return calls[0], None, None, None, None
    except Exception as exc:
        return calls[0], None, None, None, f"{type(exc).__name__}: {exc}"
    return calls[0], first[0] if first else None, found, claim.check(found), None


def _penalty_study(claim: Claim, settings: RunSettings, named: list[NamedResult]) -> tuple:
    """Weakest penalty at which the claim still holds, per named instance (claims that need a penalty)."""
    if not claim.needs_penalty or claim.expected != HOLDS or claim.family in ("Symmetry", "Counts"):
        return ()
    out = []
    for inst in named_for(claim.instance_kind):
        ctx = named_context(inst, claim.instance_kind)
        if not settings.thorough and ctx.world.n_states > QUICK_STUDY_STATES:
            continue
        if not any(r.name == inst.name and r.verdict.holds for r in named):
            continue
        out.append((inst.name, weakest_penalty(claim.check, ctx, iterations=12 if settings.thorough else 8)))
    return tuple(out)
