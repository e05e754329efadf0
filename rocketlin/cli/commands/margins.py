"""``rocketlin margins VEHICLE``: the classified margin table of each slice and axis.

Prints, per loop, every classified margin (aero GM, rigid GM and PM, each bending and slosh
mode, delay and disk margins, stability) with its frequency, the requirement and the verdict,
then a one-line-per-loop summary. Exit code 0 when every loop meets every criterion, 1
otherwise, 2 on bad input.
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
    """Add the ``margins`` sub-command."""
    p = sub.add_parser(
        "margins",
        help="print the classified margin table of a vehicle's loops",
        description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
    )
    p.add_argument("vehicle", help="vehicle TOML file")
    add_selection_arguments(p)
    p.add_argument("--no-summary", action="store_true", help="omit the summary table")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Compute and print; exit code from the criteria."""
    from ...report.text import margin_table_text, summary_table_text
    from ...vehicle import load_vehicle

    axes = axes_of(args)
    vehicle = load_vehicle(args.vehicle)
    check_axes(vehicle, axes)
    results = margins_with_progress(vehicle, args.slices, axes, quiet=args.quiet)
    out = sys.stdout
    for r in results:
        out.write(margin_table_text(r) + "\n")
    if not args.no_summary and len(results) > 1:
        out.write(summary_table_text(results))
    passed = all(r.passed for r in results) and bool(results)
    out.write("all criteria met\n" if passed else "criteria violated\n")
    return EXIT_OK if passed else EXIT_CRITERIA
