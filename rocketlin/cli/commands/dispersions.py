"""``rocketlin dispersions VEHICLE``: Monte Carlo / corner-case margins of dispersed vehicles.

The dispersion specification comes from ``--spec FILE``, the vehicle file's ``[dispersions]``
table, or ``<vehicle>.dispersions.toml`` beside it (schema: ``vehicles/README.md``). Cases run on
a local process pool (all cores, or ``--workers K``), in this process (``--serial``) or on a Dask
cluster (``--scheduler ADDRESS``). Results are written to ``--out`` as they finish (default
``dispersions-<vehicle>``); rerunning the same command resumes an interrupted run. A progress
bar is shown on a terminal (not with ``--quiet`` or when stderr is not a terminal).

With ``--worst-case METRIC`` the deterministic worst case of that margin over the
specification's box (each parameter's support, or mean ± corner_sigma·std for a normal one) is
searched at every slice and axis beside the Monte Carlo run, printed next to the sampled
minimum and stored as ``worst_cases.json`` in ``--out`` (``rocketlin report --dispersions``
shows it).

Exit codes: 0 every case (and every worst case) meets every criterion, 1 some does not (or is
unstable), 2 bad input (the specification is checked before any case runs).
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
    p.add_argument("--at", dest="times", nargs="+", action="extend", metavar="T",
                   help="flight times in s between (or at) the slices, dispersed at the slice the "
                        "one interpolation rule gives there (comma or space separated; with "
                        "--slices both, else only these)")  # fmt: skip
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
    p.add_argument("--worst-case", dest="worst_case", nargs="+", action="extend", metavar="METRIC",
                   help="also search the worst METRIC over the dispersion box at every slice and"
                        " axis (e.g. rigid_phase_margin_deg, disk_gain_margin_db,"
                        " bend1.pitch.gain_margin_db; comma or space separated)")  # fmt: skip
    p.add_argument(
        "--worst-case-starts",
        type=int,
        default=16,
        metavar="N",
        help="start points of the several-parameter worst-case search (default 16)",
    )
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
        between = ", interpolated between slices" if s.interpolated else ""
        out.write(
            f"\n{s.slice_name} (t = {s.t:g} s{between}, {s.axis}): {s.n_cases} cases, "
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
        for note in s.notes:
            out.write(f"  flagged: {note}\n")
        if s.unstable_cases.size:
            shown = ", ".join(f"#{c}" for c in s.unstable_cases[:10])
            more = f" … ({s.unstable_cases.size} in all)" if s.unstable_cases.size > 10 else ""
            out.write(f"  unstable cases: {shown}{more}\n")


def _sampled(sd, metric: str) -> tuple[float, float | None]:
    """(requirement the run judged ``metric`` against, Monte Carlo minimum) at this slice;
    (nan, None) when the run has no such metric."""
    if metric not in sd.metrics:
        return math.nan, None
    st = sd.metric_statistics(metric, worst=0)
    return (float(st.required) if st.required is not None else math.nan), st.minimum


def _worst_cases(vehicle, spec, results, metrics, starts: int, out, slices, times):
    """Search every metric at every (slice, axis) of ``results`` (interpolated slices too, the
    same nominal slices the run dispersed); (cases, all met)."""
    from ...dispersions import dispersion_slices, slice_worst_case
    from ...errors import RocketlinError

    by_name = {ts.name: ts for ts, _, _ in dispersion_slices(vehicle, slices, times)}
    cases, met = [], True
    head = (
        f"  {'slice':<16} {'axis':<5} {'metric':<30} {'nominal':>8} {'box worst':>9} "
        f"{'corners':>8} {'MC min':>8} {'req':>6}  verdict"
    )
    out.write("\nworst cases over the dispersion box (deterministic search)\n")
    out.write(head + "\n  " + "-" * (len(head) - 2) + "\n")
    for sd in results.slices:
        ts = by_name.get(sd.slice_name)
        for metric in metrics:
            try:
                wc = slice_worst_case(vehicle, ts, spec, axis=sd.axis, metric=metric, starts=starts)
            except RocketlinError as exc:
                met = False
                out.write(f"  {sd.slice_name:<16} {sd.axis:<5} {metric:<30} ERROR: {exc}\n")
                continue
            cases.append(wc)
            req, mc_min = _sampled(sd, metric)
            value = wc.result.value
            if math.isnan(req):
                verdict = "n/a (no requirement)"
            elif value >= req:
                verdict = "pass"
            else:
                verdict, met = "FAIL", False
            out.write(
                f"  {sd.slice_name:<16} {sd.axis:<5} {metric:<30} {_fmt(wc.nominal):>8} "
                f"{_fmt(value):>9} {_fmt(wc.result.vertex_value):>8} "
                f"{_fmt(mc_min):>8} {_fmt(req):>6}  {verdict}\n"
            )
    return cases, met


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
    from ...dispersions import check_metric_name

    metrics = tuple(
        dict.fromkeys(
            check_metric_name(m.strip())
            for x in (args.worst_case or [])
            for m in x.split(",")
            if m.strip()
        )
    )
    if args.worst_case_starts < 1:
        raise RocketlinError(f"--worst-case-starts must be ≥ 1; got {args.worst_case_starts}")
    times = None
    if args.times:
        raw = [t.strip() for x in args.times for t in x.split(",") if t.strip()]
        try:
            times = [float(t[:-1] if t.endswith("s") else t) for t in raw]
        except ValueError:
            from ...errors import SelectionError

            raise SelectionError(
                f"--at: flight times in s expected; got {' '.join(raw)!r}"
            ) from None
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
            times=times,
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
    if metrics:
        from ...dispersions import save_worst_cases

        cases, met = _worst_cases(
            vehicle, spec, results, metrics, args.worst_case_starts, out, slices, times
        )
        path = save_worst_cases(out_dir, cases)
        out.write(f"  (written to {path})\n")
        passed = passed and met
    return EXIT_OK if passed else EXIT_CRITERIA
