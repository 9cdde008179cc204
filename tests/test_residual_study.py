"""Section 4.5: what drives the steady nonlinear residual of Fig. 4.5.

The dissertation blames the linearised Q_ref. These tests show instead that the
residual is the 4 Omega response to the free out-of-plane oscillation: the exact
reference charge removes what the linearised one does get wrong (a static offset,
visible only for unequal masses) and leaves the residual as it is.
"""

import numpy as np
import pytest

from coulomb_tether import constants, simulate
from coulomb_tether.analytic import radial_theta_residual
from coulomb_tether.configurations import radial

UNEQUAL = (100.0, 400.0)


def _residual(scn, theta0, ref, days=5.0, masses=(150.0, 150.0)):
    ds = simulate(scn.replace({"initial.theta": theta0, "control.reference_charge": ref,
                               "craft.mass": list(masses),
                               "simulation.duration": days * 86400.0,
                               "simulation.samples": int(days * 800) + 1}),
                  model="nonlinear")
    tail = ds.dL.where(ds.time >= (days - 1.0) * 86400.0, drop=True)
    return float(np.abs(tail).max()), float(tail.mean()), ds


@pytest.fixture(scope="module")
def runs(table41):
    """max |dL| (m) over the last of 5 days, equal masses, linearised Q_ref."""
    return {th: _residual(table41, th, "linearized")[0] for th in (0.1, 0.05, 0.025, 0.0)}


@pytest.fixture(scope="module")
def unequal(table41):
    """(max |dL|, mean dL) in m over the last day, masses 100 and 400 kg."""
    return {(th, ref): _residual(table41, th, ref, masses=UNEQUAL)[:2]
            for th in (0.1, 0.0) for ref in ("linearized", "exact")}


def test_linearized_charge_leaves_only_a_static_offset(unequal, table41):
    # with unequal masses the linearised Q_ref misses the tidal term -3 (m2 - m1)/M
    # L^2/R of the reference equilibrium; the charge stiffness (C1~ - 9) Omega^2 turns
    # it into a constant offset of dL (measured -8.8935e-6 m, prediction -8.8933e-6 m)
    m1, m2 = UNEQUAL
    R, L = constants.chief_radius(table41.orbit.omega), 25.0
    C1 = radial.gains(table41.to_dict()["control"])["C1"]
    offset = -3 * (m2 - m1) / (m1 + m2) * L**2 / R / (C1 - 9)
    peak, mean = unequal[0.0, "linearized"]
    assert mean == pytest.approx(offset, rel=1e-3)
    assert peak == pytest.approx(abs(offset), rel=1e-3)
    # the exact charge removes it (measured 1.3e-9 m, the decaying initial transient)
    assert unequal[0.0, "exact"][0] < 1e-8


def test_exact_reference_charge_does_not_remove_residual(unequal, runs):
    lin, exact = unequal[0.1, "linearized"][0], unequal[0.1, "exact"][0]
    assert exact > 0.03
    # it only takes away the static offset (measured to 1e-10 m) ...
    assert lin - exact == pytest.approx(-unequal[0.0, "linearized"][1], abs=5e-9)
    # ... leaving the residual of equal masses, which does not depend on the masses at
    # this order (measured 3e-8 m apart, 1e-6 relative)
    assert exact == pytest.approx(runs[0.1], rel=1e-5)


def test_no_out_of_plane_motion_no_residual(runs):
    assert runs[0.0] < 1e-8                    # measured 1.3e-9 m


def test_residual_scales_with_theta0_squared(runs):
    # second order in theta0; the fourth-order terms show at 0.1 rad (measured ratios
    # 3.925 and 3.72)
    assert runs[0.05] / runs[0.025] == pytest.approx(4.0, rel=0.03)
    assert runs[0.1] / runs[0.05] == pytest.approx(4.0, rel=0.1)


def test_residual_matches_second_order_prediction(runs, table41):
    g = radial.gains(table41.to_dict()["control"])
    for th in (0.1, 0.05):
        pred = radial_theta_residual(25.0, g, th)["dL"]
        # measured: 0.957 and 1.029 of the prediction (higher orders in theta0)
        assert runs[th] == pytest.approx(pred, rel=0.05)


def test_residual_is_at_four_omega(table41):
    _, _, ds = _residual(table41, 0.1, "linearized", days=5.0)
    tail = ds.time >= 3 * 86400.0
    d = ds.dL.where(tail, drop=True).values
    t = ds.time.where(tail, drop=True).values
    spec = np.abs(np.fft.rfft(d - d.mean()))
    freqs = np.fft.rfftfreq(d.size, t[1] - t[0]) * 2 * np.pi / table41.orbit.omega
    # two days of data: bins 0.498 Omega apart; the peak is the bin next to 4 (3.987)
    assert freqs[np.argmax(spec)] == pytest.approx(4.0, abs=0.15)


def test_exact_reference_charge_api(table41):
    from coulomb_tether import analyze

    a = analyze(table41.replace({"control.reference_charge": "exact"}))
    assert a.Q_ref == a.Q_ref_exact != a.Q_ref_linearized
    # equal masses: the correction is second order, (L/R)^2 = 3.5e-13 (measured 2.1e-13)
    L_over_R = 25.0 / constants.chief_radius(table41.orbit.omega)
    assert abs(a.Q_ref_exact / a.Q_ref_linearized - 1) < L_over_R**2
    b = analyze(table41.replace({"control.reference_charge": "exact",
                                 "craft.mass": list(UNEQUAL)}))
    assert b.Q_ref_exact / b.Q_ref_linearized - 1 == pytest.approx(-0.6 * L_over_R, rel=1e-5)
