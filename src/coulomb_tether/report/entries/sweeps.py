"""Report entry beyond the dissertation, made by the sweep machinery: a Monte Carlo
robustness map of the radial tether over its gain design (C1~ = n, alpha), and the
fastest certified and simulated contraction rates across C1~."""

from ...figures import new_figure
from ...figures.sweeps import contraction_limits, robustness_map
from ...studies import fastest_rates
from ..registry import Figure, NoneOf, Row, Section, Within, entry

#: seconds in a day
DAY = 86400.0
#: the map's criterion: |dL| below 1 cm from 2 days on (the runs last 2.5 days)
SETTLE_DL, AFTER, DURATION = 0.01, 2.0 * DAY, 2.5 * DAY
#: Table 4.1's design (Eq. 4.46-4.47)
DESIGN = (12.0, 2.28)
#: the damping design of the reconfiguration scenarios (Table 6.1, radial-contract)
CONTRACT_ALPHA = 1.4


def map_spec(full):
    """The sweep spec of the robustness map (default or full resolution)."""
    if full:
        n = [9.25, 9.5, 9.75, 10.0, 10.5, 11.0, 11.5, 12.0, 13.0, 14.0, 15.0, 16.0]
        alpha = [0.25, 0.5, 0.75, 1.0, 1.4, 1.8, 2.28, 2.75, 3.25, 4.0]
        count, samples = 64, 2001
    else:
        n = [9.5, 10.0, 11.0, 12.0, 14.0, 16.0]
        alpha = [0.5, 1.0, 1.4, 2.28, 3.0, 4.0]
        count, samples = 16, 601
    return {
        "scenario": "radial-regulation",
        "remove": ["control.C1", "control.C2"],
        "set": {"simulation.duration": DURATION, "simulation.samples": samples},
        "grid": {"control.n": n, "control.alpha": alpha},
        "draws": {"count": count, "seed": 2026,
                  "initial.dL": {"uniform": [-1.0, 1.0]},
                  "initial.psi": {"uniform": [-0.1, 0.1]},
                  "initial.theta": {"uniform": [-0.1, 0.1]}},
        "metrics": {"settle_dL": SETTLE_DL},
    }


def _contraction(full):
    from ...scenario import load_scenario

    base = load_scenario("radial-contract")
    c1s = [10.0, 11.0, 12.0, 13.0, 14.0, 16.0] if full else [10.0, 12.0, 14.0, 16.0]
    opts = {"full": True} if full else {"rtol": 0.1}
    limits = []
    for c1 in c1s:
        s = base.replace({"control.n": c1, "control.alpha": CONTRACT_ALPHA},
                         remove=["control.C1", "control.C2"])
        limits.append(fastest_rates(s, model="nonlinear", **opts))
    return c1s, limits


@entry("beyond-sweep-radial", title="Beyond the dissertation: Monte Carlo robustness of "
       "the radial tether over its gain design, and the fastest contractions across C1~",
       chapter=6, order=95.0)
def radial_sweep(ctx):
    from ...sweep import sweep

    spec = map_spec(ctx.full)
    ds = sweep(spec, workers=1)                   # in process: no pool to start
    draws = spec["draws"]
    ok = (ds["status"] == 0) & (ds["settling_time"] <= AFTER)
    cells = ds.sizes["control.n"] * ds.sizes["control.alpha"]
    runs = cells * ds.sizes["draw"]
    c1s, limits = _contraction(ctx.full)
    fig, ax = new_figure(1, 2, width=10.0, height=4.2)
    frac = robustness_map(ds, ok, x=("control.n", "C1~ = n (nondimensional)"),
                          y=("control.alpha", "alpha (nondimensional)"), ax=ax[0, 0],
                          title=f"|dL| < 1 cm after 2 days: {draws['count']} runs per "
                          f"cell, seed {draws['seed']}")
    cap = limits[0].k_cap
    contraction_limits(c1s, [lim.rosenbrock_k and lim.rosenbrock_k[0] for lim in limits],
                       [lim.contraction_k for lim in limits], ax=ax[0, 1], cap=cap,
                       title=f"constant-rate contractions, alpha = {CONTRACT_ALPHA:g}")
    n0, a0 = DESIGN
    design = float(frac.sel({"control.n": n0, "control.alpha": a0}))
    failed = int((ds["status"] != 0).sum())
    unstable = int((ds["hurwitz"].isel(draw=0) == 0).sum())
    rows = [
        Row("Monte Carlo runs of the map", "(not given)",
            f"{runs} ({cells} gain cells x {draws['count']} draws, seed {draws['seed']}; "
            "dL0 ~ U[-1, 1] m, psi0, theta0 ~ U[-0.1, 0.1] rad, 2.5 days)"),
        Row(f"fraction with |dL| < 1 cm after 2 days at C1~ = {n0:g}, alpha = {a0:g} "
            "(Table 4.1)", "(not given)", f"{design:.3g}"),
        Row("gain cells whose coupled linear modes are not Hurwitz",
            "n > 9 and alpha > 0 give a stable design (Eq. 4.46-4.47)", f"{unstable}",
            NoneOf(cells, "gain cells"), None, unstable,
            "Routh-Hurwitz verdict of each cell's linear model, from the sweep"),
        Row("runs that collided or failed to integrate", "(not given)", f"{failed}",
            NoneOf(runs, "runs"), None, failed,
            "errors of at most 1 m in a 25 m tether, controlled"),
    ]
    for c1, lim in zip(c1s, limits):
        cert = lim.rosenbrock_k and lim.rosenbrock_k[0]
        sim = lim.contraction_k
        text = (f"|k| = {abs(sim):.3g} /rad" if sim is not None else
                f"every rate up to |k| = {lim.k_cap:g} /rad held"
                if lim.contraction_bracket[0] is not None else
                f"even |k| = {lim.k_min:g} /rad failed")
        rows.append(Row(f"C1~ = {c1:g}: fastest contraction, certified / simulated",
                        "(not given)", f"certified |k| = "
                        f"{'none' if cert is None else f'{abs(cert):.3g} /rad'}; "
                        f"simulated {text}"))
        if lim.contraction_ratio is not None:
            # a certified rate that fails in the nonlinear model: say how it failed
            inside = [t for t in lim.trials if t.k < 0 and not t.holds and cert is not None
                      and abs(t.k) <= abs(cert)]
            note = (f"fails inside the certified range at k = {inside[0].k:.3g} /rad: "
                    f"{inside[0].reason}, the nominal run's peak |dL| {inside[0].nominal_peak:.3g}"
                    " m (the certificate is the linear model's)") if inside else ""
            rows.append(Row(f"C1~ = {c1:g}: contraction simulated / Rosenbrock",
                            "Rosenbrock's test is sufficient (Sec. 6.3): ratio >= 1",
                            f"{'>= ' if lim.contraction_ratio_bound else ''}"
                            f"{lim.contraction_ratio:.3g}",
                            Within(lo=1.0, why="sufficient"), None,
                            lim.contraction_ratio, note))
    text = (f"<p>Made with <code>coulomb_tether.sweep</code>: grid over control.n (C1~) "
            f"and control.alpha (C2~ = alpha sqrt(n - 9)), {draws['count']} random initial "
            f"errors per cell (seed {draws['seed']}, the same draws in every cell), "
            f"{spec['set']['simulation.samples']} samples over 2.5 days. A run succeeds "
            "when it finishes and its settling time (the first sample after the last "
            "with |dL| > 1 cm) is at most 2 days. Right: the fastest constant-rate "
            "contraction 25 -> 15 m that converges (nonlinear model, the criterion of the "
            "rate studies above) against Rosenbrock's certified bound, at alpha = "
            f"{CONTRACT_ALPHA:g}.</p>")
    return Section(figures=[Figure("Sweep radial", "Left: fraction of Monte Carlo runs "
                                   "with |dL| < 1 cm after 2 days over the gain design. "
                                   "Right: fastest certified and simulated contraction "
                                   "rates across C1~.", fig)], rows=rows, text=text)
