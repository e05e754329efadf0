"""Multi-loop disk margins against python-control (slycot's μ) and brute-force μ searches."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

from rocketlin.analysis import (
    disk_margin,
    mu_bounds,
    multiloop_disk_margin,
    singular_value_data,
)
from rocketlin.errors import AnalysisError
from rocketlin.linsys import LinearSystem

control = pytest.importorskip("control")
ROOT = Path(__file__).resolve().parents[2]


def _brute_mu(m: np.ndarray, n: int = 90) -> float:
    """max over diagonal unitary Q of ρ(QM) on an n-point phase grid per channel (a lower bound
    of μ that converges to μ for complex diagonal structures)."""
    p = m.shape[0]
    th = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    best = 0.0
    for t in itertools.product(th, repeat=p - 1):
        q = np.exp(1j * np.array((0.0, *t)))
        best = max(best, float(np.abs(np.linalg.eigvals(q[:, None] * m)).max()))
    return best


def _random_stable_loop(seed: int, p: int = 3, n: int = 6):
    """A random stable p × p loop of order n whose unity negative feedback is stable (seeded)."""
    rng = np.random.default_rng(seed)
    while True:
        poles = -np.abs(rng.normal(1.0, 1.0, n)) - 0.05
        q, _ = np.linalg.qr(rng.normal(size=(n, n)))
        a = q @ (np.diag(poles) + np.triu(rng.normal(size=(n, n)), 1)) @ q.T
        sys = control.ss(
            a, rng.normal(size=(n, p)), rng.normal(size=(p, n)), 0.3 * rng.normal(size=(p, p))
        )
        cl = control.feedback(sys, np.eye(p))
        if np.all(np.linalg.eigvals(cl.A).real < 0):
            return sys


@pytest.mark.parametrize("p", [2, 3, 4])
def test_mu_bounds_bracket_a_phase_grid_search(p):
    """Random complex matrices: lower ≤ brute-force max ρ(QM) ≤ upper; for p ≤ 3 the D-scaled
    bound is μ itself (Doyle 1982), so all three agree; σ̄(M) is never below it."""
    rng = np.random.default_rng(p)
    m = rng.normal(size=(p, p)) + 1j * rng.normal(size=(p, p))
    lo, hi = mu_bounds(m)
    brute = _brute_mu(m, n=60 if p < 4 else 24)
    assert lo <= hi * (1 + 1e-12)
    assert brute <= hi * (1 + 1e-9)
    assert hi <= np.linalg.norm(m, 2) * (1 + 1e-12)
    if p <= 3:
        assert lo == pytest.approx(hi, rel=1e-7)
        assert brute == pytest.approx(hi, rel=2e-3)


def test_mu_of_a_reducible_matrix_is_its_largest_diagonal_entry():
    m = np.array([[0.5, 3.0, -2.0], [0.0, 0.2j, 5.0], [0.0, 0.0, -0.4]])
    lo, hi = mu_bounds(m)
    assert hi == pytest.approx(0.5, rel=1e-6) and lo == pytest.approx(0.5, rel=1e-9)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
@pytest.mark.parametrize("skew", [0.0, 1.0, -0.5])
def test_random_mimo_loops_equal_python_control_disk_margins(seed, skew):
    """On python-control's own grid, α(ω) and the worst α equal control.disk_margins (slycot
    ab13md's μ upper bound)."""
    pytest.importorskip("slycot")
    sys = _random_stable_loop(seed)
    w = np.logspace(-2, 2, 300)
    dm, dgm, dpm = control.disk_margins(sys, w, skew=skew, returnall=True)
    r = multiloop_disk_margin(LinearSystem.from_control(sys), omega=w, skew=skew)
    assert r.stable
    assert r.alpha == pytest.approx(dm.min(), rel=1e-6)
    assert r.gain_margin_db == pytest.approx(dgm.min(), rel=1e-6)
    assert r.phase_margin_deg == pytest.approx(dpm.min(), rel=1e-6)
    assert r.frequency == pytest.approx(w[np.argmin(dm)])


def test_refined_search_finds_at_least_the_grid_worst_case_and_channels_match_siso():
    """Without a grid: α ≤ α on any grid (the supremum over ω is found, not sampled), and the
    loop-at-a-time α_k equals the SISO disk margin of loop k with the others closed."""
    sys = _random_stable_loop(7)
    r = multiloop_disk_margin(LinearSystem.from_control(sys))
    coarse = multiloop_disk_margin(LinearSystem.from_control(sys), omega=np.logspace(-3, 3, 2000))
    assert r.alpha <= coarse.alpha * (1 + 1e-9)
    assert r.mu_gap < 1e-6
    # loop k with the other two closed (u_o = −y_o, the 1 + L convention), as a state space,
    # through the SISO engine
    for k in range(3):
        others = [i for i in range(3) if i != k]
        a, b, c, d = sys.A, sys.B, sys.C, sys.D
        do = d[np.ix_(others, others)]
        f = np.linalg.inv(np.eye(2) + do)
        # close u_o = −y_o (1 + L convention)
        a_k = a - b[:, others] @ f @ c[others]
        b_k = b[:, [k]] - b[:, others] @ f @ d[np.ix_(others, [k])]
        c_k = c[[k]] - d[np.ix_([k], others)] @ f @ c[others]
        d_k = d[np.ix_([k], [k])] - d[np.ix_([k], others)] @ f @ d[np.ix_(others, [k])]
        siso = disk_margin((a_k, b_k, c_k, d_k))
        assert r.channel_alpha[k] == pytest.approx(siso.alpha, rel=1e-6)
    assert r.alpha <= min(r.channel_alpha) * (1 + 1e-9)


def test_heavy_launcher_three_axis_loop_equals_python_control_and_brute_force():
    """The heavy launcher's three-axis loop at lift-off, broken at cmd.pitch/yaw/roll (delays as
    8th-order Padé, so python-control can take it): α(ω) equals control.disk_margins on the same
    grid, and at the worst frequency μ equals a brute-force phase search. The preliminary law
    (heavy_launcher_preliminary.toml) is flown: a fixed law whose three-axis closed loop is
    stable at lift-off (with the example's designed pitch/yaw law, the undesigned roll loop is
    unstable there: a pole at 0.021 ± 2.27j rad/s)."""
    from rocketlin.loops import tvc_loop
    from rocketlin.vehicle import load_vehicle

    v = load_vehicle(ROOT / "vehicles" / "heavy_launcher_preliminary.toml")
    loop = tvc_loop(v, v.slices[0], axis="all")
    assert loop.open_loop.at == ("cmd.pitch", "cmd.yaw", "cmd.roll")
    ss = loop.open_loop.with_pade(8)
    w = np.logspace(-1, 2, 400)
    r = multiloop_disk_margin(ss, omega=w)
    try:
        import slycot  # noqa: F401  (python-control needs it for MIMO disk margins)
    except ImportError:
        pass
    else:
        dm, _, _ = control.disk_margins(ss.to_control(), w, skew=0.0, returnall=True)
        assert r.alpha == pytest.approx(dm.min(), rel=1e-6)
    # exact delays, refined frequency: no larger than the Padé grid value, and close to it
    exact = multiloop_disk_margin(loop.open_loop)
    assert exact.stable and exact.pade_order == 8
    assert exact.alpha <= r.alpha * (1 + 1e-6)
    assert exact.alpha == pytest.approx(r.alpha, rel=2e-2)
    lw = loop.open_loop.response(np.array([exact.frequency]))[0]
    m = np.linalg.inv(np.eye(3) + lw) - 0.5 * np.eye(3)
    assert 1.0 / _brute_mu(m, n=120) == pytest.approx(exact.alpha, rel=1e-3)


def test_singular_values_and_errors():
    sys = LinearSystem.from_control(_random_stable_loop(3))
    w = np.logspace(-1, 1, 5)
    sv = singular_value_data(sys, omega=w)
    lw = sys.frequency_response(w)
    ref = np.linalg.svd(np.eye(3) + lw, compute_uv=False)
    np.testing.assert_allclose(sv.sigma_i_plus_l, ref, rtol=1e-10)
    ref2 = np.linalg.svd(np.eye(3) + np.linalg.inv(lw), compute_uv=False)
    np.testing.assert_allclose(sv.sigma_i_plus_l_inv, ref2, rtol=1e-8)
    assert not sv.omega.flags.writeable
    with pytest.raises(AnalysisError, match="square"):
        multiloop_disk_margin(
            LinearSystem(
                sys.A, sys.B[:, :2], sys.C, sys.D[:, :2], sys.states, sys.inputs[:2], sys.outputs
            )
        )
    with pytest.raises(AnalysisError, match="skew"):
        multiloop_disk_margin(sys, skew=np.nan)
    with pytest.raises(AnalysisError, match="side"):
        multiloop_disk_margin(sys, side="middle")
