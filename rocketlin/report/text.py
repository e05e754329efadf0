"""Plain-text tables of margin results (the terminal, and the text pages of the PDF)."""

from __future__ import annotations

from collections.abc import Sequence

from .tables import SUMMARY_COLUMNS, format_value, margin_rows, status_of, summary_cells

__all__ = ["margin_table_text", "summary_table_text", "loop_heading"]


def _verdict_text(status: str) -> str:
    return {"pass": "pass", "fail": "FAIL", "n/a": "n/a", "descriptive": "descr."}.get(status, "")


def loop_heading(result) -> str:
    """'<slice> (t = … s) <axis>: <status>' for one SliceMargins."""
    status = status_of(result)
    head = f"{result.slice_name} (t = {result.t:g} s) {result.axis}"
    if status == "error":
        return f"{head}: ERROR: {result.error}"
    rep = result.report
    failed = [v.name for v in rep.verdicts if v.failed]
    word = {
        "pass": "all criteria met",
        "fail": "criteria violated",
        "unstable": "CLOSED LOOP UNSTABLE",
    }[status]
    extra = f" ({len(failed)} of {len(rep.verdicts)} criteria failed)" if failed else ""
    return f"{head}: {word}{extra}; {result.n_states} states, delay {result.delay * 1e3:.1f} ms"


def margin_table_text(result) -> str:
    """The classified margin table of one SliceMargins as aligned text.

    Parameters
    ----------
    result : SliceMargins
        One loop's margins.

    Returns
    -------
    str
        Multi-line text.
    """
    lines = [loop_heading(result)]
    rows = margin_rows(result)
    if not rows:
        return lines[0] + "\n"
    table = [("item", "kind", "margin", "at [rad/s]", "required", "verdict", "note")]
    for r in rows:
        if r.unit == "RHP poles":
            value = f"{int(r.value)} RHP"
            req = "0 RHP"
        elif r.unit == "1/s":
            value = f"Re {r.value:.4g}/s"
            req = ""
        elif r.status == "n/a":
            value, req = "n/a", ""
        else:
            value = format_value(r.value, r.unit)
            req = "" if r.required is None else f"≥ {format_value(r.required, r.unit)}"
        freq = "" if r.frequency is None else f"{r.frequency:.4g}"
        table.append((r.item, r.kind, value, freq, req, _verdict_text(r.status), r.note))
    widths = [max(len(row[i]) for row in table) for i in range(6)]
    for k, row in enumerate(table):
        cells = [row[i].ljust(widths[i]) if i < 2 else row[i].rjust(widths[i]) for i in range(6)]
        lines.append("  " + "  ".join(cells) + ("  " + row[6] if row[6] else ""))
        if k == 0:
            lines.append("  " + "-" * (sum(widths) + 2 * 5))
    return "\n".join(lines) + "\n"


def summary_table_text(results: Sequence) -> str:
    """One line per (slice, axis): the summary cells, failed cells marked with '!'.

    Parameters
    ----------
    results : sequence of SliceMargins
        The margins of every (slice, axis).

    Returns
    -------
    str
        Multi-line text.
    """
    head = ("slice", "t [s]", "axis", *SUMMARY_COLUMNS)
    table = [head]
    for r in results:
        cells = summary_cells(r)
        table.append((r.slice_name, f"{r.t:g}", r.axis,
                      *(c.text + ("!" if c.passed is False else "") for c in cells)))  # fmt: skip
    widths = [max(len(row[i]) for row in table) for i in range(len(head))]
    lines = []
    for k, row in enumerate(table):
        lines.append("  ".join(c.rjust(w) if i > 2 else c.ljust(w) for i, (c, w) in
                               enumerate(zip(row, widths, strict=True))))  # fmt: skip
        if k == 0:
            lines.append("-" * len(lines[0]))
    lines.append("('!': criterion violated)")
    errors = [r for r in results if r.report is None]
    for r in errors:
        lines.append(f"{r.slice_name} {r.axis}: ERROR: {r.error}")
    return "\n".join(lines) + "\n"
