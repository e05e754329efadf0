"""The control axes, named once.

rocketlin's loops are broken per axis of the body frame (``docs/theory/conventions.md``):
``"pitch"`` (rotation about body y, engine deflection δ_p), ``"yaw"`` (about body z, δ_y) and
``"roll"`` (about the longitudinal body x axis, differential deflection of several engines).
Every module that names an axis uses these literals and tuples.
"""

from __future__ import annotations

from typing import Literal

__all__ = ["PlanarAxis", "Axis", "PLANAR_AXES", "AXES"]

PlanarAxis = Literal["pitch", "yaw"]
"""A lateral plane: the two axes a single gimballed engine steers (δ_p, δ_y)."""

Axis = Literal[PlanarAxis, "roll"]
"""A control axis: ``"pitch"``, ``"yaw"`` or ``"roll"``."""

PLANAR_AXES: tuple[PlanarAxis, PlanarAxis] = ("pitch", "yaw")
"""The lateral axes, in the order of every (δ_p, δ_y) pair."""

AXES: tuple[Axis, Axis, Axis] = ("pitch", "yaw", "roll")
"""All control axes, in the column order of every mixing matrix."""
