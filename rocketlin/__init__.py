"""rocketlin: control design and linear stability analysis of flexible launch vehicles."""

from .analysis import slice_margins, stability_margins, vehicle_margins
from .errors import (
    AnalysisError,
    AssemblyError,
    MassMatrixError,
    ModeDataError,
    ModelError,
    RocketlinError,
    VehicleDataError,
)
from .linsys import LinearSystem
from .loops import tvc_loop
from .plant import PlantOptions, build_plant
from .vehicle import load_vehicle

__version__ = "0.1.0"

__all__ = [
    "__version__",
    "RocketlinError",
    "VehicleDataError",
    "ModeDataError",
    "ModelError",
    "MassMatrixError",
    "AssemblyError",
    "AnalysisError",
    "LinearSystem",
    "load_vehicle",
    "build_plant",
    "PlantOptions",
    "tvc_loop",
    "stability_margins",
    "slice_margins",
    "vehicle_margins",
]
