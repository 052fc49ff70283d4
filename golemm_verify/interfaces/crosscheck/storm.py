"""Re-solve an exported problem with Storm's exact sparse engine (optional extra ``storm``: stormpy)."""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ...core.errors import GolemmError
from ...core.solve import solve_task, solve_wvf
from ...core.world import Task, World
from ...files.world_file import signals_held
from .prism import StormProblem, prism_program, shift_back, storm_problem


def storm_available() -> bool:
    try:
        import stormpy  # noqa: F401
    except ImportError:
        return False
    return True


def _stormpy():
    try:
        import stormpy
    except ImportError:
        raise GolemmError('the Storm cross-check needs stormpy: pip install "golemm-verify[storm]"') from None
    return stormpy


def storm_values(problem: StormProblem) -> np.ndarray:
    """Storm's exact minimal costs ``C*(s, k)`` (Fractions, shape (S, K)) of ``R{"cost_k"}min=? [F "done"]``."""
    stormpy = _stormpy()
    # Signals held until the directory is gone: an interrupted parse leaves no golemm-storm-* directory
    # (the CLI's stop handler ends the process with os._exit, which would skip the cleanup).
    with signals_held(), tempfile.TemporaryDirectory(prefix="golemm-storm-") as tmp:
        path = os.path.join(tmp, "model.prism")
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(prism_program(problem))
        program = stormpy.parse_prism_program(path)
    n_states = problem.world.n_states
    out = np.empty((n_states, problem.n_goals), dtype=object)
    variable = program.get_module("world").get_integer_variable("s").expression_variable
    for k in range(problem.n_goals):
        prop = stormpy.parse_properties(f'R{{"cost_{k}"}}min=? [F "done"]', program)[0]
        options = stormpy.BuilderOptions([prop.get_raw_formula()])
        options.set_build_state_valuations()
        model = stormpy.build_model[stormpy.Rational](program, options=options)
        if model.nr_states != n_states:
            raise GolemmError(f"Storm built {model.nr_states} states for {n_states} joint states")
        result = stormpy.model_checking(model, prop, only_initial_states=False)
        for state in model.states:
            s = int(model.state_valuations.get_int64_value(state.id, variable))
            out[s, k] = Fraction(str(result.get_value(state.id)))
    return out


@dataclass(frozen=True)
class CrossCheck:
    """Outcome of comparing the oracle's exact values with Storm's, entry by entry."""

    kind: str
    potential: str
    compared: int
    mismatches: tuple[tuple[int, int, Fraction, Fraction], ...]  # (s, k, ours, Storm's), at most 10

    @property
    def agrees(self) -> bool:
        return not self.mismatches


def crosscheck(world: World, task: Task, *, kind: str = "task", penalty=None, storm_solver=storm_values) -> CrossCheck:
    """Solve exactly with the oracle and with Storm (``storm_solver``) and compare every value ``V*(s[, g])``."""
    if kind == "task":
        ours = solve_task(world, task).v.reshape(world.n_states, 1)
    else:
        ours = solve_wvf(world, task, penalty).v
    problem = storm_problem(world, task, kind=kind, penalty=penalty, oracle_values=ours)
    theirs = shift_back(problem, storm_solver(problem))
    bad = [(s, k, ours[s, k], theirs[s, k]) for s, k in np.ndindex(ours.shape) if ours[s, k] != theirs[s, k]]
    return CrossCheck(kind, problem.potential, int(ours.size), tuple(bad[:10]))
