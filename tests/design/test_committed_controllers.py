"""The example vehicles carry controllers that meet their own criteria everywhere.

The margins engine (not the design's surrogate) judges every slice and mid-interval point of
both axes, including the minimum rigid crossover of each flight phase
(``[[criteria.min_crossover]]``).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from rocketlin.design import check_design
from rocketlin.vehicle import load_vehicle

VEHICLES = Path(__file__).resolve().parents[2] / "vehicles"


def _assert_meets_everything(name: str) -> None:
    v = load_vehicle(VEHICLES / name)
    checks = check_design(v, axes=("pitch", "yaw"), per_interval=1, drift_frequency=0.05)
    verified = [c for c in checks if c.skipped is None]
    assert verified and all(c.passed for c in verified), [
        (c.label, c.axis, c.binding, c.binding_value) for c in verified if not c.passed
    ]
    floor = v.criteria.min_crossover_at
    low = [
        (c.label, c.axis, c.rigid_crossover)
        for c in verified
        if not c.rigid_crossover >= floor(c.t)
    ]
    assert not low


def test_quickstart_controller_meets_its_criteria_at_slices_and_midpoints():
    _assert_meets_everything("quickstart.toml")
    v = load_vehicle(VEHICLES / "quickstart.toml")
    assert v.criteria.min_crossover_at(1.0) == 1.0 and v.criteria.min_crossover_at(35.0) == 1.5
    ctl = v.controller
    assert any(f.kind == "notch" for f in ctl.filters)  # the scheduled bend1 notch


@pytest.mark.slow
def test_heavy_launcher_controller_meets_its_criteria_at_slices_and_midpoints():
    _assert_meets_everything("heavy_launcher.toml")
