"""Solver tests: hand-solved tiny worlds pinned exactly, and exact-vs-float-vs-naive agreement.

Every world here is built from a label-level step function with
:func:`golemm_verify.core.world.build_world`.  Values are derived by hand in the
comments next to the assertions; the naive reference solver at the top of the
file is a dict-based Bellman-Ford over Fractions written directly from the
paper's Section 2 / Definition 1 (it does not use ``golemm_verify.core.rewards``).
"""

from __future__ import annotations

import itertools
import re
import tracemalloc
from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import pytest

import golemm_verify.core.solve as solve_module
from golemm_verify.core.arithmetic import FLOAT_ATOL, FLOAT_RTOL, to_fraction_array
from golemm_verify.core.diameter import default_penalty
from golemm_verify.core.errors import WorldTooLargeError
from golemm_verify.core.policies import rollout_task, rollout_wvf
from golemm_verify.core.rewards import extended_team_reward, task_reward
from golemm_verify.core.solve import METHODS, solve_task, solve_wvf, wvf_memory_estimate
from golemm_verify.core.world import Task, World, build_world

F = Fraction


# ============================================================== world specs
@dataclass(frozen=True)
class Spec:
    """A world given by labels, plus one task's terminal rewards (label -> reward, per agent)."""

    name: str
    local_states: tuple
    actions: tuple
    goals: tuple
    step: Callable
    terminal: tuple
    is_valid: Callable | None = None

    @property
    def n(self) -> int:
        return len(self.local_states)

    def world(self):
        return build_world(
            name=self.name,
            local_states=self.local_states,
            actions=self.actions,
            goals=self.goals,
            step=self.step,
            is_valid=self.is_valid,
        )

    def task(self, world):
        rows = [[self.terminal[i][world.local_states[i][k]] for k in world.goals[i]] for i in range(world.n_agents)]
        return Task.from_rewards(world, rows, name=self.name)

    def states(self):
        return [js for js in itertools.product(*self.local_states) if self.is_valid is None or self.is_valid(js)]

    def joint_actions(self):
        return list(itertools.product(*self.actions))


# ---- 1. one agent, a line of 3 cells 0-1-2, goal at 2, step -1, terminal reward 10.
def _line3_step(js, ja):
    (x,), (act,) = js, ja
    if x == 2:
        return (2,), (0,)
    return ((max(x - 1, 0),) if act == "L" else (x + 1,)), (-1,)


LINE3 = Spec("line3", ((0, 1, 2),), (("L", "R"),), ((2,),), _line3_step, ({2: 10},))


# ---- 2. two agents must coordinate through a one-agent door.
# Local states A (start) -> D (door) -> G (goal); actions stay / go.  (D, D) is not a
# valid joint state: an agent moving into D is blocked (stays where it was) when the other
# agent ends up in D too.  Every live agent pays -1 per step; terminal reward 3 each.
def _door_step(js, ja):
    prop = []
    for x, act in zip(js, ja, strict=True):
        if x == "G" or act == "stay":
            prop.append(x)
        elif x == "A":
            prop.append("D")
        else:
            prop.append("G")
    if prop[0] == "D" and prop[1] == "D":
        prop = [old if (p == "D" and old != "D") else p for old, p in zip(js, prop, strict=True)]
    return tuple(prop), tuple(0 if x == "G" else -1 for x in js)


DOOR = Spec(
    "door",
    (("A", "D", "G"),) * 2,
    (("stay", "go"),) * 2,
    (("G",), ("G",)),
    _door_step,
    ({"G": 3}, {"G": 3}),
    is_valid=lambda js: js != ("D", "D"),
)


# ---- 3. one agent, line 0-1-2-3 with goals at both ends, step -1/3,
# terminal reward 5/2 at 0 and -3/4 at 3.
def _line4_step(js, ja):
    (x,), (act,) = js, ja
    if x in (0, 3):
        return (x,), (0,)
    return ((x - 1,) if act == "L" else (x + 1,)), (F(-1, 3),)


RATIONAL = Spec(
    "rational-line4",
    ((0, 1, 2, 3),),
    (("L", "R"),),
    ((0, 3),),
    _line4_step,
    ({0: F(5, 2), 3: F(-3, 4)},),
)


# ---- 4. a detour with less negative reward beats the shortest path.
# S --short(-5)--> X --> G   (2 steps)
# S --long(-1)--> Y1 --(-1)--> Y2 --> G   (3 steps); terminal reward 1.
_DETOUR_MOVES = {
    ("S", "short"): ("X", -5),
    ("S", "long"): ("Y1", -1),
    ("X", "short"): ("G", -1),
    ("X", "long"): ("G", -1),
    ("Y1", "short"): ("Y2", -1),
    ("Y1", "long"): ("Y2", -1),
    ("Y2", "short"): ("G", -1),
    ("Y2", "long"): ("G", -1),
}


def _detour_step(js, ja):
    (x,), (act,) = js, ja
    if x == "G":
        return ("G",), (0,)
    nxt, r = _DETOUR_MOVES[x, act]
    return (nxt,), (r,)


DETOUR = Spec(
    "detour",
    (("S", "X", "Y1", "Y2", "G"),),
    (("short", "long"),),
    (("G",),),
    _detour_step,
    ({"G": 1},),
)


# ---- 5. two agents, goals {B, C} each; cell C holds one agent only.  From S an agent moves
# toB or toC in one step; a move into C is blocked (the agent stays at S) when the other agent
# is at C or moves there at the same time.  Live agents pay -1; terminal B -> 1, C -> 10.
def _shared_step(js, ja):
    prop = [x if x != "S" else ("B" if act == "toB" else "C") for x, act in zip(js, ja, strict=True)]
    if prop[0] == "C" and prop[1] == "C":
        prop = [old if old == "S" else p for old, p in zip(js, prop, strict=True)]
    return tuple(prop), tuple(-1 if x == "S" else 0 for x in js)


SHARED = Spec(
    "shared-cell",
    (("S", "B", "C"),) * 2,
    (("toB", "toC"),) * 2,
    (("B", "C"), ("B", "C")),
    _shared_step,
    ({"B": 1, "C": 10}, {"B": 1, "C": 10}),
    is_valid=lambda js: js != ("C", "C"),
)


# ---- 6. two heterogeneous agents on a 4-ring (no hand values; used by the agreement checks).
# Agent 0's goals are cells 0 and 2, agent 1's are 1 and 3; moves cw/ccw/wait; equal targets,
# swaps and moves into an occupied cell are blocked.  Rewards: agent 0 -1/2 per move,
# agent 1 -2/7 per move, -1/5 for waiting or being blocked.
_RING_GOALS = ((0, 2), (1, 3))


def _ring_step(js, ja):
    live = [js[i] not in _RING_GOALS[i] for i in range(2)]
    prop = []
    for i in range(2):
        x, act = js[i], ja[i]
        if not live[i] or act == "wait":
            prop.append(x)
        else:
            prop.append((x + (1 if act == "cw" else -1)) % 4)
    blocked = prop[0] == prop[1] or (prop[0] == js[1] and prop[1] == js[0])
    new = list(js) if blocked else prop
    if not blocked:
        for i in range(2):
            if new[i] == js[1 - i] and new[1 - i] == js[1 - i]:
                new[i] = js[i]
    rewards = []
    for i in range(2):
        if not live[i]:
            rewards.append(0)
        elif new[i] == js[i]:
            rewards.append(F(-1, 5))
        else:
            rewards.append(F(-1, 2) if i == 0 else F(-2, 7))
    return tuple(new), tuple(rewards)


RING = Spec(
    "ring4",
    ((0, 1, 2, 3),) * 2,
    (("cw", "ccw", "wait"),) * 2,
    _RING_GOALS,
    _ring_step,
    ({0: 2, 2: -1}, {1: F(7, 3), 3: F(1, 2)}),
    is_valid=lambda js: js[0] != js[1],
)

ALL_SPECS = [LINE3, DOOR, RATIONAL, DETOUR, SHARED, RING]


# ============================================================== naive reference
def naive_solve(spec: Spec, assigned=None, penalty=None):
    """Dict-based Bellman-Ford over Fractions, straight from Section 2 and Definition 1.

    ``assigned`` (a tuple of goal labels, one per agent) and ``penalty`` select the extended
    reward of Definition 1; with ``assigned=None`` the task reward is used.
    Returns ``(V, Q)`` keyed by labels.
    """
    n = spec.n
    states = spec.states()
    joint_actions = spec.joint_actions()

    def done(js):
        return all(js[i] in spec.goals[i] for i in range(n))

    edge = {}
    for js in states:
        for ja in joint_actions:
            nxt, background = spec.step(js, ja)
            r = Fraction(0)
            for i in range(n):
                if js[i] in spec.goals[i]:
                    continue  # terminated: earns 0
                if nxt[i] in spec.goals[i]:  # terminates on this step
                    if assigned is None or nxt[i] == assigned[i]:
                        r += Fraction(spec.terminal[i][nxt[i]])
                    else:
                        r += Fraction(penalty)
                else:
                    r += Fraction(background[i])
            edge[js, ja] = (tuple(nxt), r)
    value = {js: (Fraction(0) if done(js) else None) for js in states}
    for _ in range(len(states) + 2):
        new = dict(value)
        for js in states:
            if done(js):
                continue
            cands = [r + value[nxt] for nxt, r in (edge[js, ja] for ja in joint_actions) if value[nxt] is not None]
            new[js] = max(cands) if cands else None
        if new == value:
            break
        value = new
    else:  # pragma: no cover
        raise AssertionError("naive Bellman-Ford did not converge")
    q = {}
    for js in states:
        for ja in joint_actions:
            nxt, r = edge[js, ja]
            q[js, ja] = Fraction(0) if done(js) else r + value[nxt]
    return value, q


# ============================================================== helpers
def solved(spec: Spec, arithmetic="exact"):
    world = spec.world()
    task = spec.task(world)
    return world, task, solve_task(world, task, arithmetic=arithmetic)


def qrow(world, sol, state):
    """Q*(state, .) as a list of Fractions in joint-action index order."""
    return list(sol.q[world.state_index(state)])


def vof(world, sol, state):
    return sol.v[world.state_index(state)]


def goal_of(world, labels):
    """Joint-goal index of the joint goal with the given goal labels."""
    ks = [world.goals[i].index(world.local_states[i].index(x)) for i, x in enumerate(labels)]
    return world.joint_goal_index(ks)


# ============================================================== hand-solved worlds
def test_line3_exact_values():
    # V(2) = 0 (terminated).  From 1, R enters the goal: Q(1,R) = 10 (the background -1
    # is replaced by the terminal reward).  V(0) = -1 + V(1) = 9 via R.
    # Q(0,L) = -1 + V(0) = 8 (L at 0 is a self-loop); Q(1,L) = -1 + V(0) = 8.
    world, _, sol = solved(LINE3)
    assert qrow(world, sol, (0,)) == [F(8), F(9)]
    assert qrow(world, sol, (1,)) == [F(8), F(10)]
    assert qrow(world, sol, (2,)) == [F(0), F(0)]
    assert [vof(world, sol, (x,)) for x in (0, 1, 2)] == [F(9), F(10), F(0)]
    assert sol.q.dtype == object and all(isinstance(x, Fraction) for x in sol.q.ravel())


def test_door_coordination_exact_values():
    # Joint actions (C order, agent 0 slowest): 0=(stay,stay) 1=(stay,go) 2=(go,stay) 3=(go,go).
    # V(G,G)=0.  V(G,D)=V(D,G)=3 (the live agent goes D->G for +3).
    # V(G,A)=V(A,G) = -1 + V(G,D) = 2.
    # (D,A): (go,go) -> (G,D): 3 - 1 + 3 = 5;  (go,stay) -> (G,A): 3 - 1 + 2 = 4;
    #        (stay,go) blocked -> (D,A): -2 + 5 = 3;  (stay,stay): -2 + 5 = 3.   V = 5.
    # (A,A): (go,go) both blocked: -2 + V(A,A) = 1;  (stay,go) -> (A,D): -2 + 5 = 3;
    #        (go,stay) -> (D,A): 3;  (stay,stay): 1.   V = 3 (one agent must wait).
    # (G,A): (.,stay) -> -1 + 2 = 1;  (.,go) -> (G,D): -1 + 3 = 2.
    world, _, sol = solved(DOOR)
    assert qrow(world, sol, ("A", "A")) == [F(1), F(3), F(3), F(1)]
    assert qrow(world, sol, ("D", "A")) == [F(3), F(3), F(4), F(5)]
    assert qrow(world, sol, ("A", "D")) == [F(3), F(4), F(3), F(5)]
    assert qrow(world, sol, ("G", "A")) == [F(1), F(2), F(1), F(2)]
    assert qrow(world, sol, ("G", "D")) == [F(2), F(3), F(2), F(3)]
    expected_v = {
        ("A", "A"): 3, ("A", "D"): 5, ("D", "A"): 5, ("A", "G"): 2, ("G", "A"): 2,
        ("D", "G"): 3, ("G", "D"): 3, ("G", "G"): 0,
    }  # fmt: skip
    for js, v in expected_v.items():
        assert vof(world, sol, js) == v, js
    # the tie at (A, A) is exact
    assert list(sol.optimal_actions(world.state_index(("A", "A")))) == [1, 2]


def test_rational_rewards_exact_values():
    # Line 0-1-2-3, goals 0 (5/2) and 3 (-3/4), step -1/3.
    # V(1) = max(5/2, -1/3 + V(2));  V(2) = max(-3/4, -1/3 + V(1)).
    # Try V(1) = 5/2: V(2) = max(-3/4, 13/6) = 13/6, and -1/3 + 13/6 = 11/6 < 5/2: consistent.
    # Q(1,L) = 5/2, Q(1,R) = 11/6, Q(2,L) = 13/6, Q(2,R) = -3/4.
    world, _, sol = solved(RATIONAL)
    assert qrow(world, sol, (1,)) == [F(5, 2), F(11, 6)]
    assert qrow(world, sol, (2,)) == [F(13, 6), F(-3, 4)]
    assert [vof(world, sol, (x,)) for x in range(4)] == [F(0), F(5, 2), F(13, 6), F(0)]
    # denominators are carried exactly (lcm(3, 2, 4) = 12 divides the scale)
    assert sol.denominator % 12 == 0


def test_rational_rewards_wvf_exact_values():
    # WVF with penalty -10; joint goal 0 = cell 0, joint goal 1 = cell 3.
    # g = cell 0: entering 3 costs -10.  V(1,g0) = 5/2 (L), V(2,g0) = max(-10, -1/3 + 5/2) = 13/6.
    #   Q(1,g0,.) = [5/2, -1/3 + 13/6 = 11/6];  Q(2,g0,.) = [13/6, -10].
    # g = cell 3: entering 0 costs -10.  V(2,g1) = max(-3/4, -1/3 + V(1,g1)),
    #   V(1,g1) = max(-10, -1/3 + V(2,g1)).  Try V(2,g1) = -3/4: V(1,g1) = -13/12, and
    #   -1/3 - 13/12 = -17/12 < -3/4: consistent.
    #   Q(1,g1,.) = [-10, -13/12];  Q(2,g1,.) = [-17/12, -3/4].
    world = RATIONAL.world()
    task = RATIONAL.task(world)
    wvf = solve_wvf(world, task, -10)
    s1, s2 = world.state_index((1,)), world.state_index((2,))
    g0, g1 = goal_of(world, (0,)), goal_of(world, (3,))
    assert list(wvf.q[s1, g0]) == [F(5, 2), F(11, 6)]
    assert list(wvf.q[s2, g0]) == [F(13, 6), F(-10)]
    assert list(wvf.q[s1, g1]) == [F(-10), F(-13, 12)]
    assert list(wvf.q[s2, g1]) == [F(-17, 12), F(-3, 4)]
    assert wvf.v[s1, g1] == F(-13, 12) and wvf.v[s2, g1] == F(-3, 4)
    # Theorem 1 (ii): Q*(s, a) = max_g Q-bar*(s, g, a), checked against the hand values above
    sol = solve_task(world, task)
    for s in (s1, s2):
        assert list(wvf.q[s].max(axis=0)) == list(sol.q[s])


def test_detour_beats_shortest_path():
    # short: S -(-5)-> X -> G(+1) = -4 in 2 steps;  long: S -(-1)-> Y1 -(-1)-> Y2 -> G(+1) = -1.
    # V(X) = 1, V(Y2) = 1, V(Y1) = -1 + 1 = 0, V(S) = max(-5 + 1, -1 + 0) = -1.
    world, _, sol = solved(DETOUR)
    assert qrow(world, sol, ("S",)) == [F(-4), F(-1)]
    assert [vof(world, sol, (x,)) for x in ("S", "X", "Y1", "Y2", "G")] == [-1, 1, 0, 1, 0]
    traj = rollout_task(sol, world.state_index(("S",)))
    assert [world.state_label(s)[0] for s in traj.states] == ["S", "Y1", "Y2", "G"]
    assert traj.termination_step == (2,)


def test_shared_cell_coupling_sends_one_agent_to_worse_goal():
    # Joint actions: 0=(toB,toB) 1=(toB,toC) 2=(toC,toB) 3=(toC,toC).
    # (S,S): (toB,toB) -> (B,B): 1+1 = 2;  (toB,toC) -> (B,C): 1+10 = 11;  (toC,toB): 11;
    #        (toC,toC): both blocked, -2 + V(S,S) = 9.   V(S,S) = 11: one agent takes B although
    #        each agent alone would prefer C (10 > 1).
    # (C,S): agent 0 terminated; (.,toB) -> 1;  (.,toC) blocked: -1 + V(C,S).  V = 1.
    # (B,S): (.,toB) -> 1;  (.,toC) -> 10.  V = 10.
    world, _, sol = solved(SHARED)
    assert qrow(world, sol, ("S", "S")) == [F(2), F(11), F(11), F(9)]
    assert qrow(world, sol, ("C", "S")) == [F(1), F(0), F(1), F(0)]
    assert qrow(world, sol, ("S", "C")) == [F(1), F(1), F(0), F(0)]
    assert qrow(world, sol, ("B", "S")) == [F(1), F(10), F(1), F(10)]
    assert qrow(world, sol, ("S", "B")) == [F(1), F(1), F(10), F(10)]
    expected_v = {("S", "S"): 11, ("C", "S"): 1, ("S", "C"): 1, ("B", "S"): 10, ("S", "B"): 10,
                  ("B", "B"): 0, ("B", "C"): 0, ("C", "B"): 0}  # fmt: skip
    for js, v in expected_v.items():
        assert vof(world, sol, js) == v, js
    traj = rollout_task(sol, world.state_index(("S", "S")))
    assert traj.final_goal == ("B", "C")  # agent 0 is sent to its worse goal B
    assert traj.team_return == 11


def test_shared_cell_wvf_with_penalty_exact_values():
    # Penalty P = -120 (<= the Definition-1 bound 2((-1-10)*5 - 1) = -112 for D = 5 live states).
    # s = (S,S):
    #  g = (C,C) is not jointly reachable: the best is one agent at C (+10), the other entering
    #    B with the penalty: (toB,toC) = (toC,toB) = 10 + P = -110;  (toB,toB) = 2P = -240;
    #    (toC,toC) blocked: -2 + (-110) = -112.
    #  g = (B,C): (toB,toC) = 11; (toB,toB) = 1 + P = -119; (toC,toB) = 2P = -240; (toC,toC) = 9.
    #  g = (B,B): (toB,toB) = 2; (toB,toC) = (toC,toB) = 1 + P = -119; (toC,toC) = -2 + 2 = 0.
    #  g = (C,B): mirror of (B,C): [-119, -240, 11, 9].
    # s = (C,S) (agent 0 terminated at C; its assigned goal does not matter):
    #  g^1 = C is unreachable (C is taken): (.,toB) = P = -120, (.,toC) = -1 + (-120) = -121.
    #  g^1 = B: (.,toB) = 1, (.,toC) = -1 + 1 = 0.
    world = SHARED.world()
    task = SHARED.task(world)
    wvf = solve_wvf(world, task, -120)
    ss, cs = world.state_index(("S", "S")), world.state_index(("C", "S"))
    g = {lab: goal_of(world, lab) for lab in itertools.product("BC", repeat=2)}
    assert list(wvf.q[ss, g["C", "C"]]) == [F(-240), F(-110), F(-110), F(-112)]
    assert list(wvf.q[ss, g["B", "C"]]) == [F(-119), F(11), F(-240), F(9)]
    assert list(wvf.q[ss, g["B", "B"]]) == [F(2), F(-119), F(-119), F(0)]
    assert list(wvf.q[ss, g["C", "B"]]) == [F(-119), F(-240), F(11), F(9)]
    assert wvf.v[ss, g["C", "C"]] == F(-110)
    for g0 in "BC":
        assert list(wvf.q[cs, g[g0, "C"]]) == [F(-120), F(-121), F(-120), F(-121)]
        assert list(wvf.q[cs, g[g0, "B"]]) == [F(1), F(0), F(1), F(0)]
    # Theorem 1 (ii) at (S,S): max over g of the rows above = [2, 11, 11, 9] = Q*(S,S,.)
    assert list(wvf.q[ss].max(axis=0)) == [F(2), F(11), F(11), F(9)]
    # the joint world policy for (C,C) from (S,S): penalty paid by agent 0 under 'first' ties
    traj = rollout_wvf(wvf, ss, g["C", "C"])
    assert traj.actions == (1,)
    assert traj.agent_rewards == ((F(-120), F(10)),)
    assert traj.final_goal == ("B", "C")
    assert traj.team_return == wvf.v[ss, g["C", "C"]]


def test_wvf_with_single_joint_goal_equals_task_values():
    # The door world has one goal per agent, so |G| = 1 and no penalty is ever paid:
    # Q-bar*(s, g, a) = Q*(s, a) for any penalty.
    world = DOOR.world()
    task = DOOR.task(world)
    sol = solve_task(world, task)
    for penalty in (-1, F(-1000, 3)):
        wvf = solve_wvf(world, task, penalty)
        assert wvf.q.shape == (world.n_states, 1, world.n_actions)
        assert (wvf.q[:, 0, :] == sol.q).all()


# ============================================================== agreement on every world
def _penalties(world, task):
    return [default_penalty(world, task), F(-73, 3)]


@pytest.mark.parametrize("spec", ALL_SPECS, ids=lambda s: s.name)
def test_float_agrees_with_exact(spec):
    world = spec.world()
    task = spec.task(world)
    exact = solve_task(world, task, arithmetic="exact")
    flt = solve_task(world, task, arithmetic="float")
    assert flt.q.dtype == np.float64
    exact_f = np.array(exact.q, dtype=object).astype(np.float64)
    assert np.allclose(flt.q, exact_f, rtol=FLOAT_RTOL, atol=FLOAT_ATOL)
    assert np.allclose(flt.v, exact.v.astype(np.float64), rtol=FLOAT_RTOL, atol=FLOAT_ATOL)
    for penalty in _penalties(world, task):
        ew = solve_wvf(world, task, penalty, arithmetic="exact")
        fw = solve_wvf(world, task, penalty, arithmetic="float")
        assert np.allclose(fw.q, ew.q.astype(np.float64), rtol=FLOAT_RTOL, atol=FLOAT_ATOL)
        assert np.allclose(fw.v, ew.v.astype(np.float64), rtol=FLOAT_RTOL, atol=FLOAT_ATOL)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("spec", ALL_SPECS, ids=lambda s: s.name)
def test_exact_task_solver_equals_naive_reference(spec, method):
    world = spec.world()
    task = spec.task(world)
    sol = solve_task(world, task, method=method)
    ref_v, ref_q = naive_solve(spec)
    assert len(ref_v) == world.n_states
    for js, v in ref_v.items():
        s = world.state_index(js)
        assert sol.v[s] == v, js
        for ja in spec.joint_actions():
            assert sol.q[s, world.action_index(ja)] == ref_q[js, ja], (js, ja)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("spec", ALL_SPECS, ids=lambda s: s.name)
def test_exact_wvf_solver_equals_naive_reference(spec, method):
    world = spec.world()
    task = spec.task(world)
    for penalty in _penalties(world, task):
        wvf = solve_wvf(world, task, penalty, method=method)
        for g in range(world.n_joint_goals):
            assigned = world.joint_goal_label(g)
            ref_v, ref_q = naive_solve(spec, assigned, penalty)
            for js, v in ref_v.items():
                s = world.state_index(js)
                assert wvf.v[s, g] == v, (js, assigned)
                for ja in spec.joint_actions():
                    assert wvf.q[s, g, world.action_index(ja)] == ref_q[js, ja], (js, ja, assigned)


# ============================================================== Bellman optimality, exactly
def _bellman_task(world, task, sol):
    nums, den = task_reward(world, task)
    reward = to_fraction_array(nums, den)  # (S, A)
    q, v = sol.q, sol.v
    for s in range(world.n_states):
        for a in range(world.n_actions):
            assert q[s, a] == reward[s, a] + v[world.next_state[s, a]], (s, a)
        assert v[s] == max(q[s]), s
        if world.all_terminated[s]:
            assert v[s] == 0 and all(x == 0 for x in q[s])


def _bellman_wvf(world, task, wvf):
    nums, den = extended_team_reward(world, task, wvf.penalty)
    reward = to_fraction_array(nums, den)  # (S, G, A)
    q, v = wvf.q, wvf.v
    for s in range(world.n_states):
        for g in range(world.n_joint_goals):
            for a in range(world.n_actions):
                assert q[s, g, a] == reward[s, g, a] + v[world.next_state[s, a], g], (s, g, a)
            assert v[s, g] == max(q[s, g]), (s, g)
            if world.all_terminated[s]:
                assert v[s, g] == 0


@pytest.mark.parametrize("spec", ALL_SPECS, ids=lambda s: s.name)
def test_bellman_optimality_holds_exactly(spec):
    world = spec.world()
    task = spec.task(world)
    _bellman_task(world, task, solve_task(world, task))
    for penalty in _penalties(world, task):
        _bellman_wvf(world, task, solve_wvf(world, task, penalty))


def _one_sweep(world, reward, v):
    """One application of the Bellman optimality operator; reward (S, K, A), v (S, K) Fractions."""
    out = np.empty_like(v)
    for s in range(world.n_states):
        for k in range(v.shape[1]):
            if world.all_terminated[s]:
                out[s, k] = Fraction(0)
            else:
                out[s, k] = max(reward[s, k, a] + v[world.next_state[s, a], k] for a in range(world.n_actions))
    return out


@pytest.mark.parametrize("spec", ALL_SPECS, ids=lambda s: s.name)
def test_exact_result_is_a_fixed_point_not_a_tolerance(spec):
    world = spec.world()
    task = spec.task(world)
    sol = solve_task(world, task)
    nums, den = task_reward(world, task)
    reward = to_fraction_array(nums, den)[:, None, :]
    v = sol.v[:, None]
    assert (_one_sweep(world, reward, v) == v).all()
    assert 1 <= sol.sweeps <= world.n_states + 1
    penalty = _penalties(world, task)[1]
    wvf = solve_wvf(world, task, penalty)
    nums, den = extended_team_reward(world, task, penalty)
    assert (_one_sweep(world, to_fraction_array(nums, den), wvf.v) == wvf.v).all()


def test_fixed_point_sweep_detects_a_perturbed_value():
    # Guard for the test above: the sweep must notice an off-by-1/12 value at state 1 of the
    # rational line (T(V)(2) uses V(1): -1/3 + (5/2 + 1/12) != 13/6).
    world = RATIONAL.world()
    task = RATIONAL.task(world)
    sol = solve_task(world, task)
    nums, den = task_reward(world, task)
    v = sol.v[:, None].copy()
    v[world.state_index((1,)), 0] += F(1, 12)
    assert not (_one_sweep(world, to_fraction_array(nums, den)[:, None, :], v) == v).all()


# ============================================================== rollouts
def test_door_rollout_first_tie_break():
    # From (A,A) the optimal actions are {1=(stay,go), 2=(go,stay)}; 'first' takes 1.
    # t0 (stay,go): (A,A) -> (A,D), rewards (-1,-1).
    # t1 at (A,D): Q = [3,4,3,5], unique (go,go) -> (D,G), rewards (-1, +3); agent 1 terminates.
    # t2 at (D,G): Q = [2,2,3,3]; 'first' takes 2=(go,stay) -> (G,G), rewards (+3, 0).
    # T^0 = 2, T^1 = 1; return -1-1-1+3+3+0 = 3 = V*(A,A).
    world, _, sol = solved(DOOR)
    start = world.state_index(("A", "A"))
    traj = rollout_task(sol, start, tie_break="first")
    assert [world.state_label(s) for s in traj.states] == [
        ("A", "A"),
        ("A", "D"),
        ("D", "G"),
        ("G", "G"),
    ]
    assert traj.actions == (1, 3, 2)
    assert traj.agent_rewards == ((-1, -1), (-1, 3), (3, 0))
    assert traj.termination_step == (2, 1)
    assert traj.final_goal == ("G", "G")
    assert traj.agent_returns == (F(1), F(2))
    assert traj.team_return == sol.v[start] == 3
    assert len(traj) == 3


def test_door_rollout_last_tie_break():
    # 'last' takes 2=(go,stay): (A,A) -> (D,A) (-1,-1); at (D,A) unique (go,go) -> (G,D) (+3,-1);
    # at (G,D) optimal {1, 3}, 'last' takes 3 -> (G,G) (0, +3).  T = (1, 2); return 3.
    world, _, sol = solved(DOOR)
    start = world.state_index(("A", "A"))
    traj = rollout_task(sol, start, tie_break="last")
    assert traj.actions == (2, 3, 3)
    assert [world.state_label(s) for s in traj.states][1] == ("D", "A")
    assert traj.termination_step == (1, 2)
    assert traj.team_return == 3


@pytest.mark.parametrize("spec", ALL_SPECS, ids=lambda s: s.name)
def test_greedy_rollout_return_equals_optimal_value(spec):
    world = spec.world()
    task = spec.task(world)
    sol = solve_task(world, task)
    fsol = solve_task(world, task, arithmetic="float")
    penalty = _penalties(world, task)[0]
    wvf = solve_wvf(world, task, penalty)
    for s in range(world.n_states):
        for tie in ("first", "last"):
            assert rollout_task(sol, s, tie_break=tie).team_return == sol.v[s]
            assert rollout_task(fsol, s, tie_break=tie).team_return == sol.v[s]
        assert rollout_task(sol, s, tie_break="random", seed=s).team_return == sol.v[s]
        for g in range(world.n_joint_goals):
            assert rollout_wvf(wvf, s, g).team_return == wvf.v[s, g]


def test_rollout_from_state_with_terminated_agent():
    # (C,S): agent 0 already sits at C (T^0 = -1).  Q*(C,S,.) = [1,0,1,0]; 'first' takes
    # 0=(toB,toB) -> (C,B): agent 1 terminates at t = 0 with +1.
    world, _, sol = solved(SHARED)
    traj = rollout_task(sol, world.state_index(("C", "S")))
    assert traj.termination_step == (-1, 0)
    assert traj.final_goal == ("C", "B")
    assert traj.agent_rewards == ((0, 1),)
    # from an all-terminated state the episode is empty
    empty = rollout_task(sol, world.state_index(("B", "C")))
    assert len(empty) == 0 and empty.termination_step == (-1, -1) and empty.team_return == 0


# ============================================================== huge rewards
def _long_line(n_cells, step_reward, terminal):
    def step(js, ja):
        (x,), (act,) = js, ja
        if x == n_cells - 1:
            return (x,), (0,)
        return ((max(x - 1, 0),) if act == "L" else (x + 1,)), (step_reward,)

    return Spec(
        f"line{n_cells}", (tuple(range(n_cells)),), (("L", "R"),), ((n_cells - 1,),), step,
        ({n_cells - 1: terminal},),
    )  # fmt: skip


def test_exact_mode_with_huge_rewards_uses_python_ints():
    # line3, step -10**30, terminal 3*10**30 + 1/7:
    # V(1) = 3e30 + 1/7, V(0) = -1e30 + V(1) = 2e30 + 1/7,
    # Q(0,L) = Q(1,L) = -1e30 + V(0) = 1e30 + 1/7.
    big = 10**30
    spec = _long_line(3, -big, 3 * big + F(1, 7))
    world = spec.world()
    assert world.reward_numerator.dtype == object
    sol = solve_task(world, spec.task(world))
    assert sol.q_raw.dtype == object
    assert list(sol.v) == [2 * big + F(1, 7), 3 * big + F(1, 7), 0]
    assert list(sol.q[0]) == [big + F(1, 7), 2 * big + F(1, 7)]
    assert list(sol.q[1]) == [big + F(1, 7), 3 * big + F(1, 7)]
    ref_v, _ = naive_solve(spec)
    assert [ref_v[(x,)] for x in range(3)] == list(sol.v)
    wvf = solve_wvf(world, spec.task(world), -(10**40))
    assert wvf.q_raw.dtype == object and list(wvf.v[:, 0]) == list(sol.v)


def test_exact_mode_when_sums_overflow_int64():
    # Each reward -2**60 fits int64 but the values do not: 11 cells, goal at 10, step -2**60,
    # terminal 0.  From cell k it takes 10-k steps, the last one paying the terminal 0:
    # V(k) = -(9-k) 2**60; V(0) = -9 * 2**60 < -2**63; Q(0,L) = -2**60 + V(0) = -10 * 2**60.
    unit = 2**60
    spec = _long_line(11, -unit, 0)
    world = spec.world()
    sol = solve_task(world, spec.task(world))
    assert list(sol.v) == [-(9 - k) * unit for k in range(10)] + [0]
    assert sol.q[0, 0] == -10 * unit
    assert sol.v[0] < -(2**63)


def _dag_from_tables(r_go, r_alt):
    # One agent: a --go--> b (r_go), a --alt--> b (r_alt); b --any--> g (terminal 0).
    # No live cycle, so any rewards are valid.  V(a) = max(r_go, r_alt).
    return World.from_tables(
        name="dag", local_states=[["a", "b", "g"]], actions=[["go", "alt"]], goals=[[2]],
        joint_states=[[0], [1], [2]], next_state=[[1, 1], [2, 2], [2, 2]],
        background_reward=[[[r_go], [r_alt]], [[0], [0]], [[0], [0]]],
    )  # fmt: skip


@pytest.mark.parametrize(
    "r_go, r_alt",
    [
        (2**53 + 1, -0.5),  # a float next to a Python int above 2**53
        (2**63, 0),  # a Python int in [2**63, 2**64) next to small ints
        (2**63 + 12345, -1),
    ],
)
def test_from_tables_keeps_big_python_int_rewards_exact(r_go, r_alt):
    # BUG (World.from_tables / world._scale_rewards): the nested list is read with
    # np.asarray(background_reward) (no dtype=object), and numpy promotes these mixes to
    # float64, so the exact Python int reward is rounded before it is scaled:
    #   2**53 + 1 = 9007199254740993 is stored as 9007199254740992, and
    #   2**63 = 9223372036854775808 as 9223372036854776000 (the decimal repr of the float).
    # By hand V(a) = max(r_go, r_alt) = r_go exactly; the solver reports the rounded value.
    # (-0.5 itself is read by its decimal meaning, -1/2, as documented.)
    world = _dag_from_tables(r_go, r_alt)
    assert world.background_reward[0, 0, 0] == r_go
    sol = solve_task(world, Task.from_rewards(world, [[0]]))
    assert sol.v[0] == r_go


def test_from_tables_big_int_with_fraction_is_exact():
    # control for the test above: with a Fraction in the list numpy keeps Python objects
    world = _dag_from_tables(2**53 + 1, F(-1, 2))
    sol = solve_task(world, Task.from_rewards(world, [[0]]))
    assert sol.v[0] == 2**53 + 1


# ============================================================== memory refusal
def test_solve_wvf_refuses_before_allocating(monkeypatch):
    # S = 500, G = 400, A = 40: the reward and Q-bar tables alone are 2 * 500*400*40*8 B
    # = 128,000,000 B = 0.119 GiB, so any honest estimate is at least that.
    world = _wide_world(n_live=100, n_goals=400, n_actions=40)
    task = Task.background(world)
    estimate = wvf_memory_estimate(world, "plain")
    assert estimate >= 2 * 500 * 400 * 40 * 8

    def must_not_run(*args, **kwargs):  # the reward table is the first big allocation
        raise AssertionError("solve_wvf allocated before checking the memory budget")

    monkeypatch.setattr(solve_module, "extended_team_reward", must_not_run)
    monkeypatch.setattr(solve_module, "_solve", must_not_run)
    gib = f"{estimate / 2**30:.2f}"
    assert float(gib) >= 0.11
    with pytest.raises(
        WorldTooLargeError, match=rf"needs about {re.escape(gib)} GiB, over the budget of 0\.00 GiB"
    ) as info:
        solve_wvf(world, task, -1000, memory_budget=2**20, method="plain")
    assert info.value.witness == estimate
    assert "|S|=500" in str(info.value) and "|G|=400" in str(info.value)
    assert "|A|=40 " in str(info.value)
    # a budget one byte short of the estimate is refused, too
    with pytest.raises(WorldTooLargeError):
        solve_wvf(world, task, -1000, memory_budget=estimate - 1, method="plain")


def _wide_world(n_live=60, n_goals=40, n_actions=40):
    """One agent: a chain of live states 0..n_live-1; action 0 steps along the chain, every other
    action (and action 0 at the end) enters one of n_goals goal states.  Step reward -1."""
    n_states = n_live + n_goals
    next_state = np.zeros((n_states, n_actions), dtype=np.int64)
    for s in range(n_live):
        for a in range(n_actions):
            next_state[s, a] = s + 1 if (a == 0 and s + 1 < n_live) else n_live + (s + a) % n_goals
    next_state[n_live:, :] = np.arange(n_live, n_states)[:, None]
    reward = np.zeros((n_states, n_actions, 1), dtype=np.int64)
    reward[:n_live] = -1
    return World.from_tables(
        name="wide", local_states=[list(range(n_states))],
        actions=[[str(a) for a in range(n_actions)]], goals=[list(range(n_live, n_states))],
        joint_states=[[s] for s in range(n_states)],
        next_state=next_state, background_reward=reward,
    )  # fmt: skip


@pytest.mark.parametrize("arithmetic", ["exact", "float"])
def test_memory_estimate_bounds_the_measured_peak(monkeypatch, arithmetic):
    # BUG (solve.wvf_memory_estimate vs solve_wvf/_solve): the estimate that guards the
    # refusal ("bytes a world value function solve of world needs at peak") counts two
    # (S, G, A) tables (reward and Q-bar) plus V-bar and one sweep's temporaries, but three
    # such tables are alive at once: solve_wvf keeps the reward table from
    # extended_team_reward referenced while _solve makes a full copy of it
    # (reward.astype(dtype) in exact mode, np.asarray(reward, float64) / den in float mode),
    # and then allocates Q-bar.
    # Here S = 100, G = 40, A = 40 (one table = 1.28 MB).  With the working chunk shrunk to
    # 4 KiB so that the sweep allowance does not hide the table terms, the estimate is
    # 2.72 MB and the traced peak 4.04 MB (x1.48) in both modes.  At full scale (S=3200,
    # G=200, A=50, default chunks) the estimate is 659 MiB and the traced peak 905 MiB (x1.37):
    # a solve admitted with memory_budget = estimate exceeds its budget by one table.
    # (An earlier revision of _solve also converted the whole table to Python ints in exact
    # mode, peaking at x3.7 here and 2.46 GiB traced / 8 GB RSS at full scale.)
    monkeypatch.setattr(solve_module, "CHUNK_BYTES", 4096)
    world = _wide_world()
    estimate = wvf_memory_estimate(world, "plain")
    assert estimate >= 2 * 100 * 40 * 40 * 8
    tracemalloc.start()
    try:
        solve_wvf(world, Task.background(world), -1000, arithmetic=arithmetic, memory_budget=estimate,
                  method="plain")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak <= 1.1 * estimate, f"traced peak {peak:,} B > estimate {estimate:,} B"
