"""The proof of Theorem 2 (the optimal WVF has mastery) as a table of steps, in the paper's order.

Appendix A.1.1 of ``/work/shared/paper/golemm-paper.md``.  The proof is by contradiction: it assumes that
the optimal joint policy reaches fewer goals than a goal-maximising one (``P^* < P^g``) and shows
``Vbar^*(s, g) < Vbar^{pi^g}(s, g)``.  Part (i) bounds the return and terminal-reward differences over the
non-terminated agents ``I~`` above by ``m(Rmax - Rmin)D``; part (ii) bounds ``(P^* - P^g) Rt`` below by
``n((Rmax - Rmin)D - Rmin)`` (Definition 1's penalty) and shows the first bound is smaller; the concluding
chain rearranges the two into the contradiction.  Each row is one printed line (:class:`.ProofStep`); a row
with the suffix ``-intended`` is the evident intended reading of the printed line before it, and
``thm2-combine-if-T-le-D`` is a what-if (not printed) that tests whether the off-by-one of part (i) matters.
"""

from __future__ import annotations

import sympy as sp

from .step import ProofStep
from .symbols import (
    DOM_T2,
    INTENDED_T,
    K_PEN,
    PD_BOUND,
    RT_BOUND,
    TRAJECTORY_SUM,
    D,
    Gg,
    Gstar,
    Pd,
    Pg,
    Pstar,
    Rhat,
    Rmax,
    Rmin,
    Rt,
    SumConst,
    SumdG,
    SumdP_minus,
    SumdP_plus,
    SumRdP,
    SumRdP_minus,
    SumRdP_plus,
    T,
    Ug,
    Ustar,
    Vbar_g,
    Vbar_star,
    Vg,
    Vstar,
    Wminus,
    Wplus,
    dG_max,
    dP,
    dP_max,
    dP_min,
    k,
    m,
    n,
)

CLAIM = "thm-2"
PART_I = "Appendix A.1.1, proof of Theorem 2, part (i)"
PART_II = "Appendix A.1.1, proof of Theorem 2, part (ii)"
CONCLUSION = "Appendix A.1.1, proof of Theorem 2, concluding chain"

#: The steps in the order the report prints them.
STEPS = (
    # ---- part (i) --------------------------------------------------------------------------------
    ProofStep(
        id="thm2-i-Gstar-upper", claim_id=CLAIM, location=PART_I,
        printed=(
            r"D corresponds to the maximum length of a trajectory under an optimal joint policy, "
            r"thus $T^i \leq D$. Since $R_{min} \leq \bar{R}^i(\mathbf{s},\mathbf{g},\mathbf{a},"
            r"\mathbf{s}') \leq R_{max}$, we have $G^{\star,i}_{T^i-1} \leq R_{max}(D-1)$"
        ),
        premises=(sp.Le(T, D), sp.Ge(T, 0), sp.Le(Gstar, Rmax * T)),
        conclusion=sp.Le(Gstar, Rmax * (D - 1)),
        justification="T^i <= D; " + TRAJECTORY_SUM + ", so G^{*,i} <= Rmax*T^i",
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-i-Gstar-upper-intended", claim_id=CLAIM, location=PART_I,
        printed=r"(intended) $T^i + 1 \leq D \Rightarrow G^{\star,i}_{T^i-1} \leq R_{max}(D-1)$",
        premises=(sp.Le(T + 1, D), sp.Ge(T, 0), sp.Le(Gstar, Rmax * T)),
        conclusion=sp.Le(Gstar, Rmax * (D - 1)),
        justification=INTENDED_T,
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-i-Gg-lower", claim_id=CLAIM, location=PART_I,
        printed=r"thus $T^i \leq D$ ... and $-G^{g,i}_{T^i-1} \leq -R_{min}(D-1)$",
        premises=(sp.Le(T, D), sp.Ge(T, 0), sp.Ge(Gg, Rmin * T)),
        conclusion=sp.Le(-Gg, -Rmin * (D - 1)),
        justification="T^i <= D; " + TRAJECTORY_SUM + ", so G^{g,i} >= Rmin*T^i",
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-i-Gg-lower-intended", claim_id=CLAIM, location=PART_I,
        printed=r"(intended) $T^i + 1 \leq D \Rightarrow -G^{g,i}_{T^i-1} \leq -R_{min}(D-1)$",
        premises=(sp.Le(T + 1, D), sp.Ge(T, 0), sp.Ge(Gg, Rmin * T)),
        conclusion=sp.Le(-Gg, -Rmin * (D - 1)),
        justification=INTENDED_T,
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-i-Gdiff", claim_id=CLAIM, location=PART_I,
        printed=r"$$G_{T^{i}-1}^{\star,i} - G_{T^{i}-1}^{g,i} \le (R_{max} - R_{min})(D-1)$$",
        premises=(sp.Le(Gstar, Rmax * (D - 1)), sp.Le(-Gg, -Rmin * (D - 1))),
        conclusion=sp.Le(Gstar - Gg, (Rmax - Rmin) * (D - 1)),
        justification="'Therefore': sum of the two previous bounds",
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-i-Gsum", claim_id=CLAIM, location=PART_I,
        printed=(
            r"$$\Longrightarrow \sum_{i \in \tilde{I}} (G_{T^{i}-1}^{\star,i} - G_{T^{i}-1}^{g,i}) "
            r"\le \sum_{i \in \tilde{I}} (R_{max} - R_{min})(D-1)$$"
        ),
        premises=(
            sp.Le(dG_max, (Rmax - Rmin) * (D - 1)),
            sp.Le(SumdG, m * dG_max),
            sp.Eq(SumConst, m * (Rmax - Rmin) * (D - 1)),
        ),
        conclusion=sp.Le(SumdG, SumConst),
        justification=(
            "previous line for the agent with the largest difference dG_max; a sum of m = |I~| "
            "terms is at most m*dG_max; SumConst = sum over I~ of the constant (Rmax-Rmin)(D-1)"
        ),
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-i-Gsum-m", claim_id=CLAIM, location=PART_I,
        printed=(
            r"$$\Longrightarrow \sum_{i \in \tilde{I}} (G_{T^{i}-1}^{\star,i} - G_{T^{i}-1}^{g,i}) "
            r"\le \sum_{i \in \tilde{I}} (R_{max} - R_{min})(D-1) \le m(R_{max} - R_{min})(D-1)$$"
        ),
        premises=(sp.Le(SumdG, SumConst), sp.Eq(SumConst, m * (Rmax - Rmin) * (D - 1))),
        conclusion=sp.And(sp.Le(SumdG, SumConst), sp.Le(SumConst, m * (Rmax - Rmin) * (D - 1))),
        justification="previous line; the sum of a constant over m = |I~| agents is m times it",
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-i-Rhat-plus", claim_id=CLAIM, location=PART_I,
        printed=(
            r"$$\hat{R}_{M}^{i}(g^{i})(P^{i,*} - P^{i,\mathbf{g}}) \leq R_{max}(P^{i,*} - "
            r"P^{i,\mathbf{g}}) \forall i \in \tilde{I}^{+}$$"
        ),
        premises=(sp.Ge(dP, 0), sp.Le(Rhat, Rmax), sp.Ge(Rhat, Rmin)),
        conclusion=sp.Le(Rhat * dP, Rmax * dP),
        justification="i in I~^+ means P^{i,*} - P^{i,g} >= 0; the terminal reward lies in [Rmin, Rmax]",
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-i-Rhat-plus-sum", claim_id=CLAIM, location=PART_I,
        printed=(
            r"$$\Longrightarrow \sum_{i \in \tilde{I}^{+}} \hat{R}_{M}^{i}(g^{i})(P^{i,*} - "
            r"P^{i,\mathbf{g}}) \leq R_{max} \sum_{i \in \tilde{I}^{+}} (P^{i,*} - P^{i,\mathbf{g}})$$"
        ),
        premises=(sp.Le(Wplus, 0), sp.Eq(SumRdP_plus, Wplus + Rmax * SumdP_plus)),
        conclusion=sp.Le(SumRdP_plus, Rmax * SumdP_plus),
        justification=(
            "Wplus = sum over I~^+ of (Rhat*dP - Rmax*dP) <= 0, a sum of terms that are <= 0 by the "
            "previous line; linearity of the sum"
        ),
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-i-Rhat-minus", claim_id=CLAIM, location=PART_I,
        printed=(
            r"$$\hat{R}_{M}^{i}(g^{i})(P^{i,*} - P^{i,\mathbf{g}}) \leq R_{min}(P^{i,*} - "
            r"P^{i,\mathbf{g}}) \,\forall i \in \tilde{I}^{-}$$"
        ),
        premises=(sp.Lt(dP, 0), sp.Ge(Rhat, Rmin), sp.Le(Rhat, Rmax)),
        conclusion=sp.Le(Rhat * dP, Rmin * dP),
        justification="i in I~^- means P^{i,*} - P^{i,g} < 0; the terminal reward lies in [Rmin, Rmax]",
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-i-Rhat-minus-sum", claim_id=CLAIM, location=PART_I,
        printed=(
            r"$$\Longrightarrow \sum_{i \in \tilde{I}^{-}} \hat{R}_{M}^{i}(g^{i})(P^{i,*} - "
            r"P^{i,\mathbf{g}}) \leq R_{min} \sum_{i \in \tilde{I}^{-}} (P^{i,*} - P^{i,\mathbf{g}})$$"
        ),
        premises=(sp.Le(Wminus, 0), sp.Eq(SumRdP_minus, Wminus + Rmin * SumdP_minus)),
        conclusion=sp.Le(SumRdP_minus, Rmin * SumdP_minus),
        justification="Wminus = sum over I~^- of (Rhat*dP - Rmin*dP) <= 0 by the previous line; linearity",
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-i-Rhat-split", claim_id=CLAIM, location=PART_I,
        printed=(
            r"Therefore, $\sum_{i \in \tilde{I}} \hat{R}_M^i(g^i)(P^{i,*} - P^{i,\mathbf{g}}) \leq "
            r"R_{max} \sum_{i \in \tilde{I}^+} (P^{i,*} - P^{i,\mathbf{g}}) + R_{min} \sum_{i \in "
            r"\tilde{I}^-} (P^{i,*} - P^{i,\mathbf{g}}).$"
        ),
        premises=(
            sp.Eq(SumRdP, SumRdP_plus + SumRdP_minus),
            sp.Le(SumRdP_plus, Rmax * SumdP_plus),
            sp.Le(SumRdP_minus, Rmin * SumdP_minus),
        ),
        conclusion=sp.Le(SumRdP, Rmax * SumdP_plus + Rmin * SumdP_minus),
        justification="I~ is the disjoint union of I~^+ and I~^-; the two previous sums",
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-i-Pplus-count", claim_id=CLAIM, location=PART_I,
        printed=(
            r"$$P^{i,*} - P^{i,\mathbf{g}} \leq 1 \, \forall i \in \tilde{I}^+ \Longrightarrow "
            r"\sum_{i \in \tilde{I}^+} (P^{i,*} - P^{i,\mathbf{g}}) \leq m$$"
        ),
        premises=(sp.Ge(k, 0), sp.Le(k, m), sp.Le(dP_max, 1), sp.Le(SumdP_plus, k * dP_max)),
        conclusion=sp.Le(SumdP_plus, m),
        justification="k = |I~^+| <= |I~| = m; every term is at most its maximum dP_max <= 1",
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-i-Pplus-Rmax", claim_id=CLAIM, location=PART_I,
        printed=(
            r"$$\Longrightarrow R_{max} \sum_{i \in \tilde{I}^+} (P^{i,*} - P^{i,\mathbf{g}}) "
            r"\leq m R_{max}$$"
        ),
        premises=(sp.Le(SumdP_plus, m),),
        conclusion=sp.Le(Rmax * SumdP_plus, m * Rmax),
        justification="previous line times Rmax >= 0",
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-i-Pminus-count", claim_id=CLAIM, location=PART_I,
        printed=(
            r"$$P^{i,*} - P^{i,\mathbf{g}} \ge -1 \,\forall i \in \tilde{I}^{-} \Longrightarrow "
            r"\sum_{i \in \tilde{I}^{-}} (P^{i,*} - P^{i,\mathbf{g}}) \ge -m$$"
        ),
        premises=(sp.Ge(k, 0), sp.Le(k, m), sp.Ge(dP_min, -1), sp.Ge(SumdP_minus, k * dP_min)),
        conclusion=sp.Ge(SumdP_minus, -m),
        justification="k = |I~^-| <= m; every term is at least its minimum dP_min >= -1",
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-i-Pminus-Rmin", claim_id=CLAIM, location=PART_I,
        printed=(
            r"$$\Longrightarrow R_{min} \sum_{i \in \tilde{I}^{-}} (P^{i,*} - P^{i,\mathbf{g}}) "
            r"\le mR_{min}$$"
        ),
        premises=(sp.Ge(SumdP_minus, -m), sp.Le(SumdP_minus, 0)),
        conclusion=sp.Le(Rmin * SumdP_minus, m * Rmin),
        justification="previous line times Rmin (the terms over I~^- are negative, so the sum is <= 0)",
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-i-Pminus-Rmin-intended", claim_id=CLAIM, location=PART_I,
        printed=(
            r"(intended) $\Longrightarrow R_{min} \sum_{i \in \tilde{I}^{-}} (P^{i,*} - "
            r"P^{i,\mathbf{g}}) \le -mR_{min}$"
        ),
        premises=(sp.Ge(SumdP_minus, -m), sp.Le(SumdP_minus, 0)),
        conclusion=sp.Le(Rmin * SumdP_minus, -m * Rmin),
        justification="multiplying 'sum >= -m' by Rmin < 0 flips it: Rmin*sum <= -m*Rmin",
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-i-Rhat-bound", claim_id=CLAIM, location=PART_I,
        printed=(
            r"Thus, $\sum_{i\in \tilde{I}}\hat{R}_M^i(P^{i,*}-P^{i,\mathbf{g}})\leq "
            r"m(R_{max}-R_{min})$"
        ),
        premises=(
            sp.Le(SumRdP, Rmax * SumdP_plus + Rmin * SumdP_minus),
            sp.Le(Rmax * SumdP_plus, m * Rmax),
            sp.Le(Rmin * SumdP_minus, m * Rmin),
        ),
        conclusion=sp.Le(SumRdP, m * (Rmax - Rmin)),
        justification="the split bound and the two bounds as printed (including the sign-wrong one)",
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-i-Rhat-bound-intended", claim_id=CLAIM, location=PART_I,
        printed=(
            r"(intended) Thus, $\sum_{i\in \tilde{I}}\hat{R}_M^i(g^i)(P^{i,*}-P^{i,\mathbf{g}})\leq "
            r"m(R_{max}-R_{min})$ from $R_{min}\sum_{\tilde I^-} \le -mR_{min}$"
        ),
        premises=(
            sp.Le(SumRdP, Rmax * SumdP_plus + Rmin * SumdP_minus),
            sp.Le(Rmax * SumdP_plus, m * Rmax),
            sp.Le(Rmin * SumdP_minus, -m * Rmin),
        ),
        conclusion=sp.Le(SumRdP, m * (Rmax - Rmin)),
        justification="the split bound with the corrected sign of the I~^- bound",
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-i-total", claim_id=CLAIM, location=PART_I,
        printed=(
            r"From this and before, we get $$\sum_{i \in \tilde{I}} (G_{T^{i}-1}^{\star,i} - "
            r"G_{T^{i}-1}^{g,i}) + \sum_{i \in \tilde{I}} \hat{R}_{M}^{i}(g^{i})(P^{i,*} - "
            r"P^{i,\mathbf{g}}) \le m(R_{max} - R_{min})D$$"
        ),
        premises=(sp.Le(SumdG, m * (Rmax - Rmin) * (D - 1)), sp.Le(SumRdP, m * (Rmax - Rmin))),
        conclusion=sp.Le(SumdG + SumRdP, m * (Rmax - Rmin) * D),
        justification="sum of the G-difference bound and the terminal-reward bound",
        domain=DOM_T2,
    ),
    # ---- part (ii) -------------------------------------------------------------------------------
    ProofStep(
        id="thm2-ii-Pdiff", claim_id=CLAIM, location=PART_II,
        printed=(
            r"Thus, $P^* \in \mathbb{N}$ and $P^{\mathbf{g}} \in \mathbb{N}$. Since by assumption "
            r"$P^* < P^{\mathbf{g}}$ we have $P^* - P^{\mathbf{g}} \leq -1$."
        ),
        premises=(sp.Ge(Pstar, 0), sp.Ge(Pg, 0), sp.Lt(Pstar, Pg)),
        conclusion=sp.Le(Pstar - Pg, -1),
        justification="P^*, P^g are natural numbers (integer symbols) and P^* < P^g",
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-ii-Rt-times-Pdiff", claim_id=CLAIM, location=PART_II,
        printed=(
            r"$$\tilde{R}_{min} \le n((R_{min} - R_{max})D + R_{min}) \implies n((R_{min} - "
            r"R_{max})D + R_{min})(P^* - P^{\mathbf{g}}) \le \tilde{R}_{min}(P^* - P^{\mathbf{g}})$$"
        ),
        premises=(RT_BOUND, PD_BOUND),
        conclusion=sp.Le(K_PEN * Pd, Rt * Pd),
        justification="Definition 1, multiplied by P^* - P^g <= -1 < 0 (flips)",
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-ii-RminRmax-neg", claim_id=CLAIM, location=PART_II,
        printed=r"$$R_{min} - R_{max} < 0$$",
        premises=(),
        conclusion=sp.Lt(Rmin - Rmax, 0),
        justification="Rmin < 0 <= Rmax",
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-ii-nRD-neg", claim_id=CLAIM, location=PART_II,
        printed=r"$$\implies n(R_{min} - R_{max})D < 0$$",
        premises=(sp.Lt(Rmin - Rmax, 0),),
        conclusion=sp.Lt(n * (Rmin - Rmax) * D, 0),
        justification="previous line times nD > 0",
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-ii-K-neg", claim_id=CLAIM, location=PART_II,
        printed=r"$$\implies n((R_{min} - R_{max})D + R_{min}) < n(R_{min} - R_{max})D < 0$$",
        premises=(sp.Lt(n * (Rmin - Rmax) * D, 0),),
        conclusion=sp.And(sp.Lt(K_PEN, n * (Rmin - Rmax) * D), sp.Lt(n * (Rmin - Rmax) * D, 0)),
        justification="previous line; n*Rmin < 0",
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-ii-negK", claim_id=CLAIM, location=PART_II,
        printed=(
            r"Since $$n((R_{min} - R_{max})D + R_{min}) < 0$$ and $P^* - P^{\mathbf{g}} \le -1$, "
            r"$$-n((R_{min} - R_{max})D + R_{min}) \le n((R_{min} - R_{max})D + R_{min})(P^* - "
            r"P^{\mathbf{g}})$$"
        ),
        premises=(sp.Lt(K_PEN, 0), PD_BOUND),
        conclusion=sp.Le(-K_PEN, K_PEN * Pd),
        justification="a negative number times something <= -1 is at least its absolute value",
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-ii-negK-rewrite", claim_id=CLAIM, location=PART_II,
        printed=(
            r"$$\implies n((R_{max} - R_{min})D - R_{min}) \le n((R_{min} - R_{max})D + "
            r"R_{min})(P^* - P^{\mathbf{g}})$$"
        ),
        premises=(sp.Le(-K_PEN, K_PEN * Pd),),
        conclusion=sp.Le(n * ((Rmax - Rmin) * D - Rmin), K_PEN * Pd),
        justification="rewriting -n((Rmin-Rmax)D+Rmin)",
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-ii-lower", claim_id=CLAIM, location=PART_II,
        printed=r"Thus, $n((R_{max} - R_{min})D - R_{min}) \le \tilde{R}_{min}(P^* - P^{\mathbf{g}})$.",
        premises=(sp.Le(n * ((Rmax - Rmin) * D - Rmin), K_PEN * Pd), sp.Le(K_PEN * Pd, Rt * Pd)),
        conclusion=sp.Le(n * ((Rmax - Rmin) * D - Rmin), Rt * Pd),
        justification="transitivity with the first line of part (ii)",
        domain=DOM_T2 + (RT_BOUND, PD_BOUND),
    ),
    ProofStep(
        id="thm2-ii-target", claim_id=CLAIM, location=PART_II,
        printed=r"Next we show that $m(R_{max} - R_{min})D < n((R_{max} - R_{min})D - R_{min})$.",
        premises=(),
        conclusion=sp.Lt(m * (Rmax - Rmin) * D, n * ((Rmax - Rmin) * D - Rmin)),
        justification="the target itself, checked on the domain",
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-ii-mn", claim_id=CLAIM, location=PART_II,
        printed=(
            r"$$m(R_{max} - R_{min})D \le n(R_{max} - R_{min})D \qquad \text{since } m \le n "
            r"\text{ and } (R_{max} - R_{min})D \ge 0$$"
        ),
        premises=(sp.Le(m, n), sp.Ge((Rmax - Rmin) * D, 0)),
        conclusion=sp.Le(m * (Rmax - Rmin) * D, n * (Rmax - Rmin) * D),
        justification="m <= n and (Rmax - Rmin)D >= 0",
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-ii-mn-strict", claim_id=CLAIM, location=PART_II,
        printed=(
            r"$$\implies m(R_{max} - R_{min})D + nR_{min} < n(R_{max} - R_{min})D \qquad "
            r"\text{since } nR_{min} < 0$$"
        ),
        premises=(sp.Le(m * (Rmax - Rmin) * D, n * (Rmax - Rmin) * D), sp.Lt(n * Rmin, 0)),
        conclusion=sp.Lt(m * (Rmax - Rmin) * D + n * Rmin, n * (Rmax - Rmin) * D),
        justification="previous line; n*Rmin < 0",
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-ii-mn-rewrite", claim_id=CLAIM, location=PART_II,
        printed=r"$$\implies m(R_{max} - R_{min})D < n((R_{max} - R_{min})D - R_{min})$$",
        premises=(sp.Lt(m * (Rmax - Rmin) * D + n * Rmin, n * (Rmax - Rmin) * D),),
        conclusion=sp.Lt(m * (Rmax - Rmin) * D, n * ((Rmax - Rmin) * D - Rmin)),
        justification="moving n*Rmin to the right",
        domain=DOM_T2,
    ),
    # ---- concluding chain ------------------------------------------------------------------------
    ProofStep(
        id="thm2-combine", claim_id=CLAIM, location=CONCLUSION,
        printed=(
            r"Thus, $$\sum\limits_{i \in \tilde{I}} (G^{\star,i}_{T^i-1} - G^{g,i}_{T^i-1}) + "
            r"\sum\limits_{i \in \tilde{I}} \hat{R}^i_M(g^i) (P^{i,*} - P^{i,\mathbf{g}}) < (P^* - "
            r"P^{\mathbf{g}}) \tilde{R}_{min}.$$"
        ),
        premises=(
            sp.Le(SumdG + SumRdP, m * (Rmax - Rmin) * D),
            sp.Lt(m * (Rmax - Rmin) * D, n * ((Rmax - Rmin) * D - Rmin)),
            sp.Le(n * ((Rmax - Rmin) * D - Rmin), Rt * Pd),
        ),
        conclusion=sp.Lt(SumdG + SumRdP, Pd * Rt),
        justification=(
            "(i) upper bound, the 'Next we show' inequality, (ii) lower bound; this is the "
            "inequality 'We first show'"
        ),
        domain=DOM_T2 + (RT_BOUND, PD_BOUND),
    ),
    ProofStep(
        id="thm2-combine-if-T-le-D", claim_id=CLAIM, location=CONCLUSION,
        printed=(
            r"(what-if, not printed) the combination with the per-agent bound "
            r"$G^{\star,i} - G^{g,i} \le (R_{max} - R_{min})D$ that $T^i \leq D$ actually gives"
        ),
        premises=(
            sp.Le(SumdG, m * (Rmax - Rmin) * D),
            sp.Le(SumRdP, m * (Rmax - Rmin)),
            sp.Le(n * ((Rmax - Rmin) * D - Rmin), Rt * Pd),
        ),
        conclusion=sp.Lt(SumdG + SumRdP, Pd * Rt),
        justification=(
            "tests whether the off-by-one of part (i) is harmless: with only T^i <= D the upper "
            "bound is m(Rmax-Rmin)(D+1), and Definition 1's penalty may be too weak"
        ),
        domain=DOM_T2 + (RT_BOUND, PD_BOUND),
    ),
    ProofStep(
        id="thm2-rearrange", claim_id=CLAIM, location=CONCLUSION,
        printed=(
            r"$$\Longrightarrow \sum_{i \in \tilde{I}} (G_{T^{i}-1}^{\star,i} + P^{i,*}\hat{R}_{M}^{i}"
            r"(g^{i})) - P^{*}\tilde{R}_{min} < \sum_{i \in \tilde{I}} (G_{T^{i}-1}^{g,i} + "
            r"P^{i,\mathbf{g}}\hat{R}_{M}^{i}(g^{i})) - P^{\mathbf{g}}\tilde{R}_{min}$$"
        ),
        premises=(sp.Lt(SumdG + SumRdP, (Pstar - Pg) * Rt), sp.Eq(Ustar, Ug + SumdG + SumRdP)),
        conclusion=sp.Lt(Ustar - Pstar * Rt, Ug - Pg * Rt),
        justification="U^* - U^g = sum(G^* - G^g) + sum Rhat (P^{i,*} - P^{i,g}) (linearity)",
        domain=DOM_T2 + (RT_BOUND,),
    ),
    ProofStep(
        id="thm2-add-mRt", claim_id=CLAIM, location=CONCLUSION,
        printed=(
            r"$$\sum_{i \in \tilde{I}} (G_{T^{i}-1}^{\star,i} + P^{i,*} \hat{R}_{M}^{i}(g^{i})) - "
            r"P^{*} \tilde{R}_{min} + m \tilde{R}_{min} < \sum_{i \in \tilde{I}} (G_{T^{i}-1}^{g,i} "
            r"+ P^{i,\mathbf{g}} \hat{R}_{M}^{i}(g^{i})) - P^{\mathbf{g}} \tilde{R}_{min} + m "
            r"\tilde{R}_{min}$$"
        ),
        premises=(sp.Lt(Ustar - Pstar * Rt, Ug - Pg * Rt),),
        conclusion=sp.Lt(Ustar - Pstar * Rt + m * Rt, Ug - Pg * Rt + m * Rt),
        justification="adding m*Rt to both sides",
        domain=DOM_T2 + (RT_BOUND,),
    ),
    ProofStep(
        id="thm2-regroup", claim_id=CLAIM, location=CONCLUSION,
        printed=(
            r"$$\Longrightarrow  \sum_{i \in \tilde{I}} (G_{T^{i}-1}^{\star,i} + P^{i,*} "
            r"\hat{R}_{M}^{i}(g^{i}) + (1 - P^{i,*}) \tilde{R}_{min}) < \sum_{i \in \tilde{I}} "
            r"(G_{T^{i}-1}^{g,i} + P^{i,\mathbf{g}} \hat{R}_{M}^{i}(g^{i}) + (1 - P^{i,\mathbf{g}}) "
            r"\tilde{R}_{min})$$"
        ),
        premises=(
            sp.Lt(Ustar - Pstar * Rt + m * Rt, Ug - Pg * Rt + m * Rt),
            sp.Eq(Vstar, Ustar + m * Rt - Pstar * Rt),
            sp.Eq(Vg, Ug + m * Rt - Pg * Rt),
        ),
        conclusion=sp.Lt(Vstar, Vg),
        justification="m*Rt - P^* Rt = sum over I~ of (1 - P^{i,*}) Rt, and the same for g",
        domain=DOM_T2 + (RT_BOUND,),
    ),
    ProofStep(
        id="thm2-V-lt", claim_id=CLAIM, location=CONCLUSION,
        printed=(
            r"Substituting, we have $$\sum_{i \in \tilde{I}} (\mathbb{E}^{\bar{\pi}^*} [...] + "
            r"P(...)\hat{R}^i_M(g^i) + P(s^i_{T^i + 1} \neq g^i | ...) \tilde{R}_{min})$$ [< missing "
            r"in print] $$\sum_{i \in \tilde{I}} (\mathbb{E}^{\bar{\pi}^{\mathbf{g}}} [...] ...)$$ "
            r"$$\Longrightarrow \bar{V}_{M}^{*}(\mathbf{s}, \mathbf{g}) < "
            r"\bar{V}_{M}^{\bar{\pi}^{\mathbf{g}}}(\mathbf{s}, \mathbf{g})$$"
        ),
        premises=(sp.Lt(Vstar, Vg), sp.Eq(Vbar_star, Vstar), sp.Eq(Vbar_g, Vg)),
        conclusion=sp.Lt(Vbar_star, Vbar_g),
        justification=(
            "the two sums are the state world values of pi^* and pi^g (decomposition used in the "
            "proof)"
        ),
        domain=DOM_T2,
    ),
    ProofStep(
        id="thm2-contradiction", claim_id=CLAIM, location=CONCLUSION,
        printed=(
            r"$$\Longrightarrow \bar{V}_{M}^{*}(\mathbf{s}, \mathbf{g}) < \bar{V}_{M}^{\bar{\pi}^"
            r"{\mathbf{g}}}(\mathbf{s}, \mathbf{g})$$ Which is a contradiction."
        ),
        premises=(sp.Lt(Vbar_star, Vbar_g), sp.Ge(Vbar_star, Vbar_g)),
        conclusion=sp.false,
        justification="optimality of pi^*: Vbar^*(s, g) >= Vbar^{pi^g}(s, g)",
        domain=DOM_T2,
    ),
)
