"""Compiled inner loops of the layered solver (numba through :func:`golemm_verify.core._jit.njit`).

Every kernel works on one *value dtype*: ``int64`` numerators (exact mode) or
``float64`` (float mode).  The world's tables come in their compact dtypes (``next_state``
int32, background numerators as small as int8, :class:`~golemm_verify.world.World`); every
reward is widened to ``int64`` before it is scaled.  Rewards are always summed as ``int64`` numerators and
converted once per ``(s, g, a)`` by :func:`to_value`, exactly as the plain solver
converts its integer team-reward table (``float64(r) / den``), so that both
solvers add the same floats in the same order.

Without numba the kernels run as plain Python with identical results (slowly).
"""

from __future__ import annotations

import numpy as np

from .._jit import HAVE_NUMBA, njit


def to_value(r_int, den, like):
    """``r_int`` in the dtype of ``like``: unchanged for int64, ``float64(r_int) / den`` for floats."""
    if isinstance(like, (float, np.floating)):
        return np.float64(r_int) / np.float64(den)
    return r_int


if HAVE_NUMBA:  # pragma: no cover - depends on the install
    from numba import types
    from numba.extending import overload

    @overload(to_value)
    def _to_value_overload(r_int, den, like):
        if isinstance(like, types.Float):
            return lambda r_int, den, like: np.float64(r_int) / np.float64(den)
        return lambda r_int, den, like: r_int


@njit
def step_reward(s, a, digits, live_mask, term_at, background, scale, goal_reward, penalty):
    """Scaled extended team reward ``R-bar(s, g, a)`` (Definitions 1-2) of the live agents of ``live_mask``.

    ``digits[i]`` is agent ``i``'s assigned goal index, or -1 for none (a task's reward ``R_M``, Section 2:
    every goal pays its own terminal reward); terminated agents earn 0.
    """
    r = 0
    for i in range(term_at.shape[2]):
        if (live_mask >> i) & 1 == 0:
            continue
        k = term_at[s, a, i]
        if k >= 0:
            r += goal_reward[i, k] if (k == digits[i] or digits[i] < 0) else penalty
        else:
            r += np.int64(background[s, a, i]) * scale
    return r


@njit
def layer_edges(states, next_state, mask, pos, layer_mask, background, scale, den, like):
    """Reverse CSR of the internal edges of one layer, straight from the world's tables.

    An internal edge ``l -> t`` is an action of ``s = states[l]`` whose successor ``P(s, a) != s`` lies in
    the same layer (nobody terminates: background rewards only, ``sum_i R_B^i * scale``, in the value
    dtype of ``like``); parallel edges are merged by their largest weight.  Returns ``ptr``
    (n_local + 1), ``pred``, ``w`` (the predecessors of local state ``t`` are
    ``pred[ptr[t]:ptr[t + 1]]``) and whether some internal reward is > 0 (label setting is then not exact).
    """
    n_local = len(states)
    n_actions = next_state.shape[1]
    count = np.zeros(n_local + 1, dtype=np.int64)
    for ls in range(n_local):
        s = states[ls]
        for a in range(n_actions):
            s2 = next_state[s, a]
            if mask[s2] == layer_mask and s2 != s:
                count[pos[s2] + 1] += 1
    for t in range(n_local):
        count[t + 1] += count[t]
    fill = count[:-1].copy()
    pred = np.empty(count[n_local], dtype=np.int32)  # local indices: layers have fewer than 2**31 states
    w = np.full(count[n_local], like)  # the value dtype of like
    positive = False
    for ls in range(n_local):
        s = states[ls]
        for a in range(n_actions):
            s2 = next_state[s, a]
            if mask[s2] == layer_mask and s2 != s:
                r = 0
                for i in range(background.shape[2]):
                    r += np.int64(background[s, a, i]) * scale
                if r > 0:
                    positive = True
                t = pos[s2]
                pred[fill[t]] = np.int32(ls)
                w[fill[t]] = to_value(r, den, like)
                fill[t] += 1
    ptr, pred, w = _merge_parallel(n_local, count, pred, w)
    return ptr, pred, w, positive


@njit
def _merge_parallel(n_local, count, pred, w):
    """Merge parallel edges (same p -> t) of a reverse CSR in place, keeping the largest weight."""
    seen = np.full(n_local, -1, dtype=np.int64)
    ptr = np.zeros(n_local + 1, dtype=np.int64)
    out = 0
    for t in range(n_local):
        start = out
        for k in range(count[t], count[t + 1]):
            p = pred[k]
            if seen[p] >= start:
                j = seen[p]
                if w[k] > w[j]:
                    w[j] = w[k]
            else:
                seen[p] = out
                pred[out] = p
                w[out] = w[k]
                out += 1
        ptr[t + 1] = out
    return ptr, pred[:out], w[:out]  # views: no second copy of the edges at the peak


@njit
def exit_values(layer_states, goals, mask, layer_mask, next_state, pos, offset, n_goals,
                stride, sizes, term_at, background, scale, goal_reward, penalty, v_flat, v_layer, unknown, den):
    """``v_layer[l, g] = max`` over the actions of ``s = layer_states[l]`` that terminate an agent of
    ``R-bar(s, g, a) + V-bar(P(s, a), g)``, the successor read in its own (already solved) layer
    with the goals of its live agents only (Theorem 6); ``unknown`` where no such action exists.

    A live agent without a goal axis (``stride == 0``: the layers of a task, :func:`layers_of`) gets
    digit -1 and earns the task's reward at any goal."""
    n = len(sizes)
    live = ((1 << n) - 1) & ~layer_mask
    digits = np.zeros((len(goals), n), dtype=np.int64)
    for j in range(len(goals)):
        for i in range(n):
            digits[j, i] = (goals[j] // stride[layer_mask, i]) % sizes[i] if stride[layer_mask, i] > 0 else -1
    for ls in range(len(layer_states)):  # states and actions outside, goals inside: one scan of the actions
        s = layer_states[ls]
        for j in range(len(goals)):
            v_layer[ls, goals[j]] = unknown
        for a in range(next_state.shape[1]):
            s2 = next_state[s, a]
            m2 = mask[s2]
            if m2 == layer_mask:
                continue
            base = offset[m2] + pos[s2] * n_goals[m2]
            for j in range(len(goals)):
                r = step_reward(s, a, digits[j], live, term_at, background, scale, goal_reward, penalty)
                g2 = 0
                for i in range(n):
                    g2 += digits[j, i] * stride[m2, i]
                cand = to_value(r, den, unknown) + v_flat[base + g2]
                if cand > v_layer[ls, goals[j]]:
                    v_layer[ls, goals[j]] = cand


@njit
def label_setting(ptr, pred, w, goals, v_layer, unknown):
    """Dijkstra-like label setting per goal column of ``v_layer`` (exact when every internal edge
    weight is <= 0): ``V(p) = max(exit value, max over edges p -> t of w + V(t))``.

    ``v_layer[:, g]`` holds the exit values on entry and ``V-bar`` on return.
    """
    n_local = len(ptr) - 1
    capacity = len(pred) + n_local + 1
    heap_key = np.empty(capacity, dtype=v_layer.dtype)
    heap_node = np.empty(capacity, dtype=np.int32)
    settled = np.zeros(n_local, dtype=np.bool_)
    for j in range(len(goals)):
        g = goals[j]
        settled[:] = False
        size = 0
        for t in range(n_local):
            if v_layer[t, g] > unknown:
                size = _push(heap_key, heap_node, size, v_layer[t, g], t)
        while size > 0:
            key = heap_key[0]
            t = heap_node[0]
            size = _pop(heap_key, heap_node, size)
            if settled[t] or key < v_layer[t, g]:
                continue
            settled[t] = True
            for k in range(ptr[t], ptr[t + 1]):
                p = pred[k]
                if settled[p]:
                    continue
                cand = w[k] + key
                if cand > v_layer[p, g]:
                    v_layer[p, g] = cand
                    size = _push(heap_key, heap_node, size, cand, p)


@njit
def _push(heap_key, heap_node, size, key, node):
    """Insert into the max-heap; returns the new size."""
    k = size
    heap_key[k] = key
    heap_node[k] = node
    while k > 0:
        parent = (k - 1) // 2
        if heap_key[parent] >= heap_key[k]:
            break
        heap_key[parent], heap_key[k] = heap_key[k], heap_key[parent]
        heap_node[parent], heap_node[k] = heap_node[k], heap_node[parent]
        k = parent
    return size + 1


@njit
def _pop(heap_key, heap_node, size):
    """Remove the maximum (position 0); returns the new size."""
    size -= 1
    heap_key[0] = heap_key[size]
    heap_node[0] = heap_node[size]
    k = 0
    while True:
        left = 2 * k + 1
        if left >= size:
            break
        child = left
        if left + 1 < size and heap_key[left + 1] > heap_key[left]:
            child = left + 1
        if heap_key[k] >= heap_key[child]:
            break
        heap_key[k], heap_key[child] = heap_key[child], heap_key[k]
        heap_node[k], heap_node[child] = heap_node[child], heap_node[k]
        k = child
    return size


@njit
def bellman_ford(ptr, pred, w, goals, v_layer, unknown):
    """Gauss-Seidel Bellman-Ford per goal column (any edge weights, every cycle negative).

    Returns the largest number of sweeps, or -1 when a column did not settle
    within ``n_local + 1`` sweeps (a non-negative cycle: validation should have refused the world).
    """
    n_local = len(ptr) - 1
    most = 0
    for j in range(len(goals)):
        g = goals[j]
        sweeps = 0
        changed = True
        while changed:
            changed = False
            sweeps += 1
            if sweeps > n_local + 1:
                return -1
            for t in range(n_local):
                vt = v_layer[t, g]
                if vt == unknown:
                    continue
                for k in range(ptr[t], ptr[t + 1]):
                    cand = w[k] + vt
                    if cand > v_layer[pred[k], g]:
                        v_layer[pred[k], g] = cand
                        changed = True
        most = max(most, sweeps)
    return most


@njit
def expand_v(mask, pos, offset, n_goals, goal_in_layer, v_flat, out):
    """Full ``V-bar(s, g)`` (S, G) from the layered store: ``goal_in_layer[m, g]`` projects ``g``
    onto the live agents of layer ``m`` (Theorem 6)."""
    for s in range(out.shape[0]):
        m = mask[s]
        base = offset[m] + pos[s] * n_goals[m]
        for g in range(out.shape[1]):
            out[s, g] = v_flat[base + goal_in_layer[m, g]]


@njit
def q_entries(states, goals, next_state, mask, pos, offset, n_goals, goal_in_layer, joint_goals, term_at,
              background, scale, goal_reward, penalty, v_flat, den, out):
    """``Q-bar(s, g, a) = R-bar(s, g, a) + V-bar(P(s, a), g)`` (Definition 3) for the listed states and goals,
    on demand from the layered ``V-bar`` store.

    ``out`` has shape (len(states), len(goals), A); all-terminated states get 0.
    """
    n = joint_goals.shape[1]
    full = (1 << n) - 1
    like = v_flat[0]
    for js in range(len(states)):
        s = states[js]
        live = full & ~mask[s]
        for jg in range(len(goals)):
            g = goals[jg]
            for a in range(next_state.shape[1]):
                if live == 0:
                    out[js, jg, a] = 0
                    continue
                r = step_reward(s, a, joint_goals[g], live, term_at, background, scale, goal_reward, penalty)
                s2 = next_state[s, a]
                m2 = mask[s2]
                out[js, jg, a] = to_value(r, den, like) + v_flat[offset[m2] + pos[s2] * n_goals[m2]
                                                                 + goal_in_layer[m2, g]]


@njit
def equivariance_violation(next_state, ps, pa, sigma, terminated, term_at, background):
    """First ``(s, a, kind)`` where ``P(sigma s, sigma a) != sigma P(s, a)`` (kind 0) or a paid background
    reward breaks ``R^{sigma(i)}(sigma s, sigma a) = R^i(s, a)`` (kind 1); ``(-1, -1, -1)`` if none."""
    for s in range(next_state.shape[0]):
        s2 = ps[s]
        for a in range(next_state.shape[1]):
            a2 = pa[a]
            if next_state[s2, a2] != ps[next_state[s, a]]:
                return s, a, 0
            for i in range(len(sigma)):
                j = sigma[i]
                ri = background[s, a, i] if (not terminated[s, i] and term_at[s, a, i] < 0) else 0
                rj = background[s2, a2, j] if (not terminated[s2, j] and term_at[s2, a2, j] < 0) else 0
                if ri != rj:
                    return s, a, 1
    return -1, -1, -1
