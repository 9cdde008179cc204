"""Root loci of the coupled closed-loop modes (Figs. 4.4, 5.4, 5.6)."""

import numpy as np
import xarray as xr


def root_locus(config, l_ref, gain_of, parameter, values):
    """Roots of the coupled characteristic polynomial along a gain path.

    Parameters
    ----------
    config : configuration module
    l_ref : float, m
    gain_of : callable
        ``gain_of(value) -> dict`` of nondimensional gains.
    parameter : str
        Name of the swept parameter (e.g. ``"n"``).
    values : array
        Swept values.

    Returns
    -------
    xarray.Dataset
        ``roots`` (complex, units of Omega) over (``parameter``, ``root``).
    """
    from .polynomials import char_poly

    values = np.asarray(values, dtype=float)
    roots = []
    for v in values:
        r = np.roots(char_poly(config, l_ref, gain_of(v)))
        roots.append(r[np.lexsort((r.imag, r.real))])
    roots = np.array(roots)
    return xr.Dataset(
        {"real": ((parameter, "root"), roots.real, {"units": "Omega"}),
         "imag": ((parameter, "root"), roots.imag, {"units": "Omega"})},
        coords={parameter: values})
