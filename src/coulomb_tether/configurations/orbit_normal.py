"""Orbit-normal Coulomb tether: sections 5.2.2, 5.3.2 and 5.4.2 of the dissertation.

The tether lies along the orbit-normal axis o_h. Its attitude relative to the Hill
frame is given by the 2-1 Euler angles (theta, phi) of Fig. 5.3:
``[BO] = R1(phi) R2(theta)``, and the tether axis b3 points along the relative
position ``r = rho_1 - rho_2``. The two angles form the coupled pair (Eq. 5.9a-b); the
separation dL is decoupled and, about the repulsive equilibrium, a marginally stable
oscillator at sqrt(3) Omega (Eq. 5.9c).

Hybrid control: charge feedback on dL (Eq. 5.23) and equal and opposite thrusts
orthogonal to the line of sight (Eq. 5.25-5.26). The signs follow from the derivation
(the dissertation has no figure of them): craft 1 thrusts ``-F1 b1 + F2 b2`` with

    F1 = mu_red L_ref K2 theta,    F2 = mu_red L_ref (K1 phi + K3 phi_dot)

and craft 2 the opposite. The dataset reports the signed components of craft 1's
thrust along b1 and b2, so its ``F1`` is ``-mu_red L_ref K2 theta``.

Gains are nondimensional: ``C1~ = C1/Omega^2``, ``C2~ = C2/Omega``,
``K1~ = K1/Omega^2``, ``K2~ = K2/Omega^2``, ``K3~ = K3/Omega``; optionally
``K1~ = n``, ``K3~ = alpha sqrt(n - 1)`` (Eq. 5.31-5.32). SI units except the linear
model (tau = Omega t, lengths in metres, angles in radians).
"""

import math

import numpy as np
from numba import njit

from .. import constants
from .base import charge_unit, initial_fields_for, linear_model_of, stack

name = "orbit-normal"
angles = ("theta", "phi")          #: kinematic angles (a1, a2) of q = (L, a1, a2)
#: linear-model states: the coupled (phi, theta) pair first, then the decoupled dL
states = ("phi", "phi'", "theta", "theta'", "dL", "dL'")
gain_names = ("C1", "C2", "K1", "K2", "K3")
thrusters = ("F1", "F2")           #: body-axis thrust components used
thrust_code = 2                    #: p[CONFIG] code (dynamics.layout) of the compiled thrust law
inputs = ("u_Q", "u_F1", "u_F2")   #: linear-model inputs (columns of B)
decoupled = {"dL": (4, 5)}         #: decoupled mode -> state indices


# ---------------------------------------------------------------------------
# Scenario fields
# ---------------------------------------------------------------------------

def control_fields():
    """The [control] keys of this configuration (nondimensional gains)."""
    from ..fields import GAIN_LIMIT, gain

    return {
        "C1": gain("stiffness gain C1~ = C1/Omega^2 (Eq. 5.23)"),
        "C2": gain("damping gain C2~ = C2/Omega (Eq. 5.23)"),
        "K1": gain("phi thrust gain K1~ = K1/Omega^2 (Eq. 5.26)"),
        "K2": gain("theta thrust gain K2~ = K2/Omega^2 (Eq. 5.25)"),
        "K3": gain("phi rate thrust gain K3~ = K3/Omega (Eq. 5.26)"),
        "n": gain("gain design K1~ = n (Eq. 5.31)", lo=1.0, hi=GAIN_LIMIT,
                  why="n >= 1 so that alpha sqrt(n - 1) is real, Eq. 5.32"),
        "alpha": gain("gain design K3~ = alpha sqrt(n - 1) (Eq. 5.32)", lo=0.0, hi=100.0,
                      bounds="(]", why="a positive damping design factor"),
    }


def initial_fields():
    """The [initial] keys: deviations from the reference and their rates (SI)."""
    return initial_fields_for(angles)


def check_scenario(data):
    """Cross-field checks: C1, C2, K2 and either (K1, K3) or (n, alpha).

    A missing gain is an error naming the key.
    """
    from ..errors import ScenarioError

    control = data["control"]
    direct = [k for k in ("K1", "K3") if k in control]
    design = [k for k in ("n", "alpha") if k in control]
    if direct and design:
        raise ScenarioError(f"control.{design[0]}", "give the phi gains either as "
                            "control.K1, control.K3 or as control.n, control.alpha, "
                            "not both")
    for key in ("C1", "C2", "K2") + (("n", "alpha") if design else ("K1", "K3")):
        if key not in control:
            what = " (thruster gain of Eq. 5.25-5.26)" if key[0] == "K" else ""
            raise ScenarioError(f"control.{key}", f"missing required key{what}")


def gains(control):
    """Nondimensional gains ``{"C1", "C2", "K1", "K2", "K3"}`` from a [control] table.

    ``n, alpha`` give ``K1~ = n``, ``K3~ = alpha sqrt(n - 1)`` (Eq. 5.31-5.32).
    """
    if "n" in control:
        k1, k3 = design_gains(control["n"], control["alpha"])
    else:
        k1, k3 = float(control["K1"]), float(control["K3"])
    return {"C1": float(control["C1"]), "C2": float(control["C2"]), "K1": k1,
            "K2": float(control["K2"]), "K3": k3}


def design_gains(n, alpha):
    """phi gains from the design parameters (Eq. 5.31-5.32): ``(K1~, K3~)``."""
    return float(n), float(alpha) * math.sqrt(n - 1.0)


# ---------------------------------------------------------------------------
# Reference charge
# ---------------------------------------------------------------------------

def q_ref(m1, m2, l_ref, omega, k_c=constants.K_C):
    """Reference charge product of the orbit-normal equilibrium (Eq. 5.6), C^2.

    ``+Omega^2 L^3 m1 m2 / (k_c (m1 + m2))``: positive, a repulsive (compressive)
    Coulomb tether.

    Parameters
    ----------
    m1, m2 : float, kg
    l_ref : float, m
    omega : float, rad/s
    k_c : float, N m^2/C^2
    """
    return charge_unit(m1, m2, l_ref, omega, k_c)


def q_ref_exact(m1, m2, l_ref, omega, mu=constants.MU_EARTH, k_c=constants.K_C):
    """Charge product of the exact nonlinear orbit-normal equilibrium, C^2.

    Both craft circle Earth's axis at the rate Omega in planes parallel to the orbit,
    at the distance D = (mu/Omega^2)^(1/3) from Earth's centre (so that the in-plane
    gravity supplies the centripetal acceleration), at heights +m2 L/M and -m1 L/M.
    The normal gravity component ``mu h_i / D^3 = Omega^2 h_i`` of each craft is then
    balanced by the Coulomb repulsion when ``k_c Q / L^2 = mu_red Omega^2 L``: Eq. 5.6
    holds exactly (for unequal masses the two circles have slightly different radii,
    tilting the line of sight by O(L/R), a second-order effect).

    Parameters
    ----------
    m1, m2 : float, kg
    l_ref : float, m
    omega : float, rad/s
    mu : float, m^3/s^2
    k_c : float, N m^2/C^2
    """
    return charge_unit(m1, m2, l_ref, omega, k_c)


# ---------------------------------------------------------------------------
# Exact kinematics (Fig. 5.3)
# ---------------------------------------------------------------------------

def dcm(theta, phi):
    """Direction cosine matrix [BO] = R1(phi) R2(theta) (rows: b1, b2, b3 in O).

    Parameters
    ----------
    theta, phi : float, rad
        2-1 Euler angles of the tether body frame relative to the Hill frame.
    """
    ct, st, cf, sf = math.cos(theta), math.sin(theta), math.cos(phi), math.sin(phi)
    return np.array([[ct, 0.0, -st],
                     [sf * st, cf, sf * ct],
                     [cf * st, -sf, cf * ct]])


def unit_vector_derivatives(theta, phi):
    """The tether direction b3 = r / L in Hill components and its partials.

    Returns ``u, u_theta, u_phi, u_thetatheta, u_thetaphi, u_phiphi`` (arrays (..., 3)
    for angles of shape (...)).
    """
    ct, st, cf, sf = np.cos(theta), np.sin(theta), np.cos(phi), np.sin(phi)
    u = stack(st * cf, -sf, ct * cf)
    ua = stack(ct * cf, 0.0, -st * cf)
    ub = stack(-st * sf, -cf, -ct * sf)
    uaa = stack(-st * cf, 0.0, -ct * cf)
    uab = stack(-ct * sf, 0.0, st * sf)
    ubb = stack(-st * cf, sf, -ct * cf)
    return u, ua, ub, uaa, uab, ubb


def angles_from_vector(r):
    """Exact (L, theta, phi) from relative positions ``r`` (..., 3) in Hill axes.

    Inverts r = L (sin theta cos phi, -sin phi, cos theta cos phi).
    """
    r = np.asarray(r, dtype=float)
    x, y, z = r[..., 0], r[..., 1], r[..., 2]
    rho = np.hypot(x, z)
    return np.sqrt(rho**2 + y**2), np.arctan2(x, z), np.arctan2(-y, rho)


# ---------------------------------------------------------------------------
# Thrust law in exact kinematics (compiled, nondimensional)
# ---------------------------------------------------------------------------

@njit(cache=True, inline="always", error_model="numpy")
def thrust_law(x, y, z, vx, vy, vz, l_ref, k1, k2, k3):
    """Relative thrust acceleration ``F / mu_red`` of Eq. 5.25-5.26 in Hill axes.

    Parameters
    ----------
    x, y, z : float
        Relative position r = rho_1 - rho_2 (units of L0, Hill axes).
    vx, vy, vz : float
        Its Hill-frame rate (L0 per tau).
    l_ref : float
        Reference length (units of L0).
    k1, k2, k3 : float
        Gains K1~, K2~, K3~.

    Returns
    -------
    (ax, ay, az) : floats
        ``l_ref (-K2~ theta b1 + (K1~ phi + K3~ phi') b2)`` with the angles, phi' and
        the body axes from the exact kinematics; orthogonal to r by construction.
    """
    rho2 = x * x + z * z
    rho = math.sqrt(rho2)
    L2 = rho2 + y * y
    L = math.sqrt(L2)
    theta = math.atan2(x, z)
    phi = math.atan2(-y, rho)
    phi_rate = (y * (x * vx + z * vz) - rho2 * vy) / (rho * L2)
    f1 = -l_ref * k2 * theta
    f2 = l_ref * (k1 * phi + k3 * phi_rate)
    # b1 = (cos th, 0, -sin th), b2 = (sin phi sin th, cos phi, sin phi cos th)
    b1x, b1z = z / rho, -x / rho
    b2x, b2y, b2z = -y * x / (rho * L), rho / L, -y * z / (rho * L)
    return f1 * b1x + f2 * b2x, f2 * b2y, f1 * b1z + f2 * b2z


def thrust_params(g):
    """Thruster gains in the order of ``p[GAINS:GAINS + 3]`` (dynamics.layout)."""
    return (g["K1"], g["K2"], g["K3"])


# ---------------------------------------------------------------------------
# Linearised closed-loop model (Eq. 5.9, 5.24, 5.27)
# ---------------------------------------------------------------------------

def linear_entries(l_ref, g, rate=0.0):
    """Entries of (A0, B, K) as nested lists; works with floats or sympy symbols.

    Parameters
    ----------
    l_ref : float, m
        Reference separation (or a sympy symbol).
    g : dict
        ``{"C1", "C2", "K1", "K2", "K3"}`` tilde gains (floats or sympy symbols).
    rate : float, m/rad
        Reference rate ``L'_ref = dL_ref/dtau``; 0 for regulation (chapter 5).

    Notes
    -----
    States (phi, phi', theta, theta', dL, dL'), tau = Omega t, derived from the exact
    relative dynamics r'' = (2 y' + 3 x, -2 x', -z) + Q r / L^3 + thrust with
    r = L (sin theta cos phi, -sin phi, cos theta cos phi) and Q_ref = +1 (Eq. 5.6):

        phi''   = phi + 2 theta' - u_F2 / L_ref                             (Eq. 5.9a)
        theta'' = 4 theta - 2 phi' + u_F1 / L_ref                           (Eq. 5.9b)
        dL''    = -3 dL + u_Q                                               (Eq. 5.9c)

    with the inputs (metres per tau^2: F / (mu_red Omega^2), u_Q = L_ref dQ / Q0)

        u_Q  = -C1~ dL - C2~ dL'                          (Eq. 5.23),
        u_F1 = -L_ref K2~ theta                           (Eq. 5.25; craft 1 along -b1),
        u_F2 = L_ref (K1~ phi + K3~ phi')                 (Eq. 5.26; craft 1 along +b2).

    Along a moving reference (``k = L'_ref / L_ref``, Eq. 9.18, 9.22) the length rate
    adds ``-2k (phi' - theta)`` to ``phi''`` and ``-2k (theta' + phi)`` to
    ``theta''`` (the Coriolis acceleration of ``L' u`` and the angular-momentum
    term); ``dL`` stays decoupled and is forced only by ``L''_ref``
    (:func:`disturbance_entries`).
    """
    k = rate / l_ref
    A0 = [[0, 1, 0, 0, 0, 0],
          [1, -2 * k, 2 * k, 2, 0, 0],
          [0, 0, 0, 1, 0, 0],
          [-2 * k, -2, 4, -2 * k, 0, 0],
          [0, 0, 0, 0, 0, 1],
          [0, 0, 0, 0, -3, 0]]
    B = [[0, 0, 0],
         [0, 0, -1 / l_ref],
         [0, 0, 0],
         [0, 1 / l_ref, 0],
         [0, 0, 0],
         [1, 0, 0]]
    K = [[0, 0, 0, 0, -g["C1"], -g["C2"]],
         [0, 0, -l_ref * g["K2"], 0, 0, 0],
         [l_ref * g["K1"], l_ref * g["K3"], 0, 0, 0, 0]]
    return A0, B, K


def disturbance_entries(l_ref, rate, accel):
    """The state-independent forcing ``d`` of Eq. 9.18 (entries in :data:`states` order).

    Parameters
    ----------
    l_ref : float, m
    rate : float, m/rad
        ``L'_ref`` (tau = Omega t); the angles see no forcing at zero deviation.
    accel : float, m/rad^2
        ``L''_ref``.

    Returns
    -------
    list
        ``(0, 0, 0, 0, 0, -L''_ref)``.
    """
    return [0, 0, 0, 0, 0, -accel]


linear_model = linear_model_of(__name__)
