"""Drift feedback (navigation lateral position and velocity) moves the aero gain margin as the
hand formula of the rigid planar loop predicts.

Rigid pitch plane (docs/theory/plant.md; Greensite, NASA CR-820 series), lateral velocity w = ż of
the c.g. along the pitch-plane "up" direction, ideal actuator, massless engine (no tail-wags-dog),
no delay, no filters:

    m ẇ = (F − D)·θ + N_α·(θ − w/V) − T_c·δ
    I_Y θ̈ = N_α·l_α·(θ − w/V) + T_c·l_c·δ
    δ = −k·[kp·θ + kd·θ̇ + kvel·ẇ_n + kpos·z_n],   z_n = z + ℓ_n·θ  (navigation ℓ_n forward of c.g.)

With the navigation at the c.g. and kpos = 0 the closed loop is the cubic
a₃s³ + a₂s² + a₁s + a₀ with

    a₃ = m·I_Y
    a₂ = N_α·I_Y/V + k·T_c·(l_c·kd·m − kvel·I_Y)
    a₁ = −m·N_α·l_α + k·T_c·(l_c·kp·m + kd·N_α·(l_c + l_α)/V)
    a₀ = (F − D)·N_α·l_α/V + k·T_c·[kp·N_α·(l_c + l_α)/V + kvel·(N_α·(l_α + l_c) + (F − D)·l_c)]

(the k² terms cancel). It loses stability through an imaginary pair (Hurwitz a₁a₂ = a₃a₀, at
ω² = a₁/a₃) at the k* < 1 that solves that quadratic: the aero gain margin is 20·log₁₀k* dB (a
gain reduction). Without translation (w ≡ 0) it would be 20·log₁₀(μ_α/(μ_c·kp)), the pitch-only
formula of docs/theory/design.md; the translation moves it, and kvel moves it further.
"""

from __future__ import annotations

import numpy as np
import pytest

from rocketlin.analysis import stability_margins
from rocketlin.loops import tvc_loop
from rocketlin.vehicle import vehicle_from_dict

M, I_Y, T_C, DRAG, N_A, V = 5.0e4, 2.0e6, 1.0e6, 1.0e5, 5.0e5, 300.0
X_CG, X_G, X_CP = -12.0, -20.0, -6.0
L_C, L_A = X_CG - X_G, X_CP - X_CG
MU_A, MU_C = N_A * L_A / I_Y, T_C * L_C / I_Y
KP, KD = 2 * MU_A / MU_C, np.sqrt(MU_A) / MU_C


def _vehicle(*, kvel=0.0, kpos=0.0, x_nav=X_CG):
    doc = {
        "metadata": {"name": "drift"},
        "units": {"system": "SI"},
        "fem": {"includes_slosh": False, "includes_engines": False},
        "stations": {
            "gimbal": {"x": X_G},
            "imu": {"x": -5.0},
            "nav": {"x": x_nav},
        },
        "engines": [{"name": "e", "station": "gimbal", "mass": 0.0}],
        "sensors": [
            {"name": "imu", "kind": "attitude", "station": "imu"},
            {"name": "gyro", "kind": "rate_gyro", "station": "imu"},
            {"name": "ins", "kind": "navigation", "station": "nav"},
        ],
        "actuator": {"model": "ideal"},
        "controller": {
            "attitude_sensor": "imu",
            "rate_blend": {"gyro": 1.0},
            "navigation": "ins",
            "pitch": {"kp": KP, "kd": KD, "kvel": kvel, "kpos": kpos},
        },
        "slices": [
            {
                "t": 50.0,
                "mach": 1.0,
                "qbar": 3.0e4,
                "velocity": V,
                "drag": DRAG,
                "thrust": {"e": T_C},
                "mass": {"mass": M, "cg": [X_CG, 0.0, 0.0], "inertia_pitch": I_Y},
                "aero": {"n_alpha": N_A, "x_cp": X_CP},
            }
        ],
    }
    return vehicle_from_dict(doc, source="drift.toml")


def _aero_margin(vehicle):
    loop = tvc_loop(vehicle, vehicle.slices[0], axis="pitch")
    report = stability_margins(loop.system, delay=loop.delay)
    assert report.stable
    reduction = [c for c in report.crossings.phase if c.margin < 0]  # gain-reduction crossings
    aero = min(reduction, key=lambda c: c.frequency)
    return aero.margin, aero.frequency


def _hand(kvel):
    f_d = T_C - DRAG
    a3 = M * I_Y
    a2 = (N_A * I_Y / V, T_C * (L_C * KD * M - kvel * I_Y))
    a1 = (-M * N_A * L_A, T_C * (L_C * KP * M + KD * N_A * (L_C + L_A) / V))
    a0 = (
        f_d * N_A * L_A / V,
        T_C * (KP * N_A * (L_C + L_A) / V + kvel * (N_A * (L_A + L_C) + f_d * L_C)),
    )
    # (a1₀ + k a1₁)(a2₀ + k a2₁) − a3 (a0₀ + k a0₁) = 0
    quad = [a1[1] * a2[1], a1[0] * a2[1] + a1[1] * a2[0] - a3 * a0[1], a1[0] * a2[0] - a3 * a0[0]]
    k = max(r.real for r in np.roots(quad) if abs(r.imag) < 1e-12 and 0 < r.real < 1)
    omega = np.sqrt((a1[0] + k * a1[1]) / a3)
    return 20 * np.log10(k), omega


@pytest.mark.parametrize("kvel", [0.0, 2.0e-3, -1.5e-3])
def test_velocity_feedback_moves_the_aero_margin_as_the_hand_formula(kvel):
    gm, w = _aero_margin(_vehicle(kvel=kvel))
    gm_hand, w_hand = _hand(kvel)
    assert gm == pytest.approx(gm_hand, abs=1e-6)
    assert w == pytest.approx(w_hand, rel=1e-6)


def test_drift_feedback_changes_the_margin_by_a_visible_amount():
    base, _ = _hand(0.0)
    moved, _ = _hand(2.0e-3)
    assert abs(moved - base) > 0.3  # dB: the feedback is not a no-op
    # the pitch-only formula of docs/theory/design.md is the no-translation limit, not this loop's margin
    assert base != pytest.approx(20 * np.log10(MU_A / (MU_C * KP)), abs=1e-3)


def _hand_general(kvel, kpos, ell):
    """Aero margin from the hand loop L = Q/P (s-polynomials), navigation ℓ forward of c.g."""
    P = np.polynomial.Polynomial
    f_d = T_C - DRAG
    c_th = P([KP + kpos * ell, KD + kvel * ell])  # θ channel
    c_w = P([kpos, kvel])  # w channel times s (the 1/s of z = w/s cleared)
    s = P([0.0, 1.0])
    row1_w, row1_th = M * s + N_A / V, P([-(f_d + N_A)])
    row2_w, row2_th = P([N_A * L_A / V]), I_Y * s**2 - N_A * L_A
    den = s * (row1_w * row2_th - row1_th * row2_w)
    num = -T_C * c_w * row2_th + T_C * L_C * c_th * s * row1_w
    num = num + T_C * c_th * s * (N_A * L_A / V) + (f_d + N_A) * T_C * L_C * c_w

    # phase crossings: Im(num(jω)·conj(den(jω))) = 0, a polynomial in ω
    def at(poly, w):
        return poly(1j * w)

    grid = np.logspace(-3, 1, 4000)
    im = np.imag(at(num, grid) * np.conj(at(den, grid)))
    idx = np.flatnonzero(np.sign(im[1:]) != np.sign(im[:-1]))
    from scipy.optimize import brentq

    out = []
    for i in idx:
        w = brentq(lambda x: np.imag(at(num, x) * np.conj(at(den, x))), grid[i], grid[i + 1])
        ell_w = at(num, w) / at(den, w)
        if ell_w.real < 0 and abs(ell_w) > 1:
            out.append((-20 * np.log10(abs(ell_w)), w))
    return min(out, key=lambda t: t[1])


@pytest.mark.parametrize(("kvel", "kpos", "ell"), [(2.0e-3, 0.0, 7.0), (1.0e-3, 2.0e-5, 7.0)])
def test_position_and_velocity_feedback_off_the_cg_match_the_hand_loop(kvel, kpos, ell):
    gm, w = _aero_margin(_vehicle(kvel=kvel, kpos=kpos, x_nav=X_CG + ell))
    gm_hand, w_hand = _hand_general(kvel, kpos, ell)
    assert gm == pytest.approx(gm_hand, abs=1e-6)
    assert w == pytest.approx(w_hand, rel=1e-6)
