"""Summary cells and classified margin rows follow the analysis verdicts."""

from __future__ import annotations

import math

import pytest

from rocketlin.report import margin_rows, status_of, summary_cells
from rocketlin.report.tables import SUMMARY_COLUMNS, format_value
from rocketlin.report.text import margin_table_text, summary_table_text


def _verdict(result, name):
    return next(v for v in result.report.verdicts if v.name == name)


def test_summary_cells_are_judged_by_the_verdicts(quick_results):
    for r in quick_results:
        cells = summary_cells(r)
        assert len(cells) == len(SUMMARY_COLUMNS)
        for cell, name in zip(cells[:4], ("aero_gain_margin", "rigid_gain_margin", "rigid_phase_margin",
                                          "delay_margin"), strict=True):  # fmt: skip
            assert cell.passed == _verdict(r, name).passed
        assert cells[5].passed == _verdict(r, "disk_gain_margin").passed
        assert cells[6].passed == r.report.stable
        assert cells[6].text.startswith("stable" if r.report.stable else "UNSTABLE")
        modes = [v for v in r.report.verdicts if v.name.endswith("_stabilised")]
        worst = min(modes, key=lambda v: (v.value - v.required) / abs(v.required))
        assert (
            cells[4].text.startswith(worst.name.rsplit(".", 1)[0])
            and cells[4].passed == worst.passed
        )


def test_status_and_error_rows(quick_results):
    from dataclasses import replace

    r = quick_results[0]
    assert status_of(r) == ("pass" if r.report.passed else "fail")
    broken = replace(r, report=None, error="mode file t001.toml: synthetic failure")
    assert status_of(broken) == "error"
    cells = summary_cells(broken)
    assert cells[-1].text == "ERROR" and "synthetic failure" in cells[-1].note
    assert margin_rows(broken) == ()
    assert "ERROR: mode file t001.toml" in margin_table_text(broken)
    assert "synthetic failure" in summary_table_text([r, broken])


def test_margin_rows_list_every_classified_margin(quick_results):
    r = quick_results[0]
    rows = margin_rows(r)
    items = [x.item for x in rows]
    cls = r.report.classified
    assert items[:3] == ["aero gain margin", "rigid gain margin", "rigid phase margin"]
    assert [x for x in items if "." in x] == [m.name for m in cls.modes]
    by = {x.item: x for x in rows}
    assert by["rigid phase margin"].value == cls.rigid_phase_margin_deg
    assert by["rigid phase margin"].frequency == cls.rigid_crossover.frequency
    assert by["aero gain margin"].required == r.report.verdicts[1].required
    for m in cls.modes:
        assert by[m.name].unit == ("dB" if m.stabilisation == "gain" else "deg")
        assert by[m.name].passed == _verdict(r, f"{m.name}.{m.stabilisation}_stabilised").passed
    assert by["closed-loop stability"].value == r.report.certificate.eigen_unstable
    text = margin_table_text(r)
    for m in cls.modes:
        assert m.name in text


@pytest.mark.parametrize(
    ("value", "unit", "text"),
    [(None, "dB", "—"), (math.nan, "s", "n/a"), (math.inf, "dB", "∞"), (0.0123, "s", "12.3 ms"),
     (6.0, "dB", "6.00 dB"), (-165.65, "deg", "-165.7°")],
)  # fmt: skip
def test_format_value(value, unit, text):
    assert format_value(value, unit) == text
