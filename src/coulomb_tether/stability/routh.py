"""A general Routh-Hurwitz test, numeric and symbolic.

``routh_table`` builds the Routh array of any real polynomial (coefficients highest
power first); a polynomial is Hurwitz (all roots in the open left half plane) iff
every entry of the first column is nonzero and of the same sign. With sympy
coefficients the first column gives the stability conditions in closed form
(Eq. 4.45 for the radial tether).
"""

import warnings

import numpy as np


class StabilityWarning(UserWarning):
    """Gains that do not make the linearised closed loop asymptotically stable."""


def routh_table(coeffs):
    """The Routh array of the polynomial with ``coeffs`` (highest power first).

    Parameters
    ----------
    coeffs : sequence of float or sympy expressions
        ``a0 s^n + a1 s^(n-1) + ... + an``; ``a0`` nonzero.

    Returns
    -------
    list of lists
        Rows s^n ... s^0. A zero pivot is kept (the numeric test then fails); no
        epsilon substitution is made, since a zero pivot already means "not Hurwitz".
    """
    coeffs = list(coeffs)
    n = len(coeffs) - 1
    width = n // 2 + 1
    rows = [coeffs[0::2] + [0] * (width - len(coeffs[0::2])),
            coeffs[1::2] + [0] * (width - len(coeffs[1::2]))]
    for _ in range(n - 1):
        above, pivot_row = rows[-2], rows[-1]
        pivot = pivot_row[0]
        if _is_zero(pivot):
            rows.append([0] * width)
            continue
        new = [(pivot * above[j + 1] - above[0] * pivot_row[j + 1]) / pivot
               for j in range(width - 1)] + [0]
        rows.append([_simplify(v) for v in new])
    return rows[: n + 1]


def first_column(coeffs):
    """First column of the Routh array: the Routh-Hurwitz conditions."""
    return [row[0] for row in routh_table(coeffs)]


def hurwitz(coeffs):
    """True when every root of the real polynomial ``coeffs`` has a negative real part.

    Parameters
    ----------
    coeffs : sequence of float
        Highest power first.
    """
    col = np.array(first_column([float(c) for c in coeffs]), dtype=float)
    if not np.all(np.isfinite(col)) or np.any(col == 0.0):
        return False
    return bool(np.all(col > 0) or np.all(col < 0))


def check_gains(coeffs, gains, stacklevel=3):
    """Warn with :class:`StabilityWarning` when ``coeffs`` fail the test; return verdict."""
    ok = hurwitz(coeffs)
    if not ok:
        warnings.warn(f"gains {gains} fail the Routh-Hurwitz test: the linearised closed "
                      "loop is not asymptotically stable", StabilityWarning,
                      stacklevel=stacklevel)
    return ok


def _is_zero(value):
    try:
        return bool(value == 0)
    except TypeError:
        return False


def _simplify(value):
    simplify = getattr(value, "simplify", None)
    if simplify is not None and not isinstance(value, (int, float)):
        import sympy

        return sympy.factor(sympy.simplify(value))
    return value
