"""Along-track Coulomb tether: section 5.2.1 of the dissertation.

The tether lies along the along-track axis o_theta; its attitude is given by the 3-1
Euler angles (psi, phi). SI units.
"""

from .. import constants

name = "along-track"


def q_ref(m1, m2, l_ref, omega, k_c=constants.K_C):
    """Reference charge product of the along-track equilibrium (Eq. 5.1): zero, C^2.

    A leader-follower pair on one circular orbit needs no tether tension.
    """
    return 0.0
