"""A slow, independent, extended-precision reference propagator.

Used by the tests and the benchmarks to measure the engine's error, never by
``simulate``. It shares no code with the engine: the Encke right-hand side is written
again here in NumPy ``longdouble`` (80-bit extended precision on x86-64, machine
epsilon 1.1e-19), and the integrator is Gragg-Bulirsch-Stoer extrapolation of the
modified midpoint rule with fixed macro steps: rational coefficients only, so nothing
is rounded to double precision.

Supports the charge-controlled formations without thrusters or perturbations (the
configurations of chapter 4); it raises for anything else rather than guess.
"""

import numpy as np

from .layout import COMPENSATE, CONFIG, PERTURB1, PERTURB2, Q_MAX, REF_KIND, YUKAWA

LD = np.longdouble
#: step-number sequence of the extrapolation (order 2 * len = 12 in the macro step)
SEQUENCE = (2, 4, 6, 8, 10, 12)


def _rhs(y, p):
    """Encke right-hand side in the rotating Hill frame, longdouble (see equations.py)."""
    # unpacked by position on purpose: the oracle reads the layout, not the engine
    Rn, w1, w2, qref, c1, c2, lref, inv_debye, yukawa = p[:YUKAWA + 1]
    r = y[0:3] - y[6:9]
    rd = y[3:6] - y[9:12]
    L = np.sqrt(np.sum(r * r))
    Ld = np.sum(r * rd) / L
    Q = qref - c1 * (L - lref) - c2 * Ld
    f = LD(1)
    if inv_debye != 0:
        x = L * inv_debye
        f = np.exp(-x) * ((1 + x) if yukawa else 1)
        if p[COMPENSATE] != 0:
            # the controller divides its charge by the screening at the reference
            xr = lref * inv_debye
            Q = Q / (np.exp(-xr) * ((1 + xr) if yukawa else 1))
    s = Q * f / (L * L * L)
    out = np.empty(12, dtype=LD)
    for k, w in ((0, w1 * s), (6, -w2 * s)):
        rho = y[k:k + 3]
        v = y[k + 3:k + 6]
        rr = np.array([Rn + rho[0], rho[1], rho[2]], dtype=LD)
        # differential gravity -rho + (1 - (R/r)^3) r with Battin's f(q):
        # (1 + q)^(3/2) - 1 = q (3 + 3 q + q^2) / (1 + (1 + q)^(3/2)),  r^2 = R^2 (1 + q)
        q = (2 * Rn * rho[0] + np.sum(rho * rho)) / (Rn * Rn)
        s3 = (1 + q) * np.sqrt(1 + q)
        g = -rho + (q * (3 + 3 * q + q * q) / (1 + s3) / s3) * rr
        out[k:k + 3] = v
        out[k + 3] = 2 * v[1] + rho[0] + g[0] + w * r[0]
        out[k + 4] = -2 * v[0] + rho[1] + g[1] + w * r[1]
        out[k + 5] = g[2] + w * r[2]
    return out


def _gbs_step(y, H, p):
    """One extrapolated macro step; returns (y_new, error estimate)."""
    table = []
    for n in SEQUENCE:
        h = H / n
        z0 = y
        z1 = y + h * _rhs(y, p)
        for _ in range(1, n):
            z0, z1 = z1, z0 + 2 * h * _rhs(z1, p)
        table.append((z1 + z0 + h * _rhs(z1, p)) / 2)   # Gragg's smoothing
    # Aitken-Neville extrapolation to h -> 0 in powers of h^2
    T = list(table)
    prev = None
    for k in range(1, len(SEQUENCE)):
        prev = T[-1]
        for j in range(len(SEQUENCE) - 1, k - 1, -1):
            ratio = LD(SEQUENCE[j]) / LD(SEQUENCE[j - k])
            T[j] = T[j] + (T[j] - T[j - 1]) / (ratio * ratio - 1)
    return T[-1], np.max(np.abs(T[-1] - prev))


def propagate_reference(problem, *, substeps=1, progress=None):
    """Integrate ``problem`` (relative form) in extended precision.

    Parameters
    ----------
    problem : coulomb_tether.dynamics.problem.Problem
        Uniformly spaced samples ``problem.tau``; no thrusters or perturbations.
    substeps : int
        Macro steps per sample interval (each of order 12).
    progress : callable, optional
        Called with the fraction done.

    Returns
    -------
    y : numpy.ndarray of longdouble (samples, 12)
        Relative-form states at ``problem.tau``.
    error : float
        Largest per-step extrapolation error estimate (nondimensional state units).
    """
    p = np.asarray(problem.p, dtype=float)
    if (p[CONFIG] != 0 or np.any(p[PERTURB1:PERTURB2 + 3] != 0) or p[REF_KIND] != 0
            or p[Q_MAX] != 0):
        raise ValueError("the reference propagator covers charge control about a "
                         "constant reference only (no thrusters, perturbations, profile "
                         "or charge limit)")
    tau = np.asarray(problem.tau, dtype=LD)
    steps = np.diff(tau)
    if steps.size and np.max(np.abs(steps - steps[0])) > 1e-12 * abs(steps[0]):
        raise ValueError("the reference propagator needs uniformly spaced samples")
    pl = np.asarray(p, dtype=LD)
    y = np.asarray(problem.y0, dtype=LD)
    out = np.empty((tau.size, 12), dtype=LD)
    out[0] = y
    worst = 0.0
    H = (tau[1] - tau[0]) / substeps if tau.size > 1 else LD(0)
    for k in range(1, tau.size):
        for _ in range(substeps):
            y, err = _gbs_step(y, H, pl)
            worst = max(worst, float(err))
        out[k] = y
        if progress is not None and k % 50 == 0:
            progress(k / (tau.size - 1))
    return out, worst
