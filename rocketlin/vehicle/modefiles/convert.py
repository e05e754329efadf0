"""Conversion of raw mode data (file units, file frame) to a mass-normalised SI :class:`ModeSet`.

Derivation
----------
A FEM writes its equations M ẍ + K x = f with translational DOFs in the file's length unit
L_f and rotational DOFs in rad, so the translational entries of M are in the mass unit M_f and
the rotational ones in M_f·L_f². A mode shape Φ_i scaled so that its generalised mass
m_i = Φ_iᵀ M Φ_i is a *mass* (in M_f, as NASTRAN reports it) must therefore have dimensionless
translational entries (nodal displacement per unit modal amplitude q_i, q_i itself a length)
and rotational entries in rad per L_f: ``Φ_tᵀ m Φ_t`` and ``Φ_rᵀ I Φ_r`` are then both masses.
Converting to SI with λ = metres per L_f and κ = kilograms per M_f:

    Φ_t,SI = Φ_t,            Φ_r,SI = Φ_r / λ,            m_i,SI = κ·m_i,

and mass normalisation in SI (Barrows & Orr 2021, eqs. 2.2.9–2.2.16: Φᵀ M Φ = 1, modal
equations η̈ + ω² η = Φᵀ f) divides by √m_i,SI:

    φ_t = Φ_t / √(κ·m_i)        [1/√kg]
    σ   = Φ_r / (λ·√(κ·m_i))    [rad/(m·√kg)]

Frequencies are unit-system independent (seconds everywhere). For a file that is already mass
normalised in its own units (m_i = 1, NASTRAN ``NORM=MASS``) in inches and slinches
(κ = 4.4482216152605/0.0254 = 175.126835… kg):

    φ_t[1/√kg] = φ_t[1/√slinch] / √175.126835…
    σ[rad/(m·√kg)] = σ[rad/(in·√slinch)] / (0.0254·√175.126835…)

Check: these keep Φᵀ M Φ = I with the SI mass matrix (tested on a beam FEM in the suite), and
the modal receptance Σ φ_a φ_b/(ω_i² − ω²) converts like a displacement over a force, by
λ/(κ·λ) = 1/κ. The rule "φ[m/√kg] = φ[in/√slinch]·0.0254/√175.13", which treats the
translational entries as lengths, gives Φᵀ M Φ = 0.0254²·I in SI: every flex coupling would be
1/1550 of its true value (the SI case, λ = κ = 1, cannot show the difference). The book's own
statement (the modal amplitudes A_i "have units of inch·√slinch", section 2.2) agrees with the
derivation above.

Frames: the rotation ``R`` of :class:`~rocketlin.frames.Frame` (a proper rotation) applies to
translations and rotations alike, ``shape_to_body``. Generalised masses are never assumed: a
file or the vehicle file must state them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ...errors import ModeDataError
from ...frames import Frame
from ...units import UnitSystem
from ..model import DOF_NAMES, FEMBody, ModeSet
from .raw import RawModeData

__all__ = ["to_mode_set", "shapes_to_body_si", "shapes_from_body_si"]

_UNIT_MASS_RTOL = 1e-9


def shapes_to_body_si(
    shapes: np.ndarray, *, units: UnitSystem, frame: Frame, generalised_mass: np.ndarray
) -> np.ndarray:
    """Mass-normalised body-frame SI shapes from file shapes (see the module derivation).

    Parameters
    ----------
    shapes : ndarray, shape (..., 6, n_modes)
        File shapes: translations per unit modal coordinate, rotations rad per file length.
    units : UnitSystem
        The file's unit system.
    frame : Frame
        The file's axes.
    generalised_mass : ndarray, shape (n_modes,)
        m_i in the file's mass unit (positive).

    Returns
    -------
    ndarray, shape (..., 6, n_modes)
        Translations 1/√kg, rotations rad/(m·√kg), body frame.
    """
    out = np.array(shapes, dtype=float)
    out[..., 3:6, :] /= units.length_m
    out /= np.sqrt(np.asarray(generalised_mass, dtype=float) * units.mass_kg)
    return frame.shape_to_body(out)


def shapes_from_body_si(
    shapes: np.ndarray, *, units: UnitSystem, frame: Frame, generalised_mass: np.ndarray
) -> np.ndarray:
    """Inverse of :func:`shapes_to_body_si`: shapes of generalised mass ``generalised_mass``."""
    out = frame.shape_from_body(np.asarray(shapes, dtype=float))
    out *= np.sqrt(np.asarray(generalised_mass, dtype=float) * units.mass_kg)
    out[..., 3:6, :] *= units.length_m
    return out


def to_mode_set(
    raw: RawModeData,
    *,
    units: UnitSystem,
    frame: Frame,
    body: FEMBody,
    source_key: str = "",
    station_points: Mapping[str, str | int] | None = None,
    generalised_mass: float | Sequence[float] | np.ndarray | None = None,
    renormalise: bool = False,
    default_damping: float = 0.005,
    damping: float | Sequence[float] | np.ndarray | None = None,
    labels: Sequence[str] | None = None,
) -> ModeSet:
    """Convert raw mode data to a mass-normalised SI :class:`~rocketlin.vehicle.model.ModeSet`.

    Parameters
    ----------
    raw : RawModeData
        From one of the readers (file units, file frame).
    units : UnitSystem
        Unit system of the mode file (may differ from the vehicle file's).
    frame : Frame
        Axes of the mode file.
    body : FEMBody
        Which masses the FEM contains (copied into the ModeSet).
    source_key : str
        Where the mode file was named (e.g. ``"vehicle.toml: slices[2].modes"``), for messages.
    station_points : Mapping[str, str or int], optional
        Station name → point of the file: a station name of a ``stations`` file, a node id of
        a ``nodes`` or ``punch`` file. The ModeSet has these stations in this order. Default:
        every point of the file, named ``str(point)``.
    generalised_mass : float or array of shape (n_modes,), optional
        m_i in the mode file's mass unit; supplies it (punch files) or overrides the file's.
    renormalise : bool
        False (default): every m_i must be 1 (relative tolerance 1e-9), i.e. the file is mass
        normalised in its units; True: shapes are divided by √m_i.
    default_damping : float
        Damping ratio ζ (dimensionless) used when neither ``damping`` nor the file gives
        one.
    damping : float or array of shape (n_modes,), optional
        ζ_i overriding the file's.
    labels : sequence of str, optional
        Mode labels overriding the file's (default ``'mode<k>'`` with the file's mode number).

    Returns
    -------
    ModeSet
        Frequencies rad/s, shapes (n_stations, 6, n_modes) body frame: translations 1/√kg,
        rotations rad/(m·√kg).

    Raises
    ------
    ModeDataError
        Missing or non-unit generalised mass (without ``renormalise``), non-positive or
        non-finite frequencies or masses, damping outside [0, 1), non-finite shapes, or a
        station whose point is not in the file.
    """
    ctx = _Context(raw, units, source_key)
    n = raw.n_modes
    freq = raw.frequencies
    bad = ~np.isfinite(freq) | (freq <= 0)
    if bad.any():
        raise ctx.error(
            "frequencies",
            f"frequencies must be finite and > 0 rad/s, shape ({n},);"
            f" bad: {ctx.list_bad(bad, freq)}"
            " (rigid-body modes must be left out, e.g. with RawModeData.select)",
        )

    mgen = _gen_mass(ctx, generalised_mass, renormalise)
    zeta = _damping(ctx, damping, default_damping)
    names = _labels(ctx, labels)

    shapes = raw.shapes
    finite = np.isfinite(shapes)
    if not finite.all():
        p, d, m = (int(i[0]) for i in np.nonzero(~finite))
        raise ctx.error(
            "shapes",
            f"shapes must be finite; {shapes[p, d, m]} at point {raw.points[p]!r}, DOF"
            f" {DOF_NAMES[d]}, mode {raw.mode_ids[m]} (translations per unit modal coordinate,"
            f" rotations rad/{units.length_unit}; array (n_points={len(raw.points)}, 6,"
            f" n_modes={n}))",
        )
    stations, rows = _resolve_stations(ctx, station_points)
    si = shapes_to_body_si(shapes[rows], units=units, frame=frame, generalised_mass=mgen)
    return ModeSet(
        frequencies=freq,
        damping=zeta,
        stations=stations,
        shapes=si,
        labels=names,
        body=body,
        source=raw.source,
    )


class _Context:
    """Message helper: names the vehicle-file key, the mode file and the file's keys."""

    def __init__(self, raw: RawModeData, units: UnitSystem, source_key: str) -> None:
        self.raw = raw
        self.units = units
        self.prefix = f"{source_key}: " if source_key else ""

    def error(self, quantity: str, message: str) -> ModeDataError:
        key = self.raw.keys.get(quantity, quantity)
        return ModeDataError(f"{self.prefix}mode file {self.raw.source} [{key}]: {message}")

    def list_bad(self, mask: np.ndarray, values: np.ndarray) -> str:
        return ", ".join(
            f"mode {self.raw.mode_ids[i]} = {values[i]:g}" for i in np.flatnonzero(mask)
        )


def _per_mode(ctx: _Context, value, quantity: str, unit: str) -> np.ndarray:
    n = ctx.raw.n_modes
    if isinstance(value, bool):
        raise ctx.error(
            quantity, f"expected a number or an array of shape ({n},) in {unit}; got {value!r}"
        )
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ctx.error(
            quantity, f"expected a number or an array of shape ({n},) in {unit}; got {value!r}"
        ) from None
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ctx.error(
            quantity, f"expected shape ({n},) (one per mode) in {unit}; got {arr.shape}"
        )
    return arr


def _gen_mass(ctx: _Context, override, renormalise: bool) -> np.ndarray:
    unit = ctx.units.mass_unit
    raw = ctx.raw
    if override is not None:
        mgen = _per_mode(ctx, override, "generalised_mass", unit)
    elif raw.generalised_mass is not None:
        mgen = np.array(raw.generalised_mass)
    else:
        raise ctx.error(
            "generalised_mass",
            f"the {raw.format} file gives no generalised masses and none was declared; declare"
            f" generalised_mass in {unit} (a number or {raw.n_modes} values; 1.0 for modes mass"
            " normalised in the file's units, NASTRAN NORM=MASS). It is never assumed.",
        )
    bad = ~np.isfinite(mgen) | (mgen <= 0)
    if bad.any():
        raise ctx.error(
            "generalised_mass",
            f"generalised masses must be finite and > 0 {unit}, shape ({raw.n_modes},); bad:"
            f" {ctx.list_bad(bad, mgen)}",
        )
    if not renormalise:
        off = np.abs(mgen - 1.0) > _UNIT_MASS_RTOL
        if off.any():
            raise ctx.error(
                "generalised_mass",
                f"modes are not mass normalised (generalised mass ≠ 1 {unit}):"
                f" {ctx.list_bad(off, mgen)}; set renormalise = true to divide the shapes by"
                " √(generalised mass)",
            )
    return mgen


def _damping(ctx: _Context, override, default: float) -> np.ndarray:
    raw = ctx.raw
    if override is not None:
        zeta = _per_mode(ctx, override, "damping", "fraction of critical")
    elif raw.damping is not None:
        zeta = np.array(raw.damping)
    else:
        zeta = _per_mode(ctx, default, "damping", "fraction of critical (default_damping)")
    bad = ~np.isfinite(zeta) | (zeta < 0) | (zeta >= 1)
    if bad.any():
        raise ctx.error(
            "damping",
            f"damping must lie in [0, 1) (fraction of critical), shape ({raw.n_modes},); bad:"
            f" {ctx.list_bad(bad, zeta)}",
        )
    return zeta


def _labels(ctx: _Context, override) -> tuple[str, ...]:
    raw = ctx.raw
    if override is not None:
        names = tuple(override)
        if (
            len(names) != raw.n_modes
            or len(set(names)) != len(names)
            or not all(isinstance(s, str) and s for s in names)
        ):
            raise ctx.error("labels", f"need {raw.n_modes} distinct non-empty labels; got {names}")
        return names
    if raw.labels is not None:
        return raw.labels
    return tuple(f"mode{k}" for k in raw.mode_ids)


def _resolve_stations(ctx: _Context, station_points) -> tuple[tuple[str, ...], list[int]]:
    raw = ctx.raw
    if station_points is None:
        return tuple(str(p) for p in raw.points), list(range(len(raw.points)))
    if not isinstance(station_points, Mapping) or not station_points:
        raise ctx.error(
            "shapes",
            "no stations to sample: station_points must be a non-empty mapping station name →"
            f" file point (none of the vehicle's stations is in the file?); got {station_points!r}",
        )
    index = {p: i for i, p in enumerate(raw.points)}
    by_node = raw.format != "stations"
    rows = []
    for station, point in station_points.items():
        if by_node:
            if isinstance(point, bool) or not isinstance(point, int | np.integer):
                raise ctx.error(
                    "shapes", f"station {station!r}: node id must be an integer; got {point!r}"
                )
            point = int(point)
        if point not in index:
            what = f"node {point}" if by_node else f"station {point!r}"
            raise ctx.error(
                "shapes",
                f"station {station!r} maps to {what}, which is not in the file (it has"
                f" {len(raw.points)} points: {_preview(raw.points)})",
            )
        rows.append(index[point])
    return tuple(station_points), rows


def _preview(points: tuple, k: int = 8) -> str:
    shown = ", ".join(repr(p) for p in points[:k])
    return shown + (", ..." if len(points) > k else "")
