"""Figures of chapter 2: mesh study (Fig. 2.4) and error maps (Fig. 2.6).

Each function draws on the given ``ax`` from a dataset produced by
:mod:`coulomb_tether.electrostatics` and returns ``ax``; no ``plt.show()``.
"""

import numpy as np


def plot_mesh_study(ds, *, ax, threshold=1.0, chosen_deg=10.0):
    """Fig. 2.4: |Eq. 2.10 error| of the discretized model in vacuum against mesh size.

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`coulomb_tether.electrostatics.mesh_error_study`.
    ax : matplotlib.axes.Axes
        Axes to draw on.
    threshold : float, %
        Acceptance line (the dissertation's 1 %).
    chosen_deg : float, deg
        The chosen mesh size to mark (10 deg, Sec. 2.2).

    Returns
    -------
    matplotlib.axes.Axes
    """
    mesh = ds["mesh_deg"].values
    err = np.abs(ds["error_percent"].values)
    ax.semilogy(mesh, err, "o-", label="discretized vs point charge")
    ax.axhline(threshold, color="0.4", ls="--", lw=1, label=f"{threshold:g} % acceptance")
    sel = np.isclose(mesh, chosen_deg)
    if sel.any():
        ax.plot(mesh[sel], err[sel], "s", ms=9, mfc="none", color="C3",
                label=f"{chosen_deg:g} deg: {err[sel][0]:.3g} %")
    ax.set_xlabel(r"mesh size $\mathrm{d}\psi = \mathrm{d}\theta$ (deg)")
    ax.set_ylabel("|error| (%)")
    ax.set_title("Mesh study in vacuum (Fig. 2.4)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small")
    return ax


def plot_error_map(ds, *, ax, variable="error_percent", levels=None, colorbar=True):
    """Fig. 2.6: contour map of the Eq. 2.10 error over ``d / lambda_d`` and ``d / r``.

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`coulomb_tether.electrostatics.error_map`.
    ax : matplotlib.axes.Axes
        Axes to draw on.
    variable : str
        ``"error_percent"`` (discretized model) or ``"error_exact_percent"``.
    levels : int or sequence of float, optional
        Contour levels, %. By default 1-2-5 levels in magnitude (the error spans
        several decades in Fig. 2.6(b)), coloured on a matching uneven scale.
    colorbar : bool
        Add a colour bar labelled in %.

    Returns
    -------
    matplotlib.axes.Axes
    """
    x = ds["d_over_lambda"].values
    y = ds["d_over_r"].values
    z = ds[variable].values
    norm = None
    if levels is None:
        levels, norm = _error_levels(z)
    cs = ax.contourf(x, y, z, levels=levels, cmap="viridis", norm=norm, extend="neither")
    lines = ax.contour(x, y, z, levels=cs.levels, colors="k", linewidths=0.4)
    ax.clabel(lines, lines.levels[::2], fmt="%.3g", fontsize=7)
    if colorbar:
        ax.figure.colorbar(cs, ax=ax, label="error, Eq. 2.10 (%)")
    ax.set_xlabel(r"$d / \lambda_d$ (-)")
    ax.set_ylabel(r"$d / r$ (-)")
    panel = ds.attrs.get("panel", "")
    ax.set_title(f"Point charge vs discretized spheres (Fig. 2.6{panel and f'({panel})'})")
    return ax


def _error_levels(z):
    """1-2-5 contour levels covering ``z`` (%) and a norm spacing them evenly."""
    from matplotlib.colors import BoundaryNorm

    zmin, zmax = float(np.nanmin(z)), float(np.nanmax(z))
    top = max(abs(zmin), abs(zmax))
    low = max(top * 1e-4, 1e-3)
    mags = []
    for e in range(int(np.floor(np.log10(low))), int(np.ceil(np.log10(top))) + 1):
        mags += [m * 10.0**e for m in (1.0, 2.0, 5.0)]
    mags = [m for m in mags if low <= m]
    # keep the levels inside the data plus one beyond each end
    neg = sorted(-m for m in mags if zmin < 0 and m <= 2.5 * abs(zmin))
    pos = sorted(m for m in mags if zmax > 0 and m <= 2.5 * zmax)
    levels = np.array(neg + [0.0] + pos)
    inside = (levels >= zmin) & (levels <= zmax)
    i0 = max(int(np.argmax(inside)) - 1, 0) if inside.any() else 0
    i1 = len(levels) - max(int(np.argmax(inside[::-1])) - 1, 0) if inside.any() else len(levels)
    levels = levels[i0:i1]
    if levels.size < 2:
        levels = np.linspace(zmin, zmax, 11)
    return levels, BoundaryNorm(levels, 256)
