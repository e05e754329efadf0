"""Structural models: a free-free Euler–Bernoulli beam FEM producing bending mode data.

Build a :class:`BeamModel` from station-wise stiffness and mass (plus :class:`PointMass` lumps),
get its elastic modes with :func:`free_free_modes`, sample them at named stations with
:func:`sample_modes` (a :class:`~rocketlin.vehicle.model.ModeSet`) and its rigid-body mass
properties with :func:`mass_properties`.
"""

from .beam import BeamModel, PointMass, mass_properties
from .beam_modes import BeamModes, Plane, free_free_modes, plane_matrices, sample_modes

__all__ = [
    "BeamModel",
    "PointMass",
    "mass_properties",
    "BeamModes",
    "Plane",
    "free_free_modes",
    "plane_matrices",
    "sample_modes",
]
