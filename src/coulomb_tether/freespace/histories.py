"""Time histories of a bang-bang manoeuvre, integrated independently of the solvers."""

import numpy as np

from ..constants import K_C
from ..errors import CollisionError, IntegrationError
from ..screening import debye_factor
from .force import relative_motion, voltage_to_coef
from .problem import check_params, craft_doc


@craft_doc
def replay(d0, voltage, switch_time, duration, *, m1=50.0, m2=50.0, r1=0.5, r2=0.5,
           debye_length=100.0, screening="dissertation", rtol=1e-12, n_points=401):
    """Integrate Eq. 3.8 under the bang-bang law of Eq. 3.9 with ``solve_ivp``.

    The switch is an integration boundary (a time event at ``t0``) so the integrator
    never steps across the discontinuous force; a terminal event stops at contact.

    Parameters
    ----------
    d0 : float, m
        Initial separation (rest).
    voltage : float, V
        Voltage magnitude ``V``.
    switch_time : float, s
        Switch time ``t0``.
    duration : float, s
        Manoeuvre time ``t_max``.
    {craft}
    rtol : float
        Relative tolerance of DOP853 (absolute tolerance ``rtol * d0``).
    n_points : int
        Output samples, uniform in time (the switch time and both ends included).

    Returns
    -------
    xarray.Dataset
        Over ``time`` (s): ``d`` (m), ``d_dot`` (m/s), ``x1``, ``x2`` (m, Eq. 3.3),
        ``voltage`` (V, signed ``V1``), ``force`` (N, Eq. 3.6, positive repulsive).

    Raises
    ------
    CollisionError
        The craft touch (``d = r1 + r2``).
    IntegrationError
        ``solve_ivp`` failed.
    """
    import xarray as xr
    from scipy.integrate import solve_ivp

    mu, inv_lam, yukawa = check_params(m1, m2, r1, r2, debye_length, screening)
    a_coef = voltage_to_coef(voltage, mu, r1, r2)
    t_all = np.union1d(np.linspace(0.0, duration, n_points), [switch_time])
    parts_t, parts_y, signs = [], [], []

    def hit(_t, y, *_args):  # solve_ivp passes the RHS's args to events too
        return y[0] - (r1 + r2)

    hit.terminal = True
    y = [d0, 0.0]
    for sign, (ta, tb) in ((1.0, (0.0, switch_time)), (-1.0, (switch_time, duration))):
        te = t_all[(t_all >= ta) & (t_all <= tb)]
        sol = solve_ivp(relative_motion, (ta, tb), y, method="DOP853", rtol=rtol,
                        atol=rtol * d0, t_eval=te, events=hit,
                        args=(sign * a_coef, inv_lam, yukawa))
        if sol.status == 1:
            raise CollisionError(sol.t_events[0][0], "separation reached r1 + r2")
        if not sol.success:
            raise IntegrationError(ta, sol.message)
        keep = slice(1, None) if parts_t else slice(None)
        parts_t.append(sol.t[keep])
        parts_y.append(sol.y[:, keep])
        signs.append(np.full(sol.t[keep].size, sign))
        y = sol.y[:, -1]
    t = np.concatenate(parts_t)
    yy = np.concatenate(parts_y, axis=1)
    sg = np.concatenate(signs)
    d = yy[0]
    q1, q2 = r1 * voltage / K_C, r2 * voltage / K_C
    force = sg * K_C * q1 * q2 / d**2 * debye_factor(d, debye_length, screening)
    x1 = d * m2 / (m1 + m2)
    return xr.Dataset(
        {
            "d": ("time", d, {"units": "m", "long_name": "separation"}),
            "d_dot": ("time", yy[1], {"units": "m/s", "long_name": "separation rate"}),
            "x1": ("time", x1, {"units": "m", "long_name": "position of craft 1 (Eq. 3.3)"}),
            "x2": ("time", x1 - d, {"units": "m", "long_name": "position of craft 2"}),
            "voltage": ("time", sg * voltage, {"units": "V", "long_name": "voltage V1"}),
            "force": ("time", force,
                      {"units": "N", "long_name": "Coulomb force (positive repulsive)"}),
        },
        coords={"time": ("time", t, {"units": "s"})},
        attrs={"d0_m": d0, "switch_time_s": switch_time, "duration_s": duration,
               "m1_kg": m1, "m2_kg": m2, "r1_m": r1, "r2_m": r2,
               "debye_length_m": float(debye_length), "screening": screening},
    )
