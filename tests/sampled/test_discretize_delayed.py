"""Exact sampling with a fractional computation delay, bilinear prototypes and prewarping.

References are independent of the code under test: the modified z-transform of a first-order lag
in closed form (Franklin, Powell & Workman, *Digital Control of Dynamic Systems*, 3rd ed., 1998,
§4.3.4), and the frame built from ``scipy.signal.cont2discrete`` sub-steps.
"""

import numpy as np
import pytest
import scipy.signal

from rocketlin import LinearSystem, ModelError
from rocketlin.blocks import discretize, notch
from rocketlin.blocks.sampling import bilinear_prototype, discretize_delayed, prewarp_scale


def _sys(a, b, c, d, dt=None):
    n, m = np.shape(b)
    p = np.shape(c)[0]
    return LinearSystem(a, b, c, d, tuple(f"x{i}" for i in range(n)),
                        tuple(f"u{i}" for i in range(m)), tuple(f"y{i}" for i in range(p)),
                        dt=dt, name="g")  # fmt: skip


def _dresp(sys, z):
    return np.array([sys.C @ np.linalg.solve(zk * np.eye(sys.nstates) - sys.A, sys.B) + sys.D
                     for zk in z])  # fmt: skip


@pytest.mark.parametrize("alpha", [0.0, 0.25, 0.6])
@pytest.mark.parametrize("whole", [0, 2])
def test_first_order_lag_equals_modified_z_transform(alpha, whole):
    """a/(s + a) behind a ZOH with delay (m + α)T: closed-form modified z-transform."""
    a, t = 7.0, 0.05
    sys, frames = discretize_delayed(_sys([[-a]], [[a]], [[1.0]], [[0.0]]), t, (whole + alpha) * t)
    assert frames == whole
    z = np.exp(1j * np.linspace(0.1, 0.99 * np.pi, 40))
    q = np.exp(-a * (1 - alpha) * t)
    # G(z) = z^{-1}[(1 − q) + (q − e^{−aT}) z^{−1}] / (1 − e^{−aT} z^{−1}) for α > 0
    expect = (1 - q + (q - np.exp(-a * t)) / z) / (z - np.exp(-a * t))
    if alpha == 0.0:
        expect = (1 - np.exp(-a * t)) / (z - np.exp(-a * t))
    ours = _dresp(sys, z)[:, 0, 0]
    np.testing.assert_allclose(ours, expect, rtol=1e-12)
    assert sys.nstates == (1 if alpha == 0.0 else 2)


def test_fractional_delay_equals_cont2discrete_substeps():
    """A 4-state, 2-input plant: the frame built from four cont2discrete sub-steps of T/4."""
    rng = np.random.default_rng(3)
    a = rng.normal(size=(4, 4)) - 1.5 * np.eye(4)
    b, c, d = rng.normal(size=(4, 2)), rng.normal(size=(2, 4)), rng.normal(size=(2, 2))
    t, alpha = 0.03, 0.25
    ours, frames = discretize_delayed(_sys(a, b, c, d), t, (1 + alpha) * t)
    assert frames == 1
    ph, gh, *_ = scipy.signal.cont2discrete((a, b, c, d), t / 4, method="zoh")
    # first quarter with the previous command, then three quarters with the new one
    phi = np.linalg.matrix_power(ph, 4)
    g1 = np.linalg.matrix_power(ph, 3) @ gh
    g0 = (ph @ ph + ph + np.eye(4)) @ gh
    ref = _sys(np.block([[phi, g1], [np.zeros((2, 4)), np.zeros((2, 2))]]),
               np.vstack([g0, np.eye(2)]), np.hstack([c, d]), np.zeros((2, 2)), dt=t)  # fmt: skip
    z = np.exp(1j * np.linspace(0.05, 3.1, 25))
    np.testing.assert_allclose(_dresp(ours, z), _dresp(ref, z), rtol=1e-10, atol=1e-12)


def test_bilinear_prototype_maps_back_exactly():
    rng = np.random.default_rng(1)
    num, den = [0.2, -0.1, 0.05], np.poly([0.5, 0.3 + 0.4j, 0.3 - 0.4j]).real
    a, b, c, d = scipy.signal.tf2ss(num, den)
    dsys = _sys(a, b, c, d, dt=0.02)
    back = discretize(bilinear_prototype(dsys), 0.02, method="tustin")
    z = np.exp(1j * rng.uniform(0, np.pi, 20))
    np.testing.assert_allclose(_dresp(back, z), _dresp(dsys, z), rtol=1e-11)
    with pytest.raises(ModelError, match="z = −1"):
        bilinear_prototype(_sys([[-1.0]], [[1.0]], [[1.0]], [[0.0]], dt=0.02))


def test_prewarp_scale_matches_the_prewarped_tustin_map():
    """The plain map of H(r·s) equals the prewarped map of H at ω₀: the notch centre is kept."""
    t, w0 = 0.02, 110.0
    f = notch(w0, 0.02, 0.5)
    r = prewarp_scale(w0, t)
    scaled = LinearSystem(f.A / r, f.B / r, f.C, f.D, f.states, f.inputs, f.outputs)
    plain = discretize(scaled, t, method="tustin")
    warped = discretize(f, t, method="tustin", prewarp=w0)
    z = np.exp(1j * np.linspace(0.1, 3.0, 30))
    np.testing.assert_allclose(_dresp(plain, z), _dresp(warped, z), rtol=1e-10)
    # depth ζ_N/ζ_D exactly at e^{jω₀T}
    assert abs(_dresp(plain, [np.exp(1j * w0 * t)])[0, 0, 0]) == pytest.approx(0.04, rel=1e-9)
    with pytest.raises(ModelError, match="Nyquist"):
        prewarp_scale(200.0, t)
