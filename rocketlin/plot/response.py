"""Sampled open-loop frequency responses for plotting.

A :class:`FrequencyResponse` holds L(jω) of one SISO loop (closed loop 1 + L = 0) on a grid that
is dense where the plot needs it: logarithmic, clustered at ω_n(1 ± kζ) around the lightly
damped poles (:func:`rocketlin.analysis.frequency_grid`), plus the exact mode and crossing
frequencies so that markers sit on the curve. That grid is then refined adaptively
(:func:`refine_grid`): every interval whose end points differ by more than
:data:`PLOT_MAX_STEP_DB` in gain or :data:`PLOT_MAX_STEP_DEG` in phase is bisected (in log ω),
and so is every interval beside a local maximum or minimum of |L| until its neighbours are within
:data:`PLOT_PEAK_TOL_DB` of it, so that lobes (resonances, and the notches of lightly damped
zeros the pole clusters do not see) are drawn smooth and their peaks true, with a bounded
number of points (:data:`PLOT_MAX_POINTS`). A step of at most 1 dB and 3° also bounds the chord
between two points of the Nyquist curve to 13 % of |L|. Below :data:`PLOT_FLOOR_DB` the gain
criterion is dropped (nothing there is drawn or decides a margin); the phase one is kept, so the
unwrapped phase never skips a turn. The values come from the analysis layer's exact
evaluation (:func:`rocketlin.analysis.prepare_loop`), the delay factor e^(−jωτ) included, so a
plot shows the same response the margins were computed from. No matplotlib here.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .._frozen import frozen_array, value_object
from ..analysis import LoopMode, LoopModes, frequency_grid, prepare_loop
from ..errors import AnalysisError

__all__ = [
    "FrequencyResponse",
    "frequency_response",
    "refine_grid",
    "PLOT_CLUSTER_OFFSETS",
    "PLOT_MAX_STEP_DB",
    "PLOT_MAX_STEP_DEG",
    "PLOT_PEAK_TOL_DB",
    "PLOT_FLOOR_DB",
    "PLOT_MAX_POINTS",
]

#: Multiples k of ζ at which extra points ω_n(1 ± kζ) resolve each lightly damped resonance:
#: a resonance traces a circle of the Nyquist plot within about ±2ζ, so it gets ~40 points there.
PLOT_CLUSTER_OFFSETS: tuple[float, ...] = tuple(
    np.concatenate([np.linspace(0.0, 3.0, 31), np.geomspace(3.5, 40.0, 12)]).tolist()
)

#: Largest gain change between two consecutive plotted points (above the floor), dB.
PLOT_MAX_STEP_DB: float = 1.0
#: Largest phase change between two consecutive plotted points, deg.
PLOT_MAX_STEP_DEG: float = 3.0
#: A local extremum of |L| is refined until both its neighbours are within this, dB.
PLOT_PEAK_TOL_DB: float = 0.02
#: Gain below which the gain-step criterion is dropped, dB.
PLOT_FLOOR_DB: float = -80.0
#: Most points a refined grid may have.
PLOT_MAX_POINTS: int = 8000
#: Narrowest interval that is still bisected, as ω_{i+1}/ω_i − 1.
_MIN_RELATIVE_WIDTH = 1e-9


@value_object
@dataclass(frozen=True)
class FrequencyResponse:
    """L(jω) of one loop on a frequency grid.

    Attributes
    ----------
    omega : ndarray, shape (n,)
        Strictly increasing frequencies, rad/s.
    values : ndarray of complex, shape (n,)
        L(jω), delay included.
    label : str
        Legend label (e.g. ``"max-q pitch"``).
    modes : tuple of LoopMode
        Bending and slosh modes of the loop (for frequency markers).
    """

    omega: np.ndarray
    values: np.ndarray
    label: str = ""
    modes: tuple[LoopMode, ...] = ()

    def __post_init__(self) -> None:
        w = np.asarray(self.omega, dtype=float)
        v = np.asarray(self.values, dtype=complex)
        if w.ndim != 1 or v.shape != w.shape:
            raise AnalysisError(
                f"FrequencyResponse: omega (rad/s) and values must be 1-D of the same length;"
                f" got shapes {w.shape} and {v.shape}"
            )
        if w.size and not (np.all(np.isfinite(w)) and np.all(np.diff(w) > 0) and w[0] > 0):
            raise AnalysisError(
                "FrequencyResponse: omega must be positive and strictly increasing (rad/s)"
            )
        object.__setattr__(self, "omega", frozen_array(w))
        object.__setattr__(self, "values", frozen_array(v, dtype=complex))
        object.__setattr__(self, "modes", tuple(self.modes))

    @property
    def magnitude_db(self) -> np.ndarray:
        """20·log10|L|, dB, shape (n,)."""
        with np.errstate(divide="ignore"):
            return 20.0 * np.log10(np.abs(self.values))

    @property
    def phase_deg(self) -> np.ndarray:
        """Continuous (unwrapped) phase of L, degrees, shape (n,), starting in (−360°, 0°]."""
        ph = np.degrees(np.unwrap(np.angle(self.values)))
        if ph.size:
            ph = ph - 360.0 * np.ceil(ph[0] / 360.0)
        return ph

    def at(self, frequency: float) -> complex:
        """L at the grid point nearest ``frequency`` (rad/s, in log distance)."""
        if not self.omega.size:
            raise AnalysisError("FrequencyResponse is empty")
        i = int(np.argmin(np.abs(np.log(self.omega / float(frequency)))))
        return complex(self.values[i])


def frequency_response(
    loop,
    *,
    delay: float | None = None,
    omega: np.ndarray | None = None,
    omega_range: tuple[float, float] | None = None,
    modes: LoopModes | Sequence[LoopMode] | None = None,
    extra: Sequence[float] = (),
    points_per_decade: float = 150.0,
    label: str | None = None,
    refine: bool = True,
) -> FrequencyResponse:
    """Sample L(jω) of a loop for plotting.

    Parameters
    ----------
    loop : TVCLoop, PreparedLoop, LinearSystem, control system or (A, B, C, D)
        A :class:`rocketlin.loops.TVCLoop` supplies its delay-free system, its delay and a label.
    delay : float, optional
        Exact delay τ, s (default: the TVCLoop's, else 0).
    omega : array_like, optional
        Frequencies (rad/s) to use as they are (sorted, duplicates removed).
    omega_range : (float, float), optional
        (ω_min, ω_max) in rad/s of the automatic grid. Default: from 0.01 rad/s (lower when a
        mode or ``extra`` frequency is lower) to 3× the highest lightly damped pole (ζ < 0.3)
        or mode, at least 30 rad/s; ``extra`` frequencies above it are left out.
    modes : LoopModes or sequence of LoopMode, optional
        Modes to mark; their frequencies are added to the grid.
    extra : sequence of float
        Further frequencies (rad/s) to include, e.g. the crossings.
    points_per_decade : float
        Density of the logarithmic part of the grid, number of points per decade.
    label : str, optional
        Legend label (default the loop's name).
    refine : bool
        Refine the automatic grid adaptively (:func:`refine_grid`, module docstring); a given
        ``omega`` is used as it is.

    Returns
    -------
    FrequencyResponse
    """
    system, tau, name = loop, delay, label
    if hasattr(loop, "open_loop") and hasattr(loop, "delay") and hasattr(loop, "system"):
        system = loop.system
        tau = loop.delay if delay is None else delay
        name = f"{loop.slice_name} {loop.axis}" if label is None else label
    pl = prepare_loop(system, delay=0.0 if tau is None else float(tau))
    if isinstance(modes, LoopModes):
        mode_list = tuple(modes.modes)
    else:
        mode_list = tuple(modes or ())
    mode_w = [m.frequency for m in mode_list]
    extra_w = [float(f) for f in extra if np.isfinite(f) and f > 0]
    marks = mode_w + extra_w
    if omega is not None:
        w = np.unique(np.asarray(omega, dtype=float).ravel())
        w = w[np.isfinite(w) & (w > 0)]
    else:
        lo, hi = omega_range if omega_range is not None else _default_range(pl, mode_w, extra_w)
        w = frequency_grid(
            pl,
            omega_min=lo,
            omega_max=hi,
            points_per_decade=points_per_decade,
            cluster_offsets=PLOT_CLUSTER_OFFSETS,
            extra=marks,
        )
    values = pl.response(w)
    if omega is None and refine:
        w, values = refine_grid(pl.response, w, values)
    return FrequencyResponse(w, values, name or pl.name, mode_list)


def _coarse_intervals(
    w: np.ndarray,
    v: np.ndarray,
    max_step_db: float,
    max_step_deg: float,
    peak_tol_db: float,
    floor_db: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Indices i of the intervals [ω_i, ω_i+1] to bisect, and a score to rank them by."""
    with np.errstate(divide="ignore", invalid="ignore"):
        db = 20.0 * np.log10(np.abs(v))
        ratio = v[1:] / v[:-1]
        ddb = np.abs(20.0 * np.log10(np.abs(ratio)))
        dph = np.abs(np.degrees(np.angle(ratio)))
    db = np.nan_to_num(db, nan=-np.inf)
    ddb = np.nan_to_num(ddb, nan=np.inf, posinf=np.inf)
    dph = np.nan_to_num(dph, nan=180.0)
    visible = np.maximum(db[1:], db[:-1]) > floor_db
    score = np.maximum(np.where(visible, ddb / max_step_db, 0.0), dph / max_step_deg)
    bad = score > 1.0
    if w.size >= 3:
        mid = db[1:-1]
        left, right = mid - db[:-2], mid - db[2:]
        extremum = ((left >= 0) & (right >= 0)) | ((left <= 0) & (right <= 0))
        extremum &= mid > floor_db
        j = np.flatnonzero(extremum)
        # the interval left of extremum j + 1 is j, the one right of it j + 1
        for gap, idx in ((np.abs(left), j), (np.abs(right), j + 1)):
            sel = gap[j] > peak_tol_db
            bad[idx[sel]] = True
            score[idx[sel]] = np.maximum(score[idx[sel]], gap[j][sel] / peak_tol_db)
    bad &= w[1:] > w[:-1] * (1.0 + _MIN_RELATIVE_WIDTH)
    return np.flatnonzero(bad), score


def refine_grid(
    evaluate,
    omega: np.ndarray,
    values: np.ndarray,
    *,
    max_step_db: float = PLOT_MAX_STEP_DB,
    max_step_deg: float = PLOT_MAX_STEP_DEG,
    peak_tol_db: float = PLOT_PEAK_TOL_DB,
    floor_db: float = PLOT_FLOOR_DB,
    max_points: int = PLOT_MAX_POINTS,
) -> tuple[np.ndarray, np.ndarray]:
    """Bisect a sampled response where it changes fast, until it is smooth (module docstring).

    Parameters
    ----------
    evaluate : callable
        ω (rad/s, ndarray shape (k,)) → L(jω) (complex ndarray shape (k,)).
    omega : ndarray, shape (n,)
        Strictly increasing frequencies, rad/s.
    values : ndarray of complex, shape (n,)
        L(jω) on ``omega``.
    max_step_db, max_step_deg : float
        Largest gain (dB, above ``floor_db``) and phase (deg) change between neighbours.
    peak_tol_db : float
        Neighbours of a local extremum of |L| are brought within this of it, dB.
    floor_db : float
        Gain (dB) below which an interval is not refined for its gain change.
    max_points : int
        Bound on the refined grid's size; when it is reached the worst intervals went first.

    Returns
    -------
    omega, values : ndarray, shape (m,), n ≤ m ≤ max(n, max_points)
        The refined grid (rad/s) and L on it.
    """
    w = np.asarray(omega, dtype=float)
    v = np.asarray(values, dtype=complex)
    for _ in range(64):
        idx, score = _coarse_intervals(w, v, max_step_db, max_step_deg, peak_tol_db, floor_db)
        room = int(max_points) - w.size
        if not idx.size or room <= 0:
            break
        if idx.size > room:
            idx = np.sort(idx[np.argsort(-score[idx], kind="stable")[:room]])
        mid = np.sqrt(w[idx] * w[idx + 1])
        w = np.insert(w, idx + 1, mid)
        v = np.insert(v, idx + 1, np.asarray(evaluate(mid), dtype=complex))
    return w, v


def _default_range(pl, modes: Sequence[float], extra: Sequence[float]) -> tuple[float, float]:
    poles = pl.s_poles
    mag = np.abs(poles)
    osc = (mag > 0) & (np.abs(poles.real) < 0.3 * mag)
    top = max([10.0, *mag[osc].tolist(), *modes])
    low = min([0.01, *(0.5 * f for f in (*modes, *extra))])
    lo = 10.0 ** np.floor(np.log10(low))
    hi = 3.0 * top
    if pl.dt is not None:
        hi = min(hi, 0.999 * np.pi / pl.dt)
    return float(lo), float(hi)
