"""The design writer converts every gain by its declared dimension (issue 21: ka's dimension
declared once, in ``rocketlin.vehicle.schema.GAIN_DIMENSIONS``)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from rocketlin import load_vehicle
from rocketlin.design.schedule import controller_table
from rocketlin.vehicle.model import AxisGains, GainSchedule

ROOT = Path(__file__).resolve().parents[2]
INCH = 0.0254  # m


@pytest.fixture(scope="module")
def vehicle():
    v = load_vehicle(ROOT / "vehicles" / "quickstart.toml")
    ctl = replace(
        v.controller,
        axes={"pitch": AxisGains(kp=2.0, kd=0.5, ki=0.1, ka=0.01)},
        schedule=GainSchedule(
            times=np.array([0.0, 10.0]),
            gains={
                "pitch": {
                    "kp": np.array([2.0, 3.0]),
                    "ka": np.array([0.01, 0.02]),
                    "kpos": np.array([1e-3, 2e-3]),
                }
            },  # fmt: skip
        ),
    )
    return replace(v, controller=ctl)


def test_gains_in_a_file_with_inch_lengths(vehicle):
    table = controller_table(vehicle, length_m=INCH)
    # rad/(m/s²) → rad/(in/s²): 1 in/s² = 0.0254 m/s², so the number shrinks by 0.0254
    assert table["pitch"]["ka"] == pytest.approx(0.01 * INCH, rel=1e-15)
    assert table["pitch"]["kp"] == 2.0 and table["pitch"]["kd"] == 0.5  # rad/rad, s
    assert table["pitch"]["ki"] == 0.1  # 1/s
    sched = table["schedule"]["pitch"]
    assert sched["ka"] == pytest.approx([0.01 * INCH, 0.02 * INCH], rel=1e-15)
    assert sched["kpos"] == pytest.approx([1e-3 * INCH, 2e-3 * INCH], rel=1e-15)  # rad/in
    assert sched["kp"] == [2.0, 3.0]


def test_si_file_keeps_the_numbers(vehicle):
    table = controller_table(vehicle, length_m=1.0)
    assert table["pitch"]["ka"] == 0.01
    assert table["schedule"]["pitch"]["kpos"] == [1e-3, 2e-3]
