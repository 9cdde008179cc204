"""Scenario field specifications, shared by the loader and the configuration models.

Kept apart from :mod:`coulomb_tether.scenario` so that the physics modules can declare
their keys without importing any TOML or CLI code.
"""

from dataclasses import dataclass

#: marker of a required key (no default)
MISSING = object()
_MISSING = MISSING


@dataclass(frozen=True)
class Field:
    """One scenario key: its kind, default and check.

    ``kind`` is one of ``"float"``, ``"int"``, ``"str"``, ``"pair"`` (two floats),
    ``"bool"``. ``check`` is ``None``, ``"positive"``, ``"nonnegative"`` or a tuple of
    allowed strings. ``unit`` is documentation, shown by ``ctether show``.
    """

    kind: str
    default: object = _MISSING
    check: object = None
    unit: str = ""
    doc: str = ""


def _f(default=_MISSING, check=None, unit="", doc=""):
    return Field("float", default, check, unit, doc)
