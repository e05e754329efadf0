"""Unit systems of vehicle and FEM data, converted to SI once, at the boundary.

A unit system fixes the units of length, mass and time; force follows from them
(lbf = slinch·in/s² = slug·ft/s²). Every numeric key of the vehicle schema carries a
:class:`Dimension` (exponents of length, mass, time); its SI factor is the product of the base
factors raised to those exponents. Angles are radians in every system and frequencies are
unit-system independent.

Factors (exact by definition of the inch, foot and pound): 1 in = 0.0254 m, 1 ft = 0.3048 m,
1 lbf = 4.4482216152605 N, hence 1 slinch = 1 lbf·s²/in = 175.126835246… kg and
1 slug = 1 lbf·s²/ft = 14.5939029372… kg (NIST SP 811, appendix B).

Mass-normalised mode shapes (ΦᵀMΦ = I with M in the system's mass and mass·length² units) have
translations in 1/√mass and rotations in rad/(length·√mass), the modal coordinate carrying
length·√mass (Barrows & Orr 2021, section 2.2: the modal amplitudes are in inch·√slinch). Hence
``φ_SI = φ/√M`` and ``σ_SI = σ/(L·√M)`` with M, L the mass and length factors; the ratio σ/φ
(a slope per displacement, 1/length) converts as 1/L, as it must. (An earlier note converted φ
as a length, which would make ΦᵀM_SIΦ = L²·I; a beam solved in both systems shows the rule
above — ``tests/vehicle/test_modefiles.py``.)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from .errors import VehicleDataError

__all__ = ["UnitSystem", "Dimension", "UNIT_SYSTEMS", "unit_system", "DIMENSIONS", "UnitSystemName"]

UnitSystemName = Literal["SI", "in-slinch-s", "ft-slug-s"]

_LBF = 4.4482216152605  # N, exact


@dataclass(frozen=True)
class Dimension:
    """Physical dimension as exponents of length, mass and time, with a display name.

    Parameters
    ----------
    name : str
        Display name (a :data:`DIMENSIONS` key).
    length : float
        Exponent of length, a dimensionless number.
    mass : float
        Exponent of mass, a dimensionless number.
    time : float
        Exponent of time, a dimensionless number (time is s in every system).
    """

    name: str
    length: float = 0.0
    mass: float = 0.0
    time: float = 0.0


@dataclass(frozen=True)
class UnitSystem:
    """A consistent unit system: base factors to SI and names for messages.

    Parameters
    ----------
    name : str
        Name of the system (``'SI'``, ``'in-slinch-s'``, ``'ft-slug-s'``).
    length_m : float
        Length of the system's length unit, m.
    mass_kg : float
        Mass of the system's mass unit, kg.
    length_unit : str
        Name of the length unit, for messages.
    mass_unit : str
        Name of the mass unit, for messages.
    force_unit : str
        Name of the force unit, for messages.
    """

    name: str
    length_m: float
    mass_kg: float
    length_unit: str
    mass_unit: str
    force_unit: str

    def factor(self, dim: Dimension) -> float:
        """Multiply a value of dimension ``dim`` in this system by this to get SI."""
        return self.length_m**dim.length * self.mass_kg**dim.mass  # time is seconds everywhere

    def unit_name(self, dim: Dimension) -> str:
        """Human-readable unit of ``dim`` in this system, e.g. ``'slinch·in²'``."""
        return _UNIT_NAMES[dim.name](self)


UNIT_SYSTEMS: dict[str, UnitSystem] = {
    "SI": UnitSystem("SI", 1.0, 1.0, "m", "kg", "N"),
    "in-slinch-s": UnitSystem("in-slinch-s", 0.0254, _LBF / 0.0254, "in", "slinch", "lbf"),
    "ft-slug-s": UnitSystem("ft-slug-s", 0.3048, _LBF / 0.3048, "ft", "slug", "lbf"),
}


def unit_system(name: str, *, where: str = "units.system") -> UnitSystem:
    """Return the unit system called ``name`` or raise a :class:`VehicleDataError`.

    Parameters
    ----------
    name : str
        A :data:`UNIT_SYSTEMS` key.
    where : str
        Key path named in the error message.

    Returns
    -------
    UnitSystem
        The system.
    """
    try:
        return UNIT_SYSTEMS[name]
    except (KeyError, TypeError):
        raise VehicleDataError(
            f"{where}: unknown unit system {name!r}; expected one of {sorted(UNIT_SYSTEMS)}"
        ) from None


DIMENSIONS: dict[str, Dimension] = {
    d.name: d
    for d in (
        Dimension("dimensionless"),
        Dimension("angle"),
        Dimension("time", time=1),
        Dimension("frequency", time=-1),
        Dimension("frequency_hz", time=-1),
        Dimension("length", length=1),
        Dimension("area", length=2),
        Dimension("mass", mass=1),
        Dimension("inertia", mass=1, length=2),
        Dimension("velocity", length=1, time=-1),
        Dimension("acceleration", length=1, time=-2),
        Dimension("force", mass=1, length=1, time=-2),
        Dimension("force_per_angle", mass=1, length=1, time=-2),
        Dimension("moment", mass=1, length=2, time=-2),
        Dimension("pressure", mass=1, length=-1, time=-2),
        Dimension("stiffness_ei", mass=1, length=3, time=-2),
        Dimension("linear_density", mass=1, length=-1),
        Dimension("rotational_stiffness", mass=1, length=2, time=-2),
        Dimension("mode_translation", mass=-0.5),
        Dimension("mode_rotation", length=-1, mass=-0.5),
        Dimension("per_length", length=-1),
        Dimension("frequency_squared", time=-2),
        Dimension("gain_per_length", length=-1),
        Dimension("gain_per_velocity", length=-1, time=1),
        Dimension("gain_per_acceleration", length=-1, time=2),
    )
}


def _sq(u: str) -> str:
    return f"{u}²"


_UNIT_NAMES = {
    "dimensionless": lambda s: "1",
    "angle": lambda s: "rad",
    "time": lambda s: "s",
    "frequency": lambda s: "rad/s",
    "frequency_hz": lambda s: "Hz",
    "length": lambda s: s.length_unit,
    "area": lambda s: _sq(s.length_unit),
    "mass": lambda s: s.mass_unit,
    "inertia": lambda s: f"{s.mass_unit}·{_sq(s.length_unit)}",
    "velocity": lambda s: f"{s.length_unit}/s",
    "acceleration": lambda s: f"{s.length_unit}/s²",
    "force": lambda s: s.force_unit,
    "force_per_angle": lambda s: f"{s.force_unit}/rad",
    "moment": lambda s: f"{s.force_unit}·{s.length_unit}",
    "pressure": lambda s: f"{s.force_unit}/{_sq(s.length_unit)}",
    "stiffness_ei": lambda s: f"{s.force_unit}·{_sq(s.length_unit)}",
    "linear_density": lambda s: f"{s.mass_unit}/{s.length_unit}",
    "rotational_stiffness": lambda s: f"{s.force_unit}·{s.length_unit}/rad",
    "mode_translation": lambda s: f"1/√{s.mass_unit}",
    "mode_rotation": lambda s: f"rad/({s.length_unit}·√{s.mass_unit})",
    "per_length": lambda s: f"1/{s.length_unit}",
    "frequency_squared": lambda s: "1/s²",
    "gain_per_length": lambda s: f"rad/{s.length_unit}",
    "gain_per_velocity": lambda s: f"rad/({s.length_unit}/s)",
    "gain_per_acceleration": lambda s: f"rad/({s.length_unit}/s²)",
}
