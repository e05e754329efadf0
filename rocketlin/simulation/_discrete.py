"""Exact discretisation of a frozen linear model over one step, inputs linear in the step.

For ẋ = A x + B u(t) with u linear over [t_k, t_k + h] (a first-order, "triangle" hold between
the samples u_k and u_{k+1}), the augmented system [x; u; u̇] with u̇ = (u_{k+1} − u_k)/h
constant gives

    expm([[A, B, 0], [0, 0, I], [0, 0, 0]]·h) = [[Φ, Γ₁, Γ₂], [0, I, hI], [0, 0, I]],
    x_{k+1} = Φ x_k + (Γ₁ − Γ₂/h) u_k + (Γ₂/h) u_{k+1}

exactly (the triangle-hold equivalent; Franklin, Powell & Workman, *Digital Control of
Dynamic Systems*, 3rd ed., 1998, ch. 6). The model is frozen over the step; the simulation updates it
between steps (frozen-interval discretisation of the time-varying model).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

__all__ = ["foh_step"]


def foh_step(a: np.ndarray, b: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Φ, Γ₀, Γ₁) with x_{k+1} = Φ x_k + Γ₀ u_k + Γ₁ u_{k+1} (module docstring).

    Parameters
    ----------
    a : ndarray, shape (n, n)
    b : ndarray, shape (n, m)
    h : float
        Step, s (> 0).
    """
    n, m = b.shape
    big = np.zeros((n + 2 * m, n + 2 * m))
    big[:n, :n] = a
    big[:n, n : n + m] = b
    big[n : n + m, n + m :] = np.eye(m)
    e = scipy.linalg.expm(big * h)
    phi = e[:n, :n]
    g1 = e[:n, n : n + m]
    g2 = e[:n, n + m :] / h
    return phi, g1 - g2, g2
