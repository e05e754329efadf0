"""The vehicle writer is the inverse of the loader: every field of a written and reloaded
vehicle equals the original's (the loader is the independent reference: it reads the file
format, the writer only produces it).

In SI and the body frame the unit factors are 1 and the frame is the identity, so the reloaded
vehicle is equal field by field, exactly (floats are written with their shortest round-trip
representation); in other unit systems and frames, to round-off. Only the ``source`` paths
differ (the new files), and the file's recorded unit system and frame.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from rocketlin.frames import Frame
from rocketlin.vehicle import load_vehicle, write_vehicle

REPO = Path(__file__).resolve().parents[2]


def differences(a, b, *, rtol, path="vehicle"):
    """Paths where two value trees differ (``source`` paths ignored)."""
    if path.endswith(".source"):
        return []
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        if type(a) is not type(b):
            return [path]
        out = []
        for f in dataclasses.fields(a):
            out += differences(getattr(a, f.name), getattr(b, f.name), rtol=rtol,
                               path=f"{path}.{f.name}")  # fmt: skip
        return out
    if isinstance(a, dict) or hasattr(a, "keys") and hasattr(a, "items"):
        if not hasattr(b, "keys") or set(a.keys()) != set(b.keys()):
            return [path]
        return [d for k in a for d in differences(a[k], b[k], rtol=rtol, path=f"{path}[{k!r}]")]
    if isinstance(a, tuple | list):
        if not isinstance(b, tuple | list) or len(a) != len(b):
            return [path]
        return [d for i, (x, y) in enumerate(zip(a, b, strict=True))
                for d in differences(x, y, rtol=rtol, path=f"{path}[{i}]")]  # fmt: skip
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        if a.shape != b.shape or a.dtype.kind != b.dtype.kind:
            return [path]
        if a.dtype.kind in "fc":
            scale = float(np.max(np.abs(a), initial=0.0))
            ok = np.allclose(a, b, rtol=rtol, atol=rtol * scale, equal_nan=True)
            return [] if (ok if rtol else np.array_equal(a, b, equal_nan=True)) else [path]
        return [] if np.array_equal(a, b) else [path]
    if isinstance(a, float) and isinstance(b, float | int):
        if math.isnan(a):
            return [] if math.isnan(b) else [path]
        return [] if (a == b or math.isclose(a, b, rel_tol=rtol, abs_tol=rtol)) else [path]
    if type(a) is not type(b) and not (isinstance(a, int | float) and isinstance(b, int | float)):
        return [path]
    return [] if a == b else [path]


@pytest.fixture(scope="module")
def quickstart():
    return load_vehicle(REPO / "vehicles" / "quickstart.toml")


def test_si_body_frame_round_trip_is_exact(quickstart, tmp_path):
    back = load_vehicle(write_vehicle(quickstart, tmp_path / "v.toml"))
    assert differences(quickstart, back, rtol=0.0) == []


@pytest.mark.parametrize(
    ("units", "frame"),
    [
        ("in-slinch-s", Frame("aft", "z")),
        ("ft-slug-s", Frame("aft", "y")),
        ("SI", Frame("aft", "z")),
    ],
)
def test_round_trip_in_other_units_and_frames(quickstart, tmp_path, units, frame):
    back = load_vehicle(write_vehicle(quickstart, tmp_path / "v.toml", units=units, frame=frame))
    assert (back.units, back.frame) == (units, frame)  # the file's own convention is recorded
    same = dataclasses.replace(back, units=quickstart.units, frame=quickstart.frame)
    assert differences(quickstart, same, rtol=1e-12) == []


def test_the_comparison_sees_a_changed_field(quickstart):
    """The comparer itself: a one-field change deep in the tree is found, by path."""
    s = quickstart.slices[1]
    changed = dataclasses.replace(s, aero=dataclasses.replace(s.aero, n_beta=s.aero.n_beta * 1.001))
    v2 = dataclasses.replace(quickstart, slices=(quickstart.slices[0], changed,
                                                 *quickstart.slices[2:]))  # fmt: skip
    assert differences(quickstart, v2, rtol=1e-12) == ["vehicle.slices[1].aero.n_beta"]


def _rich(v):
    """The quick start with the optional forms the example files do not use: planar mass data
    (I_yy ≠ I_zz) at every slice, a sampled flight computer with the plain Tustin
    discretisation, and a filter parameter scheduled by a :class:`Scheduled` object (as the
    design layer produces it)."""
    from rocketlin.blocks.filters import Scheduled

    slices = []
    for k, s in enumerate(v.slices):
        i_yy, i_zz = s.mass.inertia[1, 1], 1.3 * s.mass.inertia[2, 2] + k
        inertia = np.diag([i_yy + i_zz, i_yy, i_zz])
        mass = dataclasses.replace(s.mass, inertia=inertia, planar=True)
        slices.append(dataclasses.replace(s, mass=mass))
    f0 = v.controller.filters[0]
    omega = f0.params["omega"]
    sched = Scheduled(np.asarray(omega["times"]), np.asarray(omega["values"]) * 1.01, "pchip",
                      "hold")  # fmt: skip
    filters = (dataclasses.replace(f0, params={**f0.params, "omega": sched}),
               *v.controller.filters[1:])  # fmt: skip
    ctl = dataclasses.replace(v.controller, sample_rate=50.0, discretisation="tustin",
                              filters=filters)  # fmt: skip
    return dataclasses.replace(v, slices=tuple(slices), controller=ctl), sched


@pytest.mark.parametrize("units", ["SI", "in-slinch-s"])
def test_optional_forms_survive_write_and_reload(quickstart, tmp_path, units):
    rich, sched = _rich(quickstart)
    back = load_vehicle(write_vehicle(rich, tmp_path / "v.toml", units=units))
    for s, b in zip(rich.slices, back.slices, strict=True):
        assert b.mass.planar
        np.testing.assert_allclose(b.mass.inertia, s.mass.inertia, rtol=1e-12)
    assert back.controller.sample_rate == pytest.approx(50.0, rel=1e-12)
    assert back.controller.discretisation == "tustin"
    omega = back.controller.filters[0].params["omega"]
    assert dict(omega, times=None, values=None) == {"times": None, "values": None,
                                                    "interpolation": "pchip", "outside": "hold"}  # fmt: skip
    np.testing.assert_allclose(omega["times"], sched.times, rtol=0)
    np.testing.assert_allclose(omega["values"], sched.values, rtol=1e-15)


def test_flight_computer_keys_at_their_defaults_are_not_written(quickstart):
    """The written file states only what differs from the defaults (a reader sees the choices
    made): the quick start's flight computer uses every default."""
    from rocketlin.vehicle import vehicle_document

    doc = vehicle_document(quickstart, modes_tables=[{}] * len(quickstart.slices))
    ctl = doc["controller"]
    for key in ("sampling", "computation_delay", "discretisation", "attitude_sample_rate",
                "anti_aliasing", "sample_rate"):  # fmt: skip
        assert key not in ctl


def test_the_file_is_utf8_whatever_the_locale(tmp_path):
    """TOML is UTF-8 (TOML 1.0 §1): a vehicle whose text holds non-ASCII characters (the quick
    start's description has an em dash) is written as UTF-8 even where the locale's encoding is
    ASCII (C locale, UTF-8 mode off), and reads back the same."""
    import os
    import subprocess
    import sys

    out = tmp_path / "written.toml"
    code = (
        "import sys; from rocketlin.vehicle import load_vehicle, write_vehicle;"
        "write_vehicle(load_vehicle(sys.argv[1]), sys.argv[2])"
    )
    env = {**os.environ, "LC_ALL": "C", "LANG": "C", "PYTHONUTF8": "0", "PYTHONPATH": str(REPO)}
    subprocess.run([sys.executable, "-c", code, str(REPO / "vehicles" / "quickstart.toml"),
                    str(out)], env=env, check=True, capture_output=True)  # fmt: skip
    text = out.read_bytes().decode("utf-8")  # raises if the file is not UTF-8
    original = load_vehicle(REPO / "vehicles" / "quickstart.toml")
    assert original.description and any(ord(c) > 127 for c in original.description)
    assert original.description in text
    assert load_vehicle(out).description == original.description
