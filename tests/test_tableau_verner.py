"""Verner's 9(8) pair of the engine against the order conditions and a closed form.

The order conditions are derived here from the rooted trees (Butcher): for every tree
t with rho(t) <= p nodes, sum_i b_i Phi_i(t) = 1 / gamma(t), where Phi_i of a tree
whose root has subtrees t_1..t_m is prod_k (sum_j a_ij Phi_j(t_k)). They are checked
in 60-digit arithmetic (mpmath) on the published decimal strings of
:mod:`coulomb_tether.dynamics.tableaus`, so a wrong or mistyped digit anywhere fails.
"""

from fractions import Fraction
from functools import lru_cache

import mpmath as mp
import numpy as np
import pytest
from numpy.polynomial import chebyshev
from scipy.linalg import expm

from coulomb_tether.dynamics import engine, tableaus
from coulomb_tether.dynamics.equations import MODELS, linear_params

DPS = 60


@lru_cache(None)
def trees(order):
    """All rooted trees with ``order`` nodes, each a sorted tuple of its subtrees."""
    if order == 1:
        return ((),)
    found = set()

    def extend(left, smallest, children):
        if left == 0:
            found.add(tuple(sorted(children)))
            return
        for k in range(1, left + 1):
            for t in trees(k):
                if smallest is None or (k, t) <= smallest:
                    extend(left - k, (k, t), children + [t])

    extend(order - 1, None, [])
    return tuple(sorted(found))


def nodes(t):
    return 1 + sum(nodes(s) for s in t)


def gamma(t):
    g = nodes(t)
    for s in t:
        g *= gamma(s)
    return g


@pytest.fixture(scope="module")
def table():
    with mp.workdps(DPS):
        n = tableaus.N_STAGES_DENSE
        a = [[mp.mpf(0)] * n for _ in range(n)]
        for i, row in tableaus.A.items():
            for j, v in row.items():
                a[i][j] = mp.mpf(v)
        b = [mp.mpf(0)] * n
        for i, v in tableaus.B.items():
            b[i] = mp.mpf(v)
        bhat = list(b)
        for i, v in tableaus.B_HAT_MINUS_B.items():
            bhat[i] += mp.mpf(v)
        p = [[mp.mpf(0)] * tableaus.DENSE_DEGREE for _ in range(n)]
        for i, row in tableaus.P.items():
            p[i] = [mp.mpf(v) for v in row]
        cache = {}

        def phi(t):
            if t not in cache:
                v = [mp.mpf(1)] * n
                for s in t:
                    ps = phi(s)
                    v = [v[i] * mp.fsum(a[i][j] * ps[j] for j in range(i)) for i in range(n)]
                cache[t] = v
            return cache[t]

        yield dict(a=a, b=b, bhat=bhat, p=p, c=[mp.mpf(v) for v in tableaus.C], phi=phi)


def _residuals(weights, phi, orders):
    with mp.workdps(DPS):
        return {t: mp.fsum(w * f for w, f in zip(weights, phi(t))) - mp.mpf(1) / gamma(t)
                for q in orders for t in trees(q)}


def test_tree_count():
    # 1, 1, 2, 4, 9, 20, 48, 115, 286 (OEIS A000081): 486 conditions up to order 9
    assert [len(trees(q)) for q in range(1, 10)] == [1, 1, 2, 4, 9, 20, 48, 115, 286]


def test_rows_sum_to_the_nodes(table):
    with mp.workdps(DPS):
        worst = max(abs(mp.fsum(row) - c) for row, c in zip(table["a"], table["c"]))
    assert worst < 1e-38                    # the 40-digit table: measured 2.0e-39
    assert all(table["a"][16][j] == table["b"][j] for j in range(16))   # stage 16: y_new


def test_solution_satisfies_every_condition_up_to_order_9(table):
    res = _residuals(table["b"], table["phi"], range(1, 10))
    assert len(res) == 486
    assert max(abs(r) for r in res.values()) < 1e-38             # measured 3.2e-40


def test_embedded_solution_is_of_order_8_exactly(table):
    res8 = _residuals(table["bhat"], table["phi"], range(1, 9))
    assert max(abs(r) for r in res8.values()) < 1e-38            # measured 7.8e-40
    res9 = _residuals(table["bhat"], table["phi"], [9])
    assert max(abs(r) for r in res9.values()) > 1e-6             # measured 1.4e-5


def test_interpolant_is_of_order_8_and_ends_on_the_solution(table):
    """b_i(theta) = sum_j p_ij theta^j satisfies sum_i b_i(theta) Phi_i(t) =
    theta^rho(t) / gamma(t) for every tree up to order 8: power by power."""
    p, phi = table["p"], table["phi"]
    worst = 0
    with mp.workdps(DPS):
        for q in range(1, 9):
            for t in trees(q):
                f = phi(t)
                for j in range(tableaus.DENSE_DEGREE):
                    r = mp.fsum(p[i][j] * f[i] for i in range(len(f)))
                    worst = max(worst, abs(r - (mp.mpf(1) / gamma(t) if j + 1 == q else 0)))
        at_one = max(abs(mp.fsum(p[i]) - table["b"][i]) for i in range(len(p)))
    # the interpolant's weights reach 6,500 with 40 digits: measured 7.6e-36, 7.0e-36
    assert worst < 1e-34 and at_one < 1e-34


def test_engine_arrays_are_the_table_rounded_once():
    a, c, b, e, q = tableaus.verner98()
    assert np.array_equal(engine.A, a) and np.array_equal(engine.Q, q)
    for i, row in tableaus.A.items():
        for j, v in row.items():
            assert a[i, j] == float(v)
    # Chebyshev weights: the power-basis polynomial of the table, exactly, then rounded
    for i, row in tableaus.P.items():
        for theta in (Fraction(0), Fraction(1, 3), Fraction(7, 10), Fraction(1)):
            exact = sum(Fraction(v) * theta ** (j + 1) for j, v in enumerate(row))
            got = chebyshev.chebval(float(2 * theta - 1), q[i])
            assert abs(got - float(exact)) <= 4e-16, (i, theta)    # a few ulps of 1
    assert np.abs(q).max() < 1.0                   # measured 0.56 (power basis: 6,500)


def _fixed_step_errors(M, y0, T, steps):
    """Global error at T and the interpolant's largest local error (against the exact
    flow from each step's start), fixed steps h = T / N, with the engine's arrays."""
    A, C, Q = engine.A, engine.C, engine.Q
    ns, nd = tableaus.N_STAGES, tableaus.N_STAGES_DENSE
    glob, dense = [], []
    for N in steps:
        h = T / N
        y = y0.copy()
        worst = 0.0
        for k in range(N):
            K = np.zeros((nd, y.size))
            for s in range(nd):
                K[s] = M @ (y + h * A[s, :s] @ K[:s])
            x = 0.37                                   # a sample inside every step
            y_mid = y + h * chebyshev.chebval(2 * x - 1, Q.T) @ K
            # the interpolant's own (local) error: from this step's start
            worst = max(worst, np.abs(y_mid - expm(M * x * h) @ y).max())
            y = y + h * A[ns, :ns] @ K[:ns]
        glob.append(np.abs(y - expm(M * T) @ y0).max())
        dense.append(worst)
    return np.array(glob), np.array(dense)


def test_order_of_convergence_on_a_linear_model_against_expm():
    """y' = M y, the closed form expm(M t) y0: the error at T falls as h^9. The
    interpolant's local error falls at least as h^9 (an 8th-order extension); on a
    linear problem only one order condition per order counts, and it falls as h^10."""
    rng = np.random.default_rng(4)
    M = rng.normal(size=(4, 4))
    M = 0.5 * (M - M.T) - 0.1 * np.eye(4)           # oscillatory, slowly damped
    y0 = rng.normal(size=4)
    # |h lambda| from 0.58 down to 0.21: the asymptotic range, above rounding
    steps = np.array([32, 45, 64, 90])
    glob, dense = _fixed_step_errors(M, y0, 8.0, steps)
    slope = -np.polyfit(np.log(steps), np.log(glob), 1)[0]
    slope_dense = -np.polyfit(np.log(steps), np.log(dense), 1)[0]
    assert 8.6 < slope < 9.7, (slope, glob)          # measured 9.54
    assert 9.0 < slope_dense < 10.7, (slope_dense, dense)  # measured 10.09


def test_engine_error_against_expm_falls_with_its_steps():
    """The compiled Runge-Kutta stepper itself on the linear model (the same kernel as
    every other model; the engine's rule gives the linear model to the Taylor series,
    so the stepper is called directly): its error against expm over its accepted
    steps falls as N^-9."""
    rng = np.random.default_rng(5)
    M = rng.normal(size=(6, 6))
    M = 0.5 * (M - M.T) - 0.05 * np.eye(6)
    y0 = rng.normal(size=6)
    tau = np.linspace(0.0, 20.0, 81)
    exact = np.array([expm(M * t) @ y0 for t in tau])
    steps, errs = [], []
    for rtol in (1e-7, 1e-8, 1e-9, 1e-10):
        out = np.empty((tau.size, 6))
        status, _, n = engine._integrate_lean(MODELS["linear"], y0, linear_params(M), tau,
                                              rtol, rtol, 0.0, 10**6, out)
        assert status == 0
        steps.append(n)
        errs.append(np.abs(out - exact).max())
    slope = -np.polyfit(np.log(steps), np.log(errs), 1)[0]
    # measured 9.95 (38 to 75 steps)
    assert 8.5 < slope < 10.8, (slope, steps, errs)
