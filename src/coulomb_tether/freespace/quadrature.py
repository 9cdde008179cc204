"""The semi-analytic solver: energy quadrature of the two constant-voltage phases.

Each phase of Eq. 3.9 conserves ``v^2 / 2 -+ A P(d)`` with the potential
``P(d) = int_d^inf f(s) ds`` of the force shape ``f`` (:mod:`.force`). Starting and
ending at rest fixes the switch separation ``d_s`` independently of ``V``:
``P(d0) - P(d_s) = P(d_s) - P(d1)``. The phase times are quadratures scaling as
``1 / sqrt(A)``, so ``A`` (hence ``V``) follows from ``t1 + t2 = t_max`` in closed form
and ``t0 = t1``. Gauss-Legendre rules after substitutions that remove the
turning-point singularities and the cancellation in ``P(a) - P(b)``; compiled with
numba and looped over map points.
"""

import math

import numpy as np
from numba import njit

from ..screening import screening_factor
from .force import coef_to_voltage, force_shape
from .problem import BAD_INPUT, CONTRACTION, NO_MOTION, NO_ROOT, OK, OVERFLOW, OVERLAP

_N_INNER = 24  # Gauss nodes of the potential difference P(a) - P(b)
_N_OUTER = 48  # Gauss nodes of each phase-time quadrature


def _gauss01(n):
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (x + 1.0), 0.5 * w


# the default rules, then finer ones for large separation ratios or strong screening,
# where the 24/48-point rules drift from ~1e-14 to ~1e-10 (self-convergence against
# 96/192 points)
_RULES = (*_gauss01(_N_INNER), *_gauss01(_N_OUTER),
          *_gauss01(4 * _N_INNER), *_gauss01(4 * _N_OUTER))


@njit(cache=True, error_model="numpy")
def _potential_difference(a, b, inv_lam, yukawa, xi, wi):
    """``P(a) - P(b) = int_a^b f(s) ds`` for ``a < b``, without cancellation.

    With ``f(s) = S(s / lambda) / s^2``, in ``s = a (b/a)^tau`` the weight is smooth;
    the ratio form is exact in vacuum: ``(b - a)/(a b)`` times the ``1/s^2``-weighted
    mean of the screening factor ``S``.
    """
    k = math.log1p((b - a) / a)
    num = 0.0
    den = 0.0
    for j in range(xi.shape[0]):
        s = a * math.exp(k * xi[j])
        g = wi[j] / s
        den += g
        num += g * screening_factor(s * inv_lam, yukawa)
    return (b - a) / (a * b) * (num / den)


@njit(cache=True, error_model="numpy")
def _switch_separation(d0, d1, inv_lam, yukawa, xi, wi):
    """Root ``d_s`` of ``P(d0) - P(d_s) = P(d_s) - P(d1)``; returns (d_s, iters, ok).

    Newton safeguarded by bisection on ``[d0, d1]``, from the vacuum root.
    """
    lo = d0
    hi = d1
    s = 2.0 * d0 * d1 / (d0 + d1)
    for it in range(100):
        h = (_potential_difference(d0, s, inv_lam, yukawa, xi, wi)
             - _potential_difference(s, d1, inv_lam, yukawa, xi, wi))
        if h > 0.0:
            hi = s
        else:
            lo = s
        s_new = s - h / (2.0 * force_shape(s, inv_lam, yukawa))
        # converged before the bracket test: a vanishing step lands on the bracket end
        # just set to s, which would otherwise bisect away from the root
        if abs(s_new - s) <= 4e-16 * s:
            return s_new, it + 1, True
        # a NaN or infinite step (underflowed force) fails the bracket test too
        if not lo < s_new < hi:
            s_new = 0.5 * (lo + hi)
        if hi - lo <= 4e-16 * s:
            return s_new, it + 1, True
        s = s_new
    return s, 100, False


@njit(cache=True, error_model="numpy")
def _phase_integrals(d0, ds, d1, inv_lam, yukawa, xi, wi, xo, wo):
    """``I1, I2`` with phase times ``t_i = I_i / sqrt(2 A)``.

    Phase 1: ``d = d0 exp(c u^2)``, ``c = ln(ds/d0)``; phase 2: ``d = d1 exp(-c u^2)``,
    ``c = ln(d1/ds)``. The integrand ``dd / sqrt(P(a) - P(b))`` becomes
    ``2 sqrt(c) d^{3/2} / sqrt(M g(c u^2))`` with ``g`` = expm1(x)/x (or its mirror)
    and ``M`` the screening mean of :func:`_potential_difference`: smooth on ``[0, 1]``.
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
        m = _potential_difference(d0, d, inv_lam, yukawa, xi, wi) * d0 * d / (d - d0)
        i1 += wo[j] * 2.0 * math.sqrt(c1) * d * math.sqrt(d) / math.sqrt(m * math.expm1(x) / x)
        # phase 2 (attractive), to d1 at rest
        x = c2 * u2
        d = d1 * math.exp(-x)
        m = _potential_difference(d, d1, inv_lam, yukawa, xi, wi) * d * d1 / (d1 - d)
        i2 += wo[j] * 2.0 * math.sqrt(c2) * d * math.sqrt(d) / math.sqrt(-m * math.expm1(-x) / x)
    return i1, i2


@njit(cache=True, error_model="numpy")
def _kernel(d0, d1, duration, mu, r1, r2, inv_lam, yukawa, xi, wi, xo, wo, xi2, wi2, xo2,
            wo2, volt, t0, dsw, status, iters):
    for n in range(d0.shape[0]):
        a = d0[n]
        b = d1[n]
        T = duration[n]
        volt[n] = math.nan
        t0[n] = math.nan
        dsw[n] = math.nan
        iters[n] = 0
        if not (a > 0.0 and b > 0.0 and T > 0.0 and math.isfinite(a) and math.isfinite(b)
                and math.isfinite(T)):
            status[n] = BAD_INPUT
            continue
        if a <= r1 + r2:
            status[n] = OVERLAP
            continue
        if b == a:
            status[n] = NO_MOTION
            continue
        if b < a:
            status[n] = CONTRACTION
            continue
        if b > 50.0 * a or (b - a) * inv_lam > 20.0:
            ri, rwi, ro, rwo = xi2, wi2, xo2, wo2
        else:
            ri, rwi, ro, rwo = xi, wi, xo, wo
        s, it, ok = _switch_separation(a, b, inv_lam, yukawa, ri, rwi)
        iters[n] = it
        if not ok:
            status[n] = NO_ROOT
            continue
        i1, i2 = _phase_integrals(a, s, b, inv_lam, yukawa, ri, rwi, ro, rwo)
        v = coef_to_voltage(0.5 * ((i1 + i2) / T) ** 2, mu, r1, r2)
        if not (math.isfinite(v) and v > 0.0):
            status[n] = OVERFLOW
            continue
        volt[n] = v
        t0[n] = T * i1 / (i1 + i2)
        dsw[n] = s
        status[n] = OK


def semi_analytic(d0, d1, duration, mu, r1, r2, inv_lam, yukawa):
    """Voltage and switch time by energy quadrature, elementwise over broadcast inputs.

    Parameters
    ----------
    d0, d1 : float or numpy.ndarray, m
        Initial and final separations.
    duration : float or numpy.ndarray, s
        Manoeuvre times ``t_max``.
    mu : float, kg
        Reduced mass.
    r1, r2 : float, m
        Radii.
    inv_lam : float, 1/m
        ``1 / lambda_d`` (0 in vacuum).
    yukawa : bool
        The screening law.

    Returns
    -------
    tuple of numpy.ndarray
        ``V`` (V), ``t0`` (s), ``d_s`` (m), status code and root iterations, in the
        broadcast shape; NaN where the status is not ``OK``.
    """
    d0, d1, duration = np.broadcast_arrays(
        np.asarray(d0, float), np.asarray(d1, float), np.asarray(duration, float))
    shape = d0.shape
    flat = [np.ascontiguousarray(x).ravel() for x in (d0, d1, duration)]
    n = flat[0].size
    out = (np.empty(n), np.empty(n), np.empty(n), np.empty(n, np.int64),
           np.empty(n, np.int64))
    _kernel(*flat, float(mu), float(r1), float(r2), float(inv_lam), bool(yukawa), *_RULES,
            *out)
    return tuple(x.reshape(shape) for x in out)
