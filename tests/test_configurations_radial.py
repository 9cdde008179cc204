"""The radial configuration model: Q_ref, kinematics, and linear = Jacobian of nonlinear."""

import numpy as np
import pytest

from coulomb_tether import constants
from coulomb_tether.configurations import along_track, orbit_normal, radial
from coulomb_tether.configurations.base import cartesian_from_spherical
from coulomb_tether.dynamics.problem import build
from coulomb_tether.dynamics.layout import RN

from _configuration_checks import (assert_jacobian_close, reference_residual, spherical_rhs,
                                   state_jacobian, tidal_allowance)

OMEGA = constants.OMEGA_GEO


def test_q_ref_table_41():
    # Table 4.1: -2.07911 uC^2 (five decimals: half a unit of the last digit)
    assert radial.q_ref(150.0, 150.0, 25.0, OMEGA) * 1e12 == pytest.approx(-2.07911, abs=5e-6)


def test_q_ref_other_configurations_table_52():
    assert along_track.q_ref(150.0, 150.0, 25.0, OMEGA) == 0.0
    # Table 5.2 (unit C^2, an erratum): 0.69304 uC^2
    assert orbit_normal.q_ref(150.0, 150.0, 25.0, OMEGA) * 1e12 == pytest.approx(0.69304, abs=5e-6)


@pytest.mark.parametrize("m1, m2, L", [(100.0, 400.0, 25.0), (10.0, 1000.0, 40.0),
                                       (150.0, 50.0, 12.0)])
def test_q_ref_unequal_masses_closed_form(m1, m2, L):
    mu_red = m1 * m2 / (m1 + m2)
    expected = -3 * OMEGA**2 * L**3 * mu_red / constants.K_C        # Eq. 4.7
    assert radial.q_ref(m1, m2, L, OMEGA) == pytest.approx(expected, rel=1e-14)
    assert orbit_normal.q_ref(m1, m2, L, OMEGA) == pytest.approx(-expected / 3, rel=1e-14)


def test_q_ref_exact_is_an_equilibrium_of_each_craft():
    # independent check: both craft circular at the common rate w with Q_exact
    m1, m2, L = 100.0, 400.0, 25.0
    mu = constants.MU_EARTH
    Q = radial.q_ref_exact(m1, m2, L, OMEGA, mu)
    R = constants.chief_radius(OMEGA)
    r1, r2 = R + m2 * L / (m1 + m2), R - m1 * L / (m1 + m2)
    kc = constants.K_C
    # from craft 1: w^2 = (mu/r1^2 - kc Q / (m1 L^2)) / r1 ; same w from craft 2
    w1 = (mu / r1**2 - kc * Q / (m1 * L**2)) / r1
    w2 = (mu / r2**2 + kc * Q / (m2 * L**2)) / r2
    assert w1 == pytest.approx(w2, rel=1e-14)        # measured 2e-16
    lin = radial.q_ref(m1, m2, L, OMEGA)
    # unequal masses: the correction is first order in L/R, -(m2 - m1)/M L/R from the
    # tidal term 3 (m2 - m1)/M L^2/R (measured to 8e-7 relative, i.e. O(L/R))
    assert Q / lin - 1 == pytest.approx(-(m2 - m1) / (m1 + m2) * L / R, rel=1e-5)


def test_kinematics_round_trip():
    rng = np.random.default_rng(1)
    for _ in range(50):
        L, psi, theta = rng.uniform(1, 50), rng.uniform(-3, 3), rng.uniform(-1.5, 1.5)
        r, _ = cartesian_from_spherical(radial, np.array([L, psi, theta]), np.zeros(3))
        back = radial.angles_from_vector(r)
        # measured: 7e-15 on L up to 50 m
        np.testing.assert_allclose(back, (L, psi, theta), rtol=1e-13, atol=1e-13)
        # the DCM of Eq. 4.9 maps r onto b1
        np.testing.assert_allclose(radial.dcm(psi, theta) @ r, [L, 0, 0], rtol=0, atol=1e-13)


@pytest.mark.parametrize("masses", [(150.0, 150.0), (100.0, 400.0)])
@pytest.mark.parametrize("cw_limit", [False, True])
def test_linear_A_is_jacobian_of_nonlinear(table41, masses, cw_limit):
    scn = table41.replace({"craft.mass": list(masses), "control.C1": 11.0, "control.C2": 2.5})
    problem = build(scn)
    if cw_limit:  # chief radius -> infinity: gravity linear in the offsets (CW)
        problem.p[RN] = 1e14
    A = problem.config.linear_model(problem.l0, problem.gains).A
    # entry by entry; at GEO unequal masses add the O(L/R) tidal terms the Hill model drops
    assert_jacobian_close(state_jacobian(problem), A, problem, tidal_allowance(problem))
    # at the reference Q_ref balances gravity up to the tidal imbalance of the exact
    # two-body law (-3 (m2 - m1)/M L^2/R in dL'' at second order; equal masses leave the
    # third order L^3/R^2 = 8.8e-12 m/tau^2); round-off measured 1.5e-14
    np.testing.assert_allclose(spherical_rhs(problem, np.zeros(6)),
                               reference_residual(problem), rtol=0, atol=1e-13)


def test_reported_q_ref_is_the_compensated_controller_charge():
    """With Debye screening the controller's Q_ref is Eq. 4.7 divided by the factor at
    L0 (the dissertation's Eq. 4.2 form); uncompensated, it is Eq. 4.7 itself."""
    import math

    from coulomb_tether import analyze, load_scenario

    scn = load_scenario("radial-regulation").replace({"plasma.debye_length": 600.0})
    d = analyze(scn).to_dict()
    f = math.exp(-25.0 / 600.0)
    # abs=0: pytest.approx's default absolute tolerance (1e-12) exceeds these C^2
    assert d["Q_ref"] == pytest.approx(d["Q_ref_linearized"] / f, rel=1e-14, abs=0)
    off = analyze(scn.replace({"plasma.compensate": False})).to_dict()
    assert off["Q_ref"] == pytest.approx(off["Q_ref_linearized"], rel=1e-15, abs=0)
