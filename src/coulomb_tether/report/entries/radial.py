"""Report entries of chapter 4: the orbit-radial Coulomb tether."""

import warnings

import numpy as np

from ... import constants
from ...analytic import radial_theta_residual
from ...configurations import along_track, orbit_normal, radial
from ...figures import new_figure
from ...figures.stability import root_locus as draw_root_locus
from ...figures.timeseries import plot_variable
from ...scenario import load_scenario
from ...simulation import simulate
from ...stability.polynomials import char_poly, char_poly_symbolic
from ...stability.rootlocus import root_locus
from ...stability.routh import first_column
from ..registry import (Abs, Digits, Figure, NoneOf, Rel, Row, Section, SameExpression,
                        Within, entry, spectral_abscissa)


@entry("eq-4.7", title="Reference charge products (Eq. 4.7, 5.1, 5.6; Tables 4.1, 5.2)",
       chapter=4, order=0)
def reference_charges(ctx):
    omega, L = constants.OMEGA_GEO, 25.0
    rows = []
    for label, fn, quoted in (("radial Q_ref, Table 4.1 (Eq. 4.7)", radial.q_ref, "-2.07911"),
                              ("orbit-normal Q_ref, Table 5.2 (Eq. 5.6)", orbit_normal.q_ref,
                               "0.69304")):
        value = fn(150.0, 150.0, L, omega) * 1e12
        rows.append(Row(label, f"{quoted} uC^2", f"{value:.6g} uC^2", Digits("uC^2"), quoted,
                        value, "m1 = m2 = 150 kg, L = 25 m" + (
                            "; the table's unit is C^2 x 1e-12 (misprinted)"
                            if quoted == "0.69304" else "")))
    value = along_track.q_ref(150.0, 150.0, L, omega) * 1e12
    rows.append(Row("along-track Q_ref (Eq. 5.1)", "0", f"{value:.6g} uC^2",
                    Abs(0.0, "uC^2", "zero by Eq. 5.1: no static Coulomb force along-track"),
                    0.0, value, "m1 = m2 = 150 kg, L = 25 m"))
    exact = radial.q_ref_exact(150.0, 150.0, L, omega)
    lin = radial.q_ref(150.0, 150.0, L, omega)
    rows.append(Row("radial Q_ref, exact nonlinear equilibrium", "(not given)",
                    f"{exact * 1e12:.9g} uC^2 (rel. diff. {exact / lin - 1:.2g})",
                    note="both craft on the radial line, rigid rotation, two-body gravity"))
    m1, m2 = 100.0, 400.0
    text = (f"<p>For unequal masses m1 = {m1:g} kg, m2 = {m2:g} kg the same formulas give "
            f"radial {radial.q_ref(m1, m2, L, omega) * 1e12:.6g} uC^2 and orbit-normal "
            f"{orbit_normal.q_ref(m1, m2, L, omega) * 1e12:.6g} uC^2 (reduced mass "
            f"{m1 * m2 / (m1 + m2):g} kg in place of 75 kg).</p>")
    return Section(rows=rows, text=text)


def _gains_na(n, alpha):
    c1, c2 = radial.design_gains(n, alpha)
    return {"C1": c1, "C2": c2}


@entry("fig-4.4", title="Fig. 4.4: root loci of the coupled (psi, dL) modes", chapter=4, order=1)
def root_loci(ctx):
    import sympy

    poly, lam, g = char_poly_symbolic(radial)
    C1, C2 = g["C1"], g["C2"]
    expected = lam**4 + C2 * lam**3 + (C1 - 2) * lam**2 + 3 * C2 * lam + 3 * (C1 - 9)
    col = first_column(sympy.Poly(poly, lam).all_coeffs())
    # Eq. 4.45 against the eigenvalues on a grid of gains (offset from the boundaries)
    grid = [(c1, c2) for c1 in np.arange(0.0, 20.0, 0.5) + 0.25
            for c2 in np.arange(-5.0, 5.0, 0.5) + 0.25]
    mismatch_445 = sum((spectral_abscissa(char_poly(radial, 25.0, {"C1": c1, "C2": c2})) < 0)
                       != (c1 > 9 and c2 > 0) for c1, c2 in grid)
    n_values = np.linspace(9.0 + 1e-3, 20.0, 120 if ctx.full else 60)
    fig, axes = new_figure(1, 2, width=10, height=4)
    for ax, alpha in zip(axes[0], (2.0, 2.28)):
        ds = root_locus(radial, 25.0, lambda n, a=alpha: _gains_na(n, a), "n", n_values)
        draw_root_locus(ds, ax=ax, parameter="n", title=f"alpha = {alpha}")
    c = char_poly(radial, 25.0, _gains_na(12.0, 2.28))
    rows = [
        Row("characteristic polynomial (Eq. 4.44)",
            "l^4 + C2 l^3 + (C1 - 2) l^2 + 3 C2 l + 3 (C1 - 9)",
            sympy.sstr(sympy.collect(poly, lam)), SameExpression(), expected, poly,
            "det(lI - A) of the model"),
        Row("Eq. 4.44 at n = 12, alpha = 2.28", "1, 3.94908, 10, 11.8472, 9",
            ", ".join(f"{v:.6g}" for v in c), Digits(),
            ("1", "3.94908", "10", "11.8472", "9"), c),
        Row("Routh-Hurwitz conditions (Eq. 4.45)", "C1~ > 9, C2~ > 0",
            f"eigenvalue verdict on {len(grid)} gain points: {mismatch_445} mismatches",
            NoneOf(len(grid), "points where Eq. 4.45 and max Re(lambda) < 0 differ"), None,
            mismatch_445, "C1~ in [0, 20], C2~ in [-5, 5], step 0.5, off the boundaries; "
            "Routh first column: " + "; ".join(sympy.sstr(sympy.factor(v)) for v in col)),
    ]
    return Section(figures=[Figure("Fig. 4.4", "Roots of Eq. 4.44 for n from 9 to 20 "
                                   "(C1~ = n, C2~ = alpha sqrt(n - 9)); circles mark n = 9, "
                                   "crosses n = 20.", fig)], rows=rows)


def _table41():
    return load_scenario("radial-regulation")


@entry("fig-4.5", title="Fig. 4.5: Table 4.1 regulation, linear vs nonlinear", chapter=4,
       order=2)
def regulation(ctx):
    scn = _table41()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ds = simulate(scn)
    fig, axes = new_figure(3, 1, sharex=True)
    for ax, var in zip(axes[:, 0], ("dL", "psi", "theta")):
        plot_variable(ds, var, ax=ax)
    axes[0, 0].legend(fontsize="small")
    fig_b, ax_b = new_figure(1, 1, height=3)
    plot_variable(ds, "q1", ax=ax_b[0, 0])
    ax_b[0, 0].legend(fontsize="small")
    nl, lin = ds.sel(model="nonlinear"), ds.sel(model="linear")
    omega = scn.orbit.omega
    t_orbit = ds.time * omega / (2 * np.pi)
    # the dissertation states no threshold: |dL| and |psi| below 5 % of their initial
    # deviations from then on (linear run)
    init = scn.to_dict()["initial"]
    err = np.maximum(np.abs(lin.dL.values) / abs(init["dL"]),
                     np.abs(lin.psi.values) / abs(init["psi"]))
    conv = float(t_orbit[np.nonzero(err > 0.05)[0][-1] + 1])
    # the threshold that would make the quoted 0.9 orbits come out
    tail_err = np.maximum.accumulate(err[::-1])[::-1]
    thr_09 = float(tail_err[np.searchsorted(t_orbit.values, 0.9)])
    last_day = ds.time >= float(ds.time[-1]) - 86400.0
    theta_amp = float(np.abs(nl.theta.where(last_day, drop=True)).max())
    # frequency of theta from its zero crossings
    z = np.nonzero(np.diff(np.sign(nl.theta.values)))[0]
    freq = (len(z) - 1) / 2 / float(ds.time[z[-1]] - ds.time[z[0]]) * 2 * np.pi / omega
    q1_final = float(nl.q1[-1]) * 1e6
    # theta'' = -2 sin(2 theta) is a pendulum in 2 theta: its frequency is
    # 2 Omega (1 - theta0^2 / 4) to leading order; the crossings resolve one sample
    theta0 = init["theta"]
    freq_tol = theta0**2 / 4 + 2 * float(ds.time[1] - ds.time[0]) / float(
        ds.time[z[-1]] - ds.time[z[0]])
    rows = [
        Row("steady q1 (Fig. 4.5b)", "about 1.44 uC", f"{q1_final:.4g} uC", Digits("uC"),
            "1.44", q1_final, "nonlinear, at 3 days"),
        Row("dL, psi converged (linear, Sec. 4.5)", "after about 0.9 orbits",
            f"|dL|, |psi| below 5 % of their initial deviations after {conv:.2f} orbits",
            Digits("orbits"), "0.9", conv,
            "the dissertation states no threshold; 5 % is assumed. The quoted 0.9 orbits "
            f"corresponds to a threshold of {100 * thr_09:.1f} %"),
        Row("theta: free oscillation frequency", "2 Omega", f"{freq:.4f} Omega",
            Rel(freq_tol, "the nonlinear pitch frequency 2 (1 - theta0^2/4) Omega plus "
                "one sample of zero-crossing resolution"), 2.0, freq,
            f"nonlinear run, from the zero crossings over 3 days; pendulum prediction "
            f"{2 * (1 - theta0**2 / 4):.4f} Omega"),
        Row("theta: free oscillation amplitude", "0.1 rad", f"{theta_amp:.4f} rad",
            Digits("rad"), "0.1", theta_amp,
            "nonlinear run, last day (the in-plane transient exchanges a few per cent "
            "with theta first)"),
        Row("centre of mass on the circular orbit", "Coulomb forces are internal",
            f"max offset {float(nl.cm_offset.max()) * 1e3:.3g} mm over 3 days",
            note="residual from the tidal (gravity-gradient) force on the extended pair"),
    ]
    return Section(
        figures=[Figure("Fig. 4.5a", "dL, psi and theta: linearised model (solid) and "
                        "nonlinear Encke model (dashed).", fig),
                 Figure("Fig. 4.5b", "Charge q1 of craft 1 (q2 = -q1).", fig_b)],
        rows=rows, warnings=[str(w.message) for w in caught])


@entry("sec-4.5-residual", title="What drives the steady residual of Fig. 4.5 (Sec. 4.5)",
       chapter=4, order=3)
def residual(ctx):
    base = _table41()
    days = 6.0 if ctx.full else 5.0
    fig, axes = new_figure(1, 1, height=3.6)
    ax = axes[0, 0]
    results = {}
    for theta0 in (0.1, 0.0):
        for ref in ("linearized", "exact"):
            scn = base.replace({"initial.theta": theta0, "control.reference_charge": ref,
                                "simulation.duration": days * 86400.0,
                                "simulation.samples": int(days * 800) + 1})
            ds = simulate(scn, model="nonlinear")
            tail = ds.time >= (days - 1.0) * 86400.0
            results[theta0, ref] = float(np.abs(ds.dL.where(tail, drop=True)).max())
            ax.semilogy(ds.time / 86400.0, np.abs(ds.dL) + 1e-14,
                        ls="-" if ref == "linearized" else "--", lw=1,
                        label=f"theta(0) = {theta0:g}, {ref} Q_ref")
    g = radial.gains(base.to_dict()["control"])
    pred = radial_theta_residual(base.reference.L0, g, 0.1)
    ax.axhline(pred["dL"], color="k", lw=0.8, ls=":", label="2nd-order prediction (4 Omega)")
    ax.set_xlabel("time [days]")
    ax.set_ylabel(r"$|\delta L|$ [m]")
    ax.set_ylim(1e-13, 1)
    ax.legend(fontsize="x-small", ncol=2)
    ax.grid(True, alpha=0.3)
    r = results
    rows = [
        Row("residual amplitude, theta(0) = 0.1, linearized Q_ref", "steady oscillation (Fig. 4.5a)",
            f"{r[0.1, 'linearized']:.4g} m", note=f"last day of {days:g}"),
        Row("residual, theta(0) = 0.1, exact Q_ref, relative to linearized Q_ref",
            "vanishes (attributed to the linearised Q_ref)",
            f"{r[0.1, 'exact']:.4g} m: ratio {r[0.1, 'exact'] / r[0.1, 'linearized']:.6f}",
            Within(hi=0.01, why="'vanishes': below 1 % of the linearized-Q_ref residual"),
            None, r[0.1, 'exact'] / r[0.1, 'linearized'],
            "unchanged: Q_ref is not the cause; the theta coupling is (next rows)"),
        Row("residual amplitude, theta(0) = 0", "-",
            f"{r[0.0, 'linearized']:.3g} m (linearized), {r[0.0, 'exact']:.3g} m (exact)",
            note="decays to the integration floor"),
        Row("simulated residual against the theta-coupling prediction",
            "(not given; closed-form 2nd-order prediction)",
            f"predicted {pred['dL']:.4g} m at 4 Omega, simulated {r[0.1, 'linearized']:.4g} m",
            Rel(0.1, "the prediction neglects terms of relative order theta0 = 0.1"),
            pred["dL"], r[0.1, 'linearized'],
            "second order in theta0 (module coulomb_tether.analytic)"),
    ]
    text = (
        "<p>The dissertation attributes the steady oscillation of the nonlinear dL to the "
        "linearised reference charge (Sec. 4.5). The runs below refute that: replacing "
        "Q_ref by the charge product of the exact nonlinear equilibrium changes the "
        f"residual by a relative {abs(r[0.1, 'exact'] / r[0.1, 'linearized'] - 1):.1e} "
        "(for equal masses the two charges differ by a few parts in 1e13), while removing "
        "the initial out-of-plane angle removes the residual altogether. The free pitch "
        "oscillation theta = theta0 cos(2 Omega t) forces dL and psi at 4 Omega through "
        "terms of second order in theta that the linear model drops; the closed loop "
        "responds with the amplitude predicted in closed form, which scales with theta0^2. "
        "Charge feedback alone cannot remove it, since theta is uncontrollable by the "
        "charge (Eq. 4.43a).</p>")
    return Section(figures=[Figure("Residual study", "|dL| of the nonlinear model for "
                                   "theta(0) = 0.1 and 0 with the linearised and exact "
                                   "reference charge; dotted: predicted 4 Omega amplitude.",
                                   fig)], rows=rows, text=text)
