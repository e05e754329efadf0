"""Mode data files: read and write structural modes in three formats, convert them to SI.

Every reader returns a :class:`RawModeData` in the file's units and frame; one conversion,
:func:`to_mode_set`, turns any of them into a mass-normalised SI
:class:`~rocketlin.vehicle.model.ModeSet` in the body frame at the vehicle's stations. Writers
do the inverse (body-frame SI in, file units and frame out), so a written file reads back to
the same ModeSet.

Formats (the ``format`` key of a vehicle file's ``[slices.modes]`` table):

``stations``
    TOML, shapes at named stations (:mod:`.stations`)::

        [modes]
        frequency_hz = [..]            # n_modes, Hz (or `omega`, rad/s: exactly one of the two)
        damping = [..]                 # optional, fraction of critical
        generalised_mass = [..]        # required, file mass unit (never assumed)
        labels = ["bend1", ...]        # optional
        [stations.<name>]
        tx = [..]  ty = [..]  tz = [..]  # translation per unit modal coordinate (missing = 0)
        rx = [..]  ry = [..]  rz = [..]  # rotation, rad per length unit per unit modal coordinate

``nodes``
    NumPy ``.npz`` with ``node_ids`` (n_nodes,), ``eigenvectors`` (n_modes, n_nodes, 6)
    (pyNastran ``get_phi`` layout, DOFs tx ty tz rx ry rz), ``frequency_hz`` (n_modes,),
    ``generalised_mass`` (n_modes,), optional ``damping``, ``labels`` (:mod:`.nodes`).

``punch``
    NASTRAN SOL 103 punch file of real eigenvectors (``$EIGENVECTOR``, ``$EIGENVALUE = λ
    MODE = k`` with λ = ω², grid lines ``ID G T1 T2 T3`` and ``-CONT- R1 R2 R3``, 80-column
    cards). No generalised mass: the vehicle file declares it (:mod:`.punch`).

Units: for modes mass normalised in the file's units (generalised mass 1, NASTRAN
``NORM=MASS``), translations are in 1/√(mass unit) and rotations in rad/(length unit·√(mass
unit)); in SI 1/√kg and rad/(m·√kg). Conversion ``φ_t = Φ_t/√(κ·m)``, ``σ = Φ_r/(λ·√(κ·m))``
with κ kg per mass unit, λ m per length unit, derived in :mod:`.convert`.
"""

from __future__ import annotations

import os

from ...errors import ModeDataError
from .convert import shapes_from_body_si, shapes_to_body_si, to_mode_set
from .nodes import read_node_modes, write_node_modes
from .punch import read_punch_modes, write_punch_modes
from .raw import MODE_FORMATS, ModeFormat, RawModeData
from .stations import read_station_modes, write_station_modes

__all__ = [
    "MODE_FORMATS",
    "ModeFormat",
    "RawModeData",
    "read_mode_file",
    "read_station_modes",
    "read_node_modes",
    "read_punch_modes",
    "write_station_modes",
    "write_node_modes",
    "write_punch_modes",
    "to_mode_set",
    "shapes_to_body_si",
    "shapes_from_body_si",
]

_READERS = {
    "stations": read_station_modes,
    "nodes": read_node_modes,
    "punch": read_punch_modes,
}


def read_mode_file(path: str | os.PathLike, fmt: ModeFormat) -> RawModeData:
    """Read a mode file of format ``fmt`` (one of :data:`MODE_FORMATS`).

    Parameters
    ----------
    path : str or PathLike
    fmt : {"stations", "nodes", "punch"}

    Returns
    -------
    RawModeData
        File units and frame.

    Raises
    ------
    ModeDataError
        Unknown format, or any problem with the file (named, with the key or line).
    """
    reader = _READERS.get(fmt) if isinstance(fmt, str) else None
    if reader is None:
        raise ModeDataError(
            f"{os.fspath(path)}: unknown mode-file format {fmt!r};"
            f" expected one of {list(MODE_FORMATS)}"
        )
    return reader(path)
