"""Chapter 7: the closed-form out-of-plane angle, its map through a whole profile, the
initial-angle bound (Eq. 7.41-7.42), and its limits against the nonlinear model."""

import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from coulomb_tether import outofplane as O
from coulomb_tether import outofplane_studies as S
from coulomb_tether.errors import ScenarioError
from coulomb_tether.profiles import Profile
from coulomb_tether.scenario import load_scenario

OMEGA = 7.2915e-5
W = 2 * OMEGA
RATE = -10.0 / 155520.0      # 25 -> 15 m in 1.8 days (Eq. 7.42)


def integrate_eq_7_1(L, Ld, w, x0, xd0, t):
    """Eq. 7.1 by SciPy's DOP853 with L(t), L'(t) given as plain functions."""
    sol = solve_ivp(lambda s, y: [y[1], -2 * Ld(s) / L(s) * y[1] - w * w * y[0]],
                    (t[0], t[-1]), [x0, xd0], method="DOP853", rtol=1e-13, atol=1e-16,
                    t_eval=t)
    return sol.y


@pytest.mark.parametrize("L0, rate, w, x0, xd0", [
    (25.0, RATE, W, 0.1, 0.0),                 # the dissertation's contraction
    (25.0, -RATE, W, 0.1, 0.0),                # expansion 25 -> 35 m
    (25.0, RATE, OMEGA, 0.05, 2e-6),           # the along-track phi, with a rate
    (40.0, -3e-4, W, -0.2, -1e-5),             # fast, large separation
])
def test_closed_form_matches_numerical_integration(L0, rate, w, x0, xd0):
    sol = O.ConstantRate(L0, rate, w, x0, xd0)
    t = np.linspace(0.0, min(155520.0, 0.6 * L0 / abs(rate)), 701)
    x, xd = integrate_eq_7_1(lambda s: L0 + rate * s, lambda s: rate, w, x0, xd0, t)
    assert np.abs(sol.angle(t) - x).max() < 1e-10
    assert np.abs(sol.angle_rate(t) - xd).max() < 1e-10 * w
    # the envelope (Eq. 7.37-7.38) bounds |x| and is reached
    env = sol.envelope(t)
    assert np.all(np.abs(x) <= env * (1 + 1e-9))
    assert np.abs(x / env).max() > 0.999


def test_eq_7_23_with_the_constants_of_eq_7_32_7_33_and_the_single_cosine():
    """The published forms, evaluated literally, equal the evaluation used; Eq. 7.36's
    principal tan^-1(A/B) flips the sign when B < 0 (atan2 does not)."""
    t = np.linspace(0.0, 155520.0, 301)
    seen_negative_B = False
    for L0 in (25.0, 25.3, 26.0, 27.1):
        sol = O.ConstantRate(L0, RATE, W, 0.1, 1e-6)
        arg = sol.phase0 + W * t
        L = L0 + RATE * t
        literal = (sol.A * np.sin(arg) + sol.B * np.cos(arg)) / L          # Eq. 7.23
        assert np.abs(literal - sol.angle(t)).max() < 1e-14 * 200
        assert math.hypot(sol.A, sol.B) == pytest.approx(sol.amplitude, rel=1e-14)
        cosine = sol.amplitude * np.cos(arg - sol.phase) / L               # Eq. 7.36
        assert np.abs(cosine - sol.angle(t)).max() < 1e-12
        if sol.B < 0:
            seen_negative_B = True
            printed = sol.amplitude * np.cos(arg - math.atan(sol.A / sol.B)) / L
            assert np.allclose(printed, -sol.angle(t), rtol=0, atol=1e-12)
    assert seen_negative_B


def test_substitution_u_equals_L_x_removes_the_damping():
    """u = L x turns x'' + 2 (L'/L) x' + w^2 x = 0 into u'' + (w^2 - L''/L) u = 0."""
    import sympy as sp

    t, w = sp.symbols("t w", positive=True)
    L, x = sp.Function("L")(t), sp.Function("x")(t)
    u = L * x
    lhs = sp.diff(u, t, 2) + (w**2 - sp.diff(L, t, 2) / L) * u
    assert sp.simplify(lhs - L * (sp.diff(x, t, 2) + 2 * sp.diff(L, t) / L * sp.diff(x, t)
                                  + w**2 * x)) == 0


def test_bound_reproduces_eq_7_42():
    b = O.bound(load_scenario("radial-contract"), 0.1)
    assert b.angle == "theta" and b.closed_form
    assert b.w == pytest.approx(W, rel=1e-15)
    # Eq. 7.41 by hand: 0.1 (L0 + L' t_max) / sqrt((L'/2 Omega)^2 + L0^2)
    by_hand = 0.1 * (25.0 + RATE * 155520.0) / math.sqrt((RATE / W) ** 2 + 25.0**2)
    assert b.theta0_max == pytest.approx(by_hand, rel=1e-13)
    assert abs(b.theta0_max - 0.06) <= 0.005          # "0.06 rad", Eq. 7.42
    assert b.amplitude_ratio * b.theta0_max == pytest.approx(0.1, rel=1e-14)


def _phases_brute_force(profile, w, n=720):
    """Largest after/before amplitude over starting phases, by SciPy on Eq. 7.1."""
    t = [profile.start, profile.start + profile.duration]
    best = 0.0
    for ph in np.linspace(0, np.pi, n, endpoint=False):
        x0, xd0 = math.cos(ph), -w * math.sin(ph)
        # integrate piecewise between the profile's breaks (no code shared with O)
        cuts = sorted({t[0], t[1], *profile.breaks()})
        y = np.array([x0, xd0])
        for a, b in zip(cuts[:-1], cuts[1:]):
            if b <= a:
                continue
            y = integrate_eq_7_1(lambda s: float(profile.evaluate(s)[0]),
                                 lambda s: float(profile.evaluate(s)[1]), w, *y,
                                 np.array([a, b]))[:, -1]
        best = max(best, math.hypot(y[0], y[1] / w))
    return best


def test_worst_phase_is_the_largest_singular_value_for_a_ramp():
    p = Profile("ramp", 25.0, 15.0, 0.0, 155520.0)
    b = O.bound_for(p, W, 0.1)
    brute = _phases_brute_force(p, W, n=360)
    assert brute <= b.worst_case_ratio * (1 + 1e-9)
    assert brute == pytest.approx(b.worst_case_ratio, rel=1e-4)
    # the corners make the worst phase worse than Eq. 7.39's peak start
    assert b.worst_case_ratio > b.amplitude_ratio * 1.01


def test_transition_through_a_smooth_profile_matches_the_linear_simulation():
    """The exact linear map (SciPy through the tanh transitions) against the package's
    LTV linear model integrated by the compiled engine."""
    sc = load_scenario("radial-contract").replace({
        "reference.kind": "smooth", "reference.sigma": [2400.0, 2400.0],
        "reference.feedforward": True, "initial.theta": 0.07, "initial.theta_rate": 3e-6})
    lin = S.simulated_amplitude(sc, model="linear")
    pred = O.predicted_amplitude(sc)
    assert lin <= pred * (1 + 1e-7)                 # a sampled peak never exceeds it
    assert lin == pytest.approx(pred, rel=2e-5)     # a sample a minute: 1 - cos(w 30 s)


def test_ramp_starting_late_keeps_the_pre_manoeuvre_phase():
    """A ramp that starts at t = 5000 s: the map is harmonic, then the closed form."""
    p = Profile("ramp", 25.0, 15.0, 5000.0, 150000.0)
    M = O.transition(p, W, t_from=0.0, t_to=155000.0)
    t = np.array([0.0, 5000.0, 155000.0])
    y = np.array([0.1, 0.0])
    for a, b in zip(t[:-1], t[1:]):
        y = integrate_eq_7_1(lambda s: float(p.evaluate(s)[0]),
                             lambda s: float(p.evaluate(s)[1]), W, *y, np.array([a, b]))[:, -1]
    assert np.allclose(M @ [0.1, 0.0], y, rtol=0, atol=[1e-11, 1e-11 * W])


@pytest.mark.parametrize("kind", ["ramp", "smooth"])
def test_expansion_always_shrinks_the_amplitude(kind):
    rng = np.random.default_rng(13)
    for _ in range(6):
        L0 = rng.uniform(10, 40)
        L1 = L0 * rng.uniform(1.05, 2.5)
        dur = rng.uniform(0.3, 3.0) * 86400
        sig = (rng.uniform(10, dur / 40),) * 2 if kind == "smooth" else (0.0, 0.0)
        b = O.bound_for(Profile(kind, L0, L1, 0.0, dur, sig), W, 0.1)
        assert b.worst_case_ratio < 1.0
        assert b.amplitude_ratio < 1.0


def test_nonlinear_agrees_to_second_order():
    """Halving every first-order quantity (initial errors and the length change) shrinks
    nonlinear - closed form about 4x over the manoeuvre."""
    from coulomb_tether import simulate

    base = load_scenario("radial-contract")
    diffs = []
    for e in (1.0, 0.5, 0.25):
        sc = base.replace({"initial.dL": 0.5 * e, "initial.psi": 0.1 * e,
                           "initial.theta": 0.1 * e, "reference.L1": 25.0 - 10.0 * e})
        ds = simulate(sc, model="nonlinear")
        t = ds["time"].values
        inside = t <= 155520.0
        sol = O.ConstantRate(25.0, -10.0 * e / 155520.0, W, 0.1 * e, 0.0)
        diffs.append(np.abs(ds["theta"].values[inside] - sol.angle(t[inside])).max())
    ratios = diffs[0] / diffs[1], diffs[1] / diffs[2]
    assert all(3.5 < r < 5.0 for r in ratios), ratios


def test_along_track_without_k2_is_the_omega_oscillator():
    sc = load_scenario("along-track-contract").replace({"control.K2": 0.0})
    b = O.bound(sc, 0.1)
    assert b.angle == "phi" and b.w == pytest.approx(OMEGA, rel=1e-15)
    by_hand = 0.1 * 15.0 / math.sqrt((RATE / OMEGA) ** 2 + 25.0**2)
    assert b.theta0_max == pytest.approx(by_hand, rel=1e-13)


@pytest.mark.parametrize("name, changes, final, key", [
    ("radial-contract", {}, 0.0, "final_amplitude"),
    ("radial-contract", {}, -0.1, "final_amplitude"),
    ("radial-contract", {}, math.nan, "final_amplitude"),
    ("radial-regulation", {}, 0.1, "reference.kind"),
    ("radial-contract", {"reference.L1": 25.0}, 0.1, "reference.L1"),
    ("orbit-normal-contract", {}, 0.1, "configuration"),
    ("along-track-contract", {}, 0.1, "control.K2"),
    ("freespace-equal-mass", {}, 0.1, "configuration"),
])
def test_bad_input_names_the_key(name, changes, final, key):
    sc = load_scenario(name)
    sc = sc.replace(changes) if changes else sc
    with pytest.raises(ScenarioError) as err:
        O.bound(sc, final)
    assert err.value.key == key


def run_cli(*args):
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-m", "coulomb_tether.cli", "bound", *args],
                          capture_output=True, text=True)


def test_cli_json_equals_the_api():
    r = run_cli("radial-contract", "--final-amplitude", "0.1", "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout) == O.bound(load_scenario("radial-contract"), 0.1).to_dict()


@pytest.mark.parametrize("args, key", [
    (["radial-contract", "--final-amplitude", "0"], "--final-amplitude"),
    (["radial-contract", "--final-amplitude", "inf"], "--final-amplitude"),
    (["radial-regulation", "--final-amplitude", "0.1"], "reference.kind"),
    (["radial-contract", "--final-amplitude", "0.1", "--set", "reference.L1=25.0"],
     "reference.L1"),
    (["orbit-normal-contract", "--final-amplitude", "0.1"], "configuration"),
])
def test_cli_bad_input_is_one_line(args, key):
    r = run_cli(*args)
    assert r.returncode == 2 and r.stdout == ""
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"ctether: error: {key}")


def test_departure_from_the_linear_bound():
    """docs/outofplane.md: the ramp's small-angle excess and its 10 % departure angle,
    and the slow smooth profile that removes the excess."""
    base = load_scenario("radial-contract")
    ramp = S.departure(base, theta0=[0.005, 0.1, 0.15, 0.2, 0.3])
    assert 0.035 < ramp.error[0] < 0.06              # +4.6 % measured
    assert ramp.error[-1] < -0.1                      # the cubic stiffening
    assert 0.15 < ramp.at < 0.21                      # 0.181 rad on the report's scan
    slow = base.replace({"reference.kind": "smooth", "reference.sigma": [2400.0, 2400.0],
                         "reference.feedforward": True})
    d = S.departure(slow, theta0=[0.005])
    assert abs(d.error[0]) < 0.02                     # -0.8 % measured


def test_small_angle_difference_is_first_order_in_theta():
    """Halving only theta0 (no other errors) halves nonlinear - closed form at small
    angles: the product of theta with the motion the manoeuvre excites."""
    from coulomb_tether import simulate

    base = load_scenario("radial-contract").replace({"initial.dL": 0.0, "initial.psi": 0.0})
    diffs = []
    for th in (0.02, 0.01):
        ds = simulate(base.replace({"initial.theta": th}), model="nonlinear")
        t = ds["time"].values
        inside = t <= 155520.0
        sol = O.ConstantRate(25.0, RATE, W, th, 0.0)
        diffs.append(np.abs(ds["theta"].values[inside] - sol.angle(t[inside])).max())
    assert 1.8 < diffs[0] / diffs[1] < 2.2


def test_nonlinear_amplitude_drains_after_the_manoeuvre():
    """At 0.1 rad the oscillation loses about a fifth over six days after the end."""
    from coulomb_tether import simulate

    sc = load_scenario("radial-contract").replace({
        "initial.dL": 0.0, "initial.psi": 0.0, "initial.theta": 0.1,
        "simulation.duration": 155520.0 + 7 * 86400.0, "simulation.samples": 20001})
    ds = simulate(sc, model="nonlinear")
    t, x = ds["time"].values, np.abs(ds["theta"].values)
    per = 2 * np.pi / W
    first = x[(t > 155520.0) & (t <= 155520.0 + per)].max()
    later = x[(t > 155520.0 + 6 * 86400.0) & (t <= 155520.0 + 6 * 86400.0 + per)].max()
    assert 0.15 < 1 - later / first < 0.25
