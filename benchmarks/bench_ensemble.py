"""The public ensemble API against the engine under it, side by side in one process.

Workload W2 (``bench_propagation.py``): 1,024 runs of Table 4.1 radial regulation with
randomised initial conditions (dL0 in [-1, 1] m, angles in [-0.1, 0.1] rad), 3 days,
2,001 samples, 2 threads. Timed, best of several rounds, interleaved:

- engine:   ``engine.integrate_many``, the states only, into an array allocated and
            touched outside the timing (what ``bench_propagation.py`` times);
- none:     ``simulate_ensemble(reduce="none")``, every channel of every run as time
            histories in an xarray Dataset, validation and initial states included;
- none512:  the same in kernel calls of 512 runs (``chunk=512``, the default was 4096):
            each call starts its threads and waits for its slowest block;
- summary:  ``simulate_ensemble(reduce="summary")``, per-run statistics only.

Checked against independent computations: the API's histories equal the engine's
states observed one run at a time by ``observe_nonlinear`` (bit for bit), and the
summary equals NumPy's statistics of those histories.

    python benchmarks/bench_ensemble.py           # full size (by hand)
    python benchmarks/bench_ensemble.py --small   # what CI runs
"""

import argparse
import pathlib
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).parent))

import coulomb_tether as ct  # noqa: E402
from bench_propagation import _ensemble_inputs, _ensemble_values, _many  # noqa: E402
from coulomb_tether.dynamics.problem import build  # noqa: E402
from coulomb_tether.simulation import observe_nonlinear  # noqa: E402

#: the bars of the workload (runs/s through the API; summary over the engine's rate)
API_BAR, SUMMARY_BAR = 8000.0, 0.9


def _time(fn):
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def _numpy_summary(values, tail):
    """final, max |x| and RMS over the tail of histories (runs, samples), by NumPy."""
    t = values[:, tail]
    return np.stack([values[:, -1], np.nanmax(np.abs(t), axis=1),
                     np.sqrt(np.nanmean(t**2, axis=1))], axis=1)


def w2(small, threads=2):
    import numba

    threads = min(threads, numba.config.NUMBA_NUM_THREADS)
    scn = ct.load_scenario("radial-regulation")
    n = 64 if small else 1024
    problem = build(scn)
    Y0 = _ensemble_inputs(problem, scn, n)
    inputs = _ensemble_values(scn, n)
    out = np.ones((n, problem.tau.size, 12))     # the engine's output: touched before
    few = {k: v[:2] for k, v in inputs.items()}
    _many(problem, Y0[:2], threads, out[:2])      # compile / load the caches
    ct.simulate_ensemble(scn, few, threads=threads)
    ct.simulate_ensemble(scn, few, threads=threads, reduce="summary")
    cases = {
        "engine": lambda: _many(problem, Y0, threads, out),
        "none": lambda: ct.simulate_ensemble(scn, inputs, threads=threads),
        "none512": lambda: ct.simulate_ensemble(scn, inputs, threads=threads, chunk=512),
        "summary": lambda: ct.simulate_ensemble(scn, inputs, threads=threads,
                                                reduce="summary"),
    }
    best = dict.fromkeys(cases, np.inf)
    for _ in range(2 if small else 15):           # interleaved: the same load for each
        for name, fn in cases.items():
            best[name] = min(best[name], _time(fn))
    rate = {name: n / t for name, t in best.items()}
    print(f"W2 through the API: {n} runs x {problem.tau.size} samples, {threads} threads, "
          "best of interleaved rounds")
    print(f"  {'path':<58} {'runs/s':>9} {'vs engine':>10}")
    rows = [("engine alone (integrate_many, states only)", "engine"),
            ("simulate_ensemble(reduce='none'), all channels, Dataset", "none"),
            ("  the same in kernel calls of 512 runs (chunk=512)", "none512"),
            ("simulate_ensemble(reduce='summary')", "summary")]
    for label, name in rows:
        print(f"  {label:<58} {rate[name]:9.0f} {rate[name] / rate['engine']:9.2f}x")

    # independent checks: the engine's states observed run by run; NumPy's statistics
    ens = ct.simulate_ensemble(scn, inputs, threads=threads)
    summ = ct.simulate_ensemble(scn, inputs, threads=threads, reduce="summary")
    names = [v for v in ens.data_vars if ens[v].dims == ("run", "time")]
    identical = all(np.array_equal(ens[v].values[k], observe_nonlinear(problem, out[k])[v])
                    for k in range(0, n, max(1, n // 8)) for v in names)
    tail = ens.time.values >= ens.time.values[-1] * 0.9 - 1e-9 * ens.time.values[-1]
    diff = max(float(np.max(np.abs(summ[v].values - _numpy_summary(ens[v].values, tail))
                            / np.maximum(np.abs(summ[v].values), 1e-300)))
               for v in names)
    print(f"  histories == engine states observed run by run, bit for bit: {identical}")
    print(f"  summary vs NumPy on the histories: max rel. diff {diff:.1e}")
    met = rate["none"] >= API_BAR and rate["summary"] >= SUMMARY_BAR * rate["engine"]
    print(f"  bar (none >= {API_BAR:.0f} runs/s, summary >= {SUMMARY_BAR} x engine): "
          f"{'met' if met else 'NOT met'}"
          + (" (the bar is for the full size, 1,024 runs)" if small else ""))
    return rate, identical, diff


def main(small=False):
    w2(small)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--small", action="store_true", help="CI size")
    main(parser.parse_args().small)
