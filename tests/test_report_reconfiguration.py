"""Report entries of the reconfiguration chapters (6, 8, 9): they build, every row is
judged by a rule, every figure is labelled, and each quoted-number rule refuses a wrong
number."""

import math

import numpy as np
import pytest

from coulomb_tether.configurations import radial
from coulomb_tether.report.build import build_report
from coulomb_tether.report.entries import reconfiguration as rc
from coulomb_tether.report.registry import Context, entries
from coulomb_tether.stability.reconfiguration import hurwitz_interval

PREFIXES = ("fig-6.", "fig-8.", "fig-9.")
KEYS = {"fig-6.3", "fig-6.4", "fig-6.5", "fig-6.6", "fig-6.7", "fig-6.8", "fig-6.9",
        "fig-8.1", "fig-8.4", "fig-8.5", "fig-9.1", "fig-9.3", "fig-9.5", "fig-9.6",
        "fig-9.7", "fig-9.8"}


@pytest.fixture(scope="module")
def sections():
    ctx = Context()
    return {e.key: e.build(ctx) for e in entries() if e.key.startswith(PREFIXES)}


def test_entries_are_registered(sections):
    assert set(sections) == KEYS


def test_report_builds_only_these_entries(tmp_path, sections):
    page = build_report(tmp_path, only=list(PREFIXES)).read_text()
    assert "This entry failed" not in page
    for key in KEYS:
        assert f"id='{key}'" in page
    assert "id='fig-4.4'" not in page
    for label in ("Fig. 6.3", "Fig. 6.4", "Fig. 6.5a", "Fig. 6.6", "Figs. 8.1-8.3",
                  "Fig. 8.4b", "Fig. 8.5", "Fig. 9.2", "Fig. 9.5c", "Fig. 9.8c"):
        assert f"<b>{label}.</b>" in page


def test_every_row_has_a_rule(sections):
    rows = [r for s in sections.values() for r in s.rows]
    assert len(rows) >= 35
    assert all(r.rule is not None for r in rows), [r.quantity for r in rows if r.rule is None]
    # a disagreement carries its computed reason
    assert all(len(r.note) >= 20 for r in rows if r.verdict == "disagrees")


def test_every_figure_has_labelled_axes(sections):
    figures = [f for s in sections.values() for f in s.figures]
    assert len(figures) >= 30
    for f in figures:
        assert f.figure.axes, f.label
        for ax in f.figure.axes:
            assert ax.get_xlabel().strip() and ax.get_ylabel().strip(), f.label


def _rows(sections):
    return {r.quantity: r for s in sections.values() for r in s.rows}


def test_quoted_numbers_reproduced(sections):
    rows = _rows(sections)
    for q in ("L'_ref of the 10 m / 1.8 day ramp (Sec. 6.4, 9.4)",
              "C1~ = 12: alpha of the widest Hurwitz k range",
              "C1~ = 14: alpha of the widest Hurwitz k range",
              "C1~ = 10: upper Hurwitz bound of k (expansion)",
              "C1~ = 12: upper Hurwitz bound of k (expansion)",
              "sigma_min at the end transition (Eq. 8.10)",
              "orbit-normal K3~ = 3.6 sqrt(2.7 - 1) (Figs. 9.7-9.8)",
              "along-track C2~ = 1.8 sqrt(2.97) (Figs. 9.5-9.6)",
              "radial-expand-smooth: samples at the charge limit"):
        assert rows[q].verdict == "agrees", (q, rows[q].computed)
    for name in ("radial-expand", "radial-contract", "radial-expand-c14",
                 "radial-contract-c14", "radial-expand-smooth", "along-track-expand",
                 "along-track-contract", "orbit-normal-expand", "orbit-normal-contract"):
        assert rows[f"{name}: stability certificate"].verdict == "agrees"
    # the smooth transitions do not remove the oscillations: an honest disagreement
    assert rows["smooth / ramp peak |dL| after the transitions (Sec. 8.4)"].verdict == \
        "disagrees"


def test_k_range_bisection_matches_symbolic_interval():
    g_fn = rc.radial_gains(12.0)
    lo, hi, _ = rc.k_range(radial, g_fn, 1.4)
    ref = hurwitz_interval(radial, g_fn(1.4))
    assert hi is None and ref[1] is None
    assert lo == pytest.approx(ref[0], abs=1e-6)
    lo10, hi10, width = rc.k_range(radial, rc.radial_gains(10.0), 1.4)
    ref10 = hurwitz_interval(radial, rc.radial_gains(10.0)(1.4))
    assert (lo10, hi10) == pytest.approx(ref10, abs=1e-6)
    assert width == pytest.approx(hi10 - lo10)


def test_unit_step_is_eq_8_1_and_8_2():
    sigma = 15.0
    prof, t0 = rc.unit_step(sigma)
    t = t0 + sigma * np.array([-3.0, -0.5, 0.0, 0.7, 4.0])
    _, Ld, Ldd = prof.evaluate(t)
    x = (t - t0) / sigma
    np.testing.assert_allclose(Ld / prof.rate, 0.5 + 0.5 * np.tanh(x), rtol=0, atol=1e-12)
    np.testing.assert_allclose(Ldd / prof.rate, 1 / (2 * sigma) / np.cosh(x)**2, rtol=1e-12)


def test_rate_convergence_of_a_known_signal():
    # L_dot = K (1 - e^{-t/T}): within 5 % of K from t = T ln 20
    K, T = 1e-4, 1e4
    t = np.linspace(0.0, 1e5, 20001)
    L = K * (t + T * np.exp(-t / T)) - K * T
    got = rc.rate_convergence(t, L, np.full_like(t, K), 9e4, 0.05)
    assert got == pytest.approx(T * math.log(20.0), abs=2 * (t[1] - t[0]))


# one test per quoted-number rule: the real number agrees, a wrong one does not
CASES = [
    ("L'_ref = 0.88", rc.row_rate, (0.88185,), (0.95,)),
    ("alpha = 1.4", lambda v: rc.row_alpha("x", "1.4", v, ""), (1.3988,), (1.6,)),
    ("alpha = 0.9", lambda v: rc.row_alpha("x", "0.9", v, ""), (0.8944,), (1.0,)),
    ("no bound, C1~ = 12", lambda v: rc.row_unbounded(12.0, v), (math.inf,), (3.0,)),
    ("bounded, C1~ = 10", lambda v: rc.row_unbounded(10.0, v), (1.5426,), (math.inf,)),
    ("psi offset order 1e-2", lambda v: rc.row_psi_order("x", v), (-0.0235,), (-0.2,)),
    ("psi mean against -2k/3", lambda v: rc.row_psi_sim(v, -0.01813, "w"), (-0.01763,),
     (-0.03,)),
    ("L' within 1.2 days", lambda v: rc.row_rate_convergence(v, 0.05, 0.4), (1.1,), (1.8,)),
    ("sigma_min 6.1905", lambda v: rc.row_sigma_min("start", "6.1905", v, ""), (6.19052,),
     (6.19058,)),
    ("sigma_min 10.70", lambda v: rc.row_sigma_min("end", "10.70", v, ""), (10.7007,),
     (10.745,)),
    ("twice the minimum", rc.row_sigma_ratio, (2.327,), (1.9,)),
    ("K3~ = 4.6938", lambda v: rc.row_gain("x", "4.6938", v), (4.69384,), (5.9154,)),
    ("C2~ = 3.10", lambda v: rc.row_gain("x", "3.10", v), (3.1021,), (3.9637,)),
    ("certified", lambda v: rc.row_certified("x", v, ""), (0.39,), (-0.01,)),
    ("no saturation", lambda v: rc.row_saturated(v, 4002), (0,), (3,)),
    ("oscillations removed", lambda v: rc.row_oscillation(v, ""), (0.05,), (0.8,)),
    ("nonlinear follows linear", lambda v: rc.row_follows("x", v, ""), (0.01,), (0.16,)),
]


@pytest.mark.parametrize("what, make, good, bad", CASES, ids=[c[0] for c in CASES])
def test_rule_refuses_a_wrong_number(what, make, good, bad):
    assert make(*good).verdict == "agrees"
    assert make(*bad).verdict == "disagrees"


def test_certified_margin_sign_follows_the_certificate():
    inside = {"rosenbrock_k": [-0.4, 0.8], "profile_k": [0.0, 0.035]}
    assert rc.certified_margin(inside) == pytest.approx(0.4)
    outside = {"rosenbrock_k": [-0.4, 0.03], "profile_k": [0.0, 0.035]}
    assert rc.certified_margin(outside) == pytest.approx(-0.005)
    assert rc.certified_margin({"rosenbrock_k": [None, 0.8], "profile_k": [-1e3, 0.1]}) \
        == pytest.approx(0.7)
    assert rc.certified_margin({"rosenbrock_k": None, "profile_k": [0.0, 0.1]}) == -math.inf
