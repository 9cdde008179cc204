"""Scenario field specifications, shared by the loader and the configuration models.

Kept apart from :mod:`coulomb_tether.scenario` so that the physics modules can declare
their keys without importing any TOML or CLI code.

Every numeric field declares its physical range here, in its declaration: the loader
enforces it and ``ctether show --resolved`` prints it, so the two cannot disagree.
"""

import math
from dataclasses import dataclass

#: marker of a required key (no default)
MISSING = object()
_MISSING = MISSING

_PI_MULTIPLES = {0.5: "pi/2", 1.0: "pi", 2.0: "2 pi"}


def format_bound(x):
    """A range bound as text: ``inf``, ``pi/2``, ``1e-15``, ``0.001``, ``1e6``."""
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    for k, text in _PI_MULTIPLES.items():
        if x == k * math.pi:
            return text
        if x == -k * math.pi:
            return "-" + text
    if x == 0 or 1e-3 <= abs(x) < 1e4:
        return f"{x:.6g}"
    mantissa, exponent = f"{x:.5e}".split("e")
    return f"{mantissa.rstrip('0').rstrip('.')}e{int(exponent)}"


@dataclass(frozen=True)
class Field:
    """One scenario key: its kind, default, physical range and documentation.

    Parameters
    ----------
    kind : str
        ``"float"``, ``"int"``, ``"str"``, ``"pair"`` (two floats, craft 1 and 2) or
        ``"bool"``.
    default : object
        The value of an absent key; :data:`MISSING` for a required key, ``None`` for an
        optional key that stays absent.
    check : tuple of str, optional
        Allowed values of a ``"str"`` field.
    unit : str
        SI unit, documentation (``""``: nondimensional).
    doc : str
        One line for ``ctether show``.
    lo, hi : float
        Physical range of a numeric field (each element of a pair). ``hi = inf`` with a
        closed upper bound is the only way a field accepts infinity.
    bounds : str
        ``"[]"``, ``"(]"``, ``"[)"`` or ``"()"``: which ends of the range are included.
    why : str
        Short reason for the range, quoted in the error message.
    """

    kind: str
    default: object = _MISSING
    check: object = None
    unit: str = ""
    doc: str = ""
    lo: float = -math.inf
    hi: float = math.inf
    bounds: str = "[]"
    why: str = ""

    def __post_init__(self):
        # the old check="positive" / "nonnegative" said less than a range: refuse it
        # loudly, so that a field declared the old way cannot slip through unchecked
        if self.check is not None and not isinstance(self.check, tuple):
            raise TypeError(f"Field check={self.check!r}: numeric fields declare lo, hi "
                            "and bounds; check is the tuple of a str field's values")

    @property
    def numeric(self):
        """Whether the field holds numbers (float, int or pair)."""
        return self.kind in ("float", "int", "pair")

    @property
    def has_range(self):
        """Whether a numeric field declares both ends of its range."""
        return not (self.lo == -math.inf and self.hi == math.inf)

    def contains(self, x):
        """Whether the number ``x`` lies in the field's range (NaN never does)."""
        above = x > self.lo if self.bounds[0] == "(" else x >= self.lo
        below = x < self.hi if self.bounds[1] == ")" else x <= self.hi
        return bool(above and below)

    def range_text(self):
        """``"[1e-15, 0.001]"`` followed by the unit, e.g. ``"(0, 1e6] kg"``."""
        text = (f"{self.bounds[0]}{format_bound(self.lo)}, "
                f"{format_bound(self.hi)}{self.bounds[1]}")
        return f"{text} {self.unit}" if self.unit else text

    def comment(self):
        """The ``ctether show --resolved`` comment: range and unit, then the doc."""
        head = self.range_text() if self.numeric else self.unit
        return " - ".join(t for t in (head, self.doc) if t)


def _f(default=_MISSING, lo=-math.inf, hi=math.inf, unit="", doc="", bounds="[]", why=""):
    return Field("float", default, None, unit, doc, lo, hi, bounds, why)


#: bound of every controller gain (tilde, nondimensional): beyond it the closed loop
#: would be a hundred times faster than the orbit, far outside the slow formation
#: control the models describe
GAIN_LIMIT = 1e4


def gain(doc, lo=-GAIN_LIMIT, hi=GAIN_LIMIT, bounds="[]", why="nondimensional gain"):
    """An optional [control] gain (no default: each configuration checks which are given).

    Parameters
    ----------
    doc : str
        Its definition, e.g. ``"stiffness gain C1~ = C1/Omega^2 (Eq. 4.18)"``.
    lo, hi : float
        Range (default +-:data:`GAIN_LIMIT`).
    bounds : str
        Included ends, as :class:`Field`.
    why : str
        Reason quoted by the range error.
    """
    return Field("float", None, None, "", doc, lo, hi, bounds, why)
