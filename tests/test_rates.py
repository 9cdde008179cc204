"""Simulated fastest ramps against the certificates, and smooth against ramp transitions.

Independent checks: each bisection verdict is re-derived by direct simulation (the
dataset's own dL and angle, not the study's bookkeeping); peak |dL| of a ramp is read
from its dataset; the certificates come from the closed-form intervals.
"""

import math

import numpy as np
import pytest

from coulomb_tether.errors import ScenarioError
from coulomb_tether.scenario import load_scenario
from coulomb_tether.simulation import simulate
from coulomb_tether.studies import (GROWTH, RateStudy, fastest_rates,
                                            smooth_vs_ramp, transition_peaks)
from coulomb_tether.stability.reconfiguration import KULLA, rosenbrock_interval


@pytest.fixture(scope="module")
def nonlinear_radial():
    # a narrow search around the contraction limit keeps this cheap (nonlinear runs
    # take ~0.02 s each)
    return fastest_rates("radial-expand", model="nonlinear", k_min=0.4, k_cap=6.4,
                         rtol=0.02)


def _response(study, k):
    """Perturbation response from two direct simulations, read from the datasets."""
    nom = simulate(study.ramp(k, 0.0), model=study.model)
    per = simulate(study.ramp(k, study.eps), model=study.model)
    l_ref = nom["L_ref"].values
    d = np.maximum(np.abs(per["dL"].values - nom["dL"].values) / l_ref,
                   np.abs(per["psi"].values - nom["psi"].values)) / study.eps
    return d


def test_simulated_limit_is_at_least_the_rosenbrock_bound(nonlinear_radial):
    lim = nonlinear_radial
    from coulomb_tether.configurations import radial
    g = radial.gains(load_scenario("radial-expand").to_dict()["control"])
    rk = rosenbrock_interval(radial, g)
    assert lim.rosenbrock_k == pytest.approx(rk, rel=1e-12)
    assert lim.kulla == KULLA
    # Rosenbrock is sufficient: no rate inside the interval may fail
    for t in lim.trials:
        if rk[0] < t.k < rk[1]:
            assert t.holds, t
    assert lim.contraction_k is not None and lim.contraction_k <= rk[0]
    assert lim.contraction_ratio == pytest.approx(lim.contraction_k / rk[0], rel=1e-12)
    assert lim.contraction_ratio >= 1.0
    # every expansion up to the cap held, so its ratio is the cap's lower bound
    assert lim.expansion_k is None and lim.expansion_ratio_bound
    assert lim.expansion_ratio == pytest.approx(lim.k_cap / rk[1], rel=1e-12)


def test_bracket_is_tight_and_straddles_the_limit(nonlinear_radial):
    lim = nonlinear_radial
    lo, hi = lim.contraction_bracket
    assert hi / lo - 1.0 <= lim.rtol
    assert lim.contraction_k == -lo
    verdict = {t.k: t.holds for t in lim.trials}
    assert verdict[-lo] and not verdict[-hi]


def test_inside_converges_and_outside_does_not_by_direct_simulation(nonlinear_radial):
    lim = nonlinear_radial
    lo, hi = lim.contraction_bracket
    study = RateStudy("radial-expand", model="nonlinear")
    inside = _response(study, -lo * 0.97)
    outside = _response(study, -hi * 1.03)
    assert inside.max() <= GROWTH and inside[-1] < 1.0
    assert not (outside.max() <= GROWTH and outside[-1] < 1.0)


def test_linear_ramp_family_holds_well_beyond_the_hurwitz_bound():
    # a 10 m ramp spends ~1/|k| rad near its peak: the linear response stays bounded
    # even where the frozen system is unstable (k < -0.634)
    study = RateStudy("radial-expand", model="linear")
    d = _response(study, -2.0)
    assert 1.0 < d.max() <= GROWTH and d[-1] < 1.0
    # the ramp itself: L'_ref constant at the peak rate, reaching L1 = 15 m at its end
    ds = simulate(study.ramp(-2.0), model="linear")
    rate = ds["L_ref_rate"].values / study.omega
    moving = rate != 0.0
    assert np.allclose(rate[moving], -2.0 * 15.0, rtol=1e-12)
    assert ds["L_ref"].values[-1] == pytest.approx(15.0, rel=1e-12)


def test_k_range_of_a_ramp(nonlinear_radial):
    lo, hi = nonlinear_radial.k_range(-1.5)
    assert (lo, hi) == pytest.approx((-1.5, -1.5 * 15.0 / 25.0), rel=1e-12)
    assert nonlinear_radial.k_range(0.5) == pytest.approx((0.5 * 25 / 35, 0.5), rel=1e-12)


def test_to_dict_round_numbers(nonlinear_radial):
    d = nonlinear_radial.to_dict()
    assert d["contraction_k"] == nonlinear_radial.contraction_k
    assert d["rosenbrock_k"] == list(nonlinear_radial.rosenbrock_k)
    assert len(d["trials"]) == len(nonlinear_radial.trials)


def test_bad_input_names_the_field():
    with pytest.raises(ScenarioError, match="model"):
        fastest_rates("radial-expand", model="exact")
    with pytest.raises(ScenarioError, match="change"):
        RateStudy("radial-expand", change=30.0)
    with pytest.raises(ScenarioError, match="k_cap"):
        fastest_rates("radial-expand", k_min=1.0, k_cap=0.5)
    with pytest.raises(ScenarioError, match="reference.kind"):
        smooth_vs_ramp("radial-expand")
    with pytest.raises(ScenarioError, match="sigmas"):
        smooth_vs_ramp("radial-expand-smooth", sigmas=[1e5])


@pytest.fixture(scope="module")
def smooth():
    return smooth_vs_ramp("radial-expand-smooth", sigmas=(4.0, 15.0, 100.0))


def test_ramp_peaks_match_the_dataset(smooth):
    scn = load_scenario("radial-expand-smooth")
    ramp = scn.replace({"reference.kind": "ramp", "simulation.samples": 129601},
                       remove=["reference.sigma"])
    ds = simulate(ramp, model="nonlinear")
    t, dL = ds["time"].values, np.abs(ds["dL"].values)
    mid = 0.5 * scn.reference.duration
    assert smooth.ramp_peaks[0] == pytest.approx(dL[t < mid].max(), rel=1e-12)
    assert smooth.ramp_peaks[1] == pytest.approx(dL[t >= mid].max(), rel=1e-12)
    assert transition_peaks(ds, 0.0, scn.reference.duration) == smooth.ramp_peaks


def test_smooth_profile_at_the_dissertation_sigma(smooth):
    assert smooth.sigma == (15.0, 25.0)
    # the dissertation's widths are twice sigma_min (6.1905 s, 10.70 s quoted)
    assert smooth.sigma_min == pytest.approx((6.19, 10.70), rel=0.01)
    # the smooth transitions do lower the peaks (by a fifth, not to zero)
    for i in (0, 1):
        assert 0.0 < smooth.smooth_peaks[i] < smooth.ramp_peaks[i]
    assert smooth.ramp_saturated == 0.0


def test_charge_limit_matches_sigma_min(smooth):
    # below both sigma_min the reference charge alone exceeds q_max (Eq. 8.10 is
    # necessary); far above them the charge stays inside
    sat = dict(zip(smooth.sigmas, smooth.scan_saturated))
    assert sat[4.0] > 0.0 and sat[100.0] == 0.0
    # the best width is the least peak among the unsaturated ones
    ok = [(p, s) for p, s, t in zip(smooth.scan_peaks, smooth.sigmas,
                                    smooth.scan_saturated) if t == 0.0]
    for i in (0, 1):
        assert smooth.best_peaks[i] == min(p[i] for p, _ in ok)
        assert sat[smooth.best_sigma[i]] == 0.0
        assert math.isfinite(smooth.best_peaks[i])
