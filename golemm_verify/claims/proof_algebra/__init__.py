"""Step-by-step check of the algebra in the paper's appendix proofs.

This package checks, one line at a time, the inequality chains of three appendix
proofs of the GOLeMM paper (``/work/shared/paper/golemm-paper.md``):

* ``"thm-2"``: Appendix A.1.1, proof of Theorem 2 (the optimal WVF has mastery),
  parts (i) and (ii) and the concluding contradiction (:mod:`.thm2`);
* ``"lem-1"``: Appendix A.1.2, proof of Lemma 7, which is the appendix version of
  Lemma 1 (``Q*(s, a) = max over reachable joint goals of the WVF``) (:mod:`.lem1`);
* ``"thm-5"``: Appendix A.1.2, proof of Theorem 5 (zero-shot inference over all
  joint goals) (:mod:`.thm5`).

Lemma 5 (``m Rmin D <= Q(s, g_r, a) <= m Rmax D``) and Lemma 6
(``Rmin (D - 1) <= E[sum_{t=0}^{T^i - 1} R] <= Rmax (D - 1)``) are used only as
stated: their proofs are elided in the paper.

Every printed inequality/implication line is a :class:`ProofStep`: its premises are
the line(s) it is derived from plus the facts its justification cites, its
conclusion is the printed line (faithfully, typos included; a step with the
suffix ``-intended`` carries the evident intended reading next to it).  Sums over
agent sets are written with scalar symbols (``SumdG`` for
``sum_{i in I~}(G^{*,i} - G^{g,i})`` and so on) and the summation fact the line
uses is an explicit premise (for example ``SumdG <= m * dG_max``: a sum of ``m``
terms is at most ``m`` times its largest term).

The package is data and one interpreter: :mod:`.symbols` (the symbols, domains and
shared justifications), :mod:`.step` (the row type), one table of steps per proof
(:mod:`.thm2`, :mod:`.lem1`, :mod:`.thm5`), :mod:`.checker` (certificate search,
refutation search, :func:`check_step`; its docstring states the method) and
:mod:`.render` (the report's table).  :mod:`.smt` re-decides every step with the SMT solver z3 (optional:
the ``parametric`` extra) and compares the two deciders step for step.

>>> v = check_step(step_by_id("thm2-i-Pminus-Rmin"))
>>> v.verdict
'does not follow'
>>> v2 = check_step(step_by_id("thm2-i-Pminus-Rmin-intended"))
>>> v2.verdict, v2.certificate is not None
('follows', True)
"""

from __future__ import annotations

from .checker import (
    GRID,
    PROOF_STEPS,
    Absorbed,
    CaseCertificate,
    Certificate,
    GapCertificate,
    StepVerdict,
    Term,
    check_all,
    check_step,
    relation_gaps,
    search_counterexample,
    step_by_id,
    timed_check_all,
)
from .render import render_markdown
from .smt import SmtVerdict, StepComparison, compare_all, decide_all, decide_step, disagreements
from .step import CLAIM_IDS, ProofStep
from .symbols import *  # noqa: F403 - the symbols and domains as attributes (``pa.Rmin``, ``pa.DOM_T2``)

__all__ = [
    "CLAIM_IDS",
    "GRID",
    "PROOF_STEPS",
    "Absorbed",
    "CaseCertificate",
    "Certificate",
    "GapCertificate",
    "ProofStep",
    "SmtVerdict",
    "StepComparison",
    "StepVerdict",
    "Term",
    "check_all",
    "check_step",
    "compare_all",
    "decide_all",
    "decide_step",
    "disagreements",
    "relation_gaps",
    "render_markdown",
    "search_counterexample",
    "step_by_id",
    "timed_check_all",
]
