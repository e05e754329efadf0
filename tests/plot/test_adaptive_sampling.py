"""Adaptive sampling of the plotted response across resonances and notches.

The reference is an independent evaluation of the transfer function from its polynomials
(numpy.polyval, no state space), on a brute-force grid of 400 001 points across each feature.
"""

from __future__ import annotations

import numpy as np
import pytest

from rocketlin.plot import frequency_response
from rocketlin.plot.response import (
    PLOT_FLOOR_DB,
    PLOT_MAX_POINTS,
    PLOT_MAX_STEP_DB,
    PLOT_MAX_STEP_DEG,
)

ZETA = 1e-3  # the very lightly damped mode and notch
WN, WZ = 25.0, 12.0  # rad/s: a bending-like resonance, and a notch (lightly damped zero pair)


def _polynomials() -> tuple[np.ndarray, np.ndarray]:
    """L(s) = [3/((s+1)(s/20+1)) + 0.2 ωn²/(s²+2ζωn s+ωn²)] · (s²+2ζ ωz s+ωz²)/(s²+ωz s+ωz²)."""
    rigid_n, rigid_d = np.array([3.0]), np.polymul([1.0, 1.0], [1 / 20.0, 1.0])
    mode_n, mode_d = np.array([0.2 * WN**2]), np.array([1.0, 2 * ZETA * WN, WN**2])
    num = np.polyadd(np.polymul(rigid_n, mode_d), np.polymul(mode_n, rigid_d))
    den = np.polymul(rigid_d, mode_d)
    notch_n, notch_d = np.array([1.0, 2 * ZETA * WZ, WZ**2]), np.array([1.0, WZ, WZ**2])
    return np.polymul(num, notch_n), np.polymul(den, notch_d)


def _exact(w: np.ndarray) -> np.ndarray:
    num, den = _polynomials()
    s = 1j * np.asarray(w, dtype=float)
    return np.polyval(num, s) / np.polyval(den, s)


def _state_space():
    """(A, B, C, D) in controllable canonical form of the polynomials above."""
    num, den = _polynomials()
    num, den = num / den[0], den / den[0]
    n = den.size - 1
    num = np.concatenate([np.zeros(n + 1 - num.size), num])
    d = num[0]
    a = np.zeros((n, n))
    a[0, :] = -den[1:]
    a[1:, :-1] = np.eye(n - 1)
    b = np.zeros((n, 1))
    b[0, 0] = 1.0
    c = (num[1:] - d * den[1:])[None, :]
    return a, b, c, np.array([[d]])


@pytest.fixture(scope="module")
def system():
    return _state_space()


@pytest.fixture(scope="module")
def response(system):
    return frequency_response(system, label="test")


def _db(v):
    return 20.0 * np.log10(np.abs(v))


def test_state_space_is_the_transfer_function(system, response):
    assert np.allclose(response.values, _exact(response.omega), rtol=1e-7)


def test_resonance_peak_within_0p1_db_of_brute_force(response):
    dense = np.linspace(WN * (1 - 20 * ZETA), WN * (1 + 20 * ZETA), 400_001)
    true_peak = _db(_exact(dense)).max()
    near = (response.omega > WN * 0.9) & (response.omega < WN * 1.1)
    assert abs(response.magnitude_db[near].max() - true_peak) < 0.1


def test_notch_depth_within_0p1_db_of_brute_force(response):
    dense = np.linspace(WZ * (1 - 20 * ZETA), WZ * (1 + 20 * ZETA), 400_001)
    true_floor = _db(_exact(dense)).min()
    assert true_floor > PLOT_FLOOR_DB  # the notch is drawn, so it must be resolved
    near = (response.omega > WZ * 0.9) & (response.omega < WZ * 1.1)
    assert abs(response.magnitude_db[near].min() - true_floor) < 0.1


def test_consecutive_points_never_jump_more_than_stated(response):
    v = response.values
    ratio = v[1:] / v[:-1]
    ddb = np.abs(_db(ratio))
    dph = np.abs(np.degrees(np.angle(ratio)))
    visible = np.maximum(response.magnitude_db[1:], response.magnitude_db[:-1]) > PLOT_FLOOR_DB
    assert ddb[visible].max() <= PLOT_MAX_STEP_DB + 1e-9
    assert dph.max() <= PLOT_MAX_STEP_DEG + 1e-9
    assert response.omega.size <= PLOT_MAX_POINTS


def test_unwrapped_phase_follows_every_turn(response):
    """The drawn phase at the top of the band is the brute-force continuous phase."""
    dense = np.geomspace(response.omega[0], response.omega[-1], 2_000_001)
    phase = np.degrees(np.unwrap(np.angle(_exact(dense))))
    phase -= 360.0 * np.ceil(phase[0] / 360.0)  # the response's convention: start in (−360°, 0°]
    assert abs(response.phase_deg[-1] - phase[-1]) < 0.1


def test_the_bound_on_points_holds_and_keeps_the_worst_intervals(system):
    from rocketlin.analysis import prepare_loop
    from rocketlin.plot.response import refine_grid

    pl = prepare_loop(system, delay=0.0)
    w = np.geomspace(0.1, 100.0, 40)
    w2, v2 = refine_grid(pl.response, w, pl.response(w), max_points=120)
    assert w2.size == 120 and np.all(np.diff(w2) > 0)
    assert np.allclose(v2, _exact(w2), rtol=1e-7)
    # with the budget spent, the resonance (largest steps) was refined first
    assert np.sum((w2 > WN * 0.98) & (w2 < WN * 1.02)) > np.sum((w > WN * 0.98) & (w < WN * 1.02))


def test_without_refinement_the_notch_is_jagged(system):
    """The pole clusters alone do not see a lightly damped zero pair: the refinement does."""
    raw = frequency_response(system, refine=False)
    ratio = raw.values[1:] / raw.values[:-1]
    assert np.abs(np.degrees(np.angle(ratio))).max() > 10 * PLOT_MAX_STEP_DEG


@pytest.mark.parametrize("peak_tol_db, resolved", [(0.02, True), (np.inf, False)])
def test_extremum_rule_alone_finds_peak_and_notch(system, peak_tol_db, resolved):
    """From a coarse grid that misses both features, the extremum rule homes in on them."""
    from rocketlin.analysis import prepare_loop
    from rocketlin.plot.response import refine_grid

    pl = prepare_loop(system, delay=0.0)
    w0 = np.geomspace(1.0, 100.0, 30)
    w, v = refine_grid(pl.response, w0, pl.response(w0), peak_tol_db=peak_tol_db,
                       max_step_db=np.inf, max_step_deg=np.inf)  # fmt: skip
    errors = []
    for centre, pick in ((WN, np.max), (WZ, np.min)):
        dense = np.linspace(centre * (1 - 20 * ZETA), centre * (1 + 20 * ZETA), 400_001)
        near = (w > centre * 0.9) & (w < centre * 1.1)
        errors.append(abs(pick(_db(v[near])) - pick(_db(_exact(dense)))))
    assert (max(errors) < 0.1) == resolved
