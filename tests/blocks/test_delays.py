"""Exact delay and Padé: all-pass magnitude, phase error within the Perron bound."""

from fractions import Fraction
from math import factorial

import numpy as np
import pytest

from rocketlin import ModelError
from rocketlin.blocks import (
    ExactDelay,
    pade,
    pade_coefficients,
    pade_phase_error_bound,
    pade_valid_frequency,
)

ORDERS = range(1, 13)


def _coeffs_exact(n):
    return [
        Fraction(
            factorial(2 * n - k) * factorial(n), factorial(2 * n) * factorial(k) * factorial(n - k)
        )
        for k in range(n + 1)
    ]


@pytest.mark.parametrize("n", ORDERS)
def test_modulus_of_pade_denominator_on_the_axis_is_at_least_one(n):
    """|P_n(jx)|² = Σ e_k x^(2k) with e_0 = 1 and e_k ≥ 0 (premise of the bound), exactly."""
    c = _coeffs_exact(n)
    # P(jx) = Σ c_k j^k x^k: real part Σ_{k even} c_k (−1)^{k/2} x^k, imaginary Σ_{k odd} ...
    re = [c[k] * (-1) ** (k // 2) if k % 2 == 0 else Fraction(0) for k in range(n + 1)]
    im = [c[k] * (-1) ** (k // 2) if k % 2 == 1 else Fraction(0) for k in range(n + 1)]
    sq = [Fraction(0)] * (2 * n + 1)
    for i in range(n + 1):
        for j in range(n + 1):
            sq[i + j] += re[i] * re[j] + im[i] * im[j]
    assert sq[0] == 1
    assert all(v >= 0 for v in sq)
    assert all(v == 0 for v in sq[1::2])


def test_coefficients_match_the_formula():
    for n in ORDERS:
        assert np.allclose(pade_coefficients(n), [float(v) for v in _coeffs_exact(n)], rtol=1e-15)


@pytest.mark.parametrize("n", ORDERS)
def test_pade_is_all_pass_and_phase_error_is_within_bound(n):
    tau = 0.04
    sys = pade(tau, n)
    assert sys.nstates == n
    x = np.concatenate([np.logspace(-3, 0, 50), np.linspace(1.0, 4.0 * n + 4.0, 400)])
    w = x / tau
    h = sys.frequency_response(w)[:, 0, 0]
    assert np.max(np.abs(np.abs(h) - 1.0)) < 1e-12
    err = np.abs(np.angle(h * np.exp(1j * w * tau)))
    # independent evaluation of the bound 2·asin(B/2), B = (n!)² x^(2n+1)/((2n)!(2n+1)!)
    b = factorial(n) ** 2 * x ** (2 * n + 1) / (factorial(2 * n) * factorial(2 * n + 1))
    ok = b < 2.0
    bound = 2 * np.arcsin(b[ok] / 2)
    assert np.all(err[ok] <= bound + 1e-13)
    assert np.allclose(pade_phase_error_bound(w[ok], tau, n), bound, rtol=1e-12, atol=0)
    # for low orders the bound is tight where it is small (leading term of the remainder);
    # for high orders those ωτ values are large and the higher terms loosen it
    small = ok & (b > 1e-8) & (b < 1e-4)
    if n <= 3:
        assert np.all(err[small] >= 0.9 * 2 * np.arcsin(b[small] / 2))


@pytest.mark.parametrize("n", [1, 3, 6, 10])
def test_valid_frequency_gives_the_stated_phase_tolerance(n):
    tau, tol = 0.05, np.deg2rad(1.0)
    w_max = pade_valid_frequency(tau, n, phase_tolerance=tol)
    assert pade_phase_error_bound(np.array([w_max]), tau, n)[0] == pytest.approx(tol, rel=1e-12)
    w = np.linspace(0.0, w_max, 200)[1:]
    h = pade(tau, n).frequency_response(w)[:, 0, 0]
    assert np.all(np.abs(np.angle(h * np.exp(1j * w * tau))) <= tol + 1e-13)
    # and the exact delay object agrees with the Padé model in magnitude exactly
    d = ExactDelay(tau=tau, input="u", output="y")
    assert np.allclose(np.abs(d.response(w)), np.abs(h), rtol=0, atol=1e-12)


def test_exact_delay_response_and_pade_view():
    d = ExactDelay(tau=0.1, input="a", output="b")
    w = np.array([0.0, 1.0, 10.0])
    assert np.allclose(d.response(w), np.exp(-0.1j * w))
    assert d.pure_delay == 0.1
    sys = d.pade(4)
    assert sys.inputs == ("a",) and sys.outputs == ("b",) and sys.nstates == 4


def test_zero_delay_is_unit_gain():
    sys = pade(0.0, 5)
    assert sys.nstates == 0 and sys.D[0, 0] == 1.0


@pytest.mark.parametrize("order", [0, 13, 2.5, True])
def test_bad_order_raises(order):
    with pytest.raises(ModelError, match="Padé order"):
        pade(0.1, order)


def test_negative_delay_raises():
    with pytest.raises(ModelError, match="tau"):
        ExactDelay(tau=-1.0, input="u", output="y")
