"""Helpers for immutable value objects: read-only arrays and mappings."""

from __future__ import annotations

import dataclasses
import html
from collections.abc import Iterator, Mapping, Sequence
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

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Mapping):
            return NotImplemented
        return values_equal(self, other)

    __hash__ = None  # a mapping: unhashable, like dict

    def __reduce__(self):
        return (FrozenMapping, (self._data,))


def frozen_mapping(value: Mapping | None) -> Mapping:
    """Return a read-only copy of ``value`` (an empty mapping for None)."""
    return FrozenMapping(value)


def values_equal(a: Any, b: Any) -> bool:
    """Equality that understands arrays: same shape and elements (NaN equal to NaN).

    Recurses into dataclasses (their ``compare`` fields), mappings, tuples and lists; anything
    else compares with ``==``.
    """
    if a is b:
        return True
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        if a.shape != b.shape:
            return False
        if a.dtype.kind in "fc" or b.dtype.kind in "fc":
            return bool(np.array_equal(a, b, equal_nan=True))
        return bool(np.array_equal(a, b))
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        return type(a) is type(b) and all(
            values_equal(getattr(a, f.name), getattr(b, f.name))
            for f in dataclasses.fields(a)
            if f.compare
        )
    if isinstance(a, Mapping):
        return (
            isinstance(b, Mapping)
            and a.keys() == b.keys()
            and all(values_equal(a[k], b[k]) for k in a)
        )
    if isinstance(a, tuple | list):
        return (
            type(a) is type(b)
            and len(a) == len(b)
            and all(values_equal(x, y) for x, y in zip(a, b, strict=True))
        )
    if isinstance(a, float) and isinstance(b, float) and a != a and b != b:
        return True
    return bool(a == b)


def short_repr(value: Any, *, limit: int = 6) -> str:
    """A one-line repr: arrays larger than ``limit`` elements as ``<float64 array (12, 12)>``."""
    if isinstance(value, np.ndarray):
        if value.size <= limit and value.ndim <= 1:
            return np.array2string(value, precision=4, separator=", ", max_line_width=10_000)
        return f"<{value.dtype} array {value.shape}>"
    if isinstance(value, Mapping):
        if len(value) > limit:
            return f"<mapping of {len(value)}: {', '.join(map(str, list(value)[:limit]))}, …>"
        return "{" + ", ".join(f"{k!r}: {short_repr(v)}" for k, v in value.items()) + "}"
    if isinstance(value, tuple | list) and len(value) > limit:
        return f"<{len(value)} {type(value[0]).__name__}>"
    if isinstance(value, tuple | list):
        inner = ", ".join(short_repr(v) for v in value)
        return (
            f"({inner}{',' if len(value) == 1 else ''})"
            if isinstance(value, tuple)
            else f"[{inner}]"
        )
    text = repr(value)
    return text if len(text) <= 120 else text[:100] + "…"


def html_table(
    caption: str, rows: Sequence[Sequence[Any]], *, header: Sequence[str] | None = None
) -> str:
    """An HTML ``<table>`` (for notebooks' ``_repr_html_``), every cell escaped.

    Parameters
    ----------
    caption : str
        Table caption (the object's type and name).
    rows : sequence of sequence
        Cells of each row; the first cell of a row is a header cell (``<th>``) unless ``header``
        is given, in which case every row is data. Non-strings are shown with :func:`short_repr`.
    header : sequence of str, optional
        Column headings.

    Returns
    -------
    str
        ``<table>…</table>``.
    """

    def cell(value: Any) -> str:
        return html.escape(value if isinstance(value, str) else short_repr(value))

    left = ' style="text-align:left"'
    out = [f"<table><caption{left}><b>{html.escape(caption)}</b></caption>"]
    if header is not None:
        out.append("<tr>" + "".join(f"<th{left}>{cell(h)}</th>" for h in header) + "</tr>")
    for row in rows:
        cells = [cell(v) for v in row]
        if header is None and cells:
            out.append(
                f"<tr><th{left}>{cells[0]}</th>"
                + "".join(f"<td{left}>{c}</td>" for c in cells[1:])
                + "</tr>"
            )
        else:
            out.append("<tr>" + "".join(f"<td{left}>{c}</td>" for c in cells) + "</tr>")
    out.append("</table>")
    return "".join(out)


def _generated(method) -> bool:
    """True for a method @dataclass wrote (compiled from generated source, not a file); a
    class's own method stays its own even when a decorator wraps it (``__wrapped__``)."""
    inner = method
    while hasattr(inner, "__wrapped__"):
        inner = inner.__wrapped__
    code = getattr(inner, "__code__", None)
    return code is not None and code.co_filename == "<string>"


def value_object(cls):
    """Class decorator (over ``@dataclass``): array-aware ``==``, compact ``repr`` and HTML.

    ``==`` is :func:`values_equal` over the fields (two equal copies compare True, an array
    differing in one element False, never "truth value of an array is ambiguous"); ``repr``
    shows the fields with :func:`short_repr`. Instances stay unhashable when a field is an array.
    ``_repr_html_`` (what a Jupyter notebook displays) is a table of the fields, or of the rows
    the class's own ``_html_rows()`` returns (caption suffix, rows, header); a class keeps its own ``__repr__`` and
    ``_repr_html_``.
    """

    def __eq__(self, other):
        if other.__class__ is not self.__class__:
            return NotImplemented
        return values_equal(self, other)

    def __repr__(self):
        shown = (
            f"{f.name}={short_repr(getattr(self, f.name))}"
            for f in dataclasses.fields(self)
            if f.repr
        )
        return f"{type(self).__name__}({', '.join(shown)})"

    def _repr_html_(self):
        caption = type(self).__name__
        name = getattr(self, "name", None)
        if isinstance(name, str) and name:
            caption += f" {name!r}"
        rows_of = getattr(self, "_html_rows", None)
        if rows_of is not None:
            extra, rows, header = rows_of()
            caption += extra
        else:
            shown = (f for f in dataclasses.fields(self) if f.repr)
            rows, header = [(f.name, getattr(self, f.name)) for f in shown], None
        return html_table(caption, rows, header=header)

    cls.__eq__ = __eq__
    own = cls.__dict__.get("__repr__")
    if own is None or _generated(own):  # none, or the one @dataclass generated
        cls.__repr__ = __repr__
    if "_repr_html_" not in cls.__dict__:
        cls._repr_html_ = _repr_html_
    return cls
