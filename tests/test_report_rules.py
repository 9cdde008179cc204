"""Agreement rules of the reproduction report: each passes inside and fails just outside
its tolerance, and no row can carry a verdict that was not computed."""

import ast
import pathlib

import numpy as np
import pytest
import sympy

from coulomb_tether.report import registry as reg
from coulomb_tether.report.registry import (Abs, Digits, LineFit, Monotone, NoneOf, Rel, Row,
                                            SameExpression, Within)

ENTRIES = pathlib.Path(reg.__file__).parent / "entries"


def verdict(rule, expected, value):
    return Row("q", "d", "c", rule, expected, value).verdict


@pytest.mark.parametrize("rule, expected, inside, outside", [
    (Digits("uC^2"), "-2.07911", -2.0791149, -2.0791151),   # half a unit: 5e-6
    (Digits(), "0.9", 0.9499, 0.9501),
    (Digits(), ("1", "3.94908"), [1.4, 3.949084], [1.4, 3.949086]),
    (Rel(0.01), 1.44, 1.4544, 1.4546),
    (Abs(0.0035, "m"), -0.1456, -0.1422, -0.1420),
    (Abs(0.0, "uC^2"), 0.0, 0.0, 1e-300),
    (Within(hi=0.05, unit="rad"), None, 0.0499, 0.0501),
    (Within(lo=100.0), None, 100.1, 99.9),
    (Within(-1.0, 1.0), None, -0.99, -1.01),
    (NoneOf(800, "mismatches"), None, 0, 1),
    (Monotone("decreasing"), None, [3.0, 2.0, 1.0], [3.0, 2.0, 2.0]),
    (Monotone("increasing", axis=1), None, [[1, 2], [3, 4]], [[1, 2], [4, 3]]),
])
def test_rule_passes_inside_and_fails_just_outside(rule, expected, inside, outside):
    assert verdict(rule, expected, inside) == "agrees"
    assert verdict(rule, expected, outside) == "disagrees"


def test_line_fit_rule():
    x = np.linspace(0.0, 25.0, 50)
    assert verdict(LineFit(0.01), None, (x, 3 * x + 1)) == "agrees"
    # x^2 on [0, 1] deviates from its least-squares line x - 1/6 by 1/6 at the ends
    x = np.linspace(0.0, 1.0, 2001)
    assert verdict(LineFit(0.166), None, (x, x**2)) == "disagrees"
    assert verdict(LineFit(0.167), None, (x, x**2)) == "agrees"


def test_same_expression_rule():
    lam, c = sympy.symbols("lam c")
    poly = sympy.expand((lam + c) ** 2)
    assert verdict(SameExpression(), lam**2 + 2 * c * lam + c**2, poly) == "agrees"
    assert verdict(SameExpression(), lam**2 + 2 * c * lam + 4 * c**2, poly) == "disagrees"


def test_tolerance_text_is_shown():
    row = Row("Q_ref", "-2.07911 uC^2", "-2.07911 uC^2", Digits("uC^2"), "-2.07911",
              -2.079106)
    assert row.tolerance.startswith("+-5e-06 uC^2")
    assert Row("x", "(not given)", "1").verdict == "no comparison"
    assert Row("x", "(not given)", "1").tolerance == ""


def test_rows_cannot_carry_a_literal_verdict():
    with pytest.raises(TypeError):
        Row("x", "1", "1", True)                   # a boolean in the rule slot
    with pytest.raises(TypeError):
        Row("x", "1", "1", agrees=True)            # no such constructor argument
    with pytest.raises(TypeError):
        Row("x", "1", "1", Within(lo=0.0), None, True)
    with pytest.raises(TypeError):
        Row("x", "1", "1", Within(lo=0.0), None, np.bool_(True))
    with pytest.raises(TypeError):
        Row("x", "1", "1", Rel(0.1), False, 1.0)
    with pytest.raises(TypeError):
        Row("x", "1", "1", Monotone("increasing"), None, np.array([True, False]))
    with pytest.raises(ValueError, match="without a rule"):
        Row("x", "1", "1", None, 1.0, 1.0)
    with pytest.raises(TypeError):
        Row("x", "1", "1", Digits(), 1.44, 1.44)   # Digits needs the quoted text


def _literal_verdicts(path):
    """Row(...) calls in ``path`` with a True/False literal anywhere in their arguments."""
    tree = ast.parse(path.read_text())
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "Row":
            for sub in ast.walk(node):
                if isinstance(sub, ast.Constant) and isinstance(sub.value, bool):
                    found.append(f"{path.name}:{sub.lineno}")
    return found


def test_no_entry_module_passes_a_literal_verdict():
    modules = sorted(ENTRIES.glob("*.py"))
    assert {"radial.py", "chapter5.py", "electrostatics.py", "freespace.py"} <= {
        m.name for m in modules}
    found = [hit for m in modules for hit in _literal_verdicts(m)]
    assert not found, found


def test_literal_verdict_detector_finds_one(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text('rows = [Row("x", "yes", "yes", True)]\n')
    assert _literal_verdicts(bad) == ["bad.py:1"]
