"""A candidate control law (gains + filters) evaluated on :class:`LoopChannels`.

For a law with gains (kp, kd, ki, ka) and filters F_path (the :class:`FilterSpec` entries of
each path in series, as in :mod:`rocketlin.blocks.control_law`),

    L(jω) = e^(−jωτ)·F_cmd(jω)·[ (kp + ki/(jω))·F_att(jω)·H_att(jω)
                                 + kd·F_rate(jω)·H_rate(jω) + ka·F_acc(jω)·H_acc(jω) ].

:func:`loop_response` evaluates it on the channels' grid in O(m) per law, and
:func:`loop_state_space` gives its delay-free state space (channels in series with the law:
path filters, the integrator, the command filter) for closed-loop eigenvalues. Both are checked
against :func:`rocketlin.loops.tvc_loop` in the tests.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from functools import lru_cache

import numpy as np

from ..blocks import filter_from_spec
from ..errors import ModelError
from ..vehicle.model import AxisGains, ControllerSpec, FilterSpec, Vehicle
from ._results import ToDict
from .channels import CHANNELS, LoopChannels

__all__ = [
    "DesignLaw",
    "filter_response",
    "path_responses",
    "loop_response",
    "loop_state_space",
    "with_law",
]

_PATH_OF = {"attitude": "attitude", "rate": "rate", "accel": "accel"}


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
    params = tuple(sorted((k, tuple(v) if isinstance(v, list | tuple) else v)
                          for k, v in spec.params.items()))
    return spec.kind, params, t


@lru_cache(maxsize=4096)
def _abcd_cached(kind, params, t):
    sys = filter_from_spec(FilterSpec(kind=kind, params=dict(params)), t=t)
    return np.asarray(sys.A), np.asarray(sys.B), np.asarray(sys.C), np.asarray(sys.D)


def _abcd(spec: FilterSpec, t: float | None):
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
    'command', values shape (m,)."""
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
    _check_gains(channels, law.gains)
    f = path_responses(law.filters, w, t=channels.t)
    g = law.gains
    s = 1j * w
    att = g.kp + (g.ki / s if g.ki else 0.0)
    total = att * f["attitude"] * H[0] + g.kd * f["rate"] * H[1]
    if g.ka:
        total = total + g.ka * f["accel"] * H[2]
    total = total * f["command"]
    if delay and channels.delay:
        total = total * np.exp(-s * channels.delay)
    return total


def _check_gains(channels: LoopChannels, gains: AxisGains) -> None:
    if gains.ka and "accel" not in channels.available:
        raise ModelError(
            f"{channels.vehicle} {channels.slice_name}: ka ≠ 0 needs channels built with"
            " accelerometer=True"
        )


def loop_state_space(channels: LoopChannels, law: DesignLaw):
    """Delay-free (A, b, c, d) of L for ``law``: shapes (n, n), (n,), (n,), float."""
    _check_gains(channels, law.gains)
    g = law.gains
    t = channels.t
    A_h, B_h, C_h, D_h = (np.asarray(x) for x in (channels.A, channels.B, channels.C, channels.D))
    gains = {"attitude": g.kp, "rate": g.kd, "accel": g.ka}
    # law: block-diagonal path filters (inputs: the 3 channel outputs), integrator, sum
    blocks = []
    for k, name in enumerate(CHANNELS):
        parts = [_abcd(f, t) for f in law.filters if f.path == _PATH_OF[name]]
        a, b, c, d = _cascade(parts)
        blocks.append((k, name, a, b, c, d))
    sizes = [blk[2].shape[0] for blk in blocks]
    n_f = sum(sizes)
    n_i = 1 if g.ki else 0
    A_l = np.zeros((n_f + n_i, n_f + n_i))
    B_l = np.zeros((n_f + n_i, 3))
    C_l = np.zeros((1, n_f + n_i))
    D_l = np.zeros((1, 3))
    off = 0
    for (k, name, a, b, c, d), size in zip(blocks, sizes, strict=True):
        sl = slice(off, off + size)
        A_l[sl, sl] = a
        B_l[sl, k] = b[:, 0]
        C_l[0, sl] = gains[name] * c[0]
        D_l[0, k] = gains[name] * d[0, 0]
        if name == "attitude" and n_i:
            A_l[n_f, sl] = c[0]
            B_l[n_f, k] = d[0, 0]
            C_l[0, n_f] = g.ki
        off += size
    cmd = _cascade([_abcd(f, t) for f in law.filters if f.path == "command"])
    A_l, B_l, C_l, D_l = _series((A_l, B_l, C_l, D_l), cmd)
    # channels (SIMO) then law (MISO)
    n_h = A_h.shape[0]
    n_l = A_l.shape[0]
    A = np.block([[A_h, np.zeros((n_h, n_l))], [B_l @ C_h, A_l]])
    b = np.concatenate([B_h, B_l @ D_h])
    c = np.concatenate([(D_l @ C_h)[0], C_l[0]])
    d = float((D_l @ D_h)[0])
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
