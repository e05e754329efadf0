"""Stability of exact sampled loops: the discrete certificate against closed-loop eigenvalues built
independently from ``scipy.signal.cont2discrete`` matrices, and the gain margin against a
time-domain simulation of the sampled-data system (continuous plant stepped exactly between the
flight computer's frames, the law run once a frame).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import scipy.signal

from rocketlin import LinearSystem
from rocketlin.analysis import stability_margins
from rocketlin.analysis.vehicle import slice_margins
from rocketlin.blocks import ExactDelay, actuator, control_law, discretize, lowpass2
from rocketlin.blocks.sampling import discretize_delayed
from rocketlin.loops import LoopOptions, break_loop, connect, tvc_loop
from rocketlin.loops.tvc import drop_unread_states
from rocketlin.vehicle import load_vehicle

ROOT = Path(__file__).resolve().parents[2]


def _random_plant(rng, ws, wc):
    """cmd → y = θ + t_d·θ̇ (+ mode content): a rigid pair s² − μ (μ of either sign), a first-order
    actuator and 1–2 lightly damped modes anywhere up to 1.6·ω_s (above Nyquist half the time);
    strictly proper. ``wc`` is the intended crossover, rad/s."""
    blocks = [np.array([[0.0, 1.0], [rng.uniform(-1.0, 1.0) * (0.5 * wc) ** 2, 0.0]])]
    modes = [(rng.uniform(0.1, 1.6) * ws, rng.uniform(0.002, 0.05))
             for _ in range(rng.integers(1, 3))]  # fmt: skip
    blocks += [np.array([[0.0, 1.0], [-w * w, -2 * z * w]]) for w, z in modes]
    act = rng.uniform(0.3, 3.0) * ws / 6
    n = 2 * len(blocks) + 1
    a = np.zeros((n, n))
    c = np.zeros((1, n))
    for k, blk in enumerate(blocks):
        w, z = modes[k - 1] if k else (0.0, 0.0)
        a[2 * k : 2 * k + 2, 2 * k : 2 * k + 2] = blk
        # each mode's resonant peak in the loop between about −30 and +10 dB
        peak = 10 ** rng.uniform(-1.5, 0.5) * rng.choice([1.0, -1.0])
        a[2 * k + 1, n - 1] = 1.0 if k == 0 else peak * 2 * z * w * w / wc**2
        if k:
            c[0, 2 * k] = 1.0
    a[n - 1, n - 1] = -act
    b = np.zeros((n, 1))
    b[n - 1, 0] = act
    c[0, 0], c[0, 1] = 1.0, rng.uniform(0.5, 3.0) / wc
    return LinearSystem(a, b, c, np.zeros((1, 1)), tuple(f"x{i}" for i in range(n)), ("cmd",),
                        ("y",), name="P")  # fmt: skip


def _reference_eigs(p: LinearSystem, law: LinearSystem, period: float, quarters: int, frames: int):
    """Closed-loop eigenvalues of the sampled-data loop from cont2discrete sub-steps of T/4."""
    a, b, c = np.array(p.A), np.array(p.B), np.array(p.C)
    n = a.shape[0]
    ph, gh, *_ = scipy.signal.cont2discrete((a, b, c, np.zeros((1, 1))), period / 4, method="zoh")
    pw = [np.linalg.matrix_power(ph, i) for i in range(5)]
    g_prev = sum((pw[3 - i] for i in range(quarters)), np.zeros((n, n))) @ gh
    g_new = sum((pw[3 - i] for i in range(quarters, 4)), np.zeros((n, n))) @ gh
    ka, kb, kc, kd, _ = scipy.signal.cont2discrete(
        (law.A, law.B, law.C, law.D), period, method="bilinear"
    )
    nk = ka.shape[0]
    # state: plant x, previous applied command u_prev, law state, shift register of the frames
    size = n + 1 + nk + frames
    f = np.zeros((size, size))
    ix, iu, ik, ir = 0, n, n + 1, n + 1 + nk
    # cmd[k] = kc·xk + kd·c·x  (law output, sign included in the law)
    cmd = np.zeros(size)
    cmd[ix:iu] = (kd @ c)[0]
    cmd[ik:ir] = kc[0]
    # the command that reaches the hold now: cmd[k − frames]
    if frames:
        v = np.zeros(size)
        v[ir + frames - 1] = 1.0
    else:
        v = cmd
    f[ix:iu, ix:iu] = pw[4]
    f[ix:iu, iu] += g_prev[:, 0]
    f[ix:iu] += np.outer(g_new[:, 0], v)
    f[iu] = v
    f[ik:ir, ix:iu] = kb @ c
    f[ik:ir, ik:ir] = ka
    if frames:
        f[ir] = cmd
        for i in range(1, frames):
            f[ir + i, ir + i - 1] = 1.0
    return np.linalg.eigvals(f)


def test_discrete_certificate_equals_closed_loop_eigenvalues_on_random_sampled_loops():
    rng = np.random.default_rng(2024)
    agree = stable = unstable = 0
    tried = 0
    while agree < 100 and tried < 400:
        tried += 1
        fs = rng.uniform(10.0, 100.0)
        period, ws = 1.0 / fs, 2 * np.pi * fs
        wc = rng.uniform(0.01, 0.06) * ws
        p = _random_plant(rng, ws, wc)
        quarters, frames = int(rng.integers(0, 4)), int(rng.integers(0, 3))
        sign = 1.0 if rng.uniform() < 0.85 else -1.0
        gain = sign * 10 ** rng.uniform(-0.7, 0.7) * wc**2
        f = lowpass2(rng.uniform(0.05, 0.45) * ws, 0.7, input="y", output="cmd")
        law = LinearSystem(f.A, f.B, -gain * np.array(f.C), -gain * np.array(f.D), f.states,
                           f.inputs, f.outputs, name="K")  # fmt: skip
        eig = _reference_eigs(p, law, period, quarters, frames)
        rho = float(np.abs(eig).max())
        if abs(rho - 1.0) < 1e-6:
            continue  # on the boundary to rounding: no verdict to compare
        pd, m = discretize_delayed(p, period, (frames + quarters / 4) * period)
        assert m == frames
        ol = break_loop(
            [pd, discretize(law, period, method="tustin"),
             ExactDelay(tau=m * period, input="cmd", output="cmd")],
            at="cmd",
        )  # fmt: skip
        report = stability_margins(ol.system, delay=ol.delay)
        assert report.stable == (rho < 1.0), (tried, rho, report.certificate)
        agree += 1
        stable += rho < 1.0
        unstable += rho > 1.0
    assert agree >= 100
    print(f"\n  {agree} loops agree: {stable} stable, {unstable} unstable ({tried} drawn)")
    assert stable >= 25 and unstable >= 25, (stable, unstable)


def _simulate_growth(vehicle, s, period, gain, frames=6000):
    """Growth rate (1/s) of the sampled-data closed loop with the law scaled by ``gain``."""
    loop = tvc_loop(vehicle, s, sampling="continuous")
    law = control_law(vehicle.controller, "pitch", t=s.t)
    plant = loop.plant.system
    zero = [u for u in plant.inputs if u.startswith("wind.")]
    pc = drop_unread_states(connect(plant, actuator(vehicle.actuator, channel="pitch"),
                                    inputs=["cmd.pitch"], outputs=list(law.inputs),
                                    zero_inputs=zero))  # fmt: skip
    ph, gh, *_ = scipy.signal.cont2discrete((pc.A, pc.B, pc.C, pc.D), period / 4, method="zoh")
    ka, kb, kc, kd, _ = scipy.signal.cont2discrete(
        (law.A, law.B, law.C, law.D), period, method="bilinear"
    )
    x = np.random.default_rng(5).normal(size=pc.nstates) * 1e-3
    xk = np.zeros(ka.shape[0])
    u_prev = 0.0
    norms = np.empty(frames)
    c = np.array(pc.C)
    for k in range(frames):
        y = c @ x  # sensors read at kT
        cmd = gain * float((kc @ xk + kd @ y)[0])
        xk = ka @ xk + kb @ y
        # delay 10 ms = T/2 at 50 Hz: the old command for two sub-steps, the new one after
        for j in range(4):
            x = ph @ x + gh[:, 0] * (u_prev if j < 2 else cmd)
        u_prev = cmd
        norms[k] = np.linalg.norm(x)
    half = norms[frames // 2 :]
    env = np.log([w.max() for w in np.array_split(half, 6)])
    t = np.array([np.mean(w) for w in np.array_split(np.arange(half.size), 6)]) * period
    return float(np.polyfit(t, env, 1)[0])


def test_time_domain_simulation_brackets_the_frequency_domain_gain_margin():
    v = load_vehicle(ROOT / "vehicles" / "quickstart.toml")
    ctl = dataclasses.replace(v.controller, sample_rate=50.0, delay=0.01)
    v = dataclasses.replace(v, controller=ctl)
    s = v.slices[1]
    res = slice_margins(v, s, options=LoopOptions(sampling="exact"))
    assert res.report.stable
    gm = res.report.classified.rigid_gain_margin_db
    k = 10 ** (gm / 20)
    below = _simulate_growth(v, s, 0.02, 0.97 * k)
    above = _simulate_growth(v, s, 0.02, 1.03 * k)
    print(f"\n  rigid GM {gm:.3f} dB: growth {below:.4f} 1/s at 0.97·k, {above:.4f} 1/s at 1.03·k")
    assert below < 0 < above, (gm, below, above)
