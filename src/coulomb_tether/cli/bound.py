"""``ctether bound``: the initial out-of-plane angle a reconfiguration may start with.

Thin layer over :func:`coulomb_tether.outofplane.bound` (chapter 7).
"""

from . import positive, print_json


def register(subparsers):
    """Add the ``bound`` subcommand to ``subparsers``."""
    from .core import _scenario_args

    p = subparsers.add_parser(
        "bound", help="largest initial out-of-plane angle for a permitted final "
        "amplitude (Eq. 7.41)",
        description="The uncontrolled out-of-plane angle (theta of the radial tether, "
        "phi of the along-track one) grows as 1/L during a contraction (chapter 7). For "
        "the scenario's reference profile: amplitude_ratio, the final envelope over the "
        "initial angle when the manoeuvre starts at a peak of the oscillation (Eq. 7.39; "
        "the closed form for a ramp, the exact linear map for a smooth profile); "
        "theta0_max = final amplitude / amplitude_ratio (rad, Eq. 7.41); and the same "
        "for the worst starting phase, ramp corners included (worst_case_ratio, "
        "theta0_max_worst_case). Linear model: the nonlinear amplitude departs from it "
        "as the angle grows (see docs/outofplane.md).")
    _scenario_args(p)
    p.add_argument("--final-amplitude", metavar="RAD", required=True, type=float,
                   help="permitted out-of-plane amplitude after the manoeuvre, rad (> 0)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_bound)


def cmd_bound(args):
    from ..outofplane import bound

    from .core import _load

    final = positive("--final-amplitude", args.final_amplitude, "rad")
    scenario = _load(args)
    b = bound(scenario, final)
    if args.json:
        print_json(b.to_dict(), "bound:", indent=2)
        return 0
    ref = scenario.reference
    print(f"{scenario.name}: {scenario.configuration} configuration, {b.angle} at "
          f"w = {b.w:.6g} rad/s, {ref.kind} {ref.L0:g} -> {ref.L1:g} m from "
          f"{b.t_start:g} s to {b.t_end:g} s")
    how = "Eq. 7.39" if b.closed_form else "exact linear map through the profile"
    print(f"  amplitude_ratio        = {b.amplitude_ratio:.6g}  (final envelope / initial "
          f"angle, start at a peak; {how})")
    print(f"  theta0_max             = {b.theta0_max:.6g} rad  (Eq. 7.41, final amplitude "
          f"{b.final_amplitude:g} rad)")
    print(f"  worst_case_ratio       = {b.worst_case_ratio:.6g}  (any starting phase, "
          "corners included)")
    print(f"  theta0_max_worst_case  = {b.theta0_max_worst_case:.6g} rad")
    return 0
