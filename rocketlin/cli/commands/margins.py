"""``rocketlin margins VEHICLE``: the classified margin table of each slice and axis.

Prints, per loop, every classified margin (aero GM, rigid GM and PM, each bending and slosh
mode, delay and disk margins, stability) with its frequency, the requirement and the verdict,
then a one-line-per-loop summary. With ``--every STEP`` every loop is also analysed on a grid
of STEP s between the slices plus flight events (max q̄, max μ_α, Mach 1), and the worst margin
of each criterion over the whole flight is printed with its time (interpolated points marked).
With --three-axis, also the coupled three-axis loops of every slice with roll authority
(loop-at-a-time and simultaneous multi-loop disk margins). Exit code 0 when every loop meets
every criterion (at every grid point with ``--every``), 1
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
    flight_analysis,
    margins_with_progress,
    parse_every,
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
    add_selection_arguments(p)
    p.add_argument("--no-summary", action="store_true", help="omit the summary table")
    p.add_argument("--every", metavar="STEP",
                   help="also analyse every loop on a grid of STEP s (e.g. 5 or 1s) between the "
                        "slices plus flight events, and print the worst margins over the flight")  # fmt: skip
    p.add_argument("--three-axis", action="store_true",
                   help="also the coupled three-axis loops: pitch, yaw, roll each broken with the"
                        " other two closed, and simultaneous multi-loop disk margins")  # fmt: skip
    p.set_defaults(func=run)


def flight_table_text(fm) -> str:
    """The flight summary and the worst point of each criterion as aligned text."""
    lines = [fm.summary(), "", f"  {'criterion':<28} {'axis':<6} {'t [s]':>8} {'worst':>12} "
             f"{'required':>10}  point"]  # fmt: skip
    for w in fm.worst_by_criterion():
        mark = "" if w.value >= w.required else "  FAIL"
        lines.append(
            f"  {w.name:<28} {w.axis:<6} {w.t:>8.4g} {w.value:>9.4g} {w.unit:<2} "
            f"{w.required:>10.4g}  {w.label}{' (interpolated)' if w.interpolated else ''}{mark}"
        )
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Compute and print; exit code from the criteria."""
    from ...report.text import margin_table_text, summary_table_text
    from ...vehicle import load_vehicle

    axes = axes_of(args)
    step = parse_every(args.every)
    vehicle = load_vehicle(args.vehicle)
    check_axes(vehicle, axes)
    results = margins_with_progress(vehicle, args.slices, axes, quiet=args.quiet)
    out = sys.stdout
    for r in results:
        out.write(margin_table_text(r) + "\n")
    if not args.no_summary and len(results) > 1:
        out.write(summary_table_text(results))
    passed = all(r.passed for r in results) and bool(results)
    if step is not None and len(vehicle.slices) > 1:
        fm, seconds = flight_analysis(vehicle, axes, step, quiet=args.quiet)
        out.write(flight_table_text(fm) + f"  ({seconds:.1f} s)\n")
        passed = passed and fm.passed
    if getattr(args, "three_axis", False):
        from ...analysis.multiloop import vehicle_three_axis_margins
        from ...report.multiloop import three_axis_text

        analysed = {r.slice_name for r in results}
        chosen = three_axis_slices(vehicle, [s for s in vehicle.slices if s.name in analysed])
        coupled = vehicle_three_axis_margins(vehicle, slices=chosen)
        for r in coupled:
            out.write(three_axis_text(r) + "\n")
        passed = passed and all(r.passed for r in coupled)
    out.write("all criteria met\n" if passed else "criteria violated\n")
    return EXIT_OK if passed else EXIT_CRITERIA
