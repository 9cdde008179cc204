"""Every channel of ``simulate``'s nonlinear dataset against an independent integration.

The reference is :mod:`_independent` (beside this file): the dynamics, the control
laws and the observer written again from the dissertation, in another formulation
(SI, centre of mass and relative vector in the chief's Hill frame), integrated by
SciPy. Each configuration runs in both engine formulations, relative (Encke) and
inertial (Cowell), and every channel is compared at all 49 samples of one day.

Error measures (:func:`error`), each channel with its own tolerance per case and
formulation (:data:`_TOLERANCES`): L relative to L; dL (m), the angles (rad) and
cm_offset (m) absolute; Q and the thrusts relative to the channel's largest magnitude
in the run; q1, q2 through the charge product they realise,
``|dq| (|q| + |q_ref|) / max|Q|`` (a sign or magnitude slip counts in full, the
square root's infinite slope at a zero crossing of Q does not). The tolerances are
15-50x the agreement measured (run this file as a script to print it;
docs/accuracy.md records the numbers), after checking that the independent model's
own error (its tolerances tightened) is far below them.

The inertial form's cm_offset is the exception: it is limited by the integrator's
tolerance acting on the absolute orbit (|r| ~ 4.2e7 m at GEO), and is checked against
the bound derived in docs/accuracy.md (:func:`inertial_cm_bound`).
"""

import functools
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

import _independent as ind  # noqa: E402
from coulomb_tether import Scenario, load_scenario, simulate  # noqa: E402

DAY = 86400.0
SAMPLES = 49


def _design_gains_radial():
    """radial-regulation with its gains given by the design rule n, alpha (Eq. 4.46-4.47),
    unequal masses and Debye screening (Eq. 4.2's factor)."""
    d = load_scenario("radial-regulation").to_dict()
    del d["control"]["C1"], d["control"]["C2"]
    d["control"].update(n=12.0, alpha=2.28)
    d["craft"]["mass"] = [120.0, 180.0]
    d["plasma"] = {"debye_length": 600.0, "screening": "dissertation"}
    return Scenario(d)


#: case name -> scenario factory (shortened to one day below)
CASES = {
    "radial": lambda: load_scenario("radial-regulation"),
    "along-track": lambda: load_scenario("along-track-regulation"),
    "orbit-normal": lambda: load_scenario("orbit-normal-regulation"),
    "orbit-normal-srp": lambda: load_scenario("orbit-normal-srp"),
    "along-track-srp": lambda: load_scenario("along-track-srp"),
    # unequal masses (mass weights of cm_offset and of the thrust), Yukawa screening and
    # non-zero initial rates
    "along-track-unequal": lambda: load_scenario("along-track-regulation").replace({
        "craft.mass": [100.0, 400.0], "plasma.debye_length": 200.0,
        "plasma.screening": "yukawa", "initial.dL_rate": 1e-5,
        "initial.psi_rate": 2e-6, "initial.phi_rate": -1e-6}),
    "radial-unequal-design": _design_gains_radial,
    # unequal masses in vacuum: the lean lane kernel (charge only, vacuum), whose mass
    # weights equal masses cannot tell apart
    "radial-unequal-vacuum": lambda: load_scenario("radial-regulation").replace({
        "craft.mass": [100.0, 400.0]}),
    # the Sun off the chief's initial radial: both in-plane SRP components non-zero,
    # at a distance other than 1 AU (the inverse-square law)
    "along-track-srp-sun": lambda: load_scenario("along-track-srp").replace({
        "srp.sun_azimuth": 0.6, "srp.distance": 1.3}),
}
DYNAMICS = ("relative", "inertial")


@functools.lru_cache(maxsize=None)
def scenario(case):
    return CASES[case]().replace({"simulation.duration": DAY,
                                  "simulation.samples": SAMPLES})


@functools.lru_cache(maxsize=None)
def reference(case, tighter=False):
    """Independent channels of ``case``; ``tighter``: tolerances divided by 2 and 10."""
    kw = dict(rtol=5e-14, atol=5e-15, atol_cm=1e-18) if tighter else {}
    return ind.solve(scenario(case), **kw)


@functools.lru_cache(maxsize=None)
def engine(case, dynamics):
    ds = simulate(scenario(case).replace({"simulation.dynamics": dynamics}),
                  model="nonlinear")
    return ds


#: tolerance of each channel's error measure (:func:`error`), in the order of
#: :func:`expected_channels` (L, dL, the two angles, Q, q1, q2, cm_offset, then the
#: thrusts): 15x the agreement measured, rounded up to 1, 2 or 5 (so 15-50x), and at
#: least 10x the independent model's own change when its tolerances are tightened.
#: "-": the inertial cm_offset, held to :func:`inertial_cm_bound` instead.
_TOLERANCES = """
radial                relative 1e-12 2e-11 2e-12 1e-12 1e-11 1e-11 1e-11 5e-13
radial                inertial 5e-08 1e-06 5e-08 5e-09 1e-07 1e-07 1e-07     -
along-track           relative 5e-13 2e-11 1e-12 1e-13 1e-11 1e-11 1e-11 2e-12 1e-11 2e-12
along-track           inertial 5e-08 1e-06 5e-08 5e-09 1e-06 1e-06 1e-06     - 5e-07 2e-07
orbit-normal          relative 1e-13 2e-12 5e-14 1e-13 1e-12 1e-12 1e-12 1e-13 1e-12 5e-12
orbit-normal          inertial 5e-09 1e-07 1e-07 5e-08 2e-08 2e-08 2e-08     - 1e-06 2e-06
orbit-normal-srp      relative 5e-13 1e-11 5e-13 2e-13 1e-11 1e-11 1e-11 5e-12 1e-11 5e-11
orbit-normal-srp      inertial 2e-09 5e-08 5e-08 2e-08 5e-09 5e-09 5e-09     - 5e-07 1e-06
along-track-srp       relative 5e-13 1e-11 5e-13 5e-14 1e-10 1e-10 1e-10 1e-11 5e-12 2e-12
along-track-srp       inertial 2e-08 5e-07 2e-08 2e-09 5e-07 5e-07 5e-07     - 2e-07 5e-08
along-track-unequal   relative 5e-13 1e-11 5e-13 5e-14 1e-11 1e-11 1e-11 5e-13 5e-12 2e-12
along-track-unequal   inertial 5e-08 1e-06 5e-08 5e-09 5e-07 5e-07 5e-07     - 5e-07 5e-08
radial-unequal-design relative 2e-12 5e-11 1e-12 5e-13 5e-12 5e-12 5e-12 1e-12
radial-unequal-design inertial 5e-08 1e-06 5e-08 5e-09 2e-07 2e-07 2e-07     -
radial-unequal-vacuum relative 1e-12 2e-11 2e-12 5e-13 5e-12 5e-12 5e-12 1e-12
radial-unequal-vacuum inertial 5e-08 1e-06 5e-08 5e-09 2e-07 2e-07 2e-07     -
along-track-srp-sun   relative 1e-12 2e-11 5e-13 2e-14 2e-11 2e-11 2e-11 5e-12 5e-12 1e-12
along-track-srp-sun   inertial 2e-08 5e-07 5e-08 2e-09 1e-06 1e-06 1e-06     - 5e-07 1e-07
"""


def expected_channels(case):
    """The dataset variables of ``case``'s configuration (L_ref aside), in table order."""
    conf = CASES[case]().configuration
    angles = {"radial": ("psi", "theta"), "along-track": ("psi", "phi"),
              "orbit-normal": ("theta", "phi")}[conf]
    thrusters = {"radial": (), "along-track": ("F1", "F3"),
                 "orbit-normal": ("F1", "F2")}[conf]
    return ("L", "dL") + angles + ("Q", "q1", "q2", "cm_offset") + thrusters


@functools.lru_cache(maxsize=None)
def tolerances():
    """{(case, dynamics): {channel: tolerance or None}} from :data:`_TOLERANCES`."""
    out = {}
    for line in _TOLERANCES.strip().splitlines():
        case, dyn, *cells = line.split()
        names = expected_channels(case)
        assert len(cells) == len(names), line
        out[case, dyn] = {n: None if c == "-" else float(c) for n, c in zip(names, cells)}
    assert set(out) == {(c, d) for c in CASES for d in DYNAMICS}
    return out


def error(channel, value, ref):
    """The error measure of ``channel`` (module docstring): array over samples."""
    d = np.abs(value[channel] - ref[channel])
    if channel == "L":
        return d / ref["L"]
    if channel in ("Q", "F1", "F2", "F3"):
        return d / np.max(np.abs(ref[channel]))
    if channel in ("q1", "q2"):
        return d * (np.abs(value[channel]) + np.abs(ref[channel])) / np.max(np.abs(ref["Q"]))
    return d


def inertial_cm_bound(t, rtol, R):
    """Bound (m) on the inertial form's cm_offset error at times ``t`` (s).

    ``rtol R (2 + 3 t / 1 day) + 2 ulp(R)``: the error control holds the local error of
    the absolute orbit state (|r| ~ R) near ``rtol R`` per step; an along-track phase
    error accumulates secularly, the rest oscillates at the orbit rate. Measured
    (docs/accuracy.md): at most 2.3 rtol R within one day, for rtol from 5e-10 to
    1e-14, in every case of :data:`CASES`.
    """
    return rtol * R * (2.0 + 3.0 * np.asarray(t) / DAY) + 2.0 * np.spacing(R)


def _as_dict(ds):
    return {v: ds[v].values for v in ds.data_vars}


COMPARED = [(case, dyn) for case in CASES for dyn in DYNAMICS]


@pytest.mark.parametrize("case,dynamics", COMPARED)
def test_dataset_has_the_configurations_channels(case, dynamics):
    """The dataset carries exactly the channels of the configuration (and L_ref)."""
    ds = engine(case, dynamics)
    t, ref = reference(case)
    profile = {"L_ref", "L_ref_rate", "saturated"}      # the reference and the limit
    assert set(ds.data_vars) == set(expected_channels(case)) | profile == set(ref) | profile
    np.testing.assert_allclose(ds.time.values, t, rtol=1e-15, atol=1e-9)


def _channel_cases():
    """(case, dynamics, channel) of every tolerance in the table (the inertial
    cm_offset is held to its bound by :func:`test_inertial_cm_offset_within_bound`)."""
    return [pytest.param(case, dyn, ch, id=f"{case}-{dyn}-{ch}")
            for (case, dyn), tols in tolerances().items()
            for ch, tol in tols.items() if tol is not None]


@pytest.mark.parametrize("case,dynamics,channel", _channel_cases())
def test_channel_matches_independent_model(case, dynamics, channel):
    """Every sample of every channel agrees with the independent integration."""
    t, ref = reference(case)
    value = _as_dict(engine(case, dynamics))
    assert np.ptp(ref[channel]) > 0, "a channel that never moves checks nothing"
    err = error(channel, value, ref)
    tol = tolerances()[case, dynamics][channel]
    worst = int(np.argmax(err))
    assert err[worst] <= tol, (f"{channel}: error {err[worst]:.3g} > {tol:.3g} at "
                               f"t = {t[worst]:.0f} s ({value[channel][worst]!r} vs "
                               f"{ref[channel][worst]!r})")


@pytest.mark.parametrize("case", list(CASES))
def test_independent_model_is_converged(case):
    """Tightening the independent model's tolerances moves each channel by less than a
    tenth of the tolerance it is held to (so the comparison measures the engine)."""
    _, ref = reference(case)
    _, tight = reference(case, tighter=True)
    for ch in ref:
        tol = min(t for t in (tolerances()[case, dyn][ch] for dyn in DYNAMICS) if t)
        assert np.max(error(ch, tight, ref)) <= tol / 10, ch


def _bound_cases():
    out = [pytest.param(case, None, id=f"{case}-default") for case in CASES]
    out += [pytest.param("along-track", rtol, id=f"along-track-rtol{rtol:.0e}")
            for rtol in (5e-10, 1e-14)]
    return out


@pytest.mark.parametrize("case,rtol", _bound_cases())
def test_inertial_cm_offset_within_bound(case, rtol):
    """The inertial form's cm_offset error stays within :func:`inertial_cm_bound`, at
    the default tolerance in every case and at two other tolerances in the worst one."""
    t, ref = reference(case)
    if rtol is None:
        ds = engine(case, "inertial")
        rtol = scenario(case).simulation.rtol
    else:
        ds = simulate(scenario(case).replace({"simulation.dynamics": "inertial",
                                              "simulation.rtol": rtol}), model="nonlinear")
    R = ind.parameters(scenario(case))["R"]
    err = np.abs(ds.cm_offset.values - ref["cm_offset"])
    bound = inertial_cm_bound(t, rtol, R)
    assert np.all(err <= bound), np.max(err / bound)


def measure():
    """Print the agreement per case, formulation and channel: the largest error, the
    independent model's own change with its tolerances tightened (same measure), and
    the tolerance's margin over the error; for the inertial cm_offset, the error (m)
    and its fraction of the bound."""
    for case in CASES:
        t, ref = reference(case)
        _, tight = reference(case, tighter=True)
        R = ind.parameters(scenario(case))["R"]
        for dyn in DYNAMICS:
            val = _as_dict(engine(case, dyn))
            cells = []
            for ch in expected_channels(case):
                tol = tolerances()[case, dyn][ch]
                if tol is None:
                    d = np.abs(val[ch] - ref[ch])
                    b = inertial_cm_bound(t, scenario(case).simulation.rtol, R)
                    cells.append(f"{ch}={np.max(d):.1e} m ({np.max(d / b):.2f} of bound)")
                    continue
                e, s = np.max(error(ch, val, ref)), np.max(error(ch, tight, ref))
                cells.append(f"{ch}={e:.1e} (self {s:.0e}, tol {tol / e:.0f}x)")
            print(f"{case} {dyn}: " + ", ".join(cells))


if __name__ == "__main__":
    measure()
