"""The linear model about a moving reference, compiled: ``x' = A0 x + B u + d + E a``.

The configuration's linear model about ``L_ref(tau)`` (Eq. 6.12, 9.10, 9.18 with
their disturbance Eq. 6.13, 9.19) has entries that are sums of monomials
``L_ref^i L'_ref^j L''_ref^k`` with constant coefficients. :func:`ltv_params` finds
those monomials once, symbolically, from the configuration's own ``linear_entries``
and ``disturbance_entries`` (one model of each configuration), and packs their
coefficient matrices after the engine's parameter vector (at a constant reference the
matrices are numbers: one block, no symbols); :func:`rhs_ltv` rebuilds
the matrices at each tau from the profile. The charge input comes from the
controller's own law (:func:`coulomb_tether.control.commanded_charge`: compensation,
charge limit), the thrusts from ``u = K x``. With the feedforward reference charge
(Eq. 8.11) the charge also supplies ``L''_ref`` and adds the gradient ``-2 L''_ref /
L_ref`` of its ``1/L^2`` force to the dL equation.

Units: states in m, rad and per tau; inputs in m per tau^2; tau = Omega t. Layout of
``p``: ``p[:NPARAM]`` is the engine's (:mod:`coulomb_tether.dynamics.layout`), then
the header below, the exponents (nb x 3) and the blocks A0 (nb, 6, 6), B (nb, 6, m),
K (nb, m, 6), d (nb, 6), E (nb, 6, 3).
"""

import math

import numpy as np
from numba import njit

from ..control import commanded_charge, reference_charge
from ..profiles import reference_state
from ..screening import screening_factor
from . import layout as P

#: header entries after the engine's parameters
H_M, H_NB, H_L0, H_IDL, H_IDR, H_DA = 0, 1, 2, 3, 4, 5
HEADER = 8          # H_DA takes three entries
N = 6               # states of the linear model


def _monomials(expr, syms):
    """``{(i, j, k): coefficient}`` of an expression in the symbols ``(l, r, a)``."""
    import sympy as sp

    out = {}
    for term in sp.Add.make_args(sp.expand(expr)):
        if term == 0:
            continue
        coeff, mono = term.as_coeff_Mul()
        powers = mono.as_powers_dict() if mono != 1 else {}
        key = tuple(int(powers.get(s, 0)) for s in syms)
        if sp.simplify(mono - sp.Mul(*(s**e for s, e in zip(syms, key)))) != 0:
            raise ValueError(f"linear model entry {expr} is not a sum of monomials in "
                             "L_ref, L'_ref, L''_ref")
        out[key] = out.get(key, 0.0) + float(coeff)
    return out


def ltv_params(problem, da=None):
    """The parameter vector of :func:`rhs_ltv` for ``problem``.

    A constant reference has one block, the matrices at ``L_ref = L0`` (numbers,
    :func:`_blocks_at_constant_reference`); a moving one the monomial blocks found
    symbolically (:func:`_blocks_along_profile`). Both give the same model at a
    constant reference (tests/test_ltv_constant.py), so sympy is imported only when a
    profile moves.

    Parameters
    ----------
    problem : coulomb_tether.dynamics.problem.Problem
    da : array (3,), optional
        Relative inertial disturbance (m per tau^2), rotated into Hill axes as tau
        advances (solar radiation pressure).

    Returns
    -------
    numpy.ndarray
    """
    if problem.p[P.REF_KIND] == 0.0:
        blocks, m = _blocks_at_constant_reference(problem)
    else:
        blocks, m = _blocks_along_profile(problem)
    return _pack(problem, blocks, m, da)


def _empty_block(m):
    return {"A0": np.zeros((N, N)), "B": np.zeros((N, m)), "K": np.zeros((m, N)),
            "d": np.zeros(N), "E": np.zeros((N, 3))}


def _blocks_at_constant_reference(problem):
    """``({(0, 0, 0): block}, m)``: the model's matrices at the constant ``L_ref``.

    With ``L'_ref = L''_ref = 0`` every monomial is a number, and the feedforward
    terms (proportional to ``L''_ref``) vanish; the configuration's entries take
    floats as well as symbols.
    """
    from ..perturbations import disturbance_input

    config = problem.config
    l = float(reference_state(0.0, problem.p)[0]) * problem.l0       # m
    A0, B, K = (np.array(e, dtype=float) for e in
                config.linear_entries(l, problem.gains, rate=0.0))
    m = B.shape[1]
    blk = _empty_block(m)
    blk["A0"][:], blk["B"][:], blk["K"][:] = A0, B, K
    blk["d"][:] = np.array(config.disturbance_entries(l, 0.0, 0.0), dtype=float)
    blk["E"][:] = disturbance_input(config, l)
    return {(0, 0, 0): blk}, m


def _blocks_along_profile(problem):
    """``({(i, j, k): block}, m)``: the coefficient matrices of each monomial
    ``L_ref^i L'_ref^j L''_ref^k`` of the model, found with sympy."""
    import sympy as sp

    from ..perturbations import disturbance_input

    config = problem.config
    l, r, a = sp.symbols("l r a", positive=True)
    A0, B, K = (sp.Matrix(m) for m in config.linear_entries(l, problem.gains, rate=r))
    d = sp.Matrix(config.disturbance_entries(l, r, a))
    idl, idr = config.states.index("dL"), config.states.index("dL'")
    if problem.p[P.FEEDFORWARD] != 0.0:
        d[idr] += a
        A0[idr, idl] -= 2 * a / l
    # E(l) = E0 + E1 / l: the dL' row does not depend on L, the angle rows go as 1/L
    e1, e2 = disturbance_input(config, 1.0), disturbance_input(config, 2.0)
    E1 = 2.0 * (e1 - e2)
    E0 = e1 - E1
    if not np.allclose(disturbance_input(config, 3.0), E0 + E1 / 3.0, rtol=1e-14, atol=0):
        raise ValueError("disturbance_input is not of the form E0 + E1 / L")
    m = B.shape[1]
    blocks = {}

    def add(name, index, expr):
        for key, c in _monomials(expr, (l, r, a)).items():
            blocks.setdefault(key, _empty_block(m))[name][index] += c

    for i in range(N):
        for j in range(N):
            add("A0", (i, j), A0[i, j])
        for j in range(m):
            add("B", (i, j), B[i, j])
            add("K", (j, i), K[j, i])
        add("d", i, d[i])
    for key, E in (((0, 0, 0), E0), ((-1, 0, 0), E1)):
        blocks.setdefault(key, _empty_block(m))["E"] += E
    return blocks, m


def _pack(problem, blocks, m, da):
    """``p`` of :func:`rhs_ltv`: the engine's parameters, the header, the blocks."""
    config = problem.config
    keys = sorted(blocks)
    header = np.zeros(HEADER)
    header[H_M], header[H_NB], header[H_L0] = m, len(keys), problem.l0
    header[H_IDL], header[H_IDR] = config.states.index("dL"), config.states.index("dL'")
    header[H_DA:H_DA + 3] = np.zeros(3) if da is None else np.asarray(da, dtype=float)
    parts = [problem.p, header, np.array(keys, dtype=float).ravel()]
    for name in ("A0", "B", "K", "d", "E"):
        parts.append(np.concatenate([blocks[k][name].ravel() for k in keys]))
    return np.concatenate(parts)


@njit(cache=True, inline="always", error_model="numpy")
def _basis(p, nb, l, r, a, c):
    """The monomial values ``l^i r^j a^k`` of the ``nb`` blocks into ``c``."""
    o = P.NPARAM + HEADER
    for b in range(nb):
        c[b] = _power(l, int(p[o + 3 * b])) * _power(r, int(p[o + 3 * b + 1])) \
            * _power(a, int(p[o + 3 * b + 2]))


@njit(cache=True, inline="always", error_model="numpy")
def _power(x, e):
    """``x^e`` for a small integer ``e`` (1 for e = 0, even at x = 0)."""
    v = 1.0
    for _ in range(abs(e)):
        v *= x
    return v if e >= 0 else 1.0 / v


@njit(cache=True, error_model="numpy")
def ltv_inputs(t, x, p, u):
    """Fill the applied inputs ``u`` (m per tau^2) at ``t``; return ``(Q, saturated)``.

    ``Q`` is the charge product the craft carry, units of Q0.
    """
    h = P.NPARAM
    m, nb, l0 = int(p[h + H_M]), int(p[h + H_NB]), p[h + H_L0]
    idl, idr = int(p[h + H_IDL]), int(p[h + H_IDR])
    lr, lrd, lrdd = reference_state(t, p)
    c = np.empty(nb)
    _basis(p, nb, lr * l0, lrd * l0, lrdd * l0, c)
    oK = h + HEADER + 3 * nb + nb * N * N + nb * N * m
    for j in range(m):
        acc = 0.0
        for b in range(nb):
            cb = c[b]
            if cb != 0.0:
                base = oK + b * m * N + j * N
                for i in range(N):
                    acc += cb * p[base + i] * x[i]
        u[j] = acc
    # the charge input from the controller's own law at L = L_ref + dL
    Qn, saturated = commanded_charge(t, lr + x[idl] / l0, lrd + x[idr] / l0, p)
    f = 1.0
    if p[P.COMPENSATE] != 0.0 and p[P.INV_DEBYE] != 0.0:
        f = screening_factor(lr * p[P.INV_DEBYE], p[P.YUKAWA] != 0.0)
    dQ = Qn * f - reference_charge(lr, lrdd, p[P.Q_REF], p[P.FEEDFORWARD] != 0.0)
    u[0] = dQ * l0 / (lr * lr)          # dQ / Q0 with lengths / L0 -> m per tau^2
    return Qn, saturated


@njit(cache=True, error_model="numpy")
def rhs_ltv(t, y, p, dy):
    """``x' = A0(t) x + B(t) u + d(t) + E(t) a_rel(t)`` with the inputs of :func:`ltv_inputs`."""
    h = P.NPARAM
    m, nb, l0 = int(p[h + H_M]), int(p[h + H_NB]), p[h + H_L0]
    lr, lrd, lrdd = reference_state(t, p)
    c = np.empty(nb)
    _basis(p, nb, lr * l0, lrd * l0, lrdd * l0, c)
    u = np.empty(m)
    ltv_inputs(t, y, p, u)
    cs, sn = math.cos(t), math.sin(t)
    da0, da1, da2 = p[h + H_DA], p[h + H_DA + 1], p[h + H_DA + 2]
    w = (cs * da0 + sn * da1, -sn * da0 + cs * da1, da2)
    oA = h + HEADER + 3 * nb
    oB = oA + nb * N * N
    od = oB + nb * N * m + nb * m * N
    oE = od + nb * N
    for i in range(N):
        acc = 0.0
        for b in range(nb):
            cb = c[b]
            if cb == 0.0:
                continue
            base = oA + b * N * N + i * N
            for j in range(N):
                acc += cb * p[base + j] * y[j]
            base = oB + b * N * m + i * m
            for j in range(m):
                acc += cb * p[base + j] * u[j]
            acc += cb * p[od + b * N + i]
            base = oE + b * N * 3 + i * 3
            acc += cb * (p[base] * w[0] + p[base + 1] * w[1] + p[base + 2] * w[2])
        dy[i] = acc
