"""The propagation engine against an independent extended-precision reference."""

import numpy as np
import pytest

from coulomb_tether.dynamics import engine
from coulomb_tether.dynamics.equations import MODELS
from coulomb_tether.dynamics.problem import build
from coulomb_tether.dynamics.propagate import propagate
from coulomb_tether.dynamics.reference import propagate_reference
from coulomb_tether.errors import IntegrationError
from coulomb_tether.simulation import observe_nonlinear


@pytest.fixture(scope="module")
def half_day(table41):
    scn = table41.replace({"simulation.duration": 43200.0, "simulation.samples": 201})
    problem = build(scn)
    y_ref, err = propagate_reference(problem)
    return problem, y_ref, err


def test_reference_is_self_consistent(half_day):
    problem, y_ref, err = half_day
    assert err < 1e-17
    y2, _ = propagate_reference(problem, substeps=2)
    assert np.abs((y_ref - y2).astype(float)).max() < 1e-14


def test_engine_meets_accuracy_bar_against_reference(half_day):
    problem, y_ref, _ = half_day
    ref = observe_nonlinear(problem, y_ref.astype(float))
    got = observe_nonlinear(problem, propagate(problem))
    assert np.abs(got["L"] - ref["L"]).max() <= 1e-10            # m (issue 3, W1 bar)
    for angle in ("psi", "theta"):
        assert np.abs(got[angle] - ref[angle]).max() <= 1e-11    # rad


def test_cowell_form_is_limited_by_double_precision(half_day):
    problem, y_ref, _ = half_day
    ref = observe_nonlinear(problem, y_ref.astype(float))
    rel = observe_nonlinear(problem, propagate(problem))
    ine = observe_nonlinear(problem, propagate(problem, dynamics="inertial"))
    err_rel = np.abs(rel["L"] - ref["L"]).max()
    err_ine = np.abs(ine["L"] - ref["L"]).max()
    # both agree to the inertial form's precision; the Encke form is far more accurate
    assert err_ine < 1e-6 and err_rel < err_ine / 30


def test_error_decreases_with_tolerance(half_day):
    problem, y_ref, _ = half_day
    ref = observe_nonlinear(problem, y_ref.astype(float))
    errs = [np.abs(observe_nonlinear(problem, propagate(problem, rtol=r, atol=r / 100))["L"]
                   - ref["L"]).max() for r in (1e-8, 1e-10, 1e-12)]
    assert errs[0] > errs[1] > errs[2]


def test_engine_reports_step_budget(table41):
    problem = build(table41)
    out = np.empty((problem.tau.size, 12))
    status, t_stop, steps = engine.integrate(MODELS["relative"], problem.y0, problem.p,
                                             problem.tau, problem.rtol, problem.atol,
                                             0.0, 5, out)
    assert status == 4 and steps == 5 and 0 < t_stop < problem.tau[-1]
    assert engine.STATUS[status] == "too many steps"


def test_non_finite_state_is_reported(table41):
    from coulomb_tether.errors import NonFiniteStateError

    problem = build(table41)
    problem.p[3] = np.inf                       # a charge product that blows up
    with pytest.raises((NonFiniteStateError, IntegrationError)) as info:
        propagate(problem)
    assert "t =" in str(info.value)


def test_dense_output_matches_stepping_to_samples(table41):
    # sampling through the dense interpolant equals integrating to each sample
    problem = build(table41.replace({"simulation.duration": 20000.0, "simulation.samples": 9}))
    dense = propagate(problem)
    for k in (3, 8):
        from dataclasses import replace

        sub = replace(problem, tau=np.array([0.0, problem.tau[k]]))
        assert np.allclose(propagate(sub)[-1], dense[k], rtol=0, atol=1e-11)


@pytest.mark.parametrize("name, code", [("radial", 0), ("along-track", 1), ("orbit-normal", 2)])
def test_compiled_angles_equal_configuration_kinematics(name, code):
    from coulomb_tether.configurations import get_configuration
    from coulomb_tether.dynamics.observe import angles

    config = get_configuration(name)
    rng = np.random.default_rng(code)
    for r in rng.normal(size=(200, 3)):
        _, a1, a2 = config.angles_from_vector(r)
        assert angles(float(code), *r) == pytest.approx((a1, a2), abs=1e-15)


def test_heyoka_engine_falls_back_with_clear_message(table41, monkeypatch):
    from coulomb_tether.dynamics import taylor

    problem = build(table41.replace({"simulation.duration": 20000.0, "simulation.samples": 11}))
    monkeypatch.setattr(taylor, "available", lambda: False)
    with pytest.warns(RuntimeWarning, match="optional heyoka package"):
        y = propagate(problem, engine="heyoka")
    assert np.array_equal(y, propagate(problem))


def test_heyoka_engine_agrees_when_installed(table41):
    from coulomb_tether.dynamics import taylor

    if not taylor.available():
        pytest.skip("heyoka is an optional extra (pip install -e '.[bench]')")
    problem = build(table41.replace({"simulation.duration": 43200.0, "simulation.samples": 51}))
    assert np.abs(propagate(problem, engine="heyoka") - propagate(problem)).max() < 1e-11


@pytest.mark.parametrize("name, code", [("radial", 0), ("along-track", 1), ("orbit-normal", 2)])
def test_compiled_body_axes_equal_configuration_dcm(name, code):
    from coulomb_tether.configurations import get_configuration
    from coulomb_tether.dynamics.observe import body_axes

    config = get_configuration(name)
    rng = np.random.default_rng(10 + code)
    for a1, a2 in rng.uniform(-1.5, 1.5, size=(50, 2)):
        assert np.allclose(np.reshape(body_axes(float(code), a1, a2), (3, 3)),
                           config.dcm(a1, a2), atol=1e-15)
