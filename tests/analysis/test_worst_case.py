"""Worst cases over parameter boxes: the analytic one-mode case, and never better than Monte Carlo.

Analytic case (derived here). The one-mode loop with a delay

    L(s) = k·ω_m² / (s² + 2ζω_m s + ω_m²) · e^(−sτ),   G(jν) = k / (1 − ν² + 2jζν),  ν = ω/ω_m,

has |L(jω)| = |G(jν)|, peaking at ν_p = √(1 − 2ζ²) with |G|_max = k / (2ζ√(1 − ζ²)). With
|G|_max < 1 the loop is stable for every ω_m (small gain). The S-based disk margin (skew σ = 1)
is α = 1/‖S‖∞ = min_ω |1 + L(jω)| ≥ 1 − |L(jω)| ≥ 1 − |G|_max, with equality exactly when the
peak points at −1: arg G(jν_p) − ν_p ω_m τ ≡ π (mod 2π). So over ω_m ∈ [a, b] (and ζ in
[ζ_lo, ζ_hi], where |G|_max decreases with ζ) the worst case is

    α* = 1 − k / (2ζ_lo √(1 − ζ_lo²)),   at ω_m* = (π + arg G(jν_p)) / (ν_p τ)

whenever ω_m* lies in [a, b]. With k = 0.05, τ = 50 ms, ζ = 0.05: ω_m* = 32.50 rad/s, inside
30 rad/s ± 10 %, and α* = 0.49937; no vertex (27 or 33 rad/s) attains it.
"""

from __future__ import annotations

import numpy as np
import pytest

from rocketlin.analysis import ParameterBox, disk_margin, worst_case
from rocketlin.errors import AnalysisError

K, TAU = 0.05, 0.05


def _loop(omega, zeta):
    a = np.array([[0.0, 1.0], [-(omega**2), -2 * zeta * omega]])
    return a, np.array([[0.0], [1.0]]), np.array([[K * omega**2, 0.0]]), np.zeros((1, 1))


def _analytic(zeta):
    nu = np.sqrt(1 - 2 * zeta**2)
    arg = -np.arctan2(2 * zeta * nu, 1 - nu**2)
    return 1 - K / (2 * zeta * np.sqrt(1 - zeta**2)), (np.pi + arg) / (nu * TAU)


def test_one_mode_frequency_box_equals_the_analytic_worst_case():
    """Mode frequency 30 rad/s ± 10 % through rocketlin's certified disk margin: the
    one-parameter search finds α* and ω_m* (module docstring); the corners are better."""
    alpha_star, w_star = _analytic(0.05)
    assert 27.0 < w_star < 33.0

    def metric(p):
        return disk_margin(_loop(p["omega"], 0.05), delay=TAU, skew=1.0).alpha

    r = worst_case(metric, ParameterBox({"omega": (27.0, 33.0)}), grid_points=17)
    assert r.method == "exact-1d"
    assert r.value == pytest.approx(alpha_star, rel=1e-7)
    assert r.point["omega"] == pytest.approx(w_star, rel=1e-3)
    assert r.vertex_value > alpha_star + 1e-5  # a corner-case analysis would miss it


_W = np.linspace(1.0, 80.0, 4000)


def _grid_alpha(p, w=_W):
    """min_ω |1 + L| on a dense grid (fast stand-in metric for the Monte Carlo comparison)."""
    om, z, tau = p["omega"], p["zeta"], p["tau"]
    g = K * om**2 / (om**2 - w**2 + 2j * z * om * w) * np.exp(-1j * w * tau)
    return float(np.abs(1 + g).min())


def test_box_worst_case_is_never_better_than_1000_monte_carlo_samples():
    """Three parameters (mode frequency ±10 %, damping interval, delay): the box worst case is
    ≤ every one of 1,000 uniform samples of the same box, ≤ the corner cases, attained inside
    the box, and at the analytic value α*(ζ_lo) (which this box can reach)."""
    box = ParameterBox({"omega": (27.0, 33.0), "zeta": (0.04, 0.06), "tau": (0.03, 0.06)})
    r = worst_case(_grid_alpha, box)
    samples = np.array([_grid_alpha(p) for p in box.sample(1000, seed=11)])
    assert r.method == "optimised"
    assert r.value <= samples.min()
    assert r.value <= r.vertex_value
    assert box.contains(r.point)
    assert r.value == pytest.approx(_analytic(0.04)[0], abs=2e-4)  # grid metric: ≥ exact
    assert r.value >= _analytic(0.04)[0] - 1e-9


def test_discrete_choices_and_fixed_parameters():
    """A sign choice is enumerated; an interval of zero width is held; the worst sign wins."""

    def metric(p):
        return p["sign"] * p["x"] + p["c"]

    box = ParameterBox({"x": (1.0, 2.0), "c": (0.5, 0.5)}, {"sign": (-1, 1)})
    r = worst_case(metric, box)
    assert r.value == pytest.approx(-1.5) and r.point["sign"] == -1 and r.point["x"] == 2.0
    assert r.vertex_value == pytest.approx(-1.5)


def test_bad_boxes():
    with pytest.raises(AnalysisError, match="low ≤ high"):
        ParameterBox({"x": (2.0, 1.0)})
    with pytest.raises(AnalysisError, match="both"):
        ParameterBox({"x": (0.0, 1.0)}, {"x": (1,)})
    with pytest.raises(AnalysisError, match="ParameterBox"):
        worst_case(lambda p: 0.0, {"x": (0, 1)})


def test_the_infimum_at_the_edge_where_the_metric_stops_applying_is_found():
    """A gain margin that falls to 0 dB where its mode's lobe reaches 0 dB, beyond which the mode
    is phase-stabilised and has no gain margin (+inf): m(x) = 20·(x − e) for x ≥ e, +inf below.
    Its infimum over [0, 1] is 0 at x = e, between two grid points; the grid alone would stop at
    the first grid point above e (20·(0.4375 − e) = 0.116)."""
    edge = 0.4317

    def metric(p):
        x = p["x"]
        return 20.0 * (x - edge) if x >= edge else np.inf

    res = worst_case(metric, ParameterBox({"x": (0.0, 1.0)}))
    assert res.method == "exact-1d"
    assert 0.0 <= res.value <= 20.0 * 2e-6  # to the search's tolerance (1e-6 of the interval)
    assert res.point["x"] == pytest.approx(edge, abs=2e-6)
    assert res.value == metric(res.point)  # attained at a real point
