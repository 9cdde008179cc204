"""``ctether sphere`` and ``ctether sphere-map``: discretized spheres vs point charges.

Thin layer over :mod:`coulomb_tether.electrostatics` (chapter 2): parse, validate,
call the API, print or write.
"""

import json
import math

from ..errors import ScenarioError
from . import check_figure_path, positive

#: Accepted mesh sizes on the command line, deg (below 0.5 deg a map gets slow).
MESH_RANGE = (0.5, 90.0)


def register(subparsers):
    """Add the ``sphere`` and ``sphere-map`` subcommands to ``subparsers``."""
    p = subparsers.add_parser(
        "sphere",
        help="Coulomb force between two charged spheres: discretized vs point charge",
        description="Force on sphere 2 along the line of centres (N) from the "
        "discretized-sphere model (Eq. 2.5, 2.8) and the point-charge model (Eq. 2.6, "
        "2.9), and the Eq. 2.10 percentage error. SI units.",
    )
    p.add_argument("--r1", type=float, required=True, help="radius of sphere 1 (m)")
    p.add_argument("--r2", type=float, required=True, help="radius of sphere 2 (m)")
    p.add_argument("--distance", type=float, required=True,
                   help="centre-to-centre distance (m), more than r1 + r2")
    p.add_argument("--q1", type=float, required=True, help="charge of sphere 1 (C), e.g. 1e-6 or -1e-6")
    p.add_argument("--q2", type=float, required=True, help="charge of sphere 2 (C), e.g. -1e-6")
    p.add_argument("--debye", type=float, default=math.inf,
                   help="Debye length (m); default inf (vacuum)")
    p.add_argument("--mesh", type=float, default=10.0,
                   help="mesh size d psi = d theta (deg), default 10")
    p.add_argument("--screening", choices=("dissertation", "yukawa"),
                   default="dissertation",
                   help="Debye factor exp(-s/l) as Eq. 2.8 (default) or the Yukawa "
                   "gradient (1 + s/l) exp(-s/l)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_sphere)

    p = subparsers.add_parser(
        "sphere-map",
        help="Fig. 2.6 error map over d/lambda_d and d/r (NetCDF and figure)",
        description="Eq. 2.10 error of the point-charge model against the "
        "discretized-sphere model for two equal spheres, over d/lambda_d "
        "(panel a: 0.1-1, panel b: 0.1-5) and d/r (2.5-10).",
    )
    p.add_argument("--panel", choices=("a", "b"), default="a", help="Fig. 2.6 panel")
    p.add_argument("--mesh", type=float, default=10.0, help="mesh size (deg), default 10")
    p.add_argument("--n", type=int, default=41, help="grid points per axis, default 41")
    p.add_argument("--screening", choices=("dissertation", "yukawa"),
                   default="dissertation", help="Debye factor (see `ctether sphere`)")
    p.add_argument("--out", required=True, help="output NetCDF file (.nc)")
    p.add_argument("--plot", help="also write the contour figure (e.g. .png)")
    p.set_defaults(func=_sphere_map)


def _finite(key, value, unit):
    if not math.isfinite(value):
        raise ScenarioError(key, f"must be finite ({unit})", value)


def _mesh(value):
    lo, hi = MESH_RANGE
    if not (math.isfinite(value) and lo <= value <= hi):
        raise ScenarioError("--mesh", f"must be between {lo:g} and {hi:g} (deg)", value)


def _sphere(args):
    from ..electrostatics import sphere_force

    positive("--r1", args.r1, "m")
    positive("--r2", args.r2, "m")
    positive("--distance", args.distance, "m")
    if args.distance <= args.r1 + args.r2:
        raise ScenarioError(
            "--distance", f"spheres overlap: must exceed r1 + r2 = {args.r1 + args.r2:g} m",
            args.distance,
        )
    _finite("--q1", args.q1, "C")
    _finite("--q2", args.q2, "C")
    for key, q in (("--q1", args.q1), ("--q2", args.q2)):
        if q == 0.0:
            raise ScenarioError(key, "must be nonzero: the relative error of Eq. 2.10 "
                                "is undefined for a zero force (C)", q)
    if math.isnan(args.debye) or not args.debye > 0.0:
        raise ScenarioError("--debye", "must be positive (m), or inf for vacuum", args.debye)
    _mesh(args.mesh)
    res = sphere_force(args.r1, args.r2, args.distance, args.q1, args.q2, args.debye,
                       args.mesh, screening=args.screening)
    if args.json:
        print(json.dumps(res.to_dict()))
        return 0
    where = "vacuum" if math.isinf(args.debye) else f"Debye length {args.debye:g} m"
    print(f"two spheres, r1 = {args.r1:g} m, r2 = {args.r2:g} m, d = {args.distance:g} m, "
          f"{where}, mesh {res.mesh_deg:g} deg ({res.n_elements} elements per sphere)")
    print(f"discretized force on sphere 2: {res.discretized:.6e} N")
    print(f"point-charge force on sphere 2: {res.point:.6e} N")
    print(f"error (Eq. 2.10): {res.error_percent:.4f} %")
    return 0


def _sphere_map(args):
    from ..electrostatics import error_map
    from ..io import write_dataset

    check_figure_path(args.plot)
    _mesh(args.mesh)
    if not 2 <= args.n <= 401:
        raise ScenarioError("--n", "must be between 2 and 401", args.n)
    if not args.out.endswith(".nc"):
        raise ScenarioError("--out", "expected a .nc file", args.out)
    ds = error_map(args.panel, n=args.n, mesh_deg=args.mesh, screening=args.screening)
    write_dataset(ds, args.out)
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from ..figures.electrostatics import plot_error_map
        from ..io import write_figure

        fig, ax = plt.subplots(figsize=(6.0, 4.5))
        plot_error_map(ds, ax=ax)
        write_figure(fig, args.plot)
        plt.close(fig)
    e = ds["error_percent"]
    print(f"Fig. 2.6({args.panel}): {args.n} x {args.n} cells, mesh {ds.attrs['mesh_deg']:g} "
          f"deg; error from {float(e.min()):.4g} % to {float(e.max()):.4g} %")
    print(f"wrote {args.out}" + (f" and {args.plot}" if args.plot else ""))
    return 0
