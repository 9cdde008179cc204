"""The cold-start benchmark at its CI size: the user's cache, no timing asserted.

What it prints against its reference is asserted: the cached run compiles nothing and
writes the dataset of the first run bit for bit, and the whole simulate command
(writing included) imports neither matplotlib nor sympy.
"""

import importlib.util
import pathlib
import re

BENCH = pathlib.Path(__file__).parent.parent / "benchmarks" / "bench_coldstart.py"


def test_bench_coldstart_small(capsys):
    spec = importlib.util.spec_from_file_location("bench_coldstart", BENCH)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    bench.main(small=True)
    out = capsys.readouterr().out
    assert "compilations in the cached run: 0" in out
    assert re.search(r"max \|second - first\| over the dataset 0 \(bit for bit: True\)", out)
    heavy = re.search(r"heavy modules imported by the whole command \(writing included\): "
                      r"(.*)", out).group(1).split(", ")
    assert "matplotlib" not in heavy and "sympy" not in heavy, heavy
    # the import breakdown names the packages a cached run spends its imports on
    assert re.search(r"^\s+[0-9.]+ s  numba$", out, re.MULTILINE), out
