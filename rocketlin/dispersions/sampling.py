"""Case designs: the drawn values of every case of a slice, by seeded random, LHS or corners.

A design is an array of shape (n_cases, n_columns) (columns: :func:`~rocketlin.dispersions.apply.
case_columns`). It is computed once, before any case runs, and each case is then evaluated from
its own row alone, so results do not depend on how cases are split among batches or workers.

* ``random``: case i, parameter k draws its columns' unit values from its own stream,
  ``numpy.random.default_rng(SeedSequence(seed, spawn_key=(i, k)))`` (NumPy's documented way to
  build independent streams). A case therefore does not depend on the number of cases (the first
  40 cases of a 1000-case run are the 40-case run), and slices whose parameter has the same items
  draw the same values (case i is the same dispersed vehicle along the flight).
* ``lhs``: a Latin hypercube of all columns (:class:`scipy.stats.qmc.LatinHypercube`, seeded),
  stratified over the n cases: each column's n values fall one per interval [j/n, (j+1)/n)
  (McKay, Beckman & Conover 1979). The design depends on n.
* ``corners``: every combination of the extremes of the corner parameters (2^k cases, the first
  listed parameter varying slowest, low before high); the other parameters sit at their median.
  A multi-item corner parameter moves all its items to the same extreme.

Unit values u become drawn values through each distribution's inverse CDF, vectorised over the
cases (:mod:`rocketlin.dispersions.distributions`).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from .._frozen import frozen_array, value_object
from ..vehicle.model import TimeSlice, Vehicle
from ._errors import DispersionSpecError
from .apply import Column, case_columns

__all__ = ["CaseDesign", "case_design", "unit_design"]

_HALF_ULP = 2.0**-54  # centres numpy's [0, 1) doubles in (0, 1): no infinite normal quantiles


@value_object
@dataclass(frozen=True)
class CaseDesign:
    """The cases of one slice.

    Attributes
    ----------
    slice_name : str
    columns : tuple of Column
    draws : ndarray, shape (n_cases, n_columns)
        Drawn values (factors, or offsets in the specification's units), case i in row i.
    sampling : str
    seed : int
    """

    slice_name: str
    columns: tuple[Column, ...]
    draws: np.ndarray
    sampling: str
    seed: int

    def __post_init__(self) -> None:
        object.__setattr__(self, "draws", frozen_array(self.draws))

    @property
    def n_cases(self) -> int:
        """Number of cases."""
        return int(self.draws.shape[0])

    @property
    def column_names(self) -> tuple[str, ...]:
        """Names of the columns."""
        return tuple(c.name for c in self.columns)


def unit_design(
    columns: tuple[Column, ...], n_cases: int, *, sampling: str, seed: int
) -> np.ndarray:
    """Unit values u ∈ (0, 1), shape (n_cases, n_columns), for random or LHS sampling."""
    n_col = len(columns)
    if sampling == "lhs":
        if n_col == 0:
            return np.zeros((n_cases, 0))
        from scipy.stats import qmc  # scipy.stats takes ~1 s to import: only when used

        return qmc.LatinHypercube(d=n_col, rng=np.random.default_rng(seed)).random(n_cases)
    if sampling != "random":
        raise DispersionSpecError(
            f"unit_design: sampling must be 'random' or 'lhs'; got {sampling!r}"
        )
    groups: dict[int, list[int]] = {}
    for j, c in enumerate(columns):
        groups.setdefault(c.parameter, []).append(j)
    u = np.empty((n_cases, n_col))
    for i in range(n_cases):
        for k, cols in groups.items():
            rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(i, k)))
            u[i, cols] = rng.random(len(cols)) + _HALF_ULP
    return u


def case_design(
    spec, vehicle: Vehicle, time_slice: TimeSlice, *, cases: int | None = None
) -> CaseDesign:
    """The design of ``spec`` at ``time_slice``.

    Parameters
    ----------
    spec : DispersionSpec
    vehicle : Vehicle
    time_slice : TimeSlice
    cases : int, optional
        Number of cases (random, lhs; default ``spec.cases``); corners always give 2^k.

    Returns
    -------
    CaseDesign
    """
    columns = case_columns(spec, vehicle, time_slice)
    params = spec.parameters
    if spec.sampling == "corners":
        n = spec.corner_count
        draws = np.empty((n, len(columns)))
        for j, c in enumerate(columns):
            draws[:, j] = params[c.parameter].distribution.ppf(0.5)
        index = {name: k for k, name in enumerate(p.name for p in params)}
        for i, combo in enumerate(itertools.product((0, 1), repeat=len(spec.corners))):
            for name, bit in zip(spec.corners, combo, strict=True):
                k = index[name]
                x = params[k].distribution.extremes(sigma=spec.corner_sigma)[bit]
                for j, c in enumerate(columns):
                    if c.parameter == k:
                        draws[i, j] = x
        return CaseDesign(time_slice.name, columns, draws, "corners", spec.seed)
    n = spec.case_count(cases)
    if n < 1:
        raise DispersionSpecError(f"case_design: need at least one case; got {n}")
    u = unit_design(columns, n, sampling=spec.sampling, seed=spec.seed)
    draws = np.empty_like(u)
    for j, c in enumerate(columns):
        draws[:, j] = params[c.parameter].distribution.ppf(u[:, j])
    return CaseDesign(time_slice.name, columns, draws, spec.sampling, spec.seed)
