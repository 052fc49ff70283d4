"""Export a task or a world value function to Storm's input, the PRISM language (see the package docstring)."""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ...core.errors import GolemmError, WorldTooLargeError
from ...core.rewards import extended_team_reward, task_reward
from ...core.world import Task, World

#: Largest ``|S| x |K| x |A|`` exported (the PRISM text has one reward line per entry).
MAX_ENTRIES = 2_000_000

CREDIT = "credit"
ORACLE = "oracle"


@dataclass(frozen=True, eq=False)
class StormProblem:
    """Minimal total cost until every agent has terminated, with non-negative costs.

    ``cost[s, k, a]`` and ``potential_values[s, k]`` are Python-int numerators over
    ``denominator``; ``k`` ranges over the joint goals (``kind == "wvf"``,
    Definition 3) or is the single task (``kind == "task"``).  ``V*(s, k) =
    potential_values[s, k] - C*(s, k)`` (:func:`shift_back`).
    """

    world: World
    kind: str
    cost: np.ndarray
    potential_values: np.ndarray
    denominator: int
    potential: str

    @property
    def n_goals(self) -> int:
        return self.cost.shape[1]


def _team_reward(world: World, task: Task, kind: str, penalty) -> tuple[np.ndarray, int]:
    if kind == "task":
        reward, den = task_reward(world, task)
        return np.asarray(reward, dtype=object)[:, None, :], den
    if penalty is None:
        raise GolemmError("a world value function export needs the penalty R~_min (Definition 1)")
    reward, den = extended_team_reward(world, task, penalty)
    return np.asarray(reward, dtype=object), den


def credit_potential(world: World, task: Task, denominator: int) -> np.ndarray:
    """``psi(s)``: the largest terminal reward (at least 0) of every agent not terminated in ``s``; (S,) numerators."""
    credit = [max([Fraction(0), *row]) * denominator for row in task.goal_reward]
    live = ~np.asarray(world.terminated)
    out = np.zeros(world.n_states, dtype=object)
    for i, c in enumerate(credit):
        out = out + live[:, i].astype(object) * int(c)
    return out


def storm_problem(world: World, task: Task, *, kind: str = "task", penalty=None, oracle_values=None) -> StormProblem:
    """The shifted, non-negative cost problem of ``task`` (``kind="task"``) or its WVF (``kind="wvf"``).

    ``oracle_values`` (Fractions, (S,) or (S, G)) is used as the potential only when
    the credit potential leaves a negative cost (positive background rewards).
    """
    if kind not in ("task", "wvf"):
        raise GolemmError(f"kind must be 'task' or 'wvf', got {kind!r}")
    n_goals = 1 if kind == "task" else world.n_joint_goals
    entries = world.n_states * n_goals * world.n_actions
    if entries > MAX_ENTRIES:
        raise WorldTooLargeError(f"{world.name}: {entries:,} (s, g, a) entries are more than the {MAX_ENTRIES:,} "
                                 "a PRISM export writes", witness=entries)
    reward, den = _team_reward(world, task, kind, penalty)
    nxt = np.asarray(world.next_state)
    done = np.asarray(world.all_terminated)
    psi = np.repeat(credit_potential(world, task, den)[:, None], n_goals, axis=1)  # (S, K)
    cost = _shifted(reward, psi, nxt, done)
    used = CREDIT
    if (cost < 0).any():
        if oracle_values is None:
            raise GolemmError(f"{world.name}: a positive background reward leaves a negative cost under the credit "
                              "shift; pass the oracle's values as the potential (see golemm_verify.crosscheck)")
        values = np.asarray(oracle_values, dtype=object).reshape(world.n_states, n_goals)
        psi = np.array([[int(Fraction(v) * den) if (Fraction(v) * den).denominator == 1 else None
                         for v in row] for row in values], dtype=object)
        if any(x is None for x in psi.ravel()):
            raise GolemmError("the oracle's values are not multiples of 1/denominator; cannot shift by them")
        cost = _shifted(reward, psi, nxt, done)
        used = ORACLE
        if (cost < 0).any():
            s, k, a = (int(x) for x in np.argwhere(cost < 0)[0])
            raise GolemmError(f"the oracle's values violate a Bellman inequality at s = {world.state_label(s)}, "
                              f"k = {k}, a = {world.action_label(a)}: R(s, a) + V(s') > V(s)", witness=(s, k, a))
    return StormProblem(world, kind, cost, psi, den, used)


def _shifted(reward: np.ndarray, psi: np.ndarray, nxt: np.ndarray, done: np.ndarray) -> np.ndarray:
    """``-R(s, k, a) + psi(s, k) - psi(P(s, a), k)``, 0 where every agent has terminated."""
    psi_next = psi[nxt]  # (S, A, K)
    cost = -reward + psi[:, :, None] - np.moveaxis(psi_next, 2, 1)
    cost[done] = 0
    return cost


def shift_back(problem: StormProblem, storm_cost: np.ndarray) -> np.ndarray:
    """``V*(s, k) = psi(s, k) - C*(s, k)`` as Fractions, from Storm's minimal costs ``C*`` (Fractions, (S, K))."""
    psi = problem.potential_values
    out = np.empty(psi.shape, dtype=object)
    for idx in np.ndindex(psi.shape):
        out[idx] = Fraction(int(psi[idx]), problem.denominator) - Fraction(storm_cost[idx])
    return out


def _rational(numerator: int, denominator: int) -> str:
    value = Fraction(int(numerator), denominator)
    return str(value.numerator) if value.denominator == 1 else f"{value.numerator}/{value.denominator}"


def prism_program(problem: StormProblem) -> str:
    """The problem as a PRISM MDP: variable ``s`` (our joint-state index), action ``[aJ]`` for joint action ``J``,
    label ``"done"`` (every agent terminated), one reward structure ``"cost_k"`` per goal ``k``.

    Every state is initial (``init true endinit``), so that Storm builds all of them;
    the property is ``R{"cost_k"}min=? [F "done"]``.
    """
    world = problem.world
    n_states, n_actions = world.n_states, world.n_actions
    nxt = np.asarray(world.next_state)
    done = np.asarray(world.all_terminated)
    lines = [f"// golemm-verify export of {world.name}: {problem.kind}, non-negative costs shifted by the "
             f"{problem.potential} potential (golemm_verify.interfaces.crosscheck)", "mdp", "", "module world",
             f"  s : [0..{n_states - 1}];"]
    for s in range(n_states):
        for a in range(n_actions):
            lines.append(f"  [a{a}] s={s} -> 1:(s'={int(nxt[s, a])});")
    lines += ["endmodule", "", "init true endinit", ""]
    terminal = [f"s={s}" for s in np.flatnonzero(done)]
    lines.append(f"label \"done\" = {' | '.join(terminal) if terminal else 'false'};")
    for k in range(problem.n_goals):
        lines += ["", f"rewards \"cost_{k}\"", "  true : 0;"]  # PRISM refuses an empty reward structure
        for s in range(n_states):
            if done[s]:
                continue
            for a in range(n_actions):
                c = problem.cost[s, k, a]
                if c != 0:
                    lines.append(f"  [a{a}] s={s} : {_rational(c, problem.denominator)};")
        lines.append("endrewards")
    return "\n".join(lines) + "\n"


def write_prism(path, problem: StormProblem, *, overwrite: bool = False):
    """Write :func:`prism_program` to ``path`` atomically; a different existing file needs ``overwrite``."""
    from pathlib import Path

    from ...files.world_file import _fail, _prepare_target, write_atomic

    path = _prepare_target(Path(path), "PRISM")
    data = prism_program(problem).encode("utf-8")
    if path.exists() and path.read_bytes() != data and not overwrite:
        raise _fail(path, "already exists with different contents; refusing to overwrite it (--overwrite)")
    write_atomic(path, data)
    return path
