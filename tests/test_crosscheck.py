"""A second opinion (issue 7): the oracle's exact values against Storm's exact engine, and the cost shift.

The shift is checked without Storm too: the shifted problem is solved by a
plain minimising value iteration written here over Fractions (an independent
method), shifted back and compared with :func:`solve_task` / :func:`solve_wvf`.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from golemm_verify.cli import main
from golemm_verify.core.diameter import default_penalty
from golemm_verify.core.errors import GolemmError
from golemm_verify.core.solve import solve_task, solve_wvf
from golemm_verify.core.world import Task
from golemm_verify.core.worlds import ring_world
from golemm_verify.instances import strategies as gs
from golemm_verify.instances.named import NAMED
from golemm_verify.interfaces.crosscheck import crosscheck, prism_program, shift_back, storm_problem


def min_cost(problem) -> np.ndarray:
    """Minimal total cost until every agent has terminated, by value iteration from 0 (costs >= 0), Fractions."""
    world = problem.world
    done = world.all_terminated
    cost = [[[Fraction(int(problem.cost[s, k, a]), problem.denominator) for a in range(world.n_actions)]
             for k in range(problem.n_goals)] for s in range(world.n_states)]
    big = Fraction(10**30)
    value = [[Fraction(0) if done[s] else big for _ in range(problem.n_goals)] for s in range(world.n_states)]
    for _ in range(world.n_states + 2):
        new = [[Fraction(0) if done[s] else min(cost[s][k][a] + value[int(world.next_state[s, a])][k]
                                                for a in range(world.n_actions))
                for k in range(problem.n_goals)] for s in range(world.n_states)]
        if new == value:
            break
        value = new
    return np.array(value, dtype=object)


def ring_instance():
    world = ring_world(n_agents=2, ring_size=4, goals=((0, 2), (1,)))
    return world, Task.from_rewards(world, [[1, 3], [2]])


def test_costs_are_non_negative_and_the_shift_is_exact_by_an_independent_solver():
    world, task = ring_instance()
    for kind, penalty in (("task", None), ("wvf", default_penalty(world, task))):
        problem = storm_problem(world, task, kind=kind, penalty=penalty)
        assert problem.potential == "credit" and (problem.cost >= 0).all()
        ours = solve_task(world, task).v[:, None] if kind == "task" else solve_wvf(world, task, penalty).v
        assert (shift_back(problem, min_cost(problem)) == ours).all()


def test_the_unshifted_problem_has_negative_costs():
    # why the shift is needed: -R alone is negative wherever a terminal reward is earned
    world, task = ring_instance()
    problem = storm_problem(world, task)
    psi = problem.potential_values
    unshifted = problem.cost - psi[:, :, None] + np.moveaxis(psi[np.asarray(world.next_state)], 2, 1)
    unshifted[world.all_terminated] = 0
    assert unshifted.min() < 0


def test_a_positive_background_reward_falls_back_to_the_oracle_potential_and_a_wrong_oracle_shows():
    from golemm_verify.files.world_file import loads_world

    # one agent: a -(+1)-> b -(+1)... is not allowed (cycles must be negative); a -(+1)-> b -(-5)-> a, b -> goal
    doc = {"format": "golemm-verify/world", "version": 1, "name": "positive step", "homogeneous": True,
           "local_states": [["a", "b", "g"]], "actions": [["x", "y"]], "goals": [["g"]],
           "joint_states": [[0], [1], [2]], "next_state": [[1, 1], [0, 2], [2, 2]],
           "background_reward": [[["1"], ["1"]], [["-5"], ["-1"]], [["0"], ["0"]]],
           "tasks": [{"name": "t", "goal_reward": [["0"]]}]}
    wf = loads_world(__import__("json").dumps(doc))
    world, task = wf.world, wf.tasks[0]
    ours = solve_task(world, task).v
    assert list(ours) == [Fraction(1), Fraction(0), Fraction(0)]  # by hand: a -> b (+1), b -> g (0)
    with pytest.raises(GolemmError, match="positive background reward"):
        storm_problem(world, task)
    problem = storm_problem(world, task, oracle_values=ours)
    assert problem.potential == "oracle" and (problem.cost >= 0).all()
    assert (shift_back(problem, min_cost(problem))[:, 0] == ours).all()
    too_high = ours.copy()
    too_high[0] = Fraction(5)  # planted bug: V(a) = 5 satisfies every Bellman inequality, yet C*(a) = 4 != 0
    problem = storm_problem(world, task, oracle_values=too_high)
    assert list(shift_back(problem, min_cost(problem))[:, 0]) == list(ours)  # the true values come back
    too_low = ours.copy()
    too_low[0] = Fraction(0)  # planted bug: V(a) = 0 < R(a, x) + V(b) = 1, a negative cost: refused
    with pytest.raises(GolemmError, match="violate a Bellman inequality"):
        storm_problem(world, task, oracle_values=too_low)


def test_prism_text_is_well_formed():
    world, task = ring_instance()
    text = prism_program(storm_problem(world, task))
    lines = text.splitlines()
    assert lines[1] == "mdp" and "endmodule" in lines and "init true endinit" in lines
    commands = [ln for ln in lines if ln.strip().startswith("[a") and "->" in ln]
    assert len(commands) == world.n_states * world.n_actions
    assert text.count('rewards "cost_0"') == 1 and text.count("endrewards") == 1
    stormpy = pytest.importorskip("stormpy")
    import tempfile

    with tempfile.NamedTemporaryFile("w", suffix=".prism") as fh:
        fh.write(text)
        fh.flush()
        program = stormpy.parse_prism_program(fh.name)
    assert program.nr_modules == 1


# ====================================================================== Storm
stormpy = pytest.importorskip("stormpy")


@pytest.mark.parametrize("inst", NAMED[:8], ids=lambda i: i.name)
def test_storm_agrees_on_named_instances(inst):
    world, task, other = inst.build()
    if world.n_states * world.n_joint_goals * world.n_actions > 20_000:
        pytest.skip("large for a quick test")
    assert crosscheck(world, task).agrees and crosscheck(world, other).agrees
    assert crosscheck(world, task, kind="wvf", penalty=default_penalty(world, task)).agrees


@settings(max_examples=12, deadline=None)
@given(gs.worlds(max_agents=2), st.data())
def test_storm_agrees_on_generated_worlds(world, data):
    task = data.draw(gs.tasks(world))
    result = crosscheck(world, task)
    assert result.agrees and result.compared == world.n_states
    result = crosscheck(world, task, kind="wvf", penalty=default_penalty(world, task))
    assert result.agrees and result.compared == world.n_states * world.n_joint_goals


def test_a_disagreement_is_reported():
    world, task = ring_instance()
    from golemm_verify.interfaces.crosscheck.storm import storm_values

    def off_by_a_seventh(problem):
        values = storm_values(problem)
        values[3, 0] += Fraction(1, 7)  # planted bug in the "second opinion"
        return values

    result = crosscheck(world, task, storm_solver=off_by_a_seventh)
    assert not result.agrees and [m[:2] for m in result.mismatches] == [(3, 0)]


def test_cli(capsys, tmp_path):
    out_file = tmp_path / "ring.prism"
    code = main(["crosscheck", "ring", "--storm", "--prism-out", str(out_file)])
    out = capsys.readouterr().out
    assert code == 0 and out.count("Storm (exact) agrees") == 2 and out_file.read_text().startswith("//")
    assert main(["crosscheck", "ring"]) == 2 and "--storm" in capsys.readouterr().err
    assert main(["crosscheck", "ring", "--prism-out", str(out_file)]) == 2  # never overwritten silently


STOPPED_PARSE = """
import os, signal, sys, time
import stormpy
from golemm_verify.cli import _stop
from golemm_verify.interfaces.crosscheck.prism import storm_problem
from golemm_verify.interfaces.crosscheck.storm import storm_values
from golemm_verify.core.world import Task
from golemm_verify.core.worlds import ring_world

def parse_interrupted(path):  # Ctrl-C while Storm parses the model
    signal.raise_signal(signal.SIGINT)
    time.sleep(0.2)
    raise AssertionError("the signal was not delivered")

stormpy.parse_prism_program = parse_interrupted
signal.signal(signal.SIGINT, _stop)  # the CLI's handler: ends the process with os._exit
world = ring_world(n_agents=1, ring_size=3, goals=((0,),))
storm_values(storm_problem(world, Task.from_rewards(world, [[1]])))
"""


def test_an_interrupted_storm_parse_leaves_no_temporary_directory(tmp_path):
    """Issue 15, point 4: the stop handler's os._exit must not skip removing golemm-storm-*."""
    import os
    import subprocess
    import sys

    pytest.importorskip("stormpy")
    script = tmp_path / "stopped.py"
    script.write_text(STOPPED_PARSE)
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    done = subprocess.run([sys.executable, str(script)], env={**os.environ, "TMPDIR": str(scratch)},
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 130, done.stderr
    assert "interrupted" in done.stderr
    assert list(scratch.iterdir()) == []
