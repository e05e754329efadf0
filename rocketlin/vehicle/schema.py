"""The vehicle-file schema, defined once: every table, key, unit, default and optional flag.

The loader (:mod:`rocketlin.vehicle.loader`) reads each table through a
:class:`~rocketlin.vehicle._reader.TableReader` bound to the table's entry here: a key it asks
for without a default takes the default below, a key the file gives that is not listed is an
error that names the closest listed key, and a key the loader asks for that is not listed is a
programming error. The format reference of ``vehicles/README.md`` is :func:`render_reference`
(a test keeps the two equal), so the documentation cannot drift from the code.

Table paths: ``engines[]`` is every ``[[engines]]`` table, ``stations.*`` every named
``[stations.<name>]`` table. Defaults are the same in every unit system: they are zero,
dimensionless, angles (rad), angular frequencies (rad/s) or times (s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

__all__ = [
    "REQUIRED",
    "Key",
    "Derived",
    "SCHEMA",
    "GAIN_DIMENSIONS",
    "GAIN_UNITS",
    "DRIFT_GAINS",
    "table_keys",
    "render_reference",
]

GAIN_DIMENSIONS = {
    "kp": "dimensionless",
    "kd": "time",
    "ki": "frequency",
    "ka": "gain_per_acceleration",
    "kv": "gain_per_velocity",
    "kpos": "gain_per_length",
    "kvel": "gain_per_velocity",
}
"""Gains of an axis (:class:`~rocketlin.vehicle.model.AxisGains`) and their dimensions
(:data:`rocketlin.units.DIMENSIONS`), for fixed gains and schedules alike."""

GAIN_UNITS = {
    "kp": "rad/rad",
    "kd": "s",
    "ki": "1/s",
    "ka": "rad/(m/s²)",
    "kv": "rad/(m/s)",
    "kpos": "rad/m",
    "kvel": "rad/(m/s)",
}
"""The SI unit of each gain as reports and ``validate`` print it (the model holds SI)."""

DRIFT_GAINS = ("kv", "kpos", "kvel")
"""The drift gains: integrated accelerometer and navigation lateral position and velocity."""


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED: Any = _Required()
"""Marker of a required key."""


@dataclass(frozen=True)
class Derived:
    """Default of an optional key that is not a constant: ``text`` says what the loader uses.

    ``same_as`` names the sibling key whose value an absent key takes (``n_beta`` → ``n_alpha``).
    """

    text: str
    same_as: str | None = None


@dataclass(frozen=True)
class Key:
    """One key of a table.

    Parameters
    ----------
    name : str
    unit : str
        Unit in the reference's notation: L length, M mass, F force, I = M·L², P = F/L², plus
        ``rad``, ``rad/s``, ``s``, ``Hz``, ``1`` (dimensionless), ``table``, ``string``, ``bool``.
    default : object
        :data:`REQUIRED`, a constant (what the loader uses when the key is absent), or a
        :class:`Derived` description (optional; absent means "derived" or "none").
    doc : str
        One-line meaning.
    """

    name: str
    unit: str
    default: Any = REQUIRED
    doc: str = ""

    @property
    def required(self) -> bool:
        """True when the file must give the key (possibly only in some cases: see ``doc``)."""
        return self.default is REQUIRED

    @property
    def constant_default(self) -> bool:
        """True when the default is a constant the loader uses as such."""
        return not self.required and not isinstance(self.default, Derived)


NONE = Derived("none")
_GAIN_DOC = "(fixed; a schedule overrides it)"


def _gains() -> tuple[Key, ...]:
    return (
        Key("kp", "rad/rad", 0.0, f"attitude gain {_GAIN_DOC}"),
        Key("kd", "s", 0.0, "rate gain, rad/(rad/s)"),
        Key("ki", "1/s", 0.0, "integral-of-attitude gain"),
        Key("ka", "rad/(L/s²)", 0.0, "accelerometer (load-relief) gain"),
        Key("kv", "rad/(L/s)", 0.0, "integral-of-accelerometer (drift) gain"),
        Key("kpos", "rad/L", 0.0, "navigation lateral-position (drift) gain"),
        Key("kvel", "rad/(L/s)", 0.0, "navigation lateral-velocity (drift) gain"),
    )


_DEG8 = math.radians(8.0)

SCHEMA: dict[str, tuple[Key, ...]] = {
    "": (
        Key("schema_version", "1", 1, "format version (1)"),
        Key("metadata", "table"),
        Key("units", "table"),
        Key("frame", "table", Derived('x = "forward"'), "frame of the file's numbers"),
        Key("fem", "table", doc="which masses the FEM contains"),
        Key("stations", "table", doc="named points"),
        Key("engines", "table", doc="array of tables [[engines]]"),
        Key("tanks", "table", NONE, "array of tables [[tanks]]"),
        Key("sensors", "table", NONE, "array of tables [[sensors]]"),
        Key(
            "actuator",
            "table",
            Derived("second order, 60 rad/s, ζ 0.6 (printed by `rocketlin validate`)"),
            "TVC actuator, all engines alike",
        ),
        Key("controller", "table", NONE, "flight control law"),
        Key("criteria", "table", Derived("the defaults of [criteria]"), "margin requirements"),
        Key("slices", "table", doc="array of tables [[slices]], times strictly increasing"),
        Key("dispersions", "table", NONE, "read by rocketlin.dispersions (see Dispersions)"),
    ),
    "metadata": (
        Key("name", "string"),
        Key("description", "string", ""),
        Key("author", "string", NONE),
    ),
    "units": (Key("system", "string", doc='"SI" | "in-slinch-s" | "ft-slug-s"'),),
    "frame": (
        Key("x", "string", doc='"forward" | "aft"'),
        Key("flip", "string", NONE, 'with x = "aft": "y" | "z" (the lateral axis that reverses)'),
    ),
    "fem": (
        Key("includes_slosh", "bool", doc="slosh masses locked into the FEM (integrated body)"),
        Key("includes_engines", "bool", doc="gimballed engines locked into the FEM"),
        Key("default_damping", "1", 0.005, "modal damping where the mode data give none"),
    ),
    "stations.*": (
        Key("x", "L", doc="axial coordinate in the file frame"),
        Key("y", "L", 0.0, "lateral coordinate"),
        Key("z", "L", 0.0, "lateral coordinate"),
    ),
    "engines[]": (
        Key("name", "string"),
        Key("station", "string", doc="gimbal point (a declared station)"),
        Key("mass", "M", doc="moving (gimballed) mass m_e ≥ 0; 0 = massless (no tail-wags-dog)"),
        Key("cg_offset", "L", 0.0, "engine c.g. aft of the gimbal, l_e ≥ 0"),
        Key("inertia_gimbal", "I", 0.0, "inertia about the gimbal, ≥ m_e·l_e²"),
        Key("gimballed", "bool", True, "false: fixed engine (thrusts, does not steer)"),
        Key("max_deflection", "rad", _DEG8, "gimbal travel (8°)"),
    ),
    "tanks[]": (
        Key("name", "string"),
        Key("station", "string", doc="default slosh-mass location"),
        Key("model", "string", "spring", '"spring" | "pendulum"'),
        Key("propellant", "string", "", "label"),
    ),
    "sensors[]": (
        Key("name", "string"),
        Key(
            "kind",
            "string",
            doc='"rate_gyro" | "attitude" (IMU) | "accelerometer" | "navigation" (drift)',
        ),
        Key("station", "string", doc="where it sits (a declared station)"),
        Key("bandwidth", "rad/s", NONE, "second-order sensor dynamics (none: ideal)"),
        Key("damping", "1", 0.7, "damping of the sensor dynamics"),
    ),
    "actuator": (
        Key(
            "model",
            "string",
            "second_order",
            '"ideal" | "first_order" | "second_order" | "third_order" | "hydraulic"',
        ),
        Key("bandwidth", "rad/s", 60.0, "ω_a (first order: 1/τ)"),
        Key("damping", "1", 0.6, "ζ_a of the second-order part"),
        Key("pole", "rad/s", NONE, "extra real pole; third_order only (required there)"),
        Key("rate_limit", "rad/s", NONE, "for describing-function gain reduction"),
        Key("position_limit", "rad", NONE, "for describing-function gain reduction"),
        Key("hydraulic", "table", NONE, "hydraulic model only (required there)"),
    ),
    "actuator.hydraulic": (
        Key("servo_bandwidth", "rad/s", NONE, "servo-valve bandwidth"),
        Key("oil_stiffness", "F·L/rad", NONE, "oil-column stiffness"),
        Key("rod_stiffness", "F·L/rad", NONE, "rod stiffness (none: rigid)"),
        Key("backup_stiffness", "F·L/rad", NONE, "backup-structure stiffness (none: rigid)"),
        Key("loop_gain", "1/s", Derived("actuator.bandwidth"), "position-loop gain"),
        Key("load_feedback", "rad/(F·L)", NONE, "load-torque feedback (none: 0)"),
        Key("damping", "1", NONE, "damping of the load resonance"),
    ),
    "controller": (
        Key("attitude_sensor", "string", "", 'an "attitude" sensor (kp, ki)'),
        Key("rate_blend", "table", NONE, "rate gyro → weight, weights sum to 1 (kd)"),
        Key("accelerometer", "string", NONE, 'an "accelerometer" sensor (ka, kv)'),
        Key("navigation", "string", NONE, 'a "navigation" sensor (kpos, kvel)'),
        Key("delay", "s", 0.0, "transport delay"),
        Key("sample_rate", "Hz", NONE, "flight computer rate (none: continuous)"),
        Key(
            "sampling",
            "string",
            "half_period",
            '"half_period" (ZOH as T/2 delay) | "exact" (sampled-data loop in z) | "continuous"',
        ),
        Key("computation_delay", "s", NONE, "computation delay (none: 0); or the next key"),
        Key("computation_delay_frames", "1", NONE, "computation delay as a fraction of a frame"),
        Key(
            "discretisation",
            "string",
            "tustin_prewarp",
            'exact model: law filters by "tustin_prewarp" | "tustin"',
        ),
        Key("attitude_sample_rate", "Hz", NONE, "slower attitude path (multi-rate; half_period)"),
        Key("anti_aliasing", "table", NONE, "array of tables [[controller.anti_aliasing]]"),
        Key("mixing", "1", NONE, "(2·n_gimballed × n_axes) axis → engine map (none: geometry)"),
        Key("pitch", "table", NONE, "gains, also yaw and roll"),
        Key("yaw", "table", NONE, "gains"),
        Key("roll", "table", NONE, "gains"),
        Key("filters", "table", NONE, "array of tables [[controller.filters]]"),
        Key("schedule", "table", NONE, "gain schedule"),
    ),
    "controller.pitch": _gains(),
    "controller.yaw": _gains(),
    "controller.roll": _gains(),
    "controller.filters[]": (
        Key(
            "kind",
            "string",
            doc='"lowpass2" | "butterworth" | "notch" | "leadlag" | "tf" | "discrete"',
        ),
        Key("path", "string", "command", '"rate" | "attitude" | "accel" | "command"'),
        Key("name", "string", "", "label"),
        Key("omega", "rad/s", NONE, "lowpass2, butterworth, notch (required there)"),
        Key("zeta", "1", NONE, "lowpass2 (required there)"),
        Key("order", "1", NONE, "butterworth (required there)"),
        Key("zeta_num", "1", NONE, "notch (required there)"),
        Key("zeta_den", "1", NONE, "notch (required there)"),
        Key("omega_zero", "rad/s", NONE, "leadlag (required there)"),
        Key("omega_pole", "rad/s", NONE, "leadlag (required there)"),
        Key(
            "num",
            "1",
            NONE,
            "tf: coefficients in s, highest power first; discrete: in z at sample_rate (required)",
        ),
        Key("den", "1", NONE, "tf (required there)"),
    ),
    "controller.schedule": (
        Key("times", "s", doc="at least two, increasing"),
        Key("interpolation", "string", "linear", '"linear" | "pchip"'),
        Key(
            "pitch", "table", NONE, "arrays of gains (kp, kd, ki, ka, kv, kpos, kvel), one per time"
        ),
        Key("yaw", "table", NONE, "as pitch"),
        Key("roll", "table", NONE, "as pitch"),
    ),
    "criteria": (
        Key("rigid_gain_margin_db", "dB", 6.0, "rigid-body gain margin"),
        Key("aero_gain_margin_db", "dB", 6.0, "aero gain-reduction margin"),
        Key("phase_margin_deg", "deg", 30.0, "rigid-body phase margin"),
        Key("flex_gain_margin_db", "dB", 6.0, "gain-stabilised modes peak ≤ −this"),
        Key("flex_phase_margin_deg", "deg", 30.0, "phase-stabilised modes"),
        Key("slosh_gain_margin_db", "dB", 6.0, ""),
        Key("slosh_phase_margin_deg", "deg", 30.0, ""),
        Key("delay_margin_s", "s", 0.0, ""),
        Key("disk_margin_db", "dB", 0.0, ""),
        Key("dispersed_gain_margin_db", "dB", 3.0, ""),
        Key("dispersed_phase_margin_deg", "deg", 20.0, ""),
        Key(
            "bending_frequency_uncertainty",
            "1",
            0.0,
            "relative; each bending mode judged at its worst case over ±this of its frequency",
        ),
        Key("slosh_frequency_uncertainty", "1", 0.0, "relative, as for bending"),
        Key(
            "min_crossover",
            "table",
            NONE,
            "array of tables [[criteria.min_crossover]]: lowest rigid crossover per phase",
        ),
        Key("time_domain", "table", NONE, "limits of the wind/gust simulation"),
    ),
    "criteria.min_crossover[]": (
        Key("start", "s", doc="phase start (flight time, included)"),
        Key("end", "s", doc="phase end (included; ≥ start)"),
        Key("omega", "rad/s", doc="lowest acceptable rigid gain crossover; judged by design"),
        Key("label", "string", "", "name of the phase"),
    ),
    "criteria.time_domain": (
        Key("qbar_alpha", "P", NONE, "peak |q̄·α| (P·rad)"),
        Key("drift_rate", "L/s", NONE, "peak lateral drift velocity"),
        Key("drift", "L", NONE, "peak lateral drift displacement"),
        Key("gimbal_angle", "rad", NONE, "peak gimbal angle"),
        Key("gimbal_rate", "rad/s", NONE, "peak gimbal rate"),
    ),
    "slices[]": (
        Key("t", "s", doc="flight time"),
        Key("label", "string", "", "name of the slice"),
        Key("mach", "1"),
        Key("qbar", "P", doc="dynamic pressure"),
        Key("velocity", "L/s", doc="airspeed (> 0 where q̄ > 0)"),
        Key("drag", "F", 0.0, "axial aerodynamic force (physical form)"),
        Key(
            "thrust",
            "F",
            Derived("coefficient form: T_c shared by the steering engines"),
            "table engine → thrust (physical form: required); absent engines do not fire",
        ),
        Key("mass", "table", Derived("from [slices.coefficients]"), "physical form: required"),
        Key("aero", "table", Derived("from [slices.coefficients]"), "physical form: required"),
        Key("coefficients", "table", NONE, "coefficient form (instead of mass, aero, thrust)"),
        Key("slosh", "table", NONE, "[slices.slosh.<tank>] per tank present"),
        Key("modes", "table", Derived("no bending modes (rigid only)"), "mode data"),
    ),
    "slices[].mass": (
        Key("mass", "M", doc="whole vehicle"),
        Key("cg", "L", doc="[x, y, z], file frame"),
        Key(
            "inertia",
            "I",
            Derived("planar: from inertia_pitch, inertia_yaw"),
            "3×3 tensor about the c.g. (off-diagonals −∫xy dm); or inertia_pitch",
        ),
        Key("inertia_pitch", "I", NONE, "planar-only: I_yy (no roll / three-axis analysis)"),
        Key("inertia_yaw", "I", Derived("inertia_pitch", "inertia_pitch"), "planar-only: I_zz"),
    ),
    "slices[].aero": (
        Key("x_cp", "L", doc="centre-of-pressure station (file frame)"),
        Key("n_alpha", "F/rad", Derived("q̄·S·C_Nα"), "N_α directly, or cn_alpha + ref_area"),
        Key("n_beta", "F/rad", Derived("n_alpha", "n_alpha"), "yaw side-force slope"),
        Key("cn_alpha", "1/rad", NONE, "C_Nα (with ref_area)"),
        Key("ref_area", "L²", NONE, "S (with cn_alpha)"),
        Key("cn_beta", "1/rad", Derived("cn_alpha", "cn_alpha"), "yaw C_Nβ"),
    ),
    "slices[].coefficients": (
        Key("mass", "M", doc="whole-vehicle mass m (scales the forces)"),
        Key("mu_alpha", "1/s²", doc="μ_α = N_α·l_α/I (> 0 unstable)"),
        Key("mu_c", "1/s²", doc="μ_c = T_c·l_c/I"),
        Key("z_alpha", "L/s²", doc="N_α/m, per rad"),
        Key("z_c", "L/s²", doc="T_c/m, per rad (control thrust)"),
        Key("a_x", "L/s²", doc="(F − D)/m (total thrust less drag)"),
        Key("l_c", "L", doc="gimbal aft of the c.g. (> 0)"),
        Key("modes", "table", NONE, "array of tables [[slices.coefficients.modes]]"),
    ),
    "slices[].coefficients.modes[]": (
        Key("label", "string", doc="mode name (planes get .pitch / .yaw)"),
        Key("omega", "rad/s", Derived("from frequency_hz"), "ω_i (or frequency_hz)"),
        Key("frequency_hz", "Hz", NONE, "ω_i/2π (or omega)"),
        Key("damping", "1", Derived("fem.default_damping"), "ζ_i"),
        Key("generalised_mass", "M", NONE, "M_i (or thrust_force)"),
        Key("thrust_force", "L/s²", NONE, "T_c·φ_i(x_g)/M_i per rad (or generalised_mass)"),
        Key("stations", "table", doc="station → { phi = L/L, sigma = 1/L } per unit η"),
    ),
    "slices[].coefficients.modes[].stations.*": (
        Key("phi", "1", 0.0, "planar displacement per unit modal amplitude"),
        Key("sigma", "1/L", 0.0, "planar slope dφ/dx per unit modal amplitude"),
    ),
    "slices[].slosh.*": (
        Key("mass", "M", doc="sloshing mass"),
        Key("x", "L", Derived("the tank's station"), "slosh-mass station"),
        Key("frequency_hz", "Hz", NONE, "exactly one of frequency_hz, omega, pendulum_length"),
        Key("omega", "rad/s", NONE, ""),
        Key("pendulum_length", "L", NONE, ""),
        Key("damping", "1", 0.005, "ζ_s"),
    ),
    "slices[].modes": (
        Key("file", "string", doc="relative to the vehicle file"),
        Key("format", "string", doc='"stations" | "nodes" | "punch"'),
        Key("station_nodes", "table", NONE, "nodes and punch: station → FEM node id (required)"),
        Key("generalised_mass", "M", NONE, "mode data's unit; required where the file has none"),
        Key("renormalise", "bool", False, "true: scale shapes by 1/√m_gen when m_gen ≠ 1"),
        Key("damping", "1", NONE, "override: scalar or one per mode"),
        Key("labels", "string", NONE, "mode names"),
        Key("units", "string", Derived("units.system"), "the mode data's own unit system"),
        Key("hydroelastic", "table", NONE, "tank → FEM modes that are its slosh"),
        Key("frame", "table", Derived("[frame]"), "the mode data's own frame (x, flip)"),
    ),
}
SCHEMA["slices[].modes.frame"] = SCHEMA["frame"]
# an anti-aliasing filter has a filter's keys (its path is not used) and the sensors it filters
SCHEMA["controller.anti_aliasing[]"] = (
    *SCHEMA["controller.filters[]"][:3],
    Key("sensors", "string", NONE, "sensor names it filters (none: every sensor the law reads)"),
    *SCHEMA["controller.filters[]"][3:],
)

_SCHEDULED_PARAMETER = (
    Key("times", "s", doc="flight times, strictly increasing"),
    Key("values", "SI", doc="the parameter at those times, in its own unit (rad/s or 1)"),
    Key("interpolation", "string", "linear", '"linear" | "pchip"'),
    Key("outside", "string", "hold", 'outside the times: "hold" | "error"'),
)
# a filter parameter given as a table is scheduled over flight time (rocketlin design writes
# these for filters that follow a bending mode): omega = { times = [...], values = [...] }
for _param in ("omega", "zeta", "zeta_num", "zeta_den", "omega_zero", "omega_pole"):
    SCHEMA[f"controller.filters[].{_param}"] = _SCHEDULED_PARAMETER


def table_keys(path: str) -> dict[str, Key] | None:
    """The keys of the table at schema path ``path`` (None when it has no entry)."""
    keys = SCHEMA.get(path)
    return None if keys is None else {k.name: k for k in keys}


def _default_text(key: Key) -> str:
    if key.required:
        return "**required**"
    if isinstance(key.default, Derived):
        return f"optional ({key.default.text})"
    value = key.default
    if isinstance(value, bool):
        return f"`{str(value).lower()}`"
    if isinstance(value, str):
        return f'`"{value}"`'
    if isinstance(value, float) and value == _DEG8:
        return "`0.13962634015954636` (8°)"
    return f"`{value!r}`"


def _heading(path: str) -> str:
    if not path:
        return "(document root)"
    text = path.replace(".*", ".<name>")
    if text.endswith("[]"):
        return f"[[{text[:-2].replace('[]', '')}]]"
    return f"[{text.replace('[]', '')}]"


def render_reference() -> str:
    """The key reference of ``vehicles/README.md`` (markdown), generated from :data:`SCHEMA`."""
    lines = []
    for path, keys in SCHEMA.items():
        if path == "slices[].modes.frame":
            lines += [f"`{_heading(path)}`: the keys of `[frame]`.", ""]
            continue
        lines += [
            f"`{_heading(path)}`",
            "",
            "| key | unit | default | meaning |",
            "|---|---|---|---|",
        ]
        for k in keys:
            doc = k.doc.replace("|", "\\|")  # a literal bar inside a Markdown table cell
            lines.append(f"| `{k.name}` | {k.unit} | {_default_text(k)} | {doc} |")
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"
