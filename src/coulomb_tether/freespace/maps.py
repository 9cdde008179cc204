"""Maps of voltage and switch time over manoeuvre times and separations (Figs. 3.6-3.8)."""

import numpy as np

from .force import coef_to_voltage
from .problem import OK, SHOOT_FAIL, STATUS_MESSAGES, check_params, craft_doc
from .quadrature import semi_analytic
from .shooting import shoot
from .solve import check_method


@craft_doc
def voltage_map(d0, duration, *, d1=None, increment=None, m1=50.0, m2=50.0, r1=0.5,
                r2=0.5, debye_length=100.0, screening="dissertation",
                method="semi-analytic"):
    """Voltage and switch time over a grid of manoeuvre times and separations.

    Exactly one of ``d0`` and ``d1`` (or ``increment``) is an array:
    ``d0`` scalar with ``d1`` an array maps the final separation (Figs. 3.6, 3.7);
    ``d0`` an array with ``increment`` scalar maps the initial separation for
    ``d1 = d0 + increment`` (Fig. 3.8).

    Parameters
    ----------
    d0 : float or array_like, m
        Initial separation(s).
    duration : array_like, s
        Manoeuvre times ``t_max``.
    d1 : array_like, m, optional
        Final separations (with scalar ``d0``).
    increment : float, m, optional
        ``d1 - d0`` (with array ``d0``).
    {craft}
    method : {"semi-analytic", "shooting"}
        Compiled energy quadrature, or Newton shooting marching across the grid as in
        Fig. 3.4, each point continued from its converged neighbour, with a homotopy
        where that fails.

    Returns
    -------
    xarray.Dataset
        Dimensions ``duration`` (s) and ``d1`` or ``d0`` (m). Variables ``voltage`` (V),
        ``log10_voltage``, ``switch_time`` (s), ``switch_separation`` (m),
        ``converged`` (0/1) and ``status`` (integer code, see its ``flag_meanings``).
        Attribute ``n_failed`` counts the points where a solution exists but the solver
        did not converge.
    """
    import xarray as xr

    mu, inv_lam, yukawa = check_params(m1, m2, r1, r2, debye_length, screening)
    check_method(method)
    duration = np.atleast_1d(np.asarray(duration, float))
    if d1 is not None and increment is None and np.ndim(d0) == 0:
        xdim, xval = "d1", np.atleast_1d(np.asarray(d1, float))
        D0 = np.full((duration.size, xval.size), float(d0))
        D1 = np.broadcast_to(xval, D0.shape)
    elif increment is not None and d1 is None:
        xdim, xval = "d0", np.atleast_1d(np.asarray(d0, float))
        D0 = np.broadcast_to(xval, (duration.size, xval.size))
        D1 = D0 + float(increment)
    else:
        raise ValueError("voltage_map: pass a scalar d0 with an array d1, or an array d0 "
                         "with a scalar increment")
    T = np.broadcast_to(duration[:, None], D0.shape)
    volt, t0, ds, status, _ = semi_analytic(D0, D1, T, mu, r1, r2, inv_lam, yukawa)
    exists = status == OK
    if method == "shooting":
        volt, t0, ds = _shooting_map(D0, D1, T, exists, mu, r1, r2, inv_lam, yukawa)
        status = np.where(exists & ~np.isfinite(volt), SHOOT_FAIL, status)
    converged = np.isfinite(volt)
    n_failed = int(np.count_nonzero(exists & ~converged))
    dims = ("duration", xdim)
    flags = " ".join(STATUS_MESSAGES[k].split(":")[0].replace(" ", "_")
                     for k in sorted(STATUS_MESSAGES))
    with np.errstate(divide="ignore", invalid="ignore"):
        logv = np.log10(volt)
    return xr.Dataset(
        {
            "voltage": (dims, volt, {"units": "V", "long_name": "voltage magnitude V"}),
            "log10_voltage": (dims, logv, {"units": "1", "long_name": "log10(V / 1 V)"}),
            "switch_time": (dims, t0, {"units": "s", "long_name": "switch time t0"}),
            "switch_separation": (dims, ds, {"units": "m",
                                             "long_name": "separation at the switch"}),
            "converged": (dims, converged.astype(np.int8), {"units": "1"}),
            "status": (dims, status.astype(np.int8),
                       {"units": "1", "flag_values": np.arange(len(STATUS_MESSAGES),
                                                               dtype=np.int8),
                        "flag_meanings": flags}),
        },
        coords={
            "duration": ("duration", duration, {"units": "s", "long_name": "manoeuvre time"}),
            xdim: (xdim, xval, {"units": "m", "long_name": "final separation" if xdim ==
                                "d1" else "initial separation"}),
        },
        attrs={
            "title": "Free-space bang-bang reconfiguration voltage map (chapter 3)",
            "method": method, "m1_kg": m1, "m2_kg": m2, "r1_m": r1, "r2_m": r2,
            "debye_length_m": float(debye_length), "screening": screening,
            "n_failed": n_failed, "n_no_solution": int(np.count_nonzero(~exists)),
            **({"d0_m": float(d0)} if xdim == "d1" else {"increment_m": float(increment)}),
        },
    )


def _shooting_map(D0, D1, T, exists, mu, r1, r2, inv_lam, yukawa):
    """Fig. 3.4 marching: the first column across times, then each row across the
    separations, each point started from its converged neighbour.

    Returns ``(V, t0, d_switch)`` arrays, NaN where shooting failed or no solution
    exists.
    """
    A = np.full(D0.shape, np.nan)
    t0 = np.full(D0.shape, np.nan)
    ds = np.full(D0.shape, np.nan)

    def solve_point(i, j, nb):
        # the neighbour's solution with t0 scaled to the new manoeuvre time, A by T^-2
        start = None
        if nb is not None and np.isfinite(A[nb]):
            r = T[nb] / T[i, j]
            start = (A[nb] * r * r, t0[nb] / r)
        a, s, d, ok, _, _ = shoot(D0[i, j], D1[i, j], T[i, j], r1 + r2, inv_lam, yukawa,
                                  start)
        if ok:
            A[i, j], t0[i, j], ds[i, j] = a, s, d

    for i in range(D0.shape[0]):
        if exists[i, 0]:
            solve_point(i, 0, (i - 1, 0) if i > 0 else None)
    for i in range(D0.shape[0]):
        for j in range(1, D0.shape[1]):
            if exists[i, j]:
                solve_point(i, j, (i, j - 1))
    volt = np.array([coef_to_voltage(a, mu, r1, r2) for a in A.ravel()]).reshape(A.shape)
    return volt, t0, ds
