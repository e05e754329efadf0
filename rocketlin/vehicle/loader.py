"""Load a TOML vehicle file into the frozen SI :class:`~rocketlin.vehicle.model.Vehicle`.

Units and axes are converted exactly once, here: every number is read with the dimension the
schema gives it (:mod:`rocketlin.units`), positions, inertia tensors and mode shapes are rotated
from the file's frame to the body frame (:mod:`rocketlin.frames`). The schema is documented in
``vehicles/README.md``; unknown keys are errors. Every failure is a
:class:`~rocketlin.errors.VehicleDataError` naming the file, the key path, the expected unit and
shape.

Physical checks: positive masses and inertias, an inertia tensor that is symmetric and positive
definite and satisfies the triangle inequalities of a real body, non-negative thrust, slice
times strictly increasing, stations referenced by engines, tanks and sensors declared, and mode
sets that hold shapes at every station the slice uses. Slosh frequency and pendulum length are
tied by ω_s² = a_x/L_p with a_x = (F − D)/m of the slice (Abramson, NASA SP-106, ch. 6).
"""

from __future__ import annotations

import tomllib
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ModeDataError, VehicleDataError
from ..frames import Frame
from ..units import unit_system
from ._reader import TableReader
from .modefiles import MODE_FORMATS, read_mode_file, to_mode_set
from .model import (
    ActuatorSpec,
    Aero,
    AxisGains,
    ControllerSpec,
    Criteria,
    Engine,
    FEMBody,
    FilterSpec,
    GainSchedule,
    MassProperties,
    ModeSet,
    Sensor,
    SloshState,
    SloshTank,
    Station,
    TimeSlice,
    Vehicle,
)

__all__ = ["load_vehicle", "vehicle_from_dict"]

AXES = ("pitch", "yaw", "roll")

_HYDRAULIC_DIMS = {
    "servo_bandwidth": "frequency",
    "oil_stiffness": "rotational_stiffness",
    "rod_stiffness": "rotational_stiffness",
    "backup_stiffness": "rotational_stiffness",
    "loop_gain": "frequency",
    "load_feedback": "dimensionless",
    "damping": "dimensionless",
}

_FILTER_PARAMS = {
    "lowpass2": {"omega": "frequency", "zeta": "dimensionless"},
    "butterworth": {"omega": "frequency", "order": "int"},
    "notch": {"omega": "frequency", "zeta_num": "dimensionless", "zeta_den": "dimensionless"},
    "leadlag": {"omega_zero": "frequency", "omega_pole": "frequency"},
    "tf": {"num": "list", "den": "list"},
}


def load_vehicle(path: str | Path) -> Vehicle:
    """Read, validate and convert a vehicle file.

    Parameters
    ----------
    path : str or Path
        The TOML vehicle file. Mode files it names are resolved relative to its folder.

    Returns
    -------
    Vehicle
        SI units, body frame.

    Raises
    ------
    VehicleDataError
        For any missing, malformed or inconsistent data, naming file, key path, unit and shape.

    Examples
    --------
    The quick-start vehicle (``vehicles/quickstart.toml``): three flight-time slices.

    >>> from rocketlin import load_vehicle
    >>> vehicle = load_vehicle("vehicles/quickstart.toml")
    >>> [(s.name, s.t) for s in vehicle.slices]
    [('liftoff', 1.0), ('max-q', 35.0), ('burnout', 65.0)]
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise VehicleDataError(
            f"{path}: cannot read the vehicle file ({exc.strerror or exc})"
        ) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise VehicleDataError(f"{path}: not valid TOML: {exc}") from None
    return vehicle_from_dict(data, source=str(path), base_dir=path.parent)


def vehicle_from_dict(
    data: Any, *, source: str = "<vehicle>", base_dir: str | Path = "."
) -> Vehicle:
    """Build a :class:`Vehicle` from an already parsed TOML document (see :func:`load_vehicle`)."""
    return _Loader(data, source, Path(base_dir)).vehicle()


class _Loader:
    def __init__(self, data: Any, source: str, base_dir: Path) -> None:
        self.source = source
        self.base_dir = base_dir
        if not isinstance(data, dict):
            raise VehicleDataError(f"{source}: expected a TOML document (a table at the root)")
        units_tab = data.get("units")
        name = units_tab.get("system") if isinstance(units_tab, dict) else None
        if name is None:
            raise VehicleDataError(
                f"{source}: units.system: required key is missing; expected one of 'SI', 'in-slinch-s', 'ft-slug-s'"
            )
        self.units = unit_system(name, where=f"{source}: units.system")
        self.root = TableReader(data, "", source, self.units)

    # ------------------------------------------------------------------------------ top level
    def vehicle(self) -> Vehicle:
        root = self.root
        version = root.raw("schema_version", 1)
        if version != 1:
            raise root.error(
                "schema_version", f"this rocketlin reads schema version 1, got {version!r}"
            )
        meta = root.table("metadata")
        name = meta.string("name")
        description = meta.string("description", default="")
        meta.raw("author", None)
        meta.finish()
        units = root.table("units")
        units.string("system")
        units.finish()
        self.frame = self._frame(root.table("frame", required=False), "frame")
        fem = root.table("fem")
        fem_body = FEMBody(
            includes_slosh=fem.boolean("includes_slosh"),
            includes_engines=fem.boolean("includes_engines"),
        )
        self.default_damping = fem.number(
            "default_damping", "dimensionless", default=0.005, nonnegative=True, below=1.0
        )
        fem.finish()
        self.fem_body = fem_body

        self.stations = self._stations(root)
        engines = tuple(self._engine(t) for t in root.tables("engines"))
        tanks = tuple(self._tank(t) for t in root.tables("tanks", required=False))
        sensors = tuple(self._sensor(t) for t in root.tables("sensors", required=False))
        for kind, items in (("engines", engines), ("tanks", tanks), ("sensors", sensors)):
            names = [i.name for i in items]
            dup = sorted({n for n in names if names.count(n) > 1})
            if dup:
                raise VehicleDataError(f"{self.source}: {kind}: duplicate names {dup}")
        self.engines = {e.name: e for e in engines}
        self.tanks = {t.name: t for t in tanks}
        self.sensors = {s.name: s for s in sensors}
        actuator = self._actuator(root.table("actuator", required=False))
        controller = self._controller(root.table("controller", required=False))
        criteria = self._criteria(root.table("criteria", required=False))
        slices = tuple(self._slice(t) for t in root.tables("slices"))
        if not slices:
            raise root.error("slices", "at least one [[slices]] table is required")
        times = [s.t for s in slices]
        for i in range(1, len(times)):
            if times[i] == times[i - 1]:
                raise VehicleDataError(
                    f"{self.source}: slices[{i}].t: duplicate slice time {times[i]:g} s (also slices[{i - 1}])"
                )
            if times[i] < times[i - 1]:
                raise VehicleDataError(
                    f"{self.source}: slices[{i}].t: slice times must increase; {times[i]:g} s follows {times[i - 1]:g} s"
                )
        root.raw("dispersions", None)  # read by rocketlin.dispersions, not part of the vehicle
        root.finish()
        return Vehicle(
            name=name,
            description=description,
            stations=self.stations,
            engines=engines,
            tanks=tanks,
            sensors=sensors,
            actuator=actuator,
            controller=controller,
            criteria=criteria,
            fem_body=fem_body,
            slices=slices,
            source=self.source,
            units=self.units.name,
            frame=self.frame,
        )

    def _frame(self, tab: TableReader | None, where: str) -> Frame:
        if tab is None:
            return Frame()
        x = tab.string("x", choices=("forward", "aft"))
        flip = tab.string("flip", choices=("y", "z"), default=None)
        tab.finish()
        try:
            return Frame(x=x, flip=flip)
        except VehicleDataError as exc:
            raise VehicleDataError(f"{self.source}: {exc}") from None

    def _position(self, tab: TableReader, key_x: str = "x") -> np.ndarray:
        x = tab.number(key_x, "length")
        y = tab.number("y", "length", default=0.0)
        z = tab.number("z", "length", default=0.0)
        return self.frame.to_body(np.array([x, y, z]))

    def _stations(self, root: TableReader) -> dict[str, Station]:
        out = {}
        for name, tab in root.subtables("stations").items():
            out[name] = Station(name, self._position(tab))
            tab.finish()
        if not out:
            raise root.error("stations", "at least one named station is required")
        return out

    def _station_ref(self, tab: TableReader, key: str = "station") -> tuple[str, np.ndarray]:
        name = tab.string(key)
        if name not in self.stations:
            raise tab.error(
                key,
                f"station {name!r} is not declared in [stations]; declared: {sorted(self.stations)}",
            )
        return name, self.stations[name].position

    # ------------------------------------------------------------------------------ components
    def _engine(self, tab: TableReader) -> Engine:
        station, pos = self._station_ref(tab)
        engine = Engine(
            name=tab.string("name"),
            station=station,
            position=pos,
            mass=tab.number("mass", "mass", positive=True),
            cg_offset=tab.number("cg_offset", "length", nonnegative=True),
            inertia_gimbal=tab.number("inertia_gimbal", "inertia", nonnegative=True),
            gimballed=tab.boolean("gimballed", default=True),
            max_deflection=tab.number(
                "max_deflection", "angle", default=np.deg2rad(8.0), positive=True
            ),
        )
        if engine.inertia_gimbal < engine.mass * engine.cg_offset**2 * (1 - 1e-9):
            raise tab.error(
                "inertia_gimbal",
                f"inertia about the gimbal ({engine.inertia_gimbal:.6g} kg·m² in SI) is below m_e·l_e² "
                f"({engine.mass * engine.cg_offset**2:.6g} kg·m²): impossible for a real body (parallel-axis theorem)",
            )
        tab.finish()
        return engine

    def _tank(self, tab: TableReader) -> SloshTank:
        station, pos = self._station_ref(tab)
        tank = SloshTank(
            name=tab.string("name"),
            station=station,
            position=pos,
            model=tab.string("model", choices=("spring", "pendulum"), default="spring"),
            propellant=tab.string("propellant", default=""),
        )
        tab.finish()
        return tank

    def _sensor(self, tab: TableReader) -> Sensor:
        station, pos = self._station_ref(tab)
        sensor = Sensor(
            name=tab.string("name"),
            kind=tab.string("kind", choices=("rate_gyro", "attitude", "accelerometer")),
            station=station,
            position=pos,
            bandwidth=tab.number("bandwidth", "frequency", default=None, positive=True),
            damping=tab.number("damping", "dimensionless", default=0.7, positive=True),
        )
        tab.finish()
        return sensor

    def _actuator(self, tab: TableReader | None) -> ActuatorSpec:
        if tab is None:
            return ActuatorSpec()
        model = tab.string(
            "model",
            choices=("first_order", "second_order", "third_order", "hydraulic"),
            default="second_order",
        )
        spec_kwargs: dict[str, Any] = {
            "model": model,
            "bandwidth": tab.number("bandwidth", "frequency", default=60.0, positive=True),
            "damping": tab.number("damping", "dimensionless", default=0.6, positive=True),
            "pole": tab.number("pole", "frequency", default=None, positive=True),
            "rate_limit": tab.number("rate_limit", "frequency", default=None, positive=True),
            "position_limit": tab.number("position_limit", "angle", default=None, positive=True),
        }
        hyd = tab.table("hydraulic", required=False)
        hydraulic = {}
        if hyd is not None:
            for key in list(hyd.data):
                if key not in _HYDRAULIC_DIMS:
                    raise hyd.error(
                        key, f"unknown hydraulic parameter; known: {sorted(_HYDRAULIC_DIMS)}"
                    )
                hydraulic[key] = hyd.number(key, _HYDRAULIC_DIMS[key], nonnegative=True)
        if model == "hydraulic" and hyd is None:
            raise tab.error("hydraulic", "the hydraulic model needs an [actuator.hydraulic] table")
        if model == "third_order" and spec_kwargs["pole"] is None:
            raise tab.error("pole", "the third-order model needs its extra real pole in rad/s")
        tab.finish()
        return ActuatorSpec(hydraulic=hydraulic, **spec_kwargs)

    def _gains(self, tab: TableReader) -> AxisGains:
        gains = AxisGains(
            kp=tab.number("kp", "dimensionless", default=0.0),
            kd=tab.number("kd", "time", default=0.0),
            ki=tab.number("ki", "frequency", default=0.0),
            ka=tab.number("ka", "gain_per_acceleration", default=0.0),
        )
        tab.finish()
        return gains

    def _controller(self, tab: TableReader | None) -> ControllerSpec:
        if tab is None:
            return ControllerSpec()
        axes = {}
        for axis in AXES:
            sub = tab.table(axis, required=False)
            if sub is not None:
                axes[axis] = self._gains(sub)
        blend = tab.mapping_of_numbers(
            "rate_blend", "dimensionless", required=False, nonnegative=True
        )
        for name in blend:
            self._check_sensor(tab, f"rate_blend.{name}", name, "rate_gyro")
        if blend and abs(sum(blend.values()) - 1.0) > 1e-9:
            raise tab.error(
                "rate_blend", f"gyro blending weights must sum to 1, got {sum(blend.values()):.12g}"
            )
        attitude = tab.string("attitude_sensor", default="")
        if attitude:
            self._check_sensor(tab, "attitude_sensor", attitude, "attitude")
        accel = tab.string("accelerometer", default=None)
        if accel is not None:
            self._check_sensor(tab, "accelerometer", accel, "accelerometer")
        filters = tuple(self._filter(f) for f in tab.tables("filters", required=False))
        mixing = None
        if tab.has("mixing"):
            n_eng = sum(1 for e in self.engines.values() if e.gimballed)
            mixing = tab.array("mixing", "dimensionless", shape=(2 * n_eng, None))
        schedule = self._schedule(tab.table("schedule", required=False))
        spec = ControllerSpec(
            axes=axes,
            rate_blend=blend,
            attitude_sensor=attitude,
            accelerometer=accel,
            filters=filters,
            delay=tab.number("delay", "time", default=0.0, nonnegative=True),
            sample_rate=tab.number("sample_rate", "frequency_hz", default=None, positive=True),
            schedule=schedule,
            mixing=mixing,
        )
        tab.finish()
        return spec

    def _check_sensor(self, tab: TableReader, key: str, name: str, kind: str) -> None:
        sensor = self.sensors.get(name)
        if sensor is None:
            raise tab.error(
                key, f"no sensor called {name!r}; declared sensors: {sorted(self.sensors)}"
            )
        if sensor.kind != kind:
            raise tab.error(key, f"sensor {name!r} is a {sensor.kind}, expected a {kind}")

    def _filter(self, tab: TableReader) -> FilterSpec:
        kind = tab.string("kind", choices=tuple(_FILTER_PARAMS))
        params: dict[str, Any] = {}
        for key, dim in _FILTER_PARAMS[kind].items():
            if dim == "int":
                value = tab.raw(key)
                if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                    raise tab.error(key, f"expected a positive integer, got {value!r}")
                params[key] = value
            elif dim == "list":
                params[key] = tuple(
                    float(v) for v in tab.array(key, "dimensionless", shape=(None,))
                )
            else:
                params[key] = tab.number(key, dim, positive=True)
        spec = FilterSpec(
            kind=kind,
            params=params,
            path=tab.string(
                "path", choices=("rate", "attitude", "command", "accel"), default="command"
            ),
            name=tab.string("name", default=""),
        )
        tab.finish()
        return spec

    def _schedule(self, tab: TableReader | None) -> GainSchedule | None:
        if tab is None:
            return None
        times = tab.array("times", "time", shape=(None,))
        if times.size < 2 or np.any(np.diff(times) <= 0):
            raise tab.error("times", "expected at least two strictly increasing times in s")
        interpolation = tab.string("interpolation", choices=("linear", "pchip"), default="linear")
        dims = {
            "kp": "dimensionless",
            "kd": "time",
            "ki": "frequency",
            "ka": "gain_per_acceleration",
        }
        gains = {}
        for axis in AXES:
            sub = tab.table(axis, required=False)
            if sub is None:
                continue
            gains[axis] = {}
            for key in list(sub.data):
                if key not in dims:
                    raise sub.error(key, f"unknown gain; known: {sorted(dims)}")
                values = sub.array(key, dims[key], shape=(times.size,))
                gains[axis][key] = values
            sub.finish()
        tab.finish()
        return GainSchedule(times=times, gains=gains, interpolation=interpolation)

    def _criteria(self, tab: TableReader | None) -> Criteria:
        if tab is None:
            return Criteria()
        kwargs = {}
        for field_name, default in Criteria().__dict__.items():
            dim = "time" if field_name.endswith("_s") else "dimensionless"
            kwargs[field_name] = tab.number(field_name, dim, default=default, nonnegative=True)
        tab.finish()
        return Criteria(**kwargs)

    # ------------------------------------------------------------------------------ slices
    def _slice(self, tab: TableReader) -> TimeSlice:
        t = tab.number("t", "time", nonnegative=True)
        mass = self._mass(tab.table("mass"))
        thrust = tab.mapping_of_numbers("thrust", "force", nonnegative=True)
        for name in thrust:
            if name not in self.engines:
                raise tab.error(
                    f"thrust.{name}",
                    f"no engine called {name!r}; declared engines: {sorted(self.engines)}",
                )
        if not thrust:
            raise tab.error("thrust", "expected the thrust of at least one engine, in force units")
        drag = tab.number("drag", "force", default=0.0)
        qbar = tab.number("qbar", "pressure", nonnegative=True)
        velocity = tab.number("velocity", "velocity", nonnegative=True)
        accel = (sum(thrust.values()) - drag) / mass.mass
        if not accel > 0:
            raise tab.error(
                "thrust",
                f"axial acceleration (F − D)/m = {accel:.4g} m/s² must be positive for slosh and follower-thrust models",
            )
        aero = self._aero(tab.table("aero"), qbar)
        if qbar > 0 and aero.n_alpha != 0 and velocity <= 0:
            raise tab.error("velocity", "expected a positive airspeed where q̄ > 0")
        slosh = tuple(
            self._slosh(name, sub, accel)
            for name, sub in tab.subtables("slosh", required=False).items()
        )
        label = tab.string("label", default="")
        used_stations = {self.engines[e].station for e in thrust}
        used_stations |= {self.tanks[s.tank].station for s in slosh}
        used_stations |= {s.station for s in self.sensors.values()}
        modes = self._modes(tab.table("modes"), sorted(used_stations))
        both = sorted(set(modes.hydroelastic) & {s.tank for s in slosh})
        if both:
            raise tab.error(
                "modes.hydroelastic",
                f"tank(s) {both} are represented both by hydroelastic FEM modes "
                f"{[list(modes.hydroelastic[k]) for k in both]} and by [slices.slosh.<tank>] "
                "entries: that counts their sloshing propellant twice; give one representation "
                "per tank (drop the slosh entry, or the tank from modes.hydroelastic)",
            )
        mach = tab.number("mach", "dimensionless", nonnegative=True)
        tab.finish()
        return TimeSlice(
            t=t,
            mach=mach,
            qbar=qbar,
            velocity=velocity,
            mass=mass,
            thrust=thrust,
            drag=drag,
            aero=aero,
            slosh=slosh,
            modes=modes,
            label=label,
        )

    def _mass(self, tab: TableReader) -> MassProperties:
        mass = tab.number("mass", "mass", positive=True)
        cg = self.frame.to_body(tab.array("cg", "length", shape=(3,)))
        inertia_file = tab.array("inertia", "inertia", shape=(3, 3))
        if not np.allclose(
            inertia_file, inertia_file.T, rtol=1e-9, atol=1e-12 * np.abs(inertia_file).max()
        ):
            raise tab.error("inertia", "expected a symmetric 3×3 inertia tensor about the c.g.")
        principal = np.linalg.eigvalsh(0.5 * (inertia_file + inertia_file.T))
        if principal[0] <= 0:
            raise tab.error(
                "inertia",
                f"inertia tensor must be positive definite; principal moments {principal} kg·m² (SI)",
            )
        if principal[2] > (principal[0] + principal[1]) * (1 + 1e-9):
            raise tab.error(
                "inertia",
                f"principal moments {principal} kg·m² (SI) violate the triangle inequality of a real body",
            )
        tab.finish()
        return MassProperties(mass=mass, cg=cg, inertia=self.frame.tensor_to_body(inertia_file))

    def _aero(self, tab: TableReader, qbar: float) -> Aero:
        sign = self.frame.rotation[0, 0]
        x_cp = sign * tab.number("x_cp", "length")
        if tab.has("n_alpha"):
            if tab.has("cn_alpha") or tab.has("ref_area"):
                raise tab.error(
                    "n_alpha", "give either n_alpha or cn_alpha with ref_area, not both"
                )
            n_alpha = tab.number("n_alpha", "force_per_angle", nonnegative=True)
            n_beta = tab.number("n_beta", "force_per_angle", default=n_alpha, nonnegative=True)
            aero = Aero(n_alpha=n_alpha, x_cp=x_cp, n_beta=n_beta)
        else:
            cn_alpha = tab.number("cn_alpha", "dimensionless", nonnegative=True)
            ref_area = tab.number("ref_area", "area", positive=True)
            cn_beta = tab.number("cn_beta", "dimensionless", default=cn_alpha, nonnegative=True)
            aero = Aero(
                n_alpha=qbar * ref_area * cn_alpha,
                x_cp=x_cp,
                n_beta=qbar * ref_area * cn_beta,
                cn_alpha=cn_alpha,
                ref_area=ref_area,
            )
        tab.finish()
        return aero

    def _slosh(self, name: str, tab: TableReader, accel: float) -> SloshState:
        tank = self.tanks.get(name)
        if tank is None:
            raise VehicleDataError(
                f"{self.source}: {tab.path}: no tank called {name!r}; declared tanks: {sorted(self.tanks)}"
            )
        mass = tab.number("mass", "mass", positive=True)
        if tab.has("x"):
            x = self.frame.rotation[0, 0] * tab.number("x", "length")
            position = np.array([x, tank.position[1], tank.position[2]])
        else:
            position = np.array(tank.position)
        given = [k for k in ("frequency_hz", "omega", "pendulum_length") if tab.has(k)]
        if len(given) != 1:
            raise tab.error(
                "frequency_hz",
                f"give exactly one of frequency_hz (Hz), omega (rad/s) or pendulum_length (length); got {given}",
            )
        if given[0] == "frequency_hz":
            omega = 2 * np.pi * tab.number("frequency_hz", "dimensionless", positive=True)
            length = accel / omega**2
        elif given[0] == "omega":
            omega = tab.number("omega", "frequency", positive=True)
            length = accel / omega**2
        else:
            length = tab.number("pendulum_length", "length", positive=True)
            omega = float(np.sqrt(accel / length))
        state = SloshState(
            tank=name,
            mass=mass,
            position=position,
            frequency=float(omega),
            damping=tab.number(
                "damping", "dimensionless", default=0.005, nonnegative=True, below=1.0
            ),
            pendulum_length=float(length),
        )
        tab.finish()
        return state

    def _modes(self, tab: TableReader, needed_stations: list[str]) -> ModeSet:
        fmt = tab.string("format", choices=MODE_FORMATS)
        rel = tab.string("file")
        path = self.base_dir / rel
        units = self.units
        if tab.has("units"):
            units = unit_system(tab.raw("units"), where=f"{self.source}: {tab.key_path('units')}")
        frame = self.frame
        frame_tab = tab.table("frame", required=False)
        if frame_tab is not None:
            frame = self._frame(frame_tab, tab.key_path("frame"))
        try:
            raw = read_mode_file(path, fmt)
        except ModeDataError as exc:
            raise ModeDataError(f"{self.source}: {tab.key_path('file')}: {exc}") from None
        if fmt == "stations":
            tab.raw("station_nodes", None)
            station_points = {s: s for s in self.stations if s in raw.points}
        else:
            nodes_tab = tab.table("station_nodes")
            station_points = {}
            for name in list(nodes_tab.data):
                node = nodes_tab.raw(name)
                if not isinstance(node, int) or isinstance(node, bool):
                    raise nodes_tab.error(name, f"expected an integer FEM node id, got {node!r}")
                if name not in self.stations:
                    raise nodes_tab.error(name, f"station {name!r} is not declared in [stations]")
                station_points[name] = node
        missing = [s for s in needed_stations if s not in station_points]
        if missing:
            where = "station_nodes" if fmt != "stations" else "file"
            raise tab.error(
                where,
                f"mode data for {path} misses station(s) {missing} used by engines, tanks or sensors"
                + (" (add them to the station-to-node map)" if fmt != "stations" else ""),
            )
        gen_mass: Any = None
        if tab.has("generalised_mass"):
            value = tab.raw("generalised_mass")
            # in the mode data's own mass unit; to_mode_set converts it with the shapes
            if isinstance(value, list):
                gen_mass = tab.array("generalised_mass", "dimensionless", shape=(None,))
            else:
                gen_mass = tab.number("generalised_mass", "dimensionless", positive=True)
        damping = None
        if tab.has("damping"):
            value = tab.raw("damping")
            if isinstance(value, list):
                damping = tab.array("damping", "dimensionless", shape=(None,))
            else:
                damping = tab.number("damping", "dimensionless", nonnegative=True, below=1.0)
        renormalise = tab.boolean("renormalise", default=False)
        labels = tab.raw("labels", None)
        if labels is not None and (
            not isinstance(labels, list) or not all(isinstance(x, str) for x in labels)
        ):
            raise tab.error("labels", f"expected a list of mode names (strings), got {labels!r}")
        hydro = tab.raw("hydroelastic", None)
        tab.finish()
        modes = to_mode_set(
            raw,
            units=units,
            frame=frame,
            station_points=station_points,
            generalised_mass=gen_mass,
            renormalise=renormalise,
            default_damping=self.default_damping,
            damping=damping,
            body=self.fem_body,
            labels=tuple(labels) if labels is not None else None,
            source_key=f"{self.source}: {tab.path}",
        )
        if hydro is None:
            return modes
        return replace(modes, kinds=self._hydroelastic_kinds(tab, hydro, modes))

    def _hydroelastic_kinds(self, tab: TableReader, hydro: Any, modes: ModeSet) -> tuple:
        """Mode kinds from ``hydroelastic = { <tank> = [mode labels or 1-based numbers] }``."""
        key = "hydroelastic"
        if not isinstance(hydro, dict):
            raise tab.error(
                key,
                f"expected a table tank name → list of mode labels or 1-based mode numbers, got {hydro!r}",
            )
        kinds = list(modes.kinds)
        owner: dict[int, str] = {}
        for tank, entries in hydro.items():
            if tank not in self.tanks:
                raise tab.error(
                    f"{key}.{tank}",
                    f"no tank called {tank!r}; declared tanks: {sorted(self.tanks)}",
                )
            if not isinstance(entries, list) or not entries:
                raise tab.error(
                    f"{key}.{tank}",
                    f"expected a non-empty list of mode labels or 1-based numbers, got {entries!r}",
                )
            for entry in entries:
                if isinstance(entry, str) and entry in modes.labels:
                    i = modes.labels.index(entry)
                elif (
                    isinstance(entry, int)
                    and not isinstance(entry, bool)
                    and 1 <= entry <= modes.count
                ):
                    i = entry - 1
                else:
                    raise tab.error(
                        f"{key}.{tank}",
                        f"{entry!r} is neither a mode label {list(modes.labels)} nor a mode number 1…{modes.count}",
                    )
                if i in owner and owner[i] != tank:
                    raise tab.error(
                        f"{key}.{tank}",
                        f"mode {modes.labels[i]!r} is already declared hydroelastic for tank {owner[i]!r}",
                    )
                owner[i] = tank
                kinds[i] = f"slosh:{tank}"
        return tuple(kinds)
