"""Shared verification helpers for the configuration models (not a test module).

The nonlinear relative dynamics are evaluated in a linear model's own states through
the exact kinematics (``cartesian_from_spherical`` / ``second_derivative_from_cartesian``)
and the engine's Encke right-hand side, independently of the linear model.
"""

import numpy as np

from coulomb_tether.configurations.base import (cartesian_from_spherical,
                                                second_derivative_from_cartesian)
from coulomb_tether.dynamics.equations import rhs_relative
from coulomb_tether.dynamics.layout import PERTURB1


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


def state_jacobian(problem, p=None):
    """Central-difference Jacobian of :func:`spherical_rhs` at the reference."""
    J = np.empty((6, 6))
    for j, s in enumerate(problem.config.states):
        h = 1e-6 * (problem.l0 if s.startswith("dL") else 1.0)
        e = np.zeros(6)
        e[j] = h
        J[:, j] = (spherical_rhs(problem, e, p) - spherical_rhs(problem, -e, p)) / (2 * h)
    return J


def input_jacobian(problem):
    """Jacobian of the open-loop nonlinear model w.r.t. the linear model's inputs.

    ``u_Q`` (metres per tau^2, u_Q = L_ref dQ / Q0) perturbs the controller's charge
    product p[3]; a thrust input ``u_Fi`` (metres per tau^2) is applied as a relative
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
    cols = []
    for name in lin.inputs:
        h = 1e-6
        pp, pm = p0.copy(), p0.copy()
        if name == "u_Q":
            pp[3] += h / l0
            pm[3] -= h / l0
        else:
            axis = body[int(name[-1]) - 1]
            pp[PERTURB1:PERTURB1 + 3] = axis * h / l0
            pm[PERTURB1:PERTURB1 + 3] = -axis * h / l0
        cols.append((spherical_rhs(problem, x0, pp) - spherical_rhs(problem, x0, pm)) / (2 * h))
    return np.column_stack(cols), p0
