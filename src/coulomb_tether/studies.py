"""How fast a reconfiguration may go, by simulation (beyond Sections 6.3, 8.4 and 9.3).

Rosenbrock's test (:func:`~coulomb_tether.stability.reconfiguration.rosenbrock_interval`)
is sufficient, not necessary. :func:`fastest_rates` measures how conservative it is by
simulating manoeuvres of increasing rate until the motion stops converging;
:func:`smooth_vs_ramp` measures what the tanh rate transitions of chapter 8 buy.

The manoeuvre family
--------------------
Constant-rate ramps ``L'_ref = K`` (the built-in ``ramp`` profile) over a fixed length
change ``|L1 - L0|`` (the scenario's own), of varying duration. Along a ramp
``k = L'_ref / L_ref`` obeys ``k' = -k^2``, the very law the Rosenbrock test is derived
for, so the certificate speaks directly about these profiles: a ramp is certified when
its whole ``k`` range ``[K/L_end, K/L_start]`` lies in the interval. A ramp is named
by its *peak* ``|k|`` (1/rad, tau = Omega t): ``K / L0`` for an expansion (``|k|``
falls as the length grows), ``|K| / L1`` for a contraction (``|k|`` grows as it
shrinks). The time a ramp spends near its peak is about ``1 / |k|`` rad, so a
finite ramp can pass through ``k`` where the frozen system is unstable and still end
well: the simulated limit answers "how fast may this manoeuvre go", not "which ``k``
may be held for ever" (that would take a constant-``k``, exponential profile, which
the profile module does not offer).

The criterion
-------------
Two runs at each rate: the nominal one (zero initial errors) and one with the coupled
pair perturbed by ``eps`` (``dL = eps L0`` and the coupled angle ``eps`` rad; the
decoupled angle stays 0). The perturbation response ``delta(t)`` is the difference of
the two in the coupled pair, ``max(|d dL| / L_ref, |d angle|) / eps``: in the linear
model it is exactly the state-transition matrix acting on the perturbation, the object
both certificates bound. A rate *holds* when both runs finish (no collision, non-finite
state or integrator failure), ``delta`` stays at most ``growth`` (10: bounded by a
fixed multiple of the start) over the manoeuvre and the settling time, and ``delta``
at the end is below 1 (it has decayed, i.e. converges). The settling time is
``settle_orbits`` orbits after the manoeuvre.

The search
----------
Peak ``|k|`` from ``k_min`` upward on a geometric grid (factor 2) up to ``k_cap``; the
first grid rate that fails and the last that holds bracket the limit, which bisection
(geometric) then closes to a relative width ``rtol``. Scanning upward finds the first
failure, so an isolated window of stability beyond it is not reported. When every
grid rate up to ``k_cap`` holds, the limit is reported as ``None`` with the bracket
``(k_cap, None)``, and the ratios are lower bounds.
"""

import math
from dataclasses import dataclass

import numpy as np

from .errors import PhysicalEvent, ScenarioError, check_choice

#: perturbation response allowed over the run, in multiples of the perturbation
GROWTH = 10.0


def _coupled_names(config):
    """(length-like, angle) names of the coupled pair in the dataset."""
    a, b = config.states[0], config.states[2]
    # the orbit-normal pair is two angles; radial and along-track pair an angle with dL
    return (b, a) if b == "dL" else (a, b)


def _error(ds, names, l_ref):
    """``max(|x| / L_ref, |angle|)`` of the coupled pair: dL over L_ref, angles in rad."""
    out = np.zeros(ds.sizes["time"])
    for name in names:
        v = np.abs(np.asarray(ds[name], dtype=float))
        out = np.maximum(out, v / l_ref if name == "dL" else v)
    return out


@dataclass(frozen=True)
class Trial:
    """One simulated manoeuvre of peak rate ``k`` (1/rad).

    Attributes
    ----------
    k : float, 1/rad
        Signed peak ``L'_ref / L_ref`` (negative: contraction).
    holds : bool
        The criterion of the module docstring.
    growth : float
        Largest perturbation response over the run, in units of the perturbation (inf
        when a run failed).
    final : float
        Perturbation response at the end.
    nominal_peak : float
        Largest coupled error of the nominal run (``dL / L_ref`` or rad).
    reason : str
        ``""`` or why it failed.
    """

    k: float
    holds: bool
    growth: float
    final: float
    nominal_peak: float
    reason: str = ""


class RateStudy:
    """Runs of one scenario's gains along constant-rate ramps (see the module docstring).

    Parameters
    ----------
    scenario : Scenario
        A loaded formation scenario (its gains, craft, orbit, charge limit, L0).
    model : {"linear", "nonlinear"}
    change : float, m, optional
        Length change of each ramp (default ``|L1 - L0|`` of the scenario, or
        ``0.4 L0`` for a constant reference).
    eps : float
        Perturbation size (dL / L0 and the coupled angle in rad).
    settle_orbits : float
        Settling time after the manoeuvre, orbits.
    samples_per_rad : float
        Output samples per radian of orbit angle (at least 2001 per run).
    """

    def __init__(self, scenario, *, model="linear", change=None, eps=0.01,
                 settle_orbits=4.0, samples_per_rad=60.0):
        from .configurations import get_configuration
        from .scenario import load_scenario

        scenario = load_scenario(scenario)
        if scenario.configuration == "freespace":
            raise ScenarioError("configuration", "freespace scenarios have no formation "
                                "reconfiguration to study", "freespace")
        check_choice("model", model, ("linear", "nonlinear"))
        self.scenario, self.model = scenario, model
        self.config = get_configuration(scenario.configuration)
        self.names = _coupled_names(self.config)
        ref = scenario.reference
        self.L0 = float(ref.L0)
        if change is None:
            L1 = ref.get("L1")
            change = abs(float(L1) - self.L0) if L1 is not None and L1 != self.L0 \
                else 0.4 * self.L0
        if not (isinstance(change, (int, float)) and 0.0 < change < self.L0):
            raise ScenarioError("change", f"the length change must be in (0, L0 = "
                                f"{self.L0:g} m) so that a contraction stays positive",
                                change)
        if not (isinstance(eps, (int, float)) and 0.0 < eps <= 0.1):
            raise ScenarioError("eps", "the perturbation must be in (0, 0.1]", eps)
        self.change, self.eps = float(change), float(eps)
        self.settle, self.samples_per_rad = float(settle_orbits), float(samples_per_rad)
        self.omega = scenario.orbit.omega
        self._cache = {}

    def ramp(self, k, eps=0.0):
        """The scenario of the ramp of signed peak rate ``k`` (1/rad), perturbed by eps."""
        L0 = self.L0
        L1 = L0 + math.copysign(self.change, k)
        K = k * min(L0, L1)                    # m/rad: the peak |k| is at the shorter end
        tau = (L1 - L0) / K                    # rad
        total = tau + 2.0 * math.pi * self.settle
        changes = {"reference.kind": "ramp", "reference.L1": L1, "reference.start": 0.0,
                   "reference.duration": tau / self.omega,
                   "simulation.duration": total / self.omega,
                   "simulation.samples": int(max(2001, self.samples_per_rad * total))}
        init = self.scenario.to_dict()["initial"]
        for name in init:
            changes[f"initial.{name}"] = 0.0
        a, b = self.names
        changes[f"initial.{a}"] = eps * L0 if a == "dL" else eps
        changes[f"initial.{b}"] = eps
        remove = [f"reference.{key}" for key in ("sigma",) if key in self.scenario.reference]
        return self.scenario.replace(changes, remove=remove)

    def trial(self, k):
        """The :class:`Trial` at signed peak rate ``k``."""
        from .simulation import simulate

        if k in self._cache:
            return self._cache[k]
        runs = []
        for eps in (0.0, self.eps):
            try:
                runs.append(simulate(self.ramp(k, eps), model=self.model))
            except PhysicalEvent as exc:
                out = Trial(k, False, math.inf, math.inf, math.inf, f"run failed: {exc}")
                self._cache[k] = out
                return out
        nom, per = runs
        l_ref = np.asarray(nom["L_ref"], dtype=float)
        diff = nom.copy()
        for name in self.names:
            diff[name] = per[name] - nom[name]
        delta = _error(diff, self.names, l_ref) / self.eps
        growth, final = float(np.max(delta)), float(delta[-1])
        peak = float(np.max(_error(nom, self.names, l_ref)))
        reason = ""
        if not np.all(np.isfinite(delta)):
            reason, growth = "non-finite response", math.inf
        elif growth > GROWTH:
            reason = f"perturbation grew {growth:.3g}x (> {GROWTH:g})"
        elif not final < 1.0:
            reason = f"perturbation did not decay ({final:.3g}x at the end)"
        out = Trial(k, reason == "", growth, final, peak, reason)
        self._cache[k] = out
        return out


def _search(study, sign, k_min, k_cap, rtol):
    """``(limit or None, (last holding, first failing or None), trials)`` for one sign."""
    trials = []

    def holds(k):
        t = study.trial(sign * k)
        trials.append(t)
        return t.holds

    lo, hi, k = None, None, k_min
    while k <= k_cap * (1.0 + 1e-12):
        if holds(k):
            lo = k
        else:
            hi = k
            break
        k *= 2.0
    if hi is None:
        return None, (k_cap if lo is not None else None, None), trials
    if lo is None:
        return None, (None, hi), trials
    while hi / lo - 1.0 > rtol:
        mid = math.sqrt(lo * hi)
        if holds(mid):
            lo = mid
        else:
            hi = mid
    return sign * lo, (lo, hi), trials


@dataclass(frozen=True)
class RateLimits:
    """Simulated fastest ramps of one scenario's gains beside the certificates.

    All ``k`` are ``L'_ref / L_ref`` per radian (tau = Omega t); contraction values
    are negative.

    Attributes
    ----------
    configuration, model : str
    change : float, m
        Length change of every ramp.
    L0 : float, m
    expansion_k, contraction_k : float or None, 1/rad
        Fastest peak ``k`` that holds (the bracket's inner end); None when none failed
        up to ``k_cap`` (then the limit is beyond it) or when even ``k_min`` failed.
    expansion_bracket, contraction_bracket : (float or None, float or None), 1/rad
        ``(|k| that holds, |k| that fails)``.
    k_min, k_cap, rtol : float
        The search's range (1/rad) and relative tolerance.
    rosenbrock_k, hurwitz_k : tuple or None
        The certificates of :mod:`coulomb_tether.stability.reconfiguration`.
    kulla : float, 1/rad
    expansion_ratio, contraction_ratio : float or None
        Simulated limit over the Rosenbrock bound of the same sign (``|k_sim| /
        |k_R|``); with ``*_ratio_bound`` True it is a lower bound (``k_cap / |k_R|``).
    trials : tuple of Trial
    """

    configuration: str
    model: str
    change: float
    L0: float
    expansion_k: float | None
    contraction_k: float | None
    expansion_bracket: tuple
    contraction_bracket: tuple
    k_min: float
    k_cap: float
    rtol: float
    rosenbrock_k: tuple | None
    hurwitz_k: tuple | None
    kulla: float
    expansion_ratio: float | None
    contraction_ratio: float | None
    expansion_ratio_bound: bool
    contraction_ratio_bound: bool
    trials: tuple

    def k_range(self, k):
        """``(lo, hi)`` of ``L'_ref / L_ref`` that the ramp of peak ``k`` visits, 1/rad."""
        L0, L1 = self.L0, self.L0 + math.copysign(self.change, k)
        K = k * min(L0, L1)
        return tuple(sorted((K / L0, K / L1)))

    def to_dict(self):
        """Plain numbers (None where unbounded); the trials as lists of fields."""
        def pair(v):
            return None if v is None else [None if x is None else float(x) for x in v]

        return {"configuration": self.configuration, "model": self.model,
                "change": self.change, "L0": self.L0,
                "expansion_k": self.expansion_k, "contraction_k": self.contraction_k,
                "expansion_bracket": pair(self.expansion_bracket),
                "contraction_bracket": pair(self.contraction_bracket),
                "k_min": self.k_min, "k_cap": self.k_cap, "rtol": self.rtol,
                "rosenbrock_k": pair(self.rosenbrock_k), "hurwitz_k": pair(self.hurwitz_k),
                "kulla": self.kulla, "expansion_ratio": self.expansion_ratio,
                "contraction_ratio": self.contraction_ratio,
                "expansion_ratio_bound": self.expansion_ratio_bound,
                "contraction_ratio_bound": self.contraction_ratio_bound,
                "trials": [[t.k, t.holds, t.growth, t.final, t.nominal_peak, t.reason]
                           for t in self.trials]}


def _ratio(limit, bracket, cert, k_cap):
    """(simulated / certified, is a lower bound) for one side."""
    if cert is None or cert == 0.0:
        return None, False
    if limit is not None:
        return abs(limit) / abs(cert), False
    if bracket[0] is not None:                     # held all the way to the cap
        return k_cap / abs(cert), True
    return None, False


def fastest_rates(scenario, *, model="linear", full=False, change=None, k_min=None,
                  k_cap=None, rtol=None, eps=0.01):
    """The fastest constant-rate ramps that converge, beside the certificates.

    See the module docstring for the manoeuvre family, the criterion and the search.

    Parameters
    ----------
    scenario : Scenario or str
    model : {"linear", "nonlinear"}
    full : bool
        Finer search (``rtol`` 1 %, cap 16 / rad) instead of the default (5 %, cap 8).
    change : float, m, optional
        Length change of each ramp (default: the scenario's ``|L1 - L0|``).
    k_min, k_cap : float, 1/rad, optional
        Slowest and fastest peak ``|k|`` tried (default 0.05 and 8, or 16 with full).
    rtol : float, optional
        Relative width of the final bracket.
    eps : float
        Perturbation size.

    Returns
    -------
    RateLimits
    """
    from .stability.reconfiguration import KULLA, hurwitz_interval, rosenbrock_interval

    study = RateStudy(scenario, model=model, change=change, eps=eps)
    k_min = 0.05 if k_min is None else float(k_min)
    k_cap = (16.0 if full else 8.0) if k_cap is None else float(k_cap)
    rtol = (0.01 if full else 0.05) if rtol is None else float(rtol)
    for name, v in (("k_min", k_min), ("k_cap", k_cap), ("rtol", rtol)):
        if not (math.isfinite(v) and v > 0.0):
            raise ScenarioError(name, "must be a positive number", v)
    if k_cap < k_min:
        raise ScenarioError("k_cap", f"must be at least k_min = {k_min:g}", k_cap)
    g = study.config.gains(study.scenario.to_dict()["control"])
    rk, hk = rosenbrock_interval(study.config, g), hurwitz_interval(study.config, g)
    exp_k, exp_b, t1 = _search(study, +1.0, k_min, k_cap, rtol)
    con_k, con_b, t2 = _search(study, -1.0, k_min, k_cap, rtol)
    e_ratio, e_bound = _ratio(exp_k, exp_b, None if rk is None else rk[1], k_cap)
    c_ratio, c_bound = _ratio(con_k, con_b, None if rk is None else rk[0], k_cap)
    return RateLimits(study.scenario.configuration, model, study.change, study.L0,
                      exp_k, con_k, exp_b, con_b, k_min, k_cap, rtol, rk, hk, KULLA,
                      e_ratio, c_ratio, e_bound, c_bound, tuple(t1 + t2))


# ---------------------------------------------------------------------------
# Smooth against ramp rate transitions (chapter 8)
# ---------------------------------------------------------------------------

def transition_peaks(ds, start, duration):
    """Peak ``|dL|`` (m) after the start and after the end of a manoeuvre.

    The run is split at the manoeuvre's midpoint: ``[start, start + duration / 2)``
    holds the response to the start transition, the rest the response to the end
    transition (the rate is constant in between, so a ramp has no steady offset there).

    Parameters
    ----------
    ds : xarray.Dataset
        One model's run (``time``, s; ``dL``, m).
    start, duration : float, s

    Returns
    -------
    (float, float), m
    """
    t = np.asarray(ds["time"], dtype=float)
    dL = np.abs(np.asarray(ds["dL"], dtype=float))
    mid = start + 0.5 * duration
    first = (t >= start) & (t < mid)
    return float(np.max(dL[first])), float(np.max(dL[t >= mid]))


@dataclass(frozen=True)
class SmoothVsRamp:
    """Peak ``|dL|`` after each rate transition, ramp against smooth (all in m, s).

    Attributes
    ----------
    model : str
    ramp_peaks : (float, float), m
        After the start and after the end of the ramp.
    ramp_saturated : float, s
        Time the ramp's charge spent at ``q_max`` (sampled every ``sigma / 2``).
    sigma : (float, float), s
        The scenario's (the dissertation's) widths.
    smooth_peaks : (float, float), m
        Smooth profile at ``sigma``.
    smooth_saturated : float, s
        Time its charge spent at ``q_max``.
    sigmas : tuple of float, s
        The scanned widths (the same for both transitions).
    scan_peaks : tuple of (float, float), m
        Peaks at each scanned width.
    scan_saturated : tuple of float, s
        Time at ``q_max`` at each scanned width.
    sigma_min : (float, float), s
        Eq. 8.10 at the start and at the end length.
    best_sigma : (float or None, float or None), s
        The width that minimises each transition's peak among the scanned widths whose
        charge never saturated (None when all saturated).
    best_peaks : (float or None, float or None), m
    """

    model: str
    ramp_peaks: tuple
    ramp_saturated: float
    sigma: tuple
    smooth_peaks: tuple
    smooth_saturated: float
    sigmas: tuple
    scan_peaks: tuple
    scan_saturated: tuple
    sigma_min: tuple
    best_sigma: tuple
    best_peaks: tuple

    def to_dict(self):
        """Plain numbers and lists."""
        return {"model": self.model, "ramp_peaks": list(self.ramp_peaks),
                "ramp_saturated": self.ramp_saturated, "sigma": list(self.sigma),
                "smooth_peaks": list(self.smooth_peaks),
                "smooth_saturated": self.smooth_saturated, "sigmas": list(self.sigmas),
                "scan_peaks": [list(p) for p in self.scan_peaks],
                "scan_saturated": list(self.scan_saturated),
                "sigma_min": list(self.sigma_min), "best_sigma": list(self.best_sigma),
                "best_peaks": list(self.best_peaks)}


#: default widths scanned by :func:`smooth_vs_ramp`, s
SIGMAS = (2.0, 4.0, 6.0, 8.0, 11.0, 15.0, 25.0, 50.0, 100.0, 200.0, 400.0, 800.0, 1600.0)


def _saturated_time(ds):
    t = np.asarray(ds["time"], dtype=float)
    s = np.asarray(ds["saturated"], dtype=float)
    # a sample at q_max stands for the interval up to the next sample
    return float(np.sum(s[:-1] * np.diff(t)))


def smooth_vs_ramp(scenario="radial-expand-smooth", *, sigmas=SIGMAS, model="nonlinear"):
    """Peak ``|dL|`` after each transition: the ramp, the smooth profile, a scan of sigma.

    The scenario must use a smooth profile; its ramp twin has the same ``L0``, ``L1``,
    ``start`` and ``duration`` (so the same plateau rate up to the transitions). The
    charge limit ``control.q_max`` of the scenario applies to every run.

    Parameters
    ----------
    scenario : Scenario or str
    sigmas : sequence of float, s
        Widths to scan, each used for both transitions; ``32 sigma`` must fit in half
        the manoeuvre.
    model : {"linear", "nonlinear"}

    Returns
    -------
    SmoothVsRamp
    """
    from .profiles import from_scenario, sigma_min
    from .scenario import load_scenario
    from .simulation import simulate

    scenario = load_scenario(scenario)
    check_choice("model", model, ("linear", "nonlinear"))
    prof = from_scenario(scenario)
    if prof.kind != "smooth":
        raise ScenarioError("reference.kind", "smooth_vs_ramp needs a smooth profile",
                            prof.kind)
    try:
        sigmas = tuple(float(s) for s in sigmas)
    except (TypeError, ValueError):
        raise ScenarioError("sigmas", "expected a sequence of widths in s", sigmas) from None
    limit = prof.duration / (4.0 * 16.0)
    for s in sigmas:
        if not 0.0 < s <= limit:
            raise ScenarioError("sigmas", f"each width must be in (0, {limit:g}] s so that "
                                "both transitions fit in the manoeuvre", s)
    q_max = scenario.control.get("q_max")
    if q_max is None:
        raise ScenarioError("control.q_max", "smooth_vs_ramp judges sigma against the "
                            "charge limit; set one")

    # the charge peaks within about sigma of each transition centre: sample at
    # sigma / 2 so that no saturated interval falls between samples
    dt = 0.5 * min(sigmas + tuple(prof.sigma))
    samples = int(math.ceil(scenario.simulation.duration / dt)) + 1

    def run(changes, remove=()):
        changes = dict(changes, **{"simulation.samples": samples})
        ds = simulate(scenario.replace(changes, remove=remove), model=model)
        return transition_peaks(ds, prof.start, prof.duration), _saturated_time(ds)

    ramp, ramp_sat = run({"reference.kind": "ramp"}, remove=["reference.sigma"])
    smooth, smooth_sat = run({})
    scan = [run({"reference.sigma": [s, s]}) for s in sigmas]
    peaks = tuple(p for p, _ in scan)
    sat = tuple(s for _, s in scan)
    best_sigma, best_peaks = [], []
    for side in (0, 1):
        ok = [(peaks[i][side], sigmas[i]) for i in range(len(sigmas)) if sat[i] == 0.0]
        p, s = min(ok) if ok else (None, None)
        best_sigma.append(s)
        best_peaks.append(p)
    m1, m2 = scenario.craft.mass
    omega = scenario.orbit.omega
    smin = tuple(sigma_min(prof.rate, L, m1, m2, omega, q_max) for L in (prof.L0, prof.L1))
    return SmoothVsRamp(model, ramp, ramp_sat, tuple(prof.sigma), smooth, smooth_sat,
                        sigmas, peaks,
                        sat, smin, tuple(best_sigma), tuple(best_peaks))
