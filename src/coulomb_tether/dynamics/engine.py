"""The propagation engine: an adaptive Dormand-Prince 8(5,3) integrator compiled with numba.

The method is Hairer's DOP853 with its 7th-order dense output, the same scheme
``scipy.integrate.solve_ivp(method="DOP853")`` implements; the Butcher tableau is read
from SciPy at import (not copied), so both integrate with identical coefficients and
step-size control. Here the whole loop (stages, error control, dense sampling, event
checks) runs compiled, without a Python call per stage.

The right-hand side is selected by an integer model code
(:func:`coulomb_tether.dynamics.equations.rhs`); runs of an ensemble
are independent and deterministic, so the parallel ensemble equals the serial one bit
for bit.

Status codes returned by the kernels (:data:`STATUS`):
0 finished, 1 collision, 2 non-finite state, 3 step size underflow, 4 too many steps.
"""

import numpy as np
from numba import njit, prange

from .equations import rhs


def _load_tableau():
    """SciPy's DOP853 tableau, read from its own module file.

    Loading the file directly (it needs only numpy) avoids importing all of
    ``scipy.integrate`` at start-up, which would dominate the cold-start time of
    ``ctether simulate`` once the compiled engine is cached.
    """
    import importlib.util
    import pathlib

    import scipy

    path = pathlib.Path(scipy.__file__).parent / "integrate" / "_ivp" / "dop853_coefficients.py"
    spec = importlib.util.spec_from_file_location("_ct_dop853_coefficients", path)
    if spec is None or not path.exists():  # unusual layout: fall back to the import
        from scipy.integrate._ivp import dop853_coefficients
        return dop853_coefficients
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


_dop = _load_tableau()

STATUS = {0: "finished", 1: "collision", 2: "non-finite state",
          3: "step size became too small", 4: "too many steps"}

_NS = _dop.N_STAGES                     # 12
A = np.ascontiguousarray(_dop.A, dtype=np.float64)     # (16, 16), extra stages included
B = np.ascontiguousarray(_dop.B, dtype=np.float64)     # (12,)
C = np.ascontiguousarray(_dop.C, dtype=np.float64)     # (16,)
E3 = np.ascontiguousarray(_dop.E3, dtype=np.float64)   # (13,)
E5 = np.ascontiguousarray(_dop.E5, dtype=np.float64)   # (13,)
D = np.ascontiguousarray(_dop.D, dtype=np.float64)     # (4, 16)

SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0


@njit(cache=True, inline="always", error_model="numpy")
def _stage(model, t, y, h, p, K, s, A, C, ytmp):
    n = y.size
    for i in range(n):
        ytmp[i] = 0.0
    for j in range(s):
        a = A[s, j]
        if a != 0.0:            # a third of DOP853's tableau is zero
            for i in range(n):
                ytmp[i] += a * K[j, i]
    for i in range(n):
        ytmp[i] = y[i] + h * ytmp[i]
    rhs(model, t + C[s] * h, ytmp, p, K[s])


@njit(cache=True, inline="always", error_model="numpy")
def _separation(y):
    return np.sqrt((y[0] - y[6]) ** 2 + (y[1] - y[7]) ** 2 + (y[2] - y[8]) ** 2)


@njit(cache=True, inline="always", error_model="numpy")
def _dense_eval(F, y_old, x, out):
    # DOP853 dense output (Hairer's CONTD8): Horner in alternating x and 1 - x,
    # unrolled so the component loop vectorises
    n = y_old.size
    x1 = 1.0 - x
    for i in range(n):
        acc = F[6, i] * x
        acc = (acc + F[5, i]) * x1
        acc = (acc + F[4, i]) * x
        acc = (acc + F[3, i]) * x1
        acc = (acc + F[2, i]) * x
        acc = (acc + F[1, i]) * x1
        acc = (acc + F[0, i]) * x
        out[i] = acc + y_old[i]


@njit(cache=True, error_model="numpy")
def integrate(model, y0, p, t_eval, rtol, atol, contact, max_steps, out):
    """Integrate ``y' = rhs(t, y, p)`` from ``t_eval[0]``, sampling at ``t_eval``.

    Parameters
    ----------
    model : int
        Model code (:data:`coulomb_tether.dynamics.equations.MODELS`).
    y0 : float64[:]
    p : float64[:]
        Parameters passed through to ``rhs``.
    t_eval : float64[:]
        Increasing sample times; integration runs from the first to the last.
    rtol, atol : float
        Tolerances (mixed error test per component, as in SciPy).
    contact : float
        Collision distance for ``|y[0:3] - y[6:9]|`` (0 disables the check).
    max_steps : int
    out : float64[:, :]
        (len(t_eval), n) array that receives the samples.

    Returns
    -------
    (status, t_stop, n_steps)
    """
    n = y0.size
    K = np.empty((16, n))
    F = np.empty((7, n))
    y = y0.copy()
    y_new = np.empty(n)
    ytmp = np.empty(n)
    e5v = np.empty(n)
    e3v = np.empty(n)
    t = t_eval[0]
    t_end = t_eval[-1]
    for i in range(n):
        out[0, i] = y0[i]
    if t_end <= t:
        return 0, t, 0
    rhs(model, t, y, p, K[0])
    # initial step (Hairer, Norsett & Wanner, II.4)
    d0 = 0.0
    d1 = 0.0
    for i in range(n):
        sc = atol + abs(y[i]) * rtol
        d0 += (y[i] / sc) ** 2
        d1 += (K[0, i] / sc) ** 2
    d0 = np.sqrt(d0 / n)
    d1 = np.sqrt(d1 / n)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, t_end - t)
    for i in range(n):
        ytmp[i] = y[i] + h0 * K[0, i]
    rhs(model, t + h0, ytmp, p, K[1])
    d2 = 0.0
    for i in range(n):
        sc = atol + abs(y[i]) * rtol
        d2 += ((K[1, i] - K[0, i]) / sc) ** 2
    d2 = np.sqrt(d2 / n) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    h = min(100 * h0, h1, t_end - t)

    k_next = 1
    n_samples = t_eval.size
    steps = 0
    rejected = False
    while t < t_end:
        if steps >= max_steps:
            return 4, t, steps
        h_min = 10.0 * np.abs(np.nextafter(t, np.inf) - t)
        if h < h_min:
            return 3, t, steps
        if t + h > t_end:
            h = t_end - t
        # stages 1..11, then y_new, then f_new into K[12]
        for s in range(1, _NS):
            _stage(model, t, y, h, p, K, s, A, C, ytmp)
        for i in range(n):
            y_new[i] = 0.0
        for j in range(_NS):
            b = B[j]
            if b != 0.0:
                for i in range(n):
                    y_new[i] += b * K[j, i]
        for i in range(n):
            y_new[i] = y[i] + h * y_new[i]
        t_new = t + h
        rhs(model, t_new, y_new, p, K[_NS])
        for i in range(n):
            e5v[i] = 0.0
            e3v[i] = 0.0
        for j in range(_NS + 1):
            a5 = E5[j]
            a3 = E3[j]
            if a5 != 0.0 or a3 != 0.0:
                for i in range(n):
                    e5v[i] += a5 * K[j, i]
                    e3v[i] += a3 * K[j, i]
        err5 = 0.0
        err3 = 0.0
        for i in range(n):
            sc = atol + max(abs(y[i]), abs(y_new[i])) * rtol
            err5 += (e5v[i] / sc) ** 2
            err3 += (e3v[i] / sc) ** 2
        if err5 == 0.0 and err3 == 0.0:
            err = 0.0
        else:
            err = abs(h) * err5 / np.sqrt((err5 + 0.01 * err3) * n)
        if not np.isfinite(err):
            err = 1e300
        if err >= 1.0:
            h *= max(MIN_FACTOR, SAFETY * err ** (-1.0 / 8.0))
            rejected = True
            continue
        steps += 1
        # non-finite state
        for i in range(n):
            if not np.isfinite(y_new[i]):
                return 2, t_new, steps
        need_dense = k_next < n_samples and t_eval[k_next] <= t_new
        sep_new = _separation(y_new) if contact > 0.0 else 1.0
        hit = contact > 0.0 and sep_new < contact
        if need_dense or hit:
            for s in range(_NS + 1, 16):
                _stage(model, t, y, h, p, K, s, A, C, ytmp)
            for i in range(n):
                dy = y_new[i] - y[i]
                F[0, i] = dy
                F[1, i] = h * K[0, i] - dy
                F[2, i] = 2.0 * dy - h * (K[_NS, i] + K[0, i])
            for r in range(4):
                for i in range(n):
                    F[3 + r, i] = 0.0
                for j in range(16):
                    d = D[r, j]
                    if d != 0.0:
                        for i in range(n):
                            F[3 + r, i] += d * K[j, i]
                for i in range(n):
                    F[3 + r, i] *= h
        if hit:
            # bisect the dense interpolant for the first crossing of the contact distance
            lo, hi = 0.0, 1.0
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                _dense_eval(F, y, mid, ytmp)
                if _separation(ytmp) < contact:
                    hi = mid
                else:
                    lo = mid
            t_hit = t + hi * h
            while k_next < n_samples and t_eval[k_next] <= t_hit:
                _dense_eval(F, y, (t_eval[k_next] - t) / h, out[k_next])
                k_next += 1
            return 1, t_hit, steps
        while k_next < n_samples and t_eval[k_next] <= t_new:
            if t_eval[k_next] == t_new:
                for i in range(n):
                    out[k_next, i] = y_new[i]
            else:
                _dense_eval(F, y, (t_eval[k_next] - t) / h, out[k_next])
            k_next += 1
        # accept
        if err == 0.0:
            factor = MAX_FACTOR
        else:
            factor = min(MAX_FACTOR, SAFETY * err ** (-1.0 / 8.0))
        if rejected:
            factor = min(1.0, factor)
        rejected = False
        t = t_new
        for i in range(n):
            y[i] = y_new[i]
            K[0, i] = K[_NS, i]
        h *= factor
    return 0, t, steps


@njit(cache=True, parallel=True, error_model="numpy")
def integrate_many(model, Y0, P, t_eval, rtol, atol, contact, max_steps, out, status,
                   t_stop, n_steps):
    """Run :func:`integrate` for each row of ``Y0`` and ``P`` in parallel.

    ``out`` is (runs, len(t_eval), n); ``status``, ``t_stop``, ``n_steps`` are (runs,).
    Each run is independent, so the result does not depend on the thread count.
    """
    for k in prange(Y0.shape[0]):
        s, ts, ns = integrate(model, Y0[k], P[k], t_eval, rtol, atol, contact[k],
                              max_steps, out[k])
        status[k] = s
        t_stop[k] = ts
        n_steps[k] = ns
