"""Describing-function gain reduction of actuator position and rate limits.

The describing function N of a nonlinearity is the complex ratio of the first harmonic of its
output to a sinusoidal input x = A·sin(ωt) (Gelb & Vander Velde, *Multiple-Input Describing
Functions and Nonlinear System Design*, McGraw-Hill 1968, ch. 2). A linear analysis replaces the
limited actuator by its linear model times N.

**Position limit (saturation at ±a).** For A ≤ a, N = 1; otherwise

    N(A) = (2/π)·[asin(a/A) + (a/A)·√(1 − (a/A)²)]          (real, 0 < N < 1)

(Gelb & Vander Velde 1968, ch. 2; N → 4a/(πA) for A ≫ a).

**Rate limit (|ẏ| ≤ R).** Let r = R/(Aω) (= ω_on/ω, ω_on = R/A the onset frequency).
For r ≥ 1 the limit is never reached and N = 1. For small r the output is a triangle wave of
slope ±R and amplitude πR/(2ω), whose peaks lie where it crosses the input on its descent,
A·sin θ_p = πR/(2ω); the first harmonic of a triangle of amplitude Y is 8Y/π², hence

    N = (4r/π)·exp(−j·acos(πr/2))

(the rate-saturation describing function of Duda, "Prediction of pilot-in-the-loop
oscillations due to rate saturation", J. Guidance, Control, and Dynamics 20(3), 1997). The
triangle never re-joins the input only while the input's slope at the crossing exceeds R in
magnitude, Aω·√(1 − (πr/2)²) ≥ R, i.e. for r ≤ r* = 1/√(1 + π²/4) ≈ 0.537. For r* < r < 1 the
output follows the input near its peaks and ramps in between; this module solves that waveform
exactly: with θ = ωt the output leaves the sine at θ₁ = acos(−r) (input slope −R), ramps as
A·[sin θ₁ − r(θ − θ₁)] and re-joins at the root θ₂ ∈ (2π − θ₁, θ₁ + π] of
sin θ₂ = sin θ₁ − r(θ₂ − θ₁); the first harmonic follows from closed-form integrals over the
two segments of the half period (the waveform is half-wave symmetric).
"""

from __future__ import annotations

import numpy as np
import scipy.optimize

from ..vehicle.model import ActuatorSpec
from ._realize import check_positive

__all__ = [
    "saturation_df",
    "rate_limit_df",
    "RATE_LIMIT_TRIANGLE_RATIO",
    "actuator_df",
]

RATE_LIMIT_TRIANGLE_RATIO = 1.0 / np.sqrt(1.0 + np.pi**2 / 4.0)
"""r* = R/(Aω) below which a rate-limited sinusoid becomes a pure triangle wave."""


def saturation_df(amplitude: float, limit: float) -> float:
    """Describing function of a saturation at ±``limit`` for input amplitude ``amplitude``.

    Parameters
    ----------
    amplitude : float
        A, input amplitude (same unit as ``limit``, e.g. rad).
    limit : float
        a, saturation level.

    Returns
    -------
    float
        N(A) in (0, 1].
    """
    big_a = check_positive(amplitude, "amplitude", "the limit's unit")
    a = check_positive(limit, "position limit", "the amplitude's unit")
    if big_a <= a:
        return 1.0
    x = a / big_a
    return float(2.0 / np.pi * (np.arcsin(x) + x * np.sqrt(1.0 - x * x)))


def rate_limit_df(amplitude: float, omega: float, rate_limit: float) -> complex:
    """Describing function of a rate limiter for the input A·sin(ωt).

    Parameters
    ----------
    amplitude : float
        A (e.g. rad).
    omega : float
        ω, rad/s.
    rate_limit : float
        R, same unit as A per second.

    Returns
    -------
    complex
        N, with |N| ≤ 1 and a phase lag (negative angle) once the limit is reached.
    """
    big_a = check_positive(amplitude, "amplitude", "the rate limit's unit·s")
    w = check_positive(omega, "omega", "rad/s")
    rate = check_positive(rate_limit, "rate limit", "amplitude unit per s")
    r = rate / (big_a * w)
    if r >= 1.0:
        return 1.0 + 0.0j
    if r <= RATE_LIMIT_TRIANGLE_RATIO:
        return complex(4.0 * r / np.pi * np.exp(-1j * np.arccos(np.pi * r / 2.0)))
    return _partial_rate_limit(r)


def _partial_rate_limit(r: float) -> complex:
    """First harmonic / A of the partly tracking rate-limited sine (r* < r < 1)."""
    t1 = np.arccos(-r)
    s1 = np.sin(t1)

    def gap(t: float) -> float:
        return np.sin(t) - s1 + r * (t - t1)

    t2 = scipy.optimize.brentq(gap, 2 * np.pi - t1, t1 + np.pi, xtol=1e-14, rtol=1e-15)
    c = s1 + r * t1  # ramp: y/A = c − r·θ on [t1, t2]

    def ramp_sin(t: float) -> float:  # ∫ (c − rθ) sin θ dθ
        return -c * np.cos(t) - r * (np.sin(t) - t * np.cos(t))

    def ramp_cos(t: float) -> float:  # ∫ (c − rθ) cos θ dθ
        return c * np.sin(t) - r * (np.cos(t) + t * np.sin(t))

    def sine_sin(t: float) -> float:  # ∫ sin² θ dθ
        return t / 2.0 - np.sin(2.0 * t) / 4.0

    def sine_cos(t: float) -> float:  # ∫ sin θ cos θ dθ
        return np.sin(t) ** 2 / 2.0

    t3 = t1 + np.pi
    b1 = (ramp_sin(t2) - ramp_sin(t1) + sine_sin(t3) - sine_sin(t2)) * 2.0 / np.pi
    a1 = (ramp_cos(t2) - ramp_cos(t1) + sine_cos(t3) - sine_cos(t2)) * 2.0 / np.pi
    return complex(b1, a1)


def actuator_df(spec: ActuatorSpec, *, amplitude: float, omega: float) -> complex:
    """Combined gain reduction of the actuator's position and rate limits.

    The command A·sin(ωt) passes the position limit first and the rate limit second; each is
    replaced by its describing function, the rate limit seeing the first-harmonic amplitude
    |N_pos|·A (a cascade first-harmonic approximation). Limits that are None are ignored.

    Parameters
    ----------
    spec : ActuatorSpec
        Uses ``position_limit`` (rad) and ``rate_limit`` (rad/s).
    amplitude : float
        Command amplitude A, rad.
    omega : float
        ω, rad/s.

    Returns
    -------
    complex
        N_pos(A)·N_rate(N_pos·A, ω).
    """
    n_pos = 1.0 if spec.position_limit is None else saturation_df(amplitude, spec.position_limit)
    if spec.rate_limit is None:
        return complex(n_pos)
    return n_pos * rate_limit_df(n_pos * amplitude, omega, spec.rate_limit)
