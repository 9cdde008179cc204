"""The Taylor-series engine (:mod:`coulomb_tether.dynamics.taylor`).

Its order of convergence on the linear model against the matrix exponential and on the
charge-only equations against the extended-precision reference (an independent
integrator, 80-bit GBS extrapolation on its own right-hand side), and with the thrust
laws against Verner's pair at a tight tolerance; its first coefficient against the
right-hand side; the thrust laws' series against high-precision Taylor coefficients of
an independent transcription of the laws; its accuracy on W1 and W2 of
``benchmarks/README.md`` at the default tolerance and at heyoka's; the thrust
scenarios, and runs across the thrust laws' branch cut, against the pair; the rule that
picks it; its status codes.
(Ensemble == single run, bit for bit, for both engines: ``tests/test_lanes.py``.)
"""

from dataclasses import replace

import numpy as np
import pytest
from scipy.linalg import expm

from coulomb_tether import load_scenario
from coulomb_tether.control import commanded_charge, reference_charge
from coulomb_tether.dynamics import engine, taylor
from coulomb_tether.dynamics.equations import MODELS, linear_params, rhs_relative
from coulomb_tether.dynamics import linear
from coulomb_tether.dynamics.layout import (CONFIG, GAINS, NPARAM, PERTURB1, PERTURB2, Q_MAX,
                                            REF_KIND, REF_SIG0, REF_SIG1, REF_T0, REF_T1)
from coulomb_tether.dynamics.ltv import ltv_inputs, ltv_params, rhs_ltv
from coulomb_tether.dynamics.problem import build, initial_offsets
from coulomb_tether.dynamics.propagate import propagate
from coulomb_tether.profiles import reference_state
from coulomb_tether.dynamics.reference import propagate_reference
from coulomb_tether.simulation import observe_nonlinear


#: the differential solar radiation pressure of along-track-srp, on the radial tether
#: (no thrusters): the perturbed runs of the series
SRP = {"srp." + k: v for k, v in load_scenario("along-track-srp").to_dict()["srp"].items()}

PLASMAS = [{}, {"plasma.debye_length": 40.0},
           {"plasma.debye_length": 60.0, "plasma.screening": "yukawa"},
           {"plasma.debye_length": 40.0, "plasma.compensate": False}]


@pytest.fixture(scope="module")
def w1():
    return build(load_scenario("radial-regulation"))


def _measured_order(errors, ratio=2.0):
    e = np.asarray(errors)
    return np.log(e[:-1] / e[1:]) / np.log(ratio)


def _fixed_step_errors(model, y0, prm, p, T, runs, ref):
    """Max-norm errors against ``ref`` of the series of order ``p`` over [0, T] in
    ``steps`` fixed steps, for each of ``runs``."""
    return [np.abs(taylor.propagate_fixed(model, y0, prm, p, T / steps, steps) - ref).max()
            for steps in runs]


def _pair_state(model, y0, prm, T, rtol):
    """The state at T by Verner's pair at ``rtol`` (atol 1e-2 rtol)."""
    out = np.empty((2, y0.size))
    status = engine._integrate_any(model, y0, prm, np.array([0.0, T]), rtol, 1e-2 * rtol,
                                   0.0, 10**7, out)
    assert status[0] == 0
    return out[-1]


def _assert_order_against_the_pair(model, y0, prm, p, T, runs):
    """The series of order ``p`` at the fixed steps ``runs`` converges at order p to
    the pair at rtol 1e-14, whose distance from the pair at 1e-13 stands for its own
    error and must lie far below the errors measured."""
    ref = _pair_state(model, y0, prm, T, 1e-14)
    ref_error = np.abs(ref - _pair_state(model, y0, prm, T, 1e-13)).max()
    errors = _fixed_step_errors(model, y0, prm, p, T, runs, ref)
    assert min(errors) > 100 * ref_error, (errors, ref_error)
    assert _measured_order(errors) == pytest.approx([p, p], abs=0.3), errors


@pytest.mark.parametrize("p", [4, 6, 8])
def test_order_of_convergence_on_the_linear_model_against_expm(w1, p):
    """Global error of order p at fixed steps: halving h divides it by 2^p."""
    rng = np.random.default_rng(p)
    A = rng.normal(size=(6, 6))
    A = A - A.T - 0.2 * np.eye(6)              # oscillatory, lightly damped
    x0 = rng.normal(size=6)
    T = 4.0
    exact = expm(A * T) @ x0
    errors = _fixed_step_errors(MODELS["linear"], x0, linear_params(A), p, T, (64, 128, 256),
                                exact)
    assert _measured_order(errors) == pytest.approx([p, p], abs=0.25), errors


@pytest.mark.parametrize("p, plasma, runs", [
    (5, {}, (12, 24, 48)), (7, {}, (12, 24, 48)),
    # in a plasma (measured 3.91, 3.96 and 4.09, 4.05)
    (4, PLASMAS[2], (24, 48, 96)), (4, PLASMAS[3], (24, 48, 96))])
def test_order_of_convergence_on_the_charge_only_equations(p, plasma, runs):
    """The same on the nonlinear equations, in vacuum and in a plasma: every
    coefficient up to order p is right."""
    w1 = build(load_scenario("radial-regulation").replace(plasma))
    T = 3.0
    problem = replace(w1, tau=np.linspace(0.0, T, 61))        # macro steps of 0.05
    ref = propagate_reference(problem)[0][-1].astype(float)
    errors = _fixed_step_errors(MODELS["relative"], w1.y0, w1.p, p, T, runs, ref)
    assert min(errors) > 1e-13                  # above the rounding floor
    assert _measured_order(errors) == pytest.approx([p, p], abs=0.3), errors


@pytest.mark.parametrize("plasma", PLASMAS)
def test_first_coefficient_is_the_right_hand_side(plasma):
    """In vacuum and in a plasma (both screening laws, with and without the
    controller's compensation)."""
    rng = np.random.default_rng(1)
    scn = load_scenario("radial-regulation").replace(plasma)
    w1 = build(scn)
    for _ in range(20):
        values = dict(scn.to_dict()["initial"], dL=rng.uniform(-5, 5),
                      psi=rng.uniform(-0.5, 0.5), theta=rng.uniform(-0.5, 0.5))
        y0 = initial_offsets(w1.config, values, w1.l0, w1.omega, *w1.masses)
        y0 = y0 + rng.normal(scale=0.1, size=12)
        f = np.empty(12)
        rhs_relative(0.0, y0, w1.p, f)
        X = np.zeros((3, 12))
        X[0] = y0
        taylor._jet(MODELS["relative"], X, np.zeros((3, taylor.NAUX)), 2, w1.p, 0.0)
        np.testing.assert_allclose(X[1], f, rtol=1e-13, atol=1e-15 * np.abs(f).max())


THRUST = {"along-track-regulation": ("psi", "phi"),
          "orbit-normal-regulation": ("theta", "phi")}


@pytest.mark.parametrize("name", THRUST)
def test_first_coefficient_is_the_right_hand_side_with_thrusters(name):
    """At random attitudes on both sides of the thrust law's branch cut (the azimuth
    anywhere in (-pi, pi), so the tether's second axis takes both signs)."""
    rng = np.random.default_rng(11)
    problem = build(load_scenario(name))
    a1, a2 = THRUST[name]
    sides = set()
    for _ in range(40):
        values = {"dL": rng.uniform(-5, 5), a1: rng.uniform(-np.pi, np.pi),
                  a2: rng.uniform(-1.2, 1.2), "dL_rate": rng.uniform(-1e-3, 1e-3),
                  f"{a1}_rate": rng.uniform(-1e-4, 1e-4),
                  f"{a2}_rate": rng.uniform(-1e-4, 1e-4)}
        y0 = initial_offsets(problem.config, values, problem.l0, problem.omega,
                             *problem.masses)
        sides.add(np.cos(values[a1]) > 0.0)
        f = np.empty(12)
        rhs_relative(0.0, y0, problem.p, f)
        X = np.zeros((3, 12))
        X[0] = y0
        taylor._jet(MODELS["relative"], X, np.zeros((3, taylor.NAUX)), 2, problem.p, 0.0)
        np.testing.assert_allclose(X[1], f, rtol=1e-13, atol=1e-15 * np.abs(f).max())
    assert sides == {True, False}


def _along_track_law(x, y, z, vx, vy, vz, lref, k1, k2, k3):
    # Eq. 5.14, 5.21 from the angles: a = lref (K1 psi b1 - K2 phi' b3), phi = asin(z / L)
    mp = pytest.importorskip("mpmath")
    L = mp.sqrt(x * x + y * y + z * z)
    psi, phi = mp.atan2(-x, y), mp.asin(z / L)
    phi_rate = (vz * L - z * (x * vx + y * vy + z * vz) / L) / (L * L * mp.cos(phi))
    b1 = (mp.cos(psi), mp.sin(psi), 0)
    b3 = (mp.sin(psi) * mp.sin(phi), -mp.cos(psi) * mp.sin(phi), mp.cos(phi))
    return [lref * (k1 * psi * b1[i] - k2 * phi_rate * b3[i]) for i in range(3)]


def _orbit_normal_law(x, y, z, vx, vy, vz, lref, k1, k2, k3):
    # Eq. 5.25-5.26 from the angles: a = lref (-K2 theta b1 + (K1 phi + K3 phi') b2),
    # r = L (sin theta cos phi, -sin phi, cos theta cos phi)
    mp = pytest.importorskip("mpmath")
    L = mp.sqrt(x * x + y * y + z * z)
    theta, phi = mp.atan2(x, z), mp.asin(-y / L)
    phi_rate = -(vy * L - y * (x * vx + y * vy + z * vz) / L) / (L * L * mp.cos(phi))
    b1 = (mp.cos(theta), 0, -mp.sin(theta))
    b2 = (mp.sin(phi) * mp.sin(theta), mp.cos(phi), mp.sin(phi) * mp.cos(theta))
    return [lref * (-k2 * theta * b1[i] + (k1 * phi + k3 * phi_rate) * b2[i])
            for i in range(3)]


@pytest.mark.parametrize("moving", [False, True])
@pytest.mark.parametrize("code, law", [(1.0, _along_track_law), (2.0, _orbit_normal_law)])
def test_thrust_series_against_high_precision_taylor_coefficients(code, law, moving):
    """Orders 0..6 of the thrust acceleration along a random polynomial path r(tau),
    with r' its derivative, against mpmath's Taylor coefficients (40 digits) of the law
    written again from its angles and body axes, on both sides of the branch cut; about
    a constant reference, and about a moving one (a random cubic l_ref(tau), the
    series product the jet forms with the reference's series)."""
    mp = pytest.importorskip("mpmath")
    mp.mp.dps = 40
    K = 6
    rng = np.random.default_rng(int(code))
    gains = (6.0, 2.0, 3.25)
    prm = np.zeros(NPARAM)
    prm[CONFIG] = code
    prm[GAINS:GAINS + 3] = gains
    lref = 1.25
    R = [lref, *(rng.normal(scale=0.2, size=3) if moving else (0.0, 0.0, 0.0))]

    def reference(t):
        return mp.fsum(mp.mpf(R[j]) * t ** j for j in range(4))

    second = 1 if code == 1.0 else 2               # the axis whose sign picks the side
    for side in (1.0, -1.0):
        C = rng.normal(size=(K + 2, 3))
        C[0, second] = side * abs(C[0, second])

        def path(t, d=0):
            return [mp.fsum(mp.mpf(C[j, a]) * (j if d else 1) * t ** (j - d)
                            for j in range(d, K + 2)) for a in range(3)]

        A = np.zeros((K + 2, taylor.NAUX))
        X = np.zeros((K + 2, 12))
        A[:, taylor._R:taylor._R + 3] = C
        A[:, taylor._L] = [float(c) for c in
                           mp.taylor(lambda t: mp.norm(path(t)), 0, K + 1)]
        A[:4, taylor._LR] = R
        X[0, 0:3] = C[0]                           # the state: craft 2 at the chief
        c, caz, cel, crate = taylor.thrust_gains(prm)
        for k in range(K + 1):
            taylor._thrust_order(X, A, k, c, caz, cel, crate, lref, moving)
        got = A[:K + 1, taylor._T:taylor._T + 3]
        want = np.array([[float(v) for v in mp.taylor(
            lambda t: law(*path(t), *path(t, 1), reference(t), *gains)[i], 0, K)]
            for i in range(3)]).T
        scale = np.abs(want).max(axis=1)
        assert (np.abs(got - want).max(axis=1) <= 2e-14 * scale).all(), (side, got - want)


@pytest.mark.parametrize("name, p, runs", [
    # measured 4.92, 4.97; 7.00, 7.04; 3.95, 3.98; 6.17, 6.09
    ("along-track-regulation", 5, (24, 48, 96)), ("along-track-regulation", 7, (16, 32, 64)),
    ("orbit-normal-regulation", 4, (24, 48, 96)), ("orbit-normal-regulation", 6, (24, 48, 96))])
def test_order_of_convergence_with_the_thrust_laws(name, p, runs):
    """Fixed steps against Verner's pair at rtol 1e-14 (the extended-precision reference
    has no thrusters; the pair at 1e-13 and 1e-14 differ by 1.7e-16 here)."""
    problem = build(load_scenario(name))
    _assert_order_against_the_pair(MODELS["relative"], problem.y0, problem.p, p, 3.0, runs)


def _run(problem, y0, rtol, atol, kernel=engine.integrate):
    out = np.empty((problem.tau.size, 12))
    status, t_stop, steps = kernel(MODELS["relative"], y0, problem.p, problem.tau, rtol,
                                   atol, 0.0, 10_000_000, out)
    assert status == 0 and t_stop == problem.tau[-1]
    return observe_nonlinear(problem, out), steps


@pytest.mark.parametrize("name", THRUST)
def test_thrust_scenarios_agree_with_the_pair(name):
    """Three days of the built-in thrust scenarios by the series and by Verner's pair,
    both at rtol 1e-13 (measured: along-track 4.3e-14 m, 1.6e-15 rad in 34 steps
    against the pair's 110; orbit-normal 2.5e-14 m, 1.3e-15 rad in 24 steps)."""
    problem = build(load_scenario(name))
    assert engine.uses_series(MODELS["relative"], problem.rtol)
    series, steps = _run(problem, problem.y0, 1e-13, 1e-15)
    pair, pair_steps = _run(problem, problem.y0, 1e-13, 1e-15, engine._integrate_any)
    assert steps < 40 and pair_steps > 2 * steps
    assert np.abs(series["L"] - pair["L"]).max() <= 5e-13
    for a in THRUST[name]:
        assert np.abs(series[a] - pair[a]).max() <= 2e-14, a


@pytest.mark.parametrize("limit", [None, 1e-6])
@pytest.mark.parametrize("name", THRUST)
def test_a_run_across_the_branch_cut_agrees_with_the_pair(name, limit):
    """The tether turned past the azimuth's cut at pi (from 3.0 rad at 3 rad/tau): atan2
    jumps by 2 pi there, the series' step ends at the crossing and restarts on the other
    branch. Against the pair at rtol 1e-15, which meets the jump by rejecting steps
    (at 1e-13 the pair itself is off by 6.5e-12 m and 3.3e-11 m); measured 2.8e-13 m
    and 2.8e-13 m. With a charge limit of 1e-6 C the charge saturates once and stays
    clipped (along-track at 0.030 tau, before the cut at 0.059 tau; orbit-normal at
    0.136 tau, after the cut at 0.056 tau): both events in one run, measured 7.4e-13 m
    and 1.7e-13 m."""
    more = {} if limit is None else {"control.q_max": limit}
    scn = load_scenario(name).replace({"simulation.duration": 20000.0,
                                       "simulation.samples": 401, **more})
    problem = build(scn)
    a1, a2 = THRUST[name]
    values = {"dL": 0.0, a1: 3.0, a2: 0.1, "dL_rate": 0.0,
              f"{a1}_rate": 3.0 * problem.omega, f"{a2}_rate": 0.0}
    y0 = initial_offsets(problem.config, values, problem.l0, problem.omega, *problem.masses)
    series, _ = _run(problem, y0, 1e-13, 1e-15)
    pair, _ = _run(problem, y0, 1e-15, 1e-17, engine._integrate_any)
    assert np.sum(np.abs(np.diff(series[a1])) > np.pi) == 1     # crossed once
    if limit is not None:                                       # clipped at the end
        assert abs(series["Q"][-1]) == pytest.approx(limit * limit, rel=1e-12)
    assert np.abs(series["L"] - pair["L"]).max() <= 3e-12
    for a in (a1, a2):
        assert np.abs(np.angle(np.exp(1j * (series[a] - pair[a])))).max() <= 1e-13, a


def test_order_follows_the_tolerance_as_heyoka_chooses_it():
    # heyoka's orders, read from its integrators in benchmarks/bench_propagation.py:
    # 20 at machine epsilon, 16 at 1e-13, 13 at 5e-11
    assert taylor.order(np.finfo(float).eps) == 20
    assert taylor.order(1e-13) == 16
    assert taylor.order(5e-11) == 13
    assert taylor.order(5e-12) == 15
    # the default tolerance (README: "of order 15 at the default tolerance")
    assert taylor.order(build(load_scenario("radial-regulation")).rtol) == 15


def _errors(problem, y, ref):
    o = observe_nonlinear(problem, y)
    dL = np.abs(o["L"] - ref["L"]).max()
    da = max(np.abs(o["psi"] - ref["psi"]).max(), np.abs(o["theta"] - ref["theta"]).max())
    return dL, da


@pytest.fixture(scope="module")
def w1_reference(w1):
    y, _ = propagate_reference(w1)
    return observe_nonlinear(w1, y.astype(float))


@pytest.mark.parametrize("rtol, atol, bound_L, bound_angle", [
    (5e-12, 5e-14, 1e-13, 2e-14),      # the default: measured 5.7e-14 m, 5.2e-15 rad
    (1e-13, 1e-15, 5e-14, 5e-15),      # heyoka's accuracy (order 16): 1.8e-14 m
])
def test_w1_against_the_extended_precision_reference(w1, w1_reference, rtol, atol,
                                                     bound_L, bound_angle):
    """Table 4.1, 3 days, 2,001 samples: the series' error in L and the angles."""
    out = np.empty((w1.tau.size, 12))
    status, t_stop, steps = engine.integrate(MODELS["relative"], w1.y0, w1.p, w1.tau, rtol,
                                             atol, 0.0, 10_000_000, out)
    assert status == 0 and t_stop == w1.tau[-1]
    assert steps < 100                         # 86 steps (Verner's pair: 164 and 287)
    dL, da = _errors(w1, out, w1_reference)
    assert dL <= bound_L and da <= bound_angle, (dL, da)


def test_w2_runs_against_the_extended_precision_reference(w1):
    """Two randomised runs of W2 in one ensemble call, at heyoka's accuracy."""
    rng = np.random.default_rng(2026)
    scn = load_scenario("radial-regulation")
    Y0 = np.empty((2, 12))
    for k in range(2):
        values = dict(scn.to_dict()["initial"], dL=rng.uniform(-1, 1),
                      psi=rng.uniform(-0.1, 0.1), theta=rng.uniform(-0.1, 0.1))
        Y0[k] = initial_offsets(w1.config, values, w1.l0, w1.omega, *w1.masses)
    P = np.broadcast_to(w1.p, (2, w1.p.size)).copy()
    out = np.empty((2, w1.tau.size, 12))
    status, t_stop, steps = np.empty(2, np.int64), np.empty(2), np.empty(2, np.int64)
    engine.integrate_many(MODELS["relative"], Y0, P, w1.tau, 1e-13, 1e-15, np.zeros(2),
                          10_000_000, out, status, t_stop, steps, 1)
    assert (status == 0).all()
    for k in range(2):
        pk = replace(w1, y0=Y0[k])
        ref = observe_nonlinear(pk, propagate_reference(pk)[0].astype(float))
        dL, da = _errors(pk, out[k], ref)
        assert dL <= 5e-14 and da <= 5e-15, (k, dL, da)   # measured 1.4e-14 m


def test_the_rule_sends_only_smooth_covered_runs_to_the_series():
    relative, linear = MODELS["relative"], MODELS["linear"]
    assert engine.uses_series(relative, 5e-12)
    assert engine.uses_series(relative, taylor.RTOL_MAX)
    assert not engine.uses_series(relative, 2 * taylor.RTOL_MAX)
    assert not engine.uses_series(relative, 0.0)          # pure absolute: the pair
    assert not engine.uses_series(MODELS["inertial"], 5e-12)
    assert engine.uses_series(linear, 5e-12)
    assert engine.uses_series(MODELS["ltv"], 5e-12)     # thrusters included
    assert not engine.uses_series(MODELS["ltv"], 2 * taylor.RTOL_MAX)
    assert taylor.RTOL_MAX == 1e-8                      # as README.md says
    # every relative run goes to the series, whatever its parameters: plasma, the thrust
    # laws, reference profiles, the charge limit, perturbations. engine.integrate gives
    # it the bits of the series kernel the rule names (lean or not), over a short span
    for name, overrides in (("radial-regulation", {"plasma.debye_length": 40.0}),
                            ("radial-regulation", {"plasma.debye_length": 40.0,
                                                   "plasma.screening": "yukawa",
                                                   "plasma.compensate": False}),
                            ("radial-regulation", {}),
                            ("radial-regulation", {"control.q_max": 2e-6}),
                            ("radial-expand", {}), ("radial-expand-smooth", {}),
                            ("radial-regulation", SRP), *((n, {}) for n in THRUST),
                            ("along-track-srp", {}), ("orbit-normal-expand", {}),
                            ("orbit-normal-regulation", {"control.q_max": 2e-6})):
        problem = build(load_scenario(name).replace(overrides))
        tau = problem.tau[:40]
        kernel = (taylor.integrate_run_lean if engine._lean_run(relative, problem.p)
                  else taylor.integrate_run)
        got, want = np.zeros((tau.size, 12)), np.zeros((tau.size, 12))
        assert engine.integrate(relative, problem.y0, problem.p, tau, problem.rtol,
                                problem.atol, 0.0, 10**6, got) == kernel(
            relative, problem.y0, problem.p, tau, problem.rtol, problem.atol, 0.0, 10**6,
            want), name
        assert np.array_equal(got, want), name


def test_step_size_underflow_and_the_step_budget(w1):
    out = np.empty((3, 12))
    tau = 1e20 + np.array([0.0, 1e6, 2e6])     # adjacent doubles are 16,384 apart
    status, t_stop, steps = engine.integrate(MODELS["relative"], w1.y0, w1.p, tau,
                                             w1.rtol, w1.atol, 0.0, 100, out)
    assert (status, t_stop, steps) == (3, tau[0], 0)
    out = np.empty((w1.tau.size, 12))
    status, t_stop, steps = engine.integrate(MODELS["relative"], w1.y0, w1.p, w1.tau,
                                             w1.rtol, w1.atol, 0.0, 7, out)
    assert status == 4 and steps == 7 and 0 < t_stop < w1.tau[-1]


def test_mixed_tolerance_relative_above_atol_over_rtol_absolute_below():
    """y' = -y: the step rule is scale-free while |y| > atol/rtol (relative error), and
    takes longer steps for a state below it, where atol bounds the error instead."""
    a = linear_params(-np.eye(1))
    tau = np.linspace(0.0, 5.0, 11)             # |y| falls by e^5 = 148
    rtol, atol = 1e-10, 1e-14                   # atol / rtol = 1e-4
    runs = {}
    for y0 in (1.0, 1e2, 1e-10):
        out = np.empty((tau.size, 1))
        status, _, steps = engine.integrate(MODELS["linear"], np.array([y0]), a, tau, rtol,
                                            atol, 0.0, 10_000, out)
        assert status == 0
        runs[y0] = (steps, np.abs(out[:, 0] - y0 * np.exp(-tau)).max())
    assert runs[1.0][0] == runs[1e2][0]         # relative: the same steps at any scale
    assert runs[1e-10][0] < runs[1.0][0]        # absolute: fewer (measured 3 < 8)
    assert runs[1.0][1] < rtol and runs[1e2][1] < 100 * rtol and runs[1e-10][1] < atol, runs


@pytest.mark.parametrize("plasma, bound", [
    (PLASMAS[1], 2e-13),                 # measured 6.0e-14 m (the pair: 2.4e-12 m)
    (PLASMAS[2] | {"plasma.compensate": False}, 2e-13),    # 8.9e-14 m (pair 1.7e-12 m)
])
def test_plasma_runs_against_the_extended_precision_reference(plasma, bound):
    """One day in a plasma (the reference writes the screening and the controller's
    compensation again, in 80-bit arithmetic), through the public engine entry."""
    scn = load_scenario("radial-regulation").replace(
        {**plasma, "simulation.duration": 86400.0, "simulation.samples": 481})
    problem = build(scn)
    assert engine.uses_series(MODELS["relative"], problem.rtol)
    ref = observe_nonlinear(problem, propagate_reference(problem)[0].astype(float))
    out = np.empty((problem.tau.size, 12))
    status, _, steps = engine.integrate(MODELS["relative"], problem.y0, problem.p,
                                        problem.tau, problem.rtol, problem.atol, 0.0,
                                        10_000_000, out)
    assert status == 0 and steps < 40                  # 29-30 steps
    dL, da = _errors(problem, out, ref)
    assert dL <= bound and da <= 1e-14, (dL, da)


def test_the_dataset_names_the_integrator_that_ran():
    from coulomb_tether.simulation import simulate_arrays

    short = {"simulation.duration": 3600.0, "simulation.samples": 5}
    radial = simulate_arrays(load_scenario("radial-regulation").replace(short))
    assert radial.attrs["integrator"] == "Taylor series of order 15, Jorba-Zou step"
    normal = simulate_arrays(load_scenario("orbit-normal-regulation").replace(short),
                             model="nonlinear")
    assert normal.attrs["integrator"] == "Taylor series of order 15, Jorba-Zou step"
    srp = simulate_arrays(load_scenario("along-track-srp").replace(short),
                          model="nonlinear")
    assert srp.attrs["integrator"] == "Taylor series of order 15, Jorba-Zou step"
    inertial = simulate_arrays(load_scenario("along-track-srp").replace(
        {**short, "simulation.dynamics": "inertial"}), model="nonlinear")
    assert inertial.attrs["integrator"].startswith("Verner 9(8)")
    scipy = simulate_arrays(load_scenario("radial-regulation").replace(short),
                            model="nonlinear", engine="scipy")
    assert scipy.attrs["integrator"].startswith("scipy.integrate.solve_ivp")
    linear = simulate_arrays(load_scenario("radial-regulation").replace(short),
                             model="linear")
    assert "integrator" not in linear.attrs          # the linear model's own record


def test_edge_cases_match_the_pair(w1):
    """Found in review: rtol = 0 (pure absolute) goes to the pair; an empty sample set
    leaves every output untouched; every sample at a step's end is the step's state."""
    assert not engine.uses_series(MODELS["relative"], 0.0)
    n = 3
    P = np.broadcast_to(w1.p, (n, w1.p.size)).copy()
    Y0 = np.repeat(w1.y0[None], n, axis=0)
    out = np.full((n, 0, 12), np.nan)
    status, t_stop, steps = np.full(n, -1), np.full(n, -1.0), np.full(n, -1)
    engine.integrate_batch(MODELS["relative"], Y0, P, np.empty(0), w1.rtol, w1.atol,
                           np.zeros(n), 100, out, status, t_stop, steps)
    assert (status == -1).all() and (t_stop == -1.0).all() and (steps == -1).all()
    # the end of W1's 10th step twice in the sample times: both copies are the state
    # there (tau - t at a step's end is not h to the last bit, so the series evaluated
    # at it differs from the state in the last bits: measured in 81 of 85 step ends)
    out = np.empty((2, 12))
    status, t_stop, _ = taylor.integrate_run(MODELS["relative"], w1.y0, w1.p, w1.tau[[0, -1]],
                                             w1.rtol, w1.atol, 0.0, 10, out)
    assert status == 4                       # ten steps, ended at t_stop
    tau = np.array([w1.tau[0], t_stop, t_stop, w1.tau[-1]])
    out = np.full((tau.size, 12), np.nan)
    taylor.integrate_run(MODELS["relative"], w1.y0, w1.p, tau, w1.rtol, w1.atol, 0.0, 10,
                         out)
    assert np.array_equal(out[1], out[2]) and np.isnan(out[3]).all()


def test_lean_kernel_gives_the_bits_of_the_general_one(w1):
    # the lean kernel leaves out the series and events a lean run does not use; what it
    # keeps is the same arithmetic, with no contraction left to the compiler (the
    # series fuses its multiply-adds explicitly), so a lean run gets the same bits from
    # both; the rule gives a lean run the lean kernel alone, and the lanes in an
    # ensemble (test_lanes, test_ensemble: bit for bit)
    A = np.array([[0.0, 1.0, 0.0], [-2.0, -0.3, 0.1], [0.0, 0.2, -0.5]])
    x0 = np.array([1.0, -0.5, 0.25])
    for model, y0, prm, tau in ((MODELS["relative"], w1.y0, w1.p, w1.tau),
                                (MODELS["linear"], x0, linear_params(A),
                                 np.linspace(0.0, 20.0, 101))):
        runs = []
        for kernel in (taylor.integrate_run, taylor.integrate_run_lean):
            out = np.full((tau.size, y0.size), np.nan)
            runs.append((kernel(model, y0, prm, tau, w1.rtol, w1.atol, 0.0, 10**6, out), out))
        (first, a), (second, b) = runs
        assert first == second and first[0] == 0 and np.isfinite(a).all()
        assert np.array_equal(a, b)
    assert engine._lean_run(MODELS["relative"], w1.p)
    limited = w1.p.copy()
    limited[Q_MAX] = 1.0
    assert not engine._lean_run(MODELS["relative"], limited)


#: runs beyond charge control about a constant reference (scenario, overrides): the
#: perturbations, reference profiles (with and without feedforward, in a compensated
#: plasma) and the charge limit, without thrusters and with the thrust laws
GENERAL = {
    "perturbed": ("radial-regulation", SRP),
    "ramp": ("radial-expand", {}),
    "ramp, compensated plasma": ("radial-expand", {"plasma.debye_length": 40.0}),
    "smooth": ("radial-expand-smooth", {}),
    "smooth, no feedforward": ("radial-expand-smooth", {"reference.feedforward": False}),
    "smooth, compensated Yukawa plasma": ("radial-expand-smooth", {
        "plasma.debye_length": 60.0, "plasma.screening": "yukawa"}),
    # the first transition asks for L''_ref L_ref^2 = -16 Q0 beyond q_max^2 = 9.0 Q0
    "smooth contraction, saturating": ("radial-expand-smooth", {
        "reference.L1": 15.0, "control.q_max": 2.5e-6}),
    "smooth contraction, saturating, plasma": ("radial-expand-smooth", {
        "reference.L1": 15.0, "control.q_max": 2.5e-6, "plasma.debye_length": 40.0}),
    # the thrust laws, whose thrusts scale with L_ref(t), about a ramp
    "along-track ramp": ("along-track-expand", {}),
    "orbit-normal ramp": ("orbit-normal-contract", {}),
    # q_max below the charge the regulations command (Q_max = 0.148 Q0 where Q peaks at
    # 0.26 Q0 along-track, 1.018 Q0 where it peaks at 1.033 Q0 orbit-normal)
    "along-track, saturating": ("along-track-regulation", {"control.q_max": 3.2e-7}),
    "orbit-normal, saturating": ("orbit-normal-regulation", {"control.q_max": 8.4e-7}),
    "along-track SRP": ("along-track-srp", {}),
    "orbit-normal SRP": ("orbit-normal-srp", {}),
}

#: the branches the first coefficient's random states meet, where the limit saturates
BRANCHES = {"smooth contraction, saturating": {0.0, -1.0},
            "smooth contraction, saturating, plasma": {0.0, -1.0},
            "along-track, saturating": {0.0, -1.0, 1.0},
            "orbit-normal, saturating": {0.0, 1.0}}


def _general(case, **more):
    name, overrides = GENERAL[case]
    return build(load_scenario(name).replace({**overrides, **more}))


def _charge(t, y, p):
    r, v = y[0:3] - y[6:9], y[3:6] - y[9:12]
    L = np.sqrt(r @ r)
    return commanded_charge(t, L, (r @ v) / L, p)


@pytest.mark.parametrize("case", GENERAL)
def test_first_coefficient_is_the_right_hand_side_beyond_charge_only(case):
    """At random states and times, a third of them inside each transition of a smooth
    profile; with the charge limit on both branches, and the branch the jet takes is
    the one the right-hand side clips on."""
    problem = _general(case)
    p = problem.p
    rng = np.random.default_rng(4)
    times = np.concatenate([rng.uniform(0.0, problem.tau[-1], 10),
                            p[REF_T0] + p[REF_SIG0] * rng.uniform(-3, 3, 10),
                            p[REF_T1] + p[REF_SIG1] * rng.uniform(-3, 3, 10)])
    branches = set()
    for t in times:
        y0 = problem.y0 + rng.normal(scale=0.05, size=12)
        f = np.empty(12)
        rhs_relative(t, y0, p, f)
        X = np.zeros((3, 12))
        X[0] = y0
        branch = taylor._jet(MODELS["relative"], X, np.zeros((3, taylor.NAUX)), 2, p, t)
        # (the terms of rho'' cancel to 1e-14 of the largest: measured 9.2e-15)
        np.testing.assert_allclose(X[1], f, rtol=1e-13, atol=2e-14 * np.abs(f).max())
        Q, saturated = _charge(t, y0, p)
        assert (branch != 0.0) == saturated and branch in (0.0, np.sign(Q)), (t, Q)
        branches.add(branch)
    if case in BRANCHES:
        assert branches == BRANCHES[case]


@pytest.mark.parametrize("case, p, runs", [
    ("perturbed", 4, (12, 24, 48)), ("perturbed", 5, (12, 24, 48)),
    ("smooth", 4, (96, 192, 384)), ("smooth", 5, (96, 192, 384))])
def test_order_of_convergence_beyond_charge_only(case, p, runs):
    """Perturbed and about a smooth profile (transitions widened to sigma = 1500 and 2500
    s, 0.11 and 0.18 tau, so that the fixed steps resolve the first, centred at 1.75 tau).
    The extended-precision reference covers neither: Verner's pair at rtol 1e-14 stands
    in, its own error (its distance from the pair at 1e-13, 1.8e-15) far below the
    errors measured (down to 2.6e-13). Measured orders 4.03, 4.03; 5.10, 5.07 perturbed,
    3.99, 4.00; 4.96, 4.98 smooth."""
    if case == "smooth":
        problem = build(load_scenario("radial-expand-smooth").replace(
            {"reference.sigma": [1500.0, 2500.0]}, remove=["control.q_max"]))
    else:
        problem = _general(case)
    _assert_order_against_the_pair(MODELS["relative"], problem.y0, problem.p, p, 3.0, runs)


#: the series (default tolerance) against the pair at rtol 1e-13, each restarted at
#: the profile's breaks by propagate: the largest difference in the state (units of
#: L0, L0 per tau) over the scenario's 3 days
AGREEMENT = {"perturbed": 1e-12,                           # measured 2.5e-13
             "ramp": 2e-13,                                # 3.4e-14
             "ramp, compensated plasma": 5e-13,            # 2.4e-14
             "smooth": 5e-13,                              # 3.3e-14
             "smooth, no feedforward": 5e-13,              # 5.2e-14
             "smooth, compensated Yukawa plasma": 5e-13,   # 3.3e-14
             "smooth contraction, saturating": 5e-13,      # 1.1e-14 (default pair: 6.2e-11)
             "smooth contraction, saturating, plasma": 5e-13,   # 1.8e-14
             # the thrust laws
             "along-track ramp": 5e-13,                    # 8.1e-15
             "orbit-normal ramp": 5e-13,                   # 9.5e-15
             "along-track, saturating": 5e-13,             # 3.0e-14
             "orbit-normal, saturating": 5e-13,            # 1.0e-14
             "along-track SRP": 1e-12,                     # 3.0e-13
             "orbit-normal SRP": 1e-12}                    # 2.3e-13


@pytest.mark.parametrize("case", GENERAL)
def test_the_series_agrees_with_the_pair_beyond_charge_only(case, monkeypatch):
    problem = _general(case)
    assert engine.uses_series(MODELS["relative"], problem.rtol)
    series = propagate(problem)
    across = np.empty_like(series)
    if problem.p[REF_KIND] == 1.0:
        # the series alone, over the ramp's corners without a restart: its steps end there
        status, _, _ = taylor.integrate_run(MODELS["relative"], problem.y0, problem.p,
                                            problem.tau, problem.rtol, problem.atol, 0.0,
                                            10**7, across)
        assert status == 0
    monkeypatch.setattr(engine, "integrate", engine._integrate_any)
    pair = propagate(problem, rtol=1e-13, atol=1e-15)
    error = np.abs(series - pair).max()
    assert error < AGREEMENT[case], error
    if problem.p[REF_KIND] == 1.0:
        assert np.abs(across - pair).max() < AGREEMENT[case]


def test_the_series_switches_where_the_pairs_charge_saturates():
    """The smooth contraction's first transition drives the charge into its limit and
    out again: the series ends a step at each crossing of its unclipped charge; the
    pair (rtol 1e-13, no events: it clips pointwise) crosses at the same times, found
    on its dense samples; the trajectories agree."""
    problem = _general("smooth contraction, saturating", **{
        "simulation.duration": 480.0, "simulation.samples": 48001})
    p = problem.p
    qmax = p[Q_MAX]
    model = MODELS["relative"]
    # the series' step ends (one step more per call) and its state there
    switches = []
    out = np.empty((2, 12))
    for k in range(1, 1000):
        status, t_stop, _ = taylor.integrate_run(model, problem.y0, p, problem.tau[[0, -1]],
                                                 problem.rtol, problem.atol, 0.0, k, out)
        if status == 0:
            break
        taylor.integrate_run(model, problem.y0, p, np.array([0.0, t_stop]), problem.rtol,
                             problem.atol, 0.0, k, out)
        if abs(abs(_charge(t_stop, out[-1], _unlimited(p))[0]) - qmax) < 1e-9 * qmax:
            switches.append(t_stop)
    series = np.empty((problem.tau.size, 12))
    taylor.integrate_run(model, problem.y0, p, problem.tau, problem.rtol, problem.atol, 0.0,
                         10**7, series)
    pair = np.empty_like(series)
    engine._integrate_any(model, problem.y0, p, problem.tau, 1e-13, 1e-15, 0.0, 10**7, pair)
    gap = np.array([abs(_charge(t, y, _unlimited(p))[0]) - qmax
                    for t, y in zip(problem.tau, pair)])
    k = np.flatnonzero(np.diff(np.sign(gap)))
    crossings = problem.tau[k] - gap[k] * (problem.tau[k + 1] - problem.tau[k]) / (
        gap[k + 1] - gap[k])
    assert len(crossings) == 2 and len(switches) == 2      # into the limit and out
    # measured 3.4e-11 and 1.2e-11 tau (0.5 and 0.2 microseconds), 1.8e-15 in the state
    assert np.abs(np.array(switches) - crossings).max() < 1e-10, (switches, crossings)
    assert np.abs(series - pair).max() < 1e-13


def _unlimited(p):
    q = p.copy()
    q[Q_MAX] = 0.0
    return q


#: the linear model about a moving reference (model 3), by the series: the built-in
#: reconfigurations with a linear model, the charge limit, feedforward, a compensated
#: plasma, the rotating SRP disturbance; (scenario, overrides)
LTV = {
    "ramp": ("radial-expand", {}),
    "smooth": ("radial-expand-smooth", {}),                    # with feedforward
    "smooth, no feedforward": ("radial-expand-smooth", {"reference.feedforward": False}),
    "along-track ramp": ("along-track-expand", {}),
    "orbit-normal ramp": ("orbit-normal-expand", {}),
    "smooth, compensated Yukawa plasma": ("radial-expand-smooth", {
        "plasma.debye_length": 60.0, "plasma.screening": "yukawa"}),
    "smooth contraction, saturating": ("radial-expand-smooth", {
        "reference.L1": 15.0, "control.q_max": 2.5e-6}),
    "ramp, SRP": ("radial-expand", SRP),
    "constant, limited": ("radial-regulation", {"control.q_max": 1.5e-6}),
}


def _ltv(case, **more):
    """``(problem, p of rhs_ltv, x0)``: the run as the simulation starts it (the SRP
    disturbance as :func:`~coulomb_tether.simulation.linear_run` passes it)."""
    name, overrides = LTV[case]
    scn = load_scenario(name).replace({**overrides, **more})
    problem = build(scn)
    a1, a2 = problem.p[PERTURB1:PERTURB1 + 3], problem.p[PERTURB2:PERTURB2 + 3]
    da = (a1 - a2) * problem.l0 if (np.any(a1) or np.any(a2)) else None
    x0 = linear.initial_state(problem, scn.to_dict()["initial"])
    return problem, ltv_params(problem, da), x0, da


def _jet_ltv(prm, x, t, order=2):
    X = np.zeros((order + 1, 6))
    X[0] = x
    A = np.zeros((order + 1, taylor.naux(MODELS["ltv"], prm)))
    branch = taylor._jet(MODELS["ltv"], X, A, order, prm, t)
    return X, branch


@pytest.mark.parametrize("case", LTV)
def test_ltv_first_coefficient_is_the_right_hand_side(case):
    """At random states (offsets of 0.3 m and 0.3 rad, and their rates) and times, a
    third inside each transition of a smooth profile; the branch the jet takes is the
    one the input law clips on, and both occur where the charge is limited."""
    problem, prm, _, _ = _ltv(case)
    p = problem.p
    rng = np.random.default_rng(5)
    times = rng.uniform(0.0, problem.tau[-1], 30)
    if p[REF_KIND] == 2.0:
        times[10:20] = p[REF_T0] + p[REF_SIG0] * rng.uniform(-3, 3, 10)
        times[20:] = p[REF_T1] + p[REF_SIG1] * rng.uniform(-3, 3, 10)
    u = np.empty(len(problem.config.inputs))
    branches = set()
    worst = 0.0
    for t in times:
        x = rng.normal(scale=0.3, size=6)
        f = np.empty(6)
        rhs_ltv(t, x, prm, f)
        X, branch = _jet_ltv(prm, x, t)
        # the right-hand side forms the charge input as a difference of the reference
        # charge's input, (Q f - q_ref) l0 / L_ref^2: its rounding is of that size
        lr, _, lrdd = reference_state(t, p)
        big = abs(reference_charge(lr, lrdd, p[3], p[25] != 0.0)) * problem.l0 / lr**2
        scale = max(np.abs(f).max(), big)
        worst = max(worst, np.abs(X[1] - f).max() / scale)
        Q, saturated = ltv_inputs(t, x, prm, u)
        assert (branch != 0.0) == saturated and branch in (0.0, np.sign(Q)), (t, Q)
        branches.add(branch)
    assert worst < 2e-14, worst       # measured <= 5.1e-15 (along-track), 2.4e-15 limited
    if (p[Q_MAX] != 0.0 and "smooth" not in case) or "saturating" in case:
        assert len(branches) == 2, branches


@pytest.mark.parametrize("p, runs", [(4, (96, 192, 384)), (5, (96, 192, 384))])
def test_ltv_order_of_convergence_about_a_smooth_profile(p, runs):
    """Fixed steps against Verner's pair at rtol 1e-14 (its distance from the pair at
    1e-13 stands for its own error), the transitions widened as in
    :func:`test_order_of_convergence_beyond_charge_only`, from an offset state."""
    problem, prm, _, _ = _ltv("smooth", **{"reference.sigma": [1500.0, 2500.0]})
    x0 = np.array([0.05, 0.01, 0.3, -0.02, 0.02, 0.01])
    _assert_order_against_the_pair(MODELS["ltv"], x0, prm, p, 3.0, runs)


#: the linear model about the reference by the series (default tolerance) against
#: Verner's pair at rtol 1e-13, both through propagate_time_varying (restarts at the
#: profile's breaks): the largest difference in the state (m, rad, per tau) over the
#: scenario's 3 days. The pair at the default tolerance, for scale: 1.9e-12 (ramp),
#: 3.6e-13 (smooth), 8.4e-13, 1.7e-12, 1.6e-13, 3.7e-13, 1.6e-12, 1.4e-12, 6.3e-13
LTV_AGREEMENT = {"ramp": 5e-13,                               # measured 6.3e-14
                 "smooth": 1e-13,                             # 1.0e-14
                 "smooth, no feedforward": 5e-12,             # 7.0e-13
                 "along-track ramp": 2e-13,                   # 2.9e-14
                 "orbit-normal ramp": 5e-14,                  # 3.8e-15
                 "smooth, compensated Yukawa plasma": 1e-13,  # 1.1e-14
                 "smooth contraction, saturating": 2e-12,     # 3.8e-13
                 "ramp, SRP": 5e-13,                          # 8.3e-14
                 "constant, limited": 1e-13}                  # 1.2e-14


@pytest.mark.parametrize("case", LTV)
def test_ltv_series_agrees_with_the_pair(case, monkeypatch):
    problem, prm, x0, da = _ltv(case)
    assert engine.uses_series(MODELS["ltv"], problem.rtol)
    series = linear.propagate_time_varying(problem, x0, da)
    monkeypatch.setattr(engine, "integrate", engine._integrate_any)
    pair = linear.propagate_time_varying(replace(problem, rtol=1e-13, atol=1e-15), x0, da)
    error = np.abs(series - pair).max()
    assert error < LTV_AGREEMENT[case], error


def test_ltv_switches_where_the_pairs_charge_saturates():
    """The smooth contraction's first transition drives the linear model's charge into
    its limit and out again: the series' steps end at the crossings of its unclipped
    charge, where the pair's dense samples (rtol 1e-13, clipped pointwise) cross."""
    problem, prm, x0, _ = _ltv("smooth contraction, saturating", **{
        "simulation.duration": 480.0, "simulation.samples": 48001})
    model = MODELS["ltv"]
    qmax = prm[Q_MAX]
    free = prm.copy()
    free[Q_MAX] = 0.0
    u = np.empty(1)

    def gap(t, x):
        return abs(ltv_inputs(t, x, free, u)[0]) - qmax

    switches = []
    out = np.empty((2, 6))
    for k in range(1, 1000):
        status, t_stop, _ = taylor.integrate_run(model, x0, prm, problem.tau[[0, -1]],
                                                 problem.rtol, problem.atol, 0.0, k, out)
        if status == 0:
            break
        taylor.integrate_run(model, x0, prm, np.array([0.0, t_stop]), problem.rtol,
                             problem.atol, 0.0, k, out)
        if abs(gap(t_stop, out[-1])) < 1e-9 * qmax:
            switches.append(t_stop)
    series = np.empty((problem.tau.size, 6))
    taylor.integrate_run(model, x0, prm, problem.tau, problem.rtol, problem.atol, 0.0,
                         10**7, series)
    pair = np.empty_like(series)
    engine._integrate_any(model, x0, prm, problem.tau, 1e-13, 1e-15, 0.0, 10**7, pair)
    g = np.array([gap(t, y) for t, y in zip(problem.tau, pair)])
    k = np.flatnonzero(np.diff(np.sign(g)))
    crossings = problem.tau[k] - g[k] * (problem.tau[k + 1] - problem.tau[k]) / (
        g[k + 1] - g[k])
    assert len(crossings) == 2 and len(switches) == 2      # into the limit and out
    # measured 3.4e-11 and 1.2e-11 tau (0.5 and 0.2 microseconds), as the relative
    # equations' switches; 3.8e-13 m per tau in dL' (1.1e-12 of it)
    assert np.abs(np.array(switches) - crossings).max() < 1e-10, (switches, crossings)
    assert np.abs(series - pair).max() < 2e-12


def test_ltv_ensemble_runs_are_their_single_runs():
    """The series takes the runs of a batch one by one: each gets its own bits."""
    problem, prm, x0, _ = _ltv("smooth contraction, saturating")
    rng = np.random.default_rng(3)
    Y0 = x0 + rng.normal(scale=0.05, size=(3, 6))
    P = np.broadcast_to(prm, (3, prm.size)).copy()
    out = np.empty((3, problem.tau.size, 6))
    status, t_stop, steps = np.empty(3, np.int64), np.empty(3), np.empty(3, np.int64)
    engine.integrate_many(MODELS["ltv"], Y0, P, problem.tau, problem.rtol, problem.atol,
                          np.zeros(3), 10**7, out, status, t_stop, steps, 2)
    for r in range(3):
        one = np.empty((problem.tau.size, 6))
        assert engine.integrate(MODELS["ltv"], Y0[r], prm, problem.tau, problem.rtol,
                                problem.atol, 0.0, 10**7, one)[0] == status[r] == 0
        assert np.array_equal(one, out[r])
