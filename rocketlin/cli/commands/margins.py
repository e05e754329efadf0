"""``rocketlin margins VEHICLE``: the classified margin table of each slice and axis.

Prints, per loop, every classified margin (aero GM, rigid GM and PM, each bending and slosh
mode, delay and disk margins, stability) with its frequency, the requirement and the verdict,
then a one-line-per-loop summary. With --three-axis, also the coupled three-axis loops of every
slice with roll authority (loop-at-a-time and simultaneous multi-loop disk margins). Exit code 0 when every loop meets every criterion, 1
otherwise, 2 on bad input.
"""

from __future__ import annotations

import argparse
import sys

from .._common import EXIT_BAD_INPUT, EXIT_CRITERIA, EXIT_OK
from .report import (
    add_selection_arguments,
    compute,
    parse_axes,
    select_slices,
    three_axis_slices,
)


def register(sub) -> None:
    """Add the ``margins`` sub-command."""
    p = sub.add_parser(
        "margins",
        help="print the classified margin table of a vehicle's loops",
        description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
    )
    p.add_argument("vehicle", help="vehicle TOML file")
    p.add_argument("--slice", dest="slices", nargs="+", metavar="T",
                   help="slices by flight time in s or by name (default all)")  # fmt: skip
    add_selection_arguments(p, slices_flag="--slice")
    p.add_argument("--no-summary", action="store_true", help="omit the summary table")
    p.add_argument("--three-axis", action="store_true",
                   help="also the coupled three-axis loops: pitch, yaw, roll each broken with the"
                        " other two closed, and simultaneous multi-loop disk margins")  # fmt: skip
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Compute and print; exit code from the criteria."""
    from ...report.text import margin_table_text, summary_table_text
    from ...vehicle import load_vehicle

    axes = parse_axes(args.axes)
    if isinstance(axes, str):
        sys.stderr.write(f"rocketlin margins: error: {axes}\n")
        return EXIT_BAD_INPUT
    vehicle = load_vehicle(args.vehicle)
    slices = select_slices(vehicle, args.slices)
    if isinstance(slices, str):
        sys.stderr.write(f"rocketlin margins: error: {slices}\n")
        return EXIT_BAD_INPUT
    results = compute(vehicle, slices, axes, quiet=args.quiet)
    out = sys.stdout
    for r in results:
        out.write(margin_table_text(r) + "\n")
    if not args.no_summary and len(results) > 1:
        out.write(summary_table_text(results))
    passed = all(r.passed for r in results) and bool(results)
    if getattr(args, "three_axis", False):
        from ...analysis.multiloop import vehicle_three_axis_margins
        from ...report.multiloop import three_axis_text

        coupled = vehicle_three_axis_margins(vehicle, slices=three_axis_slices(vehicle, slices))
        for r in coupled:
            out.write(three_axis_text(r) + "\n")
        passed = passed and all(r.passed for r in coupled)
    out.write("all criteria met\n" if passed else "criteria violated\n")
    return EXIT_OK if passed else EXIT_CRITERIA
