"""Scenario loading, immutability, round trips and bad input (API and CLI)."""

import math

import pytest

from coulomb_tether import ScenarioError, load_scenario
from coulomb_tether.scenario import Scenario, builtin_names


def test_builtin_radial_matches_table_41(table41):
    assert table41.configuration == "radial"
    assert table41.craft.mass == (150.0, 150.0)
    assert table41.reference.L0 == 25.0
    assert table41.orbit.omega == 7.2915e-5
    assert table41.initial.dL == 0.5 and table41.initial.psi == 0.1
    assert table41.initial.theta == 0.1 and table41.initial.psi_rate == 0.0
    assert table41.simulation.duration == 3 * 86400.0
    # C2~ = alpha sqrt(n - 9) with n = 12, alpha = 2.28 (Eq. 4.47)
    assert table41.control.C2 == pytest.approx(2.28 * math.sqrt(3), rel=1e-14)


def test_every_builtin_loads():
    for name in builtin_names():
        assert load_scenario(name).name == name


def test_immutable_and_replace(table41):
    with pytest.raises(AttributeError):
        table41.name = "x"
    with pytest.raises(AttributeError):
        table41.craft.mass = (1.0, 2.0)
    other = table41.replace({"craft.mass": [100.0, 400.0], "initial.psi": 0.05})
    assert other.craft.mass == (100.0, 400.0) and other.initial.psi == 0.05
    assert table41.craft.mass == (150.0, 150.0)
    assert other != table41 and table41.replace({}) == table41


def test_toml_round_trip(table41, tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(table41.to_toml())
    assert load_scenario(path) == table41


def test_gains_from_n_alpha(table41):
    data = table41.to_dict()
    data["control"] = {"n": 12.0, "alpha": 2.28}
    from coulomb_tether.configurations import radial

    g = radial.gains(Scenario(data).to_dict()["control"])
    assert g == {"C1": 12.0, "C2": pytest.approx(table41.control.C2, rel=1e-15)}


BAD = [
    ({"craft.mass": [150.0, -150.0]}, "craft.mass[1]", "positive"),
    ({"craft.mass": [0.0, 150.0]}, "craft.mass[0]", "positive"),
    ({"craft.mass": 150.0}, "craft.mass", "two numbers"),
    ({"reference.L0": -25.0}, "reference.L0", "positive"),
    ({"simulation.duration": 0.0}, "simulation.duration", "positive"),
    ({"simulation.duration": math.inf}, "simulation.duration", "finite"),
    ({"initial.psi": math.nan}, "initial.psi", "finite"),
    ({"initial.psi": "0.1"}, "initial.psi", "number"),
    ({"initial.phi": 0.1}, "initial.phi", "unknown key"),
    ({"control.K1": 1.0}, "control.K1", "unknown key"),
    ({"configuration": "helical"}, "configuration", "unknown"),
    ({"simulation.dynamics": "magic"}, "simulation.dynamics", "unknown value"),
    ({"control.n": 12.0}, "control.n", "not both"),
    ({"simulation.samples": 10.5}, "simulation.samples", "integer"),
    ({"simulation.samples": 1}, "simulation.samples", "between 2 and"),
    ({"craft": 5.0}, "craft", "expected a table"),
    ({"initial.dL": -24.0}, "initial.dL", "would touch"),
    ({"orbit.omega": 1.0}, "orbit.omega", "inside the Earth"),
]


@pytest.mark.parametrize("changes, key, reason", BAD)
def test_bad_values_name_the_key(table41, changes, key, reason):
    with pytest.raises(ScenarioError) as info:
        table41.replace(changes)
    assert info.value.key == key
    assert reason in str(info.value)
    assert str(info.value).startswith(key)


def test_missing_required_key(table41):
    data = table41.to_dict()
    del data["reference"]["L0"]
    with pytest.raises(ScenarioError, match=r"^reference\.L0: missing required key"):
        Scenario(data)
    data = table41.to_dict()
    del data["control"]["C2"]
    with pytest.raises(ScenarioError, match=r"^control\.C2: missing"):
        Scenario(data)
    data = table41.to_dict()
    del data["craft"]
    with pytest.raises(ScenarioError, match=r"^craft: missing required table"):
        Scenario(data)


def test_unknown_table(table41):
    data = table41.to_dict()
    data["thrusters"] = {"F": 1.0}
    with pytest.raises(ScenarioError, match=r"^thrusters: unknown table"):
        Scenario(data)


def test_not_toml(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("name = [unclosed\n")
    with pytest.raises(ScenarioError, match="not a valid TOML file"):
        load_scenario(bad)
    binary = tmp_path / "bin.toml"
    binary.write_bytes(b"\xff\xfe\x00\x01")
    with pytest.raises(ScenarioError, match="not a text"):
        load_scenario(binary)
    with pytest.raises(ScenarioError, match="unknown built-in scenario"):
        load_scenario("no-such-scenario")


def _write(tmp_path, table41, changes):
    data = table41.to_dict()
    for dotted, value in changes.items():
        t, k = dotted.split(".")
        if value is None:
            del data[t][k]
        else:
            data[t][k] = value
    from coulomb_tether.scenario import dumps

    path = tmp_path / "case.toml"
    path.write_text(dumps(data))
    return path


CLI_BAD = [
    ({"craft.mass": [150.0, -1.0]}, "craft.mass[1]"),
    ({"reference.L0": None}, "reference.L0"),
    ({"initial.bogus": 1.0}, "initial.bogus"),
    ({"simulation.duration": -5.0}, "simulation.duration"),
    ({"initial.psi": "x"}, "initial.psi"),
]


@pytest.mark.parametrize("changes, key", CLI_BAD)
@pytest.mark.parametrize("command", ["simulate", "analyze"])
def test_cli_bad_input_one_line_exit_2_no_output(tmp_path, table41, run_cli, changes, key,
                                                  command):
    path = _write(tmp_path, table41, changes)
    out_nc = tmp_path / "out.nc"
    extra = ["--out", str(out_nc)] if command == "simulate" else []
    code, out, err = run_cli(command, str(path), *extra)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and key in lines[0] and "Traceback" not in err
    assert not out_nc.exists()
    assert not list(tmp_path.glob(".out.nc.*"))


def test_cli_not_toml_and_unknown_name(tmp_path, run_cli):
    bad = tmp_path / "bad.toml"
    bad.write_text("this is = = not toml")
    for target in (str(bad), "no-such-scenario", str(tmp_path / "missing.toml")):
        code, _, err = run_cli("simulate", target)
        assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_cli_set_override(run_cli):
    code, _, err = run_cli("analyze", "radial-regulation", "--set", "control.C1=8.0", "--json")
    assert code == 0 and "Routh-Hurwitz" in err
    code, _, err = run_cli("analyze", "radial-regulation", "--set", "craft.mass=[1.0,-2.0]")
    assert code == 2 and "craft.mass[1]" in err


def test_scenario_pickles_and_copies(table41):
    import copy
    import pickle

    assert pickle.loads(pickle.dumps(table41)) == table41
    assert copy.deepcopy(table41) == table41 and copy.copy(table41) == table41


def test_cli_bad_plot_path_writes_nothing(tmp_path, run_cli):
    nc = tmp_path / "r.nc"
    code, _, err = run_cli("simulate", "radial-regulation", "--out", str(nc),
                           "--plot", str(tmp_path / "r.xyz"))
    assert code == 2 and "--plot" in err and len(err.strip().splitlines()) == 1
    assert not nc.exists()
    code, _, err = run_cli("simulate", "radial-regulation", "--out", str(tmp_path))
    assert code == 2 and "--out" in err
