"""Every gain crossover (|L| = 1) and phase crossover (L real negative) of a SISO open loop.

Conventions (docs/theory/margins.md): closed loop 1 + L = 0; at a gain crossover the phase margin is
PM = 180° + ∠L wrapped to (−180°, 180°]; at a phase crossover the gain margin is
GM = −20·log10|L| dB (GM < 0 is a gain-reduction margin). Frequencies are refined to a relative
1e-13 (at least 1e-10) by safeguarded Newton iteration on the exact response.

How no crossing is missed (``method``):

* ``'certified'`` (default whenever the modal path is accurate, with or without delay,
  continuous or discrete): interval bounds on L and its derivatives from the residue form prove
  which frequency intervals hold a crossing and that each bracket holds exactly one
  (:mod:`rocketlin.analysis._certified`). O(n) per interval, so it scales to hundreds of modes, and it
  finds crossings 0.1 % apart that a 2000-point grid steps over.
* ``'pencil'`` (delay-free continuous loops, any realisation): candidates are the
  imaginary-axis eigenvalues of the Hamiltonian-like matrices of 1 − L(−s)L(s) and L(s) − L(−s)
  (:mod:`rocketlin.analysis._pencil`), then confirmed and refined on the exact response. Exact but
  O((2n)³); the default for defective loops (Schur path) without delay.
* ``'sampled'`` (defective loops with a delay or sampled): dense pole-aware grid with
  sign-change brackets and an extremum test near lightly damped poles. Not proven; flagged
  ``certified=False``.

ω = 0 is checked explicitly (an aero-unstable rigid loop has L(0) real negative with |L(0)| > 1:
its gain-reduction margin sits at ω = 0), as is ω = π/Δt for discrete loops. Poles on the
stability boundary (integrators, undamped modes) are reported in ``axis_poles`` and tiny gaps
around them (infinite gain) are excluded. Phase crossovers with |L| < ``phase_floor`` (GM above
−20·log10(phase_floor) dB, e.g. the endless ones of a delayed loop at high frequency) are not
listed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from .._frozen import value_object
from ..errors import AnalysisError
from ._certified import certified_scan
from ._pencil import candidate_brackets, pencil_candidates
from ._refine import refine_roots
from ._results import ToDict
from ._sampled import sampled_scan
from ._scan import Scan
from .response import PreparedLoop, prepare_loop

__all__ = ["Crossing", "Crossings", "find_crossings", "wrap_phase_deg"]

Method = Literal["auto", "certified", "pencil", "sampled"]


@value_object
@dataclass(frozen=True)
class Crossing(ToDict):
    """One crossing of the open-loop frequency response.

    Attributes
    ----------
    kind : {'gain', 'phase'}
        Gain crossover (|L| = 1) or phase crossover (L real negative).
    frequency : float
        ω in rad/s.
    magnitude_db : float
        20·log10|L(jω)| in dB.
    phase_deg : float
        ∠L(jω) in degrees, in [−180°, 180°).
    margin : float
        Phase margin PM in degrees (gain crossover) or gain margin GM in dB (phase crossover).
    direction : int
        Sign of d|L|/dω (gain crossover) or of d(Im L)/dω (phase crossover); 0 at ω = 0 and
        ω = π/Δt.
    """

    kind: Literal["gain", "phase"]
    frequency: float
    magnitude_db: float
    phase_deg: float
    margin: float
    direction: int


@value_object
@dataclass(frozen=True)
class Crossings(ToDict):
    """All crossings of one open loop, sorted by frequency.

    Attributes
    ----------
    gain, phase : tuple of Crossing
        Gain and phase crossovers.
    axis_poles : ndarray, shape (k,)
        Frequencies (rad/s) of open-loop poles on the stability boundary, excluded from the
        search (infinite gain).
    method : str
        'certified', 'pencil' or 'sampled' (module docstring).
    certified : bool
        True when completeness is proven (certified scan with all intervals resolved and the
        tail bounded; pencil method with all candidates confirmed).
    omega_max : float
        Upper end of the phase-crossover search in rad/s (gain crossovers beyond it are
        excluded by a tail bound on the certified path).
    phase_floor : float
        |L| (absolute magnitude, dimensionless) below which phase crossovers are not listed.
    notes : tuple of str
    """

    gain: tuple[Crossing, ...]
    phase: tuple[Crossing, ...]
    axis_poles: np.ndarray
    method: str
    certified: bool
    omega_max: float
    phase_floor: float
    notes: tuple[str, ...] = ()

    @property
    def all(self) -> tuple[Crossing, ...]:
        """Gain and phase crossovers together, by frequency."""
        return tuple(sorted(self.gain + self.phase, key=lambda c: (c.frequency, c.kind)))

    @property
    def gain_frequencies(self) -> np.ndarray:
        """Gain-crossover frequencies in rad/s, shape (k,)."""
        return np.array([c.frequency for c in self.gain])

    @property
    def phase_frequencies(self) -> np.ndarray:
        """Phase-crossover frequencies in rad/s, shape (k,)."""
        return np.array([c.frequency for c in self.phase])


def wrap_phase_deg(phase_deg: np.ndarray) -> np.ndarray:
    """Wrap degrees to [−180°, 180°).

    Parameters
    ----------
    phase_deg : ndarray
        Phase, deg, any shape.

    Returns
    -------
    ndarray
        The phase in [−180, 180) deg, same shape.
    """
    return (np.asarray(phase_deg, dtype=float) + 180.0) % 360.0 - 180.0


def find_crossings(
    loop,
    *,
    delay: float = 0.0,
    method: Method = "auto",
    omega: np.ndarray | None = None,
    omega_max: float | None = None,
    phase_floor: float = 1e-4,
) -> Crossings:
    """All gain and phase crossovers of a SISO open loop.

    Parameters
    ----------
    loop : PreparedLoop or any form :func:`prepare_loop` accepts
        The open loop L (closed loop 1 + L = 0).
    delay : float
        Exact delay τ in s (ignored when ``loop`` is already prepared with its delay).
    method : {'auto', 'certified', 'pencil', 'sampled'}
        Search method (module docstring).
    omega : array_like, optional
        User frequencies (rad/s) added to the initial grid (they never replace the pole-aware
        points). Must hold at least one positive finite frequency.
    omega_max : float, optional
        Upper end of the search in rad/s (default 10 × the largest pole magnitude, extended
        until a tail bound holds; π/Δt for discrete loops).
    phase_floor : float
        Phase crossovers with |L| (absolute magnitude, dimensionless) below this are not
        listed.

    Returns
    -------
    Crossings
    """
    pl = prepare_loop(loop, delay=delay)
    crossings, _ = crossings_and_scan(
        pl, method=method, omega=omega, omega_max=omega_max, phase_floor=phase_floor
    )
    return crossings


def choose_method(pl: PreparedLoop, method: str) -> str:
    """Resolve 'auto' and check that the method suits the loop."""
    if method not in ("auto", "certified", "pencil", "sampled"):
        raise AnalysisError(
            f"method must be 'auto', 'certified', 'pencil' or 'sampled'; got {method!r}"
        )
    pencil_ok = pl.dt is None and pl.delay == 0.0
    if method == "auto":
        if pl.path == "modal":
            return "certified"
        return "pencil" if pencil_ok else "sampled"
    if method == "certified" and pl.path != "modal":
        raise AnalysisError(
            f"loop {pl.name!r}: the certified method needs the modal path, but A is (nearly)"
            f" defective (eigenvector condition number {pl.eigvec_condition:.3g})"
        )
    if method == "pencil" and not pencil_ok:
        raise AnalysisError(
            f"loop {pl.name!r}: the pencil method applies to delay-free continuous loops only"
        )
    return method


def check_user_grid(omega) -> np.ndarray | None:
    """Validate a user grid: finite, at least one positive frequency (rad/s)."""
    if omega is None:
        return None
    w = np.asarray(omega, dtype=float).ravel()
    if w.size == 0 or not np.all(np.isfinite(w)) or not np.any(w > 0):
        raise AnalysisError(
            "omega must be a 1-D array of finite frequencies in rad/s with at least one > 0;"
            f" got shape {w.shape}"
        )
    return w[w > 0]


def crossings_and_scan(
    pl: PreparedLoop,
    *,
    method: str = "auto",
    omega=None,
    omega_max: float | None = None,
    phase_floor: float = 1e-4,
    nyquist: bool = True,
) -> tuple[Crossings, Scan]:
    """Crossings plus the scan behind them (used again by the certificate and classification)."""
    method = choose_method(pl, method)
    user = check_user_grid(omega)
    if omega_max is not None and not (np.isfinite(omega_max) and omega_max > 0):
        raise AnalysisError(f"omega_max must be a positive frequency in rad/s; got {omega_max}")
    if not (np.isfinite(phase_floor) and phase_floor >= 0):
        raise AnalysisError(f"phase_floor must be ≥ 0; got {phase_floor}")
    scan_fn = certified_scan if method == "certified" else sampled_scan
    scan = scan_fn(pl, initial=user, omega_max=omega_max, floor=phase_floor, nyquist=nyquist)
    notes = list(scan.notes)
    certified = scan.certified
    if method == "pencil":
        gain_c, phase_c = pencil_candidates(pl)
        gain_br = candidate_brackets(pl, gain_c, lambda w: np.abs(pl.response(w)) - 1.0)
        phase_br = candidate_brackets(pl, phase_c, lambda w: pl.response(w).imag)
        notes = [n for n in notes if not n.startswith("sampled scan")]
        notes.append("crossings from imaginary-axis eigenvalues of the Hamiltonian-like pencils")
        certified = True
    else:
        gain_br, phase_br = scan.gain_brackets, scan.phase_brackets
    gain = _refine_gain(pl, gain_br)
    phase = _refine_phase(pl, phase_br, phase_floor) + _symmetry_point_crossings(pl, phase_floor)
    dropped_gain = gain_br.shape[0] - len(gain)
    if dropped_gain:
        notes.append(f"{dropped_gain} gain bracket(s) did not converge")
        certified = False
    crossings = Crossings(
        gain=tuple(sorted(gain, key=lambda c: c.frequency)),
        phase=tuple(sorted(_dedupe(phase), key=lambda c: c.frequency)),
        axis_poles=pl.axis_pole_frequencies,
        method=method,
        certified=bool(certified),
        omega_max=float(scan.omega_max),
        phase_floor=float(phase_floor),
        notes=tuple(notes),
    )
    return crossings, scan


# --------------------------------------------------------------------- refinement
def _log_gain(pl: PreparedLoop):
    def fun(w):
        lv, dl = pl.response_derivative(w)
        return np.log(np.abs(lv)), np.real(dl / lv)

    return fun


def _imag(pl: PreparedLoop):
    def fun(w):
        lv, dl = pl.response_derivative(w)
        return lv.imag, dl.imag

    return fun


def _refine_gain(pl: PreparedLoop, br: np.ndarray) -> list[Crossing]:
    if br.shape[0] == 0:
        return []
    a, b = br[:, 0].copy(), br[:, 1].copy()
    fa, fb = np.log(np.abs(pl.response(a))), np.log(np.abs(pl.response(b)))
    w, ok = refine_roots(_log_gain(pl), a, b, fa, fb)
    return _crossings(pl, "gain", _dedupe_frequencies(w[ok]))


def _refine_phase(pl: PreparedLoop, br: np.ndarray, floor: float) -> list[Crossing]:
    if br.shape[0] == 0:
        return []
    a, b = br[:, 0].copy(), br[:, 1].copy()
    fa, fb = pl.response(a).imag, pl.response(b).imag
    w, ok = refine_roots(_imag(pl), a, b, fa, fb)
    w = w[ok]
    lv = pl.response(w) if w.size else np.zeros(0, complex)
    keep = (lv.real < 0) & (np.abs(lv) >= floor)
    return _crossings(pl, "phase", _dedupe_frequencies(w[keep]))


def _symmetry_point_crossings(pl: PreparedLoop, floor: float) -> list[Crossing]:
    """Phase crossovers at ω = 0 and (discrete) ω = π/Δt, where L is real."""
    out = []
    wp = pl.axis_pole_frequencies
    points = [0.0] + ([pl.nyquist_frequency] if pl.dt is not None else [])
    for w in points:
        if np.any(np.abs(wp - w) <= 1e-12 * max(w, 1.0)):
            continue
        lv = float(pl.response(np.array([w]))[0].real)
        if lv < 0 and abs(lv) >= floor:
            out.append(_crossing(pl, "phase", w, direction=0, value=complex(lv)))
    return out


def _crossings(pl: PreparedLoop, kind, w: np.ndarray) -> list[Crossing]:
    """One crossing per frequency, all evaluated in one vectorised response call."""
    if w.size == 0:
        return []
    lv, dl = pl.response_derivative(w)
    return [_crossing(pl, kind, float(wi), at=(lv[i], dl[i])) for i, wi in enumerate(w)]


def _crossing(pl: PreparedLoop, kind, w: float, *, direction=None, value=None, at=None) -> Crossing:
    if at is None:
        lv, dl = pl.response_derivative(np.array([w]))
    else:
        lv, dl = np.array([at[0]]), np.array([at[1]])
    lv0 = lv[0] if value is None else value
    mag_db = float(20.0 * np.log10(abs(lv0)))
    ph = float(wrap_phase_deg(np.degrees(np.angle(lv0))))
    if kind == "phase":
        ph = -180.0
        margin = -mag_db
        slope = dl[0].imag
    else:
        margin = float(180.0 + ph)
        margin = margin - 360.0 if margin > 180.0 else margin
        slope = np.real(np.conj(lv[0]) * dl[0])
    if direction is None:
        direction = int(np.sign(slope))
    return Crossing(kind, float(w), mag_db, ph, float(margin), int(direction))


def _dedupe_frequencies(w: np.ndarray) -> np.ndarray:
    w = np.sort(np.asarray(w, dtype=float))
    if w.size < 2:
        return w
    keep = np.concatenate([[True], np.diff(w) > 1e-11 * np.maximum(w[1:], 1e-300)])
    return w[keep]


def _dedupe(cs: list[Crossing]) -> list[Crossing]:
    cs = sorted(cs, key=lambda c: c.frequency)
    out: list[Crossing] = []
    for c in cs:
        if out and abs(c.frequency - out[-1].frequency) <= 1e-11 * max(c.frequency, 1e-300):
            continue
        out.append(c)
    return out
