"""Closed-loop poles from the secular equation against the dense eigenvalue oracle."""

import control
import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from rocketlin.analysis import certificate, nyquist_certificate, prepare_loop
from rocketlin.analysis._pade import choose_sections, pade_coefficients
from rocketlin.analysis._secular import secular_roots
from rocketlin.analysis.certificate import closed_loop_matrix

from .flexloops import flex_loop, random_flex_loop


def _oracle(lam, res, d):
    """Eigenvalues of diag(λ) − 1·rᵀ/(1 + d) by dense LAPACK (the closed loop of the modal form)."""
    return np.linalg.eigvals(np.diag(lam) - np.outer(np.ones(lam.size), res) / (1.0 + d))


def _match(z, ref):
    """Largest distance between two root sets after an optimal one-to-one matching."""
    cost = np.abs(z[:, None] - ref[None, :])
    i, j = linear_sum_assignment(cost)
    return cost[i, j], i, j


def _random_modal(rng, npairs, nreal, *, unstable=0.2):
    w = rng.uniform(0.5, 300.0, npairs)
    zeta = rng.uniform(0.001, 0.3, npairs) * np.where(rng.random(npairs) < unstable, -0.2, 1.0)
    up = -zeta * w + 1j * w * np.sqrt(1 - zeta**2)
    r_up = rng.normal(size=npairs) + 1j * rng.normal(size=npairs)
    lr = rng.uniform(-20, 5, nreal)
    rr = rng.normal(size=nreal)
    lam = np.concatenate([up, up.conj(), lr])
    res = np.concatenate([r_up, r_up.conj(), rr]) * rng.uniform(0.1, 50.0)
    return lam, res


@pytest.mark.parametrize("seed", range(12))
def test_roots_match_dense_eigenvalues_on_random_modal_loops(seed):
    rng = np.random.default_rng(seed)
    lam, res = _random_modal(rng, int(rng.integers(3, 60)), int(rng.integers(0, 6)))
    d = float(rng.uniform(-0.5, 0.5))
    found = secular_roots(lam, res, d)
    assert found is not None
    ref = _oracle(lam, res, d)
    assert found.roots.size == lam.size
    err, i, _ = _match(found.roots, ref)
    scale = np.abs(lam).max()
    assert err.max() <= 1e-9 * scale
    # the discs are tiny against the pole scale and the unstable counts agree
    assert np.all(found.radii <= 1e-6 * scale)
    assert np.sum(found.roots.real > 0) == np.sum(ref.real > 0)


@pytest.mark.parametrize("gap", [1e-6, 1e-9, 1e-12])
def test_near_coincident_poles(gap):
    """Two modes a relative ``gap`` apart (identical engines, symmetric tanks): the rank-one
    update moves one root away and leaves the other between them; both must be found."""
    rng = np.random.default_rng(7)
    lam, res = _random_modal(rng, 10, 2, unstable=0.0)
    p = -0.2 + 40.0j
    lam = np.concatenate([lam, [p, p * (1 + gap), p.conjugate(), (p * (1 + gap)).conjugate()]])
    res = np.concatenate([res, [0.3 + 0.1j, -0.2 + 0.4j, 0.3 - 0.1j, -0.2 - 0.4j]])
    found = secular_roots(lam, res, 0.1)
    assert found is not None
    ref = _oracle(lam, res, 0.1)
    err, _, _ = _match(found.roots, ref)
    # dense eigenvalues of a nearly defective pair are themselves only good to ~√ε·|λ|
    assert err.max() <= 1e-7 * np.abs(lam).max()


def test_exactly_repeated_and_hidden_poles_are_deflated():
    lam = np.array(
        [-1 + 5j, -1 - 5j, -1 + 5j, -1 - 5j, -1 + 5j, -1 - 5j, -3.0, -0.5 + 9j, -0.5 - 9j]
    )
    res = np.array([0.5j, -0.5j, 0.2 + 0.1j, 0.2 - 0.1j, 1.0, 1.0, 2.0, 0.0, 0.0])
    found = secular_roots(lam, res, 0.0)
    ref = _oracle(lam, res, 0.0)
    err, _, _ = _match(found.roots, ref)
    assert err.max() <= 1e-9 * 10
    # two copies of each triple pole and the hidden pair stay where they are
    for p, k in [(-1 + 5j, 2), (-1 - 5j, 2), (-0.5 + 9j, 1), (-0.5 - 9j, 1)]:
        assert np.sum(found.roots == p) == k


@pytest.mark.parametrize("tau", [0.01, 0.05, 0.3])
def test_pade_delay_roots_match_the_series_closed_loop(tau):
    rng = np.random.default_rng(int(tau * 100))
    for _ in range(6):
        pl = prepare_loop(random_flex_loop(rng, max_modes=5), delay=tau)
        assert pl.path == "modal"
        q = choose_sections(tau, 5.0)
        found = secular_roots(pl.poles, pl.residues, pl.d, pade=(pade_coefficients(), tau / q, q))
        acl, extra = closed_loop_matrix(pl, omega_top=5.0)
        ref = np.linalg.eigvals(acl)
        assert extra == 4 * q and found.roots.size == ref.size
        err, _, _ = _match(found.roots, ref)
        assert err.max() <= 1e-8 * np.abs(ref).max()
        assert np.sum(found.roots.real > 0) == np.sum(ref.real > 0)


def _both_ways(monkeypatch, loop, **kw):
    monkeypatch.setattr(certificate, "SECULAR_MIN_ORDER", 10**9)
    dense = nyquist_certificate(loop, **kw)
    monkeypatch.setattr(certificate, "SECULAR_MIN_ORDER", 0)
    secular = nyquist_certificate(loop, **kw)
    return dense, secular


def test_certificate_counts_agree_with_the_dense_path_on_random_loops(monkeypatch):
    rng = np.random.default_rng(11)
    kinds = set()
    for k in range(60):
        loop = random_flex_loop(rng)
        dense, secular = _both_ways(monkeypatch, loop, delay=0.02 if k % 3 == 0 else 0.0)
        for f in ("stable", "eigen_unstable", "marginal", "nyquist_unstable", "pade_order"):
            assert getattr(secular, f) == getattr(dense, f)
        err, _, _ = _match(secular.closed_loop_poles, dense.closed_loop_poles)
        assert err.max() <= 1e-8 * np.abs(dense.closed_loop_poles).max()
        kinds.add(dense.stable)
    assert kinds == {True, False}


def test_a_closed_loop_pole_on_the_axis_falls_back_to_the_dense_count(monkeypatch):
    """θ̈ = θ + δ, δ = −2θ: closed loop s² + 1, poles ±j on the axis. No inclusion disc can be
    proven off the boundary band, so the secular count declines and the dense solve decides."""
    monkeypatch.setattr(certificate, "SECULAR_MIN_ORDER", 0)
    pl = prepare_loop(flex_loop(mu_alpha=1.0, mu_c=1.0, kp=2.0, kd=0.0, actuator=None))
    assert pl.path == "modal"
    assert certificate._secular_count(pl, 2.0, 0.5) is None
    cert = nyquist_certificate(pl)
    assert cert.marginal == 2 and not cert.stable


def test_large_loop_uses_the_secular_count_and_agrees(monkeypatch):
    """A 120-mode loop (over 200 states) goes through the secular path by default."""
    rng = np.random.default_rng(3)
    w = np.geomspace(6.0, 2000.0, 120)
    modes = [(wi, 0.005, 3.0 * rng.normal() * (6.0 / wi)) for wi in w]
    loop = flex_loop(mu_alpha=1.2, mu_c=3.5, kp=1.5, kd=0.7, modes=modes, lowpass=(30.0, 0.6))
    pl = prepare_loop(loop, delay=0.02)
    assert pl.nstates + 4 >= certificate.SECULAR_MIN_ORDER
    assert certificate._secular_count(pl, 2.0, 0.5) is not None
    dense, secular = _both_ways(monkeypatch, pl)
    assert (secular.eigen_unstable, secular.marginal) == (dense.eigen_unstable, dense.marginal)


def _discrete_loop(p_cl, dt=0.01):
    """L = N/D with D = (z − 0.5)(z − 0.2) and N = p_cl − D: 1 + L = p_cl/D, so the closed-loop
    poles are the roots of the hand-chosen monic quadratic p_cl."""
    den = np.array([1.0, -0.7, 0.1])
    return control.tf((np.asarray(p_cl, float) - den)[1:], den, dt)


def test_a_discrete_closed_loop_pair_on_the_unit_circle_falls_back_to_the_dense_count(monkeypatch):
    """p_cl = z² − 2cos(0.3)·z + 1: the closed-loop pair e^{±0.3j} lies on the unit circle. No
    inclusion disc can be proven off the band 1 ± 1e-8, so the secular count declines and the
    dense solve reports the pair on the boundary (not stable). A band edge at 1 + 1e-8 on the
    stable side would count the pair as stable."""
    monkeypatch.setattr(certificate, "SECULAR_MIN_ORDER", 0)
    theta = 0.3
    pl = prepare_loop(_discrete_loop([1.0, -2.0 * np.cos(theta), 1.0]))
    assert pl.path == "modal" and pl.dt == 0.01
    assert certificate._secular_count(pl, 2.0, 0.5) is None
    cert = nyquist_certificate(pl)
    assert cert.marginal == 2 and cert.eigen_unstable == 0 and not cert.stable
    np.testing.assert_allclose(np.sort(np.angle(cert.closed_loop_poles)), [-theta, theta],
                               rtol=1e-9)  # fmt: skip


@pytest.mark.parametrize(
    ("roots", "unstable"), [((1.2, 0.5), 1), ((0.9 + 0.3j, 0.9 - 0.3j), 0), ((-1.1, 1.05), 2)]
)
def test_discrete_secular_count_of_hand_placed_closed_loops(monkeypatch, roots, unstable):
    """Closed-loop poles placed by hand, at least 0.05 from the unit circle: the secular path
    counts them itself (no fallback) and finds them where they were put."""
    monkeypatch.setattr(certificate, "SECULAR_MIN_ORDER", 0)
    p_cl = np.real(np.poly(roots))
    pl = prepare_loop(_discrete_loop(p_cl))
    found = certificate._secular_count(pl, 2.0, 0.5)
    assert found is not None
    z, marginal, z_unstable, extra = found
    assert (marginal, z_unstable, extra) == (0, unstable, 0)
    err, _, _ = _match(np.asarray(z), np.array(roots, complex))
    assert z.size == 2 and err.max() <= 1e-12
    cert = nyquist_certificate(pl)
    assert (cert.eigen_unstable, cert.marginal, cert.stable) == (unstable, 0, unstable == 0)


def test_the_secular_count_declines_schur_loops_and_discrete_delays(monkeypatch):
    """Below any size threshold the secular count applies only to modal loops without a sample
    delay: a defective loop (rigid double integrator θ̈ = μ_c δ, Schur path, closed loop
    s² + μ_c K_D s + μ_c K_P) and a discrete loop with a 3-sample delay go to the dense solve,
    whose poles are the hand-derived ones and those of the explicit series of unit delays."""
    monkeypatch.setattr(certificate, "SECULAR_MIN_ORDER", 0)
    mu_c, kp, kd = 2.0, 1.0, 0.8
    pl = prepare_loop(flex_loop(mu_alpha=0.0, mu_c=mu_c, kp=kp, kd=kd, actuator=None))
    assert pl.path == "schur"
    assert certificate._secular_count(pl, 2.0, 0.5) is None
    err, _, _ = _match(np.asarray(nyquist_certificate(pl).closed_loop_poles),
                       np.roots([1.0, mu_c * kd, mu_c * kp]))  # fmt: skip
    assert err.max() <= 1e-9
    A, B, C, D = flex_loop(mu_alpha=1.0, mu_c=2.0, kp=1.5, kd=0.9)
    dt, k = 0.01, 3
    dsys = control.c2d(control.ss(A, B, C, D), dt)
    pl = prepare_loop(dsys, delay=k * dt)
    assert pl.path == "modal" and pl.delay_samples == k
    assert certificate._secular_count(pl, 2.0, 0.5) is None
    delay = control.ss(np.eye(k, k, -1), np.eye(k, 1), np.eye(1, k, k - 1), 0, dt)
    ref = control.series(delay, dsys)
    ref_poles = np.linalg.eigvals(np.asarray(ref.A) - np.asarray(ref.B) @ np.asarray(ref.C))
    err, _, _ = _match(np.asarray(nyquist_certificate(pl).closed_loop_poles), ref_poles)
    assert err.max() <= 1e-9


def test_secular_count_with_a_many_section_pade_agrees_with_the_dense_path(monkeypatch):
    """L = 0.05·20²/(s² + 0.8 s + 20²)·e^{−s}: the top crossover (20.3 rad/s) needs 7 Padé
    sections of τ/7 each; the secular path's roots (Padé sections inside the secular equation)
    match the dense closed loop of the series cascade, and both count 2 unstable poles."""
    wn, zeta, k = 20.0, 0.02, 0.05
    loop = ([[0.0, 1.0], [-(wn**2), -2 * zeta * wn]], [[0.0], [1.0]], [[k * wn**2, 0.0]], [[0.0]])
    dense, secular = _both_ways(monkeypatch, loop, delay=1.0)
    assert dense.pade_order == secular.pade_order == 28
    assert (secular.eigen_unstable, secular.marginal) == (dense.eigen_unstable, 0) == (2, 0)
    err, _, _ = _match(np.asarray(secular.closed_loop_poles), np.asarray(dense.closed_loop_poles))
    assert err.max() <= 1e-8 * np.abs(dense.closed_loop_poles).max()
