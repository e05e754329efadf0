"""The rocketlin exception hierarchy.

Every error rocketlin raises on purpose derives from :class:`RocketlinError` and from the builtin
exception that matches the rule broken, so ``except ValueError`` in user code keeps working.
Messages name the file, the key path, the expected unit and shape, and what was found.
"""

from __future__ import annotations

__all__ = [
    "RocketlinError",
    "VehicleDataError",
    "ModeDataError",
    "ModelError",
    "MassMatrixError",
    "AssemblyError",
    "AnalysisError",
    "ReportError",
    "BaselineError",
    "DispersionSpecError",
    "DispersionStoreError",
    "DispersionRunError",
    "SelectionError",
]


class RocketlinError(Exception):
    """Base class of all rocketlin errors."""


class VehicleDataError(RocketlinError, ValueError):
    """A vehicle file (or data given in its place) is missing, malformed or inconsistent."""


class ModeDataError(VehicleDataError):
    """A mode data file (station shapes, node eigenvectors, NASTRAN punch) is malformed."""


class ModelError(RocketlinError, ValueError):
    """A linear model cannot be built from the data and options given."""


class MassMatrixError(ModelError):
    """The generalised mass matrix is not positive definite (integrated-body pitfall)."""


class AssemblyError(RocketlinError, KeyError):
    """Loop assembly by signal name failed: unknown, duplicate or unconnected signal."""

    def __str__(self) -> str:  # KeyError would quote the message; keep it readable.
        return str(self.args[0]) if self.args else ""


class AnalysisError(RocketlinError, ValueError):
    """A frequency-response or margin computation was given input it cannot serve."""


class ReportError(RocketlinError, ValueError):
    """A report cannot be written from the arguments given (bad folder, format, section)."""


class BaselineError(ReportError):
    """A regression-baseline file is missing, malformed or of an unknown format version."""


class DispersionSpecError(VehicleDataError):
    """A dispersion specification is malformed or inconsistent with the vehicle."""


class DispersionStoreError(RocketlinError, ValueError):
    """An output folder of a dispersion run is unreadable or holds a different run."""


class DispersionRunError(RocketlinError, RuntimeError):
    """The executor of a run failed (a worker process died, the cluster went away)."""


class SelectionError(RocketlinError, ValueError):
    """A selection (slices, axes, output formats) names something that does not exist."""
