"""Stability certificates of a reconfiguration manoeuvre (Sections 6.3 and 9.3).

Along a moving reference the coupled block of every configuration's linear model
depends on time only through ``k = L'_ref / L_ref`` (nondimensional: per radian of
orbit angle, tau = Omega t); its characteristic polynomial is the same at every
``L_ref`` (the ``L_ref`` entries cancel in the determinant). Two tests bound ``k``:

- the *frozen* (Hurwitz) test: the polynomial is Hurwitz at the instant's ``k``
  (Figs. 6.3, 9.1, 9.3), a necessary condition;
- Rosenbrock's test (Eq. 6.19-6.24): with ``A_c`` the companion matrix of the
  polynomial, ``H`` the Vandermonde matrix of its eigenvalues and ``S = H H*``, the
  system is asymptotically stable when ``S A_c^T + A_c S - S' + eta I < 0`` for some
  ``eta > 0``. ``S = S(k)``, so ``S' = (dS/dk) k'``, and along a constant-rate
  manoeuvre ``L_ref = L0 + L'_ref tau`` the coefficient obeys ``k' = -k^2``: the test
  is a condition on ``k`` alone, and its boundaries are lines ``L'_ref = k* L_ref``
  through the origin of the ``(L_ref, L'_ref)`` plane (Figs. 6.4, 9.2, 9.4).

``V = xi^T S^-1 xi`` is the Lyapunov function behind the test: along
``xi' = A_c xi``, ``V' = eta^T (S A_c^T + A_c S - S') eta`` with ``xi = S eta``.

Both intervals are the connected part that contains ``k = 0``: a manoeuvre that starts
from a constant length must stay in it, whatever other feasible pieces exist.
"""

import math
from dataclasses import dataclass

import numpy as np

from .polynomials import faddeev_leverrier
from .routh import first_column, hurwitz

#: Kulla's limit ``L'/L <= 0.75`` for a classical tether (Eq. 6.25), per radian.
KULLA = 0.75

# the outward scan of the Rosenbrock test: smallest step, step relative to |k|, and how
# far it goes (per radian)
_SCAN_STEP = 1e-3
_SCAN_RELATIVE = 0.02
_SCAN_LIMIT = 50.0


def _coupled(config, g, k):
    """The frozen coupled block at ``L_ref = 1 m`` and ``L'_ref = k`` (float or sympy)."""
    A0, B, K = config.linear_entries(1.0, g, k)
    idx = (0, 1, 2, 3)
    n = len(A0)
    A = [[A0[i][j] + sum(B[i][m] * K[m][j] for m in range(len(K))) for j in range(n)]
         for i in range(n)]
    return [[A[i][j] for j in idx] for i in idx]


def frozen_char_poly(config, g, k):
    """Characteristic polynomial of the frozen coupled block at ``k = L'_ref/L_ref``.

    Parameters
    ----------
    config : configuration module
    g : dict
        Nondimensional gains.
    k : float or sympy expression, 1/rad
        ``L'_ref / L_ref`` (tau = Omega t). With a sympy symbol the coefficients come
        back as polynomials in it (Eq. 6.18, 9.21, 9.23).

    Returns
    -------
    numpy.ndarray or list of sympy expressions
        Monic coefficients, highest power of ``lambda`` first.
    """
    if hasattr(k, "free_symbols"):
        import sympy

        # Berkowitz: division-free, so float gains do not leave rational functions
        poly = sympy.Matrix(_coupled(config, g, k)).charpoly(sympy.Symbol("lambda"))
        return [sympy.expand(c) for c in poly.all_coeffs()]
    return faddeev_leverrier(np.array(_coupled(config, g, float(k)), dtype=float))


def coefficient_polynomials(config, g):
    """The coefficients of :func:`frozen_char_poly` as polynomials in ``k``.

    Returns
    -------
    list of numpy.ndarray
        One array per power of ``lambda`` (highest first): the coefficients of that
        ``lambda`` coefficient as a polynomial in ``k``, highest power first.
    """
    import sympy

    k = sympy.Symbol("k")
    return [np.array([float(c) for c in sympy.Poly(a, k).all_coeffs()])
            for a in frozen_char_poly(config, g, k)]


def _real_roots(expr, k):
    import sympy

    num, den = sympy.fraction(sympy.together(expr))
    roots = []
    for part in (num, den):
        if not part.has(k):
            continue
        coeffs = [float(c) for c in sympy.Poly(sympy.expand(part), k).all_coeffs()]
        for r in np.roots(coeffs):
            if abs(r.imag) <= 1e-9 * max(1.0, abs(r.real)):
                roots.append(float(r.real))
    return roots


def _component(candidates, ok, direction):
    """The first candidate beyond 0 in ``direction`` where ``ok`` stops holding."""
    cands = sorted((c for c in candidates if c * direction > 0), key=lambda c: c * direction)
    for i, c in enumerate(cands):
        after = cands[i + 1] if i + 1 < len(cands) else c + direction * max(1.0, abs(c))
        if not ok(0.5 * (c + after)):
            return c
    return None


def hurwitz_interval(config, g):
    """The interval of ``k`` around 0 where the frozen coupled block is Hurwitz.

    The boundaries are roots (in ``k``) of the numerators and denominators of the
    first column of the Routh array of :func:`frozen_char_poly`, built symbolically by
    the general routine (:func:`coulomb_tether.stability.routh.first_column`); between
    two such roots the verdict cannot change.

    Parameters
    ----------
    config : configuration module
    g : dict
        Nondimensional gains.

    Returns
    -------
    (float or None, float or None) or None
        ``(lo, hi)``, 1/rad, with ``None`` for a side that is unbounded; ``None``
        when the gains are not stabilising even for a constant reference (``k = 0``).
    """
    import sympy

    def ok(kv):
        return hurwitz(frozen_char_poly(config, g, kv))

    if not ok(0.0):
        return None
    k = sympy.Symbol("k", real=True)
    candidates = []
    for entry in first_column(frozen_char_poly(config, g, k)):
        candidates += _real_roots(sympy.sympify(entry), k)
    return _component(candidates, ok, -1.0), _component(candidates, ok, +1.0)


def hurwitz_region(config, g_fn, k, alpha):
    """Where the frozen system is Hurwitz on a grid of ``k`` and ``alpha`` (Figs. 6.3,
    9.1, 9.3).

    Parameters
    ----------
    config : configuration module
    g_fn : callable
        ``alpha -> gains dict`` (e.g. ``C2~ = alpha sqrt(C1~ - 9)`` at fixed ``C1~``).
    k : array (nk,), 1/rad
    alpha : array (na,)

    Returns
    -------
    numpy.ndarray of bool (na, nk)
    """
    k = np.asarray(k, dtype=float)
    alpha = np.asarray(alpha, dtype=float)
    out = np.zeros((alpha.size, k.size), dtype=bool)
    for i, a in enumerate(alpha):
        g = g_fn(float(a))
        for j, kv in enumerate(k):
            out[i, j] = hurwitz(frozen_char_poly(config, g, kv))
    return out


def rosenbrock_matrix(config, g, k, k_rate=None, polys=None):
    """``S A_c^T + A_c S - S'`` of Eq. 6.19 at ``k`` (``eta`` left out).

    Parameters
    ----------
    config : configuration module
    g : dict
    k : float, 1/rad
    k_rate : float, optional
        ``k' = dk/dtau``; ``-k^2`` (a constant-rate manoeuvre) by default.
    polys : list, optional
        :func:`coefficient_polynomials` of ``(config, g)``, to reuse.

    Returns
    -------
    numpy.ndarray (4, 4)
        Real symmetric. ``S`` uses the exact eigenvalue sensitivities
        ``dlambda/dk = -(dp/dk) / (dp/dlambda)``, so the eigenvalues must be distinct.
    """
    polys = coefficient_polynomials(config, g) if polys is None else polys
    k_rate = -k * k if k_rate is None else k_rate
    a = np.array([np.polyval(p, k) for p in polys])
    da = np.array([np.polyval(np.polyder(p), k) if p.size > 1 else 0.0 for p in polys])
    n = a.size - 1
    lam = np.roots(a)
    dlam = -np.polyval(da, lam) / np.polyval(np.polyder(a), lam)
    powers = np.arange(n)[:, None]
    H = lam[None, :] ** powers
    dH = np.where(powers > 0, powers * lam[None, :] ** np.maximum(powers - 1, 0), 0.0) \
        * dlam[None, :]
    S = (H @ H.conj().T).real
    dS = (dH @ H.conj().T + H @ dH.conj().T).real
    Ac = np.zeros((n, n))
    Ac[:-1, 1:] = np.eye(n - 1)
    Ac[-1] = -a[:0:-1] / a[0]
    R = S @ Ac.T + Ac @ S - dS * k_rate
    return 0.5 * (R + R.T)


def rosenbrock_margin(config, g, k, polys=None):
    """Largest eigenvalue of :func:`rosenbrock_matrix` for a constant-rate manoeuvre.

    Negative exactly where Eq. 6.19 holds for some ``eta > 0``.
    """
    return float(np.linalg.eigvalsh(rosenbrock_matrix(config, g, k, polys=polys))[-1])


def rosenbrock_interval(config, g):
    """The interval of ``k`` around 0 where Rosenbrock's test holds (Eq. 6.19-6.24).

    The margin :func:`rosenbrock_margin` is scanned outwards from ``k = 0`` in steps
    of ``max(1e-3, 0.02 |k|)``, within the Hurwitz interval, and the first sign change
    is root-found (Brent).

    Parameters
    ----------
    config : configuration module
    g : dict
        Nondimensional gains.

    Returns
    -------
    (float or None, float or None) or None
        ``(lo, hi)``, 1/rad; ``None`` for a side where the test still holds at
        ``|k| = 50`` (a manoeuvre doubling its length in 0.014 rad) and the frozen system
        has no bound; ``None`` when the gains fail at ``k = 0``.
    """
    from scipy.optimize import brentq

    bounds = hurwitz_interval(config, g)
    if bounds is None:
        return None
    polys = coefficient_polynomials(config, g)

    def margin(kv):
        return rosenbrock_margin(config, g, kv, polys)

    if not margin(0.0) < 0.0:
        return None
    ends = []
    for direction, bound in ((-1.0, bounds[0]), (1.0, bounds[1])):
        limit = _SCAN_LIMIT if bound is None else abs(bound)
        prev, end = 0.0, None
        while abs(prev) < limit:
            step = max(_SCAN_STEP, _SCAN_RELATIVE * abs(prev))
            # stop short of a Hurwitz boundary, where eigenvalues meet the axis
            cur = direction * min(abs(prev) + step, limit * (1.0 - 1e-9))
            if not margin(cur) < 0.0:
                end = brentq(margin, prev, cur, xtol=1e-12, rtol=1e-12)
                break
            if abs(cur) >= limit * (1.0 - 1e-9):
                end = None if bound is None else bound
                break
            prev = cur
        ends.append(end)
    return ends[0], ends[1]


@dataclass(frozen=True)
class Certificate:
    """Stability certificate of a scenario's manoeuvre (all ``k`` in 1/rad).

    Attributes
    ----------
    hurwitz_k : (float or None, float or None) or None
        :func:`hurwitz_interval`.
    rosenbrock_k : (float or None, float or None) or None
        :func:`rosenbrock_interval`.
    profile_k : (float, float)
        Range of ``L'_ref / L_ref`` the profile visits, per radian (``/ Omega``).
    certified : bool
        The profile stays strictly inside the Rosenbrock interval.
    """

    hurwitz_k: tuple | None
    rosenbrock_k: tuple | None
    profile_k: tuple
    certified: bool

    def to_dict(self):
        """``{"hurwitz_k", "rosenbrock_k", "profile_k": [lo, hi], "certified"}``."""
        def pair(v):
            return None if v is None else [None if x is None else float(x) for x in v]

        return {"hurwitz_k": pair(self.hurwitz_k), "rosenbrock_k": pair(self.rosenbrock_k),
                "profile_k": pair(self.profile_k), "certified": bool(self.certified)}


def inside(interval, lo, hi):
    """True when ``[lo, hi]`` lies strictly inside ``interval`` (``None``: unbounded)."""
    if interval is None:
        return False
    a, b = interval
    return (a is None or a < lo) and (b is None or hi < b)


def certify(config, g, profile, omega):
    """The :class:`Certificate` of gains ``g`` for a reference profile.

    Parameters
    ----------
    config : configuration module
    g : dict
        Nondimensional gains.
    profile : coulomb_tether.profiles.Profile
    omega : float, rad/s
        Orbit rate: ``k`` per radian is ``(L_dot_ref / L_ref) / Omega``.
    """
    from ..errors import ScenarioError

    lo, hi = (v / omega + 0.0 for v in profile.rate_range())
    for v in (lo, hi):
        if not math.isfinite(v):
            raise ScenarioError("reference", "the profile's L'_ref/L_ref is not finite", v)
    rk = rosenbrock_interval(config, g)
    return Certificate(hurwitz_k=hurwitz_interval(config, g), rosenbrock_k=rk,
                       profile_k=(lo, hi), certified=inside(rk, lo, hi))


def certificate(scenario):
    """The :class:`Certificate` of a scenario's gains and reference profile.

    Parameters
    ----------
    scenario : coulomb_tether.scenario.Scenario
        A loaded scenario (not ``freespace``); the numerical core does not read files,
        so load names and paths with :func:`coulomb_tether.scenario.load_scenario`.
    """
    from ..configurations import get_configuration
    from ..errors import ScenarioError
    from ..profiles import from_scenario

    if scenario.configuration == "freespace":
        raise ScenarioError("configuration", "freespace scenarios have no formation "
                            "model to certify", "freespace")
    config = get_configuration(scenario.configuration)
    g = config.gains(scenario.to_dict()["control"])
    return certify(config, g, from_scenario(scenario), scenario.orbit.omega)
