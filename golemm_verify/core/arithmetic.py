"""Exact rationals and their integer scaling.

golemm-verify keeps every reward of a world as an exact rational.  The exact
solver works on integers: all rewards of one solve are multiplied by the least
common multiple of their denominators, value iteration runs on those integers
(``int64`` when provably no overflow can occur, Python ``int`` objects otherwise),
and results are divided back.  This is exact rational arithmetic, not a float
approximation.

Floats given by a user are read by their decimal meaning (``-0.01`` is
``Fraction(-1, 100)``), not by their binary expansion.

Text is read as a *bounded* rational: at most :data:`MAX_RATIONAL_TEXT`
characters and a decimal exponent of magnitude at most :data:`MAX_EXPONENT`, so
that a 15-byte string such as ``"-1e100000000"`` is refused at once instead of
being expanded into a hundred-million-digit integer.
"""

from __future__ import annotations

import ctypes
import math
import re
import sys
from collections.abc import Iterable
from fractions import Fraction
from numbers import Rational

import numpy as np

from ._jit import HAVE_NUMBA, njit
from .errors import GolemmError

#: Relative tolerance at which float64 results are compared with exact ones.
FLOAT_RTOL = 1e-9
#: Absolute tolerance floor for values near zero.
FLOAT_ATOL = 1e-9

ARITHMETICS = ("float", "exact")

#: Unit roundoff of float64 (half the machine epsilon): one rounding errs by at most this relative amount.
FLOAT_UNIT_ROUNDOFF = 2.0**-53

#: Longest text read as a rational number (characters).
MAX_RATIONAL_TEXT = 200
#: Largest magnitude of the decimal exponent of a rational given as text (``1e300`` is fine).
MAX_EXPONENT = 400

_RATIONAL = re.compile(
    r"(?P<sign>[+-]?)(?:(?P<num>\d+)/(?P<den>\d+)|(?P<int>\d*)(?:\.(?P<frac>\d*))?(?:[eE](?P<exp>[+-]?\d+))?)"
)


def parse_rational_text(text: str) -> Fraction:
    """A bounded rational from text: ``"-3/4"``, ``"-0.01"``, ``"2.5e-3"``, ``"10"``.

    Refuses (with :class:`GolemmError`) text longer than :data:`MAX_RATIONAL_TEXT`
    characters, exponents beyond :data:`MAX_EXPONENT`, a zero denominator and
    anything that is not a finite rational, before any large integer is built.

    >>> parse_rational_text("-2.5e-3")
    Fraction(-1, 400)
    >>> parse_rational_text("-1e100000000")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    golemm_verify.core.errors.GolemmError: the rational '-1e100000000' has the exponent 100000000, beyond ...
    """
    stripped = text.strip()
    if len(stripped) > MAX_RATIONAL_TEXT:
        raise GolemmError(
            f"a rational number of {len(stripped)} characters is longer than the limit of {MAX_RATIONAL_TEXT}: "
            f"{stripped[:20]!r}..."
        )
    match = _RATIONAL.fullmatch(stripped.replace("_", "x"))
    if match is None or (match["num"] is None and not (match["int"] or match["frac"])):
        raise GolemmError(f"cannot read {text!r} as a rational number")
    if match["exp"] is not None and abs(int(match["exp"])) > MAX_EXPONENT:
        raise GolemmError(
            f"the rational {stripped!r} has the exponent {int(match['exp'])}, beyond the limit of {MAX_EXPONENT}"
        )
    try:
        return Fraction(stripped)
    except (ValueError, ZeroDivisionError) as exc:
        raise GolemmError(f"cannot read {text!r} as a rational number ({exc})") from None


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
        return parse_rational_text(value)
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


def scaled_integer(value: Fraction, denominator: int) -> int:
    """``value * denominator`` as an exact integer; ``denominator`` must be a multiple of ``value``'s.

    >>> scaled_integer(Fraction(-3, 4), 8)
    -6
    """
    factor, rest = divmod(denominator, value.denominator)
    if rest:
        raise ValueError(f"{value} times {denominator} is not an integer")
    return value.numerator * factor


def check_arithmetic(arithmetic: str) -> str:
    if arithmetic not in ARITHMETICS:
        raise GolemmError(f"arithmetic must be one of {ARITHMETICS}, got {arithmetic!r}")
    return arithmetic


#: The signed integer dtypes the world's tables are stored in, smallest first.
INT_DTYPES = (np.int8, np.int16, np.int32, np.int64)


def smallest_int_dtype(low: int, high: int):
    """The smallest of :data:`INT_DTYPES` holding every integer in ``[low, high]``, or None beyond int64.

    >>> smallest_int_dtype(-1, 0), smallest_int_dtype(0, 2**31), smallest_int_dtype(0, 2**63)
    (<class 'numpy.int8'>, <class 'numpy.int64'>, None)
    """
    for dtype in INT_DTYPES:
        info = np.iinfo(dtype)
        if info.min <= low and high <= info.max:
            return dtype
    return None


def numerator_bytes(value) -> int:
    """Bytes per entry of a table holding ``value``'s numerator in :func:`compact_integers`' dtype (8 beyond
    int64, as int64 or a pointer), e.g. a world whose only nonzero reward is ``value`` (the memory checks).

    >>> numerator_bytes(Fraction(-1, 100)), numerator_bytes(-200), numerator_bytes(2**70)
    (1, 2, 8)
    """
    m = abs(as_fraction(value).numerator)
    dtype = smallest_int_dtype(-m, m)
    return 8 if dtype is None else np.dtype(dtype).itemsize


def compact_integers(values: np.ndarray, *, symmetric: bool = False) -> np.ndarray:
    """``values`` (an integer array) in :func:`smallest_int_dtype` of its own extremes, never wrapped.

    ``symmetric`` picks the dtype for ``[-m, m]`` with ``m`` the largest magnitude, so that negating or
    taking the absolute value of an entry cannot overflow (int8 then holds -127..127, never -128).
    Arrays whose values exceed int64, or that are not integer arrays, are returned unchanged.
    """
    values = np.asarray(values)
    if values.dtype.kind not in "iu":
        return values
    if values.size == 0:
        return np.ascontiguousarray(values, dtype=np.int64)
    low, high = int(values.min()), int(values.max())
    if symmetric:
        high = max(high, -low)
        low = -high
    dtype = smallest_int_dtype(low, high)
    return values if dtype is None else np.ascontiguousarray(values, dtype=dtype)


def to_fraction_array(numerators: np.ndarray, denominator: int) -> np.ndarray:
    """Object array of :class:`Fraction` ``numerators / denominator``.

    One Fraction is built per distinct numerator and shared by its entries (Fractions are immutable), so a
    table of a few distinct values costs a few Fraction constructions, not one per entry.
    """
    arr = np.asarray(numerators)
    if arr.dtype == object:
        try:  # Python ints within int64 take the vectorised path
            arr = arr.astype(np.int64)
        except (OverflowError, TypeError, ValueError):
            pass
    if arr.dtype.kind in "iu":
        values, inverse = _distinct_integers(arr.ravel())
        flat = [Fraction(int(x), denominator) for x in list(values)]
    else:
        position: dict[int, int] = {}
        inverse = np.array([position.setdefault(int(x), len(position)) for x in arr.ravel()], dtype=np.intp)
        flat = [Fraction(x, denominator) for x in position]
    out = np.empty(len(flat), dtype=object)
    out[:] = flat
    return out[inverse.reshape(-1)].reshape(arr.shape) if arr.size else np.empty(arr.shape, dtype=object)


def _distinct_integers(flat: np.ndarray) -> tuple[list[int], np.ndarray]:
    """``numpy.unique(flat, return_inverse=True)`` of a one-dimensional integer array, by :func:`factorize`
    on the offsets from its least entry (an order-preserving map to unsigned keys)."""
    if flat.size == 0:
        return np.unique(flat, return_inverse=True)
    low = int(flat.min())
    if flat.dtype.kind == "u" or int(flat.max()) - low >= 2**63:
        return np.unique(flat, return_inverse=True)
    offsets, inverse = factorize((flat.astype(np.int64) - np.int64(low)).view(np.uint64).astype(np.uintp))
    return [int(x) + low for x in offsets.tolist()], inverse


def distinct_objects(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(distinct, inverse)`` of an object array by identity: ``distinct[inverse]`` is ``values.ravel()``.

    Arrays from :func:`to_fraction_array` share one object per value, so per-entry work on Fractions can be
    done once per distinct object.
    """
    flat = np.ascontiguousarray(np.asarray(values, dtype=object).ravel())
    distinct, inverse = factorize(object_ids(flat))
    some = np.empty(len(distinct), dtype=np.intp)
    some[inverse] = np.arange(len(flat), dtype=np.intp)  # an entry holding each distinct id: the same object
    return flat[some], inverse


def factorize(keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``numpy.unique(keys, return_inverse=True)`` of unsigned integer keys: ``(distinct keys sorted, the
    position of each key among them)``, by one pass through a hash table (compiled) and a sort of the distinct
    keys only, instead of a sort of them all (without numba: numpy's sort).

    >>> distinct, inverse = factorize(np.array([48, 16, 48, 32] * 2000, dtype=np.uintp))
    >>> distinct.tolist(), inverse[:4].tolist()
    ([16, 32, 48], [2, 0, 2, 1])
    """
    keys = np.ascontiguousarray(np.asarray(keys, dtype=np.uint64).ravel())
    if not HAVE_NUMBA or len(keys) < 1024:
        distinct, inverse = np.unique(keys, return_inverse=True)
        return distinct.astype(np.uintp), inverse.reshape(-1).astype(np.intp)
    seen, inverse = _first_seen(keys)
    order = np.argsort(seen)
    rank = np.empty(len(seen), dtype=np.intp)
    rank[order] = np.arange(len(seen), dtype=np.intp)
    return seen[order].astype(np.uintp), rank[inverse]


@njit
def _first_seen(keys):  # pragma: no cover - compiled
    """``(distinct keys in order of first appearance, each key's position among them)``: open addressing in a
    table kept at most half full (doubled when it fills)."""
    bits = 12
    table = np.full(1 << bits, -1, dtype=np.int64)  # slot -> position among the distinct keys, -1 when free
    seen = np.empty(1024, dtype=np.uint64)
    count = 0
    inverse = np.empty(len(keys), dtype=np.int64)
    multiplier = np.uint64(0x9E3779B97F4A7C15)
    for k in range(len(keys)):
        key = keys[k]
        slot = np.int64((key * multiplier) >> np.uint64(64 - bits))
        while table[slot] >= 0 and seen[table[slot]] != key:
            slot = (slot + 1) & ((1 << bits) - 1)
        if table[slot] < 0:
            if count == len(seen):
                grown = np.empty(2 * len(seen), dtype=np.uint64)
                grown[:count] = seen[:count]
                seen = grown
            seen[count] = key
            table[slot] = count
            count += 1
            if 2 * count > (1 << bits):  # rehash into a table twice the size
                bits += 1
                table = np.full(1 << bits, -1, dtype=np.int64)
                for d in range(count):
                    s = np.int64((seen[d] * multiplier) >> np.uint64(64 - bits))
                    while table[s] >= 0:
                        s = (s + 1) & ((1 << bits) - 1)
                    table[s] = d
            inverse[k] = count - 1
        else:
            inverse[k] = table[slot]
    return seen[:count].copy(), inverse


def object_ids(flat: np.ndarray) -> np.ndarray:
    """``id`` of every entry of a contiguous one-dimensional object array, as unsigned integers.

    In CPython an object's ``id`` is its address, which is what an object array stores: the ids are read
    from the array's buffer at once rather than one ``id()`` call per entry (elsewhere, and for arrays that
    are not contiguous, they are computed entry by entry; both give the same numbers).

    >>> a = np.array([None, 1.5, "x"], dtype=object)
    >>> object_ids(a).tolist() == [id(x) for x in a]
    True
    """
    if sys.implementation.name != "cpython" or flat.ndim != 1 or not flat.flags.c_contiguous or not flat.size \
            or ctypes.sizeof(ctypes.c_void_p) != np.dtype(np.uintp).itemsize:
        return np.fromiter(map(id, flat), dtype=np.uintp, count=len(flat))
    buffer = (ctypes.c_char * flat.nbytes).from_address(flat.ctypes.data)  # `flat` stays alive: the copy is ours
    return np.frombuffer(buffer, dtype=np.uintp).copy()


def to_numerators(values: np.ndarray) -> tuple[np.ndarray, int]:
    """Python-int numerators over one common denominator of an array of Fractions (inverse of
    :func:`to_fraction_array`), so that sums and maxima run on integers.

    >>> to_numerators(np.array([Fraction(1, 2), Fraction(-1, 3)], dtype=object))
    (array([3, -2], dtype=object), 6)
    """
    values = np.asarray(values, dtype=object)
    if values.size == 0:
        return np.empty(values.shape, dtype=object), 1
    distinct, inverse = distinct_objects(values)
    den = math.lcm(1, *{x.denominator for x in distinct})
    table = np.empty(len(distinct), dtype=object)
    table[:] = [x.numerator * (den // x.denominator) for x in distinct]
    return table[inverse].reshape(values.shape), den


def exact_numerators(values: np.ndarray) -> tuple[np.ndarray, int] | None:
    """:func:`to_numerators` of an object array whose entries are all Fractions or Python ints, else None
    (floats such as ``-inf``, or a float array)."""
    values = np.asarray(values)
    if values.dtype != object or values.size == 0:
        return None
    distinct, _ = distinct_objects(values)
    if not all(type(x) is Fraction or type(x) is int for x in distinct):
        return None
    return to_numerators(values)


def add_exact(left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """``left + right`` (broadcast); for two arrays of Fractions the sum runs on integer numerators over one
    denominator and is read back as Fractions (the same values as entry-by-entry Fraction sums)."""
    a, b = exact_numerators(left), exact_numerators(right)
    if a is None or b is None:
        return np.asarray(left) + np.asarray(right)
    (a_num, a_den), (b_num, b_den) = a, b
    den = math.lcm(a_den, b_den)
    return to_fraction_array(a_num * (den // a_den) + b_num * (den // b_den), den)


def order_keys(values: np.ndarray) -> tuple[np.ndarray, np.ndarray, int] | None:
    """``(keys, finite, denominator)`` of an object array of Fractions, Python ints and infinite floats:
    integer ``keys`` ordered exactly as the entries (a number's key is its numerator over the common
    ``denominator``; minus infinity's is below and plus infinity's above every number's), ``finite`` True at
    the numbers; None for any other array (a float array, other objects, NaN).

    The work per distinct object (:func:`distinct_objects`) is done once; keys are int64 when they fit,
    Python ints otherwise, so comparing them stays exact.

    >>> keys, finite, den = order_keys(np.array([Fraction(1, 2), float("-inf"), 0, float("inf")], dtype=object))
    >>> keys.tolist(), finite.tolist(), den
    ([1, -1, 0, 2], [True, False, True, False], 2)
    """
    values = np.asarray(values)
    if values.dtype != object or values.size == 0:
        return None
    distinct, inverse = distinct_objects(values)
    infinities = []
    for x in distinct:
        kind = type(x)
        if kind is Fraction or kind is int:
            infinities.append(0)
        elif kind is float and math.isinf(x):
            infinities.append(1 if x > 0 else -1)
        else:
            return None
    numbers = [x for x, inf in zip(distinct, infinities, strict=True) if not inf]
    den = math.lcm(1, *{x.denominator for x in numbers})
    numerators = [x.numerator * (den // x.denominator) for x in numbers]
    low, high = min(numerators, default=0) - 1, max(numerators, default=0) + 1
    found = iter(numerators)
    keys = [low if inf < 0 else high if inf > 0 else next(found) for inf in infinities]
    table = np.empty(len(keys), dtype=object)
    table[:] = keys
    if -(2**62) < low and high < 2**62:
        table = table.astype(np.int64)
    finite = np.array([not inf for inf in infinities], dtype=bool)
    return table[inverse].reshape(values.shape), finite[inverse].reshape(values.shape), den


def exact_max(values: np.ndarray, axis: int, *, keepdims: bool = False) -> np.ndarray:
    """``values.max(axis)``: for an object array of exact numbers (and infinities) decided on
    :func:`order_keys`, one integer comparison per entry, picking the same entries (the first of equal ones)."""
    return _exact_extreme(values, axis, keepdims, largest=True)


def masked_extreme(values: np.ndarray, mask: np.ndarray, axis: int, *, largest: bool) -> np.ndarray:
    """``np.where(mask, values, -inf).max(axis)`` (``largest``) or ``np.where(mask, values, inf).min(axis)``,
    exactly, with the keys of ``values`` (:func:`order_keys`) computed once and the masked entries standing
    in as keys beyond every entry's."""
    values = np.asarray(values)
    fill = float("-inf") if largest else float("inf")
    order = order_keys(values)
    if order is None:
        return _exact_extreme(np.where(mask, values, fill), axis, False, largest=largest)
    keys = order[0]
    outside = (keys.min() - 1) if largest else (keys.max() + 1)  # as the infinite fill: beyond every key
    keys = np.where(mask, keys, outside)
    where = np.expand_dims(keys.argmax(axis=axis) if largest else keys.argmin(axis=axis), axis)
    out = np.squeeze(np.take_along_axis(np.broadcast_to(values, keys.shape), where, axis), axis).copy()
    out[~np.broadcast_to(mask, keys.shape).any(axis=axis)] = fill
    return out


def _exact_extreme(values, axis: int, keepdims: bool, *, largest: bool) -> np.ndarray:
    values = np.asarray(values)
    order = order_keys(values)
    if order is None:
        return values.max(axis=axis, keepdims=keepdims) if largest else values.min(axis=axis, keepdims=keepdims)
    keys = order[0]
    where = np.expand_dims(keys.argmax(axis=axis) if largest else keys.argmin(axis=axis), axis)
    out = np.take_along_axis(values, where, axis)
    return out if keepdims else np.squeeze(out, axis)


def to_float_array(values: np.ndarray) -> np.ndarray:
    """float64 copy of an array of floats or Fractions."""
    return np.asarray(values, dtype=object).astype(np.float64)


def is_exact(values: np.ndarray) -> bool:
    """True for an object array (of Fractions), False for a float array."""
    return np.asarray(values).dtype == object


def float_error_bound(largest_reward, n_steps: int) -> float:
    """Bound on ``|V_float(s) - V_exact(s)|`` of the float64 value iteration, for every state.

    ``largest_reward`` is ``R``, the largest ``|team reward|`` of one step (terminal
    rewards included) and ``n_steps`` is ``L``, the sweeps of the value iteration
    (each sweep adds one step to the paths a value sums; take the larger of the
    float and the exact solve's sweeps when both are known).  Each
    reward is rounded once (error <= ``2 u R``) and sweep ``k`` adds a reward to a
    value of magnitude <= ``(k - 1) R`` (error <= ``u k R``), so after ``L`` sweeps
    the error is at most ``u R sum_k (k + 2) = u R L (L + 5) / 2`` with
    ``u = 2**-53`` (taken 1% larger for second-order terms).  It is absolute: a
    value much smaller than ``R`` (rewards spanning many orders of magnitude) can
    be off by 100% of itself.

    >>> float_error_bound(10**12, 3) > 1 / 998244353   # V* = -1/998244353 may come out as 0.0
    True
    >>> float_error_bound(1, 10) < 1e-13
    True
    """
    L = max(int(n_steps), 1)
    return 1.01 * FLOAT_UNIT_ROUNDOFF * float(abs(Fraction(largest_reward))) * L * (L + 5) / 2
