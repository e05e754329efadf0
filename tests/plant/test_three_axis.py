"""The coupled three-axis model: exact decoupling when symmetric, coupling when not, roll, mixing."""

from __future__ import annotations

import numpy as np
import pytest

from rocketlin.plant import PlantOptions, build_plant, engine_mixing, with_axis_inputs
from rocketlin.vehicle.model import Engine

from .test_rigid import assert_same_poles
from .vehicles import STATIONS, beam_like, make_vehicle, mode_set, planar_columns

XS = np.array(list(STATIONS.values()))
R = 1.5  # radial offset of the outboard engines, m
S = 1j * np.array([0.4, 2.0, 11.0, 41.0])


def _engines(mass=1500.0, l_e=0.8, i_c=800.0):
    pos = [(0, R, 0), (0, -R, 0), (0, 0, R), (0, 0, -R)]
    return tuple(
        Engine(f"e{k + 1}", "gimbal", np.array(p, dtype=float), mass, l_e, i_c + mass * l_e**2)
        for k, p in enumerate(pos)
    )


def _mirrored_modes(extra=()):
    specs = []
    for i, w in enumerate((12.0, 30.0)):
        phi, dphi = beam_like(i + 2, 2e-3, XS)
        specs.append((f"bend{i + 1}p", w, 0.005, planar_columns(phi, dphi, "pitch")))
        specs.append((f"bend{i + 1}y", w, 0.005, planar_columns(phi, dphi, "yaw")))
    return mode_set(specs + list(extra))


def symmetric_vehicle(**kw):
    args = dict(engines=_engines(), modes=_mirrored_modes(), inertia=np.diag([3e5, 1.5e7, 1.5e7]))
    args.update(kw)
    return make_vehicle(**args)


def _tf(plant, out, inp):
    g = plant.system.evaluate(S)
    return g[:, plant.outputs.index(out), plant.inputs.index(inp)]


PITCH_OUT = (
    "gyro_aft.pitch.rate",
    "imu.pitch.attitude",
    "acc.pitch.accel",
    "rate.pitch",
    "pitch.alpha",
)
PITCH_IN = ("tvc.pitch.delta", "tvc.pitch.delta_dot", "tvc.pitch.delta_ddot", "wind.pitch.alpha")


@pytest.mark.parametrize("slosh", ["spring", "pendulum"])
def test_symmetric_three_axis_model_decouples_into_the_planar_models(slosh):
    """Axisymmetric vehicle (c.g. on the axis, I_yy = I_zz, no products of inertia, pitch and yaw
    modes mirrored, four engines in a + pattern): the three-axis model with axis-level inputs
    has the poles of the pitch and yaw models plus the free roll pair at 0, the pitch transfer
    functions of the planar model, and no pitch-to-yaw transfer."""
    v = symmetric_vehicle()
    opts = dict(slosh=slosh)
    pitch = build_plant(v, v.slices[0], options=PlantOptions(plane="pitch", **opts))
    yaw = build_plant(v, v.slices[0], options=PlantOptions(plane="yaw", **opts))
    full = with_axis_inputs(
        build_plant(v, v.slices[0], options=PlantOptions(plane="three_axis", **opts))
    )
    assert_same_poles(
        full.poles(), np.concatenate([pitch.poles(), yaw.poles(), [0.0, 0.0]]), rtol=1e-9
    )
    for out in PITCH_OUT:
        for inp in PITCH_IN:
            ref = _tf(pitch, out, inp)
            np.testing.assert_allclose(
                _tf(full, out, inp), ref, rtol=1e-9, atol=1e-12 * np.abs(ref).max()
            )
            yaw_out = out.replace("pitch", "yaw")
            assert np.all(np.abs(_tf(full, yaw_out, inp)) <= 1e-11 * np.abs(ref).max())
    # yaw mirrors pitch: same poles, same transfer functions under the documented signs
    assert_same_poles(pitch.poles(), yaw.poles(), rtol=1e-9)
    for out in PITCH_OUT:
        for inp in PITCH_IN:
            np.testing.assert_allclose(
                _tf(yaw, out.replace("pitch", "yaw"), inp.replace("pitch", "yaw")),
                _tf(pitch, out, inp),
                rtol=1e-9,
                atol=1e-12 * np.abs(_tf(pitch, out, inp)).max(),
            )


def test_single_engine_torque_driven_model_decouples():
    v = symmetric_vehicle(engines=None)  # default: one engine on the axis
    opts = dict(engine="torque")
    pitch = build_plant(v, v.slices[0], options=PlantOptions(plane="pitch", **opts))
    yaw = build_plant(v, v.slices[0], options=PlantOptions(plane="yaw", **opts))
    full = with_axis_inputs(
        build_plant(v, v.slices[0], options=PlantOptions(plane="three_axis", **opts))
    )
    assert "tvc.pitch.torque" in full.inputs and "tvc.pitch.delta" in full.outputs
    assert_same_poles(
        full.poles(), np.concatenate([pitch.poles(), yaw.poles(), [0.0, 0.0]]), rtol=1e-9
    )
    ref = _tf(pitch, "gyro_fwd.pitch.rate", "tvc.pitch.torque")
    np.testing.assert_allclose(_tf(full, "gyro_fwd.pitch.rate", "tvc.pitch.torque"), ref, rtol=1e-9)
    ref = _tf(pitch, "tvc.pitch.delta", "tvc.pitch.torque")
    np.testing.assert_allclose(_tf(full, "tvc.pitch.delta", "tvc.pitch.torque"), ref, rtol=1e-9)


@pytest.mark.parametrize("kind", ["product_of_inertia", "skewed_mode"])
def test_asymmetry_couples_pitch_and_yaw(kind):
    """A product of inertia I_yz, or a mode with components in both planes, couples the planes:
    the pitch command reaches the yaw gyro and the poles leave the planar ones."""
    if kind == "product_of_inertia":
        inertia = np.array([[3e5, 0, 0], [0, 1.5e7, -2e6], [0, -2e6, 1.4e7]])
        v = symmetric_vehicle(inertia=inertia)
    else:
        phi, dphi = beam_like(3, 2e-3, XS)
        skew = 0.6 * planar_columns(phi, dphi, "pitch") + 0.8 * planar_columns(phi, dphi, "yaw")
        v = symmetric_vehicle(modes=_mirrored_modes(extra=[("skew", 21.0, 0.005, skew)]))
    full = with_axis_inputs(build_plant(v, v.slices[0], options=PlantOptions(plane="three_axis")))
    direct = np.abs(_tf(full, "gyro_aft.pitch.rate", "tvc.pitch.delta"))
    cross = np.abs(_tf(full, "gyro_aft.yaw.rate", "tvc.pitch.delta"))
    assert np.max(cross / direct) > 1e-3
    pitch = build_plant(v, v.slices[0], options=PlantOptions(plane="pitch"))
    yaw = build_plant(v, v.slices[0], options=PlantOptions(plane="yaw"))
    with pytest.raises(AssertionError):
        assert_same_poles(
            full.poles(), np.concatenate([pitch.poles(), yaw.poles(), [0, 0]]), rtol=1e-6
        )


def test_roll_from_differential_gimballing():
    r"""Massless engines, rigid vehicle, no slosh: the roll command of the geometric mixing turns
    each outboard engine tangentially by one radian per radian, so the roll moment is Σ T_k ρ_k
    and ``φ̇ / δ_roll = Σ T_k ρ_k / (I_xx s)``."""
    v = make_vehicle(
        engines=_engines(0.0, 0.0, 0.0), slosh=(), tanks=(), inertia=np.diag([3e5, 1.5e7, 1.5e7])
    )
    ts = v.slices[0]
    plant = with_axis_inputs(build_plant(v, ts, options=PlantOptions(plane="three_axis")))
    total = sum(ts.thrust.values()) * R
    np.testing.assert_allclose(
        _tf(plant, "gyro_aft.roll.rate", "tvc.roll.delta"),
        total / (ts.mass.inertia[0, 0] * S),
        rtol=1e-10,
    )
    for out in ("gyro_aft.pitch.rate", "gyro_aft.yaw.rate"):
        assert np.all(np.abs(_tf(plant, out, "tvc.roll.delta")) < 1e-12)


def test_geometric_mixing_and_override():
    """E·X = diag(Σ T l, Σ T l, Σ T ρ) with the moment effectiveness E computed here from the
    engine positions and thrusts (forces T (0, −δ_y, δ_p), moments r × f); the + pattern gives
    unit pitch/yaw columns and unit tangential roll deflections. ControllerSpec.mixing wins."""
    engines = (
        Engine("a", "gimbal", np.array([0.0, 1.2, 0.4]), 0, 0, 0),
        Engine("b", "gimbal", np.array([-0.3, -1.0, 0.9]), 0, 0, 0),
        Engine("c", "gimbal", np.array([0.2, 0.1, -1.4]), 0, 0, 0),
    )
    thrust = {"a": 1.0e6, "b": 1.3e6, "c": 0.8e6}
    v = make_vehicle(engines=engines, thrust=thrust, slosh=(), tanks=())
    ts = v.slices[0]
    mix = engine_mixing(v, ts)
    cg = ts.mass.cg
    e = np.zeros((3, 6))
    for k, eng in enumerate(engines):
        r = eng.position - cg
        t = thrust[eng.name]
        for j, f in enumerate((np.array([0, 0, t]), np.array([0, -t, 0]))):
            m = np.cross(r, f)
            e[:, 2 * k + j] = (m[1], m[2], m[0])
    arms = np.array([cg[0] - eng.position[0] for eng in engines])
    radii = np.array([np.hypot(*(eng.position - cg)[1:]) for eng in engines])
    t = np.array(list(thrust.values()))
    np.testing.assert_allclose(
        e @ mix, np.diag([t @ arms, t @ arms, t @ radii]), rtol=1e-9, atol=1e-6 * t.sum()
    )
    plus = symmetric_vehicle()
    mix = engine_mixing(plus, plus.slices[0])
    np.testing.assert_allclose(mix[:, 0], [1, 0, 1, 0, 1, 0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(mix[:, 1], [0, 1, 0, 1, 0, 1, 0, 1], atol=1e-12)
    np.testing.assert_allclose(mix[:, 2], [1, 0, -1, 0, 0, 1, 0, -1], atol=1e-12)
    given = np.arange(16.0).reshape(8, 2)
    override = symmetric_vehicle(mixing=given)
    mix = engine_mixing(override, override.slices[0])
    np.testing.assert_array_equal(mix[:, :2], given)
    np.testing.assert_array_equal(mix[:, 2], 0.0)


def test_per_engine_inputs_and_axis_helper_names():
    v = symmetric_vehicle()
    plant = build_plant(v, v.slices[0], options=PlantOptions(plane="three_axis"))
    assert "tvc.e3.yaw.delta_ddot" in plant.inputs and not plant.axis_level
    axis = with_axis_inputs(plant)
    assert [i for i in axis.inputs if i.startswith("tvc.")] == [
        f"tvc.{a}.{k}"
        for k in ("delta", "delta_dot", "delta_ddot")
        for a in ("pitch", "yaw", "roll")
    ]
    assert with_axis_inputs(axis) is axis
    assert {"roll.phi", "yaw.psi", "pitch.theta", "yaw.y", "pitch.z"} <= set(axis.coordinates)


def test_torsion_mode_stays_in_roll():
    """A torsion mode (rx only) of the symmetric vehicle enters the three-axis model only, and
    only in roll: the pitch transfer functions stay those of the planar model, the roll gyro sees
    the mode through its rx slope, and the pitch and yaw poles are all still there."""
    tors = np.zeros((len(XS), 6))
    tors[:, 3] = 4e-3 * np.cos(np.pi * XS / 40.0)
    v = symmetric_vehicle(modes=_mirrored_modes(extra=[("tors1", 25.0, 0.01, tors)]))
    full = with_axis_inputs(build_plant(v, v.slices[0], options=PlantOptions(plane="three_axis")))
    pitch = build_plant(v, v.slices[0], options=PlantOptions(plane="pitch"))
    yaw = build_plant(v, v.slices[0], options=PlantOptions(plane="yaw"))
    assert "tors1.q" in full.coordinates and pitch.n_modes == yaw.n_modes == 2
    ref = _tf(pitch, "gyro_aft.pitch.rate", "tvc.pitch.delta")
    np.testing.assert_allclose(_tf(full, "gyro_aft.pitch.rate", "tvc.pitch.delta"), ref, rtol=1e-9)
    assert np.all(np.abs(_tf(full, "gyro_aft.roll.rate", "tvc.pitch.delta")) < 1e-12)
    row = full.Cv[full.outputs.index("gyro_aft.roll.rate")]
    assert row[full.coordinate_index("tors1.q")] == pytest.approx(tors[1, 3])
    poles = full.poles()
    for p in np.concatenate([pitch.poles(), yaw.poles()]):
        assert np.min(np.abs(poles - p)) < 1e-9 * max(1.0, abs(p))
