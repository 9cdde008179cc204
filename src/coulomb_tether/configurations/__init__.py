"""Relative-equilibrium configurations, one module each, behind one protocol.

See :mod:`coulomb_tether.configurations.base` for the protocol and conventions.
"""

import importlib

from ..errors import ScenarioError

#: configuration name -> module name
REGISTRY = {
    "radial": "radial",
    "along-track": "along_track",
    "orbit-normal": "orbit_normal",
}


def names():
    """Names of the available formation configurations."""
    return tuple(REGISTRY)


def get_configuration(name):
    """The configuration module called ``name`` (e.g. ``"radial"``)."""
    try:
        module = REGISTRY[name]
    except (KeyError, TypeError):
        raise ScenarioError("configuration", "unknown configuration; expected one of "
                            + ", ".join(repr(n) for n in REGISTRY), name) from None
    return importlib.import_module(f"{__name__}.{module}")
