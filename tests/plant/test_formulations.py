"""Consistency of the engine formulations: a torque-driven nozzle reproduces the prescribed one."""

from __future__ import annotations

import numpy as np
import pytest

from rocketlin.linsys import LinearSystem
from rocketlin.plant import PlantOptions, build_plant

from .vehicles import make_vehicle, pitch_modes


@pytest.mark.parametrize("body", ["reduced", "integrated"])
def test_torque_driven_engine_reproduces_the_prescribed_model(body):
    """Whatever torque law moves the nozzle, the body responds to the resulting δ(t) as the
    prescribed-motion model says. Close a servo τ = K (δ_c − δ) − C δ̇ on the torque-driven
    plant; with H(s) = δ/δ_c of that loop, every output must equal
    G_δ H + G_δ̇ s H + G_δ̈ s² H of the prescribed plant. This is an identity (no stiff-servo
    limit), exercised for reduced- and integrated-body data."""
    from rocketlin.vehicle.model import FEMBody

    fem = FEMBody(body == "integrated", body == "integrated")
    v = make_vehicle(modes=pitch_modes(2, body=fem), fem_body=fem)
    ts = v.slices[0]
    torque = build_plant(v, ts, options=PlantOptions(engine="torque")).system
    presc = build_plant(v, ts, options=PlantOptions(engine="prescribed")).system
    k_s, c_s = 2.0e5, 4.0e3
    b_t = torque.B[:, [torque.input_index("tvc.pitch.torque")]]
    c_d = torque.C[[torque.output_index("tvc.pitch.delta")]]
    c_r = torque.C[[torque.output_index("tvc.pitch.delta_dot")]]
    d_t = torque.D[:, [torque.input_index("tvc.pitch.torque")]]  # accelerometers feel τ directly
    law = k_s * c_d + c_s * c_r
    closed = LinearSystem(
        torque.A - b_t @ law,
        k_s * b_t,
        torque.C - d_t @ law,
        k_s * d_t,
        torque.states,
        ("delta_cmd",),
        torque.outputs,
    )
    s = 1j * np.array([0.2, 1.5, 9.0, 31.0, 70.0])
    g_cl = closed.evaluate(s)[:, :, 0]
    h = g_cl[:, closed.output_index("tvc.pitch.delta")]
    g_p = presc.evaluate(s)
    idx = [presc.input_index(f"tvc.pitch.{k}") for k in ("delta", "delta_dot", "delta_ddot")]
    for out in ("gyro_aft.pitch.rate", "imu.pitch.attitude", "acc.pitch.accel", "pitch.alpha"):
        o = presc.output_index(out)
        expected = (g_p[:, o, idx[0]] + s * g_p[:, o, idx[1]] + s**2 * g_p[:, o, idx[2]]) * h
        np.testing.assert_allclose(g_cl[:, closed.output_index(out)], expected, rtol=1e-8)
