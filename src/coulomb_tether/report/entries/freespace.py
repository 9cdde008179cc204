"""Report entries for chapter 3: free-space bang-bang reconfiguration (Figs. 3.3-3.8)."""

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ... import freespace as fs  # noqa: E402
from ...figures.freespace import plot_histories, plot_sweep, plot_voltage_map  # noqa: E402
from ..registry import (Abs, Digits, Figure, LineFit, Monotone, NoneOf, Row,  # noqa: E402
                        Section, Within, entry)

HOUR, DAY = 3600.0, 86400.0
EQUAL = dict(m1=50.0, m2=50.0, r1=0.5, r2=0.5)  # Table 3.1
GLUON = dict(m1=50.0, m2=1000.0, r1=0.5, r2=10.0)
TIMES = (1 * HOUR, 24 * HOUR)  # manoeuvre-time axis of the maps


def _grid(ctx):
    """(semi-analytic map points per axis, shooting points per axis)."""
    return (200, 12) if ctx.full else (60, 4)


def _maps(ctx, x_range, *, d0=None, increment=None, **kw):
    """Semi-analytic map and a coarser shooting map of the same panel."""
    n, ns = _grid(ctx)
    out = []
    for npts, method in ((n, "semi-analytic"), (ns, "shooting")):
        x = np.linspace(*x_range, npts)
        t = np.linspace(*TIMES, npts)
        if increment is None:
            out.append(fs.voltage_map(d0, t, d1=x, method=method, **kw))
        else:
            out.append(fs.voltage_map(x, t, increment=increment, method=method, **kw))
    semi, shoot = out
    # the shooting points again by the semi-analytic solver, for the agreement row
    xdim = "d1" if increment is None else "d0"
    if increment is None:
        check = fs.voltage_map(d0, shoot.duration.values, d1=shoot[xdim].values, **kw)
    else:
        check = fs.voltage_map(shoot[xdim].values, shoot.duration.values,
                               increment=increment, **kw)
    both = np.isfinite(shoot.voltage.values) & np.isfinite(check.voltage.values)
    rel = float(np.max(np.abs(shoot.voltage.values[both] / check.voltage.values[both] - 1)))\
        if both.any() else math.nan
    return semi, shoot, rel


def _failure_rows(label, panels):
    rows = []
    for name, semi, shoot, rel in panels:
        rows.append(Row(
            f"{label} {name}: unconverged points (semi-analytic / shooting)",
            "white patches (no converged shooting solution)",
            f"{semi.attrs['n_failed']} of {semi.voltage.size} / {shoot.attrs['n_failed']} "
            f"of {shoot.voltage.size}",
            NoneOf(semi.voltage.size, "semi-analytic points unconverged"), None,
            semi.attrs["n_failed"],
            "the dissertation's patches are solver failures: a solution exists at every "
            "point of these maps (d1 > d0, no overlap)"))
        rows.append(Row(
            f"{label} {name}: shooting vs semi-analytic voltage, max relative difference",
            "(not in the dissertation)", f"{rel:.1e}",
            Abs(1e-10, why="both solvers where both converge"), 0.0, rel))
    return rows


def _map_figure(panels, label, suptitle):
    fig, axs = plt.subplots(1, len(panels), figsize=(6.2 * len(panels), 4.8), squeeze=False)
    for ax, (name, semi, shoot, _) in zip(axs[0], panels):
        plot_voltage_map(semi, ax=ax, failed=shoot, title=name)
    fig.suptitle(suptitle, fontsize="medium")
    fig.tight_layout()
    return fig


@entry("fig-3.3", title="Bang-bang charging, equal masses 2 m to 3 m (Table 3.1, Fig. 3.3)",
       chapter=3, order=3.0)
def build_fig_3_3(ctx):
    days = (0.1, 0.25, 0.5, 0.75, 1.0)
    sols, hist = [], []
    for t in days:
        s = fs.solve_bangbang(2.0, 3.0, t * DAY, debye_length=100.0, **EQUAL)
        sols.append(s)
        hist.append(fs.replay(2.0, s.voltage, s.switch_time, t * DAY, debye_length=100.0,
                              n_points=801 if ctx.full else 201, **EQUAL))
    fig, axs = plt.subplots(1, 3, figsize=(15, 4.2))
    labels = [f"{t:g} day" for t in days]
    for ax, var, tag in zip(axs, ("voltage", "force", "x1"), "abc"):
        plot_histories(hist, var, ax=ax, labels=labels)
        ax.set_title(f"({tag})", fontsize="small")
    fig.tight_layout()
    v = [s.voltage for s in sols]
    t0 = [s.switch_time / (t * DAY) for s, t in zip(sols, days)]
    land = max(abs(float(h.d[-1]) - 3.0) for h in hist)
    rows = [
        Row("Table 3.1 equal-mass craft (m1, m2 kg; r1, r2 m), used by Figs. 3.3, 3.6",
            "50, 50; 0.5, 0.5", ", ".join(f"{EQUAL[k]:g}" for k in ("m1", "m2", "r1", "r2")),
            Digits(), ("50", "50", "0.5", "0.5"),
            [EQUAL[k] for k in ("m1", "m2", "r1", "r2")], "scenario freespace-equal-mass"),
        Row("Table 3.1 gluon-deputy craft (m1, m2 kg; r1, r2 m), used by Figs. 3.5-3.8",
            "50, 1000; 0.5, 10", ", ".join(f"{GLUON[k]:g}" for k in ("m1", "m2", "r1", "r2")),
            Digits(), ("50", "1000", "0.5", "10"),
            [GLUON[k] for k in ("m1", "m2", "r1", "r2")], "scenario freespace-gluon-deputy"),
        Row("Fig. 3.3: voltage as t_max grows from 0.1 to 1 day", "falls rapidly",
            f"{v[0]:.4g} V -> {v[-1]:.4g} V (V t_max is constant: ratio "
            f"{v[0] / v[-1]:.6f})", Monotone("decreasing", what="over the 5 manoeuvre times"),
            None, v, "'rapidly': as 1/t_max"),
        Row("Fig. 3.3: switch time as t_max grows", "increases",
            f"{sols[0].switch_time / 3600:.3f} h -> {sols[-1].switch_time / 3600:.3f} h "
            f"(t0/t_max = {t0[0]:.4f} at every t_max)",
            Monotone("increasing", what="over the 5 manoeuvre times"), None,
            [s.switch_time for s in sols]),
        Row("Fig. 3.3: replay (solve_ivp DOP853, rtol 1e-12) ends at 3 m", "3 m",
            f"|d(t_max) - 3 m| <= {land:.1e} m",
            Abs(5e-10, "m", "replay at rtol 1e-12"), 0.0, land),
    ]
    text = (
        "<p>Eq. 3.8 with the bang-bang law of Eq. 3.9 and both craft at the same voltage "
        "magnitude. The semi-analytic solver uses the energy integral of each "
        "constant-voltage phase: starting and ending at rest fixes the switch separation "
        "independently of V, and the phase times are quadratures scaling as 1/V, so V and "
        "t0 follow without iteration. Because V enters Eq. 3.8 only through "
        "V<sup>2</sup>/t<sub>max</sub><sup>2</sup> after scaling time, V t<sub>max</sub> "
        "and t0/t<sub>max</sub> are constant at fixed geometry: the voltage falls as "
        "1/t<sub>max</sub> and the switch time grows in proportion.</p>"
        "<p>Eq. 3.11 (the shooting initial guess) is dimensionally inconsistent as "
        "printed (it multiplies by t<sub>max</sub><sup>2</sup> and has no mass); the code "
        "uses V<sub>1</sub>V<sub>2</sub> = 4 m<sub>1</sub>(x&#772;<sub>1</sub> - "
        "x<sub>1</sub>) k<sub>c</sub> d&#772;<sup>2</sup> / (r<sub>1</sub> r<sub>2</sub> "
        "t<sub>max</sub><sup>2</sup> e<sup>-d&#772;/&lambda;<sub>d</sub></sup>), which is "
        "exact in the limit of small increments.</p>"
    )
    return Section(
        figures=[Figure("Fig. 3.3", "Equal masses, 2 m to 3 m, lambda_d = 100 m, manoeuvre "
                        "times 0.1 to 1 day: (a) voltage of craft 1, (b) Coulomb force "
                        "(positive repulsive), (c) position of craft 1.", fig)],
        rows=rows, text=text)


@entry("fig-3.5", title="Switch time and voltage against the increase in separation, "
       "gluon-deputy, 1 h (Fig. 3.5)", chapter=3, order=5.0)
def build_fig_3_5(ctx):
    n = 400 if ctx.full else 120
    d1 = 15.0 + np.geomspace(1e-3, 25.0, n)
    ds = fs.voltage_map(15.0, [HOUR], d1=d1, debye_length=100.0, **GLUON)
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.2))
    plot_sweep(ds, "switch_time", ax=axs[0])
    plot_sweep(ds, "voltage", ax=axs[1])
    axs[0].axhline(0.5, color="k", lw=0.5, ls="--")
    axs[0].set_title("(a)", fontsize="small")
    axs[1].set_title("(b)", fontsize="small")
    fig.tight_layout()
    t0 = ds.switch_time.isel(duration=0).values / HOUR
    v = ds.voltage.isel(duration=0).values
    # linearity of V in the increase over the upper half of the range
    sel = d1 - 15.0 > 5.0
    coef = np.polyfit(d1[sel], v[sel], 1)
    lin_err = float(np.max(np.abs(np.polyval(coef, d1[sel]) / v[sel] - 1)))
    rows = [
        Row("Fig. 3.5(a): switch time for small increments", "approaches 0.5 h",
            f"{t0[0]:.5f} h at +{d1[0] - 15:.0e} m",
            Abs(1e-4, "h", "the switch moves by O(increment / d0) = 7e-5 of t_max"), 0.5,
            t0[0]),
        Row("Fig. 3.5(a): switch time as the final separation grows",
            "decreases towards 0 (a pulse)", f"{t0[-1]:.3f} h at +25 m",
            Monotone("decreasing", what=f"of the {len(t0)}-point sweep"), None, t0),
        Row("Fig. 3.5(b): voltage against the increase", "more or less linear",
            f"{v[sel][0]:.4g} V to {v[-1]:.4g} V over +5..+25 m; linear fit within "
            f"{100 * lin_err:.0f} %",
            LineFit(0.1, "over the whole plotted range +0..+25 m"), None, (d1, v),
            "concave (about sqrt-like) at small increments, near-linear beyond ~5 m "
            f"(within {100 * lin_err:.0f} % there)"),
    ]
    return Section(
        figures=[Figure("Fig. 3.5", "Gluon-deputy (Table 3.1), t_max = 1 h, from 15 m, "
                        "lambda_d = 100 m: (a) switch time, (b) voltage against the increase "
                        "in separation.", fig)],
        rows=rows,
        text="<p>Without the 1/d<sup>2</sup> decay the force would be constant in magnitude "
             "and the switch exactly at t<sub>max</sub>/2; the decay moves the switch "
             "earlier as the manoeuvre grows. The dissertation does not state the Debye "
             "length of Fig. 3.5; 100 m is used.</p>")


@entry("fig-3.6", title="Voltage map, equal masses from 2 m (Fig. 3.6)", chapter=3,
       order=6.0)
def build_fig_3_6(ctx):
    panels = []
    for lam, tag in ((100.0, "(a) lambda_d = 100 m"), (50.0, "(b) lambda_d = 50 m")):
        semi, shoot, rel = _maps(ctx, (2.5, 25.0), d0=2.0, debye_length=lam, **EQUAL)
        panels.append((tag, semi, shoot, rel))
    fig = _map_figure(panels, "Fig. 3.6", "Equal masses (Table 3.1) from d0 = 2 m")
    v5 = fs.solve_bangbang(2.0, 5.0, 4 * HOUR, debye_length=100.0, **EQUAL).voltage
    v12 = fs.solve_bangbang(2.0, 12.0, 4 * HOUR, debye_length=100.0, **EQUAL).voltage
    v10 = fs.solve_bangbang(2.0, 10.0, 4 * HOUR, debye_length=100.0, **EQUAL).voltage
    rows = [
        Row("2 m -> 12 m (an increase of 10 m) in 4 h, lambda_d = 100 m", "10^3.5 V",
            f"10^{math.log10(v12):.3f} V = {v12:.4g} V", Digits("decades"), "3.5",
            math.log10(v12),
            f"read as 2 m -> 10 m it would be 10^{math.log10(v10):.3f} V"),
        Row("2 m -> 5 m in 4 h, lambda_d = 100 m", "roughly 10^2.75 V",
            f"10^{math.log10(v5):.3f} V = {v5:.4g} V", Digits("decades"), "2.75",
            math.log10(v5),
            "0.17 decades (a factor 1.5) above the value read off the dissertation's map; "
            "the shooting solver gives the same value, so the quote is likely a coarse "
            "contour reading"),
        *_failure_rows("Fig. 3.6", panels),
    ]
    return Section(
        figures=[Figure("Fig. 3.6", "log10 of the voltage needed to increase the separation "
                        "of two equal-mass craft from 2 m in different manoeuvre times "
                        "(semi-analytic; crosses would mark unconverged points, "
                        "pluses unconverged shooting points).", fig)],
        rows=rows,
        text="<p>The dissertation's shooting maps have white patches where ode45 at "
             "10<sup>-12</sup> tolerance failed. The semi-analytic solver needs no "
             "iteration on V and converges at every point where a solution exists; the "
             "shooting method, marched across the grid as in Fig. 3.4 with homotopy in "
             "the final separation as a fallback, converges on the coarser check grid "
             "and agrees to better than 10<sup>-8</sup>.</p>")


@entry("fig-3.7", title="Voltage map, gluon-deputy from 15 m (Fig. 3.7)", chapter=3,
       order=7.0)
def build_fig_3_7(ctx):
    semi, shoot, rel = _maps(ctx, (15.5, 40.0), d0=15.0, debye_length=100.0, **GLUON)
    panels = [("lambda_d = 100 m", semi, shoot, rel)]
    fig = _map_figure(panels, "Fig. 3.7", "Gluon-deputy (Table 3.1) from d0 = 15 m")
    return Section(
        figures=[Figure("Fig. 3.7", "log10 of the voltage needed for the gluon-deputy pair "
                        "to increase the separation from 15 m in different manoeuvre "
                        "times (lambda_d = 100 m; the dissertation does not state it).",
                        fig)],
        rows=_failure_rows("Fig. 3.7", panels),
        text="<p>The voltages are similar to the equal-mass case although the craft are "
             "farther apart: the 10 m gluon carries 20 times the deputy's charge at the "
             "same voltage (q = r V / k<sub>c</sub>).</p>")


@entry("fig-3.8", title="Voltage map, gluon-deputy, an increase of 10 m (Fig. 3.8)",
       chapter=3, order=8.0)
def build_fig_3_8(ctx):
    panels = []
    for lam, tag in ((100.0, "(a) lambda_d = 100 m"), (50.0, "(b) lambda_d = 50 m")):
        semi, shoot, rel = _maps(ctx, (15.0, 50.0), increment=10.0, debye_length=lam,
                                 **GLUON)
        panels.append((tag, semi, shoot, rel))
    fig = _map_figure(panels, "Fig. 3.8", "Gluon-deputy (Table 3.1), d1 = d0 + 10 m")
    a, b = panels[0][1], panels[1][1]
    ratio = float(np.nanmax(b.voltage.values / a.voltage.values))
    rows = [
        *_failure_rows("Fig. 3.8", panels),
        Row("Fig. 3.8: lambda_d = 50 m against 100 m", "needs more voltage",
            f"up to {ratio:.2f} times more, at least "
            f"{float(np.nanmin(b.voltage.values / a.voltage.values)):.4f} times",
            Within(lo=1.0, why="least ratio V(50 m) / V(100 m) over the map"), None,
            float(np.nanmin(b.voltage.values / a.voltage.values))),
    ]
    return Section(
        figures=[Figure("Fig. 3.8", "log10 of the voltage needed for the gluon-deputy pair "
                        "to increase the separation by 10 m from various initial "
                        "separations, for two Debye lengths.", fig)],
        rows=rows)
