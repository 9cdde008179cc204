"""The package's own NetCDF writer writes the file ``xarray.Dataset.to_netcdf`` writes.

:func:`coulomb_tether.io._write_plain_netcdf` skips ``to_netcdf`` (which imports dask
and distributed when installed) for plain datasets. Both files are compared at the
netCDF level: dimensions, variables, attributes (their order, types and values), the
storage, and the raw values bit for bit; and both open as the same xarray dataset.
"""

import netCDF4
import numpy as np
import pytest
import xarray as xr

from coulomb_tether import io as ctio
from coulomb_tether.simulation import simulate


def _describe(path):
    """Everything a reader can see in a netCDF file, raw (no masking or scaling)."""
    with netCDF4.Dataset(path) as nc:
        nc.set_auto_maskandscale(False)
        out = {"format": nc.data_model,
               "dims": [(d.name, d.size, d.isunlimited()) for d in nc.dimensions.values()],
               "attrs": [(k, type(nc.getncattr(k)).__name__, repr(nc.getncattr(k)))
                         for k in nc.ncattrs()],
               "vars": []}
        for name, v in nc.variables.items():
            values = v[...]
            out["vars"].append({
                "name": name, "dtype": str(v.dtype), "dims": v.dimensions,
                "attrs": [(k, type(v.getncattr(k)).__name__, repr(v.getncattr(k)))
                          for k in v.ncattrs()],
                "storage": (v.chunking(), v.filters(), v.endian()),
                "values": (values.tobytes() if isinstance(values, np.ndarray)
                           and values.dtype != object else repr(values.tolist()))})
    return out


def _both(ds, attrs, tmp_path):
    ours, theirs = tmp_path / "ours.nc", tmp_path / "xarray.nc"
    assert ctio._write_plain_netcdf(ds, attrs, ours)
    ref = ds.copy()
    ref.attrs = attrs
    ref.to_netcdf(theirs)
    return ours, theirs, ref


def _synthetic():
    n, runs = 7, 3
    return xr.Dataset(
        {"x": (("run", "time"), np.arange(runs * n, dtype=float).reshape(runs, n),
               {"units": "m", "long_name": "a length"}),
         "gap": (("time",), np.array([0.0, np.nan, 1.5, -np.inf, 2.0, 3.0, 4.0]),
                 {"units": "s"}),
         "small": (("run",), np.array([1.0, 2.0, 3.0], dtype=np.float32)),
         "status": (("run",), np.array([0, 1, 4], dtype=np.int64), {"meaning": "code"}),
         "steps": (("run",), np.array([3, 2, 1], dtype=np.int32)),
         "message": (("run",), np.array(["finished", "collision at t = 3 s", ""]))},
        coords={"time": ("time", np.linspace(0.0, 6.0, n), {"units": "s"}),
                "run": ("run", np.arange(runs)),
                "stat": ("stat", np.array(["final", "max_abs_tail"]))},
        attrs={"title": "synthetic", "omega": 7.2915e-5, "count": 3,
               "n32": np.int32(5), "f": np.float64(0.5)})


def test_synthetic_dataset_is_written_as_xarray_writes_it(tmp_path):
    ds = _synthetic()
    attrs = {**ds.attrs, **ctio.provenance("a = 1\n")}
    ours, theirs, ref = _both(ds, attrs, tmp_path)
    assert _describe(ours) == _describe(theirs)
    assert xr.open_dataset(ours).load().identical(xr.open_dataset(theirs).load())
    assert xr.open_dataset(ours).load().identical(ref)


@pytest.mark.parametrize("model", ["both", "nonlinear"])
def test_simulation_dataset_is_written_as_xarray_writes_it(tmp_path, model):
    ds = simulate(_short(), model=model)
    attrs = {**ds.attrs, **ctio.provenance(ds.attrs["scenario"])}
    ours, theirs, _ = _both(ds, attrs, tmp_path)
    assert _describe(ours) == _describe(theirs)
    # simulate builds its variables on xarray's fast path: the dataset is the one
    # xarray's general constructor makes from the same arrays (indexes included)
    general = xr.Dataset(
        {k: (v.dims, v.values, v.attrs) for k, v in ds.data_vars.items()},
        coords={k: (c.dims, c.values.tolist() if c.dtype.kind == "U" else c.values, c.attrs)
                for k, c in ds.coords.items()}, attrs=ds.attrs)
    assert general.identical(ds)
    for k in ds.indexes:
        assert general.xindexes[k].equals(ds.xindexes[k])
        assert general.xindexes[k].coord_dtype == ds.xindexes[k].coord_dtype
        assert type(general.variables[k]) is type(ds.variables[k])
        assert repr(general.variables[k]._data) == repr(ds.variables[k]._data)


@pytest.mark.parametrize("model", ["both", "linear"])
def test_the_command_line_writes_the_file_of_the_dataset(tmp_path, model):
    # `ctether simulate --out` writes simulate_arrays' Results without xarray: the
    # file is the one xarray's own writer makes from simulate's dataset
    from coulomb_tether.simulation import simulate_arrays

    results = simulate_arrays(_short(), model=model)
    ds = results.to_xarray()
    attrs = {**ds.attrs, **ctio.provenance(ds.attrs["scenario"])}
    ours, theirs = tmp_path / "results.nc", tmp_path / "xarray.nc"
    assert ctio._write_plain_netcdf(results, attrs, ours)
    ref = ds.copy()
    ref.attrs = attrs
    ref.to_netcdf(theirs)
    assert _describe(ours) == _describe(theirs)
    assert ds.identical(simulate(_short(), model=model))


def _short():
    from coulomb_tether.scenario import load_scenario

    # thrusters (F1, F3) and both models; a short run
    return load_scenario("along-track-srp").replace(
        {"simulation.duration": 20000.0, "simulation.samples": 41})


@pytest.mark.parametrize("change", ["bool", "coordinate", "encoding", "attr", "cf"])
def test_anything_else_is_left_to_xarray(tmp_path, change):
    ds = _synthetic()
    attrs = dict(ds.attrs)
    if change == "bool":
        ds["flag"] = ("run", np.array([True, False, True]))
    elif change == "coordinate":                 # a coordinate that is not an index
        ds = ds.assign_coords(label=("run", np.array(["a", "b", "c"])))
    elif change == "encoding":
        ds["x"].encoding["zlib"] = True
    elif change == "cf":                          # CF decoding would mask these values
        ds["x"].attrs["missing_value"] = -1.0
    else:
        attrs["ok"] = True
    path = tmp_path / "never.nc"
    assert not ctio._write_plain_netcdf(ds, attrs, path)
    assert not path.exists()
    # the public writer still writes it, through xarray (which refuses a bool attribute
    # itself, and reads missing_value back into the encoding)
    if change in ("bool", "coordinate", "encoding"):
        ctio.write_dataset(ds, tmp_path / "x.nc")
        assert xr.open_dataset(tmp_path / "x.nc").load().identical(
            ds.assign_attrs(ctio.provenance()))
