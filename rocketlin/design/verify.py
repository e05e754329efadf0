"""Verification of a designed vehicle by the margins engine, at slices and between them.

Every design returned by :mod:`rocketlin.design` is checked here, never trusted from an
optimiser or a solver: each (slice, axis) and each mid-interval point (:mod:`rocketlin.design.
midpoints`, the schedule interpolated at that time by :func:`rocketlin.blocks.gains_at`) goes
through :func:`rocketlin.analysis.vehicle.slice_margins`, the certified Nyquist/eigenvalue
stability test and the criteria of the vehicle, including the minimum rigid crossover of the
flight phase (``Criteria.min_crossover``: a point whose rigid crossover lies below it fails,
with the binding criterion ``rigid_crossover``). The binding criterion of a point is the verdict
with the smallest normalised slack (value − required)/scale (6 dB, 30°, as in
:mod:`rocketlin.design.surrogate`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from .._frozen import value_object
from ..analysis.vehicle import SliceMargins, slice_margins
from ..axes import PLANAR_AXES, PlanarAxis
from ..loops import LoopOptions
from ..vehicle.model import AxisGains, TimeSlice, Vehicle
from ._results import ToDict
from .midpoints import midpoints as _midpoints
from .surrogate import slack_scale

__all__ = ["PointCheck", "check_point", "check_design"]


@value_object
@dataclass(frozen=True)
class PointCheck(ToDict):
    """Engine verdict at one point of the flight.

    Attributes
    ----------
    label : str
    t : float
        Flight time, s.
    axis : str
    kind : {"slice", "midpoint"}
    passed : bool
        Stable and every criterion met (False when skipped or failed to build).
    stable : bool
    binding : str
        Name of the criterion with the least normalised slack ('' if none).
    binding_value, binding_required : float
        Value and requirement of the binding criterion, in the unit ``binding_unit``.
    binding_unit : str
    slack : float
        Its normalised slack, dimensionless (≥ 0 when met).
    rigid_crossover : float
        rad/s (nan if none).
    rigid_phase_margin_deg, aero_gain_margin_db, rigid_gain_margin_db : float
        Rigid phase margin (deg), aero and rigid gain margins (dB); nan / inf where absent.
    gains : AxisGains or None
    error : str or None
        The loop could not be built or analysed.
    skipped : str or None
        No plant exists at this point (configuration change).
    margins : SliceMargins or None
        The engine's full result.
    """

    label: str
    t: float
    axis: str
    kind: Literal["slice", "midpoint"]
    passed: bool
    stable: bool
    binding: str = ""
    binding_value: float = float("nan")
    binding_required: float = float("nan")
    binding_unit: str = ""
    slack: float = float("nan")
    rigid_crossover: float = float("nan")
    rigid_phase_margin_deg: float = float("nan")
    aero_gain_margin_db: float = float("inf")
    rigid_gain_margin_db: float = float("inf")
    gains: AxisGains | None = None
    error: str | None = None
    skipped: str | None = None
    margins: SliceMargins | None = field(default=None, repr=False)

    def to_dict(self) -> dict:
        """Plain data (the engine result is summarised, not embedded)."""
        d = super().to_dict()
        d.pop("margins", None)
        return d


def _slack(v) -> float:
    if np.isnan(v.value):
        return -1.0
    if np.isinf(v.value):
        return 2.0 if v.value > 0 else -2.0
    return float((v.value - v.required) / slack_scale(v.unit, v.required))


def check_point(
    vehicle: Vehicle,
    time_slice: TimeSlice,
    *,
    axis: str = "pitch",
    kind: Literal["slice", "midpoint"] = "slice",
    drift_frequency: float = 0.0,
    options: LoopOptions | None = None,
) -> PointCheck:
    """Engine verdict of ``vehicle``'s own law (its schedule at ``time_slice.t``) at one point.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle with its designed controller.
    time_slice : TimeSlice
        The point (a slice or an interpolated midpoint).
    axis : {'pitch', 'yaw'}
        The axis.
    kind : {'slice', 'midpoint'}
        What the point is.
    drift_frequency : float
        Crossings below it belong to the drift loop, rad/s.
    options : LoopOptions or None
        Plant and loop options.

    Returns
    -------
    PointCheck
        The engine's verdict.
    """
    sm = slice_margins(
        vehicle, time_slice, axis=axis, options=options, drift_frequency=drift_frequency
    )
    base = {"label": time_slice.name, "t": float(time_slice.t), "axis": axis, "kind": kind}
    if sm.report is None:
        return PointCheck(**base, passed=False, stable=False, error=sm.error, margins=sm)
    r = sm.report
    verdicts = [v for v in r.verdicts if v.name != "closed_loop_stable" and v.status != "n/a"]
    worst = min(verdicts, key=_slack, default=None)
    c = r.classified
    w_c = float(c.rigid_crossover.frequency) if c and c.rigid_crossover else float("nan")
    floor = vehicle.criteria.min_crossover_at(float(time_slice.t))
    bind = (
        (worst.name, float(worst.value), float(worst.required), worst.unit, _slack(worst))
        if worst is not None
        else ("", float("nan"), float("nan"), "", float("nan"))
    )
    passed = bool(sm.passed)
    if floor > 0:  # the minimum rigid crossover of the flight phase (Criteria.min_crossover)
        s_x = (w_c - floor) / slack_scale("rad/s", floor) if np.isfinite(w_c) else -1.0
        passed = passed and bool(w_c >= floor)
        if worst is None or s_x < bind[4]:
            bind = ("rigid_crossover", w_c, floor, "rad/s", float(s_x))
    return PointCheck(
        **base,
        passed=passed,
        stable=bool(r.stable),
        binding=bind[0],
        binding_value=bind[1],
        binding_required=bind[2],
        binding_unit=bind[3],
        slack=bind[4] if r.stable and bind[0] else -1.0,
        rigid_crossover=w_c,
        rigid_phase_margin_deg=_num(c.rigid_phase_margin_deg if c else None, np.nan),
        aero_gain_margin_db=_num(c.aero_gain_margin_db if c else None, np.inf),
        rigid_gain_margin_db=_num(c.rigid_gain_margin_db if c else None, np.inf),
        gains=sm.gains,
        margins=sm,
    )


def _num(x, default):
    return float(default) if x is None else float(x)


def check_design(
    vehicle: Vehicle,
    *,
    axes: Sequence[PlanarAxis] = PLANAR_AXES,
    per_interval: int = 1,
    drift_frequency: float = 0.0,
    options: LoopOptions | None = None,
) -> tuple[PointCheck, ...]:
    """Engine verdicts at every slice and ``per_interval`` points inside every interval
    (0: slices only), for each axis, in flight order.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle with its designed controller.
    axes : sequence of {'pitch', 'yaw'}
        Axes checked.
    per_interval : int
        Points inside each interval (0: slices only).
    drift_frequency : float
        Crossings below it belong to the drift loop, rad/s.
    options : LoopOptions or None
        Plant and loop options.

    Returns
    -------
    tuple of PointCheck
        One per point and axis, in flight order.
    """
    out = []
    mids = _midpoints(vehicle, per_interval=per_interval) if per_interval else ()
    for k, s in enumerate(vehicle.slices):
        for axis in axes:
            out.append(check_point(vehicle, s, axis=axis, drift_frequency=drift_frequency,
                                   options=options))  # fmt: skip
        for m in mids:
            if m.left != k:
                continue
            for axis in axes:
                if m.time_slice is None:
                    out.append(
                        PointCheck(
                            label=f"{vehicle.slices[m.left].name}|{vehicle.slices[m.right].name}"
                            f"@{m.t:g}s",
                            t=m.t,
                            axis=axis,
                            kind="midpoint",
                            passed=False,
                            stable=False,
                            skipped=m.skipped,
                        )
                    )
                else:
                    out.append(check_point(vehicle, m.time_slice, axis=axis, kind="midpoint",
                                           drift_frequency=drift_frequency, options=options))  # fmt: skip
    return tuple(out)
