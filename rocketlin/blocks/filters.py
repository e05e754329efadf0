"""Controller filters as named SISO state spaces, and filters built from a (scheduled) FilterSpec.

Families (s in rad/s; every filter has unit gain at s = 0 except the general forms):

- ``lowpass2``: ω²/(s² + 2ζωs + ω²).
- ``butterworth`` of order n, cut-off ω_c: poles ω_c·e^(jπ(2k + n − 1)/(2n)), k = 1…n, on the
  left half circle; |H(jω)|² = 1/(1 + (ω/ω_c)^(2n)), so |H(jω_c)| = 1/√2 (−3.01 dB)
  (Butterworth 1930; e.g. Oppenheim & Willsky, *Signals and Systems*, 2nd ed., §6.3).
- ``notch``: (s² + 2ζ_N ω s + ω²)/(s² + 2ζ_D ω s + ω²). At s = jω the ω² terms cancel and
  |H| = ζ_N/ζ_D: the depth is 20·log10(ζ_N/ζ_D) dB at the centre frequency ω.
- ``leadlag``: (s/ω_z + 1)/(s/ω_p + 1): phase lead for ω_z < ω_p, lag for ω_z > ω_p; maximum
  phase at √(ω_z ω_p).
- ``tf`` (num, den polynomials), ``zpk`` (zeros, poles, gain) and explicit state-space filters.

- ``discrete``: num(z)/den(z), coefficients in z (highest power first) at the flight computer's
  period T, as flown. It is carried as its *bilinear prototype* (the continuous filter whose
  Tustin map at T is exactly these coefficients, :func:`rocketlin.blocks.bilinear_prototype`):
  the exact sampled loop maps it back to the coefficients; the continuous and T/2 models use the
  prototype as its continuous equivalent (exact at ω = 0, warped as (2/T)·tan(ωT/2) above).

All are realised as cascades of first/second-order sections (:mod:`rocketlin.blocks._realize`).

**Scheduling.** A :class:`~rocketlin.vehicle.model.FilterSpec` parameter may be a number, a
callable of flight time ``f(t) -> float``, a :class:`Scheduled` table (times, values,
interpolation) or a mapping with those keys; :func:`filter_at` resolves them at a time t and
:func:`filter_from_spec` builds the filter of that instant (frozen-time analysis, docs/theory/scheduling.md).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np
import scipy.interpolate

from .._frozen import frozen_array, value_object
from ..errors import ModelError
from ..linsys import LinearSystem
from ..vehicle.model import FilterSpec
from ._realize import check_positive, section, siso_system, tf_abcd, zpk_abcd

__all__ = [
    "Scheduled",
    "lowpass2",
    "butterworth",
    "notch",
    "lead_lag",
    "transfer_function",
    "zpk",
    "state_space_filter",
    "filter_at",
    "filter_from_spec",
    "characteristic_frequency",
    "interpolate_schedule",
]


@value_object
@dataclass(frozen=True)
class Scheduled:
    """A parameter tabulated against flight time.

    Parameters
    ----------
    times : ndarray, shape (n,)
        Strictly increasing flight times, s.
    values : ndarray, shape (n,)
        Parameter values (SI) at those times.
    interpolation : {"linear", "pchip"}
        Linear or shape-preserving cubic (PCHIP) interpolation.
    outside : {"error", "hold"}
        Outside [times[0], times[-1]]: raise, or hold the end value.
    """

    times: np.ndarray
    values: np.ndarray
    interpolation: Literal["linear", "pchip"] = "linear"
    outside: Literal["error", "hold"] = "error"

    def __post_init__(self) -> None:
        object.__setattr__(self, "times", frozen_array(self.times))
        object.__setattr__(self, "values", frozen_array(self.values))
        _check_table(self.times, self.values, "scheduled parameter")

    def __call__(self, t: float) -> float:
        """The value at flight time ``t`` (s)."""
        return interpolate_schedule(
            self.times, self.values, t, interpolation=self.interpolation, outside=self.outside
        )


def interpolate_schedule(
    times: np.ndarray,
    values: np.ndarray,
    t: float,
    *,
    interpolation: Literal["linear", "pchip"] = "linear",
    outside: Literal["error", "hold"] = "error",
    what: str = "schedule",
) -> float:
    """Interpolate a table ``values(times)`` at ``t`` (s); shapes (n,) and (n,).

    ``interpolation='pchip'`` uses the monotone piecewise cubic Hermite interpolant
    (Fritsch & Carlson 1980, SIAM J. Numer. Anal. 17(2)); a single point is a constant.

    Parameters
    ----------
    times : ndarray, shape (n,)
        Breakpoint times, s, strictly increasing.
    values : ndarray, shape (n,)
        Value at each breakpoint, in the unit of the scheduled quantity.
    t : float
        Flight time to interpolate at, s.
    interpolation : {'linear', 'pchip'}
        Linear interpolation, or the monotone cubic PCHIP.
    outside : {'error', 'hold'}
        Outside [times[0], times[-1]]: raise, or hold the end value.
    what : str
        What is interpolated, named in the error message.

    Returns
    -------
    float
        The interpolated value, unit of ``values``.
    """
    times = np.asarray(times, dtype=float)
    values = np.asarray(values, dtype=float)
    _check_table(times, values, what)
    t = float(t)
    lo, hi = times[0], times[-1]
    if not lo <= t <= hi:
        if outside == "error":
            raise ModelError(
                f"{what}: flight time t = {t:g} s lies outside the table [{lo:g}, {hi:g}] s"
            )
        if outside != "hold":
            raise ModelError(f"outside must be 'error' or 'hold'; got {outside!r}")
        t = min(max(t, lo), hi)
    if times.size == 1:
        return float(values[0])
    if interpolation == "linear":
        return float(np.interp(t, times, values))
    if interpolation == "pchip":
        return float(scipy.interpolate.PchipInterpolator(times, values)(t))
    raise ModelError(f"interpolation must be 'linear' or 'pchip'; got {interpolation!r}")


def _check_table(times: np.ndarray, values: np.ndarray, what: str) -> None:
    if times.ndim != 1 or times.size == 0 or values.shape != times.shape:
        raise ModelError(
            f"{what}: times and values must be non-empty arrays of equal shape (n,);"
            f" got {times.shape} and {values.shape}"
        )
    if np.any(np.diff(times) <= 0) or not np.all(np.isfinite(times)):
        raise ModelError(f"{what}: times must be finite and strictly increasing (s)")


# --------------------------------------------------------------------------- filter families
def lowpass2(
    omega: float, zeta: float, *, input: str = "u", output: str = "y", name: str = "lowpass2"
) -> LinearSystem:
    """Second-order low-pass ω²/(s² + 2ζωs + ω²); omega rad/s, zeta ≥ 0.

    Parameters
    ----------
    omega : float
        Natural frequency ω, rad/s (> 0).
    zeta : float
        Damping ratio ζ ≥ 0, dimensionless.
    input : str
        Name of the input signal.
    output : str
        Name of the output signal.
    name : str
        Name of the system (for messages).
    """
    w = check_positive(omega, "low-pass omega", "rad/s")
    z = _zeta(zeta, "low-pass zeta")
    return siso_system(
        section([w * w], [1.0, 2 * z * w, w * w]),
        input=input,
        output=output,
        state_prefix=name,
        name=name,
    )


def butterworth(
    omega: float, order: int, *, input: str = "u", output: str = "y", name: str = "butterworth"
) -> LinearSystem:
    """Butterworth low-pass of ``order`` n (1…20) with −3.01 dB cut-off ``omega`` (rad/s).

    Parameters
    ----------
    omega : float
        −3.01 dB cut-off frequency, rad/s (> 0).
    order : int
        Filter order n, 1 … 20.
    input : str
        Name of the input signal.
    output : str
        Name of the output signal.
    name : str
        Name of the system (for messages).
    """
    w = check_positive(omega, "Butterworth cut-off omega", "rad/s")
    if isinstance(order, bool) or int(order) != order or not 1 <= int(order) <= 20:
        raise ModelError(f"Butterworth order must be an integer from 1 to 20; got {order!r}")
    n = int(order)
    k = np.arange(1, n + 1)
    poles = w * np.exp(1j * np.pi * (2 * k + n - 1) / (2 * n))
    poles = np.where(np.abs(poles.imag) < 1e-12 * w, poles.real, poles)
    return siso_system(
        zpk_abcd([], poles, w**n), input=input, output=output, state_prefix=name, name=name
    )


def notch(
    omega: float,
    zeta_num: float,
    zeta_den: float,
    *,
    input: str = "u",
    output: str = "y",
    name: str = "notch",
) -> LinearSystem:
    """Notch (s² + 2ζ_N ω s + ω²)/(s² + 2ζ_D ω s + ω²); depth 20·log10(ζ_N/ζ_D) dB at ω.

    Parameters
    ----------
    omega : float
        Notch centre frequency ω, rad/s (> 0).
    zeta_num : float
        Numerator damping ratio ζ_N ≥ 0, dimensionless (sets the depth).
    zeta_den : float
        Denominator damping ratio ζ_D > 0, dimensionless (sets the width).
    input : str
        Name of the input signal.
    output : str
        Name of the output signal.
    name : str
        Name of the system (for messages).
    """
    w = check_positive(omega, "notch omega", "rad/s")
    zn = _zeta(zeta_num, "notch zeta_num")
    zd = check_positive(zeta_den, "notch zeta_den", "1 (damping ratio)")
    return siso_system(
        section([1.0, 2 * zn * w, w * w], [1.0, 2 * zd * w, w * w]),
        input=input,
        output=output,
        state_prefix=name,
        name=name,
    )


def lead_lag(
    omega_zero: float,
    omega_pole: float,
    *,
    input: str = "u",
    output: str = "y",
    name: str = "leadlag",
) -> LinearSystem:
    """Lead-lag (s/ω_z + 1)/(s/ω_p + 1), unit DC gain; frequencies rad/s.

    Parameters
    ----------
    omega_zero : float
        Zero frequency ω_z, rad/s (> 0).
    omega_pole : float
        Pole frequency ω_p, rad/s (> 0); ω_p > ω_z gives phase lead.
    input : str
        Name of the input signal.
    output : str
        Name of the output signal.
    name : str
        Name of the system (for messages).
    """
    wz = check_positive(omega_zero, "lead-lag omega_zero", "rad/s")
    wp = check_positive(omega_pole, "lead-lag omega_pole", "rad/s")
    return siso_system(
        section([wp / wz, wp], [1.0, wp]), input=input, output=output, state_prefix=name, name=name
    )


def transfer_function(
    num: Sequence[float],
    den: Sequence[float],
    *,
    input: str = "u",
    output: str = "y",
    name: str = "tf",
) -> LinearSystem:
    """General proper filter num(s)/den(s); coefficients highest power first.

    Parameters
    ----------
    num : sequence of float
        Numerator coefficients in powers of s (s in rad/s), highest power first.
    den : sequence of float
        Denominator coefficients, highest power first; degree ≥ that of ``num``.
    input : str
        Name of the input signal.
    output : str
        Name of the output signal.
    name : str
        Name of the system (for messages).
    """
    return siso_system(tf_abcd(num, den), input=input, output=output, state_prefix=name, name=name)


def zpk(
    zeros: Sequence[complex],
    poles: Sequence[complex],
    gain: float,
    *,
    input: str = "u",
    output: str = "y",
    name: str = "zpk",
) -> LinearSystem:
    """General proper filter gain·Π(s − z_i)/Π(s − p_i); zeros and poles rad/s, conjugate pairs.

    Parameters
    ----------
    zeros : sequence of complex
        Zeros, rad/s; complex ones in conjugate pairs.
    poles : sequence of complex
        Poles, rad/s, at least as many as zeros; complex ones in conjugate pairs.
    gain : float
        Gain factor of the product form (not the DC gain), in the unit of rad/s to the power
        (n_poles − n_zeros).
    input : str
        Name of the input signal.
    output : str
        Name of the output signal.
    name : str
        Name of the system (for messages).
    """
    return siso_system(
        zpk_abcd(zeros, poles, gain), input=input, output=output, state_prefix=name, name=name
    )


def state_space_filter(
    A, B, C, D, *, input: str = "u", output: str = "y", name: str = "ss"
) -> LinearSystem:
    """A SISO filter from explicit matrices of shapes (n, n), (n, 1), (1, n), (1, 1).

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix, 1/s.
    B : array_like, shape (n, 1)
        Input matrix.
    C : array_like, shape (1, n)
        Output matrix.
    D : array_like, shape (1, 1)
        Feedthrough.
    input : str
        Name of the input signal.
    output : str
        Name of the output signal.
    name : str
        Name of the system (for messages).
    """
    A = np.atleast_2d(np.asarray(A, dtype=float)) if np.size(A) else np.zeros((0, 0))
    n = A.shape[0]
    B = np.asarray(B, dtype=float).reshape(n, 1)
    C = np.asarray(C, dtype=float).reshape(1, n)
    D = np.asarray(D, dtype=float).reshape(1, 1)
    return siso_system((A, B, C, D), input=input, output=output, state_prefix=name, name=name)


# --------------------------------------------------------------------------- from specs
_PARAMS: Mapping[str, tuple[str, ...]] = {
    "lowpass2": ("omega", "zeta"),
    "butterworth": ("omega", "order"),
    "notch": ("omega", "zeta_num", "zeta_den"),
    "leadlag": ("omega_zero", "omega_pole"),
    "tf": ("num", "den"),
    "discrete": ("num", "den"),
}


def filter_at(spec: FilterSpec, t: float | None = None) -> FilterSpec:
    """The spec with every scheduled parameter evaluated at flight time t.

    A scheduled parameter is a callable ``f(t)``, a :class:`Scheduled` or a mapping with keys
    ``times`` and ``values`` (and optionally ``interpolation``, ``outside``), as a vehicle file
    would write a table.

    Parameters
    ----------
    spec : FilterSpec
    t : float or None
        Flight time, s; required when a parameter is scheduled.
    """
    params = {}
    for key, value in spec.params.items():
        if isinstance(value, Mapping) and {"times", "values"} <= set(value):
            value = Scheduled(**value)
        if isinstance(value, Scheduled) or callable(value):
            if t is None:
                raise ModelError(
                    f"filter {spec.name or spec.kind!r}: parameter {key!r} is scheduled;"
                    " give the flight time t (s)"
                )
            params[key] = float(value(t))
        else:
            params[key] = value
    return FilterSpec(kind=spec.kind, params=params, path=spec.path, name=spec.name)


def filter_from_spec(
    spec: FilterSpec,
    *,
    t: float | None = None,
    input: str = "u",
    output: str = "y",
    name: str | None = None,
    sample_period: float | None = None,
) -> LinearSystem:
    """Build the filter a :class:`~rocketlin.vehicle.model.FilterSpec` describes, at time t.

    ``sample_period`` (s) is needed by the ``discrete`` kind (its coefficients are at that rate;
    the result is its continuous bilinear prototype, module docstring).

    Parameters
    ----------
    spec : FilterSpec
        Kind and parameters of the filter (frequencies in rad/s, or time-scheduled tables).
    t : float or None
        Flight time, s, at which scheduled parameters are interpolated; None is allowed only
        for a filter without schedules.
    input : str
        Name of the input signal.
    output : str
        Name of the output signal.
    name : str or None
        Name of the system; default the spec's name or kind.
    sample_period : float or None
        Sample period of the ``discrete`` kind's coefficients, s; None for continuous
        filters.

    Raises
    ------
    ModelError
        Unknown kind, missing or unexpected parameters, or invalid values.
    """
    spec = filter_at(spec, t)
    label = name or spec.name or spec.kind
    if spec.kind not in _PARAMS:
        raise ModelError(
            f"filter {label!r}: unknown kind {spec.kind!r}; expected one of {list(_PARAMS)}"
        )
    need = _PARAMS[spec.kind]
    have = set(spec.params)
    missing = [k for k in need if k not in have]
    extra = sorted(have - set(need))
    if missing or extra:
        raise ModelError(
            f"filter {label!r} of kind {spec.kind!r} needs parameters {list(need)};"
            f" missing {missing}, unexpected {extra}"
        )
    p = spec.params
    kw = {"input": input, "output": output, "name": label}
    if spec.kind == "lowpass2":
        return lowpass2(float(p["omega"]), float(p["zeta"]), **kw)
    if spec.kind == "butterworth":
        return butterworth(float(p["omega"]), p["order"], **kw)
    if spec.kind == "notch":
        return notch(float(p["omega"]), float(p["zeta_num"]), float(p["zeta_den"]), **kw)
    if spec.kind == "leadlag":
        return lead_lag(float(p["omega_zero"]), float(p["omega_pole"]), **kw)
    if spec.kind == "discrete":
        if sample_period is None:
            raise ModelError(
                f"filter {label!r} of kind 'discrete' gives coefficients in z at the flight"
                " computer's rate: the controller needs a sample_rate (Hz)"
            )
        from .sampling import bilinear_prototype

        dsys = siso_system(tf_abcd(p["num"], p["den"]), **{**kw, "state_prefix": label})
        return bilinear_prototype(replace(dsys, dt=float(sample_period)))
    return transfer_function(p["num"], p["den"], **kw)


def characteristic_frequency(spec: FilterSpec, t: float | None = None) -> float | None:
    """The frequency (rad/s) a Tustin realisation of ``spec`` is prewarped at, or None.

    ``omega`` for low-pass, Butterworth and notch filters (the corner or notch centre),
    √(ω_z·ω_p) for a lead-lag (its maximum phase); None for ``tf`` and ``discrete`` filters.

    Parameters
    ----------
    spec : FilterSpec
    t : float, optional
        Flight time in s, for scheduled filter parameters.
    """
    spec = filter_at(spec, t)
    p = spec.params
    if spec.kind in ("lowpass2", "butterworth", "notch"):
        return float(p["omega"])
    if spec.kind == "leadlag":
        return float(np.sqrt(float(p["omega_zero"]) * float(p["omega_pole"])))
    return None


def _zeta(value: float, what: str) -> float:
    v = float(value)
    if not (np.isfinite(v) and v >= 0.0):
        raise ModelError(f"{what} must be a finite damping ratio ≥ 0; got {value!r}")
    return v
