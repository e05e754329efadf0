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
   (:func:`~rocketlin.design.refine.refine`), maximising ``objective``; several starts are
   tried in turn (the first filter set after a global search on its hardest loop, then the
   starting sets as they are) until one meets every criterion on the surrogate.
5. **Schedule and verification.** The gains become a schedule against time
   (:mod:`rocketlin.design.schedule`); the margins engine checks every slice and mid-interval
   point (:mod:`rocketlin.design.verify`). Points the surrogate passed but the engine did not get
   an extra reserve equal to the discrepancy; failing mid-points join the design as constraints
   (their gains the schedule's interpolation of their neighbours'); this repeats up to
   ``rounds`` times.

6. **Convex stage** (``method="convex"``): with the refined filters, the convex multi-slice
   gain design of :mod:`rocketlin.design.convex`, started from per-slice PD designs (each slice
   tuned on its own) with every mid-point a constraint. It is kept unless the engine finds it
   failing where the refinement passes; a note compares per-slice PD, convex and refinement
   (loops passing, worst slack, mean rigid crossover), all as measured by the engine.

Targets that cannot be met with the chosen structure are reported, not hidden: the design
returned is the closest one found (the smallest worst violation), with the binding criterion.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import scipy.interpolate

from ..errors import ModelError
from ..loops import LoopOptions
from ..vehicle.model import AxisGains, FilterSpec, GainSchedule, Vehicle
from ._results import ToDict
from .channels import LoopChannels, loop_channels
from .law import DesignLaw
from .midpoints import midpoints as _midpoints
from .refine import DesignPoint, RefineResult, initial_gains, refine
from .rigid import RigidPlant, place_pd
from .schedule import build_schedule, with_schedule
from .starts import auto_filters, global_filters, placement_candidates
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
        Placement + numerical refinement (scipy), or that followed by the convex multi-slice
        gain design (cvxpy) from per-slice PD designs (module docstring, step 6).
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
        rad/s; crossings below it belong to the drift (translation) loop and are not rigid
        margins (the classification of :mod:`rocketlin.analysis.classify`). Drift-loop
        crossovers sit near 0.01–0.02 rad/s (lateral-velocity time constants of minutes), the
        aero phase crossover of an aero-unstable loop at 0.1–0.5 rad/s; 0.05 rad/s separates
        them for the example vehicles. The same value must be given to the margins engine
        (``slice_margins(..., drift_frequency=)``) when the design is re-analysed.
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
    drift_frequency: float = 0.05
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
                k: v
                for k, v in self.options.__dict__.items()
                if isinstance(v, str | int | float | tuple)
            },
            "filters": [
                dict(kind=f.kind, path=f.path, name=f.name, **dict(f.params)) for f in self.filters
            ],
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
            loop_channels(
                vehicle,
                s,
                axis=a,
                options=opt.loop,
                accelerometer=need_accel,
                drift_frequency=opt.drift_frequency,
            )  # fmt: skip
            for s in vehicle.slices
        ]
        for a in opt.axes
    }
    flat = [ch for a in opt.axes for ch in chans[a]]
    cands = [placement_candidates(ch.rigid, opt.targets) for ch in flat]
    notes: list[str] = []
    t_ = opt.targets
    if opt.filters == "keep":
        start_filters = [(tuple(vehicle.controller.filters), ("filters: the vehicle's",))]
    elif opt.filters == "auto":
        typical = [
            place_pd(ch.rigid, omega_c=max(1.5 * np.sqrt(max(ch.rigid.mu_alpha, 0.0)), 1.0),
                     zeta=0.7)
            for ch in flat
        ]  # fmt: skip
        start_filters = [
            auto_filters(flat, typical, crit, structure=structure, keep_phase_stabilised=n)
            for n in (0, 1)
        ]
    else:
        start_filters = [(tuple(opt.filters), ("filters: as given",))]

    def start_gains(filters):
        rows, merits = [], []
        for ch, cand in zip(flat, cands, strict=True):
            g, gm = initial_gains(ch, filters, structure, crit, cand,
                                  min_frequency=t_.min_frequency, zeta_range=t_.zeta_range)  # fmt: skip
            rows.append(g)
            merits.append(gm.merit)
        return np.array(rows), np.array(merits)

    mids = _midpoints(vehicle, per_interval=opt.per_interval) if opt.per_interval else ()
    runs = []

    def attempt(filters, what, table=None, merits=None):
        if table is None:
            table, merits = start_gains(filters)
        run = _Run(opt, vehicle, flat, structure, crit, mids, times, K, filters, table)
        run.solve()
        run.what, run.merits = what, merits
        runs.append(run)
        return run.result.worst_slack >= 0.0

    # starts in order: the first set with its filters searched globally (differential
    # evolution) on its hardest loop, then the starting sets as they are
    queue = []
    first, first_notes = start_filters[0]
    table, merits = start_gains(first)
    if opt.tune_filters and first and merits.min() < opt.reserve:
        k = int(np.argmin(merits))
        fde = global_filters(flat[k], FilterParameters.tune_all(first), structure, crit,
                             table[k], min_frequency=t_.min_frequency,
                             zeta_range=t_.zeta_range)  # fmt: skip
        queue.append((fde, f"{'; '.join(first_notes)}; then searched globally on"
                           f" {flat[k].slice_name} {flat[k].axis}", None, None))  # fmt: skip
    queue.append((first, "; ".join(first_notes) or "no filters", table, merits))
    queue += [(f, "; ".join(n) or "no filters", None, None) for f, n in start_filters[1:]]
    seen = set()
    for filters, what, tab, mer in queue:
        key = tuple((f.kind, tuple(sorted(f.params.items()))) for f in filters)
        if key in seen:
            continue
        seen.add(key)
        if attempt(filters, what, tab, mer):
            break
    run = max(runs, key=lambda r: r.result.worst_slack)
    notes.append(f"start kept ({runs.index(run) + 1} of {len(runs)} tried): {run.what}")
    checks: tuple[PointCheck, ...] = ()
    rounds = 0
    for rounds in range(1, max(1, opt.rounds) + 1):
        checks = check_design(run.designed, axes=opt.axes, per_interval=opt.per_interval,
                              drift_frequency=opt.drift_frequency, options=opt.loop)  # fmt: skip
        bad = [c for c in checks if c.skipped is None and not c.passed]
        if not bad or rounds == opt.rounds or not run.raise_reserves(bad):
            break
        run.solve()
    if opt.method == "convex":
        run, checks, cnote = _convex_stage(opt, run, checks, cands)
        notes.append(cnote)
    result, table, designed = run.result, run.table, run.designed
    placements = [structure.gains(r, ch.rigid) for r, ch in zip(run.table0, flat, strict=True)]
    slices = []
    for r, ch in enumerate(flat):
        slices.append(
            SliceDesign(
                ch.slice_name,
                ch.t,
                ch.axis,
                ch.rigid,
                placements[r],
                structure.gains(table[r], ch.rigid),
            )  # fmt: skip
        )
    feasible = bool(result is not None and result.worst_slack >= -opt.reserve)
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


def _worst(checks) -> float:
    vals = [c.slack if np.isfinite(c.slack) else -1.0 for c in checks if c.skipped is None]
    return float(min(vals, default=0.0))


def _convex_stage(opt, run, checks, cands):
    """The convex multi-slice gain design (:mod:`rocketlin.design.convex`) with the refined
    filters, started from the per-slice PD designs (each slice on its own) and with every
    mid-point a constraint. Returns the run kept (convex unless the engine finds it worse than
    the joint refinement), its checks, and a comparison of per-slice PD, convex and joint
    refinement as measured by the engine."""
    import copy

    from .convex import convex_refine

    t_ = opt.targets
    rows = []
    for ch, cand in zip(run.flat, cands, strict=True):
        g, _ = initial_gains(ch, run.filters, run.structure, run.crit, cand,
                             min_frequency=t_.min_frequency, zeta_range=t_.zeta_range)  # fmt: skip
        rows.append(g)
    per_slice = np.array(rows)
    crun = copy.copy(run)
    crun.points = [DesignPoint.at_row(ch, r) for r, ch in enumerate(run.flat)]
    crun.reserves = [0.0] * len(crun.points)
    for m in run.mids:
        if m.time_slice is None:
            continue
        for axis in opt.axes:
            crun.points.append(crun.mid_point(m, axis))
            crun.reserves.append(0.0)

    def verify(table):
        sched = _schedule(opt, run.times, run.flat, run.structure, table, run.K)
        designed = with_schedule(run.vehicle, sched, run.filters)
        return designed, check_design(designed, axes=opt.axes, per_interval=opt.per_interval,
                                      drift_frequency=opt.drift_frequency, options=opt.loop)  # fmt: skip

    _, ps_checks = verify(per_slice)
    res = convex_refine(crun.points, FilterParameters.fixed(run.filters), run.structure,
                        per_slice, run.crit, reserve=opt.reserve, point_reserves=crun.reserves,
                        min_frequency=t_.min_frequency, zeta_range=t_.zeta_range,
                        objective=opt.objective)  # fmt: skip
    crun.result, crun.table, crun.filters = res, res.table, res.filters
    crun.designed, cchecks = verify(res.table)

    def describe(name, cs):
        n_ok = sum(c.passed for c in cs if c.skipped is None)
        n = sum(c.skipped is None for c in cs)
        bad = [f"{c.label} {c.axis} {c.binding} {c.binding_value:.2f}" for c in cs
               if c.skipped is None and not c.passed][:3]  # fmt: skip
        return (f"{name} {n_ok}/{n} loops pass, worst slack {_worst(cs):+.3f},"
                f" mean rigid crossover {np.exp(_mean_log_crossover(cs)):.3f} rad/s"
                + (f" (failing: {', '.join(bad)})" if bad else ""))  # fmt: skip

    text = "; ".join([describe("per-slice PD:", ps_checks), describe("convex:", cchecks),
                      describe("joint refinement:", checks)])  # fmt: skip
    ok_new = all(c.passed for c in cchecks if c.skipped is None)
    ok_old = all(c.passed for c in checks if c.skipped is None)
    if ok_new or not ok_old:
        return crun, cchecks, f"convex design kept ({res.message}). {text}"
    return (
        run,
        checks,
        f"convex design not kept (engine: fails where the refinement passes). {text}",
    )


def _mean_log_crossover(checks) -> float:
    vals = [np.log(c.rigid_crossover) for c in checks
            if c.skipped is None and c.kind == "slice" and np.isfinite(c.rigid_crossover)]  # fmt: skip
    return float(np.mean(vals)) if vals else -np.inf


class _Run:
    """One design run from a starting filter set and gain table (module docstring, steps 4–5)."""

    def __init__(self, opt, vehicle, flat, structure, crit, mids, times, K, filters, table):
        self.opt, self.vehicle, self.flat = opt, vehicle, flat
        self.structure, self.crit, self.mids, self.times, self.K = structure, crit, mids, times, K
        self.table0 = np.asarray(table)
        self.table = self.table0
        self.filters = tuple(filters)
        self.points = [DesignPoint.at_row(ch, r) for r, ch in enumerate(flat)]
        self.reserves = [0.0] * len(self.points)
        self.fparams = (
            FilterParameters.tune_all(filters)
            if opt.tune_filters
            else FilterParameters.fixed(filters)
        )
        self.mid_pool: dict = {}
        self.result: RefineResult | None = None
        self.designed = vehicle

    def _solve_once(self):
        opt = self.opt
        try:
            fparams = self.fparams.rebase(self.filters)
        except ModelError:  # the convex numerator step replaced the command filters
            fparams = FilterParameters.fixed(self.filters)
        self.result = _solve(opt, self.points, fparams, self.structure, self.table, self.crit,
                             self.reserves)  # fmt: skip
        self.table, self.filters = self.result.table, self.result.filters
        schedule = _schedule(opt, self.times, self.flat, self.structure, self.table, self.K)
        self.designed = with_schedule(self.vehicle, schedule, self.filters)

    def solve(self):
        """Refine, then add the mid-points the surrogate finds failing and refine again."""
        self._solve_once()
        if self._add_midpoints():
            self._solve_once()

    def mid_point(self, m, axis):
        key = (m.t, axis)
        if key in self.mid_pool:
            return self.mid_pool[key]
        opt, K = self.opt, self.K
        a_i = opt.axes.index(axis)
        ch = loop_channels(self.vehicle, m.time_slice, axis=axis, options=opt.loop,
                           accelerometer=opt.variant != "attitude",
                           drift_frequency=opt.drift_frequency)  # fmt: skip
        if opt.interpolation == "linear":
            rows = (a_i * K + m.left, a_i * K + m.right)
            blend = _blend_linear(a_i * K + m.left, a_i * K + m.right, m.fraction)
        else:
            blend = _blend_pchip(tuple(range(a_i * K, (a_i + 1) * K)), self.times, m.t)
            near = range(max(0, m.left - 1), min(K, m.right + 2))
            rows = tuple(a_i * K + k for k in near)
        point = DesignPoint(ch, rows, blend, "midpoint", ch.slice_name)
        self.mid_pool[key] = point
        return point

    def _add_midpoints(self) -> bool:
        from ..blocks import gains_at

        added = False
        in_design = {id(p) for p in self.points}
        for m in self.mids:
            if m.time_slice is None:
                continue
            for axis in self.opt.axes:
                p = self.mid_point(m, axis)
                if id(p) in in_design:
                    continue
                g = gains_at(self.designed.controller, axis, t=m.t, outside="hold")
                law = DesignLaw(g, self.designed.controller.filters)
                if grid_margins(p.channels, law, self.crit).merit < self.opt.reserve:
                    self.points.append(p)
                    self.reserves.append(0.0)
                    added = True
        return added

    def raise_reserves(self, bad) -> bool:
        """Points the engine fails: more reserve where the surrogate was optimistic; failing
        mid-points not yet in the design join it. True when anything changed."""
        grew = False
        index = {(p.channels.slice_name, p.channels.axis): k for k, p in enumerate(self.points)}
        for c in bad:
            k = index.get((c.label, c.axis))
            if k is None:
                m = next((m for m in self.mids if abs(m.t - c.t) < 1e-9), None)
                if m is not None and m.time_slice is not None:
                    self.points.append(self.mid_point(m, c.axis))
                    self.reserves.append(0.0)
                    grew = True
                continue
            margins = self.result.margins
            sur = margins[k].worst.slack if k < len(margins) and margins[k].worst else 0.0
            gap = max(0.0, sur - (c.slack if np.isfinite(c.slack) else -1.0))
            self.reserves[k] += gap + 0.01
            grew = True
        return grew
