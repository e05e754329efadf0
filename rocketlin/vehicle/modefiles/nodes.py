"""The ``nodes`` mode-file format: FEM node eigenvectors in a NumPy ``.npz`` archive.

Arrays (unknown names are errors; loaded with ``allow_pickle=False``)::

    node_ids          (n_nodes,)             integer FEM node ids, distinct
    eigenvectors      (n_modes, n_nodes, 6)  float, DOFs (tx, ty, tz, rx, ry, rz)
    frequency_hz      (n_modes,)             Hz
    generalised_mass  (n_modes,) or ()       file mass unit (required: never assumed)
    damping           (n_modes,) or ()       optional, fraction of critical
    labels            (n_modes,)             optional, unicode strings

The eigenvector layout is the one of pyNastran's ``RealEigenvectorArray.data`` /
``get_phi()``: mode, node, DOF. Translations per unit modal coordinate, rotations in rad per
file length unit per unit modal coordinate (1/√(mass unit) and rad/(length·√(mass unit)) for
mass-normalised modes; see :mod:`rocketlin.vehicle.modefiles.convert`). The vehicle file maps
station names to node ids.
"""

from __future__ import annotations

import io
import math
import os
import zipfile
import zlib
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ...errors import ModeDataError
from ...frames import BODY_FRAME, Frame
from ...units import UnitSystem
from ._io import read_bytes, source_name, write_bytes
from .convert import shapes_from_body_si
from .raw import RawModeData

__all__ = ["read_node_modes", "write_node_modes"]

_REQUIRED = ("node_ids", "eigenvectors", "frequency_hz", "generalised_mass")
_OPTIONAL = ("damping", "labels")
_LOAD_ERRORS = (ValueError, OSError, EOFError, KeyError, zipfile.BadZipFile, zlib.error)


def read_node_modes(path: str | os.PathLike) -> RawModeData:
    """Read a ``nodes`` mode file (``.npz``, arrays in the module docstring).

    Returns
    -------
    RawModeData
        ``points`` are the node ids (int) in file order; file units and frame.

    Raises
    ------
    ModeDataError
        Missing or unreadable file, missing or unknown arrays, wrong dtypes or shapes.
    """
    source = source_name(path)
    data = read_bytes(path, "node mode")
    try:
        archive = np.load(io.BytesIO(data), allow_pickle=False)
    except _LOAD_ERRORS as exc:
        raise ModeDataError(f"{source}: not a NumPy .npz archive: {exc}") from None
    if not isinstance(archive, np.lib.npyio.NpzFile):
        raise ModeDataError(
            f"{source}: expected a .npz archive of arrays {list(_REQUIRED)}; got a single array"
        )
    with archive:
        names = list(archive.files)
        unknown = [k for k in names if k not in _REQUIRED + _OPTIONAL]
        if unknown:
            raise ModeDataError(
                f"{source}: unknown array(s) {unknown}; allowed: {list(_REQUIRED + _OPTIONAL)}"
            )
        missing = [k for k in _REQUIRED if k not in names]
        if missing:
            raise ModeDataError(
                f"{source}: missing array(s) {missing} (generalised_mass is never assumed:"
                " store 1.0 per mode for mass-normalised eigenvectors)"
            )
        arrays = {}
        for k in names:
            try:
                arrays[k] = archive[k]
            except _LOAD_ERRORS as exc:
                raise ModeDataError(f"{source}: cannot read array {k!r}: {exc}") from None

    ids = arrays["node_ids"]
    if ids.ndim != 1 or ids.dtype.kind not in "iu" or ids.size == 0:
        raise ModeDataError(
            f"{source}: node_ids must be a non-empty integer array of shape (n_nodes,); got"
            f" dtype {ids.dtype}, shape {ids.shape}"
        )
    n_nodes = ids.shape[0]
    if len(np.unique(ids)) != n_nodes:
        values, counts = np.unique(ids, return_counts=True)
        raise ModeDataError(f"{source}: node_ids repeat: {values[counts > 1].tolist()}")
    vec = _numeric(source, arrays["eigenvectors"], "eigenvectors")
    if vec.ndim != 3 or vec.shape[1:] != (n_nodes, 6) or vec.shape[0] == 0:
        raise ModeDataError(
            f"{source}: eigenvectors must have shape (n_modes, n_nodes={n_nodes}, 6), DOFs"
            f" (tx, ty, tz, rx, ry, rz); got {vec.shape}"
        )
    n = vec.shape[0]
    freq = _per_mode(source, arrays["frequency_hz"], "frequency_hz", "Hz", n, scalar=False)
    mgen = _per_mode(source, arrays["generalised_mass"], "generalised_mass", "file mass unit", n)
    damping = None
    if "damping" in arrays:
        damping = _per_mode(source, arrays["damping"], "damping", "fraction of critical", n)
    labels = None
    if "labels" in arrays:
        lab = arrays["labels"]
        if lab.dtype.kind == "S":
            lab = np.char.decode(lab, "ascii", errors="replace")
        if lab.dtype.kind != "U" or lab.shape != (n,):
            raise ModeDataError(
                f"{source}: labels must be a string array of shape (n_modes={n},); got dtype"
                f" {lab.dtype}, shape {lab.shape}"
            )
        labels = tuple(str(s) for s in lab)
        if len(set(labels)) != n or not all(labels):
            raise ModeDataError(
                f"{source}: labels must be {n} distinct non-empty strings; got {labels}"
            )
    return RawModeData(
        frequencies=2.0 * math.pi * freq,
        generalised_mass=mgen,
        damping=damping,
        labels=labels,
        points=tuple(int(i) for i in ids),
        shapes=np.transpose(vec, (1, 2, 0)),
        source=source,
        format="nodes",
    )


def write_node_modes(
    path: str | os.PathLike,
    node_ids: Sequence[int] | np.ndarray,
    eigenvectors: np.ndarray,
    frequencies: Sequence[float] | np.ndarray,
    *,
    units: UnitSystem,
    frame: Frame = BODY_FRAME,
    generalised_mass: float | np.ndarray | None = None,
    damping: float | np.ndarray | None = None,
    labels: Sequence[str] | None = None,
) -> Path:
    """Write node eigenvectors (body frame, SI, mass normalised) as a ``nodes`` file.

    Parameters
    ----------
    path : str or PathLike
        Written exactly as given (no ``.npz`` is appended).
    node_ids : sequence of int, length n_nodes
    eigenvectors : ndarray, shape (n_modes, n_nodes, 6)
        Translations 1/√kg, rotations rad/(m·√kg), body frame.
    frequencies : array, shape (n_modes,)
        ω_i, rad/s (written in Hz).
    units, frame : UnitSystem, Frame
        Units and axes to write in (default frame: body frame, x forward).
    generalised_mass : float or ndarray of shape (n_modes,), optional
        Generalised mass of the written eigenvectors in ``units`` (default 1).
    damping : float or ndarray of shape (n_modes,), optional
    labels : sequence of str, optional

    Returns
    -------
    Path
    """
    ids, shapes, omega, mgen = node_writer_inputs(
        path, node_ids, eigenvectors, frequencies, generalised_mass
    )
    n = omega.shape[0]
    raw = shapes_from_body_si(shapes, units=units, frame=frame, generalised_mass=mgen)
    out = {
        "node_ids": np.asarray(ids, dtype=np.int64),
        "eigenvectors": np.transpose(raw, (2, 0, 1)),
        "frequency_hz": omega / (2.0 * math.pi),
        "generalised_mass": mgen,
    }
    if damping is not None:
        out["damping"] = _writer_per_mode(path, damping, "damping", n)
    if labels is not None:
        lab = [str(s) for s in labels]
        if len(lab) != n:
            raise ModeDataError(
                f"{source_name(path)}: labels must have {n} entries; got {len(lab)}"
            )
        out["labels"] = np.array(lab, dtype=str)
    buf = io.BytesIO()
    np.savez(buf, **out)
    return write_bytes(path, buf.getvalue(), "node mode")


def node_writer_inputs(path, node_ids, eigenvectors, frequencies, generalised_mass):
    """Validate writer inputs: ids (list of int), shapes (n_nodes, 6, n_modes), ω, m_gen."""
    source = source_name(path)
    try:
        vec = np.array(eigenvectors, dtype=float)
        omega = np.array(frequencies, dtype=float)
        ids_arr = np.array(node_ids)
    except (TypeError, ValueError) as exc:
        raise ModeDataError(f"{source}: cannot write modes: {exc}") from None
    if (
        ids_arr.ndim != 1
        or ids_arr.dtype.kind not in "iu"
        or len(np.unique(ids_arr)) != ids_arr.size
    ):
        raise ModeDataError(
            f"{source}: node_ids must be distinct integers, shape (n_nodes,); got {node_ids!r}"
        )
    n_nodes = ids_arr.size
    if vec.ndim != 3 or vec.shape[1:] != (n_nodes, 6) or omega.shape != (vec.shape[0],):
        raise ModeDataError(
            f"{source}: need eigenvectors of shape (n_modes, n_nodes={n_nodes}, 6) and"
            f" frequencies of shape (n_modes,); got {vec.shape} and {omega.shape}"
        )
    mgen = _writer_per_mode(
        path, 1.0 if generalised_mass is None else generalised_mass, "generalised_mass", omega.size
    )
    if not np.all(mgen > 0):
        raise ModeDataError(f"{source}: generalised_mass must be > 0; got {mgen.tolist()}")
    return [int(i) for i in ids_arr], np.transpose(vec, (1, 2, 0)), omega, mgen


def _writer_per_mode(path, value, name: str, n: int) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        arr = np.array([np.nan])
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise ModeDataError(
            f"{source_name(path)}: {name} must be finite, one number or shape ({n},); got {value!r}"
        )
    return arr


def _numeric(source: str, arr: np.ndarray, name: str) -> np.ndarray:
    if arr.dtype.kind not in "iuf":
        raise ModeDataError(f"{source}: {name} must be a real float array; got dtype {arr.dtype}")
    return arr.astype(float)


def _per_mode(
    source: str, arr: np.ndarray, name: str, unit: str, n: int, *, scalar: bool = True
) -> np.ndarray:
    vals = _numeric(source, arr, name)
    if scalar and vals.ndim == 0:
        return np.full(n, float(vals))
    if vals.shape != (n,):
        raise ModeDataError(
            f"{source}: {name} must have shape (n_modes={n},) ({unit}); got {vals.shape}"
        )
    return vals
