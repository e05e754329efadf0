"""Flexible pitch loops for the analysis tests (built here from docs/theory/plant.md, docs/theory/blocks.md, docs/theory/design.md).

The loop is broken at the actuator command u; its output is the PD command
y = K_P·θ_m + K_D·θ̇_m (optionally low-passed), so the closed loop u = −y is 1 + L = 0.
Plant: θ̈ = μ_α θ + μ_c δ (rigid, aero-unstable for μ_α > 0); each bending mode adds a sensed
contribution η_i = σ_i(x_s)·q_i with η̈_i + 2ζ_iω_i η̇_i + ω_i² η_i = g_i δ (g_i lumps the gimbal
force mode shape, the thrust and the sensor slope); θ_m = θ + Σ η_i. Actuator
δ/u = ω_a²/(s² + 2ζ_aω_a s + ω_a²).
"""

from __future__ import annotations

import numpy as np


def flex_loop(
    *,
    mu_alpha: float,
    mu_c: float,
    kp: float,
    kd: float,
    modes=(),
    actuator: tuple[float, float] | None = (60.0, 0.7),
    lowpass: tuple[float, float] | None = None,
):
    """(A, B, C, D) of the loop; modes: iterable of (ω_i rad/s, ζ_i, g_i)."""
    modes = list(modes)
    na = 2 if actuator else 0
    nm = 2 * len(modes)
    nl = 2 if lowpass else 0
    n = na + 2 + nm + nl
    A = np.zeros((n, n))
    B = np.zeros((n, 1))
    # δ as a row vector over states (+ direct input term when there is no actuator)
    d_row = np.zeros(n)
    d_in = 0.0
    if actuator:
        wa, za = actuator
        A[0, 1] = 1.0
        A[1, 0] = -(wa**2)
        A[1, 1] = -2 * za * wa
        B[1, 0] = wa**2
        d_row[0] = 1.0
    else:
        d_in = 1.0
    r = na
    A[r, r + 1] = 1.0
    A[r + 1, r] = mu_alpha
    A[r + 1] += mu_c * d_row
    B[r + 1, 0] += mu_c * d_in
    y_row = np.zeros(n)
    y_row[r] = kp
    y_row[r + 1] = kd
    for i, (w, z, g) in enumerate(modes):
        k = na + 2 + 2 * i
        A[k, k + 1] = 1.0
        A[k + 1, k] = -(w**2)
        A[k + 1, k + 1] = -2 * z * w
        A[k + 1] += g * d_row
        B[k + 1, 0] += g * d_in
        y_row[k] = kp
        y_row[k + 1] = kd
    C = y_row[None, :].copy()
    if lowpass:
        wl, zl = lowpass
        k = n - 2
        A[k, k + 1] = 1.0
        A[k + 1, k] = -(wl**2)
        A[k + 1, k + 1] = -2 * zl * wl
        A[k + 1, :k] += wl**2 * y_row[:k]
        C = np.zeros((1, n))
        C[0, k] = 1.0
    return A, B, C, np.zeros((1, 1))


def random_flex_loop(rng: np.random.Generator, *, max_modes: int = 5):
    """A random rigid + actuator + lightly damped bending loop; stable or not."""
    mu_a = rng.uniform(0.3, 3.0)
    mu_c = rng.uniform(1.0, 6.0)
    wc = rng.uniform(1.0, 4.0)
    kp = (wc**2 + mu_a) / mu_c * rng.uniform(0.3, 1.6)
    kd = 2 * rng.uniform(0.2, 1.0) * wc / mu_c
    nmodes = int(rng.integers(1, max_modes + 1))
    freqs = np.sort(rng.uniform(6.0, 120.0, nmodes))
    modes = [(w, rng.uniform(0.002, 0.05), mu_c * rng.normal(0, 0.6)) for w in freqs]
    lowpass = (rng.uniform(20, 60), 0.7) if rng.random() < 0.5 else None
    act = (rng.uniform(30, 100), rng.uniform(0.5, 0.8))
    return flex_loop(mu_alpha=mu_a, mu_c=mu_c, kp=kp, kd=kd, modes=modes, actuator=act,
                     lowpass=lowpass)  # fmt: skip


def closed_loop_unstable_count(A, B, C, D, *, dt=None) -> int:
    """Independent reference: eigenvalues of A − B(1 + D)⁻¹C by dense LAPACK."""
    Acl = A - B @ C / (1.0 + D[0, 0])
    lam = np.linalg.eigvals(Acl)
    if dt is None:
        return int(np.sum(lam.real > 0))
    return int(np.sum(np.abs(lam) > 1))


def brute_force_crossings(A, B, C, D, *, dt=None, delay=0.0, omega, floor=0.0):
    """Independent reference: dense solves on the grid ``omega`` (rad/s), sign changes, brentq.

    Returns (gain crossover frequencies, phase crossover frequencies with Re L < 0, |L| ≥ floor).
    """
    from scipy.optimize import brentq

    def resp(w):
        w = np.atleast_1d(w)
        return dense_response(A, B, C, D, w, dt=dt) * np.exp(-1j * w * delay)

    lw = resp(omega)
    out = []
    for f, fun, want in (
        (np.abs(lw) - 1, lambda x: abs(resp(x)[0]) - 1, lambda v: True),
        (lw.imag, lambda x: resp(x)[0].imag, lambda v: v.real < 0 and abs(v) >= floor),
    ):
        idx = np.flatnonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0)
        roots = [brentq(fun, omega[i], omega[i + 1], xtol=1e-15, rtol=1e-15) for i in idx]
        out.append(np.array([r for r in roots if want(resp(r)[0])]))
    return out[0], out[1]


def dense_response(A, B, C, D, omega, *, dt=None):
    """C (xI − A)⁻¹ B + D by batched dense LU solves (one per frequency), x = jω or e^{jωΔt}."""
    A, B, C = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (A, B, C))
    d = float(np.asarray(D, dtype=float).ravel()[0])
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    x = np.exp(1j * omega * dt) if dt is not None else 1j * omega
    n = A.shape[0]
    out = np.empty(x.size, dtype=complex)
    eye = np.eye(n)
    step = max(1, 2_000_000 // max(n * n, 1))
    for lo in range(0, x.size, step):
        xs = x[lo : lo + step]
        M = xs[:, None, None] * eye - A
        y = np.linalg.solve(M, np.broadcast_to(B.astype(complex), (xs.size, n, 1)))
        out[lo : lo + step] = (C @ y)[:, 0, 0] + d
    return out
