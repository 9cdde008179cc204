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
from numba import njit

from ..configurations.base import reduced_mass
from ..control import charge_about, thrust_feedback
from ..profiles import reference_state
from .engine import integrate_batch, integrate_series
from .equations import LANES
from .layout import CONFIG, L_REF, REF_KIND, RN

CHANNELS = ("L", "dL", "a1", "a2", "Q", "q1", "q2", "cm_offset", "F1", "F2", "F3",
            "L_ref", "L_ref_rate", "saturated")
NCHAN = len(CHANNELS)
#: channels that follow the reference profile alone
PROFILE_CHANNELS = ("L_ref", "L_ref_rate")


@njit(cache=True, inline="always", error_model="numpy")
def _cross(ax, ay, az, bx, by, bz):
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


#: Cephes' rational approximation of atan on [0, 0.66] (Moshier, atan.c):
#: ``atan(t) = t + t z P(z) / Q(z)``, z = t^2, relative error 1.8e-16
_ATAN_P = (-8.750608600031904122785e-1, -1.615753718733365076637e1,
           -7.500855792314704667340e1, -1.228866684490136173410e2,
           -6.485021904942025371773e1)
_ATAN_Q = (2.485846490142306297962e1, 1.650270098316988542046e2,
           4.328810604912902668951e2, 4.853903996359136964868e2,
           1.945506571482613964425e2)
_T3P8 = 2.41421356237309504880          # tan(3 pi / 8)
_MOREBITS = 6.123233995736765886130e-17  # pi/2 - fl(pi/2)


@njit(cache=True, inline="always", error_model="numpy")
def atan2(y, x):
    """``atan2(y, x)`` in (-pi, pi] within 2 ulp, without branches.

    libm's atan2 is a call the loop vectoriser cannot widen, and it took a third of
    an ensemble's observation; this one is selects and arithmetic, so the
    observation loops compile to vector instructions. Cephes' argument reduction
    (to |t| <= 0.66 through pi/4 or pi/2) with a single division for it.

    Parameters
    ----------
    y, x : float
        The two components, any one unit, below 1e307 in magnitude (the reduction
        scales ``x`` by 2.4).

    Returns
    -------
    float, rad
        The angle of (x, y); ``atan2(0, 0) = 0`` (and 0, not pi, for ``x = -0.0``).
    """
    ax = abs(x)
    ay = abs(y)
    big = ay > _T3P8 * ax
    mid = ay > 0.66 * ax
    num = -ax if big else (ay - ax if mid else ay)
    den = ay if big else (ay + ax if mid else ax)
    base = 0.5 * math.pi if big else (0.25 * math.pi if mid else 0.0)
    more = _MOREBITS if big else (0.5 * _MOREBITS if mid else 0.0)
    t = num / den if den != 0.0 else 0.0            # atan2(0, 0) = 0
    z = t * t
    P, Q = _ATAN_P, _ATAN_Q
    r = z * ((((P[0] * z + P[1]) * z + P[2]) * z + P[3]) * z + P[4]) \
        / (((((z + Q[0]) * z + Q[1]) * z + Q[2]) * z + Q[3]) * z + Q[4])
    a = base + (t * r + t + more)
    a = math.pi - a if x < 0.0 else a
    return math.copysign(a, y)


@njit(cache=True, inline="always", error_model="numpy")
def radial_angles(x, y, z):
    """The radial configuration's (psi, theta) of :func:`angles` (code 0)."""
    return atan2(y, x), atan2(-z, math.sqrt(x * x + y * y))


@njit(cache=True, inline="always", error_model="numpy")
def along_track_angles(x, y, z):
    """The along-track configuration's 3-1 (psi, phi): r = L (-s psi c phi, c psi c phi,
    s phi)."""
    return atan2(-x, y), atan2(z, math.sqrt(x * x + y * y))


@njit(cache=True, inline="always", error_model="numpy")
def orbit_normal_angles(x, y, z):
    """The orbit-normal configuration's 2-1 (theta, phi): r = L (s th c phi, -s phi,
    c th c phi)."""
    return atan2(x, z), atan2(-y, math.sqrt(x * x + z * z))


@njit(cache=True, inline="always", error_model="numpy")
def angles(code, x, y, z):
    """Exact (a1, a2) of configuration ``code`` from the relative vector (Hill axes).

    Each branch is the compiled twin of its configuration's ``angles_from_vector``
    (a test holds them equal). Code 0, radial: 3-2-1 angles of Eq. 4.9.
    """
    if code == 0.0:
        return radial_angles(x, y, z)
    if code == 1.0:
        return along_track_angles(x, y, z)
    if code == 2.0:
        return orbit_normal_angles(x, y, z)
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


@njit(cache=True, inline="always", error_model="numpy")
def separation(Y, o):
    """``(L, L')``, nondimensional, of the state at offset ``o`` of the flat states ``Y``.

    The norm of the relative vector in the chief's axes: the same length as in the Hill
    axes of the centre of mass (a rotation keeps it), without the rounding of the
    projection. The one computation of L and L' for every observer and reduction, so
    a reduction's dL and charge are the bits of the channels.
    """
    rx, ry, rz = Y[o] - Y[o + 6], Y[o + 1] - Y[o + 7], Y[o + 2] - Y[o + 8]
    vx, vy, vz = Y[o + 3] - Y[o + 9], Y[o + 4] - Y[o + 10], Y[o + 5] - Y[o + 11]
    L = math.sqrt(rx * rx + ry * ry + rz * rz)
    return L, (rx * vx + ry * vy + rz * vz) / L


@njit(cache=True, error_model="numpy")
def _geometry(kind, Y, begin, count, Rn, w1, w2, l0, code, T):
    """Samples ``begin..count-1`` of the states ``Y`` (samples x 12, flat): L, L'
    (nondimensional, into rows 0 and 1 of ``T``), the angles (rows 2, 3) and the
    centre-of-mass offset (m, row 7).

    No branch depends on the sample (``code`` is loop-invariant: one call site, not
    one specialised copy per configuration, which had doubled the observer's compile
    time without a measurable gain at run time), so the loop compiles to vector
    instructions over samples; vector and scalar code give
    the same bits (no fast-math: no reassociation, no contraction). The state's
    stride is the literal 12: with a run-time stride LLVM vectorises only for a
    stride of 1 and runs the scalar loop (measured: 1.7x slower). A call, not inlined,
    and compiled for ``kind`` (:data:`CHARGE_ONLY`: the radial angles alone): numba
    inlines a function by copying its IR, and the copies of this loop with every
    configuration's angles were 4 of the 11 s of the observer's compilation.
    """
    for j in range(begin, count):
        o = 12 * j
        rx, ry, rz = Y[o] - Y[o + 6], Y[o + 1] - Y[o + 7], Y[o + 2] - Y[o + 8]
        vx, vy, vz = Y[o + 3] - Y[o + 9], Y[o + 4] - Y[o + 10], Y[o + 5] - Y[o + 11]
        cx = w1 * Y[o] + w2 * Y[o + 6]
        cy = w1 * Y[o + 1] + w2 * Y[o + 7]
        cz = w1 * Y[o + 2] + w2 * Y[o + 8]
        cvx = w1 * Y[o + 3] + w2 * Y[o + 9]
        cvy = w1 * Y[o + 4] + w2 * Y[o + 10]
        cvz = w1 * Y[o + 5] + w2 * Y[o + 11]
        px, py, pz = cx + Rn, cy, cz
        # inertial velocity of the centre of mass in rotating axes: rho' + e_z x r
        ux, uy, uz = cvx - py, cvy + px, cvz
        inv = 1.0 / math.sqrt(px * px + py * py + pz * pz)
        orx, ory, orz = px * inv, py * inv, pz * inv
        hx, hy, hz = _cross(px, py, pz, ux, uy, uz)
        inv = 1.0 / math.sqrt(hx * hx + hy * hy + hz * hz)
        ohx, ohy, ohz = hx * inv, hy * inv, hz * inv
        otx, oty, otz = _cross(ohx, ohy, ohz, orx, ory, orz)
        xr = rx * orx + ry * ory + rz * orz
        yr = rx * otx + ry * oty + rz * otz
        zr = rx * ohx + ry * ohy + rz * ohz
        T[0, j], T[1, j] = separation(Y, o)
        T[2, j] = xr                    # the Hill components, for the angles below
        T[3, j] = yr
        T[8, j] = zr                    # (a thrust row: written after the geometry)
        T[7, j] = math.sqrt(cx * cx + cy * cy + cz * cz) * l0
    # the angles in a loop of their own per configuration: under the geometry's loop,
    # the branch on ``code`` became selects, the atan2 of all three configurations at
    # every sample (measured: 18 ns a sample against 12 for the radial ones alone)
    if kind is CHARGE_ONLY:     # the radial angles alone (no copy of the others' IR)
        for j in range(begin, count):
            T[2, j], T[3, j] = radial_angles(T[2, j], T[3, j], T[8, j])
    else:
        _config_angles(code, begin, count, T)


@njit(cache=True, error_model="numpy")
def _config_angles(code, begin, count, T):
    """Rows 2, 3 of ``T``: the angles of configuration ``code`` from the Hill components
    in rows 2, 3 and 8, one loop per configuration. A call, compiled once: inlined into
    each compilation of the geometry, its three loops had cost 12 s of compile each."""
    if code == 0.0:
        for j in range(begin, count):
            T[2, j], T[3, j] = radial_angles(T[2, j], T[3, j], T[8, j])
    elif code == 1.0:
        for j in range(begin, count):
            T[2, j], T[3, j] = along_track_angles(T[2, j], T[3, j], T[8, j])
    elif code == 2.0:
        for j in range(begin, count):
            T[2, j], T[3, j] = orbit_normal_angles(T[2, j], T[3, j], T[8, j])
    else:
        for j in range(begin, count):
            T[2, j], T[3, j] = np.nan, np.nan


#: the two compilations of the observer (:func:`_observe_series`): ``CHARGE_ONLY`` for
#: configurations without thrusters (radial: the thrust channels are zero, and the
#: thrust laws are not compiled), ``ANY_CONFIG`` for any configuration code.
#: CHARGE_ONLY is None: numba prunes a branch at compile time on an argument that is
#: None (``if kind is CHARGE_ONLY``), and on no other argument value.
CHARGE_ONLY, ANY_CONFIG = None, 1


@njit(cache=True, error_model="numpy")
def observe_series(tau, Y, begin, count, p, m1, m2, l0, q0, omega, T):
    """Observe samples ``begin..count-1`` of one run into the channels ``T`` (channels, samples).

    ``tau`` (samples,) are the sample times, ``Y`` (samples, 12) the relative-form
    states (C-contiguous); ``T`` receives every channel of :data:`CHANNELS` in SI units (row c is
    channel c), for any configuration. The one observer of single runs (:func:`observe`)
    and ensembles (:func:`integrate_observe_many`), so both give the same bits.
    """
    _observe_series(ANY_CONFIG, tau, Y, begin, count, p, m1, m2, l0, q0, omega, T)


@njit(cache=True, error_model="numpy")
def _observe_series(kind, tau, Y, begin, count, p, m1, m2, l0, q0, omega, T):
    """:func:`observe_series` compiled for ``kind`` (:data:`CHARGE_ONLY`: ``p[CONFIG]`` is
    0, a compile-time constant :data:`CHARGE_ONLY` or :data:`ANY_CONFIG`)."""
    M = m1 + m2
    code = p[CONFIG]
    flat = Y.reshape(Y.size)
    _geometry(kind, flat, begin, count, p[RN], m1 / M, m2 / M, l0, code, T)
    _charge_loop(tau, begin, count, p, l0, q0, omega, T)
    # here, not in an inlined helper: numba prunes this branch before it inlines the
    # callees, so a charge-only observer never copies nor types the thrust laws
    if kind is CHARGE_ONLY:
        _no_thrust(begin, count, T)
    else:
        _thrust(tau, Y, begin, count, p, code, m1, m2, l0, omega, T)


@njit(cache=True, inline="always", error_model="numpy")
def _charge_loop(tau, begin, count, p, l0, q0, omega, T):
    """The charge channels (and L, dL, L_ref, its rate, SI) of samples ``begin..count-1``
    from the nondimensional L and L' in rows 0 and 1 of ``T``."""
    if p[REF_KIND] == 0.0:
        # a constant reference: L_ref and its rates are loop constants (what
        # reference_state gives), so the loop makes no call and vectorises
        lr = p[L_REF]
        for j in range(begin, count):
            _charge_channels(j, lr, 0.0, 0.0, p, l0, q0, omega, T)
    else:
        for j in range(begin, count):
            lr, lrd, lrdd = reference_state(tau[j], p)
            _charge_channels(j, lr, lrd, lrdd, p, l0, q0, omega, T)


@njit(cache=True, inline="always", error_model="numpy")
def _charge_channels(j, lr, lrd, lrdd, p, l0, q0, omega, T):
    """Sample ``j``'s charge channels about the reference state ``(lr, lrd, lrdd)``,
    from the exact L and L' in rows 0 and 1: the law the right-hand side applies."""
    L = T[0, j]
    Qn, saturated = charge_about(L, T[1, j], lr, lrd, lrdd, p)
    Q = Qn * q0
    q1 = math.sqrt(abs(Q))
    T[0, j] = L * l0
    T[1, j] = (L - lr) * l0
    T[4, j] = Q
    T[5, j] = q1
    T[6, j] = q1 if Q > 0 else (-q1 if Q < 0 else 0.0)
    T[11, j] = lr * l0
    T[12, j] = lrd * l0 * omega
    T[13, j] = 1.0 if saturated else 0.0


@njit(cache=True, inline="always", error_model="numpy")
def _no_thrust(begin, count, T):
    for j in range(begin, count):
        T[8, j] = 0.0
        T[9, j] = 0.0
        T[10, j] = 0.0


@njit(cache=True, inline="always", error_model="numpy")
def _thrust(tau, Y, begin, count, p, code, m1, m2, l0, omega, T):
    """Thrust of craft 1 along its exact body axes (N) into rows 8-10 of ``T``."""
    if code == 0.0:
        _no_thrust(begin, count, T)
        return
    # as the simulation applies it: the law acts on the chief-frame relative state,
    # mu_red a_T is projected on b_i
    scale = reduced_mass(m1, m2) * omega * omega * l0
    for j in range(begin, count):
        rx, ry, rz = Y[j, 0] - Y[j, 6], Y[j, 1] - Y[j, 7], Y[j, 2] - Y[j, 8]
        vx, vy, vz = Y[j, 3] - Y[j, 9], Y[j, 4] - Y[j, 10], Y[j, 5] - Y[j, 11]
        ax, ay, az = thrust_feedback(tau[j], rx, ry, rz, vx, vy, vz, p)
        t1, t2 = angles(code, rx, ry, rz)
        b = body_axes(code, t1, t2)
        T[8, j] = (b[0] * ax + b[1] * ay + b[2] * az) * scale
        T[9, j] = (b[3] * ax + b[4] * ay + b[5] * az) * scale
        T[10, j] = (b[6] * ax + b[7] * ay + b[8] * az) * scale


def observe(tau, y, p, m1, m2, l0, q0, omega, out):
    """Observe every sample of ``y`` (k, 12) at times ``tau`` (k,) into ``out`` (k, channels).

    Configurations without thrusters (``p[CONFIG] == 0``) go to the :data:`CHARGE_ONLY`
    observer, the others to :data:`ANY_CONFIG`; both give the bits of
    :func:`observe_series`.
    """
    kernel = _observe_charge_only if p[CONFIG] == 0.0 else _observe_any
    kernel(tau, y, p, m1, m2, l0, q0, omega, out)


@njit(cache=True, inline="always", error_model="numpy")
def _observe(kind, tau, y, p, m1, m2, l0, q0, omega, out):
    T = np.empty((NCHAN, y.shape[0]))
    # begin as an int64, as the ensembles pass it: a literal 0 is another type to
    # numba, and compiled the observer a third time
    _observe_series(kind, tau, y, np.int64(0), y.shape[0], p, m1, m2, l0, q0, omega, T)
    for k in range(y.shape[0]):
        for c in range(NCHAN):
            out[k, c] = T[c, k]


@njit(cache=True, error_model="numpy")
def _observe_charge_only(tau, y, p, m1, m2, l0, q0, omega, out):
    _observe(CHARGE_ONLY, tau, y, p, m1, m2, l0, q0, omega, out)


@njit(cache=True, error_model="numpy")
def _observe_any(tau, y, p, m1, m2, l0, q0, omega, out):
    _observe(ANY_CONFIG, tau, y, p, m1, m2, l0, q0, omega, out)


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


#: what :func:`integrate_observe_many` keeps of each run
HISTORIES, SUMMARY, METRICS = 0, 1, 2
#: statistics of mode :data:`SUMMARY`, per kept channel, in this order
STATS = ("final", "max_abs_tail", "rms_tail")
#: statistics of mode :data:`METRICS`, per run, in this order (SI units): the index of
#: the last sample with |dL| above the threshold (-1: none), max |dL| (m), max |q1| (C),
#: the time the charge was clipped (s), the final dL (m) and the largest |decoupled
#: angle| from sample ``first_tail`` on (rad)
METRIC_STATS = ("last_over", "max_abs_dL", "max_abs_q1", "saturated_time", "final_dL",
                "final_out_of_plane")


@njit(cache=True, inline="always", error_model="numpy")
def _summarise(T, c, count, first_tail, samples, stats, v, k):
    """Final value, max |x| and RMS over samples ``first_tail..`` of channel ``c``,
    skipping NaN as ``numpy.nanmax`` and ``numpy.nanmean`` do (NaN when none is left);
    samples from ``count`` on (after the run stopped) are NaN."""
    mx = 0.0
    ss = 0.0
    m = 0
    for j in range(first_tail, count):
        x = T[c, j]
        if x == x:
            mx = max(mx, abs(x))
            ss += x * x
            m += 1
    stats[v, k, 0] = T[c, samples - 1] if count == samples else np.nan
    stats[v, k, 1] = mx if m > 0 else np.nan
    stats[v, k, 2] = math.sqrt(ss / m) if m > 0 else np.nan


@njit(cache=True, error_model="numpy")
def _metrics(tau, Y, count, p, l0, q0, omega, settle_dL, T, out):
    """The charge-channel :data:`METRIC_STATS` (all but the angle) of one run from its
    samples ``0..count-1`` into ``out``, without the Hill frame (``T`` is scratch): dL
    and q1 are :func:`observe_series`'s channels (the same :func:`separation` and
    :func:`_charge_loop`).

    NaN samples are skipped, as ``numpy.nanmax`` does; a clipped sample counts for the
    interval up to the next sample; the final dL is NaN when the run stopped early.
    """
    samples = tau.size
    flat = Y.reshape(Y.size)
    for j in range(count):
        T[0, j], T[1, j] = separation(flat, 12 * j)
    _charge_loop(tau, 0, count, p, l0, q0, omega, T)
    mdl = -1.0
    mq = -1.0
    for j in range(count):
        d = abs(T[1, j])
        q = T[5, j]
        if d == d:
            mdl = max(mdl, d)
        if q == q:
            mq = max(mq, q)
    sat = 0.0
    for j in range(min(count, samples - 1)):
        if T[13, j] != 0.0:
            sat += tau[j + 1] - tau[j]
    last = -1
    for j in range(count - 1, -1, -1):
        if abs(T[1, j]) > settle_dL:
            last = j
            break
    out[0] = last
    out[1] = mdl if mdl >= 0.0 else np.nan
    out[2] = mq if mq >= 0.0 else np.nan
    out[3] = sat / omega
    out[4] = T[1, samples - 1] if count == samples else np.nan


#: :func:`_observe_worker` compiled for batches whose every run the Taylor series
#: integrates (:data:`SERIES_ONLY`: the Runge-Kutta stepper is not compiled), or for any
SERIES_ONLY, ANY_ENGINE = None, 1


def integrate_observe_many(model, Y0, P, t_eval, rtol, atol, contact, max_steps, scales,
                           inertial, rows, first, first_tail, mode, options, hist, stats,
                           status, t_stop, n_steps, block, buffers, series_only=False):
    """Integrate each run and observe its samples, in parallel over blocks of runs.

    ``scales`` is ``(m1, m2, l0, q0, omega)`` (kg, kg, m, C^2, rad/s). Run k of this
    call is row ``first + k`` of the outputs. What is kept depends on ``mode``:

    - :data:`HISTORIES`: channel c of :data:`CHANNELS` goes to row ``rows[c]`` (-1: not
      kept) of ``hist`` (outputs, runs, samples), the time histories in SI units, NaN
      after a run stopped;
    - :data:`SUMMARY`: ``stats`` (outputs, runs, 3) receives the :data:`STATS` of each
      kept channel over samples ``first_tail..``; only those samples are observed;
    - :data:`METRICS`: ``stats`` (1, runs, 6) receives the :data:`METRIC_STATS`, with
      ``options = (settle_dL (m), channel of the decoupled angle or -1)`` and the angle's
      statistic over samples ``first_tail..``; only those samples are put in the Hill
      frame.

    ``inertial`` says the states are inertial (converted before observing). ``status``,
    ``t_stop``, ``n_steps`` are this call's (runs,). ``buffers`` (workers, block,
    samples, 12) holds each worker's sampled states (the caller may keep it between
    calls: fresh memory pays its page faults on every call); one worker per thread.
    ``series_only`` says the caller checked that the series integrates every run
    (:func:`coulomb_tether.dynamics.engine.uses_series`): then the Runge-Kutta
    stepper, which would compile for half a minute on an empty cache, is never
    compiled. Either way a run gets the bits of
    :func:`~coulomb_tether.dynamics.engine.integrate_batch`.
    Worker w takes blocks w, w + workers, ...: each is a Python thread running the
    compiled :func:`_observe_worker`, which holds no GIL (numba's parallel loops compile
    for 12 s on an empty cache; these threads need no compilation of their own).

    Each block of ``block`` runs is one :func:`coulomb_tether.dynamics.engine.integrate_batch`
    (the series: charge-only runs side by side in its vector lanes, the others one by
    one; the pair: runs side by side in its lanes); every run's
    result is the one it gets alone, so the result does not depend on the number of
    threads or the block size.
    """
    args = (SERIES_ONLY if series_only else ANY_ENGINE, model, Y0, P, t_eval, rtol, atol,
            contact, max_steps, scales, inertial, rows, first, first_tail, mode, options,
            hist, stats, status, t_stop, n_steps, block, buffers)
    workers = buffers.shape[0]
    if workers == 1:
        _observe_worker(0, *args)
        return
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(workers) as pool:
        for f in [pool.submit(_observe_worker, w, *args) for w in range(workers)]:
            f.result()


@njit(cache=True, nogil=True, error_model="numpy")
def _observe_worker(w, engines, model, Y0, P, t_eval, rtol, atol, contact, max_steps,
                    scales, inertial, rows, first, first_tail, mode, options, hist, stats,
                    status, t_stop, n_steps, block, buffers):
    """Worker ``w`` of :func:`integrate_observe_many`: its blocks, in its buffers;
    ``engines`` :data:`SERIES_ONLY` (a compile-time constant) or :data:`ANY_ENGINE`."""
    n_samples = t_eval.size
    runs = Y0.shape[0]
    blocks = (runs + block - 1) // block
    workers = buffers.shape[0]
    buf = buffers[w]
    T = np.empty((NCHAN, n_samples))
    rel = np.empty(12)
    for b in range(w, blocks, workers):
        lo = b * block
        hi = min(runs, lo + block)
        if engines is SERIES_ONLY:
            integrate_series(model, Y0[lo:hi], P[lo:hi], t_eval, rtol, atol,
                             contact[lo:hi], max_steps, buf[:hi - lo], status[lo:hi],
                             t_stop[lo:hi], n_steps[lo:hi])
        else:
            integrate_batch(model, Y0[lo:hi], P[lo:hi], t_eval, rtol, atol,
                            contact[lo:hi], max_steps, buf[:hi - lo], status[lo:hi],
                            t_stop[lo:hi], n_steps[lo:hi])
        _observe_block(buf, lo, hi, t_eval, P, scales, inertial, rows, first,
                       first_tail, mode, options, hist, stats, status, t_stop, T, rel)


@njit(cache=True, error_model="numpy")
def _observe_block(buf, lo, hi, t_eval, P, scales, inertial, rows, first, first_tail,
                   mode, options, hist, stats, status, t_stop, T, rel):
    """Observe runs ``lo..hi-1``, integrated into ``buf``, into the outputs."""
    n_samples = t_eval.size
    for k in range(lo, hi):
        count = n_samples
        if status[k] != 0:          # samples after the run stopped are NaN
            count = 0
            while count < n_samples and t_eval[count] <= t_stop[k]:
                count += 1
        # the statistics need the tail alone: the rest is never observed
        begin = min(first_tail, count) if mode == SUMMARY else 0
        Y = buf[k - lo]
        if inertial:
            for j in range(begin, count):
                inertial_to_relative_sample(t_eval[j], Y[j], P[k, RN], rel)
                Y[j, :] = rel
        if mode == METRICS:
            out = stats[0, first + k]
            _metrics(t_eval, Y, count, P[k], scales[2], scales[3], scales[4], options[0],
                     T, out)
            c = int(options[1])
            out[5] = np.nan         # no decoupled angle, or a run that stopped early
            if c >= 0 and count == n_samples:
                observe_series(t_eval, Y, first_tail, count, P[k], scales[0], scales[1],
                               scales[2], scales[3], scales[4], T)
                mx = 0.0
                for j in range(first_tail, count):
                    mx = max(mx, abs(T[c, j]))
                out[5] = mx
            continue
        observe_series(t_eval, Y, begin, count, P[k], scales[0], scales[1], scales[2],
                       scales[3], scales[4], T)
        for c in range(NCHAN):
            v = rows[c]
            if v < 0:
                continue
            if mode == SUMMARY:
                _summarise(T, c, count, first_tail, n_samples, stats, v, first + k)
            else:
                for j in range(count):
                    hist[v, first + k, j] = T[c, j]
                for j in range(count, n_samples):
                    hist[v, first + k, j] = np.nan


def outputs(problem):
    """The channels a run of ``problem`` reports, as ``(channel index, variable name)``.

    The angles take the configuration's names; thrusts only for its thrusters; L_ref
    and its rate are the profile's, the same for every model and run, so datasets take
    them from the profile once.
    """
    a1, a2 = problem.config.angles
    names = {"a1": a1, "a2": a2}
    thrusters = set(problem.config.thrusters)
    return [(i, names.get(c, c)) for i, c in enumerate(CHANNELS)
            if (not c.startswith("F") or c in thrusters) and c not in PROFILE_CHANNELS]


def named(problem, ch, axis=-1):
    """Map channel arrays to the dataset's variable names (:func:`outputs`).

    Parameters
    ----------
    problem : coulomb_tether.dynamics.problem.Problem
    ch : numpy.ndarray
        Channels along ``axis``.
    axis : int
        The channel axis.
    """
    per_channel = np.moveaxis(ch, axis, 0)          # views, not copies
    return {name: per_channel[i] for i, name in outputs(problem)}
