"""Errors of the dispersion layer (defined in :mod:`rocketlin.errors`, re-exported here)."""

from ..errors import DispersionRunError, DispersionSpecError, DispersionStoreError

__all__ = ["DispersionSpecError", "DispersionStoreError", "DispersionRunError"]
