"""``rocketlin dispersions VEHICLE``: Monte Carlo / corner-case margins of dispersed vehicles.

The dispersion specification comes from ``--spec FILE``, the vehicle file's ``[dispersions]``
table, or ``<vehicle>.dispersions.toml`` beside it (schema: ``vehicles/README.md``). Cases run on
a local process pool (all cores, or ``--workers K``), in this process (``--serial``) or on a Dask
cluster (``--scheduler ADDRESS``). Results are written to ``--out`` as they finish (default
``dispersions-<vehicle>``); rerunning the same command resumes an interrupted run. A progress
bar is shown on a terminal (not with ``--quiet`` or when stderr is not a terminal).

Exit codes: 0 every case meets every criterion, 1 some case does not (or is unstable), 2 bad
input (the specification is checked before any case runs).
"""

from __future__ import annotations

import argparse
import json
import math
import sys

from ...axes import PLANAR_AXES
from .._common import EXIT_CRITERIA, EXIT_OK

_EXIT_INTERRUPTED = 130
_LOOP_METRICS = (
    "aero_gain_margin_db",
    "rigid_gain_margin_db",
    "rigid_phase_margin_deg",
    "delay_margin_s",
    "disk_gain_margin_db",
    "disk_phase_margin_deg",
)


def register(sub) -> None:
    """Add the ``dispersions`` sub-command."""
    p = sub.add_parser(
        "dispersions",
        help="margins over dispersed cases (Monte Carlo, Latin hypercube, corners)",
        description=__doc__.split("\n\n")[1],
    )
    p.add_argument("vehicle", help="vehicle TOML file")
    p.add_argument(
        "--cases", type=int, default=None, help="cases per slice and axis (default: the spec's)"
    )
    p.add_argument("--slices", "--slice", dest="slices", nargs="+", action="extend", metavar="SLICE",
                   help="slice labels (comma or space separated; default: every slice)")  # fmt: skip
    p.add_argument("--axes", "--axis", dest="axes", nargs="+", action="extend", metavar="AXIS",
                   help="loop axes: pitch, yaw (comma or space separated; default: pitch)")  # fmt: skip
    p.add_argument("--spec", default=None, help="dispersion specification file")
    p.add_argument("--seed", type=int, default=None, help="random seed (default: the spec's)")
    p.add_argument("--sampling", choices=("random", "lhs", "corners"), default=None,
                   help="sampling (default: the spec's)")  # fmt: skip
    where = p.add_mutually_exclusive_group()
    where.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="Dask scheduler address, e.g. tcp://10.0.0.5:8786")  # fmt: skip
    where.add_argument("--workers", type=int, default=None, metavar="K",
                       help="local worker processes (default: all cores)")  # fmt: skip
    where.add_argument("--serial", action="store_true", help="run in this process")
    p.add_argument("--batch-size", type=int, default=None, help="cases per task")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="output folder (default: dispersions-<vehicle>)")  # fmt: skip
    p.add_argument("--fresh", action="store_true", help="discard finished cases in --out")
    p.add_argument("--no-nichols", action="store_true", help="do not store open-loop responses")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def _executor(args):
    from ...dispersions import DaskExecutor, ProcessExecutor, SerialExecutor
    from ...errors import RocketlinError

    if args.serial:
        return SerialExecutor()
    if args.scheduler:
        return DaskExecutor(address=args.scheduler)
    if args.workers is not None and args.workers < 1:
        raise RocketlinError(f"--workers must be ≥ 1; got {args.workers}")
    return ProcessExecutor(max_workers=args.workers)


def _fmt(x: float) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "—"
    if math.isinf(x):
        return "∞" if x > 0 else "−∞"
    return f"{x:.4g}"


def _print_summary(results, out) -> None:
    for s in results.slices:
        out.write(
            f"\n{s.slice_name} (t = {s.t:g} s, {s.axis}): {s.n_cases} cases, "
            f"{100 * s.fraction_stable:.1f} % stable, {100 * s.fraction_passed:.1f} % meet every "
            f"criterion, {s.failed_cases.size} failed\n"
        )
        head = f"  {'margin':<30} {'unit':>4} {'req':>6} {'min':>8} {'p5':>8} {'p50':>8} {'meet %':>7}  worst case"
        out.write(head + "\n  " + "-" * (len(head) - 2) + "\n")
        for st in s.statistics(worst=1):
            if st.metric not in _LOOP_METRICS and st.n_values == 0:
                continue
            meet = "—" if math.isnan(st.fraction_meeting) else f"{100 * st.fraction_meeting:.1f}"
            worst = f"#{st.worst[0].case}" if st.worst else "—"
            out.write(
                f"  {st.metric:<30} {st.unit:>4} {_fmt(st.required):>6} {_fmt(st.minimum):>8} "
                f"{_fmt(st.percentiles.get(5.0)):>8} {_fmt(st.percentiles.get(50.0)):>8} "
                f"{meet:>7}  {worst}\n"
            )
        if s.unstable_cases.size:
            shown = ", ".join(f"#{c}" for c in s.unstable_cases[:10])
            more = f" … ({s.unstable_cases.size} in all)" if s.unstable_cases.size > 10 else ""
            out.write(f"  unstable cases: {shown}{more}\n")


def run(args: argparse.Namespace) -> int:
    """Validate, run (resumably), print the statistics; errors propagate as RocketlinError."""
    from pathlib import Path

    from ...dispersions import NicholsGrid, load_vehicle_with_dispersions, run_dispersions
    from ...errors import RocketlinError

    vehicle, spec = load_vehicle_with_dispersions(args.vehicle, spec_path=args.spec)
    if spec is None:
        raise RocketlinError(
            f"{args.vehicle}: no dispersion specification: add a [dispersions] table to the "
            f"vehicle file, put {Path(args.vehicle).stem}.dispersions.toml beside it, or pass --spec FILE"
        )
    spec = spec.with_options(sampling=args.sampling, seed=args.seed)
    axes = tuple(
        dict.fromkeys(
            a.strip() for x in (args.axes or ["pitch"]) for a in x.split(",") if a.strip()
        )
    )
    if not axes or any(a not in PLANAR_AXES for a in axes):
        from ...errors import SelectionError

        raise SelectionError(f"--axes: pitch and/or yaw expected; got {' '.join(args.axes)!r}")
    slices = [t.strip() for x in (args.slices or []) for t in x.split(",") if t.strip()] or None
    if args.cases is not None and args.cases < 1:
        raise RocketlinError(f"--cases must be ≥ 1; got {args.cases}")
    out_dir = args.out or f"dispersions-{vehicle.name}"
    bar = None

    def progress(done: int, total: int) -> None:
        nonlocal bar
        if args.quiet or not sys.stderr.isatty():
            return
        if bar is None:
            from tqdm import tqdm

            bar = tqdm(total=total, unit="case", file=sys.stderr, desc="dispersions")
        bar.update(done - bar.n)

    try:
        results = run_dispersions(
            vehicle,
            spec,
            cases=args.cases,
            slices=slices,
            axes=axes,
            executor=_executor(args),
            batch_size=args.batch_size,
            out=out_dir,
            resume=not args.fresh,
            nichols=NicholsGrid(enabled=not args.no_nichols),
            progress=progress,
        )
    except KeyboardInterrupt:
        sys.stderr.write(
            f"rocketlin: interrupted; finished cases are kept in {out_dir}: run the same command "
            "again to resume\n"
        )
        return _EXIT_INTERRUPTED
    finally:
        if bar is not None:
            bar.close()
    summary_path = Path(out_dir) / "summary.json"
    summary_path.write_text(
        json.dumps(results.summary(), indent=1, allow_nan=True), encoding="utf-8"
    )
    out = sys.stdout
    out.write(
        f"{vehicle.name}: {results.n_cases} {spec.sampling} cases (seed {spec.seed}) per slice and "
        f"axis in {results.elapsed_s:.1f} s; results in {out_dir}\n"
    )
    _print_summary(results, out)
    passed = all(s.fraction_passed == 1.0 for s in results.slices)
    return EXIT_OK if passed else EXIT_CRITERIA
