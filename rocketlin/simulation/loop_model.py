"""The TVC loop of one axis at one time, cut open at the actuator command, for time simulation.

The blocks are those of :func:`rocketlin.loops.tvc_loop` — plant (:func:`rocketlin.plant.
build_plant`, prescribed engine motion), sensor dynamics, control law with the gains at the
slice time — wired by signal name with :func:`rocketlin.loops.connect`. Two cuts are offered:

- ``actuator=False`` (the time-varying simulation): inputs are the engine motion
  ``tvc.{axis}.delta``, ``…delta_dot``, ``…delta_ddot`` and the wind ``wind.{axis}.alpha``; the
  actuator, with its limits, and the delay are simulated outside (:mod:`.simulate`);
- ``actuator=True`` (frozen-time margins): the linear actuator is included and the input is the
  actuator command ``cmd.{axis}``.

The control law's output is renamed ``law.{axis}`` so that the loop stays open; it already
carries the law's minus sign (negative feedback), so closing the loop is
``cmd(t) = k·law(t − τ)`` with k = 1 nominally and τ the loop delay (transport delay plus the
zero-order hold's T/2, as in :func:`rocketlin.loops.tvc_loop`). The frequency-domain open loop
broken at ``cmd.{axis}`` is then L(s) = −G(s)·e^(−sτ) with G the ``actuator=True`` model from
``cmd`` to ``law`` — the identity the tests check against ``tvc_loop``.

Monitored outputs: rigid attitude ``{axis}.theta`` (the attitude error of a perturbation run,
whose command is zero), angle of attack ``{axis}.alpha``, the attitude sensor's reading, and
bending deflections ``{station}.{axis}.deflection`` at the stations asked for.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

from .._frozen import value_object
from ..axes import PLANAR_AXES, PlanarAxis
from ..blocks import actuator as actuator_block
from ..blocks import control_law, gains_at, sensor_dynamics
from ..errors import AssemblyError, ModelError
from ..linsys import LinearSystem
from ..loops import LoopOptions, connect
from ..loops.tvc import _fold_for_actuators, drop_unread_states
from ..plant import build_plant
from ..vehicle.model import AxisGains, TimeSlice, Vehicle

__all__ = ["LoopModel", "loop_model"]

_AXES = PLANAR_AXES


@value_object
@dataclass(frozen=True)
class LoopModel:
    """The open TVC loop of one axis at one time (module docstring).

    Attributes
    ----------
    system : LinearSystem
        Inputs: ``tvc.{axis}.delta…`` and ``wind.{axis}.alpha`` (``actuator=False``) or
        ``cmd.{axis}`` and ``wind.{axis}.alpha`` (``actuator=True``). Outputs: ``law.{axis}``
        (rad) first, then the monitored signals.
    axis : str
    t : float
        Flight time, s.
    delay : float
        Loop delay τ, s (transport + ZOH T/2).
    gains : AxisGains
    qbar : float
        Dynamic pressure of the slice, Pa.
    velocity : float
        Airspeed of the slice, m/s.
    """

    system: LinearSystem
    axis: PlanarAxis
    t: float
    delay: float
    gains: AxisGains
    qbar: float
    velocity: float

    @property
    def law_output(self) -> str:
        """Name of the control law's output."""
        return f"law.{self.axis}"


def loop_model(
    vehicle: Vehicle,
    time_slice: TimeSlice,
    *,
    axis: PlanarAxis = "pitch",
    options: LoopOptions | None = None,
    actuator: bool = False,
    deflection_stations: Sequence[str] = (),
) -> LoopModel:
    """Build the open loop of ``axis`` at ``time_slice`` (module docstring).

    Parameters
    ----------
    vehicle : Vehicle
    time_slice : TimeSlice
    axis : {"pitch", "yaw"}
    options : LoopOptions, optional
        Plant options (its plane and engine formulation are set here), sensor dynamics, sampling
        (ZOH delay) and gains override, as for :func:`rocketlin.loops.tvc_loop`.
    actuator : bool
        Include the linear actuator (input ``cmd.{axis}``).
    deflection_stations : sequence of str
        Stations whose bending deflection is output.

    Raises
    ------
    ModelError
        Unknown axis, a hydraulic (torque-driven) actuator, or blocks that do not connect.
    """
    if axis not in _AXES:
        raise ModelError(f"loop_model: axis must be one of {_AXES}, got {axis!r}")
    if vehicle.actuator.model == "hydraulic":
        raise ModelError(
            "time simulation supports prescribed-motion actuators (first, second, third order);"
            " the hydraulic actuator drives the torque formulation, not simulated yet"
        )
    options = options or LoopOptions()
    stations = tuple(dict.fromkeys((*options.plant.deflection_stations, *deflection_stations)))
    plant_options = replace(
        options.plant, plane=axis, engine="prescribed", deflection_stations=stations
    )
    plant = build_plant(vehicle, time_slice, options=plant_options)
    ctl = vehicle.controller
    gains = options.gains or gains_at(ctl, axis, t=time_slice.t, outside="hold")
    law_name = f"law.{axis}"
    law = control_law(ctl, axis, t=time_slice.t, gains=gains, command=law_name)
    act = actuator_block(vehicle.actuator, channel=axis) if actuator else None
    # ideal / first-order actuators: fold the plant's δ̇ / δ̈ inputs (exact; see tvc_loop)
    plant_system = _fold_for_actuators(plant.system, {axis: act})[0] if act else plant.system
    blocks = [plant_system, law]
    used = set(ctl.rate_blend) | ({ctl.attitude_sensor} if ctl.attitude_sensor else set())
    if ctl.accelerometer and (gains.ka or gains.kv):
        used.add(ctl.accelerometer)
    if options.sensor_dynamics:
        for sensor in vehicle.sensors:
            if sensor.name in used and sensor.bandwidth is not None:
                blocks.append(sensor_dynamics(sensor, axis=axis))
    wind = f"wind.{axis}.alpha"
    outputs = [law_name, f"{axis}.theta", f"{axis}.alpha"]
    if f"{axis}.drift_rate" in plant.system.outputs:
        outputs.append(f"{axis}.drift_rate")
    if ctl.attitude_sensor:
        outputs.append(f"{ctl.attitude_sensor}.{axis}.attitude")
    outputs += [f"{s}.{axis}.deflection" for s in stations]
    if act is not None:
        blocks.append(act)
        inputs = [f"cmd.{axis}", wind]
        outputs += [o for o in (f"tvc.{axis}.delta", f"tvc.{axis}.delta_dot") if o in act.outputs]
    else:
        inputs = [name for name in plant.system.inputs if name.startswith(f"tvc.{axis}.")]
        inputs.append(wind)
    try:
        system = connect(*blocks, inputs=inputs, outputs=outputs, name=f"loop.{axis}")
    except AssemblyError as exc:
        raise ModelError(
            f"loop_model: the {axis} loop of slice {time_slice.name!r} does not connect: {exc}"
            " (a first-order actuator gives no δ̈ for a plant with engine inertia)"
        ) from None
    hold = 0.5 / ctl.sample_rate if (options.sampling and ctl.sample_rate) else 0.0
    return LoopModel(
        system=drop_unread_states(system),
        axis=axis,
        t=float(time_slice.t),
        delay=float(ctl.delay + hold),
        gains=gains,
        qbar=float(time_slice.qbar),
        velocity=float(time_slice.velocity),
    )
