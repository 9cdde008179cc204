"""Time histories of simulations (Figs. 4.5, 5.7, 5.8): linear solid, nonlinear dashed."""

import numpy as np

from . import new_figure

STYLE = {"linear": {"ls": "-", "lw": 1.4}, "nonlinear": {"ls": "--", "lw": 1.2}}
LABELS = {"dL": r"$\delta L$ [m]", "psi": r"$\psi$ [rad]", "theta": r"$\theta$ [rad]",
          "phi": r"$\phi$ [rad]", "q1": r"$q_1$ [$\mu$C]", "q2": r"$q_2$ [$\mu$C]",
          "F1": r"$F_1$ [N]", "F2": r"$F_2$ [N]", "F3": r"$F_3$ [N]"}
SCALE = {"q1": 1e6, "q2": 1e6}


def _models(ds):
    return list(ds["model"].values) if "model" in ds.dims else [None]


def plot_variable(ds, var, *, ax, time_unit="orbit"):
    """Plot ``ds[var]`` against time for each model on ``ax``.

    Parameters
    ----------
    ds : xarray.Dataset
        Output of :func:`coulomb_tether.simulate`.
    var : str
        Variable name.
    ax : matplotlib.axes.Axes
    time_unit : {"orbit", "hour", "s"}
        Abscissa unit: orbits use the scenario's Omega (``ds.attrs["omega"]``).
    """
    t, xlabel = _time_axis(ds, time_unit)
    for m in _models(ds):
        y = ds[var] if m is None else ds[var].sel(model=m)
        style = STYLE.get(m, {"ls": "-"})
        ax.plot(t, np.asarray(y) * SCALE.get(var, 1.0), label=m or var, **style)
    ax.set_ylabel(LABELS.get(var, f"{var} [{ds[var].attrs.get('units', '')}]"))
    ax.set_xlabel(xlabel)
    ax.grid(True, alpha=0.3)


def _time_axis(ds, unit):
    t = np.asarray(ds["time"], dtype=float)
    if unit == "orbit" and "omega" in ds.attrs:
        return t * float(ds.attrs["omega"]) / (2 * np.pi), "time [orbits]"
    if unit == "hour":
        return t / 3600.0, "time [h]"
    return t, "time [s]"


def time_histories(ds, variables, *, axes=None, title=None):
    """One panel per variable, sharing the time axis; returns the figure."""
    if axes is None:
        fig, grid = new_figure(len(variables), 1, sharex=True)
        axes = grid[:, 0]
    else:
        fig = axes[0].figure
    for ax, var in zip(axes, variables):
        plot_variable(ds, var, ax=ax)
    for ax in axes[:-1]:
        ax.set_xlabel("")
    axes[0].legend(loc="upper right", fontsize="small")
    if title:
        axes[0].set_title(title)
    return fig
