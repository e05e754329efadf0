"""Margins as functions of flight time over the whole flight (:mod:`rocketlin.analysis.flight`).

:func:`flight_margin_plot` draws one margin quantity (:mod:`rocketlin.plot.quantities`) of a
:class:`~rocketlin.analysis.FlightMargins` against flight time, one line per axis over the fine
grid: delivered slices as large filled markers, interpolated points as small dots, flagged
interpolated points (an unmatched mode kept) as crosses, unstable closed loops hollow, staging
gaps shaded, the requirement as a horizontal line and the worst point over the flight ringed.
:func:`flight_figure` puts the usual quantities on one page.
"""

from __future__ import annotations

import math

import numpy as np

from ..vehicle.model import Criteria
from ._mpl import AXIS_COLOURS, FAIL_COLOUR, axes_or_new, new_figure
from .quantities import MarginQuantity, quantity

__all__ = ["flight_margin_plot", "flight_figure", "FLIGHT_QUANTITIES"]

FLIGHT_QUANTITIES = (
    "rigid_gain_margin",
    "rigid_phase_margin",
    "aero_gain_margin",
    "delay_margin",
    "flex_gain_margin",
    "flex_phase_margin",
)
"""The quantities :func:`flight_figure` draws."""

_GAP_COLOUR = "#bdbdbd"


def flight_margin_plot(
    flight, what: str | MarginQuantity, *, ax=None, criteria: Criteria | None = None,
    legend: bool = True,
) -> dict:  # fmt: skip
    """One margin of every point of ``flight`` against flight time (module docstring).

    Parameters
    ----------
    flight : FlightMargins
    what : str or MarginQuantity
        A :data:`~rocketlin.plot.quantities.MARGIN_QUANTITIES` name.
    ax : Axes, optional
    criteria : Criteria, optional
        Requirement line when no point carries a verdict.
    legend : bool

    Returns
    -------
    dict
        ``lines`` (per axis), ``slices`` and ``interpolated`` (marker artists), ``flagged``,
        ``unstable``, ``gaps`` (spans), ``worst`` (the ringed marker or None),
        ``requirement`` (Line2D or None).
    """
    q = quantity(what) if isinstance(what, str) else what
    ax = axes_or_new(ax, figsize=(7.0, 3.5))
    out: dict = {"lines": [], "slices": [], "interpolated": [], "flagged": [], "unstable": [],
                 "gaps": [], "worst": None, "requirement": None}  # fmt: skip
    for g in flight.gaps:
        out["gaps"].append(ax.axvspan(g.t_start, g.t_end, color=_GAP_COLOUR, alpha=0.35, lw=0))
    scale = 1000.0 if q.unit == "s" else 1.0
    unit = "ms" if q.unit == "s" else q.unit
    required = None
    worst = None
    for axis in flight.axes:
        pts = [p for p in flight.points if p.axis == axis]
        ts = np.array([p.t for p in pts])
        vals = np.array([_value(q, p.margins) for p in pts]) * scale
        colour = AXIS_COLOURS.get(axis, "C0")
        # a line broken at the gaps (NaN between the segments)
        line_t, line_v = [], []
        for i, (t, v) in enumerate(zip(ts, vals, strict=True)):
            if i and any(g.t_start <= ts[i - 1] and t >= g.t_end for g in flight.gaps):
                line_t.append(np.nan)
                line_v.append(np.nan)
            line_t.append(t)
            line_v.append(v)
        (ln,) = ax.plot(line_t, line_v, "-", color=colour, lw=1.2, label=axis)
        out["lines"].append(ln)
        stable = np.array([p.margins.report is not None and p.margins.report.stable for p in pts])
        delivered = np.array([not p.interpolated for p in pts])
        flagged = np.array([bool(p.notes) for p in pts])
        sel = delivered & stable
        out["slices"].append(ax.plot(ts[sel], vals[sel], "o", color=colour, ms=6, zorder=3)[0])
        sel = ~delivered & stable & ~flagged
        out["interpolated"].append(ax.plot(ts[sel], vals[sel], ".", color=colour, ms=4)[0])
        if np.any(flagged):
            out["flagged"].append(ax.plot(ts[flagged], vals[flagged], "x", color=FAIL_COLOUR,
                                          ms=6, mew=1.2, zorder=4)[0])  # fmt: skip
        if np.any(~stable):
            out["unstable"].append(ax.plot(ts[~stable], vals[~stable], "o", mfc="none",
                                           mec=FAIL_COLOUR, ms=6, zorder=4)[0])  # fmt: skip
        for p, v in zip(pts, vals, strict=True):
            if not math.isfinite(v):
                continue
            r = q.requirement(p.margins)
            if r is not None and required is None:
                required = r
            rel = v / scale - (required or 0.0)
            if worst is None or rel < worst[0]:
                worst = (rel, p.t, v)
    if required is None:
        required = q.requirement(None, criteria)
    if required is not None:
        out["requirement"] = ax.axhline(required * scale, color=FAIL_COLOUR, lw=0.9, ls="--")
    if worst is not None:
        out["worst"] = ax.plot(worst[1], worst[2], "o", mfc="none", mec="k", ms=11, mew=1.2,
                               zorder=5)[0]  # fmt: skip
    ax.set_xlabel("flight time [s]", fontsize=8)
    ax.set_ylabel(f"{q.label} [{unit}]", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(True, lw=0.3)
    if legend and flight.axes:
        ax.legend(fontsize=7, loc="best")
    return out


def flight_figure(flight, criteria: Criteria | None = None, *, quantities=FLIGHT_QUANTITIES):
    """The usual margins against flight time on one page; returns the Figure."""
    n = len(quantities)
    rows = (n + 1) // 2
    fig = new_figure(figsize=(9.0, 2.4 * rows + 0.8), layout=None)
    fig.subplots_adjust(left=0.08, right=0.98, top=1 - 0.6 / (2.4 * rows + 0.8), bottom=0.07,
                        hspace=0.45, wspace=0.25)  # fmt: skip
    axes = np.atleast_1d(fig.subplots(rows, 2, sharex=True)).reshape(-1)
    for i, (ax, name) in enumerate(zip(axes, quantities, strict=False)):
        flight_margin_plot(flight, name, ax=ax, criteria=criteria, legend=i == 0)
    for ax in axes[n:]:
        ax.set_visible(False)
    fig.suptitle(
        f"{flight.vehicle}: margins over the flight (● delivered slice, · interpolated every "
        f"{flight.step:g} s, × flagged, ○ unstable, grey: no plant; ring: worst)",
        fontsize=9,
    )
    return fig


def _value(q: MarginQuantity, result) -> float:
    v = q.value(result)
    return float("nan") if v is None else float(v)
