"""Pole-aware frequency grids.

A logarithmic grid plus points clustered around every lightly damped pole: for a pole
λ = −ζω_n + jω_n√(1 − ζ²) the resonance has half-power width ≈ 2ζω_n, so points at
ω_n(1 ± kζ) for a handful of k resolve it whatever ζ is, while a plain log grid of fixed density
steps over resonances narrower than its spacing (docs/theory/margins.md, "known numerical traps").
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import AnalysisError

__all__ = ["frequency_grid", "DEFAULT_CLUSTER_OFFSETS"]

#: Multiples k of ζ at which points ω_n(1 ± kζ) are placed around each lightly damped pole.
DEFAULT_CLUSTER_OFFSETS: tuple[float, ...] = (0.0, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0)


def frequency_grid(
    poles,
    *,
    omega_min: float | None = None,
    omega_max: float | None = None,
    points_per_decade: float = 20.0,
    cluster_offsets: Sequence[float] = DEFAULT_CLUSTER_OFFSETS,
    damping_threshold: float = 0.3,
    dt: float | None = None,
    extra: Sequence[float] | None = None,
) -> np.ndarray:
    """A sorted log grid with points clustered at ω_n(1 ± kζ) around lightly damped poles.

    Parameters
    ----------
    poles : array_like of complex, or PreparedLoop
        Continuous-time poles in rad/s (a PreparedLoop supplies its ``s_poles``, and its
        ``dt``).
    omega_min, omega_max : float, optional
        Range in rad/s. Defaults: 1e-3 × the smallest non-zero pole magnitude (at most 1e-3) and
        10 × the largest (at least 10), capped at the Nyquist frequency π/Δt for discrete loops.
    points_per_decade : float
        Density of the logarithmic part, number of points per decade.
    cluster_offsets : sequence of float
        The multiples k ≥ 0 of ζ (module docstring).
    damping_threshold : float
        Poles with damping ratio ζ (dimensionless) below this get a cluster.
    dt : float, optional
        Sample time in s: the grid stops at π/Δt.
    extra : sequence of float, optional
        Further frequencies (rad/s) to include, e.g. a user grid.

    Returns
    -------
    ndarray, shape (m,)
        Strictly increasing positive frequencies in rad/s.
    """
    if hasattr(poles, "s_poles"):
        dt = poles.dt if dt is None else dt
        poles = poles.s_poles
    p = np.atleast_1d(np.asarray(poles, dtype=complex))
    if not np.all(np.isfinite(p)):
        raise AnalysisError("poles given to frequency_grid must be finite")
    mag = np.abs(p)
    nz = mag[mag > 0]
    lo = (
        omega_min
        if omega_min is not None
        else min(1e-3, 1e-3 * float(nz.min()))
        if nz.size
        else 1e-3
    )
    hi = omega_max if omega_max is not None else max(10.0, 10.0 * float(mag.max(initial=0.0)))
    if dt is not None:
        hi = min(hi, np.pi / dt)
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
        raise AnalysisError(
            f"frequency range must satisfy 0 < omega_min < omega_max; got [{lo}, {hi}]"
        )
    if points_per_decade <= 0:
        raise AnalysisError(f"points_per_decade must be > 0; got {points_per_decade}")
    count = max(2, int(np.ceil(np.log10(hi / lo) * points_per_decade)) + 1)
    parts = [np.geomspace(lo, hi, count)]
    osc = (p.imag > 0) & (mag > 0)
    zeta = -p.real[osc] / mag[osc]
    wn = mag[osc]
    light = np.abs(zeta) < damping_threshold
    if np.any(light):
        k = np.asarray(sorted(set(float(v) for v in cluster_offsets)), dtype=float)
        if np.any(k < 0):
            raise AnalysisError("cluster_offsets must be ≥ 0")
        k = np.concatenate([-k[::-1], k])
        z = np.maximum(np.abs(zeta[light]), 1e-9)
        parts.append((wn[light][:, None] * (1.0 + k[None, :] * z[:, None])).ravel())
        parts.append(p.imag[osc][light])
    if extra is not None:
        parts.append(np.asarray(extra, dtype=float).ravel())
    w = np.concatenate(parts)
    w = w[np.isfinite(w) & (w >= lo) & (w <= hi)]
    return _unique_sorted(w)


def _unique_sorted(w: np.ndarray, rtol: float = 1e-12) -> np.ndarray:
    w = np.sort(w)
    if w.size < 2:
        return w
    keep = np.concatenate([[True], np.diff(w) > rtol * w[1:]])
    return w[keep]
