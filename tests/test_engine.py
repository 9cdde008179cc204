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
from coulomb_tether.dynamics.layout import Q_REF


@pytest.fixture(scope="module")
def half_day(table41):
    scn = table41.replace({"simulation.duration": 43200.0, "simulation.samples": 201})
    problem = build(scn)
    y_ref, err = propagate_reference(problem)
    return problem, y_ref, err


@pytest.fixture(scope="module")
def three_days(table41):
    # W1 of the benchmarks: Table 4.1, 3 days, 2001 samples (reference: about 5 s)
    problem = build(table41)
    y_ref, _ = propagate_reference(problem)
    return problem, observe_nonlinear(problem, y_ref.astype(float))


def test_reference_is_self_consistent(half_day):
    problem, y_ref, err = half_day
    assert err < 1e-18                     # step error estimate; measured 5.4e-20
    y2, _ = propagate_reference(problem, substeps=2)
    # half the step: measured 2.0e-17 (units of L0)
    assert np.abs((y_ref - y2).astype(float)).max() < 1e-15


def test_engine_meets_accuracy_bar_against_reference(half_day):
    problem, y_ref, _ = half_day
    ref = observe_nonlinear(problem, y_ref.astype(float))
    got = observe_nonlinear(problem, propagate(problem))
    # the W1 accuracy bar (Verner 9(8) at the default tolerance: measured 4.4e-12 m,
    # 1.6e-13 and 4.9e-14 rad; DOP853 gave 2.8e-11 m)
    assert np.abs(got["L"] - ref["L"]).max() <= 2e-11            # m
    assert np.abs(got["L"] - ref["L"]).max() <= 1e-10            # the bar
    for angle in ("psi", "theta"):
        assert np.abs(got[angle] - ref[angle]).max() <= 1e-11    # rad


def test_cowell_form_is_limited_by_double_precision(three_days):
    # README: over W1 at the default tolerance the Encke form is about four orders more
    # accurate than the Cowell form in L and psi (asserted: three; the Cowell error is
    # rounding noise, 2e-8 to 1e-7 m between tolerances), 2.5 in theta. Measured
    # (3 days, Verner 9(8)): L 4.5e-12 m vs 9.0e-8 m (4.30 orders), psi 1.6e-13 vs
    # 2.2e-9 rad (4.15), theta 6.2e-14 vs 3.8e-10 rad (3.79); half a day gives 3.91,
    # 4.05, 3.49 (with DOP853: 3.17, 3.25, 2.80 over 3 days)
    problem, ref = three_days
    rel = observe_nonlinear(problem, propagate(problem))
    ine = observe_nonlinear(problem, propagate(problem, dynamics="inertial"))
    err = {v: (np.abs(rel[v] - ref[v]).max(), np.abs(ine[v] - ref[v]).max())
           for v in ("L", "psi", "theta")}
    assert err["L"][1] < 1e-7            # Cowell: the 7.5e-9 m spacing of doubles at GEO
    assert err["L"][0] <= 1e-10          # Encke: the W1 bar over the whole 3 days
    assert err["L"][1] / err["L"][0] >= 1e3
    assert err["psi"][1] / err["psi"][0] >= 1e3
    assert err["theta"][1] / err["theta"][0] >= 10**2.5


def test_error_decreases_with_tolerance(half_day):
    problem, y_ref, _ = half_day
    ref = observe_nonlinear(problem, y_ref.astype(float))
    errs = [np.abs(observe_nonlinear(problem, propagate(problem, rtol=r, atol=r / 100))["L"]
                   - ref["L"]).max() for r in (1e-8, 1e-10, 1e-12)]
    # each factor 100 in tolerance buys more than a factor 10 (measured 53 and 257:
    # 5.1e-9, 9.7e-11, 3.8e-13 m; 100^(9/10) = 63 for an error estimate of order 8)
    assert errs[0] > 10 * errs[1] > 100 * errs[2]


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
    problem.p[Q_REF] = np.inf                       # a charge product that blows up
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
        # the interpolant's error, well below the step error (measured 8.2e-14)
        assert np.allclose(propagate(sub)[-1], dense[k], rtol=0, atol=5e-12)


@pytest.mark.parametrize("name, code", [("radial", 0), ("along-track", 1), ("orbit-normal", 2)])
def test_compiled_angles_equal_configuration_kinematics(name, code):
    from coulomb_tether.configurations import get_configuration
    from coulomb_tether.dynamics.observe import angles

    config = get_configuration(name)
    rng = np.random.default_rng(code)
    for r in rng.normal(size=(200, 3)):
        _, a1, a2 = config.angles_from_vector(r)
        assert angles(float(code), *r) == pytest.approx((a1, a2), rel=0, abs=2e-15)  # 4.4e-16


def test_heyoka_engine_falls_back_with_clear_message(table41, monkeypatch):
    from coulomb_tether.dynamics import heyoka_peer

    problem = build(table41.replace({"simulation.duration": 20000.0, "simulation.samples": 11}))
    monkeypatch.setattr(heyoka_peer, "available", lambda: False)
    with pytest.warns(RuntimeWarning, match="optional heyoka package"):
        y = propagate(problem, engine="heyoka")
    assert np.array_equal(y, propagate(problem))


def test_heyoka_engine_agrees_when_installed(table41):
    from coulomb_tether.dynamics import heyoka_peer

    if not heyoka_peer.available():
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
        # the same expressions in the same order: bit for bit (measured)
        np.testing.assert_array_equal(np.reshape(body_axes(float(code), a1, a2), (3, 3)),
                                      config.dcm(a1, a2))


def test_editing_a_kernel_source_moves_the_numba_cache(tmp_path):
    """numba notices an edit only to the file of the function it caches, not to the
    callees it inlines (the right-hand side, the tableau): the package keys the cache
    folder by a digest of all its sources, so any edit starts from a clean cache."""
    import os
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    import coulomb_tether

    copy = tmp_path / "src"
    shutil.copytree(Path(coulomb_tether.__file__).parent, copy / "coulomb_tether",
                    ignore=shutil.ignore_patterns("__pycache__"))
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env.update(PYTHONPATH=str(copy), XDG_CACHE_HOME=str(tmp_path / "cache"))

    def folder():
        return subprocess.run(
            [sys.executable, "-c", "import os, coulomb_tether; "
             "print(os.environ['NUMBA_CACHE_DIR'])"],
            env=env, capture_output=True, text=True, check=True).stdout.strip()

    before = folder()
    assert before == folder()                              # stable while nothing changes
    for name in ("tableaus.py", "equations.py"):           # inlined into the kernels
        path = copy / "coulomb_tether" / "dynamics" / name
        path.write_text(path.read_text() + "\n# edited\n")
        after = folder()
        assert after != before and Path(after).parent == Path(before).parent
        before = after
