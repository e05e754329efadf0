"""Decision variables of the numerical refinement: free filter parameters and per-point gains.

Filter parameters are tuned in logarithmic coordinates (every tunable parameter is positive):
frequencies within a factor ``span`` of their starting value, damping ratios within fixed
ranges (low-pass ζ ∈ [0.1, 1.2], notch ζ_N ∈ [0.002, 0.3], ζ_D ∈ [0.05, 1.5]). Gains are
tuned as log kp, log kd (and log ki for a PID structure); the accelerometer gain ka is either
zero or derived from the others by a steady-state rule (:mod:`rocketlin.design.variants`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from .._frozen import frozen_array, value_object
from ..errors import ModelError
from ..vehicle.model import AxisGains, FilterSpec
from .rigid import RigidPlant

__all__ = ["FilterParameters", "GainStructure"]

_FREE = {
    "lowpass2": ("omega", "zeta"),
    "butterworth": ("omega",),
    "notch": ("omega", "zeta_num", "zeta_den"),
    "leadlag": ("omega_zero", "omega_pole"),
    "tf": (),
}
_ZETA_RANGE = {
    ("lowpass2", "zeta"): (0.1, 1.2),
    ("notch", "zeta_num"): (0.002, 0.3),
    ("notch", "zeta_den"): (0.05, 1.5),
}


@value_object
@dataclass(frozen=True)
class FilterParameters:
    """Which filter parameters are free, and their bounds (module docstring).

    Attributes
    ----------
    base : tuple of FilterSpec
        The filters; fixed parameters keep these values.
    free : tuple of (int, str)
        (filter index, parameter name) of each free parameter.
    lower, upper : ndarray, shape (n_free,)
        Bounds on the log of each free parameter.
    """

    base: tuple[FilterSpec, ...]
    free: tuple[tuple[int, str], ...] = ()
    lower: np.ndarray = field(default_factory=lambda: frozen_array([]))
    upper: np.ndarray = field(default_factory=lambda: frozen_array([]))

    def __post_init__(self) -> None:
        object.__setattr__(self, "base", tuple(self.base))
        object.__setattr__(self, "free", tuple(self.free))
        object.__setattr__(self, "lower", frozen_array(self.lower))
        object.__setattr__(self, "upper", frozen_array(self.upper))
        if not (len(self.free) == self.lower.size == self.upper.size):
            raise ModelError("FilterParameters: free, lower and upper must have equal lengths")

    @classmethod
    def fixed(cls, filters: Sequence[FilterSpec]) -> FilterParameters:
        """Every parameter fixed."""
        return cls(tuple(filters))

    @classmethod
    def tune_all(
        cls, filters: Sequence[FilterSpec], *, span: float = 3.0, omega_max: float | None = None
    ) -> FilterParameters:
        """Every numeric parameter of ``lowpass2``, ``butterworth``, ``notch`` and ``leadlag``
        filters free (frequencies within ×/÷ ``span``, and at most ``omega_max`` rad/s when given:
        a digital filter's frequencies stay below the Nyquist frequency)."""
        if not span > 1.0:
            raise ModelError(f"FilterParameters.tune_all: span must be > 1; got {span!r}")
        free, lo, hi = [], [], []
        for i, f in enumerate(filters):
            for name in _FREE.get(f.kind, ()):
                value = f.params.get(name)
                if not isinstance(value, int | float) or value <= 0:
                    continue
                free.append((i, name))
                rng = _ZETA_RANGE.get((f.kind, name))
                if rng is None:
                    top = value * span if omega_max is None else min(value * span, omega_max)
                    top = max(top, value)
                    lo.append(np.log(value / span))
                    hi.append(np.log(top))
                else:
                    lo.append(np.log(min(rng[0], value)))
                    hi.append(np.log(max(rng[1], value)))
        return cls(tuple(filters), tuple(free), np.array(lo), np.array(hi))

    def rebase(self, filters: Sequence[FilterSpec]) -> FilterParameters:
        """The same free parameters and bounds on new filter values (same kinds, same order)."""
        filters = tuple(filters)
        if [f.kind for f in filters] != [f.kind for f in self.base]:
            raise ModelError("FilterParameters.rebase: the filters must have the same kinds")
        return FilterParameters(filters, self.free, self.lower, self.upper)

    @property
    def size(self) -> int:
        """Number of free parameters."""
        return len(self.free)

    @property
    def x0(self) -> np.ndarray:
        """Log of the base values of the free parameters, shape (n_free,)."""
        return np.array([np.log(float(self.base[i].params[n])) for i, n in self.free])

    def specs(self, x: np.ndarray) -> tuple[FilterSpec, ...]:
        """The filters with the free parameters at exp(x)."""
        x = np.asarray(x, dtype=float)
        params = [dict(f.params) for f in self.base]
        for (i, name), xi in zip(self.free, np.clip(x, self.lower, self.upper), strict=True):
            params[i][name] = float(np.exp(xi))
        return tuple(
            FilterSpec(kind=f.kind, params=p, path=f.path, name=f.name)
            for f, p in zip(self.base, params, strict=True)
        )


@value_object
@dataclass(frozen=True)
class GainStructure:
    """Free gains of one axis and how the full gain set follows from them.

    Attributes
    ----------
    names : tuple of str
        Free gains among 'kp', 'kd', 'ki' (all > 0; tuned in log coordinates).
    ka_rule : callable or None
        ``ka_rule(gains_without_ka, rigid_plant) -> ka`` (rad per m/s²), e.g. the drift-minimum
        condition; None keeps ka = 0.
    """

    names: tuple[str, ...] = ("kp", "kd")
    ka_rule: Callable[[AxisGains, RigidPlant], float] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "names", tuple(self.names))
        bad = [n for n in self.names if n not in ("kp", "kd", "ki")]
        if bad or len(set(self.names)) != len(self.names) or "kp" not in self.names:
            raise ModelError(
                f"GainStructure.names: distinct free gains from ('kp', 'kd', 'ki') including kp"
                f" expected; got {self.names}"
            )

    @property
    def size(self) -> int:
        """Number of free gains."""
        return len(self.names)

    def values(self, gains: AxisGains) -> np.ndarray:
        """The free gains of ``gains`` as an array (linear values), shape (size,)."""
        return np.array([float(getattr(gains, n)) for n in self.names])

    def gains(self, values: np.ndarray, plant: RigidPlant) -> AxisGains:
        """AxisGains from free-gain ``values`` (linear), with ka from the rule."""
        kw = {n: float(v) for n, v in zip(self.names, values, strict=True)}
        g = AxisGains(**kw)
        if self.ka_rule is not None:
            g = AxisGains(kp=g.kp, kd=g.kd, ki=g.ki, ka=float(self.ka_rule(g, plant)))
        return g
