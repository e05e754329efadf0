"""``rocketlin report VEHICLE``: margins of every slice and axis, written as a report folder.

Writes ``reports/<vehicle>/`` (or ``--out``): index.html (summary, margins against time, gain
schedule, Nichols overlays), one page per slice (Bode, Nichols, Nyquist, classified margins,
closed-loop poles, model summary), report.pdf, margins.json and margins.csv. Unless ``--every
0``, every loop is also analysed on a grid (default every 5 s; off when ``--slices`` picks
slices) between the slices plus flight events: the "Margins over the flight" section charts the margins against flight time with the
delivered slices marked and gives the worst margin of each criterion with its time
(flight_margins.json holds the points). Exit code 0 when every loop is stable and meets every
criterion over the whole flight — at the delivered slices and, unless ``--every 0``, at every
grid point and event between them (a failure between slices fails the run and is printed with
its time) — 1 otherwise (also when a slice failed), 2 on bad input.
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

DEFAULT_EVERY = 5.0
"""s: default grid step of the report's flight-wide margins."""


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
    p.add_argument("--every", default=None, metavar="STEP",
                   help="also analyse every loop on a grid of STEP s between the slices plus "
                        "flight events (margins over the whole flight); 0 or off: slices only "
                        "(default 5 when all slices are reported, off with --slices)")  # fmt: skip
    p.add_argument(
        "--three-axis",
        action="store_true",
        help="add a coupled three-axis section: loops broken with the others closed, "
        "multi-loop disk margins, σ(I + L) plots",
    )
    p.add_argument(
        "--compare-sampling",
        action="store_true",
        help="add a section with every loop in the half-period (T/2) and the exact sampled-data"
        " model side by side (the vehicle's own model is the one the margins above use)",
    )
    p.add_argument("--no-cache", action="store_true",
                   help="draw every chart anew (default: charts whose data and code are unchanged"
                        " since an earlier run are taken from the figure cache, $ROCKETLIN_CACHE_DIR"
                        " or ~/.cache/rocketlin/figures)")  # fmt: skip
    p.add_argument("--format", default="html,pdf,json,csv",
                   help="comma-separated outputs: html, pdf, json, csv (default all)")  # fmt: skip
    add_selection_arguments(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Compute, write, print a summary; exit code from the criteria."""
    from ...errors import SelectionError
    from ...report import (
        FORMATS,
        FigureCache,
        default_cache_folder,
        default_report_folder,
        write_report,
    )
    from ...report.progress import progress_bar
    from ...report.render import FigurePool
    from ...report.tables import status_counts
    from ...report.writer import plan_figures
    from ...vehicle import load_vehicle

    formats = tuple(dict.fromkeys(f.strip() for f in args.format.split(",") if f.strip()))
    if not formats or any(f not in FORMATS for f in formats):
        raise SelectionError(
            f"--format: expected a comma-separated subset of {', '.join(FORMATS)}; got {args.format!r}"
        )
    axes = axes_of(args)
    every = getattr(args, "every", None)
    if every is None:
        every = "off" if args.slices else str(DEFAULT_EVERY)
    step = parse_every(every)
    vehicle = load_vehicle(args.vehicle)
    check_axes(vehicle, axes)
    results = margins_with_progress(vehicle, args.slices, axes, quiet=args.quiet)
    slices = list(dict.fromkeys(r.slice_name for r in results))
    out = args.out or default_report_folder(vehicle)
    cache = None if getattr(args, "no_cache", False) else default_cache_folder()
    charts = "html" in formats or "pdf" in formats
    plan = plan_figures(vehicle, results) if charts else None
    with FigurePool(cache=None if cache is None else FigureCache(cache)) as pool:
        if plan is not None:
            pool.submit(plan.jobs, start=False)  # cache look-ups only, for now
        run_flight = None
        if step is not None and len(vehicle.slices) > 1:
            from .._flight import FlightRun

            # one process per axis only where the cores are not drawing charts meanwhile (the
            # axes' processes each interpolate the slices: more CPU time, less wall time);
            # forked before the figure workers, while this process has no other thread
            run_flight = FlightRun(vehicle, axes, step, results=results,
                                   parallel=pool.pending <= 1)  # fmt: skip
        pool.start()  # the slices' charts draw in worker processes meanwhile
        flight_sections: tuple = ()
        flight = None
        if run_flight is not None:
            from ...report.flight import flight_section

            flight, seconds = flight_analysis(vehicle, axes, step, quiet=args.quiet,
                                              results=results, run=run_flight)  # fmt: skip
            flight_sections = (flight_section(flight, criteria=vehicle.criteria, seconds=seconds,
                                              draw=False),)  # fmt: skip
        extra = flight_sections + _extra_sections(vehicle, args, results)
        with progress_bar(len(slices), description="report", quiet=args.quiet) as advance:
            files = write_report(vehicle, results, out, formats=formats, progress=advance,
                                 extra_sections=extra, figures=pool, plan=plan)  # fmt: skip
    if flight is not None:
        from ...report.flight import flight_json

        (files.folder / "flight_margins.json").write_text(flight_json(flight), encoding="utf-8")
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
    if flight is not None:
        sys.stdout.write(flight.summary() + "\n")
    passed = files.passed and (flight is None or flight.passed)
    if passed:
        sys.stdout.write("all criteria met" + (" over the whole flight\n" if flight else "\n"))
    elif files.passed:
        where = {p.t: p.interpolated for p in flight.failures}
        shown = [f"{t:g} s" + (" (interpolated)" if i else "") for t, i in sorted(where.items())]
        sys.stdout.write(
            "criteria violated over the flight at t = "
            + ", ".join(shown[:8])
            + (f", … ({len(shown)} times)" if len(shown) > 8 else "")
            + "\n"
        )
    else:
        sys.stdout.write("criteria violated\n")
    return EXIT_OK if passed else EXIT_CRITERIA


def _sampling_comparison(vehicle, results):
    """The sampling-model comparison section: the loops of ``results`` in both models (those
    already analysed in one of them are not analysed again)."""
    from ...analysis import vehicle_margins
    from ...errors import SelectionError
    from ...loops import LoopOptions
    from ...report.sampling import SAMPLING_MODELS, sampling_section

    if not vehicle.controller.sample_rate:
        raise SelectionError(
            f"--compare-sampling: {vehicle.name} declares no [controller] sample_rate (Hz), so"
            " there is no sampled-data model to compare"
        )
    slices = list(dict.fromkeys(r.slice_name for r in results))
    axes = tuple(dict.fromkeys(r.axis for r in results))
    comparison = {}
    for model in SAMPLING_MODELS:
        mine = [r for r in results if r.sampling == model]
        if len(mine) == len(results):
            comparison[model] = results
        else:
            comparison[model] = vehicle_margins(
                vehicle, slices=slices, axes=axes, options=LoopOptions(sampling=model)
            )
    return sampling_section(
        comparison, vehicle.criteria, sample_rate=vehicle.controller.sample_rate
    )


def _extra_sections(vehicle, args, results=()) -> tuple:
    """Dispersion, three-axis, sampling-comparison and simulation sections asked for on the
    command line."""
    sections = []
    if getattr(args, "compare_sampling", False):
        sections.append(_sampling_comparison(vehicle, results))
    if getattr(args, "three_axis", False):
        from ...analysis.multiloop import vehicle_three_axis_margins
        from ...report.multiloop import multiloop_section

        chosen = three_axis_slices(
            vehicle, [s for s in vehicle.slices if s.name in {r.slice_name for r in results}]
        )
        sections.append(
            multiloop_section(vehicle_three_axis_margins(vehicle, slices=chosen), planar=results)
        )
    if getattr(args, "dispersions", None):
        from ...dispersions import load_results
        from ...report.dispersions import dispersion_section

        sections.append(dispersion_section(load_results(args.dispersions)))
    if getattr(args, "simulate", False):
        from ...report.simulation import simulation_section
        from ...simulation import simulate
        from .simulate import simulation_window

        interp, t0, t1, wind, _note = simulation_window(vehicle)
        sections.append(
            simulation_section(
                simulate(
                    vehicle, t_start=t0, t_end=t1, axis="pitch", wind=wind, interpolator=interp
                )
            )
        )
    return tuple(sections)
