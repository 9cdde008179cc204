"""Compiled observation of the two-craft state: the relative vector in the Hill frame
of the formation centre of mass.

L and the configuration angles are defined in the Hill frame of the formation centre
of mass (o_r along its position, o_h along its orbital angular momentum). This module
projects each sample of the relative-form state onto that frame, in compiled code, and
runs integration and observation together for ensembles so that no (runs, samples, 12)
array is ever held. Nondimensional units as in :mod:`coulomb_tether.dynamics.equations`.

Channels of an observation (last axis, :data:`CHANNELS`), in SI units: L, dL (m), the
configuration's two angles (rad), the commanded charge product Q (C^2), the charges
q1, q2 (C), the distance of the centre of mass from the chief (m) and craft 1's thrust
along its body axes F1, F2, F3 (N; craft 2 thrusts the opposite). The angles come
from the configuration's exact kinematics (:func:`angles` dispatches on the
configuration code ``p[CONFIG]``); the charge follows the simulation's feedback law from the
exact separation and separation rate.
"""

import math

import numpy as np
from numba import njit, prange

from ..configurations.base import reduced_mass
from ..control import commanded_charge, thrust_feedback
from ..profiles import reference_state
from .engine import integrate_batch
from .equations import LANES
from .layout import CONFIG, RN

CHANNELS = ("L", "dL", "a1", "a2", "Q", "q1", "q2", "cm_offset", "F1", "F2", "F3",
            "L_ref", "L_ref_rate", "saturated")
NCHAN = len(CHANNELS)
#: channels that follow the reference profile alone
PROFILE_CHANNELS = ("L_ref", "L_ref_rate")


@njit(cache=True, inline="always", error_model="numpy")
def _cross(ax, ay, az, bx, by, bz):
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


@njit(cache=True, inline="always", error_model="numpy")
def angles(code, x, y, z):
    """Exact (a1, a2) of configuration ``code`` from the relative vector (Hill axes).

    Each branch is the compiled twin of its configuration's ``angles_from_vector``
    (a test holds them equal). Code 0, radial: 3-2-1 angles of Eq. 4.9.
    """
    if code == 0.0:
        return math.atan2(y, x), math.atan2(-z, math.hypot(x, y))
    if code == 1.0:      # along-track 3-1 angles: r = L (-s psi c phi, c psi c phi, s phi)
        return math.atan2(-x, y), math.atan2(z, math.hypot(x, y))
    if code == 2.0:      # orbit-normal 2-1 angles: r = L (s th c phi, -s phi, c th c phi)
        return math.atan2(x, z), math.atan2(-y, math.hypot(x, z))
    return np.nan, np.nan


@njit(cache=True, inline="always", error_model="numpy")
def body_axes(code, a1, a2):
    """Rows of [BO] (b1, b2, b3 in Hill components) of configuration ``code``.

    The compiled twins of the configurations' ``dcm`` (a test holds them equal):
    radial Eq. 4.9, along-track R1(phi) R3(psi), orbit-normal R1(phi) R2(theta).
    """
    c1, s1, c2, s2 = math.cos(a1), math.sin(a1), math.cos(a2), math.sin(a2)
    if code == 1.0:
        return (c1, s1, 0.0, -s1 * c2, c1 * c2, s2, s1 * s2, -c1 * s2, c2)
    if code == 2.0:
        return (c1, 0.0, -s1, s2 * s1, c2, s2 * c1, c2 * s1, -s2, c2 * c1)
    return (c2 * c1, c2 * s1, -s2, -s1, c1, 0.0, s2 * c1, s2 * s1, c2)


#: configuration codes :func:`angles` knows (``p[CONFIG]``: radial 0, along-track 1,
#: orbit-normal 2, as the thrust laws of :func:`coulomb_tether.control.thrust_feedback`)
ANGLE_CODES = (0, 1, 2)


@njit(cache=True, error_model="numpy")
def observe_sample(tau, y, p, m1, m2, l0, q0, omega, out):
    """Observe the relative-form state ``y`` (12,) at ``tau`` into the channels ``out`` (SI)."""
    Rn = p[RN]
    M = m1 + m2
    rx, ry, rz = y[0] - y[6], y[1] - y[7], y[2] - y[8]
    vx, vy, vz = y[3] - y[9], y[4] - y[10], y[5] - y[11]
    cx = (m1 * y[0] + m2 * y[6]) / M
    cy = (m1 * y[1] + m2 * y[7]) / M
    cz = (m1 * y[2] + m2 * y[8]) / M
    cvx = (m1 * y[3] + m2 * y[9]) / M
    cvy = (m1 * y[4] + m2 * y[10]) / M
    cvz = (m1 * y[5] + m2 * y[11]) / M
    px, py, pz = cx + Rn, cy, cz
    # inertial velocity of the centre of mass in rotating axes: rho' + e_z x r
    ux, uy, uz = cvx - py, cvy + px, cvz
    n = math.sqrt(px * px + py * py + pz * pz)
    orx, ory, orz = px / n, py / n, pz / n
    hx, hy, hz = _cross(px, py, pz, ux, uy, uz)
    nh = math.sqrt(hx * hx + hy * hy + hz * hz)
    ohx, ohy, ohz = hx / nh, hy / nh, hz / nh
    otx, oty, otz = _cross(ohx, ohy, ohz, orx, ory, orz)
    xr = rx * orx + ry * ory + rz * orz
    yr = rx * otx + ry * oty + rz * otz
    zr = rx * ohx + ry * ohy + rz * ohz
    L = math.sqrt(xr * xr + yr * yr + zr * zr)
    L_rate = (rx * vx + ry * vy + rz * vz) / math.sqrt(rx * rx + ry * ry + rz * rz)
    a1, a2 = angles(p[CONFIG], xr, yr, zr)
    lr, lrd, _ = reference_state(tau, p)
    # the law the right-hand side applies, from the same exact L and L'
    Qn, saturated = commanded_charge(tau, L, L_rate, p)
    Q = Qn * q0
    q1 = math.sqrt(abs(Q))
    out[0] = L * l0
    out[1] = (L - lr) * l0
    out[2] = a1
    out[3] = a2
    out[4] = Q
    out[5] = q1
    out[6] = q1 if Q > 0 else (-q1 if Q < 0 else 0.0)
    out[7] = math.sqrt(cx * cx + cy * cy + cz * cz) * l0
    # thrust of craft 1 along its exact body axes (N), as the simulation applies it:
    # the law acts on the chief-frame relative state, mu_red a_T is projected on b_i
    if p[CONFIG] != 0.0:
        ax, ay, az = thrust_feedback(tau, rx, ry, rz, vx, vy, vz, p)
        t1, t2 = angles(p[CONFIG], rx, ry, rz)
        b = body_axes(p[CONFIG], t1, t2)
        scale = reduced_mass(m1, m2) * omega * omega * l0
        out[8] = (b[0] * ax + b[1] * ay + b[2] * az) * scale
        out[9] = (b[3] * ax + b[4] * ay + b[5] * az) * scale
        out[10] = (b[6] * ax + b[7] * ay + b[8] * az) * scale
    else:
        out[8] = 0.0
        out[9] = 0.0
        out[10] = 0.0
    out[11] = lr * l0
    out[12] = lrd * l0 * omega
    out[13] = 1.0 if saturated else 0.0


@njit(cache=True, error_model="numpy")
def observe(tau, y, p, m1, m2, l0, q0, omega, out):
    """Observe every sample of ``y`` (k, 12) at times ``tau`` (k,) into ``out`` (k, channels)."""
    for k in range(y.shape[0]):
        observe_sample(tau[k], y[k], p, m1, m2, l0, q0, omega, out[k])


@njit(cache=True, error_model="numpy")
def inertial_to_relative_sample(tau, y, Rn, out):
    """One inertial state (12,) at time ``tau`` -> relative-form state ``out``."""
    c, s = math.cos(tau), math.sin(tau)
    for k in (0, 6):
        X, Y = y[k], y[k + 1]
        VX, VY = y[k + 3], y[k + 4]
        x = c * X + s * Y
        yy = -s * X + c * Y
        out[k] = x - Rn
        out[k + 1] = yy
        out[k + 2] = y[k + 2]
        out[k + 3] = c * VX + s * VY + yy
        out[k + 4] = -s * VX + c * VY - x
        out[k + 5] = y[k + 5]


#: memory for the states of one block of runs in flight, per thread (bytes)
BLOCK_BYTES = 64 * 2**20


def block_size(samples, runs, threads, n=12, cap=64):
    """Runs per block of :func:`integrate_observe_many` (and of
    :func:`coulomb_tether.dynamics.engine.integrate_many`): four blocks per thread, at
    least :data:`~coulomb_tether.dynamics.equations.LANES` runs (full vector lanes), at
    most ``cap``, and within :data:`BLOCK_BYTES` of sampled states (at least one run)."""
    b = max(LANES, min(cap, -(-runs // (4 * max(1, threads)))))
    return int(max(1, min(b, BLOCK_BYTES // (samples * n * 8))))


@njit(cache=True, parallel=True, error_model="numpy")
def integrate_observe_many(model, Y0, P, t_eval, rtol, atol, contact, max_steps, scales,
                           inertial, obs, status, t_stop, n_steps, block):
    """Integrate each run and observe its samples, in parallel over blocks of runs.

    ``scales`` is ``(m1, m2, l0, q0, omega)`` (kg, kg, m, C^2, rad/s). ``obs`` (runs, channels,
    samples) receives the channels, one contiguous series per channel; samples after a run stopped are
    NaN. ``inertial`` says the states are inertial (converted before observing).
    Each block of ``block`` runs is one :func:`coulomb_tether.dynamics.engine.integrate_batch`
    (runs side by side in vector lanes); every run's result is the one it gets alone, so
    the result does not depend on the number of threads or the block size.
    """
    n_samples = t_eval.size
    runs = Y0.shape[0]
    for b in prange((runs + block - 1) // block):
        lo = b * block
        hi = min(runs, lo + block)
        buf = np.empty((hi - lo, n_samples, Y0.shape[1]))
        integrate_batch(model, Y0[lo:hi], P[lo:hi], t_eval, rtol, atol, contact[lo:hi],
                        max_steps, buf, status[lo:hi], t_stop[lo:hi], n_steps[lo:hi])
        rel = np.empty(12)
        row = np.empty(NCHAN)
        for k in range(lo, hi):
            s, ts = status[k], t_stop[k]
            for j in range(n_samples):
                if s != 0 and t_eval[j] > ts:
                    for c in range(NCHAN):
                        obs[k, c, j] = np.nan
                    continue
                if inertial:
                    inertial_to_relative_sample(t_eval[j], buf[k - lo, j], P[k, RN], rel)
                    observe_sample(t_eval[j], rel, P[k], scales[0], scales[1], scales[2],
                                   scales[3], scales[4], row)
                else:
                    observe_sample(t_eval[j], buf[k - lo, j], P[k], scales[0], scales[1],
                                   scales[2], scales[3], scales[4], row)
                for c in range(NCHAN):
                    obs[k, c, j] = row[c]


def named(problem, ch, axis=-1):
    """Map channel arrays to the dataset's variable names (angles by configuration).

    Parameters
    ----------
    problem : coulomb_tether.dynamics.problem.Problem
    ch : numpy.ndarray
        Channels along ``axis``.
    axis : int
        The channel axis.
    """
    a1, a2 = problem.config.angles
    names = {"a1": a1, "a2": a2}
    thrusters = set(problem.config.thrusters)
    per_channel = np.moveaxis(ch, axis, 0)          # views, not copies
    # L_ref and its rate are the profile's, the same for every model and run: the
    # datasets take them from the profile once
    return {names.get(c, c): per_channel[i] for i, c in enumerate(CHANNELS)
            if (not c.startswith("F") or c in thrusters) and c not in PROFILE_CHANNELS}
