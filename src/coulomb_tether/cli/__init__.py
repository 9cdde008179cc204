"""The ``ctether`` command line: a thin layer over the Python API.

Each module in :data:`COMMAND_MODULES` exposes ``register(subparsers)``, adding its
subcommands; a subcommand's handler takes the parsed arguments and returns an exit
code. Bad input (``ValueError``, including :class:`~coulomb_tether.errors.ScenarioError`)
prints one line and exits with code 2; a physical event during a run exits with code 3.
"""

import argparse
import importlib
import math
import re
import sys

from .._version import __version__
from ..errors import PhysicalEvent

COMMAND_MODULES = [
    "core",
    "bangbang",
    "sphere",
]


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose usage errors are one line, exit code 2.

    It also reads ``-1e-6`` as a number: argparse's own pattern for negative numbers
    misses exponents, so ``--q2 -1e-6`` would be taken for an option.
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(
            r"^-(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?$")

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser():
    """The full ``ctether`` parser with every registered subcommand."""
    parser = _Parser(
        prog="ctether",
        description="Two-craft Coulomb tether formations: analysis, simulation and "
        "the dissertation's reproduction report. SI units throughout.",
    )
    parser.add_argument("--version", action="version", version=f"ctether {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMAND_MODULES:
        importlib.import_module(f"{__name__}.{name}").register(sub)
    return parser


def check_figure_path(path, option="--plot"):
    """Raise a one-line error naming ``option`` unless matplotlib can write ``path``.

    Called before a command does any work, so that a bad figure path never leaves
    another output (the dataset) written behind it.
    """
    if path is None:
        return
    from pathlib import Path

    from matplotlib.figure import Figure

    suffix = Path(path).suffix.lstrip(".").lower()
    supported = Figure().canvas.get_supported_filetypes()
    if suffix not in supported:
        from ..errors import ScenarioError

        raise ScenarioError(option, "unsupported figure format; use one of "
                            + ", ".join(sorted(supported)), str(path))
    if Path(path).is_dir():
        from ..errors import ScenarioError

        raise ScenarioError(option, "is a folder, expected a file name", str(path))


def positive(key, value, unit="", allow_inf=False):
    """``float(value)`` if finite and positive (or +inf when allowed), else a one-line
    :class:`~coulomb_tether.errors.ScenarioError` naming the option ``key``."""
    from ..errors import ScenarioError

    value = float(value)
    if not (value > 0 and (math.isfinite(value) or (allow_inf and value == math.inf))):
        what = "must be positive and finite" + (" (or inf)" if allow_inf else "")
        raise ScenarioError(key, what + (f" ({unit})" if unit else ""), value)
    return value


def fail(message, code=2):
    """Print ``ctether: error: message`` on stderr and return ``code``."""
    print(f"ctether: error: {message}", file=sys.stderr)
    return code


def main(argv=None):
    """Entry point of the ``ctether`` script; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args) or 0
    except PhysicalEvent as exc:
        return fail(str(exc), code=3)
    except (ValueError, TypeError, OSError, ArithmeticError) as exc:
        return fail(str(exc).splitlines()[0] if str(exc) else type(exc).__name__)
    except KeyboardInterrupt:
        return fail("interrupted", code=130)


if __name__ == "__main__":
    sys.exit(main())
