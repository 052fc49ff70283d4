"""The learners' hot loops, compiled with numba when it is installed (:mod:`golemm_verify.core._jit`).

Every kernel is a pure function of arrays: tables in, tables updated in place,
and an explicit random state ``rng`` (one ``uint64``, advanced by SplitMix64)
so that no global random state is touched and a run is reproducible from its
seed, in chunks, whether compiled or not.  The walker state ``walker =
[s, g, t]`` (current joint state, episode joint goal, steps into the episode;
``s = -1`` before the first episode) carries an episode across chunks, so that
training for ``a + b`` steps equals training ``a`` then ``b``.

Shapes: ``next_state[s, a]``; ``done[s]``; ``agent_reward[i, s, a, k]``
(Definition 1's ``R-bar^i``, or the task reward with one goal slot); ``team_reward[s, a, g]`` (Definition
2's ``R-bar(s, g, a, P(s, a))``, precomputed: :func:`~golemm_verify.learning.simulator.extended_reward_table`);
``joint_goals[g, i]``; the storage plan's ``row[s, g]``, ``perm[s, g]``,
``action_map[p, a]``, ``identity_perm`` (the ``p`` whose map is the identity, or -1), ``update_ptr``,
``update_goals`` and, per update slot, ``update_rows``, ``update_perms``
(:mod:`golemm_verify.learning.storage`); ``q[row, a]``, ``vmax[row]`` (the row maximum, kept up to date),
``visits[row, a]`` (GOL and CQL count the steps taken per ``(s, a)`` in ``pending`` and add them to
``visits`` through the update slots at the end of a call and whenever the library changes:
:func:`flush_visits`).
"""

from __future__ import annotations

import numpy as np

from ..core._jit import njit

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)
_S30 = np.uint64(30)
_S27 = np.uint64(27)
_S31 = np.uint64(31)
_S11 = np.uint64(11)
_INV53 = 1.0 / 9007199254740992.0


@njit
def next_uniform(rng):
    """A float in [0, 1) from SplitMix64 state ``rng[0]`` (advanced)."""
    z = rng[0] + _GOLDEN
    rng[0] = z
    z = (z ^ (z >> _S30)) * _MIX1
    z = (z ^ (z >> _S27)) * _MIX2
    z = z ^ (z >> _S31)
    return float(z >> _S11) * _INV53


@njit
def next_index(rng, n):
    """An int in [0, n) drawn uniformly."""
    k = int(next_uniform(rng) * n)
    return k if k < n else n - 1


@njit
def _unsigned(i):
    """The index ``i >= 0`` as uint64: numba indexes with an unsigned integer without the negative-index
    wrap-around (a shift, a mask and an add per index), which the hot loop's loaded indices never need."""
    return np.uint64(i)


@njit
def _greedy_random(q, r, amap, n_actions, rng):
    """argmax_a q[r, amap[a]], ties broken uniformly at random (``r >= 0``)."""
    r = _unsigned(r)
    best = -np.inf
    choice = 0
    ties = 0
    for a in range(n_actions):
        v = q[r, _unsigned(amap[a])]
        if v > best:
            best = v
            choice = a
            ties = 1
        elif v == best:
            ties += 1
            if next_index(rng, ties) == 0:
                choice = a
    return choice


@njit
def _greedy_random_row(q, r, n_actions, rng):
    """argmax_a q[r, a], ties broken uniformly at random (``_greedy_random`` with the identity action map)."""
    r = _unsigned(r)
    best = -np.inf
    choice = 0
    ties = 0
    for a in range(n_actions):
        v = q[r, a]
        if v > best:
            best = v
            choice = a
            ties = 1
        elif v == best:
            ties += 1
            if next_index(rng, ties) == 0:
                choice = a
    return choice


@njit
def _row_max(q, r):
    m = q[r, 0]
    for a in range(1, q.shape[1]):
        if q[r, a] > m:
            m = q[r, a]
    return m


@njit
def _rebuild_library(found, joint_goals, goal_ok, slot_of, members, library, slot_active):
    """Joint library = joint goals of the set whose every agent's goal is found; the update slots they use."""
    n_goals = joint_goals.shape[0]
    n_agents = joint_goals.shape[1]
    m = 0
    for g in range(n_goals):
        if not goal_ok[g]:
            continue
        ok = True
        for i in range(n_agents):
            if not found[i, joint_goals[g, i]]:
                ok = False
                break
        if ok:
            members[m] = g
            m += 1
    library[0] = m
    slot_active[:] = False
    for s in range(slot_of.shape[0]):
        for j in range(m):
            k = slot_of[s, members[j]]
            if k >= 0:
                slot_active[k] = True


@njit
def flush_visits(pending, touched, n_touched, visits, update_ptr, update_rows, update_perms, action_map,
                 slot_active):
    """Add the pending step counts to ``visits``: each step at ``(s, a)`` updated, once per active slot
    ``j`` of ``s``, the entry ``(update_rows[j], action_map[update_perms[j], a])``.

    ``touched[:n_touched[0]]`` lists the flat ``s * A + a`` with a nonzero count; they are reset to 0.
    """
    n_actions = pending.shape[1]
    for t in range(n_touched[0]):
        s = touched[t] // n_actions
        a = touched[t] - s * n_actions
        c = pending[s, a]
        pending[s, a] = 0
        for j in range(update_ptr[s], update_ptr[s + 1]):
            if slot_active[j]:
                visits[update_rows[j], action_map[update_perms[j], a]] += c
    n_touched[0] = 0


@njit
def gol_train(next_state, done, team_reward, joint_goals, row, perm, action_map, update_ptr, update_goals,
              update_rows, update_perms, q, vmax, visits, pending, touched, n_touched, starts, alpha, epsilon,
              max_episode_steps, n_steps, rng, walker, members, library, slot_active, growing, terminated,
              goal_index, found, goal_ok, slot_of, identity_perm, check_active):
    """Algorithm 1 (goal-oriented learning) for ``n_steps`` environment steps; returns episodes finished.

    Per episode: a start from ``starts`` and a joint goal ``g`` uniformly from
    the library ``members[:library[0]]`` (every joint goal when pre-filled; an
    empty library means uniformly random joint actions for the episode).  Per
    step: epsilon-greedy on ``Q-bar(s, g, .)`` (random ties), then for every
    joint goal of the state's update list whose slot is active (used by a
    library goal) the Q-learning update with the extended reward ``R-bar(s, g',
    a, s')`` and target 0 past an all-terminated ``s'``.  An episode ends when
    every agent is done or after ``max_episode_steps`` steps (truncation: no
    special update).

    ``growing``: agent ``i`` finds goal ``k`` when it first terminates there
    (``found[i, k]``, before the step's updates, as the authors' ``add_goal``);
    the library is then every joint goal with ``goal_ok`` whose agents' goals
    are all found, and ``slot_active`` the update slots (``slot_of[s, g]``) its
    goals use.  Acting reads the row directly when ``perm[s, g]`` is ``identity_perm`` (every ``(s, g)``
    without Theorem 7); an update reads the step's column for its slot's permutation from ``cols[p] =
    action_map[p, a]``, filled once per step (one load per slot, no branch on the plan).  ``check_active``:
    False when every slot is and stays active (a pre-filled library of every joint goal), so
    ``slot_active`` need not be read.
    """
    n_agents = joint_goals.shape[1]
    n_actions = next_state.shape[1]
    cols = np.empty(action_map.shape[0], dtype=np.int64)
    episodes = 0
    s = walker[0]
    g = walker[1]
    t = walker[2]
    for _ in range(n_steps):
        if s < 0:
            s = starts[next_index(rng, starts.shape[0])]
            m = library[0]
            g = members[next_index(rng, m)] if m > 0 else -1
            t = 0
        su = _unsigned(s)  # s >= 0 here, as are a, s2 and (when acting greedily) g: index with uint64
        if g < 0:
            a = next_index(rng, n_actions)
        elif next_uniform(rng) < epsilon:
            a = next_index(rng, n_actions)
        elif perm[su, _unsigned(g)] == identity_perm:
            a = _greedy_random_row(q, row[su, _unsigned(g)], n_actions, rng)
        else:
            a = _greedy_random(q, row[su, _unsigned(g)], action_map[perm[su, _unsigned(g)]], n_actions, rng)
        au = _unsigned(a)
        s2 = next_state[su, au]
        s2u = _unsigned(s2)
        terminal = done[s2u]
        if growing:
            changed = False
            for i in range(n_agents):
                if terminated[s2, i] and not terminated[s, i]:
                    k = goal_index[s2, i]
                    if not found[i, k]:
                        found[i, k] = True
                        changed = True
            if changed:
                flush_visits(pending, touched, n_touched, visits, update_ptr, update_rows, update_perms, action_map,
                             slot_active)
                _rebuild_library(found, joint_goals, goal_ok, slot_of, members, library, slot_active)
        for p in range(cols.shape[0]):
            cols[p] = action_map[p, au]
        for j in range(_unsigned(update_ptr[su]), _unsigned(update_ptr[_unsigned(s + 1)])):
            if check_active and not slot_active[j]:
                continue
            gg = _unsigned(update_goals[j])
            target = team_reward[su, au, gg]
            if not terminal:
                target += vmax[_unsigned(row[s2u, gg])]
            rr = _unsigned(update_rows[j])
            col = _unsigned(cols[_unsigned(update_perms[j])])
            old = q[rr, col]
            new = old + alpha * (target - old)
            q[rr, col] = new
            if new >= vmax[rr]:
                vmax[rr] = new
            elif old == vmax[rr]:
                vmax[rr] = _row_max(q, rr)
        c = pending[su, au]
        if c == 0:
            touched[n_touched[0]] = s * n_actions + a
            n_touched[0] += 1
        pending[su, au] = c + 1
        t += 1
        if terminal or t >= max_episode_steps:
            episodes += 1
            s = -1
        else:
            s = s2
    flush_visits(pending, touched, n_touched, visits, update_ptr, update_rows, update_perms, action_map,
                 slot_active)
    walker[0] = s
    walker[1] = g
    walker[2] = t
    return episodes


@njit
def _greedy_first(q, r, amap, n_actions):
    best = q[r, amap[0]]
    choice = 0
    for a in range(1, n_actions):
        v = q[r, amap[a]]
        if v > best:
            best = v
            choice = a
    return choice


@njit
def gol_greedy_returns(next_state, done, reward_num, joint_goals, row, perm, action_map, q, starts, max_len):
    """Exact returns (integer numerators) of the greedy joint world policy for every (start, joint goal).

    ``reward_num[i, s, a, k]`` are the exact numerators of ``R-bar^i``; ties go
    to the smallest joint action.  ``proper[j, g]`` is False when the rollout
    did not terminate every agent within ``max_len`` steps (a greedy cycle; ``out[j, g]`` is then 0).
    The greedy policy of one goal is deterministic and stationary, so a rollout that revisits a state never
    ends: each state's action and return-to-go is computed once per goal for all starts.
    """
    n_agents = reward_num.shape[0]
    n_actions = next_state.shape[1]
    n_goals = joint_goals.shape[0]
    n_states = next_state.shape[0]
    out = np.zeros((starts.shape[0], n_goals), dtype=np.int64)
    proper = np.zeros((starts.shape[0], n_goals), dtype=np.bool_)
    status = np.zeros(n_states, dtype=np.int8)  # 0 unseen, 1 on the current rollout, 2 ends, 3 never ends
    to_go = np.zeros(n_states, dtype=np.int64)
    length = np.zeros(n_states, dtype=np.int64)
    path = np.empty(n_states, dtype=np.int64)
    action = np.empty(n_states, dtype=np.int64)
    for g in range(n_goals):
        status[:] = 0
        for j in range(starts.shape[0]):
            s = starts[j]
            n = 0
            while not done[s] and status[s] == 0:
                status[s] = 1
                path[n] = s
                n += 1
                action[s] = _greedy_first(q, row[s, g], action_map[perm[s, g]], n_actions)
                s = next_state[s, action[s]]
            ends = done[s] or status[s] == 2
            total = to_go[s] if status[s] == 2 else 0
            steps = length[s] if status[s] == 2 else 0
            for k in range(n - 1, -1, -1):
                p = path[k]
                if ends:
                    for i in range(n_agents):
                        total += reward_num[i, p, action[p], joint_goals[g, i]]
                    steps += 1
                    to_go[p] = total
                    length[p] = steps
                    status[p] = 2
                else:
                    status[p] = 3
            s = starts[j]
            if done[s]:
                proper[j, g] = True
            elif status[s] == 2 and length[s] <= max_len:
                out[j, g] = to_go[s]
                proper[j, g] = True
    return out, proper


@njit
def _shifted(value, live, shift, s, g):
    """``value + sum_i shift[g, i] 1[s^i live]``, added agent by agent (Theorem 5's correction, proof form)."""
    for i in range(live.shape[1]):
        if live[s, i]:
            value += shift[g, i]
    return value


@njit
def _inferred_action(q, row_max, row, perm, action_map, live, shift, s, n_actions, goals):
    """argmax_a max_{g in goals} {Q-bar(s, g, a) + sum_i shift[g, i] 1[s^i live]} (Theorem 5, proof form).

    First on ties (the smallest action whose max over goals is the largest).  Adding a constant rounds
    monotonically, so the largest inferred value is the largest shifted row maximum ``row_max[row[s, g]]``
    (each action map permutes the joint actions), and only the joint goals attaining it can hold the chosen
    action: the max over every ``(g, a)`` reads ``|goals|`` row maxima and the entries of those goals only.
    """
    best = -np.inf
    for g in goals:
        v = _shifted(row_max[row[s, g]], live, shift, s, g)
        if v > best:
            best = v
    choice = n_actions
    for g in goals:
        if choice == 0:
            break
        if _shifted(row_max[row[s, g]], live, shift, s, g) != best:
            continue
        r = row[s, g]
        m = perm[s, g]
        for a in range(choice):  # an action after the current choice cannot be the first to attain best
            if _shifted(q[r, action_map[m, a]], live, shift, s, g) == best:
                choice = a
                break
    return choice if choice < n_actions else 0


@njit
def inferred_greedy_returns(next_state, done, live, team_reward_num, shift, row, perm, action_map, q, row_max,
                            starts, max_len, goals):
    """Exact returns under task ``M2`` of the policy inferred zero-shot from a learned WVF, per start.

    The max runs over the joint goals ``goals`` (indices; every joint goal for the paper's ``G``);
    ``row_max[r]`` is ``max_a q[r, a]``.
    ``proper[j]`` is False when the rollout from ``starts[j]`` does not end every agent within ``max_len``
    steps (``out[j]`` is then 0).  The inferred policy is deterministic and stationary, so a rollout that
    revisits a state never ends: each state's action and return-to-go is computed once for all starts.
    """
    n_actions = next_state.shape[1]
    n_states = next_state.shape[0]
    out = np.zeros(starts.shape[0], dtype=np.int64)
    proper = np.zeros(starts.shape[0], dtype=np.bool_)
    status = np.zeros(n_states, dtype=np.int8)  # 0 unseen, 1 on the current rollout, 2 ends, 3 never ends
    to_go = np.zeros(n_states, dtype=np.int64)  # return-to-go of a state with status 2
    length = np.zeros(n_states, dtype=np.int64)  # its steps until every agent has ended
    path = np.empty(n_states, dtype=np.int64)
    action = np.empty(n_states, dtype=np.int64)
    for j in range(starts.shape[0]):
        s = starts[j]
        n = 0
        while not done[s] and status[s] == 0:
            status[s] = 1
            path[n] = s
            n += 1
            action[s] = _inferred_action(q, row_max, row, perm, action_map, live, shift, s, n_actions, goals)
            s = next_state[s, action[s]]
        ends = done[s] or status[s] == 2
        total = to_go[s] if status[s] == 2 else 0
        steps = length[s] if status[s] == 2 else 0
        for k in range(n - 1, -1, -1):
            p = path[k]
            if ends:
                total += team_reward_num[p, action[p]]
                steps += 1
                to_go[p] = total
                length[p] = steps
                status[p] = 2
            else:
                status[p] = 3
        s = starts[j]
        if not done[s] and status[s] == 2 and length[s] <= max_len:
            out[j] = to_go[s]
            proper[j] = True
        elif done[s]:
            proper[j] = True
    return out, proper


@njit
def iql_train(next_state, done, terminated, observation, strides, n_local_actions, agent_reward,
              q, visits, starts, alpha, epsilon, max_episode_steps, n_steps, rng, walker):
    """Independent Q-learning: agent ``i`` learns ``Q_i(o_i, a_i)`` from its own reward stream.

    ``observation[i, s]`` is agent ``i``'s observation index of joint state
    ``s``; ``q[i, o, a_i]`` (padded to the largest action count);
    ``agent_reward[i, s, a]`` the reward agent ``i`` learns from.  Agents pick
    epsilon-greedy local actions independently; an agent that has terminated
    no longer learns; its target is 0 on the step it terminates.
    """
    n_agents = terminated.shape[1]
    episodes = 0
    s = walker[0]
    t = walker[2]
    local = np.zeros(n_agents, dtype=np.int64)
    for _ in range(n_steps):
        if s < 0:
            s = starts[next_index(rng, starts.shape[0])]
            t = 0
        a = 0
        for i in range(n_agents):
            k = n_local_actions[i]
            if next_uniform(rng) < epsilon:
                local[i] = next_index(rng, k)
            else:
                o = observation[i, s]
                best = -np.inf
                ties = 0
                for b in range(k):
                    v = q[i, o, b]
                    if v > best:
                        best = v
                        local[i] = b
                        ties = 1
                    elif v == best:
                        ties += 1
                        if next_index(rng, ties) == 0:
                            local[i] = b
            a += local[i] * strides[i]
        s2 = next_state[s, a]
        for i in range(n_agents):
            if terminated[s, i]:
                continue
            o = observation[i, s]
            target = agent_reward[i, s, a]
            if not terminated[s2, i]:
                o2 = observation[i, s2]
                m = q[i, o2, 0]
                for b in range(1, n_local_actions[i]):
                    if q[i, o2, b] > m:
                        m = q[i, o2, b]
                target += m
            q[i, o, local[i]] += alpha * (target - q[i, o, local[i]])
            visits[i, o, local[i]] += 1
        t += 1
        if done[s2] or t >= max_episode_steps:
            episodes += 1
            s = -1
        else:
            s = s2
    walker[0] = s
    walker[2] = t
    return episodes


@njit
def iql_greedy_returns(next_state, done, terminated, observation, strides, n_local_actions, team_reward_num, q,
                       starts, max_len):
    """Exact team returns of the independent agents' greedy joint policy (first action on ties), per start."""
    n_agents = terminated.shape[1]
    out = np.zeros(starts.shape[0], dtype=np.int64)
    proper = np.zeros(starts.shape[0], dtype=np.bool_)
    for j in range(starts.shape[0]):
        s = starts[j]
        total = 0
        for _ in range(max_len):
            if done[s]:
                break
            a = 0
            for i in range(n_agents):
                o = observation[i, s]
                best = q[i, o, 0]
                choice = 0
                for b in range(1, n_local_actions[i]):
                    if q[i, o, b] > best:
                        best = q[i, o, b]
                        choice = b
                a += choice * strides[i]
            total += team_reward_num[s, a]
            s = next_state[s, a]
        out[j] = total
        proper[j] = done[s]
    return out, proper


@njit
def greedy_returns_random_ties(next_state, done, team_reward, row, perm, action_map, q, starts, goals, max_len,
                               rng):
    """Float returns (task reward) of goal-conditioned greedy rollouts with random ties, per (start, goal).

    The authors' convergence check (``golearner.py:660-690``, ``:347``): ``np.random.choice`` over the
    maximising actions at every step, returns summed in floating point.  ``goals`` are joint goal indices
    (``[0]`` with a task plan: CQL).  ``proper[j, k]`` is False when ``max_len`` steps did not end it.
    """
    n_actions = next_state.shape[1]
    out = np.zeros((starts.shape[0], goals.shape[0]))
    proper = np.zeros((starts.shape[0], goals.shape[0]), dtype=np.bool_)
    for j in range(starts.shape[0]):
        for k in range(goals.shape[0]):
            g = goals[k]
            s = starts[j]
            total = 0.0
            for _ in range(max_len):
                if done[s]:
                    break
                a = _greedy_random(q, row[s, g], action_map[perm[s, g]], n_actions, rng)
                total += team_reward[s, a]
                s = next_state[s, a]
            out[j, k] = total
            proper[j, k] = done[s]
    return out, proper


@njit
def iql_returns_random_ties(next_state, done, observation, strides, n_local_actions, team_reward, q, starts,
                            max_len, rng):
    """Float team returns of the independent agents' greedy joint policy with random ties, per start."""
    n_agents = observation.shape[0]
    out = np.zeros(starts.shape[0])
    proper = np.zeros(starts.shape[0], dtype=np.bool_)
    for j in range(starts.shape[0]):
        s = starts[j]
        total = 0.0
        for _ in range(max_len):
            if done[s]:
                break
            a = 0
            for i in range(n_agents):
                o = observation[i, s]
                best = -np.inf
                choice = 0
                ties = 0
                for b in range(n_local_actions[i]):
                    v = q[i, o, b]
                    if v > best:
                        best = v
                        choice = b
                        ties = 1
                    elif v == best:
                        ties += 1
                        if next_index(rng, ties) == 0:
                            choice = b
                a += choice * strides[i]
            total += team_reward[s, a]
            s = next_state[s, a]
        out[j] = total
        proper[j] = done[s]
    return out, proper
