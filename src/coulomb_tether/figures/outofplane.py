"""Figures of the uncontrolled out-of-plane angle during a reconfiguration (chapter 7).

The closed form with its envelope (Fig. 7.1), against the linear and the nonlinear
simulations (Figs. 7.2-7.3), and the final amplitude over a family of manoeuvres
(Figs. 7.4-7.5).
"""

import numpy as np

DAY = 86400.0


def closed_form(t, solution, *, ax, label="closed form (Eq. 7.23)"):
    """The closed-form angle and its envelope ``+-sqrt(A^2 + B^2)/L`` (Fig. 7.1).

    Parameters
    ----------
    t : numpy.ndarray, s
        Times inside the constant-rate piece.
    solution : coulomb_tether.outofplane.ConstantRate
    ax : matplotlib.axes.Axes
    """
    env = solution.envelope(t)
    ax.plot(t / DAY, solution.angle(t), color="C0", lw=1.0, label=label)
    ax.plot(t / DAY, env, color="k", lw=0.9, ls="--", label="envelope (Eq. 7.38)")
    ax.plot(t / DAY, -env, color="k", lw=0.9, ls="--")
    ax.set_xlabel("time [day]")
    ax.set_ylabel("out-of-plane angle [rad]")
    ax.legend(loc="upper left", fontsize=8)


def against_simulation(ds, solution, t_end, *, ax, angle="theta"):
    """Closed form (during the manoeuvre) over the simulated angle (Figs. 7.2-7.3).

    Parameters
    ----------
    ds : xarray.Dataset
        :func:`coulomb_tether.simulate` output with ``model`` = linear, nonlinear.
    solution : coulomb_tether.outofplane.ConstantRate
    t_end : float, s
        End of the manoeuvre (the closed form is drawn up to it).
    ax : matplotlib.axes.Axes
    angle : str
        The dataset variable.
    """
    t = np.asarray(ds["time"], dtype=float)
    for model, style in (("nonlinear", dict(color="C3", lw=1.4)),
                         ("linear", dict(color="C2", lw=0.9, ls="-."))):
        ax.plot(t / DAY, ds[angle].sel(model=model), label=f"{model} simulation", **style)
    inside = t[t <= t_end]
    ax.plot(inside / DAY, solution.angle(inside), color="C0", lw=0.8, ls=":",
            label="closed form (Eq. 7.23)")
    ax.plot(inside / DAY, solution.envelope(inside), color="k", lw=0.9, ls="--",
            label="envelope (Eq. 7.38)")
    ax.plot(inside / DAY, -solution.envelope(inside), color="k", lw=0.9, ls="--")
    ax.axvline(t_end / DAY, color="0.6", lw=0.8)
    ax.set_xlabel("time [day]")
    ax.set_ylabel(f"{angle} [rad]")
    ax.legend(loc="upper left", fontsize=8)


def amplitude_curve(curve, *, ax, xlabel, xscale=1.0):
    """Final amplitude over a family of manoeuvres (Figs. 7.4, 7.5).

    Parameters
    ----------
    curve : coulomb_tether.outofplane_studies.AmplitudeCurve
    ax : matplotlib.axes.Axes
    xlabel : str
    xscale : float
        Factor applied to ``curve.x`` for the axis.
    """
    x = curve.x * xscale
    ax.plot(x, curve.envelope, "-", color="C0", label="closed-form envelope (Eq. 7.39)")
    ax.plot(x, curve.worst, "--", color="C1", label="worst starting phase")
    ax.plot(x, curve.linear, "s", mfc="none", color="C2", label="linear, after the manoeuvre")
    ax.plot(x, curve.nonlinear, "o", color="C3", ms=4, label="nonlinear simulation")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("final out-of-plane amplitude [rad]")
    ax.legend(fontsize=8)


def departure(results, *, ax):
    """Relative error of the linear amplitude against the initial angle.

    Parameters
    ----------
    results : dict
        Label -> :class:`coulomb_tether.outofplane_studies.Departure`.
    ax : matplotlib.axes.Axes
    """
    for i, (label, d) in enumerate(results.items()):
        ax.semilogx(d.theta0, 100 * d.error, "o-", ms=3, color=f"C{i}", label=label)
        if d.at is not None:
            ax.axvline(d.at, color=f"C{i}", lw=0.8, ls=":")
    th = next(iter(results.values())).threshold
    for s in (-1, 1):
        ax.axhline(100 * s * th, color="0.5", lw=0.8, ls="--")
    ax.set_xlabel("initial out-of-plane angle [rad]")
    ax.set_ylabel("nonlinear / linear final amplitude - 1 [%]")
    ax.legend(fontsize=8)
