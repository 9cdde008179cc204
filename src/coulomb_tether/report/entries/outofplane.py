"""Chapter 7: the closed-form out-of-plane angle of a contraction and the bound on the
initial angle (Figs. 7.1-7.5, Eq. 7.42), and beyond it: the worst starting phase, smooth
profiles and where the nonlinear motion departs from the linear bound."""

import numpy as np

from ... import outofplane
from ... import outofplane_studies as studies
from ...figures import new_figure
from ...figures import outofplane as draw
from ...scenario import load_scenario
from ..registry import Abs, Digits, Figure, Monotone, Rel, Row, Section, Within, entry

SCENARIO = "radial-contract"     # 25 -> 15 m in 1.8 days, Table 6.1 gains and errors
FINAL = 0.1                      # rad, the permitted final amplitude of Eq. 7.42


def _solution(sc):
    """The closed form of the scenario's ramp from its initial angle (Eq. 7.23)."""
    from ...profiles import from_scenario

    p = from_scenario(sc)
    _, w = outofplane.uncontrolled(sc)
    return outofplane.ConstantRate(p.L0, p.rate, w, float(sc.initial.theta),
                                   float(sc.initial.get("theta_rate", 0.0)), p.start)


def _numerical(sol, t):
    """Eq. 7.1 integrated by SciPy's DOP853 at rtol 1e-13 (shares nothing with the
    closed form but the equation)."""
    from scipy.integrate import solve_ivp

    def rhs(s, y):
        L = sol.L0 + sol.rate * (s - sol.t0)
        return [y[1], -2.0 * sol.rate / L * y[1] - sol.w**2 * y[0]]

    out = solve_ivp(rhs, (t[0], t[-1]), [sol.x0, sol.xdot0], method="DOP853",
                    rtol=1e-13, atol=1e-16, t_eval=t)
    return out.y[0]


@entry("fig-7.1-7.3", title="Closed-form out-of-plane angle of a contraction and the "
       "initial-angle bound (Figs. 7.1-7.3, Eq. 7.42)", chapter=7, order=1.0)
def closed_form(ctx):
    from ...simulation import simulate

    sc = load_scenario(SCENARIO)
    b = outofplane.bound(sc, FINAL)
    sol = _solution(sc)
    t = np.linspace(b.t_start, b.t_end, 2001)
    fig1, ax1 = new_figure(1, 1, height=3.6)
    draw.closed_form(t, sol, ax=ax1[0, 0])
    cf_err = float(np.abs(_numerical(sol, t) - sol.angle(t)).max())

    runs = {}
    for key, th in (("7.2", float(sc.initial.theta)), ("7.3", b.theta0_max)):
        s = sc.replace({"initial.theta": th})
        ext, _, _ = studies._after(s)
        runs[key] = (s, simulate(ext, model="both"))
    ds2 = runs["7.2"][1]
    tt = ds2["time"].values
    inside = tt <= b.t_end
    lin_err = float(np.abs(ds2["theta"].sel(model="linear").values[inside]
                           - sol.angle(tt[inside])).max())
    figs = [Figure("Fig. 7.1", f"theta(t) of the closed form (Eq. 7.23) and its envelope "
                   f"(Eq. 7.38): {SCENARIO}, theta0 = {sol.x0:g} rad, theta0' = 0.", fig1)]
    amp = {}
    for key, (s, ds) in runs.items():
        fig, ax = new_figure(1, 1, height=3.6)
        sk = _solution(s)
        draw.against_simulation(ds, sk, b.t_end, ax=ax[0, 0])
        after = (ds["time"].values > b.t_end)
        amp[key] = float(np.abs(ds["theta"].sel(model="nonlinear").values[after]).max())
        figs.append(Figure(f"Fig. {key}", f"theta0 = {sk.x0:.4g} rad: closed form and "
                           "envelope over the manoeuvre, the linear and the nonlinear "
                           "simulations (grey line: end of the contraction).", fig))
    env_end = float(sol.envelope(b.t_end))
    p_lin = outofplane.predicted_amplitude(sc)
    rows = [
        Row("L'_ref of the contraction (Eq. 7.42)", "-6.43e-5 m/s", f"{sol.rate:.6g} m/s",
            Digits("m/s"), "-6.43e-5", sol.rate),
        Row("t_max (Eq. 7.42)", "1.56e5 s", f"{b.t_end:.6g} s", Digits("s"), "1.56e5",
            b.t_end - b.t_start, "1.8 days = 155520 s, written 1.56e5"),
        Row("theta0_max for a final amplitude of 0.1 rad (Eq. 7.42)", "0.06 rad",
            f"{b.theta0_max:.6g} rad", Digits("rad"), "0.06", b.theta0_max,
            f"amplitude_ratio {b.amplitude_ratio:.6g} (Eq. 7.39); worst starting phase: "
            f"{b.theta0_max_worst_case:.6g} rad (ratio {b.worst_case_ratio:.6g})"),
        Row("final amplitude, theta0 = 0.1 rad: closed-form envelope at t_max (Fig. 7.2)",
            "around 0.17 rad", f"{env_end:.6g} rad", Digits("rad"), "0.17", env_end),
        Row("final amplitude, theta0 = 0.1 rad: nonlinear simulation (Fig. 7.2)",
            "around 0.17 rad", f"{amp['7.2']:.6g} rad", Digits("rad"), "0.17", amp["7.2"],
            "largest |theta| over the period after the contraction; the exact linear "
            f"amplitude after it is {p_lin:.6g} rad (the end corner's phase)"),
        Row("final amplitude, theta0 = theta0_max: nonlinear simulation (Fig. 7.3)",
            "0.1 rad", f"{amp['7.3']:.6g} rad", Digits("rad"), "0.1", amp["7.3"],
            f"{100 * (amp['7.3'] / FINAL - 1):+.2g} % from the target: the linear bound "
            "misses the in-plane motion that the contraction's corners excite (see "
            "'beyond' below)"),
        Row("closed form (Eq. 7.23) vs SciPy DOP853 on Eq. 7.1, max |error| over the "
            "manoeuvre", "(not given)", f"{cf_err:.3g} rad", Abs(1e-10, "rad"), 0.0, cf_err),
        Row("closed form vs the linear (LTV) simulation, max |error| over the manoeuvre",
            "(not given)", f"{lin_err:.3g} rad", Abs(1e-10, "rad"), 0.0, lin_err,
            "the linear model is the configuration's own, along the moving reference"),
    ]
    return Section(figures=figs, rows=rows)


@entry("fig-7.4-7.5", title="Final out-of-plane amplitude against the contraction rate "
       "and the initial separation (Figs. 7.4-7.5)", chapter=7, order=2.0)
def families(ctx):
    n = 12 if ctx.full else 8
    rate = studies.rate_family(SCENARIO, n=n)
    length = studies.length_family(SCENARIO, n=n + 2)
    fig4, ax4 = new_figure(1, 1, height=3.8)
    draw.amplitude_curve(rate, ax=ax4[0, 0], xlabel="contraction rate |L'_ref| [mm/s]",
                         xscale=1e3)
    fig5, ax5 = new_figure(1, 1, height=3.8)
    draw.amplitude_curve(length, ax=ax5[0, 0], xlabel="initial separation L0 [m]")
    figs = [Figure("Fig. 7.4", f"25 m contracted by 10 m over {rate.x.size} durations "
                   "(0.5-4 days), theta0 = 0.1 rad (the caption's 'by 10 m'; the text says "
                   "'to 10 m').", fig4),
            Figure("Fig. 7.5", "Each contracted by 10 m in 2 days, theta0 = 0.1 rad.", fig5)]
    order = np.argsort(rate.x)
    rows = [
        Row("final amplitude grows with the contraction rate: envelope (Fig. 7.4)",
            "increases with the rate", f"{rate.envelope.min():.5g}-{rate.envelope.max():.5g} rad",
            Monotone("increasing", what="over the rates"), None, rate.envelope[order],
            "Eq. 7.39 depends on the rate only through (L'/w)^2 << L0^2"),
        Row("final amplitude grows with the contraction rate: nonlinear (Fig. 7.4)",
            "increases with the rate",
            f"{np.nanmin(rate.nonlinear):.4g}-{np.nanmax(rate.nonlinear):.4g} rad",
            Monotone("increasing", what="over the rates"), None, rate.nonlinear[order],
            "far steeper than the envelope: the corner transients of faster ramps"),
        Row("final amplitude falls with the initial separation: envelope (Fig. 7.5)",
            "high for small L0, drops for large",
            f"{length.envelope.max():.4g} rad at {length.x[0]:g} m to "
            f"{length.envelope.min():.4g} rad at {length.x[-1]:g} m",
            Monotone("decreasing", what="over L0"), None, length.envelope),
        Row("final amplitude falls with the initial separation: nonlinear (Fig. 7.5)",
            "high for small L0, drops for large",
            f"{np.nanmax(length.nonlinear):.4g} to {np.nanmin(length.nonlinear):.4g} rad",
            Monotone("decreasing", what="over L0"), None, length.nonlinear),
    ]
    return Section(figures=figs, rows=rows)


#: profiles compared beyond the dissertation (label, reference overrides)
PROFILES = (
    ("ramp", {}),
    ("smooth, sigma = 15/25 s (Table 8.1)", {"reference.kind": "smooth",
                                            "reference.sigma": [15.0, 25.0],
                                            "reference.feedforward": True}),
    ("smooth, sigma = 2400 s", {"reference.kind": "smooth",
                               "reference.sigma": [2400.0, 2400.0],
                               "reference.feedforward": True}),
)


@entry("beyond-outofplane", title="Beyond the dissertation: the out-of-plane bound for "
       "any phase and profile, and where the nonlinear motion departs from it",
       chapter=7, order=90.0)
def beyond(ctx):
    base = load_scenario(SCENARIO)
    rows, results = [], {}
    for label, change in PROFILES:
        sc = base.replace(change) if change else base
        b = outofplane.bound(sc, FINAL)
        quiet = sc.replace({"initial.dL": 0.0, "initial.psi": 0.0})
        check = studies.simulated_amplitude(quiet.replace({"initial.theta": b.theta0_max}))
        d = studies.departure(sc)
        results[label] = d
        rows += [
            Row(f"{label}: theta0_max, start at a peak / worst phase", "(not given)",
                f"{b.theta0_max:.5g} / {b.theta0_max_worst_case:.5g} rad (ratios "
                f"{b.amplitude_ratio:.5g} / {b.worst_case_ratio:.5g})"),
            Row(f"{label}: nonlinear final amplitude started at theta0_max", "0.1 rad",
                f"{check:.5g} rad", Rel(0.1, "this study's departure threshold"), FINAL,
                check, "other initial errors zero"),
            Row(f"{label}: initial angle where |nonlinear/linear - 1| reaches 10 %",
                "(not given)", "beyond the scan" if d.at is None else f"{d.at:.3g} rad",
                note=f"error at {d.theta0[0]:g} rad: {100 * d.error[0]:+.2g} %; "
                     f"{d.theta0.size} runs"),
        ]
    # angular momentum: an expansion never grows the amplitude, whatever phase or profile
    worst = []
    for kind, extra in (("ramp", {}), ("smooth", {"reference.sigma": [600.0, 600.0]})):
        for L1 in (30.0, 35.0, 50.0):
            for days in (0.5, 1.8):
                sc = base.replace({"reference.kind": kind, "reference.L1": L1,
                                   "reference.duration": days * 86400.0, **extra})
                worst.append(outofplane.bound(sc, FINAL).worst_case_ratio)
    rows.append(Row("expansions: largest worst-phase amplitude ratio", "< 1 (Sec. 7.4)",
                    f"{max(worst):.5g}", Within(hi=1.0, why="expansion shrinks it"), None,
                    max(worst), f"{len(worst)} expansions, ramp and smooth"))
    fig, ax = new_figure(1, 1, height=3.8)
    draw.departure(results, ax=ax[0, 0])
    text = ("<p>Eq. 7.39 assumes the contraction starts at a peak of the oscillation. "
            "Over every starting phase the largest ratio is the largest singular value "
            "of the exact linear map of (theta, theta'/w) across the manoeuvre, ramp "
            "corners included (worst_case_ratio of <code>ctether bound</code>). The "
            "nonlinear amplitude is read over the period after the contraction.</p>")
    return Section(figures=[Figure("Study out-of-plane departure", "Relative error of the "
                                   "linear final amplitude against the simulated one over "
                                   "the initial angle (dashed: +-10 %, dotted: where it "
                                   "is reached).", fig)], rows=rows, text=text)
