"""Drift-minimum and load-relief laws: the closed forms of rocketlin.design.variants against an
independent state-space model of the rigid pitch plane built here from the equations of motion."""

import numpy as np
import pytest

from rocketlin.design import (
    DriftMinimum,
    LoadRelief,
    drift_minimum_ka,
    load_relief_ka,
    rigid_plant,
    steady_wind_response,
)
from rocketlin.design.rigid import RigidPlant
from rocketlin.design.variants import drift_minimum_ratio
from rocketlin.vehicle import AxisGains, load_vehicle

# a Saturn-like max-q point in SI (m, I, N_α, l_α, l_c, T_c, F − D, V)
M, INERTIA, N_A, L_A, L_C, T_C, F_D, V = 1.0e6, 2.0e8, 1.2e7, 14.0, 18.0, 1.5e7, 2.0e7, 500.0
PLANT = RigidPlant(
    mu_alpha=N_A * L_A / INERTIA, mu_c=T_C * L_C / INERTIA, mass=M, inertia=INERTIA, n_alpha=N_A,
    l_alpha=L_A, l_c=L_C, thrust_gimballed=T_C, axial_force=F_D, velocity=V,
)  # fmt: skip


def closed_loop(gains: AxisGains, velocity: float = V):
    """(A, b) of x = [ż, θ, θ̇] with input α_w, from m z̈ = (F−D)θ + N_α α − T_c δ,
    I θ̈ = N_α l_α α + T_c l_c δ, α = θ − ż/V + α_w, δ = −(kp θ + kd θ̇ + ka a_m),
    a_m = (N_α α − T_c δ)/m (solved for δ: an algebraic loop through the accelerometer)."""
    kp, kd, ka = gains.kp, gains.kd, gains.ka
    # α = [−1/V, 1, 0]·x + α_w ; δ = (−kp θ − kd θ̇ − ka N_α α/m)/(1 − ka T_c/m)
    ax = np.array([-1.0 / velocity, 1.0, 0.0])
    den = 1.0 - ka * T_C / M
    dx = (np.array([0.0, -kp, -kd]) - ka * N_A / M * ax) / den
    dw = -ka * N_A / M / den
    zdd = (F_D * np.array([0.0, 1.0, 0.0]) + N_A * ax - T_C * dx) / M
    zdd_w = (N_A - T_C * dw) / M
    tdd = (N_A * L_A * ax + T_C * L_C * dx) / INERTIA
    tdd_w = (N_A * L_A + T_C * L_C * dw) / INERTIA
    A = np.array([zdd, [0.0, 0.0, 1.0], tdd])
    b = np.array([zdd_w, 0.0, tdd_w])
    return A, b


def test_drift_minimum_puts_the_drift_pole_at_the_origin():
    kp = 2.0
    g = AxisGains(kp=kp, kd=1.5, ka=drift_minimum_ka(PLANT, kp))
    A, _ = closed_loop(g)
    lam = np.linalg.eigvals(A)
    assert np.min(np.abs(lam)) < 1e-9 * np.max(np.abs(lam))
    # and without the accelerometer the drift pole is not at the origin
    lam0 = np.linalg.eigvals(closed_loop(AxisGains(kp=kp, kd=1.5))[0])
    assert np.min(np.abs(lam0)) > 1e-4


def test_drift_minimum_has_no_lateral_acceleration_in_a_steady_wind():
    g = AxisGains(kp=2.0, kd=1.5, ka=drift_minimum_ka(PLANT, 2.0))
    sw = steady_wind_response(PLANT, g)
    assert sw.lateral_acceleration == pytest.approx(0.0, abs=1e-12)
    a_x, a_alpha = F_D / M, N_A * (L_C + L_A) / (M * L_C)
    assert sw.alpha == pytest.approx(a_x / (a_x + a_alpha), rel=1e-12)


@pytest.mark.parametrize("ratio", [0.2, 0.5, 1.0])
def test_load_relief_reaches_the_alpha_ratio_of_the_quasi_steady_state(ratio):
    g = AxisGains(kp=2.0, kd=1.5, ka=load_relief_ka(PLANT, 2.0, ratio=ratio, drift_stable=False))
    # quasi-steady: ż frozen (V → ∞ decouples it), θ̇ = θ̈ = 0 in the [θ, θ̇] subsystem
    A, b = closed_loop(g, velocity=1e30)
    theta = np.linalg.solve(A[1:, 1:], -b[1:])[0]
    assert 1.0 + theta == pytest.approx(ratio, rel=1e-9)  # α = θ + α_w
    assert steady_wind_response(PLANT, g).alpha == pytest.approx(ratio, rel=1e-12)


def test_attitude_hold_amplifies_alpha_on_an_aero_unstable_vehicle():
    g = AxisGains(kp=2.0, kd=1.5)
    expected = PLANT.mu_c * 2.0 / (PLANT.mu_c * 2.0 - PLANT.mu_alpha)
    assert steady_wind_response(PLANT, g).alpha == pytest.approx(expected, rel=1e-12)
    assert expected > 1.0


def test_rules_on_a_vehicle_and_without_aerodynamics():
    v = load_vehicle("vehicles/heavy_launcher.toml")
    plant = rigid_plant(v, v.slices[3])
    g = AxisGains(kp=2.0, kd=2.0)
    assert DriftMinimum()(g, plant) == pytest.approx(drift_minimum_ka(plant, 2.0))
    assert LoadRelief(0.3)(g, plant) == pytest.approx(load_relief_ka(plant, 2.0, ratio=0.3))
    vac = RigidPlant(mu_alpha=0.0, mu_c=1.0, n_alpha=0.0, axial_force=1.0)
    assert drift_minimum_ka(vac, 2.0) == 0.0 and load_relief_ka(vac, 2.0, ratio=0.5) == 0.0


def _rhp(gains: AxisGains) -> np.ndarray:
    lam = np.linalg.eigvals(closed_loop(gains)[0])
    return lam[lam.real > 1e-12]


def test_relief_beyond_the_drift_minimum_diverges_in_drift():
    """The constant term of the closed loop's characteristic polynomial changes sign at the
    drift-minimum gain: a ratio below ρ_dm = a_x/(a_x + a_α) (more K_A) has one real pole in the
    right half-plane of the independent model, a ratio above it none; the default rule caps K_A
    there. kp = 0.7 keeps K_A·T_c/m < 1 near the boundary (above 1 the direct thrust term of the
    accelerometer closes a static positive loop, a different instability)."""
    kp, kd = 0.7, 1.0
    a_x, a_alpha = F_D / M, N_A * (L_C + L_A) / (M * L_C)
    rho_dm = a_x / (a_x + a_alpha)
    assert drift_minimum_ratio(PLANT) == pytest.approx(rho_dm, rel=1e-12)
    assert _rhp(AxisGains(kp=kp, kd=kd)).size == 0  # attitude hold is stable
    for ratio in (0.98 * rho_dm, 0.995 * rho_dm):
        ka = load_relief_ka(PLANT, kp, ratio=ratio, drift_stable=False)
        assert ka * T_C / M < 1.0
        rhp = _rhp(AxisGains(kp=kp, kd=kd, ka=ka))
        assert rhp.size == 1 and abs(rhp[0].imag) < 1e-12, (ratio, rhp)
        capped = load_relief_ka(PLANT, kp, ratio=ratio)
        assert capped == pytest.approx(drift_minimum_ka(PLANT, kp), rel=1e-12)
        assert LoadRelief(ratio)(AxisGains(kp=kp, kd=kd), PLANT) == capped
    for ratio in (1.02 * rho_dm, 1.2 * rho_dm):
        ka = load_relief_ka(PLANT, kp, ratio=ratio)
        assert ka == load_relief_ka(PLANT, kp, ratio=ratio, drift_stable=False)  # not capped
        assert _rhp(AxisGains(kp=kp, kd=kd, ka=ka)).size == 0


def test_the_capped_relief_stays_finite_as_the_aerodynamics_vanish():
    """Near lift-off (N_α → 0) the uncapped rule needs K_A → ∞; the cap tends to the
    drift-minimum limit m l_α/(T_c (l_c + l_α)) + K_P/a_x."""
    limit = M * L_A / (T_C * (L_C + L_A)) + 2.0 * M / F_D
    uncapped = []
    for scale in (1e-3, 1e-6):
        weak = RigidPlant(
            mu_alpha=scale * N_A * L_A / INERTIA, mu_c=T_C * L_C / INERTIA, mass=M,
            inertia=INERTIA, n_alpha=scale * N_A, l_alpha=L_A, l_c=L_C, thrust_gimballed=T_C,
            axial_force=F_D, velocity=V,
        )  # fmt: skip
        uncapped.append(load_relief_ka(weak, 2.0, ratio=0.5, drift_stable=False))
        assert load_relief_ka(weak, 2.0, ratio=0.5) == pytest.approx(limit, rel=1e-6)
    assert uncapped[0] > 10.0 * limit and uncapped[1] == pytest.approx(1e3 * uncapped[0], rel=1e-3)
