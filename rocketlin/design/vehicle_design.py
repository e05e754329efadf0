"""Design a whole vehicle: per-slice gains, shared filters, a gain schedule, verified everywhere.

:func:`design_vehicle` runs the preliminary TVC design of domain.md §§7–8 end to end:

1. **Loops.** Each (axis, slice) loop is split into its sensor channels
   (:func:`~rocketlin.design.channels.loop_channels`).
2. **Rigid placement.** Per slice, PD (or PID) gains from targets (ω_c, ζ) by the analytic
   placement of :mod:`rocketlin.design.rigid`; without an explicit ω_c a few candidates around
   √μ_α and 0.5–1 rad/s are tried and the best on the full loop kept, then polished by
   Nelder–Mead on the gains alone (:func:`~rocketlin.design.refine.initial_gains`).
3. **Filters.** ``filters="auto"`` builds a starting set with the helpers of
   :mod:`rocketlin.design.filter_design`: a low-pass gain-stabilising every bending mode (corner
   from :func:`design_lowpass` above 0.6× the lowest bending frequency) and, when a slosh mode
   cannot be gain-stabilised with the placement gains, a notch at that mode's coupled frequency;
   ``"keep"`` starts from the vehicle's filters; an explicit tuple is used as given.
4. **Refinement** of all gains and the shared filter parameters together
   (:func:`~rocketlin.design.refine.refine` for ``method="pd"``, :func:`~rocketlin.design.convex.
   convex_design` for ``method="convex"``), maximising ``objective``.
5. **Schedule and verification.** The gains become a schedule against time
   (:mod:`rocketlin.design.schedule`); the margins engine checks every slice and mid-interval
   point (:mod:`rocketlin.design.verify`). Points the surrogate passed but the engine did not get
   an extra reserve equal to the discrepancy; failing mid-points join the design as constraints
   (their gains the schedule's interpolation of their neighbours'); this repeats up to
   ``rounds`` times.

Targets that cannot be met with the chosen structure are reported, not hidden: the design
returned is the closest one found (the smallest worst violation), with the binding criterion.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np
import scipy.interpolate

from ..errors import ModelError
from ..loops import LoopOptions
from ..vehicle.model import AxisGains, FilterSpec, GainSchedule, Vehicle
from ._results import ToDict
from .channels import LoopChannels, loop_channels
from .filter_design import design_lowpass, design_notch
from .law import DesignLaw
from .midpoints import midpoints as _midpoints
from .refine import DesignPoint, RefineResult, initial_gains, refine
from .rigid import RigidPlant, place_pd, place_pid
from .schedule import build_schedule, with_schedule
from .surrogate import grid_margins
from .tuning import FilterParameters, GainStructure
from .variants import DriftMinimum, LoadRelief
from .verify import PointCheck, check_design

__all__ = ["DesignTargets", "DesignOptions", "SliceDesign", "VehicleDesign", "design_vehicle"]


@dataclass(frozen=True, kw_only=True)
class DesignTargets:
    """Rigid-body targets of the placement and bounds kept by the refinement.

    Attributes
    ----------
    omega_c : float or None
        Rigid closed-loop frequency target, rad/s (None: candidates per slice, module docstring).
    zeta : float
        Rigid closed-loop damping target.
    omega_i : float or None
        Integral pole −ω_i of a PID placement, rad/s (None: PD).
    min_frequency : float
        Floor on the rigid closed-loop natural frequency √(μ_c kp − μ_α), rad/s.
    zeta_range : (float, float)
        Bounds on the rigid closed-loop damping ratio during refinement.
    """

    omega_c: float | None = None
    zeta: float = 0.7
    omega_i: float | None = None
    min_frequency: float = 0.3
    zeta_range: tuple[float, float] = (0.3, 2.0)


@dataclass(frozen=True, kw_only=True)
class DesignOptions:
    """Options of :func:`design_vehicle`.

    Attributes
    ----------
    method : {"pd", "convex"}
        Per-slice numerical refinement (scipy) or the convex multi-slice design (cvxpy).
    objective : {"bandwidth", "margin"}
        Maximise the rigid crossover subject to the criteria, or the worst normalised margin.
    axes : tuple of str
    targets : DesignTargets
    filters : "auto", "keep" or tuple of FilterSpec
    tune_filters : bool
        Refine the filters' parameters with the gains.
    variant : {"attitude", "drift_minimum", "load_relief"}
        Accelerometer gain: none, the drift-minimum condition, or load relief to
        α/α_w = ``load_relief_ratio`` (:mod:`rocketlin.design.variants`).
    load_relief_ratio : float
    interpolation : {"linear", "pchip"}
        Schedule interpolation.
    per_interval : int
        Verification points inside each interval (0: none).
    drift_frequency : float
        rad/s; crossings below it belong to the drift loop (classification).
    reserve : float
        Normalised slack kept on the surrogate (0.02 ≈ 0.12 dB, 0.6°).
    rounds : int
        Verification rounds (module docstring).
    loop : LoopOptions or None
        Plant and loop options.
    """

    method: Literal["pd", "convex"] = "pd"
    objective: Literal["bandwidth", "margin"] = "bandwidth"
    axes: tuple[str, ...] = ("pitch", "yaw")
    targets: DesignTargets = field(default_factory=DesignTargets)
    filters: str | tuple[FilterSpec, ...] = "auto"
    tune_filters: bool = True
    variant: Literal["attitude", "drift_minimum", "load_relief"] = "attitude"
    load_relief_ratio: float = 0.5
    interpolation: Literal["linear", "pchip"] = "linear"
    per_interval: int = 1
    drift_frequency: float = 0.01
    reserve: float = 0.02
    rounds: int = 3
    loop: LoopOptions | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "axes", tuple(self.axes))
        choices = {
            "method": ("pd", "convex"),
            "objective": ("bandwidth", "margin"),
            "variant": ("attitude", "drift_minimum", "load_relief"),
            "interpolation": ("linear", "pchip"),
        }
        for key, allowed in choices.items():
            if getattr(self, key) not in allowed:
                raise ModelError(
                    f"DesignOptions.{key}: expected one of {allowed}, got {getattr(self, key)!r}"
                )
        if isinstance(self.filters, str) and self.filters not in ("auto", "keep"):
            raise ModelError(
                f"DesignOptions.filters: 'auto', 'keep' or a tuple of FilterSpec; got {self.filters!r}"
            )
        bad = [a for a in self.axes if a not in ("pitch", "yaw")]
        if bad or not self.axes:
            raise ModelError(f"DesignOptions.axes: 'pitch' and/or 'yaw'; got {self.axes}")


@dataclass(frozen=True)
class SliceDesign(ToDict):
    """Design of one axis at one slice.

    Attributes
    ----------
    slice_name, axis : str
    t : float
    rigid : RigidPlant
    placement : AxisGains
        Best analytic placement (before refinement).
    gains : AxisGains
        Designed gains.
    """

    slice_name: str
    t: float
    axis: str
    rigid: RigidPlant
    placement: AxisGains
    gains: AxisGains


@dataclass(frozen=True)
class VehicleDesign(ToDict):
    """Result of :func:`design_vehicle`.

    Attributes
    ----------
    vehicle : Vehicle
        The vehicle with the designed filters and schedule.
    options : DesignOptions
    filters : tuple of FilterSpec
    schedule : GainSchedule
    slices : tuple of SliceDesign
    checks : tuple of PointCheck
        Engine verification at slices and mid-points (last round).
    feasible : bool
        The refinement met every criterion on the surrogate.
    rounds : int
        Verification rounds used.
    elapsed : float
        Wall time, s.
    notes : tuple of str
    """

    vehicle: Vehicle = field(repr=False)
    options: DesignOptions
    filters: tuple[FilterSpec, ...]
    schedule: GainSchedule
    slices: tuple[SliceDesign, ...]
    checks: tuple[PointCheck, ...]
    feasible: bool
    rounds: int
    elapsed: float
    notes: tuple[str, ...] = ()

    @property
    def passed(self) -> bool:
        """Every verified point (slices and mid-points with a plant) meets every criterion."""
        return all(c.passed for c in self.checks if c.skipped is None)

    @property
    def failures(self) -> tuple[PointCheck, ...]:
        """Verified points that fail."""
        return tuple(c for c in self.checks if c.skipped is None and not c.passed)

    @property
    def binding(self) -> PointCheck | None:
        """The verified point with the least normalised slack."""
        pts = [c for c in self.checks if c.skipped is None]
        return min(pts, key=lambda c: c.slack if np.isfinite(c.slack) else -9.0, default=None)

    def gains(self, axis: str) -> tuple[AxisGains, ...]:
        """Designed gains of ``axis`` per slice, in flight order."""
        return tuple(s.gains for s in self.slices if s.axis == axis)

    def to_dict(self) -> dict:
        """Plain data (the vehicle is summarised by its name)."""
        return {
            "vehicle": self.vehicle.name,
            "options": {
                k: v for k, v in self.options.__dict__.items() if isinstance(v, str | int | float | tuple)
            },
            "filters": [dict(kind=f.kind, path=f.path, name=f.name, **dict(f.params)) for f in self.filters],
            "slices": [s.to_dict() for s in self.slices],
            "checks": [c.to_dict() for c in self.checks],
            "feasible": self.feasible,
            "passed": self.passed,
            "rounds": self.rounds,
            "elapsed": self.elapsed,
            "notes": list(self.notes),
        }

    def summary(self) -> str:
        """A short design summary: filters, gains and margins per point, binding criteria."""
        from .summary import design_summary

        return design_summary(self)


# ----------------------------------------------------------------------------- building blocks
def _structure(options: DesignOptions) -> GainStructure:
    names = ("kp", "kd", "ki") if options.targets.omega_i is not None else ("kp", "kd")
    rule = None
    if options.variant == "drift_minimum":
        rule = DriftMinimum()
    elif options.variant == "load_relief":
        rule = LoadRelief(options.load_relief_ratio)
    return GainStructure(names, rule)


def _candidates(rigid: RigidPlant, targets: DesignTargets) -> list[AxisGains]:
    """Placements to start from: the target (ω_c, ζ), or a grid of ω_c from
    max(ω_min, 1.1√μ_α) to 4 rad/s and ζ ∈ {0.5, 0.8, 1.1} when no ω_c is given."""
    if targets.omega_c is not None:
        pairs = [(targets.omega_c, targets.zeta)]
    else:
        root = np.sqrt(max(rigid.mu_alpha, 0.0))
        lo = max(targets.min_frequency * 1.2, 1.1 * root, 0.4)
        freqs = np.geomspace(lo, max(4.0, 2 * lo), 6)
        pairs = [(w, z) for w in freqs for z in (0.5, 0.8, 1.1)]
    out = []
    for w, z in pairs:
        if targets.omega_i is not None:
            out.append(place_pid(rigid, omega_c=w, zeta=z, omega_i=targets.omega_i))
        else:
            out.append(place_pd(rigid, omega_c=w, zeta=z))
    return out


def auto_filters(
    channels: Sequence[LoopChannels],
    placements: Sequence[AxisGains],
    criteria,
    *,
    structure: GainStructure,
    max_loss: float = 15.0,
) -> tuple[tuple[FilterSpec, ...], tuple[str, ...]]:
    """Starting filter set (module docstring) and notes on what was chosen."""
    notes = []
    laws = [
        DesignLaw(structure.gains(structure.values(g), ch.rigid), ())
        for ch, g in zip(channels, placements, strict=True)
    ]
    filters: tuple[FilterSpec, ...] = ()
    bend = sorted({round(m.frequency, 9) for ch in channels for m in ch.modes.modes
                   if m.kind == "bending"})  # fmt: skip
    if bend:
        # gain-stabilise every bending mode if the low-pass costs at most max_loss of rigid PM;
        # otherwise leave the lowest modes to phase stabilisation, one more at a time
        lp = None
        lowest = min(bend)
        for above in [0.6 * lowest, *(0.9 * f for f in bend if f > 1.5 * lowest)]:
            lp = design_lowpass(channels, laws, criteria, above=above, name="bending")
            if lp.max_phase_loss_deg <= max_loss:
                break
        if lp.max_phase_loss_deg > max_loss:
            lp = None
        if lp is not None:
            filters = (lp.spec,)
            notes.append(
                f"low-pass {lp.spec.params['omega']:.2f} rad/s (max rigid PM loss"
                f" {lp.max_phase_loss_deg:.1f}°, modes above {above:.1f} rad/s"
                f" {'met' if lp.feasible else 'not all met'})"
            )
    laws = [DesignLaw(law.gains, filters) for law in laws]
    worst: dict[str, float] = {}
    for ch, law in zip(channels, laws, strict=True):
        gm = grid_margins(ch, law, criteria)
        kinds = {m.name: m.kind for m in ch.modes.modes}
        for v in gm.verdicts:
            name = v.name.rsplit(".", 1)[0]
            if kinds.get(name) == "slosh" and v.slack < 0:
                worst[name] = min(worst.get(name, 0.0), v.slack)
    if worst:
        mode = min(worst, key=worst.get)
        use = [(ch, law) for ch, law in zip(channels, laws, strict=True)
               if any(m.name == mode for m in ch.modes.modes)]  # fmt: skip
        nd = design_notch([c for c, _ in use], [lw for _, lw in use], criteria, mode=mode, name="slosh")
        filters = (*filters, nd.spec)
        notes.append(f"notch on {mode}: {nd.note}")
    return filters, tuple(notes)


def _blend_linear(left: int, right: int, lam: float):
    def blend(table):
        return (1.0 - lam) * table[left] + lam * table[right]

    return blend


def _blend_pchip(rows: Sequence[int], times: np.ndarray, t: float):
    rows = list(rows)

    def blend(table):
        return scipy.interpolate.PchipInterpolator(times, table[rows], axis=0)(t)

    return blend


# ----------------------------------------------------------------------------- the design
def design_vehicle(vehicle: Vehicle, *, options: DesignOptions | None = None) -> VehicleDesign:
    """Design gains, filters and a schedule for ``vehicle`` (module docstring).

    The vehicle's own gains and schedule are ignored ("starting from no gains"); its sensors,
    rate blend, actuator, delay and criteria are used as given.

    Raises
    ------
    ModelError
        Invalid options, or a loop that cannot be built.
    """
    start = time.perf_counter()
    opt = options or DesignOptions()
    crit = vehicle.criteria
    structure = _structure(opt)
    need_accel = opt.variant != "attitude"
    times = np.asarray(vehicle.times)
    K = len(vehicle.slices)
    chans: dict[str, list[LoopChannels]] = {
        a: [
            loop_channels(vehicle, s, axis=a, options=opt.loop, accelerometer=need_accel,
                          drift_frequency=opt.drift_frequency)  # fmt: skip
            for s in vehicle.slices
        ]
        for a in opt.axes
    }
    flat = [ch for a in opt.axes for ch in chans[a]]
    cands = [_candidates(ch.rigid, opt.targets) for ch in flat]
    notes: list[str] = []
    if opt.filters == "keep":
        filters0 = tuple(vehicle.controller.filters)
    elif opt.filters == "auto":
        first = [c[len(c) // 2] for c in cands]
        filters0, fnotes = auto_filters(flat, first, crit, structure=structure)
        notes.extend(fnotes)
    else:
        filters0 = tuple(opt.filters)
    t_ = opt.targets
    rows = []
    for ch, cand in zip(flat, cands, strict=True):
        g, _ = initial_gains(ch, filters0, structure, crit, cand, min_frequency=t_.min_frequency,
                             zeta_range=t_.zeta_range)  # fmt: skip
        rows.append(g)
    table0 = np.array(rows)
    placements = [structure.gains(r, ch.rigid) for r, ch in zip(table0, flat, strict=True)]
    points = [DesignPoint.at_row(ch, r) for r, ch in enumerate(flat)]
    mids = _midpoints(vehicle, per_interval=opt.per_interval) if opt.per_interval else ()
    mid_pool = {}
    reserves = [0.0] * len(points)
    fparams = FilterParameters.tune_all(filters0) if opt.tune_filters else FilterParameters.fixed(filters0)
    result: RefineResult | None = None
    designed = vehicle
    checks: tuple[PointCheck, ...] = ()
    rounds = 0
    table = table0
    for rounds in range(1, max(1, opt.rounds) + 1):
        result = _solve(opt, points, fparams, structure, table, crit, reserves)
        table = result.table
        filters = result.filters
        schedule = _schedule(opt, times, flat, structure, table, K)
        designed = with_schedule(vehicle, schedule, filters)
        # surrogate check of the mid-points: failing ones join the design
        added = _add_midpoints(opt, vehicle, designed, mids, mid_pool, points, reserves, flat, K,
                               times, structure, crit)  # fmt: skip
        if added:
            result = _solve(opt, points, fparams.rebase(filters), structure, table, crit, reserves)
            table, filters = result.table, result.filters
            schedule = _schedule(opt, times, flat, structure, table, K)
            designed = with_schedule(vehicle, schedule, filters)
        checks = check_design(designed, axes=opt.axes, per_interval=opt.per_interval,
                              drift_frequency=opt.drift_frequency, options=opt.loop)  # fmt: skip
        bad = [c for c in checks if c.skipped is None and not c.passed]
        if not bad or rounds == opt.rounds:
            break
        grew = _raise_reserves(bad, points, reserves, result, vehicle, mids, mid_pool, flat, K,
                               times, structure, opt)  # fmt: skip
        if not grew:
            break
        fparams = fparams.rebase(filters)
    slices = []
    for r, ch in enumerate(flat):
        slices.append(
            SliceDesign(ch.slice_name, ch.t, ch.axis, ch.rigid, placements[r],
                        structure.gains(table[r], ch.rigid))  # fmt: skip
        )
    feasible = bool(result is not None and result.stage1_slack >= 0.0)
    if not feasible:
        notes.append(
            "targets infeasible for this structure on the surrogate: closest design returned"
        )
    return VehicleDesign(
        vehicle=designed,
        options=opt,
        filters=tuple(designed.controller.filters),
        schedule=designed.controller.schedule,
        slices=tuple(slices),
        checks=checks,
        feasible=feasible,
        rounds=rounds,
        elapsed=time.perf_counter() - start,
        notes=tuple(notes),
    )


def _solve(opt, points, fparams, structure, table, crit, reserves):
    t_ = opt.targets
    if opt.method == "convex":
        from .convex import convex_refine

        return convex_refine(points, fparams, structure, table, crit, reserve=opt.reserve,
                             point_reserves=reserves, min_frequency=t_.min_frequency,
                             zeta_range=t_.zeta_range, objective=opt.objective)  # fmt: skip
    return refine(points, fparams, structure, table, crit, objective=opt.objective,
                  reserve=opt.reserve, point_reserves=reserves, min_frequency=t_.min_frequency,
                  zeta_range=t_.zeta_range)  # fmt: skip


def _schedule(opt, times, flat, structure, table, K) -> GainSchedule:
    per_axis = {}
    for a_i, axis in enumerate(opt.axes):
        per_axis[axis] = [
            structure.gains(table[a_i * K + k], flat[a_i * K + k].rigid) for k in range(K)
        ]
    return build_schedule(times, per_axis, interpolation=opt.interpolation)


def _mid_point(opt, m, axis, a_i, K, times, vehicle, mid_pool):
    key = (m.t, axis)
    if key in mid_pool:
        return mid_pool[key]
    ch = loop_channels(vehicle, m.time_slice, axis=axis, options=opt.loop,
                       accelerometer=opt.variant != "attitude",
                       drift_frequency=opt.drift_frequency)  # fmt: skip
    if opt.interpolation == "linear":
        rows = (a_i * K + m.left, a_i * K + m.right)
        blend = _blend_linear(a_i * K + m.left, a_i * K + m.right, m.fraction)
    else:
        rows = tuple(range(a_i * K, (a_i + 1) * K))
        blend = _blend_pchip(rows, times, m.t)
        near = range(max(0, m.left - 1), min(K, m.right + 2))
        rows = tuple(a_i * K + k for k in near)
    point = DesignPoint(ch, rows, blend, "midpoint", ch.slice_name)
    mid_pool[key] = point
    return point


def _add_midpoints(opt, vehicle, designed, mids, mid_pool, points, reserves, flat, K, times,
                   structure, crit) -> bool:  # fmt: skip
    added = False
    in_design = {id(p) for p in points}
    for m in mids:
        if m.time_slice is None:
            continue
        for a_i, axis in enumerate(opt.axes):
            p = _mid_point(opt, m, axis, a_i, K, times, vehicle, mid_pool)
            if id(p) in in_design:
                continue
            from ..blocks import gains_at

            g = gains_at(designed.controller, axis, t=m.t, outside="hold")
            law = DesignLaw(g, designed.controller.filters)
            if grid_margins(p.channels, law, crit).merit < opt.reserve:
                points.append(p)
                reserves.append(0.0)
                added = True
    return added


def _raise_reserves(bad, points, reserves, result, vehicle, mids, mid_pool, flat, K, times,
                    structure, opt) -> bool:  # fmt: skip
    grew = False
    by_key = {}
    for k, p in enumerate(points):
        by_key[(p.channels.slice_name, p.channels.axis)] = k
    for c in bad:
        k = by_key.get((c.label, c.axis))
        if k is None and c.kind == "midpoint":
            m = next((m for m in mids if abs(m.t - c.t) < 1e-9), None)
            if m is None or m.time_slice is None:
                continue
            a_i = opt.axes.index(c.axis)
            p = _mid_point(opt, m, c.axis, a_i, K, times, vehicle, mid_pool)
            points.append(p)
            reserves.append(0.0)
            grew = True
            continue
        if k is None:
            continue
        sur = result.margins[k].worst.slack if k < len(result.margins) and result.margins[k].worst else 0.0
        gap = max(0.0, sur - (c.slack if np.isfinite(c.slack) else -1.0))
        reserves[k] = reserves[k] + gap + 0.01
        grew = True
    return grew
