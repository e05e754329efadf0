"""Regression baselines of stability margins: save them with tolerances, check a vehicle against them.

A baseline stores, per (slice, axis): whether the analysis succeeded, whether the closed loop is
stable, the classified margins (aero GM, rigid GM and PM with their frequencies, each bending and
slosh mode's margin named by how it is stabilised, delay and disk margins) and every crossing
with |L| above a floor. A check recomputes the margins and compares:

* a margin moves beyond its tolerance — dB and degrees absolute, the delay margin
  max(absolute, relative·|baseline|), frequencies relative;
* a margin or a crossing appears or disappears (a mode changing from gain to phase
  stabilisation is one of each); crossings are matched by kind and frequency within the relative
  frequency tolerance, and those within 3 dB of the floor may come and go unremarked;
* the closed loop changes stability, an analysis starts or stops failing, a slice disappears
  (or, for a baseline of all slices, appears).

Any of these fails the check. Values compare as equal when both are inf or both NaN. Files are
TOML (``.toml``) or JSON (``.json``, non-finite numbers as strings, :mod:`.export`).
"""

from __future__ import annotations

import json
import math
import os
import tomllib
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

from .. import __version__
from .._frozen import value_object
from .errors import BaselineError
from .export import from_json_safe, json_safe

__all__ = [
    "Tolerances",
    "BaselineMargin",
    "BaselineCrossing",
    "BaselineLoop",
    "Baseline",
    "DiffRow",
    "BaselineDiff",
    "baseline_from_results",
    "compare_baseline",
    "write_baseline",
    "read_baseline",
    "diff_table_text",
]

FORMAT = "rocketlin-baseline"
FORMAT_VERSION = 2
"""2: mode margins judged at each mode's own lobe in the loop (loaded resonance), the lobe gain
margin of phase-stabilised modes, high-frequency flex items, worst cases over mode-frequency
uncertainty. Version-1 files (mode margins read in bands around the data frequencies) are refused
with the command that re-saves them: their mode items do not measure the same thing."""
_FLOOR_BAND_DB = 3.0
_ROUNDOFF_FREQUENCY = 1e-6
"""rad/s (a period of 72 days): crossings below it sit at a rigid body's double pole at ω = 0
(vacuum flight), where round-off sets their frequency; they are reported as notes, never as
appeared or disappeared margins."""


@value_object
@dataclass(frozen=True, kw_only=True)
class Tolerances:
    """How far a margin may move before the check fails.

    Attributes
    ----------
    gain_db : float
        Gain margins and mode peaks, dB (absolute).
    phase_deg : float
        Phase margins, degrees (absolute).
    delay_rel, delay_abs : float
        Delay margin: max(delay_abs s, delay_rel·|baseline|).
    frequency_rel : float
        Frequencies (relative), also the crossing matching window.
    crossing_floor_db : float
        Crossings with |L| below this (dB) are not stored or compared.
    """

    gain_db: float = 0.1
    phase_deg: float = 0.5
    delay_rel: float = 0.02
    delay_abs: float = 1e-4
    frequency_rel: float = 0.02
    crossing_floor_db: float = -40.0

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not isinstance(v, int | float) or not math.isfinite(v):
                raise BaselineError(f"tolerance {f.name} must be a finite number; got {v!r}")
            if f.name != "crossing_floor_db" and v < 0:
                raise BaselineError(f"tolerance {f.name} must be ≥ 0; got {v!r}")
            object.__setattr__(self, f.name, float(v))

    def allowed(self, unit: str, base: float) -> float:
        """The largest |change| allowed for a value ``base`` in ``unit``."""
        if unit == "dB":
            return self.gain_db
        if unit == "deg":
            return self.phase_deg
        if unit == "s":
            return max(self.delay_abs, self.delay_rel * abs(base))
        if unit == "rad/s":
            return self.frequency_rel * abs(base)
        return 0.0


@value_object
@dataclass(frozen=True)
class BaselineMargin:
    """One stored margin: ``value`` in ``unit`` ('dB', 'deg', 's', 'rad/s'); None: not present."""

    name: str
    unit: str
    value: float | None


@value_object
@dataclass(frozen=True)
class BaselineCrossing:
    """One stored crossing: kind 'gain'/'phase', ω rad/s, |L| dB, margin (deg / dB)."""

    kind: str
    frequency: float
    magnitude_db: float
    margin: float


@value_object
@dataclass(frozen=True)
class BaselineLoop:
    """The stored results of one (slice, axis).

    Attributes
    ----------
    slice_name : str
        Slice label or ``t=…s`` name.
    t : float
        Flight time, s.
    axis : str
        Axis.
    status : str
        'pass', 'fail', 'unstable' or 'error'.
    stable : bool or None
        Closed-loop stability (None on error).
    error : str or None
        The error of a loop that could not be analysed.
    margins : tuple of BaselineMargin
        Stored margins (dB, deg, s, rad/s).
    crossings : tuple of BaselineCrossing
        Stored crossings (ω rad/s, |L| dB).
    """

    slice_name: str
    t: float
    axis: str
    status: str
    stable: bool | None = None
    error: str | None = None
    margins: tuple[BaselineMargin, ...] = ()
    crossings: tuple[BaselineCrossing, ...] = ()

    @property
    def key(self) -> tuple[str, str]:
        """(slice name, axis)."""
        return (self.slice_name, self.axis)


@value_object
@dataclass(frozen=True)
class Baseline:
    """A margin baseline of one vehicle.

    Attributes
    ----------
    vehicle : str
        Vehicle name.
    axes : tuple of str
        Axes stored.
    all_slices : bool
        Whether every slice was stored (otherwise a selection).
    tolerances : Tolerances
        How far each margin may move (dB, deg, s, relative).
    loops : tuple of BaselineLoop
        The stored results, one per (slice, axis).
    rocketlin_version : str
        Version that wrote the baseline.
    """

    vehicle: str
    axes: tuple[str, ...]
    all_slices: bool
    tolerances: Tolerances
    loops: tuple[BaselineLoop, ...]
    rocketlin_version: str = __version__


def _margins_of(result) -> tuple[BaselineMargin, ...]:
    rep = result.report
    out: list[BaselineMargin] = []

    def add(name, unit, value):
        out.append(BaselineMargin(name, unit, None if value is None else float(value)))

    cls = rep.classified
    if cls is not None:
        add("aero_gain_margin", "dB", cls.aero_gain_margin_db)
        add("aero_frequency", "rad/s", cls.aero_frequency)
        add("rigid_gain_margin", "dB", cls.rigid_gain_margin_db)
        add("rigid_gm_frequency", "rad/s", cls.rigid_gm_frequency)
        add("rigid_phase_margin", "deg", cls.rigid_phase_margin_deg)
        add("rigid_crossover_frequency", "rad/s",
            None if cls.rigid_crossover is None else cls.rigid_crossover.frequency)  # fmt: skip
        for m in cls.modes:
            if m.stabilisation == "none":
                add(f"{m.name}.no_lobe", "-", None)
                continue
            unit = "dB" if m.stabilisation == "gain" else "deg"
            add(f"{m.name}.{m.stabilisation}_stabilised", unit, m.margin)
            add(f"{m.name}.peak", "dB", m.peak_db)
            add(f"{m.name}.loaded_frequency", "rad/s", m.loaded_frequency)
            if m.stabilisation == "phase":
                add(f"{m.name}.lobe_gain_margin", "dB", m.gain_margin_db)
            if m.uncertainty > 0:
                add(f"{m.name}.worst_case", unit, m.worst_margin)
        add("high_frequency_flex.phase_margin", "deg", cls.flex.phase_margin_deg)
        add("high_frequency_flex.gain_margin", "dB", cls.flex.gain_margin_db)
    add("delay_margin", "s", rep.delay_margin)
    add("disk_gain_margin", "dB", None if rep.disk is None else rep.disk.gain_margin_db)
    add("disk_phase_margin", "deg", None if rep.disk is None else rep.disk.phase_margin_deg)
    return tuple(out)


def baseline_from_results(
    vehicle_name: str,
    results: Sequence,
    *,
    tolerances: Tolerances | None = None,
    all_slices: bool = True,
) -> Baseline:
    """A baseline of the SliceMargins ``results``.

    Parameters
    ----------
    vehicle_name : str
    results : sequence of SliceMargins
    tolerances : Tolerances, optional
    all_slices : bool
        The results cover every slice of the vehicle (a check then also fails on new slices).
    """
    tol = tolerances or Tolerances()
    loops = []
    for r in results:
        if r.report is None:
            loops.append(BaselineLoop(r.slice_name, float(r.t), r.axis, "error", error=r.error))
            continue
        cross = tuple(BaselineCrossing(c.kind, float(c.frequency), float(c.magnitude_db), float(c.margin))
                      for c in r.report.crossings.all if c.magnitude_db >= tol.crossing_floor_db)  # fmt: skip
        loops.append(BaselineLoop(r.slice_name, float(r.t), r.axis, "ok", bool(r.report.stable), None,
                                  _margins_of(r), cross))  # fmt: skip
    axes = tuple(dict.fromkeys(r.axis for r in results))
    return Baseline(vehicle_name, axes, bool(all_slices), tol, tuple(loops))


# ----------------------------------------------------------------------------- comparison
@value_object
@dataclass(frozen=True)
class DiffRow:
    """One compared item. ``status``: 'ok', 'MOVED', 'APPEARED', 'DISAPPEARED', 'STABILITY',
    'ERROR' or 'NOTE' (reported, does not fail).

    Attributes
    ----------
    slice_name : str
        Slice label or name.
    axis : str
        Axis.
    item : str
        The compared item (a margin name or a crossing).
    baseline : str
        Baseline value, as text with its unit.
    current : str
        Current value, as text with its unit.
    change : str
        The difference, as text.
    tolerance : str
        The tolerance applied, as text.
    status : str
        'ok', 'MOVED', 'APPEARED', 'DISAPPEARED', 'STABILITY', 'ERROR' or 'NOTE'.
    """

    slice_name: str
    axis: str
    item: str
    baseline: str
    current: str
    change: str
    tolerance: str
    status: str

    @property
    def failed(self) -> bool:
        """True when this row fails the check."""
        return self.status not in ("ok", "NOTE")


@value_object
@dataclass(frozen=True)
class BaselineDiff:
    """The result of :func:`compare_baseline`.

    Attributes
    ----------
    vehicle : str
        Vehicle name.
    rows : tuple of DiffRow
        Every compared item.
    """

    vehicle: str
    rows: tuple[DiffRow, ...] = field(default=())

    @property
    def passed(self) -> bool:
        """No row fails."""
        return not any(r.failed for r in self.rows)

    @property
    def changes(self) -> tuple[DiffRow, ...]:
        """The rows that fail or carry a note."""
        return tuple(r for r in self.rows if r.status != "ok")


def _fmt(v: float | None, unit: str) -> str:
    if v is None:
        return "none"
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    if unit == "s":
        return f"{v * 1e3:.3f} ms"
    return f"{v:.4g} {unit}" if unit == "rad/s" else f"{v:.3f} {unit}"


def _same_special(a: float, b: float) -> bool | None:
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    if math.isinf(a) or math.isinf(b):
        return a == b
    return None


def _compare_value(name, unit, a, b, tol: Tolerances, key) -> DiffRow:
    s, ax = key
    if a is None and b is None:
        return DiffRow(s, ax, name, "none", "none", "", "", "ok")
    if a is None:
        return DiffRow(s, ax, name, "none", _fmt(b, unit), "", "", "APPEARED")
    if b is None:
        return DiffRow(s, ax, name, _fmt(a, unit), "none", "", "", "DISAPPEARED")
    special = _same_special(a, b)
    allowed = tol.allowed(unit, a) if special is None else 0.0
    ok = special if special is not None else abs(b - a) <= allowed
    change = (
        ""
        if special is not None
        else (f"{(b - a) * 1e3:+.3f} ms" if unit == "s" else f"{b - a:+.3g} {unit}")
    )
    tol_txt = (
        ""
        if special is not None
        else (f"±{allowed * 1e3:.3g} ms" if unit == "s" else f"±{allowed:.3g} {unit}")
    )
    return DiffRow(
        s, ax, name, _fmt(a, unit), _fmt(b, unit), change, tol_txt, "ok" if ok else "MOVED"
    )


def _match_crossings(base: Sequence[BaselineCrossing], cur: Sequence[BaselineCrossing], rel: float):
    pairs = []
    for i, a in enumerate(base):
        for j, b in enumerate(cur):
            if a.kind != b.kind:
                continue
            d = abs(a.frequency - b.frequency)
            if d <= rel * max(a.frequency, b.frequency) + 1e-12:
                pairs.append((d / max(a.frequency, b.frequency, 1e-300), i, j))
    pairs.sort()
    used_a, used_b, out = set(), set(), []
    for _, i, j in pairs:
        if i not in used_a and j not in used_b:
            used_a.add(i)
            used_b.add(j)
            out.append((i, j))
    return (
        out,
        [i for i in range(len(base)) if i not in used_a],
        [j for j in range(len(cur)) if j not in used_b],
    )


def _crossing_name(c: BaselineCrossing) -> str:
    return f"{c.kind} crossover at {c.frequency:.4g} rad/s"


def _compare_loop(a: BaselineLoop, b: BaselineLoop, tol: Tolerances) -> list[DiffRow]:
    key = a.key
    rows: list[DiffRow] = []
    if a.status != b.status:
        return [DiffRow(*key, "analysis", a.status if a.error is None else f"error: {a.error}",
                        b.status if b.error is None else f"error: {b.error}", "", "", "ERROR")]  # fmt: skip
    if abs(a.t - b.t) > 1e-9 * max(1.0, abs(a.t)):
        rows.append(
            DiffRow(
                *key, "flight time", f"{a.t:g} s", f"{b.t:g} s", f"{b.t - a.t:+g} s", "0", "MOVED"
            )
        )
    if a.status == "error":
        return rows + [
            DiffRow(*key, "analysis", f"error: {a.error}", f"error: {b.error}", "", "", "ok")
        ]
    if a.stable != b.stable:
        word = {True: "stable", False: "UNSTABLE", None: "?"}
        rows.append(
            DiffRow(
                *key, "closed-loop stability", word[a.stable], word[b.stable], "", "", "STABILITY"
            )
        )
    else:
        rows.append(DiffRow(*key, "closed-loop stability", "stable" if a.stable else "UNSTABLE",
                            "stable" if b.stable else "UNSTABLE", "", "", "ok"))  # fmt: skip
    bm = {m.name: m for m in b.margins}
    am = {m.name: m for m in a.margins}
    for name, m in am.items():
        if name in bm:
            rows.append(_compare_value(name, m.unit, m.value, bm[name].value, tol, key))
        else:
            rows.append(DiffRow(*key, name, _fmt(m.value, m.unit), "absent", "", "", "DISAPPEARED"))
    for name, m in bm.items():
        if name not in am:
            rows.append(DiffRow(*key, name, "absent", _fmt(m.value, m.unit), "", "", "APPEARED"))
    floor = tol.crossing_floor_db
    cur = [c for c in b.crossings if c.magnitude_db >= floor]
    base = [c for c in a.crossings if c.magnitude_db >= floor]
    pairs, lost, new = _match_crossings(base, cur, tol.frequency_rel)
    for i, j in pairs:
        ca, cb = base[i], cur[j]
        unit = "deg" if ca.kind == "gain" else "dB"
        what = "PM" if ca.kind == "gain" else "GM"
        row = _compare_value(f"{_crossing_name(ca)} {what}", unit, ca.margin, cb.margin, tol, key)
        rows.append(row)
    for i in lost:
        c = base[i]
        near = c.magnitude_db < floor + _FLOOR_BAND_DB or c.frequency < _ROUNDOFF_FREQUENCY
        rows.append(DiffRow(*key, _crossing_name(c), f"|L| {c.magnitude_db:.2f} dB", "absent", "", "",
                            "NOTE" if near else "DISAPPEARED"))  # fmt: skip
    for j in new:
        c = cur[j]
        near = c.magnitude_db < floor + _FLOOR_BAND_DB or c.frequency < _ROUNDOFF_FREQUENCY
        rows.append(DiffRow(*key, _crossing_name(c), "absent", f"|L| {c.magnitude_db:.2f} dB", "", "",
                            "NOTE" if near else "APPEARED"))  # fmt: skip
    return rows


def compare_baseline(baseline: Baseline, results: Sequence) -> BaselineDiff:
    """Compare recomputed SliceMargins ``results`` against ``baseline`` (module docstring).

    The current results are stored with the baseline's tolerances and compared loop by loop,
    matched by (slice name, axis).

    Parameters
    ----------
    baseline : Baseline
        The stored baseline.
    results : sequence of SliceMargins
        The recomputed margins.

    Returns
    -------
    BaselineDiff
        Every compared row.
    """
    current = baseline_from_results(baseline.vehicle, results, tolerances=baseline.tolerances)
    cur = {lp.key: lp for lp in current.loops}
    rows: list[DiffRow] = []
    seen = set()
    for lp in baseline.loops:
        if lp.key not in cur:
            rows.append(
                DiffRow(*lp.key, "loop", f"t = {lp.t:g} s", "absent", "", "", "DISAPPEARED")
            )
            continue
        seen.add(lp.key)
        rows += _compare_loop(lp, cur[lp.key], baseline.tolerances)
    for key, lp in cur.items():
        if key not in seen and key not in {b.key for b in baseline.loops}:
            rows.append(DiffRow(*key, "loop", "absent", f"t = {lp.t:g} s", "", "",
                                "APPEARED" if baseline.all_slices else "NOTE"))  # fmt: skip
    return BaselineDiff(baseline.vehicle, tuple(rows))


def diff_table_text(diff: BaselineDiff, *, all_rows: bool = False) -> str:
    """The diff as an aligned text table (only changed rows unless ``all_rows``) and a verdict.

    Parameters
    ----------
    diff : BaselineDiff
        The comparison.
    all_rows : bool
        Show unchanged rows too.

    Returns
    -------
    str
        Multi-line text.
    """
    rows = diff.rows if all_rows else diff.changes
    lines = []
    if rows:
        table = [("slice", "axis", "item", "baseline", "current", "change", "tolerance", "status")]
        table += [
            (r.slice_name, r.axis, r.item, r.baseline, r.current, r.change, r.tolerance, r.status)
            for r in rows
        ]
        widths = [max(len(t[i]) for t in table) for i in range(8)]
        for k, t in enumerate(table):
            lines.append("  ".join(c.ljust(w) for c, w in zip(t, widths, strict=True)).rstrip())
            if k == 0:
                lines.append("-" * len(lines[0]))
    n_fail = sum(r.failed for r in diff.rows)
    loops = len({(r.slice_name, r.axis) for r in diff.rows})
    if n_fail:
        lines.append(f"baseline check FAILED: {n_fail} change(s) beyond tolerance in {diff.vehicle}"
                     f" ({len(diff.rows)} items compared over {loops} loops)")  # fmt: skip
    else:
        lines.append(f"baseline check passed: {len(diff.rows)} items over {loops} loops of {diff.vehicle}"
                     " within tolerance")  # fmt: skip
    return "\n".join(lines) + "\n"


# ----------------------------------------------------------------------------- files
def _document(b: Baseline, *, toml: bool) -> dict[str, Any]:
    loops = []
    for lp in b.loops:
        d: dict[str, Any] = {
            "slice": lp.slice_name,
            "t": lp.t,
            "axis": lp.axis,
            "status": lp.status,
        }
        if lp.status == "error":
            d["error"] = lp.error or ""
        else:
            d["stable"] = bool(lp.stable)
            ms = []
            for m in lp.margins:
                e: dict[str, Any] = {"name": m.name, "unit": m.unit}
                if m.value is not None or not toml:
                    e["value"] = m.value
                ms.append(e)
            d["margins"] = ms
            d["crossings"] = [asdict(c) for c in lp.crossings]
        loops.append(d)
    return {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "rocketlin_version": b.rocketlin_version,
        "vehicle": b.vehicle,
        "axes": list(b.axes),
        "all_slices": b.all_slices,
        "tolerances": asdict(b.tolerances),
        "loops": loops,
    }


def _kind(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix not in (".toml", ".json"):
        raise BaselineError(f"baseline file {str(path)!r}: the name must end in .toml or .json")
    return suffix[1:]


def write_baseline(baseline: Baseline, path: str | os.PathLike) -> Path:
    """Write ``baseline`` as TOML or JSON (by the file's suffix); returns the path.

    Parameters
    ----------
    baseline : Baseline
        The baseline to write.
    path : str or path-like
        Target file; ``.toml`` or ``.json`` picks the format.

    Returns
    -------
    Path
        The file written.
    """
    import tomli_w

    p = Path(path)
    kind = _kind(p)
    doc = _document(baseline, toml=kind == "toml")
    if kind == "toml":
        text = (
            "# rocketlin margin baseline: `rocketlin baseline check VEHICLE THIS_FILE`\n"
            + tomli_w.dumps(doc)
        )
    else:
        text = json.dumps(json_safe(doc), indent=1, allow_nan=False) + "\n"
    if p.parent and not p.parent.exists():
        p.parent.mkdir(parents=True, exist_ok=True)
    tmp = p.with_name(f".{p.name}.tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(p)
    return p


def _req(d, key: str, where: str, types):
    if not isinstance(d, dict):
        raise BaselineError(f"{where}: expected a table, got {type(d).__name__}")
    if key not in d:
        raise BaselineError(f"{where}: missing key {key!r}")
    v = d[key]
    tt = types if isinstance(types, tuple) else (types,)
    if not isinstance(v, tt) or (isinstance(v, bool) and bool not in tt):
        names = " or ".join(t.__name__ for t in tt)
        raise BaselineError(f"{where}.{key}: expected {names}, got {type(v).__name__} {v!r}")
    return v


def read_baseline(path: str | os.PathLike) -> Baseline:
    """Read a baseline file written by :func:`write_baseline`.

    Parameters
    ----------
    path : str or path-like
        A ``.toml`` or ``.json`` baseline file.

    Returns
    -------
    Baseline
        The baseline.

    Raises
    ------
    BaselineError
        Missing file, wrong suffix, not a rocketlin baseline, unknown format version, or a
        malformed entry (named by its key path).
    """
    p = Path(path)
    kind = _kind(p)
    if not p.is_file():
        raise BaselineError(f"baseline file {str(p)!r} not found")
    text = p.read_text(encoding="utf-8")
    try:
        doc = tomllib.loads(text) if kind == "toml" else from_json_safe(json.loads(text))
    except (tomllib.TOMLDecodeError, json.JSONDecodeError) as exc:
        raise BaselineError(
            f"baseline file {str(p)!r} is not valid {kind.upper()}: {exc}"
        ) from None
    where = str(p)
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise BaselineError(f"{where}: not a rocketlin baseline (format = {FORMAT!r} expected)")
    version = doc.get("format_version")
    if version == 1:
        raise BaselineError(
            f"{where}: format_version 1 baselines hold mode margins read in bands around the data"
            f" frequencies; format_version {FORMAT_VERSION} judges each mode at its own lobe in the"
            " loop, so the two cannot be compared. Re-save the baseline with `rocketlin baseline"
            f" save VEHICLE -o {p.name}` (after checking the new margins) and review the diff in"
            " version control"
        )
    if version != FORMAT_VERSION:
        raise BaselineError(f"{where}: format_version {version!r} is not {FORMAT_VERSION}")
    tol_doc = _req(doc, "tolerances", where, dict)
    known = {f.name for f in fields(Tolerances)}
    unknown = sorted(set(tol_doc) - known)
    if unknown:
        raise BaselineError(f"{where}.tolerances: unknown keys {unknown}; known {sorted(known)}")
    tol = Tolerances(**tol_doc)
    loops = []
    for i, d in enumerate(_req(doc, "loops", where, list)):
        w = f"{where}.loops[{i}]"
        if not isinstance(d, dict):
            raise BaselineError(f"{w}: expected a table")
        status = _req(d, "status", w, str)
        if status not in ("ok", "error"):
            raise BaselineError(f"{w}.status: expected 'ok' or 'error', got {status!r}")
        common = (
            _req(d, "slice", w, str),
            float(_req(d, "t", w, (int, float))),
            _req(d, "axis", w, str),
        )
        if status == "error":
            loops.append(BaselineLoop(*common, "error", error=str(d.get("error", ""))))
            continue
        margins = []
        for k, m in enumerate(_req(d, "margins", w, list)):
            wm = f"{w}.margins[{k}]"
            value = m.get("value") if isinstance(m, dict) else None
            if value is not None and (
                isinstance(value, bool) or not isinstance(value, int | float)
            ):
                raise BaselineError(f"{wm}.value: expected a number, got {value!r}")
            margins.append(BaselineMargin(_req(m, "name", wm, str), _req(m, "unit", wm, str),
                                          None if value is None else float(value)))  # fmt: skip
        crossings = []
        for k, c in enumerate(d.get("crossings", [])):
            wc = f"{w}.crossings[{k}]"
            crossings.append(BaselineCrossing(_req(c, "kind", wc, str),
                                              *(float(_req(c, x, wc, (int, float)))
                                                for x in ("frequency", "magnitude_db", "margin"))))  # fmt: skip
        loops.append(BaselineLoop(*common, "ok", bool(_req(d, "stable", w, bool)), None,
                                  tuple(margins), tuple(crossings)))  # fmt: skip
    return Baseline(
        vehicle=_req(doc, "vehicle", where, str),
        axes=tuple(_req(doc, "axes", where, list)),
        all_slices=bool(doc.get("all_slices", True)),
        tolerances=tol,
        loops=tuple(loops),
        rocketlin_version=str(doc.get("rocketlin_version", "")),
    )
