"""Helpers for immutable value objects: read-only arrays and mappings."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np


def frozen_array(value: Any, *, dtype: Any = float) -> np.ndarray:
    """Return a read-only copy of ``value`` as a numpy array of ``dtype``."""
    arr = np.array(value, dtype=dtype, copy=True)
    arr.setflags(write=False)
    return arr


class FrozenMapping(Mapping):
    """A read-only mapping over a private copy of its items; picklable (unlike MappingProxyType),
    so frozen objects can travel to worker processes."""

    __slots__ = ("_data",)

    def __init__(self, value: Mapping | None = None) -> None:
        object.__setattr__(self, "_data", dict(value or {}))

    def __getitem__(self, key: Any) -> Any:
        return self._data[key]

    def __iter__(self) -> Iterator:
        return iter(self._data)

    def __len__(self) -> int:
        return len(self._data)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("FrozenMapping is read-only")

    def __repr__(self) -> str:
        return f"FrozenMapping({self._data!r})"

    def __reduce__(self):
        return (FrozenMapping, (self._data,))


def frozen_mapping(value: Mapping | None) -> Mapping:
    """Return a read-only copy of ``value`` (an empty mapping for None)."""
    return FrozenMapping(value)
