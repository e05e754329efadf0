"""Time slices between breakpoints, for verifying a gain schedule where it interpolates.

A schedule is designed at the vehicle's slices and flown everywhere in between (the project's
docs/theory/scheduling.md: margins must be verified between the breakpoints). :func:`interpolate_slice`
gives the plant at a time t between two neighbouring slices of the same configuration by the
vehicle layer's one interpolation rule (:mod:`rocketlin.vehicle.interpolation`): scalar data
linear in time, modes blended along tracked modes (degenerate pairs as subspaces), unmatched
modes kept from the nearer slice and flagged. The design layer has no rule of its own, so its
mid-point verification sees the same plant as the flight-wide margins and the simulation.

Slices of different configurations (different thrusting engines or slosh tanks: staging) have
no meaningful plant in between; :func:`midpoints` skips those intervals and reports them.

The minimum rigid crossover of the vehicle's criteria (``Criteria.min_crossover``) is a step
function of flight time; a step between two evenly spaced points would be checked by neither.
:func:`midpoints` therefore also returns a point at every phase boundary of the floor that lies
inside an interval (:func:`floor_steps`), where the stricter neighbouring floor applies.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from .._frozen import value_object
from ..errors import ModelError, VehicleDataError
from ..vehicle.interpolation import SliceInterpolator, slice_interpolator
from ..vehicle.model import TimeSlice, Vehicle
from ..vehicle.tracking import ModeTrackingWarning
from ._results import ToDict

__all__ = ["Midpoint", "floor_steps", "interpolate_slice", "midpoints", "same_configuration"]


@value_object
@dataclass(frozen=True)
class Midpoint(ToDict):
    """A verification point between slices ``left`` and ``right`` (indices into the vehicle).

    Attributes
    ----------
    t : float
        Flight time, s.
    left, right : int
        Neighbouring slice indices.
    fraction : float
        λ = (t − t_left)/(t_right − t_left), dimensionless fraction in (0, 1).
    time_slice : TimeSlice or None
        The interpolated slice; None when the interval is skipped.
    skipped : str or None
        Why no plant exists there (configuration change).
    """

    t: float
    left: int
    right: int
    fraction: float
    time_slice: TimeSlice | None
    skipped: str | None = None

    def to_dict(self) -> dict:
        """Plain data (the slice itself is summarised by its label)."""
        return {
            "t": self.t,
            "left": self.left,
            "right": self.right,
            "fraction": self.fraction,
            "label": self.time_slice.name if self.time_slice is not None else None,
            "skipped": self.skipped,
        }


def same_configuration(s0: TimeSlice, s1: TimeSlice) -> str | None:
    """None when s0 and s1 share thrusting engines and slosh tanks; otherwise the reason.

    Parameters
    ----------
    s0 : TimeSlice
        First slice.
    s1 : TimeSlice
        Second slice.

    Returns
    -------
    str or None
        None, or the configuration difference (engines or tanks) in words.
    """
    if set(s0.thrust) != set(s1.thrust):
        return (
            f"thrusting engines change between {s0.name!r} and {s1.name!r}"
            f" ({sorted(s0.thrust)} → {sorted(s1.thrust)})"
        )
    t0 = sorted(x.tank for x in s0.slosh)
    t1 = sorted(x.tank for x in s1.slosh)
    if t0 != t1:
        return f"slosh tanks change between {s0.name!r} and {s1.name!r} ({t0} → {t1})"
    return None


def _interpolator(vehicle: Vehicle) -> SliceInterpolator:
    """The vehicle layer's interpolator; tracking warnings stay recorded in its tracks."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModeTrackingWarning)
        return slice_interpolator(vehicle)


def _at(interp: SliceInterpolator, t: float, label: str | None) -> TimeSlice:
    vehicle = interp.vehicle
    times = np.asarray(vehicle.times)
    for s in vehicle.slices:
        if abs(s.t - t) <= 1e-9 * max(1.0, abs(t)):
            return s
    if not (times[0] < t < times[-1]):
        raise ModelError(
            f"{vehicle.name}: t = {t:g} s lies outside the slices' span [{times[0]:g}, {times[-1]:g}] s"
        )
    k = int(np.searchsorted(times, t)) - 1
    s0, s1 = vehicle.slices[k], vehicle.slices[k + 1]
    reason = same_configuration(s0, s1)
    if reason is not None:
        raise ModelError(f"{vehicle.name}: no plant at t = {t:g} s: {reason}")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ModeTrackingWarning)  # flagged in modes.source
            return interp.at(t, label=label or f"{s0.name}|{s1.name}@{t:g}s")
    except VehicleDataError as exc:
        raise ModelError(f"{vehicle.name}: no plant at t = {t:g} s: {exc}") from exc


def interpolate_slice(vehicle: Vehicle, t: float, *, label: str | None = None) -> TimeSlice:
    """The plant data at flight time ``t`` (s) between two slices (module docstring).

    At a slice time the slice itself is returned.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle whose slices bracket ``t``.
    t : float
        Flight time, s.
    label : str or None
        Label of the new slice (default ``<left>|<right>@<t>s`` from its neighbours' names).

    Returns
    -------
    TimeSlice
        The interpolated slice.

    Raises
    ------
    ModelError
        ``t`` outside the slices' span or equal to none of them and between two slices of
        different configurations.
    """
    return _at(_interpolator(vehicle), float(t), label)


def floor_steps(vehicle: Vehicle) -> tuple[float, ...]:
    """Flight times (s) at which the minimum rigid crossover floor of ``vehicle``'s criteria
    changes value, strictly inside the slices' span, sorted.

    A phase boundary where the floor is the same on both sides (adjacent phases with equal
    ``omega``) is no step and is left out.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle whose ``criteria.min_crossover`` phases are read.

    Returns
    -------
    tuple of float
        The step times, s.
    """
    times = np.asarray(vehicle.times, dtype=float)
    steps = vehicle.criteria.crossover_floor_steps()
    return tuple(t for t in steps if times[0] < t < times[-1])


def midpoints(
    vehicle: Vehicle, *, per_interval: int = 1, include_floor_steps: bool = True
) -> tuple[Midpoint, ...]:
    """Verification points between consecutive slices: ``per_interval`` evenly spaced ones
    (λ = i/(per_interval + 1)) and, with ``include_floor_steps``, one at every time the
    crossover floor changes (:func:`floor_steps`, module docstring) that is not already a
    point; intervals across a configuration change are skipped (their evenly spaced points
    come back with ``time_slice=None`` and the reason; a floor step there has no plant and is
    left out).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle whose slice intervals are sampled.
    per_interval : int
        Number of evenly spaced points inside each interval (≥ 1).
    include_floor_steps : bool
        Also a point at each floor step inside an interval.

    Returns
    -------
    tuple of Midpoint
        In flight order.
    """
    if int(per_interval) != per_interval or per_interval < 1:
        raise ModelError(
            f"midpoints: per_interval must be a positive integer; got {per_interval!r}"
        )
    out = []
    interp = _interpolator(vehicle)
    steps = floor_steps(vehicle) if include_floor_steps else ()
    for k in range(len(vehicle.slices) - 1):
        s0, s1 = vehicle.slices[k], vehicle.slices[k + 1]
        reason = same_configuration(s0, s1)
        span = s1.t - s0.t
        pts = [
            (lam, s0.t + lam * span)
            for lam in (i / (per_interval + 1) for i in range(1, int(per_interval) + 1))
        ]
        if reason is None:
            tol = 1e-9 * max(1.0, abs(s1.t))
            for t in steps:
                if s0.t + tol < t < s1.t - tol and all(abs(t - x) > tol for _, x in pts):
                    pts.append(((t - s0.t) / span, t))
        for lam, t in sorted(pts):
            ts = None if reason else _at(interp, float(t), None)
            out.append(Midpoint(float(t), k, k + 1, float(lam), ts, reason))
    return tuple(out)
