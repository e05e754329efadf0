"""Describing functions: saturation at known points, rate limit against a brute-force run."""

import numpy as np
import pytest

from rocketlin.blocks import RATE_LIMIT_TRIANGLE_RATIO, actuator_df, rate_limit_df, saturation_df
from rocketlin.vehicle.model import ActuatorSpec


def test_saturation_known_values():
    assert saturation_df(0.5, 1.0) == 1.0
    assert saturation_df(1.0, 1.0) == 1.0
    # A = 2a: (2/π)(π/6 + (1/2)(√3/2)) = 1/3 + √3/(2π)
    assert saturation_df(2.0, 1.0) == pytest.approx(1 / 3 + np.sqrt(3) / (2 * np.pi), rel=1e-14)
    # A = √2·a: (2/π)(π/4 + 1/2) = 1/2 + 1/π
    assert saturation_df(np.sqrt(2), 1.0) == pytest.approx(0.5 + 1 / np.pi, rel=1e-14)
    # A ≫ a: 4a/(πA)
    assert saturation_df(1e4, 1.0) == pytest.approx(4 / (np.pi * 1e4), rel=1e-7)


def brute_force_rate_limit(amp, omega, rate, periods=8, steps=20000):
    """First harmonic / A of a discrete-time rate limiter run to steady state."""
    dt = 2 * np.pi / omega / steps
    t = np.arange(periods * steps) * dt
    x = amp * np.sin(omega * t)
    y, out, step = 0.0, np.empty_like(x), rate * dt
    for k, xk in enumerate(x):
        y += min(step, max(-step, xk - y))
        out[k] = y
    tt, yy = t[-steps:], out[-steps:]
    return (
        complex(
            2 / steps * np.sum(yy * np.sin(omega * tt)), 2 / steps * np.sum(yy * np.cos(omega * tt))
        )
        / amp
    )


@pytest.mark.parametrize("r", [0.3, 0.55, 0.8])
def test_rate_limit_against_simulation(r):
    amp, omega = 0.05, 4.0
    n = rate_limit_df(amp, omega, r * amp * omega)
    assert abs(n - brute_force_rate_limit(amp, omega, r * amp * omega)) < 2e-4


def test_rate_limit_triangle_formula_and_limits():
    r = 0.2
    n = rate_limit_df(1.0, 1.0, r)
    assert n == pytest.approx(4 * r / np.pi * np.exp(-1j * np.arccos(np.pi * r / 2)), rel=1e-14)
    assert rate_limit_df(1.0, 1.0, 1.0) == 1.0
    assert rate_limit_df(1.0, 2.0, 5.0) == 1.0
    # continuous at the triangle boundary r* and at r → 1
    rs = RATE_LIMIT_TRIANGLE_RATIO
    assert rate_limit_df(1.0, 1.0, rs * (1 + 1e-9)) == pytest.approx(
        rate_limit_df(1.0, 1.0, rs * (1 - 1e-9)), abs=1e-7
    )
    assert rate_limit_df(1.0, 1.0, 1 - 1e-9) == pytest.approx(1.0, abs=1e-6)


def test_actuator_df_combines_limits():
    spec = ActuatorSpec(position_limit=0.1, rate_limit=0.5)
    a, w = 0.2, 10.0
    npos = saturation_df(a, 0.1)
    assert actuator_df(spec, amplitude=a, omega=w) == pytest.approx(
        npos * rate_limit_df(npos * a, w, 0.5)
    )
    assert actuator_df(ActuatorSpec(), amplitude=a, omega=w) == 1.0
