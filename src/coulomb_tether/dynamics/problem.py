"""From a scenario to the numbers the engine integrates.

:func:`build` resolves a :class:`~coulomb_tether.scenario.Scenario` into a
:class:`Problem`: nondimensional parameters, the initial state of both craft, the
sample times, and the unit conversions back to SI.
"""

import functools
import math
from dataclasses import dataclass

import numpy as np

from .. import constants, profiles
from ..configurations import get_configuration
from ..configurations.base import cartesian_from_spherical, charge_unit
from ..screening import screening_factor as _law
from . import layout as P


@dataclass(frozen=True)
class Problem:
    """Everything the nonlinear engine needs, in nondimensional units.

    Attributes
    ----------
    config : module
        The configuration model.
    p : numpy.ndarray
        Parameter vector (see :mod:`coulomb_tether.dynamics.equations`).
    y0 : numpy.ndarray (12,)
        Initial relative-form state ``[rho1, rho1', rho2, rho2']``.
    tau : numpy.ndarray
        Sample times, tau = Omega t.
    omega : float, rad/s
    l0 : float, m
        Length unit (the reference length).
    q0 : float, C^2
        Charge-product unit.
    q_ref : float, C^2
        Reference charge product used by the controller.
    gains : dict
        Nondimensional gains.
    masses : tuple of float, kg
    radii : tuple of float, m
    rtol, atol : float
        Integrator tolerances.
    dynamics : str
        ``"relative"`` or ``"inertial"``.
    screening : float
        The screening factor at L0 (1 in vacuum).
    profile : coulomb_tether.profiles.Profile
        The reference-length profile (SI).
    """

    config: object
    p: np.ndarray
    y0: np.ndarray
    tau: np.ndarray
    omega: float
    l0: float
    q0: float
    q_ref: float
    gains: dict
    masses: tuple
    radii: tuple
    rtol: float
    atol: float
    dynamics: str
    screening: float = 1.0
    profile: object = None

    @property
    def rn(self):
        """Chief orbit radius in units of L0."""
        return float(self.p[P.RN])

    @property
    def time(self):
        """Sample times in seconds."""
        return self.tau / self.omega

    def profile_breaks(self):
        """The profile's corners and transition edges in tau (empty for a constant one)."""
        return [t * self.omega for t in self.profile.breaks()]


def screening_factor(scenario):
    """Debye factor f(L0) of the scenario's plasma at the reference length (1 in vacuum).

    ``exp(-L0/ld)`` (Eq. 4.2) or ``exp(-L0/ld) (1 + L0/ld)`` (Yukawa). With
    ``plasma.compensate`` (the default) the controller divides its commanded charge
    product by the factor at ``L_ref(t)``, so that the screened force at the reference
    equals the vacuum design (Eq. 4.7, 4.18); the linear models keep the vacuum form
    and omit the gradient of f, which is second order in L0/ld.
    """
    ld = scenario.plasma.debye_length
    if math.isinf(ld):
        return 1.0
    return _law(scenario.reference.L0 / ld, scenario.plasma.screening == "yukawa")


def reference_charge(scenario):
    """The controller's reference charge product Q_ref (C^2) at L0 for ``scenario``.

    Includes the compensation of Debye screening (:func:`screening_factor`) when the
    scenario's controller compensates.
    """
    q = static_charge(scenario)
    return q / screening_factor(scenario) if scenario.plasma.compensate else q


def static_charge(scenario):
    """The equilibrium charge product at L0 (C^2), in vacuum: Eq. 4.7, 5.6, or exact."""
    config = get_configuration(scenario.configuration)
    m1, m2 = scenario.craft.mass
    l0, omega = scenario.reference.L0, scenario.orbit.omega
    if scenario.control.get("reference_charge", "linearized") == "exact":
        return config.q_ref_exact(m1, m2, l0, omega, scenario.orbit.mu)
    return config.q_ref(m1, m2, l0, omega)


def initial_offsets(config, initial, l0, omega, m1, m2):
    """Initial relative-form state from the scenario's [initial] deviations.

    Both craft are placed about the chief (centre of mass at the chief, at rest in the
    Hill frame); the relative vector follows the exact kinematics of ``config``.

    Parameters
    ----------
    initial : mapping
        The [initial] keys, each a number (one run: the state has shape (12,)) or an
        array (n,) (n runs of an ensemble: shape (n, 12), each row exactly the state
        of that run alone).
    """
    a1, a2 = config.angles
    col = [np.asarray(initial[k], dtype=float) for k in
           ("dL", a1, a2, "dL_rate", f"{a1}_rate", f"{a2}_rate")]
    shape = np.broadcast_shapes(*(c.shape for c in col))
    dL, x1, x2, dLr, x1r, x2r = np.broadcast_arrays(*col)
    q = np.stack([(l0 + dL) / l0, x1, x2], axis=-1)
    qdot = np.stack([dLr / l0, x1r, x2r], axis=-1) / omega
    r, rdot = cartesian_from_spherical(config, q, qdot)
    M = m1 + m2
    y0 = np.empty(shape + (12,))
    y0[..., 0:3], y0[..., 3:6] = m2 / M * r, m2 / M * rdot
    y0[..., 6:9], y0[..., 9:12] = -m1 / M * r, -m1 / M * rdot
    return y0


def _probes(scenario):
    """The derived quantities of the setup, each with the key it comes from.

    In the order :func:`build` computes them; the first that is not finite names the
    key to blame.
    """
    config = get_configuration(scenario.configuration)
    m1, m2 = scenario.craft.mass
    l0, omega, mu = scenario.reference.L0, scenario.orbit.omega, scenario.orbit.mu
    data = scenario.to_dict()
    yield "craft.mass", "mass ratios", lambda: (m1 / (m1 + m2), m2 / (m1 + m2))
    yield "orbit.omega", "chief orbit radius (with orbit.mu)", \
        lambda: constants.chief_radius(omega, mu)
    yield "reference.L0", "chief orbit radius in units of L0", \
        lambda: constants.chief_radius(omega, mu) / l0
    yield "reference.L0", "charge unit Q0 (with craft.mass and orbit.omega)", \
        lambda: 1.0 / charge_unit(m1, m2, l0, omega)
    yield "plasma.debye_length", "inverse screening factor at L0", \
        lambda: 1.0 / screening_factor(scenario)
    yield "control", "reference charge Q_ref / Q0", \
        lambda: reference_charge(scenario) / charge_unit(m1, m2, l0, omega)
    yield "control", "gains", lambda: list(config.gains(data["control"]).values())
    if data.get("srp", {}).get("enabled", False):
        from ..perturbations import srp_accelerations

        yield "srp", "solar radiation pressure accelerations in units of Omega^2 L0", \
            lambda: np.concatenate(srp_accelerations(data["srp"], (m1, m2))) / (omega**2 * l0)
    yield "initial", "initial state", \
        lambda: initial_offsets(config, data["initial"], l0, omega, m1, m2)
    yield "simulation.duration", "final time Omega t", \
        lambda: scenario.simulation.duration * omega


def _finite(value):
    try:
        return bool(np.all(np.isfinite(np.asarray(value, dtype=float))))
    except (TypeError, ValueError, OverflowError):
        return False


def _keyed(build):
    """Map every numerical failure of ``build`` to the scenario key it comes from.

    The scenario's ranges keep each input physical, but should a combination still
    overflow or divide by zero, the user gets the key, never a bare ``OverflowError``
    or a NaN parameter handed silently to the engine.
    """
    from ..errors import ScenarioError

    def blame(scenario, cause):
        for key, what, compute in _probes(scenario):
            try:
                ok = _finite(compute())
            except (ArithmeticError, ValueError):
                ok = False
            if not ok:
                return ScenarioError(key, f"gives a non-finite {what}: the inputs are "
                                     "beyond what double precision can hold")
        return ScenarioError("scenario", "the setup gives a non-finite parameter "
                             f"({cause or 'NaN or inf'})")

    @functools.wraps(build)
    def checked(scenario):
        try:
            problem = build(scenario)
        except ScenarioError:
            raise
        except (ArithmeticError, ValueError) as exc:
            raise blame(scenario, exc) from None
        derived = (problem.p, problem.y0, problem.tau, problem.q0, problem.q_ref,
                   problem.screening, list(problem.gains.values()))
        if not all(_finite(v) for v in derived):
            raise blame(scenario, None)
        return problem

    return checked


@_keyed
def build(scenario):
    """Resolve ``scenario`` into a :class:`Problem`."""
    config = get_configuration(scenario.configuration)
    m1, m2 = scenario.craft.mass
    l0 = scenario.reference.L0
    omega, mu = scenario.orbit.omega, scenario.orbit.mu
    q0 = charge_unit(m1, m2, l0, omega)
    qref = reference_charge(scenario)
    control = scenario.to_dict()["control"]
    g = config.gains(control)
    M = m1 + m2
    debye = scenario.plasma.debye_length
    f = screening_factor(scenario)
    compensate = scenario.plasma.compensate
    p = np.zeros(P.NPARAM)
    p[P.RN] = constants.chief_radius(omega, mu) / l0
    p[P.W1], p[P.W2] = m2 / M, m1 / M
    # the static equilibrium charge at L0 (the RHS scales it with L_ref(t)^3 and divides
    # by the screening at L_ref(t) when compensating)
    p[P.Q_REF] = static_charge(scenario) / q0
    p[P.C1], p[P.C2] = g["C1"], g["C2"]
    p[P.L_REF] = 1.0
    profile = profiles.from_scenario(scenario)
    for k, v in profile.nondimensional(omega).items():
        p[k] = v
    p[P.FEEDFORWARD] = 1.0 if scenario.reference.feedforward else 0.0
    p[P.COMPENSATE] = 1.0 if compensate else 0.0
    q_max = control.get("q_max")
    p[P.Q_MAX] = 0.0 if q_max is None else q_max * q_max / q0
    p[P.INV_DEBYE] = 0.0 if math.isinf(debye) else l0 / debye
    p[P.YUKAWA] = 1.0 if scenario.plasma.screening == "yukawa" else 0.0
    p[P.CONFIG] = float(config.thrust_code)
    p[P.GAINS:P.GAINS + 3] = config.thrust_params(g)
    srp = scenario.to_dict().get("srp", {})
    if srp.get("enabled", False):
        from ..perturbations import srp_accelerations

        a1, a2 = srp_accelerations(srp, (m1, m2))
        scale = omega**2 * l0               # perturbations in units of Omega^2 L0
        p[P.PERTURB1:P.PERTURB1 + 3] = a1 / scale
        p[P.PERTURB2:P.PERTURB2 + 3] = a2 / scale
    y0 = initial_offsets(config, scenario.to_dict()["initial"], l0, omega, m1, m2)
    sim = scenario.simulation
    tau = np.linspace(0.0, sim.duration * omega, sim.samples)
    return Problem(config=config, p=p, y0=y0, tau=tau, omega=omega, l0=l0, q0=q0,
                   q_ref=qref, gains=g, masses=(m1, m2), radii=tuple(scenario.craft.radius),
                   rtol=sim.rtol, atol=sim.atol, dynamics=sim.dynamics, screening=f,
                   profile=profile)
