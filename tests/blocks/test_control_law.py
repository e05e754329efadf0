"""Control law: sign convention, paths and filters, blending, schedules, mixing; sensors."""

import numpy as np
import pytest

from rocketlin import LinearSystem, ModelError
from rocketlin.blocks import (
    control_law,
    gains_at,
    lowpass2,
    mixing_block,
    mixing_from_spec,
    notch,
    sensor_dynamics,
)
from rocketlin.loops import break_loop, closed_loop
from rocketlin.vehicle.model import AxisGains, ControllerSpec, FilterSpec, GainSchedule, Sensor

MU_A, MU_C = 3.0, 5.0


def rigid_plant():
    """θ̈ = μ_α θ + μ_c δ, gyro and IMU ideal (docs/theory/design.md)."""
    return LinearSystem(
        [[0.0, 1.0], [MU_A, 0.0]],
        [[0.0], [MU_C]],
        [[0.0, 1.0], [1.0, 0.0]],
        np.zeros((2, 1)),
        ("theta", "theta_dot"),
        ("tvc.pitch.delta",),
        ("gyro.pitch.rate", "imu.pitch.attitude"),
    )


def ideal_actuator():
    return LinearSystem(
        np.zeros((0, 0)),
        np.zeros((0, 1)),
        np.zeros((1, 0)),
        [[1.0]],
        (),
        ("cmd.pitch",),
        ("tvc.pitch.delta",),
    )


def pd_spec(kp, kd, **kw):
    return ControllerSpec(
        axes={"pitch": AxisGains(kp=kp, kd=kd)},
        rate_blend={"gyro": 1.0},
        attitude_sensor="imu",
        **kw,
    )


def test_rigid_pd_closed_loop_and_sign():
    """Closed loop s² + μ_c K_D s + μ_c K_P − μ_α (docs/theory/design.md): negative feedback."""
    kp, kd = 1.5, 0.4
    items = [rigid_plant(), ideal_actuator(), control_law(pd_spec(kp, kd), "pitch")]
    poles = closed_loop(items, outputs=[]).poles()
    expect = np.roots([1.0, MU_C * kd, MU_C * kp - MU_A])
    assert np.allclose(np.sort_complex(poles), np.sort_complex(expect))


def test_analytic_phase_margin_of_rigid_pd():
    """K_P = 2μ_α/μ_c, K_D = √μ_α/μ_c: PM = 29.71° at ω = 1.1414·√μ_α (docs/theory/design.md)."""
    items = [
        rigid_plant(),
        ideal_actuator(),
        control_law(pd_spec(2 * MU_A / MU_C, np.sqrt(MU_A) / MU_C), "pitch"),
    ]
    ol = break_loop(items)
    x = np.sqrt((np.sqrt(13) - 1) / 2)  # |L| = 1 ⇔ x⁴ + x² − 3 = 0
    assert x == pytest.approx(1.1414, abs=1e-4)
    l_gc = ol.response([x * np.sqrt(MU_A)])[0, 0, 0]
    assert abs(l_gc) == pytest.approx(1.0, rel=1e-12)
    assert 180 + np.degrees(np.angle(l_gc)) == pytest.approx(
        np.degrees(np.arctan2(x, 2)), rel=1e-12
    )
    assert 180 + np.degrees(np.angle(l_gc)) == pytest.approx(29.71, abs=0.01)
    # aero gain margin: L(0) = −μ_c K_P/μ_α = −2 → 6.02 dB of gain reduction
    assert ol.response([0.0])[0, 0, 0] == pytest.approx(-2.0)


def test_paths_filters_integral_and_blend():
    f_rate = FilterSpec("lowpass2", {"omega": 30.0, "zeta": 0.5}, path="rate")
    f_att = FilterSpec("notch", {"omega": 8.0, "zeta_num": 0.05, "zeta_den": 0.5}, path="attitude")
    f_cmd = FilterSpec("lowpass2", {"omega": 50.0, "zeta": 0.7}, path="command")
    f_acc = FilterSpec("lowpass2", {"omega": 5.0, "zeta": 0.9}, path="accel")
    spec = ControllerSpec(
        axes={"yaw": AxisGains(kp=2.0, kd=0.7, ki=0.3, ka=0.01)},
        rate_blend={"g1": 0.25, "g2": 0.75},
        attitude_sensor="imu",
        accelerometer="acc",
        filters=(f_rate, f_att, f_cmd, f_acc),
    )
    law = control_law(spec, "yaw", drift_gain=0.002)
    assert law.inputs == ("g1.yaw.rate", "g2.yaw.rate", "imu.yaw.attitude", "acc.yaw.accel")
    assert law.outputs == ("cmd.yaw",)
    w = np.logspace(-1, 2, 30)
    s = 1j * w
    lr = lowpass2(30.0, 0.5).frequency_response(w)[:, 0, 0]
    na = notch(8.0, 0.05, 0.5).frequency_response(w)[:, 0, 0]
    lc = lowpass2(50.0, 0.7).frequency_response(w)[:, 0, 0]
    la = lowpass2(5.0, 0.9).frequency_response(w)[:, 0, 0]
    g = law.frequency_response(w)
    assert np.allclose(g[:, 0, 0], -lc * 0.7 * lr * 0.25, rtol=1e-10)
    assert np.allclose(g[:, 0, 1], -lc * 0.7 * lr * 0.75, rtol=1e-10)
    assert np.allclose(g[:, 0, 2], -lc * (2.0 + 0.3 / s) * na, rtol=1e-10)
    assert np.allclose(g[:, 0, 3], -lc * (0.01 + 0.002 / s) * la, rtol=1e-10)


def test_missing_sensor_and_bad_blend_raise():
    with pytest.raises(ModelError, match="rate gyro"):
        control_law(
            ControllerSpec(axes={"pitch": AxisGains(kp=1, kd=1)}, attitude_sensor="imu"), "pitch"
        )
    with pytest.raises(ModelError, match="sum to 1"):
        control_law(
            ControllerSpec(axes={"pitch": AxisGains(kd=1)}, rate_blend={"a": 0.5, "b": 0.4}),
            "pitch",
        )
    with pytest.raises(ModelError, match="no gains for axis 'roll'"):
        control_law(pd_spec(1.0, 1.0), "roll")


def test_scheduled_gains_linear_and_pchip():
    times = np.array([0.0, 10.0, 30.0])
    gains = {"pitch": {"kp": np.array([1.0, 2.0, 2.0]), "kd": np.array([0.1, 0.3, 0.7])}}
    spec = ControllerSpec(axes={"pitch": AxisGains(ki=0.05)}, schedule=GainSchedule(times, gains))
    g = gains_at(spec, "pitch", t=5.0)
    assert (g.kp, g.kd, g.ki) == pytest.approx((1.5, 0.2, 0.05))
    with pytest.raises(ModelError, match="flight time"):
        gains_at(spec, "pitch")
    with pytest.raises(ModelError, match="outside"):
        gains_at(spec, "pitch", t=40.0)
    assert gains_at(spec, "pitch", t=40.0, outside="hold").kp == 2.0
    pch = ControllerSpec(schedule=GainSchedule(times, gains, interpolation="pchip"))
    # PCHIP preserves the flat segment of kp (monotone data, d = 0 on [10, 30])
    assert gains_at(pch, "pitch", t=20.0).kp == pytest.approx(2.0, abs=1e-15)
    assert 1.5 < gains_at(pch, "pitch", t=5.0).kp < 2.0


def test_engine_mixing():
    mat = np.array([[1.0, 0.0, 0.5], [0.0, 1.0, 0.0], [1.0, 0.0, -0.5], [0.0, 1.0, 0.0]])
    mix = mixing_block(mat, engines=["e1", "e2"], axes=["pitch", "yaw", "roll"])
    assert mix.inputs == ("cmd.pitch", "cmd.yaw", "cmd.roll")
    assert mix.outputs == ("cmd.e1.pitch", "cmd.e1.yaw", "cmd.e2.pitch", "cmd.e2.yaw")
    assert np.array_equal(mix.D, mat)
    with pytest.raises(ModelError, match="shape"):
        mixing_block(mat[:3], engines=["e1", "e2"], axes=["pitch", "yaw", "roll"])
    spec = ControllerSpec(
        axes={"pitch": AxisGains(), "yaw": AxisGains(), "roll": AxisGains()}, mixing=mat
    )
    assert mixing_from_spec(spec, engines=["e1", "e2"]).inputs == mix.inputs
    with pytest.raises(ModelError, match="mixing is None"):
        mixing_from_spec(pd_spec(1.0, 1.0), engines=["e1"])


def test_sensor_dynamics():
    g = Sensor("gyro_fwd", "rate_gyro", "fwd", np.zeros(3), bandwidth=120.0, damping=0.6)
    sys = sensor_dynamics(g, axis="yaw")
    assert sys.inputs == sys.outputs == ("gyro_fwd.yaw.rate",)
    w = np.logspace(0, 3, 20)
    s = 1j * w
    assert np.allclose(
        sys.frequency_response(w)[:, 0, 0], 120.0**2 / (s * s + 144.0 * s + 120.0**2)
    )
    ideal = sensor_dynamics(Sensor("acc", "accelerometer", "x", np.zeros(3)), axis="pitch")
    assert ideal.nstates == 0 and ideal.outputs == ("acc.pitch.accel",) and ideal.D[0, 0] == 1.0
