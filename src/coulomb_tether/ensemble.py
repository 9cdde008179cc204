"""Ensembles: many nonlinear runs of one scenario with varied initial conditions.

``simulate_ensemble(scenario, initial)`` integrates every run with the compiled engine
in parallel (threads over blocks of runs, in compiled code that holds no GIL). Runs are
independent and deterministic, so the result does not depend on the number of threads:
parallel equals serial bit for bit.

Memory stays bounded: each thread integrates one block of runs at a time into its own
buffer and observes it there, in compiled code, writing the channels straight into the
arrays the dataset holds. With ``reduce="summary"`` only the tail of each run is
observed and reduced to per-run statistics in the kernel, and with
``reduce="metrics"`` each run is reduced to the performance metrics of
:mod:`coulomb_tether.metrics` (what a sweep records), so no history is ever held and
1e5 runs need a few blocks of samples in all.

Failure policy: a run that collides, becomes non-finite or fails to integrate does not
stop the ensemble; its ``status`` and ``message`` record what happened and when, and
its samples after the event are NaN.
"""

import collections
import contextlib
import math
import mmap
import numbers
import threading
import weakref
from collections.abc import Mapping

import numba
import numpy as np

from ._version import __version__
from .dynamics import engine as _engine
from .dynamics import observe as _observe
from .dynamics.equations import MODELS, to_inertial
from .dynamics.layout import CONFIG
from .dynamics.observe import ANGLE_CODES, NCHAN, STATS, block_size, outputs
from .dynamics.problem import build, initial_offsets
from .errors import ScenarioError, check_choice, check_count
from .metrics import (MEASURES, RUN_METRICS, SETTLE_DL, final_orbit_start, finish,
                      out_of_plane_angle)

#: per-run statistics of ``reduce="summary"`` (over the last ``tail`` of the run)
SUMMARY = STATS
#: what each ``reduce`` keeps: the kernel's mode
_MODES = {"none": _observe.HISTORIES, "summary": _observe.SUMMARY,
          "metrics": _observe.METRICS}


def _as_floats(dotted, values):
    try:
        array = np.asarray(values)
        if array.dtype.kind not in "iuf":   # bools, strings and objects are not numbers
            if array.dtype.kind != "O":
                raise TypeError
            array = array.astype(float)     # Python ints beyond int64, or mixed
    except (TypeError, ValueError, OverflowError):
        raise ScenarioError(dotted, "expected an array of numbers", values) from None
    return array.astype(float)


def _initial_arrays(scenario, initial):
    if not isinstance(initial, Mapping):
        raise ScenarioError("initial", "expected a dict {'initial.dL': array, ...}", initial)
    base = scenario.to_dict()["initial"]
    arrays, n = {}, None
    for dotted, values in initial.items():
        table, _, key = dotted.partition(".") if isinstance(dotted, str) else ("", "", "")
        if table != "initial" or key not in base:
            raise ScenarioError(dotted if isinstance(dotted, str) else "initial",
                                "expected an 'initial.*' key of this configuration; "
                                "valid keys are: " + ", ".join(f"initial.{k}" for k in base))
        values = _as_floats(dotted, values)
        if values.ndim != 1:
            raise ScenarioError(dotted, "expected a one-dimensional array of values")
        if n is not None and values.size != n:
            raise ScenarioError(dotted, f"has {values.size} values, the other keys {n}")
        n = values.size
        arrays[key] = values
    if not n:
        raise ScenarioError("initial", "give at least one 'initial.*' array with one or "
                            "more values")
    _check_runs(scenario, arrays, n)
    return arrays, n


def _check_runs(scenario, arrays, n):
    """Every run through the checks of a single run (ranges, contact), same messages."""
    from .scenario import initial_checker

    check = initial_checker(scenario)
    if check.all_pass(arrays):
        return
    columns = {key: values.tolist() for key, values in arrays.items()}
    for i in range(n):
        try:
            check({key: column[i] for key, column in columns.items()})
        except ScenarioError as exc:
            raise ScenarioError(exc.key, f"{exc.reason} (ensemble run {i})",
                                exc.value) from None


def simulate_ensemble(scenario, initial, *, reduce="none", tail=0.1, settle_dL=SETTLE_DL,
                      chunk=4096, threads=None, max_bytes=2 * 1024**3, progress=None):
    """Run the nonlinear model of ``scenario`` for N sets of initial conditions.

    Parameters
    ----------
    scenario : Scenario or str
        Template scenario (built-in name, TOML path or Scenario).
    initial : dict
        ``{"initial.dL": array (N,), "initial.psi": array (N,), ...}`` in the SI units
        of the [initial] table; keys not given keep the scenario's value.
    reduce : {"none", "summary", "metrics"}
        ``"none"``: every run's time histories (dimensions ``run``, ``time``).
        ``"summary"``: per-run statistics only (``stat`` = final value, max |x| and RMS
        over the last ``tail`` fraction of the run, skipping the NaN samples after a
        run stopped; NaN when none is left), bounded memory for any N.
        ``"metrics"``: the performance metrics of :mod:`coulomb_tether.metrics` per run
        (settling time, max |dL|, max |q1|, saturated time, final dL, final
        out-of-plane amplitude), bounded memory for any N.
    tail : float
        Fraction of the run used by the tail statistics (0 < tail <= 1).
    settle_dL : float, m
        The settling threshold on |dL| of ``reduce="metrics"``.
    chunk : int
        Runs per call of the compiled kernel: ``progress`` is called after each. Each
        call has its own start, and its threads wait for the slowest block at its end:
        fewer, larger calls are faster (``benchmarks/bench_ensemble.py``).
    threads : int, optional
        threads (default: ``numba.get_num_threads()``, all cores unless set).
    max_bytes : int
        Refuse ``reduce="none"`` when the output would exceed this many bytes.
    progress : callable, optional
        Called with the number of runs done after each chunk.

    Returns
    -------
    xarray.Dataset
        ``run`` dimension; the scenario's output variables (``L``, ``dL``, angles,
        ``Q``, ``q1``, ``q2``, ``cm_offset``) or the metrics, the varied initial
        values, and ``status``, ``message``, ``t_stop`` (s) per run.

    Raises
    ------
    ScenarioError
        Naming the argument (``initial``, ``reduce``, ``threads``, ...) or the key: each
        run's initial values pass the same range and contact checks as a single run,
        with the same message and the run's index.
    """
    from .scenario import load_scenario

    scenario = load_scenario(scenario)
    check_choice("reduce", reduce, tuple(_MODES))
    if isinstance(tail, bool) or not isinstance(tail, numbers.Real) or not 0.0 < tail <= 1.0:
        raise ScenarioError("tail", "must be a number in (0, 1] (fraction of the run)", tail)
    if isinstance(max_bytes, bool) or not isinstance(max_bytes, numbers.Real) \
            or not max_bytes > 0:
        raise ScenarioError("max_bytes", "must be a positive number of bytes", max_bytes)
    problem, arrays, n = _prepare(scenario, initial)
    if reduce == "none":
        size = n * problem.tau.size * 8 * len(outputs(problem))
        if size > max_bytes:
            raise ScenarioError("reduce", f"{n} runs x {problem.tau.size} samples would "
                                f"need {size / 1024**3:.1f} GiB; use reduce='summary' or "
                                "fewer simulation.samples", reduce)
    raw = _run(scenario, problem, arrays, n, _MODES[reduce], tail, settle_dL, chunk,
               threads, progress)
    return _dataset(scenario, problem, arrays, *raw, reduce, tail, settle_dL)


def ensemble_metrics(scenario, initial, *, settle_dL=SETTLE_DL, threads=None):
    """The metrics of :func:`simulate_ensemble` with ``reduce="metrics"`` as plain arrays.

    What a sweep's worker calls: the same runs and bits, without building a dataset
    (a worker process then never imports xarray).

    Returns
    -------
    dict
        ``{name: array (N,)}`` for every name of
        :data:`coulomb_tether.metrics.RUN_METRICS`.
    """
    from .scenario import load_scenario

    scenario = load_scenario(scenario)
    problem, arrays, n = _prepare(scenario, initial)
    stats, status, t_stop, _ = _run(scenario, problem, arrays, n, _observe.METRICS, 1.0,
                                    settle_dL, 4096, threads, None)
    return finish(stats[0], problem.time, status, t_stop / problem.omega)


def _prepare(scenario, initial):
    if scenario.configuration == "freespace":
        raise ScenarioError("configuration", "freespace scenarios have no formation "
                            "dynamics to run; use 'ctether bangbang'", "freespace")
    arrays, n = _initial_arrays(scenario, initial)
    problem = build(scenario)
    if int(problem.p[CONFIG]) not in ANGLE_CODES:
        raise ScenarioError("configuration", "ensembles do not yet observe this "
                            "configuration's angles in compiled code",
                            scenario.configuration)
    return problem, arrays, n


def _run(scenario, problem, arrays, n, mode, tail, settle_dL, chunk, threads, progress):
    """Every run through the kernel in mode ``mode``; ``(outputs, status, t_stop,
    n_steps)``: the histories (outputs, runs, samples) or statistics (outputs, runs,
    k), and per run the status, the nondimensional stop time and the steps."""
    chunk = check_count("chunk", chunk, what="a number of runs per batch")
    if threads is not None:
        threads = check_count("threads", threads, hi=numba.config.NUMBA_NUM_THREADS,
                              what="a number of threads")
    if isinstance(settle_dL, bool) or not isinstance(settle_dL, numbers.Real) \
            or not 0.0 < settle_dL < math.inf:
        raise ScenarioError("settle_dL", "must be a positive number of metres", settle_dL)
    if progress is not None and not callable(progress):
        raise ScenarioError("progress", "expected a callable or None", progress)
    samples = problem.tau.size
    kept = outputs(problem)
    base = scenario.to_dict()["initial"]
    m1, m2 = problem.masses
    dynamics = problem.dynamics
    contact = (problem.radii[0] + problem.radii[1]) / problem.l0
    time = problem.time
    rows = np.full(NCHAN, -1, dtype=np.int64)
    for v, (c, _) in enumerate(kept):
        rows[c] = v
    options = np.array([float(settle_dL), -1.0])
    if mode == _observe.METRICS:
        first_tail = final_orbit_start(time, problem.omega)
        angle = out_of_plane_angle(scenario.configuration)
        channels = dict((name, c) for c, name in kept)
        options[1] = -1.0 if angle is None else channels[angle]
    else:
        tail_mask = time >= time[-1] * (1.0 - tail) - 1e-9 * time[-1]
        first_tail = int(np.argmax(tail_mask))  # the mask is a suffix: it holds the last
    # the kernel writes every run's channels straight into the arrays the dataset
    # holds (one contiguous (runs, samples) or (runs, k) block per variable)
    hist = _histories((len(kept), n if mode == _observe.HISTORIES else 0, samples))
    if mode == _observe.METRICS:
        stats = np.empty((1, n, len(_observe.METRIC_STATS)))
    else:
        stats = np.empty((len(kept), n if mode == _observe.SUMMARY else 0, len(SUMMARY)))
    status = np.zeros(n, dtype=np.int64)
    t_stop = np.zeros(n)
    n_steps = np.zeros(n, dtype=np.int64)
    scales = np.array([m1, m2, problem.l0, problem.q0, problem.omega])
    workers = numba.get_num_threads() if threads is None else threads
    # every run has the parameters of problem.p: the rule gives them all one engine
    series_only = bool(_engine.uses_series(MODELS[dynamics], problem.rtol))
    for start in range(0, n, chunk):
        stop = min(start + chunk, n)
        k = stop - start
        # all runs of the chunk at once: row i is exactly run i's single-run state
        values = {**base, **{key: arr[start:stop] for key, arr in arrays.items()}}
        # a writable copy always: a read-only view (the offsets already (k, 12))
        # would be another type to numba, and compile the kernel a second time
        Y0 = np.array(np.broadcast_to(
            initial_offsets(problem.config, values, problem.l0, problem.omega, m1, m2),
            (k, 12)), order="C")
        if dynamics == "inertial":
            Y0 = to_inertial(0.0, Y0, problem.rn)
        P = np.broadcast_to(problem.p, (k, problem.p.size)).copy()
        block = block_size(samples, k, workers)
        with _buffers((workers, block, samples, 12)) as buffers:
            _observe.integrate_observe_many(
                MODELS[dynamics], Y0, P, problem.tau, problem.rtol, problem.atol,
                np.full(k, contact), 10_000_000, scales, dynamics == "inertial", rows,
                start, first_tail, mode, options, hist, stats, status[start:stop],
                t_stop[start:stop], n_steps[start:stop], block, buffers, series_only)
        if progress is not None:
            progress(stop)
    return (hist if mode == _observe.HISTORIES else stats), status, t_stop, n_steps


#: the kernel's state buffers are kept between calls up to this size (bytes): fresh
#: memory pays for its page faults at every call
KEEP_BUFFERS = 128 * 2**20
_kept = {"lock": threading.Lock(), "array": None}


@contextlib.contextmanager
def _buffers(shape):
    """Scratch of ``shape`` for one kernel call: the kept one when it is free (a call
    from another thread at the same time gets its own)."""
    size = math.prod(shape)
    lock = _kept["lock"]
    if size * 8 > KEEP_BUFFERS or not lock.acquire(blocking=False):
        yield np.empty(shape)
        return
    try:
        if _kept["array"] is None or _kept["array"].size < size:
            _kept["array"] = None            # free the old one before the new is touched
            _kept["array"] = np.empty(size)
        yield _kept["array"][:size].reshape(shape)
    finally:
        lock.release()


#: freed result buffers kept for the next ``reduce="none"`` call, at most this many bytes
KEEP_RESULTS = 1024**3
#: (mmap, bytes) of results whose datasets are gone (append and pop are atomic)
_results_pool = collections.deque()


def _histories(shape):
    """An array of ``shape`` for the histories, on memory the next call may reuse.

    The kernel writes every element. When every array and view of a result is gone
    its memory goes back to a pool of :data:`KEEP_RESULTS` bytes instead of to the
    system, so a loop of ensembles does not fault fresh pages in at every call (page
    faults made a sixth of a W2 run on the virtual machine of the benchmarks, which
    returns freed memory to its host). :func:`release_buffers` empties the pool.
    """
    size = math.prod(shape)
    nbytes = size * 8
    if nbytes < 2**20 or nbytes > KEEP_RESULTS:
        return np.empty(shape)
    memory = None
    for _ in range(len(_results_pool)):
        try:
            mm, length = _results_pool.popleft()
        except IndexError:              # emptied by another thread meanwhile
            break
        if nbytes <= length <= 2 * nbytes:
            memory = mm
            break
        mm.close()                      # not a fit: give it back to the system
    if memory is None:
        memory = mmap.mmap(-1, nbytes)
        if hasattr(mmap, "MADV_HUGEPAGE"):
            memory.madvise(mmap.MADV_HUGEPAGE)
        length = nbytes
    owner = np.frombuffer(memory, dtype=np.float64, count=size)
    weakref.finalize(owner, _give_back, memory, length)
    return owner.reshape(shape)


def _give_back(memory, length):
    if sum(n for _, n in list(_results_pool)) + length <= KEEP_RESULTS:
        _results_pool.append((memory, length))
    else:
        memory.close()


def release_buffers():
    """Return the memory kept for the next ensembles to the system."""
    while _results_pool:
        try:
            _results_pool.popleft()[0].close()
        except IndexError:
            break


def _dataset(scenario, problem, arrays, out, status, t_stop, n_steps, reduce, tail,
             settle_dL):
    import xarray as xr

    from .simulation import _ATTRS

    n = status.size
    coords = {"run": ("run", np.arange(n))}
    data = {}
    if reduce == "metrics":
        metrics = finish(out[0], problem.time, status, t_stop / problem.omega)
        for var in MEASURES:
            _, unit, long_name = RUN_METRICS[var]
            data[var] = (("run",), metrics[var], {"units": unit, "long_name": long_name})
    else:
        if reduce == "none":
            dims = ("run", "time")
            coords["time"] = ("time", problem.time, {"units": "s"})
        else:
            dims = ("run", "stat")
            coords["stat"] = ("stat", list(SUMMARY))
        for v, (_, var) in enumerate(outputs(problem)):
            unit, long_name = _ATTRS[var]
            data[var] = (dims, out[v], {"units": unit, "long_name": long_name})
    for key, values in arrays.items():
        unit = "m" if key.startswith("dL") else "rad"
        unit = f"{unit}/s" if key.endswith("_rate") else unit
        data[f"initial_{key}"] = (("run",), values, {"units": unit,
                                                     "long_name": f"initial {key}"})
    messages = np.array([_engine.STATUS[int(s)] for s in status], dtype=object)
    data["status"] = (("run",), status, {"long_name": "0 finished, 1 collision, "
                                         "2 non-finite, 3 step underflow, 4 too many steps"})
    data["message"] = (("run",), messages.astype(str))
    data["t_stop"] = (("run",), t_stop / problem.omega, {"units": "s",
                                                        "long_name": "time the run ended"})
    data["n_steps"] = (("run",), n_steps, {"long_name": "accepted integrator steps"})
    attrs = {"scenario": scenario.to_toml(), "coulomb_tether_version": __version__,
             "configuration": scenario.configuration, "reduce": reduce,
             "tail_fraction": tail, "omega": problem.omega}
    if reduce == "metrics":
        attrs["settle_dL"] = float(settle_dL)
    return xr.Dataset(data, coords=coords, attrs=attrs)
