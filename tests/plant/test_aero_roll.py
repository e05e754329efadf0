"""The aerodynamic normal and side forces act at the centre of pressure, on the body axis.

A force through the roll axis exerts no roll moment and does no work in a roll rotation, so in
the three-axis plant of an axisymmetric vehicle (c.g. and c.p. on the axis, no products of
inertia) the roll coordinate has zero rows and columns in the aerodynamic stiffness and damping.
A c.p. placed off the axis (the y or z coordinate of the application point not zero) makes the
normal force roll the vehicle; the test would see it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rocketlin.plant import PlantOptions, build_plant
from rocketlin.vehicle import load_vehicle

REPO = Path(__file__).resolve().parents[2]


def test_aerodynamic_forces_exert_no_roll_moment_on_an_axisymmetric_vehicle():
    v = load_vehicle(REPO / "vehicles" / "quickstart.toml")
    for ts in v.slices:
        assert ts.aero.n_alpha != 0.0  # aerodynamics present at every slice
        plant = build_plant(v, ts, options=PlantOptions(plane="three_axis"))
        roll = plant.coordinates.index("roll.phi")
        pitch = plant.coordinates.index("pitch.theta")
        K, C = np.asarray(plant.K), np.asarray(plant.C)
        scale = max(np.abs(K).max(), np.abs(C).max())
        for mat in (K, C):
            np.testing.assert_allclose(mat[roll, :], 0.0, atol=1e-12 * scale)
            np.testing.assert_allclose(mat[:, roll], 0.0, atol=1e-12 * scale)
        # the aerodynamic terms themselves are there (pitch stiffness from N_α)
        assert abs(K[pitch, pitch]) > 1e-6 * scale
