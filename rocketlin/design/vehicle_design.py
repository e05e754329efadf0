"""Design a whole vehicle: per-slice gains, shared filters, a gain schedule, verified everywhere.

:func:`design_vehicle` runs the preliminary TVC design of docs/theory/design.md, docs/theory/scheduling.md end to end:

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

7. **Scheduled filters** (``schedule_filters=True``): the filters' frequencies are tabulated
   against flight time on the tracked bending frequencies, optionally with notches added on
   named modes (:mod:`rocketlin.design.filter_schedule`); gains and damping ratios are refined
   again with every mid-point in the design and the engine verifies; kept when it ranks higher.

8. **Robust stage** (``design_vehicle(..., dispersed=cases)``): the hardest dispersed cases of
   each slice and axis (smallest surrogate merit against the dispersed criteria) become design
   points tied to their slice's gains; refinement and engine verification again; kept when
   every nominal point passes and more dispersed cases meet the dispersed criteria.

The requirements come from the vehicle's criteria: the margins, and the minimum rigid crossover
of each flight phase (``Criteria.min_crossover``), a constraint of the refinement (surrogate
verdict ``rigid_crossover``) and a verdict of the verification at every slice and mid-point.

The driver is a sequence of stage functions over a frozen :class:`_Context` (options, vehicle,
loops, mid-points) and a :class:`_Run` state (filters, gain table, design points, reserves).

Targets that cannot be met with the chosen structure are reported, not hidden: the design
returned is the closest one found (the smallest worst violation), with the binding criterion.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import scipy.interpolate

from .._frozen import value_object
from ..axes import PLANAR_AXES, PlanarAxis
from ..errors import ModelError
from ..loops import LoopOptions
from ..vehicle.model import AxisGains, FilterSpec, GainSchedule, TimeSlice, Vehicle
from ._results import ToDict
from .channels import LoopChannels, loop_channels
from .filter_schedule import schedule_filters
from .law import DesignLaw, with_drift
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


@value_object
@dataclass(frozen=True, kw_only=True)
class DesignTargets:
    """Rigid-body targets of the placement and bounds kept by the refinement.

    Attributes
    ----------
    omega_c : float or None
        Rigid closed-loop frequency target, rad/s (None: candidates per slice, module docstring).
    zeta : float
        Rigid closed-loop damping ratio target, dimensionless.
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


@value_object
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
        Target α/α_w of the load-relief variant, dimensionless ratio.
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
    schedule_filters : bool
        Try filters scheduled on the tracked bending frequencies after the shared-filter
        design (module docstring, step 7); kept when the engine ranks them higher.
    notches : tuple of str
        Bending modes (``'bend1'``) to add a scheduled notch on in that step.
    robust_cases : int
        Dispersed design points per slice and axis added in each round of the robust stage
        (with ``design_vehicle(..., dispersed=)``; module docstring, step 8).
    robust_rounds : int
        Rounds of the robust stage.
    """

    method: Literal["pd", "convex"] = "pd"
    objective: Literal["bandwidth", "margin"] = "bandwidth"
    axes: tuple[PlanarAxis, ...] = PLANAR_AXES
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
    schedule_filters: bool = True
    notches: tuple[str, ...] = ()
    robust_cases: int = 8
    robust_rounds: int = 2

    def __post_init__(self) -> None:
        object.__setattr__(self, "axes", tuple(self.axes))
        object.__setattr__(self, "notches", tuple(self.notches))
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
        bad = [a for a in self.axes if a not in PLANAR_AXES]
        if bad or not self.axes:
            raise ModelError(f"DesignOptions.axes: 'pitch' and/or 'yaw'; got {self.axes}")


@value_object
@dataclass(frozen=True)
class SliceDesign(ToDict):
    """Design of one axis at one slice.

    Attributes
    ----------
    slice_name, axis : str
    t : float
        Flight time, s.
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


@value_object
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
                dict(
                    kind=f.kind,
                    path=f.path,
                    name=f.name,
                    **{k: _plain_param(v) for k, v in f.params.items()},
                )
                for f in self.filters
            ],  # fmt: skip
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


def _plain_param(v):
    if hasattr(v, "keys"):  # scheduled: times, values, interpolation, outside
        return {
            k: (np.asarray(x).tolist() if k in ("times", "values") else x) for k, x in v.items()
        }
    return v


# ----------------------------------------------------------------------------- design state
@dataclass(frozen=True)
class _Context:
    """What every stage reads and none changes: options, vehicle, loops, mid-points."""

    opt: DesignOptions
    vehicle: Vehicle
    structure: GainStructure
    flat: tuple[LoopChannels, ...]
    cands: tuple
    mids: tuple
    mid_pool: dict = field(default_factory=dict, compare=False)

    @property
    def crit(self):
        return self.vehicle.criteria

    @property
    def times(self) -> np.ndarray:
        return np.asarray(self.vehicle.times)

    @property
    def K(self) -> int:
        return len(self.vehicle.slices)


@dataclass
class _Run:
    """One design run: filters, gain table, design points and their reserves, last result."""

    filters: tuple[FilterSpec, ...]
    table0: np.ndarray
    table: np.ndarray
    points: list
    reserves: list
    fparams: FilterParameters
    designed: Vehicle
    result: RefineResult | None = None
    what: str = ""
    merits: np.ndarray | None = None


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
def design_vehicle(
    vehicle: Vehicle,
    *,
    options: DesignOptions | None = None,
    dispersed: Mapping[int, Sequence[tuple[Vehicle, TimeSlice]]] | None = None,
) -> VehicleDesign:
    """Design gains, filters and a schedule for ``vehicle`` (module docstring).

    The vehicle's own gains and schedule are ignored ("starting from no gains"); its sensors,
    rate blend, actuator, delay and criteria (with the minimum rigid crossover of each flight
    phase, ``Criteria.min_crossover``) are used as given.

    Parameters
    ----------
    vehicle : Vehicle
    options : DesignOptions, optional
    dispersed : mapping of slice index → sequence of (Vehicle, TimeSlice), optional
        Dispersed cases of each slice (e.g. :func:`rocketlin.dispersions.design_cases`): the
        robust stage (module docstring, step 8) constrains the design at the
        ``options.robust_cases`` hardest of them per slice and axis against the dispersed
        criteria.

    Raises
    ------
    ModelError
        Invalid options, or a loop that cannot be built.
    """
    start = time.perf_counter()
    ctx = _context(vehicle, options or DesignOptions())
    notes: list[str] = []
    runs = _search_starts(ctx, _starting_filters(ctx))
    run = max(runs, key=lambda r: r.result.worst_slack)
    notes.append(f"start kept ({runs.index(run) + 1} of {len(runs)} tried): {run.what}")
    checks, rounds = _verify_rounds(ctx, run)
    if ctx.opt.method == "convex":
        run, checks, note = _convex_stage(ctx, run, checks)
        notes.append(note)
    if ctx.opt.schedule_filters:
        run, checks, note = _scheduled_filter_stage(ctx, run, checks)
        notes.append(note)
    if dispersed:
        run, checks, note = _robust_stage(ctx, run, checks, dispersed)
        notes.append(note)
    return _result(ctx, run, checks, rounds, notes, time.perf_counter() - start)


def _context(vehicle: Vehicle, opt: DesignOptions) -> _Context:
    """Stage 1: the loops split into channels, placement candidates, mid-points."""
    need_accel = opt.variant != "attitude"
    flat = tuple(
        loop_channels(
            vehicle,
            s,
            axis=a,
            options=opt.loop,
            accelerometer=need_accel,
            drift_frequency=opt.drift_frequency,
        )  # fmt: skip
        for a in opt.axes
        for s in vehicle.slices
    )
    cands = tuple(placement_candidates(ch.rigid, opt.targets) for ch in flat)
    mids = _midpoints(vehicle, per_interval=opt.per_interval) if opt.per_interval else ()
    return _Context(opt, vehicle, _structure(opt), flat, cands, tuple(mids))


def _start_gains(ctx: _Context, filters) -> tuple[np.ndarray, np.ndarray]:
    """Per-row placement gains (polished on the full loop) and their merits."""
    t_ = ctx.opt.targets
    rows, merits = [], []
    for ch, cand in zip(ctx.flat, ctx.cands, strict=True):
        g, gm = initial_gains(ch, filters, ctx.structure, ctx.crit, cand,
                              min_frequency=t_.min_frequency, zeta_range=t_.zeta_range)  # fmt: skip
        rows.append(g)
        merits.append(gm.merit)
    return np.array(rows), np.array(merits)


def _starting_filters(ctx: _Context) -> list[tuple[tuple[FilterSpec, ...], tuple[str, ...]]]:
    """Stage 2: the starting filter sets (module docstring, step 3)."""
    opt = ctx.opt
    if opt.filters == "keep":
        return [(tuple(ctx.vehicle.controller.filters), ("filters: the vehicle's",))]
    if opt.filters != "auto":
        return [(tuple(opt.filters), ("filters: as given",))]
    typical = [
        place_pd(ch.rigid, omega_c=max(1.5 * np.sqrt(max(ch.rigid.mu_alpha, 0.0)), 1.0), zeta=0.7)
        for ch in ctx.flat
    ]
    return [
        auto_filters(
            list(ctx.flat), typical, ctx.crit, structure=ctx.structure, keep_phase_stabilised=n
        )  # fmt: skip
        for n in (0, 1)
    ]


def _search_starts(ctx: _Context, start_filters) -> list[_Run]:
    """Stage 3: refine from each start in turn (the first set after a global filter search on
    its hardest loop, then the sets as they are) until one meets every criterion on the
    surrogate; returns every run tried, in order."""
    opt, t_ = ctx.opt, ctx.opt.targets
    queue = []
    first, first_notes = start_filters[0]
    table, merits = _start_gains(ctx, first)
    if opt.tune_filters and first and merits.min() < opt.reserve:
        k = int(np.argmin(merits))
        fde = global_filters(ctx.flat[k], _tunable(ctx, first), ctx.structure,
                             ctx.crit, table[k], min_frequency=t_.min_frequency,
                             zeta_range=t_.zeta_range)  # fmt: skip
        queue.append((fde, f"{'; '.join(first_notes)}; then searched globally on"
                           f" {ctx.flat[k].slice_name} {ctx.flat[k].axis}", None, None))  # fmt: skip
    queue.append((first, "; ".join(first_notes) or "no filters", table, merits))
    queue += [(f, "; ".join(n) or "no filters", None, None) for f, n in start_filters[1:]]
    runs, seen = [], set()
    for filters, what, tab, mer in queue:
        key = tuple((f.kind, repr(sorted((k, _plain_param(v)) for k, v in f.params.items())))
                    for f in filters)  # fmt: skip
        if key in seen:
            continue
        seen.add(key)
        if tab is None:
            tab, mer = _start_gains(ctx, filters)
        run = _new_run(ctx, filters, tab, what=what, merits=mer)
        _solve(ctx, run)
        runs.append(run)
        if run.result.worst_slack >= 0.0:
            break
    return runs


def _tunable(ctx: _Context, filters) -> FilterParameters:
    """Every filter parameter free; below 0.9·π/T on sampled channels (digital filters)."""
    periods = [ch.sample_period for ch in ctx.flat if ch.sample_period is not None]
    top = 0.9 * np.pi / min(periods) if periods else None
    return FilterParameters.tune_all(filters, omega_max=top)


def _new_run(ctx: _Context, filters, table, *, what: str = "", merits=None) -> _Run:
    filters = tuple(filters)
    table = np.asarray(table)
    fparams = (_tunable(ctx, filters) if ctx.opt.tune_filters
               else FilterParameters.fixed(filters))  # fmt: skip
    return _Run(
        filters=filters,
        table0=table,
        table=table,
        points=[DesignPoint.at_row(ch, r) for r, ch in enumerate(ctx.flat)],
        reserves=[0.0] * len(ctx.flat),
        fparams=fparams,
        designed=ctx.vehicle,
        what=what,
        merits=merits,
    )


def _verify_rounds(ctx: _Context, run: _Run) -> tuple[tuple[PointCheck, ...], int]:
    """Stage 4: engine verification; points the surrogate passed but the engine did not get an
    extra reserve, failing mid-points join the design; up to ``rounds`` times."""
    opt = ctx.opt
    checks: tuple[PointCheck, ...] = ()
    rounds = 0
    for rounds in range(1, max(1, opt.rounds) + 1):
        checks = _check(ctx, run.designed)
        bad = [c for c in checks if c.skipped is None and not c.passed]
        if not bad or rounds == opt.rounds or not _raise_reserves(ctx, run, bad):
            break
        _solve(ctx, run)
    return checks, rounds


def _check(ctx: _Context, designed: Vehicle) -> tuple[PointCheck, ...]:
    opt = ctx.opt
    return check_design(designed, axes=opt.axes, per_interval=opt.per_interval,
                        drift_frequency=opt.drift_frequency, options=opt.loop)  # fmt: skip


def _result(ctx: _Context, run: _Run, checks, rounds: int, notes, elapsed: float) -> VehicleDesign:
    """Last stage: per-slice designs, feasibility and notes into a :class:`VehicleDesign`."""
    opt, structure = ctx.opt, ctx.structure
    slices = tuple(
        SliceDesign(
            ch.slice_name,
            ch.t,
            ch.axis,
            ch.rigid,
            with_drift(ch, structure.gains(run.table0[r], ch.rigid)),
            with_drift(ch, structure.gains(run.table[r], ch.rigid)),
        )  # fmt: skip
        for r, ch in enumerate(ctx.flat)
    )
    result = run.result
    feasible = bool(result is not None and result.worst_slack >= -opt.reserve)
    notes = list(notes)
    if not feasible:
        notes.append(
            "targets infeasible for this structure on the surrogate: closest design returned"
        )
    designed = run.designed
    return VehicleDesign(
        vehicle=designed,
        options=opt,
        filters=tuple(designed.controller.filters),
        schedule=designed.controller.schedule,
        slices=slices,
        checks=checks,
        feasible=feasible,
        rounds=rounds,
        elapsed=elapsed,
        notes=tuple(n for n in notes if n),
    )


# ----------------------------------------------------------------------------- refinement
def _solve_once(ctx: _Context, run: _Run) -> None:
    opt, t_ = ctx.opt, ctx.opt.targets
    try:
        fparams = run.fparams.rebase(run.filters)
    except ModelError:  # the convex numerator step replaced the command filters
        fparams = FilterParameters.fixed(run.filters)
    run.result = refine(run.points, fparams, ctx.structure, run.table, ctx.crit,
                        objective=opt.objective, reserve=opt.reserve,
                        point_reserves=run.reserves, min_frequency=t_.min_frequency,
                        zeta_range=t_.zeta_range)  # fmt: skip
    run.table, run.filters = run.result.table, run.result.filters
    run.designed = with_schedule(ctx.vehicle, _schedule(ctx, run.table), run.filters)


def _solve(ctx: _Context, run: _Run) -> None:
    """Refine, then add the mid-points the surrogate finds failing and refine again."""
    _solve_once(ctx, run)
    if _add_midpoints(ctx, run):
        _solve_once(ctx, run)


def _schedule(ctx: _Context, table) -> GainSchedule:
    per_axis = {}
    K = ctx.K
    for a_i, axis in enumerate(ctx.opt.axes):
        rows = [ctx.flat[a_i * K + k] for k in range(K)]
        per_axis[axis] = [  # the drift gains held at each slice go into the schedule as flown
            with_drift(ch, ctx.structure.gains(table[a_i * K + k], ch.rigid))
            for k, ch in enumerate(rows)
        ]
    return build_schedule(ctx.times, per_axis, interpolation=ctx.opt.interpolation)


def _mid_point(ctx: _Context, m, axis: str) -> DesignPoint:
    """The design point of mid-point ``m`` on ``axis`` (its gains the schedule's interpolation
    of the neighbouring rows); cached on the context."""
    key = (m.t, axis)
    if key in ctx.mid_pool:
        return ctx.mid_pool[key]
    opt, K = ctx.opt, ctx.K
    a_i = opt.axes.index(axis)
    ch = loop_channels(ctx.vehicle, m.time_slice, axis=axis, options=opt.loop,
                       accelerometer=opt.variant != "attitude",
                       drift_frequency=opt.drift_frequency)  # fmt: skip
    if opt.interpolation == "linear":
        rows = (a_i * K + m.left, a_i * K + m.right)
        blend = _blend_linear(a_i * K + m.left, a_i * K + m.right, m.fraction)
    else:
        blend = _blend_pchip(tuple(range(a_i * K, (a_i + 1) * K)), ctx.times, m.t)
        near = range(max(0, m.left - 1), min(K, m.right + 2))
        rows = tuple(a_i * K + k for k in near)
    point = DesignPoint(ch, rows, blend, "midpoint", ch.slice_name)
    ctx.mid_pool[key] = point
    return point


def _add_midpoints(ctx: _Context, run: _Run) -> bool:
    """Mid-points the surrogate finds failing with the current schedule join the design."""
    from ..blocks import gains_at

    added = False
    in_design = {id(p) for p in run.points}
    for m in ctx.mids:
        if m.time_slice is None:
            continue
        for axis in ctx.opt.axes:
            p = _mid_point(ctx, m, axis)
            if id(p) in in_design:
                continue
            g = gains_at(run.designed.controller, axis, t=m.t, outside="hold")
            law = DesignLaw(g, run.designed.controller.filters)
            if grid_margins(p.channels, law, ctx.crit).merit < ctx.opt.reserve:
                run.points.append(p)
                run.reserves.append(0.0)
                added = True
    return added


def _raise_reserves(ctx: _Context, run: _Run, bad) -> bool:
    """Points the engine fails: more reserve where the surrogate was optimistic; failing
    mid-points not yet in the design join it. True when anything changed."""
    grew = False
    index = {(p.channels.slice_name, p.channels.axis): k for k, p in enumerate(run.points)
             if p.kind != "dispersed"}  # fmt: skip
    for c in bad:
        k = index.get((c.label, c.axis))
        if k is None:
            m = next((m for m in ctx.mids if abs(m.t - c.t) < 1e-9), None)
            if m is not None and m.time_slice is not None:
                run.points.append(_mid_point(ctx, m, c.axis))
                run.reserves.append(0.0)
                grew = True
            continue
        margins = run.result.margins
        sur = margins[k].worst.slack if k < len(margins) and margins[k].worst else 0.0
        gap = max(0.0, sur - (c.slack if np.isfinite(c.slack) else -1.0))
        run.reserves[k] += gap + 0.01
        grew = True
    return grew


# ----------------------------------------------------------------------------- later stages
def _worst(checks) -> float:
    vals = [c.slack if np.isfinite(c.slack) else -1.0 for c in checks if c.skipped is None]
    return float(min(vals, default=0.0))


def _mean_log_crossover(checks) -> float:
    vals = [np.log(c.rigid_crossover) for c in checks
            if c.skipped is None and c.kind == "slice" and np.isfinite(c.rigid_crossover)]  # fmt: skip
    return float(np.mean(vals)) if vals else -np.inf


def _describe(name: str, cs) -> str:
    n_ok = sum(c.passed for c in cs if c.skipped is None)
    n = sum(c.skipped is None for c in cs)
    bad = [f"{c.label} {c.axis} {c.binding} {c.binding_value:.2f}" for c in cs
           if c.skipped is None and not c.passed][:3]  # fmt: skip
    return (f"{name} {n_ok}/{n} loops pass, worst slack {_worst(cs):+.3f},"
            f" mean rigid crossover {np.exp(_mean_log_crossover(cs)):.3f} rad/s"
            + (f" (failing: {', '.join(bad)})" if bad else ""))  # fmt: skip


def _score(checks) -> tuple:
    """Order of merit of a verified design: loops passing, worst slack, mean crossover."""
    n_ok = sum(c.passed for c in checks if c.skipped is None)
    return (n_ok, min(_worst(checks), 0.0), _mean_log_crossover(checks))


def _convex_stage(ctx: _Context, run: _Run, checks):
    """The convex multi-slice gain design (:mod:`rocketlin.design.convex`) with the refined
    filters, started from the per-slice PD designs (each slice on its own) and with every
    mid-point a constraint. Returns the run kept (convex unless the engine finds it failing
    where the refinement passes), its checks, and a comparison of per-slice PD, convex and
    joint refinement as measured by the engine."""
    from .convex import convex_refine

    opt, t_ = ctx.opt, ctx.opt.targets
    per_slice, _ = _start_gains(ctx, run.filters)
    crun = _new_run(ctx, run.filters, per_slice, what=run.what)
    crun.table0 = run.table0
    for m in ctx.mids:
        if m.time_slice is None:
            continue
        for axis in opt.axes:
            crun.points.append(_mid_point(ctx, m, axis))
            crun.reserves.append(0.0)

    def verify(table):
        designed = with_schedule(ctx.vehicle, _schedule(ctx, table), run.filters)
        return designed, _check(ctx, designed)

    _, ps_checks = verify(per_slice)
    res = convex_refine(crun.points, FilterParameters.fixed(run.filters), ctx.structure,
                        per_slice, ctx.crit, reserve=opt.reserve, point_reserves=crun.reserves,
                        min_frequency=t_.min_frequency, zeta_range=t_.zeta_range,
                        objective=opt.objective)  # fmt: skip
    crun.result, crun.table, crun.filters = res, res.table, res.filters
    crun.designed, cchecks = verify(res.table)
    text = "; ".join([_describe("per-slice PD:", ps_checks), _describe("convex:", cchecks),
                      _describe("joint refinement:", checks)])  # fmt: skip
    ok_new = all(c.passed for c in cchecks if c.skipped is None)
    ok_old = all(c.passed for c in checks if c.skipped is None)
    if ok_new or not ok_old:
        return crun, cchecks, f"convex design kept ({res.message}). {text}"
    return (
        run,
        checks,
        f"convex design not kept (engine: fails where the refinement passes). {text}",
    )


def _scheduled_filter_stage(ctx: _Context, run: _Run, checks):
    """Filters scheduled on the tracked bending frequencies (:mod:`rocketlin.design.
    filter_schedule`, with the notches of ``DesignOptions.notches``), gains and the filters'
    damping ratios refined again from the current design with every mid-point a design point,
    verified by the engine. Kept when the engine ranks it higher (more loops passing, then a
    better worst slack, then a higher mean rigid crossover)."""
    opt = ctx.opt
    filters = schedule_filters(ctx.vehicle, run.filters, notches=opt.notches,
                               interpolation=opt.interpolation)  # fmt: skip
    if filters == run.filters:
        return run, checks, ""
    srun = _new_run(ctx, filters, run.table, what=run.what)
    srun.table0 = run.table0
    for m in ctx.mids:
        if m.time_slice is None:
            continue
        for axis in opt.axes:
            srun.points.append(_mid_point(ctx, m, axis))
            srun.reserves.append(0.0)
    _solve(ctx, srun)
    schecks, _ = _verify_rounds(ctx, srun)
    text = f"{_describe('shared filters:', checks)}; {_describe('scheduled filters:', schecks)}"
    if _score(schecks) > _score(checks):
        return srun, schecks, f"scheduled filters kept. {text}"
    return run, checks, f"scheduled filters not kept (engine ranks them lower). {text}"


def _pool_channels(ctx: _Context, dispersed) -> list[list[LoopChannels]]:
    """Channels of every dispersed case, per table row (axis-major like the slices)."""
    opt = ctx.opt
    pool: list[list[LoopChannels]] = [[] for _ in ctx.flat]
    for a_i, axis in enumerate(opt.axes):
        for k, cases in dispersed.items():
            for v_c, ts_c in cases:
                try:
                    ch = loop_channels(v_c, ts_c, axis=axis, options=opt.loop,
                                       accelerometer=opt.variant != "attitude",
                                       drift_frequency=opt.drift_frequency)  # fmt: skip
                except ModelError:
                    continue
                pool[a_i * ctx.K + int(k)].append(ch)
    return pool


def _pool_merits(ctx: _Context, run: _Run, pool) -> list[np.ndarray]:
    """Surrogate merit (≥ 0: dispersed criteria met) of each dispersed case with ``run``'s law."""
    out = []
    for r, chans in enumerate(pool):
        vals = []
        for ch in chans:
            g = ctx.structure.gains(run.table[r], ch.rigid)
            vals.append(grid_margins(ch, DesignLaw(g, run.filters), ctx.crit,
                                     dispersed=True).merit)  # fmt: skip
        out.append(np.array(vals))
    return out


def _robust_stage(ctx: _Context, run: _Run, checks, dispersed):
    """Robust design over dispersions: the ``robust_cases`` hardest dispersed cases of each
    slice and axis (smallest surrogate merit against the dispersed criteria with the current
    law) join the design as constraints on that slice's gains, with every mid-point; the
    refinement runs again from the current design and the engine verifies the nominal
    criteria. Repeated ``robust_rounds`` times with the cases then hardest; kept when every
    nominal point still passes and more dispersed cases meet their criteria on the surrogate."""
    opt = ctx.opt
    pool = _pool_channels(ctx, dispersed)
    merits0 = _pool_merits(ctx, run, pool)
    n_all = sum(m.size for m in merits0)

    def frac(merits) -> float:
        return float(sum(int(np.sum(m >= 0.0)) for m in merits) / max(n_all, 1))

    best, best_checks, best_merits = run, checks, merits0
    chosen: list[set[int]] = [set() for _ in pool]
    for _ in range(max(1, opt.robust_rounds)):
        for r, m in enumerate(best_merits):
            order = [int(i) for i in np.argsort(m, kind="stable") if int(i) not in chosen[r]]
            chosen[r].update(order[: max(0, opt.robust_cases)])
        rrun = _new_run(ctx, best.filters, best.table, what=run.what)
        rrun.table0 = run.table0
        for m in ctx.mids:
            if m.time_slice is not None:
                for axis in opt.axes:
                    rrun.points.append(_mid_point(ctx, m, axis))
                    rrun.reserves.append(0.0)
        for r, idx in enumerate(chosen):
            for i in sorted(idx):
                ch = pool[r][i]
                rrun.points.append(DesignPoint(ch, (r,), lambda table, r=r: table[r],
                                               "dispersed", f"{ch.slice_name} dispersed {i}"))  # fmt: skip
                rrun.reserves.append(0.0)
        _solve(ctx, rrun)
        rchecks, _ = _verify_rounds(ctx, rrun)
        merits = _pool_merits(ctx, rrun, pool)
        ok = all(c.passed for c in rchecks if c.skipped is None)
        if ok and frac(merits) > frac(best_merits):
            best, best_checks, best_merits = rrun, rchecks, merits
        else:
            break
    kept = best is not run
    n_pts = sum(len(c) for c in chosen)
    return (
        best,
        best_checks,
        f"robust stage {'kept' if kept else 'not kept'}: {n_pts} dispersed design points;"
        f" dispersed cases meeting the dispersed criteria on the surrogate"
        f" {100 * frac(merits0):.1f} % → {100 * frac(best_merits):.1f} % of {n_all}",
    )
