"""Compile the engine's kernels ahead of the work that needs them, family by family.

numba compiles a kernel the first time it is called with a new signature, and keeps the
machine code in its disk cache. After a fresh install nothing is cached, and the first
simulations of each kind pay for the compilation of what they call: most of the time of
a first ``ctether reproduce``. The kernels fall into two families that share little:

- ``"series"``: the Taylor series and what the runs it integrates need (the radial
  tether under charge control, its observer, the constant-coefficient linear model), and
  the observer of the configurations with thrusters (called on states, not integrated);
- ``"general"``: the Runge-Kutta stepper of every other run (thrusters, reference
  profiles, perturbations, the linear time-varying model), then the ensemble kernels,
  which can call that stepper and so come after it.

Each family is compiled by running short simulations of built-in scenarios through the
public functions (:func:`coulomb_tether.simulate`, :func:`coulomb_tether.ensemble.ensemble_metrics`):
the signatures compiled are the ones real work uses, whatever the engine does inside,
and a kernel that is already cached is only loaded. Two processes can compile the two
families side by side (:func:`coulomb_tether.report.build.build_report` does) and the
later work finds every kernel in the cache.
"""

import warnings

#: a few minutes of simulated time: enough for every kernel to be called
_SECONDS = 600.0


def _short(name, **changes):
    from .scenario import load_scenario

    return load_scenario(name).replace({"simulation.duration": _SECONDS, **changes})


def _simulate(*names):
    from .simulation import simulate

    for name in names:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")      # a short run's warnings say nothing
            simulate(_short(name))


def _observe(*names):
    import numpy as np

    from .dynamics.problem import build
    from .simulation import observe_nonlinear

    for name in names:
        problem = build(_short(name))
        observe_nonlinear(problem, np.tile(problem.y0, (problem.tau.size, 1)))


def _series():
    _simulate("radial-regulation")
    _observe("along-track-regulation")


def _general():
    import numpy as np

    from .ensemble import ensemble_metrics

    _simulate("along-track-regulation", "orbit-normal-srp", "radial-expand",
              "radial-expand-smooth", "along-track-expand")
    ensemble_metrics(_short("radial-regulation"), {"initial.dL": np.array([0.1, 0.2])})


#: family name -> what compiles it (see the module docstring)
FAMILIES = {"series": _series, "general": _general}


def compile_family(name):
    """Compile (or load from the disk cache) the kernels of family ``name``.

    Parameters
    ----------
    name : str
        A key of :data:`FAMILIES`.

    Raises
    ------
    ValueError
        ``name`` is not a family.
    """
    try:
        run = FAMILIES[name]
    except KeyError:
        raise ValueError(f"family = {name!r}: expected one of {sorted(FAMILIES)}") from None
    run()
