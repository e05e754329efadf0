"""Dimensions declared once: sample_rate in Hz, ka in rad/(length/s²) (issue 21)."""

from __future__ import annotations

from pathlib import Path

import pytest

from rocketlin.errors import VehicleDataError
from rocketlin.units import DIMENSIONS, UNIT_SYSTEMS
from rocketlin.vehicle import load_vehicle

ROOT = Path(__file__).resolve().parents[2]
QUICKSTART = ROOT / "vehicles" / "quickstart.toml"


def _variant(tmp_path, extra: str) -> Path:
    text = QUICKSTART.read_text().replace("[controller]\n", f"[controller]\n{extra}\n", 1)
    text = text.replace(
        'file = "quickstart_modes/', f'file = "{QUICKSTART.parent}/quickstart_modes/'
    )
    p = tmp_path / "v.toml"
    p.write_text(text)
    return p


def test_sample_rate_is_read_in_hz(tmp_path):
    v = load_vehicle(_variant(tmp_path, "sample_rate = 50.0"))
    assert v.controller.sample_rate == 50.0
    with pytest.raises(VehicleDataError, match="Hz") as err:
        load_vehicle(_variant(tmp_path, "sample_rate = -50.0"))
    assert "rad/s" not in str(err.value)


def test_ka_dimension_converts_with_the_length_unit():
    us = UNIT_SYSTEMS["in-slinch-s"]
    dim = DIMENSIONS["gain_per_acceleration"]
    # 1 rad per (in/s²) is 1/0.0254 rad per (m/s²)
    assert us.factor(dim) == pytest.approx(1.0 / 0.0254)
    assert us.unit_name(dim) == "rad/(in/s²)"
    assert UNIT_SYSTEMS["SI"].unit_name(DIMENSIONS["frequency_hz"]) == "Hz"
