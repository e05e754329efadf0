"""Shared pieces of the command line: exit codes, the selection options, margins with a progress bar.

Helpers raise :class:`rocketlin.errors.RocketlinError` (``main`` turns it into a one-line
message and exit code 2); they never return error strings.
"""

from __future__ import annotations

import argparse

from ..errors import SelectionError

EXIT_OK, EXIT_CRITERIA, EXIT_BAD_INPUT = 0, 1, 2


def add_selection_arguments(p: argparse.ArgumentParser, *, default_axes: str = "pitch,yaw") -> None:
    """``--slices`` (alias ``--slice``), ``--axes`` (alias ``--axis``) and ``-q/--quiet``.

    Both selections take names or comma-separated lists, repeated or space separated.
    """
    p.add_argument("--slices", "--slice", dest="slices", nargs="+", action="extend", metavar="SLICE",
                   help="slices by name or flight time in s (comma or space separated; default all)")  # fmt: skip
    p.add_argument("--axes", "--axis", dest="axes", nargs="+", action="extend", metavar="AXIS",
                   help=f"loops to analyse: pitch, yaw, roll (comma or space separated; default {default_axes})")  # fmt: skip
    p.set_defaults(default_axes=default_axes)
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")


def axes_of(args: argparse.Namespace) -> tuple[str, ...]:
    """The axes of ``--axes`` (the parser's default when absent); raises SelectionError."""
    from ..analysis.vehicle import select_axes
    from ..errors import SelectionError

    text = ",".join(args.axes) if args.axes else args.default_axes
    try:
        return select_axes(text)
    except SelectionError as exc:
        raise SelectionError(f"--axes: {exc}") from None


def check_axes(vehicle, axes) -> None:
    """Raise SelectionError for an axis the vehicle's controller has no gains for (bad input)."""
    from ..blocks import gains_at
    from ..errors import ModelError, SelectionError

    t = vehicle.slices[0].t if vehicle.slices else 0.0
    for axis in axes:
        try:
            gains_at(vehicle.controller, axis, t=t, outside="hold")
        except ModelError as exc:
            raise SelectionError(f"--axes {axis}: {vehicle.name}: {exc}") from None


def margins_with_progress(vehicle, slices, axes, *, quiet: bool, description: str = "margins"):
    """:func:`rocketlin.analysis.vehicle_margins` with a progress bar on stderr."""
    from ..analysis.vehicle import select_slices, vehicle_margins
    from ..report.progress import progress_bar

    chosen = select_slices(vehicle, slices)
    with progress_bar(len(chosen) * len(axes), description=description, quiet=quiet) as advance:
        return vehicle_margins(vehicle, axes=axes, slices=chosen, progress=advance)


def parse_every(text) -> float | None:
    """The grid step of ``--every`` in s (``5``, ``5s``; ``0`` or ``off``: None).

    Raises
    ------
    SelectionError
        A step that is not a positive number of seconds.
    """
    if text is None:
        return None
    raw = str(text).strip().lower()
    if raw in ("0", "off", "none", "no"):
        return None
    try:
        step = float(raw[:-1] if raw.endswith("s") else raw)
    except ValueError:
        step = float("nan")
    if not step > 0 or step == float("inf"):
        raise SelectionError(
            f"--every: expected a grid step in s such as 5 or 2.5s (0 or off: none); got {text!r}"
        )
    return step


def flight_analysis(vehicle, axes, step: float, *, quiet: bool, results=(), run=None):
    """flight_margins with a progress bar; returns (FlightMargins, seconds).

    The axes are analysed in parallel processes (:class:`rocketlin.cli._flight.FlightRun`,
    the serial call's result); ``run`` is one started earlier by the caller (its time counts
    from here).
    """
    import time

    from ..report.progress import progress_bar
    from ._flight import FlightRun

    t0 = time.perf_counter()
    if run is None:
        run = FlightRun(vehicle, axes, step, results=results)
    span = float(vehicle.times[-1] - vehicle.times[0])
    estimate = (int(span / step) + len(vehicle.slices) + 3) * len(axes)
    with progress_bar(estimate, description="flight", quiet=quiet) as advance:
        fm = run.result(progress=advance)
    return fm, time.perf_counter() - t0


def three_axis_slices(vehicle, slices) -> tuple:
    """The slices where the vehicle has TVC roll authority (a three-axis loop exists)."""
    from ..plant import engine_mixing

    return tuple(s for s in slices if engine_mixing(vehicle, s)[:, 2:].any())
