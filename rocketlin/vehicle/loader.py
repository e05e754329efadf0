"""Load a TOML vehicle file into the frozen SI :class:`~rocketlin.vehicle.model.Vehicle`.

Units and axes are converted exactly once, here: every number is read with the dimension the
schema gives it (:mod:`rocketlin.units`), positions, inertia tensors and mode shapes are rotated
from the file's frame to the body frame (:mod:`rocketlin.frames`). The schema is documented in
``vehicles/README.md``; unknown keys are errors. Every failure is a
:class:`~rocketlin.errors.VehicleDataError` naming the file, the key path, the expected unit and
shape.

The keys, units, defaults and optional flags of every table are defined once, in
:mod:`rocketlin.vehicle.schema`; the reader takes its defaults from there.

**Coefficient form.** A slice may give ``[slices.coefficients]`` instead of ``mass``, ``aero``,
``thrust`` and ``drag``: m, μ_α = N_α·l_α/I, μ_c = T_c·l_c/I, z_α = N_α/m, z_c = T_c/m,
a_x = (F − D)/m and l_c (Greensite, NASA CR-820 series; docs/theory/plant.md). The loader builds the
physical slice with the same planar equations — I = T_c·l_c/μ_c, x_cg = x_g + l_c,
x_cp = x_cg + μ_α·I/N_α, N_β = N_α, T_c shared by the gimballed engines (one axial station x_g),
D = T_c − m·a_x, planar inertia I_yy = I_zz = I — so the plant builder, and every loop after it,
is the one of the physical path. Modes in coefficient form give, per unit modal amplitude η,
the planar displacement φ and slope σ = dφ/dx at stations and the generalised mass M_i (or the
gimbal force T_c·φ(x_g)/M_i); the mass-normalised shapes are φ/√M_i, σ/√M_i, placed as
``t_z = −φ, r_y = σ`` (pitch) and ``t_y = φ, r_z = σ`` (yaw).

Physical checks: non-negative engine masses (zero: massless, no tail-wags-dog), positive
vehicle masses and inertias, an inertia tensor that is symmetric and positive
definite and satisfies the triangle inequalities of a real body, non-negative thrust, slice
times strictly increasing, stations referenced by engines, tanks and sensors declared, and mode
sets that hold shapes at every station the slice uses. Slosh frequency and pendulum length are
tied by ω_s² = a_x/L_p with a_x = (F − D)/m of the slice (Abramson, NASA SP-106, ch. 6).
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from .._frozen import frozen_array, frozen_mapping
from ..axes import AXES, PLANAR_AXES
from ..errors import ModeDataError, VehicleDataError
from ..frames import Frame
from ..units import unit_system
from ._reader import TableReader
from .modefiles import MODE_FORMATS, read_mode_file, to_mode_set
from .model import (
    ACTUATOR_MODELS,
    ActuatorSpec,
    Aero,
    AntiAliasFilter,
    AxisGains,
    ControllerSpec,
    Criteria,
    CrossoverFloor,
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
    TimeDomainLimits,
    TimeSlice,
    Vehicle,
    rigid_modes,
)
from .schema import GAIN_DIMENSIONS as _GAIN_DIMS

__all__ = ["load_vehicle", "vehicle_from_dict"]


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
    "discrete": {"num": "list", "den": "list"},
}


def _planar_mass(mass: float, cg: np.ndarray, i_yy: float, i_zz: float) -> MassProperties:
    """Mass properties from the pitch and yaw inertias only (see :class:`MassProperties`)."""
    return MassProperties(mass=mass, cg=cg, inertia=np.diag([i_yy + i_zz, i_yy, i_zz]), planar=True)


def _gain_used(spec: ControllerSpec, names: tuple[str, ...]) -> list[str]:
    """``'{axis}.{gain}'`` for every gain in ``names`` that is non-zero, fixed or scheduled."""
    out = [f"{axis}.{k}" for axis, g in spec.axes.items() for k in names if getattr(g, k) != 0.0]
    if spec.schedule is not None:
        for axis, table in spec.schedule.gains.items():
            out += [f"schedule.{axis}.{k}" for k in names if k in table and np.any(table[k])]
    return out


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
    """Build a :class:`Vehicle` from an already parsed TOML document (see :func:`load_vehicle`).

    Parameters
    ----------
    data : Mapping
        The parsed TOML document (values in the file's unit system and frame).
    source : str
        Name of the source, for messages.
    base_dir : str or Path
        Folder mode-file paths are relative to.

    Returns
    -------
    Vehicle
        In SI units and the body frame.
    """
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
        self.root = TableReader(data, "", source, self.units, schema_path="")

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
        description = meta.string("description")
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
            "default_damping", "dimensionless", nonnegative=True, below=1.0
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
        self._check_actuator(actuator, controller, engines)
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
            notes=tuple(self._notes(root, actuator, engines, slices)),
        )

    def _notes(self, root, actuator, engines, slices) -> list[str]:
        notes = []
        if "actuator" not in root.data:
            notes.append(
                f"no [actuator] table: the default {actuator.model} actuator is used "
                f"(ω_a = {actuator.bandwidth:g} rad/s, ζ_a = {actuator.damping:g})"
            )
        for e in engines:
            if e.gimballed and e.mass == 0 and e.inertia_gimbal == 0:
                notes.append(f"engine {e.name!r} is massless: no tail-wags-dog")
        rigid = [s.name for s in slices if s.modes.count == 0]
        if rigid:
            notes.append(f"rigid only (no bending modes): {rigid}")
        planar = [s.name for s in slices if s.mass.planar]
        if planar:
            notes.append(f"planar inertia only (no roll or three-axis analysis): {planar}")
        return notes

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
        y = tab.number("y", "length")
        z = tab.number("z", "length")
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
            mass=tab.number("mass", "mass", nonnegative=True),
            cg_offset=tab.number("cg_offset", "length", nonnegative=True),
            inertia_gimbal=tab.number("inertia_gimbal", "inertia", nonnegative=True),
            gimballed=tab.boolean("gimballed"),
            max_deflection=tab.number("max_deflection", "angle", positive=True),
        )
        # m·l·l, not m·l**2: a float power overflows with an OverflowError, a product gives inf
        steiner = engine.mass * engine.cg_offset * engine.cg_offset
        if not engine.inertia_gimbal >= steiner * (1 - 1e-9):
            raise tab.error(
                "inertia_gimbal",
                f"inertia about the gimbal ({engine.inertia_gimbal:.6g} kg·m² in SI) is below m_e·l_e² "
                f"({steiner:.6g} kg·m²): impossible for a real body (parallel-axis theorem)",
            )
        tab.finish()
        return engine

    def _tank(self, tab: TableReader) -> SloshTank:
        station, pos = self._station_ref(tab)
        tank = SloshTank(
            name=tab.string("name"),
            station=station,
            position=pos,
            model=tab.string("model", choices=("spring", "pendulum")),
            propellant=tab.string("propellant"),
        )
        tab.finish()
        return tank

    def _sensor(self, tab: TableReader) -> Sensor:
        station, pos = self._station_ref(tab)
        sensor = Sensor(
            name=tab.string("name"),
            kind=tab.string(
                "kind", choices=("rate_gyro", "attitude", "accelerometer", "navigation")
            ),
            station=station,
            position=pos,
            bandwidth=tab.number("bandwidth", "frequency", default=None, positive=True),
            damping=tab.number("damping", "dimensionless", positive=True),
        )
        if sensor.kind == "navigation" and sensor.bandwidth is not None:
            raise tab.error(
                "bandwidth",
                "a navigation sensor is the navigation solution's position and velocity, "
                "without instrument dynamics; remove bandwidth",
            )
        tab.finish()
        return sensor

    def _actuator(self, tab: TableReader | None) -> ActuatorSpec:
        if tab is None:
            return ActuatorSpec()
        model = tab.string("model", choices=ACTUATOR_MODELS)
        spec_kwargs: dict[str, Any] = {
            "model": model,
            "bandwidth": tab.number("bandwidth", "frequency", positive=True),
            "damping": tab.number("damping", "dimensionless", positive=True),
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
        gains = AxisGains(**{k: tab.number(k, dim) for k, dim in _GAIN_DIMS.items()})
        tab.finish()
        return gains

    def _check_actuator(
        self, actuator: ActuatorSpec, controller: ControllerSpec, engines: tuple[Engine, ...]
    ) -> None:
        """Actuator models that cannot drive the plant the engines make: an error at load."""
        heavy = [e.name for e in engines if e.gimballed and (e.mass > 0 or e.inertia_gimbal > 0)]
        if not heavy:
            return
        where = f"{self.source}: actuator.model"
        if actuator.model == "ideal":
            raise VehicleDataError(
                f"{where}: an ideal actuator (δ = command) cannot drive engines with inertia "
                f"{heavy}: their tail-wags-dog reaction needs δ̇ and δ̈, which an ideal actuator "
                "makes infinite (an improper loop). Give those engines mass = 0 and "
                "inertia_gimbal = 0 (no tail-wags-dog), or use a first- or second-order actuator"
            )
        if actuator.model == "first_order" and controller.accelerometer is not None:
            uses = _gain_used(controller, ("ka", "kv"))
            if uses:
                raise VehicleDataError(
                    f"{where}: a first-order actuator gives no δ̈, and the accelerometer "
                    f"{controller.accelerometer!r} read by {uses} feels the engines' inertial "
                    f"reaction S_e·δ̈ (engines {heavy}): the loop would be improper. Use a "
                    "second- or higher-order actuator, or massless engines"
                )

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
        attitude = tab.string("attitude_sensor")
        if attitude:
            self._check_sensor(tab, "attitude_sensor", attitude, "attitude")
        accel = tab.string("accelerometer", default=None)
        if accel is not None:
            self._check_sensor(tab, "accelerometer", accel, "accelerometer")
        nav = tab.string("navigation", default=None)
        if nav is not None:
            self._check_sensor(tab, "navigation", nav, "navigation")
        filters = tuple(self._filter(f) for f in tab.tables("filters", required=False))
        mixing = None
        if tab.has("mixing"):
            n_eng = sum(1 for e in self.engines.values() if e.gimballed)
            mixing = tab.array("mixing", "dimensionless", shape=(2 * n_eng, None))
        schedule = self._schedule(tab.table("schedule", required=False))
        sampled = self._sampling_keys(tab)
        spec = ControllerSpec(
            axes=axes,
            rate_blend=blend,
            attitude_sensor=attitude,
            accelerometer=accel,
            navigation=nav,
            filters=filters,
            delay=tab.number("delay", "time", nonnegative=True),
            sample_rate=tab.number("sample_rate", "frequency_hz", default=None, positive=True),
            schedule=schedule,
            mixing=mixing,
            **sampled,
        )
        if spec.sample_rate is None and any(f.kind == "discrete" for f in filters):
            raise tab.error("filters", "a 'discrete' filter needs [controller] sample_rate (Hz)")
        for key, sensor, names in (
            ("navigation", nav, ("kpos", "kvel")),
            ("accelerometer", accel, ("ka", "kv")),
        ):
            uses = _gain_used(spec, names) if sensor is None else []
            if uses:
                raise tab.error(
                    key,
                    f"missing: the gains {uses} read the {key} sensor; name it here (a"
                    f" [[sensors]] entry of kind {key!r}) or set those gains to 0",
                )
        tab.finish()
        return spec

    def _sampling_keys(self, tab: TableReader) -> dict[str, Any]:
        """[controller] keys of the flight computer model (sampling, delays, anti-aliasing)."""
        out: dict[str, Any] = {
            "sampling": tab.string("sampling", choices=("half_period", "exact", "continuous")),
            "discretisation": tab.string("discretisation", choices=("tustin_prewarp", "tustin")),
            "attitude_sample_rate": tab.number(
                "attitude_sample_rate", "frequency_hz", default=None, positive=True
            ),
        }
        rate = tab.number("sample_rate", "frequency_hz", default=None, positive=True)
        seconds = tab.number("computation_delay", "time", default=None, nonnegative=True)
        frames = tab.number("computation_delay_frames", "dimensionless", default=None,
                            nonnegative=True)  # fmt: skip
        if seconds is not None and frames is not None:
            raise tab.error(
                "computation_delay_frames",
                "give the computation delay once: computation_delay (s) or"
                " computation_delay_frames (fraction of a frame), not both",
            )
        if frames is not None:
            if rate is None:
                raise tab.error(
                    "computation_delay_frames", "a delay in frames needs sample_rate (Hz)"
                )
            seconds = frames / rate
        out["computation_delay"] = 0.0 if seconds is None else seconds
        if out["sampling"] == "exact" and rate is None:
            raise tab.error("sampling", "sampling = 'exact' needs sample_rate (Hz)")
        aa = []
        for sub in tab.tables("anti_aliasing", required=False):
            raw = sub.raw("sensors", default=None)
            raw = [] if raw is None else raw
            if not isinstance(raw, list) or not all(isinstance(v, str) for v in raw):
                raise sub.error("sensors", f"expected a list of sensor names, got {raw!r}")
            names = tuple(raw)
            for name in names:
                if name not in self.sensors:
                    raise sub.error(
                        "sensors", f"no sensor called {name!r}; declared: {sorted(self.sensors)}"
                    )
            f = self._filter(sub)
            if f.kind == "discrete":
                raise sub.error("kind", "an anti-aliasing filter is analog: not 'discrete'")
            aa.append(AntiAliasFilter(filter=f, sensors=names))
        out["anti_aliasing"] = tuple(aa)
        return out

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
            elif isinstance(tab.raw(key, None), Mapping):
                params[key] = self._scheduled_parameter(tab.table(key), dim)
            else:
                params[key] = tab.number(key, dim, positive=True)
        spec = FilterSpec(
            kind=kind,
            params=params,
            path=tab.string("path", choices=("rate", "attitude", "command", "accel")),
            name=tab.string("name"),
        )
        tab.finish()
        return spec

    def _scheduled_parameter(self, tab: TableReader, dim: str) -> Mapping[str, Any]:
        """A filter parameter tabulated against flight time (vehicles/README.md, "Filters"):
        a read-only mapping ``times`` (n,) s, ``values`` (n,) SI, ``interpolation``, ``outside``,
        which :func:`rocketlin.blocks.filter_at` evaluates."""
        times = tab.array("times", "time", shape=(None,))
        if times.size < 1 or np.any(np.diff(times) <= 0):
            raise tab.error("times", "expected strictly increasing flight times in s")
        values = tab.array("values", dim, shape=(times.size,))
        if not np.all(values > 0):
            raise tab.error("values", f"expected positive values in {tab._unit(dim)}")
        sched = frozen_mapping({
            "times": frozen_array(times),
            "values": frozen_array(values),
            "interpolation": tab.string("interpolation", choices=("linear", "pchip")),
            "outside": tab.string("outside", choices=("error", "hold")),
        })  # fmt: skip
        tab.finish()
        return sched

    def _schedule(self, tab: TableReader | None) -> GainSchedule | None:
        if tab is None:
            return None
        times = tab.array("times", "time", shape=(None,))
        if times.size < 2 or np.any(np.diff(times) <= 0):
            raise tab.error("times", "expected at least two strictly increasing times in s")
        interpolation = tab.string("interpolation", choices=("linear", "pchip"))
        dims = _GAIN_DIMS
        gains = {}
        for axis in AXES:
            sub = tab.table(axis, required=False)
            if sub is None:
                continue
            gains[axis] = {}
            for key in list(sub.data):
                if key not in dims:
                    raise sub.error(key, f"unknown gain; known: {sorted(dims)}")
                gains[axis][key] = sub.array(key, dims[key], shape=(times.size,))
            sub.finish()
        tab.finish()
        return GainSchedule(times=times, gains=gains, interpolation=interpolation)

    def _criteria(self, tab: TableReader | None) -> Criteria:
        if tab is None:
            return Criteria()
        kwargs: dict[str, Any] = {}
        for field_name in Criteria().__dict__:
            if field_name in ("min_crossover", "time_domain"):
                continue
            dim = "time" if field_name.endswith("_s") else "dimensionless"
            kwargs[field_name] = tab.number(field_name, dim, nonnegative=True)
        floors = []
        for sub in tab.tables("min_crossover", required=False):
            start = sub.number("start", "time")
            end = sub.number("end", "time")
            if not end >= start:
                raise sub.error("end", f"expected end ≥ start = {start:g} s, got {end:g} s")
            floors.append(CrossoverFloor(start, end, sub.number("omega", "frequency",
                                                                positive=True),
                                         sub.string("label")))  # fmt: skip
            sub.finish()
        kwargs["min_crossover"] = tuple(floors)
        td = tab.table("time_domain", required=False)
        if td is not None:
            dims = {"qbar_alpha": "pressure", "drift_rate": "velocity", "drift": "length",
                    "gimbal_angle": "angle", "gimbal_rate": "frequency"}  # fmt: skip
            kwargs["time_domain"] = TimeDomainLimits(
                **{k: td.number(k, d, default=None, positive=True) for k, d in dims.items()}
            )
            td.finish()
        tab.finish()
        return Criteria(**kwargs)

    # ------------------------------------------------------------------------------ slices
    def _slice(self, tab: TableReader) -> TimeSlice:
        t = tab.number("t", "time", nonnegative=True)
        qbar = tab.number("qbar", "pressure", nonnegative=True)
        velocity = tab.number("velocity", "velocity", nonnegative=True)
        coef_tab = tab.table("coefficients", required=False)
        coef_modes: list[TableReader] = []
        coefficients: dict[str, float] = {}
        if coef_tab is not None:
            both = [k for k in ("mass", "aero", "thrust", "drag") if tab.has(k)]
            if both:
                raise tab.error(
                    "coefficients",
                    f"a slice is given either in coefficient form or in physical form; "
                    f"remove {both} or [slices.coefficients]",
                )
            mass, thrust, drag, aero, coefficients = self._coefficients(coef_tab)
            coef_modes = coef_tab.tables("modes", required=False)
            coef_tab.finish()
        else:
            absent = [k for k in ("mass", "aero", "thrust") if not tab.has(k)]
            if absent:
                raise tab.error(
                    absent[0],
                    f"missing {absent}: a slice in physical form needs mass, aero and thrust"
                    " (or give it in coefficient form, [slices.coefficients])",
                )
            mass = self._mass(tab.table("mass"))
            thrust = tab.mapping_of_numbers("thrust", "force", nonnegative=True)
            for name in thrust:
                if name not in self.engines:
                    raise tab.error(
                        f"thrust.{name}",
                        f"no engine called {name!r}; declared engines: {sorted(self.engines)}",
                    )
            if not thrust:
                raise tab.error(
                    "thrust", "expected the thrust of at least one engine, in force units"
                )
            drag = tab.number("drag", "force")
            aero = None
        accel = (sum(thrust.values()) - drag) / mass.mass
        if not accel > 0:
            raise tab.error(
                "thrust" if coef_tab is None else "coefficients.a_x",
                f"axial acceleration (F − D)/m = {accel:.4g} m/s² must be positive for slosh and follower-thrust models",
            )
        if aero is None:
            aero = self._aero(tab.table("aero"), qbar)
        if qbar > 0 and aero.n_alpha != 0 and velocity <= 0:
            raise tab.error("velocity", "expected a positive airspeed where q̄ > 0")
        slosh = tuple(
            self._slosh(name, sub, accel)
            for name, sub in tab.subtables("slosh", required=False).items()
        )
        label = tab.string("label")
        used_stations = {self.engines[e].station for e in thrust}
        used_stations |= {self.tanks[s.tank].station for s in slosh}
        used_stations |= {s.station for s in self.sensors.values()}
        modes_tab = tab.table("modes", required=False)
        if modes_tab is not None and coef_modes:
            raise tab.error(
                "modes",
                "give the bending modes either as [[slices.coefficients.modes]] or as a "
                "[slices.modes] mode file, not both",
            )
        if modes_tab is not None:
            modes = self._modes(modes_tab, sorted(used_stations))
        elif coef_modes:
            modes = self._coefficient_modes(coef_modes, sorted(used_stations), thrust, tab.path)
        else:
            modes = rigid_modes(self.fem_body, f"{self.source}: {tab.path}: rigid (no modes)")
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
            form="coefficients" if coef_tab is not None else "physical",
            coefficients=coefficients,
        )

    def _mass(self, tab: TableReader) -> MassProperties:
        mass = tab.number("mass", "mass", positive=True)
        cg = self.frame.to_body(tab.array("cg", "length", shape=(3,)))
        if tab.has("inertia_pitch") or tab.has("inertia_yaw"):
            if tab.has("inertia"):
                raise tab.error(
                    "inertia", "give either the 3×3 inertia or inertia_pitch (planar), not both"
                )
            i_yy = tab.number("inertia_pitch", "inertia", positive=True)
            i_zz = tab.number("inertia_yaw", "inertia", default=i_yy, positive=True)
            tab.finish()
            return _planar_mass(mass, cg, i_yy, i_zz)
        if not tab.has("inertia"):
            raise tab.error(
                "inertia",
                "missing: give the 3×3 inertia tensor about the c.g., or inertia_pitch"
                " (and inertia_yaw) for a planar-only study, in inertia units",
            )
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

    def _coefficients(self, tab: TableReader):
        """Physical slice data equivalent to the coefficient form (module docstring)."""
        mass = tab.number("mass", "mass", positive=True)
        mu_alpha = tab.number("mu_alpha", "frequency_squared")
        mu_c = tab.number("mu_c", "frequency_squared", positive=True)
        z_alpha = tab.number("z_alpha", "acceleration", nonnegative=True)
        z_c = tab.number("z_c", "acceleration", positive=True)
        a_x = tab.number("a_x", "acceleration", positive=True)
        l_c = tab.number("l_c", "length", positive=True)
        steering = [e for e in self.engines.values() if e.gimballed]
        if not steering:
            raise tab.error("z_c", "the coefficient form needs at least one gimballed engine")
        xs = {float(e.position[0]) for e in steering}
        if max(xs) - min(xs) > 1e-9 * max(1.0, max(abs(x) for x in xs)):
            raise tab.error(
                "l_c",
                f"the coefficient form needs the gimballed engines {[e.name for e in steering]} "
                "at one axial station (l_c is measured from it); give the slice in physical form",
            )
        t_c = mass * z_c
        n_alpha = mass * z_alpha
        inertia = t_c * l_c / mu_c
        if n_alpha == 0.0 and mu_alpha != 0.0:
            raise tab.error("mu_alpha", "μ_α ≠ 0 needs a normal force: z_alpha > 0")
        l_alpha = mu_alpha * inertia / n_alpha if n_alpha else 0.0
        x_cg = float(steering[0].position[0]) + l_c
        mass_props = _planar_mass(mass, np.array([x_cg, 0.0, 0.0]), inertia, inertia)
        thrust = {e.name: t_c / len(steering) for e in steering}
        drag = t_c - mass * a_x
        aero = Aero(n_alpha=n_alpha, x_cp=x_cg + l_alpha, n_beta=n_alpha)
        given = {
            "mass": mass,
            "mu_alpha": mu_alpha,
            "mu_c": mu_c,
            "z_alpha": z_alpha,
            "z_c": z_c,
            "a_x": a_x,
            "l_c": l_c,
        }
        return mass_props, thrust, drag, aero, given

    def _coefficient_modes(
        self, tabs: list[TableReader], needed: list[str], thrust: dict, where: str
    ) -> ModeSet:
        """Planar modes in coefficient form → mass-normalised 6-DOF shapes, pitch and yaw."""
        sign = self.frame.axial_sign
        freqs, damps, labels, columns = [], [], [], []
        stations = sorted({name for t in tabs for name in (t.data.get("stations") or {})})
        missing = [s for s in needed if s not in stations]
        if missing:
            raise VehicleDataError(
                f"{self.source}: {where}.coefficients.modes: no shapes at station(s) {missing} "
                "used by engines, tanks or sensors (give phi and sigma there in every mode)"
            )
        gimbal = self.engines[next(iter(thrust))].station
        t_c = float(sum(thrust.values()))
        for tab in tabs:
            label = tab.string("label")
            if tab.has("omega") == tab.has("frequency_hz"):
                raise tab.error("omega", "give exactly one of omega (rad/s) or frequency_hz (Hz)")
            if tab.has("omega"):
                omega = tab.number("omega", "frequency", positive=True)
            else:
                omega = 2 * np.pi * tab.number("frequency_hz", "frequency_hz", positive=True)
            zeta = tab.number(
                "damping",
                "dimensionless",
                default=self.default_damping,
                nonnegative=True,
                below=1.0,
            )
            shapes = {}
            for name, st in tab.subtables("stations").items():
                if name not in self.stations:
                    raise st.error("phi", f"station {name!r} is not declared in [stations]")
                shapes[name] = (st.number("phi", "dimensionless"), st.number("sigma", "per_length"))
                st.finish()
            for s in needed:
                if s not in shapes:
                    raise tab.error(f"stations.{s}", "required: this station is used by the slice")
            if tab.has("generalised_mass") == tab.has("thrust_force"):
                raise tab.error(
                    "generalised_mass",
                    "give exactly one of generalised_mass (M) or thrust_force (T_c·φ(x_g)/M_i)",
                )
            if tab.has("generalised_mass"):
                gen = tab.number("generalised_mass", "mass", positive=True)
            else:
                force = tab.number("thrust_force", "acceleration")
                phi_g = shapes.get(gimbal, (0.0, 0.0))[0]
                gen = t_c * phi_g / force if force else 0.0
                if not gen > 0:
                    raise tab.error(
                        "thrust_force",
                        f"T_c·φ(x_g)/thrust_force = {gen:.4g} kg must be a positive generalised "
                        f"mass (φ at the gimbal station {gimbal!r} is {phi_g:g})",
                    )
            tab.finish()
            root = np.sqrt(gen)
            for plane in PLANAR_AXES:
                col = np.zeros((len(stations), 6))
                for i, name in enumerate(stations):
                    phi, sigma = shapes.get(name, (0.0, 0.0))
                    phi, sigma = phi / root, sign * sigma / root
                    if plane == "pitch":
                        col[i, 2], col[i, 4] = -phi, sigma  # φ_p = −t_z, σ_p = r_y
                    else:
                        col[i, 1], col[i, 5] = phi, sigma  # φ_y = t_y, σ_y = r_z
                columns.append(col)
                freqs.append(omega)
                damps.append(zeta)
                labels.append(f"{label}.{plane}")
        return ModeSet(
            frequencies=np.array(freqs),
            damping=np.array(damps),
            stations=tuple(stations),
            shapes=np.stack(columns, axis=-1) if columns else np.zeros((len(stations), 6, 0)),
            labels=tuple(labels),
            body=self.fem_body,
            source=f"{self.source}: {where}.coefficients.modes",
        )

    def _aero(self, tab: TableReader, qbar: float) -> Aero:
        x_cp = self.frame.axial_to_body(tab.number("x_cp", "length"))
        if tab.has("n_alpha"):
            if tab.has("cn_alpha") or tab.has("ref_area"):
                raise tab.error(
                    "n_alpha", "give either n_alpha or cn_alpha with ref_area, not both"
                )
            n_alpha = tab.number("n_alpha", "force_per_angle", nonnegative=True)
            n_beta = tab.number("n_beta", "force_per_angle", default=None, nonnegative=True)
            n_beta = n_alpha if n_beta is None else n_beta
            aero = Aero(n_alpha=n_alpha, x_cp=x_cp, n_beta=n_beta)
        else:
            absent = [k for k in ("cn_alpha", "ref_area") if not tab.has(k)]
            if absent:
                raise tab.error(
                    absent[0],
                    f"missing {absent}: give n_alpha (force per rad), or cn_alpha (per rad)"
                    " with ref_area (area)",
                )
            cn_alpha = tab.number("cn_alpha", "dimensionless", nonnegative=True)
            ref_area = tab.number("ref_area", "area", positive=True)
            cn_beta = tab.number("cn_beta", "dimensionless", default=None, nonnegative=True)
            cn_beta = cn_alpha if cn_beta is None else cn_beta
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
            x = self.frame.axial_to_body(tab.number("x", "length"))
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
            omega = 2 * np.pi * tab.number("frequency_hz", "frequency_hz", positive=True)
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
            damping=tab.number("damping", "dimensionless", nonnegative=True, below=1.0),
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
        if missing and raw.frequencies.size:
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
        renormalise = tab.boolean("renormalise")
        labels = tab.raw("labels", None)
        if labels is not None and (
            not isinstance(labels, list) or not all(isinstance(x, str) for x in labels)
        ):
            raise tab.error("labels", f"expected a list of mode names (strings), got {labels!r}")
        hydro = tab.raw("hydroelastic", None)
        tab.finish()
        if raw.frequencies.size == 0:  # a zero-mode delivery: the slice is rigid only
            return rigid_modes(self.fem_body, f"{self.source}: {tab.path}: {rel} (no modes)")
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
