"""Coupled three-axis loops: planar results on a symmetric vehicle, coupling on an asymmetric one
(products of inertia, one engine's gimbal axes rotated), checked by brute force on the exact
MIMO loop."""

from __future__ import annotations

import numpy as np
import pytest

from rocketlin.analysis import slice_margins, three_axis_margins
from rocketlin.analysis.multiloop import sensor_points
from rocketlin.errors import ModelError
from rocketlin.loops import LoopOptions, tvc_loop

from .threeaxis_vehicles import asymmetric_vehicle, symmetric_vehicle


@pytest.fixture(scope="module")
def symmetric():
    v = symmetric_vehicle()
    return v, three_axis_margins(v, v.slices[0])


@pytest.fixture(scope="module")
def asymmetric():
    v = asymmetric_vehicle()
    return v, three_axis_margins(v, v.slices[0])


def _rigid(report):
    c = report.classified
    return np.array([c.rigid_phase_margin_deg, c.rigid_gain_margin_db, c.aero_gain_margin_db])


def _channel_loop(open_loop, k: int, omega: np.ndarray) -> np.ndarray:
    """Loop k with the others closed from the exact MIMO L (every delay exact):
    1 + l_k = det(I + L)/det(I + L_oo) (Schur complement)."""
    lw = open_loop.response(omega)
    others = [i for i in range(lw.shape[1]) if i != k]
    eye = np.eye(lw.shape[1])
    full = np.linalg.det(eye + lw)
    sub = np.linalg.det(np.eye(len(others)) + lw[:, others][:, :, others])
    return full / sub - 1.0


def _brute_phase_margin(open_loop, k: int, lo: float, hi: float) -> float:
    """PM at the first |l_k| = 1 crossing in [lo, hi] rad/s: dense grid, then bisection."""
    w = np.linspace(lo, hi, 4001)
    mag = np.abs(_channel_loop(open_loop, k, w)) - 1.0
    i = int(np.flatnonzero(np.sign(mag[:-1]) != np.sign(mag[1:]))[0])
    a, b = w[i], w[i + 1]
    for _ in range(60):
        c = 0.5 * (a + b)
        if np.sign(abs(_channel_loop(open_loop, k, np.array([c]))[0]) - 1.0) == np.sign(mag[i]):
            a = c
        else:
            b = c
    lv = _channel_loop(open_loop, k, np.array([0.5 * (a + b)]))[0]
    return float((np.degrees(np.angle(lv)) + 180.0 + 180.0) % 360.0 - 180.0)


def test_symmetric_vehicle_reproduces_the_planar_margins(symmetric):
    """Axisymmetric vehicle: the coupled pitch and yaw loops (other two closed) give the planar
    loops' classified margins and disk margins, and the simultaneous margin at the actuator
    inputs is the smallest of the decoupled channels' (μ of a block-diagonal M is the largest
    block's)."""
    v, r = symmetric
    assert r.error is None and all(x.error is None for x in r.loops)
    for res in r.loops[:2]:
        planar = slice_margins(v, v.slices[0], axis=res.axis)
        assert planar.report.stable and res.report.stable
        np.testing.assert_allclose(_rigid(res.report), _rigid(planar.report), rtol=1e-8)
        assert res.report.disk.alpha == pytest.approx(planar.report.disk.alpha, rel=1e-7)
        assert [m.margin for m in res.report.classified.modes] == pytest.approx(
            [m.margin for m in planar.report.classified.modes], rel=1e-7, nan_ok=True
        )  # nan: a mode the classification judges not applicable, in both
    d = r.input_disk
    assert d.at == ("cmd.pitch", "cmd.yaw", "cmd.roll") and d.side == "input" and d.stable
    assert d.alpha == pytest.approx(min(d.channel_alpha), rel=1e-6)
    assert d.channel_alpha[0] == pytest.approx(r.loops[0].report.disk.alpha, rel=1e-6)
    assert d.channel_alpha[2] == pytest.approx(r.loops[2].report.disk.alpha, rel=1e-6)


def test_asymmetric_vehicle_couples_and_brute_force_agrees(asymmetric):
    """Products of inertia and a 20° rotated gimbal: the coupled pitch and yaw margins differ
    from the planar ones; the coupled rigid PM equals a brute-force crossover search on the
    exact 3 × 3 loop (closed channels exact there, 6th-order Padé in the analysed loop); the
    simultaneous disk margin is below every loop-at-a-time one."""
    v, r = asymmetric
    assert r.error is None and all(x.error is None for x in r.loops)
    loop = tvc_loop(v, v.slices[0], axis="all")
    for k, res in enumerate(r.loops[:2]):
        planar = slice_margins(v, v.slices[0], axis=res.axis)
        coupled_pm = res.report.classified.rigid_phase_margin_deg
        assert abs(coupled_pm - planar.report.classified.rigid_phase_margin_deg) > 0.3
        assert _brute_phase_margin(loop.open_loop, k, 0.5, 6.0) == pytest.approx(
            coupled_pm, abs=1e-3
        )
    d = r.input_disk
    assert d.stable
    assert d.alpha < min(d.channel_alpha) * (1 - 1e-4)
    for k in range(3):
        assert d.channel_alpha[k] == pytest.approx(r.loops[k].report.disk.alpha, rel=1e-5)
    # brute-force multi-loop disk margin at the worst frequency: max ρ(QM) over a phase grid
    lw = loop.open_loop.response(np.array([d.frequency]))[0]
    m = np.linalg.inv(np.eye(3) + lw) - 0.5 * np.eye(3)
    th = np.linspace(0, 2 * np.pi, 181, endpoint=False)
    q = np.exp(1j * np.stack(np.meshgrid(th, th), -1).reshape(-1, 2))
    qm = np.concatenate([np.ones((q.shape[0], 1)), q], axis=1)[:, :, None] * m[None]
    rho = np.abs(np.linalg.eigvals(qm)).max(axis=1).max()
    assert 1.0 / rho == pytest.approx(d.alpha, rel=1e-3)
    # and no frequency on a dense grid has a worse μ (upper bound at its σ̄ ≥ μ ≥ the grid's)
    from rocketlin.analysis import mu_bounds

    for om in np.linspace(0.5 * d.frequency, 1.5 * d.frequency, 41):
        lw = loop.open_loop.response(np.array([om]))[0]
        mm = np.linalg.inv(np.eye(3) + lw) - 0.5 * np.eye(3)
        assert mu_bounds(mm)[1] <= (1.0 / d.alpha) * (1 + 1e-6)


def test_sensor_output_loop(asymmetric):
    """Sensor-output break: every gyro and the IMU of each axis; the same closed loop (stable);
    the 9 × 9 loop's μ bounds bracket and the per-channel margins are reported."""
    v, r = asymmetric
    d = r.output_disk
    assert d.at == sensor_points(v, v.slices[0]) and len(d.at) == 9
    assert d.side == "output" and d.stable
    assert len(d.channel_alpha) == 9 and d.alpha <= min(d.channel_alpha) * (1 + 1e-9)
    assert 0.0 <= d.mu_gap < 0.05
    assert r.output_sigma.sigma_i_plus_l.shape[1] == 9


def test_three_axis_loop_options():
    v = symmetric_vehicle()
    s = v.slices[0]
    with pytest.raises(ModelError, match="at= needs"):
        tvc_loop(v, s, axis="pitch", at=["cmd.pitch"])
    with pytest.raises(ModelError, match="gains"):
        from rocketlin.vehicle import AxisGains

        tvc_loop(v, s, axis="all", options=LoopOptions(gains=AxisGains(kp=1.0)))
    coupled = tvc_loop(v, s, axis="pitch", options=LoopOptions(coupled=True))
    assert any(x.startswith("act.roll") for x in coupled.system.states)
    assert coupled.delay == pytest.approx(v.controller.delay)
