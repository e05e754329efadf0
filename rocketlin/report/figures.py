"""The figures of a margin report, built from :mod:`rocketlin.plot` (matplotlib, Agg, no pyplot).

Each function returns a new :class:`matplotlib.figure.Figure`; the HTML writer embeds it as a
PNG and the PDF writer adds it as a page, so both carry the same charts.
"""

from __future__ import annotations

from collections.abc import Sequence

from ..errors import RocketlinError
from ..plot import (
    GAIN_UNITS,
    bode_plot,
    gain_schedule_plot,
    margin_history_plot,
    nichols_plot,
    nyquist_plot,
    pole_map_plot,
)
from ..plot._mpl import AXIS_COLOURS, FAIL_COLOUR, PASS_COLOUR, new_figure
from ..vehicle.model import Criteria, Vehicle
from .tables import SUMMARY_COLUMNS, status_of, summary_cells

__all__ = [
    "bode_figure",
    "nichols_figure",
    "nyquist_figure",
    "history_figure",
    "schedule_figure",
    "overlay_figure",
    "overlay_offset",
    "overlay_window",
    "summary_figure",
    "text_figure",
]

HISTORY_PANELS: tuple[str, ...] = (
    "aero_gain_margin",
    "rigid_gain_margin",
    "rigid_phase_margin",
    "delay_margin",
    "flex_gain_margin",
    "flex_phase_margin",
    "disk_gain_margin",
    "unstable_poles",
)


def _title(view) -> str:
    r = view.result
    return f"{r.vehicle} · {r.slice_name} (t = {r.t:g} s) · {r.axis}"


BODE_UNWRAPPED_MAX_DEG = 1440.0
"""deg: a slice's Bode phase spanning more than this (four turns) is drawn wrapped into its
Nichols chart's window (:func:`bode_figure`)."""


def bode_figure(view, offset: float | None = None, window: float | None = None):
    """Bode plot of one loop view, crossings and modes marked.

    The phase is the whole unwrapped phase, unless it spans more than
    :data:`BODE_UNWRAPPED_MAX_DEG` and the phase window (``offset``, ``window``, deg: the
    Nichols chart's, :func:`overlay_window`) is given: it is then wrapped into that window,
    which the panel states (:func:`rocketlin.plot.bode_plot`, ``wrap_beyond``).
    """
    fig = new_figure(figsize=(9.0, 6.5), layout=None)
    fig.subplots_adjust(left=0.09, right=0.98, top=0.86, bottom=0.09, hspace=0.08)
    ax_m, ax_p = fig.subplots(2, 1, sharex=True)
    wrap = {"offset": offset, "window": window, "wrap_beyond": BODE_UNWRAPPED_MAX_DEG}
    bode_plot(view.response, view.result.report, ax=(ax_m, ax_p),
              colour=AXIS_COLOURS.get(view.result.axis), **(wrap if offset is not None else {}))  # fmt: skip
    fig.suptitle(f"Bode — {_title(view)}", fontsize=10)
    return fig


def nichols_figure(view, criteria: Criteria, offset: float | None = None,
                   window: float | None = None):  # fmt: skip
    """Nichols chart of one loop view with the criteria's exclusion zones.

    ``offset`` and ``window`` (deg) are the phase window's start and width; the report passes
    those of its overlay of the axis (:func:`overlay_window`), so slice pages and overlay share
    the window.
    """
    fig = new_figure(figsize=(11.0, 6.8), layout=None)
    fig.subplots_adjust(left=0.07, right=0.76, top=0.93, bottom=0.09)
    ax = fig.add_subplot()
    nichols_plot([view.response], [view.result.report], ax=ax, criteria=criteria, offset=offset,
                 window=window, colours=[AXIS_COLOURS.get(view.result.axis, "C0")])  # fmt: skip
    fig.suptitle(f"Nichols — {_title(view)}", fontsize=10)
    return fig


def nyquist_figure(view):
    """Nyquist plot and closed-loop pole map of one loop view, side by side."""
    fig = new_figure(figsize=(11.0, 5.0), layout=None)
    fig.subplots_adjust(left=0.06, right=0.98, top=0.88, bottom=0.11, wspace=0.22)
    ax_n, ax_p = fig.subplots(1, 2, width_ratios=[1.0, 1.2])
    colour = AXIS_COLOURS.get(view.result.axis)
    nyquist_plot(view.response, view.result.report, ax=ax_n, colour=colour)
    ax_n.set_title("Nyquist", fontsize=9, y=1.0)
    rep = view.result.report
    loop = getattr(view.result, "loop", None)
    if rep is not None and loop is not None:
        from ..plot.nyquist import s_plane_plot, transmission_zeros

        system = loop.system
        s_plane_plot(system.poles(), transmission_zeros(system), rep.certificate.closed_loop_poles,
                     ax=ax_p)  # fmt: skip
        pade = rep.certificate.pade_order
        ax_p.set_title("s-plane" + (f" (closed loop incl. {pade} Padé states of the delay)" if pade else ""),
                       fontsize=9, y=1.0)  # fmt: skip
    elif rep is not None:
        pole_map_plot(rep, ax=ax_p)
        ax_p.set_title("closed-loop poles", fontsize=9, y=1.0)
    else:
        ax_p.set_axis_off()
    fig.suptitle(f"Nyquist and s-plane — {_title(view)}", fontsize=10)
    return fig


def history_figure(results: Sequence, criteria: Criteria):
    """Every margin against flight time, one panel per quantity, requirement lines dashed."""
    fig = new_figure(figsize=(16.0, 8.6), layout=None)
    fig.subplots_adjust(left=0.045, right=0.99, top=0.91, bottom=0.07, hspace=0.32, wspace=0.22)
    axs = fig.subplots(2, 4).ravel()
    for i, (ax, name) in enumerate(zip(axs, HISTORY_PANELS, strict=True)):
        margin_history_plot(
            results, name, ax=ax, criteria=criteria, legend=(i == 0 or name == "unstable_poles")
        )
    fig.suptitle("Margins against flight time (large hollow marker: closed loop unstable; red ×: criterion"
                 " violated; ▼: analysis failed; no marker: the loop has no such margin)", fontsize=10)  # fmt: skip
    return fig


def schedule_figure(vehicle: Vehicle, axes: Sequence[str]):
    """The controller gains of ``axes`` against flight time (only gains that are not all zero)."""
    from ..blocks import gains_at

    times = [float(t) for t in vehicle.times]
    shown = []
    for gain in GAIN_UNITS:
        vals = []
        for axis in axes:
            try:
                vals += [
                    getattr(gains_at(vehicle.controller, axis, t=t, outside="hold"), gain)
                    for t in times
                ]
            except RocketlinError:  # an axis without gains is simply not drawn
                continue
        if any(v != 0 for v in vals):
            shown.append(gain)
    shown = shown or ["kp"]
    height = 1.2 + 2.4 * len(shown)
    fig = new_figure(figsize=(10.0, height), layout=None)
    fig.subplots_adjust(
        left=0.08, right=0.98, top=1.0 - 0.6 / height, bottom=0.5 / height, hspace=0.12
    )
    axs = fig.subplots(len(shown), 1, sharex=True, squeeze=False)[:, 0]
    for ax, gain in zip(axs, shown, strict=True):
        for axis in axes:
            try:
                gain_schedule_plot(
                    vehicle.controller, axis=axis, gain=gain, ax=ax, slice_times=times
                )
            except RocketlinError:
                continue
        ax.legend(fontsize=7, loc="best")
    sched = vehicle.controller.schedule
    how = (
        f"schedule ({sched.interpolation}, {len(sched.times)} breakpoints)"
        if sched is not None
        else "fixed gains"
    )
    fig.suptitle(f"Gain schedule — {vehicle.name}: {how}; | marks the slices", fontsize=10)
    return fig


_OVERLAY_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b",
                    "#e377c2", "#7f7f7f", "#bcbd22")  # tab10, reordered: neighbours contrast  # fmt: skip


def overlay_window(views: Sequence, axis: str) -> tuple[float, float] | None:
    """The phase window (start, width), deg, shared by the overlay and slice charts of ``axis``.

    :func:`rocketlin.plot.nichols_window` of all the axis' slices: every lobe of every slice
    whole. None when no view of ``axis`` has a response.
    """
    from ..plot import nichols_window

    vs = [v for v in views if v.result.axis == axis and v.response is not None]
    if not vs:
        return None
    return nichols_window([v.response for v in vs], [v.result.report for v in vs])


def overlay_offset(views: Sequence, axis: str) -> float | None:
    """The start (deg) of :func:`overlay_window`."""
    w = overlay_window(views, axis)
    return None if w is None else w[0]


def overlay_figure(views: Sequence, criteria: Criteria, axis: str, offset: float | None = None,
                   window: float | None = None):  # fmt: skip
    """All slices of one axis on one Nichols chart: distinct colours, failing slices bold."""
    from dataclasses import replace

    vs = [v for v in views if v.result.axis == axis and v.response is not None]
    fig = new_figure(figsize=(11.0, 6.8), layout=None)
    fig.subplots_adjust(left=0.07, right=0.76, top=0.93, bottom=0.09)
    ax = fig.add_subplot()
    if vs:
        colours = [_OVERLAY_COLOURS[i % len(_OVERLAY_COLOURS)] for i in range(len(vs))]
        failing = [not v.result.passed for v in vs]
        responses = [
            replace(v.response, label=f"{v.result.slice_name} (t = {v.result.t:g} s)"
                    + (" — FAILS" if bad else ""))
            for v, bad in zip(vs, failing, strict=True)
        ]  # fmt: skip
        nichols_plot(responses, [v.result.report for v in vs], ax=ax, criteria=criteria,
                     colours=colours, mark_modes=False, mark_crossings=True, offset=offset,
                     window=window,
                     linewidths=[2.6 if bad else 1.1 for bad in failing])  # fmt: skip
    n_bad = sum(not v.result.passed for v in vs)
    fig.suptitle(f"Nichols overlay — all slices, {axis}"
                 + (f" ({n_bad} failing, drawn bold)" if n_bad else ""), fontsize=10)  # fmt: skip
    return fig


def summary_figure(vehicle: Vehicle, results: Sequence):
    """The summary table as a figure (the PDF's first page), cells coloured pass/fail."""
    rows = [
        (r.slice_name, f"{r.t:g}", r.axis, *(c.text for c in summary_cells(r))) for r in results
    ]
    colours = []
    for r in results:
        cs = ["white", "white", "white"]
        for c in summary_cells(r):
            cs.append("#c8e6c9" if c.passed else "#ffcdd2" if c.passed is False else "white")
        colours.append(cs)
    height = 2.0 + 0.28 * max(len(rows), 1)
    fig = new_figure(figsize=(11.7, max(height, 4.0)), layout=None)
    ax = fig.add_subplot()
    ax.set_axis_off()
    n_pass = sum(status_of(r) == "pass" for r in results)
    ax.set_title(f"{vehicle.name}: stability margins — {n_pass} of {len(results)} loops meet every criterion",
                 fontsize=11)  # fmt: skip
    if rows:
        table = ax.table(cellText=rows, cellColours=colours, colLabels=("slice", "t [s]", "axis", *SUMMARY_COLUMNS),
                         loc="upper center", cellLoc="center")  # fmt: skip
        table.auto_set_font_size(False)
        table.set_fontsize(7)
        table.auto_set_column_width(list(range(3 + len(SUMMARY_COLUMNS))))
        table.scale(1.0, 1.25)
    errors = [r for r in results if r.report is None]
    if errors:
        ax.text(0.0, 0.0, "\n".join(f"{r.slice_name} {r.axis}: {r.error}" for r in errors),
                transform=ax.transAxes, fontsize=7, color=FAIL_COLOUR, va="top", wrap=True)  # fmt: skip
    ax.text(1.0, -0.02, "green: criterion met; red: violated", transform=ax.transAxes, ha="right",
            fontsize=7, color=PASS_COLOUR)  # fmt: skip
    return fig


def text_figure(title: str, text: str, *, fontsize: float = 6.5):
    """A page of monospaced text (A4 landscape), for the PDF."""
    lines = text.splitlines() or [""]
    fig = new_figure(figsize=(11.7, max(8.3, 0.13 * len(lines) + 1.0)), layout=None)
    fig.text(0.02, 0.98, title, fontsize=10, va="top", weight="bold")
    fig.text(0.02, 0.95, "\n".join(lines), family="monospace", fontsize=fontsize, va="top")
    return fig
