"""The standard TVC loop of a vehicle at a time slice, assembled from its specs and broken open.

Blocks (all named, wired by signal name, see :mod:`rocketlin.loops.connect`)::

    cmd.{axis} ─▶ [delay + ZOH] ─▶ actuator ─▶ tvc.{axis}.delta… ─▶ plant ─▶ sensors
        ▲                                                                      │
        └──────────── control law (gains at t, filters, gyro blend) ◀──────────┘

- plant: :func:`rocketlin.plant.build_plant` for the axis plane (prescribed engine motion by
  default; a hydraulic actuator selects the torque-driven formulation, as domain.md §5 requires
  when TWD, load resonance and bending are close);
- actuator: :func:`rocketlin.blocks.actuator` from :attr:`Vehicle.actuator`;
- sensors: :func:`rocketlin.blocks.sensor_dynamics` for each sensor the law uses;
- control law: :func:`rocketlin.blocks.control_law` with gains scheduled at the slice time;
- transport delay ``controller.delay`` plus, for a sampled controller at rate f_s, the
  zero-order hold's average delay T/2 (T = 1/f_s). The hold's sinc magnitude droop is neglected:
  |sinc(ωT/2)| ≥ 0.99 (−0.09 dB) for ωT ≤ 0.49, i.e. below 3.9 Hz at 50 Hz sampling —
  documented in the loop's ``delay_model``.

The loop is broken at ``cmd.{axis}`` with the 1 + L = 0 convention; the wind input is held at
zero. States that no state derivative and no output reads (the lateral position ``{axis}.z``
of the rigid body: a cyclic coordinate, whose pole at s = 0 is unobservable from the loop) are
removed from L; this is exact (L(s) is unchanged) and keeps the closed-loop certificate about the
loop's own dynamics (:func:`drop_unread_states`).

References: domain.md §§5–7; Greensite (NASA CR-820 series) for the loop structure.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .._frozen import value_object
from ..blocks import ExactDelay, actuator, control_law, gains_at, sensor_dynamics, sensor_signal
from ..errors import ModelError
from ..linsys import LinearSystem
from ..plant import PlantModel, PlantOptions, build_plant, with_axis_inputs
from ..vehicle.model import AxisGains, TimeSlice, Vehicle
from .breaking import OpenLoop, break_loop

__all__ = ["LoopOptions", "TVCLoop", "tvc_loop", "drop_unread_states"]

_PLANAR_AXES = ("pitch", "yaw")
_AXES = ("pitch", "yaw", "roll")
_CLOSED_CHANNEL_PADE_ORDER = 6
"""Padé order of the delays of the pitch and yaw loops closed while the roll loop is broken."""


@dataclass(frozen=True, kw_only=True)
class LoopOptions:
    """Options of :func:`tvc_loop`.

    Parameters
    ----------
    plant : PlantOptions
        Plant formulation (its ``plane`` is set from the axis).
    sensor_dynamics : bool
        Include the sensors' second-order dynamics where the vehicle gives a bandwidth.
    sampling : bool
        Add the zero-order hold's T/2 to the delay for a sampled controller.
    gains : AxisGains or None
        Gains to use instead of the vehicle's (design iterations, dispersions).
    """

    plant: PlantOptions = field(default_factory=PlantOptions)
    sensor_dynamics: bool = True
    sampling: bool = True
    gains: AxisGains | None = None


@value_object
@dataclass(frozen=True)
class TVCLoop:
    """An assembled and broken TVC loop.

    Attributes
    ----------
    axis : str
    slice_name : str
    t : float
        Flight time, s.
    plant : PlantModel
    open_loop : OpenLoop
        L from ``cmd.{axis}`` back to itself, delay excluded (see ``delay``).
    delay : float
        Total pure delay in series with L, s (transport + T/2 of the hold).
    gains : AxisGains
        The gains in the loop.
    delay_model : str
        How the delay was built (for reports).
    """

    axis: str
    slice_name: str
    t: float
    plant: PlantModel
    open_loop: OpenLoop
    delay: float
    gains: AxisGains
    delay_model: str

    @property
    def system(self):
        """The delay-free open loop L as a :class:`~rocketlin.linsys.LinearSystem`."""
        return self.open_loop.system


def tvc_loop(
    vehicle: Vehicle,
    time_slice: TimeSlice,
    *,
    axis: str = "pitch",
    options: LoopOptions | None = None,
) -> TVCLoop:
    """Assemble the TVC loop of ``axis`` at ``time_slice`` and break it at ``cmd.{axis}``.

    Parameters
    ----------
    vehicle : Vehicle
    time_slice : TimeSlice
    axis : {"pitch", "yaw", "roll"}
        Pitch and yaw use the planar plant. Roll uses the coupled three-axis plant with axis-level
        engine inputs (mixing matrix, :func:`rocketlin.plant.with_axis_inputs`), all three
        channels' actuators, laws and delays, and is broken at ``cmd.roll`` with the pitch and
        yaw loops closed (loop-at-a-time; their delays as 6th-order Padé, the roll delay exact).
    options : LoopOptions, optional

    Returns
    -------
    TVCLoop

    Raises
    ------
    ModelError
        Unknown axis or inconsistent data; AssemblyError for wiring problems.

    Examples
    --------
    The quick-start vehicle's liftoff pitch loop: its delay is the controller's 10 ms transport
    delay, and the loop is stable with the rigid crossover near 0.48 rad/s.

    >>> from rocketlin import load_vehicle, stability_margins, tvc_loop
    >>> vehicle = load_vehicle("vehicles/quickstart.toml")
    >>> loop = tvc_loop(vehicle, vehicle.slices[0], axis="pitch")
    >>> loop.axis, loop.slice_name, round(loop.delay, 6)
    ('pitch', 'liftoff', 0.01)
    >>> report = stability_margins(loop.system, delay=loop.delay)
    >>> report.stable, round(report.crossings.gain[-1].frequency, 2)
    (True, 0.48)
    """
    if axis not in _AXES:
        raise ModelError(f"tvc_loop: axis must be one of {_AXES}, got {axis!r}")
    options = options or LoopOptions()
    engine = "torque" if vehicle.actuator.model == "hydraulic" else options.plant.engine
    ctl = vehicle.controller
    gains = options.gains or gains_at(ctl, axis, t=time_slice.t, outside="hold")
    if axis == "roll":
        plant_options = replace(options.plant, plane="three_axis", engine=engine)
        plant = with_axis_inputs(build_plant(vehicle, time_slice, options=plant_options))
        if plant.mixing is None or not np.any(np.asarray(plant.mixing)[:, 2]):
            raise ModelError(
                f"tvc_loop: {vehicle.name} has no TVC roll authority at {time_slice.name} "
                "(the gimballed engines' thrust lines pass through the axis)"
            )
        channels = _AXES
    else:
        plant_options = replace(options.plant, plane=axis, engine=engine)
        plant = build_plant(vehicle, time_slice, options=plant_options)
        channels = (axis,)
    blocks = [plant.system]
    unread_law_inputs: list[str] = []
    used = set(ctl.rate_blend) | ({ctl.attitude_sensor} if ctl.attitude_sensor else set())
    hold = 0.5 / ctl.sample_rate if (options.sampling and ctl.sample_rate) else 0.0
    delay = float(ctl.delay + hold)
    for ch in channels:
        ch_gains = gains if ch == axis else gains_at(ctl, ch, t=time_slice.t, outside="hold")
        blocks.append(actuator(vehicle.actuator, channel=ch))
        law = control_law(ctl, ch, t=time_slice.t, gains=ch_gains)
        blocks.append(law)
        missing = [u for u in law.inputs if u not in plant.system.outputs]
        if missing and ch_gains.ka:
            raise ModelError(
                f"tvc_loop: the {ch} law reads {missing}, which the plant does not output"
            )
        unread_law_inputs.extend(missing)  # only unused channels (accelerometer in roll, gain 0)
        if ctl.accelerometer and ch_gains.ka:
            used.add(ctl.accelerometer)
        element = ExactDelay(tau=delay, input=f"cmd.{ch}", output=f"cmd.{ch}")
        # the delays of the channels closed around the broken one sit inside L: Padé there
        blocks.append(element if ch == axis else element.pade(_CLOSED_CHANNEL_PADE_ORDER))
    if options.sensor_dynamics:
        for sensor in vehicle.sensors:
            if sensor.name in used and sensor.bandwidth is not None:
                for ch in channels:
                    if sensor_signal(sensor, ch) in plant.system.outputs:
                        blocks.append(sensor_dynamics(sensor, axis=ch))
    model = f"transport {ctl.delay * 1e3:.1f} ms" + (
        f" + ZOH T/2 = {hold * 1e3:.1f} ms at {ctl.sample_rate:g} Hz" if hold else ""
    )
    command = f"cmd.{axis}"
    zero = [name for name in plant.system.inputs if name.startswith("wind.")]
    unused = [
        u
        for u in plant.system.inputs
        if u.startswith("tvc.") and not any(u.startswith(f"tvc.{ch}.") for ch in channels)
    ]
    zero += unused + unread_law_inputs
    ol = break_loop(blocks, at=command, zero_inputs=zero, name=f"L.{axis}")
    if ol.delay is None or abs(ol.delay - delay) > 1e-12:
        raise ModelError(
            f"tvc_loop: the delay did not factor out of L (got {ol.delay!r}, expected {delay})"
        )
    ol = replace(ol, system=drop_unread_states(ol.system))
    return TVCLoop(
        axis=axis,
        slice_name=time_slice.name,
        t=time_slice.t,
        plant=plant,
        open_loop=ol,
        delay=delay,
        gains=gains,
        delay_model=model,
    )


def drop_unread_states(sys: LinearSystem) -> LinearSystem:
    """Remove states that neither another state's derivative nor any output depends on.

    Such a state j has ``A[i, j] = 0`` for every i ≠ j and ``C[:, j] = 0``: it is unobservable,
    so removing it leaves the transfer matrix unchanged exactly. Repeated until none is left.
    """
    keep = np.ones(sys.nstates, dtype=bool)
    while True:
        idx = np.flatnonzero(keep)
        a = sys.A[np.ix_(idx, idx)]
        off = a - np.diag(np.diag(a))
        read = np.any(off != 0.0, axis=0) | np.any(sys.C[:, idx] != 0.0, axis=0)
        if read.all():
            break
        keep[idx[~read]] = False
    if keep.all():
        return sys
    idx = np.flatnonzero(keep)
    return LinearSystem(
        sys.A[np.ix_(idx, idx)],
        sys.B[idx],
        sys.C[:, idx],
        sys.D,
        tuple(sys.states[i] for i in idx),
        sys.inputs,
        sys.outputs,
        dt=sys.dt,
        name=sys.name,
    )
