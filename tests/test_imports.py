"""Import only what a command needs: a cached ``ctether simulate`` stays under a second.

Each case runs in a fresh interpreter and reports which heavy modules it imported
(``sys.modules``): the package and the command line load none of them, the simulate
path loads neither matplotlib nor sympy before writing, and the check itself sees an
import when one happens (a moving reference's linear model needs sympy).
"""

import json
import subprocess
import sys

import pytest

HEAVY = ("matplotlib", "sympy", "xarray", "scipy", "numba", "pandas", "dask")


def loaded(code):
    """The modules of :data:`HEAVY` that ``code`` imports in a fresh interpreter."""
    script = (f"{code}\nimport sys, json\n"
              f"print(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))")
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          check=True)
    return set(json.loads(proc.stdout.splitlines()[-1]))


@pytest.mark.parametrize("code", [
    "import coulomb_tether",
    "import coulomb_tether.cli",
    # every subcommand registered, as for `ctether --help`
    "from coulomb_tether.cli import build_parser; build_parser()",
])
def test_package_and_cli_import_nothing_heavy(code):
    assert loaded(code) == set()


def test_simulate_before_writing_imports_neither_matplotlib_nor_sympy():
    # the CLI's own steps: parse, plan the outputs, simulate (both models), summarise
    code = """
import io, contextlib, tempfile, os
from coulomb_tether.cli import build_parser, plan_outputs
from coulomb_tether.cli.core import _load
from coulomb_tether import io as ctio
from coulomb_tether.simulation import simulate
out = os.path.join(tempfile.mkdtemp(), "run.nc")
args = build_parser().parse_args(["simulate", "radial-regulation", "--out", out,
                                  "--set", "simulation.duration=20000.0"])
plan_outputs({"--out": (args.out, ctio.NETCDF)})
ds = simulate(_load(args))
assert set(ds["model"].values) == {"linear", "nonlinear"}
"""
    found = loaded(code)
    assert "numba" in found and "xarray" in found       # what simulate does need
    assert not found & {"matplotlib", "sympy"}, found


def test_simulate_on_the_command_line_imports_neither_xarray_nor_pandas():
    # `ctether simulate --out` end to end: the arrays, the summary, the NetCDF file
    code = """
import contextlib, io, os, tempfile
from coulomb_tether.cli import main
out = os.path.join(tempfile.mkdtemp(), "run.nc")
with contextlib.redirect_stdout(io.StringIO()):
    assert main(["simulate", "radial-regulation", "--out", out,
                 "--set", "simulation.duration=20000.0"]) == 0
assert os.path.getsize(out) > 0
"""
    found = loaded(code)
    assert "numba" in found                             # what simulate does need
    assert not found & {"xarray", "pandas", "matplotlib", "sympy", "dask"}, found


def test_the_check_sees_an_import():
    # a ramp's linear model finds its monomials symbolically: sympy is imported
    code = """
from coulomb_tether.dynamics.ltv import ltv_params
from coulomb_tether.dynamics.problem import build
from coulomb_tether.scenario import load_scenario
ltv_params(build(load_scenario("radial-expand")))
"""
    assert "sympy" in loaded(code)
    assert "matplotlib" in loaded("import coulomb_tether.figures.timeseries")


def test_a_failed_report_entry_still_exits_5(run_cli, tmp_path, monkeypatch):
    # the CLI recognises ReportError without importing the report for every command
    from coulomb_tether.report import build
    from coulomb_tether.report.registry import Entry

    def boom(ctx):
        raise RuntimeError("kaboom")

    monkeypatch.setattr(build, "entries", lambda: [Entry("bad", "broken", 1, 1, boom)])
    code, out, err = run_cli("reproduce", "--out", str(tmp_path))
    assert code == 5, err
    assert err.strip().splitlines()[-1].startswith("ctether: error: report entries failed")
    assert (tmp_path / "index.html").exists()
