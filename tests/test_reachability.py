"""Reachable joint goals (Lemma 1, Section 3.2), best goal matches (Definition 4) and the
readings of D (Definition 1), on hand-built worlds with hand-derived answers."""

from __future__ import annotations

import itertools
from fractions import Fraction

import numpy as np
import pytest

from golemm_verify.core.diameter import (
    D_READINGS,
    d_diameter,
    d_longest_proper_path,
    d_longest_simple_path,
    d_optimal_episode,
    d_state_count,
    default_penalty,
    diameter,
)
from golemm_verify.core.errors import GolemmError, NoTerminationError, WorldTooLargeError
from golemm_verify.core.policies import rollout_wvf
from golemm_verify.core.reachability import (
    INDIVIDUAL,
    JOINT,
    JOINT_AT_NEXT,
    REACHABILITY_READINGS,
    best_goal_matches,
    goal_matches_of_outcome,
    non_terminated_agents,
    reachable_joint_goals,
    reachable_outcomes,
)
from golemm_verify.core.rewards import penalty_bound
from golemm_verify.core.solve import solve_task, solve_wvf
from golemm_verify.core.world import RewardBounds, Task, build_world

F = Fraction


# ================================================================== worlds
def _shared_step(js, ja):
    prop = [x if x != "S" else ("B" if a == "toB" else "C") for x, a in zip(js, ja, strict=True)]
    if prop[0] == "C" and prop[1] == "C":
        prop = [old if old == "S" else p for old, p in zip(js, prop, strict=True)]
    return tuple(prop), tuple(-1 if x == "S" else 0 for x in js)


_SHARED_LOCAL = ("S", "B", "C")
_SHARED_ACTIONS = ("toB", "toC")
_SHARED_GOALS = (("B", "C"), ("B", "C"))


def _shared_valid(js):
    return js != ("C", "C")


def shared_cell_world():
    """Two agents, goals {B, C} each; cell C holds one agent.

    From S an agent moves toB or toC in one step; a move into C is blocked (the agent stays at
    S) when the other agent is at C or moves into C on the same step.  Live agents pay -1.
    Joint actions: 0=(toB,toB) 1=(toB,toC) 2=(toC,toB) 3=(toC,toC).
    """
    return build_world(
        name="shared-cell", local_states=[_SHARED_LOCAL] * 2, actions=[_SHARED_ACTIONS] * 2,
        goals=[list(g) for g in _SHARED_GOALS], step=_shared_step, is_valid=_shared_valid,
    )  # fmt: skip


def shared_task(world):
    return Task.from_rewards(world, [[1, 10], [1, 10]])  # B -> 1, C -> 10


def door_world():
    """Two agents A -> D -> G through a one-agent door (as in tests/test_solver.py); -1 per live step."""

    def step(js, ja):
        prop = []
        for x, act in zip(js, ja, strict=True):
            if x == "G" or act == "stay":
                prop.append(x)
            else:
                prop.append("D" if x == "A" else "G")
        if prop[0] == "D" and prop[1] == "D":
            prop = [old if (p == "D" and old != "D") else p for old, p in zip(js, prop, strict=True)]
        return tuple(prop), tuple(0 if x == "G" else -1 for x in js)

    return build_world(
        name="door", local_states=[("A", "D", "G")] * 2, actions=[("stay", "go")] * 2,
        goals=[["G"], ["G"]], step=step, is_valid=lambda js: js != ("D", "D"),
    )  # fmt: skip


def line3_world():
    """One agent on 0-1-2, goal 2, actions L/R (L at 0 is a self-loop), step -1."""

    def step(js, ja):
        (x,), (a,) = js, ja
        if x == 2:
            return (2,), (0,)
        return ((max(x - 1, 0),) if a == "L" else (x + 1,)), (-1,)

    return build_world(name="line3", local_states=[(0, 1, 2)], actions=[("L", "R")], goals=[[2]], step=step)


# Dead-end world: one agent, every live step -1, goal G.
#   p0 --a,b--> p1;  p1 --a--> p2, --b--> G;  p2 --a,b--> p3;  p3 --a--> d, --b--> p1;
#   d --a,b--> p3 (d's only exit is back onto the path p0 p1 p2 p3).
_DEAD_END = {
    "p0": ("p1", "p1"),
    "p1": ("p2", "G"),
    "p2": ("p3", "p3"),
    "p3": ("d", "p1"),
    "d": ("p3", "p3"),
    "G": ("G", "G"),
}


def dead_end_world():
    def step(js, ja):
        (x,), (a,) = js, ja
        nxt = _DEAD_END[x][0 if a == "a" else 1]
        return (nxt,), (0 if x == "G" else -1,)

    return build_world(
        name="dead-end", local_states=[tuple(_DEAD_END)], actions=[("a", "b")], goals=[["G"]],
        step=step,
    )  # fmt: skip


# Ring world: two heterogeneous agents on a 4-ring; agent 0's goals are cells 0 and 2, agent 1's
# are 1 and 3; moves cw / ccw / wait; equal targets, swaps and moves into an occupied cell are
# blocked.  Used only for the comparison with the naive reachability reference below.
_RING_GOALS = ((0, 2), (1, 3))
_RING_LOCAL = (0, 1, 2, 3)
_RING_ACTIONS = ("cw", "ccw", "wait")


def _ring_step(js, ja):
    live = [js[i] not in _RING_GOALS[i] for i in range(2)]
    prop = [js[i] if (not live[i] or ja[i] == "wait") else (js[i] + (1 if ja[i] == "cw" else -1)) % 4 for i in range(2)]
    blocked = prop[0] == prop[1] or (prop[0] == js[1] and prop[1] == js[0])
    new = list(js) if blocked else prop
    if not blocked:
        for i in range(2):
            if new[i] == js[1 - i] and new[1 - i] == js[1 - i]:
                new[i] = js[i]
    rewards = tuple(0 if not live[i] else (F(-1, 5) if new[i] == js[i] else F(-1, 2)) for i in range(2))
    return tuple(new), rewards


def ring_world():
    return build_world(
        name="ring4", local_states=[_RING_LOCAL] * 2, actions=[_RING_ACTIONS] * 2,
        goals=[list(g) for g in _RING_GOALS], step=_ring_step, is_valid=lambda js: js[0] != js[1],
    )  # fmt: skip


def naive_reachability(local_states, actions, goals, step, is_valid):
    """Label-level reference: G_R(s, a) per reading, and best goal matches per state."""
    n = len(local_states)
    states = [js for js in itertools.product(*local_states) if is_valid(js)]
    joint_actions = list(itertools.product(*actions))
    succ = {js: [tuple(step(js, ja)[0]) for ja in joint_actions] for js in states}

    def live(js):
        return {i for i in range(n) if js[i] not in goals[i]}

    def outcomes(start):
        seen, todo = {start}, [start]
        while todo:
            u = todo.pop()
            for v in succ[u]:
                if v not in seen:
                    seen.add(v)
                    todo.append(v)
        return {js for js in seen if not live(js)}

    joint_goals = list(itertools.product(*goals))
    gr_sets = {}
    for js in states:
        for ja, nxt in zip(joint_actions, succ[js], strict=True):
            outs = outcomes(nxt)
            for reading, agents in (
                (JOINT, live(js)),
                (INDIVIDUAL, live(js)),
                (JOINT_AT_NEXT, live(nxt)),
            ):
                if reading == INDIVIDUAL:
                    ok = {g for g in joint_goals if all(any(o[i] == g[i] for o in outs) for i in agents)}
                else:
                    ok = {g for g in joint_goals if any(all(o[i] == g[i] for i in agents) for o in outs)}
                gr_sets[reading, js, ja] = ok
    best = {
        (js, g): max(sum(o[i] == g[i] for i in range(n)) for o in outcomes(js)) for js in states for g in joint_goals
    }
    return gr_sets, best


# ================================================================== helpers
def gr(world, mask, state, action):
    """G_R(state, action) as a set of joint-goal label tuples."""
    s, a = world.state_index(state), world.action_index(action)
    return {world.joint_goal_label(g) for g in np.flatnonzero(mask[s, a])}


ALL_GOALS = set(itertools.product("BC", repeat=2))


def goal_index(world, labels):
    ks = [world.goals[i].index(world.local_states[i].index(x)) for i, x in enumerate(labels)]
    return world.joint_goal_index(ks)


# ================================================================== reachable_joint_goals
def test_shared_cell_outcomes():
    # all-terminated joint states: (B,B), (B,C), (C,B) ((C,C) is not a joint state).
    world = shared_cell_world()
    outcomes, reach = reachable_outcomes(world)
    assert {world.state_label(f) for f in outcomes} == {("B", "B"), ("B", "C"), ("C", "B")}
    from_cs = {world.state_label(f) for f, r in zip(outcomes, reach[world.state_index(("C", "S"))], strict=True) if r}
    assert from_cs == {("C", "B")}  # agent 1 can never enter C once agent 0 sits there
    from_ss = {world.state_label(f) for f, r in zip(outcomes, reach[world.state_index(("S", "S"))], strict=True) if r}
    assert from_ss == {("B", "B"), ("B", "C"), ("C", "B")}


def test_individually_but_not_jointly_reachable():
    # From s' = P((S,S), (toC,toC)) = (S,S) (both blocked) each agent alone can end at C,
    # but not both: (C,C) is individually reachable, not jointly.
    world = shared_cell_world()
    joint = reachable_joint_goals(world, JOINT)
    individual = reachable_joint_goals(world, INDIVIDUAL)
    at_next = reachable_joint_goals(world, JOINT_AT_NEXT)
    ss, both_c = ("S", "S"), ("toC", "toC")
    assert gr(world, joint, ss, both_c) == ALL_GOALS - {("C", "C")}
    assert gr(world, individual, ss, both_c) == ALL_GOALS
    assert gr(world, at_next, ss, both_c) == ALL_GOALS - {("C", "C")}


def test_agents_terminating_on_the_step_itself():
    # (S,S) with (toB,toC) goes to (B,C): both agents terminate on this step.
    # "joint"/"individual": I~ is taken at s = (S,S), so both are constrained by where they
    #   just terminated: only g = (B,C) is reachable; (C,C), (C,B), (B,B) are not.
    # "joint-at-next": I~ at s' = (B,C) is empty, so every joint goal counts as reachable.
    world = shared_cell_world()
    for reading in (JOINT, INDIVIDUAL):
        mask = reachable_joint_goals(world, reading)
        assert gr(world, mask, ("S", "S"), ("toB", "toC")) == {("B", "C")}
        assert gr(world, mask, ("S", "S"), ("toC", "toB")) == {("C", "B")}
        assert gr(world, mask, ("S", "S"), ("toB", "toB")) == {("B", "B")}
    mask = reachable_joint_goals(world, JOINT_AT_NEXT)
    for action in [("toB", "toC"), ("toC", "toB"), ("toB", "toB")]:
        assert gr(world, mask, ("S", "S"), action) == ALL_GOALS


def test_agents_already_terminated():
    # s = (C,S): I~(s) = {1}; agent 0's goal is ignored.
    #  (., toB) -> (C,B): agent 1 ends at B, so g^1 = B: {(B,B), (C,B)} under "joint" and
    #    "individual"; under "joint-at-next" I~(s') is empty -> all four.
    #  (., toC) -> blocked, s' = (C,S): agent 1 can only end at B: {(B,B), (C,B)} everywhere.
    # s = (B,S), (., toC) -> (B,C): g^1 = C: {(B,C), (C,C)} -- (C,C) counts although it is no
    #    joint state, because agent 0 has terminated.
    world = shared_cell_world()
    assert non_terminated_agents(world, world.state_index(("C", "S"))) == (1,)
    assert non_terminated_agents(world, world.state_index(("B", "C"))) == ()
    b_goal = {("B", "B"), ("C", "B")}
    for reading in (JOINT, INDIVIDUAL):
        mask = reachable_joint_goals(world, reading)
        for a0 in ("toB", "toC"):
            assert gr(world, mask, ("C", "S"), (a0, "toB")) == b_goal
            assert gr(world, mask, ("C", "S"), (a0, "toC")) == b_goal
            assert gr(world, mask, ("B", "S"), (a0, "toC")) == {("B", "C"), ("C", "C")}
            assert gr(world, mask, ("B", "S"), (a0, "toB")) == b_goal
    mask = reachable_joint_goals(world, JOINT_AT_NEXT)
    assert gr(world, mask, ("C", "S"), ("toB", "toB")) == ALL_GOALS
    assert gr(world, mask, ("C", "S"), ("toB", "toC")) == b_goal


def test_all_terminated_states_reach_every_goal():
    # No agent is constrained at an all-terminated state: G_R = G under every reading.
    world = shared_cell_world()
    for reading in REACHABILITY_READINGS:
        mask = reachable_joint_goals(world, reading)
        for state in [("B", "B"), ("B", "C"), ("C", "B")]:
            s = world.state_index(state)
            assert mask[s].all(), (reading, state)


def test_single_goal_world_reaches_its_goal_everywhere():
    # door world: the only joint goal (G,G) is the only outcome and reachable from every state.
    world = door_world()
    for reading in REACHABILITY_READINGS:
        assert reachable_joint_goals(world, reading).all()


def test_unknown_reading():
    with pytest.raises(GolemmError, match="reachability reading must be one of"):
        reachable_joint_goals(shared_cell_world(), "sometimes")


def test_singleton_shared_goal_is_not_a_valid_world():
    # The literal "both agents' ONLY goal is the one shared cell" world cannot pass validation:
    # once one agent sits on C the other can never terminate, and (S,S) cannot avoid that
    # ((toC,toC) is blocked forever, any other action puts exactly one agent on C).  With
    # singleton goal sets the only outcome is the all-at-goal state, so "individually but not
    # jointly reachable" needs a second goal (as in shared_cell_world).
    def step(js, ja):
        prop = [x if (x == "C" or a == "wait") else "C" for x, a in zip(js, ja, strict=True)]
        if prop[0] == "C" and prop[1] == "C":
            prop = [old if old == "S" else p for old, p in zip(js, prop, strict=True)]
        return tuple(prop), tuple(-1 if x == "S" else 0 for x in js)

    with pytest.raises(NoTerminationError, match=r"joint state \('S', 'S'\) terminates every agent") as info:
        build_world(
            name="one-shared-goal", local_states=[("S", "C")] * 2, actions=[("toC", "wait")] * 2,
            goals=[["C"], ["C"]], step=step, is_valid=lambda js: js != ("C", "C"),
        )  # fmt: skip
    assert info.value.witness == 0


def test_lemma1_on_shared_cell_world():
    # Lemma 1 with the "joint" reading at (S,S), penalty -120 (hand values, see test_solver.py):
    #  (toC,toC): G_R = {(B,B),(B,C),(C,B)} with Q-bar = 0, 9, 9 -> max 9 = Q*(S,S,(toC,toC)).
    #  (toB,toC): G_R = {(B,C)} with Q-bar = 11 = Q*.
    # and on every (s, a) of the world.
    world = shared_cell_world()
    task = shared_task(world)
    sol = solve_task(world, task)
    wvf = solve_wvf(world, task, -120)
    mask = reachable_joint_goals(world, JOINT)
    ss = world.state_index(("S", "S"))
    a = world.action_index(("toC", "toC"))
    assert sorted(wvf.q[ss, mask[ss, a], a]) == [0, 9, 9] and sol.q[ss, a] == 9
    a = world.action_index(("toB", "toC"))
    assert list(wvf.q[ss, mask[ss, a], a]) == [11] and sol.q[ss, a] == 11
    for s in range(world.n_states):
        for a in range(world.n_actions):
            assert max(wvf.q[s, mask[s, a], a]) == sol.q[s, a], (s, a)


_NAIVE_CASES = {
    "ring4": (ring_world, [_RING_LOCAL] * 2, [_RING_ACTIONS] * 2, _RING_GOALS, _ring_step,
              lambda js: js[0] != js[1]),
    "shared-cell": (shared_cell_world, [_SHARED_LOCAL] * 2, [_SHARED_ACTIONS] * 2, _SHARED_GOALS,
                    _shared_step, _shared_valid),
}  # fmt: skip


@pytest.mark.parametrize("name", sorted(_NAIVE_CASES))
def test_readings_and_matches_equal_naive_reference(name):
    build, local_states, actions, goals, step, is_valid = _NAIVE_CASES[name]
    world = build()
    gr_sets, best_ref = naive_reachability(local_states, actions, goals, step, is_valid)
    for reading in REACHABILITY_READINGS:
        mask = reachable_joint_goals(world, reading)
        for s in range(world.n_states):
            js = world.state_label(s)
            for a in range(world.n_actions):
                got = {world.joint_goal_label(g) for g in np.flatnonzero(mask[s, a])}
                assert got == gr_sets[reading, js, world.action_label(a)], (reading, js, a)
    best = best_goal_matches(world)
    for s in range(world.n_states):
        for g in range(world.n_joint_goals):
            assert best[s, g] == best_ref[world.state_label(s), world.joint_goal_label(g)]
    # the three readings really differ on these worlds; "joint" is the smallest
    masks = {r: reachable_joint_goals(world, r) for r in REACHABILITY_READINGS}
    assert (masks[JOINT] <= masks[INDIVIDUAL]).all() and (masks[JOINT] <= masks[JOINT_AT_NEXT]).all()
    assert (masks[JOINT] != masks[INDIVIDUAL]).any() and (masks[JOINT] != masks[JOINT_AT_NEXT]).any()


# ================================================================== best_goal_matches
def test_best_goal_matches_shared_cell():
    # max over reachable outcomes of #agents whose final goal equals the assigned one
    # (terminated agents count when they sit on their assigned goal).
    #  (S,S): outcomes (B,B),(B,C),(C,B): g=(C,C) -> 1; every other g -> 2.
    #  (C,S): outcome (C,B) only: (B,B) -> 1, (B,C) -> 0, (C,B) -> 2, (C,C) -> 1.
    #  (B,S): outcomes (B,B),(B,C): (B,B) -> 2, (B,C) -> 2, (C,B) -> 1, (C,C) -> 1.
    #  (B,C) itself: (B,B) -> 1, (B,C) -> 2, (C,B) -> 0, (C,C) -> 1.
    world = shared_cell_world()
    best = best_goal_matches(world)
    expected = {
        ("S", "S"): {("B", "B"): 2, ("B", "C"): 2, ("C", "B"): 2, ("C", "C"): 1},
        ("C", "S"): {("B", "B"): 1, ("B", "C"): 0, ("C", "B"): 2, ("C", "C"): 1},
        ("B", "S"): {("B", "B"): 2, ("B", "C"): 2, ("C", "B"): 1, ("C", "C"): 1},
        ("B", "C"): {("B", "B"): 1, ("B", "C"): 2, ("C", "B"): 0, ("C", "C"): 1},
    }
    for state, row in expected.items():
        s = world.state_index(state)
        for labels, k in row.items():
            assert best[s, goal_index(world, labels)] == k, (state, labels)
    bc = world.state_index(("B", "C"))
    assert goal_matches_of_outcome(world, bc, goal_index(world, ("C", "C"))) == 1
    assert goal_matches_of_outcome(world, bc, goal_index(world, ("C", "B"))) == 0


def test_best_goal_matches_door_and_mastery():
    # door: the only outcome is (G,G), so 2 matches everywhere.
    world = door_world()
    assert (best_goal_matches(world) == 2).all()
    # Theorem 2 (mastery) on the shared-cell world with P = -120 <= the bound -112: the greedy
    # joint world policy attains the hand-derived maximum number of matches above.
    world = shared_cell_world()
    wvf = solve_wvf(world, shared_task(world), -120)
    best = best_goal_matches(world)
    for s in range(world.n_states):
        for g in range(world.n_joint_goals):
            for tie in ("first", "last"):
                traj = rollout_wvf(wvf, s, g, tie_break=tie)
                final = world.state_index(traj.final_goal)
                assert goal_matches_of_outcome(world, final, g) == best[s, g], (s, g, tie)


# ================================================================== readings of D
def test_dead_end_world_readings_of_d():
    # Live states p0 p1 p2 p3 d: state-count = 5.
    # Longest simple path: p0 -> p1 -> p2 -> p3 -> d (4 edges; 5 of the 6 states).  It is not
    #   proper: d's only exit p3 is on the path, so a stationary policy that follows the path
    #   loops p3 -> d -> p3.  Longest proper: paths ending in G go through p1 -> G and the
    #   longest are p2 -> p3 -> p1 -> G and d -> p3 -> p1 -> G (3 edges); the other 3-edge paths
    #   p0 p1 p2 p3 and p1 p2 p3 d are improper (their ends can only re-enter the path).  So 3.
    # Diameter: shortest p0 -> d is p0 p1 p2 p3 d = 4 (no shorter route), the largest.
    # Optimal episode (terminal 0): p2 and d need 3 steps (via p3 -> p1 -> G), p0 needs 2.
    world = dead_end_world()
    assert d_state_count(world) == 5
    assert d_longest_simple_path(world) == 4
    assert d_longest_proper_path(world) == 3
    assert d_diameter(world) == 4
    wvf = solve_wvf(world, Task.from_rewards(world, [[0]]), -100)
    assert d_optimal_episode(wvf) == 3
    assert [diameter(world, r) for r in D_READINGS] == [5, 3, 4, 4]


def test_door_world_readings_of_d():
    # Live states: all but (G,G): 7.  Every non-self-loop edge moves one agent one step (each
    # agent needs 2), so simple paths have at most 4 edges, e.g. (A,A) (A,D) (A,G) (D,G) (G,G),
    # and all of them can finish: longest simple = longest proper = 4.
    # Shortest (A,A) -> (G,G) is 3 ((A,D) then (go,go) -> (D,G)): diameter 3.
    # Optimal episode: from (A,A) both optimal first actions lead to 3-step episodes: 3.
    world = door_world()
    assert [diameter(world, r) for r in D_READINGS] == [7, 4, 4, 3]
    wvf = solve_wvf(world, Task.from_rewards(world, [[3], [3]]), -100)
    assert d_optimal_episode(wvf) == 3


def test_shared_cell_readings_of_d():
    # 5 live states, but every non-self-loop edge from a live state enters an all-terminated
    # state: every path has 1 edge, the shortest distances are 1, and every episode lasts 1.
    world = shared_cell_world()
    assert [diameter(world, r) for r in D_READINGS] == [5, 1, 1, 1]
    assert d_optimal_episode(solve_wvf(world, shared_task(world), -120)) == 1


def test_line3_readings_of_d():
    # live 0, 1; 0 -> 1 -> 2 is the longest path (proper) and the shortest 0 -> 2 is 2.
    world = line3_world()
    assert [diameter(world, r) for r in D_READINGS] == [2, 2, 2, 2]
    assert d_optimal_episode(solve_wvf(world, Task.from_rewards(world, [[10]]), -100)) == 2


def test_unknown_d_reading_and_path_budget():
    world = dead_end_world()
    with pytest.raises(GolemmError, match="reading of D must be one of"):
        diameter(world, "optimal-episode")  # needs a solve: not a world-only reading
    with pytest.raises(WorldTooLargeError, match="path expansions"):
        d_longest_simple_path(world, budget=2)


# ================================================================== penalty bound
def test_penalty_bound_values():
    # n ((R_min - R_max) D + R_min):
    #   n=2, R=[-1,10], D=3:  2 (-11*3 - 1) = -68
    #   n=2, R=[-1,10], D=5:  2 (-11*5 - 1) = -112
    #   n=1, R=[-3/4,5/2], D=2:  (-13/4)*2 - 3/4 = -29/4
    #   n=3, R=[-1/2,0], D=1:  3 (-1/2 - 1/2) = -3
    assert penalty_bound(2, -1, 10, 3) == -68
    assert penalty_bound(2, -1, 10, 5) == -112
    assert penalty_bound(1, F(-3, 4), F(5, 2), 2) == F(-29, 4)
    assert penalty_bound(3, "-1/2", 0, 1) == -3


def test_default_penalty_on_hand_worlds():
    # shared cell: R_min = -1 (step), R_max = 10 (terminal), n = 2, D = 5 live states: -112;
    #   with the "diameter" reading D = 1: 2 (-11 - 1) = -24.
    # door: R = [-1, 3], D = 7: 2 (-4*7 - 1) = -58; diameter reading D = 3: 2 (-12 - 1) = -26.
    world = shared_cell_world()
    task = shared_task(world)
    assert default_penalty(world, task) == -112
    assert default_penalty(world, task, reading="diameter") == -24
    door = door_world()
    door_task = Task.from_rewards(door, [[3], [3]])
    assert default_penalty(door, door_task) == -58
    assert default_penalty(door, door_task, reading="diameter") == -26
    # explicit bounds are checked, then used: R = [-2, 10], D = 5: 2 (-12*5 - 2) = -124
    assert default_penalty(world, task, bounds=RewardBounds(-2, 10)) == -124
