"""Export of the linear models to python-control for all three configurations."""

import control
import numpy as np
import pytest

from coulomb_tether import constants
from coulomb_tether.configurations import along_track, orbit_normal, radial
from coulomb_tether.stability.statespace import state_space

CASES = [
    (radial, {"C1": 12.0, "C2": 3.94907584125704}, ["u_Q"]),
    (along_track, {"C1": 2.97, "C2": 3.9637482261112393, "K1": 6.0, "K2": 2.0},
     ["u_Q", "u_F1", "u_F3"]),
    (orbit_normal, {"C1": 0.0, "C2": 2 * np.sqrt(3), "K1": 2.7, "K2": 5.0,
                    "K3": 3.2596012026013246}, ["u_Q", "u_F1", "u_F2"]),
]


def _sorted(z):
    z = np.asarray(z)
    return z[np.lexsort((np.round(z.imag, 9), np.round(z.real, 9)))]


@pytest.mark.parametrize("config, gains, inputs", CASES)
def test_plant_closed_with_K_gives_the_model_poles(config, gains, inputs):
    plant = state_space(config, 25.0, gains)
    assert isinstance(plant, control.StateSpace)
    assert plant.input_labels == inputs              # radial: the charge input only
    assert plant.nstates == 6 and plant.noutputs == 6
    model = config.linear_model(25.0, gains)
    # u = K y with y = x: python-control's positive feedback through a static gain
    loop = control.feedback(plant, control.ss([], [], [], model.K), sign=1)
    # measured: equal to the last bit (the loop's A + B K is model.A)
    np.testing.assert_allclose(_sorted(control.poles(loop)),
                               _sorted(np.linalg.eigvals(model.A)), rtol=0, atol=1e-13)
    closed = state_space(config, 25.0, gains, closed_loop=True)
    np.testing.assert_array_equal(closed.A, model.A)
    np.testing.assert_array_equal(closed.B, model.B)
    # Tables 5.1 / 5.2: the hybrid loops are asymptotically stable; Table 4.1 leaves
    # the radial theta a free oscillator at 2 Omega (not controllable by the charge)
    poles = control.poles(closed)
    if config is radial:
        assert np.sum(np.abs(poles.real) < 1e-12) == 2 and np.all(poles.real < 1e-12)
        assert np.linalg.matrix_rank(control.ctrb(plant.A, plant.B)) == 4
    else:
        assert np.all(poles.real < 0)
        assert np.linalg.matrix_rank(control.ctrb(plant.A, plant.B)) == 6


@pytest.mark.parametrize("config, gains, inputs", CASES)
def test_si_time_scaling(config, gains, inputs):
    w = constants.OMEGA_GEO
    nd = state_space(config, 25.0, gains, closed_loop=True)
    si = state_space(config, 25.0, gains, closed_loop=True, omega=w)
    # det(sI - A_SI) has the coefficients c_k Omega^k of the nondimensional one
    c_nd, c_si = np.poly(nd.A), np.poly(si.A)
    # measured: 1.7e-15 relative
    np.testing.assert_allclose(c_si, c_nd * w ** np.arange(7), rtol=1e-13, atol=0)
    assert all(s.endswith("_dot") or "_" not in s for s in si.state_labels)
    # a charge input u_Q (m/s^2 in SI) accelerates dL one to one
    i = si.state_labels.index("dL_dot")
    assert si.B[i, 0] == 1.0
    # DC gain from u_Q to dL: 1/(stiffness) in s^2 units (nondimensional / omega^2)
    j = si.output_labels.index("dL")
    assert control.dcgain(si)[j, 0] * w**2 == pytest.approx(control.dcgain(nd)[j, 0],
                                                           rel=1e-14)   # measured 2e-16
