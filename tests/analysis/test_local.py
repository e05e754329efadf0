"""Windowed evaluation (near poles summed, far poles interpolated) and the classifier's batched
searches, checked against dense solves and against the one-mode-at-a-time searches."""

from __future__ import annotations

import numpy as np
import pytest

from rocketlin.analysis import classify as cl
from rocketlin.analysis import prepare_loop
from rocketlin.analysis._local import LocalResponse, WindowBatch

from .flexloops import dense_response, flex_loop, random_flex_loop


def _many_mode_loop(n_modes: int = 40, seed: int = 3):
    """A rigid + actuator + low-pass loop with many lightly damped modes 4 % apart."""
    rng = np.random.default_rng(seed)
    freqs = 8.0 * 1.04 ** np.arange(n_modes)
    modes = [(w, rng.uniform(0.003, 0.02), 3.0 * rng.normal(0, 0.5)) for w in freqs]
    return flex_loop(mu_alpha=1.2, mu_c=3.5, kp=1.5, kd=0.7, modes=modes, lowpass=(40.0, 0.7))


def _windows(pl, rng, count):
    lam = pl.poles[pl.poles.imag > 0]
    w0 = np.concatenate([np.abs(lam), np.exp(rng.uniform(np.log(0.05), np.log(500.0), count))])
    half = np.concatenate([np.full(lam.size, 0.04), 10 ** rng.uniform(-6, -0.4, count)])
    return w0 * (1 - half), w0 * (1 + half)


@pytest.mark.parametrize("delay", [0.0, 0.03])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_window_batch_matches_dense_solves(seed, delay, monkeypatch):
    import rocketlin.analysis._local as local

    monkeypatch.setattr(local, "_DIRECT_WORK", 0)  # the windows even for a few points
    A, B, C, D = _many_mode_loop(seed=seed)
    pl = prepare_loop((A, B, C, D), delay=delay)
    assert pl.path == "modal"
    a, b = _windows(pl, np.random.default_rng(seed), 30)
    batch = WindowBatch(pl, a, b)
    assert batch.ok.mean() > 0.9  # the interpolants are really used
    w = np.linspace(a, b, 57, axis=1)
    got = batch(w)
    dense = dense_response(A, B, C, D, w.ravel()).reshape(w.shape) * np.exp(-1j * w * delay)
    direct = pl.response(w.ravel()).reshape(w.shape)
    # the direct residue sum is exact to its rounding, ε·Σ|rᵢ|/|jω − λᵢ|; so is the window
    scale = np.abs(pl.residues)[None, :] / np.abs(1j * w.ravel()[:, None] - pl.poles[None, :])
    scale = scale.sum(axis=1).reshape(w.shape)
    assert np.max(np.abs(got - direct) / scale) < 1e-13
    assert np.max(np.abs(got - dense) / np.abs(dense)) < 1e-9
    # a subset of rows
    rows = np.array([3, 0, 7])
    assert np.array_equal(batch(w[rows], rows), got[rows])


def test_local_response_matches_direct_and_caches_windows():
    A, B, C, D = _many_mode_loop()
    pl = prepare_loop((A, B, C, D), delay=0.01)
    loc = LocalResponse(pl)
    rng = np.random.default_rng(5)
    for a, b in zip(*_windows(pl, rng, 20), strict=True):
        w = np.linspace(a, b, 401)
        got = loc(w)
        scale = np.sum(np.abs(pl.residues)[None, :] / np.abs(1j * w[:, None] - pl.poles), axis=1)
        assert np.max(np.abs(got - pl.response(w)) / scale) < 1e-13
        inner = np.linspace(w[100], w[101], 33)  # a zoom inside the window reuses it
        assert np.max(np.abs(loc(inner) - pl.response(inner)) / np.abs(pl.response(inner))) < 1e-9
    with pytest.raises(Exception, match="finite"):
        loc(np.array([1.0, np.nan] * 40))


def test_window_that_fails_its_check_is_evaluated_directly(monkeypatch):
    import rocketlin.analysis._local as local

    A, B, C, D = _many_mode_loop()
    pl = prepare_loop((A, B, C, D))
    monkeypatch.setattr(local, "_CHECK_TOL", -1.0)  # no interpolant can pass
    a, b = _windows(pl, np.random.default_rng(1), 5)
    batch = WindowBatch(pl, a, b)
    assert not batch.ok.any()
    w = np.linspace(a, b, 9, axis=1)
    assert np.array_equal(batch(w), pl.response(w.ravel()).reshape(w.shape))


@pytest.mark.parametrize("seed", range(6))
def test_batched_searches_equal_the_one_mode_searches(seed):
    """_local_peaks/_valleys/_dominance_edges follow the scalar rules row by row (the scalar
    searches here run on the direct response, so this also checks the windows)."""
    rng = np.random.default_rng(seed)
    loop = _many_mode_loop(seed=seed) if seed % 2 else random_flex_loop(rng, max_modes=8)
    pl = prepare_loop(loop, delay=0.02 * (seed % 3 == 0))

    def resp(w):
        return pl.response(np.asarray(w, dtype=float))

    lam = pl.poles[(pl.poles.imag > 0) & (-pl.poles.real / np.abs(pl.poles) < 0.3)]
    half = np.minimum(np.maximum(8 * np.abs(lam.real / np.abs(lam)), 0.03), 0.3)
    peaks = cl._local_peaks(pl, lam.imag, half)
    for p, w0, h in zip(peaks, lam.imag, half, strict=True):
        ref = cl._local_peak(resp, float(w0), float(h))
        assert (p is None) == (ref is None)
        if p is not None:  # the peak value to rounding; its location to the flatness of a max
            assert p[1] == pytest.approx(ref[1], rel=1e-12)
            assert p[0] == pytest.approx(ref[0], rel=1e-7)
    w = np.sort(np.abs(lam))
    lo, hi = w[:-1], w[1:]
    val = cl._valleys(pl, lo, hi)
    for v, a, b in zip(val, lo, hi, strict=True):
        ref = cl._valley(resp, float(a), float(b))
        assert abs(resp(v)[0]) == pytest.approx(abs(resp(ref)[0]), rel=1e-10)
        assert v == pytest.approx(ref, rel=1e-6)
    assert cl._valleys(pl, np.array([2.0]), np.array([2.0]))[0] == 2.0
    r = np.full(lam.size, 0.3 + 0.1j)
    for limit in (w * 1.5, w / 1.5, w):
        edges = cl._dominance_edges(pl, np.abs(lam) * 0 + lam, r, np.abs(lam), limit)
        for e, lm, w0, lim in zip(edges, lam, np.abs(lam), limit, strict=True):

            def term(x, lm=lm):
                return cl._pair_term(pl, lm, 0.3 + 0.1j, np.asarray(x, dtype=float))

            assert e == pytest.approx(cl._dominance_edge(resp, term, float(w0), float(lim)),
                                      rel=1e-12)  # fmt: skip


def _vacuum_loop(seed: int = 0):
    """θ̈ = μ_c δ (no aero: a Jordan block at s = 0, Schur path) with many lightly damped modes."""
    rng = np.random.default_rng(seed)
    freqs = 8.0 * 1.04 ** np.arange(30)
    modes = [(w, rng.uniform(0.003, 0.02), 3.0 * rng.normal(0, 0.5)) for w in freqs]
    return flex_loop(mu_alpha=0.0, mu_c=3.5, kp=1.5, kd=0.7, modes=modes, lowpass=(40.0, 0.7))


@pytest.mark.parametrize("delay", [0.0, 0.03])
@pytest.mark.parametrize("case", ["forced", "defective"])
def test_window_batch_on_the_schur_path_matches_dense_solves(case, delay):
    """Schur path: near poles' residues from the eigenvectors, the far field sampled by the
    Schur evaluation; rows that pass their check agree with the direct evaluation to its
    rounding, and a window holding the split double integrator is never interpolated."""
    loop = _many_mode_loop(seed=1) if case == "forced" else _vacuum_loop()
    A, B, C, D = loop
    pl = prepare_loop(loop, delay=delay, path="schur" if case == "forced" else "auto")
    assert pl.path == "schur"
    a, b = _windows(pl, np.random.default_rng(4), 30)
    batch = WindowBatch(pl, a, b)
    assert batch.ok.mean() > 0.5  # the interpolants are really used
    w = np.linspace(a, b, 57, axis=1)
    got = batch(w)
    direct = pl.response(w.ravel()).reshape(w.shape)
    dense = dense_response(A, B, C, D, w.ravel()).reshape(w.shape) * np.exp(-1j * w * delay)
    ok = batch.ok
    rel = np.abs(got - direct)[ok] / np.max(np.abs(direct[ok]), axis=1, keepdims=True)
    assert np.max(rel) < 1e-12
    # (the dense reference is meaningless within the split double pole's rounding, ω ≲ 1e-7)
    far = ok & (a > 1e-3)
    assert np.max(np.abs(got - dense)[far] / np.abs(dense[far])) < 1e-9
    assert np.array_equal(got[~ok], direct[~ok])
    if case == "defective":  # windows reaching the double pole at 0: evaluated directly
        near_zero = WindowBatch(pl, np.array([1e-3, 0.05]), np.array([0.2, 1.0]))
        assert not near_zero.ok.any()


def test_few_points_of_a_small_loop_are_summed_directly():
    """Below ``_DIRECT_WORK`` (points × states) the batch and the local response return the
    plain residue sum, bit for bit; above it the windows (equal to rounding)."""
    import rocketlin.analysis._local as local

    A, B, C, D = _many_mode_loop(n_modes=10)
    pl = prepare_loop((A, B, C, D), delay=0.02)
    a, b = _windows(pl, np.random.default_rng(2), 4)
    batch, loc = WindowBatch(pl, a, b), LocalResponse(pl)
    few = np.linspace(a, b, 5, axis=1)
    assert few.size * pl.nstates <= local._DIRECT_WORK
    assert np.array_equal(batch(few), pl.response(few.ravel()).reshape(few.shape))
    assert np.array_equal(loc(few[0]), pl.response(few[0]))
    many = np.linspace(a, b, 801, axis=1)
    assert many.size * pl.nstates > local._DIRECT_WORK and batch.ok.any()
    direct = pl.response(many.ravel()).reshape(many.shape)
    got = batch(many)
    assert not np.array_equal(got[batch.ok], direct[batch.ok])  # the windows were used
    assert np.max(np.abs(got - direct) / np.abs(direct)) < 1e-11


@pytest.mark.parametrize("top", [3.0, 40.0, 900.0])
def test_rigid_reference_is_the_highest_falling_crossing(top):
    """The top-down block scan finds the highest falling 0 dB crossing: |L| = 2 + 1.5·sin(40 ln ω)
    falls through 1 where 40 ln ω = π + asin(2/3) + 2πk (falling branch: cosine negative);
    crossings 17 % apart, several in each block of samples."""

    def resp(w):
        w = np.asarray(w, dtype=float)
        return (2.0 + 1.5 * np.sin(40.0 * np.log(w))) * np.exp(0.3j * w)

    drift = 0.01
    k = np.arange(-200, 200)
    falling = np.exp((np.pi + np.arcsin(2.0 / 3.0) + 2 * np.pi * k) / 40.0)
    expected = falling[(falling > drift) & (falling < top)].max()
    assert cl._rigid_reference(resp, drift, top) == pytest.approx(expected, rel=1e-12)
    assert cl._rigid_reference(lambda w: 0.5 * np.ones(np.size(w)), drift, top) is None


def test_rigid_reference_crossing_between_two_blocks():
    """A single falling crossing between the samples where the first block (the top 150 of
    3000) ends and the next begins is still found (the blocks overlap by one sample)."""
    drift, top = 0.01, 20.0
    w = np.geomspace(drift, top, 3000)
    wc = np.sqrt(w[2849] * w[2850])

    def resp(x):
        return np.where(np.asarray(x, dtype=float) < wc, 2.0, 0.5) + 0j

    assert cl._rigid_reference(resp, drift, top) == pytest.approx(wc, rel=1e-12)
