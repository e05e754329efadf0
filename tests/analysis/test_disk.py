"""Disk margins against closed forms and python-control's disk_margins."""

import control
import numpy as np
import pytest

from rocketlin.analysis import disk_from_alpha, disk_margin, frequency_grid, prepare_loop

from .flexloops import flex_loop, random_flex_loop


def test_integrator_loop_closed_form():
    # L = k/s: S − T = (s − k)/(s + k) is all-pass, |S − T| = 1 ⇒ α = 2, γ ∈ (0, ∞), 90°
    dm = disk_margin(control.tf([3.0], [1.0, 0.0]))
    assert dm.alpha == pytest.approx(2.0, rel=1e-9)
    assert dm.gain_margin_db > 100 and dm.phase_margin_deg == pytest.approx(90.0)


def test_balanced_disk_formulas():
    # σ = 0: γ_max = (2 + α)/(2 − α), disk phase margin 2·atan(α/2) (Seiler et al. 2020)
    for alpha in (0.3, 0.8, 1.5):
        gm, (gmin, gmax), pm = disk_from_alpha(alpha, 0.0)
        assert gmax == pytest.approx((2 + alpha) / (2 - alpha))
        assert gmin == pytest.approx(1 / gmax)
        assert gm == pytest.approx(20 * np.log10(gmax))
        assert pm == pytest.approx(np.degrees(2 * np.arctan(alpha / 2)))


def test_t_based_disk_by_geometry():
    """σ = −1: the disk is centred on 1 with radius α, so it meets the unit circle where
    |e^{jθ} − 1| = 2·sin(θ/2) = α; a disk of size 0 tolerates no phase, one of radius ≥ 2 holds
    the whole circle (every phase)."""
    for alpha, pm_true in ((0.0, 0.0), (0.5, 2 * np.degrees(np.arcsin(0.25))),
                           (1.5, 2 * np.degrees(np.arcsin(0.75))), (2.5, 180.0)):  # fmt: skip
        gm, (gmin, gmax), pm = disk_from_alpha(alpha, -1.0)
        assert (gmin, gmax) == pytest.approx((1 - alpha, 1 + alpha))
        assert pm == pytest.approx(pm_true, abs=1e-9)
    gm, (gmin, gmax), pm = disk_from_alpha(0.0, 0.0)
    assert (gm, gmin, gmax, pm) == (0.0, 1.0, 1.0, 0.0)


@pytest.mark.parametrize("skew", [0.0, 1.0, -1.0, 0.4])
@pytest.mark.parametrize("seed", range(4))
def test_matches_python_control_on_small_stable_loops(seed, skew):
    rng = np.random.default_rng(300 + seed)
    while True:  # draw until stable (disk margins assume a stable closed loop)
        A, B, C, D = random_flex_loop(rng, max_modes=2)
        if np.all(np.linalg.eigvals(A - B @ C).real < 0):
            break
    ours = disk_margin((A, B, C, D), skew=skew)
    assert ours.certified
    # python-control evaluates on a grid: give it a very fine pole-aware grid around our peak too
    w = frequency_grid(prepare_loop((A, B, C, D)), points_per_decade=400,
                       cluster_offsets=np.linspace(0, 40, 401), extra=[ours.frequency])  # fmt: skip
    w = w[np.isfinite(w)]
    dm, dgm, dpm = control.disk_margins(control.ss(A, B, C, D), w, skew=skew)
    assert ours.alpha <= dm * (1 + 1e-9)  # the supremum is at least the grid maximum
    assert ours.alpha == pytest.approx(dm, rel=1e-6)
    assert ours.gain_margin_db == pytest.approx(dgm, rel=1e-5)
    assert ours.phase_margin_deg == pytest.approx(dpm, rel=1e-5)


def test_narrow_peak_between_grid_points_is_found():
    # lightly damped mode close to instability: S peaks sharply near the mode
    loop = flex_loop(mu_alpha=1.0, mu_c=2.0, kp=1.5, kd=0.8, actuator=None,
                     modes=[(23.1, 0.002, 0.9)])  # fmt: skip
    ours = disk_margin(loop)
    coarse = np.logspace(-2, 3, 2000)
    dm_coarse, _, _ = control.disk_margins(control.ss(*loop), coarse)
    assert ours.alpha < dm_coarse  # the coarse grid overestimates the margin
    lv = prepare_loop(loop).response([ours.frequency])[0]
    assert 1 / abs(1 / (1 + lv) - 0.5) == pytest.approx(ours.alpha, rel=1e-12)


def test_discrete_loop_matches_python_control():
    rng = np.random.default_rng(3)
    checked = 0
    while checked < 2:
        A, B, C, D = random_flex_loop(rng, max_modes=2)
        dsys = control.c2d(control.ss(A, B, C, D), 0.01)
        Acl = np.asarray(dsys.A) - np.asarray(dsys.B) @ np.asarray(dsys.C)
        if np.any(np.abs(np.linalg.eigvals(Acl)) > 1):
            continue
        checked += 1
        ours = disk_margin(dsys)
        w = frequency_grid(prepare_loop(dsys), points_per_decade=400,
                           cluster_offsets=np.linspace(0, 40, 401), extra=[ours.frequency])  # fmt: skip
        dm, _, _ = control.disk_margins(dsys, w)
        assert ours.certified
        assert ours.alpha == pytest.approx(dm, rel=1e-9)


@pytest.mark.parametrize("path", ["schur", "modal"])
def test_the_highest_of_several_sensitivity_peaks_is_refined(path):
    """L = 3/((s + 1)(s + 1.5)) + a lightly damped bending term at 50 rad/s (ζ = 0.01) whose lobe swings
    towards −1: |S − 1/2| has a low-frequency local maximum and its highest peak at the lobe.
    α is 1/max|S − 1/2| from a dense numpy sweep of L written here, refined by a bounded
    scalar search (not rocketlin's), to 1e-9: the Schur path refines the scan's highest local
    maxima, the modal path's branch and bound ends with a polish of its best cell."""
    from scipy.optimize import minimize_scalar

    zeta, w0 = 0.01, 50.0
    p = complex(-zeta * w0, w0 * np.sqrt(1 - zeta**2))
    r = 0.6 * np.exp(1j * np.radians(100.0))

    def loop(w):
        s = 1j * np.asarray(w, dtype=float)
        return 3 / ((s + 1) * (s + 1.5)) + r / (s - p) + np.conj(r) / (s - np.conj(p))

    def f(w):
        return np.abs(1 / (1 + loop(w)) - 0.5)

    w = np.concatenate([np.linspace(1e-3, 45.0, 200001), np.linspace(45.0, 60.0, 400001)])
    v = f(w)
    k = int(np.argmax(v))
    res = minimize_scalar(lambda x: -f(x), bounds=(w[k - 1], w[k + 1]), method="bounded",
                          options={"xatol": 1e-13})  # fmt: skip
    peak = max(-res.fun, v[k])
    low = v[w < 5.0]
    assert 40 < w[k] < 60 and low.max() > low[0] and low.max() < 0.9 * peak  # two peaks
    a_r = np.array([[-1.0, 0.0], [1.0, -1.5]])
    a_m = np.array([[p.real, p.imag], [-p.imag, p.real]])
    a = np.block([[a_r, np.zeros((2, 2))], [np.zeros((2, 2)), a_m]])
    b = np.array([[1.0], [0.0], [1.0], [0.0]])
    c = np.array([[0.0, 3.0, 2 * r.real, 2 * r.imag]])
    pl = prepare_loop(control.ss(a, b, c, 0.0), path=path)
    np.testing.assert_allclose(pl.response(np.array([1.0, 50.0])), loop([1.0, 50.0]), rtol=1e-12)
    dm = disk_margin(pl)
    assert dm.alpha == pytest.approx(1 / peak, rel=1e-12)
    assert dm.frequency == pytest.approx(res.x, rel=1e-6)


def test_disk_from_scan_defaults_to_the_balanced_disk():
    """Without a skew the disk is the balanced one (σ = 0): α = 1/max|S − 1/2|, the same as
    disk_margin's default, and different from the S-based disk (σ = 1: α = 1/max|S|)."""
    from rocketlin.analysis.crossings import crossings_and_scan
    from rocketlin.analysis.disk import disk_from_scan

    pl = prepare_loop(control.tf([4.0], [1.0, 3.0, 3.0, 1.0]))
    _, scan = crossings_and_scan(pl, nyquist=False)
    balanced = disk_from_scan(pl, scan)
    assert balanced.skew == 0.0
    assert balanced.alpha == pytest.approx(disk_margin(pl, skew=0.0).alpha, rel=1e-12)
    assert abs(balanced.alpha - disk_from_scan(pl, scan, skew=1.0).alpha) > 1e-3


def test_unit_static_loop_has_an_unbounded_disk():
    """L ≡ 1: S − T = (1 − L)/(1 + L) ≡ 0, so α = 2/‖S − T‖∞ is unbounded."""
    dm = disk_margin(control.tf([1.0], [1.0]))
    assert dm.alpha == np.inf and dm.gain_margin_db == np.inf
