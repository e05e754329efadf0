"""Time-domain gain and delay margins at a frozen slice, by injection, against the frequency domain.

The loop of :mod:`.loop_model` (linear actuator included, limits off) is closed as
``cmd(t) = k·law(t − τ − Δτ)`` and simulated from a generic initial state. The injected gain k
(or extra delay Δτ) is raised step by step from the nominal k = 1 (Δτ = 0) until the response
diverges; the margin lies between the last stable and the first divergent step. For a linear
time-invariant loop the closed loop at gain k loses stability exactly where 1 + k·L(jω) = 0 for
some ω, i.e. at the frequency-domain gain margins (GM at phase crossovers: the smallest
positive one when raising the gain, the smallest reduction when lowering it), and an extra delay
destabilises first at Δτ = min PM_i/ω_i over the gain crossovers: the delay margin (docs/theory/margins.md). :func:`injection_margins` reports both and checks that each frequency-domain margin lies in
its injection bracket.

**Simulation.** The loop is discretised exactly for a command linear between samples (triangle
hold, :mod:`._discrete`) with step h; the delayed output is interpolated linearly between
samples, τ = (N + f)·h. The state is augmented with the N + 1 past outputs, z_{k+1} = F z_k, and
advanced by powers of F (the response sampled every ``sample_every`` steps is the same sequence).
The error of the linear hold is O((ωh)²) at frequency ω.

**Divergence.** The envelope of ‖z‖ is taken as its maximum over four equal windows of the
second half of the run (each window longer than the slowest oscillation of interest) and a
least-squares line through the logarithms gives the growth rate σ; the run diverges when
σ > ``growth_tol`` (1/s) or ‖z‖ grows past 10¹⁰ times its start. A generic (seeded random)
initial state excites every mode.

**Run length.** The envelope test reads the growth of the slowest oscillation only when each of
its four windows spans at least one period of it, and only after the slowest closed-loop
transient has had time to show. By default (``duration=None``) the run length is chosen from
the loop itself:

    T = n · max(2π/ω_c,min, 2π/|s|_osc,min, 1/|s|_real,min),   T_min ≤ T ≤ T_max,

with ``n = periods`` (default 6), ω_c,min the slowest gain or phase crossover of the
frequency-domain loop, and |s|_osc,min, |s|_real,min the moduli of the slowest oscillatory and
real closed-loop poles of the nominal simulated loop; frequencies below ``omega_floor``
(default 0.1 rad/s, the drift-loop boundary of :mod:`rocketlin.analysis.vehicle`) count as the
floor: drift dynamics are not resolved by injection. A requested
``duration`` shorter than that warns (:class:`InjectionWarning`) and the result records both.

**Resolution.** Divergence is declared at σ > ``growth_tol``, not at σ = 0, so the stepped
bracket sits above the true stability boundary by the change that raises σ from 0 to
``growth_tol``. Each bracket estimates that shift from the growth rates measured at its two
ends, Δ = growth_tol/|dσ/dx|, and :attr:`MarginBracket.agrees` accepts a frequency-domain
margin within [stable − Δ, diverged + Δ]: a refined bracket is judged at the resolution its
own runs have, not at a fixed one.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from .._frozen import value_object
from ..analysis import stability_margins
from ..axes import PlanarAxis
from ..errors import ModelError
from ..loops import LoopOptions, tvc_loop
from ..vehicle.model import TimeSlice, Vehicle
from ._discrete import foh_step
from .loop_model import loop_model

__all__ = [
    "InjectionWarning",
    "InjectionOptions",
    "MarginBracket",
    "InjectionMargins",
    "injection_margins",
    "required_duration",
    "diverges",
    "growth_rate",
]


class InjectionWarning(UserWarning):
    """An injection run is too short to resolve the loop's slowest dynamics."""


_BLOWUP = 1e10
_BLOCK = 64  # samples advanced per matrix product (at most)
_BLOCK_ENTRIES = 100_000  # entries of the stacked powers (large delay buffers: fewer samples)


@value_object
@dataclass(frozen=True, kw_only=True)
class InjectionOptions:
    """Options of :func:`injection_margins`.

    Parameters
    ----------
    loop : LoopOptions
        Plant, sensors, sampling and gains, as for :func:`rocketlin.loops.tvc_loop` (the
        frequency-domain margins use the same options).
    dt : float
        Simulation step h, s.
    duration : float or None
        Length of each run, s; None chooses it from the loop (module docstring).
    periods : float
        Periods of the slowest crossover and closed-loop pole a run must span; a count of periods.
    min_duration, max_duration : float
        Bounds of the chosen run length, s.
    omega_floor : float
        Closed-loop poles slower than this (rad/s) do not set the run length.
    sample_every : int
        Steps between the samples used for the divergence test.
    gain_step_db : float
        Injection step of the loop gain, dB.
    max_gain_db : float
        Largest gain change tried (either direction), dB.
    delay_step : float
        Injection step of the extra delay, s.
    max_delay : float
        Largest extra delay tried, s.
    refine : int
        Bisection steps inside each bracket after stepping (0: the step resolution).
    growth_tol : float
        Growth rate above which a run counts as divergent, 1/s.
    seed : int
        Seed of the random initial state.
    """

    loop: LoopOptions = field(default_factory=LoopOptions)
    dt: float = 1e-3
    duration: float | None = None
    periods: float = 6.0
    min_duration: float = 20.0
    max_duration: float = 600.0
    omega_floor: float = 0.1
    sample_every: int = 10
    gain_step_db: float = 0.5
    max_gain_db: float = 30.0
    delay_step: float = 0.005
    max_delay: float = 0.5
    refine: int = 0
    growth_tol: float = 1e-3
    seed: int = 0

    def __post_init__(self) -> None:
        names = ("dt", "gain_step_db", "max_gain_db", "delay_step", "max_delay", "periods",
                 "min_duration", "max_duration", "omega_floor")  # fmt: skip
        for name in names + (("duration",) if self.duration is not None else ()):
            if not getattr(self, name) > 0:
                raise ModelError(
                    f"InjectionOptions.{name} must be > 0, got {getattr(self, name)!r}"
                )
        if int(self.sample_every) < 1 or int(self.refine) < 0:
            raise ModelError("InjectionOptions: sample_every must be ≥ 1 and refine ≥ 0")


@value_object
@dataclass(frozen=True)
class MarginBracket:
    """One margin by injection and its frequency-domain counterpart.

    Attributes
    ----------
    kind : {'gain_increase', 'gain_reduction', 'delay'}
    stable : float
        Largest injected change that stayed stable (dB, negative for a reduction; s).
    diverged : float
        Smallest injected change that diverged (dB or s, as ``stable``); NaN when none did
        up to the largest tried.
    frequency_domain : float
        The frequency-domain margin: smallest positive GM (dB), largest negative GM (dB) or the
        delay margin (s); ±inf when there is none.
    limit : float
        Largest change tried (dB or s, signed like ``stable``).
    unit : str
    growth : tuple of float
        Growth rates σ (1/s) measured at ``stable`` and at ``diverged`` (NaN when not run).
    growth_tol : float
        Divergence threshold of the runs, 1/s.
    """

    kind: str
    stable: float
    diverged: float
    frequency_domain: float
    limit: float
    unit: str
    growth: tuple[float, float] = (math.nan, math.nan)
    growth_tol: float = 0.0

    @property
    def resolution(self) -> float:
        """Width of the bracket (NaN when no divergence was found)."""
        return abs(self.diverged - self.stable)

    @property
    def threshold_shift(self) -> float:
        """Δ = growth_tol/|dσ/dx| from the growth rates at both ends (module docstring); the
        bracket width when the slope cannot be read (a blow-up, a single run)."""
        g0, g1 = self.growth
        width = self.resolution
        if not (np.isfinite(g0) and np.isfinite(g1)) or not width > 0 or g1 <= g0:
            return width if np.isfinite(width) else 0.0
        return float(self.growth_tol * width / (g1 - g0))

    @property
    def agrees(self) -> bool:
        """The frequency-domain margin lies in the bracket widened by :attr:`threshold_shift`
        (or beyond the range tried)."""
        fd, lo, hi = abs(self.frequency_domain), abs(self.stable), abs(self.diverged)
        if np.isnan(self.diverged):
            return fd >= abs(self.limit) - 1e-12
        slack = self.threshold_shift + 1e-12
        return lo - slack <= fd <= hi + slack

    def to_dict(self) -> dict:
        """Plain-Python form."""
        return {
            "kind": self.kind,
            "stable": self.stable,
            "diverged": self.diverged,
            "frequency_domain": self.frequency_domain,
            "limit": self.limit,
            "unit": self.unit,
            "resolution": self.resolution,
            "growth": list(self.growth),
            "growth_tol": self.growth_tol,
            "threshold_shift": self.threshold_shift,
            "agrees": self.agrees,
        }


@value_object
@dataclass(frozen=True)
class InjectionMargins:
    """Time-domain margins at one slice and the frequency-domain ones of the same loop.

    Attributes
    ----------
    vehicle, slice_name, axis : str
    t : float
        Flight time, s.
    delay : float
        Nominal loop delay τ, s.
    dt : float
        Simulation step, s.
    nominal_stable : bool
        The nominal loop did not diverge in the time domain.
    frequency_stable : bool
        The frequency-domain certificate says the closed loop is stable.
    gain_increase, gain_reduction, delay_margin : MarginBracket
    runs : int
        Simulations made.
    duration : float
        Length of each run, s.
    required_duration : float
        The run length the loop asks for (module docstring), s; ``duration`` below it is
        flagged by :attr:`duration_sufficient`.
    """

    vehicle: str
    slice_name: str
    t: float
    axis: PlanarAxis
    delay: float
    dt: float
    nominal_stable: bool
    frequency_stable: bool
    gain_increase: MarginBracket
    gain_reduction: MarginBracket
    delay_margin: MarginBracket
    runs: int
    duration: float = math.nan
    required_duration: float = math.nan

    @property
    def duration_sufficient(self) -> bool:
        """The runs were at least as long as the loop asks for."""
        return not self.duration < self.required_duration * (1.0 - 1e-9)

    @property
    def brackets(self) -> tuple[MarginBracket, ...]:
        """The three margins."""
        return (self.gain_increase, self.gain_reduction, self.delay_margin)

    @property
    def agrees(self) -> bool:
        """Stability verdicts match and (if stable) each frequency-domain margin is bracketed."""
        if self.nominal_stable != self.frequency_stable:
            return False
        return not self.nominal_stable or all(b.agrees for b in self.brackets)

    def to_dict(self) -> dict:
        """Plain-Python form."""
        return {
            "vehicle": self.vehicle,
            "slice": self.slice_name,
            "t": self.t,
            "axis": self.axis,
            "delay": self.delay,
            "dt": self.dt,
            "nominal_stable": self.nominal_stable,
            "frequency_stable": self.frequency_stable,
            "agrees": self.agrees,
            "runs": self.runs,
            "duration": self.duration,
            "required_duration": self.required_duration,
            "duration_sufficient": self.duration_sufficient,
            **{b.kind: b.to_dict() for b in self.brackets},
        }


def injection_margins(
    vehicle: Vehicle,
    time_slice: TimeSlice,
    *,
    axis: PlanarAxis = "pitch",
    options: InjectionOptions | None = None,
) -> InjectionMargins:
    """Gain and delay margins by injection at a frozen slice (module docstring).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    time_slice : TimeSlice
        The frozen slice.
    axis : {'pitch', 'yaw'}
        The loop.
    options : InjectionOptions or None
        Injection ranges, resolution and simulation settings (None: defaults).

    Returns
    -------
    InjectionMargins
        Gain-increase, gain-reduction and delay brackets beside the frequency-domain
        margins.

    Raises
    ------
    ModelError
        The loop cannot be built (see :func:`rocketlin.simulation.loop_model`).
    """
    opts = options or InjectionOptions()
    model = loop_model(vehicle, time_slice, axis=axis, options=opts.loop, actuator=True)
    g = model.system.subsystem(inputs=[f"cmd.{axis}"], outputs=[model.law_output])
    a, b, c, d = (np.asarray(m, dtype=float) for m in (g.A, g.B, g.C, g.D))
    tau = model.delay
    h = float(opts.dt)
    phi, g0, g1 = foh_step(a, b, h)

    loop = tvc_loop(vehicle, time_slice, axis=axis, options=opts.loop)
    report = stability_margins(loop.system, delay=loop.delay)
    nominal_map = _closed_loop_map(phi, g0, g1, c, d, 1.0, tau / h)
    crossovers = np.array([x.frequency for x in report.crossings.all], dtype=float)
    needed = required_duration(nominal_map, h, crossovers, options=opts)
    duration = needed if opts.duration is None else float(opts.duration)
    if duration < needed * (1.0 - 1e-9):
        warnings.warn(
            f"injection at {time_slice.name!r} ({axis}): a {duration:g} s run is shorter than "
            f"the {needed:.4g} s the loop needs ({opts.periods:g} periods of its slowest "
            "crossover and closed-loop pole); the divergence test may misjudge slow growth — "
            "leave InjectionOptions.duration=None to choose it from the loop",
            InjectionWarning,
            stacklevel=2,
        )
    rng = np.random.default_rng(opts.seed)
    runs = 0
    steps = int(round(duration / h))

    def rate(gain: float, extra: float) -> float:
        nonlocal runs
        runs += 1
        f = _closed_loop_map(phi, g0, g1, c, d, gain, (tau + extra) / h)
        z0 = rng.standard_normal(f.shape[0])
        return growth_rate(f, z0, steps=steps, sample_every=int(opts.sample_every), dt=h)

    nominal_rate = rate(1.0, 0.0)
    nominal_unstable = nominal_rate > opts.growth_tol
    nan2 = (math.nan, math.nan)
    if nominal_unstable:  # no margin to inject from
        up = down = dly = (np.nan, np.nan, nan2)
    else:
        tol = opts.growth_tol
        up = _bracket(lambda x: rate(10 ** (x / 20), 0.0), opts.gain_step_db, opts.max_gain_db,
                      opts.refine, tol, nominal_rate)  # fmt: skip
        down = _bracket(lambda x: rate(10 ** (-x / 20), 0.0), opts.gain_step_db,
                        opts.max_gain_db, opts.refine, tol, nominal_rate)  # fmt: skip
        dly = _bracket(lambda x: rate(1.0, x), opts.delay_step, opts.max_delay, opts.refine, tol,
                       nominal_rate)  # fmt: skip

    gms = report.gain_margins_db
    pos, neg = gms[gms > 0], gms[gms < 0]
    fd_up = float(pos.min()) if pos.size else np.inf
    fd_down = float(neg.max()) if neg.size else -np.inf
    fd_delay = float(report.delay_margin)
    gt = float(opts.growth_tol)
    return InjectionMargins(
        vehicle=vehicle.name,
        slice_name=time_slice.name,
        t=float(time_slice.t),
        axis=axis,
        delay=tau,
        dt=h,
        nominal_stable=not nominal_unstable,
        frequency_stable=bool(report.stable),
        gain_increase=MarginBracket(
            "gain_increase", up[0], up[1], fd_up, opts.max_gain_db, "dB", up[2], gt
        ),  # fmt: skip
        gain_reduction=MarginBracket(
            "gain_reduction", -down[0], -down[1], fd_down, -opts.max_gain_db, "dB", down[2], gt
        ),
        delay_margin=MarginBracket(
            "delay", dly[0], dly[1], fd_delay, opts.max_delay, "s", dly[2], gt
        ),  # fmt: skip
        runs=runs,
        duration=duration,
        required_duration=needed,
    )


def required_duration(
    f: np.ndarray, dt: float, crossovers: np.ndarray, *, options: InjectionOptions
) -> float:
    """Run length the loop needs (module docstring), s.

    Parameters
    ----------
    f : ndarray, shape (n, n)
        The nominal closed-loop map z_{k+1} = F z_k of step ``dt`` (s).
    crossovers : ndarray
        Gain and phase crossover frequencies of the loop, rad/s.
    options : InjectionOptions
    """
    mu = np.linalg.eigvals(f)
    mu = mu[np.abs(mu) > 0.0]
    s = np.log(mu.astype(complex)) / dt
    floor = float(options.omega_floor)
    # a period 2π/|s| for an oscillation, a time constant 1/|s| for a real pole
    scale = np.where(np.abs(s.imag) > 1e-9 * np.abs(s), 2.0 * np.pi, 1.0)
    spans = list(scale / np.maximum(np.abs(s), floor))
    wc = np.asarray(crossovers, dtype=float)
    wc = wc[np.isfinite(wc) & (wc > 0.0)]
    spans += list(2.0 * np.pi / np.maximum(wc, floor))
    need = options.periods * max(spans, default=0.0)
    return float(np.clip(need, options.min_duration, options.max_duration))


def growth_rate(
    f: np.ndarray, z0: np.ndarray, *, steps: int, sample_every: int, dt: float
) -> float:
    """Growth rate σ (1/s) of z_{k+1} = F z_k from ``z0`` over ``steps`` steps (module
    docstring); on a blow-up past 10¹⁰ the mean rate up to it."""
    fs = np.linalg.matrix_power(np.asarray(f, dtype=float), sample_every)
    n_samples = max(8, steps // sample_every)
    n = fs.shape[0]
    # samples advance in blocks: [F_s; F_s²; …; F_s^m] z, one product per block of m samples
    m = max(1, min(_BLOCK, n_samples, _BLOCK_ENTRIES // (n * n)))
    powers = np.empty((m, n, n))
    powers[0] = fs
    for i in range(1, m):
        powers[i] = fs @ powers[i - 1]
    stacked = powers.reshape(m * n, n)
    norms = np.empty(n_samples + 1)
    z = np.array(z0, dtype=float)
    norms[0] = np.linalg.norm(z)
    j = 0
    with np.errstate(over="ignore", invalid="ignore"):
        while j < n_samples:
            take = min(m, n_samples - j)
            block = (stacked[: take * n] @ z).reshape(take, n)
            r = np.linalg.norm(block, axis=1)
            bad = np.flatnonzero(~np.isfinite(r) | (r > _BLOWUP * norms[0]))
            if bad.size:
                return float(np.log(_BLOWUP) / ((j + bad[0] + 1) * sample_every * dt))
            norms[j + 1 : j + take + 1] = r
            z = block[-1]
            j += take
    half = norms[n_samples // 2 :]
    windows = np.array_split(half, 4)
    env = np.log(np.array([w.max() for w in windows]) + 1e-300)
    centres = np.array([np.mean(x) for x in np.array_split(np.arange(half.size), 4)])
    return float(np.polyfit(centres * sample_every * dt, env, 1)[0])


def diverges(
    f: np.ndarray,
    z0: np.ndarray,
    *,
    steps: int,
    sample_every: int,
    dt: float,
    growth_tol: float,
) -> bool:
    """True when z_{k+1} = F z_k from ``z0`` diverges over ``steps`` steps (module docstring)."""
    return growth_rate(f, z0, steps=steps, sample_every=sample_every, dt=dt) > growth_tol


def _closed_loop_map(phi, g0, g1, c, d, gain, delay_steps) -> np.ndarray:
    """F of z_{k+1} = F z_k, z = [x; y_{k−1}, …, y_{k−N−1}], for cmd = gain·law(t − τ)."""
    n = phi.shape[0]
    c = c.reshape(n)
    d = float(d.reshape(()))
    big_n = int(np.floor(delay_steps + 1e-9))
    frac = float(delay_steps - big_n) if delay_steps - big_n > 1e-9 else 0.0
    if big_n == 0:
        if frac > 0:
            raise ModelError(
                "injection: the loop delay is shorter than the step; lower InjectionOptions.dt"
            )
        # no delay: v_k = gain·y_k = gain·(c x_k + d v_k) → v_k = gain·c x_k / (1 − gain·d)
        k = gain / (1.0 - gain * d)
        lhs = np.eye(n) - k * np.outer(g1.reshape(n), c)
        rhs = phi + k * np.outer(g0.reshape(n), c)
        return np.linalg.solve(lhs, rhs)
    m = big_n + 1
    size = n + m
    xs = slice(0, n)

    def past(i: int) -> np.ndarray:  # row selecting y_{k−1−i}
        row = np.zeros(size)
        row[n + i] = 1.0
        return row

    v_k = gain * ((1.0 - frac) * past(big_n - 1) + frac * past(big_n))
    y_k = np.zeros(size)
    y_k[xs] = c
    y_k = y_k + d * v_k
    if big_n >= 2:
        v_k1 = gain * ((1.0 - frac) * past(big_n - 2) + frac * past(big_n - 1))
    else:
        v_k1 = gain * ((1.0 - frac) * y_k + frac * past(0))
    f = np.zeros((size, size))
    f[xs, xs] = phi
    f[xs, :] += np.outer(g0.reshape(n), v_k) + np.outer(g1.reshape(n), v_k1)
    f[n, :] = y_k
    for i in range(1, m):
        f[n + i, n + i - 1] = 1.0
    return f


def _bracket(rate, step: float, limit: float, refine: int, tol: float, rate0: float):
    """(last stable, first unstable, (σ there, σ there)) on the grid step, 2·step, … ≤ limit;
    then bisection. ``rate0`` is σ at no change."""
    n = int(np.floor(limit / step + 1e-9))
    lo, r_lo = 0.0, rate0
    for j in range(1, n + 1):
        x = j * step
        r = rate(x)
        if r > tol:
            hi, r_hi = x, r
            for _ in range(refine):
                mid = 0.5 * (lo + hi)
                rm = rate(mid)
                if rm > tol:
                    hi, r_hi = mid, rm
                else:
                    lo, r_lo = mid, rm
            return lo, hi, (r_lo, r_hi)
        lo, r_lo = x, r
    return lo, float("nan"), (r_lo, float("nan"))
