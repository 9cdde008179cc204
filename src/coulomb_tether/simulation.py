"""``simulate``: the nonlinear and linearised models side by side in one dataset.

The output schema (docs/output.md): dimension ``time`` (s) and, when both models run,
``model`` = ``"linear"``, ``"nonlinear"``; variables ``L``, ``dL``, ``L_ref`` (m), the
configuration's angles (rad), ``q1``, ``q2`` (C), ``Q`` (C^2); global attributes carry
the scenario as TOML and the package version.

The arrays are assembled once (:func:`simulate_arrays`, a :class:`Results`, NumPy
only); :func:`simulate` wraps them as an ``xarray.Dataset``, and ``ctether simulate``
writes them to NetCDF directly, without importing xarray or pandas (0.2-0.3 s of a
cached run).
"""

import warnings

import numpy as np

from ._version import __version__
from .control import allocate_charges
from .dynamics.observe import NCHAN, named, observe
from .dynamics.linear import (initial_state, linear_inputs, propagate_linear,
                              propagate_time_varying, time_varying)
from .dynamics.problem import build
from .configurations.base import reduced_mass
from .dynamics.layout import PERTURB1, PERTURB2
from .dynamics.propagate import propagate
from .perturbations import augmented_linear_system, disturbance_input
from .stability.polynomials import char_poly
from .stability.routh import check_gains

MODELS = ("linear", "nonlinear")


def observe_nonlinear(problem, y):
    """Exact observables from relative-form states ``y`` (..., k, 12).

    L and the angles are taken in the Hill frame of the formation centre of mass
    (o_r along the centre-of-mass position, o_h along its orbital angular momentum),
    through the configuration's exact kinematics; the charge follows the same feedback
    law as the simulation, from the exact separation and separation rate. The work is
    done by the compiled observer that the ensembles use
    (:mod:`coulomb_tether.dynamics.observe`), thrusts included.

    Returns
    -------
    dict of numpy.ndarray, SI units
    """
    y = np.ascontiguousarray(y, dtype=float)
    flat = y.reshape(-1, 12)
    # a writable copy: the view of an unbroadcast tau is read-only, another type to
    # numba than the ensembles' times, and compiled the observer once more
    tau = np.array(np.broadcast_to(problem.tau, y.shape[:-1]).reshape(-1), order="C")
    ch = np.empty((flat.shape[0], NCHAN))
    observe(tau, flat, problem.p, *problem.masses, problem.l0, problem.q0, problem.omega, ch)
    return named(problem, ch.reshape(y.shape[:-1] + (NCHAN,)))


def observe_linear(problem, x):
    """Observables (SI) from linear-model states ``x`` (k, n), n >= 6, at ``problem.tau``.

    State and input names come from the configuration's linear model, so the order
    of the states is the configuration's own (``config.states``). The inputs are
    those the model applied (:func:`coulomb_tether.dynamics.linear.linear_inputs`:
    the charge from the controller's own law, with its limit).
    """
    config, l0 = problem.config, problem.l0
    lin = config.linear_model(l0, problem.gains)
    x = x[:, :len(lin.states)]
    col = {name: x[:, i] for i, name in enumerate(lin.states)}
    u, Q, saturated = linear_inputs(problem, x)
    dL = col["dL"]
    q1, q2 = allocate_charges(Q)
    L_ref = problem.profile.evaluate(problem.time)[0]
    out = {"L": L_ref + dL, "dL": dL, config.angles[0]: col[config.angles[0]],
           config.angles[1]: col[config.angles[1]], "Q": Q, "q1": q1, "q2": q2,
           "cm_offset": np.zeros(len(dL)), "saturated": saturated}
    m1, m2 = problem.masses
    scale = reduced_mass(m1, m2) * problem.omega**2                  # m/tau^2 -> N
    for name in config.thrusters:
        out[name] = u[:, lin.inputs.index(f"u_{name}")] * scale
    return out


def linear_run(problem, lin, x0):
    """Propagate the linear model, with the rotating SRP disturbance when enabled.

    Parameters
    ----------
    problem : coulomb_tether.dynamics.problem.Problem
    lin : coulomb_tether.configurations.base.LinearModel
    x0 : numpy.ndarray (6,)

    Returns
    -------
    numpy.ndarray (k, n)
        States at ``problem.tau`` (the disturbance states appended when present).
    """
    p = problem.p
    a1, a2 = p[PERTURB1:PERTURB1 + 3], p[PERTURB2:PERTURB2 + 3]
    if time_varying(problem):
        da = (a1 - a2) * problem.l0 if (np.any(a1) or np.any(a2)) else None
        return propagate_time_varying(problem, x0, da)
    if not (np.any(a1) or np.any(a2)):
        return propagate_linear(lin.A, x0, problem.tau, rtol=problem.rtol, atol=problem.atol,
                                omega=problem.omega)
    E = disturbance_input(problem.config, problem.l0)
    da = (a1 - a2) * problem.l0                       # Omega^2 L0 -> m per tau^2
    F = augmented_linear_system(lin.A, E, da)
    return propagate_linear(F, np.concatenate([x0, [1.0, 0.0, 1.0]]), problem.tau,
                            rtol=problem.rtol, atol=problem.atol, omega=problem.omega)


_ATTRS = {
    "L": ("m", "separation distance"),
    "dL": ("m", "separation error L - L_ref"),
    "L_ref": ("m", "reference separation"),
    "L_ref_rate": ("m/s", "rate of the reference separation"),
    "saturated": ("1", "1 where the commanded charge was clipped to control.q_max"),
    "psi": ("rad", "in-plane angle psi"),
    "theta": ("rad", "out-of-plane angle theta"),
    "phi": ("rad", "angle phi"),
    "Q": ("C^2", "charge product q1 q2"),
    "q1": ("C", "charge of craft 1"),
    "q2": ("C", "charge of craft 2"),
    "cm_offset": ("m", "distance of the formation centre of mass from the chief"),
    "F1": ("N", "thrust of craft 1 along b1 (craft 2: the opposite)"),
    "F2": ("N", "thrust of craft 1 along b2 (craft 2: the opposite)"),
    "F3": ("N", "thrust of craft 1 along b3 (craft 2: the opposite)"),
}


def simulate(scenario, *, model="both", engine="numba", progress=None):
    """Simulate ``scenario`` with the nonlinear model, the linear model, or both.

    Parameters
    ----------
    scenario : Scenario or str
        A scenario, a built-in name or a TOML path.
    model : {"both", "linear", "nonlinear"}
        Which models to run.
    engine : {"numba", "scipy", "heyoka"}
        Propagation engine of the nonlinear model (see
        :func:`coulomb_tether.dynamics.propagate.propagate`); ``"scipy"`` is an
        independent integrator on the same compiled right-hand side.
    progress : callable, optional
        Called as ``progress(message)`` at each stage (the library prints nothing).

    Returns
    -------
    xarray.Dataset
        Variables ``L``, ``dL``, ``L_ref`` (m), the configuration's angles (rad),
        ``q1``, ``q2`` (C), ``Q`` (C^2), ``cm_offset`` (m), thrusts (N) where the
        configuration has them; ``model`` dimension when both run.

    Raises
    ------
    ScenarioError
        Invalid scenario, ``model``, ``engine`` or ``progress``, naming it.
    PhysicalEvent
        Collision, non-finite state or integrator failure, with its time.
    """
    return _simulate(scenario, model, engine, progress, 3).to_xarray()


def simulate_arrays(scenario, *, model="both", engine="numba", progress=None):
    """:func:`simulate`'s arrays, before any xarray: a :class:`Results`.

    The same parameters and errors as :func:`simulate`; ``simulate(...)`` is
    ``simulate_arrays(...).to_xarray()``.
    """
    return _simulate(scenario, model, engine, progress, 3)


def _simulate(scenario, model, engine, progress, stacklevel):
    from .dynamics.propagate import ENGINES
    from .errors import ScenarioError, check_choice
    from .scenario import load_scenario

    scenario = load_scenario(scenario)
    check_choice("model", model, ("both",) + MODELS)
    check_choice("engine", engine, ENGINES)
    if progress is not None and not callable(progress):
        raise ScenarioError("progress", "expected a callable or None", progress)
    if scenario.configuration == "freespace":
        raise ScenarioError("configuration", "freespace scenarios are solved with "
                            "'ctether bangbang', not simulated", scenario.configuration)
    problem = build(scenario)
    lin = problem.config.linear_model(problem.l0, problem.gains)
    check_gains(char_poly(problem.config, problem.l0, problem.gains), problem.gains)
    if problem.screening < 0.95:
        warnings.warn(f"Debye screening at L0/lambda_d = {-np.log(problem.screening):.3g}: "
                      "the controller compensates the factor at L_ref, but the linear "
                      "model omits its gradient", RuntimeWarning, stacklevel=stacklevel)
    runs = MODELS if model == "both" else (model,)
    data = {}
    for name in runs:
        if progress:
            progress(f"{name} model")
        if name == "linear":
            x0 = initial_state(problem, scenario.to_dict()["initial"])
            data[name] = observe_linear(problem, linear_run(problem, lin, x0))
        else:
            data[name] = observe_nonlinear(problem, propagate(problem, engine=engine))
    attrs = {}
    if "nonlinear" in data:
        from .dynamics.propagate import integrator_name

        attrs["integrator"] = integrator_name(problem, engine)
    return _results(scenario, problem, data, attrs)


class Variable:
    """One array of :class:`Results`: dimension names, values and attributes.

    The attributes are those of the dataset (``units``, ``long_name``); ``dtype``,
    ``shape`` and an empty ``encoding`` are there for the NetCDF writer
    (:func:`coulomb_tether.io.write_dataset`), which reads an ``xarray.Variable`` the
    same way.
    """

    def __init__(self, dims, values, attrs=None):
        self.dims = tuple(dims)
        self.values = np.asarray(values)
        self.attrs = dict(attrs or {})

    @property
    def dtype(self):
        return self.values.dtype

    @property
    def shape(self):
        return self.values.shape

    @property
    def encoding(self):
        return {}


class Results:
    """A simulation's variables, coordinates and attributes as NumPy arrays.

    ``variables`` holds the data variables, then the coordinates (``time``, and
    ``model`` when both models ran), in the order of the dataset's variables;
    ``attrs`` the global attributes. Reads like an ``xarray.Dataset`` where the
    command line and the NetCDF writer need it (``ds[name].values``, ``name in ds``,
    ``ds.dims``, ``ds.sizes``, ``ds.coords``, ``ds.attrs``); :meth:`to_xarray` is the
    dataset itself.
    """

    def __init__(self, variables, attrs):
        self.variables = dict(variables)
        self.attrs = dict(attrs)

    def __getitem__(self, name):
        return self.variables[name]

    def __contains__(self, name):
        return name in self.variables

    @property
    def dims(self):
        """``{dimension: size}``, in order of first use."""
        out = {}
        for var in self.variables.values():
            for dim, size in zip(var.dims, var.shape):
                out.setdefault(dim, size)
        return out

    sizes = dims

    @property
    def coords(self):
        """The coordinate names: every coordinate is its dimension's index."""
        return [name for name, var in self.variables.items() if var.dims == (name,)]

    def to_xarray(self):
        """The ``xarray.Dataset`` of these arrays (the same arrays, not copies)."""
        # Variables on xarray's fast path, and the indexes built here from pandas:
        # xarray's general conversion asks dask whether each array is one of its own,
        # importing dask.array when installed (0.35 s of a cached `ctether simulate`),
        # and building an index from an array imports dask itself (0.1-0.2 s).
        # tests/test_netcdf_writer.py holds the result identical to the general
        # constructor's.
        import pandas as pd
        import xarray as xr
        from xarray.indexes import PandasIndex

        data, coords, indexes = {}, {}, {}
        coord_names = set(self.coords)
        for name, var in self.variables.items():
            if name not in coord_names:
                data[name] = xr.Variable(var.dims, var.values, var.attrs, fastpath=True)
                continue
            idx = PandasIndex(pd.Index(var.values, name=name), name,
                              coord_dtype=var.values.dtype)
            coords.update(idx.create_variables({name: xr.Variable(
                (name,), var.values, var.attrs or None, fastpath=True)}))
            indexes[name] = idx
        return xr.Dataset(data, coords=xr.Coordinates(coords, indexes=indexes),
                          attrs=dict(self.attrs))


def _results(scenario, problem, data, extra_attrs=None):
    def var(dims, values, name):
        unit, long_name = _ATTRS[name]
        return Variable(dims, values, {"units": unit, "long_name": long_name})

    time = problem.time
    names = list(next(iter(data.values())))
    both = len(data) > 1
    variables = {}
    for name in names:
        if both:
            variables[name] = var(("model", "time"), np.stack([data[m][name] for m in data]),
                                  name)
        else:
            variables[name] = var(("time",), next(iter(data.values()))[name], name)
    L_ref, L_ref_rate, _ = problem.profile.evaluate(time)
    for name, values in (("L_ref", L_ref), ("L_ref_rate", L_ref_rate)):
        variables[name] = var(("time",), values, name)
    variables["time"] = Variable(("time",), np.asarray(time, dtype=float),
                                 {"units": "s", "long_name": "time"})
    if both:
        variables["model"] = Variable(("model",), np.array(list(data)))
    attrs = {"scenario": scenario.to_toml(), "coulomb_tether_version": __version__,
             "configuration": scenario.configuration, "Q_ref": problem.q_ref,
             "Q_ref_units": "C^2", "dynamics": problem.dynamics,
             "omega": problem.omega, "omega_units": "rad/s", **(extra_attrs or {})}
    return Results(variables, attrs)
