"""Differential solar radiation pressure (Eq. 5.34 as corrected, Sec. 5.4.3)."""

import json
import math

import numpy as np
import pytest

from coulomb_tether import ScenarioError, analyze, constants, load_scenario, simulate
from coulomb_tether.analysis import srp_offsets
from coulomb_tether.configurations import along_track, orbit_normal
from coulomb_tether.dynamics.problem import build
from coulomb_tether.perturbations import (disturbance_input, srp_acceleration,
                                          sun_direction)
from coulomb_tether.dynamics.layout import PERTURB1, PERTURB2

OMEGA = constants.OMEGA_GEO
EPS = math.radians(23 + 27 / 60)


def _normal_accels():
    """Orbit-normal SRP accelerations of craft 1, 2 by hand (m/s^2), away from the Sun."""
    k = 1.3 * 1372.5398 / (150.0 * 2.997e8)
    return -k * 1.0 * math.sin(EPS), -k * math.pi / 4 * math.sin(EPS)


def test_acceleration_magnitude_and_direction():
    a = srp_acceleration(1.0, 150.0)
    assert np.linalg.norm(a) == pytest.approx(1.3 * 1372.5398 / (150 * 2.997e8), rel=1e-15)
    s = sun_direction(EPS)
    # away from the Sun: |a x s| measured 5e-24 m/s^2 (|a| = 4e-8)
    assert a @ s < 0 and np.allclose(np.cross(a, s), 0, rtol=0, atol=1e-22)
    assert s[2] == pytest.approx(math.sin(EPS), rel=1e-15) and s[2] > 0   # +orbit-normal
    # inverse square in the Sun distance (AU)
    # (atol = 0: np.allclose's default atol of 1e-8 would swallow |a| = 4e-8 m/s^2)
    np.testing.assert_allclose(srp_acceleration(1.0, 150.0, distance=2.0), a / 4,
                               rtol=1e-15, atol=0)


def test_engine_parameters_units():
    scn = load_scenario("along-track-srp")
    p = build(scn).p
    a1z, a2z = _normal_accels()
    scale = OMEGA**2 * 25.0
    assert p[PERTURB1 + 2] == pytest.approx(a1z / scale, rel=1e-14)       # measured 2e-16
    assert p[PERTURB2 + 2] == pytest.approx(a2z / scale, rel=1e-14)
    # off by default
    assert not np.any(build(load_scenario("along-track-regulation")).p[PERTURB1:PERTURB2 + 3])


def test_offset_eq_537_along_track():
    off = srp_offsets(load_scenario("along-track-srp"))
    a1z, a2z = _normal_accels()
    eq537 = (a1z - a2z) / (25.0 * OMEGA**2)          # m1 = m2
    assert off["phi"] == pytest.approx(eq537, rel=1e-14)        # measured 4e-16
    assert round(off["phi"], 4) == -0.0255             # Sec. 5.4.3
    assert off["psi"] == 0.0 and off["dL"] == 0.0       # decoupled from the normal force


def test_offset_eq_538_orbit_normal():
    off = srp_offsets(load_scenario("orbit-normal-srp"))
    a1z, a2z = _normal_accels()
    eq538 = (150.0 * a1z - 150.0 * a2z) / (3 * 150.0 * OMEGA**2)
    assert off["dL"] == pytest.approx(eq538, rel=1e-14)
    assert round(off["dL"], 4) == -0.2125              # Sec. 5.4.3
    assert off["theta"] == 0.0 and off["phi"] == 0.0


def test_offsets_unequal_masses_follow_the_relative_acceleration():
    # the model's offset is (a1z - a2z) / (L Omega^2); the mass factors of Eq. 5.35-5.37
    # (moment arms m1/M, m2/M swapped) only agree for equal masses
    scn = load_scenario("along-track-srp").replace({"craft.mass": [100.0, 200.0]})
    off = srp_offsets(scn)
    k = 1.3 * 1372.5398 / 2.997e8 * math.sin(EPS)
    a1z, a2z = -k * 1.0 / 100.0, -k * math.pi / 4 / 200.0
    assert off["phi"] == pytest.approx((a1z - a2z) / (25.0 * OMEGA**2), rel=1e-14)
    eq537 = (100 / 200 * a1z - 200 / 100 * a2z) / (25.0 * OMEGA**2)
    assert abs(off["phi"] - eq537) > 0.1 * abs(off["phi"])
    # orbit-normal with the charge stiffness C1: dL = (a1z - a2z) / ((3 + C1~) Omega^2)
    scn = load_scenario("orbit-normal-srp").replace({"control.C1": 2.0})
    a1z, a2z = _normal_accels()
    assert srp_offsets(scn)["dL"] == pytest.approx((a1z - a2z) / (5 * OMEGA**2), rel=1e-14)


def test_disturbance_input_matches_linear_model_structure():
    # a relative acceleration along the tether moves dL; across it, the angles
    # (Hill x, y, z columns); every other entry zero
    for config, entries in ((along_track, {("dL'", 1): 1.0, ("psi'", 0): -1 / 25.0,
                                           ("phi'", 2): 1 / 25.0}),
                            (orbit_normal, {("dL'", 2): 1.0, ("theta'", 0): 1 / 25.0,
                                            ("phi'", 1): -1 / 25.0})):
        expected = np.zeros((6, 3))
        for (state, col), value in entries.items():
            expected[config.states.index(state), col] = value
        np.testing.assert_allclose(disturbance_input(config, 25.0), expected, rtol=1e-15,
                                   atol=0)


@pytest.mark.parametrize("name, var, quoted, lin_rel, nl_ratio", [
    # linear daily mean vs the offset: measured 3.8e-5 and 2.4e-9 relative; nonlinear
    # mean / offset: measured 0.9966 and 0.7015 (a regression pin, not a derivation)
    ("along-track-srp", "phi", -0.0255, 1e-3, 1.0),
    ("orbit-normal-srp", "dL", -0.2125, 1e-7, 0.70)])
def test_analyze_json_and_simulated_offsets(run_cli, name, var, quoted, lin_rel, nl_ratio):
    code, out, _ = run_cli("analyze", name, "--json")
    assert code == 0
    d = json.loads(out)
    assert d["srp_offsets"][var] == pytest.approx(quoted, abs=5e-5)
    ds = simulate(load_scenario(name))
    last = ds.time >= float(ds.time[-1]) - 86400.0
    lin = float(ds[var].sel(model="linear").where(last, drop=True).mean())
    nl = float(ds[var].sel(model="nonlinear").where(last, drop=True).mean())
    # the linear model, driven by the rotating disturbance, settles on the offset
    assert lin == pytest.approx(d["srp_offsets"][var], rel=lin_rel)
    # the nonlinear mean is close (Sec. 5.4.3); second-order coupling with the angles
    # shifts the orbit-normal dL mean by 30 %
    assert nl == pytest.approx(nl_ratio * d["srp_offsets"][var], rel=0.01)


def test_srp_bounded_states():
    ds = simulate(load_scenario("along-track-srp"), model="nonlinear")
    last = ds.time >= float(ds.time[-1]) - 86400.0
    # psi oscillates (Fig. 5.10a: within +-0.05 rad; measured 0.030); dL stays small
    # (measured 0.030 m)
    assert float(np.abs(ds.psi.where(last, drop=True)).max()) < 0.05
    assert float(np.abs(ds.dL.where(last, drop=True)).max()) < 0.1


@pytest.mark.parametrize("key, value, match", [
    ("srp.cr", 3.0, r"srp\.cr"),
    ("srp.cr", 0.0, r"srp\.cr"),
    ("srp.areas", [1.0, -1.0], r"srp\.areas\[1\]"),
    ("srp.areas", [1.0], r"srp\.areas"),
    ("srp.flux", -1.0, r"srp\.flux"),
    ("srp.distance", 0.0, r"srp\.distance"),
    ("srp.light_speed", float("inf"), r"srp\.light_speed"),
    ("srp.sun_elevation", 2.0, r"srp\.sun_elevation"),
    ("srp.enabled", "yes", r"srp\.enabled"),
    ("srp.albedo", 0.3, r"srp\.albedo: unknown key"),
])
def test_srp_parameters_validated(key, value, match):
    with pytest.raises(ScenarioError, match=match):
        load_scenario("along-track-srp").replace({key: value})


def test_srp_round_trips_through_toml(tmp_path):
    scn = load_scenario("orbit-normal-srp")
    path = tmp_path / "s.toml"
    path.write_text(scn.to_toml())
    assert load_scenario(path) == scn
    assert analyze(scn).to_dict()["srp_offsets"]["dL"] == pytest.approx(-0.2125, abs=5e-5)
