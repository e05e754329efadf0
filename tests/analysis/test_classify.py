"""Engineer classification of margins, checked against dense brute force and closed forms."""

import numpy as np
import pytest

from rocketlin import AnalysisError
from rocketlin.analysis import LoopMode, LoopModes, stability_margins
from rocketlin.vehicle.model import Criteria, FEMBody, ModeSet

from .flexloops import brute_force_crossings, dense_response, flex_loop

MU_A, MU_C, KP, KD = 1.2, 3.5, 1.49, 0.69
MODES = [(4.5, 0.01, 0.3), (15.0, 0.005, 2.0), (48.0, 0.005, -0.5)]  # slosh, bend1, bend2
LOOP = flex_loop(mu_alpha=MU_A, mu_c=MU_C, kp=KP, kd=KD, lowpass=(30.0, 0.6), modes=MODES)
INFO = LoopModes((LoopMode("slosh1", "slosh", 4.5, 0.01), LoopMode("bend1", "bending", 15.0, 0.005),
                  LoopMode("bend2", "bending", 48.0, 0.005)))  # fmt: skip


def dense(w):
    return dense_response(*LOOP, w)


def phase_distance(lv):
    return np.abs((np.degrees(np.angle(lv)) + 360.0) % 360.0 - 180.0)


@pytest.fixture(scope="module")
def report():
    return stability_margins(LOOP, modes=INFO, criteria=Criteria())


def test_aero_margin_at_zero_frequency_matches_closed_form(report):
    cl = report.classified
    # actuator and low-pass have unit DC gain: L(0) = K_P (−μ_c/μ_α + Σ g_i/ω_i²) < −1
    l0 = KP * (-MU_C / MU_A + sum(g / w**2 for w, _, g in MODES))
    assert cl.aero_frequency == 0.0
    assert cl.aero_gain_margin_db == pytest.approx(20 * np.log10(abs(l0)), rel=1e-12)


def test_rigid_margins_match_brute_force(report):
    cl = report.classified
    grid = np.linspace(0.2, 60.0, 200001)
    wg, wp = brute_force_crossings(*LOOP, omega=grid)
    rigid = wg[wg < 4.5 * 0.9]
    assert cl.rigid_crossover.frequency == pytest.approx(rigid.max(), rel=1e-10)
    pm = (180 + np.degrees(np.angle(dense(np.array([rigid.max()]))[0])) + 180) % 360 - 180
    assert cl.rigid_phase_margin_deg == pytest.approx(pm, abs=1e-8)
    # first phase crossover above the crossover outside every mode band
    bands = [(m.band[0], m.band[1]) for m in cl.modes]
    above = [w for w in wp if w > rigid.max() and not any(lo <= w <= hi for lo, hi in bands)]
    gm = -20 * np.log10(abs(dense(np.array([above[0]]))[0]))
    assert cl.rigid_gm_frequency == pytest.approx(above[0], rel=1e-10)
    assert cl.rigid_gain_margin_db == pytest.approx(gm, rel=1e-9)


def test_mode_margins_match_brute_force(report):
    by_name = {m.name: m for m in report.classified.modes}
    assert by_name["bend2"].stabilisation == "gain"
    assert by_name["bend1"].stabilisation == "phase"
    assert by_name["slosh1"].stabilisation == "phase"
    for m in by_name.values():
        w = np.linspace(*m.band, 50001)
        lv = dense(w)
        peak = 20 * np.log10(np.abs(lv).max())
        assert m.peak_db >= peak - 1e-9  # refined peak is at least the grid maximum
        assert m.peak_db == pytest.approx(peak, abs=1e-5)
        if m.stabilisation == "gain":
            assert m.margin == pytest.approx(-m.peak_db)
        else:
            dist = np.where(np.abs(lv) >= 1, phase_distance(lv), np.inf).min()
            assert m.margin <= dist + 1e-9
            assert m.margin == pytest.approx(dist, abs=1e-3)


def test_categories_and_verdicts(report):
    cl = report.classified
    cats = dict(zip([c.frequency for c in report.crossings.all], cl.categories, strict=True))
    assert cats[0.0] == "aero"
    assert cats[cl.rigid_crossover.frequency] == "rigid"
    assert {"slosh1", "bend1", "rigid_gm"} <= set(cl.categories)
    crit = Criteria()
    for v in report.verdicts:
        assert v.passed == (v.value >= v.required)
    names = [v.name for v in report.verdicts]
    assert names[:4] == ["closed_loop_stable", "aero_gain_margin", "rigid_gain_margin",
                         "rigid_phase_margin"]  # fmt: skip
    bend2 = next(v for v in report.verdicts if v.name == "bend2.gain_stabilised")
    assert bend2.required == crit.flex_gain_margin_db and bend2.unit == "dB"
    slosh = next(v for v in report.verdicts if v.name == "slosh1.phase_stabilised")
    assert slosh.required == crit.slosh_phase_margin_deg


def test_dispersed_and_custom_criteria():
    rep = stability_margins(LOOP, modes=INFO, criteria=Criteria(flex_phase_margin_deg=5.0))
    bend1 = next(v for v in rep.verdicts if v.name == "bend1.phase_stabilised")
    assert bend1.required == 5.0 and bend1.passed
    rep = stability_margins(LOOP, modes=INFO, criteria=Criteria(), dispersed=True)
    pm = next(v for v in rep.verdicts if v.name == "rigid_phase_margin")
    assert pm.required == Criteria().dispersed_phase_margin_deg


def test_drift_crossings_are_flagged_not_rigid():
    rep = stability_margins(LOOP, modes=LoopModes(INFO.modes, drift_frequency=1.0))
    cl = rep.classified
    assert [c.frequency for c in cl.drift_crossings] == [0.0]
    assert cl.aero_gain_margin_db is None  # the ω = 0 crossing belongs to the drift loop now
    assert cl.rigid_crossover is not None and cl.rigid_crossover.frequency > 1.0


def test_loop_modes_from_vehicle_mode_set():
    ms = ModeSet(frequencies=np.array([15.0, 48.0]), damping=np.array([0.005, 0.004]),
                 stations=("gimbal",), shapes=np.zeros((1, 6, 2)), labels=("b1", "b2"),
                 body=FEMBody(includes_slosh=False, includes_engines=False))  # fmt: skip
    lm = LoopModes.from_mode_set(
        ms, slosh=(LoopMode("s1", "slosh", 4.5, 0.01),), drift_frequency=0.1
    )
    assert [m.name for m in lm.modes] == ["b1", "b2", "s1"]
    assert lm.modes[1].damping == 0.004 and lm.drift_frequency == 0.1


def test_bad_mode_information():
    with pytest.raises(AnalysisError, match="kind"):
        LoopMode("x", "flutter", 10.0)
    with pytest.raises(AnalysisError, match="frequency"):
        LoopMode("x", "bending", -1.0)
    with pytest.raises(AnalysisError, match="distinct"):
        LoopModes((LoopMode("a", "bending", 1.0), LoopMode("a", "slosh", 2.0)))
    with pytest.raises(AnalysisError, match="criteria"):
        stability_margins(LOOP, modes=INFO, criteria={"phase_margin_deg": 30})
