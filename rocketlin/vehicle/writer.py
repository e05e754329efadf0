"""Write a :class:`~rocketlin.vehicle.model.Vehicle` back to a TOML vehicle file.

The inverse of :mod:`rocketlin.vehicle.loader`: SI body-frame values are converted to the chosen
unit system and frame (``v_file = Rᵀ v_body``, ``I_file = Rᵀ I R``). Every slice is written in
physical form (a slice loaded from coefficients gets its equivalent mass properties, thrust and
aerodynamics, and its modes as a mode file); rigid-only slices get no ``[slices.modes]``. Mode sets are written by
:mod:`rocketlin.vehicle.modefiles`; :func:`vehicle_document` takes the ``[slices.modes]`` table of
each slice from the caller so that any mode file format can be referenced.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from ..frames import Frame
from ..units import DIMENSIONS, unit_system
from .modefiles import write_station_modes
from .model import TimeSlice, Vehicle
from .schema import GAIN_DIMENSIONS as _GAIN_DIMS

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
    a = vehicle.actuator  # always written, so the file states the actuator it is analysed with
    act: dict[str, Any] = {"model": a.model, "bandwidth": a.bandwidth, "damping": a.damping}
    for key in ("pole", "rate_limit", "position_limit"):
        if getattr(a, key) is not None:
            act[key] = float(getattr(a, key))
    if a.hydraulic:
        act["hydraulic"] = dict(a.hydraulic)
    doc["actuator"] = act
    doc["controller"] = _controller_table(vehicle, us)
    doc["criteria"] = _criteria_table(vehicle.criteria, us)
    doc["slices"] = [
        _slice_table(s, dict(modes), c, pos, frame)
        for s, modes in zip(vehicle.slices, modes_tables, strict=True)
    ]
    return doc


def _controller_table(vehicle: Vehicle, us) -> dict[str, Any]:
    ctl = vehicle.controller
    out: dict[str, Any] = {}
    for axis, g in ctl.axes.items():
        out[axis] = {k: _gain_to_file(k, getattr(g, k), us) for k in _GAIN_DIMS}
    if ctl.rate_blend:
        out["rate_blend"] = dict(ctl.rate_blend)
    if ctl.attitude_sensor:
        out["attitude_sensor"] = ctl.attitude_sensor
    if ctl.accelerometer:
        out["accelerometer"] = ctl.accelerometer
    if ctl.navigation:
        out["navigation"] = ctl.navigation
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
    out.update(_sampling_table(ctl))
    if ctl.schedule is not None:
        sched: dict[str, Any] = {
            "times": ctl.schedule.times.tolist(),
            "interpolation": ctl.schedule.interpolation,
        }
        for axis, gains in ctl.schedule.gains.items():
            sched[axis] = {
                k: [_gain_to_file(k, x, us) for x in np.asarray(v)] for k, v in gains.items()
            }
        out["schedule"] = sched
    return out


def _sampling_table(ctl) -> dict[str, Any]:
    """The flight computer keys that differ from their defaults (sampling, delays, filters)."""
    out: dict[str, Any] = {}
    if ctl.sampling != "half_period":
        out["sampling"] = ctl.sampling
    if ctl.computation_delay:
        out["computation_delay"] = ctl.computation_delay
    if ctl.discretisation != "tustin_prewarp":
        out["discretisation"] = ctl.discretisation
    if ctl.attitude_sample_rate is not None:
        out["attitude_sample_rate"] = ctl.attitude_sample_rate
    if ctl.anti_aliasing:
        out["anti_aliasing"] = [
            {
                "kind": a.filter.kind,
                "name": a.filter.name,
                **({"sensors": list(a.sensors)} if a.sensors else {}),
                **{k: _plain(v) for k, v in a.filter.params.items()},
            }
            for a in ctl.anti_aliasing
        ]
    return out


def _gain_to_file(name: str, value: float, us) -> float:
    return float(value) / us.factor(DIMENSIONS[_GAIN_DIMS[name]])


def _criteria_table(crit, us) -> dict[str, Any]:
    out: dict[str, Any] = {
        k: v for k, v in crit.__dict__.items() if k not in ("min_crossover", "time_domain")
    }
    if crit.min_crossover:
        out["min_crossover"] = [
            {
                "start": f.start,
                "end": f.end,
                "omega": f.omega,
                **({"label": f.label} if f.label else {}),
            }
            for f in crit.min_crossover
        ]
    limits = crit.time_domain.active
    if limits:
        dims = {"qbar_alpha": "pressure", "drift_rate": "velocity", "drift": "length",
                "gimbal_angle": "angle", "gimbal_rate": "frequency"}  # fmt: skip
        out["time_domain"] = {k: v / us.factor(DIMENSIONS[dims[k]]) for k, v in limits.items()}
    return out


def _plain(value: Any) -> Any:
    if isinstance(value, tuple | list | np.ndarray):
        return [float(v) for v in value]
    if isinstance(value, Mapping):  # a scheduled filter parameter (times, values, …)
        return {k: _plain(v) for k, v in value.items()}
    if hasattr(value, "times") and hasattr(value, "values"):  # blocks.filters.Scheduled
        return {"times": _plain(value.times), "values": _plain(value.values),
                "interpolation": value.interpolation, "outside": value.outside}  # fmt: skip
    return value


def _slice_table(
    s: TimeSlice, modes: dict[str, Any], c: Callable, pos: Callable, frame: Frame
) -> dict[str, Any]:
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
    table["mass"] = {"mass": c(s.mass.mass, "mass"), "cg": pos(s.mass.cg)}
    if s.mass.planar:
        table["mass"]["inertia_pitch"] = c(s.mass.inertia[1, 1], "inertia")
        table["mass"]["inertia_yaw"] = c(s.mass.inertia[2, 2], "inertia")
    else:
        table["mass"]["inertia"] = [[c(v, "inertia") for v in row] for row in np.asarray(inertia)]
    aero = {"x_cp": c(frame.axial_from_body(s.aero.x_cp), "length")}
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
                "x": c(frame.axial_from_body(st.position[0]), "length"),
                "omega": st.frequency,
                "damping": st.damping,
            }
            for st in s.slosh
        }
    if modes:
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

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle (SI, body frame).
    path : str or Path
        The TOML file to write.
    units : str
        Unit system to write in (a :data:`rocketlin.units.UNIT_SYSTEMS` key).
    frame : Frame or None
        Axis convention to write in (None: the body frame).

    Returns
    -------
    Path
        ``path``.
    """
    path = Path(path)
    frame = frame or Frame()
    mode_dir = path.parent / f"{path.stem}_modes"
    mode_dir.mkdir(parents=True, exist_ok=True)
    tables = []
    for k, s in enumerate(vehicle.slices):
        if s.modes.count == 0:
            tables.append({})  # rigid-only slice: no [slices.modes]
            continue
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
