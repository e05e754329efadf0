"""Bending and slosh filter design helpers, evaluated over every slice at once.

Each helper takes the loops of several slices (their :class:`LoopChannels`) with their current
laws and returns one filter that must serve them all (the vehicle file has one filter list;
docs/theory/design.md: "filters and gains must hold over all slices and dispersions"), with a per-slice
account of what it does:

* :func:`design_lowpass` — **gain-stabilise the modes above a frequency**: the highest corner
  (least phase lag at the crossover) of a second-order or Butterworth low-pass for which every
  mode above ``above`` peaks at or below −(criterion + reserve) dB at every slice. The corner is
  found by bisection on log ω_f: the filtered peaks fall monotonically as the corner drops.
* :func:`design_notch` — attenuate one mode: centre at the mode's frequency (the loop's coupled
  pole, not the in-tank or FEM value when given a mode name), depth 20·log10(ζ_N/ζ_D) the largest
  attenuation any slice needs, width set by ζ_D. Deep notches are fragile when the mode
  frequency is uncertain (a notch detuned by 5 % can destabilise, docs/theory/design.md): use them for
  well-separated modes only.
* :func:`design_lead_lag` — **phase-stabilise a mode** (typically bending mode 1): the
  (s/ω_z + 1)/(s/ω_p + 1) whose maximum phase, placed at the mode's frequency ω_m = √(ω_z ω_p),
  turns the mode's resonance lobe toward the phase farthest from the critical −180°
  (``target_phase_deg``, 0° by default). For a lead or lag of φ at ω_m the pole/zero ratio is
  r = (1 + sin|φ|)/(1 − sin|φ|) (the maximum phase of a lead is asin((r − 1)/(r + 1))).

Every result carries, per slice, the **rigid phase-margin loss** (the phase the filter adds at
the slice's rigid crossover) and is ``feasible`` only when the largest loss stays within
``max_phase_loss_deg``.

References: docs/theory/design.md; Jang, Hall & Bedrossian / Jang et al., "Ares I flight control system
design" (bending filter design by constrained optimisation over slices); NASA SP-8036.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .._frozen import value_object
from ..errors import ModelError
from ..vehicle.model import Criteria, FilterSpec
from ._bands import mode_bands
from ._results import ToDict
from .channels import LoopChannels
from .law import DesignLaw, loop_response
from .sampled import discrete_s_poles, filter_on
from .surrogate import grid_margins

__all__ = [
    "FilterSliceEffect",
    "FilterDesign",
    "design_lowpass",
    "design_notch",
    "design_lead_lag",
    "coupled_frequency",
]


@value_object
@dataclass(frozen=True)
class FilterSliceEffect(ToDict):
    """What a designed filter does at one slice.

    Attributes
    ----------
    slice_name, axis : str
    crossover : float
        Rigid crossover of the loop before the filter, rad/s.
    phase_loss_deg : float
        Phase lag the filter adds at that crossover (the rigid PM loss, deg; < 0 is a gain).
    worst_mode : str
        The targeted mode with the least margin after the filter.
    worst_margin : float
        Its margin after the filter: −peak dB (gain-stabilised) or phase distance deg.
    """

    slice_name: str
    axis: str
    crossover: float
    phase_loss_deg: float
    worst_mode: str
    worst_margin: float


@value_object
@dataclass(frozen=True)
class FilterDesign(ToDict):
    """A filter designed over several slices.

    Attributes
    ----------
    spec : FilterSpec
    feasible : bool
        Every targeted mode meets its requirement at every slice and the rigid PM loss stays
        within the bound.
    max_phase_loss_deg : float
        Largest rigid PM loss over the slices, deg.
    effects : tuple of FilterSliceEffect
    note : str
    """

    spec: FilterSpec
    feasible: bool
    max_phase_loss_deg: float
    effects: tuple[FilterSliceEffect, ...]
    note: str = ""


def _check(channels, laws):
    if len(channels) == 0 or len(channels) != len(laws):
        raise ModelError(
            "filter design: give one law per loop (channels and laws of equal, non-zero length)"
        )


def _crossover(ch: LoopChannels, law: DesignLaw, criteria: Criteria) -> float:
    wc = grid_margins(ch, law, criteria).rigid_crossover
    return float(wc) if np.isfinite(wc) else np.nan


def _phase_loss(spec: FilterSpec, wc: float, ch: LoopChannels) -> float:
    if not np.isfinite(wc):
        return np.nan
    return float(-np.degrees(np.angle(filter_on(ch, spec, np.array([wc]))[0])))


def _band_peaks(ch: LoopChannels, lv: np.ndarray, select) -> list[tuple[str, float, float, float]]:
    """(name, peak dB, lo, hi) of the selected modes' bands."""
    w = np.asarray(ch.omega)
    out = []
    for mode, lo, hi in mode_bands(ch.modes):
        if not select(mode):
            continue
        sel = (w >= lo) & (w <= hi)
        if sel.any():
            out.append((mode.name, float(20 * np.log10(np.abs(lv[sel]).max())), lo, hi))
    return out


def _required(criteria: Criteria, name: str, ch: LoopChannels) -> float:
    kind = next(m.kind for m in ch.modes.modes if m.name == name)
    return criteria.flex_gain_margin_db if kind == "bending" else criteria.slosh_gain_margin_db


def design_lowpass(
    channels: Sequence[LoopChannels],
    laws: Sequence[DesignLaw],
    criteria: Criteria,
    *,
    above: float,
    kind: Literal["lowpass2", "butterworth"] = "lowpass2",
    order: int = 2,
    zeta: float = 0.7,
    reserve_db: float = 1.0,
    max_phase_loss_deg: float = 20.0,
    path: str = "command",
    name: str = "lowpass",
    limit_loss: bool = False,
) -> FilterDesign:
    """Low-pass gain-stabilising every mode above ``above`` rad/s at every slice (module
    docstring). ``laws`` are the current laws (their filters stay in the loop).

    With ``limit_loss`` a corner costing more than ``max_phase_loss_deg`` of rigid PM is raised
    until it costs exactly that (the modes are then not all met: ``feasible`` is False).

    Parameters
    ----------
    channels : sequence of LoopChannels
        The unit-gain channels of the loop at each design slice (:func:`loop_channels`).
    laws : sequence of DesignLaw
        The current law at each slice, same order (their filters stay in the loop).
    criteria : Criteria
        Required margins (dB, deg, s).
    above : float
        Modes above this frequency are gain-stabilised, rad/s.
    kind : {'lowpass2', 'butterworth'}
        Filter family.
    order : int
        Butterworth order (ignored for ``lowpass2``).
    zeta : float
        Damping ratio of ``lowpass2``, dimensionless.
    reserve_db : float
        Margin kept beyond each gain-stabilisation requirement, dB.
    max_phase_loss_deg : float
        Largest rigid phase-margin loss the filter may cost at any slice, deg.
    path : {'command', 'rate', 'attitude', 'accel'}
        Signal path the filter sits on.
    name : str
        Name of the filter.
    limit_loss : bool
        Cap the corner so the loss is at most ``max_phase_loss_deg`` instead of meeting
        every mode.

    Returns
    -------
    FilterDesign
        The low-pass and its effect at each slice.
    """
    _check(channels, laws)
    if not above > 0:
        raise ModelError(f"design_lowpass: above must be > 0 rad/s; got {above!r}")

    def spec_at(wf: float) -> FilterSpec:
        params = {"omega": float(wf), "zeta": float(zeta)} if kind == "lowpass2" else {
            "omega": float(wf), "order": int(order)}  # fmt: skip
        return FilterSpec(kind=kind, params=params, path=path, name=name)

    base = [loop_response(ch, law) for ch, law in zip(channels, laws, strict=True)]

    def worst(wf: float):
        spec = spec_at(wf)
        out = []
        for ch, lv in zip(channels, base, strict=True):
            f = filter_on(ch, spec, ch.omega)
            for n, peak, _, _ in _band_peaks(ch, lv * f, lambda m: m.frequency >= above):
                out.append((-peak - _required(criteria, n, ch) - reserve_db, n, -peak, ch))
        return min(out, key=lambda x: x[0]) if out else (np.inf, "", np.inf, None)

    lo, hi = np.log(above / 20.0), np.log(above * 4.0)
    periods = [ch.sample_period for ch in channels if ch.sample_period is not None]
    if periods:  # a digital filter's corner stays below the Nyquist frequency
        hi = min(hi, np.log(0.9 * np.pi / min(periods)))
        lo = min(lo, hi - np.log(2.0))
    if worst(np.exp(hi))[0] >= 0:
        wf = np.exp(hi)
    elif worst(np.exp(lo))[0] < 0:
        wf = np.exp(lo)
    else:
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            if worst(np.exp(mid))[0] >= 0:
                lo = mid
            else:
                hi = mid
        wf = np.exp(lo)
    if limit_loss:
        crossings = [_crossover(ch, law, criteria) for ch, law in zip(channels, laws, strict=True)]

        def loss(w):
            spec = spec_at(w)
            vals = [_phase_loss(spec, wc, ch) for wc, ch in zip(crossings, channels, strict=True)]
            return max((x for x in vals if np.isfinite(x)), default=0.0)

        if loss(wf) > max_phase_loss_deg:
            lo, hi = np.log(wf), np.log(wf * 1e3)
            if periods:
                hi = max(lo, min(hi, np.log(0.9 * np.pi / min(periods))))
            for _ in range(40):
                mid = 0.5 * (lo + hi)
                if loss(np.exp(mid)) > max_phase_loss_deg:
                    lo = mid
                else:
                    hi = mid
            wf = np.exp(hi)
    return _result(spec_at(wf), channels, laws, criteria, lambda m: m.frequency >= above,
                   max_phase_loss_deg, worst(wf)[0] >= 0)  # fmt: skip


def _result(spec, channels, laws, criteria, select, max_loss, modes_ok, note=""):
    effects = []
    for ch, law in zip(channels, laws, strict=True):
        wc = _crossover(ch, law, criteria)
        lv = loop_response(ch, law) * filter_on(ch, spec, ch.omega)
        peaks = _band_peaks(ch, lv, select)
        if peaks:
            n, p, _, _ = max(peaks, key=lambda x: x[1])
            effects.append(
                FilterSliceEffect(ch.slice_name, ch.axis, wc, _phase_loss(spec, wc, ch), n, -p)
            )
        else:
            effects.append(
                FilterSliceEffect(ch.slice_name, ch.axis, wc, _phase_loss(spec, wc, ch), "", np.inf)
            )
    losses = [e.phase_loss_deg for e in effects if np.isfinite(e.phase_loss_deg)]
    worst_loss = max(losses, default=0.0)
    return FilterDesign(
        spec=spec,
        feasible=bool(modes_ok and worst_loss <= max_loss),
        max_phase_loss_deg=float(worst_loss),
        effects=tuple(effects),
        note=note,
    )


def coupled_frequency(channels: LoopChannels, mode: str) -> float:
    """Frequency (rad/s) of the loop's open-loop pole belonging to ``mode``: the lightly damped
    pole nearest the mode's nominal frequency (slosh and bending couple with the rigid body, so the
    loop's resonance sits off the in-tank or FEM value).

    Parameters
    ----------
    channels : LoopChannels
        The loop's channels at one slice.
    mode : str
        Mode name, e.g. ``'bend1.pitch'`` or ``'slosh.lox'``.

    Returns
    -------
    float
        The coupled frequency, rad/s.
    """
    m = next((x for x in channels.modes.modes if x.name == mode), None)
    if m is None:
        raise ModelError(
            f"{channels.slice_name} {channels.axis}: no mode {mode!r};"
            f" modes {[x.name for x in channels.modes.modes]}"
        )
    poles = (np.linalg.eigvals(np.asarray(channels.A)) if channels.sample_period is None
             else discrete_s_poles(channels.A, channels.sample_period))  # fmt: skip
    osc = poles[(poles.imag > 0) & (-poles.real < 0.2 * np.abs(poles))]
    if osc.size == 0:
        return float(m.frequency)
    wn = np.abs(osc)
    near = wn[np.argmin(np.abs(np.log(wn / m.frequency)))]
    return float(near) if abs(np.log(near / m.frequency)) < 0.3 else float(m.frequency)


def design_notch(
    channels: Sequence[LoopChannels],
    laws: Sequence[DesignLaw],
    criteria: Criteria,
    *,
    mode: str | None = None,
    frequency: float | None = None,
    zeta_den: float = 0.25,
    reserve_db: float = 1.0,
    max_phase_loss_deg: float = 20.0,
    path: str = "command",
    name: str = "notch",
) -> FilterDesign:
    """Notch attenuating ``mode`` (by name, at its coupled frequency averaged over the slices)
    or the band around ``frequency`` rad/s (module docstring).

    Parameters
    ----------
    channels : sequence of LoopChannels
        The unit-gain channels of the loop at each design slice (:func:`loop_channels`).
    laws : sequence of DesignLaw
        The current law at each slice, same order (their filters stay in the loop).
    criteria : Criteria
        Required margins (dB, deg, s).
    mode : str or None
        Mode to notch, by name (give this or ``frequency``).
    frequency : float or None
        Centre frequency of the notch, rad/s, when no mode is named.
    zeta_den : float
        Denominator damping ratio ζ_D of the notch (width), dimensionless.
    reserve_db : float
        Margin kept beyond each gain-stabilisation requirement, dB.
    max_phase_loss_deg : float
        Largest rigid phase-margin loss the filter may cost at any slice, deg.
    path : {'command', 'rate', 'attitude', 'accel'}
        Signal path the filter sits on.
    name : str
        Name of the filter.

    Returns
    -------
    FilterDesign
        The notch and its effect at each slice.
    """
    _check(channels, laws)
    if (mode is None) == (frequency is None):
        raise ModelError("design_notch: give exactly one of mode (a name) or frequency (rad/s)")
    if mode is not None:
        freqs = [coupled_frequency(ch, mode) for ch in channels]
        w0 = float(np.exp(np.mean(np.log(freqs))))

        def select(m):
            return m.name == mode
    else:
        w0 = float(frequency)

        def select(m):
            return abs(np.log(m.frequency / w0)) < 0.2

    need = 0.0
    for ch, law in zip(channels, laws, strict=True):
        lv = loop_response(ch, law)
        for n, peak, _, _ in _band_peaks(ch, lv, select):
            need = max(need, peak + _required(criteria, n, ch) + reserve_db)
    ratio = 10 ** (-need / 20.0) if need > 0 else 0.5
    spec = FilterSpec(
        kind="notch",
        params={"omega": w0, "zeta_num": float(zeta_den * ratio), "zeta_den": float(zeta_den)},
        path=path,
        name=name,
    )
    out = _result(spec, channels, laws, criteria, select, max_phase_loss_deg, True)
    ok = all(
        e.worst_margin >= _required(criteria, e.worst_mode, ch)
        for e, ch in zip(out.effects, channels, strict=True)
        if e.worst_mode
    )
    return FilterDesign(out.spec, bool(ok and out.feasible), out.max_phase_loss_deg, out.effects,
                        f"depth {need:.1f} dB at {w0:.3f} rad/s")  # fmt: skip


def design_lead_lag(
    channels: Sequence[LoopChannels],
    laws: Sequence[DesignLaw],
    criteria: Criteria,
    *,
    mode: str,
    target_phase_deg: float = 0.0,
    max_shift_deg: float = 60.0,
    max_phase_loss_deg: float = 20.0,
    path: str = "command",
    name: str = "leadlag",
) -> FilterDesign:
    """Lead-lag turning ``mode``'s lobe toward ``target_phase_deg`` at every slice (module
    docstring); the shift is the circular mean of the slices' needs, limited to
    ±``max_shift_deg``.

    Parameters
    ----------
    channels : sequence of LoopChannels
        The unit-gain channels of the loop at each design slice (:func:`loop_channels`).
    laws : sequence of DesignLaw
        The current law at each slice, same order (their filters stay in the loop).
    criteria : Criteria
        Required margins (dB, deg, s).
    mode : str
        The mode whose lobe is turned (phase-stabilised).
    target_phase_deg : float
        Phase the lobe's peak is turned toward, deg (0: the lobe points away from −180°).
    max_shift_deg : float
        Largest phase shift the lead-lag may give at the mode, deg.
    max_phase_loss_deg : float
        Largest rigid phase-margin loss the filter may cost at any slice, deg.
    path : {'command', 'rate', 'attitude', 'accel'}
        Signal path the filter sits on.
    name : str
        Name of the filter.

    Returns
    -------
    FilterDesign
        The lead-lag and its effect at each slice.
    """
    _check(channels, laws)
    shifts, freqs = [], []
    for ch, law in zip(channels, laws, strict=True):
        freqs.append(coupled_frequency(ch, mode))
        lv = loop_response(ch, law)
        w = np.asarray(ch.omega)
        band = next(((lo, hi) for m, lo, hi in mode_bands(ch.modes) if m.name == mode), None)
        if band is None:
            continue
        sel = (w >= band[0]) & (w <= band[1])
        centre = lv[sel][np.argmax(np.abs(lv[sel]))]
        shifts.append(np.radians(target_phase_deg) - np.angle(centre))
    if not shifts:
        raise ModelError(f"design_lead_lag: mode {mode!r} is in none of the loops")
    phi = float(np.angle(np.mean(np.exp(1j * np.array(shifts)))))
    phi = float(np.clip(phi, -np.radians(max_shift_deg), np.radians(max_shift_deg)))
    wm = float(np.exp(np.mean(np.log(freqs))))
    r = (1 + np.sin(abs(phi))) / (1 - np.sin(abs(phi)))
    wz, wp = (wm / np.sqrt(r), wm * np.sqrt(r)) if phi >= 0 else (wm * np.sqrt(r), wm / np.sqrt(r))
    spec = FilterSpec(
        kind="leadlag", params={"omega_zero": float(wz), "omega_pole": float(wp)}, path=path,
        name=name,
    )  # fmt: skip
    effects = []
    ok = True
    for ch, law in zip(channels, laws, strict=True):
        wc = _crossover(ch, law, criteria)
        gm = grid_margins(ch, DesignLaw(law.gains, (*law.filters, spec)), criteria)
        mm = next((m for m in gm.modes if m[0] == mode), None)
        margin = mm[2] if mm is not None else np.inf
        if mm is not None:
            req = {"gain": criteria.flex_gain_margin_db, "phase": criteria.flex_phase_margin_deg}
            ok = ok and margin >= req[mm[1]]
        effects.append(
            FilterSliceEffect(ch.slice_name, ch.axis, wc, _phase_loss(spec, wc, ch), mode, margin)
        )
    losses = [e.phase_loss_deg for e in effects if np.isfinite(e.phase_loss_deg)]
    worst_loss = max(losses, default=0.0)
    return FilterDesign(spec, bool(ok and worst_loss <= max_phase_loss_deg), float(worst_loss),
                        tuple(effects), f"{np.degrees(phi):+.1f}° at {wm:.3f} rad/s")  # fmt: skip
