"""The complete margin report: delay margin, unstable loops, typed results, bad input."""

import json

import control
import numpy as np
import pytest

from rocketlin import AnalysisError, LinearSystem
from rocketlin.analysis import MarginReport, nyquist_certificate, prepare_loop, stability_margins
from rocketlin.vehicle.model import Criteria

from .flexloops import flex_loop, random_flex_loop


def stable_flex_loop():
    return flex_loop(mu_alpha=1.2, mu_c=3.5, kp=1.49, kd=0.69, lowpass=(30.0, 0.6),
                     modes=[(15.0, 0.005, 2.0), (48.0, 0.005, -6.0)])  # fmt: skip


def test_delay_margin_puts_a_closed_loop_pole_on_the_axis():
    loop = stable_flex_loop()
    tau0 = 0.01
    rep = stability_margins(loop, delay=tau0)
    assert rep.stable
    dm, w = rep.delay_margin, rep.delay_margin_frequency
    assert 0 < dm < np.inf
    # exact characteristic function 1 + L(jω)e^{−jω(τ0 + DM)} vanishes at the crossover: a pole at jω
    lv = prepare_loop(loop, delay=tau0 + dm).response([w])[0]
    assert abs(1 + lv) < 1e-9
    # and the closed loop is stable just below and unstable just above (Padé eigenvalues agree)
    assert nyquist_certificate(loop, delay=tau0 + 0.98 * dm).stable
    assert not nyquist_certificate(loop, delay=tau0 + 1.02 * dm).stable


def test_delay_margin_definition_at_positive_phase_margins():
    # PD case (docs/theory/design.md): one crossover, PM = 29.71° at ω = 1.1414 √μ_α
    mu_a, mu_c = 2.0, 3.0
    rep = stability_margins(flex_loop(mu_alpha=mu_a, mu_c=mu_c, kp=2 * mu_a / mu_c,
                                      kd=np.sqrt(mu_a) / mu_c, actuator=None))  # fmt: skip
    g = rep.crossings.gain[0]
    assert rep.delay_margin == pytest.approx(np.radians(g.margin) / g.frequency, rel=1e-12)


def test_unstable_loop_report_is_not_presented_as_margins():
    mu_a, mu_c = 2.0, 3.0
    loop = flex_loop(mu_alpha=mu_a, mu_c=mu_c, kp=0.5 * mu_a / mu_c, kd=0.5, actuator=None)
    rep = stability_margins(loop, criteria=Criteria())
    assert not rep.stable and not rep.passed
    assert np.isnan(rep.delay_margin) and rep.disk is None
    assert rep.verdicts and not any(v.passed for v in rep.verdicts)
    assert all("unstable" in v.note for v in rep.verdicts)


def test_report_to_dict_is_plain_json():
    rep = stability_margins(stable_flex_loop(), criteria=Criteria())
    assert isinstance(rep, MarginReport)
    d = rep.to_dict()
    text = json.dumps(d)
    back = json.loads(text)
    assert back["stable"] is True
    assert len(back["crossings"]["gain"]) == len(rep.crossings.gain)
    assert set(back["certificate"]["closed_loop_poles"]) == {"real", "imag"}
    assert back["verdicts"][0]["name"] == "closed_loop_stable"
    np.testing.assert_allclose(rep.phase_margins_deg, [c.margin for c in rep.crossings.gain])


def test_results_are_frozen():
    rep = stability_margins(stable_flex_loop())
    with pytest.raises(AttributeError):
        rep.stable = False
    with pytest.raises(AttributeError):
        rep.crossings.gain[0].frequency = 1.0


def test_no_crossing_loop_has_a_well_defined_report():
    rep = stability_margins(control.tf([0.5], [1, 1]), criteria=Criteria())
    assert rep.stable
    assert rep.crossings.all == ()
    assert rep.delay_margin == np.inf
    # S − T = (1 − L)/(1 + L) with Re L > 0: |S − T| < 1, → 1 as ω → ∞, so α = 2/1 = 2 and the
    # balanced disk is the half plane Re > 0 (γ_max = ∞, disk phase margin 90°)
    assert rep.disk.alpha == pytest.approx(2.0, rel=1e-9)
    assert rep.disk.gain_interval[1] == np.inf and rep.disk.phase_margin_deg == 90.0


def test_bad_input_gives_rocketlin_errors():
    A, B, C, D = stable_flex_loop()
    bad = A.copy()
    bad[1, 1] = np.nan
    with pytest.raises(AnalysisError):
        stability_margins((bad, B, C, D))
    two = LinearSystem.from_arrays(A, np.hstack([B, B]), C, np.zeros((1, 2)))
    with pytest.raises(AnalysisError, match="SISO"):
        stability_margins(two)
    with pytest.raises(AnalysisError, match="omega"):
        stability_margins((A, B, C, D), omega=np.array([]))
    with pytest.raises(AnalysisError, match="modes"):
        stability_margins((A, B, C, D), modes=[1, 2])
    with pytest.raises(TypeError):
        stability_margins((A, B, C, D), 0.01)


def test_random_loops_run_clean():
    rng = np.random.default_rng(77)
    for _ in range(20):
        rep = stability_margins(random_flex_loop(rng), delay=float(rng.choice([0.0, 0.02])))
        assert rep.certificate.certified
        json.dumps(rep.to_dict())


def test_static_gain_loops():
    empty = (np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)))
    rep = stability_margins((*empty, [[0.5]]))
    assert rep.stable and rep.crossings.all == ()
    assert rep.disk.alpha == pytest.approx(6.0)  # |S − T| = (1 − 0.5)/(1 + 0.5) = 1/3
    # L = −0.5: real negative at every frequency (degenerate); the closed loop 1 + L = 0.5 is fine
    rep = stability_margins((*empty, [[-0.5]]))
    assert rep.stable and rep.certificate.certified
    assert rep.crossings.phase[0].frequency == 0.0
    assert rep.crossings.phase[0].margin == pytest.approx(20 * np.log10(2))
    assert not rep.crossings.certified
