"""The report's headline (index banner, PDF title page) carries the verdicts of its sections —
the whole-flight check above all: a report whose slices pass but whose flight fails between
them must not open on a green banner."""

from __future__ import annotations

import re
import shutil
import subprocess

import pytest

from rocketlin.errors import RocketlinError
from rocketlin.report import ReportSection, write_report


def _banner(out):
    html = (out / "index.html").read_text(encoding="utf-8")
    (m,) = re.findall(r'<div class="banner (pass|fail)">([^<]*)</div>', html)
    return m


@pytest.mark.parametrize("passed", [True, False])
def test_a_section_verdict_sets_the_banner(tmp_path, quickstart, quick_results, passed):
    assert all(r.passed for r in quick_results)  # the slices alone would give a green banner
    text = "whole flight: a check " + ("holds" if passed else "FAILS at 3 of 9 points")
    section = ReportSection("Check", "<p>body</p>", verdict=(passed, text))
    out = tmp_path / "r"
    write_report(quickstart, quick_results, out, formats=["html", "pdf"], extra_sections=[section])
    status, line = _banner(out)
    assert status == ("pass" if passed else "fail")
    assert text in line and line.startswith(f"{len(quick_results)} of {len(quick_results)} loops")
    if shutil.which("pdftotext"):
        first = subprocess.run(["pdftotext", "-f", "1", "-l", "1", "-layout", str(out / "report.pdf"), "-"],
                               capture_output=True, text=True, check=True).stdout  # fmt: skip
        assert text in first and ("criteria violated" in first) is (not passed)


def test_a_section_without_a_verdict_leaves_the_banner_to_the_slices(tmp_path, quickstart,
                                                                      quick_results):  # fmt: skip
    out = tmp_path / "r"
    write_report(quickstart, quick_results, out, formats=["html"],
                 extra_sections=[ReportSection("Notes", "<p>x</p>")])  # fmt: skip
    assert _banner(out) == (
        "pass",
        f"{len(quick_results)} of {len(quick_results)} loops meet every criterion",
    )


def test_a_malformed_verdict_is_a_report_error():
    with pytest.raises(RocketlinError, match="verdict must be"):
        ReportSection("Check", "<p>x</p>", verdict=("yes", "text"))


def test_the_flight_headline_counts_the_failures_between_slices():
    """The whole-flight line of a flight with failing interpolated points names their times."""
    from types import SimpleNamespace as NS

    from rocketlin.report.flight import _headline

    pts = [NS(t=t, interpolated=i, margins=NS(passed=ok))
           for t, i, ok in [(0, False, True), (5, True, False), (10, True, False), (20, False, False)]]  # fmt: skip
    flight = NS(points=pts, passed=False, failures=[p for p in pts if not p.margins.passed])
    ok, line = _headline(flight)
    assert (
        not ok and line == "whole flight: FAILS at 3 of 4 points (2 times between slices: 5, 10 s)"
    )
    good = NS(points=pts[:1], passed=True, failures=[])
    assert _headline(good) == (True, "whole flight: every one of 1 points meets every criterion")
