"""The scheduled loop as a linear time-varying model: frozen models at knots, interpolated in time.

At knot times t_j across the window, the slice is interpolated along the trajectory and the
tracked modes (:class:`~rocketlin.vehicle.interpolation.SliceInterpolator`), the gains and
filters are taken from the schedule at t_j, and the open loop is built
(:func:`~rocketlin.simulation.loop_model.loop_model`, actuator excluded). Between knots the
matrices (A, B, C, D) are interpolated linearly; the knots include every slice time and every
gain-schedule breakpoint inside the window, so piecewise-linear gain schedules, which enter the
law linearly, are reproduced exactly.

Entry-wise interpolation of state-space matrices needs states that mean the same thing at every
knot. They do here: the states are the plant's generalised coordinates and their rates (rigid
body, slosh, and bending modes named after their *tracks*, with track-consistent signs), the
sensor and filter states and the actuator, all named; the knots' states are matched by name and a
knot with a different set of states (a control-law integrator that appears where its gain leaves
zero, a slosh tank that empties) raises :class:`~rocketlin.errors.ModelError`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .._frozen import frozen_array, value_object
from ..axes import PlanarAxis
from ..errors import ModelError
from ..loops import LoopOptions
from ..vehicle.interpolation import SliceInterpolator
from .loop_model import loop_model

__all__ = ["ScheduledLoop", "scheduled_loop"]


@value_object
@dataclass(frozen=True)
class ScheduledLoop:
    """Open-loop matrices at knots over a window (module docstring).

    Attributes
    ----------
    times : ndarray, shape (n_knots,)
        Knot times, s.
    A, B, C, D : ndarray
        Shapes (n_knots, n, n), (n_knots, n, m), (n_knots, p, n), (n_knots, p, m).
    states, inputs, outputs : tuple of str
    qbar, velocity : ndarray, shape (n_knots,)
        Dynamic pressure (Pa) and airspeed (m/s) at the knots.
    delay : float
        Loop delay τ, s (constant over the window).
    axis : str
    gains : ndarray, shape (n_knots, 4)
        kp, kd, ki, ka at the knots.
    """

    times: np.ndarray
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    qbar: np.ndarray
    velocity: np.ndarray
    delay: float
    axis: PlanarAxis
    gains: np.ndarray

    def __post_init__(self) -> None:
        for name in ("times", "A", "B", "C", "D", "qbar", "velocity", "gains"):
            object.__setattr__(self, name, frozen_array(getattr(self, name)))

    def _weights(self, t: float) -> tuple[int, float]:
        k = int(np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, self.times.size - 1))
        if k == self.times.size - 1:
            return max(k - 1, 0), 1.0 if k > 0 else 0.0
        w = (t - self.times[k]) / (self.times[k + 1] - self.times[k])
        return k, float(np.clip(w, 0.0, 1.0))

    def matrices(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(A, B, C, D) at time ``t`` (s), linear between knots, held outside."""
        if self.times.size == 1:
            return self.A[0], self.B[0], self.C[0], self.D[0]
        k, w = self._weights(t)
        return tuple(  # type: ignore[return-value]
            (1.0 - w) * m[k] + w * m[k + 1] for m in (self.A, self.B, self.C, self.D)
        )

    def scalar(self, name: str, t: float) -> float:
        """``qbar`` or ``velocity`` at ``t`` (s), linear between knots."""
        values = getattr(self, name)
        return float(np.interp(t, self.times, values))


def scheduled_loop(
    interpolator: SliceInterpolator,
    *,
    t_start: float,
    t_end: float,
    axis: PlanarAxis = "pitch",
    options: LoopOptions | None = None,
    knot_spacing: float = 1.0,
    deflection_stations: Sequence[str] = (),
) -> ScheduledLoop:
    """Build the knots of the scheduled loop over [t_start, t_end] (s).

    Parameters
    ----------
    interpolator : SliceInterpolator
    t_start, t_end : float
        Window, s; it must lie inside one configuration of the vehicle's slices.
    axis : {"pitch", "yaw"}
    options : LoopOptions, optional
    knot_spacing : float
        Largest spacing of the knots, s.
    deflection_stations : sequence of str
        Stations whose bending deflection is output.
    """
    if not t_end > t_start:
        raise ModelError(f"scheduled_loop: need t_end > t_start, got {t_start:g} … {t_end:g} s")
    if not knot_spacing > 0:
        raise ModelError(f"scheduled_loop: knot_spacing must be > 0 s, got {knot_spacing!r}")
    vehicle = interpolator.vehicle
    n = int(np.ceil((t_end - t_start) / knot_spacing - 1e-9))
    extra = [float(t) for t in vehicle.times if t_start < t < t_end]
    sched = vehicle.controller.schedule
    if sched is not None:
        extra += [float(t) for t in sched.times if t_start < t < t_end]
    times = np.unique(np.concatenate([np.linspace(t_start, t_end, n + 1), extra]))
    models = [
        loop_model(
            vehicle,
            interpolator.at(t),
            axis=axis,
            options=options,
            deflection_stations=deflection_stations,
        )
        for t in times
    ]
    first = models[0].system
    a, b, c, d = [], [], [], []
    for t, m in zip(times, models, strict=True):
        s = m.system
        if set(s.states) != set(first.states):
            raise ModelError(
                f"scheduled loop: the {axis} loop at t = {t:g} s has states "
                f"{sorted(set(s.states) ^ set(first.states))} that the loop at t = {times[0]:g} s "
                "has not (or the reverse); the states must be the same across the window (an "
                "integrator whose gain leaves zero, a tank that empties): split the window there"
            )
        if s.inputs != first.inputs or s.outputs != first.outputs:
            raise ModelError(
                f"scheduled loop: signals at t = {t:g} s differ from those at t = {times[0]:g} s"
            )
        perm = [s.state_index(x) for x in first.states]
        a.append(np.asarray(s.A)[np.ix_(perm, perm)])
        b.append(np.asarray(s.B)[perm])
        c.append(np.asarray(s.C)[:, perm])
        d.append(np.asarray(s.D))
    delays = {m.delay for m in models}
    if len(delays) != 1:
        raise ModelError(f"scheduled loop: the loop delay changes over the window: {delays} s")
    return ScheduledLoop(
        times=times,
        A=np.array(a),
        B=np.array(b),
        C=np.array(c),
        D=np.array(d),
        states=first.states,
        inputs=first.inputs,
        outputs=first.outputs,
        qbar=np.array([m.qbar for m in models]),
        velocity=np.array([m.velocity for m in models]),
        delay=models[0].delay,
        axis=axis,
        gains=np.array([[m.gains.kp, m.gains.kd, m.gains.ki, m.gains.ka] for m in models]),
    )
