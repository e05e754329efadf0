"""The design requirements of [criteria]: minimum crossover per flight phase, time-domain limits."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from rocketlin.errors import VehicleDataError
from rocketlin.vehicle import Criteria, CrossoverFloor, load_vehicle
from rocketlin.vehicle.writer import write_vehicle

VEHICLES = Path(__file__).resolve().parents[2] / "vehicles"

EXTRA = """
[[criteria.min_crossover]]
start = 0.0
end = 20.0
omega = 1.0
label = "tower clearance"

[[criteria.min_crossover]]
start = 15.0
end = 65.0
omega = 1.5

[criteria.time_domain]
qbar_alpha = 5000.0
gimbal_angle = 0.1
drift = 300.0
"""


def _vehicle_with(tmp_path, criteria_text: str) -> Path:
    text = (VEHICLES / "quickstart.toml").read_text()
    head, tail = text.split("[criteria]\n", 1)
    # drop the committed criteria sub-tables up to the first slice
    tail = tail[tail.index("[[slices]]") :]
    shutil.copytree(VEHICLES / "quickstart_modes", tmp_path / "quickstart_modes")
    path = tmp_path / "v.toml"
    path.write_text(head + "[criteria]\n" + criteria_text + "\n" + tail)
    return path


def test_floors_and_limits_are_read_and_written_back(tmp_path):
    v = load_vehicle(_vehicle_with(tmp_path, EXTRA))
    c = v.criteria
    assert c.min_crossover == (CrossoverFloor(0.0, 20.0, 1.0, "tower clearance"),
                               CrossoverFloor(15.0, 65.0, 1.5))  # fmt: skip
    assert c.min_crossover_at(10.0) == 1.0
    assert c.min_crossover_at(17.0) == 1.5  # overlapping phases: the larger floor
    assert c.min_crossover_at(20.0) == 1.5
    assert c.min_crossover_at(70.0) == 0.0
    assert c.time_domain.active == {"qbar_alpha": 5000.0, "drift": 300.0, "gimbal_angle": 0.1}
    back = load_vehicle(write_vehicle(v, tmp_path / "out" / "w.toml"))
    assert back.criteria == c
    # and in inch-slinch: q̄·α in psi·rad, drift in inches
    back_in = load_vehicle(write_vehicle(v, tmp_path / "out_in" / "w.toml", units="in-slinch-s"))
    assert back_in.criteria.time_domain.qbar_alpha == pytest.approx(5000.0, rel=1e-12)
    assert back_in.criteria.time_domain.drift == pytest.approx(300.0, rel=1e-12)
    text = (tmp_path / "out_in" / "w.toml").read_text()
    assert f"drift = {300.0 / 0.0254}" in text


def test_defaults_have_no_floor():
    assert Criteria().min_crossover_at(12.0) == 0.0
    assert Criteria().time_domain.active == {}


@pytest.mark.parametrize(
    ("table", "where"),
    [
        (
            "[[criteria.min_crossover]]\nstart = 10.0\nend = 5.0\nomega = 1.0\n",
            "min_crossover[0].end",
        ),
        (
            "[[criteria.min_crossover]]\nstart = 0.0\nend = 5.0\nomega = -1.0\n",
            "min_crossover[0].omega",
        ),
        ("[[criteria.min_crossover]]\nstart = 0.0\nend = 5.0\n", "min_crossover[0].omega"),
        ("[criteria.time_domain]\ngimbal = 0.1\n", "time_domain"),
    ],
)
def test_bad_entries_name_the_key(tmp_path, table, where):
    with pytest.raises(VehicleDataError, match=where.replace("[", r"\[").replace("]", r"\]")):
        load_vehicle(_vehicle_with(tmp_path, table))


def test_floor_fails_a_slow_point_with_the_engine(tmp_path):
    """check_point: a liftoff floor above the loop's own rigid crossover fails the point with the
    binding criterion rigid_crossover; a floor below it does not change the verdict."""
    from dataclasses import replace

    from rocketlin.design import check_point

    v = load_vehicle(VEHICLES / "quickstart.toml")
    s = v.slices[0]
    free = replace(v, criteria=replace(v.criteria, min_crossover=()))
    base = check_point(free, s, axis="pitch", drift_frequency=0.05)
    wc = base.rigid_crossover
    assert np.isfinite(wc) and base.passed
    hi = replace(v, criteria=replace(v.criteria, min_crossover=(CrossoverFloor(0, 5, 1.2 * wc),)))
    c = check_point(hi, s, axis="pitch", drift_frequency=0.05)
    assert not c.passed and c.binding == "rigid_crossover"
    assert c.binding_value == pytest.approx(wc) and c.slack == pytest.approx(-0.2 / 1.2)
    lo = replace(v, criteria=replace(v.criteria, min_crossover=(CrossoverFloor(0, 5, 0.8 * wc),)))
    assert check_point(lo, s, axis="pitch", drift_frequency=0.05).passed


def test_floor_is_a_verdict_of_the_report_and_of_margins_json(tmp_path):
    """slice_margins (what the report, margins.json and the flight-wide grid read) carries a
    ``rigid_crossover`` verdict against the phase's floor: a floor above the loop's crossover
    fails the slice, one below passes; the crossover it compares is where the loop's own
    |L(jω)| = 1 (checked on the loop's frequency response)."""
    import json
    from dataclasses import replace

    from rocketlin.analysis import slice_margins
    from rocketlin.report import margins_json

    v = load_vehicle(VEHICLES / "quickstart.toml")
    s = v.slices[0]

    def run(factor):
        free = replace(v, criteria=replace(v.criteria, min_crossover=()))
        wc = slice_margins(free, s).report.classified.rigid_crossover.frequency
        floors = (CrossoverFloor(0.0, 5.0, factor * wc),)
        return wc, replace(v, criteria=replace(v.criteria, min_crossover=floors))

    wc, hi = run(1.2)
    sm = slice_margins(hi, s)
    (x,) = [r for r in sm.report.verdicts if r.name == "rigid_crossover"]
    assert x.status == "fail" and not sm.passed
    assert x.value == pytest.approx(wc) and x.required == pytest.approx(1.2 * wc)
    # |L(jω_c)| = 1 by dense solves (the delay has unit magnitude)
    assert abs(sm.loop.system.frequency_response(np.array([wc]))[0, 0, 0]) == pytest.approx(
        1.0, rel=1e-6
    )
    doc = json.loads(margins_json(hi, [sm]))
    text = json.dumps(doc)
    assert '"rigid_crossover"' in text
    _, lo = run(0.8)
    sm_lo = slice_margins(lo, s)
    (x_lo,) = [r for r in sm_lo.report.verdicts if r.name == "rigid_crossover"]
    assert x_lo.status == "pass"
    assert [r.name for r in sm_lo.report.verdicts if r.failed] == []
    # dispersed verdicts do not carry the floor (a nominal design requirement)
    dispersed = slice_margins(hi, s, dispersed=True).report.verdicts
    assert all(r.name != "rigid_crossover" for r in dispersed)
