"""The Taylor-series engine: the relative equations and the linear models, to any order.

Each step expands the solution about the current state in its Taylor series, to order
``p``, by automatic differentiation of the right-hand side: every intermediate
quantity of the equations (the separation r, L^2, L, L^-3, the reference L_ref(t),
the commanded charge, the gravity factor 1 - (r/R)^-3 of each craft) carries its own
series, and one more coefficient of each follows from the ones before by the
recurrence of its operation (a product is a Cauchy sum, a power ``w^a`` follows from
``w (w^a)' = a w' w^a``).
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
run keeps the processor's pipelines full. In an ensemble, charge-only runs go
:data:`~.simd.WIDTH` side by side, one per lane of a vector (:func:`jet_lanes`,
:func:`integrate_lanes`): the same source compiled on :mod:`.simd`'s vectors, so every
run gets the bits it gets alone (a series costs a run about a third of its cost alone:
``bench_propagation.py`` prints both).

Covered: every run of the relative equations (charge control in vacuum or in a plasma,
either screening law, with or without the controller's compensation; about a constant,
ramp or smooth reference, with or without feedforward; the inertially fixed
perturbations; the charge limit; without thrusters or with the along-track or
orbit-normal thrust law, whose thrusts scale with L_ref(t)), the constant-coefficient
linear model, and the linear model about a moving reference (:func:`jet_ltv`: its
coefficients are monomials in L_ref, L_ref', L_ref'', with its thrusters, charge limit
and rotating disturbance). The time enters through the reference (a ramp is linear
between its corners, the smooth profile's tanh transitions have their own recurrences)
and the orbit angle that turns the perturbations into Hill axes. Three events a series
does not see end a step, at the first of them: a ramp's corners, the thrust laws'
branch cut (below), and a crossing of the charge limit, found on the polynomial of the
unclipped charge and bisected as a contact is; on a clipped branch the charge is the
constant +-q_max (the linear model's charge input then a series of the reference
alone), and with a limit set the step also stays inside the unclipped charge's own
radius of convergence (a clipped state does not see the reference moving Q). The
inertial form and looser tolerances stay on the Runge-Kutta engine (:mod:`.engine`,
whose :func:`~.engine.integrate_batch` dispatches).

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

from ..control import reference_charge
from ..profiles import _sech2, reference_state
from ..screening import screening_factor
from .equations import distance
from .layout import (C1, C2, COMPENSATE, CONFIG, FEEDFORWARD, GAINS, INV_DEBYE, NPARAM,
                     PERTURB1, PERTURB2, Q_MAX, Q_REF, REF_KIND, REF_RATE, REF_SIG0,
                     REF_SIG1, REF_T0, REF_T1, RN, W1, W2, YUKAWA)
from .ltv import H_DA, H_IDL, H_IDR, H_L0, H_M, H_NB, HEADER, _basis
from .ltv import N as _NX
from .simd import WIDTH, fma, ld, row, splat, st, zero

#: what :func:`integrate_run_lean` and :func:`integrate_run` are compiled for: a lean
#: run (:func:`~.equations.lean`: charge control about a constant reference, no limit,
#: no thrusters or perturbations, in vacuum; or the constant linear model), whose
#: kernels leave the other laws' series and events out (a compile-time constant: numba
#: prunes their branches, so a first radial run compiles less), or any run. A lean run
#: gets the same arithmetic and the same bits from both (no contraction is left to the
#: compiler: :data:`_IEEE`). The rule gives a lean relative run the lean kernel alone and
#: the lanes (:func:`integrate_lanes`) in an ensemble, with the same bits
#: (:func:`~.engine.integrate_series`).
LEAN_SERIES, ANY_SERIES = None, 1
#: model codes the series covers (:data:`~.equations.MODELS`)
RELATIVE, LINEAR, LTV = 0, 2, 3
#: the loosest relative tolerance given to the series: looser ones go to the
#: Runge-Kutta pair, whose steps grow with the tolerance (a series' step is bounded by
#: its radius of convergence, rho / e^2, whatever the tolerance)
RTOL_MAX = 1e-8
#: floating-point contraction only (a * b + c as one fused multiply-add, rounded once):
#: no reassociation, so every sum keeps its order and a run its bits on a machine
_FMA = {"contract"}
#: no contraction: the relative series (:func:`_orders`) compiles to doubles for one run
#: and to vectors for lanes (:func:`jet_lanes`), and the compiler's choice of which
#: products to fuse can differ between the two; its Cauchy sums fuse explicitly
#: (:func:`~.simd.fma`), every other operation is rounded on its own, so a lane gets
#: the bits of its single run
_IEEE = set()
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
_QC = 22        # the commanded charge after the charge limit (Q or the constant +-q_max)
_LR = 23        # L_ref(t0 + tau) (a moving reference)
_LRD = 24       # L_ref'
_LRDD = 25      # L_ref''
_LR2 = 26       # L_ref^2
_QR = 27        # the reference charge q_static L_ref^3 (+ L_ref'' L_ref^2)
_G = 28         # the feedback error C1 (L - L_ref) + C2 (L' - L_ref')
_ER = 29        # exp(-L_ref / lambda_d) (compensation at a moving reference)
_FR = 30        # the screening factor at L_ref, which the controller divides by
_TH = 31        # 31, 32: tanh of the smooth profile's two transitions
_SH = 33        # 33, 34: their sech^2
_EP = 35        # 35..40: the perturbing accelerations of craft 1 and 2 in Hill axes
# the thrust laws (:func:`_thrust_order`), in the frame u of :func:`_thrust_axes`
_U = 41         # 41..43: u
_P2 = 44        # rho^2 = u1^2 + u2^2
_IR = 45        # 1 / rho
_IR2 = 46       # 1 / rho^2
_IL = 47        # 1 / L
_J = 48         # 1 / (rho L)
_W = 49         # u1 u2' - u1' u2 (rho^2 times the azimuth rate)
_AZ = 50        # the azimuth atan2(-u1, u2)
_N = 51         # rho^2 u3' - u3 (rho^2)' / 2 (rho L^2 times the elevation rate)
_NL = 52        # N / L
_EL = 53        # the elevation atan2(u3, rho)
_ELD = 54       # the elevation rate
_H = 55         # c_el el + c_rate el' (the thrust along the elevation axis / l_ref)
_GA = 56        # c_az az / rho
_B = 57         # H / (rho L)
_BU = 58        # B u3
_T = 59         # 59..61: the thrust acceleration in Hill axes
_TL = 62        # 62..64: the thrust acceleration in Hill axes / l_ref
#: columns of the auxiliary series of :func:`jet_relative`
NAUX = 65
#: the charge is at its limit when |Q| is within this fraction of q_max of it: the
#: branch then follows the direction Q moves in (a step ended at a crossing lands
#: there, within the series' accuracy)
_AT_LIMIT = 1e-10
#: points of a step at which the unclipped charge is checked against the limit when a
#: bound on its polynomial does not exclude a crossing
_LIMIT_GRID = 16


@njit(cache=True, error_model="numpy", fastmath=_FMA)
def order(rtol):
    """The order of the series for relative tolerance ``rtol``: ceil(1 - ln(rtol) / 2)."""
    return max(2, int(math.ceil(1.0 - 0.5 * math.log(rtol))))


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FMA)
def covers(model, rtol):
    """True when the series integrates a run of ``model`` at relative tolerance
    ``rtol``: the linear models (constant, or about a moving reference with any
    thrusters) and the relative equations (any thrust law, reference profile, charge
    limit, perturbation or plasma), at ``0 < rtol <=`` :data:`RTOL_MAX`."""
    if not 0.0 < rtol <= RTOL_MAX:      # (rtol = 0, pure absolute: the pair)
        return False
    return model == LINEAR or model == LTV or model == RELATIVE


@njit(cache=True, inline="always", error_model="numpy", fastmath=_IEEE)
def _gravity_start(X, A, o, c, Rn):
    """Order 0 of the gravity series of the craft at state offset ``o`` (column c); on
    doubles or vectors (:func:`_orders`)."""
    x, y, z = ld(X, 0, o), ld(X, 0, o + 1), ld(X, 0, o + 2)
    q = (2.0 * Rn * x + x * x + y * y + z * z) / (Rn * Rn)
    s = math.sqrt(1.0 + q)
    st(A, 0, _QA + c, q)
    st(A, 0, _UA + c, 1.0 / (s * s * s))
    # 1 - s^-3 without cancellation (as :func:`.equations.gravity_difference`)
    st(A, 0, _CA + c, q * (s * s + s + 1.0) / ((s + 1.0) * s * s * s))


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
def _thrust_order(X, A, k, code, caz, cel, crate, lref, moving):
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
    - the products of the law per unit l_ref (columns :data:`_TL`), then l_ref: the
      constant ``lref`` at rest, the reference's series (column :data:`_LR`, from
      :func:`_reference_series`) when it moves (``moving``; Eq. 9.6-9.7, 9.16-9.17).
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
    A[k, _GA] = caz * sg
    A[k, _B] = sb
    sbu = 0.0
    for i in range(k + 1):
        sbu += A[i, _B] * A[k - i, _U + 2]
    A[k, _BU] = sbu
    a1 = 0.0
    a2 = 0.0
    a3 = 0.0
    for i in range(k + 1):
        g = A[i, _GA]
        bu = A[i, _BU]
        a1 += g * A[k - i, _U + 1] - bu * A[k - i, _U]
        a2 += -g * A[k - i, _U] - bu * A[k - i, _U + 1]
        a3 += A[i, _B] * A[k - i, _P2]
    A[k, _TL + i1] = s1 * a1
    A[k, _TL + i2] = s2 * a2
    A[k, _TL + i3] = s3 * a3
    for c in range(3):
        if moving:
            st = 0.0
            for i in range(k + 1):
                st += A[i, _LR] * A[k - i, _TL + c]
            A[k, _T + c] = st
        else:
            A[k, _T + c] = lref * A[k, _TL + c]


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FMA)
def _product(A, p, a, b, dst):
    """Column ``dst`` = the series product of columns ``a`` and ``b``, orders 0..p (a
    Cauchy sum each; ``dst`` may be neither)."""
    for k in range(p + 1):
        s = 0.0
        for i in range(k + 1):
            s += A[i, a] * A[k - i, b]
        A[k, dst] = s


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FMA)
def _quotient(A, k, num, den, quo):
    """Coefficient k of the series quotient N / D (D in column ``den``, the quotient's
    orders below k in column ``quo``), given N's coefficient ``num``:
    (N_k - sum_{i>=1} D_i (N/D)_{k-i}) / D_0."""
    s = 0.0
    for i in range(1, k + 1):
        s += A[i, den] * A[k - i, quo]
    return (num - s) / A[0, den]


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FMA)
def _commanded(A, k, moving, divide, lr2, qref, fref):
    """Coefficient k of the unclipped commanded charge Q = (q_ref - L_ref^2 G) / f_ref
    (Eq. 4.18 and 6.9 about ``L_ref(t)``, divided by the screening at L_ref when the
    controller compensates) from the feedback error G = C1 (L - L_ref) + C2 (L' -
    L_ref') in column :data:`_G` (orders 0..k): the reference's series of
    :func:`_reference_series` when it moves (``divide``: by the series of f(L_ref)),
    else its values ``lr2`` (L_ref^2), ``qref`` and ``fref``."""
    if moving:
        sn = 0.0
        for i in range(k + 1):
            sn += A[i, _LR2] * A[k - i, _G]
        qk = A[k, _QR] - sn
        if divide:
            qk = _quotient(A, k, qk, _FR, _Q)
        return qk
    return _commanded_constant(A, k, lr2, qref, fref)


@njit(cache=True, inline="always", error_model="numpy", fastmath=_IEEE)
def _commanded_constant(A, k, lr2, qref, fref):
    """:func:`_commanded` about a constant reference: ``lr2`` (L_ref^2), ``qref`` and
    ``fref`` its values (doubles or vectors, :func:`_orders`)."""
    if k == 0:
        return (qref - lr2 * ld(A, 0, _G)) / fref
    return -lr2 * ld(A, k, _G) / fref


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FMA)
def _limit_start(q, qmax):
    """``(branch, pending)`` of the charge limit from the unclipped charge ``q`` at a
    step's start: +-1 beyond +-q_max, 0 inside; at the limit (within
    :data:`_AT_LIMIT`) provisionally held there, ``pending`` the direction Q moves in
    (:func:`_limit_follow`)."""
    if abs(abs(q) - qmax) <= _AT_LIMIT * qmax:
        return (1.0 if q > 0.0 else -1.0), True
    if abs(q) > qmax:
        return (1.0 if q > 0.0 else -1.0), False
    return 0.0, False


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FMA)
def _limit_follow(q, branch, pending):
    """``(branch, pending)`` after the unclipped charge's next coefficient ``q``: a
    pending branch is held while Q moves outward, released if inward."""
    if pending and q != 0.0:
        pending = False
        if (q > 0.0) != (branch > 0.0):
            branch = 0.0
    return branch, pending


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FMA)
def _limit_end(branch, pending, q0, qmax):
    """The step's branch: one still pending has Q standing still at the limit, and
    stays clipped only where order 0 was."""
    if pending:
        return branch if abs(q0) > qmax else 0.0
    return branch


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FMA)
def _screening_order(A, k, ln, e, f, inv, yukawa):
    """Order ``k`` of the screening of the length whose series is column ``ln``:
    E = exp(-inv len) into column ``e`` (from E' = -inv len' E) and the screening
    factor f = E, or E (1 + inv len) for Yukawa, into column ``f``
    (:func:`~coulomb_tether.screening.screening_factor` at order 0)."""
    if k == 0:
        A[0, e] = math.exp(-inv * A[0, ln])
        A[0, f] = screening_factor(inv * A[0, ln], yukawa)
        return
    se = 0.0
    for j in range(1, k + 1):
        se += j * A[j, ln] * A[k - j, e]
    A[k, e] = -inv * se / k
    if yukawa:
        sf = 0.0
        for i in range(k + 1):
            sf += A[i, e] * A[k - i, ln]
        A[k, f] = A[k, e] + inv * sf
    else:
        A[k, f] = A[k, e]


@njit(cache=True, error_model="numpy", fastmath=_FMA)
def _reference_series(A, p, t0, prm):
    """The reference's series about ``t0`` into ``A``; returns ``(moving, L_ref,
    q_ref, f_ref)``.

    A reference at rest (constant, or a ramp before or after its motion) needs no
    series: then ``L_ref`` (L0), ``q_ref`` (:func:`~coulomb_tether.control.reference_charge`
    at it, Q0) and ``f_ref`` (the screening factor the controller divides by, 1 when it
    does not compensate) are its values. A moving one fills the columns :data:`_LR`
    .. :data:`_QR` (and :data:`_FR` when the controller compensates in a plasma), to
    order p: a ramp is linear in t between its corners (the steps stop there); the
    smooth profile's transitions follow from T = tanh(u), D = sech^2(u), u = (t -
    t_c) / sigma: T' = D / sigma, D' = -2 T D / sigma (no 1 - T^2, which cancels where
    the transition has saturated), L_ref' = K_L (T_s - T_e) / 2, L_ref'' = K_L (D_s /
    sigma_s - D_e / sigma_e) / 2 and L_ref the integral of L_ref'. Order 0 is
    :func:`~coulomb_tether.profiles.reference_state` at t0.
    """
    kind = prm[REF_KIND]
    qs = prm[Q_REF]
    ff = prm[FEEDFORWARD] != 0.0
    inv = prm[INV_DEBYE]
    yukawa = prm[YUKAWA] != 0.0
    compensate = inv != 0.0 and prm[COMPENSATE] != 0.0
    lr, lrd, lrdd = reference_state(t0, prm)
    if not (kind == 2.0 or (kind == 1.0 and lrd != 0.0)):
        fref = screening_factor(lr * inv, yukawa) if compensate else 1.0
        return False, lr, reference_charge(lr, lrdd, qs, ff), fref
    rate = prm[REF_RATE]
    A[0, _LR] = lr
    A[0, _LRD] = lrd
    A[0, _LRDD] = lrdd
    if kind == 1.0:
        for k in range(1, p + 1):
            A[k, _LR] = rate if k == 1 else 0.0
            A[k, _LRD] = 0.0
            A[k, _LRDD] = 0.0
    else:
        s0, s1 = prm[REF_SIG0], prm[REF_SIG1]
        x0 = (t0 - prm[REF_T0]) / s0
        x1 = (t0 - prm[REF_T1]) / s1
        A[0, _TH] = math.tanh(x0)
        A[0, _TH + 1] = math.tanh(x1)
        A[0, _SH] = _sech2(x0)
        A[0, _SH + 1] = _sech2(x1)
        for k in range(p):
            m = k + 1
            st0 = 0.0
            st1 = 0.0
            for i in range(k + 1):
                st0 += A[i, _TH] * A[k - i, _SH]
                st1 += A[i, _TH + 1] * A[k - i, _SH + 1]
            A[m, _TH] = A[k, _SH] / (s0 * m)
            A[m, _TH + 1] = A[k, _SH + 1] / (s1 * m)
            A[m, _SH] = -2.0 * st0 / (s0 * m)
            A[m, _SH + 1] = -2.0 * st1 / (s1 * m)
            A[m, _LRD] = rate * 0.5 * (A[m, _TH] - A[m, _TH + 1])
            A[m, _LRDD] = rate * (A[m, _SH] / (2.0 * s0) - A[m, _SH + 1] / (2.0 * s1))
            A[m, _LR] = A[k, _LRD] / m
    # q_ref = L_ref^2 (q_static L_ref + L_ref''), the feedforward's term with it
    _product(A, p, _LR, _LR, _LR2)
    A[0, _QR] = reference_charge(lr, lrdd, qs, ff)
    for k in range(1, p + 1):
        sq = 0.0
        for i in range(k + 1):
            sq += A[i, _LR2] * (qs * A[k - i, _LR] + (A[k - i, _LRDD] if ff else 0.0))
        A[k, _QR] = sq
    if compensate:
        # f(inv L_ref) with E_r = exp(-inv L_ref): E_r' = -inv L_ref' E_r
        for k in range(p + 1):
            _screening_order(A, k, _LR, _ER, _FR, inv, yukawa)
    return True, lr, 0.0, 1.0


@njit(cache=True, error_model="numpy", fastmath=_FMA)
def _perturbation_series(A, p, t0, prm):
    """The inertially fixed perturbing accelerations of both craft in Hill axes
    (:func:`~.equations._perturbations_hill`) as series about ``t0`` into the columns
    :data:`_EP`.. (zeros when none is set; :func:`_hill_series`)."""
    k1, k2 = PERTURB1, PERTURB2
    a0, a1, a2 = prm[k1], prm[k1 + 1], prm[k1 + 2]
    b0, b1, b2 = prm[k2], prm[k2 + 1], prm[k2 + 2]
    for k in range(p + 1):
        for c in range(6):
            A[k, _EP + c] = 0.0
    if (a0 == 0.0 and a1 == 0.0 and a2 == 0.0 and b0 == 0.0 and b1 == 0.0
            and b2 == 0.0):
        return
    _hill_series(A, p, t0, a0, a1, a2, _EP)
    _hill_series(A, p, t0, b0, b1, b2, _EP + 3)


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FMA)
def _hill_series(A, p, t0, a0, a1, a2, col):
    """An inertially fixed vector ``(a0, a1, a2)`` in Hill axes as series about ``t0``
    into the columns ``col``..``col + 2``: the axes turn with the orbit angle (tau),
    whose cos and sin follow from C' = -S, S' = C."""
    c = math.cos(t0)
    s = math.sin(t0)
    for k in range(p + 1):
        A[k, col] = c * a0 + s * a1
        A[k, col + 1] = -s * a0 + c * a1
        A[k, col + 2] = a2 if k == 0 else 0.0
        c, s = -s / (k + 1), c / (k + 1)


@njit(cache=True, error_model="numpy", fastmath=_IEEE)
def jet_relative(X, A, p, prm, t0):
    """:func:`_jet_relative` for any run (see there)."""
    return _jet_relative(ANY_SERIES, X, A, p, prm, t0)


@njit(cache=True, error_model="numpy", fastmath=_IEEE)
def jet_lean(X, A, p, prm, t0):
    """:func:`_jet_relative` for a lean run (:data:`LEAN_SERIES`; the caller checked
    :func:`~.equations.lean`)."""
    return _jet_relative(LEAN_SERIES, X, A, p, prm, t0)


@njit(cache=True, inline="always", error_model="numpy", fastmath=_IEEE)
def lean_values(prm, t0):
    """``(Rn, w1, w2, C1, C2, L_ref, q_ref)`` of a lean run at ``t0``: the parameters
    its series reads (a lean run's reference is constant, so they do not change)."""
    lr, _, lrdd = reference_state(t0, prm)
    qref = reference_charge(lr, lrdd, prm[Q_REF], prm[FEEDFORWARD] != 0.0)
    return prm[RN], prm[W1], prm[W2], prm[C1], prm[C2], lr, qref


#: rows of the lanes' parameters (:func:`jet_lanes`): the values of :func:`lean_values`
NLANE_PARAMS = 7


@njit(cache=True, error_model="numpy", fastmath=_IEEE)
def jet_lanes(X, A, p, PL):
    """The series of :data:`~.simd.WIDTH` lean runs side by side, one per vector lane:
    :func:`_jet_relative` for :data:`LEAN_SERIES` on ``X`` (p + 1, 12, WIDTH) and ``A``
    (p + 1, :data:`NAUX`, WIDTH), the parameters of lane l in ``PL[:, l]``
    (:data:`NLANE_PARAMS` rows, :func:`lean_values`). The same source as the single
    run's, compiled on vectors: every lane gets the bits of its run's scalar series."""
    if X.shape[2] != WIDTH or A.shape[2] != WIDTH or PL.shape[1] != WIDTH:
        raise ValueError("jet_lanes: the lanes dimension must be simd.WIDTH")
    _orders(LEAN_SERIES, X, A, p, PL, row(PL, 0), row(PL, 1), row(PL, 2), row(PL, 3),
            row(PL, 4), row(PL, 5), row(PL, 6), 1.0, False)


@njit(cache=True, error_model="numpy", fastmath=_IEEE)
def _jet_relative(kind, X, A, p, prm, t0):
    """Taylor coefficients 1..p of the relative equations into ``X``, about the time
    ``t0`` (tau); returns the charge limit's branch (1 or -1: the charge is held at
    +-q_max; 0: it is not).

    ``X`` (p + 1, 12) holds the state in row 0 (``[rho1, rho1', rho2, rho2']``); row
    k receives the coefficient of tau^k. ``A`` (p + 1, :data:`NAUX`) receives the auxiliary
    series. ``prm`` is the parameter vector (:mod:`~.layout`); in a plasma the
    screening exp(-inv L) (inv = L0 / lambda_d) follows from E' = -inv L' E. The
    thrust law of ``prm[CONFIG]`` (:func:`thrust_gains`), if any, is
    :func:`_thrust_order`'s series.

    The positions are one order ahead of the velocities (x_{k+1} = v_k / (k+1)), so
    L is known to order k+1 when the accelerations of order k are formed, and the
    range rate is L' = sum (j+1) L_{j+1} tau^j: no division by L for it.

    The charge limit is a kink the series cannot see: the branch is decided at the
    step's start from the unclipped Q (at the limit, within :data:`_AT_LIMIT`, from the
    direction of its first nonzero coefficient), and on a clipped branch the charge is
    the constant +-q_max. The unclipped Q stays in column :data:`_Q`, from which
    :func:`integrate_run` ends the step where it crosses the limit.

    These are the equations of :func:`~.equations.rhs_relative` (Eq. 4.48 in the Encke
    form, the charge law of Eq. 4.18 and 6.9 about ``L_ref(t)``, the thrust laws of
    Eq. 5.14, 5.21 and 5.25-5.26 with the weights w1, -w2 of the Coulomb force, the
    perturbations) written as series: a change to the physics there must be made here
    too.
    ``tests/test_taylor.py`` holds the first coefficient equal to the right-hand side,
    and the order of the series against independent integrators.
    """
    if kind is LEAN_SERIES:
        # a constant reference in vacuum: what _reference_series gives at rest
        Rn, w1, w2, g1, g2, lref, qref = lean_values(prm, t0)
        return _orders(LEAN_SERIES, X, A, p, prm, Rn, w1, w2, g1, g2, lref, qref, 1.0,
                       False)
    moving, lref, qref, fref = _reference_series(A, p, t0, prm)
    _perturbation_series(A, p, t0, prm)
    return _orders(ANY_SERIES, X, A, p, prm, prm[RN], prm[W1], prm[W2], prm[C1],
                   prm[C2], lref, qref, fref, moving)


@njit(cache=True, inline="always", error_model="numpy", fastmath=_IEEE)
def _orders(kind, X, A, p, prm, Rn, w1, w2, g1, g2, lref, qref, fref, moving):
    """The recurrences of :func:`_jet_relative`, orders 0..p, on one run (2-D ``X``,
    ``A``: doubles) or on :data:`~.simd.WIDTH` lean runs side by side (3-D: vectors,
    :func:`jet_lanes`). Every array access goes through :func:`~.simd.ld` and
    :func:`~.simd.st`, so one source compiles to both; the laws a lean run lacks (the
    charge limit, the plasma, the thrusters, a moving reference) are written on
    doubles, in branches :data:`LEAN_SERIES` prunes at compile time. The values
    ``Rn, w1, w2, g1, g2, lref, qref`` (doubles or vectors) are :func:`lean_values`'
    (``lref``, ``qref`` and ``fref`` at the step's start when the reference moves)."""
    if kind is LEAN_SERIES:
        pass
    else:
        inv = prm[INV_DEBYE]
        yukawa = prm[YUKAWA] != 0.0
        qmax = prm[Q_MAX]
        code, caz, cel, crate = thrust_gains(prm)
        divide = moving and inv != 0.0 and prm[COMPENSATE] != 0.0
        branch = 0.0
        pending = False         # at the limit: the first moving coefficient decides
    for a in range(3):
        st(A, 0, _R + a, ld(X, 0, a) - ld(X, 0, 6 + a))
    rx, ry, rz = ld(A, 0, _R), ld(A, 0, _R + 1), ld(A, 0, _R + 2)
    P0 = rx * rx + ry * ry + rz * rz
    L0 = math.sqrt(P0)
    st(A, 0, _L, L0)
    st(A, 0, _M, 1.0 / (L0 * L0 * L0))
    _gravity_start(X, A, 0, 0, Rn)
    _gravity_start(X, A, 6, 1, Rn)
    wa0 = 1.0 + ld(A, 0, _QA)
    wb0 = 1.0 + ld(A, 0, _QA + 1)
    lr2 = lref * lref
    rn2 = Rn * Rn
    for k in range(p):
        m = k + 1
        ik = 1.0 / m
        for a in range(3):
            st(X, m, a, ld(X, k, 3 + a) * ik)
            st(X, m, 6 + a, ld(X, k, 9 + a) * ik)
            st(A, m, _R + a, ld(X, m, a) - ld(X, m, 6 + a))
        # squares, by symmetry: L^2 to order m, |rho|^2 of both craft to order k
        px = zero(X)
        py = zero(X)
        pz = zero(X)
        ax = zero(X)
        ay = zero(X)
        az = zero(X)
        bx = zero(X)
        by = zero(X)
        bz = zero(X)
        for i in range((k + 1) // 2):
            j = m - i
            px = fma(ld(A, i, 0), ld(A, j, 0), px)
            py = fma(ld(A, i, 1), ld(A, j, 1), py)
            pz = fma(ld(A, i, 2), ld(A, j, 2), pz)
            j = k - i
            ax = fma(ld(X, i, 0), ld(X, j, 0), ax)
            ay = fma(ld(X, i, 1), ld(X, j, 1), ay)
            az = fma(ld(X, i, 2), ld(X, j, 2), az)
            bx = fma(ld(X, i, 6), ld(X, j, 6), bx)
            by = fma(ld(X, i, 7), ld(X, j, 7), by)
            bz = fma(ld(X, i, 8), ld(X, j, 8), bz)
        h = k // 2
        xa, ya, za = ld(X, h, 0), ld(X, h, 1), ld(X, h, 2)
        xb, yb, zb = ld(X, h, 6), ld(X, h, 7), ld(X, h, 8)
        if k % 2 == 0:
            # m odd: one more pair of L^2; k even: the middle square of |rho|^2
            j = m - h
            Pm = 2.0 * ((px + ld(A, h, 0) * ld(A, j, 0)) + (py + ld(A, h, 1) * ld(A, j, 1))
                        + (pz + ld(A, h, 2) * ld(A, j, 2)))
            sa = 2.0 * (ax + ay + az) + (xa * xa + ya * ya + za * za)
            sb = 2.0 * (bx + by + bz) + (xb * xb + yb * yb + zb * zb)
        else:
            # m even: the middle square of L^2
            j = m // 2
            rjx, rjy, rjz = ld(A, j, 0), ld(A, j, 1), ld(A, j, 2)
            Pm = 2.0 * (px + py + pz) + (rjx * rjx + rjy * rjy + rjz * rjz)
            sa = 2.0 * (ax + ay + az)
            sb = 2.0 * (bx + by + bz)
        # L = sqrt(L^2): 2 L0 L_m = P_m - sum_{i=1}^{m-1} L_i L_{m-i}
        sl = zero(X)
        for i in range(1, (m + 1) // 2):
            sl = fma(ld(A, i, _L), ld(A, m - i, _L), sl)
        sl *= 2.0
        if m % 2 == 0:
            lh = ld(A, m // 2, _L)
            sl = fma(lh, lh, sl)
        Lm = (Pm - sl) / (2.0 * L0)
        st(A, m, _L, Lm)
        st(A, m, _DL, m * Lm)
        if k >= 1:
            st(A, k, _QA, (2.0 * Rn * ld(X, k, 0) + sa) / rn2)
            st(A, k, _QA + 1, (2.0 * Rn * ld(X, k, 6) + sb) / rn2)
            st(A, k, _DQA, k * ld(A, k, _QA))
            st(A, k, _DQA + 1, k * ld(A, k, _QA + 1))
            # powers u = w^a (w = 1 + q, a = -3/2; L^-3 = L^a, a = -3) from
            # w u' = a w' u: k w_0 u_k = sum_{j<k} (a (k-j) w_{k-j} u_j - j u_j w_{k-j})
            ua1 = zero(X)
            ua2 = zero(X)
            ub1 = zero(X)
            ub2 = zero(X)
            m1 = zero(X)
            m2 = zero(X)
            for j in range(k):
                d = k - j
                ua1 = fma(ld(A, d, _DQA), ld(A, j, _UA), ua1)
                ua2 = fma(ld(A, j, _DUA), ld(A, d, _QA), ua2)
                ub1 = fma(ld(A, d, _DQA + 1), ld(A, j, _UA + 1), ub1)
                ub2 = fma(ld(A, j, _DUA + 1), ld(A, d, _QA + 1), ub2)
                m1 = fma(ld(A, d, _DL), ld(A, j, _M), m1)
                m2 = fma(ld(A, j, _DM), ld(A, d, _L), m2)
            ua = (-1.5 * ua1 - ua2) / (k * wa0)
            ub = (-1.5 * ub1 - ub2) / (k * wb0)
            mk = (-3.0 * m1 - m2) / (k * L0)
            st(A, k, _UA, ua)
            st(A, k, _UA + 1, ub)
            st(A, k, _DUA, k * ua)
            st(A, k, _DUA + 1, k * ub)
            st(A, k, _CA, -ua)
            st(A, k, _CA + 1, -ub)
            st(A, k, _M, mk)
            st(A, k, _DM, k * mk)
        # the commanded charge Q = q_ref - L_ref^2 (C1 (L - L_ref) + C2 (L' - L_ref')),
        # Eq. 4.18 and 6.9, divided by the screening at L_ref when compensating
        if kind is LEAN_SERIES:
            if k >= 1:
                ge = g1 * ld(A, k, _L) + g2 * (m * ld(A, m, _L))
            else:
                ge = g1 * (L0 - lref) + g2 * ld(A, 1, _L)
            st(A, k, _G, ge)
            qc = _commanded_constant(A, k, lr2, qref, fref)
            st(A, k, _Q, qc)
            st(A, k, _QC, qc)
            st(A, k, _QF, qc)
        else:
            if moving:
                if k == 0:
                    ge = g1 * (L0 - A[0, _LR]) + g2 * (A[1, _L] - A[0, _LRD])
                else:
                    ge = g1 * (A[k, _L] - A[k, _LR]) + g2 * (m * A[m, _L] - A[k, _LRD])
            elif k >= 1:
                ge = g1 * A[k, _L] + g2 * (m * A[m, _L])
            else:
                ge = g1 * (L0 - lref) + g2 * A[1, _L]
            A[k, _G] = ge
            A[k, _Q] = _commanded(A, k, moving, divide, lr2, qref, fref)
            qc = A[k, _Q]
            if qmax > 0.0:
                if k == 0:
                    # order 0 is clipped as the right-hand side clips it, on any branch
                    branch, pending = _limit_start(qc, qmax)
                    if abs(qc) > qmax:
                        qc = qmax if qc > 0.0 else -qmax
                else:
                    branch, pending = _limit_follow(qc, branch, pending)
                    if branch != 0.0:
                        qc = 0.0
            A[k, _QC] = qc
            if inv != 0.0:
                # plasma: the force sees Q f(L / lambda_d), f = E or E (1 + inv L)
                _screening_order(A, k, _L, _E, _F, inv, yukawa)
                sg = 0.0
                for i in range(k + 1):
                    sg += A[i, _QC] * A[k - i, _F]
                A[k, _QF] = sg
            else:
                A[k, _QF] = qc
            if code != 0.0:
                _thrust_order(X, A, k, code, caz, cel, crate, lref, moving)
        # s = Q L^-3, the Coulomb term s r and the gravity (1 - s^-3) rho of both craft
        sq = zero(X)
        fx = zero(X)
        fy = zero(X)
        fz = zero(X)
        gax = zero(X)
        gay = zero(X)
        gaz = zero(X)
        gbx = zero(X)
        gby = zero(X)
        gbz = zero(X)
        for i in range(k):
            j = k - i
            sq = fma(ld(A, i, _QF), ld(A, j, _M), sq)
            si = ld(A, i, _S)
            fx = fma(si, ld(A, j, 0), fx)
            fy = fma(si, ld(A, j, 1), fy)
            fz = fma(si, ld(A, j, 2), fz)
            ca = ld(A, i, _CA)
            gax = fma(ca, ld(X, j, 0), gax)
            gay = fma(ca, ld(X, j, 1), gay)
            gaz = fma(ca, ld(X, j, 2), gaz)
            cb = ld(A, i, _CA + 1)
            gbx = fma(cb, ld(X, j, 6), gbx)
            gby = fma(cb, ld(X, j, 7), gby)
            gbz = fma(cb, ld(X, j, 8), gbz)
        sk = sq + ld(A, k, _QF) * ld(A, 0, _M)
        st(A, k, _S, sk)
        fx = fma(sk, ld(A, 0, 0), fx)
        fy = fma(sk, ld(A, 0, 1), fy)
        fz = fma(sk, ld(A, 0, 2), fz)
        ca = ld(A, k, _CA)
        cb = ld(A, k, _CA + 1)
        gax = fma(ca, ld(X, 0, 0), gax)
        gay = fma(ca, ld(X, 0, 1), gay)
        gaz = fma(ca, ld(X, 0, 2), gaz)
        gbx = fma(cb, ld(X, 0, 6), gbx)
        gby = fma(cb, ld(X, 0, 7), gby)
        gbz = fma(cb, ld(X, 0, 8), gbz)
        if kind is LEAN_SERIES:
            pass
        elif code != 0.0:
            # the thrust joins the Coulomb term, as in rhs_relative
            fx += A[k, _T]
            fy += A[k, _T + 1]
            fz += A[k, _T + 2]
        # rho'' = 2 e_z x rho' (in plane) + rho (in plane) + g + w (s r + a_T) + e; the
        # in-plane -rho of the gravity difference cancels the centrifugal +rho exactly
        # (e, the perturbations' series, is zero in a lean run's A)
        st(X, m, 3, (2.0 * ld(X, k, 4) + Rn * ca + gax + w1 * fx + ld(A, k, _EP)) * ik)
        st(X, m, 4, (-2.0 * ld(X, k, 3) + gay + w1 * fy + ld(A, k, _EP + 1)) * ik)
        st(X, m, 5, (gaz - ld(X, k, 2) + w1 * fz + ld(A, k, _EP + 2)) * ik)
        st(X, m, 9, (2.0 * ld(X, k, 10) + Rn * cb + gbx - w2 * fx + ld(A, k, _EP + 3)) * ik)
        st(X, m, 10, (-2.0 * ld(X, k, 9) + gby - w2 * fy + ld(A, k, _EP + 4)) * ik)
        st(X, m, 11, (gbz - ld(X, k, 8) - w2 * fz + ld(A, k, _EP + 5)) * ik)
    if kind is LEAN_SERIES:
        return 0.0
    return _limit_end(branch, pending, A[0, _Q], qmax)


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
def _ltv_columns(nb, m):
    """The columns of :func:`jet_ltv`'s auxiliary series after the :data:`NAUX` it shares
    with :func:`jet_relative` (the reference, the charge), for ``nb`` monomial blocks and
    ``m`` inputs: the monomials c_b; L_ref l0, its reciprocal, L_ref' l0, L_ref'' l0 and
    a product's scratch; the series of A0, B, K, d, E; the inputs u; the disturbance w
    in Hill axes; the clipped charge input / l0. The last entry is the total."""
    oc = NAUX
    ol = oc + nb
    oa = ol + 5
    ob = oa + _NX * _NX
    ok = ob + _NX * m
    od = ok + m * _NX
    oe = od + _NX
    ou = oe + _NX * 3
    ow = ou + m
    ov = ow + 3
    return oc, ol, oa, ob, ok, od, oe, ou, ow, ov, ov + 1


@njit(cache=True, error_model="numpy", fastmath=_FMA)
def naux(model, prm):
    """Columns of the auxiliary series a run of ``model`` needs (:data:`NAUX`, more for
    :func:`jet_ltv`, by its blocks and inputs)."""
    if model == LTV:
        return _ltv_columns(int(prm[NPARAM + H_NB]), int(prm[NPARAM + H_M]))[-1]
    return NAUX


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FMA)
def _blend(A, k, prm, nb, src, size, dst):
    """Order k of ``sum_b c_b(t) M_b`` (the monomials' series in the columns from
    :data:`NAUX`, the blocks M_b of ``size`` entries from ``prm[src]``) into the
    columns ``dst``..``dst + size - 1``."""
    for q in range(size):
        A[k, dst + q] = 0.0
    for b in range(nb):
        cb = A[k, NAUX + b]
        if cb != 0.0:
            o = src + b * size
            for q in range(size):
                A[k, dst + q] += cb * prm[o + q]


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FMA)
def _times_power(A, p, col, f, e, tmp):
    """Column ``col`` times the series of column ``f``, ``e`` times (``tmp`` scratch):
    integer powers by repeated products, which hold where the factor passes through 0
    (L_ref' and L_ref'' at rest), unlike the power recurrence's division by it."""
    for _ in range(e):
        _product(A, p, col, f, tmp)
        for k in range(p + 1):
            A[k, col] = A[k, tmp]


@njit(cache=True, error_model="numpy", fastmath=_FMA)
def jet_ltv(X, A, p, prm, t0):
    """Taylor coefficients 1..p of the linear model about a moving reference into ``X``,
    about the time ``t0`` (tau); returns the charge limit's branch as
    :func:`jet_relative` does.

    ``x' = sum_b c_b(t) (A0_b x + B_b u + d_b + E_b w(t))``, the model of
    :func:`~.ltv.rhs_ltv` with ``prm`` its parameter vector (:func:`~.ltv.ltv_params`),
    ``X`` (p + 1, 6), ``A`` (p + 1, :func:`naux`). The monomials c_b = (L_ref l0)^i
    (L_ref' l0)^j (L_ref'' l0)^k are series from the reference's
    (:func:`_reference_series`; constants at a reference at rest), negative powers of
    L_ref through its reciprocal (a series division). The thrusts are u_j = sum_b c_b
    K_b x; the charge input is the controller's law at L = L_ref + dL / l0 (as
    :func:`~.ltv.ltv_inputs`): unclipped, (Q f_ref - q_ref) l0 / L_ref^2 with Q =
    (q_ref - L_ref^2 G) / f_ref is -(C1 dL + C2 dL') whatever the reference and the
    compensation; clipped, (+-q_max f_ref - q_ref) l0 / L_ref^2, a series of the
    reference alone. The unclipped Q stays in column :data:`_Q`, decides the branch
    as in :func:`jet_relative`, and ends a step at a crossing of the limit
    (:func:`integrate_run`). w(t) is the inertially fixed disturbance in Hill axes
    (:func:`_hill_series`).
    """
    h = NPARAM
    m, nb, l0 = int(prm[h + H_M]), int(prm[h + H_NB]), prm[h + H_L0]
    idl, idr = int(prm[h + H_IDL]), int(prm[h + H_IDR])
    g1, g2 = prm[C1], prm[C2]
    qmax = prm[Q_MAX]
    oc, ol, oa, ob, ok, od, oe, ou, ow, ov, _ = _ltv_columns(nb, m)
    pe = h + HEADER
    pa = pe + 3 * nb
    pb = pa + nb * _NX * _NX
    pk = pb + nb * _NX * m
    pd = pk + nb * m * _NX
    pw = pd + nb * _NX
    moving, lref, qref, fref = _reference_series(A, p, t0, prm)
    divide = moving and prm[INV_DEBYE] != 0.0 and prm[COMPENSATE] != 0.0
    top = p if moving else 0            # the highest order of the coefficients' series
    if moving:
        for k in range(p + 1):
            A[k, ol] = l0 * A[k, _LR]
            A[k, ol + 2] = l0 * A[k, _LRD]
            A[k, ol + 3] = l0 * A[k, _LRDD]
        for k in range(p + 1):
            A[k, ol + 1] = _quotient(A, k, 1.0 if k == 0 else 0.0, ol, ol + 1)
        for b in range(nb):
            col = oc + b
            for k in range(p + 1):
                A[k, col] = 1.0 if k == 0 else 0.0
            e = int(prm[pe + 3 * b])
            _times_power(A, p, col, ol if e > 0 else ol + 1, abs(e), ol + 4)
            _times_power(A, p, col, ol + 2, int(prm[pe + 3 * b + 1]), ol + 4)
            _times_power(A, p, col, ol + 3, int(prm[pe + 3 * b + 2]), ol + 4)
    else:
        _basis(prm, nb, lref * l0, 0.0, 0.0, A[0, oc:oc + nb])
    for k in range(top + 1):
        _blend(A, k, prm, nb, pa, _NX * _NX, oa)
        _blend(A, k, prm, nb, pb, _NX * m, ob)
        _blend(A, k, prm, nb, pk, m * _NX, ok)
        _blend(A, k, prm, nb, pd, _NX, od)
        _blend(A, k, prm, nb, pw, _NX * 3, oe)
    da0, da1, da2 = prm[h + H_DA], prm[h + H_DA + 1], prm[h + H_DA + 2]
    disturbed = da0 != 0.0 or da1 != 0.0 or da2 != 0.0
    if disturbed:
        _hill_series(A, p, t0, da0, da1, da2, ow)
    # the charge: feedback error G = (C1 dL + C2 dL') / l0, unclipped Q, the branch
    e0 = g1 * X[0, idl] + g2 * X[0, idr]
    A[0, _G] = e0 / l0
    A[0, _Q] = _commanded(A, 0, moving, divide, lref * lref, qref, fref)
    branch = 0.0
    pending = False
    if qmax > 0.0:
        branch, pending = _limit_start(A[0, _Q], qmax)
    clipped0 = qmax > 0.0 and abs(A[0, _Q]) > qmax
    if branch != 0.0:
        # the clipped input / l0: (branch q_max f_ref - q_ref) / L_ref^2
        if moving:
            for k in range(p):
                fk = (A[k, _FR] if divide else (1.0 if k == 0 else 0.0))
                A[k, ov] = _quotient(A, k, branch * qmax * fk - A[k, _QR], _LR2, ov)
        else:
            A[0, ov] = (branch * qmax * fref - qref) / (lref * lref)
            for k in range(1, p):
                A[k, ov] = 0.0
    for k in range(p):
        if k == 0:
            ek = e0
        else:
            ek = g1 * X[k, idl] + g2 * X[k, idr]
            A[k, _G] = ek / l0
            A[k, _Q] = _commanded(A, k, moving, divide, lref * lref, qref, fref)
            if qmax > 0.0:
                branch, pending = _limit_follow(A[k, _Q], branch, pending)
        lk = min(k, top)
        # the inputs of order k: the thrusts K x, the charge's
        for j in range(1, m):
            acc = 0.0
            for l in range(lk + 1):
                o = ok + j * _NX
                for i in range(_NX):
                    acc += A[l, o + i] * X[k - l, i]
            A[k, ou + j] = acc
        if branch != 0.0 and (k > 0 or clipped0):
            A[k, ou] = l0 * A[k, ov]
        else:
            A[k, ou] = -ek
        ik = 1.0 / (k + 1)
        for i in range(_NX):
            acc = A[k, od + i] if k <= top else 0.0
            for l in range(lk + 1):
                o = oa + i * _NX
                for j in range(_NX):
                    acc += A[l, o + j] * X[k - l, j]
                o = ob + i * m
                for j in range(m):
                    acc += A[l, o + j] * A[k - l, ou + j]
                if disturbed:
                    o = oe + i * 3
                    for c in range(3):
                        acc += A[l, o + c] * A[k - l, ow + c]
            X[k + 1, i] = acc * ik
    return _limit_end(branch, pending, A[0, _Q], qmax)


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FMA)
def _jet(model, X, A, p, prm, t):
    """Coefficients 1..p of ``model`` about the state in row 0 of ``X`` at time ``t``;
    returns the charge limit's branch (:func:`jet_relative`, :func:`jet_ltv`; 0 for the
    constant-coefficient linear model)."""
    return _jet_kind(ANY_SERIES, model, X, A, p, prm, t)


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FMA)
def _jet_kind(kind, model, X, A, p, prm, t):
    """:func:`_jet` compiled for ``kind`` (:data:`LEAN_SERIES` or :data:`ANY_SERIES`)."""
    if model == RELATIVE:
        return _jet_relative(kind, X, A, p, prm, t)
    if kind is LEAN_SERIES:
        pass
    elif model == LTV:
        return jet_ltv(X, A, p, prm, t)
    jet_linear(X, p, prm)
    return 0.0


@njit(cache=True, error_model="numpy", fastmath=_FMA)
def propagate_fixed(model, y0, prm, p, h, steps):
    """The state after ``steps`` steps of fixed size ``h`` with the series of order
    ``p``: the method without its step rule, for measuring its order of convergence
    (the same coefficients and polynomial evaluation as :func:`integrate_run`), from
    t = 0 and without its events (ramp corners, the charge limit, the thrust laws'
    branch cut: a fixed step must not cross them)."""
    n = y0.size
    X = np.zeros((p + 1, n))
    A = np.zeros((p + 1, naux(model, prm)))
    y = np.empty(n)
    for i in range(n):
        X[0, i] = y0[i]
    for s in range(steps):
        _jet(model, X, A, p, prm, s * h)
        _horner(X, p, n, h, y)
        for i in range(n):
            X[0, i] = y[i]
    return y


@njit(cache=True, inline="always", error_model="numpy", fastmath=_IEEE)
def _horner(X, p, n, tau, y):
    """``y = sum_k X[k] tau^k`` (Horner), component by component."""
    for i in range(n):
        y[i] = X[p, i]
    for k in range(p - 1, -1, -1):
        for i in range(n):
            y[i] = fma(y[i], tau, X[k, i])


#: samples evaluated together, at most (the block's buffers): a multiple of two vectors
_BLOCK = 64
_GROUPS = _BLOCK // WIDTH


@njit(cache=True, error_model="numpy", fastmath=_IEEE)
def _sample_block(X, p, n, T, B, acc, out, row_):
    """Rows ``row_..row_+B-1`` of ``out``: the series at the offsets of the first ``B``
    entries of ``T`` (:data:`_GROUPS`, :data:`~.simd.WIDTH`) from the step's start, by
    Horner (the operations of :func:`_horner` for each sample).

    The samples go :data:`~.simd.WIDTH` to a vector, two vectors at a time, and four
    components share each pass: eight Horner chains in registers, each order one
    fused multiply-add per chain (2.5x the sample loop over a buffer it replaces,
    measured; the same bits). The lanes beyond ``B`` (up to the next pair of vectors)
    compute on whatever ``T`` holds there and are not copied out; ``acc`` (n + 3,
    :data:`_GROUPS`, WIDTH) receives the blocks, components past ``n - 1`` repeating
    the last one.
    """
    if T.shape[1] != WIDTH or acc.shape[2] != WIDTH or acc.shape[0] < n + 3:
        raise ValueError("_sample_block: buffers of the wrong shape (_sample_buffers)")
    groups = (B + WIDTH - 1) // WIDTH
    for g0 in range(0, groups, 2):
        g1 = g0 + 1
        t0 = row(T, g0)
        t1 = row(T, g1)
        for i0 in range(0, n, 4):
            i1 = min(i0 + 1, n - 1)
            i2 = min(i0 + 2, n - 1)
            i3 = min(i0 + 3, n - 1)
            a0 = splat(X[p, i0])
            a1 = splat(X[p, i1])
            a2 = splat(X[p, i2])
            a3 = splat(X[p, i3])
            b0, b1, b2, b3 = a0, a1, a2, a3
            for k in range(p - 1, -1, -1):
                c0, c1, c2, c3 = X[k, i0], X[k, i1], X[k, i2], X[k, i3]
                a0 = fma(a0, t0, c0)
                a1 = fma(a1, t0, c1)
                a2 = fma(a2, t0, c2)
                a3 = fma(a3, t0, c3)
                b0 = fma(b0, t1, c0)
                b1 = fma(b1, t1, c1)
                b2 = fma(b2, t1, c2)
                b3 = fma(b3, t1, c3)
            st(acc, i0, g0, a0)
            st(acc, i0 + 1, g0, a1)
            st(acc, i0 + 2, g0, a2)
            st(acc, i0 + 3, g0, a3)
            st(acc, i0, g1, b0)
            st(acc, i0 + 1, g1, b1)
            st(acc, i0 + 2, g1, b2)
            st(acc, i0 + 3, g1, b3)
    for j in range(B):
        g = j // WIDTH
        lane = j - g * WIDTH
        for i in range(n):
            out[row_ + j, i] = acc[i, g, lane]


@njit(cache=True, inline="always", error_model="numpy", fastmath=_IEEE)
def _sample_buffers(n):
    """The buffers of :func:`_sample_block`: the offsets ``T`` and the blocks ``acc``."""
    return np.zeros((_GROUPS, WIDTH)), np.empty((n + 3, _GROUPS, WIDTH))


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FMA)
def _ramp_corner(prm, t, t_new):
    """The first corner of a ramp reference inside (t, t_new), else ``t_new``: a step
    ends there, as the series of one side does not hold on the other."""
    if prm[REF_KIND] == 1.0:
        if t < prm[REF_T0] < t_new:
            return prm[REF_T0]
        if t < prm[REF_T1] < t_new:
            return prm[REF_T1]
    return t_new


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FMA)
def _limit_gap(A, p, tau, branch, qmax):
    """How far the unclipped charge (column :data:`_Q`, known to order p - 1) at ``tau``
    is from leaving its branch: q_max - |Q| on the unclipped one, +-Q - q_max on a
    clipped one (< 0: left)."""
    q = A[p - 1, _Q]
    for k in range(p - 2, -1, -1):
        q = q * tau + A[k, _Q]
    if branch == 0.0:
        return qmax - abs(q)
    return branch * q - qmax


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FMA)
def _charge_radius(A, p, qmax):
    """The radius of convergence of the unclipped charge's series (to order p - 1, the
    rule of the state's on its last two coefficients, scale max(|Q_0|, q_max)).

    The branch is read from this polynomial, so a step must not outrun it: on a clipped
    branch the state does not see the reference that moves Q (a smooth profile's
    transition), and its own radius would stride past the release unseen.
    """
    s = max(abs(A[0, _Q]), qmax)
    return min((s / abs(A[p - 2, _Q])) ** (1.0 / (p - 2)),
               (s / abs(A[p - 1, _Q])) ** (1.0 / (p - 1)))


@njit(cache=True, error_model="numpy", fastmath=_FMA)
def _limit_crossing(A, p, h, branch, qmax):
    """The step, shortened to the first time in (0, h] the unclipped charge crosses the
    limit (onto or off a clipped branch), or ``h``.

    Excluded at once where |Q(tau) - Q_0| <= sum_k |Q_k| tau^k leaves the limit out of
    reach over the step; else the gap (:func:`_limit_gap`) is checked at
    :data:`_LIMIT_GRID` points of the step and the first crossing bisected, as a
    contact is.
    """
    b = 0.0
    for k in range(p - 1, 0, -1):
        b = (b + abs(A[k, _Q])) * h
    q0 = A[0, _Q]
    if (abs(q0) + b < qmax) if branch == 0.0 else (branch * q0 - b > qmax):
        return h
    lo = 0.0
    for j in range(1, _LIMIT_GRID + 1):
        hi = h * j / _LIMIT_GRID
        if _limit_gap(A, p, hi, branch, qmax) < 0.0:
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                if _limit_gap(A, p, mid, branch, qmax) < 0.0:
                    hi = mid
                else:
                    lo = mid
            return hi
        lo = hi
    return h


@njit(cache=True, error_model="numpy", fastmath=_FMA)
def _cut_crossing(X, p, n, h, code, az0, ym):
    """The step, shortened to just past the thrust law's branch cut if the series
    crosses it in (0, h], or ``h``.

    atan2 jumps by 2 pi at the cut and the azimuth's series (``az0`` its order 0) does
    not: where atan2 at the step's end is more than pi from az0 the cut lies inside,
    and it is bisected on the series (``ym`` scratch); the step ends at the bisection's
    upper end, so the next one restarts from atan2 on the other branch. (An azimuth
    that crosses the cut and comes back inside one step is not seen: the test reads
    the step's end only.)
    """
    _horner(X, p, n, h, ym)
    if not abs(_azimuth(ym, code) - az0) > math.pi:
        return h
    lo, hi = 0.0, h
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        _horner(X, p, n, mid, ym)
        if abs(_azimuth(ym, code) - az0) > math.pi:
            hi = mid
        else:
            lo = mid
    return hi


@njit(cache=True, error_model="numpy", fastmath=_IEEE)
def integrate_run(model, y0, prm, t_eval, rtol, atol, contact, max_steps, out):
    """:func:`_integrate_run` for any run the series covers."""
    return _integrate_run(ANY_SERIES, model, y0, prm, t_eval, rtol, atol, contact,
                          max_steps, out)


@njit(cache=True, error_model="numpy", fastmath=_IEEE)
def integrate_run_lean(model, y0, prm, t_eval, rtol, atol, contact, max_steps, out):
    """:func:`_integrate_run` for a lean run (:data:`LEAN_SERIES`; the caller checked
    :func:`~.equations.lean`, or that the model is the constant linear one): the
    arithmetic of :func:`integrate_run` (to the last bits, :data:`LEAN_SERIES`), with
    less to compile."""
    return _integrate_run(LEAN_SERIES, model, y0, prm, t_eval, rtol, atol, contact,
                          max_steps, out)


@njit(cache=True, inline="always", error_model="numpy", fastmath=_IEEE)
def _begin(y0, t_eval, out):
    """Row 0 of a run's samples; ``(True, t_stop)`` when the run ends there (no samples:
    as the pair, untouched; an empty span: every sample is ``y0``), else
    ``(False, t_eval[0])``."""
    n = y0.size
    n_samples = t_eval.size
    if n_samples == 0:
        return True, 0.0
    t = t_eval[0]
    for i in range(n):
        out[0, i] = y0[i]
    if t_eval[-1] <= t:
        for k in range(1, n_samples):
            for i in range(n):
                out[k, i] = y0[i]
        return True, t
    return False, t


@njit(cache=True, inline="always", error_model="numpy", fastmath=_IEEE)
def _step_rule(p, rtol, atol):
    """The constants of :func:`_radius_step` for order ``p``: ``(floor, e1, e2,
    shrink)``, the scale's floor atol/rtol, the exponents 1/(p-1) and 1/p and the
    Jorba-Zou safety exp(-2 - 0.7/(p-1))."""
    return (atol / rtol, 1.0 / (p - 1), 1.0 / p,
            math.exp(-2.0 - _SAFETY_EXP / (p - 1)))


@njit(cache=True, inline="always", error_model="numpy", fastmath=_IEEE)
def _clip_step(h, t, t_end):
    """``(code, h, t_new)`` for a step of size ``h`` from ``t``: code 2 for a NaN step
    (non-finite coefficients), 3 for a step lost in the rounding of ``t``, else -1
    with the step cut at ``t_end``."""
    if not (h > 0.0):
        return 2, h, t
    if h < 10.0 * np.abs(np.nextafter(t, np.inf) - t):
        return 3, h, t
    if h >= t_end - t:
        return -1, t_end - t, t_end
    return -1, h, t + h


@njit(cache=True, inline="always", error_model="numpy", fastmath=_IEEE)
def _radius_step(X, p, n, floor, e1, e2, shrink):
    """The Jorba-Zou step of the series in ``X`` (module docstring): the radius from
    the last two coefficients, times ``shrink``; NaN for non-finite coefficients, and
    infinite when both are zero (the series is the solution)."""
    n0 = 0.0
    n1 = 0.0
    n2 = 0.0
    for i in range(n):
        n0 = max(n0, abs(X[0, i]))
        n1 = max(n1, abs(X[p - 1, i]))
        n2 = max(n2, abs(X[p, i]))
    scale = max(n0, floor)
    return min((scale / n1) ** e1, (scale / n2) ** e2) * shrink


@njit(cache=True, inline="always", error_model="numpy", fastmath=_IEEE)
def _advance(X, p, n, t, h, t_new, t_eval, kn, out, T, acc, y, ym, contact):
    """Take the step of size ``h`` from ``t`` to ``t_new``: the new state into ``y``,
    the samples it holds into ``out`` from row ``kn``; with a contact distance
    (``contact > 0``), the first crossing is bisected on the series and the samples
    stop there. Returns ``(code, kn, t_lim)``: code 2 for a non-finite state (nothing
    written), 1 for a contact at ``t_lim``, else 0 (``t_lim = t_new``); ``kn`` the
    next sample's row."""
    n_samples = t_eval.size
    _horner(X, p, n, h, y)
    for i in range(n):
        if not np.isfinite(y[i]):
            return 2, kn, t
    t_lim = t_new
    hit = contact > 0.0 and n >= 9 and \
        distance(y[0], y[1], y[2], y[6], y[7], y[8]) < contact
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
            g = j // WIDTH
            T[g, j - g * WIDTH] = t_eval[kn + j] - t
        _sample_block(X, p, n, T, B, acc, out, kn)
        kn += B
    while kn < ke:
        for i in range(n):
            out[kn, i] = y[i]
        kn += 1
    return (1 if hit else 0), kn, t_lim


@njit(cache=True, inline="always", error_model="numpy", fastmath=_IEEE)
def _integrate_run(kind, model, y0, prm, t_eval, rtol, atol, contact, max_steps, out):
    """Integrate one run of ``model`` by Taylor series, sampling at ``t_eval``.

    Arguments as one run of :func:`coulomb_tether.dynamics.engine.integrate_batch`:
    ``y0`` (n,), ``prm`` the parameter vector, ``contact`` the collision distance
    (0: none), ``out`` (len(t_eval), n); rows after a stop are left untouched.

    Three events end a step early, so that no series is used across a kink or a jump:
    a ramp reference's corners (:func:`_ramp_corner`), a crossing of the charge limit
    (:func:`_limit_crossing`) and a crossing of the thrust laws' branch cut (bisected
    on the series' azimuth); the step ends at the first, and the next one starts there
    on the other branch. A step's rule (:func:`_radius_step`) and its samples
    (:func:`_advance`) are those of :func:`integrate_lanes`, which steps lean runs
    side by side.

    Returns
    -------
    (status, t_stop, steps)
    """
    n = y0.size
    done, t = _begin(y0, t_eval, out)
    if done:
        return 0, t, 0
    t_end = t_eval[-1]
    p = order(rtol)
    X = np.zeros((p + 1, n))
    A = np.zeros((p + 1, naux(model, prm)))
    y = np.empty(n)
    ym = np.empty(n)
    T, acc = _sample_buffers(n)
    for i in range(n):
        X[0, i] = y0[i]
    # (the linear model's parameters are its matrix, not the engine's vector)
    limited = model != LINEAR and prm[Q_MAX] > 0.0
    code = prm[CONFIG] if model == RELATIVE else 0.0
    floor, e1, e2, shrink = _step_rule(p, rtol, atol)
    kn = 1
    steps = 0
    while t < t_end:
        if steps >= max_steps:
            return 4, t, steps
        branch = _jet_kind(kind, model, X, A, p, prm, t)
        h = _radius_step(X, p, n, floor, e1, e2, shrink)
        if kind is LEAN_SERIES:
            pass
        elif limited:
            h = min(h, _charge_radius(A, p, prm[Q_MAX]) * shrink)
        stop, h, t_new = _clip_step(h, t, t_end)
        if stop >= 0:
            return stop, t, steps
        if kind is LEAN_SERIES:
            pass
        elif model != LINEAR:
            corner = _ramp_corner(prm, t, t_new)
            if corner < t_new:
                t_new, h = corner, corner - t
            if limited:
                hc = _limit_crossing(A, p, h, branch, prm[Q_MAX])
                if hc < h:
                    t_new, h = t + hc, hc
            if code != 0.0:
                # on the step the other events left: the step ends at the first
                hz = _cut_crossing(X, p, n, h, code, A[0, _AZ], ym)
                if hz < h:
                    t_new, h = t + hz, hz
        hit, kn, t_lim = _advance(X, p, n, t, h, t_new, t_eval, kn, out, T, acc, y, ym,
                                  contact)
        if hit == 2:
            return 2, t, steps
        steps += 1
        if hit == 1:
            return 1, t_lim, steps
        for i in range(n):
            X[0, i] = y[i]
        t = t_new
    return 0, t, steps


@njit(cache=True, error_model="numpy", fastmath=_IEEE)
def integrate_lanes(Y0, P, rows, t_eval, rtol, atol, contact, max_steps, out, status,
                    t_stop, n_steps):
    """The lean relative runs ``rows`` of ``Y0``, ``P`` (the caller checked
    :func:`~.equations.lean`), :data:`~.simd.WIDTH` side by side: one
    :func:`jet_lanes` gives every lane its series, then each lane takes its own step
    (:func:`_radius_step`, :func:`_advance`), and a lane whose run ends takes the next.

    Arguments and results as :func:`~.engine.integrate_batch` for those rows (``out``
    (runs, len(t_eval), 12); ``status``, ``t_stop``, ``n_steps`` (runs,)). Each lane
    carries out the operations :func:`integrate_run_lean` carries out for its run, on
    its own data, so every run gets the bits it gets alone (``tests/test_lanes.py``).
    """
    W = WIDTH
    n = 12
    p = order(rtol)
    X = np.zeros((p + 1, n, W))
    A = np.zeros((p + 1, NAUX, W))
    PL = np.zeros((NLANE_PARAMS, W))
    y = np.empty(n)
    ym = np.empty(n)
    T, acc = _sample_buffers(n)
    run = np.full(W, -1, np.int64)
    t = np.zeros(W)
    kn = np.ones(W, np.int64)
    steps = np.zeros(W, np.int64)
    floor, e1, e2, shrink = _step_rule(p, rtol, atol)
    if rows.size == 0 or t_eval.size == 0:
        for r in rows:                      # as integrate_run_lean: nothing to step
            status[r], t_stop[r], n_steps[r] = 0, 0.0, 0
        return
    t_end = t_eval[-1]
    # an idle lane starts as a copy of the first run and computes on whatever it holds;
    # no lane reads another's
    vals = lean_values(P[rows[0]], t_eval[0])
    for l in range(W):
        for i in range(n):
            X[0, i, l] = Y0[rows[0], i]
        for j in range(NLANE_PARAMS):
            PL[j, l] = vals[j]
    nxt = 0
    live = 0
    for l in range(W):
        nxt = _next_run(l, nxt, rows, Y0, P, t_eval, out, status, t_stop, n_steps, X,
                        PL, run, t, kn, steps)
        if run[l] >= 0:
            live += 1
    while live > 0:
        jet_lanes(X, A, p, PL)
        for l in range(W):
            r = run[l]
            if r < 0:
                continue
            Xl = X[:, :, l]
            code = -1
            ts = t[l]
            if not t[l] < t_end:                # as _integrate_run's loop test (NaN)
                code = 0
            elif steps[l] >= max_steps:
                code = 4
            else:
                h = _radius_step(Xl, p, n, floor, e1, e2, shrink)
                code, h, t_new = _clip_step(h, t[l], t_end)
            if code < 0:
                hit, kn[l], t_lim = _advance(Xl, p, n, t[l], h, t_new, t_eval, kn[l],
                                             out[r], T, acc, y, ym, contact[r])
                if hit == 2:
                    code = 2
                else:
                    steps[l] += 1
                    if hit == 1:
                        code, ts = 1, t_lim
                    else:
                        for i in range(n):
                            X[0, i, l] = y[i]
                        t[l] = t_new
            if code >= 0:
                status[r], t_stop[r], n_steps[r] = code, ts, steps[l]
                run[l] = -1
                live -= 1
                nxt = _next_run(l, nxt, rows, Y0, P, t_eval, out, status, t_stop, n_steps,
                                X, PL, run, t, kn, steps)
                if run[l] >= 0:
                    live += 1


@njit(cache=True, inline="always", error_model="numpy", fastmath=_IEEE)
def _next_run(l, nxt, rows, Y0, P, t_eval, out, status, t_stop, n_steps, X, PL, run, t,
              kn, steps):
    """Give lane ``l`` the next run of ``rows`` from position ``nxt`` that does not end
    at its start (those are finished here, as :func:`_integrate_run` finishes them);
    returns the new position. ``run[l]`` stays -1 when none is left."""
    while nxt < rows.size:
        r = rows[nxt]
        nxt += 1
        done, t0 = _begin(Y0[r], t_eval, out[r])
        if done:
            status[r], t_stop[r], n_steps[r] = 0, t0, 0
            continue
        for i in range(Y0.shape[1]):
            X[0, i, l] = Y0[r, i]
        vals = lean_values(P[r], t0)
        for j in range(NLANE_PARAMS):
            PL[j, l] = vals[j]
        run[l] = r
        t[l] = t0
        kn[l] = 1
        steps[l] = 0
        return nxt
    return nxt
