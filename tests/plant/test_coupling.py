"""Bending and slosh poles: declared frequencies when uncoupled, physical shifts when coupled."""

from __future__ import annotations

import numpy as np
import pytest

from rocketlin.plant import PlantOptions, build_plant
from rocketlin.vehicle.model import Engine, FEMBody, SloshState

from .test_rigid import assert_same_poles
from .vehicles import STATIONS, make_vehicle, mode_set, planar_columns

XS = np.array(list(STATIONS.values()))


def _only_at_nose(plane="pitch"):
    w = np.where(XS == 40.0, 1e-3, 0.0)
    dw = np.where(XS == 40.0, 1e-4, 0.0)
    return planar_columns(w, dw, plane)


@pytest.mark.parametrize("plane", ["pitch", "yaw", "three_axis"])
def test_uncoupled_modes_and_slosh_sit_at_declared_frequencies(plane):
    """Mode shapes zero at every gimbal, tank and sensor station (non-zero only at an unused
    station) decouple the modes exactly: poles −ζω ± jω√(1 − ζ²). A slosh mass 10⁻⁹ of the
    vehicle mass couples only in proportion to its mass: its pole tends to the tank frequency."""
    modes = mode_set(
        [
            ("bend1", 14.0, 0.01, _only_at_nose("pitch")),
            ("bend2", 33.0, 0.02, _only_at_nose("pitch")),
            ("bend1y", 15.0, 0.01, _only_at_nose("yaw")),
        ]
    )
    m_s, w_s, z_s = 1e-4, 3.3, 0.02
    v0 = make_vehicle()
    a_x = v0.slices[0].axial_acceleration
    slosh = (SloshState("lox", m_s, np.array([20.0, 0, 0]), w_s, z_s, a_x / w_s**2),)
    v = make_vehicle(modes=modes, slosh=slosh)
    poles = build_plant(v, v.slices[0], options=PlantOptions(plane=plane)).poles()
    mine = {"pitch": [(14.0, 0.01), (33.0, 0.02)], "yaw": [(15.0, 0.01)]}
    planes = ["pitch", "yaw"] if plane == "three_axis" else [plane]
    for p in planes:
        for w, z in mine[p] + [(w_s, z_s)]:
            target = -z * w + 1j * w * np.sqrt(1 - z * z)
            err = np.min(np.abs(poles - target)) / w
            assert err < (1e-12 if w != w_s else 1e-6), (p, w, err)


def test_slosh_on_a_free_body_raises_the_frequency():
    r"""Free rigid body (m₀, I₀ about its own c.g.) with a spring-mass m_s at distance d, no
    thrust (a_x = 0), no aerodynamics. Body: m₀ z̈₀ = kζ, I₀ θ̈ = d kζ; slosh mass:
    m_s (z̈₀ + d θ̈ + ζ̈) = −kζ. Eliminating z̈₀ and θ̈:

        ζ̈ = −k ζ (1/m_s + 1/m₀ + d²/I₀)  ⇒  ω² = ω_s² (1 + m_s/m₀ + m_s d²/I₀) > ω_s².

    Both FEM declarations (slosh mass in the body or not; no modes) give it.
    """
    m0, x0, i0 = 9.7e4, 14.5, 1.4e7
    m_s, x_s, w_s = 3000.0, 20.0, 3.0
    m = m0 + m_s
    c = (m0 * x0 + m_s * x_s) / m
    big_i = i0 + m0 * (x0 - c) ** 2 + m_s * (x_s - c) ** 2
    expected = w_s * np.sqrt(1 + m_s / m0 + m_s * (x_s - x0) ** 2 / i0)
    slosh = (SloshState("lox", m_s, np.array([x_s, 0, 0]), w_s, 0.0, 1.0),)
    for body in (FEMBody(False, False), FEMBody(True, False)):
        v = make_vehicle(
            mass=m,
            cg=(c, 0, 0),
            inertia=np.diag([1e5, big_i, big_i]),
            slosh=slosh,
            engines=(Engine("e1", "gimbal", np.zeros(3), 0.0, 0.0, 0.0),),
            thrust={"e1": 0.0},
            drag=0.0,
            n_alpha=0.0,
            fem_body=body,
        )
        poles = build_plant(v, v.slices[0]).poles()
        top = np.max(np.abs(poles.imag))
        assert top == pytest.approx(expected, rel=1e-10)
        assert top > w_s


def test_added_engine_mass_lowers_the_bending_frequency():
    r"""A point mass m_e locked at the gimbal (prescribed δ = 0) of a free body with one mode.

    Coordinates (z₀, θ, η) about the body c.g.: M = diag(m₀, I₀, 1) + m_e v vᵀ with
    v = (1, x_g, φ_g), K = diag(0, 0, ω²). The Schur complement of the rigid block, by
    Sherman–Morrison with s = 1/m₀ + x_g²/I₀, is 1 + m_e φ_g² / (1 + m_e s), so

        ω_c² = ω² / (1 + m_e φ_g² / (1 + m_e s)) < ω²     (added mass lowers the frequency).
    """
    m0, x0, i0, m_e, om = 9.5e4, 15.5, 1.45e7, 5000.0, 20.0
    phi = 3e-3 * np.cos(np.pi * XS / 40.0)
    modes = mode_set(
        [
            (
                "bend1",
                om,
                0.0,
                planar_columns(phi, -3e-3 * np.pi / 40 * np.sin(np.pi * XS / 40.0), "pitch"),
            )
        ]
    )
    m = m0 + m_e
    c = m0 * x0 / m
    big_i = i0 + m0 * (x0 - c) ** 2 + m_e * c**2
    x_g = 0.0 - x0
    s = 1 / m0 + x_g**2 / i0
    expected = om / np.sqrt(1 + m_e * phi[0] ** 2 / (1 + m_e * s))
    v = make_vehicle(
        mass=m,
        cg=(c, 0, 0),
        inertia=np.diag([1e5, big_i, big_i]),
        modes=modes,
        slosh=(),
        tanks=(),
        engines=(Engine("e1", "gimbal", np.zeros(3), m_e, 0.0, 0.0),),
        thrust={"e1": 0.0},
        drag=0.0,
        n_alpha=0.0,
    )
    top = np.max(np.abs(build_plant(v, v.slices[0]).poles().imag))
    assert top == pytest.approx(expected, rel=1e-10)
    assert top < om


@pytest.mark.parametrize("plane", ["pitch", "three_axis"])
@pytest.mark.parametrize("engine", ["prescribed", "torque"])
def test_spring_and_pendulum_slosh_give_the_same_poles(plane, engine):
    r"""A pendulum of length L = a_x/ω_s² hinged L forward of the bob and a spring-mass at the bob
    with k = m_s ω_s² are the same small-motion system: with ζ = −L Γ the pendulum potential
    ½ m_s a_x L (θ + Γ)² − ½ m_s a_x x_h θ² equals the spring's ½ k ζ² − m_s a_x ζ θ
    − ½ m_s a_x x_s θ², and the bob velocity is the spring mass's. With a mode whose slope at the
    tank is zero the tank does not turn, and the identity holds with flexibility too."""
    w = 1e-3 * (1 - ((XS - 20.0) / 20.0) ** 2)
    dw = -2e-3 * (XS - 20.0) / 400.0
    modes = mode_set(
        [
            ("bend1", 14.0, 0.01, planar_columns(w, dw, "pitch")),
            ("bend1y", 14.5, 0.01, planar_columns(w, dw, "yaw")),
        ]
    )
    v = make_vehicle(modes=modes)
    spring = build_plant(
        v, v.slices[0], options=PlantOptions(plane=plane, engine=engine, slosh="spring")
    )
    pend = build_plant(
        v, v.slices[0], options=PlantOptions(plane=plane, engine=engine, slosh="pendulum")
    )
    assert any(c.endswith(".angle") for c in pend.coordinates)
    assert_same_poles(spring.poles(), pend.poles(), rtol=1e-9)
