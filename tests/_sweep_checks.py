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
