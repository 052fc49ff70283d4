"""Layered exact world value functions (Definitions 1-3), the paper's theorems used as speed-ups.

The plain solver (:func:`golemm_verify.core.solve.solve_wvf`, ``method="plain"``)
runs Bellman-Ford sweeps over the whole ``(S, G, A)`` table.  This one computes
the same fixed point, exactly (the tests compare both entry by entry), from the
structure of the worlds:

1. **Layers.**  Terminations are irreversible (goals are absorbing, Section 2),
   so the set ``T`` of terminated agents never shrinks along a trajectory.  The
   joint states fall into layers by ``T``; a layer's successors lie in the
   layer itself (nobody terminates) or in layers with more terminated agents.
   Layers are solved from "all done" (value 0) upward.
2. **Theorem 6.**  Once agent ``i`` has terminated, ``V-bar*`` no longer depends
   on ``g^i``: layer ``T`` is solved and stored for the goals of its live agents
   only (``prod_{i not in T} |G^i|`` columns instead of ``|G|``).
3. **Inside a layer** the rewards do not depend on ``g`` (nobody terminates, so
   only background rewards are paid); the actions that terminate someone give
   exit values read from solved layers.  When every internal reward is ``<= 0``
   a label-setting (Dijkstra-like) pass per goal is exact; otherwise
   Gauss-Seidel Bellman-Ford sweeps run in that layer until nothing changes.
4. **Theorem 7** (optimal form; Section 3.3.2's retrieval, corrected):
   ``V-bar*(Perm(s), Perm(g)) = V-bar*(s, g)``.  When the world and task are
   equivariant (checked exactly by :func:`symmetry_problem`) only one
   representative ``(layer, goal)`` per permutation orbit is solved and the rest
   are filled in by permutation; ``symmetry="auto"`` switches it off otherwise,
   ``symmetry=True`` raises :class:`NotHomogeneousError` saying why.

``Q-bar*`` is never materialised unless asked for:
``Q-bar*(s, g, a) = R-bar(s, g, a) + V-bar*(P(s, a), g)`` on demand
(:meth:`LayeredWVF.q_raw`).  Rewards are summed as int64 numerators exactly as
in the plain solver; instances whose values could overflow int64 are refused
with :class:`UnsupportedBySolverError` (the plain solver handles them with
Python integers, and ``solve_wvf(method="fast")`` falls back to it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

from ..arithmetic import as_fraction, check_arithmetic, scaled_integer, to_fraction_array
from ..errors import GolemmError, NonNegativeCycleError, WorldTooLargeError
from ..rewards import scale_for
from ..solution import TaskSolution, WVFSolution
from ..symmetry import all_permutations, require_symmetry, state_map, symmetry_problem
from ..world import DEFAULT_MEMORY_BUDGET, Task, World
from . import _kernels as K

#: Stand-in for minus infinity in int64 (the plain solver's sentinel); every finite value is above -2**61.
INT_UNKNOWN = np.int64(-(2**62))


#: Up to this many agents the layer tables have ``2**n`` rows whatever the world's size.
MAX_DENSE_AGENTS = 16


class UnsupportedBySolverError(GolemmError):
    """The layered solver cannot take this instance (int64 could overflow, or too many agents for its
    tables); use ``method="plain"``."""


# ====================================================================== layers
@dataclass(frozen=True, eq=False)
class Layers:
    """Joint states grouped by the set of terminated agents (a bit mask, bit ``i`` = agent ``i``).

    ``v_flat[offset[m] + pos[s] * n_goals[m] + k]`` holds ``V-bar(s, g)`` for the
    state ``s`` of layer ``m = mask[s]`` and the goal ``k`` of its live agents,
    ``k = sum_i g^i stride[m, i]`` (``stride[m, i] = 0`` for terminated ``i``, Theorem 6).
    """

    mask: np.ndarray  # (S,)
    pos: np.ndarray  # (S,)
    states: dict  # mask -> global indices of its states, ascending
    sizes: np.ndarray  # (n,) |G^i|
    stride: np.ndarray  # (2**n, n)
    n_goals: np.ndarray  # (2**n,)
    offset: np.ndarray  # (2**n,)
    goal_in_layer: np.ndarray  # (2**n, G)
    size: int

    @property
    def n_agents(self) -> int:
        return len(self.sizes)

    def digits(self, m: int) -> np.ndarray:
        """(n_goals[m], n) goal index of every agent for each layer goal of ``m`` (0 for terminated agents)."""
        k = np.arange(self.n_goals[m], dtype=np.int64)[:, None]
        stride = self.stride[m][None, :]
        return np.where(stride > 0, (k // np.maximum(stride, 1)) % self.sizes[None, :], 0)


def layers_of(world: World, *, goal_axis: bool = True) -> Layers:
    """The layers of ``world`` by terminated set, with Theorem 6's goal projection per layer.

    ``goal_axis=False`` gives the layers of a task (Section 2): one value column per layer, no goals.
    The tables are indexed by terminated set (``2**n`` rows): refused with
    :class:`UnsupportedBySolverError` when that outgrows the world (many agents, few states).
    """
    n = world.n_agents
    if n > MAX_DENSE_AGENTS and 2**n > world.n_states:
        raise UnsupportedBySolverError(
            f"{world.name}: {n} agents give 2**{n} terminated sets, more than its {world.n_states:,} joint "
            "states; the layered solver indexes its tables by terminated set (use method='plain')"
        )
    mask = (world.terminated.astype(np.int64) << np.arange(n, dtype=np.int64)[None, :]).sum(axis=1)
    counts = np.bincount(mask, minlength=2**n)
    order = np.argsort(mask, kind="stable")
    starts = np.concatenate([[0], np.cumsum(counts)])
    pos = np.empty(world.n_states, dtype=np.int64)
    pos[order] = np.arange(world.n_states) - starts[mask[order]]
    states = {m: order[starts[m]:starts[m + 1]] for m in range(2**n) if counts[m]}
    sizes = np.array([len(g) for g in world.goals], dtype=np.int64)
    stride = np.zeros((2**n, n), dtype=np.int64)
    n_goals = np.ones(2**n, dtype=np.int64)
    for m in range(2**n):
        acc = 1
        for i in reversed(range(n)):
            if goal_axis and not (m >> i) & 1:
                stride[m, i] = acc
                acc *= int(sizes[i])
        n_goals[m] = acc
    offset = np.concatenate([[0], np.cumsum(counts * n_goals)[:-1]]).astype(np.int64)
    # (2**n, G); a task's layers have one column
    goal_in_layer = stride @ world.joint_goals.T if goal_axis else np.zeros((2**n, 1), dtype=np.int64)
    return Layers(mask, pos, states, sizes, stride, n_goals, offset, np.ascontiguousarray(goal_in_layer),
                  int((counts * n_goals).sum()))


def steps_bound(lay: Layers) -> int:
    """Most steps a layered value sums: the ``L`` of :func:`~golemm_verify.core.arithmetic.float_error_bound`.

    Every value is a reward sum along a simple path (a label-setting tree path or a converged
    Bellman-Ford path inside a layer, then an exit into a layer with more terminated agents), so it
    visits each level (number of terminated agents) at most once and stays inside one layer of it:
    at most the sum over levels of their largest layer's size.
    """
    n = lay.n_agents
    largest: dict[int, int] = {}
    for m, members in lay.states.items():
        if m != 2**n - 1:
            t = bin(m).count("1")
            largest[t] = max(largest.get(t, 0), len(members))
    return max(1, sum(largest.values()))


# ====================================================================== rewards
@dataclass(frozen=True)
class ScaledRewards:
    """Definition 1's per-agent rewards as int64 numerators over ``denominator`` (as :mod:`..rewards`)."""

    denominator: int
    scale: int  # background numerators are multiplied by this
    goal_reward: np.ndarray  # (n, max |G^i|)
    penalty: int


def scaled_rewards(world: World, task: Task, penalty: Fraction) -> ScaledRewards:
    """The plain solver's integer scaling; refused when it would not run in int64 there."""
    den = scale_for(world, penalty, *task.all_rewards())
    scale = den // world.reward_denominator
    pen = scaled_integer(penalty, den)
    rows = [[scaled_integer(r, den) for r in row] for row in task.goal_reward]
    background = np.asarray(world.reward_numerator)
    if background.dtype == object:
        raise UnsupportedBySolverError(f"{world.name}: background rewards exceed int64")
    magnitude = [max(int(background[:, :, i].max(initial=0)), -int(background[:, :, i].min(initial=0))) * scale
                 for i in range(world.n_agents)]  # the extremes: no np.abs copy of the table
    largest_bg = max(magnitude, default=0)
    per_agent = [max([largest_bg, abs(pen)] + [abs(r) for r in row]) for row in rows]
    bound = sum(max(magnitude[i], abs(pen), *(abs(r) for r in rows[i])) for i in range(world.n_agents))
    if max(per_agent) * world.n_agents >= 2**61 or bound * (world.n_states + 1) >= 2**61 or den >= 2**62:
        raise UnsupportedBySolverError(
            f"{world.name}: scaled rewards up to {bound} over denominator {den} could overflow int64 over "
            f"{world.n_states} joint states; the plain solver handles them with Python integers"
        )
    goal_reward = np.zeros((world.n_agents, max(len(r) for r in rows)), dtype=np.int64)
    for i, row in enumerate(rows):
        goal_reward[i, : len(row)] = row
    return ScaledRewards(den, scale, goal_reward, pen)


# ====================================================================== memory
def layered_memory_estimate(world: World, *, symmetry: bool = False, full_q: bool = False) -> int:
    """Bytes the layered solve needs at peak beyond the world's own tables.

    The ``V-bar`` store (Theorem 6), one layer's edge tables and heap, the
    permutation maps when Theorem 7 is used, and with ``full_q`` the
    materialised ``Q-bar`` and ``V-bar`` over ``(S, G, A)`` and ``(S, G)``.
    """
    layers = layers_of(world)
    largest = max(len(s) for s in layers.states.values())
    per_layer = _layer_bytes(largest, world.n_actions)
    perms = math.factorial(world.n_agents) * world.n_states * 8 if symmetry else 0
    full = (world.n_states * world.n_joint_goals * (world.n_actions + 1) * 8) if full_q else 0
    return layers.size * 8 + per_layer + perms + full


def exclusive_layer_sizes(n_cells: int, n_goals: int, n_agents: int) -> list[int]:
    """States per layer with ``t`` terminated agents, ``t = 0..n``, of a world with exclusive cells.

    In Section 4's grid (and the shared ring) no two agents share a cell and a
    terminated agent stays on its goal cell: a layer with terminated set ``T``
    (``|T| = t``) places its terminated agents on distinct goal cells
    (``k P t`` ways) and the live ones on distinct other cells (``(f - t) P (n - t)``).
    Summed over the ``C(n, t)`` sets this is :func:`~golemm_verify.core.worlds.grid.grid_joint_state_count`.
    """
    return [math.perm(n_goals, t) * math.perm(n_cells - t, n_agents - t) for t in range(n_agents + 1)]


def exclusive_memory_estimate(n_cells: int, n_goals: int, n_agents: int, n_actions: int, *,
                              symmetry: bool = False) -> int:
    """:func:`layered_memory_estimate` of an exclusive-cell world from its sizes alone (nothing is built)."""
    sizes = exclusive_layer_sizes(n_cells, n_goals, n_agents)
    n = n_agents
    store = sum(math.comb(n, t) * c * n_goals ** (n - t) for t, c in enumerate(sizes))
    n_states = sum(math.comb(n, t) * c for t, c in enumerate(sizes))
    perms = math.factorial(n) * n_states * 8 if symmetry else 0
    return store * 8 + _layer_bytes(max(sizes), n_actions) + perms


def _layer_bytes(largest: int, n_actions: int) -> int:
    """One layer's solve of ``largest`` states: its internal edges (an int32 predecessor and an 8-byte weight)
    and the label-setting heap (an 8-byte key and an int32 node), at most one of each per (s, a); its CSR
    pointers and fill counters."""
    return largest * n_actions * 24 + largest * 8 * 3


def _exclusive_sizes(world: World) -> tuple[int, int] | None:
    """``(cells f, goals k)`` when ``world``'s layers are exactly those of an exclusive-cell world, else None."""
    n, k = world.n_agents, len(world.goals[0])
    if len(set(world.local_states)) != 1 or len(set(world.goals)) != 1:
        return None
    f = len(world.local_states[0]) - k  # every goal cell has a live and a terminated local state
    lay = layers_of(world)
    expected = exclusive_layer_sizes(f, k, n)
    for m in range(2**n):
        if len(lay.states.get(m, ())) != expected[bin(m).count("1")]:
            return None
    return f, k


def largest_fitting(world: World, budget: int, *, symmetry: bool = False) -> str:
    """The largest setting of ``world``'s kind whose layered solve fits in ``budget`` bytes (a sentence, or "").

    For exclusive-cell worlds (grids, shared rings): the most cells with the same
    agents and goals, and the most goals on the same cells.
    """
    sizes = _exclusive_sizes(world)
    if sizes is None:
        return ""
    f, k = sizes
    n, a = world.n_agents, world.n_actions

    def fits(cells, goals):
        return exclusive_memory_estimate(cells, goals, n, a, symmetry=symmetry) <= budget

    parts = []
    cells = max((c for c in range(max(n, k), f) if fits(c, k)), default=None)
    if cells is not None:
        parts.append(f"with {n} agents and {k} goals at most {cells} cells (e.g. a {_grid_shape(cells)} grid)")
    goals = max((g for g in range(n if n <= f else 1, k) if fits(f, g)), default=None)
    if goals is not None:
        parts.append(f"on these {f} cells at most {goals} goals")
    if not parts:
        return f"; no smaller grid with {n} agents fits"
    return "; it fits " + " or ".join(parts)


def _grid_shape(cells: int) -> str:
    """The squarest ``w x h`` grid with at most ``cells`` cells and ``w * h`` largest."""
    best = max(((w, cells // w) for w in range(1, math.isqrt(cells) + 1)), key=lambda wh: (wh[0] * wh[1], wh[0]))
    return f"{best[1]}x{best[0]}"


def _refuse(world: World, needed: int, budget: int, what: str, hint: str = "") -> None:
    store = needed / 2**30
    raise WorldTooLargeError(
        f"{world.name}: {what} over |S|={world.n_states:,} joint states, |G|={world.n_joint_goals:,} joint goals "
        f"and |A|={world.n_actions:,} joint actions needs about {store:.2f} GiB ({needed:,} bytes), over the "
        f"budget of {budget / 2**30:.2f} GiB; it needs memory_budget >= {needed:,}{hint}",
        witness=needed,
    )


# ====================================================================== solution
@dataclass(frozen=True, eq=False)
class LayeredWVF:
    """``V-bar*`` stored by layer (Theorem 6), ``Q-bar*`` computed on demand (Definition 3)."""

    world: World
    task: Task
    penalty: Fraction
    arithmetic: str
    denominator: int  # of the raw values (1 in float mode)
    layers: Layers
    v_flat: np.ndarray
    rewards: ScaledRewards
    symmetry: bool  # Theorem 7's reduction was used
    label_setting_layers: int  # layers solved by the Dijkstra-like pass
    bellman_ford_layers: int
    solved_columns: int  # (layer, goal) columns solved; the rest were filled by permutation

    def v_raw(self) -> np.ndarray:
        """(S, G) ``V-bar*`` numerators (exact) or floats, for every joint goal."""
        out = np.empty((self.world.n_states, self.world.n_joint_goals), dtype=self.v_flat.dtype)
        lay = self.layers
        K.expand_v(lay.mask, lay.pos, lay.offset, lay.n_goals, lay.goal_in_layer, self.v_flat, out)
        return out

    def q_raw(self, states=None, goals=None) -> np.ndarray:
        """``Q-bar*(s, g, a)`` for the given states and joint goals (all by default), shape (S', G', A)."""
        world, lay, rw = self.world, self.layers, self.rewards
        states = np.arange(world.n_states) if states is None else np.atleast_1d(np.asarray(states, dtype=np.int64))
        goals = (np.arange(world.n_joint_goals) if goals is None
                 else np.atleast_1d(np.asarray(goals, dtype=np.int64)))
        out = np.empty((len(states), len(goals), world.n_actions), dtype=self.v_flat.dtype)
        K.q_entries(states, goals, world.next_state, lay.mask, lay.pos, lay.offset, lay.n_goals, lay.goal_in_layer,
                    world.joint_goals, world.terminates_at, _background(world), rw.scale, rw.goal_reward,
                    rw.penalty, self.v_flat, rw.denominator, out)
        return out

    def value(self, s: int, g: int):
        """``V-bar*(s, g)`` as a Fraction (exact) or float."""
        lay = self.layers
        m = int(lay.mask[s])
        raw = self.v_flat[lay.offset[m] + lay.pos[s] * lay.n_goals[m] + lay.goal_in_layer[m, g]]
        return float(raw) if self.arithmetic == "float" else Fraction(int(raw), self.denominator)

    def v(self) -> np.ndarray:
        """(S, G) ``V-bar*`` as floats or Fractions."""
        raw = self.v_raw()
        return raw if self.arithmetic == "float" else to_fraction_array(raw, self.denominator)

    def to_solution(self, memory_budget: int = DEFAULT_MEMORY_BUDGET):
        """The full :class:`~golemm_verify.core.solution.WVFSolution` (materialises ``Q-bar*``)."""

        needed = self.world.n_states * self.world.n_joint_goals * (self.world.n_actions + 1) * 8
        if needed > memory_budget:
            _refuse(self.world, needed, memory_budget, "materialising Q-bar (use LayeredWVF.q_raw on demand)")
        return WVFSolution(self.world, self.task, self.penalty, self.arithmetic, self.q_raw(), self.v_raw(),
                           self.denominator, steps_bound(self.layers))


def _background(world: World) -> np.ndarray:
    """The background numerators in their compact dtype (the kernels widen each entry to int64), no copy."""
    return np.ascontiguousarray(world.reward_numerator)


# ====================================================================== solve
def solve_wvf_layered(
    world: World,
    task: Task,
    penalty,
    *,
    arithmetic: str = "exact",
    symmetry="auto",
    label_setting="auto",
    memory_budget: int = DEFAULT_MEMORY_BUDGET,
) -> LayeredWVF:
    """Optimal world value function ``V-bar*_M(s, g)`` (Definition 3) by layers; equal to the plain solver's.

    ``symmetry``: ``"auto"`` uses Theorem 7's base goals when :func:`symmetry_problem`
    finds none, ``True`` requires it (:class:`NotHomogeneousError` otherwise),
    ``False`` never.  ``label_setting``: ``"auto"`` uses the Dijkstra-like pass in
    layers whose internal rewards are all ``<= 0``, ``False`` always sweeps.

    >>> from golemm_verify.core.worlds import ring_world
    >>> w = ring_world(n_agents=1, ring_size=3, goals=((0,),), step_reward=-1)
    >>> sol = solve_wvf_layered(w, Task.from_rewards(w, [[5]]), -10)
    >>> sol.value(w.state_index([(1, False)]), 0)   # one step LEFT, then WAIT: -1 + 5
    Fraction(4, 1)
    """
    check_arithmetic(arithmetic)
    penalty = as_fraction(penalty)
    task.check_matches(world)
    if symmetry not in ("auto", True, False):
        raise GolemmError(f"symmetry must be 'auto', True or False, got {symmetry!r}")
    if label_setting not in ("auto", False):
        raise GolemmError(f"label_setting must be 'auto' or False, got {label_setting!r}")
    if symmetry is True:
        require_symmetry(world, task)
    use_symmetry = symmetry is True or (symmetry == "auto" and symmetry_problem(world, task) is None)
    needed = layered_memory_estimate(world, symmetry=use_symmetry)
    if needed > memory_budget:
        _refuse(world, needed, memory_budget, "the layered V-bar store",
                largest_fitting(world, memory_budget, symmetry=use_symmetry))
    rw = scaled_rewards(world, task, penalty)
    lay = layers_of(world)
    v_flat, counts = _solve_layers(world, lay, rw, arithmetic, use_symmetry, label_setting)
    return LayeredWVF(world, task, penalty, arithmetic, 1 if arithmetic == "float" else rw.denominator, lay,
                      v_flat, rw, use_symmetry, counts["ls"], counts["bf"], counts["cols"])


@dataclass(frozen=True, eq=False)
class TaskLayers:
    """What the layered solves of one world's tasks share: its layers without a goal axis
    (:func:`layers_of`), their steps bound, and each layer's internal edges per reward scaling.

    Built by :func:`task_layers`; ``edges`` fills on first use (a layer's internal edges carry background
    rewards only, the same for every task with the same scaling).
    """

    world: World
    layers: Layers
    steps: int
    edges: dict = field(default_factory=dict)  # (layer mask, scale, denominator, arithmetic) -> layer_edges(...)


def task_layers(world: World) -> TaskLayers:
    """The task-independent part of :func:`solve_task_layered` for ``world``, to share between its tasks."""
    lay = layers_of(world, goal_axis=False)
    return TaskLayers(world, lay, steps_bound(lay))


def solve_task_layered(world: World, task: Task, *, arithmetic: str = "exact", label_setting="auto",
                       shared: TaskLayers | None = None):
    """Optimal ``Q*_M`` and ``V*_M`` of a task (Section 2) by layers, as a
    :class:`~golemm_verify.core.solution.TaskSolution` equal to the plain solver's.

    The layers of :func:`layers_of` without a goal axis: one value column per layer, every goal paying
    the task's terminal reward.  Raises :class:`UnsupportedBySolverError` where int64 could overflow.
    ``shared``: :func:`task_layers` of ``world`` when many of its tasks are solved (the same values).

    >>> from golemm_verify.core.worlds import ring_world
    >>> w = ring_world(n_agents=1, ring_size=3, goals=((0,),), step_reward=-1)
    >>> solve_task_layered(w, Task.from_rewards(w, [[5]])).v[w.state_index([(1, False)])]
    Fraction(4, 1)
    """

    check_arithmetic(arithmetic)
    task.check_matches(world)
    rw = scaled_rewards(world, task, Fraction(0))  # the task reward's denominator (rewards.task_reward)
    if shared is None:
        shared = task_layers(world)
    elif shared.world is not world:
        raise GolemmError(f"task layers of {shared.world.name} passed to a solve of {world.name}")
    lay = shared.layers
    v_flat, _ = _solve_layers(world, lay, rw, arithmetic, False, label_setting, shared.edges)
    den = 1 if arithmetic == "float" else rw.denominator
    q = np.empty((world.n_states, 1, world.n_actions), dtype=v_flat.dtype)
    K.q_entries(np.arange(world.n_states), np.zeros(1, dtype=np.int64), world.next_state, lay.mask, lay.pos,
                lay.offset, lay.n_goals, lay.goal_in_layer, np.full((1, world.n_agents), -1, dtype=np.int64),
                world.terminates_at, _background(world), rw.scale, rw.goal_reward, rw.penalty, v_flat,
                rw.denominator, q)
    v = v_flat[lay.offset[lay.mask] + lay.pos]
    return TaskSolution(world, task, arithmetic, q[:, 0, :], v, den, shared.steps)


def _solve_layers(world: World, lay: Layers, rw: ScaledRewards, arithmetic: str, use_symmetry: bool,
                  label_setting, edges: dict | None = None) -> tuple[np.ndarray, dict]:
    """The layered store ``v_flat`` of ``lay``, solved from "all terminated" upward, and pass counts.

    ``edges``: a cache of the layers' internal edges (:class:`TaskLayers`), else they are built per layer.
    """
    dtype = np.float64 if arithmetic == "float" else np.int64
    unknown = np.float64(-np.inf) if arithmetic == "float" else INT_UNKNOWN
    v_flat = np.empty(lay.size, dtype=dtype)
    n = world.n_agents
    full = 2**n - 1
    perms = all_permutations(n) if use_symmetry else [tuple(range(n))]
    state_maps = np.stack([state_map(world, p) for p in perms]) if use_symmetry else None
    background = _background(world)
    counts = {"ls": 0, "bf": 0, "cols": 0}

    def layer_view(m: int) -> np.ndarray:
        start = lay.offset[m]
        return v_flat[start:start + len(lay.states[m]) * lay.n_goals[m]].reshape(len(lay.states[m]), lay.n_goals[m])

    levels = sorted(lay.states, key=lambda m: (-bin(m).count("1"), m))
    reps = {m: _representatives(lay, m, perms) for m in levels}
    # within a level: layers that are their orbit's representative first, then those filled from them
    levels.sort(key=lambda m: (-bin(m).count("1"), reps[m][0] != m, m))
    for m in levels:
        view = layer_view(m)
        if m == full:
            view[...] = 0
            continue
        rep_mask, rep_sigma, rep_goal = reps[m]
        if rep_mask == m:
            own = np.flatnonzero(rep_goal == np.arange(len(rep_goal)))  # goals that represent their orbit
            _solve_layer(world, lay, m, own, view, v_flat, rw, background, unknown, label_setting, counts, edges)
            counts["cols"] += len(own)
        if use_symmetry:
            _fill_by_permutation(lay, m, reps[m], state_maps, view, layer_view(rep_mask))
    return v_flat, counts


def _representatives(lay: Layers, m: int, perms) -> tuple[int, np.ndarray, np.ndarray]:
    """Theorem 7's orbit representative of every goal of layer ``m``: ``(rep_mask, sigma index, rep goal)``.

    The representative of ``(m, g)`` is the smallest ``(sigma m, sigma g)`` over all
    permutations (mask first, then the full joint-goal index); with only the
    identity every goal is its own representative.
    """
    if len(perms) == 1:
        k = int(lay.n_goals[m])
        return m, np.zeros(k, dtype=np.int64), np.arange(k, dtype=np.int64)
    digits = lay.digits(m)  # (k, n)
    n = lay.n_agents
    k = len(digits)
    keys, masks, goals = [], [], []
    n_joint = int(np.prod(lay.sizes))
    for sigma in perms:
        m2 = sum(1 << sigma[i] for i in range(n) if (m >> i) & 1)
        moved = np.empty_like(digits)
        moved[:, list(sigma)] = digits
        full_index = np.ravel_multi_index(tuple(moved.T), tuple(lay.sizes)) if k else np.zeros(0, dtype=np.int64)
        keys.append(m2 * n_joint + full_index)
        masks.append(m2)
        goals.append(moved @ lay.stride[m2])
    best = np.argmin(np.stack(keys), axis=0)
    rep_mask = masks[int(best[0])]
    rep_goal = np.stack(goals)[best, np.arange(k)]
    return rep_mask, best.astype(np.int64), rep_goal.astype(np.int64)


def _fill_by_permutation(lay: Layers, m: int, rep, state_maps, view: np.ndarray, rep_view: np.ndarray) -> None:
    """``V-bar(s, g) = V-bar(sigma s, sigma g)`` for the goals of layer ``m`` that are not representatives."""
    rep_mask, rep_sigma, rep_goal = rep
    others = np.flatnonzero(~((rep_mask == m) & (rep_goal == np.arange(len(rep_goal)))))
    for k in np.unique(rep_sigma[others]):
        cols = others[rep_sigma[others] == k]
        rows = lay.pos[state_maps[k][lay.states[m]]]
        view[:, cols] = rep_view[rows][:, rep_goal[cols]]


def _solve_layer(world, lay, m, goals, view, v_flat, rw, background, unknown, label_setting, counts,
                 edges: dict | None = None) -> None:
    """Exit values, then the label-setting pass or sweeps, for the given goal columns of layer ``m``."""
    if len(goals) == 0:
        return
    states = lay.states[m]
    K.exit_values(states, goals.astype(np.int64), lay.mask, np.int64(m), world.next_state, lay.pos, lay.offset,
                  lay.n_goals, lay.stride, lay.sizes, world.terminates_at, background, rw.scale, rw.goal_reward,
                  rw.penalty, v_flat, view, unknown, rw.denominator)
    key = (m, rw.scale, rw.denominator, np.asarray(unknown).dtype.str)
    if edges is None or key not in edges:
        built = K.layer_edges(states, world.next_state, lay.mask, lay.pos, np.int64(m), background, rw.scale,
                              rw.denominator, unknown)
        if edges is None:
            edges = {}
        edges[key] = built
    ptr, pred, w, positive = edges[key]
    if label_setting == "auto" and not positive:
        K.label_setting(ptr, pred, w, goals.astype(np.int64), view, unknown)
        counts["ls"] += 1
    else:
        if K.bellman_ford(ptr, pred, w, goals.astype(np.int64), view, unknown) < 0:
            raise NonNegativeCycleError(  # pragma: no cover - excluded by validate_world
                f"{world.name}: a layer's values did not settle; the world has a non-negative cycle"
            )
        counts["bf"] += 1
    if (view[:, goals] == unknown).any():  # pragma: no cover - excluded by validate_world
        raise GolemmError(f"{world.name}: a joint state has no proper continuation")
