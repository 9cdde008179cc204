"""Tests of the chapter 2 electrostatics: closed forms, independent sums, CLI, outputs."""

import inspect
import json
import math

import numpy as np
import pytest

from coulomb_tether import cli
from coulomb_tether import electrostatics as es

KC = 8.99e9  # the dissertation's Coulomb constant, N m^2 / C^2


# --------------------------------------------------------------------------- references


def reference_mesh(r, q, mesh_deg):
    """Element positions and charges straight from the issue's spec (Eq. 2.4)."""
    d = math.radians(mesh_deg)
    n_psi = int(round(180.0 / mesh_deg))
    psi = np.array([-math.pi / 2 + (i + 0.5) * d for i in range(n_psi)])
    theta = np.array([(j + 0.5) * d for j in range(2 * n_psi)])
    pos, w = [], []
    for p in psi:
        for t in theta:
            pos.append([r * math.cos(p) * math.cos(t), r * math.cos(p) * math.sin(t),
                        r * math.sin(p)])
            w.append(math.cos(p))
    w = np.array(w)
    return np.array(pos), q * w / w.sum()


def reference_force(r1, r2, sep, q1, q2, mesh_deg, lam=math.inf, yukawa=False):
    """Independent double loop over sphere-2 elements of Eq. 2.5 / 2.8."""
    p1, dq1 = reference_mesh(r1, q1, mesh_deg)
    p2, dq2 = reference_mesh(r2, q2, mesh_deg)
    p2 = p2 + np.asarray(sep, float)
    total = np.zeros(3)
    for pj, qj in zip(p2, dq2):
        rv = pj - p1
        s = np.linalg.norm(rv, axis=1)
        f = np.exp(-s / lam) if math.isfinite(lam) else np.ones_like(s)
        if yukawa:
            f = f * (1.0 + s / lam)
        total += KC * qj * ((dq1 * f / s**3)[:, None] * rv).sum(axis=0)
    return total


# --------------------------------------------------------------------------- mesh


@pytest.mark.parametrize("mesh_deg", [30.0, 10.0, 7.0, 1.0])
@pytest.mark.parametrize("mesh", es.MESHES)
def test_element_charges_sum_to_q(mesh_deg, mesh):
    q = 3.7e-6
    m = es.sphere_mesh(0.5, q, mesh_deg, mesh=mesh)
    assert math.fsum(m.element_charges()) == pytest.approx(q, rel=1e-15)
    assert m.element_charges().size == m.n_elements == m.psi.size * m.theta.size


def test_midpoint_mesh_follows_spec():
    m = es.sphere_mesh(2.0, 1.0, 10.0)
    p_ref, dq_ref = reference_mesh(2.0, 1.0, 10.0)
    np.testing.assert_allclose(m.positions(), p_ref, atol=1e-15)
    np.testing.assert_allclose(m.element_charges(), dq_ref, rtol=1e-14)
    assert np.degrees(m.psi[0]) == pytest.approx(-85.0, rel=1e-15)
    assert np.degrees(m.theta[-1]) == pytest.approx(355.0, rel=1e-15)


def test_equal_area_rings_have_equal_area():
    m = es.sphere_mesh(1.0, 1.0, 10.0, mesh="equal-area")
    # ring centres are mid-points of bands of equal sin(psi) width
    np.testing.assert_allclose(np.diff(np.sin(m.psi)), 2.0 / m.psi.size, rtol=1e-13)  # 1.6e-15
    np.testing.assert_allclose(m.ring_charge, 1.0 / m.psi.size, rtol=1e-14)


def test_unnormalized_weights_are_eq_2_3_literally():
    # midpoint sum of cos(psi) dpsi over [-pi/2, pi/2] is dpsi / sin(dpsi / 2)
    d = math.radians(10.0)
    m = es.sphere_mesh(1.0, 1.0, 10.0, normalize=False)
    assert m.ring_charge.sum() == pytest.approx((d / 2) / math.sin(d / 2), rel=1e-14)


# --------------------------------------------------------------------------- point charges


def test_point_charge_closed_forms():
    q1, q2, d = 1e-6, -2e-6, 2.0
    assert es.point_charge_force(q1, q2, d) == pytest.approx(KC * q1 * q2 / 4.0, rel=1e-15)
    lam = 1.5
    assert es.point_charge_force(q1, q2, d, lam) == pytest.approx(
        KC * q1 * q2 / 4.0 * math.exp(-d / lam), rel=1e-14)
    assert es.point_charge_force(q1, q2, d, lam, "yukawa") == pytest.approx(
        KC * q1 * q2 / 4.0 * (1 + d / lam) * math.exp(-d / lam), rel=1e-14)


def test_percent_error_is_eq_2_10():
    assert es.percent_error(2.0, 1.5) == pytest.approx(25.0, rel=1e-15)
    assert es.percent_error(-2.0, -3.0) == pytest.approx(-50.0, rel=1e-15)


# --------------------------------------------------------------------------- kernels


@pytest.mark.parametrize("lam,screening", [
    (math.inf, "dissertation"), (0.8, "dissertation"), (0.8, "yukawa")])
@pytest.mark.parametrize("mesh_deg", [30.0, 20.0])
def test_ring_kernel_equals_brute_force(mesh_deg, lam, screening):
    r1, r2, d, q1, q2 = 0.7, 1.3, 2.6, 2e-6, -1e-6
    ref = reference_force(r1, r2, (0, 0, d), q1, q2, mesh_deg, lam, screening == "yukawa")
    fast = es.sphere_force(r1, r2, d, q1, q2, lam, mesh_deg, screening=screening)
    # summation-order differences only: measured 2.2e-15 (ring), 1.4e-15 (brute force)
    assert fast.discretized == pytest.approx(ref[2], rel=5e-14)
    brute = es.discretized_force(r1, r2, (0, 0, d), q1, q2, lam, mesh_deg,
                                 screening=screening)
    np.testing.assert_allclose(brute, ref, rtol=0, atol=5e-14 * abs(ref[2]))


@pytest.mark.parametrize("engine", ["numba", "numpy"])
@pytest.mark.parametrize("sep", [(1.0, 2.0, 2.5), (3.1, 0.0, 0.0), (-1.5, 0.4, -2.2)])
def test_off_axis_equals_reference(sep, engine):
    ref = reference_force(0.9, 0.6, sep, 1e-6, 3e-6, 20.0, 1.2)
    got = es.discretized_force(0.9, 0.6, sep, 1e-6, 3e-6, 1.2, 20.0, engine=engine)
    # measured: 6e-16 (numba), 9e-15 (numpy, pairwise sums) of |F|
    np.testing.assert_allclose(got, ref, rtol=0, atol=2e-13 * np.linalg.norm(ref))


def test_net_force_on_axis_and_newtons_third_law():
    r1, r2, d, q1, q2, lam = 1.0, 0.4, 2.0, 1e-6, 2e-6, 0.5
    f2 = es.discretized_force(r1, r2, (0, 0, d), q1, q2, lam, 10.0)
    # measured: 1.3e-17, 6.7e-16, 1.1e-16 and 1.6e-16 relative below
    assert abs(f2[0]) < 1e-15 * abs(f2[2]) and abs(f2[1]) < 1e-15 * abs(f2[2])
    # the force on sphere 1 (sphere 2 seen from sphere 1's side) is -f2
    f1 = es.discretized_force(r2, r1, (0, 0, -d), q2, q1, lam, 10.0)
    np.testing.assert_allclose(f1, -f2, rtol=0, atol=2e-14 * abs(f2[2]))
    # axial kernel: swapping the spheres mirrors the mesh (psi -> -psi)
    a = es.sphere_force(r1, r2, d, q1, q2, lam).discretized
    b = es.sphere_force(r2, r1, d, q2, q1, lam).discretized
    assert b == pytest.approx(a, rel=1e-14)
    # off axis as well
    sep = np.array([0.8, -0.3, 1.7])
    g2 = es.discretized_force(r1, r2, sep, q1, q2, lam, 15.0)
    g1 = es.discretized_force(r2, r1, -sep, q2, q1, lam, 15.0)
    np.testing.assert_allclose(g1, -g2, rtol=0, atol=1e-14 * np.linalg.norm(g2))


# --------------------------------------------------------------------------- physics


def test_vacuum_converges_to_point_charge():
    """Shell theorem: the vacuum error is discretization error, second order."""
    errs = [abs(es.sphere_force(1.0, 1.0, 3.0, 1e-6, 1e-6, mesh_deg=m).error_percent)
            for m in (20.0, 10.0, 5.0, 2.5)]
    assert all(b < a for a, b in zip(errs, errs[1:]))
    orders = [math.log2(a / b) for a, b in zip(errs, errs[1:])]
    assert all(1.95 < p < 2.1 for p in orders), orders     # measured 2.064, 2.015, 2.004
    assert errs[-1] < 0.01


def test_unequal_spheres_converge_to_point_charge():
    exact = KC * -4e-12 / 1.6**2  # gap of 0.2 m between the surfaces
    e = [es.sphere_force(0.3, 1.1, 1.6, 1e-6, -4e-6, mesh_deg=m).discretized / exact - 1
         for m in (4.0, 2.0, 1.0)]
    assert abs(e[2]) < 1e-4
    # measured 2.011, 2.003
    assert 1.95 < math.log2(e[0] / e[1]) < 2.05 and 1.95 < math.log2(e[1] / e[2]) < 2.05


def test_infinite_debye_length_is_vacuum():
    vac = es.sphere_force(1.0, 0.5, 2.0, 1e-6, 1e-6)
    for screening in es.SCREENINGS:
        far = es.sphere_force(1.0, 0.5, 2.0, 1e-6, 1e-6, 1e12, screening=screening)
        # lambda = 1e12 m: exp(-d/lambda) differs from 1 by 2e-12 (measured 1.8e-12, 2e-12)
        assert far.discretized == pytest.approx(vac.discretized, rel=1e-11)
        assert far.point == pytest.approx(vac.point, rel=1e-11)
        inf = es.sphere_force(1.0, 0.5, 2.0, 1e-6, 1e-6, math.inf, screening=screening)
        assert inf.to_dict() == vac.to_dict()


def test_yukawa_shells_closed_form():
    """A Yukawa-screened shell acts as a point charge q sinh(x)/x, x = r/lambda."""
    r1, r2, d, lam = 1.0, 0.5, 2.0, 0.7
    x1, x2 = r1 / lam, r2 / lam
    exact = (KC * 1e-12 / d**2 * (1 + d / lam) * math.exp(-d / lam)
             * math.sinh(x1) / x1 * math.sinh(x2) / x2)
    assert es.yukawa_shell_force(r1, r2, d, 1e-6, 1e-6, lam) == pytest.approx(exact, rel=1e-14)
    assert es.shell_force(r1, r2, d, 1e-6, 1e-6, lam, "yukawa") == pytest.approx(exact, rel=1e-14)
    # the discretized model converges to it at second order
    e = [abs(es.sphere_force(r1, r2, d, 1e-6, 1e-6, lam, m, screening="yukawa").discretized
             / exact - 1) for m in (10.0, 5.0, 2.5)]
    assert e[2] < e[1] < e[0] and e[2] < 1e-3
    assert 1.95 < math.log2(e[1] / e[2]) < 2.05                     # measured 2.006


def test_dissertation_screening_converges_to_shells():
    r, d, lam = 1.0, 2.5, 0.5
    exact = es.shell_force(r, r, d, 1e-6, 1e-6, lam)
    assert es.shell_force(r, r, d, 1e-6, 1e-6, math.inf) == pytest.approx(KC * 1e-12 / d**2,
                                                                         rel=1e-15)
    e = [abs(es.sphere_force(r, r, d, 1e-6, 1e-6, lam, m).discretized / exact - 1)
         for m in (10.0, 5.0, 2.5)]
    assert e[2] < e[1] < e[0] and e[2] < 1e-3
    assert 1.95 < math.log2(e[1] / e[2]) < 2.05                     # measured 2.008


def test_mesh_10_deg_within_dissertation_bound():
    """Sec. 2.2: a 10 deg mesh gives 0.46 % (well within 1 %); ours is below both."""
    ds = es.mesh_error_study((30.0, 20.0, 10.0, 5.0))
    err10 = abs(float(ds.error_percent.sel(mesh_deg=10.0)))
    assert err10 < 0.46 < 1.0
    assert 0.05 < err10  # a real discretization error, not zero
    assert ds.error_percent.attrs["units"] == "%"
    assert ds.mesh_deg.attrs["units"] == "deg"
    # with Eq. 2.3 taken literally the quadrature adds about (dpsi^2 / 24) per sphere
    raw = es.sphere_force(1.0, 1.0, 3.0, 1e-6, 1e-6, normalize=False).error_percent
    d = math.radians(10.0)
    factor = ((d / 2) / math.sin(d / 2)) ** 2
    ratio10 = float(ds.discretized.sel(mesh_deg=10.0) / ds.point.sel(mesh_deg=10.0))
    expected = 100 * (1 - factor * ratio10)  # Eq. 2.10 with F_d scaled by the factor
    assert raw == pytest.approx(expected, rel=1e-11)       # measured 2.8e-13


def test_error_maps_match_dissertation_statements():
    a = es.error_map("a", n=11)
    b = es.error_map("b", n=11)
    assert a.d_over_lambda.values[[0, -1]].tolist() == [0.1, 1.0]
    assert b.d_over_lambda.values[[0, -1]].tolist() == [0.1, 5.0]
    # (a): at large d/r the models agree even at d/lambda = 1 (within ~1 %)
    assert abs(float(a.error_percent.sel(d_over_r=10.0, d_over_lambda=1.0))) < 1.5  # 1.02
    # (b): far beyond the Debye length and close together, more than 100 %
    assert float(b.error_percent.min()) < -100.0
    # discretized force higher than the point charge in plasma
    assert float(b.error_percent.max()) < 0.0
    # one cell against the scalar API
    cell = b.isel(d_over_r=3, d_over_lambda=7)
    one = es.sphere_force(1.0, 1.0, float(cell.d), 1e-6, 1e-6, float(cell.debye_length))
    assert float(cell.error_percent) == pytest.approx(one.error_percent, rel=1e-14)


def test_error_map_exact_option():
    ds = es.error_map("b", n=3, exact=True)
    # the 10 deg mesh is within a few per cent of the continuum everywhere (measured 1.03 %)
    rel = np.abs(ds.discretized / ds.shell - 1)
    assert float(rel.max()) < 0.02


@pytest.mark.parametrize("kwargs", [
    {"r1": -1.0}, {"d": 1.5}, {"r2": math.nan}, {"mesh_deg": 0.0}, {"mesh_deg": 120.0},
    {"debye_length": -2.0}, {"screening": "debye"}, {"mesh": "icosahedral"}])
def test_api_rejects_bad_input(kwargs):
    args = {"r1": 1.0, "r2": 0.5, "d": 3.0, "q1": 1e-6, "q2": 1e-6}
    args.update(kwargs)
    with pytest.raises(ValueError):
        es.sphere_force(**args)


def test_public_functions_document_parameters():
    for name in es.__all__:
        obj = getattr(es, name)
        if not inspect.isfunction(obj):
            continue
        doc = inspect.getdoc(obj) or ""
        for p in inspect.signature(obj).parameters:
            assert p in doc, f"{name}: parameter {p} undocumented"


# --------------------------------------------------------------------------- CLI


@pytest.fixture
def run(monkeypatch):
    """Run ``ctether`` with only this module's commands registered."""
    monkeypatch.setattr(cli, "COMMAND_MODULES", ["sphere"])
    return cli.main


def test_sphere_registered():
    assert "sphere" in cli.COMMAND_MODULES


def test_cli_sphere_json(run, capsys):
    rc = run(["sphere", "--r1", "1", "--r2", "0.5", "--distance", "3", "--q1", "1e-6",
              "--q2=-2e-6", "--debye", "2", "--json"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"discretized", "point", "error_percent", "mesh_deg", "n_elements"}
    # the default 10 deg mesh: 18 rings x 36 azimuths on each sphere
    assert out["mesh_deg"] == 10.0 and out["n_elements"] == 18 * 36
    assert out["point"] == pytest.approx(KC * -2e-12 / 9 * math.exp(-1.5), rel=1e-14)
    assert out["error_percent"] == pytest.approx(
        100 * (abs(out["point"]) - abs(out["discretized"])) / abs(out["point"]), rel=1e-12)
    assert out["discretized"] < out["point"] < 0  # attraction, stronger when discretized


def test_cli_sphere_text(run, capsys):
    assert run(["sphere", "--r1", "1", "--r2", "1", "--distance", "3", "--q1", "1e-6",
                "--q2", "1e-6"]) == 0
    out = capsys.readouterr().out
    assert "discretized" in out and "point-charge" in out and "Eq. 2.10" in out


@pytest.mark.parametrize("bad,key", [
    (["--r1", "0"], "--r1"), (["--r1", "nan"], "--r1"), (["--r2", "-1"], "--r2"),
    (["--distance", "2.0"], "--distance"), (["--distance", "inf"], "--distance"),
    (["--mesh", "0.1"], "--mesh"), (["--mesh", "100"], "--mesh"),
    (["--debye", "0"], "--debye"), (["--q1", "inf"], "--q1")])
def test_cli_sphere_bad_input(run, capsys, bad, key):
    base = {"--r1": "1", "--r2": "1", "--distance": "3", "--q1": "1e-6", "--q2": "1e-6"}
    base.update(dict(zip(bad[::2], bad[1::2])))
    argv = ["sphere"] + [x for kv in base.items() for x in kv]
    assert run(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and key in err and "Traceback" not in err


def test_cli_sphere_map(run, capsys, tmp_path):
    import xarray as xr

    out, png = tmp_path / "map.nc", tmp_path / "map.png"
    rc = run(["sphere-map", "--panel", "b", "--n", "6", "--out", str(out), "--plot", str(png)])
    assert rc == 0
    assert png.stat().st_size > 1000
    with xr.open_dataset(out) as ds:
        assert ds.error_percent.shape == (6, 6)
        assert ds.error_percent.attrs["units"] == "%"
        assert ds.discretized.attrs["units"] == "N"
        assert ds.d_over_lambda.values[-1] == pytest.approx(5.0)
        assert "coulomb_tether_version" in ds.attrs
    assert "wrote" in capsys.readouterr().out


def test_cli_sphere_map_bad_input(run, capsys, tmp_path):
    assert run(["sphere-map", "--n", "1", "--out", str(tmp_path / "m.nc")]) == 2
    assert "--n" in capsys.readouterr().err
    assert not (tmp_path / "m.nc").exists()


# --------------------------------------------------------------------------- figures


def test_figures_draw():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from coulomb_tether.figures.electrostatics import plot_error_map, plot_mesh_study

    fig, (ax1, ax2) = plt.subplots(1, 2)
    plot_mesh_study(es.mesh_error_study((20.0, 10.0)), ax=ax1)
    plot_error_map(es.error_map("a", n=5), ax=ax2)
    assert "deg" in ax1.get_xlabel() and "%" in ax1.get_ylabel()
    assert "lambda" in ax2.get_xlabel() and "r" in ax2.get_ylabel()
    plt.close(fig)


# --------------------------------------------------------------------------- report


@pytest.mark.parametrize("key", ["fig-2.4", "fig-2.6"])
def test_report_entries_build(key):
    import importlib

    import matplotlib.pyplot as plt

    from coulomb_tether.report import registry

    importlib.import_module("coulomb_tether.report.entries.electrostatics")
    sec = registry._ENTRIES[key].build(registry.Context(full=False))
    assert sec.figures and sec.figures[0].label == key.replace("fig-", "Fig. ")
    # a disagreement with the dissertation is allowed where the row gives its reason
    assert sec.rows and all(r.verdict != "disagrees" or r.note for r in sec.rows)
    assert sec.text.startswith("<p>")
    for f in sec.figures:
        plt.close(f.figure)
