"""The orbit-normal configuration (Sec. 5.2.2, 5.3.2, 5.4.2): Q_ref, kinematics, the
linear model as the Jacobian of the nonlinear one, thrust geometry, Routh claims."""

import json

import numpy as np
import pytest
import sympy

from coulomb_tether import ScenarioError, constants, load_scenario, simulate
from coulomb_tether.configurations import get_configuration, orbit_normal
from coulomb_tether.configurations.base import cartesian_from_spherical
from coulomb_tether.control import thrust_feedback
from coulomb_tether.dynamics.problem import build
from coulomb_tether.dynamics.propagate import propagate
from coulomb_tether.scenario import Scenario
from coulomb_tether.stability.polynomials import char_poly, char_poly_symbolic
from coulomb_tether.stability.routh import first_column, hurwitz
from coulomb_tether.dynamics.layout import GAINS, RN

from _configuration_checks import (assert_jacobian_close, assert_unit_vector_derivatives,
                                   input_jacobian, reference_residual,
                                   spherical_rhs, state_jacobian, tidal_allowance)

OMEGA = constants.OMEGA_GEO


@pytest.fixture(scope="module")
def table52():
    return load_scenario("orbit-normal-regulation")


def test_registered():
    assert get_configuration("orbit-normal") is orbit_normal


def test_q_ref_table_52():
    # Table 5.2 (unit C^2, see docs/dissertation-notes.md): 6.9304e-13 C^2 = 0.69304 uC^2
    # five significant digits: half a unit of the last is 5e-18 C^2 (measured 4.7e-18)
    assert orbit_normal.q_ref(150.0, 150.0, 25.0, OMEGA) == pytest.approx(6.9304e-13, abs=5e-18)


@pytest.mark.parametrize("m1, m2, L", [(100.0, 400.0, 25.0), (10.0, 1000.0, 40.0)])
def test_q_ref_unequal_masses(m1, m2, L):
    expected = OMEGA**2 * L**3 / constants.K_C * m1 * m2 / (m1 + m2)     # Eq. 5.6
    assert orbit_normal.q_ref(m1, m2, L, OMEGA) == pytest.approx(expected, rel=1e-14)
    assert orbit_normal.q_ref(m1, m2, L, OMEGA) > 0          # repulsive


def test_table_52_gains(table52):
    g = orbit_normal.gains(table52.to_dict()["control"])
    assert g["C2"] == pytest.approx(2 * np.sqrt(3), rel=1e-15)
    assert (g["K1"], g["K2"]) == (2.7, 5.0)
    assert g["K3"] == pytest.approx(3.2596, abs=5e-5)         # Table 5.2
    assert orbit_normal.design_gains(2.7, 2.5)[1] == pytest.approx(g["K3"], rel=1e-15)


def test_kinematics_round_trip():
    rng = np.random.default_rng(4)
    for _ in range(50):
        L, theta, phi = rng.uniform(1, 50), rng.uniform(-3, 3), rng.uniform(-1.5, 1.5)
        r, _ = cartesian_from_spherical(orbit_normal, np.array([L, theta, phi]), np.zeros(3))
        # measured: 7e-15 on L up to 50 m
        np.testing.assert_allclose(orbit_normal.angles_from_vector(r), (L, theta, phi),
                                   rtol=1e-13, atol=1e-13)
        C = orbit_normal.dcm(theta, phi)           # [BO] = R1(phi) R2(theta)
        np.testing.assert_allclose(C @ r, [0, 0, L], rtol=0, atol=1e-13)
        np.testing.assert_allclose(C @ C.T, np.eye(3), rtol=0, atol=1e-14)


def test_unit_vector_derivatives_by_finite_differences():
    assert_unit_vector_derivatives(orbit_normal, -0.4, 0.25)


@pytest.mark.parametrize("masses", [(150.0, 150.0), (100.0, 400.0)])
@pytest.mark.parametrize("cw_limit", [False, True])
def test_linear_A_and_B_are_jacobians_of_nonlinear(table52, masses, cw_limit):
    # Eq. 5.9 derived: closed loop, open loop and inputs against finite differences
    scn = table52.replace({"craft.mass": list(masses), "control.C1": 1.5,
                           "control.K1": 3.0, "control.K3": 2.0})
    problem = build(scn)
    if cw_limit:
        problem.p[RN] = 1e14
    lin = problem.config.linear_model(problem.l0, problem.gains)
    tidal = tidal_allowance(problem)
    assert_jacobian_close(state_jacobian(problem), lin.A, problem, tidal)
    B, p_open = input_jacobian(problem)
    # inputs in m/tau^2: divided by L0 like the states
    assert_jacobian_close(B, lin.B, problem, tidal,
                          cols=np.full(len(lin.inputs), problem.l0))
    assert_jacobian_close(state_jacobian(problem, p_open), lin.A0, problem, tidal)
    # the reference is an equilibrium up to the tidal imbalance of the exact two-body
    # law (unequal masses: 5.3e-7 rad/tau^2 at GEO); round-off measured 2.5e-15
    np.testing.assert_allclose(spherical_rhs(problem, np.zeros(6)),
                               reference_residual(problem), rtol=0, atol=1e-13)


def test_thrust_is_orthogonal_to_line_of_sight_random_states(table52):
    rng = np.random.default_rng(5)
    p = build(table52).p
    for _ in range(200):
        r, v = rng.normal(size=3), rng.normal(size=3)
        a = np.array(thrust_feedback(0.0, *r, *v, p))   # constant reference: any tau
        assert abs(a @ r) <= 2e-15 * np.linalg.norm(a) * np.linalg.norm(r)   # measured 1.8e-16
        L, theta, phi = orbit_normal.angles_from_vector(r)
        C = orbit_normal.dcm(theta, phi)
        phi_rate = -(C[1] @ v) / L          # d(phi)/dtau = -(b2 . r') / L
        K1, K2, K3 = p[GAINS:GAINS + 3]
        np.testing.assert_allclose(C @ a, [-K2 * theta, K1 * phi + K3 * phi_rate, 0.0],
                                   rtol=0, atol=1e-13)           # measured 4e-15


@pytest.fixture(scope="module")
def fig58(table52):
    return simulate(table52)


def test_simulation_thrusts_and_convergence(fig58):
    ds = fig58
    assert "F1" in ds and "F2" in ds and "F3" not in ds
    t = ds.time.values
    last = t >= t[-1] - 86400
    lin, nl = ds.sel(model="linear"), ds.sel(model="nonlinear")
    # last day, measured: |dL| 3.8e-9 m linear (dL decoupled, Eq. 5.24), 5.7e-4 m
    # nonlinear (driven by the angles at second order)
    assert np.abs(lin.dL.values[last]).max() < 1e-7
    assert np.abs(nl.dL.values[last]).max() < 2e-3
    for angle in ("theta", "phi"):
        # slowest pole -0.228 Omega: a factor e^(-4.3) in 3 days; measured 1.5e-3-3.5e-3
        assert np.abs(ds[angle].values[:, last]).max() < 5e-3
    # Eq. 5.25 at t = 0: |F1| = mu_red L_ref K2 Omega^2 theta(0); the nonlinear law on
    # the exact initial geometry gives the same value (measured 2e-16)
    F1_0 = 75.0 * 25.0 * 5.0 * OMEGA**2 * 0.06
    assert float(lin.F1[0]) == pytest.approx(-F1_0, rel=1e-14)     # craft 1 along -b1
    assert float(nl.F1[0]) == pytest.approx(-F1_0, rel=1e-14)
    # charge about q_ref = sqrt(Q_ref) = 0.8325 uC, same sign on both craft (Fig. 5.8b);
    # Q = Q_ref + C2~ dL' feedback: measured 3e-6 below at the end
    q_ref = np.sqrt(orbit_normal.q_ref(150.0, 150.0, 25.0, OMEGA))
    assert float(nl.q1[-1]) == pytest.approx(q_ref, rel=3e-5)
    assert np.all(ds.q1 * ds.q2 > 0)


def test_simulated_thrust_orthogonal_to_line_of_sight(table52):
    problem = build(table52)
    y = propagate(problem)
    r, rd = y[:, 0:3] - y[:, 6:9], y[:, 3:6] - y[:, 9:12]
    a = np.array([thrust_feedback(problem.tau[k], *r[k], *rd[k], problem.p)
                  for k in range(len(r))])
    cos = np.abs((a * r).sum(1)) / (np.linalg.norm(a, axis=1) * np.linalg.norm(r, axis=1)
                                    + 1e-300)
    assert cos.max() < 1e-15        # measured 2.3e-17


def test_linear_matches_nonlinear_quadratically(table52):
    errs = []
    for eps in (0.02, 0.01):
        scn = table52.replace({"initial.dL": 0.5 * eps, "initial.theta": 0.06 * eps,
                               "initial.phi": 0.04 * eps, "simulation.duration": 86400.0})
        ds = simulate(scn)
        err = max(float(np.abs(ds[v].sel(model="nonlinear") - ds[v].sel(model="linear")).max())
                  / scale for v, scale in (("dL", 0.5), ("theta", 0.06), ("phi", 0.04)))
        errs.append(err)
        assert err < 0.03 * eps                    # measured 0.0031 eps, 0.0016 eps
    assert errs[0] / errs[1] == pytest.approx(4.0, rel=0.005)     # measured 4.0030


def test_char_poly_is_eq_528_as_corrected():
    poly, lam, g = char_poly_symbolic(orbit_normal)
    K1, K2, K3 = g["K1"], g["K2"], g["K3"]
    # erratum: the constant term ends in +4 Omega^4
    eq528 = lam**4 + K3 * lam**3 + (K1 + K2 - 1) * lam**2 + (K2 * K3 - 4 * K3) * lam \
        + (K1 * K2 - 4 * K1 - K2 + 4)
    assert sympy.expand(poly - eq528) == 0
    # Eq. 5.30 (no phi rate feedback), lambda^2 coefficient K1 + K2 - 1 (erratum)
    eq530 = lam**4 + (K1 + K2 - 1) * lam**2 + (K1 * K2 - 4 * K1 - K2 + 4)
    assert sympy.expand(poly.subs(K3, 0) - eq530) == 0
    # the open loop (Eq. 5.9a-b) is unstable: lambda^4 - lambda^2 + 4 has roots Re != 0
    assert not hurwitz([float(c) for c in sympy.Poly(
        poly.subs({K1: 0, K2: 0, K3: 0}), lam).all_coeffs()])
    dl_poly, lam, g = char_poly_symbolic(orbit_normal, block="dL")
    assert sympy.expand(dl_poly - (lam**2 + g["C2"] * lam + 3 + g["C1"])) == 0   # Eq. 5.24


def test_routh_conditions_eq_529():
    poly, lam, g = char_poly_symbolic(orbit_normal)
    col = first_column(sympy.Poly(poly, lam).all_coeffs())
    K1, K2, K3 = g["K1"], g["K2"], g["K3"]
    assert sympy.simplify(col[2] - (K1 + 3)) == 0
    assert sympy.simplify(col[3] - 4 * K3 * (K2 - 4) / (K1 + 3)) == 0
    assert sympy.simplify(col[4] - (K1 - 1) * (K2 - 4)) == 0
    for k1 in np.arange(-4, 8, 0.5) + 0.25:
        for k2 in np.arange(0, 10, 0.5) + 0.25:
            for k3 in np.arange(-3, 6, 0.5) + 0.25:
                ok = hurwitz(char_poly(orbit_normal, 25.0, {"C1": 0.0, "C2": 1.0, "K1": k1,
                                                            "K2": k2, "K3": k3}))
                assert ok == (k1 > 1 and k2 > 4 and k3 > 0), (k1, k2, k3)


def test_without_rate_feedback_only_marginal():
    # Eq. 5.30: with K3 = 0 no gains give asymptotic stability
    for k1 in np.linspace(1.5, 10, 12):
        for k2 in np.linspace(4.5, 10, 12):
            r = np.roots(char_poly(orbit_normal, 25.0, {"C1": 0.0, "C2": 1.0, "K1": k1,
                                                       "K2": k2, "K3": 0.0}))
            assert np.abs(r.real).max() < 5e-14      # measured 6.7e-16: marginal


@pytest.mark.parametrize("changes, key", [({"control.n1": 2.0}, "control.n1"),
                                          ({"control.K4": 1.0}, "control.K4")])
def test_unused_gains_rejected(table52, changes, key):
    with pytest.raises(ScenarioError, match=rf"{key.replace('.', '[.]')}: unknown key"):
        table52.replace(changes)


@pytest.mark.parametrize("drop", ["K1", "K2", "K3", "C1"])
def test_missing_gain_names_the_key(table52, drop):
    data = table52.to_dict()
    del data["control"][drop]
    with pytest.raises(ScenarioError, match=rf"control\.{drop}: missing"):
        Scenario(data)


def test_design_parameters_n_alpha(table52):
    data = table52.to_dict()
    del data["control"]["K1"], data["control"]["K3"]
    data["control"].update({"n": 2.7, "alpha": 2.5})
    g = orbit_normal.gains(Scenario(data).to_dict()["control"])
    assert g == pytest.approx(orbit_normal.gains(table52.to_dict()["control"]), rel=1e-15)
    data["control"]["n"] = 0.5
    with pytest.raises(ScenarioError, match=r"control\.n"):
        Scenario(data)


def test_analyze_json(run_cli):
    code, out, _ = run_cli("analyze", "orbit-normal-regulation", "--json")
    assert code == 0
    d = json.loads(out)
    assert d["configuration"] == "orbit-normal" and d["hurwitz"]
    assert d["Q_ref"] == orbit_normal.q_ref(150.0, 150.0, 25.0, OMEGA)
    assert set(d["gains"]) == {"C1", "C2", "K1", "K2", "K3"}
    K3 = d["gains"]["K3"]
    # the coupled (phi, theta) quartic of Eq. 5.28; dL decoupled under its own key
    assert d["char_poly"] == pytest.approx([1, K3, 6.7, K3, 1.7], rel=1e-14)
    assert d["decoupled"]["dL"]["char_poly"] == pytest.approx([1, 2 * np.sqrt(3), 3], rel=1e-15)
