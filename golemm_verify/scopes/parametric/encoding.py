"""The optimal values of one dynamics as formulas of linear real arithmetic over its reward parameters.

The encoding (issue 23, point 5), for a :class:`~.model.ParametricDynamics` with parameters ``theta``:

* **Rewards.**  Agent ``i``'s reward on ``(s, a)`` is a parameter or 0, read off the tag world
  (:attr:`~.model.ParametricDynamics.step_param`); a terminating step pays ``M(g)`` of the goal entered, or,
  in the extended reward of Definitions 1-2, the penalty ``p`` when the goal is not the assigned one.
* **Section 2's assumptions** as constraints on ``theta``: every live cycle has a strictly negative team
  reward, encoded by potentials ``phi(s)`` with ``R(s, a) + phi(s') - phi(s) < 0`` on every live transition
  that terminates no agent (a finite graph has only negative cycles iff such potentials exist: sum the
  inequalities along a cycle; conversely take the longest-path potentials of the weights shifted by the
  least mean cycle weight).  Every state can terminate everyone (a property of the dynamics alone, checked
  when the dynamics is built).  ``R_min = min`` and ``R_max = max(.., 0)`` of every reward the world can pay
  and every terminal reward of both tasks (of M1 alone for ``bounds_from="task"``), ``R_min = -1`` when no
  reward is negative, exactly as :meth:`~golemm_verify.core.world.RewardBounds.of`.
* **Optimal values** as real variables bound by Bellman's optimality equations: ``V(s) = 0`` where every
  agent has terminated, else ``V(s) >= Q(s, a)`` for every ``a`` and ``V(s) = Q(s, a)`` for some ``a``, with
  ``Q(s, a) = R(s, a) + V(P(s, a))``; the same per joint goal for the world value function.  Under the
  assumptions this system has exactly one solution, the optimal values: dynamics are deterministic, every
  state has a proper policy and every improper policy loops through a live cycle of negative reward, so it
  is worth minus infinity; this is the stochastic-shortest-path setting in which Bellman's equation has a
  unique solution (Bertsekas and Tsitsiklis 1991, Proposition 2).  So every model of the constraints carries
  the true optimal values of its reward vector, and a claim about them holds for every reward vector iff
  *assumptions and constraints and not claim* is unsatisfiable.
* ``D`` is the claims' reading (longest proper path, state count as its fallback), a function of the dynamics
  alone; the penalty is Definition 1's bound ``n((R_min - R_max) D + R_min)``, ``R_min`` (the second pass),
  or a free symbol ``p``.

Everything is exact: z3 decides linear real arithmetic over the rationals; no float enters a verdict.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ...claims.base import Context
from .model import FIXED, ParametricDynamics, ParametricError

PENALTY_MODES = ("bound", "r_min", "symbol")


def z3_module():
    """z3, or a ParametricError naming the extra to install."""
    try:
        import z3
    except ImportError:  # pragma: no cover - the extra is installed in tests
        raise ParametricError("the parametric mode needs z3: pip install \"golemm-verify[parametric]\"") from None
    return z3


@dataclass(eq=False)
class Encoding:
    """The tables of one dynamics as z3 terms; ``defs`` define them, ``assumptions`` are Section 2's."""

    dyn: ParametricDynamics
    penalty_mode: str = "bound"
    bounds_from: str = "both"
    d_reading: str | None = None  # None: the claims' default reading (Context's)
    defs: list = field(default_factory=list)
    _fresh: int = 0

    def __post_init__(self) -> None:
        if self.penalty_mode not in PENALTY_MODES:
            raise ParametricError(f"unknown penalty mode {self.penalty_mode!r}; known: {', '.join(PENALTY_MODES)}")
        z3 = z3_module()
        self.z3 = z3
        self.theta = {n: z3.Real(n) for n in self.dyn.names}
        self._tables: dict = {}

    # ------------------------------------------------------------------ world facts
    @property
    def world(self):
        return self.dyn.tag_world

    @cached_property
    def d(self) -> int:
        """The claims' D of this dynamics (:attr:`Context.d`, the default reading and its fallback)."""
        w = self.world
        ctx = Context(w, *_zero_tasks(w))
        return (ctx if self.d_reading is None else ctx.replace(d_reading=self.d_reading)).d

    def fresh(self, stem: str):
        self._fresh += 1
        return self.z3.Real(f"_{stem}{self._fresh}")

    def max_of(self, terms: list, stem: str = "max"):
        """A variable equal to ``max(terms)`` (its definition goes to :attr:`defs`)."""
        if len(terms) == 1:
            return terms[0]
        m = self.fresh(stem)
        self.defs.append(self.z3.And(*[m >= t for t in terms]))
        self.defs.append(self.z3.Or(*[m == t for t in terms]))
        return m

    def min_of(self, terms: list, stem: str = "min"):
        if len(terms) == 1:
            return terms[0]
        m = self.fresh(stem)
        self.defs.append(self.z3.And(*[m <= t for t in terms]))
        self.defs.append(self.z3.Or(*[m == t for t in terms]))
        return m

    # ------------------------------------------------------------------ rewards
    def step(self, s: int, a: int, i: int):
        k = int(self.dyn.step_param[s, a, i])
        if k == FIXED:
            return self.z3.RealVal(str(self.dyn.fixed_step))
        return self.theta[self.dyn.step_names[k]] if k >= 0 else 0

    def terminal(self, task: int, i: int, k: int):
        """``R_hat(g_k)`` of agent ``i`` in task 0 (M1), 1 (M2); 2 is the background task (0)."""
        if task == 2:
            return 0
        return self.theta[self.dyn.names[self.dyn.goal_param(task)[i][k]]]

    def agent_reward(self, task: int, s: int, a: int, i: int, g: int | None = None):
        """Agent ``i``'s ``R^i_M(s, a, P(s, a))`` (``g=None``) or ``R-bar^i_M(s, g^i, a, P(s, a))`` (Definition 1)."""
        w = self.world
        k = int(w.terminates_at[s, a, i])
        if k < 0:
            return self.step(s, a, i)
        if g is None or int(w.joint_goals[g, i]) == k:
            return self.terminal(task, i, k)
        return self.penalty

    def reward(self, task: int, s: int, a: int, g: int | None = None):
        """Team reward ``R_M(s, a, P(s, a))`` (``g=None``) or extended ``R-bar_M(s, g, a, P(s, a))``."""
        return _sum(self.z3, [self.agent_reward(task, s, a, i, g) for i in range(self.world.n_agents)])

    @cached_property
    def permutations(self):
        """The agent permutations' index maps of the dynamics (``Context.permutations``), or None."""
        w = self.world
        return Context(w, *_zero_tasks(w)).permutations

    # ------------------------------------------------------------------ bounds and penalty
    @cached_property
    def paid_rewards(self) -> list:
        tasks = (0, 1) if self.bounds_from == "both" else (0,)
        names = [self.dyn.step_names[k] for k in self.dyn.paid_steps]
        for t in tasks:
            names += list(self.dyn.goal_names[t])
        fixed = [self.z3.RealVal(str(self.dyn.fixed_step))] if self.dyn.pays_fixed_step else []
        return [self.theta[n] for n in names] + fixed

    @cached_property
    def r_min(self):
        z3 = self.z3
        low = self.min_of(self.paid_rewards, "rmin")
        r = self.fresh("r_min")
        self.defs.append(z3.Or(z3.And(low >= 0, r == -1), z3.And(low < 0, r == low)))
        return r

    @cached_property
    def r_max(self):
        return self.max_of([*self.paid_rewards, self.z3.RealVal(0)], "rmax")

    @cached_property
    def penalty(self):
        if self.penalty_mode == "symbol":
            return self.z3.Real("p")
        if self.penalty_mode == "r_min":
            return self.r_min
        return self.world.n_agents * ((self.r_min - self.r_max) * self.d + self.r_min)

    @cached_property
    def assumptions(self) -> list:
        """Section 2 on ``theta``: strictly negative live cycles, through potentials."""
        z3, w = self.z3, self.world
        live = ~w.all_terminated
        phi = {int(s): z3.Real(f"_phi{int(s)}") for s in np.flatnonzero(live)}
        out = []
        for s in phi:
            for a in range(w.n_actions):
                if (w.terminates_at[s, a] >= 0).any():
                    continue
                t = int(w.next_state[s, a])
                out.append(self.reward(2, s, a) + phi[t] - phi[s] < 0)
        return out

    # ------------------------------------------------------------------ optimal values
    def task_table(self, task: int):
        """``(Q[s][a], V[s])`` of task 0 (M1), 1 (M2) as z3 terms."""
        return self._table(task, None)

    def wvf_table(self, task: int):
        """``(Q[s][g][a], V[s][g])`` of the world value function of task 0, 1 or 2 (background)."""
        return self._table(task, "wvf")

    def _table(self, task: int, kind):
        key = (task, kind)
        if key in self._tables:
            return self._tables[key]
        z3, w = self.z3, self.world
        goals = [None] if kind is None else list(range(w.n_joint_goals))
        tag = f"V{task}{'w' if kind else 't'}"
        v = [[z3.RealVal(0) if w.all_terminated[s] else z3.Real(f"_{tag}_{s}_{gi}") for gi in range(len(goals))]
             for s in range(w.n_states)]
        q = [[[self.reward(task, s, a, g) + v[int(w.next_state[s, a])][gi] for a in range(w.n_actions)]
              for gi, g in enumerate(goals)] for s in range(w.n_states)]
        for s in range(w.n_states):
            if w.all_terminated[s]:
                continue
            for gi in range(len(goals)):
                self.defs.append(z3.And(*[v[s][gi] >= x for x in q[s][gi]]))
                self.defs.append(z3.Or(*[v[s][gi] == x for x in q[s][gi]]))
        if kind is None:
            out = ([row[0] for row in q], [row[0] for row in v])
        else:
            out = (q, v)
        self._tables[key] = out
        return out


def _sum(z3, parts):
    parts = [p for p in parts if not (isinstance(p, int) and p == 0)]
    if not parts:
        return z3.RealVal(0)
    return parts[0] if len(parts) == 1 else z3.Sum(*parts)


def _zero_tasks(world):
    from ...core.world import Task

    zero = tuple(tuple(0 for _ in g) for g in world.goals)
    return Task(zero, name="M1"), Task(zero, name="M2")


# ====================================================================== one step reward: values as path maxima
class PathEncoding(Encoding):
    """The tables of a dynamics with **one** step reward ``r`` (the boards, the ``same-cell-or-swap`` rule) as
    maxima over outcomes, without Bellman's recursion.

    Every path's team reward is ``r N + (terminal rewards of the goals entered)``, ``N`` the number of (live
    agent, step) pairs on which that agent does not terminate.  Section 2 forces ``r < 0`` here (checked: the
    assumptions imply it, else :func:`encoding_for_dynamics` keeps the Bellman encoding), so among the paths to
    one outcome (an all-terminated joint state ``f``) the best is the shortest in ``N``, ``L(s, f)``, an integer
    of the dynamics alone (Dijkstra).  Hence ``V(s, g) = max_f [r L(s, f) + sum_{i live in s} tau_g(i, f^i)]``
    with ``tau`` the terminal reward, or the penalty for a goal other than ``g^i``, and
    ``Q(s, g, a) = R-bar(s, g, a) + V(P(s, a), g)``: the same unique optimal values, with one maximum of a few
    linear forms per state and goal instead of a disjunction over every joint action.
    """

    @cached_property
    def outcome_lengths(self) -> dict[int, dict[int, int]]:
        """``{s: {f: L(s, f)}}`` over the outcomes ``f`` reachable from ``s``."""
        import heapq

        w = self.world
        live = ~w.terminated
        ends = w.terminates_at >= 0  # (S, A, n)
        cost = (live[:, None, :] & ~ends).sum(axis=2)  # (S, A)
        preds: dict[int, list[tuple[int, int]]] = {}
        for s in range(w.n_states):
            if w.all_terminated[s]:
                continue
            for a in range(w.n_actions):
                preds.setdefault(int(w.next_state[s, a]), []).append((s, int(cost[s, a])))
        out: dict[int, dict[int, int]] = {s: {} for s in range(w.n_states)}
        for f in map(int, np.flatnonzero(w.all_terminated)):
            dist = {f: 0}
            heap = [(0, f)]
            while heap:
                d, t = heapq.heappop(heap)
                if d > dist.get(t, d):
                    continue
                for s, c in preds.get(t, ()):
                    if d + c < dist.get(s, 1 << 60):
                        dist[s] = d + c
                        heapq.heappush(heap, (d + c, s))
            for s, d in dist.items():
                out[s][f] = d
        return out

    def _table(self, task: int, kind):
        key = (task, kind)
        if key in self._tables:
            return self._tables[key]
        z3, w = self.z3, self.world
        r = self.theta[self.dyn.step_names[0]]
        goals = [None] if kind is None else list(range(w.n_joint_goals))
        lengths = self.outcome_lengths
        v = []
        for s in range(w.n_states):
            row = []
            for g in goals:
                if w.all_terminated[s]:
                    row.append(z3.RealVal(0))
                    continue
                forms = []
                for f, length in sorted(lengths[s].items()):
                    parts = [r * length] if length else []
                    for i in np.flatnonzero(~w.terminated[s]):
                        k = int(w.goal_index[f, i])
                        parts.append(self.terminal(task, int(i), k) if g is None or int(w.joint_goals[g, i]) == k
                                     else self.penalty)
                    forms.append(_sum(z3, parts))
                row.append(self.max_of(forms, f"V{task}{'w' if kind else 't'}_"))
            v.append(row)
        q = [[[self.reward(task, s, a, g) + v[int(w.next_state[s, a])][gi] for a in range(w.n_actions)]
              for gi, g in enumerate(goals)] for s in range(w.n_states)]
        out = ([row[0] for row in q], [row[0] for row in v]) if kind is None else (q, v)
        self._tables[key] = out
        return out


def encoding_for_dynamics(dyn: ParametricDynamics, **kw) -> Encoding:
    """:class:`PathEncoding` where the dynamics has one step reward and Section 2 forces it negative, else the
    Bellman :class:`Encoding`."""
    if len(dyn.step_names) == 1 and not dyn.pays_fixed_step:
        enc = PathEncoding(dyn, **kw)
        z3 = enc.z3
        s = z3.Solver()
        s.add(*enc.assumptions, enc.theta[dyn.step_names[0]] >= 0)
        if s.check() == z3.unsat:
            return enc
    return Encoding(dyn, **kw)
