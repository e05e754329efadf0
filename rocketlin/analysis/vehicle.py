"""Margins of a vehicle's TVC loops, slice by slice and axis by axis.

For each slice and axis: assemble the standard loop (:func:`rocketlin.loops.tvc_loop`), give the
classifier the loop's bending modes (those with shape content in the axis plane: t_z, r_y for
pitch; t_y, r_z for yaw) and slosh modes (the slice's tanks), and run
:func:`rocketlin.analysis.stability_margins` against the vehicle's criteria. A slice that fails
(bad data, an unbuildable model) is recorded with its error; the others are still computed.

Crossings below ``drift_frequency`` (default 0.1 rad/s) are classified as drift-loop crossings,
not rigid-body margins: the rigid-body crossover of a launch vehicle lies at 1–4 rad/s and its
aerodynamic gain-reduction crossing near √μ_α (docs/theory/design.md), while the translation (drift)
dynamics live at a_x/V and below — a few hundredths of a rad/s over most of the flight.

**Sampled loops.** In an exact sampled-data loop (``sampling='exact'``, L in z) a mode at ω_i
above the Nyquist frequency π/T appears folded at its alias ω_a = |ω_i − k·ω_s|, ω_s = 2π/T, k
the nearest integer to ω_i/ω_s (the pole e^{s_i T} is the same for s_i and s_i − jkω_s).
:func:`fold_modes` gives the classifier the mode under its own name at ω_a and keeps the original
frequency in :attr:`SliceMargins.aliases`. The classifier finds its lobe from the loop's own
pole pair, mapped from z to s = ln z / T (folded into |Im s| ≤ π/T, the alias of the loaded
resonance; :mod:`rocketlin.analysis.classify`). The folded pole keeps its real part −ζ_iω_i, so
its damping ratio at ω_a is ζ_iω_i/ω_a: a mode folded near 0 (near a multiple of the sample rate)
is heavily damped at the sample instants, no lightly damped pair, and gets no lobe (n/a, said
so) instead of swallowing the rigid crossings. A mode at an exact multiple of ω_s (ω_a = 0) is
invisible at the sample instants and is not classified.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._frozen import value_object
from ..axes import AXES, PLANAR_AXES, Axis
from ..errors import RocketlinError, SelectionError
from ..loops import LoopOptions, TVCLoop, tvc_loop
from ..vehicle.model import AxisGains, TimeSlice, Vehicle
from ._results import ToDict
from .classify import CriterionVerdict, LoopMode, LoopModes
from .margins import MarginReport, stability_margins

__all__ = [
    "SliceMargins",
    "loop_modes",
    "fold_modes",
    "slice_margins",
    "with_crossover_floor",
    "vehicle_margins",
    "select_slices",
    "select_axes",
    "DRIFT_FREQUENCY",
    "AXES",
]

DRIFT_FREQUENCY = 0.1
"""rad/s: default boundary below which crossings belong to the drift loop."""

_PROVENANCE = ("loop", "modes", "options", "time_slice")

_PLANE_DOFS = {"pitch": (2, 4), "yaw": (1, 5), "roll": (3,)}


@value_object
@dataclass(frozen=True)
class SliceMargins(ToDict):
    """Margins of one axis at one slice.

    Attributes
    ----------
    vehicle, slice_name, axis : str
    t : float
        Flight time, s.
    report : MarginReport or None
        None when the loop could not be built or analysed (see ``error``).
    error : str or None
        The rocketlin error message for a failed slice.
    n_states : int
        States of the delay-free open loop.
    delay : float
        Pure delay in the loop, s.
    gains : AxisGains or None
    sampling : str
        Sampling model of the loop (``'half_period'``, ``'exact'``, ``'continuous'``; '' when
        the loop was not built).
    aliases : tuple of (str, float, float)
        Exact sampled loops: (mode name, ω_i rad/s, alias ω_a rad/s) of each folded mode.
    loop : TVCLoop or None
        The loop exactly as analysed (None when it could not be built). The report's charts are
        drawn from it, so a figure never shows a different loop than the margins came from.
    modes : LoopModes or None
        The modes the classifier was given (those the loop's plant kept).
    options : LoopOptions or None
        The loop options of the analysis (None: the defaults).
    time_slice : TimeSlice or None
        The slice analysed.

    The last four are what produced the result; they take no part in ``==`` and ``to_dict``.
    """

    vehicle: str
    slice_name: str
    t: float
    axis: Axis
    report: MarginReport | None
    error: str | None
    n_states: int = 0
    delay: float = 0.0
    gains: AxisGains | None = None
    sampling: str = ""
    aliases: tuple[tuple[str, float, float], ...] = ()
    loop: TVCLoop | None = field(default=None, compare=False, repr=False)
    modes: LoopModes | None = field(default=None, compare=False, repr=False)
    options: LoopOptions | None = field(default=None, compare=False, repr=False)
    time_slice: TimeSlice | None = field(default=None, compare=False, repr=False)

    def to_dict(self) -> dict[str, Any]:
        """The margins as plain Python data (without the loop, modes, options and slice)."""
        d = super().to_dict()
        for name in _PROVENANCE:
            d.pop(name, None)
        return d

    def __repr__(self) -> str:
        where = f"{self.vehicle!r}, {self.slice_name!r} (t = {self.t:g} s), {self.axis}"
        if self.report is None:
            return f"SliceMargins({where}: not analysed: {self.error})"
        return f"SliceMargins({where}: {repr(self.report)[len('MarginReport(') : -1]})"

    def _html_rows(self):
        where = f" — {self.vehicle}, {self.slice_name} (t = {self.t:g} s), {self.axis}"
        if self.report is None:
            return where + ": not analysed", [("error", self.error or "")], None
        suffix, rows, header = self.report._html_rows()
        return where + suffix, rows, header

    @property
    def passed(self) -> bool:
        """True when the loop was analysed, is stable and meets every criterion."""
        return self.report is not None and self.report.passed


def loop_modes(
    time_slice: TimeSlice,
    axis: Axis,
    *,
    drift_frequency: float = DRIFT_FREQUENCY,
    loop: TVCLoop | None = None,
) -> LoopModes:
    """Modes with content in the ``axis`` plane plus the slice's slosh tanks.

    Parameters
    ----------
    time_slice : TimeSlice
    axis : {"pitch", "yaw", "roll"}
    drift_frequency : float
        rad/s; crossings below it belong to the drift loop.
    loop : TVCLoop, optional
        Keep only the modes its plant kept (mode truncation, slosh switched off): the modes as
        the analysis classifies them.

    FEM modes declared hydroelastic (``ModeSet.kinds`` ``'slosh:<tank>'``) are judged as slosh
    modes, the others as bending modes. For roll: modes with torsion content (r_x), and no
    lateral slosh modes (they do not enter the roll loop of an axisymmetric vehicle; an
    asymmetric one shows their coupling in the loop itself, unclassified).
    """
    dofs = _PLANE_DOFS[axis]
    ms = time_slice.modes
    in_plane = (
        np.abs(ms.shapes[:, dofs, :]).max(axis=(0, 1)) > 0.0
        if ms.shapes.size
        else np.zeros(0, bool)
    )
    fem = tuple(
        LoopMode(label, "slosh" if kind.startswith("slosh:") else "bending", float(w), float(z))
        for label, kind, w, z, keep in zip(
            ms.labels, ms.kinds, ms.frequencies, ms.damping, in_plane, strict=True
        )
        if keep
    )
    slosh = tuple(
        LoopMode(f"slosh.{s.tank}", "slosh", s.frequency, s.damping) for s in time_slice.slosh
    )
    modes = fem + slosh
    if loop is not None:
        coords = loop.plant.coordinates
        modes = tuple(m for m in modes if any(c.startswith(f"{m.name}.") for c in coords))
    return LoopModes(modes, drift_frequency=drift_frequency)


def fold_modes(
    modes: LoopModes, dt: float | None
) -> tuple[LoopModes, tuple[tuple[str, float, float], ...]]:
    """The modes as a loop sampled every ``dt`` s sees them, and the folded ones (module doc).

    Returns
    -------
    (LoopModes, tuple of (name, ω_i, ω_a))
        Unchanged for ``dt`` None or modes below the Nyquist frequency.
    """
    if dt is None:
        return modes, ()
    ws = 2.0 * np.pi / dt
    kept, aliases = [], []
    for m in modes.modes:
        k = np.round(m.frequency / ws)
        alias = abs(m.frequency - k * ws)
        if k == 0:
            kept.append(m)
        elif alias > 1e-9 * m.frequency:
            kept.append(dataclasses.replace(m, frequency=float(alias)))
            aliases.append((m.name, float(m.frequency), float(alias)))
    return dataclasses.replace(modes, modes=tuple(kept)), tuple(aliases)


def slice_margins(
    vehicle: Vehicle,
    time_slice: TimeSlice,
    *,
    axis: Axis = "pitch",
    options: LoopOptions | None = None,
    dispersed: bool = False,
    drift_frequency: float = DRIFT_FREQUENCY,
) -> SliceMargins:
    """Margins of ``axis`` at ``time_slice``; a rocketlin error is recorded, not raised.

    Parameters
    ----------
    vehicle : Vehicle
    time_slice : TimeSlice
    axis : {"pitch", "yaw", "roll"}
    options : LoopOptions, optional
        Loop options (mode truncation, sensor dynamics, sampling, gains).
    dispersed : bool
        Judge against the dispersed-case criteria.
    drift_frequency : float
        rad/s; crossings below it belong to the drift loop.

    Returns
    -------
    SliceMargins
        Carries the loop, the modes, the options and the slice it was computed from.
    """
    loop = modes = None
    provenance = {"options": options, "time_slice": time_slice}
    try:
        loop = tvc_loop(vehicle, time_slice, axis=axis, options=options)
        modes = loop_modes(time_slice, axis, drift_frequency=drift_frequency, loop=loop)
        modes, aliases = fold_modes(modes, loop.system.dt)
        report = stability_margins(
            loop.system,
            delay=loop.delay,
            modes=modes,
            criteria=vehicle.criteria,
            dispersed=dispersed,
        )
        if not dispersed and axis in ("pitch", "yaw"):
            report = with_crossover_floor(report, vehicle.criteria.min_crossover_at(time_slice.t))
    except RocketlinError as exc:
        return SliceMargins(
            vehicle.name,
            time_slice.name,
            time_slice.t,
            axis,
            None,
            str(exc),
            loop=loop,
            modes=modes,
            **provenance,
        )
    return SliceMargins(
        vehicle.name,
        time_slice.name,
        time_slice.t,
        axis,
        report,
        None,
        n_states=loop.system.nstates,
        delay=loop.delay,
        gains=loop.gains,
        sampling=loop.sampling,
        aliases=aliases,
        loop=loop,
        modes=modes,
        **provenance,
    )


def with_crossover_floor(report: MarginReport, floor: float) -> MarginReport:
    """``report`` with the ``rigid_crossover`` verdict of a minimum rigid crossover ``floor``.

    ``floor`` (rad/s) is the vehicle's :meth:`~rocketlin.vehicle.model.Criteria.min_crossover_at`
    the slice time; 0 (no floor in that flight phase) returns ``report`` unchanged. The verdict
    compares the rigid gain crossover (rad/s) with the floor: a loop slower than the floor fails
    it, a loop with no rigid crossover fails it ('margin not found'), and an unstable loop makes
    it 'descriptive' like every other verdict. Applied to the nominal pitch and yaw verdicts
    (the floor is a requirement on the attitude loop's design, not a dispersed criterion).

    Parameters
    ----------
    report : MarginReport
    floor : float
        rad/s.

    Returns
    -------
    MarginReport
    """
    if not floor > 0 or not report.verdicts:
        return report
    c = report.classified
    w_c = float(c.rigid_crossover.frequency) if c is not None and c.rigid_crossover else np.nan
    note = "minimum rigid crossover of the flight phase"
    if not report.stable:
        status = "descriptive"
        note += "; closed loop unstable: descriptive only"
    elif not np.isfinite(w_c):
        status = "fail"
        note += "; no rigid gain crossover found"
    else:
        status = "pass" if w_c >= floor else "fail"
    verdict = CriterionVerdict(
        "rigid_crossover", w_c, float(floor), "rad/s", status == "pass", note, status
    )
    return dataclasses.replace(report, verdicts=(*report.verdicts, verdict))


def select_slices(vehicle: Vehicle, items: Iterable[TimeSlice | str | float] | None) -> tuple:
    """The slices of ``vehicle`` that ``items`` name, in flight order.

    Parameters
    ----------
    vehicle : Vehicle
    items : iterable of (TimeSlice, str or float), or None
        Slices, slice names, flight times (s, as numbers or text) or comma-separated lists of
        names and times. None or empty: every slice.

    Returns
    -------
    tuple of TimeSlice

    Raises
    ------
    SelectionError
        An item that names no slice of the vehicle (the message lists the slices).
    """
    if items is None:
        return tuple(vehicle.slices)
    items = list(items)
    if not items:
        return tuple(vehicle.slices)
    chosen: list = []
    for item in items:
        if isinstance(item, TimeSlice):
            chosen.append(item)
            continue
        tokens = (
            [item] if isinstance(item, int | float) else [t.strip() for t in str(item).split(",")]
        )
        for tok in tokens:
            if tok == "":
                continue
            match = [s for s in vehicle.slices if s.name == tok]
            if not match:
                try:
                    t = float(tok)
                except ValueError:
                    t = None
                if t is not None:
                    match = [s for s in vehicle.slices if abs(s.t - t) <= 1e-9 * max(1.0, abs(t))]
            if not match:
                names = ", ".join(f"{s.name} (t = {s.t:g} s)" for s in vehicle.slices)
                raise SelectionError(f"no slice {tok!r} in {vehicle.name}; slices: {names}")
            chosen += match
    ids = {id(s) for s in chosen}
    known = {id(s) for s in vehicle.slices}
    extra = [s for s in chosen if id(s) not in known]
    return tuple(s for s in vehicle.slices if id(s) in ids) + tuple(dict.fromkeys(extra))


def select_axes(axes: str | Iterable[str]) -> tuple[str, ...]:
    """Loop axes from a sequence or a comma-separated text, duplicates removed, order kept.

    Raises
    ------
    SelectionError
        Empty, or an axis that is not one of :data:`AXES`.
    """
    items = axes.split(",") if isinstance(axes, str) else list(axes)
    out = tuple(dict.fromkeys(str(a).strip() for a in items if str(a).strip()))
    bad = [a for a in out if a not in AXES]
    if bad or not out:
        raise SelectionError(
            f"axes: expected a comma-separated subset of {', '.join(AXES)}; got {axes!r}"
        )
    return out


def vehicle_margins(
    vehicle: Vehicle,
    *,
    axes: Sequence[Axis] = PLANAR_AXES,
    slices: Iterable[TimeSlice | str | float] | None = None,
    options: LoopOptions | None = None,
    dispersed: bool = False,
    drift_frequency: float = DRIFT_FREQUENCY,
    progress: Callable[[SliceMargins], None] | None = None,
) -> tuple[SliceMargins, ...]:
    """Margins of every (slice, axis): the vehicle-level pipeline behind ``rocketlin report``.

    Parameters
    ----------
    vehicle : Vehicle
    axes : sequence of {"pitch", "yaw", "roll"}
        Loops to analyse at every slice.
    slices : iterable of (TimeSlice, str or float), optional
        Slices, slice names or flight times in s (:func:`select_slices`); default every slice.
    options : LoopOptions, optional
        Loop options (mode truncation, sensor dynamics, sampling); recorded in each result.
    dispersed : bool
        Judge against the dispersed-case criteria.
    drift_frequency : float
        rad/s; crossings below it belong to the drift loop.
    progress : callable, optional
        Called with each :class:`SliceMargins` as it is finished.

    Returns
    -------
    tuple of SliceMargins
        Slices in flight order, axes in the order given; each result carries its loop.

    Raises
    ------
    SelectionError
        A slice or an axis that the vehicle does not have.

    Examples
    --------
    The quick-start vehicle's three slices, pitch and yaw: all six loops meet every criterion.

    >>> from rocketlin import load_vehicle, vehicle_margins
    >>> vehicle = load_vehicle("vehicles/quickstart.toml")
    >>> results = vehicle_margins(vehicle, slices=["max-q"])
    >>> [(r.slice_name, r.axis, r.passed) for r in results]
    [('max-q', 'pitch', True), ('max-q', 'yaw', True)]
    """
    axes = select_axes(axes)
    out = []
    for s in select_slices(vehicle, slices):
        for axis in axes:
            result = slice_margins(
                vehicle,
                s,
                axis=axis,
                options=options,
                dispersed=dispersed,
                drift_frequency=drift_frequency,
            )
            out.append(result)
            if progress is not None:
                progress(result)
    return tuple(out)
