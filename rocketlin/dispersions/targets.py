"""What each dispersion target means: the quantity it changes, its selectors, unit and bounds.

A *target* names one kind of vehicle quantity (``mode.frequency``, ``thrust``, …). A parameter
of a specification applies a drawn value x to it, either as a factor (``scale``: q' = q·x) or as
an offset (``offset``: q' = q + x, x in the specification's unit system, converted to SI once).
Selectors pick the items of a multi-item target by name, with shell-style wildcards
(:func:`fnmatch.fnmatchcase`): ``modes`` (mode labels of the slice), ``tanks`` (slosh tanks present
at the slice), ``engines`` (engines thrusting at the slice) and ``sensors`` (vehicle sensors).

Physical couplings kept consistent (docs/theory/plant.md): the slosh frequency of a tank scales with
√a_x (spring-mass and pendulum: ω_s² = a_x/L_p, Abramson, NASA SP-106 ch. 6), so when thrust or
vehicle mass move a_x = (F − D)/m, every slosh frequency follows with the pendulum length held;
a ``slosh.frequency`` dispersion then acts on that frequency and the pendulum length is rederived
as L_p = a_x/ω_s². Scaling N_α scales N_β and C_Nα alike (μ_α = N_α·l_α/I moves by the same
factor). Sensor slopes: the mode-shape rotations (r_x, r_y, r_z) at the sensor's station are
scaled, so the gyro sees σ_i(x_s)·x; a station shared with other items is changed for all of them.
"""

from __future__ import annotations

from dataclasses import dataclass
from fnmatch import fnmatchcase

import numpy as np

from .._frozen import value_object
from ..vehicle.model import TimeSlice, Vehicle

__all__ = ["Target", "TARGETS", "target_items", "selector_universe"]


@value_object
@dataclass(frozen=True)
class Target:
    """Description of a dispersion target.

    Attributes
    ----------
    name : str
    selectors : tuple of str
        Selector keys (``'modes'``, ``'tanks'``, ``'engines'``, ``'sensors'``); items are the
        Cartesian product of their matches.
    applies : tuple of str
        Allowed operations (``'scale'``, ``'offset'``); the first is the default.
    dimension : str
        :data:`rocketlin.units.DIMENSIONS` name of an offset.
    lower : float or None
        Lower bound of the dispersed quantity, in the unit of ``quantity`` (SI); it must
        exceed this (``strict``) or reach it; None: unbounded.
    strict : bool
    quantity : str
        What is dispersed, with its SI unit (for messages and documentation).
    """

    name: str
    selectors: tuple[str, ...]
    applies: tuple[str, ...]
    dimension: str
    lower: float | None
    strict: bool
    quantity: str

    def admits(self, value: float) -> bool:
        """True when the dispersed quantity ``value`` (SI) respects the lower bound."""
        if self.lower is None:
            return bool(np.isfinite(value))
        return bool(value > self.lower) if self.strict else bool(value >= self.lower)

    @property
    def bound_text(self) -> str:
        """'> 0', '≥ 0' or 'unbounded'."""
        if self.lower is None:
            return "unbounded"
        return f"{'>' if self.strict else '≥'} {self.lower:g}"


def _t(name, selectors, applies, dimension, lower, strict, quantity) -> Target:
    return Target(name, tuple(selectors), tuple(applies), dimension, lower, strict, quantity)


_BOTH = ("scale", "offset")
TARGETS: dict[str, Target] = {
    t.name: t
    for t in (
        _t("mode.frequency", ["modes"], _BOTH, "frequency", 0.0, True, "bending frequency ω_i, rad/s"),
        _t("mode.damping", ["modes"], _BOTH, "dimensionless", 0.0, False, "modal damping ζ_i"),
        _t("mode.shape", ["modes"], ["scale"], "dimensionless", None, False,
           "whole mode shape (all stations, all DOFs)"),
        _t("sensor.slope", ["sensors", "modes"], ["scale"], "dimensionless", None, False,
           "mode-shape rotations at the sensor station, rad/(m·√kg)"),
        _t("sensor.displacement", ["sensors", "modes"], ["scale"], "dimensionless", None, False,
           "mode-shape translations at the sensor station, 1/√kg"),
        _t("aero.n_alpha", [], _BOTH, "force_per_angle", None, False,
           "normal-force slopes N_α and N_β (and C_Nα), N/rad"),
        _t("aero.x_cp", [], ["offset"], "length", None, False,
           "centre-of-pressure station, m (offset positive forward)"),
        _t("thrust", ["engines"], _BOTH, "force", 0.0, False, "engine thrust, N"),
        _t("mass.mass", [], _BOTH, "mass", 0.0, True, "whole-vehicle mass, kg"),
        _t("mass.cg_x", [], ["offset"], "length", None, False,
           "c.g. station, m (offset positive forward)"),
        _t("mass.inertia", [], ["scale"], "dimensionless", 0.0, True,
           "inertia tensor about the c.g. (scale factor > 0)"),
        _t("slosh.frequency", ["tanks"], _BOTH, "frequency", 0.0, True, "slosh frequency ω_s, rad/s"),
        _t("slosh.damping", ["tanks"], _BOTH, "dimensionless", 0.0, False, "slosh damping ζ_s"),
        _t("slosh.mass", ["tanks"], _BOTH, "mass", 0.0, True, "slosh mass m_s, kg"),
        _t("actuator.bandwidth", [], _BOTH, "frequency", 0.0, True, "actuator bandwidth ω_a, rad/s"),
        _t("actuator.damping", [], _BOTH, "dimensionless", 0.0, True, "actuator damping ζ_a"),
        _t("delay", [], _BOTH, "time", 0.0, False, "loop transport delay, s"),
    )
}  # fmt: skip
"""All targets by name."""


def selector_universe(selector: str, vehicle: Vehicle, time_slice: TimeSlice) -> tuple[str, ...]:
    """Names a selector can match at ``time_slice``, in vehicle/slice order."""
    if selector == "modes":
        return time_slice.modes.labels
    if selector == "tanks":
        present = {s.tank for s in time_slice.slosh}
        return tuple(t.name for t in vehicle.tanks if t.name in present)
    if selector == "engines":
        return tuple(e.name for e in vehicle.engines if e.name in time_slice.thrust)
    if selector == "sensors":
        return tuple(s.name for s in vehicle.sensors)
    raise KeyError(selector)


def _matches(patterns: tuple[str, ...], names: tuple[str, ...]) -> tuple[str, ...]:
    return tuple(n for n in names if any(fnmatchcase(n, p) for p in patterns))


def target_items(
    target: Target,
    select: dict[str, tuple[str, ...]] | None,
    vehicle: Vehicle,
    time_slice: TimeSlice,
) -> tuple[tuple[str, ...], ...]:
    """The items a parameter acts on at ``time_slice``: tuples of names, one per selector.

    A target without selectors has the single item ``()``.
    """
    items: list[tuple[str, ...]] = [()]
    for sel in target.selectors:
        patterns = (select or {}).get(sel, ("*",))
        names = _matches(tuple(patterns), selector_universe(sel, vehicle, time_slice))
        items = [prev + (n,) for prev in items for n in names]
    return tuple(items)
