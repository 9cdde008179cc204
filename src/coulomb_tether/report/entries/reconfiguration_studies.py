"""Report entries beyond the dissertation: how conservative the reconfiguration
certificates are, and what the smooth rate transitions of chapter 8 buy."""

from ...figures import new_figure
from ...figures.studies import rate_limits as draw_rate_limits
from ...figures.studies import transition_peaks as draw_transition_peaks
from ...studies import fastest_rates, smooth_vs_ramp
from ..registry import Figure, NoneOf, Row, Section, Within, entry

#: (key, scenario, chapter, what)
_CONFIGS = (
    ("radial", "radial-expand", 6, "orbit-radial, C1~ = 12, alpha = 1.4"),
    ("radial-c14", "radial-expand-c14", 6, "orbit-radial, C1~ = 14, alpha = 0.9"),
    ("along-track", "along-track-expand", 9, "along-track (Sec. 9.3.1 gains)"),
    ("orbit-normal", "orbit-normal-expand", 9, "orbit-normal (Sec. 9.3.2 gains)"),
)

_FAMILY = ("Manoeuvres: constant-rate ramps over the scenario's 10 m length change "
           "(25 -> 35 m and 25 -> 15 m), named by their peak |k| = |L'_ref|/L_ref "
           "(at 25 m for an expansion, at 15 m for a contraction); along a ramp k' = -k^2, "
           "the law the Rosenbrock test is derived for. A rate holds when the response "
           "to a 1 % perturbation of the coupled pair (perturbed minus unperturbed run) "
           "stays within 10 times its start and has decayed below it 4 orbits after the "
           "manoeuvre, and neither run collides or fails.")


def _fmt(v):
    return "none up to the cap" if v is None else f"{v:.3g} /rad"


def _rate_rows(lim):
    rows = []
    for side, k, bracket, ratio, bound, cert in (
            ("expansion", lim.expansion_k, lim.expansion_bracket, lim.expansion_ratio,
             lim.expansion_ratio_bound, lim.rosenbrock_k and lim.rosenbrock_k[1]),
            ("contraction", lim.contraction_k, lim.contraction_bracket,
             lim.contraction_ratio, lim.contraction_ratio_bound,
             lim.rosenbrock_k and lim.rosenbrock_k[0])):
        if k is not None:
            krange = lim.k_range(k)
            text = (f"peak k = {k:.3g} /rad (fails at |k| = {bracket[1]:.3g}); the ramp "
                    f"visits k in [{krange[0]:.3g}, {krange[1]:.3g}]")
        elif bracket[0] is not None:
            text = f"every rate up to |k| = {lim.k_cap:g} /rad held"
        else:
            text = f"even |k| = {lim.k_min:g} /rad failed"
        rows.append(Row(f"{lim.model} model: fastest {side} ramp", "(not given)", text,
                        note=f"Rosenbrock bound {_fmt(cert)}"))
        if ratio is not None:
            rows.append(Row(
                f"{lim.model} model: {side} simulated / Rosenbrock",
                "Rosenbrock's test is sufficient (Sec. 6.3): ratio >= 1",
                f"{'>= ' if bound else ''}{ratio:.3g}", Within(lo=1.0, why="sufficient"),
                None, ratio,
                "a lower bound: the search cap held" if bound else
                "how conservative the certificate is for this manoeuvre family"))
    return rows


def _rates_entry(key, scenario, chapter, what):
    @entry(f"beyond-rates-{key}", title=f"Beyond the dissertation: fastest ramps, {what}",
           chapter=chapter, order=90.0)
    def build(ctx):
        opts = {"full": True} if ctx.full else {"rtol": 0.1}
        limits = [fastest_rates(scenario, model=m, **opts) for m in ("linear", "nonlinear")]
        fig, ax = new_figure(1, 1, height=4.5)
        draw_rate_limits(limits, ax=ax[0, 0], title=what)
        rows = [r for lim in limits for r in _rate_rows(lim)]
        lim = limits[0]
        notes = (f"<p>{_FAMILY}</p><p>Rosenbrock interval k in "
                 f"[{_fmt(lim.rosenbrock_k and lim.rosenbrock_k[0])}, "
                 f"{_fmt(lim.rosenbrock_k and lim.rosenbrock_k[1])}], Hurwitz interval "
                 f"[{_fmt(lim.hurwitz_k and lim.hurwitz_k[0])}, "
                 f"{_fmt(lim.hurwitz_k and lim.hurwitz_k[1])}], Kulla {lim.kulla:g} /rad. "
                 "A ramp spends about 1/|k| rad near its peak rate, so a finite ramp may "
                 "cross k where the frozen system is unstable and still end well: the "
                 "ratios say how much faster this manoeuvre may go than certified, not "
                 "which k may be held indefinitely.</p>")
        return Section(figures=[Figure(f"Study {key}", "Simulated fastest ramps (lines "
                                       "L'_ref = k L_ref; thick: the ramp itself) beside "
                                       "the Routh-Hurwitz and Rosenbrock regions and "
                                       "Kulla's limit.", fig)],
                       rows=rows, text=notes)

    return build


for _args in _CONFIGS:
    _rates_entry(*_args)


@entry("beyond-smooth-vs-ramp", title="Beyond the dissertation: peak |dL| after the rate "
       "transitions, ramp vs smooth (Sec. 8.4)", chapter=8, order=90.0)
def smooth_study(ctx):
    res = smooth_vs_ramp("radial-expand-smooth")
    fig, ax = new_figure(1, 1, height=4.0)
    draw_transition_peaks(res, ax=ax[0, 0], title="radial-expand-smooth, nonlinear model")
    rows = []
    for i, name in enumerate(("start", "end")):
        cut = 1.0 - res.smooth_peaks[i] / res.ramp_peaks[i]
        rows.append(Row(f"peak |dL| after the {name} transition: ramp", "(not given)",
                        f"{res.ramp_peaks[i]:.4g} m"))
        rows.append(Row(f"peak |dL| after the {name} transition: smooth, sigma = "
                        f"{res.sigma[i]:g} s", "(not given)",
                        f"{res.smooth_peaks[i]:.4g} m ({100 * cut:.0f} % below the ramp)",
                        note="Sec. 8.4 calls the oscillations significantly reduced but "
                             "quotes no number; the rest is the psi' coupling that the "
                             "reference charge leaves out (Sec. 8.4 names it)"))
        best = res.best_sigma[i]
        rows.append(Row(f"sigma minimising the peak after the {name}, within q_max",
                        "(not given)",
                        "all scanned widths saturated" if best is None else
                        f"{best:g} s: {res.best_peaks[i]:.4g} m",
                        note=f"scan of {len(res.sigmas)} widths, the same at both ends; "
                             f"sigma_min (Eq. 8.10) {res.sigma_min[i]:.4g} s"))
    # Eq. 8.10 says which widths the charge limit allows; the simulated charge must agree
    wrong = sum((s < max(res.sigma_min)) != (t > 0.0)
                for s, t in zip(res.sigmas, res.scan_saturated))
    rows.append(Row("widths where saturation disagrees with sigma < sigma_min (Eq. 8.10)",
                    "sigma >= sigma_min keeps |q| <= q_max", f"{wrong}",
                    NoneOf(len(res.sigmas), "scanned widths"), None, wrong,
                    "saturated time from the charge sampled every sigma/2; a width "
                    "above sigma_min that still saturates shows that Eq. 8.10 leaves "
                    "part of the commanded charge (presumably the feedback's) unbudgeted"))
    return Section(figures=[Figure("Study smooth-vs-ramp", "Peak |dL| after the start and "
                                   "the end transition against the transition width; "
                                   "dashed: the ramp.", fig)], rows=rows)
