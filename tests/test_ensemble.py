"""Ensembles: parallel == serial bit for bit, equal to single runs bit for bit, bounded memory."""

import warnings

import numpy as np
import pytest

from coulomb_tether import ScenarioError, simulate, simulate_ensemble
from coulomb_tether.errors import CollisionError


@pytest.fixture(scope="module")
def short(table41):
    return table41.replace({"simulation.duration": 43200.0, "simulation.samples": 301})


@pytest.fixture(scope="module")
def inputs():
    rng = np.random.default_rng(11)
    n = 24
    return {"initial.dL": rng.uniform(-1, 1, n), "initial.psi": rng.uniform(-0.1, 0.1, n),
            "initial.theta": rng.uniform(-0.1, 0.1, n)}


def test_parallel_equals_serial_bit_for_bit(short, inputs):
    par = simulate_ensemble(short, inputs, threads=2, chunk=7)
    ser = simulate_ensemble(short, inputs, threads=1, chunk=24)
    for var in ("L", "psi", "theta", "Q", "q1", "cm_offset"):
        assert np.array_equal(par[var].values, ser[var].values), var


def test_ensemble_member_equals_single_run(short, inputs):
    ens = simulate_ensemble(short, inputs)
    for k in (0, 13):
        one = simulate(short.replace({key: float(v[k]) for key, v in inputs.items()}),
                       model="nonlinear")
        # README: every run gets exactly the bits of its single simulate run
        for var in ("L", "dL", "psi", "theta", "Q", "q1", "q2", "cm_offset"):
            np.testing.assert_array_equal(ens[var].values[k], one[var].values, err_msg=var)
    assert (ens.status == 0).all() and (ens.message == "finished").all()
    assert np.array_equal(ens.initial_dL.values, inputs["initial.dL"])
    assert ens.L.dims == ("run", "time") and ens.L.attrs["units"] == "m"


def test_inertial_ensemble_member_equals_single_run(short, inputs):
    # the kernel converts the inertial samples in place before observing them; a
    # single run converts them in NumPy first (simulation.propagate): the same bits
    scn = short.replace({"simulation.dynamics": "inertial"})
    few = {key: v[:3] for key, v in inputs.items()}
    ens = simulate_ensemble(scn, few, threads=2, chunk=2)
    summ = simulate_ensemble(scn, few, reduce="summary")
    for k in (0, 2):
        one = simulate(scn.replace({key: float(v[k]) for key, v in few.items()}),
                       model="nonlinear")
        for var in ("L", "dL", "psi", "theta", "Q", "cm_offset"):
            np.testing.assert_array_equal(ens[var].values[k], one[var].values, err_msg=var)
        np.testing.assert_array_equal(summ.L.values[k, 0], one.L.values[-1])


def test_summary_reduction(short, inputs):
    full = simulate_ensemble(short, inputs)
    summ = simulate_ensemble(short, inputs, reduce="summary", tail=0.2)
    assert summ.dL.dims == ("run", "stat")
    assert list(summ.stat.values) == ["final", "max_abs_tail", "rms_tail"]
    assert summ.dL.attrs == full.dL.attrs and set(summ.data_vars) == set(full.data_vars)
    tail = full.time >= full.time[-1] * 0.8 - 1e-6
    assert tail.sum() == 61                     # the last 20 % of 301 samples
    # the compiled kernel observes the tail alone and reduces it sample by sample: the
    # statistics of the same bits as NumPy's on the full histories (a final value and
    # a maximum are exact; the RMS is summed in order, measured equal to NumPy's here,
    # which may sum in another order: a few ulp allowed)
    for var in ("L", "dL", "psi", "theta", "Q", "q1", "q2", "cm_offset", "saturated"):
        np.testing.assert_array_equal(summ[var].sel(stat="final"), full[var].isel(time=-1))
        np.testing.assert_array_equal(summ[var].sel(stat="max_abs_tail"),
                                      np.abs(full[var].where(tail, drop=True)).max("time"))
        np.testing.assert_allclose(summ[var].sel(stat="rms_tail"),
                                   np.sqrt((full[var].where(tail, drop=True) ** 2).mean("time")),
                                   rtol=2e-15, atol=0, err_msg=var)


def test_summary_of_stopped_runs_skips_the_nan_samples(short):
    # run 1 collides at 24.94 s: with tail = 1 its statistics are NumPy's
    # nan-statistics of the samples before the collision; with tail = 0.1 none is left
    # (NaN); its final value is NaN either way
    initial = {"initial.dL_rate": [0.0, -1.0, 0.0]}
    full = simulate_ensemble(short, initial)
    for tail in (1.0, 0.1):
        summ = simulate_ensemble(short, initial, reduce="summary", tail=tail)
        mask = full.time >= full.time[-1] * (1 - tail) - 1e-9 * full.time[-1]
        for var in ("L", "psi", "Q"):
            h = full[var].values[:, mask.values]
            with np.errstate(invalid="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)    # all-NaN tails
                expected = np.stack([full[var].values[:, -1], np.nanmax(np.abs(h), axis=1),
                                     np.sqrt(np.nanmean(h**2, axis=1))], axis=1)
            np.testing.assert_allclose(summ[var].values, expected, rtol=2e-15, atol=0,
                                       equal_nan=True, err_msg=f"{var}, tail {tail}")
        assert np.isnan(summ.L.values[1, 0])               # no final value after a stop
        assert np.isnan(summ.L.values[1, 1]) == (tail < 1)  # NaN only if nothing was left
        assert np.isfinite(summ.L.values[[0, 2]]).all()


def test_compiled_atan2_against_numpy():
    from coulomb_tether.dynamics.observe import atan2

    rng = np.random.default_rng(5)
    y, x = rng.normal(size=(2, 4000)) * 10.0 ** rng.uniform(-200, 200, size=(2, 4000))
    # every octant, the reduction's boundaries, zeros and the axes
    t3 = np.tan(3 * np.pi / 8)
    extra = [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0), (0.0, 0.0), (1.0, 1.0),
             (-1.0, -1.0), (0.66, 1.0), (0.6600001, 1.0), (t3, 1.0), (-t3, -1.0),
             (1e-300, -1.0), (-1e-300, -1.0), (5e-324, 1.0)]
    y = np.concatenate([y, [e[0] for e in extra]])
    x = np.concatenate([x, [e[1] for e in extra]])
    got = np.array([atan2(a, b) for a, b in zip(y, x)])
    ref = np.arctan2(y, x)
    # within 2 ulp of the result (Cephes' bound; measured 2)
    assert np.all(np.abs(got - ref) <= 2 * np.spacing(np.abs(ref)) + 5e-324)
    assert atan2(0.0, -1.0) == np.pi and atan2(-0.0, -1.0) == -np.pi


def test_memory_guard_and_bad_input(short):
    with pytest.raises(ScenarioError, match="reduce='summary'"):
        simulate_ensemble(short, {"initial.dL": np.zeros(10)}, max_bytes=1000)
    with pytest.raises(ScenarioError, match=r"^initial\.phi"):
        simulate_ensemble(short, {"initial.phi": [0.1]})
    with pytest.raises(ScenarioError, match="values"):
        simulate_ensemble(short, {"initial.dL": [0.1, 0.2], "initial.psi": [0.1]})
    with pytest.raises(ScenarioError, match="finite"):
        simulate_ensemble(short, {"initial.dL": [np.nan]})


def test_failures_are_recorded_not_raised(short):
    ens = simulate_ensemble(short, {"initial.dL_rate": [0.0, -1.0, 0.0]})
    assert list(ens.status.values) == [0, 1, 0]
    assert ens.message.values[1] == "collision"
    t = float(ens.t_stop[1])
    # the single run's collision (tests/test_simulation_radial.py: 24.94 s for 12 h)
    with pytest.raises(CollisionError) as info:
        simulate(short.replace({"initial.dL_rate": -1.0}), model="nonlinear")
    assert t == info.value.time
    assert np.isnan(ens.L.values[1][ens.time.values > t]).all()
    assert np.isfinite(ens.L.values[0]).all()


def test_thruster_configuration_ensemble_reports_thrusts():
    from coulomb_tether import load_scenario

    scn = load_scenario("along-track-regulation").replace(
        {"simulation.duration": 20000.0, "simulation.samples": 101})
    ens = simulate_ensemble(scn, {"initial.psi": [0.05, -0.02]})
    one = simulate(scn.replace({"initial.psi": -0.02}), model="nonlinear")
    for var in ("F1", "F3", "psi", "phi", "dL"):
        np.testing.assert_array_equal(ens[var].values[1], one[var].values, err_msg=var)
    assert "F2" not in ens and ens.F1.attrs["units"] == "N"
    # Eq. 5.14 at t = 0 for the first run: F1 = mu_red L_ref K1 Omega^2 psi(0)
    omega = scn.orbit.omega
    assert float(ens.F1[0, 0]) == pytest.approx(75.0 * 25.0 * 6.0 * omega**2 * 0.05, rel=1e-14)


def test_each_run_passes_the_single_run_checks(short):
    # run 1 starts in contact: refused up front, with the single run's message
    with pytest.raises(ScenarioError) as single:
        short.replace({"initial.dL": -24.2})
    with pytest.raises(ScenarioError) as ens:
        simulate_ensemble(short, {"initial.dL": [0.1, -24.2, 0.3]})
    assert ens.value.key == single.value.key == "initial.dL"
    assert str(ens.value) == f"{single.value} (ensemble run 1)"
    with pytest.raises(ScenarioError, match=r"^initial\.theta = 2\.0: must lie in .*"
                                            r"\(ensemble run 0\)$"):
        simulate_ensemble(short, {"initial.theta": [2.0]})


@pytest.mark.parametrize("kwargs, key", [
    ({"threads": "2"}, "threads"), ({"threads": 1.5}, "threads"),
    ({"threads": True}, "threads"), ({"threads": 0}, "threads"),
    ({"chunk": 2.0}, "chunk"), ({"tail": "0.1"}, "tail"), ({"tail": 0.0}, "tail"),
    ({"reduce": ["none"]}, "reduce"), ({"max_bytes": -1}, "max_bytes"),
    ({"progress": "yes"}, "progress"),
])
def test_argument_errors_name_the_argument(short, kwargs, key):
    with pytest.raises(ScenarioError) as info:
        simulate_ensemble(short, {"initial.dL": [0.1]}, **kwargs)
    assert info.value.key == key


@pytest.mark.parametrize("initial, key", [
    ([0.1, 0.2], "initial"), ({5: [0.1]}, "initial"), ({"initial.dL": ["a"]}, "initial.dL"),
    ({"initial.dL": [True, False]}, "initial.dL"), ({"initial.dL": [10**400]}, "initial.dL"),
    ({"initial.dL": 0.1}, "initial.dL"),
])
def test_bad_initial_arrays_name_the_key(short, initial, key):
    with pytest.raises(ScenarioError) as info:
        simulate_ensemble(short, initial)
    assert info.value.key == key


def test_freespace_scenarios_are_refused():
    with pytest.raises(ScenarioError) as info:
        simulate_ensemble("freespace-equal-mass", {"initial.dL": [0.1]})
    assert info.value.key == "configuration"
    with pytest.raises(ScenarioError, match="^configuration"):
        simulate("freespace-equal-mass")


def test_vectorised_screen_agrees_with_the_run_by_run_check():
    """``initial_checker(...).all_pass`` is True exactly when every run passes ``check``:
    in range, at each bound (open and closed), NaN, contact and dL above L0."""
    from coulomb_tether.scenario import initial_checker

    from coulomb_tether import load_scenario

    check = initial_checker(load_scenario("radial-regulation"))
    cases = [
        {"dL": np.array([0.0, 0.5, -1.0]), "psi": np.array([0.0, 0.1, -0.1])},
        {"dL": np.array([0.0, -24.0])},                    # the craft would touch
        {"dL": np.array([0.0, 25.0])},                     # dL = L0: allowed
        {"dL": np.array([0.0, 25.000001])},                # beyond L0
        {"psi": np.array([0.0, np.nan])},
        {"psi": np.array([np.pi / 2, 0.0])},               # at the angle bound
        {"psi": np.array([np.nextafter(np.pi / 2, 4), 0.0])},
        {"theta_rate": np.array([0.0, 1e300])},
    ]
    for arrays in cases:
        def each_passes():
            try:
                for i in range(2):
                    check({k: float(v[i]) for k, v in arrays.items()})
            except ScenarioError:
                return False
            return True

        assert check.all_pass(arrays) == each_passes(), arrays


def test_result_memory_is_reused_only_once_every_view_is_gone():
    import gc

    from coulomb_tether import ensemble

    from coulomb_tether import load_scenario

    ensemble.release_buffers()
    scn = load_scenario("radial-regulation").replace(
        {"simulation.duration": 43200.0, "simulation.samples": 121})
    inputs = {"initial.dL": np.linspace(-1.0, 1.0, 300)}
    first = simulate_ensemble(scn, inputs)
    want = first["dL"].values.copy()
    view = first["dL"].values[5]              # a view outlives its dataset
    del first
    gc.collect()
    assert len(ensemble._results_pool) == 0
    # a second result while the first's memory is still referenced: its own memory
    second = simulate_ensemble(scn, {"initial.dL": np.linspace(1.0, -1.0, 300)})
    assert not np.shares_memory(view, second["dL"].values)
    assert np.array_equal(view, want[5])      # untouched by the second run
    del view
    gc.collect()
    assert len(ensemble._results_pool) == 1   # now free: kept for the next call
    third = simulate_ensemble(scn, inputs)
    assert len(ensemble._results_pool) == 0   # taken, and every element rewritten
    assert np.array_equal(third["dL"].values, want)
    del second, third
    gc.collect()
    ensemble.release_buffers()
    assert len(ensemble._results_pool) == 0


@pytest.mark.slow
def test_one_compilation_per_kind_and_no_stepper_for_series_runs(tmp_path):
    # a single run and an ensemble share the observer's and the stepper's compilations:
    # their signatures differ in the kind alone (a read-only time array or a literal
    # argument had been another type to numba, and another compilation of each); and
    # runs the Taylor series covers, alone or in ensembles, never compile the
    # Runge-Kutta stepper
    import json
    import os
    import subprocess
    import sys

    code = """
import json, numpy as np, coulomb_tether as ct
from coulomb_tether.dynamics import engine, observe
short = {"simulation.duration": 3600.0, "simulation.samples": 11}
two = {"initial.dL": np.array([0.1, 0.2])}
from coulomb_tether.dynamics import taylor
ct.simulate(ct.load_scenario("radial-regulation").replace(short))
# a first radial run compiles the lean series alone
lean_first = [len(f.signatures) for f in (taylor.jet_ltv, taylor._thrust_order,
                                          taylor._reference_series)]
for name in ("radial-regulation", "along-track-regulation"):
    scn = ct.load_scenario(name).replace(short)
    ct.simulate(scn, model="nonlinear")
    ct.simulate_ensemble(scn, two)
series_only = len(engine._step_batch.signatures)
scn = ct.load_scenario("radial-regulation").replace({**short, "simulation.dynamics": "inertial"})
ct.simulate(scn, model="nonlinear")
ct.simulate_ensemble(scn, two)
sigs = {f.__name__: [[str(a) for a in s] for s in f.signatures]
        for f in (observe._observe_series, observe._geometry, engine._step_batch)}
print(json.dumps({"series_only": series_only, "sigs": sigs, "lean_first": lean_first}))
"""
    # an empty cache: a dispatcher lists only what it compiled in this process
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env=env).stdout
    got = json.loads(out.splitlines()[-1])
    assert got["lean_first"] == [0, 0, 0]
    assert got["series_only"] == 0
    # the inertial runs (the pair's): one stepper kind, shared by the run and the ensemble
    assert len(got["sigs"]["_step_batch"]) == 1, got["sigs"]["_step_batch"]
    for name in ("_observe_series", "_geometry"):
        sigs = got["sigs"][name]
        assert len(sigs) == 2, name                  # the charge-only kind and the other
        assert len({tuple(s[1:]) for s in sigs}) == 1, (name, sigs)
        assert len({s[0] for s in sigs}) == len(sigs), (name, sigs)
