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
from ...stability.routh import first_column, hurwitz
from ..registry import Figure, Row, Section, entry


def _close(value, target, rel):
    return bool(abs(value - target) <= rel * abs(target))


@entry("eq-4.7", title="Reference charge products (Eq. 4.7, 5.1, 5.6; Tables 4.1, 5.2)",
       chapter=4, order=0)
def reference_charges(ctx):
    omega, L = constants.OMEGA_GEO, 25.0
    rows = []
    for label, fn, quoted in (("radial Q_ref, Table 4.1 (Eq. 4.7)", radial.q_ref, -2.07911),
                              ("along-track Q_ref (Eq. 5.1)", along_track.q_ref, 0.0),
                              ("orbit-normal Q_ref, Table 5.2 (Eq. 5.6)", orbit_normal.q_ref,
                               0.69304)):
        value = fn(150.0, 150.0, L, omega) * 1e12
        agrees = abs(value - quoted) <= 5e-6 * max(abs(quoted), 1.0)
        rows.append(Row(label, f"{quoted:g} uC^2", f"{value:.6g} uC^2", agrees,
                        "m1 = m2 = 150 kg, L = 25 m" + (
                            "; erratum: the table's unit is C^2 x 1e-12" if quoted > 0.5
                            else "")))
    exact = radial.q_ref_exact(150.0, 150.0, L, omega)
    lin = radial.q_ref(150.0, 150.0, L, omega)
    rows.append(Row("radial Q_ref, exact nonlinear equilibrium", "(not given)",
                    f"{exact * 1e12:.9g} uC^2 (rel. diff. {exact / lin - 1:.2g})", None,
                    "both craft on the radial line, rigid rotation, two-body gravity"))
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
    eq444 = sympy.expand(poly - expected) == 0
    col = first_column(sympy.Poly(poly, lam).all_coeffs())
    # Eq. 4.45 from the Routh array: C2 > 0 and C1 > 9 make every entry positive
    region_ok = hurwitz(char_poly(radial, 25.0, {"C1": 12.0, "C2": 1.0}))
    n_values = np.linspace(9.0 + 1e-3, 20.0, 120 if ctx.full else 60)
    fig, axes = new_figure(1, 2, width=10, height=4)
    for ax, alpha in zip(axes[0], (2.0, 2.28)):
        ds = root_locus(radial, 25.0, lambda n, a=alpha: _gains_na(n, a), "n", n_values)
        draw_root_locus(ds, ax=ax, parameter="n", title=f"alpha = {alpha}")
    c = char_poly(radial, 25.0, _gains_na(12.0, 2.28))
    rows = [
        Row("characteristic polynomial (Eq. 4.44)",
            "l^4 + C2 l^3 + (C1 - 2) l^2 + 3 C2 l + 3 (C1 - 9)",
            sympy.sstr(sympy.collect(poly, lam)), eq444, "det(lI - A) of the model"),
        Row("Eq. 4.44 at n = 12, alpha = 2.28", "1, 3.94908, 10, 11.8472, 9",
            ", ".join(f"{v:.6g}" for v in c), bool(np.allclose(c, [1, 3.94907584, 10,
                                                                  11.8472275, 9], rtol=1e-6)),
            ""),
        Row("Routh-Hurwitz conditions (Eq. 4.45)", "C1~ > 9, C2~ > 0",
            "first column: " + "; ".join(sympy.sstr(sympy.factor(v)) for v in col), region_ok,
            "positive iff C2~ > 0 and C1~ > 9"),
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
    conv = float(t_orbit[np.nonzero(np.abs(lin.dL.values) > 0.05 * 0.5)[0][-1]])
    last_day = ds.time >= float(ds.time[-1]) - 86400.0
    theta_amp = float(np.abs(nl.theta.where(last_day, drop=True)).max())
    # frequency of theta from its zero crossings
    z = np.nonzero(np.diff(np.sign(nl.theta.values)))[0]
    freq = (len(z) - 1) / 2 / float(ds.time[z[-1]] - ds.time[z[0]]) * 2 * np.pi / omega
    q1_final = float(nl.q1[-1]) * 1e6
    rows = [
        Row("steady q1 (Fig. 4.5b)", "about 1.44 uC", f"{q1_final:.4g} uC",
            _close(q1_final, 1.44, 0.01), "nonlinear, at 3 days"),
        Row("dL, psi converged (linear, Sec. 4.5)", "after about 0.9 orbits",
            f"|dL| < 5 % of dL(0) after {conv:.2f} orbits", _close(conv, 0.9, 0.35), ""),
        Row("theta: free oscillation", "2 Omega, amplitude 0.1 rad",
            f"{freq:.4f} Omega, amplitude {theta_amp:.4f} rad",
            _close(freq, 2.0, 0.01) and _close(theta_amp, 0.1, 0.05),
            "nonlinear run; amplitude over the last day (the in-plane transient exchanges "
            "a few per cent with theta first)"),
        Row("centre of mass on the circular orbit", "Coulomb forces are internal",
            f"max offset {float(nl.cm_offset.max()) * 1e3:.3g} mm over 3 days", None,
            "residual from the tidal (gravity-gradient) force on the extended pair"),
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
            f"{r[0.1, 'linearized']:.4g} m", None, f"last day of {days:g}"),
        Row("residual amplitude, theta(0) = 0.1, exact Q_ref", "(claimed to vanish)",
            f"{r[0.1, 'exact']:.4g} m", None, "unchanged: Q_ref is not the cause"),
        Row("residual amplitude, theta(0) = 0", "-",
            f"{r[0.0, 'linearized']:.3g} m (linearized), {r[0.0, 'exact']:.3g} m (exact)", None,
            "decays to the integration floor"),
        Row("predicted residual amplitude from theta coupling", "-",
            f"{pred['dL']:.4g} m at 4 Omega", _close(r[0.1, 'linearized'], pred["dL"], 0.1),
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
