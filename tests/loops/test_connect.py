"""connect(): wiring rules, errors naming the signal, and python-control interop."""

import control
import numpy as np
import pytest

from rocketlin import AssemblyError, LinearSystem
from rocketlin.blocks import (
    ExactDelay,
    control_law,
    lowpass2,
    mixing_block,
    second_order_actuator,
)
from rocketlin.loops import break_loop, closed_loop, connect
from rocketlin.vehicle.model import AxisGains, ControllerSpec

from .small_model import plant


def gain(k, u, y, name=""):
    return LinearSystem(
        np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[k]], (), (u,), (y,), name=name
    )


def integrator(u, y, name):
    return LinearSystem([[0.0]], [[1.0]], [[1.0]], [[0.0]], (f"{name}.x",), (u,), (y,), name=name)


SPEC = ControllerSpec(
    axes={"pitch": AxisGains(kp=1.2, kd=0.5)}, rate_blend={"gyro": 1.0}, attitude_sensor="imu"
)


def loop_items():
    return [plant(), second_order_actuator(60.0, 0.6), control_law(SPEC, "pitch")]


# ------------------------------------------------------------------------ wiring rules
def test_series_by_name_equals_product():
    a = lowpass2(10.0, 0.5, input="u", output="m")
    b = lowpass2(30.0, 0.7, input="m", output="y")
    sys = connect(a, b, inputs=["u"], outputs=["y"])
    w = np.logspace(-1, 3, 50)
    expect = a.frequency_response(w)[:, 0, 0] * b.frequency_response(w)[:, 0, 0]
    assert np.allclose(sys.frequency_response(w)[:, 0, 0], expect, rtol=1e-12, atol=0)


def test_explicit_sum_with_gains():
    """u = 2·a − 0.5·r with r external: y = k·u."""
    src = gain(1.0, "x", "a", "src")
    sink = gain(3.0, "u", "y", "sink")
    sys = connect(
        src, sink, connections={"u": {"a": 2.0, "r": -0.5}}, inputs=["x", "r"], outputs=["y"]
    )
    assert sys.inputs == ("x", "r")
    assert np.allclose(sys.D, [[6.0, -1.5]])


def test_nonsingular_algebraic_loop_is_solved():
    """y = u + 0.5·y  ⇒  y = 2u (feedthrough loop with a regular I − D·M)."""
    fwd = gain(1.0, "e", "y", "fwd")
    sys = connect(fwd, connections={"e": {"u": 1.0, "y": 0.5}}, inputs=["u"], outputs=["y"])
    assert np.allclose(sys.D, [[2.0]])


def test_singular_algebraic_loop_names_signals():
    a = gain(1.0, "p", "q", "a")
    b = gain(1.0, "q", "p", "b")
    with pytest.raises(AssemblyError, match=r"algebraic loop.*'q'.*'p'|algebraic loop.*'p'.*'q'"):
        connect(a, b, outputs=["p"])


def test_insertion_on_a_wire():
    """A block with equal input and output names is placed between producer and consumers."""
    src = integrator("u", "s", "src")
    filt = lowpass2(20.0, 0.6, input="s", output="s", name="f")
    sink = gain(2.0, "s", "y", "sink")
    sys = connect(src, filt, sink, inputs=["u"], outputs=["y", "s", "s[0]"])
    w = np.logspace(-1, 2, 20)
    g = sys.frequency_response(w)
    lp = filt.frequency_response(w)[:, 0, 0]
    assert np.allclose(g[:, 2, 0], 1 / (1j * w), rtol=1e-12)
    assert np.allclose(g[:, 1, 0], lp / (1j * w), rtol=1e-12)
    assert np.allclose(g[:, 0, 0], 2 * lp / (1j * w), rtol=1e-12)


def test_state_names_made_unique():
    a = lowpass2(10.0, 0.5, input="u", output="m")
    b = lowpass2(30.0, 0.7, input="m", output="y")  # same state names as a
    sys = connect(a, b, inputs=["u"], outputs=["y"])
    assert len(set(sys.states)) == 4


# ------------------------------------------------------------------------ errors
def test_unconnected_input_is_named():
    with pytest.raises(AssemblyError, match="wind.pitch.alpha"):
        connect(*loop_items(), outputs=["pitch.theta"])


def test_unknown_break_point_is_named():
    with pytest.raises(AssemblyError, match="cmd.roll"):
        break_loop(loop_items(), "cmd.roll", zero_inputs=["wind.pitch.alpha"])


def test_break_at_unconsumed_output_is_refused():
    with pytest.raises(AssemblyError, match="pitch.theta.*no\\s+block consumes"):
        break_loop(loop_items(), "pitch.theta", zero_inputs=["wind.pitch.alpha"])


def test_break_at_undriven_input_is_refused():
    with pytest.raises(AssemblyError, match="wind.pitch.alpha"):
        break_loop(loop_items(), "wind.pitch.alpha")


def test_duplicate_output_is_named():
    with pytest.raises(AssemblyError, match="'y'"):
        connect(gain(1.0, "a", "y", "g1"), gain(1.0, "b", "y", "g2"), inputs=["a", "b"])


def test_external_input_that_is_driven_is_refused():
    with pytest.raises(AssemblyError, match="cmd.pitch"):
        connect(*loop_items(), inputs=["cmd.pitch"], zero_inputs=["wind.pitch.alpha"])


def test_unknown_output_and_unknown_connection_source():
    with pytest.raises(AssemblyError, match="nope"):
        connect(gain(1.0, "a", "y"), inputs=["a"], outputs=["nope"])
    with pytest.raises(AssemblyError, match="ghost"):
        connect(gain(1.0, "a", "y"), connections={"a": "ghost"})


def test_frequency_element_needs_pade_order_in_state_space():
    d = ExactDelay(tau=0.01, input="a", output="b")
    with pytest.raises(AssemblyError, match="pade_order"):
        connect(d, gain(1.0, "b", "y"), inputs=["a"])
    sys = connect(d, gain(1.0, "b", "y"), inputs=["a"], outputs=["y"], pade_order=2)
    assert sys.nstates == 2


def test_mixed_sample_times_are_refused():
    a = gain(1.0, "u", "m")
    b = LinearSystem([[0.5]], [[1.0]], [[1.0]], [[0.0]], ("x",), ("m",), ("y",), dt=0.01)
    with pytest.raises(AssemblyError, match="sample times"):
        connect(a, b, inputs=["u"])


# ------------------------------------------------------------------------ python-control
def test_connect_matches_control_interconnect():
    items = loop_items()
    ours = connect(*items, inputs=["wind.pitch.alpha"], outputs=["pitch.theta", "pitch.alpha"])
    theirs = control.interconnect(
        [s.to_control() for s in items],  # LinearSystem escapes "." as ":"
        inplist=["wind:pitch:alpha"],
        outlist=["pitch:theta", "pitch:alpha"],
    )
    w = np.logspace(-2, 3, 60)
    g_ours = ours.frequency_response(w)
    g_theirs = np.moveaxis(theirs.frequency_response(w).complex, -1, 0)
    # dense reference from python-control's assembled matrices: C (jωI − A)⁻¹ B + D by LU
    a, b, c, d = (np.asarray(m) for m in (theirs.A, theirs.B, theirs.C, theirs.D))
    dense = np.array([c @ np.linalg.solve(1j * x * np.eye(a.shape[0]) - a, b) + d for x in w])
    assert np.allclose(g_ours, dense, rtol=1e-12, atol=1e-15)
    # python-control's own evaluation (with slycot installed: TB05AD after balancing) is good
    # to ~2e-10 relative here, so it is compared more loosely
    assert np.allclose(g_theirs, dense, rtol=1e-8, atol=1e-14)
    assert np.allclose(np.sort_complex(ours.poles()), np.sort_complex(np.linalg.eigvals(theirs.A)))


def test_assembled_loop_round_trips_through_control():
    cl = closed_loop(loop_items(), inputs=["wind.pitch.alpha"], outputs=["pitch.theta"])
    back = LinearSystem.from_control(cl.to_control())
    for attr in ("A", "B", "C", "D"):
        assert np.array_equal(getattr(back, attr), getattr(cl, attr))
    assert back.states == cl.states
    assert back.inputs == ("wind.pitch.alpha",) and back.outputs == ("pitch.theta",)


def test_default_break_points_with_engine_mixing():
    """Two engines share the pitch command through the mixing; L is broken at cmd.pitch."""
    mu_a, mu_c, kp, kd = 3.0, 5.0, 1.2, 0.4
    rigid = LinearSystem(
        [[0.0, 1.0], [mu_a, 0.0]],
        [[0.0, 0.0], [mu_c / 2, mu_c / 2]],
        [[0.0, 1.0], [1.0, 0.0]],
        np.zeros((2, 2)),
        ("theta", "theta_dot"),
        ("tvc.e1.pitch.delta", "tvc.e2.pitch.delta"),
        ("gyro.pitch.rate", "imu.pitch.attitude"),
    )
    mix = mixing_block([[1.0], [0.0], [1.0], [0.0]], engines=["e1", "e2"], axes=["pitch"])
    acts = [gain(1.0, f"cmd.{e}.pitch", f"tvc.{e}.pitch.delta", f"act.{e}") for e in ("e1", "e2")]
    spec = ControllerSpec(
        axes={"pitch": AxisGains(kp=kp, kd=kd)}, rate_blend={"gyro": 1.0}, attitude_sensor="imu"
    )
    items = [rigid, mix, *acts, control_law(spec, "pitch")]
    ol = break_loop(items)
    assert ol.at == ("cmd.pitch",)
    w = np.logspace(-1, 2, 30)
    s = 1j * w
    assert np.allclose(ol.response(w)[:, 0, 0], (kp + kd * s) * mu_c / (s * s - mu_a), rtol=1e-12)
    engines = break_loop(items, ["cmd.e1.pitch", "cmd.e2.pitch"])
    assert engines.size == 2
    half = (kp + kd * s) * mu_c / 2 / (s * s - mu_a)  # every engine sees every engine's half
    assert np.allclose(engines.response(w), half[:, None, None] * np.ones((1, 2, 2)), rtol=1e-12)
