"""The standard TVC loop of a vehicle at a time slice, assembled from its specs and broken open.

Blocks (all named, wired by signal name, see :mod:`rocketlin.loops.connect`)::

    cmd.{axis} ─▶ [delay + ZOH] ─▶ actuator ─▶ tvc.{axis}.delta… ─▶ plant ─▶ sensors
        ▲                                                                      │
        └──────────── control law (gains at t, filters, gyro blend) ◀──────────┘

- plant: :func:`rocketlin.plant.build_plant` for the axis plane (prescribed engine motion by
  default; a hydraulic actuator selects the torque-driven formulation, as docs/theory/blocks.md requires
  when TWD, load resonance and bending are close);
- actuator: :func:`rocketlin.blocks.actuator` from :attr:`Vehicle.actuator`; where it gives no
  δ̈ (first order) or no δ̇ (ideal), the plant's derivative inputs are folded into the lower ones
  by an exact change of state (:func:`rocketlin.plant.fold_derivative_inputs`);
- sensors: :func:`rocketlin.blocks.sensor_dynamics` for each sensor the law uses;
- control law: :func:`rocketlin.blocks.control_law` with gains scheduled at the slice time,
  including the drift feedback of the navigation sensor's lateral position and velocity
  (kpos, kvel) and of the integrated accelerometer (kv);
- analog anti-aliasing filters ``controller.anti_aliasing`` on the sensor signals (every model);
- the flight computer, by one of three sampling models (``LoopOptions.sampling`` or the vehicle
  file's ``[controller] sampling``):

  * ``'half_period'`` (default): transport delay ``controller.delay`` plus the computation delay
    plus the zero-order hold's average delay T/2 (T = 1/f_s), the law continuous. The hold's
    sinc magnitude droop is neglected: |sinc(ωT/2)| ≥ 0.99 (−0.09 dB) for ωT ≤ 0.49, i.e.
    below 3.9 Hz at 50 Hz sampling — documented in the loop's ``delay_model``. A multi-rate law
    (``attitude_sample_rate`` below ``sample_rate``) adds the slower path's extra (T_a − T)/2
    on its sensor signals as a Padé model;
  * ``'exact'``: the sampled-data loop in z. The analog part (actuators, plant, sensors,
    anti-aliasing filters; commands in, sensor signals out) is discretised exactly behind the
    zero-order hold with the total delay τ = transport + computation as whole frames m and a
    fraction α of a frame (:func:`rocketlin.blocks.discretize_delayed`: the delayed-input
    augmentation, equal to the modified z-transform); the law is realised by the Tustin map
    (filters prewarped at their characteristic frequencies unless ``discretisation = 'tustin'``,
    coefficient-given ``discrete`` filters as written). L(z) is broken at the command sequence
    ``cmd.{axis}``; ``delay`` is m·T, the analysis evaluates it at z = e^{jωT}, 0 < ω < π/T.
    Bending modes above the Nyquist frequency appear folded (aliased) in L; the gain inserted
    at the break point is the same as in the sampled-data loop, so gain margins and closed-loop
    stability of the sampled system are exact (Franklin, Powell & Workman, *Digital Control of
    Dynamic Systems*, 3rd ed., 1998, ch. 4 and 6);
  * ``'continuous'``: no sampler (transport and computation delays only).

The loop is broken at ``cmd.{axis}`` with the 1 + L = 0 convention; the wind input is held at
zero. States that no state derivative and no output reads (the lateral position ``{axis}.z``
of the rigid body: a cyclic coordinate, whose pole at s = 0 is unobservable from the loop) are
removed from L; this is exact (L(s) is unchanged) and keeps the closed-loop certificate about the
loop's own dynamics (:func:`drop_unread_states`).

References: docs/theory/blocks.md, docs/theory/margins.md, docs/theory/design.md; Greensite (NASA CR-820 series) for the loop structure.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np

from .._frozen import value_object
from ..axes import AXES, PLANAR_AXES, Axis
from ..blocks import (
    ExactDelay,
    actuator,
    control_law,
    discretize,
    filter_from_spec,
    gains_at,
    sensor_dynamics,
    sensor_signal,
)
from ..blocks.sampling import discretize_delayed
from ..errors import ModelError
from ..linsys import LinearSystem
from ..plant import (
    PlantModel,
    PlantOptions,
    build_plant,
    fold_derivative_inputs,
    with_axis_inputs,
)
from ..vehicle.model import AxisGains, ControllerSpec, TimeSlice, Vehicle
from .breaking import OpenLoop, break_loop
from .connect import connect

__all__ = ["LoopOptions", "TVCLoop", "tvc_loop", "sampling_model", "drop_unread_states"]

_PLANAR_AXES = PLANAR_AXES
_AXES = AXES
_CLOSED_CHANNEL_PADE_ORDER = 6
"""Padé order of the delays of the pitch and yaw loops closed while the roll loop is broken."""
_SAMPLING_MODELS = ("half_period", "exact", "continuous")


@value_object
@dataclass(frozen=True, kw_only=True)
class LoopOptions:
    """Options of :func:`tvc_loop`.

    Parameters
    ----------
    plant : PlantOptions
        Plant formulation (its ``plane`` is set from the axis).
    sensor_dynamics : bool
        Include the sensors' second-order dynamics where the vehicle gives a bandwidth.
    sampling : bool or {"vehicle", "half_period", "exact", "continuous"}
        How the flight computer is modelled (module docstring): True or ``'vehicle'`` takes the
        vehicle file's ``[controller] sampling`` (default ``'half_period'``); False is
        ``'continuous'`` (no hold delay).
    gains : AxisGains or None
        Gains to use instead of the vehicle's (design iterations, dispersions).
    coupled : bool
        Pitch and yaw on the coupled three-axis plant too, broken with the other two channels
        closed (as roll always is); False: the planar plant of the axis.
    """

    plant: PlantOptions = field(default_factory=PlantOptions)
    sensor_dynamics: bool = True
    sampling: bool | str = True
    gains: AxisGains | None = None
    coupled: bool = False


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
        Total pure delay in series with L, s (transport + computation + T/2 of the hold; for the
        exact sampled loop the whole frames m·T, the fraction being inside ``system``).
    gains : AxisGains
        The gains in the loop.
    delay_model : str
        How the delay and the sampler were built (for reports).
    sampling : {"half_period", "exact", "continuous"}
        The sampling model used.
    sample_period : float or None
        T, s, for the exact sampled loop (``system`` is then discrete with ``dt = T``).
    """

    axis: str
    slice_name: str
    t: float
    plant: PlantModel
    open_loop: OpenLoop
    delay: float
    gains: AxisGains
    delay_model: str
    sampling: str = "continuous"
    sample_period: float | None = None

    @property
    def system(self):
        """The delay-free open loop L as a :class:`~rocketlin.linsys.LinearSystem`."""
        return self.open_loop.system


def tvc_loop(
    vehicle: Vehicle,
    time_slice: TimeSlice,
    *,
    axis: Axis | Literal["all"] = "pitch",
    options: LoopOptions | None = None,
    sampling: bool | str | None = None,
    at: Sequence[str] | None = None,
) -> TVCLoop:
    """Assemble the TVC loop of ``axis`` at ``time_slice`` and break it at ``cmd.{axis}``.

    Parameters
    ----------
    vehicle : Vehicle
    time_slice : TimeSlice
    axis : {"pitch", "yaw", "roll", "all"}
        Pitch and yaw use the planar plant (the three-axis one with ``options.coupled``). Roll
        uses the coupled three-axis plant with axis-level engine inputs (mixing matrix,
        :func:`rocketlin.plant.with_axis_inputs`), all three channels' actuators, laws and
        delays, and is broken at ``cmd.roll`` with the pitch and yaw loops closed
        (loop-at-a-time; their delays as 6th-order Padé, the roll delay exact). ``"all"``: the
        three-axis loop broken at ``cmd.pitch``, ``cmd.yaw`` and ``cmd.roll`` at once (the 3 × 3
        MIMO L, every delay exact; ``gains`` then holds the pitch channel's).
    options : LoopOptions, optional
    sampling : bool or {"vehicle", "half_period", "exact", "continuous"}, optional
        Overrides ``options.sampling`` (see :class:`LoopOptions`).
    at : sequence of str, optional
        With ``axis="all"`` only: break points other than the axis commands, all at once (e.g.
        the control laws' sensor inputs, for margins at the sensor outputs). The delays then sit
        inside L, evaluated exactly by ``open_loop.response``; ``open_loop.delay`` may be None.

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
    delay, and the loop is stable with its rigid crossover (the last gain crossover) near
    1.6 rad/s, above the 1 rad/s floor of the vehicle's lift-off phase.

    >>> from rocketlin import load_vehicle, stability_margins, tvc_loop
    >>> vehicle = load_vehicle("vehicles/quickstart.toml")
    >>> loop = tvc_loop(vehicle, vehicle.slices[0], axis="pitch")
    >>> loop.axis, loop.slice_name, round(loop.delay, 6)
    ('pitch', 'liftoff', 0.01)
    >>> report = stability_margins(loop.system, delay=loop.delay)
    >>> report.stable, round(report.crossings.gain[-1].frequency, 2)
    (True, 1.64)
    """
    if axis not in (*_AXES, "all"):
        raise ModelError(f"tvc_loop: axis must be one of {(*_AXES, 'all')}, got {axis!r}")
    options = options or LoopOptions()
    engine = "torque" if vehicle.actuator.model == "hydraulic" else options.plant.engine
    ctl = vehicle.controller
    model = sampling_model(ctl, options.sampling if sampling is None else sampling)
    period = 1.0 / ctl.sample_rate if ctl.sample_rate else None
    every = axis == "all"
    if at is not None and not every:
        raise ModelError("tvc_loop: at= needs axis='all'")
    if every and options.gains is not None:
        raise ModelError(
            "tvc_loop: axis='all' takes each channel's scheduled gains; gains= applies to one axis"
        )
    if every and model == "exact":
        raise ModelError(
            "tvc_loop: axis='all' (the multi-loop L) is built with the half-period or continuous "
            "sampling model; the exact sampled-data model breaks one channel at a time"
        )
    gains = options.gains or gains_at(
        ctl, "pitch" if every else axis, t=time_slice.t, outside="hold"
    )
    if axis == "roll" or every or options.coupled:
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
    acts = {ch: actuator(vehicle.actuator, channel=ch) for ch in channels}
    plant_system, no_output = _fold_for_actuators(plant.system, acts)
    analog = [plant_system]  # continuous blocks between the hold and the sampler
    laws: list[LinearSystem] = []
    unread_law_inputs: list[str] = []
    used = set(ctl.rate_blend) | ({ctl.attitude_sensor} if ctl.attitude_sensor else set())
    hold = 0.5 * period if model == "half_period" else 0.0
    delay = float(ctl.delay + ctl.computation_delay + hold)
    prewarp = model == "exact" and ctl.discretisation == "tustin_prewarp"
    for ch in channels:
        ch_gains = gains if ch == axis else gains_at(ctl, ch, t=time_slice.t, outside="hold")
        analog.append(acts[ch])
        law = control_law(
            ctl, ch, t=time_slice.t, gains=ch_gains, sample_period=period, prewarp=prewarp
        )
        laws.append(law)
        missing = [u for u in law.inputs if u not in plant_system.outputs]
        read = [u for u in missing if _input_gain(u, ch_gains) != 0.0]
        if read:
            why = (
                f" (removed: the {vehicle.actuator.model} actuator gives no δ̈, and these "
                "outputs feed through from it because the engines carry mass; use a second- or "
                "higher-order actuator, or massless engines)"
                if set(read) & set(no_output)
                else ""
            )
            raise ModelError(
                f"tvc_loop: the {ch} law reads {read}, which the plant does not output{why}"
            )
        unread_law_inputs.extend(missing)  # only unused channels (accelerometer in roll, gain 0)
        if ctl.accelerometer and (ch_gains.ka or ch_gains.kv):
            used.add(ctl.accelerometer)
        if ctl.navigation and (ch_gains.kpos or ch_gains.kvel):
            used.add(ctl.navigation)
    for sensor in vehicle.sensors:
        if sensor.name not in used or sensor.kind == "navigation":
            continue  # the navigation solution is digital: no instrument dynamics, no anti-aliasing
        for ch in channels:
            signal = sensor_signal(sensor, ch)
            if signal not in plant_system.outputs:
                continue
            if options.sensor_dynamics and sensor.bandwidth is not None:
                analog.append(sensor_dynamics(sensor, axis=ch))
            analog.extend(anti_aliasing_blocks(ctl, sensor.name, signal))
    command = [f"cmd.{ch}" for ch in channels] if every else f"cmd.{axis}"
    if at is not None:
        command = list(at)
    zero = [name for name in plant_system.inputs if name.startswith("wind.")]
    zero += [
        u
        for u in plant_system.inputs
        if u.startswith("tvc.") and not any(u.startswith(f"tvc.{ch}.") for ch in channels)
    ]
    if model == "exact":
        ol, delay, text = _exact_open_loop(
            analog, laws, channels, axis, period, delay, zero, unread_law_inputs, ctl
        )
    else:
        blocks = analog + laws + _multirate_half_period(ctl, model, laws, plant)
        for ch in channels:
            element = ExactDelay(tau=delay, input=f"cmd.{ch}", output=f"cmd.{ch}")
            # the delays of the channels closed around the broken one sit inside L: Padé there
            blocks.append(
                element if ch == axis or every else element.pade(_CLOSED_CHANNEL_PADE_ORDER)
            )
        ol = break_loop(blocks, at=command, zero_inputs=zero + unread_law_inputs, name=f"L.{axis}")
        if at is None and (ol.delay is None or abs(ol.delay - delay) > 1e-12):
            raise ModelError(
                f"tvc_loop: the delay did not factor out of L (got {ol.delay!r}, expected {delay})"
            )
        ol = replace(ol, system=drop_unread_states(ol.system))
        text = f"transport {ctl.delay * 1e3:.1f} ms"
        if ctl.computation_delay:
            text += f" + computation {ctl.computation_delay * 1e3:.1f} ms"
        if hold:
            text += f" + ZOH T/2 = {hold * 1e3:.1f} ms at {ctl.sample_rate:g} Hz"
    return TVCLoop(
        axis=axis,
        slice_name=time_slice.name,
        t=time_slice.t,
        plant=plant,
        open_loop=ol,
        delay=delay,
        gains=gains,
        delay_model=text,
        sampling=model,
        sample_period=period if model == "exact" else None,
    )


def sampling_model(ctl: ControllerSpec, choice: bool | str = True) -> str:
    """The sampling model a loop uses: ``'half_period'``, ``'exact'`` or ``'continuous'``.

    ``True`` or ``'vehicle'`` takes the vehicle file's ``[controller] sampling``; ``False`` is
    ``'continuous'``. A controller without a ``sample_rate`` is continuous under the half-period
    model (nothing to add) and an error under the exact one.

    Parameters
    ----------
    ctl : ControllerSpec
    choice : bool or {"vehicle", "half_period", "exact", "continuous"}
    """
    if choice is True or choice == "vehicle":
        choice = ctl.sampling
    elif choice is False:
        choice = "continuous"
    if choice not in _SAMPLING_MODELS:
        raise ModelError(
            f"sampling must be True, False, 'vehicle' or one of {_SAMPLING_MODELS}; got {choice!r}"
        )
    if choice != "continuous" and not ctl.sample_rate:
        if choice == "exact":
            raise ModelError(
                "the exact sampled-data loop needs the flight computer's rate:"
                " [controller] sample_rate (Hz)"
            )
        return "continuous"
    if choice == "exact" and _is_multirate(ctl):
        raise ModelError(
            f"multi-rate law ([controller] attitude_sample_rate = {ctl.attitude_sample_rate:g} Hz"
            f" for the attitude path, sample_rate = {ctl.sample_rate:g} Hz for the rate path):"
            " the exact sampled-data model (and the design against it) supports a single-rate"
            " flight computer only (a multi-rate loop is periodic and needs lifting over the"
            " common frame, not provided); use sampling = 'half_period', which gives each"
            " path its own hold delay, or declare one rate"
        )
    return choice


def _is_multirate(ctl: ControllerSpec) -> bool:
    a = ctl.attitude_sample_rate
    return a is not None and ctl.sample_rate is not None and abs(a - ctl.sample_rate) > 0.0


def _multirate_half_period(ctl: ControllerSpec, model: str, laws, plant) -> list:
    """Padé models of the slower attitude/accelerometer path's extra hold delay (T_a − T)/2."""
    if model != "half_period" or not _is_multirate(ctl):
        return []
    if ctl.attitude_sample_rate > ctl.sample_rate:
        raise ModelError(
            f"[controller] attitude_sample_rate {ctl.attitude_sample_rate:g} Hz exceeds"
            f" sample_rate {ctl.sample_rate:g} Hz: the attitude path is the slower one"
        )
    extra = 0.5 / ctl.attitude_sample_rate - 0.5 / ctl.sample_rate
    names = [ctl.attitude_sensor] + ([ctl.accelerometer] if ctl.accelerometer else [])
    out = []
    signals = {u for law in laws for u in law.inputs if u in plant.system.outputs}
    for sig in sorted(signals):
        if sig.split(".", 1)[0] in names:
            el = ExactDelay(tau=extra, input=sig, output=sig, name=f"{sig}.slow_hold")
            out.append(el.pade(_CLOSED_CHANNEL_PADE_ORDER))
    return out


def anti_aliasing_blocks(ctl: ControllerSpec, sensor: str, signal: str) -> list[LinearSystem]:
    """The analog anti-aliasing filters of ``ctl`` on ``signal`` of ``sensor`` (inserted)."""
    out = []
    for k, aa in enumerate(ctl.anti_aliasing):
        if aa.sensors and sensor not in aa.sensors:
            continue
        label = f"{signal}.aa.{aa.filter.name or k}"
        out.append(filter_from_spec(aa.filter, input=signal, output=signal, name=label))
    return out


def _exact_open_loop(analog, laws, channels, axis, period, delay, zero, unread, ctl):
    """The sampled loop in z: ZOH-exact analog part with the delay, Tustin laws (module doc)."""
    commands = [f"cmd.{ch}" for ch in channels]
    reads = list(dict.fromkeys(u for law in laws for u in law.inputs if u not in unread))
    pc = connect(*analog, inputs=commands, outputs=reads, zero_inputs=zero, name=f"P.{axis}")
    pd, frames = discretize_delayed(drop_unread_states(pc), period, delay)
    digital = [pd] + [discretize(law, period, method="tustin") for law in laws]
    for ch in channels:
        if ch == axis:
            digital.append(ExactDelay(tau=frames * period, input=f"cmd.{ch}", output=f"cmd.{ch}"))
        elif frames:
            digital.append(_shift_register(f"cmd.{ch}", frames, period))
    ol = break_loop(digital, at=f"cmd.{axis}", zero_inputs=unread, name=f"L.{axis}")
    whole = frames * period
    if ol.delay is None or abs(ol.delay - whole) > 1e-12:
        raise ModelError(
            f"tvc_loop: the whole-frame delay did not factor out of L (got {ol.delay!r},"
            f" expected {whole})"
        )
    ol = replace(ol, system=drop_unread_states(ol.system))
    frac = delay / period - frames
    text = (
        f"exact ZOH at {ctl.sample_rate:g} Hz; delay {delay * 1e3:.1f} ms"
        f" (transport {ctl.delay * 1e3:.1f} + computation {ctl.computation_delay * 1e3:.1f})"
        f" = {frames} frame(s) + {frac:.3f} T; law by "
        + ("prewarped Tustin" if ctl.discretisation == "tustin_prewarp" else "Tustin")
    )
    return ol, whole, text


def _shift_register(signal: str, frames: int, period: float) -> LinearSystem:
    """z^{−frames} on ``signal`` (inserted), a discrete shift register."""
    a = np.eye(frames, k=-1)
    b = np.zeros((frames, 1))
    b[0, 0] = 1.0
    c = np.zeros((1, frames))
    c[0, -1] = 1.0
    states = tuple(f"{signal}.frame{i}" for i in range(frames))
    return LinearSystem(a, b, c, np.zeros((1, 1)), states, (signal,), (signal,), dt=period,
                        name=f"{signal}.frames")  # fmt: skip


def _fold_for_actuators(
    system: LinearSystem, acts: dict[str, LinearSystem]
) -> tuple[LinearSystem, tuple[str, ...]]:
    """Fold the plant's δ̈ / δ̇ inputs that an actuator does not supply (ideal, first order)."""
    pairs = []
    for ch, act in acts.items():
        base = f"tvc.{ch}.delta"
        for deriv, lower in ((f"{base}_ddot", f"{base}_dot"), (f"{base}_dot", base)):
            if deriv in system.inputs and deriv not in act.outputs:
                pairs.append((deriv, lower))
    if not pairs:
        return system, ()
    return fold_derivative_inputs(system, pairs)


def _input_gain(signal: str, gains: AxisGains) -> float:
    """Size of the gains with which the law reads ``signal`` (0: the signal is not used)."""
    quantity = signal.rsplit(".", 1)[-1]
    if quantity == "accel":
        return abs(gains.ka) + abs(gains.kv)
    if quantity == "position":
        return abs(gains.kpos)
    if quantity == "velocity":
        return abs(gains.kvel)
    if quantity == "rate":
        return abs(gains.kd)
    if quantity == "attitude":
        return abs(gains.kp) + abs(gains.ki)
    return 1.0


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
