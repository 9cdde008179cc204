"""Figures of chapter 3 (free-space bang-bang reconfiguration), headless.

Each function draws one figure family on the given axes from data produced by
:mod:`coulomb_tether.freespace` and returns the axes. SI data; time axes in hours.
"""

import matplotlib

matplotlib.use("Agg")  # headless; harmless when already selected

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

_HOUR = 3600.0

_HISTORY_LABELS = {
    "voltage": "voltage $V_1$ (V)",
    "force": "Coulomb force (N)",
    "x1": "position of craft 1, $x_1$ (m)",
    "d": "separation $d$ (m)",
}


def _axes(ax):
    if ax is None:
        _, ax = plt.subplots()
    return ax


def plot_histories(histories, var, *, ax=None, labels=None):
    """Time histories of a bang-bang manoeuvre (Fig. 3.3 a-c).

    Parameters
    ----------
    histories : sequence of xarray.Dataset
        Outputs of :func:`coulomb_tether.freespace.replay`.
    var : str
        ``"voltage"`` (V), ``"force"`` (N), ``"x1"`` or ``"d"`` (m).
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (a new figure when omitted).
    labels : sequence of str, optional
        Legend entries, one per history.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    for i, h in enumerate(histories):
        lab = labels[i] if labels is not None else None
        ax.plot(h["time"].values / _HOUR, h[var].values, label=lab)
    ax.set_xlabel("time (h)")
    ax.set_ylabel(_HISTORY_LABELS.get(var, var))
    if labels is not None:
        ax.legend(fontsize="small")
    ax.grid(True, alpha=0.3)
    return ax


def plot_sweep(ds, var, *, ax=None, label=None):
    """Switch time or voltage against the final separation (Fig. 3.5 a, b).

    Parameters
    ----------
    ds : xarray.Dataset
        A :func:`coulomb_tether.freespace.voltage_map` output with one ``duration``.
    var : str
        ``"switch_time"`` (plotted in h) or ``"voltage"`` (V).
    ax : matplotlib.axes.Axes, optional
        Axes to draw on.
    label : str, optional
        Legend entry.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    xdim = "d1" if "d1" in ds.dims else "d0"
    y = ds[var].isel(duration=0).values
    if var == "switch_time":
        y = y / _HOUR
        ax.set_ylabel("switch time $t_0$ (h)")
    else:
        ax.set_ylabel("voltage $V$ (V)")
    x = ds[xdim].values
    if xdim == "d1" and "d0_m" in ds.attrs:
        x = x - ds.attrs["d0_m"]
        ax.set_xlabel("increase in separation $d_1 - d_0$ (m)")
    else:
        ax.set_xlabel(f"{ds[xdim].attrs.get('long_name', xdim)} (m)")
    ax.plot(x, y, label=label)
    if label is not None:
        ax.legend(fontsize="small")
    ax.grid(True, alpha=0.3)
    return ax


def plot_voltage_map(ds, *, ax=None, levels=None, failed=None, title=None):
    """Contour map of ``log10`` of the voltage (Figs. 3.6-3.8).

    Parameters
    ----------
    ds : xarray.Dataset
        A :func:`coulomb_tether.freespace.voltage_map` output.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on.
    levels : array_like, optional
        Contour levels of ``log10(V / 1 V)``; default every 0.25.
    failed : xarray.Dataset, optional
        A coarser map (e.g. by shooting) whose unconverged points are marked with
        crosses; the map's own unconverged points are always marked.
    title : str, optional
        Axes title; the failure count is appended.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _axes(ax)
    xdim = "d1" if "d1" in ds.dims else "d0"
    x = ds[xdim].values
    y = ds["duration"].values / _HOUR
    z = ds["log10_voltage"].values
    if levels is None:
        finite = z[np.isfinite(z)]
        lo, hi = (np.floor(finite.min() * 4) / 4, np.ceil(finite.max() * 4) / 4) \
            if finite.size else (0.0, 1.0)
        levels = np.arange(lo, hi + 0.125, 0.25)
    cs = ax.contourf(x, y, z, levels=levels, cmap="viridis")
    lines = ax.contour(x, y, z, levels=levels[::2], colors="k", linewidths=0.5)
    ax.clabel(lines, fmt="%.2f", fontsize=7)
    ax.figure.colorbar(cs, ax=ax, label=r"$\log_{10}(V\,/\,1\,\mathrm{V})$")
    for src, marker in ((ds, "x"), (failed, "+")):
        if src is None:
            continue
        # a solution exists but the solver failed (root or shooting failure)
        bad = np.isin(src["status"].values, (5, 7))
        if bad.any():
            jj, ii = np.meshgrid(src[xdim].values, src["duration"].values / _HOUR)
            ax.plot(jj[bad], ii[bad], marker, color="r", ms=4, ls="none",
                    label="not converged")
    ax.set_xlabel(f"{ds[xdim].attrs.get('long_name', xdim)} (m)")
    ax.set_ylabel("manoeuvre time $t_{max}$ (h)")
    n_failed = ds.attrs.get("n_failed", 0)
    info = f"{ds.attrs.get('method', '')}: {n_failed} unconverged"
    if failed is not None:
        info += f"; {failed.attrs.get('method', '')}: {failed.attrs.get('n_failed', 0)} of " \
            f"{failed['voltage'].size}"
    ax.set_title(f"{title}\n{info}" if title else info, fontsize="small")
    return ax
