"""Phase wrapping for Nichols and Bode charts, chosen so that the lobes stay readable.

The continuous (unwrapped) phase φ(ω) of a delayed, flexible loop drifts by many turns at high
frequency (−ωτ from the delay, −180° per lightly damped pole pair), so a chart of φ itself is
too wide to read, and wrapping into a fixed window cuts lobes in half where they cross its edge.
Here a curve is shown wrapped into a window [o, o + W) (W = 720° by default: two critical
points −540° and −180° inside) and cut where it leaves it; the offset o is chosen to minimise
the cost of the cuts, each weighted by min(|L|, 10) at the cut, so that cuts fall where |L| is
small (far below the 0 dB line, where no margin is decided) rather than through a lobe near a
critical point −180° + k·360°. Ties go to o = −540° (window [−540°, 180°)).

Before the choice, each curve is shifted by a whole number of turns so that its phase at an
anchor frequency (its rigid-body crossover, when known) lies in [−360°, 0°): the rigid loop
then sits beside −180° and overlaid slices line up.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .._frozen import frozen_array, value_object
from ..errors import AnalysisError

__all__ = ["WrappedPhase", "anchor_frequency", "anchor_phase", "choose_phase_offset", "wrap_phase"]

_PREFERRED_OFFSET = -540.0


@value_object
@dataclass(frozen=True)
class WrappedPhase:
    """A curve wrapped into [offset, offset + window), ready to draw.

    Attributes
    ----------
    omega, phase_deg, magnitude_db : ndarray, shape (m,)
        Polyline with a NaN row at each cut and the edge points of each cut interpolated
        (log-linear in ω).
    point_phase_deg : ndarray, shape (n,)
        Wrapped phase of each original sample (for markers).
    offset, window : float
        Degrees.
    cuts : int
        Number of cuts.
    """

    omega: np.ndarray
    phase_deg: np.ndarray
    magnitude_db: np.ndarray
    point_phase_deg: np.ndarray
    offset: float
    window: float
    cuts: int


def anchor_frequency(report) -> float | None:
    """The anchor of a MarginReport: its rigid crossover, else its first gain crossover (rad/s).

    Parameters
    ----------
    report : MarginReport or None
        The loop's margins.

    Returns
    -------
    float or None
        The anchor frequency, rad/s; None without a report or a gain crossover.
    """
    if report is None:
        return None
    cls = getattr(report, "classified", None)
    if cls is not None and cls.rigid_crossover is not None:
        return cls.rigid_crossover.frequency
    gains = [c.frequency for c in report.crossings.gain if c.frequency > 0]
    return gains[0] if gains else None


def anchor_phase(
    omega: np.ndarray, phase_deg: np.ndarray, anchor_frequency: float | None = None
) -> np.ndarray:
    """Shift an unwrapped phase (deg) by whole turns so φ(anchor) ∈ [−360°, 0°).

    The anchor is the sample nearest ``anchor_frequency`` (rad/s), or the first sample.

    Parameters
    ----------
    omega : ndarray, shape (m,)
        Frequencies, rad/s.
    phase_deg : ndarray, shape (m,)
        Unwrapped phase, deg.
    anchor_frequency : float or None
        Frequency whose phase is brought into [−360°, 0°), rad/s; None: the first sample.

    Returns
    -------
    ndarray, shape (m,)
        The shifted phase, deg.
    """
    ph = np.asarray(phase_deg, dtype=float)
    if not ph.size:
        return ph
    i = 0
    if anchor_frequency is not None and np.isfinite(anchor_frequency) and anchor_frequency > 0:
        i = int(np.argmin(np.abs(np.log(np.asarray(omega, dtype=float) / anchor_frequency))))
    return ph - 360.0 * (np.floor(ph[i] / 360.0) + 1.0)


def _cut_cost(phase: np.ndarray, mag: np.ndarray, offset: float, window: float) -> float:
    k = np.floor((phase - offset) / window)
    cut = np.flatnonzero(np.diff(k) != 0)
    if not cut.size:
        return 0.0
    return float(np.minimum(np.maximum(mag[cut], mag[cut + 1]), 10.0).sum())


def choose_phase_offset(
    curves: Sequence[tuple[np.ndarray, np.ndarray]],
    *,
    window: float = 720.0,
    step: float = 5.0,
) -> float:
    """The window offset o (deg) with the cheapest cuts over all ``curves`` (module docstring).

    Parameters
    ----------
    curves : sequence of (phase_deg, magnitude)
        Unwrapped phase in degrees and |L| (ratio, not dB), each shape (n,).
    window : float
        Window width W, degrees (a multiple of 360°).
    step : float
        Resolution of the search over o, degrees.
    """
    if not (window > 0 and np.isclose(window % 360.0, 0.0)):
        raise AnalysisError(f"phase window must be a positive multiple of 360 deg; got {window}")
    half = int(round(window / (2.0 * step)))
    candidates = _PREFERRED_OFFSET + step * np.arange(-half, half)
    best, best_cost = _PREFERRED_OFFSET, np.inf
    for o in sorted(candidates, key=lambda o: abs(o - _PREFERRED_OFFSET)):
        cost = sum(
            _cut_cost(np.asarray(p, float), np.asarray(m, float), o, window) for p, m in curves
        )
        if cost < best_cost - 1e-9:
            best, best_cost = float(o), cost
    return best


def wrap_phase(
    omega: np.ndarray,
    phase_deg: np.ndarray,
    magnitude_db: np.ndarray,
    *,
    offset: float,
    window: float = 720.0,
) -> WrappedPhase:
    """Wrap an unwrapped phase into [offset, offset + window), cutting the polyline at the edges.

    Parameters
    ----------
    omega : ndarray, shape (n,)
        rad/s, increasing.
    phase_deg : ndarray, shape (n,)
        Unwrapped phase, degrees.
    magnitude_db : ndarray, shape (n,)
        dB.
    offset, window : float
        Degrees.
    """
    w = np.asarray(omega, dtype=float)
    ph = np.asarray(phase_deg, dtype=float)
    mdb = np.asarray(magnitude_db, dtype=float)
    if not (w.shape == ph.shape == mdb.shape and w.ndim == 1):
        raise AnalysisError(
            f"wrap_phase: omega, phase and magnitude must be 1-D of one length; got"
            f" {w.shape}, {ph.shape}, {mdb.shape}"
        )
    k = np.floor((ph - offset) / window)
    wrapped = ph - window * k
    cuts = np.flatnonzero(np.diff(k) != 0)
    if not cuts.size:
        return WrappedPhase(*(frozen_array(a) for a in (w, wrapped, mdb, wrapped)),
                            offset=float(offset), window=float(window), cuts=0)  # fmt: skip
    ow, op, om = [], [], []
    start = 0
    for i in cuts:
        ow.append(w[start : i + 1])
        op.append(wrapped[start : i + 1])
        om.append(mdb[start : i + 1])
        # boundary crossed between samples i and i+1, in the unwrapped phase
        up = k[i + 1] > k[i]
        b = offset + window * (k[i + 1] if up else k[i])
        f = (b - ph[i]) / (ph[i + 1] - ph[i]) if ph[i + 1] != ph[i] else 0.5
        f = float(np.clip(f, 0.0, 1.0))
        wb = float(np.exp(np.log(w[i]) + f * (np.log(w[i + 1]) - np.log(w[i]))))
        mb = float(mdb[i] + f * (mdb[i + 1] - mdb[i]))
        ow.append(np.array([wb, np.nan, wb]))
        op.append(np.array([b - window * k[i], np.nan, b - window * k[i + 1]]))
        om.append(np.array([mb, np.nan, mb]))
        start = i + 1
    ow.append(w[start:])
    op.append(wrapped[start:])
    om.append(mdb[start:])
    return WrappedPhase(
        omega=frozen_array(np.concatenate(ow)),
        phase_deg=frozen_array(np.concatenate(op)),
        magnitude_db=frozen_array(np.concatenate(om)),
        point_phase_deg=frozen_array(wrapped),
        offset=float(offset),
        window=float(window),
        cuts=int(cuts.size),
    )
