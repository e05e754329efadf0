"""Margins of a vehicle's TVC loops, slice by slice and axis by axis.

For each slice and axis: assemble the standard loop (:func:`rocketlin.loops.tvc_loop`), give the
classifier the loop's bending modes (those with shape content in the axis plane: t_z, r_y for
pitch; t_y, r_z for yaw) and slosh modes (the slice's tanks), and run
:func:`rocketlin.analysis.stability_margins` against the vehicle's criteria. A slice that fails
(bad data, an unbuildable model) is recorded with its error; the others are still computed.

Crossings below ``drift_frequency`` (default 0.1 rad/s) are classified as drift-loop crossings,
not rigid-body margins: the rigid-body crossover of a launch vehicle lies at 1–4 rad/s and its
aerodynamic gain-reduction crossing near √μ_α (domain.md §7), while the translation (drift)
dynamics live at a_x/V and below — a few hundredths of a rad/s over most of the flight.

**Sampled loops.** In an exact sampled-data loop (``sampling='exact'``, L in z) a mode at ω_i
above the Nyquist frequency π/T appears folded at its alias ω_a = |ω_i − k·ω_s|, ω_s = 2π/T, k
the nearest integer to ω_i/ω_s (the pole e^{s_i T} is the same for s_i and s_i − jkω_s).
:func:`fold_modes` gives the classifier the mode under its own name at ω_a and keeps the original
frequency in :attr:`SliceMargins.aliases`. Its band is the classifier's usual one around ω_a with
the mode's own damping ratio ζ_i: the folded pole keeps its real part −ζ_iω_i, so its damping
ratio at ω_a is ζ_iω_i/ω_a, which would widen the band over the whole control band for a mode
folded near 0 (a mode near a multiple of the sample rate) and swallow the rigid crossings; such
a mode is reported as a lobe at ω_a instead. A mode at an exact multiple of ω_s (ω_a = 0) is
invisible at the sample instants and is not classified.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import RocketlinError
from ..loops import LoopOptions, tvc_loop
from ..vehicle.model import AxisGains, TimeSlice, Vehicle
from ._results import ToDict
from .classify import LoopMode, LoopModes
from .margins import MarginReport, stability_margins

__all__ = [
    "SliceMargins",
    "loop_modes",
    "fold_modes",
    "slice_margins",
    "vehicle_margins",
    "DRIFT_FREQUENCY",
]

DRIFT_FREQUENCY = 0.1
"""rad/s: default boundary below which crossings belong to the drift loop."""

_PLANE_DOFS = {"pitch": (2, 4), "yaw": (1, 5), "roll": (3,)}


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
    """

    vehicle: str
    slice_name: str
    t: float
    axis: str
    report: MarginReport | None
    error: str | None
    n_states: int = 0
    delay: float = 0.0
    gains: AxisGains | None = None
    sampling: str = ""
    aliases: tuple[tuple[str, float, float], ...] = ()

    @property
    def passed(self) -> bool:
        """True when the loop was analysed, is stable and meets every criterion."""
        return self.report is not None and self.report.passed


def loop_modes(
    time_slice: TimeSlice, axis: str, *, drift_frequency: float = DRIFT_FREQUENCY
) -> LoopModes:
    """Modes with content in the ``axis`` plane plus the slice's slosh tanks.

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
    return LoopModes(fem + slosh, drift_frequency=drift_frequency)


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
    axis: str = "pitch",
    options: LoopOptions | None = None,
    dispersed: bool = False,
    drift_frequency: float = DRIFT_FREQUENCY,
) -> SliceMargins:
    """Margins of ``axis`` at ``time_slice``; a rocketlin error is recorded, not raised."""
    try:
        loop = tvc_loop(vehicle, time_slice, axis=axis, options=options)
        modes = loop_modes(time_slice, axis, drift_frequency=drift_frequency)
        # classify only the modes the plant kept (mode truncation, slosh switched off)
        kept = [
            m
            for m in modes.modes
            if any(c.startswith(f"{m.name}.") for c in loop.plant.coordinates)
        ]
        modes = dataclasses.replace(modes, modes=tuple(kept))
        modes, aliases = fold_modes(modes, loop.system.dt)
        report = stability_margins(
            loop.system,
            delay=loop.delay,
            modes=modes,
            criteria=vehicle.criteria,
            dispersed=dispersed,
        )
    except RocketlinError as exc:
        return SliceMargins(vehicle.name, time_slice.name, time_slice.t, axis, None, str(exc))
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
    )


def vehicle_margins(
    vehicle: Vehicle,
    *,
    axes: Sequence[str] = ("pitch", "yaw"),
    slices: Iterable[TimeSlice] | None = None,
    options: LoopOptions | None = None,
    dispersed: bool = False,
    drift_frequency: float = DRIFT_FREQUENCY,
    progress: Callable[[SliceMargins], None] | None = None,
) -> tuple[SliceMargins, ...]:
    """Margins of every (slice, axis), slices in flight order; ``progress`` is called after each."""
    out = []
    for s in vehicle.slices if slices is None else slices:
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
