"""Property-based checks of the validation layer (Hypothesis).

For every field of every built-in formation scenario, values are drawn from wrong
types, NaN and infinities, extreme magnitudes (1e-300 to 1e300, integers up to 400
digits), strings, NumPy scalars and arrays, values inside the declared range, and
malformed TOML text. Whatever is drawn, the outcome is one of:

- an input error: a ``ScenarioError`` naming the drawn key (the CLI: exit 2, exactly
  one line on stderr naming the key, no traceback), or
- a valid result: ``analyze`` gives finite numbers only (strict JSON, no NaN or
  Infinity), ``simulate`` finishes or reports a physical event after t = 0;

and no file is left behind or changed. The examples are derandomised, so a run in CI
draws the same values every time.
"""

import hashlib
import json
import math
import re
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from coulomb_tether import ScenarioError, analyze, load_scenario
from coulomb_tether.scenario import builtin_names, dumps, fields_of

FORMATIONS = sorted(n for n in builtin_names() if not n.startswith("freespace"))
#: the gain design parameters instead of the direct gains, as the docs give them
#: (Table 4.1: n = 12, alpha = 2.28; Table 5.1: n1 = 2.97, alpha1 = 2.3, n2 = 6;
#: Table 5.2: n = 2.7, alpha = 2.5), so that their ranges are drawn too
DESIGNS = {
    "radial": ({"control.n": 12.0, "control.alpha": 2.28}, ["control.C1", "control.C2"]),
    "along-track": ({"control.n1": 2.97, "control.alpha1": 2.3, "control.n2": 6.0},
                    ["control.C1", "control.C2", "control.K1"]),
    "orbit-normal": ({"control.n": 2.7, "control.alpha": 2.5}, ["control.K1", "control.K3"]),
}
SCENARIOS = {name: load_scenario(name) for name in FORMATIONS}
SCENARIOS.update({f"{name}+design": scn.replace(*DESIGNS[scn.configuration][:1],
                                                 remove=DESIGNS[scn.configuration][1])
                  for name, scn in list(SCENARIOS.items())})
FIELDS = {name: fields_of(scn.configuration) for name, scn in SCENARIOS.items()}
KEYS = sorted({key for fields in FIELDS.values() for key in fields})
#: the scenarios that have each key, preferring those where it is set
BASES = {key: sorted(n for n in SCENARIOS if key in FIELDS[n]) for key in KEYS}
#: simulate --set runs with a 1 s duration and 3 samples, which the drawn value must
#: not override (a drawn 1e7 samples or a 27-year run is valid, but not quick)
SIM_KEYS = [k for k in KEYS if k not in ("simulation.duration", "simulation.samples")]

_SETTINGS = dict(deadline=None, derandomize=True, database=None,
                 suppress_health_check=[HealthCheck.function_scoped_fixture,
                                        HealthCheck.too_slow])


# ---------------------------------------------------------------------------
# Strategies
# ---------------------------------------------------------------------------

def _magnitudes():
    """Floats of either sign from 1e-300 to 1e300, log-uniform."""
    return st.builds(lambda s, e, m: s * m * 10.0**e, st.sampled_from([1.0, -1.0]),
                     st.integers(-300, 299), st.floats(1.0, 9.99))


def _past_str_limit():
    """An integer of 5001 digits: Python refuses even to print it."""
    return 10**5000


_EXTREME = (st.sampled_from([1e300, -1e300, 1e-300, -1e-300, 1.7e308, 5e-324, 0.0, -0.0,
                             10**300, 10**400, -10**400, 2**63])
            | st.builds(_past_str_limit) | _magnitudes() | st.integers(10**15, 10**400) | st.integers(-10**400, -10**15))
_NON_FINITE = st.sampled_from([math.nan, math.inf, -math.inf])
_WRONG_TYPES = (st.text(max_size=8) | st.booleans() | st.none() | st.just(1 + 2j)
                | st.dictionaries(st.text(max_size=3), st.integers(), max_size=2)
                | st.lists(st.floats(allow_nan=True), max_size=3))
_NUMPY = (st.builds(np.float32, st.floats(width=32, allow_nan=True))
          | st.builds(np.int64, st.integers(-2**63, 2**63 - 1))
          | st.builds(np.array, _magnitudes()) | st.builds(np.bool_, st.booleans())
          | st.lists(_magnitudes(), min_size=1, max_size=3).map(np.array)
          | st.just(np.zeros((2, 2))))
_BAD = st.one_of(_EXTREME, _NON_FINITE, _WRONG_TYPES, _NUMPY, st.integers(-10, 10))


def _in_range(field):
    """Numbers inside the field's declared range, its ends included where allowed."""
    if field.kind == "int":
        return st.integers(int(math.ceil(field.lo)), int(min(field.hi, 10**8)))
    hi = min(field.hi, 1e12)
    inner = st.floats(field.lo, hi, exclude_min=field.bounds[0] == "(",
                      exclude_max=field.bounds[1] == ")" and hi == field.hi)
    ends = [x for x, ok in ((field.lo, field.bounds[0] == "["),
                            (field.hi, field.bounds[1] == "]")) if ok]
    return inner | st.sampled_from(ends) if ends else inner


def values_for(field):
    """Any value a user might put in ``field``: wrong, extreme or valid."""
    if field.kind == "str":
        return _BAD | st.sampled_from(field.check or ("",)) | st.text()
    if field.kind == "bool":
        return _BAD | st.booleans()
    if field.kind == "pair":
        either = _in_range(field) | _BAD
        return st.one_of(
            _BAD,
            _BAD.map(lambda x: [x, x]),                    # both craft the same
            st.tuples(either, either).map(list),
            st.tuples(_in_range(field), _in_range(field)).map(list),
            st.tuples(_in_range(field), _in_range(field)).map(np.array),
            st.lists(either, max_size=3))
    return _BAD | _in_range(field)


def _toml_text(value):
    """The TOML spelling of a drawn value (None, dicts and the like: garbage)."""
    value = value.tolist() if isinstance(value, np.ndarray) else value
    value = value.item() if isinstance(value, np.generic) else value
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value) if value.bit_length() < 4000 else "1" * 5000
    if isinstance(value, float):
        return "nan" if value != value else "inf" if value == math.inf else \
            "-inf" if value == -math.inf else repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_text(v) for v in value) + "]"
    return {type(None): "", dict: "{a = 1}", complex: "(1+2j)"}.get(type(value), "?")


#: TOML value texts that are neither numbers nor strings, overflow, or are garbage
_TOML_GARBAGE = (
    st.sampled_from(["1979-05-27", "07:32:00", "1979-05-27T07:32:00Z", "''", "[]",
                     "[[1.0, 2.0], [3.0]]", '"""two\nlines"""', "0.5 # comment", "1_000",
                     "1__0", "01", ".", "0x7fffffffffffffff", "1e400", "+inf"])
    | st.text(alphabet="[]{}=\"'.,#\n 0123456789einfa+-_x", max_size=14)
)


def toml_for(field):
    return values_for(field).map(_toml_text) | _TOML_GARBAGE


# ---------------------------------------------------------------------------
# Checks of the outcome
# ---------------------------------------------------------------------------

def _strict_json(text):
    def refuse(constant):
        raise AssertionError(f"invalid JSON constant {constant}")

    return json.loads(text, parse_constant=refuse)


def _names_key(message, key):
    """The message names ``key`` (or one of its elements, or mentions it)."""
    return key == "configuration" or re.search(rf"(^|\W){re.escape(key)}(\W|$)", message)


def _finite_analysis(scn):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")       # unstable gains warn, as they should
        d = analyze(scn).to_dict()
    _strict_json(json.dumps(d, allow_nan=False))  # raises on NaN or infinity


def _snapshot(folder):
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest()
            for p in Path(folder).iterdir()}


def _cli_outcome(code, out, err, key, source, allow_event=False):
    assert "Traceback" not in err, err
    if code == 2:
        lines = err.strip().splitlines()
        assert len(lines) == 1, err
        assert lines[0].startswith("ctether: error: "), err
        assert key is None or _names_key(lines[0], key) or source in lines[0], err
        return "error"
    if code == 3 and allow_event:
        # a physical event of a valid scenario, after the start (never at t = 0)
        t = float(re.search(r"at t = (\S+) s", err).group(1))
        assert len(err.strip().splitlines()) == 1 and t > 0, err
        return "event"
    assert code == 0, (code, err)
    return "ok"


# ---------------------------------------------------------------------------
# The properties
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("key", KEYS)
@settings(max_examples=100, **_SETTINGS)
@given(data=st.data())
def test_api_any_value_of_any_field(key, data):
    name = data.draw(st.sampled_from(BASES[key]), label="scenario")
    value = data.draw(values_for(FIELDS[name][key]), label="value")
    try:
        scn = SCENARIOS[name].replace({key: value})
    except ScenarioError as exc:
        text = str(exc)
        assert "\n" not in text and len(text) < 400, text
        assert _names_key(text, key), text
        event("input error")
        return
    _finite_analysis(scn)
    event("valid")


@pytest.mark.parametrize("key", KEYS)
@settings(max_examples=25, **_SETTINGS)
@given(data=st.data())
def test_cli_analyze_any_toml_text(run_cli, key, data):
    name = data.draw(st.sampled_from(BASES[key]), label="scenario")
    table, _, leaf = key.rpartition(".")
    mode = data.draw(st.sampled_from(["value", "value", "value", "drop", "duplicate",
                                      "truncate", "bom"]), label="mode")
    text = data.draw(toml_for(FIELDS[name][key]), label="text")
    lines = dumps(SCENARIOS[name].to_dict()).splitlines()
    start = lines.index(f"[{table}]") + 1 if table else 0
    end = next((i for i in range(start, len(lines)) if lines[i].startswith("[")), len(lines))
    at = next((i for i in range(start, end) if lines[i].startswith(f"{leaf} = ")), None)
    if at is None:                       # an optional key the scenario leaves unset
        lines.insert(start, f"{leaf} = {text}")
    elif mode == "drop":
        del lines[at]
    elif mode == "duplicate":
        lines.insert(at, lines[at])
    else:
        lines[at] = f"{leaf} = {text}"
    raw = ("\n".join(lines) + "\n").encode("utf-8")
    if mode == "truncate":
        raw = raw[:data.draw(st.integers(0, len(raw)), label="cut")]
    elif mode == "bom":
        raw = b"\xef\xbb\xbf" + raw
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "case.toml"
        path.write_bytes(raw)
        before = _snapshot(folder)
        code, out, err = run_cli("analyze", str(path), "--json")
        # a value spanning lines may set any key: then only the form of the error counts
        named = None if ("\n" in text or mode == "truncate") else key
        outcome = _cli_outcome(code, out, err, named, str(path))
        event(outcome)
        if outcome == "ok":
            _strict_json(out)
        else:
            assert out == ""
        assert _snapshot(folder) == before


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
@pytest.mark.parametrize("key", SIM_KEYS)
@settings(max_examples=6, **_SETTINGS)
@given(data=st.data())
def test_cli_simulate_set_any_value(run_cli, key, data):
    name = data.draw(st.sampled_from([n for n in BASES[key] if "+" not in n]
                                     or BASES[key]), label="scenario")
    text = data.draw(toml_for(FIELDS[name][key]).filter(lambda t: "\n" not in t),
                     label="text")
    with tempfile.TemporaryDirectory() as folder:
        out_nc = Path(folder) / "run.nc"
        code, out, err = run_cli("simulate", name, "--set", "simulation.duration=1.0",
                                 "--set", "simulation.samples=3", "--set", f"{key}={text}",
                                 "--out", str(out_nc))
        outcome = _cli_outcome(code, out, err, key, name, allow_event=True)
        event(outcome)
        files = sorted(p.name for p in Path(folder).iterdir())
        if outcome == "ok":
            assert files == ["run.nc"]
            assert "nan" not in out.lower(), out
        else:
            assert files == [], files
