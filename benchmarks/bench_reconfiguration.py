"""Reconfiguration against regulation: what a changing reference length costs, in one run.

R1: ``simulate(scn, model="nonlinear")`` (propagation and observation, 3 days, 2001
    samples) of each reconfiguration scenario against the same call on the regulation
    scenario of its configuration (the named baseline): the ratio is the price of the
    time-varying reference (the general right-hand side instead of the lean lane
    kernel, the profile evaluated inside it, restarts at the profile's corners).
R2: the linear model: the time-varying one (``propagate_time_varying``: the compiled
    engine on :mod:`coulomb_tether.dynamics.ltv`, restarted at the profile's corners)
    against the constant-coefficient model of regulation; and both models together,
    ``simulate(scn)``, the default. The target: a reconfiguration costs at most twice
    the regulation run of the same length.

Each reconfiguration run is also repeated with ``engine="scipy"`` (an independent
integrator on the same right-hand side); the largest dL difference is printed, and
asserted by tests/test_benchmarks.py.

    python benchmarks/bench_reconfiguration.py           # full size (by hand)
    python benchmarks/bench_reconfiguration.py --small   # what CI runs
"""

import argparse
import time

import numpy as np

import coulomb_tether as ct

PAIRS = {
    "radial": ("radial-regulation", ("radial-expand", "radial-contract",
                                     "radial-expand-smooth")),
    "along-track": ("along-track-regulation", ("along-track-expand",)),
    "orbit-normal": ("orbit-normal-regulation", ("orbit-normal-expand",)),
}


def _best(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main(small=False):
    repeat = 2 if small else 7
    samples = 201 if small else 2001
    print(f"bench_reconfiguration: 3 days, {samples} samples, best of {repeat}")
    worst = 0.0
    for conf, (base, runs) in PAIRS.items():
        b = ct.load_scenario(base).replace({"simulation.samples": samples})
        ct.simulate(b)                                   # compile and warm up
        t_nl = _best(lambda: ct.simulate(b, model="nonlinear"), repeat)
        t_li = _best(lambda: ct.simulate(b, model="linear"), repeat)
        t_both = _best(lambda: ct.simulate(b), repeat)
        print(f"  {base:24} nonlinear {t_nl * 1e3:8.1f} ms   linear {t_li * 1e3:8.1f} ms"
              f"   both {t_both * 1e3:8.1f} ms   (baseline)")
        for name in runs:
            s = ct.load_scenario(name).replace({"simulation.samples": samples})
            ct.simulate(s)
            r_nl = _best(lambda: ct.simulate(s, model="nonlinear"), repeat)
            r_li = _best(lambda: ct.simulate(s, model="linear"), repeat)
            r_both = _best(lambda: ct.simulate(s), repeat)
            a = ct.simulate(s, model="nonlinear").dL.values
            c = ct.simulate(s, model="nonlinear", engine="scipy").dL.values
            diff = float(np.max(np.abs(a - c)))
            worst = max(worst, diff)
            print(f"  {name:24} nonlinear {r_nl * 1e3:8.1f} ms ({r_nl / t_nl:5.2f}x)   "
                  f"linear {r_li * 1e3:8.1f} ms ({r_li / t_li:4.2f}x)   "
                  f"both {r_both * 1e3:8.1f} ms ({r_both / t_both:4.2f}x)   "
                  f"|dL numba - scipy| {diff:.1e} m")
    print(f"max |dL numba - dL scipy| over the reconfigurations {worst:.2e} m")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--small", action="store_true", help="CI size")
    main(small=parser.parse_args().small)
