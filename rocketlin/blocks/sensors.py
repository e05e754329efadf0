"""Noise-free sensor dynamics: rate gyro, IMU attitude and accelerometer transfer functions.

The plant gives the ideal measured quantity at the sensor station (docs/theory/plant.md: the gyro
sees θ̇ + Σσ_i(x_r)q̇_i, the IMU θ + Σσ_i(x_n)q_i, the accelerometer the lateral specific force).
The instrument's own dynamics are modelled as the second-order low-pass

    H(s) = ω_s² / (s² + 2ζ_s ω_s s + ω_s²),

ω_s = :attr:`Sensor.bandwidth` (rad/s), ζ_s = :attr:`Sensor.damping`; a sensor without a
bandwidth is ideal (unit gain). This is the usual description of rate gyros and inertial
platforms in launch-vehicle stability analysis (NASA SP-8036, 1970; Greensite 1967, NASA CR-820
series).

The block is *inserted on the sensor's signal*: its input and output carry the same name,
``{sensor}.{axis}.{rate|attitude|accel}``, so :func:`rocketlin.loops.connect` places it between
the plant output and the controller input.
"""

from __future__ import annotations

from ..axes import Axis
from ..errors import ModelError
from ..linsys import LinearSystem
from ..vehicle.model import Sensor
from ._realize import check_positive, empty_abcd, section, siso_system

__all__ = ["SENSOR_QUANTITY", "sensor_signal", "sensor_dynamics"]

SENSOR_QUANTITY = {"rate_gyro": "rate", "attitude": "attitude", "accelerometer": "accel"}
"""Signal suffix of each sensor kind."""


def sensor_signal(sensor: Sensor, axis: Axis) -> str:
    """Plant output name of ``sensor`` in ``axis``: ``'{name}.{axis}.{rate|attitude|accel}'``.

    Parameters
    ----------
    sensor : Sensor
        The instrument.
    axis : {'pitch', 'yaw', 'roll'}
        Axis of the signal.

    Returns
    -------
    str
        The plant output name.
    """
    try:
        quantity = SENSOR_QUANTITY[sensor.kind]
    except KeyError:
        raise ModelError(
            f"sensor {sensor.name!r}: unknown kind {sensor.kind!r}; expected one of"
            f" {list(SENSOR_QUANTITY)}"
        ) from None
    return f"{sensor.name}.{axis}.{quantity}"


def sensor_dynamics(sensor: Sensor, *, axis: Axis) -> LinearSystem:
    """The instrument dynamics of ``sensor`` in ``axis`` (``'pitch'``, ``'yaw'``, ``'roll'``).

    Parameters
    ----------
    sensor : Sensor
        The instrument: its kind ('rate_gyro', 'attitude', 'accelerometer', 'navigation'),
        bandwidth in rad/s (None: ideal) and damping ratio.
    axis : {'pitch', 'yaw', 'roll'}
        Axis whose signal the block filters.

    Returns
    -------
    LinearSystem
        SISO, input and output both named :func:`sensor_signal`; two states
        ``{name}.{axis}.dyn.x0/x1`` (none for an ideal sensor).
    """
    signal = sensor_signal(sensor, axis)
    prefix = f"{sensor.name}.{axis}.dyn"
    if sensor.bandwidth is None:
        abcd = empty_abcd()
    else:
        w = check_positive(sensor.bandwidth, f"sensor {sensor.name!r} bandwidth", "rad/s")
        z = float(sensor.damping)
        if not z >= 0.0:
            raise ModelError(f"sensor {sensor.name!r}: damping must be ≥ 0; got {sensor.damping!r}")
        abcd = section([w * w], [1.0, 2 * z * w, w * w])
    return siso_system(abcd, input=signal, output=signal, state_prefix=prefix, name=prefix)
