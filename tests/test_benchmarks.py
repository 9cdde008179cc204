"""Benchmarks run at a small size so they never rot.

Timings are printed, never asserted (2 shared cores). What each benchmark prints
against its independent reference is asserted: the accuracy, the agreement of the two
engines it times, bit-identity of parallel and serial runs.
"""

import importlib.util
import pathlib
import re

import pytest

BENCH = pathlib.Path(__file__).parent.parent / "benchmarks"
NUM = r"([-+0-9.e]+)"

#: per benchmark: (regular expression on its output, bound for each number it captures)
#: with the values measured at the small size
CHECKS = {
    "bench_coldstart": [
        # the cached run compiles nothing and writes the first run's dataset bit for bit
        (rf"max \|second - first\| over the dataset {NUM}", 0),
        (rf"compilations in the cached run: {NUM}", 0),
    ],
    "bench_electrostatics": [
        # ring kernel vs the NumPy double sum (measured 2.7e-13)
        (rf"max rel\. diff\s*:\s*{NUM}", 1e-12),
    ],
    "bench_freespace": [
        # semi-analytic vs shooting (measured 3.4e-13 and 8.2e-13)
        (rf"max relative difference voltage {NUM}, switch time {NUM}", 1e-11),
        (rf"unconverged: shooting {NUM}, semi-analytic {NUM}", 0),
    ],
    "bench_sweep": [
        # a maximum is exact: the sweep's max |dL| is the ensemble's own (measured 0)
        (rf"max \|sweep max\|dL\| - ensemble max_abs_tail\| {NUM} m", 0),
    ],
    "bench_ensemble": [
        # the compiled summary against NumPy on the histories (measured 0)
        (rf"summary vs NumPy on the histories: max rel\. diff {NUM}", 2e-15),
    ],
    "bench_reconfiguration": [
        # numba against solve_ivp on the reconfigurations (measured 6.2e-11 m)
        (rf"max \|dL numba - dL scipy\| over the reconfigurations {NUM} m", 1e-9),
    ],
    "bench_propagation": [
        # W1 against the 80-bit reference, the Taylor series at the default tolerance
        # (measured 6.8e-14 m, 1.6e-15 rad at the small size; the bar is 1e-10, 1e-11)
        (rf"ours \(Taylor series, Encke\)\s+[0-9.]+ ms\s+[0-9.]+x\s+{NUM}\s+{NUM}",
         (2e-13, 2e-14)),
        # the pair on the same run (measured 4.4e-12 m, 1.6e-13 rad)
        (rf"pair \(Verner 9\(8\), Encke\)\s+[0-9.]+ ms\s+[0-9.]+x\s+{NUM}\s+{NUM}",
         (1e-10, 1e-11)),
        # W2 runs against the reference (measured 6.0e-14 m, 6.2e-15 rad)
        (rf"ours\s+max\|dL err\| {NUM} m, max\|angle err\| {NUM} rad", (2e-13, 2e-14)),
        # the Cowell baseline is bounded by the spacing of doubles (measured 5.2e-8 m)
        (rf"baseline\s+max\|dL err\| {NUM} m, max\|angle err\| {NUM} rad", (1e-7, 1e-8)),
    ],
}


def _load(name):
    spec = importlib.util.spec_from_file_location(name, BENCH / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("name", sorted(p.stem for p in BENCH.glob("bench_*.py")))
def test_benchmark_runs_small(name, capsys):
    _load(name).main(small=True)
    out = capsys.readouterr().out
    assert name in CHECKS, f"{name}: add what it prints against its reference to CHECKS"
    for pattern, bounds in CHECKS[name]:
        match = re.search(pattern, out)
        assert match, f"{name}: no line matching {pattern!r} in\n{out}"
        values = [float(v) for v in match.groups()]
        bounds = bounds if isinstance(bounds, tuple) else (bounds,) * len(values)
        for value, bound in zip(values, bounds):
            assert abs(value) <= bound, (name, match.group(0), bound)
    if name == "bench_propagation":
        assert "parallel == serial bit for bit: True" in out
