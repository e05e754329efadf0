"""Constructed pitch loops with named states, for the classification tests.

Plant (docs/theory/plant.md, docs/theory/design.md, lumped): θ̈ = μ_α θ + μ_c δ + Σ_s k_s x_s; each slosh coordinate
ẍ_s + 2ζ_sω_s ẋ_s + ω_s² x_s = a_s θ (coupled with the rigid body, so its loaded resonance Ω_s
moves away from ω_s); each bending mode η̈_i + 2ζ_iω_i η̇_i + ω_i² η_i = g_i δ, sensed
θ_m = θ + Σ η_i. Actuator δ/u = ω_a²/(s² + 2ζ_aω_a s + ω_a²); law y = K_P θ_m + K_D θ̇_m
(+ K_I ∫θ_m), optionally low-passed; the loop is broken at u (closed loop 1 + L = 0).

Without damping, one slosh coordinate and the rigid body have characteristic equation
(s² − μ_α)(s² + ω_s²) = k·a, so a loaded resonance Ω is placed exactly by k·a = (μ_α + Ω²)(Ω² − ω_s²).
"""

from __future__ import annotations

import numpy as np

from rocketlin.linsys import LinearSystem


def coupling_for(mu_alpha: float, omega_s: float, omega_loaded: float) -> float:
    """k·a that puts the undamped coupled slosh resonance at ``omega_loaded`` (module docstring)."""
    return (mu_alpha + omega_loaded**2) * (omega_loaded**2 - omega_s**2)


def named_loop(
    *,
    mu_alpha: float,
    mu_c: float,
    kp: float,
    kd: float,
    ki: float = 0.0,
    bending=(),
    slosh=(),
    actuator=(60.0, 0.7),
    lowpass=None,
) -> LinearSystem:
    """LinearSystem of the loop; bending: (name, ω, ζ, g); slosh: (name, ω, ζ, k, a)."""
    names = ["act.delta", "act.rate", "rigid.theta", "rigid.q"]
    for name, *_ in bending:
        names += [f"{name}.q", f"{name}.q.dot"]
    for name, *_ in slosh:
        names += [f"{name}.x", f"{name}.x.dot"]
    if ki:
        names.append("law.integral")
    if lowpass:
        names += ["lp.x0", "lp.x1"]
    n = len(names)
    ix = {s: i for i, s in enumerate(names)}
    A = np.zeros((n, n))
    B = np.zeros((n, 1))
    wa, za = actuator
    A[0, 1] = 1.0
    A[1, 0], A[1, 1], B[1, 0] = -(wa**2), -2 * za * wa, wa**2
    th, q = ix["rigid.theta"], ix["rigid.q"]
    A[th, q] = 1.0
    A[q, th], A[q, 0] = mu_alpha, mu_c
    y = np.zeros(n)
    y[th], y[q] = kp, kd
    for name, w, z, g in bending:
        i, j = ix[f"{name}.q"], ix[f"{name}.q.dot"]
        A[i, j] = 1.0
        A[j, i], A[j, j], A[j, 0] = -(w**2), -2 * z * w, g
        y[i], y[j] = kp, kd
    for name, w, z, k, a in slosh:
        i, j = ix[f"{name}.x"], ix[f"{name}.x.dot"]
        A[i, j] = 1.0
        A[j, i], A[j, j], A[j, th] = -(w**2), -2 * z * w, a
        A[q, i] = k
    if ki:
        k = ix["law.integral"]
        A[k, th] = 1.0
        for name, *_ in bending:
            A[k, ix[f"{name}.q"]] = 1.0
        y[k] = ki
    C = y[None, :].copy()
    if lowpass:
        wl, zl = lowpass
        a0, a1 = ix["lp.x0"], ix["lp.x1"]
        A[a0, a1] = 1.0
        A[a1, a0], A[a1, a1] = -(wl**2), -2 * zl * wl
        A[a1, :a0] += wl**2 * y[:a0]
        C = np.zeros((1, n))
        C[0, a0] = 1.0
    return LinearSystem(A, B, C, np.zeros((1, 1)), tuple(names), ("u",), ("y",), name="test")
