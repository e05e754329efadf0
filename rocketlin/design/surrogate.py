"""Fast, approximate margins of a candidate law on the channels' grid, for optimisers.

The design loops evaluate hundreds of candidate laws per slice. This module gives each one in
about a millisecond, from L(jω) on the channels' pole-aware grid (:mod:`rocketlin.design.law`):

* **crossings** from sign changes of log|L| (gain) and of Im L with Re L < 0 (phase) between
  grid points, interpolated linearly (log-frequency for gain crossings); ω = 0 is checked when
  L(0) is finite;
* **mode bands** resampled around each peak and each smallest phase distance (the engine
  refines those extrema; a grid alone is optimistic for lightly damped lobes);
* **classification** by the margins engine's documented rule (:mod:`rocketlin.analysis.classify`:
  mode bands, rigid region below the lowest band, aero gain margin below the rigid crossover,
  rigid gain margin the first gain-increase phase crossover above it, gain- or
  phase-stabilised modes);
* **stability** from the closed-loop eigenvalues of the loop's state space with the delay
  replaced by a diagonal Padé approximant whose phase error stays below 0.5° up to the highest
  frequency where |L| ≥ 1 (Baker & Graves-Morris bound, :func:`rocketlin.blocks.pade_valid_frequency`);
  for sampled channels, of the loop's exact bilinear prototype (:mod:`rocketlin.design.sampled`).

It is a surrogate: every design this package returns is verified by the margins engine
(:func:`rocketlin.analysis.vehicle.slice_margins`); the surrogate only steers the search.

A phase-stabilised mode's slack is also capped by (peak − 1 dB)/6: a lobe that shrinks towards
0 dB is about to become a gain-stabilised mode failing its −6 dB requirement (the criteria of
docs/theory/margins.md jump there), and the optimiser should see that coming. With ``intents`` a mode is
judged by the chosen rule whatever its peak, which makes the slacks continuous for optimisers.

Each criterion gets a normalised **slack** (value − required)/scale, with scale 6 dB for gain
margins, 30° for phase margins and max(required, 10 ms) for the delay margin; the **merit** of a
law is its smallest slack for a stable closed loop (squashed into (−1, −0.9] below −0.9) and
−1 − 10·max(Re λ/|λ|) over the unstable closed-loop poles otherwise, so any stable law ranks
above any unstable one and an optimiser sees progress on both sides.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

from .._frozen import value_object
from ..analysis import disk_from_alpha
from ..blocks import pade, pade_valid_frequency
from ..vehicle.model import Criteria
from ._bands import mode_bands
from ._results import ToDict
from .channels import LoopChannels
from .law import DesignLaw, loop_response, loop_state_space, path_responses, with_drift
from .sampled import law_axis, prototype_channels

__all__ = ["GridVerdict", "GridMargins", "grid_margins", "slack_scale"]

_PHASE_FLOOR = 1e-4
_PHASE_PEAK_DB = 1.0  # a phase-stabilised mode's peak must stay this far above 0 dB (slack)
_PADE_TOL = np.radians(0.5)


def slack_scale(unit: str, required: float) -> float:
    """Scale of the normalised slack for a criterion in ``unit`` (module docstring).

    Parameters
    ----------
    unit : str
        Unit of the criterion: 'dB', 'deg' or 's'.
    required : float
        Required value, in ``unit``.

    Returns
    -------
    float
        The value difference, in ``unit``, that counts as a slack of 1.
    """
    if unit == "dB":
        return 6.0
    if unit == "deg":
        return 30.0
    return max(float(required), 0.01)


@value_object
@dataclass(frozen=True)
class GridVerdict(ToDict):
    """One criterion on the grid: value, requirement (``unit``), pass flag, normalised slack.

    Attributes
    ----------
    name : str
        Criterion name.
    value : float
        The surrogate's value, in ``unit``.
    required : float
        Required value, in ``unit``.
    unit : str
        'dB', 'deg' or 's'.
    passed : bool
        True when met.
    slack : float
        Normalised slack, dimensionless (≥ 0 when met; :func:`slack_scale`).
    """

    name: str
    value: float
    required: float
    unit: str
    passed: bool
    slack: float


@value_object
@dataclass(frozen=True)
class GridMargins(ToDict):
    """Surrogate margins of one law on one slice (module docstring).

    Attributes
    ----------
    stable : bool
    growth : float
        max Re λ/|λ| over unstable closed-loop poles, dimensionless (0 when stable).
    rigid_crossover : float
        rad/s (nan if none).
    rigid_phase_margin_deg, aero_gain_margin_db, rigid_gain_margin_db : float
        Rigid phase margin (deg), aero and rigid gain margins (dB); nan (PM) or inf (GMs)
        where the item does not exist.
    modes : tuple of (name, stabilisation, margin, peak_db)
    verdicts : tuple of GridVerdict
    """

    stable: bool
    growth: float
    rigid_crossover: float
    rigid_phase_margin_deg: float
    aero_gain_margin_db: float
    rigid_gain_margin_db: float
    modes: tuple[tuple[str, str, float, float], ...]
    verdicts: tuple[GridVerdict, ...]

    @property
    def worst(self) -> GridVerdict | None:
        """The verdict with the smallest slack (the binding criterion)."""
        return min(self.verdicts, key=lambda v: v.slack, default=None)

    @property
    def passed(self) -> bool:
        """Stable and every verdict passes."""
        return self.stable and all(v.passed for v in self.verdicts)

    @property
    def merit(self) -> float:
        """Scalar figure of merit (module docstring); ≥ 0 when every criterion is met."""
        if not self.stable:
            return -1.0 - 10.0 * self.growth
        worst = self.worst
        s = worst.slack if worst is not None else 1.0
        if s > -0.9:
            return float(s)
        return float(-0.9 - 0.1 * (1.0 - np.exp(s + 0.9)))


# ----------------------------------------------------------------------------- crossings
def _crossings(w: np.ndarray, lv: np.ndarray, l0: complex | None):
    """Gain and phase crossings on the grid: lists of (ω, |L|, phase deg)."""
    mag = np.abs(lv)
    logm = np.log(np.maximum(mag, 1e-300))
    gains = []
    idx = np.flatnonzero(np.sign(logm[:-1]) * np.sign(logm[1:]) < 0)
    for i in idx:
        f = logm[i] / (logm[i] - logm[i + 1])
        wc = float(np.exp(np.log(w[i]) + f * (np.log(w[i + 1]) - np.log(w[i]))))
        ph0 = np.angle(lv[i])
        dph = np.angle(lv[i + 1] / lv[i])
        gains.append((wc, 1.0, float(np.degrees(ph0 + f * dph))))
    phases = []
    im, re = lv.imag, lv.real
    idx = np.flatnonzero(np.sign(im[:-1]) * np.sign(im[1:]) < 0)
    for i in idx:
        f = im[i] / (im[i] - im[i + 1])
        r = re[i] + f * (re[i + 1] - re[i])
        if r < 0 and -r >= _PHASE_FLOOR:
            phases.append((float(w[i] + f * (w[i + 1] - w[i])), float(-r), -180.0))
    if l0 is not None and np.isfinite(l0) and l0.real < 0 and -l0.real >= _PHASE_FLOOR:
        phases.insert(0, (0.0, float(-l0.real), -180.0))
    return gains, phases


def _band_samples(channels, law, w, lv, bands, refine):
    """(L, |L|) samples of each band, with extra points around its peak and its smallest phase
    distance when ``refine`` (one response evaluation for all bands)."""
    base, extra = [], []
    for _, lo, hi in bands:
        sel = (w >= lo) & (w <= hi)
        wb, lb = w[sel], lv[sel]
        mb = np.abs(lb)
        base.append((lb, mb))
        pts = []
        if refine and lb.size:
            dist = np.where(mb >= 1.0, _phase_distance(lb), np.inf)
            for i in {int(np.argmax(mb)), int(np.argmin(dist))}:
                a, b = wb[max(i - 1, 0)], wb[min(i + 1, wb.size - 1)]
                if b > a:
                    pts.append(np.linspace(a, b, 18)[1:-1])
        extra.append(np.concatenate(pts) if pts else np.zeros(0))
    sizes = [e.size for e in extra]
    if not sum(sizes):
        return base
    le = loop_response(channels, law, np.concatenate(extra))
    out, off = [], 0
    for (lb, _), n in zip(base, sizes, strict=True):
        l2 = np.concatenate([lb, le[off : off + n]])
        out.append((l2, np.abs(l2)))
        off += n
    return out


def _phase_distance(lv: np.ndarray) -> np.ndarray:
    ph = np.degrees(np.angle(lv))
    return np.abs((ph + 360.0) % 360.0 - 180.0)


def _wrap(deg: float) -> float:
    return float((deg + 180.0) % 360.0 - 180.0)


# ----------------------------------------------------------------------------- stability
@lru_cache(maxsize=256)
def _pade_abcd(tau: float, order: int):
    p = pade(tau, order)
    return tuple(np.asarray(x) for x in (p.A, p.B, p.C, p.D))


def closed_loop_growth(channels: LoopChannels, law: DesignLaw, omega_top: float) -> float:
    """max Re λ/|λ| over closed-loop poles with Re λ > 0 (0 when stable); Padé delay."""
    if channels.sample_period is not None:
        # the discrete closed loop is stable iff its bilinear prototype is (design/sampled.py)
        filters = law_axis(channels, np.zeros(1), law.filters)[1]
        channels, law = prototype_channels(channels), replace(law, filters=filters)
    A, b, c, d = loop_state_space(channels, law)
    tau = channels.delay
    if tau > 0:
        order = 12
        for n in range(2, 13):
            if pade_valid_frequency(tau, n, phase_tolerance=_PADE_TOL) >= omega_top:
                order = n
                break
        pa, pb, pc, pd = _pade_abcd(float(tau), order)
        n1, n2 = pa.shape[0], A.shape[0]
        big = np.zeros((n1 + n2, n1 + n2))
        big[:n1, :n1] = pa
        big[n1:, :n1] = np.outer(b, pc[0])
        big[n1:, n1:] = A
        b2 = np.concatenate([pb[:, 0], b * pd[0, 0]])
        c = np.concatenate([d * pc[0], c])
        d = d * pd[0, 0]
        A, b = big, b2
    acl = A - np.outer(b, c) / (1.0 + d)
    lam = np.linalg.eigvals(acl)
    scale = np.maximum(np.abs(lam), 1e-9)
    rel = lam.real / scale
    tol = 1e-9
    bad = rel[lam.real > tol * np.maximum(scale, 1.0)]
    return float(bad.max()) if bad.size else 0.0


# ----------------------------------------------------------------------------- margins
def grid_margins(
    channels: LoopChannels,
    law: DesignLaw,
    criteria: Criteria,
    *,
    dispersed: bool = False,
    response: np.ndarray | None = None,
    intents: dict[str, str] | None = None,
    stability: bool = True,
    refine: bool = True,
) -> GridMargins:
    """Surrogate margins and criteria of ``law`` on ``channels`` (module docstring).

    Parameters
    ----------
    channels : LoopChannels
    law : DesignLaw
    criteria : Criteria
    dispersed : bool
        Judge gain and phase margins against the dispersed requirements.
    response : ndarray, optional
        L(jω) on ``channels.omega`` when already computed.
    intents : dict, optional
        Mode name → ``'gain'`` or ``'phase'``: judge that mode as gain- or phase-stabilised
        whatever its peak (optimisers; module docstring). A phase intent also requires the
        peak to stay ≥ +1 dB, so the mode really is phase-stabilised when it passes.
    stability : bool
        Compute the closed-loop eigenvalues; False assumes a stable closed loop (finite
        differences around a point already known to be stable).
    refine : bool
        Resample each mode band around its peak and its smallest phase distance (16 points
        between the neighbouring grid points), as the engine refines its extrema.
    """
    w = np.asarray(channels.omega)
    lv = loop_response(channels, law) if response is None else np.asarray(response)
    l0 = None
    g = with_drift(channels, law.gains)
    h0_nav = channels.H0_nav if channels.has_nav else 0.0
    if not (g.ki or g.kv) and np.all(np.isfinite(channels.H0)) and np.isfinite(h0_nav):
        nu0, filters0 = law_axis(channels, np.zeros(1), law.filters)
        f0 = path_responses(filters0, nu0, t=channels.t)
        l0 = complex(
            f0["command"][0]
            * (
                g.kp * f0["attitude"][0] * channels.H0[0]
                + g.kd * f0["rate"][0] * channels.H0[1]
                + g.ka * f0["accel"][0] * channels.H0[2]
                + h0_nav
            )
        )
    gains, phases = _crossings(w, lv, l0)
    drift = channels.modes.drift_frequency
    if drift > 0:
        gains = [c for c in gains if c[0] >= drift]
        phases = [c for c in phases if c[0] >= drift]
    bands = mode_bands(channels.modes)
    first_band = min((lo for _, lo, _ in bands), default=np.inf)

    def in_band(f: float) -> bool:
        return any(lo <= f <= hi for _, lo, hi in bands)

    rigid_g = [c for c in gains if c[0] < first_band and not in_band(c[0])]
    w_c = max((c[0] for c in rigid_g), default=np.nan)
    pm = min((_wrap(180.0 + c[2]) for c in rigid_g), default=np.nan)
    aero = np.inf
    rgm = np.inf
    for f, m, _ in phases:
        if in_band(f) or not np.isfinite(w_c):
            continue
        db = 20.0 * np.log10(m)
        if f < w_c and db > 0:
            aero = min(aero, db)
        elif f > w_c and db < 0 and not np.isfinite(rgm):
            rgm = -db
    modes = []
    samples = _band_samples(channels, law, w, lv, bands, refine)
    for (mode, lo, hi), (lb, mb) in zip(bands, samples, strict=True):
        if lb.size == 0:
            continue
        peak = float(mb.max())
        peak_db = 20.0 * np.log10(max(peak, 1e-300))
        intent = (intents or {}).get(mode.name)
        if intent == "gain" or (intent is None and peak < 1.0):
            modes.append((mode.name, mode.kind, "gain", -peak_db, peak_db))
            continue
        if peak < 1.0:  # phase intent below 0 dB: continue the phase distance from the peak
            modes.append((mode.name, mode.kind, "phase",
                          float(_phase_distance(lb[[int(np.argmax(mb))]])[0]), peak_db))  # fmt: skip
            continue
        dist = np.where(mb >= 1.0, _phase_distance(lb), np.inf)
        best = float(dist.min())
        for f, _, ph in gains:
            if lo <= f <= hi:
                best = min(best, abs(_wrap(ph + 180.0)))
        if any(lo <= f <= hi and m >= 1.0 for f, m, _ in phases):
            best = 0.0
        modes.append((mode.name, mode.kind, "phase", best, peak_db))

    top = max([c[0] for c in gains] + [1.0])
    growth = closed_loop_growth(channels, law, 1.2 * top) if stability else 0.0
    stable = growth == 0.0
    verdicts = _verdicts(criteria, dispersed, stable, aero, rgm, pm, modes, gains, lv,
                         criteria.min_crossover_at(channels.t), w_c)  # fmt: skip
    return GridMargins(
        stable=stable,
        growth=growth,
        rigid_crossover=float(w_c),
        rigid_phase_margin_deg=float(pm),
        aero_gain_margin_db=float(aero),
        rigid_gain_margin_db=float(rgm),
        modes=tuple((n, s, float(m), float(p)) for n, _, s, m, p in modes),
        verdicts=verdicts,
    )


def _verdicts(criteria, dispersed, stable, aero, rgm, pm, modes, gains, lv, floor=0.0, w_c=np.nan):
    gm_req = criteria.dispersed_gain_margin_db if dispersed else None
    pm_req = criteria.dispersed_phase_margin_deg if dispersed else None
    items = [
        ("aero_gain_margin", aero, gm_req or criteria.aero_gain_margin_db, "dB"),
        ("rigid_gain_margin", rgm, gm_req or criteria.rigid_gain_margin_db, "dB"),
        ("rigid_phase_margin", pm, pm_req or criteria.phase_margin_deg, "deg"),
    ]
    peak_of = {}
    for name, kind, stab, margin, peak_db in modes:
        bend = kind == "bending"
        peak_of[f"{name}.{stab}_stabilised"] = peak_db
        if stab == "gain":
            req = gm_req or (
                criteria.flex_gain_margin_db if bend else criteria.slosh_gain_margin_db
            )
            items.append((f"{name}.gain_stabilised", margin, req, "dB"))
        else:
            req = pm_req or (
                criteria.flex_phase_margin_deg if bend else criteria.slosh_phase_margin_deg
            )
            items.append((f"{name}.phase_stabilised", margin, req, "deg"))
    if floor > 0 and not dispersed:  # the phase's minimum crossover is a nominal requirement
        items.append(("rigid_crossover", w_c, floor, "rad/s"))
    if criteria.delay_margin_s > 0:
        dm = min(
            (np.radians(_wrap(180.0 + ph) % 360.0) / f for f, _, ph in gains if f > 0),
            default=np.inf,
        )
        items.append(("delay_margin", dm, criteria.delay_margin_s, "s"))
    if criteria.disk_margin_db > 0:
        peak = float(np.max(np.abs(1.0 / (1.0 + lv) - 0.5))) if lv.size else 0.0
        gm_disk = disk_from_alpha(1.0 / peak if peak > 0 else np.inf, 0.0)[0]
        items.append(("disk_gain_margin", gm_disk, criteria.disk_margin_db, "dB"))
    out = []
    for name, value, req, unit in items:
        value = float(value)
        if np.isnan(value):
            slack = -1.0
        elif np.isinf(value):
            slack = 2.0 if value > 0 else -2.0
        else:
            slack = min((value - req) / slack_scale(unit, req), 2.0)
        peak = peak_of.get(name)
        if name.endswith(".phase_stabilised") and peak is not None:
            slack = min(slack, (peak - _PHASE_PEAK_DB) / 6.0)
        ok = (
            stable
            and bool(value >= req)
            and not (name.endswith(".gain_stabilised") and peak_of.get(name, -np.inf) >= 0.0)
            and not (name.endswith(".phase_stabilised") and peak_of.get(name, 1.0) < 0.0)
        )
        out.append(GridVerdict(name, value, float(req), unit, ok, float(slack)))
    return tuple(out)
