"""Sweep throughput: 10,000 Monte Carlo points with summary metrics on local workers.

Workload (W2 as a sweep): Table 4.1 radial regulation, 3 days, 2001 samples, random
initial errors dL0 ~ U[-1, 1] m, psi0, theta0 ~ U[-0.1, 0.1] rad, 10,000 draws (seed
2026), batches of 500 points, every metric of a sweep point (settling time, max |dL|,
max |q1|, saturated time, final dL, final out-of-plane amplitude, Hurwitz verdict,
status) and no store (the store's cost is timed on its own line).

Beside it, in this process:
- the engine alone: ``simulate_ensemble(reduce="summary")`` on the same 10,000 initial
  conditions (threads 1 and 2), the reduction a sweep's metrics replace;
- the sweep on 1 worker (this process) and on 2 worker processes (pool start included).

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


def main(small=False):
    s = spec(small)
    n = s["draws"]["count"]
    print(f"bench_sweep: radial-regulation, {s['set']['simulation.duration'] / 86400:g} "
          f"days, {s['set']['simulation.samples']} samples, {n} random points")
    ct.sweep({**s, "draws": {**s["draws"], "count": 2}}, workers=1)   # compile, warm up
    t1, one = _timed(lambda: ct.sweep(s, workers=1))
    initial = {k: one[k].values for k in ("initial.dL", "initial.psi", "initial.theta")}
    scenario = ct.load_scenario("radial-regulation").replace(s["set"])
    engine = {}
    for threads in (1, 2):
        engine[threads], summ = _timed(lambda: ct.simulate_ensemble(
            scenario, initial, reduce="summary", tail=1.0, threads=threads))
    clock, clock_store = _Clock(), _Clock()
    t2, two = _timed(lambda: ct.sweep(s, workers=2, progress=clock))
    timings = [("engine alone, simulate_ensemble summary, 1 thread", engine[1]),
               ("engine alone, simulate_ensemble summary, 2 threads", engine[2]),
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
        print(f"  {label:52} {n / t:9.0f} points/s  ({t:6.2f} s)")
    for label, c in steady:
        print(f"  {label:52} {c.steady():9.0f} points/s")
    print(f"  scaling 1 -> 2 workers: {t1 / t2:.2f}x with the pool start, "
          f"{clock.steady() * t1 / n:.2f}x once started")
    same = all(one[v].values.tobytes() == two[v].values.tobytes() for v in one.data_vars)
    print(f"sweep 2 workers bit-identical to 1 worker: {same}")
    diff = np.max(np.abs(one["max_abs_dL"].values -
                         summ["dL"].sel(stat="max_abs_tail").values))
    print(f"max |sweep max|dL| - ensemble max_abs_tail| {diff:.3g} m")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--small", action="store_true", help="CI size")
    main(small=parser.parse_args().small)
