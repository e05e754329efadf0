"""Margins over the whole flight: every loop on a time grid between the slices, plus events.

The delivered slices are a few flight times; the schedule, the plant and the margins change
continuously in between. :func:`flight_margins` analyses each loop (as
:func:`~rocketlin.analysis.vehicle.slice_margins` does at a slice) at

- the delivered slices,
- a grid t = k·``step`` (s) inside each interval of one configuration,
- flight events found from the slice data (:func:`~rocketlin.vehicle.interpolation.flight_events`:
  max q̄, max μ_α, Mach 1),
- every time the criteria's minimum rigid crossover steps from one flight phase's floor to the
  next (:meth:`~rocketlin.vehicle.model.Criteria.crossover_floor_steps`; the floor there is the
  larger of the two, so a loop between grid points cannot pass a step unchecked),

with the slices between deliveries given by the vehicle layer's one interpolation rule
(:mod:`rocketlin.vehicle.interpolation`). Every point says whether it is delivered or
interpolated, and an interpolated slice that kept an unmatched mode from the nearer delivery
carries that note. Intervals across a configuration change (staging: other engines, other
tanks) have no plant and come back as :class:`FlightGap`. The worst margin over the flight is
the criterion verdict with the least relative margin (value − required)/|required| over every
point and axis with a stable closed loop (:attr:`FlightMargins.worst`), reported with its time;
unstable points are listed on their own (:attr:`FlightMargins.unstable`).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .._frozen import value_object
from ..axes import PLANAR_AXES, Axis
from ..errors import AnalysisError, RocketlinError
from ..loops import LoopOptions
from ..vehicle.interpolation import (
    FlightEvent,
    UnmatchedPolicy,
    flight_events,
    slice_interpolator,
)
from ..vehicle.interpolation import _difference as configuration_difference
from ..vehicle.model import Vehicle
from ..vehicle.tracking import ModeTrackingWarning
from ._results import ToDict
from .vehicle import SliceMargins, slice_margins

__all__ = ["FlightPoint", "FlightGap", "WorstMargin", "FlightMargins", "flight_margins"]

_TIME_ATOL = 1e-9


@value_object
@dataclass(frozen=True)
class FlightPoint(ToDict):
    """One (time, axis) analysis of the flight.

    Attributes
    ----------
    t : float
        Flight time, s.
    axis : str
    kind : {'slice', 'grid', 'event'}
        A delivered slice, a grid time or a flight event.
    label : str
        Slice name, ``'t=<t>s'`` or the event name.
    interpolated : bool
        The plant was interpolated between deliveries (False at a delivered slice).
    margins : SliceMargins
    notes : tuple of str
        Flags of the interpolated slice (unmatched modes kept from the nearer delivery).
    """

    t: float
    axis: str
    kind: str
    label: str
    interpolated: bool
    margins: SliceMargins
    notes: tuple[str, ...] = ()


@value_object
@dataclass(frozen=True)
class FlightGap(ToDict):
    """A flight interval with no plant: the slices on either side differ in configuration.

    Attributes
    ----------
    t_start, t_end : float
        Times of the slices before and after the gap, s.
    before, after : str
        Names of those slices.
    reason : str
        The configuration difference (engines, tanks, mode set)."""

    t_start: float
    t_end: float
    before: str
    after: str
    reason: str


@value_object
@dataclass(frozen=True)
class WorstMargin(ToDict):
    """The least relative margin of one criterion over the flight.

    Attributes
    ----------
    name : str
        Verdict name, e.g. ``'rigid_phase_margin'``.
    axis : str
    t : float
        Flight time of the worst point, s.
    label : str
        Name of that point (slice, grid point or event).
    interpolated : bool
        Whether that point lies between delivered slices.
    value, required : float
        The margin and its requirement, in ``unit`` (dB, deg, s).
    unit : str
    relative : float
        (value − required)/|required| (value − required where required is 0), dimensionless.
    passed : bool
    """

    name: str
    axis: str
    t: float
    label: str
    interpolated: bool
    value: float
    required: float
    unit: str
    relative: float
    passed: bool


@value_object
@dataclass(frozen=True)
class FlightMargins(ToDict):
    """Margins of a vehicle's loops over the whole flight (module docstring).

    Attributes
    ----------
    vehicle : str
    step : float
        Grid step, s.
    axes : tuple of str
    points : tuple of FlightPoint
        In time order, axis by axis at each time.
    gaps : tuple of FlightGap
    events : tuple of FlightEvent
        The events found (analysed where they lie inside an interval with a plant).
    unmatched : {'keep', 'raise'}
        The interpolation's policy for unmatched modes.
    """

    vehicle: str
    step: float
    axes: tuple[str, ...]
    points: tuple[FlightPoint, ...]
    gaps: tuple[FlightGap, ...]
    events: tuple[FlightEvent, ...]
    unmatched: str = "keep"

    @property
    def times(self) -> np.ndarray:
        """Distinct analysed times, s."""
        return np.unique([p.t for p in self.points])

    def results(self, axis: str | None = None) -> tuple[SliceMargins, ...]:
        """The SliceMargins of every point (of ``axis`` only when given), in time order."""
        return tuple(p.margins for p in self.points if axis is None or p.axis == axis)

    @property
    def flagged(self) -> tuple[FlightPoint, ...]:
        """Points whose interpolated slice carries a note."""
        return tuple(p for p in self.points if p.notes)

    @property
    def errors(self) -> tuple[FlightPoint, ...]:
        """Points whose analysis failed."""
        return tuple(p for p in self.points if p.margins.report is None)

    @property
    def unstable(self) -> tuple[FlightPoint, ...]:
        """Points whose closed loop is unstable."""
        return tuple(
            p for p in self.points if p.margins.report is not None and not p.margins.report.stable
        )

    @property
    def passed(self) -> bool:
        """Every point analysed, stable and meeting every criterion: the whole-flight verdict.

        Interpolated points count as much as delivered slices: a margin that fails between
        slices fails the flight."""
        return bool(self.points) and all(p.margins.passed for p in self.points)

    @property
    def failures(self) -> tuple[FlightPoint, ...]:
        """Points that fail the whole-flight verdict (analysis failed, unstable, or a criterion
        violated), in time order."""
        return tuple(p for p in self.points if not p.margins.passed)

    def failure_lines(self, n: int = 6) -> tuple[str, ...]:
        """One line per failing (time, axis), at most ``n`` (then a count of the rest): the time,
        whether interpolated, and the criteria it violates with value and requirement."""
        out = []
        for p in self.failures[:n]:
            where = f"t = {p.t:g} s ({p.axis}, {'interpolated' if p.interpolated else 'slice'} {p.label})"
            rep = p.margins.report
            if rep is None:
                why = f"analysis failed: {p.margins.error}"
            elif not rep.stable:
                why = "closed loop unstable"
            else:
                bad = [v for v in rep.verdicts if v.status == "fail"]
                why = (
                    "; ".join(
                        f"{v.name} {v.value:.4g} {v.unit} < {v.required:.4g}" for v in bad[:3]
                    )
                    or "criteria violated"
                )
                if len(bad) > 3:
                    why += f"; and {len(bad) - 3} more criteria"
            out.append(f"{where}: {why}")
        if len(self.failures) > n:
            out.append(f"… and {len(self.failures) - n} more failing points")
        return tuple(out)

    def worst_by_criterion(self) -> tuple[WorstMargin, ...]:
        """Per criterion name (over all axes and times): the worst point, least relative
        margin first. Mode criteria are pooled by kind (``bending.gain_stabilised`` …).

        Only points with a stable closed loop are ranked (the margins of an unstable loop are
        descriptive; :attr:`unstable` lists those points), unless no point is stable."""
        best: dict[str, WorstMargin] = {}
        stable = [
            p for p in self.points if p.margins.report is not None and p.margins.report.stable
        ]
        for p in stable or self.points:
            rep = p.margins.report
            if rep is None:
                continue
            for v in rep.verdicts:
                if not math.isfinite(v.value) or v.name == "closed_loop_stable":
                    continue
                key = _criterion_key(v.name)
                rel = (v.value - v.required) / (abs(v.required) or 1.0)
                w = WorstMargin(key, p.axis, p.t, p.label, p.interpolated, float(v.value),
                                float(v.required), v.unit, float(rel), bool(v.passed))  # fmt: skip
                if key not in best or rel < best[key].relative:
                    best[key] = w
        return tuple(sorted(best.values(), key=lambda w: w.relative))

    @property
    def worst(self) -> WorstMargin | None:
        """The least relative margin of any criterion over the flight (None: nothing judged)."""
        ranked = self.worst_by_criterion()
        return ranked[0] if ranked else None

    def summary(self) -> str:
        """A few lines: grid, points, gaps, flags, the worst margin with its time."""
        n_t = self.times.size
        n_i = len({p.t for p in self.points if p.interpolated})
        lines = [
            f"{self.vehicle}: flight-wide margins at {n_t} times ({n_t - n_i} delivered slices,"
            f" {n_i} interpolated; grid {self.step:g} s plus events), axes {', '.join(self.axes)}"
        ]
        for g in self.gaps:
            lines.append(
                f"  no plant {g.t_start:g} … {g.t_end:g} s ({g.before} → {g.after}: {g.reason})"
            )
        if self.unstable:
            ts = sorted({p.t for p in self.unstable})
            lines.append(f"  UNSTABLE closed loop at {len(ts)} times: {_times(ts)} s")
        if self.errors:
            lines.append(f"  analysis failed at {len(self.errors)} points")
        if self.flagged:
            ts = sorted({p.t for p in self.flagged})
            lines.append(
                f"  {len(ts)} interpolated times flagged (unmatched modes kept): {_times(ts)} s"
            )
        w = self.worst
        if w is not None:
            lines.append(
                f"  worst margin: {w.name} {w.value:.4g} {w.unit} (required {w.required:.4g}) "
                f"at t = {w.t:g} s ({w.axis}, {'interpolated' if w.interpolated else 'slice'} "
                f"{w.label})"
            )
        fails = self.failures
        if not fails:
            lines.append(
                f"  whole flight: every one of {len(self.points)} points meets every criterion"
            )
        else:
            between = sorted({p.t for p in fails if p.interpolated})
            lines.append(
                f"  whole flight: FAILS at {len(fails)} of {len(self.points)} points"
                + (
                    f", {len(between)} of them between slices ({_times(between)} s)"
                    if between
                    else ""
                )
            )
            lines += [f"    {x}" for x in self.failure_lines()]
        return "\n".join(lines)

    def to_dict(self) -> dict:
        """Plain data: points with their verdicts, gaps, events, the worst margins."""
        return {
            "vehicle": self.vehicle,
            "step": self.step,
            "axes": list(self.axes),
            "unmatched": self.unmatched,
            "passed": self.passed,
            "failures": list(self.failure_lines(n=len(self.points))),
            "points": [
                {
                    "t": p.t,
                    "axis": p.axis,
                    "kind": p.kind,
                    "label": p.label,
                    "interpolated": p.interpolated,
                    "notes": list(p.notes),
                    "passed": p.margins.passed,
                    "error": p.margins.error,
                    "stable": None if p.margins.report is None else bool(p.margins.report.stable),
                    "verdicts": []
                    if p.margins.report is None
                    else [v.to_dict() for v in p.margins.report.verdicts],
                }
                for p in self.points
            ],
            "gaps": [g.to_dict() for g in self.gaps],
            "events": [e.to_dict() for e in self.events],
            "worst": [w.to_dict() for w in self.worst_by_criterion()],
        }


def flight_margins(
    vehicle: Vehicle,
    *,
    step: float = 5.0,
    axes: Sequence[Axis] = PLANAR_AXES,
    events: bool = True,
    options: LoopOptions | None = None,
    unmatched: UnmatchedPolicy = "keep",
    progress: Callable[[], None] | None = None,
    results: Sequence[SliceMargins] = (),
) -> FlightMargins:
    """Analyse every loop over the whole flight (module docstring).

    Parameters
    ----------
    vehicle : Vehicle
    step : float
        Grid step, s (grid times are multiples of it).
    axes : sequence of {'pitch', 'yaw', 'roll'}
    events : bool
        Add the flight events (max q̄, max μ_α, Mach 1) found from the slice data. The times
        at which the criteria's crossover floor steps are points in any case.
    options : LoopOptions, optional
    unmatched : {'keep', 'raise'}
        Interpolation policy for modes without a match (keep the nearer delivery's, flagged;
        or raise — then that point is recorded with the error, the others still computed).
    progress : callable, optional
        Called once per analysed (time, axis).
    results : sequence of SliceMargins, optional
        Margins already computed at the delivered slices with the same ``options`` (as
        :func:`rocketlin.vehicle_margins` returns them): reused there instead of rebuilding the
        loops, so a report assembles each delivered loop once.

    Raises
    ------
    AnalysisError
        ``step`` not a positive time.
    """
    if not (isinstance(step, int | float) and math.isfinite(step) and step > 0):
        raise AnalysisError(f"flight_margins: step must be a positive time in s, got {step!r}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModeTrackingWarning)  # recorded in the tracks
        interp = slice_interpolator(vehicle, unmatched=unmatched)
    slices = vehicle.slices
    times = vehicle.times
    plan: dict[float, tuple[str, str]] = {}  # t → (kind, label)
    gaps = []
    for k in range(len(slices) - 1):
        a, b = slices[k], slices[k + 1]
        if not interp.can_interpolate(0.5 * (a.t + b.t)):
            gaps.append(FlightGap(a.t, b.t, a.name, b.name, configuration_difference(a, b)))
            continue
        first = math.floor(a.t / step) + 1
        for j in range(first, math.ceil(b.t / step) + 1):
            t = round(j * step, 9)
            if a.t + _TIME_ATOL < t < b.t - _TIME_ATOL:
                plan[t] = ("grid", f"t={t:g}s")
    found = flight_events(vehicle) if events else ()
    if events:
        for e in found:
            if interp.can_interpolate(e.t):
                plan[_snap(e.t, times)] = ("event", e.name.replace("_", "-"))
    for t in vehicle.criteria.crossover_floor_steps():
        # the crossover floor changes value here: the loop must meet the larger one (the
        # criteria's own reading at the step), so the step is a point of the flight
        if times[0] < t < times[-1] and interp.can_interpolate(t):
            plan.setdefault(_snap(t, times), ("event", "crossover-floor-step"))
    for s in slices:
        plan[float(s.t)] = ("slice", s.name)
    known = {(r.slice_name, r.axis): r for r in results}
    points = []
    for t in sorted(plan):
        kind, label = plan[t]
        k = interp.slice_index(t)
        delivered = k >= 0
        notes: tuple[str, ...] = ()
        error = None
        if delivered:
            ts, label = slices[k], slices[k].name
        else:
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", ModeTrackingWarning)
                    ts = interp.at(t, label=label)
                notes = interp.notes(t)
            except RocketlinError as exc:
                ts, error = None, str(exc)
        for axis in axes:
            if ts is None:
                sm = SliceMargins(vehicle.name, label, t, axis, None, error)
            elif delivered and (ts.name, axis) in known:
                sm = known[(ts.name, axis)]
            else:
                sm = slice_margins(vehicle, ts, axis=axis, options=options)
            points.append(FlightPoint(t, axis, "slice" if delivered else kind, label,
                                      not delivered, sm, notes))  # fmt: skip
            if progress is not None:
                progress()
    return FlightMargins(vehicle.name, float(step), tuple(axes), tuple(points), tuple(gaps),
                         tuple(found), unmatched)  # fmt: skip


def _snap(t: float, times: np.ndarray) -> float:
    """An event time equal to a slice time (to rounding) is that slice."""
    hit = np.flatnonzero(np.abs(times - t) <= 1e-6)
    return float(times[hit[0]]) if hit.size else float(t)


def _criterion_key(name: str) -> str:
    """``bend3.pitch.gain_stabilised`` → ``bending.gain_stabilised``; slosh alike."""
    for suffix in (".gain_stabilised", ".phase_stabilised"):
        if name.endswith(suffix):
            return ("slosh" if name.startswith("slosh") else "bending") + suffix
    return name


def _times(ts: Sequence[float], n: int = 8) -> str:
    shown = ", ".join(f"{t:g}" for t in ts[:n])
    return shown + (", …" if len(ts) > n else "")
