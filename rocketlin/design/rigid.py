"""Rigid-body PD(+I) design: plant parameters, analytic placement and closed-form margins.

**Plant** (docs/theory/plant.md, short-period attitude dynamics with the drift neglected)::

    θ̈ = μ_α·θ + μ_c·δ,    μ_α = N_α·l_α/I,   μ_c = T_c·l_c/I,

with l_α the c.p. forward of the c.g., l_c the gimbal aft of the c.g. (thrust-weighted over the
gimballed engines that fire), I the pitch (yaw) inertia about the c.g. and N_α (N_β) the
normal-force slope; the pitch values equal :func:`rocketlin.vehicle.slice_summary`'s.

**PD placement.** With δ = −(K_P·θ + K_D·θ̇) the closed loop is
s² + μ_c·K_D·s + (μ_c·K_P − μ_α) = 0. Matching s² + 2ζω_c·s + ω_c² gives

    K_P = (ω_c² + μ_α)/μ_c,    K_D = 2ζω_c/μ_c.

**PID placement.** With the integral term K_I·∫θ the closed loop is
s³ + μ_c K_D s² + (μ_c K_P − μ_α) s + μ_c K_I = 0; matching (s² + 2ζω_c s + ω_c²)(s + ω_i):

    K_D = (2ζω_c + ω_i)/μ_c,   K_P = (ω_c² + 2ζω_c ω_i + μ_α)/μ_c,   K_I = ω_c² ω_i/μ_c.

**Closed-form margins of the rigid PD loop.** Broken at the actuator command,
L(s) = μ_c(K_D s + K_P)/(s² − μ_α). For μ_α > 0 the loop is conditionally stable:

* L(0) = −μ_c K_P/μ_α is real and negative, so the phase crossover sits at ω = 0 and the
  *aero gain margin* (gain reduction) is 20·log10(μ_c K_P/μ_α) dB; stability needs
  μ_c K_P > μ_α.
* At the gain crossover |L(jω)| = 1, i.e. with x = ω²:
  x² + (2μ_α − μ_c²K_D²)·x + μ_α² − μ_c²K_P² = 0, whose positive root is unique when
  μ_c K_P > μ_α. There ∠L = atan2(ωK_D, K_P) − 180° (the denominator −ω² − μ_α is negative),
  so PM = atan2(ω_gc K_D, K_P).

Example (docs/theory/design.md): K_P = 2μ_α/μ_c, K_D = √μ_α/μ_c gives x² + x − 3 = 0 (in units of μ_α),
ω_gc = √((√13 − 1)/2)·√μ_α = 1.1414·√μ_α, PM = atan(1.1414/2) = 29.71° and an aero gain margin
of 20·log10(2) = 6.02 dB.

References: Greensite, *Analysis and Design of Space Vehicle Flight Control Systems*, NASA
CR-820 series (1967); Garner, NASA TM X-53036 (1964); docs/theory/design.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._frozen import value_object
from ..errors import ModelError
from ..linsys import LinearSystem
from ..vehicle.model import AxisGains, TimeSlice, Vehicle
from ._results import ToDict

__all__ = [
    "RigidPlant",
    "RigidMargins",
    "rigid_plant",
    "place_pd",
    "place_pid",
    "placement_of",
    "rigid_margins",
    "rigid_loop",
]

_INERTIA_AXIS = {"pitch": 1, "yaw": 2}


@value_object
@dataclass(frozen=True)
class RigidPlant(ToDict):
    """Rigid-body parameters of one axis at one slice (SI).

    Attributes
    ----------
    mu_alpha : float
        μ_α = N_α·l_α/I, 1/s² (> 0: aerodynamically unstable).
    mu_c : float
        μ_c = T_c·l_c/I, 1/s² (> 0).
    mass : float
        Whole-vehicle mass m, kg.
    inertia : float
        I about the c.g. for the axis, kg·m².
    n_alpha : float
        N_α (N_β for yaw), N/rad.
    l_alpha : float
        c.p. forward of the c.g., m.
    l_c : float
        Gimbal aft of the c.g., m (thrust-weighted).
    thrust_gimballed : float
        T_c, N.
    axial_force : float
        F − D, N.
    velocity : float
        Airspeed V, m/s.
    axis, slice_name : str
    t : float
        Flight time, s.
    """

    mu_alpha: float
    mu_c: float
    mass: float = 1.0
    inertia: float = 1.0
    n_alpha: float = 0.0
    l_alpha: float = 0.0
    l_c: float = 1.0
    thrust_gimballed: float = 1.0
    axial_force: float = 1.0
    velocity: float = 0.0
    axis: str = "pitch"
    slice_name: str = ""
    t: float = 0.0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.mu_c) and self.mu_c > 0.0):
            raise ModelError(
                f"rigid plant {self.slice_name or ''} {self.axis}: control effectiveness μ_c must"
                f" be > 0 1/s² (gimballed thrust aft of the c.g.); got {self.mu_c!r}"
            )
        if not np.isfinite(self.mu_alpha):
            raise ModelError(f"rigid plant: μ_α must be finite (1/s²); got {self.mu_alpha!r}")


@value_object
@dataclass(frozen=True)
class RigidMargins(ToDict):
    """Closed-form margins of the rigid PD loop (module docstring).

    Attributes
    ----------
    stable : bool
        μ_c K_P > μ_α and μ_c K_D > 0.
    aero_gain_margin_db : float
        Gain reduction to instability at ω = 0, dB (inf when μ_α ≤ 0).
    phase_margin_deg : float
        At the gain crossover, deg (nan if there is none).
    crossover : float
        ω_gc, rad/s (nan if there is none).
    """

    stable: bool
    aero_gain_margin_db: float
    phase_margin_deg: float
    crossover: float


def rigid_plant(vehicle: Vehicle, time_slice: TimeSlice, *, axis: str = "pitch") -> RigidPlant:
    """Rigid-body parameters of ``axis`` at ``time_slice`` (module docstring).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    time_slice : TimeSlice
        The slice.
    axis : {'pitch', 'yaw'}
        The axis.

    Raises
    ------
    ModelError
        Unknown axis, or no gimballed engine thrusting aft of the c.g.
    """
    if axis not in _INERTIA_AXIS:
        raise ModelError(f"rigid_plant: axis must be 'pitch' or 'yaw'; got {axis!r}")
    s = time_slice
    x_cg = float(s.mass.cg[0])
    inertia = float(s.mass.inertia[_INERTIA_AXIS[axis], _INERTIA_AXIS[axis]])
    gimballed = [
        (vehicle.engine(name), float(f))
        for name, f in s.thrust.items()
        if vehicle.engine(name).gimballed
    ]
    t_c = sum(f for _, f in gimballed)
    if t_c <= 0.0:
        raise ModelError(
            f"{vehicle.name} slice {s.name!r}: no gimballed engine thrusts; μ_c = 0 and the"
            " vehicle cannot be steered"
        )
    moment = sum(f * (x_cg - e.position[0]) for e, f in gimballed)
    l_c = moment / t_c
    n_alpha = float(s.aero.n_alpha if axis == "pitch" else s.aero.n_beta)
    l_alpha = float(s.aero.x_cp) - x_cg
    return RigidPlant(
        mu_alpha=n_alpha * l_alpha / inertia,
        mu_c=moment / inertia,
        mass=float(s.mass.mass),
        inertia=inertia,
        n_alpha=n_alpha,
        l_alpha=l_alpha,
        l_c=float(l_c),
        thrust_gimballed=float(t_c),
        axial_force=float(s.total_thrust - s.drag),
        velocity=float(s.velocity),
        axis=axis,
        slice_name=s.name,
        t=float(s.t),
    )


def _check_target(omega_c: float, zeta: float) -> None:
    if not (np.isfinite(omega_c) and omega_c > 0.0):
        raise ModelError(f"placement: omega_c must be > 0 rad/s; got {omega_c!r}")
    if not (np.isfinite(zeta) and zeta > 0.0):
        raise ModelError(f"placement: zeta must be > 0; got {zeta!r}")


def place_pd(plant: RigidPlant, *, omega_c: float, zeta: float) -> AxisGains:
    """PD gains placing the rigid closed loop at (ω_c rad/s, ζ): module docstring.

    Parameters
    ----------
    plant : RigidPlant
        Rigid-body parameters μ_α (1/s²) and μ_c (1/s²) of the slice and axis.
    omega_c : float
        Rigid closed-loop natural frequency, rad/s.
    zeta : float
        Rigid closed-loop damping ratio, dimensionless.
    """
    _check_target(omega_c, zeta)
    return AxisGains(
        kp=(omega_c**2 + plant.mu_alpha) / plant.mu_c, kd=2.0 * zeta * omega_c / plant.mu_c
    )


def place_pid(plant: RigidPlant, *, omega_c: float, zeta: float, omega_i: float) -> AxisGains:
    """PID gains placing the rigid closed loop at (ω_c, ζ) plus a real pole at −ω_i (rad/s).

    Parameters
    ----------
    plant : RigidPlant
        Rigid-body parameters μ_α (1/s²) and μ_c (1/s²) of the slice and axis.
    omega_c : float
        Rigid closed-loop natural frequency, rad/s.
    zeta : float
        Rigid closed-loop damping ratio, dimensionless.
    omega_i : float
        Integral pole frequency, rad/s (the closed loop gets a real pole at −ω_i).
    """
    _check_target(omega_c, zeta)
    if not (np.isfinite(omega_i) and omega_i > 0.0):
        raise ModelError(f"place_pid: omega_i must be > 0 rad/s; got {omega_i!r}")
    w, z, wi, mu = omega_c, zeta, omega_i, plant.mu_c
    return AxisGains(
        kp=(w * w + 2 * z * w * wi + plant.mu_alpha) / mu,
        kd=(2 * z * w + wi) / mu,
        ki=w * w * wi / mu,
    )


def placement_of(plant: RigidPlant, gains: AxisGains) -> tuple[float, float]:
    """(ω_c rad/s, ζ) of the rigid PD closed loop with ``gains`` (inverse of :func:`place_pd`).

    Parameters
    ----------
    plant : RigidPlant
        Rigid-body parameters μ_α (1/s²) and μ_c (1/s²) of the slice and axis.
    gains : AxisGains
        PD gains (kp rad/rad, kd s).

    Raises
    ------
    ModelError
        The gains have an integral term, or do not stabilise the rigid loop.
    """
    if gains.ki:
        raise ModelError("placement_of: PD gains expected (ki = 0)")
    w2 = plant.mu_c * gains.kp - plant.mu_alpha
    if w2 <= 0.0 or gains.kd <= 0.0:
        raise ModelError(
            f"placement_of: gains kp={gains.kp}, kd={gains.kd} do not stabilise the rigid loop"
            f" (need μ_c·kp > μ_α = {plant.mu_alpha:g} 1/s² and kd > 0)"
        )
    w = float(np.sqrt(w2))
    return w, float(plant.mu_c * gains.kd / (2.0 * w))


def rigid_margins(plant: RigidPlant, gains: AxisGains) -> RigidMargins:
    """Closed-form margins of the rigid PD loop L = μ_c(K_D s + K_P)/(s² − μ_α).

    Parameters
    ----------
    plant : RigidPlant
        Rigid-body parameters μ_α (1/s²) and μ_c (1/s²) of the slice and axis.
    gains : AxisGains
        PD gains (kp rad/rad, kd s).
    """
    if gains.ki or gains.ka:
        raise ModelError("rigid_margins: the closed form covers PD gains only (ki = ka = 0)")
    mu_a, mu_c, kp, kd = plant.mu_alpha, plant.mu_c, gains.kp, gains.kd
    stable = bool(mu_c * kp > mu_a and mu_c * kd > 0.0)
    aero = 20.0 * np.log10(mu_c * kp / mu_a) if mu_a > 0.0 and kp > 0.0 else np.inf
    b = 2.0 * mu_a - (mu_c * kd) ** 2
    c = mu_a**2 - (mu_c * kp) ** 2
    disc = b * b - 4.0 * c
    roots = []
    if disc >= 0.0:
        sq = np.sqrt(disc)
        roots = [x for x in ((-b + sq) / 2.0, (-b - sq) / 2.0) if x > 0.0]
    if not roots:
        return RigidMargins(stable, float(aero), float("nan"), float("nan"))
    w = float(np.sqrt(max(roots)))
    lv = mu_c * (kp + 1j * w * kd) / (-(w**2) - mu_a)
    pm = (180.0 + np.degrees(np.angle(lv)) + 180.0) % 360.0 - 180.0
    return RigidMargins(stable, float(aero), float(pm), w)


def rigid_loop(plant: RigidPlant, gains: AxisGains, *, name: str = "L.rigid") -> LinearSystem:
    """The rigid loop L(s) = μ_c(K_D s² + K_P s + K_I)/(s(s² − μ_α)) as a LinearSystem.

    States θ, θ̇ (and ∫θ when K_I ≠ 0); input and output ``cmd`` (1 + L = 0 convention).

    Parameters
    ----------
    plant : RigidPlant
        Rigid-body parameters μ_α (1/s²) and μ_c (1/s²) of the slice and axis.
    gains : AxisGains
        Gains kp (rad/rad), kd (s), ki (1/s).
    name : str
        Name of the system.
    """
    mu_a, mu_c = plant.mu_alpha, plant.mu_c
    if gains.ki:
        A = np.array([[0.0, 1.0, 0.0], [mu_a, 0.0, 0.0], [1.0, 0.0, 0.0]])
        B = np.array([[0.0], [mu_c], [0.0]])
        C = np.array([[gains.kp, gains.kd, gains.ki]])
        states = ("theta", "theta.dot", "theta.integral")
    else:
        A = np.array([[0.0, 1.0], [mu_a, 0.0]])
        B = np.array([[0.0], [mu_c]])
        C = np.array([[gains.kp, gains.kd]])
        states = ("theta", "theta.dot")
    return LinearSystem(A, B, C, np.zeros((1, 1)), states, ("cmd",), ("cmd",), name=name)
