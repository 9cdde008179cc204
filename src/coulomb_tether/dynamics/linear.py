"""Propagation of the linearised models: the compiled engine, or the matrix exponential."""

import numpy as np

from ..control import commanded_charge, reference_charge
from ..profiles import reference_state
from ..screening import screening_factor
from . import engine as _engine
from . import layout as P
from .equations import MODELS, linear_params


def initial_state(problem, initial):
    """Linear-model state from [initial] (SI) values, in the configuration's order.

    The configuration declares its state names (``config.states``, e.g.
    ``("psi", "psi'", "dL", "dL'", "theta", "theta'")``); a name ending in ``'`` is
    the rate (per tau) of the deviation it names.

    Parameters
    ----------
    problem : coulomb_tether.dynamics.problem.Problem
        Gives the configuration's state names and Omega (rates become per tau).
    initial : dict
        The resolved [initial] table: deviations (m, rad) and rates (m/s, rad/s).
    """
    w = problem.omega
    x = np.array([initial[f"{s[:-1]}_rate"] / w if s.endswith("'") else initial[s]
                  for s in problem.config.states])
    # the [initial] rates are physical: a formation at rest while L_ref already moves
    # starts with dL' = L' - L'_ref = -L'_ref(0)
    x[problem.config.states.index("dL'")] -= reference_state(0.0, problem.p)[1] * problem.l0
    return x


def propagate_linear(A, x0, tau, *, method="engine", rtol=1e-12, atol=1e-14, omega=1.0):
    """Solve ``x' = A x`` from ``x(tau[0]) = x0``, sampled at ``tau``.

    Parameters
    ----------
    A : numpy.ndarray (n, n)
        State matrix in nondimensional time.
    x0 : numpy.ndarray (n,)
    tau : numpy.ndarray (k,)
        Increasing sample times, tau = Omega t.
    method : {"engine", "expm"}
        ``"engine"``: the same compiled DOP853 engine as the nonlinear model;
        ``"expm"``: the transition matrix ``expm(A dtau)`` applied step by step
        (uniform ``tau`` only), exact to rounding, used as the independent check.
    rtol, atol : float
        Engine tolerances.
    omega : float, rad/s
        The unit of ``tau`` (tau = omega t): a failure reports its time in seconds.

    Returns
    -------
    numpy.ndarray (k, n)
    """
    tau = np.asarray(tau, dtype=float)
    x0 = np.asarray(x0, dtype=float)
    if method == "expm":
        from scipy.linalg import expm

        steps = np.diff(tau)
        if steps.size and not np.allclose(steps, steps[0], rtol=1e-12, atol=0):
            raise ValueError("method='expm' needs uniformly spaced tau")
        out = np.empty((tau.size, x0.size))
        out[0] = x0
        if steps.size:
            phi = expm(A * steps[0])
            for k in range(1, tau.size):
                out[k] = phi @ out[k - 1]
        return out
    if method != "engine":
        raise ValueError(f"method = {method!r}: expected 'engine' or 'expm'")
    out = np.empty((tau.size, x0.size))
    status, t_stop, _ = _engine.integrate(MODELS["linear"], x0, linear_params(A), tau,
                                          rtol, atol, 0.0, 10_000_000, out)
    if status != 0:
        from ..errors import IntegrationError

        raise IntegrationError(t_stop / omega, f"linear model: {_engine.STATUS[int(status)]}")
    return out


def time_varying(problem):
    """True when the linear model must follow ``L_ref(t)`` or the charge limit.

    A constant reference without a charge limit is the constant-coefficient model,
    propagated by :func:`propagate_linear`; otherwise :func:`propagate_time_varying`.
    """
    p = problem.p
    return p[P.REF_KIND] != 0.0 or p[P.Q_MAX] != 0.0


def _model_at(problem, tau):
    """``(A0, B, K, d, E, lr, lrd, lrdd)`` of the linear model at ``tau``.

    The configuration's linear model about ``L_ref(tau)`` with its rate (Eq. 6.12,
    9.10, 9.18) and disturbance (Eq. 6.13, 9.19); with the feedforward reference
    charge (Eq. 8.11) the charge also supplies ``L''_ref`` (removing it from ``d``)
    and adds the gradient ``-2 L''_ref / L_ref`` of its ``1/L^2`` force to the dL
    equation. ``E`` maps a relative acceleration onto the state derivatives
    (:func:`coulomb_tether.perturbations.disturbance_input`). Lengths in m, time tau.
    """
    from ..perturbations import disturbance_input

    config, l0, p = problem.config, problem.l0, problem.p
    lr, lrd, lrdd = reference_state(tau, p)
    l, r, a = lr * l0, lrd * l0, lrdd * l0
    A0, B, K = (np.array(m, dtype=float) for m in config.linear_entries(l, problem.gains,
                                                                         rate=r))
    d = np.array(config.disturbance_entries(l, r, a), dtype=float)
    if p[P.FEEDFORWARD] != 0.0:
        i, j = config.states.index("dL'"), config.states.index("dL")
        d[i] += a
        A0[i, j] -= 2.0 * a / l
    return A0, B, K, d, disturbance_input(config, l), lr, lrd, lrdd


def _applied_inputs(problem, tau, x, B, K, lr, lrd, lrdd):
    """``(u, Q, saturated)``: the inputs the linear model applies at ``tau``.

    The thrusts are ``K x``; the charge input comes from the controller's own law
    (:func:`coulomb_tether.control.commanded_charge`, with its compensation and its
    limit) at ``L = L_ref + dL``, ``L' = L'_ref + dL'``: without a limit it equals the
    ``K x`` row of the model. ``Q`` is the charge product the craft carry (C^2).
    """
    config, l0, p = problem.config, problem.l0, problem.p
    u = K @ x
    dL, dLr = x[config.states.index("dL")], x[config.states.index("dL'")]
    Qn, saturated = commanded_charge(tau, lr + dL / l0, lrd + dLr / l0, p)
    f = 1.0
    if p[P.COMPENSATE] != 0.0 and p[P.INV_DEBYE] != 0.0:
        f = screening_factor(lr * p[P.INV_DEBYE], p[P.YUKAWA] != 0.0)
    dQ = Qn * f - reference_charge(lr, lrdd, p[P.Q_REF], p[P.FEEDFORWARD] != 0.0)
    # dQ / Q0 with lengths / L0 -> the charge input, m per tau^2 (u_Q = L0 dQ / (Q0 lr^2))
    u[0] = dQ * l0 / (lr * lr)
    return u, Qn * problem.q0, saturated


def linear_inputs(problem, x):
    """The applied inputs (m per tau^2), charge product (C^2) and saturation flags.

    Parameters
    ----------
    problem : coulomb_tether.dynamics.problem.Problem
    x : numpy.ndarray (k, 6)
        Linear-model states at ``problem.tau``.

    Returns
    -------
    u : numpy.ndarray (k, m)
    Q : numpy.ndarray (k,), C^2
    saturated : numpy.ndarray (k,)
        1.0 where the charge limit clipped the command.
    """
    k = x.shape[0]
    m = len(problem.config.inputs)
    u, Q, sat = np.empty((k, m)), np.empty(k), np.empty(k)
    for i, tau in enumerate(problem.tau):
        _, B, K, _, _, lr, lrd, lrdd = _model_at(problem, tau)
        u[i], Q[i], s = _applied_inputs(problem, tau, x[i], B, K, lr, lrd, lrdd)
        sat[i] = 1.0 if s else 0.0
    return u, Q, sat


def propagate_time_varying(problem, x0, da=None):
    """Propagate the linear model about ``L_ref(t)``, with the charge limit.

    ``x' = A0(tau) x + B(tau) u + d(tau) [+ E(tau) a_rel(tau)]`` with the inputs of
    :func:`linear_inputs`, integrated by :func:`scipy.integrate.solve_ivp` (DOP853).
    The model's coefficients change with the profile, and the charge limit makes it
    piecewise linear, so the constant-coefficient engine path does not apply.

    Parameters
    ----------
    problem : coulomb_tether.dynamics.problem.Problem
    x0 : numpy.ndarray (6,)
    da : array (3,), optional
        Relative inertial disturbance (m per tau^2), rotated into Hill axes as tau
        advances (solar radiation pressure).

    Returns
    -------
    numpy.ndarray (k, 6)
        States at ``problem.tau``.
    """
    from scipy.integrate import solve_ivp

    from ..errors import IntegrationError

    def fun(tau, x):
        A0, B, K, d, E, lr, lrd, lrdd = _model_at(problem, tau)
        u = _applied_inputs(problem, tau, x, B, K, lr, lrd, lrdd)[0]
        dx = A0 @ x + B @ u + d
        if da is not None:
            c, s = np.cos(tau), np.sin(tau)
            dx += E @ np.array([c * da[0] + s * da[1], -s * da[0] + c * da[1], da[2]])
        return dx

    tau = problem.tau
    p = problem.p
    # a ramp's rate jumps at its corners: L''_ref is an impulse there, which moves
    # dL' = L' - L'_ref by the jump while L' itself stays continuous. Integrate between
    # the corners and apply each jump (the nonlinear model needs no such step).
    corners = [c for c in ((p[P.REF_T0], p[P.REF_T1]) if p[P.REF_KIND] == 1.0 else ())
               if tau[0] < c < tau[-1]]
    edges = [tau[0], *corners, tau[-1]]
    out = np.empty((tau.size, len(x0)))
    x = np.asarray(x0, dtype=float).copy()
    i_rate = problem.config.states.index("dL'")
    for a, b in zip(edges[:-1], edges[1:]):
        last = b == edges[-1]
        sel = (tau >= a) & ((tau <= b) if last else (tau < b))
        # the segment's samples, and its end (where the next segment starts)
        t_eval = tau[sel] if last else np.append(tau[sel], b)
        sol = solve_ivp(fun, (a, b), x, method="DOP853", t_eval=t_eval,
                        rtol=max(problem.rtol, 1e-12), atol=1e-12)
        if sol.status != 0:
            t_fail = (sol.t[-1] if sol.t.size else a) / problem.omega
            raise IntegrationError(t_fail, f"linear model: {sol.message}")
        out[sel] = sol.y.T if last else sol.y.T[:-1]
        x = sol.y[:, -1].copy()
        if not last:
            before = profile_rate(b, p, side=-1)
            after = profile_rate(b, p, side=+1)
            x[i_rate] += (before - after) * problem.l0
    return out


def profile_rate(tau, p, side):
    """``L'_ref`` just before (``side = -1``) or after (``+1``) ``tau`` (L0 per tau)."""
    eps = 1e-9 * max(1.0, abs(tau))
    return reference_state(tau + side * eps, p)[1]
