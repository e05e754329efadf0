"""Rigid-body poles, the drift pole and the tail-wags-dog zeros, against analytic results."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from rocketlin.plant import build_plant
from rocketlin.vehicle.model import Engine

from .vehicles import make_vehicle


def _massless_engine():
    return (Engine("e1", "gimbal", np.zeros(3), 0.0, 0.0, 0.0),)


def assert_same_poles(a, b, *, rtol):
    d = np.abs(np.asarray(a)[:, None] - np.asarray(b)[None, :])
    r, c = linear_sum_assignment(d)
    assert len(a) == len(b)
    scale = np.maximum(np.abs(np.asarray(a)[r]), 1e-3)
    assert np.max(d[r, c] / scale) < rtol, (np.sort_complex(a), np.sort_complex(b))


@pytest.mark.parametrize("x_cp", [25.0, 5.0])  # c.p. forward of the c.g. (unstable), aft (stable)
def test_rigid_poles_match_the_two_dof_characteristic_polynomial(x_cp):
    r"""Rigid pitch with prescribed δ = 0 and no slosh or modes.

    ``m z̈ = (F − D) θ + N (θ − ż/V)``, ``I θ̈ = N l_α (θ − ż/V)``. In Laplace form
    ``det [[m s² + N s/V, −(F − D + N)], [N l_α s / V, I s² − N l_α]] = 0``; expanding and
    dividing by m I:

        s · [s³ + (N/(mV)) s² − μ_α s + μ_α a_x / V] = 0,   μ_α = N l_α / I, a_x = (F − D)/m.

    The root s = 0 is the lateral position z (no force depends on it). For V → ∞ the cubic tends
    to s (s² − μ_α): poles ±√μ_α (μ_α > 0, aerodynamically unstable) or ±j√|μ_α| (μ_α < 0), and
    the drift pole tends to a_x / V (the small root: −μ_α s + μ_α a_x/V ≈ 0).
    """
    v = make_vehicle(engines=_massless_engine(), slosh=(), tanks=(), x_cp=x_cp)
    ts = v.slices[0]
    m, big_i, cg = ts.mass.mass, ts.mass.inertia[1, 1], ts.mass.cg[0]
    n_a, speed, a_x = ts.aero.n_alpha, ts.velocity, ts.axial_acceleration
    mu = n_a * (x_cp - cg) / big_i
    expected = np.concatenate([[0.0], np.roots([1.0, n_a / (m * speed), -mu, mu * a_x / speed])])
    plant = build_plant(v, ts)
    assert plant.coordinates == ("pitch.z", "pitch.theta")
    assert_same_poles(plant.poles(), expected, rtol=1e-9)

    fast = make_vehicle(engines=_massless_engine(), slosh=(), tanks=(), x_cp=x_cp, velocity=1e9)
    poles = build_plant(fast, fast.slices[0]).poles()
    root = np.sqrt(mu + 0j)
    assert_same_poles(poles, [0.0, root, -root, a_x / 1e9], rtol=1e-6)


def _combined(plant, output, s):
    """δ → output transfer with the inputs δ, δ̇ = sδ, δ̈ = s²δ combined."""
    g = plant.system.evaluate(s)
    o = plant.outputs.index(output)
    i = [plant.inputs.index(f"tvc.pitch.{k}") for k in ("delta", "delta_dot", "delta_ddot")]
    s = np.atleast_1d(s)
    return g[:, o, i[0]] + s * g[:, o, i[1]] + s**2 * g[:, o, i[2]]


@pytest.mark.parametrize("drag", [1.0e5, 2.0e6])  # a_x > 0, and a_x = 0 (drag equals thrust)
def test_tail_wags_dog_zeros(drag):
    r"""δ → θ without aerodynamics: the θ row does not involve z (Σ m x = 0 about the c.g.), so

        I θ̈ = (T l_c + a_x S_e) δ + (I_eg + S_e l_c) δ̈

    (the a_x S_e term is the moment of the engine's own inertial load m_e a_x acting at its c.g.,
    displaced l_e δ from the thrust line). Zeros at ±j ω_TWD with
    ω_TWD² = (T l_c + a_x S_e)/(I_eg + S_e l_c); with a_x = 0 (drag equal to thrust) this is
    the classical ω_TWD (docs/theory/plant.md) = √(T_c l_c / (I_eg + S_e l_c)).
    """
    v = make_vehicle(n_alpha=0.0, slosh=(), tanks=(), drag=drag)
    ts = v.slices[0]
    eng = v.engines[0]
    s_e, i_eg = eng.mass * eng.cg_offset, eng.inertia_gimbal
    l_c = ts.mass.cg[0] - eng.position[0]
    thrust, a_x, big_i = ts.total_thrust, ts.axial_acceleration, ts.mass.inertia[1, 1]
    w_twd = np.sqrt((thrust * l_c + a_x * s_e) / (i_eg + s_e * l_c))
    if drag == thrust:
        assert a_x == 0.0
        assert w_twd == pytest.approx(np.sqrt(thrust * l_c / (i_eg + s_e * l_c)), rel=1e-14)
    plant = build_plant(v, ts)
    s = 1j * np.array([0.3, 1.0, 7.0, 40.0]) * w_twd
    expected = ((i_eg + s_e * l_c) * s**2 + thrust * l_c + a_x * s_e) / (big_i * s**2)
    np.testing.assert_allclose(
        _combined(plant, "pitch.theta", s), expected, rtol=1e-10, atol=1e-12 * abs(expected).max()
    )
    at_zero = _combined(plant, "gyro_aft.pitch.rate", np.array([1j * w_twd, -1j * w_twd]))
    scale = abs(_combined(plant, "gyro_aft.pitch.rate", np.array([2j * w_twd]))[0])
    assert np.all(np.abs(at_zero) < 1e-10 * scale)
