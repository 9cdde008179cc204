"""Characteristic polynomials from the model, the Routh-Hurwitz routine, root loci."""

import numpy as np
import pytest
import sympy

from coulomb_tether.configurations import radial
from coulomb_tether.stability.polynomials import (char_poly, char_poly_symbolic,
                                                  faddeev_leverrier)
from coulomb_tether.stability.rootlocus import root_locus
from coulomb_tether.stability.routh import first_column, hurwitz


def test_symbolic_char_poly_is_eq_444():
    poly, lam, g = char_poly_symbolic(radial)
    C1, C2 = g["C1"], g["C2"]
    eq444 = lam**4 + C2 * lam**3 + (C1 - 2) * lam**2 + 3 * C2 * lam + 3 * (C1 - 9)
    assert sympy.expand(poly - eq444) == 0
    # independent of L_ref, as the dissertation notes
    assert not any(s.name == "L_ref" for s in poly.free_symbols)


def test_numeric_char_poly_is_eq_444():
    rng = np.random.default_rng(0)
    for _ in range(20):
        C1, C2, L = rng.uniform(0, 30), rng.uniform(-5, 10), rng.uniform(1, 100)
        c = char_poly(radial, L, {"C1": C1, "C2": C2})
        # measured: 1.5e-15 relative
        np.testing.assert_allclose(c, [1, C2, C1 - 2, 3 * C2, 3 * (C1 - 9)], rtol=1e-13,
                                   atol=1e-13)


def test_decoupled_theta_mode():
    # theta'' = -4 theta (Eq. 4.43a) whatever the gains; measured exact
    np.testing.assert_allclose(char_poly(radial, 25.0, {"C1": 12.0, "C2": 3.0}, block="theta"),
                               [1, 0, 4], rtol=0, atol=1e-14)


def test_faddeev_leverrier_matches_numpy_poly():
    rng = np.random.default_rng(5)
    for n in (2, 4, 6):
        A = rng.normal(size=(n, n))
        # measured: 3.2e-14 on coefficients up to 8 (n = 6)
        np.testing.assert_allclose(faddeev_leverrier(A), np.poly(A), rtol=1e-12, atol=1e-12)


def test_routh_conditions_eq_445():
    poly, lam, g = char_poly_symbolic(radial)
    col = first_column(sympy.Poly(poly, lam).all_coeffs())
    C1, C2 = g["C1"], g["C2"]
    # first column: 1, C2, C1 - 5, 12 C2 / (C1 - 5), 3 (C1 - 9)
    assert sympy.simplify(col[1] - C2) == 0
    assert sympy.simplify(col[4] - 3 * (C1 - 9)) == 0
    # all positive <=> C1 > 9 and C2 > 0 (Eq. 4.45): check on a grid of the plane
    for c1 in np.linspace(-5, 25, 31):
        for c2 in np.linspace(-3, 6, 19):
            vals = [float(v.subs({C1: c1, C2: c2})) if v.free_symbols else float(v)
                    for v in col] if c1 != 5 else None
            if vals is None:
                continue
            assert (all(v > 0 for v in vals)) == (c1 > 9 and c2 > 0)


def test_routh_verdict_agrees_with_eigenvalues_random_gains():
    rng = np.random.default_rng(42)
    verdicts = []
    for _ in range(400):
        g = {"C1": rng.uniform(-10, 40), "C2": rng.uniform(-10, 15)}
        c = char_poly(radial, 25.0, g)
        by_eig = bool(np.all(np.linalg.eigvals(radial.linear_model(25.0, g).block(
            (0, 1, 2, 3))).real < 0))
        assert hurwitz(c) == by_eig == (g["C1"] > 9 and g["C2"] > 0), g
        verdicts.append(by_eig)
    # the sample must exercise both verdicts, or the comparison proves nothing:
    # P(C1 > 9 and C2 > 0) = 31/50 * 15/25 = 0.37
    assert 100 < sum(verdicts) < 200


def test_routh_general_polynomials():
    rng = np.random.default_rng(7)
    for _ in range(300):
        n = rng.integers(1, 8)

        # real polynomial from random conjugate pairs and reals
        pairs = rng.normal(size=(n // 2, 2))
        r = list(rng.normal(size=n - 2 * (n // 2)))
        for a, b in pairs:
            r += [complex(a, b), complex(a, -b)]
        coeffs = np.real(np.poly(r))
        assert hurwitz(coeffs) == bool(np.all(np.array(r).real < 0))
    assert not hurwitz([1, 0, 4])        # marginal: zero first-column entry
    assert hurwitz([2, 3, 1])
    assert hurwitz([-1, -3, -2])         # overall sign does not matter


def test_root_locus_fig_44():
    n = np.linspace(9.001, 20, 40)
    for alpha in (2.0, 2.28):
        ds = root_locus(radial, 25.0, lambda v: dict(zip(("C1", "C2"),
                                                        radial.design_gains(v, alpha))),
                        "n", n)
        assert ds["real"].shape == (40, 4)
        assert np.all(ds["real"].values < 0)           # stable throughout n > 9
        # at n -> 9 (C1~ = 9, C2~ = 0) Eq. 4.44 is l^2 (l^2 + 7): roots 0, 0, +-i sqrt(7)
        r0 = ds["real"].values[0] + 1j * ds["imag"].values[0]
        # n = 9.001 is 1e-3 from that point (C2~ = alpha sqrt(n - 9) = 0.06-0.07):
        # measured 0.018-0.021 from +i sqrt(7), 0.021 from 0
        assert np.min(np.abs(r0 - 1j * np.sqrt(7))) < 0.03
        assert np.sort(np.abs(r0))[1] < 0.03


def test_gain_design_eq_446_447():
    assert radial.design_gains(12, 2.28) == pytest.approx((12.0, 2.28 * np.sqrt(3)), rel=1e-15)
