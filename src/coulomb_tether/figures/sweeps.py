"""Figures of sweeps: Monte Carlo robustness maps and rate limits across gains."""

import numpy as np


def robustness_map(ds, success, *, x, y, ax, title=None):
    """Fraction of a sweep's draws that succeed, over two grid axes.

    Parameters
    ----------
    ds : xarray.Dataset
        A sweep dataset with dimensions ``x``, ``y`` and ``draw``.
    success : xarray.DataArray of bool
        Per point (same dimensions): whether the run counts as a success.
    x, y : (str, str)
        ``(dimension, axis label with unit)`` of each axis.
    """
    frac = success.mean("draw").transpose(y[0], x[0])
    xs, ys = ds[x[0]].values, ds[y[0]].values
    mesh = ax.pcolormesh(xs, ys, frac.values, shading="nearest", cmap="viridis",
                         vmin=0.0, vmax=1.0)
    ax.figure.colorbar(mesh, ax=ax, label="fraction of runs")
    ax.set_xlabel(x[1])
    ax.set_ylabel(y[1])
    if title:
        ax.set_title(title, fontsize=9)
    return frac


def contraction_limits(c1, certified, simulated, *, ax, cap=None, title=None):
    """Fastest contraction rate |k| (1/rad) against C1~: certified and simulated.

    Parameters
    ----------
    c1 : sequence of float
        C1~ (nondimensional).
    certified, simulated : sequence of float or None, 1/rad
        |k| of Rosenbrock's bound and of the fastest simulated ramp that held (None: no
        bound, or every rate up to ``cap`` held; drawn at ``cap`` with an open marker).
    """
    def arrays(values):
        v = np.array([np.nan if k is None else abs(k) for k in values], dtype=float)
        open_ = np.array([k is None for k in values])
        return v, open_

    c1 = np.asarray(c1, dtype=float)
    cert, _ = arrays(certified)
    sim, beyond = arrays(simulated)
    ax.plot(c1, cert, "o-", color="tab:blue", label="certified (Rosenbrock)")
    ax.plot(c1, sim, "s-", color="tab:purple", label="simulated, nonlinear (held)")
    if cap is not None and beyond.any():
        ax.plot(c1[beyond], np.full(beyond.sum(), cap), "s", mfc="none",
                color="tab:purple", label=f"all held up to |k| = {cap:g}")
    ax.set_xlabel("C1~ (nondimensional)")
    ax.set_ylabel("fastest contraction |k| = |L'_ref|/L_ref (1/rad)")
    ax.set_ylim(bottom=0.0)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title, fontsize=9)
