"""Property-based tests of the command line: garbage in, one honest line out.

For every option of ``sphere``, ``sphere-map``, ``bangbang``, ``bangbang-map`` and the
output options of ``simulate`` and ``reproduce``, Hypothesis draws wrong types, NaN and
infinities, extreme magnitudes, huge integers, empty strings and odd paths, one option
at a time on top of a valid command line. Whatever it draws, the command either

* exits 2 with exactly one stderr line, ``ctether: error: ...``, naming the option, or
* exits 3 or 4 (a numerical failure, no solution) with exactly one error line, or
* exits 0 with strictly valid JSON (no NaN/Infinity) of finite numbers,

never prints a traceback, and leaves no file behind or changed unless it succeeded, and
then only the outputs it was asked for (no temporary file).
"""

import contextlib
import json
import math
import os
import tempfile

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

SETTINGS = settings(max_examples=25, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])

# ------------------------------------------------------------------ strategies

NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["0", "-0", "nan", "NaN", "inf", "-inf", "1e309", "-1e309", "1e300",
                     "-1e300", "1e-300", "-1e-300", "5e-324", "1e-320", "1", "-1", "2.5"]),
    st.integers(min_value=-10**400, max_value=10**400).map(str),
    st.sampled_from(["", " ", "abc", "1,5", "0x10", "true", "[1, 2]", "1h", "--json",
                     "1e", "e5", "\u00b5", "1\n2"]),
    st.text(max_size=6),
)
TIMES = st.one_of(NUMBERS, st.sampled_from(["4h", "30min", "0.5d", "1e300d", "-4h", "4 h",
                                            "nan s", "inf h", "4hours", "h"]))
CHOICES = st.one_of(st.text(max_size=12),
                    st.sampled_from(["", "dissertation", "yukawa", "Yukawa", "a", "b", "c",
                                     "semi-analytic", "shooting", "debye-factor"]))
# Odd paths, all relative to the example's own folder (or unwritable system ones).
_FIXED_PATHS = ["", " ", ".", "..", "/", "/proc/x.nc", "/proc/x.png", "/dev/null",
                "/proc/new/x.nc", "input.toml", "existing.nc", "existing.png", "folder",
                "folder/", "folder.nc", "file.txt/x.nc", "file.txt/x.png", "x" * 300 + ".nc",
                "x" * 300 + ".png", ("d" * 250 + "/") * 20 + "x.nc", "new/deep/x.nc",
                "new/deep/x.png", "a b.nc", "\u00fc.nc", "x.NC", "x.nc.png", ".nc", ".png",
                "-", "x.tmp", "nul\0.nc", "x.xyz", "out.nc", "fig.svg", "fig.pdf"]
PATHS = st.one_of(
    st.sampled_from(_FIXED_PATHS),
    st.tuples(st.text(max_size=12), st.sampled_from(["", ".nc", ".png", ".pdf", ".toml"]))
    .map(lambda t: t[0].replace("/", "_").replace("\0", "_") + t[1]),
)
SCENARIOS = st.one_of(
    st.sampled_from(["freespace-equal-mass", "freespace-gluon-deputy", "radial-regulation",
                     "nope", "", " ", "input.toml", "existing.nc", "folder", "/dev/null",
                     "/proc", "missing.toml", "freespace.toml"]),
    st.text(max_size=10))


# ------------------------------------------------------------------ checking

def _snapshot(folder):
    out = {}
    for root, dirs, files in os.walk(folder):
        for name in dirs + files:
            p = os.path.join(root, name)
            rel = os.path.relpath(p, folder)
            if os.path.isfile(p) and not os.path.islink(p):
                with open(p, "rb") as f:
                    out[rel] = (f.read(), os.stat(p).st_mtime_ns)
            else:
                out[rel] = None
    return out


def _strict_finite_json(text):
    def refuse(token):
        raise AssertionError(f"non-standard JSON token {token}")

    def walk(x):
        if isinstance(x, dict):
            for v in x.values():
                walk(v)
        elif isinstance(x, list):
            for v in x:
                walk(v)
        elif isinstance(x, float):
            assert math.isfinite(x), text

    d = json.loads(text, parse_constant=refuse)
    walk(d)
    return d


@contextlib.contextmanager
def _example_folder():
    """A fresh cwd with an input scenario, existing outputs, a folder and a file."""
    from coulomb_tether import load_scenario

    old = os.getcwd()
    with tempfile.TemporaryDirectory() as d:
        os.chdir(d)
        try:
            with open("input.toml", "w") as f:
                f.write(load_scenario("radial-regulation").to_toml())
            with open("freespace.toml", "w") as f:
                f.write(load_scenario("freespace-equal-mass").to_toml())
            for name in ("existing.nc", "existing.png", "file.txt"):
                with open(name, "wb") as f:
                    f.write(b"earlier contents of " + name.encode())
            os.mkdir("folder")
            os.mkdir("folder.nc")
            yield d
        finally:
            os.chdir(old)


def _check(run_cli, argv, names, outputs=(), json_out=False):
    """Run ``argv`` in a fresh folder and check the contract (see the module docstring).

    ``names``: words of which the error line must contain one when the exit code is 2;
    ``outputs``: the output paths requested (they may change on success only).
    """
    with _example_folder() as folder:
        before = _snapshot(folder)
        code, out, err = run_cli(*argv)
        after = _snapshot(folder)
    assert "Traceback" not in err and "Traceback" not in out, (argv, err)
    assert code in (0, 2, 3, 4), (argv, code, err)
    lines = err.strip().splitlines()
    if code != 0:
        assert len(lines) == 1 and lines[0].startswith("ctether: error: "), (argv, err)
        assert after == before, (argv, err)
        if code == 2:
            assert any(n in lines[0] for n in names), (argv, names, err)
            assert out == "", (argv, out)
        if code == 4 and json_out:
            assert _strict_finite_json(out)["converged"] is False
        return code
    assert all(line.startswith("ctether: warning: ") for line in lines), (argv, err)
    if json_out:
        _strict_finite_json(out)
    allowed = set()
    for p in outputs:
        rel = os.path.relpath(os.path.join(folder, p), folder)
        while rel not in ("", "."):
            allowed.add(rel)
            rel = os.path.dirname(rel)
    changed = {k for k in set(before) | set(after) if before.get(k) != after.get(k)}
    assert changed <= allowed, (argv, changed)
    assert not any(".ctether-" in k for k in after), (argv, after)
    for p in outputs:
        assert os.path.basename(p) in {os.path.basename(k) for k in after} or \
            os.path.isabs(p), (argv, p)
    return code


def _replace(base, option, value):
    """``base`` (a list of argv items) with ``option``'s value(s) set to ``value``."""
    argv = list(base)
    values = list(value) if isinstance(value, (list, tuple)) else [value]
    if option in argv:
        i = argv.index(option)
        j = i + 1
        while j < len(argv) and not argv[j].startswith("--"):
            j += 1
        argv[i + 1:j] = values
    else:
        argv += [option, *values]
    return argv


# ------------------------------------------------------------------ sphere

SPHERE = ["sphere", "--r1", "1", "--r2", "1", "--distance", "3", "--q1", "1e-6",
          "--q2", "-1e-6", "--debye", "10", "--mesh", "10", "--screening", "dissertation",
          "--json"]
SPHERE_VALUES = {"--r1": NUMBERS, "--r2": NUMBERS, "--distance": NUMBERS, "--q1": NUMBERS,
                 "--q2": NUMBERS, "--debye": NUMBERS, "--mesh": NUMBERS,
                 "--screening": CHOICES}


@pytest.mark.parametrize("option", list(SPHERE_VALUES))
def test_sphere_options(run_cli, option):
    @SETTINGS
    @given(value=SPHERE_VALUES[option])
    def prop(value):
        _check(run_cli, _replace(SPHERE, option, value), [option], json_out=True)

    prop()


# ------------------------------------------------------------------ sphere-map

SPHERE_MAP = ["sphere-map", "--n", "3", "--mesh", "20", "--panel", "a", "--screening",
              "dissertation", "--out", "out.nc"]
SPHERE_MAP_VALUES = {"--panel": CHOICES, "--mesh": NUMBERS, "--n": NUMBERS,
                     "--screening": CHOICES, "--out": PATHS, "--plot": PATHS}


@pytest.mark.parametrize("option", list(SPHERE_MAP_VALUES))
def test_sphere_map_options(run_cli, option):
    @SETTINGS
    @given(value=SPHERE_MAP_VALUES[option])
    def prop(value):
        argv = _replace(SPHERE_MAP, option, value)
        outs = [argv[argv.index(o) + 1] for o in ("--out", "--plot") if o in argv]
        _check(run_cli, argv, [option], outputs=outs)

    prop()


# ------------------------------------------------------------------ bangbang

BANGBANG = ["bangbang", "--d0", "2", "--d1", "12", "--time", "4h", "--json"]
CRAFT_VALUES = {"--debye": NUMBERS, "--m1": NUMBERS, "--m2": NUMBERS, "--r1": NUMBERS,
                "--r2": NUMBERS, "--method": CHOICES, "--screening": CHOICES,
                "--scenario": SCENARIOS}
BANGBANG_VALUES = {"--d0": NUMBERS, "--d1": NUMBERS, "--time": TIMES, **CRAFT_VALUES}


def _names(option, value):
    """What the error line may name: the option; for --scenario also the file it names
    (whose own errors name the file, or the scenario key at fault)."""
    if option == "--scenario":
        return [option, "scenario"] + ([value] if value.strip() else [])
    return [option]


@pytest.mark.parametrize("option", list(BANGBANG_VALUES))
def test_bangbang_options(run_cli, option):
    @SETTINGS
    @given(value=BANGBANG_VALUES[option])
    def prop(value):
        _check(run_cli, _replace(BANGBANG, option, value), _names(option, value),
               json_out=True)

    prop()


# ------------------------------------------------------------------ bangbang-map

BANGBANG_MAP = ["bangbang-map", "--d0", "2", "--d1", "3", "6", "--time", "1h", "4h",
                "--n", "3", "3", "--out", "out.nc"]
BANGBANG_MAP_VALUES = {
    "--d0": NUMBERS, "--d1": st.tuples(NUMBERS, NUMBERS), "--time": st.tuples(TIMES, TIMES),
    "--n": st.tuples(NUMBERS, NUMBERS), "--increment": NUMBERS,
    "--out": PATHS, "--plot": PATHS, **CRAFT_VALUES,
}


@pytest.mark.parametrize("option", list(BANGBANG_MAP_VALUES))
def test_bangbang_map_options(run_cli, option):
    @SETTINGS
    @given(value=BANGBANG_MAP_VALUES[option])
    def prop(value):
        argv = _replace(BANGBANG_MAP, option, value)
        outs = [argv[argv.index(o) + 1] for o in ("--out", "--plot") if o in argv]
        _check(run_cli, argv, _names(option, value), outputs=outs)

    prop()


# ------------------------------------------------------------------ simulate, reproduce

SIMULATE = ["simulate", "input.toml", "--set", "simulation.duration=600.0"]


@pytest.mark.parametrize("option", ["--out", "--plot"])
def test_simulate_output_options(run_cli, option):
    @settings(SETTINGS, max_examples=12)
    @given(value=PATHS)
    def prop(value):
        argv = [*SIMULATE, option, value]
        _check(run_cli, argv, [option], outputs=[value])

    prop()


def test_reproduce_output_folder(run_cli):
    # a folder that cannot be written is refused before the build; --only with no match
    # then stops a good one (so the example never builds the report)
    @settings(SETTINGS, max_examples=30)
    @given(value=PATHS)
    def prop(value):
        code = _check(run_cli, ["reproduce", "--out", value, "--only", "no-such-entry"],
                      ["--out", "--only"])
        assert code == 2

    prop()


# ------------------------------------------------------------------ bound

BOUND = ["bound", "radial-contract", "--final-amplitude", "0.1", "--json"]
BOUND_VALUES = {"--final-amplitude": NUMBERS,
                "scenario": st.one_of(SCENARIOS, st.sampled_from(
                    ["radial-contract", "radial-expand-smooth", "orbit-normal-contract",
                     "along-track-contract"]))}


@pytest.mark.parametrize("option", list(BOUND_VALUES))
def test_bound_options(run_cli, option):
    @SETTINGS
    @given(value=BOUND_VALUES[option])
    def prop(value):
        argv = list(BOUND)
        if option == "scenario":
            argv[1] = value
            # a file or name that cannot be read is named itself
            names = ["scenario", "configuration", "reference", "control",
                     *([value] if value.strip() else [])]
        else:
            argv = _replace(BOUND, option, value)
            names = [option]
        _check(run_cli, argv, names, json_out=True)

    prop()
