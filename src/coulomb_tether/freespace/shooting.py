"""The dissertation's solver (Section 3.3): Newton shooting on ``(V, t0)``.

The residuals are the final separation and velocity; Eq. 3.8 and its sensitivity
equations are integrated with ``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-12). The
unknowns are ``(ln A, t0)`` with ``A = r1 r2 V^2 / (k_c mu)``. Newton starts from
Eqs. 3.10-3.11 (a neighbour's solution in a map) and is continued by homotopy in the
final separation (Fig. 3.4) when it fails.
"""

import math

import numpy as np
from scipy.integrate import solve_ivp

from .force import coef_to_voltage, force_shape, relative_motion
from .problem import check_params, craft_doc


def _constant_force_coef(d0, d1, duration, inv_lam, yukawa):
    """``A`` that moves the craft ``d0 -> d1`` in ``duration`` under the force frozen at
    ``d1``, pushing for half the time and braking for the other half."""
    return 4.0 * abs(d1 - d0) / (duration * duration * force_shape(d1, inv_lam, yukawa))


@craft_doc
def initial_guess(d0, d1, duration, *, m1, m2, r1, r2, debye_length,
                  screening="dissertation"):
    """Initial guess of Eqs. 3.10-3.11 (with Eq. 3.11 corrected dimensionally).

    Parameters
    ----------
    d0 : float, m
        Initial separation.
    d1 : float, m
        Final separation.
    duration : float, s
        Manoeuvre time ``t_max``.
    {craft}

    Returns
    -------
    (float, V; float, s)
        ``(V, t0)`` with ``t0 = t_max / 2`` (Eq. 3.10) and ``V^2 = V1 V2`` from constant
        force at the final separation: ``V1 V2 = 4 m1 (x1_bar - x1) k_c d_bar^2 /
        (r1 r2 t_max^2 S(d_bar/lambda_d))`` with ``m1 (x1_bar - x1) = mu (d_bar - d)``
        and ``S`` the screening factor (``exp(-d_bar/lambda_d)`` in Eq. 3.11). As
        printed, Eq. 3.11 has ``t_max^2`` in the numerator and no mass, which is not a
        voltage squared.
    """
    mu, inv_lam, yukawa = check_params(m1, m2, r1, r2, debye_length, screening)
    a_coef = _constant_force_coef(d0, d1, duration, inv_lam, yukawa)
    return coef_to_voltage(a_coef, mu, r1, r2), 0.5 * duration


def _integrate_shot(a_coef, t0, T, d0, contact, inv_lam, yukawa, rtol):
    """Integrate Eq. 3.8 (relative form) and its sensitivities to ``(ln A, t0)``.

    Returns ``(state, d_switch, message)``: ``state = [d, v, d_a, v_a, d_t, v_t]`` at
    ``T`` and the separation at ``t0``, or ``None, nan, why`` on failure.
    """
    def hit(_t, y, *_args):  # solve_ivp passes the RHS's args to events too
        return y[0] - contact

    hit.terminal = True
    atol = rtol * d0
    s1 = solve_ivp(relative_motion, (0.0, t0), [d0, 0.0, 0.0, 0.0], method="DOP853",
                   rtol=rtol, atol=atol, args=(a_coef, inv_lam, yukawa))
    if not s1.success:
        return None, math.nan, f"integration failed in the repulsive phase: {s1.message}"
    y = s1.y[:, -1]
    # moving the switch moves the force jump 2 A f(d): the t0-sensitivity starts there
    y2 = [*y, 0.0, 2.0 * a_coef * force_shape(y[0], inv_lam, yukawa)]
    s2 = solve_ivp(relative_motion, (t0, T), y2, method="DOP853", rtol=rtol, atol=atol,
                   events=hit, args=(-a_coef, inv_lam, yukawa))
    if s2.status == 1:
        return None, math.nan, f"the craft collide at t = {s2.t_events[0][0]:.6g} s"
    if not s2.success:
        return None, math.nan, f"integration failed in the attractive phase: {s2.message}"
    return s2.y[:, -1], float(y[0]), ""


def _newton(d0, d1, T, guess, contact, inv_lam, yukawa, rtol=1e-12, maxiter=40):
    """Newton on ``(ln A, t0)`` from ``guess = (A, t0)``.

    Returns ``(A, t0, d_switch, ok, message, iterations)``.
    """
    la, t0 = math.log(guess[0]), float(guess[1])
    scale = d1 - d0

    def residual(state):
        r = np.array([(state[0] - d1) / scale, state[1] * T / scale])
        return r, np.max(np.abs(r))

    state, d_sw, msg = _integrate_shot(math.exp(la), t0, T, d0, contact, inv_lam, yukawa,
                                       rtol)
    if state is None:
        return math.nan, math.nan, math.nan, False, msg, 1
    res, res_norm = residual(state)
    for it in range(1, maxiter + 1):
        jac = np.array([[state[2], state[4]], [state[3] * T, state[5] * T]]) / scale
        try:
            step = -np.linalg.solve(jac, res)
        except np.linalg.LinAlgError:
            return math.nan, math.nan, math.nan, False, "singular Jacobian", it
        # damped step: bounded change of ln A, t0 kept inside (0, T); backtrack on
        # failure (collision, non-decrease)
        lam = min(1.0, 2.0 / max(abs(step[0]), 1e-300))
        accepted = False
        for _ in range(30):
            la_new = la + lam * step[0]
            t0_new = t0 + lam * step[1]
            if 0.0 < t0_new < T:
                st, ds_new, _msg = _integrate_shot(math.exp(la_new), t0_new, T, d0, contact,
                                                   inv_lam, yukawa, rtol)
                if st is not None:
                    r_new, n_new = residual(st)
                    if n_new < res_norm or n_new < 1e-10:
                        accepted = True
                        break
            lam *= 0.5
        if not accepted:
            if res_norm < 1e-9:
                return math.exp(la), t0, d_sw, True, "converged", it
            return math.nan, math.nan, math.nan, False, "Newton line search failed", it
        small = abs(la_new - la) < 1e-12 and abs(t0_new - t0) < 1e-12 * T
        la, t0, state, d_sw, res, res_norm = la_new, t0_new, st, ds_new, r_new, n_new
        if small or res_norm < 1e-13:
            return math.exp(la), t0, d_sw, True, "converged", it
    if res_norm < 1e-9:
        return math.exp(la), t0, d_sw, True, "converged", maxiter
    return (math.nan, math.nan, math.nan, False,
            f"Newton did not converge in {maxiter} iterations", maxiter)


def _homotopy(d0, d1, T, contact, inv_lam, yukawa, max_steps=200, max_iters=600):
    """Homotopy in the final separation (Fig. 3.4), from a small first increment where
    the constant-force guess of Eq. 3.11 is good.

    Returns ``(A, t0, d_switch, ok, message, iterations)``.
    """
    def guess(d):
        return _constant_force_coef(d0, d, T, inv_lam, yukawa), 0.5 * T

    iters = 0
    dd = min(0.05 * (d1 - d0), 0.01 * d0)
    while True:
        a, t0, _, ok, msg, n = _newton(d0, d0 + dd, T, guess(d0 + dd), contact, inv_lam,
                                       yukawa)
        iters += n
        if ok:
            break
        dd *= 0.1
        if dd < 1e-6 * d0:
            return math.nan, math.nan, math.nan, False, f"no start for the homotopy: {msg}", \
                iters
    cur, sol = d0 + dd, (a, t0)
    step = 0.25 * (d1 - cur)
    steps = 0
    prev = None  # the converged point before ``cur``: (d, ln A, t0), for a secant predictor
    while True:
        steps += 1
        if steps > max_steps or iters > max_iters:
            return math.nan, math.nan, math.nan, False, "homotopy exceeded its step " \
                f"budget at d = {cur:.6g} m (ill-conditioned shooting)", iters
        nxt = min(d1, cur + step)
        if prev is not None:
            # secant predictor in (ln A, t0) along the final separation
            w = (nxt - cur) / (cur - prev[0])
            pred = (math.exp(math.log(sol[0]) + w * (math.log(sol[0]) - prev[1])),
                    sol[1] + w * (sol[1] - prev[2]))
            if not 0.0 < pred[1] < T:
                pred = (pred[0], sol[1])
        else:
            # A scaled as the constant-force law of Eq. 3.11 (corrected)
            pred = (sol[0] * guess(nxt)[0] / guess(cur)[0], sol[1])
        a, t0, d_sw, ok, msg, n = _newton(d0, nxt, T, pred, contact, inv_lam, yukawa)
        iters += n
        if ok:
            if nxt == d1:
                return a, t0, d_sw, True, "converged", iters
            prev = (cur, math.log(sol[0]), sol[1])
            cur, sol = nxt, (a, t0)
            step *= 1.5
        else:
            step *= 0.3
            if step < 1e-9 * d1:
                return math.nan, math.nan, math.nan, False, \
                    f"homotopy stalled at d = {cur:.6g} m: {msg}", iters


def shoot(d0, d1, T, contact, inv_lam, yukawa, start=None):
    """Shooting solution of ``d0 -> d1`` in ``T``: Newton from ``start``, then from
    Eq. 3.11, then the homotopy of Fig. 3.4 if both fail.

    Parameters
    ----------
    d0, d1 : float, m
        Initial and final separations (``d1 > d0``).
    T : float, s
        Manoeuvre time.
    contact : float, m
        ``r1 + r2``: the shot fails if the craft touch.
    inv_lam : float, 1/m
        ``1 / lambda_d`` (0 in vacuum).
    yukawa : bool
        The screening law.
    start : (float, m^3/s^2; float, s), optional
        A first ``(A, t0)``, e.g. a converged neighbour in a map.

    Returns
    -------
    tuple
        ``(A, t0, d_switch, ok, message, iterations)`` in m^3/s^2, s, m.
    """
    starts = [(_constant_force_coef(d0, d1, T, inv_lam, yukawa), 0.5 * T)]
    if start is not None:
        starts.insert(0, start)
    iters = 0
    for guess in starts:
        *sol, ok, msg, n = _newton(d0, d1, T, guess, contact, inv_lam, yukawa)
        iters += n
        if ok:
            return (*sol, ok, msg, iters)
    *sol, ok, msg, n = _homotopy(d0, d1, T, contact, inv_lam, yukawa)
    return (*sol, ok, msg, iters + n)
