"""Propagation benchmarks W1 (single run) and W2 (ensemble), side by side in one run.

W1: Table 4.1 radial regulation, nonlinear, 3 days, L/psi/theta at 2001 samples.
W2: 1,024 runs with randomised initial conditions (dL0 in [-1, 1] m, angles in
    [-0.1, 0.1] rad), every run's state at the same 2001 samples.

Engines, all measured here, now:
- ours:     coulomb_tether's compiled engine (Verner's 9(8) pair with its 8th-order
            interpolant), Encke relative form (the default of ``simulate``), parallel
            over runs for W2; at the default tolerance and at heyoka's accuracy;
- baseline: ``scipy.integrate.solve_ivp(DOP853, rtol=atol=1e-12)`` with a NumPy
            right-hand side in the inertial (Cowell) form of Eq. 4.48, SI units: the
            floor every user can write;
- heyoka:   the Taylor integrator on the same relative form, scaled, when the
            optional ``bench`` extra is installed (``pip install -e .[bench]``): at its
            default tolerance (machine epsilon), and looser, where its error matches
            our default's.
Errors are against the extended-precision reference of
``coulomb_tether.dynamics.reference`` (80-bit GBS extrapolation, independent RHS).
Work per run: right-hand-side evaluations for ours (16 per accepted step, 4 more for
the interpolant in every step that holds a sample, 2 for the initial step; rejected
steps are not reported by the engine and not counted), steps x Taylor order for
heyoka. The RHS floor of W1 is those evaluations times the measured cost of one
evaluation: what an integrator with no overhead of its own would take.

    python benchmarks/bench_propagation.py           # full size (by hand)
    python benchmarks/bench_propagation.py --small   # what CI runs
"""

import argparse
import sys
import time

import numpy as np

import coulomb_tether as ct
from coulomb_tether import constants
from coulomb_tether.dynamics import engine, taylor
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


# --------------------------------------------------------------------- engines

def ours(problem):
    out = np.empty((problem.tau.size, 12))
    engine.integrate(MODELS["relative"], problem.y0, problem.p, problem.tau, problem.rtol,
                     problem.atol, 0.0, 10_000_000, out)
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
    return taylor.available()


def heyoka_integrator(problem):
    return taylor.integrator(problem)


def heyoka_run(ta, problem):
    return taylor.propagate(problem, ta)[0]


def heyoka_batch(problem, Y0, threads, tol=None):
    """heyoka's batch mode (one SIMD-width batch integrator per thread), all runs of Y0,
    at tolerance ``tol`` (default: machine epsilon).

    The integrators are built outside the timing; returns ``run()`` for ``_best``.
    """
    from concurrent.futures import ThreadPoolExecutor

    import heyoka as hy

    B = hy.recommended_simd_size()
    sys_ = taylor.system(problem)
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


#: ours at heyoka's accuracy (W1: 1.8e-14 m in L, heyoka's default gives 1.4e-14 m)
MATCHED_RTOL, MATCHED_ATOL = 3e-14, 3e-16
#: heyoka's tolerance where its W1 error matches our default's (7.8e-12 m against our
#: 4.5e-12 m; at 2e-11 its order steps up and it gives 9.2e-13 m)
HEYOKA_LOOSE_TOL = 5e-11
#: the tighter heyoka tolerance that still gives its default's accuracy (1.8e-14 m)
HEYOKA_TIGHT_TOL = 1e-13


def _work(problem, steps):
    """Right-hand-side evaluations of a run of ``steps`` accepted steps (see above)."""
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


def _heyoka_steps(problem, ta):
    ta.time = float(problem.tau[0])
    ta.state[:] = problem.y0
    return ta.propagate_grid(np.asarray(problem.tau, dtype=float))[3]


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
    rows, floors = [], []
    repeat = 5 if small else 20
    for name, prob in (("ours (numba Verner 9(8), Encke)", problem),
                       (f"ours at rtol {MATCHED_RTOL:g}", tight)):
        t, y = _best(lambda: ours(prob), repeat)
        out = np.empty((prob.tau.size, 12))
        steps = engine.integrate(MODELS["relative"], prob.y0, prob.p, prob.tau, prob.rtol,
                                 prob.atol, 0.0, 10_000_000, out)[2]
        evals = _work(prob, steps)
        floors.append(evals * t_rhs)
        rows.append((name, t, *_errors(problem, y, ref),
                     f"{evals} RHS ({steps} steps), floor {floors[-1] * 1e3:.3f} ms"))
    t_sp, y = _best(lambda: scipy_baseline(problem), 1 if small else 3)
    rows.append(("baseline (solve_ivp DOP853 1e-12, NumPy, Cowell)", t_sp,
                 *_errors(problem, y, ref), ""))
    if heyoka_available():
        for name, tol in (("heyoka (Taylor, Encke)", None),
                          (f"heyoka at tol {HEYOKA_TIGHT_TOL:g}", HEYOKA_TIGHT_TOL),
                          (f"heyoka at tol {HEYOKA_LOOSE_TOL:g}", HEYOKA_LOOSE_TOL)):
            ta = taylor.integrator(problem, tol)
            heyoka_run(ta, problem)
            t_hy, y = _best(lambda: heyoka_run(ta, problem), repeat)
            rows.append((name, t_hy, *_errors(problem, y, ref),
                         f"{_heyoka_steps(problem, ta)} steps x order {ta.order}"))
    print(f"W1: Table 4.1, {scn.simulation.duration / 86400:g} days, {problem.tau.size} "
          f"samples (reference: 80-bit GBS, {t_ref:.1f} s, step error {ref_err:.1e}); "
          f"one RHS evaluation {t_rhs * 1e9:.0f} ns")
    print(f"  {'engine':<50} {'time':>10} {'vs baseline':>12} {'max|dL err|':>12} "
          f"{'max|angle err|':>14}  work")
    for name, t, eL, ea, work in rows:
        print(f"  {name:<50} {t * 1e3:8.3f} ms {t_sp / t:11.1f}x {eL:12.2e} {ea:14.2e}  "
              f"{work}")
    t_ours, t_tight = rows[0][1], rows[1][1]
    print(f"  ours / RHS floor: default {t_ours / floors[0]:.2f}x, rtol {MATCHED_RTOL:g} "
          f"{t_tight / floors[1]:.2f}x")
    if heyoka_available():
        hy = {name: (t, eL) for name, t, eL, _, _ in rows[3:]}
        t_loose = hy[f"heyoka at tol {HEYOKA_LOOSE_TOL:g}"][0]
        t_acc = min(hy["heyoka (Taylor, Encke)"][0],
                    hy[f"heyoka at tol {HEYOKA_TIGHT_TOL:g}"][0])
        print(f"  at matched accuracy: ours default vs heyoka at tol {HEYOKA_LOOSE_TOL:g} "
              f"{t_loose / t_ours:.2f}x; ours at rtol {MATCHED_RTOL:g} vs the faster heyoka "
              f"at its accuracy {t_acc / t_tight:.2f}x (goal 2x)")
    ok = t_sp / t_ours >= 100 and rows[0][2] <= 1e-10 and rows[0][3] <= 1e-11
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
    import numba

    scn = ct.load_scenario("radial-regulation")
    n = 64 if small else 1024
    problem = build(scn)
    Y0 = _ensemble_inputs(problem, scn, n)
    cores = numba.config.NUMBA_NUM_THREADS
    # the output arrays belong to the caller: allocated (and touched) outside the timing
    par = np.ones((n, problem.tau.size, 12))
    ser = np.ones_like(par)
    _many(problem, Y0[:2], cores, par[:2])
    t_par = _best(lambda: _many(problem, Y0, cores, par), 3 if small else 7)[0]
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
    print(f"  ours, API     : {n / t_api:9.0f} runs/s (simulate_ensemble, observed "
          "variables into an xarray Dataset)")
    print(f"  baseline      : {1 / t_sp:9.1f} runs/s (serial, from {k} runs); ratio "
          f"{t_sp * n / t_par:.0f}x")
    steps = np.empty(n, np.int64)
    _many(problem, Y0, cores, np.empty_like(par), steps)
    t_rhs = rhs_cost()[1]
    evals = np.mean([_work(problem, k) for k in steps])
    print(f"  work          : {evals:.0f} RHS evaluations a run ({steps.mean():.0f} steps); "
          f"RHS floor {1 / (evals * t_rhs):.0f} runs/s a thread "
          f"({t_rhs * 1e9:.1f} ns an evaluation in lanes); ours "
          f"{n / t_ser:.0f} runs/s serial")
    y_tight, t_tight = _accuracy_matched(problem, Y0, cores)
    if heyoka_available():
        ta = heyoka_integrator(problem)
        t_hy = _best(lambda: [heyoka_run(ta, _with_y0(problem, y)) for y in Y0], 1)[0]
        print(f"  heyoka        : {n / t_hy:9.0f} runs/s (one integrator, serial)")
        run = heyoka_batch(problem, Y0, cores)
        run()
        t_hb, y_hb = _best(run, 3 if small else 5)
        y_hb = y_hb.copy()
        print(f"  heyoka batch  : {n / t_hb:9.0f} runs/s (batch mode, SIMD width "
              f"{taylor_simd()}, {cores} threads, its default tolerance)")
        run = heyoka_batch(problem, Y0, cores, HEYOKA_LOOSE_TOL)
        run()
        t_hl, y_hl = _best(run, 3 if small else 5)
        print(f"  heyoka batch  : {n / t_hl:9.0f} runs/s at tol {HEYOKA_LOOSE_TOL:g}")
        print(f"  at matched accuracy: ours default {t_hl / t_par:.2f}x heyoka batch at tol "
              f"{HEYOKA_LOOSE_TOL:g}; ours at rtol {MATCHED_RTOL:g} {t_hb / t_tight:.2f}x "
              f"heyoka batch at its default (goal 2x)")
    # accuracy: a few runs against the extended-precision reference
    check = list(range(0, n, n // (2 if small else 4)))
    refs = {}
    for c in check:
        pc = _with_y0(problem, Y0[c])
        refs[c] = (pc, observe_nonlinear(pc, propagate_reference(pc)[0].astype(float)))
    rows = [("ours", lambda c: par[c]),
            ("baseline", lambda c: scipy_baseline(refs[c][0]))]
    rows += [(f"ours at rtol {MATCHED_RTOL:g}", lambda c: y_tight[c])]
    if heyoka_available():
        rows += [("heyoka batch", lambda c: y_hb[c]),
                 (f"heyoka batch {HEYOKA_LOOSE_TOL:g}", lambda c: y_hl[c])]
    print(f"  errors against the reference on runs {check}:")
    for name, states in rows:
        e = [_errors(refs[c][0], states(c), refs[c][1]) for c in check]
        print(f"    {name:<22} max|dL err| {max(x[0] for x in e):.2e} m, "
              f"max|angle err| {max(x[1] for x in e):.2e} rad")
    verdict = "met" if n / t_par >= 5000 and identical else "NOT met"
    print(f"  bar (>= 5000 runs/s, identical): {verdict}"
          + (" (the bar is for the full size, 1,024 runs)" if small else ""))
    return n / t_par, identical


def _accuracy_matched(problem, Y0, cores):
    """Ours at heyoka's accuracy (MATCHED_RTOL): the states and the best time."""
    from dataclasses import replace

    tight = replace(problem, rtol=MATCHED_RTOL, atol=MATCHED_ATOL)
    out = np.empty((Y0.shape[0], problem.tau.size, 12))
    steps = np.empty(Y0.shape[0], np.int64)
    _many(tight, Y0[:2], cores, out[:2])
    t = _best(lambda: _many(tight, Y0, cores, out, steps), 3)[0]
    evals = np.mean([_work(tight, k) for k in steps])
    print(f"  ours parallel : {Y0.shape[0] / t:9.0f} runs/s at rtol {MATCHED_RTOL:g} "
          f"(heyoka's accuracy; {evals:.0f} RHS evaluations a run, {steps.mean():.0f} steps)")
    return out, t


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
