"""Write a :class:`~rocketlin.vehicle.model.Vehicle` back to a TOML vehicle file.

The inverse of :mod:`rocketlin.vehicle.loader`: SI body-frame values are converted to the chosen
unit system and frame (``v_file = Rᵀ v_body``, ``I_file = Rᵀ I R``). Mode sets are written by
:mod:`rocketlin.vehicle.modefiles`; :func:`vehicle_document` takes the ``[slices.modes]`` table of
each slice from the caller so that any mode file format can be referenced.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from ..frames import Frame
from ..units import DIMENSIONS, unit_system
from .modefiles import write_station_modes
from .model import TimeSlice, Vehicle

__all__ = ["vehicle_document", "write_vehicle"]


def vehicle_document(
    vehicle: Vehicle,
    *,
    units: str = "SI",
    frame: Frame | None = None,
    modes_tables: Sequence[dict[str, Any]],
) -> dict[str, Any]:
    """The TOML document (a dict) of ``vehicle`` in ``units`` and ``frame``.

    Parameters
    ----------
    vehicle : Vehicle
    units : {"SI", "in-slinch-s", "ft-slug-s"}
    frame : Frame, optional
        File frame (default: body frame, x forward).
    modes_tables : sequence of dict
        The ``[slices.modes]`` table for each slice, in slice order.
    """
    us = unit_system(units)
    frame = frame or Frame()

    def c(value: float, dim: str) -> float:
        return float(value) / us.factor(DIMENSIONS[dim])

    def pos(p: np.ndarray) -> list[float]:
        return [c(v, "length") for v in frame.from_body(p)]

    doc: dict[str, Any] = {
        "schema_version": 1,
        "metadata": {"name": vehicle.name, "description": vehicle.description},
        "units": {"system": units},
    }
    if frame.x == "aft":
        doc["frame"] = {"x": frame.x, "flip": frame.flip}
    else:
        doc["frame"] = {"x": "forward"}
    doc["fem"] = {
        "includes_slosh": vehicle.fem_body.includes_slosh,
        "includes_engines": vehicle.fem_body.includes_engines,
    }
    stations = {}
    for name, st in vehicle.stations.items():
        x, y, z = pos(st.position)
        entry = {"x": x}
        if y:
            entry["y"] = y
        if z:
            entry["z"] = z
        stations[name] = entry
    doc["stations"] = stations
    doc["engines"] = [
        {
            "name": e.name,
            "station": e.station,
            "mass": c(e.mass, "mass"),
            "cg_offset": c(e.cg_offset, "length"),
            "inertia_gimbal": c(e.inertia_gimbal, "inertia"),
            "gimballed": e.gimballed,
            "max_deflection": float(e.max_deflection),
        }
        for e in vehicle.engines
    ]
    if vehicle.tanks:
        doc["tanks"] = [
            {"name": t.name, "station": t.station, "model": t.model, "propellant": t.propellant}
            for t in vehicle.tanks
        ]
    if vehicle.sensors:
        sensors = []
        for s in vehicle.sensors:
            entry = {"name": s.name, "kind": s.kind, "station": s.station, "damping": s.damping}
            if s.bandwidth is not None:
                entry["bandwidth"] = s.bandwidth
            sensors.append(entry)
        doc["sensors"] = sensors
    a = vehicle.actuator
    act: dict[str, Any] = {"model": a.model, "bandwidth": a.bandwidth, "damping": a.damping}
    for key in ("pole", "rate_limit", "position_limit"):
        if getattr(a, key) is not None:
            act[key] = float(getattr(a, key))
    if a.hydraulic:
        act["hydraulic"] = dict(a.hydraulic)
    doc["actuator"] = act
    doc["controller"] = _controller_table(vehicle, us)
    doc["criteria"] = dict(vehicle.criteria.__dict__)
    doc["slices"] = [
        _slice_table(s, dict(modes), c, pos, frame)
        for s, modes in zip(vehicle.slices, modes_tables, strict=True)
    ]
    return doc


def _controller_table(vehicle: Vehicle, us) -> dict[str, Any]:
    ctl = vehicle.controller
    out: dict[str, Any] = {}
    for axis, g in ctl.axes.items():
        out[axis] = {
            "kp": g.kp,
            "kd": g.kd,
            "ki": g.ki,
            "ka": g.ka / us.factor(DIMENSIONS["gain_per_acceleration"]),
        }
    if ctl.rate_blend:
        out["rate_blend"] = dict(ctl.rate_blend)
    if ctl.attitude_sensor:
        out["attitude_sensor"] = ctl.attitude_sensor
    if ctl.accelerometer:
        out["accelerometer"] = ctl.accelerometer
    out["delay"] = ctl.delay
    if ctl.sample_rate is not None:
        out["sample_rate"] = ctl.sample_rate
    if ctl.filters:
        out["filters"] = [
            {
                "kind": f.kind,
                "path": f.path,
                "name": f.name,
                **{k: _plain(v) for k, v in f.params.items()},
            }
            for f in ctl.filters
        ]
    if ctl.mixing is not None:
        out["mixing"] = np.asarray(ctl.mixing).tolist()
    if ctl.schedule is not None:
        sched: dict[str, Any] = {
            "times": ctl.schedule.times.tolist(),
            "interpolation": ctl.schedule.interpolation,
        }
        for axis, gains in ctl.schedule.gains.items():
            sched[axis] = {
                k: (
                    np.asarray(v)
                    / us.factor(
                        DIMENSIONS["gain_per_acceleration" if k == "ka" else "dimensionless"]
                    )
                ).tolist()
                for k, v in gains.items()
            }
        out["schedule"] = sched
    return out


def _plain(value: Any) -> Any:
    if isinstance(value, tuple | list):
        return [float(v) for v in value]
    return value


def _slice_table(
    s: TimeSlice, modes: dict[str, Any], c: Callable, pos: Callable, frame: Frame
) -> dict[str, Any]:
    sign = frame.rotation[0, 0]
    table: dict[str, Any] = {"t": s.t}
    if s.label:
        table["label"] = s.label
    table.update(
        {
            "mach": s.mach,
            "qbar": c(s.qbar, "pressure"),
            "velocity": c(s.velocity, "velocity"),
            "drag": c(s.drag, "force"),
            "thrust": {k: c(v, "force") for k, v in s.thrust.items()},
        }
    )
    inertia = frame.tensor_from_body(s.mass.inertia)
    table["mass"] = {
        "mass": c(s.mass.mass, "mass"),
        "cg": pos(s.mass.cg),
        "inertia": [[c(v, "inertia") for v in row] for row in np.asarray(inertia)],
    }
    aero = {"x_cp": c(sign * s.aero.x_cp, "length")}
    if s.aero.cn_alpha is not None and s.aero.ref_area is not None:
        aero.update({"cn_alpha": s.aero.cn_alpha, "ref_area": c(s.aero.ref_area, "area")})
        if s.aero.n_beta != s.aero.n_alpha and s.qbar > 0:
            aero["cn_beta"] = s.aero.n_beta / (s.qbar * s.aero.ref_area)
    else:
        aero.update(
            {
                "n_alpha": c(s.aero.n_alpha, "force_per_angle"),
                "n_beta": c(s.aero.n_beta, "force_per_angle"),
            }
        )
    table["aero"] = aero
    if s.slosh:
        table["slosh"] = {
            st.tank: {
                "mass": c(st.mass, "mass"),
                "x": c(sign * st.position[0], "length"),
                "omega": st.frequency,
                "damping": st.damping,
            }
            for st in s.slosh
        }
    table["modes"] = modes
    return table


def write_vehicle(
    vehicle: Vehicle,
    path: str | Path,
    *,
    units: str = "SI",
    frame: Frame | None = None,
) -> Path:
    """Write ``vehicle`` as a TOML file plus one station-format mode file per slice.

    Mode files go to ``<stem>_modes/slice<k>.toml`` beside ``path``. Returns ``path``.
    """
    path = Path(path)
    frame = frame or Frame()
    mode_dir = path.parent / f"{path.stem}_modes"
    mode_dir.mkdir(parents=True, exist_ok=True)
    tables = []
    for k, s in enumerate(vehicle.slices):
        mode_path = mode_dir / f"slice{k:02d}.toml"
        write_station_modes(mode_path, s.modes, units=unit_system(units), frame=frame)
        table: dict = {"file": str(mode_path.relative_to(path.parent)), "format": "stations"}
        if s.modes.hydroelastic:
            table["hydroelastic"] = {
                tank: list(labels) for tank, labels in s.modes.hydroelastic.items()
            }
        tables.append(table)
    doc = vehicle_document(vehicle, units=units, frame=frame, modes_tables=tables)
    path.write_text(tomli_w.dumps(doc), encoding="utf-8")
    return path
