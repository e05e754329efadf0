"""The report section of the flight-wide margins (:mod:`rocketlin.analysis.flight`).

:func:`flight_section` packs a :class:`~rocketlin.analysis.FlightMargins` into a
:class:`~rocketlin.report.ReportSection` for :func:`rocketlin.report.write_report`
(``extra_sections=``): the grid and its cost, the worst margin of each criterion over the
flight with its time and whether that point is interpolated, the staging gaps, the flagged
interpolated slices, and :func:`rocketlin.plot.flight.flight_figure`.
"""

from __future__ import annotations

import json
import math

import numpy as np

from ..plot.flight import flight_figure
from .html import esc, facts_table, png_img
from .render import FigureJob, figure_png
from .section import ReportSection

__all__ = ["flight_section", "flight_json"]


def flight_json(flight) -> str:
    """``flight.to_dict()`` as JSON text (non-finite numbers as null)."""
    return json.dumps(_safe(flight.to_dict()), indent=1, allow_nan=False)


def _safe(value):
    if isinstance(value, dict):
        return {str(k): _safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_safe(v) for v in value]
    if isinstance(value, np.ndarray):
        return _safe(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    return value


def _worst_table(flight) -> str:
    rows = []
    for w in flight.worst_by_criterion():
        scale, unit = (1000.0, "ms") if w.unit == "s" else (1.0, w.unit)
        cls = "pass" if w.value >= w.required else "fail"
        rows.append(
            f'<tr><td class="l">{esc(w.name)}</td><td>{esc(w.axis)}</td><td>{w.t:g}</td>'
            f'<td class="l">{esc(w.label)}{" (interpolated)" if w.interpolated else ""}</td>'
            f'<td class="{cls}">{scale * w.value:.4g} {esc(unit)}</td>'
            f"<td>{scale * w.required:.4g} {esc(unit)}</td></tr>"
        )
    head = ("<tr><th>criterion</th><th>axis</th><th>t [s]</th><th>point</th><th>worst</th>"
            "<th>required</th></tr>")  # fmt: skip
    return f"<table>{head}{''.join(rows)}</table>"


def flight_section(
    flight, *, criteria=None, seconds: float | None = None, draw: bool = True
) -> ReportSection:
    """A :class:`ReportSection` of ``flight`` (module docstring).

    Parameters
    ----------
    flight : FlightMargins
    criteria : Criteria, optional
        Requirement lines where no point carries a verdict.
    seconds : float, optional
        Wall time of the analysis, shown in the facts.
    draw : bool
        True: the chart is drawn here (the section's ``figures`` and ``pngs``); False: it is
        left to the report as the section's one ``jobs`` entry (drawn with the report's other
        charts, from its figure cache when unchanged).
    """
    if draw:
        fig = flight_figure(flight, criteria)
        png = figure_png(fig, 100)  # drawn once, for the HTML and the PDF
        image, drawn = (
            png_img(png, alt="margins over the flight"),
            {"figures": (fig,), "pngs": (png,)},
        )
    else:
        image = ReportSection.slot(0)
        drawn = {"jobs": (FigureJob("flight", flight_figure, (flight, criteria)),)}
    n_t = flight.times.size
    n_i = len({p.t for p in flight.points if p.interpolated})
    w = flight.worst
    facts = [
        ("grid", f"every {flight.step:g} s between the slices, plus flight events"),
        (
            "times analysed",
            f"{n_t} ({n_t - n_i} delivered slices, {n_i} interpolated) × {', '.join(flight.axes)}",
        ),  # fmt: skip
        ("events", ", ".join(f"{e.name} {e.t:.4g} s" for e in flight.events) or "—"),
        (
            "whole-flight verdict",
            "every point meets every criterion"
            if flight.passed
            else f"FAILS: {len(flight.failures)} of {len(flight.points)} points violate a "
            "criterion (this verdict, slices and interpolated points alike, is the report's "
            "exit code)",
        ),  # fmt: skip
    ]
    for line in flight.failure_lines():
        facts.append(("fails at", line))
    if w is not None:
        facts.append((
            "worst margin over the flight",
            f"{w.name} {w.value:.4g} {w.unit} (required {w.required:.4g}) at t = {w.t:g} s "
            f"({w.axis}, {'interpolated' if w.interpolated else 'slice'} {w.label})",
        ))  # fmt: skip
    if flight.unstable:
        ts = sorted({p.t for p in flight.unstable})
        facts.append(("unstable closed loop", ", ".join(f"{t:g}" for t in ts) + " s"))
    for g in flight.gaps:
        facts.append(("no plant (staging)", f"{g.t_start:g} … {g.t_end:g} s: {g.reason}"))
    if seconds is not None:
        facts.append(("cost", f"{seconds:.1f} s"))
    body = [
        "<p>Every loop analysed on a time grid between the delivered slices; the plant between "
        "slices comes from the one interpolation rule of <code>rocketlin.vehicle."
        "interpolation</code> (tracked modes, degenerate pairs as subspaces). Delivered slices "
        "are large markers, interpolated points small ones; a cross marks an interpolated "
        "slice that kept a mode with no match in the other delivery.</p>",
        facts_table(facts),
        image,
        "<h3>Worst margin of each criterion over the flight</h3>",
        _worst_table(flight),
    ]
    flagged = flight.flagged
    if flagged:
        seen, items = set(), []
        for p in flagged:
            for n in p.notes:
                key = n.split(":")[0]
                if key not in seen:
                    seen.add(key)
                    items.append(f"<li>{esc(n)} (e.g. t = {p.t:g} s)</li>")
        body += ["<h3>Flagged interpolated slices</h3>", f"<ul>{''.join(items)}</ul>"]
    return ReportSection(title=f"Margins over the flight — {flight.vehicle}", html="\n".join(body),
                         verdict=_headline(flight), **drawn)  # fmt: skip


def _headline(flight) -> tuple[bool, str]:
    """(passed, one line) of the whole-flight check, for the report's headline."""
    n = len(flight.points)
    if flight.passed:
        return True, f"whole flight: every one of {n} points meets every criterion"
    bad = flight.failures
    between = sorted({p.t for p in bad if p.interpolated})
    text = f"whole flight: FAILS at {len(bad)} of {n} points"
    if between:
        shown = ", ".join(f"{t:g}" for t in between[:6]) + (", …" if len(between) > 6 else "")
        text += f" ({len(between)} times between slices: {shown} s)"
    return False, text
