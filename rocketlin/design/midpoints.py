"""Time slices between breakpoints, for verifying a gain schedule where it interpolates.

A schedule is designed at the vehicle's slices and flown everywhere in between (domain.md §8:
"always verify margins at points between breakpoints"). :func:`interpolate_slice` builds the
plant at a time t between two neighbouring slices s₀ (t₀) and s₁ (t₁) of the same configuration:

* every **scalar** datum is interpolated linearly in time with λ = (t − t₀)/(t₁ − t₀): Mach,
  q̄, airspeed, drag, each engine's thrust, mass, c.g., the inertia tensor, N_α, N_β, the c.p.,
  and per tank the slosh mass, location, frequency and damping (the pendulum length is then
  a_x/ω_s² of the interpolated slice, so the two slosh descriptions stay consistent); the bending
  **frequencies and damping** are interpolated mode by mode (matched by label);
* the **mode shapes** are the nearer slice's (λ ≤ ½: s₀, else s₁). Shapes are not interpolated:
  mass-normalised eigenvectors of two FEM runs need not share signs or ordering, and a blend of
  two shapes is not a mode of anything. Where the two slices' mode labels differ the nearer
  slice's whole mode set is used.

Slices of different configurations (different thrusting engines or slosh tanks: staging) have
no meaningful plant in between; :func:`midpoints` skips those intervals and reports them.

Reference: domain.md §8.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..errors import ModelError
from ..vehicle.model import Aero, MassProperties, ModeSet, SloshState, TimeSlice, Vehicle
from ._results import ToDict

__all__ = ["Midpoint", "interpolate_slice", "midpoints", "same_configuration"]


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
        λ = (t − t_left)/(t_right − t_left).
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
    """None when s0 and s1 share thrusting engines and slosh tanks; otherwise the reason."""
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


def _lerp(a, b, lam):
    return (1.0 - lam) * np.asarray(a, dtype=float) + lam * np.asarray(b, dtype=float)


def _opt(a, b, lam):
    return None if a is None or b is None else float(_lerp(a, b, lam))


def _modes(m0: ModeSet, m1: ModeSet, lam: float) -> ModeSet:
    near = m0 if lam <= 0.5 else m1
    if m0.labels != m1.labels:
        return near
    return replace(
        near,
        frequencies=_lerp(m0.frequencies, m1.frequencies, lam),
        damping=_lerp(m0.damping, m1.damping, lam),
        source=f"{m0.source} | {m1.source} (frequencies interpolated, shapes of the nearer)",
    )


def interpolate_slice(vehicle: Vehicle, t: float, *, label: str | None = None) -> TimeSlice:
    """The plant data at flight time ``t`` (s) between two slices (module docstring).

    Raises
    ------
    ModelError
        ``t`` outside the slices' span or equal to none of them and between two slices of
        different configurations.
    """
    times = np.asarray(vehicle.times)
    t = float(t)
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
    lam = (t - s0.t) / (s1.t - s0.t)
    mass = MassProperties(
        mass=float(_lerp(s0.mass.mass, s1.mass.mass, lam)),
        cg=_lerp(s0.mass.cg, s1.mass.cg, lam),
        inertia=_lerp(s0.mass.inertia, s1.mass.inertia, lam),
    )
    aero = Aero(
        n_alpha=float(_lerp(s0.aero.n_alpha, s1.aero.n_alpha, lam)),
        x_cp=float(_lerp(s0.aero.x_cp, s1.aero.x_cp, lam)),
        n_beta=float(_lerp(s0.aero.n_beta, s1.aero.n_beta, lam)),
        cn_alpha=_opt(s0.aero.cn_alpha, s1.aero.cn_alpha, lam),
        ref_area=_opt(s0.aero.ref_area, s1.aero.ref_area, lam),
    )
    thrust = {e: float(_lerp(s0.thrust[e], s1.thrust[e], lam)) for e in s0.thrust}
    drag = float(_lerp(s0.drag, s1.drag, lam))
    a_x = (sum(thrust.values()) - drag) / mass.mass
    by_tank = {x.tank: x for x in s1.slosh}
    slosh = []
    for x0 in s0.slosh:
        x1 = by_tank[x0.tank]
        w = float(_lerp(x0.frequency, x1.frequency, lam))
        slosh.append(
            SloshState(
                tank=x0.tank,
                mass=float(_lerp(x0.mass, x1.mass, lam)),
                position=_lerp(x0.position, x1.position, lam),
                frequency=w,
                damping=float(_lerp(x0.damping, x1.damping, lam)),
                pendulum_length=a_x / (w * w),
            )
        )
    return TimeSlice(
        t=t,
        mach=float(_lerp(s0.mach, s1.mach, lam)),
        qbar=float(_lerp(s0.qbar, s1.qbar, lam)),
        velocity=float(_lerp(s0.velocity, s1.velocity, lam)),
        mass=mass,
        thrust=thrust,
        drag=drag,
        aero=aero,
        slosh=tuple(slosh),
        modes=_modes(s0.modes, s1.modes, lam),
        label=label or f"{s0.name}|{s1.name}@{t:g}s",
    )


def midpoints(vehicle: Vehicle, *, per_interval: int = 1) -> tuple[Midpoint, ...]:
    """Verification points between consecutive slices: ``per_interval`` evenly spaced ones
    (λ = i/(per_interval + 1)); intervals across a configuration change are skipped (their
    points come back with ``time_slice=None`` and the reason)."""
    if int(per_interval) != per_interval or per_interval < 1:
        raise ModelError(
            f"midpoints: per_interval must be a positive integer; got {per_interval!r}"
        )
    out = []
    for k in range(len(vehicle.slices) - 1):
        s0, s1 = vehicle.slices[k], vehicle.slices[k + 1]
        reason = same_configuration(s0, s1)
        for i in range(1, int(per_interval) + 1):
            lam = i / (per_interval + 1)
            t = s0.t + lam * (s1.t - s0.t)
            ts = None if reason else interpolate_slice(vehicle, t)
            out.append(Midpoint(float(t), k, k + 1, float(lam), ts, reason))
    return tuple(out)
