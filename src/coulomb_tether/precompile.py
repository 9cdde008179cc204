"""Compile the engine's kernels ahead of the work that needs them, family by family.

numba compiles a kernel the first time it is called with a new signature, and keeps the
machine code in its disk cache. After a fresh install nothing is cached, and the first
simulations of each kind pay for the compilation of what they call: most of the time of
a first ``ctether reproduce``. The kernels fall into families:

- ``"series"``: the engine (the Taylor series with every jet) and the charge-only
  observer, from a short radial run;
- ``"observers"``: the observer of the configurations with thrusters and the inputs of
  the linear models about a moving reference, called on states (nothing integrated);
- ``"ensembles"``: the ensemble worker and its metrics, which call both the engine and
  the observer, and so come after the other two (:data:`STAGES`).

Runs the series does not cover (the inertial form, looser tolerances) compile the
Runge-Kutta stepper when they first come.

Each family is compiled by calling the public functions on short runs of built-in
scenarios (:func:`coulomb_tether.simulate`, :func:`coulomb_tether.ensemble.ensemble_metrics`,
the observers of :mod:`coulomb_tether.simulation`):
the signatures compiled are the ones real work uses, whatever the engine does inside,
and a kernel that is already cached is only loaded. The families of a stage can be
compiled side by side in separate processes, once the stages before it are done
(:func:`coulomb_tether.report.build.build_report` does); later work then finds every
kernel in the cache.
"""

import warnings

#: a few minutes of simulated time: enough for every kernel to be called
_SECONDS = 600.0


def _short(name):
    from .scenario import load_scenario

    return load_scenario(name).replace({"simulation.duration": _SECONDS})


def _simulate(*names):
    from .simulation import simulate

    for name in names:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")      # a short run's warnings say nothing
            simulate(_short(name))


def _observe(*names):
    import numpy as np

    from .dynamics.problem import build
    from .simulation import observe_linear, observe_nonlinear

    for name in names:
        problem = build(_short(name))
        observe_nonlinear(problem, np.tile(problem.y0, (problem.tau.size, 1)))
        observe_linear(problem, np.zeros((problem.tau.size, 6)))


def _series():
    _simulate("radial-regulation")


def _observers():
    _observe("along-track-regulation", "radial-expand")


def _ensembles():
    import numpy as np

    from .ensemble import ensemble_metrics

    ensemble_metrics(_short("radial-regulation"), {"initial.dL": np.array([0.1, 0.2])})


#: family name -> what compiles it (see the module docstring)
FAMILIES = {"series": _series, "observers": _observers, "ensembles": _ensembles}
#: the order of the families: those of one stage share no kernel; a family calls the
#: kernels of the stages before it (compiled side by side, they would be compiled twice)
STAGES = (("series", "observers"), ("ensembles",))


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
