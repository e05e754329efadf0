"""The flight control law per axis, gains at a flight time, and engine mixing.

**Law** (one axis a, measured signals from the plant or the sensor blocks):

    θ̇_m = Σ_g w_g·ω_g            blended rate gyros, weights :attr:`ControllerSpec.rate_blend`
    r = F_rate(θ̇_m),  t = F_att(θ_m),  f = F_accel(a_m)
    v = kp·t + kd·r + ki·∫t dt + ka·f + kv·∫f dt + kpos·z_n + kvel·ż_n
    cmd = −F_command(v)

F_path is the series of the :class:`FilterSpec` entries with that ``path`` (in the order
listed, the same filters on every axis); ka is the load-relief accelerometer gain, kv the drift
gain on the integrated accelerometer signal (a lateral-velocity feedback; Garner, NASA TM
X-53036, 1964), kpos and kvel the drift feedback of the navigation solution's lateral position
z_n and velocity ż_n at the navigation sensor's station (drift-minimum and load-relief designs;
Greensite, NASA CR-820 series). Position and velocity are along the plane's positive lateral
direction (pitch: −z body, yaw: +y), so a positive kpos turns the vehicle back towards the
reference path through the thrust tilt (F − D)·θ. The minus sign makes the loop negative feedback in the sign convention of docs/theory/conventions.md (δ > 0 gives a nose-up moment +T_c·l_c·δ): with an ideal actuator the rigid
loop is θ̈ = μ_c·δ = −μ_c(kp·θ + kd·θ̇) (docs/theory/design.md).

Signals: inputs ``{gyro}.{a}.rate`` for every gyro in the blend, ``{imu}.{a}.attitude``,
``{accelerometer}.{a}.accel``, ``{nav}.{a}.position`` and ``{nav}.{a}.velocity`` (each present
when its sensor is configured); output ``cmd.{a}``
(or ``command``). The states are named ``ctrl.{a}.{path}.x…``, ``ctrl.{a}.attitude.integral``
and ``ctrl.{a}.accel.integral``; an integrator exists only while its gain is non-zero, so the
state count of a scheduled law can change where ki or kv crosses zero.

**Gains at t.** :func:`gains_at` takes :attr:`ControllerSpec.axes` or, when a
:class:`GainSchedule` is present, interpolates it at flight time t (linear, or PCHIP when
``schedule.interpolation == 'pchip'``); gains the schedule does not list keep their fixed value.

**Engine mixing.** :func:`mixing_block` is the static block from axis commands ``cmd.{axis}`` to
engine-plane commands ``cmd.{engine}.{pitch|yaw}`` of a given (2·n_engines, n_axes) matrix, such
as :attr:`ControllerSpec.mixing` (rows δ_p, δ_y of each engine in order). The vehicle's mixing
matrix itself (given, or derived from the engine geometry) is
:func:`rocketlin.plant.engine_mixing`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numpy as np

from ..axes import PLANAR_AXES, Axis
from ..errors import ModelError
from ..linsys import LinearSystem
from ..vehicle.model import AxisGains, ControllerSpec, FilterSpec
from ._realize import ABCD, cascade, series
from .filters import characteristic_frequency, filter_from_spec, interpolate_schedule
from .sampling import prewarp_scale

__all__ = ["gains_at", "control_law", "mixing_block", "mixing_from_spec"]

_GAIN_NAMES = ("kp", "kd", "ki", "ka", "kv", "kpos", "kvel")
_PATHS = ("rate", "attitude", "accel", "command")


def gains_at(
    spec: ControllerSpec,
    axis: Axis,
    *,
    t: float | None = None,
    outside: Literal["error", "hold"] = "error",
) -> AxisGains:
    """The gains of ``axis`` at flight time ``t`` (s).

    Parameters
    ----------
    spec : ControllerSpec
    axis : str
        ``'pitch'``, ``'yaw'`` or ``'roll'``.
    t : float or None
        Flight time, s; required when ``spec.schedule`` lists this axis.
    outside : {"error", "hold"}
        Outside the schedule's time span: raise, or hold the end values.
    """
    fixed = spec.axes.get(axis)
    sched = spec.schedule
    table = sched.gains.get(axis) if sched is not None else None
    if fixed is None and table is None:
        raise ModelError(
            f"controller has no gains for axis {axis!r}; axes {list(spec.axes)}"
            + (f", scheduled {list(sched.gains)}" if sched is not None else "")
        )
    values = {k: getattr(fixed, k) if fixed is not None else 0.0 for k in _GAIN_NAMES}
    if table is not None:
        unknown = sorted(set(table) - set(_GAIN_NAMES))
        if unknown:
            raise ModelError(
                f"gain schedule for {axis!r} has unknown gains {unknown}; known {_GAIN_NAMES}"
            )
        if t is None:
            raise ModelError(f"gains of axis {axis!r} are scheduled; give the flight time t (s)")
        for k, v in table.items():
            values[k] = interpolate_schedule(
                sched.times,
                v,
                t,
                interpolation=sched.interpolation,
                outside=outside,
                what=f"gain schedule {axis}.{k}",
            )
    return AxisGains(**values)


def _path_filter(
    filters: Sequence[FilterSpec],
    path: str,
    t: float | None,
    axis: Axis,
    period: float | None = None,
    prewarp: bool = False,
) -> ABCD:
    parts = []
    for k, f in enumerate(filters):
        if f.path == path:
            label = f"ctrl.{axis}.{path}.{f.name or k}"
            sys = filter_from_spec(f, t=t, name=label, sample_period=period)
            a, b, c, d = (np.array(m) for m in (sys.A, sys.B, sys.C, sys.D))
            w0 = characteristic_frequency(f, t) if prewarp else None
            if w0 is not None:
                r = prewarp_scale(w0, period, what=f"filter {label!r}")
                a, b = a / r, b / r  # H(r·s): its plain Tustin map is prewarped at w0
            parts.append((a, b, c, d))
    return cascade(parts)


def control_law(
    spec: ControllerSpec,
    axis: Axis,
    *,
    t: float | None = None,
    gains: AxisGains | None = None,
    drift_gain: float | None = None,
    command: str | None = None,
    outside: Literal["error", "hold"] = "error",
    sample_period: float | None = None,
    prewarp: bool = False,
) -> LinearSystem:
    """The control law of ``axis`` as a :class:`LinearSystem` (law in the module docstring).

    For a digital law the result is the continuous *bilinear prototype* whose plain Tustin map
    at ``sample_period`` is the law as flown (:func:`rocketlin.blocks.discretize` with
    ``method='tustin'``): ``discrete`` filters enter as their prototypes, and with ``prewarp``
    each low-pass, Butterworth, notch and lead-lag filter is frequency-scaled, H(r·s) with
    r = (ω₀T/2)/tan(ω₀T/2), so that its discrete realisation is prewarped at its characteristic
    frequency ω₀ (:func:`rocketlin.blocks.filters.characteristic_frequency`). Integrators map
    to the trapezoidal rule.

    Parameters
    ----------
    spec : ControllerSpec
        Sensors (``rate_blend``, ``attitude_sensor``, ``accelerometer``), filters and gains.
    axis : str
        ``'pitch'``, ``'yaw'`` or ``'roll'``.
    t : float or None
        Flight time, s, for scheduled gains and filters.
    gains : AxisGains or None
        Gains to use instead of the spec's (e.g. from a design iteration).
    drift_gain : float or None
        kv, rad per (m/s), on the integrated accelerometer signal, replacing the gains' ``kv``
        (None keeps it).
    command : str or None
        Output name; default ``'cmd.{axis}'``.
    outside : {"error", "hold"}
        Schedule extrapolation rule (see :func:`gains_at`).
    sample_period : float or None
        Flight computer period T, s (needed by ``discrete`` filters and by ``prewarp``).
    prewarp : bool
        Frequency-scale the filters for a prewarped Tustin realisation at ``sample_period``.

    Raises
    ------
    ModelError
        A non-zero gain whose sensor is not configured, rate weights that do not sum to 1, or
        filter errors.
    """
    if prewarp and sample_period is None:
        raise ModelError("control_law: prewarp needs the sample_period (s)")
    g = gains if gains is not None else gains_at(spec, axis, t=t, outside=outside)
    kv = float(g.kv if drift_gain is None else drift_gain)
    gyros = list(spec.rate_blend)
    weights = np.array([float(spec.rate_blend[k]) for k in gyros])
    if gyros and abs(weights.sum() - 1.0) > 1e-9:
        raise ModelError(f"rate-gyro blend weights must sum to 1; got {dict(spec.rate_blend)}")
    need = {
        "rate gyro (rate_blend)": (g.kd != 0.0, bool(gyros)),
        "attitude sensor (attitude_sensor)": (
            g.kp != 0.0 or g.ki != 0.0,
            bool(spec.attitude_sensor),
        ),
        "accelerometer": (g.ka != 0.0 or kv != 0.0, spec.accelerometer is not None),
        "navigation sensor (navigation)": (
            g.kpos != 0.0 or g.kvel != 0.0,
            spec.navigation is not None,
        ),
    }
    missing = [k for k, (used, have) in need.items() if used and not have]
    if missing:
        raise ModelError(f"axis {axis!r}: non-zero gains need a configured {', '.join(missing)}")
    unknown_paths = sorted({f.path for f in spec.filters} - set(_PATHS))
    if unknown_paths:
        raise ModelError(f"filter paths {unknown_paths} unknown; expected one of {_PATHS}")

    # channels: (input names, blend weights, filter path, proportional gain, integral gain)
    channels = []
    if gyros:
        channels.append(([f"{k}.{axis}.rate" for k in gyros], weights, "rate", g.kd, 0.0))
    if spec.attitude_sensor:
        att = f"{spec.attitude_sensor}.{axis}.attitude"
        channels.append(([att], np.ones(1), "attitude", g.kp, g.ki))
    if spec.accelerometer is not None:
        acc = f"{spec.accelerometer}.{axis}.accel"
        channels.append(([acc], np.ones(1), "accel", g.ka, kv))
    if spec.navigation is not None:
        nav = spec.navigation
        channels.append(([f"{nav}.{axis}.position"], np.ones(1), "position", g.kpos, 0.0))
        channels.append(([f"{nav}.{axis}.velocity"], np.ones(1), "velocity", g.kvel, 0.0))
    if not channels:
        raise ModelError(
            "controller has no sensors configured (rate_blend, attitude_sensor, accelerometer,"
            " navigation)"
        )

    inputs = [name for ch in channels for name in ch[0]]
    m = len(inputs)
    paths = []  # (filter abcd with blended inputs, gain, integral gain, path)
    col = 0
    for names, w, path, gain, igain in channels:
        fa, fb, fc, fd = _path_filter(spec.filters, path, t, axis, sample_period, prewarp)
        sel = np.zeros((1, m))
        sel[0, col : col + len(names)] = w
        col += len(names)
        paths.append(((fa, fb @ sel, fc, fd @ sel), gain, igain, path))
    # path filters block-diagonal, then one integrator per path with a non-zero integral gain
    # (an integrator with zero gain would add an unobservable pole at s = 0)
    integrated = [k for k, p in enumerate(paths) if p[2] != 0.0]
    sizes = [p[0][0].shape[0] for p in paths]
    offs = np.cumsum([0, *sizes])
    n_p, n_i = int(offs[-1]), len(integrated)
    A = np.zeros((n_p + n_i, n_p + n_i))
    B = np.zeros((n_p + n_i, m))
    C = np.zeros((1, n_p + n_i))
    D = np.zeros((1, m))
    states = []
    for k, ((fa, fb, fc, fd), gain, _, path) in enumerate(paths):
        sl = slice(offs[k], offs[k + 1])
        A[sl, sl], B[sl, :], C[0, sl] = fa, fb, gain * fc[0]
        D += gain * fd
        states += [f"ctrl.{axis}.{path}.x{i}" for i in range(sizes[k])]
    for j, k in enumerate(integrated):
        (_, _, fc, fd), _, igain, path = paths[k]
        A[n_p + j, offs[k] : offs[k + 1]] = fc[0]
        B[n_p + j, :] = fd[0]
        C[0, n_p + j] = igain
        states.append(f"ctrl.{axis}.{path}.integral")
    # command filter, then the sign of negative feedback
    ca, cb, cc, cd = _path_filter(spec.filters, "command", t, axis, sample_period, prewarp)
    a, b, c, d = series((A, B, C, D), (ca, cb, -cc, -cd))
    states += [f"ctrl.{axis}.command.x{i}" for i in range(ca.shape[0])]
    return LinearSystem(
        a, b, c, d, tuple(states), tuple(inputs), (command or f"cmd.{axis}",), name=f"ctrl.{axis}"
    )


def mixing_block(
    matrix: np.ndarray, *, engines: Sequence[str], axes: Sequence[str]
) -> LinearSystem:
    """Static block from axis commands to engine-plane commands, of a given mixing matrix.

    The matrix of a vehicle at a slice is :func:`rocketlin.plant.engine_mixing`.

    Parameters
    ----------
    matrix : ndarray, shape (2·n_engines, n_axes)
        Rows (δ_p, δ_y) of each engine in ``engines`` order, columns ``axes``; rad per rad.
    engines : sequence of str
        Engine names, in the row order of ``matrix``; they name the outputs.
    axes : sequence of {"pitch", "yaw", "roll"}
        Axis of each column of ``matrix``; they name the inputs ``cmd.{axis}``.

    Returns
    -------
    LinearSystem
        No states; inputs ``cmd.{axis}``, outputs ``cmd.{engine}.pitch``, ``cmd.{engine}.yaw``.
    """
    mat = np.asarray(matrix, dtype=float)
    shape = (2 * len(engines), len(axes))
    if mat.shape != shape:
        raise ModelError(
            f"mixing matrix must have shape (2·n_engines, n_axes) = {shape} for engines"
            f" {list(engines)} and axes {list(axes)}; got {mat.shape}"
        )
    outputs = tuple(f"cmd.{e}.{p}" for e in engines for p in PLANAR_AXES)
    return LinearSystem(
        np.zeros((0, 0)),
        np.zeros((0, len(axes))),
        np.zeros((shape[0], 0)),
        mat,
        (),
        tuple(f"cmd.{a}" for a in axes),
        outputs,
        name="mixing",
    )


def mixing_from_spec(
    spec: ControllerSpec, *, engines: Sequence[str], axes: Sequence[str] | None = None
) -> LinearSystem:
    """:func:`mixing_block` of :attr:`ControllerSpec.mixing` (axes default to ``spec.axes``).

    Parameters
    ----------
    spec : ControllerSpec
        Controller whose ``mixing`` matrix, shape (2·n_engines, n_axes), rad per rad, is used.
    engines : sequence of str
        Engine names, in the row order of ``spec.mixing``.
    axes : sequence of {"pitch", "yaw", "roll"}, optional
        Axis of each column; default the axes the controller has gains for (``spec.axes``).

    Returns
    -------
    LinearSystem
        No states; inputs ``cmd.{axis}``, outputs ``cmd.{engine}.pitch``, ``cmd.{engine}.yaw``.

    Raises
    ------
    ModelError
        ``spec.mixing`` is None (the plant derives the mixing from geometry) or has the wrong
        shape.
    """
    if spec.mixing is None:
        raise ModelError(
            "ControllerSpec.mixing is None: the plant builder derives the mixing from geometry;"
            " pass that matrix to mixing_block()"
        )
    axes = tuple(axes) if axes is not None else tuple(spec.axes)
    return mixing_block(spec.mixing, engines=engines, axes=axes)
