"""The along-track configuration (Sec. 5.2.1, 5.3.1, 5.4.1): Q_ref, kinematics, the
linear model as the Jacobian of the nonlinear one, thrust geometry, Routh claims."""

import warnings

import numpy as np
import pytest
import sympy

from coulomb_tether import ScenarioError, constants, load_scenario, simulate
from coulomb_tether.configurations import along_track, get_configuration
from coulomb_tether.configurations.base import cartesian_from_spherical
from coulomb_tether.control import thrust_feedback
from coulomb_tether.dynamics.problem import build
from coulomb_tether.dynamics.propagate import propagate
from coulomb_tether.stability.polynomials import char_poly, char_poly_symbolic
from coulomb_tether.stability.routh import StabilityWarning, first_column, hurwitz
from coulomb_tether.dynamics.layout import GAINS, RN

from _configuration_checks import (assert_jacobian_close, assert_unit_vector_derivatives,
                                   input_jacobian, reference_residual,
                                   spherical_rhs, state_jacobian, tidal_allowance)

OMEGA = constants.OMEGA_GEO


@pytest.fixture(scope="module")
def table51():
    return load_scenario("along-track-regulation")


def test_registered():
    assert get_configuration("along-track") is along_track


@pytest.mark.parametrize("m1, m2, L", [(150.0, 150.0, 25.0), (100.0, 400.0, 25.0),
                                       (10.0, 1000.0, 40.0)])
def test_q_ref_is_zero(m1, m2, L):
    # Eq. 5.1 and Table 5.1: a leader-follower pair needs no tension, any masses
    assert along_track.q_ref(m1, m2, L, OMEGA) == 0.0
    assert along_track.q_ref_exact(m1, m2, L, OMEGA) == 0.0


def test_table_51_gains(table51):
    g = along_track.gains(table51.to_dict()["control"])
    assert g["C1"] == 2.97 and g["K1"] == 6.0 and g["K2"] == 2.0
    assert g["C2"] == pytest.approx(3.9637, abs=5e-5)          # Table 5.1
    assert along_track.design_gains(2.97, 2.3)[1] == pytest.approx(g["C2"], rel=1e-15)


def test_kinematics_round_trip():
    rng = np.random.default_rng(2)
    for _ in range(50):
        L, psi, phi = rng.uniform(1, 50), rng.uniform(-3, 3), rng.uniform(-1.5, 1.5)
        r, _ = cartesian_from_spherical(along_track, np.array([L, psi, phi]), np.zeros(3))
        # measured: 7e-15 on L up to 50 m
        np.testing.assert_allclose(along_track.angles_from_vector(r), (L, psi, phi),
                                   rtol=1e-13, atol=1e-13)
        # the tether is the body axis b2 of [BO] = R1(phi) R3(psi)
        C = along_track.dcm(psi, phi)
        np.testing.assert_allclose(C @ r, [0, L, 0], rtol=0, atol=1e-13)
        np.testing.assert_allclose(C @ C.T, np.eye(3), rtol=0, atol=1e-14)


def test_unit_vector_derivatives_by_finite_differences():
    assert_unit_vector_derivatives(along_track, 0.3, -0.2)


@pytest.mark.parametrize("masses", [(150.0, 150.0), (100.0, 400.0)])
@pytest.mark.parametrize("cw_limit", [False, True])
def test_linear_A_and_B_are_jacobians_of_nonlinear(table51, masses, cw_limit):
    # Eq. 5.5 derived, not typed in: the closed loop (charge + exact thrust laws), the
    # open loop and the input matrix all equal finite-difference Jacobians of the
    # nonlinear Encke model through the exact kinematics
    scn = table51.replace({"craft.mass": list(masses), "control.C1": 2.5,
                           "control.K1": 5.0, "control.K2": 1.5})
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


def test_thrust_is_orthogonal_to_line_of_sight_random_states():
    rng = np.random.default_rng(3)
    p = build(load_scenario("along-track-regulation")).p
    for _ in range(200):
        r, v = rng.normal(size=3), rng.normal(size=3)
        a = np.array(thrust_feedback(0.0, *r, *v, p))   # constant reference: any tau
        assert abs(a @ r) <= 2e-15 * np.linalg.norm(a) * np.linalg.norm(r)   # measured 1.8e-16
        # and it lies in the (b1, b3) plane with the law's components
        L, psi, phi = along_track.angles_from_vector(r)
        C = along_track.dcm(psi, phi)
        phi_rate = (C[2] @ v) / L        # d(phi)/dtau = (b3 . r') / L
        np.testing.assert_allclose(C @ a, [p[GAINS] * psi, 0.0, -p[GAINS + 1] * phi_rate], rtol=0,
                                   atol=1e-13)                   # measured 7e-15


@pytest.fixture(scope="module")
def fig57(table51):
    return simulate(table51)


def test_simulation_thrusts_and_convergence(fig57, table51):
    ds = fig57
    assert "F1" in ds and "F3" in ds and "F2" not in ds
    assert ds.F1.attrs["units"] == "N" and ds.F3.attrs["units"] == "N"
    t = ds.time.values
    last = t >= t[-1] - 86400
    # last day, measured: |dL| 4.5e-5 (linear), 6.2e-5 m (nonlinear); psi 1.6e-6,
    # 2.2e-6; phi 4.6e-6, 5.6e-6 rad (from 0.5 m, 0.1 rad, 0.1 rad)
    for model in ("linear", "nonlinear"):
        m = ds.sel(model=model)
        assert np.abs(m.dL.values[last]).max() < 5e-4
        assert np.abs(m.psi.values[last]).max() < 5e-5
        assert np.abs(m.phi.values[last]).max() < 5e-5
    # Eq. 5.14 at t = 0: F1 = mu_red L_ref K1 Omega^2 psi(0), micro-newtons (Sec. 5.5);
    # the nonlinear law evaluated on the exact initial geometry (measured 4e-16)
    F1_0 = 75.0 * 25.0 * 6.0 * OMEGA**2 * 0.1
    assert float(ds.F1.sel(model="linear")[0]) == pytest.approx(F1_0, rel=1e-14)
    assert float(ds.F1.sel(model="nonlinear")[0]) == pytest.approx(F1_0, rel=1e-14)
    # and it is the largest thrust of the run (6.0 uN)
    assert float(np.abs(ds.F1).max()) == pytest.approx(F1_0, rel=1e-14)
    # charges of order 0.1 micro-coulomb (measured 0.42-0.43 uC), converging to
    # Q_ref = 0 (Fig. 5.7b; measured 1.6e-10 C at the end)
    assert 1e-7 < float(np.abs(ds.q1).max()) < 1e-6
    assert float(np.abs(ds.q1.sel(model="nonlinear")[-1])) < 2e-9


def test_simulated_thrust_orthogonal_to_line_of_sight(table51):
    problem = build(table51)
    y = propagate(problem)
    r, rd = y[:, 0:3] - y[:, 6:9], y[:, 3:6] - y[:, 9:12]
    a = np.array([thrust_feedback(problem.tau[k], *r[k], *rd[k], problem.p)
                  for k in range(len(r))])
    cos = np.abs((a * r).sum(1)) / (np.linalg.norm(a, axis=1) * np.linalg.norm(r, axis=1)
                                    + 1e-300)
    # 90 deg to the line of sight: no plume impingement (measured 3e-17)
    assert cos.max() < 1e-15


def test_linear_matches_nonlinear_quadratically(table51):
    errs = []
    for eps in (0.02, 0.01):
        scn = table51.replace({"initial.dL": 0.5 * eps, "initial.psi": 0.1 * eps,
                               "initial.phi": 0.1 * eps, "simulation.duration": 86400.0})
        ds = simulate(scn)
        err = max(float(np.abs(ds[v].sel(model="nonlinear") - ds[v].sel(model="linear")).max())
                  / scale for v, scale in (("dL", 0.5), ("psi", 0.1), ("phi", 0.1)))
        errs.append(err)
        assert err < 0.02 * eps                    # measured 0.0056 eps, 0.0028 eps
    assert errs[0] / errs[1] == pytest.approx(4.0, rel=0.005)     # measured 4.0024


def test_char_poly_is_eq_512_and_516():
    poly, lam, g = char_poly_symbolic(along_track)
    C1, C2, K1 = g["C1"], g["C2"], g["K1"]
    eq516 = lam**4 + C2 * lam**3 + (C1 + K1 + 1) * lam**2 + (C2 * K1 - 3 * C2) * lam \
        + (C1 * K1 - 3 * C1)
    assert sympy.expand(poly - eq516) == 0
    eq512 = lam**4 + C2 * lam**3 + (C1 + 1) * lam**2 - 3 * C2 * lam - 3 * C1
    assert sympy.expand(poly.subs(K1, 0) - eq512) == 0
    phi_poly, lam, g = char_poly_symbolic(along_track, block="phi")
    assert sympy.expand(phi_poly - (lam**2 + g["K2"] * lam + 1)) == 0     # Eq. 5.22


def test_routh_charge_alone_cannot_stabilise():
    # Eq. 5.13: no (C1, C2) makes Eq. 5.12 Hurwitz
    poly, lam, g = char_poly_symbolic(along_track)
    col = first_column(sympy.Poly(poly.subs(g["K1"], 0), lam).all_coeffs())
    C1, C2 = g["C1"], g["C2"]
    assert sympy.simplify(col[2] - (C1 + 4)) == 0
    assert sympy.simplify(col[3] + 12 * C2 / (C1 + 4)) == 0
    for c1 in np.linspace(-20, 40, 61):
        for c2 in np.linspace(-10, 10, 41):
            assert not hurwitz(char_poly(along_track, 25.0,
                                         {"C1": c1, "C2": c2, "K1": 0.0, "K2": 1.0}))


def test_routh_conditions_eq_517():
    # Eq. 5.17 lists C2 > 0, C1 > -4, K1 > 3; the last Routh entry C1 (K1 - 3) adds
    # C1 > 0 (a slip in Eq. 5.17b): Hurwitz exactly when C2 > 0, K1 > 3 and C1 > 0
    poly, lam, g = char_poly_symbolic(along_track)
    col = first_column(sympy.Poly(poly, lam).all_coeffs())
    C1, C2, K1 = g["C1"], g["C2"], g["K1"]
    assert sympy.simplify(col[2] - (C1 + 4)) == 0
    assert sympy.simplify(col[3] - 4 * C2 * (K1 - 3) / (C1 + 4)) == 0
    assert sympy.simplify(col[4] - C1 * (K1 - 3)) == 0
    # grid points off the boundaries (a float 1e-16 is on neither side)
    for c1 in np.arange(-6, 12, 0.5) + 0.25:
        for c2 in np.arange(-3, 6, 0.5) + 0.25:
            for k1 in np.arange(0, 9, 0.5) + 0.25:
                ok = hurwitz(char_poly(along_track, 25.0,
                                       {"C1": c1, "C2": c2, "K1": k1, "K2": 2.0}))
                assert ok == (c2 > 0 and k1 > 3 and c1 > 0), (c1, c2, k1)


def test_table_51_is_stable_and_unstable_gains_warn(table51):
    assert hurwitz(char_poly(along_track, 25.0, along_track.gains(table51.to_dict()["control"])))
    with pytest.warns(StabilityWarning):
        simulate(table51.replace({"control.K1": 2.0, "simulation.duration": 3600.0}),
                 model="linear")


@pytest.mark.parametrize("changes, key", [
    ({"control.K3": 1.0}, "control.K3"),           # orbit-normal gain: rejected by name
    ({"control.alpha": 2.0}, "control.alpha"),
])
def test_unused_gains_rejected(table51, changes, key):
    with pytest.raises(ScenarioError, match=key.replace(".", r"\.")) as info:
        table51.replace(changes)
    assert "unknown key" in str(info.value)


@pytest.mark.parametrize("drop", ["K1", "K2", "C1", "C2"])
def test_missing_gain_names_the_key(table51, drop):
    data = table51.to_dict()
    del data["control"][drop]
    from coulomb_tether.scenario import Scenario

    with pytest.raises(ScenarioError, match=rf"control\.{drop}: missing"):
        Scenario(data)


def test_design_parameters(table51):
    data = table51.to_dict()
    for k in ("C1", "C2", "K1"):
        del data["control"][k]
    data["control"].update({"n1": 2.97, "alpha1": 2.3, "n2": 6.0})
    from coulomb_tether.scenario import Scenario

    g = along_track.gains(Scenario(data).to_dict()["control"])
    assert g == pytest.approx(along_track.gains(table51.to_dict()["control"]), rel=1e-15)
    with pytest.raises(ScenarioError, match="control.n2"):
        table51.replace({"control.n2": 6.0})


def test_radial_rejects_thruster_gains(table41):
    with pytest.raises(ScenarioError, match=r"control\.K1: unknown key"):
        table41.replace({"control.K1": 6.0})


def test_analyze_json(run_cli):
    import json

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        code, out, _ = run_cli("analyze", "along-track-regulation", "--json")
    assert code == 0
    d = json.loads(out)
    assert d["configuration"] == "along-track" and d["Q_ref"] == 0.0 and d["hurwitz"]
    assert set(d["gains"]) == {"C1", "C2", "K1", "K2"}
    C2 = d["gains"]["C2"]
    assert d["char_poly"] == pytest.approx([1, C2, 9.97, 3 * C2, 8.91], rel=1e-14)
    assert d["decoupled"]["phi"]["char_poly"] == pytest.approx([1, 2, 1], rel=1e-15)
    assert "srp_offsets" not in d
