"""Simulated out-of-plane amplitudes against the chapter 7 bound (Figs. 7.2-7.5, and
where the nonlinear motion departs from the linear bound).

Every nonlinear amplitude here is the largest ``|x|`` of the simulated angle over the
first period after the manoeuvre (:func:`simulated_amplitude`); every linear one comes
from :mod:`coulomb_tether.outofplane`. The first period is what a check at the end of a
docking-like contraction sees: later, the nonlinear coupling with the charge-controlled
in-plane motion slowly drains the oscillation (at 0.1 rad the amplitude falls by about
a fifth over the next six days), which the decoupled linear angle cannot do.
"""

import math
from dataclasses import dataclass

import numpy as np

from . import outofplane

#: time simulated after a manoeuvre to read the amplitude, in periods of the angle
PERIODS_AFTER = 1.0


def _after(scenario):
    """Scenario whose run ends ``PERIODS_AFTER`` periods after the manoeuvre."""
    from .profiles import from_scenario

    name, w = outofplane.uncontrolled(scenario)
    p = from_scenario(scenario)
    t_end = p.start + p.duration
    duration = t_end + PERIODS_AFTER * 2 * math.pi / w
    samples = int(math.ceil(duration / 60.0)) + 1       # a sample a minute
    return scenario.replace({"simulation.duration": duration,
                             "simulation.samples": samples}), name, t_end


def simulated_amplitude(scenario, *, model="nonlinear"):
    """The largest ``|x|`` of the uncontrolled angle over the period after the
    manoeuvre, rad.

    Parameters
    ----------
    scenario : coulomb_tether.scenario.Scenario
        Radial (or along-track without ``K2``) scenario with a ramp or smooth profile;
        the run is extended to ``PERIODS_AFTER`` periods after the manoeuvre and sampled
        every minute (a peak is then read to ``1 - cos(w 30 s)`` ~ 1e-5 relative).
    model : {"nonlinear", "linear"}
    """
    from .simulation import simulate

    sc, name, t_end = _after(scenario)
    ds = simulate(sc, model=model)
    x = ds[name].values.reshape(-1)
    t = ds["time"].values
    return float(np.abs(x[t > t_end]).max())


@dataclass(frozen=True)
class AmplitudeCurve:
    """Final amplitudes over a family of manoeuvres (Figs. 7.4, 7.5).

    Attributes
    ----------
    x : numpy.ndarray
        The family's parameter (``rate`` m/s for Fig. 7.4, ``L0`` m for Fig. 7.5).
    envelope : numpy.ndarray, rad
        The closed-form final envelope, ``theta0 * amplitude_ratio`` (Eq. 7.39).
    worst : numpy.ndarray, rad
        ``theta0 * worst_case_ratio``.
    linear : numpy.ndarray, rad
        The exact linear amplitude after the manoeuvre for these initial conditions.
    nonlinear : numpy.ndarray, rad
        Simulated (NaN where the run failed).
    theta0 : float, rad
    """

    x: np.ndarray
    envelope: np.ndarray
    worst: np.ndarray
    linear: np.ndarray
    nonlinear: np.ndarray
    theta0: float


def amplitude_curve(scenarios, x, theta0):
    """An :class:`AmplitudeCurve` over ``scenarios`` (one per value of ``x``)."""
    from .errors import PhysicalEvent

    rows = []
    for sc in scenarios:
        b = outofplane.bound(sc, 1.0)
        try:
            nl = simulated_amplitude(sc)
        except PhysicalEvent:
            nl = math.nan
        rows.append((theta0 * b.amplitude_ratio, theta0 * b.worst_case_ratio,
                     outofplane.predicted_amplitude(sc), nl))
    env, worst, lin, nl = (np.array(c) for c in zip(*rows))
    return AmplitudeCurve(np.asarray(x, dtype=float), env, worst, lin, nl, theta0)


def rate_family(scenario="radial-contract", *, change=-10.0, days=(0.5, 4.0), n=8,
                theta0=0.1):
    """Fig. 7.4: final amplitude against the contraction rate, ``L0`` contracted by
    ``|change|`` m over durations ``days`` (log-spaced), initial angle ``theta0``."""
    from .scenario import load_scenario

    base = load_scenario(scenario)
    L0 = float(base.reference.L0)
    durations = np.geomspace(days[0], days[1], n) * 86400.0
    scs = [base.replace({"reference.kind": "ramp", "reference.L1": L0 + change,
                         "reference.duration": float(d), "initial.theta": theta0,
                         "initial.theta_rate": 0.0}) for d in durations]
    return amplitude_curve(scs, abs(change) / durations, theta0)


def length_family(scenario="radial-contract", *, L0=(15.0, 60.0), n=10, change=-10.0,
                  days=2.0, theta0=0.1):
    """Fig. 7.5: final amplitude against the initial separation, each contracted by
    ``|change|`` m in ``days``, initial angle ``theta0``."""
    from .scenario import load_scenario

    base = load_scenario(scenario)
    lengths = np.linspace(L0[0], L0[1], n)
    scs = [base.replace({"reference.kind": "ramp", "reference.L0": float(L),
                         "reference.L1": float(L + change),
                         "reference.duration": days * 86400.0, "initial.theta": theta0,
                         "initial.theta_rate": 0.0}) for L in lengths]
    return amplitude_curve(scs, lengths, theta0)


@dataclass(frozen=True)
class Departure:
    """Where the simulated amplitude departs from the linear one.

    Attributes
    ----------
    theta0 : numpy.ndarray, rad
        Scanned initial angles (``x' = 0``, the other initial errors of the scenario).
    linear, nonlinear : numpy.ndarray, rad
        Amplitudes after the manoeuvre.
    error : numpy.ndarray
        ``nonlinear / linear - 1``.
    threshold : float
        The relative error that counts as a departure.
    at : float or None, rad
        The smallest initial angle where ``|error|`` reaches ``threshold`` (linear
        interpolation between scanned angles); None when the scan never reaches it.
    """

    theta0: np.ndarray
    linear: np.ndarray
    nonlinear: np.ndarray
    error: np.ndarray
    threshold: float
    at: float | None


def departure(scenario, *, theta0=None, threshold=0.1):
    """Scan the initial angle and find where ``|nonlinear/linear - 1|`` reaches
    ``threshold`` (:class:`Departure`).

    Every other initial error of the scenario is set to zero, so that only the angle
    and the manoeuvre itself excite the motion.
    """
    from .configurations import get_configuration

    theta0 = np.geomspace(0.005, 0.6, 16) if theta0 is None else np.asarray(theta0, float)
    name, _ = outofplane.uncontrolled(scenario)
    config = get_configuration(scenario.configuration)
    quiet = {f"initial.{k}": 0.0 for k in ("dL", *config.angles)}
    quiet.update({f"initial.{k}_rate": 0.0 for k in ("dL", *config.angles)})
    lin, nl = [], []
    for th in theta0:
        sc = scenario.replace({**quiet, f"initial.{name}": float(th)})
        lin.append(outofplane.predicted_amplitude(sc))
        nl.append(simulated_amplitude(sc))
    lin, nl = np.array(lin), np.array(nl)
    err = nl / lin - 1.0
    at = None
    over = np.flatnonzero(np.abs(err) >= threshold)
    if over.size:
        i = over[0]
        if i == 0:
            at = float(theta0[0])
        else:
            a, b = abs(err[i - 1]), abs(err[i])
            at = float(theta0[i - 1] + (threshold - a) / (b - a) * (theta0[i] - theta0[i - 1]))
    return Departure(theta0, lin, nl, err, threshold, at)
