"""Scope modes: the claims decided on every instance of a bounded scope (issue 23).

This layer stands above :mod:`golemm_verify.claims` (it runs the claims' checks) and below the CLI.
:mod:`.parametric` decides claims for every real reward of each canonical dynamics of a scope, with an SMT
solver (z3, the ``parametric`` extra); the finite-alphabet mode is :mod:`.exhaustive` (every world of a scope,
rewards drawn from a finite alphabet; its reports :mod:`.exhaustive_reports`); both walk the named scopes of
:mod:`.catalogue`.
"""
