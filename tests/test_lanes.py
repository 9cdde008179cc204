"""The batch engine: runs stepped side by side in vector lanes never see each other.

Every run of :func:`coulomb_tether.dynamics.engine.integrate_batch` must get exactly the
bits it gets integrated alone (:func:`~coulomb_tether.dynamics.engine.integrate`, a batch
of one), whatever its lane mates, their order, the block size or the thread count, on
the vectorised charge-only path and on the general path (thrusters, perturbations,
plasma, the inertial and the linear models), and when some lanes stop early and take
the next run.

Every relative run and the linear model go to the Taylor series by the engine's rule
(:func:`~coulomb_tether.dynamics.engine.uses_series`): charge-only runs side by side in
its vector lanes (:func:`~coulomb_tether.dynamics.taylor.integrate_lanes`, while a
single run is scalar code from the same source), every other run one at a time;
``method = "pair"`` sends them to the Runge-Kutta lanes instead (the stepper the rule
uses for the inertial form and looser tolerances), so both engines are held to the same
properties.
"""

import numpy as np
import pytest

from coulomb_tether import load_scenario
from coulomb_tether.dynamics import engine, taylor
from coulomb_tether.dynamics.equations import LANES, MODELS, lean, linear_params, to_inertial
from coulomb_tether.dynamics.problem import build, initial_offsets

RUNS = LANES * 2 + 5       # full lanes, then refills, then a partial last round


def _initial_states(problem, scenario, n, seed, **spread):
    rng = np.random.default_rng(seed)
    base = scenario.to_dict()["initial"]
    Y0 = np.empty((n, 12))
    for i in range(n):
        values = dict(base, **{k: rng.uniform(-v, v) for k, v in spread.items()})
        Y0[i] = initial_offsets(problem.config, values, problem.l0, problem.omega,
                                *problem.masses)
    return Y0


METHODS = ("rule", "pair")


def _batch(model, Y0, P, tau, rtol, atol, contact, max_steps=10_000_000, method="rule"):
    n = Y0.shape[0]
    out = np.full((n, tau.size, Y0.shape[1]), np.nan)
    status, t_stop, steps = np.empty(n, np.int64), np.empty(n), np.empty(n, np.int64)
    if method == "pair":
        engine._step_batch(engine.ANY, model, Y0, P, tau, rtol, atol, contact, max_steps,
                           out, status, t_stop, steps)
    else:
        engine.integrate_batch(model, Y0, P, tau, rtol, atol, contact, max_steps, out,
                               status, t_stop, steps)
    return out, status, t_stop, steps


def _single(model, y0, p, tau, rtol, atol, contact, max_steps=10_000_000, method="rule"):
    out = np.full((tau.size, y0.size), np.nan)
    run = engine._integrate_any if method == "pair" else engine.integrate
    status, t_stop, steps = run(model, y0, p, tau, rtol, atol, contact, max_steps, out)
    return out, status, t_stop, steps


def _assert_runs_equal_singles(model, Y0, P, tau, rtol, atol, contact, **kw):
    out, status, t_stop, steps = _batch(model, Y0, P, tau, rtol, atol, contact, **kw)
    for k in range(Y0.shape[0]):
        o, s, ts, ns = _single(model, Y0[k], P[k], tau, rtol, atol, contact[k], **kw)
        assert (status[k], steps[k]) == (s, ns), k
        assert np.array_equal(t_stop[k], ts, equal_nan=True), k
        assert np.array_equal(out[k], o, equal_nan=True), k
    return out, status, t_stop, steps


def _nonlinear_case(name, overrides=None, dynamics="relative"):
    scn = load_scenario(name).replace({"simulation.duration": 20000.0,
                                       "simulation.samples": 57, **(overrides or {})})
    problem = build(scn)
    spread = {"dL": 0.5, problem.config.angles[0]: 0.05}
    Y0 = _initial_states(problem, scn, RUNS, 7, **spread)
    if dynamics == "inertial":
        Y0 = to_inertial(0.0, Y0, problem.rn)
    P = np.broadcast_to(problem.p, (RUNS, problem.p.size)).copy()
    return problem, Y0, P


@pytest.mark.parametrize("name, overrides, dynamics, vectorised, series", [
    ("radial-regulation", None, "relative", True, True),
    ("radial-regulation", None, "inertial", False, False),
    ("radial-regulation", {"plasma.debye_length": 40.0}, "relative", False, True),
    ("radial-regulation", {"control.q_max": 2e-6}, "relative", False, True),
    ("radial-expand-smooth", {"reference.L1": 15.0, "control.q_max": 2.5e-6}, "relative",
     False, True),
    ("along-track-srp", None, "relative", False, True),
    ("along-track-expand", {"control.q_max": 3.2e-7}, "relative", False, True),
    ("along-track-regulation", None, "relative", False, True),
    ("orbit-normal-regulation", None, "relative", False, True),
])
def test_every_lane_gets_the_bits_of_its_single_run(name, overrides, dynamics, vectorised,
                                                    series):
    problem, Y0, P = _nonlinear_case(name, overrides, dynamics)
    if dynamics == "relative":
        assert bool(lean(problem.p)) == vectorised
    assert engine.uses_series(MODELS[dynamics], problem.rtol) == series
    for method in METHODS if series else ("rule",):
        _assert_runs_equal_singles(MODELS[dynamics], Y0, P, problem.tau, problem.rtol,
                                   problem.atol, np.zeros(RUNS), method=method)


def test_lean_lanes_with_parameters_of_their_own_get_the_bits_of_their_single_runs():
    """Charge-only runs side by side in the series' vector lanes, each with its own
    gains, masses, orbit radius and reference charge (every parameter the lanes'
    series reads), with and without feedforward: each lane reads its own."""
    from coulomb_tether.dynamics.layout import C1, C2, FEEDFORWARD, Q_REF, RN, W1, W2

    problem, Y0, P = _nonlinear_case("radial-regulation")
    rng = np.random.default_rng(11)
    for col in (C1, C2, RN, Q_REF):
        P[:, col] *= rng.uniform(0.8, 1.2, RUNS)
    P[:, W1] = rng.uniform(0.3, 0.7, RUNS)
    P[:, W2] = 1.0 - P[:, W1]
    P[::3, FEEDFORWARD] = 1.0
    assert all(lean(P[k]) for k in range(RUNS))
    out = _assert_runs_equal_singles(0, Y0, P, problem.tau, problem.rtol, problem.atol,
                                     np.zeros(RUNS))[0]
    # and the parameters do reach the lanes: the runs differ
    assert np.abs(out[:, -1] - out[0, -1]).max(axis=1)[1:].min() > 1e-6


def test_a_mixed_batch_gives_each_run_the_bits_of_its_single_run():
    """Series runs of every kind in one batch: charge only, a charge limit, a smooth
    profile that saturates it, perturbations, thrusters with perturbations."""
    srp = load_scenario("along-track-srp").to_dict()["srp"]
    cases = [("radial-regulation", None), ("radial-regulation", {"control.q_max": 2e-6}),
             ("radial-expand-smooth", {"reference.L1": 15.0, "control.q_max": 2.5e-6}),
             ("radial-regulation", {"srp." + k: v for k, v in srp.items()}),
             ("along-track-srp", None)]
    problem, Y0, P = _nonlinear_case(*cases[0])
    for c, case in enumerate(cases[1:], 1):
        _, Yc, Pc = _nonlinear_case(*case)
        Y0[c::len(cases)], P[c::len(cases)] = Yc[c::len(cases)], Pc[c::len(cases)]
    assert engine.uses_series(0, problem.rtol)      # every run of the batch, then
    _assert_runs_equal_singles(0, Y0, P, problem.tau, problem.rtol, problem.atol,
                               np.zeros(RUNS))


def test_a_mixed_batch_of_thrust_runs_gives_each_run_the_bits_of_its_single_run():
    """Along-track and orbit-normal regulations (some of them across the azimuth's
    branch cut, where the series shortens its steps), with SRP, about a ramp, with a
    charge limit (along-track, and orbit-normal about a ramp), and charge-only radial
    runs in one batch, all on the series."""
    problem, Y0, P = _nonlinear_case("along-track-regulation")
    short = {"simulation.duration": 20000.0, "simulation.samples": 57}
    for k, (name, more) in enumerate((("along-track-srp", {}),
                                      ("orbit-normal-regulation", {}),
                                      ("radial-regulation", {}),
                                      ("along-track-expand", {}),
                                      ("along-track-regulation", {"control.q_max": 1e-6}),
                                      ("orbit-normal-contract", {"control.q_max": 5.9e-7})),
                                     1):
        P[k::7] = build(load_scenario(name).replace({**short, **more})).p
    for k in range(0, RUNS, 5):                  # past the cut: psi 3.0 at 3 rad/tau
        Y0[k] = initial_offsets(problem.config, {"dL": 0.0, "psi": 3.0, "phi": 0.1,
                                                 "dL_rate": 0.0,
                                                 "psi_rate": 3.0 * problem.omega,
                                                 "phi_rate": 0.0},
                                problem.l0, problem.omega, *problem.masses)
    assert engine.uses_series(0, problem.rtol)      # every run of the batch, then
    _assert_runs_equal_singles(0, Y0, P, problem.tau, problem.rtol, problem.atol,
                               np.zeros(RUNS))


@pytest.mark.parametrize("method", METHODS)
def test_linear_model_lanes_equal_single_runs(method):
    rng = np.random.default_rng(3)
    n = 6
    A = rng.normal(size=(n, n)) - 3.0 * np.eye(n)
    p = linear_params(A)
    Y0 = rng.normal(size=(RUNS, n))
    P = np.broadcast_to(p, (RUNS, p.size)).copy()
    tau = np.linspace(0.0, 5.0, 41)
    _assert_runs_equal_singles(MODELS["linear"], Y0, P, tau, 1e-11, 1e-13, np.zeros(RUNS),
                               method=method)


def test_result_does_not_depend_on_order_block_or_threads():
    import numba

    problem, Y0, P = _nonlinear_case("radial-regulation")
    tau, rtol, atol = problem.tau, problem.rtol, problem.atol
    perm = np.random.default_rng(5).permutation(RUNS)
    for method in METHODS:
        ref = _batch(0, Y0, P, tau, rtol, atol, np.zeros(RUNS), method=method)
        shuffled = _batch(0, Y0[perm], P[perm], tau, rtol, atol, np.zeros(RUNS),
                          method=method)
        for a, b in zip(ref, shuffled):
            assert np.array_equal(a[perm], b)
    ref = _batch(0, Y0, P, tau, rtol, atol, np.zeros(RUNS))
    previous = numba.get_num_threads()
    try:
        for threads, block in ((1, 3), (numba.config.NUMBA_NUM_THREADS, 11)):
            numba.set_num_threads(threads)
            out = np.empty_like(ref[0])
            status, t_stop, steps = (np.empty(RUNS, np.int64), np.empty(RUNS),
                                     np.empty(RUNS, np.int64))
            engine.integrate_many(0, Y0, P, tau, rtol, atol, np.zeros(RUNS), 10_000_000,
                                  out, status, t_stop, steps, block)
            for a, b in zip(ref, (out, status, t_stop, steps)):
                assert np.array_equal(a, b)
    finally:
        numba.set_num_threads(previous)


@pytest.mark.parametrize("method", METHODS)
def test_stopped_runs_free_their_lanes_without_touching_the_others(table41, method):
    """Collisions, non-finite states and the step budget stop single lanes; the lane
    takes the next run and every run still matches its single integration."""
    scn = table41.replace({"simulation.duration": 43200.0, "simulation.samples": 101})
    problem = build(scn)
    Y0 = _initial_states(problem, scn, RUNS, 9, dL=0.5, psi=0.05)
    lc = problem.l0 * problem.omega
    colliding = [1, 4, 17, 30]
    for k in colliding:                       # closing at 1 m/s: contact within a minute
        Y0[k, 3:6] += 0.5 / lc * (Y0[k, 6:9] - Y0[k, 0:3])
        Y0[k, 9:12] -= 0.5 / lc * (Y0[k, 6:9] - Y0[k, 0:3])
    Y0[9, 0] = np.inf                         # non-finite from the start
    P = np.broadcast_to(problem.p, (RUNS, problem.p.size)).copy()
    contact = np.full(RUNS, (problem.radii[0] + problem.radii[1]) / problem.l0)
    out, status, t_stop, _ = _assert_runs_equal_singles(
        0, Y0, P, problem.tau, problem.rtol, problem.atol, contact, method=method)
    assert list(np.flatnonzero(status == 1)) == colliding
    assert status[9] == 2 and (status[[k for k in range(RUNS)
                                       if k not in colliding + [9]]] == 0).all()
    # closing at 1 m/s from about 25 m to r1 + r2 = 1 m (measured 24.43-24.44 s)
    assert (t_stop[colliding] / problem.omega > 20.0).all()
    assert (t_stop[colliding] / problem.omega < 30.0).all()
    # the step budget stops every lane at the same count
    out, status, t_stop, steps = _assert_runs_equal_singles(
        0, Y0[:LANES + 3], P[:LANES + 3], problem.tau, problem.rtol, problem.atol,
        np.zeros(LANES + 3), max_steps=5, method=method)
    finite = np.isfinite(Y0[:LANES + 3]).all(axis=1)
    assert (status[finite] == 4).all() and (steps[finite] == 5).all()


@pytest.mark.parametrize("method", METHODS)
def test_blow_ups_and_degenerate_intervals(method):
    """A NaN derivative at the start and a solution overflowing mid-run both end with
    status 2 (non-finite state), not a step-size underflow; a zero-length interval
    returns the initial state at every sample."""
    problem, Y0, P = _nonlinear_case("radial-regulation")
    Y0 = Y0[:3].copy()
    Y0[1] = 0.0                               # both craft at the chief: 0/0 in the RHS
    out, status, t_stop, _ = _assert_runs_equal_singles(
        0, Y0, P[:3], problem.tau, problem.rtol, problem.atol, np.zeros(3), method=method)
    assert list(status) == [0, 2, 0] and t_stop[1] == problem.tau[0]
    n = 4
    A = 50.0 * np.eye(n)                      # e^(50 t) overflows at ln(DBL_MAX)/50 = 14.196
    tau = np.linspace(0.0, 20.0, 11)
    Yl = np.ones((3, n))
    Pl = np.broadcast_to(linear_params(A), (3, 1 + n * n)).copy()
    _, status, t_stop, _ = _assert_runs_equal_singles(MODELS["linear"], Yl, Pl, tau,
                                                      1e-10, 1e-12, np.zeros(3),
                                                      method=method)
    # the last finite state comes before the overflow, within a step (measured 14.043)
    overflow = np.log(np.finfo(float).max) / 50.0
    if method == "pair":
        assert (status == 2).all() and (t_stop > 13.9).all() and (t_stop < overflow).all()
    else:
        # the series of order p overflows first: its last coefficient is formed as
        # 50 x_(p-1) = x(t) 50^p / (p-1)!, finite up to t = (ln DBL_MAX - ln(50^p/(p-1)!))
        # / 50 (13.578 for p = 13; measured 13.585, within a step of 0.014)
        from math import lgamma, log

        p = taylor.order(1e-10)
        first = (np.log(np.finfo(float).max) - (p * log(50.0) - lgamma(p))) / 50.0
        assert (status == 2).all() and (np.abs(t_stop - first) < 0.05).all()
    out, status, t_stop, steps = _batch(0, Y0[[0, 2]], P[:2], np.zeros(3), problem.rtol,
                                        problem.atol, np.zeros(2), method=method)
    assert (status == 0).all() and (steps == 0).all()
    assert np.array_equal(out, np.repeat(Y0[[0, 2]][:, None, :], 3, axis=1))
    # a step lost in the rounding of t (the steps of these runs are about 0.2 tau, the
    # spacing of doubles at 1e17 is 16): status 3 at the start, in the lanes as alone
    late = 1e17 + np.array([0.0, 1e3, 2e3])
    _, status, t_stop, steps = _assert_runs_equal_singles(
        0, Y0[[0, 2]], P[:2], late, problem.rtol, problem.atol, np.zeros(2), method=method)
    assert (status == 3).all() and (t_stop == late[0]).all() and (steps == 0).all()
    # on the series, a sample time that is not a number ends a run where the single
    # run ends it (before any step)
    for tau in ((np.array([0.0, 1.0, np.nan]), np.array([np.nan, 1.0, 2.0]))
                if method == "rule" else ()):
        for max_steps in (0, 3):
            _assert_runs_equal_singles(0, Y0[[0, 2]], P[:2], tau, problem.rtol,
                                       problem.atol, np.zeros(2), max_steps=max_steps,
                                       method=method)


@pytest.mark.parametrize("method", METHODS)
def test_contact_time_from_the_interpolant_matches_an_independent_integrator(table41,
                                                                             method):
    """The engines find a contact by bisecting the series or Verner's interpolant;
    solve_ivp (DOP853, its own dense output and root finder) on the same right-hand
    side finds the same time."""
    from scipy.integrate import solve_ivp

    from coulomb_tether.dynamics.equations import rhs

    scn = table41.replace({"simulation.duration": 43200.0, "simulation.samples": 101})
    problem = build(scn)
    Y0 = _initial_states(problem, scn, LANES + 3, 9, dL=0.5, psi=0.05)
    lc = problem.l0 * problem.omega
    for k in range(Y0.shape[0]):              # closing at 1.0-2.9 m/s
        v = (0.5 + 0.05 * k) / lc * (Y0[k, 6:9] - Y0[k, 0:3])
        Y0[k, 3:6] += v
        Y0[k, 9:12] -= v
    P = np.broadcast_to(problem.p, (Y0.shape[0], problem.p.size)).copy()
    contact = (problem.radii[0] + problem.radii[1]) / problem.l0
    _, status, t_stop, _ = _batch(0, Y0, P, problem.tau, problem.rtol, problem.atol,
                                  np.full(Y0.shape[0], contact), method=method)
    assert (status == 1).all()

    def fun(t, y):
        dy = np.empty(12)
        rhs(0, t, y, problem.p, dy)
        return dy

    def gap(t, y):
        return np.sqrt(np.sum((y[0:3] - y[6:9]) ** 2)) - contact

    gap.terminal, gap.direction = True, -1
    worst = 0.0
    for k in (0, 5, LANES + 2):
        sol = solve_ivp(fun, (0.0, problem.tau[-1]), Y0[k], method="DOP853", rtol=1e-13,
                        atol=1e-15, events=gap)
        worst = max(worst, abs(t_stop[k] - sol.t_events[0][0]) / sol.t_events[0][0])
    assert worst < 1e-12, worst                     # measured 1.4e-14


def test_the_series_and_the_pair_agree_on_unequal_masses():
    """The two engines, each on its own right-hand side (the series' recurrences, the
    pair's lean lanes), on charge-only runs whose craft weigh 120 and 180 kg: the
    weights m2/M and m1/M of the Coulomb force differ, so each craft's term is seen."""
    problem, Y0, P = _nonlinear_case("radial-regulation", {"craft.mass": [120.0, 180.0]})
    assert P[0, 1] != P[0, 2]                      # W1 != W2
    contact = np.zeros(RUNS)
    series = _batch(0, Y0, P, problem.tau, problem.rtol, problem.atol, contact)[0]
    pair = _batch(0, Y0, P, problem.tau, problem.rtol, problem.atol, contact,
                  method="pair")[0]
    # both within their tolerance of the solution (measured 6.7e-14 in units of L0)
    assert np.abs(series - pair).max() < 1e-11
