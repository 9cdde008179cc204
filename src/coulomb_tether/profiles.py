"""Reference-length profiles ``L_ref(t)`` with exact derivatives (chapters 6, 8, 9).

Three kinds, each giving ``L_ref``, ``L'_ref`` and ``L''_ref`` in closed form (no
numerical differentiation), in SI through :meth:`Profile.evaluate` and, inside the
compiled right-hand side, in the engine's nondimensional units through
:func:`reference_state`:

``"constant"``
    ``L_ref = L0`` (chapters 4-5, regulation).
``"ramp"``
    A constant rate ``K_L = (L1 - L0) / duration`` from ``start`` to
    ``start + duration`` (Sections 6.4, 9.4). The rate jumps at both corners, so
    ``L''_ref`` is a Dirac impulse there; it is reported as 0 (the impulse has no
    finite value), which is why chapter 8 smooths the corners.
``"smooth"``
    The rate rises and falls through the tanh transitions of Eq. 8.1-8.6:
    ``L'_ref = K_L [F(t; t_s, sigma_s) - F(t; t_e, sigma_e)]``,
    ``F(t; t_c, sigma) = (1 + tanh((t - t_c) / sigma)) / 2`` (Eq. 8.3),
    with the centres ``t_s = start + 16 sigma_s`` and ``t_e = start + duration -
    16 sigma_e`` so that the rate is zero (to ``e^-32``) before ``start`` and after
    ``start + duration`` (Sec. 8.2: tanh saturates beyond 16 sigma). ``L_ref`` is the
    exact integral (Eq. 8.6, ``int F dt = (t + sigma ln cosh((t - t_c)/sigma)) / 2``)
    from ``L_ref(0) = L0``, and ``K_L`` is chosen so that the final length is exactly
    ``L1``. ``L''_ref = K_L [sech^2(.)/(2 sigma_s) - sech^2(.)/(2 sigma_e)]`` (Eq. 8.4).

Units: SI (m, s) in :class:`Profile`; nondimensional (lengths in units of L0, time
tau = Omega t) in the compiled kernels and in the parameter vector.
"""

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from .dynamics import layout as P

#: profile kinds and their codes in the parameter vector
KINDS = {"constant": 0, "ramp": 1, "smooth": 2}
#: half-width of a tanh transition in units of its sigma (Sec. 8.2)
HALF_WIDTH = 16.0
_LN2 = math.log(2.0)


@njit(cache=True, inline="always", error_model="numpy")
def _logcosh(x):
    """``ln cosh x`` without overflow."""
    a = abs(x)
    return a + math.log1p(math.exp(-2.0 * a)) - _LN2


@njit(cache=True, inline="always", error_model="numpy")
def _step_integral(t, tc, sigma):
    """``int_0^t F(s; tc, sigma) ds`` for ``F = (1 + tanh((s - tc)/sigma)) / 2``."""
    return 0.5 * (t + sigma * (_logcosh((t - tc) / sigma) - _logcosh(tc / sigma)))


@njit(cache=True, inline="always", error_model="numpy")
def _sech2(x):
    if abs(x) > 350.0:
        return 0.0
    c = math.cosh(x)
    return 1.0 / (c * c)


@njit(cache=True, inline="always", error_model="numpy")
def profile_state(t, kind, l0, rate, t0, t1, sig0, sig1):
    """``(L, L', L'')`` of a profile at time ``t`` (any consistent units).

    Parameters
    ----------
    t : float
        Time.
    kind : float
        Profile code (:data:`KINDS`).
    l0 : float
        Initial length.
    rate : float
        The manoeuvre rate K_L.
    t0, t1 : float
        Ramp: start and end of the manoeuvre. Smooth: the transition centres.
    sig0, sig1 : float
        Smooth: the transition widths (unused otherwise).
    """
    if kind == 0.0:
        return l0, 0.0, 0.0
    if kind == 1.0:
        if t < t0:          # the rate switches on at t0 itself: a ramp from t = 0 moves at once
            return l0, 0.0, 0.0
        if t >= t1:
            return l0 + rate * (t1 - t0), 0.0, 0.0
        return l0 + rate * (t - t0), rate, 0.0
    x0 = (t - t0) / sig0
    x1 = (t - t1) / sig1
    L = l0 + rate * (_step_integral(t, t0, sig0) - _step_integral(t, t1, sig1))
    Ld = rate * 0.5 * (math.tanh(x0) - math.tanh(x1))
    Ldd = rate * (_sech2(x0) / (2.0 * sig0) - _sech2(x1) / (2.0 * sig1))
    return L, Ld, Ldd


@njit(cache=True, inline="always", error_model="numpy")
def reference_state(tau, p):
    """``(L_ref, L'_ref, L''_ref)`` at ``tau`` from the parameter vector (nondimensional)."""
    return profile_state(tau, p[P.REF_KIND], p[P.L_REF], p[P.REF_RATE], p[P.REF_T0],
                         p[P.REF_T1], p[P.REF_SIG0], p[P.REF_SIG1])


@dataclass(frozen=True)
class Profile:
    """A reference-length profile in SI units.

    Attributes
    ----------
    kind : {"constant", "ramp", "smooth"}
    L0 : float, m
        Initial reference length.
    L1 : float, m
        Final reference length (``L0`` for a constant profile).
    start : float, s
        Start of the manoeuvre.
    duration : float, s
        Length of the manoeuvre (0 for a constant profile).
    sigma : (float, float), s
        Widths of the start and end transitions (smooth profiles).
    """

    kind: str
    L0: float
    L1: float
    start: float = 0.0
    duration: float = 0.0
    sigma: tuple = (0.0, 0.0)

    @property
    def code(self):
        """The profile's code in the parameter vector."""
        return KINDS[self.kind]

    @property
    def times(self):
        """``(t0, t1)``, s: ramp start and end, or the smooth transition centres."""
        if self.kind == "smooth":
            return (self.start + HALF_WIDTH * self.sigma[0],
                    self.start + self.duration - HALF_WIDTH * self.sigma[1])
        return self.start, self.start + self.duration

    @property
    def rate(self):
        """The manoeuvre rate K_L, m/s (0 for a constant profile).

        For the smooth profile it is the plateau rate, chosen so that the profile ends
        exactly at ``L1``.
        """
        if self.kind == "constant" or self.L1 == self.L0:
            return 0.0
        if self.kind == "ramp":
            return (self.L1 - self.L0) / self.duration
        t0, t1 = self.times
        s0, s1 = self.sigma
        # int_0^inf (F0 - F1) dt: the t -> inf limits of the step integrals differ by
        # (t1 - t0)/2 + (s1 - s0) ln2 / 2, less their (finite) difference at t = 0
        at_inf = 0.5 * (t1 - t0) + 0.5 * (s1 - s0) * _LN2
        at_zero = 0.5 * (s0 * _logcosh(t0 / s0) - s1 * _logcosh(t1 / s1))
        return (self.L1 - self.L0) / (at_inf - at_zero)

    def evaluate(self, t):
        """``(L_ref, L'_ref, L''_ref)`` at times ``t`` (s), in m, m/s, m/s^2.

        Parameters
        ----------
        t : float or numpy.ndarray, s
        """
        t = np.asarray(t, dtype=float)
        out = np.empty((3,) + t.shape)
        t0, t1 = self.times
        s0, s1 = self.sigma if self.kind == "smooth" else (1.0, 1.0)
        flat = t.reshape(-1)
        res = out.reshape(3, -1)
        for i in range(flat.size):
            res[:, i] = profile_state(flat[i], float(self.code), self.L0, self.rate,
                                      t0, t1, s0, s1)
        return out[0], out[1], out[2]

    def nondimensional(self, omega):
        """Profile entries of the parameter vector: lengths / L0, times * omega.

        Parameters
        ----------
        omega : float, rad/s

        Returns
        -------
        dict
            ``{offset: value}`` for the ``REF_*`` entries of
            :mod:`coulomb_tether.dynamics.layout` (``L_REF`` is 1: the unit).
        """
        t0, t1 = self.times
        s0, s1 = self.sigma if self.kind == "smooth" else (1.0, 1.0)
        return {P.REF_KIND: float(self.code), P.REF_RATE: self.rate / (omega * self.L0),
                P.REF_T0: t0 * omega, P.REF_T1: t1 * omega, P.REF_SIG0: s0 * omega,
                P.REF_SIG1: s1 * omega}

    def breaks(self):
        """Times (s) where the profile's rate jumps or a tanh transition begins or ends.

        Integrators restart there: a ramp's corners, and the edges ``t_c -+ 16 sigma``
        of each smooth transition, which is far shorter than a step elsewhere.
        """
        if self.kind == "constant":
            return []
        t0, t1 = self.times
        if self.kind == "ramp":
            return [t0, t1]
        s0, s1 = self.sigma
        return sorted({t0 - HALF_WIDTH * s0, t0 + HALF_WIDTH * s0,
                       t1 - HALF_WIDTH * s1, t1 + HALF_WIDTH * s1})

    def rate_range(self):
        """``(min, max)`` of ``L'_ref / L_ref`` over the profile, 1/s.

        Evaluated on the profile's own corners and a fine grid of its transitions.
        """
        if self.kind == "constant" or self.rate == 0.0:
            return 0.0, 0.0
        t = np.linspace(self.start, self.start + self.duration, 20001)
        L, Ld, _ = self.evaluate(t)
        k = Ld / L
        if self.kind == "ramp":   # the rate holds up to the end corner, where L = L1
            k = np.append(k, self.rate / self.L1)
        return float(k.min()), float(k.max())


def sigma_min(rate, L, m1, m2, omega, q_max, k_c=None):
    """The narrowest tanh transition the charge limit allows (Eq. 8.10), s.

    The peak reference acceleration ``K_L / (2 sigma)`` (Eq. 8.5) must be produced by
    the available charge product, taken as the repulsive ``Q = +q_max^2`` (equal charge
    magnitudes ``q_max`` on both craft), at the length ``L`` (the dissertation uses L0
    for the start and the final length for the end transition):
    ``sigma_min = K_L / (6 Omega^2 L + 2 k_c Q (m1 + m2) / (m1 m2 L^2))``.

    Parameters
    ----------
    rate : float, m/s
        The manoeuvre rate K_L (its magnitude is used).
    L : float, m
    m1, m2 : float, kg
    omega : float, rad/s
    q_max : float, C
        Charge limit of each craft.
    k_c : float, N m^2/C^2, optional
        Coulomb's constant (the package's by default).

    Returns
    -------
    float, s
    """
    from .constants import K_C

    k_c = K_C if k_c is None else k_c
    Q = q_max * q_max
    return abs(rate) / (6.0 * omega**2 * L + 2.0 * k_c * Q * (m1 + m2) / (m1 * m2 * L * L))


def from_scenario(scenario):
    """The :class:`Profile` of a scenario's ``[reference]`` table.

    Parameters
    ----------
    scenario : coulomb_tether.scenario.Scenario

    Returns
    -------
    Profile
    """
    ref = scenario.reference
    kind = ref.get("kind", "constant")
    L0 = float(ref.L0)
    if kind == "constant":
        return Profile("constant", L0, L0)
    sigma = tuple(ref.get("sigma", (0.0, 0.0))) if kind == "smooth" else (0.0, 0.0)
    return Profile(kind, L0, float(ref.L1), float(ref.get("start", 0.0)),
                   float(ref.duration), sigma)
