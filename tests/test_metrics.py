"""The kernel's metric reduction (``reduce="metrics"``) against the metrics' definitions
applied in NumPy to the same runs' time histories (``reduce="none"``)."""

import math

import numpy as np
import pytest

import coulomb_tether as ct
from coulomb_tether.ensemble import ensemble_metrics
from coulomb_tether.metrics import RUN_METRICS, out_of_plane_angle
from _sweep_checks import metrics_from_histories


def _short(name, **changes):
    return ct.load_scenario(name).replace({"simulation.duration": 86400.0 * 1.5,
                                           "simulation.samples": 301, **changes})


def _initial(scenario, n, seed, rate=0.0):
    """Random dL and angles (every angle of the configuration's [initial] table)."""
    rng = np.random.default_rng(seed)
    out = {"initial.dL": rng.uniform(-1.0, 1.0, n)}
    for key in scenario.to_dict()["initial"]:
        if key in ("psi", "theta", "phi"):
            out[f"initial.{key}"] = rng.uniform(-0.1, 0.1, n)
    if rate:
        out["initial.dL_rate"] = np.where(np.arange(n) % 3 == 0, rate, 0.0)
    return out


def _check(scenario, initial, settle_dL):
    none = ct.simulate_ensemble(scenario, initial, reduce="none")
    got = ct.simulate_ensemble(scenario, initial, reduce="metrics", settle_dL=settle_dL)
    angle = out_of_plane_angle(scenario.configuration)
    want = metrics_from_histories(none.time.values, none.dL.values, none.q1.values,
                                  none.saturated.values,
                                  None if angle is None else none[angle].values,
                                  none.status.values, none.t_stop.values,
                                  none.attrs["omega"], settle_dL)
    for name in RUN_METRICS:
        a, b = got[name].values, want[name]
        if name == "saturated_time":            # a sum, taken in another order
            np.testing.assert_allclose(a, b, rtol=1e-13, atol=0, err_msg=name)
        else:
            assert np.array_equal(a, b, equal_nan=True), name
    return got


@pytest.mark.parametrize("name", ["radial-regulation", "along-track-regulation",
                                  "orbit-normal-regulation"])
def test_metrics_are_their_definitions_on_the_histories(name):
    got = _check(_short(name), _initial(_short(name), 12, 3), 0.01)
    assert got["max_abs_dL"].attrs["units"] == "m"
    assert got.attrs["settle_dL"] == 0.01
    # every definition has something to decide here: some runs settle, some not
    settle = got["settling_time"].values
    assert np.isfinite(settle).any() and (settle > 0).all()
    if name == "orbit-normal-regulation":        # no decoupled angle
        assert np.isnan(got["final_out_of_plane"].values).all()
    else:
        assert (got["final_out_of_plane"].values > 0).all()


def test_saturated_and_failed_runs():
    # a charge limit well below what a 1 m error asks for, and collisions
    scenario = _short("radial-regulation", **{"control.q_max": 3e-7})
    got = _check(scenario, _initial(scenario, 9, 5, rate=-1.0), 0.01)
    status = got["status"].values
    assert (status == 1).any() and (status == 0).any()
    failed = status != 0
    assert np.isinf(got["settling_time"].values[failed]).all()
    assert np.isnan(got["final_dL"].values[failed]).all()
    assert np.isnan(got["final_out_of_plane"].values[failed]).all()
    assert (got["saturated_time"].values > 0).any()


def test_inertial_dynamics_and_a_threshold_no_run_reaches():
    scenario = _short("radial-regulation", **{"simulation.dynamics": "inertial"})
    got = _check(scenario, _initial(scenario, 6, 11), 10.0)
    assert (got["settling_time"].values == 0.0).all()


def test_threads_and_the_plain_arrays_give_the_same_bits():
    scenario = _short("radial-regulation")
    initial = _initial(scenario, 20, 8)
    one = ct.simulate_ensemble(scenario, initial, reduce="metrics", threads=1)
    two = ct.simulate_ensemble(scenario, initial, reduce="metrics", threads=2)
    plain = ensemble_metrics(scenario, initial, threads=2)
    for name in RUN_METRICS:
        assert one[name].values.tobytes() == two[name].values.tobytes(), name
        assert np.array_equal(plain[name], one[name].values, equal_nan=True), name


def test_bad_threshold_is_refused():
    with pytest.raises(ct.ScenarioError, match="settle_dL"):
        ct.simulate_ensemble("radial-regulation", {"initial.dL": [0.1]},
                             reduce="metrics", settle_dL=-1.0)
    with pytest.raises(ct.ScenarioError, match="settle_dL"):
        ct.simulate_ensemble("radial-regulation", {"initial.dL": [0.1]},
                             reduce="metrics", settle_dL=math.nan)
