"""The reproduction report at the dissertation's full resolution (``reproduce --full``).

Slow (many minutes on two cores): deselected by default; run with ``pytest -m slow``.
"""

import pytest

from coulomb_tether.report.build import build_report


@pytest.mark.slow
def test_full_resolution_report_builds_every_entry(tmp_path):
    page = build_report(tmp_path, full=True).read_text()
    assert "This entry failed" not in page
    assert "<table" in page
