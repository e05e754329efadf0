"""Engineer classification of margins on the loop's own modes.

Every loop here is constructed so the truth is known (tests/analysis/modeloops.py), and every
margin is compared with a dense brute-force evaluation of |L| and ∠L done in the test by batched
LU solves (independent of the code's modal evaluation and of its crossing search).
"""

import dataclasses

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from rocketlin import AnalysisError
from rocketlin.analysis import LoopMode, LoopModes, stability_margins
from rocketlin.analysis.classify import ClassifiedMargins, evaluate_criteria
from rocketlin.analysis.vehicle import SliceMargins
from rocketlin.report.tables import margin_rows
from rocketlin.vehicle.model import Criteria, FEMBody, ModeSet

from .flexloops import brute_force_crossings, dense_response, flex_loop
from .modeloops import coupling_for, named_loop

MU_A, MU_C, KP, KD = 1.2, 3.5, 1.49, 0.69
LP = (30.0, 0.6)
ITEMS = {"drift", "rigid", "aero", "flex"}


def resp_of(sys):
    return lambda w: dense_response(sys.A, sys.B, sys.C, sys.D, np.atleast_1d(w))


def margins(sys, modes, criteria=None, drift=0.0):
    return stability_margins(
        sys, modes=LoopModes(tuple(modes), drift_frequency=drift), criteria=criteria or Criteria()
    )


def _refine_max(fun, a, b):
    """Scalar bounded Brent search (scipy) for the maximum of fun on [a, b]."""
    r = minimize_scalar(lambda x: -fun(x), bounds=(a, b), method="bounded",
                        options={"xatol": 1e-13 * b})  # fmt: skip
    return r.x, -r.fun


def brute_local_maxima(resp, lo, hi, n=4001):
    """Local maxima of |L| on [lo, hi]: dense grid, then Brent refinement of each."""
    w = np.linspace(lo, hi, n)
    mag = np.abs(resp(w))
    i = np.flatnonzero((mag[1:-1] > mag[:-2]) & (mag[1:-1] > mag[2:])) + 1
    peaks = [_refine_max(lambda x: abs(resp(x)[0]), w[k - 1], w[k + 1]) for k in i]
    return np.array([p[0] for p in peaks]), np.array([p[1] for p in peaks]), w, mag


def brute_lobe_phase_margin(resp, lo, hi, n=4001):
    """The signed lobe phase margin by the module's rule, from dense evaluation of the lobe.

    Arcs with |L| ≥ 1: grid sign changes refined by brentq. An arc whose unwrapped phase passes
    −180° + k·360° between its ends encircles: −(distance of the nearer end); otherwise the
    smallest distance to the critical phases on the arc (grid minimum refined by Brent).
    """
    w = np.linspace(lo, hi, n)
    f = np.abs(resp(w)) - 1.0
    cuts = [brentq(lambda x: abs(resp(x)[0]) - 1.0, w[k], w[k + 1], xtol=1e-15, rtol=1e-15)
            for k in np.flatnonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0)]  # fmt: skip
    edges = [lo, *cuts, hi]
    best = np.inf

    def dist(x):
        p = (np.degrees(np.angle(resp(x))) + 180.0) % 360.0
        return np.minimum(p, 360.0 - p)

    for a, b in zip(edges[:-1], edges[1:], strict=False):
        if abs(resp(np.sqrt(a * b))[0]) < 1.0:
            continue
        x = np.linspace(a, b, 2001)
        ph = np.degrees(np.unwrap(np.angle(resp(x))))
        crit = -180.0 + 360.0 * np.arange(-4, 5)
        inside = crit[(crit >= min(ph[0], ph[-1])) & (crit <= max(ph[0], ph[-1]))]
        if inside.size:
            m = -min(np.min(np.abs(ph[0] - inside)), np.min(np.abs(ph[-1] - inside)))
        else:
            d = dist(x)
            k = int(np.argmin(d))
            m = d[k]
            if 0 < k < x.size - 1:
                m = min(m, -_refine_max(lambda y: -dist(y)[0], x[k - 1], x[k + 1])[1])
        best = min(best, m)
    return best


def assert_every_crossing_judged(rep):
    cl = rep.classified
    names = {m.name for m in cl.modes}
    assert len(cl.categories) == len(rep.crossings.all)
    assert set(cl.categories) <= ITEMS | names


# ------------------------------------------------------------------ must show: constructed loops
def test_slosh_loaded_resonance_off_its_data_frequency():
    ws, shift = 4.5, 1.12
    big = shift * ws
    sys = named_loop(mu_alpha=MU_A, mu_c=MU_C, kp=3.0, kd=0.9, lowpass=LP,
                     slosh=[("slosh.t1", ws, 0.005, 1.0, coupling_for(MU_A, ws, big))])  # fmt: skip
    rep = margins(sys, [LoopMode("slosh.t1", "slosh", ws, 0.005)])
    (m,) = rep.classified.modes
    # the loaded resonance is the coupled pole (closed form of the undamped pair, ζ = 0.005)
    assert m.loaded_frequency == pytest.approx(big, rel=2e-4)
    assert m.participation > 0.5
    # the peak is the true local maximum of |L| near it, 12 % above the data frequency
    wmax, mmax, _, _ = brute_local_maxima(resp_of(sys), 0.95 * big, 1.05 * big)
    assert wmax.size == 1
    assert m.peak_frequency == pytest.approx(wmax[0], rel=1e-6)
    assert m.peak_db == pytest.approx(20 * np.log10(mmax[0]), abs=1e-7)
    assert m.peak_frequency > 1.1 * ws  # outside a ±10 % band around the data frequency
    assert m.stabilisation == "phase"
    assert m.margin == pytest.approx(brute_lobe_phase_margin(resp_of(sys), *m.band), abs=2e-3)
    assert_every_crossing_judged(rep)


@pytest.mark.parametrize("coupling", [0.01, 0.05])
def test_slosh_lobe_at_the_rigid_crossover_keeps_the_rigid_margins(coupling):
    """Slosh 5 % below the rigid crossover wc0 of the slosh-free loop, its lobe reaching wc0.

    Weak coupling: L keeps a single gain crossover, which must stay the rigid crossover (a band
    around the slosh frequency used to swallow it). Strong coupling: the lobe adds a rising and
    a falling 0 dB crossing; the rigid crossover is then the falling one outside the lobe.
    """
    rigid = named_loop(mu_alpha=MU_A, mu_c=MU_C, kp=KP, kd=KD, lowpass=LP)
    grid = np.linspace(0.5, 6.0, 20001)
    (wc0,) = brute_force_crossings(rigid.A, rigid.B, rigid.C, rigid.D, omega=grid)[0]
    ws = 0.95 * wc0
    sys = named_loop(mu_alpha=MU_A, mu_c=MU_C, kp=KP, kd=KD, lowpass=LP,
                     slosh=[("slosh.t1", ws, 0.005, 1.0, coupling * coupling_for(MU_A, ws, wc0))])  # fmt: skip
    rep = margins(sys, [LoopMode("slosh.t1", "slosh", ws, 0.005)])
    cl = rep.classified
    (m,) = cl.modes
    wg, _ = brute_force_crossings(sys.A, sys.B, sys.C, sys.D, omega=grid)
    resp = resp_of(sys)
    assert 0.9 * wc0 < m.peak_frequency < wc0  # the slosh lobe sits just below the crossover
    if coupling < 0.02:
        assert wg.size == 1
        truth = wg[0]
    else:
        assert wg.size == 3
        eps = 1e-6
        falling = [w for w in wg if abs(resp(w * (1 + eps))[0]) < abs(resp(w * (1 - eps))[0])]
        outside = [w for w in falling if not (m.band[0] <= w <= m.band[1])]
        assert len(outside) == 1
        truth = outside[0]
    assert cl.rigid_crossover.frequency == pytest.approx(truth, rel=1e-9)
    wc = cl.rigid_crossover.frequency
    assert not (m.band[0] <= wc <= m.band[1])  # the slosh lobe never owns the crossover
    lv = resp(truth)[0]
    assert cl.rigid_phase_margin_deg == pytest.approx(180 + np.degrees(np.angle(lv)), abs=1e-7)
    v = {x.name: x for x in rep.verdicts}
    assert v["rigid_phase_margin"].status == "pass"
    for name in ("aero_gain_margin", "rigid_gain_margin"):
        assert v[name].status == "pass" and np.isfinite(v[name].value)
    assert m.stabilisation == "phase"
    assert m.margin == pytest.approx(brute_lobe_phase_margin(resp, *m.band), abs=2e-3)
    assert_every_crossing_judged(rep)
    assert sum(k == "slosh.t1" for k in cl.categories) == wg.size - 1


def test_two_overlapping_bending_lobes_each_judged_at_its_own_peak():
    bend = [("b1", 15.0, 0.02, 2.0), ("b2", 15.8, 0.02, 1.5)]
    sys = named_loop(mu_alpha=MU_A, mu_c=MU_C, kp=KP, kd=KD, lowpass=LP, bending=bend)
    rep = margins(sys, [LoopMode(n, "bending", w, z) for n, w, z, _ in bend])
    b1, b2 = rep.classified.modes
    # uncoupled modes: the loaded resonance is exactly the data frequency
    assert b1.loaded_frequency == pytest.approx(15.0, rel=1e-9)
    assert b2.loaded_frequency == pytest.approx(15.8, rel=1e-9)
    wmax, mmax, w, mag = brute_local_maxima(resp_of(sys), 13.0, 18.0)
    assert wmax.size == 2  # two local maxima: two lobes
    for m, wp, mp in zip((b1, b2), wmax, mmax, strict=True):
        assert m.peak_frequency == pytest.approx(wp, rel=1e-6)
        assert m.peak_db == pytest.approx(20 * np.log10(mp), abs=1e-7)
    # ownership: the lobes meet at the valley between the two peaks
    between = (w > wmax[0]) & (w < wmax[1])
    valley = w[between][np.argmin(mag[between])]
    assert b1.band[1] == pytest.approx(valley, rel=1e-4)
    assert b2.band[0] == b1.band[1]
    for m in (b1, b2):
        assert m.stabilisation == "phase"
        assert m.margin == pytest.approx(brute_lobe_phase_margin(resp_of(sys), *m.band), abs=2e-3)
    assert_every_crossing_judged(rep)


@pytest.mark.parametrize("order", [("t1", "t2"), ("t2", "t1")])
def test_equal_frequency_tanks_share_one_lobe_judged_once(order):
    """Two tanks with one data frequency ω_s (lox1/fuel1 of a stage): the loop has one coupled
    pair at Ω (its k·a = Σ k_s a_s, closed form) and one uncoupled pair at ω_s whose residue is
    zero (equal damping: the antisymmetric combination is uncontrollable). One peak of |L|, one
    lobe: it belongs to the tank that participates most in the coupled pair (the larger k·a),
    whatever the mode order; the other tank is n/a, naming the owner; no crossing lost or
    counted twice."""
    ws, big = 4.5, 1.02 * 4.5
    ka = coupling_for(MU_A, ws, big)
    tanks = {"t1": 0.65 * ka, "t2": 0.35 * ka}  # t1 couples more: it owns the coupled pair
    sys = named_loop(mu_alpha=MU_A, mu_c=MU_C, kp=3.0, kd=0.9, lowpass=LP,
                     slosh=[(f"slosh.{n}", ws, 0.005, 1.0, tanks[n]) for n in order])  # fmt: skip
    rep = margins(sys, [LoopMode(f"slosh.{n}", "slosh", ws, 0.005) for n in order])
    by = {m.name: m for m in rep.classified.modes}
    own, other = by["slosh.t1"], by["slosh.t2"]
    assert own.loaded_frequency == pytest.approx(big, rel=2e-4)  # the coupled pair
    assert other.loaded_frequency == pytest.approx(ws, rel=1e-6)  # the uncoupled pair
    resp = resp_of(sys)
    wmax, mmax, _, _ = brute_local_maxima(resp, 0.9 * ws, 1.1 * ws, n=20001)
    assert wmax.size == 1  # one peak for two tanks
    assert own.peak_frequency == pytest.approx(wmax[0], rel=1e-6)
    assert own.peak_db == pytest.approx(20 * np.log10(mmax[0]), abs=1e-7)
    assert own.band[0] < wmax[0] < own.band[1]
    if own.stabilisation == "phase":
        assert own.margin == pytest.approx(brute_lobe_phase_margin(resp, *own.band), abs=2e-3)
    else:
        assert own.margin == pytest.approx(-20 * np.log10(mmax[0]), abs=1e-7)
    assert other.stabilisation == "none" and "shares the lobe of slosh.t1" in other.note
    v = {x.name: x for x in rep.verdicts}
    assert v["slosh.t2.gain_stabilised"].status == "n/a"
    assert "slosh.t1" in v["slosh.t2.gain_stabilised"].note
    # every brute-force crossing inside the shared lobe is the owner's, once
    wg, wp = brute_force_crossings(sys.A, sys.B, sys.C, sys.D,
                                   omega=np.linspace(0.05, 200.0, 400001), floor=1e-4)  # fmt: skip
    cl = rep.classified
    found = np.sort([c.frequency for c in rep.crossings.all if c.frequency > 0])
    np.testing.assert_allclose(found, np.sort(np.concatenate([wg, wp])), rtol=1e-9)
    inside = [k for c, k in zip(rep.crossings.all, cl.categories, strict=True)
              if own.band[0] <= c.frequency <= own.band[1]]  # fmt: skip
    assert inside and set(inside) == {"slosh.t1"}
    assert "slosh.t2" not in cl.categories
    assert_every_crossing_judged(rep)


def test_encircling_lobe_has_a_negative_phase_margin():
    sys = named_loop(mu_alpha=MU_A, mu_c=MU_C, kp=KP, kd=KD, lowpass=LP,
                     bending=[("b1", 15.0, 0.005, -2.0)])  # fmt: skip
    rep = margins(sys, [LoopMode("b1", "bending", 15.0, 0.005)])
    (m,) = rep.classified.modes
    ref = brute_lobe_phase_margin(resp_of(sys), *m.band)
    assert ref < 0  # the brute-force arc straddles −180°
    assert m.margin == pytest.approx(ref, abs=2e-3)
    # the lobe's own 0 dB crossings: the margin is the nearer end's distance to −180°
    wg, _ = brute_force_crossings(sys.A, sys.B, sys.C, sys.D, omega=np.linspace(12, 18, 60001))
    ends = 180 + np.degrees(np.angle(resp_of(sys)(wg)))
    assert m.margin == pytest.approx(-np.min(np.abs(ends)), abs=1e-7)
    assert not rep.stable
    v = next(x for x in rep.verdicts if x.name == "b1.phase_stabilised")
    assert v.value < 0 and v.status == "descriptive" and "encircles" in v.note


def test_phase_crossover_between_two_mode_lobes_is_judged():
    bend = [("b1", 15.0, 0.005, 0.3), ("b2", 48.0, 0.005, -0.2)]
    sys = named_loop(mu_alpha=MU_A, mu_c=MU_C, kp=KP, kd=3.0, lowpass=LP, bending=bend)
    rep = margins(sys, [LoopMode(n, "bending", w, z) for n, w, z, _ in bend])
    b1, b2 = rep.classified.modes
    _, wp = brute_force_crossings(sys.A, sys.B, sys.C, sys.D, omega=np.linspace(0.01, 80, 80001))
    gap = wp[(wp > b1.band[1]) & (wp < b2.band[0])]
    assert gap.size == 1
    gm = -20 * np.log10(abs(resp_of(sys)(gap)[0]))
    assert 2.0 < gm < 6.0  # a real, too small gain margin between the lobes
    v = {x.name: x for x in rep.verdicts}
    assert v["rigid_gain_margin"].value == pytest.approx(gm, abs=1e-9)
    assert v["rigid_gain_margin"].status == "fail"
    assert not rep.passed
    assert_every_crossing_judged(rep)


def test_type1_loop_states_an_infinite_dc_gain_margin():
    sys = named_loop(mu_alpha=-1.0, mu_c=MU_C, kp=KP, kd=KD, ki=0.5, lowpass=LP)
    rep = margins(sys, [])
    cl = rep.classified
    assert cl.integrator
    assert cl.aero_gain_margin_db == np.inf
    v = {x.name: x for x in rep.verdicts}
    assert v["aero_gain_margin"].status == "pass" and "integrator" in v["aero_gain_margin"].note
    # no finite "margin" at ω = 0, where |L| is infinite
    assert not any(c.frequency == 0.0 and np.isfinite(c.margin) for c in rep.crossings.phase)
    wg, wp = brute_force_crossings(sys.A, sys.B, sys.C, sys.D, omega=np.linspace(1e-3, 60, 60001))
    assert cl.rigid_crossover.frequency == pytest.approx(wg.max(), rel=1e-10)
    assert cl.rigid_gain_margin_db == pytest.approx(
        -20 * np.log10(abs(resp_of(sys)(wp[wp > wg.max()][0])[0])), abs=1e-8
    )


def test_type1_aero_unstable_loop_keeps_its_finite_aero_margin():
    sys = named_loop(mu_alpha=MU_A, mu_c=MU_C, kp=KP, kd=KD, ki=0.3, lowpass=LP)
    rep = margins(sys, [])
    cl = rep.classified
    _, wp = brute_force_crossings(sys.A, sys.B, sys.C, sys.D, omega=np.linspace(1e-3, 5, 100001))
    low = wp[wp < cl.rigid_crossover.frequency]
    assert low.size == 1
    assert cl.aero_frequency == pytest.approx(low[0], rel=1e-10)
    assert cl.aero_gain_margin_db == pytest.approx(20 * np.log10(abs(resp_of(sys)(low)[0])),
                                                   abs=1e-8)  # fmt: skip


def test_unstable_loop_names_its_cause_first():
    ws = 4.5
    sys = named_loop(mu_alpha=MU_A, mu_c=MU_C, kp=3.0, kd=0.9, lowpass=LP,
                     slosh=[("slosh.t1", ws, 0.005, 1.0, coupling_for(MU_A, ws, 1.12 * ws))],
                     bending=[("b1", 15.0, 0.005, -2.0), ("b2", 48.0, 0.005, -0.5)])  # fmt: skip
    modes = [LoopMode("slosh.t1", "slosh", ws, 0.005), LoopMode("b1", "bending", 15.0, 0.005),
             LoopMode("b2", "bending", 48.0, 0.005)]  # fmt: skip
    rep = margins(sys, modes)
    lam = np.linalg.eigvals(sys.A - sys.B @ sys.C)  # independent closed loop (D = 0)
    bad = lam[(lam.real > 0) & (lam.imag > 0)]
    assert bad.size == 1
    (u,) = rep.classified.instability
    assert u.pole == pytest.approx(bad[0], rel=1e-8)
    assert u.item == "b1" and "b1" in u.explanation and "encircles" in u.explanation
    # the named lobe does encircle: its margin by the dense brute force is negative, and equal
    b1 = next(m for m in rep.classified.modes if m.name == "b1")
    ref = brute_lobe_phase_margin(resp_of(sys), *b1.band)
    assert ref < 0 and b1.margin == pytest.approx(ref, abs=2e-3)
    assert b1.band[0] <= u.frequency <= b1.band[1]
    sm = SliceMargins("test", "s", 0.0, "pitch", rep, None)
    rows = margin_rows(sm)
    assert rows[0].item == "unstable pole" and "b1" in rows[0].note
    others = [v for v in rep.verdicts if v.name != "closed_loop_stable"]
    assert others and all(v.status in ("descriptive", "n/a") for v in others)
    assert next(v for v in rep.verdicts if v.name == "closed_loop_stable").status == "fail"


# ------------------------------------------------------------------ frequency uncertainty
def _pair_terms(sys):
    """Partial fractions of L by numpy: poles λ_i and residues r_i (independent of the code)."""
    lam, V = np.linalg.eig(sys.A)
    W = np.linalg.inv(V)
    r = (sys.C @ V)[0] * (W @ sys.B)[:, 0]
    return lam, r


def test_mode_frequency_uncertainty_worst_case():
    bend = [("b1", 15.0, 0.005, 0.8), ("b2", 48.0, 0.005, -0.5)]
    sys = named_loop(mu_alpha=MU_A, mu_c=MU_C, kp=KP, kd=KD, lowpass=LP, bending=bend)
    crit = Criteria(bending_frequency_uncertainty=0.1)
    rep = margins(sys, [LoopMode(n, "bending", w, z) for n, w, z, _ in bend], crit)
    b2 = rep.classified.modes[1]
    assert b2.stabilisation == "gain" and b2.uncertainty == 0.1
    lam, r = _pair_terms(sys)
    j = np.argmin(np.abs(lam - (-0.005 * 48 + 1j * 48 * np.sqrt(1 - 0.005**2))))
    base = resp_of(sys)

    def worst_peak_db(delta):
        s = 1 + delta

        def mag(w):
            x = 1j * np.atleast_1d(w)
            t0 = r[j] / (x - lam[j]) + np.conj(r[j]) / (x - np.conj(lam[j]))
            t1 = r[j] * s / (x - s * lam[j]) + np.conj(r[j]) * s / (x - s * np.conj(lam[j]))
            return np.abs(base(np.atleast_1d(w)) - t0 + t1)

        w = np.linspace(0.97 * 48 * s, 1.03 * 48 * s, 2001)
        k = int(np.argmax(mag(w)))
        return 20 * np.log10(_refine_max(lambda y: mag(y)[0], w[k - 1], w[k + 1])[1])

    grid = np.linspace(-0.1, 0.1, 41)
    ref = min(-worst_peak_db(d) for d in grid)
    assert b2.worst_margin <= b2.margin
    assert b2.worst_margin <= ref + 1e-6
    assert b2.worst_margin == pytest.approx(ref, abs=0.02)
    assert -worst_peak_db(0.0) == pytest.approx(b2.margin, abs=1e-6)
    v = next(x for x in rep.verdicts if x.name == "b2.gain_stabilised")
    assert v.value == b2.worst_margin and "nominal" in v.note
    with pytest.raises(AnalysisError, match="uncertainty"):
        margins(sys, [LoopMode("b1", "bending", 15.0)], Criteria(slosh_frequency_uncertainty=1.5))


# ------------------------------------------------------------------ no false pass
def test_missing_required_margins_fail_with_their_reason():
    empty = ClassifiedMargins(None, None, None, None, None, None, (), (), ())
    vs = {v.name: v for v in evaluate_criteria(empty, Criteria(), stable=True,
                                              delay_margin=np.nan, disk_gain_margin_db=np.nan)}  # fmt: skip
    for name in ("aero_gain_margin", "rigid_gain_margin", "rigid_phase_margin", "delay_margin",
                 "disk_gain_margin"):  # fmt: skip
        assert vs[name].status == "fail" and not vs[name].passed and vs[name].note
    assert "no rigid gain crossover" in vs["aero_gain_margin"].note
    for v in vs.values():
        if not np.isfinite(v.value) and v.value != np.inf:
            assert v.status != "pass"


def test_not_applicable_criteria_name_their_rule():
    sys = named_loop(mu_alpha=-1.0, mu_c=MU_C, kp=KP, kd=KD, lowpass=LP)  # aero-stable, type 0
    rep = margins(sys, [])
    v = {x.name: x for x in rep.verdicts}
    assert v["aero_gain_margin"].status == "n/a" and not v["aero_gain_margin"].passed
    assert "n/a:" in v["aero_gain_margin"].note and "|L| > 1" in v["aero_gain_margin"].note
    assert rep.passed == all(x.status != "fail" for x in rep.verdicts)


# ------------------------------------------------------------------ unnamed loops and data
MODES = [(4.5, 0.01, 0.3), (15.0, 0.005, 2.0), (48.0, 0.005, -0.5)]  # slosh, bend1, bend2
LOOP = flex_loop(mu_alpha=MU_A, mu_c=MU_C, kp=KP, kd=KD, lowpass=LP, modes=MODES)
INFO = LoopModes((LoopMode("slosh1", "slosh", 4.5, 0.01), LoopMode("bend1", "bending", 15.0, 0.005),
                  LoopMode("bend2", "bending", 48.0, 0.005)))  # fmt: skip


@pytest.fixture(scope="module")
def report():
    return stability_margins(LOOP, modes=INFO, criteria=Criteria())


def test_aero_margin_at_zero_frequency_matches_closed_form(report):
    cl = report.classified
    # actuator and low-pass have unit DC gain: L(0) = K_P (−μ_c/μ_α + Σ g_i/ω_i²) < −1
    l0 = KP * (-MU_C / MU_A + sum(g / w**2 for w, _, g in MODES))
    assert cl.aero_frequency == 0.0
    assert cl.aero_gain_margin_db == pytest.approx(20 * np.log10(abs(l0)), rel=1e-12)


def test_unnamed_loop_identified_by_frequency_and_margins_at_lobes(report):
    """Without state names the nearest lightly damped pole pair is taken (uncoupled: exact)."""

    def dense(w):
        return dense_response(*LOOP, w)

    for m, (w, _, _) in zip(report.classified.modes, MODES, strict=True):
        assert m.loaded_frequency == pytest.approx(w, rel=1e-9)
        wmax, mmax, _, _ = brute_local_maxima(dense, *m.band)
        k = np.argmin(np.abs(wmax - m.peak_frequency))
        assert m.peak_frequency == pytest.approx(wmax[k], rel=1e-6)
        assert m.peak_db == pytest.approx(20 * np.log10(mmax[k]), abs=1e-7)
        if m.stabilisation == "gain":
            assert m.margin == -m.peak_db
        else:
            assert m.margin == pytest.approx(brute_lobe_phase_margin(dense, *m.band), abs=2e-3)
    assert_every_crossing_judged(report)


def test_rigid_margins_match_brute_force(report):
    cl = report.classified
    wg, wp = brute_force_crossings(*LOOP, omega=np.linspace(0.2, 60.0, 60001))
    rigid = wg[wg < 4.0]
    assert cl.rigid_crossover.frequency == pytest.approx(rigid.max(), rel=1e-10)
    pm = 180 + np.degrees(np.angle(dense_response(*LOOP, rigid[-1:])[0]))
    assert cl.rigid_phase_margin_deg == pytest.approx(pm, abs=1e-8)
    lobes = [m.band for m in cl.modes]
    free = [w for w in wp if w > rigid.max() and not any(lo <= w <= hi for lo, hi in lobes)]
    gm = -20 * np.log10(abs(dense_response(*LOOP, np.array(free[:1]))[0]))
    assert cl.rigid_gm_frequency == pytest.approx(free[0], rel=1e-10)
    assert cl.rigid_gain_margin_db == pytest.approx(gm, rel=1e-9)


def test_every_crossing_covered_by_a_verdict_on_random_loops():
    """Property: each crossing's own margin is never better than its item's judged value."""
    rng = np.random.default_rng(12)
    checked = 0
    for _ in range(12):
        nb = int(rng.integers(1, 4))
        ws = np.sort(rng.uniform(8.0, 90.0, nb))
        bend = [
            (f"b{i}", w, rng.uniform(0.003, 0.03), rng.normal(0, 1.5)) for i, w in enumerate(ws)
        ]
        sys = named_loop(mu_alpha=MU_A, mu_c=MU_C, kp=KP * rng.uniform(0.9, 1.4),
                         kd=KD * rng.uniform(0.7, 2.5), lowpass=(rng.uniform(20, 60), 0.6),
                         bending=bend)  # fmt: skip
        rep = margins(sys, [LoopMode(n, "bending", w, z) for n, w, z, _ in bend])
        if not rep.stable:
            continue
        cl = rep.classified
        assert_every_crossing_judged(rep)
        v = {x.name: x for x in rep.verdicts}
        by = {m.name: m for m in cl.modes}
        for c, k in zip(rep.crossings.all, cl.categories, strict=True):
            if k == "aero":
                assert v["aero_gain_margin"].value <= c.magnitude_db + 1e-9
            elif k == "rigid" and c.kind == "gain":
                assert v["rigid_phase_margin"].value <= c.margin + 1e-9
            elif k == "rigid":
                assert v["rigid_gain_margin"].value <= c.margin + 1e-9
            elif k == "flex":
                name = "phase_margin" if c.kind == "gain" else "gain_margin"
                assert v[f"high_frequency_flex.{name}"].value <= c.margin + 1e-9
            else:
                m = by[k]
                if m.stabilisation == "gain":
                    assert m.margin <= c.margin + 1e-9  # −peak ≤ GM of any point of the lobe
                elif c.kind == "gain":
                    assert m.margin <= abs(c.margin) + 1e-9
                elif c.magnitude_db < 0:
                    assert m.gain_margin_db <= c.margin + 1e-9
            checked += 1
        assert all(v.status != "pass" or np.isfinite(v.value) or v.value == np.inf
                   for v in rep.verdicts)  # fmt: skip
    assert checked > 20


def test_drift_crossings_are_flagged_not_rigid(report):
    rep = stability_margins(LOOP, modes=dataclasses.replace(INFO, drift_frequency=1.0))
    cl = rep.classified
    assert [c.frequency for c in cl.drift_crossings] == [0.0]
    assert cl.aero_gain_margin_db is None  # the ω = 0 crossing belongs to the drift loop now
    assert cl.rigid_crossover is not None and cl.rigid_crossover.frequency > 1.0


def test_dispersed_and_custom_criteria():
    rep = stability_margins(LOOP, modes=INFO, criteria=Criteria(flex_phase_margin_deg=5.0))
    bend1 = next(v for v in rep.verdicts if v.name == "bend1.phase_stabilised")
    assert bend1.required == 5.0 and bend1.passed
    rep = stability_margins(LOOP, modes=INFO, criteria=Criteria(), dispersed=True)
    pm = next(v for v in rep.verdicts if v.name == "rigid_phase_margin")
    assert pm.required == Criteria().dispersed_phase_margin_deg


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
