"""Schedules: building, flying (gains_at), the smoothing QP, and writing a vehicle file."""

import numpy as np
import pytest

from rocketlin.blocks import gains_at
from rocketlin.design import build_schedule, smooth_schedule, with_schedule, write_design
from rocketlin.errors import ModelError
from rocketlin.vehicle import AxisGains, FilterSpec, load_vehicle

FILTERS = (FilterSpec("lowpass2", {"omega": 14.0, "zeta": 0.5}, path="command", name="bend"),)


def _gains(n, scale=1.0):
    return [AxisGains(kp=scale * (1 + k), kd=scale * (0.5 + 0.1 * k)) for k in range(n)]


def test_schedule_flies_the_designed_gains():
    v = load_vehicle("vehicles/quickstart.toml")
    n = len(v.slices)
    sched = build_schedule(v.times, {"pitch": _gains(n), "yaw": _gains(n, 2.0)})
    vd = with_schedule(v, sched, FILTERS)
    for k, s in enumerate(v.slices):
        assert gains_at(vd.controller, "pitch", t=s.t) == AxisGains(kp=1 + k, kd=0.5 + 0.1 * k)
    t = 0.5 * (v.slices[0].t + v.slices[1].t)
    g = gains_at(vd.controller, "yaw", t=t)
    assert g.kp == pytest.approx(2.0 * 1.5) and g.kd == pytest.approx(2.0 * 0.55)
    assert vd.controller.filters == FILTERS


def test_smoothing_keeps_an_affine_schedule_and_respects_bounds_and_monotonicity():
    t = np.array([0.0, 10.0, 30.0, 60.0, 100.0])
    line = 2.0 + 0.03 * t
    out = smooth_schedule(t, line, line * 0.9, line * 1.1, smoothness=10.0)
    assert out == pytest.approx(line, rel=1e-6)  # zero slope change and zero misfit: the optimum
    zig = np.array([1.0, 2.0, 1.0, 2.0, 1.0])
    lo, hi = zig * 0.85, zig * 1.15
    s = smooth_schedule(t, zig, lo, hi, smoothness=100.0)
    assert np.all(s >= lo - 1e-9) and np.all(s <= hi + 1e-9)
    assert np.abs(np.diff(s, 2)).sum() < np.abs(np.diff(zig, 2)).sum()
    m = smooth_schedule(t, zig, 0.5 * zig, 1.5 * zig, monotone="increasing")
    assert np.all(np.diff(m) >= -1e-9)
    with pytest.raises(ModelError, match="infeasible"):  # [1.7, 2.3] then [0.85, 1.15]
        smooth_schedule(t, zig, lo, hi, monotone="increasing")


def test_smoothing_does_not_smooth_across_a_break():
    t = np.arange(6.0)
    g = np.array([1.0, 1.0, 1.0, 5.0, 5.0, 5.0])
    out = smooth_schedule(t, g, 0.5 * g, 1.5 * g, breaks=(2,), smoothness=1e3)
    assert out == pytest.approx(g, rel=1e-6)
    with pytest.raises(ModelError, match="lower"):
        smooth_schedule(t, g, g, 0.5 * g)


def test_written_vehicle_loads_back_with_the_design(tmp_path):
    src = "vehicles/heavy_launcher.toml"
    v = load_vehicle(src)
    n = len(v.slices)
    gains = [AxisGains(kp=1.0 + k, kd=2.0, ka=1e-3 * k) for k in range(n)]
    vd = with_schedule(v, build_schedule(v.times, {"pitch": gains, "yaw": gains}), FILTERS)
    out = write_design(src, vd, tmp_path / "sub" / "designed.toml", note="test")
    back = load_vehicle(out)
    assert back.controller.filters[0].params["omega"] == pytest.approx(14.0)
    for k, s in enumerate(v.slices):
        g = gains_at(back.controller, "pitch", t=s.t)
        assert (g.kp, g.kd) == pytest.approx((1.0 + k, 2.0))
        assert g.ka == pytest.approx(1e-3 * k, rel=1e-12)  # ka in the file's units, back in SI
    assert back.controller.axes["roll"] == v.controller.axes["roll"]
    assert [s.modes.count for s in back.slices] == [s.modes.count for s in v.slices]


def test_a_redesign_replaces_the_earlier_design_note(tmp_path):
    src = "vehicles/heavy_launcher.toml"
    v = load_vehicle(src)
    first = write_design(src, v, tmp_path / "a.toml", note="controller designed by A")
    second = write_design(first, v, tmp_path / "b.toml", note="controller designed by B")
    desc = load_vehicle(second).description
    assert desc.endswith(" — controller designed by B") and "designed by A" not in desc
    assert desc.startswith(v.description.split(" — controller designed by")[0])
    third = write_design(second, v, tmp_path / "c.toml", note="other remark")
    assert load_vehicle(third).description.endswith("designed by B — other remark")
