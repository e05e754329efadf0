"""The linear time-varying simulation: accuracy, boundedness of a good schedule, limits, wind.

Independent reference for the accuracy test: the closed loop assembled by
:func:`rocketlin.loops.closed_loop` (plant, linear actuator, control law, a 6th-order Padé model
of the delay) at the same knots, its matrices interpolated linearly in time, integrated by
:func:`scipy.integrate.solve_ivp` (RK45, tight tolerances). The simulation under test uses none
of that: open loop cut at the actuator, a separate RK4 actuator, an exact delay line and
frozen-interval matrix exponentials.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rocketlin.analysis.vehicle import slice_margins
from rocketlin.blocks import ExactDelay, actuator, control_law, gains_at
from rocketlin.errors import ModelError, VehicleDataError
from rocketlin.loops import closed_loop
from rocketlin.plant import PlantOptions, build_plant
from rocketlin.simulation import (
    Gust,
    LimitedActuator,
    SimulationOptions,
    WindProfile,
    load_wind,
    simulate,
)
from rocketlin.vehicle import ActuatorSpec
from rocketlin.vehicle.interpolation import slice_interpolator

from .designs import RIGID, scheduled_quickstart

WINDOW = (20.0, 45.0)
SHEAR_AND_GUST = WindProfile(
    times=[20.0, 26.0, 32.0, 40.0],
    speeds=[0.0, 15.0, 15.0, 0.0],
    gusts=(Gust(start=30.0, duration=2.0, amplitude=9.0),),
)


def _reference(vehicle, interp, knots, wind, t_eval):
    """θ(t) of the Padé closed loop, matrices linear between knots, by solve_ivp."""
    systems = []
    for t in knots:
        ts = interp.at(t)
        plant = build_plant(vehicle, ts, options=PlantOptions(plane="pitch", n_modes=0))
        ctl = vehicle.controller
        law = control_law(ctl, "pitch", t=t, gains=gains_at(ctl, "pitch", t=t))
        delay = ExactDelay(tau=ctl.delay, input="cmd.pitch", output="cmd.pitch")
        cl = closed_loop(
            [plant.system, actuator(vehicle.actuator, channel="pitch"), law, delay],
            inputs=["wind.pitch.alpha"],
            outputs=["pitch.theta"],
            pade_order=6,
        )
        systems.append((cl, ts.velocity))
    names = sorted(systems[0][0].states)
    mats = []
    for cl, _v in systems:
        p = [cl.state_index(n) for n in names]
        mats.append((np.asarray(cl.A)[np.ix_(p, p)], np.asarray(cl.B)[p], np.asarray(cl.C)[:, p]))
    velocity = np.array([v for _cl, v in systems])

    def at(t):
        k = min(max(int(np.searchsorted(knots, t, side="right") - 1), 0), len(knots) - 2)
        w = (t - knots[k]) / (knots[k + 1] - knots[k])
        return [(1 - w) * a + w * b for a, b in zip(mats[k], mats[k + 1], strict=True)]

    def rhs(t, x):
        a, b, _c = at(t)
        alpha = float(wind.alpha(t, np.interp(t, knots, velocity)))
        return a @ x + b[:, 0] * alpha

    sol = solve_ivp(
        rhs,
        (knots[0], knots[-1]),
        np.zeros(len(names)),
        t_eval=t_eval,
        rtol=1e-10,
        atol=1e-13,
        max_step=0.01,
    )
    return np.array([(at(t)[2] @ x)[0] for t, x in zip(sol.t, sol.y.T, strict=True)])


def test_the_simulation_matches_an_independent_integration_of_the_time_varying_loop():
    v = scheduled_quickstart()
    interp = slice_interpolator(v)
    res = simulate(
        v,
        t_start=27.0,
        t_end=37.0,
        wind=SHEAR_AND_GUST,
        options=SimulationOptions(loop=RIGID, limits=False, dt=2e-3),
        interpolator=interp,
    )
    theta = res.signal("pitch.attitude_error")
    want = _reference(v, interp, np.asarray(res.knots), SHEAR_AND_GUST, np.asarray(res.t))
    assert np.abs(theta).max() > 1e-3  # the wind really excites the loop
    np.testing.assert_allclose(theta, want, rtol=0, atol=2e-4 * np.abs(want).max())
    assert not res.diverged and res.rate_limited == 0.0


def test_a_schedule_meeting_the_frozen_criteria_stays_bounded_and_a_weak_one_diverges():
    v = scheduled_quickstart()
    interp = slice_interpolator(v)
    # frozen-time criteria every 2.5 s over the window, between slices too
    for t in np.arange(WINDOW[0], WINDOW[1] + 1e-9, 2.5):
        assert slice_margins(v, interp.at(t), options=RIGID).passed, t
    opts = SimulationOptions(loop=RIGID, dt=2e-3)
    res = simulate(
        v,
        t_start=WINDOW[0],
        t_end=WINDOW[1],
        wind=SHEAR_AND_GUST,
        options=opts,
        interpolator=interp,
    )
    assert not res.diverged
    theta = np.abs(res.signal("pitch.attitude_error"))
    # after the wind (calm since 40 s) the response decays: no growth, well below its peak
    t_a, t_b = WINDOW[1] - 4.0, WINDOW[1] - 2.0
    early, late = theta[(res.t >= t_a) & (res.t < t_b)], theta[res.t >= t_b]
    assert late.max() < early.max() < 0.25 * theta.max()
    assert res.peak("pitch.qbar_alpha") > 0 and res.peak("tvc.pitch.delta") < res.limits[1]
    # kp at 5 % of the placed value: kp·μ_c < μ_α around max q, aerodynamically divergent
    weak = scheduled_quickstart(scale=0.05)
    assert not slice_margins(weak, weak.slices[1], options=RIGID).report.stable
    bad = simulate(weak, t_start=WINDOW[0], t_end=WINDOW[1], wind=SHEAR_AND_GUST, options=opts)
    assert bad.diverged and WINDOW[0] < bad.diverged_at <= WINDOW[1]


def test_rate_and_position_limits_bound_the_gimbal():
    v = scheduled_quickstart()
    rate, travel = 0.004, 0.003  # rad/s, rad: below what the gust asks for
    limited = replace(v, actuator=replace(v.actuator, rate_limit=rate, position_limit=travel))
    wind = WindProfile(gusts=(Gust(start=31.0, duration=2.0, amplitude=9.0),))
    kw = dict(t_start=28.0, t_end=36.0, wind=wind)
    free = simulate(limited, **kw, options=SimulationOptions(loop=RIGID, limits=False))
    res = simulate(limited, **kw, options=SimulationOptions(loop=RIGID))
    assert free.peak("tvc.pitch.delta_dot") > rate and free.peak("tvc.pitch.delta") > travel
    assert res.peak("tvc.pitch.delta_dot") <= rate * (1 + 1e-9)
    assert res.peak("tvc.pitch.delta") <= travel * (1 + 1e-9)
    assert res.rate_limited > 0 and res.position_limited > 0 and res.limits == (rate, travel)


def test_the_actuator_without_limits_is_the_linear_second_order_block():
    w, z, h = 60.0, 0.6, 1e-3
    act = LimitedActuator(model="second_order", bandwidth=w, damping=z)
    state = act.initial_state()
    t = np.arange(1, 201) * h
    got = []
    for _ in t:
        state = act.step(state, 1.0, 1.0, h)
        got.append(state[0])
    wd = w * np.sqrt(1 - z * z)
    want = 1 - np.exp(-z * w * t) * (np.cos(wd * t) + z / np.sqrt(1 - z * z) * np.sin(wd * t))
    np.testing.assert_allclose(got, want, atol=1e-7)
    # with a rate limit the response to a large step is a ramp at the limit
    slow = LimitedActuator(model="second_order", bandwidth=w, damping=z, rate_limit=0.2)
    state = slow.initial_state()
    for _ in range(300):
        state = slow.step(state, 1.0, 1.0, h)
    assert state[1] == pytest.approx(0.2) and state[0] == pytest.approx(0.2 * 0.3, rel=0.05)
    with pytest.raises(ModelError, match="hydraulic"):
        LimitedActuator.from_spec(
            ActuatorSpec(model="hydraulic", hydraulic={"servo_bandwidth": 1.0})
        )


def test_gust_and_profile_shapes(tmp_path):
    g = Gust(start=10.0, duration=4.0, amplitude=8.0)
    t = np.linspace(8.0, 16.0, 8001)
    w = g.speed(t)
    assert w.max() == pytest.approx(8.0) and t[np.argmax(w)] == pytest.approx(12.0)
    assert np.all(w[(t < 10.0) | (t > 14.0)] == 0.0)
    assert float(np.sum(0.5 * (w[1:] + w[:-1]) * np.diff(t))) == pytest.approx(
        0.5 * 8.0 * 4.0, rel=1e-6
    )  # mean of 1 − cos is 1
    prof = WindProfile(times=[0.0, 10.0], speeds=[0.0, 20.0], gusts=(g,))
    assert prof.speed(5.0) == pytest.approx(10.0)
    assert prof.speed(12.0) == pytest.approx(28.0)
    assert prof.alpha(5.0, 100.0) == pytest.approx(np.arctan(0.1))
    f = tmp_path / "wind.toml"
    f.write_text(
        "[profile]\ntimes = [0.0, 10.0]\nspeed = [0.0, 20.0]\n"
        "[[gusts]]\nstart = 10.0\nduration = 4.0\namplitude = 8.0\n"
    )
    assert load_wind(f).to_dict() == prof.to_dict()
    f.write_text("[[gusts]]\nstart = 1.0\nduration = 2.0\n")
    with pytest.raises(VehicleDataError, match=r"gusts\[0\]: expected exactly the keys"):
        load_wind(f)


def test_bad_windows_are_reported():
    v = scheduled_quickstart()
    with pytest.raises(ModelError, match="t_end > t_start"):
        simulate(v, t_start=30.0, t_end=30.0)
    with pytest.raises(VehicleDataError, match="outside the slices"):
        simulate(v, t_start=0.0, t_end=10.0)
    res = simulate(v, t_start=30.0, t_end=31.0, options=SimulationOptions(loop=RIGID))
    assert res.peak("pitch.attitude_error") == 0.0  # no wind, zero state: nothing moves
    assert set(res.to_dict()) >= {"peaks", "window", "diverged", "units"}
    with pytest.raises(ModelError, match="no signal"):
        res.signal("nope")
