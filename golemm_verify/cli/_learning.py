"""Options shared by ``learn`` and ``experiment`` (the tabular learners of Section 3.4 and Appendix A.2): the
learning hyperparameters of Algorithm 1, the value syntax they read, and the error both verbs raise."""

from __future__ import annotations

import argparse
import math

from ..core.errors import GolemmError
from ..learning.learners import IQL_OBSERVATIONS, IQL_REWARDS


class LearnCommandError(GolemmError):
    """A ``learn`` / ``experiment`` option is malformed or does not apply."""


def grid_arg(text: str) -> tuple[int, int]:
    try:
        w, h = text.lower().split("x")
        return int(w), int(h)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT such as 4x4, got {text!r}") from exc


def q_init_arg(text: str):
    if text == "pessimistic":
        return text
    try:
        return float(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"expected a number or 'pessimistic', got {text!r}") from exc


def finite_arg(text: str) -> float:
    try:
        value = float(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from exc
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def add_learning_options(p) -> None:
    h = p.add_argument_group("learning (Algorithm 1; decisions in golemm_verify.learning.learners)")
    h.add_argument("--alpha", type=float, default=None, help="learning rate in (0, 1] (default 1)")
    h.add_argument("--epsilon", type=float, default=None, help="exploration rate in [0, 1] (default 0.1)")
    h.add_argument("--q-init", type=q_init_arg, default=None,
                   help="initial value of every entry, or 'pessimistic' (the default: below every optimal value; "
                   "learn: golemm_verify.learning.learners.optimal_value_floor, experiments: (n + 2) R~_min); "
                   "0 is the authors' choice and can make zero-shot inference fail")
    h.add_argument("--max-episode-steps", type=int, default=None, help="truncation (default 100)")
    h.add_argument("--eval-every", type=int, default=None, help="steps between evaluations")
    h.add_argument("--eval-starts", type=int, default=None, help="number of evaluation start placements")
    h.add_argument("--criterion", choices=("all-goals", "reachable-goals", "task"), default=None,
                   help="GOL convergence criterion (golemm_verify.learning.evaluation)")
    h.add_argument("--iql-observation", choices=IQL_OBSERVATIONS, default=None)
    h.add_argument("--iql-reward", choices=IQL_REWARDS, default=None)


