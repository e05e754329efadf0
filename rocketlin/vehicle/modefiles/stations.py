"""The ``stations`` mode-file format: a TOML file of mode shapes at named stations.

Schema (unknown keys are errors)::

    description = "..."            # optional, free text
    [modes]
    frequency_hz = [..]            # n_modes, Hz   (or `omega` in rad/s; exactly one of the two)
    damping = [..]                 # optional: n_modes values (or one number), fraction of critical
    generalised_mass = [..]        # required: n_modes values (or one number), file mass unit
    labels = ["bend1", ...]        # optional: n_modes distinct names
    [stations.<name>]              # one table per station (quote dotted names: [stations."a.b"])
    tx = [..]  ty = [..]  tz = [..]  # translation per unit modal coordinate, n_modes values each
    rx = [..]  ry = [..]  rz = [..]  # rotation, rad per file length unit per unit modal coordinate

Missing DOF keys of a station are zero; a station needs at least one. Units and axes are those
the vehicle file declares for the mode file. For modes mass normalised in the file's units
(``generalised_mass = 1``) translations are in 1/√(mass unit) and rotations in
rad/(length unit·√(mass unit)), the units of NASTRAN's T1–T3 and R1–R3 under ``NORM=MASS``
(derivation in :mod:`rocketlin.vehicle.modefiles.convert`).
"""

from __future__ import annotations

import math
import os
import tomllib
from pathlib import Path
from typing import Literal

import numpy as np
import tomli_w

from ...errors import ModeDataError
from ...frames import BODY_FRAME, Frame
from ...units import UnitSystem
from ..model import DOF_NAMES, ModeSet
from ._io import read_bytes, source_name, write_bytes
from .convert import shapes_from_body_si
from .raw import RawModeData

__all__ = ["read_station_modes", "write_station_modes"]

_TOP_KEYS = ("description", "modes", "stations")
_MODE_KEYS = ("frequency_hz", "omega", "damping", "generalised_mass", "labels")


def read_station_modes(path: str | os.PathLike) -> RawModeData:
    """Read a ``stations`` mode file (TOML, schema in the module docstring).

    Parameters
    ----------
    path : str or PathLike

    Returns
    -------
    RawModeData
        ``points`` are the station names in file order; file units and frame.

    Raises
    ------
    ModeDataError
        Missing file, invalid TOML, unknown or missing keys, wrong lengths or types.
    """
    source = source_name(path)
    text = read_bytes(path, "station mode")
    try:
        doc = tomllib.loads(text.decode("utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise ModeDataError(f"{source}: not a valid TOML file: {exc}") from None
    _check_keys(source, doc, _TOP_KEYS, "")
    modes = _table(source, doc, "modes")
    _check_keys(source, modes, _MODE_KEYS, "modes.")

    given = [k for k in ("frequency_hz", "omega") if k in modes]
    if len(given) != 1:
        raise ModeDataError(
            f"{source}: [modes] needs exactly one of frequency_hz (Hz) or omega (rad/s), shape"
            f" (n_modes,); got {given or 'neither'}"
        )
    fkey = given[0]
    unit = "Hz" if fkey == "frequency_hz" else "rad/s"
    freq = _numbers(source, modes[fkey], f"modes.{fkey}", unit, None)
    n = freq.shape[0]
    # n == 0 is a rigid-only delivery: no generalised masses or stations are needed
    omega = 2.0 * math.pi * freq if fkey == "frequency_hz" else freq

    if "generalised_mass" not in modes and n > 0:
        raise ModeDataError(
            f"{source}: modes.generalised_mass is required (file mass unit, {n} values or one"
            " number; 1 for mass-normalised modes); it is never assumed"
        )
    mgen = _numbers(
        source,
        modes.get("generalised_mass", []),
        "modes.generalised_mass",
        "file mass unit",
        n,
        scalar=True,
    )
    damping = None
    if "damping" in modes:
        damping = _numbers(
            source, modes["damping"], "modes.damping", "fraction of critical", n, scalar=True
        )
    labels = None
    if "labels" in modes:
        labels = modes["labels"]
        if (
            not isinstance(labels, list)
            or len(labels) != n
            or not all(isinstance(s, str) and s for s in labels)
            or len(set(labels)) != n
        ):
            raise ModeDataError(
                f"{source}: modes.labels must be {n} distinct non-empty strings; got {labels!r}"
            )

    stations = _table(source, doc, "stations") if (n > 0 or "stations" in doc) else {}
    if not stations and n > 0:
        raise ModeDataError(
            f"{source}: [stations] is empty; need at least one [stations.<name>] table"
        )
    names = list(stations)
    shapes = np.zeros((len(names), 6, n))
    for i, name in enumerate(names):
        tab = stations[name]
        where = f"stations.{_key(name)}"
        if not isinstance(tab, dict):
            raise ModeDataError(
                f"{source}: {where} must be a table of {list(DOF_NAMES)} arrays; got {tab!r}"
            )
        _check_keys(source, tab, DOF_NAMES, f"{where}.")
        if not tab:
            raise ModeDataError(f"{source}: {where} has none of the keys {list(DOF_NAMES)}")
        for d, dof in enumerate(DOF_NAMES):
            if dof in tab:
                u = (
                    "translation per unit modal coordinate"
                    if d < 3
                    else "rad per length unit per unit modal coordinate"
                )
                shapes[i, d] = _numbers(source, tab[dof], f"{where}.{dof}", u, n)
    return RawModeData(
        frequencies=omega,
        generalised_mass=mgen,
        damping=damping,
        labels=None if labels is None else tuple(labels),
        points=tuple(names),
        shapes=shapes,
        source=source,
        format="stations",
        keys={"frequencies": f"modes.{fkey}"},
    )


def write_station_modes(
    path: str | os.PathLike,
    modes: ModeSet,
    *,
    units: UnitSystem,
    frame: Frame = BODY_FRAME,
    generalised_mass: float | np.ndarray | None = None,
    frequency_key: Literal["frequency_hz", "omega"] = "frequency_hz",
    description: str | None = None,
) -> Path:
    """Write a :class:`ModeSet` (body frame, SI) as a ``stations`` mode file.

    Parameters
    ----------
    path : str or PathLike
    modes : ModeSet
        Mass-normalised SI shapes at its stations.
    units : UnitSystem
        Units to write in.
    frame : Frame
        Axes to write in (default: body frame, x forward).
    generalised_mass : float or ndarray of shape (n_modes,), optional
        Generalised mass of the written shapes in ``units`` (default 1: mass normalised in
        the file's units); reading back needs ``renormalise=True`` when it is not 1.
    frequency_key : {"frequency_hz", "omega"}
        Write frequencies in Hz (default) or rad/s.
    description : str, optional

    Returns
    -------
    Path
    """
    n = modes.count
    mgen = _write_mass(path, generalised_mass, n)
    if frequency_key not in ("frequency_hz", "omega"):
        raise ModeDataError(
            f"{source_name(path)}: frequency_key must be 'frequency_hz' or 'omega';"
            f" got {frequency_key!r}"
        )
    shapes = shapes_from_body_si(modes.shapes, units=units, frame=frame, generalised_mass=mgen)
    freq = (
        modes.frequencies / (2.0 * math.pi)
        if frequency_key == "frequency_hz"
        else modes.frequencies
    )
    doc: dict = {}
    if description:
        doc["description"] = str(description)
    doc["modes"] = {
        frequency_key: freq.tolist(),
        "damping": modes.damping.tolist(),
        "generalised_mass": mgen.tolist(),
        "labels": list(modes.labels),
    }
    stations: dict = {}
    for i, name in enumerate(modes.stations):
        tab = {
            dof: shapes[i, d].tolist()
            for d, dof in enumerate(DOF_NAMES)
            if np.any(shapes[i, d] != 0)
        }
        stations[name] = tab or {"tx": shapes[i, 0].tolist()}
    doc["stations"] = stations
    return write_bytes(path, tomli_w.dumps(doc).encode("utf-8"), "station mode")


def _write_mass(path, value, n: int) -> np.ndarray:
    if value is None:
        return np.ones(n)
    arr = np.array(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,) or not np.all(np.isfinite(arr) & (arr > 0)):
        raise ModeDataError(
            f"{source_name(path)}: generalised_mass must be positive, one number or shape"
            f" ({n},); got {value!r}"
        )
    return arr


def _key(name: str) -> str:
    return name if name.replace("_", "").replace("-", "").isalnum() else f'"{name}"'


def _table(source: str, doc: dict, key: str) -> dict:
    if key not in doc:
        raise ModeDataError(f"{source}: missing table [{key}]")
    tab = doc[key]
    if not isinstance(tab, dict):
        raise ModeDataError(f"{source}: {key} must be a table; got {tab!r}")
    return tab


def _check_keys(source: str, tab: dict, allowed, where: str) -> None:
    unknown = [k for k in tab if k not in allowed]
    if unknown:
        raise ModeDataError(
            f"{source}: unknown key(s) {[where + k for k in unknown]}; allowed: {list(allowed)}"
        )


def _numbers(
    source: str, value, key: str, unit: str, n: int | None, *, scalar: bool = False
) -> np.ndarray:
    """A float array of shape (n,) from a TOML list (or one number when ``scalar``)."""
    count = n if n is not None else "n_modes"
    expect = f"{'one number or ' if scalar else ''}an array of {count} numbers ({unit})"
    if scalar and _is_number(value):
        return np.full(n, float(value))
    if not isinstance(value, list) or not all(_is_number(v) for v in value):
        raise ModeDataError(f"{source}: {key} must be {expect}; got {value!r}")
    if n is not None and len(value) != n:
        raise ModeDataError(
            f"{source}: {key} must have shape (n_modes={n},) ({unit}); got {len(value)} values"
        )
    return np.array(value, dtype=float)


def _is_number(v) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)
