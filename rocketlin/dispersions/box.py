"""Deterministic worst cases over a dispersion specification's box, beside its Monte Carlo run.

The box of a :class:`~rocketlin.dispersions.spec.DispersionSpec` at a slice has one dimension
per column of the spec (:func:`~rocketlin.dispersions.case_columns`): the support of a uniform
or truncated-normal parameter, ``mean ± sigma·std`` for a normal one (``sigma`` defaults to the
spec's ``corner_sigma``, as its corner cases), the values of a discrete one (a sign choice, say)
as a discrete dimension. The same drawn values build the dispersed vehicle as in a Monte Carlo
case (:class:`~rocketlin.dispersions.CaseBuilder`), so a worst case and the Monte Carlo
statistics are about one model. :func:`slice_worst_case` searches the box with
:func:`rocketlin.analysis.worst_case` for the smallest value of one loop margin.

Metrics (larger is better): the dispersion engine's loop metrics (``rigid_phase_margin_deg``,
``disk_gain_margin_db``, …, :data:`rocketlin.report.dispersions.LOOP_METRICS`), ``disk_alpha``,
and per mode ``{mode}.gain_margin_db`` (gain-stabilised: −peak) or ``{mode}.phase_margin_deg``.
An unstable, failed or unbuildable case has the value −inf (the worst).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._frozen import value_object
from ..analysis._results import ToDict
from ..analysis.vehicle import slice_margins
from ..analysis.worst_case import BoxWorstCase, ParameterBox, worst_case
from ..errors import RocketlinError
from ..loops import LoopOptions
from ..vehicle.model import TimeSlice, Vehicle
from ._errors import DispersionSpecError
from .apply import CaseBuilder, case_columns
from .distributions import Discrete, Normal

__all__ = [
    "dispersion_box",
    "margin_metric",
    "slice_worst_case",
    "SliceWorstCase",
    "check_metric_name",
]

_LOOP_METRIC_NAMES = (
    "disk_alpha",
    "disk_gain_margin_db",
    "disk_phase_margin_deg",
    "delay_margin_s",
    "aero_gain_margin_db",
    "rigid_gain_margin_db",
    "rigid_phase_margin_deg",
)


@value_object
@dataclass(frozen=True)
class SliceWorstCase(ToDict):
    """The worst value of one margin of one loop over a dispersion box.

    Attributes
    ----------
    vehicle, slice_name, axis, metric : str
    t : float
        Flight time, s.
    nominal : float
        The metric of the nominal loop; in the units of the metric (dB, deg or s).
    result : BoxWorstCase
        Worst value, where, the corner-case value and how it was searched.
    """

    vehicle: str
    slice_name: str
    t: float
    axis: str
    metric: str
    nominal: float
    result: BoxWorstCase

    @classmethod
    def from_dict(cls, data: dict) -> SliceWorstCase:
        """The inverse of :meth:`to_dict` (a ``worst_cases.json`` entry)."""
        try:
            r = data["result"]
            result = BoxWorstCase(
                value=float(r["value"]),
                point={str(k): float(v) for k, v in r["point"].items()},
                vertex_value=float(r["vertex_value"]),
                vertex_point=None
                if r.get("vertex_point") is None
                else {str(k): float(v) for k, v in r["vertex_point"].items()},
                evaluations=int(r["evaluations"]),
                method=str(r["method"]),
            )
            return cls(
                vehicle=str(data["vehicle"]),
                slice_name=str(data["slice_name"]),
                t=float(data["t"]),
                axis=str(data["axis"]),
                metric=str(data["metric"]),
                nominal=float(data["nominal"]),
                result=result,
            )
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise DispersionSpecError(f"worst case entry unreadable ({exc!r})") from None


def dispersion_box(
    spec, vehicle: Vehicle, time_slice: TimeSlice, *, sigma: float | None = None
) -> ParameterBox:
    """The box of ``spec``'s columns at ``time_slice`` (module docstring).

    Parameters
    ----------
    spec : DispersionSpec
    vehicle : Vehicle
    time_slice : TimeSlice
    sigma : float, optional
        Half-width of normal distributions' intervals in standard deviations (a count; default:
        the module's rule)."""
    sigma = spec.corner_sigma if sigma is None else float(sigma)
    if not np.isfinite(sigma) or sigma <= 0:
        raise DispersionSpecError(f"dispersion_box: sigma must be > 0; got {sigma}")
    intervals, choices = {}, {}
    for col in case_columns(spec, vehicle, time_slice):
        dist = spec.parameters[col.parameter].distribution
        if isinstance(dist, Discrete):
            choices[col.name] = tuple(float(v) for v in dist.values)
        elif isinstance(dist, Normal):
            intervals[col.name] = (dist.mean - sigma * dist.std, dist.mean + sigma * dist.std)
        else:
            intervals[col.name] = tuple(float(x) for x in dist.extremes(sigma=sigma))
    return ParameterBox(intervals, choices)


def check_metric_name(metric: str) -> str:
    """``metric`` if it names a loop metric or a mode margin (module docstring).

    Parameters
    ----------
    metric : str
        A loop metric (``rigid_phase_margin_deg`` …) or ``{mode}.gain_margin_db`` /
        ``{mode}.phase_margin_deg``.

    Returns
    -------
    str

    Raises
    ------
    DispersionSpecError
        Any other name; the message lists the accepted ones.
    """
    if metric in _LOOP_METRIC_NAMES or (
        metric.rsplit(".", 1)[-1] in ("gain_margin_db", "phase_margin_deg") and "." in metric
    ):
        return metric
    raise DispersionSpecError(
        f"unknown worst-case metric {metric!r}; expected one of {', '.join(_LOOP_METRIC_NAMES)}"
        " or {mode}.gain_margin_db / {mode}.phase_margin_deg (e.g. bend1.pitch.gain_margin_db)"
    )


def margin_metric(report, metric: str) -> float:
    """The value of ``metric`` in a :class:`~rocketlin.analysis.MarginReport` (−inf if unstable).

    Parameters
    ----------
    report : MarginReport
    metric : str
        A verdict name (e.g. ``'rigid_gain_margin'``) or a classified margin."""
    if report is None or not report.stable:
        return -np.inf
    c = report.classified
    if metric == "disk_alpha":
        return float(report.disk.alpha)
    if metric == "disk_gain_margin_db":
        return float(report.disk.gain_margin_db)
    if metric == "disk_phase_margin_deg":
        return float(report.disk.phase_margin_deg)
    if metric == "delay_margin_s":
        return float(report.delay_margin)
    if c is None:
        raise DispersionSpecError(f"margin_metric: {metric!r} needs classified margins")
    if metric in ("aero_gain_margin_db", "rigid_gain_margin_db", "rigid_phase_margin_deg"):
        v = getattr(c, metric)
        return np.inf if v is None else float(v)
    for m in c.modes:
        if metric in (f"{m.name}.gain_margin_db", f"{m.name}.phase_margin_deg"):
            kind = "gain" if metric.endswith("gain_margin_db") else "phase"
            # a mode stabilised the other way has no such margin: it does not set the worst case
            return float(m.margin) if m.stabilisation == kind else np.inf
    raise DispersionSpecError(
        f"margin_metric: unknown metric {metric!r}; expected disk_alpha, disk_gain_margin_db, "
        "disk_phase_margin_deg, delay_margin_s, aero_gain_margin_db, rigid_gain_margin_db, "
        "rigid_phase_margin_deg or {mode}.gain_margin_db / {mode}.phase_margin_deg"
    )


def slice_worst_case(
    vehicle: Vehicle,
    time_slice: TimeSlice,
    spec,
    *,
    axis: str = "pitch",
    metric: str = "disk_phase_margin_deg",
    options: LoopOptions | None = None,
    sigma: float | None = None,
    **search,
) -> SliceWorstCase:
    """Worst ``metric`` of the ``axis`` loop at ``time_slice`` over ``spec``'s box.

    Parameters
    ----------
    vehicle : Vehicle
    time_slice : TimeSlice
    spec : DispersionSpec
    axis : {"pitch", "yaw", "roll"}
    metric : str
        Module docstring.
    options : LoopOptions, optional
    sigma : float, optional
        Half-width of a normal parameter's interval in standard deviations.
    **search
        Keyword options of :func:`rocketlin.analysis.worst_case` (``grid_points``, ``starts``,
        ``local_searches``, ``seed``, ``xatol``).
    """
    box = dispersion_box(spec, vehicle, time_slice, sigma=sigma)
    builder = CaseBuilder(spec, vehicle, time_slice)
    names = [c.name for c in builder.columns]
    dispersed = spec.criteria == "dispersed"

    def value(point) -> float:
        try:
            v_c, ts_c = builder.build({n: point[n] for n in names})
        except RocketlinError:
            return -np.inf
        r = slice_margins(v_c, ts_c, axis=axis, options=options, dispersed=dispersed)
        return margin_metric(r.report, metric)

    nominal_r = slice_margins(vehicle, time_slice, axis=axis, options=options, dispersed=dispersed)
    nominal = margin_metric(nominal_r.report, metric)
    result = worst_case(value, box, **search)
    return SliceWorstCase(
        vehicle=vehicle.name,
        slice_name=time_slice.name,
        t=time_slice.t,
        axis=axis,
        metric=metric,
        nominal=float(nominal),
        result=result,
    )
