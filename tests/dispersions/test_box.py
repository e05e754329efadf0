"""Worst cases over a dispersion specification's box, on the Monte Carlo model."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from rocketlin.analysis import slice_margins
from rocketlin.dispersions import (
    DispersionSpecError,
    case_columns,
    dispersed_case,
    dispersion_box,
    load_vehicle_with_dispersions,
    margin_metric,
    slice_worst_case,
    spec_from_dict,
)

ROOT = Path(__file__).resolve().parents[2]


def test_box_of_the_quickstart_spec():
    """Uniform: its support; normal: mean ± corner_sigma·std (or ± sigma); one dimension per
    column; discrete values as choices."""
    v, spec = load_vehicle_with_dispersions(ROOT / "vehicles" / "quickstart.toml")
    s = v.slices[1]
    box = dispersion_box(spec, v, s)
    cols = case_columns(spec, v, s)
    assert set(box.names) == {c.name for c in cols}
    bend = next(c.name for c in cols if c.name.startswith("bend_freq"))
    assert box.intervals[bend] == (0.9, 1.1)
    slope = next(c.name for c in cols if c.name.startswith("gyro_slope"))
    assert box.intervals[slope] == pytest.approx((1 - 3 * 0.05, 1 + 3 * 0.05))
    assert dispersion_box(spec, v, s, sigma=2.0).intervals[slope] == pytest.approx((0.9, 1.1))
    sign = spec_from_dict(
        {
            "parameters": [
                {
                    "name": "sign",
                    "target": "sensor.slope",
                    "sensors": ["gyro"],
                    "modes": ["bend1.*"],
                    "distribution": "discrete",
                    "values": [-1.0, 1.0],
                }
            ]
        }
    )
    assert set(dispersion_box(sign, v, s).choices.values()) == {(-1.0, 1.0)}
    with pytest.raises(DispersionSpecError, match="sigma"):
        dispersion_box(spec, v, s, sigma=0.0)


def test_slice_worst_case_over_bending_frequency():
    """One parameter (first bending frequency ±10 %): the worst disk phase margin is ≤ the
    nominal one and ≤ 25 Monte Carlo cases of the same box built by the same case builder."""
    v, _ = load_vehicle_with_dispersions(ROOT / "vehicles" / "quickstart.toml")
    s = v.slices[1]
    spec = spec_from_dict({"criteria": "nominal", "parameters": [
        {"name": "f1", "target": "mode.frequency", "modes": ["bend1*"], "shared": True,
         "distribution": "uniform", "low": 0.9, "high": 1.1}]})  # fmt: skip
    r = slice_worst_case(v, s, spec, metric="disk_phase_margin_deg", grid_points=5)
    assert r.result.method == "exact-1d" and r.result.value <= r.nominal
    rng = np.random.default_rng(5)
    for x in rng.uniform(0.9, 1.1, 25):
        vc, sc = dispersed_case(v, s, spec, {"f1": x})
        mc = margin_metric(slice_margins(vc, sc, axis="pitch").report, "disk_phase_margin_deg")
        assert r.result.value <= mc
    with pytest.raises(DispersionSpecError, match="unknown metric"):
        margin_metric(slice_margins(v, s).report, "wobble")
