"""Send frozen rocketlin objects to other processes (process pools, Dask workers).

Plain pickling of the frozen data model would restore objects without running their
``__post_init__``, so arrays would come back writeable. :class:`Portable` wraps any object built of dataclasses, mappings, tuples, lists and
plain values and pickles it as a tree of (class, constructor arguments): unpickling calls each
dataclass's constructor again, so ``__post_init__`` re-freezes arrays and mappings and validates,
exactly as when the object was first built. Nothing global is registered with :mod:`copyreg`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

__all__ = ["Portable", "pack", "unpack"]


def pack(obj: Any) -> Any:
    """A picklable tree describing ``obj``."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        init = {f.name: pack(getattr(obj, f.name)) for f in dataclasses.fields(obj) if f.init}
        rest = {f.name: pack(getattr(obj, f.name)) for f in dataclasses.fields(obj) if not f.init}
        return ("dc", type(obj), init, rest)
    if isinstance(obj, Mapping):
        return ("map", [(k, pack(v)) for k, v in obj.items()])
    if isinstance(obj, tuple):
        return ("tuple", [pack(v) for v in obj])
    if isinstance(obj, list):
        return ("list", [pack(v) for v in obj])
    return ("raw", obj)


def unpack(tree: Any) -> Any:
    """Rebuild the object described by :func:`pack`."""
    tag = tree[0]
    if tag == "dc":
        _, cls, init, rest = tree
        obj = cls(**{k: unpack(v) for k, v in init.items()})
        for k, v in rest.items():
            object.__setattr__(obj, k, unpack(v))
        return obj
    if tag == "map":
        return {k: unpack(v) for k, v in tree[1]}
    if tag == "tuple":
        return tuple(unpack(v) for v in tree[1])
    if tag == "list":
        return [unpack(v) for v in tree[1]]
    return tree[1]


def _restore(tree: Any) -> Portable:
    return Portable(unpack(tree))


class Portable:
    """A picklable holder of ``value`` (module docstring)."""

    __slots__ = ("value",)

    def __init__(self, value: Any) -> None:
        self.value = value

    def __reduce__(self):
        return _restore, (pack(self.value),)
