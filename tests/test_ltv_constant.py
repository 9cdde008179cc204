"""At a constant reference the linear model's parameters are numbers: no sympy.

:func:`coulomb_tether.dynamics.ltv.ltv_params` packs one block evaluated at ``L0``
there, and the symbolic monomial blocks along a moving profile. Both describe the same
model at a constant reference: the compiled right-hand side and input law agree on
random states and times, for every configuration, with thrusters, the charge limit,
the feedforward flag, plasma and a rotating disturbance.
"""

import numpy as np
import pytest

from coulomb_tether.dynamics import layout as P
from coulomb_tether.dynamics.ltv import (_blocks_along_profile, _pack, ltv_inputs,
                                         ltv_params, rhs_ltv)
from coulomb_tether.dynamics.problem import build
from coulomb_tether.scenario import load_scenario

CASES = {
    "radial-regulation": {"control.q_max": 1.5e-6},
    "along-track-srp": {"reference.feedforward": True},
    "orbit-normal-regulation": {"plasma.debye_length": 40.0},
}


@pytest.mark.parametrize("name", list(CASES))
def test_constant_reference_blocks_are_the_symbolic_ones_at_l0(name):
    problem = build(load_scenario(name).replace(CASES[name]))
    assert problem.p[P.REF_KIND] == 0.0
    da = np.array([3e-9, -2e-9, 1e-9])                   # m per tau^2
    numeric = ltv_params(problem, da)
    symbolic = _pack(problem, *_blocks_along_profile(problem), da)
    assert numeric.size < symbolic.size               # one block against several
    rng = np.random.default_rng(7)
    m = len(problem.config.inputs)
    for _ in range(20):
        t = rng.uniform(0.0, 20.0)
        x = rng.normal(size=6) * np.array([1e-2, 1e-3, 1e-1, 1e-2, 1e-2, 1e-3])
        dy_n, dy_s = np.empty(6), np.empty(6)
        rhs_ltv(t, x, numeric, dy_n)
        rhs_ltv(t, x, symbolic, dy_s)
        # measured: 6e-16 of the largest derivative
        np.testing.assert_allclose(dy_n, dy_s, rtol=0, atol=5e-14 * np.abs(dy_s).max())
        u_n, u_s = np.empty(m), np.empty(m)
        q_n = ltv_inputs(t, x, numeric, u_n)
        q_s = ltv_inputs(t, x, symbolic, u_s)
        assert q_n == q_s                             # the charge law reads no block
        # measured: identical bits (the gains K do not depend on L_ref)
        np.testing.assert_allclose(u_n, u_s, rtol=1e-15, atol=0)
