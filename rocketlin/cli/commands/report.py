"""``rocketlin report VEHICLE``: margins of every slice and axis, written as a report folder.

Writes ``reports/<vehicle>/`` (or ``--out``): index.html (summary, margins against time, gain
schedule, Nichols overlays), one page per slice (Bode, Nichols, Nyquist, classified margins,
closed-loop poles, model summary), report.pdf, margins.json and margins.csv. Exit code 0 when
every loop is stable and meets every criterion, 1 otherwise (also when a slice failed), 2 on bad
input.
"""

from __future__ import annotations

import argparse
import sys

from .._common import (
    EXIT_CRITERIA,
    EXIT_OK,
    add_selection_arguments,
    axes_of,
    check_axes,
    margins_with_progress,
)


def register(sub) -> None:
    """Add the ``report`` sub-command."""
    p = sub.add_parser(
        "report",
        help="write the margin report (HTML, PDF, JSON, CSV) of a vehicle",
        description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
    )
    p.add_argument("vehicle", help="vehicle TOML file")
    p.add_argument("-o", "--out", help="report folder (default reports/<vehicle name>)")
    p.add_argument(
        "--dispersions",
        metavar="DIR",
        help="add a dispersions section from a rocketlin dispersions output folder",
    )
    p.add_argument(
        "--simulate",
        action="store_true",
        help="add a time-domain section: the default run of rocketlin simulate (pitch)",
    )
    p.add_argument("--format", default="html,pdf,json,csv",
                   help="comma-separated outputs: html, pdf, json, csv (default all)")  # fmt: skip
    add_selection_arguments(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Compute, write, print a summary; exit code from the criteria."""
    from ...errors import SelectionError
    from ...report import FORMATS, default_report_folder, write_report
    from ...report.progress import progress_bar
    from ...report.tables import status_counts
    from ...vehicle import load_vehicle

    formats = tuple(dict.fromkeys(f.strip() for f in args.format.split(",") if f.strip()))
    if not formats or any(f not in FORMATS for f in formats):
        raise SelectionError(
            f"--format: expected a comma-separated subset of {', '.join(FORMATS)}; got {args.format!r}"
        )
    axes = axes_of(args)
    vehicle = load_vehicle(args.vehicle)
    check_axes(vehicle, axes)
    results = margins_with_progress(vehicle, args.slices, axes, quiet=args.quiet)
    slices = list(dict.fromkeys(r.slice_name for r in results))
    out = args.out or default_report_folder(vehicle)
    with progress_bar(len(slices), description="report", quiet=args.quiet) as advance:
        files = write_report(
            vehicle,
            results,
            out,
            formats=formats,
            progress=advance,
            extra_sections=_extra_sections(vehicle, args),
        )
    counts = status_counts(results)
    sys.stdout.write(
        f"{vehicle.name}: {len(results)} loops ({len(slices)} slices × {', '.join(axes)}): "
        + ", ".join(f"{n} {k}" for k, n in counts.items() if n)
        + f"\nreport written to {files.folder}/ ({', '.join(files.documents)}"
        + f" and {len(files.slice_pages)} slice pages)\n"
    )
    for r in results:
        if r.report is None:
            sys.stdout.write(f"  {r.slice_name} {r.axis}: ERROR: {r.error}\n")
    sys.stdout.write("all criteria met\n" if files.passed else "criteria violated\n")
    return EXIT_OK if files.passed else EXIT_CRITERIA


def _extra_sections(vehicle, args) -> tuple:
    """Dispersion and simulation sections asked for on the command line."""
    sections = []
    if getattr(args, "dispersions", None):
        from ...dispersions import load_results
        from ...report.dispersions import dispersion_section

        sections.append(dispersion_section(load_results(args.dispersions)))
    if getattr(args, "simulate", False):
        from ...report.simulation import simulation_section
        from ...simulation import simulate
        from .simulate import simulation_window

        window = simulation_window(vehicle)
        if isinstance(window, str):
            from ...errors import ReportError

            raise ReportError(f"--simulate: {window}")
        interp, t0, t1, wind, _note = window
        sections.append(
            simulation_section(
                simulate(
                    vehicle, t_start=t0, t_end=t1, axis="pitch", wind=wind, interpolator=interp
                )
            )
        )
    return tuple(sections)
