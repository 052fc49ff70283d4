"""Lemmas 2-4 for joint world policies: per-agent evaluation derived by hand, improper policies, float mode."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from golemm_verify.claims import Context, get_claim
from golemm_verify.claims.lemmas import _agent_rewards, agent_policy_values
from golemm_verify.claims.named import named_context
from golemm_verify.core.world import Task, World
from golemm_verify.instances.named import named_for

STAY, RIGHT = 0, 1


def _line() -> Context:
    """One agent on 0 - 1 - 2, goal 2 (R_hat = 5), every step costs 1; ``stay`` loops in place."""
    world = World.from_tables(
        name="line-3", local_states=[[0, 1, 2]], actions=[["stay", "right"]], goals=[[2]],
        joint_states=[[0], [1], [2]], next_state=[[0, 1], [1, 2], [2, 2]],
        background_reward=[[[-1], [-1]], [[-1], [-1]], [[0], [0]]],
    )
    return Context(world, Task.from_rewards(world, [[5]]), Task.from_rewards(world, [[1]]))


def test_per_agent_values_of_a_policy_match_a_hand_derivation():
    # pi = right, right: from 0 the agent pays -1 (0 -> 1), then enters goal 2 and collects R_hat = 5.
    # V(0) = -1 + 5 = 4 with pre-termination sum -1; V(1) = 5 with pre-termination sum 0 (T^i = 0).
    ctx = _line()
    parts, den = _agent_rewards(ctx)
    values = agent_policy_values(ctx.world, parts, den, np.array([[RIGHT], [RIGHT], [STAY]]))
    assert values.proper[:, 0].tolist() == [True, True, True]
    assert values.value[0][:, 0].tolist() == [Fraction(4), Fraction(5), Fraction(0)]
    assert values.pre[0][:, 0].tolist() == [Fraction(-1), Fraction(0), Fraction(0)]
    assert values.end[0][:, 0].tolist() == [0, 0, 0]  # index of goal 2 in G^0


def test_an_improper_policy_is_marked_and_skipped_not_reported():
    # pi = stay at 0: the agent never terminates from 0 (value -inf); from 1 it still terminates.
    ctx = _line()
    parts, den = _agent_rewards(ctx)
    policy = np.array([[STAY], [RIGHT], [STAY]])
    values = agent_policy_values(ctx.world, parts, den, policy)
    assert values.proper[:, 0].tolist() == [False, True, True]
    for claim_id in ("lem-2-i", "lem-2-ii", "lem-3-ii", "lem-4-i", "lem-4-ii"):
        verdict = get_claim(claim_id).check(ctx.with_override(policy=policy))
        assert verdict.holds and verdict.checked > 0, (claim_id, verdict.witness)


def test_the_proof_combination_line_double_counts_the_terminal_reward_by_hand():
    # At s = 1, a = right the agent enters its goal: Q-bar(1, g, right) = R_hat = 5.  With the
    # indicator at s (always 1 for a live agent) the line adds R-bar = 5 again: 5 + 0 + 5 = 10.
    verdict = get_claim("lem-4-ii-proof-combination").check(_line())
    assert not verdict.holds
    assert (verdict.witness.left, verdict.witness.right) == ("10", "5")
    assert verdict.witness.indices == {"s": 1, "g": 0, "a": RIGHT}
    assert get_claim("lem-4-ii").check(_line()).holds


@pytest.mark.parametrize("claim_id", ["lem-2-i", "lem-2-ii", "lem-3-i", "lem-3-ii", "lem-4-i", "lem-4-ii",
                                      "lem-4-ii-proof-combination"])
def test_float_solutions_give_the_exact_verdicts(claim_id):
    # Regression: lem-2 compared exact per-agent sums with float values by equality and failed in float mode.
    claim = get_claim(claim_id)
    for inst in named_for(claim.instance_kind):
        exact = claim.check(named_context(inst, claim.instance_kind))
        approx = claim.check(named_context(inst, claim.instance_kind, "float"))
        assert exact.holds == approx.holds, (claim_id, inst.name, approx.witness)


def test_skewed_policy_stays_proper_when_agent_0_earns_on_a_cycle():
    # Regression (found by --thorough): tripling *all* of agent 0's rewards turned the loop at (0, 0),
    # team reward +1 - 2 = -1, into a non-negative cycle 3 - 2 = +1, and the skewed world was invalid.
    # Only costs are tripled now: the loop stays negative and the check runs.
    world = World.from_tables(
        name="earning-loop", local_states=[[0, 1], [0, 1]], actions=[["loop", "go"], ["loop", "go"]],
        goals=[[1], [1]], joint_states=[[0, 0], [1, 1]],
        next_state=[[0, 1, 1, 1], [1, 1, 1, 1]],
        background_reward=[[[1, -2], [-1, -1], [-1, -1], [-1, -1]], [[0, 0]] * 4],
    )
    ctx = Context(world, Task.from_rewards(world, [[0], [0]]), Task.from_rewards(world, [[1], [1]]))
    for claim_id in ("lem-2-i", "lem-2-ii", "lem-4-ii"):
        verdict = get_claim(claim_id).check(ctx)
        assert verdict.holds and verdict.checked > 0, (claim_id, verdict.witness)
