"""The ensemble benchmark at its small size: it runs, and what it prints against its
independent references holds (timings are printed, never asserted)."""

import importlib.util
import pathlib
import re

BENCH = pathlib.Path(__file__).parent.parent / "benchmarks" / "bench_ensemble.py"


def test_bench_ensemble_small(capsys):
    spec = importlib.util.spec_from_file_location("bench_ensemble", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    rate, identical, diff = module.w2(small=True)
    out = capsys.readouterr().out
    # the three paths, each with its ratio to the engine
    for label in ("engine alone", "reduce='none'", "reduce='summary'"):
        assert re.search(re.escape(label) + r".*\s[0-9]+\s+[0-9.]+x", out), (label, out)
    assert set(rate) == {"engine", "none", "none512", "summary"} \
        and all(r > 0 for r in rate.values())
    # the API's histories are the engine's states observed run by run, bit for bit
    assert identical and "bit for bit: True" in out
    # the compiled statistics against NumPy's on the histories (final and max exact;
    # the RMS measured equal too, a few ulp allowed for NumPy's order of summation)
    assert diff <= 2e-15
