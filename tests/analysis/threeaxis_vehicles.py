"""Small three-axis test vehicles: four gimballed engines in a + pattern, mirrored bending modes,
a slosh tank, a pitch/yaw/roll PD law with a 20 ms delay; symmetric or deliberately asymmetric
(products of inertia and one engine's gimbal axes rotated against the mixing)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from plant.vehicles import STATIONS, beam_like, make_vehicle, mode_set, planar_columns

from rocketlin.plant import engine_mixing
from rocketlin.vehicle.model import AxisGains, ControllerSpec, Engine, FilterSpec, SloshState

R = 1.5  # radial offset of the engines, m
XS = np.array(list(STATIONS.values()))


def _engines(mass=1500.0, l_e=0.8, i_c=800.0):
    pos = [(0, R, 0), (0, -R, 0), (0, 0, R), (0, 0, -R)]
    return tuple(
        Engine(f"e{k + 1}", "gimbal", np.array(p, dtype=float), mass, l_e, i_c + mass * l_e**2)
        for k, p in enumerate(pos)
    )


def _modes():
    specs = []
    for i, w in enumerate((12.0, 30.0)):
        phi, dphi = beam_like(i + 2, 2e-3, XS)
        specs.append((f"bend{i + 1}p", w, 0.005, planar_columns(phi, dphi, "pitch")))
        specs.append((f"bend{i + 1}y", w, 0.005, planar_columns(phi, dphi, "yaw")))
    return mode_set(specs)


def _slosh():
    a_x = (2.0e6 - 1.0e5) / 1.0e5
    return (SloshState("lox", 3000.0, np.array([20.0, 0.0, 0.0]), 3.0, 0.05, a_x / 9.0),)


def _controller(mixing=None):
    return ControllerSpec(
        axes={
            "pitch": AxisGains(kp=2.0, kd=0.8),
            "yaw": AxisGains(kp=2.0, kd=0.8),
            "roll": AxisGains(kp=1.0, kd=0.3),
        },
        rate_blend={"gyro_aft": 0.5, "gyro_fwd": 0.5},
        attitude_sensor="imu",
        delay=0.02,
        filters=(FilterSpec("lowpass2", {"omega": 12.0, "zeta": 0.7}, path="command"),),
        mixing=mixing,
    )


def symmetric_vehicle():
    """Axisymmetric: c.g. on the axis, I_yy = I_zz, no products of inertia, modes mirrored."""
    v = make_vehicle(
        engines=_engines(), modes=_modes(), slosh=_slosh(), inertia=np.diag([3e5, 1.5e7, 1.5e7])
    )
    return replace(v, controller=_controller())


PRODUCTS = np.array([[3e5, -6e4, 0.0], [-6e4, 1.5e7, -2.0e6], [0.0, -2.0e6, 1.4e7]])
CANT_DEG = 20.0


def asymmetric_vehicle():
    """Products of inertia (I_xy, I_yz), I_yy ≠ I_zz, and engine e1's gimbal axes rotated by
    CANT_DEG against the mixing the law assumes (its pitch command moves it partly in yaw)."""
    v = make_vehicle(engines=_engines(), modes=_modes(), slosh=_slosh(), inertia=PRODUCTS)
    mix = engine_mixing(replace(v, controller=_controller()), v.slices[0]).copy()
    c, s = np.cos(np.radians(CANT_DEG)), np.sin(np.radians(CANT_DEG))
    mix[0:2] = np.array([[c, -s], [s, c]]) @ mix[0:2]
    return replace(v, controller=_controller(mixing=mix))
