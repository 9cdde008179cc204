import matplotlib

matplotlib.use("Agg")

import pytest  # noqa: E402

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
