"""Per-point metrics of a sweep (SI units).

Every run metric of :mod:`coulomb_tether.metrics` (settling time, max |dL|, max |q1|,
saturated time, final dL, final out-of-plane amplitude, status and stop time), reduced
in the compiled kernel as each run finishes, and:

hurwitz : 0 or 1
    Routh-Hurwitz verdict on the coupled modes of the point's linear model (as
    ``ctether analyze``).
"""

from ..metrics import MEASURES, RUN_METRICS

#: metric name -> (dtype, unit, long name), in the order of the dataset
METRICS = {name: RUN_METRICS[name] for name in MEASURES}
METRICS["hurwitz"] = ("i1", "1", "1 when the coupled linear modes are Hurwitz")
METRICS["status"] = RUN_METRICS["status"]
METRICS["t_stop"] = RUN_METRICS["t_stop"]


def hurwitz_verdict(scenario):
    """1 when the coupled closed-loop modes of ``scenario`` are Hurwitz, else 0."""
    from ..configurations import get_configuration
    from ..stability.polynomials import char_poly
    from ..stability.routh import hurwitz

    config = get_configuration(scenario.configuration)
    gains = config.gains(scenario.to_dict()["control"])
    return int(hurwitz(char_poly(config, scenario.reference.L0, gains)))
