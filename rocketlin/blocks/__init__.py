"""rocketlin.blocks: actuators, sensors, delays, sampling, filters and control laws.

Every block is a :class:`rocketlin.LinearSystem` with named signals, except the frequency
elements (:class:`ExactDelay`, :class:`ZeroOrderHold`), which the loop layer applies exactly and
which give a Padé state space on request. Signal names follow the plant's convention:
``cmd.{ch}`` → actuator → ``tvc.{ch}.delta|delta_dot|delta_ddot`` (or ``tvc.{ch}.torque``);
plant → ``{sensor}.{axis}.rate|attitude|accel`` → control law → ``cmd.{axis}``.
"""

from .actuators import (
    ACTUATOR_MODELS,
    actuator,
    first_order_actuator,
    ideal_actuator,
    second_order_actuator,
    third_order_actuator,
)
from .control_law import control_law, gains_at, mixing_block, mixing_from_spec
from .delays import (
    ExactDelay,
    FrequencyElement,
    pade,
    pade_coefficients,
    pade_phase_error_bound,
    pade_valid_frequency,
)
from .describing import RATE_LIMIT_TRIANGLE_RATIO, actuator_df, rate_limit_df, saturation_df
from .filters import (
    Scheduled,
    butterworth,
    characteristic_frequency,
    filter_at,
    filter_from_spec,
    interpolate_schedule,
    lead_lag,
    lowpass2,
    notch,
    state_space_filter,
    transfer_function,
    zpk,
)
from .hydraulic import HydraulicParameters, hydraulic_actuator
from .sampling import (
    ZeroOrderHold,
    bilinear_prototype,
    discretize,
    discretize_delayed,
    prewarp_scale,
)
from .sensors import SENSOR_QUANTITY, sensor_dynamics, sensor_signal

__all__ = [
    # actuators
    "ACTUATOR_MODELS",
    "actuator",
    "ideal_actuator",
    "first_order_actuator",
    "second_order_actuator",
    "third_order_actuator",
    "HydraulicParameters",
    "hydraulic_actuator",
    "saturation_df",
    "rate_limit_df",
    "actuator_df",
    "RATE_LIMIT_TRIANGLE_RATIO",
    # delays and sampling
    "FrequencyElement",
    "ExactDelay",
    "pade",
    "pade_coefficients",
    "pade_phase_error_bound",
    "pade_valid_frequency",
    "ZeroOrderHold",
    "discretize",
    "discretize_delayed",
    "bilinear_prototype",
    "prewarp_scale",
    # sensors
    "SENSOR_QUANTITY",
    "sensor_signal",
    "sensor_dynamics",
    # filters
    "Scheduled",
    "interpolate_schedule",
    "lowpass2",
    "butterworth",
    "notch",
    "lead_lag",
    "transfer_function",
    "zpk",
    "state_space_filter",
    "filter_at",
    "filter_from_spec",
    "characteristic_frequency",
    # control law
    "gains_at",
    "control_law",
    "mixing_block",
    "mixing_from_spec",
]
