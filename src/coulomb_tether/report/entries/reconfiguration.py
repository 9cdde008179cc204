"""Report entries of the reconfiguration chapters: 6 (orbit-radial), 8 (smooth rate
transitions) and 9 (along-track, orbit-normal).

Every quoted number of the chapters is a row whose verdict an agreement rule computes;
the rows are built by the ``row_*`` functions from the computed numbers alone, so that a
test can hand them a wrong number and see the rule refuse it.
"""

import math
import warnings
from functools import lru_cache

import numpy as np

from ...analysis import analyze
from ...configurations import along_track, orbit_normal, radial
from ...control import allocate_charges, reference_charge
from ...dynamics import layout as P
from ...dynamics.problem import build
from ...figures import new_figure
from ...figures.reconfiguration import charge, separation_rate, tracking, transition
from ...figures.stability import hurwitz_region as draw_region
from ...figures.stability import rate_bounds
from ...figures.timeseries import plot_variable
from ...profiles import HALF_WIDTH, Profile, from_scenario, sigma_min
from ...scenario import load_scenario
from ...simulation import simulate
from ...stability.reconfiguration import (KULLA, certify, frozen_char_poly, hurwitz_interval,
                                          hurwitz_region, rosenbrock_interval)
from ...stability.routh import hurwitz
from ..registry import Abs, Digits, Figure, NoneOf, Rel, Row, Section, Within, entry

DAY = 86400.0  #: s
#: Table 8.1's Coulomb constant, N m^2/C^2 (the dissertation's sigma_min uses it)
K_C_TABLE = 8.99e9
#: |k| window (1/rad) of the Hurwitz-range scan; wider than every plotted region
K_WINDOW = 2.0


# ---------------------------------------------------------------------------
# Gains as functions of the damping factor alpha (Eq. 6.15-6.16, Sec. 9.3)
# ---------------------------------------------------------------------------

def radial_gains(c1):
    """``alpha -> {"C1", "C2"}`` at fixed ``C1~`` (Eq. 6.15-6.16)."""
    return lambda a: dict(zip(("C1", "C2"), radial.design_gains(c1, a)))


def along_gains(alpha):
    """Along-track gains of Sec. 9.3.1: ``C1~ = 2.97``, ``C2~ = alpha sqrt(C1~)``,
    ``K1~ = 6``, ``K2~ = 2``."""
    c1, c2 = along_track.design_gains(2.97, alpha)
    return {"C1": c1, "C2": c2, "K1": 6.0, "K2": 2.0}


def normal_gains(alpha):
    """Orbit-normal gains of Sec. 9.3.2: ``K1~ = 2.7``, ``K2~ = 5``,
    ``K3~ = alpha sqrt(K1~ - 1)`` (Eq. 5.32; the section's ``sqrt(K1~)`` is a slip),
    ``C1~ = 0``, ``C2~ = 2 sqrt(3)``."""
    k1, k3 = orbit_normal.design_gains(2.7, alpha)
    return {"C1": 0.0, "C2": 2.0 * math.sqrt(3.0), "K1": k1, "K2": 5.0, "K3": k3}


def printed_normal_gains(alpha):
    """:func:`normal_gains` with Sec. 9.3.2's printed scaling ``K3~ = alpha sqrt(K1~)``."""
    return {**normal_gains(alpha), "K3": alpha * math.sqrt(2.7)}


# ---------------------------------------------------------------------------
# Computations shared by the entries
# ---------------------------------------------------------------------------

def _boundary(ok, direction, step=0.02, xtol=1e-7):
    """First ``k`` from 0 in ``direction`` where the frozen verdict ``ok`` fails.

    Scans in ``step`` up to :data:`K_WINDOW`, then bisects the bracket; ``None``
    when ``ok`` holds over the whole window.
    """
    prev = 0.0
    while abs(prev) < K_WINDOW:
        cur = prev + direction * step
        if not ok(cur):
            lo, hi = prev, cur
            while abs(hi - lo) > xtol:
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if ok(mid) else (lo, mid)
            return 0.5 * (lo + hi)
        prev = cur
    return None


def k_range(config, g_fn, alpha):
    """``(lo, hi, width)`` of the Hurwitz interval of ``k`` around 0 at ``alpha``.

    The width counts an unbounded side up to :data:`K_WINDOW`, so that where expansion
    has no bound the widest range is the one with the furthest contraction bound.
    """
    g = g_fn(float(alpha))

    def ok(k):
        return hurwitz(frozen_char_poly(config, g, k))

    lo, hi = _boundary(ok, -1.0), _boundary(ok, +1.0)
    width = (K_WINDOW if hi is None else hi) - (-K_WINDOW if lo is None else lo)
    return lo, hi, width


def best_alpha(config, g_fn, alphas):
    """The ``alpha`` of widest Hurwitz ``k`` range: grid maximum, refined to 1e-4.

    Returns
    -------
    (float, numpy.ndarray)
        ``alpha*`` and the widths on the grid.
    """
    from scipy.optimize import minimize_scalar

    widths = np.array([k_range(config, g_fn, a)[2] for a in alphas])
    i = int(np.argmax(widths))
    a, b = alphas[max(i - 1, 0)], alphas[min(i + 1, len(alphas) - 1)]
    res = minimize_scalar(lambda x: -k_range(config, g_fn, x)[2], bounds=(a, b),
                          method="bounded", options={"xatol": 1e-4})
    return float(res.x), widths


@lru_cache(maxsize=None)
def run(name, overrides=()):
    """``(scenario, dataset, warnings)`` of a built-in scenario (both models), cached.

    Parameters
    ----------
    name : str
    overrides : tuple of (key, value)
        :meth:`Scenario.replace` items.
    """
    scn = load_scenario(name)
    if overrides:
        scn = scn.replace(dict(overrides))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ds = simulate(scn)
    return scn, ds, tuple(str(w.message) for w in caught)


def reference_q1(scn, ds):
    """Charge of craft 1 (C) that carries the controller's reference product at each
    sample (Eq. 6.5; with the feed-forward of Eq. 8.11 when the scenario has it)."""
    problem = build(scn)
    L, _, Ldd = from_scenario(scn).evaluate(np.asarray(ds.time, dtype=float))
    omega, l0 = problem.omega, problem.l0
    # the compiled law itself, run as Python on the arrays (nondimensional: L0, Omega)
    Q = problem.q0 * reference_charge.py_func(L / l0, Ldd / (omega**2 * l0),
                                              problem.p[P.Q_REF],
                                              bool(scn.reference.feedforward))
    return allocate_charges(Q)[0]


def certified_margin(cert):
    """How far (1/rad) the profile's ``k`` range lies inside the Rosenbrock interval.

    Positive exactly when the certificate holds (an unbounded side counts as
    infinitely far); ``-inf`` when the gains have no interval.
    """
    d = cert if isinstance(cert, dict) else cert.to_dict()
    if d["rosenbrock_k"] is None:
        return -math.inf
    (rlo, rhi), (plo, phi) = d["rosenbrock_k"], d["profile_k"]
    return min(math.inf if rlo is None else plo - rlo, math.inf if rhi is None else rhi - phi)


def rate_convergence(t, L, L_ref_rate, t_end, threshold):
    """Time (s) from which ``|L_dot - L_dot_ref| <= threshold |K_L|`` up to ``t_end``.

    ``t_end`` (the end corner of the ramp) is returned when the rate never settles.
    """
    rate = separation_rate(t, L)
    K = float(np.max(np.abs(L_ref_rate)))
    inside = t < t_end
    bad = np.nonzero((np.abs(rate - L_ref_rate) > threshold * K) & inside)[0]
    return float(t[bad[-1] + 1]) if bad.size else float(t[0])


def rate_threshold_at(t, L, L_ref_rate, t_end, at):
    """The smallest threshold (fraction of ``|K_L|``) met from ``at`` (s) to ``t_end``."""
    rate = separation_rate(t, L)
    K = float(np.max(np.abs(L_ref_rate)))
    window = (t >= at) & (t < t_end)
    return float(np.max(np.abs(rate - L_ref_rate)[window]) / K)


def peak_after(ds, var, t0, span, model="nonlinear"):
    """``max |ds[var]|`` of ``model`` over ``[t0, t0 + span)`` (s)."""
    t = np.asarray(ds.time, dtype=float)
    window = (t >= t0) & (t < t0 + span)
    return float(np.max(np.abs(np.asarray(ds[var].sel(model=model))[window])))


# ---------------------------------------------------------------------------
# Rows of the quoted numbers (each a function of computed numbers only)
# ---------------------------------------------------------------------------

def row_rate(value):
    """``L'_ref = 0.88``: 10 m in 1.8 days per radian of orbit (m/rad)."""
    return Row("L'_ref of the 10 m / 1.8 day ramp (Sec. 6.4, 9.4)", "0.88",
               f"{value:.5f} m/rad", Digits("m/rad"), "0.88", value,
               "L_dot_ref / Omega from the scenario's profile; primes are d/d(Omega t), "
               "so the value is a length per radian")


def row_alpha(label, quoted, value, widths_note):
    """``alpha`` "chosen for the maximum range of k"."""
    return Row(f"{label}: alpha of the widest Hurwitz k range", quoted,
               f"{value:.4f}", Abs(0.05, why="half the 0.1 step of the quoted alpha"),
               float(quoted), value, widths_note)


def row_unbounded(c1, hi):
    """"No bound on k when expanding for C1~ > 10": ``hi`` is the upper Hurwitz
    bound (1/rad), ``inf`` where :func:`hurwitz_interval` finds none."""
    if c1 > 10:
        return Row(f"C1~ = {c1:g}: upper Hurwitz bound of k (expansion)",
                   "none (C1~ > 10)", "none" if math.isinf(hi) else f"{hi:.4f} /rad",
                   Within(lo=math.inf, why="unbounded: no root of the Routh column beyond"),
                   None, hi, "symbolic Routh column of the frozen polynomial (Eq. 6.18)")
    return Row(f"C1~ = {c1:g}: upper Hurwitz bound of k (expansion)",
               "bounded (only C1~ > 10 is unbounded)",
               "none" if math.isinf(hi) else f"{hi:.4f} /rad",
               Within(hi=float(np.finfo(float).max), why="a finite bound"), None, hi,
               "symbolic Routh column of the frozen polynomial (Eq. 6.18)")


def row_psi_order(label, value):
    """The psi offset "of order 1e-2 rad" (|value| in rad)."""
    return Row(label, "of order 1e-2 rad", f"{value:.4g} rad",
               Within(1e-3, 1e-1, "rad", "'of order': within a factor 10"), None,
               abs(value))


def row_psi_sim(simulated, predicted, window):
    """Simulated mean psi during the ramp against the closed form -2k/3 over the
    same window (rad)."""
    return Row("radial expansion: mean psi during the ramp against -2k/3",
               "(closed form of Eq. 6.14 at L''_ref = 0)",
               f"simulated {simulated:.5f} rad, -2k/3 averaged {predicted:.5f} rad",
               Rel(0.1, "the quasi-steady offset drifts with k and carries the decaying "
                   "transient"), predicted, simulated,
               f"nonlinear run, window {window}")


def row_rate_convergence(t_days, threshold, thr_12):
    """"L' converges to L'_ref within 1.2 days" (computed time in days)."""
    return Row("radial expansion: L_dot reaches L_dot_ref (Fig. 6.6b)", "within 1.2 days",
               f"{t_days:.3f} days (|L_dot - L_dot_ref| <= {100 * threshold:g} % of K_L "
               "from then on, both models)", Within(hi=1.2, unit="days"), None, t_days,
               f"the dissertation states no criterion; {100 * threshold:g} % is assumed "
               f"(as for Fig. 4.5). The quoted 1.2 days corresponds to "
               f"{100 * thr_12:.1f} % of K_L")


def row_sigma_min(which, quoted, value, note):
    """``sigma_min`` of Eq. 8.10 (s)."""
    return Row(f"sigma_min at the {which} transition (Eq. 8.10)", f"{quoted} s",
               f"{value:.6g} s", Digits("s"), quoted, value,
               "K_L = 10 m / 1.8 days, q_max = 5 uC, k_c = 8.99e9 N m^2/C^2 of Table 8.1 "
               f"(truncated, not rounded, to the quoted digits: "
               f"{math.trunc(value * 10**_decimals(quoted)) / 10**_decimals(quoted):g}); "
               + note)


def _decimals(quoted):
    return len(quoted.split(".")[1]) if "." in quoted else 0


def row_sigma_ratio(ratio):
    """sigma = 15, 25 s "more than twice the minimum": the smaller ratio."""
    return Row("sigma / sigma_min of the transitions (Sec. 8.4)", "more than twice",
               f"{ratio:.3f} (smaller of the two)", Within(lo=2.0), None, ratio,
               "sigma = 15 s and 25 s against the computed minima")


def row_gain(label, quoted, value):
    """A gain of Sec. 9.3 (nondimensional)."""
    return Row(label, quoted, f"{value:.5g}", Digits(), quoted, value)


def row_certified(label, margin, text):
    """Certified: the profile's k range inside the Rosenbrock interval (1/rad)."""
    return Row(f"{label}: stability certificate", "stable within the established bounds",
               text, Within(lo=1e-9, unit="/rad", why="the profile's k strictly inside the "
                            "Rosenbrock interval: positive margin"), None, margin,
               "margin = distance of the profile's L'_ref/L_ref range from the nearest "
               "Rosenbrock bound (Eq. 6.19)")


def row_saturated(count, total):
    """Saturated samples of radial-expand-smooth (q_max = 5 uC): none expected."""
    return Row("radial-expand-smooth: samples at the charge limit", "none (sigma >= 2 sigma_min)",
               f"{count} of {total}", NoneOf(total, "samples (both models) with the charge "
                                            "clipped to q_max = 5 uC"), None, count)


def row_oscillation(ratio, detail):
    """"The smooth transition removes the oscillations": peak |dL| after a transition,
    smooth over ramp (the larger of the two transitions)."""
    return Row("smooth / ramp peak |dL| after the transitions (Sec. 8.4)",
               "oscillations removed (significantly reduced)", f"{ratio:.3f}",
               Within(hi=0.1, why="'removed': the smooth peak at most 10 % of the ramp's"),
               None, ratio, detail)


def row_follows(label, diff, reason):
    """The nonlinear run "closely follows" the linear one (largest relative difference)."""
    return Row(f"{label}: nonlinear follows linear", "closely",
               f"max |nl - lin| / max |lin| = {diff:.3g}",
               Within(hi=0.02, why="2 % of a panel's range is about a line width"), None,
               diff, reason)


# ---------------------------------------------------------------------------
# Chapter 6: stability regions and rate bounds
# ---------------------------------------------------------------------------

def _alphas(ctx, hi=3.0):
    return np.arange(0.2, hi + 1e-9, 0.02 if ctx.full else 0.1)


def _region_grid(ctx, k_lim, a_hi=3.0):
    n = 201 if ctx.full else 61
    return np.linspace(-k_lim, k_lim, n), np.linspace(0.2, a_hi, 141 if ctx.full else 29)


@entry("fig-6.3", title="Fig. 6.3: Hurwitz regions in (k, alpha), C1~ = 10, 12, 14",
       chapter=6, order=10)
def hurwitz_regions(ctx):
    fig, axes = new_figure(1, 3, width=12, height=3.8)
    k, alpha = _region_grid(ctx, 1.5)
    rows = []
    for ax, c1 in zip(axes[0], (10.0, 12.0, 14.0)):
        mask = hurwitz_region(radial, radial_gains(c1), k, alpha)
        draw_region(k, alpha, mask, ax=ax, title=f"C1~ = {c1:g}")
    for c1, quoted in ((12.0, "1.4"), (14.0, "0.9")):
        a_star, widths = best_alpha(radial, radial_gains(c1), _alphas(ctx))
        lo = k_range(radial, radial_gains(c1), a_star)[0]
        rows.append(row_alpha(f"C1~ = {c1:g}", quoted, a_star,
                              f"k range scanned to |k| = {K_WINDOW:g}/rad on alpha in "
                              f"[0.2, 3] (step {0.02 if ctx.full else 0.1}), refined; "
                              f"contraction bound there {lo:.4f}/rad"))
    for c1 in (10.0, 12.0, 14.0):
        g = radial_gains(c1)(1.4 if c1 != 14.0 else 0.9)
        hi = hurwitz_interval(radial, g)[1]
        rows.append(row_unbounded(c1, math.inf if hi is None else hi))
    return Section(figures=[Figure("Fig. 6.3", "Shaded: frozen Eq. 6.18 Hurwitz "
                                   "(C2~ = alpha sqrt(C1~ - 9)); a, b, c for C1~ = 10, 12, "
                                   "14.", fig)], rows=rows)


def _bounds_panel(ax, config, g, scenarios, title):
    hk, rk = hurwitz_interval(config, g), rosenbrock_interval(config, g)
    rate_bounds(hk, rk, ax=ax, kulla=KULLA if config is radial else None, title=title)
    for name in scenarios:
        scn = load_scenario(name)
        prof = from_scenario(scn)
        t = np.linspace(prof.start, prof.start + prof.duration, 400)
        L, Ld, _ = prof.evaluate(t)
        ax.plot(L, Ld / scn.orbit.omega, lw=2.0, label=name)
    ax.set_xlim(0.0, 50.0)
    ax.legend(fontsize="x-small", loc="best")
    return hk, rk


@entry("fig-6.4", title="Fig. 6.4: Hurwitz, Rosenbrock and Kulla bounds on (L_ref, L'_ref)",
       chapter=6, order=11)
def radial_rate_bounds(ctx):
    fig, axes = new_figure(1, 2, width=11, height=4.2)
    text = []
    for ax, (c1, a, names) in zip(axes[0], (
            (12.0, 1.4, ("radial-expand", "radial-contract")),
            (14.0, 0.9, ("radial-expand-c14", "radial-contract-c14")))):
        hk, rk = _bounds_panel(ax, radial, radial_gains(c1)(a), names,
                               f"C1~ = {c1:g}, alpha = {a:g}")
        text.append(f"C1~ = {c1:g}, alpha = {a:g}: Hurwitz k in {_pair(hk)}, Rosenbrock "
                    f"k in {_pair(rk)} per rad; Kulla {KULLA:g}")
    scn = load_scenario("radial-expand")
    rate = from_scenario(scn).rate / scn.orbit.omega
    rows = [row_rate(rate)]
    return Section(figures=[Figure("Fig. 6.4", "Feasible (L_ref, L'_ref): Routh-Hurwitz "
                                   "(blue) and Rosenbrock (green) cones, Kulla's limit "
                                   "(dashed), with the manoeuvres of Figs. 6.5-6.9 "
                                   "(thick lines).", fig)], rows=rows,
                   text="<p>" + "; ".join(text) + ".</p>")


def _pair(v):
    if v is None:
        return "none"
    return "(" + ", ".join("unbounded" if x is None else f"{x:.4f}" for x in v) + ")"


# ---------------------------------------------------------------------------
# Simulations (chapters 6, 8, 9)
# ---------------------------------------------------------------------------

def _stacked_figure(ds, variables):
    """One panel per variable (states or thrusts), linear and nonlinear, shared time."""
    fig, axes = new_figure(len(variables), 1, sharex=True)
    for ax, var in zip(axes[:, 0], variables):
        plot_variable(ds, var, ax=ax)
    axes[0, 0].legend(fontsize="small")
    return fig


def _charge_figure(scn, ds):
    fig, axes = new_figure(1, 1, height=3.2)
    q_max = scn.control.get("q_max", None)
    charge(ds, reference_q1(scn, ds), ax=axes[0, 0], q_max=q_max)
    return fig


def _tracking_figure(ds):
    fig, axes = new_figure(2, 1, sharex=True)
    tracking(ds, ax=axes[0, 0])
    tracking(ds, ax=axes[1, 0], rate=True)
    return fig


def _difference(ds, states):
    nl, lin = ds.sel(model="nonlinear"), ds.sel(model="linear")
    return max(float(np.abs(nl[v] - lin[v]).max() / np.abs(lin[v]).max())
               for v in states if float(np.abs(lin[v]).max()) > 0)


def _follows_row(name, label, ds, states):
    diff = _difference(ds, states)
    scn = load_scenario(name)
    init = scn.to_dict()["initial"]
    angles = {k: v for k, v in init.items() if k != "dL" and v != 0.0}
    lin = ds.sel(model="linear")
    # the size of the dropped second-order terms in the dL equation (L angle'^2 and
    # the like) against the plotted dL
    scale = float(np.max(np.asarray(ds.L_ref))) * max(
        float(np.abs(lin[a]).max())**2 for a in _STATES[scn.configuration][1:]) \
        / float(np.abs(lin.dL).max())
    reason = (f"largest over {', '.join(states)}; second-order scale max(L_ref) "
              f"max|angle|^2 / max|dL| = {scale:.3g}")
    if angles:
        # rerun with the initial angles halved: a difference second order in them
        # falls to a quarter, one first order to a half
        _, ds_half, _ = run(name, tuple((f"initial.{k}", 0.5 * v) for k, v in angles.items()))
        _, ds_zero, _ = run(name, tuple((f"initial.{k}", 0.0) for k in angles))
        reason += (f"; with the initial angles ({', '.join(angles)}) halved it is "
                   f"{_difference(ds_half, states):.3g}, with them zero "
                   f"{_difference(ds_zero, states):.3g}")
    else:
        reason += "; from zero initial errors the angles are the manoeuvre's own forced response"
    return row_follows(label, diff, reason)


def _certificate_row(label, scn):
    d = analyze(scn).to_dict()
    margin = certified_margin(d)
    text = (f"certified = {d['certified']}: profile k in {_pair(d['profile_k'])}, "
            f"Rosenbrock {_pair(d['rosenbrock_k'])}, Hurwitz {_pair(d['hurwitz_k'])} /rad")
    return row_certified(label, margin, text)


_STATES = {"radial": ("dL", "psi", "theta"), "along-track": ("dL", "psi", "phi"),
           "orbit-normal": ("dL", "theta", "phi")}
_COUPLED = {"radial": ("dL", "psi"), "along-track": ("dL", "psi", "phi"),
            "orbit-normal": ("dL", "theta", "phi")}
_THRUST = {"along-track": ("F1", "F3"), "orbit-normal": ("F1", "F2")}


def _simulation(name, fig_label, what):
    scn, ds, caught = run(name)
    states = _STATES[scn.configuration]
    figs = [Figure(f"{fig_label}a", f"{what}: dL and the angles, linear (solid) and "
                   "nonlinear (dashed).", _stacked_figure(ds, states)),
            Figure(f"{fig_label}b", "Charge q1 (both models) and the charge that carries "
                   "the reference product at each instant (dotted).",
                   _charge_figure(scn, ds))]
    if scn.configuration in _THRUST:
        th = _THRUST[scn.configuration]
        figs.append(Figure(f"{fig_label}c", f"Thrusts {', '.join(th)} of craft 1 along "
                           "its body axes (craft 2: the opposite).",
                           _stacked_figure(ds, th)))
    rows = [_certificate_row(name, scn),
            _follows_row(name, name, ds, _COUPLED[scn.configuration])]
    return scn, ds, Section(figures=figs, rows=rows, warnings=list(caught))


@entry("fig-6.5", title="Fig. 6.5: radial expansion 25 -> 35 m, C1~ = 12, alpha = 1.4",
       chapter=6, order=20)
def radial_expand(ctx):
    scn, ds, sec = _simulation("radial-expand", "Fig. 6.5", "Expansion 25 -> 35 m in "
                               "1.8 days")
    prof = from_scenario(scn)
    omega = scn.orbit.omega
    k0 = prof.rate / omega / prof.L0
    closed = -2.0 * k0 / 3.0
    t = np.asarray(ds.time, dtype=float)
    # the second half of the ramp: the initial transient has decayed to a few per cent
    window = (t >= 0.9 * DAY) & (t < prof.start + prof.duration)
    k_t = np.asarray(ds.L_ref_rate)[window] / omega / np.asarray(ds.L_ref)[window]
    predicted = float(np.mean(-2.0 * k_t / 3.0))
    simulated = float(np.mean(np.asarray(ds.psi.sel(model="nonlinear"))[window]))
    sec.rows += [
        row_psi_order("radial expansion: psi offset -2k/3 at L_ref = 25 m (Eq. 6.14)",
                      closed),
        row_psi_order("radial expansion: simulated mean psi during the ramp", simulated),
        row_psi_sim(simulated, predicted, "0.9-1.8 days"),
    ]
    return sec


@entry("fig-6.6", title="Fig. 6.6: radial expansion, L against L_ref and L_dot against "
       "L_dot_ref", chapter=6, order=21)
def radial_expand_tracking(ctx):
    scn, ds, caught = run("radial-expand")
    prof = from_scenario(scn)
    t = np.asarray(ds.time, dtype=float)
    t_end = prof.start + prof.duration
    threshold = 0.05
    times = [rate_convergence(t, np.asarray(ds.L.sel(model=m)), np.asarray(ds.L_ref_rate),
                              t_end, threshold) for m in ("linear", "nonlinear")]
    thr = max(rate_threshold_at(t, np.asarray(ds.L.sel(model=m)),
                                np.asarray(ds.L_ref_rate), t_end, 1.2 * DAY)
              for m in ("linear", "nonlinear"))
    rows = [row_rate_convergence(max(times) / DAY, threshold, thr)]
    return Section(figures=[Figure("Fig. 6.6", "(a) L against L_ref; (b) L_dot (central "
                                   "differences of the sampled L) against L_dot_ref.",
                                   _tracking_figure(ds))], rows=rows,
                   warnings=list(caught))


@entry("fig-6.7", title="Fig. 6.7: radial contraction 25 -> 15 m, C1~ = 12, alpha = 1.4",
       chapter=6, order=22)
def radial_contract(ctx):
    return _simulation("radial-contract", "Fig. 6.7", "Contraction 25 -> 15 m in 1.8 days")[2]


@entry("fig-6.8", title="Fig. 6.8: radial expansion 25 -> 35 m, C1~ = 14, alpha = 0.9",
       chapter=6, order=23)
def radial_expand_c14(ctx):
    return _simulation("radial-expand-c14", "Fig. 6.8", "Expansion 25 -> 35 m")[2]


@entry("fig-6.9", title="Fig. 6.9: radial contraction 25 -> 15 m, C1~ = 14, alpha = 0.9",
       chapter=6, order=24)
def radial_contract_c14(ctx):
    return _simulation("radial-contract-c14", "Fig. 6.9", "Contraction 25 -> 15 m")[2]


# ---------------------------------------------------------------------------
# Chapter 8: the tanh transition
# ---------------------------------------------------------------------------

def unit_step(sigma=1.0):
    """A smooth profile whose rate is ``F(t; t0, sigma)`` around its start transition.

    ``K_L = 1`` m/s up to the profile's tiny end correction, so ``L'_ref / K_L`` is
    Eq. 8.1 and ``L''_ref / K_L`` Eq. 8.2 until the (far) end transition. Returns the
    profile and ``t0`` (s).
    """
    prof = Profile("smooth", 1.0, 1.0 + 1e4 * sigma, 0.0, 1e4 * sigma, (sigma, sigma))
    return prof, prof.times[0]


@entry("fig-8.1", title="Figs. 8.1-8.3: the tanh transition F(t) and its derivative",
       chapter=8, order=1)
def transition_function(ctx):
    sigma = 15.0
    prof, t0 = unit_step(sigma)
    t = t0 + sigma * np.linspace(-20.0, 20.0, 801)
    _, Ld, Ldd = prof.evaluate(t)
    F, dF = Ld / prof.rate, Ldd / prof.rate
    fig, axes = new_figure(1, 3, width=12, height=3.4)
    transition(t, 2.0 * F - 1.0, ax=axes[0, 0], t0=t0, sigma=sigma,
               ylabel=r"$\tanh((t - t_0)/\sigma)$ [-]", title="Fig. 8.1")
    transition(t, F, ax=axes[0, 1], t0=t0, sigma=sigma, ylabel=r"$F(t)$ [-]",
               title="Fig. 8.2")
    transition(t, dF, ax=axes[0, 2], t0=t0, sigma=sigma, ylabel=r"$\dot F(t)$ [1/s]",
               title="Fig. 8.3")
    _, Ld_at, Ldd_at = prof.evaluate(np.array([t0 - HALF_WIDTH * sigma, t0,
                                               t0 + HALF_WIDTH * sigma]))
    F_at, dF_at = Ld_at / prof.rate, Ldd_at / prof.rate
    t_peak = float(t[np.argmax(dF)])
    rows = [
        Row("F at t0 - 16 sigma and 1 - F at t0 + 16 sigma (Sec. 8.2)", "0 (rounded off)",
            f"{F_at[0]:.3g}, {1 - F_at[2]:.3g}", Abs(1e-13, why="'rounded off': below "
                                                     "1e-13 of the jump"),
            0.0, max(abs(F_at[0]), abs(1 - F_at[2])), "closed form (1 - tanh 16)/2 = "
            f"{(1 - math.tanh(16.0)) / 2:.3g}"),
        Row("F(t0): the point of inflection", "1/2", f"{F_at[1]:.15g}",
            Abs(1e-12), 0.5, F_at[1]),
        Row("peak of dF/dt (Eq. 8.2, 8.5)", "1 / (2 sigma) at t = t0",
            f"{dF_at[1]:.6g} 1/s at t - t0 = {t_peak - t0:.3g} s",
            Rel(1e-9), 1.0 / (2.0 * sigma), float(np.max(dF)),
            f"sigma = {sigma:g} s; grid peak at t0 to the {sigma * 40 / 800:g} s sample "
            "spacing"),
    ]
    return Section(figures=[Figure("Figs. 8.1-8.3", "tanh, the transition F(t) = (1 + "
                                   "tanh((t - t0)/sigma))/2 and dF/dt, from the smooth "
                                   "profile's rate and acceleration divided by K_L.", fig)],
                   rows=rows)


@entry("fig-8.4", title="Fig. 8.4: radial expansion with smooth rate transitions",
       chapter=8, order=4)
def smooth_expand(ctx):
    scn, ds, sec = _simulation("radial-expand-smooth", "Fig. 8.4", "Expansion 25 -> 35 m "
                               "with tanh transitions (sigma = 15, 25 s)")
    m1, m2 = scn.craft.mass
    prof = from_scenario(scn)
    omega, q_max = scn.orbit.omega, scn.control.q_max
    # Sec. 8.4 sizes sigma with K_L = 10 m / 1.8 days; the profile's plateau rate is
    # higher, since the transitions give up part of the manoeuvre time
    K_L = (prof.L1 - prof.L0) / prof.duration
    s_start = sigma_min(K_L, prof.L0, m1, m2, omega, q_max, k_c=K_C_TABLE)
    s_end = sigma_min(K_L, prof.L1, m1, m2, omega, q_max, k_c=K_C_TABLE)
    pkg = analyze(scn).to_dict()["sigma_min"]
    plateau = (f"the profile's plateau rate {prof.rate:.6g} m/s ({100 * (prof.rate / K_L - 1):.2f}"
               " % above) gives")
    sat = int(np.asarray(ds.saturated).sum())
    # the ramp of Fig. 6.5 from the same (zero) initial state: only the corners excite
    _, ramp, _ = run("radial-expand", (("initial.dL", 0.0), ("initial.psi", 0.0),
                                       ("initial.theta", 0.0)))
    t_end = prof.start + prof.duration
    span = 0.5 * DAY
    ratios = {where: peak_after(ds, "dL", t0, span) / peak_after(ramp, "dL", t0, span)
              for where, t0 in (("start", prof.start), ("end", t_end - 32 * prof.sigma[1]))}
    lam = np.roots(frozen_char_poly(radial, radial.gains(scn.to_dict()["control"]), 0.0))
    period = 2 * math.pi / (float(np.max(np.abs(lam.imag))) * omega)
    detail = (f"nonlinear runs from zero initial errors; peak |dL| over the half day after "
              f"each transition, smooth / ramp: start {ratios['start']:.3f}, end "
              f"{ratios['end']:.3f} (ramp peaks {peak_after(ramp, 'dL', prof.start, span):.3g}"
              f", {peak_after(ramp, 'dL', t_end - 32 * prof.sigma[1], span):.3g} m). Each "
              f"transition lasts 32 sigma = {32 * prof.sigma[0]:g}, {32 * prof.sigma[1]:g} s, "
              f"against a closed-loop period of {period:.0f} s: to the closed loop it is "
              "still a step of the rate, and the psi offset -2k/3 it switches on drives "
              "dL through the 2 L_ref psi' coupling")
    sec.rows += [
        row_sigma_min("start", "6.1905", s_start,
                      f"{plateau} {pkg['start']:.5g} s (package k_c, used below)"),
        row_sigma_min("end", "10.70", s_end, f"{plateau} {pkg['end']:.5g} s"),
        row_sigma_ratio(min(prof.sigma[0] / pkg["start"], prof.sigma[1] / pkg["end"])),
        row_saturated(sat, int(np.asarray(ds.saturated).size)),
        row_oscillation(max(ratios.values()), detail),
    ]
    return sec


@entry("fig-8.5", title="Fig. 8.5: smooth expansion, L against L_ref and L_dot against "
       "L_dot_ref", chapter=8, order=5)
def smooth_tracking(ctx):
    _, ds, caught = run("radial-expand-smooth")
    return Section(figures=[Figure("Fig. 8.5", "(a) L against L_ref; (b) L_dot against "
                                   "the smoothed L_dot_ref.", _tracking_figure(ds))],
                   warnings=list(caught))


# ---------------------------------------------------------------------------
# Chapter 9: along-track and orbit-normal
# ---------------------------------------------------------------------------

def _chapter9_region(ctx, config, g_fn, quoted, label, k_lim, a_hi, note=""):
    fig, axes = new_figure(1, 1, width=6, height=4)
    k, alpha = _region_grid(ctx, k_lim, a_hi)
    draw_region(k, alpha, hurwitz_region(config, g_fn, k, alpha), ax=axes[0, 0],
                title=label)
    a_star, _ = best_alpha(config, g_fn, _alphas(ctx, a_hi))
    lo, hi, _ = k_range(config, g_fn, a_star)
    q_lo, q_hi, _ = k_range(config, g_fn, float(quoted))
    row = row_alpha(label, quoted, a_star,
                    f"k range scanned to |k| = {K_WINDOW:g}/rad; at alpha* k in "
                    f"{_pair((lo, hi))}, at the quoted alpha = {quoted} k in "
                    f"{_pair((q_lo, q_hi))} /rad" + note)
    return fig, row


@entry("fig-9.1", title="Figs. 9.1-9.2: along-track Hurwitz region and rate bounds",
       chapter=9, order=1)
def along_track_bounds(ctx):
    fig, row = _chapter9_region(ctx, along_track, along_gains, "1.8",
                                "along-track (C1~ = 2.97, K1~ = 6)", 1.5, 3.0)
    fig2, axes = new_figure(1, 1, width=6, height=4.2)
    hk, rk = _bounds_panel(axes[0, 0], along_track, along_gains(1.8),
                           ("along-track-expand", "along-track-contract"), "alpha = 1.8")
    hi = hurwitz_interval(along_track, along_gains(1.8))[1]
    rows = [row,
            Row("along-track: upper Hurwitz bound of k (expansion)", "none (always stable)",
                "none" if hi is None else f"{hi:.4f} /rad",
                Within(lo=math.inf, why="unbounded: no root of the Routh column beyond"),
                None, math.inf if hi is None else hi, "alpha = 1.8"),
            row_gain("along-track C2~ = 1.8 sqrt(2.97) (Figs. 9.5-9.6)", "3.10",
                     along_gains(1.8)["C2"])]
    return Section(figures=[Figure("Fig. 9.1", "Frozen Eq. 9.21 Hurwitz (shaded), "
                                   "C2~ = alpha sqrt(C1~).", fig),
                            Figure("Fig. 9.2", "Routh-Hurwitz and Rosenbrock cones of "
                                   "(L_ref, L'_ref) at alpha = 1.8, with the manoeuvres.",
                                   fig2)], rows=rows,
                   text=f"<p>Hurwitz k in {_pair(hk)}, Rosenbrock k in {_pair(rk)} per "
                        "rad.</p>")


@entry("fig-9.3", title="Figs. 9.3-9.4: orbit-normal Hurwitz region and rate bounds",
       chapter=9, order=3)
def orbit_normal_bounds(ctx):
    # Sec. 9.3.2 prints K3~ = alpha sqrt(K1~); the captions' K3~ = 4.6938 is
    # 3.6 sqrt(K1~ - 1) (Eq. 5.32): the optimum in the printed scaling, for comparison
    a_printed, _ = best_alpha(orbit_normal, printed_normal_gains, _alphas(ctx, 6.0))
    fig, row = _chapter9_region(
        ctx, orbit_normal, normal_gains, "3.6", "orbit-normal (K1~ = 2.7, K2~ = 5)", 1.0,
        6.0, f". In Sec. 9.3.2's printed scaling K3~ = alpha sqrt(K1~) the widest range is "
        f"at alpha = {a_printed:.4f}, i.e. K3~ = {printed_normal_gains(a_printed)['K3']:.4f}"
        f" (the captions use K3~ = {normal_gains(3.6)['K3']:.4f})")
    fig2, axes = new_figure(1, 1, width=6, height=4.2)
    hk, rk = _bounds_panel(axes[0, 0], orbit_normal, normal_gains(3.6),
                           ("orbit-normal-expand", "orbit-normal-contract"), "alpha = 3.6")
    rows = [row, row_gain("orbit-normal K3~ = 3.6 sqrt(2.7 - 1) (Figs. 9.7-9.8)", "4.6938",
                          normal_gains(3.6)["K3"])]
    return Section(figures=[Figure("Fig. 9.3", "Frozen orbit-normal polynomial Hurwitz "
                                   "(shaded; Eq. 9.23 with its +4k^2), K3~ = alpha "
                                   "sqrt(K1~ - 1).", fig),
                            Figure("Fig. 9.4", "Routh-Hurwitz and Rosenbrock cones of "
                                   "(L_ref, L'_ref) at alpha = 3.6, with the manoeuvres.",
                                   fig2)], rows=rows,
                   text=f"<p>Hurwitz k in {_pair(hk)}, Rosenbrock k in {_pair(rk)} per "
                        "rad.</p>")


def _table_gains_rows():
    """Certificates of the chapter 5 gains that Tables 9.1 and 9.2 list."""
    rows = []
    for name, config, g, label in (
            ("along-track", along_track, {"C1": 2.97, "C2": 3.9637, "K1": 6.0, "K2": 2.0},
             "Table 9.1 gains (C2~ = 3.9637)"),
            ("orbit-normal", orbit_normal, {"C1": 0.0, "C2": 2 * math.sqrt(3.0), "K1": 2.7,
                                            "K2": 5.0, "K3": 3.2596},
             "Table 9.2 gains (K3~ = 3.2596)")):
        for kind in ("expand", "contract"):
            scn = load_scenario(f"{name}-{kind}")
            cert = certify(config, g, from_scenario(scn), scn.orbit.omega)
            d = cert.to_dict()
            rows.append(row_certified(
                f"{label}, {kind}", certified_margin(cert),
                f"certified = {d['certified']}: profile k in {_pair(d['profile_k'])}, "
                f"Rosenbrock {_pair(d['rosenbrock_k'])} /rad"))
    return rows


def _chapter9_simulation(name, fig_label, what, ctx, extra=False):
    _, _, sec = _simulation(name, fig_label, what)
    if extra:
        sec.rows += _table_gains_rows()
    return sec


@entry("fig-9.5", title="Fig. 9.5: along-track expansion 25 -> 35 m", chapter=9, order=5)
def along_expand(ctx):
    return _chapter9_simulation("along-track-expand", "Fig. 9.5", "Along-track expansion",
                                ctx, extra=True)


@entry("fig-9.6", title="Fig. 9.6: along-track contraction 25 -> 15 m", chapter=9, order=6)
def along_contract(ctx):
    return _chapter9_simulation("along-track-contract", "Fig. 9.6",
                                "Along-track contraction", ctx)


@entry("fig-9.7", title="Fig. 9.7: orbit-normal expansion 25 -> 35 m", chapter=9, order=7)
def normal_expand(ctx):
    return _chapter9_simulation("orbit-normal-expand", "Fig. 9.7", "Orbit-normal expansion",
                                ctx)


@entry("fig-9.8", title="Fig. 9.8: orbit-normal contraction 25 -> 15 m", chapter=9, order=8)
def normal_contract(ctx):
    return _chapter9_simulation("orbit-normal-contract", "Fig. 9.8",
                                "Orbit-normal contraction", ctx)
