"""``ctether bangbang`` and ``ctether bangbang-map``: chapter 3 free-space manoeuvres.

Thin layer over :mod:`coulomb_tether.freespace`: parse and validate (errors name the
option), call the API, print or write.
"""

import math
import re

from ..errors import ScenarioError
from . import (SCREENING_CHOICES, NoSolution, check_finite, plan_outputs, positive,
               print_json)

_TIME_UNITS = {"s": 1.0, "min": 60.0, "h": 3600.0, "d": 86400.0}
_TIME_RE = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[-+]?inf|nan)"
                      r"\s*(s|min|h|d)?\s*$", re.IGNORECASE)

# Table 3.1, equal-mass craft
_DEFAULTS = {"m1": 50.0, "m2": 50.0, "r1": 0.5, "r2": 0.5, "d0": 2.0, "debye": 100.0}


def parse_time(text, key="--time"):
    """Seconds from ``"14400"``, ``"30min"``, ``"4h"``, ``"0.5d"`` (finite, positive)."""
    m = _TIME_RE.match(str(text))
    if not m:
        raise ScenarioError(key, "expected a time in seconds or with a suffix s, min, h, d "
                            "(e.g. 4h)", text)
    value = float(m.group(1)) * _TIME_UNITS[(m.group(2) or "s").lower()]
    if not (math.isfinite(value) and value > 0):
        raise ScenarioError(key, "must be finite and positive (s)", text)
    return value


def _load_scenario(name):
    """A built-in ``freespace-*`` scenario or a TOML file, validated, as a dict."""
    from ..scenario import load_scenario

    try:
        return load_scenario(name).to_dict()
    except ScenarioError as exc:  # say which option brought the faulty scenario in
        raise ScenarioError("--scenario", str(exc), name) from None


def _craft(args):
    """Masses, radii and Debye length: scenario, overridden by explicit options."""
    vals = dict(_DEFAULTS)
    fs = {}
    if args.scenario is not None:
        from ..freespace import problem_from_dict

        if not args.scenario.strip():
            raise ScenarioError("--scenario", "empty: give a built-in freespace scenario "
                                "name or a TOML file", args.scenario)
        data = _load_scenario(args.scenario)
        if data.get("configuration") != "freespace":
            raise ScenarioError("--scenario", f"a {data.get('configuration')} scenario; "
                                "expected a freespace one (e.g. freespace-equal-mass)",
                                args.scenario)
        p = problem_from_dict(data)
        vals.update(m1=p.m1, m2=p.m2, r1=p.r1, r2=p.r2, d0=p.d0, debye=p.debye_length)
        fs = data.get("freespace", {})
    for key in ("m1", "m2", "r1", "r2"):
        if getattr(args, key) is not None:
            vals[key] = positive(f"--{key}", getattr(args, key))
    if args.debye is not None:
        vals["debye"] = positive("--debye", args.debye, allow_inf=True)
    return vals, fs


def _radii_source(args):
    """Where the radii came from, for an error message: the scenario or the defaults."""
    if args.r1 is not None and args.r2 is not None:
        return ""
    return f" (radii of --scenario {args.scenario})" if args.scenario else \
        " (default radii)"


def _add_craft_options(p):
    p.add_argument("--scenario", metavar="NAME|FILE.toml",
                   help="take craft, d0 and the Debye length from a freespace scenario "
                   "(e.g. freespace-gluon-deputy); explicit options override it")
    p.add_argument("--debye", type=float, help="Debye length lambda_d in m, or inf "
                   "(default 100)")
    p.add_argument("--m1", type=float, help="mass of craft 1 in kg (default 50, Table 3.1)")
    p.add_argument("--m2", type=float, help="mass of craft 2 in kg (default 50)")
    p.add_argument("--r1", type=float, help="radius of craft 1 in m (default 0.5)")
    p.add_argument("--r2", type=float, help="radius of craft 2 in m (default 0.5)")
    p.add_argument("--method", choices=("semi-analytic", "shooting"), default="semi-analytic",
                   help="energy quadrature (default) or the dissertation's shooting method")
    p.add_argument("--screening", choices=SCREENING_CHOICES, default="dissertation",
                   metavar="LAW", help="one of %(choices)s. 'dissertation': exp(-d/lambda_d)/d^2 as Eq. 3.6 (default); 'yukawa': "
                   "(1 + d/lambda_d) exp(-d/lambda_d)/d^2 (same names as the scenario's "
                   "plasma.screening and 'ctether sphere')")


def register(subparsers):
    """Add ``bangbang`` and ``bangbang-map`` to the ``ctether`` parser."""
    p = subparsers.add_parser(
        "bangbang", help="voltage and switch time of a free-space bang-bang manoeuvre",
        description="Solve Eqs. 3.8-3.9 for the voltage V on each craft and the switch "
        "time t0 that take two craft from rest at d0 to rest at d1 in the given time. "
        "SI units; craft default to Table 3.1 (equal masses).",
    )
    p.add_argument("--d0", type=float, help="initial separation in m (default 2)")
    p.add_argument("--d1", type=float, help="final separation in m")
    p.add_argument("--time", help="manoeuvre time: seconds, or with suffix s/min/h/d")
    _add_craft_options(p)
    p.add_argument("--json", action="store_true", help="print one JSON object (SI units); "
                   "with no solution it is still printed, converged false, the values "
                   "null and the reason in 'message', and the exit code is 4")
    p.set_defaults(func=_bangbang)

    q = subparsers.add_parser(
        "bangbang-map", help="log10-voltage map of free-space bang-bang manoeuvres",
        description="Voltage and switch time over manoeuvre times and final (or initial) "
        "separations, written as NetCDF (Figs. 3.6-3.8). Give --d0 D --d1 START STOP for "
        "a final-separation map, or --d0 START STOP --increment DD for an "
        "initial-separation map.",
    )
    q.add_argument("--d0", type=float, nargs="+", metavar="M",
                   help="initial separation in m, or START STOP with --increment")
    q.add_argument("--d1", type=float, nargs=2, metavar=("START", "STOP"),
                   help="range of final separations in m")
    q.add_argument("--increment", type=float, help="d1 - d0 in m (initial-separation map)")
    q.add_argument("--time", nargs=2, metavar=("START", "STOP"), default=["1h", "24h"],
                   help="range of manoeuvre times (suffix s/min/h/d; default 1h 24h)")
    q.add_argument("--n", type=int, nargs=2, default=[100, 100], metavar=("NX", "NT"),
                   help="grid points along separation and time (default 100 100)")
    _add_craft_options(q)
    q.add_argument("--out", required=True, help="output NetCDF file")
    q.add_argument("--plot", help="also write the contour figure (PNG, PDF, SVG)")
    q.set_defaults(func=_bangbang_map)


def _bangbang(args):
    from ..freespace import solve_bangbang

    vals, fs = _craft(args)
    d0 = positive("--d0", args.d0) if args.d0 is not None else vals["d0"]
    d1 = args.d1 if args.d1 is not None else fs.get("d1")
    if d1 is None:
        raise ScenarioError("--d1", "required (final separation in m)")
    d1 = positive("--d1", d1)
    if args.time is not None:
        t = parse_time(args.time)
    elif "duration" in fs:
        t = positive("--time", fs["duration"])
    else:
        raise ScenarioError("--time", "required (manoeuvre time, e.g. 4h)")
    if d1 == d0:
        raise ScenarioError("--d1", "must differ from --d0", d1)
    if d0 <= vals["r1"] + vals["r2"]:
        raise ScenarioError("--d0", f"the spheres overlap: must exceed --r1 + --r2 = "
                            f"{vals['r1'] + vals['r2']:g} m{_radii_source(args)}", d0)
    sol = solve_bangbang(d0, d1, t, m1=vals["m1"], m2=vals["m2"], r1=vals["r1"],
                         r2=vals["r2"], debye_length=vals["debye"], method=args.method,
                         screening=args.screening)
    if args.json:
        print_json(sol.to_dict(), "bangbang:")  # null: no value (converged is false)
    if not sol.converged:
        raise NoSolution(f"bangbang: no solution: {sol.message}")
    if not args.json:
        check_finite(sol.to_dict(), "bangbang:")
        print(f"V  = {sol.voltage:.6g} V (10^{math.log10(sol.voltage):.3f} V)")
        print(f"t0 = {sol.switch_time:.6g} s ({sol.switch_time / t:.4f} of t_max = {t:g} s)")
        print(f"switch separation {sol.switch_separation:.6g} m; charges "
              f"{sol.charge1:.4g} C, {sol.charge2:.4g} C; method {sol.method}")
    return 0


def _bangbang_map(args):
    import numpy as np

    from ..freespace import voltage_map
    from ..io import FIGURE, NETCDF

    plan = plan_outputs({"--out": (args.out, NETCDF), "--plot": (args.plot, FIGURE)},
                        inputs={"--scenario": args.scenario})
    vals, fs = _craft(args)
    nx, nt = args.n
    for key, n in (("--n", nx), ("--n", nt)):
        if n < 2 or n > 5000:
            raise ScenarioError(key, "grid sizes must be between 2 and 5000", n)
    t_lo, t_hi = parse_time(args.time[0]), parse_time(args.time[1])
    if not t_hi > t_lo:
        raise ScenarioError("--time", "STOP must exceed START", args.time)
    times = np.linspace(t_lo, t_hi, nt)
    kw = dict(m1=vals["m1"], m2=vals["m2"], r1=vals["r1"], r2=vals["r2"],
              debye_length=vals["debye"], method=args.method,
              screening=args.screening)
    d0 = args.d0 if args.d0 is not None else [vals["d0"]]
    for v in d0:
        positive("--d0", v)
    if args.increment is not None:
        if args.d1 is not None:
            raise ScenarioError("--increment", "give either --d1 START STOP or --increment")
        if len(d0) != 2 or not d0[1] > d0[0]:
            raise ScenarioError("--d0", "with --increment give START STOP (STOP > START)", d0)
        inc = float(args.increment)
        if not (math.isfinite(inc) and inc != 0):
            raise ScenarioError("--increment", "must be finite and non-zero (m)", inc)
        ds = voltage_map(np.linspace(d0[0], d0[1], nx), times, increment=inc, **kw)
    else:
        if len(d0) != 1:
            raise ScenarioError("--d0", "give one value with --d1 START STOP", d0)
        if args.d1 is None:
            raise ScenarioError("--d1", "required: START STOP of the final separation (m)")
        lo, hi = (positive("--d1", v) for v in args.d1)
        if not hi > lo:
            raise ScenarioError("--d1", "STOP must exceed START", args.d1)
        ds = voltage_map(d0[0], times, d1=np.linspace(lo, hi, nx), **kw)
    v = ds["voltage"].values
    finite = v[np.isfinite(v)]
    if not finite.size:
        raise NoSolution(f"bangbang-map: no point of the map has a solution "
                         f"({ds.attrs['n_no_solution']} without one, {ds.attrs['n_failed']} "
                         f"unconverged, of {v.size}); nothing written")
    # the dataset and the figure are renamed into place together, after both are written
    with plan.transaction() as tx:
        tx.write_dataset("--out", ds)
        if "--plot" in plan:
            import matplotlib.pyplot as plt

            from ..figures.freespace import plot_voltage_map

            fig, ax = plt.subplots(figsize=(6, 4.5))
            try:
                plot_voltage_map(ds, ax=ax)
                tx.write_figure("--plot", fig)
            finally:
                plt.close(fig)
    rng = f"{finite.min():.4g} .. {finite.max():.4g} V"
    print(f"wrote {args.out}: {v.size} points, voltage {rng}, "
          f"{ds.attrs['n_failed']} unconverged, {ds.attrs['n_no_solution']} without a "
          f"solution ({args.method})")
    return 0
