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
from dataclasses import dataclass, replace
from pathlib import Path

from .. import __version__
from .._frozen import value_object
from ..vehicle.model import Vehicle
from . import figures as F
from .cache import FigureCache
from .errors import ReportError
from .export import margins_csv, margins_json
from .html import index_body, page, png_img, slice_body
from .pdf import write_pdf
from .render import FigureJob, FigurePool, render_figures
from .section import ReportSection
from .tables import status_counts
from .views import loop_view, slice_facts

__all__ = [
    "FORMATS",
    "MARKER",
    "ReportFiles",
    "FigurePlan",
    "plan_figures",
    "write_report",
    "default_report_folder",
]

FORMATS: tuple[str, ...] = ("html", "pdf", "json", "csv")
MARKER = ".rocketlin-report"


@value_object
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
    """``reports/<vehicle name>`` (relative to the working directory by default).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle (its name names the folder).
    root : str or path-like
        Parent folder.

    Returns
    -------
    Path
        ``root/<vehicle name>``.
    """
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
    dpi: int = 100,
    workers: int | None = None,
    cache=None,
    figures: FigurePool | None = None,
    plan: FigurePlan | None = None,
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
        Resolution of the charts (PNG, embedded in the HTML pages and placed on the PDF pages).
    workers : int, optional
        Processes drawing the charts (default: the usable cores; 1: this process only).
    cache : FigureCache or path, optional
        A cross-run figure cache (:mod:`rocketlin.report.cache`; a path names its folder):
        charts drawn before from the same data and code are taken from it. Default: none.
    figures : FigurePool, optional
        Draw the charts with this pool (its resolution, workers and cache; ``dpi``,
        ``workers`` and ``cache`` are then not used): charts submitted to it before (e.g.
        ``plan.jobs`` while the caller computed something else) are not drawn again.
    plan : FigurePlan, optional
        :func:`plan_figures` of these ``results`` (made by the caller to submit its jobs early);
        default: made here.

    Returns
    -------
    ReportFiles

    Raises
    ------
    ReportError
        Unknown format, a section that is not a ReportSection, an ``out`` that is not a
        report folder, or one that cannot be written (nothing is left behind).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from rocketlin import load_vehicle, vehicle_margins
    >>> from rocketlin.report import write_report
    >>> vehicle = load_vehicle("vehicles/quickstart.toml")
    >>> results = vehicle_margins(vehicle, slices=["max-q"])
    >>> out = Path(tempfile.mkdtemp()) / "quickstart"
    >>> files = write_report(vehicle, results, out, formats=["json", "csv"])
    >>> files.files, files.passed, files.loops
    (('margins.json', 'margins.csv'), True, 2)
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
        files, pages = _write_all(vehicle, results, tmp, fmts, sections, progress, dpi, workers,
                                  cache, figures, plan)  # fmt: skip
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


@dataclass(frozen=True)
class FigurePlan:
    """The built-in charts of a report of ``results`` (:func:`plan_figures`).

    Attributes
    ----------
    results : tuple of SliceMargins
    views : tuple of LoopView
        One per result, same order.
    axes : tuple of str
        The axes of ``results``, in order of appearance.
    index_jobs : tuple of (str, FigureJob)
        The index page's charts with their headings.
    loop_jobs : tuple of tuple of (str, FigureJob)
        Per view, its slice page's charts (none for a view without a response).
    """

    results: tuple
    views: tuple
    axes: tuple[str, ...]
    index_jobs: tuple
    loop_jobs: tuple

    @property
    def jobs(self) -> tuple[FigureJob, ...]:
        """Every chart of the plan, index charts first."""
        return tuple(j for _, j in self.index_jobs) + tuple(
            j for js in self.loop_jobs for _, j in js
        )


def plan_figures(vehicle: Vehicle, results: Sequence) -> FigurePlan:
    """The charts :func:`write_report` draws for ``results`` of ``vehicle`` (HTML and PDF).

    Parameters
    ----------
    vehicle : Vehicle
    results : sequence of SliceMargins

    Returns
    -------
    FigurePlan
    """
    results = tuple(results)
    views = tuple(loop_view(r) for r in results)
    axes = tuple(dict.fromkeys(r.axis for r in results))
    index_jobs: list[tuple[str, FigureJob]] = []
    if results:
        index_jobs.append(("Margins against flight time",
                           FigureJob("history", F.history_figure, (results, vehicle.criteria))))  # fmt: skip
    index_jobs.append(("Gain schedule", FigureJob("schedule", F.schedule_figure, (vehicle, axes))))
    windows = {axis: F.overlay_window(views, axis) for axis in axes}  # one phase window per axis
    for axis in axes:
        if windows[axis] is not None:
            index_jobs.append((f"Nichols overlay — {axis}", FigureJob(f"overlay.{axis}", F.overlay_figure,
                               (views, vehicle.criteria, axis, *windows[axis]))))  # fmt: skip
    loop_jobs = []
    for v in views:
        if v.response is None:
            loop_jobs.append(())
            continue
        k = f"{v.result.slice_name}.{v.result.axis}"
        w = windows[v.result.axis]
        loop_jobs.append((
            ("Bode", FigureJob(f"{k}.bode", F.bode_figure, (v, *w))),
            ("Nichols", FigureJob(f"{k}.nichols", F.nichols_figure, (v, vehicle.criteria, *w))),
            ("Nyquist and s-plane", FigureJob(f"{k}.nyquist", F.nyquist_figure, (v,))),
        ))  # fmt: skip
    return FigurePlan(results, views, axes, tuple(index_jobs), tuple(loop_jobs))


def _write_all(
    vehicle, results, tmp: Path, fmts, sections, progress, dpi, workers, cache, figures, plan
) -> tuple[tuple[str, ...], tuple[str, ...]]:
    files: list[str] = []
    if "json" in fmts:
        (tmp / "margins.json").write_text(margins_json(vehicle, results), encoding="utf-8")
        files.append("margins.json")
    if "csv" in fmts:
        (tmp / "margins.csv").write_text(margins_csv(results), encoding="utf-8")
        files.append("margins.csv")
    if "html" not in fmts and "pdf" not in fmts:
        return tuple(files), ()
    html_on, pdf_on = "html" in fmts, "pdf" in fmts
    if plan is None:
        plan = plan_figures(vehicle, results)
    elif len(plan.results) != len(results) or any(
        a is not b for a, b in zip(plan.results, results, strict=True)
    ):
        raise ReportError("write_report: the figure plan was made for other results")
    views, axes = plan.views, plan.axes
    slice_names = list(dict.fromkeys(r.slice_name for r in results))
    order = {s.name: i for i, s in enumerate(vehicle.slices)}
    slice_names.sort(key=lambda n: order.get(n, len(order)))
    links = {n: f"slice_{order.get(n, k):02d}_{_safe(n)}.html" for k, n in enumerate(slice_names)}
    index_jobs, loop_jobs = plan.index_jobs, plan.loop_jobs

    # every figure of the report, drawn once (in parallel) for both the HTML and the PDF
    section_jobs = [
        [FigureJob(f"section.{k}.{j}", _given, (fig,), cacheable=False)
         for j, fig in enumerate(s.figures)] if not s.pngs else []
        for k, s in enumerate(sections)
    ]  # fmt: skip
    section_lazy = [[replace(job, key=f"section.{k}.job.{job.key}") for job in s.jobs]
                    for k, s in enumerate(sections)]  # fmt: skip
    jobs = list(plan.jobs) + [j for js in section_jobs + section_lazy for j in js]
    if figures is None:
        if cache is not None and not isinstance(cache, FigureCache):
            cache = FigureCache(cache)
        png = render_figures(jobs, dpi=dpi, workers=workers, cache=cache)
    else:
        figures.submit(jobs)
        png = figures.result([j.key for j in jobs])
    section_pngs = []
    placed = []
    for s, drawn, lazy in zip(sections, section_jobs, section_lazy, strict=True):
        mine = list(s.pngs) if s.pngs else [png[j.key] for j in drawn]
        section_pngs.append((s.title, mine + [png[j.key] for j in lazy]))
        html = s.html
        for i, j in enumerate(lazy):
            html = html.replace(ReportSection.slot(i), png_img(png[j.key], alt=s.title))
        placed.append(replace(s, html=html) if lazy else s)
    sections = tuple(placed)

    slice_parts = []
    for name in slice_names:
        idx = [i for i, v in enumerate(views) if v.result.slice_name == name]
        per_axis = [(views[i], [(h, png[j.key]) for h, j in loop_jobs[i]]) for i in idx]
        slice_parts.append((name, slice_facts(vehicle, name), per_axis))
        if html_on:
            body = slice_body(
                vehicle,
                name,
                slice_parts[-1][1],
                [(v, [(h, png_img(b, alt=h)) for h, b in figs]) for v, figs in per_axis],
            )
            (tmp / links[name]).write_text(page(f"{vehicle.name} — {name}", body), encoding="utf-8")
        if progress is not None:
            progress(name)
    if pdf_on:
        write_pdf(
            tmp / "report.pdf",
            vehicle,
            results,
            index_figures=[(h, png[j.key]) for h, j in index_jobs],
            slices=slice_parts,
            sections=section_pngs,
            verdicts=[s.verdict for s in sections if s.verdict is not None],
        )
    if html_on:
        meta = (
            ("vehicle file", vehicle.source or "—"),
            ("loops", f"{len(results)} ({len(slice_names)} slices × axes {', '.join(axes)})"),
            ("status", ", ".join(f"{k} {n}" for k, n in status_counts(results).items())),
            ("generated by", f"rocketlin {__version__}"),
        )
        others = [f for f in ("report.pdf", "margins.json", "margins.csv")
                  if f.split(".")[-1] in fmts]  # fmt: skip
        index_figs = [(h, png_img(png[j.key], alt=h)) for h, j in index_jobs]
        body = index_body(vehicle, results, links=links, figures=index_figs, sections=sections,
                          files=others, meta=meta)  # fmt: skip
        (tmp / "index.html").write_text(
            page(f"{vehicle.name} margin report", body), encoding="utf-8"
        )
        files += ["index.html", *links.values()]
    if pdf_on:
        files.append("report.pdf")
    return tuple(files), tuple(links.values()) if html_on else ()


def _given(fig):
    """A figure that is already built (an extra section's), as a render job's builder."""
    return fig
