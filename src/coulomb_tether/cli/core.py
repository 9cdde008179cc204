"""Core subcommands: scenarios, show, simulate, analyze, reproduce."""

import sys
import time
import tomllib
from pathlib import Path

from ..errors import ScenarioError


def register(sub):
    p = sub.add_parser("scenarios", help="list the built-in scenarios",
                       description="List the built-in scenarios with a one-line description.")
    p.set_defaults(func=cmd_scenarios)

    p = sub.add_parser("show", help="print a scenario (built-in or file) as TOML",
                       description="Print a built-in scenario or a scenario file as TOML, "
                       "ready to copy and edit; the scenario is validated first.")
    p.add_argument("name", metavar="NAME|FILE.toml",
                   help="built-in scenario name (see 'ctether scenarios') or the path of "
                   "a scenario TOML file")
    p.add_argument("--resolved", action="store_true",
                   help="print every key, defaults included, with its unit, range and "
                   "meaning")
    p.set_defaults(func=cmd_show)

    p = sub.add_parser(
        "simulate", help="simulate a scenario (linear and/or nonlinear)",
        description="Simulate a scenario with the nonlinear model (Encke relative form by "
        "default) and the linearised model, print a summary, and optionally write the "
        "dataset (NetCDF) and a figure.")
    _scenario_args(p)
    p.add_argument("--model", choices=("both", "linear", "nonlinear"), default="both",
                   help="which models to run (default: both)")
    p.add_argument("--engine", choices=("numba", "scipy", "heyoka"), default="numba",
                   help="nonlinear propagation engine (default: numba, a Taylor series for "
                   "the relative form and the linear models, Verner 9(8) for the inertial form; scipy: "
                   "solve_ivp on the same right-hand side, an independent integrator, not "
                   "an independent model; heyoka is optional and falls back to numba when "
                   "missing)")
    p.add_argument("--out", metavar="FILE.nc", help="write the dataset as NetCDF")
    p.add_argument("--plot", metavar="FILE.png", help="write a figure of the time histories")
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser(
        "analyze", help="linear analysis: Q_ref, characteristic polynomial, stability",
        description="Equilibrium charge, closed-loop characteristic polynomial, "
        "eigenvalues (units of Omega), Routh-Hurwitz verdict, steady-state offsets.")
    _scenario_args(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_analyze)

    p = sub.add_parser(
        "reproduce", help="build the reproduction report (index.html)",
        description="Regenerate the dissertation's figures and quoted numbers into a "
        "self-contained HTML page, DIR/index.html.")
    p.add_argument("--out", metavar="DIR", default="report",
                   help="output folder (default: ./report)")
    p.add_argument("--full", action="store_true",
                   help="use the dissertation's full resolution (slower)")
    p.add_argument("--only", metavar="KEY", action="append",
                   help="build only the entries whose key starts with KEY (repeatable)")
    p.add_argument("--workers", metavar="N", type=int,
                   help="worker processes building entries side by side (default: the "
                   "usable cores, at most 2; 1 builds in this process)")
    p.set_defaults(func=cmd_reproduce)


def _scenario_args(p):
    p.add_argument("scenario", metavar="NAME|FILE.toml",
                   help="built-in scenario name or path of a scenario TOML file")
    p.add_argument("--set", metavar="KEY=VALUE", action="append", default=[],
                   help="override a dotted key with one TOML value, e.g. "
                   "--set craft.mass=[100.0,400.0] (repeatable)")
    p.add_argument("--unset", metavar="KEY", action="append", default=[],
                   help="remove a dotted key, which then takes its default (if any), "
                   "e.g. --unset control.C1 --unset control.C2 --set control.n=12.0 "
                   "--set control.alpha=2.28 (repeatable; applied before --set)")


def _set_value(key, text):
    """The one TOML value of ``--set KEY=TEXT``; anything more is refused."""
    # "v = TEXT" parsed as a document would let a newline smuggle in more keys or
    # tables ("1\n[orbit]\nomega = 1"), silently dropped or applied elsewhere
    if "\n" in text or "\r" in text:
        raise ScenarioError(key, "--set takes one value on one line", text)
    try:
        doc = tomllib.loads(f"v = {text.strip()}")
    except tomllib.TOMLDecodeError:
        raise ScenarioError(key, "not a TOML value (quote strings: "
                            "--set simulation.dynamics='\"inertial\"')", text) from None
    except ValueError:                  # Python's limit on the digits of an integer
        raise ScenarioError(key, "is an integer with more than "
                            f"{sys.get_int_max_str_digits()} digits", text) from None
    if list(doc) != ["v"]:
        raise ScenarioError(key, "--set takes exactly one TOML value", text)
    return doc["v"]


def _load(args):
    from ..scenario import load_scenario

    scenario = load_scenario(args.scenario)
    changes = {}
    for item in args.set:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ScenarioError("--set", "expected KEY=VALUE", item)
        changes[key.strip()] = _set_value(key.strip(), value)
    remove = [key.strip() for key in args.unset]
    return scenario.replace(changes, remove=remove) if changes or remove else scenario


def cmd_scenarios(args):
    from ..scenario import builtin_names, builtin_text

    names = builtin_names()
    width = max(len(n) for n in names)
    for name in names:
        title = tomllib.loads(builtin_text(name)).get("title", "")
        print(f"{name:<{width}}  {title}")
    return 0


def cmd_show(args):
    from ..scenario import load_scenario, scenario_text

    scenario = load_scenario(args.name)              # validate before showing
    text = scenario.to_toml() if args.resolved else scenario_text(args.name)[0]
    print(text, end="" if text.endswith("\n") else "\n")
    return 0


def cmd_simulate(args):
    import numpy as np

    from .. import io
    from ..simulation import simulate_arrays

    from . import plan_outputs

    plan = plan_outputs({"--out": (args.out, io.NETCDF), "--plot": (args.plot, io.FIGURE)},
                        inputs={"scenario": args.scenario})
    scenario = _load(args)
    t0 = time.perf_counter()
    # the arrays, written by io's own NetCDF writer: no xarray nor pandas unless plotting
    ds = simulate_arrays(scenario, model=args.model, engine=args.engine)
    elapsed = time.perf_counter() - t0
    angles = [v for v in ("psi", "theta", "phi") if v in ds]
    models = list(ds["model"].values) if "model" in ds.dims else [args.model]
    duration = float(ds["time"].values[-1])
    ref = scenario.reference
    length = (f"L_ref = {ref.L0:g} m" if ref.kind == "constant" else
              f"L_ref = {ref.L0:g} -> {ref.L1:g} m ({ref.kind}, {ref.duration / 86400:g} "
              f"days from t = {ref.get('start', 0.0):g} s)")
    lines = [f"{scenario.name}: {scenario.configuration} tether, {length}, "
             f"{duration / 86400:g} days, {ds.sizes['time']} samples ({elapsed:.2f} s)",
             f"  Q_ref = {ds.attrs['Q_ref']:.6g} C^2 at L0"]
    times = ds["time"].values
    tail = times >= 0.9 * duration
    for i, m in enumerate(models):
        def col(name):
            values = ds[name].values
            return values[i] if ds[name].dims[0] == "model" else values

        parts = [f"dL = {col('dL')[-1]:+.4g} m"]
        parts += [f"{a} = {col(a)[-1]:+.4g} rad" for a in angles]
        parts.append(f"q1 = {col('q1')[-1] * 1e6:.5g} uC")
        resid = float(np.abs(col("dL")[tail]).max())
        lines.append(f"  {m:>9} final: " + ", ".join(parts)
                     + f"; max|dL| over last 10 %: {resid:.3g} m")
        if "saturated" in ds and col("saturated").max() > 0:
            # sample-weighted: the fraction of samples clipped, times the duration
            frac = float(col("saturated").mean())
            first = float(times[int(np.argmax(col("saturated")))])
            lines.append(f"  {m:>9} charge limit control.q_max active on {frac:.1%} of "
                         f"the samples (about {frac * duration / 3600:.3g} h), first at "
                         f"t = {first:.6g} s")
    # the dataset and the figure are renamed into place together, after both are written
    with plan.transaction() as tx:
        if "--out" in plan:
            tx.write_dataset("--out", ds)
        if "--plot" in plan:
            import matplotlib.pyplot as plt

            from ..figures.timeseries import time_histories

            thrusts = [f for f in ("F1", "F2", "F3") if f in ds]
            fig = time_histories(ds.to_xarray(), ["dL", *angles, "q1", *thrusts],
                                 title=scenario.title)
            try:
                tx.write_figure("--plot", fig)
            finally:
                plt.close(fig)
    lines += [f"  wrote {plan.path(k)}" for k in ("--out", "--plot") if k in plan]
    print("\n".join(lines))
    return 0


def cmd_analyze(args):
    from ..analysis import analyze

    from . import check_finite, print_json

    scenario = _load(args)
    d = check_finite(analyze(scenario).to_dict(), "analyze:")
    if args.json:
        print_json(d, "analyze:", indent=2)
        return 0
    print(f"{scenario.name}: {d['configuration']} configuration")
    print(f"  Q_ref (controller)  = {d['Q_ref']:.6e} C^2")
    print(f"  Q_ref linearised    = {d['Q_ref_linearized']:.6e} C^2")
    print(f"  Q_ref exact         = {d['Q_ref_exact']:.6e} C^2")
    print("  gains (nondim.)     = " + ", ".join(f"{k}~ = {v:.6g}" for k, v in d["gains"].items()))
    print("  char. polynomial    = " + _poly_text(d["char_poly"]))
    print("  eigenvalues [Omega] = " + ", ".join(f"{re:+.4f}{im:+.4f}j" for re, im in d["eigenvalues"]))
    print(f"  Routh-Hurwitz       : {'stable' if d['hurwitz'] else 'NOT stable'}")
    for mode, v in d["decoupled"].items():
        print(f"  decoupled {mode:<9} : " + _poly_text(v["char_poly"]))
    if "srp_offsets" in d:
        print("  SRP offsets (linear): " + ", ".join(
            f"{k} = {v:.4g}" for k, v in d["srp_offsets"].items()))
    if d["steady_state_offsets"]:
        print("  steady-state offsets: " + ", ".join(
            f"{k} = {v:.4g}" for k, v in d["steady_state_offsets"].items()))
    return 0


def _poly_text(coeffs):
    n = len(coeffs) - 1
    terms = []
    for k, c in enumerate(coeffs):
        p = n - k
        if c == 0:
            continue
        var = "" if p == 0 else ("l" if p == 1 else f"l^{p}")
        terms.append(f"{c:+.6g}{' ' + var if var else ''}")
    return " ".join(terms)


def cmd_reproduce(args):
    from ..io import HTML
    from ..report.build import build_report, default_jobs

    from . import plan_outputs

    if not args.out.strip():
        raise ScenarioError("--out", "empty path: give a folder", args.out)
    if args.workers is not None and args.workers < 1:
        raise ScenarioError("--workers", "must be at least 1", args.workers)
    plan_outputs({"--out": (Path(args.out) / "index.html", HTML)})  # before the build
    jobs = default_jobs() if args.workers is None else args.workers
    path = build_report(args.out, full=args.full, only=args.only, progress=True, jobs=jobs)
    print(f"wrote {path}")
    return 0
