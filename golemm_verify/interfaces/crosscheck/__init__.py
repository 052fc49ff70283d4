"""A second opinion from a trusted checker: the oracle's values re-solved by Storm's exact engine.

:func:`storm_problem` states a task (Section 2) or the world value function of
Definitions 1-3 as what Storm solves, the minimal expected total cost until
every agent has terminated, with **non-negative** costs (Storm's minimising
engines assume them: with mixed-sign costs they return wrong values without an
error).  :func:`prism_program` writes it in the PRISM language; with the
optional extra ``storm`` (``pip install "golemm-verify[storm]"``),
:func:`storm_values` solves it with Storm's exact (rational) sparse engine and
:func:`crosscheck` compares every value with the oracle's.

The cost shift
--------------
The cost of joint action ``a`` in joint state ``s`` is ``-R(s, a)`` (the team
reward, or the extended team reward of Definition 2 for one joint goal ``g``),
*shifted by a potential* ``psi``: ``c(s, a) = -R(s, a) + psi(s) - psi(s')`` with
``s' = P(s, a)`` and ``psi = 0`` where every agent has terminated.  Along any
episode from ``s`` the shifts telescope to ``psi(s)``, so
``V*(s) = psi(s) - C*(s)`` with ``C*`` Storm's minimal cost: the shift changes
no policy's ranking and no cycle's cost.  ``psi(s)`` is the sum, over the agents
not terminated in ``s``, of their largest terminal reward (0 if none is
positive): a *credit* each agent carries and gives back when it terminates.
When every background reward is <= 0 (every world the builders make) this makes
every cost non-negative.  Otherwise (a world with some positive background
reward) ``psi`` is the oracle's own ``V*``; the costs are then non-negative
exactly when ``V*`` satisfies the Bellman inequalities, and Storm's ``C*`` must
be 0 everywhere, so a wrong ``V*`` still shows (a negative cost, refused, or a
non-zero ``C*``).  :attr:`StormProblem.potential` says which was used.
"""

from .prism import MAX_ENTRIES, StormProblem, prism_program, shift_back, storm_problem, write_prism
from .storm import CrossCheck, crosscheck, storm_available, storm_values

__all__ = [
    "MAX_ENTRIES",
    "CrossCheck",
    "StormProblem",
    "crosscheck",
    "prism_program",
    "shift_back",
    "storm_available",
    "storm_problem",
    "storm_values",
    "write_prism",
]
