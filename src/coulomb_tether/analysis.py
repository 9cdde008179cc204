"""``analyze``: equilibrium charge, closed-loop polynomial, eigenvalues, verdicts.

Everything is asked of the scenario's configuration model; the characteristic
polynomial is ``det(s I - A)`` of its closed-loop matrix, not a typed-in formula.
"""

from dataclasses import dataclass, field

import numpy as np

from .configurations.base import steady_state_offsets
from .stability.polynomials import char_poly
from .stability.routh import check_gains, first_column


@dataclass(frozen=True)
class Analysis:
    """Result of :func:`analyze` (SI units; polynomial and roots nondimensional).

    Attributes
    ----------
    configuration : str
    Q_ref : float, C^2
        Reference charge product used by the controller.
    Q_ref_linearized, Q_ref_exact : float, C^2
        The linearised (Eq. 4.7, 5.1, 5.6) and the exact nonlinear equilibrium values.
    gains : dict
        Nondimensional gains.
    char_poly : list of float
        Coupled controlled modes, highest power first, tau = Omega t.
    eigenvalues : list of complex
        Roots of ``char_poly`` (units of Omega).
    hurwitz : bool
        Routh-Hurwitz verdict on ``char_poly``.
    routh_first_column : list of float
    decoupled : dict
        Per decoupled mode: its characteristic polynomial and roots.
    steady_state_offsets : dict
        Steady-state deviations (m or rad) under constant disturbances.
    srp_offsets : dict or None
        With ``[srp] enabled``: steady-state deviations (m or rad) of the linear model
        under the constant (orbit-normal) part of the differential solar radiation
        pressure, ``-A^-1 d`` (Eq. 5.37-5.38 derived from the model).
    """

    configuration: str
    Q_ref: float
    Q_ref_linearized: float
    Q_ref_exact: float
    gains: dict
    char_poly: list
    eigenvalues: list
    hurwitz: bool
    routh_first_column: list
    decoupled: dict = field(default_factory=dict)
    steady_state_offsets: dict = field(default_factory=dict)
    srp_offsets: dict | None = None

    def to_dict(self):
        """The JSON object of ``ctether analyze --json`` (docs/output.md)."""
        return {
            "configuration": self.configuration,
            "Q_ref": self.Q_ref,
            "Q_ref_linearized": self.Q_ref_linearized,
            "Q_ref_exact": self.Q_ref_exact,
            "gains": dict(self.gains),
            "char_poly": [float(c) for c in self.char_poly],
            "eigenvalues": [[float(e.real), float(e.imag)] for e in self.eigenvalues],
            "hurwitz": bool(self.hurwitz),
            "routh_first_column": [float(c) for c in self.routh_first_column],
            "decoupled": {
                k: {"char_poly": [float(c) for c in v["char_poly"]],
                    "eigenvalues": [[float(e.real), float(e.imag)] for e in v["eigenvalues"]]}
                for k, v in self.decoupled.items()},
            "steady_state_offsets": dict(self.steady_state_offsets),
            **({"srp_offsets": dict(self.srp_offsets)} if self.srp_offsets is not None
               else {}),
        }


def _sorted_roots(coeffs):
    # a repeated real root (e.g. the critically damped dL mode of Table 5.2) splits
    # by about sqrt(eps) into a complex pair; report such pairs as real
    r = np.roots(coeffs)
    scale = np.maximum(1.0, np.abs(r))
    r = np.where(np.abs(r.imag) < 1e-6 * scale, r.real + 0j, r)
    return list(r[np.lexsort((r.imag, r.real))])


def analyze(scenario):
    """Linear analysis of a scenario.

    Parameters
    ----------
    scenario : Scenario or str
        A scenario, built-in name or TOML path.

    Returns
    -------
    Analysis
        Warns with :class:`~coulomb_tether.stability.routh.StabilityWarning` when the
        gains fail the Routh-Hurwitz test.
    """
    from .configurations import get_configuration
    from .dynamics.problem import reference_charge
    from .errors import ScenarioError
    from .scenario import load_scenario

    scenario = load_scenario(scenario)
    if scenario.configuration == "freespace":
        raise ScenarioError("configuration", "freespace scenarios have no linear "
                            "formation model; use 'ctether bangbang'", "freespace")
    config = get_configuration(scenario.configuration)
    m1, m2 = scenario.craft.mass
    l0, omega = scenario.reference.L0, scenario.orbit.omega
    g = config.gains(scenario.to_dict()["control"])
    coeffs = char_poly(config, l0, g)
    ok = check_gains(coeffs, g)
    model = config.linear_model(l0, g)
    decoupled = {}
    for mode in model.decoupled:
        c = char_poly(config, l0, g, block=mode)
        decoupled[mode] = {"char_poly": c, "eigenvalues": _sorted_roots(c)}
    return Analysis(
        configuration=config.name,
        Q_ref=reference_charge(scenario),
        Q_ref_linearized=config.q_ref(m1, m2, l0, omega),
        Q_ref_exact=config.q_ref_exact(m1, m2, l0, omega, scenario.orbit.mu),
        gains=g,
        char_poly=list(coeffs),
        eigenvalues=_sorted_roots(coeffs),
        hurwitz=ok,
        routh_first_column=first_column(list(coeffs)),
        decoupled=decoupled,
        steady_state_offsets=steady_state_offsets(config, l0, g),
        srp_offsets=srp_offsets(scenario) if scenario.srp.enabled else None,
    )


def srp_offsets(scenario):
    """Linear steady-state offsets under the scenario's solar radiation pressure.

    Parameters
    ----------
    scenario : Scenario
        Its [srp] table gives the per-craft accelerations (enabled or not).

    Returns
    -------
    dict or None
        Deviation name -> offset (m or rad), e.g. ``{"psi": 0.0, "dL": 0.0,
        "phi": -0.0255}`` for the along-track scenario of Sec. 5.4.3; None, with a
        warning, when the closed loop is singular (no steady state).
    """
    from .configurations import get_configuration
    from .perturbations import (constant_offsets, disturbance_input,
                                relative_disturbance, srp_accelerations)

    config = get_configuration(scenario.configuration)
    l0, omega = scenario.reference.L0, scenario.orbit.omega
    g = config.gains(scenario.to_dict()["control"])
    a1, a2 = srp_accelerations(scenario.to_dict()["srp"], scenario.craft.mass)
    model = config.linear_model(l0, g)
    try:
        return constant_offsets(model.A, disturbance_input(config, l0),
                                relative_disturbance(a1, a2, omega), model.states)
    except np.linalg.LinAlgError:
        # gains with a closed-loop eigenvalue at 0 have no steady state to report
        import warnings

        warnings.warn("the closed loop has an eigenvalue at 0: no steady state under "
                      "the SRP disturbance, so no srp_offsets", RuntimeWarning, stacklevel=2)
        return None
