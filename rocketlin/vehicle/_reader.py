"""A checked view of one TOML table: typed getters that convert to SI and name the key path.

Every getter records the key it read, so :meth:`TableReader.finish` can reject unknown keys
(typos such as ``cg_ofset`` are errors, not silently ignored data, and the message names the
closest known key). Messages have the form
``<file>: <key.path>: expected <what> in <unit>, shape <shape>; got <value>``.

A reader bound to a table of :mod:`rocketlin.vehicle.schema` takes the defaults of its keys from
there (a getter called without ``default=``) and refuses to read a key the schema does not list,
so the schema stays the one definition of the format.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from ..errors import VehicleDataError
from ..units import DIMENSIONS, UnitSystem
from .schema import table_keys

_MISSING = object()


def _describe(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


class TableReader:
    """Read keys of one table of a vehicle file.

    Parameters
    ----------
    data : Mapping
        The table (from ``tomllib``).
    path : str
        Key path of the table, e.g. ``'slices[2].mass'`` ('' for the document root).
    source : str
        File name for messages.
    units : UnitSystem
        Unit system the numbers are written in.
    schema_path : str or None
        The table's path in :data:`rocketlin.vehicle.schema.SCHEMA` (``'engines[]'``,
        ``'stations.*'``); None for a table without an entry (its keys are free).
    """

    def __init__(
        self,
        data: Any,
        path: str,
        source: str,
        units: UnitSystem,
        schema_path: str | None = None,
    ) -> None:
        if not isinstance(data, Mapping):
            raise VehicleDataError(
                f"{source}: {path or '<root>'}: expected a table, got {_describe(data)}"
            )
        self.data = data
        self.path = path
        self.source = source
        self.units = units
        self.schema_path = schema_path
        self.schema = table_keys(schema_path) if schema_path is not None else None
        self._seen: set[str] = set()

    # --------------------------------------------------------------------------- helpers
    def key_path(self, key: str) -> str:
        """Full dotted path of ``key`` in this table."""
        return f"{self.path}.{key}" if self.path else key

    def error(self, key: str, message: str) -> VehicleDataError:
        """A VehicleDataError for ``key`` with file and key path."""
        return VehicleDataError(f"{self.source}: {self.key_path(key)}: {message}")

    def _child(self, suffix: str) -> str | None:
        if self.schema_path is None:
            return None
        return f"{self.schema_path}{suffix}" if self.schema_path else suffix.lstrip(".")

    def _declared(self, key: str) -> None:
        if self.schema is not None and key not in self.schema:
            raise RuntimeError(  # a loader bug, not a data error
                f"vehicle schema table {self.schema_path!r} does not declare key {key!r}"
            )

    def has(self, key: str) -> bool:
        """True when ``key`` is present (marks it as known)."""
        self._declared(key)
        self._seen.add(key)
        return key in self.data

    def raw(self, key: str, default: Any = _MISSING) -> Any:
        """The raw value of ``key`` (required unless a default is given or the schema has one)."""
        self._declared(key)
        self._seen.add(key)
        if key in self.data:
            return self.data[key]
        if self.schema is not None and self.schema[key].constant_default:
            spec = self.schema[key]
            if default is _MISSING:
                default = spec.default
            elif default != spec.default:
                raise RuntimeError(  # the default is defined in the schema only
                    f"loader default {default!r} of {self.schema_path}.{key} differs from the "
                    f"schema's {spec.default!r}"
                )
        if default is _MISSING:
            near = self._near_misses(key)
            hint = f"; the table has {near}, a misspelling?" if near else ""
            raise self.error(key, f"required key is missing{hint}")
        return default

    def default(self, key: str) -> Any:
        """The schema's constant default of ``key`` (``_MISSING`` when there is none)."""
        self._declared(key)
        spec = self.schema.get(key) if self.schema is not None else None
        return spec.default if spec is not None and spec.constant_default else _MISSING

    def _known(self) -> list[str]:
        return sorted(set(self.schema or ()) | self._seen)

    def _near_misses(self, key: str) -> list[str]:
        known = set(self._known())
        unknown = [k for k in self.data if k not in known and isinstance(k, str)]
        return difflib.get_close_matches(key, unknown, n=3, cutoff=0.6)

    def _unit(self, dim: str) -> str:
        return self.units.unit_name(DIMENSIONS[dim])

    # --------------------------------------------------------------------------- getters
    def table(self, key: str, *, required: bool = True) -> TableReader | None:
        """Sub-table ``key`` as a reader (None when absent and not required)."""
        value = self.raw(key, _MISSING if required else None)
        if value is None:
            return None
        if not isinstance(value, Mapping):
            raise self.error(key, f"expected a table, got {_describe(value)}")
        return TableReader(
            value, self.key_path(key), self.source, self.units, self._child(f".{key}")
        )

    def tables(self, key: str, *, required: bool = True) -> list[TableReader]:
        """Array of tables ``key`` (``[[key]]``) as readers."""
        value = self.raw(key, _MISSING if required else [])
        if not isinstance(value, list) or not all(isinstance(v, Mapping) for v in value):
            raise self.error(
                key, f"expected an array of tables ([[{key}]]), got {_describe(value)}"
            )
        child = self._child(f".{key}[]")
        return [
            TableReader(v, f"{self.key_path(key)}[{i}]", self.source, self.units, child)
            for i, v in enumerate(value)
        ]

    def subtables(self, key: str, *, required: bool = True) -> dict[str, TableReader]:
        """Table of named sub-tables (``[key.<name>]``) as ``{name: reader}``."""
        outer = self.table(key, required=required)
        if outer is None:
            return {}
        out = {}
        child = outer._child(".*")
        for name in outer.data:
            outer._seen.add(name)
            value = outer.data[name]
            if not isinstance(value, Mapping):
                raise outer.error(name, f"expected a table, got {_describe(value)}")
            out[name] = TableReader(value, outer.key_path(name), self.source, self.units, child)
        return out

    def string(
        self, key: str, *, choices: Iterable[str] | None = None, default: Any = _MISSING
    ) -> str:
        """A string value, optionally one of ``choices``."""
        value = self.raw(key, default)
        if value is default and default is not _MISSING:
            return value
        if not isinstance(value, str):
            raise self.error(key, f"expected a string, got {_describe(value)}")
        if choices is not None:
            choices = list(choices)
            if value not in choices:
                raise self.error(key, f"expected one of {choices}, got {value!r}")
        return value

    def boolean(self, key: str, *, default: Any = _MISSING) -> bool:
        """A boolean value."""
        value = self.raw(key, default)
        if not isinstance(value, bool):
            raise self.error(key, f"expected true or false, got {_describe(value)}")
        return value

    def number(
        self,
        key: str,
        dim: str,
        *,
        default: Any = _MISSING,
        positive: bool = False,
        nonnegative: bool = False,
        below: float | None = None,
    ) -> float:
        """A finite scalar of dimension ``dim``, converted to SI.

        ``positive``/``nonnegative`` check the sign; ``below`` is an exclusive upper bound (in SI).
        """
        value = self.raw(key, default)
        if value is default and default is not _MISSING:
            return value
        unit = self._unit(dim)
        if not _is_number(value) or not math.isfinite(value):
            raise self.error(key, f"expected a finite number in {unit}, got {_describe(value)}")
        si = float(value) * self.units.factor(DIMENSIONS[dim])
        if positive and not si > 0:
            raise self.error(key, f"expected a positive number in {unit}, got {value!r}")
        if nonnegative and not si >= 0:
            raise self.error(key, f"expected a non-negative number in {unit}, got {value!r}")
        if below is not None and not si < below:
            raise self.error(key, f"expected a number below {below:g} {unit}, got {value!r}")
        return si

    def array(
        self, key: str, dim: str, *, shape: tuple[int | None, ...], default: Any = _MISSING
    ) -> np.ndarray:
        """A finite numeric array of dimension ``dim`` and ``shape`` (None = any length), in SI."""
        value = self.raw(key, default)
        if value is default and default is not _MISSING:
            return value
        unit = self._unit(dim)
        shape_text = "×".join("n" if s is None else str(s) for s in shape)
        expected = f"expected an array of shape ({shape_text}) of finite numbers in {unit}"
        try:
            arr = np.array(value, dtype=float)
        except (TypeError, ValueError):
            raise self.error(key, f"{expected}, got {_describe(value)}") from None
        if _contains_bool(value):
            raise self.error(key, f"{expected}, got booleans in {_describe(value)}")
        if arr.ndim != len(shape) or any(
            s is not None and s != a for s, a in zip(shape, arr.shape, strict=False)
        ):
            raise self.error(key, f"{expected}, got shape {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise self.error(key, f"{expected}, got non-finite entries")
        return arr * self.units.factor(DIMENSIONS[dim])

    def mapping_of_numbers(
        self, key: str, dim: str, *, required: bool = True, nonnegative: bool = False
    ) -> dict:
        """An inline table ``{name = number}`` converted to SI."""
        sub = self.table(key, required=required)
        if sub is None:
            return {}
        return {name: sub.number(name, dim, nonnegative=nonnegative) for name in list(sub.data)}

    def finish(self) -> None:
        """Raise for keys that no getter asked for (unknown or misspelt keys)."""
        unknown = [k for k in self.data if k not in self._seen]
        if unknown:
            known = self._known()
            hints = []
            for k in unknown:
                close = difflib.get_close_matches(str(k), known, n=1, cutoff=0.6)
                hints.append(f"{k!r} (did you mean {close[0]!r}?)" if close else repr(k))
            raise VehicleDataError(
                f"{self.source}: {self.path or '<root>'}: unknown key(s) {', '.join(hints)}; "
                f"known keys here are {known} (see vehicles/README.md)"
            )


def _contains_bool(value: Any) -> bool:
    if isinstance(value, bool):
        return True
    if isinstance(value, list | tuple):
        return any(_contains_bool(v) for v in value)
    return False
