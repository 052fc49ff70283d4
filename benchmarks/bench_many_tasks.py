"""What judging every task of a many-goal world costs `learn`: the per-task pipeline before and now, side by side.

Issue 12, point 8.  One GOL table after a few steps (nearly every task fails, as in
``golemm-verify learn --grid 4x4 --goals 12 --algorithm gol --steps 10``), then for every task:

* **before** (the algorithms of commit 3243fe4, kept here): the layered solve rebuilding the world's layers
  and edges per task; the team reward as the sum of Definition 1's per-agent tables; Theorem 5's shift as a
  (G, n) Fraction difference rounded entry by entry; the inference kernel taking the max over every
  ``(g, a)`` of each visited state; failures explained with a Fraction per ``(g, a)`` of the rollout's states.
  Both columns run today's per-agent reward tables and layer solves, which lost an object copy of the
  background table and a no-op permutation pass, so "before" is below what commit 3243fe4 spent (the
  end-to-end ``learn`` timings in ``benchmarks/RESULTS.md`` are the whole difference);
* **now**: the solve shares :func:`~golemm_verify.core.fastsolve.task_layers`; :func:`task_reward` reads the
  world's background once; the shift costs one subtraction per agent goal; the kernel reads each stored row's
  maximum first (:class:`~golemm_verify.learning.validation.InferenceTable`, one per table); explanations
  on integer numerators.

Verdicts, solutions and explanations are checked equal.  Run
``python benchmarks/bench_many_tasks.py [--grid 4x4] [--goals 12] [--tasks N]``; CPU seconds depend on the
machine, the ratios less so.
"""

from __future__ import annotations

import argparse
import time
from fractions import Fraction

import numpy as np

from golemm_verify.core._jit import njit
from golemm_verify.core.diameter import default_penalty
from golemm_verify.core.fastsolve import solver as fastsolver
from golemm_verify.core.inference import live_correction
from golemm_verify.core.rewards import agent_reward_contributions, goal_reward_matrix, scale_for
from golemm_verify.core.solve import shared_task_structure, solve_task
from golemm_verify.core.worlds import grid_task, grid_world
from golemm_verify.learning import Oracle, Simulator, evaluation_starts, init_gol, train
from golemm_verify.learning.evaluation import goal_indices
from golemm_verify.learning.learners import _run_kernel
from golemm_verify.learning.validation import (
    EXPLAINED_TASKS,
    _goal_rollout_states,
    _inferred_returns,
    explain_failure,
    inference_table,
)


# ---------------------------------------------------------------------- before (commit 3243fe4)
@njit
def _old_inferred_action(q, row, perm, action_map, live, shift, s, n_actions, goals):
    n_agents = live.shape[1]
    best_of = np.full(n_actions, -np.inf)
    for g in goals:
        r = row[s, g]
        m = perm[s, g]
        for a in range(n_actions):
            v = q[r, action_map[m, a]]
            for i in range(n_agents):
                if live[s, i]:
                    v += shift[g, i]
            if v > best_of[a]:
                best_of[a] = v
    choice = 0
    for a in range(1, n_actions):
        if best_of[a] > best_of[choice]:
            choice = a
    return choice


@njit
def _old_inferred_greedy_returns(next_state, done, live, team_reward_num, shift, row, perm, action_map, q, starts,
                                 max_len, goals):
    n_actions = next_state.shape[1]
    n_states = next_state.shape[0]
    out = np.zeros(starts.shape[0], dtype=np.int64)
    proper = np.zeros(starts.shape[0], dtype=np.bool_)
    status = np.zeros(n_states, dtype=np.int8)
    to_go = np.zeros(n_states, dtype=np.int64)
    length = np.zeros(n_states, dtype=np.int64)
    path = np.empty(n_states, dtype=np.int64)
    action = np.empty(n_states, dtype=np.int64)
    for j in range(starts.shape[0]):
        s = starts[j]
        n = 0
        while not done[s] and status[s] == 0:
            status[s] = 1
            path[n] = s
            n += 1
            action[s] = _old_inferred_action(q, row, perm, action_map, live, shift, s, n_actions, goals)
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


def _old_solve_task(world, task):
    """The layered task solve without shared layers (layers, edges and steps bound rebuilt per task)."""
    return fastsolver.solve_task_layered(world, task, shared=fastsolver.task_layers(world))


def _old_judge(state, world, learned_task, task, starts, optimum):
    den = scale_for(world, *task.all_rewards())
    reward = sum(p[:, :, 0] for p in agent_reward_contributions(world, task, None, den))
    shift = (goal_reward_matrix(world, task) - goal_reward_matrix(world, learned_task)).astype(np.float64)
    plan = state.plan
    returns, proper = _run_kernel(
        _old_inferred_greedy_returns, world.next_state, world.all_terminated, ~world.terminated,
        np.ascontiguousarray(reward, dtype=np.int64), shift, plan.row, plan.perm, plan.action_map, state.q, starts,
        world.n_states + 1, goal_indices(state))
    return proper & (returns == optimum)


def _old_explain(state, oracle, new_task, new_solution, start, evaluated, dense, visits):
    world = oracle.world
    shift = goal_reward_matrix(world, new_task) - goal_reward_matrix(world, oracle.task)
    mask = new_solution.optimal_action_mask
    q_raw, den = oracle.wvf.q_raw, oracle.wvf.denominator
    outside = np.ones(world.n_joint_goals, dtype=bool)
    outside[goal_indices(state)] = False
    s = int(start)
    for t in range(world.n_states + 1):
        if world.all_terminated[s]:
            break
        corr = live_correction(world, shift, s)
        learned = dense[s] + corr.astype(np.float64)[:, None]
        exact_s = np.array([[Fraction(int(x), den) for x in row] for row in q_raw[s]], dtype=object)
        exact = exact_s + corr[:, None]
        if outside.any():
            learned[outside] = -np.inf
            exact = np.where(outside[:, None], Fraction(-(10**30)), exact)
        a = int(np.argmax(learned.max(axis=0)))
        if not mask[s, a]:
            g = int(np.argmax(learned[:, a]))
            optimal = np.flatnonzero(mask[s])
            a_opt = int(optimal[np.argmax(learned.max(axis=0)[optimal])])
            g_opt = int(np.argmax(exact[:, a_opt]))
            return {"start": str(world.state_label(int(start))), "step": t, "s": str(world.state_label(s)),
                    "chosen_action": str(world.action_label(a)), "optimal_action": str(world.action_label(a_opt)),
                    "entry": {"g": str(world.joint_goal_label(g)), "a": str(world.action_label(a)),
                              "learned": float(dense[s, g, a]), "exact": float(exact_s[g, a]),
                              "inferred_learned": float(learned[g, a]), "inferred_exact": float(max(exact[:, a])),
                              "visits": int(visits[s, g, a]), "in_convergence_check": bool((s, g) in evaluated)},
                    "optimal_entry": {"g": str(world.joint_goal_label(g_opt)), "a": str(world.action_label(a_opt)),
                                      "learned": float(dense[s, g_opt, a_opt]),
                                      "exact": float(exact_s[g_opt, a_opt]),
                                      "inferred_learned": float(learned[:, a_opt].max()),
                                      "inferred_exact": float(exact[g_opt, a_opt]),
                                      "visits": int(visits[s, g_opt, a_opt]),
                                      "in_convergence_check": bool((s, g_opt) in evaluated)}}
        s = int(world.next_state[s, a])
    return {"start": str(world.state_label(int(start))), "s": None, "note": "no non-optimal action found"}


# ---------------------------------------------------------------------- the run
def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--grid", default="4x4")
    p.add_argument("--goals", type=int, default=12)
    p.add_argument("--steps", type=int, default=10, help="GOL steps before judging (few: nearly every task fails)")
    p.add_argument("--tasks", type=int, default=None, help="judge only the first TASKS tasks (default: all 2^goals)")
    args = p.parse_args()
    width, height = (int(x) for x in args.grid.split("x"))
    world = grid_world(width=width, height=height, goals=args.goals, seed=0)
    tasks = [grid_task(world, m) for m in range(2**args.goals)]
    learned_task = tasks[-1]
    penalty = default_penalty(world, learned_task, *tasks, reading="diameter")
    tasks = tasks[: args.tasks]
    state = train(init_gol(Simulator.build(world, learned_task, penalty), seed=0), args.steps)
    oracle = Oracle.build(world, learned_task, penalty)
    starts = evaluation_starts(world)

    # compile and warm both paths outside the timings
    sol0 = solve_task(world, tasks[0])
    _old_judge(state, world, learned_task, tasks[0], starts, np.asarray(sol0.v_raw)[starts])
    _inferred_returns(inference_table(state), world, learned_task, tasks[0], starts)

    t0 = time.process_time()
    old_solutions = [_old_solve_task(world, t) for t in tasks]
    t1 = time.process_time()
    old_ok = [_old_judge(state, world, learned_task, t, starts, np.asarray(sol.v_raw)[starts])
              for t, sol in zip(tasks, old_solutions, strict=True)]
    t2 = time.process_time()
    shared = shared_task_structure(world)
    solutions = [solve_task(world, t, shared=shared) for t in tasks]
    t3 = time.process_time()
    table = inference_table(state)
    ok = []
    for t, sol in zip(tasks, solutions, strict=True):
        returns, proper, _ = _inferred_returns(table, world, learned_task, t, starts)
        ok.append(proper & (returns == np.asarray(sol.v_raw)[starts]))
    t4 = time.process_time()
    for a, b in zip(old_solutions, solutions, strict=True):
        same = np.array_equal(a.q_raw, b.q_raw) and np.array_equal(a.v_raw, b.v_raw)
        if not (same and a.denominator == b.denominator):
            raise SystemExit("the solves disagree")
    if not all(np.array_equal(a, b) for a, b in zip(old_ok, ok, strict=True)):
        raise SystemExit("the verdicts disagree")

    failing = [(t, sol, o) for t, sol, o in zip(tasks, solutions, ok, strict=True) if not o.all()][:EXPLAINED_TASKS]
    evaluated = _goal_rollout_states(state, starts)
    dense, visits = state.dense(), state.dense_visits()
    t5 = time.process_time()
    old_expl = [_old_explain(state, oracle, t, sol, int(s0), evaluated, dense, visits)
                for t, sol, o in failing for s0 in starts[~o][:3]]
    t6 = time.process_time()
    expl = [explain_failure(state, oracle, t, sol, int(s0), evaluated, dense=dense, visits=visits)
            for t, sol, o in failing for s0 in starts[~o][:3]]
    t7 = time.process_time()
    if old_expl != expl:
        raise SystemExit("the explanations disagree")

    n = len(tasks)
    n_failing = sum(not o.all() for o in ok)
    print(f"{world.name}: {n} tasks ({n_failing} failing), {len(starts)} starts, GOL after {args.steps} steps; "
          "CPU seconds, before | now (same solutions, verdicts and explanations)")
    rows = [("exact solve of every task", t1 - t0, t3 - t2),
            ("judging every task (reward, shift, rollouts)", t2 - t1, t4 - t3),
            (f"explaining {len(expl)} failures ({len(failing)} tasks x 3 starts)", t6 - t5, t7 - t6)]
    for label, before, now in rows:
        print(f"  {label:48s} {before:8.2f} | {now:8.2f}   {before / max(now, 1e-9):6.1f} x")
    before, now = sum(r[1] for r in rows), sum(r[2] for r in rows)
    print(f"  {'total':48s} {before:8.2f} | {now:8.2f}   {before / max(now, 1e-9):6.1f} x")
    print(f"  per task now: solve {1000 * (t3 - t2) / n:.2f} ms, judging {1000 * (t4 - t3) / n:.2f} ms; "
          f"explanations / (solves + judging) = {(t7 - t6) / max(t4 - t2, 1e-9):.2f}")


if __name__ == "__main__":
    main()
