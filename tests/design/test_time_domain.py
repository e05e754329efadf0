"""Designs judged in the time domain (rocketlin.design.time_domain) and the drift signal."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from rocketlin.design.rigid import rigid_plant
from rocketlin.design.time_domain import time_domain_check, variant_vehicles
from rocketlin.design.variants import drift_minimum_ka, load_relief_ka
from rocketlin.errors import ModelError
from rocketlin.simulation import Gust, WindProfile, simulate
from rocketlin.vehicle import Sensor, TimeDomainLimits, load_vehicle

QUICKSTART = Path(__file__).resolve().parents[2] / "vehicles" / "quickstart.toml"
WIND = WindProfile(times=[30.0, 36.0], speeds=[0.0, 15.0], gusts=(Gust(33.0, 2.0, 8.0),))


@pytest.fixture(scope="module")
def vehicle():
    v = load_vehicle(QUICKSTART)
    imu = v.sensor("imu")
    acc = Sensor(name="acc", kind="accelerometer", station="imu", position=imu.position)
    return replace(v, sensors=(*v.sensors, acc),
                   controller=replace(v.controller, accelerometer="acc"))  # fmt: skip


@pytest.fixture(scope="module")
def run(vehicle):
    return simulate(vehicle, t_start=30.0, t_end=36.0, wind=WIND)


def test_drift_rate_obeys_the_angle_of_attack_kinematics(run):
    """α = θ − ż/V + α_w (the plant's rigid kinematics), so ż = V(θ + α_w − α): the drift
    output against the attitude, wind and α outputs of the same run."""
    theta = run.signal("pitch.attitude_error")
    alpha = run.signal("pitch.alpha")
    aw = run.signal("wind.pitch.alpha")
    zdot = run.signal("pitch.drift_rate")
    speed = run.signal("wind.pitch.speed")
    ok = np.abs(aw) > 1e-3  # where the wind has built up, V = w/tan(α_w)
    v = speed[ok] / np.tan(aw[ok])
    np.testing.assert_allclose(zdot[ok], v * (theta[ok] + aw[ok] - alpha[ok]),
                               rtol=0.03, atol=1e-3 * np.abs(zdot).max())  # fmt: skip
    # drift is the integral of the drift rate (trapezoid on the stored samples)
    z = run.signal("pitch.drift")
    assert z[0] == 0.0
    np.testing.assert_allclose(
        z[-1], float(np.sum(0.5 * (zdot[1:] + zdot[:-1]) * np.diff(run.t))), rtol=1e-9
    )


def test_limits_are_judged(vehicle):
    tight = replace(vehicle, criteria=replace(vehicle.criteria,
                    time_domain=TimeDomainLimits(qbar_alpha=1.0, gimbal_rate=1e3)))  # fmt: skip
    td = time_domain_check(tight, wind=WIND, t_start=30.0, t_end=36.0)
    assert not td.passed and td.violations == ("qbar_alpha",)
    assert td.peaks["qbar_alpha"] > 1.0
    loose = replace(tight, criteria=replace(tight.criteria,
                    time_domain=TimeDomainLimits(qbar_alpha=1e9)))  # fmt: skip
    assert time_domain_check(loose, wind=WIND, t_start=30.0, t_end=36.0).passed


def test_variants_add_the_accelerometer_gain_of_each_rule(vehicle):
    vs = variant_vehicles(vehicle, load_relief_ratio=0.5)
    assert set(vs) == {"attitude", "drift minimum", "load relief"}
    sched = vehicle.controller.schedule
    for k, s in enumerate(vehicle.slices):
        p = rigid_plant(vehicle, s, axis="pitch")
        kp = float(sched.gains["pitch"]["kp"][k])
        dm = vs["drift minimum"].controller.schedule.gains["pitch"]["ka"][k]
        lr = vs["load relief"].controller.schedule.gains["pitch"]["ka"][k]
        assert dm == pytest.approx(drift_minimum_ka(p, kp))
        assert lr == pytest.approx(load_relief_ka(p, kp, ratio=0.5))
        np.testing.assert_array_equal(vs["load relief"].controller.schedule.gains["pitch"]["kd"],
                                      sched.gains["pitch"]["kd"])  # fmt: skip


@pytest.mark.xfail(
    strict=True,
    reason="issue 19: the quick start's robust design (scheduled low-pass and bend1/bend2 "
    "notches) is closed-loop unstable once the load-relief accelerometer gain of "
    "load_relief_ka is added to it (every slice, ratios 0.5-0.9): the variants must be "
    "designed with the filters, not bolted onto the attitude design",
)
def test_load_relief_lowers_the_wind_load(vehicle):
    """Through the same steady shear, the load-relief variant (α/α_w → 0.5 quasi-steadily) has a
    lower peak q̄·α than attitude hold (α/α_w > 1 for this aero-unstable vehicle) — a statement
    about stable loops, so both must be stable at the window's slice first."""
    from rocketlin.analysis import vehicle_margins

    vs = variant_vehicles(vehicle, load_relief_ratio=0.5)
    for name in ("attitude", "load relief"):
        (sm,) = vehicle_margins(vs[name], axes=("pitch",), slices=("max-q",))
        assert sm.report.stable, f"{name} variant unstable at max-q"
    wind = WindProfile(times=[30.0, 33.0], speeds=[0.0, 15.0])
    att = time_domain_check(vs["attitude"], wind=wind, t_start=30.0, t_end=36.0)
    lr = time_domain_check(vs["load relief"], wind=wind, t_start=30.0, t_end=36.0)
    assert lr.peaks["qbar_alpha"] < 0.8 * att.peaks["qbar_alpha"]


def test_variants_need_an_accelerometer():
    with pytest.raises(ModelError, match="accelerometer"):
        variant_vehicles(load_vehicle(QUICKSTART))


def test_drift_output_is_the_lateral_velocity_of_the_alpha_kinematics(vehicle):
    """The plant's drift-rate row is −V times the ż/V term of its α row (exactly)."""
    from rocketlin.plant import build_plant

    s = vehicle.slices[1]
    plant = build_plant(vehicle, s)
    out = {n: i for i, n in enumerate(plant.outputs)}
    np.testing.assert_allclose(plant.Cv[out["pitch.drift_rate"]],
                               -s.velocity * plant.Cv[out["pitch.alpha"]], rtol=1e-12)  # fmt: skip
    assert not np.any(plant.Cq[out["pitch.drift_rate"]])
