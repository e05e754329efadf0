"""SISO disk margins (Seiler, Packard & Gahinet, "An introduction to disk margins", IEEE Control
Systems Magazine 40(5), 2020).

The loop tolerates any multiplicative perturbation L → f·L with f in the disk
D(α, σ) = {(1 + (1 − σ)δ/2)/(1 − (1 + σ)δ/2) : |δ| < α}; the largest such α is

    α_max = 1 / sup_ω |S(jω) + (σ − 1)/2|,    S = 1/(1 + L)

(σ = 0, the balanced disk: α_max = 2/‖S − T‖∞). The disk meets the real axis at
γ_min = (1 − α(1 − σ)/2)/(1 + α(1 + σ)/2) and γ_max = (1 + α(1 − σ)/2)/(1 − α(1 + σ)/2); the
disk gain margin is min(1/γ_min, γ_max) in dB and the disk phase margin is
arccos((1 + γ_min γ_max)/(γ_min + γ_max)) (90° when γ_max = ∞), as in python-control's
``disk_margins``.

On the modal path the supremum is found by branch and bound on the certified scan's partition:
on an interval, |S + c| ≤ |S(jm) + c| + h·max|L'| / (|1 + L(jm)| − ρ)², and intervals whose
bound exceeds the best value found by more than a relative 1e-5 are halved, then the best point is polished by a local maximisation. Otherwise (Schur path)
the dense samples are maximised locally. Meaningful only for a stable closed loop.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from .._frozen import value_object
from ..errors import AnalysisError
from ._bounds import interval_bounds, markov_data
from ._results import ToDict
from ._scan import Scan
from .crossings import crossings_and_scan
from .response import PreparedLoop, prepare_loop

__all__ = ["DiskMargin", "disk_margin", "disk_from_alpha"]

_RTOL = 1e-5
_MAX_LEVELS = 60
_MAX_INTERVALS = 20_000


@value_object
@dataclass(frozen=True)
class DiskMargin(ToDict):
    """Disk margin of a SISO loop.

    Attributes
    ----------
    alpha : float
        α_max, the size of the largest tolerated disk (dimensionless).
    skew : float
        σ (0: balanced; 1: S-based; −1: T-based).
    gain_margin_db : float
        Disk gain margin min(1/γ_min, γ_max) in dB.
    gain_interval : tuple of float
        (γ_min, γ_max): simultaneous gain variations tolerated (ratios).
    phase_margin_deg : float
        Disk phase margin in degrees.
    frequency : float
        ω (rad/s) where |S + (σ − 1)/2| peaks (inf for the high-frequency limit).
    certified : bool
        True when the peak was found by branch and bound on the modal path.
    """

    alpha: float
    skew: float
    gain_margin_db: float
    gain_interval: tuple[float, float]
    phase_margin_deg: float
    frequency: float
    certified: bool


def disk_from_alpha(alpha: float, skew: float = 0.0) -> tuple[float, tuple[float, float], float]:
    """(gain margin dB, (γ_min, γ_max), phase margin deg) of the disk D(α, σ).

    Parameters
    ----------
    alpha : float
        Disk size α ≥ 0, dimensionless.
    skew : float
        Skew σ, dimensionless (0: balanced; 1: S-based; −1: T-based).
    """
    a, s = float(alpha), float(skew)
    gmin = (1 - 0.5 * a * (1 - s)) / (1 + 0.5 * a * (1 + s))
    den = 1 - 0.5 * a * (1 + s)
    gmax = (1 + 0.5 * a * (1 - s)) / den if den > 0 else np.inf
    ratio = min(1 / gmin if gmin > 0 else np.inf, gmax)
    gm_db = float(20 * np.log10(ratio)) if np.isfinite(ratio) else np.inf
    if not np.isfinite(gmax):
        pm = 90.0
    else:
        # the disk meets the unit circle at ±PM; cos ≥ 1: no disk (α = 0) → 0°, cos ≤ −1: the
        # disk holds the whole circle → every phase, 180°
        cosv = (1 + gmin * gmax) / (gmin + gmax)
        pm = float(np.degrees(np.arccos(np.clip(cosv, -1.0, 1.0))))
    return gm_db, (float(gmin), float(gmax)), pm


def disk_margin(loop, *, delay: float = 0.0, skew: float = 0.0, method: str = "auto") -> DiskMargin:
    """Disk margin α_max = 1/‖S + (σ − 1)/2‖∞ of a SISO loop (module docstring).

    Parameters
    ----------
    loop : PreparedLoop or any form :func:`prepare_loop` accepts
        The open loop L.
    delay : float
        Exact delay τ in s.
    skew : float
        Skew σ, dimensionless; 0 gives the balanced disk margin.
    method : str
        Scan method (see :func:`find_crossings`).
    """
    pl = prepare_loop(loop, delay=delay)
    _, scan = crossings_and_scan(pl, method=method, nyquist=False)
    return disk_from_scan(pl, scan, skew=skew)


def disk_from_scan(pl: PreparedLoop, scan: Scan, *, skew: float = 0.0) -> DiskMargin:
    """Disk margin from an existing scan (used by :func:`stability_margins`)."""
    if not np.isfinite(skew):
        raise AnalysisError(f"disk-margin skew must be finite; got {skew}")
    c = 0.5 * (skew - 1.0)
    w, lw = scan.omega, scan.values
    vals = np.abs(1.0 / (1.0 + lw) + c) if w.size else np.zeros(0)
    best, best_w = (float(vals.max()), float(w[np.argmax(vals)])) if w.size else (0.0, np.nan)
    inf_val = abs(1.0 / (1.0 + pl.d) + c)
    if pl.dt is None and inf_val > best:
        best, best_w = inf_val, np.inf
    certified = pl.path == "modal" and scan.certified
    if certified and scan.cells is not None:
        best, best_w, certified = _branch_and_bound(pl, scan, c, best, best_w)
    else:
        best, best_w = _local_maxima(pl, w, vals, c, best, best_w)
    alpha = 1.0 / best if best > 0 else np.inf
    gm, interval, pm = disk_from_alpha(alpha, skew)
    return DiskMargin(
        alpha=float(alpha),
        skew=float(skew),
        gain_margin_db=gm,
        gain_interval=interval,
        phase_margin_deg=pm,
        frequency=float(best_w),
        certified=bool(certified),
    )


def _branch_and_bound(pl: PreparedLoop, scan: Scan, c: float, best: float, best_w: float):
    absr = np.abs(pl.residues)
    mk = markov_data(pl, absr)
    a, b, lm, m1, rho = scan.cells
    proven = True
    for _ in range(_MAX_LEVELS):
        if a.size == 0:
            break
        m, h = 0.5 * (a + b), 0.5 * (b - a)
        if lm is None:
            lm = pl.response(m)
            _, m1, _, s1, _ = interval_bounds(pl, a, b, absr, mk)
            rho = m1 * h * (1 + 1e-9) + 1e-11 * (abs(pl.d) + s1)
        vm = np.abs(1.0 / (1.0 + lm) + c)
        i = int(np.argmax(vm))
        if vm[i] > best:
            best, best_w = float(vm[i]), float(m[i])
        fmin = np.abs(1.0 + lm) - rho
        with np.errstate(divide="ignore", invalid="ignore"):
            upper = np.where(fmin > 0, vm + m1 * h / fmin**2, np.inf)
        split = (upper > best * (1 + _RTOL)) & (h > 1e-13 * m)
        idx = np.flatnonzero(split)
        if 2 * idx.size > _MAX_INTERVALS:  # a flat peak (e.g. all-pass S − T): bound not closed
            proven = False
            break
        a = np.concatenate([a[idx], m[idx]])
        b = np.concatenate([m[idx], b[idx]])
        lm = None
    else:
        proven = a.size == 0
    if np.isfinite(best_w) and best_w > 0:
        best, best_w = _polish(pl, c, best, best_w)
    return best, best_w, proven


def _local_maxima(pl, w, vals, c, best, best_w):
    if w.size < 3:
        return best, best_w
    k = np.arange(1, w.size - 1)
    peaks = k[(vals[k] >= vals[k - 1]) & (vals[k] >= vals[k + 1])]
    peaks = peaks[np.argsort(vals[peaks])[::-1][:8]]
    for i in peaks:
        res = minimize_scalar(
            lambda x: -float(np.abs(1.0 / (1.0 + pl.response(np.array([x]))[0]) + c)),
            bounds=(w[i - 1], w[i + 1]),
            method="bounded",
            options={"xatol": 1e-12 * w[i]},
        )
        if -res.fun > best:
            best, best_w = float(-res.fun), float(res.x)
    return best, best_w


def _polish(pl, c, best, best_w):
    lo, hi = best_w * (1 - 1e-6), best_w * (1 + 1e-6)
    res = minimize_scalar(
        lambda x: -float(np.abs(1.0 / (1.0 + pl.response(np.array([x]))[0]) + c)),
        bounds=(lo, hi),
        method="bounded",
        options={"xatol": 1e-14 * best_w},
    )
    if -res.fun > best:
        return float(-res.fun), float(res.x)
    return best, best_w
