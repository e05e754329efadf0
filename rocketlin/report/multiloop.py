"""The three-axis section of a margin report: coupled loops, multi-loop disk margins, σ plots.

:func:`multiloop_section` turns the results of
:func:`rocketlin.analysis.vehicle_three_axis_margins` into a
:class:`~rocketlin.report.ReportSection`:

* per slice, the loop-at-a-time margins of the coupled pitch, yaw and roll loops (each broken
  with the other two closed) beside the planar ones when given, with their verdicts;
* the simultaneous disk margins at the actuator inputs and at the sensor outputs (α, disk gain
  and phase margins, worst frequency, μ-bound gap) beside each channel's loop-at-a-time disk
  margin;
* charts: disk gain margins against flight time, and σ(I + L), σ(I + L⁻¹) at the actuator
  inputs of every slice (the same figures go to the PDF).
"""

from __future__ import annotations

from collections.abc import Sequence

from ..plot._mpl import new_figure
from .html import esc, figure_img
from .section import ReportSection
from .tables import special_value_text

__all__ = ["multiloop_section", "multiloop_figures", "three_axis_text"]


def _fmt(x, digits: int = 3) -> str:
    special = special_value_text(x)
    return special if special is not None else f"{float(x):.{digits}g}"


def _loop_row(r, planar) -> str:
    if r.report is None:
        return f"<tr><td>{esc(r.axis)}</td><td colspan='7'>error: {esc(r.error)}</td></tr>"
    c = r.report.classified
    d = r.report.disk
    cells = [
        r.axis,
        _fmt(c.rigid_phase_margin_deg if c else None),
        _fmt(c.rigid_gain_margin_db if c else None),
        _fmt(c.aero_gain_margin_db if c else None),
        _fmt(d.gain_margin_db if d else None),
        _fmt(d.phase_margin_deg if d else None),
    ]
    p = planar.get(r.axis)
    if p is not None and p.report is not None and p.report.classified is not None:
        pc = p.report.classified
        cells.append(f"{_fmt(pc.rigid_phase_margin_deg)} / {_fmt(pc.rigid_gain_margin_db)}")
    else:
        cells.append("—")
    status = "pass" if r.passed else ("unstable" if not r.report.stable else "fail")
    cells.append(status)
    return "<tr>" + "".join(f"<td>{esc(x)}</td>" for x in cells) + "</tr>"


def _disk_rows(d, name: str) -> str:
    if d is None:
        return ""
    worst = (
        f"<tr><td>{esc(name)}: all {len(d.at)} channels at once</td>"
        + "".join(
            f"<td>{esc(x)}</td>"
            for x in (
                _fmt(d.alpha),
                _fmt(d.gain_margin_db),
                _fmt(d.phase_margin_deg),
                _fmt(d.frequency),
                _fmt(d.mu_gap, 2),
                "stable" if d.stable else "UNSTABLE",
            )
        )
        + "</tr>"
    )
    rows = [worst]
    for k, point in enumerate(d.at):
        rows.append(
            f"<tr><td>&nbsp;&nbsp;{esc(point)} alone</td>"
            + "".join(
                f"<td>{esc(x)}</td>"
                for x in (
                    _fmt(d.channel_alpha[k]),
                    _fmt(d.channel_gain_margin_db[k]),
                    _fmt(d.channel_phase_margin_deg[k]),
                    _fmt(d.channel_frequency[k]),
                    "",
                    "",
                )
            )
            + "</tr>"
        )
    return "\n".join(rows)


def multiloop_figures(results: Sequence) -> list:
    """The section's figures: the history chart, then σ charts per slice (inputs, outputs).

    Parameters
    ----------
    results : sequence of ThreeAxisMargins

    Returns
    -------
    list of matplotlib Figure
    """
    from ..plot.singular_values import multiloop_history_plot, singular_value_plot

    figs = []
    fig = new_figure(figsize=(8.0, 4.2))
    ax = fig.add_subplot()
    multiloop_history_plot(results, ax=ax)
    ax.set_title("Disk gain margins, coupled three-axis loop")
    figs.append(fig)
    for r in results:
        if r.input_sigma is None:
            continue
        fig = new_figure(figsize=(10.0, 6.4))
        for j, (sig, disk, where) in enumerate(
            ((r.input_sigma, r.input_disk, "actuator inputs"),
             (r.output_sigma, r.output_disk, "sensor outputs"))
        ):  # fmt: skip
            if sig is None:
                continue
            ax = fig.add_subplot(2, 2, j + 1)
            singular_value_plot(sig, which="i_plus_l", disk=disk, ax=ax)
            ax.set_title(f"{r.slice_name} (t = {r.t:g} s), {where}", fontsize=9)
            singular_value_plot(sig, which="i_plus_l_inv", ax=fig.add_subplot(2, 2, j + 3))
        figs.append(fig)
    return figs


def multiloop_section(
    results: Sequence, *, planar: Sequence = (), charts: bool = True
) -> ReportSection:
    """The three-axis section (module docstring).

    Parameters
    ----------
    results : sequence of ThreeAxisMargins
    planar : sequence of SliceMargins
        Planar results of the same slices, shown beside the coupled loops.
    charts : bool
        Include the figures.
    """
    by_slice = {}
    for p in planar:
        by_slice.setdefault(p.slice_name, {})[p.axis] = p
    parts = [
        "<p>Coupled three-axis plant: each loop broken with the other two closed (the broken "
        "channel's delay exact, the closed channels' as 6th-order Padé); simultaneous disk "
        "margins (Seiler, Packard &amp; Gahinet 2020) with independent perturbations in every "
        "channel at once, from the structured singular value (exact for the three actuator "
        "channels; the gap of its bounds is shown).</p>"
    ]
    head = ("<tr><th>loop</th><th>rigid PM (°)</th><th>rigid GM (dB)</th><th>aero GM (dB)</th>"
            "<th>disk GM (dB)</th><th>disk PM (°)</th><th>planar PM (°) / GM (dB)</th>"
            "<th>verdict</th></tr>")  # fmt: skip
    dhead = ("<tr><th>perturbation</th><th>α</th><th>disk GM (dB)</th><th>disk PM (°)</th>"
             "<th>ω (rad/s)</th><th>μ gap</th><th>closed loop</th></tr>")  # fmt: skip
    for r in results:
        parts.append(f"<h3>{esc(r.slice_name)} (t = {r.t:g} s)</h3>")
        parts.append("<table class='margins'>" + head + "".join(
            _loop_row(x, by_slice.get(r.slice_name, {})) for x in r.loops) + "</table>")  # fmt: skip
        if r.error is not None:
            parts.append(f"<p>multi-loop analysis failed: {esc(r.error)}</p>")
        else:
            parts.append("<table class='margins'>" + dhead
                         + _disk_rows(r.input_disk, "actuator inputs")
                         + _disk_rows(r.output_disk, "sensor outputs") + "</table>")  # fmt: skip
    figures = multiloop_figures(results) if charts and results else []
    for k, fig in enumerate(figures):
        parts.append(figure_img(fig, alt=f"three-axis chart {k + 1}"))
    return ReportSection(title="Three-axis coupled loops", html="\n".join(parts),
                         figures=tuple(figures))  # fmt: skip


def three_axis_text(result) -> str:
    """Plain-text table of one slice's three-axis margins (for the CLI).

    Parameters
    ----------
    result : ThreeAxisMargins

    Returns
    -------
    str
        Lines without a trailing newline.
    """
    lines = [f"{result.vehicle} · {result.slice_name} (t = {result.t:g} s) · coupled three-axis"]
    lines.append(f"  {'loop (others closed)':<22}{'rigid PM °':>11}{'rigid GM dB':>12}"
                 f"{'aero GM dB':>11}{'disk GM dB':>11}{'disk PM °':>10}  verdict")  # fmt: skip
    for r in result.loops:
        if r.report is None:
            lines.append(f"  {r.axis:<22}error: {r.error}")
            continue
        c, d = r.report.classified, r.report.disk
        status = "pass" if r.passed else ("UNSTABLE" if not r.report.stable else "fail")
        lines.append(
            f"  {r.axis:<22}{_fmt(c and c.rigid_phase_margin_deg):>11}"
            f"{_fmt(c and c.rigid_gain_margin_db):>12}{_fmt(c and c.aero_gain_margin_db):>11}"
            f"{_fmt(d and d.gain_margin_db):>11}{_fmt(d and d.phase_margin_deg):>10}  {status}"
        )
    if result.error is not None:
        lines.append(f"  multi-loop: error: {result.error}")
        return "\n".join(lines)
    for d, where in (
        (result.input_disk, "actuator inputs"),
        (result.output_disk, "sensor outputs"),
    ):
        if d is None:
            continue
        lines.append(
            f"  simultaneous disk margin at the {where} ({len(d.at)} channels, skew {d.skew:g}):"
            f" α = {_fmt(d.alpha)}, GM ±{_fmt(d.gain_margin_db)} dB, PM ±{_fmt(d.phase_margin_deg)}°"
            f" at {_fmt(d.frequency)} rad/s (μ gap {_fmt(d.mu_gap, 2)})"
            + ("" if d.stable else " — CLOSED LOOP UNSTABLE")
        )
        worst = min(range(len(d.at)), key=lambda k: d.channel_alpha[k])
        lines.append(
            f"    weakest single channel: {d.at[worst]} α = {_fmt(d.channel_alpha[worst])},"
            f" GM ±{_fmt(d.channel_gain_margin_db[worst])} dB"
        )
    return "\n".join(lines)
