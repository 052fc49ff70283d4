"""core/inference.py: Theorem 5's zero-shot inference and the goal-subset condition, once (issue 17).

The expected values come from the exact solver of the *new* task (Theorem 5 in its proof form holds,
``thm-5-proof``), from the claims' building blocks composed by hand, and from the learner's storage plan
(an independent reading of "the live agents' goals"), never from the function under test.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from golemm_verify.claims.generalisation import inferred_wvf
from golemm_verify.claims.runner import context_strategy
from golemm_verify.core import inference
from golemm_verify.core.inference import (
    goal_reward_shift,
    goal_subset_suffices,
    indicator,
    reward_shift,
    zero_shot_table,
    zero_shot_values,
)
from golemm_verify.core.reachability import JOINT, reachable_joint_goals

FEW = settings(max_examples=25, deadline=None, database=None, derandomize=True,
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@FEW
@given(context_strategy("general"))
def test_proof_form_infers_the_new_tasks_optimal_values_exactly(ctx):
    """Theorem 5 (proof form): ``max_g`` of the corrected ``Q-bar*_M1`` is ``Q*_M2``, exactly."""
    got = zero_shot_values(ctx.world, ctx.task, ctx.other_task, ctx.wvf.q)
    assert got.dtype == object and all(isinstance(x, Fraction) for x in got.ravel())
    assert (got == ctx.other_task_solution.q).all()


@FEW
@given(context_strategy("general"))
def test_claims_proof_form_is_the_cores_and_equals_its_building_blocks(ctx):
    """The claims' proof-form ``inferred_wvf`` is the core's table, which equals the blocks composed by hand."""
    world = ctx.world
    table = zero_shot_table(world, ctx.task, ctx.other_task, ctx.wvf.q)
    assert (inferred_wvf(ctx, sign=+1, at="s", live=True) == table).all()
    by_hand = ctx.wvf.q + reward_shift(goal_reward_shift(world, ctx.task, ctx.other_task),
                                       indicator(world, at="s", live=True))
    assert (by_hand == table).all()
    # the printed sign is the same blocks with the shift negated
    flipped = ctx.wvf.q + reward_shift(-goal_reward_shift(world, ctx.task, ctx.other_task), indicator(world))
    assert (inferred_wvf(ctx, sign=-1, at="s", live=True) == flipped).all()


@FEW
@given(context_strategy("general"), st.integers(0, 2**32 - 1))
def test_float_tables_are_corrected_as_float_plus_fraction(ctx, seed):
    """Floats: the exact shift rounded once, then added (``float + Fraction``), bit for bit; the max likewise."""
    world = ctx.world
    noisy = np.array([float(x) for x in ctx.wvf.q.ravel()]).reshape(ctx.wvf.q.shape)
    noisy = noisy + np.random.default_rng(seed).normal(size=noisy.shape) * 1e-3
    shift = reward_shift(goal_reward_shift(world, ctx.task, ctx.other_task), indicator(world))
    expected = np.array([a + b for a, b in zip(noisy.ravel(), shift.ravel(), strict=True)]).reshape(noisy.shape)
    table = zero_shot_table(world, ctx.task, ctx.other_task, noisy)
    assert table.dtype == np.float64 and np.array_equal(table, expected)
    assert np.array_equal(zero_shot_values(world, ctx.task, ctx.other_task, noisy), expected.max(axis=1))


def _suffices_by_storage_plan(world, keep: np.ndarray) -> bool:
    """The learner's former test: every needed ``(s, live agents' goals)`` row is a row of a kept goal."""
    from golemm_verify.learning.storage import storage_plan

    if not keep.any():
        return False
    needed = reachable_joint_goals(world, JOINT).any(axis=1)
    row = storage_plan(world, termination=True, homogeneity=False).row
    for s in np.flatnonzero(~world.all_terminated):
        covered = set(row[s, keep].tolist())
        if any(int(r) not in covered for r in row[s, needed[s]]):
            return False
    return True


@FEW
@given(context_strategy("general"), st.data())
def test_goal_subset_condition_agrees_with_the_storage_plan_and_makes_the_max_exact(ctx, data):
    world = ctx.world
    keep = np.array(data.draw(st.lists(st.booleans(), min_size=world.n_joint_goals,
                                       max_size=world.n_joint_goals)), dtype=bool)
    suffices = goal_subset_suffices(world, keep)
    assert suffices == _suffices_by_storage_plan(world, keep)
    assert suffices == goal_subset_suffices(world, np.flatnonzero(keep))  # mask and indices agree
    if suffices:  # Lemma 1 with Theorem 6: the max over the subset is the max over every joint goal
        sub = zero_shot_values(world, ctx.task, ctx.other_task, ctx.wvf.q, np.flatnonzero(keep))
        assert (sub == ctx.other_task_solution.q).all()


def test_goal_subset_condition_refuses_a_subset_missing_a_reachable_goal():
    """One agent, two goals both reachable from the start: keeping either alone does not suffice."""
    from golemm_verify.core.worlds import ring_world

    world = ring_world(n_agents=1, ring_size=4, goals=((0, 2),))
    assert goal_subset_suffices(world, np.array([True, True]))
    assert not goal_subset_suffices(world, np.array([True, False]))
    assert not goal_subset_suffices(world, np.array([False, False]))
    assert inference.left_out_reachable(world, np.array([0])).tolist() == [False, True]


def test_indicator_names_a_bad_reading():
    from golemm_verify.core.worlds import ring_world

    with pytest.raises(ValueError, match="at must be 's' or 'next'"):
        indicator(ring_world(n_agents=1, ring_size=3, goals=((0,),)), at="s'")


def test_float_shift_is_summed_exactly_then_rounded_once():
    """Non-dyadic goal rewards: ``1/10 + 2/10`` summed exactly is 0.3, summed as floats 0.30000000000000004."""
    from golemm_verify.core.world import Task
    from golemm_verify.core.worlds import ring_world

    world = ring_world(n_agents=2, ring_size=3, goals=((0,), (0,)))
    m1 = Task.from_rewards(world, [[0], [0]])
    m2 = Task.from_rewards(world, [[Fraction(1, 10)], [Fraction(2, 10)]])
    zeros = np.zeros((world.n_states, world.n_joint_goals, world.n_actions))
    both_live = (~world.terminated).all(axis=1)
    assert both_live.any()
    got = zero_shot_values(world, m1, m2, zeros)
    assert (got[both_live] == 0.3).all()
