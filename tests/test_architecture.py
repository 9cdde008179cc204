"""Architecture rules: the numerical core imports no TOML or CLI code; docstrings."""

import ast
import importlib
import inspect
import pathlib

import coulomb_tether

SRC = pathlib.Path(coulomb_tether.__file__).parent
CORE = ["configurations", "dynamics", "stability", "control.py", "analytic.py",
        "electrostatics.py"]


def _imports(path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            yield ("." * node.level) + (node.module or "")


def test_core_imports_no_toml_or_cli():
    for entry in CORE:
        base = SRC / entry
        files = [base] if base.is_file() else sorted(base.rglob("*.py"))
        for f in files:
            for name in _imports(f):
                assert "tomllib" not in name and "cli" not in name.split(".") and \
                    not name.endswith("scenario"), f"{f.relative_to(SRC)} imports {name}"


def test_public_functions_document_their_parameters():
    missing = []
    for mod in ("analysis", "simulation", "scenario", "analytic", "io",
                "dynamics.propagate", "dynamics.linear", "stability.routh",
                "stability.polynomials", "stability.rootlocus", "configurations.radial"):
        m = importlib.import_module(f"coulomb_tether.{mod}")
        for name, fn in inspect.getmembers(m, inspect.isfunction):
            if name.startswith("_") or fn.__module__ != m.__name__:
                continue
            doc = inspect.getdoc(fn) or ""
            if not doc:
                missing.append(f"{mod}.{name}: no docstring")
                continue
            params = [p for p in inspect.signature(fn).parameters if p not in ("self", "args", "kwargs")]
            if len(params) > 1 and "Parameters" not in doc and "``" not in doc:
                missing.append(f"{mod}.{name}: parameters undocumented")
    assert not missing, missing
