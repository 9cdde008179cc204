"""Orbit-normal Coulomb tether: section 5.2.2 of the dissertation.

The tether lies along the orbit-normal axis o_h; its attitude is given by the 2-1
Euler angles (theta, phi). SI units.
"""

from .. import constants
from .base import charge_unit

name = "orbit-normal"


def q_ref(m1, m2, l_ref, omega, k_c=constants.K_C):
    """Reference charge product of the orbit-normal equilibrium (Eq. 5.6), C^2.

    ``+Omega^2 L^3 m1 m2 / (k_c (m1 + m2))``: positive, a repulsive (compressive)
    Coulomb tether.
    """
    return charge_unit(m1, m2, l_ref, omega, k_c)
