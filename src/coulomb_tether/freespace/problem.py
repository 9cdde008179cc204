"""Records of a free-space manoeuvre: the problem, its solution, the solver status.

Also the checks that turn the craft and plasma parameters into what the solvers use:
the reduced mass, the inverse Debye length and the screening law.
"""

import math
from dataclasses import asdict, dataclass

from ..configurations.base import reduced_mass
from ..errors import ScenarioError
from ..screening import SCREENINGS, is_yukawa

# Status codes of the solvers (and of a map's ``status`` variable); plain ints so the
# compiled kernel can write them.
OK = 0
BAD_INPUT = 1
NO_MOTION = 2
CONTRACTION = 3
OVERLAP = 4
NO_ROOT = 5
OVERFLOW = 6
SHOOT_FAIL = 7

STATUS_MESSAGES = {
    OK: "converged",
    BAD_INPUT: "inputs must be finite and positive (d0, d1, duration)",
    NO_MOTION: "d1 == d0: no manoeuvre (the voltage is zero)",
    CONTRACTION: "d1 < d0: no solution with Eq. 3.9, whose first phase is repulsive "
    "(V1 V2 = +V^2) and can only separate the craft; a contraction needs the reversed "
    "sign order (its solution is the time reverse of the expansion d1 -> d0)",
    OVERLAP: "the spheres overlap: d0 must exceed r1 + r2",
    NO_ROOT: "switch separation root not found",
    OVERFLOW: "voltage overflows: the Debye factor underflows for these separations",
    SHOOT_FAIL: "shooting did not converge",
}

#: The craft and plasma parameters shared by the public functions, documented once.
CRAFT_PARAMETERS = """m1, m2 : float, kg
        Craft masses.
    r1, r2 : float, m
        Craft radii (the voltage-to-charge factor ``q = r V / k_c``).
    debye_length : float, m
        Debye length ``lambda_d``; ``math.inf`` for vacuum.
    screening : {"dissertation", "yukawa"}
        Screening law of the Coulomb force (:mod:`coulomb_tether.screening`):
        ``exp(-d/lambda_d)`` as Eq. 3.6, or the Yukawa gradient."""


def craft_doc(func):
    """Put :data:`CRAFT_PARAMETERS` in place of ``{craft}`` in ``func``'s docstring."""
    func.__doc__ = func.__doc__.replace("{craft}", CRAFT_PARAMETERS)
    return func


@craft_doc
def check_params(m1, m2, r1, r2, debye_length, screening):
    """Validate the craft and plasma; return ``(mu, inv_lam, yukawa)``.

    Parameters
    ----------
    {craft}

    Returns
    -------
    (float, kg; float, 1/m; bool)
        Reduced mass, ``1 / lambda_d`` (0 in vacuum) and whether the law is Yukawa's.
    """
    for name, v in (("m1", m1), ("m2", m2), ("r1", r1), ("r2", r2)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name} = {v!r}: must be finite and positive")
    if not debye_length > 0:  # inf allowed (vacuum); NaN rejected
        raise ValueError(f"debye_length = {debye_length!r}: must be positive (m) or inf")
    yukawa = is_yukawa(screening)
    inv_lam = 0.0 if math.isinf(debye_length) else 1.0 / debye_length
    return reduced_mass(float(m1), float(m2)), inv_lam, yukawa


@craft_doc
@dataclass(frozen=True)
class FreeSpaceProblem:
    """A free-space bang-bang reconfiguration (Section 3.2-3.3, Table 3.1).

    Attributes
    ----------
    d0 : float, m
        Initial centre-to-centre separation (craft at rest).
    d1 : float, m
        Final separation (craft at rest).
    duration : float, s
        Manoeuvre time ``t_max`` of Eq. 3.9.
    {craft}
    """

    d0: float
    d1: float
    duration: float
    m1: float = 50.0
    m2: float = 50.0
    r1: float = 0.5
    r2: float = 0.5
    debye_length: float = 100.0
    screening: str = "dissertation"

    def solve(self, method="semi-analytic"):
        """Solve this problem; see :func:`~coulomb_tether.freespace.solve_bangbang`."""
        from .solve import solve_bangbang

        return solve_bangbang(
            self.d0, self.d1, self.duration, m1=self.m1, m2=self.m2, r1=self.r1,
            r2=self.r2, debye_length=self.debye_length, screening=self.screening,
            method=method,
        )

    def to_dict(self):
        """Plain dict of the fields (SI units)."""
        return asdict(self)


@dataclass(frozen=True)
class BangBangSolution:
    """Voltage and switch time of a bang-bang reconfiguration (Eq. 3.9).

    Attributes
    ----------
    voltage : float, V
        Voltage magnitude ``V`` on each craft (NaN when not converged).
    switch_time : float, s
        Switch time ``t0`` (NaN when not converged).
    converged : bool
        Whether a solution was found.
    message : str
        ``"converged"`` or why no solution was found.
    switch_separation : float, m
        Separation at the switch, where the speed peaks.
    charge1, charge2 : float, C
        Charge magnitudes ``q_i = r_i V / k_c``.
    peak_force : float, N
        Coulomb force magnitude at the start (the largest of the repulsive phase).
    method : str
        ``"semi-analytic"`` or ``"shooting"``.
    iterations : int
        Newton iterations (shooting, including homotopy steps) or iterations of the
        switch-separation root (semi-analytic).
    """

    voltage: float
    switch_time: float
    converged: bool
    message: str
    switch_separation: float = math.nan
    charge1: float = math.nan
    charge2: float = math.nan
    peak_force: float = math.nan
    method: str = "semi-analytic"
    iterations: int = 0

    def to_dict(self):
        """JSON-ready dict; keys ``voltage`` (V), ``switch_time`` (s), ``converged``,
        ``message`` and the other attributes (SI units)."""
        out = asdict(self)
        for k, v in out.items():
            if isinstance(v, float) and not math.isfinite(v):
                out[k] = None
        return out


def problem_from_dict(data, *, d1=None, duration=None, debye_length=None):
    """Build a :class:`FreeSpaceProblem` from a scenario dict (TOML layout).

    Parameters
    ----------
    data : dict
        ``{"craft": {"mass": [m1, m2], "radius": [r1, r2]}, "freespace": {"d0": ...,
        "d1": ..., "duration": ..., "debye_length": ..., "screening": ...}}`` in kg, m,
        s (the layout of ``scenarios/freespace-*.toml``; ``screening`` is
        ``"dissertation"`` or ``"yukawa"``, default ``"dissertation"``).
        ``configuration``, when present, must be ``"freespace"``.
    d1 : float, m, optional
        Override of ``freespace.d1``.
    duration : float, s, optional
        Override of ``freespace.duration``.
    debye_length : float, m, optional
        Override of ``freespace.debye_length``.

    Returns
    -------
    FreeSpaceProblem
    """
    cfg = data.get("configuration", "freespace")
    if cfg != "freespace":
        raise ScenarioError("configuration", "expected 'freespace'", cfg)
    craft = data.get("craft", {})
    fs = data.get("freespace", {})
    try:
        mass = [float(v) for v in craft["mass"]]
        radius = [float(v) for v in craft["radius"]]
    except KeyError as exc:
        raise ScenarioError(f"craft.{exc.args[0]}", "required key missing") from None
    for key, vals in (("craft.mass", mass), ("craft.radius", radius)):
        if len(vals) != 2:
            raise ScenarioError(key, "expected two values (craft 1, craft 2)", vals)
        for i, v in enumerate(vals):
            if not (math.isfinite(v) and v > 0):
                raise ScenarioError(f"{key}[{i}]", "must be finite and positive", v)
    vals = {}
    for key, override in (("d0", None), ("d1", d1), ("duration", duration),
                          ("debye_length", debye_length)):
        v = override if override is not None else fs.get(key)
        if v is None:
            raise ScenarioError(f"freespace.{key}", "required key missing")
        v = float(v)
        if not (v > 0 and (math.isfinite(v) or key == "debye_length")):
            raise ScenarioError(f"freespace.{key}", "must be finite and positive", v)
        vals[key] = v
    screening = fs.get("screening", "dissertation")
    if screening not in SCREENINGS:
        raise ScenarioError("freespace.screening", "expected one of "
                            + ", ".join(repr(s) for s in SCREENINGS), screening)
    return FreeSpaceProblem(
        d0=vals["d0"], d1=vals["d1"], duration=vals["duration"], m1=mass[0],
        m2=mass[1], r1=radius[0], r2=radius[1], debye_length=vals["debye_length"],
        screening=screening,
    )
