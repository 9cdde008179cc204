"""The reproduction report: built from the registry, self-contained, clean in a browser."""

import base64
import re
import shutil

import pytest

from coulomb_tether.report.build import build_report
from coulomb_tether.report.registry import Rel, Row, Section, entries, entry


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    return build_report(out)


def test_registry_orders_entries_and_rejects_duplicates():
    keys = [e.key for e in entries()]
    assert "fig-4.4" in keys and "fig-4.5" in keys and "sec-4.5-residual" in keys
    chapters = [e.chapter for e in entries()]
    assert chapters == sorted(chapters)
    with pytest.raises(ValueError, match="twice"):
        entry("fig-4.4", title="again", chapter=4)(lambda ctx: Section())


def test_report_contains_every_entry_and_numbers(report):
    page = report.read_text()
    for e in entries():
        assert f"id='{e.key}'" in page
    assert "This entry failed" not in page
    for label in ("Fig. 4.4", "Fig. 4.5a", "Fig. 4.5b", "Residual study"):
        assert f"<b>{label}.</b>" in page
    assert "-2.07911 uC^2" in page
    # every embedded figure is a decodable PNG: the page is self-contained
    images = re.findall(r"src='data:image/png;base64,([^']+)'", page)
    assert len(images) >= 4
    for b64 in images:
        assert base64.b64decode(b64)[:8] == b"\x89PNG\r\n\x1a\n"
    assert "src='http" not in page and 'src="http' not in page


_ROW = re.compile(r'<tr><td>(.*?)</td><td>(.*?)</td><td>.*?</td><td class="(ok|bad|na)">'
                  r'(agrees|disagrees|no comparison)</td><td>(.*?)</td><td>(.*?)</td></tr>')

#: dissertation texts that quote no number or claim: such rows compare nothing
NO_NUMBER = {"(not given)", "(not listed)", "-", "Coulomb forces are internal",
             "steady oscillation (Fig. 4.5a)", "10 deg chosen"}


def test_numbers_rows_agree_or_explain(report):
    rows = _ROW.findall(report.read_text())
    assert len(rows) >= 40
    status = {q: v for q, _, _, v, _, _ in rows}
    # chapter 4 quotes reproduce to their digits
    radial = {"steady q1 (Fig. 4.5b)", "characteristic polynomial (Eq. 4.44)",
              "Routh-Hurwitz conditions (Eq. 4.45)", "radial Q_ref, Table 4.1 (Eq. 4.7)",
              "Eq. 4.44 at n = 12, alpha = 2.28"}
    assert all(status[q] == "agrees" for q in radial), status
    # a disagreement carries its computed reason, an agreement or disagreement its tolerance
    unexplained = [q for q, _, _, v, _, note in rows if v == "disagrees" and len(note) < 20]
    assert not unexplained, unexplained
    untolerated = [q for q, _, _, v, tol, _ in rows if v != "no comparison" and not tol]
    assert not untolerated, untolerated
    # a row without a verdict is one whose dissertation column quotes nothing to compare
    uncompared = [(q, d) for q, d, _, v, _, _ in rows
                  if v == "no comparison" and d not in NO_NUMBER]
    assert not uncompared, uncompared


def test_srp_rows_read_the_second_order_result(report):
    status = {q: (v, note) for q, _, _, v, _, note in _ROW.findall(report.read_text())}
    verdict, note = status["orbit-normal: nonlinear steady mean dL"]
    assert verdict == "disagrees" and "second order" in note
    verdict, _ = status["orbit-normal: nonlinear steady mean dL against linear offset + "
                        "second-order shift"]
    assert verdict == "agrees"


def test_every_entry_row_carries_a_rule_or_quotes_no_number():
    from coulomb_tether.report.registry import Context, Rule

    cheap = ("eq-4.7", "fig-4.4", "tab-5.1-5.2", "fig-5.4", "fig-5.6", "fig-2.4", "fig-3.3")
    for e in entries():
        if e.key not in cheap:
            continue
        for row in e.build(Context()).rows:
            assert isinstance(row.rule, Rule) or row.dissertation in NO_NUMBER, row


def test_failing_entry_is_shown_and_raises(tmp_path, monkeypatch):
    from coulomb_tether.report import build as b
    from coulomb_tether.report.registry import Entry

    def boom(ctx):
        raise RuntimeError("kaboom")

    ok = Entry("ok", "fine", 1, 0, lambda ctx: Section(rows=[Row("x", "1", "1", Rel(0.1), 1.0,
                                                                 1.0)]))
    monkeypatch.setattr(b, "entries", lambda: [ok, Entry("bad", "broken", 1, 1, boom)])
    with pytest.raises(b.ReportError, match="bad"):
        b.build_report(tmp_path)
    assert "kaboom" in (tmp_path / "index.html").read_text()


#: cheap entries of both kernel families (chapters 2-4 and 5)
_SAMPLE = ["fig-2.4", "eq-4.7", "fig-4.4", "tab-5.1", "fig-5.4"]


def _without_times(page):
    """The page less what differs between two builds: build times and the date."""
    page = re.sub(r"built in [0-9.]+ s", "built in - s", page)
    return re.sub(r"generated [^.]*\.", "generated -.", page)


def test_workers_build_the_page_one_process_builds(tmp_path):
    one = build_report(tmp_path / "one", only=_SAMPLE).read_text()
    two = build_report(tmp_path / "two", only=_SAMPLE, jobs=2).read_text()
    assert "This entry failed" not in two and two.count("<figure>") >= 3
    assert _without_times(two) == _without_times(one)


def test_a_worker_failure_fails_its_entry_alone(tmp_path):
    from coulomb_tether.report import build as b
    from coulomb_tether.report.registry import Context, Entry

    known = next(e for e in entries() if e.key == "eq-4.7")
    ghost = Entry("no-such-entry", "unknown to the workers", 1, 0, lambda ctx: Section())
    built = {}
    b._build_in_workers([ghost, known], Context(), 2, lambda e, r: built.update({e.key: r}))
    assert built["no-such-entry"][0] is None and "not registered" in built["no-such-entry"][1]
    assert built["eq-4.7"][1] is None and built["eq-4.7"][0].rows


@pytest.mark.parametrize("jobs", [0, -1, 1.5, True, "2"])
def test_build_report_refuses_bad_jobs(tmp_path, jobs):
    with pytest.raises(ValueError, match=f"jobs = {re.escape(repr(jobs))}"):
        build_report(tmp_path, jobs=jobs)
    assert not (tmp_path / "index.html").exists()


def test_precompile_names_its_families():
    from coulomb_tether.precompile import FAMILIES, compile_family

    from coulomb_tether.precompile import STAGES

    assert set(FAMILIES) == {"series", "observers", "ensembles"}
    assert sorted(n for stage in STAGES for n in stage) == sorted(FAMILIES)
    with pytest.raises(ValueError, match="family = 'gpu'"):
        compile_family("gpu")


def _chromium():
    return shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.mark.browser
def test_report_opens_in_headless_chromium(report):
    chromium, driver = _chromium(), shutil.which("chromedriver")
    if not (chromium and driver):
        pytest.fail("headless Chromium and chromedriver are required (.ci/run installs "
                    "the Debian packages chromium and chromium-driver)")
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = chromium
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync",
                 "--disable-dev-shm-usage"):
        opts.add_argument(flag)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    browser = webdriver.Chrome(service=Service(driver), options=opts)
    try:
        browser.get(report.as_uri())
        n_images = browser.execute_script("return document.images.length")
        loaded = browser.execute_script(
            "return Array.from(document.images).filter(i => i.complete && i.naturalWidth > 0).length")
        assert n_images >= 4 and loaded == n_images
        errors = [m for m in browser.get_log("browser") if m["level"] == "SEVERE"]
        assert not errors, errors
        assert "reproduction report" in browser.title
    finally:
        browser.quit()
