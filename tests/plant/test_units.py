"""Unit-system independence: the builder is deterministic and dimensionally homogeneous.

The vehicle loader converts files to SI at the boundary, so a vehicle written in SI and one
written in in-slinch-s reach the builder as the same SI numbers up to round-off: building from SI
values and from values converted to in-slinch-s and back (with :mod:`rocketlin.units` factors)
must give the same poles and frequency responses. Stronger: the plant equations are
dimensionally homogeneous, so feeding the builder the in-slinch-s numbers themselves (a
consistent unit system) must give identical poles (1/s is the same in both) and responses that
differ only by the unit of each signal (accelerations in in/s², angles and rates unchanged).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from rocketlin.plant import PlantOptions, build_plant
from rocketlin.units import DIMENSIONS, unit_system
from rocketlin.vehicle.model import Aero, MassProperties, ModeSet

from .test_rigid import assert_same_poles
from .test_three_axis import symmetric_vehicle

US = unit_system("in-slinch-s")


def _convert(v, f):
    """The vehicle with every dimensional value passed through ``f(value, dimension_name)``."""

    def pos(x):
        return f(np.asarray(x, dtype=float), "length")

    stations = {k: replace(s, position=pos(s.position)) for k, s in v.stations.items()}
    engines = tuple(
        replace(
            e,
            position=pos(e.position),
            mass=f(e.mass, "mass"),
            cg_offset=f(e.cg_offset, "length"),
            inertia_gimbal=f(e.inertia_gimbal, "inertia"),
        )
        for e in v.engines
    )
    tanks = tuple(replace(t, position=pos(t.position)) for t in v.tanks)
    sensors = tuple(replace(s, position=pos(s.position)) for s in v.sensors)
    slices = []
    for ts in v.slices:
        shapes = np.array(ts.modes.shapes)
        shapes[:, :3] = f(shapes[:, :3], "mode_translation")
        shapes[:, 3:] = f(shapes[:, 3:], "mode_rotation")
        modes = ModeSet(
            ts.modes.frequencies,
            ts.modes.damping,
            ts.modes.stations,
            shapes,
            ts.modes.labels,
            ts.modes.body,
        )
        slices.append(
            replace(
                ts,
                qbar=f(ts.qbar, "pressure"),
                velocity=f(ts.velocity, "velocity"),
                mass=MassProperties(
                    f(ts.mass.mass, "mass"),
                    pos(ts.mass.cg),
                    f(np.asarray(ts.mass.inertia), "inertia"),
                ),
                thrust={k: f(t, "force") for k, t in ts.thrust.items()},
                drag=f(ts.drag, "force"),
                aero=Aero(
                    f(ts.aero.n_alpha, "force_per_angle"),
                    f(ts.aero.x_cp, "length"),
                    f(ts.aero.n_beta, "force_per_angle"),
                ),
                slosh=tuple(
                    replace(
                        s,
                        mass=f(s.mass, "mass"),
                        position=pos(s.position),
                        pendulum_length=f(s.pendulum_length, "length"),
                    )
                    for s in ts.slosh
                ),
                modes=modes,
            )
        )
    return replace(
        v, stations=stations, engines=engines, tanks=tanks, sensors=sensors, slices=tuple(slices)
    )


def to_inch(value, dim):
    return value / US.factor(DIMENSIONS[dim])


def to_si(value, dim):
    return value * US.factor(DIMENSIONS[dim])


OPTIONS = [
    PlantOptions(plane="pitch"),
    PlantOptions(plane="three_axis", engine="torque", slosh="pendulum"),
]


@pytest.mark.parametrize("opts", OPTIONS)
def test_si_and_converted_round_trip_give_identical_models(opts):
    v = symmetric_vehicle()
    back = _convert(_convert(v, to_inch), to_si)
    a = build_plant(v, v.slices[0], options=opts)
    b = build_plant(back, back.slices[0], options=opts)
    assert_same_poles(a.poles(), b.poles(), rtol=1e-10)
    w = np.array([0.3, 2.0, 12.0, 50.0])
    np.testing.assert_allclose(
        b.system.frequency_response(w),
        a.system.frequency_response(w),
        rtol=1e-9,
        atol=1e-12 * np.abs(a.system.frequency_response(w)).max(),
    )


@pytest.mark.parametrize("opts", OPTIONS)
def test_builder_is_dimensionally_homogeneous(opts):
    v = symmetric_vehicle()
    inch = _convert(v, to_inch)
    a = build_plant(v, v.slices[0], options=opts)
    b = build_plant(inch, inch.slices[0], options=opts)
    assert a.inputs == b.inputs and a.outputs == b.outputs
    assert_same_poles(a.poles(), b.poles(), rtol=1e-9)
    # output and input units: accelerations and the drift velocity scale by 1/0.0254; torques
    # (N·m → lbf·in)
    length = US.factor(DIMENSIONS["length"])
    moment = US.factor(DIMENSIONS["moment"])
    out_scale = np.array(
        [1 / length if o.endswith((".accel", ".drift_rate")) else 1.0 for o in a.outputs]
    )
    in_scale = np.array([1 / moment if i.endswith(".torque") else 1.0 for i in a.inputs])
    w = np.array([0.3, 2.0, 12.0, 50.0])
    ga, gb = a.system.frequency_response(w), b.system.frequency_response(w)
    expected = ga * out_scale[None, :, None] / in_scale[None, None, :]
    np.testing.assert_allclose(gb, expected, rtol=1e-8, atol=1e-11 * np.abs(expected).max())
