"""A small hand-built pitch-plane model (rigid body with drift + one bending mode) for loop tests.

Domain notes §3, reduced body, prescribed engine motion, no slosh, no follower-thrust terms:

    α = θ − w/V + α_w                         (w = ż, lateral velocity)
    m ẇ = (F − D)·θ + N_α·α − T_c·δ − S_e·δ̈
    I θ̈ = N_α·l_α·α + T_c·l_c·δ + (I_eg + S_e·l_c)·δ̈
    q̈ + 2ζωq̇ + ω²q = φ_g·(−T_c·δ − S_e·δ̈)
    gyro: θ̇ + σ_r·q̇,   IMU: θ + σ_n·q

Both the state space (:func:`plant`) and the independent scalar transfer functions
(:func:`plant_tf`, solved by Cramer's rule at each s) are written out here by hand.
"""

from __future__ import annotations

import numpy as np

from rocketlin import LinearSystem

P = dict(
    m=5.0e4,
    I=2.0e6,
    n_alpha=1.5e6,
    l_alpha=4.0,
    F=1.0e6,
    T_c=1.0e6,
    l_c=10.0,
    D=1.0e5,
    V=400.0,
    S_e=1000.0,
    I_eg=1500.0,
    omega=2 * np.pi * 2.0,
    zeta=0.005,
    phi_g=4.0e-3,
    sigma_r=-3.0e-4,
    sigma_n=2.0e-4,
)


def plant(axis: str = "pitch") -> LinearSystem:
    """State space, states [w, θ, θ̇, q, q̇]; inputs δ, δ̇, δ̈, α_w; outputs gyro, IMU, θ, α."""
    p = P
    m, inertia, na, la, v = p["m"], p["I"], p["n_alpha"], p["l_alpha"], p["V"]
    fd, tc, lc, se, ieg = p["F"] - p["D"], p["T_c"], p["l_c"], p["S_e"], p["I_eg"]
    w, z, phi = p["omega"], p["zeta"], p["phi_g"]
    A = np.zeros((5, 5))
    B = np.zeros((5, 4))
    A[0, :2] = [-na / (m * v), (fd + na) / m]
    B[0] = [-tc / m, 0.0, -se / m, na / m]
    A[1, 2] = 1.0
    A[2, :2] = [-na * la / (inertia * v), na * la / inertia]
    B[2] = [tc * lc / inertia, 0.0, (ieg + se * lc) / inertia, na * la / inertia]
    A[3, 4] = 1.0
    A[4, 3:] = [-w * w, -2 * z * w]
    B[4] = [-phi * tc, 0.0, -phi * se, 0.0]
    C = np.zeros((4, 5))
    D = np.zeros((4, 4))
    C[0, 2], C[0, 4] = 1.0, p["sigma_r"]
    C[1, 1], C[1, 3] = 1.0, p["sigma_n"]
    C[2, 1] = 1.0
    C[3, :2] = [-1.0 / v, 1.0]
    D[3, 3] = 1.0
    return LinearSystem(
        A,
        B,
        C,
        D,
        tuple(f"{axis}.{s}" for s in ("w", "theta", "theta_dot", "bend1.q", "bend1.qdot")),
        (
            f"tvc.{axis}.delta",
            f"tvc.{axis}.delta_dot",
            f"tvc.{axis}.delta_ddot",
            f"wind.{axis}.alpha",
        ),
        (f"gyro.{axis}.rate", f"imu.{axis}.attitude", f"{axis}.theta", f"{axis}.alpha"),
        name=f"plant.{axis}",
    )


def plant_tf(s: complex) -> tuple[complex, complex]:
    """(gyro rate, IMU attitude) per unit δ at complex frequency s, by hand."""
    p = P
    m, inertia, na, la, v = p["m"], p["I"], p["n_alpha"], p["l_alpha"], p["V"]
    fd, tc, lc, se, ieg = p["F"] - p["D"], p["T_c"], p["l_c"], p["S_e"], p["I_eg"]
    m11, m12 = m * s + na / v, -fd - na
    m21, m22 = na * la / v, inertia * s * s - na * la
    b1, b2 = -tc - se * s * s, tc * lc + (ieg + se * lc) * s * s
    theta = (m11 * b2 - m21 * b1) / (m11 * m22 - m12 * m21)
    q = p["phi_g"] * (-tc - se * s * s) / (s * s + 2 * p["zeta"] * p["omega"] * s + p["omega"] ** 2)
    return s * theta + p["sigma_r"] * s * q, theta + p["sigma_n"] * q


def plant_polys() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Polynomials (highest power first): rate numerator, attitude numerator, common denominator."""
    p = P
    m, inertia, na, la, v = p["m"], p["I"], p["n_alpha"], p["l_alpha"], p["V"]
    fd, tc, lc, se, ieg = p["F"] - p["D"], p["T_c"], p["l_c"], p["S_e"], p["I_eg"]
    m11, m12 = np.array([m, na / v]), np.array([-fd - na])
    m21, m22 = np.array([na * la / v]), np.array([inertia, 0.0, -na * la])
    b1, b2 = np.array([-se, 0.0, -tc]), np.array([ieg + se * lc, 0.0, tc * lc])
    th_num = np.polysub(np.polymul(m11, b2), np.polymul(m21, b1))
    det = np.polysub(np.polymul(m11, m22), np.polymul(m12, m21))
    q_num = p["phi_g"] * np.array([-se, 0.0, -tc])
    q_den = np.array([1.0, 2 * p["zeta"] * p["omega"], p["omega"] ** 2])
    den = np.polymul(det, q_den)
    att = np.polyadd(np.polymul(th_num, q_den), p["sigma_n"] * np.polymul(q_num, det))
    rate = np.polymul(
        [1.0, 0.0], np.polyadd(np.polymul(th_num, q_den), p["sigma_r"] * np.polymul(q_num, det))
    )
    return rate, att, den
