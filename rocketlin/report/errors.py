"""Errors of the report layer (to move into :mod:`rocketlin.errors` with the next core change)."""

from __future__ import annotations

from ..errors import RocketlinError

__all__ = ["ReportError", "BaselineError"]


class ReportError(RocketlinError, ValueError):
    """A report cannot be written from the arguments given (bad folder, format, section)."""


class BaselineError(ReportError):
    """A regression-baseline file is missing, malformed or of an unknown format version."""
