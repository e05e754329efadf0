"""Dispersion specifications: which vehicle quantities vary, how, and how cases are sampled.

A specification is a TOML table ``[dispersions]``, either inside the vehicle file (read with
:func:`load_vehicle_with_dispersions`, which hands the rest of the file to the vehicle loader) or
in a file of its own beside it (``<vehicle>.dispersions.toml``, read with
:func:`load_dispersion_spec`). Schema (also in ``vehicles/README.md``)::

    [dispersions]
    sampling = "random"          # "random" (seeded Monte Carlo) | "lhs" (Latin hypercube) | "corners"
    seed = 2024                  # integer ≥ 0: the same seed gives the same cases
    cases = 1000                 # default number of cases (random, lhs); overridable per run
    criteria = "dispersed"       # judge margins against the dispersed or the nominal criteria
    units = "SI"                 # unit system of offsets with a length or mass dimension ("SI" |
                                 # "in-slinch-s" | "ft-slug-s"); default when read with its
                                 # vehicle: the vehicle file's units.system
    corners = ["bend", "thrust"] # sampling = "corners": the parameters whose extremes combine
    corner_sigma = 3.0           # extremes of a normal distribution for corners: mean ∓ k·std

    [[dispersions.parameters]]
    name = "bend"                # optional, unique (default: the target, numbered if repeated)
    target = "mode.frequency"    # see the table below
    modes = ["bend*.pitch"]      # selectors of the target (shell wildcards; default all)
    shared = false               # one draw for all selected items (true) or one each (false)
    apply = "scale"              # "scale" (q·x) | "offset" (q + x, x in `units`)
    distribution = "uniform"     # "uniform": low, high | "normal": mean, std |
    low = 0.9                    # "truncnormal": mean, std, low, high |
    high = 1.1                   # "discrete": values, weights (optional, sum to 1)

Targets (selectors in brackets; offsets in the unit shown, SI names):

===================== ================= =========================================== ============
target                selectors         quantity                                     must stay
===================== ================= =========================================== ============
mode.frequency        modes             ω_i, rad/s                                   > 0
mode.damping          modes             ζ_i                                          ≥ 0
mode.shape            modes             whole shape (scale only)
sensor.slope          sensors, modes    shape rotations at the sensor (scale only)
sensor.displacement   sensors, modes    shape translations at the sensor (scale)
aero.n_alpha          —                 N_α (with N_β, C_Nα): μ_α ∝ N_α, N/rad
aero.x_cp             —                 c.p. station, m, positive forward (offset)
thrust                engines           thrust per engine, N                         ≥ 0
mass.mass             —                 whole-vehicle mass, kg                       > 0
mass.cg_x             —                 c.g. station, m, positive forward (offset)
mass.inertia          —                 inertia tensor (scale only)                  > 0
slosh.frequency       tanks             ω_s, rad/s (at the dispersed a_x)            > 0
slosh.damping         tanks             ζ_s                                          ≥ 0
slosh.mass            tanks             m_s, kg                                      > 0
actuator.bandwidth    —                 ω_a, rad/s                                   > 0
actuator.damping      —                 ζ_a                                          > 0
delay                 —                 transport delay, s                           ≥ 0
===================== ================= =========================================== ============

Validation happens before any case is run (:meth:`DispersionSpec.check`): unknown keys, targets
and selector names, bad distribution parameters (std ≤ 0, low ≥ high, weights), operations a
target does not allow, and every bound: the quantity of each selected item of each analysed slice
is evaluated at both ends of the distribution's ``check_range`` (its support, or mean ± 6·std for
a normal) and must respect the bound of the table; the error names the key, the slice and the
item. Each parameter is checked on its own against the nominal value.
"""

from __future__ import annotations

import hashlib
import json
import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from fnmatch import fnmatchcase
from pathlib import Path
from typing import Any, Literal

from .._frozen import frozen_mapping, value_object
from ..units import DIMENSIONS, UNIT_SYSTEMS
from ..vehicle import vehicle_from_dict
from ..vehicle.model import TimeSlice, Vehicle
from ._errors import DispersionSpecError
from .apply import nominal_quantity
from .distributions import Discrete, Distribution, Normal, TruncatedNormal, Uniform
from .targets import TARGETS, selector_universe, target_items

__all__ = [
    "Parameter",
    "DispersionSpec",
    "spec_from_dict",
    "load_dispersion_spec",
    "load_vehicle_with_dispersions",
    "find_dispersion_spec",
]

Sampling = Literal["random", "lhs", "corners"]
_SAMPLINGS = ("random", "lhs", "corners")
_SPEC_KEYS = {
    "sampling",
    "seed",
    "cases",
    "criteria",
    "units",
    "corners",
    "corner_sigma",
    "parameters",
}
_PARAM_KEYS = {"name", "target", "apply", "shared", "distribution"}
_DIST_KEYS = {
    "uniform": ("low", "high"),
    "normal": ("mean", "std"),
    "truncnormal": ("mean", "std", "low", "high"),
    "discrete": ("values", "weights"),
}
_MAX_CORNER_PARAMETERS = 16
_SI_UNIT = {"frequency": "rad/s", "time": "s", "dimensionless": "1"}


@value_object
@dataclass(frozen=True)
class Parameter:
    """One dispersed quantity.

    Attributes
    ----------
    name : str
        Unique name (used in column names of the results).
    target : str
        A key of :data:`rocketlin.dispersions.targets.TARGETS`.
    distribution : Uniform, Normal, TruncatedNormal or Discrete
        Of the drawn value: a factor (``scale``) or an offset in the specification's units.
    apply : {"scale", "offset"}
    select : Mapping[str, tuple of str]
        Selector → name patterns (missing selectors match all items).
    shared : bool
        One draw for all selected items.
    offset_factor : float
        SI value of one offset unit (1 for ``scale`` and dimensionless offsets).
    """

    name: str
    target: str
    distribution: Distribution
    apply: Literal["scale", "offset"] = "scale"
    select: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    shared: bool = False
    offset_factor: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "select", frozen_mapping({k: tuple(v) for k, v in self.select.items()})
        )

    def to_dict(self) -> dict[str, Any]:
        """Plain data as in the specification file (offsets in the file's units)."""
        out: dict[str, Any] = {"name": self.name, "target": self.target, "apply": self.apply}
        out.update({k: list(v) for k, v in self.select.items()})
        out["shared"] = self.shared
        out.update(self.distribution.to_dict())
        return out


@value_object
@dataclass(frozen=True)
class DispersionSpec:
    """A validated dispersion specification (module docstring).

    Attributes
    ----------
    parameters : tuple of Parameter
    sampling : {"random", "lhs", "corners"}
    seed : int
    cases : int
        Default number of cases for random and Latin-hypercube sampling.
    criteria : {"dispersed", "nominal"}
    units : str or None
        Unit system of dimensional offsets.
    corners : tuple of str
        Parameter names combined at their extremes (``sampling = "corners"``).
    corner_sigma : float
        Normal-distribution extremes for corners, a number of standard deviations.
    source : str
        Where the specification came from (for messages).
    """

    parameters: tuple[Parameter, ...]
    sampling: Sampling = "random"
    seed: int = 0
    cases: int = 100
    criteria: Literal["dispersed", "nominal"] = "dispersed"
    units: str | None = None
    corners: tuple[str, ...] = ()
    corner_sigma: float = 3.0
    source: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "parameters", tuple(self.parameters))
        object.__setattr__(self, "corners", tuple(self.corners))
        where = f"{self.source or '<spec>'}: dispersions"
        if self.sampling not in _SAMPLINGS:
            raise DispersionSpecError(
                f"{where}.sampling: expected one of {_SAMPLINGS}; got {self.sampling!r}"
            )
        if not (isinstance(self.seed, int) and not isinstance(self.seed, bool) and self.seed >= 0):
            raise DispersionSpecError(f"{where}.seed: expected an integer ≥ 0; got {self.seed!r}")
        if not (
            isinstance(self.cases, int) and not isinstance(self.cases, bool) and self.cases >= 1
        ):
            raise DispersionSpecError(f"{where}.cases: expected an integer ≥ 1; got {self.cases!r}")
        if self.criteria not in ("dispersed", "nominal"):
            raise DispersionSpecError(
                f"{where}.criteria: expected 'dispersed' or 'nominal'; got {self.criteria!r}"
            )
        if self.units is not None and self.units not in UNIT_SYSTEMS:
            raise DispersionSpecError(
                f"{where}.units: unknown unit system {self.units!r}; expected one of {sorted(UNIT_SYSTEMS)}"
            )
        if not (isinstance(self.corner_sigma, int | float) and self.corner_sigma > 0):
            raise DispersionSpecError(
                f"{where}.corner_sigma: expected a number of standard deviations > 0; got {self.corner_sigma!r}"
            )
        names = [p.name for p in self.parameters]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise DispersionSpecError(f"{where}.parameters: names must be unique; repeated {dup}")
        unknown = [c for c in self.corners if c not in names]
        if unknown:
            raise DispersionSpecError(
                f"{where}.corners: unknown parameter(s) {unknown}; parameters are {names}"
            )
        if self.sampling == "corners":
            if not self.corners:
                raise DispersionSpecError(
                    f"{where}.corners: sampling = 'corners' needs the list of parameters to combine"
                )
            if len(self.corners) > _MAX_CORNER_PARAMETERS:
                raise DispersionSpecError(
                    f"{where}.corners: at most {_MAX_CORNER_PARAMETERS} parameters "
                    f"(2^{_MAX_CORNER_PARAMETERS} cases); got {len(self.corners)}"
                )

    # ----------------------------------------------------------------- derived
    @property
    def corner_count(self) -> int:
        """2^k, the number of corner cases."""
        return 2 ** len(self.corners)

    def case_count(self, cases: int | None = None) -> int:
        """Cases of a run: 2^k for corners, else ``cases`` or the default."""
        if self.sampling == "corners":
            return self.corner_count
        return self.cases if cases is None else int(cases)

    def with_options(
        self,
        *,
        sampling: Sampling | None = None,
        seed: int | None = None,
        cases: int | None = None,
        corners: Iterable[str] | None = None,
    ) -> DispersionSpec:
        """A copy with other sampling settings (validated again)."""
        return replace(
            self,
            sampling=self.sampling if sampling is None else sampling,
            seed=self.seed if seed is None else seed,
            cases=self.cases if cases is None else cases,
            corners=self.corners if corners is None else tuple(corners),
        )

    def to_dict(self) -> dict[str, Any]:
        """Plain data as in the specification file."""
        return {
            "sampling": self.sampling,
            "seed": self.seed,
            "cases": self.cases,
            "criteria": self.criteria,
            "units": self.units,
            "corners": list(self.corners),
            "corner_sigma": self.corner_sigma,
            "parameters": [p.to_dict() for p in self.parameters],
        }

    def fingerprint(self) -> str:
        """SHA-256 of the specification's content without the default case count."""
        data = self.to_dict()
        data.pop("cases")
        text = json.dumps(data, sort_keys=True, allow_nan=True)
        return hashlib.sha256(text.encode()).hexdigest()

    # ----------------------------------------------------------------- validation
    def check(self, vehicle: Vehicle, slices: Iterable[TimeSlice] | None = None) -> None:
        """Check selectors and bounds against ``vehicle`` at ``slices`` (default: all).

        Raises
        ------
        DispersionSpecError
            Naming the parameter key, the slice and the item.
        """
        slices = tuple(vehicle.slices if slices is None else slices)
        for k, p in enumerate(self.parameters):
            tag = p.name if p.name == p.target else f"{p.name}: {p.target}"
            where = f"{self.source or '<spec>'}: dispersions.parameters[{k}] ({tag})"
            target = TARGETS[p.target]
            for sel, patterns in p.select.items():
                known = set()
                for ts in vehicle.slices:
                    known.update(selector_universe(sel, vehicle, ts))
                if sel == "tanks":
                    known.update(t.name for t in vehicle.tanks)
                if sel == "engines":
                    known.update(e.name for e in vehicle.engines)
                for pat in patterns:
                    if not any(_match(n, pat) for n in known):
                        raise DispersionSpecError(
                            f"{where}: {sel} = {pat!r} matches no {sel[:-1]} of vehicle "
                            f"{vehicle.name!r}; have {sorted(known)}"
                        )
            lo, hi = p.distribution.check_range
            how = "factor"
            if p.apply == "offset":
                dim = DIMENSIONS[target.dimension]
                system = UNIT_SYSTEMS[self.units or "SI"]
                how = f"offset in {system.unit_name(dim) if (dim.length or dim.mass) else _SI_UNIT[target.dimension]}"
            for ts in slices:
                for item in target_items(target, p.select, vehicle, ts):
                    q = nominal_quantity(p, vehicle, ts, item)
                    ends = (lo, hi) if q is None else (
                        (q * lo, q * hi) if p.apply == "scale"
                        else (q + lo * p.offset_factor, q + hi * p.offset_factor)
                    )  # fmt: skip
                    for end, x in zip(ends, (lo, hi), strict=True):
                        if not target.admits(end):
                            what = f"item {':'.join(item)!r}" if item else "the quantity"
                            raise DispersionSpecError(
                                f"{where}: at slice {ts.name!r} the drawn value {x:g} "
                                f"({how}) makes {what} — {target.quantity} — equal to "
                                f"{end:.6g}; it must stay {target.bound_text}"
                            )


def _match(name: str, pattern: str) -> bool:
    return fnmatchcase(name, pattern)


# --------------------------------------------------------------------- parsing
def _distribution(table: Mapping[str, Any], base: str, tag: str) -> Distribution:
    kind = table.get("distribution")
    if kind not in _DIST_KEYS:
        raise DispersionSpecError(
            f"{base}.distribution{tag}: expected one of {sorted(_DIST_KEYS)}; got {kind!r}"
        )
    for key in _DIST_KEYS[kind]:
        if key not in table and not (kind == "discrete" and key == "weights"):
            raise DispersionSpecError(f"{base}.{key}{tag}: required by a {kind} distribution")
    for other in set().union(*_DIST_KEYS.values()) - set(_DIST_KEYS[kind]):
        if other in table:
            raise DispersionSpecError(
                f"{base}.{other}{tag}: not a parameter of a {kind} distribution "
                f"(it takes {list(_DIST_KEYS[kind])})"
            )
    args = {k: table[k] for k in _DIST_KEYS[kind] if k in table}
    cls = {
        "uniform": Uniform,
        "normal": Normal,
        "truncnormal": TruncatedNormal,
        "discrete": Discrete,
    }
    return cls[kind](**args, where=f"{base}{tag}")


def _parameter(table: Any, k: int, units: str | None, source: str, taken: list[str]) -> Parameter:
    base = f"{source}: dispersions.parameters[{k}]"
    if not isinstance(table, Mapping):
        raise DispersionSpecError(f"{base}: expected a table; got {table!r}")
    tname = table.get("target")
    if tname not in TARGETS:
        raise DispersionSpecError(
            f"{base}.target: unknown parameter {tname!r}; known targets: {sorted(TARGETS)}"
        )
    target = TARGETS[tname]
    allowed = _PARAM_KEYS | set(target.selectors) | set().union(*_DIST_KEYS.values())
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise DispersionSpecError(
            f"{base}: unknown key(s) {unknown} for target {tname!r}; allowed: "
            f"{sorted(_PARAM_KEYS | set(target.selectors))} and the distribution's parameters"
        )
    name = table.get("name")
    if name is None:
        name = tname if tname not in taken else f"{tname}#{k}"
    if not isinstance(name, str) or not name or any(c in name for c in "[]:"):
        raise DispersionSpecError(
            f"{base}.name: expected a non-empty string without '[', ']' or ':'; got {name!r}"
        )
    tag = f" ({name})"
    apply = table.get("apply", target.applies[0])
    if apply not in target.applies:
        raise DispersionSpecError(
            f"{base}.apply{tag}: target {tname!r} allows {list(target.applies)}; got {apply!r}"
        )
    shared = table.get("shared", False)
    if not isinstance(shared, bool):
        raise DispersionSpecError(f"{base}.shared{tag}: expected true or false; got {shared!r}")
    select: dict[str, tuple[str, ...]] = {}
    for sel in target.selectors:
        if sel in table:
            v = table[sel]
            v = [v] if isinstance(v, str) else v
            if not (isinstance(v, list) and v and all(isinstance(x, str) and x for x in v)):
                raise DispersionSpecError(
                    f"{base}.{sel}{tag}: expected a name pattern or a non-empty list of them; got {table[sel]!r}"
                )
            select[sel] = tuple(v)
    factor = 1.0
    if apply == "offset":
        dim = DIMENSIONS[target.dimension]
        if dim.length or dim.mass:
            if units is None:
                raise DispersionSpecError(
                    f"{base}{tag}: an offset of {target.quantity} needs dispersions.units (the unit "
                    "system of the offset; read with its vehicle it defaults to the vehicle file's)"
                )
            factor = UNIT_SYSTEMS[units].factor(dim)
    return Parameter(
        name=name,
        target=tname,
        distribution=_distribution(table, base, tag),
        apply=apply,
        select=select,
        shared=shared,
        offset_factor=factor,
    )


def spec_from_dict(
    table: Any, *, source: str = "<spec>", default_units: str | None = None
) -> DispersionSpec:
    """Build a :class:`DispersionSpec` from the parsed ``[dispersions]`` table.

    Parameters
    ----------
    table : Mapping
        The ``dispersions`` table (not the whole document).
    source : str
        File name for messages.
    default_units : str, optional
        Unit system of offsets when the table has no ``units`` key (the vehicle file's).

    Raises
    ------
    DispersionSpecError
        Naming the key path of anything malformed.
    """
    if not isinstance(table, Mapping):
        raise DispersionSpecError(f"{source}: dispersions: expected a table; got {table!r}")
    unknown = sorted(set(table) - _SPEC_KEYS)
    if unknown:
        raise DispersionSpecError(
            f"{source}: dispersions: unknown key(s) {unknown}; allowed: {sorted(_SPEC_KEYS)}"
        )
    units = table.get("units", default_units)
    if units is not None and units not in UNIT_SYSTEMS:
        raise DispersionSpecError(
            f"{source}: dispersions.units: unknown unit system {units!r}; expected one of {sorted(UNIT_SYSTEMS)}"
        )
    params = table.get("parameters")
    if not isinstance(params, list) or not params:
        raise DispersionSpecError(
            f"{source}: dispersions.parameters: expected a non-empty array of tables "
            "([[dispersions.parameters]])"
        )
    parsed: list[Parameter] = []
    for k, p in enumerate(params):
        parsed.append(_parameter(p, k, units, source, [q.target for q in parsed]))
    corners = table.get("corners", [])
    if isinstance(corners, str):
        corners = [corners]
    return DispersionSpec(
        parameters=tuple(parsed),
        sampling=table.get("sampling", "random"),
        seed=table.get("seed", 0),
        cases=table.get("cases", 100),
        criteria=table.get("criteria", "dispersed"),
        units=units,
        corners=tuple(corners),
        corner_sigma=table.get("corner_sigma", 3.0),
        source=source,
    )


def _read_toml(path: Path) -> dict[str, Any]:
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise DispersionSpecError(f"{path}: cannot read the file ({exc.strerror or exc})") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DispersionSpecError(f"{path}: not valid TOML: {exc}") from None


def load_dispersion_spec(path: str | Path, *, default_units: str | None = None) -> DispersionSpec:
    """Read a specification file: a ``[dispersions]`` table (a vehicle file holding one works too).

    Parameters
    ----------
    path : str or Path
        The specification (or vehicle) TOML file.
    default_units : str or None
        Unit system of dimensional offsets when the file names none (a
        :data:`rocketlin.units.UNIT_SYSTEMS` key).

    Returns
    -------
    DispersionSpec
        The validated specification.
    """
    path = Path(path)
    doc = _read_toml(path)
    if "dispersions" not in doc:
        raise DispersionSpecError(f"{path}: no [dispersions] table")
    if default_units is None and isinstance(doc.get("units"), Mapping):
        default_units = doc["units"].get("system")
    return spec_from_dict(doc["dispersions"], source=str(path), default_units=default_units)


def find_dispersion_spec(vehicle_path: str | Path) -> Path | None:
    """``<stem>.dispersions.toml`` beside the vehicle file, if it exists.

    Parameters
    ----------
    vehicle_path : str or Path
        The vehicle file.

    Returns
    -------
    Path or None
        The specification file, or None when there is none.
    """
    p = Path(vehicle_path)
    candidate = p.with_name(f"{p.stem}.dispersions.toml")
    return candidate if candidate.is_file() else None


def load_vehicle_with_dispersions(
    path: str | Path, *, spec_path: str | Path | None = None
) -> tuple[Vehicle, DispersionSpec | None]:
    """Load a vehicle file and its dispersion specification.

    The specification is, in order: ``spec_path`` when given, the vehicle file's own
    ``[dispersions]`` table, or ``<stem>.dispersions.toml`` beside the vehicle file; None when
    there is none. Offsets default to the vehicle file's unit system.

    Parameters
    ----------
    path : str or Path
        The vehicle TOML file.
    spec_path : str or Path or None
        An explicit specification file.

    Returns
    -------
    tuple of (Vehicle, DispersionSpec or None)
        The vehicle and its specification.
    """
    path = Path(path)
    doc = _read_toml(path)
    table = doc.pop("dispersions", None)
    vehicle = vehicle_from_dict(doc, source=str(path), base_dir=path.parent)
    if spec_path is not None:
        return vehicle, load_dispersion_spec(spec_path, default_units=vehicle.units)
    if table is not None:
        return vehicle, spec_from_dict(table, source=str(path), default_units=vehicle.units)
    beside = find_dispersion_spec(path)
    if beside is not None:
        return vehicle, load_dispersion_spec(beside, default_units=vehicle.units)
    return vehicle, None
