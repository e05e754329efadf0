"""The TVC loop split into its sensor channels, so gains and filters can be changed cheaply.

The standard loop (:func:`rocketlin.loops.tvc_loop`) is linear in the control law: with the law
of :mod:`rocketlin.blocks.control_law`,

    L(s) = e^(−sτ)·F_cmd(s)·[ kp·F_att(s)·H_att(s) + kd·F_rate(s)·H_rate(s)
                             + (ki/s)·F_att(s)·H_att(s) + ka·F_acc(s)·H_acc(s) ],

where H_k(s) is the delay-free loop obtained with unit gain on channel k alone and no filters
(plant, actuator and sensor dynamics, with the negative-feedback sign of the law, so that the
rigid loop reads H_att = μ_c/(s² − μ_α)). This follows from superposition: with no filters the
law is static, cmd = −(kp·θ_m + kd·θ̇_m + ka·a_m), and the path filters and the command filter
are SISO factors in series.

:func:`loop_channels` builds the H_k as one state space with a common state vector: it assembles
the loop once with every channel gain non-zero (the reference, which contains every sensor
block) and once per channel with that gain alone, and maps each channel's output row into the
reference states by name, checking that the state matrices agree and that the rows add up to
the reference loop — so the split is verified, not assumed. The channels also carry a
pole-aware frequency grid (:func:`rocketlin.analysis.frequency_grid`), the responses H_k(jω) on
it, the delay τ, the loop's bending and slosh modes (:func:`rocketlin.analysis.vehicle.loop_modes`)
and the rigid-body parameters μ_α, μ_c of the slice (:mod:`rocketlin.design.rigid`).

References: docs/theory/blocks.md, docs/theory/margins.md, docs/theory/design.md; the law is documented in :mod:`rocketlin.blocks.control_law`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .._frozen import frozen_array
from ..analysis import LoopModes, frequency_grid, prepare_loop
from ..analysis.vehicle import loop_modes
from ..errors import ModelError
from ..loops import LoopOptions, sampling_model, tvc_loop
from ..vehicle.model import AxisGains, TimeSlice, Vehicle
from ._bands import mode_bands
from .rigid import RigidPlant, rigid_plant

__all__ = ["CHANNELS", "LoopChannels", "loop_channels"]

CHANNELS = ("attitude", "rate", "accel")
"""Sensor channels of the law, in the row order of :attr:`LoopChannels.C`."""

_UNIT = {
    "attitude": AxisGains(kp=1.0),
    "rate": AxisGains(kd=1.0),
    "accel": AxisGains(ka=1.0),
}


@dataclass(frozen=True, eq=False)
class LoopChannels:
    """The channels H_k of one axis at one slice (module docstring).

    Attributes
    ----------
    vehicle, slice_name, axis : str
    t : float
        Flight time, s.
    delay : float
        Pure delay τ of the loop, s (transport plus the hold's T/2).
    A : ndarray, shape (n, n)
    B : ndarray, shape (n,)
    C : ndarray, shape (3, n)
        Rows for :data:`CHANNELS`; a channel the vehicle has no sensor for is a zero row.
    D : ndarray, shape (3,)
    states : tuple of str
    available : tuple of str
        Channels with a configured sensor.
    omega : ndarray, shape (m,)
        Frequency grid, rad/s, strictly increasing (ω = 0 excluded).
    H : ndarray of complex, shape (3, m)
        H_k(jω) on ``omega`` (delay excluded).
    H0 : ndarray, shape (3,)
        H_k(0) (nan where the plant has a pole at s = 0).
    n_unstable : int
        Open-loop poles of the channels in the right half plane (filters add none).
    modes : LoopModes
        Bending and slosh modes the margins engine classifies.
    rigid : RigidPlant
        μ_α, μ_c of the slice and axis.
    """

    vehicle: str
    slice_name: str
    t: float
    axis: str
    delay: float
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: tuple[str, ...]
    available: tuple[str, ...]
    omega: np.ndarray
    H: np.ndarray
    H0: np.ndarray
    n_unstable: int
    modes: LoopModes
    rigid: RigidPlant

    @property
    def nstates(self) -> int:
        """Number of states n of the channel model."""
        return int(self.A.shape[0])

    def channel_response(self, omega: np.ndarray) -> np.ndarray:
        """H_k(jω) at other frequencies ``omega`` (rad/s, shape (m,)); shape (3, m), no delay."""
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        out = np.zeros((3, w.size), dtype=complex)
        for k, pl in self._prepared():
            out[k] = pl.response(w)
        return out

    def _prepared(self):
        """(row, PreparedLoop) of each available channel, prepared once and kept."""
        cached = self.__dict__.get("_prepared_cache")
        if cached is None:
            cached = tuple(
                (k, prepare_loop((self.A, self.B[:, None], self.C[k][None, :], [[self.D[k]]])))
                for k, name in enumerate(CHANNELS)
                if name in self.available
            )
            object.__setattr__(self, "_prepared_cache", cached)
        return cached


def loop_channels(
    vehicle: Vehicle,
    time_slice: TimeSlice,
    *,
    axis: str = "pitch",
    options: LoopOptions | None = None,
    accelerometer: bool = False,
    drift_frequency: float = 0.0,
    points_per_decade: float = 40.0,
) -> LoopChannels:
    """Split the TVC loop of ``axis`` at ``time_slice`` into its channels (module docstring).

    Parameters
    ----------
    vehicle : Vehicle
    time_slice : TimeSlice
    axis : {"pitch", "yaw"}
    options : LoopOptions, optional
        Plant and loop options (their ``gains`` are ignored: the channels have unit gain). The
        channels are continuous: an exact sampled-data choice is replaced here by the
        half-period model (the design is then verified on the exact loop by
        :func:`rocketlin.design.check_design` with the same options).
    accelerometer : bool
        Include the accelerometer channel (load relief / drift-minimum designs); it needs
        ``vehicle.controller.accelerometer``.
    drift_frequency : float
        rad/s; crossings below it belong to the drift (translation) loop and are not rigid
        margins (passed to the margins engine's classification).
    points_per_decade : float
        Density of the logarithmic part of the grid, number of points per decade.

    Raises
    ------
    ModelError
        The controller has no attitude sensor or rate gyro, the accelerometer is asked for but
        not configured, or the channel split does not reproduce the loop.
    """
    ctl = vehicle.controller
    want = []
    if ctl.attitude_sensor:
        want.append("attitude")
    if ctl.rate_blend:
        want.append("rate")
    if accelerometer:
        if ctl.accelerometer is None:
            raise ModelError(
                f"{vehicle.name}: the accelerometer channel needs [controller] accelerometer"
            )
        want.append("accel")
    if "attitude" not in want or "rate" not in want:
        raise ModelError(
            f"{vehicle.name}: a TVC design needs an attitude sensor and rate gyros in the"
            f" controller; have attitude_sensor={ctl.attitude_sensor!r},"
            f" rate_blend={dict(ctl.rate_blend)}"
        )
    bare = replace(vehicle, controller=replace(ctl, filters=(), schedule=None))
    base = options or LoopOptions()
    if sampling_model(ctl, base.sampling) == "exact":
        # the split lives in s; the exact sampled loop judges the design (check_design with the
        # same options), the channels use its half-period model
        base = replace(base, sampling="half_period")

    def build(gains: AxisGains):
        return tvc_loop(bare, time_slice, axis=axis, options=replace(base, gains=gains))

    ref_gains = AxisGains(kp=1.0, kd=1.0, ka=1.0 if "accel" in want else 0.0)
    ref = build(ref_gains)
    sys = ref.system
    states = sys.states
    index = {name: i for i, name in enumerate(states)}
    n = sys.nstates
    A = np.array(sys.A, dtype=float)
    B = np.array(sys.B, dtype=float)[:, 0]
    C = np.zeros((3, n))
    D = np.zeros(3)
    for k, name in enumerate(CHANNELS):
        if name not in want:
            continue
        unit = build(_UNIT[name]).system
        try:
            idx = np.array([index[s] for s in unit.states], dtype=int)
        except KeyError as exc:
            raise ModelError(
                f"{vehicle.name} {time_slice.name} {axis}: channel {name!r} has state {exc}"
                " that the reference loop lacks"
            ) from None
        if not (
            np.allclose(unit.A, A[np.ix_(idx, idx)], rtol=1e-12, atol=0.0)
            and np.allclose(unit.B[:, 0], B[idx], rtol=1e-12, atol=0.0)
        ):
            raise ModelError(
                f"{vehicle.name} {time_slice.name} {axis}: channel {name!r} does not share the"
                " reference loop's dynamics; the loop is not linear in the law's gains"
            )
        C[k, idx] = unit.C[0]
        D[k] = unit.D[0, 0]
    total_c, total_d = C.sum(axis=0), D.sum()
    scale = max(float(np.abs(sys.C).max(initial=0.0)), 1e-300)
    if not (
        np.allclose(total_c, sys.C[0], rtol=1e-9, atol=1e-12 * scale)
        and np.isclose(total_d, sys.D[0, 0], rtol=1e-9, atol=1e-12 * scale)
    ):
        raise ModelError(
            f"{vehicle.name} {time_slice.name} {axis}: the channel rows do not add up to the"
            " loop with all gains 1 (superposition failed)"
        )
    poles = np.linalg.eigvals(A) if n else np.zeros(0, complex)
    tol = 1e-9 * max(float(np.abs(poles).max(initial=0.0)), 1.0)
    n_unstable = int(np.sum(poles.real > tol))
    modes = loop_modes(time_slice, axis, drift_frequency=drift_frequency)
    extra = [m.frequency * f for m in modes.modes for f in (0.95, 0.98, 1.0, 1.02, 1.05)]
    extra += [edge for _, lo, hi in mode_bands(modes) for edge in (lo, hi)]
    top = max([m.frequency for m in modes.modes] + [10.0])
    omega = frequency_grid(
        poles,
        omega_min=min(1e-5, 0.1 * drift_frequency) if drift_frequency else 1e-5,
        omega_max=max(3.0 * top, 100.0),
        points_per_decade=points_per_decade,
        extra=extra,
    )
    channels = LoopChannels(
        vehicle=vehicle.name,
        slice_name=time_slice.name,
        t=float(time_slice.t),
        axis=axis,
        delay=float(ref.delay),
        A=frozen_array(A),
        B=frozen_array(B),
        C=frozen_array(C),
        D=frozen_array(D),
        states=tuple(states),
        available=tuple(want),
        omega=frozen_array(omega),
        H=frozen_array(np.zeros((3, 0)), dtype=complex),
        H0=frozen_array(np.full(3, np.nan)),
        n_unstable=n_unstable,
        modes=modes,
        rigid=rigid_plant(vehicle, time_slice, axis=axis),
    )
    H = channels.channel_response(omega)
    H0 = np.full(3, np.nan)
    if np.linalg.cond(A) < 1e12:
        H0 = (C @ np.linalg.solve(-A, B) + D).real
    return replace(channels, H=frozen_array(H, dtype=complex), H0=frozen_array(H0))
