"""Shared verification helpers for the configuration models (not a test module).

The nonlinear relative dynamics are evaluated in a linear model's own states through
the exact kinematics (``cartesian_from_spherical`` / ``second_derivative_from_cartesian``)
and the engine's Encke right-hand side, independently of the linear model.
"""

import mpmath
import numpy as np

from coulomb_tether.configurations.base import (cartesian_from_spherical,
                                                second_derivative_from_cartesian)
from coulomb_tether.dynamics.equations import rhs_relative
from coulomb_tether.dynamics.layout import PERTURB1, Q_REF, RN

#: finite-difference step (units of L0 for dL, rad for the angles). The fourth-order
#: stencil's truncation error (h^4 f^(5) / 30) and its round-off (eps |f| / h) meet
#: near 3e-4: the Jacobians come out to about 6e-12 in L0 units (1e-6 with the
#: second-order stencil and h = 1e-6 gave 1e-10, 1e-5 gave 2e-9).
FD_STEP = 3e-4
#: per-entry acceptance of a finite-difference Jacobian in L0 units, above the worst
#: error measured for the three configurations (6.4e-12 absolute on entries of size
#: 1-4): round-off and truncation of :data:`FD_STEP` only
FD_ATOL, FD_RTOL = 3e-11, 1e-11


def spherical_rhs(problem, x, p=None):
    """x' of the nonlinear model, in the configuration's linear states ``x`` (6,)."""
    cfg, l0 = problem.config, problem.l0
    p = problem.p if p is None else p
    m1, m2 = problem.masses
    M = m1 + m2
    col = dict(zip(cfg.states, x))
    a1, a2 = cfg.angles
    q = np.array([l0 + col["dL"], col[a1], col[a2]])
    qd = np.array([col["dL'"], col[f"{a1}'"], col[f"{a2}'"]])
    r, rd = cartesian_from_spherical(cfg, q, qd)
    y = np.concatenate([m2 / M * r, m2 / M * rd, -m1 / M * r, -m1 / M * rd]) / l0
    dy = np.empty(12)
    rhs_relative(0.0, y, p, dy)
    rdd = (dy[3:6] - dy[9:12]) * l0
    qdd = second_derivative_from_cartesian(cfg, q, qd, rdd)
    acc = {"dL": qdd[0], a1: qdd[1], a2: qdd[2]}
    return np.array([acc[s[:-1]] if s.endswith("'") else col[f"{s}'"] for s in cfg.states])


def _derivative(f, h):
    """Fourth-order central difference of ``f(t)`` at t = 0 with step ``h``."""
    return (8.0 * (f(h) - f(-h)) - (f(2.0 * h) - f(-2.0 * h))) / (12.0 * h)


def assert_unit_vector_derivatives(config, a, b):
    """Check ``config.unit_vector_derivatives`` at (a, b) rad by finite differences.

    Fourth-order stencil, h = 1e-3: measured 5e-14 (the second-order one with
    h = 1e-5 reached only 1.6e-11); the components are of order 1.
    """
    h = 1e-3
    d = config.unit_vector_derivatives(a, b)
    for k, (i, da, db) in enumerate([(0, h, 0), (0, 0, h), (1, h, 0), (1, 0, h), (2, 0, h)]):
        fd = _derivative(lambda t: np.asarray(config.unit_vector_derivatives(
            a + t * da / h, b + t * db / h)[i]), h)
        np.testing.assert_allclose(d[k + 1], fd, rtol=0, atol=1e-12, err_msg=str(k))


def state_scale(problem):
    """Units of the linear states: L0 for dL and dL', 1 for the angles (6,)."""
    return np.array([problem.l0 if s.startswith("dL") else 1.0
                     for s in problem.config.states])


def state_jacobian(problem, p=None):
    """Finite-difference Jacobian of :func:`spherical_rhs` at the reference."""
    D = state_scale(problem)
    J = np.empty((6, 6))
    for j in range(6):
        e = np.zeros(6)
        e[j] = 1.0
        J[:, j] = _derivative(lambda t: spherical_rhs(problem, t * e, p), FD_STEP * D[j])
    return J


def input_jacobian(problem):
    """Jacobian of the open-loop nonlinear model w.r.t. the linear model's inputs.

    ``u_Q`` (metres per tau^2, u_Q = L_ref dQ / Q0) perturbs the controller's charge
    product p[Q_REF]; a thrust input ``u_Fi`` (metres per tau^2) is applied as a relative
    acceleration along the reference body axis b_i through the engine's perturbation
    slot of craft 1 (at tau = 0 inertial, Hill and reference body axes coincide).
    """
    cfg, l0 = problem.config, problem.l0
    lin = cfg.linear_model(l0, problem.gains)
    p0 = problem.p.copy()
    p0[4:6] = 0.0            # open loop: no charge feedback ...
    p0[9] = 0.0              # ... and no thrust feedback
    body = cfg.dcm(0.0, 0.0)
    x0 = np.zeros(6)

    def perturbed(name, u):
        pp = p0.copy()
        if name == "u_Q":
            pp[Q_REF] += u / l0
        else:
            pp[PERTURB1:PERTURB1 + 3] = body[int(name[-1]) - 1] * u / l0
        return spherical_rhs(problem, x0, pp)

    cols = [_derivative(lambda u: perturbed(name, u), FD_STEP * l0) for name in lin.inputs]
    return np.column_stack(cols), p0


def tidal_allowance(problem):
    """Bound on |Jacobian - Hill model| per entry, L0 units, from finite Rn.

    The linear models are the Hill (Clohessy-Wiltshire) limit. At a finite chief radius
    the pair's differential gravity has a second-order part 3 (m2 - m1)/M L^2 / R
    along the radial direction (expansion of mu/r^2 about R); its derivative along any
    state is at most 6 |m2 - m1|/M L/R (measured: 6.00 radial, 4.5 and 1.5 for the
    thruster configurations). Equal masses cancel it; the third order is (L/R)^2.
    """
    m1, m2 = problem.masses
    return 6.0 * abs(m2 - m1) / (m1 + m2) / problem.p[RN] + 1.0 / problem.p[RN] ** 2


def assert_jacobian_close(J, A, problem, allowance=0.0, rows=None, cols=None):
    """Assert ``J`` equals the model matrix ``A`` entry by entry, in L0 units.

    Each entry must satisfy ``|J - A| <= FD_ATOL + FD_RTOL |A| + allowance``;
    ``rows``/``cols`` are the unit scales (default: :func:`state_scale`).
    """
    D = state_scale(problem)
    rows = D if rows is None else rows
    cols = D if cols is None else cols
    Jn = J / rows[:, None] * cols[None, :]
    An = A / rows[:, None] * cols[None, :]
    bound = FD_ATOL + FD_RTOL * np.abs(An) + allowance
    bad = np.abs(Jn - An) > bound
    assert not bad.any(), (f"entries {np.argwhere(bad).tolist()}: |J - A| = "
                           f"{np.abs(Jn - An)[bad]} > {np.broadcast_to(bound, An.shape)[bad]}")


def reference_residual(problem):
    """x' of the nonlinear model at the reference, from the exact two-body law.

    Both craft at rest in the Hill frame on the reference line: centrifugal
    ``(x, y, 0)`` plus differential gravity ``-rho + (1 - (R/r)^3) r`` with
    ``r = (R + x, y, z)``, in 40-digit arithmetic (no Encke bracket, no expansion),
    plus the Coulomb acceleration ``Q_ref u`` (units L0 Omega^2). What remains is the tidal imbalance that the
    linearised Q_ref leaves, in the linear states' units.
    """
    cfg, l0 = problem.config, problem.l0
    m1, m2 = problem.masses
    M = m1 + m2
    r, _ = cartesian_from_spherical(cfg, np.array([l0, 0.0, 0.0]), np.zeros(3))
    u = r / l0
    with mpmath.workdps(40):
        Rn = mpmath.mpf(problem.p[RN])

        def acceleration(rho):
            x, y, z = (mpmath.mpf(v) for v in rho)
            rx = Rn + x
            k = 1 - Rn**3 / mpmath.power(rx * rx + y * y + z * z, 1.5)
            return [k * rx, k * y, -z + k * z]

        a1 = acceleration(m2 / M * u)
        a2 = acceleration(-m1 / M * u)
        rel = [a1[i] - a2[i] + mpmath.mpf(problem.p[Q_REF]) * mpmath.mpf(u[i]) for i in range(3)]
        rdd = np.array([float(v * l0) for v in rel])
    qdd = second_derivative_from_cartesian(cfg, np.array([l0, 0.0, 0.0]), np.zeros(3), rdd)
    acc = dict(zip(("dL",) + tuple(cfg.angles), qdd))
    return np.array([acc[s[:-1]] if s.endswith("'") else 0.0 for s in cfg.states])
