"""Tests of the world builders: ring (Figure 1), grid (Section 4), random worlds (Section 2)."""

from __future__ import annotations

import itertools
from fractions import Fraction

import numpy as np
import pytest

from golemm_verify.core.errors import (
    GolemmError,
    InvalidTaskError,
    MalformedWorldError,
    NonNegativeCycleError,
    NoTerminationError,
    WorldTooLargeError,
)
from golemm_verify.core.world import Task, build_world, can_terminate
from golemm_verify.core.worlds import (
    GRID_ACTIONS,
    RING_ACTIONS,
    grid_joint_state_count,
    grid_task,
    grid_world,
    random_goal_cells,
    random_world,
    resolve_moves,
    ring_world,
)
from golemm_verify.core.worlds.grid import free_cells


# ====================================================================== helpers
def step(world, labels, actions):
    """Labels of the joint state reached from ``labels`` under the joint action ``actions``."""
    s = world.state_index(labels)
    a = world.action_index(actions)
    return world.state_label(int(world.next_state[s, a]))


def reward(world, labels, actions):
    s = world.state_index(labels)
    a = world.action_index(actions)
    return tuple(world.background_reward[s, a])


def cells_of(labels):
    """The cell of every agent: ``(x, y)`` for grids, ``cell`` for rings."""
    return [tuple(ls[:-1]) for ls in labels]


def reference_resolve(cells, targets):
    """Straight-line Python restatement of the conflict rule (simultaneous rounds)."""
    final = list(targets)
    while True:
        revert = []
        for i in range(len(cells)):
            if final[i] == cells[i]:
                continue
            for j in range(len(cells)):
                shared = j != i and final[j] == final[i]
                swap = j != i and final[i] == cells[j] and final[j] == cells[i]
                if shared or swap:
                    revert.append(i)
                    break
        if not revert:
            return final
        for i in revert:
            final[i] = cells[i]


def reference_grid(width, height, goals, n_agents, walls=(), step_reward="-0.01"):
    """The grid world through build_world with a scalar Python step (slow, independent)."""
    walls = set(walls)
    cells = free_cells(width, height, walls)
    local = [(x, y, False) for x, y in cells] + [(x, y, True) for x, y in goals]
    moves = {"N": (0, -1), "E": (1, 0), "S": (0, 1), "W": (-1, 0), "STAY": (0, 0)}
    r = Fraction(step_reward)

    def proposal(ls, act):
        x, y, done = ls
        if done:
            return ls
        if act == "STAY":
            return (x, y, True) if (x, y) in goals else ls
        nx, ny = x + moves[act][0], y + moves[act][1]
        return (nx, ny, False) if (nx, ny) in cells else ls

    def grid_step(js, ja):
        prop = [proposal(ls, act) for ls, act in zip(js, ja, strict=True)]
        final = reference_resolve([ls[:2] for ls in js], [p[:2] for p in prop])
        nxt = tuple(p if f == p[:2] else ls for ls, p, f in zip(js, prop, final, strict=True))
        return nxt, [0 if ls[2] else r for ls in js]

    return build_world(
        name="reference grid",
        local_states=[local] * n_agents,
        actions=[GRID_ACTIONS] * n_agents,
        goals=[[(x, y, True) for x, y in goals]] * n_agents,
        step=grid_step,
        is_valid=lambda js: len({ls[:2] for ls in js}) == len(js),
    )


def assert_same_tables(built, reference):
    assert built.local_states == reference.local_states
    assert built.goals == reference.goals
    np.testing.assert_array_equal(built.joint_states, reference.joint_states)
    np.testing.assert_array_equal(built.next_state, reference.next_state)
    assert built.reward_denominator == reference.reward_denominator
    np.testing.assert_array_equal(built.reward_numerator, reference.reward_numerator)


# ====================================================================== sizes
def test_ring_sizes_match_the_world_doctest():
    # 3 cells (c, False) + 1 terminal state (g, True) = 4 local states per agent;
    # separate rings: joint states = 4 * 4 = 16, joint actions = 3 * 3 = 9, joint goals 1 * 1.
    w = ring_world(n_agents=2, ring_size=3, goals=((0,), (1,)))
    assert (w.n_agents, w.n_states, w.n_actions, w.n_joint_goals) == (2, 16, 9, 1)
    assert w.local_states[0] == ((0, False), (1, False), (2, False), (0, True))
    assert [w.local_states[i][w.goals[i][0]] for i in range(2)] == [(0, True), (1, True)]


def test_shared_ring_size_excludes_shared_cells():
    # Agent 0: cell 0 carries 2 local states, cells 1, 2 one each; agent 1: cell 1 carries 2.
    # 16 pairs minus the pairs on one cell: cell 0: 2*1, cell 1: 1*2, cell 2: 1*1 -> 16 - 5 = 11.
    w = ring_world(n_agents=2, ring_size=3, goals=((0,), (1,)), shared_ring=True)
    assert w.n_states == 11
    for s in range(w.n_states):
        c = cells_of(w.state_label(s))
        assert len(set(c)) == len(c)


def test_grid_3x3_two_goals_size():
    # Local states: 9 cells (x, y, False) + 2 goal states (g, True) = 11 per agent.
    # Pairs on different cells: 11^2 = 121 minus same-cell pairs
    # (7 plain cells * 1*1 + 2 goal cells * 2*2 = 15) -> 106 joint states; 5^2 = 25 joint actions.
    w = grid_world(width=3, height=3, goals=[(0, 0), (2, 2)])
    assert len(w.local_states[0]) == 11
    assert (w.n_states, w.n_actions, w.n_joint_goals) == (106, 25, 4)


def test_grid_three_agents_size():
    # 3x3, 3 goals: multiplicities m = 1 on 6 cells, 2 on 3 cells; p1 = 12, p2 = 18, p3 = 30.
    # Ordered triples on distinct cells weighted by m:
    # p1^3 - 3 p1 p2 + 2 p3 = 1728 - 648 + 60 = 1140.
    w = grid_world(width=3, height=3, goals=[(0, 0), (1, 0), (2, 0)], n_agents=3)
    assert (w.n_states, w.n_actions, w.n_joint_goals) == (1140, 125, 27)


@pytest.mark.parametrize(
    ("side", "k", "expected"),
    [
        (5, 4, 29**2 - (21 + 4 * 4)),  # 25 + 4 = 29 local states: 804
        (7, 8, 57**2 - (41 + 4 * 8)),  # 49 + 8 = 57: 3176
        (10, 8, 108**2 - (92 + 4 * 8)),  # 100 + 8 = 108: 11540
    ],
)
def test_section4_grid_sizes(side, k, expected):
    assert grid_joint_state_count(side, side, k) == expected
    if side <= 7:
        assert grid_world(width=side, height=side, goals=k).n_states == expected


def test_random_world_is_the_full_product():
    w = random_world(n_agents=3, n_local_states=4, n_actions=2, goals_per_agent=2, seed=1)
    assert (w.n_states, w.n_actions, w.n_joint_goals) == (4**3, 2**3, 2**3)


# ====================================================================== conflict rule
def test_resolve_moves_cases():
    assert resolve_moves([0, 2], [1, 1]).tolist() == [0, 2]  # shared target: both stay
    assert resolve_moves([0, 1], [1, 0]).tolist() == [0, 1]  # swap
    assert resolve_moves([0, 1], [1, 2]).tolist() == [1, 2]  # following
    assert resolve_moves([0, 1, 2, 3], [1, 2, 3, 0]).tolist() == [1, 2, 3, 0]  # rotation
    # A and B clash on 5; C followed A; reverting A makes C's target occupied: C stays too.
    assert resolve_moves([0, 2, 1], [5, 5, 0]).tolist() == [0, 2, 1]


def test_resolve_moves_agrees_with_reference_on_random_inputs():
    rng = np.random.default_rng(7)
    for _ in range(500):
        n = int(rng.integers(1, 6))
        cells = rng.choice(8, size=n, replace=False)
        targets = np.where(rng.random(n) < 0.3, cells, rng.integers(8, size=n))
        expected = reference_resolve(cells.tolist(), targets.tolist())
        assert resolve_moves(cells, targets).tolist() == expected


def test_resolve_moves_is_vectorised_and_broadcasts():
    cells = np.array([[0, 2], [0, 1]])
    targets = np.array([[[1, 1], [1, 3]], [[1, 0], [1, 2]]])
    out = resolve_moves(cells[:, None, :], targets)
    assert out.tolist() == [[[0, 2], [1, 3]], [[0, 1], [1, 2]]]


@pytest.fixture(scope="module")
def corridor():
    # width 3, height 1: cells (0,0) (1,0) (2,0); goals at both ends.
    return grid_world(width=3, height=1, goals=[(0, 0), (2, 0)])


def test_two_agents_targeting_one_cell_both_stay(corridor):
    js = ((0, 0, False), (2, 0, False))
    assert step(corridor, js, ("E", "W")) == js


def test_swap_is_forbidden(corridor):
    js = ((0, 0, False), (1, 0, False))
    assert step(corridor, js, ("E", "W")) == js


def test_moving_into_a_terminated_agent_is_blocked(corridor):
    js = ((0, 0, True), (1, 0, False))
    assert step(corridor, js, ("E", "W")) == js  # agent 0 is absorbed, agent 1 blocked
    assert reward(corridor, js, ("E", "W")) == (0, Fraction(-1, 100))


def test_moving_into_a_waiting_agent_is_blocked(corridor):
    js = ((0, 0, False), (1, 0, False))
    assert step(corridor, js, ("STAY", "W")) == ((0, 0, True), (1, 0, False))


def test_following_into_a_vacated_cell_is_allowed(corridor):
    js = ((0, 0, False), (1, 0, False))
    assert step(corridor, js, ("E", "E")) == ((1, 0, False), (2, 0, False))


@pytest.fixture(scope="module")
def two_rows():
    # width 4, height 2, goals on the bottom row: the top row never gets blocked.
    return grid_world(width=4, height=2, goals=[(0, 1), (1, 1), (2, 1)], n_agents=3)


def test_chain_with_blocked_head_stays(two_rows):
    js = ((1, 0, False), (2, 0, False), (3, 0, False))
    assert step(two_rows, js, ("E", "E", "E")) == js  # head hits the edge, the rest queue


def test_chain_with_free_head_moves(two_rows):
    js = ((0, 0, False), (1, 0, False), (2, 0, False))
    assert step(two_rows, js, ("E", "E", "E")) == ((1, 0, False), (2, 0, False), (3, 0, False))


def test_follower_of_an_agent_in_a_clash_stays(two_rows):
    # Agent 0 follows agent 1 east; agent 1 and agent 2 (from below) clash on (2, 0).
    js = ((0, 0, False), (1, 0, False), (2, 1, False))
    assert step(two_rows, js, ("E", "E", "N")) == js


def test_rotation_of_four_agents_is_allowed():
    # 2x2 grid, every cell a goal (4 agents need 4 goal cells): 4! * 2^4 = 384 joint states.
    w = grid_world(width=2, height=2, goals=[(0, 0), (1, 0), (1, 1), (0, 1)], n_agents=4)
    assert w.n_states == 384
    js = ((0, 0, False), (1, 0, False), (1, 1, False), (0, 1, False))
    assert step(w, js, ("E", "S", "W", "N")) == (
        (1, 0, False),
        (1, 1, False),
        (0, 1, False),
        (0, 0, False),
    )
    # A two-agent swap inside the square is still forbidden; the others terminate by STAY.
    after_swap = step(w, js, ("E", "W", "STAY", "STAY"))
    assert after_swap == ((0, 0, False), (1, 0, False), (1, 1, True), (0, 1, True))


def test_vectorised_grid_equals_scalar_reference():
    for args in [
        dict(width=3, height=3, goals=((0, 0), (2, 2)), n_agents=2, walls=((1, 1),)),
        dict(width=3, height=2, goals=((0, 0), (1, 0), (2, 0)), n_agents=3),
        dict(width=4, height=1, goals=((3, 0), (0, 0)), n_agents=2),
    ]:
        built = grid_world(**args)
        assert_same_tables(built, reference_grid(**args))


# ====================================================================== grid dynamics
def test_stay_at_goal_terminates_and_is_absorbing(corridor):
    js = ((0, 0, False), (2, 0, False))
    done = step(corridor, js, ("STAY", "STAY"))
    assert done == ((0, 0, True), (2, 0, True))
    s = corridor.state_index(done)
    assert corridor.all_terminated[s]
    for a in range(corridor.n_actions):
        assert int(corridor.next_state[s, a]) == s
        assert all(r == 0 for r in corridor.background_reward[s, a])


def test_entering_a_goal_cell_does_not_terminate(corridor):
    js = ((1, 0, False), (2, 0, True))
    nxt = step(corridor, js, ("W", "STAY"))
    assert nxt == ((0, 0, False), (2, 0, True))
    assert not corridor.terminated[corridor.state_index(nxt), 0]


def test_stay_off_goal_costs_the_step_reward(corridor):
    js = ((1, 0, False), (2, 0, False))
    assert step(corridor, js, ("STAY", "W")) == js
    assert reward(corridor, js, ("STAY", "W")) == (Fraction(-1, 100), Fraction(-1, 100))


def test_termination_happens_only_by_stay_at_a_goal():
    w = grid_world(width=3, height=3, goals=[(0, 0), (2, 2)])
    stay = GRID_ACTIONS.index("STAY")
    s_idx, a_idx, i_idx = np.nonzero(w.terminates_at >= 0)
    assert len(s_idx)
    for s, a, i in zip(s_idx, a_idx, i_idx, strict=True):
        assert w.joint_actions[a, i] == stay
        assert w.state_label(s)[i][:2] in {(0, 0), (2, 2)}


def test_walls_and_edges_block():
    w = grid_world(width=3, height=3, goals=[(0, 0), (2, 2)], walls=[(1, 1)])
    assert all(ls[:2] != (1, 1) for ls in w.local_states[0])
    assert len(w.local_states[0]) == 8 + 2
    js = ((1, 0, False), (0, 1, False))
    assert step(w, js, ("S", "E")) == js  # both into the wall
    assert step(w, js, ("N", "W")) == js  # both off the grid


def test_walls_can_make_a_world_invalid():
    # The wall column cuts (0, 0) off from both goals.
    with pytest.raises(NoTerminationError, match="terminates every agent"):
        grid_world(width=3, height=2, goals=[(2, 0), (2, 1)], walls=[(1, 0), (1, 1)])


def test_terminated_agent_blocking_a_corridor_is_caught():
    # In a 1-wide corridor a terminated agent at (1, 0) cuts (2, 0) off from goal (0, 0).
    with pytest.raises(NoTerminationError, match=r"\(1, 0, True\)"):
        grid_world(width=5, height=1, goals=[(0, 0), (1, 0)])


def test_goal_order_and_random_goals():
    w = grid_world(width=4, height=4, goals=[(3, 3), (0, 0), (2, 1)])
    assert [w.local_states[0][g] for g in w.goals[0]] == [(3, 3, True), (0, 0, True), (2, 1, True)]
    cells = random_goal_cells(4, 4, 3, walls=[(0, 0)], seed=5)
    assert len(set(cells)) == 3 and (0, 0) not in cells
    assert cells == random_goal_cells(4, 4, 3, walls=[(0, 0)], seed=5)
    wr = grid_world(width=4, height=4, goals=3, walls=[(0, 0)], seed=5)
    assert [wr.local_states[0][g][:2] for g in wr.goals[0]] == list(cells)
    draws = {random_goal_cells(6, 6, 4, seed=s) for s in range(10)}
    assert len(draws) > 1


def test_grid_rewards_are_exact_for_every_spelling():
    for r in ("-0.01", -0.01, Fraction(-1, 100), "-1/100"):
        w = grid_world(width=2, height=1, goals=[(0, 0), (1, 0)], step_reward=r)
        assert set(np.unique(w.reward_numerator).tolist()) == {-1, 0}
        assert w.reward_denominator == 100


def test_grid_is_homogeneous():
    w = grid_world(width=3, height=3, goals=2)
    assert w.homogeneous
    assert w.local_states[0] == w.local_states[1] and w.goals[0] == w.goals[1]


def test_grid_build_is_fast_enough_for_section4():
    import time

    start = time.perf_counter()
    w = grid_world(width=10, height=10, goals=8)
    assert w.n_states == 11540
    assert time.perf_counter() - start < 20  # measured ~1 s; generous bound against slow CI


# ====================================================================== tasks
def test_grid_task_mask_and_sequence_agree():
    w = grid_world(width=3, height=3, goals=[(0, 0), (2, 2), (1, 0)])
    by_mask = grid_task(w, 0b101)
    by_flags = grid_task(w, [True, False, True])
    assert by_mask.goal_reward == by_flags.goal_reward
    assert by_mask.goal_reward == ((Fraction(10), Fraction(-10), Fraction(10)),) * 2
    assert isinstance(by_mask, Task) and by_mask.name == "desirable=101"
    assert grid_task(w, 0, reward="1/2", name="bad").goal_reward[1] == (Fraction(-1, 2),) * 3


@pytest.mark.parametrize(
    ("desirable", "match"),
    [
        (8, r"bitmask 8 must lie in 0\.\.7"),
        (-1, r"bitmask -1"),
        ([True, False], r"one flag per goal \(3\), got 2"),
        (["yes", True, False], r"must be bools, got 'yes'"),
        ("101", r"bitmask or a sequence of bools, got '101'"),
    ],
)
def test_grid_task_errors(desirable, match):
    w = grid_world(width=3, height=3, goals=[(0, 0), (2, 2), (1, 0)])
    with pytest.raises(InvalidTaskError, match=match):
        grid_task(w, desirable)


def test_grid_task_rejects_negative_magnitude_and_unshared_goals():
    w = grid_world(width=3, height=3, goals=[(0, 0), (2, 2)])
    with pytest.raises(InvalidTaskError, match="must be >= 0, got -10"):
        grid_task(w, 1, reward=-10)
    with pytest.raises(InvalidTaskError, match="share one goal list"):
        grid_task(ring_world(goals=((0,), (1,))), 1)


# ====================================================================== ring
def test_ring_termination_only_by_wait_at_goal():
    w = ring_world(n_agents=2, ring_size=5, goals=((0, 3), (2,)))
    wait = RING_ACTIONS.index("WAIT")
    live = ~w.terminated
    for s in range(w.n_states):
        labels = w.state_label(s)
        for a in range(w.n_actions):
            for i in range(2):
                cell, done = labels[i]
                waits_at_goal = (
                    not done and w.joint_actions[a, i] == wait and cell in ((0, 3), (2,))[i]
                )
                assert (w.terminates_at[s, a, i] >= 0) == waits_at_goal
                if live[s, i] and not waits_at_goal:
                    assert w.background_reward[s, a, i] == -1


def test_ring_moves_wrap_and_rings_are_separate():
    w = ring_world(n_agents=2, ring_size=5)  # default goals: cells 0 and 2
    assert [w.local_states[i][w.goals[i][0]] for i in range(2)] == [(0, True), (2, True)]
    js = ((0, False), (0, False))  # separate rings: both may stand on cell 0
    assert step(w, js, ("LEFT", "RIGHT")) == ((4, False), (1, False))
    assert step(w, js, ("WAIT", "WAIT")) == ((0, True), (0, False))
    assert w.n_states == 6 * 6 and w.homogeneous is False


def test_ring_homogeneous_only_with_equal_goal_sets():
    assert ring_world(goals=((1, 3), (3, 1))).homogeneous
    assert ring_world(goals=((1, 3), (3, 1)), shared_ring=True).homogeneous
    assert not ring_world(goals=((1,), (3,))).homogeneous


def test_shared_ring_has_no_collisions_and_no_swaps():
    w = ring_world(n_agents=2, ring_size=4, goals=((0,), (2,)), shared_ring=True)
    for s in range(w.n_states):
        for a in range(w.n_actions):
            c = cells_of(w.state_label(int(w.next_state[s, a])))
            assert c[0] != c[1]
    assert step(w, ((0, False), (1, False)), ("RIGHT", "LEFT")) == ((0, False), (1, False))
    assert step(w, ((0, False), (2, False)), ("RIGHT", "LEFT")) == ((0, False), (2, False))
    assert step(w, ((0, False), (1, False)), ("RIGHT", "RIGHT")) == ((1, False), (2, False))
    assert step(w, ((1, False), (2, True)), ("RIGHT", "LEFT")) == ((1, False), (2, True))


def test_full_shared_ring_may_rotate():
    w = ring_world(n_agents=3, ring_size=3, goals=((0, 1, 2),) * 3, shared_ring=True)
    js = ((0, False), (1, False), (2, False))
    assert step(w, js, ("RIGHT",) * 3) == ((1, False), (2, False), (0, False))


def test_shared_ring_conflicts_cascade():
    ring = ring_world(n_agents=3, ring_size=4, goals=((0, 1, 2, 3),) * 3, shared_ring=True)
    js = ((0, False), (1, False), (3, False))
    # 1 -> 2 and 3 -> 2 clash, so both stay; then 0 -> 1 targets an occupied cell: it stays too.
    assert step(ring, js, ("RIGHT", "RIGHT", "LEFT")) == js


def test_shared_ring_with_three_agents_is_refused_by_validation():
    with pytest.raises(NoTerminationError, match="no proper joint policy"):
        ring_world(n_agents=3, ring_size=6, shared_ring=True)


# ====================================================================== random worlds
@pytest.mark.parametrize("coupled", [True, False])
def test_random_worlds_are_valid_for_many_seeds(coupled):
    for seed in range(40):
        w = random_world(
            n_agents=2 + seed % 2,
            n_local_states=2 + seed % 4,
            n_actions=1 + seed % 3,
            goals_per_agent=1 + seed % 2,
            coupled=coupled,
            seed=seed,
        )
        assert can_terminate(w).all()
        # Joint action (a0, ..., a0) terminates everyone within |S^i| - |G^i| steps.
        s = np.arange(w.n_states)
        for _ in range(len(w.local_states[0])):
            s = w.next_state[s, 0]
        assert w.all_terminated[s].all()
        live = ~w.terminated[:, None, :] & (w.terminates_at < 0)
        assert (np.asarray(w.reward_numerator)[np.broadcast_to(live, live.shape)] < 0).all()


def test_random_world_is_deterministic_per_seed():
    a, b = random_world(seed=11), random_world(seed=11)
    np.testing.assert_array_equal(a.next_state, b.next_state)
    np.testing.assert_array_equal(a.reward_numerator, b.reward_numerator)
    assert a.goals == b.goals
    tables = {random_world(seed=s).next_state.tobytes() for s in range(10)}
    assert len(tables) > 1


def test_random_world_coupling():
    w = random_world(n_agents=2, n_local_states=4, n_actions=3, seed=2, coupled=True)
    u = random_world(n_agents=2, n_local_states=4, n_actions=3, seed=2, coupled=False)

    def depends_on_other(world):
        nxt0 = world.joint_states[world.next_state][:, :, 0]  # agent 0's next local state
        for s, (a0, a1, b1) in itertools.product(
            range(world.n_states), itertools.product(range(3), repeat=3)
        ):
            if nxt0[s, 3 * a0 + a1] != nxt0[s, 3 * a0 + b1]:
                return True
        return False

    assert depends_on_other(w)
    assert not depends_on_other(u)


def test_random_world_reward_choices_are_exact():
    w = random_world(seed=4, reward_choices=(-0.5, "-1/3"))
    assert w.reward_denominator == 6
    assert set(np.unique(w.reward_numerator).tolist()) <= {-3, -2, 0}


# ====================================================================== errors
@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        (dict(width=0), MalformedWorldError, r"width must be >= 1, got 0"),
        (dict(height=2.5), MalformedWorldError, r"height must be an integer, got 2\.5"),
        (dict(n_agents=0), MalformedWorldError, r"n_agents must be >= 1, got 0"),
        (
            dict(goals=[(5, 0), (0, 0)]),
            MalformedWorldError,
            r"goal \(5, 0\) lies outside the 5x5 grid",
        ),
        (
            dict(goals=[(1, 1), (0, 0)], walls=[(1, 1)]),
            MalformedWorldError,
            r"goal \(1, 1\) is a wall",
        ),
        (dict(goals=[(1, 1), (1, 1)]), MalformedWorldError, r"goal \(1, 1\) is listed twice"),
        (dict(goals=["ab", (0, 0)]), MalformedWorldError, r"pair of integers, got 'ab'"),
        (dict(goals=[]), MalformedWorldError, r"at least one cell"),
        (dict(goals=30), MalformedWorldError, r"cannot place 30 goals on the 25 free cells"),
        (dict(goals=True), MalformedWorldError, r"got True"),
        (dict(walls=[(9, 9)]), MalformedWorldError, r"wall \(9, 9\) lies outside"),
        (
            dict(width=2, height=1, n_agents=3),
            MalformedWorldError,
            r"3 agents do not fit on the 2 free",
        ),
        (dict(goals=1), NoTerminationError, r"1 goal\(s\) cannot terminate 2 agents"),
        (dict(step_reward=0), NonNegativeCycleError, r"step_reward must be < 0 .* got 0"),
        (dict(step_reward="0.5"), NonNegativeCycleError, r"got '0\.5' = 1/2"),
        (
            dict(step_reward="lots"),
            MalformedWorldError,
            r"step_reward must be a rational number, got 'lots'",
        ),
        (dict(seed=None), MalformedWorldError, r"seed .* must be an integer, got None"),
        (
            dict(width=10, height=10, goals=8, max_joint_states=10_000),
            WorldTooLargeError,
            r"11,540 joint states exceed the limit of 10,000",
        ),
    ],
)
def test_grid_errors(kwargs, error, match):
    with pytest.raises(error, match=match):
        grid_world(**kwargs)


def test_too_large_grid_is_refused_before_enumeration():
    # 4 agents on 30x30 would need ~6.6e11 joint states: refusal must be instant.
    with pytest.raises(WorldTooLargeError, match="GiB"):
        grid_world(width=30, height=30, goals=8, n_agents=4)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        (dict(ring_size=0), MalformedWorldError, r"ring_size must be >= 1, got 0"),
        (dict(n_agents=True), MalformedWorldError, r"n_agents must be an integer, got True"),
        (dict(goals=((0,),)), MalformedWorldError, r"each of the 2 agents, got 1"),
        (
            dict(goals=((0,), (7,))),
            MalformedWorldError,
            r"agent 1's goal 7 is not a cell of the ring 0\.\.4",
        ),
        (
            dict(goals=((0,), ())),
            MalformedWorldError,
            r"agent 1's goals must be a non-empty sequence",
        ),
        (dict(goals=((0, 0), (1,))), MalformedWorldError, r"agent 0 lists a goal cell twice"),
        (dict(goals="01"), MalformedWorldError, r"sequence of per-agent goal cells, got '01'"),
        (dict(step_reward=1), NonNegativeCycleError, r"step_reward must be < 0"),
        (
            dict(n_agents=6, shared_ring=True),
            MalformedWorldError,
            r"6 agents do not fit on one shared ring of 5",
        ),
        (
            dict(ring_size=3000, max_joint_states=1000),
            WorldTooLargeError,
            r"exceed the limit of 1,000",
        ),
    ],
)
def test_ring_errors(kwargs, error, match):
    with pytest.raises(error, match=match):
        ring_world(**kwargs)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        (dict(n_local_states=0), MalformedWorldError, r"n_local_states must be >= 1, got 0"),
        (
            dict(goals_per_agent=4),
            MalformedWorldError,
            r"goals_per_agent=4 exceeds n_local_states=3",
        ),
        (dict(reward_choices=()), MalformedWorldError, r"at least one"),
        (
            dict(reward_choices=("-1", "0")),
            NonNegativeCycleError,
            r"every reward choice must be < 0 .* got '0'",
        ),
        (dict(reward_choices=("x",)), MalformedWorldError, r"rational number, got 'x'"),
        (dict(coupled="yes"), MalformedWorldError, r"coupled must be a bool, got 'yes'"),
        (dict(seed=-1), MalformedWorldError, r"seed .* must be >= 0, got -1"),
        (
            dict(n_agents=8, n_local_states=10, max_joint_states=1000),
            WorldTooLargeError,
            r"100,000,000",
        ),
    ],
)
def test_random_world_errors(kwargs, error, match):
    with pytest.raises(error, match=match):
        random_world(**kwargs)


def test_every_builder_error_is_a_golemm_error():
    for call in (
        lambda: grid_world(width=-1),
        lambda: ring_world(ring_size=-1),
        lambda: random_world(n_actions=0),
    ):
        with pytest.raises(GolemmError, match="must be >= 1"):
            call()


def test_check_size_counts_the_compact_tables():
    """4 agents on a 5x5 grid with 4 goals: 536,472 joint states x 625 joint actions.  Stored compactly (int32
    successors, int8 step costs, an int8 ``terminates_at`` per agent: 4 + 4 * 2 = 12 bytes per (s, a), 3.75 GiB)
    the tables fit the default 8 GiB; counted as int64 (4 + 4 * 9 = 40 bytes, 12.49 GiB) they would not."""
    from golemm_verify.core.world import check_size

    n_states, n_actions = 536_472, 625
    check_size(n_states, n_actions, 4, max_joint_states=10**6, reward_bytes=1)
    with pytest.raises(WorldTooLargeError, match=r"12\.49 GiB"):
        check_size(n_states, n_actions, 4, max_joint_states=10**6)
    with pytest.raises(WorldTooLargeError, match=r"3\.75 GiB .* over the budget of 3\.00 GiB"):
        check_size(n_states, n_actions, 4, max_joint_states=10**6, reward_bytes=1, memory_budget=3 * 2**30)


@pytest.mark.parametrize("ring_size, fits", [(53, True), (54, False)])
def test_the_ring_builder_counts_the_compact_tables_before_enumerating(monkeypatch, ring_size, fits):
    """4 agents, each on its own ring with one goal: (ring_size + 1)^4 joint states x 3^4 joint actions, stored as
    an int32 successor and, per agent, an int8 step cost and an int8 ``terminates_at``: 4 + 4 * 2 = 12 bytes per
    (s, a).  ring_size 53: 54^4 * 81 * 12 bytes = 7.70 GiB, within the default 8 GiB; 54: 55^4 * 81 * 12 = 8.28 GiB,
    refused before any local state is listed (the builder below is never reached)."""
    import golemm_verify.core.worlds.ring as ring

    n_states, n_actions = (ring_size + 1) ** 4, 3**4
    assert (n_states * n_actions * 12 <= 8 * 2**30) == fits

    class Reached(Exception):
        pass

    def builder(**kwargs):
        raise Reached

    monkeypatch.setattr(ring, "cell_world", builder)
    call = lambda: ring_world(n_agents=4, ring_size=ring_size, goals=[[0]] * 4, max_joint_states=10**8)  # noqa: E731
    if fits:
        with pytest.raises(Reached):
            call()
    else:
        with pytest.raises(WorldTooLargeError, match=r"8\.28 GiB .* over the budget of 8\.00 GiB"):
            call()
