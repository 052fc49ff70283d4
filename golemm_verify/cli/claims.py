"""``golemm-verify claims``: list the claim ids of the registry (the paper's theorems and lemmas, Section 3 and
Appendix A.1) with their location in the paper and their recorded verdict."""

from __future__ import annotations

from ..claims.registry import REGISTRY


def add_parser(subparsers) -> None:
    c = subparsers.add_parser("claims", help="list the claim ids with their location and recorded verdict")
    c.set_defaults(func=run)


def run(_args) -> int:
    width = max(len(c.id) for c in REGISTRY)
    for c in REGISTRY:
        print(f"{c.id:<{width}}  {c.expected:<8}  {c.location}")
    return 0
