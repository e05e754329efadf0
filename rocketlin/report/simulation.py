"""Figures and the report section of a time-domain simulation (matplotlib, Agg, no pyplot).

:func:`simulation_figure` draws the histories an engineer reads after a wind run — attitude
error, gimbal angle and rate against their limits, the q̄·α load indicator, the wind, bending
deflections — from a :class:`~rocketlin.simulation.SimulationResult`;
:func:`injection_figure` compares time-domain (injection) and frequency-domain margins
(:class:`~rocketlin.simulation.InjectionMargins`). :func:`simulation_section` packs them into a
:class:`~rocketlin.report.ReportSection` for :func:`rocketlin.report.write_report`
(``extra_sections=``); :func:`write_simulation` writes a standalone folder (used by
``rocketlin simulate``). Angles are shown in degrees, loads in kPa·deg, deflections in mm.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..plot._mpl import AXIS_COLOURS, FAIL_COLOUR, PASS_COLOUR, new_figure
from .html import esc, facts_table, figure_img, page
from .section import ReportSection

__all__ = ["simulation_figure", "injection_figure", "simulation_section", "write_simulation"]

_DEG = 180.0 / math.pi


def simulation_figure(result):
    """Time histories of one run, six panels (module docstring); returns the Figure."""
    axis = result.axis
    colour = AXIS_COLOURS.get(axis, "C0")
    fig = new_figure(figsize=(9.0, 9.5), layout=None)
    fig.subplots_adjust(left=0.1, right=0.97, top=0.93, bottom=0.06, hspace=0.35, wspace=0.28)
    axes = fig.subplots(3, 2, sharex=True)
    t = result.t
    rate_limit, pos_limit = result.limits

    def panel(ax, name, scale, label, limit=None):
        ax.plot(t, scale * result.signal(name), color=colour, lw=1.0)
        if limit is not None:
            for sgn in (1, -1):
                ax.axhline(sgn * scale * limit, color=FAIL_COLOUR, lw=0.8, ls="--")
        ax.set_ylabel(label, fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, lw=0.3)

    panel(axes[0, 0], f"{axis}.attitude_error", _DEG, "attitude error [deg]")
    panel(axes[0, 1], f"tvc.{axis}.delta", _DEG, "gimbal angle [deg]", pos_limit)
    panel(axes[1, 0], f"tvc.{axis}.delta_dot", _DEG, "gimbal rate [deg/s]", rate_limit)
    panel(axes[1, 1], f"{axis}.qbar_alpha", _DEG / 1000.0, "q̄·α [kPa·deg]")
    panel(axes[2, 0], f"wind.{axis}.speed", 1.0, "wind [m/s]")
    ax = axes[2, 1]
    for k, name in enumerate(result.deflection_signals):
        ax.plot(t, 1000.0 * result.signal(name), lw=0.9, color=f"C{k}", label=name.split(".")[0])
    if result.deflection_signals:
        ax.legend(fontsize=6, loc="upper right")
    ax.set_ylabel("bending deflection [mm]", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(True, lw=0.3)
    for ax in axes[2]:
        ax.set_xlabel("flight time [s]", fontsize=8)
    status = f"DIVERGED at t = {result.diverged_at:g} s" if result.diverged else "bounded"
    fig.suptitle(
        f"{result.vehicle} · {axis} · t = {result.window[0]:g} … {result.window[1]:g} s · {status}",
        fontsize=10,
        color=FAIL_COLOUR if result.diverged else "black",
    )
    return fig


def injection_figure(margins: Sequence):
    """Time-domain brackets against frequency-domain margins at frozen slices; the Figure."""
    fig = new_figure(figsize=(9.0, 3.6), layout=None)
    fig.subplots_adjust(left=0.08, right=0.98, top=0.82, bottom=0.2, wspace=0.35)
    axes = fig.subplots(1, 3)
    kinds = (
        ("gain_increase", 1.0, "gain increase [dB]"),
        ("gain_reduction", -1.0, "gain reduction [dB]"),
        ("delay", 1000.0, "delay margin [ms]"),
    )
    for ax, (kind, scale, label) in zip(axes, kinds, strict=True):
        for i, m in enumerate(margins):
            b = next(x for x in m.brackets if x.kind == kind)
            lo, hi = scale * b.stable, scale * b.diverged
            if np.isfinite(lo) and np.isfinite(hi):
                ax.plot(
                    [i, i],
                    [lo, hi],
                    color=PASS_COLOUR if b.agrees else FAIL_COLOUR,
                    lw=6,
                    solid_capstyle="butt",
                )
            if np.isfinite(b.frequency_domain):
                ax.plot(i, scale * b.frequency_domain, "k_", ms=14, mew=1.5)
        ax.set_xticks(range(len(margins)))
        ax.set_xticklabels([m.slice_name for m in margins], fontsize=7, rotation=20)
        ax.set_title(label, fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, axis="y", lw=0.3)
    fig.suptitle("time-domain injection bracket (bar) vs frequency-domain margin (—)", fontsize=9)
    return fig


def _facts(result) -> list[tuple[str, str]]:
    axis = result.axis
    rate_limit, pos_limit = result.limits
    facts = [
        ("window", f"{result.window[0]:g} … {result.window[1]:g} s ({axis})"),
        ("status", f"diverged at t = {result.diverged_at:g} s" if result.diverged else "bounded"),
        ("loop delay / step", f"{result.delay * 1e3:.1f} ms / {result.dt * 1e3:.2f} ms"),
        ("model knots", f"{len(result.knots)} ({result.knots[0]:g} … {result.knots[-1]:g} s)"),
        (
            "actuator limits",
            f"rate {_fmt(rate_limit, _DEG, 'deg/s')}, position {_fmt(pos_limit, _DEG, 'deg')}",
        ),
        (
            "time on limits",
            f"rate {100 * result.rate_limited:.1f} %, "
            f"position {100 * result.position_limited:.1f} %",
        ),
        ("peak attitude error", f"{_DEG * result.peak(f'{axis}.attitude_error'):.3f} deg"),
        (
            "peak gimbal angle / rate",
            f"{_DEG * result.peak(f'tvc.{axis}.delta'):.3f} deg / "
            f"{_DEG * result.peak(f'tvc.{axis}.delta_dot'):.3f} deg/s",
        ),
        ("peak q̄·α", f"{_DEG / 1000 * result.peak(f'{axis}.qbar_alpha'):.2f} kPa·deg"),
    ]
    for name in result.deflection_signals:
        facts.append(
            (f"peak deflection {name.split('.')[0]}", f"{1000 * result.peak(name):.2f} mm")
        )
    facts += [("note", n) for n in result.notes]
    return facts


def _fmt(value, scale, unit) -> str:
    return "none" if value is None else f"{scale * value:.3g} {unit}"


def _injection_table(margins: Sequence) -> str:
    rows = []
    for m in margins:
        run = f"{m.duration:.4g} s"
        short = getattr(m, "duration_sufficient", True) is False
        cells = [esc(m.slice_name), f"{m.t:g}",
                 f'<td class="{"fail" if short else "pass"}">{run}'
                 + (f" (too short: the loop needs {m.required_duration:.4g} s)" if short else "")
                 + "</td>"]  # fmt: skip
        for b in m.brackets:
            scale, unit = (1000.0, "ms") if b.kind == "delay" else (1.0, "dB")
            rng = f"[{scale * b.stable:.3g}, {scale * b.diverged:.3g}] {unit}"
            cls = "pass" if b.agrees else "fail"
            cells.append(f'<td class="{cls}">{esc(rng)} · fd {scale * b.frequency_domain:.4g}</td>')
        rows.append(
            "<tr>" + "".join(c if c.startswith("<td") else f"<td>{c}</td>" for c in cells) + "</tr>"
        )
    head = (
        "<tr><th>slice</th><th>t [s]</th><th>run</th><th>gain increase</th><th>gain reduction</th>"
        "<th>delay</th></tr>"
    )
    return f"<table>{head}{''.join(rows)}</table>"


def simulation_section(result, *, injection: Sequence = ()) -> ReportSection:
    """A :class:`ReportSection` with the run's facts, its histories and the injection checks.

    Parameters
    ----------
    result : SimulationResult
    injection : sequence of InjectionMargins
        Frozen-time margin checks to tabulate and plot (optional).
    """
    fig = simulation_figure(result)
    figures = [fig]
    body = [
        "<p>Linear time-varying simulation of the scheduled loop (plant and gains interpolated "
        "in time, actuator rate and position limits as nonlinearities).</p>",
        facts_table(_facts(result)),
        figure_img(fig, alt="simulation time histories"),
    ]
    if injection:
        inj = injection_figure(injection)
        figures.append(inj)
        body += [
            "<h3>Frozen-time margins by injection</h3>",
            "<p>Loop gain or delay raised step by step until the response diverges; the "
            "frequency-domain margin of the same loop must lie in the bracket.</p>",
            _injection_table(injection),
            figure_img(inj, alt="injection margins"),
        ]
    title = f"Time-domain simulation — {result.vehicle} {result.axis}"
    return ReportSection(title=title, html="\n".join(body), figures=tuple(figures))


def write_simulation(result, folder: str | Path, *, injection: Sequence = ()) -> list[Path]:
    """Write ``simulation.png``, ``simulation.json`` and ``index.html`` into ``folder``."""
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    section = simulation_section(result, injection=injection)
    files = []
    png = out / "simulation.png"
    section.figures[0].savefig(png, dpi=110)
    files.append(png)
    if injection:
        inj = out / "injection.png"
        section.figures[1].savefig(inj, dpi=110)
        files.append(inj)
    doc = result.to_dict(histories=True)
    doc["injection"] = [m.to_dict() for m in injection]
    js = out / "simulation.json"
    js.write_text(json.dumps(_plain(doc), indent=1), encoding="utf-8")
    files.append(js)
    html_file = out / "index.html"
    html_file.write_text(
        page(section.title, f"<h1>{esc(section.title)}</h1>\n{section.html}"), encoding="utf-8"
    )
    files.append(html_file)
    return files


def _plain(value):
    """JSON-safe copy: NaN/inf become None."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, float | np.floating):
        v = float(value)
        return v if math.isfinite(v) else None
    if isinstance(value, np.integer | np.bool_):
        return value.item()
    return value
