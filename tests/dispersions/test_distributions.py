"""Distributions: quantile functions against their CDFs, ranges, and rejected parameters."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.special import ndtr

from rocketlin.dispersions import (
    Discrete,
    DispersionSpecError,
    Normal,
    TruncatedNormal,
    Uniform,
)
from rocketlin.dispersions.distributions import NORMAL_CHECK_SIGMA

U = np.linspace(0.001, 0.999, 999)


def test_uniform_quantile_is_linear_and_spans_the_interval():
    d = Uniform(2.0, 5.0)
    x = d.ppf(U)
    np.testing.assert_allclose((x - 2.0) / 3.0, U, rtol=0, atol=1e-15)
    assert d.check_range == (2.0, 5.0) and d.extremes() == (2.0, 5.0)


def test_normal_quantile_inverts_the_standard_normal_cdf():
    d = Normal(1.0, 0.2)
    x = d.ppf(U)
    np.testing.assert_allclose(ndtr((x - 1.0) / 0.2), U, rtol=0, atol=1e-12)
    lo, hi = d.check_range
    assert lo == pytest.approx(1.0 - NORMAL_CHECK_SIGMA * 0.2)
    assert hi == pytest.approx(1.0 + NORMAL_CHECK_SIGMA * 0.2)
    assert d.extremes(sigma=3.0) == pytest.approx((0.4, 1.6))


def test_truncated_normal_quantile_inverts_the_conditioned_cdf():
    m, s, lo, hi = 1.0, 0.1, 0.85, 1.3
    d = TruncatedNormal(m, s, lo, hi)
    x = d.ppf(U)
    assert np.all((x >= lo) & (x <= hi))
    fa, fb = ndtr((lo - m) / s), ndtr((hi - m) / s)
    np.testing.assert_allclose((ndtr((x - m) / s) - fa) / (fb - fa), U, rtol=0, atol=1e-10)
    assert d.check_range == (lo, hi) == d.extremes(sigma=3.0)


def test_discrete_quantile_gives_each_value_its_weight():
    d = Discrete([0.8, 1.0, 1.2], [0.25, 0.5, 0.25])
    u = (np.arange(100_000) + 0.5) / 100_000
    x = d.ppf(u)
    for v, w in zip([0.8, 1.0, 1.2], [0.25, 0.5, 0.25], strict=True):
        assert np.mean(x == v) == pytest.approx(w, abs=1e-4)
    assert d.ppf(0.2499) == 0.8 and d.ppf(0.2501) == 1.0 and d.ppf(0.7501) == 1.2
    assert d.check_range == (0.8, 1.2)
    np.testing.assert_allclose(Discrete([3.0, 4.0]).weights, [0.5, 0.5])


@pytest.mark.parametrize(
    "make, words",
    [
        (lambda: Normal(1.0, -0.1, where="p[3]"), ("p[3]", "std", "-0.1")),
        (lambda: Normal(1.0, 0.0), ("std", "> 0")),
        (lambda: TruncatedNormal(1.0, -1.0, 0.0, 2.0), ("std",)),
        (lambda: TruncatedNormal(1.0, 0.1, 2.0, 0.0), ("low < high",)),
        (lambda: Uniform(1.0, 1.0), ("low < high",)),
        (lambda: Uniform(0.0, float("inf")), ("high", "finite")),
        (lambda: Discrete([1.0, 2.0], [0.7, 0.7]), ("sum to 1",)),
        (lambda: Discrete([1.0, 2.0], [1.0]), ("one weight per value",)),
        (lambda: Discrete([]), ("non-empty",)),
        (lambda: Uniform("a", 1.0), ("low", "number")),
    ],
)
def test_bad_parameters_are_rejected_naming_them(make, words):
    with pytest.raises(DispersionSpecError) as info:
        make()
    for w in words:
        assert w in str(info.value)
    assert isinstance(info.value, ValueError)
