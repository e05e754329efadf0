"""``rocketlin validate VEHICLE``: load and check a vehicle file, print a summary per slice."""

from __future__ import annotations

import argparse
import sys

from .._common import EXIT_OK


def register(sub) -> None:
    """Add the ``validate`` sub-command."""
    p = sub.add_parser("validate", help="load and check a vehicle file; print a summary per slice")
    p.add_argument("vehicle", help="vehicle TOML file")
    p.add_argument(
        "--max-modes", type=int, default=6, help="mode frequencies shown per slice (default 6)"
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print the summary of every slice; errors propagate as RocketlinError (exit 2)."""
    from ...vehicle import controller_lines, load_vehicle, slice_summary

    vehicle = load_vehicle(args.vehicle)
    out = sys.stdout
    out.write(
        f"{vehicle.name}: {_count(len(vehicle.slices), 'slice')}, "
        f"{_count(len(vehicle.engines), 'engine')}, {_count(len(vehicle.tanks), 'slosh tank')}, "
        f"{_count(len(vehicle.sensors), 'sensor')} "
        f"(file in {vehicle.units}, x {vehicle.frame.x}; FEM body: {vehicle.fem_body.kind})\n"
    )
    a = vehicle.actuator
    out.write(
        f"actuator: {a.model}"
        + (f", ω_a {a.bandwidth:g} rad/s" if a.model != "ideal" else "")
        + (f", ζ_a {a.damping:g}" if a.model in ("second_order", "third_order") else "")
        + "\n"
    )
    for line in controller_lines(vehicle.controller):
        out.write(line + "\n")
    for note in vehicle.notes:
        out.write(f"note: {note}\n")
    header = (
        f"{'slice':>15} {'t [s]':>7} {'mass [t]':>9} {'x_cg [m]':>9} {'mu_a [1/s2]':>11} "
        f"{'mu_c [1/s2]':>11}  modes [Hz] / slosh [Hz]"
    )
    out.write(header + "\n" + "-" * len(header) + "\n")
    for s in vehicle.slices:
        sm = slice_summary(vehicle, s)
        modes = ", ".join(f"{f:.2f}" for f in sm.mode_frequencies_hz[: args.max_modes])
        if len(sm.mode_frequencies_hz) > args.max_modes:
            modes += f", … ({len(sm.mode_frequencies_hz)} modes)"
        slosh = ", ".join(f"{name} {f:.2f}" for name, f in sm.slosh_frequencies_hz) or "none"
        out.write(
            f"{sm.label:>15} {sm.t:7.1f} {sm.mass / 1000:9.2f} {sm.x_cg:9.3f} {_plain(sm.mu_alpha):11.4f} "
            f"{_plain(sm.mu_c):11.4f}  {modes}\n{'':>68}slosh: {slosh}\n"
            f"{'':>68}{sm.form.removesuffix('s')} form; T_c {sm.control_thrust:.4g} N of F {sm.total_thrust:.4g} N,"
            f" D {sm.drag:.4g} N\n"
        )
    out.write("valid\n")
    return EXIT_OK


def _count(n: int, noun: str) -> str:
    """``1 engine``, ``2 engines``."""
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


def _plain(x: float) -> float:
    """``x`` with a negative zero (and values that print as one) made +0."""
    return 0.0 if abs(x) < 5e-5 else x
