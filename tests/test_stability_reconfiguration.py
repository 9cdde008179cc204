"""Stability certificates of reconfiguration (Sections 6.3, 9.3): the frozen Hurwitz
interval, Rosenbrock's test (Eq. 6.19-6.24), the certificate of a profile."""

import math

import numpy as np
import pytest
import sympy
from scipy.optimize import brentq

from coulomb_tether.configurations import get_configuration
from coulomb_tether.profiles import Profile
from coulomb_tether.stability import reconfiguration as rc

OMEGA = 7.2915e-5
CASES = {   # Sections 6.3, 9.3.1, 9.3.2 (with K3~ = alpha sqrt(K1~ - 1))
    "radial-12": ("radial", {"C1": 12.0, "C2": 1.4 * math.sqrt(3.0)}),
    "radial-14": ("radial", {"C1": 14.0, "C2": 0.9 * math.sqrt(5.0)}),
    "radial-10": ("radial", {"C1": 10.0, "C2": 1.0}),
    "along-track": ("along-track", {"C1": 2.97, "C2": 1.8 * math.sqrt(2.97), "K1": 6.0,
                                    "K2": 2.0}),
    "orbit-normal": ("orbit-normal", {"C1": 0.0, "C2": 2 * math.sqrt(3.0), "K1": 2.7,
                                      "K2": 5.0, "K3": 3.6 * math.sqrt(1.7)}),
}


def _case(key):
    name, g = CASES[key]
    return get_configuration(name), g


def test_characteristic_polynomials_are_eq_6_18_9_21_and_9_23_with_the_erratum():
    k, lam = sympy.symbols("k lambda")
    c = get_configuration("radial")
    g = {n: sympy.Symbol(n) for n in c.gain_names}
    C1, C2 = g["C1"], g["C2"]
    eq618 = [1, C2 + 2 * k, C1 + 2 * C2 * k - 2, 3 * C2 - 22 * k + 2 * C1 * k, 3 * (C1 - 9)]
    assert [sympy.expand(a - b) for a, b in zip(rc.frozen_char_poly(c, g, k), eq618)] == [0] * 5
    c = get_configuration("along-track")
    g = {n: sympy.Symbol(n) for n in c.gain_names}
    C1, C2, K1 = g["C1"], g["C2"], g["K1"]
    eq921 = [1, C2 + 2 * k, C1 + K1 + 2 * k * C2 + 1, C2 * K1 - 3 * C2 + 2 * k * C1 - 4 * k,
             -3 * C1 + C1 * K1]
    assert [sympy.expand(a - b) for a, b in zip(rc.frozen_char_poly(c, g, k), eq921)] == [0] * 5
    c = get_configuration("orbit-normal")
    g = {n: sympy.Symbol(n) for n in c.gain_names}
    K1, K2, K3 = g["K1"], g["K2"], g["K3"]
    eq923 = [1, K3 + 4 * k, K1 + K2 + 2 * k * K3 + 4 * k**2 - 1,
             -4 * K3 + K2 * K3 + 2 * k * K2 + 2 * k * K1 - 2 * k,
             4 - 4 * K1 + K1 * K2 - K2 + 4 * k**2]          # + 4 k^2: the erratum
    assert [sympy.expand(a - b) for a, b in zip(rc.frozen_char_poly(c, g, k), eq923)] == [0] * 5


@pytest.mark.parametrize("key", list(CASES))
def test_polynomial_depends_on_k_only(key):
    config, g = _case(key)
    for L in (10.0, 40.0):
        for k in (-0.3, 0.05, 0.7):
            A = config.linear_model(L, g, k * L).A[:4, :4]
            assert np.poly(A) == pytest.approx(rc.frozen_char_poly(config, g, k), abs=1e-10)


def _max_re(config, g, k):
    return float(np.roots(rc.frozen_char_poly(config, g, k)).real.max())


@pytest.mark.parametrize("key", list(CASES))
def test_hurwitz_interval_against_eigenvalues(key):
    config, g = _case(key)
    lo, hi = rc.hurwitz_interval(config, g)
    ks = np.linspace(-3.0, 3.0, 6001)
    stable = np.array([_max_re(config, g, k) < 0 for k in ks])
    # the connected stable run through k = 0, from the eigenvalues
    i0 = int(np.argmin(np.abs(ks)))
    left = i0
    while left > 0 and stable[left - 1]:
        left -= 1
    right = i0
    while right < ks.size - 1 and stable[right + 1]:
        right += 1
    step = ks[1] - ks[0]
    for bound, edge, end in ((lo, left, 0), (hi, right, ks.size - 1)):
        if bound is None:
            assert edge == end                       # stable up to |k| = 3
        else:
            assert abs(ks[edge] - bound) <= step
            # exact: the eigenvalues cross the axis there
            exact = brentq(lambda k: _max_re(config, g, k), bound - 1e-3, bound + 1e-3,
                           xtol=1e-14)
            assert bound == pytest.approx(exact, abs=1e-9)


def test_hurwitz_region_against_eigenvalues_on_a_grid():
    config = get_configuration("radial")
    k = np.linspace(-1.5, 1.5, 61)
    alpha = np.linspace(0.1, 3.0, 30)
    g_fn = lambda a: {"C1": 12.0, "C2": a * math.sqrt(3.0)}
    mask = rc.hurwitz_region(config, g_fn, k, alpha)
    mismatches = 0
    for i, a in enumerate(alpha):
        for j, kv in enumerate(k):
            m = _max_re(config, g_fn(a), kv)
            if abs(m) > 1e-6 and (m < 0) != mask[i, j]:
                mismatches += 1
    assert mismatches == 0
    assert 0 < mask.sum() < mask.size


def test_hurwitz_shapes_quoted_in_sections_6_3_and_9_3():
    # C1~ > 10: no bound when expanding, a tight one when contracting; C1~ = 10 bounded
    for key in ("radial-12", "radial-14", "along-track"):
        lo, hi = rc.hurwitz_interval(*_case(key))
        assert hi is None and -1.0 < lo < 0.0
    lo, hi = rc.hurwitz_interval(*_case("radial-10"))
    assert lo < 0.0 < hi < math.inf
    # gains that fail at k = 0 have no interval
    assert rc.hurwitz_interval(get_configuration("radial"), {"C1": 8.0, "C2": 1.0}) is None


def _brute_margin(config, g, k, h=1e-6):
    """max eig(S A_c^T + A_c S + k^2 dS/dk) with dS/dk by finite differences of S."""
    def S(kv):
        lam = np.linalg.eigvals(_companion(config, g, kv))
        H = np.vander(lam, 4, increasing=True).T
        return (H @ H.conj().T).real

    Ac = _companion(config, g, k)
    dS = (S(k + h) - S(k - h)) / (2 * h)
    R = S(k) @ Ac.T + Ac @ S(k) + k * k * dS
    return float(np.linalg.eigvalsh(0.5 * (R + R.T))[-1])


def _companion(config, g, k):
    a = rc.frozen_char_poly(config, g, k)
    Ac = np.diag(np.ones(3), 1)
    Ac[-1] = -a[:0:-1]
    return Ac


@pytest.mark.parametrize("key", list(CASES))
def test_rosenbrock_interval_against_brute_force(key):
    config, g = _case(key)
    lo, hi = rc.rosenbrock_interval(config, g)
    hlo, hhi = rc.hurwitz_interval(config, g)
    ks = np.linspace(-2.0, 2.0, 4001)
    step = ks[1] - ks[0]
    inside_h = np.array([(hlo is None or hlo < k) and (hhi is None or k < hhi) for k in ks])
    ok = np.array([inside_h[i] and _brute_margin(config, g, k) < 0 for i, k in enumerate(ks)])
    i0 = int(np.argmin(np.abs(ks)))
    assert ok[i0]
    left = i0
    while left > 0 and ok[left - 1]:
        left -= 1
    right = i0
    while right < ks.size - 1 and ok[right + 1]:
        right += 1
    assert lo is not None and hi is not None
    assert abs(ks[left] - lo) <= step and abs(ks[right] - hi) <= step
    # inside the Hurwitz interval, and the test is the stronger one
    assert (hlo is None or hlo <= lo) and (hhi is None or hi <= hhi)
    # the analytic S' agrees with the finite-difference one
    for k in (lo / 2, hi / 2):
        assert rc.rosenbrock_margin(config, g, k) == pytest.approx(
            _brute_margin(config, g, k), rel=1e-5)


def test_rosenbrock_shapes_quoted_in_sections_6_3_and_6_5():
    # contraction is the harder direction (Sec. 6.5), for both gain sets of Fig. 6.4
    for key in ("radial-12", "radial-14"):
        lo, hi = rc.rosenbrock_interval(*_case(key))
        assert -hi < lo < 0.0 < hi
    assert rc.KULLA == 0.75


def _ramp(l0, l1, days):
    return Profile("ramp", l0, l1, 0.0, days * 86400.0)


def test_certificate_of_the_section_6_4_manoeuvres():
    config, g = _case("radial-12")
    rate = 10.0 / (1.8 * 86400.0) / OMEGA                        # 0.882 m/rad
    c = rc.certify(config, g, _ramp(25.0, 35.0, 1.8), OMEGA)
    # the profile also visits k = 0 before and after the ramp
    assert c.profile_k == pytest.approx((0.0, rate / 25.0), rel=1e-3)
    assert c.certified
    c = rc.certify(config, g, _ramp(25.0, 15.0, 1.8), OMEGA)
    assert c.profile_k == pytest.approx((-rate / 15.0, 0.0), rel=1e-3)
    assert c.certified
    # 10 m in one hour of contraction: k = -2.5 per radian, beyond both bounds
    c = rc.certify(config, g, _ramp(25.0, 15.0, 1.0 / 24.0), OMEGA)
    assert c.profile_k[0] < c.hurwitz_k[0] and not c.certified
    d = c.to_dict()
    assert set(d) == {"hurwitz_k", "rosenbrock_k", "profile_k", "certified"}
    assert d["hurwitz_k"][1] is None
    constant = rc.certify(config, g, Profile("constant", 25.0, 25.0), OMEGA)
    assert constant.profile_k == (0.0, 0.0) and constant.certified


def test_analyze_carries_the_certificate_and_sigma_min():
    from coulomb_tether.analysis import analyze, transition_limits

    d = analyze("radial-regulation").to_dict()
    assert d["profile_k"] == [0.0, 0.0] and d["certified"] is True
    assert d["hurwitz_k"] == list(rc.hurwitz_interval(
        get_configuration("radial"), d["gains"]))
    assert "sigma_min" not in d
    # Eq. 8.10 with the quoted numbers (Sec. 8.2): 6.1905 s at 25 m, 10.70 s at 35 m
    s = transition_limits(_ramp(25.0, 35.0, 1.8), 150.0, 150.0, OMEGA, 5e-6)
    assert s["start"] == pytest.approx(6.1905, abs=2e-4)
    assert round(s["end"], 2) == 10.70
