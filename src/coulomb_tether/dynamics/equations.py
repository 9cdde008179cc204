"""Nonlinear equations of motion of the two craft, compiled with numba.

Nondimensional units throughout (module docstring of :mod:`coulomb_tether.control`):
lengths in units of L0, time tau = Omega t; the chief orbit has radius
``Rn = R / L0`` and unit rate, so mu = Rn^3.

Two formulations of the same physics (two-body gravity on each craft, Coulomb force
between them, Eq. 4.48):

- ``relative`` (Encke, the default): the offsets rho_i of both craft from the chief,
  in the rotating Hill frame, with the differential gravity evaluated without
  cancellation. State ``[rho1, rho1', rho2, rho2']``.
- ``inertial`` (Cowell, Eq. 4.48 as written): inertial positions and velocities
  ``[r1, v1, r2, v2]``. At GEO adjacent doubles are 7.5e-9 m apart, which bounds its
  accuracy whatever the tolerance.

The parameter vector ``p`` is built by :func:`coulomb_tether.dynamics.problem.build`;
its entries are named in :mod:`coulomb_tether.dynamics.layout` (every reader uses
those names).

Thrust enters as a relative acceleration a_T = F / mu_red (mu_red = m1 m2 / M): equal and
opposite forces +F on craft 1 and -F on craft 2 give accelerations w1 a_T and -w2 a_T,
the same weights as the Coulomb force.
"""

import math

import numpy as np
from numba import njit

from ..control import charge_feedback, commanded_charge, thrust_feedback
from ..screening import screening_factor
from .ltv import rhs_ltv
from .layout import (C1, C2, CONFIG, INV_DEBYE, L_REF, NLEAN, PERTURB1, PERTURB2, Q_MAX,
                     Q_REF, REF_KIND, RN, W1, W2, YUKAWA)


@njit(cache=True, inline="always", error_model="numpy")
def gravity_difference(x, y, z, Rn):
    """Differential gravity of an offset (x, y, z) from the chief, in Hill axes.

    g = -rho + (1 - (R/r)^3) r  with r = (Rn + x, y, z). With q = (2 Rn x + |rho|^2)/Rn^2
    and s = sqrt(1 + q) = r/R, the bracket 1 - s^-3 = (s - 1)(s^2 + s + 1)/s^3 uses
    s - 1 = q/(s + 1): free of cancellation, and only one square root.
    """
    q = (2.0 * Rn * x + x * x + y * y + z * z) / (Rn * Rn)
    s = math.sqrt(1.0 + q)
    c = q * (s * s + s + 1.0) / ((s + 1.0) * s * s * s)
    return -x + c * (Rn + x), -y + c * y, -z + c * z


@njit(cache=True, inline="always", error_model="numpy")
def separation_and_charge(dx, dy, dz, ddx, ddy, ddz, l_ref, q_ref, c1, c2):
    """``(L, Q)``: the separation and the commanded charge product for r and r'.

    The lean lanes' specialisation of :func:`coulomb_tether.control.commanded_charge`
    to a constant reference without charge limit (the same expressions in the same
    order, so both give the same bits; tests/test_lanes.py holds them equal). Scalars
    in, scalars out: a helper taking arrays would add reference counting in the lanes.
    """
    L = math.sqrt(dx * dx + dy * dy + dz * dz)
    Ld = (dx * ddx + dy * ddy + dz * ddz) / L
    return L, charge_feedback(L, Ld, l_ref, 0.0, q_ref, c1, c2)


@njit(cache=True, inline="always", error_model="numpy")
def coulomb_scale(t, dx, dy, dz, ddx, ddy, ddz, p):
    """Coulomb acceleration factor ``Q f(L) / L^3`` at ``t`` for r = rho1 - rho2 (and r').

    ``Q`` is the commanded charge (:func:`coulomb_tether.control.commanded_charge`:
    time-varying reference, compensation, charge limit); ``f`` the plasma's screening.
    """
    L = math.sqrt(dx * dx + dy * dy + dz * dz)
    Q = commanded_charge(t, L, (dx * ddx + dy * ddy + dz * ddz) / L, p)[0]
    if p[INV_DEBYE] != 0.0:
        Q *= screening_factor(L * p[INV_DEBYE], p[YUKAWA] != 0.0)
    return Q / (L * L * L)


@njit(cache=True, inline="always", error_model="numpy")
def craft_derivatives(x, y, z, vx, vy, vz, ax, ay, az, Rn):
    """Derivatives of one craft's Hill-frame offset and rate under gravity and ``a``.

    Shared by the single-run right-hand side and the lane-vectorised one of the
    ensemble engine (:func:`rhs_relative_lanes`), so both evaluate the same
    expressions in the same order and give the same bits.
    """
    gx, gy, gz = gravity_difference(x, y, z, Rn)
    return vx, vy, vz, 2.0 * vy + x + gx + ax, -2.0 * vx + y + gy + ay, gz + az


@njit(cache=True, inline="always", error_model="numpy")
def _relative_craft(y, k, ax, ay, az, Rn, dy):
    d0, d1, d2, d3, d4, d5 = craft_derivatives(y[k], y[k + 1], y[k + 2], y[k + 3],
                                               y[k + 4], y[k + 5], ax, ay, az, Rn)
    dy[k] = d0
    dy[k + 1] = d1
    dy[k + 2] = d2
    dy[k + 3] = d3
    dy[k + 4] = d4
    dy[k + 5] = d5


@njit(cache=True, inline="always", error_model="numpy")
def rhs_relative(t, y, p, dy):
    """Encke form in the rotating Hill frame: ``dy = f(t, y)``."""
    dx, dyy, dz = y[0] - y[6], y[1] - y[7], y[2] - y[8]
    ddx, ddy, ddz = y[3] - y[9], y[4] - y[10], y[5] - y[11]
    s = coulomb_scale(t, dx, dyy, dz, ddx, ddy, ddz, p)
    w1, w2 = p[W1], -p[W2]
    if p[CONFIG] == 0.0 and not _perturbed(p):
        # charge control only: the lean path (the general one below costs 3-4x more
        # per call even when its thrust and perturbation terms are zero)
        # (w * (s * d) is what the general path computes when its extra terms are 0)
        _relative_craft(y, 0, w1 * (s * dx), w1 * (s * dyy), w1 * (s * dz), p[RN], dy)
        _relative_craft(y, 6, w2 * (s * dx), w2 * (s * dyy), w2 * (s * dz), p[RN], dy)
        return
    tx, ty, tz = thrust_feedback(t, dx, dyy, dz, ddx, ddy, ddz, p)
    e1x, e1y, e1z, e2x, e2y, e2z = _perturbations_hill(t, p)
    _relative_craft(y, 0, w1 * (s * dx + tx) + e1x, w1 * (s * dyy + ty) + e1y,
                    w1 * (s * dz + tz) + e1z, p[RN], dy)
    _relative_craft(y, 6, w2 * (s * dx + tx) + e2x, w2 * (s * dyy + ty) + e2y,
                    w2 * (s * dz + tz) + e2z, p[RN], dy)


#: lanes of the ensemble engine: runs stepped side by side. Entry i of lane l of a
#: batch of S lanes sits at ``i * S + l``; with S = LANES, a compile-time constant,
#: LLVM sees the rows of one array as disjoint and vectorises the loop over lanes of
#: :func:`rhs_relative_lanes` (AVX2: 4 doubles per instruction).
LANES = 16


@njit(cache=True, inline="always", error_model="numpy")
def lean(p):
    """True when :func:`rhs_relative_lanes` applies to ``p``.

    Charge control only, in vacuum, about a constant reference with no charge limit and
    no perturbations.
    """
    return (p[INV_DEBYE] == 0.0 and p[CONFIG] == 0.0 and p[REF_KIND] == 0.0
            and p[Q_MAX] == 0.0 and not _perturbed(p))


@njit(cache=True, inline="always", error_model="numpy")
def distance(x1, y1, z1, x2, y2, z2):
    """|r1 - r2|: the separation the engines test against the contact distance."""
    return math.sqrt((x1 - x2) ** 2 + (y1 - y2) ** 2 + (z1 - z2) ** 2)


@njit(cache=True, inline="always", error_model="numpy")
def rhs_relative_lanes(Y, PL, DY, off, S, lo, hi):
    """The lean path of :func:`rhs_relative` for lanes ``lo..hi-1`` of a batch of S lanes.

    ``Y`` and ``DY[off:]`` hold entry i of lane l at ``i * S + l``; ``PL`` holds
    ``p[:NLEAN]`` (:mod:`~coulomb_tether.dynamics.layout`) the same way. The loop over lanes has no branches or calls, so with
    ``S = LANES`` it compiles to vector instructions; every lane gets the bits
    :func:`rhs_relative` gives for it alone (same expressions, same order, IEEE
    operations only).
    """
    for l in range(lo, hi):
        dx, dyy, dz = Y[l] - Y[6 * S + l], Y[S + l] - Y[7 * S + l], Y[2 * S + l] - Y[8 * S + l]
        ddx, ddy = Y[3 * S + l] - Y[9 * S + l], Y[4 * S + l] - Y[10 * S + l]
        ddz = Y[5 * S + l] - Y[11 * S + l]
        L, Q = separation_and_charge(dx, dyy, dz, ddx, ddy, ddz, PL[L_REF * S + l],
                                     PL[Q_REF * S + l], PL[C1 * S + l], PL[C2 * S + l])
        s = Q / (L * L * L)
        Rn = PL[RN * S + l]
        # scalars in, scalars out: a helper taking the arrays would add reference
        # counting that numba cannot prune inside the engine
        w = PL[W1 * S + l]
        d0, d1, d2, d3, d4, d5 = craft_derivatives(
            Y[l], Y[S + l], Y[2 * S + l], Y[3 * S + l], Y[4 * S + l], Y[5 * S + l],
            w * (s * dx), w * (s * dyy), w * (s * dz), Rn)
        DY[off + l] = d0
        DY[off + S + l] = d1
        DY[off + 2 * S + l] = d2
        DY[off + 3 * S + l] = d3
        DY[off + 4 * S + l] = d4
        DY[off + 5 * S + l] = d5
        w = -PL[W2 * S + l]
        d0, d1, d2, d3, d4, d5 = craft_derivatives(
            Y[6 * S + l], Y[7 * S + l], Y[8 * S + l], Y[9 * S + l], Y[10 * S + l],
            Y[11 * S + l], w * (s * dx), w * (s * dyy), w * (s * dz), Rn)
        DY[off + 6 * S + l] = d0
        DY[off + 7 * S + l] = d1
        DY[off + 8 * S + l] = d2
        DY[off + 9 * S + l] = d3
        DY[off + 10 * S + l] = d4
        DY[off + 11 * S + l] = d5


@njit(cache=True, inline="always", error_model="numpy")
def _perturbed(p):
    """True when any perturbing acceleration is set."""
    for k in range(PERTURB1, PERTURB2 + 3):
        if p[k] != 0.0:
            return True
    return False


@njit(cache=True, inline="always", error_model="numpy")
def _perturbations_hill(t, p):
    """The inertially fixed perturbing accelerations of both craft in Hill axes.

    The chief is at orbit angle t (tau) from the inertial x axis, so inertial
    components rotate by -t. Skipped (zeros) when no perturbation is set. Scalars are
    read one by one: a slice would create an array view, whose reference counting
    costs as much as the rest of the right-hand side.
    """
    k = PERTURB1
    a0, a1, a2, a3, a4, a5 = p[k], p[k + 1], p[k + 2], p[k + 3], p[k + 4], p[k + 5]
    if a0 == 0.0 and a1 == 0.0 and a2 == 0.0 and a3 == 0.0 and a4 == 0.0 and a5 == 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    c, sn = math.cos(t), math.sin(t)
    return (c * a0 + sn * a1, -sn * a0 + c * a1, a2,
            c * a3 + sn * a4, -sn * a3 + c * a4, a5)


@njit(cache=True, inline="always", error_model="numpy")
def _inertial_craft(y, k, ax, ay, az, mu, dy):
    r = math.sqrt(y[k] ** 2 + y[k + 1] ** 2 + y[k + 2] ** 2)
    a = -mu / (r * r * r)
    dy[k] = y[k + 3]
    dy[k + 1] = y[k + 4]
    dy[k + 2] = y[k + 5]
    dy[k + 3] = a * y[k] + ax
    dy[k + 4] = a * y[k + 1] + ay
    dy[k + 5] = a * y[k + 2] + az


@njit(cache=True, inline="always", error_model="numpy")
def rhs_inertial(t, y, p, dy):
    """Cowell form of Eq. 4.48 in inertial axes: ``dy = f(t, y)``, mu = Rn^3."""
    dx, dyy, dz = y[0] - y[6], y[1] - y[7], y[2] - y[8]
    ddx, ddy, ddz = y[3] - y[9], y[4] - y[10], y[5] - y[11]
    s = coulomb_scale(t, dx, dyy, dz, ddx, ddy, ddz, p)
    w1, w2 = p[W1], -p[W2]
    mu = p[RN] ** 3
    k1, k2 = PERTURB1, PERTURB2
    if p[CONFIG] != 0.0:
        # thrust laws act in the Hill frame of the chief: rotate in and out
        c, sn = math.cos(t), math.sin(t)
        hx, hy = c * dx + sn * dyy, -sn * dx + c * dyy
        hvx = c * ddx + sn * ddy + hy           # Hill-frame rate: v_rot = v - w x r
        hvy = -sn * ddx + c * ddy - hx
        ax, ay, tz = thrust_feedback(t, hx, hy, dz, hvx, hvy, ddz, p)
        tx, ty = c * ax - sn * ay, sn * ax + c * ay
    else:
        tx, ty, tz = 0.0, 0.0, 0.0
    _inertial_craft(y, 0, w1 * (s * dx + tx) + p[k1], w1 * (s * dyy + ty) + p[k1 + 1],
                    w1 * (s * dz + tz) + p[k1 + 2], mu, dy)
    _inertial_craft(y, 6, w2 * (s * dx + tx) + p[k2], w2 * (s * dyy + ty) + p[k2 + 1],
                    w2 * (s * dz + tz) + p[k2 + 2], mu, dy)


@njit(cache=True, inline="always", error_model="numpy")
def rhs_linear(t, y, p, dy):
    """Linear model ``y' = A y`` with ``p = [n, A.ravel()]``."""
    n = y.size
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += p[1 + i * n + j] * y[j]
        dy[i] = acc


#: model name -> integer code understood by :func:`rhs` ("ltv": the linear model about
#: a moving reference, :mod:`coulomb_tether.dynamics.ltv`)
MODELS = {"relative": 0, "inertial": 1, "linear": 2, "ltv": 3}


@njit(cache=True, inline="always", error_model="numpy")
def rhs(model, t, y, p, dy):
    """Right-hand side of model ``model`` (a code of :data:`MODELS`).

    One compiled dispatch point instead of functions passed as arguments: numba caches
    it on disk, so a fresh process starts without recompiling. A new model is one more
    branch here and one entry in :data:`MODELS`.
    """
    if model == 0:
        rhs_relative(t, y, p, dy)
    elif model == 1:
        rhs_inertial(t, y, p, dy)
    elif model == 2:
        rhs_linear(t, y, p, dy)
    else:
        rhs_ltv(t, y, p, dy)


def linear_params(A):
    """Parameter vector of :func:`rhs_linear` for the state matrix ``A``."""
    A = np.asarray(A, dtype=float)
    return np.concatenate([[A.shape[0]], A.ravel()])


def to_inertial(tau, y, Rn):
    """Relative-form states (..., 12) at nondimensional times ``tau`` -> inertial."""
    tau = np.asarray(tau, dtype=float)
    y = np.asarray(y, dtype=float)
    c, s = np.cos(tau)[..., None], np.sin(tau)[..., None]
    out = np.empty_like(y)
    for k in (0, 6):
        x, yy, z = y[..., k] + Rn, y[..., k + 1], y[..., k + 2]
        # inertial velocity in rotating axes: rho' + e_z x r
        vx, vy, vz = y[..., k + 3] - yy, y[..., k + 4] + x, y[..., k + 5]
        out[..., k] = c[..., 0] * x - s[..., 0] * yy
        out[..., k + 1] = s[..., 0] * x + c[..., 0] * yy
        out[..., k + 2] = z
        out[..., k + 3] = c[..., 0] * vx - s[..., 0] * vy
        out[..., k + 4] = s[..., 0] * vx + c[..., 0] * vy
        out[..., k + 5] = vz
    return out


def to_relative(tau, y, Rn):
    """Inertial states (..., 12) at nondimensional times ``tau`` -> Hill offsets."""
    tau = np.asarray(tau, dtype=float)
    y = np.asarray(y, dtype=float)
    c, s = np.cos(tau), np.sin(tau)
    out = np.empty_like(y)
    for k in (0, 6):
        X, Y, Z = y[..., k], y[..., k + 1], y[..., k + 2]
        VX, VY, VZ = y[..., k + 3], y[..., k + 4], y[..., k + 5]
        x = c * X + s * Y
        yy = -s * X + c * Y
        vx = c * VX + s * VY
        vy = -s * VX + c * VY
        out[..., k] = x - Rn
        out[..., k + 1] = yy
        out[..., k + 2] = Z
        out[..., k + 3] = vx + yy
        out[..., k + 4] = vy - x
        out[..., k + 5] = VZ
    return out
