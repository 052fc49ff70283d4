"""Learner throughput: environment steps per second of GOL (with and without the symmetries), CQL and IQL.

Side by side in one process on Section 4's grid (4x4, 2 agents, 4 goals), in interleaved rounds: our
compiled learners against two baselines: a plain compiled loop over a precomputed ``(S, A, G)``
extended-reward table (issue 13, point 4: the same SplitMix64 draws, epsilon-greedy with random ties and
episode logic, every joint goal updated per step, no symmetry; it learns the table GOL without symmetries
learns, bit for bit, which the script checks) and a learner of the authors' kind, GOL written with Python
dictionaries of tables (one dict per joint goal, the extended reward computed per step).  Run ``python
benchmarks/bench_learners.py [--steps N] [--rounds R]``; steps per CPU second (``time.process_time``) and
the per-round ratios depend least on the machine's load.
"""

from __future__ import annotations

import argparse
import os
import random
import statistics
import time
from dataclasses import dataclass

import numpy as np

from golemm_verify.core._jit import njit
from golemm_verify.core.diameter import default_penalty
from golemm_verify.core.worlds import grid_task, grid_world
from golemm_verify.learning import LearningConfig, Simulator, init_cql, init_gol, init_iql, train
from golemm_verify.learning.kernels import next_index, next_uniform
from golemm_verify.learning.learners import seed_state
from golemm_verify.learning.simulator import extended_reward_table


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


@njit
def plain_gol_train(next_state, done, ext_reward, q, starts, alpha, epsilon, max_episode_steps, n_steps, rng,
                    walker):
    """Algorithm 1 as a plain compiled loop over a precomputed extended-reward table (issue 13, point 4).

    ``ext_reward[s, a, g]`` is the team's ``R-bar(s, g, a, P(s, a))``; ``q[s, g, a]`` dense, no symmetry.
    The same SplitMix64 draws in the same order as ``kernels.gol_train`` (start, episode goal, epsilon,
    random ties), the same episode logic, every joint goal updated per step, the target's max computed
    from the row (no kept row maximum).
    """
    n_actions = next_state.shape[1]
    n_goals = ext_reward.shape[2]
    episodes = 0
    s, g, t = walker[0], walker[1], walker[2]
    for _ in range(n_steps):
        if s < 0:
            s = starts[next_index(rng, starts.shape[0])]
            g = next_index(rng, n_goals)
            t = 0
        if next_uniform(rng) < epsilon:
            a = next_index(rng, n_actions)
        else:
            best = -np.inf
            a = 0
            ties = 0
            for b in range(n_actions):
                v = q[s, g, b]
                if v > best:
                    best = v
                    a = b
                    ties = 1
                elif v == best:
                    ties += 1
                    if next_index(rng, ties) == 0:
                        a = b
        s2 = next_state[s, a]
        terminal = done[s2]
        for gg in range(n_goals):
            target = ext_reward[s, a, gg]
            if not terminal:
                m = q[s2, gg, 0]
                for b in range(1, n_actions):
                    if q[s2, gg, b] > m:
                        m = q[s2, gg, b]
                target += m
            q[s, gg, a] += alpha * (target - q[s, gg, a])
        t += 1
        if terminal or t >= max_episode_steps:
            episodes += 1
            s = -1
        else:
            s = s2
    walker[0], walker[1], walker[2] = s, g, t
    return episodes


@dataclass
class PlainGOL:
    """The baseline's tables: ``q[s, g, a]``, ``ext_reward[s, a, g]`` and the kernel's state."""

    sim: Simulator
    config: LearningConfig
    ext_reward: np.ndarray
    q: np.ndarray
    rng: np.ndarray
    walker: np.ndarray


def init_plain_gol(sim: Simulator, cfg: LearningConfig, seed: int) -> PlainGOL:
    """The baseline with the learners' initial value, seed and summation order of the extended reward."""
    world = sim.world
    ext = extended_reward_table(sim)
    q0 = cfg.initial_value(sim, extended=True)
    return PlainGOL(sim, cfg, ext, np.full((world.n_states, world.n_joint_goals, world.n_actions), q0),
                    seed_state(seed), np.array([-1, 0, 0], dtype=np.int64))


def train_plain(state: PlainGOL, n_steps: int) -> None:
    sim, cfg = state.sim, state.config
    plain_gol_train(sim.next_state, sim.done, state.ext_reward, state.q, sim.starts, float(cfg.alpha),
                    float(cfg.epsilon), int(cfg.max_episode_steps), n_steps, state.rng, state.walker)


def timed(step, n_steps: int) -> tuple[float, float]:
    """Wall and CPU (``time.process_time``) seconds of ``step(n_steps)``."""
    t0, c0 = time.perf_counter(), time.process_time()
    step(n_steps)
    return time.perf_counter() - t0, time.process_time() - c0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1_000_000, help="steps per round for the compiled learners")
    parser.add_argument("--rounds", type=int, default=5, help="interleaved rounds (medians are reported)")
    parser.add_argument("--dict-steps", type=int, default=20_000, help="steps for the dictionary learner")
    args = parser.parse_args()
    world = grid_world(width=4, height=4, goals=4, seed=0)
    tasks = [grid_task(world, m) for m in range(16)]
    penalty = default_penalty(world, *tasks, reading="diameter")
    sim = Simulator.build(world, tasks[5], penalty)
    task_sim = Simulator.build(world, tasks[5])
    cfg = LearningConfig()
    plain = init_plain_gol(sim, cfg, seed=0)
    learners = {"GOL plain compiled loop, (S, A, G) extended-reward table (baseline)":
                lambda n: train_plain(plain, n)}
    states = {}
    for label, t, h in [("none", False, False), ("termination", True, False), ("homogeneity", False, True),
                        ("both", True, True)]:
        states[label] = init_gol(sim, cfg, seed=0, termination=t, homogeneity=h)
        learners[f"GOL compiled, symmetries: {label}"] = lambda n, st=states[label]: train(st, n)
    cql, iql = init_cql(task_sim, cfg, seed=0), init_iql(task_sim, cfg, seed=0)
    learners["CQL compiled"] = lambda n: train(cql, n)
    learners["IQL compiled"] = lambda n: train(iql, n)
    for step in learners.values():
        step(1000)  # compile (or load numba's cache)
    wall: dict[str, list[float]] = {k: [] for k in learners}
    cpu: dict[str, list[float]] = {k: [] for k in learners}
    for _ in range(args.rounds):
        for label, step in learners.items():
            w, c = timed(step, args.steps)
            wall[label].append(args.steps / w)
            cpu[label].append(args.steps / c)
    same = np.array_equal(states["none"].dense()[~sim.done], plain.q[~sim.done])
    c0 = time.process_time()
    reference = dict_gol_steps(sim, args.dict_steps)
    dict_cpu = args.dict_steps / (time.process_time() - c0)
    base = list(learners)[0]
    print(f"{world.name}: |S|={world.n_states}, |A|={world.n_actions}, |G|={world.n_joint_goals}; "
          f"{args.rounds} interleaved rounds of {args.steps:,} steps, medians; load average "
          f"{' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    print(f"GOL without symmetries learns the same table as the baseline, bit for bit: {same}")
    print("| learner | steps/s (wall) | steps per CPU s | ratio to the baseline (per round, CPU) |")
    print("|---|---|---|---|")
    print(f"| GOL, dictionaries of tables (authors' kind) | {reference:,.0f} | {dict_cpu:,.0f} | "
          f"{dict_cpu / statistics.median(cpu[base]):.4f} |")
    for label in learners:
        ratio = statistics.median(c / b for c, b in zip(cpu[label], cpu[base], strict=True))
        print(f"| {label} | {statistics.median(wall[label]):,.0f} | {statistics.median(cpu[label]):,.0f} | "
              f"{ratio:.2f} |")
    if not same:
        raise SystemExit("error: GOL without symmetries and the plain baseline learned different tables")


if __name__ == "__main__":
    main()
