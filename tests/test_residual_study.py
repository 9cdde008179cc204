"""Section 4.5: what drives the steady nonlinear residual of Fig. 4.5.

The dissertation blames the linearised Q_ref. These tests show instead that the
residual is the 4 Omega response to the free out-of-plane oscillation.
"""

import numpy as np
import pytest

from coulomb_tether import simulate
from coulomb_tether.analytic import radial_theta_residual
from coulomb_tether.configurations import radial


def _residual(scn, theta0, ref, days=5.0):
    ds = simulate(scn.replace({"initial.theta": theta0, "control.reference_charge": ref,
                               "simulation.duration": days * 86400.0,
                               "simulation.samples": int(days * 800) + 1}),
                  model="nonlinear")
    tail = ds.time >= (days - 1.0) * 86400.0
    return float(np.abs(ds.dL.where(tail, drop=True)).max()), ds


@pytest.fixture(scope="module")
def runs(table41):
    return {(th, ref): _residual(table41, th, ref)[0]
            for th in (0.1, 0.05, 0.025, 0.0) for ref in ("linearized", "exact")}


def test_exact_reference_charge_does_not_remove_residual(runs):
    assert runs[0.1, "linearized"] > 0.02
    assert runs[0.1, "exact"] == pytest.approx(runs[0.1, "linearized"], rel=1e-6)


def test_no_out_of_plane_motion_no_residual(runs):
    for ref in ("linearized", "exact"):
        assert runs[0.0, ref] < 1e-8


def test_residual_scales_with_theta0_squared(runs):
    assert runs[0.05, "linearized"] / runs[0.025, "linearized"] == pytest.approx(4.0, rel=0.03)
    assert runs[0.1, "linearized"] / runs[0.05, "linearized"] == pytest.approx(4.0, rel=0.1)


def test_residual_matches_second_order_prediction(runs, table41):
    g = radial.gains(table41.to_dict()["control"])
    for th in (0.1, 0.05):
        pred = radial_theta_residual(25.0, g, th)["dL"]
        assert runs[th, "linearized"] == pytest.approx(pred, rel=0.05)


def test_residual_is_at_four_omega(table41):
    _, ds = _residual(table41, 0.1, "linearized", days=5.0)
    tail = ds.time >= 3 * 86400.0
    d = ds.dL.where(tail, drop=True).values
    t = ds.time.where(tail, drop=True).values
    spec = np.abs(np.fft.rfft(d - d.mean()))
    freqs = np.fft.rfftfreq(d.size, t[1] - t[0]) * 2 * np.pi / table41.orbit.omega
    assert freqs[np.argmax(spec)] == pytest.approx(4.0, abs=0.15)


def test_exact_reference_charge_api(table41):
    from coulomb_tether import analyze

    a = analyze(table41.replace({"control.reference_charge": "exact"}))
    assert a.Q_ref == a.Q_ref_exact != a.Q_ref_linearized
    assert a.Q_ref_exact == pytest.approx(a.Q_ref_linearized, rel=1e-9)
