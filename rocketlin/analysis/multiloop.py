"""Coupled three-axis margins of a vehicle at every slice: loop-at-a-time and simultaneous.

Per slice, on the coupled three-axis plant (:func:`rocketlin.plant.build_plant` with
``plane="three_axis"``, axis commands through the engine mixing):

- **loop-at-a-time**: pitch, yaw and roll each broken at ``cmd.{axis}`` with the other two loops
  closed (:func:`rocketlin.loops.tvc_loop` with ``LoopOptions(coupled=True)``), classified and
  judged against the vehicle's criteria exactly as the planar loops
  (:func:`rocketlin.analysis.slice_margins`). The broken channel's delay stays exact; the
  delays of the two closed channels sit inside L and are 6th-order Padé models (phase error
  below 10⁻⁶ rad for ωτ ≤ 2.7, i.e. up to 90 rad/s at 30 ms). An axisymmetric vehicle gives the
  planar pitch and yaw loops (the coupling terms vanish; a test checks it);
- **simultaneous multi-loop disk margins** (:func:`rocketlin.analysis.multiloop_disk_margin`) at
  the actuator inputs (broken at ``cmd.pitch``, ``cmd.yaw``, ``cmd.roll`` at once: every delay
  exact) and at the sensor outputs (broken at every sensor signal the three control laws read:
  the delays inside L, still exact in the frequency response), with σ(I + L) and σ(I + L⁻¹).

A slice whose loop cannot be built or analysed is recorded with its error; the others go on.
References: Seiler, Packard & Gahinet (IEEE CSM 2020) for multi-loop disk margins; docs/theory/plant.md
(three-axis coupling) and Barrows & Orr (2021) on what planar models hide.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, replace

import numpy as np

from .._frozen import value_object
from ..axes import AXES
from ..blocks import control_law, gains_at
from ..errors import RocketlinError
from ..loops import LoopOptions, tvc_loop
from ..vehicle.model import TimeSlice, Vehicle
from ._results import ToDict
from .mimo import MultiloopDiskMargin, SingularValueData, multiloop_disk_margin, singular_value_data
from .vehicle import DRIFT_FREQUENCY, SliceMargins, slice_margins

__all__ = ["ThreeAxisMargins", "three_axis_margins", "vehicle_three_axis_margins", "sensor_points"]

THREE_AXES = AXES


@value_object
@dataclass(frozen=True)
class ThreeAxisMargins(ToDict):
    """Coupled three-axis margins of one slice.

    Attributes
    ----------
    vehicle, slice_name : str
    t : float
        Flight time, s.
    loops : tuple of SliceMargins
        Loop-at-a-time on the coupled plant, in the order pitch, yaw, roll (each with its own
        error when it failed).
    input_disk, output_disk : MultiloopDiskMargin or None
        Simultaneous disk margins at the actuator inputs and at the sensor outputs (None when
        not computed or failed, see ``error``).
    input_sigma, output_sigma : SingularValueData or None
        σ(I + L) and σ(I + L⁻¹) at the two break sets.
    error : str or None
        The rocketlin error of the multi-loop part.
    """

    vehicle: str
    slice_name: str
    t: float
    loops: tuple[SliceMargins, ...]
    input_disk: MultiloopDiskMargin | None
    output_disk: MultiloopDiskMargin | None
    input_sigma: SingularValueData | None
    output_sigma: SingularValueData | None
    error: str | None

    @property
    def passed(self) -> bool:
        """Every coupled loop passes, and the multi-loop analysis found a stable closed loop."""
        ok = all(r.passed for r in self.loops) and self.error is None
        return ok and all(d is None or d.stable for d in (self.input_disk, self.output_disk))


def sensor_points(vehicle: Vehicle, time_slice: TimeSlice) -> tuple[str, ...]:
    """The sensor signals the three control laws read (with a non-zero gain) at the slice.

    These are the break points of the sensor-output loop, in axis order.
    """
    ctl = vehicle.controller
    out: list[str] = []
    for ch in THREE_AXES:
        g = gains_at(ctl, ch, t=time_slice.t, outside="hold")
        law = control_law(ctl, ch, t=time_slice.t, gains=g)
        for k, name in enumerate(law.inputs):
            used = np.any(law.B[:, k] != 0.0) or np.any(law.D[:, k] != 0.0)
            if used and name not in out:
                out.append(name)
    return tuple(out)


def three_axis_margins(
    vehicle: Vehicle,
    time_slice: TimeSlice,
    *,
    options: LoopOptions | None = None,
    skew: float = 0.0,
    outputs: bool = True,
    dispersed: bool = False,
    drift_frequency: float = DRIFT_FREQUENCY,
) -> ThreeAxisMargins:
    """Coupled three-axis margins of ``time_slice`` (module docstring); errors are recorded.

    Parameters
    ----------
    vehicle : Vehicle
    time_slice : TimeSlice
    options : LoopOptions, optional
        Loop options (``coupled`` is set).
    skew : float
        σ of the multi-loop disks (0: balanced); dimensionless.
    outputs : bool
        Also break at the sensor outputs.
    dispersed : bool
        Judge the loop-at-a-time loops against the dispersed criteria.
    drift_frequency : float
        rad/s, as in :func:`rocketlin.analysis.slice_margins`.
    """
    options = replace(options or LoopOptions(), coupled=True)
    loops = tuple(
        slice_margins(
            vehicle,
            time_slice,
            axis=ax,
            options=options,
            dispersed=dispersed,
            drift_frequency=drift_frequency,
        )
        for ax in THREE_AXES
    )
    base = dict(vehicle=vehicle.name, slice_name=time_slice.name, t=time_slice.t, loops=loops)
    try:
        loop_in = tvc_loop(vehicle, time_slice, axis="all", options=options)
        d_in = multiloop_disk_margin(loop_in.open_loop, skew=skew, side="input")
        s_in = singular_value_data(loop_in.open_loop)
        d_out = s_out = None
        if outputs:
            points = sensor_points(vehicle, time_slice)
            loop_out = tvc_loop(vehicle, time_slice, axis="all", options=options, at=points)
            d_out = multiloop_disk_margin(loop_out.open_loop, skew=skew, side="output")
            s_out = singular_value_data(loop_out.open_loop)
    except RocketlinError as exc:
        return ThreeAxisMargins(**base, input_disk=None, output_disk=None, input_sigma=None,
                                output_sigma=None, error=str(exc))  # fmt: skip
    return ThreeAxisMargins(
        **base, input_disk=d_in, output_disk=d_out, input_sigma=s_in, output_sigma=s_out,
        error=None,
    )  # fmt: skip


def vehicle_three_axis_margins(
    vehicle: Vehicle,
    *,
    slices: Iterable[TimeSlice] | None = None,
    options: LoopOptions | None = None,
    skew: float = 0.0,
    outputs: bool = True,
    dispersed: bool = False,
    drift_frequency: float = DRIFT_FREQUENCY,
    progress: Callable[[ThreeAxisMargins], None] | None = None,
) -> tuple[ThreeAxisMargins, ...]:
    """:func:`three_axis_margins` at every slice (flight order).

    Parameters
    ----------
    vehicle : Vehicle
    slices : iterable of TimeSlice, optional
        The slices to analyse (default: all of the vehicle's).
    options : LoopOptions, optional
    skew : float
        Skew σ of the disk margins (0: balanced), dimensionless.
    outputs : bool
        Also the simultaneous margins at the sensor outputs.
    dispersed : bool
        Judge against the dispersed requirements.
    drift_frequency : float
        rad/s; crossings below it belong to the drift loop.
    progress : callable, optional
        Called with each slice's result.

    Returns
    -------
    tuple of ThreeAxisMargins"""
    out = []
    for s in vehicle.slices if slices is None else slices:
        r = three_axis_margins(
            vehicle,
            s,
            options=options,
            skew=skew,
            outputs=outputs,
            dispersed=dispersed,
            drift_frequency=drift_frequency,
        )
        out.append(r)
        if progress is not None:
            progress(r)
    return tuple(out)
