"""A rigid double integrator hidden by a change of basis: the defective eigenvalue at s = 0.

A roll channel without aerodynamic stiffness is φ̈ = torque: A has a Jordan block at 0. In the
plant's own coordinates the block is exact; after any orthogonal change of basis (what a modal
reduction, a balancing or an assembly does) LAPACK returns the pair split by rounding into ±δ
or ±jδ with δ ≈ 1e-7 and residues ≈ ±1e7 that cancel. The truth here is known by construction:
the loop in its original coordinates,

    L(s) = (kp + kd s) · ωa / ((s + ωa) s²) + (stable bending terms),

has a double pole *on* the stability boundary (so P = 0), one indentation at ω = 0, and closed-
loop poles given by the eigenvalues of the untransformed A − b c (well conditioned). Every margin
is compared with a dense brute-force evaluation of L in the original coordinates.
"""

from __future__ import annotations

import numpy as np
import pytest

from rocketlin.analysis import stability_margins
from rocketlin.analysis.response import prepare_loop
from rocketlin.linsys import LinearSystem

KP, KD, WA = 4.0, 2.0, 20.0


def _original(modes: int = 3):
    """(A, b, c) of the roll loop in the plant's coordinates (exact Jordan block at 0)."""
    n = 3 + 2 * modes
    A, b, c = np.zeros((n, n)), np.zeros(n), np.zeros(n)
    A[0, 1] = A[1, 2] = 1.0  # φ̇ = p, ṗ = torque
    A[2, 2], b[2] = -WA, WA  # first-order actuator
    c[0], c[1] = KP, KD  # PD law on φ and p
    for k in range(modes):
        w, zeta, i = 10.0 * (k + 1.3), 0.01, 3 + 2 * k
        A[i, i + 1] = 1.0
        A[i + 1, i], A[i + 1, i + 1] = -w * w, -2.0 * zeta * w
        A[i + 1, 2] = 0.3 * w * w / (k + 1)  # the torque excites the mode
        c[i] = 0.05  # the sensor sees it
    return A, b, c


def _rotated(seed: int):
    A, b, c = _original()
    Q, _ = np.linalg.qr(np.random.default_rng(seed).standard_normal((A.shape[0],) * 2))
    return Q.T @ A @ Q, Q.T @ b, c @ Q


def _system(A, b, c) -> LinearSystem:
    n = A.shape[0]
    return LinearSystem(
        A, b[:, None], c[None, :], np.zeros((1, 1)),
        tuple(f"x{i}" for i in range(n)), ("u",), ("y",), name="roll",
    )  # fmt: skip


def _analytic_response(omega: np.ndarray) -> np.ndarray:
    """L(jω) of the original loop from its transfer function (actuator × (PD/s² + modes))."""
    s = 1j * np.asarray(omega, dtype=float)
    inner = (KP + KD * s) / s**2
    for k in range(3):
        w, zeta = 10.0 * (k + 1.3), 0.01
        inner = inner + 0.05 * 0.3 * w * w / (k + 1) / (s * s + 2.0 * zeta * w * s + w * w)
    return WA / (s + WA) * inner


SEEDS = range(10)


@pytest.mark.parametrize("seed", SEEDS)
def test_split_double_integrator_is_on_the_boundary(seed):
    A, b, c = _rotated(seed)
    lam = np.linalg.eigvals(A)
    near = np.sort(np.abs(lam))[:2]
    assert np.all(near > 1e-10)  # the rounding really split the defective pair
    pl = prepare_loop(_system(A, b, c))
    # the exact A has eigenvalues {0, 0, −ωa, stable modes}: nothing beyond the boundary
    assert pl.n_unstable_poles == 0
    np.testing.assert_array_equal(pl.axis_pole_frequencies, [0.0])


@pytest.mark.parametrize("seed", SEEDS)
def test_split_double_integrator_margins_match_the_untransformed_loop(seed):
    A, b, c = _rotated(seed)
    rep = stability_margins(_system(A, b, c))
    A0, b0, c0 = _original()
    truth_unstable = int(np.sum(np.linalg.eigvals(A0 - np.outer(b0, c0)).real > 0))
    assert rep.certificate.open_loop_unstable == 0
    assert rep.certificate.eigen_unstable == truth_unstable
    assert rep.certificate.nyquist_unstable == truth_unstable
    assert rep.stable == (truth_unstable == 0)
    # every gain crossover, frequency and phase margin, against a dense sweep of the original
    w = np.geomspace(1e-2, 1e3, 1_000_001)
    sign = np.sign(np.abs(_analytic_response(w)) - 1.0)
    idx = np.flatnonzero(sign[1:] != sign[:-1])
    found = np.array([g.frequency for g in rep.crossings.gain])
    assert found.size == idx.size >= 1
    np.testing.assert_allclose(found, w[idx], rtol=2e-5)
    for g in rep.crossings.gain:
        phase = np.degrees(np.angle(_analytic_response(np.array([g.frequency]))[0]))
        assert g.margin == pytest.approx((phase + 360.0) % 360.0 - 180.0, abs=1e-6)


def test_well_separated_repeated_poles_keep_the_residue_form():
    """Two identical planes (pitch and yaw copies: a semisimple double eigenvalue) are not a
    defective cluster: their residues are ordinary and the certified modal path is kept."""
    A1, b1, c1 = _original(modes=2)
    A1 = A1.copy()
    A1[0, 0], A1[1, 1], A1[1, 0] = -0.5, -0.5, -1.0  # a damped rigid pair: no boundary poles
    n = A1.shape[0]
    A = np.block([[A1, np.zeros((n, n))], [np.zeros((n, n)), A1]])
    b = np.concatenate([b1, b1])
    c = np.concatenate([c1, 0.5 * c1])
    pl = prepare_loop(_system(A, b, c))
    assert pl.path == "modal"
