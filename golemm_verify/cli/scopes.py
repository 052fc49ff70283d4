"""``golemm-verify scopes``: list the named scopes of ``check --exhaustive`` with their raw, canonical and
refused counts (the bounded-exhaustive search over the worlds of Section 2; ``golemm_verify.scopes.catalogue``)."""

from __future__ import annotations


def add_parser(subparsers) -> None:
    sc = subparsers.add_parser("scopes", help="list the bounded-exhaustive scopes with their counts",
                               description="List the named scopes of `check --exhaustive` (smallest first) with "
                               "their raw, canonical and refused counts (enumerating a scope takes up to a minute).")
    sc.add_argument("names", nargs="*", metavar="SCOPE", help="scopes to count (default: all)")
    sc.set_defaults(func=run)


def run(args) -> int:
    from ..scopes.catalogue import SCOPES, enumerate_scope, get_scope

    names = args.names or list(SCOPES)
    for name in names:
        get_scope(name)
    print("scope  raw  canonical  refused  worlds")
    for name in names:
        e = enumerate_scope(name)
        print(f"{name}  {e.raw}  {e.canonical}  {sum(e.refused.values())}  {e.accepted}")
    return 0
