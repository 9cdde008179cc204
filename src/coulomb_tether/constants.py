"""Physical constants with the dissertation's values (SI units throughout).

Every quantity here is a plain float in SI units.
"""

#: Coulomb's constant k_c, N m^2 / C^2 (the dissertation uses 8.99e9, Sec. 4.2).
K_C = 8.99e9

#: Earth's gravitational parameter mu = G M_e, m^3 / s^2.
MU_EARTH = 3.986004418e14

#: Equatorial radius of the Earth, m (orbit sanity checks only).
R_EARTH = 6.378137e6

#: Orbit rate of the geostationary chief orbit used throughout, rad/s (Table 4.1).
OMEGA_GEO = 7.2915e-5


#: Solar radiation flux at 1 AU used in Section 5.4.3, W/m^2.
SOLAR_FLUX = 1372.5398

#: Speed of light as Section 5.4.3 rounds it, m/s.
SRP_LIGHT_SPEED = 2.997e8

#: Radiation pressure coefficient of Section 5.4.3.
SRP_CR = 1.3

#: Sun elevation above the equatorial (orbit) plane, 23 deg 27 min (Fig. 5.9), rad.
SUN_ELEVATION = (23.0 + 27.0 / 60.0) * 3.141592653589793 / 180.0


def chief_radius(omega, mu=MU_EARTH):
    """Radius of the circular chief orbit with rate ``omega``.

    Parameters
    ----------
    omega : float, rad/s
        Orbit rate of the circular chief orbit.
    mu : float, m^3/s^2
        Gravitational parameter of the central body.

    Returns
    -------
    float, m
        ``(mu / omega^2)^(1/3)`` (Kepler's third law, Eq. 4.39).
    """
    return (mu / omega**2) ** (1.0 / 3.0)
