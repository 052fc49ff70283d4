"""Every error golemm-verify raises, in one flat module.

Each error names the assumption of the paper that the input breaks and carries a
*witness* (a state, an action, a cycle, a reward) so that the message can be
acted on.  All derive from :class:`GolemmError`, which derives from
``ValueError``.
"""

from __future__ import annotations

from typing import Any


class GolemmError(ValueError):
    """Base class of every golemm-verify error."""

    def __init__(self, message: str, *, witness: Any = None) -> None:
        super().__init__(message)
        self.witness = witness


class InvalidWorldError(GolemmError):
    """A world breaks one of the paper's assumptions (Section 2)."""


class MalformedWorldError(InvalidWorldError):
    """The world's tables have the wrong shape, type or contents."""


class TransitionOutOfRangeError(InvalidWorldError):
    """``next_state[s, a]`` names no joint state of the world."""


class GoalNotAbsorbingError(InvalidWorldError):
    """A terminated agent moves or earns a non-zero reward (agent-level termination, Section 2)."""


class NoTerminationError(InvalidWorldError):
    """From some joint state no action sequence terminates every agent (no proper policy)."""


class NonNegativeCycleError(InvalidWorldError):
    """A cycle of joint states that are not all-terminated has team reward >= 0.

    Then improper policies are not "unbounded from below" (Section 2) and the
    undiscounted optimum may be infinite or attained by a policy that never ends.
    """


class RewardBoundsError(GolemmError):
    """A reward lies outside ``[r_min, r_max]`` or ``r_min < 0 <= r_max`` fails (Section 2)."""


class InvalidTaskError(GolemmError):
    """A task's terminal rewards do not match the world's goal sets."""


class WorldTooLargeError(GolemmError):
    """An instance would need more memory than allowed; raised before allocation."""


class WorldFileError(GolemmError):
    """A world or solution file is malformed, of an unknown version, or would be overwritten."""


class NotHomogeneousError(GolemmError):
    """A permutation-symmetry claim (Theorem 7) was asked of agents that are not interchangeable."""


class SweepStoreError(GolemmError):
    """An experiment sweep cannot run or resume: its results store is foreign, corrupt or another sweep's."""


class SolverUnavailableError(GolemmError):
    """An optional solver is not installed (z3-solver: the ``parametric`` extra, ``pip install .[parametric]``)."""


class SmtEncodingError(GolemmError):
    """A proof step's expression has no exact SMT translation (the witness is the sympy subexpression)."""


class SmtModelError(GolemmError):
    """An SMT model fails its exact re-evaluation: the encoding and the step disagree (the witness is the model)."""
