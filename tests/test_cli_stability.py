"""``ctether stability``: JSON keys, the figure, bad input."""

import json

from coulomb_tether.configurations import get_configuration
from coulomb_tether.stability import reconfiguration as rc


def test_stability_json_keys(run_cli):
    code, out, err = run_cli("stability", "radial-regulation", "--json")
    assert code == 0, err
    d = json.loads(out)
    assert set(d) == {"hurwitz_k", "rosenbrock_k", "profile_k", "certified"}
    g = get_configuration("radial").gains({"C1": 12.0, "C2": 3.94907584125704})
    assert d["hurwitz_k"] == [rc.hurwitz_interval(get_configuration("radial"), g)[0], None]
    assert d["profile_k"] == [0.0, 0.0] and d["certified"] is True
    lo, hi = d["rosenbrock_k"]
    assert lo < 0.0 < hi


def test_stability_text_and_plot(run_cli, tmp_path):
    png = tmp_path / "b.png"
    code, out, err = run_cli("stability", "along-track-regulation", "--plot", str(png))
    assert code == 0, err
    assert "Rosenbrock k" in out and "certified" in out and "1/rad" in out
    assert png.stat().st_size > 1000


def test_stability_bad_input(run_cli, tmp_path):
    for argv in (("nope",), ("radial-regulation", "--set", "control.C1=oops"),
                 ("freespace-equal-mass",),
                 ("radial-regulation", "--plot", str(tmp_path / "b.txt"))):
        code, out, err = run_cli("stability", *argv)
        assert code == 2, argv
        assert out == "" and len(err.strip().splitlines()) == 1 and "error" in err
    assert list(tmp_path.iterdir()) == []


def test_stability_help_states_units_and_exit_codes(run_cli):
    code, out, _ = run_cli("stability", "--help")
    assert code == 0 and "1/rad" in out and "exit codes" in out and "2: bad input" in out


def test_analyze_json_carries_the_certificate(run_cli):
    code, out, _ = run_cli("analyze", "orbit-normal-regulation", "--json")
    assert code == 0
    d = json.loads(out)
    assert {"hurwitz_k", "rosenbrock_k", "profile_k", "certified"} <= set(d)
