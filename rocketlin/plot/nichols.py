"""Nichols chart: open-loop gain (dB) against open-loop phase (deg), one or several loops.

Critical points of 1 + L = 0 sit at (−180° + k·360°, 0 dB). Around each one the exclusion zone
of the criteria is drawn as a rhombus: up to +aero GM (a point of L above the critical point
means the gain may fall that far), down to −rigid GM, and ±PM sideways (docs/theory/margins.md). The
phase is wrapped as :mod:`rocketlin.plot.phase` describes, one common window for all curves,
chosen by :func:`nichols_window`: every lobe above −20 dB whole, 720° wide or wider.
Mode frequencies and crossings are marked on the curves.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..axes import AXES
from ..vehicle.model import Criteria
from ._mpl import BENDING_COLOUR, SLOSH_COLOUR, ZONE_COLOUR, axes_or_new, colour_cycle
from .marks import frequency_ticks, mode_marks, place_labels
from .phase import (
    anchor_frequency,
    anchor_phase,
    choose_phase_offset,
    choose_phase_window,
    wrap_phase,
)
from .response import FrequencyResponse

__all__ = ["nichols_plot", "exclusion_zone", "nichols_offset", "nichols_window", "short_mode_name"]


def short_mode_name(name: str) -> str:
    """``bend1.pitch`` → ``bend1`` (the axis is the chart's); other names unchanged."""
    head, _, tail = name.rpartition(".")
    return head if head and tail in AXES else name


def _anchored(responses, reports) -> list[tuple[np.ndarray, np.ndarray]]:
    responses = list(responses)
    reports = list(reports) if reports is not None else [None] * len(responses)
    return [
        (anchor_phase(r.omega, r.phase_deg, anchor_frequency(rep)), np.abs(r.values))
        for r, rep in zip(responses, reports, strict=True)
    ]


def nichols_window(responses, reports=None) -> tuple[float, float]:
    """The phase window (offset, width), deg, that :func:`nichols_plot` chooses for these loops.

    One rule for every chart (:func:`rocketlin.plot.phase.choose_phase_window`): every lobe
    above −20 dB of every response whole, the narrowest width 720°, 1080°, … that allows it.
    Pass the result as ``offset=``, ``window=`` to draw a slice's chart in the same window as
    the overlay of all slices.

    Parameters
    ----------
    responses : sequence of FrequencyResponse
        The loops drawn in the chart.
    reports : sequence of MarginReport or None
        Their margin reports (anchor each phase at the rigid crossover); None: anchor at the
        first sample.

    Returns
    -------
    (float, float)
        The window's lower phase and its width, deg.
    """
    return choose_phase_window(_anchored(responses, reports))


def nichols_offset(responses, reports=None, *, window: float | None = None) -> float:
    """The phase window start (deg) that :func:`nichols_plot` chooses for these responses.

    With ``window=None`` the start of :func:`nichols_window`; with a given width (deg), the
    cheapest start of a window that wide (:func:`rocketlin.plot.phase.choose_phase_offset`).

    Parameters
    ----------
    responses : sequence of FrequencyResponse
        The loops drawn in the chart.
    reports : sequence of MarginReport or None
        Their margin reports (anchor each phase at the rigid crossover); None: anchor at the
        first sample.
    window : float or None
        Width of the phase window, deg; None: chosen with the offset.

    Returns
    -------
    float
        The window's lower phase, deg.
    """
    if window is None:
        return nichols_window(responses, reports)[0]
    return choose_phase_offset(_anchored(responses, reports), window=window)


def exclusion_zone(criteria: Criteria, *, centre_deg: float = -180.0) -> np.ndarray:
    """Vertices (phase deg, gain dB) of the rhombus around one critical point, shape (5, 2).

    Up to +``aero_gain_margin_db``, down to −``rigid_gain_margin_db``, ±``phase_margin_deg``.

    Parameters
    ----------
    criteria : Criteria
        Required margins: ``aero_gain_margin_db`` and ``rigid_gain_margin_db`` (dB),
        ``phase_margin_deg`` (deg).
    centre_deg : float
        Phase of the critical point the rhombus surrounds, deg (−180 + k·360).
    """
    up, down, half = (
        criteria.aero_gain_margin_db,
        criteria.rigid_gain_margin_db,
        criteria.phase_margin_deg,
    )
    c = centre_deg
    return np.array([[c - half, 0.0], [c, up], [c + half, 0.0], [c, -down], [c - half, 0.0]])


def nichols_plot(
    responses: FrequencyResponse | Sequence[FrequencyResponse],
    reports=None,
    *,
    ax=None,
    criteria: Criteria | None = None,
    window: float | None = None,
    offset: float | None = None,
    min_db: float = -50.0,
    max_db: float = 60.0,
    mark_modes: bool = True,
    mark_crossings: bool = True,
    colours: Sequence[str] | None = None,
    legend: bool = True,
    linewidths: Sequence[float] | None = None,
    frequency_labels: bool | None = None,
) -> dict:
    """Draw one or several open loops on a Nichols chart.

    Parameters
    ----------
    responses : FrequencyResponse or sequence of them
        Several responses are overlaid (slices, axes, dispersed cases).
    reports : MarginReport or sequence of (MarginReport or None), optional
        One per response: anchors the phase at the rigid crossover and marks the crossings.
    ax : matplotlib Axes, optional
        New figure when omitted.
    criteria : Criteria, optional
        Draws the exclusion zone around every critical point in view.
    window : float, optional
        Width of the phase window, degrees (multiple of 360). When both ``window`` and
        ``offset`` are omitted they are chosen together (:func:`nichols_window`); a given
        ``offset`` alone means a 720° window, a given ``window`` alone its cheapest offset.
    offset : float, optional
        Start of the phase window, degrees.
    min_db, max_db : float
        Gain range shown, dB (the data range when it is narrower).
    mark_modes, mark_crossings : bool
        Mark the responses' mode frequencies / the reports' crossings.
    colours : sequence of str, optional
    legend : bool
        Curve labels and a key to the markers (crossings, modes, critical points).
    linewidths : sequence of float, optional
        Line width of each curve, points (e.g. thicker for failing slices).
    frequency_labels : bool, optional
        Frequency ticks (dots labelled in rad/s at 1 and 3 × 10^n) and arrows in the direction of
        increasing ω along the curves; default: when there is a single response.

    Returns
    -------
    dict
        ``curves`` (Line2D per response), ``critical`` (markers), ``zones`` (patches),
        ``modes`` and ``crossings`` (marker lines and texts), ``offset`` and ``window`` (deg),
        ``legend``.
    """
    if isinstance(responses, FrequencyResponse):
        responses = [responses]
        reports = [reports]
    responses = list(responses)
    reports = list(reports) if reports is not None else [None] * len(responses)
    if len(reports) != len(responses):
        from ..errors import AnalysisError

        raise AnalysisError(
            f"nichols_plot: {len(reports)} reports for {len(responses)} responses (one each, or None)"
        )
    ax = axes_or_new(ax, figsize=(7.5, 6.0))
    phases = [
        anchor_phase(r.omega, r.phase_deg, anchor_frequency(rep))
        for r, rep in zip(responses, reports, strict=True)
    ]
    curves = [(p, np.abs(r.values)) for p, r in zip(phases, responses, strict=True)]
    if offset is None and window is None:
        offset, window = choose_phase_window(curves)
    elif offset is None:
        offset = choose_phase_offset(curves, window=window)
    elif window is None:
        window = 720.0
    out: dict = {
        "curves": [],
        "critical": [],
        "zones": [],
        "modes": [],
        "crossings": [],
        "offset": offset,
        "window": window,
    }
    lo_db, hi_db = np.inf, -np.inf
    labels: list = []
    if frequency_labels is None:
        frequency_labels = len(responses) == 1
    for i, (resp, rep, ph) in enumerate(zip(responses, reports, phases, strict=True)):
        colour = colours[i] if colours is not None else colour_cycle(i)
        mdb = resp.magnitude_db
        wp = wrap_phase(resp.omega, ph, mdb, offset=offset, window=window)
        lw = linewidths[i] if linewidths is not None else 1.3
        (line,) = ax.plot(
            wp.phase_deg, wp.magnitude_db, color=colour, lw=lw, label=resp.label or None
        )
        out["curves"].append(line)
        finite = mdb[np.isfinite(mdb)]
        if finite.size:
            lo_db, hi_db = min(lo_db, finite.min()), max(hi_db, finite.max())
        if mark_modes:
            for mm in mode_marks(resp, rep):
                j = mm.index
                if not (min_db <= mdb[j] <= max_db):
                    continue
                mc = BENDING_COLOUR if mm.kind == "bending" else SLOSH_COLOUR
                (mk,) = ax.plot(wp.point_phase_deg[j], mdb[j], marker="D", ms=5, color=mc, ls="none",
                                zorder=4)  # fmt: skip
                out["modes"].append(mk)
                labels.append((wp.point_phase_deg[j], mdb[j],
                               f"{short_mode_name(mm.name)} {mm.frequency:.3g} rad/s", mc))  # fmt: skip
        if frequency_labels:
            pts = wp.point_phase_deg
            for j, nominal in frequency_ticks(resp.omega):
                if not (min_db <= mdb[j] <= max_db) or j + 1 >= len(pts):
                    continue
                ax.plot(pts[j], mdb[j], "o", ms=2.5, color="0.15", zorder=4)
                labels.append((pts[j], mdb[j], f"{nominal:g}", "0.25"))
                if abs(pts[j + 1] - pts[j]) < 30.0:
                    ax.annotate("", xy=(pts[j + 1], mdb[j + 1]), xytext=(pts[j], mdb[j]), zorder=4,
                                arrowprops={"arrowstyle": "-|>", "color": colour, "lw": 0.8,
                                            "mutation_scale": 9, "shrinkA": 0, "shrinkB": 0})  # fmt: skip
        if mark_crossings and rep is not None:
            for c in rep.crossings.all:
                if not resp.omega[0] <= c.frequency <= resp.omega[-1] or c.magnitude_db < min_db:
                    continue
                j = int(np.argmin(np.abs(np.log(resp.omega / max(c.frequency, resp.omega[0])))))
                (mk,) = ax.plot(wp.point_phase_deg[j], mdb[j], ls="none", zorder=5,
                                marker="o" if c.kind == "gain" else "s", ms=4, mfc="white", mec=colour)  # fmt: skip
                out["crossings"].append(mk)
    lo = max(min_db, np.floor((lo_db - 3.0) / 10.0) * 10.0) if np.isfinite(lo_db) else min_db
    hi = min(max_db, np.ceil((hi_db + 3.0) / 10.0) * 10.0) if np.isfinite(hi_db) else max_db
    hi = max(hi, 10.0 + (criteria.aero_gain_margin_db if criteria is not None else 0.0))
    lo = min(lo, -10.0 - (criteria.rigid_gain_margin_db if criteria is not None else 0.0))
    ax.set_xlim(offset, offset + window)
    ax.set_ylim(lo, hi)
    centres = -180.0 + 360.0 * np.arange(np.ceil((offset + 180.0) / 360.0),
                                         np.floor((offset + window + 180.0) / 360.0) + 1)  # fmt: skip
    for c in centres:
        if criteria is not None:
            z = exclusion_zone(criteria, centre_deg=float(c))
            (patch,) = ax.fill(z[:, 0], z[:, 1], color=ZONE_COLOUR, alpha=0.15, lw=0.8, zorder=1)
            out["zones"].append(patch)
        (mk,) = ax.plot(c, 0.0, marker="+", ms=12, mew=2, color=ZONE_COLOUR, ls="none", zorder=6)
        out["critical"].append(mk)
    ax.axhline(0.0, color="0.6", lw=0.6, zorder=0)
    tick = 90.0 if window <= 720.0 else 180.0 if window <= 1440.0 else 360.0
    ax.set_xticks(np.arange(np.ceil(offset / tick) * tick, offset + window + 1e-9, tick))
    ax.grid(True, lw=0.4, alpha=0.6)
    ax.set_xlabel("open-loop phase [deg]")
    ax.set_ylabel("open-loop gain [dB]")
    out["labels"] = place_labels(ax, labels, fontsize=7.0)
    if legend:
        from matplotlib.lines import Line2D

        handles = [c for c in out["curves"] if c.get_label() and not c.get_label().startswith("_")]
        key = []
        if out["crossings"]:
            key += [Line2D([], [], ls="none", marker="o", ms=5, mfc="white", mec="0.2",
                           label="gain crossing (0 dB)"),
                    Line2D([], [], ls="none", marker="s", ms=5, mfc="white", mec="0.2",
                           label="phase crossing (−180° + k·360°)")]  # fmt: skip
        if out["modes"]:
            key += [Line2D([], [], ls="none", marker="D", ms=5, color=BENDING_COLOUR,
                           label="bending mode at its loaded resonance"),
                    Line2D([], [], ls="none", marker="D", ms=5, color=SLOSH_COLOUR,
                           label="slosh mode at its loaded resonance")]  # fmt: skip
        if frequency_labels:
            key.append(Line2D([], [], ls="none", marker="o", ms=2.5, color="0.15",
                              label="ω [rad/s] (arrow: increasing ω)"))  # fmt: skip
        key.append(Line2D([], [], ls="none", marker="+", ms=9, mew=2, color=ZONE_COLOUR,
                          label="critical point" + (" and exclusion zone" if criteria else "")))  # fmt: skip
        out["legend"] = ax.legend(handles=handles + key, loc="upper left", bbox_to_anchor=(1.01, 1.0),
                                  borderaxespad=0.0, fontsize=7, framealpha=0.9)  # fmt: skip
    return out
