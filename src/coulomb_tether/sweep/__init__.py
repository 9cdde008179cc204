"""Sweeps and Monte Carlo: grids over any scenario field x random draws, resumable.

``coulomb_tether.sweep(spec, out=DIR)`` (CLI: ``ctether sweep SPEC.toml``) runs every
point of a spec (:mod:`.spec`) as lane ensembles (:mod:`.points`), reduces each run to
its metrics (:mod:`.metrics`) and streams them into ``DIR/sweep.zarr`` (:mod:`.store`),
on local worker processes or a Dask cluster (:mod:`.run`). :func:`open_sweep` reads a
store back.

The package itself is callable, ``coulomb_tether.sweep(spec)``, so that the name means
the function whether or not the package was imported first.
"""

import sys
import types

from .run import run_task, sweep
from .spec import parse
from .store import open_sweep

__all__ = ["sweep", "open_sweep", "parse", "run_task"]


class _CallableModule(types.ModuleType):
    def __call__(self, *args, **kwargs):
        return sweep(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
