"""The sweep's Zarr store (``DIR/sweep.zarr``, written through xarray), resumable.

Layout: one dimension per grid axis (named by its dotted key, its values the
coordinate) and ``draw``; every metric of :mod:`coulomb_tether.sweep.metrics` over all
of them, chunked so that each block of :mod:`coulomb_tether.sweep.points` fills chunks
of its own; each randomised field's values over ``draw`` (dotted key as the name); and
``block_done`` (dimension ``block``, one chunk per element), 1 once a block's data
are in the store.

Loss-free resumption: the store is created complete with its metadata (in a
temporary folder renamed into place, so a half-made store never exists); a block's
data are written first, and its ``block_done`` element only afterwards, each chunk
file by an atomic rename (Zarr's local store). A process killed at any moment leaves
every block either recorded as done with all its data, or not recorded; rerunning
recomputes exactly the blocks not recorded, and since every block is deterministic
the final store holds the same bits as an uninterrupted run. The spec's canonical
SHA-256 (:meth:`Spec.digest`) is stored: a second sweep with another spec into the
same folder is refused, never mixed.
"""

import json
import os
import shutil
import warnings
from pathlib import Path

import numpy as np

from .._version import __version__
from ..errors import ScenarioError
from .metrics import METRICS

STORE = "sweep.zarr"

#: attribute names of the store
DIGEST, COMPLETE = "spec_sha256", "complete"


class Store:
    """An open sweep store.

    Parameters
    ----------
    path : pathlib.Path
        ``DIR/sweep.zarr``.
    plan : Plan
    """

    def __init__(self, path, plan):
        self.path, self.plan = Path(path), plan
        self._open, self._arrays = None, {}

    @classmethod
    def open_or_create(cls, folder, plan):
        """Open ``folder/sweep.zarr`` for ``plan``'s spec, creating it when absent.

        Raises
        ------
        ScenarioError
            ``out``: the folder is a file, or holds a sweep of another spec.
        """
        import zarr

        folder = Path(folder)
        if folder.exists() and not folder.is_dir():
            raise ScenarioError("out", "is a file, not a folder", str(folder))
        path = folder / STORE
        digest = plan.spec.digest()
        if path.exists():
            try:
                attrs = dict(zarr.open_group(str(path), mode="r").attrs)
            except Exception:
                raise ScenarioError("out", f"holds a {STORE} that is not a sweep store; "
                                    "choose another folder", str(folder)) from None
            if attrs.get(DIGEST) != digest:
                raise ScenarioError("out", f"holds a sweep of another spec ({STORE} spec "
                                    f"hash {str(attrs.get(DIGEST))[:12]}, this spec "
                                    f"{digest[:12]}); choose another folder or remove it",
                                    str(folder))
            return cls(path, plan)
        folder.mkdir(parents=True, exist_ok=True)
        partial = folder / f".{STORE}.partial"
        shutil.rmtree(partial, ignore_errors=True)   # left by a run killed while creating
        _skeleton(plan).to_zarr(str(partial), mode="w-", compute=False,
                                encoding=_encoding(plan), consolidated=False)
        os.replace(partial, path)
        return cls(path, plan)

    def done(self):
        """Indices of the blocks recorded as done."""
        import zarr

        return set(np.flatnonzero(zarr.open_array(str(self.path / "block_done"),
                                                  mode="r")[:]).tolist())

    def write(self, block, values):
        """Write one block's metrics (``{name: array of the block's shape}``), then mark
        it done.

        Straight into the zarr arrays that :meth:`open_or_create` laid out, one chunk
        per block (the chunks follow the blocks), through one group handle kept open:
        a fifth of the time of xarray's region writes, which open and check the whole
        store for every block.
        """
        where = tuple(self.plan.region(block).values())
        for name, (dtype, _, _) in METRICS.items():
            self._array(name)[where] = values[name].astype(dtype)
        # only now: a block is done when its data are in the store
        self._array("block_done")[block.index] = 1

    def _group(self):
        if self._open is None:
            import zarr

            self._open = zarr.open_group(str(self.path), mode="r+")
        return self._open

    def _array(self, name):
        if name not in self._arrays:
            self._arrays[name] = self._group()[name]
        return self._arrays[name]

    def finish(self):
        self._group().attrs[COMPLETE] = True

    def _dims(self):
        return tuple(a.key for a in self.plan.spec.axes) + ("draw",)

    def load(self):
        """The dataset, loaded, with ``message`` decoded from ``status``."""
        return open_sweep(self.path)


def _field_units(plan):
    from ..scenario import fields_of

    fields = fields_of(plan.template.configuration)
    return {key: fields[key].unit for key in
            [a.key for a in plan.spec.axes] + list(plan.draws)}


def _skeleton(plan):
    import dask.array as da
    import xarray as xr

    spec = plan.spec
    units = _field_units(plan)
    dims = tuple(a.key for a in spec.axes) + ("draw",)
    coords = {a.key: (a.key, np.asarray(a.values), {"units": units[a.key] or "1"})
              for a in spec.axes}
    coords["draw"] = ("draw", np.arange(spec.count))
    data = {}
    for name, (dtype, unit, long_name) in METRICS.items():
        fill = np.nan if dtype == "f8" else -1
        data[name] = (dims, da.full(spec.shape, fill, dtype=dtype, chunks=plan.chunks),
                      {"units": unit, "long_name": long_name})
    for key, values in plan.draws.items():
        data[key] = (("draw",), values, {"units": units[key] or "1",
                                         "long_name": f"random {key} of each draw"})
    data["block_done"] = (("block",), da.zeros(len(plan.blocks), dtype="i1", chunks=1),
                          {"long_name": "1 once the block's data are written"})
    attrs = {DIGEST: spec.digest(), COMPLETE: False,
             "spec": json.dumps(spec.canonical(), sort_keys=True),
             "template": plan.template.to_toml(),
             "configuration": plan.template.configuration,
             "settle_dL": spec.settle_dL, "settle_dL_units": "m",
             "coulomb_tether_version": __version__}
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _encoding(plan):
    enc = {}
    for name, (dtype, _, _) in METRICS.items():
        enc[name] = {"chunks": plan.chunks,
                     "fill_value": np.nan if dtype == "f8" else -1}
    enc["block_done"] = {"chunks": (1,), "fill_value": 0}
    for key in plan.draws:
        enc[key] = {"chunks": (plan.spec.count,)}
    return enc


def with_messages(ds):
    """``ds`` with a ``message`` variable spelling out ``status`` (-1: not run yet)."""
    from ..dynamics.engine import STATUS

    words = {**STATUS, -1: "not run"}
    status = ds["status"].values
    message = np.vectorize(lambda s: words[int(s)], otypes=[object])(status) \
        if status.size else np.empty(status.shape, dtype=object)
    return ds.assign(message=(ds["status"].dims, message.astype(str)))


def open_sweep(path):
    """Open a sweep store (``DIR`` or ``DIR/sweep.zarr``) as a loaded xarray.Dataset.

    ``status`` -1 marks points of blocks not yet run (an interrupted sweep); ``message``
    spells out each status.
    """
    import xarray as xr

    path = Path(path)
    if path.name != STORE and (path / STORE).exists():
        path = path / STORE
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", module="zarr")
        with xr.open_zarr(str(path), consolidated=False) as ds:
            ds = ds.load()
    return with_messages(ds)
