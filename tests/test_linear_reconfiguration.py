"""Linear models along a moving reference (Eq. 6.12-6.13, 9.10, 9.18-9.19) and the
steady-state offsets -A^-1 d (Eq. 6.14, 9.20 as re-derived)."""

import math

import numpy as np
import pytest
import sympy
from scipy.integrate import solve_ivp

from coulomb_tether.configurations import get_configuration
from coulomb_tether.configurations.base import (cartesian_from_spherical, charge_unit,
                                                disturbance,
                                                second_derivative_from_cartesian,
                                                steady_state_offsets)

GAINS = {
    "radial": {"C1": 12.0, "C2": 1.4 * math.sqrt(3.0)},
    "along-track": {"C1": 2.97, "C2": 1.8 * math.sqrt(2.97), "K1": 6.0, "K2": 2.0},
    "orbit-normal": {"C1": 0.0, "C2": 2.0 * math.sqrt(3.0), "K1": 2.7, "K2": 5.0,
                     "K3": 3.6 * math.sqrt(1.7)},
}


def nonlinear_rhs(config, g, l_ref, rate, accel, x):
    """Deviation dynamics from the exact relative motion (tau = Omega t).

    Independent of the linear entries: the Hill-frame relative acceleration
    ``(2 y' + 3 x, -2 x', -z)`` plus the Coulomb term ``qhat r / L^3`` with the charge
    law ``qhat = qhat_ref(L_ref) + L_ref^2 (-C1~ dL - C2~ dL')`` (Eq. 6.9, 9.5, 9.15) and
    the configuration's compiled thrust law with ``l_ref = L_ref(tau)`` (Eq. 9.6-9.7,
    9.16-9.17), mapped onto (L, angles) by the exact kinematics.
    """
    v = dict(zip(config.states, x))
    a1, a2 = config.angles
    q = np.array([l_ref + v["dL"], v[a1], v[a2]])
    qd = np.array([rate + v["dL'"], v[a1 + "'"], v[a2 + "'"]])
    r, rd = cartesian_from_spherical(config, q, qd)
    L = np.linalg.norm(r)
    acc = np.array([2 * rd[1] + 3 * r[0], -2 * rd[0], -r[2]])
    qhat = (config.q_ref(1.0, 1.0, l_ref, 1.0, 1.0) / charge_unit(1.0, 1.0, 1.0, 1.0, 1.0)
            + l_ref**2 * (-g["C1"] * v["dL"] - g["C2"] * v["dL'"]))
    acc = acc + qhat * r / L**3
    if config.name == "along-track":
        acc = acc + np.array(config.thrust_law(*r, *rd, l_ref, g["K1"], g["K2"]))
    elif config.name == "orbit-normal":
        acc = acc + np.array(config.thrust_law(*r, *rd, l_ref, g["K1"], g["K2"], g["K3"]))
    qdd = second_derivative_from_cartesian(config, q, qd, acc)
    out = {"dL": v["dL'"], "dL'": qdd[0] - accel, a1: v[a1 + "'"], a1 + "'": qdd[1],
           a2: v[a2 + "'"], a2 + "'": qdd[2]}
    return np.array([out[s] for s in config.states])


@pytest.mark.parametrize("name", list(GAINS))
@pytest.mark.parametrize("l_ref, rate, accel", [(25.0, 0.88, 0.0), (15.0, -0.88, 0.02),
                                                (35.0, 3.0, -0.3)])
def test_linear_model_is_the_jacobian_along_a_moving_reference(name, l_ref, rate, accel):
    config, g = get_configuration(name), GAINS[name]
    h = 1e-6
    J = np.zeros((6, 6))
    for j in range(6):
        e = np.zeros(6)
        e[j] = h
        J[:, j] = (nonlinear_rhs(config, g, l_ref, rate, accel, e)
                   - nonlinear_rhs(config, g, l_ref, rate, accel, -e)) / (2 * h)
    A = config.linear_model(l_ref, g, rate).A
    assert np.abs(J - A).max() < 1e-6 * max(1.0, np.abs(A).max())   # measured 5e-8
    d0 = nonlinear_rhs(config, g, l_ref, rate, accel, np.zeros(6))
    assert disturbance(config, l_ref, rate, accel) == pytest.approx(d0, abs=1e-12)
    # and the rate terms really are there: the frozen model differs from regulation
    assert np.abs(A - config.linear_model(l_ref, g).A).max() > 0.01 * abs(rate) / l_ref


def test_matrices_are_the_printed_ones_with_the_errata():
    L, Lp, Lpp = sympy.symbols("L_ref Lp Lpp", positive=True)
    k = Lp / L
    # radial, Eq. 6.13 (and 6.12a for theta)
    c = get_configuration("radial")
    g = {n: sympy.Symbol(n) for n in c.gain_names}
    A0, B, K = (sympy.Matrix(m) for m in c.linear_entries(L, g, Lp))
    A = A0 + B * K
    printed = sympy.Matrix([[0, 1, 0, 0], [-3, -2 * k, 2 * Lp / L**2, -2 / L],
                            [0, 0, 0, 1], [0, 2 * L, 9 - g["C1"], -g["C2"]]])
    assert sympy.simplify(A[:4, :4] - printed) == sympy.zeros(4, 4)
    assert sympy.simplify(A[5, 4:] - sympy.Matrix([[-4, -2 * k]])) == sympy.zeros(1, 2)
    assert sympy.Matrix(c.disturbance_entries(L, Lp, Lpp)) == sympy.Matrix(
        [0, -2 * k, 0, -Lpp, 0, 0])
    # along-track, Eq. 9.19 (the L_ref^2 of the matrix, not Eq. 9.10b's L_ref) and 9.10a
    c = get_configuration("along-track")
    g = {n: sympy.Symbol(n) for n in c.gain_names}
    A0, B, K = (sympy.Matrix(m) for m in c.linear_entries(L, g, Lp))
    A = A0 + B * K
    printed = sympy.Matrix([[0, 1, 0, 0], [3 - g["K1"], -2 * k, 2 * Lp / L**2, -2 / L],
                            [0, 0, 0, 1], [0, 2 * L, -g["C1"], -g["C2"]]])
    assert sympy.simplify(A[:4, :4] - printed) == sympy.zeros(4, 4)
    assert sympy.simplify(A[5, 4:] - sympy.Matrix([[-1, -2 * k - g["K2"]]])) == \
        sympy.zeros(1, 2)
    assert sympy.Matrix(c.disturbance_entries(L, Lp, Lpp)) == sympy.Matrix(
        [0, -2 * k, 0, -Lpp, 0, 0])
    # orbit-normal, Eq. 9.22 and 9.18c
    c = get_configuration("orbit-normal")
    g = {n: sympy.Symbol(n) for n in c.gain_names}
    A0, B, K = (sympy.Matrix(m) for m in c.linear_entries(L, g, Lp))
    A = A0 + B * K
    printed = sympy.Matrix([[0, 1, 0, 0], [1 - g["K1"], -(g["K3"] + 2 * k), 2 * k, 2],
                            [0, 0, 0, 1], [-2 * k, -2, 4 - g["K2"], -2 * k]])
    assert sympy.simplify(A[:4, :4] - printed) == sympy.zeros(4, 4)
    assert sympy.simplify(A[5, 4:] - sympy.Matrix([[-3 - g["C1"], -g["C2"]]])) == \
        sympy.zeros(1, 2)
    assert sympy.Matrix(c.disturbance_entries(L, Lp, Lpp)) == sympy.Matrix(
        [0, 0, 0, 0, 0, -Lpp])


@pytest.mark.parametrize("name", list(GAINS))
def test_zero_rate_is_the_regulation_model(name):
    config = get_configuration(name)
    L = sympy.Symbol("L_ref", positive=True)
    g = {n: sympy.Symbol(n) for n in config.gain_names}
    for a, b in zip(config.linear_entries(L, g), config.linear_entries(L, g, 0.0)):
        assert sympy.Matrix(a) == sympy.Matrix(b)


@pytest.mark.parametrize("l_ref, rate, accel", [(25.0, 0.88185, 0.0), (25.0, 0.88185, 0.04),
                                                (15.0, -0.88185, -0.01), (30.0, 2.0, 0.3)])
def test_offsets_closed_forms(l_ref, rate, accel):
    k = rate / l_ref
    g = GAINS["radial"]
    off = steady_state_offsets(get_configuration("radial"), l_ref, g, rate, accel)
    c1 = g["C1"]
    assert off["dL"] == pytest.approx(-accel / (c1 - 9), rel=1e-13, abs=1e-15)
    assert off["psi"] == pytest.approx(-2 * k / 3 - 2 * k * accel / (3 * l_ref * (c1 - 9)),
                                       rel=1e-13)
    assert off["theta"] == 0.0
    g = GAINS["along-track"]
    off = steady_state_offsets(get_configuration("along-track"), l_ref, g, rate, accel)
    c1, k1 = g["C1"], g["K1"]
    assert off["dL"] == pytest.approx(-accel / c1, rel=1e-13, abs=1e-15)
    assert off["psi"] == pytest.approx(
        -2 * k / (k1 - 3) - 2 * k * accel / (l_ref * c1 * (k1 - 3)), rel=1e-13)
    assert off["phi"] == 0.0
    g = GAINS["orbit-normal"]
    off = steady_state_offsets(get_configuration("orbit-normal"), l_ref, g, rate, accel)
    assert off["dL"] == pytest.approx(-accel / (3 + g["C1"]), rel=1e-13, abs=1e-15)
    assert off["theta"] == 0.0 and off["phi"] == 0.0


def test_constant_rate_offset_is_the_order_quoted_in_section_6_4():
    # 10 m in 1.8 days at 25 m: "order of 1e-2 rad" for psi, no dL offset
    rate = 10.0 / (1.8 * 86400.0) / 7.2915e-5
    off = steady_state_offsets(get_configuration("radial"), 25.0, GAINS["radial"], rate)
    assert round(off["psi"], 4) == -0.0235 and off["dL"] == 0.0


def test_printed_eq_6_14_disagrees_with_its_matrix():
    # Eq. 6.14 prints dL_off = +L''/(3 C1~ - 9); the matrix of Eq. 6.13 gives -L''/(C1~ - 9)
    accel = 0.05
    off = steady_state_offsets(get_configuration("radial"), 25.0, GAINS["radial"], 0.88, accel)
    assert off["dL"] != pytest.approx(accel / (3 * 12.0 - 9), rel=0.1)


def _ltv(config, g, c, l0=25.0, v0=0.88):
    """The LTV linear system along ``L_ref = l0 + v0 tau + c tau^2 / 2`` (m, m/rad)."""
    def ref(tau):
        return l0 + v0 * tau + 0.5 * c * tau**2, v0 + c * tau, c

    def frozen(tau):
        L, Lp, Lpp = ref(tau)
        return config.linear_model(L, g, Lp).A, disturbance(config, L, Lp, Lpp)

    def lagged(n, tau, h=1e-2):
        # the adiabatic series: x_0 = -A^-1 d, x_n = -A^-1 (d - x_{n-1}')
        A, d = frozen(tau)
        if n == 0:
            return -np.linalg.solve(A, d)
        drift = (lagged(n - 1, tau + h) - lagged(n - 1, tau - h)) / (2 * h)
        return -np.linalg.solve(A, d - drift)

    def f(tau, x):
        A, d = frozen(tau)
        return A @ x + d

    return ref, lagged, f


@pytest.mark.parametrize("name", list(GAINS))
@pytest.mark.parametrize("c", [0.0, 0.02])          # L''_ref, m/rad^2: a ramp, a parabola
def test_offsets_follow_the_simulated_ltv_system(name, c):
    """x' = A(tau) x + d(tau) along a ramp and a parabolic L_ref settles onto the offsets
    -A^-1 d (the angles directly) plus the adiabatic lag of their slow drift."""
    config, g = get_configuration(name), GAINS[name]
    ref, lagged, f = _ltv(config, g, c)
    taus = np.linspace(10.0, 40.0, 7)
    # start on the lagged offsets, so that no transient (slowest decay 0.34) is left
    sol = solve_ivp(f, (0.0, 40.0), lagged(3, 0.0), method="DOP853", rtol=1e-12,
                    atol=1e-14, t_eval=taus)
    assert sol.success
    worst_angle, worst = 0.0, [0.0] * 4
    for tau, x in zip(taus, sol.y.T):
        L, Lp, Lpp = ref(tau)
        off = steady_state_offsets(config, L, g, Lp, Lpp)
        assert lagged(0, tau)[[config.states.index(n) for n in off]] == \
            pytest.approx(list(off.values()), rel=1e-14, abs=1e-18)
        for key in config.angles:
            i = config.states.index(key)
            if off[key] == 0.0:
                assert abs(x[i]) < 1e-12
            else:
                worst_angle = max(worst_angle, abs(x[i] / off[key] - 1))
        for n in range(4):
            xn = lagged(n, tau)
            worst[n] = max(worst[n], np.abs(x - xn).max() / (np.abs(xn).max() or 1.0))
    assert worst_angle < 5e-3                     # measured <= 7e-4
    if name == "orbit-normal":                    # dL only, forced by the constant L''
        assert worst[3] < 1e-9
        return
    # each order of the lag gains a factor of ten: the drift is what is left over
    assert worst[0] > 0.3                         # dL: 0.5-0.6 (the lag dominates it)
    assert worst[1] < 3e-2 and worst[2] < 3e-3 and worst[3] < 5e-4   # measured 1.6e-2,
    # 1.2e-3, 1.3e-4


def test_a_ramp_leaves_a_small_dl_offset():
    """Along a constant-rate ramp psi_off = -2k/3 drifts (k' = -k^2), and the 2 L_ref psi'
    coupling turns that drift into dL = 4 L'_ref k / (3 (C1~ - 9)) (radial): 1.4 cm at
    25 m for 10 m in 1.8 days, where Sec. 6.4 says there is no dL offset."""
    config, g = get_configuration("radial"), GAINS["radial"]
    v0 = 10.0 / (1.8 * 86400.0) / 7.2915e-5
    ref, lagged, f = _ltv(config, g, 0.0, v0=v0)
    tau = 20.0
    sol = solve_ivp(f, (0.0, tau), lagged(3, 0.0), method="DOP853", rtol=1e-12, atol=1e-14)
    L, Lp, _ = ref(tau)
    k = Lp / L
    print(sol.y[2, -1], 4 * Lp * k / (3 * (g["C1"] - 9)))
    assert sol.y[2, -1] == pytest.approx(4 * Lp * k / (3 * (g["C1"] - 9)), rel=0.03)     # measured 1.6e-2
    assert steady_state_offsets(config, L, g, Lp)["dL"] == 0.0
    assert 4 * v0 * (v0 / 25.0) / (3 * (g["C1"] - 9)) == pytest.approx(0.0138, abs=1e-4)
