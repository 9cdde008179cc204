"""The registry of the reproduction report.

Each capability contributes *entries*: a function that takes a :class:`Context` and
returns a :class:`Section` (figures, rows of the numbers table, prose, warnings).
Entries register themselves with :func:`entry`; modules holding entries are listed in
``coulomb_tether.report.entries.MODULES``. Adding a capability to the report is one new
entries module and one line in that list.

A row of the numbers table never carries a verdict of its own: it carries an agreement
*rule* (:class:`Digits`, :class:`Rel`, :class:`Abs`, :class:`Within`, :class:`NoneOf`,
:class:`Monotone`, :class:`LineFit`, :class:`SameExpression`) and the numbers the rule
judges, and the verdict and the tolerance text shown in the table come from the rule.
A row without a rule has no reference to compare with ("no comparison").
"""

from dataclasses import dataclass, field
from decimal import Decimal

import numpy as np

_ENTRIES = {}


@dataclass(frozen=True)
class Context:
    """What an entry may know about the build.

    Attributes
    ----------
    full : bool
        Use the dissertation's full resolution (``ctether reproduce --full``).
    """

    full: bool = False


# ---------------------------------------------------------------------------
# Agreement rules
# ---------------------------------------------------------------------------

def _number(value, what):
    """``value`` as a float; booleans are refused so that no verdict can be typed in."""
    if isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{what} = {value!r}: a boolean is a verdict, not a number; "
                        "give the computed number to an agreement rule")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{what} = {value!r}: expected a number") from None


def _array(value, what):
    arr = np.asarray(value)
    if arr.dtype == bool:
        raise TypeError(f"{what}: booleans are verdicts, not numbers; give the computed "
                        "numbers to an agreement rule")
    return arr.astype(float)


def _fmt(x):
    return f"{x:.6g}"


class Rule:
    """Base of the agreement rules: ``judge(expected, value) -> (agrees, tolerance)``."""

    def judge(self, expected, value):  # pragma: no cover - abstract
        raise NotImplementedError


@dataclass(frozen=True)
class Digits(Rule):
    """Agreement to the digits the dissertation quotes: half a unit in the last digit.

    ``expected`` is the quoted text of the number (``"-2.07911"``) or a sequence of such
    texts (coefficients); each computed value must lie within half a unit of the last
    quoted digit of its quote.
    """

    unit: str = ""

    def judge(self, expected, value):
        quotes = [expected] if isinstance(expected, str) else (
            list(expected) if isinstance(expected, (list, tuple)) else [expected])
        if not all(isinstance(q, str) for q in quotes):
            raise TypeError(f"Digits: expected {expected!r} must be the quoted text")
        values = np.atleast_1d(_array(value, "value"))
        if len(values) != len(quotes):
            raise ValueError(f"Digits: {len(values)} values for {len(quotes)} quotes")
        halves = []
        ok = True
        for q, v in zip(quotes, values):
            d = Decimal(q.strip())
            half = 0.5 * 10.0 ** d.as_tuple().exponent
            halves.append(half)
            # a relative 1e-12 for the binary representation of the quoted decimal
            ok &= bool(abs(v - float(d)) <= half * (1 + 1e-12))
        unit = f" {self.unit}" if self.unit else ""
        if len(set(halves)) == 1:
            tol = f"+-{halves[0]:g}{unit} (half a unit in the last quoted digit)"
        else:
            tol = "half a unit in each last quoted digit (+-" + ", ".join(
                f"{h:g}" for h in halves) + f"){unit}"
        return ok, tol


@dataclass(frozen=True)
class Rel(Rule):
    """``|value - expected| <= rtol |expected|``."""

    rtol: float
    why: str = ""

    def judge(self, expected, value):
        e, v = _number(expected, "expected"), _number(value, "value")
        ok = bool(abs(v - e) <= self.rtol * abs(e))
        return ok, f"rel. {self.rtol:.3g}" + (f" ({self.why})" if self.why else "")


@dataclass(frozen=True)
class Abs(Rule):
    """``|value - expected| <= atol`` (in ``unit``)."""

    atol: float
    unit: str = ""
    why: str = ""

    def judge(self, expected, value):
        e, v = _number(expected, "expected"), _number(value, "value")
        ok = bool(abs(v - e) <= self.atol)
        unit = f" {self.unit}" if self.unit else ""
        return ok, f"+-{self.atol:.3g}{unit}" + (f" ({self.why})" if self.why else "")


@dataclass(frozen=True)
class Within(Rule):
    """``lo <= value <= hi`` (either bound may be None); ``expected`` is not used."""

    lo: float | None = None
    hi: float | None = None
    unit: str = ""
    why: str = ""

    def __post_init__(self):
        if self.lo is None and self.hi is None:
            raise ValueError("Within: give lo, hi or both")

    def judge(self, expected, value):
        v = _number(value, "value")
        ok = (self.lo is None or v >= self.lo) and (self.hi is None or v <= self.hi)
        unit = f" {self.unit}" if self.unit else ""
        if self.lo is None:
            tol = f"<= {_fmt(self.hi)}{unit}"
        elif self.hi is None:
            tol = f">= {_fmt(self.lo)}{unit}"
        else:
            tol = f"in [{_fmt(self.lo)}, {_fmt(self.hi)}]{unit}"
        return bool(ok), tol + (f" ({self.why})" if self.why else "")


@dataclass(frozen=True)
class NoneOf(Rule):
    """A count of counter-examples (mismatches, stable points) must be zero.

    ``value`` is the count found among ``total`` checked cases of ``what``.
    """

    total: int
    what: str

    def judge(self, expected, value):
        n = _number(value, "value")
        if n != int(n) or n < 0:
            raise ValueError(f"NoneOf: value {value!r} is not a count")
        return bool(n == 0), f"0 of {self.total} {self.what}"


@dataclass(frozen=True)
class Monotone(Rule):
    """Every step of the computed series has the stated sign.

    ``value`` is an array; with ``axis`` the steps are taken along that axis of a
    2-D array (every line must be monotone).
    """

    direction: str  # "increasing" or "decreasing"
    axis: int = -1
    what: str = ""

    def __post_init__(self):
        if self.direction not in ("increasing", "decreasing"):
            raise ValueError(f"Monotone: direction {self.direction!r} is not "
                             "'increasing' or 'decreasing'")

    def judge(self, expected, value):
        arr = _array(value, "value")
        steps = np.diff(arr, axis=self.axis)
        ok = bool(np.all(steps > 0) if self.direction == "increasing" else np.all(steps < 0))
        return ok, (f"strictly {self.direction} at all {steps.size} steps"
                    + (f" {self.what}" if self.what else ""))


@dataclass(frozen=True)
class LineFit(Rule):
    """"Linear": ``max |y - line| / max |y| <= rdev`` for the least-squares line.

    ``value`` is the pair ``(x, y)``; the deviation is measured against the plotted
    range of y, as a reader judges a curve.
    """

    rdev: float
    what: str = ""

    def judge(self, expected, value):
        x, y = (_array(v, "value") for v in value)
        coef = np.polyfit(x, y, 1)
        dev = float(np.max(np.abs(np.polyval(coef, x) - y)) / np.max(np.abs(y)))
        return bool(dev <= self.rdev), (
            f"max deviation from a line fit <= {self.rdev:.3g} of max |y|"
            + (f" {self.what}" if self.what else "") + f" (found {dev:.3g})")


@dataclass(frozen=True)
class SameExpression(Rule):
    """Symbolic identity: ``expand(value - expected) == 0`` (sympy expressions)."""

    def judge(self, expected, value):
        import sympy

        if isinstance(expected, bool) or isinstance(value, bool):
            raise TypeError("SameExpression: booleans are verdicts, not expressions")
        return bool(sympy.expand(value - expected) == 0), "exact (difference expands to 0)"


# ---------------------------------------------------------------------------
# Rows, figures, sections
# ---------------------------------------------------------------------------

@dataclass(frozen=True)
class Row:
    """One row of the numbers table.

    quantity | dissertation | computed | agreement | tolerance | note. The verdict is
    never given: ``rule.judge(expected, value)`` decides it from the numbers, and a row
    without a rule reads "no comparison".

    Parameters
    ----------
    quantity, dissertation, computed : str
        Texts of the table.
    rule : Rule, optional
        How ``value`` is compared with ``expected``.
    expected : object
        The dissertation's number as the rule takes it (a quoted text for
        :class:`Digits`, a number, a sympy expression; None for claims judged from
        the data alone).
    value : object
        The computed number(s) the rule judges.
    note : str
    """

    quantity: str
    dissertation: str
    computed: str
    rule: Rule | None = None
    expected: object = None
    value: object = None
    note: str = ""
    agrees: bool | None = field(init=False, default=None)
    tolerance: str = field(init=False, default="")

    def __post_init__(self):
        for name in ("quantity", "dissertation", "computed", "note"):
            if not isinstance(getattr(self, name), str):
                raise TypeError(f"Row.{name} = {getattr(self, name)!r}: expected text "
                                "(a verdict comes from a rule, never from the row)")
        for name in ("expected", "value"):
            if isinstance(getattr(self, name), (bool, np.bool_)):
                raise TypeError(f"Row {self.quantity!r}: {name} = "
                                f"{getattr(self, name)!r} is a verdict, not a number")
        if self.rule is None:
            if self.expected is not None or self.value is not None:
                raise ValueError(f"Row {self.quantity!r}: numbers without a rule")
            return
        if not isinstance(self.rule, Rule):
            raise TypeError(f"Row {self.quantity!r}: rule = {self.rule!r} is not an "
                            "agreement rule")
        if self.value is None:
            raise ValueError(f"Row {self.quantity!r}: a rule needs the computed value")
        agrees, tolerance = self.rule.judge(self.expected, self.value)
        object.__setattr__(self, "agrees", bool(agrees))
        object.__setattr__(self, "tolerance", tolerance)

    @property
    def verdict(self):
        """``"agrees"``, ``"disagrees"`` or ``"no comparison"``."""
        if self.rule is None:
            return "no comparison"
        return "agrees" if self.agrees else "disagrees"


def spectral_abscissa(coeffs):
    """Largest real part of the roots of a polynomial (coefficients, highest first)."""
    return float(np.max(np.roots(np.asarray(coeffs, dtype=float)).real))


@dataclass(frozen=True)
class Figure:
    """A matplotlib figure with the dissertation's label (e.g. ``"Fig. 4.4"``)."""

    label: str
    caption: str
    figure: object  # matplotlib.figure.Figure


@dataclass
class Section:
    """What one entry contributes to the report."""

    figures: list = field(default_factory=list)
    rows: list = field(default_factory=list)
    text: str = ""  # HTML paragraphs
    warnings: list = field(default_factory=list)


@dataclass(frozen=True)
class Entry:
    key: str
    title: str
    chapter: int
    order: float
    build: object


def entry(key, *, title, chapter, order=0.0):
    """Register ``build(ctx) -> Section`` as report entry ``key``.

    Parameters
    ----------
    key : str
        Unique identifier, e.g. ``"fig-4.4"``.
    title : str
        Heading shown in the report.
    chapter : int
        Dissertation chapter; entries are ordered by (chapter, order).
    order : float
        Position within the chapter.
    """

    def decorator(build):
        if key in _ENTRIES:
            raise ValueError(f"report entry {key!r} registered twice")
        _ENTRIES[key] = Entry(key, title, chapter, order, build)
        return build

    return decorator


def entries():
    """All registered entries, in report order."""
    from . import entries as _modules  # noqa: F401  (imports register the entries)

    _modules.load_all()
    return sorted(_ENTRIES.values(), key=lambda e: (e.chapter, e.order, e.key))
