"""Criteria verdicts against a table written by hand from the rules (docs/theory/margins.md).

Each test builds the classified margins directly (no loop is computed: the margins are given) and
a :class:`Criteria` in which every requirement has its own value, so a verdict that reads the
wrong requirement field, the wrong margin, the wrong comparison or the wrong rule gives a row that
differs from the hand-written one: name, value, required, unit, status and the note the engineer
reads.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rocketlin.analysis.classify import ClassifiedMargins, ItemMargin, ModeMargin
from rocketlin.analysis.crossings import Crossing
from rocketlin.analysis.verdicts import CriterionVerdict, evaluate_criteria
from rocketlin.errors import AnalysisError
from rocketlin.vehicle.model import Criteria

NAN, INF = float("nan"), float("inf")
CRIT = Criteria(
    rigid_gain_margin_db=4.5,
    aero_gain_margin_db=5.5,
    phase_margin_deg=31.0,
    flex_gain_margin_db=7.0,
    flex_phase_margin_deg=37.0,
    slosh_gain_margin_db=8.0,
    slosh_phase_margin_deg=43.0,
    delay_margin_s=0.04,
    disk_margin_db=2.5,
    dispersed_gain_margin_db=2.0,
    dispersed_phase_margin_deg=17.0,
)
X_RIGID = Crossing("gain", 1.2, 0.0, -140.0, 40.0, -1)


def _mode(name, kind, stabilisation, margin, **kw):
    return ModeMargin(name, kind, 10.0, (8.0, 12.0), -3.0, 10.0, stabilisation, margin, 10.0,
                      **kw)  # fmt: skip


MODES = (
    # gain stabilised, exactly at its requirement (7 dB): passes (>=)
    _mode("bend1", "bending", "gain", 7.0, gain_margin_db=7.0),
    # phase stabilised, 40° < 43° (slosh): fails; lobe phase crossover 9 dB >= 8 dB: passes
    _mode("slosh1", "slosh", "phase", 40.0, gain_margin_db=9.0),
    # encircling lobe with ±10 % uncertainty: the worst case (−8°) is judged, the note says both
    _mode(
        "bend2", "bending", "phase", -5.0, uncertainty=0.1, worst_margin=-8.0, worst_scale=0.95
    ),  # fmt: skip
    # gain stabilised with uncertainty: the worst case (6.5 dB < 7) is judged, not the nominal 9
    _mode(
        "bend3",
        "bending",
        "gain",
        9.0,
        gain_margin_db=9.0,
        uncertainty=0.05,
        worst_margin=6.5,
        worst_scale=1.05,
    ),  # fmt: skip
    # no pole pair owns a lobe: n/a with the mode's own note
    _mode("slosh2", "slosh", "none", NAN, note="peak owned by slosh1"),
)


def _classified(**kw):
    base = dict(rigid_crossover=X_RIGID, rigid_phase_margin_deg=31.5, aero_gain_margin_db=5.0,
                aero_frequency=0.3, rigid_gain_margin_db=4.5, rigid_gm_frequency=6.0, modes=MODES,
                drift_crossings=(), categories=(),
                flex=ItemMargin(36.0, 120.0, 11.0, 200.0, 2))  # fmt: skip
    base.update(kw)
    return ClassifiedMargins(**base)


def _rows(verdicts):
    return [(v.name, v.value, v.required, v.unit, v.status, v.note) for v in verdicts]


def _same(got, want):
    assert [r[0] for r in got] == [r[0] for r in want]
    for g, w in zip(got, want, strict=True):
        assert g[1] == pytest.approx(w[1], nan_ok=True), g[0]
        assert g[2:] == w[2:], g[0]


NOMINAL = [
    ("closed_loop_stable", 1.0, 1.0, "-", "pass", ""),
    ("aero_gain_margin", 5.0, 5.5, "dB", "fail", ""),
    ("rigid_gain_margin", 4.5, 4.5, "dB", "pass", ""),
    ("rigid_phase_margin", 31.5, 31.0, "deg", "pass", ""),
    ("bend1.gain_stabilised", 7.0, 7.0, "dB", "pass", ""),
    ("slosh1.phase_stabilised", 40.0, 43.0, "deg", "fail", ""),
    ("slosh1.lobe_gain_margin", 9.0, 8.0, "dB", "pass", "phase crossover of the lobe below 0 dB"),
    ("bend2.phase_stabilised", -8.0, 37.0, "deg", "fail",
     "worst case over ±10 % frequency (×0.9500); nominal -5.00; the lobe encircles the critical"
     " point"),
    ("bend3.gain_stabilised", 6.5, 7.0, "dB", "fail",
     "worst case over ±5 % frequency (×1.0500); nominal 9.00"),
    ("slosh2.gain_stabilised", NAN, 8.0, "dB", "n/a", "n/a: peak owned by slosh1"),
    ("high_frequency_flex.phase_margin", 36.0, 37.0, "deg", "fail",
     "gain crossover outside every mode lobe at 120 rad/s"),
    ("high_frequency_flex.gain_margin", 11.0, 7.0, "dB", "pass",
     "phase crossover outside every mode lobe at 200 rad/s"),
    ("delay_margin", 0.04, 0.04, "s", "pass", ""),
    ("disk_gain_margin", 2.4, 2.5, "dB", "fail", ""),
]  # fmt: skip


def test_each_verdict_reads_its_own_requirement_margin_and_rule():
    got = evaluate_criteria(_classified(), CRIT, stable=True, delay_margin=0.04,
                            disk_gain_margin_db=2.4)  # fmt: skip
    _same(_rows(got), NOMINAL)
    assert [v.passed for v in got] == [r[4] == "pass" for r in NOMINAL]
    assert [v.failed for v in got] == [r[4] == "fail" for r in NOMINAL]


def test_dispersed_verdicts_read_the_dispersed_requirements():
    """Every gain requirement becomes 2 dB and every phase requirement 17°; the delay and disk
    requirements stay nominal."""
    got = evaluate_criteria(_classified(), CRIT, stable=True, delay_margin=0.03,
                            disk_gain_margin_db=2.4, dispersed=True)  # fmt: skip
    req = {r[0]: (2.0 if r[3] == "dB" else 17.0) for r in NOMINAL}
    req.update(closed_loop_stable=1.0, delay_margin=0.04, disk_gain_margin=2.5)
    assert {v.name: v.required for v in got} == req
    status = {v.name: v.status for v in got}
    assert status["aero_gain_margin"] == "pass"  # 5 dB >= 2 dB
    assert status["slosh1.phase_stabilised"] == "pass"  # 40° >= 17°
    assert status["bend2.phase_stabilised"] == "fail"  # −8° < 17°
    assert status["delay_margin"] == "fail"  # 0.03 s < 0.04 s


def test_a_dispersed_requirement_of_zero_is_a_requirement():
    crit = Criteria(dispersed_gain_margin_db=0.0, dispersed_phase_margin_deg=0.0)
    got = {v.name: v for v in evaluate_criteria(_classified(), crit, stable=True, dispersed=True)}
    assert got["rigid_gain_margin"].required == 0.0 and got["rigid_gain_margin"].passed
    assert got["rigid_phase_margin"].required == 0.0
    assert got["bend2.phase_stabilised"].required == 0.0 and got["bend2.phase_stabilised"].failed


def test_unstable_loop_fails_once_and_describes_the_rest():
    got = evaluate_criteria(_classified(), CRIT, stable=False, delay_margin=0.04,
                            disk_gain_margin_db=2.4)  # fmt: skip
    first, rest = got[0], got[1:]
    assert (first.name, first.value, first.status) == ("closed_loop_stable", 0.0, "fail")
    assert first.note == "closed loop unstable: the other numbers are descriptive"
    want = {r[0]: r for r in NOMINAL[1:]}
    for v in rest:
        assert v.status == "descriptive" and not v.passed and not v.failed
        note = want[v.name][5]
        tail = "closed loop unstable: descriptive only"
        assert v.note == (note + "; " + tail if note else tail)
        assert v.value == pytest.approx(want[v.name][1], nan_ok=True)


def test_without_a_rigid_crossover_the_rigid_margins_fail_as_undetermined():
    c = _classified(rigid_crossover=None, rigid_phase_margin_deg=None, aero_gain_margin_db=None,
                    rigid_gain_margin_db=None, modes=(),
                    flex=ItemMargin(None, None, None, None, 0))  # fmt: skip
    got = evaluate_criteria(c, CRIT, stable=True)
    _same(_rows(got), [
        ("closed_loop_stable", 1.0, 1.0, "-", "pass", ""),
        ("aero_gain_margin", NAN, 5.5, "dB", "fail", "undetermined: no rigid gain crossover found"),
        ("rigid_gain_margin", NAN, 4.5, "dB", "fail",
         "undetermined: no rigid gain crossover found"),
        ("rigid_phase_margin", NAN, 31.0, "deg", "fail", "no rigid gain crossover found"),
    ])  # fmt: skip


@pytest.mark.parametrize(
    "above, value, status, note",
    [
        (0, INF, "pass", "no phase crossover above the rigid crossover: infinite gain-increase"
                         " margin"),
        (2, NAN, "n/a", "n/a: every phase crossover above the rigid crossover lies in a mode"
                        " lobe and is judged with that mode"),
    ],
)  # fmt: skip
def test_rigid_gain_margin_without_a_rigid_phase_crossover(above, value, status, note):
    c = _classified(rigid_gain_margin_db=None, aero_gain_margin_db=None, modes=(),
                    phase_crossovers_above_crossover=above)  # fmt: skip
    got = {v.name: v for v in evaluate_criteria(c, CRIT, stable=True)}
    v = got["rigid_gain_margin"]
    assert (v.required, v.unit, v.status, v.note) == (4.5, "dB", status, note)
    assert v.value == value or (math.isnan(v.value) and math.isnan(value))
    a = got["aero_gain_margin"]
    assert (a.status, math.isnan(a.value), a.required, a.unit) == ("n/a", True, 5.5, "dB")
    assert a.note == ("n/a: no phase crossover with |L| > 1 below the rigid crossover (no gain"
                      " reduction destabilises the loop)")  # fmt: skip


def test_integrator_states_an_infinite_aero_margin():
    got = {v.name: v for v in evaluate_criteria(_classified(aero_gain_margin_db=INF), CRIT,
                                                 stable=True)}  # fmt: skip
    v = got["aero_gain_margin"]
    assert (v.value, v.status, v.note) == (INF, "pass", "integrator at DC: infinite gain margin at"
                                                        " ω = 0")  # fmt: skip


@pytest.mark.parametrize(
    "value, status, note",
    [
        (NAN, "fail", "delay margin not found; margin not found"),
        (INF, "pass", ""),  # no gain crossover: no delay destabilises the loop
        (0.039, "fail", ""),
    ],
)
def test_delay_margin_verdict(value, status, note):
    got = evaluate_criteria(None, CRIT, stable=True, delay_margin=value)
    assert [v.name for v in got][-1] == "delay_margin"
    v = got[-1]
    assert (v.required, v.unit, v.status, v.note) == (0.04, "s", status, note)


def test_without_classified_margins_every_margin_criterion_fails_as_absent():
    """No false pass: margins that were never classified fail; criteria without a value given
    (delay, disk) are not listed."""
    absent = "not classified: no margin to judge"
    got = evaluate_criteria(None, CRIT, stable=True, disk_gain_margin_db=NAN)
    _same(_rows(got), [
        ("closed_loop_stable", 1.0, 1.0, "-", "pass", ""),
        ("aero_gain_margin", NAN, 5.5, "dB", "fail", absent),
        ("rigid_gain_margin", NAN, 4.5, "dB", "fail", absent),
        ("rigid_phase_margin", NAN, 31.0, "deg", "fail", absent),
        ("disk_gain_margin", NAN, 2.5, "dB", "fail", "margin not found"),
    ])  # fmt: skip
    dispersed = evaluate_criteria(None, CRIT, stable=True, dispersed=True)
    assert [v.required for v in dispersed] == [1.0, 2.0, 2.0, 17.0]


def test_a_missing_mode_margin_fails_with_its_reason():
    c = _classified(modes=(_mode("bend1", "bending", "gain", NAN),))
    v = next(x for x in evaluate_criteria(c, CRIT, stable=True) if x.name.startswith("bend1"))
    assert (v.name, v.status, v.note) == ("bend1.gain_stabilised", "fail", "margin not found")


def test_criteria_must_be_a_criteria():
    with pytest.raises(AnalysisError, match="criteria must be a rocketlin Criteria; got dict"):
        evaluate_criteria(None, {"phase_margin_deg": 30.0}, stable=True)


def test_verdict_status_defaults_from_passed_and_is_checked():
    assert CriterionVerdict("x", 1.0, 0.0, "dB", True).status == "pass"
    v = CriterionVerdict("x", 1.0, 2.0, "dB", False)
    assert v.status == "fail" and v.failed
    assert not CriterionVerdict("x", NAN, 2.0, "dB", False, "n/a: rule", "n/a").failed
    with pytest.raises(AnalysisError, match="verdict status must be pass, fail, n/a or"
                                            " descriptive; got 'ok'"):  # fmt: skip
        CriterionVerdict("x", 1.0, 2.0, "dB", True, "", "ok")


def test_values_are_floats():
    got = evaluate_criteria(_classified(), CRIT, stable=True, delay_margin=np.float32(0.05))
    assert all(type(v.value) is float and type(v.required) is float for v in got)
