"""Benchmarks run at a small size so they never rot (timings are printed, not asserted)."""

import importlib.util
import pathlib

import pytest

BENCH = pathlib.Path(__file__).parent.parent / "benchmarks"


def _load(name):
    spec = importlib.util.spec_from_file_location(name, BENCH / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("name", sorted(p.stem for p in BENCH.glob("bench_*.py")))
def test_benchmark_runs_small(name, capsys):
    _load(name).main(small=True)
    assert capsys.readouterr().out.strip()
