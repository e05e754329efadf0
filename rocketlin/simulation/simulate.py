"""Linear time-varying simulation of the scheduled TVC loop over a flight-time window.

The loop ``cmd(t) = law(t − τ)`` → actuator (rate and position limits as real nonlinearities,
:class:`~rocketlin.simulation.actuator.LimitedActuator`) → engine motion δ, δ̇, δ̈ → plant +
sensors + control law (:class:`~rocketlin.simulation.scheduled.ScheduledLoop`, interpolated in
time) is integrated with a fixed step h from a zero (trimmed) state, driven by the wind
(:mod:`.wind`). It is the time-domain check docs/theory/scheduling.md asks for: frozen-time margins do not
prove stability of the time-varying loop.

**Integration** (frozen-interval exact discretisation). The window is cut into intervals of
length ``frozen_interval``; on each, the linear part is frozen at the interval's midpoint and
discretised exactly for inputs linear over a step (:mod:`._discrete`, one matrix exponential per
interval), so stiff bending modes cost nothing in accuracy or stability. Per step: the delayed
command is read from the command history by linear interpolation (τ = (N + f)·h; a loop without
delay gets the one-step lag h of the explicit coupling), the actuator is advanced by RK4 with
its limits, and the linear part by x_{k+1} = Φx_k + Γ₀u_k + Γ₁u_{k+1} with
u = (δ, δ̇, δ̈, α_w). The step h is shortened so that the loop delay is at least one step.

**Outputs** (sampled every ``output_step``): attitude error ``{axis}.attitude_error`` (the rigid
θ; the command is zero), measured attitude, gimbal angle ``tvc.{axis}.delta`` and rate
``tvc.{axis}.delta_dot``, actuator command ``cmd.{axis}``, angle of attack ``{axis}.alpha``, the
load indicator ``{axis}.qbar_alpha`` = q̄·α (Pa·rad), the wind speed and angle, and bending
deflections ``{station}.{axis}.deflection`` (m). A run whose state norm passes
``divergence_limit``, or whose attitude error passes ``attitude_limit``, stops there and is
marked diverged.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from .._frozen import frozen_array, frozen_mapping, value_object
from ..axes import PlanarAxis
from ..errors import ModelError
from ..loops import LoopOptions
from ..plant import steering_engines
from ..vehicle.interpolation import SliceInterpolator, slice_interpolator
from ..vehicle.model import Vehicle
from ._discrete import foh_step
from .actuator import LimitedActuator
from .scheduled import ScheduledLoop, scheduled_loop
from .wind import WindProfile

__all__ = ["SimulationOptions", "SimulationResult", "simulate"]


@value_object
@dataclass(frozen=True, kw_only=True)
class SimulationOptions:
    """Options of :func:`simulate`.

    Parameters
    ----------
    loop : LoopOptions
        Plant formulation (mode truncation, slosh), sensor dynamics, sampling delay, and a fixed
        gain override (default: the vehicle's schedule).
    dt : float
        Largest integration step h, s.
    frozen_interval : float
        Length of the intervals over which the linear part is frozen, s.
    knot_spacing : float
        Largest spacing of the model knots, s (slice times and schedule breakpoints are added).
    output_step : float
        Sampling of the stored outputs, s.
    limits : bool
        Apply the actuator's rate and position limits (position: the actuator's, else the
        smallest gimbal travel of the steering engines).
    deflection_stations : tuple of str
        Stations whose bending deflection is output (default: the vehicle's sensor stations).
    divergence_limit : float
        Stop when the state norm exceeds this (states in SI units: m, rad, m/s, rad/s, modal
        coordinates √kg·m).
    attitude_limit : float
        Stop when the attitude error exceeds this, rad (the linear model no longer holds; with
        the actuator on its limits a loss of control stays finite but is a divergence).
    extra_gain : float
        Loop gain multiplier, a dimensionless factor (1: nominal), for time-domain what-if
        runs.
    extra_delay : float
        Delay added to the loop, s.
    """

    loop: LoopOptions = field(default_factory=LoopOptions)
    dt: float = 1e-3
    frozen_interval: float = 0.05
    knot_spacing: float = 1.0
    output_step: float = 0.01
    limits: bool = True
    deflection_stations: tuple[str, ...] | None = None
    divergence_limit: float = 1e6
    attitude_limit: float = 0.5
    extra_gain: float = 1.0
    extra_delay: float = 0.0

    def __post_init__(self) -> None:
        for name in (
            "dt",
            "frozen_interval",
            "knot_spacing",
            "output_step",
            "divergence_limit",
            "attitude_limit",
        ):
            if not getattr(self, name) > 0:
                raise ModelError(
                    f"SimulationOptions.{name} must be > 0, got {getattr(self, name)!r}"
                )
        if not self.extra_delay >= 0:
            raise ModelError(f"SimulationOptions.extra_delay must be ≥ 0 s, got {self.extra_delay}")
        if self.deflection_stations is not None:
            object.__setattr__(self, "deflection_stations", tuple(self.deflection_stations))


_UNITS = {
    "attitude_error": "rad",
    "attitude": "rad",
    "delta": "rad",
    "delta_dot": "rad/s",
    "cmd": "rad",
    "alpha": "rad",
    "qbar_alpha": "Pa·rad",
    "drift_rate": "m/s",
    "drift": "m",
    "wind_speed": "m/s",
    "wind_alpha": "rad",
    "deflection": "m",
    "qbar": "Pa",
}


@value_object
@dataclass(frozen=True)
class SimulationResult:
    """Time histories of one simulation run.

    Attributes
    ----------
    vehicle, axis : str
    t : ndarray, shape (n_samples,)
        Sample times, s.
    signals : Mapping[str, ndarray]
        Name → (n_samples,) history (names in the module docstring).
    units : Mapping[str, str]
        Name → unit.
    window : tuple of float
        (t_start, t_end) asked for, s.
    delay : float
        Loop delay simulated, s.
    dt : float
        Integration step, s.
    knots : ndarray
        Model knot times, s.
    gains : ndarray, shape (n_knots, 4)
        kp, kd, ki, ka at the knots.
    wind : WindProfile
    diverged : bool
    diverged_at : float or None
        Time the state norm passed the divergence limit, s.
    rate_limited : float
        Fraction of the steps with the actuator on its rate limit.
    position_limited : float
        Fraction of the steps with the actuator on its position limit (or command clipped).
    limits : tuple of (float or None)
        (rate limit rad/s, position limit rad) simulated.
    notes : tuple of str
    """

    vehicle: str
    axis: PlanarAxis
    t: np.ndarray
    signals: Mapping[str, np.ndarray]
    units: Mapping[str, str]
    window: tuple[float, float]
    delay: float
    dt: float
    knots: np.ndarray
    gains: np.ndarray
    wind: WindProfile
    diverged: bool
    diverged_at: float | None
    rate_limited: float
    position_limited: float
    limits: tuple[float | None, float | None]
    notes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "t", frozen_array(self.t))
        object.__setattr__(self, "knots", frozen_array(self.knots))
        object.__setattr__(self, "gains", frozen_array(self.gains))
        object.__setattr__(
            self, "signals", frozen_mapping({k: frozen_array(v) for k, v in self.signals.items()})
        )
        object.__setattr__(self, "units", frozen_mapping(self.units))

    def signal(self, name: str) -> np.ndarray:
        """History of ``name`` (shape (n_samples,))."""
        try:
            return self.signals[name]
        except KeyError:
            raise ModelError(f"no signal {name!r}; have {sorted(self.signals)}") from None

    def peak(self, name: str) -> float:
        """max |signal| over the run."""
        x = self.signal(name)
        return float(np.max(np.abs(x))) if x.size else 0.0

    @property
    def peaks(self) -> dict[str, float]:
        """max |signal| of every signal."""
        return {k: self.peak(k) for k in self.signals}

    @property
    def deflection_signals(self) -> tuple[str, ...]:
        """Names of the bending-deflection signals."""
        return tuple(k for k in self.signals if k.endswith(".deflection"))

    def to_dict(self, *, histories: bool = False) -> dict:
        """Plain-Python form; ``histories=True`` adds the sampled signals."""
        out = {
            "vehicle": self.vehicle,
            "axis": self.axis,
            "window": list(self.window),
            "delay": self.delay,
            "dt": self.dt,
            "knots": self.knots.tolist(),
            "diverged": self.diverged,
            "diverged_at": self.diverged_at,
            "rate_limited": self.rate_limited,
            "position_limited": self.position_limited,
            "limits": list(self.limits),
            "peaks": self.peaks,
            "units": dict(self.units),
            "wind": self.wind.to_dict(),
            "notes": list(self.notes),
        }
        if histories:
            out["t"] = self.t.tolist()
            out["signals"] = {k: v.tolist() for k, v in self.signals.items()}
        return out


def simulate(
    vehicle: Vehicle,
    *,
    t_start: float,
    t_end: float,
    axis: PlanarAxis = "pitch",
    wind: WindProfile | None = None,
    options: SimulationOptions | None = None,
    interpolator: SliceInterpolator | None = None,
) -> SimulationResult:
    """Simulate the scheduled ``axis`` loop of ``vehicle`` over [t_start, t_end] (s).

    Parameters
    ----------
    vehicle : Vehicle
    t_start, t_end : float
        Flight-time window, s, inside one configuration of the slices.
    axis : {"pitch", "yaw"}
    wind : WindProfile, optional
        Default: no wind (a zero response; give a wind to excite the loop).
    options : SimulationOptions, optional
    interpolator : SliceInterpolator, optional
        Slice interpolation with tracks made elsewhere (default: :func:`slice_interpolator`).

    Raises
    ------
    ModelError
        The loop cannot be built over the window; VehicleDataError for a window outside the
        slices or across a configuration change.
    """
    opts = options or SimulationOptions()
    wind = wind or WindProfile()
    interp = interpolator or slice_interpolator(vehicle)
    stations = opts.deflection_stations
    if stations is None:
        stations = tuple(dict.fromkeys(s.station for s in vehicle.sensors))
    model = scheduled_loop(
        interp,
        t_start=t_start,
        t_end=t_end,
        axis=axis,
        options=opts.loop,
        knot_spacing=opts.knot_spacing,
        deflection_stations=stations,
    )
    travel = [e.max_deflection for e in steering_engines(vehicle, interp.at(t_start))]
    act = LimitedActuator.from_spec(
        vehicle.actuator, limits=opts.limits, position_limit=min(travel) if travel else None
    )
    return _run(vehicle.name, model, act, wind, opts, float(t_start), float(t_end), stations)


@dataclass(frozen=True)
class _Timing:
    """Step h, step count, delay as (N + f)·h, steps per frozen interval and per output."""

    h: float
    n_steps: int
    big_n: int
    frac: float
    sub: int
    every: int
    notes: tuple[str, ...]


def _timing(tau: float, opts: SimulationOptions, t0: float, t1: float) -> _Timing:
    h = float(opts.dt)
    notes = []
    if 0.0 < tau < h:
        h = tau
        notes.append(f"step shortened to the loop delay {tau:g} s")
    if tau == 0.0:
        notes.append(f"no loop delay: the explicit coupling adds one step ({h:g} s)")
    n_steps = int(np.ceil((t1 - t0) / h - 1e-9))
    h = (t1 - t0) / n_steps
    big_n = int(np.floor(tau / h + 1e-9))
    frac = tau / h - big_n if tau / h - big_n > 1e-9 else 0.0
    return _Timing(
        h=h,
        n_steps=n_steps,
        big_n=big_n,
        frac=frac,
        sub=max(1, int(round(opts.frozen_interval / h))),
        every=max(1, int(round(opts.output_step / h))),
        notes=tuple(notes),
    )


def _run(name, model: ScheduledLoop, act: LimitedActuator, wind, opts, t0, t1, stations):
    axis = model.axis
    tau = model.delay + opts.extra_delay
    timing = _timing(tau, opts, t0, t1)
    h, n_steps, big_n, frac, sub, every = (
        timing.h,
        timing.n_steps,
        timing.big_n,
        timing.frac,
        timing.sub,
        timing.every,
    )
    inputs = model.inputs
    order = [f"tvc.{axis}.delta", f"tvc.{axis}.delta_dot", f"tvc.{axis}.delta_ddot"]
    order.append(f"wind.{axis}.alpha")
    if order[2] in inputs and not act.has_acceleration:
        raise ModelError(
            "simulate: the plant needs the engine acceleration δ̈ but the first-order actuator"
            " gives none; use a second- or third-order actuator model"
        )
    # input u = (δ, δ̇, δ̈, α_w): columns of B and D in that order (zero where the plant has none)
    sel = np.zeros((len(inputs), 4))
    for j, nm in enumerate(order):
        if nm in inputs:
            sel[inputs.index(nm), j] = 1.0
    outs = model.outputs
    i_law = outs.index(f"law.{axis}")
    monitor = {
        f"{axis}.attitude_error": outs.index(f"{axis}.theta"),
        f"{axis}.alpha": outs.index(f"{axis}.alpha"),
    }
    if f"{axis}.drift_rate" in outs:
        monitor[f"{axis}.drift_rate"] = outs.index(f"{axis}.drift_rate")
    for k, nm in enumerate(outs):
        if nm.endswith(f".{axis}.attitude") or nm.endswith(".deflection"):
            monitor[nm] = k
    i_mon = np.array(list(monitor.values()), dtype=int)

    gain = float(opts.extra_gain)
    hist = np.zeros(n_steps + 1)  # law output history at the steps

    def command(k: int) -> float:
        """Delayed command at step k: gain·law(t_k − τ)."""
        j = k - 1 if tau == 0.0 else k - big_n
        a = hist[j] if j >= 0 else 0.0
        if frac == 0.0:
            return gain * a
        b = hist[j - 1] if j - 1 >= 0 else 0.0
        return gain * ((1.0 - frac) * a + frac * b)

    n_x = len(model.states)
    x = np.zeros(n_x)
    a_state = act.initial_state()
    times = t0 + h * np.arange(n_steps + 1)
    alpha_w = wind.alpha(times, np.interp(times, model.times, model.velocity))
    qbar = np.interp(times, model.times, model.qbar)
    n_out = n_steps // every + 1
    rec = np.zeros((n_out, i_mon.size + 3))  # monitors, δ, δ̇, cmd
    v_k = command(0)
    delta, rate, acc = act.outputs(a_state, v_k)
    u_k = np.array([delta, rate, acc, alpha_w[0]])
    _, _, c, d = model.matrices(t0)
    d4 = d @ sel
    rec[0, : i_mon.size] = (c @ x + d4 @ u_k)[i_mon]
    rec[0, i_mon.size :] = delta, rate, v_k
    hist[0] = float(c[i_law] @ x + d4[i_law] @ u_k)
    n_rate = n_pos = 0
    diverged_at = None
    last = 0
    limit, theta_limit = opts.divergence_limit, opts.attitude_limit
    for start in range(0, n_steps, sub):
        stop = min(start + sub, n_steps)
        tm = t0 + h * 0.5 * (start + stop)
        a_m, b_m, c, d = model.matrices(tm)
        phi, g0, g1 = foh_step(a_m, b_m @ sel, h)
        step_map = np.hstack([phi, g0, g1])
        d4 = d @ sel
        c_law, d_law = np.array(c[i_law]), np.array(d4[i_law])
        for k in range(start, stop):
            v_next = command(k + 1)
            a_state = act.step(a_state, v_k, v_next, h)
            delta, rate, acc = act.outputs(a_state, v_next)
            if act.rate_limit is not None or act.position_limit is not None:
                on_rate, on_pos = act.limited(a_state, v_next)
                n_rate += int(on_rate)
                n_pos += int(on_pos)
            u_next = np.array([delta, rate, acc, alpha_w[k + 1]])
            x = step_map @ np.concatenate((x, u_k, u_next))
            hist[k + 1] = float(c_law @ x + d_law @ u_next)
            u_k, v_k = u_next, v_next
            if (k + 1) % every == 0:
                last = (k + 1) // every
                rec[last, : i_mon.size] = (c @ x + d4 @ u_next)[i_mon]
                rec[last, i_mon.size :] = delta, rate, v_next
                norm = float(np.linalg.norm(x))
                if not np.isfinite(norm) or norm > limit or abs(rec[last, 0]) > theta_limit:
                    diverged_at = float(times[k + 1])
                    break
        if diverged_at is not None:
            break
    cols = {key: rec[:, i] for i, key in enumerate(monitor)}
    cols["tvc.delta"], cols["tvc.delta_dot"], cols["cmd"] = rec[:, -3], rec[:, -2], rec[:, -1]
    rec = cols
    n_keep = last + 1
    t_out = times[::every][:n_keep]
    signals = {
        f"{axis}.attitude_error": rec[f"{axis}.attitude_error"],
        **{k: v for k, v in rec.items() if k.endswith(f".{axis}.attitude")},
        f"tvc.{axis}.delta": rec["tvc.delta"],
        f"tvc.{axis}.delta_dot": rec["tvc.delta_dot"],
        f"cmd.{axis}": rec["cmd"],
        f"{axis}.alpha": rec[f"{axis}.alpha"],
        f"{axis}.qbar_alpha": qbar[::every][: rec[f"{axis}.alpha"].size] * rec[f"{axis}.alpha"],
        f"wind.{axis}.speed": wind.speed(times[::every]),
        f"wind.{axis}.alpha": alpha_w[::every],
        f"{axis}.qbar": qbar[::every],
        **{k: v for k, v in rec.items() if k.endswith(".deflection")},
    }
    if f"{axis}.drift_rate" in rec:  # drift: the lateral velocity and its time integral
        vz = np.asarray(rec[f"{axis}.drift_rate"])[:n_keep]
        signals[f"{axis}.drift_rate"] = vz
        signals[f"{axis}.drift"] = np.concatenate(
            ([0.0], np.cumsum(0.5 * (vz[1:] + vz[:-1]) * np.diff(t_out[: vz.size])))
        )
    signals = {k: np.asarray(v)[:n_keep] for k, v in signals.items()}
    units = {k: _unit(k) for k in signals}
    steps_done = max(1, (n_keep - 1) * every)
    return SimulationResult(
        vehicle=name,
        axis=axis,
        t=t_out,
        signals=signals,
        units=units,
        window=(t0, t1),
        delay=tau,
        dt=h,
        knots=model.times,
        gains=model.gains,
        wind=wind,
        diverged=diverged_at is not None,
        diverged_at=diverged_at,
        rate_limited=float(n_rate / steps_done),
        position_limited=float(n_pos / steps_done),
        limits=(act.rate_limit, act.position_limit),
        notes=timing.notes + _station_notes(stations, signals, axis),
    )


def _unit(name: str) -> str:
    tail = name.rsplit(".", 1)[-1]
    if tail == "speed":
        return "m/s"
    if name.startswith("wind.") and tail == "alpha":
        return "rad"
    return _UNITS.get(tail, "rad")


def _station_notes(stations: Sequence[str], signals, axis: str) -> tuple[str, ...]:
    missing = [s for s in stations if f"{s}.{axis}.deflection" not in signals]
    return (f"no deflection output for stations {missing}",) if missing else ()
