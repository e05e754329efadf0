"""Vehicle file loading: unit/axis conversion invariance and clear errors for bad input."""

from __future__ import annotations

import copy
import math
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from rocketlin.errors import RocketlinError, VehicleDataError
from rocketlin.frames import Frame
from rocketlin.vehicle import load_vehicle, slice_summary, vehicle_from_dict, write_vehicle

ROOT = Path(__file__).resolve().parents[2]
QUICKSTART = ROOT / "vehicles" / "quickstart.toml"
HEAVY = ROOT / "vehicles" / "heavy_launcher.toml"


def _doc(path: Path) -> dict:
    return tomllib.loads(path.read_text())


def assert_same_vehicle(a, b, *, rtol=1e-11):
    """Every number of two Vehicles agrees (SI, body frame)."""
    assert a.name == b.name
    assert [s.t for s in a.slices] == pytest.approx([s.t for s in b.slices], rel=rtol)
    assert a.stations.keys() == b.stations.keys()
    for name in a.stations:
        np.testing.assert_allclose(
            a.stations[name].position, b.stations[name].position, rtol=rtol, atol=1e-9
        )
    for ea, eb in zip(a.engines, b.engines, strict=True):
        np.testing.assert_allclose(ea.position, eb.position, rtol=rtol, atol=1e-9)
        for attr in ("mass", "cg_offset", "inertia_gimbal", "max_deflection"):
            assert getattr(ea, attr) == pytest.approx(getattr(eb, attr), rel=rtol)
    for sa, sb in zip(a.slices, b.slices, strict=True):
        assert sa.mass.mass == pytest.approx(sb.mass.mass, rel=rtol)
        np.testing.assert_allclose(sa.mass.cg, sb.mass.cg, rtol=rtol, atol=1e-9)
        np.testing.assert_allclose(sa.mass.inertia, sb.mass.inertia, rtol=rtol, atol=1e-6)
        for attr in ("qbar", "velocity", "drag", "mach"):
            assert getattr(sa, attr) == pytest.approx(getattr(sb, attr), rel=rtol, abs=1e-9)
        assert dict(sa.thrust) == pytest.approx(dict(sb.thrust), rel=rtol)
        assert sa.aero.n_alpha == pytest.approx(sb.aero.n_alpha, rel=rtol)
        assert sa.aero.x_cp == pytest.approx(sb.aero.x_cp, rel=rtol)
        for ka, kb in zip(sa.slosh, sb.slosh, strict=True):
            assert ka.tank == kb.tank
            assert (ka.mass, ka.frequency, ka.damping) == pytest.approx(
                (kb.mass, kb.frequency, kb.damping), rel=rtol
            )
            np.testing.assert_allclose(ka.position, kb.position, rtol=rtol, atol=1e-9)
        ma, mb = sa.modes, sb.modes
        np.testing.assert_allclose(ma.frequencies, mb.frequencies, rtol=rtol)
        np.testing.assert_allclose(ma.damping, mb.damping, rtol=rtol)
        common = [s for s in ma.stations if s in mb.stations]
        assert common
        # Mode shapes come from an eigensolver whose last digits depend on BLAS threading. The
        # error of an eigenvector is ~ eps·‖K‖/gap (Davis–Kahan): scale the absolute tolerance
        # by the retained spectrum's λ_max/min gap, with 1e-12 (≈ 4500 eps) covering the FEM's
        # ‖K‖ beyond the retained modes. A unit or frame error is O(1) relative, far above it.
        lam = np.sort(np.asarray(ma.frequencies) ** 2)
        gaps = np.diff(lam)
        gaps = gaps[gaps > 1e-9 * lam.max()]  # degenerate pitch/yaw pairs are separate planes
        conditioning = lam.max() / gaps.min() if gaps.size else 1.0
        scale = np.abs(ma.shapes).max()
        for name in common:
            np.testing.assert_allclose(
                ma.shape(name), mb.shape(name), rtol=1e-9, atol=1e-12 * conditioning * scale
            )


# --------------------------------------------------------------------------- the example vehicles
def test_quickstart_loads():
    v = load_vehicle(QUICKSTART)
    assert len(v.slices) >= 3
    assert all(s.modes.count >= 2 for s in v.slices)


def test_heavy_launcher_meets_the_specification():
    v = load_vehicle(HEAVY)
    assert v.units == "in-slinch-s" and v.frame.x == "aft"
    assert len(v.slices) >= 6
    assert sum(e.gimballed for e in v.engines) >= 4
    assert sum(s.kind == "rate_gyro" for s in v.sensors) == 2
    assert any(s.kind == "attitude" for s in v.sensors)
    for s in v.slices:
        pitch_plane = np.abs(s.modes.shapes[:, [2, 4], :]).max(axis=(0, 1)) > 0  # tz or ry
        yaw_plane = np.abs(s.modes.shapes[:, [1, 5], :]).max(axis=(0, 1)) > 0  # ty or rz
        assert pitch_plane.sum() >= 8 and yaw_plane.sum() >= 8, s.name
        assert sum(lab.endswith("pitch") for lab in s.modes.labels) == pitch_plane.sum()
        assert len(s.slosh) == (4 if "h1_fixed" in s.thrust else 2), s.name  # 2 tanks per stage
        summ = slice_summary(v, s)
        # realistic ranges for a large launcher (Greensite; SP-8036): μ_c ~ 0.3–10 1/s², |μ_α| < 3
        assert 0.3 < summ.mu_c < 10.0, (s.name, summ.mu_c)
        assert -0.5 < summ.mu_alpha < 3.0, (s.name, summ.mu_alpha)
        assert 0.3 < summ.mode_frequencies_hz[0] < 6.0, (s.name, summ.mode_frequencies_hz)
    masses = [s.mass.mass for s in v.slices]
    assert masses == sorted(masses, reverse=True)  # propellant depletes
    assert 4.5e5 < v.slices[0].mass.mass < 6.5e5
    labels = {s.label for s in v.slices}
    assert {"liftoff", "max-q", "pre-staging"} <= labels


def test_heavy_launcher_in_fem_units_equals_the_same_vehicle_written_in_si(tmp_path):
    """The generator writes the heavy launcher again in SI with x forward; both load alike."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "make_heavy", ROOT / "vehicles" / "make_heavy_launcher.py"
    )
    gen = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = gen  # dataclasses in the script need their module registered
    try:
        spec.loader.exec_module(gen)
    finally:
        del sys.modules[spec.name]
    si_path = gen.build(tmp_path / "heavy_si.toml", units="SI", frame=Frame())
    si = load_vehicle(si_path)
    fem = load_vehicle(HEAVY)
    assert si.units == "SI" and fem.units == "in-slinch-s"
    assert_same_vehicle(
        fem, si, rtol=1e-9
    )  # committed file vs regenerated: also proves it is current


@pytest.mark.parametrize(
    ("units", "frame"),
    [("SI", Frame()), ("in-slinch-s", Frame("aft", "z")), ("ft-slug-s", Frame("aft", "y"))],
)
def test_write_and_reload_in_any_units_and_frame(tmp_path, units, frame):
    v = load_vehicle(QUICKSTART)
    path = write_vehicle(v, tmp_path / "qs.toml", units=units, frame=frame)
    assert_same_vehicle(v, load_vehicle(path))


def test_unit_factors_against_hand_numbers(tmp_path):
    """1 slinch = 175.126835 kg, 1 slinch·in² = 0.1129848 kg·m², 1 lbf = 4.448222 N (docs/theory/conventions.md)."""
    v = load_vehicle(QUICKSTART)
    path = write_vehicle(v, tmp_path / "qs.toml", units="in-slinch-s", frame=Frame("aft", "z"))
    doc = _doc(path)
    s0 = doc["slices"][0]
    assert s0["mass"]["mass"] * 175.126835 == pytest.approx(v.slices[0].mass.mass, rel=1e-8)
    assert s0["mass"]["inertia"][1][1] * 0.1129848 == pytest.approx(
        v.slices[0].mass.inertia[1, 1], rel=1e-6
    )
    assert s0["thrust"]["main"] * 4.448222 == pytest.approx(v.slices[0].thrust["main"], rel=1e-6)
    # x aft: the file's station coordinate is minus the body one, in inches
    assert doc["stations"]["gimbal"]["x"] * -0.0254 == pytest.approx(
        v.stations["gimbal"].x, rel=1e-12
    )


# --------------------------------------------------------------------------- bad input
def _load(doc: dict, base: Path = QUICKSTART.parent):
    return vehicle_from_dict(doc, source="bad.toml", base_dir=base)


def _mutated(path_keys, value, *, delete=False):
    doc = copy.deepcopy(_doc(QUICKSTART))
    target = doc
    for k in path_keys[:-1]:
        target = target[k]
    if delete:
        del target[path_keys[-1]]
    else:
        target[path_keys[-1]] = value
    return doc


@pytest.mark.parametrize(
    ("path", "value", "delete", "expect"),
    [
        (
            ("slices", 0, "mass", "mass"),
            None,
            True,
            ["bad.toml", "slices[0].mass.mass", "required"],
        ),
        (("units", "system"), "cgs", False, ["units.system", "cgs"]),
        (
            ("slices", 1, "mass", "cg"),
            [1.0, 2.0],
            False,
            ["slices[1].mass.cg", "shape (3)", "m", "(2,)"],
        ),
        (("slices", 0, "mass", "mass"), -5.0, False, ["slices[0].mass.mass", "positive", "kg"]),
        (("slices", 0, "qbar"), math.nan, False, ["slices[0].qbar", "finite", "N/m²"]),
        (("slices", 2, "velocity"), math.inf, False, ["slices[2].velocity", "finite", "m/s"]),
        (
            ("engines", 0, "station"),
            "nowhere",
            False,
            ["engines[0].station", "nowhere", "not declared"],
        ),
        (("slices", 1, "t"), 1.0, False, ["slices[1].t", "duplicate slice time"]),
        (
            ("slices", 0, "mass", "inertia"),
            [[1, 0, 0], [0, -1, 0], [0, 0, 1]],
            False,
            ["inertia", "positive definite"],
        ),
        (("slices", 0, "thrust", "ghost"), 1.0e5, False, ["slices[0].thrust.ghost", "no engine"]),
        (("slices", 0, "mass", "cg_ofset"), 1.0, False, ["unknown key", "cg_ofset"]),
        (("engines", 0, "mass"), "heavy", False, ["engines[0].mass", "number", "kg"]),
        (("controller", "rate_blend"), {"gyro": 0.5}, False, ["rate_blend", "sum to 1"]),
        (
            ("controller", "rate_blend"),
            {"imu": 1.0},
            False,
            ["rate_blend.imu", "attitude", "rate_gyro"],
        ),
        (("slices", 0, "slosh", "prop", "omega"), None, True, ["frequency_hz", "exactly one"]),
        (("slices", 0, "modes", "file"), "missing_modes.toml", False, ["missing_modes.toml"]),
        (("frame",), {"x": "aft"}, False, ["frame.flip", "proper rotation"]),
        (("slices", 0, "aero", "x_cp"), [1.0], False, ["slices[0].aero.x_cp", "m"]),
    ],
)
def test_bad_input_names_file_key_and_unit(path, value, delete, expect):
    with pytest.raises(VehicleDataError) as info:
        _load(_mutated(path, value, delete=delete))
    message = str(info.value)
    for fragment in expect:
        assert fragment in message, message


def test_mode_node_map_missing_a_station(tmp_path):
    """A nodes/punch mode set whose station-to-node map misses a station the slice uses."""
    doc = _doc(HEAVY)
    nodes = doc["slices"][0]["modes"]["station_nodes"]
    del nodes["gyro_aft"]
    with pytest.raises(VehicleDataError) as info:
        vehicle_from_dict(doc, source="heavy.toml", base_dir=HEAVY.parent)
    assert "gyro_aft" in str(info.value) and "slices[0].modes" in str(info.value)


def test_unit_generalised_mass_is_never_assumed(tmp_path):
    doc = _doc(HEAVY)
    del doc["slices"][0]["modes"]["generalised_mass"]  # punch files carry none
    with pytest.raises(VehicleDataError, match="eneralised mass"):
        vehicle_from_dict(doc, source="heavy.toml", base_dir=HEAVY.parent)


def test_non_unit_generalised_mass_needs_explicit_renormalisation():
    doc = _doc(HEAVY)
    last = doc["slices"][-1]["modes"]
    assert last["format"] == "nodes" and last["renormalise"] is True
    last["renormalise"] = False
    with pytest.raises(VehicleDataError, match="renormalise"):
        vehicle_from_dict(doc, source="heavy.toml", base_dir=HEAVY.parent)


def test_missing_file_and_bad_toml(tmp_path):
    with pytest.raises(VehicleDataError, match="cannot read"):
        load_vehicle(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[metadata\nname = 1")
    with pytest.raises(VehicleDataError, match="not valid TOML"):
        load_vehicle(bad)


# --------------------------------------------------------------------------- property-based
hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


def _leaf_paths(node, prefix=()):
    if isinstance(node, dict):
        for k, v in node.items():
            yield prefix + (k,)
            yield from _leaf_paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield prefix + (i,)
            yield from _leaf_paths(v, prefix + (i,))


_BASE = _doc(QUICKSTART)
_PATHS = list(_leaf_paths(_BASE))
_JUNK = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-10, 10),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=5),
    st.lists(st.floats(-1e3, 1e3), max_size=4),
    st.lists(st.lists(st.integers(-2, 2), max_size=3), max_size=3),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(index=st.integers(0, len(_PATHS) - 1), value=_JUNK)
def test_mutated_files_fail_only_with_rocketlin_errors(index, value):
    """Replace or delete any key of a valid file: the loader succeeds or raises a RocketlinError."""
    path = _PATHS[index]
    doc = copy.deepcopy(_BASE)
    target = doc
    for k in path[:-1]:
        target = target[k]
    if value is None:
        del target[path[-1]]
    else:
        target[path[-1]] = value
    try:
        _load(doc)
    except RocketlinError as exc:
        assert "bad.toml" in str(exc) or "quickstart" in str(exc), str(exc)


def test_hydroelastic_declarations_survive_write_and_reload(tmp_path):
    import dataclasses

    v = load_vehicle(QUICKSTART)
    s = v.slices[0]
    kinds = tuple("slosh:prop" if lab == "bend1.pitch" else "bending" for lab in s.modes.labels)
    hydro = dataclasses.replace(s, modes=dataclasses.replace(s.modes, kinds=kinds), slosh=())
    v2 = dataclasses.replace(v, slices=(hydro, *v.slices[1:]))
    back = load_vehicle(write_vehicle(v2, tmp_path / "h.toml"))
    assert back.slices[0].modes.kinds == kinds
    assert dict(back.slices[0].modes.hydroelastic) == {"prop": ("bend1.pitch",)}


@pytest.mark.parametrize("cg_offset", [1.34e154, 1e200, 1.7e308])
def test_a_huge_engine_cg_offset_is_a_rocketlin_error(cg_offset):
    """m_e·l_e² beyond the float range (hypothesis found 1.34e154 m with a heavier engine) is an
    error naming the key, not an OverflowError from ``l_e**2``."""
    doc = copy.deepcopy(_BASE)
    doc["engines"][0]["cg_offset"] = cg_offset
    doc["engines"][0]["mass"] = 1e6
    with pytest.raises(RocketlinError, match="inertia_gimbal"):
        _load(doc)
