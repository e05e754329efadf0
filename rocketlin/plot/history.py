"""Margins against flight time, and the gain schedule.

:func:`margin_history_plot` draws one margin quantity (:mod:`rocketlin.plot.quantities`) of
every (slice, axis) result against the slice time, one line per axis, with the requirement as a
horizontal line. Results of unstable closed loops are drawn hollow (their "margins" are
descriptive only), failed criteria get a red cross, and slices whose analysis failed are marked
on the time axis.

:func:`gain_schedule_plot` draws one gain of one axis against time, evaluated by
:func:`rocketlin.blocks.gains_at` (the law the loops use, held constant outside the schedule's
span), with the schedule's breakpoints and the slice times marked.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..vehicle.model import ControllerSpec, Criteria
from ..vehicle.schema import GAIN_UNITS
from ._mpl import AXIS_COLOURS, FAIL_COLOUR, axes_or_new, colour_cycle
from .quantities import MarginQuantity, quantity

__all__ = ["margin_history_plot", "gain_schedule_plot", "GAIN_UNITS"]

# (line style, marker, size, filled): later axes hollow and larger, so equal values of pitch and
# yaw (a symmetric vehicle) show both markers instead of one hiding the other
_STYLES = (("-", "o", 4, True), ("--", "s", 8, False), (":", "^", 10, False))


def margin_history_plot(
    results: Sequence,
    what: str | MarginQuantity,
    *,
    ax=None,
    criteria: Criteria | None = None,
    legend: bool = True,
) -> dict:
    """One margin of every (slice, axis) result against flight time.

    Parameters
    ----------
    results : sequence of SliceMargins
    what : str or MarginQuantity
        A :data:`~rocketlin.plot.quantities.MARGIN_QUANTITIES` name, e.g.
        ``"rigid_phase_margin"``.
    ax : Axes, optional
    criteria : Criteria, optional
        Requirement line when no result carries a verdict.
    legend : bool

    Returns
    -------
    dict
        ``lines`` (per axis), ``unstable`` (hollow markers), ``failed`` (red crosses),
        ``errors`` (markers of failed slices), ``requirement`` (Line2D or None).
    """
    q = quantity(what) if isinstance(what, str) else what
    ax = axes_or_new(ax, figsize=(6.0, 3.5))
    out: dict = {"lines": [], "unstable": [], "failed": [], "errors": [], "requirement": None}
    axes = list(dict.fromkeys(r.axis for r in results))
    scale = 1000.0 if q.unit == "s" else 1.0
    unit = "ms" if q.unit == "s" else q.unit
    for i, axis in enumerate(axes):
        rs = [r for r in results if r.axis == axis]
        colour = AXIS_COLOURS.get(axis, colour_cycle(i))
        t = np.array([r.t for r in rs], dtype=float)
        vals = np.array([np.nan if q.value(r) is None else float(q.value(r)) for r in rs]) * scale
        shown = np.where(np.isfinite(vals), vals, np.nan)
        ls, marker, ms, filled = _STYLES[i % len(_STYLES)]
        (line,) = ax.plot(t, shown, ls=ls, marker=marker, color=colour, ms=ms, lw=1.0, label=axis,
                          mfc=colour if filled else "none", mew=1.1, zorder=3 + (1 if filled else 0))  # fmt: skip
        out["lines"].append(line)
        unstable = np.array([r.report is not None and not r.report.stable for r in rs], dtype=bool)
        if unstable.any():
            (mk,) = ax.plot(t[unstable], shown[unstable], marker, ms=ms + 3, mfc="white", mec=colour,
                            ls="none", zorder=4)  # fmt: skip
            out["unstable"].append(mk)
        failed = np.array(
            [(q.verdict(r) is not None and not q.verdict(r).passed) for r in rs], dtype=bool
        )
        if failed.any():
            (mk,) = ax.plot(
                t[failed], shown[failed], "x", ms=6, mew=1.5, color=FAIL_COLOUR, zorder=5
            )
            out["failed"].append(mk)
        errs = np.array([r.report is None for r in rs], dtype=bool)
        if errs.any():
            (mk,) = ax.plot(t[errs], np.zeros(errs.sum()), "v", ms=7, color="0.3",
                            transform=ax.get_xaxis_transform(), clip_on=False)  # fmt: skip
            out["errors"].append(mk)
    req = next((q.requirement(r) for r in results if q.requirement(r) is not None), None)
    if req is None:
        req = q.requirement(None, criteria)
    count = q.unit == "-"
    if req is not None and np.isfinite(req):
        label = f"required {'≤' if count else '≥'} {req * scale:g}" + ("" if count else f" {unit}")
        out["requirement"] = ax.axhline(req * scale, color=FAIL_COLOUR, lw=1.0, ls="--",
                                        label=label)  # fmt: skip
    if count:  # a count of poles: integer ticks from 0
        from matplotlib.ticker import MaxNLocator

        top = max([1.0, *(float(np.nanmax(ln.get_ydata())) for ln in out["lines"]
                          if np.isfinite(ln.get_ydata()).any())])  # fmt: skip
        ax.set_ylim(-0.3, top + 0.7)
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    times = [r.t for r in results]
    if times:
        pad = 0.03 * (max(times) - min(times)) or 1.0
        ax.set_xlim(min(times) - pad, max(times) + pad)
    ax.set_title(q.label, fontsize=9, y=1.0)  # fixed: no tick-label extents to measure
    ax.set_xlabel("flight time [s]", fontsize=8)
    ax.set_ylabel("[count]" if count else f"[{unit}]", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(True, lw=0.3, alpha=0.6)
    if legend:
        ax.legend(fontsize=7, loc="best")
    return out


def gain_schedule_plot(
    controller: ControllerSpec,
    *,
    axis: str = "pitch",
    gain: str = "kp",
    ax=None,
    t_range: tuple[float, float] | None = None,
    slice_times: Sequence[float] = (),
    points: int = 400,
    colour: str | None = None,
) -> dict:
    """One gain of one axis against flight time.

    Parameters
    ----------
    controller : ControllerSpec
    axis : str
    gain : {'kp', 'kd', 'ki', 'ka', 'kv', 'kpos', 'kvel'}
    ax : Axes, optional
    t_range : (float, float), optional
        Time span, s (default: the slices' and breakpoints' span).
    slice_times : sequence of float
        Slice times to mark, s.
    points : int
    colour : str, optional

    Returns
    -------
    dict
        ``line``, ``breakpoints`` (Line2D or None), ``slices`` (Line2D or None).
    """
    from ..blocks import gains_at

    ax = axes_or_new(ax, figsize=(6.0, 3.0))
    colour = colour or AXIS_COLOURS.get(axis, colour_cycle(0))
    sched = controller.schedule
    knots = (
        np.asarray(sched.times, dtype=float)
        if sched is not None and axis in sched.gains
        else np.zeros(0)
    )
    span = np.concatenate([knots, np.asarray(slice_times, dtype=float)])
    if t_range is None:
        t_range = (float(span.min()), float(span.max())) if span.size else (0.0, 1.0)
        if t_range[1] <= t_range[0]:
            t_range = (t_range[0], t_range[0] + 1.0)
    t = np.linspace(t_range[0], t_range[1], points)
    vals = np.array(
        [getattr(gains_at(controller, axis, t=float(x), outside="hold"), gain) for x in t]
    )
    (line,) = ax.plot(t, vals, color=colour, lw=1.3, label=f"{axis} {gain}")
    out: dict = {"line": line, "breakpoints": None, "slices": None}
    if knots.size:
        kv = [getattr(gains_at(controller, axis, t=float(x), outside="hold"), gain) for x in knots]
        (out["breakpoints"],) = ax.plot(knots, kv, "o", ms=4, color=colour)
    st = np.asarray(slice_times, dtype=float)
    if st.size:
        sv = [getattr(gains_at(controller, axis, t=float(x), outside="hold"), gain) for x in st]
        (out["slices"],) = ax.plot(st, sv, "|", ms=12, mew=1.5, color="0.3")
    ax.set_xlabel("flight time [s]", fontsize=8)
    ax.set_ylabel(f"{gain} [{GAIN_UNITS.get(gain, '')}]", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(True, lw=0.3, alpha=0.6)
    return out
