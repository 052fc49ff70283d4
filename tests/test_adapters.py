"""Gymnasium and PettingZoo adapters: their ecosystems' conformance checks, and step-for-step agreement with
the oracle's tables (transitions, and rewards read off the exact solution as Q*(s, a) - V*(s'))."""

from __future__ import annotations

import warnings
from fractions import Fraction

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
pytest.importorskip("pettingzoo")

from gymnasium.utils.env_checker import check_env  # noqa: E402
from pettingzoo.test import parallel_api_test  # noqa: E402

from golemm_verify.core.solve import solve_task, solve_wvf  # noqa: E402
from golemm_verify.interfaces.export import named_world  # noqa: E402
from golemm_verify.interfaces.gym_env import ENV_ID, GolemmEnv  # noqa: E402
from golemm_verify.interfaces.pettingzoo_env import GolemmParallelEnv  # noqa: E402

NAMES = ("grid-3x2", "ring-shared-2x4", "random-2x3-seed0", "separation-individual-3x3")


@pytest.fixture(scope="module", params=NAMES)
def instance(request):
    return named_world(request.param)


def test_gymnasium_check_env(instance):
    env = gym.make(ENV_ID, world=instance.world, task=instance.tasks[0], render_mode="ansi",
                   disable_env_checker=True).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env)


def test_pettingzoo_parallel_api_test(instance):
    env = GolemmParallelEnv(instance.world, instance.tasks[0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        parallel_api_test(env, num_cycles=200)


def _exact_reward(q, v, s, a, nxt):
    """The team reward of (s, a) implied by the Bellman equation of the exact solution: Q*(s, a) - V*(s')."""
    return q[s, a] - v[nxt]


def test_both_adapters_agree_with_the_oracle_step_for_step(instance):
    world, task = instance.world, instance.tasks[0]
    sol = solve_task(world, task)
    q, v = sol.q, sol.v  # Fractions, read once
    rng = np.random.default_rng(0)
    gym_env, raw_env = GolemmEnv(world, task), GolemmEnv(world, task)
    pz_env = GolemmParallelEnv(world, task)
    sizes = [len(acts) for acts in world.actions]
    for episode in range(20):
        s, _ = gym_env.reset(seed=episode)
        pz_obs, _ = pz_env.reset(options={"state": s})
        assert set(pz_obs.values()) == {s} and pz_env.state() == s
        for _ in range(3 * world.n_states):
            drawn = int(rng.integers(world.n_actions))
            raw_env.reset(options={"state": s})
            raw_next, raw_reward, *_ = raw_env.step(drawn)  # any joint action, terminated agents' parts too
            assert raw_next == world.next_state[s, drawn]
            assert Fraction(raw_reward).limit_denominator(10**6) == _exact_reward(q, v, s, drawn, raw_next)
            # PettingZoo: terminated agents have left env.agents; their local action is fixed to 0.
            local = [0 if world.terminated[s, i] else int(b) for i, b in enumerate(np.unravel_index(drawn, sizes))]
            a = int(np.ravel_multi_index(local, sizes))
            nxt, reward, terminated, _, info = gym_env.step(a)
            live = list(pz_env.agents)
            _, pz_rewards, pz_terms, _, _ = pz_env.step({agent: int(local[int(agent[6:])]) for agent in live})
            assert nxt == world.next_state[s, a] == pz_env.state()
            exact = _exact_reward(q, v, s, a, nxt)
            assert Fraction(reward).limit_denominator(10**6) == exact
            assert sum(pz_rewards.values()) == pytest.approx(float(exact), abs=1e-12)
            assert sum(info["agent_rewards"]) == pytest.approx(reward, abs=1e-12)
            assert terminated == bool(world.all_terminated[nxt]) == (not pz_env.agents)
            # A terminated agent leaves env.agents (and stays there, absorbing); the others stay.
            assert pz_env.agents == [f"agent_{i}" for i in range(world.n_agents) if not world.terminated[nxt, i]]
            assert all(pz_terms[agent] == bool(world.terminated[nxt, int(agent[6:])]) for agent in live)
            s = nxt
            if terminated:
                break


def test_extended_rewards_agree_with_the_world_value_function():
    spec = named_world("grid-3x2")
    world, task = spec.world, spec.tasks[0]
    penalty = spec.penalty()
    wvf = solve_wvf(world, task, penalty)
    q, v = wvf.q, wvf.v
    rng = np.random.default_rng(1)
    for g in range(world.n_joint_goals):
        env = GolemmEnv(world, task, penalty=penalty, joint_goal=g)
        s, _ = env.reset(seed=g)
        for _ in range(40):
            a = int(rng.integers(world.n_actions))
            nxt, reward, terminated, _, _ = env.step(a)
            assert Fraction(reward).limit_denominator(10**6) == q[s, g, a] - v[nxt, g]
            s = nxt
            if terminated:
                break


def test_a_terminated_agent_keeps_blocking_its_cell():
    """Grid 3x2: agent 0 done on goal (0, 0); agent 1 at (1, 0) moving W (into (0, 0)) stays (Section 4)."""
    spec = named_world("grid-3x2")
    world = spec.world
    env = GolemmParallelEnv(world, spec.tasks[0])
    obs, _ = env.reset(options={"state": [(0, 0, True), (1, 0, False)]})
    assert env.agents == ["agent_1"]
    west = world.actions[1].index("W")
    obs, rewards, terms, _, _ = env.step({"agent_1": west})
    assert world.state_label(env.state()) == ((0, 0, True), (1, 0, False))
    assert rewards == {"agent_1": -0.01} and terms == {"agent_1": False}


def test_bad_actions_and_starts_are_refused():
    spec = named_world("ring-2x3")
    env = GolemmEnv(spec.world, spec.tasks[0])
    env.reset(seed=0)
    with pytest.raises(ValueError, match="outside"):
        env.step(spec.world.n_actions)
    pz = GolemmParallelEnv(spec.world, spec.tasks[0])
    pz.reset(seed=0)
    with pytest.raises(ValueError, match="no action for the live agent"):
        pz.step({})
    from golemm_verify.core.errors import GolemmError

    with pytest.raises(GolemmError, match="is not a joint state"):
        env.reset(options={"state": [(9, False), (0, False)]})


def _first_disagreement(env, world, q, v, rng, steps: int = 200):
    """First step where ``env`` departs from the oracle's tables, as (s, a, what), or None."""
    s, _ = env.reset(seed=0)
    for _ in range(steps):
        a = int(rng.integers(world.n_actions))
        nxt, reward, terminated, _, _ = env.step(a)
        if nxt != world.next_state[s, a]:
            return s, a, "next state"
        if Fraction(reward).limit_denominator(10**6) != q[s, a] - v[nxt]:
            return s, a, "reward"
        s = nxt
        if terminated:
            s, _ = env.reset()
    return None


def test_the_agreement_check_catches_a_planted_reward_bug():
    spec = named_world("ring-2x3")
    world, task = spec.world, spec.tasks[0]
    sol = solve_task(world, task)
    q, v = sol.q, sol.v

    class LastStepForgotten(GolemmEnv):
        """Planted bug: the step that terminates everyone pays 1 too little."""

        def step(self, action):
            nxt, reward, terminated, truncated, info = super().step(action)
            return nxt, reward - (1 if terminated else 0), terminated, truncated, info

    assert _first_disagreement(GolemmEnv(world, task), world, q, v, np.random.default_rng(2)) is None
    found = _first_disagreement(LastStepForgotten(world, task), world, q, v, np.random.default_rng(2))
    assert found is not None and found[2] == "reward" and world.all_terminated[world.next_state[found[0], found[1]]]


def test_pettingzoo_aec_api_test(instance):
    """The AEC view of the parallel env passes api_test (observations numpy values of the space's dtype)."""
    from pettingzoo.test import api_test
    from pettingzoo.utils.conversions import parallel_to_aec

    env = GolemmParallelEnv(instance.world, instance.tasks[0], max_cycles=50)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        api_test(parallel_to_aec(env), num_cycles=200)
    observations, _ = env.reset(seed=0)
    assert all(obs.dtype == env.observation_space(agent).dtype for agent, obs in observations.items())


def test_gymnasium_make_in_a_fresh_process():
    """Gymnasium >= 1.0 has no plugin entry points (1.4's registry reads none), so a fresh process names the
    module in the id (``module:env-id``, imported by ``gymnasium.make``) or registers it with ``register_envs``."""
    import subprocess
    import sys

    script = """
import warnings
import gymnasium
from gymnasium.utils.env_checker import check_env
from golemm_verify import Task
from golemm_verify.core.worlds import ring_world
world = ring_world(n_agents=1, ring_size=3, goals=((0,),))
task = Task.from_rewards(world, [[5]])
try:
    gymnasium.make("golemm-verify/World-v0", world=world, task=task)
    raise SystemExit("the bare id resolved before the module was imported")
except gymnasium.error.NamespaceNotFound:
    pass
env = gymnasium.make("golemm_verify.interfaces.gym_env:golemm-verify/World-v0", world=world, task=task)
assert env.spec.id == "golemm-verify/World-v0" and env.unwrapped.spec is not None
with warnings.catch_warnings():
    warnings.simplefilter("error")
    check_env(env.unwrapped)
print("ok")
"""
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stderr
