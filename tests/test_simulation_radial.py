"""Nonlinear and linear simulation of the radial tether (Table 4.1, Fig. 4.5)."""


import warnings

import numpy as np
import pytest
import xarray as xr

from coulomb_tether import PhysicalEvent, simulate
from coulomb_tether.dynamics.linear import initial_state, propagate_linear
from coulomb_tether.dynamics.problem import build
from coulomb_tether.dynamics.propagate import propagate
from coulomb_tether.errors import CollisionError
from coulomb_tether.simulation import observe_nonlinear
from coulomb_tether.stability.routh import StabilityWarning
from coulomb_tether.dynamics.layout import RN


@pytest.fixture(scope="module")
def fig45(table41):
    return simulate(table41)


def test_dataset_schema(fig45, table41):
    ds = fig45
    assert list(ds["model"].values) == ["linear", "nonlinear"]
    assert ds.sizes["time"] == 2001
    assert float(ds.time[-1]) == pytest.approx(3 * 86400.0)
    units = {"L": "m", "dL": "m", "L_ref": "m", "psi": "rad", "theta": "rad",
             "q1": "C", "q2": "C", "Q": "C^2", "time": "s"}
    for var, unit in units.items():
        assert ds[var].attrs["units"] == unit
    assert ds.attrs["scenario"] == table41.to_toml()
    assert ds.attrs["coulomb_tether_version"]
    # q1 q2 = Q as allocated (q2 = sign(Q) q1), to one rounding (measured 2.2e-16)
    np.testing.assert_allclose(ds.q1 * ds.q2, ds.Q, rtol=2e-15, atol=0)


def test_table_41_behaviour(fig45, table41):
    nl = fig45.sel(model="nonlinear")
    lin = fig45.sel(model="linear")
    t = fig45.time.values
    omega = table41.orbit.omega
    last = t >= t[-1] - 86400
    # dL and psi decay in the linear model (last day, measured 5.2e-5 m, 1.8e-6 rad) ...
    assert np.abs(lin.dL.values[last]).max() < 1e-4
    assert np.abs(lin.psi.values[last]).max() < 1e-5
    # ... and in the nonlinear one down to the theta-driven residual (Sec. 4.5; measured
    # 0.039 m, 1.4e-3 rad: the closed form of test_residual_study.py)
    assert np.abs(nl.dL.values[last]).max() < 0.05
    assert np.abs(nl.psi.values[last]).max() < 2e-3
    # theta oscillates at 2 Omega with amplitude 0.1 rad (linear: to the integrator's
    # accuracy, measured 2.7e-12 rad)
    np.testing.assert_allclose(lin.theta, 0.1 * np.cos(2 * omega * t), rtol=0, atol=1e-10)
    # nonlinear: theta'' = -2 sin(2 theta) at psi = 0, a pendulum in 2 theta of
    # amplitude 0.2 rad whose rate is 2 Omega (1 - 0.2^2/16) = 2 Omega (1 - 0.25 %);
    # zero crossings interpolated between samples: measured -0.23 % (the decaying psi
    # shifts it by about 0.1 % at any amplitude)
    th = nl.theta.values
    i = np.nonzero(np.diff(np.sign(th)))[0]
    tc = t[i] - th[i] * (t[i + 1] - t[i]) / (th[i + 1] - th[i])
    freq = (len(tc) - 1) / 2 / (tc[-1] - tc[0]) * 2 * np.pi
    assert freq / omega == pytest.approx(2.0 * (1 - 0.2**2 / 16), rel=1e-3)
    # amplitude kept (measured 0.14 % above 0.1 rad in the last day)
    assert np.abs(nl.theta.values[last]).max() == pytest.approx(0.1, rel=0.01)
    # q1 stays near 1.44 uC (Fig. 4.5b) and q2 = -q1
    assert float(nl.q1[-1]) * 1e6 == pytest.approx(1.44, abs=0.01)
    assert np.all(nl.q2 < 0)


def test_centre_of_mass_follows_circular_orbit(fig45):
    # Coulomb forces are internal: the centre of mass drifts from the chief only by
    # the tidal coupling of the extended pair, orders of magnitude below L (measured
    # 4.1e-4 m)
    assert float(fig45.cm_offset.sel(model="nonlinear").max()) < 1e-3


def test_centre_of_mass_exact_in_cw_limit(table41):
    problem = build(table41.replace({"simulation.duration": 86400.0}))
    problem.p[RN] = 1e12      # gravity linear in the offsets: CM motion decouples exactly
    y = propagate(problem)
    m1, m2 = problem.masses
    cm = (m1 * y[:, 0:3] + m2 * y[:, 6:9]) / (m1 + m2)
    assert np.abs(cm).max() < 1e-10      # units of L0: integration error only (9e-12)


def test_linear_matches_nonlinear_quadratically(table41):
    errs = []
    for eps in (0.02, 0.01):
        scn = table41.replace({"initial.dL": 0.5 * eps, "initial.psi": 0.1 * eps,
                               "initial.theta": 0.1 * eps, "simulation.duration": 86400.0})
        ds = simulate(scn)
        errs.append(float(np.abs(ds.dL.sel(model="nonlinear") - ds.dL.sel(model="linear")).max()))
        assert errs[-1] < 0.02 * eps * 0.5            # measured 0.27 and 0.14 of it
    assert errs[0] / errs[1] == pytest.approx(4.0, rel=0.005)     # measured 3.9969


def test_converged_halving_tolerance(table41):
    problem = build(table41)
    a = observe_nonlinear(problem, propagate(problem))
    b = observe_nonlinear(problem, propagate(problem, rtol=problem.rtol / 2,
                                             atol=problem.atol / 2))
    # measured: 4.1e-11 m, 1.8e-12 and 5.1e-13 rad
    assert np.abs(a["L"] - b["L"]).max() < 1e-9
    for angle in ("psi", "theta"):
        assert np.abs(a[angle] - b[angle]).max() < 5e-11


def test_engine_agrees_with_scipy(table41):
    # an independent integrator (solve_ivp's DOP853 step control, dense output and
    # sampling) on the same compiled right-hand side: checks the engine, not the model
    problem = build(table41)
    a = propagate(problem, engine="numba")
    b = propagate(problem, engine="scipy")
    assert np.abs(a - b).max() < 2e-12       # units of L0; measured 4.6e-14


def test_relative_and_inertial_forms_agree(table41):
    rel = simulate(table41, model="nonlinear")
    ine = simulate(table41.replace({"simulation.dynamics": "inertial"}), model="nonlinear")
    # Cowell at GEO is limited by the 7.5e-9 m spacing of doubles near 4.2e7 m
    # (measured: 4.3e-8 m, 1.8e-9 rad, 3.1e-10 rad)
    assert float(np.abs(rel.L - ine.L).max()) < 1e-6
    assert float(np.abs(rel.psi - ine.psi).max()) < 1e-7
    assert float(np.abs(rel.theta - ine.theta).max()) < 1e-8
    assert ine.attrs["dynamics"] == "inertial"


def test_linear_engine_equals_matrix_exponential(table41):
    problem = build(table41)
    lin = problem.config.linear_model(problem.l0, problem.gains)
    x0 = initial_state(problem, table41.to_dict()["initial"])
    a = propagate_linear(lin.A, x0, problem.tau)
    b = propagate_linear(lin.A, x0, problem.tau, method="expm")
    assert np.abs(a - b).max() < 1e-10        # measured 3.2e-12


def test_single_model_runs(table41):
    ds = simulate(table41.replace({"simulation.duration": 3600.0}), model="linear")
    assert "model" not in ds.dims and ds.dL.dims == ("time",)


def test_collision_is_reported_with_time(table41):
    scn = table41.replace({"initial.dL_rate": -1.0, "initial.theta": 0.0,
                           "initial.psi": 0.0, "simulation.duration": 600.0})
    with pytest.raises(CollisionError) as info:
        simulate(scn, model="nonlinear")
    assert "collision at t =" in str(info.value)
    assert isinstance(info.value, PhysicalEvent)
    # the same crossing found independently by solve_ivp's event location
    with pytest.raises(CollisionError) as ref:
        propagate(build(scn), engine="scipy")
    # measured 1.0e-12 s at the default tolerance (the Taylor series; Verner's pair gave
    # 3e-14 s): both converge to 24.939184281066(8) s at rtol 1e-14 and 3e-14
    assert info.value.time == pytest.approx(ref.value.time, abs=2e-12)
    # closing from 25.5 m to contact at r1 + r2 = 1 m at 1 m/s: 24.5 s; the charge
    # feedback's C2~ dL' term brakes the approach (measured 24.94 s)
    assert info.value.time == pytest.approx(24.5, rel=0.03)


def test_unstable_gains_warn(table41):
    with pytest.warns(StabilityWarning, match="Routh-Hurwitz"):
        simulate(table41.replace({"control.C1": 8.0, "simulation.duration": 3600.0}),
                 model="linear")


@pytest.mark.parametrize("screening, factor", [
    ("dissertation", np.exp(-25.0 / 200.0)),                       # Eq. 4.2
    ("yukawa", np.exp(-25.0 / 200.0) * (1 + 25.0 / 200.0))])
def test_debye_screening_is_compensated_at_the_reference(table41, screening, factor):
    scn = table41.replace({"plasma.debye_length": 200.0, "plasma.screening": screening,
                           "initial.theta": 0.0, "initial.psi": 0.0, "initial.dL": 0.0,
                           "simulation.duration": 3600.0})
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ds = simulate(scn, model="nonlinear")
    # a warning that the linear model omits the screening gradient, when it matters
    assert any("Debye screening" in str(w.message) for w in caught) == (factor < 0.95)
    # the reference charge grows by 1/f(L_ref) so that the screened force holds the
    # equilibrium: starting on it, the formation stays there
    from coulomb_tether.configurations import radial

    q_vac = radial.q_ref(150.0, 150.0, 25.0, table41.orbit.omega)
    assert ds.attrs["Q_ref"] == pytest.approx(q_vac / factor, rel=1e-14)   # measured 2e-16
    assert float(np.abs(ds.dL).max()) < 1e-11        # m; measured 2.2e-13


def test_netcdf_round_trip(fig45, tmp_path):
    from coulomb_tether import io

    path = tmp_path / "run.nc"
    io.write_dataset(fig45, path)
    back = xr.open_dataset(path)
    assert back.attrs["scenario"] == fig45.attrs["scenario"]
    assert np.array_equal(back.L.values, fig45.L.values)
    back.close()
