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


def test_load_relief_lowers_the_wind_load(vehicle):
    """Through the same steady shear, the load-relief variant (α/α_w → 0.8 quasi-steadily, above
    the max-q slice's drift-stable bound ρ_dm ≈ 0.72, so the rule is not capped there) has a
    lower peak q̄·α than attitude hold (α/α_w ≈ 1.87 for this aero-unstable vehicle) — a
    statement about stable loops, so both must be stable at the window's slice first. The
    accelerometer's low-pass (a tenth of the rigid crossover) keeps the relief from acting fully
    on a 3 s shear: the peak is lower, not at the quasi-steady ratio."""
    from rocketlin.analysis import vehicle_margins

    vs = variant_vehicles(vehicle, load_relief_ratio=0.8)
    k = [s.label for s in vehicle.slices].index("max-q")
    p = rigid_plant(vehicle, vehicle.slices[k], axis="pitch")
    ka = vs["load relief"].controller.schedule.gains["pitch"]["ka"][k]
    assert ka < drift_minimum_ka(p, float(vehicle.controller.schedule.gains["pitch"]["kp"][k]))
    for name in ("attitude", "load relief"):
        (sm,) = vehicle_margins(vs[name], axes=("pitch",), slices=("max-q",))
        assert sm.report.stable, f"{name} variant unstable at max-q"
    wind = WindProfile(times=[30.0, 33.0], speeds=[0.0, 15.0])
    att = time_domain_check(vs["attitude"], wind=wind, t_start=30.0, t_end=36.0)
    lr = time_domain_check(vs["load relief"], wind=wind, t_start=30.0, t_end=36.0)
    assert lr.peaks["qbar_alpha"] < att.peaks["qbar_alpha"]


def test_variants_stay_drift_stable_with_the_accelerometer_filtered(vehicle):
    """Every slice of both accelerometer variants is closed-loop stable (the uncapped load-relief
    gain diverged in drift, and at lift-off, where N_α → 0, needed K_A ≈ 27 rad per m/s²), and
    the added accel-path low-pass sits at a tenth of each slice's rigid crossover."""
    from scipy.optimize import brentq

    from rocketlin.analysis import vehicle_margins

    vs = variant_vehicles(vehicle, load_relief_ratio=0.5)
    sched = vehicle.controller.schedule
    (lp,) = [f for f in vs["load relief"].controller.filters if f.path == "accel"]
    for k, s in enumerate(vehicle.slices):
        w = []
        for a in ("pitch", "yaw"):  # |L| = μ_c|kp + jω kd|/(ω² + μ_α) = 1, solved here
            p = rigid_plant(vehicle, s, axis=a)
            kp, kd = float(sched.gains[a]["kp"][k]), float(sched.gains[a]["kd"][k])

            def log_gain(x, p=p, kp=kp, kd=kd):
                return np.log(p.mu_c * np.hypot(kp, kd * x) / (x * x + p.mu_alpha))

            w.append(brentq(log_gain, 1e-3, 1e3, xtol=1e-14))
        assert lp.params["omega"]["values"][k] == pytest.approx(0.1 * min(w), rel=1e-9)
    for name in ("drift minimum", "load relief"):
        for sm in vehicle_margins(vs[name], axes=("pitch",)):
            assert sm.report.stable, (name, sm.slice_name)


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
