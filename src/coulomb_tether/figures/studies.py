"""Figures of the studies beyond the dissertation: fastest ramps, smooth vs ramp."""

import numpy as np

from .stability import rate_bounds

_STYLE = {"linear": ("tab:red", "-"), "nonlinear": ("tab:purple", "-.")}


def rate_limits(limits, *, ax, l_ref=(0.0, 50.0), title=None):
    """Simulated fastest ramps beside the Hurwitz and Rosenbrock regions and Kulla's line.

    Each simulated limit ``k`` (1/rad) is drawn as the line ``L'_ref = k L_ref`` and the
    fastest ramp that held as the horizontal segment it travels (constant ``L'_ref``
    from ``L0`` to ``L0 +- change``). A limit the search never reached (every rate up
    to the cap held) is drawn at the cap, dotted, and labelled as a lower bound.

    Parameters
    ----------
    limits : sequence of coulomb_tether.studies.RateLimits
        The same gains, one per model.
    l_ref : (float, float), m
    """
    first = limits[0]
    rate_bounds(first.hurwitz_k, first.rosenbrock_k, ax=ax, l_ref=l_ref, kulla=first.kulla)
    L = np.linspace(l_ref[0], l_ref[1], 2)
    top = abs(ax.get_ylim()[1])
    for lim in limits:
        colour, style = _STYLE.get(lim.model, ("k", "-"))
        for sign, k, bracket in ((1.0, lim.expansion_k, lim.expansion_bracket),
                                 (-1.0, lim.contraction_k, lim.contraction_bracket)):
            if k is None and bracket[0] is None:
                continue                           # even the slowest rate failed
            bound = k is None
            kv = sign * (lim.k_cap if bound else abs(k))
            side = "expansion" if sign > 0 else "contraction"
            label = (f"{lim.model} {side}: |k| > {lim.k_cap:g} (all held)" if bound
                     else f"{lim.model} {side}: k = {kv:.3g}")
            ax.plot(L, kv * L, color=colour, ls=":" if bound else style, lw=1.5,
                    label=label)
            lo, hi = sorted((lim.L0, lim.L0 + sign * lim.change))
            K = kv * lo                            # the peak |k| is at the shorter end
            ax.plot([lim.L0, lim.L0 + sign * lim.change], [K, K], color=colour, lw=3,
                    alpha=0.6)
            top = max(top, 1.1 * abs(K))
    ax.set_ylim(-top, top)
    ax.legend(loc="best", fontsize="x-small")
    if title:
        ax.set_title(title)


def transition_peaks(result, *, ax, title=None):
    """Peak ``|dL|`` after each transition against the width sigma (log axis).

    Parameters
    ----------
    result : coulomb_tether.studies.SmoothVsRamp
    """
    s = np.asarray(result.sigmas)
    peaks = np.asarray(result.scan_peaks)
    sat = np.asarray(result.scan_saturated) > 0.0
    for side, (colour, name) in enumerate((("tab:blue", "start"), ("tab:orange", "end"))):
        ax.plot(s, peaks[:, side], "o-", color=colour, label=f"smooth, after the {name}")
        ax.plot(s[sat], peaks[sat, side], "x", color="k", ms=8)
        ax.axhline(result.ramp_peaks[side], color=colour, ls="--",
                   label=f"ramp, after the {name}")
        ax.axvline(result.sigma_min[side], color=colour, ls=":", lw=1.0)
        ax.plot(result.sigma[side], result.smooth_peaks[side], "*", color=colour, ms=12)
    ax.plot([], [], "x", color="k", label="charge saturated")
    ax.plot([], [], "*", color="0.3", ms=10, label="dissertation sigma")
    ax.plot([], [], ":", color="0.3", label="sigma_min (Eq. 8.10)")
    ax.set_xscale("log")
    ax.set_xlabel(r"$\sigma$ (both transitions) [s]")
    ax.set_ylabel(r"peak $|\delta L|$ [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="x-small")
    if title:
        ax.set_title(title)
