"""Errors of the dispersion layer (to move into :mod:`rocketlin.errors` when the core is next edited)."""

from __future__ import annotations

from ..errors import RocketlinError, VehicleDataError

__all__ = ["DispersionSpecError", "DispersionStoreError", "DispersionRunError"]


class DispersionSpecError(VehicleDataError):
    """A dispersion specification is malformed or inconsistent with the vehicle."""


class DispersionStoreError(RocketlinError, ValueError):
    """An output folder of a dispersion run is unreadable or holds a different run."""


class DispersionRunError(RocketlinError, RuntimeError):
    """The executor of a run failed (a worker process died, the cluster went away)."""
