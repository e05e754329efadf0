"""Options of the plant builder: which of the eight formulations, which plane, which terms.

The formulation is chosen by three independent switches (Barrows & Orr 2021, ch. 1–2):

- the **body** the mode data describe — integrated (slosh masses and engines locked into the
  FEM) or reduced (removed from it) — is a property of the data (:class:`~rocketlin.vehicle.
  model.FEMBody` of the slice's :class:`~rocketlin.vehicle.model.ModeSet`), not an option;
- the **engine** motion: ``'prescribed'`` (stiff actuator; δ, δ̇, δ̈ are inputs) or ``'torque'``
  (the nozzle angle is a generalised coordinate driven by an actuator torque input);
- the **slosh** representation: spring-mass or pendulum (``'declared'`` keeps each tank's
  :attr:`~rocketlin.vehicle.model.SloshTank.model`).

All of them go through the same generalised-coordinate builder (:mod:`rocketlin.plant.builder`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from .._frozen import value_object
from ..axes import AXES, PLANAR_AXES, PlanarAxis
from ..errors import ModelError

__all__ = ["PlantOptions", "Plane", "EngineFormulation", "SloshFormulation"]

Plane = Literal[PlanarAxis, "three_axis"]
EngineFormulation = Literal["prescribed", "torque"]
SloshFormulation = Literal["declared", "spring", "pendulum"]

_CHOICES = {
    "plane": (*PLANAR_AXES, "three_axis"),
    "engine": ("prescribed", "torque"),
    "slosh": ("declared", "spring", "pendulum"),
    "mass_matrix_check": ("error", "warn"),
}


@value_object
@dataclass(frozen=True, kw_only=True)
class PlantOptions:
    """Keyword-only options of :func:`rocketlin.plant.build_plant`.

    Parameters
    ----------
    plane : {"pitch", "yaw", "three_axis"}
        Planar pitch (x–z) or yaw (x–y) model, or the coupled model with both lateral
        translations, roll, pitch and yaw.
    engine : {"prescribed", "torque"}
        Engine (nozzle) motion prescribed by inputs ``δ, δ̇, δ̈`` or driven by an actuator torque
        (nozzle angle a coordinate).
    slosh : {"declared", "spring", "pendulum"}
        Slosh representation for every tank, or each tank's declared one.
    n_modes : int or None
        Keep at most this many bending modes (lowest frequencies first). None keeps all.
    max_mode_frequency : float or None
        Keep only modes with ω_i ≤ this value, rad/s.
    include_slosh : bool
        False leaves the slosh masses locked to the body (no slosh coordinates).
    follower_thrust : bool
        True (default): the thrust line turns with the local structural slope at the gimbal.
    aero_on_modes : bool
        Lumped aerodynamic forcing of the bending modes: the rigid-body normal force N_α·α acting
        at the centre of pressure does work through the mode displacement there. Off by default.
    mass_matrix_check : {"error", "warn"}
        What to do when the generalised mass matrix is not positive definite.
    deflection_stations : tuple of str
        Stations at which bending deflections ``{station}.{axis}.deflection`` (m) are output.
    """

    plane: Plane = "pitch"
    engine: EngineFormulation = "prescribed"
    slosh: SloshFormulation = "declared"
    n_modes: int | None = None
    max_mode_frequency: float | None = None
    include_slosh: bool = True
    follower_thrust: bool = True
    aero_on_modes: bool = False
    mass_matrix_check: Literal["error", "warn"] = "error"
    deflection_stations: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        for key, allowed in _CHOICES.items():
            if getattr(self, key) not in allowed:
                raise ModelError(
                    f"PlantOptions.{key}: expected one of {allowed}, got {getattr(self, key)!r}"
                )
        if self.n_modes is not None and (int(self.n_modes) != self.n_modes or self.n_modes < 0):
            raise ModelError(f"PlantOptions.n_modes: expected a count ≥ 0, got {self.n_modes!r}")
        if self.max_mode_frequency is not None and not self.max_mode_frequency >= 0:
            raise ModelError(
                "PlantOptions.max_mode_frequency: expected a frequency ≥ 0 in rad/s, got "
                f"{self.max_mode_frequency!r}"
            )
        object.__setattr__(self, "deflection_stations", tuple(self.deflection_stations))

    @property
    def axes(self) -> tuple[str, ...]:
        """Control axes of the model: ``('pitch',)``, ``('yaw',)`` or all three."""
        if self.plane == "three_axis":
            return AXES
        return (self.plane,)

    @property
    def lateral_axes(self) -> tuple[str, ...]:
        """Lateral planes of the model (``'pitch'``, ``'yaw'``)."""
        return tuple(a for a in self.axes if a != "roll")
