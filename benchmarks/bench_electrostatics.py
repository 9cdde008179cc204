"""Benchmark: ring kernel vs a plain NumPy double sum for the Fig. 2.6 error maps.

Runs the compiled ring-pair kernel of :mod:`coulomb_tether.electrostatics` and a plain
vectorised NumPy double sum over all element pairs (Eq. 2.8) on the same map cells,
checks that they agree to 1e-12 (relative) and prints the speed ratio; then times both
full Fig. 2.6 maps at a 10 deg mesh.

    python benchmarks/bench_electrostatics.py [--small]
"""

import argparse
import time

import numpy as np

from coulomb_tether import electrostatics as es

#: Acceptance bars (full size): speed-up, agreement, time for both maps.
MIN_RATIO = 100.0
RTOL = 1e-12
MAX_MAPS_S = 10.0


def _cells(n_cells, panel="b"):
    """``n_cells`` cells spread over a Fig. 2.6 panel: (d, debye_length) with r = 1 m."""
    rng = np.random.default_rng(2024)
    lo_l, hi_l = es.PANELS[panel]["d_over_lambda"]
    lo_r, hi_r = es.PANELS[panel]["d_over_r"]
    d = rng.uniform(lo_r, hi_r, n_cells)
    return d, d / rng.uniform(lo_l, hi_l, n_cells)


def compare(n_cells, mesh_deg=10.0, screening="dissertation"):
    """Time and compare both engines on ``n_cells`` cells; returns a result dict."""
    r, q1, q2 = 1.0, 1e-6, 1e-6
    d, lam = _cells(n_cells)
    m1 = es.sphere_mesh(r, q1, mesh_deg)
    m2 = es.sphere_mesh(r, q2, mesh_deg)
    mode = es._MODE[screening]
    cos_m, w_m = es._azimuth_weights(m1.theta.size)
    rings = (*es._rings(m1), *es._rings(m2))
    es._ring_sum_cells(*rings, d[:1], cos_m, w_m, 1.0 / lam[:1], mode)  # compile/load

    p1, dq1 = m1.positions(), m1.element_charges()
    p2, dq2 = m2.positions(), m2.element_charges()
    t0 = time.perf_counter()
    ref = np.array([
        es.K_C * es._numpy_pair_sum(p1, dq1, p2 + [0.0, 0.0, di], dq2, 1.0 / li, mode)[2]
        for di, li in zip(d, lam)
    ])
    t_numpy = time.perf_counter() - t0

    reps = max(1, int(2000 // n_cells))
    t0 = time.perf_counter()
    for _ in range(reps):
        fast = es.K_C * es._ring_sum_cells(*rings, d, cos_m, w_m, 1.0 / lam, mode)
    t_fast = (time.perf_counter() - t0) / reps
    rel = float(np.max(np.abs(fast - ref) / np.abs(ref)))
    return {
        "cells": n_cells, "elements": m1.n_elements, "pairs_per_cell": m1.n_elements**2,
        "numpy_s": t_numpy, "fast_s": t_fast, "ratio": t_numpy / t_fast, "max_rel": rel,
    }


def time_maps(n, mesh_deg=10.0):
    """Wall time (s) of both Fig. 2.6 maps at ``n x n`` cells, and their extremes."""
    es.error_map("a", n=2, mesh_deg=mesh_deg)  # compile/load outside the timing
    t0 = time.perf_counter()
    maps = {p: es.error_map(p, n=n, mesh_deg=mesh_deg) for p in ("a", "b")}
    elapsed = time.perf_counter() - t0
    extremes = {
        p: (float(ds.error_percent.min()), float(ds.error_percent.max()))
        for p, ds in maps.items()
    }
    return elapsed, extremes


def main(small: bool = False) -> None:
    """Run the benchmark; ``small`` for the CI size (a few seconds)."""
    n_cells, n_map = (6, 41) if small else (40, 101)
    res = compare(n_cells)
    print(f"Eq. 2.8 pair sum, 10 deg mesh: {res['elements']} elements per sphere, "
          f"{res['pairs_per_cell']} pairs per cell, {res['cells']} cells")
    print(f"  numpy double sum : {res['numpy_s'] / res['cells'] * 1e3:9.3f} ms per cell")
    print(f"  ring kernel      : {res['fast_s'] / res['cells'] * 1e6:9.3f} us per cell")
    print(f"  speed-up         : {res['ratio']:9.1f} x   (bar {MIN_RATIO:g} x)")
    print(f"  max rel. diff    : {res['max_rel']:9.2e}   (bar {RTOL:g})")
    elapsed, extremes = time_maps(n_map)
    print(f"both Fig. 2.6 maps, {n_map} x {n_map} cells, 10 deg: {elapsed:.3f} s "
          f"(bar {MAX_MAPS_S:g} s)")
    for p, (lo, hi) in extremes.items():
        print(f"  panel {p}: error from {lo:.4g} % to {hi:.4g} %")
    ok = res["max_rel"] <= RTOL and elapsed <= MAX_MAPS_S
    if not small:
        ok = ok and res["ratio"] >= MIN_RATIO
    if not ok:
        raise SystemExit("benchmark bar not met")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--small", action="store_true", help="CI size")
    main(small=parser.parse_args().small)
