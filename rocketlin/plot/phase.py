"""Phase wrapping for Nichols and Bode charts, chosen so that the lobes stay readable.

The continuous (unwrapped) phase φ(ω) of a delayed, flexible loop drifts by many turns at high
frequency (−ωτ from the delay, −180° per lightly damped pole pair), so a chart of φ itself is
too wide to read, and wrapping into a fixed window cuts lobes in half where they cross its edge.
Here a curve is shown wrapped into a window [o, o + W) (W = 720° by default: two critical
points −540° and −180° inside) and cut where it leaves it; the offset o is chosen to minimise
the cost of the cuts, each weighted by min(|L|, 10) at the cut, so that cuts fall where |L| is
small (far below the 0 dB line, where no margin is decided) rather than through a lobe near a
critical point −180° + k·360°. Ties go to o = −540° (window [−540°, 180°)).

:func:`choose_phase_window` also chooses W, for Nichols charts: a *lobe* is a run of samples
with |L| above :data:`WHOLE_ABOVE_DB` (−20 dB: a tenth of the 0 dB line, below every gain margin
a criterion asks for), and every lobe of every curve must lie whole inside the window, at least
:data:`EDGE_CLEARANCE_DEG` from its edges. The narrowest W = 720°, 1080°, … that allows that is
taken (a chart of loops whose lobes sit many turns apart is wider than 720°); within it the
cheapest offset as above. Cuts then fall only where |L| is below −20 dB.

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

__all__ = [
    "WrappedPhase",
    "anchor_frequency",
    "anchor_phase",
    "choose_phase_offset",
    "choose_phase_window",
    "lobes",
    "wrap_phase",
    "WHOLE_ABOVE_DB",
    "EDGE_CLEARANCE_DEG",
    "WINDOW_WIDTHS_DEG",
]

_PREFERRED_OFFSET = -540.0
#: Gain above which a curve is never cut by the window edge, dB.
WHOLE_ABOVE_DB: float = -20.0
#: Least distance between a lobe and the window edge, deg.
EDGE_CLEARANCE_DEG: float = 10.0
#: The window widths tried in turn, deg.
WINDOW_WIDTHS_DEG: tuple[float, ...] = (720.0, 1080.0, 1440.0, 1800.0, 2160.0, 2880.0, 3600.0)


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


def lobes(magnitude_db: np.ndarray, *, above_db: float = WHOLE_ABOVE_DB) -> list[slice]:
    """The runs of consecutive samples with gain above ``above_db`` (dB), as index slices.

    Parameters
    ----------
    magnitude_db : ndarray, shape (n,)
        Gain, dB.
    above_db : float
        Threshold, dB.

    Returns
    -------
    list of slice
        In order of frequency; each non-empty.
    """
    m = np.asarray(magnitude_db, dtype=float) > above_db
    edges = np.flatnonzero(np.diff(np.concatenate([[0], m.astype(int), [0]])))
    return [slice(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2], strict=True)]


def _lobes_cut(extents: np.ndarray, offset: float, window: float, clearance: float) -> int:
    """How many lobes (rows lo, hi of unwrapped phase, deg) touch an edge o + kW ± clearance."""
    if not extents.size:
        return 0
    lo = extents[:, 0] - clearance
    hi = extents[:, 1] + clearance
    return int(np.sum(np.floor((lo - offset) / window) != np.floor((hi - offset) / window)))


def choose_phase_window(
    curves: Sequence[tuple[np.ndarray, np.ndarray]],
    *,
    whole_above_db: float = WHOLE_ABOVE_DB,
    clearance: float = EDGE_CLEARANCE_DEG,
    widths: Sequence[float] = WINDOW_WIDTHS_DEG,
    step: float = 5.0,
) -> tuple[float, float]:
    """Offset and width (deg) of the window that keeps every lobe whole (module docstring).

    Parameters
    ----------
    curves : sequence of (phase_deg, magnitude)
        Unwrapped phase in degrees and |L| (ratio, not dB), each shape (n,).
    whole_above_db : float
        Gain above which the curves must not be cut, dB.
    clearance : float
        Least distance between a lobe and the window's edges, deg.
    widths : sequence of float
        Window widths to try, narrowest first, deg (multiples of 360°).
    step : float
        Resolution of the search over the offset, deg.

    Returns
    -------
    (float, float)
        The window's lower phase and its width, deg. When no width keeps every lobe whole, the
        one that cuts the fewest (then the narrowest).
    """
    extents = []
    for p, m in curves:
        p = np.asarray(p, dtype=float)
        with np.errstate(divide="ignore"):
            mdb = 20.0 * np.log10(np.abs(np.asarray(m, dtype=float)))
        extents += [(p[sl].min(), p[sl].max()) for sl in lobes(mdb, above_db=whole_above_db)]
    ext = np.asarray(extents, dtype=float).reshape(-1, 2)
    best: tuple[int, float, float] | None = None
    for width in widths:
        if not (width > 0 and np.isclose(width % 360.0, 0.0)):
            raise AnalysisError(f"phase window must be a positive multiple of 360 deg; got {width}")
        half = int(round(width / (2.0 * step)))
        candidates = sorted(_PREFERRED_OFFSET + step * np.arange(-half, half),
                            key=lambda o: abs(o - _PREFERRED_OFFSET))  # fmt: skip
        whole = [o for o in candidates if _lobes_cut(ext, o, width, clearance) == 0]
        if whole:
            costs = [sum(_cut_cost(np.asarray(p, float), np.asarray(m, float), o, width)
                         for p, m in curves) for o in whole]  # fmt: skip
            return float(whole[int(np.argmin(costs))]), float(width)
        n_cut = min(_lobes_cut(ext, o, width, clearance) for o in candidates)
        if best is None or n_cut < best[0]:
            o = next(o for o in candidates if _lobes_cut(ext, o, width, clearance) == n_cut)
            best = (n_cut, float(o), float(width))
    if best is None:
        raise AnalysisError("choose_phase_window: no window widths given")
    return best[1], best[2]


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
