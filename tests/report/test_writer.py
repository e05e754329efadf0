"""The report folder: self-contained HTML, PDF, strict JSON, CSV; failures shown; atomic writes."""

from __future__ import annotations

import base64
import csv
import html
import io
import json
import re
import shutil
import subprocess
from html.parser import HTMLParser

import pytest

from rocketlin.report import ReportError, ReportSection, write_report
from rocketlin.report.tables import format_value
from rocketlin.report.writer import MARKER

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


class _Tags(HTMLParser):
    def __init__(self):
        super().__init__()
        self.imgs, self.links, self.scripts, self.ids = [], [], 0, set()

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "img":
            self.imgs.append(a.get("src", ""))
        elif tag == "a":
            self.links.append(a.get("href", ""))
        elif tag in ("script", "link", "iframe"):
            self.scripts += 1


def _parse(path):
    p = _Tags()
    p.feed(path.read_text(encoding="utf-8"))
    return p


def test_folder_holds_every_format(liftoff_report):
    out, files, _ = liftoff_report
    names = {p.name for p in out.iterdir()}
    assert {"index.html", "report.pdf", "margins.json", "margins.csv", MARKER} <= names
    assert set(files.files) <= names
    assert files.folder == out and files.loops == 3 and files.passed is False
    assert not [p for p in out.parent.iterdir() if ".tmp-" in p.name or ".old-" in p.name]


def test_html_is_self_contained_with_png_images(liftoff_report):
    out, files, _ = liftoff_report
    pages = [out / f for f in files.files if f.endswith(".html")]
    assert len(pages) == 2  # index + one slice page
    for page in pages:
        tags = _parse(page)
        assert tags.scripts == 0
        text = page.read_text(encoding="utf-8")
        assert not re.search(r"(src|href)=\"(https?:)?//", text), "page refers to the network"
        for src in tags.imgs:
            assert src.startswith("data:image/png;base64,")
            assert base64.b64decode(src.split(",", 1)[1])[:8] == PNG_SIGNATURE
        for href in tags.links:  # every local link resolves to a file of the report
            target = href.split("#")[0]
            assert (out / target).is_file(), href
    index = _parse(out / "index.html")
    assert len(index.imgs) >= 4  # margins vs time, gain schedule, Nichols overlays (pitch, yaw)
    slice_page = _parse(out / [f for f in files.files if f.startswith("slice_")][0])
    assert len(slice_page.imgs) == 6  # Bode, Nichols, Nyquist for pitch and yaw; roll failed
    assert {"pitch", "yaw", "roll"} <= slice_page.ids


_SUMMARY_VERDICTS = ("aero_gain_margin", "rigid_gain_margin", "rigid_phase_margin",
                     "delay_margin", "disk_gain_margin")  # fmt: skip


def _failing_summary_columns(rep):
    """How many summary cells must be red, counted from the verdicts themselves: one per failing
    named criterion, one for the modes when any mode fails, one for an unstable closed loop."""
    named = sum(v.status == "fail" for v in rep.verdicts if v.name in _SUMMARY_VERDICTS)
    modes = any(v.status == "fail" for v in rep.verdicts
                if v.name.endswith((".gain_stabilised", ".phase_stabilised")))  # fmt: skip
    return named + int(modes) + int(not rep.stable)


def test_summary_table_is_coloured_by_the_verdicts(liftoff_report):
    out, _, results = liftoff_report
    text = (out / "index.html").read_text(encoding="utf-8")
    summary = text[text.index('<table class="summary">') :]
    summary = summary[: summary.index("</table>")]
    rows = summary.split("<tr>")[2:]
    assert len(rows) == len(results)
    for r, row in zip(results, rows, strict=True):
        if r.report is None:
            assert "analysis failed" in row and "roll" in row
            continue
        assert row.count('class="fail"') == _failing_summary_columns(r.report)
        cells = re.findall(r"<td( class=\"\w+\")?( title=\"[^\"]*\")?>([^<]*)</td>", row)
        for name, unit in (("rigid_phase_margin", "deg"), ("aero_gain_margin", "dB")):
            v = next(v for v in r.report.verdicts if v.name == name)
            cell = next(c for c in cells if c[2] == format_value(v.value, unit))
            assert ("pass" in cell[0]) == v.passed and ("fail" in cell[0]) == (not v.passed)


def test_summary_row_turns_red_where_stricter_criteria_fail(quickstart):
    """The same loop against criteria it cannot meet: the red cells are exactly the failures."""
    from dataclasses import replace

    from rocketlin.analysis.vehicle import vehicle_margins
    from rocketlin.report.html import summary_table

    strict = replace(quickstart.criteria, phase_margin_deg=179.0, delay_margin_s=100.0,
                     aero_gain_margin_db=200.0)  # fmt: skip
    (r,) = vehicle_margins(replace(quickstart, criteria=strict), axes=("pitch",),
                           slices=quickstart.slices[:1])  # fmt: skip
    row = summary_table([r], {}).split("<tr>")[2]
    failing = {v.name for v in r.report.verdicts if v.status == "fail"}
    assert {"rigid_phase_margin", "delay_margin", "aero_gain_margin"} <= failing
    assert row.count('class="fail"') == _failing_summary_columns(r.report) >= 3


def test_failed_loop_is_shown_with_its_reason_and_the_others_are_complete(liftoff_report):
    out, files, results = liftoff_report
    roll = next(r for r in results if r.axis == "roll")
    assert roll.report is None and roll.error
    index = (out / "index.html").read_text(encoding="utf-8")
    assert "Failed analyses" in index and html.escape(roll.error.split(":")[0]) in index
    page = (out / [f for f in files.files if f.startswith("slice_")][0]).read_text(encoding="utf-8")
    assert "analysis failed" in page and "Classified margins" in page


def test_extra_section_is_in_the_index(liftoff_report):
    out, _, _ = liftoff_report
    text = (out / "index.html").read_text(encoding="utf-8")
    assert "<h2>Extra analysis</h2>" in text and 'id="extra-marker"' in text


def test_pdf_has_one_page_size_a_title_page_tables_and_numbered_pages(liftoff_report):
    out, _, results = liftoff_report
    data = (out / "report.pdf").read_bytes()
    assert data.startswith(b"%PDF")
    pages = len(re.findall(rb"/Type\s*/Page[^s]", data))
    boxes = set(re.findall(rb"/MediaBox\s*\[([^\]]*)\]", data))
    assert len(boxes) == 1  # one page size: A4 landscape, 842 × 595 pt
    w, h = (float(x) for x in boxes.pop().split()[2:])
    assert (round(w), round(h)) == (842, 595)
    # title + summary + 4 index charts (history, schedule, pitch and yaw overlays) + ≥ 1 table
    # page + 3 charts × 2 axes (roll failed) + the extra section's title page
    assert pages >= 2 + 4 + 1 + 6 + 1
    pdftotext = shutil.which("pdftotext")
    if pdftotext is None:
        pytest.skip("pdftotext (poppler-utils) not installed")
    text = subprocess.run([pdftotext, "-layout", str(out / "report.pdf"), "-"], capture_output=True,
                          text=True, check=True).stdout  # fmt: skip
    per_page = text.split("\f")
    for k, page_text in enumerate(per_page[:pages], start=1):
        assert f"page {k} of {pages}" in page_text
    first = per_page[0]
    assert "TVC stability margin report" in first and "SHA-256" in first and "rocketlin" in first
    assert "Criteria" in first and "of 3 loops meet every criterion" in first
    tables = "\n".join(per_page)
    for heading in ("Summary", "Model summary", "pitch: classified margins", "pitch: every crossing",
                    "closed-loop poles", "roll: analysis failed"):  # fmt: skip
        assert heading in tables, heading


def test_json_is_strict_and_complete(liftoff_report):
    out, _, results = liftoff_report

    def no_constants(name):
        raise AssertionError(f"non-standard JSON constant {name}")

    doc = json.loads((out / "margins.json").read_text(), parse_constant=no_constants)
    assert doc["format"] == "rocketlin-margins" and doc["vehicle"] == "quickstart"
    assert len(doc["results"]) == len(results)
    for d, r in zip(doc["results"], results, strict=True):
        assert (d["slice_name"], d["axis"], d["t"]) == (r.slice_name, r.axis, r.t)
        if r.report is None:
            assert d["report"] is None and d["error"] == r.error and d["status"] == "error"
            continue
        assert d["report"]["stable"] == r.report.stable
        assert [v["value"] for v in d["report"]["verdicts"]] == [v.value for v in r.report.verdicts]
        assert len(d["report"]["crossings"]["gain"]) == len(r.report.crossings.gain)
        poles = d["report"]["certificate"]["closed_loop_poles"]
        assert len(poles["real"]) == len(r.report.certificate.closed_loop_poles)


def test_csv_has_one_row_per_slice_and_axis(liftoff_report):
    out, _, results = liftoff_report
    rows = list(csv.DictReader(io.StringIO((out / "margins.csv").read_text())))
    assert [(r["slice"], r["axis"]) for r in rows] == [(r.slice_name, r.axis) for r in results]
    for row, r in zip(rows, results, strict=True):
        if r.report is None:
            assert (
                row["status"] == "error"
                and row["error"] == r.error
                and row["rigid_phase_margin_deg"] == ""
            )
        else:
            cls = r.report.classified
            assert float(row["rigid_phase_margin_deg"]) == cls.rigid_phase_margin_deg
            assert float(row["aero_gain_margin_db"]) == cls.aero_gain_margin_db
            failed = {v.name for v in r.report.verdicts if not v.passed}
            assert set(filter(None, row["failed_criteria"].split(";"))) == failed


def test_formats_subset_and_bad_arguments(tmp_path, quickstart, quick_results):
    out = tmp_path / "r"
    files = write_report(quickstart, quick_results, out, formats=["json", "csv"])
    assert set(files.files) == {"margins.json", "margins.csv"}
    with pytest.raises(ReportError, match="formats"):
        write_report(quickstart, quick_results, out, formats=["docx"])
    with pytest.raises(ReportError, match="ReportSection"):
        write_report(quickstart, quick_results, out, formats=["json"], extra_sections=["<p>x</p>"])
    with pytest.raises(ReportError, match="must be str"):
        ReportSection("t", None)


def test_an_existing_report_is_replaced_but_other_folders_are_refused(
    tmp_path, quickstart, quick_results
):
    out = tmp_path / "r"
    write_report(quickstart, quick_results, out, formats=["json"])
    (out / "stale.txt").write_text("old")
    write_report(quickstart, quick_results, out, formats=["csv"])
    assert {p.name for p in out.iterdir()} == {"margins.csv", MARKER}
    other = tmp_path / "mine"
    other.mkdir()
    (other / "thesis.tex").write_text("precious")
    with pytest.raises(ReportError, match="not a rocketlin report"):
        write_report(quickstart, quick_results, other, formats=["json"])
    assert (other / "thesis.tex").read_text() == "precious"


def test_an_interrupted_run_leaves_the_previous_report_intact(
    tmp_path, monkeypatch, quickstart, quick_results
):
    from rocketlin.report import figures

    out = tmp_path / "r"
    write_report(quickstart, quick_results, out, formats=["json"])
    before = (out / "margins.json").read_text()

    def interrupt(*_args, **_kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(figures, "history_figure", interrupt)  # Ctrl-C while drawing
    with pytest.raises(KeyboardInterrupt):
        write_report(quickstart, quick_results[:2], out, formats=["json", "html"])
    assert (out / "margins.json").read_text() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]  # no temporary folders left


@pytest.mark.slow
def test_heavy_launcher_report_covers_every_slice_and_axis(tmp_path):
    """The full heavy-launcher report: 7 slices × pitch, yaw, three charts per loop."""
    from rocketlin.analysis.vehicle import vehicle_margins
    from rocketlin.vehicle import load_vehicle

    from .conftest import ROOT

    v = load_vehicle(ROOT / "vehicles" / "heavy_launcher.toml")
    results = vehicle_margins(v)
    files = write_report(v, results, tmp_path / "heavy")
    pages = sorted(f for f in files.files if f.startswith("slice_"))
    assert len(pages) == len(v.slices) == 7 and files.loops == 14
    for f in pages:
        tags = _parse(tmp_path / "heavy" / f)
        assert len(tags.imgs) == 6 and {"pitch", "yaw"} <= tags.ids
    rows = list(csv.DictReader(io.StringIO((tmp_path / "heavy" / "margins.csv").read_text())))
    assert {(r["slice"], r["axis"]) for r in rows} == {
        (s.name, a) for s in v.slices for a in ("pitch", "yaw")
    }


def test_a_table_wider_than_the_page_is_set_smaller_not_cut(tmp_path):
    """A long note (lobe ranges, loaded frequencies) must not run off the page: poppler drops
    what lies outside the page, so every word of the note must come back."""
    pdftotext = shutil.which("pdftotext")
    if pdftotext is None:
        pytest.skip("pdftotext (poppler-utils) not installed")
    from rocketlin.report.pdf import _H_PT, _W_PT, _draw_table, _Table
    from rocketlin.report.pdfdoc import PdfDocument

    words = [f"w{k:02d}" for k in range(90)]
    table = _Table("wide", ("item", "margin", "note"),
                   (("bend1.pitch", "13.05 dB", " ".join(words)),), left=(0, 2))  # fmt: skip
    doc = PdfDocument((_W_PT, _H_PT))
    _draw_table(doc.new_page(), table, 0.03, 0.9)
    doc.save(tmp_path / "wide.pdf")
    text = subprocess.run([pdftotext, str(tmp_path / "wide.pdf"), "-"], capture_output=True,
                          text=True, check=True).stdout  # fmt: skip
    assert all(w in text.split() for w in words)
    assert "13.05" in text and "bend1.pitch" in text
