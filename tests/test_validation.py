"""Every validator error, raised on a world built to break exactly one assumption (Section 2).

Each test checks the error class, the message (``pytest.raises(match=...)``) and the
witness the error carries.
"""

from __future__ import annotations

import copy
from fractions import Fraction

import pytest

from golemm_verify.core.errors import (
    GoalNotAbsorbingError,
    GolemmError,
    InvalidTaskError,
    MalformedWorldError,
    NonNegativeCycleError,
    NoTerminationError,
    RewardBoundsError,
    TransitionOutOfRangeError,
)
from golemm_verify.core.solve import solve_task
from golemm_verify.core.world import RewardBounds, Task, World, build_world

F = Fraction


# ------------------------------------------------------------------ a valid base world
# One agent, local states a (index 0) and g (index 1, the goal); actions go / wait.
# a --go--> g (terminates), a --wait--> a (reward -1, a negative self-loop); g is absorbing.
def base_tables():
    return dict(
        name="base",
        local_states=[["a", "g"]],
        actions=[["go", "wait"]],
        goals=[[1]],
        joint_states=[[0], [1]],
        next_state=[[1, 0], [1, 1]],
        background_reward=[[[-1], [-1]], [[0], [0]]],
    )


def make(**changes):
    tables = copy.deepcopy(base_tables())
    tables.update(changes)
    return World.from_tables(**tables)


def test_base_world_is_valid():
    world = make()
    assert world.n_agents == 1 and world.n_states == 2 and world.n_actions == 2
    # V(a) = terminal reward 7 via go (the background -1 on the terminating step is ignored)
    sol = solve_task(world, Task.from_rewards(world, [[7]]))
    assert list(sol.v) == [7, 0]


# ------------------------------------------------------------------ MalformedWorldError
def test_zero_agents_from_tables():
    with pytest.raises(MalformedWorldError, match="a world needs at least one agent"):
        World.from_tables(
            name="nobody", local_states=[], actions=[], goals=[], joint_states=[[]],
            next_state=[[0]], background_reward=[[[]]],
        )  # fmt: skip


def test_zero_agents_build_world():
    with pytest.raises(MalformedWorldError, match="a world needs at least one agent"):
        build_world(name="nobody", local_states=[], actions=[], goals=[], step=lambda js, ja: ((), ()))


def test_joint_states_wrong_width():
    with pytest.raises(
        MalformedWorldError,
        match=r"joint_states must have shape \(S, 1\) with S >= 1, got \(2, 2\)",
    ):
        make(joint_states=[[0, 0], [1, 0]])


def test_joint_states_not_a_table():
    with pytest.raises(MalformedWorldError, match=r"joint_states must be a 2-d table, got shape \(2,\)"):
        make(joint_states=[0, 1])


def test_joint_state_local_index_out_of_range():
    with pytest.raises(MalformedWorldError, match="joint state 1 gives agent 0 local state index 7") as info:
        make(joint_states=[[0], [7]])
    assert info.value.witness == 1


def test_next_state_wrong_shape():
    with pytest.raises(MalformedWorldError, match=r"next_state must have shape \(S, A\) = \(2, 2\), got \(2, 1\)"):
        make(next_state=[[1], [1]])


def test_next_state_not_integers():
    with pytest.raises(MalformedWorldError, match="next_state must hold integers"):
        make(next_state=[[1.5, 0], [1, 1]])


def test_background_reward_wrong_rank():
    with pytest.raises(
        MalformedWorldError,
        match=r"background_reward must have shape \(S, A, n\), got an array of shape \(2, 2\)",
    ):
        make(background_reward=[[-1, -1], [0, 0]])


def test_background_reward_wrong_shape():
    with pytest.raises(
        MalformedWorldError,
        match=r"background_reward must have shape \(S, A, n\) = \(2, 2, 1\), got \(2, 2, 2\)",
    ):
        make(background_reward=[[[-1, 0], [-1, 0]], [[0, 0], [0, 0]]])


def test_duplicate_joint_states():
    with pytest.raises(MalformedWorldError, match="joint_states lists the same joint state twice"):
        make(
            joint_states=[[0], [0], [1]],
            next_state=[[2, 0], [2, 1], [2, 2]],
            background_reward=[[[-1], [-1]], [[-1], [-1]], [[0], [0]]],
        )


@pytest.mark.parametrize("bad", [5, 2, -1])
def test_goal_index_out_of_range(bad):
    with pytest.raises(MalformedWorldError, match=rf"agent 0's goal index {bad} names no local state"):
        make(goals=[[bad]])


def test_goal_listed_twice():
    with pytest.raises(MalformedWorldError, match=r"agent 0 lists a goal twice: \(1, 1\)"):
        make(goals=[[1, 1]])


def test_goal_label_unknown_in_build_world():
    with pytest.raises(MalformedWorldError, match="goal 'z' is not a local state of its agent"):
        build_world(
            name="x", local_states=[("a", "g")], actions=[("go",)], goals=[["z"]],
            step=lambda js, ja: (("g",), (0,)),
        )  # fmt: skip


def test_empty_goal_set():
    with pytest.raises(MalformedWorldError, match="agent 0 has no goal: the paper needs G\\^i non-empty"):
        make(goals=[[]])


def test_action_and_goal_sets_must_match_agents():
    with pytest.raises(MalformedWorldError, match="1 agents but 2 action sets and 1 goal sets"):
        make(actions=[["go", "wait"], ["x"]])


def test_build_world_reward_tuple_of_wrong_length_is_malformed():
    # BUG (build_world): the step function of this 2-agent world returns ONE reward, (-1,),
    # on the live start state.  build_world writes it with ``rewards[s, a, :] = list(rew)``,
    # which numpy broadcasts to both agents, so the world is silently accepted with agent 1
    # earning -1 as well.  Expected: MalformedWorldError naming the wrong reward count.
    # (A step returning 3 rewards raises numpy's bare "could not broadcast" ValueError instead.)
    def step(js, ja):
        if js == ("s", "s"):
            return ("g", "g"), (-1,)  # wrong: one reward for two agents
        return ("g", "g"), (0, 0)

    with pytest.raises(MalformedWorldError, match="reward"):
        build_world(
            name="short-rewards", local_states=[("s", "g")] * 2, actions=[("go",)] * 2,
            goals=[["g"], ["g"]], step=step,
        )  # fmt: skip


def test_build_world_too_many_rewards_is_malformed():
    # BUG (same root cause as above): three rewards for two agents -> bare numpy ValueError,
    # not a MalformedWorldError.
    def step(js, ja):
        return ("g", "g"), (0, 0, 0)

    with pytest.raises(MalformedWorldError, match="reward"):
        build_world(
            name="long-rewards", local_states=[("s", "g")] * 2, actions=[("go",)] * 2,
            goals=[["g"], ["g"]], step=step,
        )  # fmt: skip


# ------------------------------------------------------------------ TransitionOutOfRangeError
@pytest.mark.parametrize("bad", [5, -1, 2])
def test_next_state_out_of_range(bad):
    with pytest.raises(
        TransitionOutOfRangeError,
        match=rf"next_state\[0, 1\] = {bad} is not a joint state index \(0\.\.1\)",
    ) as info:
        make(next_state=[[1, bad], [1, 1]])
    assert info.value.witness == (0, 1, bad)


def test_build_world_step_to_invalid_joint_state():
    # (g, g) is excluded by is_valid, but the step function goes there.
    with pytest.raises(TransitionOutOfRangeError, match=r"returns \('g', 'g'\), not a valid joint state") as info:
        build_world(
            name="bad-step", local_states=[("s", "g")] * 2, actions=[("go",)] * 2,
            goals=[["g"], ["g"]], step=lambda js, ja: (("g", "g"), (0, 0)),
            is_valid=lambda js: js != ("g", "g"),
        )  # fmt: skip
    assert info.value.witness[2] == ("g", "g")


# ------------------------------------------------------------------ GoalNotAbsorbingError
# Two agents, local states s (0) / g (1); goals g.  Joint states (s,s)=0 (s,g)=1 (g,s)=2 (g,g)=3.
TWO_AGENT_STATES = [[0, 0], [0, 1], [1, 0], [1, 1]]


def two_agent(next_state, reward):
    return World.from_tables(
        name="two", local_states=[["s", "g"]] * 2, actions=[["go"]] * 2, goals=[[1], [1]],
        joint_states=TWO_AGENT_STATES, next_state=next_state, background_reward=reward,
    )  # fmt: skip


def test_two_agent_base_is_valid():
    world = two_agent([[3], [3], [3], [3]], [[[-1, -1]], [[-1, 0]], [[0, -1]], [[0, 0]]])
    assert world.n_states == 4


def test_terminated_agent_moves():
    # In (g, s) agent 0 has terminated, but the action sends the joint state to (s, g):
    # agent 0 leaves its goal.
    with pytest.raises(
        GoalNotAbsorbingError,
        match=r"agent 0 has terminated at 'g' in joint state \('g', 's'\) "
        r"but action \('go', 'go'\) moves it to 's'",
    ) as info:
        two_agent([[3], [3], [1], [3]], [[[-1, -1]], [[-1, 0]], [[0, -1]], [[0, 0]]])
    assert info.value.witness == (2, 0, 0)


def test_terminated_agent_earns_nonzero():
    # In (s, g) agent 1 has terminated but its background reward is 1/2.
    with pytest.raises(
        GoalNotAbsorbingError,
        match=r"agent 1 has terminated in joint state \('s', 'g'\) but earns 1/2",
    ) as info:
        two_agent([[3], [3], [3], [3]], [[[-1, -1]], [[-1, F(1, 2)]], [[0, -1]], [[0, 0]]])
    assert info.value.witness == (1, 0, 1)


def test_all_terminated_state_earning_is_rejected_too():
    with pytest.raises(GoalNotAbsorbingError, match=r"earns -3"):
        make(background_reward=[[[-1], [-1]], [[0], [-3]]])


# ------------------------------------------------------------------ NoTerminationError
def test_trap_state():
    # Local states a (0), t (1), g (2): a --go--> g; t only loops on itself (reward -1, so the
    # cycle check alone would accept it), so no proper policy exists from t.
    with pytest.raises(
        NoTerminationError,
        match=r"no action sequence from joint state \('t',\) terminates every agent",
    ) as info:
        World.from_tables(
            name="trap", local_states=[["a", "t", "g"]], actions=[["go", "wait"]], goals=[[2]],
            joint_states=[[0], [1], [2]], next_state=[[2, 0], [1, 1], [2, 2]],
            background_reward=[[[-1], [-1]], [[-1], [-1]], [[0], [0]]],
        )  # fmt: skip
    assert info.value.witness == 1


def test_trap_that_only_some_agents_can_leave():
    # Agent 0 can always reach its goal, agent 1 is stuck at t forever: (t is not a goal).
    def step(js, ja):
        return ("g", js[1]), (0 if js[0] == "g" else -1, -1 if js[1] == "t" else 0)

    with pytest.raises(NoTerminationError, match="no proper joint policy exists there") as info:
        build_world(
            name="half-trap", local_states=[("s", "g"), ("t", "h")], actions=[("go",), ("go",)],
            goals=[["g"], ["h"]], step=step,
        )  # fmt: skip
    assert info.value.witness == 0  # (s, t) is the first state that cannot terminate


# ------------------------------------------------------------------ NonNegativeCycleError
def test_zero_reward_self_loop():
    with pytest.raises(NonNegativeCycleError, match=r"team reward >= 0.*\('a',\) -> \('a',\)") as info:
        make(background_reward=[[[-1], [0]], [[0], [0]]])
    assert info.value.witness == [0, 0]


def _two_cycle_world(r_xy, r_yx):
    # Local states x (0), y (1), g (2).  x --go--> g, x --hop--> y (r_xy); y --go--> g,
    # y --hop--> x (r_yx).  No self-loops at live states: the only cycle is x -> y -> x.
    return World.from_tables(
        name="two-cycle", local_states=[["x", "y", "g"]], actions=[["go", "hop"]], goals=[[2]],
        joint_states=[[0], [1], [2]], next_state=[[2, 1], [2, 0], [2, 2]],
        background_reward=[[[-1], [r_xy]], [[-1], [r_yx]], [[0], [0]]],
    )  # fmt: skip


@pytest.mark.parametrize("r_xy, r_yx", [(1, 0), (3, -2), (3, -3), (F(1, 3), F(-1, 3))])
def test_nonnegative_cycle_of_length_two(r_xy, r_yx):
    # x -> y -> x has team reward r_xy + r_yx in {1, 1, 0, 0} >= 0, though some edges are < 0.
    with pytest.raises(NonNegativeCycleError, match=r"\('[xy]',\) -> \('[xy]',\) -> \('[xy]',\)") as info:
        _two_cycle_world(r_xy, r_yx)
    cycle = info.value.witness
    assert len(cycle) == 3 and cycle[0] == cycle[-1] and set(cycle) == {0, 1}


@pytest.mark.parametrize("r_xy, r_yx", [(3, -4), (F(1, 3), F(-1, 2)), (-1, -1)])
def test_negative_cycle_of_length_two_is_accepted(r_xy, r_yx):
    # the same cycle with team reward -1, -1/6, -2 < 0 is fine
    world = _two_cycle_world(r_xy, r_yx)
    assert world.n_states == 3


def _parallel_edge_world(r_xy, r_yx, r_xy_parallel):
    # as _two_cycle_world plus a third action: x --hop2--> y (r_xy_parallel), y --hop2--> g.
    return World.from_tables(
        name="parallel", local_states=[["x", "y", "g"]], actions=[["go", "hop", "hop2"]],
        goals=[[2]],
        joint_states=[[0], [1], [2]], next_state=[[2, 1, 1], [2, 0, 2], [2, 2, 2]],
        background_reward=[[[-1], [r_xy], [r_xy_parallel]], [[-1], [r_yx], [0]], [[0], [0], [0]]],
    )  # fmt: skip


def test_parallel_edges_the_best_one_closes_the_cycle():
    # x -> y by hop (-5) or hop2 (+1); y -> x (-1): the cycle through hop2 has reward 0.
    with pytest.raises(NonNegativeCycleError) as info:
        _parallel_edge_world(-5, -1, 1)
    assert set(info.value.witness) == {0, 1}
    # with hop2 = 1/2 the best cycle has -1/2: accepted
    assert _parallel_edge_world(-5, -1, F(1, 2)).n_states == 3


def test_huge_rewards_cycle_check_is_exact():
    # +10**30 then -10**30 sums to exactly 0: rejected.  10**30 - 1 then -10**30 sums to -1
    # (indistinguishable from 0 in float64): accepted.
    with pytest.raises(NonNegativeCycleError):
        _two_cycle_world(10**30, -(10**30))
    assert _two_cycle_world(10**30 - 1, -(10**30)).n_states == 3


def _everyone_hops_world(n_agents, big):
    # n agents on local states x, y, g.  hop swaps x <-> y, go enters g.  When every agent is
    # live and every agent hops, each earns `big`; any other live step earns -1.  So the only
    # cycles with all agents live use all-hop edges, e.g. (x,..,x) -> (y,..,y) -> (x,..,x), with
    # team reward 2 * n * big > 0; cycles with some agent terminated earn -1 per hop.
    def step(js, ja):
        everyone_hops = all(x != "g" for x in js) and all(a == "hop" for a in ja)
        nxt = tuple(
            x if x == "g" else ("g" if a == "go" else ("y" if x == "x" else "x")) for x, a in zip(js, ja, strict=True)
        )
        rew = tuple(0 if x == "g" else (big if everyone_hops else -1) for x in js)
        return nxt, rew

    return build_world(
        name=f"hop{n_agents}", local_states=[("x", "y", "g")] * n_agents, actions=[("hop", "go")] * n_agents,
        goals=[["g"]] * n_agents, step=step,
    )  # fmt: skip


@pytest.mark.parametrize("n_agents, big", [(2, 1), (2, 2**62 - 1), (3, 2**61)])
def test_positive_all_agent_cycle_is_rejected(n_agents, big):
    with pytest.raises(NonNegativeCycleError, match=r"\('[xy]', '[xy]'"):
        _everyone_hops_world(n_agents, big)


def test_positive_cycle_with_int64_overflowing_team_reward_is_rejected():
    # BUG (world._check_cycles_negative): the team reward of an edge is summed over agents in
    # int64 (reward_numerator[src, act, :].sum(axis=1)).  Here 3 agents each earn 2**62 - 1
    # (< 2**62, so the table stays int64) on the all-hop edges: the true team reward is
    # 3 (2**62 - 1) = 13835058055282163709 > 0 per edge, but the int64 sum wraps to
    # 13835058055282163709 - 2**64 = -4611686018427387907 < 0, every edge looks negative and
    # the world is accepted.  solve_task then fails with "value iteration did not reach a
    # fixed point".  Expected: NonNegativeCycleError on (x,x,x) -> (y,y,y) -> (x,x,x).
    with pytest.raises(NonNegativeCycleError):
        _everyone_hops_world(3, 2**62 - 1)


def test_boolean_reward_is_rejected():
    # BUG (minor, world._scale_rewards): as_fraction refuses booleans ("a reward must be a
    # number, got the boolean True"), but a nested list holding a bool becomes a numpy bool or
    # int array and is silently read as 1.  (build_world's object tables still go through
    # as_fraction and reject it.)
    with pytest.raises(GolemmError, match="boolean"):
        make(background_reward=[[[True], [-1]], [[0], [0]]])  # True on the (ignored) go step


def _half_terminated_cycle(cycle_reward):
    # Agent 0: s0 --any--> G0 (terminates).  Agent 1 on p, q, G1: 'a' swaps p <-> q with reward
    # cycle_reward, 'b' enters G1.  Once agent 0 sits on G0 (earning 0), (G0,p) <-> (G0,q)
    # is a cycle of joint states that are not all terminated, with team reward 2 * cycle_reward.
    def step(js, ja):
        x0, x1 = js
        n0 = "G0"
        if x1 == "G1":
            n1 = "G1"
        elif ja[1] == "a":
            n1 = "q" if x1 == "p" else "p"
        else:
            n1 = "G1"
        r0 = 0 if x0 == "G0" else -1
        r1 = 0 if x1 == "G1" else (cycle_reward if ja[1] == "a" else -1)
        return (n0, n1), (r0, r1)

    return build_world(
        name="half-terminated", local_states=[("s0", "G0"), ("p", "q", "G1")],
        actions=[("a", "b"), ("a", "b")], goals=[["G0"], ["G1"]], step=step,
    )  # fmt: skip


def test_zero_cycle_with_one_agent_terminated():
    with pytest.raises(
        NonNegativeCycleError, match=r"\('G0', '[pq]'\) -> \('G0', '[pq]'\) -> \('G0', '[pq]'\)"
    ) as info:
        _half_terminated_cycle(0)
    world_states = {("G0", "p"), ("G0", "q")}
    # the witness is a closed cycle of joint-state indices; map back through a valid twin
    twin = _half_terminated_cycle(F(-1, 100))
    labels = [twin.state_label(s) for s in info.value.witness]
    assert labels[0] == labels[-1] and set(labels) == world_states


def test_negative_cycle_with_one_agent_terminated_is_accepted():
    world = _half_terminated_cycle(F(-1, 100))
    assert world.n_states == 6


def test_validation_order_termination_before_cycles():
    # A world with both a trap (t) and a zero self-loop at a: the docstring order says
    # termination is checked before cycles.
    with pytest.raises(NoTerminationError):
        World.from_tables(
            name="both", local_states=[["a", "t", "g"]], actions=[["go", "wait"]], goals=[[2]],
            joint_states=[[0], [1], [2]], next_state=[[2, 0], [1, 1], [2, 2]],
            background_reward=[[[-1], [0]], [[-1], [-1]], [[0], [0]]],
        )  # fmt: skip


def test_zero_reward_step_not_on_a_cycle_is_accepted():
    # a --any--> b with reward 0 (not on a cycle); b --go--> g, b --wait--> b (-1).
    # V(b) = 4 (terminal), V(a) = 0 + 4 = 4.
    world = World.from_tables(
        name="zero-step", local_states=[["a", "b", "g"]], actions=[["go", "wait"]], goals=[[2]],
        joint_states=[[0], [1], [2]], next_state=[[1, 1], [2, 1], [2, 2]],
        background_reward=[[[0], [0]], [[-1], [-1]], [[0], [0]]],
    )  # fmt: skip
    sol = solve_task(world, Task.from_rewards(world, [[4]]))
    assert list(sol.v) == [4, 4, 0]
    assert RewardBounds.of(world, Task.from_rewards(world, [[4]])) == RewardBounds(-1, 4)


# ------------------------------------------------------------------ RewardBoundsError
def test_bounds_need_negative_r_min():
    with pytest.raises(RewardBoundsError, match="the paper needs r_min < 0, got r_min = 0"):
        RewardBounds(r_min=0, r_max=1)


def test_bounds_need_nonnegative_r_max():
    with pytest.raises(RewardBoundsError, match="the paper needs r_max >= 0, got r_max = -1/2"):
        RewardBounds(r_min=-1, r_max=F(-1, 2))


def test_bounds_accept_r_max_zero():
    b = RewardBounds(r_min="-1/3", r_max=0)
    assert b.r_min == F(-1, 3) and b.r_max == 0


def test_terminal_reward_outside_bounds():
    world = make()
    task = Task.from_rewards(world, [[10]], name="big")
    with pytest.raises(
        RewardBoundsError,
        match=r"terminal reward 10 of agent 0 at goal 'g' in task 'big' is outside "
        r"\[r_min, r_max\] = \[-1, 5\]",
    ) as info:
        RewardBounds(-1, 5).check(world, task)
    assert info.value.witness == ("big", 0, "g", 10)


def test_terminal_reward_below_bounds():
    world = make()
    task = Task.from_rewards(world, [[F(-3, 2)]], name="low")
    with pytest.raises(RewardBoundsError, match=r"terminal reward -3/2 .* is outside"):
        RewardBounds(-1, 5).check(world, task)


def test_background_reward_outside_bounds():
    world = make()
    with pytest.raises(
        RewardBoundsError,
        match=r"background reward -1 of agent 0 at state \('a',\) action \('wait',\) is outside "
        r"\[r_min, r_max\] = \[-1/2, 5\]",
    ) as info:
        RewardBounds(F(-1, 2), 5).check(world, Task.from_rewards(world, [[1]]))
    assert info.value.witness == (0, 1, 0, F(-1))


def test_background_reward_on_terminating_step_is_not_bounded():
    # the background -100 on a --go--> g is never paid (the terminal reward replaces it),
    # so neither check() nor of() looks at it.
    world = make(background_reward=[[[-100], [-1]], [[0], [0]]])
    task = Task.from_rewards(world, [[2]])
    RewardBounds(-1, 2).check(world, task)
    assert RewardBounds.of(world, task) == RewardBounds(-1, 2)


def test_bounds_of_with_no_negative_reward():
    # a --go--> g is the only transition out of a: the only payable rewards are the terminal 5.
    world = World.from_tables(
        name="no-negative", local_states=[["a", "g"]], actions=[["go"]], goals=[[1]],
        joint_states=[[0], [1]], next_state=[[1], [1]], background_reward=[[[-1]], [[0]]],
    )  # fmt: skip
    task = Task.from_rewards(world, [[5]])
    # Section 2 only needs some r_min < 0; with no negative reward the documented choice is -1.
    assert RewardBounds.of(world, task) == RewardBounds(-1, 5)
    assert RewardBounds.of(world, Task.background(world)) == RewardBounds(-1, 0)


def test_bounds_of_rational_rewards():
    # payable background -1 (wait); terminal rewards 5/2 and -3/4 over two tasks
    world = make()
    t1 = Task.from_rewards(world, [[F(5, 2)]])
    t2 = Task.from_rewards(world, [["-3/4"]])
    assert RewardBounds.of(world, t1, t2) == RewardBounds(-1, F(5, 2))
    world2 = make(background_reward=[[[-1], [F(-1, 3)]], [[0], [0]]])
    assert RewardBounds.of(world2, t1, t2) == RewardBounds(F(-3, 4), F(5, 2))


# ------------------------------------------------------------------ InvalidTaskError
def two_goal_world():
    # agent 0 goals {g, h}; agent 1 goal {g}
    def step(js, ja):
        nxt = tuple("g" if x == "s" else x for x in js)
        return nxt, tuple(-1 if x == "s" else 0 for x in js)

    return build_world(
        name="two-goal", local_states=[("s", "g", "h"), ("s", "g")], actions=[("go",)] * 2,
        goals=[["g", "h"], ["g"]], step=step,
    )  # fmt: skip


def test_task_wrong_number_of_agents():
    world = two_goal_world()
    with pytest.raises(InvalidTaskError, match=r"task 't' gives rewards for 1 agents, world two-goal has 2"):
        Task.from_rewards(world, [[1, 2]], name="t")


def test_task_wrong_number_of_goals():
    world = two_goal_world()
    with pytest.raises(InvalidTaskError, match=r"gives agent 0 1 goal rewards, it has 2 goals"):
        Task.from_rewards(world, [[1], [2]])
    with pytest.raises(InvalidTaskError, match=r"gives agent 1 2 goal rewards, it has 1 goals"):
        Task.from_rewards(world, [[1, 2], [3, 4]])


def test_flat_task_needs_identical_goal_sets():
    world = two_goal_world()
    with pytest.raises(
        InvalidTaskError,
        match="a flat list of goal rewards needs every agent to have the same goals",
    ):
        Task.from_rewards(world, [1, 2])


def test_flat_task_on_identical_goal_sets():
    world = two_agent([[3], [3], [3], [3]], [[[-1, -1]], [[-1, 0]], [[0, -1]], [[0, 0]]])
    task = Task.from_rewards(world, ["7/2"])
    assert task.goal_reward == ((F(7, 2),), (F(7, 2),))


def test_mismatched_task_rejected_by_solver_and_bounds():
    world = two_goal_world()
    bad = Task(((F(1),), (F(1),)), name="bad")  # agent 0 has two goals
    with pytest.raises(InvalidTaskError, match="gives agent 0 1 goal rewards"):
        solve_task(world, bad)
    with pytest.raises(InvalidTaskError):
        RewardBounds(-1, 1).check(world, bad)


def test_every_error_is_a_golemm_error_and_a_value_error():
    errors = (
        MalformedWorldError, TransitionOutOfRangeError, GoalNotAbsorbingError, NoTerminationError,
        NonNegativeCycleError, RewardBoundsError, InvalidTaskError,
    )  # fmt: skip
    for cls in errors:
        assert issubclass(cls, GolemmError) and issubclass(cls, ValueError)


# ====================================================================== compact tables (issue 13)
def _two_state_world(next_state, rewards):
    return World.from_tables(name="compact", local_states=[[0, 1, 2, 3]], actions=[["x", "y"]], goals=[[3]],
                             joint_states=[[0], [1], [2], [3]], next_state=next_state, background_reward=rewards)


def test_compact_dtypes_hold_every_value_exactly():
    """int32 successors, and rewards in the smallest dtype of their largest magnitude: -127..127 in int8,
    -128 (whose negation int8 cannot hold) in int16, 2**40 in int64; the values read back unchanged."""
    import numpy as np

    ns = [[1, 3], [2, 3], [0, 3], [3, 3]]
    for step, dtype in ((-1, np.int8), (-127, np.int8), (-128, np.int16), (-(2**40), np.int64)):
        rewards = np.where(np.arange(4)[:, None, None] < 3, step, 0) * np.ones((4, 2, 1), dtype=np.int64)
        world = _two_state_world(ns, rewards)
        assert world.next_state.dtype == np.int32
        assert world.reward_numerator.dtype == dtype, step
        assert int(world.reward_numerator[0, 0, 0]) == step
        assert RewardBounds.of(world).r_min == step


def test_out_of_range_successors_are_refused_not_wrapped():
    """A successor 2**32 + 1 would wrap to the valid state 1 in int32: it is refused, naming its value."""
    import numpy as np

    rewards = np.where(np.arange(4)[:, None, None] < 3, -1, 0) * np.ones((4, 2, 1), dtype=np.int64)
    ns = np.array([[1, 3], [2, 3], [0, 3], [3, 3]], dtype=np.int64)
    ns[0, 0] = 2**32 + 1
    with pytest.raises(TransitionOutOfRangeError, match="4294967297"):
        _two_state_world(ns, rewards)


def test_skewed_costs_do_not_wrap_in_a_compact_dtype():
    """Tripling agent 0's costs of -50 (int8 numerators) gives -150, not the int8 wrap-around +106 (which
    would make the skewed world's policy take the costly loop, or the world invalid)."""
    import numpy as np

    from golemm_verify.claims.base import Context
    from golemm_verify.claims.symmetry import asymmetric_policy

    world = World.from_tables(
        name="costly-loop", local_states=[[0, 1], [0, 1]], actions=[["loop", "go"], ["loop", "go"]],
        goals=[[1], [1]], joint_states=[[0, 0], [1, 1]],
        next_state=[[0, 1, 1, 1], [1, 1, 1, 1]],
        background_reward=[[[-50, -50], [-50, -50], [-50, -50], [-50, -50]], [[0, 0]] * 4],
    )
    assert world.reward_numerator.dtype == np.int8
    ctx = Context(world, Task.from_rewards(world, [[0], [0]]), Task.from_rewards(world, [[1], [1]]))
    policy = asymmetric_policy(ctx)
    assert world.action_label(int(policy[0, 0])) != ("loop", "loop")
