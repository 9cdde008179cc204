"""The relative equation of motion of two charged craft on a line (Eqs. 3.6, 3.8).

``d'' = +-A f(d)`` with the force shape ``f(d) = S(d / lambda_d) / d^2`` (``S`` the
screening factor of :mod:`coulomb_tether.screening`) and the coefficient
``A = r1 r2 V^2 / (k_c mu)``: Eq. 3.6 divided by the reduced mass ``mu``, with
``V1 V2 = +-V^2``. Every solver of the package's chapter 3 uses these functions.
"""

import math

from numba import njit

from ..constants import K_C
from ..screening import screening_factor, screening_slope


@njit(cache=True, inline="always", error_model="numpy")
def force_shape(d, inv_lam, yukawa):
    """``f(d) = S(d / lambda_d) / d^2``, the force per ``r1 r2 V1 V2 / k_c``.

    Parameters
    ----------
    d : float, m
        Separation.
    inv_lam : float, 1/m
        ``1 / lambda_d`` (0 in vacuum).
    yukawa : bool
        The screening law (:func:`coulomb_tether.screening.screening_factor`).

    Returns
    -------
    float, 1/m^2
    """
    return screening_factor(d * inv_lam, yukawa) / (d * d)


@njit(cache=True, error_model="numpy")
def force_shape_slope(d, inv_lam, yukawa):
    """``f(d)`` of :func:`force_shape` and its derivative ``f'(d)``.

    Parameters
    ----------
    d : float, m
    inv_lam : float, 1/m
    yukawa : bool

    Returns
    -------
    (float, 1/m^2; float, 1/m^3)
    """
    x = d * inv_lam
    s = screening_factor(x, yukawa)
    return s / (d * d), (screening_slope(x, yukawa) * inv_lam - 2.0 * s / d) / (d * d)


@njit(cache=True, error_model="numpy")
def coef_to_voltage(a_coef, mu, r1, r2):
    """``V`` from ``A = r1 r2 V^2 / (k_c mu)``.

    Parameters
    ----------
    a_coef : float, m^3/s^2
    mu : float, kg
        Reduced mass.
    r1, r2 : float, m
        Radii.

    Returns
    -------
    float, V
    """
    return math.sqrt(a_coef * K_C * mu / (r1 * r2))


def voltage_to_coef(voltage, mu, r1, r2):
    """``A = r1 r2 V^2 / (k_c mu)``, the inverse of :func:`coef_to_voltage`.

    Parameters
    ----------
    voltage : float, V
    mu : float, kg
    r1, r2 : float, m

    Returns
    -------
    float, m^3/s^2
    """
    return r1 * r2 * voltage**2 / (K_C * mu)


def relative_motion(_t, y, a_signed, inv_lam, yukawa):
    """Right-hand side of Eq. 3.8 in ``d``, with the sensitivities the state carries.

    ``y = [d, v]``, optionally followed by ``[d_a, v_a]`` (derivatives with respect to
    ``ln A``) and ``[d_t, v_t]`` (with respect to the switch time ``t0``).

    Parameters
    ----------
    _t : float, s
        Time (unused: each phase is autonomous; ``solve_ivp`` passes it).
    y : sequence of float
        State, length 2, 4 or 6 (m, m/s and their sensitivities).
    a_signed : float, m^3/s^2
        ``+A`` (repulsive phase) or ``-A`` (attractive phase).
    inv_lam : float, 1/m
    yukawa : bool

    Returns
    -------
    list of float
        ``dy/dt``.
    """
    f, fp = force_shape_slope(y[0], inv_lam, yukawa)
    dy = [y[1], a_signed * f]
    if len(y) > 2:
        dy += [y[3], a_signed * (f + fp * y[2])]
    if len(y) > 4:
        dy += [y[5], a_signed * fp * y[4]]
    return dy
