"""Build one dispersed case: apply drawn values to a vehicle and one of its slices.

The parameters of a :class:`~rocketlin.dispersions.spec.DispersionSpec` act in the order they are
listed, each on the value left by the previous ones: ``scale`` multiplies the quantity by the
drawn value, ``offset`` adds it (SI). Every parameter has one *column* per item it selects (or one
column for all of them when ``shared``); a case is one row of drawn values over the columns
(:func:`case_columns`). Couplings (slosh frequency following √a_x, N_β and C_Nα following N_α)
are described in :mod:`rocketlin.dispersions.targets`. The result is a new frozen
:class:`~rocketlin.vehicle.model.Vehicle` and :class:`~rocketlin.vehicle.model.TimeSlice`, built
with :func:`dataclasses.replace`, so the data model validates them again.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from .._frozen import value_object
from ..errors import ModelError
from ..vehicle.model import Aero, MassProperties, SloshState, TimeSlice, Vehicle
from ._errors import DispersionSpecError
from .targets import TARGETS, target_items

__all__ = ["Column", "CaseBuilder", "case_columns", "dispersed_case", "nominal_quantity"]

_ROT, _TRA = slice(3, 6), slice(0, 3)


@value_object
@dataclass(frozen=True)
class Column:
    """One drawn value of a case.

    Attributes
    ----------
    name : str
        ``'{parameter}'`` for a single-item or shared parameter, else ``'{parameter}[{item}]'``
        with selector names joined by ``':'`` (e.g. ``'slope[gyro_aft:bend1.pitch]'``).
    parameter : int
        Index of the parameter in the specification.
    items : tuple of tuple of str
        The items this value acts on.
    """

    name: str
    parameter: int
    items: tuple[tuple[str, ...], ...]


def case_columns(spec, vehicle: Vehicle, time_slice: TimeSlice) -> tuple[Column, ...]:
    """The columns of a case at ``time_slice``: parameters in order, items in vehicle order.

    A parameter that selects nothing at this slice (a tank drained, an engine off) has no column.

    Parameters
    ----------
    spec : DispersionSpec
        The dispersion specification.
    vehicle : Vehicle
        The nominal vehicle.
    time_slice : TimeSlice
        The slice the cases are drawn at.

    Returns
    -------
    tuple of Column
        One column per dispersed item.
    """
    cols: list[Column] = []
    for k, p in enumerate(spec.parameters):
        items = target_items(TARGETS[p.target], p.select, vehicle, time_slice)
        if not items:
            continue
        if p.shared or items == ((),):
            cols.append(Column(p.name, k, items))
        else:
            cols.extend(Column(f"{p.name}[{':'.join(it)}]", k, (it,)) for it in items)
    return tuple(cols)


class _Work:
    """Mutable working copy of the dispersable quantities of one slice (private)."""

    def __init__(self, vehicle: Vehicle, ts: TimeSlice) -> None:
        self.vehicle, self.ts = vehicle, ts
        self.mass = float(ts.mass.mass)
        self.cg = np.array(ts.mass.cg, dtype=float)
        self.inertia = np.array(ts.mass.inertia, dtype=float)
        self.thrust = dict(ts.thrust)
        self.slosh = {
            s.tank: [float(s.mass), float(s.frequency), float(s.damping)] for s in ts.slosh
        }
        a = ts.aero
        self.aero = {
            "n_alpha": a.n_alpha,
            "n_beta": a.n_beta,
            "cn_alpha": a.cn_alpha,
            "x_cp": a.x_cp,
        }
        self.freq = np.array(ts.modes.frequencies, dtype=float)
        self.damp = np.array(ts.modes.damping, dtype=float)
        self.shapes = np.array(ts.modes.shapes, dtype=float)
        self.labels = ts.modes.labels
        act = vehicle.actuator
        self.actuator = {"bandwidth": float(act.bandwidth), "damping": float(act.damping)}
        self.delay = float(vehicle.controller.delay)

    # ----------------------------------------------------------------- scalar quantities
    def get(self, target: str, item: tuple[str, ...]) -> float:
        name = item[-1] if item else ""
        if target == "mode.frequency":
            return float(self.freq[self.labels.index(name)])
        if target == "mode.damping":
            return float(self.damp[self.labels.index(name)])
        if target == "aero.n_alpha":
            return float(self.aero["n_alpha"])
        if target == "aero.x_cp":
            return float(self.aero["x_cp"])
        if target == "thrust":
            return float(self.thrust[name])
        if target == "mass.mass":
            return self.mass
        if target == "mass.cg_x":
            return float(self.cg[0])
        if target.startswith("slosh."):
            return self.slosh[name][("mass", "frequency", "damping").index(target[6:])]
        if target.startswith("actuator."):
            return self.actuator[target[9:]]
        if target == "delay":
            return self.delay
        raise KeyError(target)

    def set(self, target: str, item: tuple[str, ...], value: float) -> None:
        name = item[-1] if item else ""
        if target == "mode.frequency":
            self.freq[self.labels.index(name)] = value
        elif target == "mode.damping":
            self.damp[self.labels.index(name)] = value
        elif target == "aero.n_alpha":
            old = self.aero["n_alpha"]
            ratio = value / old if old else 1.0
            self.aero["n_alpha"] = value
            self.aero["n_beta"] = self.aero["n_beta"] * ratio if old else value
            if self.aero["cn_alpha"] is not None:
                self.aero["cn_alpha"] = self.aero["cn_alpha"] * ratio
        elif target == "aero.x_cp":
            self.aero["x_cp"] = value
        elif target == "thrust":
            self.thrust[name] = value
        elif target == "mass.mass":
            self.mass = value
        elif target == "mass.cg_x":
            self.cg[0] = value
        elif target.startswith("slosh."):
            self.slosh[name][("mass", "frequency", "damping").index(target[6:])] = value
        elif target.startswith("actuator."):
            self.actuator[target[9:]] = value
        elif target == "delay":
            self.delay = value
        else:
            raise KeyError(target)

    # ----------------------------------------------------------------- array quantities
    def scale_array(self, target: str, item: tuple[str, ...], x: float) -> None:
        if target == "mass.inertia":
            self.inertia *= x
            return
        j = self.labels.index(item[-1])
        if target == "mode.shape":
            self.shapes[:, :, j] *= x
            return
        station = self.vehicle.sensor(item[0]).station
        i = self.ts.modes.stations.index(station) if station in self.ts.modes.stations else None
        if i is None:
            raise ModelError(
                f"slice {self.ts.name}: no mode shapes at station {station!r} of sensor {item[0]!r}"
            )
        self.shapes[i, _ROT if target == "sensor.slope" else _TRA, j] *= x

    # ----------------------------------------------------------------- freeze
    def build(self) -> tuple[Vehicle, TimeSlice]:
        ts, v = self.ts, self.vehicle
        a_nom = ts.axial_acceleration
        a_new = (sum(self.thrust.values()) - ts.drag) / self.mass
        slosh = []
        for s in ts.slosh:
            m_s, w_s, z_s = self.slosh[s.tank]
            if ts.slosh and not a_new > 0:
                raise ModelError(
                    f"slice {ts.name}: the dispersed axial acceleration a_x = (F − D)/m = "
                    f"{a_new:.6g} m/s² is not positive; slosh frequencies are undefined"
                )
            if a_nom > 0:
                w_s *= np.sqrt(a_new / a_nom)
            slosh.append(
                SloshState(s.tank, m_s, s.position, w_s, z_s, pendulum_length=a_new / w_s**2)
            )
        aero = Aero(
            n_alpha=float(self.aero["n_alpha"]),
            x_cp=float(self.aero["x_cp"]),
            n_beta=float(self.aero["n_beta"]),
            cn_alpha=self.aero["cn_alpha"],
            ref_area=ts.aero.ref_area,
        )
        modes = replace(ts.modes, frequencies=self.freq, damping=self.damp, shapes=self.shapes)
        new_ts = replace(
            ts,
            mass=MassProperties(self.mass, self.cg, self.inertia),
            thrust=self.thrust,
            aero=aero,
            slosh=tuple(slosh),
            modes=modes,
        )
        new_v = v
        if (self.actuator["bandwidth"], self.actuator["damping"]) != (
            v.actuator.bandwidth,
            v.actuator.damping,
        ) or self.delay != v.controller.delay:
            new_v = replace(
                v,
                actuator=replace(v.actuator, **self.actuator),
                controller=replace(v.controller, delay=self.delay),
            )
        return new_v, new_ts


def _apply_one(work: _Work, parameter, items, x: float) -> None:
    target = parameter.target
    if target in ("mode.shape", "sensor.slope", "sensor.displacement", "mass.inertia"):
        for it in items:
            work.scale_array(target, it, x)
        return
    for it in items:
        q = work.get(target, it)
        work.set(
            target, it, q * x if parameter.apply == "scale" else q + x * parameter.offset_factor
        )


def nominal_quantity(parameter, vehicle: Vehicle, time_slice: TimeSlice, item) -> float | None:
    """The nominal SI value of ``parameter``'s quantity for ``item`` (None for array targets)."""
    if parameter.target in ("mode.shape", "sensor.slope", "sensor.displacement", "mass.inertia"):
        return None
    return _Work(vehicle, time_slice).get(parameter.target, tuple(item))


class CaseBuilder:
    """Builds the cases of one slice: columns resolved once, then one row of draws per case.

    Parameters
    ----------
    spec : DispersionSpec
    vehicle : Vehicle
    time_slice : TimeSlice
    """

    def __init__(self, spec, vehicle: Vehicle, time_slice: TimeSlice) -> None:
        self.spec, self.vehicle, self.time_slice = spec, vehicle, time_slice
        self.columns = case_columns(spec, vehicle, time_slice)

    def row(self, draws: Mapping[str, float] | Sequence[float] | np.ndarray) -> np.ndarray:
        """Draws as an array of shape (n_columns,), from a mapping or a sequence."""
        cols, name = self.columns, self.time_slice.name
        if isinstance(draws, Mapping):
            missing = [c.name for c in cols if c.name not in draws]
            extra = sorted(set(draws) - {c.name for c in cols})
            if missing or extra:
                raise DispersionSpecError(
                    f"draws for slice {name}: missing columns {missing}, unknown {extra}"
                )
            return np.array([float(draws[c.name]) for c in cols])
        row = np.asarray(draws, dtype=float).ravel()
        if row.shape != (len(cols),):
            raise DispersionSpecError(
                f"draws for slice {name}: expected shape ({len(cols)},) "
                f"(columns {[c.name for c in cols]}); got {np.shape(draws)}"
            )
        return row

    def build(self, draws) -> tuple[Vehicle, TimeSlice]:
        """The dispersed (vehicle, slice) of one case (see :func:`dispersed_case`)."""
        row = self.row(draws)
        work = _Work(self.vehicle, self.time_slice)
        for col, x in zip(self.columns, row, strict=True):
            _apply_one(work, self.spec.parameters[col.parameter], col.items, float(x))
        return work.build()


def dispersed_case(
    vehicle: Vehicle,
    time_slice: TimeSlice,
    spec,
    draws: Mapping[str, float] | Sequence[float] | np.ndarray,
) -> tuple[Vehicle, TimeSlice]:
    """The vehicle and slice of one dispersed case.

    Parameters
    ----------
    vehicle : Vehicle
    time_slice : TimeSlice
        A slice of ``vehicle``.
    spec : DispersionSpec
    draws : mapping of column name → value, or array of shape (n_columns,)
        Drawn values, in the order of :func:`case_columns` for an array (factors for ``scale``
        parameters, offsets in the specification's units for ``offset`` ones), as stored in the
        results of a run.

    Returns
    -------
    (Vehicle, TimeSlice)
        New frozen objects; ``vehicle`` differs from the input only when actuator or delay are
        dispersed.

    Raises
    ------
    DispersionSpecError
        Draws that do not match the columns.
    ModelError
        A case that is not physical (e.g. a non-positive axial acceleration).
    """
    return CaseBuilder(spec, vehicle, time_slice).build(draws)
