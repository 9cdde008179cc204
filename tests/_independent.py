"""An independent model of the two-craft Coulomb tether, for checking ``simulate``.

Written again from the dissertation (chapters 4-9) and shares no code with the
package: nothing is imported from ``coulomb_tether``; a scenario is read only through
its resolved mapping (``Scenario.to_dict()``), whose SI values it takes as given.
What it re-derives on its own: the chief orbit, the tilde -> physical gains and their
design rules, the reference charge, the charge feedback law and the charge allocation,
the hybrid thrust laws with their body axes, the Debye factor, solar radiation
pressure, the initial conditions, the equations of motion and the observer; for a
reconfiguration (chapters 6-9) also the reference profiles (ramp, and the tanh
transitions of Eq. 8.1-8.6), the charge law about L_ref(t) with its feed-forward term
(Eq. 6.5, 8.11, 9.11) and the charge limit.

Formulation (deliberately unlike the engine, which integrates each craft's offset from
the chief in nondimensional units): SI units, seconds, in the rotating Hill frame of
the chief, with the state

    [rho_c, rho_c', r, r'] (m, m/s)

where ``rho_c = (m1 rho_1 + m2 rho_2) / M`` is the formation centre of mass and
``r = rho_1 - rho_2`` the relative position, both relative to the chief. Coulomb and
thrust forces are internal, so they drop out of the centre-of-mass equation and
``cm_offset = |rho_c|`` is integrated directly. The differential gravity of an offset
rho is

    dg(rho) = -Omega^2 [rho s + R (s - 1) o_r],   s = (1 + q)^(-3/2),
    q = (2 R x + |rho|^2) / R^2,

with ``s - 1 = expm1(-1.5 log1p(q))`` free of cancellation (mu/R^3 = Omega^2 for the
circular chief). Integrated with SciPy's DOP853 at a tight tolerance.

Channel definitions (those of the dataset, SI):

- L, dL = L - L_ref(t) (m); the configuration's two angles (rad) of r resolved in the Hill
  frame of the formation centre of mass (o_r along its position, o_h along its
  orbital angular momentum);
- Q (C^2): the commanded charge product of Eq. 4.18/4.20, 5.10, 5.23 and, about a
  moving reference, Eq. 6.5, 6.9, 8.11, 9.5, 9.11, 9.15:
  ``Q = [Q_ref(t) - mu_red L_ref^2 (C1 dL + C2 (L' - L'_ref)) / k_c] / f(L_ref)``,
  ``Q_ref(t) = Q_static(L_ref) [+ mu_red L_ref^2 L''_ref / k_c with feed-forward]``,
  with the Debye factor f at L_ref compensated (1 in vacuum), then clipped to
  ``|Q| <= q_max^2``; ``q1 = sqrt|Q|``, ``q2 = sign(Q) q1`` (C);
- cm_offset (m): the distance of the centre of mass from the chief;
- F1, F2, F3 (N): craft 1's thrust along its body axes b1, b2, b3 (craft 2 thrusts
  the opposite); the thrust laws act on r and r' in the chief's Hill frame, scaled by
  L_ref(t) (Eq. 9.6-9.7, 9.16-9.17);
- for a changing reference or a charge limit only (the regulation channel set stays
  that of chapters 4-5 otherwise): L_ref (m), L_ref_rate (m/s) and saturated (1 where
  the commanded charge was clipped, else 0).

The ramp's rate jumps at its corners and the tanh transitions are short, so the
integration is split at the corners and steps at most sigma inside a transition.
"""

import math

import numpy as np
from scipy.integrate import solve_ivp

#: Coulomb's constant of the dissertation (Sec. 4.2), N m^2/C^2
K_C = 8.99e9


# ---------------------------------------------------------------------------
# Kinematics of each configuration: tether direction u(a1, a2) and its inverse
# ---------------------------------------------------------------------------

def _direction(configuration, a1, a2):
    """Unit vector of r in Hill components for the configuration's angles (a1, a2).

    Radial, 3-2-1 (psi, theta), first row of Eq. 4.9: (c psi c th, s psi c th, -s th).
    Along-track, 3-1 (psi, phi) of Fig. 5.2, b2 along r: (-s psi c phi, c psi c phi, s phi).
    Orbit-normal, 2-1 (theta, phi) of Fig. 5.3, b3 along r: (s th c phi, -s phi, c th c phi).
    Works on complex arguments (complex-step differentiation of the initial state).
    """
    c1, s1, c2, s2 = np.cos(a1), np.sin(a1), np.cos(a2), np.sin(a2)
    if configuration == "radial":
        return np.array([c1 * c2, s1 * c2, -s2])
    if configuration == "along-track":
        return np.array([-s1 * c2, c1 * c2, s2])
    if configuration == "orbit-normal":
        return np.array([s1 * c2, -s2, c1 * c2])
    raise ValueError(f"configuration {configuration!r} is not covered")


def angles_of(configuration, x, y, z):
    """The configuration's angles (a1, a2) (rad) of the vector (x, y, z) (m, Hill axes).

    Inverts :func:`_direction` with arcsines for the second angle (the engine uses
    arctangents; both are exact away from +-90 deg).
    """
    L = np.sqrt(x * x + y * y + z * z)
    if configuration == "radial":
        return np.arctan2(y, x), -np.arcsin(z / L)
    if configuration == "along-track":
        return np.arctan2(-x, y), np.arcsin(z / L)
    if configuration == "orbit-normal":
        return np.arctan2(x, z), -np.arcsin(y / L)
    raise ValueError(f"configuration {configuration!r} is not covered")


# ---------------------------------------------------------------------------
# Reference length profiles (Sec. 6.4, 9.4; smooth transitions Eq. 8.1-8.6)
# ---------------------------------------------------------------------------

#: a tanh transition spans its centre +- 16 sigma (Sec. 8.2)
_SPAN = 16.0


def _softplus_tail(x):
    """``ln(1 + e^(-2|x|))`` (dimensionless): ln cosh x = |x| - ln 2 + this."""
    return np.log1p(np.exp(-2.0 * np.abs(x)))


def _ramp_up(t, tc, s):
    """``int_0^t (1 + tanh((u - tc)/s)) / 2 du`` (s), with tc >= 16 s.

    Substituting v = (u - tc)/s, (1 + tanh v)/2 - H(v) is odd in v, so the integral is
    ``max(t - tc, 0) + s/2 [ln(1 + e^(-2|t - tc|/s)) - ln(1 + e^(-2 tc/s))]``.
    """
    x = (t - tc) / s
    return np.maximum(t - tc, 0.0) + 0.5 * s * (_softplus_tail(x) - _softplus_tail(tc / s))


def _sech2(x):
    """``sech^2 x`` without overflow."""
    e = np.exp(-2.0 * np.abs(x))
    return 4.0 * e / (1.0 + e) ** 2


def profile(ref):
    """A reference profile ``t -> (L_ref, L'_ref, L''_ref)`` (m, m/s, m/s^2).

    Parameters
    ----------
    ref : dict
        The scenario's resolved [reference] table (SI).

    Ramp: rate ``K_L = (L1 - L0) / duration`` on the open interval (start, start +
    duration), 0 outside (the corners' impulse of L''_ref has no finite value: 0).
    Smooth: ``L'_ref = K_L [F(t; t_s, s_s) - F(t; t_e, s_e)]`` with F of Eq. 8.1, the
    centres ``t_s = start + 16 s_s`` and ``t_e = start + duration - 16 s_e``, and K_L
    such that L_ref(inf) = L1: by the odd symmetry of :func:`_ramp_up`,
    ``int_0^inf (F_s - F_e) dt = t_e - t_s - s_s/2 ln(1 + e^(-2 t_s/s_s))
    + s_e/2 ln(1 + e^(-2 t_e/s_e))``.
    """
    kind, L0 = ref["kind"], float(ref["L0"])
    if kind == "constant":
        return lambda t: (np.full_like(np.asarray(t, float), L0),) + (
            np.zeros_like(np.asarray(t, float)),) * 2
    L1, start, T = float(ref["L1"]), float(ref.get("start", 0.0)), float(ref["duration"])
    if kind == "ramp":
        K = (L1 - L0) / T

        def ramp(t):
            t = np.asarray(t, float)
            # the rate is on over [start, start + T): a ramp from t = 0 moves at once
            inside = (t >= start) & (t < start + T)
            return (L0 + K * np.clip(t - start, 0.0, T), np.where(inside, K, 0.0),
                    np.zeros_like(t))
        return ramp
    ss, se = (float(v) for v in ref["sigma"])
    ts, te = start + _SPAN * ss, start + T - _SPAN * se
    span = (te - ts - 0.5 * ss * float(_softplus_tail(ts / ss))
            + 0.5 * se * float(_softplus_tail(te / se)))
    K = (L1 - L0) / span

    def smooth(t):
        t = np.asarray(t, float)
        xs, xe = (t - ts) / ss, (t - te) / se
        return (L0 + K * (_ramp_up(t, ts, ss) - _ramp_up(t, te, se)),
                0.5 * K * (np.tanh(xs) - np.tanh(xe)),
                K * (_sech2(xs) / (2.0 * ss) - _sech2(xe) / (2.0 * se)))
    return smooth


def profile_breaks(ref):
    """Times (s) where the profile's rate jumps (ramp corners) and the windows
    ``(t_c - 16 sigma, t_c + 16 sigma, sigma)`` of its tanh transitions."""
    kind = ref["kind"]
    if kind == "constant":
        return [], []
    start, T = float(ref.get("start", 0.0)), float(ref["duration"])
    if kind == "ramp":
        return [start, start + T], []
    ss, se = (float(v) for v in ref["sigma"])
    ts, te = start + _SPAN * ss, start + T - _SPAN * se
    return [], [(ts - _SPAN * ss, ts + _SPAN * ss, ss), (te - _SPAN * se, te + _SPAN * se, se)]


# ---------------------------------------------------------------------------
# Parameters from a scenario
# ---------------------------------------------------------------------------

_ANGLES = {"radial": ("psi", "theta"), "along-track": ("psi", "phi"),
           "orbit-normal": ("theta", "phi")}
_THRUSTERS = {"radial": (), "along-track": ("F1", "F3"), "orbit-normal": ("F1", "F2")}


def _tilde_gains(configuration, control):
    """Nondimensional gains with the design rules written out (dimensionless)."""
    c = dict(control)
    if configuration == "radial":
        if "n" in c:                                   # Eq. 4.46-4.47
            c["C1"], c["C2"] = c["n"], c["alpha"] * math.sqrt(c["n"] - 9.0)
    elif configuration == "along-track":
        if "n1" in c:                                  # Eq. 5.18-5.19
            c["C1"], c["C2"] = c["n1"], c["alpha1"] * math.sqrt(c["n1"])
        if "n2" in c:                                  # Eq. 5.20
            c["K1"] = c["n2"]
    elif configuration == "orbit-normal":
        if "n" in c:                                   # Eq. 5.31-5.32
            c["K1"], c["K3"] = c["n"], c["alpha"] * math.sqrt(c["n"] - 1.0)
    return c


def parameters(scenario):
    """Everything the model needs, in SI units, from a scenario.

    Parameters
    ----------
    scenario : coulomb_tether.Scenario
        Read through ``to_dict()`` only.

    Returns
    -------
    dict
        ``m1, m2`` (kg), ``M`` (kg), ``mu_red`` (kg), ``W`` (rad/s), ``R`` (m),
        ``L0`` (m), ``q_static`` (C^2/m^3: the static charge product is
        ``q_static L_ref^3``), ``c1`` (1/s^2), ``c2`` (1/s) the charge feedback gains,
        the thrust gains in physical units (``K1``, ``K2``, ``K3``), ``inv_ld``
        (1/m), ``yukawa`` (bool), ``compensate`` (bool), ``feedforward`` (bool),
        ``Q_max`` (C^2, inf without a limit), ``ref`` the profile (:func:`profile`),
        ``breaks`` and ``windows`` (:func:`profile_breaks`), ``tracking`` (bool: the
        reference and limit channels are observed), ``srp1``, ``srp2`` (m/s^2,
        inertial), ``contact`` (m, r1 + r2), ``times`` (s), and the initial deviations.
    """
    d = scenario.to_dict()
    conf = d["configuration"]
    if conf not in _ANGLES:
        raise ValueError(f"configuration {conf!r} is not covered")
    control = d["control"]
    if control.get("reference_charge", "linearized") != "linearized":
        raise ValueError("only the linearised reference charge is covered")
    m1, m2 = (float(m) for m in d["craft"]["mass"])
    M = m1 + m2
    mu_red = m1 * m2 / M
    W = float(d["orbit"]["omega"])
    mu = float(d["orbit"]["mu"])
    L0 = float(d["reference"]["L0"])
    g = _tilde_gains(conf, control)

    # Debye factor of the force (Eq. 4.2, or the Yukawa gradient), compensated at L_ref
    plasma = d.get("plasma", {})
    ld = float(plasma.get("debye_length", math.inf))
    yukawa = plasma.get("screening", "dissertation") == "yukawa"
    inv_ld = 0.0 if math.isinf(ld) else 1.0 / ld

    # Eq. 4.7 (radial), 5.1 (along-track), 5.6 (orbit-normal), at L_ref (Eq. 6.5, 9.11):
    # the gravity-gradient stiffness (3, 0, -1) Omega^2 L balanced by k_c Q / (mu L^2)
    unit = W**2 * mu_red / K_C
    q_static = {"radial": -3.0 * unit, "along-track": 0.0, "orbit-normal": unit}[conf]
    q_max = control.get("q_max")
    ref = d["reference"]

    if conf == "along-track":          # K1 = K1~ W^2 (Eq. 5.14), K2 = K2~ W (Eq. 5.21)
        K = (g["K1"] * W**2, g["K2"] * W, 0.0)
    elif conf == "orbit-normal":       # K1, K2 ~ W^2 (Eq. 5.25-5.26), K3 ~ W
        K = (g["K1"] * W**2, g["K2"] * W**2, g["K3"] * W)
    else:
        K = (0.0, 0.0, 0.0)

    srp = d.get("srp", {})
    zero = np.zeros(3)
    a1 = a2 = zero
    if srp.get("enabled", False):
        # Eq. 5.34 directed away from the Sun, Sun fixed in inertial axes (x: the chief
        # at t = 0, z: orbit normal) at elevation e and azimuth az, distance in AU
        e, az = srp["sun_elevation"], srp.get("sun_azimuth", 0.0)
        sun = np.array([math.cos(e) * math.cos(az), math.cos(e) * math.sin(az),
                        math.sin(e)])
        p = srp["cr"] * srp["flux"] / (srp["light_speed"] * srp["distance"] ** 2)
        a1 = -p * srp["areas"][0] / m1 * sun
        a2 = -p * srp["areas"][1] / m2 * sun

    sim = d["simulation"]
    breaks, windows = profile_breaks(ref)
    return {"configuration": conf, "m1": m1, "m2": m2, "M": M, "mu_red": mu_red, "W": W,
            "R": (mu / W**2) ** (1.0 / 3.0), "L0": L0, "q_static": q_static,
            # Eq. 4.18 / 5.10 / 5.23 with C1 = C1~ W^2, C2 = C2~ W
            "c1": g["C1"] * W**2, "c2": g["C2"] * W,
            "K1": K[0], "K2": K[1], "K3": K[2],
            "inv_ld": inv_ld, "yukawa": yukawa,
            "compensate": bool(plasma.get("compensate", True)),
            "feedforward": bool(ref.get("feedforward", False)),
            "Q_max": math.inf if q_max is None else float(q_max) ** 2,
            "ref": profile(ref), "breaks": breaks, "windows": windows,
            "tracking": ref["kind"] != "constant" or q_max is not None,
            "contact": float(sum(d["craft"]["radius"])), "srp1": a1, "srp2": a2,
            "times": np.linspace(0.0, float(sim["duration"]), int(sim["samples"])),
            "initial": d["initial"], "angles": _ANGLES[conf],
            "thrusters": _THRUSTERS[conf]}


def initial_state(par):
    """Initial state [rho_c, rho_c', r, r'] (m, m/s): centre of mass at the chief, at
    rest in its Hill frame; r from the [initial] deviations and their rates.

    r' (Hill-frame rate) is the complex-step derivative of r(t) = L(t) u(a1(t), a2(t))
    along the given rates, exact to rounding.
    """
    ini, (n1, n2) = par["initial"], par["angles"]
    h = 1e-30
    L = par["L0"] + ini["dL"] + 1j * h * ini["dL_rate"]
    a1 = ini[n1] + 1j * h * ini[f"{n1}_rate"]
    a2 = ini[n2] + 1j * h * ini[f"{n2}_rate"]
    r = L * _direction(par["configuration"], a1, a2)
    return np.concatenate([np.zeros(6), r.real, r.imag / h])


# ---------------------------------------------------------------------------
# Forces
# ---------------------------------------------------------------------------

def differential_gravity(rho, par):
    """Two-body gravity at chief + rho minus the chief's own (m/s^2, Hill axes).

    ``rho`` is (3,) or (3, n) in metres.
    """
    R, W2 = par["R"], par["W"] ** 2
    x = rho[0]
    q = (2.0 * R * x + np.sum(rho * rho, axis=0)) / (R * R)
    sm1 = np.expm1(-1.5 * np.log1p(q))              # (1 + q)^(-3/2) - 1
    out = -W2 * (1.0 + sm1) * rho
    out[0] = out[0] - W2 * R * sm1
    return out


def debye(L, par):
    """Screening factor of the Coulomb force at separation L (m)."""
    x = L * par["inv_ld"]
    return np.exp(-x) * ((1.0 + x) if par["yukawa"] else 1.0)


def unclipped_charge(t, L, L_rate, par):
    """The charge product (C^2) the law asks for at time t (s), separation L (m) and
    rate L' (m/s), before the charge limit."""
    Lr, Lr_rate, Lr_acc = par["ref"](t)
    Q = par["q_static"] * Lr**3
    if par["feedforward"]:                          # Eq. 8.11
        Q = Q + par["mu_red"] * Lr**2 * Lr_acc / K_C
    Q = Q - par["mu_red"] * Lr**2 / K_C * (par["c1"] * (L - Lr)
                                            + par["c2"] * (L_rate - Lr_rate))
    if par["compensate"]:
        Q = Q / debye(Lr, par)
    return Q


def charge_product(t, L, L_rate, par):
    """Commanded charge product Q (C^2), clipped to the limit ``|Q| <= q_max^2``."""
    return np.clip(unclipped_charge(t, L, L_rate, par), -par["Q_max"], par["Q_max"])


def thrust(t, r, v, par):
    """Craft 1's thrust (N) along its body axes and in Hill axes at time t (s), from the
    chief-frame relative position r (m) and its Hill-frame rate v (m/s); each (3,) or
    (3, n).

    Returns
    -------
    components : dict
        Signed components along b1, b2, b3 (N) of the configuration's thrusters.
    force : numpy.ndarray
        The same force in Hill components (N); craft 2 thrusts the opposite.

    Along-track (Eq. 5.14, 5.21, Fig. 5.5): craft 1 thrusts +F1 b1 and -F3 b3 with
    F1 = mu_red L_ref K1 psi, F3 = mu_red L_ref K2 phi_dot. Orbit-normal (Eq. 5.25-5.26):
    craft 1 thrusts -F1 b1 + F2 b2 with F1 = mu_red L_ref K2 theta,
    F2 = mu_red L_ref (K1 phi + K3 phi_dot), L_ref at t (Eq. 9.6-9.7, 9.16-9.17); the signs make the linearised angle equations
    those of Eq. 5.15a, 5.22 and 5.27 (derived: theta'' + 2 phi' - 4 theta = a_x / L,
    phi'' - 2 theta' - phi = -a_y / L about the orbit-normal equilibrium).
    The body axes are built geometrically from r rather than from the angles.
    """
    conf, s = par["configuration"], par["mu_red"] * par["ref"](t)[0]
    x, y, z = r
    L = np.sqrt(x * x + y * y + z * z)
    L_rate = (x * v[0] + y * v[1] + z * v[2]) / L
    e = r / L
    if conf == "along-track":
        rho = np.hypot(x, y)
        psi = np.arctan2(-x, y)
        phi_rate = (v[2] * L - z * L_rate) / (L * rho)      # d/dt asin(z / L)
        b1 = np.array([y, -x, np.zeros_like(x)]) / rho      # in-plane, normal to r
        b3 = np.cross(b1, e, axis=0)
        comps = {"F1": s * par["K1"] * psi, "F3": -s * par["K2"] * phi_rate}
        force = comps["F1"] * b1 + comps["F3"] * b3
    elif conf == "orbit-normal":
        rho = np.hypot(x, z)
        theta = np.arctan2(x, z)
        phi = -np.arcsin(y / L)
        phi_rate = -(v[1] * L - y * L_rate) / (L * rho)     # d/dt (-asin(y / L))
        b1 = np.array([z, np.zeros_like(x), -x]) / rho      # normal to r and o_theta
        b2 = np.cross(e, b1, axis=0)
        comps = {"F1": -s * par["K2"] * theta,
                 "F2": s * (par["K1"] * phi + par["K3"] * phi_rate)}
        force = comps["F1"] * b1 + comps["F2"] * b2
    else:
        comps, force = {}, np.zeros_like(r)
    return comps, force


def _rotating(p, v, W):
    """Coriolis and centrifugal acceleration of an offset p with Hill rate v."""
    return np.array([2.0 * W * v[1] + W * W * p[0], -2.0 * W * v[0] + W * W * p[1],
                     np.zeros_like(p[2])])


def srp_hill(t, par):
    """SRP accelerations of craft 1 and 2 (m/s^2) in the chief's Hill axes at time t."""
    c, s = math.cos(par["W"] * t), math.sin(par["W"] * t)
    out = []
    for a in (par["srp1"], par["srp2"]):
        out.append(np.array([c * a[0] + s * a[1], -s * a[0] + c * a[1], a[2]]))
    return out


def rhs(t, y, par):
    """Time derivative of [rho_c, rho_c', r, r'] (SI)."""
    W, m1, m2, M = par["W"], par["m1"], par["m2"], par["M"]
    pc, vc, r, v = y[0:3], y[3:6], y[6:9], y[9:12]
    g1 = differential_gravity(pc + m2 / M * r, par)
    g2 = differential_gravity(pc - m1 / M * r, par)
    L = math.sqrt(r @ r)
    Q = charge_product(t, L, (r @ v) / L, par)
    coulomb = K_C * Q * debye(L, par) / (par["mu_red"] * L**3) * r
    _, F = thrust(t, r, v, par)
    s1, s2 = srp_hill(t, par)
    acc_c = _rotating(pc, vc, W) + (m1 * g1 + m2 * g2) / M + (m1 * s1 + m2 * s2) / M
    acc_r = _rotating(r, v, W) + g1 - g2 + coulomb + F / par["mu_red"] + s1 - s2
    return np.concatenate([vc, acc_c, v, acc_r])


class Contact(Exception):
    """The separation fell to r1 + r2 at ``time`` (s)."""

    def __init__(self, time):
        self.time = time
        super().__init__(f"contact at t = {time:.9g} s")


def _separation(t, y, par):
    return math.sqrt(y[6:9] @ y[6:9]) - par["contact"]


_separation.terminal = True
_separation.direction = -1


def integrate(par, *, rtol=1e-13, atol=1e-14, atol_cm=1e-17):
    """States (12, samples) at ``par["times"]``.

    ``atol`` (m) applies to r, ``atol_cm`` (m) to the centre of mass, whose offset from
    the chief is only ~1e-4 m without SRP; rates get the same tolerances times Omega.
    The run is split at the profile's corners and at the edges of its transitions,
    stepping at most sigma inside a transition. Raises :class:`Contact` when the
    separation falls to r1 + r2.
    """
    W = par["W"]
    t = par["times"]
    tol = np.repeat([atol_cm, atol_cm * W, atol, atol * W], 3)
    edges = set(par["breaks"]) | {e for w in par["windows"] for e in w[:2]}
    edges = sorted({t[0], t[-1]} | {e for e in edges if t[0] < e < t[-1]})
    out = np.empty((12, t.size))
    y0 = initial_state(par)
    for a, b in zip(edges[:-1], edges[1:]):
        pick = (t >= a) & ((t < b) if b < t[-1] else (t <= b))
        steps = [w[2] for w in par["windows"] if w[0] <= a and b <= w[1]]
        n = int(pick.sum())
        sol = solve_ivp(rhs, (a, b), y0, method="DOP853",
                        t_eval=np.append(t[pick], b) if n == 0 or t[pick][-1] < b
                        else t[pick], rtol=rtol, atol=tol, args=(par,),
                        events=_separation, max_step=min(steps) if steps else np.inf)
        if sol.status == 1:
            raise Contact(float(sol.t_events[0][0]))
        if not sol.success:
            raise RuntimeError(sol.message)
        out[:, pick] = sol.y[:, :n]
        y0 = sol.y[:, -1]
    return out


def observe(par, Y):
    """The dataset's channels (SI) from states ``Y`` (12, samples); with
    ``par["tracking"]`` also ``Q_unclipped`` (C^2), the charge product the law asked
    for before the limit (no dataset channel: what ``saturated`` is judged by)."""
    W = par["W"]
    pc, vc, r, v = Y[0:3], Y[3:6], Y[6:9], Y[9:12]
    # Hill frame of the centre of mass: position and inertial velocity (rotating axes)
    P = pc + np.array([par["R"], 0.0, 0.0])[:, None]
    U = vc + np.array([-W * P[1], W * P[0], np.zeros_like(P[0])])
    o_r = P / np.linalg.norm(P, axis=0)
    h = np.cross(P, U, axis=0)
    o_h = h / np.linalg.norm(h, axis=0)
    o_t = np.cross(o_h, o_r, axis=0)
    xr, yr, zr = (np.sum(r * o, axis=0) for o in (o_r, o_t, o_h))
    L = np.linalg.norm(r, axis=0)
    L_rate = np.sum(r * v, axis=0) / L
    a1, a2 = angles_of(par["configuration"], xr, yr, zr)
    t = par["times"]
    Q_asked = unclipped_charge(t, L, L_rate, par)
    Q = charge_product(t, L, L_rate, par)
    q1 = np.sqrt(np.abs(Q))
    L_ref, L_ref_rate, _ = par["ref"](t)
    out = {"L": L, "dL": L - L_ref, par["angles"][0]: a1, par["angles"][1]: a2, "Q": Q,
           "q1": q1, "q2": np.sign(Q) * q1, "cm_offset": np.linalg.norm(pc, axis=0)}
    comps, _ = thrust(t, r, v, par)
    out.update(comps)
    if par["tracking"]:
        out.update(L_ref=L_ref, L_ref_rate=L_ref_rate,
                   saturated=(np.abs(Q_asked) > par["Q_max"]).astype(float),
                   Q_unclipped=Q_asked)
    return out


def solve(scenario, *, rtol=1e-13, atol=1e-14, atol_cm=1e-17):
    """Integrate and observe ``scenario``: (times (s), channels dict, SI)."""
    par = parameters(scenario)
    Y = integrate(par, rtol=rtol, atol=atol, atol_cm=atol_cm)
    return par["times"], observe(par, Y)
