"""Root-locus figures (Figs. 4.4, 5.4, 5.6)."""

import numpy as np


def root_locus(ds, *, ax, parameter, title=None):
    """Draw the roots of a :func:`coulomb_tether.stability.rootlocus.root_locus` dataset.

    Roots are coloured by the swept ``parameter``; start points are circles, end
    points crosses.
    """
    values = np.asarray(ds[parameter])
    re, im = np.asarray(ds["real"]), np.asarray(ds["imag"])
    sc = None
    for k in range(re.shape[1]):
        sc = ax.scatter(re[:, k], im[:, k], c=values, s=8, cmap="viridis")
        ax.plot(re[0, k], im[0, k], "o", mfc="none", mec="k", ms=6)
        ax.plot(re[-1, k], im[-1, k], "x", color="k", ms=6)
    ax.axvline(0.0, color="0.5", lw=0.8)
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xlabel(r"Re($\lambda$) [$\Omega$]")
    ax.set_ylabel(r"Im($\lambda$) [$\Omega$]")
    ax.grid(True, alpha=0.3)
    if title:
        ax.set_title(title)
    if sc is not None:
        ax.figure.colorbar(sc, ax=ax, label=parameter)


def hurwitz_region(k, alpha, mask, *, ax, title=None):
    """Shade where the frozen system is Hurwitz in the (k, alpha) plane (Figs. 6.3,
    9.1, 9.3).

    Parameters
    ----------
    k : array (nk,), 1/rad
        ``L'_ref / L_ref`` per radian of orbit angle (tau = Omega t).
    alpha : array (na,)
        The damping design factor (nondimensional).
    mask : array of bool (na, nk)
        :func:`coulomb_tether.stability.reconfiguration.hurwitz_region`.
    """
    ax.contourf(np.asarray(k), np.asarray(alpha), np.asarray(mask, dtype=float),
                levels=[0.5, 1.5], colors=["tab:blue"], alpha=0.4)
    ax.contour(np.asarray(k), np.asarray(alpha), np.asarray(mask, dtype=float),
               levels=[0.5], colors="tab:blue", linewidths=1.0)
    ax.axvline(0.0, color="0.5", lw=0.8)
    ax.set_xlabel(r"$k = L'_{ref}/L_{ref}$ [1/rad]")
    ax.set_ylabel(r"$\alpha$ [-]")
    ax.grid(True, alpha=0.3)
    if title:
        ax.set_title(title)


def rate_bounds(hurwitz_k, rosenbrock_k, *, ax, l_ref=(0.0, 50.0), kulla=None,
                path=None, title=None):
    """Hurwitz, Rosenbrock and Kulla lines ``L'_ref = k* L_ref`` (Figs. 6.4, 9.2, 9.4).

    Parameters
    ----------
    hurwitz_k, rosenbrock_k : (float or None, float or None) or None
        Intervals of ``k``, 1/rad (``None``: unbounded side, or no interval).
    l_ref : (float, float), m
        Range of the reference length drawn.
    kulla : float, optional
        Kulla's limit of ``L'/L``, 1/rad (Eq. 6.25), drawn as a dashed line.
    path : (array, array), optional
        A profile's ``(L_ref, L'_ref)`` in m and m/rad, drawn on top.
    """
    L = np.linspace(l_ref[0], l_ref[1], 2)
    span = []
    for interval, colour, label in ((hurwitz_k, "tab:blue", "Routh-Hurwitz"),
                                    (rosenbrock_k, "tab:green", "Rosenbrock")):
        if interval is None:
            continue
        lo, hi = interval
        span += [v for v in (lo, hi) if v is not None]
        big = 10.0 * max(1.0, *(abs(v) for v in (lo, hi) if v is not None))
        ax.fill_between(L, (lo if lo is not None else -big) * L,
                        (hi if hi is not None else big) * L, color=colour, alpha=0.2,
                        label=label)
    if kulla is not None:
        ax.plot(L, kulla * L, "k--", lw=1.0, label=f"Kulla $L'/L = {kulla:g}$")
        span.append(kulla)
    if path is not None:
        ax.plot(path[0], path[1], "r-", lw=1.5, label="profile")
    top = 1.2 * max([abs(v) for v in span] + [0.1]) * l_ref[1]
    ax.set_ylim(-top, top)
    ax.set_xlim(*l_ref)
    ax.set_xlabel(r"$L_{ref}$ [m]")
    ax.set_ylabel(r"$L'_{ref} = \dot L_{ref}/\Omega$ [m/rad]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    if title:
        ax.set_title(title)
