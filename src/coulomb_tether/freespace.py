"""Chapter 3: free-space bang-bang Coulomb reconfiguration of two craft.

SI units throughout: lengths in m, times in s, masses in kg, voltages in V, charges in
C, forces in N. Every function takes and returns plain floats or NumPy arrays.

Model (Section 3.2). Two spheres of masses ``m1, m2`` and radii ``r1, r2`` move on a line
through their centre of mass. With ``d = x1 - x2`` (Eq. 3.1) and the centre-of-mass
condition (Eq. 3.2, 3.3) the equation of motion of craft 1 (Eq. 3.8) is equivalent to
the relative equation

    d'' = F(d) / mu,     mu = m1 m2 / (m1 + m2),
    F(d) = (r1 r2 / k_c) V1 V2 exp(-d / lambda_d) / d^2          (Eq. 3.6)

with gravity neglected as in Eq. 3.8. Both craft carry the same voltage magnitude ``V``:
``V1 V2 = +V^2`` (repulsion) for ``0 < t <= t0`` and ``-V^2`` (attraction) afterwards,
the bang-bang law of Eq. 3.9. The problem is to find ``(V, t0)`` such that the craft,
starting at rest at ``d0``, come to rest at ``d1`` at ``t = t_max``.

Two solvers:

``"semi-analytic"``
    Each constant-voltage phase conserves ``v^2 / 2 -+ A P(d)`` with
    ``A = r1 r2 V^2 / (k_c mu)`` and ``P(d) = int_d^inf exp(-s/lambda_d) / s^2 ds``.
    Starting and ending at rest fixes the switch separation ``d_s`` independently of
    ``V``: ``P(d0) - P(d_s) = P(d_s) - P(d1)``. The phase durations are then
    quadratures scaling as ``1 / sqrt(A)``, so ``A`` (hence ``V``) follows from
    ``t1 + t2 = t_max`` in closed form and ``t0 = t1``. The quadratures use Gauss-Legendre
    rules after substitutions that remove the turning-point singularities and the
    cancellation in ``P(a) - P(b)``; the kernel is compiled with numba and vectorised
    over maps.
``"shooting"``
    The dissertation's method (Section 3.3): Newton iteration on ``(V, t0)`` with the
    final separation and velocity as residuals, integrating Eq. 3.8 and its
    sensitivity equations with ``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-12),
    started from Eqs. 3.10-3.11 and continued by homotopy in the final separation
    (Fig. 3.4) when Newton fails.

Notes on the dissertation
-------------------------
Eq. 3.11 (the initial guess) is dimensionally inconsistent as printed: it multiplies by
``t_max^2`` and omits the mass. Constant force over two halves of ``t_max`` gives
``V1 V2 = 4 m1 (x1_bar - x1) k_c d_bar^2 / (r1 r2 t_max^2 exp(-d_bar/lambda_d))``,
which :func:`initial_guess` implements (``m1 (x1_bar - x1) = mu (d_bar - d)``).

The Debye factor follows Eq. 3.6, ``exp(-d/lambda_d) / d^2``. The gradient of the
screened (Yukawa) potential carries an extra ``(1 + d/lambda_d)``; pass
``screening="yukawa"`` for that form.
"""

import math
from dataclasses import asdict, dataclass

import numpy as np
from numba import njit

from .constants import K_C

__all__ = [
    "FreeSpaceProblem",
    "BangBangSolution",
    "problem_from_dict",
    "initial_guess",
    "solve_bangbang",
    "voltage_map",
    "replay",
    "SCREENING",
]

#: Screening models: the Debye factor of Eq. 3.6, or the gradient of a Yukawa potential.
SCREENING = ("debye-factor", "yukawa")

# Status codes of the semi-analytic kernel (and the map's ``status`` variable).
_OK = 0
_BAD_INPUT = 1
_NO_MOTION = 2
_CONTRACTION = 3
_OVERLAP = 4
_NO_ROOT = 5
_OVERFLOW = 6
_SHOOT_FAIL = 7

_STATUS_MESSAGES = {
    _OK: "converged",
    _BAD_INPUT: "inputs must be finite and positive (d0, d1, duration, masses, radii, "
    "debye_length > 0)",
    _NO_MOTION: "d1 == d0: no manoeuvre (the voltage is zero)",
    _CONTRACTION: "d1 < d0: no solution with Eq. 3.9, whose first phase is repulsive "
    "(V1 V2 = +V^2) and can only separate the craft; a contraction needs the reversed "
    "sign order (its solution is the time reverse of the expansion d1 -> d0)",
    _OVERLAP: "the spheres overlap: d0 must exceed r1 + r2",
    _NO_ROOT: "switch separation root not found",
    _OVERFLOW: "voltage overflows: the Debye factor exp(-d/lambda_d) underflows for "
    "these separations",
    _SHOOT_FAIL: "shooting did not converge",
}


# ---------------------------------------------------------------------------
# Problem and solution records
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class FreeSpaceProblem:
    """A free-space bang-bang reconfiguration (Section 3.2-3.3, Table 3.1).

    Attributes
    ----------
    d0 : float, m
        Initial centre-to-centre separation (craft at rest).
    d1 : float, m
        Final separation (craft at rest).
    duration : float, s
        Manoeuvre time ``t_max`` of Eq. 3.9.
    m1, m2 : float, kg
        Craft masses.
    r1, r2 : float, m
        Craft radii (the voltage-to-charge factor ``q = r V / k_c``).
    debye_length : float, m
        Debye length ``lambda_d``; ``math.inf`` for vacuum.
    screening : str
        ``"debye-factor"`` (Eq. 3.6) or ``"yukawa"``.
    """

    d0: float
    d1: float
    duration: float
    m1: float = 50.0
    m2: float = 50.0
    r1: float = 0.5
    r2: float = 0.5
    debye_length: float = 100.0
    screening: str = "debye-factor"

    @property
    def reduced_mass(self):
        """float, kg: ``m1 m2 / (m1 + m2)``."""
        return self.m1 * self.m2 / (self.m1 + self.m2)

    def solve(self, method="semi-analytic"):
        """Solve this problem; see :func:`solve_bangbang`."""
        return solve_bangbang(
            self.d0, self.d1, self.duration, m1=self.m1, m2=self.m2, r1=self.r1,
            r2=self.r2, debye_length=self.debye_length, screening=self.screening,
            method=method,
        )

    def to_dict(self):
        """Plain dict of the fields (SI units)."""
        return asdict(self)


@dataclass(frozen=True)
class BangBangSolution:
    """Voltage and switch time of a bang-bang reconfiguration (Eq. 3.9).

    Attributes
    ----------
    voltage : float, V
        Voltage magnitude ``V`` on each craft (NaN when not converged).
    switch_time : float, s
        Switch time ``t0`` (NaN when not converged).
    converged : bool
        Whether a solution was found.
    message : str
        ``"converged"`` or why no solution was found.
    switch_separation : float, m
        Separation at the switch, where the speed peaks.
    charge1, charge2 : float, C
        Charge magnitudes ``q_i = r_i V / k_c``.
    peak_force : float, N
        Coulomb force magnitude at the start (the largest of the repulsive phase).
    method : str
        ``"semi-analytic"`` or ``"shooting"``.
    iterations : int
        Newton iterations (shooting, including homotopy steps) or root iterations.
    """

    voltage: float
    switch_time: float
    converged: bool
    message: str
    switch_separation: float = math.nan
    charge1: float = math.nan
    charge2: float = math.nan
    peak_force: float = math.nan
    method: str = "semi-analytic"
    iterations: int = 0

    def to_dict(self):
        """JSON-ready dict; keys ``voltage`` (V), ``switch_time`` (s), ``converged``,
        ``message`` and the other attributes (SI units)."""
        out = asdict(self)
        for k, v in out.items():
            if isinstance(v, float) and not math.isfinite(v):
                out[k] = None
        return out


def problem_from_dict(data, *, d1=None, duration=None, debye_length=None):
    """Build a :class:`FreeSpaceProblem` from a scenario dict (TOML layout).

    Parameters
    ----------
    data : dict
        ``{"craft": {"mass": [m1, m2], "radius": [r1, r2]}, "freespace": {"d0": ...,
        "d1": ..., "duration": ..., "debye_length": ...}}`` in kg, m, s (the layout of
        ``scenarios/freespace-*.toml``). ``configuration``, when present, must be
        ``"freespace"``.
    d1 : float, m, optional
        Override of ``freespace.d1``.
    duration : float, s, optional
        Override of ``freespace.duration``.
    debye_length : float, m, optional
        Override of ``freespace.debye_length``.

    Returns
    -------
    FreeSpaceProblem
    """
    from .errors import ScenarioError

    cfg = data.get("configuration", "freespace")
    if cfg != "freespace":
        raise ScenarioError("configuration", "expected 'freespace'", cfg)
    craft = data.get("craft", {})
    fs = data.get("freespace", {})
    try:
        mass = [float(v) for v in craft["mass"]]
        radius = [float(v) for v in craft["radius"]]
    except KeyError as exc:
        raise ScenarioError(f"craft.{exc.args[0]}", "required key missing") from None
    for key, vals in (("craft.mass", mass), ("craft.radius", radius)):
        if len(vals) != 2:
            raise ScenarioError(key, "expected two values (craft 1, craft 2)", vals)
        for i, v in enumerate(vals):
            if not (math.isfinite(v) and v > 0):
                raise ScenarioError(f"{key}[{i}]", "must be finite and positive", v)
    vals = {}
    for key, override in (("d0", None), ("d1", d1), ("duration", duration),
                          ("debye_length", debye_length)):
        v = override if override is not None else fs.get(key)
        if v is None:
            raise ScenarioError(f"freespace.{key}", "required key missing")
        v = float(v)
        if not (v > 0 and (math.isfinite(v) or key == "debye_length")):
            raise ScenarioError(f"freespace.{key}", "must be finite and positive", v)
        vals[key] = v
    return FreeSpaceProblem(
        d0=vals["d0"], d1=vals["d1"], duration=vals["duration"], m1=mass[0],
        m2=mass[1], r1=radius[0], r2=radius[1], debye_length=vals["debye_length"],
        screening=fs.get("screening", "debye-factor"),
    )


def _coef_to_voltage(a_coef, mu, r1, r2):
    """``V`` from ``A = r1 r2 V^2 / (k_c mu)`` (Eq. 3.6 divided by ``mu``)."""
    return np.sqrt(a_coef * K_C * mu / (r1 * r2))


def _voltage_to_coef(voltage, mu, r1, r2):
    return r1 * r2 * voltage**2 / (K_C * mu)


def initial_guess(d0, d1, duration, *, m1, m2, r1, r2, debye_length):
    """Initial guess of Eqs. 3.10-3.11 (with Eq. 3.11 corrected dimensionally).

    Parameters
    ----------
    d0 : float, m
        Initial separation.
    d1 : float, m
        Final separation.
    duration : float, s
        Manoeuvre time ``t_max``.
    m1, m2 : float, kg
        Masses.
    r1, r2 : float, m
        Radii.
    debye_length : float, m
        Debye length.

    Returns
    -------
    (float, V; float, s)
        ``(V, t0)`` with ``t0 = t_max / 2`` (Eq. 3.10) and ``V^2 = V1 V2`` from constant
        force at the final separation: ``V1 V2 = 4 m1 (x1_bar - x1) k_c d_bar^2 /
        (r1 r2 t_max^2 exp(-d_bar/lambda_d))``. As printed, Eq. 3.11 has ``t_max^2`` in
        the numerator and no mass, which is not a voltage squared.
    """
    dx1 = (d1 - d0) * m2 / (m1 + m2)  # Eq. 3.3
    v1v2 = 4.0 * m1 * dx1 * K_C * d1**2 / (r1 * r2 * duration**2 * math.exp(-d1 / debye_length))
    return math.sqrt(abs(v1v2)), 0.5 * duration


# ---------------------------------------------------------------------------
# Semi-analytic kernel (numba)
# ---------------------------------------------------------------------------

_N_INNER = 24  # Gauss nodes of the potential difference P(a) - P(b)
_N_OUTER = 48  # Gauss nodes of each phase-time quadrature


def _gauss01(n):
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (x + 1.0), 0.5 * w


_XI, _WI = _gauss01(_N_INNER)
_XO, _WO = _gauss01(_N_OUTER)
# finer rules for large separation ratios or strong screening, where the 24/48-point
# rules drift from ~1e-14 to ~1e-10 (self-convergence against 96/192 points)
_XI2, _WI2 = _gauss01(4 * _N_INNER)
_XO2, _WO2 = _gauss01(4 * _N_OUTER)


@njit(cache=True, error_model="numpy")
def _dpot(a, b, inv_lam, yuk, xi, wi):
    """``P(a) - P(b) = int_a^b f(s) ds`` for ``a < b``, without cancellation.

    ``f(s) = exp(-s/lambda) (1/s^2 + yuk/(lambda s))``. In ``s = a (b/a)^tau`` the
    weight is smooth; the ratio form is exact in vacuum: ``(b - a)/(a b)`` times the
    ``1/s^2``-weighted mean of the screening factor.
    """
    k = math.log1p((b - a) / a)
    num = 0.0
    den = 0.0
    for j in range(xi.shape[0]):
        s = a * math.exp(k * xi[j])
        g = wi[j] / s
        den += g
        num += g * math.exp(-s * inv_lam) * (1.0 + yuk * s * inv_lam)
    return (b - a) / (a * b) * (num / den)


@njit(cache=True, error_model="numpy")
def _force_shape(s, inv_lam, yuk):
    return math.exp(-s * inv_lam) / (s * s) * (1.0 + yuk * s * inv_lam)


@njit(cache=True, error_model="numpy")
def _switch_separation(d0, d1, inv_lam, yuk, xi, wi):
    """Root ``d_s`` of ``P(d0) - P(d_s) = P(d_s) - P(d1)``; returns (d_s, iters, ok)."""
    lo = d0
    hi = d1
    s = 2.0 * d0 * d1 / (d0 + d1)  # the vacuum root
    for it in range(100):
        h = _dpot(d0, s, inv_lam, yuk, xi, wi) - _dpot(s, d1, inv_lam, yuk, xi, wi)
        if h > 0.0:
            hi = s
        else:
            lo = s
        dh = 2.0 * _force_shape(s, inv_lam, yuk)
        step = h / dh if dh > 0.0 else 0.0
        s_new = s - step
        if not (lo < s_new < hi) or dh <= 0.0:
            s_new = 0.5 * (lo + hi)
        if abs(s_new - s) <= 4e-16 * s or hi - lo <= 4e-16 * s:
            return s_new, it + 1, True
        s = s_new
    return s, 100, False


@njit(cache=True, error_model="numpy")
def _phase_integrals(d0, ds, d1, inv_lam, yuk, xi, wi, xo, wo):
    """``I1, I2`` with phase times ``t_i = I_i / sqrt(2 A)``.

    Phase 1: ``d = d0 exp(c u^2)``, ``c = ln(ds/d0)``; phase 2: ``d = d1 exp(-c u^2)``,
    ``c = ln(d1/ds)``. The integrand ``dd / sqrt(P(a) - P(b))`` becomes
    ``2 sqrt(c) d^{3/2} / sqrt(M g(c u^2))`` with ``g`` = expm1(x)/x (or its mirror)
    and ``M`` the screening mean of :func:`_dpot`: smooth on ``[0, 1]``.
    """
    c1 = math.log(ds / d0)
    c2 = math.log(d1 / ds)
    i1 = 0.0
    i2 = 0.0
    for j in range(xo.shape[0]):
        u2 = xo[j] * xo[j]
        # phase 1 (repulsive), from d0 at rest
        x = c1 * u2
        d = d0 * math.exp(x)
        m = _dpot(d0, d, inv_lam, yuk, xi, wi) * d0 * d / (d - d0)
        i1 += wo[j] * 2.0 * math.sqrt(c1) * d * math.sqrt(d) / math.sqrt(m * math.expm1(x) / x)
        # phase 2 (attractive), to d1 at rest
        x = c2 * u2
        d = d1 * math.exp(-x)
        m = _dpot(d, d1, inv_lam, yuk, xi, wi) * d * d1 / (d1 - d)
        i2 += wo[j] * 2.0 * math.sqrt(c2) * d * math.sqrt(d) / math.sqrt(-m * math.expm1(-x) / x)
    return i1, i2


@njit(cache=True, error_model="numpy")
def _semi_analytic_kernel(d0, d1, duration, mu, r1, r2, inv_lam, yuk, kc, xi, wi, xo, wo,
                          xi2, wi2, xo2, wo2, volt, t0, dsw, status):
    for n in range(d0.shape[0]):
        a = d0[n]
        b = d1[n]
        T = duration[n]
        volt[n] = math.nan
        t0[n] = math.nan
        dsw[n] = math.nan
        if not (a > 0.0 and b > 0.0 and T > 0.0 and math.isfinite(a) and math.isfinite(b)
                and math.isfinite(T)):
            status[n] = _BAD_INPUT
            continue
        if a <= r1 + r2:
            status[n] = _OVERLAP
            continue
        if b == a:
            status[n] = _NO_MOTION
            continue
        if b < a:
            status[n] = _CONTRACTION
            continue
        if b > 50.0 * a or (b - a) * inv_lam > 20.0:
            ri, rwi, ro, rwo = xi2, wi2, xo2, wo2
        else:
            ri, rwi, ro, rwo = xi, wi, xo, wo
        s, _, ok = _switch_separation(a, b, inv_lam, yuk, ri, rwi)
        if not ok:
            status[n] = _NO_ROOT
            continue
        i1, i2 = _phase_integrals(a, s, b, inv_lam, yuk, ri, rwi, ro, rwo)
        two_a = ((i1 + i2) / T) ** 2
        v = math.sqrt(0.5 * two_a * kc * mu / (r1 * r2))
        if not (math.isfinite(v) and v > 0.0):
            status[n] = _OVERFLOW
            continue
        volt[n] = v
        t0[n] = T * i1 / (i1 + i2)
        dsw[n] = s
        status[n] = _OK


def _check_params(m1, m2, r1, r2, debye_length, screening):
    for name, v in (("m1", m1), ("m2", m2), ("r1", r1), ("r2", r2)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name} = {v!r}: must be finite and positive")
    if not debye_length > 0:  # inf allowed (vacuum); NaN rejected
        raise ValueError(f"debye_length = {debye_length!r}: must be positive (m) or inf")
    if screening not in SCREENING:
        raise ValueError(f"screening = {screening!r}: expected one of {SCREENING}")


def _semi_analytic(d0, d1, duration, *, m1, m2, r1, r2, debye_length, screening):
    """Vectorised semi-analytic solve; returns arrays (V, t0, d_s, status)."""
    d0, d1, duration = np.broadcast_arrays(
        np.asarray(d0, float), np.asarray(d1, float), np.asarray(duration, float))
    shape = d0.shape
    flat = [np.ascontiguousarray(x).ravel() for x in (d0, d1, duration)]
    n = flat[0].size
    volt, t0, dsw = np.empty(n), np.empty(n), np.empty(n)
    status = np.empty(n, np.int64)
    mu = m1 * m2 / (m1 + m2)
    inv_lam = 0.0 if math.isinf(debye_length) else 1.0 / debye_length
    yuk = 1.0 if screening == "yukawa" else 0.0
    _semi_analytic_kernel(flat[0], flat[1], flat[2], mu, r1, r2, inv_lam, yuk, K_C,
                          _XI, _WI, _XO, _WO, _XI2, _WI2, _XO2, _WO2, volt, t0, dsw, status)
    return (volt.reshape(shape), t0.reshape(shape), dsw.reshape(shape),
            status.reshape(shape))


# ---------------------------------------------------------------------------
# Shooting with homotopy (the dissertation's method)
# ---------------------------------------------------------------------------


def _shape_and_slope(d, inv_lam, yuk):
    """``f(d)`` and ``f'(d)`` of the force shape (Eq. 3.6, optionally Yukawa)."""
    e = math.exp(-d * inv_lam)
    f = e * (1.0 / d**2 + yuk * inv_lam / d)
    fp = -inv_lam * f + e * (-2.0 / d**3 - yuk * inv_lam / d**2)
    return f, fp


def _integrate_shot(a_coef, t0, T, d0, contact, inv_lam, yuk, rtol):
    """Integrate Eq. 3.8 (relative form) and its sensitivities to ``(ln A, t0)``.

    Returns ``(state, ok, message)`` with ``state = [d, v, d_a, v_a, d_t, v_t]`` at T.
    """
    from scipy.integrate import solve_ivp

    def rhs1(t, y):
        f, fp = _shape_and_slope(y[0], inv_lam, yuk)
        return [y[1], a_coef * f, y[3], a_coef * (f + fp * y[2])]

    def rhs2(t, y):
        f, fp = _shape_and_slope(y[0], inv_lam, yuk)
        return [y[1], -a_coef * f, y[3], -a_coef * (f + fp * y[2]), y[5], -a_coef * fp * y[4]]

    def hit(t, y):
        return y[0] - contact

    hit.terminal = True
    atol = rtol * d0
    s1 = solve_ivp(rhs1, (0.0, t0), [d0, 0.0, 0.0, 0.0], method="DOP853", rtol=rtol,
                   atol=atol)
    if not s1.success:
        return None, False, f"integration failed in the repulsive phase: {s1.message}"
    y = s1.y[:, -1]
    f, _ = _shape_and_slope(y[0], inv_lam, yuk)
    y2 = [y[0], y[1], y[2], y[3], 0.0, 2.0 * a_coef * f]
    s2 = solve_ivp(rhs2, (t0, T), y2, method="DOP853", rtol=rtol, atol=atol, events=hit)
    if s2.status == 1:
        return None, False, f"the craft collide at t = {s2.t_events[0][0]:.6g} s"
    if not s2.success:
        return None, False, f"integration failed in the attractive phase: {s2.message}"
    return s2.y[:, -1], True, ""


def _newton_shoot(d0, d1, T, guess, contact, inv_lam, yuk, rtol=1e-12, maxiter=40):
    """Newton on ``(ln A, t0)`` from ``guess = (A, t0)``; returns (A, t0, ok, msg, iters)."""
    la, t0 = math.log(guess[0]), float(guess[1])
    scale = d1 - d0
    res_norm = math.inf
    state = None
    for it in range(1, maxiter + 1):
        if state is None:
            state, ok, msg = _integrate_shot(math.exp(la), t0, T, d0, contact, inv_lam, yuk,
                                             rtol)
            if not ok:
                return math.nan, math.nan, False, msg, it
            res = np.array([(state[0] - d1) / scale, state[1] * T / scale])
            res_norm = np.max(np.abs(res))
        jac = np.array([[state[2], state[4]], [state[3] * T, state[5] * T]]) / scale
        try:
            step = -np.linalg.solve(jac, res)
        except np.linalg.LinAlgError:
            return math.nan, math.nan, False, "singular Jacobian", it
        # damped step: bounded change of ln A, t0 kept inside (0, T); backtrack on
        # failure (collision, non-decrease)
        lam = min(1.0, 2.0 / max(abs(step[0]), 1e-300))
        accepted = False
        for _ in range(30):
            la_new = la + lam * step[0]
            t0_new = t0 + lam * step[1]
            if 0.0 < t0_new < T:
                st, ok, _msg = _integrate_shot(math.exp(la_new), t0_new, T, d0, contact,
                                               inv_lam, yuk, rtol)
                if ok:
                    r_new = np.array([(st[0] - d1) / scale, st[1] * T / scale])
                    n_new = np.max(np.abs(r_new))
                    if n_new < res_norm or n_new < 1e-10:
                        accepted = True
                        break
            lam *= 0.5
        if not accepted:
            if res_norm < 1e-9:
                return math.exp(la), t0, True, "converged", it
            return math.nan, math.nan, False, "Newton line search failed", it
        small = abs(la_new - la) < 1e-12 and abs(t0_new - t0) < 1e-12 * T
        la, t0, state, res, res_norm = la_new, t0_new, st, r_new, n_new
        if small or res_norm < 1e-13:
            return math.exp(la), t0, True, "converged", it
    if res_norm < 1e-9:
        return math.exp(la), t0, True, "converged", maxiter
    return math.nan, math.nan, False, f"Newton did not converge in {maxiter} iterations", maxiter


def _shoot_homotopy(d0, d1, T, guess, contact, inv_lam, yuk, d_start=None, max_steps=200,
                    max_iters=600):
    """Homotopy in the final separation (Fig. 3.4) from ``d_start`` (solved, with
    solution ``guess``) or from a small first increment with the Eq. 3.10-3.11 guess.

    ``guess`` is a callable ``d -> (A, t0)`` used for the first step when ``d_start`` is
    None, else the converged ``(A, t0)`` at ``d_start``.
    """
    iters = 0
    if d_start is None:
        a, t0, ok, msg, n = _newton_shoot(d0, d1, T, guess(d1), contact, inv_lam, yuk)
        iters += n
        if ok:
            return a, t0, True, msg, iters
        # start from a small increment, where the constant-force guess is good
        dd = min(0.05 * (d1 - d0), 0.01 * d0)
        while True:
            a, t0, ok, msg, n = _newton_shoot(d0, d0 + dd, T, guess(d0 + dd), contact,
                                              inv_lam, yuk)
            iters += n
            if ok:
                break
            dd *= 0.1
            if dd < 1e-6 * d0:
                return math.nan, math.nan, False, f"no start for the homotopy: {msg}", iters
        cur, sol = d0 + dd, (a, t0)
    else:
        cur, sol = d_start, guess
    step = 0.25 * (d1 - cur)
    steps = 0
    prev = None  # the converged point before ``cur``: (d, ln A, t0), for a secant predictor
    while cur < d1:
        steps += 1
        if steps > max_steps or iters > max_iters:
            return math.nan, math.nan, False, "homotopy exceeded its step budget at d = " \
                f"{cur:.6g} m (ill-conditioned shooting)", iters
        nxt = min(d1, cur + step)
        if prev is not None:
            # secant predictor in (ln A, t0) along the final separation
            w = (nxt - cur) / (cur - prev[0])
            pred = (math.exp(math.log(sol[0]) + w * (math.log(sol[0]) - prev[1])),
                    sol[1] + w * (sol[1] - prev[2]))
            if not 0.0 < pred[1] < T:
                pred = (pred[0], sol[1])
        else:
            # constant-force law of Eq. 3.11 (corrected)
            scale = ((nxt - d0) * nxt**2 * math.exp(nxt * inv_lam)) / \
                ((cur - d0) * cur**2 * math.exp(cur * inv_lam))
            pred = (sol[0] * scale, sol[1])
        a, t0, ok, msg, n = _newton_shoot(d0, nxt, T, pred, contact, inv_lam, yuk)
        iters += n
        if ok:
            prev = (cur, math.log(sol[0]), sol[1])
            cur, sol = nxt, (a, t0)
            step *= 1.5
        else:
            step *= 0.3
            if step < 1e-9 * d1:
                return math.nan, math.nan, False, f"homotopy stalled at d = {cur:.6g} m: " \
                    f"{msg}", iters
    return sol[0], sol[1], True, "converged", iters


# ---------------------------------------------------------------------------
# Public API
# ---------------------------------------------------------------------------


def _make_solution(problem_mu, r1, r2, d0, volt, t0, ds, ok, message, method, iters,
                   inv_lam, yuk):
    if not ok:
        return BangBangSolution(math.nan, math.nan, False, message, method=method,
                                iterations=iters)
    q1, q2 = r1 * volt / K_C, r2 * volt / K_C
    f, _ = _shape_and_slope(d0, inv_lam, yuk)
    return BangBangSolution(
        voltage=float(volt), switch_time=float(t0), converged=True, message="converged",
        switch_separation=float(ds), charge1=float(q1), charge2=float(q2),
        peak_force=float(r1 * r2 * volt**2 / K_C * f), method=method, iterations=iters,
    )


def solve_bangbang(d0, d1, duration, *, m1=50.0, m2=50.0, r1=0.5, r2=0.5,
                   debye_length=100.0, screening="debye-factor", method="semi-analytic"):
    """Voltage and switch time of the bang-bang reconfiguration ``d0 -> d1`` (Eq. 3.9).

    Parameters
    ----------
    d0 : float, m
        Initial separation, craft at rest.
    d1 : float, m
        Final separation, craft at rest.
    duration : float, s
        Manoeuvre time ``t_max``.
    m1, m2 : float, kg
        Craft masses (defaults: Table 3.1, equal masses).
    r1, r2 : float, m
        Craft radii.
    debye_length : float, m
        Debye length ``lambda_d`` (``math.inf`` for vacuum).
    screening : str
        ``"debye-factor"`` (Eq. 3.6, default) or ``"yukawa"``.
    method : str
        ``"semi-analytic"`` (energy quadrature) or ``"shooting"`` (Newton with homotopy,
        Section 3.3).

    Returns
    -------
    BangBangSolution
        ``converged`` is False, with the reason in ``message``, where no solution exists
        (``d1 <= d0``, overlapping spheres, non-finite input) or the solver failed.
    """
    _check_params(m1, m2, r1, r2, debye_length, screening)
    mu = m1 * m2 / (m1 + m2)
    inv_lam = 0.0 if math.isinf(debye_length) else 1.0 / debye_length
    yuk = 1.0 if screening == "yukawa" else 0.0
    kw = dict(m1=m1, m2=m2, r1=r1, r2=r2, debye_length=debye_length, screening=screening)
    volt, t0, ds, status = _semi_analytic(float(d0), float(d1), float(duration), **kw)
    status = int(status)
    if method == "semi-analytic":
        return _make_solution(mu, r1, r2, d0, float(volt), float(t0), float(ds),
                              status == _OK, _STATUS_MESSAGES[status], method, 1,
                              inv_lam, yuk)
    if method != "shooting":
        raise ValueError(f"method = {method!r}: expected 'semi-analytic' or 'shooting'")
    if status not in (_OK, _NO_ROOT, _OVERFLOW):  # no solution exists
        return _make_solution(mu, r1, r2, d0, 0, 0, 0, False, _STATUS_MESSAGES[status],
                              method, 0, inv_lam, yuk)

    def guess(d):
        v, t = initial_guess(d0, d, duration, m1=m1, m2=m2, r1=r1, r2=r2,
                             debye_length=debye_length)
        return _voltage_to_coef(v, mu, r1, r2), t

    a, t0s, ok, msg, iters = _shoot_homotopy(float(d0), float(d1), float(duration), guess,
                                            r1 + r2, inv_lam, yuk)
    volt = float(_coef_to_voltage(a, mu, r1, r2)) if ok else math.nan
    ds_s = _switch_sep_from_replay(d0, a, t0s, inv_lam, yuk) if ok else math.nan
    return _make_solution(mu, r1, r2, d0, volt, t0s, ds_s, ok,
                          msg if ok else f"shooting did not converge: {msg}", method, iters,
                          inv_lam, yuk)


def _switch_sep_from_replay(d0, a_coef, t0, inv_lam, yuk):
    from scipy.integrate import solve_ivp

    def rhs(t, y):
        return [y[1], a_coef * _shape_and_slope(y[0], inv_lam, yuk)[0]]

    s = solve_ivp(rhs, (0.0, t0), [d0, 0.0], method="DOP853", rtol=1e-12, atol=1e-12 * d0)
    return float(s.y[0, -1])


def voltage_map(d0, duration, *, d1=None, increment=None, m1=50.0, m2=50.0, r1=0.5,
                r2=0.5, debye_length=100.0, screening="debye-factor",
                method="semi-analytic"):
    """Voltage and switch time over a grid of manoeuvre times and separations.

    Exactly one of ``d0`` and ``d1`` (or ``increment``) is an array:
    ``d0`` scalar with ``d1`` an array maps the final separation (Figs. 3.6, 3.7);
    ``d0`` an array with ``increment`` scalar maps the initial separation for
    ``d1 = d0 + increment`` (Fig. 3.8).

    Parameters
    ----------
    d0 : float or array_like, m
        Initial separation(s).
    duration : array_like, s
        Manoeuvre times ``t_max``.
    d1 : array_like, m, optional
        Final separations (with scalar ``d0``).
    increment : float, m, optional
        ``d1 - d0`` (with array ``d0``).
    m1, m2 : float, kg
        Masses.
    r1, r2 : float, m
        Radii.
    debye_length : float, m
        Debye length.
    screening : str
        ``"debye-factor"`` (Eq. 3.6) or ``"yukawa"``.
    method : str
        ``"semi-analytic"`` (vectorised, compiled) or ``"shooting"`` (Newton marching
        across the grid as in Fig. 3.4, each point continued from its converged
        neighbour, with a homotopy where that fails).

    Returns
    -------
    xarray.Dataset
        Dimensions ``duration`` (s) and ``d1`` or ``d0`` (m). Variables ``voltage`` (V),
        ``log10_voltage``, ``switch_time`` (s), ``switch_separation`` (m, semi-analytic
        only, NaN for shooting), ``converged`` (0/1) and ``status`` (integer code, see
        its ``flag_meanings``). Attribute ``n_failed`` counts the points where a
        solution exists but the solver did not converge.
    """
    import xarray as xr

    _check_params(m1, m2, r1, r2, debye_length, screening)
    duration = np.atleast_1d(np.asarray(duration, float))
    if d1 is not None and increment is None and np.ndim(d0) == 0:
        xdim, xval = "d1", np.atleast_1d(np.asarray(d1, float))
        D0 = np.full((duration.size, xval.size), float(d0))
        D1 = np.broadcast_to(xval, D0.shape)
    elif increment is not None and d1 is None:
        xdim, xval = "d0", np.atleast_1d(np.asarray(d0, float))
        D0 = np.broadcast_to(xval, (duration.size, xval.size))
        D1 = D0 + float(increment)
    else:
        raise ValueError("voltage_map: pass a scalar d0 with an array d1, or an array d0 "
                         "with a scalar increment")
    T = np.broadcast_to(duration[:, None], D0.shape)
    kw = dict(m1=m1, m2=m2, r1=r1, r2=r2, debye_length=debye_length, screening=screening)
    volt, t0, ds, status = _semi_analytic(D0, D1, T, **kw)
    exists = status == _OK
    if method == "shooting":
        volt, t0 = _shooting_map(D0, D1, T, exists, **kw)
        ds = np.full_like(volt, np.nan)
        status = np.where(exists & ~np.isfinite(volt), _SHOOT_FAIL, status)
    elif method != "semi-analytic":
        raise ValueError(f"method = {method!r}: expected 'semi-analytic' or 'shooting'")
    converged = np.isfinite(volt)
    n_failed = int(np.count_nonzero(exists & ~converged))
    dims = ("duration", xdim)
    flags = " ".join(_STATUS_MESSAGES[k].split(":")[0].replace(" ", "_")
                     for k in sorted(_STATUS_MESSAGES))
    with np.errstate(divide="ignore", invalid="ignore"):
        logv = np.log10(volt)
    ds_out = xr.Dataset(
        {
            "voltage": (dims, volt, {"units": "V", "long_name": "voltage magnitude V"}),
            "log10_voltage": (dims, logv, {"units": "1", "long_name": "log10(V / 1 V)"}),
            "switch_time": (dims, t0, {"units": "s", "long_name": "switch time t0"}),
            "switch_separation": (dims, ds, {"units": "m",
                                             "long_name": "separation at the switch"}),
            "converged": (dims, converged.astype(np.int8), {"units": "1"}),
            "status": (dims, status.astype(np.int8),
                       {"units": "1", "flag_values": np.arange(len(_STATUS_MESSAGES),
                                                               dtype=np.int8),
                        "flag_meanings": flags}),
        },
        coords={
            "duration": ("duration", duration, {"units": "s", "long_name": "manoeuvre time"}),
            xdim: (xdim, xval, {"units": "m", "long_name": "final separation" if xdim ==
                                "d1" else "initial separation"}),
        },
        attrs={
            "title": "Free-space bang-bang reconfiguration voltage map (chapter 3)",
            "method": method, "m1_kg": m1, "m2_kg": m2, "r1_m": r1, "r2_m": r2,
            "debye_length_m": float(debye_length), "screening": screening,
            "n_failed": n_failed, "n_no_solution": int(np.count_nonzero(~exists)),
            **({"d0_m": float(d0)} if xdim == "d1" else {"increment_m": float(increment)}),
        },
    )
    return ds_out


def _shooting_map(D0, D1, T, exists, *, m1, m2, r1, r2, debye_length, screening):
    """Fig. 3.4 marching: the first column across times, then each row across the
    separations, each point started from its converged neighbour."""
    mu = m1 * m2 / (m1 + m2)
    inv_lam = 0.0 if math.isinf(debye_length) else 1.0 / debye_length
    yuk = 1.0 if screening == "yukawa" else 0.0
    contact = r1 + r2
    nt, nx = D0.shape
    A = np.full(D0.shape, np.nan)
    t0 = np.full(D0.shape, np.nan)

    def first_guess(d0, d, T_):
        v, t = initial_guess(d0, d, T_, m1=m1, m2=m2, r1=r1, r2=r2,
                             debye_length=debye_length)
        return _voltage_to_coef(v, mu, r1, r2), t

    def solve_point(i, j, neighbour):
        d0, d1, T_ = D0[i, j], D1[i, j], T[i, j]
        if neighbour is not None:
            a, s, ok, _, _ = _newton_shoot(d0, d1, T_, neighbour, contact, inv_lam, yuk)
            if ok:
                return a, s
        a, s, ok, _, _ = _shoot_homotopy(d0, d1, T_, lambda d: first_guess(d0, d, T_),
                                         contact, inv_lam, yuk)
        return (a, s) if ok else (math.nan, math.nan)

    def scaled(i_from, j_from, i, j):
        # neighbour's solution with t0 scaled to the new manoeuvre time and A by T^-2
        if not np.isfinite(A[i_from, j_from]):
            return None
        r = T[i_from, j_from] / T[i, j]
        return A[i_from, j_from] * r * r, t0[i_from, j_from] / r

    for i in range(nt):
        if exists[i, 0]:
            nb = scaled(i - 1, 0, i, 0) if i > 0 else None
            A[i, 0], t0[i, 0] = solve_point(i, 0, nb)
    for i in range(nt):
        for j in range(1, nx):
            if exists[i, j]:
                nb = scaled(i, j - 1, i, j)
                A[i, j], t0[i, j] = solve_point(i, j, nb)
    volt = _coef_to_voltage(A, mu, r1, r2)
    return volt, t0


def replay(d0, voltage, switch_time, duration, *, m1=50.0, m2=50.0, r1=0.5, r2=0.5,
           debye_length=100.0, screening="debye-factor", rtol=1e-12, n_points=401):
    """Integrate Eq. 3.8 under the bang-bang law of Eq. 3.9 with ``solve_ivp``.

    The switch is an integration boundary (a time event at ``t0``) so the integrator
    never steps across the discontinuous force; a terminal event stops at contact.

    Parameters
    ----------
    d0 : float, m
        Initial separation (rest).
    voltage : float, V
        Voltage magnitude ``V``.
    switch_time : float, s
        Switch time ``t0``.
    duration : float, s
        Manoeuvre time ``t_max``.
    m1, m2 : float, kg
        Masses.
    r1, r2 : float, m
        Radii.
    debye_length : float, m
        Debye length.
    screening : str
        ``"debye-factor"`` (Eq. 3.6) or ``"yukawa"``.
    rtol : float
        Relative tolerance of DOP853 (absolute tolerance ``rtol * d0``).
    n_points : int
        Output samples, uniform in time (the switch time and both ends included).

    Returns
    -------
    xarray.Dataset
        Over ``time`` (s): ``d`` (m), ``d_dot`` (m/s), ``x1``, ``x2`` (m, Eq. 3.3),
        ``voltage`` (V, signed ``V1``), ``force`` (N, Eq. 3.6, positive repulsive).
    """
    import xarray as xr
    from scipy.integrate import solve_ivp

    from .errors import CollisionError, IntegrationError

    _check_params(m1, m2, r1, r2, debye_length, screening)
    mu = m1 * m2 / (m1 + m2)
    inv_lam = 0.0 if math.isinf(debye_length) else 1.0 / debye_length
    yuk = 1.0 if screening == "yukawa" else 0.0
    a_coef = _voltage_to_coef(voltage, mu, r1, r2)
    t_all = np.union1d(np.linspace(0.0, duration, n_points), [switch_time])
    parts_t, parts_y, signs = [], [], []

    def hit(t, y):
        return y[0] - (r1 + r2)

    hit.terminal = True
    y = [d0, 0.0]
    for sign, (ta, tb) in ((1.0, (0.0, switch_time)), (-1.0, (switch_time, duration))):
        te = t_all[(t_all >= ta) & (t_all <= tb)]
        sol = solve_ivp(lambda t, y: [y[1], sign * a_coef * _shape_and_slope(y[0], inv_lam,
                                                                               yuk)[0]],
                        (ta, tb), y, method="DOP853", rtol=rtol, atol=rtol * d0,
                        t_eval=te, events=hit, dense_output=False)
        if sol.status == 1:
            raise CollisionError(sol.t_events[0][0], "separation reached r1 + r2")
        if not sol.success:
            raise IntegrationError(ta, sol.message)
        keep = slice(1, None) if parts_t else slice(None)
        parts_t.append(sol.t[keep])
        parts_y.append(sol.y[:, keep])
        signs.append(np.full(sol.t[keep].size, sign))
        y = sol.y[:, -1]
    t = np.concatenate(parts_t)
    yy = np.concatenate(parts_y, axis=1)
    sg = np.concatenate(signs)
    d = yy[0]
    f = np.exp(-d * inv_lam) * (1.0 / d**2 + yuk * inv_lam / d)
    x1 = d * m2 / (m1 + m2)
    return xr.Dataset(
        {
            "d": ("time", d, {"units": "m", "long_name": "separation"}),
            "d_dot": ("time", yy[1], {"units": "m/s", "long_name": "separation rate"}),
            "x1": ("time", x1, {"units": "m", "long_name": "position of craft 1 (Eq. 3.3)"}),
            "x2": ("time", x1 - d, {"units": "m", "long_name": "position of craft 2"}),
            "voltage": ("time", sg * voltage, {"units": "V", "long_name": "voltage V1"}),
            "force": ("time", sg * r1 * r2 * voltage**2 / K_C * f,
                      {"units": "N", "long_name": "Coulomb force (positive repulsive)"}),
        },
        coords={"time": ("time", t, {"units": "s"})},
        attrs={"d0_m": d0, "switch_time_s": switch_time, "duration_s": duration,
               "m1_kg": m1, "m2_kg": m2, "r1_m": r1, "r2_m": r2,
               "debye_length_m": float(debye_length), "screening": screening},
    )
