"""Dispersed cases for the robust design (:func:`rocketlin.design.design_vehicle` ``dispersed=``).

The design layer does not read dispersion specifications; this helper draws the cases it is
given, with a seed different from the specification's (so a Monte Carlo run with the
specification's own seed stays a fresh check of the design).
"""

from __future__ import annotations

from dataclasses import replace

from ..errors import ModelError
from ..vehicle.model import TimeSlice, Vehicle
from .apply import CaseBuilder
from .sampling import case_design

__all__ = ["design_cases"]


def design_cases(
    vehicle: Vehicle, spec, *, cases: int = 60, seed: int | None = None
) -> dict[int, tuple[tuple[Vehicle, TimeSlice], ...]]:
    """Dispersed (vehicle, slice) cases of every slice of ``vehicle``.

    Parameters
    ----------
    vehicle : Vehicle
    spec : DispersionSpec
    cases : int
        Random cases per slice (a ``corners`` specification gives its 2^k corners instead).
    seed : int, optional
        Default: the specification's seed + 7919.

    Returns
    -------
    dict
        Slice index → tuple of (Vehicle, TimeSlice); cases that are not physical are left out.
    """
    if spec.sampling != "corners":
        spec = replace(spec, seed=spec.seed + 7919 if seed is None else seed, sampling="random")
    out = {}
    for k, s in enumerate(vehicle.slices):
        builder = CaseBuilder(spec, vehicle, s)
        built = []
        for row in case_design(spec, vehicle, s, cases=cases).draws:
            try:
                built.append(builder.build(row))
            except ModelError:
                continue
        out[k] = tuple(built)
    return out
