"""What :func:`stability_margins` passes on, checked against independent truths.

Each test pins one piece of wiring that the mutation run (``.ci/mutation``) found unguarded:
an option that must reach the crossing search, the disk margin or the classification, and the
report fields that carry the loop's identity. Truths are analytic (closed-form loops), dense
frequency sweeps written here, or the criteria values themselves.
"""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from rocketlin.analysis import LoopMode, LoopModes, stability_margins
from rocketlin.errors import AnalysisError
from rocketlin.linsys import LinearSystem
from rocketlin.vehicle import Criteria

from .modeloops import coupling_for, named_loop

# L(s) = 4/(s + 1)³: phase crossover at ω = √3 with |L| = 1/2 (GM 6.02 dB); gain crossover at
# ω = √(4^(2/3) − 1) with PM = 180° − 3·atan ω (docs example of stability_margins)
CUBIC = ct.ss(ct.tf([4.0], [1.0, 3.0, 3.0, 1.0]))


def _cubic(w):
    """L(jω) of the cubic loop, evaluated directly."""
    return 4.0 / (1j * w + 1.0) ** 3


def test_unknown_crossing_method_is_rejected():
    with pytest.raises(AnalysisError, match="method must be"):
        stability_margins(CUBIC, method="bisection")


def test_the_phase_floor_reaches_the_crossing_search():
    # the only phase crossover has |L| = 1/2: listed with the default floor, dropped above 1/2
    assert [round(c.frequency, 6) for c in stability_margins(CUBIC).crossings.phase] == [
        round(np.sqrt(3.0), 6)
    ]
    assert stability_margins(CUBIC, phase_floor=0.6).crossings.phase == ()


def test_a_modes_argument_of_the_wrong_type_is_named():
    with pytest.raises(AnalysisError, match="got dict"):
        stability_margins(CUBIC, modes={"b1": 12.0})


def test_report_carries_the_loop_name_and_no_verdicts_without_criteria():
    a, b, c, d = ct.ssdata(CUBIC)
    sys = LinearSystem(a, b, c, d, states=("x1", "x2", "x3"), inputs=("u",), outputs=("y",),
                       name="pitch@max-q")  # fmt: skip
    report = stability_margins(sys)
    assert report.name == "pitch@max-q"
    assert report.verdicts == ()


@pytest.mark.parametrize("skew", [-1.0, 0.0, 1.0])
def test_disk_margin_uses_the_requested_skew(skew):
    """α_max = 1/max_ω |S + (σ − 1)/2| (S = 1/(1 + L)); σ = 1 gives the modulus margin
    min |1 + L|, σ = −1 gives 1/max |T|; here from a dense sweep of L itself."""
    w = np.concatenate([np.linspace(0.0, 10.0, 200001), np.logspace(1, 4, 2000)])
    S = 1.0 / (1.0 + _cubic(w))
    alpha = 1.0 / np.max(np.abs(S + (skew - 1.0) / 2.0))
    disk = stability_margins(CUBIC, disk_skew=skew).disk
    assert disk.skew == skew
    assert disk.alpha == pytest.approx(alpha, rel=1e-6)


def test_disk_gain_margin_is_judged_against_its_requirement():
    """Balanced disk (σ = 0): gains in [(2 − α)/(2 + α), (2 + α)/(2 − α)] are tolerated, so the
    disk gain margin is 20·log10((2 + α)/(2 − α)) dB with α from the dense sweep."""
    w = np.linspace(0.0, 10.0, 200001)
    S = 1.0 / (1.0 + _cubic(w))
    alpha = 1.0 / np.max(np.abs(S - 0.5))
    gm = 20 * np.log10((2 + alpha) / (2 - alpha))
    for required, passed in ((0.9 * gm, True), (1.1 * gm, False)):
        report = stability_margins(CUBIC, criteria=Criteria(disk_margin_db=required))
        (v,) = [x for x in report.verdicts if x.name == "disk_gain_margin"]
        assert v.value == pytest.approx(gm, rel=1e-6)
        assert v.required == required and v.passed is passed


def test_each_mode_kind_gets_its_own_frequency_uncertainty():
    """Distinct bending (±7 %) and slosh (±13 %) uncertainties in the criteria: each mode is
    judged over its own kind's interval."""
    mu_a, mu_c, kp, kd, lp = 1.2, 3.5, 1.49, 0.69, (30.0, 0.6)
    ws, loaded = 2.5, 2.8
    sys = named_loop(mu_alpha=mu_a, mu_c=mu_c, kp=kp, kd=kd, lowpass=lp,
                     slosh=[("slosh.t1", ws, 0.005, 1.0, coupling_for(mu_a, ws, loaded))],
                     bending=[("b1", 15.0, 0.005, 0.3)])  # fmt: skip
    modes = LoopModes((LoopMode("slosh.t1", "slosh", ws, 0.005),
                       LoopMode("b1", "bending", 15.0, 0.005)))  # fmt: skip
    crit = Criteria(bending_frequency_uncertainty=0.07, slosh_frequency_uncertainty=0.13)
    report = stability_margins(sys, modes=modes, criteria=crit)
    by_kind = {m.kind: m.uncertainty for m in report.classified.modes}
    assert by_kind == {"slosh": 0.13, "bending": 0.07}


def test_an_unstable_sampled_loop_explains_its_pole_in_the_s_plane():
    """L(z) = 1.6/(z − 0.5), Δt = 0.1 s: the closed-loop pole z = 0.5 − 1.6 = −1.1 lies outside
    the unit circle; as an s-plane pole it is ln(−1.1)/Δt = (ln 1.1 + jπ)/Δt."""
    dt = 0.1
    report = stability_margins(ct.ss(ct.tf([1.6], [1.0, -0.5], dt)), modes=LoopModes())
    assert not report.stable
    (u,) = report.classified.instability
    assert u.pole.real == pytest.approx(np.log(1.1) / dt, rel=1e-9)
    assert abs(u.pole.imag) == pytest.approx(np.pi / dt, rel=1e-9)


def test_delay_margin_of_a_crossover_below_one_rad_per_second():
    """L = 0.5/s: |L| = 1 at ω = 0.5 rad/s with PM = 90°, so τ = (π/2)/0.5 = π s."""
    report = stability_margins(ct.ss(ct.tf([0.5], [1.0, 0.0])))
    assert report.delay_margin == pytest.approx(np.pi, rel=1e-9)
    assert report.delay_margin_frequency == pytest.approx(0.5, rel=1e-9)


def _cubic_truth():
    """L = 4/(s + 1)³ by hand: phase crossover at √3 rad/s with |L| = 1/2 (GM 20 log10 2 dB);
    gain crossover where (1 + ω²)^(3/2) = 4, PM = 180° − 3 atan ω; delay margin PM/ω."""
    w_c = np.sqrt(4 ** (2 / 3) - 1)
    pm = 180.0 - 3 * np.degrees(np.arctan(w_c))
    return 20 * np.log10(2.0), np.sqrt(3.0), pm, w_c, np.radians(pm) / w_c


def test_report_repr_and_table_state_the_loop_s_own_margins():
    gm, w_p, pm, w_c, dm = _cubic_truth()
    a, b, c, d = ct.ssdata(CUBIC)
    plain = stability_margins(LinearSystem(a, b, c, d, states=("x1", "x2", "x3"), inputs=("u",),
                                           outputs=("y",), name="cubic"))  # fmt: skip
    assert repr(plain) == (f"MarginReport('cubic': stable, passes, GM [{gm:.3g}] dB,"
                           f" PM [{pm:.3g}] deg, delay margin {dm:.3g} s, 0 verdicts)")  # fmt: skip
    suffix, rows, header = plain._html_rows()
    assert suffix == " — stable, passes"
    assert header == ("margin", "value", "frequency [rad/s]")
    assert rows == [("GM [dB]", f"{gm:.4g}", f"{w_p:.4g}"), ("PM [deg]", f"{pm:.4g}", f"{w_c:.4g}"),
                    ("delay margin [s]", f"{dm:.4g}", "")]  # fmt: skip
    # PM 27.1° < 30° required: the report fails (the rigid margins are judged without listed
    # modes), and its table lists the verdicts
    judged = stability_margins(CUBIC, criteria=Criteria(phase_margin_deg=30.0))
    assert " UNSTABLE" not in repr(judged) and ", FAILS, " in repr(judged)
    assert repr(judged).endswith(f"{len(judged.verdicts)} verdicts)")
    suffix, rows, header = judged._html_rows()
    assert suffix == " — stable, FAILS"
    assert header == ("criterion", "value", "required", "unit", "status", "note")
    assert ("rigid_phase_margin", f"{pm:.4g}", "30", "deg", "fail", "") in rows
    assert ("closed_loop_stable", "1", "1", "-", "pass", "") in rows


def test_unstable_report_says_so():
    """4.5 × 4/(s + 1)³ = 18/(s + 1)³ has |L(j√3)| = 18/8 > 1: closed loop unstable."""
    rep = stability_margins(ct.ss(ct.tf([18.0], [1.0, 3.0, 3.0, 1.0])))
    assert ": UNSTABLE, FAILS, GM [" in repr(rep)
    assert rep._html_rows()[0] == " — UNSTABLE, FAILS"


def test_report_repr_lists_every_margin():
    """4/(s + 1)³ with a 2 s delay has phase crossovers where 3 atan ω + 2ω = π, 3π, … (several
    below the phase floor): the repr lists each GM (and each PM), comma separated, in order."""
    rep = stability_margins(CUBIC, delay=2.0)
    assert len(rep.crossings.phase) >= 2
    gm = ", ".join(f"{c.margin:.3g}" for c in rep.crossings.phase)
    pm = ", ".join(f"{c.margin:.3g}" for c in rep.crossings.gain)
    assert f"GM [{gm}] dB, PM [{pm}] deg" in repr(rep)
    # the lobe loop of test_verdict_truths: three gain crossovers (rigid and both lobe sides)
    from .test_verdict_truths import _lobe_loop

    lobe = stability_margins(_lobe_loop())
    assert len(lobe.crossings.gain) >= 2
    pm = ", ".join(f"{c.margin:.3g}" for c in lobe.crossings.gain)
    assert f"PM [{pm}] deg" in repr(lobe)
