"""Write a margin report folder: index.html, one page per slice, report.pdf, margins.json/csv.

The folder is built in a temporary sibling folder and moved into place only when complete, so an
interrupted run never leaves a half-written report over a good one. An existing folder is
replaced only when it is a rocketlin report (it holds the marker file ``.rocketlin-report``) or
is empty; anything else is refused.

A slice whose analysis failed is shown with its error, and a loop whose charts cannot be drawn
keeps its tables: nothing one slice does stops the others from being written.
"""

from __future__ import annotations

import os
import re
import shutil
import stat
import tempfile
import uuid
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from .. import __version__
from ..vehicle.model import Vehicle
from . import figures as F
from .errors import ReportError
from .export import margins_csv, margins_json
from .html import figure_img, index_body, page, slice_body
from .section import ReportSection
from .tables import status_counts
from .text import margin_table_text, summary_table_text
from .views import loop_view, slice_facts

__all__ = ["FORMATS", "MARKER", "ReportFiles", "write_report", "default_report_folder"]

FORMATS: tuple[str, ...] = ("html", "pdf", "json", "csv")
MARKER = ".rocketlin-report"


@dataclass(frozen=True)
class ReportFiles:
    """What :func:`write_report` wrote.

    Attributes
    ----------
    folder : Path
    files : tuple of str
        File names relative to ``folder``.
    passed : bool
        Every (slice, axis) analysed, stable and meeting every criterion.
    loops : int
        Number of (slice, axis) results.
    slice_pages : tuple of str
        The per-slice HTML pages among ``files``, in flight order.
    """

    folder: Path
    files: tuple[str, ...]
    passed: bool
    loops: int
    slice_pages: tuple[str, ...] = ()

    @property
    def documents(self) -> tuple[str, ...]:
        """The files other than the slice pages (index.html, report.pdf, margins.json, …)."""
        pages = set(self.slice_pages)
        return tuple(f for f in self.files if f not in pages and "/" not in f)


def default_report_folder(vehicle: Vehicle, root: str | os.PathLike = "reports") -> Path:
    """``reports/<vehicle name>`` (relative to the working directory by default)."""
    return Path(root) / _safe(vehicle.name)


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("._") or "vehicle"


def _check_target(out: Path) -> None:
    if out.exists() and not out.is_dir():
        raise ReportError(f"report folder {str(out)!r} exists and is not a folder")
    if out.is_dir() and any(out.iterdir()) and not (out / MARKER).exists():
        raise ReportError(
            f"report folder {str(out)!r} is not empty and is not a rocketlin report (no {MARKER}"
            " file); refusing to replace it — choose another --out"
        )


def _why(exc: OSError) -> str:
    where = f" ({exc.filename})" if getattr(exc, "filename", None) else ""
    return f"{exc.strerror or exc}{where}"


def _folder_mode(out: Path) -> int:
    """The permissions of the report folder: the existing folder's, else 0o777 less the umask."""
    try:
        return stat.S_IMODE(out.stat().st_mode)
    except OSError:
        mask = os.umask(0)
        os.umask(mask)
        return 0o777 & ~mask


def _move_into_place(tmp: Path, out: Path) -> None:
    if out.exists():
        old = out.parent / f".{out.name}.old-{uuid.uuid4().hex[:8]}"
        out.rename(old)
        tmp.rename(out)
        shutil.rmtree(old, ignore_errors=True)
    else:
        tmp.rename(out)


def write_report(
    vehicle: Vehicle,
    results: Sequence,
    out: str | os.PathLike,
    *,
    formats: Sequence[str] = FORMATS,
    extra_sections: Sequence[ReportSection] = (),
    progress: Callable[[str], None] | None = None,
    dpi: int = 90,
) -> ReportFiles:
    """Write the margin report of ``vehicle`` into the folder ``out``.

    Parameters
    ----------
    vehicle : Vehicle
    results : sequence of SliceMargins
        From :func:`rocketlin.analysis.vehicle.vehicle_margins` (any slices and axes). The
        charts are drawn from the loops the results carry (no loop is rebuilt).
    out : path
        Report folder (created, or replaced as the module docstring says).
    formats : sequence of {'html', 'pdf', 'json', 'csv'}
    extra_sections : sequence of ReportSection
        Appended to index.html (and their figures to report.pdf) after the built-in content.
    progress : callable, optional
        Called with a label after each slice's pages are drawn.
    dpi : int
        Resolution of the embedded PNG charts.

    Returns
    -------
    ReportFiles

    Raises
    ------
    ReportError
        Unknown format, a section that is not a ReportSection, or an ``out`` that is not a
        report folder.
    """
    fmts = tuple(dict.fromkeys(formats))
    bad = [f for f in fmts if f not in FORMATS]
    if bad or not fmts:
        raise ReportError(
            f"report formats must be a non-empty subset of {FORMATS}; got {list(formats)}"
        )
    sections = tuple(extra_sections)
    for s in sections:
        if not isinstance(s, ReportSection):
            raise ReportError(
                f"extra_sections must hold ReportSection objects; got {type(s).__name__}"
            )
    results = tuple(results)
    out = Path(out)
    _check_target(out)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-", dir=out.parent))
    except OSError as exc:
        raise ReportError(f"cannot write the report folder {str(out)!r}: {_why(exc)}") from None
    try:
        files, pages = _write_all(vehicle, results, tmp, fmts, sections, progress, dpi)
        (tmp / MARKER).write_text(f"rocketlin {__version__} margin report of {vehicle.name}\n")
        os.chmod(tmp, _folder_mode(out))
        _move_into_place(tmp, out)
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        raise ReportError(f"cannot write the report folder {str(out)!r}: {_why(exc)}") from None
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    passed = all(r.passed for r in results) and bool(results)
    return ReportFiles(out, files, passed, len(results), pages)


def _write_all(
    vehicle, results, tmp: Path, fmts, sections, progress, dpi
) -> tuple[str, ...]:
    files: list[str] = []
    if "json" in fmts:
        (tmp / "margins.json").write_text(margins_json(vehicle, results), encoding="utf-8")
        files.append("margins.json")
    if "csv" in fmts:
        (tmp / "margins.csv").write_text(margins_csv(results), encoding="utf-8")
        files.append("margins.csv")
    if "html" not in fmts and "pdf" not in fmts:
        return tuple(files), ()
    html_on, pdf = "html" in fmts, None
    if "pdf" in fmts:
        from matplotlib.backends.backend_pdf import PdfPages

        pdf = PdfPages(tmp / "report.pdf", metadata={"Title": f"{vehicle.name} stability margins",
                                                      "Creator": f"rocketlin {__version__}"})  # fmt: skip
    try:
        index_figs = []

        def emit(fig, heading: str, sink: list | None) -> None:
            if html_on and sink is not None:
                sink.append((heading, figure_img(fig, alt=heading, dpi=dpi)))
                fig.set_layout_engine("none")  # keep the layout just computed for the PDF page
            if pdf is not None:
                pdf.savefig(fig)
            fig.clear()

        if pdf is not None:
            emit(F.summary_figure(vehicle, results), "summary", None)
            emit(
                F.text_figure(f"{vehicle.name}: margin summary", summary_table_text(results)),
                "",
                None,
            )
        views = [loop_view(r) for r in results]
        axes = list(dict.fromkeys(r.axis for r in results))
        if results:
            emit(
                F.history_figure(results, vehicle.criteria),
                "Margins against flight time",
                index_figs,
            )
        emit(F.schedule_figure(vehicle, axes), "Gain schedule", index_figs)
        for axis in axes:
            if any(v.result.axis == axis and v.response is not None for v in views):
                emit(
                    F.overlay_figure(views, vehicle.criteria, axis),
                    f"Nichols overlay — {axis}",
                    index_figs,
                )
        slice_names = list(dict.fromkeys(r.slice_name for r in results))
        order = {s.name: i for i, s in enumerate(vehicle.slices)}
        slice_names.sort(key=lambda n: order.get(n, len(order)))
        links = {
            n: f"slice_{order.get(n, k):02d}_{_safe(n)}.html" for k, n in enumerate(slice_names)
        }
        for name in slice_names:
            sv = [v for v in views if v.result.slice_name == name]
            facts = slice_facts(vehicle, name)
            if pdf is not None:
                text = "\n".join(f"{k:>20}: {v}" for k, v in facts) + "\n\n"
                text += "\n".join(margin_table_text(v.result) for v in sv)
                emit(F.text_figure(f"{vehicle.name} — {name}", text), "", None)
            per_axis = []
            for v in sv:
                figs: list = []
                if v.response is not None:
                    emit(F.bode_figure(v), "Bode", figs)
                    emit(F.nichols_figure(v, vehicle.criteria), "Nichols", figs)
                    emit(F.nyquist_figure(v), "Nyquist and closed-loop poles", figs)
                per_axis.append((v, figs))
            if html_on:
                body = slice_body(vehicle, name, facts, per_axis)
                (tmp / links[name]).write_text(
                    page(f"{vehicle.name} — {name}", body), encoding="utf-8"
                )
            if progress is not None:
                progress(name)
        for s in sections:
            if pdf is not None:
                emit(F.text_figure(s.title, ""), "", None)
                for fig in s.figures:
                    pdf.savefig(fig)
        if html_on:
            meta = (
                ("vehicle file", vehicle.source or "—"),
                ("loops", f"{len(results)} ({len(slice_names)} slices × axes {', '.join(axes)})"),
                (
                    "status",
                    ", ".join(f"{k} {n}" for k, n in status_counts(results).items()),
                ),  # fmt: skip
                ("generated by", f"rocketlin {__version__}"),
            )
            others = [f for f in ("report.pdf", "margins.json", "margins.csv")
                      if f.split(".")[-1] in fmts]  # fmt: skip
            body = index_body(vehicle, results, links=links, figures=index_figs, sections=sections,
                              files=others, meta=meta)  # fmt: skip
            (tmp / "index.html").write_text(
                page(f"{vehicle.name} margin report", body), encoding="utf-8"
            )
            files += ["index.html", *links.values()]
    finally:
        if pdf is not None:
            pdf.close()
    if pdf is not None:
        files.append("report.pdf")
    return tuple(files), tuple(links.values()) if html_on else ()
