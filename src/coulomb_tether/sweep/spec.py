"""The sweep specification: parsed, checked and made canonical before any work.

A spec is a TOML document (a path, the TOML text, or the parsed dict)::

    scenario = "radial-regulation"      # built-in name, or a file (relative to the spec)
    remove = ["control.C1", "control.C2"]   # optional: keys taken off the template
    batch = 512                         # optional: points per task (a unit of work)
    [set]                               # optional: fixed changes of the template
    "simulation.duration" = 172800.0
    [grid]                              # one dimension per axis, in this order
    "control.n" = {start = 10.0, stop = 16.0, num = 13}
    "control.alpha" = [1.0, 2.0, 3.0]
    [draws]                             # Monte Carlo: the ``draw`` dimension
    count = 64
    seed = 7
    "initial.dL" = {uniform = [-1.0, 1.0]}   # m
    "initial.psi" = {normal = [0.0, 0.05]}   # rad: [mean, standard deviation]
    [metrics]
    settle_dL = 0.01                    # m: the settling threshold on |dL|

Every value is in the SI unit of its scenario field. Each mistake is a
:class:`~coulomb_tether.errors.ScenarioError` naming the spec key (``grid.control.C9``,
``draws.initial.dL.uniform``); range checks of the values themselves are the
scenario's own (see :mod:`coulomb_tether.sweep.points`).
"""

import hashlib
import json
import math
import numbers
import os
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from ..errors import ScenarioError, check_count

#: distributions of a draw: name -> (parameter names, check of the parameters)
DISTRIBUTIONS = {
    "uniform": ("[low, high]", lambda a, b: a < b, "needs low < high"),
    "normal": ("[mean, standard deviation]", lambda a, b: b > 0, "needs a positive "
               "standard deviation"),
}

#: default settling threshold on |dL|, m
SETTLE_DL = 0.01
#: default points per task
BATCH = 512
#: most points in one sweep (every point's initial state is checked up front)
MAX_POINTS = 10_000_000

_TOP = ("scenario", "remove", "batch", "set", "grid", "draws", "metrics")
_METRICS = ("settle_dL",)


@dataclass(frozen=True)
class Axis:
    """One grid axis: a scenario field and its values (the field's SI unit)."""

    key: str
    values: tuple


@dataclass(frozen=True)
class Draw:
    """One randomised field: ``distribution`` with parameters ``params`` (SI)."""

    key: str
    distribution: str
    params: tuple


@dataclass(frozen=True)
class Spec:
    """A parsed sweep specification (see the module docstring).

    Attributes
    ----------
    scenario : str
        The template as given (a built-in name or a path).
    template_text : str
        The template's TOML text (so that the hash follows an edited file).
    remove : tuple of str
    changes : dict
        ``[set]``: dotted key -> value.
    axes : tuple of Axis
    draws : tuple of Draw
        Sorted by key, so that the order in the file does not change the numbers.
    count : int
        Draws per grid point (1 without ``[draws]``).
    seed : int or None
    settle_dL : float, m
    batch : int
    """

    scenario: str
    template_text: str
    remove: tuple
    changes: dict
    axes: tuple
    draws: tuple
    count: int
    seed: int | None
    settle_dL: float
    batch: int

    def canonical(self):
        """The spec as plain JSON-able data, every default written out."""
        return {"scenario": self.scenario, "template": self.template_text,
                "remove": list(self.remove),
                "set": {k: self.changes[k] for k in sorted(self.changes)},
                "grid": [[a.key, list(a.values)] for a in self.axes],
                "draws": {"count": self.count, "seed": self.seed,
                          "fields": [[d.key, d.distribution, list(d.params)]
                                     for d in self.draws]},
                "metrics": {"settle_dL": self.settle_dL}, "batch": self.batch}

    def digest(self):
        """SHA-256 of the canonical JSON: two specs that mean the same hash the same."""
        text = json.dumps(self.canonical(), sort_keys=True, allow_nan=True)
        return hashlib.sha256(text.encode()).hexdigest()

    @property
    def shape(self):
        """Sizes of the dimensions: one per grid axis, then ``draw``."""
        return tuple(len(a.values) for a in self.axes) + (self.count,)


def _number(key, value):
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ScenarioError(key, f"expected a number, got {type(value).__name__}", value)
    value = float(value)
    if not math.isfinite(value):
        raise ScenarioError(key, "must be a finite number", value)
    return value


def _table(key, value):
    if not isinstance(value, Mapping):
        raise ScenarioError(key, f"expected a table ([{key}] in TOML)", value)
    return value


def _axis(key, value):
    where = f"grid.{key}"
    if isinstance(value, Mapping):
        unknown = [k for k in value if k not in ("start", "stop", "num")]
        if unknown:
            raise ScenarioError(f"{where}.{unknown[0]}", "unknown key; an axis is "
                                "{start, stop, num} or a list of values")
        for k in ("start", "stop", "num"):
            if k not in value:
                raise ScenarioError(f"{where}.{k}", "missing required key")
        start, stop = _number(f"{where}.start", value["start"]), \
            _number(f"{where}.stop", value["stop"])
        num = check_count(f"{where}.num", value["num"], 1, MAX_POINTS)
        if num == 1:
            values = (start,)
        else:
            if start == stop:
                raise ScenarioError(f"{where}.stop", "equals start: num > 1 points "
                                    "would repeat one value", stop)
            step = (stop - start) / (num - 1)
            # written like numpy.linspace, end point exact, so the values are reproducible
            values = tuple(start + i * step for i in range(num - 1)) + (stop,)
    elif isinstance(value, (list, tuple)):
        if not value:
            raise ScenarioError(where, "empty axis: give at least one value")
        values = tuple(_number(f"{where}[{i}]", v) for i, v in enumerate(value))
    else:
        raise ScenarioError(where, "expected {start, stop, num} or a list of values",
                            value)
    if len(set(values)) != len(values):
        raise ScenarioError(where, "repeats a value (each point of an axis is one "
                            "coordinate)", list(value) if not isinstance(value, Mapping)
                            else value)
    return Axis(key, values)


def _draw(key, value):
    where = f"draws.{key}"
    if not isinstance(value, Mapping) or len(value) != 1:
        raise ScenarioError(where, "expected one distribution, e.g. {uniform = [lo, hi]} "
                            "or {normal = [mean, sd]}", value)
    (name, params), = value.items()
    if name not in DISTRIBUTIONS:
        raise ScenarioError(f"{where}.{name}", "unknown distribution; expected one of "
                            + ", ".join(DISTRIBUTIONS))
    what, ok, why = DISTRIBUTIONS[name]
    if not isinstance(params, (list, tuple)) or len(params) != 2:
        raise ScenarioError(f"{where}.{name}", f"expected two numbers {what}", params)
    a, b = (_number(f"{where}.{name}[{i}]", p) for i, p in enumerate(params))
    if not ok(a, b):
        raise ScenarioError(f"{where}.{name}", why, list(params))
    return Draw(key, name, (a, b))


def _keys(where, value):
    if not isinstance(value, (list, tuple)) or not all(isinstance(k, str) for k in value):
        raise ScenarioError(where, "expected a list of dotted keys", value)
    return tuple(value)


def read(spec):
    """The spec as a dict and the folder its relative paths start from.

    Parameters
    ----------
    spec : str, os.PathLike or dict
        A path of a ``.toml`` file, TOML text (a string holding a newline, or an ``=``
        and naming no file) or the parsed mapping.
    """
    if isinstance(spec, Mapping):
        return dict(spec), Path.cwd()
    if not isinstance(spec, (str, os.PathLike)):
        raise ScenarioError("spec", "expected a TOML file path, TOML text or a dict, got "
                            f"{type(spec).__name__}", spec)
    text = os.fspath(spec)
    is_text = isinstance(spec, str) and ("\n" in text or "=" in text)
    if is_text and not ("\n" not in text and Path(text).is_file()):
        source, base, name = text, Path.cwd(), "spec"
    else:
        path = Path(text)
        if not path.is_file():
            raise ScenarioError("spec", "file not found" if not path.exists()
                                else "is not a regular file", text)
        try:
            source = path.read_text(encoding="utf-8-sig")
        except (OSError, UnicodeDecodeError) as exc:
            raise ScenarioError("spec", f"cannot read the file ({exc})", text) from None
        base, name = path.resolve().parent, text
    try:
        return tomllib.loads(source), base
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(name, f"not a valid TOML file ({exc})") from None


def parse(spec):
    """Parse and check a sweep spec (structure only; values: see ``points.plan``).

    Parameters
    ----------
    spec : str, os.PathLike or dict
        See :func:`read`.

    Returns
    -------
    (Spec, Scenario)
        The spec and the template as loaded: ``remove`` and ``[set]`` are applied with
        each point's values (a template may lack what the grid gives, e.g. the gains).

    Raises
    ------
    ScenarioError
        The first mistake, naming its key.
    """
    from ..scenario import fields_of, load_scenario, scenario_text

    data, base = read(spec)
    for key in data:
        if key not in _TOP:
            raise ScenarioError(str(key), "unknown key of a sweep spec; valid keys are: "
                                + ", ".join(_TOP))
    if "scenario" not in data:
        raise ScenarioError("scenario", "missing required key (a built-in name or a "
                            "scenario file)")
    name = data["scenario"]
    if not isinstance(name, str):
        raise ScenarioError("scenario", "expected a built-in name or a file path", name)
    path = base / name
    where = str(path) if not Path(name).is_absolute() and path.exists() else name
    text, _ = scenario_text(where)
    template = load_scenario(where)
    if template.configuration == "freespace":
        raise ScenarioError("scenario", "freespace scenarios have no formation dynamics "
                            "to sweep", name)
    remove = _keys("remove", data.get("remove", []))
    changes = dict(_table("set", data.get("set", {})))
    for key in list(changes) + list(remove):
        if not isinstance(key, str) or "." not in key:
            raise ScenarioError(f"set.{key}" if key in changes else "remove",
                                "expected a dotted key such as 'simulation.duration'", key)
    configuration = template.configuration
    fields = fields_of(configuration)

    def scalar_field(where, key):
        if not isinstance(key, str) or "." not in key:
            raise ScenarioError(where, "expected a dotted scenario key such as "
                                "'control.C1'")
        if key not in fields:
            raise ScenarioError(where, f"unknown key: not a field of "
                                f"{configuration} scenarios (see 'ctether show "
                                "--resolved')")
        field = fields[key]
        if field.kind not in ("float", "int"):
            kind = "a pair [craft 1, craft 2]" if field.kind == "pair" else \
                f"not numeric ({field.kind})"
            raise ScenarioError(where, f"cannot be swept: the field is {kind}; sweep a "
                                "single number")
        if key in changes:
            raise ScenarioError(where, "is also fixed in [set]; give it in one place")
        return field

    axes = []
    for key, value in _table("grid", data.get("grid", {})).items():
        field = scalar_field(f"grid.{key}", key)
        axis = _axis(key, value)
        if field.kind == "int" and not all(float(v).is_integer() for v in axis.values):
            raise ScenarioError(f"grid.{key}", "the field takes whole numbers",
                                list(axis.values))
        if field.kind == "int":
            axis = Axis(key, tuple(int(v) for v in axis.values))
        axes.append(axis)
    draws_table = dict(_table("draws", data.get("draws", {})))
    count = check_count("draws.count", draws_table.pop("count", 1), 1, MAX_POINTS)
    seed = draws_table.pop("seed", None)
    if seed is not None:
        seed = check_count("draws.seed", seed, 0)
    draws = []
    for key, value in draws_table.items():
        field = scalar_field(f"draws.{key}", key)
        if field.kind == "int":
            raise ScenarioError(f"draws.{key}", "is a whole-number field; random draws "
                                "are for real-valued fields")
        if key in (a.key for a in axes):
            raise ScenarioError(f"draws.{key}", "is also a grid axis; give it in one place")
        draws.append(_draw(key, value))
    if draws and seed is None:
        raise ScenarioError("draws.seed", "missing required key: random draws need a "
                            "seed (a whole number) to be reproducible")
    if count > 1 and not draws:
        raise ScenarioError("draws.count", "more than one draw with no randomised field "
                            "would repeat the same run", count)
    metrics = _table("metrics", data.get("metrics", {}))
    for key in metrics:
        if key not in _METRICS:
            raise ScenarioError(f"metrics.{key}", "unknown key; valid keys are: "
                                + ", ".join(_METRICS))
    settle = _number("metrics.settle_dL", metrics.get("settle_dL", SETTLE_DL))
    if not settle > 0:
        raise ScenarioError("metrics.settle_dL", "must be positive (m)", settle)
    batch = check_count("batch", data.get("batch", BATCH), 1, 1_000_000)
    points = math.prod(len(a.values) for a in axes) * count
    if points > MAX_POINTS:
        raise ScenarioError("grid", f"{points} points is more than {MAX_POINTS}")
    spec = Spec(name, text, remove, {k: changes[k] for k in changes}, tuple(axes),
                tuple(sorted(draws, key=lambda d: d.key)), count, seed, settle, batch)
    return spec, template
