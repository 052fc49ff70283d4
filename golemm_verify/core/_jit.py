"""Compilation of hot loops with numba (a core dependency), with a pure-Python fallback.

``njit`` is :func:`numba.njit` (``cache=True``, ``nogil=True``) when numba can
be imported, and the identity decorator otherwise, so that every compiled
kernel also runs, slowly but with identical results, as plain Python.
:data:`HAVE_NUMBA` tells which.  The fallback announces itself once per
process with a :class:`SlowFallbackWarning` naming its cost and the fix;
``GOLEMM_NO_NUMBA=1`` forces it (for tests of the fallback).

>>> @njit(cache=False)
... def add(a, b):
...     return a + b
>>> add(2, 3)
5
"""

from __future__ import annotations

import os
import warnings


class SlowFallbackWarning(RuntimeWarning):
    """numba is unavailable: the compiled kernels run as plain Python (same results, much slower)."""


def _fallback_message(reason: str) -> str:
    return (
        f"golemm_verify runs without numba ({reason}): the layered exact solver and the learners run as "
        "plain Python, with the same results but 10-100x slower; install numba, a core dependency of golemm-verify: "
        "python -m pip install 'numba>=0.60,<1'"
    )


try:  # pragma: no cover - which branch runs depends on the install
    if os.environ.get("GOLEMM_NO_NUMBA"):
        raise ImportError("disabled by GOLEMM_NO_NUMBA")
    import numba as _numba

    HAVE_NUMBA = True
except ImportError as _exc:  # pragma: no cover
    _numba = None
    HAVE_NUMBA = False
    warnings.warn(_fallback_message(str(_exc) or "numba cannot be imported"), SlowFallbackWarning, stacklevel=2)


def njit(function=None, **options):
    """Compile ``function`` with numba in nopython mode if available; else return it unchanged."""
    if function is None:
        return lambda f: njit(f, **options)
    if not HAVE_NUMBA:
        return function
    options.setdefault("cache", True)
    options.setdefault("nogil", True)
    return _numba.njit(**options)(function)
