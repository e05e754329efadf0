"""The frozen vehicle data model: everything in SI units and rocketlin's body frame.

Body frame: right-handed, x forward along the vehicle axis, origin at the vehicle's declared
reference point (positions are "stations" measured along x from it). Pitch plane is x–z
(rotation about y), yaw plane is x–y (rotation about z); see :mod:`rocketlin.frames`.

Units (SI throughout): lengths m, masses kg, inertias kg·m², forces N, pressures Pa, angles rad,
frequencies rad/s, times s. Mass-normalised mode shapes (ΦᵀMΦ = I in SI): translations 1/√kg,
rotations rad/(m·√kg); modal coordinates in m·√kg.

Mass properties of a :class:`TimeSlice` are those of the **whole vehicle** at that time (body,
engines, all propellant, slosh masses included), the figures a trajectory group delivers. Which
of those masses the FEM modes contain is declared by :class:`FEMBody` (Barrows & Orr 2021, ch. 2:
integrated body = slosh masses and engines locked into the FEM; reduced body = removed from it).
The plant builder derives reduced-body properties from these totals when it needs them.

All arrays are read-only copies; all containers are tuples or read-only mappings.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal, get_args

import numpy as np

from .._frozen import frozen_array, frozen_mapping, value_object
from ..errors import VehicleDataError
from ..frames import Frame

__all__ = [
    "ACTUATOR_MODELS",
    "DOF_NAMES",
    "FEMBody",
    "Station",
    "Engine",
    "SloshTank",
    "Sensor",
    "ActuatorSpec",
    "FilterSpec",
    "AntiAliasFilter",
    "CrossoverFloor",
    "TimeDomainLimits",
    "AxisGains",
    "GainSchedule",
    "ControllerSpec",
    "Criteria",
    "MassProperties",
    "Aero",
    "SloshState",
    "ModeSet",
    "rigid_modes",
    "TimeSlice",
    "Vehicle",
]

DOF_NAMES = ("tx", "ty", "tz", "rx", "ry", "rz")
"""Order of the 6 degrees of freedom in every mode-shape array."""

SensorKind = Literal["rate_gyro", "attitude", "accelerometer", "navigation"]
SloshModel = Literal["spring", "pendulum"]
ActuatorModel = Literal["ideal", "first_order", "second_order", "third_order", "hydraulic"]
ACTUATOR_MODELS: tuple[str, ...] = get_args(ActuatorModel)
"""Every actuator model a vehicle file may name (``actuator.model``)."""
FilterKind = Literal["lowpass2", "butterworth", "notch", "leadlag", "tf", "discrete"]
SamplingModel = Literal["half_period", "exact", "continuous"]


@value_object
@dataclass(frozen=True)
class FEMBody:
    """Which masses the structural model (and so its modes) contains.

    Parameters
    ----------
    includes_slosh : bool
        True when the slosh masses are locked into the FEM (integrated body for slosh).
    includes_engines : bool
        True when the gimballed engines are locked into the FEM (integrated body for engines).
    """

    includes_slosh: bool
    includes_engines: bool

    @property
    def kind(self) -> Literal["integrated", "reduced", "mixed"]:
        """``'integrated'`` (both in), ``'reduced'`` (both out) or ``'mixed'``."""
        if self.includes_slosh and self.includes_engines:
            return "integrated"
        if not self.includes_slosh and not self.includes_engines:
            return "reduced"
        return "mixed"


@value_object
@dataclass(frozen=True)
class Station:
    """A named point of the vehicle. ``position``: (3,) m, body frame.

    Parameters
    ----------
    name : str
        Station name.
    position : ndarray, shape (3,)
        Position, m, body frame.
    """

    name: str
    position: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", frozen_array(self.position))

    @property
    def x(self) -> float:
        """Axial station, m (positive forward of the reference)."""
        return float(self.position[0])


@value_object
@dataclass(frozen=True)
class Engine:
    """A rocket engine; thrust is per slice (:attr:`TimeSlice.thrust`).

    Parameters
    ----------
    name : str
    station : str
        Name of the gimbal station.
    position : ndarray, shape (3,)
        Gimbal point, m, body frame.
    mass : float
        Moving (gimballed) mass m_e, kg.
    cg_offset : float
        l_e, distance of the engine c.g. aft of the gimbal, m.
    inertia_gimbal : float
        I_eg, moment of inertia of the moving mass about the gimbal (pitch/yaw axes), kg·m².
    gimballed : bool
        False for fixed engines: they thrust but do not steer.
    max_deflection : float
        Gimbal travel limit, rad.
    """

    name: str
    station: str
    position: np.ndarray
    mass: float
    cg_offset: float
    inertia_gimbal: float
    gimballed: bool = True
    max_deflection: float = np.deg2rad(8.0)

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", frozen_array(self.position))

    @property
    def first_moment(self) -> float:
        """S_e = m_e·l_e, kg·m."""
        return self.mass * self.cg_offset


@value_object
@dataclass(frozen=True)
class SloshTank:
    """A propellant tank with a sloshing mode; per-slice values are in :class:`SloshState`.

    ``model`` selects the spring-mass or the pendulum representation; ``position`` (3,) m is the
    tank station (default location of the slosh mass).

    Parameters
    ----------
    name : str
        Tank name (``slosh.<name>`` in state names).
    station : str
        Station of the tank.
    position : ndarray, shape (3,)
        Tank position, m, body frame.
    model : {'spring', 'pendulum'}
        Mechanical analogue of the slosh mode.
    propellant : str
        Propellant name (for reports).
    """

    name: str
    station: str
    position: np.ndarray
    model: SloshModel = "spring"
    propellant: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", frozen_array(self.position))


@value_object
@dataclass(frozen=True)
class Sensor:
    """A motion sensor at a station (noise-free; dynamics are blocks, see ``rocketlin.blocks``).

    ``kind``: ``'rate_gyro'`` (angular rate), ``'attitude'`` (IMU attitude),
    ``'accelerometer'`` (lateral specific force) or ``'navigation'`` (the navigation solution's
    lateral position and velocity of the sensor point, for drift feedback). ``position`` (3,) m,
    body frame.

    Parameters
    ----------
    name : str
        Sensor name (prefix of its signals).
    kind : {'rate_gyro', 'attitude', 'accelerometer', 'navigation'}
        What it measures.
    station : str
        Station it is mounted at.
    position : ndarray, shape (3,)
        Its position, m, body frame.
    bandwidth : float or None
        Natural frequency of its second-order dynamics, rad/s (None: ideal).
    damping : float
        Damping ratio of those dynamics, dimensionless.
    """

    name: str
    kind: SensorKind
    station: str
    position: np.ndarray
    bandwidth: float | None = None
    damping: float = 0.7

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", frozen_array(self.position))


@value_object
@dataclass(frozen=True)
class ActuatorSpec:
    """TVC actuator description (all engines alike).

    Parameters
    ----------
    model : {"ideal", "first_order", "second_order", "third_order", "hydraulic"}
        ``'ideal'``: δ = command (massless engines only: no tail-wags-dog).
    bandwidth : float
        ω_a, rad/s (first order: 1/τ; second order: natural frequency).
    damping : float
        ζ_a of the second-order part.
    pole : float or None
        Extra real pole of the third-order model, rad/s.
    rate_limit, position_limit : float or None
        rad/s and rad, for describing-function gain reduction.
    hydraulic : Mapping[str, float]
        Parameters of the hydraulic model (SI), e.g. ``servo_bandwidth`` rad/s,
        ``oil_stiffness``, ``rod_stiffness``, ``backup_stiffness`` N·m/rad, ``loop_gain`` 1/s,
        ``load_feedback`` rad/(N·m).
    """

    model: ActuatorModel = "second_order"
    bandwidth: float = 60.0
    damping: float = 0.6
    pole: float | None = None
    rate_limit: float | None = None
    position_limit: float | None = None
    hydraulic: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "hydraulic", frozen_mapping(self.hydraulic))


@value_object
@dataclass(frozen=True)
class FilterSpec:
    """A filter in a controller path.

    ``kind`` selects the family; ``params`` holds its SI parameters: ``lowpass2`` (omega rad/s,
    zeta), ``butterworth`` (omega, order), ``notch`` (omega, zeta_num, zeta_den), ``leadlag``
    (omega_zero, omega_pole), ``tf`` (num, den: coefficient lists in s, highest power first) or
    ``discrete`` (num, den: coefficients in z, highest power first, at the flight computer's
    ``sample_rate``, as flown). ``path`` says where it acts: ``'rate'``, ``'attitude'``, ``'command'`` (after summing) or
    ``'accel'``.

    Parameters
    ----------
    kind : {'lowpass2', 'butterworth', 'notch', 'leadlag', 'tf', 'discrete'}
        The filter family.
    params : Mapping[str, object]
        Its SI parameters (frequencies rad/s; damping ratios dimensionless), each a number
        or a table scheduled against flight time.
    path : {'rate', 'attitude', 'command', 'accel'}
        Where the filter acts.
    name : str
        Name of the filter ('' : its kind).
    """

    kind: FilterKind
    params: Mapping[str, object]
    path: Literal["rate", "attitude", "command", "accel"] = "command"
    name: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "params", frozen_mapping(self.params))


@value_object
@dataclass(frozen=True)
class AntiAliasFilter:
    """An analog anti-aliasing filter on sensor signals, before the flight computer's sampler.

    Attributes
    ----------
    filter : FilterSpec
        A continuous filter (its ``path`` is not used).
    sensors : tuple of str
        The sensors it filters (empty: every sensor the law reads).
    """

    filter: FilterSpec
    sensors: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "sensors", tuple(self.sensors))


@value_object
@dataclass(frozen=True)
class AxisGains:
    """Gains of one control axis (law in :mod:`rocketlin.blocks.control_law`), SI.

    δ = −(kp·θ + kd·θ̇ + ki·∫θ dt + ka·a + kv·∫a dt + kpos·z_n + kvel·ż_n), with θ, θ̇ the
    measured attitude and rate, a the accelerometer's lateral specific force and z_n, ż_n the
    navigation's lateral position and velocity of its sensor point (pitch: along −z body, "up"
    in the pitch plane; yaw: along +y).

    Parameters
    ----------
    kp : float
        rad/rad.
    kd : float
        rad/(rad/s), i.e. s.
    ki : float
        rad/(rad·s), i.e. 1/s.
    ka : float
        rad/(m/s²), load relief.
    kv : float
        rad/(m/s) on the integrated accelerometer signal (drift, Garner 1964).
    kpos : float
        rad/m on the navigation lateral position (drift feedback).
    kvel : float
        rad/(m/s) on the navigation lateral velocity (drift feedback).
    """

    kp: float = 0.0
    kd: float = 0.0
    ki: float = 0.0
    ka: float = 0.0
    kv: float = 0.0
    kpos: float = 0.0
    kvel: float = 0.0


@value_object
@dataclass(frozen=True)
class GainSchedule:
    """Gains against flight time. ``times`` (n,) s; ``gains[axis][name]`` (n,) values.

    Parameters
    ----------
    times : ndarray, shape (n,)
        Breakpoint times, s, increasing.
    gains : Mapping[str, Mapping[str, ndarray]]
        Per axis, per gain name (kp rad/rad, kd s, ki 1/s, ka rad per m/s², kv rad per m/s,
        kpos rad/m, kvel rad per m/s), values at ``times``, shape (n,).
    interpolation : {'linear', 'pchip'}
        Interpolation between breakpoints.
    """

    times: np.ndarray
    gains: Mapping[str, Mapping[str, np.ndarray]]
    interpolation: Literal["linear", "pchip"] = "linear"

    def __post_init__(self) -> None:
        object.__setattr__(self, "times", frozen_array(self.times))
        object.__setattr__(
            self,
            "gains",
            frozen_mapping(
                {
                    a: frozen_mapping({k: frozen_array(v) for k, v in g.items()})
                    for a, g in self.gains.items()
                }
            ),
        )


@value_object
@dataclass(frozen=True)
class ControllerSpec:
    """The flight control law as declared in the vehicle file.

    Parameters
    ----------
    axes : Mapping[str, AxisGains]
        Fixed gains per axis (``'pitch'``, ``'yaw'``, ``'roll'``); a schedule overrides them.
    rate_blend : Mapping[str, float]
        Rate-gyro name → blending weight (weights sum to 1).
    attitude_sensor : str
        Name of the IMU (attitude) sensor.
    accelerometer : str or None
        Name of the accelerometer used for load relief (ka) and its integral (kv).
    navigation : str or None
        Name of the navigation sensor whose lateral position and velocity feed kpos and kvel.
    filters : tuple of FilterSpec
    delay : float
        Transport delay of the loop, s.
    sample_rate : float or None
        Flight computer rate, Hz (None: continuous design).
    sampling : {"half_period", "exact", "continuous"}
        How the loop models the flight computer (:func:`rocketlin.loops.tvc_loop`): the hold's
        average delay T/2 (default), the exact sampled-data loop in z, or no sampler.
    computation_delay : float
        Read-to-write latency of the flight computer, s (≥ 0; often a fraction of a frame).
    discretisation : {"tustin_prewarp", "tustin"}
        How the law's continuous filters are realised in the exact model: bilinear map with each
        filter prewarped at its characteristic frequency, or the plain bilinear map.
    anti_aliasing : tuple of AntiAliasFilter
        Analog filters on sensor signals before the sampler (in every sampling model).
    attitude_sample_rate : float or None
        Rate of a slower attitude (and accelerometer) path, Hz, when the law is multi-rate.
    schedule : GainSchedule or None
    mixing : ndarray or None
        (2·n_engines, n_axes) map from axis commands to engine deflections (δ_p, δ_y per engine,
        engines in vehicle order); None lets the plant builder derive it from geometry.
    """

    axes: Mapping[str, AxisGains] = field(default_factory=dict)
    rate_blend: Mapping[str, float] = field(default_factory=dict)
    attitude_sensor: str = ""
    accelerometer: str | None = None
    navigation: str | None = None
    filters: tuple[FilterSpec, ...] = ()
    delay: float = 0.0
    sample_rate: float | None = None
    schedule: GainSchedule | None = None
    mixing: np.ndarray | None = None
    sampling: SamplingModel = "half_period"
    computation_delay: float = 0.0
    discretisation: Literal["tustin_prewarp", "tustin"] = "tustin_prewarp"
    anti_aliasing: tuple[AntiAliasFilter, ...] = ()
    attitude_sample_rate: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "axes", frozen_mapping(self.axes))
        object.__setattr__(self, "rate_blend", frozen_mapping(self.rate_blend))
        object.__setattr__(self, "filters", tuple(self.filters))
        object.__setattr__(self, "anti_aliasing", tuple(self.anti_aliasing))
        if self.mixing is not None:
            object.__setattr__(self, "mixing", frozen_array(self.mixing))


@value_object
@dataclass(frozen=True)
class CrossoverFloor:
    """Minimum rigid gain-crossover frequency over one flight phase.

    Attributes
    ----------
    start, end : float
        Flight-time window of the phase, s (both ends included).
    omega : float
        Lowest acceptable rigid-body gain crossover of the attitude loop, rad/s.
    label : str
        Name of the phase (e.g. ``'tower clearance'``).
    """

    start: float
    end: float
    omega: float
    label: str = ""


@value_object
@dataclass(frozen=True)
class TimeDomainLimits:
    """Optional limits judged in the wind/gust simulation (:mod:`rocketlin.simulation`).

    Attributes
    ----------
    qbar_alpha : float or None
        Peak |q̄·α|, Pa·rad (the aerodynamic load indicator).
    drift_rate : float or None
        Peak lateral (drift) velocity, m/s.
    drift : float or None
        Peak lateral displacement (the drift velocity integrated over the run), m.
    gimbal_angle : float or None
        Peak engine deflection |δ|, rad.
    gimbal_rate : float or None
        Peak engine deflection rate |δ̇|, rad/s.
    """

    qbar_alpha: float | None = None
    drift_rate: float | None = None
    drift: float | None = None
    gimbal_angle: float | None = None
    gimbal_rate: float | None = None

    @property
    def active(self) -> dict[str, float]:
        """The limits that are set, name → value (SI)."""
        return {k: float(v) for k, v in self.__dict__.items() if v is not None}


@value_object
@dataclass(frozen=True)
class Criteria:
    """Stability-margin requirements (nominal by default; dispersed values separately).

    Gain margins in dB, phase margins in degrees, delay margin in s. Flex and slosh
    gain-stabilised modes must peak at or below ``-flex_gain_margin_db``.
    ``bending_frequency_uncertainty`` and ``slosh_frequency_uncertainty`` are relative (e.g. 0.1
    for ±10 %): each mode's margin is then judged at its worst case over that frequency interval.
    ``min_crossover`` gives the lowest acceptable rigid crossover (rad/s) per flight phase
    (:meth:`min_crossover_at`), ``time_domain`` optional limits of the wind/gust simulation.

    Parameters
    ----------
    rigid_gain_margin_db : float
        Required gain increase at the rigid phase crossover above the crossover, dB.
    aero_gain_margin_db : float
        Required gain reduction at the aero (low-frequency) phase crossover, dB.
    phase_margin_deg : float
        Required rigid phase margin, deg.
    flex_gain_margin_db : float
        Gain-stabilised bending modes must peak at or below −this, dB.
    flex_phase_margin_deg : float
        Required phase margin of phase-stabilised bending modes, deg.
    slosh_gain_margin_db : float
        Gain-stabilised slosh modes must peak at or below −this, dB.
    slosh_phase_margin_deg : float
        Required phase margin of phase-stabilised slosh modes, deg.
    delay_margin_s : float
        Required delay margin, s (0: not judged).
    disk_margin_db : float
        Required disk gain margin, dB (0: not judged).
    dispersed_gain_margin_db : float
        Gain margins required of dispersed cases, dB.
    dispersed_phase_margin_deg : float
        Phase margins required of dispersed cases, deg.
    bending_frequency_uncertainty : float
        Relative bending-frequency uncertainty (fraction, e.g. 0.1 for ±10 %).
    slosh_frequency_uncertainty : float
        Relative slosh-frequency uncertainty (fraction).
    min_crossover : tuple of CrossoverFloor
        Lowest acceptable rigid crossover (rad/s) per flight phase.
    time_domain : TimeDomainLimits
        Limits of the wind/gust simulation.
    """

    rigid_gain_margin_db: float = 6.0
    aero_gain_margin_db: float = 6.0
    phase_margin_deg: float = 30.0
    flex_gain_margin_db: float = 6.0
    flex_phase_margin_deg: float = 30.0
    slosh_gain_margin_db: float = 6.0
    slosh_phase_margin_deg: float = 30.0
    delay_margin_s: float = 0.0
    disk_margin_db: float = 0.0
    dispersed_gain_margin_db: float = 3.0
    dispersed_phase_margin_deg: float = 20.0
    bending_frequency_uncertainty: float = 0.0
    slosh_frequency_uncertainty: float = 0.0
    min_crossover: tuple[CrossoverFloor, ...] = ()
    time_domain: TimeDomainLimits = field(default_factory=TimeDomainLimits)

    def __post_init__(self) -> None:
        object.__setattr__(self, "min_crossover", tuple(self.min_crossover))

    def min_crossover_at(self, t: float) -> float:
        """Required rigid crossover at flight time ``t`` (s), rad/s: the largest floor of the
        phases containing ``t`` (0 when none does)."""
        return max(
            (f.omega for f in self.min_crossover if f.start - 1e-9 <= t <= f.end + 1e-9),
            default=0.0,
        )

    def crossover_floor_steps(self) -> tuple[float, ...]:
        """Flight times (s), sorted, at which :meth:`min_crossover_at` changes value.

        A phase boundary where the floor is the same on both sides (adjacent phases with
        equal ``omega``) is no step and is left out. At a step both phases contain the time,
        so the floor there is the larger one: a loop checked at the step meets both sides.
        """
        edges = sorted({float(t) for f in self.min_crossover for t in (f.start, f.end)})
        out = []
        for t in edges:
            eps = 1e-6 * max(1.0, abs(t))
            before, at, after = (self.min_crossover_at(t - eps), self.min_crossover_at(t),
                                 self.min_crossover_at(t + eps))  # fmt: skip
            if before != at or after != at:
                out.append(t)
        return tuple(out)


@value_object
@dataclass(frozen=True)
class MassProperties:
    """Whole-vehicle mass properties. mass kg; cg (3,) m body frame; inertia (3,3) kg·m² about cg.

    ``planar`` marks data that give only the pitch and yaw moments of inertia (I_yy, I_zz):
    the tensor is then ``diag(I_yy + I_zz, I_yy, I_zz)``, whose xx entry is a placeholder that
    keeps it the tensor of a possible body (no planar build reads it), and roll or three-axis
    models are refused (:func:`rocketlin.plant.build_plant`).

    Parameters
    ----------
    mass : float
        Mass, kg.
    cg : ndarray, shape (3,)
        Centre of gravity, m, body frame.
    inertia : ndarray, shape (3, 3)
        Inertia tensor about the c.g., kg·m², body axes.
    planar : bool
        Only I_yy and I_zz are given (see above).
    """

    mass: float
    cg: np.ndarray
    inertia: np.ndarray
    planar: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "cg", frozen_array(self.cg))
        object.__setattr__(self, "inertia", frozen_array(self.inertia))


@value_object
@dataclass(frozen=True)
class Aero:
    """Linear aerodynamics at a slice.

    Parameters
    ----------
    n_alpha : float
        N_α = q̄·S·C_Nα, normal-force slope, N/rad (pitch; yaw uses ``n_beta``).
    x_cp : float
        Centre-of-pressure station, m (body x).
    n_beta : float
        Side-force slope for the yaw plane, N/rad (axisymmetric vehicles: equal to n_alpha).
    cn_alpha, ref_area : float or None
        C_Nα (1/rad) and S (m²) when the file gave them.
    """

    n_alpha: float
    x_cp: float
    n_beta: float
    cn_alpha: float | None = None
    ref_area: float | None = None


@value_object
@dataclass(frozen=True)
class SloshState:
    """The sloshing propellant of one tank at one slice.

    Parameters
    ----------
    tank : str
    mass : float
        Slosh mass m_s, kg.
    position : ndarray, shape (3,)
        Location of the slosh mass (spring model) = pendulum bob at rest, m, body frame.
    frequency : float
        ω_s, rad/s, at this slice's axial acceleration.
    damping : float
        ζ_s (fraction of critical).
    pendulum_length : float
        L_p = a_x/ω_s², m (the hinge is L_p forward of ``position``).
    """

    tank: str
    mass: float
    position: np.ndarray
    frequency: float
    damping: float
    pendulum_length: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", frozen_array(self.position))

    @property
    def hinge(self) -> np.ndarray:
        """Pendulum hinge point, m, body frame (``pendulum_length`` forward of the bob)."""
        return frozen_array(self.position + np.array([self.pendulum_length, 0.0, 0.0]))


@value_object
@dataclass(frozen=True)
class ModeSet:
    """Free-free structural modes sampled at the vehicle's named stations.

    Parameters
    ----------
    frequencies : ndarray, shape (n_modes,)
        ω_i, rad/s, ascending not required.
    damping : ndarray, shape (n_modes,)
        ζ_i.
    stations : tuple of str, length n_stations
    shapes : ndarray, shape (n_stations, 6, n_modes)
        Mass-normalised shapes in the body frame, DOFs :data:`DOF_NAMES`: translations 1/√kg,
        rotations rad/(m·√kg).
    labels : tuple of str, length n_modes
        Names used for model states (e.g. ``'bend1'``).
    body : FEMBody
        Which masses the FEM that produced the modes contains.
    source : str
        File the modes came from (for messages).
    kinds : tuple of str, length n_modes, optional
        What each mode is: ``'bending'`` (structural) or ``'slosh:<tank>'`` for a
        *hydroelastic* FEM mode whose motion is dominated by the propellant of tank ``<tank>``
        (a "hydrodynamic model in the FEM", Barrows & Orr 2021): such a mode *is* that tank's
        slosh representation, so the slice must not also carry a separate
        :class:`SloshState` for the tank. Empty (the default) means every mode is ``'bending'``.
    """

    frequencies: np.ndarray
    damping: np.ndarray
    stations: tuple[str, ...]
    shapes: np.ndarray
    labels: tuple[str, ...]
    body: FEMBody
    source: str = ""
    kinds: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "frequencies", frozen_array(self.frequencies))
        object.__setattr__(self, "damping", frozen_array(self.damping))
        object.__setattr__(self, "shapes", frozen_array(self.shapes))
        object.__setattr__(self, "stations", tuple(self.stations))
        object.__setattr__(self, "labels", tuple(self.labels))
        n = self.frequencies.shape[0]
        if self.frequencies.ndim != 1 or self.damping.shape != (n,):
            raise VehicleDataError(
                f"{self.source}: mode frequencies and damping must both have shape (n_modes,);"
                f" got {self.frequencies.shape} and {self.damping.shape}"
            )
        if self.shapes.shape != (len(self.stations), 6, n):
            raise VehicleDataError(
                f"{self.source}: mode shapes must have shape (n_stations={len(self.stations)}, 6,"
                f" n_modes={n}); got {self.shapes.shape}"
            )
        if len(self.labels) != n or len(set(self.labels)) != n:
            raise VehicleDataError(
                f"{self.source}: need {n} distinct mode labels, got {self.labels}"
            )
        kinds = tuple(str(k) for k in self.kinds) or ("bending",) * n
        if len(kinds) != n or any(not _valid_mode_kind(k) for k in kinds):
            raise VehicleDataError(
                f"{self.source}: mode kinds must be {n} entries, each 'bending' or"
                f" 'slosh:<tank>'; got {self.kinds!r}"
            )
        object.__setattr__(self, "kinds", kinds)

    def __repr__(self) -> str:
        shown = ", ".join(
            f"{lab} {w:.4g} rad/s"
            for lab, w in zip(self.labels[:4], self.frequencies[:4], strict=True)
        )
        more = ", …" if self.count > 4 else ""
        return f"ModeSet({self.count} modes at {len(self.stations)} stations: {shown}{more})"

    def _html_rows(self):
        rows = [
            (lab, kind, f"{w:.4g}", f"{w / (2 * np.pi):.4g}", f"{z:.3g}")
            for lab, kind, w, z in zip(
                self.labels, self.kinds, self.frequencies, self.damping, strict=True
            )
        ]
        where = f" — {self.count} modes at {len(self.stations)} stations"
        return where, rows, ("mode", "kind", "ω [rad/s]", "f [Hz]", "ζ")

    @property
    def count(self) -> int:
        """Number of modes."""
        return int(self.frequencies.shape[0])

    def shape(self, station: str) -> np.ndarray:
        """Shapes at ``station``: (6, n_modes) array (read-only)."""
        try:
            i = self.stations.index(station)
        except ValueError:
            raise VehicleDataError(
                f"{self.source}: no mode shapes at station {station!r}; have {list(self.stations)}"
            ) from None
        return self.shapes[i]

    def select(self, indices: np.ndarray | list[int]) -> ModeSet:
        """A new ModeSet keeping only the modes at ``indices`` (in that order)."""
        idx = np.asarray(indices, dtype=int)
        return ModeSet(
            frequencies=self.frequencies[idx],
            damping=self.damping[idx],
            stations=self.stations,
            shapes=self.shapes[:, :, idx],
            labels=tuple(self.labels[i] for i in idx),
            body=self.body,
            source=self.source,
            kinds=tuple(self.kinds[i] for i in idx),
        )

    @property
    def hydroelastic(self) -> Mapping[str, tuple[str, ...]]:
        """Tank name → labels of the hydroelastic (``'slosh:<tank>'``) modes of that tank."""
        out: dict[str, list[str]] = {}
        for label, kind in zip(self.labels, self.kinds, strict=True):
            if kind.startswith("slosh:"):
                out.setdefault(kind.removeprefix("slosh:"), []).append(label)
        return frozen_mapping({k: tuple(v) for k, v in out.items()})


def rigid_modes(body: FEMBody, source: str = "") -> ModeSet:
    """An empty :class:`ModeSet` (no bending modes): the modes of a rigid-only slice.

    Parameters
    ----------
    body : FEMBody
        The vehicle's declaration of which masses its FEM contains (kept for consistency).
    source : str
        Where the slice was given (for messages).
    """
    return ModeSet(
        frequencies=np.zeros(0),
        damping=np.zeros(0),
        stations=(),
        shapes=np.zeros((0, 6, 0)),
        labels=(),
        body=body,
        source=source,
    )


@value_object
@dataclass(frozen=True)
class TimeSlice:
    """The vehicle frozen at one flight time.

    Parameters
    ----------
    t : float
        Flight time, s.
    mach : float
        Mach number, dimensionless.
    qbar : float
        Dynamic pressure, Pa.
    velocity : float
        Airspeed, m/s.
    mass : MassProperties
        Whole-vehicle mass properties.
    thrust : Mapping[str, float]
        Thrust per engine name, N.
    drag : float
        Axial aerodynamic force, N.
    aero : Aero
    slosh : tuple of SloshState
    modes : ModeSet
        Bending modes (none for a rigid-only slice).
    label : str
        Name of the slice (e.g. ``'max-q'``).
    form : {"physical", "coefficients"}
        How the file gave the slice; ``coefficients`` holds the values given in coefficient form
        (SI: ``mass`` kg, ``mu_alpha``/``mu_c`` 1/s², ``z_alpha``/``z_c``/``a_x`` m/s², ``l_c`` m).
    coefficients : Mapping[str, float]
        Values given in coefficient form, SI (empty for the physical form).
    """

    t: float
    mach: float
    qbar: float
    velocity: float
    mass: MassProperties
    thrust: Mapping[str, float]
    drag: float
    aero: Aero
    slosh: tuple[SloshState, ...]
    modes: ModeSet
    label: str = ""
    form: Literal["physical", "coefficients"] = "physical"
    coefficients: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "thrust", frozen_mapping(self.thrust))
        object.__setattr__(self, "slosh", tuple(self.slosh))
        object.__setattr__(self, "coefficients", frozen_mapping(self.coefficients))

    @property
    def total_thrust(self) -> float:
        """F = Σ thrust, N."""
        return float(sum(self.thrust.values()))

    @property
    def axial_acceleration(self) -> float:
        """a_x = (F − D)/m, m/s²."""
        return (self.total_thrust - self.drag) / self.mass.mass

    @property
    def name(self) -> str:
        """The label, or ``'t=<t>s'`` when there is none."""
        return self.label or f"t={self.t:g}s"


@value_object
@dataclass(frozen=True)
class Vehicle:
    """A launch vehicle: configuration plus its time slices (SI, body frame).

    ``units`` and ``frame`` record how the source file was written (for writing it back);
    ``notes`` are the loader's remarks on defaults it applied and simplifications the data imply
    (printed by ``rocketlin validate``; not part of equality).

    Parameters
    ----------
    name : str
        Vehicle name.
    description : str
        Free text.
    stations : Mapping[str, Station]
        Named points (positions in m, body frame).
    engines : tuple of Engine
        The engines (positions m; gimbal limits rad).
    tanks : tuple of SloshTank
        Tanks with a slosh mode.
    sensors : tuple of Sensor
        Motion sensors.
    actuator : ActuatorSpec
        The TVC actuator (bandwidth rad/s, limits rad, rad/s).
    controller : ControllerSpec
        Gains, schedule, filters and sampling (Hz) of the flight control law.
    criteria : Criteria
        Margin requirements (dB, deg, s).
    fem_body : FEMBody
        Which masses the FEM modes include.
    slices : tuple of TimeSlice
        The vehicle frozen at each flight time, in time order.
    source : str
        The file it was read from (for messages).
    units : str
        Unit system of the source file (a :data:`rocketlin.units.UNIT_SYSTEMS` key).
    frame : Frame
        Axis convention of the source file.
    notes : tuple of str
        Loader remarks (not part of equality).
    """

    name: str
    description: str
    stations: Mapping[str, Station]
    engines: tuple[Engine, ...]
    tanks: tuple[SloshTank, ...]
    sensors: tuple[Sensor, ...]
    actuator: ActuatorSpec
    controller: ControllerSpec
    criteria: Criteria
    fem_body: FEMBody
    slices: tuple[TimeSlice, ...]
    source: str = ""
    units: str = "SI"
    frame: Frame = field(default_factory=Frame)
    notes: tuple[str, ...] = field(default=(), compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "stations", frozen_mapping(self.stations))
        for name in ("engines", "tanks", "sensors", "slices"):
            object.__setattr__(self, name, tuple(getattr(self, name)))

    def __repr__(self) -> str:
        times = [s.t for s in self.slices]
        span = f", t = {min(times):g}…{max(times):g} s" if times else ""
        return (
            f"Vehicle({self.name!r}: {_count(self.engines, 'engine')}, "
            f"{_count(self.tanks, 'tank')}, {_count(self.sensors, 'sensor')}, "
            f"{_count(self.slices, 'slice')}{span}"
            f"{', from ' + self.source if self.source else ''})"
        )

    def _html_rows(self):
        rows = [
            (
                s.name,
                f"{s.t:g}",
                f"{s.mach:.3g}",
                f"{s.qbar:.4g}",
                f"{s.mass.mass:.4g}",
                str(s.modes.count),
                str(len(s.slosh)),
            )  # fmt: skip
            for s in self.slices
        ]
        header = ("slice", "t [s]", "Mach", "q̄ [Pa]", "mass [kg]", "modes", "slosh")
        where = f" — {_count(self.engines, 'engine')}, {_count(self.slices, 'slice')}"
        return where, rows, header

    def engine(self, name: str) -> Engine:
        """The engine called ``name``."""
        return _by_name(self.engines, name, "engine", self.source)

    def tank(self, name: str) -> SloshTank:
        """The slosh tank called ``name``."""
        return _by_name(self.tanks, name, "tank", self.source)

    def sensor(self, name: str) -> Sensor:
        """The sensor called ``name``."""
        return _by_name(self.sensors, name, "sensor", self.source)

    def slice_at(self, t: float, *, atol: float = 1e-9) -> TimeSlice:
        """The slice at flight time ``t`` (s); no interpolation."""
        for s in self.slices:
            if abs(s.t - t) <= atol:
                return s
        raise VehicleDataError(
            f"{self.source}: no slice at t = {t:g} s; slices at {[s.t for s in self.slices]} s"
        )

    @property
    def times(self) -> np.ndarray:
        """Flight times of the slices, s, shape (n_slices,)."""
        return frozen_array([s.t for s in self.slices])


def _valid_mode_kind(kind: str) -> bool:
    return kind == "bending" or (kind.startswith("slosh:") and len(kind) > len("slosh:"))


def _count(items, noun: str) -> str:
    return f"{len(items)} {noun}{'' if len(items) == 1 else 's'}"


def _by_name(items, name, what, source):
    for item in items:
        if item.name == name:
            return item
    raise VehicleDataError(f"{source}: no {what} called {name!r}; have {[i.name for i in items]}")
