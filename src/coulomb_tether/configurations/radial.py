"""Orbit-radial (nadir) Coulomb tether: chapter 4 of the dissertation.

The tether lies along the orbit-radial axis o_r; its attitude relative to the Hill
frame is given by the 3-2-1 Euler angles (psi, theta) of Eq. 4.9 (the roll about the
tether is irrelevant for point masses). psi (yaw, in the orbit plane) couples with the
separation dL; theta (pitch, out of plane) is a decoupled oscillator at 2 Omega.

SI units except the linear model, which uses tau = Omega t (Eq. 4.42).
"""

import math
from decimal import Decimal, localcontext

import numpy as np

from .. import constants
from .base import (charge_unit, initial_fields_for, linear_model_of,
                   psi_dl_disturbance_entries, stack)

name = "radial"
angles = ("psi", "theta")          #: (coupled, decoupled) angle names
states = ("psi", "psi'", "dL", "dL'", "theta", "theta'")
gain_names = ("C1", "C2")
thrusters = ()                     #: thrust components used (none: charge only)
thrust_code = 0                    #: p[CONFIG] code of the compiled thrust law (none)
inputs = ("u_Q",)                  #: linear-model inputs (columns of B)
decoupled = {"theta": (4, 5)}      #: decoupled mode -> state indices


# ---------------------------------------------------------------------------
# Scenario fields
# ---------------------------------------------------------------------------

def control_fields():
    """The [control] keys of this configuration (nondimensional gains)."""
    from ..fields import GAIN_LIMIT, Field, gain

    return {
        "C1": gain("stiffness gain C1~ = C1/Omega^2 (Eq. 4.18)"),
        "C2": gain("damping gain C2~ = C2/Omega (Eq. 4.18)"),
        "n": gain("gain design C1~ = n (Eq. 4.46)", lo=9.0, hi=GAIN_LIMIT, bounds="(]",
                  why="n > 9 so that alpha sqrt(n - 9) is real, Eq. 4.46-4.47"),
        "alpha": gain("gain design C2~ = alpha sqrt(n - 9) (Eq. 4.47)", lo=0.0, hi=100.0,
                      bounds="(]", why="a positive damping design factor"),
        "reference_charge": Field("str", default="linearized", check=("linearized", "exact"),
                                  doc="Q_ref of Eq. 4.7 or of the exact nonlinear equilibrium"),
    }


def initial_fields():
    """The [initial] keys: deviations from the reference and their rates (SI)."""
    return initial_fields_for(angles)


def check_scenario(data):
    """Cross-field checks: the gains are given either as (C1, C2) or as (n, alpha).

    The range of each gain (n > 9 included) is declared by :func:`control_fields`.
    """
    from ..errors import ScenarioError

    control = data["control"]
    direct = [k for k in ("C1", "C2") if k in control]
    design = [k for k in ("n", "alpha") if k in control]
    if direct and design:
        raise ScenarioError(f"control.{design[0]}", "give the gains either as control.C1, "
                            "control.C2 or as control.n, control.alpha, not both")
    given = direct or design
    pair = ("C1", "C2") if direct else ("n", "alpha")
    missing = [k for k in pair if k not in control]
    if not given:
        raise ScenarioError("control.C1", "missing required key (or give control.n and "
                            "control.alpha)")
    if missing:
        raise ScenarioError(f"control.{missing[0]}", "missing required key")


def gains(control):
    """Nondimensional gains ``{"C1": C1~, "C2": C2~}`` from a [control] table.

    ``n, alpha`` give ``C1~ = n`` and ``C2~ = alpha sqrt(n - 9)`` (Eq. 4.46-4.47).
    """
    if "n" in control:
        return {"C1": float(control["n"]),
                "C2": float(control["alpha"]) * math.sqrt(control["n"] - 9.0)}
    return {"C1": float(control["C1"]), "C2": float(control["C2"])}


def design_gains(n, alpha):
    """Gains from the design parameters (Eq. 4.46-4.47): ``(C1~, C2~)``."""
    return float(n), float(alpha) * math.sqrt(n - 9.0)


# ---------------------------------------------------------------------------
# Reference charge
# ---------------------------------------------------------------------------

def q_ref(m1, m2, l_ref, omega, k_c=constants.K_C):
    """Reference charge product of the linearised equilibrium (Eq. 4.7).

    Parameters
    ----------
    m1, m2 : float, kg
    l_ref : float, m
    omega : float, rad/s

    Returns
    -------
    float, C^2
        ``-3 Omega^2 L^3 m1 m2 / (k_c (m1 + m2))`` (negative: attraction).
    """
    return -3.0 * charge_unit(m1, m2, l_ref, omega, k_c)


def q_ref_exact(m1, m2, l_ref, omega, mu=constants.MU_EARTH, k_c=constants.K_C):
    """Charge product of the exact nonlinear relative equilibrium.

    Both craft on the radial line through the chief, the centre of mass on the chief
    orbit radius R = (mu/Omega^2)^(1/3), the formation rotating rigidly at the rate
    w that balances the two-body gravity of both craft:

        m1 w^2 r1 = m1 mu / r1^2 - k_c Q / L^2,    m2 w^2 r2 = m2 mu / r2^2 + k_c Q / L^2

    with r1 = R + m2 L / M, r2 = R - m1 L / M. Solved in 50-digit decimal arithmetic,
    since the result is a small difference of large terms.

    Parameters
    ----------
    m1, m2 : float, kg
    l_ref : float, m
    omega : float, rad/s
        Chief orbit rate (fixes R).
    mu : float, m^3/s^2
    k_c : float, N m^2/C^2

    Returns
    -------
    float, C^2
    """
    with localcontext() as ctx:
        ctx.prec = 50
        m1d, m2d, L, mu_d, kc = (Decimal(repr(float(v))) for v in (m1, m2, l_ref, mu, k_c))
        om = Decimal(repr(float(omega)))
        M = m1d + m2d
        R = (mu_d / (om * om)) ** (Decimal(1) / Decimal(3))
        r1 = R + m2d * L / M
        r2 = R - m1d * L / M
        w2 = (m1d * mu_d / (r1 * r1) + m2d * mu_d / (r2 * r2)) / (M * R)
        Q = (m1d * mu_d / (r1 * r1) - m1d * w2 * r1) * L * L / kc
        return float(Q)


# ---------------------------------------------------------------------------
# Exact kinematics (Eq. 4.9-4.10)
# ---------------------------------------------------------------------------

def dcm(psi, theta):
    """Direction cosine matrix [BO] of Eq. 4.9 (rows: b1, b2, b3 in O components).

    Parameters
    ----------
    psi, theta : float, rad
        3-2-1 Euler angles of the tether body frame relative to the Hill frame.
    """
    cp, sp, ct, st = math.cos(psi), math.sin(psi), math.cos(theta), math.sin(theta)
    return np.array([[ct * cp, ct * sp, -st],
                     [-sp, cp, 0.0],
                     [st * cp, st * sp, ct]])


def unit_vector_derivatives(psi, theta):
    """The tether direction b1 = r / L in Hill components and its partials.

    Returns ``u, u_psi, u_theta, u_psipsi, u_psitheta, u_thetatheta`` (arrays (..., 3)
    for angles of shape (...)).
    """
    cp, sp, ct, st = np.cos(psi), np.sin(psi), np.cos(theta), np.sin(theta)
    u = stack(ct * cp, ct * sp, -st)
    ua = stack(-ct * sp, ct * cp, 0.0)
    ub = stack(-st * cp, -st * sp, -ct)
    uaa = stack(-ct * cp, -ct * sp, 0.0)
    uab = stack(st * sp, -st * cp, 0.0)
    ubb = stack(-ct * cp, -ct * sp, st)
    return u, ua, ub, uaa, uab, ubb


def angles_from_vector(r):
    """Exact (L, psi, theta) from relative positions ``r`` (..., 3) in Hill axes.

    Inverts r = L (cos th cos psi, cos th sin psi, -sin th) (Eq. 4.10, exact).
    """
    r = np.asarray(r, dtype=float)
    x, y, z = r[..., 0], r[..., 1], r[..., 2]
    rho = np.hypot(x, y)
    return np.sqrt(rho**2 + z**2), np.arctan2(y, x), np.arctan2(-z, rho)


def thrust_params(g):
    """Thruster gains in the order of ``p[GAINS:GAINS + 3]``: none (charge only)."""
    return (0.0, 0.0, 0.0)


# ---------------------------------------------------------------------------
# Linearised closed-loop model (Eq. 4.41, 4.43)
# ---------------------------------------------------------------------------

def linear_entries(l_ref, g, rate=0.0):
    """Entries of (A0, B, K) as nested lists; works with floats or sympy symbols.

    Parameters
    ----------
    l_ref : float, m
        Reference separation (or a sympy symbol).
    g : dict
        ``{"C1": C1~, "C2": C2~}`` (floats or sympy symbols).
    rate : float, m/rad
        Reference rate ``L'_ref = dL_ref/dtau``; 0 for regulation (chapter 4).

    Notes
    -----

    States (psi, psi', dL, dL', theta, theta'), tau = Omega t (Eq. 4.43):

        psi''   = -3 psi - (2 / L_ref) dL'
        dL''    = 2 L_ref psi' + 9 dL + u_Q,      u_Q = -C1~ dL - C2~ dL'  (Eq. 4.18)
        theta'' = -4 theta

    Along a moving reference (``k = L'_ref / L_ref``, Eq. 6.12-6.13) the angular
    momentum ``L^2 (psi' + 1)`` adds ``-2 (L'/L) (psi' + 1)`` to ``psi''`` and
    ``-2 (L'/L) theta'`` to ``theta''``; to first order ``L'/L = k + dL'/L_ref -
    k dL/L_ref``, which gives ``-2k psi' + (2k/L_ref) dL`` here and the ``-2k`` of
    :func:`disturbance_entries`.
    """
    k = rate / l_ref
    A0 = [[0, 1, 0, 0, 0, 0],
          [-3, -2 * k, 2 * k / l_ref, -2 / l_ref, 0, 0],
          [0, 0, 0, 1, 0, 0],
          [0, 2 * l_ref, 9, 0, 0, 0],
          [0, 0, 0, 0, 0, 1],
          [0, 0, 0, 0, -4, -2 * k]]
    B = [[0], [0], [0], [1], [0], [0]]
    K = [[0, 0, -g["C1"], -g["C2"], 0, 0]]
    return A0, B, K


#: the forcing d of Eq. 6.13 along a moving reference (shared with the other psi-dL tether)
disturbance_entries = psi_dl_disturbance_entries


linear_model = linear_model_of(__name__)
