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
