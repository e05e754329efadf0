"""The exact sampled-data TVC loop: convergence as T → 0, aliasing of a bending mode, and the
brute-force reference built from ``scipy.signal.cont2discrete`` matrices.

Convergence: the hold behaves as e^{−sT/2}·sinc(ωT/2) below the Nyquist frequency, so exact
sampled margins tend to the continuous loop's at first order in T (the T/2 delay) and to the
half-period model's at second order (the sinc droop and the law's Tustin warping are O(T²));
halving T must halve, resp. quarter, the differences (Franklin, Powell & Workman, *Digital
Control of Dynamic Systems*, 3rd ed., 1998, §6.2).

Aliasing: the sampled response of a plant P behind a zero-order hold with delay τ is the Poisson
sum P_d(e^{jωT}) = (1 − e^{−jωT})/T · Σ_k e^{−jω_kτ} P(jω_k)/(jω_k), ω_k = ω + kω_s (ibid.,
§6.2 / §4.3): a mode at 0.6·ω_s shows its resonance at 0.4·ω_s through the k = −1 term.
"""

from __future__ import annotations

import dataclasses
import tomllib
from pathlib import Path

import numpy as np
import pytest
import scipy.signal

from rocketlin.analysis.vehicle import slice_margins
from rocketlin.blocks import actuator, control_law, sensor_dynamics
from rocketlin.errors import ModelError
from rocketlin.loops import LoopOptions, connect, tvc_loop
from rocketlin.loops.tvc import drop_unread_states
from rocketlin.vehicle import load_vehicle, vehicle_from_dict

ROOT = Path(__file__).resolve().parents[2]


def _quickstart_flying_a_fixed_law():
    """The quick start with the fixed law of tests/data/quickstart_controller_fixed.toml: these
    tests check the sampled-data engine and design layer, not the example's current design
    (a redesign of vehicles/quickstart.toml must not move what they check)."""
    data = tomllib.loads((ROOT / "vehicles" / "quickstart.toml").read_text(encoding="utf-8"))
    law = (ROOT / "tests" / "data" / "quickstart_controller_fixed.toml").read_text(encoding="utf-8")
    data["controller"] = tomllib.loads(law)["controller"]
    return vehicle_from_dict(data, source="quickstart (fixed law)", base_dir=ROOT / "vehicles")


QUICKSTART = _quickstart_flying_a_fixed_law()
# the heavy launcher with its preliminary law (one 25 rad/s low-pass): the folding test below
# counts the lobes that law leaves, a fixed law independent of the example's current design
HEAVY = load_vehicle(ROOT / "vehicles" / "heavy_launcher_preliminary.toml")
MAXQ = QUICKSTART.slices[1]


def _vehicle(rate, delay=0.01, base=QUICKSTART, **kw):
    ctl = dataclasses.replace(base.controller, sample_rate=rate, delay=delay, **kw)
    return dataclasses.replace(base, controller=ctl)


def _margins(result):
    c = result.report.classified
    modes = {m.name: m.margin for m in c.modes}
    return np.array(
        [c.rigid_phase_margin_deg, c.rigid_gain_margin_db, c.aero_gain_margin_db,
         modes["bend1.pitch"], modes["bend2.pitch"]]
    )  # fmt: skip


def test_exact_margins_converge_to_continuous_as_T_goes_to_zero():
    """Convergence table: rigid PM (deg), rigid GM, aero GM, bend1 (deg), bend2 (dB)."""
    cont_result = slice_margins(_vehicle(None), MAXQ, options=LoopOptions(sampling="continuous"))
    cont = _margins(cont_result)
    kinds = {m.name: m.stabilisation for m in cont_result.report.classified.modes}
    rates = (100.0, 200.0, 400.0, 800.0)
    to_cont, to_half = [], []
    for rate in rates:
        v = _vehicle(rate)
        exact = slice_margins(v, MAXQ, options=LoopOptions(sampling="exact"))
        half = slice_margins(v, MAXQ, options=LoopOptions(sampling="half_period"))
        assert exact.sampling == "exact" and exact.report.stable
        m = _margins(exact)
        to_cont.append(np.abs(m - cont))
        to_half.append(np.abs(m - _margins(half)))
    to_cont, to_half = np.array(to_cont), np.array(to_half)
    print("\n  f_s Hz | |exact − continuous| (PM deg, GM dB, aero dB, bend1 deg, bend2 dB)")
    for rate, row in zip(rates, to_cont, strict=True):
        print(f"  {rate:6.0f} | " + "  ".join(f"{x:9.5f}" for x in row))
    # towards the continuous loop the hold's T/2 delay is first order (ratio 2 per halving of T)
    # in every phase and in every value read at a phase-defined frequency; the peak of a
    # gain-stabilised lobe is a magnitude, which a delay leaves alone: only the hold's sinc
    # droop and the Tustin warping move it, at second order (ratio 4)
    ratio = to_cont[:-1] / to_cont[1:]
    second = [False, False, False] + [kinds[m] == "gain" for m in ("bend1.pitch", "bend2.pitch")]
    for k, is_second in enumerate(second):
        lo, hi = (3.3, 4.7) if is_second else (1.7, 2.3)
        if k == 4 and not is_second:
            continue  # a phase-stabilised bend2 lobe near the fold: not in the table's claim
        assert np.all((ratio[:, k] > lo) & (ratio[:, k] < hi)), (k, ratio[:, k])
    # second order towards the half-period model: ratio 4
    ratio_h = to_half[:-1] / to_half[1:]
    assert np.all((ratio_h > 3.3) & (ratio_h < 4.7)), ratio_h
    assert to_cont[-1, 0] < 0.15 and to_cont[-1, 1] < 0.05


def _reference_loop(vehicle, s, axis, period, delay_quarters):
    """L(z) = −K_d(z)·P_d(z) from cont2discrete matrices (ZOH sub-steps, bilinear law)."""
    law_c = control_law(vehicle.controller, axis, t=s.t)
    loop = tvc_loop(vehicle, s, axis=axis, sampling="continuous")
    plant = loop.plant.system
    zero = [u for u in plant.inputs if u.startswith("wind.")]
    zero += [
        u
        for u in plant.inputs
        if u not in ("tvc.pitch.delta", "tvc.pitch.delta_dot", "tvc.pitch.delta_ddot")
        and u.startswith("tvc.")
    ]
    sensors = [
        sensor_dynamics(x, axis=axis)
        for x in vehicle.sensors
        if x.bandwidth is not None and f"{x.name}.{axis}." in " ".join(law_c.inputs)
    ]
    reads = [u for u in law_c.inputs if u in plant.outputs]
    pc = drop_unread_states(
        connect(
            plant,
            actuator(vehicle.actuator, channel=axis),
            *sensors,
            inputs=[f"cmd.{axis}"],
            outputs=reads,
            zero_inputs=zero,
        )
    )
    law_c = law_c.subsystem(inputs=reads) if len(reads) < len(law_c.inputs) else law_c
    # fmt: skip
    a, b, c, d = (np.array(x) for x in (pc.A, pc.B, pc.C, pc.D))
    n = a.shape[0]
    ph, gh, *_ = scipy.signal.cont2discrete((a, b, c, d), period / 4, method="zoh")
    q = delay_quarters  # the command changes after q of the four sub-steps
    phi = np.linalg.matrix_power(ph, 4)
    g_prev = sum(np.linalg.matrix_power(ph, 3 - i) for i in range(q)) @ gh if q else 0 * gh
    g_new = sum(np.linalg.matrix_power(ph, 3 - i) for i in range(q, 4)) @ gh
    pa = np.block([[phi, g_prev], [np.zeros((1, n)), np.zeros((1, 1))]])
    pb = np.vstack([g_new, [[1.0]]])
    pcm = np.hstack([c, d])
    ka, kb, kc, kd, _ = scipy.signal.cont2discrete(
        (law_c.A, law_c.B, law_c.C, law_c.D), period, method="bilinear"
    )

    def response(omega):
        out = []
        for w in np.atleast_1d(omega):
            z = np.exp(1j * w * period)
            p = pcm @ np.linalg.solve(z * np.eye(n + 1) - pa, pb)
            k = kc @ np.linalg.solve(z * np.eye(ka.shape[0]) - ka, kb) + kd
            out.append(-(k @ p)[0, 0])
        return np.array(out)

    response.matrices = (pa, pb, pcm, ka, kb, kc, kd)  # the discrete loop, for closed loops
    return response, law_c, (a, b, c, d)


def test_bending_mode_at_0p6_fs_appears_at_0p4_fs_with_predicted_gain():
    """Heavy launcher at liftoff, bend3 (loaded within 1 % of its data frequency) at 0.6·f_s."""
    s = HEAVY.slices[0]
    bend = float(s.modes.frequencies[list(s.modes.labels).index("bend3.pitch")])
    ws = bend / 0.6
    period = 2 * np.pi / ws
    v = _vehicle(1.0 / period, delay=period / 4, base=HEAVY, discretisation="tustin")
    res = slice_margins(v, s, options=LoopOptions(sampling="exact"))
    assert res.report.stable
    # the folded mode keeps its name, at its alias frequency, original kept
    assert ("bend3.pitch", pytest.approx(bend), pytest.approx(0.4 * ws)) in res.aliases
    mode = next(m for m in res.report.classified.modes if m.name == "bend3.pitch")
    assert mode.frequency == pytest.approx(0.4 * ws, rel=1e-12)
    assert mode.stabilisation == "gain"
    assert mode.peak_frequency == pytest.approx(0.4 * ws, rel=0.02)
    # brute-force reference from cont2discrete matrices: the same lobe, the same margin
    ref, law, (a, b, c, d) = _reference_loop(v, s, "pitch", period, 1)
    w = np.linspace(*mode.band, 801)
    lr = np.abs(ref(w))
    k = int(np.argmax(lr))
    assert 0 < k < w.size - 1  # a true lobe inside the band, not its edge
    w = np.linspace(w[k - 1], w[k + 1], 801)  # refine the peak
    lr = np.abs(ref(w))
    k = int(np.argmax(lr))
    assert mode.peak_frequency == pytest.approx(w[k], rel=1e-4)
    assert mode.margin == pytest.approx(-20 * np.log10(lr[k]), abs=1e-3)
    # bend5..8 fold beside bend2/bend3 (lobe ownership): every local maximum of the reference
    # between 25 rad/s and Nyquist is the peak of exactly one judged mode, none twice
    w = np.linspace(25.0, 0.995 * ws / 2, 40001)
    lr = np.abs(ref(w))
    i = np.flatnonzero((lr[1:-1] > lr[:-2]) & (lr[1:-1] > lr[2:])) + 1
    judged = [m for m in res.report.classified.modes
              if m.stabilisation != "none" and 25.0 <= m.peak_frequency <= w[-1]]  # fmt: skip
    assert len(judged) == i.size == 3
    for m in judged:
        assert sum(abs(m.peak_frequency - w[j]) <= 2 * (w[1] - w[0]) for j in i) == 1
    shared = [m for m in res.report.classified.modes if "shares the lobe of" in m.note]
    assert {m.name for m in shared} >= {"bend6.pitch", "bend7.pitch", "bend8.pitch"}
    # predicted gain: Poisson sum of the continuous plant, times the Tustin law
    lam, vec = np.linalg.eig(a)
    left = np.linalg.solve(vec, b)[:, 0]
    cv = c @ vec
    wp = mode.peak_frequency
    kk = np.arange(-3000, 3001)
    wk = wp + kk * ws
    pk = (cv[None] * (left[None, None, :] / (1j * wk[:, None, None] - lam[None, None, :]))).sum(-1)
    tau = period / 4
    pd = (
        (1 - np.exp(-1j * wp * period))
        / period
        * np.sum(np.exp(-1j * wk * tau)[:, None] * pk / (1j * wk)[:, None], axis=0)
    )
    ka, kb, kc, kdd, _ = scipy.signal.cont2discrete(
        (law.A, law.B, law.C, law.D), period, method="bilinear"
    )
    zp = np.exp(1j * wp * period)
    kz = kc @ np.linalg.solve(zp * np.eye(ka.shape[0]) - ka, kb) + kdd
    predicted = abs((kz @ pd)[0])
    assert -20 * np.log10(predicted) == pytest.approx(mode.margin, abs=0.02)
    # the k = −1 term (the mode's own resonance near −0.6·ω_s) carries the lobe
    assert np.abs(pk[kk == -1][0]).max() > 10 * np.abs(pk[kk == 0][0]).max()


def test_default_sampling_stays_half_period_and_exact_is_discrete():
    v = load_vehicle(ROOT / "vehicles" / "heavy_launcher.toml")
    s = v.slices[3]
    half = tvc_loop(v, s)
    assert half.sampling == "half_period" and half.system.dt is None
    assert half.delay == pytest.approx(v.controller.delay + 0.5 / v.controller.sample_rate)
    exact = tvc_loop(v, s, sampling="exact")
    assert exact.system.dt == pytest.approx(1 / v.controller.sample_rate)
    assert exact.delay == pytest.approx(0.02)  # the 20 ms transport delay is one whole frame
    assert "exact ZOH" in exact.delay_model
    with pytest.raises(ModelError, match="sample_rate"):
        tvc_loop(_vehicle(None), MAXQ, sampling="exact")
    with pytest.raises(ModelError, match="multi-rate"):
        tvc_loop(_vehicle(50.0, attitude_sample_rate=25.0), MAXQ, sampling="exact")


def test_roll_loop_exact_with_pitch_and_yaw_closed():
    v = load_vehicle(ROOT / "vehicles" / "heavy_launcher.toml")
    s = v.slices[3]
    loop = tvc_loop(v, s, axis="roll", sampling="exact")
    assert loop.system.dt == pytest.approx(0.02)
    assert loop.sampling == "exact" and loop.delay == pytest.approx(0.02)
    # pitch and yaw closed inside L: their whole-frame delays are shift registers
    assert any(name.startswith("cmd.pitch.frame") for name in loop.system.states)


def test_multirate_half_period_delays_the_slower_attitude_path():
    """Attitude path at 25 Hz, rate path at 50 Hz: with only the attitude gain, L is the single-
    rate loop times the Padé model of the extra hold delay (1/25 − 1/50)/2 = 10 ms."""
    from rocketlin.analysis import prepare_loop
    from rocketlin.blocks import ExactDelay
    from rocketlin.vehicle import AxisGains

    opts = LoopOptions(gains=AxisGains(kp=1.0), sampling="half_period")
    single = tvc_loop(_vehicle(50.0), MAXQ, options=opts)
    multi = tvc_loop(_vehicle(50.0, attitude_sample_rate=25.0), MAXQ, options=opts)
    w = np.logspace(-1, 2, 120)
    ls = prepare_loop(single.system, delay=single.delay).response(w)
    lm = prepare_loop(multi.system, delay=multi.delay).response(w)
    pade = ExactDelay(tau=0.01, input="u", output="u").pade(6).frequency_response(w)[:, 0, 0]
    np.testing.assert_allclose(lm, ls * pade, rtol=1e-7, atol=1e-10 * np.abs(ls).max())
    with pytest.raises(ModelError, match="slower"):
        tvc_loop(_vehicle(25.0, attitude_sample_rate=50.0), MAXQ, options=opts)
