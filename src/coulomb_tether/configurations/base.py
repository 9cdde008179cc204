"""The protocol every relative-equilibrium configuration implements.

A configuration module is the single source of truth for its physics: the reference
charge product, the exact kinematics between the relative position vector and
(L, angles), the linearised closed-loop model, and the gains it uses. The linear
analysis, the nonlinear simulation, the report and the tests all ask it.

Conventions (SI, except where nondimensional is stated):

- Hill frame O = {o_r, o_theta, o_h} of the chief (formation centre of mass) orbit.
- r = rho_1 - rho_2 is the relative position of craft 1 with respect to craft 2;
  L = |r|; the tether axis of the body frame B points along r.
- Nondimensional time tau = Omega t; primes are d/dtau. Linear-model states keep
  lengths in metres and angles in radians, as in the dissertation (Eq. 4.43).
- The nondimensional charge-product unit is
  ``Q0 = Omega^2 L_ref^3 m1 m2 / ((m1 + m2) k_c)`` (C^2), so that Eq. 4.7 reads
  Q_ref = -3 Q0 and Eq. 5.6 reads Q_ref = +Q0.
"""

from dataclasses import dataclass

import numpy as np
from numba import njit

from .. import constants


def charge_unit(m1, m2, l_ref, omega, k_c=constants.K_C):
    """The charge-product unit ``Q0 = Omega^2 L_ref^3 m1 m2 / ((m1 + m2) k_c)``.

    Parameters
    ----------
    m1, m2 : float, kg
        Craft masses.
    l_ref : float, m
        Reference separation.
    omega : float, rad/s
        Chief orbit rate.
    k_c : float, N m^2/C^2
        Coulomb's constant.

    Returns
    -------
    float, C^2
    """
    return omega**2 * l_ref**3 * m1 * m2 / ((m1 + m2) * k_c)


@njit(cache=True, inline="always", error_model="numpy")
def reduced_mass(m1, m2):
    """The reduced mass of the pair, ``m1 m2 / (m1 + m2)``.

    Compiled so that the observer and the Python layers share it.

    Parameters
    ----------
    m1, m2 : float, kg

    Returns
    -------
    float, kg
    """
    return m1 * m2 / (m1 + m2)


@dataclass(frozen=True)
class LinearModel:
    """A linearised closed-loop model ``x' = (A0 + B K) x`` in nondimensional time.

    Attributes
    ----------
    A0 : numpy.ndarray
        Open-loop state matrix (6 x 6), tau = Omega t.
    B : numpy.ndarray
        Input matrix (6 x m): columns act on the state derivatives.
    K : numpy.ndarray
        Feedback gain matrix (m x 6), u = K x.
    states : tuple of str
        State names, e.g. ``("psi", "psi'", "dL", "dL'", "theta", "theta'")``.
    inputs : tuple of str
        Input names; ``"u_Q"`` is the charge input in nondimensional acceleration
        units of metres (``u_Q = L_ref dQ / Q0``), thrust inputs likewise.
    coupled : tuple of int
        Indices of the coupled, controlled states whose characteristic polynomial is
        ``char_poly``.
    decoupled : dict
        Mode name -> state indices of each decoupled mode.
    """

    A0: np.ndarray
    B: np.ndarray
    K: np.ndarray
    states: tuple
    inputs: tuple
    coupled: tuple
    decoupled: dict

    @property
    def A(self):
        """The closed-loop state matrix ``A0 + B K``."""
        return self.A0 + self.B @ self.K

    def block(self, indices):
        """The closed-loop matrix restricted to ``indices`` (a decoupled block)."""
        idx = np.asarray(indices)
        return self.A[np.ix_(idx, idx)]


def second_derivative_from_cartesian(config, q, qdot, rddot):
    """Accelerations of (L, a1, a2) from the Cartesian relative acceleration.

    With ``r = L u(a1, a2)``: ``r'' = J q'' + (dJ/dt) q'``, solved for ``q''``.

    Parameters
    ----------
    config : configuration module
    q : array (3,)
        (L, a1, a2) in m, rad.
    qdot : array (3,)
        Their rates (any consistent time unit).
    rddot : array (3,)
        Relative acceleration in Hill components (same units).
    """
    L, a1, a2 = q
    Ld, a1d, a2d = qdot
    u, ua, ub, uaa, uab, ubb = config.unit_vector_derivatives(a1, a2)
    J = np.column_stack([u, L * ua, L * ub])
    Jdot_qdot = (2 * Ld * (ua * a1d + ub * a2d)
                 + L * (uaa * a1d**2 + 2 * uab * a1d * a2d + ubb * a2d**2))
    return np.linalg.solve(J, rddot - Jdot_qdot)


def stack(x, y, z):
    """Hill components ``(x, y, z)`` (numbers or arrays of one shape ``s``) as one
    array of shape ``s + (3,)``: how the configurations build their unit vectors for
    one run or many at once."""
    return np.stack(np.broadcast_arrays(x, y, z), axis=-1)


def psi_dl_disturbance_entries(l_ref, rate, accel):
    """The forcing ``d`` of a moving reference for the radial and along-track tethers
    (Eq. 6.13, 9.19), whose states start ``(psi, psi', dL, dL')``.

    Parameters
    ----------
    l_ref : float, m
    rate : float, m/rad
        ``L'_ref`` (tau = Omega t).
    accel : float, m/rad^2
        ``L''_ref``.

    Returns
    -------
    list
        ``(0, -2 L'_ref/L_ref, 0, -L''_ref, 0, 0)``: the Coriolis drag of the changing
        length on psi, and the reference acceleration the charge law does not supply.
    """
    return [0, -2 * rate / l_ref, 0, -accel, 0, 0]


def cartesian_from_spherical(config, q, qdot):
    """Relative position and velocity from (L, a1, a2) and their rates.

    Parameters
    ----------
    q, qdot : numpy.ndarray (..., 3)
        ``(L, a1, a2)`` and their rates, for one run (3,) or many (n, 3).

    Returns
    -------
    r, rdot : numpy.ndarray (..., 3)
        Hill-frame components, same length/time units as the input.
    """
    q, qdot = np.asarray(q), np.asarray(qdot)
    L, a1, a2 = (q[..., i] for i in range(3))
    u, ua, ub, *_ = config.unit_vector_derivatives(a1, a2)
    L, Ld, a1d, a2d = (v[..., None] for v in (L, qdot[..., 0], qdot[..., 1], qdot[..., 2]))
    r = L * u
    rdot = Ld * u + L * (ua * a1d + ub * a2d)
    return r, rdot


def initial_fields_for(angle_names):
    """The [initial] fields of a configuration: dL, its angles, and their rates (SI).

    Parameters
    ----------
    angle_names : tuple of str
        The configuration's two angle names.
    """
    import math

    from ..fields import Field

    half = math.pi / 2
    # the angles are deviations: kept below the Euler-angle singularity at pi/2
    ranges = {"dL": dict(lo=-1e6, hi=1e6, why="separation deviation"),
              "dL_rate": dict(lo=-100.0, hi=100.0, why="separation rate deviation"),
              "angle": dict(lo=-half, hi=half, bounds="()",
                            why="a deviation, below the Euler-angle singularity"),
              "angle_rate": dict(lo=-0.1, hi=0.1, why="an angular rate deviation, "
                                 "0.1 rad/s is 1400 times the GEO rate")}
    fields = {}
    for key, unit in (("dL", "m"),) + tuple((a, "rad") for a in angle_names):
        kind = "dL" if key == "dL" else "angle"
        doc = (f"initial {key}" if key != "dL" else
               "initial dL (L0 + dL above r1 + r2, dL at most L0)")
        fields[key] = Field("float", default=0.0, unit=unit, doc=doc, **ranges[kind])
        fields[f"{key}_rate"] = Field("float", default=0.0, unit=f"{unit}/s",
                                      doc=f"initial d({key})/dt", **ranges[f"{kind}_rate"])
    return fields


def build_linear_model(config, l_ref, g, rate=0.0):
    """A :class:`LinearModel` from ``config.linear_entries`` (coupled states 0-3).

    The input names (columns of B) and the decoupled modes are the configuration's
    ``inputs`` and ``decoupled`` attributes.

    Parameters
    ----------
    config : configuration module
    l_ref : float, m
    g : dict
        Tilde gains.
    rate : float, m/rad
        Reference rate ``L'_ref = dL_ref/dtau`` of the frozen model (chapters 6, 9);
        0 for a constant reference.
    """
    A0, B, K = (np.array(m, dtype=float) for m in config.linear_entries(l_ref, g, rate))
    return LinearModel(A0=A0, B=B, K=K, states=config.states, inputs=config.inputs,
                       coupled=(0, 1, 2, 3), decoupled=dict(config.decoupled))


def linear_model_of(module_name):
    """The ``linear_model(l_ref, g, rate=0.0)`` function of the module ``module_name``.

    Each configuration module binds ``linear_model = linear_model_of(__name__)``, so
    that every caller asks ``config.linear_model`` and the construction lives here.
    """
    import sys

    def linear_model(l_ref, g, rate=0.0):
        """The closed-loop :class:`LinearModel` for reference length ``l_ref``.

        Parameters
        ----------
        l_ref : float, m
        g : dict
            Tilde gains.
        rate : float, m/rad
            Reference rate ``L'_ref`` (tau = Omega t); 0 for a constant reference.
        """
        return build_linear_model(sys.modules[module_name], l_ref, g, rate)

    return linear_model


def disturbance(config, l_ref, rate, accel):
    """The forcing ``d`` of ``x' = A x + d`` along a moving reference (Eq. 6.13, 9.19).

    Parameters
    ----------
    config : configuration module
    l_ref : float, m
    rate : float, m/rad
        ``L'_ref = dL_ref/dtau``.
    accel : float, m/rad^2
        ``L''_ref = d^2 L_ref/dtau^2``.

    Returns
    -------
    numpy.ndarray (6,)
        In the order and units of ``config.states`` per tau (rad/rad, m/rad, ...).
    """
    return np.array(config.disturbance_entries(l_ref, rate, accel), dtype=float)


def steady_state_offsets(config, l_ref, g, rate=0.0, accel=0.0, d=None):
    """Steady-state deviations ``x = -A^-1 d`` of the closed-loop linear model.

    With a reference that changes at the constant ``k = L'_ref/L_ref`` and a constant
    ``L''_ref`` the model is frozen, and these are the offsets the deviations settle
    to (Eq. 6.14, 9.20 as re-derived); along any slow manoeuvre they are quasi-steady.

    Parameters
    ----------
    config : configuration module
    l_ref : float, m
    g : dict
        Tilde gains.
    rate : float, m/rad
        ``L'_ref`` (tau = Omega t); enters both ``A`` and the default ``d``.
    accel : float, m/rad^2
        ``L''_ref``.
    d : array (6,), optional
        Constant forcing of the state derivatives (nondimensional time, the units of
        ``config.states``), e.g. a perturbation; by default :func:`disturbance` of
        the reference's own motion (zero for a constant reference, where the
        equilibrium is the reference itself).

    Returns
    -------
    dict
        ``dL`` (m) and the configuration's two angles (rad).
    """
    names = ("dL",) + tuple(config.angles)
    d = (disturbance(config, l_ref, rate, accel) if d is None
         else np.asarray(d, dtype=float))
    if not np.any(d):
        # undisturbed, the reference is an equilibrium whatever the gains; no solve, so
        # gains that make A singular (e.g. C1~ = 0 along-track) still get an answer
        return dict.fromkeys(names, 0.0)
    model = build_linear_model(config, l_ref, g, rate)
    x = -np.linalg.solve(model.A, d)
    return {name: float(x[config.states.index(name)]) + 0.0 for name in names}
