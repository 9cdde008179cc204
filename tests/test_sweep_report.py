"""The report's sweep entry: it builds, states its run count and seed, and its
robustness fraction is what independent single runs of the same draws give."""

import math

import numpy as np
import pytest

import coulomb_tether as ct
from coulomb_tether.report.entries import sweeps as entry
from coulomb_tether.report.registry import Context


@pytest.fixture(scope="module")
def section():
    return entry.radial_sweep(Context())


def test_entry_builds_with_count_seed_and_rules(section):
    rows = {r.quantity: r for r in section.rows}
    runs = rows["Monte Carlo runs of the map"].computed
    assert runs.startswith("576 (36 gain cells x 16 draws, seed 2026")
    assert "16 runs per cell, seed 2026" in section.figures[0].figure.axes[0].get_title()
    assert rows["gain cells whose coupled linear modes are not Hurwitz"].verdict == "agrees"
    assert rows["runs that collided or failed to integrate"].verdict == "agrees"
    assert any(q.endswith("contraction simulated / Rosenbrock") for q in rows)


def test_design_fraction_equals_independent_single_runs(section):
    spec = entry.map_spec(False)
    rows = {r.quantity: r for r in section.rows}
    quoted = float(next(r.computed for q, r in rows.items() if "(Table 4.1)" in q))
    n0, a0 = entry.DESIGN
    base = ct.load_scenario("radial-regulation").replace(
        {**spec["set"], "control.n": n0, "control.alpha": a0},
        remove=["control.C1", "control.C2"])
    children = np.random.SeedSequence(spec["draws"]["seed"]).spawn(spec["draws"]["count"])
    ok = 0
    for child in children:                  # the draws, in sorted key order
        rng = np.random.default_rng(child)
        dL, psi, theta = (rng.uniform(*spec["draws"][k]["uniform"])
                          for k in ("initial.dL", "initial.psi", "initial.theta"))
        ds = ct.simulate(base.replace({"initial.dL": dL, "initial.psi": psi,
                                       "initial.theta": theta}), model="nonlinear")
        t, late = ds.time.values, np.abs(ds.dL.values) > entry.SETTLE_DL
        # the settling time: the sample after the last one with |dL| above 1 cm
        last = np.flatnonzero(late)
        settle = 0.0 if last.size == 0 else (
            math.inf if last[-1] == t.size - 1 else t[last[-1] + 1])
        ok += settle <= entry.AFTER
    assert quoted == float(f"{ok / len(children):.3g}")
