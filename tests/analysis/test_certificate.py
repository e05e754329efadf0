"""Stability certificate: Nyquist count against independent closed-loop eigenvalues."""

import control
import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from rocketlin import AnalysisError
from rocketlin.analysis import nyquist_certificate, prepare_loop
from rocketlin.analysis.certificate import certify, closed_loop_matrix
from rocketlin.analysis.crossings import crossings_and_scan

from .flexloops import closed_loop_unstable_count, flex_loop, random_flex_loop


def test_aero_unstable_pd_loop_is_stable_with_one_counterclockwise_encirclement():
    mu_a, mu_c = 2.0, 3.0
    cert = nyquist_certificate(flex_loop(mu_alpha=mu_a, mu_c=mu_c, kp=2 * mu_a / mu_c,
                                         kd=np.sqrt(mu_a) / mu_c, actuator=None))  # fmt: skip
    assert cert.open_loop_unstable == 1  # the pole at +√μ_α
    assert cert.encirclements == -1 and cert.winding == pytest.approx(-1.0, abs=1e-9)
    assert cert.nyquist_unstable == 0 == cert.eigen_unstable
    assert cert.stable and cert.certified
    # closed loop s² + √μ_α s + μ_α (docs/theory/design.md)
    np.testing.assert_allclose(np.sort_complex(cert.closed_loop_poles),
                               np.sort_complex(np.roots([1, np.sqrt(mu_a), mu_a])), rtol=1e-10)  # fmt: skip


def test_closed_loop_unstable_case_is_reported_unstable():
    mu_a, mu_c = 2.0, 3.0
    # K_P below μ_α/μ_c: the aero instability is not overcome
    cert = nyquist_certificate(flex_loop(mu_alpha=mu_a, mu_c=mu_c, kp=0.5 * mu_a / mu_c, kd=0.5,
                                         actuator=None))  # fmt: skip
    assert not cert.stable
    assert cert.eigen_unstable == cert.nyquist_unstable == 1
    assert cert.encirclements == 0


def test_certificate_agrees_with_eigenvalues_on_200_random_flexible_loops():
    rng = np.random.default_rng(2024)
    stable = unstable = 0
    for _ in range(200):
        A, B, C, D = random_flex_loop(rng)
        z_ref = closed_loop_unstable_count(A, B, C, D)
        cert = nyquist_certificate((A, B, C, D))
        assert cert.certified
        assert cert.nyquist_unstable == z_ref == cert.eigen_unstable
        assert cert.stable == (z_ref == 0)
        stable += cert.stable
        unstable += not cert.stable
    assert stable > 40 and unstable > 20  # both kinds were exercised


def test_certificate_agrees_on_random_discrete_loops():
    rng = np.random.default_rng(99)
    seen = set()
    for _ in range(30):
        A, B, C, D = random_flex_loop(rng, max_modes=3)
        dt = rng.choice([0.002, 0.01, 0.02])
        dsys = control.c2d(control.ss(A, B, C, D), dt)
        Ad, Bd, Cd, Dd = (np.asarray(m) for m in (dsys.A, dsys.B, dsys.C, dsys.D))
        z_ref = closed_loop_unstable_count(Ad, Bd, Cd, Dd, dt=dt)
        cert = nyquist_certificate(dsys)
        assert cert.nyquist_unstable == z_ref == cert.eigen_unstable
        seen.add(cert.stable)
    assert seen == {True, False}


def test_discrete_delay_is_a_shift_register():
    A, B, C, D = flex_loop(mu_alpha=1.0, mu_c=2.0, kp=1.5, kd=0.9)
    dt, k = 0.01, 3
    dsys = control.c2d(control.ss(A, B, C, D), dt)
    # reference: the same loop with k explicit unit delays z⁻¹ in series
    delay = control.ss(np.eye(k, k, -1), np.eye(k, 1), np.eye(1, k, k - 1), 0, dt)
    ref = control.series(delay, dsys)
    Ar, Br, Cr, Dr = (np.asarray(m) for m in (ref.A, ref.B, ref.C, ref.D))
    cert = nyquist_certificate(dsys, delay=k * dt)
    assert cert.nyquist_unstable == closed_loop_unstable_count(Ar, Br, Cr, Dr, dt=dt)
    assert cert.closed_loop_poles.size == A.shape[0] + k
    # the poles themselves, not only their count: eigenvalues of the explicit series closed loop
    ref_poles = np.linalg.eigvals(Ar - Br @ Cr / (1.0 + Dr[0, 0]))
    cost = np.abs(cert.closed_loop_poles[:, None] - ref_poles[None, :])
    i, j = linear_sum_assignment(cost)
    assert cost[i, j].max() <= 1e-9


def test_a_rounding_residue_delay_of_a_discrete_loop_is_no_delay():
    """A delay of 0.1 + 0.2 − 0.3 s (5.6e-17 s, floating-point residue) on a loop sampled at
    10 ms is a whole number of samples, zero: the certificate is the delay-free one (same poles,
    no Padé states; a continuous Padé cascade must never enter a discrete loop)."""
    A, B, C, D = flex_loop(mu_alpha=1.0, mu_c=2.0, kp=1.5, kd=0.9)
    dsys = control.c2d(control.ss(A, B, C, D), 0.01)
    residue = 0.1 + 0.2 - 0.3
    assert 0 < residue < 1e-16
    cert = nyquist_certificate(dsys, delay=residue)
    plain = nyquist_certificate(dsys)
    assert cert.pade_order == 0 and cert.closed_loop_poles.size == A.shape[0]
    np.testing.assert_array_equal(cert.closed_loop_poles, plain.closed_loop_poles)
    assert cert.stable == plain.stable and cert.eigen_unstable == plain.eigen_unstable


def test_open_loop_integrator_is_indented():
    # L = k(s + a)/(s(s + b)) with positive gains: stable closed loop s² + (b + k)s + ka
    cert = nyquist_certificate(control.tf([4.0, 2.0], [1.0, 2.0, 0.0]))
    assert cert.stable and cert.open_loop_unstable == 0 and cert.encirclements == 0


def test_double_integrator_defective_loop():
    cert = nyquist_certificate(flex_loop(mu_alpha=0.0, mu_c=2.0, kp=1.0, kd=0.8, actuator=None))
    assert cert.stable and not cert.certified  # Schur path: sampled, not proven
    cert = nyquist_certificate(flex_loop(mu_alpha=0.0, mu_c=2.0, kp=-1.0, kd=0.8, actuator=None))
    assert not cert.stable and cert.eigen_unstable == 1


@pytest.mark.parametrize("tau", [0.01, 0.08])
def test_delay_certificate_uses_pade_and_agrees(tau):
    rng = np.random.default_rng(int(tau * 1000))
    for _ in range(10):
        loop = random_flex_loop(rng, max_modes=3)
        cert = nyquist_certificate(loop, delay=tau)  # raises if the two counts disagree
        assert cert.pade_order > 0
        assert cert.closed_loop_poles.size == loop[0].shape[0] + cert.pade_order


def test_disagreement_raises():
    loop = random_flex_loop(np.random.default_rng(5))
    pl = prepare_loop(loop)
    crossings, scan = crossings_and_scan(pl)
    forged = type(scan)(**{**scan.__dict__, "winding_half": scan.winding_half + 2 * np.pi})
    with pytest.raises(AnalysisError, match="disagrees"):
        certify(pl, crossings, forged)


def test_a_too_coarse_pade_is_tightened_before_a_disagreement_is_declared():
    """L = k·ω_n²/(s² + 2ζω_n s + ω_n²)·e^{−s}, ω_n = 20 rad/s: the mode lobe near ωτ = 20 needs
    many Padé sections. With a 60° tolerance the first cascade miscounts; the certificate tightens
    the tolerance and agrees with the count at the default tolerance (2 unstable poles)."""
    wn, z, k = 20.0, 0.02, 0.05
    loop = ([[0.0, 1.0], [-(wn**2), -2 * z * wn]], [[0.0], [1.0]], [[k * wn**2, 0.0]], [[0.0]])
    reference = nyquist_certificate(loop, delay=1.0)
    coarse = nyquist_certificate(loop, delay=1.0, pade_tol_deg=60.0)
    assert reference.eigen_unstable == reference.nyquist_unstable == 2
    assert (coarse.eigen_unstable, coarse.nyquist_unstable, coarse.stable) == (2, 2, False)
    # the first tightening (tenfold, to 6°) suffices: the smallest cascade within 6° at the top
    # crossover (hand-written [4/4] phase, analytic crossover)
    assert "Padé tolerance tightened to 6° for the eigenvalue count" in coarse.notes
    _, w_top = _second_order(wn, z, k)
    assert coarse.pade_order == 4 * _sections(1.0, w_top, 6.0)


def test_a_slow_closed_loop_pole_beside_a_fast_one_is_stable_not_marginal():
    """Hand-placed closed loop: D = (s + 1)(s + 2), N = p_cl − D with p_cl = (s + 1e-6)(s + 1e3),
    so 1 + N/D = p_cl/D has its roots at −1e-6 and −1e3 rad/s. −1e-6 is far from the boundary
    relative to its own size (the band is 1e-8 × max(|λ|, 1e-3 max|λ|) = 1e-8 rad/s): stable,
    nothing marginal. A band scaled with the largest pole (1e-8 × 1e3 = 1e-5) would call it
    marginal."""
    a, b = 1e-6, 1e3
    p_cl = np.array([1.0, a + b, a * b])
    den = np.array([1.0, 3.0, 2.0])
    num = p_cl - den
    cert = nyquist_certificate(control.tf(num[1:], den))
    assert cert.marginal == 0 and cert.eigen_unstable == 0 and cert.stable
    np.testing.assert_allclose(np.sort(cert.closed_loop_poles.real), [-b, -a], rtol=1e-6)


def test_a_closed_loop_pole_pair_within_the_relative_band_is_on_the_boundary():
    """p_cl = s² + 2e-7 s + 1e4 (a pair at −1e-7 ± j100 rad/s, ζ = 1e-9) from D = (s + 1)(s + 2)
    and N = p_cl − D: |Re λ| = 1e-7 lies inside the documented band 1e-8·|λ| = 1e-6, so the
    pair is on the stability boundary and the loop is not certified stable."""
    p_cl = np.array([1.0, 2e-7, 1e4])
    den = np.array([1.0, 3.0, 2.0])
    cert = nyquist_certificate(control.tf((p_cl - den)[1:], den))
    assert cert.marginal == 2 and not cert.stable
    np.testing.assert_allclose(np.sort(np.abs(cert.closed_loop_poles.imag)), [100.0, 100.0],
                               rtol=1e-9)  # fmt: skip


# [4/4] Padé denominator of e^{−x} from Padé's formula, evaluated by hand:
# D(x) = 1 + x/2 + 3x²/28 + x³/84 + x⁴/1680 (highest power first below); N(x) = D(−x).
_D44 = np.array([1 / 1680, 1 / 84, 3 / 28, 1 / 2, 1.0])


def _section_phase_error(y):
    """|phase error| (rad) of one section D(−jy)/D(jy) against e^{−jy}: |2·arg D(jy) − y|, with
    arg D(jy) = Σᵢ arg((jy − rᵢ)/(−rᵢ)) over D's roots rᵢ (all in the left half plane, so each
    factor stays in the right half plane and its angle needs no unwrapping)."""
    r = np.roots(_D44)
    assert np.all(r.real < 0)
    return abs(2.0 * float(np.sum(np.angle((1j * y - r) / -r))) - y)


def _sections(tau, omega_top, tol_deg):
    """Smallest number q of [4/4] sections whose phase error q·e(ω_top·τ/q) is within tol_deg."""
    q = 1
    while q * _section_phase_error(omega_top * tau / q) > np.radians(tol_deg):
        q += 1
    # the rule must not sit on a knife edge for the comparison to mean something
    assert abs(q * _section_phase_error(omega_top * tau / q) / np.radians(tol_deg) - 1) > 0.01
    return q


def _second_order(wn, zeta, k):
    """L = k·ω_n²/(s² + 2ζω_n s + ω_n²) and its highest gain crossover, from |L(jω)| = 1:
    u² + (4ζ² − 2)ω_n² u + (1 − k²)ω_n⁴ = 0 in u = ω², the larger root."""
    loop = ([[0.0, 1.0], [-(wn**2), -2 * zeta * wn]], [[0.0], [1.0]], [[k * wn**2, 0.0]], [[0.0]])
    u = np.roots([1.0, (4 * zeta**2 - 2) * wn**2, (1 - k**2) * wn**4])
    return loop, float(np.sqrt(np.max(u.real)))


def _brute_force_unstable(wn, zeta, k, tau, wmax=400.0, n=800_001):
    """Z = N + P of L(s)·e^{−sτ} for the stable second-order L above (P = 0): clockwise turns of
    1 + L(jω)e^{−jωτ} about 0, twice those of the upper half (mirror image), ω from 0 to wmax on
    a dense grid (|L| < 1e-3 beyond, so the rest of the contour adds no turn)."""
    s = 1j * np.linspace(0.0, wmax, n)
    f = 1.0 + k * wn**2 / (s**2 + 2 * zeta * wn * s + wn**2) * np.exp(-s * tau)
    assert np.min(np.abs(f)) > 1e-3 and k * wn**2 / wmax**2 < 1e-3
    turns = np.unwrap(np.angle(f))
    return int(np.round(-2.0 * (turns[-1] - turns[0]) / (2 * np.pi)))


def test_a_delay_loop_without_gain_crossover_gets_one_pade_section():
    """L = 0.5/(s + 1)·e^{−10 s}: |L| ≤ 0.5 everywhere, so there is no frequency with |L| ≥ 1
    where the Padé phase must be accurate (order rule, :mod:`rocketlin.analysis._pade`): one
    [4/4] section, 4 states, although ωτ = 10 at 1 rad/s would need three. Small gain: |L| < 1 on
    the whole contour, so no encirclement and the closed loop is stable like the open loop."""
    cert = nyquist_certificate(control.tf([0.5], [1.0, 1.0]), delay=10.0)
    assert cert.pade_order == 4 and cert.closed_loop_poles.size == 1 + 4
    assert _sections(10.0, 1.0, 0.5) == 3  # what a 1 rad/s crossover would have needed
    assert cert.stable and cert.encirclements == 0 and cert.open_loop_unstable == 0


@pytest.mark.parametrize(("tau", "tol_deg"), [(0.05, 0.5), (0.3, 0.5), (1.0, 0.5), (1.0, 5.0)])
def test_the_pade_order_is_the_smallest_cascade_meeting_the_tolerance_at_the_top_crossover(
    tau, tol_deg
):
    """L = 0.05·20²/(s² + 0.8 s + 20²)·e^{−sτ}: |L| peaks at 1.25, so two gain crossovers near
    20 rad/s, the higher one from the quadratic in ω². The cascade is the smallest q whose phase
    error q·e(ω_top·τ/q) is within the tolerance (hand-written [4/4] phase), and the pole count is
    the brute-force Nyquist count of the exact delay."""
    wn, zeta, k = 20.0, 0.02, 0.05
    loop, w_top = _second_order(wn, zeta, k)
    cert = nyquist_certificate(loop, delay=tau, pade_tol_deg=tol_deg)
    assert not any("tightened" in n for n in cert.notes)
    assert cert.pade_order == 4 * _sections(tau, w_top, tol_deg)
    assert cert.eigen_unstable == cert.nyquist_unstable == _brute_force_unstable(wn, zeta, k, tau)


def test_a_loose_pade_tolerance_is_tightened_tenfold_then_a_hundredfold():
    """The same loop with τ = 1 s and a 600° tolerance: the cascades for 600° (one section) and
    60° miscount the two unstable closed-loop poles (brute-force Nyquist count of the exact
    delay); the documented ladder tightens to 6°, i.e. the smallest cascade within 6° at the
    top crossover, which counts right, and says so."""
    wn, zeta, k = 20.0, 0.02, 0.05
    loop, w_top = _second_order(wn, zeta, k)
    assert _sections(1.0, w_top, 600.0) == 1
    pl = prepare_loop(loop, delay=1.0)
    for loose in (600.0, 60.0):  # premise: both cascades miscount
        a_cl, _ = closed_loop_matrix(pl, omega_top=w_top, pade_tol_deg=loose)
        assert np.sum(np.linalg.eigvals(a_cl).real > 0) == 0
    cert = nyquist_certificate(loop, delay=1.0, pade_tol_deg=600.0)
    assert "Padé tolerance tightened to 6° for the eigenvalue count" in cert.notes
    assert cert.pade_order == 4 * _sections(1.0, w_top, 6.0)
    assert cert.eigen_unstable == cert.nyquist_unstable == _brute_force_unstable(wn, zeta, k, 1.0)


def test_a_closed_loop_pair_on_the_axis_of_a_delayed_loop_cannot_be_certified():
    """L = √2/(s + 1)·e^{−3πs/4}: |L(j1)| = 1 and ∠L(j1) = −π/4 − 3π/4 = −π, so 1 + L vanishes
    at ω = 1 and the exact closed loop has the pair ±j on the axis: the Nyquist count is not
    resolved there. The Padé cascade moves the pair off the axis by its phase error, so no
    eigenvalue is on the boundary either: nothing certifies the loop, which is an error."""
    loop = control.tf([np.sqrt(2.0)], [1.0, 1.0])
    with pytest.raises(
        AnalysisError,
        match="could not be resolved .* no closed-loop pole lies on the stability boundary$",
    ):
        nyquist_certificate(loop, delay=3 * np.pi / 4)


@pytest.mark.parametrize("tau", [0.5, 2.0])
def test_a_closed_loop_pole_at_the_origin_of_a_delayed_loop_is_marginal(tau):
    """L = −e^{−sτ}/(s + 1): L(0) = −1, so the closed loop s + 1 − e^{−sτ} = 0 has a root at
    s = 0 (kept by every Padé cascade, whose value at 0 is 1) and no other with Re s ≥ 0
    (|s + 1| > 1 ≥ |e^{−sτ}| there). The Nyquist count through −1 is unresolved, the
    eigenvalue count sees the one pole on the boundary: not stable, not an error."""
    cert = nyquist_certificate(control.tf([-1.0], [1.0, 1.0]), delay=tau)
    assert (cert.stable, cert.marginal, cert.eigen_unstable) == (False, 1, 0)
    assert np.min(np.abs(cert.closed_loop_poles)) < 1e-12
    assert any("not resolved" in n for n in cert.notes) and not cert.certified


def test_a_disagreement_states_both_counts_and_the_pade_order():
    """The aero-unstable PD loop above (P = 1, its pole at +√μ_α; N = −1, closed loop
    s² + √μ_α s + μ_α stable) with the winding forged by two more clockwise encirclements:
    N = +1, so the message states Z = 1 + 1 = 2 against 0 eigenvalues; with a 0.01 s delay it
    names the Padé cascade (one section: 4 states), without a delay nothing more."""
    mu_a, mu_c = 2.0, 3.0
    loop = flex_loop(mu_alpha=mu_a, mu_c=mu_c, kp=2 * mu_a / mu_c, kd=np.sqrt(mu_a) / mu_c,
                     actuator=None)  # fmt: skip
    for delay, tail in ((0.0, "on the boundary)"), (0.01, "on the boundary); Padé order 4")):
        pl = prepare_loop(loop, delay=delay)
        crossings, scan = crossings_and_scan(pl)
        forged = type(scan)(**{**scan.__dict__, "winding_half": scan.winding_half - 2 * np.pi})
        with pytest.raises(AnalysisError) as err:
            certify(pl, crossings, forged)
        msg = str(err.value)
        assert "Nyquist gives Z = N + P = 1 + 1 = 2 unstable closed-loop poles" in msg
        assert msg.endswith("eigenvalues give 0 (+0 " + tail)


def _brute_force_unstable_with_origin_root(wn, zeta, tau, wmax=400.0, n=800_001):
    """Roots with Re s > 0 of h(s) = s² + 2ζω_n s + ω_n² − ω_n² e^{−sτ} (the closed loop of
    L = −ω_n²e^{−sτ}/(s² + 2ζω_n s + ω_n²)), which has a simple root at s = 0: the clockwise
    turns of F = h/(s(s + 1)) along the imaginary axis (F is analytic in Re s ≥ 0, real positive
    at 0 and → 1 on the closing arc), twice those of ω from 0 to wmax by the mirror image."""
    w = np.linspace(1e-9, wmax, n)
    s = 1j * w
    f = (s**2 + 2 * zeta * wn * s + wn**2 - wn**2 * np.exp(-s * tau)) / (s * (s + 1))
    assert np.min(np.abs(f)) > 1e-3 and abs(f[-1] - 1) < 0.05
    turns = np.unwrap(np.angle(f))
    return int(np.round(-2.0 * (turns[-1] - turns[0]) / (2 * np.pi)))


def test_a_coarse_pade_is_tightened_also_when_the_nyquist_count_is_unresolved():
    """L = −20²/(s² + 0.8 s + 20²)·e^{−s}: L(0) = −1 puts a closed-loop pole at the origin, so the
    Nyquist count runs through −1 (unresolved, Z = 8 or 9 with the pole on the boundary). The
    exact delayed loop has 8 unstable roots (brute-force argument principle). With a 600°
    tolerance the one-section cascade counts 6: inconsistent with the Nyquist count, so the
    tolerance is tightened as when the count is resolved, until the eigenvalues agree."""
    wn, zeta = 20.0, 0.02
    truth = _brute_force_unstable_with_origin_root(wn, zeta, 1.0)
    assert truth == 8
    loop = control.tf([-(wn**2)], [1.0, 2 * zeta * wn, wn**2])
    for tol in (0.5, 600.0):
        cert = nyquist_certificate(loop, delay=1.0, pade_tol_deg=tol)
        assert (cert.eigen_unstable, cert.marginal, cert.stable) == (truth, 1, False)
        assert cert.eigen_unstable <= cert.nyquist_unstable <= cert.eigen_unstable + 1
        assert any("not resolved" in n for n in cert.notes)


def test_an_open_loop_unstable_delayed_loop_keeps_its_first_pade_cascade():
    """The aero-unstable PD loop (P = 1, N = −1: Z = N + P = 0, closed loop stable) with a 0.05 s
    delay: the counts agree at once, so no tightening, and the cascade is the smallest within
    0.5° at the gain crossover, from μ_c²(K_P² + K_D²ω²) = (ω² + μ_α)²: ω² = √13 − 1."""
    mu_a, mu_c = 2.0, 3.0
    loop = flex_loop(mu_alpha=mu_a, mu_c=mu_c, kp=2 * mu_a / mu_c, kd=np.sqrt(mu_a) / mu_c,
                     actuator=None)  # fmt: skip
    cert = nyquist_certificate(loop, delay=0.05)
    assert (cert.open_loop_unstable, cert.encirclements, cert.stable) == (1, -1, True)
    assert not any("tightened" in n for n in cert.notes)
    assert cert.pade_order == 4 * _sections(0.05, np.sqrt(np.sqrt(13.0) - 1.0), 0.5)


def test_the_crossing_method_reaches_the_scan():
    """method='sampled' is the unproven dense-grid scan (``certified`` False) on a loop the
    default proves; the counts are the same."""
    loop = flex_loop(mu_alpha=2.0, mu_c=3.0, kp=4.0 / 3.0, kd=np.sqrt(2.0) / 3.0, actuator=None)
    proven = nyquist_certificate(loop)
    sampled = nyquist_certificate(loop, method="sampled")
    assert proven.certified and not sampled.certified
    assert (sampled.encirclements, sampled.stable) == (proven.encirclements, proven.stable)
