"""Differential solar radiation pressure on the two craft (Eq. 5.34, Section 5.4.3).

SI units. The inertial frame is the one of the nonlinear engine: x along the chief
position at t = 0, z along the chief orbit normal (the orbit is taken as the
equatorial plane, Fig. 5.9). The Sun is fixed in this frame (the 3-day runs ignore the
Earth's motion about it), at the elevation ``sun_elevation`` above the orbit plane on
the +orbit-normal side and at the azimuth ``sun_azimuth`` from x.

Eq. 5.34 reads ``r_s = -Cr A F / (m c) r / |r|^3`` with r from the Sun to the planet
(in AU); with the leading minus sign the acceleration would point *towards* the Sun.
Radiation pressure pushes away from the Sun, and the dissertation's offsets
(-0.0255 rad, -0.2125 m) follow only with that direction (docs/dissertation-notes.md), so here

    a_i = Cr A_i F / (m_i c d^2) * (-s_hat),     d in AU, s_hat the unit Sun vector.

Each craft shows the Sun a constant area (Section 5.4.3: cylinders of radius 0.5 m and
height 1 m; craft 1 its 1 m^2 side, craft 2 its pi/4 m^2 end).
"""

import math

import numpy as np

from . import constants


def sun_direction(elevation, azimuth=0.0):
    """Unit vector from the formation to the Sun in the engine's inertial axes.

    Parameters
    ----------
    elevation : float, rad
        Angle of the Sun above the orbit plane (+orbit-normal side).
    azimuth : float, rad
        Angle of its projection on the orbit plane from the inertial x axis.

    Returns
    -------
    numpy.ndarray (3,)
    """
    ce = math.cos(elevation)
    return np.array([ce * math.cos(azimuth), ce * math.sin(azimuth), math.sin(elevation)])


def srp_acceleration(area, mass, *, cr=constants.SRP_CR, flux=constants.SOLAR_FLUX,
                     light_speed=constants.SRP_LIGHT_SPEED, distance=1.0,
                     elevation=constants.SUN_ELEVATION, azimuth=0.0):
    """Inertial solar-radiation-pressure acceleration of one craft (Eq. 5.34), m/s^2.

    Parameters
    ----------
    area : float, m^2
        Cross-section the craft shows the Sun.
    mass : float, kg
    cr : float
        Radiation pressure coefficient (1: absorbing, 2: mirror).
    flux : float, W/m^2
        Solar flux at 1 AU.
    light_speed : float, m/s
    distance : float, AU
        Sun distance.
    elevation, azimuth : float, rad
        Sun direction (:func:`sun_direction`).

    Returns
    -------
    numpy.ndarray (3,)
        Points away from the Sun (Eq. 5.34 as corrected in docs/dissertation-notes.md).
    """
    magnitude = cr * area * flux / (mass * light_speed * distance**2)
    return -magnitude * sun_direction(elevation, azimuth)


def srp_accelerations(srp, masses):
    """Inertial SRP accelerations of craft 1 and 2 (m/s^2) from a resolved [srp] table.

    Parameters
    ----------
    srp : dict
        Keys ``areas`` (m^2, pair), ``cr``, ``flux`` (W/m^2), ``light_speed`` (m/s),
        ``distance`` (AU), ``sun_elevation``, ``sun_azimuth`` (rad).
    masses : (float, float), kg

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        Accelerations (3,) of craft 1 and craft 2 in the engine's inertial axes.
    """
    kw = dict(cr=srp["cr"], flux=srp["flux"], light_speed=srp["light_speed"],
              distance=srp["distance"], elevation=srp["sun_elevation"],
              azimuth=srp["sun_azimuth"])
    return tuple(srp_acceleration(a, m, **kw) for a, m in zip(srp["areas"], masses))


def disturbance_input(config, l_ref):
    """Map a relative Hill-frame acceleration onto the linear model's state derivatives.

    At the reference (angles zero, L = L_ref) the relative acceleration r'' splits as
    ``r'' = J q''`` with ``J = [u, L u_a1, L u_a2]`` (the exact kinematics of
    ``config``); the rows of ``J^-1`` give the (L, a1, a2) accelerations.

    Parameters
    ----------
    config : configuration module
    l_ref : float, m

    Returns
    -------
    numpy.ndarray (6, 3)
        ``E`` such that a constant relative acceleration ``a`` (m per tau^2, Hill axes)
        adds ``E a`` to the linear model's ``x'``.
    """
    u, ua, ub, *_ = config.unit_vector_derivatives(0.0, 0.0)
    Jinv = np.linalg.inv(np.column_stack([u, l_ref * ua, l_ref * ub]))
    a1, a2 = config.angles
    rows = {"dL'": Jinv[0], f"{a1}'": Jinv[1], f"{a2}'": Jinv[2]}
    E = np.zeros((len(config.states), 3))
    for i, state in enumerate(config.states):
        if state in rows:
            E[i] = rows[state]
    return E


def relative_disturbance(a1, a2, omega):
    """Relative inertial acceleration ``a1 - a2`` in linear-model units (m per tau^2).

    Parameters
    ----------
    a1, a2 : array (3,), m/s^2
        Inertial accelerations of craft 1 and 2.
    omega : float, rad/s
    """
    return (np.asarray(a1, dtype=float) - np.asarray(a2, dtype=float)) / omega**2


def augmented_linear_system(A, E, da):
    """The linear model driven by the rotating inertial disturbance, as ``z' = F z``.

    In the Hill frame an inertially fixed relative acceleration ``da`` (m per tau^2)
    reads ``(c da_X + s da_Y, -s da_X + c da_Y, da_Z)`` with ``c, s = cos tau, sin tau``.
    Appending the states ``(c, s, 1)`` (``c' = -s``, ``s' = c``) makes the forced
    model autonomous and exactly linear, so the same propagator integrates it.

    Parameters
    ----------
    A : numpy.ndarray (n, n)
        Closed-loop state matrix.
    E : numpy.ndarray (n, 3)
        :func:`disturbance_input`.
    da : array (3,)
        Relative inertial disturbance, m per tau^2 (:func:`relative_disturbance`).

    Returns
    -------
    numpy.ndarray (n + 3, n + 3)
        Start from ``[x0, 1, 0, 1]``.
    """
    n = A.shape[0]
    F = np.zeros((n + 3, n + 3))
    F[:n, :n] = A
    dX, dY, dZ = (float(v) for v in da)
    F[:n, n] = E @ np.array([dX, dY, 0.0])
    F[:n, n + 1] = E @ np.array([dY, -dX, 0.0])
    F[:n, n + 2] = E @ np.array([0.0, 0.0, dZ])
    F[n, n + 1] = -1.0
    F[n + 1, n] = 1.0
    return F


def forced_response(A, E, da):
    """Steady linear response to the SRP disturbance: constant part and orbit-rate phasor.

    With the Hill-frame disturbance of :func:`augmented_linear_system` the forcing is
    ``f(tau) = E (0, 0, da_Z) + fc cos tau + fs sin tau`` with
    ``fc = E (da_X, da_Y, 0)`` and ``fs = E (da_Y, -da_X, 0)``; once the transient has
    decayed the state is ``x(tau) = x_c + Re(X exp(i tau))`` with
    ``x_c = -A^-1 E (0, 0, da_Z)`` and ``X = (i I - A)^-1 (fc - i fs)``.

    Parameters
    ----------
    A : numpy.ndarray (n, n)
        Closed-loop state matrix (tau = Omega t).
    E : numpy.ndarray (n, 3)
        :func:`disturbance_input`.
    da : array (3,), m per tau^2
        Relative inertial disturbance (:func:`relative_disturbance`).

    Returns
    -------
    x_c : numpy.ndarray (n,), m or rad
    X : numpy.ndarray (n,) complex, m or rad
    """
    dX, dY, dZ = (float(v) for v in da)
    x_c = -np.linalg.solve(A, E @ np.array([0.0, 0.0, dZ]))
    fc, fs = E @ np.array([dX, dY, 0.0]), E @ np.array([dY, -dX, 0.0])
    X = np.linalg.solve(1j * np.eye(A.shape[0]) - A, fc - 1j * fs)
    return x_c, X


def separation_acceleration(config, l_ref, g, q_ref, q, qdot, d):
    """Exact L'' (m per tau^2) of the charge-controlled pair in the Hill frame.

    With ``r = L u(a1, a2)`` the projection of the relative equation of motion on u is
    exact (``u . u' = 0``, ``u . u'' = -|u'|^2``):

        L'' = L |u'|^2 + u . (2 y' + 3 x, -2 x', -z) + Q~ L_ref^3 / L^2 + u . d,

    ``Q~ = Q_ref~ - C1~ (L - L_ref) / L_ref - C2~ L' / L_ref`` the commanded charge
    product in units of ``Omega^2 L_ref^3 mu_red / k_c`` (Eq. 4.18), vacuum. The
    thrusts of chapter 5 are orthogonal to r and drop out.

    Parameters
    ----------
    config : configuration module
    l_ref : float, m
    g : dict
        Tilde gains (``C1``, ``C2`` used).
    q_ref : float
        Reference charge product in units of ``Omega^2 L_ref^3 mu_red / k_c``
        (+1 orbit-normal, -3 radial).
    q : (float, float, float)
        ``(L [m], a1 [rad], a2 [rad])``.
    qdot : (float, float, float)
        Their tau-rates (m, rad per tau).
    d : array (3,), m per tau^2
        Relative disturbance in Hill axes.
    """
    L, a, b = q
    Ld, ad, bd = qdot
    u, ua, ub, *_ = config.unit_vector_derivatives(a, b)
    udot = ua * ad + ub * bd
    r, rdot = L * u, Ld * u + L * udot
    hill = np.array([2 * rdot[1] + 3 * r[0], -2 * rdot[0], -r[2]])
    charge = q_ref - g["C1"] * (L - l_ref) / l_ref - g["C2"] * Ld / l_ref
    return L * (udot @ udot) + u @ hill + charge * l_ref**3 / L**2 + u @ np.asarray(d)


def srp_separation_second_order(config, l_ref, g, da, *, n_phase=32, eps=1e-3):
    """Mean separation offset under SRP to second order: linear offset + quadratic shift.

    Derivation. Write the state as ``x = x1 + x2 + ...`` in powers of the disturbance.
    ``x1`` is the steady linear response (:func:`forced_response`): the constant
    orbit-normal part gives the linear offset (Eq. 5.38), the in-plane part, rotating
    at the orbit rate in the Hill frame, drives orbit-rate oscillations of the angles.
    At second order the separation obeys ``dL2'' = a dL2 + b dL2' + N2(x1, d)`` with
    ``a, b`` its row of the closed-loop matrix (decoupled from the angles) and ``N2``
    the quadratic part of the exact ``L''`` (:func:`separation_acceleration`): the
    centripetal ``L |u'|^2``, the Coriolis and tidal projections and the products of
    the disturbance with the angles. Averaged over an orbit (``dL2`` is bounded, so
    its second derivative averages to zero) the mean shift is ``<dL2> = -<N2> / a``,
    ``-a = 3 + C1~`` for the orbit-normal tether. ``N2`` is taken by a central second
    difference in the amplitude ``eps`` of ``(x1, d)``, exact for the quadratic part
    up to ``O(eps^2)``; the orbit average is exact on ``n_phase >= 5`` phases because
    ``N2`` holds harmonics up to the second.

    Parameters
    ----------
    config : configuration module
        One whose linear dL equation is decoupled from the angles (orbit-normal).
    l_ref : float, m
    g : dict
        Tilde gains.
    da : array (3,), m per tau^2
        Relative inertial disturbance (:func:`relative_disturbance`).
    n_phase : int
        Phases of the orbit average.
    eps : float
        Relative amplitude step of the second difference.

    Returns
    -------
    dict
        ``linear`` (m, the first-order offset), ``shift`` (m, the second-order mean
        shift), ``mean`` (m, their sum), ``amplitudes`` (state name -> orbit-rate
        amplitude of the linear response, m or rad).

    Raises
    ------
    ValueError
        If dL couples linearly to the angles in ``config`` (its mean would then shift
        the angles' equations too).
    """
    from .configurations.base import charge_unit

    model = config.linear_model(l_ref, g)
    A, states = model.A, list(model.states)
    iL, iLd = states.index("dL"), states.index("dL'")
    others = [k for k in range(len(states)) if k not in (iL, iLd)]
    if np.any(A[iLd, others] != 0.0) or np.any(A[others][:, [iL, iLd]] != 0.0):
        raise ValueError(f"configuration {config.name!r}: dL is coupled to the angles in "
                         "the linear model; the separation-only second-order mean does "
                         "not apply")
    q_ref = config.q_ref(1.0, 1.0, l_ref, 1.0) / charge_unit(1.0, 1.0, l_ref, 1.0)
    E = disturbance_input(config, l_ref)
    x_c, X = forced_response(A, E, da)
    a1, a2 = config.angles
    pick = [states.index(s) for s in ("dL", a1, a2)]
    pick_rate = [states.index(s + "'") for s in ("dL", a1, a2)]
    dX, dY, dZ = (float(v) for v in da)

    def lddot(scale, tau):
        x = scale * (x_c + (X * np.exp(1j * tau)).real)
        c, s = math.cos(tau), math.sin(tau)
        d = scale * np.array([c * dX + s * dY, -s * dX + c * dY, dZ])
        q = x[pick] + np.array([l_ref, 0.0, 0.0])
        return separation_acceleration(config, l_ref, g, q_ref, q, x[pick_rate], d)

    taus = 2 * math.pi * np.arange(n_phase) / n_phase
    n2 = np.mean([(lddot(eps, t) + lddot(-eps, t) - 2 * lddot(0.0, t)) / (2 * eps**2)
                  for t in taus])
    shift = -float(n2) / float(A[iLd, iL])
    return {"linear": float(x_c[iL]), "shift": shift, "mean": float(x_c[iL]) + shift,
            "amplitudes": {s: float(abs(X[i])) for i, s in enumerate(states)
                           if not s.endswith("'")}}
