"""Errors of the report layer (defined in :mod:`rocketlin.errors`, re-exported here)."""

from ..errors import BaselineError, ReportError

__all__ = ["ReportError", "BaselineError"]
