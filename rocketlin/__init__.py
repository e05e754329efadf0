"""rocketlin: control design and linear stability analysis of flexible launch vehicles."""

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
]
