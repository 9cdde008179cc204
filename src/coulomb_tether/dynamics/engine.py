"""The propagation engine: Verner's 9(8) Runge-Kutta pair, adaptive, compiled with numba,
and the rule that gives the runs it covers to the Taylor series (:mod:`.taylor`).

Which method integrates a run (:func:`uses_series`): the relative equations (with or
without the thrust laws, in vacuum or a plasma, about any reference profile, with or
without the charge limit and perturbations) and the linear models (constant, or about a
moving reference), at ``0 < rtol <= taylor.RTOL_MAX``, go to the Taylor series; every
other run (the inertial form, and looser tolerances) to the pair below. The rule reads
only the run's own model and tolerance, so a run takes the same path, and gets the same
bits, alone and in any ensemble.

The method is Verner's "most efficient" 9(8) pair (:mod:`.tableaus`, checked against
the order conditions in ``tests/test_tableau_verner.py``): 16 stages per step, a
9th-order solution whose error is estimated by the embedded 8th-order one, and an
8th-order continuous extension (4 more stages, only in steps that hold a sample or
a contact) for the samples between steps. Step-size control as in Hairer, Norsett
and Wanner (II.4): mixed per-component tolerance, RMS norm, safety factor 0.9. The
whole loop (stages, error control, dense sampling, event checks) runs compiled,
without a Python call per stage. Against DOP853 (the method of SciPy's solve_ivp,
which this engine ran before) it needs fewer evaluations of the right-hand side at
every accuracy measured: on W1 of ``benchmarks/README.md`` 3,282 for 4.5e-12 m where
DOP853 needed 4,650 for 7.3e-12 m, and 5,742 for 1.8e-14 m, which DOP853 did not
reach (9,585 evaluations for 4.6e-14 m).

The right-hand side is selected by an integer model code
(:func:`coulomb_tether.dynamics.equations.rhs`). The one stepper (:func:`_step_batch`)
is compiled for a compile-time kind: :data:`LEAN` holds only the charge-only lanes
and the linear model (all a charge-only ``ctether simulate`` needs, compiled in
less than half the time), :data:`ANY` every model; :func:`integrate` picks by the run.

One kernel, :func:`integrate_batch`, steps up to :data:`LANES` runs side by side: the
arrays are lane-major (entry i of lane l at ``i * S + l`` for S lanes), so the stage
sums, the error norm and the dense-output coefficients are flat loops over all lanes
and components, and the right-hand side of charge-only problems
(:func:`rhs_relative_lanes`) is a loop over lanes; all compile to vector instructions
across runs. Each
lane keeps its own time, step size and accept/reject decisions; a lane that finishes
takes the next run of the batch. No lane sees another, so every run gets exactly the
bits it gets when integrated alone: a single run is a batch of one
(:func:`integrate`), an ensemble equals its single runs, and the parallel result does
not depend on the thread count or the batch size.

Status codes returned by the kernels (:data:`STATUS`):
0 finished, 1 collision, 2 non-finite state, 3 step size underflow, 4 too many steps.
"""

import numpy as np
from numba import njit, prange

from . import taylor
from .equations import (LANES, MODELS, distance, lean, rhs, rhs_linear,
                        rhs_relative_lanes)
from .layout import NLEAN
from .tableaus import N_STAGES, N_STAGES_DENSE, verner98


STATUS = {0: "finished", 1: "collision", 2: "non-finite state",
          3: "step size became too small", 4: "too many steps"}

A, C, B, E, Q = verner98()
_NS = N_STAGES                  # 16: stage 16 is f(t + h, y_new) (row 16 of A is B)
_ND = N_STAGES_DENSE            # 21: stages 17..20 complete the interpolant
#: exponent of the step-size update: the error estimate is of 8th order, O(h^9)
_EXPONENT = 1.0 / 9.0

SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0

#: the two compilations of the stepper (:func:`_step_batch`), by the right-hand sides
#: it holds: ``LEAN`` the charge-only relative lanes (:func:`_rhs_lean`) and the
#: constant-coefficient linear model, all a charge-only ``simulate`` needs; ``ANY``
#: every model, on the lean lanes when the whole batch allows. Each is compiled on
#: first use, so a charge-only scenario never compiles the general right-hand side.
#: LEAN is None because numba prunes a branch at compile time on an argument that is
#: None (``if kind is LEAN``), and on no other argument value.
LEAN, ANY = None, 1
_LINEAR = MODELS["linear"]
_RELATIVE = MODELS["relative"]


def _terms(rows):
    """The nonzero (column, weight) pairs of each row of a tableau, in column order,
    padded with zero-weight terms to a multiple of 4 (the engine sums four per pass)."""
    rows = np.atleast_2d(rows)
    width = -(-max(np.count_nonzero(r) for r in rows) // 4) * 4
    J = np.zeros((rows.shape[0], max(width, 4)), np.uint8)
    V = np.zeros((rows.shape[0], max(width, 4)))
    N = np.zeros(rows.shape[0], np.int64)
    for r, row in enumerate(rows):
        nz = np.flatnonzero(row)
        J[r, :nz.size], V[r, :nz.size] = nz, row[nz]
        N[r] = -(-nz.size // 4) * 4
    return J, V, N


#: stage sums (rows of A; row 16 is the solution), the error estimate (b_hat - b) and
#: the interpolant as nonzero terms: more than half of the coefficients are zero
A_J, A_V, A_N = _terms(np.tril(A, -1))
E_J, E_V, E_N = _terms(np.concatenate([E, np.zeros(_ND - E.size)]))
#: the interpolant y(theta) = y0 + h sum_i b_i(theta) k_i with b_i in the Chebyshev basis
#: (see verner98): row j of Q_* sums the coefficients of T_j(2 theta - 1)
Q_J, Q_V, Q_N = _terms(Q.T)
_NQ = Q.shape[1]                # 9: T_0..T_8, the interpolant is of degree 8 in theta


@njit(cache=True, inline="always", error_model="numpy")
def _rhs_lean(Y, PL, K, off, S, lo, hi):
    """The charge-only right-hand side of lanes ``lo..hi-1`` into ``K[off:]``.

    The hot loop calls this and :func:`_rhs_lanes_general` under its own ``if``: numba
    prunes the reference counts of an inlined helper's array arguments only when the
    helper makes no call that may fail, and unpruned they cost a quarter of a run.
    """
    if S == LANES:          # the constant stride lets LLVM vectorise over lanes
        rhs_relative_lanes(Y, PL, K, off, LANES, lo, hi)
    else:
        rhs_relative_lanes(Y, PL, K, off, S, lo, hi)


@njit(cache=True, error_model="numpy")
def _rhs_lanes_general(kind, model, T, Y, P, run, n, S, K, off, lo, hi, ys, dys):
    """Model ``model``, lane by lane through the single-run right-hand side: :func:`rhs`
    (every model, once: one call site), or in the :data:`LEAN` stepper the linear
    model's alone.

    For charge-only problems it gives the bits of :func:`_rhs_lean` (the same
    expressions in the same order).
    """
    for l in range(lo, hi):
        for i in range(n):
            ys[i] = Y[i * S + l]
        if kind is LEAN:
            rhs_linear(T[l], ys, P[run[l]], dys)
        else:
            rhs(model, T[l], ys, P[run[l]], dys)
        for i in range(n):
            K[off + i * S + l] = dys[i]


@njit(cache=True, inline="always", error_model="numpy")
def _lanes_rhs(kind, lean_batch, model, T, Y, P, PL, run, n, S, K, off, lo, hi, ys, dys):
    """The right-hand side of lanes ``lo..hi-1`` into ``K[off:]``: the stages' (inlined)."""
    if lean_batch:
        _rhs_lean(Y, PL, K, off, S, lo, hi)
    else:
        _rhs_lanes_general(kind, model, T, Y, P, run, n, S, K, off, lo, hi, ys, dys)


@njit(cache=True, error_model="numpy")
def _rhs_lean_lane(Y, PL, K, off, S, l):
    """:func:`_rhs_lean` of lane ``l`` alone, as a call: a run's start is not hot, and
    :func:`_start`'s two evaluations inlined (each vectorised twice) took 7 s to compile."""
    rhs_relative_lanes(Y, PL, K, off, S, l, l + 1)


@njit(cache=True, inline="always", error_model="numpy")
def _lane_rhs(kind, lean_batch, model, T, Y, P, PL, run, n, S, K, off, l, ys, dys):
    """The right-hand side of lane ``l`` into ``K[off:]``: :func:`_start`'s."""
    if lean_batch:
        _rhs_lean_lane(Y, PL, K, off, S, l)
    else:
        _rhs_lanes_general(kind, model, T, Y, P, run, n, S, K, off, l, l + 1, ys, dys)


@njit(cache=True, inline="always", error_model="numpy")
def _combine(out, off, K, m, J, V, N, row):
    """``out[off:off+m] = sum_t V[row, t] K[J[row, t]]``, four stages per pass over memory
    (padding terms have weight 0 and point at stage 0)."""
    for c in range(0, N[row], 4):
        # J is unsigned, so LLVM proves these offsets non-negative: no index wraparound
        # in the loop, which then vectorises (slices would too, but their reference
        # counting costs more than the arithmetic of a single run)
        o0, o1, o2, o3 = J[row, c] * m, J[row, c + 1] * m, J[row, c + 2] * m, J[row, c + 3] * m
        v0, v1, v2, v3 = V[row, c], V[row, c + 1], V[row, c + 2], V[row, c + 3]
        if c == 0:
            for k in range(m):
                out[off + k] = (v0 * K[o0 + k] + v1 * K[o1 + k] + v2 * K[o2 + k]
                                + v3 * K[o3 + k])
        else:
            for k in range(m):
                out[off + k] += (v0 * K[o0 + k] + v1 * K[o1 + k] + v2 * K[o2 + k]
                                 + v3 * K[o3 + k])


@njit(cache=True, inline="always", error_model="numpy")
def _interpolate(G, n, x, TV, out):
    """The 8th-order interpolant of one lane at fraction ``x`` of the step into
    ``out[:n]``, from its coefficients ``G``: the rows of T_0..T_8, then y_old.

    The Chebyshev values come first (``TV``, one recurrence for all components); |T_j|
    <= 1 keeps the sum as well conditioned as the weights. Component by component with
    the rows inner: a quarter of the time of rows outer with components inner (which
    ran at 80-110 ns a sample of 12 components, the most of a sampled W2 run).
    """
    u = 2.0 * x - 1.0
    TV[0] = 1.0
    TV[1] = u
    for q in range(2, _NQ):
        TV[q] = 2.0 * u * TV[q - 1] - TV[q - 2]
    for i in range(n):
        acc = G[i]
        for q in range(1, _NQ):
            acc += TV[q] * G[q * n + i]
        out[i] = G[_NQ * n + i] + acc


@njit(cache=True, error_model="numpy")
def _start(kind, l, r, model, lean_batch, Y0, P, t_eval, rtol, atol, Y, YT, K, PL, TS,
           t, h, run, steps, k_next, rejected, n, S, out, ys, dys):
    """Load run ``r`` into lane ``l``: state, f(t0, y0) into K[0], the initial step."""
    t0 = t_eval[0]
    t_end = t_eval[-1]
    for i in range(n):
        Y[i * S + l] = Y0[r, i]
        out[r, 0, i] = Y0[r, i]
    if lean_batch:
        for k in range(NLEAN):
            PL[k * S + l] = P[r, k]
    run[l] = r
    t[l] = t0
    steps[l] = 0
    k_next[l] = 1
    rejected[l] = 0
    TS[l] = t0
    # np.int64(0), not 0: a literal argument compiles the callee a second time
    _lane_rhs(kind, lean_batch, model, TS, Y, P, PL, run, n, S, K, np.int64(0), l, ys, dys)
    # initial step (Hairer, Norsett & Wanner, II.4)
    d0 = 0.0
    d1 = 0.0
    for i in range(n):
        y = Y[i * S + l]
        sc = atol + abs(y) * rtol
        d0 += (y / sc) ** 2
        d1 += (K[i * S + l] / sc) ** 2
    d0 = np.sqrt(d0 / n)
    d1 = np.sqrt(d1 / n)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, t_end - t0)
    for i in range(n):
        YT[i * S + l] = Y[i * S + l] + h0 * K[i * S + l]
    TS[l] = t0 + h0
    _lane_rhs(kind, lean_batch, model, TS, YT, P, PL, run, n, S, K, n * S, l, ys, dys)
    d2 = 0.0
    for i in range(n):
        sc = atol + abs(Y[i * S + l]) * rtol
        d2 += ((K[(n + i) * S + l] - K[i * S + l]) / sc) ** 2
    d2 = np.sqrt(d2 / n) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** _EXPONENT
    h[l] = min(100 * h0, h1, t_end - t0)
    if not (np.isfinite(d0) and np.isfinite(d1) and np.isfinite(d2)):
        h[l] = np.nan           # a non-finite y0 or f(t0, y0): the run stops (status 2)


@njit(cache=True, error_model="numpy")
def integrate_batch(model, Y0, P, t_eval, rtol, atol, contact, max_steps, out, status,
                    t_stop, n_steps):
    """Integrate ``y' = rhs(t, y, p)`` for every row of ``Y0`` and ``P``, sampling at ``t_eval``.

    Up to :data:`LANES` runs step side by side, each with its own step size; a lane
    that finishes takes the next run. Every run's result is the one it gets alone.

    Parameters
    ----------
    model : int
        Model code (:data:`coulomb_tether.dynamics.equations.MODELS`).
    Y0 : float64[:, :]
        (runs, n) initial states.
    P : float64[:, :]
        (runs, n_params) parameters passed through to ``rhs``.
    t_eval : float64[:]
        Increasing sample times; integration runs from the first to the last.
    rtol, atol : float
        Tolerances (mixed error test per component, as in SciPy).
    contact : float64[:]
        (runs,) collision distance for ``|y[0:3] - y[6:9]|`` (0 disables the check).
    max_steps : int
    out : float64[:, :, :]
        (runs, len(t_eval), n) array that receives the samples; rows after a run
        stopped are left untouched.
    status, t_stop, n_steps : (runs,) arrays
        Receive each run's status code (:data:`STATUS`), final time and accepted steps.

    When the Taylor series covers the runs (:func:`uses_series`: the rule reads the
    model and the tolerance, so it covers all runs of a batch or none) they go to
    :func:`integrate_series` (charge-only runs side by side in the series' vector lanes,
    the others one by one); otherwise the Runge-Kutta stepper steps them side by side.
    A run gets the same bits, whatever else is in the batch.
    """
    if t_eval.size == 0:
        return                  # nothing to sample: every output left untouched
    if uses_series(model, rtol):
        integrate_series(model, Y0, P, t_eval, rtol, atol, contact, max_steps, out, status,
                         t_stop, n_steps)
        return
    _step_batch(ANY, model, Y0, P, t_eval, rtol, atol, contact, max_steps, out, status,
                t_stop, n_steps)


@njit(cache=True, error_model="numpy")
def integrate_series(model, Y0, P, t_eval, rtol, atol, contact, max_steps, out, status,
                     t_stop, n_steps):
    """:func:`integrate_batch` for runs the series covers (the caller checked:
    :func:`uses_series`); compiles no Runge-Kutta stepper. Lean relative runs go
    :data:`~.simd.WIDTH` side by side in vector lanes (:func:`~.taylor.integrate_lanes`),
    the others one by one; each gets the bits :func:`integrate` gives it alone."""
    runs = Y0.shape[0]
    lanes = np.empty(runs, np.int64)
    count = 0
    for r in range(runs):
        if model == _RELATIVE and lean(P[r]):
            lanes[count] = r
            count += 1
        elif _lean_run(model, P[r]):
            status[r], t_stop[r], n_steps[r] = taylor.integrate_run_lean(
                model, Y0[r], P[r], t_eval, rtol, atol, contact[r], max_steps, out[r])
        else:
            status[r], t_stop[r], n_steps[r] = taylor.integrate_run(
                model, Y0[r], P[r], t_eval, rtol, atol, contact[r], max_steps, out[r])
    if count > 0:
        taylor.integrate_lanes(Y0, P, lanes[:count], t_eval, rtol, atol, contact, max_steps,
                               out, status, t_stop, n_steps)


@njit(cache=True, inline="always", error_model="numpy")
def _lean_run(model, p):
    """True for the runs of the lean kernels: the constant linear model, and relative
    runs of :func:`~.equations.lean` (the series' :data:`~.taylor.LEAN_SERIES` and the
    pair's :data:`LEAN` stepper)."""
    return model == _LINEAR or (model == _RELATIVE and lean(p))


@njit(cache=True, inline="always", error_model="numpy")
def uses_series(model, rtol):
    """True when a run of ``model`` at relative tolerance ``rtol`` is integrated by
    Taylor series (:mod:`.taylor`), else by Verner's pair.

    The rule (:func:`~.taylor.covers`): the series for the models it covers (the
    relative equations, whatever their thrust law, reference profile, charge limit,
    perturbations or plasma, and the linear models, constant or about a moving
    reference) at ``0 < rtol <= taylor.RTOL_MAX``; the pair for the inertial form, and
    for looser tolerances. A run's parameters do not pick its engine (they pick its
    kernel: :func:`_lean_run`).
    """
    return taylor.covers(model, rtol)


@njit(cache=True, error_model="numpy")
def _step_batch(kind, model, Y0, P, t_eval, rtol, atol, contact, max_steps, out, status,
                t_stop, n_steps):
    """The stepper of :func:`integrate_batch`, compiled for the right-hand sides of
    ``kind`` (:data:`LEAN`: ``model`` is the linear model or every run is lean)."""
    runs, n = Y0.shape
    S = min(LANES, runs)          # lanes of this batch (the stride of its arrays)
    m = n * S
    n_samples = t_eval.size
    if n_samples == 0 or runs == 0:
        return
    t_end = t_eval[-1]
    collisions = n >= 9           # the separation needs both craft's positions
    lean_batch = model == 0
    if lean_batch:
        for r in range(runs):
            if not lean(P[r]):
                lean_batch = False
                break
    Y = np.zeros(m)
    YN = np.zeros(m)
    YT = np.zeros(m)
    H = np.zeros(m)
    EV = np.zeros(m)
    K = np.zeros(_ND * m)
    F = np.zeros(_NQ * m)
    PL = np.zeros(NLEAN * S)
    ys = np.empty(n)
    dys = np.empty(n)
    yi = np.empty(n)
    TV = np.empty(_NQ)
    G = np.empty((_NQ + 1) * n)
    TS = np.zeros(S)
    t = np.zeros(S)
    h = np.zeros(S)
    err2 = np.empty(S)
    err = np.empty(S)
    run = np.zeros(S, np.int64)
    steps = np.zeros(S, np.int64)
    k_next = np.zeros(S, np.int64)
    rejected = np.zeros(S, np.int8)   # 1: last try rejected, 2: rejected as non-finite
    active = np.zeros(S, np.bool_)
    accept = np.zeros(S, np.bool_)
    next_run = np.int64(0)
    for l in range(S):
        while next_run < runs and not active[l]:
            r = next_run
            next_run += 1
            if t_end <= t_eval[0]:
                for k in range(n_samples):
                    for i in range(n):
                        out[r, k, i] = Y0[r, i]
                status[r], t_stop[r], n_steps[r] = 0, t_eval[0], 0
                continue
            _start(kind, l, r, model, lean_batch, Y0, P, t_eval, rtol, atol, Y, YT, K, PL,
                   TS, t, h, run, steps, k_next, rejected, n, S, out, ys, dys)
            active[l] = True

    while True:
        # per lane: step budget, step-size underflow, the last step; a lane that stops
        # takes the next run
        n_active = 0
        for l in range(S):
            while active[l]:
                code = 0
                if steps[l] >= max_steps:
                    code = 4
                elif not np.isfinite(h[l]):     # non-finite initial state or f(t0, y0)
                    code = 2
                elif h[l] < 10.0 * np.abs(np.nextafter(t[l], np.inf) - t[l]):
                    # the step collapsed; on NaN or inf in the stages: a blow-up
                    code = 2 if rejected[l] == 2 else 3
                else:
                    break
                r = run[l]
                status[r], t_stop[r], n_steps[r] = code, t[l], steps[l]
                active[l] = False
                if next_run < runs:
                    _start(kind, l, next_run, model, lean_batch, Y0, P, t_eval, rtol, atol,
                           Y, YT, K, PL, TS, t, h, run, steps, k_next, rejected, n, S, out,
                           ys, dys)
                    next_run += 1
                    active[l] = True
            if active[l]:
                n_active += 1
                if t[l] + h[l] > t_end:
                    h[l] = t_end - t[l]
        if n_active == 0:
            break
        for i in range(n):
            for l in range(S):
                H[i * S + l] = h[l]
        # Stages 1..20 of every lane at once, from one site in the code (each inlined
        # copy would add reference counting that numba cannot prune in a function this
        # size). Stage 16 (A[16] = B, c = 1) is the new solution and f there, the next
        # step's stage 0; after it, the error test, and stages 17..20 (the interpolant)
        # only when a lane samples in this step. Lanes without a run repeat harmless
        # arithmetic on their last state.
        need_dense = False
        s = 1
        while s < _ND:
            _combine(YT, 0, K, m, A_J, A_V, A_N, s)
            for k in range(m):
                YT[k] = Y[k] + H[k] * YT[k]
            if not lean_batch:
                c = C[s]
                for l in range(S):
                    TS[l] = t[l] + c * h[l]
            _lanes_rhs(kind, lean_batch, model, TS, YT, P, PL, run, n, S, K, s * m,
                       np.int64(0), S, ys, dys)
            if s == _NS:
                for k in range(m):
                    YN[k] = YT[k]
                # error estimate of every lane
                _combine(EV, 0, K, m, E_J, E_V, E_N, 0)
                for k in range(m):
                    sc = atol + max(abs(Y[k]), abs(YN[k])) * rtol
                    EV[k] = (H[k] * EV[k] / sc) ** 2
                for l in range(S):
                    err2[l] = 0.0
                for i in range(n):
                    for l in range(S):
                        err2[l] += EV[i * S + l]
                # accept or reject, lane by lane
                for l in range(S):
                    accept[l] = False
                    if not active[l]:
                        continue
                    e = np.sqrt(err2[l] / n)       # RMS of h (b_hat - b) k / scale
                    finite = np.isfinite(e)
                    if not finite:
                        e = 1e300
                    err[l] = e
                    if e >= 1.0:
                        h[l] *= max(MIN_FACTOR, SAFETY * e ** -_EXPONENT)
                        rejected[l] = 1 if finite else 2
                        continue
                    steps[l] += 1
                    finite = True
                    for i in range(n):
                        if not np.isfinite(YN[i * S + l]):
                            finite = False
                    if not finite:              # non-finite state: the run stops here
                        r = run[l]
                        # (stopped at the last finite state: no sample after t)
                        status[r], t_stop[r], n_steps[r] = 2, t[l], steps[l] - 1
                        active[l] = False
                        if next_run < runs:
                            _start(kind, l, next_run, model, lean_batch, Y0, P, t_eval,
                                   rtol, atol, Y, YT, K, PL, TS, t, h, run, steps, k_next,
                                   rejected, n, S, out, ys, dys)
                            next_run += 1
                            active[l] = True
                        continue
                    accept[l] = True
                    if k_next[l] < n_samples and t_eval[k_next[l]] <= t[l] + h[l]:
                        need_dense = True
                    if collisions and contact[run[l]] > 0.0 and distance(
                            YN[l], YN[S + l], YN[2 * S + l], YN[6 * S + l], YN[7 * S + l],
                            YN[8 * S + l]) < contact[run[l]]:
                        need_dense = True
                if not need_dense:
                    break
            s += 1
        if need_dense:
            # Chebyshev coefficients of the 8th-order interpolant
            for q in range(_NQ):
                fb = q * m
                _combine(F, fb, K, m, Q_J, Q_V, Q_N, q)
                for k in range(m):
                    F[fb + k] *= H[k]
        # accepted lanes: collision, samples, advance
        for l in range(S):
            if not accept[l]:
                continue
            r = run[l]
            t_new = t[l] + h[l]
            t_lim = t_new
            if need_dense:
                # lane l's interpolant, contiguous: 9 coefficient rows, then y_old
                for q in range(_NQ):
                    for i in range(n):
                        G[q * n + i] = F[q * m + i * S + l]
                for i in range(n):
                    G[_NQ * n + i] = Y[i * S + l]
            hit = collisions and contact[r] > 0.0 and distance(
                YN[l], YN[S + l], YN[2 * S + l], YN[6 * S + l], YN[7 * S + l],
                YN[8 * S + l]) < contact[r]
            if hit:
                # bisect the interpolant for the first crossing of the contact distance
                lo, hi = 0.0, 1.0
                for _ in range(60):
                    mid = 0.5 * (lo + hi)
                    _interpolate(G, n, mid, TV, yi)
                    if distance(yi[0], yi[1], yi[2], yi[6], yi[7], yi[8]) < contact[r]:
                        hi = mid
                    else:
                        lo = mid
                t_lim = t[l] + hi * h[l]
            kn = k_next[l]
            tl = t[l]
            hl = h[l]
            while kn < n_samples and t_eval[kn] <= t_lim:
                if t_eval[kn] == t_new:
                    for i in range(n):
                        out[r, kn, i] = YN[i * S + l]
                else:
                    _interpolate(G, n, (t_eval[kn] - tl) / hl, TV, yi)
                    for i in range(n):
                        out[r, kn, i] = yi[i]
                kn += 1
            k_next[l] = kn
            if hit:
                status[r], t_stop[r], n_steps[r] = 1, t_lim, steps[l]
            else:
                e = err[l]
                if e == 0.0:
                    factor = MAX_FACTOR
                else:
                    factor = min(MAX_FACTOR, SAFETY * e ** -_EXPONENT)
                if rejected[l]:
                    factor = min(1.0, factor)
                rejected[l] = 0
                t[l] = t_new
                for i in range(n):
                    Y[i * S + l] = YN[i * S + l]
                    K[i * S + l] = K[_NS * m + i * S + l]
                h[l] *= factor
                if t_new < t_end:
                    continue
                status[r], t_stop[r], n_steps[r] = 0, t_new, steps[l]
            # the run is over: the lane takes the next one
            active[l] = False
            if next_run < runs:
                _start(kind, l, next_run, model, lean_batch, Y0, P, t_eval, rtol, atol, Y,
                       YT, K, PL, TS, t, h, run, steps, k_next, rejected, n, S, out, ys,
                       dys)
                next_run += 1
                active[l] = True


def integrate(model, y0, p, t_eval, rtol, atol, contact, max_steps, out):
    """Integrate one run: :func:`integrate_batch` with a batch of one.

    ``y0`` (n,), ``p`` (n_params,), ``contact`` a float, ``out`` (len(t_eval), n).
    A run the series covers (:func:`uses_series`) goes to :mod:`.taylor`; of the rest,
    the linear model and charge-only relative runs (``lean(p)``) go to the :data:`LEAN`
    stepper, any other run to the :data:`ANY` one; all give every run the bits
    :func:`integrate_batch` gives it.

    Returns
    -------
    (status, t_stop, n_steps)
    """
    lean_run = _lean_run(model, p)
    if uses_series(model, rtol):
        kernel = taylor.integrate_run_lean if lean_run else taylor.integrate_run
        return kernel(model, y0, p, t_eval, rtol, atol, contact, max_steps, out)
    kernel = _integrate_lean if lean_run else _integrate_any
    return kernel(model, y0, p, t_eval, rtol, atol, contact, max_steps, out)


@njit(cache=True, inline="always", error_model="numpy")
def _integrate_one(kind, model, y0, p, t_eval, rtol, atol, contact, max_steps, out):
    status = np.zeros(1, np.int64)
    t_stop = np.zeros(1)
    n_steps = np.zeros(1, np.int64)
    _step_batch(kind, model, y0.reshape((1, y0.size)), p.reshape((1, p.size)), t_eval, rtol,
                atol, np.full(1, contact), max_steps,
                out.reshape((1, out.shape[0], out.shape[1])), status, t_stop, n_steps)
    return status[0], t_stop[0], n_steps[0]


@njit(cache=True, error_model="numpy")
def _integrate_lean(model, y0, p, t_eval, rtol, atol, contact, max_steps, out):
    """:func:`integrate` on the :data:`LEAN` stepper (the caller checked that it applies)."""
    return _integrate_one(LEAN, model, y0, p, t_eval, rtol, atol, contact, max_steps, out)


@njit(cache=True, error_model="numpy")
def _integrate_any(model, y0, p, t_eval, rtol, atol, contact, max_steps, out):
    """:func:`integrate` on the :data:`ANY` stepper."""
    return _integrate_one(ANY, model, y0, p, t_eval, rtol, atol, contact, max_steps, out)


@njit(cache=True, parallel=True, error_model="numpy")
def integrate_many(model, Y0, P, t_eval, rtol, atol, contact, max_steps, out, status,
                   t_stop, n_steps, block=64):
    """:func:`integrate_batch` over blocks of ``block`` runs, in parallel.

    ``out`` is (runs, len(t_eval), n); ``status``, ``t_stop``, ``n_steps`` are (runs,).
    Every run's result is the one it gets alone, whatever the threads and blocks.
    """
    runs = Y0.shape[0]
    for b in prange((runs + block - 1) // block):
        lo = b * block
        hi = min(runs, lo + block)
        integrate_batch(model, Y0[lo:hi], P[lo:hi], t_eval, rtol, atol, contact[lo:hi],
                        max_steps, out[lo:hi], status[lo:hi], t_stop[lo:hi], n_steps[lo:hi])
