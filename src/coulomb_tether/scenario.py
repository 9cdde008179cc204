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
import functools
import math
import numbers
import os
import re
import stat
import sys
import tomllib
from collections.abc import Mapping
from importlib import resources
from pathlib import Path

import numpy as np

from . import constants
from .errors import ScenarioError
from .fields import MISSING as _MISSING
from .fields import Field, _f

# ---------------------------------------------------------------------------
# Field specifications
# ---------------------------------------------------------------------------


#: astronomical unit, m (upper range of the chief orbit radius)
_AU = 1.495978707e11

#: longest simulation, in orbits of the chief (duration * omega / 2 pi)
MAX_ORBITS = 1e4
#: largest L0 / lambda_d: beyond it the screening factor exp(-L0/lambda_d) < 2e-22
#: and the charges that would compensate it are absurd
MAX_SCREENING = 50.0
#: largest L0 as a fraction of the chief orbit radius
MAX_L0_FRACTION = 0.01


#: craft: from a 1 g chip-sat to a 1000 t station
_MASS = dict(lo=1e-3, hi=1e6, why="craft mass, 1 g to 1000 t")
#: controller gains (tilde, nondimensional): beyond 1e4 the closed loop is 100 times
#: faster than the orbit and no longer the dissertation's slow formation control
_GAIN = dict(lo=-1e4, hi=1e4, why="nondimensional gain")

TOP = {
    "name": Field("str", doc="scenario name"),
    "title": Field("str", default="", doc="one-line description"),
    "configuration": Field(
        "str", check=("radial", "along-track", "orbit-normal", "freespace"),
        doc="relative equilibrium"),
}

COMMON_TABLES = {
    "craft": {
        "mass": Field("pair", unit="kg", doc="masses m1, m2", **_MASS),
        "radius": Field("pair", default=[0.5, 0.5], unit="m", lo=1e-3, hi=100.0,
                        doc="sphere radii r1, r2 (collision check)",
                        why="sphere radius, 1 mm to 100 m"),
    },
    "orbit": {
        "omega": _f(constants.OMEGA_GEO, 1e-10, 1e-2, "rad/s", "chief orbit rate (the "
                    "chief radius (mu/omega^2)^(1/3) between the Earth's surface and "
                    "10 AU)", why="circular orbit rate"),
        "mu": _f(constants.MU_EARTH, 1e5, 1e21, "m^3/s^2", "gravitational parameter",
                 why="a small asteroid to the Sun (1.3e20)"),
    },
    "reference": {
        "kind": Field("str", default="constant", check=("constant", "ramp", "smooth"),
                      doc="reference length profile: constant L0; ramp: constant rate "
                          "L0 -> L1; smooth: tanh rate transitions (Eq. 8.1-8.6)"),
        "L0": _f(lo=1e-2, hi=1e6, unit="m", doc="(initial) reference separation (above "
                 f"r1 + r2, at most {MAX_L0_FRACTION:.0%} of the chief orbit radius)",
                 why="reference separation"),
        "L1": _f(None, lo=1e-2, hi=1e6, unit="m", doc="final reference separation "
                 "(ramp, smooth)", why="reference separation"),
        "start": _f(0.0, lo=0.0, hi=1e9, unit="s", doc="start of the manoeuvre",
                    why="manoeuvre start"),
        "duration": _f(None, lo=0.0, hi=1e9, unit="s", bounds="(]",
                       doc="length of the manoeuvre (ramp, smooth)",
                       why="manoeuvre length"),
        "sigma": Field("pair", None, None, "s", "widths [start, end] of the tanh rate "
                       "transitions (smooth; Eq. 8.1, sigma_min of Eq. 8.10)", 0.0, 1e8,
                       "(]", "transition width"),
        "feedforward": Field("bool", default=False,
                             doc="reference charge carries the L''_ref term (Eq. 8.11)"),
    },
    "plasma": {
        "debye_length": _f(math.inf, 1e-3, math.inf, "m",
                           "Debye length; inf switches shielding off (L0 / "
                           f"debye_length at most {MAX_SCREENING:g})",
                           why="Debye length, inf for vacuum"),
        "screening": Field("str", default="dissertation",
                           check=("dissertation", "yukawa"),
                           doc="'dissertation': exp(-L/ld) (Eq. 4.2); "
                               "'yukawa': exp(-L/ld) (1 + L/ld)"),
        "compensate": Field("bool", default=True,
                            doc="the controller divides its charge by the screening "
                                "factor at L_ref (false: the uncompensated loop)"),
    },
    "srp": {
        "enabled": Field("bool", default=False,
                         doc="differential solar radiation pressure (Eq. 5.34)"),
        "areas": Field("pair", default=[1.0, 0.7853981633974483], lo=0.0, hi=1e4,
                       unit="m^2", doc="sunlit cross-sections of craft 1, 2 "
                                       "(Sec. 5.4.3: cylinder side 1 m^2, end pi/4 m^2)",
                       why="sunlit cross-section"),
        "cr": _f(constants.SRP_CR, 1.0, 2.0, "", "radiation pressure coefficient, "
                 "1 (absorbing) to 2 (mirror)", why="1 absorbs, 2 mirrors"),
        "flux": _f(constants.SOLAR_FLUX, 0.0, 1e5, "W/m^2", "solar flux at 1 AU",
                   why="solar flux at 1 AU, about 1361"),
        "light_speed": _f(constants.SRP_LIGHT_SPEED, 2.99e8, 3.0e8, "m/s",
                          "speed of light", why="the speed of light, as rounded"),
        "distance": _f(1.0, 0.05, 100.0, "AU", "Sun distance", why="Sun distance"),
        "sun_elevation": _f(constants.SUN_ELEVATION, -math.pi / 2, math.pi / 2, "rad",
                            "Sun above the orbit plane, +orbit-normal side "
                            "(23 deg 27 min, Fig. 5.9)", why="an elevation"),
        "sun_azimuth": _f(0.0, -2 * math.pi, 2 * math.pi, "rad", "Sun azimuth in the "
                          "orbit plane from the chief position at t = 0 (fixed in "
                          "inertial space)", why="an azimuth"),
    },
    "simulation": {
        "duration": _f(lo=1e-3, hi=3.2e9, unit="s", doc="simulated time (at most "
                       f"{MAX_ORBITS:g} orbits)", why="simulated time, up to 100 years"),
        "samples": Field("int", default=2001, lo=2, hi=10_000_000, doc="output samples",
                         why="output samples"),
        "rtol": _f(5e-12, 1e-15, 1e-3, "", "integrator relative tolerance",
                   why="relative tolerance in double precision (it sets the Taylor "
                       "series' order, or Verner 9(8)'s error control)"),
        "atol": _f(5e-14, 1e-18, 1e-3, "", "integrator absolute tolerance (scaled state)",
                   why="absolute tolerance of the state in units of L0"),
        "dynamics": Field("str", default="relative", check=("relative", "inertial"),
                          doc="nonlinear formulation: Encke relative form or "
                              "inertial two-body form (Eq. 4.48)"),
    },
}

FREESPACE_TABLES = {
    "craft": COMMON_TABLES["craft"],
    "freespace": {
        "d0": _f(lo=1e-3, hi=1e5, unit="m", doc="initial separation",
                 why="separation"),
        "d1": _f(lo=1e-3, hi=1e5, unit="m", doc="final separation", why="separation"),
        "duration": _f(lo=1e-3, hi=1e9, unit="s", doc="manoeuvre time",
                       why="manoeuvre time"),
        "debye_length": _f(math.inf, 1e-3, math.inf, "m", "Debye length",
                           why="Debye length, inf for vacuum"),
        "screening": Field("str", default="dissertation", check=("dissertation", "yukawa"),
                           doc="'dissertation': exp(-d/ld) (Eq. 3.6); "
                               "'yukawa': exp(-d/ld) (1 + d/ld)"),
    },
}

#: [control] keys every formation configuration has
CONTROL_COMMON = {
    "q_max": _f(None, lo=0.0, hi=1.0, unit="C", bounds="(]",
                doc="charge limit of each craft: the commanded charges are clipped to "
                    "|q| <= q_max (absent: no limit)", why="charge limit"),
}

REQUIRED_TABLES = {"craft", "reference", "control", "initial", "simulation"}


@functools.lru_cache(maxsize=None)
def _tables_for(configuration):
    """The table specifications of ``configuration`` (formation ones ask the model)."""
    if configuration == "freespace":
        return FREESPACE_TABLES, {"craft", "freespace"}
    from .configurations import get_configuration

    model = get_configuration(configuration)
    tables = {name: COMMON_TABLES[name] for name in ("craft", "orbit", "reference")}
    tables["control"] = {**model.control_fields(), **CONTROL_COMMON}
    tables["initial"] = model.initial_fields()
    tables["plasma"] = COMMON_TABLES["plasma"]
    tables["srp"] = COMMON_TABLES["srp"]
    tables["simulation"] = COMMON_TABLES["simulation"]
    return tables, REQUIRED_TABLES


def fields_of(configuration):
    """Every field of a configuration's scenarios, by dotted key.

    Parameters
    ----------
    configuration : str
        ``"radial"``, ``"along-track"``, ``"orbit-normal"`` or ``"freespace"``.

    Returns
    -------
    dict
        ``{"craft.mass": Field, ...}`` (top-level keys undotted).
    """
    tables, _ = _tables_for(configuration)
    out = dict(TOP)
    for name, spec in tables.items():
        out.update({f"{name}.{key}": field for key, field in spec.items()})
    return out


# ---------------------------------------------------------------------------
# Validation
# ---------------------------------------------------------------------------


def _plain(value):
    """A NumPy scalar or 0-d array as the Python object it holds; others unchanged."""
    if getattr(value, "ndim", None) == 0 and hasattr(value, "item"):
        return value.item()
    return value


def _check_number(key, value, kind):
    value = _plain(value)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ScenarioError(key, f"expected a number, got {type(value).__name__}", value)
    if kind == "int":
        if isinstance(value, numbers.Integral):
            return int(value)
        value = float(value)
        if not value.is_integer():
            raise ScenarioError(key, "expected an integer", value)
        return int(value)
    try:
        return float(value)
    except OverflowError:
        raise ScenarioError(key, "is too large for a floating-point number",
                            value) from None


def _validate_field(key, spec, value):
    if spec.kind == "str":
        value = _plain(value)
        if not isinstance(value, str):
            raise ScenarioError(key, f"expected a string, got {type(value).__name__}", value)
        try:
            value.encode("utf-8")
        except UnicodeEncodeError:          # lone surrogates: no file could hold them
            raise ScenarioError(key, "is not valid Unicode text", value) from None
        if isinstance(spec.check, tuple) and value not in spec.check:
            allowed = ", ".join(repr(c) for c in spec.check)
            raise ScenarioError(key, f"unknown value; expected one of {allowed}", value)
        return str(value)
    if spec.kind == "bool":
        value = _plain(value)
        if not isinstance(value, bool):
            raise ScenarioError(key, "expected true or false", value)
        return value
    if spec.kind == "pair":
        if getattr(value, "ndim", 1) == 1 and hasattr(value, "tolist"):
            value = value.tolist()          # a NumPy array of two numbers
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            raise ScenarioError(key, "expected a list of two numbers [craft 1, craft 2]",
                                value)
        return [_validate_scalar(f"{key}[{i}]", spec, v) for i, v in enumerate(value)]
    return _validate_scalar(key, spec, value)


def _validate_scalar(key, spec, value):
    value = _check_number(key, value, "int" if spec.kind == "int" else "float")
    if spec.contains(value):
        return value
    why = f" ({spec.why})" if spec.why else ""
    if isinstance(value, float) and not math.isfinite(value):
        raise ScenarioError(key, f"must be a finite number in {spec.range_text()}{why}",
                            value)
    raise ScenarioError(key, f"must lie in {spec.range_text()}{why}", value)


def _validate_table(name, spec, table):
    if not isinstance(table, dict):
        raise ScenarioError(name, "expected a table", table)
    unknown = [k for k in table if k not in spec]
    if unknown:
        valid = ", ".join(spec) if spec else "(none)"
        bad = unknown[0] if isinstance(unknown[0], str) else repr(unknown[0])
        raise ScenarioError(f"{name}.{bad}" if name else bad,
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
        The parsed TOML document. It is not changed, and the result shares no
        mutable object with it.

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
        raise ScenarioError("scenario", "expected a TOML table", data)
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
            raise ScenarioError(key if isinstance(key, str) else repr(key),
                                "unknown table; valid tables are: " + ", ".join(tables))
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

        get_configuration(top["configuration"]).check_scenario(out)
        _check_physical(out)
    return out


def _check_physical(out):
    """Checks across tables that no single range expresses."""
    omega, mu = out["orbit"]["omega"], out["orbit"]["mu"]
    radius = constants.chief_radius(omega, mu)
    if not constants.R_EARTH < radius <= 10 * _AU:
        raise ScenarioError("orbit.omega", f"with orbit.mu = {mu:g} m^3/s^2 puts the "
                            f"chief orbit at a radius of {radius / 1e3:.4g} km; it must "
                            "lie between the Earth's surface (6378 km) and 10 AU", omega)
    r1, r2 = out["craft"]["radius"]
    l0 = out["reference"]["L0"]
    if not l0 > r1 + r2:
        raise ScenarioError("reference.L0", "must exceed the sum of the craft.radius "
                            f"values r1 + r2 = {r1 + r2:g} m (the craft would touch)", l0)
    if l0 > MAX_L0_FRACTION * radius:
        raise ScenarioError("reference.L0", f"must not exceed {MAX_L0_FRACTION:.0%} of "
                            f"the chief orbit radius ({radius:.4g} m, from orbit.omega "
                            "and orbit.mu): the formation models are local", l0)
    debye = out["plasma"]["debye_length"]
    if l0 / debye > MAX_SCREENING:
        raise ScenarioError("plasma.debye_length", f"gives reference.L0 / debye_length = "
                            f"{l0 / debye:.4g}, above {MAX_SCREENING:g}: the screening "
                            "factor exp(-L0/ld) vanishes", debye)
    _check_profile(out, radius)
    duration = out["simulation"]["duration"]
    orbits = duration * omega / (2 * math.pi)
    if orbits > MAX_ORBITS:
        raise ScenarioError("simulation.duration", f"covers {orbits:.4g} orbits at "
                            f"orbit.omega = {omega:g} rad/s; at most {MAX_ORBITS:g}",
                            duration)
    _check_initial(out)


#: keys each reference profile needs (and the only ones beyond kind, L0, start,
#: feedforward that it accepts)
_PROFILE_KEYS = {"constant": (), "ramp": ("L1", "duration"),
                 "smooth": ("L1", "duration", "sigma")}


def _check_profile(out, radius):
    """The [reference] profile: its keys, a manoeuvre that fits, lengths the craft allow."""
    ref = out["reference"]
    kind = ref["kind"]
    needed = _PROFILE_KEYS[kind]
    for key in ("L1", "duration", "sigma"):
        if key in needed and ref.get(key) is None:
            raise ScenarioError(f"reference.{key}", f"missing required key (reference.kind "
                                f"= {kind!r} needs " + ", ".join(needed) + ")")
        if key not in needed and ref.get(key) is not None:
            raise ScenarioError(f"reference.{key}", f"not used by reference.kind = "
                                f"{kind!r}; remove it", ref[key])
    if kind == "constant":
        return
    r1, r2 = out["craft"]["radius"]
    l1 = ref["L1"]
    if not l1 > r1 + r2:
        raise ScenarioError("reference.L1", "must exceed the sum of the craft.radius "
                            f"values r1 + r2 = {r1 + r2:g} m (the craft would touch)", l1)
    if l1 > MAX_L0_FRACTION * radius:
        raise ScenarioError("reference.L1", f"must not exceed {MAX_L0_FRACTION:.0%} of "
                            f"the chief orbit radius ({radius:.4g} m)", l1)
    if kind == "smooth":
        s0, s1 = ref["sigma"]
        if not ref["duration"] >= 2 * 16 * (s0 + s1):
            raise ScenarioError("reference.duration", "must be at least 32 (sigma[0] + "
                                f"sigma[1]) = {32 * (s0 + s1):g} s so that both tanh "
                                "transitions (16 sigma each side) fit", ref["duration"])
    if out["control"].get("reference_charge", "linearized") == "exact":
        raise ScenarioError("control.reference_charge", "'exact' is the equilibrium of "
                            "a constant reference; a changing reference uses the "
                            "linearized charge", "exact")


def _check_initial(out):
    """Checks of the [initial] table against the others (also run per ensemble run)."""
    r1, r2 = out["craft"]["radius"]
    l0, dL = out["reference"]["L0"], out["initial"]["dL"]
    if not l0 + dL > r1 + r2:
        raise ScenarioError("initial.dL", "gives an initial separation reference.L0 + "
                            f"initial.dL = {l0 + dL:g} m, not above the sum of the "
                            f"craft.radius values r1 + r2 = {r1 + r2:g} m (the craft would "
                            "touch)", dL)
    if dL > l0:
        raise ScenarioError("initial.dL", f"must not exceed reference.L0 = {l0:g} m (a "
                            "deviation from the reference)", dL)


def initial_checker(scenario):
    """A function that validates one run's [initial] values as a single run would.

    Ensembles vary the [initial] table of a template; each run goes through the
    field ranges and the cross-table checks of a single scenario, with the same
    messages.

    Parameters
    ----------
    scenario : Scenario
        The template.

    Returns
    -------
    callable
        ``check(values)``: ``values`` maps [initial] keys to numbers (unset keys keep
        the template's); returns the resolved [initial] table or raises
        :class:`~coulomb_tether.errors.ScenarioError`. Its attribute
        ``check.all_pass(arrays)`` screens many runs at once (``arrays`` maps [initial]
        keys to float arrays): True only when ``check`` would accept every run, so a
        caller runs ``check`` run by run, for its message, only when it is False.
    """
    data = scenario.to_dict()
    spec = _tables_for(data["configuration"])[0]["initial"]
    base = data["initial"]

    def check(values):
        table = dict(base)
        table.update(values)
        data["initial"] = _validate_table("initial", spec, table)
        _check_initial(data)
        return data["initial"]

    def all_pass(arrays):
        # the same comparisons as Field.contains and _check_initial, on whole arrays
        # (NaN fails every one of them, as it does one run at a time)
        if any(key not in spec for key in arrays):
            return False
        for key, values in arrays.items():
            field = spec[key]
            above = values > field.lo if field.bounds[0] == "(" else values >= field.lo
            below = values < field.hi if field.bounds[1] == ")" else values <= field.hi
            if not np.all(above & below):
                return False
        r1, r2 = data["craft"]["radius"]
        l0 = data["reference"]["L0"]
        dL = arrays.get("dL", np.array([base["dL"]]))
        return bool(np.all(l0 + dL > r1 + r2) and np.all(dL <= l0))

    check.all_pass = all_pass
    return check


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
        return '"' + "".join(_ESCAPES.get(c) or (f"\\u{ord(c):04x}" if _control(c) else c)
                             for c in value) + '"'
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


_ESCAPES = {"\\": "\\\\", '"': '\\"', "\n": "\\n", "\t": "\\t", "\r": "\\r"}


def _control(c):
    # TOML basic strings admit no control characters but tab
    return ord(c) < 0x20 or ord(c) == 0x7F


def _line(key, value, comment):
    text = f"{key} = {_toml_value(value)}"
    # comments line up in a column, and never touch a long value
    return f"{text:<{max(34, len(text) + 2)}}# {comment}" if comment else text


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
        resolved = validate(data)        # a new mapping: nothing shared with ``data``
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

    def replace(self, changes=None, *, remove=()):
        """A validated copy with dotted keys changed or removed.

        Parameters
        ----------
        changes : dict, optional
            ``{"craft.mass": [100.0, 400.0], "initial.psi": 0.05}``. A key inside a
            table may be new (it is then validated like any other). Values may be
            Python or NumPy numbers; a pair may be a NumPy array of two.
        remove : iterable of str
            Dotted keys (or table names) to delete first, e.g.
            ``["control.C1", "control.C2"]`` to switch to the ``n, alpha`` gains; a
            removed key with a default takes its default again.

        Raises
        ------
        ScenarioError
            Naming the argument or key: ``changes`` not a dict, a key that is not
            ``'key'`` or ``'table.key'``, a removed key that is not set, a key both
            changed and removed, or any invalid resulting value.
        """
        if changes is None:
            changes = {}
        if not isinstance(changes, Mapping):
            raise ScenarioError("changes", "expected a dict of dotted keys, e.g. "
                                "{'initial.psi': 0.05}", changes)
        if isinstance(remove, str):
            remove = (remove,)
        try:
            remove = list(remove)
        except TypeError:
            raise ScenarioError("remove", "expected a list of dotted keys", remove) from None
        data = self.to_dict()
        for dotted in remove:
            table, key = _split_key(dotted, "remove")
            holder = data if key is None else data.get(table)
            name = table if key is None else key
            if not isinstance(holder, dict) or name not in holder:
                raise ScenarioError(dotted, "is not set, so it cannot be removed")
            del holder[name]
        for dotted, value in changes.items():
            table, key = _split_key(dotted, "changes")
            if dotted in remove:
                raise ScenarioError(dotted, "is both changed and removed")
            if key is None:
                data[table] = value
                continue
            holder = data.setdefault(table, {})
            if not isinstance(holder, dict):
                raise ScenarioError(dotted, f"{table!r} is not a table")
            holder[key] = value
        return Scenario(data)


#: a TOML bare key: one part of a dotted key
_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")


def _split_key(dotted, argument):
    """``("table", "key")`` or ``("key", None)`` from a dotted key; else ScenarioError."""
    if not isinstance(dotted, str):
        raise ScenarioError(argument, "keys must be strings like 'table.key'", dotted)
    parts = dotted.split(".")
    if len(parts) > 2 or not all(_BARE_KEY.fullmatch(p) for p in parts):
        raise ScenarioError(dotted, "expected 'key' or 'table.key' (letters, digits, "
                            "'_' and '-')")
    return (parts[0], parts[1]) if len(parts) == 2 else (parts[0], None)


def _unit_comments(data):
    # one source: every comment, range included, comes from the Field declaration
    return {key: text for key, field in fields_of(data["configuration"]).items()
            if (text := field.comment())}


# ---------------------------------------------------------------------------
# Loading
# ---------------------------------------------------------------------------

_BUILTIN = resources.files("coulomb_tether") / "scenarios"


def builtin_names():
    """Names of the built-in scenarios, sorted."""
    return sorted(p.name[:-5] for p in _BUILTIN.iterdir() if p.name.endswith(".toml"))


#: largest scenario file read (a scenario is a few kB; this stops a mistaken path to a
#: data file from being read whole)
MAX_FILE_BYTES = 1 << 20

_BOM = b"\xef\xbb\xbf"


def _parse(text, source):
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(str(source), f"not a valid TOML file ({exc})") from None
    except ValueError:                  # Python's limit on the digits of an integer
        raise ScenarioError(str(source), "not a valid TOML file (an integer with more "
                            f"than {sys.get_int_max_str_digits()} digits)") from None


def builtin_text(name):
    """The TOML text of built-in scenario ``name``.

    Parameters
    ----------
    name : str
        A name listed by :func:`builtin_names`.
    """
    if name not in builtin_names():
        raise ScenarioError("scenario", "unknown built-in scenario; run 'ctether "
                            "scenarios' for the list", name)
    return (_BUILTIN / f"{name}.toml").read_text(encoding="utf-8")


def _file_text(path, text_name):
    """The text of a regular file, refusing FIFOs and devices before opening them."""
    try:
        st = os.stat(path)
    except OSError as exc:
        raise ScenarioError(text_name, f"cannot read the file ({exc.strerror})") from None
    if stat.S_ISDIR(st.st_mode):
        raise ScenarioError("scenario", "is a folder, not a TOML file", text_name)
    if not stat.S_ISREG(st.st_mode):
        # reading a named pipe blocks until a writer comes; a device may never end
        raise ScenarioError("scenario", "is not a regular file (a named pipe, device or "
                            "socket); give a TOML file", text_name)
    if st.st_size > MAX_FILE_BYTES:
        raise ScenarioError("scenario", f"is {st.st_size} bytes, too large for a scenario "
                            f"file (at most {MAX_FILE_BYTES})", text_name)
    try:
        # O_NONBLOCK: should the path become a FIFO after the stat, open does not wait
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        with os.fdopen(fd, "rb") as f:
            if not stat.S_ISREG(os.fstat(f.fileno()).st_mode):
                raise ScenarioError("scenario", "is not a regular file", text_name)
            raw = f.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise ScenarioError(text_name, f"cannot read the file ({exc.strerror})") from None
    if raw.startswith(_BOM):            # some editors write a UTF-8 byte-order mark
        raw = raw[len(_BOM):]
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ScenarioError(text_name, "not a text (TOML) file") from None


def scenario_text(name_or_path):
    """The TOML text of a built-in scenario or of a scenario file, unvalidated.

    Parameters
    ----------
    name_or_path : str or os.PathLike
        A built-in name (see ``ctether scenarios``) or the path of a ``.toml`` file.

    Returns
    -------
    (str, str)
        The text (without a UTF-8 byte-order mark) and the name errors use for it.

    Raises
    ------
    ScenarioError
        Not a name or path, empty, unknown name, missing, a folder, not a regular
        file (a named pipe or device is never opened), unreadable or not UTF-8 text.
    """
    if not isinstance(name_or_path, (str, os.PathLike)):
        raise ScenarioError("scenario", "expected a built-in scenario name or a TOML file "
                            f"path, got {type(name_or_path).__name__}", name_or_path)
    text_name = os.fspath(name_or_path)
    if not isinstance(text_name, str):
        text_name = os.fsdecode(text_name)
    if not text_name.strip():
        raise ScenarioError("scenario", "is empty; give a built-in scenario name or the "
                            "path of a TOML file", text_name)
    if "\0" in text_name:
        raise ScenarioError("scenario", "is not a valid path (it holds a NUL character)",
                            text_name)
    path = Path(text_name)
    try:
        exists = os.path.lexists(path)
    except OSError as exc:
        raise ScenarioError(text_name, f"cannot read the file ({exc.strerror})") from None
    if not exists:
        if text_name in builtin_names():
            return builtin_text(text_name), text_name
        if path.suffix == ".toml" or os.sep in text_name or "/" in text_name:
            raise ScenarioError("scenario", "file not found", text_name)
        raise ScenarioError("scenario", "unknown built-in scenario and no such file; run "
                            "'ctether scenarios' for the list", text_name)
    return _file_text(path, text_name), text_name


def load_scenario(name_or_path):
    """Load a built-in scenario by name, or a scenario TOML file by path.

    Parameters
    ----------
    name_or_path : str or pathlib.Path
        A built-in name (see ``ctether scenarios``) or the path of a ``.toml`` file
        (UTF-8, a byte-order mark allowed). A :class:`Scenario` is returned as is.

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
    text, source = scenario_text(name_or_path)
    return Scenario(_parse(text, source))
