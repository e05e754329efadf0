"""``to_dict`` support for the frozen result objects (analysis and the layers below it)."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

import numpy as np


def plain(value: Any) -> Any:
    """Plain Python data (dict, list, float, int, str, bool, None) for a result value.

    Complex numbers and arrays become ``{"real": ..., "imag": ...}``; non-finite floats stay
    floats (``inf``/``nan``).
    """
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        if hasattr(value, "to_dict"):
            return value.to_dict()
        return _fields(value)
    if isinstance(value, np.ndarray):
        if np.iscomplexobj(value):
            return {"real": value.real.tolist(), "imag": value.imag.tolist()}
        return value.tolist()
    if isinstance(value, complex | np.complexfloating):
        return {"real": float(value.real), "imag": float(value.imag)}
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Mapping):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, tuple | list):
        return [plain(v) for v in value]
    return value


def _fields(obj: Any) -> dict[str, Any]:
    return {
        f.name: plain(getattr(obj, f.name))
        for f in dataclasses.fields(obj)
        if not f.name.startswith("_")
    }


class ToDict:
    """Mixin: ``to_dict()`` returns the public fields as plain data (see :func:`plain`)."""

    def to_dict(self) -> dict[str, Any]:
        """The public fields as plain Python data (JSON-ready apart from inf/nan)."""
        return _fields(self)
