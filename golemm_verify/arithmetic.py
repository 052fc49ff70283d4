"""Exact rationals and their integer scaling.

golemm-verify keeps every reward of a world as an exact rational.  The exact
solver works on integers: all rewards of one solve are multiplied by the least
common multiple of their denominators, value iteration runs on those integers
(``int64`` when provably no overflow can occur, Python ``int`` objects otherwise),
and results are divided back.  This is exact rational arithmetic, not a float
approximation.

Floats given by a user are read by their decimal meaning (``-0.01`` is
``Fraction(-1, 100)``), not by their binary expansion.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from fractions import Fraction
from numbers import Rational

import numpy as np

from .errors import GolemmError

#: Relative tolerance at which float64 results are compared with exact ones.
FLOAT_RTOL = 1e-9
#: Absolute tolerance floor for values near zero.
FLOAT_ATOL = 1e-9

ARITHMETICS = ("float", "exact")


def as_fraction(value: object) -> Fraction:
    """Read ``value`` as an exact rational.

    >>> as_fraction(-0.01)
    Fraction(-1, 100)
    >>> as_fraction("3/4")
    Fraction(3, 4)
    """
    if isinstance(value, bool):
        raise GolemmError(f"a reward must be a number, got the boolean {value!r}")
    if isinstance(value, Fraction):
        return value
    if isinstance(value, (int, np.integer)):
        return Fraction(int(value))
    if isinstance(value, Rational):
        return Fraction(value.numerator, value.denominator)
    if isinstance(value, (float, np.floating)):
        if not math.isfinite(float(value)):
            raise GolemmError(f"a reward must be finite, got {value!r}")
        return Fraction(repr(float(value)))
    if isinstance(value, str):
        try:
            return Fraction(value.strip())
        except (ValueError, ZeroDivisionError) as exc:
            raise GolemmError(f"cannot read {value!r} as a rational number") from exc
    try:  # sympy Rational and friends
        return Fraction(int(value.p), int(value.q))  # type: ignore[attr-defined]
    except AttributeError:
        pass
    raise GolemmError(f"cannot read {value!r} (type {type(value).__name__}) as a rational number")


def common_denominator(values: Iterable[Fraction]) -> int:
    """Least common multiple of the denominators of ``values`` (1 for none)."""
    den = 1
    for v in values:
        den = math.lcm(den, v.denominator)
    return den


def check_arithmetic(arithmetic: str) -> str:
    if arithmetic not in ARITHMETICS:
        raise GolemmError(f"arithmetic must be one of {ARITHMETICS}, got {arithmetic!r}")
    return arithmetic


def to_fraction_array(numerators: np.ndarray, denominator: int) -> np.ndarray:
    """Object array of :class:`Fraction` ``numerators / denominator``."""
    flat = [Fraction(int(x), denominator) for x in np.asarray(numerators).ravel()]
    out = np.empty(len(flat), dtype=object)
    out[:] = flat
    return out.reshape(np.shape(numerators))


def to_float_array(values: np.ndarray) -> np.ndarray:
    """float64 copy of an array of floats or Fractions."""
    return np.asarray(values, dtype=object).astype(np.float64)


def is_exact(values: np.ndarray) -> bool:
    """True for an object array (of Fractions), False for a float array."""
    return np.asarray(values).dtype == object
