"""All crossings: analytic PD case, python-control agreement, narrow pairs, ω = 0, poles on jω."""

import warnings

import control
import numpy as np
import pytest
from scipy.optimize import brentq

from rocketlin import AnalysisError, LinearSystem
from rocketlin.analysis import find_crossings, frequency_grid, prepare_loop

from .flexloops import brute_force_crossings, flex_loop, random_flex_loop


def pd_loop(mu_a, mu_c):
    """docs/theory/design.md: K_P = 2μ_α/μ_c, K_D = √μ_α/μ_c on θ̈ = μ_α θ + μ_c δ."""
    return flex_loop(mu_alpha=mu_a, mu_c=mu_c, kp=2 * mu_a / mu_c, kd=np.sqrt(mu_a) / mu_c,
                     actuator=None)  # fmt: skip


# Closed form: |L(jω)| = 1 ⇔ x² + x − 3 = 0 with x = ω²/μ_α; PM = atan(√x / 2); L(0) = −2.
X_GC = (np.sqrt(13.0) - 1.0) / 2.0
PM_EXACT = np.degrees(np.arctan(np.sqrt(X_GC) / 2.0))
GM_EXACT = -20.0 * np.log10(2.0)


@pytest.mark.parametrize("mu_a, mu_c", [(0.5, 1.0), (2.0, 3.0), (9.0, 0.7), (30.0, 12.0)])
@pytest.mark.parametrize("method", ["certified", "pencil", "sampled"])
def test_analytic_pd_margins(mu_a, mu_c, method):
    cr = find_crossings(pd_loop(mu_a, mu_c), method=method)
    assert len(cr.gain) == 1 and len(cr.phase) == 1
    g, p = cr.gain[0], cr.phase[0]
    assert p.frequency == 0.0
    assert p.margin == pytest.approx(GM_EXACT, abs=1e-12)  # 6.02 dB of gain reduction
    assert abs(p.margin) == pytest.approx(6.02, abs=5e-3)
    assert g.frequency == pytest.approx(np.sqrt(X_GC * mu_a), rel=1e-10)
    assert g.frequency / np.sqrt(mu_a) == pytest.approx(1.1414, abs=1e-4)
    assert g.margin == pytest.approx(PM_EXACT, abs=1e-9)
    assert g.margin == pytest.approx(29.71, abs=5e-3)
    assert g.magnitude_db == pytest.approx(0.0, abs=1e-9)
    assert g.direction == -1
    assert cr.certified == (method != "sampled")


def _pc_crossings(A, B, C, D, *, dt=None, floor=1e-6):
    sys = control.ss(A, B, C, D, dt=0 if dt is None else dt)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        _, _, _, wpc, wgc, _ = control.stability_margins(sys, returnall=True)
    pl = prepare_loop((A, B, C, D), dt=dt)
    wpc = np.asarray(wpc, dtype=float)
    if wpc.size:
        wpc = wpc[np.abs(pl.response(wpc)) >= floor]
    return np.sort(np.asarray(wgc, dtype=float)), np.sort(wpc)


@pytest.mark.parametrize("seed", range(12))
def test_agrees_with_python_control_on_small_loops(seed):
    rng = np.random.default_rng(100 + seed)
    A, B, C, D = random_flex_loop(rng, max_modes=3)
    assert A.shape[0] < 30
    wgc, wpc = _pc_crossings(A, B, C, D)
    cr = find_crossings((A, B, C, D), phase_floor=1e-6)
    np.testing.assert_allclose(cr.gain_frequencies, wgc, rtol=1e-7)
    np.testing.assert_allclose(cr.phase_frequencies, wpc, rtol=1e-7)


def test_discrete_loops_match_dense_brute_force_and_python_control():
    rng = np.random.default_rng(7)
    dt = 0.005
    for _ in range(4):
        A, B, C, D = random_flex_loop(rng, max_modes=2)
        dsys = control.c2d(control.ss(A, B, C, D), dt)
        Ad, Bd, Cd, Dd = (np.asarray(m) for m in (dsys.A, dsys.B, dsys.C, dsys.D))
        cr = find_crossings(dsys, phase_floor=1e-6)
        assert cr.method == "certified" and cr.certified
        grid = frequency_grid(prepare_loop(dsys), points_per_decade=400,
                              cluster_offsets=np.linspace(0, 40, 161))  # fmt: skip
        wg, wp = brute_force_crossings(Ad, Bd, Cd, Dd, dt=dt, omega=grid, floor=1e-6)
        np.testing.assert_allclose(cr.gain_frequencies, wg, rtol=1e-10)
        np.testing.assert_allclose(cr.phase_frequencies[1:], wp, rtol=1e-10)  # [0] is ω = 0
        # python-control goes through z-polynomials: same crossings, to its lower accuracy
        wgc, wpc = _pc_crossings(Ad, Bd, Cd, Dd, dt=dt)
        np.testing.assert_allclose(cr.gain_frequencies, wgc, rtol=1e-4)


@pytest.mark.parametrize("seed", range(10))
def test_certified_scan_and_pencil_agree(seed):
    rng = np.random.default_rng(200 + seed)
    loop = random_flex_loop(rng, max_modes=6)
    a = find_crossings(loop, method="certified")
    b = find_crossings(loop, method="pencil")
    assert a.certified
    np.testing.assert_allclose(a.gain_frequencies, b.gain_frequencies, rtol=1e-10)
    np.testing.assert_allclose(a.phase_frequencies, b.phase_frequencies, rtol=1e-10)


def narrow_pair_loop():
    """PD + one bending mode whose peak barely exceeds 0 dB: two gain crossovers ≈0.1 % apart."""
    wb, zb = 23.1, 0.005
    base = dict(mu_alpha=1.0, mu_c=2.0, kp=1.5, kd=0.8, actuator=None)
    pl0 = prepare_loop(flex_loop(**base, modes=[(wb, zb, 1.0)]))
    # scale the modal gain so that the peak of |L| is 1.005 (construction, not an expected value)
    g = brentq(lambda g: _peak(flex_loop(**base, modes=[(wb, zb, g)]), wb) - 1.005, 0.1, 500.0)
    del pl0
    return flex_loop(**base, modes=[(wb, zb, g)]), wb


def _peak(loop, wb):
    w = np.linspace(wb * 0.98, wb * 1.02, 4001)
    return np.abs(LinearSystem.from_arrays(*loop).frequency_response(w)[:, 0, 0]).max()


def test_narrow_pair_near_bending_mode_is_found_and_a_2000_point_grid_misses_it():
    loop, wb = narrow_pair_loop()
    sys = LinearSystem.from_arrays(*loop)

    def gain_minus_one(w):
        return abs(sys.frequency_response(np.array([w]))[0, 0, 0]) - 1.0

    # independent reference: dense solves on a fine local grid, then brentq
    w = np.linspace(wb * 0.99, wb * 1.01, 20001)
    f = np.abs(sys.frequency_response(w)[:, 0, 0]) - 1.0
    idx = np.flatnonzero(np.sign(f[:-1]) != np.sign(f[1:]))
    ref = np.array([brentq(gain_minus_one, w[i], w[i + 1], xtol=1e-14, rtol=1e-15) for i in idx])
    assert ref.size == 2
    sep = (ref[1] - ref[0]) / ref[0]
    assert 5e-4 < sep < 2e-3  # the pair is about 0.1 % apart
    for method in ("certified", "pencil", "sampled"):
        cr = find_crossings(loop, method=method)
        near = cr.gain_frequencies[np.abs(cr.gain_frequencies - wb) < 0.01 * wb]
        np.testing.assert_allclose(near, ref, rtol=1e-10)
    # a plain 2000-point log grid over 5 decades sees no sign change there
    grid = np.logspace(-2, 3, 2000)
    fg = np.abs(sys.frequency_response(grid)[:, 0, 0]) - 1.0
    band = (grid > wb * 0.9) & (grid < wb * 1.1)
    assert np.all(np.sign(fg[band][:-1]) == np.sign(fg[band][1:]))


def test_integrator_is_reported_and_excluded():
    # PI-like loop L = k(s + a)/(s (s + b)): pole at s = 0, one gain crossover
    k, a, b = 4.0, 0.5, 2.0
    sys = control.tf([k, k * a], [1, b, 0])
    cr = find_crossings(sys)
    assert list(cr.axis_poles) == [0.0]
    assert cr.certified
    # |L(jω)| = 1 ⇔ ω⁴ + (b² − k²) ω² − k² a² = 0
    q = np.roots([1, b * b - k * k, -((k * a) ** 2)])
    w_ref = np.sqrt(q[q > 0].real)
    np.testing.assert_allclose(cr.gain_frequencies, w_ref, rtol=1e-10)
    assert len(cr.phase) == 0


def test_undamped_mode_on_the_axis_is_excluded():
    # PD on a pure oscillator θ̈ = −4θ + δ: poles at ±2j, L = (k_p + k_d s)/(s² + 4)
    kp, kd = 1.0, 0.5
    A, B = np.array([[0, 1], [-4.0, 0]]), np.array([[0], [1.0]])
    cr = find_crossings((A, B, np.array([[kp, kd]]), 0))
    np.testing.assert_allclose(cr.axis_poles, [2.0])
    assert cr.certified
    # |L| = 1 ⇔ (4 − ω²)² = k_p² + k_d² ω²
    q = np.roots([1, -8 - kd**2, 16 - kp**2])
    np.testing.assert_allclose(cr.gain_frequencies, np.sort(np.sqrt(q.real)), rtol=1e-10)
    # L = (k_p + j k_d ω)/(4 − ω²) is never real negative for ω > 0: only ω = 0 could be, and is not
    assert cr.phase == ()


def test_loop_real_on_the_whole_axis_terminates():
    # P control of an undamped oscillator: L(jω) = 1/(4 − ω²) is real for every ω (degenerate)
    A, B, C = np.array([[0, 1], [-4.0, 0]]), np.array([[0], [1.0]]), np.array([[1.0, 0]])
    cr = find_crossings((A, B, C, 0))
    np.testing.assert_allclose(cr.gain_frequencies, np.sqrt([3.0, 5.0]), rtol=1e-10)
    assert not cr.certified


def test_double_integrator_uses_pencil_and_matches_analytic():
    # θ̈ = μ_c δ, PD: L = μ_c (K_P + K_D s)/s²; |L| = 1 ⇔ ω⁴ − μ_c²K_D²ω² − μ_c²K_P² = 0
    mu_c, kp, kd = 2.0, 1.0, 0.8
    cr = find_crossings(flex_loop(mu_alpha=0.0, mu_c=mu_c, kp=kp, kd=kd, actuator=None))
    assert cr.method == "pencil"
    w2 = (mu_c**2 * kd**2 + np.sqrt(mu_c**4 * kd**4 + 4 * mu_c**2 * kp**2)) / 2
    np.testing.assert_allclose(cr.gain_frequencies, [np.sqrt(w2)], rtol=1e-10)
    pm = np.degrees(np.arctan2(kd * np.sqrt(w2), kp))
    assert cr.gain[0].margin == pytest.approx(pm, abs=1e-8)


def test_delay_moves_phase_not_gain_crossovers():
    loop = random_flex_loop(np.random.default_rng(3))
    tau = 0.02
    a = find_crossings(loop)
    b = find_crossings(loop, delay=tau)
    assert b.method == "certified" and b.certified
    np.testing.assert_allclose(a.gain_frequencies, b.gain_frequencies, rtol=1e-10)
    dpm = np.array([x.margin - y.margin for x, y in zip(a.gain, b.gain, strict=True)])
    expected = np.degrees(a.gain_frequencies * tau)
    np.testing.assert_allclose((dpm - expected + 180) % 360 - 180, 0, atol=1e-7)
    for c in b.phase:  # every listed phase crossover really has L real negative
        lv = prepare_loop(loop, delay=tau).response([c.frequency])[0]
        assert lv.real < 0 and abs(lv.imag) < 1e-9 * abs(lv)


def test_no_crossing_gives_empty_result():
    cr = find_crossings(control.tf([0.5], [1, 1]))
    assert cr.gain == () and cr.phase == () and cr.all == ()
    assert cr.certified
    assert cr.to_dict()["gain"] == []


def test_bad_grid_and_options():
    loop = pd_loop(1.0, 1.0)
    with pytest.raises(AnalysisError, match="omega"):
        find_crossings(loop, omega=[])
    with pytest.raises(AnalysisError, match="omega"):
        find_crossings(loop, omega=[np.nan, 1.0])
    with pytest.raises(AnalysisError, match="method"):
        find_crossings(loop, method="bisect")
    with pytest.raises(AnalysisError, match="delay-free"):
        find_crossings(loop, delay=0.1, method="pencil")
    with pytest.raises(TypeError):
        find_crossings(loop, 0.1)  # options are keyword-only
    cr = find_crossings(loop, omega=np.geomspace(0.1, 10, 7))  # a user grid is accepted
    assert len(cr.gain) == 1


def test_crossing_records_are_consistent():
    loop = random_flex_loop(np.random.default_rng(21), max_modes=6)
    pl = prepare_loop(loop)
    cr = find_crossings(pl)
    for c in cr.gain:
        lv = pl.response([c.frequency])[0]
        assert abs(abs(lv) - 1) < 1e-10
        assert -180 < c.margin <= 180
        assert c.margin == pytest.approx((180 + np.degrees(np.angle(lv)) + 180) % 360 - 180)
    for c in cr.phase:
        lv = pl.response([c.frequency])[0]
        assert lv.real < 0 and abs(lv.imag) <= 1e-9 * abs(lv)
        assert c.margin == pytest.approx(-20 * np.log10(abs(lv)))


def test_defective_loop_with_delay_uses_the_sampled_scan():
    # θ̈ = μ_c δ (Jordan block at 0) with a delay: no residue form and no pencil
    mu_c, kp, kd, tau = 2.0, 1.0, 0.8, 0.05
    loop = flex_loop(mu_alpha=0.0, mu_c=mu_c, kp=kp, kd=kd, actuator=None)
    cr = find_crossings(loop, delay=tau)
    assert cr.method == "sampled" and not cr.certified
    w2 = (mu_c**2 * kd**2 + np.sqrt(mu_c**4 * kd**4 + 4 * mu_c**2 * kp**2)) / 2
    np.testing.assert_allclose(cr.gain_frequencies, [np.sqrt(w2)], rtol=1e-10)
    pm = np.degrees(np.arctan2(kd * np.sqrt(w2), kp) - np.sqrt(w2) * tau)
    assert cr.gain[0].margin == pytest.approx(pm, abs=1e-8)
    for c in cr.phase:  # L(jω) = μ_c (k_p + j k_d ω) e^{−jωτ} / (−ω²) real negative there
        lv = prepare_loop(loop, delay=tau).response([c.frequency])[0]
        assert lv.real < 0 and abs(lv.imag) < 1e-9 * abs(lv)
    # the first phase crossover: arctan(k_d ω/k_p) = ωτ (mod π)
    w1 = brentq(lambda w: np.arctan2(kd * w, kp) - w * tau, 1.0, np.pi / tau)
    assert cr.phase[0].frequency == pytest.approx(w1, rel=1e-10)
