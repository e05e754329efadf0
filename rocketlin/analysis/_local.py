"""Fast exact L(jω) on narrow frequency windows: near poles summed, far poles interpolated.

The classification (:mod:`rocketlin.analysis.classify`) evaluates L many times on narrow windows
around each mode (peak, valleys, lobe edges and arcs). On the modal path
``G(jω) = d + Σᵢ rᵢ/(jω − λᵢ)``; for a window [a, b] (centre c, half-width h) the poles split into
the *near* ones, |λ − jc| < R·h, summed exactly at every point, and the *far* ones, whose sum
F(ω) is analytic inside the Bernstein ellipse of [a, b] through the nearest far pole. With R = 3
that ellipse has parameter ρ ≥ 3 + √8 ≈ 5.8, so the Chebyshev interpolant of degree
``_DEGREE`` on [a, b] has error ≲ ρ^−K·max|F| on the ellipse, i.e. far below the rounding of the
direct sum, ε·Σ|rᵢ|/|jω − λᵢ| (Trefethen, *Approximation Theory and Approximation Practice*,
2013, Thm 8.2). Each interpolant is checked a posteriori against the direct far sum at test
points between the nodes; a window that fails the check is evaluated directly. A window costs
K + 3 direct evaluations of the far sum once, then O(near + K) per point instead of O(n).

Only continuous loops on the modal path with a conjugate pair form use it; any other loop is
evaluated directly (identical to :meth:`PreparedLoop.response`). :class:`WindowBatch` also
serves continuous loops on the Schur path (a nearly defective eigenvalue, e.g. the rigid double
integrator of a vehicle in vacuum, makes the residue form of the whole loop inaccurate, not that
of the other poles): there the near poles' residues come from the loop's eigenvectors (only
poles with condition number ‖vᵢ‖‖wᵢ‖ ≤ ``_NEAR_KAPPA``; a window with a worse one near it is
evaluated directly) and the far field F = G − d − (near terms) is sampled at the nodes by the
exact Schur evaluation. Those samples carry the rounding of G and of the near terms, so the
check there is against ``_CHECK_TOL`` × max(|F| + |near terms|) over the window: such a window is
exact to ~1e-13 of the size of the loop's parts, not to the last bit of the direct evaluation.
"""

from __future__ import annotations

import numpy as np
from numpy.polynomial import chebyshev as _cheb

from ..errors import AnalysisError
from .response import PreparedLoop, _add_pair_form, _conjugate_pairs

__all__ = ["LocalResponse"]

_NEAR = 3.0  # poles within this many half-widths of the window centre are summed exactly
_DEGREE = 24  # Chebyshev degree of the far-field interpolant
_MIN_POINTS = 48  # fewer points than this: a window is not worth an interpolant of its own
_CHECK = np.array([-0.9731, -0.4517, 0.1203, 0.6389, 0.9877])  # test points (between nodes)
_CHECK_TOL = 1e-13  # accepted interpolation error relative to Σ|rᵢ|/|jω − λᵢ| of the far poles
_CACHE = 6  # windows kept (most recent first)
_DIRECT_WORK = 15_000  # points × states up to which WindowBatch sums residues directly
_NEAR_KAPPA = 1e4  # largest eigenvalue condition number of a near pole on the Schur path
_NODES = np.cos(np.pi * (np.arange(_DEGREE + 1) + 0.5) / (_DEGREE + 1))  # Chebyshev, 1st kind
_TO_COEF = _cheb.chebvander(_NODES, _DEGREE).T * (2.0 / _NODES.size)  # values → coefficients
_TO_COEF[0] *= 0.5
_AT_CHECK = _cheb.chebvander(_CHECK, _DEGREE)  # coefficients → values at the test points
_T = np.concatenate([_NODES, _CHECK])


class _Window:
    """Near/far split of one window [a, b] (module docstring)."""

    __slots__ = ("a", "b", "c", "h", "near", "coef")

    def __init__(self, a, b, c, h, near, coef):
        self.a, self.b, self.c, self.h, self.near, self.coef = a, b, c, h, near, coef


class LocalResponse:
    """Callable ω ↦ L(jω) for one prepared loop, exact to rounding, fast on narrow windows.

    Parameters
    ----------
    pl : PreparedLoop
        The loop; windows are used only for continuous loops on the modal path (module
        docstring), any other loop is evaluated directly.

    Notes
    -----
    A call with at least ``_MIN_POINTS`` frequencies builds an interpolant on its range
    [min ω, max ω]; any later call whose frequencies all lie in a recent window reuses it.
    Holds a small cache: one instance per analysis, not shared between threads.
    """

    def __init__(self, pl: PreparedLoop):
        self.pl = pl
        self._pairs = pl._pairs if (pl.dt is None and pl.path == "modal") else None
        self._windows: list[_Window | tuple[float, float]] = []

    def __call__(self, omega) -> np.ndarray:
        w = np.atleast_1d(np.asarray(omega, dtype=float)).ravel()
        if self._pairs is None or w.size * self.pl.nstates <= _DIRECT_WORK:
            return self.pl.response(w)  # (few points of a small loop: the plain sum is cheaper)
        if not np.all(np.isfinite(w)):
            raise AnalysisError("frequencies omega must be finite (rad/s)")
        a, b = float(w.min()), float(w.max())
        win = self._find(a, b)
        if win is None and w.size >= _MIN_POINTS and b > a:
            win = self._build(a, b)
        if not isinstance(win, _Window):
            return self.pl.response(w)
        return self._evaluate(win, w)

    # ------------------------------------------------------------------ windows
    def _find(self, a: float, b: float):
        for k, win in enumerate(self._windows):
            lo, hi = (win.a, win.b) if isinstance(win, _Window) else win
            if lo <= a and b <= hi:
                if k:
                    self._windows.insert(0, self._windows.pop(k))
                return win
        return None

    def _remember(self, win) -> None:
        self._windows.insert(0, win)
        del self._windows[_CACHE:]

    def _build(self, a: float, b: float):
        ls, rs, lu, alpha, beta, p = self._pairs
        c, h = 0.5 * (a + b), 0.5 * (b - a)
        radius = _NEAR * h
        near_s = np.abs(ls - 1j * c) < radius
        near_u = np.abs(lu - 1j * c) < radius
        far = (ls[~near_s], rs[~near_s], lu[~near_u], alpha[~near_u], beta[~near_u], p[~near_u])
        near = (ls[near_s], rs[near_s], lu[near_u], alpha[near_u], beta[near_u], p[near_u])
        if far[0].size + far[2].size == 0:
            self._remember((a, b))  # nothing far: direct evaluation is as cheap
            return None
        k = _NODES.size
        x = 1j * (c + h * _T)
        f = np.zeros(_T.size, dtype=complex)
        _add_pair_form(far, x, f, None)
        coef = _TO_COEF @ f[:k]
        approx = _AT_CHECK @ coef
        xc = x[k:, None]
        scale = np.abs(far[1])[None, :] / np.abs(xc - far[0][None, :])
        pair = np.abs(far[3][None, :] * xc - far[4][None, :]) / np.abs(
            (xc - far[2][None, :]) * (xc - np.conj(far[2])[None, :])
        )
        size = scale.sum(axis=1) + pair.sum(axis=1)
        if not np.all(np.abs(approx - f[k:]) <= _CHECK_TOL * size):
            self._remember((a, b))
            return None
        win = _Window(a, b, c, h, near, coef)
        self._remember(win)
        return win

    def _evaluate(self, win: _Window, w: np.ndarray) -> np.ndarray:
        pl = self.pl
        g = _chebyshev_sum((w - win.c) / win.h, win.coef) + pl.d
        x = 1j * w
        _add_pair_form(win.near, x, g, None)
        return g * np.exp(-1j * w * pl.delay) if pl.delay else g


_ORDERS = np.arange(_DEGREE + 1, dtype=float)


def _chebyshev_sum(t: np.ndarray, coef: np.ndarray) -> np.ndarray:
    """Σₖ coefₖ Tₖ(t) for real t in [−1, 1] (Tₖ(cos θ) = cos kθ; one real matrix product)."""
    theta = np.arccos(np.clip(t, -1.0, 1.0))
    parts = np.cos(theta[:, None] * _ORDERS[None, :]) @ np.stack([coef.real, coef.imag], axis=1)
    return parts[:, 0] + 1j * parts[:, 1]


class WindowBatch:
    """L(jω) on M windows at once: row i of every call lies in [aᵢ, bᵢ] (module docstring).

    Parameters
    ----------
    pl : PreparedLoop
    a, b : ndarray of float, shape (M,)
        Window edges in rad/s (aᵢ ≤ bᵢ).

    Calling it with frequencies of shape (M, m) (row i inside window i) returns L there, shape
    (M, m). Windows are interpolated on continuous loops (modal path; Schur path: module
    docstring); rows whose interpolant fails its check, and every row of a discrete loop, are
    evaluated directly.
    """

    def __init__(self, pl: PreparedLoop, a: np.ndarray, b: np.ndarray):
        self.pl = pl
        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
        self.c, self.h = 0.5 * (a + b), 0.5 * (b - a)
        m = a.size
        self.ok = np.zeros(m, dtype=bool)
        if pl.dt is not None or m == 0:
            return
        if pl.path == "schur":
            self._init_schur(pl)
            return
        pairs = pl._pairs if pl.path == "modal" else None
        if pairs is None:
            return
        ls, rs, lu, alpha, beta, p = pairs
        c, h = self.c, self.h
        radius = (_NEAR * h)[:, None]
        near_s = np.abs(ls[None, :] - 1j * c[:, None]) < radius  # (M, S)
        near_u = np.abs(lu[None, :] - 1j * c[:, None]) < radius  # (M, P)
        x = 1j * (c[:, None] + h[:, None] * _T[None, :])  # (M, K + 5)
        f = np.zeros(x.shape, dtype=complex)
        size = np.zeros(x.shape)
        with np.errstate(all="ignore"):
            if ls.size:
                inv = np.reciprocal(x[:, :, None] - ls[None, None, :])
                rf = np.where(near_s, 0.0, rs[None, :])
                f += np.einsum("mks,ms->mk", inv, rf)
                size += np.einsum("mks,ms->mk", np.abs(inv), np.abs(rf))
            if lu.size:
                iq = np.reciprocal((x[:, :, None] - lu) * (x[:, :, None] - np.conj(lu)))
                af = np.where(near_u, 0.0, alpha[None, :])
                bf = np.where(near_u, 0.0, beta[None, :])
                f += x * np.einsum("mkp,mp->mk", iq, af) - np.einsum("mkp,mp->mk", iq, bf)
                aiq = np.abs(iq)
                size += np.einsum("mkp,mp->mk", aiq, np.abs(af)) * np.abs(x)
                size += np.einsum("mkp,mp->mk", aiq, np.abs(bf))
        k = _NODES.size
        coef = f[:, :k] @ _TO_COEF.T  # (M, K + 1)
        approx = coef @ _AT_CHECK.T
        err = np.abs(approx - f[:, k:])
        self.ok = np.all(np.isfinite(err), axis=1) & np.all(err <= _CHECK_TOL * size[:, k:], axis=1)
        self.ok &= h > 0
        self.coef = coef
        # near poles, padded to a common count with a zero-residue pole at s = −1
        self.near_s = _pad(near_s, ls, rs)
        self.near_u = _pad(near_u, lu, alpha, beta)

    def _init_schur(self, pl: PreparedLoop) -> None:
        """Windows of a loop on the Schur path (module docstring): the near poles' residues
        from the eigenvectors, the far field F = G − d − (near terms) sampled exactly by the
        Schur evaluation at the nodes. A window with an ill-conditioned pole (condition number
        above ``_NEAR_KAPPA``: the split defective eigenvalue that sent the loop to the Schur
        path) among its near poles is evaluated directly."""
        form = _near_form(pl)
        if form is None:
            return
        (ls, rs, lu, alpha, beta), bad = form
        c, h = self.c, self.h
        radius = (_NEAR * h)[:, None]
        near_s = np.abs(ls[None, :] - 1j * c[:, None]) < radius  # (M, S)
        near_u = np.abs(lu[None, :] - 1j * c[:, None]) < radius  # (M, P)
        near_bad = np.any(np.abs(bad[None, :] - 1j * c[:, None]) < radius, axis=1)
        x = 1j * (c[:, None] + h[:, None] * _T[None, :])  # (M, K + 5)
        g = pl.rational(x.ravel()).reshape(x.shape) - pl.d
        near = np.zeros(x.shape, dtype=complex)
        with np.errstate(all="ignore"):
            if ls.size:
                inv = np.reciprocal(x[:, :, None] - ls[None, None, :])
                near += np.einsum("mks,ms->mk", inv, np.where(near_s, rs[None, :], 0.0))
            if lu.size:
                iq = np.reciprocal((x[:, :, None] - lu) * (x[:, :, None] - np.conj(lu)))
                an = np.where(near_u, alpha[None, :], 0.0)
                bn = np.where(near_u, beta[None, :], 0.0)
                near += x * np.einsum("mkp,mp->mk", iq, an) - np.einsum("mkp,mp->mk", iq, bn)
            f = g - near
            # F is G less the near terms: its samples carry the rounding of both
            size = np.max(np.abs(f) + np.abs(near), axis=1, keepdims=True)
        k = _NODES.size
        coef = f[:, :k] @ _TO_COEF.T  # (M, K + 1)
        err = np.abs(coef @ _AT_CHECK.T - f[:, k:])
        self.ok = np.all(np.isfinite(err), axis=1) & np.all(err <= _CHECK_TOL * size, axis=1)
        self.ok &= (h > 0) & ~near_bad & np.all(np.isfinite(f), axis=1)
        self.coef = coef
        self.near_s = _pad(near_s, ls, rs)
        self.near_u = _pad(near_u, lu, alpha, beta)

    def __call__(self, omega: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
        """L at ``omega`` (M, m), row i inside window i; or (len(rows), m) for those rows."""
        pl = self.pl
        w = np.asarray(omega, dtype=float)
        sel = np.arange(self.c.size) if rows is None else np.asarray(rows, dtype=int)
        if w.ndim != 2 or w.shape[0] != sel.size:
            raise AnalysisError(f"expected frequencies of shape ({sel.size}, m); got {w.shape}")
        if pl.path == "modal" and w.size * pl.nstates <= _DIRECT_WORK:
            # a few points of a small loop: the residue sum costs less than the recurrence
            return pl.response(w.ravel()).reshape(w.shape)
        out = np.empty(w.shape, dtype=complex)
        good = self.ok[sel]
        bad = ~good
        if np.any(bad):
            out[bad] = pl.response(w[bad].ravel()).reshape(w[bad].shape)
        if not np.any(good):
            return out
        if not np.all(np.isfinite(w)):
            raise AnalysisError("frequencies omega must be finite (rad/s)")
        ok = sel[good]
        wk = w[good]
        t = (wk - self.c[ok, None]) / self.h[ok, None]
        coef = self.coef[ok]
        g = _clenshaw_rows(t, coef)
        g += pl.d
        x = 1j * wk
        ls, rs = self.near_s
        if ls.shape[1]:
            inv = np.reciprocal(x[:, :, None] - ls[ok][:, None, :])
            g += (inv @ rs[ok][:, :, None])[:, :, 0]
        lu, alpha, beta = self.near_u
        if lu.shape[1]:
            lu_k = lu[ok][:, None, :]
            iq = np.reciprocal((x[:, :, None] - lu_k) * (x[:, :, None] - np.conj(lu_k)))
            ab = np.stack([alpha[ok], beta[ok]], axis=2).astype(complex)  # (M', p, 2)
            s_ab = iq @ ab
            g += x * s_ab[:, :, 0] - s_ab[:, :, 1]
        if pl.delay:
            g = g * np.exp(-1j * wk * pl.delay)
        out[good] = g
        return out


def _near_form(pl: PreparedLoop):
    """((λ real, r, λ upper, α, β) of the pair form, poles not to be summed near) for a loop on
    the Schur path, from its eigenvectors; None when the poles do not pair up exactly.

    Residues rᵢ = (c vᵢ)(wᵢ b) with W = V⁻¹; a pole whose condition number ‖vᵢ‖‖wᵢ‖ exceeds
    ``_NEAR_KAPPA`` has an inaccurate residue and is returned in the second item instead.
    """
    lam, V, W = pl.eigenvectors
    if lam.size == 0:
        return None
    res = (np.asarray(pl.c) @ V) * (W @ np.asarray(pl.b))
    kappa = np.linalg.norm(V, axis=0) * np.linalg.norm(W, axis=1)
    bad = ~(kappa <= _NEAR_KAPPA)
    keep = ~bad
    # a conjugate pair is dropped or kept as a whole (its members' κ agree to rounding)
    up = np.flatnonzero(keep & (lam.imag > 0))
    partner = np.array([np.argmin(np.abs(lam - np.conj(lam[i]))) for i in up], dtype=int)
    keep[partner[bad[partner]]] = False
    keep[up[bad[partner]]] = False
    pairs = _conjugate_pairs(lam[keep], res[keep])
    if pairs is None:
        return None
    ls, rs, lu, alpha, beta, _ = pairs
    return (ls, rs, lu, alpha, beta), lam[~keep]


def _clenshaw_rows(t: np.ndarray, coef: np.ndarray) -> np.ndarray:
    """Σₖ coef[i, k] Tₖ(t[i, j]) for real t (M, m) and complex coef (M, K + 1): Clenshaw's
    recurrence, in place on three work arrays (the same operations, in the same order, as the
    textbook form ``b₁, b₂ = 2t·b₁ − b₂ + cⱼ, b₁``)."""
    t2 = 2.0 * t
    b1 = np.empty(t.shape, dtype=complex)
    b1[...] = coef[:, -1:]
    b2 = np.zeros(t.shape, dtype=complex)
    tmp = np.empty(t.shape, dtype=complex)
    for j in range(coef.shape[1] - 2, 0, -1):
        np.multiply(t2, b1, out=tmp)
        tmp -= b2
        tmp += coef[:, j : j + 1]
        b1, b2, tmp = tmp, b1, b2
    np.multiply(t, b1, out=tmp)
    tmp -= b2
    tmp += coef[:, :1]
    return tmp


def _pad(mask: np.ndarray, lam: np.ndarray, *coefs: np.ndarray):
    """Per-row selections of (λ, coefficients…) where ``mask`` (M, n), padded with (−1, 0…)."""
    m = mask.shape[0]
    width = int(mask.sum(axis=1).max(initial=0))
    lam_p = np.full((m, width), -1.0 + 0j)
    out = [np.zeros((m, width), dtype=np.result_type(cf, float)) for cf in coefs]
    if width:
        rows, cols = np.nonzero(mask)
        slot = np.arange(rows.size) - np.searchsorted(rows, rows)
        lam_p[rows, slot] = lam[cols]
        for o, cf in zip(out, coefs, strict=True):
            o[rows, slot] = cf[cols]
    return (lam_p, *out)
