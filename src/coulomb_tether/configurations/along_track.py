"""Along-track Coulomb tether: sections 5.2.1, 5.3.1 and 5.4.1 of the dissertation.

The tether lies along the along-track axis o_theta. Its attitude relative to the Hill
frame is given by the 3-1 Euler angles (psi, phi) of Fig. 5.2:
``[BO] = R1(phi) R3(psi)``, and the tether axis b2 points along the relative position
``r = rho_1 - rho_2`` (craft 1 leads). psi (in the orbit plane) couples with the
separation dL; phi (out of plane) is a decoupled oscillator at Omega (Eq. 5.5).

The reference charge product is zero (Eq. 5.1); the pair is open-loop unstable, and
charge feedback alone cannot stabilise it (Eq. 5.13). The hybrid law adds equal and
opposite thrusts orthogonal to the line of sight (Eq. 5.14, 5.21, Fig. 5.5): craft 1
thrusts ``+F1 b1 - F3 b3`` with

    F1 = mu_red L_ref K1 psi,     F3 = mu_red L_ref K2 phi_dot

(mu_red = m1 m2 / (m1 + m2)); craft 2 thrusts the opposite. The dataset reports the
signed components of craft 1's thrust along b1 and b3, so its ``F3`` is
``-mu_red L_ref K2 phi_dot``.

Gains are nondimensional: ``C1~ = C1/Omega^2``, ``C2~ = C2/Omega``,
``K1~ = K1/Omega^2``, ``K2~ = K2/Omega``. SI units except the linear model, which uses
tau = Omega t with lengths in metres and angles in radians (as Eq. 4.43).
"""

import math

import numpy as np
from numba import njit

from .. import constants
from .base import (initial_fields_for, linear_model_of,
                   psi_dl_disturbance_entries, stack)

name = "along-track"
angles = ("psi", "phi")            #: kinematic angles (a1, a2) of q = (L, a1, a2)
#: linear-model states: the coupled (psi, dL) pair first, then the decoupled phi
states = ("psi", "psi'", "dL", "dL'", "phi", "phi'")
gain_names = ("C1", "C2", "K1", "K2")
thrusters = ("F1", "F3")           #: body-axis thrust components used
thrust_code = 1                    #: p[CONFIG] code (dynamics.layout) of the compiled thrust law
inputs = ("u_Q", "u_F1", "u_F3")   #: linear-model inputs (columns of B)
decoupled = {"phi": (4, 5)}        #: decoupled mode -> state indices


# ---------------------------------------------------------------------------
# Scenario fields
# ---------------------------------------------------------------------------

def control_fields():
    """The [control] keys of this configuration (nondimensional gains)."""
    from ..fields import GAIN_LIMIT, gain

    return {
        "C1": gain("stiffness gain C1~ = C1/Omega^2 (Eq. 5.10)"),
        "C2": gain("damping gain C2~ = C2/Omega (Eq. 5.10)"),
        "K1": gain("in-plane thrust gain K1~ = K1/Omega^2 (Eq. 5.14)"),
        "K2": gain("out-of-plane rate thrust gain K2~ = K2/Omega (Eq. 5.21)"),
        "n1": gain("gain design C1~ = n1 (Eq. 5.18)", lo=0.0, hi=GAIN_LIMIT,
                   why="n1 >= 0 so that alpha1 sqrt(n1) is real, Eq. 5.19"),
        "alpha1": gain("gain design C2~ = alpha1 sqrt(n1) (Eq. 5.19)", lo=0.0, hi=100.0,
                       bounds="(]", why="a positive damping design factor"),
        "n2": gain("gain design K1~ = n2 (Eq. 5.20)"),
    }


def initial_fields():
    """The [initial] keys: deviations from the reference and their rates (SI)."""
    return initial_fields_for(angles)


#: direct gain -> design parameter that may replace it
_DESIGN = {"C1": "n1", "C2": "alpha1", "K1": "n2"}


def check_scenario(data):
    """Cross-field checks: each gain is given directly or by its design parameter.

    ``C1, C2`` or ``n1, alpha1`` (Eq. 5.18-5.19); ``K1`` or ``n2`` (Eq. 5.20); ``K2``.
    A missing gain is an error naming the key.
    """
    from ..errors import ScenarioError

    control = data["control"]
    for key, design in _DESIGN.items():
        if key in control and design in control:
            raise ScenarioError(f"control.{design}", f"give either control.{key} or "
                                f"control.{design}, not both")
    direct = [k for k in ("C1", "C2") if k in control]
    design = [k for k in ("n1", "alpha1") if k in control]
    if direct and design:
        raise ScenarioError(f"control.{design[0]}", "give the charge gains either as "
                            "control.C1, control.C2 or as control.n1, control.alpha1, "
                            "not both")
    pair = ("n1", "alpha1") if design else ("C1", "C2")
    for key in pair:
        if key not in control:
            raise ScenarioError(f"control.{key}", "missing required key")
    if "K1" not in control and "n2" not in control:
        raise ScenarioError("control.K1", "missing required key (thruster gain of "
                            "Eq. 5.14; or give control.n2)")
    if "K2" not in control:
        raise ScenarioError("control.K2", "missing required key (thruster gain of "
                            "Eq. 5.21)")


def gains(control):
    """Nondimensional gains ``{"C1", "C2", "K1", "K2"}`` from a [control] table.

    ``n1, alpha1`` give ``C1~ = n1``, ``C2~ = alpha1 sqrt(n1)`` (Eq. 5.18-5.19) and
    ``n2`` gives ``K1~ = n2`` (Eq. 5.20).
    """
    if "n1" in control:
        c1, c2 = design_gains(control["n1"], control["alpha1"])
    else:
        c1, c2 = float(control["C1"]), float(control["C2"])
    k1 = float(control["n2"]) if "n2" in control else float(control["K1"])
    return {"C1": c1, "C2": c2, "K1": k1, "K2": float(control["K2"])}


def design_gains(n1, alpha1):
    """Charge gains from the design parameters (Eq. 5.18-5.19): ``(C1~, C2~)``."""
    return float(n1), float(alpha1) * math.sqrt(n1)


# ---------------------------------------------------------------------------
# Reference charge
# ---------------------------------------------------------------------------

def q_ref(m1, m2, l_ref, omega, k_c=constants.K_C):
    """Reference charge product of the along-track equilibrium (Eq. 5.1): zero, C^2.

    A leader-follower pair on one circular orbit needs no tether tension.

    Parameters
    ----------
    m1, m2 : float, kg
    l_ref : float, m
    omega : float, rad/s
    k_c : float, N m^2/C^2
    """
    return 0.0


def q_ref_exact(m1, m2, l_ref, omega, mu=constants.MU_EARTH, k_c=constants.K_C):
    """Charge product of the exact nonlinear along-track equilibrium: zero, C^2.

    Two craft on the same circular orbit (separated by the chord L) are an exact
    equilibrium of two-body gravity without any Coulomb force; the centre of mass then
    lies slightly inside the orbit, a second-order offset ``L^2 / (8 R)``.

    Parameters
    ----------
    m1, m2 : float, kg
    l_ref : float, m
    omega : float, rad/s
    mu : float, m^3/s^2
    k_c : float, N m^2/C^2
    """
    return 0.0


# ---------------------------------------------------------------------------
# Exact kinematics (Fig. 5.2)
# ---------------------------------------------------------------------------

def dcm(psi, phi):
    """Direction cosine matrix [BO] = R1(phi) R3(psi) (rows: b1, b2, b3 in O).

    Parameters
    ----------
    psi, phi : float, rad
        3-1 Euler angles of the tether body frame relative to the Hill frame.
    """
    cp, sp, cf, sf = math.cos(psi), math.sin(psi), math.cos(phi), math.sin(phi)
    return np.array([[cp, sp, 0.0],
                     [-sp * cf, cp * cf, sf],
                     [sp * sf, -cp * sf, cf]])


def unit_vector_derivatives(psi, phi):
    """The tether direction b2 = r / L in Hill components and its partials.

    Returns ``u, u_psi, u_phi, u_psipsi, u_psiphi, u_phiphi`` (arrays (..., 3)
    for angles of shape (...)).
    """
    cp, sp, cf, sf = np.cos(psi), np.sin(psi), np.cos(phi), np.sin(phi)
    u = stack(-sp * cf, cp * cf, sf)
    ua = stack(-cp * cf, -sp * cf, 0.0)
    ub = stack(sp * sf, -cp * sf, cf)
    uaa = stack(sp * cf, -cp * cf, 0.0)
    uab = stack(cp * sf, sp * sf, 0.0)
    ubb = stack(sp * cf, -cp * cf, -sf)
    return u, ua, ub, uaa, uab, ubb


def angles_from_vector(r):
    """Exact (L, psi, phi) from relative positions ``r`` (..., 3) in Hill axes.

    Inverts r = L (-sin psi cos phi, cos psi cos phi, sin phi).
    """
    r = np.asarray(r, dtype=float)
    x, y, z = r[..., 0], r[..., 1], r[..., 2]
    rho = np.hypot(x, y)
    return np.sqrt(rho**2 + z**2), np.arctan2(-x, y), np.arctan2(z, rho)


# ---------------------------------------------------------------------------
# Thrust law in exact kinematics (compiled, nondimensional)
# ---------------------------------------------------------------------------

@njit(cache=True, inline="always", error_model="numpy")
def thrust_law(x, y, z, vx, vy, vz, l_ref, k1, k2):
    """Relative thrust acceleration ``F / mu_red`` of Eq. 5.14 and 5.21 in Hill axes.

    Parameters
    ----------
    x, y, z : float
        Relative position r = rho_1 - rho_2 (units of L0, Hill axes).
    vx, vy, vz : float
        Its Hill-frame rate (L0 per tau).
    l_ref : float
        Reference length (units of L0).
    k1, k2 : float
        Gains K1~ and K2~.

    Returns
    -------
    (ax, ay, az) : floats
        ``l_ref (K1~ psi b1 - K2~ phi' b3)`` with psi, phi' and the body axes from the
        exact kinematics; orthogonal to r by construction.
    """
    rho2 = x * x + y * y
    rho = math.sqrt(rho2)
    L2 = rho2 + z * z
    L = math.sqrt(L2)
    psi = math.atan2(-x, y)
    phi_rate = (rho2 * vz - z * (x * vx + y * vy)) / (rho * L2)
    f1 = l_ref * k1 * psi
    f3 = -l_ref * k2 * phi_rate
    # b1 = (cos psi, sin psi, 0), b3 = (sin psi sin phi, -cos psi sin phi, cos phi)
    b1x, b1y = y / rho, -x / rho
    b3x, b3y, b3z = -x * z / (rho * L), -y * z / (rho * L), rho / L
    return f1 * b1x + f3 * b3x, f1 * b1y + f3 * b3y, f3 * b3z


def thrust_params(g):
    """Thruster gains in the order of ``p[GAINS:GAINS + 3]`` (dynamics.layout)."""
    return (g["K1"], g["K2"], 0.0)


# ---------------------------------------------------------------------------
# Linearised closed-loop model (Eq. 5.5, 5.11, 5.15, 5.22)
# ---------------------------------------------------------------------------

def linear_entries(l_ref, g, rate=0.0):
    """Entries of (A0, B, K) as nested lists; works with floats or sympy symbols.

    Parameters
    ----------
    l_ref : float, m
        Reference separation (or a sympy symbol).
    g : dict
        ``{"C1", "C2", "K1", "K2"}`` tilde gains (floats or sympy symbols).
    rate : float, m/rad
        Reference rate ``L'_ref = dL_ref/dtau``; 0 for regulation (chapter 5).

    Notes
    -----
    States (psi, psi', dL, dL', phi, phi'), tau = Omega t, derived from the exact
    relative dynamics r'' = (2 y' + 3 x, -2 x', -z) + (Coulomb + thrust) with
    r = L (-sin psi cos phi, cos psi cos phi, sin phi):

        psi''  = 3 psi - (2 / L_ref) dL' - u_F1 / L_ref                    (Eq. 5.5b)
        dL''   = 2 L_ref psi' + u_Q                                         (Eq. 5.5c)
        phi''  = -phi + u_F3 / L_ref                                        (Eq. 5.5a)

    with the inputs (metres per tau^2: F / (mu_red Omega^2), u_Q = L_ref dQ / Q0)

        u_Q = -C1~ dL - C2~ dL'   (Eq. 5.10),   u_F1 = L_ref K1~ psi   (Eq. 5.14),
        u_F3 = -L_ref K2~ phi'    (Eq. 5.21; craft 1 thrusts along -b3, Fig. 5.5).

    Along a moving reference (``k = L'_ref / L_ref``, Eq. 9.10, 9.19) the angular
    momentum adds ``-2 (L'/L) (psi' + 1)`` to ``psi''`` and ``-2 (L'/L) phi'`` to
    ``phi''``; to first order ``L'/L = k + dL'/L_ref - k dL/L_ref``, which gives
    ``-2k psi' + (2k/L_ref) dL`` here (the ``L_ref^2`` of the matrix of Eq. 9.19, not
    the ``L_ref`` of Eq. 9.10b) and the ``-2k`` of :func:`disturbance_entries`.
    """
    k = rate / l_ref
    A0 = [[0, 1, 0, 0, 0, 0],
          [3, -2 * k, 2 * k / l_ref, -2 / l_ref, 0, 0],
          [0, 0, 0, 1, 0, 0],
          [0, 2 * l_ref, 0, 0, 0, 0],
          [0, 0, 0, 0, 0, 1],
          [0, 0, 0, 0, -1, -2 * k]]
    B = [[0, 0, 0],
         [0, -1 / l_ref, 0],
         [0, 0, 0],
         [1, 0, 0],
         [0, 0, 0],
         [0, 0, 1 / l_ref]]
    K = [[0, 0, -g["C1"], -g["C2"], 0, 0],
         [l_ref * g["K1"], 0, 0, 0, 0, 0],
         [0, 0, 0, 0, 0, -l_ref * g["K2"]]]
    return A0, B, K


#: the forcing d of Eq. 9.19 along a moving reference (shared with the other psi-dL tether)
disturbance_entries = psi_dl_disturbance_entries


linear_model = linear_model_of(__name__)
