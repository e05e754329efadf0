"""Filter families against their defining formulas; specs and scheduled parameters."""

import numpy as np
import pytest
import scipy.optimize

from rocketlin import ModelError
from rocketlin.blocks import (
    Scheduled,
    butterworth,
    filter_at,
    filter_from_spec,
    interpolate_schedule,
    lead_lag,
    lowpass2,
    notch,
    state_space_filter,
    transfer_function,
    zpk,
)
from rocketlin.vehicle.model import FilterSpec


def resp(sys, w):
    return sys.frequency_response(np.atleast_1d(w))[:, 0, 0]


@pytest.mark.parametrize("zn, zd", [(0.01, 0.5), (0.05, 0.3), (0.0, 0.4)])
def test_notch_depth_and_centre(zn, zd):
    w0 = 25.0
    f = notch(w0, zn, zd)
    h0 = resp(f, w0)[0]
    assert abs(h0) == pytest.approx(zn / zd, rel=1e-12, abs=1e-14)
    assert abs(h0.imag) < 1e-12  # real at the centre: zero phase
    if zn > 0:
        assert 20 * np.log10(abs(h0)) == pytest.approx(20 * np.log10(zn / zd), rel=1e-10)
        res = scipy.optimize.minimize_scalar(
            lambda w: abs(resp(f, w)[0]),
            bounds=(0.8 * w0, 1.2 * w0),
            method="bounded",
            options={"xatol": 1e-10},
        )
        assert res.x == pytest.approx(w0, rel=1e-6)
    assert resp(f, 1e-6)[0] == pytest.approx(1.0)


@pytest.mark.parametrize("n", range(1, 11))
def test_butterworth_minus_3db_at_cutoff(n):
    wc = 40.0
    f = butterworth(wc, n)
    assert f.nstates == n
    assert abs(resp(f, wc)[0]) == pytest.approx(1 / np.sqrt(2), rel=1e-12)
    w = np.logspace(-1, 3, 80)
    assert np.allclose(np.abs(resp(f, w)) ** 2, 1 / (1 + (w / wc) ** (2 * n)), rtol=1e-9)
    assert np.all(f.poles().real < 0)


def test_lowpass2_and_leadlag_formulas():
    w = np.logspace(-1, 3, 40)
    s = 1j * w
    assert np.allclose(resp(lowpass2(20.0, 0.3), w), 400 / (s**2 + 12 * s + 400), rtol=1e-12)
    wz, wp = 2.0, 8.0
    ll = lead_lag(wz, wp)
    assert np.allclose(resp(ll, w), (s / wz + 1) / (s / wp + 1), rtol=1e-12)
    # maximum phase lead asin((a−1)/(a+1)), a = ωp/ωz, at √(ωz ωp)
    a = wp / wz
    assert np.angle(resp(ll, np.sqrt(wz * wp))[0]) == pytest.approx(np.arcsin((a - 1) / (a + 1)))


def test_general_tf_zpk_and_state_space():
    w = np.logspace(-1, 2, 30)
    s = 1j * w
    num, den = [1.0, 3.0, 5.0], [1.0, 4.0, 9.0, 7.0, 2.0]
    assert np.allclose(
        resp(transfer_function(num, den), w), np.polyval(num, s) / np.polyval(den, s)
    )
    z, p, k = [-1.0, -2 + 3j, -2 - 3j], [-0.5, -4.0, -1 + 5j, -1 - 5j], 7.0
    expect = k * np.prod([s - zz for zz in z], axis=0) / np.prod([s - pp for pp in p], axis=0)
    assert np.allclose(resp(zpk(z, p, k), w), expect, rtol=1e-12)
    ss = state_space_filter([[-2.0]], [[1.0]], [[3.0]], [[0.5]], input="a", output="b")
    assert ss.inputs == ("a",) and np.allclose(resp(ss, w), 3 / (s + 2) + 0.5)


def test_improper_and_unpaired_inputs_raise():
    with pytest.raises(ModelError, match="improper"):
        transfer_function([1.0, 0.0, 0.0], [1.0, 1.0])
    with pytest.raises(ModelError, match="conjugate"):
        zpk([], [-1 + 2j], 1.0)


def test_filter_from_spec_each_kind():
    w = np.array([3.0, 30.0])
    specs = {
        "lowpass2": ({"omega": 20.0, "zeta": 0.3}, lowpass2(20.0, 0.3)),
        "butterworth": ({"omega": 20.0, "order": 3}, butterworth(20.0, 3)),
        "notch": ({"omega": 20.0, "zeta_num": 0.02, "zeta_den": 0.4}, notch(20.0, 0.02, 0.4)),
        "leadlag": ({"omega_zero": 2.0, "omega_pole": 9.0}, lead_lag(2.0, 9.0)),
        "tf": (
            {"num": [1.0, 2.0], "den": [1.0, 3.0, 5.0]},
            transfer_function([1.0, 2.0], [1.0, 3.0, 5.0]),
        ),
    }
    for kind, (params, ref) in specs.items():
        f = filter_from_spec(FilterSpec(kind, params), input="x", output="y")
        assert f.inputs == ("x",)
        assert np.allclose(resp(f, w), resp(ref, w), rtol=1e-12)
    with pytest.raises(ModelError, match="missing \\['zeta'\\]"):
        filter_from_spec(FilterSpec("lowpass2", {"omega": 1.0}))
    with pytest.raises(ModelError, match="unexpected \\['q'\\]"):
        filter_from_spec(FilterSpec("lowpass2", {"omega": 1.0, "zeta": 0.5, "q": 1}))


def test_scheduled_filter_frequency_at_time():
    sched = Scheduled(times=[0.0, 50.0, 100.0], values=[10.0, 20.0, 40.0])
    spec = FilterSpec("notch", {"omega": sched, "zeta_num": 0.02, "zeta_den": 0.4})
    with pytest.raises(ModelError, match="scheduled"):
        filter_from_spec(spec)
    assert filter_at(spec, 75.0).params["omega"] == pytest.approx(30.0)
    f = filter_from_spec(spec, t=25.0)
    assert abs(resp(f, 15.0)[0]) == pytest.approx(0.02 / 0.4, rel=1e-12)  # centre moved to 15
    table = FilterSpec(
        "lowpass2", {"omega": {"times": [0.0, 10.0], "values": [10.0, 30.0]}, "zeta": 0.5}
    )
    assert filter_at(table, 5.0).params["omega"] == pytest.approx(20.0)
    spec_fn = FilterSpec("lowpass2", {"omega": lambda t: 10.0 + t, "zeta": 0.5})
    assert np.allclose(
        resp(filter_from_spec(spec_fn, t=5.0), [3.0]), resp(lowpass2(15.0, 0.5), [3.0])
    )


def test_pchip_interpolation_against_fritsch_carlson_by_hand():
    """Three points: interior slope is the weighted harmonic mean (Fritsch & Carlson 1980)."""
    t, v = np.array([0.0, 1.0, 3.0]), np.array([0.0, 1.0, 2.0])
    h, d = np.diff(t), np.diff(v) / np.diff(t)  # d = [1, 0.5]
    w1, w2 = 2 * h[1] + h[0], h[1] + 2 * h[0]
    m1 = (w1 + w2) / (w1 / d[0] + w2 / d[1])
    # end slope (three-point formula, kept when it has the sign of d and is not too large)
    m0 = ((2 * h[0] + h[1]) * d[0] - h[0] * d[1]) / (h[0] + h[1])
    x = 0.4
    s = x / h[0]
    herm = (
        (2 * s**3 - 3 * s**2 + 1) * v[0]
        + (s**3 - 2 * s**2 + s) * h[0] * m0
        + (-2 * s**3 + 3 * s**2) * v[1]
        + (s**3 - s**2) * h[0] * m1
    )
    assert interpolate_schedule(t, v, x, interpolation="pchip") == pytest.approx(herm, rel=1e-12)
    assert interpolate_schedule(t, v, x) == pytest.approx(0.4)
    with pytest.raises(ModelError, match="outside"):
        interpolate_schedule(t, v, 4.0)
    assert interpolate_schedule(t, v, 4.0, outside="hold") == 2.0
