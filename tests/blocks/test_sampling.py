"""Zero-order hold model and discretisation (ZOH exact, Tustin with prewarping)."""

import numpy as np
import pytest
import scipy.signal

from rocketlin import LinearSystem, ModelError
from rocketlin.blocks import ZeroOrderHold, discretize, lowpass2, notch


def test_zoh_response_is_the_hold_transfer_function():
    t, tc = 0.01, 0.004
    h = ZeroOrderHold(period=t, computation_delay=tc, input="u", output="y")
    w = np.linspace(0.5, 0.99 * np.pi / t, 100)
    s = 1j * w
    expect = (1.0 - np.exp(-s * t)) / (s * t) * np.exp(-s * tc)
    assert np.allclose(h.response(w), expect, rtol=1e-12, atol=0)
    assert h.response(np.array([0.0]))[0] == 1.0
    assert h.nyquist_frequency == pytest.approx(np.pi / t)


def test_zoh_pade_order_one_is_half_period_lag():
    t = 0.02
    sys = ZeroOrderHold(period=t, input="u", output="y").pade(1)
    w = np.logspace(-1, 2, 30)
    assert np.allclose(sys.frequency_response(w)[:, 0, 0], 1 / (1 + 1j * w * t / 2), rtol=1e-12)


def test_zoh_pade_converges_to_exact():
    t, tc = 0.02, 0.01
    h = ZeroOrderHold(period=t, computation_delay=tc, input="u", output="y")
    w = np.linspace(0.1, 1.0 / t, 50)  # ωT ≤ 1
    err = [
        np.max(np.abs(h.pade(n).frequency_response(w)[:, 0, 0] - h.response(w))) for n in (2, 4, 6)
    ]
    assert err[0] > err[1] > err[2] and err[2] < 1e-9


def _siso(num, den):
    a, b, c, d = scipy.signal.tf2ss(num, den)
    return LinearSystem.from_arrays(a, b, c, d)


def test_zoh_discretisation_matches_scipy():
    sys = _siso([2.0, 3.0], [1.0, 0.4, 4.0, 1.0])
    dt = 0.05
    ours = discretize(sys, dt, method="zoh")
    ad, bd, cd, dd, _ = scipy.signal.cont2discrete((sys.A, sys.B, sys.C, sys.D), dt, method="zoh")
    assert np.allclose(ours.A, ad, atol=1e-13) and np.allclose(ours.B, bd, atol=1e-13)
    assert ours.dt == dt and ours.states == sys.states


def test_tustin_without_prewarp_matches_scipy_bilinear_response():
    sys = lowpass2(30.0, 0.4)
    dt = 0.01
    ours = discretize(sys, dt, method="tustin")
    ref = scipy.signal.cont2discrete((sys.A, sys.B, sys.C, sys.D), dt, method="bilinear")
    w = np.linspace(0.1, 0.95 * np.pi / dt, 40)
    _, h_ref = scipy.signal.dfreqresp(scipy.signal.dlti(*ref[:4], dt=dt), w * dt)
    assert np.allclose(ours.frequency_response(w)[:, 0, 0], h_ref, rtol=1e-10)


@pytest.mark.parametrize("make", [lambda: lowpass2(80.0, 0.3), lambda: notch(60.0, 0.01, 0.5)])
def test_tustin_with_prewarp_matches_continuous_at_prewarp_frequency(make):
    sys = make()
    dt, w0 = 0.01, 60.0  # ω₀T = 0.6: plain Tustin would warp this frequency noticeably
    disc = discretize(sys, dt, method="tustin", prewarp=w0)
    h_c = sys.frequency_response([w0])[0, 0, 0]
    h_d = disc.frequency_response([w0])[0, 0, 0]
    assert abs(h_d - h_c) < 1e-12 * max(abs(h_c), 1.0)
    plain = discretize(sys, dt, method="tustin").frequency_response([w0])[0, 0, 0]
    assert abs(plain - h_c) > 1e-3 * abs(h_c)


def test_discretize_errors():
    sys = lowpass2(10.0, 0.5)
    with pytest.raises(ModelError, match="Nyquist"):
        discretize(sys, 0.1, method="tustin", prewarp=40.0)
    with pytest.raises(ModelError, match="already discrete"):
        discretize(discretize(sys, 0.1), 0.1)
    with pytest.raises(ModelError, match="method"):
        discretize(sys, 0.1, method="euler")
