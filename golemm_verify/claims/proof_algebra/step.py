"""A row of the proof tables: :class:`ProofStep`, one printed inequality/implication line."""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp
from sympy.logic.boolalg import BooleanFalse

#: The proofs with step tables: Theorem 2 (:mod:`.thm2`), Lemma 7 = Lemma 1 (:mod:`.lem1`), Theorem 5 (:mod:`.thm5`).
CLAIM_IDS = ("thm-2", "lem-1", "thm-5")


def _is_boolean(obj: object) -> bool:
    return isinstance(obj, (sp.core.relational.Relational, sp.And, BooleanFalse))


@dataclass(frozen=True)
class ProofStep:
    """One printed inequality/implication line of an appendix proof.

    ``printed`` is the line as printed in the paper (LaTeX copied verbatim);
    ``premises`` are the line(s) it is derived from plus the facts its justification
    cites; ``conclusion`` is the printed line as a sympy relation (``sympy.false``
    for "which is a contradiction"); ``domain`` are the standing assumptions.
    """

    id: str
    claim_id: str
    location: str
    printed: str
    premises: tuple
    conclusion: sp.Basic
    justification: str
    domain: tuple

    def __post_init__(self) -> None:
        for name in ("premises", "domain"):
            if not isinstance(getattr(self, name), tuple):
                raise ValueError(f"{self.id}: {name} must be a tuple of relations, not {getattr(self, name)!r}")
        if self.claim_id not in CLAIM_IDS:
            raise ValueError(f"{self.id}: unknown claim_id {self.claim_id!r}")
        for rel in (*self.premises, *self.domain):
            if not _is_boolean(rel) or isinstance(rel, BooleanFalse):
                raise ValueError(f"{self.id}: premise/domain fact {rel!r} is not a relation")
        if not _is_boolean(self.conclusion):
            raise ValueError(f"{self.id}: conclusion {self.conclusion!r} is not a relation")

    @property
    def symbols(self) -> frozenset:
        out: set = set()
        for rel in (*self.domain, *self.premises, self.conclusion):
            out |= rel.free_symbols
        return frozenset(out)
