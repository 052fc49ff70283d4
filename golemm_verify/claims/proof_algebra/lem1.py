"""The proof of Lemma 7 (= Lemma 1) as a table of steps, in the paper's order.

Appendix A.1.2 of ``/work/shared/paper/golemm-paper.md``: ``Q^*(s, a)`` is the maximum of the WVF over the
joint goals reachable by the non-terminated agents ``I~``.  The proof bounds ``Q^*(s, g_r, a) >= mDRmin``
for a reachable joint goal ``g_r`` (by mastery, Theorem 2, every agent of ``I~`` reaches it), bounds
``Q^*(s, g_u, a)`` above for an unreachable one (the ``l = |J| >= 1`` agents that cannot reach their goal
collect the penalty ``\\tilde R_min`` of Definition 1), shows in the 'Next we show' chain that the first
bound exceeds the second, and concludes that the maximum over all joint goals is attained on ``G_r``.
Each row is one printed line (:class:`.ProofStep`); a row with the suffix ``-intended`` is the evident
intended reading of the printed line before it.
"""

from __future__ import annotations

import sympy as sp

from .step import ProofStep
from .symbols import (
    DOM_L,
    INTENDED_T,
    K_PEN,
    RT_BOUND,
    S1,
    S2,
    TRAJECTORY_SUM,
    D,
    G,
    M_r,
    M_u,
    P_j,
    P_rest,
    Q_i,
    Q_j,
    Q_lo,
    Q_r,
    Q_u,
    Rhat,
    Rmax,
    Rmin,
    Rt,
    SumQ,
    T,
    l,
    m,
    n,
    q1,
    q2,
)

CLAIM = "lem-1"
GOAL_R = "Appendix A.1.2, proof of Lemma 7 (= Lemma 1), joint goal g_r"
GOAL_U = "Appendix A.1.2, proof of Lemma 7 (= Lemma 1), joint goal g_u"
NEXT_WE_SHOW = "Appendix A.1.2, proof of Lemma 7 (= Lemma 1), 'Next we show' chain"
MAXIMISATION = "Appendix A.1.2, proof of Lemma 7 (= Lemma 1), final maximisation"

#: The 'Next we show' inequality: mDRmin exceeds the g_u bound.
TARGET = sp.Gt(m * D * Rmin, (m * D - l - l * n * D) * Rmax + l * n * (D + 1) * Rmin)

#: The steps in the order the report prints them.
STEPS = (
    # ---- joint goal g_r --------------------------------------------------------------------------
    ProofStep(
        id="lem1-gr-mastery", claim_id=CLAIM, location=GOAL_R,
        printed=(
            r"Since $\mathbf{g}_r^{\tilde{I}}$ is reachable, by mastery $\sum_{i \in \tilde{I}} "
            r"P^{i,r} = m$ where $m = |\tilde{I}|$. Thus, $P^{i,r} = 1$ for all $i \in \tilde{I}$."
        ),
        premises=(sp.Le(P_j, 1), sp.Le(P_rest, m - 1), sp.Eq(P_j + P_rest, m)),
        conclusion=sp.Eq(P_j, 1),
        justification="probabilities are <= 1: P_rest, the sum of the other m - 1 agents, is <= m - 1",
        domain=DOM_L,
    ),
    ProofStep(
        id="lem1-gr-case1", claim_id=CLAIM, location=GOAL_R,
        printed=(
            r"Therefore, $\bar{Q}_M^{i,*}(\mathbf{s}, \mathbf{g}_r, \mathbf{a}) = \hat{R}_M^i(g_r^i)$ "
            r"which means $\bar{Q}_M^{i,*}(\mathbf{s}, \mathbf{g}_r, \mathbf{a}) \geq R_{min}$."
        ),
        premises=(sp.Eq(Q_i, Rhat), sp.Ge(Rhat, Rmin), sp.Le(Rhat, Rmax)),
        conclusion=sp.Ge(Q_i, Rmin),
        justification="terminal rewards lie in [Rmin, Rmax]",
        domain=DOM_L,
    ),
    ProofStep(
        id="lem1-gr-case2-G", claim_id=CLAIM, location=GOAL_R,
        printed=(
            r"$T^i-1 \leq D-1$ since D is the maximum length of any trajectory. Thus, "
            r"$\mathbb{E}^{\bar{\pi}^*}[\sum_{t=0}^{T^i-1} \bar{R}_M^i(\mathbf{s}_t,g_r^i,\mathbf{a},"
            r"\mathbf{s}_{t+1})] \geq R_{min}(D-1)$"
        ),
        premises=(sp.Le(T - 1, D - 1), sp.Ge(T, 0), sp.Ge(G, Rmin * T)),
        conclusion=sp.Ge(G, Rmin * (D - 1)),
        justification="T^i - 1 <= D - 1; " + TRAJECTORY_SUM,
        domain=DOM_L,
    ),
    ProofStep(
        id="lem1-gr-case2-G-intended", claim_id=CLAIM, location=GOAL_R,
        printed=(
            r"(intended) $T^i + 1 \leq D \Rightarrow \mathbb{E}[\sum_{t=0}^{T^i-1} \bar{R}_M^i] "
            r"\geq R_{min}(D-1)$"
        ),
        premises=(sp.Le(T + 1, D), sp.Ge(T, 0), sp.Ge(G, Rmin * T)),
        conclusion=sp.Ge(G, Rmin * (D - 1)),
        justification=INTENDED_T,
        domain=DOM_L,
    ),
    ProofStep(
        id="lem1-gr-case2-Q", claim_id=CLAIM, location=GOAL_R,
        printed=(
            r"Since $\hat{R}_M^i(g_r^i) \geq R_{min}$ we get $\bar{Q}_M^{i,*}(\mathbf{s},\mathbf{g}_r,"
            r"\mathbf{a}) \geq DR_{min}$."
        ),
        premises=(sp.Eq(Q_i, G + Rhat), sp.Ge(G, Rmin * (D - 1)), sp.Ge(Rhat, Rmin)),
        conclusion=sp.Ge(Q_i, D * Rmin),
        justification="case 2: Q = E[sum] + Rhat; previous line; Rhat >= Rmin",
        domain=DOM_L,
    ),
    ProofStep(
        id="lem1-gr-combine", claim_id=CLAIM, location=GOAL_R,
        printed=(
            r"Combining case 1 and case 2 we get $$\bar{Q}_{M}^{i,*}(\mathbf{s}, \mathbf{g}_{r}, "
            r"\mathbf{a}) \geq DR_{min}$$"
        ),
        premises=(sp.Ge(Q_i, Rmin),),
        conclusion=sp.Ge(Q_i, D * Rmin),
        justification="case 1 gives Q >= Rmin (case 2 already gives D*Rmin); Rmin >= D*Rmin as D >= 1",
        domain=DOM_L,
    ),
    ProofStep(
        id="lem1-gr-sum", claim_id=CLAIM, location=GOAL_R,
        printed=(
            r"$$\Longrightarrow \sum_{i \in \tilde{I}} \bar{Q}_{M}^{i,*}(\mathbf{s}, \mathbf{g}_{r}, "
            r"\mathbf{a}) \geq mDR_{min}$$"
        ),
        premises=(sp.Ge(Q_lo, D * Rmin), sp.Ge(SumQ, m * Q_lo)),
        conclusion=sp.Ge(SumQ, m * D * Rmin),
        justification="Q_lo = smallest term >= D*Rmin; a sum of m terms is at least m*Q_lo",
        domain=DOM_L,
    ),
    ProofStep(
        id="lem1-gr-total", claim_id=CLAIM, location=GOAL_R,
        printed=(
            r"$$\Longrightarrow \bar{Q}_{M}^{*}(\mathbf{s}, \mathbf{g}_{r}, \mathbf{a}) \geq "
            r"mDR_{min}$$"
        ),
        premises=(sp.Eq(Q_r, SumQ), sp.Ge(SumQ, m * D * Rmin)),
        conclusion=sp.Ge(Q_r, m * D * Rmin),
        justification="Lemma 4: Q^*(s, g, a) is the sum over I~ of Q^{i,*}",
        domain=DOM_L,
    ),
    # ---- joint goal g_u --------------------------------------------------------------------------
    ProofStep(
        id="lem1-gu-notJ", claim_id=CLAIM, location=GOAL_U,
        printed=(
            r"For all $i \in \tilde{I} \setminus J$, we have $\bar{Q}_M^{i,*}(\mathbf{s}, "
            r"\mathbf{g}_u, \mathbf{a}) = \bar{R}_M^i(\mathbf{s}, g_u^i, \mathbf{a}, \mathbf{s}') "
            r"\mathbb{1}_{s^{i,'} \notin \mathcal{G}^i} + G_{T^i-1}^{i,u} + \hat{R}_M^i(g_u^i)$ which "
            r"implies $\bar{Q}_M^{i,*}(\mathbf{s}, \mathbf{g}_u, \mathbf{a}) \leq DR_{max}$ similarly "
            r"to before."
        ),
        premises=(sp.Le(T - 1, D - 1), sp.Ge(T, 0), sp.Le(G, Rmax * T), sp.Le(Rhat, Rmax), sp.Eq(Q_i, G + Rhat)),
        conclusion=sp.Le(Q_i, D * Rmax),
        justification=(
            "'similarly to before' = the g_r case 2 argument: T^i - 1 <= D - 1; " + TRAJECTORY_SUM
            + "; Rhat <= Rmax"
        ),
        domain=DOM_L,
    ),
    ProofStep(
        id="lem1-gu-notJ-intended", claim_id=CLAIM, location=GOAL_U,
        printed=(
            r"(intended) $T^i + 1 \leq D \Rightarrow \bar{Q}_M^{i,*}(\mathbf{s}, \mathbf{g}_u, "
            r"\mathbf{a}) \leq DR_{max}$"
        ),
        premises=(sp.Le(T + 1, D), sp.Ge(T, 0), sp.Le(G, Rmax * T), sp.Le(Rhat, Rmax), sp.Eq(Q_i, G + Rhat)),
        conclusion=sp.Le(Q_i, D * Rmax),
        justification=INTENDED_T,
        domain=DOM_L,
    ),
    ProofStep(
        id="lem1-gu-J-case1", claim_id=CLAIM, location=GOAL_U,
        printed=(
            r"$$\bar{Q}_{M}^{j,*}(\mathbf{s}, \mathbf{g}_{u}, \mathbf{a}) = \tilde{R}_{min}$$ "
            r"$$\Longrightarrow \bar{Q}_{M}^{j,*}(\mathbf{s}, \mathbf{g}_{u}, \mathbf{a}) \le "
            r"n((R_{min} - R_{max})D + R_{min})$$"
        ),
        premises=(sp.Eq(Q_j, Rt),),
        conclusion=sp.Le(Q_j, K_PEN),
        justification="Definition 1",
        domain=DOM_L + (RT_BOUND,),
    ),
    ProofStep(
        id="lem1-gu-J-case2", claim_id=CLAIM, location=GOAL_U,
        printed=(
            r"$$= \mathbb{E}^{\bar{\pi}^{*}} \left[ \sum_{t=0}^{T^{j}-1} "
            r"\bar{R}_{M}^{j}(\mathbf{s}_{t},g_{u}^{j},\mathbf{a}_{t},\mathbf{s}_{t+1}) \right] + "
            r"\tilde{R}_{min} \Longrightarrow "
            r"\bar{Q}_{M}^{j,*}(\mathbf{s},\mathbf{g}_{u},\mathbf{a}) \leq (D-1)R_{max} + "
            r"\tilde{R}_{min}$$"
        ),
        premises=(sp.Eq(Q_j, G + Rt), sp.Le(T - 1, D - 1), sp.Ge(T, 0), sp.Le(G, Rmax * T)),
        conclusion=sp.Le(Q_j, (D - 1) * Rmax + Rt),
        justification="no justification printed; the bound of the g_r case (T^i - 1 <= D - 1); " + TRAJECTORY_SUM,
        domain=DOM_L + (RT_BOUND,),
    ),
    ProofStep(
        id="lem1-gu-J-case2-intended", claim_id=CLAIM, location=GOAL_U,
        printed=(
            r"(intended) $T^j + 1 \leq D \Rightarrow \bar{Q}_{M}^{j,*} \leq (D-1)R_{max} + "
            r"\tilde{R}_{min}$"
        ),
        premises=(sp.Eq(Q_j, G + Rt), sp.Le(T + 1, D), sp.Ge(T, 0), sp.Le(G, Rmax * T)),
        conclusion=sp.Le(Q_j, (D - 1) * Rmax + Rt),
        justification=INTENDED_T,
        domain=DOM_L + (RT_BOUND,),
    ),
    ProofStep(
        id="lem1-gu-J-combine", claim_id=CLAIM, location=GOAL_U,
        printed=(
            r"Combining case 1 and case 2, we have $\bar{Q}_{M}^{j,*}(\mathbf{s},\mathbf{g}_{u},"
            r"\mathbf{a}) \leq (D-1)R_{max} + \tilde{R}_{min}$."
        ),
        premises=(sp.Eq(Q_j, Rt),),
        conclusion=sp.Le(Q_j, (D - 1) * Rmax + Rt),
        justification="case 1 (Q = Rt) is within the case-2 bound as (D - 1)Rmax >= 0",
        domain=DOM_L + (RT_BOUND,),
    ),
    ProofStep(
        id="lem1-gu-split", claim_id=CLAIM, location=GOAL_U,
        printed=(
            r"$$\bar{Q}_{M}^{*}(\mathbf{s},\mathbf{g}_{u},\mathbf{a}) = "
            r"\sum_{i \in \bar{I} \setminus J} \bar{Q}_{M}^{i,*}(\mathbf{s},\mathbf{g}_{u},\mathbf{a}) "
            r"+ \sum_{i \in J} "
            r"\bar{Q}_{M}^{i,*}(\mathbf{s},\mathbf{g}_{u},\mathbf{a}) \Longrightarrow "
            r"\bar{Q}_{M}^{*}(\mathbf{s},\mathbf{g}_{u},\mathbf{a}) \leq (m-l)DR_{max} + "
            r"l((D-1)R_{max} + \tilde{R}_{min}) \qquad \text{where } l = |J|$$"
        ),
        premises=(
            sp.Eq(Q_u, S1 + S2),
            sp.Le(S1, (m - l) * q1),
            sp.Le(q1, D * Rmax),
            sp.Le(S2, l * q2),
            sp.Le(q2, (D - 1) * Rmax + Rt),
        ),
        conclusion=sp.Le(Q_u, (m - l) * D * Rmax + l * ((D - 1) * Rmax + Rt)),
        justification="q1, q2 = largest terms over I~ \\ J (m - l agents) and J (l agents), bounded above",
        domain=DOM_L + (RT_BOUND,),
    ),
    ProofStep(
        id="lem1-gu-collect", claim_id=CLAIM, location=GOAL_U,
        printed=(
            r"$$\Longrightarrow \bar{Q}_{M}^{*}(\mathbf{s},\mathbf{g}_{u},\mathbf{a}) \leq "
            r"(mD-l)R_{max} + l\tilde{R}_{min}$$"
        ),
        premises=(sp.Le(Q_u, (m - l) * D * Rmax + l * ((D - 1) * Rmax + Rt)),),
        conclusion=sp.Le(Q_u, (m * D - l) * Rmax + l * Rt),
        justification="collecting Rmax terms",
        domain=DOM_L + (RT_BOUND,),
    ),
    ProofStep(
        id="lem1-gu-sub-Rt", claim_id=CLAIM, location=GOAL_U,
        printed=(
            r"$$\Longrightarrow \bar{Q}_{M}^{*}(\mathbf{s},\mathbf{g}_{u},\mathbf{a}) \leq "
            r"(mD-l)R_{max} + l(n(R_{min} - R_{max})D + R_{min})$$"
        ),
        premises=(sp.Le(Q_u, (m * D - l) * Rmax + l * Rt),),
        conclusion=sp.Le(Q_u, (m * D - l) * Rmax + l * (n * (Rmin - Rmax) * D + Rmin)),
        justification="Definition 1 (Rt <= n((Rmin - Rmax)D + Rmin)), parenthesis as printed",
        domain=DOM_L + (RT_BOUND,),
    ),
    ProofStep(
        id="lem1-gu-sub-Rt-intended", claim_id=CLAIM, location=GOAL_U,
        printed=(
            r"(intended) $\Longrightarrow \bar{Q}_{M}^{*}(\mathbf{s},\mathbf{g}_{u},\mathbf{a}) \leq "
            r"(mD-l)R_{max} + l\,n((R_{min} - R_{max})D + R_{min})$"
        ),
        premises=(sp.Le(Q_u, (m * D - l) * Rmax + l * Rt),),
        conclusion=sp.Le(Q_u, (m * D - l) * Rmax + l * K_PEN),
        justification="Definition 1 with the parenthesis of Definition 1",
        domain=DOM_L + (RT_BOUND,),
    ),
    ProofStep(
        id="lem1-gu-expand", claim_id=CLAIM, location=GOAL_U,
        printed=(
            r"$$\Longrightarrow \bar{Q}_{M}^{*}(\mathbf{s},\mathbf{g}_{u},\mathbf{a}) \leq "
            r"(mD-l-lnD)R_{max} + ln(D+1)R_{min}$$"
        ),
        premises=(sp.Le(Q_u, (m * D - l) * Rmax + l * (n * (Rmin - Rmax) * D + Rmin)),),
        conclusion=sp.Le(Q_u, (m * D - l - l * n * D) * Rmax + l * n * (D + 1) * Rmin),
        justification="expanding the printed previous line",
        domain=DOM_L,
    ),
    ProofStep(
        id="lem1-gu-expand-intended", claim_id=CLAIM, location=GOAL_U,
        printed=(
            r"(intended) expanding $(mD-l)R_{max} + l\,n((R_{min} - R_{max})D + R_{min})$ to "
            r"$(mD-l-lnD)R_{max} + ln(D+1)R_{min}$"
        ),
        premises=(sp.Le(Q_u, (m * D - l) * Rmax + l * K_PEN),),
        conclusion=sp.Le(Q_u, (m * D - l - l * n * D) * Rmax + l * n * (D + 1) * Rmin),
        justification="expanding the intended previous line",
        domain=DOM_L,
    ),
    # ---- 'Next we show' chain --------------------------------------------------------------------
    ProofStep(
        id="lem1-target", claim_id=CLAIM, location=NEXT_WE_SHOW,
        printed=r"Next we show $mDR_{min} > (mD - l - lnD)R_{max} + ln(D+1)R_{min}$.",
        premises=(),
        conclusion=TARGET,
        justification="the target itself, checked on the domain",
        domain=DOM_L,
    ),
    ProofStep(
        id="lem1-A1", claim_id=CLAIM, location=NEXT_WE_SHOW,
        printed=r"$m \leq ln$ \text{since } $m \leq n$ \text{ and } $l \geq 1$",
        premises=(sp.Le(m, n), sp.Ge(l, 1)),
        conclusion=sp.Le(m, l * n),
        justification="m <= n and l >= 1",
        domain=DOM_L,
    ),
    ProofStep(
        id="lem1-A2", claim_id=CLAIM, location=NEXT_WE_SHOW,
        printed=r"$\Longrightarrow mD - lnD \leq 0$ \text{since } $D > 0$",
        premises=(sp.Le(m, l * n), sp.Gt(D, 0)),
        conclusion=sp.Le(m * D - l * n * D, 0),
        justification="previous line times D > 0",
        domain=DOM_L,
    ),
    ProofStep(
        id="lem1-A3", claim_id=CLAIM, location=NEXT_WE_SHOW,
        printed=r"$\Longrightarrow mD - lnD - l < 0$ \text{since } $-l < 0$",
        premises=(sp.Le(m * D - l * n * D, 0), sp.Lt(-l, 0)),
        conclusion=sp.Lt(m * D - l * n * D - l, 0),
        justification="previous line plus -l < 0",
        domain=DOM_L,
    ),
    ProofStep(
        id="lem1-A4", claim_id=CLAIM, location=NEXT_WE_SHOW,
        printed=r"$\Longrightarrow (mD - lnD - l)R_{max} \leq 0$ \text{since } $R_{max} \geq 0$",
        premises=(sp.Lt(m * D - l * n * D - l, 0), sp.Ge(Rmax, 0)),
        conclusion=sp.Le((m * D - l * n * D - l) * Rmax, 0),
        justification="previous line times Rmax >= 0",
        domain=DOM_L,
    ),
    ProofStep(
        id="lem1-B1", claim_id=CLAIM, location=NEXT_WE_SHOW,
        printed=r"$mD \leq lnD$",
        premises=(sp.Le(m * D - l * n * D, 0),),
        conclusion=sp.Le(m * D, l * n * D),
        justification="restates the second line of the first chain",
        domain=DOM_L,
    ),
    ProofStep(
        id="lem1-B2", claim_id=CLAIM, location=NEXT_WE_SHOW,
        printed=r"$\Longrightarrow mD < lnD + ln$ \text{since } $ln > 0$",
        premises=(sp.Le(m * D, l * n * D), sp.Gt(l * n, 0)),
        conclusion=sp.Lt(m * D, l * n * D + l * n),
        justification="previous line plus ln > 0",
        domain=DOM_L,
    ),
    ProofStep(
        id="lem1-B3", claim_id=CLAIM, location=NEXT_WE_SHOW,
        printed=r"$\Longrightarrow mDR_{min} > ln(D+1)R_{min}$ \text{since } $R_{min} < 0$",
        premises=(sp.Lt(m * D, l * n * D + l * n), sp.Lt(Rmin, 0)),
        conclusion=sp.Gt(m * D * Rmin, l * n * (D + 1) * Rmin),
        justification="previous line times Rmin < 0 (flips)",
        domain=DOM_L,
    ),
    ProofStep(
        id="lem1-B4", claim_id=CLAIM, location=NEXT_WE_SHOW,
        printed=r"$\Longrightarrow mDR_{min} > (mD - lnD - l)R_{max}$",
        premises=(sp.Gt(m * D * Rmin, l * n * (D + 1) * Rmin), sp.Le((m * D - l * n * D - l) * Rmax, 0)),
        conclusion=sp.Gt(m * D * Rmin, (m * D - l * n * D - l) * Rmax),
        justification="previous line and the end of the first chain, (mD - lnD - l)Rmax <= 0",
        domain=DOM_L,
    ),
    ProofStep(
        id="lem1-B4-intended", claim_id=CLAIM, location=NEXT_WE_SHOW,
        printed=r"(intended) $\Longrightarrow mDR_{min} > (mD - lnD - l)R_{max} + ln(D+1)R_{min}$",
        premises=(sp.Gt(m * D * Rmin, l * n * (D + 1) * Rmin), sp.Le((m * D - l * n * D - l) * Rmax, 0)),
        conclusion=TARGET,
        justification="adding the two chains: the 'Next we show' target",
        domain=DOM_L,
    ),
    ProofStep(
        id="lem1-gr-gt-gu", claim_id=CLAIM, location=NEXT_WE_SHOW,
        printed=(
            r"$\Longrightarrow \bar{Q}_M^*(\mathbf{s}, \mathbf{g}_r, \mathbf{a}) > \bar{Q}_M^*"
            r"(\mathbf{s}, \mathbf{g}_u, \mathbf{a})$"
        ),
        premises=(
            sp.Gt(m * D * Rmin, (m * D - l * n * D - l) * Rmax),
            sp.Ge(Q_r, m * D * Rmin),
            sp.Le(Q_u, (m * D - l - l * n * D) * Rmax + l * n * (D + 1) * Rmin),
        ),
        conclusion=sp.Gt(Q_r, Q_u),
        justification="the printed previous line and the g_r and g_u bounds",
        domain=DOM_L,
    ),
    ProofStep(
        id="lem1-gr-gt-gu-intended", claim_id=CLAIM, location=NEXT_WE_SHOW,
        printed=(
            r"(intended) target $\Longrightarrow \bar{Q}_M^*(\mathbf{s}, \mathbf{g}_r, \mathbf{a}) > "
            r"\bar{Q}_M^*(\mathbf{s}, \mathbf{g}_u, \mathbf{a})$"
        ),
        premises=(
            TARGET,
            sp.Ge(Q_r, m * D * Rmin),
            sp.Le(Q_u, (m * D - l - l * n * D) * Rmax + l * n * (D + 1) * Rmin),
        ),
        conclusion=sp.Gt(Q_r, Q_u),
        justification="the 'Next we show' target and the g_r and g_u bounds",
        domain=DOM_L,
    ),
    # ---- final maximisation ----------------------------------------------------------------------
    ProofStep(
        id="lem1-final", claim_id=CLAIM, location=MAXIMISATION,
        printed=(
            r"$$Q_M^*(\mathbf{s}, \mathbf{a}) = \max_{\mathbf{g} \in \mathcal{G}} "
            r"\bar{Q}_M^*(\mathbf{s}, \mathbf{g}, \mathbf{a}) = \max \{ "
            r"\max_{\mathbf{g} \in \mathcal{G}_r} \bar{Q}_M^*, "
            r"\max_{\mathbf{g} \in \mathcal{G} \backslash \mathcal{G}_r} \bar{Q}_M^* \} = "
            r"\max_{\mathbf{g} \in \mathcal{G}_r} \bar{Q}_M^*(\mathbf{s}, \mathbf{g}, \mathbf{a})$$"
        ),
        premises=(sp.Gt(M_r, M_u),),
        conclusion=sp.Eq(sp.Max(M_r, M_u), M_r),
        justification="M_r, M_u = maxima over G_r and G \\ G_r; every g_u is below every g_r (previous line)",
        domain=DOM_L,
    ),
)
