"""Propagation benchmarks W1 (single run) and W2 (ensemble), side by side in one run.

W1: Table 4.1 radial regulation, nonlinear, 3 days, L/psi/theta at 2001 samples.
W2: 1,024 runs with randomised initial conditions (dL0 in [-1, 1] m, angles in
    [-0.1, 0.1] rad), every run's state at the same 2001 samples.

Engines, all measured here, now:
- ours:     coulomb_tether's engine as ``simulate`` runs it: for these charge-only runs
            the Taylor series of :mod:`coulomb_tether.dynamics.taylor` (the rule of
            ``engine.uses_series``), Encke relative form; for W2 eight runs side by
            side in the vector lanes of each thread (``taylor.integrate_lanes``); at
            the default tolerance and at heyoka's accuracy;
- pair:     the engine's Runge-Kutta stepper (Verner's 9(8) pair with its 8th-order
            interpolant), which the rule keeps for every other run, on W1;
- baseline: ``scipy.integrate.solve_ivp(DOP853, rtol=atol=1e-12)`` with a NumPy
            right-hand side in the inertial (Cowell) form of Eq. 4.48, SI units: the
            floor every user can write;
- heyoka:   the Taylor integrator on the same relative form, scaled, when the
            optional ``bench`` extra is installed (``pip install -e .[bench]``), at
            a ladder of tolerances (its default is machine epsilon).
Errors are against the extended-precision reference of
``coulomb_tether.dynamics.reference`` (80-bit GBS extrapolation, independent RHS).
"At matched accuracy" compares each of our rows with the fastest heyoka row whose L
error is no larger than ours.

Work per run: steps x order (Taylor terms) for the series and heyoka; right-hand-side
evaluations for the pair (16 per accepted step, 4 more for the interpolant in every
step that holds a sample, 2 for the initial step; rejected steps are not reported by
the engine and not counted). The floor of a W1 row is its work times the measured
cost of one unit (a series of that order, or one evaluation): what the method would
take with no step control and no samples.

    python benchmarks/bench_propagation.py           # full size (by hand)
    python benchmarks/bench_propagation.py --small   # what CI runs
"""

import argparse
import sys
import time

import numpy as np

import coulomb_tether as ct
from coulomb_tether import constants
from coulomb_tether.dynamics import engine, heyoka_peer, taylor
from coulomb_tether.dynamics.equations import MODELS, to_inertial, to_relative
from coulomb_tether.dynamics.observe import block_size
from coulomb_tether.dynamics.problem import build, initial_offsets
from coulomb_tether.dynamics.reference import propagate_reference
from coulomb_tether.simulation import observe_nonlinear


def _best(fn, repeat):
    best, result = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - t0)
    return best, result


def _interleaved(fns, rounds):
    """Best time of each of ``fns`` (name -> callable) over ``rounds`` rounds, each
    round calling every one in turn: on a host whose speed drifts, the engines are
    compared in the same moments. Returns (times, results), dicts by name."""
    times = {name: np.inf for name in fns}
    results = {}
    for _ in range(rounds):
        for name, fn in fns.items():
            t, results[name] = _best(fn, 1)
            times[name] = min(times[name], t)
    return times, results


# --------------------------------------------------------------------- engines

def ours(problem):
    out = np.empty((problem.tau.size, 12))
    engine.integrate(MODELS["relative"], problem.y0, problem.p, problem.tau, problem.rtol,
                     problem.atol, 0.0, 10_000_000, out)
    return out


def pair(problem):
    """The Runge-Kutta stepper on the same run (what the rule does for other runs)."""
    out = np.empty((problem.tau.size, 12))
    engine._integrate_lean(MODELS["relative"], problem.y0, problem.p, problem.tau,
                           problem.rtol, problem.atol, 0.0, 10_000_000, out)
    return out


def scipy_baseline(problem):
    """solve_ivp DOP853 at rtol = atol = 1e-12 on a NumPy Cowell RHS, SI units."""
    from scipy.integrate import solve_ivp

    m1, m2 = problem.masses
    M = m1 + m2
    l0, w = problem.l0, problem.omega
    mu = (problem.rn * l0) ** 3 * w**2
    kc = constants.K_C
    qref, C1, C2 = problem.q_ref, problem.gains["C1"] * w**2, problem.gains["C2"] * w
    qscale = m1 * m2 * l0**2 / (M * kc)

    def rhs(t, y):
        r1, v1, r2, v2 = y[0:3], y[3:6], y[6:9], y[9:12]
        d = r1 - r2
        L = np.linalg.norm(d)
        Ld = d @ (v1 - v2) / L
        Q = qref + qscale * (-C1 * (L - l0) - C2 * Ld)          # Eq. 4.18, 4.20
        a = kc * Q / L**3
        return np.concatenate([v1, -mu * r1 / np.linalg.norm(r1) ** 3 + a * d / m1,
                               v2, -mu * r2 / np.linalg.norm(r2) ** 3 - a * d / m2])

    scale = np.tile(np.repeat([l0, l0 * w], 3), 2)       # nondimensional -> SI
    y0 = to_inertial(0.0, problem.y0, problem.rn) * scale
    t = problem.tau / w
    sol = solve_ivp(rhs, (t[0], t[-1]), y0, method="DOP853", t_eval=t, rtol=1e-12,
                    atol=1e-12)
    y = sol.y.T / scale
    return to_relative(problem.tau, y, problem.rn)


def heyoka_available():
    return heyoka_peer.available()


def heyoka_integrator(problem):
    return heyoka_peer.integrator(problem)


def heyoka_run(ta, problem):
    return heyoka_peer.propagate(problem, ta)[0]


def heyoka_batch(problem, Y0, threads, tol=None):
    """heyoka's batch mode (one SIMD-width batch integrator per thread), all runs of Y0,
    at tolerance ``tol`` (default: machine epsilon).

    The integrators are built outside the timing; returns ``run()`` for ``_best``.
    """
    from concurrent.futures import ThreadPoolExecutor

    import heyoka as hy

    B = hy.recommended_simd_size()
    sys_ = heyoka_peer.system(problem)
    kwargs = {} if tol is None else {"tol": tol}
    tas = [hy.taylor_adaptive_batch(sys_, np.zeros((12, B)), compact_mode=False, **kwargs)
           for _ in range(threads)]
    grid = np.repeat(np.asarray(problem.tau, dtype=float)[:, None], B, axis=1)
    chunks = [Y0[i:i + B] for i in range(0, Y0.shape[0], B)]
    out = np.empty((Y0.shape[0], problem.tau.size, 12))

    def work(w):
        ta = tas[w]
        for c in range(w, len(chunks), threads):
            y = chunks[c]
            state = np.zeros((12, B))
            state[:, :y.shape[0]] = y.T
            ta.set_time(float(problem.tau[0]))
            ta.state[:] = state
            _, res = ta.propagate_grid(grid)
            out[c * B:c * B + y.shape[0]] = np.moveaxis(res, 2, 0)[:y.shape[0]]

    def run():
        with ThreadPoolExecutor(threads) as pool:
            list(pool.map(work, range(threads)))
        return out

    return run


# ------------------------------------------------------------------- workloads

def _errors(problem, y, ref):
    o = observe_nonlinear(problem, y)
    return (np.abs(o["L"] - ref["L"]).max(),
            max(np.abs(o["psi"] - ref["psi"]).max(), np.abs(o["theta"] - ref["theta"]).max()))


#: ours at heyoka's accuracy: order 16, as heyoka at 1e-13 (W1: 1.8e-14 m in L, the floor
#: of both; heyoka's default gives 1.4e-14 m)
MATCHED_RTOL, MATCHED_ATOL = 1e-13, 1e-15
#: heyoka's tolerances, tightest first (None: its default, machine epsilon); its
#: order is ceil(1 - ln(tol) / 2): 20, 16, 15, 14, 13
HEYOKA_TOLS = (None, 1e-13, 1e-12, 1e-11, 5e-11)


def _pair_work(problem, steps):
    """Right-hand-side evaluations of a pair run of ``steps`` accepted steps."""
    return 16 * steps + 4 * min(steps, problem.tau.size - 1) + 2


def rhs_cost():
    """Seconds per charge-only right-hand-side evaluation: one run alone (stride 1, the
    single-run path) and per run in a full set of vector lanes (the ensemble path)."""
    from numba import njit

    from coulomb_tether.dynamics.equations import LANES, rhs_relative_lanes
    from coulomb_tether.dynamics.layout import NLEAN

    @njit(error_model="numpy")
    def loop(Y, PL, K, S, reps):
        for _ in range(reps):
            Y[0] += 1e-30            # a new state each time: nothing to hoist
            if S == LANES:
                rhs_relative_lanes(Y, PL, K, 0, LANES, 0, LANES)
            else:
                rhs_relative_lanes(Y, PL, K, 0, S, 0, S)
        return K[0]

    problem = build(ct.load_scenario("radial-regulation"))
    cost = {}
    for S, reps in ((1, 200_000), (LANES, 20_000)):
        Y = np.repeat(problem.y0, S)
        PL = np.repeat(problem.p[:NLEAN], S)
        K = np.empty(12 * S)
        loop(Y, PL, K, S, 10)
        cost[S] = _best(lambda: loop(Y, PL, K, S, reps), 5)[0] / reps / S
    return cost[1], cost[LANES]


def jet_cost(order):
    """Seconds per Taylor series of the charge-only equations to ``order`` (one
    :func:`coulomb_tether.dynamics.taylor.jet_lean`, the kernel of these runs)."""
    from numba import njit

    @njit(error_model="numpy")
    def loop(X, A, p, prm, reps):
        for _ in range(reps):
            X[0, 0] += 1e-30
            taylor.jet_lean(X, A, p, prm, 0.0)
        return X[p, 0]

    problem = build(ct.load_scenario("radial-regulation"))
    X = np.zeros((order + 1, 12))
    X[0] = problem.y0
    A = np.zeros((order + 1, taylor.NAUX))
    loop(X, A, order, problem.p, 10)
    reps = 20_000
    return _best(lambda: loop(X, A, order, problem.p, reps), 5)[0] / reps


def jet_lanes_cost(order):
    """Seconds per run of a Taylor series of the charge-only equations to ``order``
    computed for :data:`~coulomb_tether.dynamics.simd.WIDTH` runs side by side (one
    :func:`coulomb_tether.dynamics.taylor.jet_lanes`, divided by the width)."""
    from numba import njit

    from coulomb_tether.dynamics.simd import WIDTH

    @njit(error_model="numpy")
    def loop(X, A, p, PL, reps):
        for _ in range(reps):
            X[0, 0, 0] += 1e-30
            taylor.jet_lanes(X, A, p, PL)
        return X[p, 0, 0]

    problem = build(ct.load_scenario("radial-regulation"))
    X = np.zeros((order + 1, 12, WIDTH))
    X[0] = problem.y0[:, None]
    A = np.zeros((order + 1, taylor.NAUX, WIDTH))
    PL = np.repeat(np.array(taylor.lean_values(problem.p, 0.0))[:, None], WIDTH, axis=1)
    loop(X, A, order, PL, 10)
    reps = 20_000
    return _best(lambda: loop(X, A, order, PL, reps), 5)[0] / reps / WIDTH


def _heyoka_steps(problem, ta):
    ta.time = float(problem.tau[0])
    ta.state[:] = problem.y0
    return ta.propagate_grid(np.asarray(problem.tau, dtype=float))[3]


def _matched(rows_ours, rows_peer):
    """(ours, peer, ratio) per row of ours: the fastest peer row at least as accurate."""
    out = []
    for name, t, eL in rows_ours:
        ok = [(tp, np_) for np_, tp, ep in rows_peer if ep <= eL]
        if not ok:                      # none as accurate: the most accurate peer row
            np_, tp, _ = min(rows_peer, key=lambda r: r[2])
            ok = [(tp, np_ + " (less accurate than ours)")]
        tp, np_ = min(ok)
        out.append((name, np_, tp / t))
    return out


def w1(small):
    from dataclasses import replace

    scn = ct.load_scenario("radial-regulation")
    if small:
        scn = scn.replace({"simulation.duration": 43200.0, "simulation.samples": 201})
    problem = build(scn)
    tight = replace(problem, rtol=MATCHED_RTOL, atol=MATCHED_ATOL)
    ours(problem)                                          # compile / load cache
    t0 = time.perf_counter()
    y_ref, ref_err = propagate_reference(problem)
    t_ref = time.perf_counter() - t0
    ref = observe_nonlinear(problem, y_ref.astype(float))
    t_rhs, _ = rhs_cost()
    rows, floors = [], {}
    fns = {"ours (Taylor series, Encke)": lambda: ours(problem),
           f"ours at rtol {MATCHED_RTOL:g}": lambda: ours(tight),
           "pair (Verner 9(8), Encke)": lambda: pair(problem),
           f"pair at rtol {MATCHED_RTOL:g}": lambda: pair(tight)}
    if heyoka_available():
        for tol in HEYOKA_TOLS:
            ta = heyoka_peer.integrator(problem, tol)
            name = "heyoka (Taylor, Encke)" if tol is None else f"heyoka at tol {tol:g}"
            fns[name] = lambda ta=ta: heyoka_run(ta, problem)
    for fn in fns.values():
        fn()                                               # compile, load, warm
    times, results = _interleaved(fns, 5 if small else 20)
    for name, prob in (("ours (Taylor series, Encke)", problem),
                       (f"ours at rtol {MATCHED_RTOL:g}", tight)):
        t, y = times[name], results[name]
        out = np.empty((prob.tau.size, 12))
        steps = engine.integrate(MODELS["relative"], prob.y0, prob.p, prob.tau, prob.rtol,
                                 prob.atol, 0.0, 10_000_000, out)[2]
        p = taylor.order(prob.rtol)
        floors[name] = steps * jet_cost(p)
        rows.append((name, t, *_errors(problem, y, ref),
                     f"{steps} steps x order {p}, floor {floors[name] * 1e3:.3f} ms"))
    for name, prob in (("pair (Verner 9(8), Encke)", problem),
                       (f"pair at rtol {MATCHED_RTOL:g}", tight)):
        t, y = times[name], results[name]
        out = np.empty((prob.tau.size, 12))
        steps = engine._integrate_lean(MODELS["relative"], prob.y0, prob.p, prob.tau,
                                       prob.rtol, prob.atol, 0.0, 10_000_000, out)[2]
        evals = _pair_work(prob, steps)
        floors[name] = evals * t_rhs
        rows.append((name, t, *_errors(problem, y, ref),
                     f"{evals} RHS ({steps} steps), floor {floors[name] * 1e3:.3f} ms"))
    t_sp, y = _best(lambda: scipy_baseline(problem), 1 if small else 3)
    rows.append(("baseline (solve_ivp DOP853 1e-12, NumPy, Cowell)", t_sp,
                 *_errors(problem, y, ref), ""))
    peers = []
    if heyoka_available():
        for tol in HEYOKA_TOLS:
            name = "heyoka (Taylor, Encke)" if tol is None else f"heyoka at tol {tol:g}"
            ta = heyoka_peer.integrator(problem, tol)
            rows.append((name, times[name], *_errors(problem, results[name], ref),
                         f"{_heyoka_steps(problem, ta)} steps x order {ta.order}"))
            peers.append((name, times[name], rows[-1][2]))
    print(f"W1: Table 4.1, {scn.simulation.duration / 86400:g} days, {problem.tau.size} "
          f"samples (reference: 80-bit GBS, {t_ref:.1f} s, step error {ref_err:.1e}); "
          f"one RHS evaluation {t_rhs * 1e9:.0f} ns")
    print(f"  {'engine':<50} {'time':>10} {'vs baseline':>12} {'max|dL err|':>12} "
          f"{'max|angle err|':>14}  work")
    for name, t, eL, ea, work in rows:
        print(f"  {name:<50} {t * 1e3:8.3f} ms {t_sp / t:11.1f}x {eL:12.2e} {ea:14.2e}  "
              f"{work}")
    times = {name: t for name, t, *_ in rows}
    print("  time / floor: " + ", ".join(f"{name} {times[name] / f:.2f}x"
                                         for name, f in floors.items()))
    if peers:
        for name, peer, ratio in _matched([(n, t, e) for n, t, e, *_ in rows[:2]], peers):
            print(f"  at matched accuracy: {name} vs {peer}: {ratio:.2f}x (goal 2x)")
    ok = t_sp / times["ours (Taylor series, Encke)"] >= 100 and rows[0][2] <= 1e-10 \
        and rows[0][3] <= 1e-11
    print(f"  bar (>= 100x, L <= 1e-10 m, angles <= 1e-11 rad): {'met' if ok else 'NOT met'}")
    return rows


def _ensemble_inputs(problem, scn, n, seed=2026):
    """Initial states (n, 12) of the runs of :func:`_ensemble_values`."""
    base = scn.to_dict()["initial"]
    values = _ensemble_values(scn, n, seed)
    Y0 = np.empty((n, 12))
    for i in range(n):
        v = dict(base, **{k.split(".")[1]: a[i] for k, a in values.items()})
        Y0[i] = initial_offsets(problem.config, v, problem.l0, problem.omega,
                                *problem.masses)
    return Y0


def _many(problem, Y0, threads, out, steps=None):
    """All runs into the caller's ``out`` (runs, samples, 12); returns it (and the
    accepted steps of each run into ``steps``, when given)."""
    import numba

    n = Y0.shape[0]
    P = np.broadcast_to(problem.p, (n, problem.p.size)).copy()
    s, ts, ns = np.empty(n, np.int64), np.empty(n), np.empty(n, np.int64)
    previous = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        engine.integrate_many(MODELS["relative"], Y0, P, problem.tau, problem.rtol,
                              problem.atol, np.zeros(n), 10_000_000, out, s, ts, ns,
                              block_size(problem.tau.size, n, threads))
    finally:
        numba.set_num_threads(previous)
    if steps is not None:
        steps[:] = ns
    return out


def w2(small):
    from dataclasses import replace

    import numba

    scn = ct.load_scenario("radial-regulation")
    n = 64 if small else 1024
    problem = build(scn)
    tight = replace(problem, rtol=MATCHED_RTOL, atol=MATCHED_ATOL)
    Y0 = _ensemble_inputs(problem, scn, n)
    cores = numba.config.NUMBA_NUM_THREADS
    # the output arrays belong to the caller: allocated (and touched) outside the timing
    par = np.ones((n, problem.tau.size, 12))
    ser = np.ones_like(par)
    par_tight = np.ones_like(par)
    fns = {"ours": lambda: _many(problem, Y0, cores, par),
           f"ours at rtol {MATCHED_RTOL:g}": lambda: _many(tight, Y0, cores, par_tight)}
    if heyoka_available():
        for tol in HEYOKA_TOLS:
            name = "heyoka batch" + ("" if tol is None else f" at tol {tol:g}")
            fns[name] = heyoka_batch(problem, Y0, cores, tol)
    for fn in fns.values():
        fn()
    times, results = _interleaved(fns, 3 if small else 7)
    t_par, t_tight = times["ours"], times[f"ours at rtol {MATCHED_RTOL:g}"]
    t_ser = _best(lambda: _many(problem, Y0, 1, ser), 1)[0]
    identical = np.array_equal(par, ser)
    # the public API, observation into the dataset included
    inputs = _ensemble_values(scn, n)
    ct.simulate_ensemble(scn, {k: v[:2] for k, v in inputs.items()})
    t_api = _best(lambda: ct.simulate_ensemble(scn, inputs), 1 if small else 3)[0]
    # the baseline is timed on a few runs and scaled (it is ~100x slower)
    k = 2 if small else 8
    t_sp = _best(lambda: [scipy_baseline(_with_y0(problem, y)) for y in Y0[:k]], 1)[0] / k
    print(f"W2: {n} runs x {problem.tau.size} samples, {cores} threads")
    print(f"  ours parallel : {n / t_par:9.0f} runs/s ({t_par:.3f} s); serial "
          f"{n / t_ser:.0f} runs/s; parallel == serial bit for bit: {identical}")
    print(f"  ours parallel : {n / t_tight:9.0f} runs/s at rtol {MATCHED_RTOL:g} "
          "(heyoka's accuracy)")
    print(f"  ours, API     : {n / t_api:9.0f} runs/s (simulate_ensemble, observed "
          "variables into an xarray Dataset)")
    print(f"  baseline      : {1 / t_sp:9.1f} runs/s (serial, from {k} runs); ratio "
          f"{t_sp * n / t_par:.0f}x")
    for prob, label in ((problem, "default"), (tight, f"rtol {MATCHED_RTOL:g}")):
        steps = np.empty(n, np.int64)
        _many(prob, Y0[:min(n, 64)], cores, np.empty_like(par[:min(n, 64)]),
              steps[:min(n, 64)])
        p = taylor.order(prob.rtol)
        t_jet = jet_lanes_cost(p)
        mean = steps[:min(n, 64)].mean()
        print(f"  work, {label:<11}: {mean:.0f} steps x order {p} a run; series floor "
              f"{1 / (mean * t_jet):.0f} runs/s a thread ({t_jet * 1e6:.2f} us a series "
              f"a run in the lanes, {jet_cost(p) * 1e6:.2f} us alone)")
    batches = []
    if heyoka_available():
        ta = heyoka_integrator(problem)
        t_hy = _best(lambda: [heyoka_run(ta, _with_y0(problem, y)) for y in Y0], 1)[0]
        print(f"  heyoka        : {n / t_hy:9.0f} runs/s (one integrator, serial)")
        for tol in HEYOKA_TOLS:
            name = "heyoka batch" + ("" if tol is None else f" at tol {tol:g}")
            fn = fns[name]
            batches.append((name, times[name], fn()))
            print(f"  {name:<22}: {n / times[name]:9.0f} runs/s (batch mode, SIMD width "
                  f"{taylor_simd()}, {cores} threads)")
    # accuracy: a few runs against the extended-precision reference
    check = list(range(0, n, n // (2 if small else 4)))
    refs = {}
    for c in check:
        pc = _with_y0(problem, Y0[c])
        refs[c] = (pc, observe_nonlinear(pc, propagate_reference(pc)[0].astype(float)))
    rows = [("ours", lambda c: par[c]),
            ("baseline", lambda c: scipy_baseline(refs[c][0])),
            (f"ours at rtol {MATCHED_RTOL:g}", lambda c: par_tight[c])]
    rows += [(name, lambda c, y=y: y[c]) for name, _, y in batches]
    print(f"  errors against the reference on runs {check}:")
    worst = {}
    for name, states in rows:
        e = [_errors(refs[c][0], states(c), refs[c][1]) for c in check]
        worst[name] = max(x[0] for x in e)
        print(f"    {name:<22} max|dL err| {worst[name]:.2e} m, "
              f"max|angle err| {max(x[1] for x in e):.2e} rad")
    if batches:
        peers = [(name, t, worst[name]) for name, t, _ in batches]
        for name, peer, ratio in _matched(
                [("ours", t_par, worst["ours"]),
                 (f"ours at rtol {MATCHED_RTOL:g}", t_tight,
                  worst[f"ours at rtol {MATCHED_RTOL:g}"])], peers):
            print(f"  at matched accuracy: {name} vs {peer}: {ratio:.2f}x (goal 2x)")
    verdict = "met" if n / t_par >= 5000 and identical else "NOT met"
    print(f"  bar (>= 5000 runs/s, identical): {verdict}"
          + (" (the bar is for the full size, 1,024 runs)" if small else ""))
    return n / t_par, identical


def taylor_simd():
    import heyoka as hy

    return hy.recommended_simd_size()


def _ensemble_values(scn, n, seed=2026):
    rng = np.random.default_rng(seed)
    values = {"initial.dL": [], "initial.psi": [], "initial.theta": []}
    for _ in range(n):
        values["initial.dL"].append(rng.uniform(-1, 1))
        values["initial.psi"].append(rng.uniform(-0.1, 0.1))
        values["initial.theta"].append(rng.uniform(-0.1, 0.1))
    return {k: np.array(v) for k, v in values.items()}


def _with_y0(problem, y0):
    from dataclasses import replace

    return replace(problem, y0=np.asarray(y0, dtype=float))


def main(small=False):
    if not heyoka_available():
        print("heyoka not installed: its rows are skipped (pip install -e '.[bench]')")
    w1(small)
    w2(small)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--small", action="store_true", help="CI size")
    main(parser.parse_args().small)
