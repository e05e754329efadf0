"""Actuator models against their transfer functions; hydraulic block against a hand solve."""

import numpy as np
import pytest

from rocketlin import LinearSystem, ModelError
from rocketlin.blocks import (
    HydraulicParameters,
    actuator,
    first_order_actuator,
    hydraulic_actuator,
    second_order_actuator,
    third_order_actuator,
)
from rocketlin.loops import connect
from rocketlin.vehicle.model import ActuatorSpec

W = np.logspace(-1, 3, 60)
S = 1j * W


def resp(sys, out):
    return sys.frequency_response(W)[:, sys.output_index(out), 0]


def test_first_order_outputs_delta_and_rate_only():
    a = first_order_actuator(40.0, channel="yaw")
    assert a.inputs == ("cmd.yaw",)
    assert a.outputs == ("tvc.yaw.delta", "tvc.yaw.delta_dot")
    d = 40.0 / (S + 40.0)
    assert np.allclose(resp(a, "tvc.yaw.delta"), d, rtol=1e-12)
    assert np.allclose(resp(a, "tvc.yaw.delta_dot"), S * d, rtol=1e-12)


def test_second_order_derivatives_are_consistent():
    w, z = 60.0, 0.6
    a = second_order_actuator(w, z, channel="e1.pitch")
    d = w * w / (S * S + 2 * z * w * S + w * w)
    assert a.outputs == ("tvc.e1.pitch.delta", "tvc.e1.pitch.delta_dot", "tvc.e1.pitch.delta_ddot")
    assert np.allclose(resp(a, "tvc.e1.pitch.delta"), d, rtol=1e-12)
    assert np.allclose(resp(a, "tvc.e1.pitch.delta_dot"), S * d, rtol=1e-12)
    assert np.allclose(resp(a, "tvc.e1.pitch.delta_ddot"), S * S * d, rtol=1e-12)


def test_third_order_transfer_and_properness():
    w, z, p = 60.0, 0.6, 150.0
    a = third_order_actuator(w, z, p)
    d = p * w * w / ((S + p) * (S * S + 2 * z * w * S + w * w))
    assert np.allclose(resp(a, "tvc.pitch.delta"), d, rtol=1e-12)
    assert np.allclose(resp(a, "tvc.pitch.delta_ddot"), S * S * d, rtol=1e-12)
    assert np.all(a.D == 0)


def test_dispatch_from_spec():
    assert actuator(ActuatorSpec(model="first_order", bandwidth=30.0)).nstates == 1
    assert actuator(ActuatorSpec(model="second_order")).nstates == 2
    assert actuator(ActuatorSpec(model="third_order", pole=200.0)).nstates == 3
    with pytest.raises(ModelError, match="pole"):
        actuator(ActuatorSpec(model="third_order"))
    hyd = actuator(
        ActuatorSpec(
            model="hydraulic",
            bandwidth=25.0,
            hydraulic={"servo_bandwidth": 300.0, "oil_stiffness": 5e6},
        )
    )
    assert hyd.outputs == ("tvc.pitch.torque",)
    with pytest.raises(ModelError, match="unknown hydraulic"):
        actuator(ActuatorSpec(model="hydraulic", hydraulic={"servo_bandwidth": 1, "oil": 2}))


# ------------------------------------------------------------------------ hydraulic
I_EG = 1500.0  # kg·m²
PARAMS = dict(
    servo_bandwidth=250.0,
    loop_gain=30.0,
    oil_stiffness=4.0e7,
    rod_stiffness=6.0e7,
    backup_stiffness=8.0e7,
    load_feedback=2.0e-8,
    leakage=1.0e-9,
)


def nozzle(k_n=0.0):
    """Nozzle as a pure inertia (plus an optional spring) about the gimbal: I δ̈ = T − k δ."""
    return LinearSystem(
        [[0.0, 1.0], [-k_n / I_EG, 0.0]],
        [[0.0], [1.0 / I_EG]],
        np.eye(2),
        np.zeros((2, 1)),
        ("nozzle.delta", "nozzle.delta_dot"),
        ("tvc.pitch.torque",),
        ("tvc.pitch.delta", "tvc.pitch.delta_dot"),
        name="nozzle",
    )


def hand_cmd_to_delta(s, p, washout=None, feedback="ram"):
    """Solve the actuator + inertia equations at s (scalar algebra, written out)."""
    keff = 1 / (1 / p["oil_stiffness"] + 1 / p["rod_stiffness"] + 1 / p["backup_stiffness"])
    ks = 1 / (1 / p["rod_stiffness"] + 1 / p["backup_stiffness"])
    ct = 1 / ks if feedback == "ram" else 0.0
    pf = 1.0 if washout is None else s / (s + washout)
    valve = p["servo_bandwidth"] * p["loop_gain"] / (s + p["servo_bandwidth"])  # q per e
    # torque: s T = keff (q − s δ − c_L T),   inertia: T = I s² δ
    # valve: q = valve · (c − δ − ct T − k_T pf T)
    # ⇒ (s + keff c_L) I s² δ + keff s δ = keff valve (c − δ − (ct + k_T pf) I s² δ)
    lhs = (
        (s + keff * p["leakage"]) * I_EG * s * s
        + keff * s
        + keff * valve * (1 + (ct + p["load_feedback"] * pf) * I_EG * s * s)
    )
    return keff * valve / lhs


@pytest.mark.parametrize("washout, feedback", [(None, "ram"), (20.0, "ram"), (None, "nozzle")])
def test_hydraulic_loop_matches_hand_solution(washout, feedback):
    params = HydraulicParameters(
        **PARAMS, pressure_feedback_bandwidth=washout, position_feedback=feedback
    )
    act = hydraulic_actuator(params)
    assert act.inputs == ("cmd.pitch", "tvc.pitch.delta", "tvc.pitch.delta_dot")
    sys = connect(act, nozzle(), inputs=["cmd.pitch"], outputs=["tvc.pitch.delta"])
    got = sys.frequency_response(W)[:, 0, 0]
    assert np.allclose(got, hand_cmd_to_delta(S, PARAMS, washout, feedback), rtol=1e-10)


def test_effective_stiffness_and_load_resonance():
    p = HydraulicParameters(**PARAMS)
    keff = 1 / (1 / 4.0e7 + 1 / 6.0e7 + 1 / 8.0e7)
    assert p.effective_stiffness == pytest.approx(keff, rel=1e-14)
    assert p.load_resonance(I_EG) == pytest.approx(np.sqrt(keff / I_EG), rel=1e-14)
    # with the position loop and valve nearly inactive and no leakage, the coupled system
    # rings at √(K_eff/I_eg)
    quiet = HydraulicParameters(
        servo_bandwidth=1e-6,
        loop_gain=1e-6,
        oil_stiffness=4.0e7,
        rod_stiffness=6.0e7,
        backup_stiffness=8.0e7,
    )
    sys = connect(
        hydraulic_actuator(quiet), nozzle(), inputs=["cmd.pitch"], outputs=["tvc.pitch.delta"]
    )
    imag = np.sort(np.abs(sys.poles().imag))[-1]
    assert imag == pytest.approx(quiet.load_resonance(I_EG), rel=1e-9)


def test_stiff_hydraulic_tends_to_first_order_position_loop():
    stiff = HydraulicParameters(servo_bandwidth=1e6, loop_gain=30.0, oil_stiffness=1e13)
    sys = connect(
        hydraulic_actuator(stiff), nozzle(), inputs=["cmd.pitch"], outputs=["tvc.pitch.delta"]
    )
    w = np.logspace(-1, 1.5, 20)
    assert np.allclose(sys.frequency_response(w)[:, 0, 0], 30.0 / (1j * w + 30.0), rtol=1e-3)


def test_hydraulic_parameter_validation():
    with pytest.raises(ModelError, match="oil_stiffness"):
        HydraulicParameters(servo_bandwidth=100.0, loop_gain=10.0, oil_stiffness=-1.0)
    with pytest.raises(ModelError, match="needs parameters"):
        HydraulicParameters.from_mapping({"servo_bandwidth": 100.0})
