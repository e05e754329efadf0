"""Drift-minimum and load-relief laws: attitude plus accelerometer feedback in a steady wind.

**Model** (rigid pitch plane, docs/theory/plant.md conventions: δ > 0 gives the nose-up moment
+T_c l_c δ and the lateral force −T_c δ; the engine's inertial terms vanish in a steady state)::

    m z̈ = (F − D)·θ + N_α·α − T_c·δ
    I θ̈ = N_α l_α·α + T_c l_c·δ
    α   = θ − ż/V + α_w

An accelerometer at the c.g. measures the lateral specific force (thrust along the body axis
gives none): a_m = (N_α α − T_c δ)/m, i.e. z̈ − a_x θ with a_x = (F − D)/m. Away from the c.g.
it adds x_a θ̈ and bending terms, which vanish in a steady state, so the conditions below hold for
any accelerometer station. The law is δ = −(K_P θ + K_D θ̇ + K_A a_m) (:mod:`rocketlin.blocks.
control_law`).

**Quasi-steady state** (θ̇ = θ̈ = 0, on the time scale of the attitude loop, before the drift
velocity ż builds up). The moment balance gives δ = −(μ_α/μ_c)·α; then
a_m = a_α·α with a_α = N_α(l_c + l_α)/(m l_c), and the law gives
θ = (μ_α/μ_c − K_A a_α)·α/K_P. Hence

    z̈ = a_x θ + a_m = [a_x(μ_α/μ_c − K_A a_α)/K_P + a_α]·α,
    α/α_w = K_P/(K_P − μ_α/μ_c + K_A a_α)        (with ż = 0).

* **Drift minimum** (Hoelker's principle; Garner, NASA TM X-53036, 1964; Greensite, NASA
  CR-820 series, 1967): no lateral acceleration in a steady wind, z̈ = 0, so the drift velocity
  does not grow — the closed-loop drift pole sits at s = 0:

      K_A = μ_α/(μ_c a_α) + K_P/a_x = m l_α/(T_c (l_c + l_α)) + K_P/a_x,

  which also relieves the load: α/α_w = a_x/(a_x + a_α).
* **Load relief** (load minimum): reduce the angle of attack to a fraction ρ of the wind angle,
  α/α_w = ρ (ρ → 0 is the ideal load-minimum law, which needs K_A → ∞):

      K_A = [K_P(1/ρ − 1) + μ_α/μ_c]/a_α.

  ρ = 1 is the weathervane-neutral law (θ = 0: the attitude is held and α = α_w); pure attitude
  hold (K_A = 0) gives α/α_w = μ_c K_P/(μ_c K_P − μ_α) > 1 for an aero-unstable vehicle.

**Drift stability bounds the relief.** With the drift velocity ż free (no wind), a closed-loop
pole sits at s = 0 exactly when a steady drift ż ≠ 0 with z̈ = θ̇ = θ̈ = 0 exists: then
α = θ − ż/V, the moment balance gives δ = −(μ_α/μ_c)·α, the accelerometer reads
a_m = z̈ − a_x θ = −a_x θ = a_α α, and the law closes only for K_A = μ_α/(μ_c a_α) + K_P/a_x —
the drift-minimum gain. The constant coefficient of the closed-loop characteristic polynomial
therefore changes sign there: attitude hold (K_A = 0, stable) keeps the drift pole in the left
half-plane, and every K_A above the drift-minimum gain puts one real pole in the right half-plane
(a slow drift divergence; Greensite, NASA CR-820 series, 1967, discusses the same trade). Since
K_A of the load-relief rule falls with ρ, the drift-stable relief is ρ ≥ ρ_dm with

      ρ_dm = a_x/(a_x + a_α)        (the drift-minimum law's α/α_w),

and :func:`load_relief_ka` caps K_A at the drift-minimum gain unless ``drift_stable=False``.
The cap also keeps K_A finite where the aerodynamics vanish (a_α → 0 near lift-off, where the
uncapped rule needs K_A → ∞ to relieve a load that is not there): the drift-minimum gain tends
to m l_α/(T_c (l_c + l_α)) + K_P/a_x.

The accelerometer also sees the thrust's direct lateral force −T_c δ/m, so K_A closes a static
loop δ → a_m → δ of gain K_A T_c/m; above 1 it is a positive loop and the law is unstable
whatever the aerodynamics (since K_A T_c/m of the drift-minimum gain is l_α/(l_c + l_α) +
K_P (T_c/m)/a_x, this bounds K_P for the drift-minimum law).

**The accelerometer's bandwidth.** The relief acts quasi-statically, but the accelerometer also
measures slosh and bending accelerations (growing as ω² times the modal displacement) that the
attitude loop's filters, on its command path, were not designed against. A second-order
low-pass on the ``accel`` path (unit gain at DC, so the conditions above are unchanged) confines
the accelerometer feedback to the rigid-body band: :func:`accelerometer_lowpass`.

Without aerodynamics (N_α = 0) there is no wind load and no wind drift: both rules return 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._frozen import value_object
from ..errors import ModelError
from ..vehicle.model import AxisGains, FilterSpec
from ._results import ToDict
from .rigid import RigidPlant

__all__ = [
    "SteadyWind",
    "steady_wind_response",
    "drift_minimum_ka",
    "drift_minimum_ratio",
    "load_relief_ka",
    "accelerometer_lowpass",
    "DriftMinimum",
    "LoadRelief",
]

_TINY = 1e-12


def _accel_slope(p: RigidPlant) -> float:
    """a_α = N_α(l_c + l_α)/(m l_c), m/s² per rad."""
    return p.n_alpha * (p.l_c + p.l_alpha) / (p.mass * p.l_c)


def _axial(p: RigidPlant) -> float:
    a_x = p.axial_force / p.mass
    if not a_x > 0:
        raise ModelError(
            f"{p.slice_name} {p.axis}: the drift-minimum condition needs a positive axial"
            f" acceleration (F − D)/m; got {a_x!r} m/s²"
        )
    return a_x


def drift_minimum_ka(plant: RigidPlant, kp: float) -> float:
    """K_A (rad per m/s²) of the drift-minimum law for attitude gain ``kp`` (module docstring).

    Parameters
    ----------
    plant : RigidPlant
        Rigid-body parameters μ_α (1/s²) and μ_c (1/s²) of the slice and axis.
    kp : float
        Attitude gain kp, rad/rad.
    """
    if abs(plant.n_alpha) <= _TINY * plant.thrust_gimballed:
        return 0.0
    return float(plant.mu_alpha / (plant.mu_c * _accel_slope(plant)) + kp / _axial(plant))


def drift_minimum_ratio(plant: RigidPlant) -> float:
    """ρ_dm = a_x/(a_x + a_α): α/α_w of the drift-minimum law, the smallest drift-stable
    load-relief ratio (module docstring), dimensionless; 1 without aerodynamics."""
    a_x = _axial(plant)
    return float(a_x / (a_x + _accel_slope(plant)))


def load_relief_ka(
    plant: RigidPlant, kp: float, *, ratio: float, drift_stable: bool = True
) -> float:
    """K_A (rad per m/s²) giving α/α_w = ``ratio`` in a steady wind (module docstring).

    Parameters
    ----------
    plant : RigidPlant
        Rigid-body parameters μ_α (1/s²) and μ_c (1/s²) of the slice and axis.
    kp : float
        Attitude gain kp, rad/rad.
    ratio : float
        Target α/α_w, dimensionless ratio.
    drift_stable : bool
        Cap K_A at the drift-minimum gain (α/α_w no lower than :func:`drift_minimum_ratio`):
        a larger K_A puts a real closed-loop drift pole in the right half-plane.
    """
    if not (np.isfinite(ratio) and 0.0 < ratio):
        raise ModelError(f"load_relief_ka: ratio α/α_w must be > 0; got {ratio!r}")
    a_alpha = _accel_slope(plant)
    if abs(plant.n_alpha) <= _TINY * plant.thrust_gimballed or a_alpha == 0.0:
        return 0.0
    ka = float((kp * (1.0 / ratio - 1.0) + plant.mu_alpha / plant.mu_c) / a_alpha)
    if drift_stable:
        ka = min(ka, drift_minimum_ka(plant, kp))
    return ka


def accelerometer_lowpass(omega, *, zeta: float = 0.7) -> FilterSpec:
    """The ``accel``-path low-pass of the accelerometer-feedback variants (module docstring).

    Parameters
    ----------
    omega : float or mapping
        Corner frequency, rad/s, or a table over flight time (``times`` s, ``values`` rad/s,
        as :class:`~rocketlin.vehicle.model.FilterSpec` parameters take it).
    zeta : float
        Damping ratio (dimensionless).
    """
    values = omega["values"] if isinstance(omega, dict) else [omega]
    if not all(np.isfinite(w) and w > 0.0 for w in values):
        raise ModelError(f"accelerometer_lowpass: omega must be > 0 rad/s; got {omega!r}")
    if not isinstance(omega, dict):
        omega = float(omega)
    return FilterSpec(
        kind="lowpass2", params={"omega": omega, "zeta": float(zeta)}, path="accel",
        name="accelerometer",
    )  # fmt: skip


@value_object
@dataclass(frozen=True)
class SteadyWind(ToDict):
    """Quasi-steady response to a wind angle α_w (module docstring), per radian of α_w.

    Attributes
    ----------
    alpha : float
        α/α_w, rad per rad (dimensionless).
    theta : float
        θ/α_w, rad per rad (dimensionless).
    delta : float
        δ/α_w, rad per rad (dimensionless).
    lateral_acceleration : float
        z̈/α_w, m/s² per rad.
    """

    alpha: float
    theta: float
    delta: float
    lateral_acceleration: float


def steady_wind_response(plant: RigidPlant, gains: AxisGains) -> SteadyWind:
    """Quasi-steady (ż = 0, θ̇ = θ̈ = 0) response of the rigid loop to a unit wind angle.

    Parameters
    ----------
    plant : RigidPlant
        Rigid-body parameters μ_α (1/s²) and μ_c (1/s²) of the slice and axis.
    gains : AxisGains
        Gains kp (rad/rad) and ka (rad per m/s²).

    Returns
    -------
    SteadyWind
        Responses per radian of wind angle.
    """
    if gains.ki:
        raise ModelError("steady_wind_response: integral action has no quasi-steady state here")
    a_alpha = _accel_slope(plant)
    c = (plant.mu_alpha / plant.mu_c - gains.ka * a_alpha) / gains.kp
    if abs(1.0 - c) < _TINY:
        raise ModelError("steady_wind_response: the quasi-steady state does not exist (1 − c = 0)")
    alpha = 1.0 / (1.0 - c)
    theta = c * alpha
    delta = -(plant.mu_alpha / plant.mu_c) * alpha
    a_x = plant.axial_force / plant.mass
    return SteadyWind(alpha, theta, delta, a_x * theta + a_alpha * alpha)


@value_object
@dataclass(frozen=True)
class DriftMinimum:
    """ka rule of the drift-minimum law, for :class:`~rocketlin.design.tuning.GainStructure`."""

    def __call__(self, gains: AxisGains, plant: RigidPlant) -> float:
        return drift_minimum_ka(plant, gains.kp)


@value_object
@dataclass(frozen=True)
class LoadRelief:
    """ka rule of the load-relief law with α/α_w = ``ratio``.

    Attributes
    ----------
    ratio : float
        Target α/α_w in a steady wind, dimensionless ratio.
    """

    ratio: float = 0.5

    def __call__(self, gains: AxisGains, plant: RigidPlant) -> float:
        return load_relief_ka(plant, gains.kp, ratio=self.ratio)
