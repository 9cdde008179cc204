"""Second-order mean separation of the orbit-normal tether under differential SRP.

The dissertation's -0.2125 m (Eq. 5.38) is the linear offset. The nonlinear steady mean
lies about 0.067 m higher: the in-plane SRP components, rotating at the orbit rate in
the Hill frame, drive angle oscillations whose quadratic terms shift the mean dL.
"""

import math

import numpy as np
import pytest
import sympy

from coulomb_tether.configurations import along_track, orbit_normal
from coulomb_tether.perturbations import (disturbance_input, forced_response,
                                          relative_disturbance, srp_accelerations,
                                          srp_separation_second_order)
from coulomb_tether.scenario import load_scenario
from coulomb_tether.simulation import simulate


@pytest.fixture(scope="module")
def case():
    scn = load_scenario("orbit-normal-srp")
    g = orbit_normal.gains(scn.to_dict()["control"])
    da = relative_disturbance(*srp_accelerations(scn.to_dict()["srp"], scn.craft.mass),
                              scn.orbit.omega)
    return scn, g, da, srp_separation_second_order(orbit_normal, scn.reference.L0, g, da)


def test_linear_part_is_eq_5_38(case):
    _, _, _, pred = case
    assert abs(pred["linear"] - (-0.2125)) <= 5e-5


def test_prediction_matches_the_nonlinear_steady_mean(case):
    scn, g, da, pred = case
    period = 2 * math.pi / scn.orbit.omega
    # the slowest closed-loop pole (-0.228 Omega) leaves < 1e-4 after 7 orbits
    long = scn.replace({"simulation.duration": 9 * period,
                        "simulation.samples": 9 * 800 + 1})
    ds = simulate(long, model="nonlinear")
    mean = float(ds.dL.where(ds.time >= 8 * period, drop=True).mean())
    third = abs(pred["shift"]) * max(pred["amplitudes"]["theta"], pred["amplitudes"]["phi"])
    # the linear offset misses by the shift; linear + shift agrees within third order
    assert abs(mean - pred["linear"]) > 10 * third
    assert abs(mean - pred["mean"]) <= third
    assert abs(mean - pred["mean"]) <= 0.01 * abs(pred["shift"])  # achieved: 0.7 %


def test_shift_from_an_independent_symbolic_expansion(case):
    """Solve the full vector equation for (L'', theta'', phi'') with sympy, expand to
    second order in the forced response and average over the orbit."""
    scn, g, da, pred = case
    L0 = scn.reference.L0
    A = orbit_normal.linear_model(L0, g).A
    states = list(orbit_normal.states)
    x_c, X = forced_response(A, disturbance_input(orbit_normal, L0), da)
    tau, eps = sympy.symbols("tau epsilon", real=True)

    def harmonic(name):
        i = states.index(name)
        return sympy.Float(x_c[i]) + sympy.Float(X[i].real) * sympy.cos(tau) \
            - sympy.Float(X[i].imag) * sympy.sin(tau)

    Lf, tf, pf = (sympy.Function(n)(tau) for n in ("L", "theta", "phi"))
    r = Lf * sympy.Matrix([sympy.sin(tf) * sympy.cos(pf), -sympy.sin(pf),
                           sympy.cos(tf) * sympy.cos(pf)])
    rd, rdd = r.diff(tau), r.diff(tau, 2)
    acc = sympy.symbols("aL at ap")
    rdd = rdd.subs({Lf.diff(tau, 2): acc[0], tf.diff(tau, 2): acc[1],
                    pf.diff(tau, 2): acc[2]})
    dX, dY, dZ = (sympy.Float(v) for v in da)
    d = sympy.Matrix([sympy.cos(tau) * dX + sympy.sin(tau) * dY,
                      -sympy.sin(tau) * dX + sympy.cos(tau) * dY, dZ])
    charge = 1 - g["C1"] * (Lf - L0) / L0 - g["C2"] * Lf.diff(tau) / L0
    rhs = sympy.Matrix([2 * rd[1] + 3 * r[0], -2 * rd[0], -r[2]]) \
        + charge * L0**3 * r / Lf**3 + eps * d
    sol = sympy.solve(list(rdd - rhs), acc, dict=True)[0][acc[0]]
    motion = {Lf: L0 + eps * harmonic("dL"), tf: eps * harmonic("theta"),
              pf: eps * harmonic("phi")}
    expr = sol.subs({k.diff(tau): v.diff(tau) for k, v in motion.items()}).subs(motion)
    n2 = sympy.diff(expr, eps, 2).subs(eps, 0) / 2
    taus = 2 * np.pi * np.arange(16) / 16
    f = sympy.lambdify(tau, n2, "numpy")
    shift = float(np.mean([f(t) for t in taus])) / (3 + g["C1"])
    assert shift == pytest.approx(pred["shift"], rel=1e-7)


def test_coupled_configuration_is_refused():
    g = along_track.gains(load_scenario("along-track-srp").to_dict()["control"])
    with pytest.raises(ValueError, match="coupled"):
        srp_separation_second_order(along_track, 25.0, g, np.array([1e-6, 0.0, 1e-6]))
