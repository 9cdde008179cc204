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


# --------------------------------------------------------------------------- issue 11
# Outputs that never lie and a CLI that never crashes: every failure is exit code != 0,
# exactly one stderr line naming the option, and no file created or changed.

import os  # noqa: E402

import pytest  # noqa: E402

SPHERE = ["sphere", "--r1", "1", "--r2", "1", "--distance", "3", "--q1", "1e-6",
          "--q2", "-1e-6"]
SHORT = ["--set", "simulation.duration=600.0"]   # 10 minutes: a quick simulate


def _snapshot(folder):
    """{relative path: (bytes, mtime_ns)} of every file under ``folder``."""
    out = {}
    for root, dirs, files in os.walk(folder):
        for name in dirs + files:
            p = os.path.join(root, name)
            rel = os.path.relpath(p, folder)
            if os.path.isfile(p) and not os.path.islink(p):
                out[rel] = (open(p, "rb").read(), os.stat(p).st_mtime_ns)
            else:
                out[rel] = None
    return out


def _one_error(err, *names):
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("ctether: error: "), err
    for name in names:
        assert name in lines[0], (name, err)
    assert "Traceback" not in err and "Errno" not in err and ".tmp" not in err, err
    return lines[0]


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    """A folder holding a scenario file and an existing dataset, as the cwd."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "my.toml").write_text(load_scenario("radial-regulation").to_toml())
    (tmp_path / "o.nc").write_bytes(b"an earlier dataset")
    return tmp_path


MAP_COMMANDS = {
    "simulate": ["simulate", "my.toml", *SHORT],
    "sphere-map": ["sphere-map", "--n", "3"],
    "bangbang-map": ["bangbang-map", "--n", "3", "3", "--d1", "3", "6"],
}


@pytest.mark.parametrize("command", list(MAP_COMMANDS))
def test_bad_figure_path_leaves_dataset_alone(run_cli, workdir, command):
    # class 1: a figure that cannot be written is found before any work
    before = _snapshot(workdir)
    for plot in ("/proc/x.png", "f.xyz", "my.toml/x.png", "."):
        code, out, err = run_cli(*MAP_COMMANDS[command], "--out", "o.nc", "--plot", plot)
        assert code == 2, (plot, err)
        _one_error(err, "--plot", plot)
        assert _snapshot(workdir) == before, plot


@pytest.mark.parametrize("command", ["sphere-map", "bangbang-map"])
def test_figure_failing_while_written_keeps_the_old_dataset(run_cli, workdir, monkeypatch,
                                                            command):
    # class 1: the dataset is renamed into place only once the figure is written too
    import matplotlib.figure

    def broken(self, *a, **k):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", broken)
    before = _snapshot(workdir)
    code, _, err = run_cli(*MAP_COMMANDS[command], "--out", "o.nc", "--plot", "new/f.png")
    assert code == 2
    line = _one_error(err, "--plot", "new/f.png")
    assert "no space left" in line
    assert _snapshot(workdir) == before     # o.nc untouched, no temp file, no new/


def test_outputs_never_destroy_inputs(run_cli, workdir):
    # class 2: the scenario, another output and '' are refused up front
    before = _snapshot(workdir)
    cases = [
        (["--out", "my.toml"], "--out"),
        (["--out", "o.png", "--plot", "o.png"], "--out"),
        (["--out", ""], "--out"),
        (["--plot", ""], "--plot"),
    ]
    os.symlink("o.nc", "alias.png")            # the same file under a figure's name
    os.symlink("my.toml", "scenario.nc")        # the input under a dataset's name
    before = _snapshot(workdir)
    cases += [(["--out", "o.nc", "--plot", "alias.png"], "same file as --out"),
              (["--out", "scenario.nc"], "input scenario file")]
    for extra, name in cases:
        code, _, err = run_cli("simulate", "my.toml", *SHORT, *extra)
        assert code == 2, (extra, err)
        _one_error(err, name)
        assert _snapshot(workdir) == before, extra
    # a map's --scenario file is an input as well
    code, _, err = run_cli("bangbang-map", "--scenario", "freespace-equal-mass", "--n", "3",
                           "3", "--d1", "3", "6", "--out", "o.nc", "--plot", "o.nc")
    assert code == 2 and _snapshot(workdir) == before
    _one_error(err, "--plot")


def test_output_errors_name_the_final_path_in_words(run_cli, workdir):
    # class 3: never the temporary file, never a bare [Errno N]
    long_name = "x" * 300 + ".nc"
    before = _snapshot(workdir)
    for path, reason in (("/proc/o.nc", "cannot create a file in '/proc'"),
                         ("my.toml/o.nc", "is a file, not a folder"),
                         ("my.toml/deeper/o.nc", "is a file, not a folder"),
                         (long_name, "longer than the file system allows (255)"),
                         ("some-folder/", "not a folder"),
                         (".", "suffix")):
        code, _, err = run_cli("sphere-map", "--n", "3", "--out", path)
        assert code == 2, (path, err)
        _one_error(err, "--out", reason)
        assert _snapshot(workdir) == before, path
    os.mkdir("folder.nc")
    code, _, err = run_cli("sphere-map", "--n", "3", "--out", "folder.nc")
    assert code == 2
    _one_error(err, "--out = 'folder.nc'", "is a folder")


def test_reproduce_checks_its_folder_before_building(run_cli, workdir):
    before = _snapshot(workdir)
    for out, reason in (("my.toml", "is a file, not a folder"), ("", "empty path"),
                        ("/proc/r", "cannot create the folder")):
        code, _, err = run_cli("reproduce", "--out", out)
        assert code == 2, (out, err)
        _one_error(err, "--out", reason)
    assert _snapshot(workdir) == before


def test_reproduce_refuses_no_workers(run_cli, workdir):
    before = _snapshot(workdir)
    for n in ("0", "-2"):
        code, _, err = run_cli("reproduce", "--out", "r", "--workers", n)
        assert code == 2, err
        _one_error(err, f"--workers = {n}", "must be at least 1")
    assert _snapshot(workdir) == before


def test_new_folders_are_created_only_for_a_written_output(run_cli, workdir):
    code, out, err = run_cli("sphere-map", "--n", "3", "--out", "a/b/map.nc",
                             "--plot", "a/c/map.svg")
    assert code == 0, err
    ds = xr.open_dataset(workdir / "a/b/map.nc")
    assert ds["error_percent"].shape == (3, 3) and ds.attrs["mesh_deg"] == 10.0
    ds.close()
    assert (workdir / "a/c/map.svg").read_bytes().lstrip().startswith(b"<?xml")
    leftovers = [p.name for p in workdir.rglob(".ctether-*")]
    assert leftovers == []


def _strict_json(text):
    def refuse(token):
        raise ValueError(f"non-standard JSON token {token}")

    return json.loads(text, parse_constant=refuse)


def test_json_is_strict_and_finite(run_cli):
    # class 6: overflowing charges are refused with the option, not printed as Infinity
    code, out, err = run_cli("sphere", "--r1", "1", "--r2", "1", "--distance", "3",
                             "--q1", "1e300", "--q2", "1e300", "--json")
    assert code == 2 and out == ""
    _one_error(err, "--q1", "1e+300")
    code, out, err = run_cli(*SPHERE, "--json")
    assert code == 0 and err == ""
    d = _strict_json(out)
    # Eq. 2.9 in vacuum: F_p = k_c q1 q2 / d^2 with the dissertation's k_c = 8.99e9
    # (attraction, negative along the line of centres)
    assert d["point"] == pytest.approx(-8.99e9 * 1e-12 / 9, rel=1e-12)
    assert d["mesh_deg"] == 10.0 and d["n_elements"] == 18 * 36
    for name in ("radial-regulation", "along-track-regulation", "orbit-normal-srp"):
        code, out, err = run_cli("analyze", name, "--json")
        assert code == 0, err
        _strict_json(out)


def test_non_finite_result_is_an_error_naming_the_quantity(run_cli):
    # the last line of defence behind the input ranges: never a bare NaN on stdout
    from coulomb_tether.cli import NonFiniteResult, print_json

    with pytest.raises(NonFiniteResult, match=r"eigenvalues\[1\]\[0\] = nan"):
        print_json({"eigenvalues": [[1.0, 0.0], [float("nan"), 0.0]]}, "analyze:")
    code, out, err = run_cli("analyze", "radial-regulation", "--json",
                             "--set", "craft.mass=[1e300, 1e300]")
    assert code in (2, 3) and out == ""
    _one_error(err)


def test_warnings_are_one_prefixed_line_each(run_cli):
    code, out, err = run_cli("analyze", "radial-regulation", "--set", "control.C2=-1.0")
    assert code == 0 and "NOT stable" in out
    lines = err.strip().splitlines()
    assert lines and all(line.startswith("ctether: warning: ") for line in lines), err


def test_bangbang_without_solution_exits_4(run_cli):
    # class 9: a contraction has no Eq. 3.9 solution; the JSON still says why
    code, out, err = run_cli("bangbang", "--d0", "12", "--d1", "2", "--time", "4h", "--json")
    assert code == 4
    d = _strict_json(out)
    assert d["converged"] is False and d["voltage"] is None and "d1 < d0" in d["message"]
    _one_error(err, "bangbang: no solution")
    code, out, err = run_cli("bangbang", "--d0", "12", "--d1", "2", "--time", "4h")
    assert code == 4 and out == ""
    _one_error(err, "d1 < d0")


def test_bangbang_map_with_no_solution_anywhere_exits_4(run_cli, workdir):
    before = _snapshot(workdir)
    code, out, err = run_cli("bangbang-map", "--n", "3", "3", "--d0", "8", "--d1", "3", "6",
                             "--out", "o.nc", "--plot", "map.png")
    assert code == 4 and out == ""
    _one_error(err, "no point of the map has a solution", "9 without one")
    assert _snapshot(workdir) == before


def test_one_error_prefix_for_usage_errors(run_cli):
    for argv, names in ((["sphere", "--r1", "abc"], ["sphere: ", "--r1", "'abc'"]),
                        (["bangbang-map", "--n", "3"], ["bangbang-map: ", "--n"]),
                        (["simulate"], ["simulate: "]),
                        (["nope"], ["COMMAND"])):
        code, _, err = run_cli(*argv)
        assert code == 2, argv
        _one_error(err, *names)
        assert not err.startswith("ctether sphere")


def test_mesh_must_divide_the_sphere(run_cli):
    code, out, err = run_cli(*SPHERE, "--mesh", "7")
    assert code == 2 and out == ""
    # 180/7 = 25.7 rings: the neighbours are 26 rings (6.923 deg) and 25 (7.2 deg)
    _one_error(err, "--mesh = 7.0", "6.92308 (26 rings)", "7.2 (25 rings)")
    code, out, err = run_cli(*SPHERE, "--mesh", "7.5", "--json")
    assert code == 0
    d = _strict_json(out)
    assert d["mesh_deg"] == 7.5 and d["n_elements"] == 24 * 48
    code, _, err = run_cli("sphere-map", "--n", "3", "--mesh", "11", "--out", "x.nc")
    assert code == 2
    _one_error(err, "--mesh", "11.25 (16 rings)", "10.5882 (17 rings)")


def test_every_help_lists_the_exit_codes(run_cli):
    from coulomb_tether.cli import EXIT_CODES, build_parser

    sub = next(a for a in build_parser()._actions if a.dest == "command")
    for cmd in [None, *sub.choices]:
        code, out, _ = run_cli(*([cmd] if cmd else []), "--help")
        assert code == 0 and "exit codes:" in out, cmd
        text = " ".join(out.split())
        for c in (0, 1, 2):
            assert f"{c}: {' '.join(EXIT_CODES[c].split())}" in text, (cmd, c)
    code, out, _ = run_cli("bangbang", "--help")
    assert "4: no solution" in " ".join(out.split())
    code, out, _ = run_cli("reproduce", "--help")
    assert "5: the report was written" in " ".join(out.split())
