"""Shared checks of the sweep tests."""

import numpy as np


def same_dataset(a, b, coords=False):
    """Every data variable of ``b`` (but the bookkeeping ``block_done``) equals ``a``'s
    in dtype and bytes; with ``coords``, the coordinates too."""
    for var in b.data_vars:
        if var == "block_done":
            continue
        assert a[var].dtype == b[var].dtype, var
        assert a[var].values.tobytes() == b[var].values.tobytes(), var
    if coords:
        for name in b.coords:
            assert np.array_equal(a[name].values, b[name].values), name


def metrics_from_histories(time, dL, q1, saturated, angle, status, t_stop, omega,
                           settle_dL):
    """The run metrics (``coulomb_tether.metrics``) by their definitions, in NumPy from
    sampled time histories (N, T): the independent computation the kernel's reduction
    is held to. ``angle`` is the decoupled angle's history, or None."""
    time = np.asarray(time, dtype=float)
    dL, q1 = np.atleast_2d(dL), np.atleast_2d(q1)
    n = dL.shape[0]
    status = np.asarray(status).reshape(n)
    absdl = np.abs(dL)
    with np.errstate(invalid="ignore"):
        over = absdl > settle_dL                      # NaN compares False
    any_over = over.any(axis=1)
    last = time.size - 1 - np.argmax(over[:, ::-1], axis=1)
    settle = np.where(any_over, time[np.minimum(last + 1, time.size - 1)], 0.0)
    settle = np.where((any_over & (last == time.size - 1)) | (status != 0), np.inf, settle)
    final_orbit = time >= time[-1] - 2.0 * np.pi / omega
    if angle is None:
        oop = np.full(n, np.nan)
    else:
        oop = np.abs(np.atleast_2d(angle)[:, final_orbit]).max(axis=1)   # NaN if stopped
    sat = (np.nan_to_num(np.atleast_2d(saturated)[:, :-1]) * np.diff(time)).sum(axis=1)

    def nanmax(a):
        finite = ~np.isnan(a)
        return np.where(finite.any(axis=1),
                        np.max(np.where(finite, a, -np.inf), axis=1), np.nan)

    return {"settling_time": settle, "max_abs_dL": nanmax(absdl),
            "max_abs_q1": nanmax(np.abs(q1)), "saturated_time": sat,
            "final_dL": dL[:, -1].copy(), "final_out_of_plane": oop,
            "status": status.astype(np.int8),
            "t_stop": np.asarray(t_stop, dtype=float).reshape(n)}


def metrics_from_simulation(ds, settle_dL):
    """:func:`metrics_from_histories` of one ``simulate`` run (nonlinear model), floats."""
    from coulomb_tether.metrics import out_of_plane_angle

    angle = out_of_plane_angle(ds.attrs["configuration"])
    time = ds["time"].values
    m = metrics_from_histories(time, ds["dL"].values, ds["q1"].values,
                               ds["saturated"].values,
                               None if angle is None else ds[angle].values,
                               np.zeros(1, int), np.array([time[-1]]), ds.attrs["omega"],
                               settle_dL)
    return {k: v[0].item() for k, v in m.items()}
