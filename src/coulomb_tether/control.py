"""Control laws and charge allocation.

The numerical kernels here work in the nondimensional units of the propagation
engine: lengths in units of the reference length L0, time tau = Omega t, charge
products in units of ``Q0 = Omega^2 L0^3 m1 m2 / ((m1 + m2) k_c)`` (C^2).
"""


import numpy as np
from numba import njit

from .configurations.along_track import thrust_law as _along_track_thrust
from .configurations.orbit_normal import thrust_law as _orbit_normal_thrust
from .dynamics import layout as P
from .profiles import reference_state
from .screening import screening_factor


@njit(cache=True, inline="always", error_model="numpy")
def charge_feedback(L, L_rate, L_ref, L_ref_rate, q_ref, C1, C2):
    """Commanded charge product ``Q = Q_ref + dQ``, nondimensional.

    ``dQ = L_ref^2 (-C1~ (L - L_ref) - C2~ (L' - L_ref'))`` in units of Q0 with lengths
    in units of L0: Eq. 4.18 (regulation, L_ref = 1) and Eq. 6.9, 9.5, 9.15
    (reconfiguration) divided by Q0, so the gains are the dissertation's tilde gains.
    """
    return q_ref - L_ref * L_ref * (C1 * (L - L_ref) + C2 * (L_rate - L_ref_rate))


@njit(cache=True, inline="always", error_model="numpy")
def reference_charge(L_ref, L_ref_accel, q_static, feedforward):
    """The reference charge product ``Q_ref(tau)``, nondimensional.

    The static equilibrium charge scales as ``L_ref^3`` (Eq. 4.7, 5.6, 6.5, 9.11):
    ``q_static`` is its value at L0 in units of Q0 (-3 radial, 0 along-track, +1
    orbit-normal). With ``feedforward`` the charge also produces the reference
    acceleration, ``+ L''_ref L_ref^2`` (Eq. 8.11; the along-track and orbit-normal
    analogues follow from Eq. 9.1 and 9.12 the same way, docs/dissertation-notes.md).
    """
    q = q_static * (L_ref * L_ref * L_ref)
    if feedforward:
        q += L_ref_accel * (L_ref * L_ref)
    return q


@njit(cache=True, inline="always", error_model="numpy")
def commanded_charge(tau, L, L_rate, p):
    """``(Q, saturated)``: the charge product the craft carry at ``tau``, units of Q0.

    The feedback law about the profile's ``L_ref(tau)`` (:func:`charge_feedback`,
    :func:`reference_charge`), divided by the screening factor at ``L_ref(tau)`` when
    the controller compensates the plasma, then clipped to the charge limit
    ``|Q| <= q_max^2`` (equal magnitudes on both craft). ``saturated`` says it was
    clipped. ``L`` and ``L_rate`` are the exact separation and its rate.
    """
    lr, lrd, lrdd = reference_state(tau, p)
    return charge_about(L, L_rate, lr, lrd, lrdd, p)


@njit(cache=True, inline="always", error_model="numpy")
def charge_about(L, L_rate, L_ref, L_ref_rate, L_ref_accel, p):
    """:func:`commanded_charge` about the reference state ``(L_ref, L_ref', L_ref'')``
    already evaluated (an observer of a constant reference hoists it out of its loop)."""
    lr, lrd, lrdd = L_ref, L_ref_rate, L_ref_accel
    q_ref = reference_charge(lr, lrdd, p[P.Q_REF], p[P.FEEDFORWARD] != 0.0)
    Q = charge_feedback(L, L_rate, lr, lrd, q_ref, p[P.C1], p[P.C2])
    if p[P.COMPENSATE] != 0.0 and p[P.INV_DEBYE] != 0.0:
        Q /= screening_factor(lr * p[P.INV_DEBYE], p[P.YUKAWA] != 0.0)
    q_max = p[P.Q_MAX]
    if q_max > 0.0:
        if Q > q_max:
            return q_max, True
        if Q < -q_max:
            return -q_max, True
    return Q, False


def allocate_charges(Q):
    """Craft charges realising the product ``Q`` with equal magnitudes (C).

    ``q1 = sqrt|Q|``, ``q2 = sign(Q) q1``: Eq. 4.21-4.22 as corrected in
    docs/dissertation-notes.md (the dissertation's ``q2 = -q1`` only realises
    ``q1 q2 = Q`` while Q < 0).

    Parameters
    ----------
    Q : float or array, C^2

    Returns
    -------
    q1, q2 : float or array, C
    """
    Q = np.asarray(Q, dtype=float)
    q1 = np.sqrt(np.abs(Q))
    return q1, np.sign(Q) * q1


@njit(cache=True, inline="always", error_model="numpy")
def thrust_feedback(tau, dx, dy, dz, ddx, ddy, ddz, p):
    """Relative thrust acceleration ``F / mu_red`` at ``tau`` (Hill axes, nondimensional).

    ``(dx, dy, dz)`` and ``(ddx, ddy, ddz)`` are the relative position and Hill-frame
    velocity of craft 1 with respect to craft 2 (units of L0 and L0 per tau); ``p`` is
    the parameter vector (:mod:`coulomb_tether.dynamics.layout`), whose entry
    ``CONFIG`` selects the configuration's law (0: no thrusters, as for the radial
    tether; 1: along-track, Eq. 5.14 and 5.21; 2: orbit-normal, Eq. 5.25-5.26; the
    codes are the configurations' ``thrust_code``). The laws themselves live in the
    configuration modules; each configuration with thrusters adds one branch here.
    The thrusts scale with the reference length at ``tau`` (Eq. 9.6-9.7, 9.16-9.17).
    """
    code = p[P.CONFIG]
    if code == 0.0:
        return 0.0, 0.0, 0.0
    lr = reference_state(tau, p)[0]
    if code == 1.0:
        return _along_track_thrust(dx, dy, dz, ddx, ddy, ddz, lr, p[P.GAINS],
                                   p[P.GAINS + 1])
    return _orbit_normal_thrust(dx, dy, dz, ddx, ddy, ddz, lr, p[P.GAINS], p[P.GAINS + 1],
                                p[P.GAINS + 2])
