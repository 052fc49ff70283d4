"""The paper's claims as checkable records (see :mod:`golemm_verify.claims.registry`)."""

from .base import HOLDS, VIOLATED, Claim, Context, Verdict, Witness
from .registry import REGISTRY, claim_ids, get_claim

__all__ = ["HOLDS", "VIOLATED", "Claim", "Context", "Verdict", "Witness", "REGISTRY", "claim_ids", "get_claim"]
