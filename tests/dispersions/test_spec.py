"""Dispersion specifications: parsing, where they are found, and validation before any work."""

from __future__ import annotations

import shutil

import pytest

from rocketlin.dispersions import (
    DispersionSpecError,
    Executor,
    Normal,
    TruncatedNormal,
    find_dispersion_spec,
    load_dispersion_spec,
    load_vehicle_with_dispersions,
    run_dispersions,
    spec_from_dict,
)

from .conftest import HEAVY, QUICK, small_table

EMBEDDED = """

[dispersions]
seed = 3
cases = 5

[[dispersions.parameters]]
target = "mode.frequency"
distribution = "uniform"
low = 0.9
high = 1.1

[[dispersions.parameters]]
target = "mass.cg_x"
apply = "offset"
distribution = "normal"
mean = 0.0
std = 0.05
"""


def _copy_quickstart(tmp_path, extra=""):
    shutil.copytree(QUICK.parent / "quickstart_modes", tmp_path / "quickstart_modes")
    path = tmp_path / "quickstart.toml"
    path.write_text(QUICK.read_text() + extra)
    return path


def test_example_specification_beside_the_heavy_launcher(heavy):
    vehicle, spec = heavy
    assert find_dispersion_spec(HEAVY) == HEAVY.with_name("heavy_launcher.dispersions.toml")
    assert spec.source.endswith("heavy_launcher.dispersions.toml")
    assert (spec.sampling, spec.seed, spec.cases, spec.units) == ("random", 2024, 1000, "SI")
    names = [p.name for p in spec.parameters]
    assert names[:3] == ["bend_freq", "bend_damping", "gyro_slope"]
    n_alpha = spec.parameters[names.index("n_alpha")]
    assert isinstance(n_alpha.distribution, TruncatedNormal) and n_alpha.apply == "scale"
    assert spec.parameters[names.index("cg")].apply == "offset"
    spec.check(vehicle)


def test_table_inside_the_vehicle_file(tmp_path):
    path = _copy_quickstart(tmp_path, EMBEDDED)
    vehicle, spec = load_vehicle_with_dispersions(path)
    assert vehicle.name == "quickstart" and len(vehicle.slices) == 3
    assert spec.source == str(path) and spec.units == "SI"  # the vehicle file's units.system
    assert [p.name for p in spec.parameters] == ["mode.frequency", "mass.cg_x"]
    assert isinstance(spec.parameters[1].distribution, Normal)
    spec.check(vehicle)


def test_no_specification_and_an_explicit_one(tmp_path):
    path = _copy_quickstart(tmp_path)
    assert load_vehicle_with_dispersions(path)[1] is None
    other = tmp_path / "mine.toml"
    other.write_text(EMBEDDED)
    assert load_vehicle_with_dispersions(path, spec_path=other)[1].seed == 3
    assert load_dispersion_spec(other, default_units="SI").cases == 5


def _error(table, vehicle=None, *, units="SI"):
    with pytest.raises(DispersionSpecError) as info:
        spec = spec_from_dict(table, source="s.toml", default_units=units)
        if vehicle is not None:
            spec.check(vehicle)
    return str(info.value)


def _one(**param):
    return {"parameters": [param]}


@pytest.mark.parametrize(
    "table, words",
    [
        (_one(target="mode.frequncy", distribution="uniform", low=0.9, high=1.1),
         ["s.toml", "parameters[0].target", "unknown parameter", "mode.frequncy"]),
        (_one(target="mode.frequency", distribution="uniform", lo=0.9, high=1.1),
         ["parameters[0]", "unknown key", "lo"]),
        (_one(target="aero.n_alpha", distribution="normal", mean=1.0, std=-0.05),
         ["parameters[0]", "std", "-0.05"]),
        (_one(target="aero.n_alpha", distribution="normal", mean=1.0),
         ["parameters[0]", "std", "required"]),
        (_one(target="aero.n_alpha", distribution="gamma", mean=1.0),
         ["parameters[0].distribution", "gamma"]),
        (_one(target="mode.shape", apply="offset", distribution="uniform", low=0.0, high=1.0),
         ["parameters[0]", "apply", "scale"]),
        ({"sampler": "lhs", **_one(target="delay", distribution="uniform", low=0, high=1)},
         ["unknown key", "sampler"]),
        ({"sampling": "corners", **_one(target="delay", distribution="uniform", low=0, high=1)},
         ["corners"]),
        ({"corners": ["nope"], **_one(target="delay", distribution="uniform", low=0, high=1)},
         ["corners", "nope"]),
        ({"parameters": [dict(name="a", target="delay", distribution="uniform", low=0, high=1)] * 2},
         ["unique", "a"]),
        ({"parameters": []}, ["parameters", "non-empty"]),
        ({"seed": -1, **_one(target="delay", distribution="uniform", low=0, high=1)}, ["seed"]),
    ],
)  # fmt: skip
def test_malformed_specifications_name_the_key(table, words):
    message = _error(table)
    for w in words:
        assert w in message, message


def test_offsets_with_a_dimension_need_a_unit_system():
    table = _one(target="mass.cg_x", apply="offset", distribution="normal", mean=0.0, std=0.1)
    assert "dispersions.units" in _error(table, units=None)
    # frequencies, times and factors do not depend on the unit system
    spec_from_dict(_one(target="delay", apply="offset", distribution="uniform", low=0, high=0.01))


@pytest.mark.parametrize(
    "param, words",
    [
        # a bound that makes the vehicle mass negative (whole-vehicle masses are < 1e6 kg)
        (dict(target="mass.mass", apply="offset", distribution="uniform", low=-1e7, high=0.0),
         ["parameters[0]", "mass.mass", "slice", "whole-vehicle mass", "> 0"]),
        # a normal is checked over mean ± 6 std: 1 − 6·0.2 < 0
        (dict(target="mass.mass", distribution="normal", mean=1.0, std=0.2),
         ["parameters[0]", "whole-vehicle mass", "> 0"]),
        (dict(target="slosh.mass", tanks=["prop"], distribution="uniform", low=-0.1, high=1.0),
         ["slosh mass", "'prop'", "> 0"]),
        (dict(target="mode.frequency", apply="offset", distribution="uniform", low=-1e4, high=0),
         ["bending frequency", "> 0"]),
        (dict(target="mode.damping", distribution="uniform", low=-1.0, high=1.0),
         ["modal damping", "≥ 0"]),
        (dict(target="delay", apply="offset", distribution="uniform", low=-1.0, high=0.0),
         ["transport delay", "≥ 0"]),
        (dict(target="actuator.bandwidth", distribution="discrete", values=[0.0, 1.0]),
         ["actuator bandwidth", "> 0"]),
        (dict(target="mode.frequency", modes=["flex*"], distribution="uniform", low=0.9, high=1.1),
         ["parameters[0]", "modes", "flex*", "matches no mode"]),
        (dict(target="thrust", engines=["booster"], distribution="uniform", low=0.9, high=1.1),
         ["engines", "booster"]),
    ],
)  # fmt: skip
def test_bounds_and_names_are_checked_against_the_vehicle(quick, param, words):
    message = _error(_one(**param), quick)
    for w in words:
        assert w in message, message


class _NoWork(Executor):
    def map_batches(self, fn, payloads, batches):
        raise AssertionError("a bad specification reached the executor")


def test_a_bad_specification_stops_the_run_before_any_work(quick, tmp_path):
    spec = spec_from_dict(
        _one(target="mass.mass", apply="offset", distribution="uniform", low=-1e7, high=0.0),
        default_units="SI",
    )
    out = tmp_path / "run"
    with pytest.raises(DispersionSpecError, match="whole-vehicle mass"):
        run_dispersions(quick, spec, cases=4, executor=_NoWork(), out=out)
    assert not out.exists()


def test_spec_round_trips_through_its_dict(small_spec):
    again = spec_from_dict(small_spec.to_dict(), source="again", default_units="SI")
    assert again.to_dict() == small_spec.to_dict()
    assert again.fingerprint() == small_spec.fingerprint()
    assert small_spec.with_options(cases=99).fingerprint() == small_spec.fingerprint()
    assert small_spec.with_options(seed=8).fingerprint() != small_spec.fingerprint()
    assert spec_from_dict(small_table(), default_units="SI").parameters[4].name == "act"
