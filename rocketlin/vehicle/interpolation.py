"""Time slices between deliveries: the one interpolation rule of rocketlin.

A vehicle file holds slices at the flight times of its FEM deliveries; the analysis needs many
more. Everything that works between slices — design mid-points (:mod:`rocketlin.design`),
flight-wide margins (:mod:`rocketlin.analysis.flight`), dispersions and simulation — takes its
slices from :class:`SliceInterpolator`, which gives a :class:`~rocketlin.vehicle.model.TimeSlice`
at any time t between two slices a (t_a) and b (t_b) of the same configuration, with
w = (t − t_a)/(t_b − t_a). **The rule:**

- **Modes** are matched between a and b by :mod:`rocketlin.vehicle.tracking`: single modes by
  the MAC assignment, clusters of (near-)degenerate modes as subspaces (principal angles), each
  match a group with an orthogonal rotation Q that turns b's basis onto a's (signs, swaps and
  the arbitrary rotation of a degenerate pair included). Per group, in the aligned basis:

  * shapes (translations and slopes at every station both slices sample) are blended linearly,
    Φ(w) = (1 − w)·Φ_a + w·Φ_b·Q;
  * the *frequency matrix* is blended linearly, Ω(w) = (1 − w)·diag(ω_a) + w·Qᵀ·diag(ω_b)·Q
    (Ω² is the modal stiffness in that basis), and the damping matrix likewise with ζ;
  * the group's modes at w are the eigenvectors V of Ω(w): frequencies its eigenvalues, shapes
    Φ(w)·V, damping diag(Vᵀ Z(w) V). For a single mode this is plain linear interpolation of
    ω, ζ and the shape along its track; at w = 0 and 1 it returns the deliveries exactly; and a
    degenerate pair delivered in any rotated basis gives the same frequencies and the same
    loop (Φ·Φᵀ is invariant). Each mode keeps the name of the track it overlaps most, so a
    mode keeps its name across a frequency crossing: interpolating "the k-th lowest mode" of
    each slice would blend two different physical modes there.

- **Unmatched modes** (no partner of at least ``min_mac`` MAC in the other delivery) never
  disappear: ``unmatched='keep'`` (default) keeps the nearer delivery's unmatched modes with
  their own frequency, damping and shapes, so the mode set is at least as rich as the poorer
  neighbour's, and the slice is flagged (:meth:`SliceInterpolator.notes`, a
  :class:`~rocketlin.vehicle.tracking.ModeTrackingWarning`, the mode set's ``source``);
  ``unmatched='raise'`` raises :class:`~rocketlin.errors.VehicleDataError` instead.
- **Trajectory and mass data** are interpolated linearly in time: Mach, q̄, airspeed, drag,
  thrust per engine, whole-vehicle mass, c.g. and inertia tensor, centre of pressure; the normal
  force slope is recomputed as N_α = q̄·S·C_Nα when the slices give C_Nα and S (it is a product
  of interpolated quantities), otherwise interpolated itself.
- **Slosh** mass, position, frequency and damping are interpolated per tank, and the pendulum
  length is recomputed from the interpolated state, L_p = a_x/ω_s², so the slice satisfies the
  loader's relation ω_s² = a_x/L_p (Abramson, NASA SP-106, ch. 6).

Linear interpolation of mass-normalised shapes leaves them normalised to first order in the
interval; the error is second order in the change of the mass distribution between deliveries
(the accuracy the tests measure against a beam FEM solved at the interpolation time).

Slices of different configuration (other engines firing, other slosh tanks, another FEM body,
no station in common) are never blended: such a pair is a *break* (staging), tracking restarts
there and a time between them raises :class:`~rocketlin.errors.VehicleDataError`.

**Events** (:func:`flight_events`) are found from the slice data: the maximum of q̄ and of
μ_α = N_α(x_cp − x_cg)/I_yy (:func:`~rocketlin.vehicle.summary.slice_summary`) by the vertex of
the parabola through the largest sample and its two neighbours, and Mach 1 by linear
interpolation (the usual slice times are listed in docs/theory/scheduling.md).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy.optimize import linear_sum_assignment

from .._frozen import value_object
from ..errors import VehicleDataError
from .model import Aero, MassProperties, ModeSet, SloshState, TimeSlice, Vehicle
from .summary import slice_summary
from .tracking import (
    ModeTrackingWarning,
    ModeTracks,
    TrackingOptions,
    align_mode_set,
    track_mode_sets,
)

__all__ = [
    "SliceInterpolator",
    "UnmatchedPolicy",
    "slice_interpolator",
    "interpolate_slice",
    "FlightEvent",
    "EventName",
    "flight_events",
    "event_slices",
    "grid_slices",
]

EventName = Literal["max_qbar", "max_mu_alpha", "mach_1"]
UnmatchedPolicy = Literal["keep", "raise"]
_EVENTS: tuple[EventName, ...] = ("max_qbar", "max_mu_alpha", "mach_1")
_TIME_ATOL = 1e-9


@value_object
@dataclass(frozen=True)
class SliceInterpolator:
    """Slices of ``vehicle`` at any flight time inside its slice span (module docstring).

    Build it with :func:`slice_interpolator`.

    Attributes
    ----------
    vehicle : Vehicle
    tracks : ModeTracks
        Mode tracks over the vehicle's slices (one delivery per slice, in slice order).
    aligned : tuple of ModeSet
        Each slice's modes in track order, sign-corrected and named after their tracks.
    breaks : tuple of float
        Slice times that start a new configuration (s).
    unmatched : {'keep', 'raise'}
        What happens to a mode with no partner in the other bracketing slice (module
        docstring).
    """

    vehicle: Vehicle
    tracks: ModeTracks
    aligned: tuple[ModeSet, ...]
    breaks: tuple[float, ...]
    unmatched: UnmatchedPolicy = "keep"

    @property
    def times(self) -> np.ndarray:
        """Slice times, s."""
        return self.vehicle.times

    @property
    def span(self) -> tuple[float, float]:
        """(first, last) slice time, s."""
        return float(self.times[0]), float(self.times[-1])

    def slice_index(self, t: float) -> int:
        """Index of the slice at time ``t`` (s), or −1 when ``t`` is not a slice time."""
        hit = np.flatnonzero(np.abs(self.times - t) <= _TIME_ATOL)
        return int(hit[0]) if hit.size else -1

    def segment(self, t: float) -> tuple[int, int]:
        """Indices (k, k+1) of the slices bracketing ``t`` (equal when ``t`` is a slice time)."""
        times = self.times
        t0, t1 = self.span
        if not (t0 - _TIME_ATOL <= t <= t1 + _TIME_ATOL):
            raise VehicleDataError(
                f"{self.vehicle.source}: t = {t:g} s lies outside the slices "
                f"({t0:g} … {t1:g} s); slices are interpolated, never extrapolated"
            )
        k = self.slice_index(t)
        if k >= 0:
            return k, k
        k = int(np.searchsorted(times, t, side="right") - 1)
        if self.tracks.segment_of(k) != self.tracks.segment_of(k + 1):
            a, b = self.vehicle.slices[k], self.vehicle.slices[k + 1]
            raise VehicleDataError(
                f"{self.vehicle.source}: t = {t:g} s lies between slices {a.name!r} "
                f"({a.t:g} s) and {b.name!r} ({b.t:g} s), which differ in configuration "
                f"({_difference(a, b)}); no interpolation across a configuration change"
            )
        return k, k + 1

    def can_interpolate(self, t: float) -> bool:
        """True when :meth:`at` can give a slice at ``t`` (s)."""
        try:
            self.segment(t)
        except VehicleDataError:
            return False
        return True

    def at(self, t: float, *, label: str = "") -> TimeSlice:
        """The slice at flight time ``t`` (s), interpolated between the bracketing slices.

        At a slice time the slice itself is returned with its modes in track order.
        """
        t = float(t)
        k, k1 = self.segment(t)
        a = self.vehicle.slices[k]
        if k == k1:
            return _replace_slice(a, modes=self.aligned[k], label=label or a.label)
        b = self.vehicle.slices[k1]
        w = (t - a.t) / (b.t - a.t)
        notes = self._unmatched_notes(k, w)
        if notes and self.unmatched == "raise":
            raise VehicleDataError(
                f"{self.vehicle.source or self.vehicle.name}: t = {t:g} s: "
                + "; ".join(notes)
                + " (slice_interpolator(..., unmatched='keep') keeps them, flagged)"
            )
        for note in notes:
            warnings.warn(f"t = {t:g} s: {note}", ModeTrackingWarning, stacklevel=2)
        modes = _blend_modes(a.modes, b.modes, self.tracks, k, w, notes)
        return _blend(a, b, modes, t, label)

    def notes(self, t: float) -> tuple[str, ...]:
        """Why the slice at ``t`` (s) is flagged: unmatched modes kept (empty when none)."""
        k, k1 = self.segment(float(t))
        if k == k1:
            return ()
        w = (float(t) - self.times[k]) / (self.times[k1] - self.times[k])
        return self._unmatched_notes(k, w)

    def _unmatched_notes(self, k: int, w: float) -> tuple[str, ...]:
        lone_a, lone_b = self.tracks.unmatched(k)
        sa, sb = self.vehicle.slices[k], self.vehicle.slices[k + 1]
        near, lone, other = (sa, lone_a, sb) if w <= 0.5 else (sb, lone_b, sa)
        dropped = lone_b if w <= 0.5 else lone_a
        out = []
        if lone:
            names = ", ".join(repr(near.modes.labels[i]) for i in lone)
            out.append(
                f"mode(s) {names} of slice {near.name!r} have no match in {other.name!r}: "
                "kept with the nearer slice's frequency and shapes"
            )
        if dropped:
            names = ", ".join(repr(other.modes.labels[i]) for i in dropped)
            out.append(
                f"mode(s) {names} of slice {other.name!r} have no match in {near.name!r}: "
                "left to the nearer slice's modes"
            )
        return tuple(out)


def slice_interpolator(
    vehicle: Vehicle,
    *,
    tracks: ModeTracks | None = None,
    options: TrackingOptions | None = None,
    masses: Sequence[np.ndarray | None] | None = None,
    unmatched: UnmatchedPolicy = "keep",
) -> SliceInterpolator:
    """An interpolator over the slices of ``vehicle``.

    Parameters
    ----------
    vehicle : Vehicle
    tracks : ModeTracks, optional
        Tracks made elsewhere (e.g. from node-level FEM deliveries with their mass) for the same
        modes, one delivery per slice in slice order. Default: tracked here from the slices'
        station shapes (unweighted MAC unless ``masses`` are given).
    options : TrackingOptions, optional
        Tracking options; configuration changes between slices are always added as breaks.
    masses : sequence of ndarray or None, optional
        Per slice, a mass weight of the station shapes (see
        :class:`~rocketlin.vehicle.tracking.ModeDelivery`).
    unmatched : {'keep', 'raise'}
        Keep unmatched modes of the nearer slice, flagged (default), or raise (module
        docstring).
    """
    if unmatched not in ("keep", "raise"):
        raise VehicleDataError(
            f"slice_interpolator: unmatched must be 'keep' or 'raise', got {unmatched!r}"
        )
    slices = vehicle.slices
    breaks = tuple(
        float(b.t) for a, b in zip(slices[:-1], slices[1:], strict=True) if _difference(a, b)
    )
    if tracks is None:
        opts = options or TrackingOptions()
        opts = TrackingOptions(
            min_mac=opts.min_mac,
            ambiguity=opts.ambiguity,
            breaks=tuple(sorted(set(opts.breaks) | set(breaks))),
            cluster_tol=opts.cluster_tol,
            warn=opts.warn,
        )
        tracks = track_mode_sets(
            [s.t for s in slices], [s.modes for s in slices], masses=masses, options=opts
        )
    else:
        if tracks.times.shape != (len(slices),) or not np.allclose(
            tracks.times, vehicle.times, atol=_TIME_ATOL
        ):
            raise VehicleDataError(
                f"{vehicle.source}: tracks at {tracks.times.tolist()} s do not match the slice "
                f"times {vehicle.times.tolist()} s"
            )
        for k in range(len(slices) - 1):
            if slices[k + 1].t in breaks and tracks.segment_of(k) == tracks.segment_of(k + 1):
                raise VehicleDataError(
                    f"{vehicle.source}: the tracks join slices {slices[k].name!r} and "
                    f"{slices[k + 1].name!r} across a configuration change "
                    f"({_difference(slices[k], slices[k + 1])}); track with a break there"
                )
    aligned = tuple(align_mode_set(s.modes, tracks, k) for k, s in enumerate(slices))
    if len(tracks.groups) != len(slices) - 1:
        raise VehicleDataError(
            f"{vehicle.source}: tracks hold {len(tracks.groups)} delivery pairs for "
            f"{len(slices)} slices"
        )
    return SliceInterpolator(
        vehicle=vehicle, tracks=tracks, aligned=aligned, breaks=breaks, unmatched=unmatched
    )


def interpolate_slice(
    vehicle: Vehicle,
    t: float,
    *,
    tracks: ModeTracks | None = None,
    label: str = "",
    unmatched: UnmatchedPolicy = "keep",
) -> TimeSlice:
    """The slice of ``vehicle`` at flight time ``t`` (s) (one-off :func:`slice_interpolator`)."""
    return slice_interpolator(vehicle, tracks=tracks, unmatched=unmatched).at(t, label=label)


# ------------------------------------------------------------------------------------ events
@value_object
@dataclass(frozen=True)
class FlightEvent:
    """A flight event found from the slice data.

    ``name`` (``'max_qbar'``, ``'max_mu_alpha'``, ``'mach_1'``), time ``t`` (s), the ``value``
    there (Pa, 1/s², 1) and its ``unit``.
    """

    name: str
    t: float
    value: float
    unit: str

    def to_dict(self) -> dict:
        """Plain-Python form."""
        return {"name": self.name, "t": self.t, "value": self.value, "unit": self.unit}


def flight_events(
    vehicle: Vehicle, *, events: Sequence[EventName] = _EVENTS
) -> tuple[FlightEvent, ...]:
    """Times of flight events from the slice data (module docstring), in time order.

    An event that the data do not contain (Mach never reaches 1) is left out.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle (its slices' q̄, μ_α and Mach).
    events : sequence of {'max_qbar', 'max_mu_alpha', 'mach_1'}
        The events to locate.

    Returns
    -------
    tuple of FlightEvent
        Event names and times (s).
    """
    unknown = [e for e in events if e not in _EVENTS]
    if unknown:
        raise VehicleDataError(f"flight_events: unknown events {unknown}; known {_EVENTS}")
    times = np.asarray(vehicle.times, dtype=float)
    out = []
    for name in events:
        if name == "max_qbar":
            t, v = _peak(times, np.array([s.qbar for s in vehicle.slices]))
            out.append(FlightEvent(name, t, v, "Pa"))
        elif name == "max_mu_alpha":
            mu = np.array([slice_summary(vehicle, s).mu_alpha for s in vehicle.slices])
            t, v = _peak(times, mu)
            out.append(FlightEvent(name, t, v, "1/s^2"))
        else:
            mach = np.array([s.mach for s in vehicle.slices])
            up = np.flatnonzero((mach[:-1] < 1.0) & (mach[1:] >= 1.0))
            if up.size:
                k = int(up[0])
                w = (1.0 - mach[k]) / (mach[k + 1] - mach[k])
                out.append(
                    FlightEvent(name, float(times[k] + w * (times[k + 1] - times[k])), 1.0, "1")
                )
    return tuple(sorted(out, key=lambda e: e.t))


def event_slices(
    interpolator: SliceInterpolator, *, events: Sequence[EventName] = _EVENTS
) -> tuple[TimeSlice, ...]:
    """Interpolated slices at :func:`flight_events`, labelled with the event names.

    Parameters
    ----------
    interpolator : SliceInterpolator
        Interpolator over the vehicle's slices.
    events : sequence of {'max_qbar', 'max_mu_alpha', 'mach_1'}
        The events.

    Returns
    -------
    tuple of TimeSlice
        In time order.
    """
    return tuple(
        interpolator.at(e.t, label=e.name.replace("_", "-"))
        for e in flight_events(interpolator.vehicle, events=events)
        if interpolator.can_interpolate(e.t)
    )


def grid_slices(
    interpolator: SliceInterpolator,
    *,
    step: float,
    t_start: float | None = None,
    t_end: float | None = None,
) -> tuple[TimeSlice, ...]:
    """Slices on the grid t_start + k·step (s) up to t_end (default: the slice span).

    Grid times that fall across a configuration change are skipped.

    Parameters
    ----------
    interpolator : SliceInterpolator
        Interpolator over the vehicle's slices.
    step : float
        Grid step, s (> 0).
    t_start : float or None
        First grid time, s (default the first slice's).
    t_end : float or None
        Last grid time, s (default the last slice's).

    Returns
    -------
    tuple of TimeSlice
        In time order.
    """
    if not step > 0:
        raise VehicleDataError(f"grid_slices: step must be a positive time in s, got {step!r}")
    t0, t1 = interpolator.span
    a = t0 if t_start is None else float(t_start)
    b = t1 if t_end is None else float(t_end)
    n = int(np.floor((b - a) / step + 1e-9))
    times = a + step * np.arange(n + 1)
    return tuple(interpolator.at(t) for t in times if interpolator.can_interpolate(t))


# ------------------------------------------------------------------------------------ helpers
def _peak(times: np.ndarray, values: np.ndarray) -> tuple[float, float]:
    """Vertex of the parabola through the largest sample and its neighbours."""
    k = int(np.argmax(values))
    if k == 0 or k == values.size - 1:
        return float(times[k]), float(values[k])
    t3, v3 = times[k - 1 : k + 2], values[k - 1 : k + 2]
    c2, c1, c0 = np.polyfit(t3 - times[k], v3, 2)
    if c2 >= 0.0:
        return float(times[k]), float(values[k])
    dt = float(np.clip(-c1 / (2.0 * c2), t3[0] - times[k], t3[2] - times[k]))
    return float(times[k] + dt), float(c0 + c1 * dt + c2 * dt * dt)


def _difference(a: TimeSlice, b: TimeSlice) -> str:
    """Why two slices are of different configuration ('' when they are alike)."""
    if set(a.thrust) != set(b.thrust):
        return f"engines firing {sorted(a.thrust)} vs {sorted(b.thrust)}"
    tanks_a, tanks_b = {s.tank for s in a.slosh}, {s.tank for s in b.slosh}
    if tanks_a != tanks_b:
        return f"slosh tanks {sorted(tanks_a)} vs {sorted(tanks_b)}"
    if a.modes.body != b.modes.body:
        return f"FEM body {a.modes.body.kind} vs {b.modes.body.kind}"
    if not set(a.modes.stations) & set(b.modes.stations):
        return "no station in common in the mode data"
    if a.modes.hydroelastic.keys() != b.modes.hydroelastic.keys():
        return (
            f"hydroelastic tanks {sorted(a.modes.hydroelastic)} vs {sorted(b.modes.hydroelastic)}"
        )
    return ""


def _side_ratio(aero: Aero) -> float:
    return aero.n_beta / aero.n_alpha if aero.n_alpha else 1.0


def _lerp(x, y, w):
    return (1.0 - w) * np.asarray(x, dtype=float) + w * np.asarray(y, dtype=float)


def _replace_slice(s: TimeSlice, *, modes: ModeSet, label: str) -> TimeSlice:
    return TimeSlice(
        t=s.t,
        mach=s.mach,
        qbar=s.qbar,
        velocity=s.velocity,
        mass=s.mass,
        thrust=s.thrust,
        drag=s.drag,
        aero=s.aero,
        slosh=s.slosh,
        modes=modes,
        label=label,
    )


def _blend_modes(
    ma: ModeSet, mb: ModeSet, tracks: ModeTracks, k: int, w: float, notes: tuple[str, ...]
) -> ModeSet:
    """The modes at fraction ``w`` between deliveries k and k+1 (module docstring)."""
    stations = tuple(s for s in ma.stations if s in mb.stations)
    sa = [ma.stations.index(s) for s in stations]
    sb = [mb.stations.index(s) for s in stations]
    pa, pb = ma.shapes[sa], mb.shapes[sb]  # (n_st, 6, n)
    freq, zeta, shapes, labels, kinds = [], [], [], [], []
    for g in tracks.groups[k]:
        ia, ib, q = list(g.modes_a), list(g.modes_b), np.asarray(g.rotation)
        phi = _lerp(pa[:, :, ia], np.einsum("pdj,jc->pdc", pb[:, :, ib], q), w)
        om = _lerp(np.diag(ma.frequencies[ia]), q.T @ np.diag(mb.frequencies[ib]) @ q, w)
        ze = _lerp(np.diag(ma.damping[ia]), q.T @ np.diag(mb.damping[ib]) @ q, w)
        v, lam = _eigen_basis(om)
        for c in range(g.size):
            freq.append(lam[c])
            zeta.append(float(v[:, c] @ ze @ v[:, c]))
            shapes.append(phi @ v[:, c])
            labels.append(tracks.labels[g.tracks[c]])
            kinds.append(ma.kinds[ia[c]])
    lone_a, lone_b = tracks.unmatched(k)
    near, lone, kk = (ma, lone_a, k) if w <= 0.5 else (mb, lone_b, k + 1)
    rows = sa if near is ma else sb
    for i in lone:
        freq.append(float(near.frequencies[i]))
        zeta.append(float(near.damping[i]))
        shapes.append(near.shapes[rows][:, :, i])
        labels.append(tracks.track_label(kk, i))
        kinds.append(near.kinds[i])
    order = np.argsort(freq, kind="stable")
    n_st = len(stations)
    arr = np.stack(shapes, axis=2) if shapes else np.zeros((n_st, 6, 0))
    source = f"{ma.source} ↔ {mb.source} (interpolated)"
    if notes:
        source += "; FLAGGED: " + "; ".join(notes)
    return ModeSet(
        frequencies=np.asarray(freq, dtype=float)[order],
        damping=np.asarray(zeta, dtype=float)[order],
        stations=stations,
        shapes=arr[:, :, order],
        labels=tuple(labels[i] for i in order),
        body=ma.body,
        source=source,
        kinds=tuple(kinds[i] for i in order),
    )


def _eigen_basis(om: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvectors V (columns in the group's column order, signs matching) and eigenvalues of
    the symmetric frequency matrix; V = I when it is diagonal to rounding."""
    n = om.shape[0]
    diag = np.diag(om)
    off = om - np.diag(diag)
    if n == 1 or np.max(np.abs(off)) <= 1e-12 * np.max(np.abs(diag)):
        return np.eye(n), diag.copy()
    lam, vec = np.linalg.eigh(0.5 * (om + om.T))
    rows, cols = linear_sum_assignment(np.abs(vec), maximize=True)
    perm = np.empty(n, dtype=int)
    perm[rows] = cols  # column c of the group takes eigenvector perm[c]
    v = vec[:, perm]
    v = v * np.where(np.diag(v) < 0.0, -1.0, 1.0)[None, :]
    return v, lam[perm]


def _blend(a: TimeSlice, b: TimeSlice, modes: ModeSet, t: float, label: str) -> TimeSlice:
    w = (t - a.t) / (b.t - a.t)
    qbar = float(_lerp(a.qbar, b.qbar, w))
    mass = MassProperties(
        mass=float(_lerp(a.mass.mass, b.mass.mass, w)),
        cg=_lerp(a.mass.cg, b.mass.cg, w),
        inertia=_lerp(a.mass.inertia, b.mass.inertia, w),
    )
    thrust = {name: float(_lerp(a.thrust[name], b.thrust[name], w)) for name in a.thrust}
    drag = float(_lerp(a.drag, b.drag, w))
    aa, ab = a.aero, b.aero
    x_cp = float(_lerp(aa.x_cp, ab.x_cp, w))
    if None not in (aa.cn_alpha, ab.cn_alpha, aa.ref_area, ab.ref_area):
        cn = float(_lerp(aa.cn_alpha, ab.cn_alpha, w))
        area = float(_lerp(aa.ref_area, ab.ref_area, w))
        ratio = _lerp(_side_ratio(aa), _side_ratio(ab), w)  # C_Nβ/C_Nα
        n_alpha = qbar * area * cn
        aero = Aero(
            n_alpha=n_alpha,
            x_cp=x_cp,
            n_beta=n_alpha * float(ratio),
            cn_alpha=cn,
            ref_area=area,
        )
    else:
        aero = Aero(
            n_alpha=float(_lerp(aa.n_alpha, ab.n_alpha, w)),
            x_cp=x_cp,
            n_beta=float(_lerp(aa.n_beta, ab.n_beta, w)),
        )
    a_x = (sum(thrust.values()) - drag) / mass.mass
    slosh_b = {s.tank: s for s in b.slosh}
    slosh = []
    for sa in a.slosh:
        sb = slosh_b[sa.tank]
        omega = float(_lerp(sa.frequency, sb.frequency, w))
        slosh.append(
            SloshState(
                tank=sa.tank,
                mass=float(_lerp(sa.mass, sb.mass, w)),
                position=_lerp(sa.position, sb.position, w),
                frequency=omega,
                damping=float(_lerp(sa.damping, sb.damping, w)),
                pendulum_length=a_x / omega**2,
            )
        )
    return TimeSlice(
        t=t,
        mach=float(_lerp(a.mach, b.mach, w)),
        qbar=qbar,
        velocity=float(_lerp(a.velocity, b.velocity, w)),
        mass=mass,
        thrust=thrust,
        drag=drag,
        aero=aero,
        slosh=tuple(slosh),
        modes=modes,
        label=label,
    )
