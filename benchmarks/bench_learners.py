"""Learner throughput: environment steps per second of GOL (with and without the symmetries), CQL and IQL.

Side by side in one process on Section 4's grid (4x4, 2 agents, 4 goals): our compiled learners against a
learner of the authors' kind, GOL written with Python dictionaries of tables (one dict per joint goal, the
extended reward computed per step).  Run ``python benchmarks/bench_learners.py [--steps N]``; the numbers
depend on the machine and its load, the ratios less so.
"""

from __future__ import annotations

import argparse
import random
import time

from golemm_verify.core.diameter import default_penalty
from golemm_verify.core.worlds import grid_task, grid_world
from golemm_verify.learning import LearningConfig, Simulator, init_cql, init_gol, init_iql, train


def dict_gol_steps(sim: Simulator, n_steps: int, seed: int = 0) -> float:
    """Algorithm 1 as a dictionary-of-tables learner (the reference of the issue); returns steps per second."""
    world = sim.world
    rng = random.Random(seed)
    goals = [tuple(int(k) for k in g) for g in world.joint_goals]
    actions = list(range(world.n_actions))
    q: dict = {g: {} for g in goals}
    starts = [int(s) for s in sim.starts]
    t0 = time.perf_counter()
    s, g, t = rng.choice(starts), rng.choice(goals), 0
    for _ in range(n_steps):
        table = q[g].setdefault(s, [0.0] * len(actions))
        a = rng.choice(actions) if rng.random() < 0.1 else max(actions, key=lambda b: table[b])
        s2 = int(sim.next_state[s, a])
        done = bool(sim.done[s2])
        for gg in goals:
            r = sum(float(sim.agent_reward[i, s, a, k]) for i, k in enumerate(gg))
            row = q[gg].setdefault(s, [0.0] * len(actions))
            nxt = 0.0 if done else max(q[gg].setdefault(s2, [0.0] * len(actions)))
            row[a] += 1.0 * (r + nxt - row[a])
        t += 1
        if done or t >= 100:
            s, g, t = rng.choice(starts), rng.choice(goals), 0
        else:
            s = s2
    return n_steps / (time.perf_counter() - t0)


def ours(state, n_steps: int) -> float:
    train(state, 1000)  # compile
    t0 = time.perf_counter()
    train(state, n_steps)
    return n_steps / (time.perf_counter() - t0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2_000_000, help="steps for the compiled learners")
    parser.add_argument("--dict-steps", type=int, default=20_000, help="steps for the dictionary learner")
    args = parser.parse_args()
    world = grid_world(width=4, height=4, goals=4, seed=0)
    tasks = [grid_task(world, m) for m in range(16)]
    penalty = default_penalty(world, *tasks, reading="diameter")
    sim = Simulator.build(world, tasks[5], penalty)
    task_sim = Simulator.build(world, tasks[5])
    cfg = LearningConfig()
    reference = dict_gol_steps(sim, args.dict_steps)
    rows = [("GOL, dictionaries of tables (authors' kind)", reference)]
    for label, t, h in [("none", False, False), ("termination", True, False), ("homogeneity", False, True),
                        ("both", True, True)]:
        rows.append((f"GOL compiled, symmetries: {label}", ours(init_gol(sim, cfg, seed=0, termination=t,
                                                                         homogeneity=h), args.steps)))
    rows.append(("CQL compiled", ours(init_cql(task_sim, cfg, seed=0), args.steps)))
    rows.append(("IQL compiled", ours(init_iql(task_sim, cfg, seed=0), args.steps)))
    print(f"{world.name}: |S|={world.n_states}, |A|={world.n_actions}, |G|={world.n_joint_goals}")
    print("| learner | steps/s | ratio to the dictionary GOL |")
    print("|---|---|---|")
    for label, rate in rows:
        print(f"| {label} | {rate:,.0f} | {rate / reference:,.0f}x |")


if __name__ == "__main__":
    main()
