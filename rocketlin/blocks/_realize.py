"""State-space realisations shared by the block builders (private).

Transfer functions are realised as cascades of first- and second-order sections built from their
poles and zeros, never by expanding high-order polynomials (the conditioning of polynomial
coefficients degrades quickly with order). A second-order section
``(b2 s² + b1 s + b0)/(s² + a1 s + a0)`` is realised in controllable canonical form.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import ModelError
from ..linsys import LinearSystem

ABCD = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def empty_abcd(gain: float = 1.0) -> ABCD:
    """A static SISO gain as (A, B, C, D) with no states."""
    return np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[float(gain)]])


def series(first: ABCD, second: ABCD) -> ABCD:
    """(A, B, C, D) of ``second ∘ first`` (the output of ``first`` drives ``second``)."""
    a1, b1, c1, d1 = first
    a2, b2, c2, d2 = second
    n1, n2 = a1.shape[0], a2.shape[0]
    a = np.block([[a1, np.zeros((n1, n2))], [b2 @ c1, a2]])
    b = np.vstack([b1, b2 @ d1])
    c = np.hstack([d2 @ c1, c2])
    return a, b, c, d2 @ d1


def cascade(parts: Sequence[ABCD]) -> ABCD:
    """Series connection of ``parts`` in order (an empty sequence is the unit gain)."""
    out = empty_abcd()
    for p in parts:
        out = series(out, p)
    return out


def section(num: Sequence[float], den: Sequence[float]) -> ABCD:
    """Controllable canonical realisation of a proper section of order ≤ 2.

    ``num`` and ``den`` are coefficients in s, highest power first, with ``len(num) <= len(den)``.
    """
    den = np.asarray(den, dtype=float)
    num = np.asarray(num, dtype=float)
    if den[0] == 0.0:
        raise ModelError("section denominator has a zero leading coefficient")
    num, den = num / den[0], den / den[0]
    n = den.size - 1
    num = np.concatenate([np.zeros(n + 1 - num.size), num])
    d = num[0]
    rem = num[1:] - d * den[1:]  # strictly proper numerator, highest power first
    if n == 0:
        return empty_abcd(d)
    a = np.zeros((n, n))
    a[:-1, 1:] = np.eye(n - 1)
    a[-1, :] = -den[1:][::-1]
    b = np.zeros((n, 1))
    b[-1, 0] = 1.0
    c = rem[::-1].reshape(1, n)
    return a, b, c, np.array([[d]])


def _split_roots(roots: np.ndarray, what: str) -> tuple[list[float], list[complex]]:
    """Real roots and the upper members of conjugate pairs; raise if pairs do not match."""
    roots = np.asarray(roots, dtype=complex).ravel()
    scale = np.maximum(np.abs(roots), 1.0)
    is_real = np.abs(roots.imag) <= 1e-10 * scale
    reals = sorted(float(r.real) for r in roots[is_real])
    upper = sorted(roots[~is_real & (roots.imag > 0)], key=lambda r: (abs(r), r.real))
    lower = roots[~is_real & (roots.imag < 0)]
    if len(upper) != len(lower):
        raise ModelError(f"complex {what} must come in conjugate pairs; got {roots}")
    for r in upper:
        k = int(np.argmin(np.abs(lower - np.conj(r))))
        if abs(lower[k] - np.conj(r)) > 1e-8 * max(abs(r), 1.0):
            raise ModelError(f"complex {what} must come in conjugate pairs; {r} has no conjugate")
        lower = np.delete(lower, k)
    return reals, list(upper)


def _quadratics(roots: np.ndarray, what: str) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Monic real polynomials of degree 2 (and at most one of degree 1) with these roots."""
    reals, upper = _split_roots(roots, what)
    quads = [np.array([1.0, -2.0 * r.real, abs(r) ** 2]) for r in upper]
    while len(reals) >= 2:
        r1, r2 = reals.pop(0), reals.pop(0)
        quads.append(np.array([1.0, -(r1 + r2), r1 * r2]))
    lins = [np.array([1.0, -reals[0]])] if reals else []
    return quads, lins


def zpk_abcd(zeros: Sequence[complex], poles: Sequence[complex], gain: float) -> ABCD:
    """Cascade realisation of ``gain · Π(s − z)/Π(s − p)`` (proper: n_zeros ≤ n_poles)."""
    zeros = np.asarray(zeros, dtype=complex).ravel()
    poles = np.asarray(poles, dtype=complex).ravel()
    if zeros.size > poles.size:
        raise ModelError(
            f"transfer function is improper: {zeros.size} zeros and {poles.size} poles"
        )
    zq, zl = _quadratics(zeros, "zeros")
    pq, pl = _quadratics(poles, "poles")
    nums: list[np.ndarray] = zq + zl
    parts = []
    for den in pq + pl:
        # give each section the highest-degree numerator it can hold
        pick = next((i for i, p in enumerate(nums) if p.size <= den.size), None)
        num = nums.pop(pick) if pick is not None else np.array([1.0])
        parts.append(section(num, den))
    if nums:  # cannot happen for proper input; guard for clarity
        raise ModelError("could not distribute zeros over pole sections")
    a, b, c, d = cascade(parts)
    return a, b, c * float(gain), d * float(gain)


def tf_abcd(num: Sequence[float], den: Sequence[float]) -> ABCD:
    """Realisation of ``num(s)/den(s)`` (coefficients highest power first) via its zeros/poles."""
    num = np.trim_zeros(np.atleast_1d(np.asarray(num, dtype=float)), "f")
    den = np.trim_zeros(np.atleast_1d(np.asarray(den, dtype=float)), "f")
    if den.size == 0:
        raise ModelError("transfer function denominator is zero")
    if num.size == 0:
        return empty_abcd(0.0)
    if num.size > den.size:
        raise ModelError(
            f"transfer function is improper: numerator degree {num.size - 1} exceeds"
            f" denominator degree {den.size - 1}"
        )
    if not (np.all(np.isfinite(num)) and np.all(np.isfinite(den))):
        raise ModelError("transfer function coefficients must be finite")
    gain = num[0] / den[0]
    return zpk_abcd(np.roots(num), np.roots(den), gain)


def siso_system(
    abcd: ABCD, *, input: str, output: str, state_prefix: str, name: str = ""
) -> LinearSystem:
    """A named SISO :class:`LinearSystem`; states are ``{state_prefix}.x0``, ``.x1``, …"""
    a, b, c, d = abcd
    n = a.shape[0]
    return LinearSystem(
        a,
        b,
        c,
        d,
        tuple(f"{state_prefix}.x{i}" for i in range(n)),
        (input,),
        (output,),
        name=name,
    )


def check_positive(value: float, what: str, unit: str) -> float:
    """``value`` as a float, or a ModelError if it is not finite and > 0."""
    v = float(value)
    if not (np.isfinite(v) and v > 0.0):
        raise ModelError(f"{what} must be a positive finite value in {unit}; got {value!r}")
    return v


def check_nonnegative(value: float, what: str, unit: str) -> float:
    """``value`` as a float, or a ModelError if it is negative or not finite."""
    v = float(value)
    if not (np.isfinite(v) and v >= 0.0):
        raise ModelError(f"{what} must be a finite value ≥ 0 in {unit}; got {value!r}")
    return v
