"""Plants between slices: the design layer uses the vehicle layer's one interpolation rule."""

import numpy as np
import pytest

from rocketlin.design import interpolate_slice, midpoints, same_configuration
from rocketlin.errors import ModelError
from rocketlin.vehicle import load_vehicle
from rocketlin.vehicle.interpolation import slice_interpolator
from rocketlin.vehicle.tracking import ModeTrackingWarning


@pytest.fixture(scope="module")
def heavy():
    return load_vehicle("vehicles/heavy_launcher.toml")


def test_interpolated_slice_is_the_linear_blend(heavy):
    s0, s1 = heavy.slices[1], heavy.slices[2]
    t = s0.t + 0.25 * (s1.t - s0.t)
    m = interpolate_slice(heavy, t)
    lam = 0.25
    assert m.t == t
    assert m.mass.mass == pytest.approx((1 - lam) * s0.mass.mass + lam * s1.mass.mass)
    assert m.mass.inertia == pytest.approx((1 - lam) * s0.mass.inertia + lam * s1.mass.inertia)
    # N_α is a product of interpolated quantities: q̄·S·C_Nα (vehicle.interpolation's rule)
    cn = (1 - lam) * s0.aero.cn_alpha + lam * s1.aero.cn_alpha
    assert m.aero.n_alpha == pytest.approx(m.qbar * s0.aero.ref_area * cn, rel=1e-12)
    for e in s0.thrust:
        assert m.thrust[e] == pytest.approx((1 - lam) * s0.thrust[e] + lam * s1.thrust[e])
    for x0, x1, xm in zip(s0.slosh, s1.slosh, m.slosh, strict=True):
        assert xm.frequency == pytest.approx((1 - lam) * x0.frequency + lam * x1.frequency)
        assert xm.pendulum_length == pytest.approx(m.axial_acceleration / xm.frequency**2)
    # the modes are the vehicle layer's interpolation, exactly
    with pytest.warns(ModeTrackingWarning):
        ref = slice_interpolator(heavy).at(t)
    assert m.modes.labels == ref.modes.labels
    np.testing.assert_array_equal(m.modes.frequencies, ref.modes.frequencies)
    np.testing.assert_array_equal(m.modes.shapes, ref.modes.shapes)
    # each matched pitch/yaw pair's frequency is linear in time along its track
    lo = np.sort(s0.modes.frequencies)[:4]
    hi = np.sort(s1.modes.frequencies)[:4]
    np.testing.assert_allclose(np.sort(m.modes.frequencies)[:4], (1 - lam) * lo + lam * hi,
                               rtol=1e-9)  # fmt: skip


def test_at_a_slice_time_the_slice_itself(heavy):
    assert interpolate_slice(heavy, heavy.slices[3].t) is heavy.slices[3]


def test_configuration_change_has_no_plant(heavy):
    k = next(i for i in range(len(heavy.slices) - 1)
             if same_configuration(heavy.slices[i], heavy.slices[i + 1]))  # fmt: skip
    s0, s1 = heavy.slices[k], heavy.slices[k + 1]
    with pytest.raises(ModelError, match="thrusting engines change"):
        interpolate_slice(heavy, 0.5 * (s0.t + s1.t))
    mids = midpoints(heavy)
    assert len(mids) == len(heavy.slices) - 1
    skipped = [m for m in mids if m.time_slice is None]
    assert [(m.left, m.right) for m in skipped] == [(k, k + 1)]
    assert "thrusting engines" in skipped[0].skipped
    with pytest.raises(ModelError, match="outside"):
        interpolate_slice(heavy, heavy.slices[-1].t + 1.0)


def test_floor_steps_are_points_and_a_step_between_midpoints_is_checked():
    """A crossover-floor step between the evenly spaced points is checked at the step itself.

    A narrow phase (19.9–20.1 s, between the 18 s and 26.5 s points of three per interval)
    whose floor lies 10 % above the committed loop's own rigid crossover at 20 s: the evenly
    spaced points alone miss it, the design layer's points catch it.
    """
    from dataclasses import replace

    from rocketlin.design import check_design, check_point, floor_steps
    from rocketlin.vehicle.model import CrossoverFloor

    v = load_vehicle("vehicles/quickstart.toml")
    assert floor_steps(v) == (10.0,)  # the quick start's 1.0 → 1.5 rad/s step
    mids = midpoints(v, per_interval=3)
    at10 = [m for m in mids if m.t == 10.0]
    assert len(at10) == 1 and (at10[0].left, at10[0].right) == (0, 1)
    assert at10[0].fraction == pytest.approx((10.0 - 1.0) / (35.0 - 1.0))
    assert at10[0].time_slice.t == 10.0
    without = midpoints(v, per_interval=3, include_floor_steps=False)
    assert [m.t for m in without] == [9.5, 18.0, 26.5, 42.5, 50.0, 57.5]
    assert sorted(m.t for m in mids) == sorted([*(m.t for m in without), 10.0])

    w20 = check_point(
        v, interpolate_slice(v, 20.0), axis="pitch", drift_frequency=0.05
    ).rigid_crossover
    assert np.isfinite(w20)
    narrow = CrossoverFloor(19.9, 20.1, 1.1 * w20, "narrow")
    crit = replace(v.criteria, min_crossover=(*v.criteria.min_crossover, narrow))
    v2 = replace(v, criteria=crit)
    assert floor_steps(v2) == (10.0, 19.9, 20.1)
    checks = check_design(v2, axes=("pitch",), per_interval=3, drift_frequency=0.05)
    low = [c for c in checks if not c.passed]
    assert {round(c.t, 6) for c in low} <= {19.9, 20.0, 20.1} and low
    assert all(c.binding == "rigid_crossover" and c.binding_required == 1.1 * w20 for c in low)
    assert all(c.kind == "midpoint" for c in low)
    # the evenly spaced points alone (no step points) pass the same vehicle
    step_t = {10.0, 19.9, 20.1}
    assert all(c.passed for c in checks if round(c.t, 6) not in step_t)
