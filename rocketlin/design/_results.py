"""``to_dict`` for the frozen result objects of the design layer: the analysis layer's helpers."""

from ..analysis._results import ToDict, plain

__all__ = ["ToDict", "plain"]
