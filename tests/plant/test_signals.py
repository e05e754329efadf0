"""Names, the python-control view, options and the errors the builder raises."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from rocketlin.errors import ModelError
from rocketlin.linsys import LinearSystem
from rocketlin.plant import PlantOptions, build_plant, build_plants, with_axis_inputs
from rocketlin.vehicle.model import Engine, FEMBody, SloshState

from .test_three_axis import symmetric_vehicle
from .vehicles import make_vehicle, pitch_modes

ALL_OPTIONS = [
    PlantOptions(plane=p, engine=e, slosh=s)
    for p in ("pitch", "yaw", "three_axis")
    for e in ("prescribed", "torque")
    for s in ("spring", "pendulum")
]


@pytest.mark.parametrize("opts", ALL_OPTIONS, ids=lambda o: f"{o.plane}-{o.engine}-{o.slosh}")
def test_every_signal_is_named_and_control_view_round_trips(opts):
    import control

    v = symmetric_vehicle()
    plant = build_plant(
        v, v.slices[0], options=dataclasses.replace(opts, deflection_stations=("nose",))
    )
    sys = plant.system
    for names in (sys.states, sys.inputs, sys.outputs):
        assert all(isinstance(n, str) and n for n in names)
        assert len(set(names)) == len(names)
    assert sys.states == plant.coordinates + tuple(f"{c}.dot" for c in plant.coordinates)
    ctl = plant.to_control()
    assert isinstance(ctl, control.StateSpace)
    # python-control forbids '.' in signal names; the view writes it ':' and reads it back
    assert list(ctl.state_labels) == [n.replace(".", ":") for n in sys.states]
    assert list(ctl.input_labels) == [n.replace(".", ":") for n in sys.inputs]
    assert list(ctl.output_labels) == [n.replace(".", ":") for n in sys.outputs]
    back = LinearSystem.from_control(ctl)
    assert (back.states, back.inputs, back.outputs) == (sys.states, sys.inputs, sys.outputs)
    assert back.name == sys.name
    for m in "ABCD":
        np.testing.assert_array_equal(getattr(back, m), getattr(sys, m))
    for a in opts.axes:
        assert f"{a}.theta" in sys.outputs and f"rate.{a}" in sys.outputs
    kinds = ("torque",) if opts.engine == "torque" else ("delta", "delta_dot", "delta_ddot")
    axis_plant = with_axis_inputs(plant)
    for a in opts.lateral_axes:
        assert f"wind.{a}.alpha" in sys.inputs and f"nose.{a}.deflection" in sys.outputs
        for k in kinds:
            assert f"tvc.{a}.{k}" in axis_plant.inputs


def test_plant_is_frozen():
    v = make_vehicle(modes=pitch_modes(1))
    plant = build_plant(v, v.slices[0])
    with pytest.raises(dataclasses.FrozenInstanceError):
        plant.M = np.eye(2)
    with pytest.raises(ValueError):
        plant.K[0, 0] = 1.0
    assert not plant.system.A.flags.writeable


def test_options_are_strict():
    with pytest.raises(TypeError):
        PlantOptions(planes="pitch")  # unknown keyword
    with pytest.raises(TypeError):
        PlantOptions("pitch")  # keyword-only
    for bad in (
        dict(plane="roll"),
        dict(engine="stiff"),
        dict(slosh="cfd"),
        dict(n_modes=-1),
        dict(max_mode_frequency=-1.0),
        dict(mass_matrix_check="ignore"),
    ):
        with pytest.raises(ModelError):
            PlantOptions(**bad)
    v = make_vehicle()
    with pytest.raises(TypeError):
        build_plant(v, v.slices[0], PlantOptions())


def test_mode_selection_by_count_and_frequency():
    v = make_vehicle(modes=pitch_modes(3))
    assert build_plant(v, v.slices[0], options=PlantOptions(n_modes=2)).n_modes == 2
    plant = build_plant(v, v.slices[0], options=PlantOptions(max_mode_frequency=31.0))
    assert plant.mode_frequencies == {"bend1.pitch.q": 12.0, "bend2.pitch.q": 30.0}
    # pitch-only modes do not enter the yaw model
    assert build_plant(v, v.slices[0], options=PlantOptions(plane="yaw")).n_modes == 0


def test_rate_blend_weights_must_sum_to_one():
    v = make_vehicle(rate_blend={"gyro_aft": 0.7, "gyro_fwd": 0.4})
    with pytest.raises(ModelError, match="sum to 1.1"):
        build_plant(v, v.slices[0])
    v = make_vehicle(rate_blend={"imu": 1.0})
    with pytest.raises(ModelError, match="not rate gyros"):
        build_plant(v, v.slices[0])
    v = make_vehicle(rate_blend={"gyro_aft": 0.25, "gyro_fwd": 0.75})
    plant = build_plant(v, v.slices[0])
    c = plant.Cv
    o = plant.outputs.index
    np.testing.assert_allclose(
        c[o("rate.pitch")], 0.25 * c[o("gyro_aft.pitch.rate")] + 0.75 * c[o("gyro_fwd.pitch.rate")]
    )


def test_inconsistent_data_is_reported():
    v = make_vehicle(fem_body=FEMBody(True, True))
    bad = dataclasses.replace(v, fem_body=FEMBody(False, False))
    with pytest.raises(ModelError, match="fem_body"):
        build_plant(bad, bad.slices[0])
    a_x = v.slices[0].axial_acceleration
    wrong = (SloshState("lox", 3000.0, np.array([20.0, 0, 0]), 3.0, 0.0, 2 * a_x / 9.0),)
    v = make_vehicle(slosh=wrong)
    build_plant(v, v.slices[0])  # spring model does not use the length
    with pytest.raises(ModelError, match="pendulum length"):
        build_plant(v, v.slices[0], options=PlantOptions(slosh="pendulum"))
    v = make_vehicle(velocity=0.0)
    with pytest.raises(ModelError, match="airspeed"):
        build_plant(v, v.slices[0])
    v = make_vehicle(thrust={"e1": 1e6, "e9": 1e6})
    with pytest.raises(ModelError, match="unknown engines"):
        build_plant(v, v.slices[0])
    v = make_vehicle(mass=3000.0)
    with pytest.raises(ModelError, match="leaves"):
        build_plant(v, v.slices[0])
    v = make_vehicle(engines=(Engine("e1", "gimbal", np.zeros(3), 1500.0, 0.8, 10.0),))
    with pytest.raises(ModelError, match="inertia about the gimbal"):
        build_plant(v, v.slices[0])
    v = make_vehicle(
        engines=(Engine("e1", "gimbal", np.zeros(3), 0.0, 0.0, 0.0),), slosh=(), tanks=()
    )
    with pytest.raises(Exception, match="not positive definite|singular"):
        build_plant(v, v.slices[0], options=PlantOptions(engine="torque"))


def test_zero_airspeed_without_aero_and_all_slices():
    v = make_vehicle(velocity=0.0, n_alpha=0.0)
    plant = build_plant(v, v.slices[0])
    row = plant.outputs.index("pitch.alpha")
    np.testing.assert_array_equal(plant.Cv[row], 0.0)
    (only,) = build_plants(v)
    np.testing.assert_array_equal(only.K, plant.K)
