import matplotlib

matplotlib.use("Agg")

import pytest  # noqa: E402

_approx = pytest.approx


def _relative_approx(expected, rel=None, abs=None, nan_ok=False):
    """``pytest.approx`` whose absolute tolerance is 0 when only ``rel`` is given.

    The default absolute tolerance (1e-12) would swallow the small SI values this
    package compares (charge products ~1e-12 C^2, forces ~1e-6 N with rel 1e-14), so
    a stated relative tolerance means exactly that; pass ``abs=`` to want both.
    """
    if rel is not None and abs is None:
        abs = 0.0
    return _approx(expected, rel=rel, abs=abs, nan_ok=nan_ok)


pytest.approx = _relative_approx

from coulomb_tether import load_scenario  # noqa: E402


@pytest.fixture(scope="session")
def table41():
    """The Table 4.1 scenario (radial-regulation)."""
    return load_scenario("radial-regulation")


@pytest.fixture
def run_cli(capsys):
    """Run ``ctether`` in-process; return (exit code, stdout, stderr)."""
    from coulomb_tether.cli import main

    def run(*argv):
        try:
            code = main(list(argv))
        except SystemExit as exc:  # argparse usage errors and --help
            code = exc.code
        out = capsys.readouterr()
        return code, out.out, out.err

    return run
