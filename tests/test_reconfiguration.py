"""Reconfiguration runs (a time-varying L_ref) against an independent integration.

The reference is :mod:`_independent` (beside this file), which writes the reference
profiles (ramp, tanh transitions of Eq. 8.1-8.6), the charge law about L_ref(t) with
its feed-forward term (Eq. 6.5, 6.9, 8.11, 9.5, 9.11, 9.15), the screening
compensation at L_ref(t), the charge limit and the thrusts scaled by L_ref(t)
(Eq. 9.6-9.7, 9.16-9.17) again from the dissertation, in another formulation (SI,
centre of mass and relative vector in the chief's Hill frame), integrated by SciPy
with the integration split at the ramp corners and short steps in the transitions.

Each case is shortened to two days (49 samples, so the ramp's end corner at 1.8 days
is inside) and runs in both engine formulations, relative and inertial; every channel
is compared at every sample. Error measures (:func:`error`): L and L_ref relative to
L_ref; dL (m), the angles (rad) and cm_offset (m) absolute; L_ref_rate relative to
the manoeuvre rate; Q and the thrusts relative to the channel's largest magnitude; q1,
q2 through the charge product they realise (as tests/test_channels.py does);
saturated exactly. The tolerances (:data:`_TOLERANCES`) are 10-50x the agreement
measured (run this file as a script to print it), and at least 10x the independent
model's own change when its tolerances are tightened. The inertial cm_offset is left
to tests/test_channels.py's bound (it measures the integrator on the absolute orbit).
"""

import functools
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

import _independent as ind  # noqa: E402
from coulomb_tether import load_scenario, simulate  # noqa: E402
from coulomb_tether.errors import CollisionError  # noqa: E402

DAYS2 = 2 * 86400.0
SAMPLES = 49
DYNAMICS = ("relative", "inertial")

#: case -> (built-in scenario, changes). "radial-contract-limited": the charge limit
#: bites for the first ~3 h (the commanded |q| peaks at 1.05 q_max) and then releases
CASES = {
    "radial-expand": ("radial-expand", {}),
    "radial-contract": ("radial-contract", {}),
    "radial-expand-smooth": ("radial-expand-smooth", {}),
    "along-track-contract": ("along-track-contract", {}),
    "orbit-normal-expand": ("orbit-normal-expand", {}),
    "radial-contract-limited": ("radial-contract", {"control.q_max": 1.45e-6}),
}


@functools.lru_cache(maxsize=None)
def scenario(case):
    name, changes = CASES[case]
    return load_scenario(name).replace({"simulation.duration": DAYS2,
                                        "simulation.samples": SAMPLES, **changes})


@functools.lru_cache(maxsize=None)
def reference(case, tighter=False):
    """Independent channels of ``case``; ``tighter``: tolerances divided by 2 and 10."""
    kw = dict(rtol=5e-14, atol=5e-15, atol_cm=1e-18) if tighter else {}
    return ind.solve(scenario(case), **kw)


@functools.lru_cache(maxsize=None)
def engine(case, dynamics):
    ds = simulate(scenario(case).replace({"simulation.dynamics": dynamics}),
                  model="nonlinear")
    return {v: ds[v].values for v in ds.data_vars}


def channels(case, dynamics):
    """The channels compared, in the order of :data:`_TOLERANCES`."""
    conf = scenario(case).configuration
    angles = {"radial": ("psi", "theta"), "along-track": ("psi", "phi"),
              "orbit-normal": ("theta", "phi")}[conf]
    thrusters = {"radial": (), "along-track": ("F1", "F3"),
                 "orbit-normal": ("F1", "F2")}[conf]
    cm = ("cm_offset",) if dynamics == "relative" else ()
    return (("L", "dL", "L_ref", "L_ref_rate") + angles + ("Q", "q1", "q2") + thrusters
            + cm + ("saturated",))


def error(channel, value, ref):
    """The error measure of ``channel`` (module docstring): array over samples."""
    d = np.abs(value[channel] - ref[channel])
    if channel in ("L", "L_ref"):
        return d / ref["L_ref"]
    if channel in ("L_ref_rate", "Q", "F1", "F2", "F3"):
        return d / np.max(np.abs(ref[channel]))
    if channel in ("q1", "q2"):
        return d * (np.abs(value[channel]) + np.abs(ref[channel])) / np.max(np.abs(ref["Q"]))
    return d


#: tolerance per case, formulation and channel (order of :func:`channels`): 20x the
#: agreement measured, rounded up to 1, 2 or 5 (so 20-50x), and at least 10x the
#: independent model's own change (cm_offset: its own change, ~1e-13 m, sets it). The
#: radial rows of the relative form were measured again when the Taylor series took
#: them over from Verner's pair (L, dL, the angles and Q 2-40x closer, e.g. the limited
#: contraction's dL 3.0e-12 -> 1.2e-13 m; cm_offset 1.6e-13 -> 5.1e-13 m and 3.5e-14 ->
#: 1.3e-13 m on the ramps, at the independent model's own change, kept), and the
#: thrust rows when it took those over (orbit-normal-expand: L 1.1e-13 -> 6.5e-15, dL
#: 3.7e-12 -> 1.9e-13 m, Q 7.4e-13 -> 3.0e-14, cm_offset 1.0e-15 -> 6.3e-15 m;
#: along-track-contract: psi 4.1e-14 -> 2.1e-14 rad, Q 5.1e-13 -> 3.1e-13). The
#: profile channels are two closed forms (rounding: measured <= 2.1e-16 for L_ref, 0
#: for the rate; held to 5e-15 and 1e-15); saturated, and radial-expand-smooth's theta
#: (never excited: both exactly 0), must agree exactly. The inertial smooth
#: expansion's row is that of the inertial ramp (what the physics allows), see KNOWN.
_TOLERANCES = """
radial-expand            relative 5e-13 2e-11 5e-15 1e-15 2e-13 1e-13 5e-13 5e-13 5e-13 5e-12     0
radial-expand            inertial 5e-08 1e-06 5e-15 1e-15 2e-08 5e-09 1e-07 1e-07 1e-07     0
radial-contract          relative 1e-12 2e-11 5e-15 1e-15 5e-13 5e-13 2e-12 2e-12 2e-12 1e-12     0
radial-contract          inertial 1e-07 2e-06 5e-15 1e-15 5e-08 2e-08 1e-07 1e-07 1e-07     0
radial-expand-smooth     relative 5e-13 2e-11 5e-15 1e-15 5e-13     0 1e-12 1e-12 1e-12 5e-12     0
radial-expand-smooth     inertial 5e-08 1e-06 5e-15 1e-15 2e-08     0 1e-07 1e-07 1e-07     0
along-track-contract     relative 1e-12 2e-11 5e-15 1e-15 5e-13 2e-14 1e-11 1e-11 1e-11 5e-12 1e-12 5e-12     0
along-track-contract     inertial 2e-07 2e-06 5e-15 1e-15 2e-07 2e-09 2e-06 2e-06 2e-06 1e-06 5e-08     0
orbit-normal-expand      relative 2e-13 5e-12 5e-15 1e-15 1e-13 1e-13 1e-12 1e-12 1e-12 2e-12 1e-11 2e-13     0
orbit-normal-expand      inertial 5e-09 2e-07 5e-15 1e-15 1e-07 5e-08 5e-09 5e-09 5e-09 2e-06 2e-06     0
radial-contract-limited  relative 2e-13 5e-12 5e-15 1e-15 2e-13 5e-13 5e-13 5e-13 5e-13 5e-12     0
radial-contract-limited  inertial 2e-07 5e-06 5e-15 1e-15 2e-07 5e-08 1e-06 1e-06 1e-06     0
"""


@functools.lru_cache(maxsize=None)
def tolerances():
    out = {}
    for line in _TOLERANCES.strip().splitlines():
        case, dyn, *cells = line.split()
        names = channels(case, dyn)
        assert len(cells) == len(names), line
        out[case, dyn] = dict(zip(names, map(float, cells)))
    return out


#: engine limits, by (case, formulation): the channels they spoil. The inertial form's
#: step control sees the absolute orbit (|r| ~ 4.2e7 m), not the relative motion, so at
#: its default rtol it takes long steps through the smooth profile's end transition
#: (sigma = 25 s). Restarting the integrator at the transition edges cut the dL error
#: from 2.2e-3 m to 6.4e-6 m with DOP853 (Verner 9(8): 2.8e-6 m), still above the
#: 1e-6 m tolerance. Strict: these flip to failures once it is fixed.
KNOWN = {("radial-expand-smooth", "inertial"): ("L", "dL", "psi", "Q", "q1", "q2")}


def _channel_cases():
    out = []
    for (case, dyn), tols in tolerances().items():
        for ch in tols:
            marks = [pytest.mark.xfail(strict=True, reason="the inertial engine steps "
                                       "across the tanh transition at the default rtol")] \
                if ch in KNOWN.get((case, dyn), ()) else []
            out.append(pytest.param(case, dyn, ch, id=f"{case}-{dyn}-{ch}", marks=marks))
    return out


@pytest.mark.parametrize("case,dynamics,channel", _channel_cases())
def test_channel_matches_independent_model(case, dynamics, channel):
    """Every sample of every channel agrees with the independent integration."""
    t, ref = reference(case)
    value = engine(case, dynamics)
    tol = tolerances()[case, dynamics][channel]
    if tol > 0:
        assert np.ptp(ref[channel]) > 0, "a channel that never moves checks nothing"
    err = error(channel, value, ref)
    worst = int(np.argmax(err))
    assert err[worst] <= tol, (f"{channel}: error {err[worst]:.3g} > {tol:.3g} at "
                               f"t = {t[worst]:.0f} s ({value[channel][worst]!r} vs "
                               f"{ref[channel][worst]!r})")


@pytest.mark.parametrize("case", [
    # the smooth case's tightened oracle takes about a minute: it runs with -m slow
    pytest.param(c, marks=pytest.mark.slow) if c == "radial-expand-smooth" else c
    for c in CASES])
def test_independent_model_is_converged(case):
    """Tightening the independent model's tolerances moves each channel by less than a
    tenth of the tolerance it is held to."""
    _, ref = reference(case)
    _, tight = reference(case, tighter=True)
    for ch in channels(case, "relative"):
        tol = min(tolerances()[case, dyn].get(ch, np.inf) for dyn in DYNAMICS)
        assert np.max(error(ch, tight, ref)) <= tol / 10, ch


def test_charge_limit_clips_where_the_law_asks_for_more():
    """radial-contract with q_max = 1.45 uC: saturated is 1 exactly where the
    independent law's unclipped |Q| exceeds q_max^2 (the first 4 samples; the nearest
    sample is 1.0% from the limit, far beyond the 5e-12 agreement of Q), and the
    carried |Q| never exceeds q_max^2, equal to it while clipped."""
    case = "radial-contract-limited"
    limit = scenario(case).control.q_max ** 2
    _, ref = reference(case)
    ratio = np.abs(ref["Q_unclipped"]) / limit
    assert np.min(np.abs(ratio - 1.0)) > 5e-3
    expected = (ratio > 1.0).astype(float)
    assert 0 < expected.sum() < expected.size
    for dyn in DYNAMICS:
        value = engine(case, dyn)
        np.testing.assert_array_equal(value["saturated"], expected)
        assert np.all(np.abs(value["Q"]) <= limit)
        np.testing.assert_array_equal(np.abs(value["Q"][expected == 1.0]), limit)


@pytest.mark.parametrize("dynamics", DYNAMICS)
def test_collision_when_the_limit_cannot_hold_the_contraction(dynamics):
    """orbit-normal-contract with q_max = 0.1 uC: the repulsion the gravity gradient
    needs (0.83 uC at 25 m) is out of reach, the craft fall together, and the run
    reports the collision at the time the independent model finds the separation at
    r1 + r2 (measured 21958.818 s; agreement 2e-17 relative, inertial 2e-10)."""
    s = load_scenario("orbit-normal-contract").replace(
        {"simulation.duration": DAYS2, "simulation.samples": SAMPLES,
         "control.q_max": 1e-7, "simulation.dynamics": dynamics})
    with pytest.raises(ind.Contact) as contact:
        ind.solve(s)
    with pytest.raises(CollisionError) as err:
        simulate(s, model="nonlinear")
    assert err.value.time == pytest.approx(contact.value.time, rel=1e-8)
    assert "collision" in str(err.value)


def test_linear_matches_nonlinear_quadratically_for_a_ramp():
    """Halving the initial deviations and the ramp (L1 - L0) together shrinks the
    linear/nonlinear dL difference 4x (second order), as for regulation.

    Measured (radial-expand, 2 days): 1.452e-4 m and 3.640e-5 m at eps = 0.02, 0.01,
    ratio 3.989. (Before the linear model applied the jump of dL' = L' - L'_ref at the
    ramp's end corner, the ratio was 2: a first-order miss.)"""
    errs = []
    for eps in (0.02, 0.01):
        s = load_scenario("radial-expand").replace(
            {"initial.dL": 0.5 * eps, "initial.psi": 0.1 * eps, "initial.theta": 0.1 * eps,
             "reference.L1": 25.0 + 10.0 * eps, "simulation.duration": DAYS2,
             "simulation.samples": 97})
        ds = simulate(s)
        errs.append(float(np.abs(ds.dL.sel(model="nonlinear")
                                 - ds.dL.sel(model="linear")).max()))
    assert errs[0] / errs[1] == pytest.approx(4.0, rel=0.01)
    assert errs[1] < 1e-4      # second order: 3.6e-5 m at eps = 0.01


def measure():
    """Print the agreement per case, formulation and channel: the largest error, the
    independent model's own change with its tolerances tightened, and (once the table
    holds the case) the tolerance's margin over the error."""
    for case in CASES:
        t, ref = reference(case)
        _, tight = reference(case, tighter=True)
        for dyn in DYNAMICS:
            val = engine(case, dyn)
            cells = []
            for ch in channels(case, dyn):
                e, s = np.max(error(ch, val, ref)), np.max(error(ch, tight, ref))
                tol = tolerances().get((case, dyn), {}).get(ch)
                margin = "" if tol is None or e == 0 else f", tol {tol / e:.0f}x"
                cells.append(f"{ch}={e:.1e} (self {s:.0e}{margin})")
            print(f"{case} {dyn}: " + ", ".join(cells))


if __name__ == "__main__":
    measure()
