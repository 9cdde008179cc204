"""coulomb-tether: dynamics, stability and control of two-craft Coulomb tether formations.

SI units throughout the API (m, s, kg, C, N, rad); controller gains are the
dissertation's nondimensional tilde gains (``C1~ = C1 / Omega^2``, ``C2~ = C2 / Omega``).

The public entry points are :func:`load_scenario`, :func:`simulate` and
:func:`analyze`; the ``ctether`` command line is a thin layer over them.
"""

from ._version import __version__

_LAZY = {
    "load_scenario": ("scenario", "load_scenario"),
    "Scenario": ("scenario", "Scenario"),
    "simulate": ("simulation", "simulate"),
    "analyze": ("analysis", "analyze"),
    "ScenarioError": ("errors", "ScenarioError"),
    "PhysicalEvent": ("errors", "PhysicalEvent"),
}

__all__ = ["__version__", *_LAZY]


def __getattr__(name):
    # Lazy imports keep `import coulomb_tether` (and `ctether --help`) fast: the
    # numerical modules pull in numba and scipy.
    if name in _LAZY:
        import importlib

        module, attr = _LAZY[name]
        value = getattr(importlib.import_module(f"{__name__}.{module}"), attr)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'coulomb_tether' has no attribute {name!r}")
