"""Sweeps: points equal single runs, seeds independent of workers, bad specs refused."""

import math

import numpy as np
import pytest

import coulomb_tether as ct
from coulomb_tether import ScenarioError, simulate
from coulomb_tether.sweep import open_sweep
from coulomb_tether.sweep.spec import parse
from _sweep_checks import metrics_from_simulation, same_dataset

#: a short radial sweep: 2 x 2 grid, 6 draws (half a day, 121 samples)
BASE = """
scenario = "radial-regulation"
batch = 4
[set]
"simulation.duration" = 43200.0
"simulation.samples" = 121
[grid]
"control.C1" = [11.0, 14.0]
"control.C2" = {start = 2.0, stop = 4.0, num = 2}
[draws]
count = 6
seed = 7
"initial.psi" = {normal = [0.0, 0.05]}
"initial.dL" = {uniform = [-1.0, 1.0]}
"""


@pytest.fixture(scope="module")
def serial():
    return ct.sweep(BASE, workers=1)


def _same(a, b):
    same_dataset(a, b, coords=False)


def test_layout_and_draws(serial):
    assert serial["status"].dims == ("control.C1", "control.C2", "draw")
    assert serial["status"].shape == (2, 2, 6)
    assert list(serial["control.C2"].values) == [2.0, 4.0]
    assert serial["max_abs_dL"].attrs["units"] == "m"
    # each draw from its own child of SeedSequence(seed), the fields in key order
    children = np.random.SeedSequence(7).spawn(6)
    for j, child in enumerate(children):
        rng = np.random.default_rng(child)
        assert serial["initial.dL"].values[j] == rng.uniform(-1.0, 1.0)
        assert serial["initial.psi"].values[j] == rng.normal(0.0, 0.05)
    assert (serial["status"] == 0).all() and (serial["message"] == "finished").all()
    # Routh-Hurwitz on C1~ > 9, C2~ > 0 (Eq. 4.19-4.20 region): every point is stable
    assert (serial["hurwitz"] == 1).all()


def test_point_equals_single_simulate_run(serial):
    template = ct.load_scenario("radial-regulation").replace(
        {"simulation.duration": 43200.0, "simulation.samples": 121})
    for i, j, d in ((0, 1, 0), (1, 0, 5)):
        scenario = template.replace({
            "control.C1": float(serial["control.C1"][i]),
            "control.C2": float(serial["control.C2"][j]),
            "initial.dL": float(serial["initial.dL"][d]),
            "initial.psi": float(serial["initial.psi"][d])})
        one = simulate(scenario, model="nonlinear")
        got = {k: serial[k].values[i, j, d].item() for k in
               ("settling_time", "max_abs_dL", "max_abs_q1", "saturated_time", "final_dL",
                "final_out_of_plane", "t_stop")}
        # a lane ensemble member is bit for bit its single run (README), so are its metrics
        want = metrics_from_simulation(one, 0.01)
        for key, value in got.items():
            if key == "saturated_time":     # a sum, taken in another order
                assert value == pytest.approx(want[key], rel=1e-13, abs=0.0), key
            else:
                assert value == want[key], key
        # and the metrics are what their definitions say, computed here independently
        t, dl = one.time.values, np.abs(one.dL.values)
        assert got["max_abs_dL"] == dl.max()
        assert got["max_abs_q1"] == np.abs(one.q1.values).max()
        late = t >= t[-1] - 2 * math.pi / scenario.orbit.omega
        assert got["final_out_of_plane"] == np.abs(one.theta.values[late]).max()
        above = [k for k in range(t.size) if dl[k] > 0.01]
        assert got["settling_time"] == (math.inf if above[-1] == t.size - 1
                                        else t[above[-1] + 1])
        assert got["saturated_time"] == 0.0 and got["t_stop"] == 43200.0


def test_parallel_equals_serial_and_store_equals_memory(serial, tmp_path):
    par = ct.sweep(BASE, workers=2, out=tmp_path / "par")
    _same(par, serial)
    assert par.attrs["complete"] and int(par["block_done"].sum()) == 8
    again = open_sweep(tmp_path / "par")
    _same(again, serial)


def test_settling_and_saturation_when_the_charge_is_limited(tmp_path):
    # q_max far below the charge the 1 m error asks for: the charge saturates, the
    # sweep records it; the saturated time can only grow as q_max shrinks
    spec = BASE.replace('"control.C1" = [11.0, 14.0]',
                        '"control.q_max" = [1e-7, 1e-6, 1e-3]').replace(
        '"control.C2" = {start = 2.0, stop = 4.0, num = 2}', "").replace("count = 6",
                                                                         "count = 2")
    ds = ct.sweep(spec, workers=1)
    sat = ds["saturated_time"].values
    assert (sat[0] >= sat[1]).all() and (sat[1] >= sat[2]).all()
    assert (sat[0] > 0).all() and (sat[2] == 0).all()
    assert (ds["max_abs_q1"].values[0] <= 1e-7 * (1 + 1e-12)).all()


def test_failed_point_is_recorded_and_the_sweep_goes_on():
    spec = """
scenario = "radial-regulation"
[set]
"simulation.duration" = 43200.0
"simulation.samples" = 121
[grid]
"initial.dL_rate" = [0.0, -1.0]
"""
    ds = ct.sweep(spec, workers=1)
    assert ds["status"].dims == ("initial.dL_rate", "draw")
    assert ds["status"].values[:, 0].tolist() == [0, 1]
    assert ds["message"].values[1, 0] == "collision"
    assert ds["settling_time"].values[1, 0] == math.inf
    assert 0 < ds["t_stop"].values[1, 0] < 43200.0
    with pytest.raises(Exception, match="collision"):
        simulate(ct.load_scenario("radial-regulation").replace(
            {"simulation.duration": 43200.0, "simulation.samples": 121,
             "initial.dL_rate": -1.0}), model="nonlinear")


def test_other_spec_into_the_same_folder_is_refused(tmp_path):
    small = BASE.replace("count = 6", "count = 2")
    ct.sweep(small, workers=1, out=tmp_path)
    before = sorted(p.name for p in (tmp_path / "sweep.zarr").iterdir())
    with pytest.raises(ScenarioError, match="another spec"):
        ct.sweep(small.replace("seed = 7", "seed = 8"), workers=1, out=tmp_path)
    assert sorted(p.name for p in (tmp_path / "sweep.zarr").iterdir()) == before
    # the same spec, written differently (key order, an explicit default), is the same
    same = small.replace("batch = 4", "batch = 4\n[metrics]\nsettle_dL = 0.01")
    assert parse(same)[0].digest() == parse(small)[0].digest()


BAD = [
    ("nonsense = 1", "nonsense: unknown key of a sweep spec"),
    ('[grid]\n"control.C9" = [1.0]', "grid.control.C9: unknown key"),
    ('[grid]\n"control.C1" = []', "grid.control.C1: empty axis"),
    ('[grid]\n"control.C1" = {start = 10.0, stop = 12.0, num = 0}',
     "grid.control.C1.num = 0: must be between 1"),
    ('[grid]\n"simulation.dynamics" = [1.0, 2.0]', "grid.simulation.dynamics: cannot be "
     "swept: the field is not numeric"),
    ('[grid]\n"craft.mass" = [1.0, 2.0]', "grid.craft.mass: cannot be swept: the field "
     "is a pair"),
    ('[grid]\n"control.C1" = [12.0, 2e4]', "grid.control.C1 = 20000.0: must lie in "
     "[-1e4, 1e4]"),
    ('[draws]\ncount = 4\nseed = 1\n"initial.dL" = {uniform = [1.0, -1.0]}',
     "draws.initial.dL.uniform = [1.0, -1.0]: needs low < high"),
    ('[draws]\ncount = 4\nseed = 1\n"initial.psi" = {normal = [0.0, -0.1]}',
     "draws.initial.psi.normal = [0.0, -0.1]: needs a positive standard deviation"),
    ('[draws]\ncount = 4\nseed = 1\n"initial.psi" = {cauchy = [0.0, 0.1]}',
     "draws.initial.psi.cauchy: unknown distribution"),
    ('[draws]\ncount = 4\n"initial.psi" = {normal = [0.0, 0.1]}',
     "draws.seed: missing required key"),
    # a draw that puts the craft in contact: the single-run check, naming the draw
    ('[draws]\ncount = 4\nseed = 1\n"initial.dL" = {uniform = [-30.0, -24.5]}',
     "draws.initial.dL (draw 0) = "),
]


@pytest.mark.parametrize("text, message", BAD)
def test_bad_spec_is_one_line_exit_2_nothing_written(text, message, run_cli, tmp_path):
    spec = tmp_path / "bad.toml"
    spec.write_text('scenario = "radial-regulation"\n' + text + "\n")
    code, out, err = run_cli("sweep", str(spec), "--out", str(tmp_path / "out"))
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("ctether: error: "), err
    assert message in err, err
    assert not (tmp_path / "out").exists()


def test_cli_options(run_cli, tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text(BASE)
    code, _, err = run_cli("sweep", str(spec), "--scheduler", "tcp://x:1", "--workers", "2")
    assert code == 2 and "--workers" in err
    code, _, err = run_cli("sweep", str(spec), "--workers", "0", "--out", str(tmp_path / "o"))
    assert code == 2 and "--workers = 0: must be at least 1" in err
    assert not (tmp_path / "o").exists()


def test_wide_initial_axis_is_one_template_in_pieces():
    # 600 points along an initial.* axis share one template; they run in pieces of
    # RUNS = 512 (bounded memory) and each is the ensemble's own run, bit for bit
    spec = """
scenario = "radial-regulation"
batch = 4
[set]
"simulation.duration" = 43200.0
"simulation.samples" = 101
[grid]
"initial.dL" = {start = -1.0, stop = 1.0, num = 600}
"""
    ds = ct.sweep(spec, workers=1)
    assert ds["status"].dims == ("initial.dL", "draw") and ds["status"].shape == (600, 1)
    assert ds["initial.dL"].values[0] == -1.0 and ds["initial.dL"].values[-1] == 1.0
    template = ct.load_scenario("radial-regulation").replace(
        {"simulation.duration": 43200.0, "simulation.samples": 101})
    ens = ct.simulate_ensemble(template, {"initial.dL": ds["initial.dL"].values},
                               reduce="summary", tail=1.0)
    np.testing.assert_array_equal(ds["max_abs_dL"].values[:, 0],
                                  ens["dL"].sel(stat="max_abs_tail").values)
    np.testing.assert_array_equal(ds["final_dL"].values[:, 0],
                                  ens["dL"].sel(stat="final").values)
