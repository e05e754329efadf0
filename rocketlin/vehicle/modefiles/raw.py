"""Mode data exactly as a file holds it: file units, file frame, the file's normalisation.

:class:`RawModeData` is what every mode-file reader returns and what
:func:`~rocketlin.vehicle.modefiles.to_mode_set` converts. It keeps the numbers of the file
(no unit conversion, no axis rotation, no renormalisation) so that one conversion step serves
all formats, and it records which file key each quantity came from, so that the conversion's
error messages can name it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ..._frozen import frozen_array, frozen_mapping
from ...errors import ModeDataError

__all__ = ["MODE_FORMATS", "ModeFormat", "RawModeData"]

ModeFormat = Literal["stations", "nodes", "punch"]

MODE_FORMATS: tuple[str, ...] = ("stations", "nodes", "punch")
"""Names of the supported mode-file formats (the ``format`` key of a vehicle file)."""

_DEFAULT_KEYS: dict[str, dict[str, str]] = {
    "stations": {
        "frequencies": "modes.frequency_hz",
        "generalised_mass": "modes.generalised_mass",
        "damping": "modes.damping",
        "labels": "modes.labels",
        "shapes": "stations.<name>.(tx, ty, tz, rx, ry, rz)",
    },
    "nodes": {
        "frequencies": "frequency_hz",
        "generalised_mass": "generalised_mass",
        "damping": "damping",
        "labels": "labels",
        "shapes": "eigenvectors",
    },
    "punch": {
        "frequencies": "$EIGENVALUE",
        "generalised_mass": "(not in a punch file)",
        "damping": "(not in a punch file)",
        "labels": "(not in a punch file)",
        "shapes": "grid lines (T1 T2 T3 / -CONT- R1 R2 R3)",
    },
}


@dataclass(frozen=True)
class RawModeData:
    """Modes as read from a file, before unit conversion, rotation and normalisation.

    Parameters
    ----------
    frequencies : ndarray, shape (n_modes,)
        Natural frequencies ω_i, rad/s (already converted from Hz or from the eigenvalue ω²;
        a negative eigenvalue gives ``-sqrt(-λ)`` so it can be reported).
    generalised_mass : ndarray, shape (n_modes,), or None
        m_i = φ_iᵀ M φ_i in the file's mass unit; None when the file does not carry it.
    damping : ndarray, shape (n_modes,), or None
        ζ_i, fraction of critical; None when the file does not carry it.
    labels : tuple of str or None
        Mode names from the file (length n_modes).
    points : tuple of str or tuple of int, length n_points
        Station names (``stations`` format) or node ids (``nodes``, ``punch``).
    shapes : ndarray, shape (n_points, 6, n_modes)
        Shapes in the file's frame and units, DOFs (tx, ty, tz, rx, ry, rz): translations per
        unit modal coordinate, rotations in rad per file length unit per unit modal coordinate
        (see :mod:`rocketlin.vehicle.modefiles.convert` for why).
    source : str
        The file path as given (for messages).
    format : {"stations", "nodes", "punch"}
    mode_ids : tuple of int, length n_modes
        The file's mode numbers (NASTRAN ``MODE``; 1, 2, ... for the other formats).
    keys : Mapping[str, str]
        File key (or record) each quantity came from, for messages; defaults per format.
    """

    frequencies: np.ndarray
    generalised_mass: np.ndarray | None
    damping: np.ndarray | None
    labels: tuple[str, ...] | None
    points: tuple
    shapes: np.ndarray
    source: str
    format: ModeFormat
    mode_ids: tuple[int, ...] = ()
    keys: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.format not in MODE_FORMATS:
            raise ModeDataError(
                f"{self.source}: unknown mode-file format {self.format!r}; expected one of"
                f" {list(MODE_FORMATS)}"
            )
        freq = frozen_array(self.frequencies)
        shapes = frozen_array(self.shapes)
        n = freq.shape[0] if freq.ndim == 1 else -1
        if n < 0:  # n_modes = 0 is a rigid-only delivery
            raise ModeDataError(
                f"{self.source}: frequencies must have shape (n_modes,) with n_modes ≥ 0;"
                f" got {freq.shape}"
            )
        points = tuple(self.points)
        if shapes.shape != (len(points), 6, n):
            raise ModeDataError(
                f"{self.source}: shapes must have shape (n_points={len(points)}, 6, n_modes={n});"
                f" got {shapes.shape}"
            )
        if len(set(points)) != len(points):
            raise ModeDataError(f"{self.source}: duplicate points in {points}")
        object.__setattr__(self, "frequencies", freq)
        object.__setattr__(self, "shapes", shapes)
        object.__setattr__(self, "points", points)
        for name in ("generalised_mass", "damping"):
            value = getattr(self, name)
            if value is not None:
                arr = frozen_array(value)
                if arr.shape != (n,):
                    raise ModeDataError(
                        f"{self.source}: {name} must have shape (n_modes={n},); got {arr.shape}"
                    )
                object.__setattr__(self, name, arr)
        if self.labels is not None:
            labels = tuple(str(s) for s in self.labels)
            if len(labels) != n or len(set(labels)) != n:
                raise ModeDataError(f"{self.source}: need {n} distinct mode labels, got {labels}")
            object.__setattr__(self, "labels", labels)
        ids = tuple(int(i) for i in self.mode_ids) or tuple(range(1, n + 1))
        if len(ids) != n or len(set(ids)) != n:
            raise ModeDataError(f"{self.source}: need {n} distinct mode ids, got {ids}")
        object.__setattr__(self, "mode_ids", ids)
        object.__setattr__(
            self, "keys", frozen_mapping({**_DEFAULT_KEYS[self.format], **self.keys})
        )

    @property
    def n_modes(self) -> int:
        """Number of modes in the file."""
        return int(self.frequencies.shape[0])

    def select(self, mode_ids: Sequence[int]) -> RawModeData:
        """A new RawModeData keeping the modes whose file number is in ``mode_ids``, in that order.

        Use it to drop rigid-body modes of a free-free FEM (NASTRAN modes 1–6) before
        conversion. Unknown or repeated ids raise :class:`~rocketlin.errors.ModeDataError`.
        """
        wanted = list(mode_ids)
        missing = [m for m in wanted if m not in self.mode_ids]
        if missing or len(set(wanted)) != len(wanted) or not wanted:
            raise ModeDataError(
                f"{self.source}: cannot select modes {wanted}: the file has modes"
                f" {list(self.mode_ids)}" + (f"; missing {missing}" if missing else "")
            )
        idx = [self.mode_ids.index(m) for m in wanted]

        def pick(arr):
            return None if arr is None else arr[idx]

        return RawModeData(
            frequencies=self.frequencies[idx],
            generalised_mass=pick(self.generalised_mass),
            damping=pick(self.damping),
            labels=None if self.labels is None else tuple(self.labels[i] for i in idx),
            points=self.points,
            shapes=self.shapes[:, :, idx],
            source=self.source,
            format=self.format,
            mode_ids=tuple(wanted),
            keys=self.keys,
        )
