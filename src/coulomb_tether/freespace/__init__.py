"""Chapter 3: free-space bang-bang Coulomb reconfiguration of two craft.

SI units throughout: lengths in m, times in s, masses in kg, voltages in V, charges in
C, forces in N. Every function takes and returns plain floats or NumPy arrays.

Model (Section 3.2). Two spheres of masses ``m1, m2`` and radii ``r1, r2`` move on a line
through their centre of mass. With ``d = x1 - x2`` (Eq. 3.1) and the centre-of-mass
condition (Eq. 3.2, 3.3) the equation of motion of craft 1 (Eq. 3.8) is equivalent to
the relative equation

    d'' = F(d) / mu,     mu = m1 m2 / (m1 + m2),
    F(d) = (r1 r2 / k_c) V1 V2 S(d / lambda_d) / d^2          (Eq. 3.6)

with gravity neglected as in Eq. 3.8 and ``S`` the screening factor of
:mod:`coulomb_tether.screening`: ``exp(-d/lambda_d)`` as Eq. 3.6 writes it
(``screening="dissertation"``, the default) or the gradient of the Yukawa potential
(``screening="yukawa"``). Both craft carry the same voltage magnitude ``V``:
``V1 V2 = +V^2`` (repulsion) for ``0 < t <= t0`` and ``-V^2`` (attraction) afterwards,
the bang-bang law of Eq. 3.9. The problem is to find ``(V, t0)`` such that the craft,
starting at rest at ``d0``, come to rest at ``d1`` at ``t = t_max``.

Modules, after the physics:

:mod:`.force`
    The relative equation of motion: force shape, its slope, ``A <-> V``.
:mod:`.quadrature`
    ``method="semi-analytic"``: energy quadrature of the two phases (compiled).
:mod:`.shooting`
    ``method="shooting"``, the dissertation's: Newton on ``(V, t0)`` with sensitivity
    equations, started from Eqs. 3.10-3.11 and continued by homotopy (Fig. 3.4).
:mod:`.solve`, :mod:`.maps`, :mod:`.histories`
    One manoeuvre, maps over times and separations, and independent time histories.
:mod:`.problem`
    The records, the scenario layout and the parameter checks.

Notes on the dissertation
-------------------------
Eq. 3.11 (the initial guess) is dimensionally inconsistent as printed: it multiplies by
``t_max^2`` and omits the mass. Constant force over two halves of ``t_max`` gives
``V1 V2 = 4 m1 (x1_bar - x1) k_c d_bar^2 / (r1 r2 t_max^2 exp(-d_bar/lambda_d))``,
which :func:`initial_guess` implements (``m1 (x1_bar - x1) = mu (d_bar - d)``).
"""

from .maps import voltage_map
from .problem import BangBangSolution, FreeSpaceProblem, problem_from_dict
from .histories import replay
from .shooting import initial_guess
from .solve import solve_bangbang

__all__ = [
    "FreeSpaceProblem",
    "BangBangSolution",
    "problem_from_dict",
    "initial_guess",
    "solve_bangbang",
    "voltage_map",
    "replay",
]
