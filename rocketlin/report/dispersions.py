"""The dispersions section of a margin report: statistics tables, Nichols clouds, histograms.

:func:`dispersion_section` turns :class:`~rocketlin.dispersions.DispersionResults` into a
:class:`~rocketlin.report.ReportSection` (HTML fragment with the charts as base64 PNG, and the
same charts as figures for the PDF). Per (slice, axis):

* counts: cases, fraction with a stable closed loop, fraction meeting every criterion, failed
  cases, the unstable cases;
* one row per margin: required value, minimum, percentiles, mean, fraction of all cases meeting
  its criterion and the worst case (definitions in :mod:`rocketlin.dispersions.results`);
* the worst cases of the loop margins with their drawn values (enough to rebuild each one);
* a **Nichols cloud** (:func:`nichols_cloud_figure`): every case's open loop, the nominal one on
  top, unstable cases in red, the critical points −180° + k·360° with the rhombus of the required
  (dispersed) margins; phases are unwrapped, shifted by whole turns so that the first 0 dB
  crossing lies in [−360°, 0°) (the rigid loop beside −180°) and shown in the window
  [−540°, 180°), cut where they leave it;
* **histograms** of the loop margins over the stable cases (:func:`histogram_figure`), with the
  required and the nominal values marked.

matplotlib is imported only inside the figure functions (Agg canvas, no pyplot).
"""

from __future__ import annotations

import html
import math
from collections.abc import Sequence

import numpy as np

from .html import figure_img
from .section import ReportSection
from .tables import special_value_text

__all__ = ["dispersion_section", "nichols_cloud_figure", "histogram_figure", "LOOP_METRICS"]

LOOP_METRICS: tuple[str, ...] = (
    "aero_gain_margin_db",
    "rigid_gain_margin_db",
    "rigid_phase_margin_deg",
    "delay_margin_s",
    "disk_gain_margin_db",
    "disk_phase_margin_deg",
)
_WINDOW = (-540.0, 180.0)
_CLOUD_COLOUR = "#1565c0"
FAIL_COLOUR = "#c62828"
ZONE_COLOUR = "#e53935"


def new_figure(*, figsize: tuple[float, float]):
    """A Figure on an Agg canvas, without pyplot."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    return fig


def _esc(text) -> str:
    return html.escape(str(text), quote=True)


def _fmt(x, unit: str = "") -> str:
    special = special_value_text(x)
    if special is not None:
        return special
    x = float(x)
    if unit == "s":
        return f"{x * 1e3:.1f} ms"
    return f"{x:.3g}" if abs(x) < 1e-2 else f"{x:.2f}"


def _title(sd) -> str:
    between = ", interpolated" if getattr(sd, "interpolated", False) else ""
    return f"{sd.vehicle} · {sd.slice_name} (t = {sd.t:g} s{between}) · {sd.axis}"


# --------------------------------------------------------------------- Nichols cloud
def _nichols_pieces(omega: np.ndarray, response: np.ndarray) -> list[np.ndarray]:
    """Polylines (phase deg, gain dB) of one response in the window, cut at its edges."""
    mag = 20.0 * np.log10(np.maximum(np.abs(response), 1e-300))
    ph = np.degrees(np.unwrap(np.angle(response)))
    below = np.flatnonzero((mag[:-1] >= 0.0) & (mag[1:] < 0.0))
    ref = ph[below[0]] if below.size else ph[ph.size // 2]
    ph = ph - 360.0 * np.ceil(ref / 360.0)
    lo, hi = _WINDOW
    wrapped = (ph - lo) % (hi - lo) + lo
    cuts = np.flatnonzero(np.abs(np.diff(wrapped)) > 180.0) + 1
    pts = np.column_stack([wrapped, mag])
    return [p for p in np.split(pts, cuts) if len(p) > 1]


def nichols_cloud_figure(sd, *, min_db: float = -40.0, max_db: float = 40.0):
    """Nichols chart of every case of one :class:`~rocketlin.dispersions.SliceDispersion`.

    Parameters
    ----------
    sd : SliceDispersion
        With stored responses (``sd.nichols``).
    min_db, max_db : float
        Gain range shown, dB.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D

    fig = new_figure(figsize=(9.0, 6.5))
    fig.subplots_adjust(left=0.09, right=0.98, top=0.92, bottom=0.09)
    ax = fig.add_subplot()
    responses = {} if sd.nichols is None else dict(sd.nichols.responses)
    unstable = set(sd.unstable_cases.tolist()) | set(sd.failed_cases.tolist())
    stable_segs, unstable_segs = [], []
    for case, (w, lv) in responses.items():
        if case < 0:
            continue
        (unstable_segs if case in unstable else stable_segs).extend(_nichols_pieces(w, lv))
    if stable_segs:
        ax.add_collection(
            LineCollection(stable_segs, colors=_CLOUD_COLOUR, linewidths=0.5, alpha=0.15)
        )
    if unstable_segs:
        ax.add_collection(
            LineCollection(unstable_segs, colors=FAIL_COLOUR, linewidths=0.5, alpha=0.3)
        )
    if -1 in responses:
        for piece in _nichols_pieces(*responses[-1]):
            ax.plot(piece[:, 0], piece[:, 1], color="black", linewidth=1.4)
    up = sd.required.get("aero_gain_margin_db", 0.0)
    down = sd.required.get("rigid_gain_margin_db", 0.0)
    half = sd.required.get("rigid_phase_margin_deg", 0.0)
    for c in (-540.0, -180.0):
        ax.fill(
            [c - half, c, c + half, c, c - half], [0.0, up, 0.0, -down, 0.0],
            facecolor=ZONE_COLOUR, alpha=0.25, edgecolor=ZONE_COLOUR, linewidth=0.8,
        )  # fmt: skip
        ax.plot([c], [0.0], marker="+", color=ZONE_COLOUR, markersize=10)
    ax.set_xlim(*_WINDOW)
    ax.set_ylim(min_db, max_db)
    ax.set_xticks(np.arange(_WINDOW[0], _WINDOW[1] + 1, 90.0))
    ax.axhline(0.0, color="#9e9e9e", linewidth=0.6)
    ax.set_xlabel("open-loop phase [deg]")
    ax.set_ylabel("open-loop gain [dB]")
    ax.grid(True, linewidth=0.3, alpha=0.6)
    n_st = sd.n_cases - len(unstable)
    ax.legend(
        handles=[
            Line2D([], [], color=_CLOUD_COLOUR, alpha=0.6, label=f"stable cases ({n_st})"),
            Line2D([], [], color=FAIL_COLOUR, alpha=0.6, label=f"unstable or failed ({len(unstable)})"),
            Line2D([], [], color="black", linewidth=1.4, label="nominal"),
        ],
        loc="upper right", fontsize=8,
    )  # fmt: skip
    fig.suptitle(f"Nichols cloud — {_title(sd)}", fontsize=10)
    return fig


# --------------------------------------------------------------------- histograms
def histogram_figure(sd, metrics: Sequence[str] = LOOP_METRICS, *, bins: int = 30):
    """Histograms of ``metrics`` over the stable cases, required and nominal values marked."""
    fig = new_figure(figsize=(11.0, 6.5))
    fig.subplots_adjust(left=0.06, right=0.98, top=0.9, bottom=0.09, hspace=0.45, wspace=0.25)
    cols = 3
    rows = max(1, math.ceil(len(metrics) / cols))
    axes = np.atleast_1d(fig.subplots(rows, cols)).ravel()
    nominal = (sd.nominal or {}).get("metrics", {})
    for ax, metric in zip(axes, metrics, strict=False):
        st = sd.metric_statistics(metric, worst=0)
        scale = 1e3 if st.unit == "s" else 1.0
        unit = "ms" if st.unit == "s" else st.unit
        v = sd.values(metric) * scale if metric in sd.metrics else np.array([])
        v = v[np.isfinite(v)]
        ax.set_title(f"{metric} [{unit}]", fontsize=8)
        ax.tick_params(labelsize=7)
        if v.size == 0:
            ax.text(0.5, 0.5, "no stable case\nwith a finite value", ha="center", va="center",
                    transform=ax.transAxes, fontsize=8, color="#616161")  # fmt: skip
            continue
        ax.hist(v, bins=bins, color=_CLOUD_COLOUR, alpha=0.7)
        if st.required is not None:
            ax.axvline(st.required * scale, color=FAIL_COLOUR, linestyle="--", linewidth=1.0,
                       label="required")  # fmt: skip
        nom = nominal.get(metric)
        if nom is not None and np.isfinite(nom):
            ax.axvline(nom * scale, color="black", linewidth=1.0, label="nominal")
        ax.legend(fontsize=6, loc="best")
    for ax in axes[len(metrics) :]:
        ax.set_visible(False)
    fig.suptitle(
        f"Margins of the {int((sd.stable & sd.ok).sum())} stable cases of {sd.n_cases} — {_title(sd)}",
        fontsize=10,
    )
    return fig


# --------------------------------------------------------------------- HTML
def _stats_table(sd) -> str:
    head = ("margin", "unit", "required", "min", "p1", "p5", "p50", "p95", "p99", "mean",
            "meeting", "worst case")  # fmt: skip
    rows = ["<table><tr>" + "".join(f"<th>{h}</th>" for h in head) + "</tr>"]
    for st in sd.statistics(worst=1):
        if st.metric not in LOOP_METRICS and st.n_values == 0:
            continue
        p = st.percentiles
        meet = "—" if math.isnan(st.fraction_meeting) else f"{100 * st.fraction_meeting:.1f} %"
        ok = st.fraction_meeting == 1.0
        cls = (
            "" if math.isnan(st.fraction_meeting) else (' class="pass"' if ok else ' class="fail"')
        )
        worst = f"#{st.worst[0].case}" if st.worst else "—"
        cells = [
            f'<td class="l">{_esc(st.metric)}</td>', f"<td>{_esc(st.unit)}</td>",
            f"<td>{_fmt(st.required, st.unit)}</td>", f"<td>{_fmt(st.minimum, st.unit)}</td>",
            *(f"<td>{_fmt(p.get(q), st.unit)}</td>" for q in (1.0, 5.0, 50.0, 95.0, 99.0)),
            f"<td>{_fmt(st.mean, st.unit)}</td>", f"<td{cls}>{meet}</td>", f"<td>{worst}</td>",
        ]  # fmt: skip
        rows.append("<tr>" + "".join(cells) + "</tr>")
    rows.append("</table>")
    return "\n".join(rows)


def _worst_table(sd, k: int) -> str:
    rows = ['<table><tr><th>margin</th><th>case</th><th>value</th><th class="l">draws</th></tr>']
    for metric in LOOP_METRICS:
        if metric not in sd.metrics:
            continue
        unit = sd.metric_statistics(metric, worst=0).unit
        for w in sd.worst_cases(metric, k):
            draws = ", ".join(f"{_esc(n)} = {x:.6g}" for n, x in w.draws.items())
            rows.append(
                f'<tr><td class="l">{_esc(metric)}</td><td>#{w.case}</td><td>{_fmt(w.value, unit)}</td>'
                f'<td class="l"><details><summary>{len(w.draws)} values</summary>{draws}</details></td></tr>'
            )
    rows.append("</table>")
    return "\n".join(rows)


def _box_table(sd, cases) -> str:
    """The deterministic worst cases over the box of this (slice, axis), beside the sampled
    minimum of the same metric; empty when the run computed none."""
    mine = [c for c in cases if c.slice_name == sd.slice_name and c.axis == sd.axis]
    if not mine:
        return ""
    rows = [
        "<h4>Worst cases over the dispersion box</h4>",
        '<p class="note">A deterministic search of the box (each parameter\'s support, or mean ±'
        " corner_sigma·std for a normal one): the smallest value found, the worst corner, and the"
        " Monte Carlo minimum of the same margin. The search's value is attained at the point"
        " listed (a lower bound would need a proof the search cannot give).</p>",
        "<table><tr><th>margin</th><th>unit</th><th>required</th><th>nominal</th><th>box worst</th>"
        '<th>worst corner</th><th>MC min</th><th>method</th><th class="l">at</th></tr>',
    ]
    for c in mine:
        st = sd.metric_statistics(c.metric, worst=0) if c.metric in sd.metrics else None
        unit = st.unit if st is not None else ""
        req = st.required if st is not None else None
        bad = req is not None and not math.isnan(req) and c.result.value < req
        cls = (
            "" if req is None or math.isnan(req) else (' class="fail"' if bad else ' class="pass"')
        )
        at = ", ".join(f"{_esc(n)} = {x:.6g}" for n, x in c.result.point.items())
        rows.append(
            f'<tr><td class="l">{_esc(c.metric)}</td><td>{_esc(unit)}</td>'
            f"<td>{_fmt(req, unit)}</td><td>{_fmt(c.nominal, unit)}</td>"
            f"<td{cls}>{_fmt(c.result.value, unit)}</td><td>{_fmt(c.result.vertex_value, unit)}</td>"
            f"<td>{_fmt(st.minimum if st is not None else None, unit)}</td>"
            f"<td>{_esc(c.result.method)} ({c.result.evaluations} evaluations)</td>"
            f'<td class="l"><details><summary>{len(c.result.point)} values</summary>{at}'
            "</details></td></tr>"
        )
    rows.append("</table>")
    return "\n".join(rows)


def dispersion_section(results, *, worst: int = 5, charts: bool = True) -> ReportSection:
    """The report section of a dispersion run.

    Parameters
    ----------
    results : DispersionResults
    worst : int
        Worst cases listed per loop margin.
    charts : bool
        Draw the Nichols clouds and histograms (False: tables only, no matplotlib).

    Returns
    -------
    ReportSection
    """
    spec = results.spec
    parts = [
        f'<p class="note">{_esc(results.vehicle)}: {results.n_cases} {_esc(spec.sampling)} cases '
        f"(seed {spec.seed}) per slice and axis, margins judged against the {_esc(spec.criteria)} "
        f"criteria; {len(spec.parameters)} dispersed parameters: "
        + ", ".join(f"<code>{_esc(p.name)}</code> ({_esc(p.target)})" for p in spec.parameters)
        + ". Margin statistics are over the stable cases; “meeting” is over all cases (an unstable"
        " or failed case meets no criterion).</p>"
    ]
    figures = []
    for sd in results.slices:
        unstable = sd.unstable_cases
        shown = ", ".join(f"#{c}" for c in unstable[:20]) + (" …" if unstable.size > 20 else "")
        banner = "pass" if sd.fraction_passed == 1.0 else "fail"
        between = ", interpolated between the delivered slices" if sd.interpolated else ""
        parts.append(f"<h3>{_esc(sd.slice_name)} (t = {sd.t:g} s{between}) · {_esc(sd.axis)}</h3>")
        for note in sd.notes:
            parts.append(f"<p>Flagged: {_esc(note)}</p>")
        parts.append(
            f'<div class="banner {banner}">{sd.n_cases} cases: {100 * sd.fraction_stable:.1f} % '
            f"stable, {100 * sd.fraction_passed:.1f} % meet every criterion, "
            f"{sd.failed_cases.size} failed</div>"
        )
        if unstable.size:
            parts.append(f'<p class="note">Unstable cases ({unstable.size}): {shown}</p>')
        parts.append(_stats_table(sd))
        parts.append("<h4>Worst cases</h4>" + _worst_table(sd, worst))
        parts.append(_box_table(sd, getattr(results, "worst_cases", ())))
        if charts:
            cloud = nichols_cloud_figure(sd)
            hist = histogram_figure(sd)
            parts.append(figure_img(cloud, alt=f"Nichols cloud {_title(sd)}"))
            parts.append(figure_img(hist, alt=f"Margin histograms {_title(sd)}"))
            figures.extend([cloud, hist])
    return ReportSection(title="Dispersions", html="\n".join(parts), figures=tuple(figures))
