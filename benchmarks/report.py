"""Main-job speed: ``rocketlin report`` of the example vehicles, end to end, as a user runs it.

    python benchmarks/report.py                       # both vehicles, best of 3
    python benchmarks/report.py --repeat 1 --tree /path/to/other/checkout   # before/after
    python benchmarks/report.py --report-args "--every 0"   # without the flight-grid margins

Each run is a fresh ``python -m rocketlin report VEHICLE --out TMP -q`` subprocess (imports,
margins, figures, HTML, PDF, JSON, CSV; the exit code is ignored: a failing vehicle is still a
full report). Reported per vehicle: the best wall-clock time and the CPU time of that run (the
process and its children: the figure workers), seconds. Pass ``--tree`` to time another checkout
(e.g. the commit before a change) with the same Python, for a before/after table.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
VEHICLES = ("quickstart", "heavy_launcher")


def time_report(tree: Path, vehicle: str, extra: tuple[str, ...] = ()) -> tuple[float, float]:
    """(wall, cpu) seconds of one report run of ``vehicle`` from checkout ``tree``.

    ``extra`` are further ``rocketlin report`` options (e.g. ``("--every", "0")``)."""
    env = {**os.environ, "PYTHONPATH": str(tree), "OPENBLAS_NUM_THREADS": "1"}
    with tempfile.TemporaryDirectory() as tmp:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "rocketlin", "report",
                        str(tree / "vehicles" / f"{vehicle}.toml"), "--out", str(Path(tmp) / "r"), "-q", *extra],
                       cwd=tree, env=env, stdout=subprocess.DEVNULL, check=False)  # fmt: skip
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--tree", action="append", type=Path, default=None,
                   help="checkout(s) to time (default: this one)")  # fmt: skip
    p.add_argument("--vehicles", nargs="+", default=list(VEHICLES))
    p.add_argument(
        "--report-args",
        default="",
        metavar="ARGS",
        help='further options of rocketlin report, one string (e.g. "--every 0")',
    )
    args = p.parse_args(argv)
    extra = tuple(args.report_args.split())
    trees = args.tree or [ROOT]
    print(f"{'tree':<28} {'vehicle':<16} {'wall [s]':>9} {'cpu [s]':>9}   (best of {args.repeat};"
          f" {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f})")  # fmt: skip
    for tree in trees:
        for v in args.vehicles:
            runs = [time_report(tree.resolve(), v, extra) for _ in range(args.repeat)]
            wall, cpu = min(runs)
            print(f"{str(tree)[-28:]:<28} {v:<16} {wall:9.2f} {cpu:9.2f}")


if __name__ == "__main__":
    main()
