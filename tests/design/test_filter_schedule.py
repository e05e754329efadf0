"""Scheduled filters following the tracked bending frequencies (rocketlin.design.filter_schedule)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from rocketlin.blocks import filter_from_spec
from rocketlin.design.filter_schedule import bending_tracks, schedule_filters
from rocketlin.design.law import filter_response
from rocketlin.design.midpoints import interpolate_slice
from rocketlin.vehicle import FilterSpec, load_vehicle
from rocketlin.vehicle.writer import write_vehicle

QUICKSTART = Path(__file__).resolve().parents[2] / "vehicles" / "quickstart.toml"


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle(QUICKSTART)


def _gain_db(spec, w, t):
    sys = filter_from_spec(spec, t=t)
    a, b, c, d = (np.asarray(x) for x in (sys.A, sys.B, sys.C, sys.D))
    h = c @ np.linalg.solve(1j * w * np.eye(a.shape[0]) - a, b) + d
    return 20.0 * np.log10(abs(h[0, 0]))


def _bend1_frequency(ts):
    """bend1 of the pitch plane at a (possibly interpolated) slice: by label, not by order."""
    labels = ts.modes.labels
    return float(ts.modes.frequencies[labels.index("bend1.pitch")])


def test_tracks_rise_through_flight(vehicle):
    labels, freq = bending_tracks(vehicle)
    j = labels.index("bend1.pitch")
    assert np.all(np.diff(freq[:, j]) > 0)  # the premise of the test below
    assert freq[-1, j] / freq[0, j] > 1.3


def test_scheduled_notch_keeps_its_depth_at_the_rising_mode(vehicle):
    """At every slice and between slices the notch stays on bend1: |F(jω_bend1(t))| is the
    design depth (−20 dB; analytic: ζ_N/ζ_D at the centre), while a fixed notch designed at
    lift-off has lost almost all of it by burnout."""
    (notch,) = schedule_filters(vehicle, (), notches=("bend1",), notch_depth_db=20.0)
    fixed = FilterSpec(kind="notch", params={"omega": _bend1_frequency(vehicle.slices[0]),
                                             "zeta_num": 0.05, "zeta_den": 0.5})  # fmt: skip
    times = list(vehicle.times) + [
        0.5 * (a + b) for a, b in zip(vehicle.times[:-1], vehicle.times[1:], strict=True)
    ]
    for t in times:
        ts = interpolate_slice(vehicle, t) if t not in vehicle.times else vehicle.slice_at(t)
        w = _bend1_frequency(ts)
        assert _gain_db(notch, w, t) == pytest.approx(-20.0, abs=1.0), t
        # the design-layer evaluation (used by the optimisers) agrees with the block
        h = filter_response(notch, np.array([w]), t=t)[0]
        assert 20 * np.log10(abs(h)) == pytest.approx(_gain_db(notch, w, t), abs=1e-9)
    w_end = _bend1_frequency(vehicle.slices[-1])
    assert _gain_db(fixed, w_end, vehicle.times[-1]) > -6.0  # the unscheduled notch lost 14 dB


def test_lowpass_corner_follows_the_lowest_bending_mode(vehicle):
    lp = FilterSpec(kind="lowpass2", params={"omega": 10.0, "zeta": 0.7})
    (out,) = schedule_filters(vehicle, (lp,))
    _, freq = bending_tracks(vehicle)
    low = freq.min(axis=1)
    values = np.asarray(out.params["omega"]["values"])
    np.testing.assert_allclose(values / low, 10.0 / low.min(), rtol=1e-12)
    assert values.min() == pytest.approx(10.0)


def test_scheduled_filters_round_trip_through_the_vehicle_file(vehicle, tmp_path):
    from dataclasses import replace

    filters = schedule_filters(vehicle, vehicle.controller.filters, notches=("bend1",))
    v = replace(vehicle, controller=replace(vehicle.controller, filters=filters))
    back = load_vehicle(write_vehicle(v, tmp_path / "v.toml"))
    for a, b in zip(filters, back.controller.filters, strict=True):
        for t in (1.0, 20.0, 65.0):
            w = np.array([5.0, 30.0, 40.0])
            np.testing.assert_allclose(filter_response(a, w, t=t), filter_response(b, w, t=t),
                                       rtol=1e-12)  # fmt: skip


def test_unknown_mode_is_a_clear_error(vehicle):
    from rocketlin.errors import ModelError

    with pytest.raises(ModelError, match="bend9"):
        schedule_filters(vehicle, (), notches=("bend9",))
