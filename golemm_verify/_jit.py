"""Optional compilation of hot loops with numba.

``njit`` is :func:`numba.njit` (``cache=True``, ``nogil=True``) when numba is
installed (the ``learn`` / ``fast`` extras), and the identity decorator
otherwise, so that every compiled kernel also runs, slowly but with identical
results, as plain Python.  :data:`HAVE_NUMBA` tells which.

>>> @njit(cache=False)
... def add(a, b):
...     return a + b
>>> add(2, 3)
5
"""

from __future__ import annotations

import os

try:  # pragma: no cover - which branch runs depends on the install
    if os.environ.get("GOLEMM_NO_NUMBA"):
        raise ImportError("disabled by GOLEMM_NO_NUMBA")
    import numba as _numba

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover
    _numba = None
    HAVE_NUMBA = False


def njit(function=None, **options):
    """Compile ``function`` with numba in nopython mode if available; else return it unchanged."""
    if function is None:
        return lambda f: njit(f, **options)
    if not HAVE_NUMBA:
        return function
    options.setdefault("cache", True)
    options.setdefault("nogil", True)
    return _numba.njit(**options)(function)
