"""Frequency response: modal and Schur paths against dense solves; adapters; bad input."""

import control
import numpy as np
import pytest

from rocketlin import AnalysisError, LinearSystem
from rocketlin.analysis import frequency_grid, prepare_loop

from .flexloops import flex_loop, random_flex_loop


def dense_response(A, B, C, D, omega, *, dt=None, delay=0.0):
    """Reference: one dense LAPACK solve per frequency."""
    sys = LinearSystem.from_arrays(A, B, C, D, dt=dt)
    return sys.frequency_response(omega)[:, 0, 0] * np.exp(-1j * omega * delay)


@pytest.mark.parametrize("seed", range(5))
def test_modal_and_schur_paths_match_dense_solves(seed):
    rng = np.random.default_rng(seed)
    A, B, C, D = random_flex_loop(rng)
    omega = frequency_grid(np.linalg.eigvals(A), points_per_decade=15)
    ref = dense_response(A, B, C, D, omega)
    for path in ("modal", "schur"):
        pl = prepare_loop((A, B, C, D), path=path)
        assert pl.path == path
        got = pl.response(omega)
        np.testing.assert_allclose(got, ref, rtol=1e-8, atol=1e-12 * np.abs(ref).max())


def test_derivative_matches_finite_difference():
    rng = np.random.default_rng(11)
    A, B, C, D = random_flex_loop(rng)
    w = np.array([0.7, 3.1, 17.0, 55.0])
    for path in ("modal", "schur"):
        pl = prepare_loop((A, B, C, D), delay=0.013, path=path)
        _, dl = pl.response_derivative(w)
        h = 1e-6 * w
        fd = (pl.response(w + h) - pl.response(w - h)) / (2 * h)
        np.testing.assert_allclose(dl, fd, rtol=1e-6)


def test_exact_delay_factor():
    A, B, C, D = flex_loop(mu_alpha=1.0, mu_c=2.0, kp=1.5, kd=0.8)
    w = np.geomspace(0.1, 200, 50)
    pl = prepare_loop((A, B, C, D), delay=0.03)
    np.testing.assert_allclose(pl.response(w), dense_response(A, B, C, D, w, delay=0.03), rtol=1e-9)


def test_discrete_loop_evaluated_on_unit_circle():
    A, B, C, D = flex_loop(mu_alpha=1.0, mu_c=2.0, kp=1.5, kd=0.8, modes=[(20.0, 0.01, 3.0)])
    dsys = control.c2d(control.ss(A, B, C, D), 0.01)
    pl = prepare_loop(dsys, delay=0.02)
    assert pl.is_discrete and pl.delay_samples == 2
    w = np.geomspace(0.1, np.pi / 0.01, 40)
    z = np.exp(1j * w * 0.01)
    ref = np.array([control.evalfr(dsys, zk) for zk in z]).ravel() * z**-2
    np.testing.assert_allclose(pl.response(w), ref, rtol=1e-9)


def test_defective_double_integrator_takes_schur_path():
    # θ̈ = μ_c δ (no aero): a Jordan block at s = 0
    A, B, C, D = flex_loop(mu_alpha=0.0, mu_c=2.0, kp=1.0, kd=0.8, actuator=None)
    pl = prepare_loop((A, B, C, D))
    assert pl.path == "schur"
    assert list(pl.axis_pole_frequencies) == [0.0]
    w = np.array([0.3, 1.0, 4.0])
    np.testing.assert_allclose(pl.response(w), (1.0 + 0.8j * w) * 2.0 / (1j * w) ** 2, rtol=1e-10)
    with pytest.raises(AnalysisError, match="modal path is inaccurate"):
        prepare_loop((A, B, C, D), path="modal")


def test_adapters_give_the_same_response():
    A, B, C, D = flex_loop(mu_alpha=1.0, mu_c=2.0, kp=1.5, kd=0.8, modes=[(12.0, 0.01, 1.5)])
    w = np.geomspace(0.1, 100, 30)
    ref = dense_response(A, B, C, D, w)
    ls = LinearSystem.from_arrays(A, B, C, D, name="pitch")
    for loop in (ls, (A, B, C, D), control.ss(A, B, C, D), control.ss2tf(control.ss(A, B, C, D))):
        np.testing.assert_allclose(prepare_loop(loop).response(w), ref, rtol=1e-7)
    assert prepare_loop(ls).name == "pitch"
    pl = prepare_loop(ls)
    assert prepare_loop(pl) is pl


def test_mimo_system_needs_a_named_loop():
    A, B, C, D = flex_loop(mu_alpha=1.0, mu_c=2.0, kp=1.5, kd=0.8)
    two = LinearSystem.from_arrays(A, np.hstack([B, B]), np.vstack([C, C]), np.zeros((2, 2)))
    with pytest.raises(AnalysisError, match="must be SISO"):
        prepare_loop(two)
    pl = prepare_loop(two, input="u1", output="y0")
    np.testing.assert_allclose(pl.response([1.0]), dense_response(A, B, C, D, np.array([1.0])))


def test_bad_input_is_a_clear_error():
    A, B, C, D = flex_loop(mu_alpha=1.0, mu_c=2.0, kp=1.5, kd=0.8)
    bad = A.copy()
    bad[0, 0] = np.nan
    with pytest.raises(AnalysisError, match="NaN"):
        prepare_loop((bad, B, C, D))
    with pytest.raises(AnalysisError, match="NaN"):
        prepare_loop(control.ss(bad, B, C, D))
    with pytest.raises(AnalysisError, match="NaN"):
        prepare_loop(control.tf([1.0, np.nan], [1.0, 2.0, 3.0]))
    with pytest.raises(AnalysisError, match="SISO"):
        prepare_loop(control.tf([[[1.0]], [[2.0]]], [[[1.0, 1.0]], [[1.0, 2.0]]]))
    with pytest.raises(AnalysisError, match="delay"):
        prepare_loop((A, B, C, D), delay=-1.0)
    with pytest.raises(AnalysisError, match="whole number of samples"):
        prepare_loop((A, B, C, D), dt=0.01, delay=0.015)
    with pytest.raises(AnalysisError, match="not proper"):
        prepare_loop((A, B, C, -np.ones((1, 1))))
    with pytest.raises(AnalysisError, match="open loop must be"):
        prepare_loop("not a loop")
    with pytest.raises(AnalysisError, match="finite"):
        prepare_loop((A, B, C, D)).response([np.inf])


def test_prepared_loop_is_frozen():
    pl = prepare_loop(flex_loop(mu_alpha=1.0, mu_c=2.0, kp=1.5, kd=0.8))
    with pytest.raises(AttributeError):
        pl.delay = 1.0
    with pytest.raises(ValueError):
        pl.poles[0] = 0.0


def test_grid_clusters_points_around_lightly_damped_poles():
    wn, zeta = 40.0, 0.004
    p = -zeta * wn + 1j * wn * np.sqrt(1 - zeta**2)
    g = frequency_grid(np.array([p, np.conj(p), -1.0]), extra=[123.0])
    assert np.all(np.diff(g) > 0)
    for k in (0.5, 1.0, 4.0, 16.0):
        for sgn in (-1, 1):
            assert np.min(np.abs(g - wn * (1 + sgn * k * zeta))) < 1e-9 * wn
    assert np.any(g == 123.0)
    with pytest.raises(AnalysisError):
        frequency_grid(np.array([p]), omega_min=10.0, omega_max=1.0)


def test_block_triangular_eigendecomposition():
    from rocketlin.analysis._blocks import block_eig, block_order

    rng = np.random.default_rng(8)
    A, B, C, D = random_flex_loop(rng, max_modes=5)
    A = A + 0.0
    levels = block_order(A)
    assert levels is not None and len(levels) >= 2  # actuator → plant (and modes) → filter
    lam, V, W = block_eig(A, levels)
    np.testing.assert_allclose(A @ V, V * lam[None, :], atol=1e-9 * np.abs(A).max())
    np.testing.assert_allclose(W @ V, np.eye(A.shape[0]), atol=1e-10)
    np.testing.assert_allclose(np.sort_complex(lam), np.sort_complex(np.linalg.eigvals(A)),
                               rtol=1e-9)  # fmt: skip
    assert block_order(np.ones((10, 10))) is None  # irreducible: dense path


@pytest.mark.parametrize("kind", ["block", "dense", "schur"])
def test_prepared_eigenvectors_are_computed_once_and_decompose_A(kind, monkeypatch):
    """The eigendecomposition the classifier shares: A V = V diag(λ), W V = I on every path,
    residues (c V)ᵢ(W b)ᵢ equal the preparation's, computed once per prepared loop."""
    import scipy.linalg as sla

    rng = np.random.default_rng(3)
    A, B, C, D = random_flex_loop(rng, max_modes=4)
    if kind == "dense":  # couple everything: irreducible, dense LAPACK path
        A = A + 1e-3 * rng.standard_normal(A.shape)
    pl = prepare_loop((A, B, C, D), path="schur" if kind == "schur" else "auto")
    assert pl.path == ("schur" if kind == "schur" else "modal")
    lam, V, W = pl.eigenvectors
    Ab = np.asarray(pl.A)
    np.testing.assert_allclose(Ab @ V, V * lam[None, :], atol=1e-9 * np.abs(Ab).max())
    np.testing.assert_allclose(W @ V, np.eye(Ab.shape[0]), atol=1e-8)
    np.testing.assert_allclose(np.sort_complex(lam), np.sort_complex(np.linalg.eigvals(A)),
                               rtol=1e-8)  # fmt: skip
    if pl.path == "modal":
        np.testing.assert_allclose((pl.c @ V) * (W @ pl.b), pl.residues,
                                   atol=1e-10 * np.abs(pl.residues).max())  # fmt: skip

    def no_eig(*a, **k):
        raise AssertionError("eigendecomposition recomputed")

    monkeypatch.setattr(sla, "eig", no_eig)
    monkeypatch.setattr(np.linalg, "eig", no_eig)
    assert pl.eigenvectors[1] is V  # cached
    from rocketlin.analysis.classify import _modal

    md = _modal(pl)  # the classifier's participation uses it, no eig of its own
    p = np.abs(V * W.T)
    np.testing.assert_allclose(md.part, p / p.sum(axis=0), rtol=1e-12)
