"""The design layer against the exact sampled loop (rocketlin.design.sampled).

Independent references: the discrete loop built in the tests from ``scipy.signal.cont2discrete``
matrices (ZOH sub-steps for the fractional computation delay, bilinear law;
:func:`tests.sampled.test_sampled_loops._reference_loop`), and eigenvalues of discrete closed-loop
matrices assembled by hand from it or from the exact loop's own matrices.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from rocketlin.analysis import prepare_loop
from rocketlin.blocks import filter_at, gains_at
from rocketlin.design import DesignLaw, loop_channels, loop_response
from rocketlin.design.sampled import prototype_channels, warped_frequency
from rocketlin.design.surrogate import closed_loop_growth
from rocketlin.errors import ModelError
from rocketlin.loops import LoopOptions, tvc_loop

from .test_sampled_loops import HEAVY, MAXQ, QUICKSTART, _reference_loop, _vehicle

EXACT = LoopOptions(sampling="exact")
HALF = LoopOptions(sampling="half_period")


def _flying(vehicle, s, gains, filters=None):
    """``vehicle`` flying fixed ``gains`` (and ``filters``) on pitch."""
    ctl = vehicle.controller
    ctl = dataclasses.replace(
        ctl,
        axes={**ctl.axes, "pitch": gains},
        schedule=None,
        filters=tuple(filter_at(f, s.t) for f in ctl.filters) if filters is None else filters,
    )
    return dataclasses.replace(vehicle, controller=ctl)


def _law(vehicle, s):
    ctl = vehicle.controller
    return DesignLaw(gains_at(ctl, "pitch", t=s.t, outside="hold"), ctl.filters)


def _reference_eigenvalues(ref) -> np.ndarray:
    """Closed-loop eigenvalues of the cont2discrete reference: u = K(z)·y (the law carries the
    negative-feedback sign), no direct feedthrough from u to y."""
    pa, pb, pcm, ka, kb, kc, kd = ref.matrices
    acl = np.block([[pa + pb @ kd @ pcm, pb @ kc], [kb @ pcm, ka]])
    return np.linalg.eigvals(acl)


def _exact_loop_eigenvalues(loop) -> np.ndarray:
    """Closed-loop eigenvalues of an exact sampled TVCLoop, its whole frames as a shift register."""
    sys = loop.system
    A, B, C, D = (np.asarray(x, dtype=float) for x in (sys.A, sys.B, sys.C, sys.D))
    m = int(round(loop.delay / sys.dt))
    n = A.shape[0]
    if m:
        last = np.zeros((1, m))
        last[0, -1] = 1.0
        e1 = np.zeros((m, 1))
        e1[0, 0] = 1.0
        A = np.block([[A, B @ last], [np.zeros((m, n)), np.eye(m, k=-1)]])
        C = np.hstack([C, D @ last])
        B = np.vstack([np.zeros((n, 1)), e1])
        D = np.zeros((1, 1))
    return np.linalg.eigvals(A - B @ C / (1.0 + D[0, 0]))


def test_sampled_channels_equal_the_cont2discrete_reference_with_a_folded_mode():
    """25 Hz, 10 ms computation delay (a quarter frame), plain Tustin: the design's L(e^{jωT})
    on its grid equals the brute-force discrete loop; bend2 (99 rad/s) is carried at its alias
    2π·25 − ω, and the grid stops below the Nyquist frequency."""
    v = _vehicle(25.0, sampling="exact", discretisation="tustin")
    period = 1 / 25.0
    ch = loop_channels(v, MAXQ)
    assert ch.sample_period == pytest.approx(period) and not ch.prewarp
    assert ch.delay == 0.0  # 10 ms < one frame: the fraction is inside the discrete channels
    assert 0 < ch.omega.min() and ch.omega.max() < np.pi / period
    folded = {m.name: m.frequency for m in ch.modes.modes}
    data = {m.name: m.frequency for m in loop_channels(v, MAXQ, options=HALF).modes.modes}
    assert data["bend2.pitch"] > np.pi / period
    assert folded["bend2.pitch"] == pytest.approx(2 * np.pi / period - data["bend2.pitch"])
    ref, _, _ = _reference_loop(_flying(v, MAXQ, _law(v, MAXQ).gains), MAXQ, "pitch", period, 1)
    lv = loop_response(ch, _law(v, MAXQ))
    lr = ref(ch.omega)
    np.testing.assert_allclose(lv, lr, rtol=1e-7, atol=1e-9 * np.abs(lr).max())
    # H_k(z = 1): the loop at ω → 0 (the lowpass and the notch have unit DC gain)
    g = _law(v, MAXQ).gains
    l0 = g.kp * ch.H0[0] + g.kd * ch.H0[1]
    assert l0 == pytest.approx(ref(np.array([1e-9]))[0].real, rel=1e-6)
    # the T/2 channels are a different loop there: the folded bend2 lobe is missing
    lh = loop_response(loop_channels(v, MAXQ, options=HALF), _law(v, MAXQ), ch.omega)
    near = np.abs(ch.omega - folded["bend2.pitch"]) < 0.05 * folded["bend2.pitch"]
    assert np.max(np.abs(np.log(np.abs(lr[near]) / np.abs(lh[near])))) > np.log(2.0)


def test_sampled_channels_with_prewarped_filters_and_whole_frames_equal_the_exact_loop():
    """Heavy launcher at 50 Hz: 20 ms transport delay = one whole frame (z^-1 as the channels'
    delay), filters prewarped at their characteristic frequencies (the vehicle's choice)."""
    s = HEAVY.slices[3]
    v = dataclasses.replace(HEAVY, controller=dataclasses.replace(HEAVY.controller,
                                                                  sampling="exact"))  # fmt: skip
    ch = loop_channels(v, s)
    assert ch.prewarp and ch.delay == pytest.approx(0.02)
    loop = tvc_loop(v, s)
    ref = prepare_loop(loop.system, delay=loop.delay).response(ch.omega)
    lv = loop_response(ch, _law(v, s))
    np.testing.assert_allclose(lv, ref, rtol=1e-7, atol=1e-9 * np.abs(ref).max())


def test_warped_frequency_is_where_tustin_evaluates_the_prototype():
    """(2/T)·tan(ωT/2): the plain Tustin map of 1/(s + a) at z = e^{jωT} equals the prototype
    at jν (independent: the discrete transfer function written out)."""
    T, a = 0.05, 7.0
    w = np.linspace(0.1, 0.99 * np.pi / T, 50)
    z = np.exp(1j * w * T)
    c = 2 / T
    discrete = (z + 1) / (c * (z - 1) + a * (z + 1))
    np.testing.assert_allclose(1 / (1j * warped_frequency(w, T) + a), discrete, rtol=1e-12)
    with pytest.raises(ModelError, match="Nyquist"):
        warped_frequency(np.array([np.pi / T]), T)


def test_sampled_stability_equals_the_reference_closed_loop_eigenvalues():
    """The surrogate's stability on sampled channels (the exact bilinear prototype) equals the
    eigenvalues of the cont2discrete closed loop at 25 Hz with a quarter-frame delay, and of
    the exact loop's own matrices with whole frames (heavy launcher, 50 Hz, one frame; quick
    start, 50 Hz, 70 ms = 3.5 frames), over gains from far too low to far too high."""
    v = _vehicle(25.0, sampling="exact", discretisation="tustin")
    period = 1 / 25.0
    verdicts = []
    for s in QUICKSTART.slices:
        ch = loop_channels(v, s)
        law = _law(v, s)
        for k in (0.2, 0.6, 1.0, 1.7, 3.0, 5.0):
            g = dataclasses.replace(law.gains, kp=k * law.gains.kp, kd=k * law.gains.kd)
            ref, _, _ = _reference_loop(_flying(v, s, g), s, "pitch", period, 1)
            unstable = np.abs(_reference_eigenvalues(ref)).max() > 1 + 1e-9
            grown = closed_loop_growth(ch, DesignLaw(g, law.filters), 100.0) > 0
            verdicts.append((grown, unstable))
    h = dataclasses.replace(HEAVY, controller=dataclasses.replace(HEAVY.controller,
                                                                  sampling="exact"))  # fmt: skip
    q = _vehicle(50.0, delay=0.07, sampling="exact")  # 3.5 frames: 3 whole ones
    cases = [(h, x, 0.02) for x in HEAVY.slices[:4]] + [(q, x, 0.06) for x in QUICKSTART.slices]
    for veh, s, frames in cases:
        ch = loop_channels(veh, s)
        assert ch.delay == pytest.approx(frames)
        law = _law(veh, s)
        for k in (0.3, 0.6, 1.0, 1.5, 2.2, 3.0):
            g = dataclasses.replace(law.gains, kp=k * law.gains.kp, kd=k * law.gains.kd)
            loop = tvc_loop(_flying(veh, s, g, filters=law.filters), s)
            unstable = np.abs(_exact_loop_eigenvalues(loop)).max() > 1 + 1e-9
            grown = closed_loop_growth(ch, DesignLaw(g, law.filters), 100.0) > 0
            verdicts.append((grown, unstable))
    assert all(a == b for a, b in verdicts), verdicts
    assert sum(b for _, b in verdicts) >= 8 and sum(not b for _, b in verdicts) >= 8


def test_prototype_maps_eigenvalues_by_the_bilinear_map():
    """The prototype's eigenvalues λ_s are the discrete channels' (whole frames included)
    mapped by z = (c + λ_s)/(c − λ_s), c = 2/T."""
    s = HEAVY.slices[3]
    h = dataclasses.replace(HEAVY, controller=dataclasses.replace(HEAVY.controller,
                                                                  sampling="exact"))  # fmt: skip
    ch = loop_channels(h, s)
    proto = prototype_channels(ch)
    c = 2.0 / ch.sample_period
    lam = np.linalg.eigvals(np.asarray(proto.A))
    z_from_proto = (c + lam) / (c - lam)
    z = np.concatenate([np.linalg.eigvals(np.asarray(ch.A)), np.zeros(1)])  # + the frame's z = 0
    assert z.size == z_from_proto.size
    dist = np.abs(z_from_proto[:, None] - z[None, :])
    assert dist.min(axis=1).max() < 1e-7 and dist.min(axis=0).max() < 1e-7


def test_multirate_exact_design_is_refused_naming_what_is_unsupported():
    v = _vehicle(50.0, sampling="exact", attitude_sample_rate=25.0)
    with pytest.raises(ModelError, match="multi-rate") as err:
        loop_channels(v, MAXQ)
    text = str(err.value)
    assert "attitude_sample_rate" in text and "lifting" in text and "half_period" in text


def _design(channels, filters):
    """kp, kd for the widest rigid bandwidth meeting every criterion on ``channels`` (the design
    layer's own steps: rigid placements, Nelder–Mead start, SLP refinement)."""
    from rocketlin.design import (
        DesignPoint,
        DesignTargets,
        FilterParameters,
        GainStructure,
        initial_gains,
        placement_candidates,
        refine,
    )

    crit = QUICKSTART.criteria
    structure = GainStructure(("kp", "kd"))
    starts = placement_candidates(channels.rigid, DesignTargets())
    x0, _ = initial_gains(channels, filters, structure, crit, starts)
    point = DesignPoint.at_row(channels, 0)
    res = refine([point], FilterParameters.fixed(filters), structure, x0[None, :], crit)
    return res.laws[0].gains


def test_design_on_the_exact_loop_meets_its_margins_where_the_half_period_design_does_not():
    """Quick start at max-q flown at 21 Hz with no delay: bend1's lobe (32.2 rad/s) lies at 0.49
    of the Nyquist frequency (66 rad/s) and bend2 (loaded 90.8 rad/s, above it) folds to
    2π·21 − 90.8 = 41.2 rad/s. The T/2 model misjudges bend1 there by 1.8 dB (measured: the same
    1.85 dB with bend2 damped to ζ = 0.7, so it is the sampling of bend1's own band, not the fold).
    Designed on the exact loop, the law meets every criterion on the exact loop (engine) and the
    lobes between 25 and 45 rad/s stay below −6 dB in a brute-force cont2discrete evaluation;
    designed on the T/2 model, it meets every criterion on the T/2 model but not on the exact
    loop (bend1 5.4 dB, rigid GM 5.8 dB when measured), and the brute force sees the lobe above
    −6 dB."""
    from rocketlin.design import check_point

    rate = 21.0
    period = 1 / rate
    v = _vehicle(rate, delay=0.0, sampling="exact", discretisation="tustin")
    filters = tuple(filter_at(f, MAXQ.t) for f in v.controller.filters)
    exact_ch = loop_channels(v, MAXQ)
    half_ch = loop_channels(v, MAXQ, options=HALF)
    alias = {m.name: m.frequency for m in exact_ch.modes.modes}["bend2.pitch"]
    assert alias == pytest.approx(2 * np.pi * rate - 99.3, abs=0.2)
    designs = {"exact": _design(exact_ch, filters), "half_period": _design(half_ch, filters)}
    engine, lobes = {}, {}
    w = np.linspace(25.0, 45.0, 4001)  # bend1's lobe (32.2) and folded bend2 (41.2 rad/s)
    for model, gains in designs.items():
        flown = _flying(v, MAXQ, gains, filters)
        engine[model] = {m: check_point(flown, MAXQ, options=LoopOptions(sampling=m))
                         for m in ("exact", "half_period")}  # fmt: skip
        ref, _, _ = _reference_loop(flown, MAXQ, "pitch", period, 0)
        lobes[model] = 20 * np.log10(np.abs(ref(w)).max())
        assert np.abs(_reference_eigenvalues(ref)).max() < 1.0  # stable on the brute force
    # each design meets every criterion on the model it was designed on
    assert engine["exact"]["exact"].passed and engine["half_period"]["half_period"].passed
    # the T/2 design fails on the loop as flown, by a bending lobe; the exact design does not
    assert not engine["half_period"]["exact"].passed
    bad = [x for x in engine["half_period"]["exact"].margins.report.verdicts if x.status == "fail"]
    assert any(x.name.startswith("bend") for x in bad), bad
    required = QUICKSTART.criteria.flex_gain_margin_db
    assert lobes["exact"] <= -required + 0.05 and lobes["half_period"] > -required + 0.3, lobes
    # the engine's bending margins on the exact loop are the brute-force lobe peaks
    for model in designs:
        modes = engine[model]["exact"].margins.report.classified.modes
        gm = min(m.margin for m in modes if m.name.startswith("bend") and m.stabilisation == "gain")
        assert gm == pytest.approx(-lobes[model], abs=0.02)


def test_tuned_digital_filter_frequencies_stay_below_the_nyquist_frequency():
    """A design on sampled channels tunes its filters' frequencies below 0.9·π/T (a prewarped
    digital filter cannot have its characteristic frequency above the Nyquist frequency)."""
    from rocketlin.design import FilterParameters
    from rocketlin.vehicle.model import FilterSpec

    notch = FilterSpec(kind="notch", params={"omega": 60.0, "zeta_num": 0.02, "zeta_den": 0.5})
    lp = FilterSpec(kind="lowpass2", params={"omega": 10.0, "zeta": 0.7})
    top = 0.9 * np.pi * 25.0
    fp = FilterParameters.tune_all((notch, lp), omega_max=top)
    omega = {(i, n): hi for (i, n), hi in zip(fp.free, fp.upper, strict=True)}
    assert np.exp(omega[(0, "omega")]) == pytest.approx(top)  # 3 × 60 would be above Nyquist
    assert np.exp(omega[(1, "omega")]) == pytest.approx(30.0)  # 3 × 10 is below: unchanged
    assert FilterParameters.tune_all((notch,)).upper[0] == pytest.approx(np.log(180.0))


def test_sampled_loop_state_space_is_the_bilinear_prototype_of_the_exact_closed_loop():
    """The design's closed loop on sampled channels (channels + law prototypes + frames) has the
    exact sampled closed loop's eigenvalues under z = (c + λ)/(c − λ): quick start at 25 Hz
    (quarter-frame delay), heavy launcher at 50 Hz (one frame), quick start at 50 Hz with 3.5
    frames; prewarped filters."""
    from rocketlin.design import loop_state_space

    heavy = dataclasses.replace(HEAVY, controller=dataclasses.replace(HEAVY.controller,
                                                                      sampling="exact"))  # fmt: skip
    cases = [
        (_vehicle(25.0, sampling="exact"), MAXQ),
        (heavy, HEAVY.slices[3]),
        (_vehicle(50.0, delay=0.07, sampling="exact"), QUICKSTART.slices[2]),
    ]
    for veh, s in cases:
        ch = loop_channels(veh, s)
        law = _law(veh, s)
        A, b, c, d = loop_state_space(ch, law)
        lam = np.linalg.eigvals(A - np.outer(b, c) / (1.0 + d))
        k = 2.0 / ch.sample_period
        z_design = (k + lam) / (k - lam)
        z_exact = _exact_loop_eigenvalues(tvc_loop(_flying(veh, s, law.gains), s))
        assert z_design.size == z_exact.size
        dist = np.abs(z_design[:, None] - z_exact[None, :])
        assert dist.min(axis=1).max() < 1e-9 and dist.min(axis=0).max() < 1e-9
