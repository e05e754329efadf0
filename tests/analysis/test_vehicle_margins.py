"""Vehicle-level margins: every slice and axis, failures recorded without losing the others."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from rocketlin.analysis import loop_modes, slice_margins, stability_margins, vehicle_margins
from rocketlin.loops import tvc_loop
from rocketlin.vehicle import FEMBody, load_vehicle

ROOT = Path(__file__).resolve().parents[2]


def test_every_slice_and_axis_is_analysed_and_matches_a_direct_call():
    v = load_vehicle(ROOT / "vehicles" / "quickstart.toml")
    seen = []
    results = vehicle_margins(v, axes=("pitch", "yaw"), progress=seen.append)
    assert [(r.slice_name, r.axis) for r in results] == [
        (s.name, a) for s in v.slices for a in ("pitch", "yaw")
    ]
    assert list(results) == seen
    s = v.slices[1]
    loop = tvc_loop(v, s, axis="pitch")
    direct = stability_margins(
        loop.system, delay=loop.delay, modes=loop_modes(s, "pitch"), criteria=v.criteria
    )
    got = results[2].report
    assert got.stable == direct.stable
    np.testing.assert_allclose(
        [c.frequency for c in got.crossings.all], [c.frequency for c in direct.crossings.all]
    )


def test_loop_modes_pick_the_plane_and_the_slosh():
    v = load_vehicle(ROOT / "vehicles" / "heavy_launcher.toml")
    s = v.slices[0]
    pitch = loop_modes(s, "pitch")
    names = [m.name for m in pitch.modes]
    assert all(n.endswith(".pitch") for n in names if n.startswith("bend"))
    assert sum(m.kind == "slosh" for m in pitch.modes) == len(s.slosh)
    assert sum(m.kind == "bending" for m in pitch.modes) == 8


def test_a_failing_slice_keeps_the_others():
    v = load_vehicle(ROOT / "vehicles" / "quickstart.toml")
    # mode data claiming an integrated-body FEM in a reduced-body vehicle: the plant refuses it
    wrong = dataclasses.replace(
        v.slices[1].modes, body=FEMBody(includes_slosh=True, includes_engines=True)
    )
    bad = dataclasses.replace(v.slices[1], modes=wrong)
    vehicle = dataclasses.replace(v, slices=(v.slices[0], bad, v.slices[2]))
    results = vehicle_margins(vehicle, axes=("pitch",))
    assert results[1].report is None and "fem_body" in results[1].error
    assert not results[1].passed
    assert results[0].report is not None and results[2].report is not None
    single = slice_margins(vehicle, bad)
    assert single.error == results[1].error


def test_hydroelastic_fem_modes_are_judged_as_slosh():
    v = load_vehicle(ROOT / "vehicles" / "quickstart.toml")
    s = v.slices[0]
    kinds = tuple("slosh:prop" if lab == "bend1.pitch" else "bending" for lab in s.modes.labels)
    hydro = dataclasses.replace(s, modes=dataclasses.replace(s.modes, kinds=kinds), slosh=())
    modes = {m.name: m.kind for m in loop_modes(hydro, "pitch").modes}
    assert modes == {"bend1.pitch": "slosh", "bend2.pitch": "bending"}


def test_only_the_modes_the_plant_keeps_are_classified():
    from rocketlin.loops import LoopOptions
    from rocketlin.plant import PlantOptions

    v = load_vehicle(ROOT / "vehicles" / "quickstart.toml")
    opts = LoopOptions(plant=PlantOptions(n_modes=1, include_slosh=False))
    r = slice_margins(v, v.slices[0], options=opts)
    assert [m.name for m in r.report.classified.modes] == ["bend1.pitch"]
