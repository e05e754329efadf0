"""``rocketlin margins --every`` and the report's "Margins over the flight" section."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from rocketlin.analysis import flight_margins
from rocketlin.cli import EXIT_BAD_INPUT, EXIT_CRITERIA, EXIT_OK, main
from rocketlin.plot.flight import flight_margin_plot
from rocketlin.report.flight import flight_json, flight_section
from rocketlin.vehicle import load_vehicle

ROOT = Path(__file__).resolve().parents[2]
QUICKSTART = ROOT / "vehicles" / "quickstart.toml"


@pytest.fixture(scope="module")
def quick_flight():
    v = load_vehicle(QUICKSTART)
    return v, flight_margins(v, step=20.0, axes=("pitch",))


def test_margins_every_prints_the_worst_margins_over_the_flight(capsys, quick_flight):
    _v, fm = quick_flight
    code = main(["margins", str(QUICKSTART), "--every", "20s", "--axes", "pitch", "-q",
                 "--no-summary"])  # fmt: skip
    out = capsys.readouterr().out
    assert code == (EXIT_OK if fm.passed else EXIT_CRITERIA)
    w = fm.worst
    assert f"worst margin: {w.name} {w.value:.4g}" in out and f"at t = {w.t:g} s" in out
    for x in fm.worst_by_criterion():
        assert any(line.strip().startswith(x.name) for line in out.splitlines())


@pytest.mark.parametrize("bad", ["-1", "abc", "inf"])
def test_margins_every_refuses_a_bad_step(capsys, bad):
    assert main(["margins", str(QUICKSTART), f"--every={bad}", "-q"]) == EXIT_BAD_INPUT
    assert "--every: expected a grid step in s" in capsys.readouterr().err


def test_the_flight_section_and_chart_mark_slices_grid_and_worst(quick_flight):
    v, fm = quick_flight
    out = flight_margin_plot(fm, "rigid_phase_margin", criteria=v.criteria)
    n_slices = sum(len(a.get_xdata()) for a in out["slices"])
    n_interp = sum(len(a.get_xdata()) for a in out["interpolated"])
    assert n_slices == len(v.slices)
    assert n_slices + n_interp + sum(len(a.get_xdata()) for a in out["flagged"]) == len(fm.points)
    assert out["requirement"] is not None and out["worst"] is not None
    section = flight_section(fm, criteria=v.criteria, seconds=1.5)
    assert "worst margin over the flight" in section.html and len(section.figures) == 1
    assert f"at t = {fm.worst.t:g} s" in section.html
    doc = json.loads(flight_json(fm))
    assert doc["step"] == 20.0 and len(doc["points"]) == len(fm.points)


def test_report_writes_the_flight_section_and_json(tmp_path, capsys):
    out = tmp_path / "rep"
    code = main(["report", str(QUICKSTART), "--out", str(out), "--every", "20", "--axes",
                 "pitch", "--format", "html,json", "-q"])  # fmt: skip
    assert code in (EXIT_OK, EXIT_CRITERIA)
    text = capsys.readouterr().out
    assert "flight-wide margins at" in text
    index = (out / "index.html").read_text(encoding="utf-8")
    assert "Margins over the flight" in index
    flight = index[index.index("<h2>Margins over the flight") :]
    assert "rocketlin-figure-" not in index  # the chart, drawn with the others, is in its place
    assert '<img alt="Margins over the flight' in flight.split("<h3>")[0]
    doc = json.loads((out / "flight_margins.json").read_text(encoding="utf-8"))
    assert {p["kind"] for p in doc["points"]} >= {"slice", "grid", "event"}


def _dip_between_slices(tmp_path: Path) -> Path:
    """The quick start with requirements of 0 (every delivered slice passes, as the slices-only
    run below shows) and one extra gain-schedule breakpoint at t = 20 s, between the slices at
    1 and 35 s, where kp and kd drop to 5 % of their linear values: the rigid loop of this
    aerodynamically unstable vehicle is unstable around 20 s and nowhere at the slices."""
    import tomllib

    import tomli_w

    doc = tomllib.loads(QUICKSTART.read_text())
    doc["criteria"] = {k: 0.0 for k in ("rigid_gain_margin_db", "aero_gain_margin_db",
                                        "phase_margin_deg", "flex_gain_margin_db",
                                        "flex_phase_margin_deg", "slosh_gain_margin_db",
                                        "slosh_phase_margin_deg", "delay_margin_s",
                                        "disk_margin_db")}  # fmt: skip
    for s in doc["slices"]:
        s["modes"]["file"] = str((QUICKSTART.parent / s["modes"]["file"]).resolve())
    sched = doc["controller"]["schedule"]
    assert sched["times"][:2] == [1.0, 35.0]
    sched["times"] = [1.0, 20.0, *sched["times"][1:]]
    for axis in ("pitch", "yaw"):
        for g in ("kp", "kd"):
            v = sched[axis][g]
            sched[axis][g] = [v[0], 0.05 * (v[0] + (v[1] - v[0]) * 19.0 / 34.0), *v[1:]]
    out = tmp_path / "dip.toml"
    out.write_text(tomli_w.dumps(doc))
    return out


def test_a_failure_between_slices_fails_the_report_and_is_named_with_its_time(tmp_path, capsys):
    vehicle = _dip_between_slices(tmp_path)
    base = ["report", str(vehicle), "--axes", "pitch", "--format", "json", "-q"]
    assert main([*base, "--out", str(tmp_path / "slices"), "--every", "0"]) == EXIT_OK
    assert "all criteria met" in capsys.readouterr().out  # every delivered slice passes
    code = main([*base, "--out", str(tmp_path / "flight"), "--every", "5"])
    text = capsys.readouterr().out
    assert code == EXIT_CRITERIA, text
    assert "criteria violated over the flight at t = " in text
    assert "20 s (interpolated)" in text and "whole flight: FAILS" in text
    doc = json.loads((tmp_path / "flight" / "flight_margins.json").read_text(encoding="utf-8"))
    assert doc["passed"] is False
    failing = [p for p in doc["points"] if not p["passed"]]
    assert failing and all(p["interpolated"] for p in failing)
    assert 20.0 in {p["t"] for p in failing}
    assert any(f.startswith("t = 20 s (pitch, interpolated") for f in doc["failures"])
    slices = json.loads((tmp_path / "flight" / "margins.json").read_text(encoding="utf-8"))
    assert slices["passed"] is True  # the slices alone would have passed
