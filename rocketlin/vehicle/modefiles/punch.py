"""The ``punch`` mode-file format: real eigenvectors of a NASTRAN SOL 103 punch (``.pch``) file.

Layout read and written (80-column card images; columns 73–80 hold a sequence number)::

    $TITLE   = <60 characters>                                                  1
    $SUBTITLE= <60 characters>                                                  2
    $LABEL   = <60 characters>                                                  3
    $EIGENVECTOR                                                                4
    $REAL OUTPUT                                                                5
    $SUBCASE ID =           1                                                   6
    $EIGENVALUE =  3.9478418E+03  MODE =     1                                  7
             1       G      1.000000E-01      0.000000E+00      2.000000E-01    8
    -CONT-                  3.000000E-03      0.000000E+00      0.000000E+00    9

Fortran formats (COSMIC NASTRAN output-file processor, routine OFPPUN, public domain):
headings ``(10H$TITLE   =,15A4,2X,I8)``; ``(13H$SUBCASE ID =,I12,47X,I8)``; eigenvalue
``(13H$EIGENVALUE =,E15.7,2X,6HMODE =,I6,30X,I8)``; grid line ``(I10,7X,A1,3(1P,E18.6),I8)``
= node id in columns 1–10, point type in column 18, T1 T2 T3 in columns 19–36, 37–54, 55–72;
continuation ``(6H-CONT-,12X,3(1P,E18.6),I8)`` = R1 R2 R3 in the same columns. The header
group is repeated for every mode. The eigenvalue is λ = ω² (rad²/s²).

Reading is tolerant: fields are split on blanks within the 72 data columns (extra spaces, tabs
and hand-edited lines are accepted), the sequence number is dropped (also when an 8-digit one
touches column 72), exponents may be ``E``, ``D`` (Fortran double precision) or missing
(``1.234567-100``, what Fortran writes for three-digit exponents). Scalar (``S``) and extra
(``E``) points carry no 6-DOF shape: their lines and continuations are skipped. Result blocks
other than ``$EIGENVECTOR`` (displacements, stresses, strain energies), and bulk-data cards
that start in column 1 (``DMIG`` matrices), are skipped. Complex output (SOL 107/110) and SORT2
eigenvectors are errors.

A punch file carries no generalised mass (NASTRAN normalises by ``EIGR``/``EIGRL`` ``NORM``):
:attr:`RawModeData.generalised_mass` is None and the vehicle file must declare it (1 for
``NORM=MASS``). Shapes: T in translation per unit modal coordinate, R in rad per length unit
per unit modal coordinate (see :mod:`rocketlin.vehicle.modefiles.convert`).
"""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ...errors import ModeDataError
from ...frames import BODY_FRAME, Frame
from ...units import UnitSystem
from ._io import read_bytes, source_name, write_bytes
from .convert import shapes_from_body_si
from .nodes import node_writer_inputs
from .raw import RawModeData

__all__ = ["read_punch_modes", "write_punch_modes"]

_NUMBER = re.compile(r"^([+-]?(?:\d+\.?\d*|\.\d+))(?:[EeDd]([+-]?\d+)|([+-]\d+))?$")
_EXPONENT_END = re.compile(r"(?:[EeDd][+-]?\d+|\d[+-]\d+)$")
_EIGENVALUE = re.compile(r"^EIGENVALUE\s*=\s*(\S+)\s+MODE\s*=\s*(\S+)", re.IGNORECASE)
_BULK_CARD = re.compile(r"^(?:[A-Z][A-Z0-9]+\*?(?:[\s,]|$)|[*+])")
_SCALAR_TYPES = ("S", "E")
_DATA_COLUMNS = 72
_MAX_ABS = 1e100  # values that would need three exponent digits (E18.6 has room for two)
_MIN_ABS = 1e-99


def read_punch_modes(path: str | os.PathLike, *, subcase: int | None = None) -> RawModeData:
    """Read the real eigenvectors of a NASTRAN punch file.

    Parameters
    ----------
    path : str or PathLike
    subcase : int, optional
        Subcase to read; required when the file holds eigenvectors of several subcases.

    Returns
    -------
    RawModeData
        ``points`` are the grid ids (file order of the first mode), ``mode_ids`` the NASTRAN
        mode numbers (ascending), ``frequencies`` = √λ rad/s (−√−λ for negative λ),
        ``generalised_mass`` None; file units and frame.

    Raises
    ------
    ModeDataError
        Missing file, malformed lines (with line numbers), complex or SORT2 output, modes
        with different grid sets, no eigenvectors, ambiguous subcase.
    """
    source = source_name(path)
    text = read_bytes(path, "punch").decode("latin-1")
    parser = _Parser(source)
    for lineno, line in enumerate(text.splitlines(), start=1):
        parser.line(lineno, line)
    parser.finish()
    return parser.result(subcase)


class _Mode:
    def __init__(self, subcase: int, mode: int, eigenvalue: float, lineno: int) -> None:
        self.subcase = subcase
        self.mode = mode
        self.eigenvalue = eigenvalue
        self.lineno = lineno
        self.grids: dict[int, list[float]] = {}
        self.grid_lines: dict[int, int] = {}


class _Parser:
    """Line-by-line state machine over the punch file."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.kind: str | None = None
        self.complex_output = False
        self.subcase = 1
        self.current: _Mode | None = None
        self.pending: tuple[int, list[float], int] | None = None  # grid id, T1-T3, line
        self.skip_continuations = False
        self.modes: dict[tuple[int, int], _Mode] = {}
        self.kinds_seen: list[str] = []

    def error(self, lineno: int, line: str, message: str) -> ModeDataError:
        shown = line.rstrip()
        shown = shown if len(shown) <= 82 else shown[:79] + "..."
        return ModeDataError(f"{self.source}: line {lineno}: {message}\n    {shown!r}")

    def close_pending(self, lineno: int, line: str) -> None:
        if self.pending is not None:
            gid, _, at = self.pending
            raise self.error(
                lineno, line, f"grid {gid} (line {at}) has no -CONT- line with R1 R2 R3 after it"
            )

    def line(self, lineno: int, line: str) -> None:
        stripped = line.strip()
        if not stripped:
            return
        if line.startswith("$"):
            self.close_pending(lineno, line)
            self.header(lineno, line)
        elif _BULK_CARD.match(line):
            # a bulk-data card in column 1 (e.g. DMIG from PARAM,EXTOUT) ends any result block
            self.close_pending(lineno, line)
            self.kind = None
            self.current = None
        elif self.kind == "EIGENVECTOR":
            self.data(lineno, line)

    def header(self, lineno: int, line: str) -> None:
        text = _data_part(line)[1:].strip()
        upper = text.upper()
        if upper.startswith(("TITLE", "SUBTITLE", "LABEL")):
            self.kind = None
            self.current = None
            self.complex_output = False
            return
        if upper.startswith("REAL OUTPUT"):
            self.complex_output = False
        elif upper.startswith(("REAL-IMAGINARY", "MAGNITUDE-PHASE")):
            self.complex_output = True
        elif upper.startswith("SUBCASE ID"):
            value = text.partition("=")[2].split()
            if not value or not value[0].isdigit():
                raise self.error(lineno, line, "expected '$SUBCASE ID = <integer>'")
            self.subcase = int(value[0])
        elif upper.startswith("EIGENVALUE"):
            if self.kind == "EIGENVECTOR":
                self.eigenvalue(lineno, line, text)
        elif upper.startswith("POINT ID") and self.kind == "EIGENVECTOR":
            raise self.error(
                lineno,
                line,
                "SORT2 eigenvector output is not supported; request SORT1 (the default)",
            )
        elif "=" not in upper:
            self.kind = " ".join(upper.split())
            self.current = None
            if self.kind not in self.kinds_seen:
                self.kinds_seen.append(self.kind)

    def eigenvalue(self, lineno: int, line: str, text: str) -> None:
        if self.complex_output or "(" in text:
            raise self.error(
                lineno,
                line,
                "complex eigenvectors are not supported; rocketlin reads real modes (SOL 103)",
            )
        match = _EIGENVALUE.match(text)
        value = _number(match.group(1)) if match else None
        mode = match.group(2) if match else ""
        if value is None or not mode.isdigit():
            raise self.error(
                lineno, line, "expected '$EIGENVALUE = <λ, rad²/s²>  MODE = <integer>'"
            )
        key = (self.subcase, int(mode))
        if key in self.modes:
            raise self.error(
                lineno,
                line,
                f"mode {key[1]} of subcase {key[0]} already given at line {self.modes[key].lineno}",
            )
        self.current = self.modes[key] = _Mode(key[0], key[1], value, lineno)
        self.skip_continuations = False

    def data(self, lineno: int, line: str) -> None:
        if self.complex_output:
            raise self.error(
                lineno, line, "complex eigenvector data are not supported (SOL 103 real modes only)"
            )
        tokens = _data_part(line).split()
        if self.current is None:
            raise self.error(
                lineno, line, "eigenvector data before any '$EIGENVALUE = ... MODE = ...' line"
            )
        if tokens[0].upper() == "-CONT-":
            if self.skip_continuations:
                return
            if self.pending is None:
                raise self.error(lineno, line, "-CONT- line without a grid line before it")
            values = self.values(lineno, line, tokens[1:], ("R1", "R2", "R3"))
            gid, trans, at = self.pending
            self.pending = None
            if gid in self.current.grids:
                raise self.error(
                    lineno,
                    line,
                    f"grid {gid} repeated in mode {self.current.mode}"
                    f" (first at line {self.current.grid_lines[gid]})",
                )
            self.current.grids[gid] = trans + values
            self.current.grid_lines[gid] = at
            return
        self.close_pending(lineno, line)
        if len(tokens) < 2 or not tokens[0].isdigit():
            raise self.error(
                lineno, line, "expected a grid line 'ID TYPE T1 T2 T3' (ID a positive integer)"
            )
        gid, kind = int(tokens[0]), tokens[1].upper()
        if kind in _SCALAR_TYPES:
            self.skip_continuations = True
            return
        if kind != "G":
            raise self.error(
                lineno,
                line,
                f"point type {tokens[1]!r}: expected G (grid), S (scalar) or E (extra point)",
            )
        self.skip_continuations = False
        self.pending = (gid, self.values(lineno, line, tokens[2:], ("T1", "T2", "T3")), lineno)

    def values(
        self, lineno: int, line: str, tokens: list[str], names: tuple[str, ...]
    ) -> list[float]:
        if len(tokens) == 4 and tokens[3].isdigit():
            tokens = tokens[:3]  # free-format line with its sequence number
        if len(tokens) != 3:
            raise self.error(
                lineno, line, f"expected 3 values {' '.join(names)}; found {len(tokens)} fields"
            )
        out = []
        for name, tok in zip(names, tokens, strict=True):
            value = _number(tok)
            if value is None:
                raise self.error(lineno, line, f"{name} = {tok!r} is not a number")
            out.append(value)
        return out

    def finish(self) -> None:
        if self.pending is not None:
            gid, _, at = self.pending
            raise ModeDataError(
                f"{self.source}: line {at}: grid {gid} has no -CONT- line (end of file)"
            )

    def result(self, subcase: int | None) -> RawModeData:
        subcases = sorted({sc for sc, _ in self.modes})
        if not subcases:
            raise ModeDataError(
                f"{self.source}: no real eigenvectors found ($EIGENVECTOR blocks with"
                f" '$EIGENVALUE = ... MODE = ...' headers); result blocks seen:"
                f" {self.kinds_seen or 'none'}"
            )
        if subcase is None:
            if len(subcases) > 1:
                raise ModeDataError(
                    f"{self.source}: eigenvectors of several subcases {subcases};"
                    " choose one (subcase = ...)"
                )
            subcase = subcases[0]
        elif subcase not in subcases:
            raise ModeDataError(
                f"{self.source}: no eigenvectors for subcase {subcase}; the file has {subcases}"
            )
        modes = sorted(
            (m for (sc, _), m in self.modes.items() if sc == subcase), key=lambda m: m.mode
        )
        first = modes[0]
        if not first.grids:
            raise ModeDataError(
                f"{self.source}: line {first.lineno}: mode {first.mode} has no grid lines"
            )
        gids = list(first.grids)
        ref = set(gids)
        for m in modes[1:]:
            if set(m.grids) != ref:
                missing = sorted(ref - set(m.grids))
                extra = sorted(set(m.grids) - ref)
                raise ModeDataError(
                    f"{self.source}: line {m.lineno}: mode {m.mode} has a different grid set from"
                    f" mode {first.mode}: missing {missing[:10]}, extra {extra[:10]}"
                )
        shapes = np.array([[m.grids[g] for m in modes] for g in gids])  # (n_nodes, n_modes, 6)
        lam = np.array([m.eigenvalue for m in modes])
        return RawModeData(
            frequencies=np.sign(lam) * np.sqrt(np.abs(lam)),
            generalised_mass=None,
            damping=None,
            labels=None,
            points=tuple(gids),
            shapes=np.transpose(shapes, (0, 2, 1)),
            source=self.source,
            format="punch",
            mode_ids=tuple(m.mode for m in modes),
            keys={"frequencies": f"$EIGENVALUE (ω², subcase {subcase})"},
        )


def _data_part(line: str) -> str:
    """The line without its sequence number in columns 73–80 (when it has one)."""
    s = line.rstrip()
    if len(s) == 80 and s[_DATA_COLUMNS:].strip().isdigit():
        head = s[:_DATA_COLUMNS]
        if s[_DATA_COLUMNS] == " " or _EXPONENT_END.search(head) or head.endswith(" "):
            return head
    return s


def _number(token: str) -> float | None:
    """A float from a Fortran real field (E, D or implicit exponent), None if it is not one."""
    match = _NUMBER.match(token)
    if match is None:
        return None
    mantissa, exp1, exp2 = match.groups()
    exponent = exp1 or exp2
    return float(f"{mantissa}e{exponent}" if exponent else mantissa)


def write_punch_modes(
    path: str | os.PathLike,
    node_ids: Sequence[int] | np.ndarray,
    eigenvectors: np.ndarray,
    frequencies: Sequence[float] | np.ndarray,
    *,
    units: UnitSystem,
    frame: Frame = BODY_FRAME,
    generalised_mass: float | np.ndarray | None = None,
    mode_ids: Sequence[int] | None = None,
    subcase: int = 1,
    title: str = "",
    subtitle: str = "",
    label: str = "",
    digits: int = 6,
) -> Path:
    """Write node eigenvectors (body frame, SI) as a NASTRAN SOL 103 punch file.

    Parameters
    ----------
    path : str or PathLike
    node_ids : sequence of int, length n_nodes
        Grid ids, 1 ≤ id < 10¹⁰.
    eigenvectors : ndarray, shape (n_modes, n_nodes, 6)
        Mass-normalised: translations 1/√kg, rotations rad/(m·√kg), body frame.
    frequencies : array, shape (n_modes,)
        ω_i > 0, rad/s (written as λ = ω²).
    units, frame : UnitSystem, Frame
        Units and axes to write in (default frame: body frame, x forward).
    generalised_mass : float or ndarray of shape (n_modes,), optional
        Generalised mass of the written eigenvectors in ``units`` (default 1, NORM=MASS).
        The punch file does not record it: the vehicle file must declare it.
    mode_ids : sequence of int, optional
        NASTRAN mode numbers (default 1, 2, ...).
    subcase : int
    title, subtitle, label : str
        Heading text (60 characters at most are kept).
    digits : int
        Digits after the decimal point, 1–10. NASTRAN writes 6 (``1P,E18.6``, 7 significant
        digits); up to 10 fit the same 18-column fields. The eigenvalue gets one more.
        Values smaller than 1e-99 in magnitude are written as zero (two-digit exponents).

    Returns
    -------
    Path
    """
    source = source_name(path)
    if isinstance(digits, bool) or not isinstance(digits, int) or not 1 <= digits <= 10:
        raise ModeDataError(f"{source}: digits must be an integer from 1 to 10; got {digits!r}")
    ids, shapes, omega, mgen = node_writer_inputs(
        path, node_ids, eigenvectors, frequencies, generalised_mass
    )
    n = omega.size
    modes = list(range(1, n + 1)) if mode_ids is None else [int(m) for m in mode_ids]
    if len(modes) != n or len(set(modes)) != n or not all(0 < m < 10**6 for m in modes):
        raise ModeDataError(
            f"{source}: mode_ids must be {n} distinct integers in [1, 999999]; got {mode_ids!r}"
        )
    if not all(0 < g < 10**10 for g in ids):
        raise ModeDataError(f"{source}: grid ids must lie in [1, 10¹⁰) (I10 field); got {ids[:10]}")
    if not np.all(np.isfinite(omega) & (omega > 0)):
        raise ModeDataError(
            f"{source}: frequencies must be finite and > 0 rad/s; got {omega.tolist()}"
        )
    if isinstance(subcase, bool) or not isinstance(subcase, int) or not 0 <= subcase < 10**12:
        raise ModeDataError(
            f"{source}: subcase must be a non-negative integer (I12); got {subcase!r}"
        )
    raw = shapes_from_body_si(shapes, units=units, frame=frame, generalised_mass=mgen)
    if not np.all(np.isfinite(raw)) or np.any(np.abs(raw) >= _MAX_ABS):
        raise ModeDataError(f"{source}: eigenvectors must be finite and below 1e100 in magnitude")
    raw = np.where(np.abs(raw) < _MIN_ABS, 0.0, raw)
    lam = omega**2
    if np.any(lam >= _MAX_ABS):
        raise ModeDataError(f"{source}: eigenvalues ω² must be below 1e100 rad²/s²")

    lines: list[str] = []

    def card(text: str) -> None:
        lines.append(f"{text:<{_DATA_COLUMNS}.{_DATA_COLUMNS}}{(len(lines) + 1) % 10**8:8d}")

    def heading(text: str) -> str:
        return " ".join(str(text).split())[:60]

    width = max(15, digits + 9)
    fmt = f"{{:18.{digits}E}}"
    for k in range(n):
        card(f"$TITLE   = {heading(title)[:59]}")
        card(f"$SUBTITLE= {heading(subtitle)[:59]}")
        card(f"$LABEL   = {heading(label)[:59]}")
        card("$EIGENVECTOR")
        card("$REAL OUTPUT")
        card(f"$SUBCASE ID ={subcase:12d}")
        card(f"$EIGENVALUE ={lam[k]:{width}.{digits + 1}E}  MODE ={modes[k]:6d}")
        for i, gid in enumerate(ids):
            t = raw[i, 0:3, k]
            r = raw[i, 3:6, k]
            card(f"{gid:10d}{'':7}G" + "".join(fmt.format(v) for v in t))
            card(f"-CONT-{'':12}" + "".join(fmt.format(v) for v in r))
    data = ("\n".join(lines) + "\n").encode("latin-1", errors="replace")
    return write_bytes(path, data, "punch")
