"""Output writing: every output of a command checked first, then written as one unit.

A command that writes files describes them all in one :class:`OutputPlan` before it
does any work. The plan checks each path (not empty, not a folder, an allowed suffix,
a name the file system accepts, a parent folder that exists or can be created and
accepts new files, not under a regular file) and that no two outputs, and no output
and input, are the same file. The outputs are then written to temporary files beside
their destinations and renamed into place only when every one of them was written,
so a failed figure never leaves, or replaces, the dataset written before it.

Errors are :class:`OutputError` (a :class:`~coulomb_tether.errors.ScenarioError`):
one line naming the option and the final path, with a plain reason; never the
temporary file nor a bare ``[Errno N]``.
"""

import contextlib
import errno
import os
import stat
import tempfile
from pathlib import Path

from ._version import __version__
from .errors import ScenarioError

#: Suffixes of a NetCDF output.
NETCDF = (".nc",)
#: Suffixes of an HTML output.
HTML = (".html",)
#: Marker for "any figure format matplotlib can write" (resolved when checked).
FIGURE = "figure"

_TMP_PREFIX = ".ctether-"  # short and fixed, so a temporary name is never too long

# Plain words for the errors a path can meet (os.strerror without the number).
_REASONS = {
    errno.EACCES: "permission denied",
    errno.EPERM: "permission denied",
    errno.EROFS: "read-only file system",
    errno.ENOSPC: "no space left on the device",
    errno.EDQUOT: "disk quota exceeded",
    errno.ENAMETOOLONG: "name too long for the file system",
    errno.ENOTDIR: "a folder in the path is a regular file",
    errno.EISDIR: "is a folder",
    errno.ENOENT: "the folder does not accept new files",
    errno.EEXIST: "already exists",
    errno.ELOOP: "too many levels of symbolic links",
    errno.EXDEV: "the temporary file and the destination are on different devices",
}


class OutputError(ScenarioError):
    """An output path cannot be written; names the option and the final path."""


def plain_reason(exc):
    """A short lower-case reason for ``exc`` (an ``OSError``), without its number."""
    if isinstance(exc, OSError) and exc.errno in _REASONS:
        return _REASONS[exc.errno]
    if isinstance(exc, OSError) and exc.errno is not None:
        return os.strerror(exc.errno).lower()
    text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    return text


def figure_suffixes():
    """Suffixes of the figure formats matplotlib can write (``(".eps", ".jpeg", ...)``)."""
    from matplotlib.figure import Figure

    return tuple(sorted("." + s for s in Figure().canvas.get_supported_filetypes()))


def _limit(folder, name, default):
    try:
        return os.pathconf(folder, name)
    except (OSError, ValueError):
        return default


class OutputPlan:
    """The checked outputs of one command, written together by :meth:`transaction`.

    Parameters
    ----------
    outputs : dict
        ``{key: (path, suffixes)}``: ``key`` names the output in errors (a command-line
        option such as ``"--out"``); ``path`` is a str or path-like, or ``None`` for an
        output not requested; ``suffixes`` is a tuple of allowed suffixes
        (:data:`NETCDF`, :data:`HTML`), :data:`FIGURE`, or ``None`` for any.
    inputs : dict, optional
        ``{key: path}`` of the files the command reads; an output may not be one of
        them. Values that name no existing file (a built-in scenario name) are ignored.

    Raises
    ------
    OutputError
        The first output path that cannot be written, with the reason.
    """

    def __init__(self, outputs, inputs=None):
        self._paths = {}       # key -> Path as given
        self._real = {}        # key -> resolved Path
        for key, (path, suffixes) in outputs.items():
            if path is None:
                continue
            self._paths[key] = self._check(key, path, suffixes)
            self._real[key] = Path(os.path.realpath(self._paths[key]))
        self._check_distinct(inputs or {})

    def __contains__(self, key):
        return key in self._paths

    def path(self, key):
        """The final path of output ``key`` as given."""
        return self._paths[key]

    # ------------------------------------------------------------------ checks

    @staticmethod
    def _check(key, path, suffixes):
        def bad(reason):
            return OutputError(key, reason, str(path))

        if not isinstance(path, (str, os.PathLike)):
            raise OutputError(key, "expected a file path", path)
        text = os.fspath(path)
        if not isinstance(text, str):
            text = os.fsdecode(text)
        if not text.strip():
            raise bad("empty path: give a file name")
        if "\0" in text:
            raise bad("contains a NUL character")
        if text.endswith(("/", os.sep)):
            raise bad("ends with a path separator: give a file name, not a folder")
        p = Path(text)
        if suffixes == FIGURE:
            allowed = figure_suffixes()
            what = "a figure format (" + ", ".join(s.lstrip(".") for s in allowed) + ")"
        elif suffixes is not None:
            allowed = tuple(suffixes)
            what = " or ".join(allowed)
        if suffixes is not None and p.suffix.lower() not in allowed:
            got = f"suffix '{p.suffix}'" if p.suffix else "no suffix"
            raise bad(f"{got}: expected {what}")
        absolute = Path(os.path.abspath(text))
        path_max = _limit("/", "PC_PATH_MAX", 4096)
        if len(os.fsencode(str(absolute))) >= path_max:
            raise bad(f"path longer than the file system allows ({path_max} bytes)")
        # The nearest existing folder above the file: it must be a folder, accept new
        # files and allow the names of the missing folders and of the file.
        missing, above = [], absolute.parent
        while True:
            try:
                st = os.stat(above)
                break
            except FileNotFoundError:
                missing.append(above)
                above = above.parent
            except NotADirectoryError:
                missing.append(above)
                above = above.parent
            except OSError as exc:
                raise bad(f"folder '{above}': {plain_reason(exc)}") from None
        if not stat.S_ISDIR(st.st_mode):
            raise bad(f"'{above}' is a file, not a folder")
        name_max = _limit(above, "PC_NAME_MAX", 255)
        for part in [*(m.name for m in missing), absolute.name]:
            n = len(os.fsencode(part))
            if n > name_max:
                shown = part if len(part) <= 40 else part[:37] + "..."
                raise bad(f"name '{shown}' is {n} bytes, longer than the file system "
                          f"allows ({name_max})")
        if not missing:
            try:
                st = os.stat(absolute)
            except FileNotFoundError:
                st = None
            except OSError as exc:
                raise bad(plain_reason(exc)) from None
            if st is not None and stat.S_ISDIR(st.st_mode):
                raise bad("is a folder: give a file name")
            if st is not None and not stat.S_ISREG(st.st_mode):
                raise bad("exists and is not a regular file")
        try:
            fd, probe = tempfile.mkstemp(prefix=_TMP_PREFIX, suffix=".probe", dir=above)
            os.close(fd)
            os.unlink(probe)
        except OSError as exc:
            doing = f"cannot create the folder '{missing[-1]}'" if missing else \
                f"cannot create a file in '{above}'"
            raise bad(f"{doing}: {plain_reason(exc)}") from None
        return p

    def _check_distinct(self, inputs):
        keys = list(self._paths)
        for i, a in enumerate(keys):
            for b in keys[:i]:
                if self._same(self._paths[a], self._real[a], self._paths[b], self._real[b]):
                    raise OutputError(a, f"same file as {b}", str(self._paths[a]))
        for ikey, ipath in inputs.items():
            if ipath is None:
                continue
            ipath = Path(os.fspath(ipath))
            if not ipath.is_file():
                continue  # a built-in scenario name, not a file
            ireal = Path(os.path.realpath(ipath))
            for key in keys:
                if self._same(self._paths[key], self._real[key], ipath, ireal):
                    raise OutputError(key, f"is the input {ikey} file; writing would "
                                      "destroy it", str(self._paths[key]))

    @staticmethod
    def _same(pa, ra, pb, rb):
        if ra == rb:
            return True
        try:
            return os.path.samefile(pa, pb)
        except OSError:  # one of them does not exist yet
            return False

    # ------------------------------------------------------------------ writing

    @contextlib.contextmanager
    def transaction(self):
        """Write every output to a temporary file; rename all of them at the end.

        Yields a :class:`_Transaction`. If the block raises, every temporary file and
        every folder the transaction created is removed, and no destination changes.
        """
        tx = _Transaction(self)
        try:
            yield tx
            tx._commit()
        finally:
            tx._clean()


class _Transaction:
    """Temporary files of an :class:`OutputPlan` being written."""

    def __init__(self, plan):
        self._plan = plan
        self._tmp = {}           # key -> temporary Path
        self._created = []       # folders created, deepest last

    def tmp_path(self, key):
        """A temporary path beside output ``key``'s destination, to write to."""
        if key in self._tmp:
            return self._tmp[key]
        final = self._plan.path(key)
        folder = final.parent
        try:
            missing = []
            d = Path(os.path.abspath(folder))
            while not d.exists():
                missing.append(d)
                d = d.parent
            for d in reversed(missing):
                d.mkdir()
                self._created.append(d)
            fd, tmp = tempfile.mkstemp(prefix=_TMP_PREFIX, suffix=".tmp", dir=folder)
            os.close(fd)
        except OSError as exc:
            raise OutputError(key, f"cannot write: {plain_reason(exc)}", str(final)) from None
        self._tmp[key] = Path(tmp)
        return self._tmp[key]

    @contextlib.contextmanager
    def _writing(self, key):
        tmp = self.tmp_path(key)
        try:
            yield tmp
        except OSError as exc:
            raise OutputError(key, f"cannot write: {plain_reason(exc)}",
                              str(self._plan.path(key))) from None

    def write_dataset(self, key, ds, scenario_toml=None):
        """Write ``ds`` as NetCDF to output ``key``, stamping :func:`provenance`.

        ``ds`` is an ``xarray.Dataset`` or a
        :class:`coulomb_tether.simulation.Results` (the same file either way).
        """
        attrs = {**ds.attrs, **provenance(scenario_toml or ds.attrs.get("scenario"))}
        with self._writing(key) as tmp:
            if not _write_plain_netcdf(ds, attrs, tmp):
                ds = ds.to_xarray() if hasattr(ds, "to_xarray") else ds.copy()
                ds.attrs = attrs
                ds.to_netcdf(tmp)

    def write_figure(self, key, fig, **kwargs):
        """Save the matplotlib figure ``fig`` to output ``key`` (format from its suffix)."""
        fmt = self._plan.path(key).suffix.lstrip(".").lower()
        kwargs.setdefault("dpi", 150)
        kwargs.setdefault("bbox_inches", "tight")
        with self._writing(key) as tmp:
            fig.savefig(tmp, format=fmt, **kwargs)

    def write_text(self, key, text):
        """Write ``text`` (UTF-8) to output ``key``."""
        with self._writing(key) as tmp:
            tmp.write_text(text, encoding="utf-8")

    def _commit(self):
        umask = os.umask(0)
        os.umask(umask)
        for key, tmp in self._tmp.items():
            final = self._plan.path(key)
            try:
                os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; outputs are ordinary
                os.replace(tmp, final)
            except OSError as exc:
                raise OutputError(key, f"cannot write: {plain_reason(exc)}",
                                  str(final)) from None
        self._tmp.clear()
        self._created.clear()

    def _clean(self):
        for tmp in self._tmp.values():
            with contextlib.suppress(OSError):
                tmp.unlink()
        for d in reversed(self._created):
            with contextlib.suppress(OSError):
                d.rmdir()


# attributes that xarray's CF encoding reads or writes: such a variable goes to xarray
_CF_ATTRS = {"_FillValue", "missing_value", "scale_factor", "add_offset", "coordinates",
             "calendar", "dtype", "_Unsigned", "_Encoding"}


def _plain_attr(value):
    import numpy as np

    return isinstance(value, (str, float, int, np.floating, np.integer)) and \
        not isinstance(value, (bool, np.bool_))


def _write_plain_netcdf(ds, attrs, path):
    """Write ``ds`` with netCDF4 as ``Dataset.to_netcdf`` writes it; False if not plain.

    ``to_netcdf`` imports dask and distributed when they are installed (0.3-0.5 s of
    a cached ``ctether simulate``) to ask for a scheduler this package never uses, and
    ``ctether simulate`` writes a :class:`coulomb_tether.simulation.Results` (the
    same interface: ``variables``, ``dims``, ``coords``, each variable's ``dims``,
    ``attrs``, ``dtype``, ``values``, ``encoding``) without importing xarray. The
    package's datasets are plain: float, integer and text variables on their
    dimensions, every coordinate an index, no encodings, number or text attributes,
    none of the attributes that CF decoding acts on.
    Those are written here exactly as xarray's netCDF4 backend writes them (same
    dimensions, variables and attributes in the same order; floats with a NaN
    ``_FillValue``, text as variable-length strings; tests/test_netcdf_writer.py
    compares the two files). Anything else returns False before touching ``path``,
    and goes to ``to_netcdf``.
    """
    variables = dict(ds.variables)
    if set(ds.coords) != set(ds.dims) or any(v.encoding for v in variables.values()):
        return False
    if not all(_plain_attr(a) for a in attrs.values()):
        return False
    kinds = {}
    for name, var in variables.items():
        kind = var.dtype.kind
        if kind == "f" or (kind in "iu" and var.dtype.itemsize in (1, 2, 4, 8)):
            kinds[name] = var.dtype
        elif kind == "U":
            kinds[name] = str
        else:                                   # bool, object, dates, complex: xarray
            return False
        if set(var.attrs) & _CF_ATTRS or not all(_plain_attr(a) for a in var.attrs.values()):
            return False
    import netCDF4
    import numpy as np

    dims = {}
    for var in variables.values():
        for dim, size in zip(var.dims, var.shape):
            dims.setdefault(dim, size)
    with netCDF4.Dataset(path, mode="w", format="NETCDF4") as nc:
        for dim, size in dims.items():
            nc.createDimension(dim, size)
        for name, var in variables.items():
            dtype = kinds[name]
            fill = np.nan if dtype is not str and dtype.kind == "f" else None
            out = nc.createVariable(name, dtype, var.dims, fill_value=fill)
            out.setncatts(dict(var.attrs))
            values = var.values
            out[...] = values.astype(object) if dtype is str else values
        nc.setncatts(attrs)
    return True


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
    ds : xarray.Dataset or coulomb_tether.simulation.Results
        The data; its attributes are kept, provenance is added.
    path : str or pathlib.Path
        Destination ``.nc`` file.
    scenario_toml : str, optional
        Scenario text to record (defaults to ``ds.attrs["scenario"]`` if present).
    """
    plan = OutputPlan({"path": (path, NETCDF)})
    with plan.transaction() as tx:
        tx.write_dataset("path", ds, scenario_toml)


def write_figure(fig, path, **kwargs):
    """Save a matplotlib figure atomically; the format follows the suffix of ``path``.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    path : str or pathlib.Path
        Destination; its suffix names a format matplotlib can write.
    **kwargs
        Passed to ``savefig`` (defaults ``dpi=150``, ``bbox_inches="tight"``).
    """
    plan = OutputPlan({"path": (path, FIGURE)})
    with plan.transaction() as tx:
        tx.write_figure("path", fig, **kwargs)


def write_text(path, text):
    """Write ``text`` to ``path`` atomically (UTF-8).

    Parameters
    ----------
    path : str or pathlib.Path
        Destination file.
    text : str
        Contents.
    """
    plan = OutputPlan({"path": (path, None)})
    with plan.transaction() as tx:
        tx.write_text("path", text)
