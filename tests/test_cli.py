"""The ctether command line: core subcommands."""

import json
import subprocess
import sys

import numpy as np
import xarray as xr

from coulomb_tether import load_scenario


def test_help_lists_commands(run_cli):
    code, out, _ = run_cli("--help")
    assert code == 0
    for cmd in ("scenarios", "show", "simulate", "analyze", "reproduce"):
        assert cmd in out
    from coulomb_tether.cli import build_parser

    sub = next(a for a in build_parser()._actions if a.dest == "command")
    assert {"sphere", "sphere-map", "bangbang", "bangbang-map"} <= set(sub.choices)
    for cmd in sub.choices:
        code, out, _ = run_cli(cmd, "--help")
        assert code == 0 and "usage" in out, cmd


def test_scenarios_and_show(run_cli, tmp_path):
    code, out, _ = run_cli("scenarios")
    assert code == 0 and "radial-regulation" in out and "Table 4.1" in out
    code, out, _ = run_cli("show", "radial-regulation")
    assert code == 0
    path = tmp_path / "copy.toml"
    path.write_text(out)
    assert load_scenario(path) == load_scenario("radial-regulation")
    code, out, err = run_cli("show", "nope")
    assert code == 2 and "nope" in err


def test_simulate_writes_dataset_and_plot(run_cli, tmp_path):
    nc, png = tmp_path / "r.nc", tmp_path / "r.png"
    code, out, err = run_cli("simulate", "radial-regulation", "--out", str(nc),
                             "--plot", str(png))
    assert code == 0, err
    assert "nonlinear final" in out and "linear final" in out
    ds = xr.open_dataset(nc)
    assert set(ds["model"].values) == {"linear", "nonlinear"}
    assert "radial-regulation" in ds.attrs["scenario"]
    assert ds.attrs["coulomb_tether_version"]
    ds.close()
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_simulate_physical_event_exit_3(run_cli, tmp_path):
    nc = tmp_path / "c.nc"
    code, _, err = run_cli("simulate", "radial-regulation", "--set", "initial.dL_rate=-1.0",
                           "--model", "nonlinear", "--out", str(nc))
    assert code == 3 and "collision at t =" in err and not nc.exists()


def test_analyze_json_contract(run_cli):
    code, out, _ = run_cli("analyze", "radial-regulation", "--json")
    assert code == 0
    d = json.loads(out)
    for key in ("configuration", "Q_ref", "char_poly", "eigenvalues", "hurwitz"):
        assert key in d
    assert d["configuration"] == "radial" and d["hurwitz"] is True
    assert d["Q_ref"] * 1e12 == __import__("pytest").approx(-2.07911, abs=5e-6)
    assert np.allclose(d["char_poly"], [1, 2.28 * 3**0.5, 10, 3 * 2.28 * 3**0.5, 9])
    roots = np.array([complex(a, b) for a, b in d["eigenvalues"]])
    assert np.allclose(np.sort_complex(roots), np.sort_complex(np.roots(d["char_poly"])))


def test_analyze_unstable_gains_warns(run_cli):
    code, out, err = run_cli("analyze", "radial-regulation", "--set", "control.C2=-1.0")
    assert code == 0 and "NOT stable" in out and "warning" in err


def test_console_script_runs():
    # the installed entry point, in a fresh process (exit code and one-line error)
    r = subprocess.run([sys.executable, "-m", "coulomb_tether.cli", "simulate", "nope"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1


def test_analyze_repeated_real_root_reported_real(run_cli):
    # Table 5.2's dL mode is critically damped: s^2 + 2 sqrt(3) s + 3 = (s + sqrt(3))^2
    code, out, _ = run_cli("analyze", "orbit-normal-regulation", "--json")
    assert code == 0
    eig = json.loads(out)["decoupled"]["dL"]["eigenvalues"]
    assert eig == [[-3**0.5, 0.0], [-3**0.5, 0.0]] or all(
        abs(re + 3**0.5) < 1e-7 and im == 0.0 for re, im in eig)


def test_negative_numbers_with_exponents_are_values(run_cli):
    code, out, err = run_cli("sphere", "--r1", "1", "--r2", "1", "--distance", "3",
                             "--q1", "1e-6", "--q2", "-1e-6", "--json")
    assert code == 0, err
    assert json.loads(out)["point"] < 0          # attraction, along the line of centres


def test_map_commands_check_plot_path_first(run_cli, tmp_path):
    for argv in (["sphere-map", "--n", "3"], ["bangbang-map", "--n", "3", "3"]):
        nc = tmp_path / f"{argv[0]}.nc"
        code, _, err = run_cli(*argv, "--out", str(nc), "--plot", str(tmp_path / "f.xyz"))
        assert code == 2 and "--plot" in err and not nc.exists(), argv
