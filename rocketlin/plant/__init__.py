"""rocketlin.plant: linear launch-vehicle plants from a time slice (generalised coordinates).

One generalised-coordinate builder (:func:`build_plant`) covers the eight formulations of
Barrows & Orr (2021) — integrated or reduced body × prescribed or torque-driven engines × spring
or pendulum slosh — in planar pitch, planar yaw or coupled three-axis form, and returns a
:class:`PlantModel`: the matrices ``M, C, K, B`` over named coordinates and the first-order
:class:`~rocketlin.linsys.LinearSystem` with named states, inputs and outputs.
"""

from .builder import build_plant, build_plants
from .derivative_inputs import fold_derivative_inputs
from .mixing import MIXING_AXES, engine_mixing, steering_engines, with_axis_inputs
from .model import MassMatrixWarning, PlantModel
from .options import EngineFormulation, Plane, PlantOptions, SloshFormulation
from .reduction import Reduction, residualize_modes, truncate_modes

__all__ = [
    "build_plant",
    "build_plants",
    "fold_derivative_inputs",
    "PlantModel",
    "PlantOptions",
    "Plane",
    "EngineFormulation",
    "SloshFormulation",
    "MassMatrixWarning",
    "MIXING_AXES",
    "engine_mixing",
    "steering_engines",
    "with_axis_inputs",
    "Reduction",
    "truncate_modes",
    "residualize_modes",
]
