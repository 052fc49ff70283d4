"""The symbols, domains and shared phrases of the proof tables (:mod:`.thm2`, :mod:`.lem1`, :mod:`.thm5`).

Scalars of the appendix proofs of ``/work/shared/paper/golemm-paper.md``: rewards (Section 2 (v)),
the penalty ``\\tilde R_min`` of Definition 1, the diameter ``D``, the agent counts ``n = |I|``,
``m = |I~|`` and ``l = |J|``, and one real symbol per quantity a proof line names (a sum over an agent
set is one symbol, for example ``SumdG`` for ``sum_{i in I~}(G^{*,i} - G^{g,i})``).
"""

from __future__ import annotations

import sympy as sp

#: The names the package re-exports (``golemm_verify.claims.proof_algebra.Rmin`` and so on).
__all__ = [
    "Rmin", "Rmax", "Rt", "D", "n", "m", "l", "T", "k", "Pstar", "Pg", "Pd", "Gstar", "Gg", "G", "dG_max",
    "SumdG", "SumConst", "dP", "dP_max", "dP_min", "Rhat", "Rhat1", "Rhat2", "Wplus", "Wminus", "SumRdP",
    "SumRdP_plus", "SumRdP_minus", "SumdP_plus", "SumdP_minus", "Ustar", "Ug", "Vstar", "Vg", "Vbar_star",
    "Vbar_g", "P_j", "P_rest", "Q_i", "Q_j", "Q_jp", "Q_r", "Q_u", "Q_lo", "SumQ", "S1", "S2", "q1", "q2",
    "Qt_r", "Q2_r", "Qt_u", "M_r", "M_u", "K_PEN", "DOM_T2", "DOM_L", "RT_BOUND", "PD_BOUND", "TRAJECTORY_SUM",
    "INTENDED_T",
]

Rmin, Rmax = sp.symbols("Rmin Rmax", real=True)
#: The penalty \tilde R_min of Definition 1.
Rt = sp.Symbol("Rt", real=True)
D, n, m, l = sp.symbols("D n m l", integer=True)  # noqa: E741 - the paper's l = |J|
#: T^i, a count of non-terminal reward steps.
T = sp.Symbol("T", integer=True)
#: |I~^+| or |I~^-|: a number of agents.
k = sp.Symbol("k", integer=True)
#: P^* and P^g (numbers of agents reaching their goal) and their difference P^* - P^g.
Pstar, Pg, Pd = sp.symbols("Pstar Pg Pd", integer=True)

(
    Gstar, Gg, G, dG_max, SumdG, SumConst,
    dP, dP_max, dP_min, Rhat, Rhat1, Rhat2,
    Wplus, Wminus, SumRdP, SumRdP_plus, SumRdP_minus, SumdP_plus, SumdP_minus,
    Ustar, Ug, Vstar, Vg, Vbar_star, Vbar_g,
    P_j, P_rest, Q_i, Q_j, Q_jp, Q_r, Q_u, Q_lo, SumQ, S1, S2, q1, q2,
    Qt_r, Q2_r, Qt_u, M_r, M_u,
) = sp.symbols(
    "Gstar Gg G dG_max SumdG SumConst "
    "dP dP_max dP_min Rhat Rhat1 Rhat2 "
    "Wplus Wminus SumRdP SumRdP_plus SumRdP_minus SumdP_plus SumdP_minus "
    "Ustar Ug Vstar Vg Vbar_star Vbar_g "
    "P_j P_rest Q_i Q_j Q_jp Q_r Q_u Q_lo SumQ S1 S2 q1 q2 "
    "Qt_r Q2_r Qt_u M_r M_u",
    real=True,
)

#: n((Rmin - Rmax)D + Rmin): the bound on the penalty in Definition 1.
K_PEN = n * ((Rmin - Rmax) * D + Rmin)

# --------------------------------------------------------------------------------------
# Domains (Section 2 and Definition 1 of the paper)
# --------------------------------------------------------------------------------------

#: R_min < 0 <= R_max (Section 2 (v)) and D >= 1.
_REWARD_DOMAIN = (sp.Lt(Rmin, 0), sp.Ge(Rmax, 0), sp.Ge(D, 1))
#: Theorem 2: 1 <= m = |I~| <= n (m >= 1 because P^* < P^g needs an agent).
DOM_T2 = _REWARD_DOMAIN + (sp.Ge(m, 1), sp.Ge(n, m))
#: Lemma 7 and Theorem 5: 1 <= l = |J| <= m = |I~| <= n.
DOM_L = _REWARD_DOMAIN + (sp.Ge(l, 1), sp.Ge(m, l), sp.Ge(n, m))
#: Definition 1: \tilde R_min <= n((R_min - R_max)D + R_min).
RT_BOUND = sp.Le(Rt, K_PEN)
#: Theorem 2 (ii): P^* - P^g <= -1.
PD_BOUND = sp.Le(Pd, -1)

# --------------------------------------------------------------------------------------
# Justifications cited by more than one proof
# --------------------------------------------------------------------------------------

#: Why a return over the non-terminal steps lies between T^i Rmin and T^i Rmax.
TRAJECTORY_SUM = "a sum over t = 0..T^i - 1 has T^i terms, each in [Rmin, Rmax] (Section 2 (v))"
#: The reading of "T^i <= D" that the ``-intended`` steps of Theorem 2 and Lemma 7 use.
INTENDED_T = (
    "intended reading: the terminal transition happens at t = T^i, so a trajectory of at "
    "most D steps has T^i + 1 <= D (this is the convention of Lemma 6)"
)
