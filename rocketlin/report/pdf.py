"""``report.pdf``: one page size (A4 landscape), a title page, tables, the figures, page numbers.

Pages, in order: the title page (vehicle, vehicle file and its SHA-256, rocketlin version, date,
verdict, criteria), the summary table, the index figures (margins against time, gain schedule,
Nichols overlays), then per slice its tables page(s) — model summary, and per axis the loop
facts, classified margins, crossings and least-damped closed-loop poles — followed by its figures,
and last the extra sections. Every page carries a header (vehicle, what the page shows) and a
footer (page k of n, rocketlin version).

The figures are the PNG images the HTML pages embed (:mod:`rocketlin.report.render`), placed
whole on their page: each chart is drawn once for both outputs, and its PNG data is copied into
the PDF as it is (:mod:`rocketlin.report.pdfdoc`: no matplotlib, no re-encoding). Tables are
text in the charts' font (searchable and selectable in a PDF viewer), columns measured from the
font's own widths, pass in green and violations in red.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import __version__
from ..plot._mpl import FAIL_COLOUR, PASS_COLOUR
from .pdfdoc import PdfDocument
from .tables import (
    SUMMARY_COLUMNS,
    criteria_items,
    crossing_notes,
    format_value,
    margin_rows,
    status_counts,
    summary_cells,
)

__all__ = ["PAGE_SIZE", "write_pdf", "file_digest"]

PAGE_SIZE: tuple[float, float] = (11.69, 8.27)
"""A4 landscape, inches: every page of report.pdf."""

_FONT = 7.0  # pt, table text
_PITCH = 1.32 * _FONT / 72.0  # in, row pitch of a table
_TOP, _BOTTOM = 0.90, 0.07  # page fractions framing the content
_ROWS_PER_PAGE = int((_TOP - _BOTTOM) * PAGE_SIZE[1] / _PITCH) - 2

_Page = Callable[[object], None]  # draws on a PdfPage


@dataclass(frozen=True)
class _Table:
    title: str
    columns: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    verdicts: tuple[tuple[bool | None, ...], ...] = ()  # per cell: True green, False red
    left: tuple[int, ...] = (0,)  # left-aligned columns

    def height(self) -> int:
        """Lines used: title, header, rows, gap."""
        return len(self.rows) + 3


def file_digest(path: str | Path | None) -> str:
    """SHA-256 of a file as hex, or '—' when there is none to read."""
    if not path:
        return "—"
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return "—"


_W_PT, _H_PT = PAGE_SIZE[0] * 72.0, PAGE_SIZE[1] * 72.0
_GREY = (0.4, 0.4, 0.4)
_INK = (0.13, 0.13, 0.13)


def _rgb(hex_colour: str) -> tuple[float, float, float]:
    h = hex_colour.lstrip("#")
    return tuple(int(h[k : k + 2], 16) / 255.0 for k in (0, 2, 4))  # type: ignore[return-value]


def _text(page, xf: float, yf: float, text: str, size: float, *, bold: bool = False,
          colour=(0.0, 0.0, 0.0), align: str = "left") -> None:  # fmt: skip
    """One line with its top at page fractions (xf, yf) (matplotlib's ``va='top'``)."""
    face = "bold" if bold else "regular"
    page.text(xf * _W_PT, yf * _H_PT - page.ascent(size, face), text, size, face=face,
              colour=colour, align=align)  # fmt: skip


def _draw_table(page, table: _Table, x: float, y: float) -> float:
    """Draw ``table`` with its top-left corner at page fractions (x, y); returns the new y."""
    pitch = _PITCH * 72.0 / _H_PT  # page fraction per row
    _text(page, x, y, table.title, _FONT + 1.5, bold=True)
    y -= 1.2 * pitch
    n_cols = len(table.columns)
    pad = page.text_width("   ", _FONT)
    widths = []
    for j in range(n_cols):
        w = page.text_width(table.columns[j], _FONT, "bold")
        for i, r in enumerate(table.rows):
            bold = bool(table.verdicts) and table.verdicts[i][j] is False
            w = max(w, page.text_width(r[j], _FONT, "bold" if bold else "regular"))
        widths.append(w + pad)
    # a table wider than the page (long notes) is set in a smaller type, never cut at the edge
    size = _FONT * min(1.0, (1.0 - 2.0 * x) * _W_PT / sum(widths))
    widths = [w * size / _FONT for w in widths]
    pad *= size / _FONT
    xs = np.concatenate([[x * _W_PT], x * _W_PT + np.cumsum(widths)])
    total = float(xs[-1] - xs[0])
    header = any(table.columns)
    first = 1.25 if header else 0.25  # rows start below the header and its rule
    y_rule = (y - (1.12 if header else 0.12) * pitch) * _H_PT
    page.line(xs[0], y_rule, xs[0] + total, y_rule)
    for j, head in enumerate(table.columns):
        left = j in table.left
        fx = (xs[j] if left else xs[j + 1] - pad) / _W_PT
        align = "left" if left else "right"
        _text(page, fx, y, head, size, bold=True, align=align)
        for i, row in enumerate(table.rows):
            v = table.verdicts[i][j] if table.verdicts else None
            colour = _INK if v is None else _rgb(PASS_COLOUR if v else FAIL_COLOUR)
            _text(page, fx, y - (i + first) * pitch, row[j], size, bold=v is False,
                  colour=colour, align=align)  # fmt: skip
    return y - (len(table.rows) + first + 1.0) * pitch


def _frame(page, header: str, number: int, n_pages: int, vehicle_name: str) -> None:
    _text(page, 0.03, 0.965, vehicle_name, 9, bold=True)
    _text(page, 0.97, 0.965, header, 9, align="right")
    page.line(0.03 * _W_PT, 0.94 * _H_PT, 0.97 * _W_PT, 0.94 * _H_PT)
    page.line(0.03 * _W_PT, 0.045 * _H_PT, 0.97 * _W_PT, 0.045 * _H_PT)
    _text(page, 0.03, 0.03, f"rocketlin {__version__} stability margin report", 7, colour=_GREY)
    _text(page, 0.97, 0.03, f"page {number} of {n_pages}", 7, colour=_GREY, align="right")


def _image_page(png: bytes) -> _Page:
    def draw(page) -> None:
        w, h = page.doc.image_size(png)
        box_w, box_h = 0.94 * _W_PT, (_TOP - _BOTTOM + 0.02) * _H_PT
        scale = min(box_w / w, box_h / h)
        ww, hh = w * scale, h * scale
        page.image(png, (_W_PT - ww) / 2, _BOTTOM * _H_PT + ((_TOP + 0.02 - _BOTTOM) * _H_PT - hh) / 2,
                   ww, hh)  # fmt: skip

    return draw


def _tables_pages(tables: Sequence[_Table], intro: Sequence[str] = ()) -> list[_Page]:
    """Tables flowed over as many pages as they need (a long table is split)."""
    pages: list[list] = [[]]
    used = len(intro) + (1 if intro else 0)
    for t in tables:
        rows = list(t.rows)
        verdicts = list(t.verdicts)
        while True:
            room = _ROWS_PER_PAGE - used - 3
            if room < min(4, len(rows)) and pages[-1]:
                pages.append([])
                used = 0
                continue
            take = max(room, 1)
            part = _Table(t.title if len(rows) == len(t.rows) else f"{t.title} (continued)",
                          t.columns, tuple(rows[:take]), tuple(verdicts[:take]), t.left)  # fmt: skip
            pages[-1].append(part)
            used += part.height()
            rows, verdicts = rows[take:], verdicts[take:]
            if not rows:
                break
            pages.append([])
            used = 0
    out = []
    for k, group in enumerate(pages):

        def draw(page, group=group, first=(k == 0)) -> None:
            y = _TOP
            if first and intro:
                for line in intro:
                    _text(page, 0.03, y, line, _FONT + 1)
                    y -= 1.4 * _PITCH * 72.0 / _H_PT
                y -= _PITCH * 72.0 / _H_PT
            for t in group:
                y = _draw_table(page, t, 0.03, y)

        out.append(draw)
    return out


# ------------------------------------------------------------------ table contents
def _summary_table(results) -> _Table:
    rows, verdicts = [], []
    for r in results:
        cells = summary_cells(r)
        rows.append((r.slice_name, f"{r.t:g}", r.axis, *(c.text for c in cells)))
        verdicts.append((None, None, None, *(c.passed for c in cells)))
    return _Table("Summary: one line per loop (green: criterion met, red: violated)",
                  ("slice", "t [s]", "axis", *SUMMARY_COLUMNS), tuple(rows), tuple(verdicts),
                  left=(0, 2))  # fmt: skip


def _margins_table(result) -> _Table:
    rows, verdicts = [], []
    for m in margin_rows(result):
        if m.unit == "RHP poles":
            val, req = f"{int(m.value)} RHP", "0 RHP"
        else:
            val = format_value(m.value, m.unit)
            req = "" if m.required is None else f"≥ {format_value(m.required, m.unit)}"
        verdict = {True: "pass", False: "FAIL", None: ""}[m.passed]
        freq = "" if m.frequency is None else f"{m.frequency:.4g}"
        rows.append((m.item, m.kind, val, freq, req, verdict, m.note[:90]))
        verdicts.append((None, None, m.passed, None, None, m.passed, None))
    return _Table(f"{result.axis}: classified margins",
                  ("item", "kind", "margin", "at [rad/s]", "required", "verdict", "note"),
                  tuple(rows), tuple(verdicts), left=(0, 1, 6))  # fmt: skip


def _crossings_table(result) -> _Table:
    rep = result.report
    crossings = rep.crossings.all
    cats = getattr(rep.classified, "categories", None) or ("",) * len(crossings)
    rows = []
    notes = crossing_notes(result) or ("",) * len(crossings)
    for c, k, n in zip(crossings, cats, notes, strict=False):
        margin = f"PM {c.margin:.1f}°" if c.kind == "gain" else f"GM {c.margin:.2f} dB"
        rows.append((c.kind, f"{c.frequency:.5g}", f"{c.frequency / (2 * np.pi):.4g}",
                     f"{c.magnitude_db:.2f}", f"{c.phase_deg:.1f}", margin, str(k), n))  # fmt: skip
    title = f"{result.axis}: every crossing" + (
        "" if rep.crossings.certified else " (search not certified complete)"
    )
    if any(notes):
        title += " — a phase crossing's GM is −|L| there; a mode's classified margin is −|L| at its lobe peak"
    return _Table(title, ("kind", "ω [rad/s]", "f [Hz]", "|L| [dB]", "∠L [deg]", "margin", "class", "note"),
                  tuple(rows), left=(0, 6, 7))  # fmt: skip


def _poles_table(result, limit: int = 10) -> _Table:
    p = np.asarray(result.report.certificate.closed_loop_poles, dtype=complex)
    p = p[p.imag >= 0]
    wn = np.abs(p)
    zeta = np.where(wn > 0, -p.real / np.where(wn > 0, wn, 1.0), -np.sign(p.real))
    order = np.argsort(zeta)[:limit]
    rows = tuple(
        (f"{p[i].real:.4g} + {p[i].imag:.4g}j", f"{wn[i]:.4g}", f"{wn[i] / (2 * np.pi):.4g}",
         f"{zeta[i]:.4g}") for i in order
    )  # fmt: skip
    verdicts = tuple((False if p[i].real > 0 else None, None, None, None) for i in order)
    return _Table(f"{result.axis}: the {len(order)} least damped of {p.size} closed-loop poles"
                  " (upper half plane, Padé states of the delay included)",
                  ("pole [rad/s]", "ω_n [rad/s]", "f_n [Hz]", "ζ"), rows, verdicts, left=(0,))  # fmt: skip


def _facts_table(title: str, facts) -> _Table:
    return _Table(title, ("", ""), tuple((k, v) for k, v in facts), left=(0, 1))


def _title_page(vehicle, results, created: str, verdicts=()) -> _Page:
    counts = status_counts(results)
    ok = bool(results) and counts["pass"] == len(results) and all(v[0] for v in verdicts)

    def draw(page) -> None:
        _text(page, 0.06, 0.80, f"{vehicle.name}", 26, bold=True)
        _text(page, 0.06, 0.72, "TVC stability margin report", 16)
        if getattr(vehicle, "description", ""):
            _text(page, 0.06, 0.665, vehicle.description[:160], 9, colour=(0.3, 0.3, 0.3))
        verdict = (f"{counts['pass']} of {len(results)} loops meet every criterion"
                   + ("" if ok else " — criteria violated"))  # fmt: skip
        colour = _rgb(PASS_COLOUR if ok else FAIL_COLOUR)
        _text(page, 0.06, 0.60, verdict, 13, bold=True, colour=colour)
        for k, (passed, text) in enumerate(verdicts):
            _text(page, 0.06, 0.575 - 0.02 * k, text[:110], 10,
                  colour=_rgb(PASS_COLOUR if passed else FAIL_COLOUR))  # fmt: skip
        facts = (
            ("vehicle file", str(vehicle.source or "—")),
            ("SHA-256", file_digest(vehicle.source)),
            ("rocketlin", __version__),
            ("created", created),
            ("loops", ", ".join(f"{k} {n}" for k, n in counts.items())),
        )
        y = _draw_table(page, _facts_table("Provenance", facts), 0.06, 0.53)
        crit = tuple((k.replace("_", " "), v) for k, v in criteria_items(vehicle.criteria))
        _draw_table(page, _facts_table("Criteria (dB, deg, s)", crit), 0.06, y - 0.02)

    return draw


def write_pdf(
    path: str | Path,
    vehicle,
    results: Sequence,
    *,
    index_figures: Sequence[tuple[str, bytes]],
    slices: Sequence[
        tuple[str, Sequence[tuple[str, str]], Sequence[tuple[object, Sequence[tuple[str, bytes]]]]]
    ],
    sections: Sequence[tuple[str, Sequence[bytes]]] = (),
    created: str | None = None,
    verdicts: Sequence[tuple[bool, str]] = (),
) -> int:
    """Write report.pdf; returns the number of pages.

    Parameters
    ----------
    path : path
    vehicle : Vehicle
    results : sequence of SliceMargins
    index_figures : sequence of (heading, PNG bytes)
    slices : sequence of (slice name, model facts, per axis (LoopView, [(heading, PNG bytes)]))
    sections : sequence of (title, [PNG bytes])
    created : str, optional
        Creation time shown on the title page (default: now, UTC, to the second).
    verdicts : sequence of (bool, str)
        Headline verdicts of the sections (:attr:`ReportSection.verdict`), under the slices'
        one on the title page; a failing one turns the headline red.
    """
    created = created or _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M:%S UTC")
    plan: list[tuple[str, _Page]] = [("title", _title_page(vehicle, results, created, verdicts))]
    plan += [("summary", p) for p in _tables_pages([_summary_table(results)])]
    plan += [(h, _image_page(png)) for h, png in index_figures]
    for name, facts, axes in slices:
        tables = [_facts_table("Model summary", facts)]
        for view, _figs in axes:
            r = view.result
            if view.loop_facts:
                tables.append(_facts_table(f"{r.axis}: loop", view.loop_facts))
            if r.report is None:
                tables.append(
                    _facts_table(f"{r.axis}: analysis failed", (("error", r.error or ""),))
                )
                continue
            tables += [_margins_table(r), _crossings_table(r), _poles_table(r)]
        plan += [(f"{name}: tables", p) for p in _tables_pages(tables)]
        for view, figs in axes:
            plan += [(f"{name} · {view.result.axis}: {h}", _image_page(png)) for h, png in figs]
    for title, pngs in sections:
        plan.append((title, _tables_pages([], intro=(title,))[0]))
        plan += [(title, _image_page(png)) for png in pngs]
    n = len(plan)
    doc = PdfDocument((_W_PT, _H_PT))
    for k, (header, draw) in enumerate(plan, start=1):
        page = doc.new_page()
        _frame(page, header, k, n, vehicle.name)
        draw(page)
    doc.save(path, title=f"{vehicle.name} stability margins", creator=f"rocketlin {__version__}")
    return n
