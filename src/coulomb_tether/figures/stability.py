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
