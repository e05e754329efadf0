"""Applying draws: each target changes exactly its quantity, couplings hold, nominal is nominal."""

from __future__ import annotations

import numpy as np
import pytest

from rocketlin.analysis.vehicle import slice_margins
from rocketlin.dispersions import (
    CaseBuilder,
    DispersionSpecError,
    SliceTask,
    case_columns,
    dispersed_case,
    evaluate_cases,
    spec_from_dict,
)
from rocketlin.errors import ModelError
from rocketlin.loops import tvc_loop
from rocketlin.vehicle import slice_summary


def _spec(*params, units="SI"):
    return spec_from_dict({"parameters": list(params)}, source="t", default_units=units)


def _u(**kw):
    return {"distribution": "uniform", "low": 0.5, "high": 2.0, **kw}


def test_identity_draws_reproduce_the_nominal_margins(heavy):
    vehicle, spec = heavy
    ts = vehicle.slices[0]
    cols = case_columns(spec, vehicle, ts)
    ident = [1.0 if spec.parameters[c.parameter].apply == "scale" else 0.0 for c in cols]
    task = SliceTask(vehicle=vehicle, slice_index=0, axis="pitch", spec=spec)
    rec = evaluate_cases(task, [0], [ident]).records[0]
    ref = slice_margins(vehicle, ts, axis="pitch", dispersed=True).report
    c = ref.classified
    assert rec["stable"] == ref.stable and rec["passed"] == ref.passed
    m = rec["metrics"]
    np.testing.assert_allclose(
        [m["aero_gain_margin_db"], m["rigid_gain_margin_db"], m["rigid_phase_margin_deg"],
         m["delay_margin_s"]],
        [c.aero_gain_margin_db, c.rigid_gain_margin_db, c.rigid_phase_margin_deg,
         ref.delay_margin],
        rtol=1e-9,
    )  # fmt: skip
    for mode in c.modes:
        key = f"{mode.name}.{'gain_margin_db' if mode.stabilisation == 'gain' else 'phase_margin_deg'}"
        assert m[key] == pytest.approx(mode.margin, rel=1e-9, abs=1e-9, nan_ok=True)
    # a criterion that cannot apply ('n/a') does not fail a dispersed case
    verdicts = {v.name.rsplit(".", 1)[0] if v.name.endswith("stabilised") else v.name:
                v.status in ("pass", "n/a")
                for v in ref.verdicts if v.name != "closed_loop_stable"}  # fmt: skip
    assert rec["verdicts"] == verdicts


def test_mode_frequency_and_damping_per_mode(quick):
    ts = quick.slices[1]
    spec = _spec(_u(name="f", target="mode.frequency", modes="bend1.*"),
                 _u(name="z", target="mode.damping", shared=True))  # fmt: skip
    cols = [c.name for c in case_columns(spec, quick, ts)]
    assert cols == ["f[bend1.pitch]", "f[bend1.yaw]", "z"]
    _, new = dispersed_case(quick, ts, spec, {"f[bend1.pitch]": 1.1, "f[bend1.yaw]": 0.9, "z": 2.0})
    labels = ts.modes.labels
    expect = np.array(ts.modes.frequencies)
    expect[labels.index("bend1.pitch")] *= 1.1
    expect[labels.index("bend1.yaw")] *= 0.9
    np.testing.assert_allclose(new.modes.frequencies, expect, rtol=1e-15)
    np.testing.assert_allclose(new.modes.damping, 2.0 * ts.modes.damping, rtol=1e-15)
    np.testing.assert_array_equal(new.modes.shapes, ts.modes.shapes)


def test_thrust_moves_slosh_frequency_with_sqrt_ax_and_keeps_the_pendulum(quick):
    ts = quick.slices[1]
    spec = _spec(_u(name="T", target="thrust", shared=True))
    _, new = dispersed_case(quick, ts, spec, [1.2])
    a0, a1 = ts.axial_acceleration, new.axial_acceleration
    assert a1 == pytest.approx((1.2 * ts.total_thrust - ts.drag) / ts.mass.mass, rel=1e-14)
    for s0, s1 in zip(ts.slosh, new.slosh, strict=True):
        assert s1.frequency == pytest.approx(s0.frequency * np.sqrt(a1 / a0), rel=1e-14)
        assert s1.pendulum_length == pytest.approx(s0.pendulum_length, rel=1e-12)
        assert s1.frequency**2 * s1.pendulum_length == pytest.approx(a1, rel=1e-12)


def test_slosh_frequency_rederives_the_pendulum_length(quick):
    ts = quick.slices[1]
    spec = _spec(_u(name="w", target="slosh.frequency"), _u(name="c", target="slosh.damping"))
    _, new = dispersed_case(quick, ts, spec, [1.25, 3.0])
    s0, s1 = ts.slosh[0], new.slosh[0]
    assert s1.frequency == pytest.approx(1.25 * s0.frequency, rel=1e-14)
    assert s1.pendulum_length == pytest.approx(ts.axial_acceleration / s1.frequency**2, rel=1e-14)
    assert s1.damping == pytest.approx(3.0 * s0.damping)


def test_sensor_slope_scales_only_the_rotations_at_the_sensor(quick):
    ts = quick.slices[0]
    spec = _spec(_u(name="s", target="sensor.slope", sensors="gyro", modes="bend2.pitch"))
    _, new = dispersed_case(quick, ts, spec, [1.5])
    i = ts.modes.stations.index(quick.sensor("gyro").station)
    j = ts.modes.labels.index("bend2.pitch")
    expect = np.array(ts.modes.shapes)
    expect[i, 3:6, j] *= 1.5
    np.testing.assert_array_equal(new.modes.shapes, expect)


def test_n_alpha_scales_mu_alpha_and_its_companions(quick):
    ts = quick.slices[1]
    spec = _spec(_u(name="n", target="aero.n_alpha"))
    v1, new = dispersed_case(quick, ts, spec, [1.3])
    assert slice_summary(v1, new).mu_alpha == pytest.approx(1.3 * slice_summary(quick, ts).mu_alpha)
    assert new.aero.n_beta == pytest.approx(1.3 * ts.aero.n_beta)
    if ts.aero.cn_alpha is not None:
        assert new.aero.cn_alpha == pytest.approx(1.3 * ts.aero.cn_alpha)


def test_offsets_are_in_the_specification_units(heavy):
    vehicle, _ = heavy
    ts = vehicle.slices[3]
    inch = _spec({"name": "cg", "target": "mass.cg_x", "apply": "offset", "distribution": "normal",
                  "mean": 0.0, "std": 1.0}, units="in-slinch-s")  # fmt: skip
    _, new = dispersed_case(vehicle, ts, inch, [2.0])
    assert new.mass.cg[0] - ts.mass.cg[0] == pytest.approx(2 * 0.0254, rel=1e-12)
    slug = _spec({"name": "m", "target": "slosh.mass", "tanks": "lox1", "apply": "offset",
                  "distribution": "uniform", "low": -1.0, "high": 1.0}, units="in-slinch-s")  # fmt: skip
    _, new = dispersed_case(vehicle, ts, slug, [1.0])
    old = {s.tank: s.mass for s in ts.slosh}
    assert {s.tank: s.mass - old[s.tank] for s in new.slosh}["lox1"] == pytest.approx(
        175.126835, rel=1e-8
    )


def test_actuator_and_delay_change_the_vehicle_and_the_loop(quick):
    ts = quick.slices[0]
    spec = _spec(_u(name="bw", target="actuator.bandwidth"),
                 {"name": "d", "target": "delay", "apply": "offset", "distribution": "uniform",
                  "low": 0.0, "high": 0.02})  # fmt: skip
    v1, _ = dispersed_case(quick, ts, spec, [0.8, 0.015])
    assert v1.actuator.bandwidth == pytest.approx(0.8 * quick.actuator.bandwidth)
    assert v1.controller.delay == pytest.approx(quick.controller.delay + 0.015)
    assert tvc_loop(v1, ts).delay - tvc_loop(quick, ts).delay == pytest.approx(0.015)
    assert quick.controller.delay == 0.01  # the nominal vehicle is untouched


def test_draws_must_match_the_columns(quick):
    ts = quick.slices[0]
    b = CaseBuilder(_spec(_u(name="n", target="aero.n_alpha")), quick, ts)
    with pytest.raises(DispersionSpecError, match=r"expected shape \(1,\)"):
        b.build([1.0, 2.0])
    with pytest.raises(DispersionSpecError, match="missing columns"):
        b.build({"m": 1.0})


def test_a_case_that_is_not_physical_raises_a_model_error(quick):
    ts = quick.slices[1]
    spec = _spec({"name": "T", "target": "thrust", "distribution": "discrete", "values": [0.0]})
    with pytest.raises(ModelError, match="axial acceleration"):
        dispersed_case(quick, ts, spec, [0.0])


def test_truncated_plants_are_classified_with_the_modes_they_keep(quick):
    from rocketlin.loops import LoopOptions
    from rocketlin.plant import PlantOptions

    spec = _spec(_u(name="n", target="aero.n_alpha"))
    opts = LoopOptions(plant=PlantOptions(n_modes=1, include_slosh=False))
    task = SliceTask(vehicle=quick, slice_index=0, axis="pitch", spec=spec, loop_options=opts)
    rec = evaluate_cases(task, [0], [[1.0]]).records[0]
    assert set(rec["stabilisation"]) == {"bend1.pitch"}
    full = SliceTask(vehicle=quick, slice_index=0, axis="pitch", spec=spec)
    rec = evaluate_cases(full, [0], [[1.0]]).records[0]
    assert set(rec["stabilisation"]) == {"bend1.pitch", "bend2.pitch", "slosh.prop"}
