"""coulomb-tether: dynamics, stability and control of two-craft Coulomb tether formations.

SI units throughout the API (m, s, kg, C, N, rad); controller gains are the
dissertation's nondimensional tilde gains (``C1~ = C1 / Omega^2``, ``C2~ = C2 / Omega``).

The public entry points are :func:`load_scenario`, :func:`simulate` and
:func:`analyze`; the ``ctether`` command line is a thin layer over them.
"""

import os as _os
import sys as _sys

from ._version import __version__


def _configure_numba_cache():
    """Key numba's on-disk cache by a digest of this package's sources.

    numba invalidates a cached function only when its own file changes, not when a
    function it inlines from another module does: an edit to the right-hand side
    would otherwise keep running the old compiled engine. One cache folder per source
    digest makes every change start from a clean cache. A user's NUMBA_CACHE_DIR wins.
    """
    if "NUMBA_CACHE_DIR" in _os.environ:
        return
    import hashlib
    from pathlib import Path

    here = Path(__file__).parent
    digest = hashlib.sha1(__version__.encode())
    for path in sorted(here.rglob("*.py")):
        digest.update(path.relative_to(here).as_posix().encode())
        digest.update(path.read_bytes())
    root = Path(_os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    folder = str(root / "coulomb-tether" / "numba" / digest.hexdigest()[:16])
    if "numba" in _sys.modules:
        _sys.modules["numba"].config.CACHE_DIR = folder
    else:
        _os.environ["NUMBA_CACHE_DIR"] = folder


_configure_numba_cache()

_LAZY = {
    "load_scenario": ("scenario", "load_scenario"),
    "Scenario": ("scenario", "Scenario"),
    "simulate": ("simulation", "simulate"),
    "analyze": ("analysis", "analyze"),
    "simulate_ensemble": ("ensemble", "simulate_ensemble"),
    "out_of_plane_bound": ("outofplane", "bound"),
    "sweep": ("sweep", "sweep"),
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
