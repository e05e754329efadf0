"""The ``rocketlin`` command.

Exit codes: 0 success (all criteria met), 1 criteria violated, 2 bad input.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from . import __version__
from .errors import RocketlinError

EXIT_OK, EXIT_CRITERIA, EXIT_BAD_INPUT = 0, 1, 2


def _cmd_validate(args: argparse.Namespace) -> int:
    from .vehicle import load_vehicle, slice_summary

    vehicle = load_vehicle(args.vehicle)
    out = sys.stdout
    out.write(
        f"{vehicle.name}: {len(vehicle.slices)} slices, {len(vehicle.engines)} engines, "
        f"{len(vehicle.tanks)} slosh tanks, {len(vehicle.sensors)} sensors "
        f"(file in {vehicle.units}, x {vehicle.frame.x}; FEM body: {vehicle.fem_body.kind})\n"
    )
    header = f"{'slice':>14} {'t [s]':>7} {'mass [t]':>9} {'x_cg [m]':>9} {'mu_a [1/s2]':>11} {'mu_c [1/s2]':>11}  modes [Hz] / slosh [Hz]"
    out.write(header + "\n" + "-" * len(header) + "\n")
    for s in vehicle.slices:
        sm = slice_summary(vehicle, s)
        modes = ", ".join(f"{f:.2f}" for f in sm.mode_frequencies_hz[: args.max_modes])
        if len(sm.mode_frequencies_hz) > args.max_modes:
            modes += f", … ({len(sm.mode_frequencies_hz)} modes)"
        slosh = ", ".join(f"{name} {f:.2f}" for name, f in sm.slosh_frequencies_hz) or "none"
        out.write(
            f"{sm.label:>14} {sm.t:7.1f} {sm.mass / 1000:9.2f} {sm.x_cg:9.3f} {sm.mu_alpha:11.4f} {sm.mu_c:11.4f}  "
            f"{modes}\n{'':>67}slosh: {slosh}\n"
        )
    out.write("valid\n")
    return EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``rocketlin`` command."""
    parser = argparse.ArgumentParser(
        prog="rocketlin",
        description="Linear stability analysis and TVC design of flexible launch vehicles.",
        epilog="Exit codes: 0 success / criteria met, 1 criteria violated, 2 bad input.",
    )
    parser.add_argument("--version", action="version", version=f"rocketlin {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("validate", help="load and check a vehicle file; print a summary per slice")
    p.add_argument("vehicle", help="vehicle TOML file")
    p.add_argument(
        "--max-modes", type=int, default=6, help="mode frequencies shown per slice (default 6)"
    )
    p.set_defaults(func=_cmd_validate)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except RocketlinError as exc:
        sys.stderr.write(f"rocketlin: error: {exc}\n")
        return EXIT_BAD_INPUT


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
