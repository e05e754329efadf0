"""The batch engine: margins of many dispersed cases of one slice and axis.

What does not change between the cases of a (slice, axis) is set up once per batch: the nominal
vehicle and slice, the resolved columns of the design (:class:`~rocketlin.dispersions.apply.
CaseBuilder`), the criteria and the common Nichols frequency grid. Each case then

1. applies its row of draws (:mod:`rocketlin.dispersions.apply`),
2. assembles and breaks the TVC loop (:func:`rocketlin.loops.tvc_loop`),
3. transforms the loop once (:func:`rocketlin.analysis.prepare_loop`) and uses that one
   preparation for the complete margin analysis (:func:`rocketlin.analysis.stability_margins`,
   against the dispersed or nominal criteria) and for its Nichols response, evaluated vectorised
   over the frequencies: the common log grid plus points clustered at ω_n(1 ± kζ) around the
   case's own lightly damped poles (:func:`rocketlin.analysis.frequency_grid`), so dispersed
   resonance peaks are resolved.

A case depends only on its draws: results are the same whatever the batch size, the executor
or the number of workers (BLAS is held to one thread in workers so that nothing else varies).
A case whose model cannot be built or analysed (a rocketlin error) is recorded as failed with
its message; it counts as not meeting any criterion.

Metrics of a case (all "larger is better"): ``aero_gain_margin_db`` (gain reduction),
``rigid_gain_margin_db``, ``rigid_phase_margin_deg``, ``delay_margin_s``,
``disk_gain_margin_db``, ``disk_phase_margin_deg`` and, per bending or slosh mode,
``{mode}.gain_margin_db`` (gain stabilised: −peak) or ``{mode}.phase_margin_deg`` (phase
stabilised), the other one nan. inf means the item does not exist (no aero crossing, no phase
crossover above the rigid crossover), nan that it is undefined (delay and disk margins of an
unstable loop, a missing rigid crossover). Criteria verdicts are keyed by ``aero_gain_margin``,
``rigid_gain_margin``, ``rigid_phase_margin``, ``delay_margin``, ``disk_gain_margin`` and the mode
names; an unstable case fails them all (docs/theory/margins.md).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .._frozen import value_object
from ..analysis import frequency_grid, prepare_loop, stability_margins
from ..analysis.vehicle import loop_modes
from ..errors import ModelError, RocketlinError
from ..loops import LoopOptions, tvc_loop
from ..vehicle.model import TimeSlice, Vehicle
from ._blas import single_blas_thread
from ._portable import Portable
from .apply import CaseBuilder

__all__ = ["SliceTask", "BatchResult", "NicholsGrid", "evaluate_cases", "METRIC_UNITS"]

METRIC_UNITS = {
    "aero_gain_margin_db": "dB",
    "rigid_gain_margin_db": "dB",
    "rigid_phase_margin_deg": "deg",
    "delay_margin_s": "s",
    "disk_gain_margin_db": "dB",
    "disk_phase_margin_deg": "deg",
}
"""Units of the loop-level metrics (mode metrics end in ``_db`` or ``_deg``)."""

_CRITERION_OF = {
    "aero_gain_margin": "aero_gain_margin_db",
    "rigid_gain_margin": "rigid_gain_margin_db",
    "rigid_phase_margin": "rigid_phase_margin_deg",
    "delay_margin": "delay_margin_s",
    "disk_gain_margin": "disk_gain_margin_db",
}


@value_object
@dataclass(frozen=True, kw_only=True)
class NicholsGrid:
    """Frequencies at which each case's open loop is stored for Nichols clouds.

    Parameters
    ----------
    omega_min, omega_max : float
        rad/s.
    points_per_decade : float
        Density of the common logarithmic part, number of points per decade.
    cluster_offsets : tuple of float
        Multiples k of ζ for the points ω_n(1 ± kζ) around the case's lightly damped poles.
    enabled : bool
        False stores no responses.
    """

    omega_min: float = 0.05
    omega_max: float = 1000.0
    points_per_decade: float = 50.0
    cluster_offsets: tuple[float, ...] = (0.0, 0.5, 1.0, 2.0, 4.0)
    enabled: bool = True


@value_object
@dataclass(frozen=True, kw_only=True)
class SliceTask:
    """Everything the cases of one (slice, axis) share.

    Attributes
    ----------
    vehicle : Vehicle
        Nominal vehicle.
    slice_index : int
        Index of a delivered slice in ``vehicle.slices`` (−1 when ``slice`` is given).
    axis : {"pitch", "yaw"}
    spec : DispersionSpec
    loop_options : LoopOptions or None
    nichols : NicholsGrid
    slice : TimeSlice or None
        The nominal slice itself, for a time between the delivered slices (as
        :meth:`rocketlin.vehicle.SliceInterpolator.at` gives it); None: ``slice_index``'s.
    """

    vehicle: Vehicle
    slice_index: int = -1
    axis: str
    spec: object
    loop_options: LoopOptions | None = None
    nichols: NicholsGrid = field(default_factory=NicholsGrid)
    slice: TimeSlice | None = None

    def __post_init__(self) -> None:
        n = len(self.vehicle.slices)
        if self.slice is None and not (
            isinstance(self.slice_index, int) and -n <= self.slice_index < n
        ):
            raise ModelError(
                f"SliceTask: vehicle {self.vehicle.name!r} has {n} slices; slice_index "
                f"{self.slice_index!r} is none of them and no slice is given"
            )

    @property
    def time_slice(self) -> TimeSlice:
        """The nominal slice."""
        return self.slice if self.slice is not None else self.vehicle.slices[self.slice_index]


@value_object
@dataclass(frozen=True)
class BatchResult:
    """Results of a batch of cases.

    Attributes
    ----------
    records : tuple of dict
        One JSON-ready record per case (keys ``case``, ``draws``, ``status``, ``error``,
        ``stable``, ``passed``, ``unstable_poles``, ``n_states``, ``metrics``, ``verdicts``,
        ``required``, ``stabilisation``), in the order of the cases given.
    nichols : dict
        case → (omega rad/s, L(jω) complex), arrays of equal shape (m,); absent for failed cases.
    """

    records: tuple[dict, ...]
    nichols: dict


def _num(x) -> float:
    return float(x) if x is not None else np.nan


def _record(case: int, row: np.ndarray, report, n_states: int) -> dict:
    c = report.classified
    metrics = {
        "aero_gain_margin_db": np.inf if c.aero_gain_margin_db is None else c.aero_gain_margin_db,
        "rigid_gain_margin_db": np.inf
        if c.rigid_gain_margin_db is None
        else c.rigid_gain_margin_db,
        "rigid_phase_margin_deg": _num(c.rigid_phase_margin_deg),
        "delay_margin_s": float(report.delay_margin),
        "disk_gain_margin_db": np.nan if report.disk is None else report.disk.gain_margin_db,
        "disk_phase_margin_deg": np.nan if report.disk is None else report.disk.phase_margin_deg,
    }
    stabilisation = {}
    for m in c.modes:
        gain = m.stabilisation == "gain"
        metrics[f"{m.name}.gain_margin_db"] = float(m.margin) if gain else np.nan
        metrics[f"{m.name}.phase_margin_deg"] = np.nan if gain else float(m.margin)
        stabilisation[m.name] = m.stabilisation
    verdicts, required = {}, {}
    for v in report.verdicts:
        if v.name == "closed_loop_stable":
            continue
        if v.name.endswith((".gain_stabilised", ".phase_stabilised")):
            mode, kind = v.name.rsplit(".", 1)
            key = mode
            required[
                f"{mode}.{'gain_margin_db' if kind == 'gain_stabilised' else 'phase_margin_deg'}"
            ] = v.required
        else:
            key = v.name
            if v.name in _CRITERION_OF:
                required[_CRITERION_OF[v.name]] = v.required
        verdicts[key] = verdicts.get(key, True) and v.status in ("pass", "n/a")  # n/a does not fail
    return {
        "case": int(case),
        "draws": [float(x) for x in row],
        "status": "ok",
        "error": None,
        "stable": bool(report.stable),
        "passed": bool(report.passed),
        "unstable_poles": int(report.certificate.eigen_unstable),
        "n_states": int(n_states),
        "metrics": {k: float(v) for k, v in metrics.items()},
        "verdicts": verdicts,
        "required": {k: float(v) for k, v in required.items()},
        "stabilisation": stabilisation,
    }


def _failed(case: int, row: np.ndarray, message: str) -> dict:
    return {
        "case": int(case),
        "draws": [float(x) for x in row],
        "status": "error",
        "error": message,
        "stable": False,
        "passed": False,
        "unstable_poles": -1,
        "n_states": 0,
        "metrics": {},
        "verdicts": {},
        "required": {},
        "stabilisation": {},
    }


def _modes_in_loop(ts: TimeSlice, axis: str, plant):
    """Bending and slosh modes the plant actually retained (mode truncation, slosh off)."""
    kept = tuple(plant.mode_frequencies)
    idx = [i for i, lab in enumerate(ts.modes.labels) if any(k.startswith(lab + ".") for k in kept)]
    has_slosh = any(k.startswith("slosh.") for k in plant.coordinates)
    ts = replace(ts, modes=ts.modes.select(idx), slosh=ts.slosh if has_slosh else ())
    return loop_modes(ts, axis)


def evaluate_cases(task: SliceTask, cases, draws) -> BatchResult:
    """Margins of ``cases`` of ``task``.

    Parameters
    ----------
    task : SliceTask
    cases : array_like of int, shape (m,)
        Case indices (carried into the records).
    draws : array_like, shape (m, n_columns)
        Their rows of the design.

    Returns
    -------
    BatchResult
    """
    cases = np.asarray(cases, dtype=int).ravel()
    draws = np.asarray(draws, dtype=float).reshape(cases.size, -1)
    vehicle, ts = task.vehicle, task.time_slice
    builder = CaseBuilder(task.spec, vehicle, ts)
    dispersed = task.spec.criteria == "dispersed"
    grid = task.nichols
    records, nichols = [], {}
    for case, row in zip(cases, draws, strict=True):
        try:
            v_c, ts_c = builder.build(row)
            loop = tvc_loop(v_c, ts_c, axis=task.axis, options=task.loop_options)
            pl = prepare_loop(loop.system, delay=loop.delay)
            report = stability_margins(
                pl,
                modes=_modes_in_loop(ts_c, task.axis, loop.plant),
                criteria=vehicle.criteria,
                dispersed=dispersed,
            )
            if grid.enabled:
                w = frequency_grid(
                    pl,
                    omega_min=grid.omega_min,
                    omega_max=grid.omega_max,
                    points_per_decade=grid.points_per_decade,
                    cluster_offsets=grid.cluster_offsets,
                )
                nichols[int(case)] = (w, pl.response(w))
        except RocketlinError as exc:
            records.append(_failed(case, row, f"{type(exc).__name__}: {exc}"))
            continue
        records.append(_record(case, row, report, loop.system.nstates))
    return BatchResult(tuple(records), nichols)


def run_batch(payload: Portable, cases, draws) -> BatchResult:
    """Worker entry point: unwrap the shared task and evaluate one batch on one BLAS thread."""
    with single_blas_thread():
        return evaluate_cases(payload.value, cases, draws)
