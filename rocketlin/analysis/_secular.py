"""Closed-loop poles of a SISO modal loop from its secular equation, with proven inclusion discs.

On the modal path the open loop is G(x) = d + Σᵢ rᵢ/(x − λᵢ). Closing u = −y is a rank-one
update of the diagonal modal form, A_cl = diag(λ) − u vᵀ/(1 + d) with uᵢvᵢ = rᵢ, so (matrix
determinant lemma) the closed-loop poles are the zeros of

    F(x) = Φ(x) · f(x),   f(x) = h(x) + d + Σᵢ rᵢ/(x − λᵢ),   Φ(x) = Πᵢ (x − λᵢ) · P(x),

the secular equation of divide-and-conquer eigensolvers (Golub 1973; Bini & Robol 2014 solve it
by the Aberth iteration, as done here). h = 1 and P = 1 without delay; a continuous delay
replaced by q cascaded [p/p] Padé sections N(st)/D(st) (t = τ/q) gives h = (D/N)^q and
P = N^q, so that F = D^q·Πᵢ(x − λᵢ) + N^q·Πᵢ(x − λᵢ)·G, the characteristic polynomial of the
series closed loop. F is a polynomial of degree n (+ pq); each Aberth step costs O(n²) for all
roots together, instead of the O(n³) dense eigenvalue solve.

Deflation (as in divide and conquer): poles repeated exactly keep all copies but one as
closed-loop poles (a rank-one update moves one root of each multiple eigenvalue) and their
residues are summed; a pole whose first-order root shift |rₖ/f₋ₖ(λₖ)| is below working
precision (a mode hidden from the loop) is itself a closed-loop pole.

Proof of the count. With zₖ the computed roots, a the leading coefficient of F and the
Weierstrass corrections Wₖ = F(zₖ)/(a·Π_{j≠k}(zₖ − zⱼ)), the discs D(zₖ, m·|Wₖ|) (m = degree)
contain all zeros of F, and each connected component of their union made of c discs contains
exactly c zeros (Braess & Hadeler 1973; Carstensen 1991). |F(zₖ)| is bounded above by its
computed value plus a rounding allowance, which only enlarges the discs. A component that lies
entirely on one side of the stability boundary counts its zeros there; when any component
touches the boundary band (or the iteration does not converge) the caller falls back to the
dense eigenvalue solve. When every disc lies strictly on one side of the band, no component can
straddle it (two overlapping discs share a point), so the number of zeros beyond the boundary is
the number of discs there.

References: G. H. Golub, "Some modified matrix eigenvalue problems", SIAM Review 15 (1973);
D. A. Bini and L. Robol, "Solving secular and polynomial equations: a multiprecision algorithm",
J. Comput. Appl. Math. 272 (2014); D. Braess and K. P. Hadeler, "Simultaneous inclusion of the
zeros of a polynomial", Numer. Math. 21 (1973); C. Carstensen, "Inclusion of the roots of a
polynomial based on Gerschgorin's theorem", Numer. Math. 59 (1991).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_EPS = np.finfo(float).eps
_MAX_ITER = 200
_EVAL_TOL = 1e-13  # relative rounding allowance of the secular function f
_CHUNK = 1_000_000  # complex entries per (roots × poles) work array


@dataclass(frozen=True)
class SecularRoots:
    """Zeros of F with inclusion discs (private).

    Attributes
    ----------
    roots : ndarray of complex, shape (m,)
    radii : ndarray of float, shape (m,)
        Radius of each root's inclusion disc (0 for a deflated root).
    iterations : int
        Aberth steps taken.
    """

    roots: np.ndarray
    radii: np.ndarray
    iterations: int


@dataclass(frozen=True)
class _Pade:
    """h = (D(xt)/N(xt))^q and P = N_m(x)^q (N_m: N(xt) made monic in x)."""

    den: np.ndarray  # coefficients of D(y), highest power first
    num: np.ndarray  # coefficients of N(y) = D(−y), highest power first
    t: float
    q: int

    def parts(self, x):
        """h(x), h'(x)/h(x), P'(x)/P(x) and log|P(x)|."""
        y = x * self.t
        dn, nn = np.polyval(self.den, y), np.polyval(self.num, y)
        ddn = np.polyval(np.polyder(self.den), y) * self.t
        dnn = np.polyval(np.polyder(self.num), y) * self.t
        h = (dn / nn) ** self.q
        lead = abs(self.num[0]) * self.t ** (self.num.size - 1)
        return (
            h,
            self.q * (ddn / dn - dnn / nn),
            self.q * dnn / nn,
            self.q * np.log(np.abs(nn) / lead),
        )


def secular_roots(
    poles: np.ndarray,
    residues: np.ndarray,
    d: float,
    *,
    pade: tuple[np.ndarray, float, int] | None = None,
) -> SecularRoots | None:
    """Zeros of F (module docstring) for G = d + Σ rᵢ/(x − λᵢ), or None when not proven.

    Parameters
    ----------
    poles, residues : ndarray of complex, shape (n,)
        Modal form of the open loop (rad/s, or z-plane).
    d : float
        Feedthrough (1 + d ≠ 0).
    pade : (coefficients c of D(y) = Σ cₖ yᵏ, lowest power first; t = τ/q in s; q), optional
        The delay's Padé cascade, for a continuous loop with a delay.

    Returns
    -------
    SecularRoots or None
        None when the iteration did not converge or the inclusion discs are not finite.
    """
    lam = np.asarray(poles, dtype=complex)
    res = np.asarray(residues, dtype=complex)
    c = 1.0 + float(d)
    if c == 0 or not (np.all(np.isfinite(lam)) and np.all(np.isfinite(res))):
        return None
    pd = None
    if pade is not None:
        coef, t, q = pade
        den = np.asarray(coef, dtype=float)[::-1]
        num = den * (-1.0) ** np.arange(den.size - 1, -1, -1)
        pd = _Pade(den, num, float(t), int(q))
    # ---- deflation: exact repeats, then hidden modes
    fixed = []
    uniq, inv_idx = np.unique(lam, return_inverse=True)
    if uniq.size < lam.size:
        summed = np.zeros(uniq.size, dtype=complex)
        np.add.at(summed, inv_idx.ravel(), res)
        counts = np.bincount(inv_idx.ravel(), minlength=uniq.size)
        for u, k in zip(uniq, counts, strict=True):
            fixed.extend([u] * (int(k) - 1))
        lam, res = uniq, summed
    nonzero = res != 0
    fixed.extend(lam[~nonzero].tolist())
    lam, res = lam[nonzero], res[nonzero]
    start = _start_points(lam, res, c - 1.0, pd)
    if start is None:
        return None
    x0, hidden = start
    fixed.extend(lam[hidden].tolist())
    lam, res, x0 = lam[~hidden], res[~hidden], x0[~hidden]
    if pd is not None:
        mu = np.roots(pd.den) / pd.t
        ang = np.exp(2j * np.pi * (np.arange(pd.q) + 0.25) / max(pd.q, 1))
        rad = 1e-3 * np.abs(mu).min()
        x0 = np.concatenate([x0, (mu[:, None] + rad * ang[None, :]).ravel()])
    x, iters = _aberth(x0, lam, res, c - 1.0, pd)
    if x is None:
        return None
    radii = _inclusion_radii(x, lam, res, c - 1.0, pd)
    if radii is None:
        return None
    fixed = np.asarray(fixed, dtype=complex)
    roots = np.concatenate([x, fixed])
    radii = np.concatenate([radii, np.zeros(fixed.size)])
    return SecularRoots(roots, radii, iters)


# --------------------------------------------------------------------- the secular function
def _terms(x, lam, res, d, pd):
    """f(x), f'(x)/f(x) and Φ'(x)/Φ(x), each shape (m,)."""
    f = np.empty(x.shape, complex)
    df = np.empty(x.shape, complex)
    sp = np.empty(x.shape, complex)
    step = max(1, _CHUNK // max(lam.size, 1))
    for lo in range(0, x.size, step):
        sl = slice(lo, lo + step)
        inv = np.reciprocal(x[sl, None] - lam[None, :])
        f[sl] = inv @ res
        df[sl] = -((inv * inv) @ res)
        sp[sl] = inv.sum(axis=1)
    if pd is None:
        f += 1.0 + d
        return f, df / f, sp
    h, dlh, dlp, _ = pd.parts(x)
    f += h + d
    df += h * dlh
    return f, df / f, sp + dlp


def _start_points(lam, res, d, pd):
    """First-order roots λₖ − rₖ/f₋ₖ(λₖ) and the hidden-mode mask (shift below precision)."""
    n = lam.size
    if n == 0:
        return np.zeros(0, complex), np.zeros(0, bool)
    rest = np.empty(n, complex)
    step = max(1, _CHUNK // n)
    for lo in range(0, n, step):
        sl = slice(lo, lo + step)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = np.reciprocal(lam[sl, None] - lam[None, :])
        inv[np.arange(inv.shape[0]), np.arange(lo, lo + inv.shape[0])] = 0.0
        rest[sl] = inv @ res
    if pd is None:
        rest += 1.0 + d
    else:
        rest += pd.parts(lam)[0] + d
    with np.errstate(divide="ignore", invalid="ignore"):
        shift = -res / rest
    scale = np.maximum(np.abs(lam), np.abs(lam).max() * 1e-12 + 1e-300)
    hidden = np.isfinite(shift) & (np.abs(shift) <= 4 * _EPS * scale)
    bad = ~np.isfinite(shift) | (np.abs(shift) > 0.5 * _spacing(lam))
    # far moves: start on a small circle around the pole instead (Aberth separates them)
    shift = np.where(bad, 1e-3 * scale * np.exp(1j * (np.arange(n) + 0.5)), shift)
    return lam + shift, hidden


def _spacing(lam):
    """Distance from each pole to its nearest other pole (inf for a single pole)."""
    n = lam.size
    if n < 2:
        return np.full(n, np.inf)
    out = np.empty(n)
    step = max(1, _CHUNK // n)
    for lo in range(0, n, step):
        sl = slice(lo, lo + step)
        dist = np.abs(lam[sl, None] - lam[None, :])
        dist[np.arange(dist.shape[0]), np.arange(lo, lo + dist.shape[0])] = np.inf
        out[sl] = dist.min(axis=1)
    return out


def _aberth(x, lam, res, d, pd):
    """Aberth–Ehrlich iteration for the zeros of F = Φ·f from starting points x."""
    x = x.copy()
    m = x.size
    if m == 0:
        return x, 0
    active = np.ones(m, bool)
    last = np.full(m, np.inf)
    for it in range(1, _MAX_ITER + 1):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            return x, it - 1
        xi = x[idx]
        with np.errstate(all="ignore"):
            _, dlf, dlphi = _terms(xi, lam, res, d, pd)
            newton = 1.0 / (dlf + dlphi)
            rep = np.empty(idx.size, complex)
            step = max(1, _CHUNK // m)
            for lo in range(0, idx.size, step):
                sl = slice(lo, lo + step)
                diff = xi[sl, None] - x[None, :]
                diff[np.arange(diff.shape[0]), idx[sl]] = np.inf
                rep[sl] = np.reciprocal(diff).sum(axis=1)
            corr = newton / (1.0 - newton * rep)
        corr = np.where(np.isfinite(corr), corr, 0.0)
        x[idx] = xi - corr
        size = np.abs(corr)
        scale = np.maximum(np.abs(x[idx]), 1e-300)
        # done at full precision, or stalled at the rounding floor of f (the inclusion discs,
        # not this test, prove where the roots are)
        small = (size <= 4 * _EPS * scale) | ((size <= 1e-11 * scale) & (size >= 0.5 * last[idx]))
        last[idx] = size
        if not np.all(np.isfinite(x)):
            return None, it
        active[idx[small]] = False
    return (x, _MAX_ITER) if not np.any(active) else (None, _MAX_ITER)


def _inclusion_radii(x, lam, res, d, pd):
    """Radii m·|Wₖ| (module docstring), |F(zₖ)| enlarged by its rounding allowance.

    The roots are in the order of their starting points (the first n beside the poles λ, then
    the Padé ones), so Πᵢ|zₖ − λᵢ| / Π_{j≠k}|zₖ − zⱼ| is taken as one product of ratios
    |zₖ − λᵢ|/|zₖ − zᵢ| close to 1 (no overflow for any n), times the leftover factors."""
    m, n = x.size, lam.size
    if m == 0:
        return np.zeros(0)
    out = np.empty(m)
    step = max(1, _CHUNK // max(m, 1))
    c = 1.0 + d
    for lo in range(0, m, step):
        sl = slice(lo, lo + step)
        xs = x[sl]
        rows = np.arange(xs.size)
        with np.errstate(divide="ignore", invalid="ignore"):
            dl = xs[:, None] - lam[None, :]
            inv = np.reciprocal(dl)
            f = inv @ res
            allow = _EVAL_TOL * (np.abs(inv) @ np.abs(res))
            if pd is None:
                f += c
                allow += _EVAL_TOL * abs(c)
                logp = 0.0
            else:
                h, _, _, logp = pd.parts(xs)
                f += h + d
                allow += _EVAL_TOL * (np.abs(h) + abs(d))
            dz = xs[:, None] - x[None, :]
            dz[rows, rows + lo] = 1.0
            ratio = np.ones((xs.size, m))
            ratio[:, :n] = np.abs(dl / dz[:, :n])
            ratio[:, n:] = 1.0 / np.abs(dz[:, n:])
            # the pole paired with the root itself: |zₖ − λₖ| (dz there is the 1 put above)
            prod = np.prod(ratio, axis=1)
            if not np.all(np.isfinite(prod) & (prod > 0)):
                prod = np.exp(np.log(ratio).sum(axis=1))
            out[sl] = (np.abs(f) + allow) * prod * np.exp(logp) / abs(c)
    radii = m * out * (1 + 1e-10)
    return radii if np.all(np.isfinite(radii)) else None
