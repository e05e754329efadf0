"""Transport delays: the exact e^(−sτ) as a frequency-response element, and Padé state spaces.

**Exact delay.** :class:`ExactDelay` is not a state space; it is a *frequency element*: a SISO
block that knows its exact response ``e^(−jωτ)`` and can produce a Padé state space on request.
The loop layer keeps such elements out of the rational interconnection and applies them exactly
(:func:`rocketlin.loops.break_loop`).

**Padé approximant.** The diagonal [n/n] Padé approximant of e^(−p), p = sτ, is
``R_n(p) = P_n(−p)/P_n(p)`` with ``P_n(p) = Σ_k c_k p^k``,
``c_k = (2n − k)! n! / ((2n)! k! (n − k)!)`` (Baker & Graves-Morris, *Padé Approximants*, 2nd
ed., 1996, §1.2). Its poles r_i (roots of P_n, all in the left half plane) and zeros −r_i mirror
each other, so ``R_n`` is all-pass. It is realised here as a cascade of all-pass sections built
from those roots, never by expanding polynomials:

- real pole −a: ``(a − p)/(a + p) = −1 + 2a/(p + a)``;
- pole pair −a ± jb: ``(p² − 2a p + ω²)/(p² + 2a p + ω²) = 1 − 4a p/(p² + 2a p + ω²)``,
  ω² = a² + b²;

each with unit magnitude on the imaginary axis, and then scaled in time: if (A, B, C, D)
realises R(p), then (A/τ, B/τ, C, D) realises R(sτ).

**Phase error bound.** Perron's remainder formula for the [n/n] approximant of e^z (Baker &
Graves-Morris 1996, eq. 1.2.8) is

    P_n(−z)·e^z − P_n(z) = (−1)^n z^(2n+1)/(2n)! · ∫₀¹ tⁿ(1 − t)ⁿ e^(tz) dt.

On z = −jx (x = ωτ) the integral is bounded by ∫ tⁿ(1−t)ⁿ dt = (n!)²/(2n+1)!, and
``|P_n(jx)|² = Σ_k e_k x^(2k)`` has non-negative coefficients with e_0 = 1, so
``|P_n(jx)| ≥ 1`` (checked in the tests for n ≤ 12). Hence

    |e^(−jx) − R_n(jx)| ≤ B_n(x) = (n!)² x^(2n+1) / ((2n)! (2n+1)!),

and since both have unit modulus the phase error obeys ``|Δφ| ≤ 2·arcsin(B_n/2)`` (while
B_n ≤ 2). :func:`pade_phase_error_bound` returns this bound and :func:`pade_valid_frequency` the
frequency below which it stays under a tolerance.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import factorial

import numpy as np

from .._frozen import value_object
from ..errors import ModelError
from ..linsys import LinearSystem
from ._realize import ABCD, cascade, check_nonnegative, check_positive, empty_abcd

__all__ = [
    "FrequencyElement",
    "ExactDelay",
    "pade",
    "pade_coefficients",
    "pade_phase_error_bound",
    "pade_valid_frequency",
]

MAX_PADE_ORDER = 12


@value_object
@dataclass(frozen=True, kw_only=True)
class FrequencyElement:
    """A SISO block known by its exact frequency response (base of delays and holds).

    Subclasses implement :meth:`response` and :meth:`pade`. ``input`` and ``output`` are the
    signal names; when they are equal the element is inserted on that wire (see
    :func:`rocketlin.loops.connect`).

    Attributes
    ----------
    input, output : str
        Signal names.
    name : str
        Name for messages.
    """

    input: str
    output: str
    name: str = ""

    @property
    def pure_delay(self) -> float | None:
        """The delay in s when the element is a pure delay e^(−sτ), else None."""
        return None

    def response(self, omega: np.ndarray) -> np.ndarray:
        """Exact response at frequencies ``omega`` (rad/s, shape (n,)); complex, shape (n,)."""
        raise NotImplementedError

    def pade(self, order: int) -> LinearSystem:
        """A rational state-space approximation of Padé ``order`` with the same signal names."""
        raise NotImplementedError


@value_object
@dataclass(frozen=True, kw_only=True)
class ExactDelay(FrequencyElement):
    """The transport delay e^(−sτ) on a signal, applied exactly in frequency responses.

    Parameters
    ----------
    tau : float
        Delay τ, s (≥ 0).
    input, output : str
        Signal names (equal names insert the delay on that wire).
    name : str
    """

    tau: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "tau", check_nonnegative(self.tau, "delay tau", "s"))

    @property
    def pure_delay(self) -> float:
        """τ, s."""
        return self.tau

    def response(self, omega: np.ndarray) -> np.ndarray:
        """e^(−jωτ) at ``omega`` (rad/s); complex array of the same shape (n,)."""
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        return np.exp(-1j * omega * self.tau)

    def pade(self, order: int) -> LinearSystem:
        """The [order/order] Padé state space of this delay (see :func:`pade`)."""
        return pade(
            self.tau,
            order,
            input=self.input,
            output=self.output,
            name=self.name or f"delay.{self.output}",
        )


def pade_coefficients(order: int) -> np.ndarray:
    """Coefficients c_k, k = 0…n, of P_n(p) = Σ c_k p^k (ascending powers); shape (n + 1,).

    Parameters
    ----------
    order : int
        Padé order n ≥ 0 (numerator and denominator degree).
    """
    n = _check_order(order)
    return np.array(
        [
            factorial(2 * n - k)
            * factorial(n)
            / (factorial(2 * n) * factorial(k) * factorial(n - k))
            for k in range(n + 1)
        ]
    )


def pade(
    tau: float, order: int, *, input: str = "u", output: str = "y", name: str = "delay"
) -> LinearSystem:
    """State space of the [n/n] Padé approximant of e^(−sτ), an all-pass cascade.

    Parameters
    ----------
    tau : float
        Delay, s (τ = 0 gives the unit gain with no states).
    order : int
        Padé order n, 1 … 12.
    input, output : str
        Signal names.
    name : str
        System name; states are ``{name}.x0…``.

    Returns
    -------
    LinearSystem
        n states, unit magnitude at every frequency, e^(−jωτ) recovered as n → ∞.
    """
    tau = check_nonnegative(tau, "delay tau", "s")
    n = _check_order(order)
    if tau == 0.0:
        a, b, c, d = empty_abcd()
    else:
        a, b, c, d = _pade_unit(n)
        a, b = a / tau, b / tau
    return LinearSystem(
        a, b, c, d, tuple(f"{name}.x{i}" for i in range(a.shape[0])), (input,), (output,), name=name
    )


def _pade_unit(n: int) -> ABCD:
    """All-pass cascade realising R_n(p) = P_n(−p)/P_n(p) in the variable p = sτ."""
    roots = np.roots(pade_coefficients(n)[::-1])
    parts = []
    for r in roots:
        if abs(r.imag) <= 1e-12 * abs(r):
            a = -r.real
            parts.append(
                (np.array([[-a]]), np.array([[1.0]]), np.array([[2 * a]]), np.array([[-1.0]]))
            )
        elif r.imag > 0:
            a, w2 = -r.real, abs(r) ** 2
            parts.append(
                (
                    np.array([[0.0, 1.0], [-w2, -2 * a]]),
                    np.array([[0.0], [1.0]]),
                    np.array([[0.0, -4 * a]]),
                    np.array([[1.0]]),
                )
            )
    return cascade(parts)


def pade_phase_error_bound(omega: np.ndarray, tau: float, order: int) -> np.ndarray:
    """Upper bound on |phase(Padé) − (−ωτ)|, rad, at ``omega`` (rad/s); shape of ``omega``.

    ``2·arcsin(B_n(ωτ)/2)`` with ``B_n(x) = (n!)² x^(2n+1)/((2n)!(2n+1)!)`` (module docstring);
    π where B_n ≥ 2 (no useful bound).

    Parameters
    ----------
    omega : ndarray
        Frequencies, rad/s, any shape.
    tau : float
        Delay τ, s (≥ 0).
    order : int
        Padé order n ≥ 1.
    """
    n = _check_order(order)
    x = np.abs(np.asarray(omega, dtype=float)) * check_nonnegative(tau, "delay tau", "s")
    b = _bound_constant(n) * x ** (2 * n + 1)
    return np.where(b < 2.0, 2.0 * np.arcsin(np.minimum(b, 2.0) / 2.0), np.pi)


def pade_valid_frequency(tau: float, order: int, *, phase_tolerance: float) -> float:
    """Frequency (rad/s) below which the Padé phase error is ≤ ``phase_tolerance`` (rad).

    Solves ``2·arcsin(B_n(ωτ)/2) = tol`` for ω; infinite for τ = 0.

    Parameters
    ----------
    tau : float
        Delay τ, s (≥ 0).
    order : int
        Padé order n ≥ 1.
    phase_tolerance : float
        Largest accepted phase error, rad (> 0).
    """
    n = _check_order(order)
    tau = check_nonnegative(tau, "delay tau", "s")
    tol = check_positive(phase_tolerance, "phase_tolerance", "rad")
    if tau == 0.0:
        return float("inf")
    b = 2.0 * np.sin(min(tol, np.pi) / 2.0)
    return float((b / _bound_constant(n)) ** (1.0 / (2 * n + 1)) / tau)


def _bound_constant(n: int) -> float:
    return factorial(n) ** 2 / (factorial(2 * n) * factorial(2 * n + 1))


def _check_order(order: int) -> int:
    if isinstance(order, bool) or int(order) != order or not 1 <= int(order) <= MAX_PADE_ORDER:
        raise ModelError(f"Padé order must be an integer from 1 to {MAX_PADE_ORDER}; got {order!r}")
    return int(order)
