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
evaluated directly (identical to :meth:`PreparedLoop.response`).
"""

from __future__ import annotations

import numpy as np
from numpy.polynomial import chebyshev as _cheb

from ..errors import AnalysisError
from .response import PreparedLoop, _add_pair_form

__all__ = ["LocalResponse"]

_NEAR = 3.0  # poles within this many half-widths of the window centre are summed exactly
_DEGREE = 24  # Chebyshev degree of the far-field interpolant
_MIN_POINTS = 48  # fewer points than this: a window is not worth an interpolant of its own
_CHECK = np.array([-0.9731, -0.4517, 0.1203, 0.6389, 0.9877])  # test points (between nodes)
_CHECK_TOL = 1e-13  # accepted interpolation error relative to Σ|rᵢ|/|jω − λᵢ| of the far poles
_CACHE = 6  # windows kept (most recent first)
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
        if self._pairs is None or w.size == 0:
            return self.pl.response(w)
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
    (M, m). Windows are interpolated only on the continuous modal path; rows whose interpolant
    fails its check, and every row of any other loop, are evaluated directly.
    """

    def __init__(self, pl: PreparedLoop, a: np.ndarray, b: np.ndarray):
        self.pl = pl
        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
        self.c, self.h = 0.5 * (a + b), 0.5 * (b - a)
        m = a.size
        self.ok = np.zeros(m, dtype=bool)
        pairs = pl._pairs if (pl.dt is None and pl.path == "modal") else None
        if pairs is None or m == 0:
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
                size += np.einsum("mkp,mp->mk", np.abs(iq), np.abs(af)) * np.abs(x)
                size += np.einsum("mkp,mp->mk", np.abs(iq), np.abs(bf))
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

    def __call__(self, omega: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
        """L at ``omega`` (M, m), row i inside window i; or (len(rows), m) for those rows."""
        pl = self.pl
        w = np.asarray(omega, dtype=float)
        sel = np.arange(self.c.size) if rows is None else np.asarray(rows, dtype=int)
        if w.ndim != 2 or w.shape[0] != sel.size:
            raise AnalysisError(f"expected frequencies of shape ({sel.size}, m); got {w.shape}")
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
        t2 = 2.0 * t
        b1 = np.broadcast_to(coef[:, -1:], t.shape).astype(complex)
        b2 = np.zeros(t.shape, dtype=complex)
        for j in range(coef.shape[1] - 2, 0, -1):  # Clenshaw's recurrence
            b1, b2 = t2 * b1 - b2 + coef[:, j : j + 1], b1
        g = t * b1 - b2 + coef[:, :1]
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
