"""The test kit (golemm_verify.interfaces.testing): its assertions pass on right answers, fail on wrong ones with the
worst entry named, and our own float solver is checked through it on generated worlds."""

from __future__ import annotations

import re
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings

from golemm_verify import Task
from golemm_verify.core.diameter import default_penalty
from golemm_verify.core.errors import GolemmError
from golemm_verify.core.rewards import task_reward
from golemm_verify.core.solve import solve_task, solve_wvf
from golemm_verify.core.worlds import ring_world
from golemm_verify.interfaces.testing import assert_matches_oracle, assert_policy_optimal, instances, worlds

# One agent, 3-cell ring, goal cell 0 worth 5, step -1 (derived in tests/test_compare.py):
HAND_Q = [[3, 3, 5], [4, 3, 3], [3, 4, 3], [0, 0, 0]]


def ring1():
    world = ring_world(n_agents=1, ring_size=3, goals=((0,),))
    return world, Task.from_rewards(world, [[5]], name="reach-0")


def test_exact_fractions_pass_and_one_wrong_entry_is_named():
    world, task = ring1()
    exact = np.array([[Fraction(x) for x in row] for row in HAND_Q], dtype=object)
    assert assert_matches_oracle(world, exact, task=task).ok
    exact[2, 1] = Fraction(9, 2)
    message = ("Q_M(s, a) of task 'reach-0' differs from the oracle at s=[[2, false]], a=[\"RIGHT\"]: "
               "yours 9/2, exact 4 (|error| 0.5); values FAIL (1 of 12 entries beyond the tolerance) at atol=0, rtol=0")
    with pytest.raises(AssertionError, match=re.escape(message)):
        assert_matches_oracle(world, exact, task=task)


def test_float_tolerance():
    world, task = ring1()
    q = np.array(HAND_Q, dtype=float) + 1e-12
    with pytest.raises(AssertionError, match="beyond the tolerance.* at atol=0, rtol=0"):
        assert_matches_oracle(world, q, task=task)
    assert_matches_oracle(world, q, task=task, atol=1e-9)


def test_policy_assertion_names_the_worst_start_and_both_values():
    world, task = ring1()
    assert_policy_optimal(world, [2, 0, 1, 0], task=task)
    # RIGHT at (1,F): -1 (to 2,F), RIGHT -1 (to 0,F), WAIT +5 = 3 instead of 4.
    message = ("the policy of task 'reach-0': policy FAIL (1 of 3 live starts lose return); worst from "
               "s=[[1, false]]: return 3 instead of V* = 4 (lost 1); its action there [\"RIGHT\"] is not optimal "
               "(optimal: [\"LEFT\"])")
    with pytest.raises(AssertionError, match=re.escape(message)):
        assert_policy_optimal(world, [2, 1, 1, 0], task=task)


def test_wvf_tables_and_world_policies():
    world = ring_world(n_agents=2, ring_size=3, goals=((0, 2), (1,)))
    task = Task.from_rewards(world, [[1, 3], [2]])
    penalty = default_penalty(world, task)
    wvf = solve_wvf(world, task, penalty, arithmetic="float")
    assert_matches_oracle(world, wvf.q, task=task, atol=1e-9)
    wrong = wvf.q.copy()
    wrong[0, 1, 0] += 1
    where = r's=\[\[0, false\], \[0, false\]\], g=\[\[2, true\], \[1, true\]\], a=\["LEFT", "LEFT"\]'
    with pytest.raises(AssertionError, match=r"Q-bar_M\(s, g, a\) of task '' differs from the oracle at " + where):
        assert_matches_oracle(world, wrong, task=task, atol=1e-9)
    policy = np.argmax(wvf.optimal_action_mask, axis=2)
    assert_policy_optimal(world, policy, task=task)
    with pytest.raises(GolemmError, match="has shape"):
        assert_matches_oracle(world, wvf.q[:, :1], task=task, kind="wvf")


@settings(max_examples=25)
@given(instances(max_agents=2))
def test_our_float_solver_through_the_kit(inst):
    q = solve_task(inst.world, inst.task, arithmetic="float").q
    assert_matches_oracle(inst.world, q, task=inst.task, atol=1e-9, rtol=1e-9, kind="q")
    assert_policy_optimal(inst.world, np.argmax(q, axis=1), task=inst.task, atol=1e-9, rtol=1e-9)


@settings(max_examples=15)
@given(worlds(max_agents=2))
def test_a_planted_off_by_one_learner_is_caught(world):
    """A 'learner' that forgets the step cost of the first step is always rejected (on worlds with a live state)."""
    task = Task.background(world)
    q = solve_task(world, task, arithmetic="float").q.copy()
    live = ~world.all_terminated
    q[live] -= 1
    if not live.any():
        assert_matches_oracle(world, q, task=task, kind="q")
        return
    with pytest.raises(AssertionError, match="differs from the oracle"):
        assert_matches_oracle(world, q, task=task, atol=1e-9, kind="q")


def test_a_third_party_tabular_learner(golemm_grid):
    """The pytest plugin's fixture and the kit, as another project would use them."""
    world, task = golemm_grid.world, golemm_grid.tasks[0]
    numerators, den = task_reward(world, task)  # the team reward R_M(s, a, P(s, a)), scaled to integers
    reward = np.asarray(numerators, dtype=float) / den
    q = np.full((world.n_states, world.n_actions), -np.inf)
    for _ in range(world.n_states + 1):  # synchronous Q-value iteration from -inf, undiscounted
        q = reward + np.where(world.all_terminated[world.next_state], 0, q.max(axis=1)[world.next_state])
    assert_matches_oracle(world, q, task=task, atol=1e-9)
    assert_policy_optimal(world, np.argmax(q, axis=1), task=task, atol=1e-9)


def test_plugin_fixtures_give_the_named_instances(golemm_instance, golemm_ring):
    assert golemm_ring.world.n_agents == 2 and [t.name for t in golemm_ring.tasks] == ["M1", "M2"]
    assert golemm_instance("tie-1x3").world.n_states == 3
