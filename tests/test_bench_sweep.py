"""The sweep benchmark at its small size: 2 workers give the bits of 1, and each point's
max |dL| is the ensemble's own reduction of the same run (timings printed, never asserted)."""

import importlib.util
import pathlib
import re

BENCH = pathlib.Path(__file__).parent.parent / "benchmarks" / "bench_sweep.py"


def test_bench_sweep_small(capsys):
    spec = importlib.util.spec_from_file_location("bench_sweep", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    module.main(small=True)
    out = capsys.readouterr().out
    assert "sweep 2 workers bit-identical to 1 worker: True" in out, out
    # a maximum is exact: the sweep's metric and simulate_ensemble's summary agree exactly
    diff = re.search(r"max \|sweep max\|dL\| - ensemble max_abs_tail\| ([-+0-9.e]+) m", out)
    assert diff and float(diff.group(1)) == 0.0, out
    rates = re.findall(r" ([0-9]+) points/s(?=\s)", out)   # not the bar line
    assert len(rates) == 7 and all(float(r) > 0 for r in rates), out
