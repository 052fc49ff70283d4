"""Claim checks on the named three-agent instances (``claims.named.NAMED_THREE_AGENT``).

With three agents Section 3.3.2's formulas and Theorem 7's permutations say more
than with two: ``|G^j| P n`` is neither the multiset count nor always below it,
and not every permutation is an involution.  The expected verdicts follow from
what each claim says, derived by hand here:

* ``|G| = |G^j|^n``: 2^3 = 8 on the ring (goals {0, 2}), 3^3 = 27 and 4^3 = 64 on the grids; the printed
  ``|G| = |G^j|`` gives 2, 3, 4 and fails.
* ``|G_b|`` = multisets of 3 goals out of ``k``: ``C(k + 2, 3)`` = 4 (k = 2), 10 (k = 3), 20 (k = 4).  The
  printed ``k P 3 = k! / (k - 3)!`` is 0, 6, 24: equality fails on all three, the upper-bound reading fails
  for k = 2, 3 (4 > 0, 10 > 6) and holds for k = 4 (20 <= 24).
* Retrieval as printed applies ``Perm`` to ``g``; by Theorem 7 ``Q(Perm s, Perm g, Perm a) = Q(s, g, a)``, so it
  claims ``Q(s, g, a) = Q(s, g_b, a)``, false as soon as the assignment of goals to agents matters (M1 pays
  +5 for goal 0 and -5 for goal 2).  The corrected retrieval and Theorem 7 (optimal form) hold on these
  homogeneous worlds; Theorem 6 holds; Theorem 5 holds in its proof form and fails as printed in the main
  text (there its right-hand side is ``Q*_M1`` at live states, and the two tasks differ).

Every holding check is shown failing on the same instance with its claim's planted bug.  The exact checks
on the grids take minutes (Fraction comparisons over ``(S, G, A)``), so only the ring runs them in the quick
suite; the grids' counts are quick, their value checks are marked slow.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from golemm_verify.claims import get_claim
from golemm_verify.claims.named import named_context
from golemm_verify.claims.world_value import perturb_wvf
from golemm_verify.core.solve import solve_wvf
from golemm_verify.instances.named import NAMED, NAMED_THREE_AGENT, _built

BY_NAME = {inst.name: inst for inst in NAMED_THREE_AGENT}
#: instance -> (goals per agent k, |G| = k^3, |G_b| = C(k + 2, 3), k P 3), by hand
COUNTS = {"ring-3x3": (2, 8, 4, 0), "grid-3x2-3-agents": (3, 27, 10, 6), "grid-3x2-3-agents-4-goals": (4, 64, 20, 24)}
#: planted bugs stronger than the registry's: raising Q-bar* by 1 at (first live s, a = 0) leaves the ring's
#: inferred maximum unchanged (a = 0 is not optimal there), raising it by 100 does not
PLANTED = {"thm-5-proof": lambda ctx: perturb_wvf(ctx, amount=100)}
VALUE_CLAIMS = {  # claim -> expected verdict on every three-agent instance (see the module docstring)
    "sec-3.3.2-retrieval": False,
    "sec-3.3.2-retrieval-corrected": True,
    "thm-7": True,
    "thm-6": True,
    "thm-5-proof": True,
    "thm-5-main": False,
}


def test_instances_are_three_agent_homogeneous_and_not_in_the_report_set():
    names = {inst.name for inst in NAMED}
    for inst in NAMED_THREE_AGENT:
        world, task, other = _built(inst.name)
        assert world.n_agents == 3 and world.homogeneous and inst.name not in names
        k = COUNTS[inst.name][0]
        assert [len(g) for g in world.goals] == [k, k, k]
        assert len(set(task.goal_reward)) == 1 and len(set(other.goal_reward)) == 1  # symmetric tasks


def test_hand_counts_are_the_formulas():
    for k, joint, base, printed in COUNTS.values():
        assert (joint, base, printed) == (k**3, math.comb(k + 2, 3), math.factorial(k) // math.factorial(k - 3)
                                          if k >= 3 else 0)


@pytest.mark.parametrize("name", sorted(COUNTS))
def test_section_3_3_2_counts(name):
    k, joint, base, printed = COUNTS[name]
    ctx = named_context(BY_NAME[name], "homogeneous")
    expected = {
        "sec-3.3.2-goal-count": (False, (joint, k)),
        "sec-3.3.2-goal-count-corrected": (True, None),
        "sec-3.3.2-base-count": (False, (base, printed)),
        "sec-3.3.2-base-count-upper-bound": (base <= printed, None if base <= printed else (base, printed)),
        "sec-3.3.2-base-count-corrected": (True, None),
    }
    for claim_id, (holds, witness) in expected.items():
        claim = get_claim(claim_id)
        verdict = claim.check(ctx)
        assert verdict.holds is holds, (name, claim_id, verdict.witness)
        if witness is not None:
            assert (verdict.witness.left, verdict.witness.right) == tuple(str(x) for x in witness)
        if holds and claim_id != "sec-3.3.2-base-count-upper-bound":  # that one fails for k = 2, 3 above
            assert not claim.check(claim.plant_bug(ctx)).holds, (name, claim_id)  # fed the printed formulas
    # the upper-bound reading holds exactly when 20 <= 24, i.e. only for four goals
    assert (base <= printed) is (k == 4)


def _value_checks(name: str) -> None:
    inst = BY_NAME[name]
    for claim_id, holds in VALUE_CLAIMS.items():
        claim = get_claim(claim_id)
        kind = "homogeneous" if claim.instance_kind == "homogeneous" else "general"
        ctx = named_context(inst, kind)
        verdict = claim.check(ctx)
        assert verdict.holds is holds, (name, claim_id, verdict.witness)
        if holds:
            assert not claim.check(PLANTED.get(claim_id, claim.plant_bug)(ctx)).holds, (name, claim_id)


def test_value_claims_on_the_three_agent_ring():
    _value_checks("ring-3x3")


@pytest.mark.slow
@pytest.mark.parametrize("name", ["grid-3x2-3-agents", "grid-3x2-3-agents-4-goals"])
def test_value_claims_on_the_three_agent_grids(name):
    _value_checks(name)


@pytest.mark.parametrize("name", sorted(BY_NAME))
def test_fast_equals_plain_on_three_agent_instances(name):
    world, task, _ = _built(name)
    penalty = named_context(BY_NAME[name]).penalty
    plain = solve_wvf(world, task, penalty, arithmetic="exact")
    fast = solve_wvf(world, task, penalty, arithmetic="exact", method="fast")
    assert plain.denominator == fast.denominator
    assert np.array_equal(plain.q_raw, fast.q_raw) and np.array_equal(plain.v_raw, fast.v_raw)


def test_check_runs_the_three_agent_instances_in_thorough_mode_or_where_three_agents_matter():
    from golemm_verify.instances.named import NAMED_THREE_AGENT, named_checked, named_for

    for kind in ("general", "policy", "homogeneous", "homogeneous-policy"):
        assert named_checked(kind, thorough=False) == named_for(kind)
        assert named_checked(kind, thorough=False, three_agents=True) == named_checked(kind, thorough=True)
        extra = [i.name for i in named_checked(kind, thorough=True)[len(named_for(kind)):]]
        served = "general" if kind == "policy" else kind
        assert extra == [i.name for i in NAMED_THREE_AGENT if served in i.kinds] and "ring-3x3" in extra


def test_quick_check_lists_the_affordable_three_agent_instances_where_three_agents_matter():
    """Quick mode: the counts on every three-agent instance (no solve), the symmetry claims and the separation
    lemma on the ring only (the grids' exact checks take minutes), the other claims on none."""
    from golemm_verify.claims.runner import RunSettings, named_instances

    quick, thorough = RunSettings(), RunSettings(thorough=True)
    three = set(BY_NAME)
    expected_quick = {"sec-3.3.2-base-count": three, "sec-3.3.2-goal-count-corrected": three,
                      "thm-7": {"ring-3x3"}, "thm-7-any-policy": {"ring-3x3"}, "thm-6": {"ring-3x3"},
                      "sec-3.3.2-retrieval": {"ring-3x3"}, "lem-7-proof-separation-individual": {"ring-3x3"},
                      "thm-1-i": set(), "thm-3": set(), "lem-5": set()}
    for claim_id, names in expected_quick.items():
        claim = get_claim(claim_id)
        assert {i.name for i in named_instances(claim, quick)} & three == names, claim_id
        served = "general" if claim.instance_kind == "policy" else claim.instance_kind
        assert {i.name for i in named_instances(claim, thorough)} & three == \
            {i.name for i in NAMED_THREE_AGENT if served in i.kinds}, claim_id


@pytest.mark.parametrize("kind", ["general", "homogeneous", "homogeneous-policy", "policy", "different-ranges"])
def test_three_agent_strategy_draws_three_agents(kind):
    from hypothesis import HealthCheck, given, settings

    from golemm_verify.claims.runner import context_strategy

    @settings(max_examples=5, database=None, deadline=None, derandomize=True,
              suppress_health_check=list(HealthCheck))
    @given(context_strategy(kind, min_agents=3))
    def drawn(ctx):
        assert ctx.world.n_agents == 3
        if kind.startswith("homogeneous"):
            assert ctx.world.homogeneous

    drawn()
