"""Vectorised safeguarded Newton iteration for roots bracketed by a sign change.

Each root keeps its bracket [a, b]; a Newton step that leaves the bracket, or fails to halve |f|,
is replaced by bisection, so every root converges (at worst linearly, normally quadratically).
All brackets advance together: one response evaluation per iteration for all of them.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

FunAndDerivative = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


def refine_roots(
    fun: FunAndDerivative,
    a: np.ndarray,
    b: np.ndarray,
    fa: np.ndarray,
    fb: np.ndarray,
    *,
    rtol: float = 1e-13,
    maxiter: int = 100,
) -> tuple[np.ndarray, np.ndarray]:
    """Roots of ``fun`` inside brackets [a, b] with ``fa·fb ≤ 0``.

    Returns
    -------
    roots : ndarray, shape (k,)
    converged : ndarray of bool, shape (k,)
        True where the bracket width or the last step fell below ``rtol·|root|``.
    """
    a = np.array(a, dtype=float)
    b = np.array(b, dtype=float)
    fa = np.array(fa, dtype=float)
    fb = np.array(fb, dtype=float)
    k = a.size
    if k == 0:
        return np.zeros(0), np.zeros(0, dtype=bool)
    with np.errstate(divide="ignore", invalid="ignore"):
        x = a - fa * (b - a) / (fb - fa)
    w = b - a
    bad = ~np.isfinite(x) | (x <= a + 0.01 * w) | (x >= b - 0.01 * w)
    x = np.where(bad, 0.5 * (a + b), x)
    x = np.where(fa == 0, a, np.where(fb == 0, b, x))
    done = (fa == 0) | (fb == 0)
    fprev = np.full(k, np.inf)
    for _ in range(maxiter):
        act = np.flatnonzero(~done)
        if act.size == 0:
            break
        f, df = fun(x[act])
        f = np.asarray(f, dtype=float)
        df = np.asarray(df, dtype=float)
        zero = f == 0
        left = np.sign(f) == np.sign(fa[act])
        a[act] = np.where(left, x[act], a[act])
        fa[act] = np.where(left, f, fa[act])
        b[act] = np.where(left, b[act], x[act])
        fb[act] = np.where(left, fb[act], f)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = f / df
        xn = x[act] - step
        aa, bb = a[act], b[act]
        bisect = ~np.isfinite(xn) | (xn <= aa) | (xn >= bb) | (np.abs(f) > 0.5 * fprev[act])
        xn = np.where(bisect, 0.5 * (aa + bb), xn)
        tol = rtol * np.maximum(np.abs(xn), 1e-300)
        # converged: the bracket is closed, or the Newton correction itself is below the
        # tolerance (at the rounding floor |f| stops halving, so the safeguard would otherwise
        # bisect a bracket that Newton has already resolved down to 2·tol)
        newton = np.abs(step) <= tol  # False where df = 0 (step inf or nan)
        conv = zero | (np.abs(xn - x[act]) <= tol) | ((bb - aa) <= 2 * tol) | newton
        fprev[act] = np.abs(f)
        polish = np.clip(x[act] - np.where(newton, step, 0.0), aa, bb)
        x[act] = np.where(zero, x[act], np.where(newton, polish, xn))
        done[act] = conv
    return x, done
