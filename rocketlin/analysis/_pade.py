"""Padé state-space approximants of a pure delay e^{−sτ}, for closed-loop eigenvalues only.

The delay is split into q equal parts, each replaced by the [p/p] Padé approximant
N(sτ/q)/D(sτ/q), D(x) = Σₖ cₖ xᵏ, N(x) = D(−x), cₖ = (2p − k)! p! / ((2p)! k! (p − k)!). Each
section is all-pass, so the approximant keeps |L| exactly and errs only in phase, by
e(y) = |2·arg D(jy) − y| per section at y = ωτ/q. Cascading short sections keeps the companion
realisations well conditioned. Order selection: the smallest q (p = 4) whose total phase error
q·e(ω_top·τ/q) is below ``tol_deg`` at ω_top, the highest frequency where |L| ≥ 1. Above ω_top
|L| < 1, so the encirclements of −1, hence the closed-loop right-half-plane pole count, are
those of the exact delay unless some gain crossover has a phase margin within ``tol_deg`` of 0.
"""

from __future__ import annotations

from math import factorial

import numpy as np

SECTION_ORDER = 4
MAX_SECTIONS = 64


def _coefficients(p: int) -> np.ndarray:
    return np.array(
        [factorial(2 * p - k) * factorial(p) / (factorial(2 * p) * factorial(k) * factorial(p - k))
         for k in range(p + 1)]
    )  # fmt: skip


def pade_coefficients(p: int = SECTION_ORDER) -> np.ndarray:
    """Coefficients c₀ … c_p of the Padé denominator D(x) = Σₖ cₖ xᵏ (lowest power first)."""
    return _coefficients(p)


def section_phase_error(y: float, p: int = SECTION_ORDER) -> float:
    """|phase error| in rad of one [p/p] section at normalised frequency y = ωτ/q."""
    c = _coefficients(p)
    ys = np.linspace(0.0, y, 512)
    den = np.polyval(c[::-1], 1j * ys)
    arg = np.unwrap(np.angle(den))
    return float(abs(2.0 * arg[-1] - y))


def choose_sections(tau: float, omega_top: float, *, tol_deg: float = 0.5) -> int:
    """Number q of [4/4] sections for delay ``tau`` (s) up to ``omega_top`` (rad/s)."""
    if tau <= 0:
        return 0
    if not np.isfinite(omega_top) or omega_top <= 0:
        return 1
    tol = np.radians(tol_deg)
    for q in range(1, MAX_SECTIONS + 1):
        if q * section_phase_error(omega_top * tau / q) <= tol:
            return q
    return MAX_SECTIONS


def pade_state_space(tau: float, sections: int, p: int = SECTION_ORDER):
    """(A, B, C, D) of ``sections`` cascaded [p/p] Padé sections of e^{−sτ}; B (k,), C (k,)."""
    if sections == 0 or tau == 0:
        return np.zeros((0, 0)), np.zeros(0), np.zeros(0), 1.0
    t = tau / sections
    c = _coefficients(p)
    a = c / c[p]  # monic denominator in x = s·t
    sign = (-1.0) ** p
    num = np.array([((-1.0) ** k - sign) * a[k] for k in range(p)])  # strictly proper part
    # controllable canonical form in x, then x = s·t  ⇒  A_s = A_x / t, B_s = B_x / t
    Ax = np.zeros((p, p))
    Ax[:-1, 1:] = np.eye(p - 1)
    Ax[-1, :] = -a[:p]
    Bx = np.zeros(p)
    Bx[-1] = 1.0
    A1, B1, C1, D1 = Ax / t, Bx / t, num, sign
    A, B, C, D = A1, B1, C1, D1
    for _ in range(sections - 1):
        A, B, C, D = series(A, B, C, D, A1, B1, C1, D1)
    return A, B, C, D


def series(A1, B1, C1, D1, A2, B2, C2, D2):
    """SISO series connection: first (A1, B1, C1, D1), then (A2, B2, C2, D2)."""
    n1, n2 = A1.shape[0], A2.shape[0]
    A = np.zeros((n1 + n2, n1 + n2))
    A[:n1, :n1] = A1
    A[n1:, n1:] = A2
    A[n1:, :n1] = np.outer(B2, C1)
    B = np.concatenate([B1, B2 * D1])
    C = np.concatenate([D2 * C1, C2])
    return A, B, C, D2 * D1
