"""Classify crossings into the margins a launch-vehicle control engineer reports (domain.md §6).

Given the loop's bending and slosh modes (frequency, damping) and the frequency below which
crossings belong to the drift (translation) loop:

* **drift**: crossings below ``drift_frequency`` (flagged, never reported as rigid margins);
* each mode i owns the band ω_i(1 ± β) (β = ``band``, at least 5ζ_i, cut at the geometric mean of
  neighbouring mode frequencies). In its band the mode is **gain stabilised** when the peak of
  |L| stays below 0 dB (margin = −peak, dB) and **phase stabilised** otherwise (margin = smallest
  distance of ∠L from the critical phases −180° + k·360° over the band's frequencies where
  |L| ≥ 1, degrees). Slosh modes alike;
* the **rigid region** runs from ``drift_frequency`` to the lowest mode band. Its gain
  crossovers give the **rigid phase margin** (the smallest PM there) at the **rigid crossover**
  (the highest of them);
* **aero gain margin**: the low-frequency gain-reduction margin, min 20·log10|L| (dB) over phase
  crossovers with |L| > 1 between ``drift_frequency`` and the rigid crossover (for an
  aero-unstable rigid loop at ω = 0);
* **rigid gain margin**: the first gain-increase margin above the rigid crossover, −20·log10|L|
  at the lowest phase crossover with |L| < 1 above it that lies in no mode band.

Criteria verdicts compare these against :class:`rocketlin.vehicle.model.Criteria`. A closed loop
that is not stable fails every criterion: its "margins" are not margins.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from ..errors import AnalysisError
from ..vehicle.model import Criteria, ModeSet
from ._results import ToDict
from .crossings import Crossing, Crossings
from .response import PreparedLoop

__all__ = [
    "LoopMode",
    "LoopModes",
    "ModeMargin",
    "ClassifiedMargins",
    "CriterionVerdict",
    "classify_margins",
    "evaluate_criteria",
]


@dataclass(frozen=True)
class LoopMode(ToDict):
    """A structural or slosh mode seen by the loop.

    Attributes
    ----------
    name : str
    kind : {'bending', 'slosh'}
    frequency : float
        ω_i in rad/s.
    damping : float
        ζ_i.
    """

    name: str
    kind: Literal["bending", "slosh"]
    frequency: float
    damping: float = 0.005

    def __post_init__(self) -> None:
        if self.kind not in ("bending", "slosh"):
            raise AnalysisError(
                f"mode {self.name!r}: kind must be 'bending' or 'slosh'; got {self.kind!r}"
            )
        if not (np.isfinite(self.frequency) and self.frequency > 0):
            raise AnalysisError(
                f"mode {self.name!r}: frequency must be > 0 rad/s; got {self.frequency}"
            )
        if not (np.isfinite(self.damping) and self.damping >= 0):
            raise AnalysisError(f"mode {self.name!r}: damping must be ≥ 0; got {self.damping}")


@dataclass(frozen=True)
class LoopModes(ToDict):
    """Mode information for classification.

    Attributes
    ----------
    modes : tuple of LoopMode
    drift_frequency : float
        rad/s; crossings below it belong to the drift loop (0: no drift loop).
    band : float
        Relative half-width β of each mode's band (module docstring).
    """

    modes: tuple[LoopMode, ...] = ()
    drift_frequency: float = 0.0
    band: float = 0.1

    def __post_init__(self) -> None:
        object.__setattr__(self, "modes", tuple(self.modes))
        if not (np.isfinite(self.drift_frequency) and self.drift_frequency >= 0):
            raise AnalysisError(f"drift_frequency must be ≥ 0 rad/s; got {self.drift_frequency}")
        if not (np.isfinite(self.band) and 0 < self.band < 1):
            raise AnalysisError(f"band must be a relative half-width in (0, 1); got {self.band}")
        names = [m.name for m in self.modes]
        if len(set(names)) != len(names):
            raise AnalysisError(f"mode names must be distinct; got {names}")

    @classmethod
    def from_mode_set(
        cls,
        mode_set: ModeSet,
        *,
        slosh: tuple[LoopMode, ...] = (),
        drift_frequency: float = 0.0,
        band: float = 0.1,
    ) -> LoopModes:
        """Bending modes from a vehicle :class:`~rocketlin.vehicle.model.ModeSet`, plus slosh."""
        bend = tuple(
            LoopMode(label, "bending", float(w), float(z))
            for label, w, z in zip(
                mode_set.labels, mode_set.frequencies, mode_set.damping, strict=True
            )
        )
        return cls(bend + tuple(slosh), drift_frequency=drift_frequency, band=band)


@dataclass(frozen=True)
class ModeMargin(ToDict):
    """Margin of one bending or slosh mode.

    Attributes
    ----------
    name, kind : str
    frequency : float
        ω_i, rad/s.
    band : tuple of float
        (lower, upper) frequencies of the mode's band, rad/s.
    peak_db : float
        Peak of 20·log10|L| over the band, dB.
    peak_frequency : float
        rad/s.
    stabilisation : {'gain', 'phase'}
    margin : float
        −peak_db (dB) when gain stabilised; smallest phase distance from −180° + k·360° where
        |L| ≥ 1 (degrees) when phase stabilised.
    margin_frequency : float
        rad/s where the margin is attained.
    """

    name: str
    kind: str
    frequency: float
    band: tuple[float, float]
    peak_db: float
    peak_frequency: float
    stabilisation: Literal["gain", "phase"]
    margin: float
    margin_frequency: float


@dataclass(frozen=True)
class ClassifiedMargins(ToDict):
    """Engineer margins of one loop (module docstring). None where the item does not exist.

    Attributes
    ----------
    rigid_crossover : Crossing or None
    rigid_phase_margin_deg : float or None
    aero_gain_margin_db : float or None
        Gain reduction available, dB (positive when the loop tolerates a reduction).
    aero_frequency : float or None
    rigid_gain_margin_db : float or None
    rigid_gm_frequency : float or None
    modes : tuple of ModeMargin
    drift_crossings : tuple of Crossing
    categories : tuple of str
        Category of each crossing of ``Crossings.all`` (same order): 'drift', 'rigid', 'aero',
        'rigid_gm', a mode name, or 'other'.
    """

    rigid_crossover: Crossing | None
    rigid_phase_margin_deg: float | None
    aero_gain_margin_db: float | None
    aero_frequency: float | None
    rigid_gain_margin_db: float | None
    rigid_gm_frequency: float | None
    modes: tuple[ModeMargin, ...]
    drift_crossings: tuple[Crossing, ...]
    categories: tuple[str, ...]


@dataclass(frozen=True)
class CriterionVerdict(ToDict):
    """One criterion checked: ``passed`` when ``value`` meets ``required`` (both in ``unit``)."""

    name: str
    value: float
    required: float
    unit: str
    passed: bool
    note: str = ""


# --------------------------------------------------------------------- classification
def _bands(modes: LoopModes) -> list[tuple[LoopMode, float, float]]:
    ms = sorted(modes.modes, key=lambda m: m.frequency)
    out = []
    for i, m in enumerate(ms):
        beta = max(modes.band, 5.0 * m.damping)
        lo, hi = m.frequency * (1 - beta), m.frequency * (1 + beta)
        if i > 0:
            lo = max(lo, np.sqrt(ms[i - 1].frequency * m.frequency))
        if i + 1 < len(ms):
            hi = min(hi, np.sqrt(ms[i + 1].frequency * m.frequency))
        out.append((m, lo, hi))
    return out


def _phase_distance(lv: np.ndarray) -> np.ndarray:
    ph = np.degrees(np.angle(lv))
    return np.abs((ph + 180.0 + 180.0) % 360.0 - 180.0)


def _golden_min(fun, lo: np.ndarray, hi: np.ndarray, iters: int = 32):
    """Vectorised golden-section minimisation of ``fun`` on each [lo, hi]; returns (x, f(x))."""
    g = (np.sqrt(5.0) - 1.0) / 2.0
    a, b = np.array(lo, dtype=float), np.array(hi, dtype=float)
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = fun(c), fun(d)
    for _ in range(iters):
        left = fc < fd  # the minimum lies in [a, d]
        a, b = np.where(left, a, c), np.where(left, d, b)
        c_new = np.where(left, b - g * (b - a), d)
        d_new = np.where(left, c, a + g * (b - a))
        fnew = fun(np.where(left, c_new, d_new))
        fc, fd = np.where(left, fnew, fd), np.where(left, fc, fnew)
        c, d = c_new, d_new
    return np.where(fc < fd, c, d), np.minimum(fc, fd)


def _mode_margins(pl, bands, w, lw, crossings: Crossings) -> list[ModeMargin]:
    """Peak and stabilisation margin of every mode band, refinements vectorised over modes."""
    if not bands:
        return []
    cross_w = np.array([c.frequency for c in crossings.all])
    lo_hi = np.array([[lo, hi] for _, lo, hi in bands])
    extra = np.unique(np.concatenate([lo_hi.ravel(), cross_w]))
    extra = extra[~np.isin(extra, w)]
    w_all = np.concatenate([w, extra])
    l_all = np.concatenate([lw, pl.response(extra)])
    order = np.argsort(w_all, kind="stable")
    w_all, l_all = w_all[order], l_all[order]
    parts, owner = [], []
    for i, (lo, hi) in enumerate(lo_hi):
        i0, i1 = np.searchsorted(w_all, lo, "left"), np.searchsorted(w_all, hi, "right")
        parts.append(np.arange(i0, i1))
        owner.append(np.full(i1 - i0, i))
    sel = np.concatenate(parts)
    own = np.concatenate(owner)
    ws, ls = w_all[sel], l_all[sel]
    mag = np.abs(ls)
    k = len(bands)
    bounds = np.empty((k, 2))
    peak, peak_w = np.empty(k), np.empty(k)
    for i in range(k):
        idx = np.flatnonzero(own == i)
        j = idx[int(np.argmax(mag[idx]))]
        peak[i], peak_w[i] = mag[j], ws[j]
        bounds[i] = ws[max(j - 1, idx[0])], ws[min(j + 1, idx[-1])]
    x, f = _golden_min(lambda x: -np.abs(pl.response(x)), bounds[:, 0], bounds[:, 1])
    better = -f > peak
    peak, peak_w = np.where(better, -f, peak), np.where(better, x, peak_w)
    dist = np.where(mag >= 1.0, _phase_distance(ls), np.inf)
    for c in crossings.phase:  # a phase crossover with |L| ≥ 1 is at the critical phase
        if c.magnitude_db >= 0:
            dist[ws == c.frequency] = 0.0
    best, best_w = np.full(k, np.inf), np.full(k, np.nan)
    bounds = np.full((k, 2), np.nan)
    for i in range(k):
        idx = np.flatnonzero(own == i)
        j = idx[int(np.argmin(dist[idx]))]
        best[i], best_w[i] = dist[j], ws[j]
        if idx[0] < j < idx[-1]:
            bounds[i] = ws[j - 1], ws[j + 1]
    phase_modes = np.flatnonzero(
        (peak >= 1.0) & np.isfinite(best) & (best > 0) & np.isfinite(bounds[:, 0])
    )
    if phase_modes.size:

        def distance(x):
            v = pl.response(x)
            return np.where(np.abs(v) >= 1.0, _phase_distance(v), np.inf)

        x, f = _golden_min(distance, bounds[phase_modes, 0], bounds[phase_modes, 1])
        better = f < best[phase_modes]
        best[phase_modes] = np.where(better, f, best[phase_modes])
        best_w[phase_modes] = np.where(better, x, best_w[phase_modes])
    out = []
    for i, (m, lo, hi) in enumerate(bands):
        peak_db = float(20 * np.log10(peak[i])) if peak[i] > 0 else -np.inf
        if peak[i] < 1.0:
            out.append(ModeMargin(m.name, m.kind, m.frequency, (lo, hi), peak_db, float(peak_w[i]),
                                  "gain", -peak_db, float(peak_w[i])))  # fmt: skip
        else:
            out.append(ModeMargin(m.name, m.kind, m.frequency, (lo, hi), peak_db, float(peak_w[i]),
                                  "phase", float(best[i]), float(best_w[i])))  # fmt: skip
    return out


def classify_margins(
    pl: PreparedLoop,
    crossings: Crossings,
    modes: LoopModes,
    *,
    samples: tuple[np.ndarray, np.ndarray] | None = None,
) -> ClassifiedMargins:
    """Classify crossings and compute per-mode margins (module docstring).

    Parameters
    ----------
    pl : PreparedLoop
    crossings : Crossings
        From :func:`find_crossings` on the same loop.
    modes : LoopModes
    samples : (omega, L), optional
        Frequency samples (rad/s) and responses to search the mode bands (e.g. the scan's);
        defaults to a pole-aware grid.
    """
    if not isinstance(modes, LoopModes):
        raise AnalysisError(f"modes must be a LoopModes; got {type(modes).__name__}")
    if samples is None:
        from .grid import frequency_grid

        w = frequency_grid(pl, points_per_decade=50)
        w = np.concatenate([w, *(np.linspace(m.frequency * 0.8, m.frequency * 1.2, 801)
                                 for m in modes.modes)])  # fmt: skip
        w = np.unique(w)
        samples = (w, pl.response(w))
    w, lw = samples
    allc = crossings.all
    bands = _bands(modes)
    drift = modes.drift_frequency
    first_band = min((lo for _, lo, _ in bands), default=np.inf)

    def band_of(f):
        for m, lo, hi in bands:
            if lo <= f <= hi:
                return m.name
        return None

    cat = []
    for c in allc:
        f = c.frequency
        if drift > 0 and f < drift:
            cat.append("drift")
        elif band_of(f) is not None:
            cat.append(band_of(f))
        elif f < first_band:
            cat.append("rigid")
        else:
            cat.append("other")
    rigid_g = [c for c, k in zip(allc, cat, strict=True) if k == "rigid" and c.kind == "gain"]
    rigid_x = max(rigid_g, key=lambda c: c.frequency) if rigid_g else None
    rigid_pm = min((c.margin for c in rigid_g), default=None)
    aero = aero_w = None
    gm = gm_w = None
    w_c = rigid_x.frequency if rigid_x is not None else None
    for i, (c, k) in enumerate(zip(allc, cat, strict=True)):
        if c.kind != "phase" or k not in ("rigid", "other"):
            continue
        if w_c is not None and c.frequency < w_c and c.magnitude_db > 0:
            if aero is None or c.magnitude_db < aero:
                aero, aero_w = c.magnitude_db, c.frequency
            cat[i] = "aero"
        elif w_c is not None and c.frequency > w_c and c.magnitude_db < 0 and gm is None:
            gm, gm_w = -c.magnitude_db, c.frequency
            cat[i] = "rigid_gm"
    mode_margins = _mode_margins(pl, bands, w, lw, crossings)
    return ClassifiedMargins(
        rigid_crossover=rigid_x,
        rigid_phase_margin_deg=None if rigid_pm is None else float(rigid_pm),
        aero_gain_margin_db=None if aero is None else float(aero),
        aero_frequency=None if aero_w is None else float(aero_w),
        rigid_gain_margin_db=None if gm is None else float(gm),
        rigid_gm_frequency=None if gm_w is None else float(gm_w),
        modes=tuple(mode_margins),
        drift_crossings=tuple(c for c, k in zip(allc, cat, strict=True) if k == "drift"),
        categories=tuple(cat),
    )


# --------------------------------------------------------------------- criteria
def evaluate_criteria(
    classified: ClassifiedMargins | None,
    criteria: Criteria,
    *,
    stable: bool,
    delay_margin: float | None = None,
    disk_gain_margin_db: float | None = None,
    dispersed: bool = False,
) -> tuple[CriterionVerdict, ...]:
    """Pass/fail of each criterion (nominal values, or the dispersed ones with ``dispersed``).

    Items that do not exist for the loop (no aero crossing, no rigid phase crossover above the
    crossover) pass with value inf; a missing rigid crossover fails.
    """
    if not isinstance(criteria, Criteria):
        raise AnalysisError(f"criteria must be a rocketlin Criteria; got {type(criteria).__name__}")
    gm_req = criteria.dispersed_gain_margin_db if dispersed else None
    pm_req = criteria.dispersed_phase_margin_deg if dispersed else None

    def pick(dispersed_req: float | None, nominal: float) -> float:
        # a dispersed requirement of 0 is a requirement, not "unset"
        return nominal if dispersed_req is None else dispersed_req

    items: list[tuple[str, float, float, str, str]] = []
    items.append(("closed_loop_stable", 1.0 if stable else 0.0, 1.0, "-", ""))
    if classified is not None:
        aero = classified.aero_gain_margin_db
        items.append(("aero_gain_margin", np.inf if aero is None else aero,
                      pick(gm_req, criteria.aero_gain_margin_db), "dB",
                      "no low-frequency gain-reduction crossing" if aero is None else ""))  # fmt: skip
        rgm = classified.rigid_gain_margin_db
        items.append(("rigid_gain_margin", np.inf if rgm is None else rgm,
                      pick(gm_req, criteria.rigid_gain_margin_db), "dB",
                      "no phase crossover above the rigid crossover" if rgm is None else ""))  # fmt: skip
        rpm = classified.rigid_phase_margin_deg
        items.append(("rigid_phase_margin", np.nan if rpm is None else rpm,
                      pick(pm_req, criteria.phase_margin_deg), "deg",
                      "no rigid gain crossover found" if rpm is None else ""))  # fmt: skip
        for m in classified.modes:
            bend = m.kind == "bending"
            if m.stabilisation == "gain":
                req = pick(
                    gm_req, criteria.flex_gain_margin_db if bend else criteria.slosh_gain_margin_db
                )
                items.append((f"{m.name}.gain_stabilised", m.margin, req, "dB", ""))
            else:
                req = pick(
                    pm_req,
                    criteria.flex_phase_margin_deg if bend else criteria.slosh_phase_margin_deg,
                )
                items.append((f"{m.name}.phase_stabilised", m.margin, req, "deg", ""))
    if delay_margin is not None:
        items.append(("delay_margin", delay_margin, criteria.delay_margin_s, "s", ""))
    if disk_gain_margin_db is not None:
        items.append(("disk_gain_margin", disk_gain_margin_db, criteria.disk_margin_db, "dB", ""))
    out = []
    for name, value, req, unit, note in items:
        ok = bool(np.isfinite(value) or value == np.inf) and bool(value >= req)
        if not stable:
            ok = False
            note = (note + "; " if note else "") + "closed loop unstable"
        out.append(CriterionVerdict(name, float(value), float(req), unit, ok, note))
    return tuple(out)
