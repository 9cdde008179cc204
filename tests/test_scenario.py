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
    ({"craft.mass": [150.0, -150.0]}, "craft.mass[1]", "must lie in [0.001, 1e6] kg"),
    ({"craft.mass": [0.0, 150.0]}, "craft.mass[0]", "must lie in"),
    ({"craft.mass": 150.0}, "craft.mass", "two numbers"),
    ({"reference.L0": -25.0}, "reference.L0", "must lie in [0.01, 1e6] m"),
    ({"simulation.duration": 0.0}, "simulation.duration", "must lie in"),
    ({"simulation.duration": math.inf}, "simulation.duration", "finite"),
    ({"initial.psi": math.nan}, "initial.psi", "finite"),
    ({"initial.psi": "0.1"}, "initial.psi", "number"),
    ({"initial.phi": 0.1}, "initial.phi", "unknown key"),
    ({"control.K1": 1.0}, "control.K1", "unknown key"),
    ({"configuration": "helical"}, "configuration", "unknown"),
    ({"simulation.dynamics": "magic"}, "simulation.dynamics", "unknown value"),
    ({"control.n": 12.0}, "control.n", "not both"),
    ({"simulation.samples": 10.5}, "simulation.samples", "integer"),
    ({"simulation.samples": 1}, "simulation.samples", "must lie in [2, 1e7]"),
    ({"craft": 5.0}, "craft", "expected a table"),
    ({"initial.dL": -24.0}, "initial.dL", "would touch"),
    ({"orbit.omega": 1.0}, "orbit.omega", "must lie in [1e-10, 0.01] rad/s"),
    ({"orbit.omega": 5e-3}, "orbit.omega", "between the Earth's surface"),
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


# ---------------------------------------------------------------------------
# The validation layer: one class of bad input per test (issue 11)
# ---------------------------------------------------------------------------

FORMATIONS = [n for n in builtin_names() if not n.startswith("freespace")]


def _one_line_exit_2(code, err, key):
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1 and key in lines[0] and "Traceback" not in err, err
    return lines[0]


def test_every_numeric_field_declares_its_range_and_show_prints_it(run_cli):
    from coulomb_tether.scenario import fields_of

    for name in builtin_names():
        scn = load_scenario(name)
        fields = fields_of(scn.configuration)
        text = scn.to_toml()
        code, out, _ = run_cli("show", name, "--resolved")
        assert code == 0 and out == text
        resolved = scn.to_dict()
        for key, field in fields.items():
            table, _, name_ = key.rpartition(".")
            if not field.numeric or name_ not in resolved.get(table, {}):
                continue
            assert field.has_range and field.lo < field.hi, key
            line = next(ln for ln in text.splitlines()
                        if ln.startswith(name_ + " = ")
                        and field.range_text() in ln)
            assert field.doc in line, key


def test_show_resolved_comments_never_touch_the_value():
    import re

    for name in builtin_names():
        for line in load_scenario(name).to_toml().splitlines():
            assert not re.search(r"\S ?# ", line.split('"')[-1]), line
    # sun_elevation = 0.40927970959267024 is longer than the comment column
    line = next(ln for ln in load_scenario("along-track-srp").to_toml().splitlines()
                if ln.startswith("sun_elevation"))
    assert "0.40927970959267024  # " in line


# class 4: garbage that used to run with exit 0
@pytest.mark.parametrize("key, value, text", [
    ("simulation.rtol", 10.0, "simulation.rtol = 10.0: must lie in [1e-15, 0.001]"),
    ("initial.theta", 100.0, "initial.theta = 100.0: must lie in (-pi/2, pi/2) rad"),
    ("initial.psi", 1e6, "initial.psi = 1000000.0: must lie in (-pi/2, pi/2) rad"),
    ("simulation.duration", 1e300, "simulation.duration = 1e+300: must lie in [0.001, 3.2e9] s"),
    ("simulation.duration", 1e9, "covers 1.16e+04 orbits"),
])
def test_out_of_range_values_are_refused_with_key_value_range(table41, key, value, text):
    with pytest.raises(ScenarioError) as info:
        table41.replace({key: value})
    assert info.value.key == key and text in str(info.value)
    assert str(info.value).startswith(f"{key} = ")


def test_set_value_with_a_newline_or_a_table_is_refused(run_cli):
    for value in ("8.0\n[orbit]\nomega = 1.0", "8.0\nC2 = 1.0", "8.0\r\n"):
        code, out, err = run_cli("analyze", "radial-regulation", "--set",
                                 f"control.C1={value}")
        assert "one value" in _one_line_exit_2(code, err, "control.C1") and not out
    code, _, err = run_cli("analyze", "radial-regulation", "--set", "control.C1=8 9")
    _one_line_exit_2(code, err, "control.C1")


def test_a_named_pipe_is_refused_without_being_opened(tmp_path, run_cli):
    import os
    import threading

    fifo = tmp_path / "scenario.toml"
    os.mkfifo(fifo)
    box = {}
    worker = threading.Thread(target=lambda: box.update(r=run_cli("analyze", str(fifo))),
                              daemon=True)
    worker.start()
    worker.join(20)
    if worker.is_alive():                   # unblock the reader before failing
        with open(fifo, "w"):
            pass
        pytest.fail("reading the scenario blocked on a named pipe")
    code, _, err = box["r"]
    assert "not a regular file" in _one_line_exit_2(code, err, "scenario")
    with pytest.raises(ScenarioError, match="not a regular file"):
        load_scenario("/dev/null")


# class 5: bad input that used to end as a physical failure or a bare Python message
CLASS5 = [
    ({"initial.dL": 1e300}, "initial.dL"),
    ({"control.C1": 1e300}, "control.C1"),
    ({"craft.mass": [1e300, 1e300]}, "craft.mass[0]"),
    ({"simulation.rtol": 1e-30, "simulation.atol": 1e-30}, "simulation.rtol"),
    ({"reference.L0": 1e300}, "reference.L0"),
    ({"plasma.debye_length": 1e-3}, "plasma.debye_length"),
    ({"orbit.omega": 1e-300}, "orbit.omega"),
    ({"craft.mass": [int("9" * 300), 150]}, "craft.mass[0]"),
    ({"orbit.mu": 1e-300}, "orbit.mu"),
    ({"orbit.mu": 1e5}, "orbit.omega"),     # in range, but the chief inside the Earth
]


@pytest.mark.parametrize("changes, key", CLASS5)
def test_bad_input_is_an_input_error_naming_its_key(table41, tmp_path, run_cli, changes,
                                                    key):
    with pytest.raises(ScenarioError) as info:
        table41.replace(changes)
    assert info.value.key == key
    if "orbit.mu" in changes and key == "orbit.omega":
        assert "with orbit.mu = 100000" in str(info.value)
    path = _write(tmp_path, table41, changes)
    for command in (("analyze", "--json"), ("simulate",)):
        code, out, err = run_cli(command[0], str(path), *command[1:])
        _one_line_exit_2(code, err, key)
        assert not out


def test_cross_field_ranges(table41):
    cases = [
        ({"craft.radius": [20.0, 10.0]}, "reference.L0", "craft.radius"),
        ({"reference.L0": 5e5}, "reference.L0", "1% of the chief orbit radius"),
        ({"initial.dL": 30.0}, "initial.dL", "must not exceed reference.L0"),
        ({"initial.dL": -24.5}, "initial.dL", "craft.radius"),
        ({"plasma.debye_length": 0.4}, "plasma.debye_length", "reference.L0"),
        ({"orbit.omega": 1e-2}, "orbit.omega", "the Earth's surface"),
    ]
    for changes, key, text in cases:
        with pytest.raises(ScenarioError) as info:
            table41.replace(changes)
        assert info.value.key == key and text in str(info.value), changes
    # the edges themselves are accepted: 50 L0/lambda_d, 10000 orbits, dL = L0
    ok = table41.replace({"plasma.debye_length": 0.5, "initial.dL": 25.0,
                          "simulation.duration": 1e4 * 2 * math.pi / 7.2915e-5})
    assert ok.plasma.debye_length == 0.5


# class 8: API errors that were not ScenarioError
@pytest.mark.parametrize("changes, key", [
    ([("initial.psi", 0.1)], "changes"),
    ("initial.psi", "changes"),
    ({5: 1}, "changes"),
    ({"initial..psi": 0.1}, "initial..psi"),
    ({"initial.psi.x": 0.1}, "initial.psi.x"),
    ({"": 0.1}, ""),
    ({"initial.dL": 10**400}, "initial.dL"),
    ({"initial.dL": -10**400}, "initial.dL"),
    ({"initial.dL": True}, "initial.dL"),
    ({"simulation.samples": 10**400}, "simulation.samples"),
    ({"craft.mass": [150.0, 10**5000]}, "craft.mass[1]"),
    ({"initial.psi": 1 + 2j}, "initial.psi"),
])
def test_replace_refuses_bad_arguments_with_scenario_errors(table41, changes, key):
    with pytest.raises(ScenarioError) as info:
        table41.replace(changes)
    assert info.value.key == key
    assert len(str(info.value)) < 300 and "\n" not in str(info.value)


def test_replace_takes_numpy_values(table41):
    import numpy as np

    scn = table41.replace({"craft.mass": np.array([100.0, 400.0]),
                           "initial.psi": np.float32(0.25), "simulation.samples": np.int64(11),
                           "initial.theta": np.array(0.125), "craft.radius": (np.int64(1), 2)})
    assert scn.craft.mass == (100.0, 400.0) and scn.initial.psi == 0.25
    assert scn.simulation.samples == 11 and type(scn.simulation.samples) is int
    assert scn.initial.theta == 0.125 and type(scn.initial.theta) is float
    assert scn.craft.radius == (1.0, 2.0)
    assert scn == table41.replace({"craft.mass": [100.0, 400.0], "initial.psi": 0.25,
                                   "simulation.samples": 11, "initial.theta": 0.125,
                                   "craft.radius": [1.0, 2.0]})
    for bad, key in ((np.zeros(3), "craft.mass"), (np.zeros((2, 2)), "craft.mass"),
                     (np.array([1.0, np.nan]), "craft.mass[1]"),
                     (np.bool_(True), "craft.mass")):
        with pytest.raises(ScenarioError) as info:
            table41.replace({"craft.mass": bad})
        assert info.value.key == key


def test_load_scenario_refuses_empty_and_odd_names(tmp_path):
    for bad, reason in (("", "empty"), ("  ", "empty"), (None, "expected a built-in"),
                        (5, "expected a built-in"), (tmp_path, "folder"),
                        ("a\0b.toml", "NUL")):
        with pytest.raises(ScenarioError, match=reason) as info:
            load_scenario(bad)
        assert info.value.key == "scenario"


def test_simulate_argument_errors_name_the_argument(table41):
    from coulomb_tether import simulate

    for kwargs, key in (({"engine": "rk4"}, "engine"), ({"model": "quadratic"}, "model"),
                        ({"model": ["linear"]}, "model"), ({"progress": 5}, "progress")):
        with pytest.raises(ScenarioError) as info:
            simulate(table41, **kwargs)
        assert info.value.key == key


# class 9: deleting keys, show FILE, byte-order marks
def test_unset_switches_gain_design_on_the_command_line(run_cli, table41):
    import json

    code, out, _ = run_cli("analyze", "radial-regulation", "--json", "--unset", "control.C1",
                           "--unset", "control.C2", "--set", "control.n=12.0",
                           "--set", "control.alpha=2.28")
    assert code == 0
    gains = json.loads(out)["gains"]
    assert gains["C1"] == 12.0 and gains["C2"] == pytest.approx(table41.control.C2, rel=1e-15)
    code, _, err = run_cli("analyze", "radial-regulation", "--unset", "control.C2")
    assert "missing required key" in _one_line_exit_2(code, err, "control.C2")
    code, _, err = run_cli("analyze", "radial-regulation", "--unset", "control.n")
    assert "not set" in _one_line_exit_2(code, err, "control.n")


def test_replace_remove(table41):
    scn = table41.replace({"control.n": 12.0, "control.alpha": 2.28},
                          remove=["control.C1", "control.C2"])
    assert "C1" not in scn.control and scn.control.n == 12.0
    # a removed key with a default takes the default again
    slow = table41.replace({"simulation.rtol": 1e-6})
    assert slow.replace(remove=["simulation.rtol"]).simulation.rtol == 5e-12
    assert table41.replace(remove="srp") == table41
    for kwargs, key in (({"remove": ["control.n"]}, "control.n"),
                        ({"remove": [3]}, "remove"), ({"remove": 3}, "remove"),
                        ({"changes": {"control.C1": 1.0}, "remove": ["control.C1"]},
                         "control.C1")):
        with pytest.raises(ScenarioError) as info:
            table41.replace(**kwargs)
        assert info.value.key == key


def test_show_takes_a_file_and_accepts_a_byte_order_mark(tmp_path, run_cli, table41):
    code, text, _ = run_cli("show", "radial-regulation")
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + text.encode("utf-8"))
    assert load_scenario(path) == table41
    code, out, _ = run_cli("show", str(path))
    assert code == 0 and out == text
    code, out, _ = run_cli("show", str(path), "--resolved")
    assert code == 0 and out == table41.to_toml()
    code, _, err = run_cli("show", str(tmp_path / "none.toml"))
    _one_line_exit_2(code, err, "scenario")


def test_strings_with_control_characters_round_trip(table41, tmp_path):
    scn = table41.replace({"title": 'two\nlines, a "quote", a tab\t and \x07 bell \\ \u00e9'})
    path = tmp_path / "s.toml"
    path.write_text(scn.to_toml(), encoding="utf-8")
    assert load_scenario(path) == scn
    with pytest.raises(ScenarioError, match="Unicode"):
        table41.replace({"title": "\udc80"})


@pytest.mark.filterwarnings("ignore:invalid value:RuntimeWarning")   # linspace to inf
def test_setup_overflow_is_mapped_to_its_key(table41):
    """Behind the ranges: build() on unvalidated extremes names the key, never NaN."""
    from coulomb_tether.dynamics.problem import build

    for table, key, value in (("reference", "L0", 1e300), ("orbit", "omega", 1e-300),
                              ("plasma", "debye_length", 1e-300),
                              ("simulation", "duration", math.inf)):
        data = table41.to_dict()
        data[table][key] = value
        raw = table41.replace({})
        object.__setattr__(raw, "_data", data)       # bypass validation on purpose
        with pytest.raises(ScenarioError) as info:
            build(raw)
        assert info.value.key == f"{table}.{key}" and "non-finite" in str(info.value)
    assert build(table41).p.size > 0


def test_toml_integers_past_pythons_digit_limit(tmp_path, run_cli, table41):
    path = _write(tmp_path, table41, {"simulation.samples": 1})
    path.write_text(path.read_text().replace("samples = 1", "samples = 1" + "0" * 5000))
    with pytest.raises(ScenarioError, match="more than 4300 digits"):
        load_scenario(path)
    code, _, err = run_cli("analyze", "radial-regulation", "--set",
                           "initial.dL=" + "1" * 5000)
    assert "digits" in _one_line_exit_2(code, err, "initial.dL")


def test_gains_with_a_singular_closed_loop_still_analyse():
    """C1~ = C2~ = 0 along-track: a zero eigenvalue, so no steady state under SRP."""
    import json
    import warnings

    from coulomb_tether import analyze

    scn = load_scenario("along-track-srp").replace({"control.C1": 0.0, "control.C2": 0.0})
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        d = analyze(scn).to_dict()
    assert any("eigenvalue at 0" in str(w.message) for w in caught)
    assert "srp_offsets" not in d and d["steady_state_offsets"]["dL"] == 0.0
    assert min(abs(complex(*e)) for e in d["eigenvalues"]) < 1e-12
    json.dumps(d, allow_nan=False)
