"""Designs judged in the time domain: peak loads, drift and gimbal demand through wind and gust.

The frequency-domain criteria say a loop is stable with margin; they do not say how much the
vehicle drifts, how hard the wind loads it or how much gimbal it asks for. Those come from the
linear time-varying simulation of the scheduled loop (:func:`rocketlin.simulation.simulate`)
through a wind profile with shear and 1-cosine gusts. :func:`time_domain_check` records, for one
designed vehicle and axis:

- peak |q̄·α| (Pa·rad), the aerodynamic load indicator;
- peak drift velocity |ż| (m/s) and drift |z| (m, ż integrated over the run);
- peak gimbal angle |δ| (rad) and rate |δ̇| (rad/s);

and judges them against the optional limits of the vehicle's criteria
(``[criteria.time_domain]``, :class:`rocketlin.vehicle.model.TimeDomainLimits`).

:func:`variant_vehicles` derives the drift-minimum and load-relief variants of a designed
attitude controller (the accelerometer gain of :mod:`rocketlin.design.variants` added to the
schedule at every slice, the other gains kept) and :func:`compare_variants` judges each variant
through the same wind, with its margins at every slice and mid-point
(:func:`rocketlin.design.verify.check_design`), for a side-by-side table
(:func:`variants_table`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from .._frozen import value_object
from ..axes import PLANAR_AXES, PlanarAxis
from ..errors import ModelError
from ..vehicle.model import AxisGains, GainSchedule, Vehicle
from ._results import ToDict
from .rigid import rigid_margins, rigid_plant
from .variants import accelerometer_lowpass, drift_minimum_ka, load_relief_ka
from .verify import PointCheck, check_design

__all__ = [
    "TimeDomainCheck",
    "time_domain_check",
    "variant_vehicles",
    "VariantRow",
    "compare_variants",
    "variants_table",
]

_SIGNALS = {
    "qbar_alpha": "{axis}.qbar_alpha",
    "drift_rate": "{axis}.drift_rate",
    "drift": "{axis}.drift",
    "gimbal_angle": "tvc.{axis}.delta",
    "gimbal_rate": "tvc.{axis}.delta_dot",
}


@value_object
@dataclass(frozen=True)
class TimeDomainCheck(ToDict):
    """Peaks of one simulation run and their verdicts.

    Attributes
    ----------
    axis : str
    window : (float, float)
        Flight-time window, s.
    peaks : Mapping[str, float]
        ``qbar_alpha`` Pa·rad, ``drift_rate`` m/s, ``drift`` m, ``gimbal_angle`` rad,
        ``gimbal_rate`` rad/s.
    limits : Mapping[str, float]
        The limits set in the criteria (same keys and units).
    diverged : bool
    passed : bool
        Not diverged and every set limit met.
    """

    axis: str
    window: tuple[float, float]
    peaks: Mapping[str, float]
    limits: Mapping[str, float] = field(default_factory=dict)
    diverged: bool = False
    passed: bool = True

    @property
    def violations(self) -> tuple[str, ...]:
        """Names of the limits exceeded."""
        return tuple(k for k, v in self.limits.items() if self.peaks.get(k, np.inf) > v)


def time_domain_check(
    vehicle: Vehicle,
    *,
    wind,
    t_start: float,
    t_end: float,
    axis: str = "pitch",
    options=None,
) -> TimeDomainCheck:
    """Simulate ``vehicle``'s scheduled ``axis`` loop over [t_start, t_end] s through ``wind``
    (:class:`rocketlin.simulation.WindProfile`) and judge the peaks (module docstring)."""
    from ..simulation import simulate

    res = simulate(vehicle, t_start=t_start, t_end=t_end, axis=axis, wind=wind, options=options)
    peaks = {}
    for key, sig in _SIGNALS.items():
        name = sig.format(axis=axis)
        if name in res.signals:
            peaks[key] = res.peak(name)
    limits = vehicle.criteria.time_domain.active
    bad = [k for k, v in limits.items() if peaks.get(k, np.inf) > v]
    return TimeDomainCheck(
        axis=axis,
        window=(float(t_start), float(t_end)),
        peaks=peaks,
        limits=limits,
        diverged=bool(res.diverged),
        passed=not res.diverged and not bad,
    )


def variant_vehicles(
    designed: Vehicle,
    *,
    axes: Sequence[PlanarAxis] = PLANAR_AXES,
    load_relief_ratio: float = 0.5,
    accel_lowpass: float | None = None,
) -> dict[str, Vehicle]:
    """The attitude design and its drift-minimum and load-relief variants.

    Each variant adds, at every slice of the gain schedule, the accelerometer gain of
    :func:`rocketlin.design.variants.drift_minimum_ka` or :func:`~rocketlin.design.variants.
    load_relief_ka` (α/α_w = ``load_relief_ratio``, no lower than the slice's drift-stable
    :func:`~rocketlin.design.variants.drift_minimum_ratio`) computed from that slice's rigid plant
    and the scheduled kp; kp, kd, ki and the filters are kept. Where the controller has no filter
    on its ``accel`` path, the variants add :func:`~rocketlin.design.variants.
    accelerometer_lowpass` at ``accel_lowpass`` rad/s (default: scheduled at a tenth of the
    attitude law's rigid crossover, :func:`~rocketlin.design.rigid.rigid_margins`, at each slice;
    the accelerometer otherwise feeds slosh and bending accelerations back unfiltered).

    Raises
    ------
    ModelError
        No accelerometer in the controller, or no gain schedule over the slices.
    """
    ctl = designed.controller
    if not ctl.accelerometer:
        raise ModelError(
            f"{designed.source or designed.name}: controller.accelerometer is not set; the"
            " drift-minimum and load-relief variants need an accelerometer"
        )
    sched = ctl.schedule
    if sched is None or not np.allclose(sched.times, designed.times):
        raise ModelError("variant_vehicles: need a gain schedule tabulated at the slice times")
    plants = {a: [rigid_plant(designed, s, axis=a) for s in designed.slices] for a in axes}
    filters = ctl.filters
    if not any(f.path == "accel" for f in filters):
        omega = _default_accel_lowpass(designed, plants) if accel_lowpass is None else accel_lowpass
        filters = (*filters, accelerometer_lowpass(omega))
    out = {"attitude": designed}
    rules = {
        "drift minimum": lambda p, kp: drift_minimum_ka(p, kp),
        "load relief": lambda p, kp: load_relief_ka(p, kp, ratio=load_relief_ratio),
    }
    for name, rule in rules.items():
        gains = {a: dict(g) for a, g in sched.gains.items()}
        for axis in axes:
            kp = np.asarray(gains[axis]["kp"], dtype=float)
            ka = [rule(p, float(kp[k])) for k, p in enumerate(plants[axis])]
            gains[axis]["ka"] = np.asarray(ka)
        new = GainSchedule(times=sched.times, gains=gains, interpolation=sched.interpolation)
        out[name] = replace(designed, controller=replace(ctl, schedule=new, filters=filters))
    return out


def _default_accel_lowpass(vehicle: Vehicle, plants: Mapping[str, Sequence]) -> dict:
    """A tenth of the attitude law's rigid crossover at each slice (the lowest over the axes of
    ``plants``, each axis' rigid plants in slice order), rad/s, as a table over the slice
    times: the accelerometer feedback stays a decade below the attitude loop's bandwidth, where
    the attitude margins are set by kp and kd."""
    sched = vehicle.controller.schedule
    omegas = []
    for k, s in enumerate(vehicle.slices):
        w = []
        for axis, ps in plants.items():
            g = AxisGains(
                kp=float(sched.gains[axis]["kp"][k]), kd=float(sched.gains[axis]["kd"][k])
            )
            w.append(rigid_margins(ps[k], g).crossover)
        w = [x for x in w if np.isfinite(x) and x > 0.0]
        if not w:
            raise ModelError(
                f"{vehicle.source or vehicle.name}: slice {s.label or s.t}: the attitude law has no"
                " rigid crossover to place the accelerometer low-pass below; pass accel_lowpass"
                " (rad/s)"
            )
        omegas.append(0.1 * min(w))
    return {"times": [s.t for s in vehicle.slices], "values": omegas,
            "interpolation": "linear", "outside": "hold"}  # fmt: skip


@value_object
@dataclass(frozen=True)
class VariantRow(ToDict):
    """One design through the wind: time-domain peaks and engine margins."""

    name: str
    time_domain: TimeDomainCheck
    checks: tuple[PointCheck, ...] = field(repr=False)

    @property
    def margins_passed(self) -> bool:
        return all(c.passed for c in self.checks if c.skipped is None)

    @property
    def worst(self) -> PointCheck | None:
        pts = [c for c in self.checks if c.skipped is None]
        return min(pts, key=lambda c: c.slack if np.isfinite(c.slack) else -9.0, default=None)

    def to_dict(self) -> dict:
        w = self.worst
        return {
            "name": self.name,
            "time_domain": self.time_domain.to_dict(),
            "margins_passed": self.margins_passed,
            "binding": None if w is None else f"{w.label} {w.axis} {w.binding}",
            "binding_value": None if w is None else w.binding_value,
            "min_rigid_crossover": _min_crossover(self.checks),
        }


def _min_crossover(checks) -> float:
    vals = [c.rigid_crossover for c in checks if c.skipped is None]
    return float(np.nanmin(vals)) if vals else float("nan")


def compare_variants(
    variants: Mapping[str, Vehicle],
    *,
    wind,
    t_start: float,
    t_end: float,
    axis: str = "pitch",
    per_interval: int = 1,
    drift_frequency: float = 0.05,
    simulation=None,
) -> tuple[VariantRow, ...]:
    """Each design through the same wind and gust, with its margins (module docstring)."""
    rows = []
    for name, v in variants.items():
        td = time_domain_check(v, wind=wind, t_start=t_start, t_end=t_end, axis=axis,
                               options=simulation)  # fmt: skip
        checks = check_design(v, axes=(axis,), per_interval=per_interval,
                              drift_frequency=drift_frequency)  # fmt: skip
        rows.append(VariantRow(name, td, checks))
    return tuple(rows)


def variants_table(rows: Sequence[VariantRow]) -> str:
    """Plain-text table: peak q̄·α, drift, gimbal angle/rate, margins passed, binding margin."""
    head = (f"{'design':>14} {'q̄α kPa·deg':>11} {'drift m/s':>9} {'drift m':>8}"
            f" {'δ deg':>7} {'δ̇ deg/s':>8} {'min wc':>7} {'margins':>8}  binding")  # fmt: skip
    lines = [head, "-" * len(head)]
    for r in rows:
        p = r.time_domain.peaks
        w = r.worst
        bind = "" if w is None else f"{w.label} {w.binding} {w.binding_value:.2f}"
        lines.append(
            f"{r.name:>14} {p.get('qbar_alpha', np.nan) * np.degrees(1) / 1e3:11.2f}"
            f" {p.get('drift_rate', np.nan):9.2f} {p.get('drift', np.nan):8.1f}"
            f" {np.degrees(p.get('gimbal_angle', np.nan)):7.2f}"
            f" {np.degrees(p.get('gimbal_rate', np.nan)):8.2f}"
            f" {_min_crossover(r.checks):7.2f}"
            f" {'met' if r.margins_passed else 'NOT met':>8}  {bind}"
        )
    return "\n".join(lines)
