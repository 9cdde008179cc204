"""The reproduction report: built from the registry, self-contained, clean in a browser."""

import base64
import re
import shutil

import pytest

from coulomb_tether.report.build import build_report
from coulomb_tether.report.registry import Row, Section, entries, entry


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


def test_numbers_rows_agree_or_explain(report):
    page = report.read_text()
    rows = re.findall(r'<tr><td>(.*?)</td><td>.*?</td><td>.*?</td><td class="(ok|bad|na)">'
                      r'.*?</td><td>(.*?)</td></tr>', page)
    assert len(rows) >= 10
    # chapter 4 rows agree; any disagreement elsewhere carries its explanation
    radial = {"steady q1 (Fig. 4.5b)", "characteristic polynomial (Eq. 4.44)",
              "Routh-Hurwitz conditions (Eq. 4.45)", "radial Q_ref, Table 4.1 (Eq. 4.7)"}
    status = {q: c for q, c, _ in rows}
    assert all(status[q] == "ok" for q in radial), status
    unexplained = [q for q, c, note in rows if c == "bad" and len(note) < 20]
    assert not unexplained, unexplained


def test_failing_entry_is_shown_and_raises(tmp_path, monkeypatch):
    from coulomb_tether.report import build as b
    from coulomb_tether.report.registry import Entry

    def boom(ctx):
        raise RuntimeError("kaboom")

    ok = Entry("ok", "fine", 1, 0, lambda ctx: Section(rows=[Row("x", "1", "1", True)]))
    monkeypatch.setattr(b, "entries", lambda: [ok, Entry("bad", "broken", 1, 1, boom)])
    with pytest.raises(b.ReportError, match="bad"):
        b.build_report(tmp_path)
    assert "kaboom" in (tmp_path / "index.html").read_text()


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
