"""Propagation of the linearised models: the compiled engine, or the matrix exponential."""

import numpy as np

from . import engine as _engine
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
    return np.array([initial[f"{s[:-1]}_rate"] / w if s.endswith("'") else initial[s]
                     for s in problem.config.states])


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
