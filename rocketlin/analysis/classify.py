"""Classify crossings into the margins a launch-vehicle control engineer signs (docs/theory/margins.md).

**Every crossing is judged.** Each gain and phase crossover of the loop belongs to exactly one
item, listed in ``ClassifiedMargins.categories``:

* ``'drift'``: below ``drift_frequency`` (the translation loop; flagged, never a rigid margin);
* ``'rigid'``: the rigid crossover, the other crossings outside the mode lobes below the first
  bending lobe above it, and in any case the lowest phase crossover above the rigid crossover
  outside every lobe (the **rigid gain margin**, gain increase: the smallest of these);
* ``'aero'``: phase crossovers with |L| > 1 below the rigid crossover (the **aero gain margin**,
  gain reduction; at ω = 0 for an aero-unstable rigid loop). A loop with an integrator has
  |L(0)| = ∞: its ω = 0 point is listed as ``'aero'`` with an infinite margin, stated as such;
* a **mode** name: the crossings inside the mode's own lobe (below);
* ``'flex'``: everything else above the first mode lobe (**high-frequency flex**: modes not
  listed, truncated, or the gaps between lobes), judged with the bending criteria.

**The mode's own lobe.** Each listed mode is identified with one open-loop pole pair of L — its
loaded (coupled) resonance, which can sit far from the data frequency — by the pole's
participation in the mode's generalised coordinates (the states named ``<mode>.…``):
``p_ij = |v_ij w̄_ij| / Σ_i |v_ij w̄_ij|`` from the right and left eigenvectors (Pérez-Arriaga,
Verghese & Schweppe, IEEE TPAS 101, 1982; invariant to state scaling). Pairs are assigned greedily
by decreasing participation, one pole pair per mode (the pair with the larger share owns the
lobe when two modes couple: lobe ownership). Without state names the nearest lightly damped pole
pair in frequency is used (a documented fallback). The lobe is the true local maximum of |L|
nearest the pole's damped frequency, extended on each side to the nearer of (i) the valley
(smallest |L|) before the neighbouring mode's peak, at most a factor 1.5 from the peak, and
(ii) the first frequency where |L| < 1 and the mode's pole-pair term no longer dominates the
rest of the loop (|T| ≤ |L − T|). The rigid crossover always stays rigid (a lobe reaching it is
cut there).

**Coinciding peaks** (lobe ownership between coupled, near-equal pole pairs). Two tanks with one
data frequency (lox1/fuel1) give the loop one coupled pair, which makes the peak, and one
uncoupled pair beside it with (near) zero residue; a mode folded by sampling can land beside
another mode's resonance. When the peak searches of several modes end on the same local maximum
of |L|, the lobe belongs to the mode whose pole-pair term is the largest at the peak (the pair
that makes the peak, which the participation assigned to that mode; equal terms: the larger
participation share). The others get no lobe ('none', n/a) with a note naming the owner: the
peak and its crossings are judged once, with the owner, and none is lost.

**Sampled loops** (L in z): the loop's own poles are the z-plane eigenvalues, mapped to
s = ln z / T (principal branch, so folded into |Im s| ≤ π/T) for the identification, the lobe
search and the damping ratio; a mode above the Nyquist frequency is found at its alias. A mode
folded near a multiple of the sample rate has a large damping ratio at its alias and is then no
lightly damped pair (not visible at the sample instants).

* **gain stabilised** (peak < 0 dB): margin = −peak (dB) at the local maximum;
* **phase stabilised** (peak ≥ 0 dB): the lobe's arcs with |L| ≥ 1 (between its 0 dB crossings,
  or the lobe edges). An arc whose continuous phase passes a critical phase −180° + k·360° between
  its ends encircles the critical point: its margin is **negative**, −(the phase rotation that
  brings the nearer end back to that critical phase). Otherwise the margin is the smallest phase
  distance of the arc from the critical phases (degrees, ≥ 0). The lobe's margin is the smallest
  over its arcs; its phase crossovers with |L| < 1 give the lobe's gain margin (also judged).
* **mode-frequency uncertainty** (relative ±u per mode kind, from the criteria): the mode's pole
  pair term r/(s − λ) + r̄/(s − λ̄) of the exact partial-fraction form of L is replaced by the
  frequency-scaled term at s/(1 + δ) (same peak and shape, moved against the rest of the loop) and
  the margin is minimised over δ ∈ [−u, u] by bounded Brent search on each side of 0 plus the
  ends; each evaluation is exact (no frequency grid interpolation).

The **rigid crossover** is the gain crossover of L nearest the 0 dB crossing of the loop with the
identified mode terms removed (the highest falling one below the first bending resonance), so a
slosh lobe at or below it never swallows it.

**No false pass** (:func:`~rocketlin.analysis.evaluate_criteria`, in `verdicts.py`, re-exported here): each verdict has a ``status`` 'pass', 'fail' or
'n/a'. A required margin that is absent or not finite fails with its reason; 'n/a' is used only
where the criterion cannot apply, and the note names the rule. An unstable closed loop fails
``closed_loop_stable`` and the others are marked descriptive; :func:`explain_instability` names
the unstable closed-loop poles and the item whose lobe holds them.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from .._frozen import value_object
from ..errors import AnalysisError
from ..vehicle.model import ModeSet
from ._local import LocalResponse, WindowBatch
from ._results import ToDict
from .crossings import Crossing, Crossings
from .response import PreparedLoop
from .verdicts import CriterionVerdict, evaluate_criteria  # re-exported (moved there)

__all__ = [
    "LoopMode",
    "LoopModes",
    "ModeMargin",
    "ItemMargin",
    "UnstablePole",
    "ClassifiedMargins",
    "CriterionVerdict",
    "classify_margins",
    "evaluate_criteria",
    "explain_instability",
]

_LIGHT = 0.3  # largest damping ratio of a pole pair that can be a mode's loaded resonance
_MIN_SHARE = 0.05  # smallest participation share that associates a pole with a mode
_LOBE_SPAN = 1.5  # a lobe reaches at most this factor from its peak
_N_LOBE = 600  # samples per lobe (then refined)
_N_PEAK = 801  # samples of a mode's peak search window
_BAND = 24  # first band of the outward peak search (samples each side of ω0)


@value_object
@dataclass(frozen=True)
class LoopMode(ToDict):
    """A structural or slosh mode seen by the loop.

    Attributes
    ----------
    name : str
        Also the prefix of its generalised coordinates in the loop's state names
        (``<name>.q``, ``<name>.pitch.x``, …).
    kind : {'bending', 'slosh'}
    frequency : float
        Data (uncoupled) ω_i in rad/s.
    damping : float
        Damping ratio ζ_i, dimensionless.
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


@value_object
@dataclass(frozen=True)
class LoopModes(ToDict):
    """Mode information for classification.

    Attributes
    ----------
    modes : tuple of LoopMode
    drift_frequency : float
        rad/s; crossings below it belong to the drift loop (0: no drift loop).
    band : float
        Kept for compatibility; the lobes come from the loop's own poles (module docstring).
    states : tuple of str or None
        State names of the loop, in its state order (a LinearSystem's are taken automatically by
        :func:`~rocketlin.analysis.stability_margins`); None: identify modes by frequency.
    """

    modes: tuple[LoopMode, ...] = ()
    drift_frequency: float = 0.0
    band: float = 0.1
    states: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "modes", tuple(self.modes))
        if self.states is not None:
            object.__setattr__(self, "states", tuple(str(s) for s in self.states))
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


@value_object
@dataclass(frozen=True)
class ModeMargin(ToDict):
    """Margin of one bending or slosh mode, judged at its own lobe (module docstring).

    Attributes
    ----------
    name, kind : str
    frequency : float
        Data (uncoupled) ω_i, rad/s.
    band : tuple of float
        (lower, upper) frequencies of the mode's lobe, rad/s ((nan, nan) without a lobe).
    peak_db : float
        20·log10|L| at the lobe's local maximum, dB (nan without a lobe).
    peak_frequency : float
        rad/s.
    stabilisation : {'gain', 'phase', 'none'}
        'none': no pole pair of the loop belongs to the mode, or it makes no local maximum.
    margin : float
        −peak_db (dB) when gain stabilised; signed phase margin of the lobe (degrees, negative
        when it encircles) when phase stabilised; nan for 'none'.
    margin_frequency : float
        rad/s where the margin is attained.
    loaded_frequency, loaded_damping : float
        |λ| (rad/s) and −Re λ/|λ| of the mode's pole pair in the loop (nan when none).
    participation : float
        Share of the pole's participation in the mode's coordinates (0–1; nan by frequency).
    gain_margin_db : float
        Phase stabilised: smallest −20·log10|L| over the lobe's phase crossovers with |L| < 1
        (inf when none); gain stabilised: equal to ``margin``.
    uncertainty : float
        Relative frequency uncertainty u applied (0: none).
    worst_margin : float
        Smallest margin (same unit) over δ ∈ [−u, u]; equal to ``margin`` when u = 0.
    worst_scale : float
        1 + δ at the worst case; dimensionless.
    note : str
    """

    name: str
    kind: str
    frequency: float
    band: tuple[float, float]
    peak_db: float
    peak_frequency: float
    stabilisation: Literal["gain", "phase", "none"]
    margin: float
    margin_frequency: float
    loaded_frequency: float = float("nan")
    loaded_damping: float = float("nan")
    participation: float = float("nan")
    gain_margin_db: float = float("inf")
    uncertainty: float = 0.0
    worst_margin: float = float("nan")
    worst_scale: float = 1.0
    note: str = ""


@value_object
@dataclass(frozen=True)
class ItemMargin(ToDict):
    """High-frequency flex crossings outside every mode lobe.

    Attributes
    ----------
    phase_margin_deg : float or None
        Smallest PM over its gain crossovers (None when it has none).
    phase_frequency : float or None
    gain_margin_db : float or None
        Smallest GM over its phase crossovers (dB; None when none).
    gain_frequency : float or None
    count : int
        Crossings in the item.
    """

    phase_margin_deg: float | None
    phase_frequency: float | None
    gain_margin_db: float | None
    gain_frequency: float | None
    count: int


@value_object
@dataclass(frozen=True)
class UnstablePole(ToDict):
    """One unstable closed-loop pole (upper half plane) and the item that causes it.

    Attributes
    ----------
    pole : complex
        rad/s (s-plane; log(z)/Δt for discrete loops).
    frequency : float
        |Im| rad/s (|pole| for a real pole).
    item : str
        Category whose frequency range holds it ('aero', 'rigid', a mode, 'flex', 'drift').
    explanation : str
    """

    pole: complex
    frequency: float
    item: str
    explanation: str


@value_object
@dataclass(frozen=True)
class ClassifiedMargins(ToDict):
    """Engineer margins of one loop (module docstring). None where the item does not exist.

    Attributes
    ----------
    rigid_crossover : Crossing or None
        The rigid-body gain crossover (the one the phase margin is read at).
    rigid_phase_margin_deg : float or None
        Phase margin at the rigid crossover, deg.
    aero_gain_margin_db : float or None
        Gain reduction available, dB (positive when the loop tolerates a reduction; inf for an
        integrator at DC).
    aero_frequency : float or None
        Frequency of the aero (low-frequency) phase crossover, rad/s.
    rigid_gain_margin_db : float or None
        Gain increase available at the rigid phase crossover above the crossover, dB.
    rigid_gm_frequency : float or None
        Frequency of that phase crossover, rad/s.
    modes : tuple of ModeMargin
    drift_crossings : tuple of Crossing
    categories : tuple of str
        Item of each crossing of ``Crossings.all`` (same order): 'drift', 'rigid', 'aero', a mode
        name or 'flex' (never unjudged).
    flex : ItemMargin
        The high-frequency flex item.
    integrator : bool
        The loop has a pole at s = 0 (|L(0)| infinite).
    phase_crossovers_above_crossover : int
        Phase crossovers above the rigid crossover, all items.
    instability : tuple of UnstablePole
        Filled by :func:`explain_instability` (empty for a stable loop).
    notes : tuple of str
    drift_frequency : float
        rad/s, as classified.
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
    flex: ItemMargin = ItemMargin(None, None, None, None, 0)
    integrator: bool = False
    phase_crossovers_above_crossover: int = 0
    instability: tuple[UnstablePole, ...] = ()
    notes: tuple[str, ...] = ()
    drift_frequency: float = 0.0

    def item_of(self, frequency: float) -> str:
        """Item owning a frequency (rad/s), by the same rules as the crossings."""
        return _Partition.from_classified(self).item(frequency)


# --------------------------------------------------------------------- modal decomposition
@dataclass(frozen=True)
class _Modal:
    """Poles (s-plane, rad/s), residues of G in x, right/left eigenvectors' participation."""

    lam_x: np.ndarray  # eigenvalues of A (s or z)
    lam_s: np.ndarray  # as s-plane values
    res: np.ndarray
    part: np.ndarray  # (n_states, n_poles) participation shares


def _modal(pl: PreparedLoop) -> _Modal:
    """Poles, residues and participation from the loop's own eigendecomposition (computed once
    per prepared loop: :attr:`PreparedLoop.eigenvectors`)."""
    lam, V, W = pl.eigenvectors
    if lam.size == 0:
        e = np.zeros(0, complex)
        return _Modal(e, e, e, np.zeros((0, 0)))
    if pl.path == "modal" and pl.residues.size == lam.size:
        res = np.asarray(pl.residues)  # the preparation's own, (c V)ᵢ (V⁻¹ b)ᵢ
    else:
        res = (np.asarray(pl.c) @ V) * (W @ np.asarray(pl.b))
    p = np.abs(V * W.T)
    p = p / np.maximum(p.sum(axis=0, keepdims=True), 1e-300)
    if pl.dt is None:
        lam_s = lam
    else:
        lam_s = np.log(np.where(np.abs(lam) > 1e-300, lam, 1e-300)) / pl.dt
    return _Modal(lam, lam_s, res, p)


@dataclass(frozen=True)
class _Resonance:
    index: int  # pole index (upper half plane)
    share: float


def _identify(modes: LoopModes, md: _Modal, n_states: int) -> dict[str, _Resonance]:
    ls = md.lam_s
    cand = np.flatnonzero(
        (ls.imag > 0) & (np.abs(ls) > 0) & (-ls.real / np.maximum(np.abs(ls), 1e-300) < _LIGHT)
    )
    out: dict[str, _Resonance] = {}
    if cand.size == 0 or not modes.modes:
        return out
    states = modes.states if modes.states is not None and len(modes.states) == n_states else None
    if states is not None:
        pairs = []
        for m in modes.modes:
            rows = [i for i, s in enumerate(states) if s.startswith(f"{m.name}.")]
            if not rows:
                continue
            share = md.part[rows][:, cand].sum(axis=0)
            pairs += [(float(sh), m.name, int(j)) for sh, j in zip(share, cand, strict=True)]
        used: set[int] = set()
        for sh, name, j in sorted(pairs, reverse=True):
            if sh < _MIN_SHARE or name in out or j in used:
                continue
            out[name] = _Resonance(j, sh)
            used.add(j)
        return out
    # every (mode, pole) pair by increasing distance (ties: by name, then pole index, as a
    # sort of (distance, name, index) tuples), assigned greedily
    names = [m.name for m in modes.modes]
    dist = np.abs(np.log(np.abs(ls[cand])[None, :] / np.array([m.frequency for m in modes.modes],
                                                              dtype=float)[:, None]))  # fmt: skip
    rank = np.argsort(np.argsort(np.array(names, dtype=object), kind="stable"), kind="stable")
    mi, ci = np.meshgrid(np.arange(len(names)), np.arange(cand.size), indexing="ij")
    keep = dist.ravel() <= np.log(1.5)
    mi, ci, d = mi.ravel()[keep], ci.ravel()[keep], dist.ravel()[keep]
    order = np.lexsort((cand[ci], rank[mi], d))
    used = set()
    for k in order:
        name, j = names[mi[k]], int(cand[ci[k]])
        if name in out or j in used:
            continue
        out[name] = _Resonance(j, float("nan"))
        used.add(j)
        if len(out) == len(names):
            break
    return out


def _pair_term(pl: PreparedLoop, lam_x: complex, r: complex, w: np.ndarray) -> np.ndarray:
    """The pole pair's term r/(x − λ) + conj, times the loop's delay factor, at ω (rad/s)."""
    x = np.exp(1j * w * pl.dt) if pl.dt is not None else 1j * w
    t = r / (x - lam_x) + np.conj(r) / (x - np.conj(lam_x))
    if pl.dt is None:
        return t * np.exp(-1j * w * pl.delay) if pl.delay else t
    return t * x ** (-pl.delay_samples) if pl.delay_samples else t


def _scaled_term(pl: PreparedLoop, lam_s: complex, r: complex, scale: float):
    """(pole in x, residue) of the term scaled in frequency: T(s/scale)."""
    if pl.dt is None:
        return lam_s * scale, r * scale
    return np.exp(lam_s * scale * pl.dt), r  # discrete: pole moved, residue kept


# --------------------------------------------------------------------- lobe analysis
def _phase_distance(lv: np.ndarray) -> np.ndarray:
    ph = np.degrees(np.angle(lv))
    return np.abs((ph + 180.0 + 180.0) % 360.0 - 180.0)


def _zoom_max(fun, a: float, b: float, rounds: int = 7, n: int = 33) -> tuple[float, float]:
    """Maximum of a vectorised ``fun`` on [a, b] by successive finer grids around the best
    sample (each round shrinks the bracket by (n − 1)/2); returns (x, fun(x))."""
    best_x, best_f = a, -np.inf
    for _ in range(rounds):
        x = np.linspace(a, b, n)
        f = fun(x)
        j = int(np.argmax(f))
        if f[j] > best_f:
            best_x, best_f = float(x[j]), float(f[j])
        a, b = x[max(j - 1, 0)], x[min(j + 1, n - 1)]
        if b - a <= 1e-15 * max(abs(b), 1e-300):
            break
    return best_x, best_f


def _local_peak(resp, w0: float, half: float) -> tuple[float, float] | None:
    """The local maximum of |L| nearest ω0 in ω0·[1 − half, 1 + half]: (ω, |L|), or None."""
    w = np.linspace(w0 * (1 - half), w0 * (1 + half), 801)
    mag = np.abs(resp(w))
    i = np.flatnonzero((mag[1:-1] >= mag[:-2]) & (mag[1:-1] >= mag[2:])) + 1
    if i.size == 0:
        return None
    j = i[np.argmin(np.abs(w[i] - w0))]
    wp, mp = _zoom_max(lambda x: np.abs(resp(x)), w[j - 1], w[j + 1])
    if mp < mag[j]:
        wp, mp = w[j], mag[j]
    return float(wp), float(mp)


def _valley(resp, a: float, b: float) -> float:
    """Frequency of the smallest |L| on [a, b] (log-spaced samples, then golden refinement)."""
    if not b > a:
        return a
    w = np.geomspace(max(a, 1e-12), b, 401)
    mag = np.abs(resp(w))
    j = int(np.argmin(mag))
    if 0 < j < w.size - 1:
        x, _ = _zoom_max(lambda x: -np.abs(resp(x)), w[j - 1], w[j + 1], rounds=4)
        return float(x)
    return float(w[j])


def _dominance_edge(resp, term, w0: float, limit: float) -> float:
    """First frequency from ω0 towards ``limit`` where the mode's pair term no longer dominates
    the rest of the loop (|T| ≤ |L − T|) while |L| < 1; ``limit`` if there is none."""
    if limit == w0:
        return limit
    w = np.geomspace(w0, limit, 401)
    lv, t = resp(w), term(w)
    off = (np.abs(t) <= np.abs(lv - t)) & (np.abs(lv) < 1.0)
    i = np.flatnonzero(off)
    return float(w[i[0]]) if i.size else float(limit)


# ---- the same searches for many modes at once (one evaluation per step for all of them;
# row by row they follow exactly the rules of _zoom_max, _local_peak, _valley, _dominance_edge)
def _zoom_max_rows(fun, a, b, rounds: int = 7, n: int = 33) -> tuple[np.ndarray, np.ndarray]:
    """Row-wise :func:`_zoom_max`: ``fun(x, rows)`` evaluates rows ``rows`` at x (k, n)."""
    a, b = np.array(a, dtype=float), np.array(b, dtype=float)
    best_x, best_f = a.copy(), np.full(a.shape, -np.inf)
    active = np.ones(a.shape, dtype=bool)
    for _ in range(rounds):
        rows = np.flatnonzero(active)
        if rows.size == 0:
            break
        x = np.linspace(a[rows], b[rows], n, axis=1)
        f = fun(x, rows)
        j = np.argmax(f, axis=1)
        k = np.arange(rows.size)
        fj, xj = f[k, j], x[k, j]
        better = fj > best_f[rows]
        best_x[rows[better]], best_f[rows[better]] = xj[better], fj[better]
        a[rows], b[rows] = x[k, np.maximum(j - 1, 0)], x[k, np.minimum(j + 1, n - 1)]
        done = b[rows] - a[rows] <= 1e-15 * np.maximum(np.abs(b[rows]), 1e-300)
        active[rows[done]] = False
    return best_x, best_f


def _local_peaks(pl: PreparedLoop, w0: np.ndarray, half: np.ndarray) -> list:
    """:func:`_local_peak` of the exact L for every (ω0, half): list of (ω, |L|) or None."""
    w0, half = np.asarray(w0, dtype=float), np.asarray(half, dtype=float)
    out: list = [None] * w0.size
    if w0.size == 0:
        return out
    lo, hi = w0 * (1 - half), w0 * (1 + half)
    batch = WindowBatch(pl, lo, hi)
    w = np.linspace(lo, hi, _N_PEAK, axis=1)
    mag = _magnitudes_outward(batch, w, w0)
    inner = (mag[:, 1:-1] >= mag[:, :-2]) & (mag[:, 1:-1] >= mag[:, 2:])
    rows = np.flatnonzero(inner.any(axis=1))
    if rows.size == 0:
        return out
    j = np.empty(rows.size, dtype=int)
    for k, i in enumerate(rows):
        idx = np.flatnonzero(inner[i]) + 1
        j[k] = idx[np.argmin(np.abs(w[i, idx] - w0[i]))]
    wp, mp = _zoom_max_rows(lambda x, r: np.abs(batch(x, rows[r])), w[rows, j - 1], w[rows, j + 1])
    for k, i in enumerate(rows):
        if mp[k] < mag[i, j[k]]:
            out[i] = (float(w[i, j[k]]), float(mag[i, j[k]]))
        else:
            out[i] = (float(wp[k]), float(mp[k]))
    return out


def _magnitudes_outward(batch: WindowBatch, w: np.ndarray, w0: np.ndarray) -> np.ndarray:
    """|L| on the rows of ``w`` (M, m, each row sorted, ω0 inside) where the local maximum
    nearest ω0 can lie: evaluated outwards from ω0 in growing bands, a row stopping once an
    interior local maximum is found and every sample at most as far from ω0 as it, and their
    neighbours, are known. Samples never needed are NaN (no comparison with them is true), so
    the nearest local maximum — the only thing :func:`_local_peaks` takes from the grid — is
    the one a full evaluation finds."""
    m_rows, m = w.shape
    mag = np.full(w.shape, np.nan)
    centre = np.sum(w < w0[:, None], axis=1)  # first sample ≥ ω0 (rows sorted)
    lo_i = np.minimum(np.maximum(centre - 1, 0), m - 1)  # known band [lo_i, hi_i)
    hi_i = lo_i.copy()
    active = np.ones(m_rows, dtype=bool)
    band = _BAND
    while np.any(active):
        rows = np.flatnonzero(active)
        new_lo = np.maximum(lo_i[rows] - band, 0)
        new_hi = np.minimum(hi_i[rows] + band, m)
        width = int(np.max(new_hi - new_lo))
        # one rectangular evaluation per round: columns [start, start + width) of each row
        start = np.minimum(new_lo, m - width)
        cols = start[:, None] + np.arange(width)[None, :]
        mag[rows[:, None], cols] = np.abs(batch(w[rows[:, None], cols], rows))
        lo_i[rows], hi_i[rows] = start, start + width
        # interior local maxima known so far (unknown samples are NaN: no comparison holds)
        mr, wr = mag[rows], w[rows]
        inner = (mr[:, 1:-1] >= mr[:, :-2]) & (mr[:, 1:-1] >= mr[:, 2:])
        dist = np.min(np.where(inner, np.abs(wr[:, 1:-1] - w0[rows, None]), np.inf), axis=1)
        # every sample within dist of ω0, and one more each side, must be known
        need_lo = np.sum(wr < (w0[rows] - dist)[:, None], axis=1) - 2
        need_hi = np.sum(wr <= (w0[rows] + dist)[:, None], axis=1) + 2
        found = np.isfinite(dist)
        done = found & (start <= np.maximum(need_lo, 0)) & (np.minimum(need_hi, m) <= start + width)
        done |= (start == 0) & (start + width == m)
        active[rows[done]] = False
        band *= 4
    return mag


def _valleys(pl: PreparedLoop, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """:func:`_valley` of the exact L on every [aᵢ, bᵢ], shape (M,)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    out = a.copy()
    rows = np.flatnonzero(b > a)
    if rows.size == 0:
        return out
    start = np.maximum(a[rows], 1e-12)
    batch = WindowBatch(pl, start, b[rows])
    w = np.geomspace(start, b[rows], 401, axis=1)
    mag = np.abs(batch(w))
    j = np.argmin(mag, axis=1)
    k = np.arange(rows.size)
    out[rows] = w[k, j]
    inner = np.flatnonzero((j > 0) & (j < w.shape[1] - 1))
    if inner.size:
        x, _ = _zoom_max_rows(lambda x, r: -np.abs(batch(x, inner[r])),
                              w[inner, j[inner] - 1], w[inner, j[inner] + 1], rounds=4)  # fmt: skip
        out[rows[inner]] = x
    return out


def _dominance_edges(pl, lam: np.ndarray, r: np.ndarray, w0: np.ndarray, limit: np.ndarray):
    """:func:`_dominance_edge` for every mode (pair term λ, r in x) at once, shape (M,)."""
    w0, limit = np.asarray(w0, dtype=float), np.asarray(limit, dtype=float)
    out = limit.copy()
    rows = np.flatnonzero(limit != w0)
    if rows.size == 0:
        return out
    batch = WindowBatch(pl, np.minimum(w0[rows], limit[rows]), np.maximum(w0[rows], limit[rows]))
    w = np.geomspace(w0[rows], limit[rows], 401, axis=1)
    lam, r = np.asarray(lam)[rows], np.asarray(r)[rows]
    # the first sample where the term stops dominating: evaluated in growing blocks of
    # columns, a row leaving once it is found (the samples beyond it cannot change it)
    pending = np.arange(rows.size)
    a, size = 0, _BAND
    while pending.size and a < w.shape[1]:
        b = min(a + size, w.shape[1])
        wk = w[pending, a:b]
        lv = batch(wk, pending)
        t = _pair_term(pl, lam[pending, None], r[pending, None], wk)
        off = (np.abs(t) <= np.abs(lv - t)) & (np.abs(lv) < 1.0)
        hit = off.any(axis=1)
        first = np.argmax(off, axis=1)
        out[rows[pending[hit]]] = wk[np.flatnonzero(hit), first[hit]]
        pending = pending[~hit]
        a, size = b, 4 * size
    return out


def _roots(fun, w: np.ndarray, f: np.ndarray) -> list[float]:
    idx = np.flatnonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0)
    out = []
    for i in idx:
        out.append(float(brentq(fun, w[i], w[i + 1], xtol=1e-14 * w[i + 1], rtol=1e-14)))
    return out


@dataclass(frozen=True)
class _Lobe:
    peak_w: float
    peak: float
    stabilisation: str
    margin: float
    margin_w: float
    gain_margin_db: float


def _arc_margin(resp, a: float, b: float) -> tuple[float, float]:
    """Signed phase margin (deg) of the |L| ≥ 1 arc [a, b] and the frequency (module docstring)."""
    w = np.linspace(a, b, 201)
    ph = np.unwrap(np.angle(resp(w)))
    ph = np.degrees(ph)
    lo_c = np.ceil((min(ph[0], ph[-1]) + 180.0) / 360.0)
    hi_c = np.floor((max(ph[0], ph[-1]) + 180.0) / 360.0)
    if lo_c <= hi_c and not (ph[0] == ph[-1]):
        crit = -180.0 + 360.0 * np.arange(lo_c, hi_c + 1)
        d0 = np.min(np.abs(ph[0] - crit))
        d1 = np.min(np.abs(ph[-1] - crit))
        return (-float(d0), float(a)) if d0 <= d1 else (-float(d1), float(b))
    x = (ph + 180.0) % 360.0
    dist = np.minimum(x, 360.0 - x)  # distance to −180° + k·360°
    j = int(np.argmin(dist))
    best, bw = float(dist[j]), float(w[j])
    if 0 < j < w.size - 1:
        x, fx = _zoom_max(lambda x: -_phase_distance(resp(x)), w[j - 1], w[j + 1])
        if -fx < best:
            best, bw = -fx, x
    return best, bw


def _lobe(resp, lo: float, hi: float, w0: float, half: float, gains, phases,
          peak: tuple[float, float] | None = None) -> _Lobe | None:  # fmt: skip
    """Margins of the lobe on [lo, hi] around the peak nearest ω0 (module docstring).

    ``gains``/``phases``: exact crossing frequencies in the lobe (None: find them here).
    ``peak``: the result of ``_local_peak(resp, w0, half)`` when already known.
    """
    pk = _local_peak(resp, w0, half) if peak is None else peak
    if pk is None or not (lo <= pk[0] <= hi):
        return None
    wp, mp = pk
    if mp < 1.0:
        db = 20 * np.log10(mp) if mp > 0 else -np.inf
        return _Lobe(wp, mp, "gain", float(-db), wp, float(-db))
    w = np.geomspace(lo, hi, _N_LOBE)
    lv = resp(w)
    if gains is None:
        gains = _roots(lambda x: abs(resp(np.array([x]))[0]) - 1.0, w, np.abs(lv) - 1.0)
        phases = [
            x
            for x in _roots(lambda x: resp(np.array([x]))[0].imag, w, lv.imag)
            if resp(np.array([x]))[0].real < 0
        ]
    edges = sorted([lo, *[g for g in gains if lo < g < hi], hi])
    margin, margin_w = np.inf, np.nan
    for a, b in zip(edges[:-1], edges[1:], strict=False):
        mid = np.sqrt(a * b)
        if abs(resp(np.array([mid]))[0]) < 1.0:
            continue
        m, mw = _arc_margin(resp, a, b)
        if m < margin:
            margin, margin_w = m, mw
    gm = np.inf
    for x in phases:
        mag = abs(resp(np.array([x]))[0])
        if mag < 1.0:
            gm = min(gm, -20 * np.log10(mag))
    return _Lobe(wp, mp, "phase", float(margin), float(margin_w), float(gm))


def _own_peaks(pl, peaks: dict, terms: dict, share: dict) -> tuple[dict, dict]:
    """Lobe ownership of coinciding peaks (module docstring): (peaks kept, {mode: owner}).

    Modes whose peak searches end on the same local maximum of |L| (coupled, near-equal pole
    pairs: two tanks with one data frequency, a folded mode beside another one) share one lobe.
    It belongs to the mode whose pole-pair term is the largest at the peak (the pair that makes
    the peak; equal terms: the larger participation share), so the peak is judged once.
    """
    kept = dict(peaks)
    shared: dict[str, str] = {}
    order = sorted(peaks, key=lambda n: peaks[n][0])
    groups: list[list[str]] = []
    for name in order:
        w = peaks[name][0]
        if groups and abs(w - peaks[groups[-1][0]][0]) <= 1e-6 * w:
            groups[-1].append(name)
        else:
            groups.append([name])
    for g in groups:
        if len(g) < 2:
            continue
        w = np.array([peaks[g[0]][0]])

        def size(n, w=w):
            lam, r = terms[n]
            s = share.get(n, 0.0)
            return (float(abs(_pair_term(pl, lam, r, w)[0])), 0.0 if np.isnan(s) else s)

        owner = max(g, key=size)
        for n in g:
            if n != owner:
                shared[n] = owner
                del kept[n]
    return kept, shared


# --------------------------------------------------------------------- partition
@dataclass(frozen=True)
class _Partition:
    drift: float
    crossover: float | None
    lobes: tuple[tuple[str, float, float], ...]  # (name, lo, hi), by lo
    first_above: float  # lower edge of the first bending lobe above the crossover (inf: none)

    @classmethod
    def from_classified(cls, c: ClassifiedMargins) -> _Partition:
        drift = c.drift_frequency
        lobes = {m.name: (m.band[0], m.band[1]) for m in c.modes if np.isfinite(m.band[0])}
        kinds = {m.name: m.kind for m in c.modes}
        wc = c.rigid_crossover.frequency if c.rigid_crossover is not None else None
        return cls._build(drift, wc, lobes, kinds)

    @classmethod
    def _build(cls, drift, wc, lobes: dict, kinds: dict):
        ref = wc if wc is not None else 0.0
        first = min((lo for n, (lo, _) in lobes.items() if lo > ref and kinds[n] == "bending"),
                    default=np.inf)  # fmt: skip
        ordered = tuple(sorted(((n, a, b) for n, (a, b) in lobes.items()), key=lambda t: t[1]))
        return cls(drift, wc, ordered, first)

    def item(self, f: float, kind: str = "", magnitude_db: float = -np.inf) -> str:
        if self.drift > 0 and f < self.drift:
            return "drift"
        if self.crossover is not None and f == self.crossover:
            return "rigid"
        for name, lo, hi in self.lobes:
            if lo <= f <= hi:
                return name
        wc = self.crossover
        if wc is not None and f < wc:
            return "aero" if kind == "phase" and magnitude_db > 0 else "rigid"
        if f < self.first_above:
            return "rigid"
        return "flex"


# --------------------------------------------------------------------- classification
def _rigid_reference(resp_bg, drift: float, top: float) -> float | None:
    """Highest falling 0 dB crossing of the mode-free loop in (drift, top)."""
    lo = max(drift, 1e-3)
    if not top > lo:
        return None
    w = np.geomspace(lo, top, 3000)
    # the highest one: samples evaluated from the top down in growing blocks (each block
    # overlaps the one above by a sample), stopping at the first block holding a crossing
    hi, size = w.size, 150
    while hi > 1:
        a = max(hi - size, 0)
        f = np.abs(resp_bg(w[a:hi])) - 1.0
        idx = np.flatnonzero((f[:-1] > 0) & (f[1:] <= 0))
        if idx.size:
            i = a + idx[-1]
            return float(
                brentq(lambda x: abs(resp_bg(np.array([x]))[0]) - 1.0, w[i], w[i + 1], xtol=1e-14)
            )
        hi, size = a + 1, 2 * size
    return None


def classify_margins(
    pl: PreparedLoop,
    crossings: Crossings,
    modes: LoopModes,
    *,
    samples: tuple[np.ndarray, np.ndarray] | None = None,
    frequency_uncertainty: Mapping[str, float] | None = None,
) -> ClassifiedMargins:
    """Classify crossings and compute the margin of every item (module docstring).

    Parameters
    ----------
    pl : PreparedLoop
    crossings : Crossings
        From :func:`find_crossings` on the same loop.
    modes : LoopModes
        With ``states`` for identification by participation.
    samples : (omega, L), optional
        Unused (kept for compatibility): lobes are searched on their own samples.
    frequency_uncertainty : mapping {'bending': u, 'slosh': u}, optional
        Relative frequency uncertainty per mode kind (0 ≤ u < 1).
    """
    del samples
    if not isinstance(modes, LoopModes):
        raise AnalysisError(f"modes must be a LoopModes; got {type(modes).__name__}")
    unc = dict(frequency_uncertainty or {})
    for k, u in unc.items():
        if not (np.isfinite(u) and 0 <= u < 1):
            raise AnalysisError(f"{k} frequency uncertainty must be in [0, 1); got {u}")
    md = _modal(pl)
    ident = _identify(modes, md, pl.nstates)
    drift = modes.drift_frequency
    notes: list[str] = []

    resp = LocalResponse(pl)  # exact L(jω), fast on the narrow windows searched below

    terms = {name: (md.lam_x[r.index], md.res[r.index]) for name, r in ident.items()}

    lam_t = np.array([t[0] for t in terms.values()], dtype=complex)
    res_t = np.array([t[1] for t in terms.values()], dtype=complex)

    def resp_bg(w):
        w = np.asarray(w, dtype=float)
        if not lam_t.size:
            return resp(w)
        return resp(w) - _pair_term(pl, lam_t[None, :], res_t[None, :], w[:, None]).sum(axis=1)

    # ---- integrator at DC
    integrator = bool(np.any(np.abs(md.lam_s) <= 1e-9 * max(1.0, float(np.max(np.abs(md.lam_s),
                                                                         initial=1.0)))))  # fmt: skip
    # ---- rigid crossover: nearest gain crossover of L to the mode-free loop's 0 dB crossing
    bend_w = [abs(md.lam_s[ident[m.name].index]) for m in modes.modes
              if m.kind == "bending" and m.name in ident]  # fmt: skip
    top = 0.9 * min(bend_w) if bend_w else max(crossings.omega_max, 1.0)
    ref = _rigid_reference(resp_bg, drift, top)
    # ---- lobes: peaks, then valleys between neighbouring peaks
    peaks: dict[str, tuple[float, float]] = {}
    searched = [m.name for m in modes.modes if m.name in ident]
    lam_all = np.array([md.lam_s[ident[n].index] for n in searched], dtype=complex)
    half_all = np.minimum(np.maximum(8 * np.abs(-lam_all.real / np.abs(lam_all)), 0.03), 0.3)
    found = dict(zip(searched, _local_peaks(pl, lam_all.imag, half_all), strict=True))
    for name, pk in found.items():
        if pk is not None and not (drift > 0 and pk[0] < drift):
            peaks[name] = pk
    peaks, shared = _own_peaks(pl, peaks, terms, {n: r.share for n, r in ident.items()})
    feats = sorted((w, name) for name, (w, _) in peaks.items())
    lobe_iv: dict[str, tuple[float, float]] = {}
    if feats:
        fw = np.array([w for w, _ in feats])
        lo_lim = np.maximum(fw / _LOBE_SPAN, drift)
        hi_lim = fw * _LOBE_SPAN
        lo_lim[1:] = np.maximum(lo_lim[1:], fw[:-1])
        hi_lim[:-1] = np.minimum(hi_lim[:-1], fw[1:])
        lam_x = np.array([terms[name][0] for _, name in feats], dtype=complex)
        res_x = np.array([terms[name][1] for _, name in feats], dtype=complex)
        lam_f = np.array([md.lam_s[ident[name].index] for _, name in feats], dtype=complex)
        zeta = np.abs(lam_f.real) / np.abs(lam_f)  # s-plane (folded for a discrete loop)
        near = 1.0 + np.minimum(2.0 * zeta, 0.1)  # the lobe spans at least the half-power width
        lo_edge = _dominance_edges(pl, lam_x, res_x, np.maximum(fw / near, lo_lim), lo_lim)
        hi_edge = _dominance_edges(pl, lam_x, res_x, np.minimum(fw * near, hi_lim), hi_lim)
        lo = np.maximum(_valleys(pl, lo_lim, fw), np.minimum(lo_edge, fw / near))
        hi = np.minimum(_valleys(pl, fw, hi_lim), np.maximum(hi_edge, fw * near))
        for k, (_, name) in enumerate(feats):
            lobe_iv[name] = (float(lo[k]), float(hi[k]))

    def in_lobe(f):
        return any(lo <= f <= hi for lo, hi in lobe_iv.values())

    # ---- rigid crossover: the gain crossover of L nearest the mode-free loop's 0 dB crossing,
    # preferring falling ones (a rising one is a lobe's) outside every lobe
    gains = [c for c in crossings.gain if not (drift > 0 and c.frequency < drift)]
    rigid_x = None
    if ref is not None and gains:
        pools = (
            [c for c in gains if c.direction < 0 and not in_lobe(c.frequency)],
            [c for c in gains if not in_lobe(c.frequency)],
            [c for c in gains if c.direction < 0],
            gains,
        )
        for pool in pools:
            if not pool:
                continue
            c = min(pool, key=lambda c: abs(np.log(c.frequency / ref)))
            if abs(np.log(c.frequency / ref)) <= np.log(1.5):
                rigid_x = c
                break
    if rigid_x is None and ref is None and gains:
        below = [c for c in gains if c.frequency < top and not in_lobe(c.frequency)]
        rigid_x = max(below, key=lambda c: c.frequency) if below else None
    wc = rigid_x.frequency if rigid_x is not None else None
    if wc is not None:  # a lobe never owns the rigid crossover
        for name, (lo, hi) in list(lobe_iv.items()):
            if lo <= wc <= hi:
                w = peaks[name][0]
                lobe_iv[name] = (
                    (np.nextafter(wc, np.inf), hi) if wc < w else (lo, np.nextafter(wc, 0))
                )
    part = _Partition._build(drift, wc, lobe_iv, {m.name: m.kind for m in modes.modes})
    allc = crossings.all
    cat = [part.item(c.frequency, c.kind, c.magnitude_db) for c in allc]
    # the ω = 0 point of a loop with an integrator is the DC limit |L(0)| = ∞
    dc_inf = [integrator and c.kind == "phase" and c.frequency == 0.0 for c in allc]
    dc_inf = [d and k != "drift" for d, k in zip(dc_inf, cat, strict=True)]
    for i, d in enumerate(dc_inf):
        if d:
            cat[i] = "aero"
    # the rigid gain margin is the lowest phase crossover above the crossover outside every lobe
    if wc is not None:
        free = [i for i, (c, k) in enumerate(zip(allc, cat, strict=True))
                if c.kind == "phase" and c.frequency > wc and k in ("rigid", "flex")]  # fmt: skip
        if free and not any(cat[i] == "rigid" for i in free):
            cat[free[0]] = "rigid"
    # ---- rigid and aero items
    rigid_g = [c for c, k in zip(allc, cat, strict=True) if k == "rigid" and c.kind == "gain"]
    rpm = min(rigid_g, key=lambda c: c.margin) if rigid_g else None
    aero_c = [c for c, k, d in zip(allc, cat, dc_inf, strict=True)
              if k == "aero" and c.kind == "phase" and not d]  # fmt: skip
    aero = min(aero_c, key=lambda c: c.magnitude_db) if aero_c else None
    aero_db = None if aero is None else float(aero.magnitude_db)
    aero_w = None if aero is None else float(aero.frequency)
    if aero is None and integrator:
        aero_db, aero_w = float("inf"), 0.0
        notes.append("integrator at DC: |L(0)| is infinite, infinite gain margin at ω = 0")
    rgm_c = [c for c, k in zip(allc, cat, strict=True)
             if k == "rigid" and c.kind == "phase" and (wc is None or c.frequency > wc)]  # fmt: skip
    rgm = min(rgm_c, key=lambda c: c.margin) if rgm_c else None
    n_above = sum(1 for c in crossings.phase if wc is not None and c.frequency > wc)
    # ---- flex item
    flex_c = [c for c, k in zip(allc, cat, strict=True) if k == "flex"]
    fg = [c for c in flex_c if c.kind == "gain"]
    fp = [c for c in flex_c if c.kind == "phase"]
    fpm = min(fg, key=lambda c: c.margin) if fg else None
    fgm = min(fp, key=lambda c: c.margin) if fp else None
    flex = ItemMargin(
        None if fpm is None else fpm.margin, None if fpm is None else fpm.frequency,
        None if fgm is None else fgm.margin, None if fgm is None else fgm.frequency, len(flex_c),
    )  # fmt: skip
    # ---- modes
    out = []
    for m in modes.modes:
        u = float(unc.get(m.kind, 0.0))
        if m.name not in ident:
            out.append(ModeMargin(m.name, m.kind, m.frequency, (np.nan, np.nan), np.nan, np.nan,
                                  "none", np.nan, np.nan, uncertainty=u,
                                  note="no lightly damped pole pair (ζ < 0.3) of the loop has"
                                  " 5 % participation in this mode" + ("" if pl.dt is None else
                                  " (ζ of s = ln z / T: a mode folded near a multiple of the"
                                  " sample rate is heavily damped at its alias)")))  # fmt: skip
            continue
        r = ident[m.name]
        lam = md.lam_s[r.index]
        lw, lz = float(abs(lam)), float(-lam.real / abs(lam))
        if m.name in shared:
            owner = shared[m.name]
            out.append(ModeMargin(m.name, m.kind, m.frequency, (np.nan, np.nan), np.nan, np.nan,
                                  "none", np.nan, np.nan, lw, lz, r.share, uncertainty=u,
                                  note=f"shares the lobe of {owner} (peak at"
                                  f" {peaks[owner][0]:.4g} rad/s, made by {owner}'s pole pair):"
                                  f" judged there, not twice"))  # fmt: skip
            continue
        if m.name not in lobe_iv:
            out.append(ModeMargin(m.name, m.kind, m.frequency, (np.nan, np.nan), np.nan, np.nan,
                                  "none", np.nan, np.nan, lw, lz, r.share, uncertainty=u,
                                  note=f"no local maximum of |L| near its pole ({lw:.4g} rad/s):"
                                  " the mode is not visible in the loop (near pole-zero"
                                  " cancellation)"))  # fmt: skip
            continue
        lo, hi = lobe_iv[m.name]
        mine = [c for c, k in zip(allc, cat, strict=True) if k == m.name]
        half = min(max(8 * abs(lz), 0.03), 0.3)
        lb = _lobe(resp, lo, hi, float(lam.imag), half,
                   [c.frequency for c in mine if c.kind == "gain"],
                   [c.frequency for c in mine if c.kind == "phase"],
                   peak=found[m.name])  # fmt: skip
        if lb is None:  # pragma: no cover - the peak was found above
            lb = _Lobe(peaks[m.name][0], peaks[m.name][1], "gain", np.nan, np.nan, np.nan)
        worst, worst_s = lb.margin, 1.0
        if u > 0:
            worst, worst_s = _worst_case(pl, resp, md, r.index, lb, lo, hi, half, u)
        pdb = float(20 * np.log10(lb.peak)) if lb.peak > 0 else -np.inf
        out.append(ModeMargin(m.name, m.kind, m.frequency, (float(lo), float(hi)), pdb,
                              float(lb.peak_w), lb.stabilisation, float(lb.margin),
                              float(lb.margin_w), lw, lz, r.share,
                              float(lb.gain_margin_db), u, float(worst), float(worst_s)))  # fmt: skip
    return ClassifiedMargins(
        rigid_crossover=rigid_x,
        rigid_phase_margin_deg=None if rpm is None else float(rpm.margin),
        aero_gain_margin_db=aero_db,
        aero_frequency=aero_w,
        rigid_gain_margin_db=None if rgm is None else float(rgm.margin),
        rigid_gm_frequency=None if rgm is None else float(rgm.frequency),
        modes=tuple(out),
        drift_crossings=tuple(c for c, k in zip(allc, cat, strict=True) if k == "drift"),
        categories=tuple(cat),
        flex=flex,
        integrator=integrator,
        phase_crossovers_above_crossover=int(n_above),
        notes=tuple(notes),
        drift_frequency=float(drift),
    )


def _worst_case(pl, resp, md: _Modal, j: int, nominal: _Lobe, lo, hi, half, u):
    """Smallest margin over frequency scale 1 + δ, δ ∈ [−u, u] (module docstring)."""
    lam_x, lam_s, r = md.lam_x[j], md.lam_s[j], md.res[j]

    def margin(delta: float) -> float:
        s = 1.0 + delta
        lx, rs = _scaled_term(pl, lam_s, r, s)

        def rd(w):
            w = np.asarray(w, dtype=float)
            return resp(w) - _pair_term(pl, lam_x, r, w) + _pair_term(pl, lx, rs, w)

        lb = _lobe(rd, lo * s, hi * s, float(lam_s.imag) * s, half, None, None)
        if lb is None:
            return np.inf
        if nominal.stabilisation == "gain":
            return float(-20 * np.log10(lb.peak))  # negative once the peak passes 0 dB
        return lb.margin if lb.stabilisation == "phase" else np.inf

    best, best_d = nominal.margin, 0.0
    for d in (-u, u):
        v = margin(d)
        if v < best:
            best, best_d = v, d
    for a, b in ((-u, 0.0), (0.0, u)):
        res = minimize_scalar(margin, bounds=(a, b), method="bounded",
                              options={"xatol": 1e-5 * max(u, 1e-3)})  # fmt: skip
        if res.fun < best:
            best, best_d = float(res.fun), float(res.x)
    return best, 1.0 + best_d


# --------------------------------------------------------------------- instability
def explain_instability(
    classified: ClassifiedMargins, closed_loop_poles: np.ndarray, *, dt: float | None = None
) -> ClassifiedMargins:
    """``classified`` with :attr:`ClassifiedMargins.instability` filled from the closed-loop poles.

    Each unstable pole (upper half plane, rad/s or z for discrete loops with ``dt``) is assigned
    to the item owning its frequency (|Im p|, or |p| for a real pole) by the classification's
    partition; a mode whose lobe encircles the critical point (negative phase margin) is named.
    """
    import dataclasses

    p = np.asarray(closed_loop_poles, dtype=complex)
    if dt is not None:
        p = np.log(np.where(np.abs(p) > 1e-300, p, 1e-300)) / dt
    scale = max(float(np.max(np.abs(p), initial=1.0)), 1.0)
    bad = p[(p.real > 1e-9 * scale) & (p.imag >= 0)]
    part = _Partition.from_classified(classified)
    by_name = {m.name: m for m in classified.modes}
    out = []
    for q in sorted(bad, key=lambda q: -q.real):
        w = float(abs(q.imag)) if abs(q.imag) > 1e-9 * scale else float(abs(q))
        item = part.item(w)
        if item not in by_name:
            # a real or low-frequency pole: the nearest encircling lobe, else the rigid loop
            enc = [m for m in classified.modes if m.stabilisation == "phase" and m.margin < 0]
            near = min(enc, key=lambda m: abs(np.log(m.peak_frequency / max(w, 1e-9))),
                       default=None)  # fmt: skip
            if near is not None and abs(np.log(near.peak_frequency / max(w, 1e-9))) < np.log(1.5):
                item = near.name
        z = -q.real / abs(q) if abs(q) > 0 else 0.0
        kind = {"aero": "the low-frequency (aero) gain-reduction region",
                "rigid": "the rigid-body loop", "flex": "the high-frequency flex",
                "drift": "the drift loop"}.get(item)  # fmt: skip
        if kind is None:
            m = by_name[item]
            kind = f"the lobe of {item} (loaded resonance {m.loaded_frequency:.4g} rad/s"
            if m.stabilisation == "phase":
                kind += f", phase margin {m.margin:.1f}°" + (" — it encircles −1" if m.margin < 0
                                                           else "")  # fmt: skip
            elif m.stabilisation == "gain":
                kind += f", peak {m.peak_db:.1f} dB"
            kind += ")"
        out.append(UnstablePole(complex(q), w, item,
                                f"unstable closed-loop pole {q.real:.4g}{q.imag:+.4g}j rad/s"
                                f" (ω = {w:.4g} rad/s, ζ = {z:.3g}) in {kind}"))  # fmt: skip
    return dataclasses.replace(classified, instability=tuple(out))
