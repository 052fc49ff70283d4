"""Counterexamples checked by hand, keyed by claim id; written into the claim's report."""

HAND_CHECKS: dict[str, str] = {}
