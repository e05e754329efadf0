"""rocketlin.report: margin reports (HTML, PDF, JSON, CSV), tables and regression baselines.

Typical use::

    from rocketlin.analysis.vehicle import vehicle_margins
    from rocketlin.report import write_report

    results = vehicle_margins(vehicle)
    files = write_report(vehicle, results, "reports/quickstart")   # index.html, report.pdf, …
    files.passed                                                     # every criterion met?

Other tools add sections with ``write_report(..., extra_sections=[ReportSection(...)])``.
matplotlib is imported only when charts are drawn.
"""

from .baseline import (
    Baseline,
    BaselineDiff,
    BaselineLoop,
    DiffRow,
    Tolerances,
    baseline_from_results,
    compare_baseline,
    diff_table_text,
    read_baseline,
    write_baseline,
)
from .cache import FigureCache, default_cache_folder
from .errors import BaselineError, ReportError
from .export import margins_csv, margins_document, margins_json
from .multiloop import multiloop_section, three_axis_text
from .section import ReportSection
from .tables import Cell, MarginRow, margin_rows, status_of, summary_cells
from .text import margin_table_text, summary_table_text
from .views import LoopView, loop_view
from .writer import FORMATS, ReportFiles, default_report_folder, write_report

__all__ = [
    "write_report",
    "ReportFiles",
    "ReportSection",
    "multiloop_section",
    "three_axis_text",
    "FORMATS",
    "default_report_folder",
    "FigureCache",
    "default_cache_folder",
    "ReportError",
    "BaselineError",
    "LoopView",
    "loop_view",
    "margins_document",
    "margins_json",
    "margins_csv",
    "Cell",
    "MarginRow",
    "summary_cells",
    "margin_rows",
    "status_of",
    "margin_table_text",
    "summary_table_text",
    "Baseline",
    "BaselineLoop",
    "Tolerances",
    "BaselineDiff",
    "DiffRow",
    "baseline_from_results",
    "compare_baseline",
    "read_baseline",
    "write_baseline",
    "diff_table_text",
]
