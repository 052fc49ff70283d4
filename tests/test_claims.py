"""Every claim of the registry: named instances, planted bugs, Hypothesis-generated worlds, pinned counterexamples.

A claim recorded as holding must hold on every named instance and on generated
ones; a claim recorded as violated must still be found violated (the test fails
if the violation stops being found), and its corrected version, where there is
one, must hold.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from golemm_verify.claims import HOLDS, REGISTRY, VIOLATED, Context, get_claim
from golemm_verify.claims.hand_checks import HAND_CHECKS
from golemm_verify.claims.named import named_context
from golemm_verify.claims.runner import RunSettings, context_strategy, run_claim
from golemm_verify.core.world import Task, World
from golemm_verify.instances.named import named_for, self_loop_world

CLAIM_IDS = [c.id for c in REGISTRY]
HOLDING = [c.id for c in REGISTRY if c.expected == HOLDS]
VIOLATED_IDS = [c.id for c in REGISTRY if c.expected == VIOLATED]


@pytest.mark.parametrize("claim_id", CLAIM_IDS)
def test_named_instances_agree_with_the_recorded_verdict(claim_id):
    claim = get_claim(claim_id)
    verdicts = {inst.name: claim.check(named_context(inst, claim.instance_kind))
                for inst in named_for(claim.instance_kind)}
    assert verdicts, f"{claim_id} has no named instance"
    if claim.expected == HOLDS:
        failing = {name: v.witness for name, v in verdicts.items() if not v.holds}
        assert not failing, failing
        assert any(v.applicable and v.checked > 0 for v in verdicts.values())
    else:
        assert any(not v.holds for v in verdicts.values()), "the recorded violation is no longer found"


@pytest.mark.parametrize("claim_id", CLAIM_IDS)
def test_planted_bug_twin_is_rejected(claim_id):
    """Every check can fail: its planted-bug twin is rejected on some named instance."""
    claim = get_claim(claim_id)
    rejected = [
        inst.name for inst in named_for(claim.instance_kind)
        if not claim.check(claim.plant_bug(named_context(inst, claim.instance_kind))).holds
    ]
    assert rejected, f"{claim.plant_bug.__name__} is accepted by {claim_id} everywhere"


@pytest.mark.parametrize("claim_id", HOLDING)
def test_holding_claims_hold_on_generated_worlds(claim_id):
    claim = get_claim(claim_id)

    @settings(max_examples=12, deadline=None, database=None, derandomize=True,
              suppress_health_check=list(HealthCheck))
    @given(context_strategy(claim.instance_kind))
    def run(ctx):
        verdict = claim.check(ctx)
        assert verdict.holds, (verdict.witness, ctx.world.name)

    run()


@pytest.mark.slow
@pytest.mark.parametrize("claim_id", VIOLATED_IDS)
def test_violated_claims_are_found_violated_by_the_runner(claim_id):
    """The runner keeps finding the recorded violation (search first, pinned named instances second)."""
    result = run_claim(get_claim(claim_id), RunSettings(max_examples=40, penalty_study=False))
    assert result.verdict == VIOLATED, f"no counterexample to {claim_id} any more"
    assert result.counterexample.world.n_states <= 30, "a counterexample should be small enough to check by hand"


# ---------------------------------------------------------------------- pinned counterexamples
def _one_agent_one_step(r_m1: int, r_m2: int) -> Context:
    """One agent: state 0 --home--> goal 1 (terminal). Q*_M(0, home) = R_hat_M(1)."""
    world = World.from_tables(
        name="one-step", local_states=[[0, 1]], actions=[["home"]], goals=[[1]],
        joint_states=[[0], [1]], next_state=[[1], [1]], background_reward=[[[-1]], [[0]]],
    )
    return Context(world, Task.from_rewards(world, [[r_m1]]), Task.from_rewards(world, [[r_m2]]))


def test_pinned_theorem_5_as_printed_fails_on_a_two_state_world():
    # Hand check: Q*_M2(0, home) = R_hat_M2 = 1. The printed right-hand side adds
    # (R_hat_M1 - R_hat_M2) 1[s^0 in G^0] = 0 (agent 0 is not terminated in s = 0) to
    # Q-bar*_M1(0, g, home) = R_hat_M1 = 0, giving 0 != 1.
    ctx = _one_agent_one_step(0, 1)
    for claim_id in ("thm-5-main", "thm-5-appendix", "sec-3.2-combined"):
        verdict = get_claim(claim_id).check(ctx)
        assert not verdict.holds
        assert (verdict.witness.left, verdict.witness.right) == ("1", "0")
    assert get_claim("thm-5-proof").check(ctx).holds
    assert get_claim("sec-3.2-combined-corrected").check(ctx).holds


def test_pinned_indicator_at_next_state_fails_on_a_two_state_world():
    # Hand check: the agent terminates on the step (0, home) itself, so 1[P(0, home)^0 not in G^0] = 0
    # and the at-next reading predicts Q-bar*_M2 = Q-bar*_M1 = 0, but Q-bar*_M2(0, g, home) = 1.
    ctx = _one_agent_one_step(0, 1)
    assert not get_claim("thm-4-at-next").check(ctx).holds
    assert get_claim("thm-4").check(ctx).holds


def _self_loop_world(goal_reward_m2) -> Context:
    """The 9-state counterexample the search shrinks Lemmas 5/6 and the penalty-from-M1 variant to."""
    world = self_loop_world()
    m1 = Task.from_rewards(world, [[0, 0], [0, 0]])
    return Context(world, m1, Task.from_rewards(world, goal_reward_m2))


def test_pinned_lemma_5_and_6_fail_for_a_looping_first_action():
    # Hand check: every move other than (alt1, alt1) from (0, 0) ends the episode, so a stationary proper
    # policy reaches any other state in one step: D = 1 (longest proper path), R_min = -1, R_max = 0.
    # Lemma 6 at s = (0, 0), a = (alt1, alt1), agent 0: the loop step costs -1, then the optimal step
    # terminates: sum_{t < T^0} = -1 < R_min (D - 1) = 0.  Lemma 5 at g = ((1), (2)): Q-bar* = -2 (loop,
    # both agents) + 0 (one terminal step) = -2 ... and for M1 = 0 rewards the bound m R_min D = -2 is met
    # exactly, so Lemma 5 is pinned on the task with R_hat^1(2) = -1: Q-bar* = -2 - 1 = -3 < -2.
    ctx = _self_loop_world([[0, 0], [0, 0]])
    assert ctx.d == 1
    lemma6 = get_claim("lem-6").check(ctx)
    assert not lemma6.holds and lemma6.witness.left == "-1" and lemma6.witness.right == "0"
    assert get_claim("lem-6-corrected").check(ctx).holds
    assert get_claim("lem-6-optimal-action").check(ctx).holds
    m1_negative = Context(ctx.world, Task.from_rewards(ctx.world, [[0, 0], [0, -1]]), ctx.other_task)
    lemma5 = get_claim("lem-5").check(m1_negative)
    assert not lemma5.holds and (lemma5.witness.left, lemma5.witness.right) == ("-3", "-2")
    assert get_claim("lem-5-corrected").check(m1_negative).holds


def test_pinned_penalty_from_the_first_task_alone_breaks_theorem_5():
    # Hand check: penalty from M1's range [-1, 0] with D = 1: n((R_min - R_max) D + R_min) = 2(-1 - 1) = -4.
    # At s = (0, 0), a = (home, alt1) -> (2, 1): both agents terminate, agent 1 at goal 1, so
    # Q*_M2(s, a) = 0.  For g = (2, 2): Q-bar*_M1 = 0 (agent 0 at its goal) - 4 (agent 1 at the wrong goal),
    # plus R_hat_M2(2) - R_hat_M1(2) = 1000 for agent 1: 996 > 0.
    ctx = _self_loop_world([[0, 0], [0, 1000]]).replace(bounds_from="task")
    verdict = get_claim("thm-5-proof-penalty-from-m1").check(ctx)
    assert not verdict.holds and (verdict.witness.left, verdict.witness.right) == ("0", "996")
    assert ctx.penalty == -4
    assert get_claim("thm-5-proof").check(ctx.replace(bounds_from="both")).holds


def test_pinned_counts_of_section_3_3_2():
    # 2 agents, |G^j| = 2: |G| = 4 (not |G^j| = 2); classes {11, 12, 22}: |G_b| = 3 > 2P2 = 2 = C(3, 2) - 1.
    inst = next(i for i in named_for("homogeneous") if i.name == "grid-3x2")
    ctx = named_context(inst, "homogeneous")
    verdict = get_claim("sec-3.3.2-goal-count").check(ctx)
    assert (verdict.witness.left, verdict.witness.right) == ("4", "2")
    verdict = get_claim("sec-3.3.2-base-count-upper-bound").check(ctx)
    assert (verdict.witness.left, verdict.witness.right) == ("3", "2")
    assert get_claim("sec-3.3.2-base-count-corrected").check(ctx).holds


def test_homogeneity_assumption_as_printed_fails_on_the_papers_grid_world():
    # Section 4's grid: STAY on a goal cell terminates one agent with +-10 while the other earns -1/100, so
    # R^0 != R^1 on that step, as the printed assumption "R^i = R^j" would need.
    inst = next(i for i in named_for("homogeneous") if i.name == "grid-3x2")
    verdict = get_claim("sec-3.3.2-homogeneity").check(named_context(inst, "homogeneous"))
    assert not verdict.holds
    assert {verdict.witness.left, verdict.witness.right} == {"10", "-1/100"}


def test_weakest_penalty_brackets_a_real_change():
    from golemm_verify.claims.lemmas import weakest_penalty

    ctx = named_context(next(i for i in named_for("general") if i.name == "line-two-goals"))
    claim = get_claim("thm-2-every")
    study = weakest_penalty(claim.check, ctx, iterations=8)
    assert study["holds_at"] is not None and study["fails_at"] is not None
    assert study["bound"] <= study["holds_at"] < study["fails_at"] <= 0
    assert claim.check(ctx.replace(penalty_override=study["holds_at"])).holds
    assert not claim.check(ctx.replace(penalty_override=study["fails_at"])).holds


def test_float_arithmetic_gives_the_same_verdicts_on_named_instances():
    for claim_id in ("thm-1-ii", "thm-3", "thm-5-proof", "thm-5-main"):
        claim = get_claim(claim_id)
        for inst in named_for(claim.instance_kind):
            exact = claim.check(named_context(inst, claim.instance_kind)).holds
            approx = claim.check(named_context(inst, claim.instance_kind, "float")).holds
            assert exact == approx, (claim_id, inst.name)


def test_unknown_claim_is_refused_with_the_known_ids():
    from golemm_verify.core.errors import GolemmError

    with pytest.raises(GolemmError, match="unknown claim 'thm-99'.*thm-1-i"):
        get_claim("thm-99")


def test_compare_arrays_reports_the_first_violation_exactly():
    from golemm_verify.claims.base import compare_arrays

    ctx = _one_agent_one_step(0, 1)
    left = np.array([[Fraction(1), Fraction(2)], [Fraction(3), Fraction(4)]], dtype=object)
    right = np.array([[Fraction(1), Fraction(5, 2)], [Fraction(3), Fraction(0)]], dtype=object)
    ctx2 = Context(ctx.world, ctx.task, ctx.other_task)
    verdict = compare_arrays("x", ctx2, left[:, :1], right[:, :1], left_name="L", right_name="R", axes=("s", "a"))
    assert verdict.holds and verdict.checked == 2
    verdict = compare_arrays("x", ctx2, left[:2, 1:], right[:2, 1:], left_name="L", right_name="R", axes=("s", "a"),
                             relation="<=")
    assert not verdict.holds and verdict.witness.left == "4" and verdict.margin == -4


@pytest.mark.parametrize("claim_id", sorted(HAND_CHECKS))
def test_hand_checks_describe_the_pinned_counterexample(claim_id):
    """A report's hand derivation is about the witness the check reports on its pinned instance."""
    from golemm_verify.instances.named import NAMED

    name, text = HAND_CHECKS[claim_id]
    claim = get_claim(claim_id)
    inst = next(i for i in NAMED if i.name == name)
    verdict = claim.check(named_context(inst, claim.instance_kind))
    assert not verdict.holds
    for value in (verdict.witness.left, verdict.witness.right):
        assert value in text, f"{claim_id}: the hand check does not mention the reported value {value}"
