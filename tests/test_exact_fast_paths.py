"""The integer fast paths of exact arithmetic give the values of entry-by-entry Fraction arithmetic (issue 16).

Each reference here is computed independently, one Python Fraction per entry, as the code did before the
fast paths; the fast paths must agree on values, verdicts, witnesses and margins.
"""

from __future__ import annotations

import random
from fractions import Fraction

import numpy as np
import pytest

from golemm_verify.claims.base import compare_arrays
from golemm_verify.claims.generalisation import masked_max
from golemm_verify.core.arithmetic import add_exact, to_fraction_array, to_numerators

RELATIONS = {"==": lambda x, y: x == y, "<=": lambda x, y: x <= y, "<": lambda x, y: x < y,
             ">=": lambda x, y: x >= y, ">": lambda x, y: x > y}


def _fractions(rng: random.Random, shape, dens=(1, 2, 3, 6), low=-4, high=4) -> np.ndarray:
    """Fractions drawn from a few values, some entries sharing one object (as to_fraction_array builds them)."""
    pool = [Fraction(rng.randint(low, high), rng.choice(dens)) for _ in range(5)]
    out = np.empty(int(np.prod(shape)), dtype=object)
    out[:] = [rng.choice(pool) if rng.random() < 0.5 else Fraction(rng.randint(low, high), rng.choice(dens))
              for _ in range(out.size)]
    return out.reshape(shape)


@pytest.mark.parametrize("numerators", [
    np.array([[3, -6, 0], [3, 9, -6]], dtype=np.int64),
    np.array([2**70, -(2**70), 5, 2**70], dtype=object),  # beyond int64: Python ints
    np.array([[3, -6], [0, 3]], dtype=object),  # Python ints within int64
    np.array(7, dtype=np.int64),
    np.zeros((2, 0), dtype=np.int64),
])
def test_fraction_tables_equal_one_fraction_per_entry(numerators):
    out = to_fraction_array(numerators, 6)
    reference = [Fraction(int(x), 6) for x in np.asarray(numerators).ravel()]
    assert out.shape == np.shape(numerators) and out.dtype == object
    assert list(out.ravel()) == reference
    assert all(type(x) is Fraction for x in out.ravel())


def test_numerators_of_shared_and_distinct_fractions():
    rng = random.Random(1)
    values = _fractions(rng, (4, 5))
    numerators, den = to_numerators(values)
    assert den == 6 and all(Fraction(int(n), den) == v for n, v in zip(numerators.ravel(), values.ravel(),
                                                                       strict=True))


@pytest.mark.parametrize("relation", sorted(RELATIONS))
@pytest.mark.parametrize("seed", range(6))
def test_compare_arrays_on_integers_agrees_with_fraction_by_fraction(relation, seed):
    from golemm_verify.claims.named import named_context
    from golemm_verify.instances.named import named_for

    ctx = named_context(named_for("general")[0])
    rng = random.Random(seed)
    left = _fractions(rng, (3, 4))
    right = left.copy() if seed % 3 == 0 else _fractions(rng, (3, 4))
    if seed % 2:
        right[0, 1] = 0  # a Python int among the Fractions (np.where(..., 0) puts them there)
    mask = np.array([[rng.random() < 0.8 for _ in range(4)] for _ in range(3)])
    verdict = compare_arrays("x", ctx, left, right, left_name="L", right_name="R", axes=("s", "a"),
                             mask=mask, relation=relation)
    pairs = [(left[s, a], right[s, a], (s, a)) for s in range(3) for a in range(4) if mask[s, a]]
    ok = [RELATIONS[relation](x, y) for x, y, _ in pairs]
    diffs = [x - y for x, y, _ in pairs]
    slack = [-abs(d) for d in diffs] if relation == "==" else ([-d for d in diffs] if "<" in relation else diffs)
    assert verdict.holds == all(ok)
    assert verdict.margin == (min(slack) if slack else None)
    if not all(ok):
        s, a = pairs[ok.index(False)][2]
        assert verdict.witness.indices == {"s": s, "a": a}
        assert (verdict.witness.left, verdict.witness.right) == (_text(left[s, a]), _text(right[s, a]))


def _text(x) -> str:
    x = Fraction(x)
    return str(x.numerator) if x.denominator == 1 else f"{x.numerator}/{x.denominator}"


def test_compare_arrays_with_minus_infinity_keeps_the_entry_by_entry_comparison():
    from golemm_verify.claims.named import named_context
    from golemm_verify.instances.named import named_for

    ctx = named_context(named_for("general")[0])
    left = np.array([Fraction(1, 2), float("-inf")], dtype=object)
    right = np.array([Fraction(1, 2), Fraction(-7)], dtype=object)
    verdict = compare_arrays("x", ctx, left, right, left_name="L", right_name="R", axes=("s",), relation="<=")
    assert verdict.holds and verdict.margin == 0
    assert not compare_arrays("x", ctx, left, right, left_name="L", right_name="R", axes=("s",)).holds


def test_exact_sums_and_masked_maxima_equal_fraction_by_fraction():
    rng = random.Random(7)
    a, b = _fractions(rng, (3, 2, 4)), _fractions(rng, (3, 2, 4), dens=(1, 5))
    assert [x + y for x, y in zip(a.ravel(), b.ravel(), strict=True)] == list(add_exact(a, b).ravel())
    mask = np.array([[[rng.random() < 0.6 for _ in range(2)] for _ in range(4)] for _ in range(3)])  # (S, A, G)
    mask[0, 0, :] = False  # empty: minus infinity
    best = masked_max(a, mask)
    for s in range(3):
        for act in range(4):
            chosen = [a[s, g, act] for g in range(2) if mask[s, act, g]]
            assert best[s, act] == (max(chosen) if chosen else float("-inf"))
    floats = masked_max(a.astype(np.float64), mask)  # float tables take numpy's path
    assert floats.dtype == np.float64 and floats[0, 0] == float("-inf")


def test_solution_tables_are_built_once_and_read_only():
    from golemm_verify.claims.named import named_context
    from golemm_verify.instances.named import named_for

    wvf = named_context(named_for("general")[0]).wvf
    assert wvf.q is wvf.q and wvf.v is wvf.v
    with pytest.raises(ValueError):
        wvf.q[(0,) * wvf.q.ndim] = Fraction(99)
    assert list(wvf.q.ravel()) == [Fraction(int(x), wvf.denominator) for x in wvf.q_raw.ravel()]


# ---------------------------------------------------------------------- issue 23, point 7: the per-world speed-up
def _with_infinities(rng: random.Random, shape) -> np.ndarray:
    """Fractions, Python ints and both infinities (Q-bar^pi tables hold -inf where pi is improper)."""
    out = _fractions(rng, shape).ravel()
    for k in range(out.size):
        pick = rng.random()
        out[k] = float("-inf") if pick < 0.15 else float("inf") if pick < 0.2 else int(out[k]) if pick < 0.3 \
            else out[k]
    return out.reshape(shape)


@pytest.mark.parametrize("distinct", [1, 7, 300, 20_000])
def test_factorize_and_object_ids_give_what_numpy_unique_and_id_give(distinct):
    from golemm_verify.core.arithmetic import distinct_objects, factorize, object_ids

    rng = np.random.default_rng(distinct)
    table = to_fraction_array(rng.integers(0, distinct, size=50_000), 3)
    ids = object_ids(table.ravel())
    assert ids.tolist() == [id(x) for x in table.ravel()]
    keys, inverse = factorize(ids)
    unique_keys, unique_inverse = np.unique(ids, return_inverse=True)
    assert keys.tolist() == unique_keys.tolist() and inverse.tolist() == unique_inverse.ravel().tolist()
    objects, where = distinct_objects(table)
    assert all(objects[where[k]] is x for k, x in enumerate(table.ravel()))


@pytest.mark.parametrize("seed", range(4))
def test_order_keys_order_entries_as_python_compares_them(seed):
    from golemm_verify.core.arithmetic import order_keys

    values = _with_infinities(random.Random(seed), (40,))
    keys, finite, den = order_keys(values)
    for x, kx in zip(values, keys, strict=True):
        for y, ky in zip(values, keys, strict=True):
            assert (x < y, x == y) == (kx < ky, kx == ky)
    assert finite.tolist() == [not (isinstance(x, float)) for x in values]
    assert all(Fraction(int(k), den) == x for k, x, f in zip(keys, values, finite, strict=True) if f)
    assert order_keys(np.array([Fraction(1), float("nan")], dtype=object)) is None


@pytest.mark.parametrize("seed", range(4))
def test_exact_extremes_pick_what_numpy_picks(seed):
    from golemm_verify.core.arithmetic import exact_max, masked_extreme

    rng = random.Random(seed)
    values = _with_infinities(rng, (3, 5, 4))
    for axis in (0, 1, 2):
        assert exact_max(values, axis).tolist() == values.max(axis=axis).tolist()
    assert exact_max(values, -1, keepdims=True).tolist() == values.max(axis=-1, keepdims=True).tolist()
    mask = np.array([[[rng.random() < 0.5 for _ in range(4)] for _ in range(5)] for _ in range(3)])
    mask[0, :, 0] = False
    for largest, fill in ((True, float("-inf")), (False, float("inf"))):
        expected = np.where(mask, values, fill)
        expected = expected.max(axis=1) if largest else expected.min(axis=1)
        got = masked_extreme(values, mask, 1, largest=largest)
        assert got.tolist() == expected.tolist()
        assert [type(x) for x in got.ravel()] == [type(x) for x in expected.ravel()]


@pytest.mark.parametrize("relation", sorted(RELATIONS))
@pytest.mark.parametrize("seed", range(4))
def test_compare_arrays_with_infinities_agrees_with_entry_by_entry(relation, seed):
    from golemm_verify.claims.named import named_context
    from golemm_verify.instances.named import named_for

    ctx = named_context(named_for("general")[0])
    rng = random.Random(seed)
    left, right = _with_infinities(rng, (4, 5)), _with_infinities(rng, (4, 5))
    if seed % 2:
        right = left.copy()
    verdict = compare_arrays("x", ctx, left, right, left_name="L", right_name="R", axes=("s", "a"),
                             relation=relation)
    pairs = [(left[s, a], right[s, a], (s, a)) for s in range(4) for a in range(5)]
    ok = [RELATIONS[relation](x, y) for x, y, _ in pairs]
    diffs = [x - y for x, y, _ in pairs if not isinstance(x, float) and not isinstance(y, float)]
    slack = [-abs(d) for d in diffs] if relation == "==" else ([-d for d in diffs] if "<" in relation else diffs)
    assert verdict.holds == all(ok) and verdict.checked == 20
    assert verdict.margin == (min(slack) if slack else None)
    if not all(ok):
        assert verdict.witness.indices == dict(zip(("s", "a"), pairs[ok.index(False)][2], strict=True))


def test_a_worlds_memo_is_shared_by_derived_contexts_and_skipped_for_planted_pieces():
    from golemm_verify.claims.named import named_context
    from golemm_verify.instances.named import named_for

    ctx = named_context(named_for("general")[0])
    low = ctx.replace(penalty_override=ctx.bounds.r_min)
    assert low.shared is ctx.shared and low.wvf is not ctx.wvf  # another penalty: another solve
    assert ctx.replace(d_reading=ctx.d_reading).wvf is ctx.wvf  # the same inputs: one solve
    planted = ctx.with_override(wvf="planted")
    assert planted.wvf == "planted" and ctx.replace().wvf is ctx.wvf
