"""``ctether stability``: Hurwitz and Rosenbrock certificates of a reconfiguration.

Thin layer over :func:`coulomb_tether.stability.reconfiguration.certificate`.
"""

from . import plan_outputs, print_json


def register(subparsers):
    """Add the ``stability`` subcommand to ``subparsers``."""
    from .core import _scenario_args

    p = subparsers.add_parser(
        "stability", help="Hurwitz and Rosenbrock bounds on L'_ref/L_ref for a scenario",
        description="For the scenario's gains: the interval of k = L'_ref/L_ref (1/rad, "
        "i.e. (dL_ref/dt) / (Omega L_ref)) around 0 where the frozen linear system is "
        "Hurwitz (hurwitz_k) and where Rosenbrock's test for a constant-rate manoeuvre "
        "holds (rosenbrock_k, Eq. 6.19-6.24), each [lo, hi] with null for an unbounded "
        "side (null for both when the gains fail at k = 0); the range of k the "
        "scenario's reference profile visits (profile_k); and certified: true when "
        "profile_k lies strictly inside rosenbrock_k. Kulla's tether limit is "
        "k <= 0.75 (Eq. 6.25).")
    _scenario_args(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--plot", metavar="FILE.png",
                   help="write the bounds in the (L_ref [m], L'_ref [m/rad]) plane with "
                   "the profile's path (Figs. 6.4, 9.2, 9.4)")
    p.set_defaults(func=cmd_stability)


def cmd_stability(args):
    from .. import io
    from ..stability.reconfiguration import certificate

    from .core import _load

    plan = plan_outputs({"--plot": (args.plot, io.FIGURE)},
                        inputs={"scenario": args.scenario})
    scenario = _load(args)
    cert = certificate(scenario)
    d = cert.to_dict()
    if "--plot" in plan:
        with plan.transaction() as tx:
            fig = _figure(scenario, cert)
            try:
                tx.write_figure("--plot", fig)
            finally:
                import matplotlib.pyplot as plt

                plt.close(fig)
    if args.json:
        print_json(d, "stability:", indent=2)
        return 0

    def text(pair):
        if pair is None:
            return "none (the gains fail at k = 0)"
        return "[" + ", ".join("-inf" if v is None and i == 0 else "+inf" if v is None
                               else f"{v:+.4f}" for i, v in enumerate(pair)) + "]"

    print(f"{scenario.name}: {scenario.configuration} configuration, k = L'_ref/L_ref "
          "in 1/rad")
    print(f"  Hurwitz k      = {text(d['hurwitz_k'])}")
    print(f"  Rosenbrock k   = {text(d['rosenbrock_k'])}")
    print(f"  profile k      = {text(d['profile_k'])}")
    print(f"  certified      : {'yes' if d['certified'] else 'NO'}")
    if "--plot" in plan:
        print(f"  wrote {plan.path('--plot')}")
    return 0


def _figure(scenario, cert):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from ..figures.stability import rate_bounds
    from ..profiles import from_scenario
    from ..stability.reconfiguration import KULLA

    profile = from_scenario(scenario)
    omega = scenario.orbit.omega
    t = np.linspace(profile.start, profile.start + max(profile.duration, 1.0), 2001)
    L, Ld, _ = profile.evaluate(t)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    rate_bounds(cert.hurwitz_k, cert.rosenbrock_k, ax=ax,
                l_ref=(0.0, 1.4 * max(profile.L0, profile.L1)), kulla=KULLA,
                path=(L, Ld / omega), title=scenario.title)
    return fig
