"""Scenarios: TOML in, validated immutable data out.

A scenario is the complete, resolved description of one study: craft, orbit, reference
length, controller gains, initial deviations, plasma and simulation settings. SI units
everywhere (kg, m, s, rad, C); controller gains are the dissertation's nondimensional
tilde gains (``C1~ = C1 / Omega^2``, ``C2~ = C2 / Omega``, ``K~``).

All parsing and validation happens here; the numerical core receives plain floats.
Every error is a :class:`~coulomb_tether.errors.ScenarioError` naming the dotted key,
the value and the reason.
"""

import copy
import math
import tomllib
from importlib import resources
from pathlib import Path

from . import constants
from .errors import ScenarioError
from .fields import MISSING as _MISSING
from .fields import Field, _f

# ---------------------------------------------------------------------------
# Field specifications
# ---------------------------------------------------------------------------


TOP = {
    "name": Field("str", doc="scenario name"),
    "title": Field("str", default="", doc="one-line description"),
    "configuration": Field(
        "str", check=("radial", "along-track", "orbit-normal", "freespace"),
        doc="relative equilibrium"),
}

COMMON_TABLES = {
    "craft": {
        "mass": Field("pair", check="positive", unit="kg", doc="masses m1, m2"),
        "radius": Field("pair", default=[0.5, 0.5], check="positive", unit="m",
                        doc="sphere radii r1, r2 (collision check)"),
    },
    "orbit": {
        "omega": _f(constants.OMEGA_GEO, "positive", "rad/s", "chief orbit rate"),
        "mu": _f(constants.MU_EARTH, "positive", "m^3/s^2", "gravitational parameter"),
    },
    "reference": {
        "kind": Field("str", default="constant", check=("constant",),
                      doc="reference length profile"),
        "L0": _f(check="positive", unit="m", doc="reference separation"),
    },
    "plasma": {
        "debye_length": _f(math.inf, "positive", "m",
                           "Debye length; inf switches shielding off"),
        "screening": Field("str", default="dissertation",
                           check=("dissertation", "yukawa"),
                           doc="'dissertation': exp(-L/ld) (Eq. 4.2); "
                               "'yukawa': exp(-L/ld) (1 + L/ld)"),
    },
    "srp": {
        "enabled": Field("bool", default=False,
                         doc="differential solar radiation pressure (Eq. 5.34)"),
        "areas": Field("pair", default=[1.0, 0.7853981633974483], check="nonnegative",
                       unit="m^2", doc="sunlit cross-sections of craft 1, 2 "
                                       "(Sec. 5.4.3: cylinder side 1 m^2, end pi/4 m^2)"),
        "cr": _f(constants.SRP_CR, "positive", "", "radiation pressure coefficient, "
                 "1 (absorbing) to 2 (mirror)"),
        "flux": _f(constants.SOLAR_FLUX, "positive", "W/m^2", "solar flux at 1 AU"),
        "light_speed": _f(constants.SRP_LIGHT_SPEED, "positive", "m/s", "speed of light"),
        "distance": _f(1.0, "positive", "AU", "Sun distance"),
        "sun_elevation": _f(constants.SUN_ELEVATION, None, "rad",
                            "Sun above the orbit plane, +orbit-normal side "
                            "(23 deg 27 min, Fig. 5.9)"),
        "sun_azimuth": _f(0.0, None, "rad", "Sun azimuth in the orbit plane from the "
                          "chief position at t = 0 (fixed in inertial space)"),
    },
    "simulation": {
        "duration": _f(check="positive", unit="s", doc="simulated time"),
        "samples": Field("int", default=2001, check="positive", doc="output samples"),
        "rtol": _f(5e-12, "positive", "", "integrator relative tolerance"),
        "atol": _f(5e-14, "positive", "", "integrator absolute tolerance (scaled state)"),
        "dynamics": Field("str", default="relative", check=("relative", "inertial"),
                          doc="nonlinear formulation: Encke relative form or "
                              "inertial two-body form (Eq. 4.48)"),
    },
}

FREESPACE_TABLES = {
    "craft": COMMON_TABLES["craft"],
    "freespace": {
        "d0": _f(check="positive", unit="m", doc="initial separation"),
        "d1": _f(check="positive", unit="m", doc="final separation"),
        "duration": _f(check="positive", unit="s", doc="manoeuvre time"),
        "debye_length": _f(math.inf, "positive", "m", "Debye length"),
        "screening": Field("str", default="dissertation", check=("dissertation", "yukawa"),
                           doc="'dissertation': exp(-d/ld) (Eq. 3.6); "
                               "'yukawa': exp(-d/ld) (1 + d/ld)"),
    },
}

REQUIRED_TABLES = {"craft", "reference", "control", "initial", "simulation"}


def _tables_for(configuration):
    """The table specifications of ``configuration`` (formation ones ask the model)."""
    if configuration == "freespace":
        return FREESPACE_TABLES, {"craft", "freespace"}
    from .configurations import get_configuration

    model = get_configuration(configuration)
    tables = {name: COMMON_TABLES[name] for name in ("craft", "orbit", "reference")}
    tables["control"] = model.control_fields()
    tables["initial"] = model.initial_fields()
    tables["plasma"] = COMMON_TABLES["plasma"]
    tables["srp"] = COMMON_TABLES["srp"]
    tables["simulation"] = COMMON_TABLES["simulation"]
    return tables, REQUIRED_TABLES


# ---------------------------------------------------------------------------
# Validation
# ---------------------------------------------------------------------------


def _check_number(key, value, kind):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ScenarioError(key, f"expected a number, got {type(value).__name__}", value)
    if kind == "int":
        if isinstance(value, float):
            if not value.is_integer():
                raise ScenarioError(key, "expected an integer", value)
            value = int(value)
        return int(value)
    value = float(value)
    if math.isnan(value):
        raise ScenarioError(key, "must be a finite number", value)
    return value


def _validate_field(key, spec, value):
    if spec.kind == "str":
        if not isinstance(value, str):
            raise ScenarioError(key, f"expected a string, got {type(value).__name__}", value)
        if isinstance(spec.check, tuple) and value not in spec.check:
            allowed = ", ".join(repr(c) for c in spec.check)
            raise ScenarioError(key, f"unknown value; expected one of {allowed}", value)
        return value
    if spec.kind == "bool":
        if not isinstance(value, bool):
            raise ScenarioError(key, "expected true or false", value)
        return value
    if spec.kind == "pair":
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            raise ScenarioError(key, "expected a list of two numbers [craft 1, craft 2]",
                                value)
        return [_validate_scalar(f"{key}[{i}]", spec, v) for i, v in enumerate(value)]
    return _validate_scalar(key, spec, value)


def _validate_scalar(key, spec, value):
    value = _check_number(key, value, "int" if spec.kind == "int" else "float")
    infinite_ok = spec.default is not _MISSING and spec.default == math.inf
    if math.isinf(value) and not (infinite_ok and value > 0):
        raise ScenarioError(key, "must be a finite number", value)
    unit = f" ({spec.unit})" if spec.unit else ""
    if spec.check == "positive" and not value > 0:
        raise ScenarioError(key, f"must be positive{unit}", value)
    if spec.check == "nonnegative" and not value >= 0:
        raise ScenarioError(key, f"must be non-negative{unit}", value)
    return value


def _validate_table(name, spec, table):
    if not isinstance(table, dict):
        raise ScenarioError(name, "expected a table", table)
    unknown = sorted(set(table) - set(spec))
    if unknown:
        valid = ", ".join(spec) if spec else "(none)"
        raise ScenarioError(f"{name}.{unknown[0]}" if name else unknown[0],
                            f"unknown key; valid keys are: {valid}")
    out = {}
    for key, field in spec.items():
        dotted = f"{name}.{key}" if name else key
        if key in table:
            out[key] = _validate_field(dotted, field, table[key])
        elif field.default is _MISSING:
            raise ScenarioError(dotted, "missing required key")
        elif field.default is not None:
            out[key] = copy.deepcopy(field.default)
    return out


def validate(data):
    """Validate a raw scenario mapping and fill in defaults.

    Parameters
    ----------
    data : dict
        The parsed TOML document.

    Returns
    -------
    dict
        A new, fully resolved mapping.

    Raises
    ------
    ScenarioError
        On the first invalid key, naming it.
    """
    if not isinstance(data, dict):
        raise ScenarioError("scenario", "expected a TOML table")
    top_keys = {k: v for k, v in data.items() if not isinstance(v, dict)}
    known_tables = set(COMMON_TABLES) | set(FREESPACE_TABLES) | {"control", "initial"}
    for key in top_keys:
        if key in known_tables:
            raise ScenarioError(key, f"expected a table ([{key}] in TOML)", top_keys[key])
    configuration = data.get("configuration", _MISSING)
    if configuration is _MISSING:
        raise ScenarioError("configuration", "missing required key")
    top = _validate_table("", TOP, top_keys)
    tables, required = _tables_for(top["configuration"])
    for key, value in data.items():
        if isinstance(value, dict) and key not in tables:
            raise ScenarioError(key, "unknown table; valid tables are: " + ", ".join(tables))
    out = dict(top)
    for name, spec in tables.items():
        if name not in data:
            if name in required:
                raise ScenarioError(name, "missing required table")
            data_table = {}
        else:
            data_table = data[name]
        out[name] = _validate_table(name, spec, data_table)
    if top["configuration"] != "freespace":
        from .configurations import get_configuration

        _check_srp(out["srp"])

        get_configuration(top["configuration"]).check_scenario(out)
        _check_physical(out)
    return out


def _check_physical(out):
    """Checks across tables: a separation the craft can have, a usable orbit, samples."""
    r1, r2 = out["craft"]["radius"]
    L = out["reference"]["L0"] + out["initial"]["dL"]
    if not L > r1 + r2:
        raise ScenarioError("initial.dL", f"gives an initial separation L0 + dL = {L:g} m "
                            f"not above r1 + r2 = {r1 + r2:g} m (the craft would touch)",
                            out["initial"]["dL"])
    radius = constants.chief_radius(out["orbit"]["omega"], out["orbit"]["mu"])
    if radius <= constants.R_EARTH:
        raise ScenarioError("orbit.omega", f"puts the chief orbit at {radius / 1e3:.0f} km, "
                            "inside the Earth (radius 6378 km)", out["orbit"]["omega"])
    samples = out["simulation"]["samples"]
    if not 2 <= samples <= 10_000_000:
        raise ScenarioError("simulation.samples", "must be between 2 and 10000000", samples)


def _check_srp(srp):
    """Physical ranges of the [srp] table that a per-field check cannot express."""
    if not 0.0 < srp["cr"] <= 2.0:
        raise ScenarioError("srp.cr", "must lie in (0, 2]: 1 absorbs, 2 mirrors", srp["cr"])
    if not abs(srp["sun_elevation"]) <= math.pi / 2:
        raise ScenarioError("srp.sun_elevation", "must lie in [-pi/2, pi/2] (rad)",
                            srp["sun_elevation"])


# ---------------------------------------------------------------------------
# TOML output
# ---------------------------------------------------------------------------


def _toml_value(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} to TOML")


def dumps(data, comments=None):
    """Serialise a resolved scenario mapping as TOML text.

    Parameters
    ----------
    data : dict
        A mapping of scalars and one level of tables.
    comments : dict, optional
        ``{"table.key": "comment"}`` appended to the matching lines.
    """
    comments = comments or {}
    lines = []
    for key, value in data.items():
        if not isinstance(value, dict):
            lines.append(_line(key, value, comments.get(key)))
    for name, table in data.items():
        if isinstance(table, dict):
            lines.append("")
            lines.append(f"[{name}]")
            for key, value in table.items():
                lines.append(_line(key, value, comments.get(f"{name}.{key}")))
    return "\n".join(lines) + "\n"


def _line(key, value, comment):
    text = f"{key} = {_toml_value(value)}"
    return f"{text:<34}# {comment}" if comment else text


# ---------------------------------------------------------------------------
# The Scenario object
# ---------------------------------------------------------------------------


def _freeze(value):
    if isinstance(value, dict):
        return tuple((k, _freeze(v)) for k, v in value.items())
    if isinstance(value, list):
        return tuple(value)
    return value


class _Table:
    """Read-only attribute view of one scenario table (``scenario.craft.mass``)."""

    __slots__ = ("_name", "_data")

    def __init__(self, name, data):
        object.__setattr__(self, "_name", name)
        object.__setattr__(self, "_data", data)

    def __getattr__(self, key):
        try:
            value = self._data[key]
        except KeyError:
            raise AttributeError(f"scenario table [{self._name}] has no key {key!r}") from None
        return tuple(value) if isinstance(value, list) else value

    def __setattr__(self, key, value):
        raise AttributeError("scenarios are immutable; use Scenario.replace()")

    def get(self, key, default=None):
        value = self._data.get(key, default)
        return tuple(value) if isinstance(value, list) else value

    def __contains__(self, key):
        return key in self._data

    def __repr__(self):
        return f"<[{self._name}] {self._data}>"


class Scenario:
    """An immutable, validated scenario.

    Tables are attributes (``scenario.craft.mass``, ``scenario.simulation.duration``);
    top-level keys too (``scenario.name``, ``scenario.configuration``). Use
    :meth:`replace` to get a changed, re-validated copy, and :meth:`to_toml` to write it.
    """

    __slots__ = ("_data", "_key")

    def __init__(self, data):
        resolved = validate(copy.deepcopy(data))
        object.__setattr__(self, "_data", resolved)
        object.__setattr__(self, "_key", _freeze(resolved))

    def __getattr__(self, key):
        data = object.__getattribute__(self, "_data")
        if key in data:
            value = data[key]
            return _Table(key, value) if isinstance(value, dict) else value
        raise AttributeError(f"scenario has no key or table {key!r}")

    def __setattr__(self, key, value):
        raise AttributeError("scenarios are immutable; use Scenario.replace()")

    def __reduce__(self):
        # pickling, copy and deepcopy go through validation again (sweeps, Dask)
        return (Scenario, (self._data,))

    def __eq__(self, other):
        return isinstance(other, Scenario) and self._key == other._key

    def __hash__(self):
        return hash(self._key)

    def __repr__(self):
        return f"Scenario({self._data['name']!r}, configuration={self._data['configuration']!r})"

    def to_dict(self):
        """A deep copy of the resolved mapping."""
        return copy.deepcopy(self._data)

    def to_toml(self):
        """The resolved scenario as TOML text (every default written out)."""
        return dumps(self._data, comments=_unit_comments(self._data))

    def replace(self, changes):
        """A validated copy with dotted keys changed.

        Parameters
        ----------
        changes : dict
            ``{"craft.mass": [100.0, 400.0], "initial.psi": 0.05}``. A key inside a
            table may be new (it is then validated like any other).
        """
        data = self.to_dict()
        for dotted, value in changes.items():
            parts = dotted.split(".")
            if len(parts) == 1:
                data[parts[0]] = value
            elif len(parts) == 2:
                table = data.setdefault(parts[0], {})
                if not isinstance(table, dict):
                    raise ScenarioError(dotted, f"{parts[0]!r} is not a table")
                table[parts[1]] = value
            else:
                raise ScenarioError(dotted, "expected 'key' or 'table.key'")
        return Scenario(data)


def _unit_comments(data):
    try:
        tables, _ = _tables_for(data["configuration"])
    except ScenarioError:
        return {}
    comments = {}
    for name, spec in tables.items():
        for key, field in spec.items():
            text = " ".join(t for t in (field.unit, field.doc and f"- {field.doc}") if t)
            if text:
                comments[f"{name}.{key}"] = text
    return comments


# ---------------------------------------------------------------------------
# Loading
# ---------------------------------------------------------------------------

_BUILTIN = resources.files("coulomb_tether") / "scenarios"


def builtin_names():
    """Names of the built-in scenarios, sorted."""
    return sorted(p.name[:-5] for p in _BUILTIN.iterdir() if p.name.endswith(".toml"))


def _parse(text, source):
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(str(source), f"not a valid TOML file ({exc})") from None
    except UnicodeDecodeError:
        raise ScenarioError(str(source), "not a text (TOML) file") from None


def builtin_text(name):
    """The TOML text of built-in scenario ``name``."""
    if name not in builtin_names():
        raise ScenarioError("scenario", "unknown built-in scenario; run 'ctether "
                            "scenarios' for the list", name)
    return (_BUILTIN / f"{name}.toml").read_text(encoding="utf-8")


def load_scenario(name_or_path):
    """Load a built-in scenario by name, or a scenario TOML file by path.

    Parameters
    ----------
    name_or_path : str or pathlib.Path
        A built-in name (see ``ctether scenarios``) or the path of a ``.toml`` file.

    Returns
    -------
    Scenario

    Raises
    ------
    ScenarioError
        Unknown name, unreadable or invalid file, or invalid contents.
    """
    if isinstance(name_or_path, Scenario):
        return name_or_path
    text_name = str(name_or_path)
    if text_name in builtin_names() and not Path(text_name).exists():
        return Scenario(_parse(builtin_text(text_name), text_name))
    path = Path(text_name)
    if not path.exists():
        if path.suffix == ".toml" or "/" in text_name:
            raise ScenarioError("scenario", "file not found", text_name)
        raise ScenarioError("scenario", "unknown built-in scenario and no such file; run "
                            "'ctether scenarios' for the list", text_name)
    if path.is_dir():
        raise ScenarioError("scenario", "is a folder, not a TOML file", text_name)
    try:
        raw = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError:
        raise ScenarioError(text_name, "not a text (TOML) file") from None
    return Scenario(_parse(raw, text_name))
