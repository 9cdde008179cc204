"""Propagation of the linearised models: the compiled engine, or the matrix exponential."""

import numpy as np

from numba import njit

from ..profiles import reference_state
from . import engine as _engine
from . import layout as P
from .equations import MODELS, linear_params
from .ltv import ltv_inputs, ltv_params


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
        ``"engine"``: the same compiled engine as the nonlinear model;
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


def linear_inputs(problem, x, da=None):
    """The applied inputs (m per tau^2), charge product (C^2) and saturation flags.

    The same compiled law as the model's right-hand side
    (:func:`coulomb_tether.dynamics.ltv.ltv_inputs`): the thrusts ``K x``, the charge
    from the controller's own law with its compensation and limit.

    Parameters
    ----------
    problem : coulomb_tether.dynamics.problem.Problem
    x : numpy.ndarray (k, 6)
        Linear-model states at ``problem.tau``.
    da : array (3,), optional
        The disturbance of :func:`propagate_time_varying` (does not change the inputs).

    Returns
    -------
    u : numpy.ndarray (k, m)
    Q : numpy.ndarray (k,), C^2
    saturated : numpy.ndarray (k,)
        1.0 where the charge limit clipped the command.
    """
    p = ltv_params(problem, da)
    k = x.shape[0]
    u = np.empty((k, len(problem.config.inputs)))
    Q, sat = np.empty(k), np.empty(k)
    _inputs_many(problem.tau, np.ascontiguousarray(x[:, :6], dtype=float), p, u, Q, sat)
    return u, Q * problem.q0, sat


@njit(cache=True, error_model="numpy")
def _inputs_many(tau, x, p, u, Q, sat):
    for i in range(tau.size):
        Q[i], s = ltv_inputs(tau[i], x[i], p, u[i])
        sat[i] = 1.0 if s else 0.0


def propagate_time_varying(problem, x0, da=None):
    """Propagate the linear model about ``L_ref(t)``, with the charge limit.

    ``x' = A0(tau) x + B(tau) u + d(tau) + E(tau) a_rel(tau)`` with the inputs of
    :func:`linear_inputs` (:mod:`coulomb_tether.dynamics.ltv`), through the same
    compiled engine as the nonlinear model. A ramp's rate jumps at its corners:
    ``L''_ref`` is an impulse there, which moves ``dL' = L' - L'_ref`` by the jump
    while ``L'`` stays continuous; the integration restarts at each corner (and at the
    edges of a smooth profile's transitions) and applies the jump.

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
    from ..errors import IntegrationError

    p = ltv_params(problem, da)
    tau = problem.tau
    edges = [tau[0]] + [b for b in problem.profile_breaks() if tau[0] < b < tau[-1]] + [tau[-1]]
    out = np.empty((tau.size, 6))
    x = np.asarray(x0, dtype=float).copy()
    i_rate = problem.config.states.index("dL'")
    for a, b in zip(edges[:-1], edges[1:]):
        last = b == edges[-1]
        sel = np.flatnonzero((tau >= a) & ((tau <= b) if last else (tau < b)))
        t_seg = np.concatenate([[a], tau[sel][tau[sel] > a], [] if last else [b]])
        seg = np.empty((t_seg.size, 6))
        status, t_stop, _ = _engine.integrate(MODELS["ltv"], x, p, t_seg, problem.rtol,
                                              problem.atol, 0.0, 10_000_000, seg)
        if status != 0:
            raise IntegrationError(t_stop / problem.omega,
                                   f"linear model: {_engine.STATUS[int(status)]}")
        first = 0 if (sel.size and tau[sel[0]] == a) else 1
        out[sel] = seg[first:first + sel.size]
        x = seg[-1].copy()
        if not last:
            # the jump of L'_ref across the edge (zero at a smooth profile's edges)
            x[i_rate] += (_rate(b, p, -1) - _rate(b, p, +1)) * problem.l0
    return out


def _rate(tau, p, side):
    """``L'_ref`` just before (``side = -1``) or after (``+1``) ``tau`` (L0 per tau)."""
    return reference_state(tau + side * 1e-9 * max(1.0, abs(tau)), p)[1]
