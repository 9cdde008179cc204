"""The uncontrolled out-of-plane angle during a reconfiguration (chapter 7).

A tether aligned with the orbit radial cannot steer its out-of-plane angle theta with
charge, and an along-track tether without its orbit-normal thruster (``K2 = 0``) cannot
steer phi. Along a moving reference ``L(t)`` both obey

    x'' + 2 (L'/L) x' + w^2 x = 0                                     (Eq. 7.1)

with ``w = 2 Omega`` for the radial theta and ``w = Omega`` for the along-track phi (the
decoupled block of the configuration's own linear model, :func:`oscillator`).

Why a closed form exists: with ``u = L x``,

    u'' = L x'' + 2 L' x' + L'' x = L (x'' + 2 (L'/L) x') + L'' x,

so the equation above is ``u'' + (w^2 - L''/L) u = 0``. For a constant rate (``L'' = 0``,
Eq. 7.2) ``u`` is a harmonic oscillator at ``w``: ``x = (u0 cos w t + (u0'/w) sin w t) / L``
with ``u0 = L0 x0`` and ``u0' = L' x0 + L0 x0'``. That is the Bessel solution of
Eq. 7.23 (``J_(+-1/2)`` are a sine and a cosine over ``sqrt(z)``), with its constants
``A, B`` (Eq. 7.32-7.33), the single cosine of Eq. 7.36 and the envelope
``sqrt(A^2 + B^2) / L(t)`` (Eq. 7.37-7.38). Contraction (``L`` falling) grows the
envelope as ``1/L``; expansion shrinks it (the angular momentum ``L^2 x'`` argument of
Sec. 7.4).

For any other profile the ``L''/L`` term acts only where the rate changes: at a ramp's
corners (where ``x`` and ``x'`` are continuous but ``u' = L' x + L x'`` jumps) and
inside the tanh transitions of a smooth profile. :func:`transition` maps ``(x, x')``
across a whole manoeuvre (closed form on each constant-rate piece, a numerical
integration through tanh transitions), and :func:`bound` turns it into the
initial-angle bound of Eq. 7.41, in the dissertation's convention (the manoeuvre starts
at a peak, ``x' = 0``) and in the worst case over the phase at which it starts.

Units: SI (m, s, rad, rad/s) throughout.
"""

import math
from dataclasses import asdict, dataclass

import numpy as np

from .errors import ScenarioError


@dataclass(frozen=True)
class ConstantRate:
    """The closed-form solution of Eq. 7.1 along ``L(t) = L0 + rate (t - t0)``.

    Attributes
    ----------
    L0 : float, m
        Length at ``t0`` (Eq. 7.2).
    rate : float, m/s
        The constant rate ``L'_ref`` (nonzero; negative contracts).
    w : float, rad/s
        Frequency of the undamped oscillator (``2 Omega`` for the radial theta).
    x0 : float, rad
        Angle at ``t0`` (Eq. 7.24).
    xdot0 : float, rad/s
        Angle rate at ``t0`` (Eq. 7.25).
    t0 : float, s
        Start of the constant-rate piece.
    """

    L0: float
    rate: float
    w: float
    x0: float
    xdot0: float
    t0: float = 0.0

    @property
    def phase0(self):
        """``k z(t0) = w L0 / rate``, rad: the Bessel argument at ``t0`` (Eq. 7.23)."""
        return self.w * self.L0 / self.rate

    @property
    def A(self):
        """The constant ``A`` of Eq. 7.32 (``2 Omega`` generalised to ``w``), m rad."""
        c = (self.rate * self.x0 + self.L0 * self.xdot0) / self.w
        return c * math.cos(self.phase0) + self.L0 * self.x0 * math.sin(self.phase0)

    @property
    def B(self):
        """The constant ``B`` of Eq. 7.33, m rad."""
        c = (self.rate * self.x0 + self.L0 * self.xdot0) / self.w
        return -c * math.sin(self.phase0) + self.L0 * self.x0 * math.cos(self.phase0)

    @property
    def amplitude(self):
        """``sqrt(A^2 + B^2)`` (Eq. 7.36, 7.38), m rad: the constant amplitude of ``L x``.

        Computed from the initial values directly,
        ``sqrt((L0 x0)^2 + ((rate x0 + L0 x0') / w)^2)``, which is ``sqrt(A^2 + B^2)``
        without the rounding of the large phase ``w L0 / rate``.
        """
        return math.hypot(self.L0 * self.x0,
                          (self.rate * self.x0 + self.L0 * self.xdot0) / self.w)

    @property
    def phase(self):
        """The phase of the single cosine of Eq. 7.36, rad.

        ``x = sqrt(A^2 + B^2) cos(w L0 / rate + w (t - t0) - phase) / L``, with
        ``phase = atan2(A, B)``: the principal value ``tan^-1(A/B)`` that Eq. 7.36
        prints is right only for ``B > 0`` and flips the sign of ``x`` otherwise.
        """
        return math.atan2(self.A, self.B)

    def length(self, t):
        """``L(t) = L0 + rate (t - t0)`` (Eq. 7.2), m."""
        return self.L0 + self.rate * (np.asarray(t, dtype=float) - self.t0)

    def angle(self, t):
        """``x(t)`` of Eq. 7.23, rad.

        Evaluated as ``(u0 cos w s + (u0'/w) sin w s) / L`` with ``s = t - t0``: Eq. 7.23
        with the phase ``w L0 / rate`` of its sine and cosine taken out exactly (the
        angle-sum identities turn ``A sin(phi0 + w s) + B cos(phi0 + w s)`` into this),
        so slow rates, where that phase is huge, lose no digits.
        """
        s = np.asarray(t, dtype=float) - self.t0
        u0 = self.L0 * self.x0
        v0 = (self.rate * self.x0 + self.L0 * self.xdot0) / self.w
        return (u0 * np.cos(self.w * s) + v0 * np.sin(self.w * s)) / self.length(t)

    def angle_rate(self, t):
        """``x'(t)`` (Eq. 7.28), rad/s."""
        s = np.asarray(t, dtype=float) - self.t0
        u0 = self.L0 * self.x0
        v0 = (self.rate * self.x0 + self.L0 * self.xdot0) / self.w
        L = self.length(t)
        u = u0 * np.cos(self.w * s) + v0 * np.sin(self.w * s)
        udot = self.w * (v0 * np.cos(self.w * s) - u0 * np.sin(self.w * s))
        return udot / L - self.rate * u / (L * L)

    def envelope(self, t):
        """The amplitude ``sqrt(A^2 + B^2) / L(t)`` of Eq. 7.37-7.38, rad."""
        return self.amplitude / self.length(t)


def harmonic(w, s):
    """The map of ``(x, x')`` over a time ``s`` (s) at constant length, 2 x 2."""
    c, sn = math.cos(w * s), math.sin(w * s)
    return np.array([[c, sn / w], [-w * sn, c]])


def _ramp_piece(L0, rate, w, s):
    """The map of ``(x, x')`` over ``s`` seconds of a constant-rate piece, 2 x 2."""
    cols = [ConstantRate(L0, rate, w, *e) for e in ((1.0, 0.0), (0.0, 1.0))]
    return np.array([[c.angle(s) for c in cols], [c.angle_rate(s) for c in cols]])


def _integrated_piece(profile, w, t_a, t_b):
    """The map of ``(x, x')`` from ``t_a`` to ``t_b`` by numerical integration, 2 x 2.

    DOP853 at ``rtol = 1e-12`` on the fundamental matrix of
    ``x'' = -2 (L'/L) x' - w^2 x``; inside a tanh transition the step is held below
    its ``sigma``.
    """
    from scipy.integrate import solve_ivp

    def rhs(t, y):
        L, Ld, _ = profile.evaluate(t)
        c = 2.0 * float(Ld) / float(L)
        x, v = y.reshape(2, 2)
        return np.concatenate([v, -c * v - w * w * x])

    sig = [s for s in getattr(profile, "sigma", ()) if s > 0]
    max_step = min(sig) if (profile.kind == "smooth" and sig) else np.inf
    inside = profile.kind == "smooth" and _in_transition(profile, 0.5 * (t_a + t_b))
    sol = solve_ivp(rhs, (t_a, t_b), np.eye(2).reshape(-1), method="DOP853",
                    rtol=1e-12, atol=1e-14,
                    max_step=max_step if inside else np.inf)
    if not sol.success:  # pragma: no cover - DOP853 on a smooth 4-state linear system
        raise RuntimeError(f"out-of-plane transition integration failed: {sol.message}")
    return sol.y[:, -1].reshape(2, 2)


def _in_transition(profile, t):
    edges = profile.breaks()
    return any(a <= t <= b for a, b in zip(edges[::2], edges[1::2]))


def transition(profile, w, *, t_from=None, t_to=None):
    """The map of ``(x, x')`` across (part of) a reference profile, 2 x 2.

    Parameters
    ----------
    profile : coulomb_tether.profiles.Profile
    w : float, rad/s
        Frequency of the angle at constant length.
    t_from, t_to : float, s
        Interval; default the manoeuvre, ``[start, start + duration]``.

    Returns
    -------
    numpy.ndarray (2, 2)
        ``(x, x')(t_to) = M (x, x')(t_from)``. ``x`` and ``x'`` are continuous at a
        ramp's corners (the rate jump makes ``x''`` jump, not ``x'``).
    """
    t_from = profile.start if t_from is None else float(t_from)
    t_to = profile.start + profile.duration if t_to is None else float(t_to)
    cuts = sorted({t_from, t_to, *[b for b in profile.breaks() if t_from < b < t_to]})
    M = np.eye(2)
    for a, b in zip(cuts[:-1], cuts[1:]):
        L, Ld, _ = profile.evaluate(0.5 * (a + b))
        if profile.kind == "smooth":
            piece = _integrated_piece(profile, w, a, b)
        elif float(Ld) == 0.0:
            piece = harmonic(w, b - a)
        else:
            piece = _ramp_piece(float(profile.evaluate(a)[0]), float(Ld), w, b - a)
        M = piece @ M
    return M


def oscillator(config, g, omega):
    """``(name, w, c)`` of a configuration's decoupled out-of-plane angle.

    Read from the decoupled block of the configuration's own linear model, which along a
    moving reference is ``[[0, 1], [-w^2, -(2 L'/L + c)]]`` (tau = Omega t), with a
    thrust damping ``c`` where a thruster steers the angle (along-track ``K2~``).

    Parameters
    ----------
    config : configuration module
    g : dict
        Tilde gains.
    omega : float, rad/s

    Returns
    -------
    (str, float, float)
        The angle's name, ``w`` (rad/s) and the thrust damping ``c`` (1/s).

    Raises
    ------
    ScenarioError
        ``configuration``: the decoupled mode is not an angle (orbit-normal: dL).
    """
    (name, idx), = config.decoupled.items()
    if name not in config.angles:
        raise ScenarioError("configuration", f"the {config.name} tether has no "
                            f"uncontrolled out-of-plane angle (its decoupled mode, {name}, "
                            "is steered by charge)", config.name)
    still = config.linear_model(1.0, g, 0.0).block(idx)
    moving = config.linear_model(1.0, g, 0.5).block(idx)
    w2, c = -still[1, 0], -still[1, 1]
    expected = np.array([[0.0, 1.0], [-w2, -(2 * 0.5 + c)]])
    if not (w2 > 0 and np.allclose(moving, expected, rtol=0, atol=1e-12)
            and np.allclose(still[0], [0.0, 1.0], rtol=0, atol=0)):
        raise ScenarioError("configuration", "its decoupled block is not of the form "
                            "x'' + (2 L'/L + c) x' + w^2 x = 0", config.name)
    return name, omega * math.sqrt(w2), omega * c + 0.0   # + 0.0: no -0.0


@dataclass(frozen=True)
class Bound:
    """The initial-angle bound of a reconfiguration (Eq. 7.39-7.41 and beyond).

    Attributes
    ----------
    angle : str
        ``"theta"`` (radial) or ``"phi"`` (along-track).
    w : float, rad/s
        Its frequency.
    t_start, t_end : float, s
        The manoeuvre.
    final_amplitude : float, rad
        The permitted amplitude after the manoeuvre.
    amplitude_ratio : float
        Final envelope over the initial angle for a manoeuvre that starts at a peak
        (``x' = 0`` at ``t_start``; Eq. 7.39). The final envelope is
        ``sqrt(u^2 + (u'/w)^2) / L`` with ``u = L x`` just before ``t_end``: for a ramp
        the envelope of Eq. 7.37 at ``t_max``, for a smooth profile (``L' = 0`` at
        its ends) the amplitude after the manoeuvre.
    theta0_max : float, rad
        ``final_amplitude / amplitude_ratio`` (Eq. 7.41).
    worst_case_ratio : float
        The largest ratio of the amplitude ``sqrt(x^2 + (x'/w)^2)`` after the manoeuvre
        to the one before, over every phase at which it may start, ramp corners
        included (the largest singular value of :func:`transition` in the scaled
        coordinates ``(x, x'/w)``).
    theta0_max_worst_case : float, rad
        ``final_amplitude / worst_case_ratio``: safe whatever the phase.
    closed_form : bool
        True for a ramp, where the ratio is Eq. 7.39 (the tests hold the map to it).
    """

    angle: str
    w: float
    t_start: float
    t_end: float
    final_amplitude: float
    amplitude_ratio: float
    theta0_max: float
    worst_case_ratio: float
    theta0_max_worst_case: float
    closed_form: bool

    def to_dict(self):
        """A JSON-ready dict (SI units, keys as the attributes)."""
        return asdict(self)


def _scaled(M, w):
    """``M`` in the coordinates ``(x, x'/w)``, where the amplitude is the norm."""
    S = np.diag([1.0, 1.0 / w])
    return S @ M @ np.linalg.inv(S)


def _envelope_ratio(profile, w, t_start, t_end):
    """Final envelope over the initial angle for ``x(t_start) = 1, x'(t_start) = 0``."""
    eps = 1e-9 * max(1.0, t_end - t_start)
    x, xd = transition(profile, w, t_from=t_start, t_to=t_end) @ [1.0, 0.0]
    _, Ld, _ = profile.evaluate(t_end - eps)   # the rate just before the end corner
    L1 = float(profile.evaluate(t_end)[0])
    u, ud = L1 * x, float(Ld) * x + L1 * xd
    return math.hypot(u, ud / w) / L1


def bound_for(profile, w, final_amplitude, *, angle="theta"):
    """The :class:`Bound` for a profile and an angle of frequency ``w``.

    Parameters
    ----------
    profile : coulomb_tether.profiles.Profile
        A ramp or a smooth profile that changes the length.
    w : float, rad/s
    final_amplitude : float, rad
        Permitted amplitude after the manoeuvre (> 0).
    angle : str
    """
    if not (isinstance(final_amplitude, (int, float)) and math.isfinite(final_amplitude)
            and final_amplitude > 0):
        raise ScenarioError("final_amplitude", "must be a finite angle > 0 rad",
                            final_amplitude)
    if profile.kind == "constant":
        raise ScenarioError("reference.kind", "the profile never changes the length: "
                            "there is no reconfiguration to bound", profile.kind)
    if profile.L1 == profile.L0:
        raise ScenarioError("reference.L1", "equals reference.L0: the profile never "
                            "changes the length, there is no reconfiguration to bound",
                            profile.L1)
    t_start, t_end = profile.start, profile.start + profile.duration
    # for a ramp this is Eq. 7.39, sqrt((L'/w)^2 + L0^2) / L1, through the exact map
    ratio = _envelope_ratio(profile, w, t_start, t_end)
    M = _scaled(transition(profile, w, t_from=t_start, t_to=t_end), w)
    worst = float(np.linalg.svd(M, compute_uv=False)[0])
    return Bound(angle=angle, w=float(w), t_start=t_start, t_end=t_end,
                 final_amplitude=float(final_amplitude), amplitude_ratio=float(ratio),
                 theta0_max=float(final_amplitude / ratio), worst_case_ratio=worst,
                 theta0_max_worst_case=float(final_amplitude / worst),
                 closed_form=profile.kind == "ramp")


def uncontrolled(scenario):
    """``(name, w)`` of a scenario's uncontrolled out-of-plane angle (w in rad/s).

    Raises
    ------
    ScenarioError
        One line naming ``configuration`` (freespace, orbit-normal) or the thrust gain
        that damps the angle (``control.K2``).
    """
    from .configurations import get_configuration

    if scenario.configuration == "freespace":
        raise ScenarioError("configuration", "freespace scenarios have no formation "
                            "model", "freespace")
    config = get_configuration(scenario.configuration)
    g = config.gains(scenario.to_dict()["control"])
    name, w, c = oscillator(config, g, scenario.orbit.omega)
    if c != 0.0:
        key = "control.K2" if g.get("K2") else "control"
        raise ScenarioError(key, f"the thrusters damp {name} (c = {c:.3g} 1/s): it is "
                            "controlled, and chapter 7 bounds the uncontrolled angle "
                            "(set it to 0 to bound the angle without them)",
                            g.get("K2", c))
    return name, w


def bound(scenario, final_amplitude):
    """The initial out-of-plane angle bound of a scenario's reconfiguration (Eq. 7.41).

    Parameters
    ----------
    scenario : coulomb_tether.scenario.Scenario
        A loaded radial, or along-track without ``K2``, scenario with a ramp or smooth
        reference.
    final_amplitude : float, rad
        The permitted out-of-plane amplitude after the manoeuvre.

    Returns
    -------
    Bound

    Raises
    ------
    ScenarioError
        ``final_amplitude`` not > 0, ``reference.kind`` a constant profile (or
        ``reference.L1`` equal to ``L0``), ``configuration`` without an uncontrolled
        angle, ``control.K2`` damping the angle.
    """
    from .profiles import from_scenario

    name, w = uncontrolled(scenario)
    return bound_for(from_scenario(scenario), w, final_amplitude, angle=name)


def predicted_amplitude(scenario):
    """The linear out-of-plane amplitude after the scenario's manoeuvre, rad.

    Starts from the scenario's own ``initial`` angle and rate at ``t = 0`` and maps them
    through :func:`transition` to the end of the manoeuvre:
    ``sqrt(x^2 + (x'/w)^2)`` there.
    """
    from .profiles import from_scenario

    name, w = uncontrolled(scenario)
    profile = from_scenario(scenario)
    init = scenario.to_dict()["initial"]
    x0 = np.array([init.get(name, 0.0), init.get(f"{name}_rate", 0.0)])
    x1 = transition(profile, w, t_from=0.0, t_to=profile.start + profile.duration) @ x0
    return float(math.hypot(x1[0], x1[1] / w))
