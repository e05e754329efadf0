"""Time-domain margins by injection against the frequency-domain margins of the same loop.

Reference values: the margins of the analysis engine (:func:`rocketlin.analysis.vehicle.
slice_margins`, exact frequency response), computed here independently of the injection runs.
The loop is the quickstart with placed rigid-body gains, bending modes truncated (stable by
construction, see ``designs.py``); the injection must bracket each frequency-domain margin
within its step resolution.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from rocketlin.analysis.vehicle import slice_margins
from rocketlin.loops import tvc_loop
from rocketlin.simulation import InjectionOptions, injection_margins, loop_model
from rocketlin.simulation.injection import InjectionWarning, MarginBracket, diverges
from rocketlin.vehicle import AxisGains, load_vehicle

from .designs import RIGID, ROOT, scheduled_quickstart

FAST = dict(loop=RIGID, dt=2e-3, gain_step_db=1.0, delay_step=0.01, refine=1)


def _frequency_margins(vehicle, s, options=RIGID):
    report = slice_margins(vehicle, s, options=options).report
    gms = report.gain_margins_db
    return float(gms[gms > 0].min()), float(gms[gms < 0].max()), float(report.delay_margin)


@pytest.mark.parametrize("vehicle_file", ["quickstart.toml", "heavy_launcher.toml"])
def test_the_cut_loop_is_minus_the_tvc_open_loop(vehicle_file):
    """G(s) from cmd to the law output equals −L(s) of tvc_loop (delay factored out of both)."""
    v = load_vehicle(ROOT / "vehicles" / vehicle_file)
    s = v.slices[1]
    g = loop_model(v, s, actuator=True)
    loop = tvc_loop(v, s)
    assert g.delay == pytest.approx(loop.delay, abs=1e-15)
    w = np.logspace(-1, 2.7, 80)
    gw = g.system.subsystem(inputs=["cmd.pitch"], outputs=["law.pitch"]).frequency_response(w)
    lw = loop.system.frequency_response(w)
    np.testing.assert_allclose(gw.reshape(-1), -lw.reshape(-1), rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("slice_name", ["max-q", "burnout"])
def test_injection_brackets_the_frequency_domain_gain_and_delay_margins(slice_name):
    v = scheduled_quickstart()
    s = next(x for x in v.slices if x.name == slice_name)
    up, down, delay = _frequency_margins(v, s)
    m = injection_margins(v, s, options=InjectionOptions(**FAST))
    assert m.nominal_stable and m.frequency_stable
    gi, gr, dm = m.gain_increase, m.gain_reduction, m.delay_margin
    assert gi.stable <= up <= gi.diverged and gi.resolution == pytest.approx(0.5)
    assert gr.diverged <= down <= gr.stable and gr.resolution == pytest.approx(0.5)
    assert dm.stable <= delay <= dm.diverged and dm.resolution == pytest.approx(0.005)
    assert (gi.frequency_domain, gr.frequency_domain) == pytest.approx((up, down), rel=1e-12)
    assert m.agrees and m.to_dict()["agrees"]


def test_bisection_refines_the_bracket_to_a_fraction_of_the_step():
    v = scheduled_quickstart()
    s = v.slices[1]
    up, _down, delay = _frequency_margins(v, s)
    opts = InjectionOptions(**{**FAST, "gain_step_db": 4.0, "delay_step": 0.04, "refine": 5})
    m = injection_margins(v, s, options=opts)
    assert m.gain_increase.resolution == pytest.approx(4.0 / 32)
    assert m.gain_increase.stable <= up <= m.gain_increase.diverged
    assert m.delay_margin.stable <= delay <= m.delay_margin.diverged
    assert m.delay_margin.resolution == pytest.approx(0.04 / 32)


def test_an_unstable_slice_diverges_in_both_domains():
    """kp·μ_c < μ_α: the aerodynamic instability is not overcome (docs/theory/design.md)."""
    v = scheduled_quickstart()
    s = v.slices[1]
    weak = RIGID.__class__(plant=RIGID.plant, gains=AxisGains(kp=0.1, kd=0.34))
    m = injection_margins(v, s, options=InjectionOptions(**{**FAST, "loop": weak}))
    assert not m.nominal_stable and not m.frequency_stable and m.agrees
    assert np.isnan(m.gain_increase.stable)


@pytest.mark.parametrize(("sigma", "expected"), [(0.01, True), (-0.01, False), (0.5, True)])
def test_the_divergence_test_reads_the_growth_rate(sigma, expected):
    """A lightly damped/growing oscillator z_{k+1} = e^{σh}R(ωh) z_k (σ in 1/s)."""
    h, omega = 0.01, 0.7
    c, s = np.cos(omega * h), np.sin(omega * h)
    f = np.exp(sigma * h) * np.array([[c, -s], [s, c]])
    assert (
        diverges(f, np.array([1.0, 0.0]), steps=6000, sample_every=5, dt=h, growth_tol=1e-3)
        is expected
    )


# --------------------------------------------------------------------------- slow crossover
SLOW = dict(loop=RIGID, dt=1e-2, gain_step_db=4.0, max_gain_db=24.0, delay_step=0.5,
            max_delay=3.0, refine=3)  # fmt: skip


@pytest.fixture(scope="module")
def slow_loop():
    """Rigid-body placement at ω_c = 0.3 rad/s at liftoff: crossovers down to 0.12 rad/s (a
    20–50 s period), delay margin ≈ 2.4 s, gain reduction margin ≈ −15 dB."""
    v = scheduled_quickstart(omega_c=0.3)
    return v, v.slices[0]


def test_a_slow_crossover_loop_gets_a_run_long_enough_to_bracket_its_margins(slow_loop):
    v, s = slow_loop
    up, down, delay = _frequency_margins(v, s)
    report = slice_margins(v, s, options=RIGID).report
    slowest = min(c.frequency for c in report.crossings.all)
    with warnings.catch_warnings():
        warnings.simplefilter("error", InjectionWarning)
        m = injection_margins(v, s, options=InjectionOptions(**SLOW))
    # the chosen run spans `periods` periods of the slowest crossover (floored at 0.1 rad/s)
    assert m.duration == m.required_duration
    assert m.duration >= 6 * 2 * np.pi / max(slowest, 0.1) - 1e-9
    assert m.nominal_stable and m.frequency_stable and m.duration_sufficient
    gr, dm = m.gain_reduction, m.delay_margin
    # each margin inside its bracket widened by the bracket's own threshold shift (a few ms
    # here: at 2.375 s the loop already grows at 2e-4/s, below the 1e-3/s threshold)
    assert gr.resolution == pytest.approx(4.0 / 8) and dm.resolution == pytest.approx(0.5 / 8)
    assert gr.diverged - gr.threshold_shift <= down <= gr.stable + gr.threshold_shift
    assert dm.stable - dm.threshold_shift <= delay <= dm.diverged + dm.threshold_shift
    assert dm.threshold_shift < 0.2 * dm.resolution and gr.threshold_shift < 0.5 * gr.resolution
    assert up > 24.0 and np.isnan(m.gain_increase.diverged)  # beyond the range tried
    assert m.agrees


def test_a_too_short_run_is_warned_and_misses_the_margins(slow_loop):
    """The failure the duration rule prevents: 30 s (about one period of the slowest crossover)
    misjudges slow growth — the brackets miss the frequency-domain margins."""
    v, s = slow_loop
    _up, down, delay = _frequency_margins(v, s)
    opts = InjectionOptions(**{**SLOW, "duration": 30.0, "max_gain_db": 4.0})
    with pytest.warns(InjectionWarning, match="30 s run is shorter than"):
        m = injection_margins(v, s, options=opts)
    assert not m.duration_sufficient and m.to_dict()["duration_sufficient"] is False
    missed = not (m.gain_reduction.diverged <= down <= m.gain_reduction.stable) or not (
        m.delay_margin.stable <= delay <= m.delay_margin.diverged
    )
    assert missed


def test_agrees_uses_the_resolution_of_the_bracket_itself():
    """Divergence is declared at σ > growth_tol: the bracket sits above the boundary by
    growth_tol/(dσ/dx). A refined bracket just above a correct margin agrees; one further off
    than that shift does not."""
    # σ(x) = 0.02·(x − 10) 1/s: the boundary at 10 dB, σ = tol = 1e-3 at 10.05 dB
    slope, tol = 0.02, 1e-3

    def bracket(lo, hi, fd):
        return MarginBracket("gain_increase", lo, hi, fd, 30.0, "dB",
                             (slope * (lo - 10.0), slope * (hi - 10.0)), tol)  # fmt: skip

    b = bracket(10.03, 10.06, 10.0)  # refined below the threshold's own shift (0.05 dB)
    assert b.threshold_shift == pytest.approx(tol / slope)
    assert b.agrees
    assert not bracket(10.3, 10.4, 10.0).agrees
    assert not bracket(9.5, 9.9, 10.0).agrees
