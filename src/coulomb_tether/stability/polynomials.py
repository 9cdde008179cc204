"""Characteristic polynomials computed from the configuration models.

Nothing here is typed in: the polynomials are ``det(s I - A)`` of the configuration's
own closed-loop matrix, numerically (numpy) or symbolically (sympy, used by the tests
and the report to show the closed forms of Eq. 4.44, 5.12, 5.16, 5.28).
"""

import numpy as np


def char_poly(config, l_ref, gains, block="coupled"):
    """Characteristic polynomial of a closed-loop block, highest power first.

    Parameters
    ----------
    config : configuration module
    l_ref : float, m
    gains : dict
        Nondimensional gains.
    block : str
        ``"coupled"`` or the name of a decoupled mode.

    Returns
    -------
    numpy.ndarray
        Monic coefficients (nondimensional time).
    """
    model = config.linear_model(l_ref, gains)
    idx = model.coupled if block == "coupled" else model.decoupled[block]
    return faddeev_leverrier(model.block(idx))


def faddeev_leverrier(A):
    """Coefficients of ``det(s I - A)``, highest power first (Faddeev-LeVerrier).

    Works on the matrix entries directly (no eigenvalues), so integer-valued
    polynomials such as Eq. 4.44 come out exact for the small matrices used here.
    """
    A = np.asarray(A, dtype=float)
    n = A.shape[0]
    coeffs = np.zeros(n + 1)
    coeffs[0] = 1.0
    M = np.zeros_like(A)
    eye = np.eye(n)
    for k in range(1, n + 1):
        M = A @ M + coeffs[k - 1] * eye
        coeffs[k] = -np.trace(A @ M) / k
    return coeffs


def char_poly_symbolic(config, block="coupled"):
    """The characteristic polynomial as a sympy expression in ``lambda`` and the gains.

    Returns
    -------
    (sympy.Expr, sympy.Symbol, dict)
        Polynomial, the variable ``lambda``, and the gain symbols by name.
    """
    import sympy

    lam = sympy.Symbol("lambda")
    l_ref = sympy.Symbol("L_ref", positive=True)
    g = {name: sympy.Symbol(f"{name}~", real=True) for name in config.gain_names}
    A0, B, K = (sympy.Matrix(m) for m in config.linear_entries(l_ref, g))
    A = A0 + B * K
    model = config.linear_model(1.0, {name: 1.0 for name in config.gain_names})
    idx = list(model.coupled if block == "coupled" else model.decoupled[block])
    sub = A.extract(idx, idx)
    poly = sympy.expand((lam * sympy.eye(len(idx)) - sub).det())
    return poly, lam, g


def eigenvalues(config, l_ref, gains):
    """Closed-loop eigenvalues of the full linear model (units of Omega).

    Parameters
    ----------
    config : configuration module
    l_ref : float, m
    gains : dict
        Nondimensional gains.
    """
    return np.linalg.eigvals(config.linear_model(l_ref, gains).A)
