"""Vehicle data as users bring it: rigid-only slices, massless engines (no tail-wags-dog), planar
inertia, drift gains and navigation sensors, all through write and reload."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import numpy as np
import pytest

from rocketlin.errors import VehicleDataError
from rocketlin.plant import PlantOptions, build_plant
from rocketlin.vehicle import load_vehicle, vehicle_from_dict, write_vehicle

ROOT = Path(__file__).resolve().parents[2]


def _example() -> dict:
    text = (ROOT / "vehicles" / "README.md").read_text(encoding="utf-8")
    return tomllib.loads(re.findall(r"^```toml\n(.*?)^```", text, flags=re.S | re.M)[0])


def test_rigid_only_slice_from_no_mode_table_and_from_a_zero_mode_file(tmp_path):
    doc = _example()
    v = vehicle_from_dict(doc, source="x.toml")
    p = build_plant(v, v.slices[0])
    assert p.n_modes == 0 and {k for k in p.kinds} == {"rigid", "slosh"}
    (tmp_path / "none.toml").write_text("[modes]\nfrequency_hz = []\n", encoding="utf-8")
    doc["slices"][0]["modes"] = {"file": "none.toml", "format": "stations"}
    v2 = vehicle_from_dict(doc, source="x.toml", base_dir=tmp_path)
    assert v2.slices[0].modes.count == 0
    np.testing.assert_allclose(build_plant(v2, v2.slices[0]).system.A, p.system.A)
    assert any("rigid only" in n for n in v.notes)


def test_massless_engine_has_no_tail_wags_dog_terms():
    """δ̈ drives nothing when m_e = I_eg = 0; the TWD zero of θ/δ moves to infinity."""
    doc = _example()
    doc["engines"][0].update(mass=0.0, cg_offset=0.0, inertia_gimbal=0.0)
    v = vehicle_from_dict(doc, source="x.toml")
    p = build_plant(v, v.slices[0])
    assert np.all(p.B[:, p.inputs.index("tvc.pitch.delta_ddot")] == 0.0)
    assert any("massless" in n for n in v.notes)
    heavy = vehicle_from_dict(_example(), source="x.toml")
    ph = build_plant(heavy, heavy.slices[0])
    assert np.any(ph.B[:, ph.inputs.index("tvc.pitch.delta_ddot")] != 0.0)


def test_negative_engine_mass_is_still_an_error():
    doc = _example()
    doc["engines"][0]["mass"] = -1.0
    with pytest.raises(VehicleDataError, match=r"engines\[0\]\.mass: expected a non-negative"):
        vehicle_from_dict(doc, source="x.toml")


def test_planar_inertia_gives_the_pitch_plant_of_the_full_tensor_and_refuses_roll():
    full = vehicle_from_dict(_example(), source="x.toml")
    doc = _example()
    mass = doc["slices"][0]["mass"]
    inertia = mass.pop("inertia")
    mass["inertia_pitch"] = inertia[1][1]
    planar = vehicle_from_dict(doc, source="x.toml")
    for plane in ("pitch", "yaw"):
        a = build_plant(full, full.slices[0], options=PlantOptions(plane=plane)).system
        b = build_plant(planar, planar.slices[0], options=PlantOptions(plane=plane)).system
        np.testing.assert_array_equal(a.A, b.A)
        np.testing.assert_array_equal(a.B, b.B)
    with pytest.raises(Exception, match="planar mass properties only"):
        build_plant(planar, planar.slices[0], options=PlantOptions(plane="three_axis"))
    mass["inertia"] = inertia
    with pytest.raises(VehicleDataError, match="not both"):
        vehicle_from_dict(doc, source="x.toml")


def test_drift_gains_schedule_and_navigation_survive_write_and_reload(tmp_path):
    doc = _example()
    doc["controller"]["schedule"] = {
        "times": [0.0, 100.0],
        "pitch": {"kp": [1.0, 2.0], "kvel": [1e-3, 2e-3], "kpos": [0.0, 1e-5]},
    }
    doc["controller"]["pitch"]["kv"] = 3e-4
    doc["sensors"].append({"name": "acc", "kind": "accelerometer", "station": "imu"})
    doc["controller"]["accelerometer"] = "acc"
    v = vehicle_from_dict(doc, source="x.toml")
    assert v.controller.axes["pitch"].kvel == 1e-3
    for units in ("SI", "in-slinch-s"):
        path = write_vehicle(v, tmp_path / f"v_{units}.toml", units=units)
        w = load_vehicle(path)
        assert w.controller.navigation == "ins"
        for k in ("kp", "kd", "kv", "kvel", "kpos"):
            assert getattr(w.controller.axes["pitch"], k) == pytest.approx(
                getattr(v.controller.axes["pitch"], k), rel=1e-12
            )
        np.testing.assert_allclose(
            w.controller.schedule.gains["pitch"]["kvel"], [1e-3, 2e-3], rtol=1e-12
        )
        assert w.slices[0].modes.count == 0


def test_gain_units_convert_at_the_boundary():
    """kvel is rad/(L/s): 1 rad per (in/s) is 1/0.0254 rad per (m/s)."""
    doc = _example()
    doc["controller"]["pitch"].update(kvel=1.0, kpos=1.0)
    si = vehicle_from_dict(doc, source="x.toml").controller.axes["pitch"]
    doc["units"]["system"] = "in-slinch-s"
    inch = vehicle_from_dict(doc, source="x.toml").controller.axes["pitch"]
    assert inch.kvel == pytest.approx(si.kvel / 0.0254)
    assert inch.kpos == pytest.approx(si.kpos / 0.0254)
    assert inch.kp == si.kp


def test_navigation_sensor_has_no_instrument_dynamics():
    doc = _example()
    doc["sensors"][2]["bandwidth"] = 50.0
    with pytest.raises(VehicleDataError, match=r"sensors\[2\]\.bandwidth: a navigation sensor"):
        vehicle_from_dict(doc, source="x.toml")


def test_validate_prints_the_default_actuator_the_form_and_the_thrusts(tmp_path, capsys):
    import tomli_w

    from rocketlin.cli import EXIT_OK, main

    doc = _example()
    del doc["actuator"]
    coef = tomllib.loads(
        re.findall(
            r"^```toml\n(.*?)^```",
            (ROOT / "vehicles" / "README.md").read_text(encoding="utf-8"),
            flags=re.S | re.M,
        )[2]
    )
    doc["slices"].append({**coef["slices"][0], "t": 60.0})
    path = tmp_path / "v.toml"
    path.write_text(tomli_w.dumps(doc), encoding="utf-8")
    assert main(["validate", str(path)]) == EXIT_OK
    out = capsys.readouterr().out
    assert "actuator: second_order, ω_a 60 rad/s, ζ_a 0.6" in out
    assert "note: no [actuator] table: the default second_order actuator is used" in out
    assert "physical form; T_c 4e+05 N of F 4e+05 N, D 2e+04 N" in out
    assert "coefficient form" in out
    # the controller, with the navigation sensor and the drift gain the example flies
    assert "controller: attitude imu, rate 1·gyro, navigation ins (kpos, kvel); 1 filters" in out
    assert (
        "  pitch: kp 1.5 rad/rad, kd 0.6 s, ki 0 1/s, ka 0 rad/(m/s²);"
        " drift kv 0 rad/(m/s), kpos 0 rad/m, kvel 0.001 rad/(m/s)\n" in out
    )
    assert "  yaw: kp 1.5 rad/rad, kd 0.6 s, ki 0 1/s, ka 0 rad/(m/s²)\n" in out  # no drift


def test_validate_prints_scheduled_drift_gains_in_si(tmp_path, capsys):
    """kvel given per (in/s) in an inch file is printed in rad/(m/s): 0.0254 rad/(in/s) is
    1 rad/(m/s)."""
    import tomli_w

    from rocketlin.cli import EXIT_OK, main

    doc = _example()
    doc["controller"]["schedule"] = {
        "times": [0.0, 100.0],
        "pitch": {"kp": [1.0, 2.0], "kd": [0.5, 0.6], "kvel": [0.0254, 0.0508]},
    }
    doc["units"]["system"] = "in-slinch-s"
    path = tmp_path / "v.toml"
    path.write_text(tomli_w.dumps(doc), encoding="utf-8")
    assert main(["validate", str(path)]) == EXIT_OK
    out = capsys.readouterr().out
    assert (
        "  pitch scheduled (linear, 2 breakpoints): kp 1…2 rad/rad, kd 0.5…0.6 s,"
        " kvel 1…2 rad/(m/s)" in out
    )
