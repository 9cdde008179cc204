"""The Taylor-series engine: the relative equations about a constant reference (charge
feedback, with or without the thrust laws) and the linear model, to any order.

Each step expands the solution about the current state in its Taylor series, to order
``p``, by automatic differentiation of the right-hand side: every intermediate
quantity of the equations (the separation r, L^2, L, L^-3, the commanded charge, the
gravity factor 1 - (r/R)^-3 of each craft) carries its own series, and one more
coefficient of each follows from the ones before by the recurrence of its operation
(a product is a Cauchy sum, a power ``w^a`` follows from ``w (w^a)' = a w' w^a``).
The step is a polynomial evaluation, and so is every sample inside it: the dense
output is the series itself, exact to the step's own accuracy, at no extra cost of
the right-hand side.

Order and step (Jorba and Zou, Exp. Math. 14, 2005, as heyoka uses them): for a
tolerance eps the order is ``p = ceil(1 - ln(eps) / 2)`` and the step
``h = rho exp(-2 - 0.7 / (p - 1))``, with rho the radius of convergence estimated from
the last two coefficients, ``min((s / |x_{p-1}|)^(1/(p-1)), (s / |x_p|)^(1/p))`` (max
norms over the state). ``s = max(|x_0|, atol / rtol)`` mixes the tolerances: relative
to the state where it is larger than atol/rtol, absolute below. A step is never
rejected: the rule sets it before it is taken.

Why it is the engine of these runs: on W1 of ``benchmarks/README.md`` it
takes 86 steps of order 15 at the default tolerance, where Verner's 9(8) pair takes
164 steps of 20 evaluations, and its 2,001 samples cost one polynomial each. The
recurrences are written with several independent sums in each loop, so that a single
run keeps the processor's pipelines full; each run is computed alone, so an ensemble
gives every run the bits it gets alone.

Covered: the relative equations of a regulation (:func:`~.equations.unlimited_regulation`:
charge control about a constant reference, no limit, no perturbations; in vacuum or in
a plasma, either screening law, with or without the controller's compensation; with
the along-track or orbit-normal thrust law or without thrusters) and the
constant-coefficient linear model. Everything else (charge saturation, whose kink a
series does not see; reference profiles, perturbations) stays on the Runge-Kutta
engine (:mod:`.engine`, whose :func:`~.engine.integrate_batch` dispatches).

The thrust laws' azimuth is an atan2, which jumps by 2 pi across its branch cut where
the series (the integral of its rate) runs on: a step that would cross the cut is
shortened to the crossing (found by bisecting the series, as a contact is), so the
next step restarts from atan2 on the other side. The singular states (L = 0, or the
tether along the laws' polar axis, rho = 0) give non-finite coefficients: status 2.

Status codes are the engine's (:data:`coulomb_tether.dynamics.engine.STATUS`).
"""

import math

import numpy as np
from numba import njit

from ..screening import screening_factor
from .equations import distance
from .layout import (C1, C2, COMPENSATE, CONFIG, GAINS, INV_DEBYE, L_REF, Q_REF, RN, W1,
                     W2, YUKAWA)

#: model codes the series covers (:data:`~.equations.MODELS`)
RELATIVE, LINEAR = 0, 2
#: the loosest relative tolerance given to the series: looser ones go to the
#: Runge-Kutta pair, whose steps grow with the tolerance (a series' step is bounded by
#: its radius of convergence, rho / e^2, whatever the tolerance)
RTOL_MAX = 1e-8
#: floating-point contraction only (a * b + c as one fused multiply-add, rounded once):
#: no reassociation, so every sum keeps its order and a run its bits on a machine
_FMA = {"contract"}
#: the Jorba-Zou safety: the step is rho exp(-2 - 0.7 / (p - 1))
_SAFETY_EXP = 0.7

# columns of the auxiliary series of the relative equations
_R = 0          # 0..2: r = rho1 - rho2
_L = 3          # L
_M = 4          # L^-3
_Q = 5          # commanded charge product
_S = 6          # Q L^-3
_QA = 7         # q of craft 1, 2: (2 Rn x + |rho|^2) / Rn^2
_UA = 9         # (1 + q)^-3/2 of craft 1, 2
_CA = 11        # 1 - (1 + q)^-3/2 of craft 1, 2
_DQA = 13       # k q_k of craft 1, 2 (the power recurrences' weights, formed once)
_DUA = 15       # k u_k of craft 1, 2
_DL = 17        # k L_k
_DM = 18        # k M_k
_E = 19         # exp(-L / lambda_d) (plasma)
_F = 20         # the screening factor f(L / lambda_d) (plasma)
_QF = 21        # Q f: the charge the force sees (Q itself in vacuum)
# the thrust laws (:func:`_thrust_order`), in the frame u of :func:`_thrust_axes`
_U = 22         # 22..24: u
_P2 = 25        # rho^2 = u1^2 + u2^2
_IR = 26        # 1 / rho
_IR2 = 27       # 1 / rho^2
_IL = 28        # 1 / L
_J = 29         # 1 / (rho L)
_W = 30         # u1 u2' - u1' u2 (rho^2 times the azimuth rate)
_AZ = 31        # the azimuth atan2(-u1, u2)
_N = 32         # rho^2 u3' - u3 (rho^2)' / 2 (rho L^2 times the elevation rate)
_NL = 33        # N / L
_EL = 34        # the elevation atan2(u3, rho)
_ELD = 35       # the elevation rate
_H = 36         # c_el el + c_rate el' (the thrust along the elevation axis / l_ref)
_G = 37         # c_az az / rho
_B = 38         # H / (rho L)
_BU = 39        # B u3
_T = 40         # 40..42: the thrust acceleration in Hill axes
#: columns of the auxiliary series of :func:`jet_relative`
NAUX = 43


@njit(cache=True, error_model="numpy", fastmath=_FMA)
def order(rtol):
    """The order of the series for relative tolerance ``rtol``: ceil(1 - ln(rtol) / 2)."""
    return max(2, int(math.ceil(1.0 - 0.5 * math.log(rtol))))


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FMA)
def covers(model, p, rtol, regulation_run):
    """True when the series integrates a run of ``model`` with parameters ``p``.

    ``regulation_run`` is :func:`~.equations.unlimited_regulation` of ``p`` (the caller
    has it).
    """
    if not 0.0 < rtol <= RTOL_MAX:      # (rtol = 0, pure absolute: the pair)
        return False
    return model == LINEAR or (model == RELATIVE and regulation_run)


@njit(cache=True, error_model="numpy", fastmath=_FMA)
def _gravity_start(X, A, o, c, Rn):
    """Order 0 of the gravity series of the craft at state offset ``o`` (column c)."""
    x, y, z = X[0, o], X[0, o + 1], X[0, o + 2]
    q = (2.0 * Rn * x + x * x + y * y + z * z) / (Rn * Rn)
    s = math.sqrt(1.0 + q)
    A[0, _QA + c] = q
    A[0, _UA + c] = 1.0 / (s * s * s)
    # 1 - s^-3 without cancellation (as :func:`.equations.gravity_difference`)
    A[0, _CA + c] = q * (s * s + s + 1.0) / ((s + 1.0) * s * s * s)


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FMA)
def _thrust_axes(code):
    """The frame in which both thrust laws read alike: ``u_j = s_j r[i_j]``.

    Returns ``(i1, i2, i3, s1, s2, s3)``. In u the law is, for both configurations,

        a_u = c_az az (u2, -u1, 0) / rho + (c_el el + c_rate el') (-u1 u3, -u2 u3, rho^2) / (rho L)

    times l_ref, with rho^2 = u1^2 + u2^2, the azimuth az = atan2(-u1, u2) and the
    elevation el = atan2(u3, rho). Along-track (code 1, Eq. 5.14, 5.21): u = r, az = psi,
    el = phi, the first term F1 b1 and the second -F3 b3 of
    :func:`~coulomb_tether.configurations.along_track.thrust_law`. Orbit-normal (code
    2, Eq. 5.25-5.26): u = (-x, z, -y), az = theta, el = phi, and the two terms are
    -(-f1 b1) and -(f2 b2) of
    :func:`~coulomb_tether.configurations.orbit_normal.thrust_law` in u (whose unit
    vectors are those of the along-track law up to sign). The map is a signed
    permutation, so a[i_j] = s_j a_u[j].
    """
    if code == 1.0:
        return 0, 1, 2, 1.0, 1.0, 1.0
    return 0, 2, 1, -1.0, 1.0, -1.0


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FMA)
def thrust_gains(prm):
    """``(code, c_az, c_el, c_rate)`` of the thrust law of ``prm`` in the frame of
    :func:`_thrust_axes` (per unit l_ref); code 0: no thrusters."""
    code = prm[CONFIG]
    k1, k2, k3 = prm[GAINS], prm[GAINS + 1], prm[GAINS + 2]
    if code == 1.0:
        return code, k1, 0.0, -k2           # F1 = K1~ psi, F3 = -K2~ phi'
    if code == 2.0:
        return code, k2, -k1, -k3           # f1 = -K2~ theta, f2 = K1~ phi + K3~ phi'
    return 0.0, 0.0, 0.0, 0.0


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FMA)
def _azimuth(y, code):
    """The thrust law's azimuth atan2(-u1, u2) at the state ``y``: the angle the law
    takes at a step's start, and whose 2 pi jump marks its branch cut."""
    i1, i2, _, s1, s2, _ = _thrust_axes(code)
    return math.atan2(-s1 * (y[i1] - y[6 + i1]), s2 * (y[i2] - y[6 + i2]))


@njit(cache=True, error_model="numpy", fastmath=_FMA)
def _thrust_order(X, A, k, code, caz, cel, crate, lref):
    """Coefficient ``k`` of the thrust acceleration into ``A[k, _T:_T + 3]``.

    Called by :func:`jet_relative` at order k, once r is known to order k + 1
    (``A[:k + 2, _R:_R + 3]``) and L to order k + 1; its rate is the velocity
    difference, r' = sum (j+1) r_{j+1} tau^j. Everything follows from u
    (:func:`_thrust_axes`) and L by the recurrences of its operations:

    - rho^2 = u1^2 + u2^2 to order k + 1 (a Cauchy sum), so (rho^2)' is known to k;
    - 1/rho = (rho^2)^(-1/2) by the power recurrence, k w0 v_k = -sum_{j<k} (k + j) / 2
      w_{k-j} v_j; 1/rho^2 and 1/L by the reciprocal one, v_k = -sum_{j<k} w_{k-j} v_j / w0;
    - the azimuth az = atan2(-u1, u2) by its derivative, az' = (u1 u2' - u1' u2) / rho^2,
      whose numerator collapses to W_k = sum_{i<=k+1} (k + 1 - 2i) u1_i u2_{k+1-i};
    - the elevation el = atan2(u3, rho): el' = (rho^2 u3' - u3 (rho^2)' / 2) / (rho L^2),
      whose numerator is N_k = sum_{i<=k+1} (k + 1 - 3i/2) rho^2_i u3_{k+1-i};
    - az and el to order k + 1 from their rates at order k (x_{k+1} = x'_k / (k+1)),
      their order 0 from atan2 at the state (:func:`_azimuth`), so a series restarts
      on the branch of the step's start;
    - the products of the law, then l_ref, a constant factor, in one place.
    """
    m = k + 1
    i1, i2, i3, s1, s2, s3 = _thrust_axes(code)
    if k == 0:
        u1 = s1 * A[0, _R + i1]
        u2 = s2 * A[0, _R + i2]
        u3 = s3 * A[0, _R + i3]
        A[0, _U] = u1
        A[0, _U + 1] = u2
        A[0, _U + 2] = u3
        rho2 = u1 * u1 + u2 * u2
        rho = math.sqrt(rho2)
        A[0, _P2] = rho2
        A[0, _IR] = 1.0 / rho
        A[0, _IR2] = 1.0 / rho2
        A[0, _IL] = 1.0 / A[0, _L]
        A[0, _AZ] = _azimuth(X[0], code)
        A[0, _EL] = math.atan2(u3, rho)
    A[m, _U] = s1 * A[m, _R + i1]
    A[m, _U + 1] = s2 * A[m, _R + i2]
    A[m, _U + 2] = s3 * A[m, _R + i3]
    sp = 0.0
    for i in range(m + 1):
        sp += A[i, _U] * A[m - i, _U] + A[i, _U + 1] * A[m - i, _U + 1]
    A[m, _P2] = sp
    if k >= 1:
        sr = 0.0
        sr2 = 0.0
        sl = 0.0
        for j in range(k):
            d = k - j
            sr += (k + j) * A[d, _P2] * A[j, _IR]
            sr2 += A[d, _P2] * A[j, _IR2]
            sl += A[d, _L] * A[j, _IL]
        A[k, _IR] = -sr / (2.0 * k * A[0, _P2])
        A[k, _IR2] = -sr2 / A[0, _P2]
        A[k, _IL] = -sl / A[0, _L]
    sw = 0.0
    sn = 0.0
    for i in range(m + 1):
        sw += (m - 2.0 * i) * A[i, _U] * A[m - i, _U + 1]
        sn += (m - 1.5 * i) * A[i, _P2] * A[m - i, _U + 2]
    A[k, _W] = sw
    A[k, _N] = sn
    sj = 0.0
    saz = 0.0
    snl = 0.0
    for i in range(k + 1):
        sj += A[i, _IR] * A[k - i, _IL]
        saz += A[i, _W] * A[k - i, _IR2]
        snl += A[i, _N] * A[k - i, _IL]
    A[k, _J] = sj
    A[k, _NL] = snl
    A[m, _AZ] = saz / m
    sel = 0.0
    for i in range(k + 1):
        sel += A[i, _NL] * A[k - i, _J]
    A[k, _ELD] = sel
    A[m, _EL] = sel / m
    A[k, _H] = cel * A[k, _EL] + crate * sel
    sg = 0.0
    sb = 0.0
    for i in range(k + 1):
        sg += A[i, _AZ] * A[k - i, _IR]
        sb += A[i, _H] * A[k - i, _J]
    A[k, _G] = caz * sg
    A[k, _B] = sb
    sbu = 0.0
    for i in range(k + 1):
        sbu += A[i, _B] * A[k - i, _U + 2]
    A[k, _BU] = sbu
    a1 = 0.0
    a2 = 0.0
    a3 = 0.0
    for i in range(k + 1):
        g = A[i, _G]
        bu = A[i, _BU]
        a1 += g * A[k - i, _U + 1] - bu * A[k - i, _U]
        a2 += -g * A[k - i, _U] - bu * A[k - i, _U + 1]
        a3 += A[i, _B] * A[k - i, _P2]
    # l_ref is the run's constant reference here; a moving one makes this a product
    A[k, _T + i1] = s1 * (lref * a1)
    A[k, _T + i2] = s2 * (lref * a2)
    A[k, _T + i3] = s3 * (lref * a3)


@njit(cache=True, error_model="numpy", fastmath=_FMA)
def jet_relative(X, A, p, Rn, w1, w2, qref, g1, g2, lref, inv=0.0, yukawa=False,
                 fref=1.0, thrust=0.0, caz=0.0, cel=0.0, crate=0.0):
    """Taylor coefficients 1..p of the relative equations about a constant reference
    into ``X``.

    ``X`` (p + 1, 12) holds the state in row 0 (``[rho1, rho1', rho2, rho2']``); row
    k receives the coefficient of tau^k. ``A`` (p + 1, :data:`NAUX`) receives the auxiliary
    series. Parameters as in :func:`~.equations.rhs_relative_lanes`; in a plasma,
    ``inv`` = L0 / lambda_d, ``yukawa`` the screening law, and ``fref`` the screening
    factor at the reference that the controller divides its charge by (1 when it does
    not compensate). The screening exp(-inv L) follows from E' = -inv L' E. ``thrust``
    is the thrust law's code (``p[CONFIG]``, 0: none) and ``caz, cel, crate`` its gains
    (:func:`thrust_gains`); its series is :func:`_thrust_order`'s.

    The positions are one order ahead of the velocities (x_{k+1} = v_k / (k+1)), so
    L is known to order k+1 when the accelerations of order k are formed, and the
    range rate is L' = sum (j+1) L_{j+1} tau^j: no division by L for it.

    These are the equations of :func:`~.equations.rhs_relative` (Eq. 4.48 in the
    Encke form, the charge law of Eq. 4.18, the thrust laws of Eq. 5.14, 5.21 and
    5.25-5.26 with the weights w1, -w2 of the Coulomb force) written as series: a change to the
    physics there must be made here too. ``tests/test_taylor.py`` holds the first
    coefficient equal to the right-hand side, and the order of the series against
    the extended-precision reference.
    """
    for a in range(3):
        A[0, _R + a] = X[0, a] - X[0, 6 + a]
    rx, ry, rz = A[0, _R], A[0, _R + 1], A[0, _R + 2]
    P0 = rx * rx + ry * ry + rz * rz
    L0 = math.sqrt(P0)
    A[0, _L] = L0
    A[0, _M] = 1.0 / (L0 * L0 * L0)
    _gravity_start(X, A, 0, 0, Rn)
    _gravity_start(X, A, 6, 1, Rn)
    wa0 = 1.0 + A[0, _QA]
    wb0 = 1.0 + A[0, _QA + 1]
    lr2 = lref * lref
    rn2 = Rn * Rn
    for k in range(p):
        m = k + 1
        ik = 1.0 / m
        for a in range(3):
            X[m, a] = X[k, 3 + a] * ik
            X[m, 6 + a] = X[k, 9 + a] * ik
            A[m, _R + a] = X[m, a] - X[m, 6 + a]
        # squares, by symmetry: L^2 to order m, |rho|^2 of both craft to order k
        px = 0.0
        py = 0.0
        pz = 0.0
        ax = 0.0
        ay = 0.0
        az = 0.0
        bx = 0.0
        by = 0.0
        bz = 0.0
        for i in range((k + 1) // 2):
            j = m - i
            px += A[i, 0] * A[j, 0]
            py += A[i, 1] * A[j, 1]
            pz += A[i, 2] * A[j, 2]
            j = k - i
            ax += X[i, 0] * X[j, 0]
            ay += X[i, 1] * X[j, 1]
            az += X[i, 2] * X[j, 2]
            bx += X[i, 6] * X[j, 6]
            by += X[i, 7] * X[j, 7]
            bz += X[i, 8] * X[j, 8]
        h = k // 2
        if k % 2 == 0:
            # m odd: one more pair of L^2; k even: the middle square of |rho|^2
            j = m - h
            Pm = 2.0 * ((px + A[h, 0] * A[j, 0]) + (py + A[h, 1] * A[j, 1])
                        + (pz + A[h, 2] * A[j, 2]))
            sa = 2.0 * (ax + ay + az) + (X[h, 0] * X[h, 0] + X[h, 1] * X[h, 1]
                                         + X[h, 2] * X[h, 2])
            sb = 2.0 * (bx + by + bz) + (X[h, 6] * X[h, 6] + X[h, 7] * X[h, 7]
                                         + X[h, 8] * X[h, 8])
        else:
            # m even: the middle square of L^2
            j = m // 2
            Pm = 2.0 * (px + py + pz) + (A[j, 0] * A[j, 0] + A[j, 1] * A[j, 1]
                                         + A[j, 2] * A[j, 2])
            sa = 2.0 * (ax + ay + az)
            sb = 2.0 * (bx + by + bz)
        # L = sqrt(L^2): 2 L0 L_m = P_m - sum_{i=1}^{m-1} L_i L_{m-i}
        sl = 0.0
        for i in range(1, (m + 1) // 2):
            sl += A[i, _L] * A[m - i, _L]
        sl *= 2.0
        if m % 2 == 0:
            sl += A[m // 2, _L] * A[m // 2, _L]
        A[m, _L] = (Pm - sl) / (2.0 * L0)
        A[m, _DL] = m * A[m, _L]
        if k >= 1:
            A[k, _QA] = (2.0 * Rn * X[k, 0] + sa) / rn2
            A[k, _QA + 1] = (2.0 * Rn * X[k, 6] + sb) / rn2
            A[k, _DQA] = k * A[k, _QA]
            A[k, _DQA + 1] = k * A[k, _QA + 1]
            # powers u = w^a (w = 1 + q, a = -3/2; L^-3 = L^a, a = -3) from
            # w u' = a w' u: k w_0 u_k = sum_{j<k} (a (k-j) w_{k-j} u_j - j u_j w_{k-j})
            ua1 = 0.0
            ua2 = 0.0
            ub1 = 0.0
            ub2 = 0.0
            m1 = 0.0
            m2 = 0.0
            for j in range(k):
                d = k - j
                ua1 += A[d, _DQA] * A[j, _UA]
                ua2 += A[j, _DUA] * A[d, _QA]
                ub1 += A[d, _DQA + 1] * A[j, _UA + 1]
                ub2 += A[j, _DUA + 1] * A[d, _QA + 1]
                m1 += A[d, _DL] * A[j, _M]
                m2 += A[j, _DM] * A[d, _L]
            ua = (-1.5 * ua1 - ua2) / (k * wa0)
            ub = (-1.5 * ub1 - ub2) / (k * wb0)
            mk = (-3.0 * m1 - m2) / (k * L0)
            A[k, _UA] = ua
            A[k, _UA + 1] = ub
            A[k, _DUA] = k * ua
            A[k, _DUA + 1] = k * ub
            A[k, _CA] = -ua
            A[k, _CA + 1] = -ub
            A[k, _M] = mk
            A[k, _DM] = k * mk
            # Q = q_ref - L_ref^2 (C1 (L - L_ref) + C2 L'), Eq. 4.18
            A[k, _Q] = -lr2 * (g1 * A[k, _L] + g2 * (m * A[m, _L])) / fref
        else:
            A[0, _Q] = (qref - lr2 * (g1 * (L0 - lref) + g2 * A[1, _L])) / fref
        if inv != 0.0:
            # plasma: the force sees Q f(L / lambda_d), f = E or E (1 + inv L)
            if k == 0:
                A[0, _E] = math.exp(-inv * L0)
                A[0, _F] = screening_factor(inv * L0, yukawa)
            else:
                se = 0.0
                for j in range(1, k + 1):
                    se += A[j, _DL] * A[k - j, _E]
                A[k, _E] = -inv * se / k
                if yukawa:
                    sf = 0.0
                    for i in range(k + 1):
                        sf += A[i, _E] * A[k - i, _L]
                    A[k, _F] = A[k, _E] + inv * sf
                else:
                    A[k, _F] = A[k, _E]
            sg = 0.0
            for i in range(k + 1):
                sg += A[i, _Q] * A[k - i, _F]
            A[k, _QF] = sg
        else:
            A[k, _QF] = A[k, _Q]
        if thrust != 0.0:
            _thrust_order(X, A, k, thrust, caz, cel, crate, lref)
        # s = Q L^-3, the Coulomb term s r and the gravity (1 - s^-3) rho of both craft
        sq = 0.0
        fx = 0.0
        fy = 0.0
        fz = 0.0
        gax = 0.0
        gay = 0.0
        gaz = 0.0
        gbx = 0.0
        gby = 0.0
        gbz = 0.0
        for i in range(k):
            j = k - i
            sq += A[i, _QF] * A[j, _M]
            si = A[i, _S]
            fx += si * A[j, 0]
            fy += si * A[j, 1]
            fz += si * A[j, 2]
            ca = A[i, _CA]
            gax += ca * X[j, 0]
            gay += ca * X[j, 1]
            gaz += ca * X[j, 2]
            cb = A[i, _CA + 1]
            gbx += cb * X[j, 6]
            gby += cb * X[j, 7]
            gbz += cb * X[j, 8]
        sk = sq + A[k, _QF] * A[0, _M]
        A[k, _S] = sk
        fx += sk * A[0, 0]
        fy += sk * A[0, 1]
        fz += sk * A[0, 2]
        ca = A[k, _CA]
        cb = A[k, _CA + 1]
        gax += ca * X[0, 0]
        gay += ca * X[0, 1]
        gaz += ca * X[0, 2]
        gbx += cb * X[0, 6]
        gby += cb * X[0, 7]
        gbz += cb * X[0, 8]
        # the thrust joins the Coulomb term, as in rhs_relative (zero without thrusters)
        fx += A[k, _T]
        fy += A[k, _T + 1]
        fz += A[k, _T + 2]
        # rho'' = 2 e_z x rho' (in plane) + rho (in plane) + g + w (s r + a_T); the
        # in-plane -rho of the gravity difference cancels the centrifugal +rho exactly
        X[m, 3] = (2.0 * X[k, 4] + Rn * ca + gax + w1 * fx) * ik
        X[m, 4] = (-2.0 * X[k, 3] + gay + w1 * fy) * ik
        X[m, 5] = (gaz - X[k, 2] + w1 * fz) * ik
        X[m, 9] = (2.0 * X[k, 10] + Rn * cb + gbx - w2 * fx) * ik
        X[m, 10] = (-2.0 * X[k, 9] + gby - w2 * fy) * ik
        X[m, 11] = (gbz - X[k, 8] - w2 * fz) * ik


@njit(cache=True, error_model="numpy", fastmath=_FMA)
def jet_linear(X, p, a):
    """Taylor coefficients 1..p of ``y' = A y`` into ``X`` (row 0 the state);
    ``a = [n, A.ravel()]`` as :func:`~.equations.linear_params` builds it."""
    n = X.shape[1]
    for k in range(p):
        ik = 1.0 / (k + 1)
        for i in range(n):
            acc = 0.0
            for j in range(n):
                acc += a[1 + i * n + j] * X[k, j]
            X[k + 1, i] = acc * ik


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FMA)
def _jet(model, X, A, p, prm):
    """Coefficients 1..p of ``model`` about the state in row 0 of ``X``."""
    if model == RELATIVE:
        inv = prm[INV_DEBYE]
        yukawa = prm[YUKAWA] != 0.0
        fref = 1.0
        if inv != 0.0 and prm[COMPENSATE] != 0.0:
            fref = screening_factor(prm[L_REF] * inv, yukawa)
        code, caz, cel, crate = thrust_gains(prm)
        jet_relative(X, A, p, prm[RN], prm[W1], prm[W2], prm[Q_REF], prm[C1], prm[C2],
                     prm[L_REF], inv, yukawa, fref, code, caz, cel, crate)
    else:
        jet_linear(X, p, prm)


@njit(cache=True, error_model="numpy", fastmath=_FMA)
def propagate_fixed(model, y0, prm, p, h, steps):
    """The state after ``steps`` steps of fixed size ``h`` with the series of order
    ``p``: the method without its step rule, for measuring its order of convergence
    (the same coefficients and polynomial evaluation as :func:`integrate_run`, without
    its event at the thrust laws' branch cut: a fixed step must not cross it)."""
    n = y0.size
    X = np.zeros((p + 1, n))
    A = np.zeros((p + 1, NAUX))
    y = np.empty(n)
    for i in range(n):
        X[0, i] = y0[i]
    for _ in range(steps):
        _jet(model, X, A, p, prm)
        _horner(X, p, n, h, y)
        for i in range(n):
            X[0, i] = y[i]
    return y


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FMA)
def _horner(X, p, n, tau, y):
    """``y = sum_k X[k] tau^k`` (Horner), component by component."""
    for i in range(n):
        y[i] = X[p, i]
    for k in range(p - 1, -1, -1):
        for i in range(n):
            y[i] = y[i] * tau + X[k, i]


#: samples evaluated together, at most (the block's buffers)
_BLOCK = 64


@njit(cache=True, error_model="numpy", fastmath=_FMA)
def _sample_block(X, p, n, T, B, acc, out, row):
    """Rows ``row..row+B-1`` of ``out``: the series at the offsets ``T[:B]`` from the
    step's start, by Horner (the operations of :func:`_horner` for each sample).

    Order by order, component by component, samples innermost: the sample loop, padded
    to a multiple of 4 (``T`` is set to zero beyond ``B``), compiles to vector instructions,
    and the 12 components give it independent chains (1.8x a sample loop per
    component with its own Horner pass, measured).
    """
    W = (B + 3) // 4 * 4
    for j in range(B, W):
        T[j] = 0.0
    for i in range(n):
        c = X[p, i]
        o = i * _BLOCK
        for j in range(W):
            acc[o + j] = c
    for k in range(p - 1, -1, -1):
        for i in range(n):
            c = X[k, i]
            o = i * _BLOCK
            for j in range(W):
                acc[o + j] = acc[o + j] * T[j] + c
    for j in range(B):
        for i in range(n):
            out[row + j, i] = acc[i * _BLOCK + j]


@njit(cache=True, error_model="numpy", fastmath=_FMA)
def integrate_run(model, y0, prm, t_eval, rtol, atol, contact, max_steps, out):
    """Integrate one run of ``model`` by Taylor series, sampling at ``t_eval``.

    Arguments as one run of :func:`coulomb_tether.dynamics.engine.integrate_batch`:
    ``y0`` (n,), ``prm`` the parameter vector, ``contact`` the collision distance
    (0: none), ``out`` (len(t_eval), n); rows after a stop are left untouched.

    Returns
    -------
    (status, t_stop, steps)
    """
    n = y0.size
    n_samples = t_eval.size
    if n_samples == 0:                       # nothing to sample: as the pair, untouched
        return 0, 0.0, 0
    t = t_eval[0]
    t_end = t_eval[-1]
    for i in range(n):
        out[0, i] = y0[i]
    if t_end <= t:
        for k in range(1, n_samples):
            for i in range(n):
                out[k, i] = y0[i]
        return 0, t, 0
    p = order(rtol)
    X = np.zeros((p + 1, n))
    A = np.zeros((p + 1, NAUX))
    y = np.empty(n)
    ym = np.empty(n)
    T = np.zeros(_BLOCK)
    acc = np.empty(n * _BLOCK)
    for i in range(n):
        X[0, i] = y0[i]
    collisions = contact > 0.0 and n >= 9
    code = prm[CONFIG] if model == RELATIVE else 0.0
    shrink = math.exp(-2.0 - _SAFETY_EXP / (p - 1))
    floor = atol / rtol
    e1 = 1.0 / (p - 1)
    e2 = 1.0 / p
    kn = 1
    steps = 0
    while t < t_end:
        if steps >= max_steps:
            return 4, t, steps
        _jet(model, X, A, p, prm)
        n0 = 0.0
        n1 = 0.0
        n2 = 0.0
        for i in range(n):
            n0 = max(n0, abs(X[0, i]))
            n1 = max(n1, abs(X[p - 1, i]))
            n2 = max(n2, abs(X[p, i]))
        scale = max(n0, floor)
        # (a zero coefficient gives an infinite radius: the series is the solution)
        h = min((scale / n1) ** e1, (scale / n2) ** e2) * shrink
        if not (h > 0.0):                    # NaN: non-finite coefficients
            return 2, t, steps
        if h < 10.0 * np.abs(np.nextafter(t, np.inf) - t):
            return 3, t, steps
        last = h >= t_end - t
        if last:
            h = t_end - t
        _horner(X, p, n, h, y)
        finite = True
        for i in range(n):
            if not np.isfinite(y[i]):
                finite = False
        if not finite:
            return 2, t, steps
        if code != 0.0 and abs(_azimuth(y, code) - A[0, _AZ]) > math.pi:
            # the thrust law's azimuth (atan2) jumps by 2 pi here and its series does
            # not: the step ends just past the cut, and the next one restarts there
            # on atan2's other branch
            lo, hi = 0.0, h
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                _horner(X, p, n, mid, ym)
                if abs(_azimuth(ym, code) - A[0, _AZ]) > math.pi:
                    hi = mid
                else:
                    lo = mid
            if hi < h:
                h = hi
                last = False
                _horner(X, p, n, h, y)
        steps += 1
        t_new = t_end if last else t + h
        t_lim = t_new
        hit = collisions and distance(y[0], y[1], y[2], y[6], y[7], y[8]) < contact
        if hit:
            # bisect the series for the first crossing of the contact distance
            lo, hi = 0.0, h
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                _horner(X, p, n, mid, ym)
                if distance(ym[0], ym[1], ym[2], ym[6], ym[7], ym[8]) < contact:
                    hi = mid
                else:
                    lo = mid
            t_lim = t + hi
        # the samples of this step, kn..ke-1; those at the step's end are the new state
        ke = kn
        while ke < n_samples and t_eval[ke] <= t_lim:
            ke += 1
        end = ke
        while end > kn and t_eval[end - 1] == t_new:
            end -= 1
        while kn < end:
            B = min(_BLOCK, end - kn)
            for j in range(B):
                T[j] = t_eval[kn + j] - t
            _sample_block(X, p, n, T, B, acc, out, kn)
            kn += B
        while kn < ke:
            for i in range(n):
                out[kn, i] = y[i]
            kn += 1
        if hit:
            return 1, t_lim, steps
        for i in range(n):
            X[0, i] = y[i]
        t = t_new
    return 0, t, steps
