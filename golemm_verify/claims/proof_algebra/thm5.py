"""The proof of Theorem 5 (zero-shot inference over all joint goals) as a table of steps, in the paper's order.

Appendix A.1.2 of ``/work/shared/paper/golemm-paper.md``: the WVF of a task ``M_1`` plus the differences of
the terminal rewards of ``M_2`` and ``M_1`` gives ``Q^*_{M_2}`` after a maximisation over *all* joint goals.
The proof bounds the inferred value of a reachable joint goal ``g_r`` below by ``mRmin D`` (Theorem 4 and
Lemma 5, used as stated), that of an unreachable one ``g_u`` above (Lemma 6, used as stated, for the agents
outside ``J`` and in ``J``), shows in the 'Now we show' chain that the second bound is at most the first,
and concludes that the maximum is attained on ``G_r``.  Each row is one printed line (:class:`.ProofStep`);
a row with the suffix ``-intended`` is the evident intended reading of the printed line before it.
"""

from __future__ import annotations

import sympy as sp

from .step import ProofStep
from .symbols import (
    DOM_L,
    RT_BOUND,
    S1,
    S2,
    D,
    G,
    M_r,
    M_u,
    Q2_r,
    Q_j,
    Q_jp,
    Qt_r,
    Qt_u,
    Rhat1,
    Rhat2,
    Rmax,
    Rmin,
    Rt,
    l,
    m,
    n,
    q1,
    q2,
)

CLAIM = "thm-5"
GOAL_R = "Appendix A.1.2, proof of Theorem 5, joint goal g_r"
GOAL_U = "Appendix A.1.2, proof of Theorem 5, joint goal g_u"
NOW_WE_SHOW = "Appendix A.1.2, proof of Theorem 5, 'Now we show' chain"
MAXIMISATION = "Appendix A.1.2, proof of Theorem 5, final maximisation"

#: The bound (m - ln)DRmax + (ln(D + 1) - l)Rmin on the inferred value of g_u.
BOUND_GU = (m - l * n) * D * Rmax + (l * n * (D + 1) - l) * Rmin

#: The steps in the order the report prints them.
STEPS = (
    # ---- joint goal g_r --------------------------------------------------------------------------
    ProofStep(
        id="thm5-gr", claim_id=CLAIM, location=GOAL_R,
        printed=(
            r"$$\bar{Q}_{M_1}^*(\mathbf{s},\mathbf{g}_r,\mathbf{a}) + \sum_{i \in \tilde{I}} "
            r"(\hat{R}_{M_2}^i(\mathbf{g}_r^i) - \hat{R}_{M_1}^i(\mathbf{g}_r^i)) "
            r"\mathbbm{1}_{s^i \notin \mathcal{G}^i} = \bar{Q}_{M_2}^*(\mathbf{s},\mathbf{g}_r,"
            r"\mathbf{a}) \quad \text{ by Theorem 4} \Longrightarrow ... \geq mR_{min}D \quad "
            r"\text{ by Lemma 5}$$"
        ),
        premises=(sp.Eq(Qt_r, Q2_r), sp.Ge(Q2_r, m * Rmin * D)),
        conclusion=sp.Ge(Qt_r, m * Rmin * D),
        justification="Theorem 4 (equality); Lemma 5 (lower bound m Rmin D), used as stated",
        domain=DOM_L,
    ),
    # ---- joint goal g_u --------------------------------------------------------------------------
    ProofStep(
        id="thm5-jprime-caseA", claim_id=CLAIM, location=GOAL_U,
        printed=(
            r"$$\Rightarrow \tilde{Q}_{M_{2}}^{j',*}(\mathbf{s},\mathbf{g}_{u},\mathbf{a}) \leq "
            r"R_{max}(D-1) + R_{max} \text{ if } s^{j'} \notin \mathcal{G}^{j'} \text{ by Lemma 6}$$"
        ),
        premises=(sp.Eq(Q_jp, G + Rhat2), sp.Le(G, Rmax * (D - 1)), sp.Le(Rhat2, Rmax)),
        conclusion=sp.Le(Q_jp, Rmax * (D - 1) + Rmax),
        justification="Lemma 6 (upper bound Rmax(D - 1)), used as stated; Rhat_{M2} <= Rmax",
        domain=DOM_L,
    ),
    ProofStep(
        id="thm5-jprime-caseB", claim_id=CLAIM, location=GOAL_U,
        printed=(
            r"$$\tilde{Q}_{M_{2}}^{j',*}(\mathbf{s},\mathbf{g}_{u},\mathbf{a}) \leq R_{max} "
            r"\text{ otherwise}$$"
        ),
        premises=(sp.Eq(Q_jp, Rhat2), sp.Le(Rhat2, Rmax)),
        conclusion=sp.Le(Q_jp, Rmax),
        justification="Rhat_{M2} <= Rmax",
        domain=DOM_L,
    ),
    ProofStep(
        id="thm5-jprime-caseB-within", claim_id=CLAIM, location=GOAL_U,
        printed=r"(implicit in the sum over the two cases) $R_{max} \leq R_{max}(D-1) + R_{max}$",
        premises=(sp.Le(Q_jp, Rmax),),
        conclusion=sp.Le(Q_jp, Rmax * (D - 1) + Rmax),
        justification="the 'otherwise' case is within the first case's bound: Rmax(D - 1) >= 0",
        domain=DOM_L,
    ),
    ProofStep(
        id="thm5-jprime-sum", claim_id=CLAIM, location=GOAL_U,
        printed=(
            r"$$\Rightarrow \sum_{i \in \bar{I} \setminus J} \tilde{Q}_{M_{2}}^{j',*}(\mathbf{s},"
            r"\mathbf{g}_{u},\mathbf{a}) \leq (m-l)R_{max}D$$"
        ),
        premises=(sp.Le(q1, Rmax * (D - 1) + Rmax), sp.Le(S1, (m - l) * q1)),
        conclusion=sp.Le(S1, (m - l) * Rmax * D),
        justification="q1 = largest of the m - l terms",
        domain=DOM_L,
    ),
    ProofStep(
        id="thm5-j-caseA", claim_id=CLAIM, location=GOAL_U,
        printed=(
            r"$$\Longrightarrow \tilde{Q}_{M_2}^{j,*}(\mathbf{s},\mathbf{g}_u,\mathbf{a}) \leq "
            r"(R_{max})(D-1) + \tilde{R}_{min} + R_{max} - R_{min} \text{ if } s^j \not\in "
            r"\mathcal{G}^j$$"
        ),
        premises=(sp.Eq(Q_j, G + Rt + Rhat2 - Rhat1), sp.Le(G, Rmax * (D - 1)), sp.Le(Rhat2, Rmax), sp.Ge(Rhat1, Rmin)),
        conclusion=sp.Le(Q_j, Rmax * (D - 1) + Rt + Rmax - Rmin),
        justification="Lemma 6 (used as stated); Rhat_{M2} <= Rmax; Rhat_{M1} >= Rmin",
        domain=DOM_L + (RT_BOUND,),
    ),
    ProofStep(
        id="thm5-j-caseB", claim_id=CLAIM, location=GOAL_U,
        printed=(
            r"$$\tilde{Q}_{M_2}^{j,*}(\mathbf{s},\mathbf{g}_u,\mathbf{a}) \leq \tilde{R}_{min} + "
            r"R_{max} - R_{min} \text{ otherwise}$$"
        ),
        premises=(sp.Eq(Q_j, Rt + Rhat2 - Rhat1), sp.Le(Rhat2, Rmax), sp.Ge(Rhat1, Rmin)),
        conclusion=sp.Le(Q_j, Rt + Rmax - Rmin),
        justification="Rhat_{M2} <= Rmax; Rhat_{M1} >= Rmin",
        domain=DOM_L + (RT_BOUND,),
    ),
    ProofStep(
        id="thm5-j-caseB-within", claim_id=CLAIM, location=GOAL_U,
        printed=(
            r"(implicit in the sum over the two cases) $\tilde{R}_{min} + R_{max} - R_{min} \leq "
            r"R_{max}(D-1) + \tilde{R}_{min} + R_{max} - R_{min}$"
        ),
        premises=(sp.Le(Q_j, Rt + Rmax - Rmin),),
        conclusion=sp.Le(Q_j, Rmax * (D - 1) + Rt + Rmax - Rmin),
        justification="the 'otherwise' case is within the first case's bound",
        domain=DOM_L + (RT_BOUND,),
    ),
    ProofStep(
        id="thm5-j-sum", claim_id=CLAIM, location=GOAL_U,
        printed=(
            r"$$\Longrightarrow \sum_{i \in J} \tilde{Q}_{M_2}^{i,*}(\mathbf{s},\mathbf{g}_u,"
            r"\mathbf{a}) \leq l(R_{max}D - R_{min} + \tilde{R}_{min})$$"
        ),
        premises=(sp.Le(q2, Rmax * (D - 1) + Rt + Rmax - Rmin), sp.Le(S2, l * q2)),
        conclusion=sp.Le(S2, l * (Rmax * D - Rmin + Rt)),
        justification="q2 = largest of the l terms",
        domain=DOM_L + (RT_BOUND,),
    ),
    ProofStep(
        id="thm5-gu-split", claim_id=CLAIM, location=GOAL_U,
        printed=(
            r"$$\tilde{Q}_{M_2}^*(\mathbf{s}, \mathbf{g}_u, \mathbf{a}) = \sum_{i \in \tilde{I} "
            r"\backslash J} ... + \sum_{i \in J} ... \Longrightarrow \tilde{Q}_{M_2}^*(\mathbf{s}, "
            r"\mathbf{g}_u, \mathbf{a}) \leq (m - l) R_{max} D + l (R_{max} D R_{min} + "
            r"\tilde{R}_{min})$$"
        ),
        premises=(
            sp.Eq(Qt_u, S1 + S2),
            sp.Le(S1, (m - l) * Rmax * D),
            sp.Le(S2, l * (Rmax * D - Rmin + Rt)),
        ),
        conclusion=sp.Le(Qt_u, (m - l) * Rmax * D + l * (Rmax * D * Rmin + Rt)),
        justification="the two sums above (printed 'R_{max} D R_{min}')",
        domain=DOM_L + (RT_BOUND,),
    ),
    ProofStep(
        id="thm5-gu-split-intended", claim_id=CLAIM, location=GOAL_U,
        printed=(
            r"(intended) $\tilde{Q}_{M_2}^*(\mathbf{s}, \mathbf{g}_u, \mathbf{a}) \leq (m - l) "
            r"R_{max} D + l (R_{max} D - R_{min} + \tilde{R}_{min})$"
        ),
        premises=(
            sp.Eq(Qt_u, S1 + S2),
            sp.Le(S1, (m - l) * Rmax * D),
            sp.Le(S2, l * (Rmax * D - Rmin + Rt)),
        ),
        conclusion=sp.Le(Qt_u, (m - l) * Rmax * D + l * (Rmax * D - Rmin + Rt)),
        justification="the two sums above, with the minus sign of the J-sum bound",
        domain=DOM_L + (RT_BOUND,),
    ),
    ProofStep(
        id="thm5-gu-substitute", claim_id=CLAIM, location=GOAL_U,
        printed=(
            r"$$\Longrightarrow \tilde{Q}_{M_2}^*(\mathbf{s}, \mathbf{g}_u, \mathbf{a}) \leq (m - ln)"
            r" D R_{max} + (ln(D + 1) - l) R_{min}$$"
        ),
        premises=(sp.Le(Qt_u, (m - l) * Rmax * D + l * (Rmax * D * Rmin + Rt)),),
        conclusion=sp.Le(Qt_u, BOUND_GU),
        justification="Definition 1 substituted into the printed previous line",
        domain=DOM_L + (RT_BOUND,),
    ),
    ProofStep(
        id="thm5-gu-substitute-intended", claim_id=CLAIM, location=GOAL_U,
        printed=(
            r"(intended) $(m-l)R_{max}D + l(R_{max}D - R_{min} + \tilde{R}_{min}) \leq (m - ln)DR_{max}"
            r" + (ln(D+1) - l)R_{min}$"
        ),
        premises=(sp.Le(Qt_u, (m - l) * Rmax * D + l * (Rmax * D - Rmin + Rt)),),
        conclusion=sp.Le(Qt_u, BOUND_GU),
        justification="Definition 1 substituted into the intended previous line",
        domain=DOM_L + (RT_BOUND,),
    ),
    # ---- 'Now we show' chain ---------------------------------------------------------------------
    ProofStep(
        id="thm5-target", claim_id=CLAIM, location=NOW_WE_SHOW,
        printed=r"Now we show that $(m-ln)DR_{max}+(ln(D+1)-l)R_{min}\leq mDR_{min}$",
        premises=(),
        conclusion=sp.Le(BOUND_GU, m * D * Rmin),
        justification="the target itself, checked on the domain",
        domain=DOM_L,
    ),
    ProofStep(
        id="thm5-target-implies", claim_id=CLAIM, location=NOW_WE_SHOW,
        printed=(
            r"... $\leq mDR_{min}$ which implies $\tilde{\bar{Q}}_{M_2}^*(\mathbf{s},\mathbf{g}_u,"
            r"\mathbf{a})<\tilde{\bar{Q}}_{M_2}^*(\mathbf{s},\mathbf{g}_r,\mathbf{a}).$"
        ),
        premises=(sp.Le(BOUND_GU, m * D * Rmin), sp.Le(Qt_u, BOUND_GU), sp.Ge(Qt_r, m * Rmin * D)),
        conclusion=sp.Lt(Qt_u, Qt_r),
        justification="the (non-strict) target with the g_u bound and the g_r bound (Lemma 5)",
        domain=DOM_L,
    ),
    ProofStep(
        id="thm5-m-ln", claim_id=CLAIM, location=NOW_WE_SHOW,
        printed=r"$$m-ln \leq 0 \qquad \text{since } m \leq n \text{ and } l \geq 1$$",
        premises=(sp.Le(m, n), sp.Ge(l, 1)),
        conclusion=sp.Le(m - l * n, 0),
        justification="m <= n <= ln",
        domain=DOM_L,
    ),
    ProofStep(
        id="thm5-m-ln-Rmax", claim_id=CLAIM, location=NOW_WE_SHOW,
        printed=r"$$\Longrightarrow (m-ln)DR_{max} \leq 0$$",
        premises=(sp.Le(m - l * n, 0),),
        conclusion=sp.Le((m - l * n) * D * Rmax, 0),
        justification="previous line times D*Rmax >= 0",
        domain=DOM_L,
    ),
    ProofStep(
        id="thm5-lnD", claim_id=CLAIM, location=NOW_WE_SHOW,
        printed=r"$ln \geq m \Rightarrow lnD \geq mD$",
        premises=(sp.Ge(l * n, m),),
        conclusion=sp.Ge(l * n * D, m * D),
        justification="times D > 0",
        domain=DOM_L,
    ),
    ProofStep(
        id="thm5-lnD-plus", claim_id=CLAIM, location=NOW_WE_SHOW,
        printed=r"$\Rightarrow lnD + ln - l \geq mD$",
        premises=(sp.Ge(l * n * D, m * D),),
        conclusion=sp.Ge(l * n * D + l * n - l, m * D),
        justification="no justification printed (ln - l >= 0)",
        domain=DOM_L,
    ),
    ProofStep(
        id="thm5-strict", claim_id=CLAIM, location=NOW_WE_SHOW,
        printed=r"$\Rightarrow R_{min}(lnD + ln - l - mD) < 0$ \text{since } $ln \geq l$",
        premises=(sp.Ge(l * n * D + l * n - l, m * D), sp.Ge(l * n, l), sp.Lt(Rmin, 0)),
        conclusion=sp.Lt(Rmin * (l * n * D + l * n - l - m * D), 0),
        justification="previous line; ln >= l; Rmin < 0",
        domain=DOM_L,
    ),
    ProofStep(
        id="thm5-strict-intended", claim_id=CLAIM, location=NOW_WE_SHOW,
        printed=r"(intended) $\Rightarrow R_{min}(lnD + ln - l - mD) \leq 0$",
        premises=(sp.Ge(l * n * D + l * n - l, m * D), sp.Ge(l * n, l), sp.Lt(Rmin, 0)),
        conclusion=sp.Le(Rmin * (l * n * D + l * n - l - m * D), 0),
        justification="previous line times Rmin < 0, non-strict",
        domain=DOM_L,
    ),
    ProofStep(
        id="thm5-strict-2", claim_id=CLAIM, location=NOW_WE_SHOW,
        printed=r"$\Rightarrow (ln(D+1) - l)R_{min} < mDR_{min}$",
        premises=(sp.Lt(Rmin * (l * n * D + l * n - l - m * D), 0),),
        conclusion=sp.Lt((l * n * (D + 1) - l) * Rmin, m * D * Rmin),
        justification="rearranging the printed previous line",
        domain=DOM_L,
    ),
    ProofStep(
        id="thm5-strict-2-from-valid", claim_id=CLAIM, location=NOW_WE_SHOW,
        printed=(
            r"$lnD + ln - l \geq mD \Rightarrow (ln(D+1) - l)R_{min} < mDR_{min}$ (the strict line "
            r"checked from the last valid line)"
        ),
        premises=(sp.Ge(l * n * D + l * n - l, m * D),),
        conclusion=sp.Lt((l * n * (D + 1) - l) * Rmin, m * D * Rmin),
        justification="whether the strict conclusion holds at all on the domain",
        domain=DOM_L,
    ),
    ProofStep(
        id="thm5-strict-2-intended", claim_id=CLAIM, location=NOW_WE_SHOW,
        printed=r"(intended) $\Rightarrow (ln(D+1) - l)R_{min} \leq mDR_{min}$",
        premises=(sp.Le(Rmin * (l * n * D + l * n - l - m * D), 0),),
        conclusion=sp.Le((l * n * (D + 1) - l) * Rmin, m * D * Rmin),
        justification="rearranging the intended previous line",
        domain=DOM_L,
    ),
    ProofStep(
        id="thm5-strict-3", claim_id=CLAIM, location=NOW_WE_SHOW,
        printed=(
            r"$\Rightarrow (m-ln)DR_{max} + (ln(D+1) - l)R_{min} < mDR_{min}$ \text{since } "
            r"$(m-ln)DR_{max} \leq 0$"
        ),
        premises=(sp.Lt((l * n * (D + 1) - l) * Rmin, m * D * Rmin), sp.Le((m - l * n) * D * Rmax, 0)),
        conclusion=sp.Lt(BOUND_GU, m * D * Rmin),
        justification="printed previous line plus (m - ln)DRmax <= 0",
        domain=DOM_L,
    ),
    ProofStep(
        id="thm5-strict-3-intended", claim_id=CLAIM, location=NOW_WE_SHOW,
        printed=r"(intended) $\Rightarrow (m-ln)DR_{max} + (ln(D+1) - l)R_{min} \leq mDR_{min}$",
        premises=(sp.Le((l * n * (D + 1) - l) * Rmin, m * D * Rmin), sp.Le((m - l * n) * D * Rmax, 0)),
        conclusion=sp.Le(BOUND_GU, m * D * Rmin),
        justification="intended previous line plus (m - ln)DRmax <= 0",
        domain=DOM_L,
    ),
    ProofStep(
        id="thm5-gu-lt-gr", claim_id=CLAIM, location=NOW_WE_SHOW,
        printed=(
            r"$\Rightarrow \tilde{Q}_{M_2}^*(\mathbf{s}, \mathbf{g}_u, \mathbf{a}) < "
            r"\tilde{Q}_{M_2}^*(\mathbf{s}, \mathbf{g}_r, \mathbf{a})$"
        ),
        premises=(sp.Lt(BOUND_GU, m * D * Rmin), sp.Le(Qt_u, BOUND_GU), sp.Ge(Qt_r, m * Rmin * D)),
        conclusion=sp.Lt(Qt_u, Qt_r),
        justification="printed previous line with the g_u bound and the g_r bound",
        domain=DOM_L,
    ),
    ProofStep(
        id="thm5-gu-lt-gr-intended", claim_id=CLAIM, location=NOW_WE_SHOW,
        printed=(
            r"(intended) $\Rightarrow \tilde{Q}_{M_2}^*(\mathbf{s}, \mathbf{g}_u, \mathbf{a}) \leq "
            r"\tilde{Q}_{M_2}^*(\mathbf{s}, \mathbf{g}_r, \mathbf{a})$"
        ),
        premises=(sp.Le(BOUND_GU, m * D * Rmin), sp.Le(Qt_u, BOUND_GU), sp.Ge(Qt_r, m * Rmin * D)),
        conclusion=sp.Le(Qt_u, Qt_r),
        justification="the non-strict chain gives only <=, which the maximisation needs",
        domain=DOM_L,
    ),
    # ---- final maximisation ----------------------------------------------------------------------
    ProofStep(
        id="thm5-final", claim_id=CLAIM, location=MAXIMISATION,
        printed=(
            r"$$\max_{\mathbf{g}\in\mathcal{G}} \{ \tilde{\bar{Q}}_{M_2}^*(\mathbf{s},\mathbf{g},"
            r"\mathbf{a}) \} = \max_{\mathbf{g}\in\mathcal{G}_r} \{ \tilde{\bar{Q}}_{M_2}^*(\mathbf{s},"
            r"\mathbf{g},\mathbf{a}) \} = ...$$"
        ),
        premises=(sp.Le(M_u, M_r),),
        conclusion=sp.Eq(sp.Max(M_r, M_u), M_r),
        justification="M_r, M_u = maxima over G_r and G \\ G_r; only the non-strict Q~(g_u) <= Q~(g_r) is used",
        domain=DOM_L,
    ),
)
