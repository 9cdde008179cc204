"""The registry of the reproduction report.

Each capability contributes *entries*: a function that takes a :class:`Context` and
returns a :class:`Section` (figures, rows of the numbers table, prose, warnings).
Entries register themselves with :func:`entry`; modules holding entries are listed in
``coulomb_tether.report.entries.MODULES``. Adding a capability to the report is one new
entries module and one line in that list.
"""

from dataclasses import dataclass, field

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


@dataclass(frozen=True)
class Row:
    """One row of the numbers table: quantity | dissertation | computed | agreement.

    ``agrees`` is True, False, or None where the comparison is qualitative.
    """

    quantity: str
    dissertation: str
    computed: str
    agrees: bool | None
    note: str = ""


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
