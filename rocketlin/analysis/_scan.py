"""What the frequency scans share: the result type, the frequency-axis segments between poles
on the stability boundary and the indentations around them.

Two scans fill a :class:`Scan`: :func:`rocketlin.analysis._certified.certified_scan` (modal path,
proven brackets) and :func:`rocketlin.analysis._sampled.sampled_scan` (Schur path, dense
sampling). Both exclude tiny gaps around poles on the stability boundary (infinite gain) and close
them with small indentations into the unstable side (so those poles count as stable) for the
Nyquist count.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .response import PreparedLoop


@dataclass(frozen=True)
class Scan:
    """Result of a scan (private): brackets, samples and the half-contour argument change."""

    omega: np.ndarray  # sorted sample frequencies, rad/s
    values: np.ndarray  # L at omega
    gain_brackets: np.ndarray  # (k, 2)
    phase_brackets: np.ndarray  # (k, 2)
    winding_half: float  # arg change of 1 + L over the upper half contour, rad
    gaps: tuple[tuple[float, float], ...]  # excluded intervals around boundary poles
    omega_max: float
    certified: bool
    unresolved: tuple[tuple[float, float], ...]
    notes: tuple[str, ...]
    nyquist_resolved: bool = True  # no interval's share of the Nyquist winding is in doubt
    proven: bool = False  # True for the certified scan (bounds), False for the sampled one
    # final partition of the certified scan: a, b, L(m), bound on |dL/dω|, disk radius ρ
    cells: tuple[np.ndarray, ...] | None = None


# --------------------------------------------------------------------- shared geometry
def _default_omega_max(pl: PreparedLoop) -> float:
    if pl.dt is not None:
        return pl.nyquist_frequency
    mag = np.abs(pl.poles)
    return max(10.0, 10.0 * float(mag.max(initial=0.0)))


def _segments(pl: PreparedLoop, omega_max: float, radius_fn):
    """Intervals of the frequency axis between boundary poles, and the indentation arcs.

    Returns (segments, arcs): segments is a list of (lo, hi); arcs is a list of
    (omega_p, eps, part) with part in {'start', 'full', 'end'}.
    """
    wp = pl.axis_pole_frequencies
    top = pl.nyquist_frequency if pl.dt is not None else omega_max
    lo = 0.0
    segments, arcs, gaps = [], [], []
    for w in wp:
        eps = radius_fn(w)
        if w <= 1e-300 or w < eps:
            arcs.append((0.0, eps, "start"))
            lo = eps
            gaps.append((0.0, eps))
            continue
        if pl.dt is not None and w >= top * (1 - 1e-12):
            segments.append((lo, top - eps))
            arcs.append((top, eps, "end"))
            gaps.append((top - eps, top))
            return segments, arcs, gaps
        segments.append((lo, w - eps))
        arcs.append((w, eps, "full"))
        gaps.append((w - eps, w + eps))
        lo = w + eps
    segments.append((lo, top))
    return segments, arcs, gaps


def _arc_winding(pl: PreparedLoop, w: float, eps: float, part: str) -> float:
    """Argument change of 1 + L along the indentation around the boundary pole at ω = w."""
    if part == "start":
        phi0, phi1 = 0.0, np.pi / 2
    elif part == "end":
        phi0, phi1 = -np.pi / 2, 0.0
    else:
        phi0, phi1 = -np.pi / 2, np.pi / 2
    for count in (65, 257, 1025, 4097):
        phi = np.linspace(phi0, phi1, count)
        if pl.dt is None:
            x = 1j * w + eps * np.exp(1j * phi)
            ends = []
        else:
            zp = np.exp(1j * w * pl.dt)
            x = zp + eps * pl.dt * zp * np.exp(1j * phi)
            ends = [np.exp(1j * (w - eps) * pl.dt), np.exp(1j * (w + eps) * pl.dt)]
            if part == "start":
                x = np.concatenate([x, ends[1:]])
            elif part == "end":
                x = np.concatenate([ends[:1], x])
            else:
                x = np.concatenate([ends[:1], x, ends[1:]])
        f = 1.0 + pl.evaluate(x)
        steps = np.angle(f[1:] / f[:-1])
        if np.max(np.abs(steps), initial=0.0) < np.pi / 3:
            return float(np.sum(steps))
    return float(np.sum(steps))


def _real_at_symmetry_points(pl: PreparedLoop, w: np.ndarray, lw: np.ndarray) -> np.ndarray:
    """L is real at ω = 0 (and at π/Δt for discrete loops): drop the rounding-level Im part."""
    lw = lw.copy()
    sym = w == 0
    if pl.dt is not None:
        sym |= w == pl.nyquist_frequency
    lw[sym] = lw[sym].real
    return lw


def _merge(intervals: list[tuple[float, float]]) -> list[tuple[float, float]]:
    out: list[tuple[float, float]] = []
    for lo, hi in sorted(intervals):
        if out and lo <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], hi))
        else:
            out.append((lo, hi))
    return out


def _stack(parts: list[np.ndarray]) -> np.ndarray:
    parts = [p for p in parts if p.size]
    if not parts:
        return np.zeros((0, 2))
    out = np.concatenate(parts, axis=0)
    return out[np.argsort(out[:, 0])]
