"""Debye screening of the Coulomb force: the one screening law of the package.

A charge in a plasma is shielded over the Debye length lambda_d. Every model that
screens the Coulomb force (the formation dynamics and their controller, the
discretized spheres of chapter 2, the free-space manoeuvres of chapter 3) multiplies
the vacuum law ``k_c q1 q2 / d^2`` by the factor computed here, so a fix lands once.

Two laws, named the same way everywhere (scenario key ``plasma.screening``, the
``--screening`` options of the command line, the datasets):

``"dissertation"``
    ``f(x) = exp(-x)``, ``x = d / lambda_d``: the factor as Eq. 2.7-2.9, 3.6 and 4.2
    apply it to the ``1/d^2`` force.
``"yukawa"``
    ``f(x) = (1 + x) exp(-x)``: minus the gradient of the screened (Yukawa) potential
    ``k_c q exp(-d/lambda_d) / d``, which the dissertation's form omits
    (docs/dissertation-notes.md, Eq. 4.2).

Dimensionless throughout: callers pass ``x = d / lambda_d`` (0 in vacuum, where both
laws give exactly 1).
"""

import math

import numpy as np
from numba import njit

#: the screening laws, in the vocabulary used by the API, the CLI and the datasets
SCREENINGS = ("dissertation", "yukawa")


@njit(cache=True, inline="always", error_model="numpy")
def screening_factor(x, yukawa):
    """The screening factor ``f(x)`` multiplying Coulomb's ``1/d^2`` force.

    Parameters
    ----------
    x : float, dimensionless
        Separation over Debye length, ``d / lambda_d`` (0 in vacuum).
    yukawa : bool
        False: ``exp(-x)`` (Eq. 4.2); True: ``(1 + x) exp(-x)`` (Yukawa gradient).

    Returns
    -------
    float, dimensionless
    """
    f = math.exp(-x)
    if yukawa:
        f *= 1.0 + x
    return f


@njit(cache=True, inline="always", error_model="numpy")
def screening_slope(x, yukawa):
    """The derivative ``df/dx`` of :func:`screening_factor`.

    Needed where a force gradient enters (the shooting sensitivities of chapter 3).

    Parameters
    ----------
    x : float, dimensionless
        Separation over Debye length, ``d / lambda_d``.
    yukawa : bool
        False: ``-exp(-x)``; True: ``-x exp(-x)``.

    Returns
    -------
    float, dimensionless
    """
    g = -math.exp(-x)
    if yukawa:
        g *= x
    return g


def is_yukawa(screening, key="screening"):
    """``True`` for ``"yukawa"``, ``False`` for ``"dissertation"``; else ValueError.

    Parameters
    ----------
    screening : str
        A name of :data:`SCREENINGS`.
    key : str
        The option or key named in the error.
    """
    if screening not in SCREENINGS:
        raise ValueError(f"{key} = {screening!r}: expected one of "
                         + ", ".join(repr(s) for s in SCREENINGS))
    return screening == "yukawa"


@njit(cache=True, error_model="numpy")
def _factor_array(x, yukawa, out):
    for i in range(x.size):
        out[i] = screening_factor(x[i], yukawa)


def debye_factor(s, debye_length=math.inf, screening="dissertation"):
    """The screening factor at distance ``s`` for Debye length ``debye_length``.

    Parameters
    ----------
    s : float or numpy.ndarray, m
        Distance between the charges.
    debye_length : float or numpy.ndarray, m
        Debye length ``lambda_d``; ``inf`` for vacuum.
    screening : {"dissertation", "yukawa"}
        The law (see the module docstring).

    Returns
    -------
    float or numpy.ndarray, dimensionless
    """
    yukawa = is_yukawa(screening)
    lam = np.asarray(debye_length, dtype=float)
    if not np.all(lam > 0.0):
        raise ValueError(f"debye_length = {debye_length!r}: must be positive (m)")
    x = np.asarray(np.asarray(s, dtype=float) / lam, dtype=float)  # 0 in vacuum
    out = np.empty(x.shape)
    _factor_array(np.ascontiguousarray(x).ravel(), yukawa, out.reshape(-1))
    return out if out.ndim else float(out)
