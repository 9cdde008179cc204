"""The ``ctether`` command line: a thin layer over the Python API.

Each module in :data:`COMMAND_MODULES` exposes ``register(subparsers)``, adding its
subcommands; a subcommand's handler takes the parsed arguments and returns an exit
code (:data:`EXIT_CODES`, listed in every subcommand's ``--help``). Every error is
one line, ``ctether: error: ...``; warnings raised during a command are printed as
``ctether: warning: ...``, one line each. Bad input (``ValueError``, including
:class:`~coulomb_tether.errors.ScenarioError` and output paths) exits with code 2
before any work; a physical event during a run, or a non-finite result, with code 3.
"""

import argparse
import importlib
import json
import math
import re
import sys
import warnings

from .._version import __version__
from ..errors import PhysicalEvent

COMMAND_MODULES = [
    "core",
    "bangbang",
    "sphere",
    "stability",
    "bound",
    "sweep",
]


#: Exit codes of every ``ctether`` command, with their meaning.
EXIT_CODES = {
    0: "success",
    1: "internal error (a bug: please report it with the command line)",
    2: "bad input: an option, the scenario or an output path is invalid; nothing "
       "is written",
    3: "physical or numerical failure during the computation (collision, non-finite "
       "state or result, integrator failure); nothing is written",
    4: "no solution: the manoeuvre has none (or the solver did not converge), or no "
       "point of the map has one; nothing is written ('bangbang --json' still prints "
       "the reason)",
    5: "the report was written, but one or more of its entries failed (each is shown "
       "on the page)",
    130: "interrupted",
}
EXIT_OK, EXIT_INTERNAL, EXIT_INPUT, EXIT_PHYSICAL, EXIT_NO_SOLUTION, EXIT_REPORT = range(6)

# Codes beyond 0, 1, 2 and 130 that each command can return.
_COMMAND_EXITS = {
    "simulate": (3,), "analyze": (3,), "sphere": (3,), "sphere-map": (3,),
    "bangbang": (3, 4), "bangbang-map": (3, 4), "reproduce": (5,),
}


def _exit_epilog(codes):
    return "exit codes:\n" + "\n".join(f"{c}: {EXIT_CODES[c]}" for c in sorted(codes))


class _Formatter(argparse.HelpFormatter):
    """Help formatter that wraps each line of a text on its own (keeps line breaks)."""

    def _fill_text(self, text, width, indent):
        return "\n".join(super(_Formatter, self)._fill_text(line, width, indent)
                         for line in text.splitlines())


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose usage errors are one line, ``ctether: error: ...``, exit 2.

    It also reads ``-1e-6`` as a number: argparse's own pattern for negative numbers
    misses exponents, so ``--q2 -1e-6`` would be taken for an option.
    """

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _Formatter)
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(
            r"^-(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?$")

    def error(self, message):
        # a subcommand's prog is "ctether NAME": keep NAME inside the one prefix
        command = self.prog.partition(" ")[2]
        text = " ".join(message.split())
        self.exit(EXIT_INPUT, f"ctether: error: {command + ': ' if command else ''}{text}\n")


def build_parser():
    """The full ``ctether`` parser with every registered subcommand."""
    parser = _Parser(
        prog="ctether",
        description="Two-craft Coulomb tether formations: analysis, simulation and "
        "the dissertation's reproduction report. SI units throughout.",
        epilog=_exit_epilog(EXIT_CODES),
    )
    parser.add_argument("--version", action="version", version=f"ctether {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMAND_MODULES:
        importlib.import_module(f"{__name__}.{name}").register(sub)
    for name, p in sub.choices.items():
        p.epilog = _exit_epilog((0, 1, 2, 130, *_COMMAND_EXITS.get(name, ())))
    return parser


class LazyChoices:
    """The ``choices`` of an option, read from ``module.attr`` when argparse first needs them.

    Building the parser registers every subcommand; importing the numerical module
    that owns a vocabulary (:data:`coulomb_tether.screening.SCREENINGS`) would load
    numba for ``ctether --help`` and every other command. argparse iterates the
    choices for help and usage errors, and tests membership when parsing the option;
    it also iterates them while adding an option without a ``metavar``, so an option
    with lazy choices names its values in its help with ``%(choices)s``.
    """

    def __init__(self, module, attr):
        self._where = (module, attr)

    def _names(self):
        module, attr = self._where
        return getattr(importlib.import_module(module, __name__), attr)

    def __contains__(self, value):
        return value in self._names()

    def __iter__(self):
        return iter(self._names())


#: the screening laws (``--screening`` of bangbang and sphere)
SCREENING_CHOICES = LazyChoices("..screening", "SCREENINGS")


def plan_outputs(outputs, inputs=None):
    """Check every output of a command before it does any work (see
    :class:`coulomb_tether.io.OutputPlan`); returns the plan to write them with."""
    from ..io import OutputPlan

    return OutputPlan(outputs, inputs)


class NonFiniteResult(ArithmeticError):
    """A computed result is NaN or infinite (exit code 3)."""


def check_finite(obj, what="result"):
    """Raise :class:`NonFiniteResult` naming the first non-finite number in ``obj``.

    ``obj`` is a JSON-like tree (dicts, lists, tuples, numbers, strings, ``None``);
    ``None`` is a deliberate "no value" (documented where a command uses it).
    """
    def walk(x, where):
        if isinstance(x, dict):
            for k, v in x.items():
                walk(v, f"{where}.{k}" if where else str(k))
        elif isinstance(x, (list, tuple)):
            for i, v in enumerate(x):
                walk(v, f"{where}[{i}]")
        elif isinstance(x, (float, int)) and not isinstance(x, bool):
            if not math.isfinite(x):
                raise NonFiniteResult(
                    f"{what} {where} = {float(x)!r} is not finite: the inputs are beyond "
                    "what double precision represents for this model")

    walk(obj, "")
    return obj


def _plain(x):
    # NumPy scalars and arrays to Python numbers and lists
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if hasattr(x, "tolist") and not isinstance(x, (str, bytes)):
        return _plain(x.tolist())
    return x


def print_json(obj, what="result", indent=None):
    """Print ``obj`` as one strict JSON object (RFC 8259: no NaN or Infinity).

    Every ``--json`` of the CLI goes through here. A non-finite number is an error
    (:class:`NonFiniteResult`, exit code 3) naming the quantity, never a bare ``NaN``.
    """
    obj = check_finite(_plain(obj), what)
    print(json.dumps(obj, allow_nan=False, indent=indent))


def positive(key, value, unit="", allow_inf=False):
    """``float(value)`` if finite and positive (or +inf when allowed), else a one-line
    :class:`~coulomb_tether.errors.ScenarioError` naming the option ``key``."""
    from ..errors import ScenarioError

    value = float(value)
    if not (value > 0 and (math.isfinite(value) or (allow_inf and value == math.inf))):
        what = "must be positive and finite" + (" (or inf)" if allow_inf else "")
        raise ScenarioError(key, what + (f" ({unit})" if unit else ""), value)
    return value


def in_range(key, value, lo, hi, unit, *, magnitude=False):
    """``float(value)`` if ``lo <= value <= hi`` (``|value|`` with ``magnitude``), else
    a one-line :class:`~coulomb_tether.errors.ScenarioError` naming the option ``key``.

    The bounds keep a model inside double precision (no overflow to inf, no underflow
    to zero) for every combination of in-range options.
    """
    from ..errors import ScenarioError

    value = float(value)
    v = abs(value) if magnitude else value
    if not (math.isfinite(value) and lo <= v <= hi):
        what = "magnitude must lie" if magnitude else "must be finite and lie"
        raise ScenarioError(key, f"{what} in [{lo:g}, {hi:g}] {unit}", value)
    return value


def fail(message, code=EXIT_INPUT):
    """Print ``ctether: error: message`` (one line) on stderr and return ``code``."""
    print(f"ctether: error: {' '.join(str(message).split())}", file=sys.stderr)
    return code


class NoSolution(Exception):
    """The problem has no solution, or none was found (exit code 4)."""


def _one_line(exc):
    text = str(exc).splitlines()[0].strip() if str(exc).strip() else ""
    return text or type(exc).__name__


def _run(args):
    """Run a command; return ``(exit code, error line or None)``."""
    from ..io import plain_reason

    try:
        return (args.func(args) or EXIT_OK), None
    except (PhysicalEvent, NonFiniteResult) as exc:
        return EXIT_PHYSICAL, _one_line(exc)
    except NoSolution as exc:
        return EXIT_NO_SOLUTION, _one_line(exc)
    except OSError as exc:  # reading an input: name the file, say why in words
        where = f"'{exc.filename}': " if exc.filename else ""
        return EXIT_INPUT, f"{where}{plain_reason(exc)}"
    except (ValueError, TypeError, ArithmeticError) as exc:
        return EXIT_INPUT, _one_line(exc)
    except KeyboardInterrupt:
        return 130, "interrupted"
    except Exception as exc:  # never a traceback; say that it is ours
        # a ReportError (a RuntimeError) exists only once its module was imported, by
        # the report command: importing it here would load the report's registry
        # (NumPy and every entry) for every command
        report = sys.modules.get("coulomb_tether.report.build")
        if report is not None and isinstance(exc, report.ReportError):
            return EXIT_REPORT, _one_line(exc)
        return EXIT_INTERNAL, (f"internal error ({type(exc).__name__}: {_one_line(exc)}); "
                               "please report it with the command line")


def main(argv=None):
    """Entry point of the ``ctether`` script; returns the exit code.

    Warnings raised while a command runs (NumPy's RuntimeWarning, the API's own) are
    recorded and printed as ``ctether: warning: ...``, one line each and never raw,
    before the error line, if any, so that the error is always the last line.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        code, error = _run(args)
    seen = set()
    for w in caught:
        text = " ".join(str(w.message).split()) or w.category.__name__
        if text not in seen:
            seen.add(text)
            print(f"ctether: warning: {text}", file=sys.stderr)
    if error is not None:
        fail(error, code)
    return code


if __name__ == "__main__":
    sys.exit(main())
