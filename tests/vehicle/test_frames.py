"""Axis conventions: the FEM x-aft frames map to the body frame as proper rotations.

Invariant (docs/theory/conventions.md): for a beam along x, after conversion to the body frame the rotation
shape equals the derivative of the translation shape: r_z = +d t_y/dx and r_y = −d t_z/dx.
Checked on a non-uniform beam written in inches/slinches with x aft (both flips) and read back.
"""

from __future__ import annotations

import numpy as np
import pytest

from rocketlin.frames import Frame
from rocketlin.structures import BeamModel, free_free_modes
from rocketlin.units import unit_system
from rocketlin.vehicle import FEMBody
from rocketlin.vehicle.modefiles import read_node_modes, to_mode_set, write_node_modes


@pytest.mark.parametrize("frame", [Frame(), Frame("aft", "z"), Frame("aft", "y")])
def test_slope_equals_derivative_of_translation_after_conversion(tmp_path, frame):
    x = np.linspace(0.0, -30.0, 121)  # nose to tail, body frame
    mid = 0.5 * (x[1:] + x[:-1])
    beam = BeamModel(
        x=x,
        mass_per_length=800 + 400 * np.sin(mid / 5) ** 2,
        ei_y=2e10 * (1 + 0.5 * np.cos(mid / 7)),
    )
    modes = free_free_modes(beam, n_modes_per_plane=3)
    ids = np.arange(1, beam.n_nodes + 1)
    path = write_node_modes(
        tmp_path / "m.npz",
        ids,
        modes.shapes,
        modes.frequencies,
        units=unit_system("in-slinch-s"),
        frame=frame,
    )
    raw = read_node_modes(path)
    ms = to_mode_set(
        raw,
        units=unit_system("in-slinch-s"),
        frame=frame,
        station_points={f"n{i}": int(i) for i in ids},
        body=FEMBody(False, False),
    )
    xs = beam.x
    order = [f"n{int(i)}" for i in ids]
    # ascending x in the beam ↔ node ids in the beam's stored order
    shapes = np.stack([ms.shape(n) for n in order])  # (n_nodes, 6, n_modes)
    interior = slice(2, -2)
    d_ty = np.gradient(shapes[:, 1, :], xs, axis=0)
    d_tz = np.gradient(shapes[:, 2, :], xs, axis=0)
    scale = np.abs(shapes[:, 3:, :]).max()
    np.testing.assert_allclose(shapes[interior, 5, :], d_ty[interior], atol=2e-3 * scale)
    np.testing.assert_allclose(shapes[interior, 4, :], -d_tz[interior], atol=2e-3 * scale)
    # the check can fail: the opposite sign (what an improper x-only flip gives) is far off
    assert np.abs(shapes[interior, 5, :] + d_ty[interior]).max() > 0.5 * scale


def test_improper_frames_are_rejected():
    from rocketlin.errors import VehicleDataError

    with pytest.raises(VehicleDataError, match="proper rotation"):
        Frame("aft", None)
    with pytest.raises(VehicleDataError, match="left-handed"):
        Frame("forward", "z")


def test_inertia_tensor_rotates_with_products_of_inertia():
    frame = Frame("aft", "z")
    inertia = np.array([[10.0, 1.0, 2.0], [1.0, 50.0, 3.0], [2.0, 3.0, 60.0]])
    body = frame.tensor_to_body(inertia)
    r = np.diag([-1.0, 1.0, -1.0])
    np.testing.assert_allclose(body, r @ inertia @ r.T)
    assert body[0, 1] == -1.0 and body[0, 2] == 2.0 and body[1, 2] == -3.0
    np.testing.assert_allclose(frame.tensor_from_body(body), inertia)
