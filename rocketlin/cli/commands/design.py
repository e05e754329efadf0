"""``rocketlin design VEHICLE``: design gains, filters and a gain schedule; verify; write them.

Starting from no gains (the vehicle's own gains and schedule are ignored), designs per-slice PD
gains and a shared filter set that meet the vehicle's criteria at every slice and between
slices (``--method pd``: rigid placement + numerical refinement; ``--method convex``: then the
convex multi-slice gain design, kept when the margins engine finds it no worse), verifies every
slice and mid-interval point with the margins engine, prints a design summary (gains per slice,
margins achieved, binding criteria) and with ``--out`` writes the vehicle file with the designed
``[controller]`` (``rocketlin report OUT`` then analyses the design). Exit code 0 when every
verified point meets every criterion, 1 otherwise, 2 on bad input.
"""

from __future__ import annotations

import argparse
import json
import sys

from ...axes import PLANAR_AXES
from .._common import EXIT_BAD_INPUT, EXIT_CRITERIA, EXIT_OK


def register(sub) -> None:
    """Add the ``design`` sub-command."""
    p = sub.add_parser(
        "design",
        help="design PD gains, filters and a gain schedule meeting the criteria; verify; write",
        description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
    )
    p.add_argument("vehicle", help="vehicle TOML file")
    p.add_argument("--method", choices=("pd", "convex"), default="pd",
                   help="pd: placement + refinement (default); convex: then the convex multi-slice design")  # fmt: skip
    p.add_argument("-o", "--out", help="write the designed vehicle file here")
    p.add_argument("--objective", choices=("bandwidth", "margin"), default="bandwidth",
                   help="maximise the rigid crossover (default) or the worst margin")  # fmt: skip
    p.add_argument("--axes", default="pitch,yaw", help="comma-separated: pitch, yaw (default both)")
    p.add_argument("--interpolation", choices=("linear", "pchip"), default="linear",
                   help="schedule interpolation (default linear)")  # fmt: skip
    p.add_argument("--omega-c", type=float, default=None,
                   help="rigid closed-loop frequency target of the placement, rad/s (default: searched)")  # fmt: skip
    p.add_argument("--zeta", type=float, default=0.7, help="rigid damping target (default 0.7)")
    p.add_argument("--filters", choices=("auto", "keep"), default="auto",
                   help="auto: design the filters (default); keep: start from the vehicle's")  # fmt: skip
    p.add_argument("--variant", choices=("attitude", "drift_minimum", "load_relief"),
                   default="attitude", help="accelerometer law (default attitude only)")  # fmt: skip
    p.add_argument("--smooth", action="store_true", help="smooth the schedule (QP) and re-verify")
    p.add_argument("--midpoints", type=int, default=1,
                   help="verification points inside each interval (default 1; 0: none)")  # fmt: skip
    p.add_argument("--drift-frequency", type=float, default=0.05,
                   help="rad/s below which crossings belong to the drift loop (default 0.05)")  # fmt: skip
    p.add_argument("--notch", action="append", default=[], metavar="MODE",
                   help="add a notch scheduled on the tracked frequency of bending mode MODE"
                        " (e.g. bend1; repeatable)")  # fmt: skip
    p.add_argument("--no-filter-schedule", action="store_true",
                   help="keep the filters shared by all slices (no scheduled filter step)")  # fmt: skip
    p.add_argument("--robust", action="store_true",
                   help="robust design over the vehicle's dispersions (the specification beside"
                        " the vehicle file, or --spec): the hardest dispersed cases of each slice"
                        " constrain the design against the dispersed criteria")  # fmt: skip
    p.add_argument("--spec", default=None, help="dispersion specification for --robust")
    p.add_argument("--robust-pool", type=int, default=60, metavar="N",
                   help="dispersed cases drawn per slice for --robust (default 60)")  # fmt: skip
    p.add_argument("--robust-cases", type=int, default=8, metavar="N",
                   help="hardest cases per slice and axis added per round (default 8)")  # fmt: skip
    p.add_argument("--json", help="also write the design summary as JSON to this file")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Design, verify, print the summary, write the outputs."""
    from ...design import DesignOptions, DesignTargets, design_vehicle, smooth_design, write_design
    from ...vehicle import load_vehicle

    axes = tuple(dict.fromkeys(a.strip() for a in args.axes.split(",") if a.strip()))
    if not axes or any(a not in PLANAR_AXES for a in axes):
        sys.stderr.write(
            f"rocketlin design: --axes: pitch and/or yaw expected; got {args.axes!r}\n"
        )
        return EXIT_BAD_INPUT
    if args.midpoints < 0:
        sys.stderr.write("rocketlin design: --midpoints must be ≥ 0\n")
        return EXIT_BAD_INPUT
    vehicle = load_vehicle(args.vehicle)
    options = DesignOptions(
        method=args.method,
        objective=args.objective,
        axes=axes,
        targets=DesignTargets(omega_c=args.omega_c, zeta=args.zeta),
        filters=args.filters,
        variant=args.variant,
        interpolation=args.interpolation,
        per_interval=args.midpoints,
        drift_frequency=args.drift_frequency,
        schedule_filters=not args.no_filter_schedule,
        notches=tuple(args.notch),
        robust_cases=args.robust_cases,
    )
    dispersed = None
    if args.robust:
        from ...dispersions import design_cases, load_vehicle_with_dispersions

        _, spec = load_vehicle_with_dispersions(args.vehicle, spec_path=args.spec)
        if spec is None:
            sys.stderr.write(
                f"rocketlin design: --robust: no dispersion specification for {args.vehicle}"
                " (give --spec FILE)\n"
            )
            return EXIT_BAD_INPUT
        dispersed = design_cases(vehicle, spec, cases=args.robust_pool)
    design = design_vehicle(vehicle, options=options, dispersed=dispersed)
    if args.smooth:
        design = smooth_design(design)
    sys.stdout.write(design.summary() + "\n")
    if args.out:
        how = [f"--method {args.method}", f"--objective {args.objective}"]
        how += [f"--notch {m}" for m in args.notch]
        how.append(f"--midpoints {args.midpoints}")
        if args.axes != "pitch,yaw":
            how.append(f"--axes {args.axes}")
        if args.interpolation != "linear":
            how.append(f"--interpolation {args.interpolation}")
        if args.no_filter_schedule:
            how.append("--no-filter-schedule")
        if args.smooth:
            how.append("--smooth")
        if args.robust:
            how.append(
                f"--robust --robust-pool {args.robust_pool} --robust-cases {args.robust_cases}"
            )
        path = write_design(args.vehicle, design.vehicle, args.out,
                            note=f"controller designed by rocketlin design {' '.join(how)}")  # fmt: skip
        sys.stdout.write(f"wrote {path}\n")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(design.to_dict(), fh, indent=1, default=str)
        sys.stdout.write(f"wrote {args.json}\n")
    return EXIT_OK if design.passed else EXIT_CRITERIA
