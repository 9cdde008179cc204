"""One manoeuvre: voltage and switch time by either solver."""

import math

from ..constants import K_C
from .force import coef_to_voltage, force_shape
from .problem import (NO_ROOT, OK, STATUS_MESSAGES, BangBangSolution, check_params,
                      craft_doc)
from .quadrature import semi_analytic
from .shooting import shoot

METHODS = ("semi-analytic", "shooting")


def check_method(method):
    """Raise ValueError unless ``method`` is one of :data:`METHODS`."""
    if method not in METHODS:
        raise ValueError(f"method = {method!r}: expected 'semi-analytic' or 'shooting'")


def _solution(d0, volt, t0, ds, r1, r2, inv_lam, yukawa, method, iters):
    q1, q2 = r1 * volt / K_C, r2 * volt / K_C
    return BangBangSolution(
        voltage=float(volt), switch_time=float(t0), converged=True, message="converged",
        switch_separation=float(ds), charge1=float(q1), charge2=float(q2),
        peak_force=float(K_C * q1 * q2 * force_shape(d0, inv_lam, yukawa)), method=method,
        iterations=int(iters),
    )


@craft_doc
def solve_bangbang(d0, d1, duration, *, m1=50.0, m2=50.0, r1=0.5, r2=0.5,
                   debye_length=100.0, screening="dissertation", method="semi-analytic"):
    """Voltage and switch time of the bang-bang reconfiguration ``d0 -> d1`` (Eq. 3.9).

    Parameters
    ----------
    d0 : float, m
        Initial separation, craft at rest.
    d1 : float, m
        Final separation, craft at rest.
    duration : float, s
        Manoeuvre time ``t_max``.
    {craft}
    method : {"semi-analytic", "shooting"}
        Energy quadrature, or Newton shooting with homotopy (Section 3.3).

    Returns
    -------
    BangBangSolution
        ``converged`` is False, with the reason in ``message``, where no solution exists
        (``d1 <= d0``, overlapping spheres, non-finite input), the voltage overflows, or
        the solver failed.
    """
    mu, inv_lam, yukawa = check_params(m1, m2, r1, r2, debye_length, screening)
    check_method(method)
    d0 = float(d0)
    volt, t0, ds, status, iters = (float(x) for x in semi_analytic(
        d0, d1, duration, mu, r1, r2, inv_lam, yukawa))
    status = int(status)
    if method == "semi-analytic" and status == OK:
        return _solution(d0, volt, t0, ds, r1, r2, inv_lam, yukawa, method, iters)
    # shooting is tried where the quadrature says a representable solution exists
    if method == "semi-analytic" or status not in (OK, NO_ROOT):
        return BangBangSolution(math.nan, math.nan, False, STATUS_MESSAGES[status],
                                method=method, iterations=int(iters))
    a, t0, ds, ok, msg, iters = shoot(d0, float(d1), float(duration), r1 + r2, inv_lam,
                                      yukawa)
    if not ok:
        return BangBangSolution(math.nan, math.nan, False,
                                f"shooting did not converge: {msg}", method=method,
                                iterations=iters)
    return _solution(d0, coef_to_voltage(a, mu, r1, r2), t0, ds, r1, r2, inv_lam, yukawa,
                     method, iters)
