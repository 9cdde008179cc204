"""Sweep throughput: 10,000 Monte Carlo points with summary metrics on local workers.

Workload (W2 as a sweep): Table 4.1 radial regulation, 3 days, 2001 samples, random
initial errors dL0 ~ U[-1, 1] m, psi0, theta0 ~ U[-0.1, 0.1] rad, 10,000 draws (seed
2026), batches of 500 points, every metric of a sweep point (settling time, max |dL|,
max |q1|, saturated time, final dL, final out-of-plane amplitude, Hurwitz verdict,
status) and no store (the store's cost is timed on its own line).

Beside it, in this process, on the same 10,000 initial conditions:
- the engine alone: ``engine.integrate_many``, the states only, into an array
  allocated outside the timing (1 and 2 threads);
- ``simulate_ensemble(reduce="metrics")``, the public API of the reduction a sweep's
  worker runs (1 and 2 threads);
- the sweep on 1 worker (this process) and on 2 worker processes, the pool start
  included (the bar: at least 5,000 points/s) and once started.

What is asserted (``tests/test_benchmarks.py``, ``tests/test_bench_sweep.py``): 2
workers give the bits of 1, and each point's max |dL| equals the ensemble's own
reduction (``max_abs_tail`` with ``tail=1``) of the same run.

    python benchmarks/bench_sweep.py           # full size (by hand)
    python benchmarks/bench_sweep.py --small   # what CI runs
"""

import argparse
import tempfile
import time

import numpy as np

import coulomb_tether as ct


def spec(small):
    count = 400 if small else 10_000
    duration, samples = (43200.0, 201) if small else (259200.0, 2001)
    return {
        "scenario": "radial-regulation", "batch": 100 if small else 500,
        "set": {"simulation.duration": duration, "simulation.samples": samples},
        "draws": {"count": count, "seed": 2026,
                  "initial.dL": {"uniform": [-1.0, 1.0]},
                  "initial.psi": {"uniform": [-0.1, 0.1]},
                  "initial.theta": {"uniform": [-0.1, 0.1]}},
    }


def _timed(fn):
    t0 = time.perf_counter()
    result = fn()
    return time.perf_counter() - t0, result


class _Clock:
    """Progress callback: when each block came back (for the rate once workers are up)."""

    def __init__(self):
        self.marks = []

    def __call__(self, done, total):
        self.marks.append((time.perf_counter(), done))

    def steady(self):
        """Points per second from the first block back to the last."""
        (t0, d0), (t1, d1) = self.marks[1], self.marks[-1]
        return (d1 - d0) / (t1 - t0) if t1 > t0 else float("nan")


#: the bar of the workload: points/s of a sweep on 2 local workers, pool start included
BAR = 5000.0


def _engine_alone(scenario, initial, threads):
    """Seconds of ``engine.integrate_many`` on the sweep's runs (states only)."""
    import numba

    from coulomb_tether.dynamics import engine
    from coulomb_tether.dynamics.equations import MODELS
    from coulomb_tether.dynamics.observe import block_size
    from coulomb_tether.dynamics.problem import build, initial_offsets

    problem = build(scenario)
    n = len(initial["initial.dL"])
    values = {**scenario.to_dict()["initial"],
              **{k.split(".")[1]: v for k, v in initial.items()}}
    Y0 = np.array(np.broadcast_to(initial_offsets(problem.config, values, problem.l0,
                                                  problem.omega, *problem.masses),
                                  (n, 12)))
    P = np.broadcast_to(problem.p, (n, problem.p.size)).copy()
    s, ts, ns = np.empty(n, np.int64), np.empty(n), np.empty(n, np.int64)
    runs = 500                            # a sweep block's states at a time, as a worker
    out = np.ones((runs, problem.tau.size, 12))
    previous = numba.get_num_threads()
    numba.set_num_threads(threads)

    def go(lo, hi):
        engine.integrate_many(MODELS["relative"], Y0[lo:hi], P[lo:hi], problem.tau,
                              problem.rtol, problem.atol, np.zeros(hi - lo), 10_000_000,
                              out[:hi - lo], s[lo:hi], ts[lo:hi], ns[lo:hi],
                              block_size(problem.tau.size, hi - lo, threads))
    try:
        go(0, 2)                          # load the cache
        t0 = time.perf_counter()
        for lo in range(0, n, runs):
            go(lo, min(n, lo + runs))
        return time.perf_counter() - t0
    finally:
        numba.set_num_threads(previous)


def main(small=False):
    s = spec(small)
    n = s["draws"]["count"]
    print(f"bench_sweep: radial-regulation, {s['set']['simulation.duration'] / 86400:g} "
          f"days, {s['set']['simulation.samples']} samples, {n} random points")
    ct.sweep({**s, "draws": {**s["draws"], "count": 2}}, workers=1)   # compile, warm up
    t1, one = _timed(lambda: ct.sweep(s, workers=1))
    initial = {k: one[k].values for k in ("initial.dL", "initial.psi", "initial.theta")}
    scenario = ct.load_scenario("radial-regulation").replace(s["set"])
    engine, metrics = {}, {}
    ct.simulate_ensemble(scenario, {k: v[:2] for k, v in initial.items()},
                         reduce="metrics")
    for threads in (1, 2):
        engine[threads] = _engine_alone(scenario, initial, threads)
        metrics[threads], _ = _timed(lambda: ct.simulate_ensemble(
            scenario, initial, reduce="metrics", threads=threads))
    _, summ = _timed(lambda: ct.simulate_ensemble(scenario, initial, reduce="summary",
                                                  tail=1.0))
    clock, clock_store = _Clock(), _Clock()
    t2, two = _timed(lambda: ct.sweep(s, workers=2, progress=clock))
    timings = [("engine alone (integrate_many, states only), 1 thread", engine[1]),
               ("engine alone (integrate_many, states only), 2 threads", engine[2]),
               ("simulate_ensemble(reduce='metrics'), 1 thread", metrics[1]),
               ("simulate_ensemble(reduce='metrics'), 2 threads", metrics[2]),
               ("sweep, 1 worker (in process)", t1),
               ("sweep, 2 worker processes (pool start included)", t2)]
    steady = [("sweep, 2 workers, once started (first block to last)", clock)]
    if not small:                      # a third pool start: by hand only
        with tempfile.TemporaryDirectory() as folder:
            t_store, _ = _timed(lambda: ct.sweep(s, workers=2, out=folder,
                                                 progress=clock_store))
        timings.append(("sweep, 2 workers, into DIR/sweep.zarr", t_store))
        steady.append(("sweep, 2 workers, into the store, once started", clock_store))
    for label, t in timings:
        print(f"  {label:56} {n / t:9.0f} points/s  ({t:6.2f} s)  "
              f"{engine[2] / t:5.2f}x engine, 2 threads")
    for label, c in steady:
        print(f"  {label:56} {c.steady():9.0f} points/s")
    print(f"  scaling 1 -> 2 workers: {t1 / t2:.2f}x with the pool start, "
          f"{clock.steady() * t1 / n:.2f}x once started")
    print(f"  bar (2 workers, pool start included, >= {BAR:.0f} points/s): "
          f"{'met' if n / t2 >= BAR else 'NOT met'}"
          + (" (the bar is for the full size, 10,000 points)" if small else ""))
    same = all(one[v].values.tobytes() == two[v].values.tobytes() for v in one.data_vars)
    print(f"sweep 2 workers bit-identical to 1 worker: {same}")
    diff = np.max(np.abs(one["max_abs_dL"].values -
                         summ["dL"].sel(stat="max_abs_tail").values))
    print(f"max |sweep max|dL| - ensemble max_abs_tail| {diff:.3g} m")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--small", action="store_true", help="CI size")
    main(small=parser.parse_args().small)
