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
