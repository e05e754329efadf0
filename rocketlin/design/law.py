"""A candidate control law (gains + filters) evaluated on :class:`LoopChannels`.

For a law with gains (kp, kd, ki, ka) and filters F_path (the :class:`FilterSpec` entries of
each path in series, as in :mod:`rocketlin.blocks.control_law`),

    L(jω) = e^(−jωτ)·F_cmd(jω)·[ (kp + ki/(jω))·F_att(jω)·H_att(jω)
                                 + kd·F_rate(jω)·H_rate(jω) + ka·F_acc(jω)·H_acc(jω) ].

(on sampled channels, :mod:`rocketlin.design.sampled`, the law's prototypes at the warped
frequency jν(ω) and the channels at z = e^(jωT)) plus, when the vehicle flies drift feedback, kv/s on the accelerometer path and the navigation
row H_nav (inside F_cmd): the drift gains kv, kpos, kvel are those the channels hold
(:attr:`LoopChannels.drift`, the vehicle's at the slice), not design variables — a law may leave
them 0 (they are added) or state the channels' own values; other values are an error, since
the channels were split with the vehicle's drift loop (:func:`with_drift` gives the law's
gains with them, for the designed schedule).

:func:`loop_response` evaluates it on the channels' grid in O(m) per law, and
:func:`loop_state_space` gives its delay-free state space (channels in series with the law:
path filters, the integrator, the command filter) for closed-loop eigenvalues. Both are checked
against :func:`rocketlin.loops.tvc_loop` in the tests.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import lru_cache

import numpy as np

from .._frozen import value_object
from ..blocks import filter_at, filter_from_spec
from ..errors import ModelError
from ..vehicle.model import AxisGains, ControllerSpec, FilterSpec, Vehicle
from ._results import ToDict
from .channels import CHANNELS, LoopChannels
from .sampled import law_axis, prototype_channels

__all__ = [
    "DesignLaw",
    "filter_response",
    "path_responses",
    "loop_response",
    "loop_state_space",
    "with_drift",
    "with_law",
]

_PATH_OF = {"attitude": "attitude", "rate": "rate", "accel": "accel"}


@value_object
@dataclass(frozen=True)
class DesignLaw(ToDict):
    """Gains of one axis and the controller's filters (shared by the axes, as in the file).

    Attributes
    ----------
    gains : AxisGains
    filters : tuple of FilterSpec
    """

    gains: AxisGains
    filters: tuple[FilterSpec, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        object.__setattr__(self, "filters", tuple(self.filters))


def _key(spec: FilterSpec, t: float | None):
    params = tuple(
        sorted((k, tuple(v) if isinstance(v, list | tuple) else v) for k, v in spec.params.items())
    )
    return spec.kind, params, t


@lru_cache(maxsize=4096)
def _abcd_cached(kind, params, t):
    sys = filter_from_spec(FilterSpec(kind=kind, params=dict(params)), t=t)
    return np.asarray(sys.A), np.asarray(sys.B), np.asarray(sys.C), np.asarray(sys.D)


def _abcd(spec: FilterSpec, t: float | None):
    if any(isinstance(v, Mapping) or callable(v) or hasattr(v, "times")
           for v in spec.params.values()):  # fmt: skip
        spec = filter_at(spec, t)  # a scheduled filter: its parameters at t, then cached
    try:
        return _abcd_cached(*_key(spec, t))
    except TypeError:  # unhashable (scheduled) parameter: no cache
        sys = filter_from_spec(spec, t=t)
        return np.asarray(sys.A), np.asarray(sys.B), np.asarray(sys.C), np.asarray(sys.D)


def _eval_abcd(abcd, s: np.ndarray) -> np.ndarray:
    a, b, c, d = abcd
    n = a.shape[0]
    if n == 0:
        return np.full(s.shape, d[0, 0], dtype=complex)
    lhs = s[:, None, None] * np.eye(n) - a
    x = np.linalg.solve(lhs, np.broadcast_to(b, (s.size, n, 1)))
    return (c @ x)[:, 0, 0] + d[0, 0]


def filter_response(spec: FilterSpec, omega: np.ndarray, *, t: float | None = None) -> np.ndarray:
    """F(jω) of one filter at ``omega`` (rad/s, shape (m,)); shape (m,).

    The second-order families are evaluated from their transfer functions (the formulas of
    :mod:`rocketlin.blocks.filters`), the others from their state space.

    Parameters
    ----------
    spec : FilterSpec
        The filter.
    omega : ndarray, shape (m,)
        Frequencies, rad/s.
    t : float or None
        Flight time, s, for scheduled parameters.
    """
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    s = 1j * w
    p = spec.params
    plain = all(isinstance(v, int | float) for v in p.values())
    if plain and spec.kind == "lowpass2":
        wn, z = float(p["omega"]), float(p["zeta"])
        return wn * wn / (s * s + 2 * z * wn * s + wn * wn)
    if plain and spec.kind == "notch":
        wn, zn, zd = float(p["omega"]), float(p["zeta_num"]), float(p["zeta_den"])
        return (s * s + 2 * zn * wn * s + wn * wn) / (s * s + 2 * zd * wn * s + wn * wn)
    if plain and spec.kind == "leadlag":
        wz, wp = float(p["omega_zero"]), float(p["omega_pole"])
        return (s / wz + 1.0) / (s / wp + 1.0)
    return _eval_abcd(_abcd(spec, t), s)


def path_responses(
    filters: Sequence[FilterSpec], omega: np.ndarray, *, t: float | None = None
) -> dict[str, np.ndarray]:
    """Product of the filters of each path at ``omega``: keys 'attitude', 'rate', 'accel',
    'command', values shape (m,).

    Parameters
    ----------
    filters : sequence of FilterSpec
        The law's filters, each on its ``path``.
    omega : ndarray, shape (m,)
        Frequencies, rad/s.
    t : float or None
        Flight time, s, for scheduled parameters.
    """
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    out = {p: np.ones(w.size, dtype=complex) for p in ("attitude", "rate", "accel", "command")}
    for f in filters:
        if f.path not in out:
            raise ModelError(f"filter {f.name or f.kind!r}: unknown path {f.path!r}")
        out[f.path] = out[f.path] * filter_response(f, w, t=t)
    return out


def loop_response(
    channels: LoopChannels,
    law: DesignLaw,
    omega: np.ndarray | None = None,
    *,
    delay: bool = True,
) -> np.ndarray:
    """L(jω) of ``law`` on ``channels`` (module docstring); shape (m,).

    Parameters
    ----------
    channels : LoopChannels
    law : DesignLaw
    omega : ndarray, optional
        Frequencies, rad/s; default the channels' grid (fast path).
    delay : bool
        Include e^(−jωτ).
    """
    if omega is None:
        w, H = np.asarray(channels.omega), np.asarray(channels.H)
    else:
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        H = channels.channel_response(w)
    g = with_drift(channels, law.gains)
    _check_gains(channels, g)
    nu, filters = law_axis(channels, w, law.filters)  # ν = ω for continuous channels
    f = path_responses(filters, nu, t=channels.t)
    s = 1j * nu
    att = g.kp + (g.ki / s if g.ki else 0.0)
    total = att * f["attitude"] * H[0] + g.kd * f["rate"] * H[1]
    if g.ka or g.kv:
        total = total + (g.ka + (g.kv / s if g.kv else 0.0)) * f["accel"] * H[2]
    if channels.has_nav:
        total = total + (np.asarray(channels.H_nav) if omega is None else channels.nav_response(w))
    total = total * f["command"]
    if delay and channels.delay:
        total = total * np.exp(-1j * w * channels.delay)
    return total


_DRIFT = ("kv", "kpos", "kvel")


def with_drift(channels: LoopChannels, gains: AxisGains) -> AxisGains:
    """``gains`` with the drift gains (kv, kpos, kvel) the channels hold (module docstring).

    Parameters
    ----------
    channels : LoopChannels
        Their :attr:`~LoopChannels.drift` gains are used.
    gains : AxisGains
        Gains of a candidate law, SI; its drift gains 0 or the channels' own.

    Returns
    -------
    AxisGains

    Raises
    ------
    ModelError
        ``gains`` states a non-zero drift gain other than the channels' own.
    """
    held = channels.drift
    bad = [
        f"{k}={getattr(gains, k):g} (the channels hold {getattr(held, k):g})"
        for k in _DRIFT
        if getattr(gains, k) and not np.isclose(getattr(gains, k), getattr(held, k), rtol=1e-12)
    ]
    if bad:
        raise ModelError(
            f"{channels.vehicle} {channels.slice_name} {channels.axis}: the drift gains are"
            f" held by the channels (the vehicle's at the slice), not designed; the law has"
            f" {', '.join(bad)}. Leave them 0 in the law, or build the channels from a vehicle"
            " that flies the drift gains you want"
        )
    if all(getattr(gains, k) == getattr(held, k) for k in _DRIFT):
        return gains
    return replace(gains, kv=held.kv, kpos=held.kpos, kvel=held.kvel)


def _check_gains(channels: LoopChannels, gains: AxisGains) -> None:
    if (gains.ka or gains.kv) and "accel" not in channels.available:
        raise ModelError(
            f"{channels.vehicle} {channels.slice_name}: ka or kv ≠ 0 needs channels built with"
            " accelerometer=True"
        )


@lru_cache(maxsize=2048)
def _paths_cached(key, t):
    filters = [FilterSpec(kind=k, params=dict(p), path=path) for k, p, path in key]
    paths = {}
    for name in (*CHANNELS, "command"):
        parts = [_abcd(f, t) for f in filters if f.path == _PATH_OF.get(name, name)]
        paths[name] = _cascade(parts)
    return paths


def _path_abcd(filters: Sequence[FilterSpec], t: float | None):
    try:
        key = tuple((f.kind, _key(f, None)[1], f.path) for f in filters)
        hash(key)
    except TypeError:
        key = None
    if key is not None:
        return _paths_cached(key, t)
    out = {}
    for name in (*CHANNELS, "command"):
        out[name] = _cascade([_abcd(f, t) for f in filters if f.path == _PATH_OF.get(name, name)])
    return out


def loop_state_space(channels: LoopChannels, law: DesignLaw):
    """Delay-free (A, b, c, d) of L for ``law``: shapes (n, n), (n,), (n,), float.

    States: the channels', then each path's filter states (attitude, rate, accel), the
    integrators (∫ of the filtered attitude when ki ≠ 0, of the filtered accelerometer when
    kv ≠ 0) and the command filter's. The held navigation row adds to v directly.

    For sampled channels (:mod:`rocketlin.design.sampled`) it is the continuous *bilinear
    prototype* of the sampled loop — channels with their whole frames, the law's filter
    prototypes — whose plain Tustin map at T is the loop as flown: same stability, eigenvalues
    mapped by z = (2/T + λ)/(2/T − λ).

    Parameters
    ----------
    channels : LoopChannels
        The loop's unit-gain channels at one slice.
    law : DesignLaw
        Gains and filters of the law.
    """
    if channels.sample_period is not None:
        filters = law_axis(channels, np.zeros(1), law.filters)[1]
        channels, law = prototype_channels(channels), replace(law, filters=filters)
    g = with_drift(channels, law.gains)
    _check_gains(channels, g)
    A_h, B_h, C_h, D_h = channels.A, channels.B, channels.C, channels.D
    paths = _path_abcd(law.filters, channels.t)
    gains = (g.kp, g.kd, g.ka)
    n_h = A_h.shape[0]
    sizes = [paths[name][0].shape[0] for name in CHANNELS]
    n_f = sum(sizes)
    integral = {"attitude": g.ki, "accel": g.kv}
    slots = {name: n_h + n_f + j for j, name in enumerate(k for k in CHANNELS if integral.get(k))}
    n_i = len(slots)
    ca, cb, cc, cd = paths["command"]
    n_c = ca.shape[0]
    n = n_h + n_f + n_i + n_c
    A = np.zeros((n, n))
    b = np.zeros(n)
    c = np.zeros(n)
    A[:n_h, :n_h] = A_h
    b[:n_h] = B_h
    # v = Σ_k gain_k·(C_k x_k + D_k y_k) + ki·∫(F_att y_att), y = C_h x_h + D_h u
    v_row = np.zeros(n)
    v_d = 0.0
    if channels.has_nav:
        v_row[:n_h] += channels.C_nav
        v_d += channels.D_nav
    off = n_h
    for k, name in enumerate(CHANNELS):
        fa, fb, fc, fd = paths[name]
        m = sizes[k]
        sl = slice(off, off + m)
        A[sl, sl] = fa
        A[sl, :n_h] += np.outer(fb[:, 0], C_h[k])
        b[sl] = fb[:, 0] * D_h[k]
        v_row[sl] += gains[k] * fc[0]
        v_row[:n_h] += gains[k] * fd[0, 0] * C_h[k]
        v_d += gains[k] * fd[0, 0] * D_h[k]
        if name in slots:
            i = slots[name]
            A[i, sl] = fc[0]
            A[i, :n_h] += fd[0, 0] * C_h[k]
            b[i] += fd[0, 0] * D_h[k]
            v_row[i] = integral[name]
        off += m
    # command filter driven by v
    cs = slice(n_h + n_f + n_i, n)
    if n_c:
        A[cs, cs] = ca
        A[cs, :] += np.outer(cb[:, 0], v_row)
        b[cs] += cb[:, 0] * v_d
    c[:] = cd[0, 0] * v_row
    if n_c:
        c[cs] += cc[0]
    d = float(cd[0, 0] * v_d)
    return A, b, c, d


def _series(first, second):
    a1, b1, c1, d1 = first
    a2, b2, c2, d2 = second
    n1, n2 = a1.shape[0], a2.shape[0]
    a = np.block([[a1, np.zeros((n1, n2))], [b2 @ c1, a2]])
    b = np.vstack([b1, b2 @ d1])
    c = np.hstack([d2 @ c1, c2])
    return a, b, c, d2 @ d1


def _cascade(parts):
    out = (np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.ones((1, 1)))
    for p in parts:
        out = _series(out, p)
    return out


def with_law(vehicle: Vehicle, axis_laws: dict[str, DesignLaw]) -> Vehicle:
    """The vehicle with fixed gains per axis and the filters of the laws (no schedule).

    All laws must share one filter set (the file has one filter list for every axis).
    """
    if not axis_laws:
        raise ModelError("with_law: give at least one axis law")
    filters = {law.filters for law in axis_laws.values()}
    if len(filters) != 1:
        raise ModelError("with_law: the axes' laws must share one filter set")
    ctl: ControllerSpec = vehicle.controller
    axes = dict(ctl.axes)
    axes.update({a: law.gains for a, law in axis_laws.items()})
    return replace(
        vehicle, controller=replace(ctl, axes=axes, filters=next(iter(filters)), schedule=None)
    )
