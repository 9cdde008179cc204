"""Reference-length profiles (Sec. 6.4, 8.2-8.3, 9.4): closed forms and their input.

Each kind's L_ref is checked against the numerical integral (scipy quad) of its own
rate, its L''_ref against the numerical derivative of the rate, its end points
against L0 and L1; sigma_min (Eq. 8.10) against the two values quoted in Sec. 8.4;
and each bad [reference] input is rejected with its key, through the API and the CLI.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from coulomb_tether import load_scenario
from coulomb_tether.errors import ScenarioError
from coulomb_tether.profiles import Profile, sigma_min
from coulomb_tether.scenario import dumps

DAY = 86400.0
#: the manoeuvres of chapters 6, 8 and 9 (25 -> 35 m in 1.8 days), one contracting
#: and starting late, and the chapter 8 smooth one with a late start
PROFILES = {
    "constant": Profile("constant", 25.0, 25.0),
    "ramp": Profile("ramp", 25.0, 35.0, 0.0, 1.8 * DAY),
    "ramp-late-contract": Profile("ramp", 25.0, 15.0, 3600.0, 1.8 * DAY),
    "smooth": Profile("smooth", 25.0, 35.0, 0.0, 1.8 * DAY, (15.0, 25.0)),
    "smooth-late-contract": Profile("smooth", 25.0, 15.0, 7200.0, 1.0 * DAY, (40.0, 10.0)),
}


def _pieces(prof, t):
    """Where the integrand changes character on [0, t]: corners, transition centres and
    the edges (16 sigma) of the transitions, so that quad sees each one."""
    t0, t1 = prof.times
    s0, s1 = prof.sigma
    cand = (t0, t1, t0 - 16 * s0, t0 + 16 * s0, t1 - 16 * s1, t1 + 16 * s1)
    pts = [0.0] + [p for p in cand if 0.0 < p < t] + [t]
    return sorted(set(pts))


@pytest.mark.parametrize("name", list(PROFILES))
def test_length_is_the_integral_of_the_rate(name):
    """L_ref(t) = L0 + int_0^t L'_ref (quad, split at corners and transition centres),
    at times before, inside and after the manoeuvre."""
    prof = PROFILES[name]
    rate = lambda s: float(prof.evaluate(s)[1])          # noqa: E731
    for t in (100.0, 500.0, 0.3 * DAY, 1.0 * DAY, prof.start + prof.duration - 300.0,
              2.5 * DAY):
        pts = _pieces(prof, t)
        integral = sum(quad(rate, a, b, epsabs=1e-15, epsrel=1e-13, limit=500)[0]
                       for a, b in zip(pts[:-1], pts[1:]))
        L = float(prof.evaluate(t)[0])
        # measured <= 1.8e-15 m
        assert L == pytest.approx(prof.L0 + integral, rel=0, abs=5e-14), t


@pytest.mark.parametrize("name", ["smooth", "smooth-late-contract"])
def test_acceleration_is_the_derivative_of_the_rate(name):
    """L''_ref equals the central difference of L'_ref across both transitions."""
    prof = PROFILES[name]
    h = 1e-3 * min(prof.sigma)
    for tc, s in zip(prof.times, prof.sigma):
        t = tc + s * np.linspace(-8.0, 8.0, 33)
        _, up, _ = prof.evaluate(t + h)
        _, down, _ = prof.evaluate(t - h)
        acc = prof.evaluate(t)[2]
        peak = abs(prof.rate) / (2.0 * s)                 # Eq. 8.5
        # O(h^2) truncation: (h/sigma)^2 / 3 of the peak = 3.3e-7 (measured 3.3e-7)
        np.testing.assert_allclose(acc, (up - down) / (2.0 * h), rtol=0, atol=1e-6 * peak)
        assert np.max(np.abs(acc)) == pytest.approx(peak, rel=1e-12)


@pytest.mark.parametrize("name", ["ramp", "ramp-late-contract"])
def test_ramp_rate_and_corners(name):
    """The ramp holds (L1 - L0)/duration strictly between its corners, 0 outside, and
    has no finite L''_ref."""
    prof = PROFILES[name]
    end = prof.start + prof.duration
    K = (prof.L1 - prof.L0) / prof.duration
    assert prof.rate == K
    t = np.array([prof.start + 1.0, 0.5 * (prof.start + end), end - 1.0])
    L, Ld, Ldd = prof.evaluate(t)
    np.testing.assert_array_equal(Ld, K)
    np.testing.assert_array_equal(Ldd, 0.0)
    L, Ld, _ = prof.evaluate(np.array([end + 1.0, 3.0 * DAY]))
    np.testing.assert_array_equal(Ld, 0.0)


@pytest.mark.parametrize("name", list(PROFILES))
def test_end_points(name):
    """L_ref(0) = L0 exactly; L_ref(start + duration) = L1 to 1e-12 relative, and the
    rate is back to 0 there (smooth: to e^-32)."""
    prof = PROFILES[name]
    L, Ld, _ = prof.evaluate(np.array([0.0, prof.start + prof.duration, 10.0 * DAY]))
    assert L[0] == prof.L0
    assert L[1] == pytest.approx(prof.L1, rel=1e-12)
    assert L[2] == pytest.approx(prof.L1, rel=1e-14)
    assert abs(Ld[1]) <= 1e-13 * max(abs(prof.rate), 1e-300)


def test_smooth_plateau_rate_from_the_exact_span():
    """The smooth plateau rate: (L1 - L0) over the integral of F_s - F_e, which by the
    odd symmetry of F - H is the centre spacing less the e^-32 tails."""
    prof = PROFILES["smooth"]
    (ts, te), (ss, se) = prof.times, prof.sigma
    assert (ts, te) == (16 * ss, 1.8 * DAY - 16 * se)
    span = (te - ts - 0.5 * ss * math.log1p(math.exp(-2 * ts / ss))
            + 0.5 * se * math.log1p(math.exp(-2 * te / se)))
    assert prof.rate == pytest.approx((prof.L1 - prof.L0) / span, rel=1e-14)


def test_sigma_min_of_section_8_4():
    """Eq. 8.10 with Q = +q_max^2, q_max = 5 uC, K_L = 10 m / 1.8 days, 150 kg each:
    sigma_1min = 6.1905 s at 25 m and sigma_2min = 10.70 s at 35 m (Sec. 8.4)."""
    K = 10.0 / (1.8 * DAY)
    args = dict(m1=150.0, m2=150.0, omega=7.2915e-5, q_max=5e-6, k_c=8.99e9)
    # quoted to their last digit (6.19058 is given as 6.1905: truncated)
    assert sigma_min(K, 25.0, **args) == pytest.approx(6.1905, abs=1e-4)
    assert sigma_min(K, 35.0, **args) == pytest.approx(10.70, abs=5e-3)
    # the rate's sign does not matter (a contraction needs the same width)
    assert sigma_min(-K, 25.0, **args) == sigma_min(K, 25.0, **args)


#: bad [reference] input: (built-in scenario, changes, keys removed, key named)
BAD = {
    "L1-negative": ("radial-expand", {"reference.L1": -1.0}, (), "reference.L1"),
    "L1-zero": ("radial-expand", {"reference.L1": 0.0}, (), "reference.L1"),
    "L1-touching": ("radial-expand", {"reference.L1": 1.0}, (), "reference.L1"),
    "duration-zero": ("radial-expand", {"reference.duration": 0.0}, (),
                      "reference.duration"),
    "duration-negative": ("radial-expand", {"reference.duration": -5.0}, (),
                          "reference.duration"),
    "sigma-zero": ("radial-expand-smooth", {"reference.sigma": [0.0, 25.0]}, (),
                   "reference.sigma[0]"),
    "sigma-negative": ("radial-expand-smooth", {"reference.sigma": [15.0, -1.0]}, (),
                       "reference.sigma[1]"),
    "smooth-without-sigma": ("radial-expand-smooth", {}, ("reference.sigma",),
                             "reference.sigma"),
    "ramp-with-sigma": ("radial-expand", {"reference.sigma": [15.0, 25.0]}, (),
                        "reference.sigma"),
    "transitions-too-long": ("radial-expand-smooth", {"reference.duration": 1279.0}, (),
                             "reference.duration"),
    "exact-reference-charge": ("radial-expand-smooth",
                               {"control.reference_charge": "exact"}, (),
                               "control.reference_charge"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_profile_rejected_through_the_api(case):
    name, changes, remove, key = BAD[case]
    with pytest.raises(ScenarioError) as err:
        load_scenario(name).replace(changes, remove=remove)
    assert err.value.key == key
    assert "\n" not in str(err.value) and key in str(err.value)


def _bad_toml(case):
    name, changes, remove, _ = BAD[case]
    data = load_scenario(name).to_dict()
    for dotted, value in changes.items():
        table, k = dotted.split(".")
        data[table][k] = value
    for dotted in remove:
        table, k = dotted.split(".")
        del data[table][k]
    return dumps(data)


@pytest.mark.parametrize("case", list(BAD))
def test_bad_profile_rejected_through_the_cli(case, run_cli, tmp_path):
    path = tmp_path / f"{case}.toml"
    path.write_text(_bad_toml(case))
    code, out, err = run_cli("show", str(path))
    key = BAD[case][3]
    assert code == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and key in lines[0], err


def test_the_smallest_transitions_that_fit_are_accepted():
    """duration = 32 (sigma_s + sigma_e) exactly is allowed (the check's boundary)."""
    s = load_scenario("radial-expand-smooth").replace({"reference.duration": 1280.0})
    assert s.reference.duration == 1280.0
