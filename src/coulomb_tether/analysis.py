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
        Quasi-steady deviations (m or rad) that the reference's own motion forces,
        ``-A^-1 d`` at ``L_ref = L0`` with the profile's (plateau) rate and
        ``L''_ref = 0``; zero for a constant reference.
    srp_offsets : dict or None
        With ``[srp] enabled``: steady-state deviations (m or rad) of the linear model
        under the constant (orbit-normal) part of the differential solar radiation
        pressure, ``-A^-1 d`` (Eq. 5.37-5.38 derived from the model).
    certificate : Certificate or None
        Hurwitz and Rosenbrock intervals of ``k = L'_ref/L_ref`` (1/rad) and the range
        the profile visits (:mod:`coulomb_tether.stability.reconfiguration`).
    sigma_min : dict or None
        With ``control.q_max``: the narrowest tanh transitions the charge limit
        allows (Eq. 8.10), ``{"start": s, "end": s}`` at ``L0`` and ``L1``.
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
    certificate: object = None
    sigma_min: dict | None = None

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
            **(self.certificate.to_dict() if self.certificate is not None else {}),
            **({"sigma_min": dict(self.sigma_min)} if self.sigma_min is not None else {}),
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
    from .profiles import from_scenario
    from .scenario import load_scenario
    from .stability.reconfiguration import certificate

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
    profile = from_scenario(scenario)
    rate = profile.rate / omega
    q_max = scenario.control.get("q_max")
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
        steady_state_offsets=_steady_offsets(config, l0, g, rate),
        srp_offsets=srp_offsets(scenario) if scenario.srp.enabled else None,
        certificate=certificate(scenario),
        sigma_min=(None if q_max is None
                   else transition_limits(profile, m1, m2, omega, q_max)),
    )


def _steady_offsets(config, l0, g, rate):
    """``steady_state_offsets``, or ``{}`` with a warning when the closed loop is singular.

    Gains with a closed-loop eigenvalue at 0 (e.g. C1~ = 0 along-track) leave no
    steady state under the reference-rate disturbance.
    """
    try:
        return steady_state_offsets(config, l0, g, rate)
    except np.linalg.LinAlgError:
        import warnings

        warnings.warn("the closed loop has an eigenvalue at 0: no steady state under the "
                      "reference rate, so no steady_state_offsets", RuntimeWarning,
                      stacklevel=3)
        return {}


def transition_limits(profile, m1, m2, omega, q_max):
    """``{"start": s, "end": s}``: the narrowest tanh transitions (Eq. 8.10) at the
    profile's ``L0`` and ``L1``.

    Parameters
    ----------
    profile : coulomb_tether.profiles.Profile
    m1, m2 : float, kg
    omega : float, rad/s
    q_max : float, C
        Charge limit of each craft.
    """
    from .profiles import sigma_min

    return {"start": sigma_min(profile.rate, profile.L0, m1, m2, omega, q_max),
            "end": sigma_min(profile.rate, profile.L1, m1, m2, omega, q_max)}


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
    from .perturbations import disturbance_input, relative_disturbance, srp_accelerations

    config = get_configuration(scenario.configuration)
    l0, omega = scenario.reference.L0, scenario.orbit.omega
    g = config.gains(scenario.to_dict()["control"])
    a1, a2 = srp_accelerations(scenario.to_dict()["srp"], scenario.craft.mass)
    da = relative_disturbance(a1, a2, omega)
    # only the orbit-normal part is constant in the Hill frame (the in-plane part
    # rotates at the orbit rate and drives oscillations, not an offset)
    d = disturbance_input(config, l0) @ np.array([0.0, 0.0, float(da[2])])
    try:
        return steady_state_offsets(config, l0, g, d=d)
    except np.linalg.LinAlgError:
        # gains with a closed-loop eigenvalue at 0 have no steady state to report
        import warnings

        warnings.warn("the closed loop has an eigenvalue at 0: no steady state under "
                      "the SRP disturbance, so no srp_offsets", RuntimeWarning, stacklevel=2)
        return None
