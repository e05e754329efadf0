"""Bode plot of an open loop: magnitude (dB) and phase (deg) against frequency (rad/s).

Gain crossovers are marked on the 0 dB line, phase crossovers on the critical phase lines
−180° + k·360°; bending and slosh frequencies are drawn as labelled vertical lines. The phase
panel shows the whole continuous (unwrapped) phase, as MATLAB's ``bode`` does: shifted by whole
turns so that the rigid crossover's phase lies in [−360°, 0°) (:func:`rocketlin.plot.anchor_phase`),
its axis spanning the phase's full range, so no excursion (a notch's phase spike, a lobe) is ever
cut or clipped. Pass ``window=`` or ``offset=`` to wrap it instead into a window of
:mod:`rocketlin.plot.phase` (MATLAB's ``PhaseWrapping``), or those and ``wrap_beyond=`` to wrap
only a phase whose unwrapped range exceeds ``wrap_beyond`` degrees: a loop with many flexible
modes (a phase of −4700° at 1500 rad/s) is then drawn in, say, its Nichols chart's window, the
crossings on the window's critical lines, instead of a panel where 0…−360° is a sliver. A wrapped
panel says so on its axis label and states the unwrapped extent. A secondary axis gives the
frequency in Hz.
"""

from __future__ import annotations

import numpy as np

from ._mpl import (
    BENDING_COLOUR,
    SLOSH_COLOUR,
    ZONE_COLOUR,
    colour_cycle,
    light_log_grid,
    new_figure,
    plain_log_ticks,
)
from .marks import mode_marks
from .phase import anchor_frequency, anchor_phase, choose_phase_offset, wrap_phase
from .response import FrequencyResponse

__all__ = ["bode_plot"]


def _margin_lines(ax_m, ax_p, w, wp, report, colour) -> list:
    """MATLAB ``margin``-style lines: the rigid and aero gain margins as vertical bars from
    the curve to 0 dB at the phase crossover, the rigid phase margin as a bar from the curve to
    the critical phase at the gain crossover, each labelled with its value and frequency."""
    cls = getattr(report, "classified", None)
    if cls is None:
        return []
    out = []
    style = {"color": "0.15", "lw": 1.4, "zorder": 6}
    text = {"fontsize": 7, "color": "0.15", "textcoords": "offset points", "zorder": 7,
            "bbox": {"boxstyle": "round,pad=0.2", "fc": "white", "ec": "0.6", "lw": 0.5}}  # fmt: skip
    for name, value, freq in (("GM", getattr(cls, "rigid_gain_margin_db", None),
                               getattr(cls, "rigid_gm_frequency", None)),
                              ("aero GM", getattr(cls, "aero_gain_margin_db", None),
                               getattr(cls, "aero_frequency", None))):  # fmt: skip
        if value is None or freq is None or not (np.isfinite(value) and np.isfinite(freq)):
            continue
        if not w[0] <= freq <= w[-1]:
            continue
        level = -value if name == "GM" else value  # |L| at the crossing, dB
        out.append(ax_m.plot([freq, freq], [level, 0.0], **style)[0])
        out.append(ax_m.annotate(f"{name} {value:.1f} dB at {freq:.3g} rad/s", (freq, level / 2),
                                 xytext=(5, 0), va="center", **text))  # fmt: skip
    rx = getattr(cls, "rigid_crossover", None)
    pm = getattr(cls, "rigid_phase_margin_deg", None)
    if rx is not None and pm is not None and np.isfinite(pm) and w[0] <= rx.frequency <= w[-1]:
        j = int(np.argmin(np.abs(np.log(w / rx.frequency))))
        ph = wp.point_phase_deg[j]
        critical = ph - pm
        out.append(ax_p.plot([rx.frequency, rx.frequency], [critical, ph], **style)[0])
        out.append(ax_p.annotate(f"PM {pm:.1f}° at {rx.frequency:.3g} rad/s",
                                 (rx.frequency, (ph + critical) / 2), xytext=(5, 0), va="center",
                                 **text))  # fmt: skip
    return out


def bode_plot(
    response: FrequencyResponse,
    report=None,
    *,
    ax=None,
    window: float | None = None,
    offset: float | None = None,
    mark_modes: bool = True,
    mark_crossings: bool = True,
    colour: str | None = None,
    min_db: float = -80.0,
    wrap_beyond: float | None = None,
) -> dict:
    """Draw the Bode plot of one loop.

    Parameters
    ----------
    response : FrequencyResponse
    report : MarginReport, optional
        Marks its crossings (gain: circles on 0 dB; phase: squares on the critical phase).
    ax : (Axes, Axes), optional
        Magnitude and phase axes; a new two-row figure when omitted.
    window, offset : float, optional
        Wrap the phase into the window [offset, offset + window), degrees (the width 720° when
        only ``offset`` is given, the cheapest offset when only ``window`` is). Default: no
        wrapping, the whole unwrapped phase (module docstring).
    wrap_beyond : float, optional
        With ``window`` or ``offset``: wrap only when the unwrapped phase spans more than this,
        degrees (else draw it unwrapped). Default: always wrap when a window is given.
    mark_modes, mark_crossings : bool
    colour : str, optional
    min_db : float
        Lower limit of the magnitude axis, dB (the data range when it is narrower).

    Returns
    -------
    dict
        ``magnitude``, ``phase`` (Line2D), ``crossings`` (markers), ``modes`` (lines and
        texts), ``axes`` (the two Axes), ``offset``, ``window`` (deg: the phase axis' window;
        unwrapped, a window wider than the phase's range), ``wrapped`` (bool).
    """
    if ax is None:
        fig = new_figure(figsize=(8.0, 6.0))
        ax_m, ax_p = fig.subplots(2, 1, sharex=True)
    else:
        ax_m, ax_p = ax
    colour = colour or colour_cycle(0)
    w, mdb = response.omega, response.magnitude_db
    ph = anchor_phase(w, response.phase_deg, anchor_frequency(report))
    span = float(ph.max() - ph.min()) if ph.size else 0.0
    wrapped = (window is not None or offset is not None) and (
        wrap_beyond is None or span > wrap_beyond
    )
    if wrapped:
        window = 720.0 if window is None else window
        if offset is None:
            offset = choose_phase_offset([(ph, np.abs(response.values))], window=window)
    else:  # the whole phase: one "window" from its minimum to its maximum, nothing wraps
        window = offset = None
        lo, hi = (float(ph.min()), float(ph.max())) if ph.size else (-360.0, 0.0)
        offset = np.floor(lo / 90.0) * 90.0 - 45.0
        window = max(360.0 * np.ceil((np.ceil(hi / 90.0) * 90.0 + 45.0 - offset) / 360.0), 360.0)
    wp = wrap_phase(w, ph, mdb, offset=offset, window=window)
    (mline,) = ax_m.semilogx(w, mdb, color=colour, lw=1.2, label=response.label or None)
    (pline,) = ax_p.semilogx(wp.omega, wp.phase_deg, color=colour, lw=1.2)
    out: dict = {"magnitude": mline, "phase": pline, "crossings": [], "modes": [],
                 "axes": (ax_m, ax_p), "offset": offset, "window": window,
                 "wrapped": wrapped}  # fmt: skip
    for a in (ax_m, ax_p):
        a.grid(True, which="major", lw=0.3, alpha=0.6)
    ax_m.axhline(0.0, color=ZONE_COLOUR, lw=0.8, alpha=0.7)
    for c in -180.0 + 360.0 * np.arange(np.ceil((offset + 180.0) / 360.0),
                                        np.floor((offset + window + 180.0) / 360.0) + 1):  # fmt: skip
        ax_p.axhline(c, color=ZONE_COLOUR, lw=0.8, alpha=0.7)
    if mark_crossings and report is not None:
        for c in report.crossings.all:
            if not w[0] <= c.frequency <= w[-1]:
                continue
            j = int(np.argmin(np.abs(np.log(w / c.frequency))))
            if c.kind == "gain":
                (mk,) = ax_m.plot(
                    c.frequency, c.magnitude_db, "o", ms=5, mfc="white", mec=colour, zorder=5
                )
            else:
                (mk,) = ax_p.plot(c.frequency, wp.point_phase_deg[j], "s", ms=5, mfc="white", mec=colour,
                                  zorder=5)  # fmt: skip
            out["crossings"].append(mk)
    if mark_modes:
        for mm in mode_marks(response, report):
            mc = BENDING_COLOUR if mm.kind == "bending" else SLOSH_COLOUR
            for a in (ax_m, ax_p):
                out["modes"].append(a.axvline(mm.frequency, color=mc, lw=0.7, ls=":", alpha=0.9))
            out["modes"].append(
                ax_m.annotate(
                    mm.name,
                    (mm.frequency, 1.0),
                    xycoords=("data", "axes fraction"),
                    xytext=(2, -2),
                    textcoords="offset points",
                    rotation=90,
                    va="top",
                    fontsize=6,
                    color=mc,
                )  # fmt: skip
            )
    out["margins"] = _margin_lines(ax_m, ax_p, w, wp, report, colour) if report is not None else []
    finite = mdb[np.isfinite(mdb)]
    if finite.size:
        ax_m.set_ylim(
            max(min_db, np.floor(finite.min() / 10.0) * 10.0 - 5.0),
            np.ceil(finite.max() / 10.0) * 10.0 + 5.0,
        )
    top = offset + window
    if not wrapped and ph.size:
        top = np.ceil(float(ph.max()) / 90.0) * 90.0 + 45.0
    steps = (90.0, 180.0, 360.0, 720.0, 1440.0, 2880.0, 1e9)
    tick = next(t for t in steps if (top - offset) / t <= 10)
    ax_p.set_yticks(np.arange(np.ceil(offset / tick) * tick, top + 1e-9, tick))
    ax_p.set_ylim(offset, top)
    ax_m.set_xlim(w[0], w[-1])
    ax_m.set_ylabel("gain [dB]")
    ax_p.set_ylabel("phase [deg], wrapped" if wrapped else "phase [deg]")
    if wrapped and ph.size:
        j_lo = int(np.argmin(ph))
        out["note"] = ax_p.text(
            0.005, 0.02,
            (f"phase wrapped into [{offset:g}°, {offset + window:g}°): unwrapped it spans"
             f" {ph.max():.0f}° … {ph.min():.0f}° (reached at {w[j_lo]:.4g} rad/s)").replace("-", "−"),
            transform=ax_p.transAxes, fontsize=7, va="bottom", color="0.15", zorder=8,
            bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "0.6", "lw": 0.5},
        )  # fmt: skip
    ax_p.set_xlabel("frequency [rad/s]")
    sec = ax_m.secondary_xaxis(
        "top", functions=(lambda x: x / (2 * np.pi), lambda f: f * 2 * np.pi)
    )
    plain_log_ticks(ax_p.xaxis)
    plain_log_ticks(ax_m.xaxis)
    plain_log_ticks(sec.xaxis)
    sec.minorticks_off()
    for a in (ax_m, ax_p):  # minor grid without minor ticks (fast to draw)
        light_log_grid(a, "x")
    sec.set_xlabel("frequency [Hz]", fontsize=8)
    sec.tick_params(labelsize=7)
    return out
