"""Tables of margin results, shared by the HTML and PDF reports, the CSV file and the terminal.

* the **summary row** of one (slice, axis): aero GM, rigid GM, rigid PM, delay margin, worst
  bending/slosh margin, disk margin and stability, each cell judged by the matching criterion
  verdict of the analysis (:class:`~rocketlin.analysis.CriterionVerdict`);
* the **classified margin table** of one loop: every classified margin with its frequency, the
  requirement and the verdict, then the stability line.

A closed loop that is not stable fails every criterion (the analysis layer's rule): its numbers
are shown, marked descriptive. No matplotlib here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._frozen import value_object
from ..plot.quantities import quantity, worst_mode_verdict

__all__ = [
    "criteria_items",
    "Cell",
    "MarginRow",
    "SUMMARY_COLUMNS",
    "summary_cells",
    "margin_rows",
    "crossing_notes",
    "CROSSINGS_NOTE",
    "format_value",
    "status_of",
    "status_counts",
    "STATUSES",
]

STATUSES: tuple[str, ...] = ("pass", "fail", "unstable", "error")
"""The statuses of a loop (:func:`status_of`), best first."""

SUMMARY_COLUMNS: tuple[str, ...] = (
    "aero GM",
    "rigid GM",
    "rigid PM",
    "delay margin",
    "worst flex/slosh",
    "disk GM",
    "stability",
)


@value_object
@dataclass(frozen=True)
class Cell:
    """One table cell: ``text``, ``passed`` (None: not judged) and a tooltip ``note``.

    Attributes
    ----------
    text : str
        The shown text (value with its unit).
    passed : bool or None
        Verdict colouring the cell (None: not judged).
    note : str
        Tooltip.
    """

    text: str
    passed: bool | None = None
    note: str = ""


@value_object
@dataclass(frozen=True)
class MarginRow:
    """One line of the classified margin table.

    Attributes
    ----------
    item : str
        'aero gain margin', 'rigid phase margin', a mode name, …
    kind : str
        'rigid', 'aero', 'bending (gain)', 'slosh (phase)', 'delay', 'disk', 'stability'.
    value : float or None
        In ``unit``; None where the item does not exist.
    unit : str
    frequency : float or None
        rad/s where the margin is attained.
    required : float or None
        Required value, in ``unit``.
    passed : bool or None
        None where not judged (or 'n/a').
    note : str
    status : str
        'pass', 'fail', 'n/a' or '' (not judged).
    """

    item: str
    kind: str
    value: float | None
    unit: str
    frequency: float | None
    required: float | None
    passed: bool | None
    note: str = ""
    status: str = ""


def special_value_text(value: float | None) -> str | None:
    """The report's text for a value that is not a finite number ('—' None, 'n/a' NaN, '∞', '−∞'),
    or None for a finite one (the one missing-value rule of every report table)."""
    if value is None:
        return "—"
    v = float(value)
    if np.isnan(v):
        return "n/a"
    if np.isinf(v):
        return "∞" if v > 0 else "−∞"
    return None


def format_value(value: float | None, unit: str) -> str:
    """A margin as text: dB and deg with one decimal, s in ms, '—' for None."""
    special = special_value_text(value)
    if special is not None:
        return special
    v = float(value)
    if unit == "s":
        return f"{v * 1e3:.1f} ms"
    if unit == "dB":
        return f"{v:.2f} dB"
    if unit == "deg":
        return f"{v:.1f}°"
    if unit == "rad/s":
        return f"{v:.4g} rad/s"
    return f"{v:g}"


def status_of(result) -> str:
    """'error', 'unstable', 'fail' or 'pass' for one SliceMargins.

    Parameters
    ----------
    result : SliceMargins
        One loop's margins.

    Returns
    -------
    str
        The status.
    """
    if result.report is None:
        return "error"
    if not result.report.stable:
        return "unstable"
    return "pass" if result.report.passed else "fail"


def status_counts(results) -> dict[str, int]:
    """Number of results of each status, in :data:`STATUSES` order (zeros included)."""
    statuses = [status_of(r) for r in results]
    return {k: statuses.count(k) for k in STATUSES}


def _cell(result, name: str) -> Cell:
    q = quantity(name)
    v = q.verdict(result)
    value = q.value(result)
    text = format_value(value, q.unit)
    note = ""
    if v is not None:
        note = f"required ≥ {format_value(v.required, q.unit)}" + (f"; {v.note}" if v.note else "")
    elif value is None:
        note = "not present in this loop"
    if v is not None and v.status == "n/a":
        return Cell("n/a", None, note)
    if v is not None and v.status == "descriptive":
        return Cell(text, None, note)
    return Cell(text, None if v is None else v.passed, note)


def summary_cells(result) -> tuple[Cell, ...]:
    """The summary row of one SliceMargins, in :data:`SUMMARY_COLUMNS` order.

    Parameters
    ----------
    result : SliceMargins
        One loop's margins.

    Returns
    -------
    tuple of Cell
        One cell per column.
    """
    rep = result.report
    if rep is None:
        return tuple(Cell("—") for _ in SUMMARY_COLUMNS[:-1]) + (
            Cell("ERROR", False, result.error or ""),
        )
    cells = [_cell(result, n) for n in ("aero_gain_margin", "rigid_gain_margin", "rigid_phase_margin",
                                        "delay_margin")]  # fmt: skip
    w = worst_mode_verdict(result)
    if w is None:
        cells.append(Cell("—", None, "no bending or slosh modes"))
    else:
        mode, kind = w.name.rsplit(".", 1)
        cells.append(Cell(f"{mode} {format_value(w.value, w.unit)}",
                          None if w.status == "descriptive" else w.passed,
                          f"{kind.replace('_', ' ')}; required ≥ {format_value(w.required, w.unit)}"))  # fmt: skip
    cells.append(_cell(result, "disk_gain_margin"))
    cert = rep.certificate
    if rep.stable:
        cells.append(
            Cell("stable", True, f"Nyquist N = {cert.encirclements}, P = {cert.open_loop_unstable}")
        )
    else:
        cells.append(Cell(f"UNSTABLE ({cert.eigen_unstable} RHP pole{'s' if cert.eigen_unstable != 1 else ''})",
                          False, f"Z = N + P = {cert.encirclements} + {cert.open_loop_unstable}"))  # fmt: skip
    return tuple(cells)


def _verdict(rep, name):
    return next((v for v in rep.verdicts if v.name == name), None)


def margin_rows(result) -> tuple[MarginRow, ...]:
    """The classified margin table of one SliceMargins (module docstring); empty on error.

    Parameters
    ----------
    result : SliceMargins
        One loop's margins.

    Returns
    -------
    tuple of MarginRow
        One row per item.
    """
    rep = result.report
    if rep is None:
        return ()
    rows: list[MarginRow] = []
    cls = rep.classified

    def add(item, kind, value, unit, freq, vname, note=""):
        v = _verdict(rep, vname) if vname else None
        notes = "; ".join(x for x in (note, v.note if v is not None else "") if x)
        status = "" if v is None else v.status
        rows.append(MarginRow(item, kind, None if value is None else float(value), unit,
                              None if freq is None else float(freq),
                              None if v is None else float(v.required),
                              None if v is None or status in ("n/a", "descriptive")
                              else bool(v.passed), notes,
                              status))  # fmt: skip

    if cls is not None:
        for u in cls.instability:  # an unstable loop explains itself first
            rows.append(MarginRow("unstable pole", f"cause: {u.item}", float(u.pole.real), "1/s",
                                  u.frequency, None, False, u.explanation, "fail"))  # fmt: skip
        add("aero gain margin", "aero", cls.aero_gain_margin_db, "dB", cls.aero_frequency,
            "aero_gain_margin", "gain reduction")  # fmt: skip
        add("rigid gain margin", "rigid", cls.rigid_gain_margin_db, "dB", cls.rigid_gm_frequency,
            "rigid_gain_margin", "gain increase")  # fmt: skip
        rx = cls.rigid_crossover
        add("rigid phase margin", "rigid", cls.rigid_phase_margin_deg, "deg",
            None if rx is None else rx.frequency, "rigid_phase_margin")  # fmt: skip
        if _verdict(rep, "rigid_crossover") is not None:  # the phase's minimum crossover
            add("rigid crossover", "rigid", None if rx is None else rx.frequency, "rad/s",
                None if rx is None else rx.frequency, "rigid_crossover")  # fmt: skip
        for m in cls.modes:
            if m.stabilisation == "none":
                add(m.name, f"{m.kind} (no lobe)", None, "dB", None, f"{m.name}.gain_stabilised",
                    f"data ω = {m.frequency:.4g} rad/s")  # fmt: skip
                continue
            unit = "dB" if m.stabilisation == "gain" else "deg"
            where = (f"loaded ω = {m.loaded_frequency:.4g} rad/s ({m.loaded_frequency / (2 * np.pi):.3g} Hz,"
                     f" data {m.frequency:.4g}), lobe {m.band[0]:.4g}–{m.band[1]:.4g} rad/s,"
                     f" peak {m.peak_db:.1f} dB at {m.peak_frequency:.4g}")  # fmt: skip
            value = m.worst_margin if m.uncertainty > 0 else m.margin
            add(m.name, f"{m.kind} ({m.stabilisation})", value, unit, m.margin_frequency,
                f"{m.name}.{m.stabilisation}_stabilised", where)  # fmt: skip
            if m.stabilisation == "phase" and np.isfinite(m.gain_margin_db):
                add(f"{m.name} lobe GM", f"{m.kind} (phase)", m.gain_margin_db, "dB", None,
                    f"{m.name}.lobe_gain_margin")  # fmt: skip
        f = cls.flex
        if f.phase_margin_deg is not None:
            add("high-frequency flex PM", "flex", f.phase_margin_deg, "deg", f.phase_frequency,
                "high_frequency_flex.phase_margin")  # fmt: skip
        if f.gain_margin_db is not None:
            add("high-frequency flex GM", "flex", f.gain_margin_db, "dB", f.gain_frequency,
                "high_frequency_flex.gain_margin")  # fmt: skip
    add("delay margin", "delay", rep.delay_margin, "s",
        None if not np.isfinite(rep.delay_margin_frequency) else rep.delay_margin_frequency,
        "delay_margin")  # fmt: skip
    disk = rep.disk
    add("disk gain margin", "disk", None if disk is None else disk.gain_margin_db, "dB",
        None if disk is None or not np.isfinite(disk.frequency) else disk.frequency, "disk_gain_margin")  # fmt: skip
    add("disk phase margin", "disk", None if disk is None else disk.phase_margin_deg, "deg",
        None if disk is None or not np.isfinite(disk.frequency) else disk.frequency, "")  # fmt: skip
    cert = rep.certificate
    add("closed-loop stability", "stability", float(cert.eigen_unstable), "RHP poles", None,
        "closed_loop_stable",
        f"Nyquist Z = N + P = {cert.encirclements} + {cert.open_loop_unstable} = {cert.nyquist_unstable};"
        f" eigenvalues {cert.eigen_unstable} unstable"
        + ("" if cert.certified else "; Nyquist count not certified"))  # fmt: skip
    return tuple(rows)


CROSSINGS_NOTE: str = (
    "A phase crossing's GM is −|L| at that phase crossover. A gain-stabilised mode's margin in the"
    " classified table is −|L| at its lobe's peak, whatever the phase there (the gain increase that"
    " would lift the lobe to 0 dB), and with a frequency uncertainty the worst over the shifted"
    " mode: it is never larger than the GM of a phase crossover inside the same lobe."
)
"""Why a mode's classified margin and the GM of its phase crossing differ (slice pages)."""


def crossing_notes(result) -> tuple[str, ...]:
    """One note per crossing of ``result`` (in ``report.crossings.all`` order), else empty.

    A phase crossover classified to a mode gets the mode's own margin beside it and which of
    the two definitions of :data:`CROSSINGS_NOTE` each number is, so one mode showing two
    numbers on one page is explained where the second one appears.

    Parameters
    ----------
    result : SliceMargins

    Returns
    -------
    tuple of str
    """
    rep = result.report
    if rep is None:
        return ()
    crossings = rep.crossings.all
    cls = rep.classified
    if cls is None:
        return ("",) * len(crossings)
    modes = {m.name: m for m in cls.modes}
    notes = []
    for c, k in zip(crossings, cls.categories, strict=False):
        m = modes.get(k)
        if m is None or c.kind != "phase" or m.stabilisation == "none":
            notes.append("")
            continue
        if m.stabilisation == "gain":
            text = (f"−|L| here; mode margin {m.margin:.2f} dB is −|L| at the lobe peak"
                    f" ({m.peak_frequency:.4g} rad/s)")  # fmt: skip
            if m.uncertainty > 0 and np.isfinite(m.worst_margin):
                text += f"; worst ±{100 * m.uncertainty:g} %: {m.worst_margin:.2f} dB"
        else:
            text = f"−|L| here; lobe GM {m.gain_margin_db:.2f} dB is the least of the lobe's"
            text += " crossovers"
        notes.append(text)
    return tuple(notes)


def criteria_items(criteria) -> list[tuple[str, str]]:
    """The vehicle's criteria as (name, text) rows for the report's criteria tables.

    Numbers print with ``:g``; the crossover floors as ``start–end s: ≥ ω rad/s``; the
    time-domain limits as ``name ≤ value`` (SI); empty ones as "none".
    """
    from dataclasses import fields

    rows = []
    for f in fields(criteria):
        v = getattr(criteria, f.name)
        if f.name == "min_crossover":
            text = "; ".join(
                f"{c.start:g}–{c.end:g} s: ≥ {c.omega:g} rad/s"
                + (f" ({c.label})" if c.label else "")
                for c in v
            )
        elif f.name == "time_domain":
            text = ", ".join(f"{k} ≤ {x:g}" for k, x in v.active.items())
        elif isinstance(v, int | float):
            text = f"{v:g}"
        else:
            text = str(v)
        rows.append((f.name, text or "none"))
    return rows
