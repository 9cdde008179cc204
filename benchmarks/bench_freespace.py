"""Benchmark: semi-analytic bang-bang solver vs the shooting method (chapter 3).

Solves the same small grid of Fig. 3.6 manoeuvres (equal masses from 2 m,
lambda_d = 100 m) with the dissertation's shooting method (Newton with homotopy,
solve_ivp DOP853 at rtol 1e-12) and with the compiled semi-analytic energy quadrature,
checks that they agree to 1e-8 (relative), prints the per-point speed ratio, then times
a full 100 x 100 semi-analytic map (bar: under 5 s on a 2-core machine).

    python benchmarks/bench_freespace.py [--small]
"""

import argparse
import time

import numpy as np

from coulomb_tether import freespace as fs

#: Acceptance bars: agreement of the two solvers, time of a 100 x 100 map.
RTOL = 1e-8
MAX_MAP_S = 5.0
HOUR = 3600.0


def compare(n_d, n_t):
    """Time both solvers on an ``n_d x n_t`` grid; returns a result dict."""
    d1 = np.linspace(3.0, 25.0, n_d)
    times = np.linspace(HOUR, 24 * HOUR, n_t)
    fs.voltage_map(2.0, times[:1], d1=d1[:1])  # compile or load the numba cache
    t0 = time.perf_counter()
    shoot = fs.voltage_map(2.0, times, d1=d1, method="shooting")
    t_shoot = time.perf_counter() - t0
    reps = 200
    t0 = time.perf_counter()
    for _ in range(reps):
        semi = fs.voltage_map(2.0, times, d1=d1)
    t_semi = (time.perf_counter() - t0) / reps
    rel = float(np.nanmax(np.abs(shoot.voltage / semi.voltage - 1.0)))
    rel_t0 = float(np.nanmax(np.abs(shoot.switch_time / semi.switch_time - 1.0)))
    return {"points": n_d * n_t, "t_shoot": t_shoot, "t_semi": t_semi,
            "ratio": t_shoot / t_semi, "rel_voltage": rel, "rel_switch_time": rel_t0,
            "failed_shoot": shoot.attrs["n_failed"], "failed_semi": semi.attrs["n_failed"]}


def time_map(n=100):
    """Wall time of an ``n x n`` semi-analytic map, cold (first call in this process,
    numba cache loaded) and warm."""
    d1 = np.linspace(2.5, 30.0, n)
    times = np.linspace(HOUR, 24 * HOUR, n)
    out = {}
    for label in ("first", "warm"):
        t0 = time.perf_counter()
        ds = fs.voltage_map(2.0, times, d1=d1, debye_length=100.0)
        out[label] = time.perf_counter() - t0
    out["failed"] = ds.attrs["n_failed"]
    return out


def main(small: bool = False) -> None:
    """Run the benchmark; ``small`` keeps it to a few seconds (CI)."""
    t0 = time.perf_counter()
    m = time_map(100)
    print(f"semi-analytic 100 x 100 map: {m['first']:.3f} s first call, {m['warm']:.3f} s "
          f"warm, {m['failed']} unconverged (bar < {MAX_MAP_S:g} s)")
    n_d, n_t = (3, 3) if small else (8, 8)
    r = compare(n_d, n_t)
    print(f"grid {n_d} x {n_t} ({r['points']} points): shooting {r['t_shoot']:.3f} s "
          f"({1e3 * r['t_shoot'] / r['points']:.1f} ms/point), semi-analytic "
          f"{1e3 * r['t_semi']:.3f} ms ({1e6 * r['t_semi'] / r['points']:.1f} us/point)")
    print(f"ratio shooting / semi-analytic: {r['ratio']:.0f}x; max relative difference "
          f"voltage {r['rel_voltage']:.1e}, switch time {r['rel_switch_time']:.1e} "
          f"(bar {RTOL:g}); unconverged: shooting {r['failed_shoot']}, semi-analytic "
          f"{r['failed_semi']}")
    ok = (m["warm"] < MAX_MAP_S and r["rel_voltage"] < RTOL and r["rel_switch_time"] < RTOL
          and m["failed"] == 0 and r["failed_semi"] == 0)
    print(f"{'PASS' if ok else 'FAIL'} in {time.perf_counter() - t0:.1f} s")
    if not ok:
        raise SystemExit(1)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--small", action="store_true", help="CI size (a few seconds)")
    main(parser.parse_args().small)
