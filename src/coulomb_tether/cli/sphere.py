"""``ctether sphere`` and ``ctether sphere-map``: discretized spheres vs point charges.

Thin layer over :mod:`coulomb_tether.electrostatics` (chapter 2): parse, validate,
call the API, print or write.
"""

import math

from ..errors import ScenarioError
from . import (SCREENING_CHOICES, NonFiniteResult, check_finite, in_range, plan_outputs,
               positive, print_json)

#: Accepted mesh sizes on the command line, deg (below 0.5 deg a map gets slow). A mesh
#: must divide 180 deg into whole rings: 180 / mesh_deg rings of latitude.
MESH_RANGE = (0.5, 90.0)

# Physical ranges of the options. With them every force stays a normal double:
# k_c q1 q2 / d^2 >= 9e9 * 1e-40 / 1e18 ~ 1e-48 N before screening, and the Debye
# factor exp(-d/lambda_d) >= exp(-500) ~ 1e-217, far from under- or overflow.
RADIUS_RANGE = (1e-6, 1e6)       # m
DISTANCE_MAX = 1e9               # m
CHARGE_RANGE = (1e-20, 1e3)      # C, magnitude
MAX_D_OVER_DEBYE = 500.0


def register(subparsers):
    """Add the ``sphere`` and ``sphere-map`` subcommands to ``subparsers``."""
    p = subparsers.add_parser(
        "sphere",
        help="Coulomb force between two charged spheres: discretized vs point charge",
        description="Force on sphere 2 along the line of centres (N) from the "
        "discretized-sphere model (Eq. 2.5, 2.8) and the point-charge model (Eq. 2.6, "
        "2.9), and the Eq. 2.10 percentage error. SI units.",
    )
    p.add_argument("--r1", type=float, required=True, help="radius of sphere 1 (m), 1e-6 to 1e6")
    p.add_argument("--r2", type=float, required=True, help="radius of sphere 2 (m), 1e-6 to 1e6")
    p.add_argument("--distance", type=float, required=True,
                   help="centre-to-centre distance (m), more than r1 + r2, at most 1e9")
    p.add_argument("--q1", type=float, required=True, help="charge of sphere 1 (C), e.g. 1e-6 or -1e-6; magnitude 1e-20 to 1e3")
    p.add_argument("--q2", type=float, required=True, help="charge of sphere 2 (C), e.g. -1e-6; magnitude 1e-20 to 1e3")
    p.add_argument("--debye", type=float, default=math.inf,
                   help="Debye length (m), at least distance/500; default inf (vacuum)")
    p.add_argument("--mesh", type=float, default=10.0,
                   help="mesh size d psi = d theta (deg), 0.5 to 90, dividing 180 into whole "
                   "rings (180/mesh an integer); default 10")
    p.add_argument("--screening", choices=SCREENING_CHOICES,
                   default="dissertation", metavar="LAW",
                   help="one of %(choices)s: Debye factor exp(-s/l) as Eq. 2.8 (default) or the Yukawa "
                   "gradient (1 + s/l) exp(-s/l)")
    p.add_argument("--json", action="store_true", help="print one JSON object (forces in "
                   "N, error in %%, the mesh actually used in deg and its element count)")
    p.set_defaults(func=_sphere)

    p = subparsers.add_parser(
        "sphere-map",
        help="Fig. 2.6 error map over d/lambda_d and d/r (NetCDF and figure)",
        description="Eq. 2.10 error of the point-charge model against the "
        "discretized-sphere model for two equal spheres, over d/lambda_d "
        "(panel a: 0.1-1, panel b: 0.1-5) and d/r (2.5-10).",
    )
    p.add_argument("--panel", choices=("a", "b"), default="a", help="Fig. 2.6 panel")
    p.add_argument("--mesh", type=float, default=10.0, help="mesh size (deg) as for `ctether sphere`; default 10")
    p.add_argument("--n", type=int, default=41, help="grid points per axis, default 41")
    p.add_argument("--screening", choices=SCREENING_CHOICES,
                   default="dissertation", metavar="LAW",
                   help="one of %(choices)s: Debye factor (see `ctether sphere`)")
    p.add_argument("--out", required=True, help="output NetCDF file (.nc)")
    p.add_argument("--plot", help="also write the contour figure (e.g. .png)")
    p.set_defaults(func=_sphere_map)


def _mesh(value):
    """The mesh size, deg, refusing one that does not cut 180 deg into whole rings."""
    lo, hi = MESH_RANGE
    if not (math.isfinite(value) and lo <= value <= hi):
        raise ScenarioError("--mesh", f"must be between {lo:g} and {hi:g} (deg)", value)
    rings = 180.0 / value
    n = round(rings)
    if abs(rings - n) > 1e-9 * rings:
        # the model would silently use 180 / round(180 / mesh) instead: say so up front
        near = sorted({k for k in (math.floor(rings), math.ceil(rings))
                       if 180.0 / hi <= k <= 180.0 / lo})
        options = " or ".join(f"{180.0 / k:.6g} ({k} rings)" for k in reversed(near))
        raise ScenarioError("--mesh", "must divide 180 deg into whole rings of latitude; "
                            f"nearest valid: {options}", value)
    return 180.0 / n


def _sphere(args):
    from ..electrostatics import sphere_force

    r1 = in_range("--r1", args.r1, *RADIUS_RANGE, "m")
    r2 = in_range("--r2", args.r2, *RADIUS_RANGE, "m")
    d = positive("--distance", args.distance, "m")
    if d <= r1 + r2:
        raise ScenarioError(
            "--distance", f"spheres overlap: must exceed --r1 + --r2 = {r1 + r2:g} m", d)
    in_range("--distance", d, 0.0, DISTANCE_MAX, "m")
    for key, q in (("--q1", args.q1), ("--q2", args.q2)):
        if q == 0.0:
            raise ScenarioError(key, "must be nonzero: the relative error of Eq. 2.10 "
                                "is undefined for a zero force (C)", q)
        in_range(key, q, *CHARGE_RANGE, "C", magnitude=True)
    if math.isnan(args.debye) or not args.debye > 0.0:
        raise ScenarioError("--debye", "must be positive (m), or inf for vacuum", args.debye)
    if d / args.debye > MAX_D_OVER_DEBYE:
        raise ScenarioError("--debye", f"must be at least --distance / {MAX_D_OVER_DEBYE:g} "
                            f"= {d / MAX_D_OVER_DEBYE:g} m: the Debye factor "
                            "exp(-d/lambda_d) would underflow", args.debye)
    mesh = _mesh(args.mesh)
    res = sphere_force(r1, r2, d, args.q1, args.q2, args.debye, mesh,
                       screening=args.screening)
    out = {**res.to_dict(), "mesh_deg": res.mesh_deg, "n_elements": res.n_elements}
    if args.json:
        print_json(out, "sphere:")
        return 0
    check_finite(out, "sphere:")
    where = "vacuum" if math.isinf(args.debye) else f"Debye length {args.debye:g} m"
    print(f"two spheres, r1 = {r1:g} m, r2 = {r2:g} m, d = {d:g} m, "
          f"{where}, mesh {res.mesh_deg:g} deg ({res.n_elements} elements per sphere)")
    print(f"discretized force on sphere 2: {res.discretized:.6e} N")
    print(f"point-charge force on sphere 2: {res.point:.6e} N")
    print(f"error (Eq. 2.10): {res.error_percent:.4f} %")
    return 0


def _sphere_map(args):
    import numpy as np

    from ..electrostatics import error_map
    from ..io import FIGURE, NETCDF

    plan = plan_outputs({"--out": (args.out, NETCDF), "--plot": (args.plot, FIGURE)})
    mesh = _mesh(args.mesh)
    if not 2 <= args.n <= 401:
        raise ScenarioError("--n", "must be between 2 and 401", args.n)
    ds = error_map(args.panel, n=args.n, mesh_deg=mesh, screening=args.screening)
    e = ds["error_percent"]
    if not np.isfinite(e.values).all():
        raise NonFiniteResult("sphere-map: error_percent is not finite at "
                              f"{int((~np.isfinite(e.values)).sum())} points")
    # the dataset and the figure are renamed into place together, after both are written
    with plan.transaction() as tx:
        tx.write_dataset("--out", ds)
        if "--plot" in plan:
            import matplotlib

            matplotlib.use("Agg")
            import matplotlib.pyplot as plt

            from ..figures.electrostatics import plot_error_map

            fig, ax = plt.subplots(figsize=(6.0, 4.5))
            try:
                plot_error_map(ds, ax=ax)
                tx.write_figure("--plot", fig)
            finally:
                plt.close(fig)
    print(f"Fig. 2.6({args.panel}): {args.n} x {args.n} cells, mesh {ds.attrs['mesh_deg']:g} "
          f"deg; error from {float(e.min()):.4g} % to {float(e.max()):.4g} %")
    print(f"wrote {args.out}" + (f" and {args.plot}" if args.plot else ""))
    return 0
