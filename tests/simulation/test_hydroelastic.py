"""Slosh inside the FEM: hydroelastic modes declared per tank, used as its slosh, never twice.

A copy of the quickstart declares its first pitch and yaw modes at max q to be the hydroelastic
(slosh-like) modes of tank ``prop`` and drops that slice's separate slosh entry.
"""

from __future__ import annotations

import shutil
import tomllib

import numpy as np
import pytest
import tomli_w

from rocketlin.errors import VehicleDataError
from rocketlin.plant import build_plant
from rocketlin.vehicle import FEMBody, ModeSet, load_vehicle
from rocketlin.vehicle.interpolation import slice_interpolator

from .designs import QUICKSTART

HYDRO = ["bend1.pitch", "bend1.yaw"]


def _write(tmp_path, edit) -> str:
    shutil.copytree(QUICKSTART.parent / "quickstart_modes", tmp_path / "quickstart_modes")
    doc = tomllib.loads(QUICKSTART.read_text())
    edit(doc)
    path = tmp_path / "hydro.toml"
    path.write_text(tomli_w.dumps(doc))
    return path


def _hydro(doc, *, keep_slosh=False, table=None):
    s = doc["slices"][1]
    s["modes"]["hydroelastic"] = table if table is not None else {"prop": HYDRO}
    if not keep_slosh:
        del s["slosh"]


def test_hydroelastic_modes_are_the_tanks_slosh(tmp_path):
    v = load_vehicle(_write(tmp_path, _hydro))
    s = v.slices[1]
    assert dict(s.modes.hydroelastic) == {"prop": tuple(HYDRO)}
    assert [k for k in s.modes.kinds if k != "bending"] == ["slosh:prop", "slosh:prop"]
    assert not s.slosh
    plant = build_plant(v, s)
    assert not [c for c in plant.coordinates if c.startswith("slosh.")]
    assert "bend1.pitch.pitch.q" in plant.coordinates
    # the propellant is counted once: the rigid translation mass is the whole vehicle's
    iz = plant.coordinates.index("pitch.z")
    assert plant.M[iz, iz] == pytest.approx(s.mass.mass, rel=1e-12)
    ref = load_vehicle(QUICKSTART).slices[1]
    ref_plant = build_plant(load_vehicle(QUICKSTART), ref)
    jz = ref_plant.coordinates.index("pitch.z")
    assert ref_plant.M[jz, jz] == pytest.approx(plant.M[iz, iz], rel=1e-12)


def test_a_tank_given_both_ways_is_an_error(tmp_path):
    path = _write(tmp_path, lambda d: _hydro(d, keep_slosh=True))
    with pytest.raises(VehicleDataError, match=r"slices\[1\]\.modes\.hydroelastic.*'prop'.*twice"):
        load_vehicle(path)


@pytest.mark.parametrize(
    ("table", "message"),
    [
        ({"lox": HYDRO}, "no tank called 'lox'"),
        ({"prop": ["bend9.pitch"]}, "neither a mode label"),
        ({"prop": [0]}, "neither a mode label"),
        ({"prop": []}, "non-empty list"),
        ({"prop": [1], "prop2": [1]}, "already declared hydroelastic for tank 'prop'"),
    ],
)
def test_bad_hydroelastic_declarations(tmp_path, table, message):
    def edit(doc):
        doc["tanks"].append({"name": "prop2", "station": "tank"})
        _hydro(doc, table=table)

    with pytest.raises(VehicleDataError, match=message):
        load_vehicle(_write(tmp_path, edit))


def test_one_based_numbers_work_and_interpolation_never_blends_the_two_representations(tmp_path):
    v = load_vehicle(_write(tmp_path, lambda d: _hydro(d, table={"prop": [1, 2]})))
    s = v.slices[1]
    assert s.modes.kinds[:2] == ("slosh:prop", "slosh:prop")
    interp = slice_interpolator(v)
    assert interp.breaks == (35.0, 65.0)  # slosh tank ↔ FEM slosh modes: other configurations
    assert not interp.can_interpolate(20.0)


def test_mode_kinds_are_checked_and_kept_by_select():
    body = FEMBody(includes_slosh=True, includes_engines=False)
    args = (np.array([3.0, 20.0]), np.zeros(2), ("a",), np.zeros((1, 6, 2)), ("s", "b"), body)
    ms = ModeSet(*args, kinds=("slosh:lox", "bending"))
    assert ms.select([1, 0]).kinds == ("bending", "slosh:lox")
    assert ModeSet(*args).kinds == ("bending", "bending")
    for bad in (("slosh:", "bending"), ("bending",), ("torsion", "bending")):
        with pytest.raises(VehicleDataError, match="mode kinds"):
            ModeSet(*args, kinds=bad)
