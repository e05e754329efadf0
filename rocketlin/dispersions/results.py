"""Results of a dispersion run: per-case arrays and the statistics of every margin.

For each (slice, axis), cases i = 0 … n−1 (the nominal vehicle is kept beside them as case −1).
Definitions used by :meth:`SliceDispersion.statistics`:

* margins are statistics of the **stable** cases only (a margin of an unstable loop is not a
  margin, docs/theory/margins.md); ``n_stable`` says how many that is, and unstable or failed cases are
  listed separately (:attr:`SliceDispersion.unstable_cases`, :attr:`SliceDispersion.failed_cases`);
* ``minimum``: the smallest value (inf when the item never exists, nan when no stable case
  defines it); ``percentiles``: the empirical quantile without interpolation, the smallest value
  x_(k) of the sorted sample with k/n ≥ p/100 (NumPy's ``inverted_cdf``; well defined with inf);
  ``mean``: of the finite values;
* ``fraction_meeting``: the fraction of **all** n cases whose criterion verdict passed (an
  unstable or failed case never meets a criterion);
* ``worst``: the k stable cases with the smallest values (ties: lower case index first), each
  with its draws — with the specification and the vehicle, :func:`~rocketlin.dispersions.apply.
  dispersed_case` rebuilds it exactly.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from .._frozen import frozen_array, frozen_mapping, value_object
from ..errors import RocketlinError
from .engine import METRIC_UNITS

__all__ = [
    "WorstCase",
    "MarginStatistics",
    "NicholsCloud",
    "SliceDispersion",
    "DispersionResults",
    "DEFAULT_PERCENTILES",
    "slice_from_records",
    "metric_unit",
    "metric_criterion",
]

DEFAULT_PERCENTILES = (1.0, 5.0, 50.0, 95.0, 99.0)
_LOOP_CRITERIA = {
    "aero_gain_margin_db": "aero_gain_margin",
    "rigid_gain_margin_db": "rigid_gain_margin",
    "rigid_phase_margin_deg": "rigid_phase_margin",
    "delay_margin_s": "delay_margin",
    "disk_gain_margin_db": "disk_gain_margin",
    "disk_phase_margin_deg": None,
}


def _plain(value):
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if hasattr(value, "to_dict"):
        return value.to_dict()
    return value


class ToDict:
    """Mixin: ``to_dict()`` gives the public fields as plain data (JSON-ready but inf/nan)."""

    def to_dict(self) -> dict:
        """The fields as plain Python data."""
        return {f: _plain(getattr(self, f)) for f in self.__dataclass_fields__}


def metric_unit(metric: str) -> str:
    """Unit of a metric name."""
    if metric in METRIC_UNITS:
        return METRIC_UNITS[metric]
    return "dB" if metric.endswith("_db") else "deg" if metric.endswith("_deg") else ""


def metric_criterion(metric: str) -> str | None:
    """Key of the criterion verdict that judges ``metric``."""
    if metric in _LOOP_CRITERIA:
        return _LOOP_CRITERIA[metric]
    return metric.rsplit(".", 1)[0]


@value_object
@dataclass(frozen=True)
class WorstCase(ToDict):
    """A case and its value of one metric; ``draws`` rebuild it (column → drawn value).

    Parameters
    ----------
    case : int
        Case index (0 … n − 1; −1 the nominal vehicle).
    value : float
        The case's value of the metric, in the metric's unit.
    draws : Mapping[str, float]
        Drawn value of each column (scale factor, or offset in SI units).
    """

    case: int
    value: float
    draws: Mapping[str, float]

    def __post_init__(self) -> None:
        object.__setattr__(self, "draws", frozen_mapping(self.draws))


@value_object
@dataclass(frozen=True)
class MarginStatistics(ToDict):
    """Statistics of one margin over the cases of a slice (module docstring).

    Attributes
    ----------
    metric : str
    unit : str
    criterion : str or None
        Verdict key judging it.
    required : float or None
        Required value (same unit), from the verdicts.
    n_cases, n_stable, n_values : int
        All cases, stable ones, stable ones where the metric is defined (not nan).
    minimum, mean : float
        Smallest value and mean of the finite values, over the stable cases where the metric
        is defined, in ``unit``.
    percentiles : Mapping[float, float]
    fraction_meeting : float
        Fraction (0 … 1) of all cases meeting the criterion; nan when no criterion judges
        the metric.
    worst : tuple of WorstCase
    """

    metric: str
    unit: str
    criterion: str | None
    required: float | None
    n_cases: int
    n_stable: int
    n_values: int
    minimum: float
    mean: float
    percentiles: Mapping[float, float]
    fraction_meeting: float
    worst: tuple[WorstCase, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "percentiles", frozen_mapping(self.percentiles))
        object.__setattr__(self, "worst", tuple(self.worst))


@value_object
@dataclass(frozen=True)
class NicholsCloud:
    """Open-loop responses of the cases: ``responses[case] = (omega rad/s, L(jω))``.

    Parameters
    ----------
    responses : Mapping[int, tuple of ndarray]
        Per case index, (ω in rad/s, shape (m,); L(jω), complex, shape (m,)).
    """

    responses: Mapping[int, tuple[np.ndarray, np.ndarray]]

    def __post_init__(self) -> None:
        object.__setattr__(
            self,
            "responses",
            frozen_mapping(
                {
                    int(k): (frozen_array(w), frozen_array(lv, dtype=complex))
                    for k, (w, lv) in self.responses.items()
                }
            ),
        )


@value_object
@dataclass(frozen=True)
class SliceDispersion:
    """Every case of one (slice, axis).

    Attributes
    ----------
    vehicle, slice_name, axis, sampling : str
    t : float
        Flight time, s.
    seed : int
    columns : tuple of str
        Draw columns.
    cases : ndarray of int, shape (n,)
        0 … n−1.
    draws : ndarray, shape (n, n_columns)
    status : tuple of str
        ``'ok'`` or ``'error'`` per case.
    errors : tuple of (str or None)
    stable, passed : ndarray of bool, shape (n,)
    unstable_poles : ndarray of int, shape (n,)
        Closed-loop poles beyond the stability boundary (−1 for failed cases).
    metrics : Mapping[str, ndarray]
        Raw value per case, shape (n,) (descriptive also for unstable cases; nan where missing).
    verdicts : Mapping[str, ndarray of bool]
        Criterion verdicts per case.
    required : Mapping[str, float]
        Required value per metric.
    nominal : dict or None
        The record of the nominal vehicle (case −1).
    nichols : NicholsCloud or None
    interpolated : bool
        The nominal slice lies between delivered slices and was given by the one interpolation
        rule (:mod:`rocketlin.vehicle.interpolation`).
    notes : tuple of str
        Flags of that interpolated slice (unmatched modes kept from the nearer delivery).
    """

    vehicle: str
    slice_name: str
    t: float
    axis: str
    sampling: str
    seed: int
    columns: tuple[str, ...]
    cases: np.ndarray
    draws: np.ndarray
    status: tuple[str, ...]
    errors: tuple[str | None, ...]
    stable: np.ndarray
    passed: np.ndarray
    unstable_poles: np.ndarray
    metrics: Mapping[str, np.ndarray]
    verdicts: Mapping[str, np.ndarray]
    required: Mapping[str, float]
    nominal: Mapping | None = None
    nichols: NicholsCloud | None = field(default=None, compare=False)
    interpolated: bool = False
    notes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "notes", tuple(self.notes))
        object.__setattr__(self, "cases", frozen_array(self.cases, dtype=int))
        object.__setattr__(self, "draws", frozen_array(self.draws))
        object.__setattr__(self, "stable", frozen_array(self.stable, dtype=bool))
        object.__setattr__(self, "passed", frozen_array(self.passed, dtype=bool))
        object.__setattr__(self, "unstable_poles", frozen_array(self.unstable_poles, dtype=int))
        object.__setattr__(
            self, "metrics", frozen_mapping({k: frozen_array(v) for k, v in self.metrics.items()})
        )
        object.__setattr__(
            self,
            "verdicts",
            frozen_mapping({k: frozen_array(v, dtype=bool) for k, v in self.verdicts.items()}),
        )
        object.__setattr__(self, "required", frozen_mapping(self.required))
        object.__setattr__(self, "columns", tuple(self.columns))
        object.__setattr__(self, "status", tuple(self.status))
        object.__setattr__(self, "errors", tuple(self.errors))
        if self.nominal is not None:
            object.__setattr__(self, "nominal", frozen_mapping(self.nominal))

    def equals(self, other: SliceDispersion) -> bool:
        """Same cases, draws, verdicts and margins (nan equal to nan); responses not compared."""
        same = (
            self.slice_name == other.slice_name
            and self.axis == other.axis
            and self.columns == other.columns
            and self.status == other.status
            and self.errors == other.errors
            and set(self.metrics) == set(other.metrics)
            and set(self.verdicts) == set(other.verdicts)
            and dict(self.required) == dict(other.required)
        )
        if not same:
            return False
        pairs = [
            (self.cases, other.cases),
            (self.draws, other.draws),
            (self.stable, other.stable),
            (self.passed, other.passed),
            (self.unstable_poles, other.unstable_poles),
        ]
        pairs += [(self.metrics[k], other.metrics[k]) for k in self.metrics]
        pairs += [(self.verdicts[k], other.verdicts[k]) for k in self.verdicts]
        return all(
            a.shape == b.shape and np.array_equal(a, b, equal_nan=a.dtype.kind == "f")
            for a, b in pairs
        )  # fmt: skip

    # ----------------------------------------------------------------- counts
    @property
    def n_cases(self) -> int:
        """Number of cases n."""
        return int(self.cases.size)

    @property
    def ok(self) -> np.ndarray:
        """Cases analysed without error, shape (n,)."""
        return np.array([s == "ok" for s in self.status], dtype=bool)

    @property
    def fraction_stable(self) -> float:
        """Fraction of all cases with a stable closed loop."""
        return float(self.stable.mean()) if self.n_cases else np.nan

    @property
    def fraction_passed(self) -> float:
        """Fraction of all cases meeting every criterion."""
        return float(self.passed.mean()) if self.n_cases else np.nan

    @property
    def unstable_cases(self) -> np.ndarray:
        """Indices of analysed cases with an unstable closed loop."""
        return self.cases[self.ok & ~self.stable]

    @property
    def failed_cases(self) -> np.ndarray:
        """Indices of cases that could not be built or analysed."""
        return self.cases[~self.ok]

    # ----------------------------------------------------------------- cases
    def case_draws(self, case: int) -> dict[str, float]:
        """Column → drawn value of ``case`` (enough to rebuild it with ``dispersed_case``)."""
        i = self._row(case)
        return {c: float(x) for c, x in zip(self.columns, self.draws[i], strict=True)}

    def _row(self, case: int) -> int:
        hit = np.flatnonzero(self.cases == case)
        if hit.size == 0:
            raise RocketlinError(
                f"slice {self.slice_name} ({self.axis}): no case {case}; have 0…{self.n_cases - 1}"
            )
        return int(hit[0])

    def metric_names(self) -> tuple[str, ...]:
        """The metrics, loop margins first, then modes in analysis order."""
        return tuple(self.metrics)

    def values(self, metric: str, *, stable_only: bool = True) -> np.ndarray:
        """Values of ``metric`` per case, shape (n,); nan outside stable cases when asked."""
        if metric not in self.metrics:
            raise RocketlinError(
                f"slice {self.slice_name} ({self.axis}): no metric {metric!r}; have {list(self.metrics)}"
            )
        v = np.array(self.metrics[metric], dtype=float)
        if stable_only:
            v[~(self.stable & self.ok)] = np.nan
        return v

    def worst_cases(self, metric: str, k: int = 5) -> tuple[WorstCase, ...]:
        """The ``k`` stable cases with the smallest ``metric`` (ties: lower index first)."""
        v = self.values(metric)
        idx = np.flatnonzero(~np.isnan(v))
        order = idx[np.argsort(v[idx], kind="stable")][:k]
        return tuple(
            WorstCase(int(self.cases[i]), float(v[i]), self.case_draws(int(self.cases[i])))
            for i in order
        )

    def meets(self, metric: str) -> np.ndarray:
        """Per case: the verdict of the criterion judging ``metric`` (False where absent)."""
        crit = metric_criterion(metric)
        if crit is None or crit not in self.verdicts:
            return np.zeros(self.n_cases, dtype=bool)
        return np.array(self.verdicts[crit], dtype=bool)

    def statistics(
        self, *, percentiles: Sequence[float] = DEFAULT_PERCENTILES, worst: int = 5
    ) -> tuple[MarginStatistics, ...]:
        """Statistics of every metric (module docstring)."""
        return tuple(
            self.metric_statistics(m, percentiles=percentiles, worst=worst) for m in self.metrics
        )

    def metric_statistics(
        self, metric: str, *, percentiles: Sequence[float] = DEFAULT_PERCENTILES, worst: int = 5
    ) -> MarginStatistics:
        """Statistics of one metric (module docstring)."""
        v = self.values(metric)
        defined = v[~np.isnan(v)]
        finite = defined[np.isfinite(defined)]
        crit = metric_criterion(metric)
        judged = crit is not None and crit in self.verdicts
        pct = {
            float(p): float(np.percentile(defined, p, method="inverted_cdf"))
            if defined.size
            else np.nan
            for p in percentiles
        }
        return MarginStatistics(
            metric=metric,
            unit=metric_unit(metric),
            criterion=crit if judged else None,
            required=self.required.get(metric),
            n_cases=self.n_cases,
            n_stable=int((self.stable & self.ok).sum()),
            n_values=int(defined.size),
            minimum=float(defined.min()) if defined.size else np.nan,
            mean=float(finite.mean()) if finite.size else np.nan,
            percentiles=pct,
            fraction_meeting=float(self.meets(metric).mean())
            if judged and self.n_cases
            else np.nan,
            worst=self.worst_cases(metric, worst),
        )

    def summary(self) -> dict:
        """Plain-data summary: counts and the statistics of every metric."""
        return {
            "vehicle": self.vehicle,
            "slice": self.slice_name,
            "t": self.t,
            "interpolated": self.interpolated,
            "notes": list(self.notes),
            "axis": self.axis,
            "sampling": self.sampling,
            "seed": self.seed,
            "n_cases": self.n_cases,
            "fraction_stable": self.fraction_stable,
            "fraction_passed": self.fraction_passed,
            "unstable_cases": self.unstable_cases.tolist(),
            "failed_cases": self.failed_cases.tolist(),
            "columns": list(self.columns),
            "statistics": [s.to_dict() for s in self.statistics()],
        }


@value_object
@dataclass(frozen=True)
class DispersionResults:
    """All (slice, axis) results of a run.

    Attributes
    ----------
    vehicle : str
    slices : tuple of SliceDispersion
    spec : DispersionSpec
    n_cases : int
    out : str or None
        Folder the run was written to.
    elapsed_s : float
        Wall time of the run (s), not part of equality.
    worst_cases : tuple of SliceWorstCase
        Deterministic worst cases over the specification's box computed beside the run
        (``rocketlin dispersions --worst-case``; stored as ``worst_cases.json``), not part of
        equality.
    """

    vehicle: str
    slices: tuple[SliceDispersion, ...]
    spec: object
    n_cases: int
    out: str | None = field(default=None, compare=False)
    elapsed_s: float = field(default=float("nan"), compare=False)
    worst_cases: tuple = field(default=(), compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "slices", tuple(self.slices))
        object.__setattr__(self, "worst_cases", tuple(self.worst_cases))

    def equals(self, other: DispersionResults) -> bool:
        """Same slices with equal results (:meth:`SliceDispersion.equals`)."""
        return len(self.slices) == len(other.slices) and all(
            a.equals(b) for a, b in zip(self.slices, other.slices, strict=True)
        )

    def get(self, slice_name: str, axis: str = "pitch") -> SliceDispersion:
        """The results of ``slice_name`` (label or ``t=…s`` name) and ``axis``."""
        for s in self.slices:
            if s.slice_name == slice_name and s.axis == axis:
                return s
        have = [(s.slice_name, s.axis) for s in self.slices]
        raise RocketlinError(f"no results for slice {slice_name!r}, axis {axis!r}; have {have}")

    def summary(self) -> dict:
        """Plain-data summary of every (slice, axis)."""
        return {
            "vehicle": self.vehicle,
            "n_cases": self.n_cases,
            "spec": self.spec.to_dict(),
            "slices": [s.summary() for s in self.slices],
        }


def slice_from_records(
    entry: Mapping, records: Sequence[Mapping], *, nichols: Mapping | None = None
) -> SliceDispersion:
    """Assemble a :class:`SliceDispersion` from case records (any order; case −1 is nominal).

    ``entry`` gives ``vehicle``, ``slice``, ``t``, ``axis``, ``sampling``, ``seed`` and
    ``columns`` (and, for a slice between deliveries, ``interpolated`` and ``notes``). Metrics and verdicts missing from a record (failed cases, a mode that does not
    exist in a case) are nan and False.
    """
    nominal = next((r for r in records if r["case"] == -1), None)
    recs = sorted((r for r in records if r["case"] >= 0), key=lambda r: r["case"])
    names: dict[str, None] = dict.fromkeys(METRIC_UNITS)
    verdict_names: dict[str, None] = {}
    required: dict[str, float] = {}
    for r in recs:
        names.update(dict.fromkeys(r["metrics"]))
        verdict_names.update(dict.fromkeys(r["verdicts"]))
        for k, v in r["required"].items():
            required.setdefault(k, float(v))
    n, n_col = len(recs), len(entry["columns"])
    metrics = {k: np.array([r["metrics"].get(k, np.nan) for r in recs], dtype=float) for k in names}
    verdicts = {
        k: np.array([bool(r["verdicts"].get(k, False)) for r in recs], dtype=bool)
        for k in verdict_names
    }
    draws = np.array([r["draws"] for r in recs], dtype=float).reshape(n, n_col)
    return SliceDispersion(
        vehicle=entry["vehicle"],
        slice_name=entry["slice"],
        t=float(entry["t"]),
        axis=entry["axis"],
        sampling=entry["sampling"],
        seed=int(entry["seed"]),
        columns=tuple(entry["columns"]),
        cases=np.array([r["case"] for r in recs], dtype=int),
        draws=draws,
        status=tuple(r["status"] for r in recs),
        errors=tuple(r["error"] for r in recs),
        stable=np.array([r["stable"] for r in recs], dtype=bool),
        passed=np.array([r["passed"] for r in recs], dtype=bool),
        unstable_poles=np.array([r["unstable_poles"] for r in recs], dtype=int),
        metrics=metrics,
        verdicts=verdicts,
        required=required,
        nominal=nominal,
        nichols=None if nichols is None else NicholsCloud(nichols),
        interpolated=bool(entry.get("interpolated", False)),
        notes=tuple(entry.get("notes", ())),
    )
