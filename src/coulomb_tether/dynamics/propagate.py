"""Propagation of the nonlinear equations, with an explicit failure policy.

A run that fails raises a :class:`~coulomb_tether.errors.PhysicalEvent` subclass with
the time (s) it happened: collision (separation below the sum of the radii),
non-finite state, or the integrator's own failure message.
"""

import warnings

import numpy as np
from ..errors import CollisionError, IntegrationError, NonFiniteStateError
from . import engine as _engine
from .equations import MODELS, rhs, to_inertial, to_relative

ENGINES = ("numba", "scipy", "heyoka")
MAX_STEPS = 10_000_000


def propagate(problem, *, engine="numba", rtol=None, atol=None, dynamics=None):
    """Integrate the nonlinear model of ``problem``; states at ``problem.tau``.

    Parameters
    ----------
    problem : coulomb_tether.dynamics.problem.Problem
    engine : {"numba", "scipy", "heyoka"}
        ``"numba"``: the compiled engine (:mod:`coulomb_tether.dynamics.engine`: the
        Taylor series for the relative form, Verner's 9(8) pair for the inertial form
        and tolerances looser than ``taylor.RTOL_MAX``);
        ``"scipy"``:
        :func:`scipy.integrate.solve_ivp` (DOP853) on the same compiled right-hand side,
        an independent integrator (its own method, step control and dense output) but
        not an independent model; ``"heyoka"``: the optional Taylor
        integrator
        (:mod:`coulomb_tether.dynamics.heyoka_peer`), falling back to ``"numba"`` with a
        warning when heyoka is not installed.
    rtol, atol : float, optional
        Override the problem's tolerances (nondimensional state).
    dynamics : {"relative", "inertial"}, optional
        Override the formulation.

    Returns
    -------
    numpy.ndarray (samples, 12)
        Relative-form states ``[rho1, rho1', rho2, rho2']`` in units of L0 and tau.

    Raises
    ------
    PhysicalEvent
        Collision, non-finite state or integrator failure, with the time (s).
    """
    if engine == "scipy":
        return propagate_scipy(problem, rtol=rtol, atol=atol, dynamics=dynamics)
    if engine == "heyoka":
        from . import heyoka_peer

        if not heyoka_peer.available():
            warnings.warn("engine='heyoka' needs the optional heyoka package "
                          "(pip install 'coulomb-tether[bench]'); using the compiled "
                          "Verner 9(8) engine instead", RuntimeWarning, stacklevel=3)
        elif not heyoka_peer.supports(problem):
            raise ValueError("engine = 'heyoka': covers charge control without "
                             "thrusters, perturbations or plasma; use engine='numba'")
        else:
            y, outcome = heyoka_peer.propagate(problem)
            if y.shape[0] != problem.tau.size or not np.isfinite(y).all():
                raise IntegrationError(problem.tau[min(y.shape[0], problem.tau.size) - 1]
                                       / problem.omega, f"heyoka stopped: {outcome}")
            return y
    elif engine != "numba":
        raise ValueError(f"engine = {engine!r}: expected one of {ENGINES}")
    dynamics = dynamics or problem.dynamics
    rtol = problem.rtol if rtol is None else rtol
    atol = problem.atol if atol is None else atol
    y0 = problem.y0 if dynamics == "relative" else to_inertial(0.0, problem.y0, problem.rn)
    contact = (problem.radii[0] + problem.radii[1]) / problem.l0
    out = np.empty((problem.tau.size, 12))
    tau = problem.tau
    # restart the integrator at the profile's corners and transition edges, so that a
    # long step cannot stride over a short tanh transition unseen
    edges = [tau[0]] + [b for b in problem.profile_breaks() if tau[0] < b < tau[-1]] + [tau[-1]]
    y = y0
    for a, b in zip(edges[:-1], edges[1:]):
        last = b == edges[-1]
        sel = np.flatnonzero((tau >= a) & ((tau <= b) if last else (tau < b)))
        t_seg = np.concatenate([[a], tau[sel][tau[sel] > a], [] if last else [b]])
        seg = np.empty((t_seg.size, 12))
        status, t_stop, _ = _engine.integrate(MODELS[dynamics], y, problem.p, t_seg, rtol,
                                              atol, contact, MAX_STEPS, seg)
        raise_status(status, t_stop / problem.omega, contact * problem.l0)
        first = 0 if (sel.size and tau[sel[0]] == a) else 1
        out[sel] = seg[first:first + sel.size]
        y = seg[-1].copy()
    if dynamics == "inertial":
        out = to_relative(problem.tau, out, problem.rn)
    return out


def integrator_name(problem, engine="numba", dynamics=None):
    """What integrates the nonlinear model of ``problem`` with ``engine``, in words (the
    dataset's ``integrator`` attribute): the engine's rule
    (:func:`~coulomb_tether.dynamics.engine.uses_series`) for ``"numba"``."""
    if engine == "scipy":
        return "scipy.integrate.solve_ivp, DOP853"
    if engine == "heyoka":
        from . import heyoka_peer

        if heyoka_peer.available():
            return "heyoka Taylor integrator"
    dynamics = dynamics or problem.dynamics
    if _engine.uses_series(MODELS[dynamics], problem.rtol):
        from .taylor import order

        return f"Taylor series of order {order(problem.rtol)}, Jorba-Zou step"
    return "Verner 9(8) Runge-Kutta pair, 8th-order interpolant"


def raise_status(status, t_stop, contact_m):
    """Raise the :class:`PhysicalEvent` of an engine status code (0 returns).

    Parameters
    ----------
    status : int
        Engine status (:data:`coulomb_tether.dynamics.engine.STATUS`).
    t_stop : float, s
        Time at which the run stopped.
    contact_m : float, m
        Collision distance r1 + r2, quoted in the message.
    """
    if status == 0:
        return
    if status == 1:
        raise CollisionError(t_stop, f"separation fell to r1 + r2 = {contact_m:g} m")
    if status == 2:
        raise NonFiniteStateError(t_stop, "the state became NaN or infinite")
    raise IntegrationError(t_stop, _engine.STATUS[int(status)])


def propagate_scipy(problem, *, rtol=None, atol=None, dynamics=None, method="DOP853"):
    """Integrate ``problem`` with :func:`scipy.integrate.solve_ivp`.

    It calls the engine's compiled right-hand side (:func:`.equations.rhs`), so it
    checks the integrator (step control, dense output, event location), not the model.

    Parameters
    ----------
    problem : coulomb_tether.dynamics.problem.Problem
    rtol, atol : float, optional
        Override the problem's tolerances (nondimensional state).
    dynamics : {"relative", "inertial"}, optional
        Override the formulation.
    method : str
        solve_ivp method.

    Returns
    -------
    numpy.ndarray (samples, 12)
        Relative-form states ``[rho1, rho1', rho2, rho2']`` at ``problem.tau``
        (inertial runs are converted back).
    """
    from scipy.integrate import solve_ivp

    dynamics = dynamics or problem.dynamics
    rtol = problem.rtol if rtol is None else rtol
    atol = problem.atol if atol is None else atol
    model = MODELS[dynamics]
    p = problem.p
    y0 = problem.y0 if dynamics == "relative" else to_inertial(0.0, problem.y0, problem.rn)
    contact = (problem.radii[0] + problem.radii[1]) / problem.l0

    def fun(t, y):
        dy = np.empty(12)
        rhs(model, t, y, p, dy)
        return dy

    def collision(t, y):
        return np.sqrt((y[0] - y[6]) ** 2 + (y[1] - y[7]) ** 2 + (y[2] - y[8]) ** 2) - contact

    collision.terminal = True
    collision.direction = -1
    sol = solve_ivp(fun, (problem.tau[0], problem.tau[-1]), y0, method=method,
                    t_eval=problem.tau, rtol=rtol, atol=atol, events=collision)
    if sol.status == 1:
        raise CollisionError(sol.t_events[0][0] / problem.omega,
                             f"separation fell to r1 + r2 = {contact * problem.l0:g} m")
    if sol.status != 0:
        t_fail = (sol.t[-1] if sol.t.size else 0.0) / problem.omega
        raise IntegrationError(t_fail, sol.message)
    y = sol.y.T
    bad = ~np.isfinite(y).all(axis=1)
    if bad.any():
        raise NonFiniteStateError(problem.tau[np.argmax(bad)] / problem.omega,
                                  "the state became NaN or infinite")
    if dynamics == "inertial":
        y = to_relative(problem.tau, y, problem.rn)
    return y
