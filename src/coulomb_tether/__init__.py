"""coulomb-tether: dynamics, stability and control of two-craft Coulomb tether formations.

SI units throughout the API (m, s, kg, C, N, rad); controller gains are the
dissertation's nondimensional tilde gains (``C1~ = C1 / Omega^2``, ``C2~ = C2 / Omega``).

The public entry points are :func:`load_scenario`, :func:`simulate` and
:func:`analyze`; the ``ctether`` command line is a thin layer over them.
"""

from ._version import __version__

__all__ = ["__version__"]
