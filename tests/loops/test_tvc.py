"""The standard TVC loop of the example vehicles equals the product of its blocks' responses."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from rocketlin.blocks import actuator, control_law, sensor_dynamics
from rocketlin.errors import ModelError
from rocketlin.loops import LoopOptions, tvc_loop
from rocketlin.vehicle import AxisGains, load_vehicle

ROOT = Path(__file__).resolve().parents[2]


def _resp(sys, omega, outputs, inputs):
    g = sys.frequency_response(omega)
    oi = [sys.output_index(o) for o in outputs]
    ii = [sys.input_index(i) for i in inputs]
    return g[:, oi][:, :, ii]


@pytest.mark.parametrize(
    ("name", "k", "axis"), [("quickstart", 1, "pitch"), ("heavy_launcher", 3, "yaw")]
)
def test_loop_equals_hand_product_of_blocks(name, k, axis):
    """L(jω) = −K(jω)·S(jω)·P(jω)·A(jω)·e^{−jωτ} (1 + L = 0, negative feedback in K)."""
    v = load_vehicle(ROOT / "vehicles" / f"{name}.toml")
    s = v.slices[k]
    loop = tvc_loop(v, s, axis=axis)
    omega = np.logspace(-2, 2.5, 300)
    act = actuator(v.actuator, channel=axis)
    law = control_law(v.controller, axis, t=s.t, gains=loop.gains)
    plant = loop.plant.system
    tvc_in = [u for u in act.outputs if u in plant.inputs]
    sensors_out = [y for y in law.inputs]
    a = _resp(act, omega, tvc_in, [f"cmd.{axis}"])
    p = _resp(plant, omega, sensors_out, tvc_in)
    sens = np.ones((omega.size, len(sensors_out)), complex)
    for j, y in enumerate(sensors_out):
        sensor = v.sensor(y.split(".")[0])
        if sensor.bandwidth is not None:
            sens[:, j] = sensor_dynamics(sensor, axis=axis).frequency_response(omega)[:, 0, 0]
    kk = _resp(law, omega, [f"cmd.{axis}"], sensors_out)
    hand = -np.einsum("wij,wj,wjk,wkl->wil", kk, sens, p, a)[:, 0, 0] * np.exp(
        -1j * omega * loop.delay
    )
    ours = loop.open_loop.response(omega)[:, 0, 0]
    np.testing.assert_allclose(ours, hand, rtol=1e-9, atol=1e-12 * np.abs(hand).max())


def test_delay_includes_half_sample_of_the_hold():
    v = load_vehicle(ROOT / "vehicles" / "heavy_launcher.toml")
    loop = tvc_loop(v, v.slices[0])
    assert loop.delay == pytest.approx(v.controller.delay + 0.5 / v.controller.sample_rate)
    assert tvc_loop(v, v.slices[0], options=LoopOptions(sampling=False)).delay == v.controller.delay


def test_gain_override_and_bad_axis():
    v = load_vehicle(ROOT / "vehicles" / "quickstart.toml")
    g = AxisGains(kp=1.0, kd=0.5)
    loop = tvc_loop(v, v.slices[0], options=LoopOptions(gains=g))
    assert loop.gains == g
    with pytest.raises(ModelError, match="axis"):
        tvc_loop(v, v.slices[0], axis="roll")


def test_roll_loop_is_broken_with_pitch_and_yaw_closed():
    """Roll: three-axis plant through the mixing matrix; at low frequency L → −kp·μ_roll/s², so
    ω²·L(jω) tends to −kp·(roll control effectiveness) < 0; a single on-axis engine has none."""
    v = load_vehicle(ROOT / "vehicles" / "heavy_launcher.toml")
    s = v.slices[0]
    loop = tvc_loop(v, s, axis="roll")
    assert loop.open_loop.at == ("cmd.roll",)
    # the pitch and yaw loops are closed inside L: their actuator states are L's states
    assert any(x.startswith("act.pitch") for x in loop.system.states)
    assert any(x.startswith("act.yaw") for x in loop.system.states)
    w = np.array([1e-3, 2e-3])
    lw = loop.open_loop.response(w)[:, 0, 0] * w**2
    assert np.all(lw.real < 0) and abs(lw[0] - lw[1]) < 1e-3 * abs(lw[0])
    with pytest.raises(ModelError, match="roll authority"):
        tvc_loop(v, v.slices[-1], axis="roll")  # upper stage: one gimballed engine on the axis
