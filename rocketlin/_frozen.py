"""Helpers for immutable value objects: read-only arrays and mappings."""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

import numpy as np


def frozen_array(value: Any, *, dtype: Any = float) -> np.ndarray:
    """Return a read-only copy of ``value`` as a numpy array of ``dtype``."""
    arr = np.array(value, dtype=dtype, copy=True)
    arr.setflags(write=False)
    return arr


def frozen_mapping(value: Mapping | None) -> Mapping:
    """Return a read-only view of a copy of ``value`` (an empty mapping for None)."""
    return MappingProxyType(dict(value or {}))
