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

**Drift gains are held, not designed.** The drift feedback the vehicle flies at the slice —
kv on the integrated accelerometer, kpos and kvel on the navigation's lateral position and
velocity (fixed or scheduled in the file) — is part of the loop the attitude gains are designed
around: :attr:`LoopChannels.drift` keeps those gains, the accelerometer channel is built when
kv ≠ 0, and the navigation feedback is one more additive row, H_nav = kpos·H_pos + kvel·H_vel
(no path filter; the command filter and the delay apply to it as to the other channels):

    L(s) = e^(−sτ)·F_cmd(s)·[ … + (ka + kv/s)·F_acc(s)·H_acc(s) + H_nav(s) ].

The drift loop is a low-frequency (guidance) loop whose gains come from the drift / trajectory
analysis, not from the attitude-loop margins, so the design keeps them and verifies the attitude
design with them in the loop (docs/theory/design.md).

References: docs/theory/blocks.md, docs/theory/margins.md, docs/theory/design.md; the law is documented in :mod:`rocketlin.blocks.control_law`.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .._frozen import frozen_array
from ..analysis import LoopModes, frequency_grid, prepare_loop
from ..analysis.vehicle import fold_modes, loop_modes
from ..blocks import gains_at
from ..errors import ModelError
from ..loops import LoopOptions, sampling_model, tvc_loop
from ..vehicle.model import AxisGains, TimeSlice, Vehicle
from ._bands import mode_bands
from .rigid import RigidPlant, rigid_plant
from .sampled import discrete_s_poles

__all__ = ["CHANNELS", "LoopChannels", "loop_channels"]

CHANNELS = ("attitude", "rate", "accel")
"""Sensor channels of the law, in the row order of :attr:`LoopChannels.C`."""

_NYQUIST_FRACTION = 1.0 - 1e-4
"""Sampled channels' grid stops this fraction of π/T below the Nyquist frequency."""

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
    drift : AxisGains
        The drift gains held in the loop (kv, kpos, kvel of the vehicle at the slice; the other
        gains 0).
    C_nav : ndarray, shape (n,)
    D_nav : float
        Output row of H_nav, the navigation drift feedback with the held kpos, kvel (zero when
        there is none); rad of command per rad of command, like the rows of ``C``.
    H_nav : ndarray of complex, shape (m,)
        H_nav(jω) on ``omega`` (delay excluded).
    H0_nav : float
        H_nav(0), dimensionless (nan where the plant has a pole at s = 0).
    sample_period : float or None
        T, s, for channels split from the exact sampled loop (:mod:`rocketlin.design.sampled`):
        A, B, C, D are then discrete, ``H`` is H_k(e^(jωT)) on a grid in (0, π/T), ``H0`` is
        H_k(z = 1), ``delay`` is the whole frames m·T, ``modes`` are folded; None: continuous.
    prewarp : bool
        Sampled channels only: the law's filters are realised by prewarped Tustin maps.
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
    drift: AxisGains = field(default_factory=AxisGains)
    C_nav: np.ndarray | None = None
    D_nav: float = 0.0
    H_nav: np.ndarray | None = None
    H0_nav: float = 0.0
    sample_period: float | None = None
    prewarp: bool = False

    def __post_init__(self) -> None:
        n, m = self.A.shape[0], np.asarray(self.omega).size
        if self.C_nav is None:
            object.__setattr__(self, "C_nav", frozen_array(np.zeros(n)))
        if self.H_nav is None:
            object.__setattr__(self, "H_nav", frozen_array(np.zeros(m), dtype=complex))

    @property
    def has_nav(self) -> bool:
        """True when the channels hold a navigation drift feedback (kpos or kvel ≠ 0)."""
        return bool(self.drift.kpos or self.drift.kvel)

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

    def nav_response(self, omega: np.ndarray) -> np.ndarray:
        """H_nav(jω) at ``omega`` (rad/s, shape (m,)); shape (m,), no delay."""
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        if not self.has_nav:
            return np.zeros(w.size, dtype=complex)
        cached = self.__dict__.get("_nav_cache")
        if cached is None:
            cached = prepare_loop(
                (self.A, self.B[:, None], self.C_nav[None, :], [[self.D_nav]]),
                dt=self.sample_period,
            )
            object.__setattr__(self, "_nav_cache", cached)
        return cached.response(w)

    def _prepared(self):
        """(row, PreparedLoop) of each available channel, prepared once and kept."""
        cached = self.__dict__.get("_prepared_cache")
        if cached is None:
            cached = tuple(
                (
                    k,
                    prepare_loop(
                        (self.A, self.B[:, None], self.C[k][None, :], [[self.D[k]]]),
                        dt=self.sample_period,
                    ),
                )  # fmt: skip
                for k, name in enumerate(CHANNELS)
                if name in self.available
            )
            object.__setattr__(self, "_prepared_cache", cached)
        return cached


def _flown(ctl, axis: str, t: float) -> AxisGains:
    """The gains the controller flies on ``axis`` at ``t`` (none yet: zero, e.g. before a
    first design)."""
    if axis not in ctl.axes and (ctl.schedule is None or axis not in ctl.schedule.gains):
        return AxisGains()
    return gains_at(ctl, axis, t=t, outside="hold")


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
        Plant and loop options (their ``gains`` are ignored: the channels have unit gain). Under
        the exact sampled-data model (``sampling="exact"`` here or in the vehicle file) the
        channels are split from the exact sampled loop and are discrete
        (:mod:`rocketlin.design.sampled`); otherwise they are continuous.
    accelerometer : bool
        Include the accelerometer channel (load relief / drift-minimum designs); it needs
        ``vehicle.controller.accelerometer``. It is included anyway when the vehicle flies a
        kv ≠ 0 at the slice (held drift gains, module docstring).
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
    flown = _flown(ctl, axis, time_slice.t)
    drift = AxisGains(kv=flown.kv, kpos=flown.kpos, kvel=flown.kvel)
    want = []
    if ctl.attitude_sensor:
        want.append("attitude")
    if ctl.rate_blend:
        want.append("rate")
    if accelerometer or drift.kv:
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
    period = None
    if sampling_model(ctl, base.sampling) == "exact":
        # the exact sampled loop, split in z (design/sampled.py)
        base = replace(base, sampling="exact")
        period = 1.0 / float(ctl.sample_rate)

    def build(gains: AxisGains):
        return tvc_loop(bare, time_slice, axis=axis, options=replace(base, gains=gains))

    nav_gains = AxisGains(kpos=drift.kpos, kvel=drift.kvel)
    ref_gains = replace(nav_gains, kp=1.0, kd=1.0, ka=1.0 if "accel" in want else 0.0)
    ref = build(ref_gains)
    sys = ref.system
    states = sys.states
    index = {name: i for i, name in enumerate(states)}
    n = sys.nstates
    A = np.array(sys.A, dtype=float)
    B = np.array(sys.B, dtype=float)[:, 0]
    C = np.zeros((3, n))
    D = np.zeros(3)

    a_scale = float(np.abs(A).max(initial=0.0))
    b_scale = float(np.abs(B).max(initial=0.0))

    def row(name: str, gains: AxisGains) -> tuple[np.ndarray, float]:
        unit = build(gains).system
        try:
            idx = np.array([index[s] for s in unit.states], dtype=int)
        except KeyError as exc:
            raise ModelError(
                f"{vehicle.name} {time_slice.name} {axis}: channel {name!r} has state {exc}"
                " that the reference loop lacks"
            ) from None
        # entries at rounding level of the matrix's scale may differ: the loop with the
        # navigation feedback keeps the lateral position state, which changes the operation order
        if not (
            np.allclose(unit.A, A[np.ix_(idx, idx)], rtol=1e-12, atol=1e-14 * a_scale)
            and np.allclose(unit.B[:, 0], B[idx], rtol=1e-12, atol=1e-14 * b_scale)
        ):
            raise ModelError(
                f"{vehicle.name} {time_slice.name} {axis}: channel {name!r} does not share the"
                " reference loop's dynamics; the loop is not linear in the law's gains"
            )
        c = np.zeros(n)
        c[idx] = unit.C[0]
        return c, float(unit.D[0, 0])

    for k, name in enumerate(CHANNELS):
        if name in want:
            C[k], D[k] = row(name, _UNIT[name])
    c_nav, d_nav = np.zeros(n), 0.0
    if drift.kpos or drift.kvel:
        c_nav, d_nav = row("navigation", nav_gains)
    total_c, total_d = C.sum(axis=0) + c_nav, D.sum() + d_nav
    scale = max(float(np.abs(sys.C).max(initial=0.0)), 1e-300)
    if not (
        np.allclose(total_c, sys.C[0], rtol=1e-9, atol=1e-12 * scale)
        and np.isclose(total_d, sys.D[0, 0], rtol=1e-9, atol=1e-12 * scale)
    ):
        raise ModelError(
            f"{vehicle.name} {time_slice.name} {axis}: the channel rows do not add up to the"
            " loop with all gains 1 (superposition failed)"
        )
    if period is None:
        poles = np.linalg.eigvals(A) if n else np.zeros(0, complex)
        tol = 1e-9 * max(float(np.abs(poles).max(initial=0.0)), 1.0)
        n_unstable = int(np.sum(poles.real > tol))
    else:
        z = np.linalg.eigvals(A) if n else np.zeros(0, complex)
        n_unstable = int(np.sum(np.abs(z) > 1.0 + 1e-9))
        poles = discrete_s_poles(A, period)
    modes = loop_modes(time_slice, axis, drift_frequency=drift_frequency)
    if period is not None:
        modes = fold_modes(modes, period)[0]
    extra = [m.frequency * f for m in modes.modes for f in (0.95, 0.98, 1.0, 1.02, 1.05)]
    extra += [edge for _, lo, hi in mode_bands(modes) for edge in (lo, hi)]
    top = max([m.frequency for m in modes.modes] + [10.0])
    omega = frequency_grid(
        poles,
        omega_min=min(1e-5, 0.1 * drift_frequency) if drift_frequency else 1e-5,
        omega_max=max(3.0 * top, 100.0) if period is None else _NYQUIST_FRACTION * np.pi / period,
        points_per_decade=points_per_decade,
        extra=extra,
    )
    if period is not None:
        omega = omega[omega <= _NYQUIST_FRACTION * np.pi / period]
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
        drift=drift,
        C_nav=frozen_array(c_nav),
        D_nav=d_nav,
        sample_period=period,
        prewarp=period is not None and ctl.discretisation == "tustin_prewarp",
    )
    H = channels.channel_response(omega)
    H0 = np.full(3, np.nan)
    h0_nav = float("nan")
    A0 = A - np.eye(n) if period is not None else A  # s = 0 ↔ z = 1
    if np.linalg.cond(A0) < 1e12:
        x0 = np.linalg.solve(-A0, B)
        H0 = (C @ x0 + D).real
        h0_nav = float((c_nav @ x0 + d_nav).real)
    return replace(
        channels,
        H=frozen_array(H, dtype=complex),
        H0=frozen_array(H0),
        H_nav=frozen_array(channels.nav_response(omega), dtype=complex),
        H0_nav=h0_nav,
    )
