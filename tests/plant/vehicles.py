"""Test vehicles built directly from the frozen data model (SI, body frame, x forward).

The default vehicle: 40 m long, stations measured from the gimbal plane (x = 0) forward, whole
c.g. at x = 15 m, one gimballed engine on the axis, one slosh tank, two rate gyros, an IMU and an
accelerometer. Mode shapes are made by hand: a planar shape ``w(x)`` (planar "up" displacement)
and its slope ``w'(x)`` map to body DOFs as ``tz = −w, ry = w'`` (pitch) or ``ty = w, rz = w'``
(yaw).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from rocketlin.vehicle.model import (
    ActuatorSpec,
    Aero,
    ControllerSpec,
    Criteria,
    Engine,
    FEMBody,
    MassProperties,
    ModeSet,
    Sensor,
    SloshState,
    SloshTank,
    Station,
    TimeSlice,
    Vehicle,
)

STATIONS = {"gimbal": 0.0, "aft": 8.0, "tank": 20.0, "imu": 28.0, "fwd": 32.0, "nose": 40.0}
LENGTH = 40.0


def planar_columns(w, dw, plane: str) -> np.ndarray:
    """(n_st, 6) body DOFs from planar displacement w and slope dw at the stations."""
    out = np.zeros((len(w), 6))
    if plane == "pitch":
        out[:, 2], out[:, 4] = -np.asarray(w), np.asarray(dw)
    else:
        out[:, 1], out[:, 5] = np.asarray(w), np.asarray(dw)
    return out


def beam_like(k: int, amp: float, xs) -> tuple[np.ndarray, np.ndarray]:
    """A smooth free-free-like planar shape with k nodes: w = amp·cos(kπx/L), and its slope."""
    xs = np.asarray(xs, dtype=float)
    kk = k * np.pi / LENGTH
    return amp * np.cos(kk * xs), -amp * kk * np.sin(kk * xs)


def mode_set(specs, *, body=None, station_names=None) -> ModeSet:
    """Modes from specs ``(label, omega, zeta, columns(n_st, 6))``."""
    station_names = tuple(station_names or STATIONS)
    body = body or FEMBody(includes_slosh=False, includes_engines=False)
    if not specs:
        return ModeSet(
            np.zeros(0), np.zeros(0), station_names, np.zeros((len(station_names), 6, 0)), (), body
        )
    shapes = np.stack([s[3] for s in specs], axis=-1)
    return ModeSet(
        np.array([s[1] for s in specs]),
        np.array([s[2] for s in specs]),
        station_names,
        shapes,
        tuple(s[0] for s in specs),
        body,
    )


def make_vehicle(
    *,
    mass: float = 1.0e5,
    cg=(15.0, 0.0, 0.0),
    inertia=None,
    engines=None,
    thrust=None,
    drag: float = 1.0e5,
    n_alpha: float = 2.0e6,
    n_beta: float | None = None,
    x_cp: float = 25.0,
    velocity: float = 400.0,
    slosh=None,
    tanks=None,
    modes: ModeSet | None = None,
    sensors=None,
    rate_blend=None,
    mixing=None,
    fem_body: FEMBody | None = None,
    stations=None,
    label: str = "test",
) -> Vehicle:
    """A vehicle with one slice; every argument overrides a default (SI)."""
    stations = stations or {k: (x, 0.0, 0.0) for k, x in STATIONS.items()}
    st = {k: Station(k, np.array(v, dtype=float)) for k, v in stations.items()}
    inertia = np.diag([2.0e5, 1.5e7, 1.5e7]) if inertia is None else np.asarray(inertia)
    if engines is None:
        engines = (Engine("e1", "gimbal", np.zeros(3), 1500.0, 0.8, 1500.0 * 0.8**2 + 800.0),)
    thrust = {e.name: 2.0e6 / len(engines) for e in engines} if thrust is None else thrust
    if tanks is None:
        tanks = (SloshTank("lox", "tank", np.array([20.0, 0.0, 0.0]), "spring"),)
    a_x = (sum(thrust.values()) - drag) / mass
    if slosh is None:
        slosh = (SloshState("lox", 3000.0, np.array([20.0, 0.0, 0.0]), 3.0, 0.005, a_x / 9.0),)
    if sensors is None:
        sensors = (
            Sensor("gyro_aft", "rate_gyro", "aft", np.array([8.0, 0.0, 0.0])),
            Sensor("gyro_fwd", "rate_gyro", "fwd", np.array([32.0, 0.0, 0.0])),
            Sensor("imu", "attitude", "imu", np.array([28.0, 0.0, 0.0])),
            Sensor("acc", "accelerometer", "imu", np.array([28.0, 0.0, 0.0])),
        )
    fem_body = fem_body or FEMBody(includes_slosh=False, includes_engines=False)
    modes = modes if modes is not None else mode_set([], body=fem_body, station_names=tuple(st))
    if modes.body != fem_body:
        modes = replace(modes, body=fem_body)
    ts = TimeSlice(
        t=60.0,
        mach=1.5,
        qbar=3.0e4,
        velocity=velocity,
        mass=MassProperties(mass, np.array(cg, dtype=float), inertia),
        thrust=thrust,
        drag=drag,
        aero=Aero(n_alpha, x_cp, n_alpha if n_beta is None else n_beta),
        slosh=tuple(slosh),
        modes=modes,
        label=label,
    )
    controller = ControllerSpec(
        rate_blend={"gyro_aft": 0.5, "gyro_fwd": 0.5} if rate_blend is None else rate_blend,
        attitude_sensor="imu",
        mixing=mixing,
    )
    return Vehicle(
        name="testvehicle",
        description="",
        stations=st,
        engines=tuple(engines),
        tanks=tuple(tanks),
        sensors=tuple(sensors),
        actuator=ActuatorSpec(),
        controller=controller,
        criteria=Criteria(),
        fem_body=fem_body,
        slices=(ts,),
        source="<test>",
    )


def pitch_modes(n: int = 2, *, body=None, amp: float = 2.0e-3, zeta: float = 0.005):
    """n hand-made pitch modes at the default stations (ω = 12, 30, 55 … rad/s)."""
    xs = np.array(list(STATIONS.values()))
    omegas = [12.0, 30.0, 55.0, 80.0, 110.0][:n]
    specs = []
    for i, w in enumerate(omegas):
        phi, dphi = beam_like(i + 2, amp, xs)
        specs.append((f"bend{i + 1}", w, zeta, planar_columns(phi, dphi, "pitch")))
    return mode_set(specs, body=body)
