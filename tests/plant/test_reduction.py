"""Mode truncation and static residualisation, with their maps back to the original states."""

from __future__ import annotations

import numpy as np
import pytest

from rocketlin.errors import ModelError
from rocketlin.plant import PlantOptions, build_plant, residualize_modes, truncate_modes
from rocketlin.vehicle.model import ModeSet

from .test_rigid import assert_same_poles
from .vehicles import make_vehicle, pitch_modes

OUTPUTS = (
    "gyro_aft.pitch.rate",
    "imu.pitch.attitude",
    "acc.pitch.accel",
    "pitch.alpha",
    "rate.pitch",
)


@pytest.fixture(scope="module", params=[False, True], ids=["rigid-aero", "aero-on-modes"])
def plant(request):
    v = make_vehicle(modes=pitch_modes(3))
    opts = PlantOptions(deflection_stations=("nose",), aero_on_modes=request.param)
    return build_plant(v, v.slices[0], options=opts)


def _dc_gain(sys, outputs):
    """G(0) = D − C A⁻¹ B after deleting the lateral position z: no row of A, no output depends
    on z (A[:, z] = 0, C[:, z] = 0), so it is an uncontrollable-unobservable integrator and the
    remaining A is invertible (aerodynamics and a_x > 0 make the cubic's constant term
    μ_α a_x / V non-zero)."""
    iz = sys.state_index("pitch.z")
    assert np.all(sys.A[:, iz] == 0) and np.all(sys.C[:, iz] == 0)
    keep = [i for i in range(sys.nstates) if i != iz]
    a = sys.A[np.ix_(keep, keep)]
    rows = [sys.output_index(o) for o in outputs]
    return sys.D[rows] - sys.C[np.ix_(rows, keep)] @ np.linalg.solve(a, sys.B[keep])


def test_truncation_by_count_and_frequency(plant):
    red = truncate_modes(plant, count=1)
    assert red.model.n_modes == 1 and red.method == "truncation"
    assert red.removed == ("bend2.pitch.q", "bend3.pitch.q")
    assert red.model.coordinates == ("pitch.z", "pitch.theta", "bend1.pitch.q", "slosh.lox.pitch.x")
    same = truncate_modes(plant, max_frequency=20.0)
    assert same.model.coordinates == red.model.coordinates
    # the map back places every kept state and zeros the removed ones
    x = np.arange(1.0, 1.0 + red.model.system.nstates)
    full = red.to_original(x)
    for i, name in enumerate(red.model.states):
        assert full[plant.states.index(name)] == x[i]
    for name in red.removed:
        assert full[plant.states.index(name)] == 0.0
        assert full[plant.states.index(name + ".dot")] == 0.0
    with pytest.raises(ModelError):
        truncate_modes(plant)


def test_truncating_a_decoupled_mode_leaves_the_other_poles():
    """A mode with zero shapes at every station used is decoupled: removing it removes exactly
    its pole pair."""
    modes = pitch_modes(2)
    shapes = np.array(modes.shapes)
    extra = np.zeros((shapes.shape[0], 6, 1))
    extra[-1, 2, 0] = 1e-3  # only at the nose station, which nothing uses
    modes = ModeSet(
        np.r_[modes.frequencies, 70.0],
        np.r_[modes.damping, 0.01],
        modes.stations,
        np.concatenate([shapes, extra], axis=2),
        modes.labels + ("loose",),
        modes.body,
    )
    v = make_vehicle(modes=modes)
    full = build_plant(v, v.slices[0])
    red = truncate_modes(full, max_frequency=60.0)
    assert red.removed == ("loose.pitch.q",)
    pair = -0.01 * 70 + 1j * 70 * np.sqrt(1 - 1e-4) * np.array([1, -1])
    assert_same_poles(full.poles(), np.r_[red.model.poles(), pair], rtol=1e-10)


def test_static_residualisation_keeps_the_dc_gain_exactly(plant):
    red = residualize_modes(plant, count=1)
    assert red.method == "residualisation" and red.model.n_modes == 1
    outs = OUTPUTS + ("nose.pitch.deflection",)
    g_full = _dc_gain(plant.system, outs)
    g_red = _dc_gain(red.model.system, outs)
    np.testing.assert_allclose(g_red, g_full, rtol=1e-9, atol=1e-12 * np.abs(g_full).max())
    # truncation does not keep it (the removed modes respond statically to δ and wind)
    g_trunc = _dc_gain(truncate_modes(plant, count=1).model.system, outs)
    assert np.max(np.abs(g_trunc - g_full)) > 1e-6 * np.abs(g_full).max()
    # the map back puts the removed modes in static balance: rows r of K q + C_·k q̇_k = B u
    rng = np.random.default_rng(1)
    x = rng.normal(size=red.model.system.nstates)
    u = rng.normal(size=len(plant.inputs))
    full = red.to_original(x, u)
    q = full[: len(plant.coordinates)]
    r_idx = [plant.coordinates.index(c) for c in red.removed]
    qd = full[len(plant.coordinates) :]
    lhs = plant.K @ q + (plant.C @ np.where(np.isin(np.arange(q.size), r_idx), 0.0, qd))
    np.testing.assert_allclose(
        lhs[r_idx], (plant.B @ u)[r_idx], rtol=1e-9, atol=1e-9 * np.abs(plant.B @ u).max()
    )
    for i, name in enumerate(red.model.states):
        assert full[plant.states.index(name)] == pytest.approx(x[i])
