"""Atomic output writing with provenance.

Every file is written to a temporary file in the destination folder and renamed into
place, so an interrupted or failed write never leaves a half-written output.
"""

import contextlib
import os
import tempfile
from pathlib import Path

from ._version import __version__


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path``; rename it onto ``path`` on success.

    Parameters
    ----------
    path : str or pathlib.Path
        Final destination. Its folder is created if missing.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    tmp = Path(tmp)
    umask = os.umask(0)
    os.umask(umask)
    try:
        yield tmp
        if tmp.exists():
            os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; outputs are ordinary files
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_text(path, text):
    """Write ``text`` to ``path`` atomically (UTF-8)."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def provenance(scenario_toml=None, **extra):
    """Global attributes recording what produced an output.

    Parameters
    ----------
    scenario_toml : str, optional
        The full resolved scenario as TOML text.
    **extra
        Further attributes (strings or numbers).
    """
    attrs = {"coulomb_tether_version": __version__, "software": "coulomb-tether"}
    if scenario_toml is not None:
        attrs["scenario"] = scenario_toml
    attrs.update(extra)
    return attrs


def write_dataset(ds, path, scenario_toml=None):
    """Write an ``xarray.Dataset`` to NetCDF atomically, stamping provenance.

    Parameters
    ----------
    ds : xarray.Dataset
        The data; its attributes are kept, provenance is added.
    path : str or pathlib.Path
        Destination ``.nc`` file.
    scenario_toml : str, optional
        Scenario text to record (defaults to ``ds.attrs["scenario"]`` if present).
    """
    ds = ds.copy()
    ds.attrs.update(provenance(scenario_toml or ds.attrs.get("scenario")))
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp)


def write_figure(fig, path, **kwargs):
    """Save a matplotlib figure atomically; the format follows the suffix of ``path``."""
    path = Path(path)
    fmt = path.suffix.lstrip(".") or "png"
    kwargs.setdefault("dpi", 150)
    kwargs.setdefault("bbox_inches", "tight")
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt, **kwargs)
