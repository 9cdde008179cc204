"""The linear-model propagation: failures report their time in seconds."""

from math import lgamma

import numpy as np
import pytest

from coulomb_tether.dynamics import taylor
from coulomb_tether.dynamics.linear import propagate_linear
from coulomb_tether.errors import IntegrationError


def test_linear_failure_time_is_in_seconds():
    # x' = 800 x overflows double precision at tau = ln(DBL_MAX) / 800 = 0.887;
    # with tau = omega t and omega = 0.5 rad/s that is t = 1.77 s
    omega = 0.5
    tau = np.linspace(0.0, 2.0, 11)
    with pytest.raises(IntegrationError) as info:
        propagate_linear(np.array([[800.0]]), np.array([1.0]), tau, omega=omega)
    # the Taylor series (the engine of the linear model) stops first, when its last
    # coefficient, formed as 800 x_(p-1) = x 800^p / (p-1)!, overflows: at
    # tau = (ln DBL_MAX - ln(800^p / (p-1)!)) / 800 (t = 1.588 s for p = 15)
    p = taylor.order(1e-12)                    # propagate_linear's default rtol
    tau_fail = (np.log(np.finfo(float).max) - (p * np.log(800.0) - lgamma(p))) / 800.0
    assert info.value.time == pytest.approx(tau_fail / omega, rel=0.02)
    assert f"t = {info.value.time:.6g} s" in str(info.value)
