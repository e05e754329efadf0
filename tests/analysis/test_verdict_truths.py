"""Verdicts of the margins engine against truths that do not come from rocketlin.

Each test pins one verdict that a plausible one-line bug would flip, on a small loop whose answer
is known by hand (closed-loop pole of a first-order loop with feedthrough, the Nyquist-frequency
phase crossover of a first-order discrete loop, a marginally stable undamped loop) or from an
independent computation (dense numpy evaluation of L(jω) with root refinement, closed-loop
eigenvalues of python-control's Padé approximation of the delay).
"""

from __future__ import annotations

import control as ct
import numpy as np
import pytest
from scipy.linalg import block_diag
from scipy.optimize import brentq

from rocketlin.analysis import stability_margins


def _lobe_loop():
    """Stable loop: 2/(s+1)² plus a bending lobe r/(s−p) + c.c. at 50 rad/s, ζ = 0.01.

    The lobe is a circle of diameter |r|/(ζω) = 2 in the Nyquist plane, oriented at +100°; it
    crosses the unit circle at phases ≈ +40° and ≈ +160° (PM ≈ −140° and −20°) without enclosing
    −1 (that needs a diameter above 1/cos 80° ≈ 5.8), so the closed loop is stable while both
    lobe crossovers have negative phase margins.
    """
    zeta, w0 = 0.01, 50.0
    sig, wd = -zeta * w0, w0 * np.sqrt(1 - zeta**2)
    r = np.exp(1j * np.radians(100.0))
    a_rigid = np.array([[-1.0, 0.0], [1.0, -1.0]])
    b_rigid = np.array([[1.0], [0.0]])
    c_rigid = np.array([[0.0, 2.0]])
    a_mode = np.array([[sig, wd], [-wd, sig]])
    # (sI − A_m)⁻¹ [1, 0]ᵀ = [s − σ, −ω_d]ᵀ / ((s − σ)² + ω_d²); match r/(s − p) + c.c.:
    # numerator 2Re(r)(s − σ) − 2Im(r)ω_d  ⇒  C_m = [2 Re r, 2 Im r].
    c_mode = np.array([[2 * r.real, 2 * r.imag]])
    a = block_diag(a_rigid, a_mode)
    b = np.vstack([b_rigid, [[1.0], [0.0]]])
    c = np.hstack([c_rigid, c_mode])
    d = np.zeros((1, 1))
    return a, b, c, d


def _response(a, b, c, d, w):
    n = a.shape[0]
    return np.array([(c @ np.linalg.solve(1j * x * np.eye(n) - a, b) + d)[0, 0] for x in w])


def _dense_gain_crossovers(a, b, c, d):
    """(ω, PM in degrees) of every |L| = 1 crossing: dense grid + brentq on numpy's |L|."""
    w = np.concatenate([np.logspace(-3, 3, 20001), np.linspace(45.0, 56.0, 20001)])
    w = np.unique(w)
    mag = np.abs(_response(a, b, c, d, w)) - 1.0
    out = []
    for k in np.nonzero(np.sign(mag[:-1]) != np.sign(mag[1:]))[0]:
        wc = brentq(lambda x: abs(_response(a, b, c, d, [x])[0]) - 1.0, w[k], w[k + 1], xtol=1e-13)
        ph = np.degrees(np.angle(_response(a, b, c, d, [wc])[0]))
        out.append((wc, (ph + 360.0) % 360.0 - 180.0))
    return out


def _closed_loop_stable_with_delay(a, b, c, d, tau, order=14):
    num, den = ct.pade(tau, order)
    loop = ct.series(ct.tf(num, den), ct.ss(a, b, c, d))
    return bool(np.all(ct.feedback(loop, 1).poles().real < 0))


def test_the_lobe_loop_is_what_its_docstring_says():
    a, b, c, d = _lobe_loop()
    assert np.all(np.linalg.eigvals(a - b @ c).real < 0)  # stable closed loop
    pms = [pm for _, pm in _dense_gain_crossovers(a, b, c, d)]
    assert len(pms) == 3 and sum(pm < 0 for pm in pms) == 2


def test_delay_margin_counts_crossovers_with_negative_phase_margin():
    a, b, c, d = _lobe_loop()
    truth = _dense_gain_crossovers(a, b, c, d)
    # a delay τ turns the phase at ω by −ωτ: the crossover with PM reaches −180° after
    # (PM mod 360°); the first to get there sets the delay margin
    taus = [(np.radians(pm % 360.0) / w, w) for w, pm in truth]
    tau_true, w_true = min(taus)
    rigid_only = min(t for (t, _), (_, pm) in zip(taus, truth, strict=True) if pm > 0)
    assert tau_true < rigid_only / 10  # the lobe, not the rigid crossover, sets it
    report = stability_margins((a, b, c, d))
    assert report.stable
    assert report.delay_margin == pytest.approx(tau_true, rel=1e-7)
    assert report.delay_margin_frequency == pytest.approx(w_true, rel=1e-7)
    # and it is a real margin: python-control's Padé closed loop turns unstable across it
    assert _closed_loop_stable_with_delay(a, b, c, d, 0.98 * tau_true)
    assert not _closed_loop_stable_with_delay(a, b, c, d, 1.02 * tau_true)


def test_delay_margin_of_a_transfer_function_realisation_is_the_same():
    """The same loop brought as python-control's transfer function → controllable form."""
    a, b, c, d = _lobe_loop()
    tf = ct.ss2tf(ct.ss(a, b, c, d))
    modal = stability_margins((a, b, c, d))
    other = stability_margins(ct.ss(tf))
    assert other.stable
    assert other.delay_margin == pytest.approx(modal.delay_margin, rel=1e-6)


def test_an_undamped_closed_loop_pole_is_not_stable():
    # L = 2/(s² + 1): 1 + L = 0 at s² = −3, poles ±j√3 on the imaginary axis
    report = stability_margins(ct.ss(ct.tf([2.0], [1.0, 0.0, 1.0])))
    assert not report.stable
    assert report.certificate.marginal == 2
    poles = np.sort_complex(report.certificate.closed_loop_poles)
    np.testing.assert_allclose(poles, [-1j * np.sqrt(3), 1j * np.sqrt(3)], atol=1e-9)
    assert np.isnan(report.delay_margin) or not report.stable


@pytest.mark.parametrize(
    ("d", "c", "pole"),
    [
        (0.5, 3.0, -1.0 - 3.0 / 1.5),  # stable: s = −a − c/(1 + d)
        (0.5, -3.5, -1.0 + 3.5 / 1.5),  # unstable
        (-0.4, 0.3, -1.0 - 0.3 / 0.6),
    ],
)
def test_closed_loop_pole_of_a_loop_with_feedthrough(d, c, pole):
    # L(s) = d + c/(s + 1):  1 + L = 0  ⇔  (1 + d)(s + 1) + c = 0
    loop = (np.array([[-1.0]]), np.array([[1.0]]), np.array([[c]]), np.array([[d]]))
    report = stability_margins(loop)
    cert = report.certificate
    np.testing.assert_allclose(cert.closed_loop_poles, [pole], rtol=1e-12)
    assert report.stable == (pole < 0)
    assert cert.eigen_unstable == cert.nyquist_unstable == int(pole > 0)


@pytest.mark.parametrize("k", [0.75, 1.2, 1.6])
def test_discrete_phase_crossover_at_the_nyquist_frequency(k):
    # L(z) = k/(z − 0.5): L(−1) = −k/1.5 is real and negative at ω = π/Δt; the closed-loop
    # pole z = 0.5 − k leaves the unit circle when k > 1.5, so GM = 20 log10(1.5/k) dB there
    dt = 0.1
    report = stability_margins(ct.ss(ct.tf([k], [1.0, -0.5], dt)))
    at_nyquist = [x for x in report.crossings.phase if abs(x.frequency - np.pi / dt) < 1e-9]
    assert len(at_nyquist) == 1
    assert at_nyquist[0].margin == pytest.approx(20 * np.log10(1.5 / k), abs=1e-9)
    assert report.stable == (abs(0.5 - k) < 1)
