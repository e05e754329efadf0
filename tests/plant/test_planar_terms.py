"""The planar pitch matrices against the scalar equations derived by hand.

Reduced body (FEM without slosh mass and engine), one bending mode, one spring-mass tank, one
gimballed engine, prescribed engine motion. Coordinates about the whole-vehicle c.g.:
``q = (z, θ, η, ζ)`` and the prescribed ``δ``. Notation (planar, "up" positive): whole mass m
and inertia I about the c.g.; engine m_e, l_e (c.g. aft of the gimbal), I_eg about the gimbal,
I_ec = I_eg − m_e l_e², S_e = m_e l_e, gimbal at x_g = −l_c; tank at x_s; mode displacement φ and
slope σ at the gimbal (φ_g, σ_g) and the tank (φ_s, σ_s); thrust T, drag D, a_x = (T − D)/m;
N = N_α, l_α = x_cp − x_cg.

Kinetic energy (positions relative to the c.g.; the engine c.g. at x_e = x_g − l_e moves by
``z + x_e θ + (φ_g − l_e σ_g) η + l_e δ`` and turns by ``θ + σ_g η − δ``; the slosh mass moves
by ``z + x_s θ + φ_s η + ζ``; the reduced body has its own c.g. and the unit modal mass) gives,
using Σ m x = 0 about the c.g. and the parallel-axis theorem for I:

    M_zz = m, M_zθ = 0, M_zη = m_s φ_s + m_e ψ_g, M_zζ = m_s, M_zδ = S_e
    M_θθ = I, M_θη = m_s x_s φ_s + m_e x_e ψ_g + I_ec σ_g, M_θζ = m_s x_s,
    M_θδ = −(I_eg + S_e l_c)
    M_ηη = 1 + m_s φ_s² + m_e ψ_g² + I_ec σ_g², M_ηζ = m_s φ_s, M_ηδ = S_e φ_g − I_eg σ_g
    M_ζζ = m_s                                  (ψ_g = φ_g − l_e σ_g)

Forces (virtual work of the follower thrust along the nozzle axis at the gimbal, the axial
force along the body axis, the normal force N α at the c.p. with α = θ − ż/V) and the
pseudo-gravity potential a_x Σ m X₂ (X₂ the second-order axial position of each attached mass:
slosh ``−x_s θ²/2 − θ φ_s η − ζ (θ + σ_s η)``; engine c.g. ``−x_g θ²/2 − θ φ_g η +
l_e (θ + σ_g η − δ)²/2``) give ``K = −∂Q/∂q + ∂²V/∂q²``:

    K_zθ = −(T − D) − N,  K_zη = −T σ_g,  K_zδ = T,            C_zz = N/V
    K_θθ = −N l_α,  K_θη = T (φ_g + l_c σ_g) + g,  K_θζ = −a_x m_s,
    K_θδ = −T l_c − a_x S_e,                                   C_θz = N l_α / V
    K_ηθ = g,  K_ηη = ω² − T φ_g σ_g + a_x S_e σ_g²,  K_ηζ = −a_x m_s σ_s,
    K_ηδ = T φ_g − a_x S_e σ_g
    K_ζθ = −a_x m_s,  K_ζη = −a_x m_s σ_s,  K_ζζ = m_s ω_s²,      C_ζζ = 2 ζ_s m_s ω_s
    with g = −a_x (m_s φ_s + m_e ψ_g);  C_ηη = 2 ζ ω;  wind: B_z = N, B_θ = N l_α.
"""

from __future__ import annotations

import numpy as np
import pytest

from rocketlin.plant import PlantOptions, build_plant

from .vehicles import STATIONS, make_vehicle, mode_set, planar_columns


@pytest.fixture(scope="module")
def case():
    xs = np.array(list(STATIONS.values()))
    w = 1e-3 * (1.0 + 0.05 * xs - 0.004 * xs**2)
    dw = 1e-3 * (0.05 - 0.008 * xs)
    modes = mode_set([("bend1", 15.0, 0.01, planar_columns(w, dw, "pitch"))])
    v = make_vehicle(modes=modes)
    return v, dict(zip(STATIONS, w, strict=True)), dict(zip(STATIONS, dw, strict=True))


def test_generalised_matrices_match_hand_derivation(case):
    v, w, dw = case
    ts = v.slices[0]
    plant = build_plant(v, ts, options=PlantOptions())
    assert plant.coordinates == ("pitch.z", "pitch.theta", "bend1.pitch.q", "slosh.lox.pitch.x")

    m, big_i = ts.mass.mass, ts.mass.inertia[1, 1]
    cg = ts.mass.cg[0]
    eng = v.engines[0]
    m_e, l_e, i_eg = eng.mass, eng.cg_offset, eng.inertia_gimbal
    s_e, i_ec = m_e * l_e, i_eg - m_e * l_e**2
    x_g = eng.position[0] - cg
    l_c = -x_g
    x_e = x_g - l_e
    st = ts.slosh[0]
    m_s, x_s, w_s, z_s = st.mass, st.position[0] - cg, st.frequency, st.damping
    phi_g, sig_g, phi_s, sig_s = w["gimbal"], dw["gimbal"], w["tank"], dw["tank"]
    psi_g = phi_g - l_e * sig_g
    thrust, drag = ts.total_thrust, ts.drag
    a_x = (thrust - drag) / m
    n_a, l_a, speed = ts.aero.n_alpha, ts.aero.x_cp - cg, ts.velocity
    om, zeta = ts.modes.frequencies[0], ts.modes.damping[0]

    m_ref = np.array(
        [
            [m, 0.0, m_s * phi_s + m_e * psi_g, m_s],
            [0.0, big_i, m_s * x_s * phi_s + m_e * x_e * psi_g + i_ec * sig_g, m_s * x_s],
            [0.0, 0.0, 1 + m_s * phi_s**2 + m_e * psi_g**2 + i_ec * sig_g**2, m_s * phi_s],
            [0.0, 0.0, 0.0, m_s],
        ]
    )
    m_ref = np.triu(m_ref) + np.triu(m_ref, 1).T
    g = -a_x * (m_s * phi_s + m_e * psi_g)
    k_ref = np.array(
        [
            [0.0, -(thrust - drag) - n_a, -thrust * sig_g, 0.0],
            [0.0, -n_a * l_a, thrust * (phi_g + l_c * sig_g) + g, -a_x * m_s],
            [0.0, g, om**2 - thrust * phi_g * sig_g + a_x * s_e * sig_g**2, -a_x * m_s * sig_s],
            [0.0, -a_x * m_s, -a_x * m_s * sig_s, m_s * w_s**2],
        ]
    )
    c_ref = np.zeros((4, 4))
    c_ref[0, 0], c_ref[1, 0] = n_a / speed, n_a * l_a / speed
    c_ref[2, 2], c_ref[3, 3] = 2 * zeta * om, 2 * z_s * m_s * w_s

    np.testing.assert_allclose(plant.M, m_ref, rtol=1e-12, atol=1e-9 * np.abs(m_ref).max())
    np.testing.assert_allclose(plant.K, k_ref, rtol=1e-12, atol=1e-9 * np.abs(k_ref).max())
    np.testing.assert_allclose(plant.C, c_ref, rtol=1e-12, atol=1e-12)

    # prescribed δ: B_δ = −K_·δ, B_δ̇ = −C_·δ = 0, B_δ̈ = −M_·δ
    k_d = np.array([thrust, -thrust * l_c - a_x * s_e, thrust * phi_g - a_x * s_e * sig_g, 0.0])
    m_d = np.array([s_e, -(i_eg + s_e * l_c), s_e * phi_g - i_eg * sig_g, 0.0])
    b = {name: plant.B[:, i] for i, name in enumerate(plant.inputs)}
    np.testing.assert_allclose(b["tvc.pitch.delta"], -k_d, rtol=1e-12)
    np.testing.assert_allclose(b["tvc.pitch.delta_dot"], 0.0, atol=1e-12)
    np.testing.assert_allclose(b["tvc.pitch.delta_ddot"], -m_d, rtol=1e-12)
    np.testing.assert_allclose(b["wind.pitch.alpha"], [n_a, n_a * l_a, 0.0, 0.0], rtol=1e-12)


def test_sensor_rows_match_domain_formulas(case):
    """Gyro θ̇ + σ(x_r) η̇, IMU θ + σ(x_n) η, accelerometer z̈ + x_a θ̈ + φ η̈ − a_x (θ + σ η)."""
    v, w, dw = case
    ts = v.slices[0]
    plant = build_plant(v, ts)
    cg = ts.mass.cg[0]
    a_x = ts.axial_acceleration
    out = {name: i for i, name in enumerate(plant.outputs)}
    np.testing.assert_allclose(plant.Cv[out["gyro_aft.pitch.rate"]], [0, 1, dw["aft"], 0])
    np.testing.assert_allclose(plant.Cq[out["imu.pitch.attitude"]], [0, 1, dw["imu"], 0])
    x_a = v.sensor("acc").position[0] - cg
    np.testing.assert_allclose(plant.Ca[out["acc.pitch.accel"]], [1, x_a, w["imu"], 0])
    np.testing.assert_allclose(plant.Cq[out["acc.pitch.accel"]], [0, -a_x, -a_x * dw["imu"], 0])
    blend = 0.5 * (plant.Cv[out["gyro_aft.pitch.rate"]] + plant.Cv[out["gyro_fwd.pitch.rate"]])
    np.testing.assert_allclose(plant.Cv[out["rate.pitch"]], blend)
    np.testing.assert_allclose(plant.Cq[out["pitch.alpha"]], [0, 1, 0, 0])
    np.testing.assert_allclose(plant.Cv[out["pitch.alpha"]], [-1 / ts.velocity, 0, 0, 0])
    assert plant.D[out["pitch.alpha"], plant.inputs.index("wind.pitch.alpha")] == 1.0


def test_switches_and_optional_terms(case):
    """follower_thrust=False drops T σ_g from the thrust direction; aero_on_modes adds the
    generalised force φ(x_cp) N α (φ interpolated linearly in x between the tank at 20 m and the
    IMU at 28 m); deflection outputs read Σ φ q; include_slosh=False locks the slosh mass."""
    v, w, dw = case
    ts = v.slices[0]
    base = build_plant(v, ts)
    thrust, n_a = ts.total_thrust, ts.aero.n_alpha
    no_follow = build_plant(v, ts, options=PlantOptions(follower_thrust=False))
    dk = no_follow.K - base.K
    assert dk[0, 2] == pytest.approx(thrust * dw["gimbal"], rel=1e-12)  # K_zη: −T σ_g removed
    aero = build_plant(
        v, ts, options=PlantOptions(aero_on_modes=True, deflection_stations=("nose",))
    )
    frac = (ts.aero.x_cp - 20.0) / 8.0
    phi_cp = (1 - frac) * w["tank"] + frac * w["imu"]
    wind = aero.B[:, aero.inputs.index("wind.pitch.alpha")]
    assert wind[2] == pytest.approx(n_a * phi_cp, rel=1e-12)
    assert (aero.K - base.K)[2, 1] == pytest.approx(-n_a * phi_cp, rel=1e-12)
    row = aero.Cq[aero.outputs.index("nose.pitch.deflection")]
    np.testing.assert_allclose(row, [0, 0, w["nose"], 0])
    locked = build_plant(v, ts, options=PlantOptions(include_slosh=False))
    assert locked.coordinates == base.coordinates[:3]
    assert locked.M[1, 1] == pytest.approx(ts.mass.inertia[1, 1], rel=1e-12)


def test_fixed_and_idle_engines_are_structure():
    """A fixed engine thrusts along the turned axis (it adds to F in (F − D) θ) but has no
    deflection; an engine absent from the slice's thrust table (not firing) does nothing and
    needs no mode shapes at its station."""
    from rocketlin.vehicle.model import Engine

    engines = (
        Engine("steer", "gimbal", np.zeros(3), 0.0, 0.0, 0.0),
        Engine("fixed", "gimbal", np.zeros(3), 0.0, 0.0, 0.0, gimballed=False),
        Engine("upper", "nowhere", np.array([30.0, 0, 0]), 500.0, 0.5, 200.0),
    )
    v = make_vehicle(engines=engines, thrust={"steer": 1.5e6, "fixed": 0.5e6}, slosh=(), tanks=())
    ts = v.slices[0]
    plant = build_plant(v, ts, options=PlantOptions(plane="three_axis"))
    assert [i for i in plant.inputs if i.endswith(".delta")] == [
        "tvc.steer.pitch.delta",
        "tvc.steer.yaw.delta",
    ]
    assert plant.mixing_rows == ("steer.pitch", "steer.yaw")
    pitch = build_plant(v, ts)
    k_ztheta = -(2.0e6 - ts.drag) - ts.aero.n_alpha
    assert pitch.K[0, 1] == pytest.approx(k_ztheta, rel=1e-12)


@pytest.mark.parametrize("x_cp, end", [(44.0, "nose"), (-2.0, "gimbal")])
def test_aero_on_modes_beyond_the_mode_stations_uses_the_rigid_end_transfer(case, x_cp, end):
    """A centre of pressure outside the mode stations (ahead of the nose at 40 m, aft of the
    gimbal at 0 m) moves with the end station as a rigid extension: w(x_cp) = w_end + σ_end
    (x_cp − x_end), by hand from the planar shape (w, σ = dw/dx). The quadratic shape makes
    this differ from a continuation of the shape itself."""
    v0, w, dw = case
    v = make_vehicle(modes=v0.slices[0].modes, x_cp=x_cp)
    ts = v.slices[0]
    base = build_plant(v, ts)
    aero = build_plant(v, ts, options=PlantOptions(aero_on_modes=True))
    phi_cp = w[end] + dw[end] * (x_cp - STATIONS[end])
    n_a = ts.aero.n_alpha
    wind = aero.B[:, aero.inputs.index("wind.pitch.alpha")]
    assert np.all(np.isfinite(aero.K)) and np.all(np.isfinite(aero.C))
    assert wind[2] == pytest.approx(n_a * phi_cp, rel=1e-12)
    assert (aero.K - base.K)[2, 1] == pytest.approx(-n_a * phi_cp, rel=1e-12)
    assert (aero.C - base.C)[2, 0] == pytest.approx(n_a * phi_cp / ts.velocity, rel=1e-12)
