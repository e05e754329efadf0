"""``rocketlin baseline save|check``: regression baselines of a vehicle's stability margins.

``save VEHICLE -o FILE`` stores every loop's classified margins and crossings with tolerances
(TOML or JSON by the file's suffix). ``check VEHICLE FILE`` recomputes the loops the baseline
holds, prints a diff table and exits 1 when a margin moved beyond its tolerance, a margin or a
crossing appeared or disappeared, or a loop changed stability; 0 when all is within tolerance;
2 on bad input. Put ``check`` in CI to catch unintended changes to a vehicle's margins.
"""

from __future__ import annotations

import argparse
import sys

from ...axes import PLANAR_AXES
from .._common import (
    EXIT_CRITERIA,
    EXIT_OK,
    add_selection_arguments,
    axes_of,
    check_axes,
    margins_with_progress,
)


def register(sub) -> None:
    """Add the ``baseline`` sub-command with ``save`` and ``check``."""
    from ...report.baseline import Tolerances

    d = Tolerances()
    p = sub.add_parser(
        "baseline",
        help="save or check a regression baseline of a vehicle's margins",
        description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
    )
    verbs = p.add_subparsers(dest="baseline_command", required=True, metavar="save|check")
    s = verbs.add_parser("save", help="compute the margins and store them with tolerances")
    s.add_argument("vehicle", help="vehicle TOML file")
    s.add_argument(
        "-o",
        "--out",
        "--output",
        dest="output",
        required=True,
        help="baseline file (.toml or .json)",
    )
    add_selection_arguments(s)
    s.add_argument(
        "--tol-db", type=float, default=d.gain_db, help=f"gain tolerance, dB (default {d.gain_db})"
    )
    s.add_argument("--tol-deg", type=float, default=d.phase_deg,
                   help=f"phase tolerance, deg (default {d.phase_deg})")  # fmt: skip
    s.add_argument("--tol-delay", type=float, default=d.delay_rel,
                   help=f"relative delay-margin tolerance (default {d.delay_rel})")  # fmt: skip
    s.add_argument("--tol-frequency", type=float, default=d.frequency_rel,
                   help=f"relative frequency tolerance and crossing match window (default {d.frequency_rel})")  # fmt: skip
    s.add_argument("--crossing-floor", type=float, default=d.crossing_floor_db,
                   help=f"ignore crossings with |L| below this, dB (default {d.crossing_floor_db})")  # fmt: skip
    s.set_defaults(func=run_save)
    c = verbs.add_parser("check", help="recompute and compare against a baseline file")
    c.add_argument("vehicle", help="vehicle TOML file")
    c.add_argument("baseline", help="baseline file written by rocketlin baseline save")
    c.add_argument("--all", action="store_true", help="print every compared item, not only changes")
    c.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    c.set_defaults(func=run_check)


def run_save(args: argparse.Namespace) -> int:
    """Compute and write the baseline file."""
    from ...report.baseline import Tolerances, baseline_from_results, write_baseline
    from ...vehicle import load_vehicle

    axes = axes_of(args)
    tol = Tolerances(gain_db=args.tol_db, phase_deg=args.tol_deg, delay_rel=args.tol_delay,
                     frequency_rel=args.tol_frequency, crossing_floor_db=args.crossing_floor)  # fmt: skip
    vehicle = load_vehicle(args.vehicle)
    check_axes(vehicle, axes)
    results = margins_with_progress(vehicle, args.slices, axes, quiet=args.quiet)
    n_slices = len({(r.slice_name, r.t) for r in results})
    base = baseline_from_results(vehicle.name, results, tolerances=tol,
                                 all_slices=n_slices == len(vehicle.slices))  # fmt: skip
    path = write_baseline(base, args.output)
    n = sum(len(lp.margins) for lp in base.loops)
    sys.stdout.write(
        f"baseline of {vehicle.name} written to {path}: {len(base.loops)} loops, {n} margins\n"
    )
    return EXIT_OK


def run_check(args: argparse.Namespace) -> int:
    """Recompute the baseline's loops, print the diff, exit 1 on a change beyond tolerance."""
    from ...report.baseline import compare_baseline, diff_table_text, read_baseline
    from ...vehicle import load_vehicle

    base = read_baseline(args.baseline)
    vehicle = load_vehicle(args.vehicle)
    if vehicle.name != base.vehicle:
        sys.stdout.write(
            f"note: baseline is of vehicle {base.vehicle!r}, checking {vehicle.name!r}\n"
        )
    names = {lp.slice_name for lp in base.loops}
    slices = (
        vehicle.slices if base.all_slices else tuple(s for s in vehicle.slices if s.name in names)
    )
    axes = base.axes or PLANAR_AXES
    results = margins_with_progress(vehicle, slices, axes, quiet=args.quiet, description="baseline")
    diff = compare_baseline(base, results)
    sys.stdout.write(diff_table_text(diff, all_rows=args.all))
    return EXIT_OK if diff.passed else EXIT_CRITERIA
