"""Open loop and closed loop of a small hand-built model against independent formulas."""

from math import factorial

import numpy as np
import pytest

from rocketlin import LinearSystem
from rocketlin.blocks import (
    ExactDelay,
    ZeroOrderHold,
    control_law,
    second_order_actuator,
    sensor_dynamics,
)
from rocketlin.loops import break_loop, closed_loop, loop_at_a_time
from rocketlin.vehicle.model import AxisGains, ControllerSpec, FilterSpec, Sensor

from .small_model import P, plant, plant_polys, plant_tf

W_A, Z_A = 60.0, 0.6  # actuator
W_G, Z_G = 150.0, 0.7  # gyro
W_LP, Z_LP = 40.0, 0.7  # rate-path low-pass
W_N, ZN_N, ZD_N = P["omega"], 0.02, 0.5  # command-path notch on the bending mode
KP, KD, KI = 1.2, 0.5, 0.1
TAU = 0.02

SPEC = ControllerSpec(
    axes={"pitch": AxisGains(kp=KP, kd=KD, ki=KI), "yaw": AxisGains(kp=KP, kd=KD, ki=KI)},
    rate_blend={"gyro": 1.0},
    attitude_sensor="imu",
    filters=(
        FilterSpec("lowpass2", {"omega": W_LP, "zeta": Z_LP}, path="rate", name="lp"),
        FilterSpec(
            "notch", {"omega": W_N, "zeta_num": ZN_N, "zeta_den": ZD_N}, path="command", name="n1"
        ),
    ),
)
GYRO = Sensor("gyro", "rate_gyro", "aft", np.zeros(3), bandwidth=W_G, damping=Z_G)


def blocks(axis="pitch", delay=True):
    items = [
        plant(axis),
        second_order_actuator(W_A, Z_A, channel=axis),
        sensor_dynamics(GYRO, axis=axis),
        control_law(SPEC, axis),
    ]
    if delay:
        items.append(ExactDelay(tau=TAU, input=f"cmd.{axis}", output=f"cmd.{axis}"))
    return items


def second_order(s, w, z, num=None):
    return (w * w if num is None else num) / (s * s + 2 * z * w * s + w * w)


def hand_loop(s, tau=TAU):
    """L(s) = F_n·(kp·att + ki·att/s + kd·F_lp·H_g·rate)·Act·e^(−sτ), written out by hand."""
    rate, att = plant_tf(s)
    act = second_order(s, W_A, Z_A)
    hg = second_order(s, W_G, Z_G)
    flp = second_order(s, W_LP, Z_LP)
    fn = (s * s + 2 * ZN_N * W_N * s + W_N**2) / (s * s + 2 * ZD_N * W_N * s + W_N**2)
    return fn * (KP * att + KI * att / s + KD * flp * hg * rate) * act * np.exp(-s * tau)


OMEGA = np.unique(
    np.concatenate([np.logspace(-2, 3, 300), P["omega"] * np.linspace(0.97, 1.03, 61)])
)


def rel_err(a, b):
    return np.max(np.abs(a - b) / np.abs(b))


def test_open_loop_equals_hand_product_with_exact_delay():
    ol = break_loop(blocks(), "cmd.pitch", zero_inputs=["wind.pitch.alpha"])
    assert ol.at == ("cmd.pitch",)
    assert ol.placements == ("input:cmd.pitch",)
    assert ol.delay == TAU
    hand = hand_loop(1j * OMEGA)
    assert rel_err(ol.response(OMEGA)[:, 0, 0], hand) < 1e-9
    # rational part times the exact input delay
    rational = ol.system.frequency_response(OMEGA)[:, 0, 0] * np.exp(-1j * OMEGA * ol.delay)
    assert rel_err(rational, hand) < 1e-9


def test_default_break_point_is_the_actuator_command():
    ol = break_loop(blocks(), zero_inputs=["wind.pitch.alpha"])
    assert ol.at == ("cmd.pitch",)


def _indep_pade(tau, n):
    c = [
        factorial(2 * n - k) * factorial(n) / (factorial(2 * n) * factorial(k) * factorial(n - k))
        for k in range(n + 1)
    ]
    num = np.array([c[k] * (-tau) ** k for k in range(n + 1)])[::-1]
    den = np.array([c[k] * tau**k for k in range(n + 1)])[::-1]
    return num, den


def test_with_pade_matches_hand_product_with_pade_polynomials():
    n = 5
    ol = break_loop(blocks(), "cmd.pitch", zero_inputs=["wind.pitch.alpha"])
    num, den = _indep_pade(TAU, n)
    s = 1j * OMEGA
    hand = hand_loop(s, tau=0.0) * np.polyval(num, s) / np.polyval(den, s)
    assert rel_err(ol.with_pade(n).frequency_response(OMEGA)[:, 0, 0], hand) < 1e-9


def _char_poly(pade=None):
    """Closed-loop characteristic polynomial D_L + N_L from hand-built polynomials."""
    rate_n, att_n, den = plant_polys()
    n_a, d_a = [W_A**2], [1, 2 * Z_A * W_A, W_A**2]
    n_g, d_g = [W_G**2], [1, 2 * Z_G * W_G, W_G**2]
    n_lp, d_lp = [W_LP**2], [1, 2 * Z_LP * W_LP, W_LP**2]
    n_n, d_n = [1, 2 * ZN_N * W_N, W_N**2], [1, 2 * ZD_N * W_N, W_N**2]
    pm = np.polymul
    d_l = pm(pm(pm(pm(pm(den, d_a), d_n), d_lp), d_g), [1.0, 0.0])
    inner = np.polyadd(
        pm(pm(pm([KP, KI], att_n), d_lp), d_g), KD * pm(pm(pm(n_lp, n_g), rate_n), [1.0, 0.0])
    )
    n_l = pm(pm(n_n, n_a), inner)
    if pade is not None:
        d_l, n_l = pm(d_l, pade[1]), pm(n_l, pade[0])
    return np.polyadd(d_l, n_l)


def _match(a, b):
    """Max relative distance from each of b to its nearest in a (both of equal size)."""
    assert a.size == b.size
    return max(np.min(np.abs(a - x)) / max(abs(x), 1.0) for x in b)


def test_closed_loop_eigenvalues_equal_feedback_formula():
    cl = closed_loop(blocks(delay=False), outputs=[], zero_inputs=["wind.pitch.alpha"])
    roots = np.roots(_char_poly())
    assert _match(cl.poles(), roots) < 1e-7
    assert np.all(roots.real < 0)  # the design is stable: a meaningful comparison


def test_closed_loop_eigenvalues_with_pade_delay():
    n = 3
    cl = closed_loop(blocks(), outputs=[], zero_inputs=["wind.pitch.alpha"], pade_order=n)
    roots = np.roots(_char_poly(pade=_indep_pade(TAU, n)))
    assert _match(cl.poles(), roots) < 1e-7


def test_one_plus_l_vanishes_at_closed_loop_eigenvalues():
    items = blocks(delay=False)
    ol = break_loop(items, zero_inputs=["wind.pitch.alpha"])
    cl = closed_loop(items, outputs=[], zero_inputs=["wind.pitch.alpha"])
    lam = cl.poles()
    assert np.max(np.abs(1.0 + ol.system.evaluate(lam)[:, 0, 0])) < 1e-6


# ----------------------------------------------------------------------- two axes, coupled
def coupled_plant(eps=0.3):
    """Pitch and yaw copies of the small model with a cross-coupling of the rigid rotations."""
    p, y = plant("pitch"), plant("yaw")
    A = np.zeros((10, 10))
    A[:5, :5], A[5:, 5:] = p.A, y.A
    A[2, 6] = eps  # pitch θ̈ ← yaw attitude
    A[7, 1] = -0.5 * eps  # yaw θ̈ ← pitch attitude
    B = np.zeros((10, 8))
    B[:5, :4], B[5:, 4:] = p.B, y.B
    C = np.zeros((8, 10))
    C[:4, :5], C[4:, 5:] = p.C, y.C
    D = np.zeros((8, 8))
    D[:4, :4], D[4:, 4:] = p.D, y.D
    return LinearSystem(A, B, C, D, p.states + y.states, p.inputs + y.inputs, p.outputs + y.outputs)


def two_axis_items(taus=(TAU, TAU)):
    items = [coupled_plant()]
    for axis, tau in zip(("pitch", "yaw"), taus, strict=True):
        items += blocks(axis, delay=False)[1:]
        items.append(ExactDelay(tau=tau, input=f"cmd.{axis}", output=f"cmd.{axis}"))
    return items


ZERO = ["wind.pitch.alpha", "wind.yaw.alpha"]


def hand_mimo(omega, taus):
    """L(jω) = diag(e^(−jωτ))·K(jω)·G(jω)·Act(jω), G from dense solves of the hand plant.

    The delays sit between the control law and the break points (the read-out side), so they
    multiply the rows of L.
    """
    g = coupled_plant().frequency_response(omega)
    out = np.empty((omega.size, 2, 2), complex)
    for k, w in enumerate(omega):
        s = 1j * w
        act = second_order(s, W_A, Z_A)
        hg = second_order(s, W_G, Z_G)
        flp = second_order(s, W_LP, Z_LP)
        fn = (s * s + 2 * ZN_N * W_N * s + W_N**2) / (s * s + 2 * ZD_N * W_N * s + W_N**2)
        # δ → (rate, att) per axis: δ̇ = sδ, δ̈ = s²δ
        gd = np.empty((4, 2), complex)
        for j, base in enumerate((0, 4)):
            col = g[k][:, base] + s * g[k][:, base + 1] + s * s * g[k][:, base + 2]
            gd[:, j] = col[[0, 1, 4, 5]]  # gyro.pitch, imu.pitch, gyro.yaw, imu.yaw
        kmat = np.zeros((2, 4), complex)
        for i in range(2):
            kmat[i, 2 * i] = KD * flp * hg
            kmat[i, 2 * i + 1] = KP + KI / s
        out[k] = np.diag(np.exp(-s * np.asarray(taus))) @ (fn * kmat @ gd * act)
    return out


def test_all_loops_open_equals_hand_mimo_product():
    taus = (TAU, 2 * TAU)
    ol = break_loop(two_axis_items(taus), ["cmd.pitch", "cmd.yaw"], zero_inputs=ZERO)
    assert ol.placements == ("output:cmd.pitch", "output:cmd.yaw")
    assert ol.delay is None  # different delays per row and coupled entries
    w = OMEGA[::7]
    hand = hand_mimo(w, taus)
    got = ol.response(w)
    assert np.max(np.abs(got - hand) / np.max(np.abs(hand), axis=(1, 2))[:, None, None]) < 1e-9


def test_equal_delays_give_a_common_input_delay():
    ol = break_loop(two_axis_items(), ["cmd.pitch", "cmd.yaw"], zero_inputs=ZERO)
    assert ol.delay == pytest.approx(TAU, abs=0)


def test_loop_at_a_time_equals_mimo_reduction():
    """Pitch broken, yaw closed: L1 = L11 − L12 (1 + L22)⁻¹ L21 from the all-open L."""
    items = two_axis_items((TAU, 2 * TAU))
    mimo = break_loop(items, ["cmd.pitch", "cmd.yaw"], zero_inputs=ZERO)
    loops = loop_at_a_time(items, zero_inputs=ZERO)
    assert list(loops) == ["cmd.pitch", "cmd.yaw"]
    w = OMEGA[::5]
    lm = mimo.response(w)
    expect = lm[:, 0, 0] - lm[:, 0, 1] * lm[:, 1, 0] / (1.0 + lm[:, 1, 1])
    pitch = loops["cmd.pitch"]
    # the yaw delay sits inside the closed yaw loop, coupled to pitch: exact only by the LFT
    assert pitch.placements == ("input:cmd.pitch", "coupled")  # SISO: reported as input side
    assert pitch.delay is None
    assert rel_err(pitch.response(w)[:, 0, 0], expect) < 1e-9


def test_decoupled_axis_delay_is_unused():
    items = [
        plant("pitch"),
        *blocks("pitch", delay=False)[1:],
        ExactDelay(tau=TAU, input="cmd.pitch", output="cmd.pitch"),
    ]
    items += [
        plant("yaw"),
        *blocks("yaw", delay=False)[1:],
        ExactDelay(tau=0.5, input="cmd.yaw", output="cmd.yaw"),
    ]
    ol = break_loop(items, "cmd.pitch", zero_inputs=ZERO)
    assert ol.placements == ("input:cmd.pitch", "unused")
    assert ol.delay == TAU
    assert rel_err(ol.response(OMEGA)[:, 0, 0], hand_loop(1j * OMEGA)) < 1e-9


def test_zero_order_hold_is_applied_exactly():
    t = 0.01
    items = blocks(delay=False) + [ZeroOrderHold(period=t, input="cmd.pitch", output="cmd.pitch")]
    ol = break_loop(items, zero_inputs=["wind.pitch.alpha"])
    assert ol.placements == ("input:cmd.pitch",)
    assert ol.delay is None  # the sinc factor is not a pure delay
    w = OMEGA[OMEGA < np.pi / t]
    s = 1j * w
    hand = hand_loop(s, tau=0.0) * (1.0 - np.exp(-s * t)) / (s * t)
    assert rel_err(ol.response(w)[:, 0, 0], hand) < 1e-9


def test_break_before_an_inserted_delay():
    """The raw wire cmd.pitch[0] (controller side of the delay) is a valid break point too."""
    ol = break_loop(blocks(), "cmd.pitch[0]", zero_inputs=["wind.pitch.alpha"])
    assert rel_err(ol.response(OMEGA)[:, 0, 0], hand_loop(1j * OMEGA)) < 1e-9
