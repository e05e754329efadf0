"""Self-contained HTML pages of a margin report.

Every page is one file with its style sheet inline and its charts embedded as base64 PNG
(``<img src="data:image/png;base64,…">``): it opens from disk in any browser, with no server,
no network and no script. Text is escaped with :func:`html.escape`.
"""

from __future__ import annotations

import base64
import html
import io
from collections.abc import Sequence

import numpy as np

from .tables import (
    CROSSINGS_NOTE,
    SUMMARY_COLUMNS,
    crossing_notes,
    format_value,
    margin_rows,
    status_of,
    summary_cells,
)

__all__ = ["figure_img", "png_img", "page", "index_body", "slice_body", "facts_table", "STYLE"]

STYLE = """
body { font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; margin: 1.5em 2em;
       color: #212121; max-width: 1400px; }
h1 { font-size: 1.5em; margin-bottom: 0.2em; } h2 { font-size: 1.2em; margin-top: 1.6em;
       border-bottom: 1px solid #ccc; } h3 { font-size: 1.05em; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.86em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.55em; text-align: right; }
th { background: #eceff1; } td.l, th.l { text-align: left; }
td.pass { background: #c8e6c9; } td.fail { background: #ffcdd2; font-weight: 600; }
td.err { background: #ffcdd2; text-align: left; color: #b71c1c; }
.banner { padding: 0.6em 1em; margin: 0.8em 0; font-weight: 600; border-radius: 4px; }
.banner.pass { background: #c8e6c9; color: #1b5e20; } .banner.fail { background: #ffcdd2; color: #b71c1c; }
.note { color: #616161; font-size: 0.85em; } img { max-width: 100%; height: auto; display: block;
       margin: 0.5em 0; border: 1px solid #eee; }
.error { color: #b71c1c; font-weight: 600; white-space: pre-wrap; }
nav a { margin-right: 1em; } code { font-size: 0.9em; }
"""


def esc(text) -> str:
    """HTML-escaped text."""
    return html.escape(str(text), quote=True)


def figure_img(fig, *, alt: str, dpi: int = 90) -> str:
    """An ``<img>`` element with the figure embedded as a base64 PNG."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    data = base64.b64encode(buf.getvalue()).decode("ascii")
    return f'<img alt="{esc(alt)}" src="data:image/png;base64,{data}">'


def png_img(png: bytes, *, alt: str) -> str:
    """An ``<img>`` element embedding PNG bytes as a base64 ``data:`` URI."""
    data = base64.b64encode(png).decode("ascii")
    return f'<img alt="{esc(alt)}" src="data:image/png;base64,{data}">'


def page(title: str, body: str) -> str:
    """A complete HTML document."""
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>{esc(title)}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n{body}\n</body>\n</html>\n"
    )


def _td(cell) -> str:
    cls = {True: ' class="pass"', False: ' class="fail"', None: ""}[cell.passed]
    tip = f' title="{esc(cell.note)}"' if cell.note else ""
    return f"<td{cls}{tip}>{esc(cell.text)}</td>"


def facts_table(facts: Sequence[tuple[str, str]]) -> str:
    """A two-column table of (name, value) lines."""
    rows = "".join(
        f'<tr><th class="l">{esc(k)}</th><td class="l">{esc(v)}</td></tr>' for k, v in facts
    )
    return f"<table>{rows}</table>"


def summary_table(results: Sequence, links: dict) -> str:
    """The index's summary table: one row per (slice, axis), cells coloured pass/fail."""
    head = "".join(f"<th>{esc(c)}</th>" for c in ("slice", "t [s]", "axis", *SUMMARY_COLUMNS))
    rows = []
    for r in results:
        href = links.get(r.slice_name)
        name = (
            f'<a href="{esc(href)}#{esc(r.axis)}">{esc(r.slice_name)}</a>'
            if href
            else esc(r.slice_name)
        )
        lead = f'<td class="l">{name}</td><td>{r.t:g}</td><td class="l">{esc(r.axis)}</td>'
        if r.report is None:
            rows.append(f'<tr>{lead}<td class="err" colspan="{len(SUMMARY_COLUMNS)}">analysis failed: '
                        f"{esc(r.error)}</td></tr>")  # fmt: skip
        else:
            rows.append(f"<tr>{lead}{''.join(_td(c) for c in summary_cells(r))}</tr>")
    return f'<table class="summary"><tr>{head}</tr>{"".join(rows)}</table>'


def _criteria_table(criteria) -> str:
    from .tables import criteria_items

    rows = "".join(f'<tr><th class="l">{esc(k)}</th><td>{esc(v)}</td></tr>'
                   for k, v in criteria_items(criteria))  # fmt: skip
    return f"<table>{rows}</table>"


def index_body(
    vehicle,
    results: Sequence,
    *,
    links: dict,
    figures: Sequence[tuple[str, str]],
    sections: Sequence,
    files: Sequence[str],
    meta: Sequence[tuple[str, str]],
) -> str:
    """The body of index.html.

    Parameters
    ----------
    vehicle : Vehicle
    results : sequence of SliceMargins
    links : dict
        Slice name → page file name.
    figures : sequence of (heading, img html)
    sections : sequence of ReportSection
    files : sequence of str
        Other files of the report to link (pdf, json, csv).
    meta : sequence of (str, str)
        Header facts (source, version, axes …).
    """
    n_pass = sum(status_of(r) == "pass" for r in results)
    ok = bool(results) and n_pass == len(results)
    headline = [f"{n_pass} of {len(results)} loops meet every criterion"]
    for passed, text in (s.verdict for s in sections if s.verdict is not None):
        ok = ok and passed
        headline.append(text)
    banner = (f'<div class="banner {"pass" if ok else "fail"}">{esc("; ".join(headline))}'
              f'{"" if ok else " — criteria violated"}</div>')  # fmt: skip
    errors = [r for r in results if r.report is None]
    err_html = ""
    if errors:
        items = "".join(
            f"<li><b>{esc(r.slice_name)} {esc(r.axis)}</b>: {esc(r.error)}</li>" for r in errors
        )
        err_html = f'<h2>Failed analyses</h2><ul class="error">{items}</ul>'
    nav = "".join(f'<a href="{esc(f)}">{esc(f)}</a>' for f in files)
    slices = "".join(f'<li><a href="{esc(h)}">{esc(n)}</a></li>' for n, h in links.items())
    figs = "".join(f"<h2>{esc(h)}</h2>{img}" for h, img in figures)
    extra = "".join(f"<section><h2>{esc(s.title)}</h2>{s.html}</section>" for s in sections)
    return (
        f"<h1>{esc(vehicle.name)} — stability margin report</h1>"
        f'<p class="note">{esc(vehicle.description)}</p>'
        f"{facts_table(meta)}<nav>{nav}</nav>{banner}"
        f"<h2>Summary</h2>{summary_table(results, links)}"
        '<p class="note">Green: criterion met; red: violated (hover for the requirement). A closed '
        "loop that is not stable fails every criterion; its numbers are descriptive only.</p>"
        f"{err_html}{figs}"
        f"<h2>Slice pages</h2><ul>{slices}</ul>"
        f"{extra}<h2>Criteria</h2>{_criteria_table(vehicle.criteria)}"
    )


def _margin_table(result) -> str:
    head = "".join(f'<th class="{"l" if c in ("item", "kind", "note") else ""}">{esc(c)}</th>'
                   for c in ("item", "kind", "margin", "at [rad/s]", "required", "verdict", "note"))  # fmt: skip
    rows = []
    for r in margin_rows(result):
        if r.unit == "RHP poles":
            val, req = f"{int(r.value)} RHP", "0 RHP"
        elif r.unit == "1/s":
            val, req = f"Re {r.value:.4g}/s", ""
        elif r.status == "n/a":
            val, req = "n/a", ""
        else:
            val = format_value(r.value, r.unit)
            req = "" if r.required is None else f"≥ {format_value(r.required, r.unit)}"
        cls = {"pass": "pass", "fail": "fail"}.get(r.status, "")
        verdict = {"pass": "pass", "fail": "FAIL", "n/a": "n/a",
                   "descriptive": "descriptive"}.get(r.status, "")  # fmt: skip
        freq = "" if r.frequency is None else f"{r.frequency:.4g}"
        rows.append(f'<tr><td class="l">{esc(r.item)}</td><td class="l">{esc(r.kind)}</td>'
                    f'<td class="{cls}">{esc(val)}</td><td>{freq}</td><td>{esc(req)}</td>'
                    f'<td class="{cls}">{verdict}</td><td class="l">{esc(r.note)}</td></tr>')  # fmt: skip
    return f"<table>{head and '<tr>' + head + '</tr>'}{''.join(rows)}</table>"


def _crossings_table(result) -> str:
    rep = result.report
    cats = (
        rep.classified.categories if rep.classified is not None else ("",) * len(rep.crossings.all)
    )
    head = "".join(
        f"<th>{c}</th>"
        for c in ("kind", "ω [rad/s]", "f [Hz]", "|L| [dB]", "∠L [deg]", "margin", "class", "note")
    )
    rows = []
    notes = crossing_notes(result)
    for c, k, n in zip(rep.crossings.all, cats, notes, strict=True):
        margin = f"PM {c.margin:.1f}°" if c.kind == "gain" else f"GM {c.margin:.2f} dB"
        rows.append(f'<tr><td class="l">{c.kind}</td><td>{c.frequency:.5g}</td><td>{c.frequency / (2 * np.pi):.4g}</td>'
                    f"<td>{c.magnitude_db:.2f}</td><td>{c.phase_deg:.1f}</td><td>{margin}</td>"
                    f'<td class="l">{esc(k)}</td><td class="l">{esc(n)}</td></tr>')  # fmt: skip
    note = (
        ""
        if rep.crossings.certified
        else '<p class="note">crossing search not certified complete</p>'
    )
    if any(notes):
        note += f'<p class="note">{esc(CROSSINGS_NOTE)}</p>'
    return f"<table><tr>{head}</tr>{''.join(rows)}</table>{note}"


def _poles_table(result, limit: int = 12) -> str:
    p = np.asarray(result.report.certificate.closed_loop_poles, dtype=complex)
    p = p[p.imag >= 0]
    wn = np.abs(p)
    zeta = np.where(wn > 0, -p.real / np.where(wn > 0, wn, 1.0), -np.sign(p.real))
    order = np.argsort(zeta)[:limit]
    head = "".join(f"<th>{c}</th>" for c in ("pole [rad/s]", "ω_n [rad/s]", "ζ"))
    rows = "".join(
        f'<tr><td class="{"fail" if p[i].real > 0 else "l"}">{p[i].real:.4g} {"+" if p[i].imag >= 0 else "−"} '
        f"{abs(p[i].imag):.4g}j</td><td>{wn[i]:.4g}</td><td>{zeta[i]:.4g}</td></tr>"
        for i in order
    )
    return (f'<p class="note">The {min(limit, p.size)} least damped of {p.size} closed-loop poles (upper half'
            f" plane; Padé states of the delay included).</p><table><tr>{head}</tr>{rows}</table>")  # fmt: skip


def slice_body(
    vehicle,
    slice_name: str,
    facts: Sequence[tuple[str, str]],
    axes: Sequence[tuple],
    *,
    index: str = "index.html",
) -> str:
    """The body of one slice page.

    Parameters
    ----------
    vehicle : Vehicle
    slice_name : str
    facts : sequence of (str, str)
        Model summary of the slice.
    axes : sequence of (LoopView, sequence of (heading, img html))
        One entry per axis.
    index : str
        Link back to the index page.
    """
    parts = [f'<nav><a href="{esc(index)}">← summary</a></nav>',
             f"<h1>{esc(vehicle.name)} — {esc(slice_name)}</h1>",
             f"<h2>Model summary</h2>{facts_table(facts)}"]  # fmt: skip
    for view, figs in axes:
        r = view.result
        status = status_of(r)
        word = {"pass": "all criteria met", "fail": "criteria violated", "unstable": "closed loop UNSTABLE",
                "error": "analysis failed"}[status]  # fmt: skip
        parts.append(f'<h2 id="{esc(r.axis)}">{esc(r.axis)} loop — {word}</h2>')
        if r.report is None:
            parts.append(f'<p class="error">{esc(r.error)}</p>')
        if view.loop_facts:
            parts.append(facts_table(view.loop_facts))
        if r.report is not None:
            parts.append(f"<h3>Classified margins</h3>{_margin_table(r)}")
        if view.error:
            parts.append(f'<p class="error">charts unavailable: {esc(view.error)}</p>')
        parts.extend(f"<h3>{esc(h)}</h3>{img}" for h, img in figs)
        if r.report is not None:
            parts.append(f"<h3>Crossings</h3>{_crossings_table(r)}")
            parts.append(f"<h3>Closed-loop poles</h3>{_poles_table(r)}")
    return "".join(parts)
