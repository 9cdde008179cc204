"""Control laws and charge allocation.

The numerical kernels here work in the nondimensional units of the propagation
engine: lengths in units of the reference length L0, time tau = Omega t, charge
products in units of ``Q0 = Omega^2 L0^3 m1 m2 / ((m1 + m2) k_c)`` (C^2).
"""


import numpy as np
from numba import njit

from .configurations.along_track import thrust_law as _along_track_thrust
from .configurations.orbit_normal import thrust_law as _orbit_normal_thrust
from .dynamics.layout import CONFIG, GAINS, L_REF


@njit(cache=True, inline="always", error_model="numpy")
def charge_feedback(L, L_rate, L_ref, L_ref_rate, q_ref, C1, C2):
    """Commanded charge product ``Q = Q_ref + dQ`` (Eq. 4.18, 4.20), nondimensional.

    ``dQ = -C1~ (L - L_ref) - C2~ (L' - L_ref')`` in units of Q0 with L in units of L0:
    Eq. 4.18 divided by Q0, so the gains are the dissertation's tilde gains.
    """
    return q_ref - C1 * (L - L_ref) - C2 * (L_rate - L_ref_rate)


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
def thrust_feedback(dx, dy, dz, ddx, ddy, ddz, p):
    """Relative thrust acceleration ``F / mu_red`` (Hill axes, nondimensional).

    ``(dx, dy, dz)`` and ``(ddx, ddy, ddz)`` are the relative position and Hill-frame
    velocity of craft 1 with respect to craft 2 (units of L0 and L0 per tau); ``p`` is
    the parameter vector (:mod:`coulomb_tether.dynamics.layout`), whose entry
    ``CONFIG`` selects the configuration's law (0: no thrusters, as for the radial
    tether; 1: along-track, Eq. 5.14 and 5.21; 2: orbit-normal, Eq. 5.25-5.26; the
    codes are the configurations' ``thrust_code``). The laws themselves live in the
    configuration modules; each configuration with thrusters adds one branch here.
    """
    code = p[CONFIG]
    if code == 1.0:
        return _along_track_thrust(dx, dy, dz, ddx, ddy, ddz, p[L_REF], p[GAINS],
                                   p[GAINS + 1])
    if code == 2.0:
        return _orbit_normal_thrust(dx, dy, dz, ddx, ddy, ddz, p[L_REF], p[GAINS],
                                    p[GAINS + 1], p[GAINS + 2])
    return 0.0, 0.0, 0.0
