"""Regression baselines: file round trips, and every kind of change the check must catch."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import pytest

from rocketlin.report import (
    BaselineError,
    Tolerances,
    baseline_from_results,
    compare_baseline,
    diff_table_text,
    read_baseline,
    write_baseline,
)
from rocketlin.report.baseline import BaselineCrossing, BaselineMargin


@pytest.fixture(scope="module")
def base(quick_results):
    return baseline_from_results("quickstart", quick_results)


def _same(a, b) -> bool:
    if a is None or b is None:
        return a is b
    return (math.isnan(a) and math.isnan(b)) or a == b


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_file_round_trip_keeps_every_value(tmp_path, base, suffix):
    path = write_baseline(base, tmp_path / f"b{suffix}")
    back = read_baseline(path)
    assert (back.vehicle, back.axes, back.all_slices, back.tolerances) == (
        base.vehicle, base.axes, base.all_slices, base.tolerances)  # fmt: skip
    assert len(back.loops) == len(base.loops)
    for a, b in zip(base.loops, back.loops, strict=True):
        assert (a.key, a.t, a.status, a.stable, a.crossings) == (
            b.key,
            b.t,
            b.status,
            b.stable,
            b.crossings,
        )
        assert [(m.name, m.unit) for m in a.margins] == [(m.name, m.unit) for m in b.margins]
        assert all(_same(m.value, n.value) for m, n in zip(a.margins, b.margins, strict=True))
    if suffix == ".json":
        json.loads(path.read_text(), parse_constant=lambda c: pytest.fail(f"JSON constant {c}"))


def test_unchanged_results_pass(base, quick_results):
    diff = compare_baseline(base, quick_results)
    assert diff.passed and diff.changes == ()
    assert all(r.status == "ok" for r in diff.rows)
    n_items = sum(1 + len(lp.margins) + len(lp.crossings) for lp in base.loops)
    assert len(diff.rows) == n_items
    assert "baseline check passed" in diff_table_text(diff)


def _edit_loop(base, index, **changes):
    loops = list(base.loops)
    loops[index] = replace(loops[index], **changes)
    return replace(base, loops=tuple(loops))


def _edit_margin(base, index, name, value):
    lp = base.loops[index]
    ms = tuple(replace(m, value=value) if m.name == name else m for m in lp.margins)
    return _edit_loop(base, index, margins=ms)


def test_a_margin_moved_beyond_tolerance_fails_and_is_named(base, quick_results):
    lp = base.loops[0]
    pm = next(m.value for m in lp.margins if m.name == "rigid_phase_margin")
    moved = compare_baseline(_edit_margin(base, 0, "rigid_phase_margin", pm + 0.6), quick_results)
    assert not moved.passed
    [row] = [r for r in moved.rows if r.failed]
    assert (row.slice_name, row.axis, row.item, row.status) == (
        lp.slice_name,
        lp.axis,
        "rigid_phase_margin",
        "MOVED",
    )
    assert row.change == "-0.6 deg"
    assert "rigid_phase_margin" in diff_table_text(moved)
    within = compare_baseline(_edit_margin(base, 0, "rigid_phase_margin", pm + 0.4), quick_results)
    assert within.passed


def test_delay_margin_tolerance_is_relative(base, quick_results):
    dm = next(m.value for m in base.loops[0].margins if m.name == "delay_margin")
    assert compare_baseline(_edit_margin(base, 0, "delay_margin", dm * 1.015), quick_results).passed
    assert not compare_baseline(
        _edit_margin(base, 0, "delay_margin", dm * 1.03), quick_results
    ).passed


def test_margins_and_crossings_appearing_or_disappearing_fail(base, quick_results):
    lp = base.loops[0]
    extra = replace(base, loops=(replace(lp, margins=lp.margins + (BaselineMargin("bend9.pitch.gain_stabilised",
                                                                                  "dB", 12.0),)),) + base.loops[1:])  # fmt: skip
    d = compare_baseline(extra, quick_results)
    assert [(r.item, r.status) for r in d.rows if r.failed] == [
        ("bend9.pitch.gain_stabilised", "DISAPPEARED")
    ]
    # a crossing missing from the baseline appears in the check
    fewer = _edit_loop(base, 0, crossings=lp.crossings[1:])
    d = compare_baseline(fewer, quick_results)
    assert [r.status for r in d.rows if r.failed] == ["APPEARED"]
    # a crossing the loop does not have disappears; near the floor it is only a note
    ghost = BaselineCrossing("phase", 1234.0, -10.0, 10.0)
    d = compare_baseline(_edit_loop(base, 0, crossings=lp.crossings + (ghost,)), quick_results)
    assert [r.status for r in d.rows if r.failed] == ["DISAPPEARED"]
    faint = BaselineCrossing("phase", 1234.0, -39.0, 39.0)
    d = compare_baseline(_edit_loop(base, 0, crossings=lp.crossings + (faint,)), quick_results)
    assert d.passed and [r.status for r in d.changes] == ["NOTE"]


def test_a_crossing_that_moves_in_frequency_is_a_new_crossing(base, quick_results):
    lp = base.loops[0]
    c = lp.crossings[1]
    moved = replace(c, frequency=c.frequency * 1.05)
    d = compare_baseline(
        _edit_loop(base, 0, crossings=(lp.crossings[0], moved) + lp.crossings[2:]), quick_results
    )
    assert sorted(r.status for r in d.rows if r.failed) == ["APPEARED", "DISAPPEARED"]


def test_stability_status_and_loop_set_changes_fail(base, quick_results):
    lp = base.loops[0]
    d = compare_baseline(_edit_loop(base, 0, stable=not lp.stable), quick_results)
    assert [r.status for r in d.rows if r.failed] == ["STABILITY"]
    d = compare_baseline(_edit_loop(base, 0, status="error", error="boom"), quick_results)
    assert [r.status for r in d.rows if r.failed] == ["ERROR"]
    d = compare_baseline(replace(base, loops=base.loops[1:]), quick_results)
    assert [(r.item, r.status) for r in d.rows if r.failed] == [("loop", "APPEARED")]
    d = compare_baseline(replace(base, loops=base.loops[1:], all_slices=False), quick_results)
    assert d.passed and [r.status for r in d.changes] == ["NOTE"]
    d = compare_baseline(base, quick_results[1:])
    assert [(r.item, r.status) for r in d.rows if r.failed] == [("loop", "DISAPPEARED")]


def test_tolerance_and_file_errors(tmp_path, base):
    with pytest.raises(BaselineError, match="gain_db"):
        Tolerances(gain_db=-1.0)
    with pytest.raises(BaselineError, match="finite"):
        Tolerances(phase_deg=math.nan)
    with pytest.raises(BaselineError, match=r"\.toml or \.json"):
        write_baseline(base, tmp_path / "b.yaml")
    with pytest.raises(BaselineError, match="not found"):
        read_baseline(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text('format = "something-else"\n')
    with pytest.raises(BaselineError, match="not a rocketlin baseline"):
        read_baseline(bad)
    path = write_baseline(base, tmp_path / "b.json")
    doc = json.loads(path.read_text())
    doc["loops"][0]["margins"][0]["value"] = "six"
    path.write_text(json.dumps(doc))
    with pytest.raises(BaselineError, match=r"loops\[0\]\.margins\[0\]\.value"):
        read_baseline(path)
    doc["format_version"] = 99
    path.write_text(json.dumps(doc))
    with pytest.raises(BaselineError, match="format_version"):
        read_baseline(path)
    # a version-1 baseline (mode margins read in data-frequency bands) is refused with the fix
    doc["format_version"] = 1
    path.write_text(json.dumps(doc))
    with pytest.raises(BaselineError, match=r"format_version 1 .*baseline\s+save") as info:
        read_baseline(path)
    assert "own lobe" in str(info.value) and "b.json" in str(info.value)
    (tmp_path / "broken.toml").write_text("format = [")
    with pytest.raises(BaselineError, match="not valid TOML"):
        read_baseline(tmp_path / "broken.toml")
