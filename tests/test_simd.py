"""The vector type of :mod:`coulomb_tether.dynamics.simd`: every operation, lane by lane,
gives the bits of the same operation on doubles, and the generic accessors compile one
source to both.

The scalar side of each comparison is NumPy's IEEE arithmetic (and ``math.fma``'s
emulation below, exact in integers), so the check shares no code with the vectors.
"""

import math
from fractions import Fraction

import numpy as np
import pytest
from numba import njit

from coulomb_tether.dynamics.simd import WIDTH, fma, ld, row, st, zero

_IEEE = set()


def _operands(seed, n=64):
    """Rows of WIDTH doubles of every kind: tiny, huge, negative, zero, subnormal,
    infinite, NaN."""
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((n, WIDTH)) * 10.0 ** rng.integers(-300, 300, (n, WIDTH))
    special = np.array([0.0, -0.0, np.inf, -np.inf, np.nan, 5e-324, -2.5e-310, 1.0])
    a[:special.size, :] = special[:, None]
    a[:, 0] = rng.standard_normal(n)
    return a


@njit(fastmath=_IEEE, error_model="numpy")
def _ops(A, B, out):
    """Every operation on rows of A and B: on 3-D arrays (rows, 1, WIDTH) vectors, on
    2-D ones (rows, 1) doubles, from this one source."""
    for k in range(A.shape[0]):
        a, b = ld(A, k, 0), ld(B, k, 0)
        st(out, k, 0, a + b)
        st(out, k, 1, a - b)
        st(out, k, 2, a * b)
        st(out, k, 3, a / b)
        st(out, k, 4, -a)
        st(out, k, 5, math.sqrt(a))
        st(out, k, 6, fma(a, b, ld(A, (k + 1) % A.shape[0], 0)))
        st(out, k, 7, 2.5 * a - b / 3.0 + 7)        # doubles and integers broadcast
        s = zero(A)
        s += a
        s *= b
        s -= 1.0
        s /= 3.0
        st(out, k, 8, s)
        st(out, k, 9, k + zero(A))


def _exact_fma(a, b, c):
    """a * b + c rounded once, from exact rationals (finite operands only)."""
    exact = Fraction(a) * Fraction(b) + Fraction(c)
    try:
        return float(exact)
    except OverflowError:                   # beyond the doubles: rounds to infinity
        return math.inf if exact > 0 else -math.inf


def test_every_operation_gives_each_lane_the_bits_of_the_double_operation():
    A, B = _operands(1), _operands(2)
    n = A.shape[0]
    lanes = np.zeros((n, 10, WIDTH))
    _ops(A.reshape(n, 1, WIDTH).copy(), B.reshape(n, 1, WIDTH).copy(), lanes)
    with np.errstate(all="ignore"):
        expected = [A + B, A - B, A * B, A / B, -A, np.sqrt(A), None,
                    2.5 * A - B / 3.0 + 7.0, ((0.0 + A) * B - 1.0) / 3.0,
                    np.repeat(np.arange(n, dtype=float)[:, None], WIDTH, axis=1)]
    for c, e in enumerate(expected):
        if e is not None:
            assert np.array_equal(lanes[:, c, :], e, equal_nan=True), c
    # negation flips the sign bit of zeros and NaN alike (no 0 - x)
    assert np.array_equal(np.signbit(lanes[:, 4, :]), ~np.signbit(A))
    C = np.roll(A, -1, axis=0)
    for k in range(n):
        for lane in range(WIDTH):
            a, b, c = A[k, lane], B[k, lane], C[k, lane]
            if all(math.isfinite(v) for v in (a, b, c)):
                assert lanes[k, 6, lane] == _exact_fma(a, b, c), (k, lane, a, b, c)


def test_one_source_compiles_to_doubles_and_vectors_with_the_same_bits():
    A, B = _operands(3), _operands(4)
    n = A.shape[0]
    lanes = np.zeros((n, 10, WIDTH))
    _ops(A.reshape(n, 1, WIDTH).copy(), B.reshape(n, 1, WIDTH).copy(), lanes)
    for lane in range(WIDTH):
        scalar = np.zeros((n, 10))
        _ops(A[:, lane:lane + 1].copy(), B[:, lane:lane + 1].copy(), scalar)
        assert np.array_equal(scalar, lanes[:, :, lane], equal_nan=True), lane


@njit(error_model="numpy")
def _rows(P, out):
    for r in range(P.shape[0]):
        st(out, r, 0, row(P, r) * 2.0)


def test_a_row_of_lane_parameters_loads_as_one_vector():
    P = np.arange(3 * WIDTH, dtype=float).reshape(3, WIDTH)
    out = np.zeros((3, 1, WIDTH))
    _rows(P, out)
    assert np.array_equal(out[:, 0, :], 2.0 * P)


@njit(error_model="numpy")
def _first(A):
    return ld(A, 0, 0)


def test_the_accessors_refuse_arrays_they_cannot_load():
    """A non-contiguous lanes array (3-D, or a 2-D array of parameter rows) has no
    vector of lanes in one place: typing fails rather than reading the wrong entries."""
    from numba.core.errors import TypingError

    A = np.zeros((4, 2, 2 * WIDTH))[:, :, ::2]
    with pytest.raises(TypingError):
        _first(A)
    with pytest.raises(TypingError):
        _rows(A[:, 0, :], np.zeros((4, 1, WIDTH)))
    # a 2-D array of doubles, strided, is read through its strides
    B = np.arange(24.0).reshape(4, 6)[:, ::2]
    assert _first(B[1:]) == B[1, 0]
