"""Closed-form results that check and explain the simulations."""

import numpy as np


def radial_theta_residual(l_ref, gains, theta0):
    """Steady dL and psi oscillation driven by the out-of-plane motion (radial tether).

    The out-of-plane angle oscillates freely, theta = theta0 cos(2 tau) (Eq. 4.43a).
    Expanding the exact spherical equations of motion to second order in theta gives
    forcing terms at 4 Omega that the linear model (Eq. 4.43) drops:

        psi'' + 3 psi + (2 / L_ref) dL'                     = -2 theta0^2 sin(4 tau)
        dL'' + C2~ dL' - 2 L_ref psi' + (C1~ - 9) dL          = -4 L_ref theta0^2 cos(4 tau)

    (from  L'' = L (theta'^2 + 3 cos^2 theta - sin^2 theta + ...) and the
    -2 tan(theta) theta' (psi' + 1) term of the psi equation). The charge feedback
    cannot remove a forced oscillation, so dL settles into one of amplitude
    |D| below; its mean is zero at this order.

    Parameters
    ----------
    l_ref : float, m
    gains : dict
        ``{"C1": C1~, "C2": C2~}``.
    theta0 : float, rad
        Out-of-plane amplitude.

    Returns
    -------
    dict
        ``dL`` (m) and ``psi`` (rad) amplitudes, and ``frequency`` (units of Omega).
    """
    s = 4j
    C1, C2 = gains["C1"], gains["C2"]
    M = np.array([[s**2 + 3, 2 * s / l_ref], [-2 * l_ref * s, s**2 + C2 * s + C1 - 9]])
    F = np.array([2j * theta0**2, -4 * l_ref * theta0**2])  # Re(F e^{4 i tau})
    psi, dL = np.linalg.solve(M, F)
    return {"dL": float(abs(dL)), "psi": float(abs(psi)), "frequency": 4.0}
