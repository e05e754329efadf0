"""Crossing candidates as imaginary-axis eigenvalues of structured matrices (delay-free, continuous).

For real ω, L(−jω) = conj L(jω), so

* |L(jω)| = 1  ⇔  Φ(jω) = 0 with Φ(s) = 1 − L(−s)·L(s). With L = (A, b, c, d) and
  L(−s) = (−A, −b, c, d), the series product L(−s)L(s) has
  A_p = [[A, 0], [−b c, −A]], b_p = [b; −b d], c_p = [d c, c], d_p = d², and the zeros of
  Φ = (A_p, b_p, −c_p, 1 − d²) are the eigenvalues of the Hamiltonian-like matrix
  A_p + b_p c_p / (1 − d²) when 1 − d² ≠ 0 (always true for strictly proper loops), else the
  finite generalised eigenvalues of the system pencil.
* Im L(jω) = 0  ⇔  Ψ(jω) = 0 with Ψ(s) = L(s) − L(−s) = (diag(A, −A), [b; −b], [c, −c], 0).
  Ψ is strictly proper, so its zeros are the finite generalised eigenvalues of the pencil
  ([[A_ψ, b_ψ], [c_ψ, 0]], diag(I, 0)) (``scipy.linalg.eig(M, E)``).

Eigenvalues within a relative 1e-6 of the imaginary axis are candidates; each is confirmed by a
sign change of the exact response on a small bracket and refined there. Decoupling zeros and
tangencies give no sign change and are dropped. Cost: dense eigenvalues of order 2n, O(n³).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from .response import PreparedLoop

_CANDIDATE_RTOL = 1e-6


def pencil_candidates(pl: PreparedLoop) -> tuple[np.ndarray, np.ndarray]:
    """Candidate gain- and phase-crossover frequencies (rad/s, > 0, sorted)."""
    A, b, c, d = np.asarray(pl.A), np.asarray(pl.b), np.asarray(pl.c), pl.d
    n = A.shape[0]
    if n == 0:
        return np.zeros(0), np.zeros(0)
    z = np.zeros((n, n))
    Ap = np.block([[A, z], [-np.outer(b, c), -A]])
    bp = np.concatenate([b, -b * d])
    cp = np.concatenate([d * c, c])
    dp = 1.0 - d * d
    if abs(dp) > 1e-8:
        gain_eigs = np.linalg.eigvals(Ap + np.outer(bp, cp) / dp)
    else:
        gain_eigs = _pencil_zeros(Ap, bp, -cp, dp)
    Aq = np.block([[A, z], [z, -A]])
    bq = np.concatenate([b, -b])
    cq = np.concatenate([c, -c])
    phase_eigs = _pencil_zeros(Aq, bq, cq, 0.0)
    return _on_axis(gain_eigs), _on_axis(phase_eigs)


def _pencil_zeros(A: np.ndarray, b: np.ndarray, c: np.ndarray, d: float) -> np.ndarray:
    m = A.shape[0]
    M = np.zeros((m + 1, m + 1))
    M[:m, :m] = A
    M[:m, m] = b
    M[m, :m] = c
    M[m, m] = d
    E = np.zeros((m + 1, m + 1))
    E[:m, :m] = np.eye(m)
    alpha, beta = sla.eig(M, E, right=False, homogeneous_eigvals=True)
    finite = np.abs(beta) > 1e-10 * np.maximum(np.abs(alpha), 1e-300)
    return alpha[finite] / beta[finite]


def _on_axis(eigs: np.ndarray) -> np.ndarray:
    eigs = eigs[np.isfinite(eigs)]
    scale = max(float(np.max(np.abs(eigs), initial=0.0)), 1e-300)
    on = (np.abs(eigs.real) <= _CANDIDATE_RTOL * np.maximum(np.abs(eigs), 1e-9 * scale)) & (
        eigs.imag > 1e-10 * scale
    )
    return np.sort(eigs.imag[on])


def candidate_brackets(pl: PreparedLoop, cand: np.ndarray, fun) -> np.ndarray:
    """(k, 2) brackets around candidates where ``fun`` (real, vectorised) changes sign."""
    if cand.size == 0:
        return np.zeros((0, 2))
    cand = np.unique(cand)
    gap = np.full(cand.size, np.inf)
    if cand.size > 1:
        rel = np.diff(cand) / cand[1:]
        gap[1:] = np.minimum(gap[1:], rel)
        gap[:-1] = np.minimum(gap[:-1], rel)
    delta = np.minimum(1e-6, 0.4 * gap)
    a, b = cand * (1 - delta), cand * (1 + delta)
    fa, fb = fun(a), fun(b)
    ok = ((fa < 0) & (fb >= 0)) | ((fa >= 0) & (fb < 0))
    return np.stack([a[ok], b[ok]], axis=1)
