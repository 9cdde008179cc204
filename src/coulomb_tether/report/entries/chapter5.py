"""Report entries of chapter 5: along-track and orbit-normal tethers, hybrid control,
differential solar radiation pressure."""

import math
import warnings

import numpy as np

from ... import constants
from ...analysis import analyze
from ...configurations import along_track, orbit_normal
from ...figures import new_figure
from ...figures.stability import root_locus as draw_root_locus
from ...figures.timeseries import plot_variable
from ...perturbations import (relative_disturbance, srp_acceleration, srp_accelerations,
                              srp_separation_second_order)
from ...scenario import load_scenario
from ...simulation import simulate
from ...stability.polynomials import char_poly, char_poly_symbolic
from ...stability.rootlocus import root_locus
from ...stability.routh import first_column
from ..registry import (Abs, Digits, Figure, NoneOf, Row, Section, SameExpression, Within,
                        entry, spectral_abscissa)


def _fmt(coeffs):
    return ", ".join(f"{c:.6g}" for c in coeffs)


@entry("tab-5.1-5.2", title="Reference charges and gains of Tables 5.1 and 5.2", chapter=5,
       order=0)
def tables(ctx):
    omega = constants.OMEGA_GEO
    m1, m2, L = 100.0, 400.0, 25.0
    on = orbit_normal.q_ref(m1, m2, L, omega)
    g51 = along_track.gains(load_scenario("along-track-regulation").to_dict()["control"])
    g52 = orbit_normal.gains(load_scenario("orbit-normal-regulation").to_dict()["control"])
    rows = [
        Row("orbit-normal Q_ref, m1 = 100 kg, m2 = 400 kg (Eq. 5.6)", "(not given)",
            f"{on * 1e12:.6g} uC^2", note="reduced mass 80 kg in place of 75 kg; "
            "along-track stays 0 for any masses"),
        Row("Table 5.1 C2 = alpha1 sqrt(n1) Omega, alpha1 = 2.3, n1 = 2.97 (Eq. 5.19)",
            "3.9637", f"{g51['C2']:.5g}", Digits("Omega"), "3.9637", g51["C2"]),
        Row("Table 5.2 K3 = alpha sqrt(n - 1) Omega, alpha = 2.5, n = 2.7 (Eq. 5.32)",
            "3.2596", f"{g52['K3']:.5g}", Digits("Omega"), "3.2596", g52["K3"]),
        Row("Table 5.2 C1", "(not listed)", f"{g52['C1']:g}",
            note="inferred from C2 = 2 sqrt(3) Omega = 2 sqrt(3 Omega^2 + C1) (critical "
            "damping, Sec. 5.3.2)"),
    ]
    return Section(rows=rows)


def _along_gains(n1, alpha1=2.3, n2=6.0, k2=2.0):
    c1, c2 = along_track.design_gains(n1, alpha1)
    return {"C1": c1, "C2": c2, "K1": n2, "K2": k2}


def _normal_gains(n, alpha=2.5, k2=5.0):
    k1, k3 = orbit_normal.design_gains(n, alpha)
    return {"C1": 0.0, "C2": 2 * math.sqrt(3), "K1": k1, "K2": k2, "K3": k3}


@entry("fig-5.4", title="Fig. 5.4: along-track root locus; Eq. 5.12-5.17", chapter=5,
       order=1)
def along_track_locus(ctx):
    import sympy

    poly, lam, g = char_poly_symbolic(along_track)
    C1, C2, K1 = g["C1"], g["C2"], g["K1"]
    eq516 = lam**4 + C2 * lam**3 + (C1 + K1 + 1) * lam**2 + C2 * (K1 - 3) * lam + C1 * (K1 - 3)
    eq512 = lam**4 + C2 * lam**3 + (C1 + 1) * lam**2 - 3 * C2 * lam - 3 * C1
    # Eq. 5.13 over a gain grid: the largest real part of the roots of Eq. 5.12
    grid = [(c1, c2) for c1 in np.linspace(-20, 40, 41) for c2 in np.linspace(-10, 10, 41)]
    abscissa = [spectral_abscissa(char_poly(along_track, 25.0, {"C1": a, "C2": b, "K1": 0.0,
                                                               "K2": 0.0})) for a, b in grid]
    least = float(np.min(abscissa))
    # Eq. 5.17 as printed, and with the last Routh entry, against the eigenvalues
    mismatch, in_517_unstable, n_517 = 0, 0, 0
    for c1 in np.arange(-6, 12, 0.5) + 0.25:
        for c2 in np.arange(-3, 6, 0.5) + 0.25:
            for k1 in np.arange(0, 9, 0.5) + 0.25:
                ok = spectral_abscissa(char_poly(along_track, 25.0, {
                    "C1": c1, "C2": c2, "K1": k1, "K2": 2.0})) < 0
                mismatch += ok != (c2 > 0 and k1 > 3 and c1 > 0)
                in_517_unstable += ok != (c2 > 0 and c1 > -4 and k1 > 3)
                n_517 += 1
    col = first_column(sympy.Poly(poly, lam).all_coeffs())
    n1 = np.linspace(0.1, 20.0, 120 if ctx.full else 60)
    fig, axes = new_figure(1, 1, width=6, height=4.2)
    ds = root_locus(along_track, 25.0, _along_gains, "n1", n1)
    draw_root_locus(ds, ax=axes[0, 0], parameter="n1", title="n2 = 6, alpha1 = 2.3")
    c = char_poly(along_track, 25.0, _along_gains(2.97))
    rows = [
        Row("characteristic polynomial, charge only (Eq. 5.12)",
            "l^4 + C2 l^3 + (C1 + 1) l^2 - 3 C2 l - 3 C1", "det(lI - A), K1 = 0",
            SameExpression(), eq512, poly.subs(K1, 0)),
        Row("characteristic polynomial, hybrid (Eq. 5.16)",
            "l^4 + C2 l^3 + (C1 + K1 + 1) l^2 + C2 (K1 - 3) l + C1 (K1 - 3)",
            sympy.sstr(sympy.collect(sympy.expand(poly), lam)), SameExpression(), eq516, poly),
        Row("Eq. 5.16 at Table 5.1 gains", "1, 3.9637, 9.97, 11.891, 8.91", _fmt(c),
            Digits(), ("1", "3.9637", "9.97", "11.891", "8.91"), c),
        Row("charge feedback alone cannot stabilise (Eq. 5.13)", "no (C1, C2)",
            f"least max Re(lambda) over {len(grid)} gain points: {least:.3g} Omega "
            "(C1~ in [-20, 40], C2~ in [-10, 10])",
            Within(lo=0.0, unit="Omega", why="no grid point asymptotically stable"), None,
            least, "Routh first column C2, C1 + 4, -12 C2/(C1 + 4), -3 C1"),
        Row("hybrid stability conditions (Eq. 5.17)", "C2 > 0, C1 > -4 Omega^2, K1 > 3 Omega^2",
            f"Eq. 5.17 as printed against the eigenvalues: {in_517_unstable} mismatches of "
            f"{n_517}", NoneOf(n_517, "points where Eq. 5.17 and max Re(lambda) < 0 differ"),
            None, in_517_unstable,
            f"Eq. 5.17 omits the last Routh entry C1 (K1 - 3) > 0: the {in_517_unstable} "
            "mismatches are points with -4 < C1~ < 0 that satisfy Eq. 5.17 and are "
            f"unstable; C2 > 0, K1 > 3, C1 > 0 matches on all points ({mismatch} "
            "mismatches). First column: "
            + "; ".join(sympy.sstr(sympy.factor(v)) for v in col)),
    ]
    return Section(figures=[Figure("Fig. 5.4", "Roots of Eq. 5.16 for n1 from 0.1 (circles) "
                                   "to 20 (crosses), C1~ = n1, C2~ = 2.3 sqrt(n1), K1~ = 6.",
                                   fig)], rows=rows)


@entry("fig-5.6", title="Fig. 5.6: orbit-normal root locus; Eq. 5.28-5.30", chapter=5,
       order=2)
def orbit_normal_locus(ctx):
    import sympy

    poly, lam, g = char_poly_symbolic(orbit_normal)
    K1, K2, K3 = g["K1"], g["K2"], g["K3"]
    eq528 = lam**4 + K3 * lam**3 + (K1 + K2 - 1) * lam**2 + K3 * (K2 - 4) * lam \
        + (K1 * K2 - 4 * K1 - K2 + 4)
    mismatch, n_529 = 0, 0
    for k1 in np.arange(-4, 8, 0.5) + 0.25:
        for k2 in np.arange(0, 10, 0.5) + 0.25:
            for k3 in np.arange(-3, 6, 0.5) + 0.25:
                ok = spectral_abscissa(char_poly(orbit_normal, 25.0, {
                    "C1": 0.0, "C2": 1.0, "K1": k1, "K2": k2, "K3": k3})) < 0
                mismatch += ok != (k1 > 1 and k2 > 4 and k3 > 0)
                n_529 += 1
    marginal = max(float(np.abs(np.roots(char_poly(orbit_normal, 25.0, _normal_gains(
        n, alpha=0.0) | {"K2": k2})).real).max())
        for n in np.linspace(1.5, 10, 10) for k2 in np.linspace(4.5, 10, 10))
    n_values = np.linspace(1.1, 10.0, 120 if ctx.full else 60)
    fig, axes = new_figure(1, 1, width=6, height=4.2)
    ds = root_locus(orbit_normal, 25.0, _normal_gains, "n", n_values)
    draw_root_locus(ds, ax=axes[0, 0], parameter="n", title="K2 = 5 Omega^2, alpha = 2.5")
    c = char_poly(orbit_normal, 25.0, _normal_gains(2.7))
    c_dl = char_poly(orbit_normal, 25.0, _normal_gains(2.7), block="dL")
    rows = [
        Row("characteristic polynomial (Eq. 5.28)",
            "l^4 + K3 l^3 + (K1 + K2 - 1) l^2 + K3 (K2 - 4) l + K1 K2 - 4 K1 - K2 + 4",
            sympy.sstr(sympy.collect(sympy.expand(poly), lam)), SameExpression(), eq528, poly,
            "the printed constant term ends in +4 Omega^2; it is +4 Omega^4 (misprint)"),
        Row("Eq. 5.28 at Table 5.2 gains", "1, 3.2596, 6.7, 3.2596, 1.7", _fmt(c),
            Digits(), ("1", "3.2596", "6.7", "3.2596", "1.7"), c),
        Row("stability conditions (Eq. 5.29)", "K1 > Omega^2, K2 > 4 Omega^2, K3 > 0",
            f"eigenvalue verdict on a 24 x 20 x 18 grid: {mismatch} mismatches",
            NoneOf(n_529, "points where Eq. 5.29 and max Re(lambda) < 0 differ"), None,
            mismatch, "first column 1, K3, K1 + 3, 4 K3 (K2 - 4)/(K1 + 3), (K1 - 1)(K2 - 4)"),
        Row("without phi-rate feedback only marginal stability (Eq. 5.30)",
            "marginal, not asymptotic", f"max |Re(lambda)| = {marginal:.1e} over K1 > 1, K2 > 4",
            Abs(1e-6, "Omega", "root-finding error of the double roots on the grid"), 0.0,
            marginal, "the lambda^2 coefficient is K1 + K2 - Omega^2 (misprint)"),
        Row("orbit-normal dL decoupled, critically damped (Eq. 5.24)",
            "C2 = 2 sqrt(3 Omega^2 + C1)",
            f"{_fmt(c_dl)}: discriminant C2~^2 - 4 (3 + C1~) = {c_dl[1]**2 - 4 * c_dl[2]:.1e}",
            Abs(1e-12, "Omega^2", "rounding of C2~ = 2 sqrt(3)"), 0.0,
            c_dl[1]**2 - 4 * c_dl[2], "double root at -sqrt(3) Omega"),
    ]
    return Section(figures=[Figure("Fig. 5.6", "Roots of Eq. 5.28 for n from 1.1 (circles) "
                                   "to 10 (crosses), K1~ = n, K3~ = 2.5 sqrt(n - 1), "
                                   "K2~ = 5.", fig)], rows=rows)


def _sim_figure(ds, angles, thrusters):
    fig, axes = new_figure(3, 1, sharex=True)
    for ax, var in zip(axes[:, 0], ("dL", *angles)):
        plot_variable(ds, var, ax=ax)
    axes[0, 0].legend(fontsize="small")
    fig_q, ax_q = new_figure(1, 1, height=3)
    plot_variable(ds, "q1", ax=ax_q[0, 0])
    ax_q[0, 0].legend(fontsize="small")
    fig_f, ax_f = new_figure(len(thrusters), 1, sharex=True)
    for ax, var in zip(ax_f[:, 0], thrusters):
        plot_variable(ds, var, ax=ax)
    ax_f[0, 0].legend(fontsize="small")
    return fig, fig_q, fig_f


def _orthogonality(ds):
    """Largest |cos| between the nonlinear thrust and the line of sight: 0 by law."""
    from ...control import thrust_feedback
    from ...dynamics.problem import build
    from ...dynamics.propagate import propagate
    from ...scenario import Scenario

    problem = build(Scenario(_toml_dict(ds)))
    y = propagate(problem)
    r, rd = y[:, 0:3] - y[:, 6:9], y[:, 3:6] - y[:, 9:12]
    a = np.array([thrust_feedback(problem.tau[k], *r[k], *rd[k], problem.p)
                  for k in range(len(r))])
    na = np.linalg.norm(a, axis=1) * np.linalg.norm(r, axis=1)
    keep = na > 0
    return float(np.max(np.abs((a * r).sum(1))[keep] / na[keep]))


def _config(scn):
    return along_track if scn.configuration == "along-track" else orbit_normal


def _toml_dict(ds):
    import tomllib

    return tomllib.loads(ds.attrs["scenario"])


def _simulation_entry(name, label, angles, thrusters, caption):
    scn = load_scenario(name)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ds = simulate(scn)
    fig, fig_q, fig_f = _sim_figure(ds, angles, thrusters)
    nl, lin = ds.sel(model="nonlinear"), ds.sel(model="linear")
    last = ds.time >= float(ds.time[-1]) - 86400.0
    states = ("dL", *angles)
    diff = {v: float(np.abs(nl[v] - lin[v]).max() / np.abs(lin[v]).max()) for v in states}
    init = scn.to_dict()["initial"]
    resid = {v: float(np.abs(nl[v].where(last, drop=True)).max()) / abs(init[v])
             for v in states}
    fmax = max(float(np.abs(ds[f]).max()) for f in thrusters)
    qmax = float(np.abs(ds.q1).max())
    cos = _orthogonality(ds)
    g = _config(scn).gains(scn.to_dict()["control"])
    sigma = -float(np.max(np.linalg.eigvals(
        _config(scn).linear_model(scn.reference.L0, g).A).real))
    left = math.exp(-sigma * (float(ds.time[-1]) - 86400.0) * scn.orbit.omega)
    second = scn.reference.L0 * max(abs(init[v]) for v in angles)**2
    rows = [
        Row(f"{label}: nonlinear follows linear", "closely (dashed on solid)",
            "max |nl - lin| / max |lin|: " + ", ".join(f"{v} {diff[v]:.2g}" for v in diff),
            Within(hi=0.02, why="largest over the states; 2 % of a panel's range is about "
                   "a line width"), None, max(diff.values()),
            "initial " + ", ".join(f"{v} = {init[v]:g}" for v in states)
            + f"; the differences are second order in the angles: L_ref max(angle(0))^2 = "
            f"{second:.3g} m against dL(0) = {init['dL']:g} m"),
        Row(f"{label}: all states converge", "to zero",
            "last-day max |.| / initial deviation (nonlinear): "
            + ", ".join(f"{v} {resid[v]:.2g}" for v in resid),
            Within(hi=0.05, why="largest over the states: below 5 % of the initial "
                   "deviation on the last day"), None, max(resid.values()),
            f"the slowest pole, Re = -{sigma:.3f} Omega, leaves {left:.2g} of an initial "
            "deviation at the start of the last day"),
        Row(f"{label}: control effort, charge", "~ uC (Sec. 5.5)",
            f"max |q1| = {qmax * 1e6:.3g} uC",
            Within(0.1, 10.0, "uC", "'in the order of': within a factor 10"), None,
            qmax * 1e6),
        Row(f"{label}: control effort, thrust", "~ uN (Sec. 5.5)",
            f"max |F| = {fmax * 1e6:.3g} uN",
            Within(0.1, 10.0, "uN", "'in the order of': within a factor 10"), None,
            fmax * 1e6),
        Row(f"{label}: thrust orthogonal to the line of sight", "always (no plume impingement)",
            f"max |cos(F, r)| = {cos:.1e}", Abs(1e-13, why="rounding of the body axes"),
            0.0, cos, "nonlinear run, exact body axes"),
    ]
    figs = [Figure(f"{caption[0]}a", f"dL and the angles {', '.join(angles)}: linear (solid), "
                   "nonlinear (dashed).", fig),
            Figure(f"{caption[0]}b", caption[1], fig_q),
            Figure(f"{caption[0]}c", "Thrust of craft 1 along its body axes "
                   + ", ".join(f"{t} along b{t[1]}" for t in thrusters)
                   + " (craft 2 thrusts the opposite).", fig_f)]
    return ds, Section(figures=figs, rows=rows, warnings=[str(w.message) for w in caught])


@entry("fig-5.7", title="Fig. 5.7: along-track regulation (Table 5.1)", chapter=5, order=3)
def along_track_regulation(ctx):
    _, section = _simulation_entry("along-track-regulation", "along-track", ("psi", "phi"),
                                   ("F1", "F3"), ("Fig. 5.7", "Charge q1 (Q_ref = 0; "
                                                  "q2 = sign(Q) q1, corrected from the "
                                                  "printed q2 = -q1)."))
    return section


@entry("fig-5.8", title="Fig. 5.8: orbit-normal regulation (Table 5.2)", chapter=5, order=4)
def orbit_normal_regulation(ctx):
    _, section = _simulation_entry("orbit-normal-regulation", "orbit-normal",
                                   ("theta", "phi"), ("F1", "F2"),
                                   ("Fig. 5.8", "Charge q1 about sqrt(Q_ref) = 0.8325 uC "
                                    "(q2 = q1: repulsion)."))
    return section


def _steady_run(scn, config):
    """Nonlinear run long enough for the transient to fall below 1e-4 of its start.

    Returns the run and the time (s) from which one whole orbit remains: means over
    that orbit are free of the orbit-rate oscillation and of the transient, and the
    orbit before it is steady too (for the boundedness check).
    """
    g = config.gains(scn.to_dict()["control"])
    sigma = -float(np.max(np.linalg.eigvals(config.linear_model(scn.reference.L0, g).A).real))
    period = 2 * math.pi / scn.orbit.omega
    n_orbits = math.ceil(math.log(1e4) / (sigma * 2 * math.pi)) + 2
    duration = max(n_orbits * period, scn.simulation.duration)
    long = scn.replace({"simulation.duration": duration,
                        "simulation.samples": int(duration / 108.0) + 1})
    return simulate(long, model="nonlinear"), duration - period


def _srp_entry(name, label, var, quoted, unit, fig_label, eq):
    scn = load_scenario(name)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ds = simulate(scn)
        a = analyze(scn).to_dict()
    config = _config(scn)
    angles = config.angles
    fig, fig_q, fig_f = _sim_figure(ds, angles, config.thrusters)
    offset = a["srp_offsets"][var]
    last = ds.time >= float(ds.time[-1]) - 86400.0
    mean_nl = float(ds[var].sel(model="nonlinear").where(last, drop=True).mean())
    mean_lin = float(ds[var].sel(model="linear").where(last, drop=True).mean())
    with warnings.catch_warnings(record=True) as caught_long:
        warnings.simplefilter("always")
        steady, t_steady = _steady_run(scn, config)
    final_orbit = steady.where(steady.time >= t_steady, drop=True)
    prev_orbit = steady.where((steady.time >= t_steady - 2 * math.pi / scn.orbit.omega)
                              & (steady.time < t_steady), drop=True)
    mean_steady = float(final_orbit[var].mean())
    srp = scn.to_dict()["srp"]
    acc = [srp_acceleration(A, m, cr=srp["cr"], flux=srp["flux"],
                            light_speed=srp["light_speed"], distance=srp["distance"],
                            elevation=srp["sun_elevation"])
           for A, m in zip(srp["areas"], scn.craft.mass)]
    states = ("dL", *angles)
    amp = {v: float(np.abs(final_orbit[v]).max()) for v in states}
    growth = max(amp[v] / float(np.abs(prev_orbit[v]).max()) for v in states)
    days = float(steady.time[-1]) / 86400.0
    rows = [
        Row(f"{label}: SRP steady offset of {var} ({eq})", f"{quoted} {unit}",
            f"{offset:.6f} {unit} (linear model, -A^-1 d)", Digits(unit), quoted, offset,
            f"orbit-normal accelerations {acc[0][2]:.4g}, {acc[1][2]:.4g} m/s^2 (craft 1, 2); "
            "acceleration away from the Sun (the sign of Eq. 5.34 is misprinted)"),
        Row(f"{label}: linear simulated mean {var}, last day", f"{quoted} {unit}",
            f"{mean_lin:.6f} {unit}", Digits(unit), quoted, mean_lin,
            "the orbit-rate oscillation averages out over the day (1.003 orbits)"),
    ]
    if var == "dL":
        g = config.gains(scn.to_dict()["control"])
        da = relative_disturbance(*srp_accelerations(srp, scn.craft.mass), scn.orbit.omega)
        pred = srp_separation_second_order(config, scn.reference.L0, g, da)
        forced = max(pred["amplitudes"][v] for v in angles)
        third = abs(pred["shift"]) * forced
        rows += [
            Row(f"{label}: nonlinear steady mean {var}", f"close to {quoted} {unit}",
                f"{mean_steady:.4f} {unit} (last orbit of {days:.0f} days; last day of the "
                f"3-day run {mean_nl:.4f})", Digits(unit), quoted, mean_steady,
                f"the linear offset is not the nonlinear mean: to second order the mean is "
                f"{pred['linear']:.4f} + {pred['shift']:.4f} = {pred['mean']:.4f} {unit}, "
                f"the orbit-rate angle oscillations (amplitude {forced:.3f} rad) driven by "
                "the in-plane SRP shifting the mean dL through the centripetal, Coriolis "
                "and tidal terms"),
            Row(f"{label}: nonlinear steady mean {var} against linear offset + second-order "
                "shift", "(not given; second-order prediction)",
                f"predicted {pred['linear']:.4f} + {pred['shift']:.4f} = {pred['mean']:.4f} "
                f"{unit}, simulated {mean_steady:.4f} {unit}",
                Abs(third, unit, "third order: |shift| x largest forced angle amplitude"),
                pred["mean"], mean_steady,
                "perturbations.srp_separation_second_order: orbit average of the quadratic "
                "terms of the exact L equation over the linear forced response, divided by "
                "the closed-loop stiffness 3 + C1~"),
        ]
    else:
        rows.append(Row(
            f"{label}: nonlinear steady mean {var}", f"very close to {quoted} {unit}",
            f"{mean_steady:.6f} {unit} (last orbit of {days:.0f} days; last day of the "
            f"3-day run {mean_nl:.6f})", Digits(unit), quoted, mean_steady,
            f"the nonlinear mean sits {mean_steady - offset:.1e} {unit} "
            f"({100 * abs(mean_steady / offset - 1):.1f} %) off the linear offset: a "
            f"second-order shift from the orbit-rate psi oscillation ({amp['psi']:.3f} rad) "
            "and the dL offset, not derived here for the coupled along-track states"))
        rows.append(Row(
            f"{label}: psi oscillation under SRP", "within +-0.05 rad",
            f"max |psi| = {amp['psi']:.4f} rad (last orbit)", Within(hi=0.05, unit="rad"),
            None, amp["psi"], "nonlinear run"))
    rows.append(Row(
        f"{label}: states bounded under SRP", "bounded",
        "last-orbit max |.| (nonlinear): " + ", ".join(f"{v} {amp[v]:.3g}" for v in amp)
        + f"; largest ratio to the orbit before {growth:.6f}",
        Within(hi=1.01, why="no state's last-orbit max exceeds the previous orbit's by "
               "more than 1 %"), None, growth,
        f"nonlinear run of {days:.0f} days"))
    figs = [Figure(f"{fig_label}a", f"dL and {', '.join(angles)} with differential solar "
                   "radiation pressure: linear (solid, driven by the rotating disturbance), "
                   "nonlinear (dashed).", fig),
            Figure(f"{fig_label}b", "Charge q1.", fig_q),
            Figure(f"{fig_label}c", "Thrusts of craft 1 along its body axes.", fig_f)]
    return Section(figures=figs, rows=rows,
                   warnings=[str(w.message) for w in caught + caught_long])


@entry("fig-5.10", title="Fig. 5.10: along-track tether under differential SRP", chapter=5,
       order=5)
def along_track_srp(ctx):
    return _srp_entry("along-track-srp", "along-track", "phi", "-0.0255", "rad", "Fig. 5.10",
                      "Eq. 5.37")


@entry("fig-5.11", title="Fig. 5.11: orbit-normal tether under differential SRP", chapter=5,
       order=6)
def orbit_normal_srp(ctx):
    return _srp_entry("orbit-normal-srp", "orbit-normal", "dL", "-0.2125", "m", "Fig. 5.11",
                      "Eq. 5.38")
