"""Rigorous bounds on the open-loop response and its derivatives over a frequency interval.

On an interval I = [a, b] the residue form G(x) = d + Σ rᵢ/(x − λᵢ) gives, with δᵢ the distance
from λᵢ to the image of I (the segment jI, or the arc e^{jIΔt}),

    |G| ≤ |d| + Σ|rᵢ|/δᵢ,  |dG/dω| ≤ Σ|rᵢ|/δᵢ²,  |d²G/dω²| ≤ 2Σ|rᵢ|/δᵢ³          (continuous)

(discrete: ×Δt and Δt²(Σ|rᵢ|/δᵢ² + 2Σ|rᵢ|/δᵢ³)); the delay factor e^{−jωτ} adds τ-terms by the
product rule. Above the pole radius R = max|λᵢ| the Markov expansion G − d = Σₖ c Aᵏ b s^{−k−1}
gives much tighter bounds, because it keeps the cancellation between residues that the
term-by-term sums lose (a loop rolling off as 1/s⁵ has residues that nearly cancel).
"""

from __future__ import annotations

import numpy as np

from .response import PreparedLoop

_CHUNK = 2_000_000


def _distances(pl: PreparedLoop, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from each pole to the image of each interval [a, b]; shape (k, n)."""
    lam = pl.poles
    if pl.dt is None:
        y = np.clip(lam.imag[None, :], a[:, None], b[:, None])
        return np.hypot(lam.real[None, :], lam.imag[None, :] - y)
    ta, tb = a[:, None] * pl.dt, b[:, None] * pl.dt
    ang = np.angle(lam)[None, :]
    inside = (ang >= ta) & (ang <= tb)
    da = np.abs(lam[None, :] - np.exp(1j * ta))
    db = np.abs(lam[None, :] - np.exp(1j * tb))
    return np.where(inside, np.abs(np.abs(lam) - 1.0)[None, :], np.minimum(da, db))


_MARKOV_TERMS = 8


def markov_data(pl: PreparedLoop, absr: np.ndarray):
    """|Markov parameters| |c Aᵏ b| (k < K), the pole radius R and Σ|rᵢ| for high-ω bounds."""
    if pl.dt is not None or pl.nstates == 0:
        return None
    keep = absr > 0
    radius = float(np.max(np.abs(pl.poles[keep]), initial=0.0))
    A, x = np.asarray(pl.A), np.asarray(pl.b, dtype=float)
    out = []
    for _ in range(_MARKOV_TERMS):
        out.append(abs(float(np.asarray(pl.c) @ x)))
        x = A @ x
    return np.array(out), radius, float(absr.sum())


def markov_bounds(mk, a: np.ndarray):
    """Bounds on |G − d|, |G'|, |G''| for |s| ≥ a > R from G − d = Σₖ mₖ s^{−k−1} (else inf).

    With the Markov parameters mₖ = c Aᵏ b = Σᵢ rᵢλᵢᵏ, the remainder after K terms is
    Σᵢ rᵢ (λᵢ/s)^K / (s − λᵢ), bounded by Σ|rᵢ| R^K / (|s|^K (|s| − R)); its derivatives alike.
    These bounds keep the cancellation between residues that the term-by-term bound loses.
    """
    m, R, S = mk
    K = m.size
    x = np.asarray(a, dtype=float)
    ok = x > 1.05 * R
    x = np.where(ok, x, 2.0 * R + 1.0)
    k = np.arange(K)[None, :]
    p = m[None, :] / x[:, None] ** (k + 1)
    e = x - R
    q = S * (R / x) ** K
    b0 = p.sum(1) + q / e
    b1 = (p * (k + 1)).sum(1) / x + q * (K / (x * e) + 1.0 / e**2)
    b2 = (p * (k + 1) * (k + 2)).sum(1) / x**2 + q * (
        K * (K + 1) / (x**2 * e) + 2 * K / (x * e**2) + 2.0 / e**3
    )
    inf = np.full(x.shape, np.inf)
    return np.where(ok, b0, inf), np.where(ok, b1, inf), np.where(ok, b2, inf)


def interval_bounds(pl: PreparedLoop, a: np.ndarray, b: np.ndarray, absr: np.ndarray, mk=None):
    """Bounds (M0, M1, M2) on |L|, |dL/dω|, |d²L/dω²| over each interval (modal path), plus the
    term-by-term sums Σ|rᵢ|/δᵢ and its ω-derivative bound used for error allowances."""
    m0, g1, g2, s1 = rational_bounds(pl, a, b, absr, mk)
    tau = pl.delay
    m1 = g1 + tau * m0
    m2 = g2 + 2.0 * tau * g1 + tau**2 * m0
    return m0, m1, m2, s1, g1


def rational_bounds(pl: PreparedLoop, a: np.ndarray, b: np.ndarray, absr: np.ndarray, mk=None):
    """Bounds (G0, G1, G2) on |G|, |dG/dω|, |d²G/dω²| of the delay-free part G over each
    interval (modal path), and the term-by-term sum Σ|rᵢ|/δᵢ; each shape (k,)."""
    k = a.size
    s1, s2, s3 = np.empty(k), np.empty(k), np.empty(k)
    n = max(pl.nstates, 1)
    step = max(1, _CHUNK // n)
    for lo in range(0, k, step):
        sl = slice(lo, lo + step)
        with np.errstate(divide="ignore"):
            inv = 1.0 / _distances(pl, a[sl], b[sl])
        s1[sl] = inv @ absr
        inv2 = inv * inv
        s2[sl] = inv2 @ absr
        s3[sl] = (inv2 * inv) @ absr
    m0 = abs(pl.d) + s1
    if pl.dt is None:
        g1, g2 = s2, 2.0 * s3
        if mk is not None:
            b0, b1, b2 = markov_bounds(mk, a)
            m0 = np.minimum(m0, abs(pl.d) + b0)
            g1, g2 = np.minimum(g1, b1), np.minimum(g2, b2)
    else:
        g1, g2 = pl.dt * s2, pl.dt**2 * (s2 + 2.0 * s3)
    return m0, g1, g2, s1
