"""Running a sweep: blocks onto lane ensembles, on local processes or a Dask cluster.

Execution
---------
Each block (:mod:`coulomb_tether.sweep.points`) is one task, :func:`run_task`: a
lane ensemble per template in it (:func:`coulomb_tether.ensemble.ensemble_metrics`,
one numba thread), reduced to the per-point metrics in the kernel as each run
finishes: no time history is held, and a worker imports no xarray. The calling process is the only
writer of the store: it collects results as tasks finish and writes each block, so
workers need no access to the output folder (a remote Dask cluster need not share a
file system) and no two writers ever touch one chunk.

Workers:

- ``workers=1``: in this process, no pool;
- ``workers=N`` (default: the usable cores): ``N`` local worker processes
  (:class:`concurrent.futures.ProcessPoolExecutor`). Chosen over an embedded
  ``distributed.LocalCluster`` because it starts no scheduler and opens no network
  port, which matters for the short sweeps of a laptop; the task function is the
  same, so a sweep gives the same bits wherever it runs. The workers start before the
  spec is planned, so that they import while this process draws the points, and are
  forked from a fork server that has loaded the package once (:mod:`._worker`;
  ``spawn`` where there is no fork server): a worker then starts in a fraction of
  the time of the imports;
- ``client=`` a :class:`distributed.Client` (CLI: ``--scheduler ADDRESS``): the tasks
  go to that cluster; a task whose worker dies is run again by Dask elsewhere.
"""

import concurrent.futures
import contextlib
import math
import multiprocessing
import numbers
import os

import numpy as np

from ..errors import ScenarioError
from .metrics import METRICS, hurwitz_verdict


def run_task(task, threads=1):
    """Run one block; ``{metric: array of the block's shape}``.

    Parameters
    ----------
    task : Task
    threads : int
        numba threads of each ensemble (1: the workers are the parallelism).
    """
    from ..ensemble import ensemble_metrics

    size = math.prod(task.shape)
    out = {name: np.empty(size, dtype=dtype) for name, (dtype, _, _) in METRICS.items()}
    for scenario, positions, initial in task.groups:
        if not initial:                 # nothing varies in [initial]: the template's own
            dL = scenario.initial.dL
            initial = {"initial.dL": np.full(positions.size, dL)}
        metrics = ensemble_metrics(scenario, initial, settle_dL=task.settle_dL,
                                   threads=threads)
        for name, values in metrics.items():
            out[name][positions] = values
        out["hurwitz"][positions] = hurwitz_verdict(scenario)
    return {name: values.reshape(task.shape) for name, values in out.items()}


def _exit_with_parent(lifeline):
    """Worker initializer: end this process when the sweep's process is gone.

    A killed sweep (kill -9) cannot stop its pool; without this its workers would live
    on, orphaned, holding their cores. ``lifeline`` is the read end of a pipe whose
    write end only the sweep's process holds: the read returns (end of file) when the
    kernel closes that end, however the process ended. (Neither the parent pid, which
    a fork server's workers do not have, nor the fork server, which lives as long as
    its workers, would do.)
    """
    import threading

    def watch():
        try:
            lifeline.recv()
        except (EOFError, OSError):
            pass
        os._exit(1)

    threading.Thread(target=watch, daemon=True, name="ctether-parent-watch").start()


def _local_cores():
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:              # not on Linux
        return os.cpu_count() or 1


def _check_options(workers, client, progress):
    if client is not None and workers is not None:
        raise ScenarioError("workers", "not used with a Dask client (the cluster has its "
                            "own workers)", workers)
    if workers is not None:
        if isinstance(workers, bool) or not isinstance(workers, numbers.Integral) \
                or not 1 <= workers <= 4096:
            raise ScenarioError("workers", "expected a whole number of worker processes "
                                "between 1 and 4096", workers)
    if client is not None and not hasattr(client, "submit"):
        raise ScenarioError("client", "expected a distributed.Client", client)
    if progress is not None and not callable(progress):
        raise ScenarioError("progress", "expected a callable or None", progress)


def _context():
    """The fork server with the workers' modules preloaded, else ``spawn`` (never a
    plain fork: this process may hold numba's threads)."""
    if "forkserver" in multiprocessing.get_all_start_methods():
        context = multiprocessing.get_context("forkserver")
        context.set_forkserver_preload(["coulomb_tether.sweep._worker"])
        return context
    return multiprocessing.get_context("spawn")


def _started():
    return os.getpid()


@contextlib.contextmanager
def _pool(workers):
    """``workers`` local processes, started now (None for one: this process)."""
    if workers is None or workers == 1:
        yield None
        return
    context = _context()
    lifeline, keep = context.Pipe(duplex=False)
    pool = concurrent.futures.ProcessPoolExecutor(max_workers=workers, mp_context=context,
                                                  initializer=_exit_with_parent,
                                                  initargs=(lifeline,))
    try:
        for _ in range(workers):     # the pool starts a process per waiting task
            pool.submit(_started)
        yield pool
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
        lifeline.close()
        keep.close()


def _results(tasks, pool, client):
    """``(task, result)`` pairs as tasks finish."""
    if not tasks:
        return
    if client is not None:
        from distributed import as_completed

        futures = {client.submit(run_task, t, pure=False): t for t in tasks}
        for future, result in as_completed(futures, with_results=True):
            yield futures[future], result
        return
    if pool is None:
        for t in tasks:
            yield t, run_task(t)
        return
    futures = {pool.submit(run_task, t): t for t in tasks}
    try:
        for future in concurrent.futures.as_completed(futures):
            yield futures[future], future.result()
    finally:
        for future in futures:
            future.cancel()


def sweep(spec, *, out=None, workers=None, client=None, progress=None):
    """Run a sweep: grid axes over scenario fields x Monte Carlo draws.

    See :mod:`coulomb_tether.sweep.spec` for the spec, :mod:`~.metrics` for what is
    recorded per point and :mod:`~.store` for the resumable store.

    Parameters
    ----------
    spec : str, os.PathLike or dict
        A spec TOML file, its text, or the parsed mapping.
    out : str or os.PathLike, optional
        Folder of the store ``out/sweep.zarr``: results stream into it as blocks
        finish, and a rerun resumes it (finished blocks are not recomputed). None:
        nothing is written.
    workers : int, optional
        Local worker processes (default: the usable cores; 1: this process).
    client : distributed.Client, optional
        Run on this Dask cluster instead.
    progress : callable, optional
        ``progress(done, total)`` in points, after each block (the library prints
        nothing).

    Returns
    -------
    xarray.Dataset
        One dimension per grid axis (dotted key, its values the coordinate) and
        ``draw``; the metrics, ``message``, the random values of each draw.

    Raises
    ------
    ScenarioError
        Any mistake in the spec, a point a scenario check refuses, or an ``out``
        folder that holds another spec's sweep; raised before any work and with
        nothing written.
    """
    _check_options(workers, client, progress)
    if workers is None and client is None:
        workers = _local_cores()
    with _pool(None if client is not None else workers) as pool:
        return _sweep(spec, out, pool, client, progress)


def _sweep(spec, out, pool, client, progress):
    from .points import Plan
    from .spec import parse
    from .store import Store

    spec, template = parse(spec)
    plan = Plan(spec, template)
    store = None
    if out is not None:
        if not isinstance(out, (str, os.PathLike)) or not os.fspath(out):
            raise ScenarioError("out", "expected a folder path", out)
        store = Store.open_or_create(out, plan)
        done = store.done()
    else:
        done = set()
        arrays = {name: np.full(spec.shape, np.nan if dtype == "f8" else -1, dtype=dtype)
                  for name, (dtype, _, _) in METRICS.items()}
    total = math.prod(spec.shape)

    inner = math.prod(len(spec.axes[i].values) for i in plan.inner)

    def points(block):
        return (block.draws[1] - block.draws[0]) * inner

    finished = sum(points(plan.blocks[b]) for b in done)
    if progress is not None:
        progress(finished, total)
    tasks = [plan.task(b) for b in plan.blocks if b.index not in done]
    for task, result in _results(tasks, pool, client):
        if store is not None:
            store.write(task.block, result)
        else:
            region = tuple(plan.region(task.block).values())
            for name, values in result.items():
                arrays[name][region] = values
        finished += points(task.block)
        if progress is not None:
            progress(finished, total)
    if store is not None:
        store.finish()
        return store.load()
    return _in_memory(plan, arrays)


def _in_memory(plan, arrays):
    from .store import _skeleton, with_messages

    skeleton = _skeleton(plan)
    dims = tuple(a.key for a in plan.spec.axes) + ("draw",)
    ds = skeleton.drop_vars("block_done").assign(
        {name: (dims, arrays[name], skeleton[name].attrs) for name in METRICS})
    ds.attrs["complete"] = True
    return with_messages(ds.compute())
