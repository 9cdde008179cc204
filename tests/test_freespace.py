"""Chapter 3: free-space bang-bang reconfiguration (coulomb_tether.freespace)."""

import inspect
import json
import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq
from scipy.special import exp1

from coulomb_tether import freespace as fs
from coulomb_tether.constants import K_C
from coulomb_tether.errors import ScenarioError
from coulomb_tether.freespace.force import force_shape, force_shape_slope, relative_motion
from coulomb_tether.screening import SCREENINGS, debye_factor

EQUAL = dict(m1=50.0, m2=50.0, r1=0.5, r2=0.5)  # Table 3.1
GLUON = dict(m1=50.0, m2=1000.0, r1=0.5, r2=10.0)
HOUR = 3600.0


# --- the dissertation's quoted numbers ------------------------------------------------


def test_section_3_4_two_to_twelve_metres_in_four_hours():
    """Section 3.4: 2 m -> 12 m in 4 h with lambda_d = 100 m needs about 10^3.5 V."""
    sol = fs.solve_bangbang(2.0, 12.0, 4 * HOUR, debye_length=100.0, **EQUAL)
    assert sol.converged, sol.message
    assert math.log10(sol.voltage) == pytest.approx(3.5, abs=0.05)
    assert 0 < sol.switch_time < 2 * HOUR  # the switch comes early for a large increase


def test_fig_3_5a_switch_time_tends_to_half_the_manoeuvre_time():
    """Fig. 3.5(a): gluon-deputy, 1 h from 15 m: t0 -> 0.5 h for small increments and
    decreases with the final separation."""
    d1 = 15.0 + np.array([1e-4, 1e-2, 1.0, 5.0, 15.0, 25.0])
    t0 = [fs.solve_bangbang(15.0, x, HOUR, debye_length=100.0, **GLUON).switch_time
          for x in d1]
    assert t0[0] / HOUR == pytest.approx(0.5, abs=1e-4)
    assert np.all(np.diff(t0) < 0)
    assert t0[-1] < 0.2 * HOUR


def test_table_3_1_scenarios():
    import tomllib
    from importlib import resources

    base = resources.files("coulomb_tether") / "scenarios"
    eq = fs.problem_from_dict(tomllib.loads((base / "freespace-equal-mass.toml").read_text()))
    gd = fs.problem_from_dict(tomllib.loads((base / "freespace-gluon-deputy.toml")
                                            .read_text()))
    assert (eq.m1, eq.m2, eq.r1, eq.r2, eq.d0) == (50.0, 50.0, 0.5, 0.5, 2.0)
    assert (gd.m1, gd.m2, gd.r1, gd.r2, gd.d0) == (50.0, 1000.0, 0.5, 10.0, 15.0)
    assert eq.solve().converged and gd.solve().converged
    assert eq.screening == "dissertation"
    data = tomllib.loads((base / "freespace-equal-mass.toml").read_text())
    data["freespace"]["screening"] = "yukawa"
    assert fs.problem_from_dict(data).screening == "yukawa"
    data["freespace"]["screening"] = "debye-factor"
    with pytest.raises(ScenarioError, match="freespace.screening"):
        fs.problem_from_dict(data)


# --- closed forms and independent computations -----------------------------------------


def _vacuum_times(d0, d1, a_coef):
    """Radial Kepler-type closed forms for a 1/d potential (lambda_d -> inf)."""
    ds = 2 * d0 * d1 / (d0 + d1)
    y, z = ds / d0, ds / d1
    t1 = math.sqrt(d0**3 / (2 * a_coef)) * (math.sqrt(y * (y - 1)) + math.acosh(math.sqrt(y)))
    t2 = math.sqrt(d1**3 / (2 * a_coef)) * (math.sqrt(z * (1 - z)) + math.acos(math.sqrt(z)))
    return ds, t1, t2


@pytest.mark.parametrize("d0,d1,params", [(2.0, 12.0, EQUAL), (15.0, 40.0, GLUON),
                                          (2.0, 300.0, EQUAL)])
def test_vacuum_matches_closed_form(d0, d1, params):
    sol = fs.solve_bangbang(d0, d1, 4 * HOUR, debye_length=math.inf, **params)
    mu = params["m1"] * params["m2"] / (params["m1"] + params["m2"])
    a_coef = params["r1"] * params["r2"] * sol.voltage**2 / (K_C * mu)
    ds, t1, t2 = _vacuum_times(d0, d1, a_coef)
    assert sol.switch_separation == pytest.approx(ds, rel=1e-14)
    assert sol.switch_time == pytest.approx(t1, rel=1e-12)
    assert t1 + t2 == pytest.approx(4 * HOUR, rel=1e-12)


def _potential(lam, screening):
    """Closed forms of P(d) = int_d^inf S(s/l)/s^2 ds: exp(-d/l)/d - E1(d/l)/l for
    S = exp(-x), the Yukawa potential exp(-d/l)/d for S = (1 + x) exp(-x)."""
    if screening == "yukawa":
        return lambda d: math.exp(-d / lam) / d
    return lambda d: math.exp(-d / lam) / d - exp1(d / lam) / lam


def _reference_by_quad(d0, d1, T, lam, m1, m2, r1, r2, screening="dissertation"):
    """Independent: closed-form P(d), brentq and adaptive quad."""
    P = _potential(lam, screening)

    ds = brentq(lambda s: P(d0) + P(d1) - 2 * P(s), d0, d1, xtol=1e-14, rtol=1e-15)

    def phase(a, b, start_at_a):
        # d = a + (b - a) sin^2(th) removes the 1/sqrt singularity at the rest point
        def g(th):
            d = a + (b - a) * math.sin(th) ** 2
            dp = P(a) - P(d) if start_at_a else P(d) - P(b)
            return 2 * (b - a) * math.sin(th) * math.cos(th) / math.sqrt(dp)
        return quad(g, 1e-9, math.pi / 2 - 1e-9, epsabs=0, epsrel=1e-12, limit=200)[0]

    i1, i2 = phase(d0, ds, True), phase(ds, d1, False)
    mu = m1 * m2 / (m1 + m2)
    a_coef = 0.5 * ((i1 + i2) / T) ** 2
    return math.sqrt(a_coef * K_C * mu / (r1 * r2)), T * i1 / (i1 + i2), ds


@pytest.mark.parametrize("d0,d1,lam,params,screening", [
    (2.0, 12.0, 100.0, EQUAL, "dissertation"), (15.0, 60.0, 50.0, GLUON, "dissertation"),
    (2.0, 40.0, 10.0, EQUAL, "dissertation"), (2.0, 40.0, 10.0, EQUAL, "yukawa"),
    (15.0, 60.0, 50.0, GLUON, "yukawa")])
def test_screened_matches_independent_quadrature(d0, d1, lam, params, screening):
    sol = fs.solve_bangbang(d0, d1, 6 * HOUR, debye_length=lam, screening=screening,
                            **params)
    v, t0, ds = _reference_by_quad(d0, d1, 6 * HOUR, lam, **params, screening=screening)
    assert sol.switch_separation == pytest.approx(ds, rel=1e-12)
    assert sol.voltage == pytest.approx(v, rel=1e-7)  # limited by the reference's quad
    assert sol.switch_time == pytest.approx(t0, rel=1e-7)


def test_voltage_scales_inversely_with_time_exactly():
    """A ~ t_max^-2 in Eq. 3.8 at fixed geometry, so V t_max and t0 / t_max are constant."""
    ds = fs.voltage_map(2.0, np.linspace(HOUR, 24 * HOUR, 7), d1=[3.0, 12.0, 25.0])
    vt = ds.voltage * ds.duration
    np.testing.assert_allclose(vt / vt.isel(duration=0), 1.0, rtol=1e-13)
    frac = ds.switch_time / ds.duration
    np.testing.assert_allclose(frac / frac.isel(duration=0), 1.0, rtol=1e-13)


def test_initial_guess_is_exact_for_small_increments():
    """The dimensionally corrected Eq. 3.11 becomes exact as d1 -> d0."""
    sol = fs.solve_bangbang(15.0, 15.0015, HOUR, debye_length=100.0, **GLUON)
    v, t0 = fs.initial_guess(15.0, 15.0015, HOUR, debye_length=100.0, **GLUON)
    assert v / sol.voltage == pytest.approx(1.0, abs=1e-3)
    assert t0 / sol.switch_time == pytest.approx(1.0, abs=1e-3)


@pytest.mark.parametrize("screening", SCREENINGS)
def test_force_law_is_the_screened_coulomb_law(screening):
    """Every free-space use of the force (the equation of motion, the quadrature's
    potential, the replayed force) is the vacuum law times screening.debye_factor."""
    lam, v, mu = 7.0, 3000.0, 25.0
    d = np.array([1.5, 4.0, 7.0, 20.0, 60.0])
    q = 0.5 * v / K_C
    coulomb = K_C * q * q / d**2 * debye_factor(d, lam, screening)
    a_coef = 0.25 * v**2 / (K_C * mu)
    acc = [relative_motion(0.0, [x, 0.0], a_coef, 1 / lam, screening == "yukawa")[1]
           for x in d]
    np.testing.assert_allclose(mu * np.array(acc), coulomb, rtol=1e-15)
    # the potential difference of the quadrature against the closed form
    P = _potential(lam, screening)
    sol = fs.solve_bangbang(2.0, 40.0, HOUR, debye_length=lam, screening=screening)
    assert P(2.0) - P(sol.switch_separation) == pytest.approx(
        P(sol.switch_separation) - P(40.0), rel=1e-13)
    h = fs.replay(2.0, v, 100.0, 200.0, debye_length=lam, screening=screening, n_points=5)
    dd = h.d.values
    np.testing.assert_allclose(
        h.force, np.sign(h.voltage) * K_C * q * q / dd**2 * debye_factor(dd, lam, screening),
        rtol=1e-15)


@pytest.mark.parametrize("screening", SCREENINGS)
def test_force_slope_is_the_derivative(screening):
    """The shooting sensitivities use f'(d): against a central difference of f."""
    yuk = screening == "yukawa"
    for d, inv_lam in ((2.0, 0.01), (12.0, 0.1), (30.0, 0.2), (5.0, 0.0)):
        h = 1e-3 * d
        f1, f2 = (force_shape(d + h, inv_lam, yuk) - force_shape(d - h, inv_lam, yuk),
                  force_shape(d + 2 * h, inv_lam, yuk) - force_shape(d - 2 * h, inv_lam, yuk))
        fd = (8 * f1 - f2) / (12 * h)  # fourth order
        f, fp = force_shape_slope(d, inv_lam, yuk)
        assert f == force_shape(d, inv_lam, yuk)
        assert fp == pytest.approx(fd, rel=1e-9, abs=0)


# --- two solvers and an ODE replay ----------------------------------------------------

CASES = [
    (2.0, 3.0, 0.1 * 86400, 100.0, EQUAL, "dissertation"),
    (2.0, 12.0, 4 * HOUR, 100.0, EQUAL, "dissertation"),
    (2.0, 20.0, 12 * HOUR, 50.0, EQUAL, "dissertation"),
    (15.0, 25.0, HOUR, 100.0, GLUON, "dissertation"),
    (30.0, 40.0, 2 * HOUR, 50.0, GLUON, "yukawa"),
]


@pytest.mark.parametrize("d0,d1,T,lam,params,screening", CASES)
def test_solvers_agree_and_replay_lands_at_rest(d0, d1, T, lam, params, screening):
    kw = dict(debye_length=lam, screening=screening, **params)
    a = fs.solve_bangbang(d0, d1, T, method="semi-analytic", **kw)
    b = fs.solve_bangbang(d0, d1, T, method="shooting", **kw)
    assert a.converged and b.converged, (a.message, b.message)
    assert b.voltage == pytest.approx(a.voltage, rel=1e-8)
    assert b.switch_time == pytest.approx(a.switch_time, rel=1e-8)
    h = fs.replay(d0, a.voltage, a.switch_time, T, rtol=1e-12, **kw)
    assert float(h.d[-1]) == pytest.approx(d1, rel=1e-9)
    assert abs(float(h.d_dot[-1])) * T < 1e-8 * (d1 - d0)
    # the speed peaks at the switch, at the switch separation
    i = int(np.argmin(abs(h.time.values - a.switch_time)))
    assert float(h.d[i]) == pytest.approx(a.switch_separation, rel=1e-9)
    assert int(np.argmax(h.d_dot.values)) == i
    # Eq. 3.3: centre of mass fixed
    np.testing.assert_allclose(params["m1"] * h.x1 + params["m2"] * h.x2, 0.0,
                               atol=1e-12 * d1 * params["m2"])


def test_no_solution_is_explained():
    c = fs.solve_bangbang(5.0, 3.0, HOUR)
    assert not c.converged and "d1 < d0" in c.message and math.isnan(c.voltage)
    assert "d1 == d0" in fs.solve_bangbang(3.0, 3.0, HOUR).message
    assert "overlap" in fs.solve_bangbang(0.9, 3.0, HOUR).message
    assert not fs.solve_bangbang(5.0, 3.0, HOUR, method="shooting").converged
    assert fs.solve_bangbang(5.0, 3.0, HOUR).to_dict()["voltage"] is None
    with pytest.raises(ValueError, match="m1"):
        fs.solve_bangbang(2.0, 3.0, HOUR, m1=-1.0)
    with pytest.raises(ValueError, match="screening"):
        fs.solve_bangbang(2.0, 3.0, HOUR, screening="debye-factor")
    # no shooting where the voltage is not representable
    over = fs.solve_bangbang(2.0, 1e5, HOUR, debye_length=100.0, method="shooting")
    assert not over.converged and "underflows" in over.message


# --- maps -----------------------------------------------------------------------------


def test_map_has_no_failures_and_units():
    ds = fs.voltage_map(2.0, np.linspace(HOUR, 24 * HOUR, 100),
                        d1=np.linspace(2.5, 30.0, 100), debye_length=50.0)
    assert ds.attrs["n_failed"] == 0 and int(ds.converged.sum()) == 10_000
    assert ds.voltage.attrs["units"] == "V" and ds.duration.attrs["units"] == "s"
    assert np.all(np.diff(ds.voltage.values, axis=1) > 0)  # farther costs more
    assert np.all(np.diff(ds.voltage.values, axis=0) < 0)  # longer costs less
    # stronger screening needs more voltage
    ds100 = fs.voltage_map(2.0, [4 * HOUR], d1=[10.0, 20.0], debye_length=100.0)
    ds50 = fs.voltage_map(2.0, [4 * HOUR], d1=[10.0, 20.0], debye_length=50.0)
    assert np.all(ds50.voltage.values > ds100.voltage.values)


def test_shooting_map_matches_semi_analytic():
    kw = dict(duration=[HOUR, 6 * HOUR], increment=10.0, debye_length=50.0, **GLUON)
    d0 = [15.0, 30.0, 45.0]
    a = fs.voltage_map(d0, method="semi-analytic", **kw)
    b = fs.voltage_map(d0, method="shooting", **kw)
    assert a.attrs["n_failed"] == 0 and b.attrs["n_failed"] == 0
    np.testing.assert_allclose(b.voltage, a.voltage, rtol=1e-8)
    np.testing.assert_allclose(b.switch_time, a.switch_time, rtol=1e-8)


# --- CLI ------------------------------------------------------------------------------


@pytest.fixture
def cli(monkeypatch):
    from coulomb_tether import cli as cli_mod

    monkeypatch.setattr(cli_mod, "COMMAND_MODULES", ["bangbang"])
    return cli_mod


def test_cli_bangbang_json(cli, capsys):
    rc = cli.main(["bangbang", "--d0", "2", "--d1", "12", "--time", "4h", "--debye", "100",
                   "--json"])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and out["converged"] is True
    assert math.log10(out["voltage"]) == pytest.approx(3.5, abs=0.05)
    ref = fs.solve_bangbang(2.0, 12.0, 14400.0, debye_length=100.0)
    assert out["voltage"] == ref.voltage and out["switch_time"] == ref.switch_time


def test_cli_time_suffixes(cli, capsys):
    vals = []
    for t in ("14400", "14400s", "240min", "4h", "0.1666666666666666667d"):
        assert cli.main(["bangbang", "--d1", "5", "--time", t, "--json"]) == 0
        vals.append(json.loads(capsys.readouterr().out)["voltage"])
    np.testing.assert_allclose(vals, vals[0], rtol=1e-12)


@pytest.mark.parametrize("argv,key", [
    (["--d0", "2", "--d1", "2", "--time", "4h"], "--d1"),
    (["--d0", "nan", "--d1", "5", "--time", "4h"], "--d0"),
    (["--d0", "2", "--d1", "5", "--time=-4h"], "--time"),
    (["--d0", "2", "--d1", "5", "--time", "4 fortnights"], "--time"),
    (["--d0", "2", "--d1", "5", "--time", "4h", "--m1", "0"], "--m1"),
    (["--d0", "0.5", "--d1", "5", "--time", "4h"], "--d0"),
    (["--d0", "2", "--d1", "inf", "--time", "4h"], "--d1"),
])
def test_cli_bad_input_is_one_line_exit_2(cli, capsys, argv, key):
    assert cli.main(["bangbang", *argv]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and key in err and "Traceback" not in err


def test_cli_contraction_has_no_solution(cli, capsys):
    # exit 4: no solution exists (documented in --help), said in one stderr line
    assert cli.main(["bangbang", "--d0", "5", "--d1", "3", "--time", "1h"]) == 4
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no solution" in err[0] and "d1 < d0" in err[0]


def test_cli_map_writes_dataset_and_figure(cli, capsys, tmp_path):
    import xarray as xr

    out, png = tmp_path / "m.nc", tmp_path / "m.png"
    rc = cli.main(["bangbang-map", "--d0", "15", "50", "--increment", "10", "--m2", "1000",
                   "--r2", "10", "--n", "12", "8", "--time", "1h", "1d", "--out", str(out),
                   "--plot", str(png)])
    assert rc == 0 and png.stat().st_size > 1000
    with xr.open_dataset(out) as ds:
        assert ds.voltage.shape == (8, 12) and ds.voltage.attrs["units"] == "V"
        assert ds.attrs["n_failed"] == 0 and "coulomb_tether_version" in ds.attrs
        assert float(ds.duration[-1]) == 86400.0
        ref = fs.solve_bangbang(15.0, 25.0, 3600.0, **GLUON)
        assert float(ds.voltage[0, 0]) == pytest.approx(ref.voltage, rel=1e-14)


# --- figures and docs -----------------------------------------------------------------


def test_figures_draw_headless():
    import matplotlib.pyplot as plt

    from coulomb_tether.figures import freespace as figs

    sol = fs.solve_bangbang(2.0, 3.0, 0.5 * 86400)
    h = fs.replay(2.0, sol.voltage, sol.switch_time, 0.5 * 86400, n_points=50)
    fig, axs = plt.subplots(1, 4)
    for ax, var in zip(axs[:3], ("voltage", "force", "x1")):
        figs.plot_histories([h], var, ax=ax, labels=["0.5 d"])
        assert ax.get_xlabel() == "time (h)" and "(" in ax.get_ylabel()
    m = fs.voltage_map(2.0, [HOUR, 2 * HOUR, 3 * HOUR], d1=[3.0, 4.0, 5.0])
    figs.plot_voltage_map(m, ax=axs[3], failed=m)
    assert "(m)" in axs[3].get_xlabel() and "(h)" in axs[3].get_ylabel()
    plt.close(fig)


def test_public_functions_document_parameters_with_units():
    for name in ("solve_bangbang", "voltage_map", "replay", "initial_guess",
                 "problem_from_dict"):
        func = getattr(fs, name)
        doc = inspect.getdoc(func)
        for p in inspect.signature(func).parameters:
            assert p in doc, f"{name}: parameter {p} undocumented"
    assert "SI units" in fs.__doc__


def test_report_entries_build_and_agree():
    import importlib

    import matplotlib.pyplot as plt

    from coulomb_tether.report.registry import _ENTRIES, Context

    importlib.import_module("coulomb_tether.report.entries.freespace")
    for key in ("fig-3.3", "fig-3.5", "fig-3.6", "fig-3.7", "fig-3.8"):
        section = _ENTRIES[key].build(Context(full=False))
        assert [f.label for f in section.figures] == [key.replace("fig-", "Fig. ")]
        for row in section.rows:
            if "unconverged" in row.quantity or "relative difference" in row.quantity or \
                    "10^3.5" in row.dissertation:
                assert row.agrees is True, row
        for f in section.figures:
            plt.close(f.figure)


def test_strong_screening_and_large_ratios_still_converge():
    """Outside the dissertation's range the semi-analytic solver stays exact (checked by
    replay) and says why when the Debye factor underflows."""
    for d0, d1, lam in ((2.0, 40.0, 5.0), (2.0, 300.0, 50.0)):
        sol = fs.solve_bangbang(d0, d1, HOUR, debye_length=lam)
        assert sol.converged, sol.message
        h = fs.replay(d0, sol.voltage, sol.switch_time, HOUR, debye_length=lam, n_points=3)
        assert float(h.d[-1]) == pytest.approx(d1, rel=1e-8)
    bad = fs.solve_bangbang(2.0, 1e5, HOUR, debye_length=100.0)
    assert not bad.converged and "underflows" in bad.message
