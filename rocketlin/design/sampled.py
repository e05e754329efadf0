"""Design against the exact sampled-data loop: channels and law at z = e^(jωT).

When the vehicle's ``[controller] sampling = "exact"`` (or ``LoopOptions(sampling="exact")``),
:func:`rocketlin.design.loop_channels` splits the *exact* sampled loop of
:func:`rocketlin.loops.tvc_loop`: the analog part (actuator, plant, sensor dynamics,
anti-aliasing filters) discretised exactly behind the zero-order hold, with the fractional
computation delay inside the discrete state space and the whole frames m left as z^(−m)
(docs/theory/blocks.md). The channels H_k(z) are then discrete (``LoopChannels.sample_period``
= T) and the law is the one the flight computer runs: its filters are realised by the Tustin map
(prewarped at their characteristic frequencies unless ``discretisation = "tustin"``), the
integrators by the trapezoidal rule.

**The law on the unit circle.** The Tustin map substitutes s = (2/T)(z − 1)/(z + 1); on the unit
circle z = e^(jωT) this is s = jν with the *warped* frequency

    ν(ω) = (2/T)·tan(ωT/2),                       0 < ω < π/T,

so a filter realised from its continuous prototype F_p has F_d(e^(jωT)) = F_p(jν(ω)) exactly,
and the trapezoidal integrator is 1/(jν). Prewarping F at ω₀ is the plain map of the prototype
F(r·s), r = (ω₀T/2)/tan(ω₀T/2) (:func:`rocketlin.blocks.prewarp_scale`): for the low-pass,
Butterworth, notch and lead-lag families that is the same family with every frequency divided
by r (:func:`prototype_filters`); a ``discrete`` filter (coefficients in z from the file) enters
as its bilinear prototype, a ``tf`` filter as it is. So

    L(e^(jωT)) = e^(−jωmT)·F_cmd,p(jν)·[ (kp + ki/(jν))·F_att,p(jν)·H_att(e^(jωT))
                                         + kd·F_rate,p(jν)·H_rate(e^(jωT)) + … ],

evaluated by :func:`rocketlin.design.loop_response` on the channels' grid, which lies in
(0, π/T) and carries the modes at their folded (alias) frequencies
(:func:`rocketlin.analysis.vehicle.fold_modes`). The design's criteria (crossings, mode
bands, margins, disk and delay margins) are therefore those of the discrete loop.

**Stability.** The Tustin map is a bijection of the open left half plane onto the open unit
disk, and substituting s ↔ z commutes with interconnection, so the discrete closed loop is
stable exactly when the closed loop of the continuous *bilinear prototypes* is: the channels
with their whole frames (:func:`prototype_channels`, built with
:func:`rocketlin.blocks.bilinear_prototype`; z^(−1) becomes the all-pass (c − s)/(c + s),
c = 2/T) in series with the law's prototype. :func:`rocketlin.design.surrogate.closed_loop_growth`
takes the eigenvalues of that continuous closed loop, with no Padé approximation (the delay is
inside, exact). The prototype's eigenvalues λ_s map to those of the discrete closed loop by
z = (c + λ_s)/(c − λ_s) (checked against the exact loop's eigenvalues in the tests).

References: Franklin, Powell & Workman, *Digital Control of Dynamic Systems*, 3rd ed., 1998,
§6.3 (Tustin, prewarping); Åström & Wittenmark, *Computer-Controlled Systems*, 3rd ed., 1997,
§2.3 and §8.2; docs/theory/design.md, docs/theory/blocks.md.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np
import scipy.signal

from .._frozen import frozen_array
from ..blocks import filter_at
from ..blocks.filters import characteristic_frequency
from ..blocks.sampling import bilinear_prototype, prewarp_scale
from ..errors import ModelError
from ..linsys import LinearSystem
from ..vehicle.model import FilterSpec

__all__ = [
    "warped_frequency",
    "filter_on",
    "prototype_filters",
    "law_axis",
    "prototype_channels",
    "discrete_s_poles",
]

_SCALED = {
    "lowpass2": ("omega",),
    "butterworth": ("omega",),
    "notch": ("omega",),
    "leadlag": ("omega_zero", "omega_pole"),
}


def warped_frequency(omega: np.ndarray, period: float) -> np.ndarray:
    """ν = (2/T)·tan(ωT/2), rad/s: where the Tustin map evaluates a prototype at z = e^(jωT).

    Parameters
    ----------
    omega : ndarray, shape (m,)
        Frequencies, rad/s, in [0, π/T).
    period : float
        Sample period T, s.

    Returns
    -------
    ndarray, shape (m,)
        Warped frequencies, rad/s.

    Raises
    ------
    ModelError
        A frequency at or above the Nyquist frequency π/T.
    """
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    if w.size and float(np.max(np.abs(w))) >= np.pi / period:
        raise ModelError(
            f"sampled design: frequency {float(np.max(np.abs(w))):g} rad/s is at or above the"
            f" Nyquist frequency π/T = {np.pi / period:g} rad/s"
        )
    return (2.0 / period) * np.tan(0.5 * w * period)


def _prototype(spec: FilterSpec, t: float | None, period: float, prewarp: bool) -> FilterSpec:
    if spec.kind == "discrete":
        plain = filter_at(spec, t)
        from ..blocks import filter_from_spec

        proto = filter_from_spec(plain, t=t, sample_period=period)
        num, den = scipy.signal.ss2tf(
            np.asarray(proto.A), np.asarray(proto.B), np.asarray(proto.C), np.asarray(proto.D)
        )
        return replace(plain, kind="tf", params={"num": [float(x) for x in num[0]],
                                                 "den": [float(x) for x in den]})  # fmt: skip
    if not prewarp or spec.kind not in _SCALED:
        return spec
    plain = filter_at(spec, t)
    w0 = characteristic_frequency(plain, t)
    r = prewarp_scale(w0, period, what=f"filter {plain.name or plain.kind!r}")
    params = dict(plain.params)
    for key in _SCALED[plain.kind]:
        params[key] = float(params[key]) / r
    return replace(plain, params=params)


def prototype_filters(
    filters: Sequence[FilterSpec], t: float | None, period: float, prewarp: bool
) -> tuple[FilterSpec, ...]:
    """The continuous prototypes whose plain Tustin maps at ``period`` are the filters as flown.

    Parameters
    ----------
    filters : sequence of FilterSpec
        The law's filters (continuous specifications, or ``discrete`` ones in z).
    t : float or None
        Flight time, s, for scheduled parameters (the prototypes are at that time).
    period : float
        Sample period T, s.
    prewarp : bool
        Prewarp each low-pass, Butterworth, notch and lead-lag filter at its characteristic
        frequency (module docstring); False: the plain Tustin map.

    Returns
    -------
    tuple of FilterSpec
        Same order and paths; frequencies divided by r = (ω₀T/2)/tan(ω₀T/2) when prewarped,
        ``discrete`` filters as ``tf`` prototypes.

    Raises
    ------
    ModelError
        A characteristic frequency at or above the Nyquist frequency.
    """
    return tuple(_prototype(f, t, period, prewarp) for f in filters)


def law_axis(channels, omega: np.ndarray, filters: Sequence[FilterSpec]):
    """Where and with which filters a law is evaluated on ``channels`` at ``omega``.

    Parameters
    ----------
    channels : LoopChannels
        Continuous or sampled channels.
    omega : ndarray, shape (m,)
        Frequencies, rad/s.
    filters : sequence of FilterSpec
        The law's filters.

    Returns
    -------
    (ndarray, tuple of FilterSpec)
        The law's frequency axis, rad/s (ω for continuous channels, the warped ν(ω) for sampled
        ones) and the filters to evaluate there (the prototypes for sampled channels).
    """
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    T = channels.sample_period
    if T is None:
        return w, tuple(filters)
    return warped_frequency(w, T), prototype_filters(filters, channels.t, T, channels.prewarp)


def filter_on(channels, spec: FilterSpec, omega: np.ndarray) -> np.ndarray:
    """One filter's response on ``channels``' frequency axis, shape (m,).

    F(jω) for continuous channels; for sampled ones the filter as flown at z = e^(jωT), i.e.
    its prototype at jν(ω) (module docstring).

    Parameters
    ----------
    channels : LoopChannels
    spec : FilterSpec
    omega : ndarray, shape (m,)
        Frequencies, rad/s (below π/T for sampled channels).
    """
    from .law import filter_response

    nu, (proto,) = law_axis(channels, omega, (spec,))
    return filter_response(proto, nu, t=channels.t)


def discrete_s_poles(A: np.ndarray, period: float) -> np.ndarray:
    """s-plane equivalents log(z)/T of the eigenvalues z of a discrete ``A``.

    Poles at z = 0 (hold and frame states) have no s equivalent and are left out; the result
    lies in the primary strip |Im s| ≤ π/T (folded).

    Parameters
    ----------
    A : ndarray, shape (n, n)
        State matrix of a discrete system.
    period : float
        Sample period T, s.

    Returns
    -------
    ndarray of complex, shape (k,)
        Poles in rad/s, k ≤ n.
    """
    z = np.linalg.eigvals(np.asarray(A)) if np.asarray(A).size else np.zeros(0, complex)
    z = z[np.abs(z) > 1e-12]
    return np.log(z.astype(complex)) / period


def prototype_channels(channels):
    """The continuous bilinear prototype of sampled ``channels``, whole frames included.

    The discrete channels H_k(z) in series after z^(−m) (a shift register of m frames on the
    command), mapped back by the inverse Tustin map at T (:func:`rocketlin.blocks.bilinear_prototype`):
    a continuous :class:`~rocketlin.design.channels.LoopChannels` with ``delay`` 0 whose closed
    loop with the law's prototype is stable exactly when the sampled closed loop is (module
    docstring). Kept on the channels after the first call.

    Parameters
    ----------
    channels : LoopChannels
        Sampled channels (``sample_period`` set).

    Returns
    -------
    LoopChannels
        Continuous (``sample_period`` None), frequency data empty.

    Raises
    ------
    ModelError
        The channels are not sampled, or have a pole at z = −1 (no prototype).
    """
    cached = channels.__dict__.get("_prototype_cache")
    if cached is not None:
        return cached
    T = channels.sample_period
    if T is None:
        raise ModelError("prototype_channels: the channels are continuous")
    m = int(round(channels.delay / T))
    A, B = np.asarray(channels.A), np.asarray(channels.B)
    C = np.vstack([np.asarray(channels.C), np.asarray(channels.C_nav)[None, :]])
    D = np.concatenate([np.asarray(channels.D), [channels.D_nav]])
    n = A.shape[0]
    if m:
        # u → shift register (m states) → channels: x_r[k+1] = S x_r + e1 u, v = x_r[last]
        S = np.eye(m, k=-1)
        e1 = np.zeros(m)
        e1[0] = 1.0
        last = np.zeros(m)
        last[-1] = 1.0
        A = np.block([[A, np.outer(B, last)], [np.zeros((m, n)), S]])
        C = np.hstack([C, np.outer(D, last)])
        B = np.concatenate([np.zeros(n), e1])
        D = np.zeros(D.size)
    states = tuple(f"x{i}" for i in range(A.shape[0]))
    outputs = tuple(f"y{i}" for i in range(C.shape[0]))
    dsys = LinearSystem(A, B[:, None], C, D[:, None], states, ("u",), outputs, dt=T, name="H")
    zs = np.linalg.eigvals(A) if A.size else np.zeros(0)
    if np.any(np.abs(zs + 1.0) < 1e-10):
        raise ModelError(
            f"{channels.vehicle} {channels.slice_name} {channels.axis}: the sampled channels"
            " have a pole at z = −1 (a mode exactly at the Nyquist frequency); their Tustin"
            " prototype does not exist"
        )
    p = bilinear_prototype(dsys)
    pc, pd = np.asarray(p.C), np.asarray(p.D)[:, 0]
    proto = replace(
        channels,
        delay=0.0,
        A=frozen_array(np.asarray(p.A)),
        B=frozen_array(np.asarray(p.B)[:, 0]),
        C=frozen_array(pc[:3]),
        D=frozen_array(pd[:3]),
        states=states,
        omega=frozen_array(np.zeros(0)),
        H=frozen_array(np.zeros((3, 0)), dtype=complex),
        H_nav=frozen_array(np.zeros(0), dtype=complex),
        C_nav=frozen_array(pc[3]),
        D_nav=float(pd[3]),
        sample_period=None,
        prewarp=False,
    )
    object.__setattr__(channels, "_prototype_cache", proto)
    return proto
