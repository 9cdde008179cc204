"""Figures of a reconfiguration manoeuvre (chapters 6, 8 and 9).

Tracking of the reference (Figs. 6.6, 8.5), the charge against its moving reference
and its limit (Figs. 6.5b-6.9b, 8.4b, 9.5b-9.8b) and the tanh transition of chapter 8
(Figs. 8.1-8.3). Time histories of the states reuse :mod:`.timeseries`; the stability
regions reuse :mod:`.stability`.
"""

import numpy as np

from .timeseries import STYLE, _models, _time_axis, plot_variable


def tracking(ds, *, ax, rate=False, time_unit="orbit"):
    """``L(t)`` against ``L_ref(t)`` or, with ``rate``, ``L_dot(t)`` against
    ``L_dot_ref(t)`` (Figs. 6.6, 8.5).

    The dataset carries the separation, not its rate; ``L_dot`` is the second-order
    central difference of the sampled ``L`` (the samples are far denser than the
    closed-loop periods).

    Parameters
    ----------
    ds : xarray.Dataset
        Output of :func:`coulomb_tether.simulate` (variables ``L`` in m, ``L_ref`` in m,
        ``L_ref_rate`` in m/s).
    ax : matplotlib.axes.Axes
    rate : bool
        Plot the rates (m/s) instead of the lengths (m).
    time_unit : {"orbit", "hour", "s"}
    """
    t, xlabel = _time_axis(ds, time_unit)
    seconds = np.asarray(ds["time"], dtype=float)
    for m in _models(ds):
        L = np.asarray(ds["L"] if m is None else ds["L"].sel(model=m))
        y = separation_rate(seconds, L) if rate else L
        ax.plot(t, y * (1e5 if rate else 1.0), label=m or "L", **STYLE.get(m, {}))
    ref = np.asarray(ds["L_ref_rate"] if rate else ds["L_ref"])
    ax.plot(t, ref * (1e5 if rate else 1.0), color="k", lw=0.9, ls=":", label="reference")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(r"$\dot L$ [$10^{-5}$ m/s]" if rate else r"$L$ [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")


def separation_rate(t, L):
    """``dL/dt`` (m/s) of samples ``L`` (m) at times ``t`` (s): second-order differences."""
    return np.gradient(np.asarray(L, dtype=float), np.asarray(t, dtype=float))


def charge(ds, q_ref, *, ax, q_max=None, time_unit="orbit"):
    """Charge ``q1`` of both models with the reference charge and the charge limit.

    Samples where the commanded charge was clipped to the limit (``saturated``) are
    marked on the curve of their model.

    Parameters
    ----------
    ds : xarray.Dataset
    q_ref : array (time,), C
        Charge of craft 1 that produces the reference charge product at each instant.
    q_max : float, C, optional
        Charge limit of each craft, drawn as dashed lines at +-q_max.
    """
    plot_variable(ds, "q1", ax=ax, time_unit=time_unit)
    t, _ = _time_axis(ds, time_unit)
    ax.plot(t, np.asarray(q_ref) * 1e6, color="k", lw=0.9, ls=":", label="reference")
    if q_max is not None:
        for sign in (1.0, -1.0):
            ax.axhline(sign * q_max * 1e6, color="tab:red", lw=0.9, ls="--",
                       label="charge limit" if sign > 0 else None)
    if "saturated" in ds:
        for m in _models(ds):
            sat = np.asarray(ds["saturated"] if m is None else ds["saturated"].sel(model=m))
            on = sat > 0
            q = np.asarray(ds["q1"] if m is None else ds["q1"].sel(model=m))
            ax.plot(t[on], q[on] * 1e6, "x", color="tab:red", ms=4,
                    label=f"saturated ({m}: {int(on.sum())} samples)")
    ax.legend(fontsize="small")


def transition(t, y, *, ax, ylabel, t0=0.0, sigma=1.0, title=None):
    """A tanh transition against ``(t - t0) / sigma`` (Figs. 8.1-8.3).

    Parameters
    ----------
    t : array, s
    y : array
        The function (its unit in ``ylabel``).
    t0 : float, s
        Centre of the transition.
    sigma : float, s
        Its width.
    """
    x = (np.asarray(t, dtype=float) - t0) / sigma
    ax.plot(x, y, lw=1.4)
    ax.axvline(0.0, color="0.5", lw=0.8)
    for edge in (-16.0, 16.0):
        ax.axvline(edge, color="0.5", lw=0.8, ls=":")
    ax.set_xlabel(r"$(t - t_0)/\sigma$ [-]" + f"  ($\\sigma$ = {sigma:g} s)")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    if title:
        ax.set_title(title)
