"""Probability distributions of dispersed parameters, sampled through their inverse CDF.

Every distribution maps a unit design value u ∈ (0, 1) to a parameter value x = F⁻¹(u) (the
quantile function), vectorised over arrays of any shape. Random sampling, Latin hypercube
sampling (stratified u, McKay, Beckman & Conover, Technometrics 21, 1979) and corner cases all
produce unit designs first and share this one transformation.

* uniform(low, high): F⁻¹(u) = low + u·(high − low).
* normal(mean, std): F⁻¹(u) = mean + std·Φ⁻¹(u), Φ the standard normal CDF.
* truncated normal(mean, std, low, high): the normal conditioned on [low, high],
  F⁻¹(u) = mean + std·Φ⁻¹(Φ(a) + u·(Φ(b) − Φ(a))), a = (low − mean)/std, b = (high − mean)/std
  (computed by :data:`scipy.stats.truncnorm`, which stays accurate in the tails).
* discrete(values, weights): P(x = values[k]) = weights[k]; F⁻¹(u) is the first value whose
  cumulative weight exceeds u.

``check_range`` gives the range used to validate a specification before any work: the support
for bounded distributions, mean ± 6·std for the unbounded normal (probability 2·10⁻⁹ outside).
``extremes`` gives the two values a corner-case design uses.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy import special

from .._frozen import frozen_array, value_object
from ._errors import DispersionSpecError

__all__ = [
    "Distribution",
    "Uniform",
    "Normal",
    "TruncatedNormal",
    "Discrete",
    "NORMAL_CHECK_SIGMA",
]

NORMAL_CHECK_SIGMA = 6.0
"""Half-width (in standard deviations) of the range a normal distribution is validated over."""


def _finite(name: str, value: float, where: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise DispersionSpecError(f"{where}: {name} must be a number; got {value!r}") from None
    if not np.isfinite(v):
        raise DispersionSpecError(f"{where}: {name} must be finite; got {value!r}")
    return v


def _unit(u) -> np.ndarray:
    return np.asarray(u, dtype=float)


@value_object
@dataclass(frozen=True)
class Uniform:
    """Uniform on [low, high] (``low < high``).

    Parameters
    ----------
    low : float
        Lower bound, in the dispersed parameter's unit (SI, or the scale factor).
    high : float
        Upper bound (> ``low``), same unit.
    where : str
        Where the distribution was given (file and key path), for messages.
    kind : 'uniform'
        The distribution's name in the specification file.
    """

    low: float
    high: float
    where: str = "uniform"
    kind: Literal["uniform"] = "uniform"

    def __post_init__(self) -> None:
        lo = _finite("low", self.low, self.where)
        hi = _finite("high", self.high, self.where)
        if not lo < hi:
            raise DispersionSpecError(f"{self.where}: uniform needs low < high; got [{lo}, {hi}]")
        object.__setattr__(self, "low", lo)
        object.__setattr__(self, "high", hi)

    def ppf(self, u) -> np.ndarray:
        """Quantile function F⁻¹(u), elementwise."""
        return self.low + _unit(u) * (self.high - self.low)

    @property
    def check_range(self) -> tuple[float, float]:
        """(lowest, highest) value checked before a run."""
        return self.low, self.high

    def extremes(self, *, sigma: float = 3.0) -> tuple[float, float]:
        """(low, high) values of a corner case."""
        return self.low, self.high

    def to_dict(self) -> dict:
        """Plain data as in the specification file."""
        return {"distribution": self.kind, "low": self.low, "high": self.high}


@value_object
@dataclass(frozen=True)
class Normal:
    """Normal with ``mean`` and standard deviation ``std`` (> 0).

    Parameters
    ----------
    mean : float
        Mean, in the dispersed parameter's unit (SI, or the scale factor).
    std : float
        Standard deviation (> 0), same unit as ``mean``.
    where : str
        Where the distribution was given (file and key path), for messages.
    kind : 'normal'
        The distribution's name in the specification file.
    """

    mean: float
    std: float
    where: str = "normal"
    kind: Literal["normal"] = "normal"

    def __post_init__(self) -> None:
        m = _finite("mean", self.mean, self.where)
        s = _finite("std", self.std, self.where)
        if not s > 0:
            raise DispersionSpecError(
                f"{self.where}: std must be > 0 (a standard deviation, in the parameter's unit);"
                f" got {s}"
            )
        object.__setattr__(self, "mean", m)
        object.__setattr__(self, "std", s)

    def ppf(self, u) -> np.ndarray:
        """Quantile function F⁻¹(u), elementwise."""
        return self.mean + self.std * special.ndtri(_unit(u))

    @property
    def check_range(self) -> tuple[float, float]:
        """mean ± 6·std."""
        h = NORMAL_CHECK_SIGMA * self.std
        return self.mean - h, self.mean + h

    def extremes(self, *, sigma: float = 3.0) -> tuple[float, float]:
        """mean ∓ sigma·std."""
        return self.mean - sigma * self.std, self.mean + sigma * self.std

    def to_dict(self) -> dict:
        """Plain data as in the specification file."""
        return {"distribution": self.kind, "mean": self.mean, "std": self.std}


@value_object
@dataclass(frozen=True)
class TruncatedNormal:
    """Normal(``mean``, ``std``) conditioned on [``low``, ``high``].

    Parameters
    ----------
    mean : float
        Mean of the untruncated normal, in the dispersed parameter's unit (SI, or the scale
        factor).
    std : float
        Its standard deviation (> 0), same unit.
    low : float
        Lower truncation bound, same unit.
    high : float
        Upper truncation bound (> ``low``), same unit.
    where : str
        Where the distribution was given (file and key path), for messages.
    kind : 'truncnormal'
        The distribution's name in the specification file.
    """

    mean: float
    std: float
    low: float
    high: float
    where: str = "truncnormal"
    kind: Literal["truncnormal"] = "truncnormal"

    def __post_init__(self) -> None:
        m = _finite("mean", self.mean, self.where)
        s = _finite("std", self.std, self.where)
        lo = _finite("low", self.low, self.where)
        hi = _finite("high", self.high, self.where)
        if not s > 0:
            raise DispersionSpecError(
                f"{self.where}: std must be > 0 (a standard deviation, in the parameter's unit);"
                f" got {s}"
            )
        if not lo < hi:
            raise DispersionSpecError(
                f"{self.where}: truncnormal needs low < high; got [{lo}, {hi}]"
            )
        for k, v in (("mean", m), ("std", s), ("low", lo), ("high", hi)):
            object.__setattr__(self, k, v)

    def ppf(self, u) -> np.ndarray:
        """Quantile function F⁻¹(u), elementwise."""
        from scipy.stats import truncnorm  # scipy.stats takes ~1 s to import: only when used

        a, b = (self.low - self.mean) / self.std, (self.high - self.mean) / self.std
        x = truncnorm.ppf(_unit(u), a, b, loc=self.mean, scale=self.std)
        return np.clip(x, self.low, self.high)

    @property
    def check_range(self) -> tuple[float, float]:
        """(low, high)."""
        return self.low, self.high

    def extremes(self, *, sigma: float = 3.0) -> tuple[float, float]:
        """(low, high)."""
        return self.low, self.high

    def to_dict(self) -> dict:
        """Plain data as in the specification file."""
        return {
            "distribution": self.kind,
            "mean": self.mean,
            "std": self.std,
            "low": self.low,
            "high": self.high,
        }


@value_object
@dataclass(frozen=True)
class Discrete:
    """Finitely many ``values`` with probabilities ``weights`` (default equal; they sum to 1).

    Parameters
    ----------
    values : ndarray, shape (n,)
        The possible values, in the dispersed parameter's unit (SI, or the scale factor).
    weights : ndarray, shape (n,), or None
        Probability of each value (≥ 0, summing to 1); None: equal.
    where : str
        Where the distribution was given (file and key path), for messages.
    kind : 'discrete'
        The distribution's name in the specification file.
    """

    values: np.ndarray
    weights: np.ndarray | None = None
    where: str = "discrete"
    kind: Literal["discrete"] = "discrete"

    def __post_init__(self) -> None:
        try:
            vals = np.asarray(self.values, dtype=float).ravel()
        except (TypeError, ValueError):
            raise DispersionSpecError(
                f"{self.where}: values must be a list of numbers; got {self.values!r}"
            ) from None
        if vals.size == 0 or not np.all(np.isfinite(vals)):
            raise DispersionSpecError(
                f"{self.where}: values must be a non-empty list of finite numbers; got {self.values!r}"
            )
        if self.weights is None:
            w = np.full(vals.size, 1.0 / vals.size)
        else:
            try:
                w = np.asarray(self.weights, dtype=float).ravel()
            except (TypeError, ValueError):
                raise DispersionSpecError(
                    f"{self.where}: weights must be a list of numbers; got {self.weights!r}"
                ) from None
            if w.shape != vals.shape:
                raise DispersionSpecError(
                    f"{self.where}: need one weight per value ({vals.size}); got {w.size}"
                )
            if not np.all(np.isfinite(w)) or np.any(w < 0) or abs(w.sum() - 1.0) > 1e-9:
                raise DispersionSpecError(
                    f"{self.where}: weights must be ≥ 0 and sum to 1; got {w.tolist()}"
                )
        object.__setattr__(self, "values", frozen_array(vals))
        object.__setattr__(self, "weights", frozen_array(w))

    def ppf(self, u) -> np.ndarray:
        """Quantile function F⁻¹(u): the first value whose cumulative weight exceeds u."""
        cum = np.cumsum(self.weights)
        idx = np.searchsorted(cum, _unit(u), side="right")
        return self.values[np.clip(idx, 0, self.values.size - 1)]

    @property
    def check_range(self) -> tuple[float, float]:
        """(min, max) of the values with non-zero weight."""
        v = self.values[self.weights > 0]
        return float(v.min()), float(v.max())

    def extremes(self, *, sigma: float = 3.0) -> tuple[float, float]:
        """(min, max) of the values with non-zero weight."""
        return self.check_range

    def to_dict(self) -> dict:
        """Plain data as in the specification file."""
        return {
            "distribution": self.kind,
            "values": self.values.tolist(),
            "weights": self.weights.tolist(),
        }


Distribution = Uniform | Normal | TruncatedNormal | Discrete
"""Any of the supported distributions."""
